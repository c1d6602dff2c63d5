// SPDX-License-Identifier: BSD-3-Clause
#include "QSMMatFile.h"

#include <matio.h>

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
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

/// Element i of a real numeric (or logical) array as a double; false for any other class.
bool NumericValues(const matvar_t* var, std::vector<double>& out)
{
  const std::size_t n = Elements(var);
  out.assign(n, 0.0);
  if (n == 0)
  {
    return true;
  }
  if (!var->data || var->isComplex)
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
  char buffer[32];
  const int written = std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  text.append(buffer, static_cast<std::size_t>(std::max(written, 0)));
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
  struct stat st;
  if (::stat(fileName.c_str(), &st) != 0)
  {
    error = fileName + ": cannot open the file";
    return false;
  }
  if (!S_ISREG(st.st_mode))
  {
    error = fileName + ": not a regular file";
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
    matvar_t* cylinder = Mat_VarGetStructFieldByName(qsm.get(), "cylinder", 0);
    if (!cylinder || cylinder->class_type != MAT_C_STRUCT || Elements(cylinder) == 0)
    {
      error = fileName + ": QSM(1).cylinder is missing or not a struct";
      return false;
    }
    const char* const names[8] = {
      "radius", "length", "start", "axis", "parent", "extension", "branch", "BranchOrder"
    };
    const auto find = [cylinder](const char* name) -> const matvar_t*
    { return Mat_VarGetStructFieldByName(cylinder, name, 0); };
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
