// SPDX-License-Identifier: BSD-3-Clause
#include "QSMMatFile.h"

#include <matio.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace treeremodel
{
namespace
{
struct MatFileCloser
{
  void operator()(mat_t* mat) const { Mat_Close(mat); }
};
struct MatVarFreer
{
  void operator()(matvar_t* var) const { Mat_VarFree(var); }
};
using MatFile = std::unique_ptr<mat_t, MatFileCloser>;
using MatVar = std::unique_ptr<matvar_t, MatVarFreer>;

std::size_t Elements(const matvar_t* var)
{
  std::size_t n = var->rank > 0 ? 1 : 0;
  for (int d = 0; d < var->rank; ++d)
  {
    n *= var->dims[d];
  }
  return n;
}

/// Field `name` of element `index` of a struct, or null: looked up here, because libmatio's
/// own lookup trusts a hostile file's struct to hold its field names and pointers.
matvar_t* FieldOf(matvar_t* var, const char* name, std::size_t index)
{
  if (!var || var->class_type != MAT_C_STRUCT || !var->data)
  {
    return nullptr;
  }
  const unsigned fields = Mat_VarGetNumberOfFields(var);
  const std::size_t elements = Elements(var);
  if (fields == 0 || index >= elements ||
    var->nbytes / sizeof(matvar_t*) < (index + 1) * static_cast<std::size_t>(fields))
  {
    return nullptr;
  }
  char* const* names = Mat_VarGetStructFieldnames(var);
  if (!names)
  {
    return nullptr;
  }
  for (unsigned f = 0; f < fields; ++f)
  {
    if (names[f] && std::strcmp(names[f], name) == 0)
    {
      return static_cast<matvar_t**>(var->data)[index * fields + f];
    }
  }
  return nullptr;
}

/// The bytes a variable's header says its data take (its fields' for a struct), in double
/// so that hostile dimensions cannot overflow: checked before any data is read, because
/// libmatio allocates what the header claims.
double DeclaredBytes(matvar_t* var, int depth = 0)
{
  if (!var || depth > 8)
  {
    return 0.0;
  }
  double elements = var->rank > 0 ? 1.0 : 0.0;
  for (int d = 0; d < var->rank && var->dims; ++d)
  {
    elements *= static_cast<double>(var->dims[d]);
  }
  if (var->class_type == MAT_C_STRUCT)
  {
    double bytes = 0.0;
    const unsigned fields = Mat_VarGetNumberOfFields(var);
    char* const* names = Mat_VarGetStructFieldnames(var);
    const std::size_t count = elements < 1e6 ? static_cast<std::size_t>(elements) : 1000000;
    for (std::size_t i = 0; i < count && names; ++i)
    {
      for (unsigned f = 0; f < fields; ++f)
      {
        bytes += DeclaredBytes(FieldOf(var, names[f], i), depth + 1);
      }
    }
    return bytes + elements; // a struct array of absurd size is caught by its own count
  }
  const std::size_t size = Mat_SizeOfClass(var->class_type);
  return elements * static_cast<double>(size > 0 ? size : 8);
}

/// Whether the variable `name` (if present) claims no more data than such a file can hold:
/// zlib expands at most about 1032-fold, and the cap keeps a tree's table far below memory.
bool PlausibleSize(mat_t* mat,
  const char* name,
  double fileBytes,
  const std::string& fileName,
  std::string& error)
{
  MatVar info(Mat_VarReadInfo(mat, name));
  if (!info)
  {
    return true; // absent: the caller says what is missing
  }
  const double declared = DeclaredBytes(info.get());
  const double limit = std::min(1100.0 * std::max(fileBytes, 1.0), 8.0 * 1024 * 1024 * 1024);
  if (!(declared <= limit))
  {
    error = fileName + ": the variable " + name + " claims " +
      std::to_string(static_cast<long long>(std::min(declared, 9.2e18))) +
      " bytes, more than a file of " + std::to_string(static_cast<long long>(fileBytes)) +
      " bytes can hold: not a valid .mat";
    return false;
  }
  return true;
}

/// Element i of a real numeric (or logical) array as a double; false for any other class.
bool NumericValues(const matvar_t* var, std::vector<double>& out)
{
  const std::size_t n = Elements(var);
  out.assign(n, 0.0);
  if (n == 0)
  {
    return true;
  }
  // the buffer must hold what the dimensions say (a hostile header may disagree)
  if (!var->data || var->isComplex || var->class_type == MAT_C_STRUCT ||
    var->nbytes / std::max<std::size_t>(Mat_SizeOfClass(var->class_type), 1) < n)
  {
    return false;
  }
  const auto copy = [&](auto typed)
  {
    for (std::size_t i = 0; i < n; ++i)
    {
      out[i] = static_cast<double>(typed[i]);
    }
    return true;
  };
  switch (var->class_type)
  {
    case MAT_C_DOUBLE:
      return copy(static_cast<const double*>(var->data));
    case MAT_C_SINGLE:
      return copy(static_cast<const float*>(var->data));
    case MAT_C_INT8:
      return copy(static_cast<const std::int8_t*>(var->data));
    case MAT_C_UINT8:
      return copy(static_cast<const std::uint8_t*>(var->data));
    case MAT_C_INT16:
      return copy(static_cast<const std::int16_t*>(var->data));
    case MAT_C_UINT16:
      return copy(static_cast<const std::uint16_t*>(var->data));
    case MAT_C_INT32:
      return copy(static_cast<const std::int32_t*>(var->data));
    case MAT_C_UINT32:
      return copy(static_cast<const std::uint32_t*>(var->data));
    case MAT_C_INT64:
      return copy(static_cast<const std::int64_t*>(var->data));
    case MAT_C_UINT64:
      return copy(static_cast<const std::uint64_t*>(var->data));
    default:
      return false;
  }
}

/// The cylinder fields, each read as doubles in row order (n per column, column-major).
struct CylinderColumns
{
  std::size_t Count = 0;
  std::vector<double> Radius, Length, Start, Axis, Parent, Extension, Branch, Order, Position,
    Added;
  bool HasExtension = false, HasBranch = false, HasOrder = false, HasPosition = false,
       HasAdded = false;
};

/// One field (`where` names it in errors): a vector of `count` values, or `count` x 3 (also
/// accepted as 3 x `count`), returned as `components` columns of `count` values.
bool ReadField(const matvar_t* var,
  const std::string& where,
  std::size_t count,
  int components,
  std::vector<double>& values,
  std::string& error)
{
  std::vector<double> raw;
  if (!NumericValues(var, raw))
  {
    error = where + " is not a real numeric array";
    return false;
  }
  if (components == 1)
  {
    if (raw.size() != count || (var->rank > 2 || (var->dims[0] != 1 && var->dims[1] != 1)))
    {
      error = where + " holds " + std::to_string(raw.size()) + " values where " +
        std::to_string(count) + " cylinders need one each";
      return false;
    }
    values = std::move(raw);
    return true;
  }
  const bool rowsAreCylinders = var->rank == 2 && var->dims[0] == count && var->dims[1] == 3;
  const bool columnsAreCylinders = var->rank == 2 && var->dims[0] == 3 && var->dims[1] == count;
  if (!rowsAreCylinders && !columnsAreCylinders)
  {
    error = where + " must be " + std::to_string(count) + " x 3 (one row per cylinder)";
    return false;
  }
  values.assign(3 * count, 0.0);
  for (std::size_t i = 0; i < count; ++i)
  {
    for (std::size_t c = 0; c < 3; ++c)
    {
      values[c * count + i] = rowsAreCylinders ? raw[c * count + i] : raw[3 * i + c];
    }
  }
  return true;
}

/// Reads the named fields of a struct element (TreeQSM 2.3+) or the named variables of the
/// file (TreeQSM 2.0) through `find`, which returns null for a missing one.
template<typename Find>
bool ReadColumns(Find find,
  const std::string& label,
  const char* const names[8],
  bool branchOrderPositionInOne,
  CylinderColumns& columns,
  std::string& error)
{
  const matvar_t* radius = find(names[0]);
  if (!radius)
  {
    error = label + names[0] + " is missing: no cylinder radii";
    return false;
  }
  columns.Count = Elements(radius);
  if (columns.Count == 0)
  {
    error = label + names[0] + " is empty: no cylinders";
    return false;
  }
  const std::size_t n = columns.Count;
  struct Wanted
  {
    const char* Name;
    int Components;
    std::vector<double>* Values;
    bool* Has; // null: required
  };
  const Wanted wanted[] = { { names[0], 1, &columns.Radius, nullptr },
    { names[1], 1, &columns.Length, nullptr },
    { names[2], 3, &columns.Start, nullptr },
    { names[3], 3, &columns.Axis, nullptr },
    { names[4], 1, &columns.Parent, nullptr },
    { names[5], 1, &columns.Extension, &columns.HasExtension } };
  for (const Wanted& w : wanted)
  {
    const matvar_t* var = find(w.Name);
    if (!var)
    {
      if (!w.Has)
      {
        error = label + w.Name + " is missing";
        return false;
      }
      continue;
    }
    if (!ReadField(var, label + w.Name, n, w.Components, *w.Values, error))
    {
      return false;
    }
    if (w.Has)
    {
      *w.Has = true;
    }
  }
  if (branchOrderPositionInOne)
  {
    // TreeQSM 2.0: BoC, n x 3 (branch, order, position in branch)
    if (const matvar_t* boc = find(names[6]))
    {
      std::vector<double> values;
      if (!ReadField(boc, label + names[6], n, 3, values, error))
      {
        return false;
      }
      columns.Branch.assign(values.begin(), values.begin() + n);
      columns.Order.assign(values.begin() + n, values.begin() + 2 * n);
      columns.Position.assign(values.begin() + 2 * n, values.end());
      columns.HasBranch = columns.HasOrder = columns.HasPosition = true;
    }
    return true;
  }
  const Wanted optional[] = { { names[6], 1, &columns.Branch, &columns.HasBranch },
    { names[7], 1, &columns.Order, &columns.HasOrder },
    { "PositionInBranch", 1, &columns.Position, &columns.HasPosition },
    { "added", 1, &columns.Added, &columns.HasAdded } };
  for (const Wanted& w : optional)
  {
    if (const matvar_t* var = find(w.Name))
    {
      if (!ReadField(var, label + w.Name, n, w.Components, *w.Values, error))
      {
        return false;
      }
      *w.Has = true;
    }
  }
  if (columns.HasBranch != columns.HasOrder)
  {
    error = label + (columns.HasBranch ? names[7] : names[6]) + " is missing beside " +
      (columns.HasBranch ? names[6] : names[7]) + ": give both or neither";
    return false;
  }
  return true;
}

void AppendNumber(std::string& text, double v)
{
  if (std::isnan(v))
  {
    return; // an empty field: the value is missing
  }
  // the shortest text that reads back to the same double (printf's %.17g took a quarter of
  // a .mat's read)
  char buffer[32];
  const std::to_chars_result written = std::to_chars(buffer, buffer + sizeof(buffer), v);
  text.append(buffer, written.ptr);
}

/// The columns as TreeQSM's text export writes them (radius, length, start, axis, parent,
/// extension[, branch, order, position, added]): one line per cylinder, so that the text
/// reader's checks and conventions apply and its line numbers are the cylinder rows.
std::string AsTreeQSMText(const CylinderColumns& c)
{
  const std::size_t n = c.Count;
  std::string text;
  text.reserve(n * 160);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double row[] = { c.Radius[i],
      c.Length[i],
      c.Start[i],
      c.Start[n + i],
      c.Start[2 * n + i],
      c.Axis[i],
      c.Axis[n + i],
      c.Axis[2 * n + i],
      c.Parent[i],
      c.HasExtension ? c.Extension[i] : 0.0 };
    for (std::size_t k = 0; k < sizeof(row) / sizeof(row[0]); ++k)
    {
      if (k > 0)
      {
        text.push_back('\t');
      }
      AppendNumber(text, row[k]);
    }
    if (c.HasBranch)
    {
      const double more[] = {
        c.Branch[i], c.Order[i], c.HasPosition ? c.Position[i] : 0.0, c.HasAdded ? c.Added[i] : 0.0
      };
      for (const double v : more)
      {
        text.push_back('\t');
        AppendNumber(text, v);
      }
    }
    text.push_back('\n');
  }
  return text;
}
/// A MAT 5 (and 7) file's structure, walked before libmatio reads it: libmatio sizes its
/// buffers from the headers alone, so a few hundred hostile bytes that claim a struct of 10^9
/// elements cost it gigabytes and minutes. Each element must fit in its parent, each struct
/// or cell may claim only as many members as the bytes left could hold, each numeric array
/// only as many values as its data element holds, and a compressed element inflates to at
/// most MaxInflated bytes.
class MatStructureCheck
{
public:
  static constexpr std::size_t MaxInflated = std::size_t(512) << 20;

  /// Whether `file` passes; `hdf5` tells a MAT 7.3 file, which it does not walk.
  bool Run(const std::string& bytes, bool& hdf5, std::string& why)
  {
    const auto* file = reinterpret_cast<const unsigned char*>(bytes.data());
    const std::size_t fileSize = bytes.size();
    hdf5 = false;
    if (fileSize < 128)
    {
      why = "too short for a MATLAB 5 header";
      return false;
    }
    this->Swap = file[126] == 'M' && file[127] == 'I';
    if (!this->Swap && !(file[126] == 'I' && file[127] == 'M'))
    {
      why = "no MATLAB 5 header (not a MAT 5, 7 or 7.3 file)";
      return false;
    }
    const unsigned version =
      this->Swap ? (file[124] << 8 | file[125]) : (file[125] << 8 | file[124]);
    if (version == 0x0200)
    {
      hdf5 = true;
      return true; // MAT 7.3: HDF5, read by libhdf5
    }
    return this->Elements(file + 128, fileSize - 128, 0, true, why);
  }

private:
  bool Swap = false;
  std::size_t Inflated = 0;

  std::uint32_t U32(const unsigned char* p) const
  {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return this->Swap ? __builtin_bswap32(v) : v;
  }

  /// One data element at `p` (at most `size` bytes): its type, its payload and the bytes it
  /// takes with its padding.
  bool Tag(const unsigned char* p,
    std::size_t size,
    std::uint32_t& type,
    const unsigned char*& data,
    std::size_t& length,
    std::size_t& taken,
    bool padded) const
  {
    if (size < 8)
    {
      return false;
    }
    const std::uint32_t first = this->U32(p);
    if (first >> 16)
    {
      // the small format: type and length in 4 bytes, up to 4 bytes of data
      type = first & 0xffff;
      length = first >> 16;
      data = p + 4;
      taken = 8;
      return length <= 4;
    }
    type = first;
    length = this->U32(p + 4);
    data = p + 8;
    // the last element of a buffer may go without its padding
    taken = std::min(8 + (padded ? (length + 7) / 8 * 8 : length), size);
    return length <= size - 8;
  }

  static std::size_t TypeSize(std::uint32_t type)
  {
    switch (type)
    {
      case 1:
      case 2:
      case 16:
        return 1; // int8, uint8, utf8
      case 3:
      case 4:
      case 17:
        return 2; // int16, uint16, utf16
      case 5:
      case 6:
      case 7:
      case 18:
        return 4; // int32, uint32, single, utf32
      case 9:
      case 12:
      case 13:
        return 8; // double, int64, uint64
      default:
        return 0;
    }
  }

  bool Elements(const unsigned char* p, std::size_t size, int depth, bool top, std::string& why)
  {
    while (size > 0)
    {
      if (top && size < 8)
      {
        return true; // trailing padding
      }
      std::uint32_t type;
      const unsigned char* data;
      std::size_t length, taken;
      const bool compressed = size >= 4 && this->U32(p) == 15; // not padded
      if (!this->Tag(p, size, type, data, length, taken, !compressed))
      {
        why = "a data element runs past the end of its parent";
        return false;
      }
      if (type == 15)
      {
        if (!this->Inflate(data, length, depth, why))
        {
          return false;
        }
      }
      else if (type == 14)
      {
        if (!this->Matrix(data, length, depth, why))
        {
          return false;
        }
      }
      else
      {
        why = "an element that is not a variable where one must be";
        return false;
      }
      taken = std::min(taken, size);
      p += taken;
      size -= taken;
      if (!top)
      {
        return true; // one element asked for
      }
    }
    return true;
  }

  bool Inflate(const unsigned char* data, std::size_t length, int depth, std::string& why)
  {
    std::vector<unsigned char> out;
    z_stream z{};
    if (inflateInit(&z) != Z_OK)
    {
      why = "cannot inflate a compressed variable";
      return false;
    }
    z.next_in = const_cast<unsigned char*>(data);
    z.avail_in = static_cast<uInt>(std::min<std::size_t>(length, 0xffffffffu));
    int status = Z_OK;
    while (status == Z_OK)
    {
      if (this->Inflated + out.size() >= MaxInflated)
      {
        inflateEnd(&z);
        why = "a compressed variable inflates past " + std::to_string(MaxInflated >> 20) + " MiB";
        return false;
      }
      const std::size_t at = out.size();
      out.resize(at + 65536);
      z.next_out = out.data() + at;
      z.avail_out = 65536;
      status = inflate(&z, Z_NO_FLUSH);
      out.resize(at + 65536 - z.avail_out);
    }
    inflateEnd(&z);
    if (status != Z_STREAM_END)
    {
      why = "a compressed variable is damaged";
      return false;
    }
    this->Inflated += out.size();
    return this->Elements(out.data(), out.size(), depth + 1, false, why);
  }

  /// A cell's (class 1), struct's (2) or object's (3) members after the variable's name.
  bool Members(const unsigned char* p,
    std::size_t size,
    double elements,
    std::uint32_t matClass,
    int depth,
    std::string& why)
  {
    std::uint32_t type;
    const unsigned char* data;
    std::size_t length, taken;

    double fields = 1.0;
    if (matClass != 1)
    {
      if (matClass == 3)
      {
        // an object: its class name first
        if (!this->Tag(p, size, type, data, length, taken, true) || taken > size)
        {
          return false;
        }
        p += taken;
        size -= taken;
      }
      // field name length, then the names
      if (!this->Tag(p, size, type, data, length, taken, true) || length != 4 || taken > size)
      {
        return false;
      }
      const std::uint32_t nameLength = this->U32(data);
      p += taken;
      size -= taken;
      if (!this->Tag(p, size, type, data, length, taken, true) || taken > size || nameLength == 0 ||
        length % nameLength != 0)
      {
        return false;
      }
      fields = static_cast<double>(length / nameLength);
      p += taken;
      size -= taken;
    }
    // each member is a matrix element of at least its 8-byte tag
    if (elements * fields > static_cast<double>(size / 8))
    {
      why = "a struct or cell claims " +
        std::to_string(static_cast<long long>(std::min(elements * fields, 9e18))) + " members in " +
        std::to_string(size) + " bytes";
      return false;
    }
    for (double m = 0; m < elements * fields; ++m)
    {
      if (!this->Elements(p, size, depth + 1, false, why))
      {
        return false;
      }
      if (!this->Tag(p, size, type, data, length, taken, true))
      {
        return false;
      }
      taken = std::min(taken, size);
      p += taken;
      size -= taken;
    }
    why.clear();
    return true;
  }

  bool Matrix(const unsigned char* p, std::size_t size, int depth, std::string& why)
  {
    if (size == 0)
    {
      return true; // an empty matrix
    }
    if (depth > 16)
    {
      why = "variables nested more than 16 deep";
      return false;
    }
    why = "a variable's header is damaged";
    std::uint32_t type;
    const unsigned char* data;
    std::size_t length, taken;
    const std::size_t matrixBytes = size;
    // array flags: class in the low byte, a sparse array's nzmax in the second word; exactly
    // two words, since libmatio reads the dimensions right after them whatever the tag says
    // (a longer flags element would have it take other bytes, a field name, as dimensions)
    if (!this->Tag(p, size, type, data, length, taken, true) || type != 6 || length != 8 ||
      taken > size)
    {
      return false;
    }
    const std::uint32_t matClass = this->U32(data) & 0xff;
    const std::uint32_t nzmax = this->U32(data + 4);
    p += taken;
    size -= taken;
    // dimensions
    if (!this->Tag(p, size, type, data, length, taken, true) || type != 5 || length < 8 ||
      length % 4 != 0 || taken > size)
    {
      return false;
    }
    double elements = 1.0;
    const double columns =
      length >= 8 ? static_cast<double>(static_cast<std::int32_t>(this->U32(data + 4))) : 1.0;
    for (std::size_t d = 0; d < length / 4; ++d)
    {
      elements *= static_cast<double>(static_cast<std::int32_t>(this->U32(data + 4 * d)));
    }
    if (elements < 0.0)
    {
      return false;
    }
    p += taken;
    size -= taken;
    // name
    if (!this->Tag(p, size, type, data, length, taken, true) || taken > size)
    {
      return false;
    }
    p += taken;
    size -= taken;
    if (matClass == 1 || matClass == 2 || matClass == 3)
    {
      return this->Members(p, size, elements, matClass, depth, why);
    }
    if (matClass == 5)
    {
      // sparse (not a QSM field): libmatio reads row indices (int32), column offsets (int32,
      // one per column and one more) and values, and allocates what they and nzmax claim, so
      // all three must be there and fit in the bytes present
      why = "a sparse variable claims more than its bytes hold";
      if (static_cast<double>(nzmax) * 4.0 > static_cast<double>(matrixBytes))
      {
        return false;
      }
      for (int part = 0; part < 3; ++part)
      {
        if (!this->Tag(p, size, type, data, length, taken, true) || taken > size ||
          (part < 2 && type != 5) || (part == 1 && static_cast<double>(length / 4) < columns + 1.0))
        {
          return false;
        }
        p += taken;
        size -= taken;
      }
      why.clear();
      return true;
    }
    // numeric and char: the data must hold every element
    if (!this->Tag(p, size, type, data, length, taken, true))
    {
      return false;
    }
    const std::size_t typeSize = TypeSize(type);
    if (typeSize == 0 || elements > static_cast<double>(length / typeSize))
    {
      why = "a variable claims more values than its data holds";
      return false;
    }
    why.clear();
    return true;
  }
};

} // namespace

bool IsQSMMatFileName(const std::string& fileName)
{
  if (fileName.size() < 4)
  {
    return false;
  }
  std::string ext = fileName.substr(fileName.size() - 4);
  std::transform(ext.begin(),
    ext.end(),
    ext.begin(),
    [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext == ".mat";
}

bool ReadQSMMatFile(const std::string& fileName, QSMTable& table, std::string& error)
{
  table = QSMTable{};
  std::string bytes;
  if (!ReadWholeRegularFile(fileName, bytes, error))
  {
    return false;
  }
  bool hdf5 = false;
  std::string why;
  if (!MatStructureCheck().Run(bytes, hdf5, why))
  {
    error = fileName + ": not a valid MATLAB .mat file: " + why;
    return false;
  }
  MatFile mat(Mat_Open(fileName.c_str(), MAT_ACC_RDONLY));
  if (!mat)
  {
    error = fileName + ": not a MATLAB .mat file (MAT 5, 7 or 7.3) that libmatio can open";
    return false;
  }
  CylinderColumns columns;
  std::vector<std::string> warnings;
  // The structure check bounds what a MAT 5/7 file's headers may claim; a MAT 7.3 file's
  // headers (HDF5) are only compared with its size, variable by variable.
  const double fileBytes = static_cast<double>(bytes.size());
  bytes = std::string();
  for (const char* name : { "QSM", "Rad", "Len", "Sta", "Axe", "CPar", "CExt", "BoC" })
  {
    if (hdf5 && !PlausibleSize(mat.get(), name, fileBytes, fileName, error))
    {
      return false;
    }
  }
  MatVar qsm(Mat_VarRead(mat.get(), "QSM"));
  if (qsm)
  {
    // TreeQSM 2.3 and later: QSM(k).cylinder.radius, ...
    if (qsm->class_type != MAT_C_STRUCT || Elements(qsm.get()) == 0)
    {
      error = fileName + ": the variable QSM is not a struct of TreeQSM models";
      return false;
    }
    const std::size_t models = Elements(qsm.get());
    if (models > 1)
    {
      warnings.push_back(fileName + ": QSM holds " + std::to_string(models) +
        " models of the tree; the first, QSM(1), is read");
    }
    matvar_t* cylinder = FieldOf(qsm.get(), "cylinder", 0);
    if (!cylinder || cylinder->class_type != MAT_C_STRUCT || Elements(cylinder) == 0)
    {
      error = fileName + ": QSM(1).cylinder is missing or not a struct";
      return false;
    }
    const char* const names[8] = {
      "radius", "length", "start", "axis", "parent", "extension", "branch", "BranchOrder"
    };
    const auto find = [cylinder](const char* name) -> const matvar_t*
    { return FieldOf(cylinder, name, 0); };
    if (!ReadColumns(find, fileName + ": QSM(1).cylinder.", names, false, columns, error))
    {
      return false;
    }
  }
  else
  {
    // TreeQSM 2.0: the cylinder table as plain variables.
    const char* const names[8] = { "Rad", "Len", "Sta", "Axe", "CPar", "CExt", "BoC", "" };
    std::vector<MatVar> held;
    const auto find = [&mat, &held](const char* name) -> const matvar_t*
    {
      matvar_t* var = Mat_VarRead(mat.get(), name);
      if (var)
      {
        held.emplace_back(var);
      }
      return var;
    };
    if (!find("Rad"))
    {
      error = fileName +
        ": no TreeQSM model: neither a struct QSM (TreeQSM 2.3+) nor the variables Rad, Len, "
        "Sta, Axe, CPar (TreeQSM 2.0)";
      return false;
    }
    held.clear();
    if (!ReadColumns(find, fileName + ": ", names, true, columns, error))
    {
      return false;
    }
  }
  const std::string text = AsTreeQSMText(columns);
  QSMReadOptions options;
  options.Format = QSMFormat::TreeQSMText;
  if (!ParseQSMBuffer(text.data(), text.size(), fileName, options, table, error))
  {
    return false;
  }
  table.Format = QSMFormat::TreeQSMMat;
  table.Warnings.insert(table.Warnings.begin(), warnings.begin(), warnings.end());
  return true;
}

namespace
{
/// A column vector (n x 1) or an n x 3 array of class `type` holding `values` (converted).
template<typename T>
matvar_t* NewNumeric(const char* name,
  matio_classes classType,
  matio_types dataType,
  const std::vector<double>& values,
  std::size_t rows,
  std::size_t columns,
  int flags = 0)
{
  std::vector<T> typed(values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    typed[i] = static_cast<T>(values[i]);
  }
  std::size_t dims[2] = { rows, columns };
  // MAT_F_DONT_COPY_DATA is not used: the struct takes copies, freed with it.
  return Mat_VarCreate(name, classType, dataType, 2, dims, typed.data(), flags);
}
} // namespace

bool WriteQSMMatFile(const QSMTable& table, const std::string& path, bool hdf5, std::string& error)
{
  const std::size_t n = table.Cylinders.size();
  if (n == 0)
  {
    error = path + ": no cylinders to write";
    return false;
  }
  // Row numbers from 1, as TreeQSM's: the table's ids in row order.
  std::vector<std::pair<long long, std::size_t>> rowOf;
  rowOf.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    rowOf.emplace_back(table.Cylinders[i].Id, i + 1);
  }
  std::sort(rowOf.begin(), rowOf.end());
  const auto row = [&rowOf](long long id) -> double
  {
    const auto it =
      std::lower_bound(rowOf.begin(), rowOf.end(), std::make_pair(id, std::size_t(0)));
    return it != rowOf.end() && it->first == id ? static_cast<double>(it->second) : 0.0;
  };
  std::vector<double> radius(n), length(n), start(3 * n), axis(3 * n), parent(n), extension(n),
    branch(n), order(n), added(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const QSMCylinder& c = table.Cylinders[i];
    const glm::dvec3 d = c.End - c.Start;
    const double l = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    radius[i] = c.Radius;
    length[i] = l;
    for (int k = 0; k < 3; ++k)
    {
      start[k * n + i] = c.Start[k];
      axis[k * n + i] = l > 0.0 ? d[k] / l : 0.0;
    }
    parent[i] = c.Parent < 0 ? 0.0 : row(c.Parent);
    extension[i] = c.Extension < 0 ? 0.0 : row(c.Extension);
    branch[i] = static_cast<double>(std::max<long long>(c.Branch, 0));
    order[i] = static_cast<double>(std::max(c.BranchOrder, 0));
    added[i] = c.Added ? 1.0 : 0.0;
  }
  std::vector<matvar_t*> fields = { NewNumeric<double>(
                                      "radius", MAT_C_DOUBLE, MAT_T_DOUBLE, radius, n, 1),
    NewNumeric<double>("length", MAT_C_DOUBLE, MAT_T_DOUBLE, length, n, 1),
    NewNumeric<double>("start", MAT_C_DOUBLE, MAT_T_DOUBLE, start, n, 3),
    NewNumeric<double>("axis", MAT_C_DOUBLE, MAT_T_DOUBLE, axis, n, 3),
    NewNumeric<std::uint32_t>("parent", MAT_C_UINT32, MAT_T_UINT32, parent, n, 1),
    NewNumeric<std::uint32_t>("extension", MAT_C_UINT32, MAT_T_UINT32, extension, n, 1) };
  if (table.HasBranches && table.HasOrders)
  {
    fields.push_back(NewNumeric<std::uint32_t>("branch", MAT_C_UINT32, MAT_T_UINT32, branch, n, 1));
    fields.push_back(
      NewNumeric<std::uint8_t>("BranchOrder", MAT_C_UINT8, MAT_T_UINT8, order, n, 1));
  }
  fields.push_back(
    NewNumeric<std::uint8_t>("added", MAT_C_UINT8, MAT_T_UINT8, added, n, 1, MAT_F_LOGICAL));
  std::vector<const char*> names;
  for (matvar_t* f : fields)
  {
    names.push_back(f ? f->name : "");
  }
  std::size_t one[2] = { 1, 1 };
  names.push_back(nullptr); // the field list ends with a null
  MatVar cylinder(Mat_VarCreateStruct2("cylinder", 2, one, names.data()));
  bool ok = static_cast<bool>(cylinder);
  for (std::size_t f = 0; f < fields.size(); ++f)
  {
    // once set, the struct owns the field; one not set is freed here
    const bool set =
      ok && fields[f] && !Mat_VarSetStructFieldByName(cylinder.get(), names[f], 0, fields[f]);
    if (!set && fields[f])
    {
      Mat_VarFree(fields[f]);
    }
    ok = ok && set;
  }
  const char* qsmFields[] = { "cylinder", nullptr };
  MatVar qsm(ok ? Mat_VarCreateStruct2("QSM", 2, one, qsmFields) : nullptr);
  ok = ok && qsm && !Mat_VarSetStructFieldByName(qsm.get(), "cylinder", 0, cylinder.release());
  if (!ok)
  {
    error = path + ": cannot build the QSM struct";
    return false;
  }
  MatFile mat(Mat_CreateVer(path.c_str(), nullptr, hdf5 ? MAT_FT_MAT73 : MAT_FT_MAT5));
  if (!mat)
  {
    error = path + ": cannot create the file";
    return false;
  }
  if (Mat_VarWrite(mat.get(), qsm.get(), MAT_COMPRESSION_ZLIB) != 0)
  {
    error = path + ": cannot write the QSM struct";
    return false;
  }
  return true;
}

} // namespace treeremodel
