// SPDX-License-Identifier: BSD-3-Clause
#include "QSMTable.h"

#include <fast_float/fast_float.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <sys/stat.h>

namespace treeremodel
{
namespace
{

using namespace qsm; // the column roles index the rows

/// Role names as QSMReadOptions::Columns spells them.
constexpr std::array<const char*, NumberOfRoles> RoleNames = { "id",
  "parent",
  "startX",
  "startY",
  "startZ",
  "endX",
  "endY",
  "endZ",
  "axisX",
  "axisY",
  "axisZ",
  "length",
  "radius",
  "branch",
  "branchOrder",
  "extension",
  "added" };

/// Header names each role answers to, normalised (lower case, no blanks, '_' or '.'):
/// SimpleForest's `parentID`, rTwig's `parent`/`start_x`, aRchi's `parent_ID`/`radius_cyl`.
const std::vector<std::vector<std::string>>& QSMColumnAliases()
{
  static const std::vector<std::vector<std::string>> aliases = { { "id", "cylid", "cylinderid" },
    { "parentid", "parent", "parentcylinderid" },
    { "startx", "startpointx" },
    { "starty", "startpointy" },
    { "startz", "startpointz" },
    { "endx", "endpointx" },
    { "endy", "endpointy" },
    { "endz", "endpointz" },
    { "axisx" },
    { "axisy" },
    { "axisz" },
    { "length", "cyllength", "lengthcyl" },
    { "radius", "radiuscyl", "cylradius" },
    { "branchid", "branch", "axisid" },
    { "branchorder", "branchingorder", "order" },
    { "extensionid", "extension" },
    { "added" } };
  return aliases;
}

std::string Normalise(const std::string& name)
{
  std::string out;
  for (const char c : name)
  {
    if (c != ' ' && c != '\t' && c != '_' && c != '.' && c != '"' && c != '\'' && c != '\r')
    {
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    }
  }
  return out;
}

struct Field
{
  const char* Begin;
  const char* End;
  bool Empty() const { return this->Begin == this->End; }
  std::string Text() const { return std::string(this->Begin, this->End); }
};

/// Splits [begin, end) at `delimiter` (0: runs of blanks), trimming blanks and quotes.
void Split(const char* begin, const char* end, char delimiter, std::vector<Field>& fields)
{
  fields.clear();
  auto trim = [](const char* b, const char* e)
  {
    while (b < e && (*b == ' ' || *b == '\t' || *b == '"' || *b == '\r'))
    {
      ++b;
    }
    while (e > b && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '"' || e[-1] == '\r'))
    {
      --e;
    }
    return Field{ b, e };
  };
  if (delimiter == 0)
  {
    const char* p = begin;
    while (p < end)
    {
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\r'))
      {
        ++p;
      }
      const char* start = p;
      while (p < end && *p != ' ' && *p != '\t' && *p != '\r')
      {
        ++p;
      }
      if (p > start)
      {
        fields.push_back(trim(start, p));
      }
    }
    return;
  }
  const char* start = begin;
  for (const char* p = begin;; ++p)
  {
    if (p == end || *p == delimiter)
    {
      fields.push_back(trim(start, p));
      if (p == end)
      {
        break;
      }
      start = p + 1;
    }
  }
}

bool IsMissing(const Field& f)
{
  const std::string t = Normalise(f.Text());
  return t.empty() || t == "na" || t == "nan" || t == "null";
}

/// A number (missing values give NaN and true); false for anything else.
bool ParseNumber(const Field& f, double& value)
{
  const char* b = f.Begin;
  if (b < f.End && *b == '+')
  {
    ++b; // fast_float rejects a leading '+'
  }
  const auto result = fast_float::from_chars(b, f.End, value);
  if (b < f.End && result.ec == std::errc() && result.ptr == f.End)
  {
    return true;
  }
  value = std::numeric_limits<double>::quiet_NaN();
  return IsMissing(f); // the rare case: only now a string is made
}

struct Line
{
  const char* Begin;
  const char* End;
  std::size_t Number;
};

/// Lines that hold data or a header: not blank, not a '#' comment.
std::vector<Line> ContentLines(const char* data, std::size_t size)
{
  std::vector<Line> lines;
  const char* p = data;
  const char* end = data + size;
  std::size_t number = 0;
  while (p < end)
  {
    const char* eol =
      static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    const char* lineEnd = eol ? eol : end;
    ++number;
    const char* q = p;
    while (q < lineEnd && (*q == ' ' || *q == '\t' || *q == '\r'))
    {
      ++q;
    }
    if (q < lineEnd && *q != '#')
    {
      lines.push_back({ p, lineEnd, number });
    }
    p = eol ? eol + 1 : end;
  }
  return lines;
}

constexpr double MaxMagnitude = 1e30;

std::string Where(const std::string& file, std::size_t line)
{
  return file + ":" + std::to_string(line) + ": ";
}

std::string Num(double v)
{
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

/// Applies QSMReadOptions::Columns to `columns` (a column index per role, -1 if none).
bool ApplyColumnNames(const std::string& spec,
  const std::vector<std::string>& header,
  std::array<int, NumberOfRoles>& columns,
  std::string& error)
{
  std::stringstream pairs(spec);
  std::string pair;
  while (std::getline(pairs, pair, ','))
  {
    if (Normalise(pair).empty())
    {
      continue;
    }
    const auto eq = pair.find('=');
    if (eq == std::string::npos)
    {
      error = "column names: '" + pair + "' is not role=column";
      return false;
    }
    const std::string role = Normalise(pair.substr(0, eq));
    const std::string column = Normalise(pair.substr(eq + 1));
    int r = 0;
    while (r < NumberOfRoles && Normalise(RoleNames[r]) != role)
    {
      ++r;
    }
    if (r == NumberOfRoles)
    {
      error = "column names: unknown role '" + pair.substr(0, eq) + "'";
      return false;
    }
    if (!column.empty() && std::all_of(column.begin(), column.end(), ::isdigit))
    {
      columns[r] = std::stoi(column) - 1;
      continue;
    }
    const auto it = std::find(header.begin(), header.end(), column);
    if (it == header.end())
    {
      error = "column names: no column '" + pair.substr(eq + 1) + "' in the header";
      return false;
    }
    columns[r] = static_cast<int>(it - header.begin());
  }
  return true;
}

/// How a table's rows read: the delimiter, the header, and the column of each role.
struct TableLayout
{
  char Delimiter = 0; ///< 0: runs of blanks
  bool HasHeader = false;
  std::vector<std::string> Header; ///< normalised names
  std::size_t NumColumns = 0;
  std::array<int, NumberOfRoles> Columns; ///< -1: none
  QSMFormat Format = QSMFormat::Named;
  bool RowIds = false;  ///< TreeQSM without an id column: the row is the id
  bool HasEnd = false;  ///< end points, else axis and length
  std::size_t Line = 0; ///< the first line's number
};

/// The delimiter and the header from the first content line.
void ReadFirstLine(const Line& first, TableLayout& layout)
{
  const std::string firstText(first.Begin, first.End);
  layout.Line = first.Number;
  layout.Delimiter = firstText.find(',') != std::string::npos ? ','
    : firstText.find(';') != std::string::npos                ? ';'
    : firstText.find('\t') != std::string::npos               ? '\t'
                                                              : 0;
  std::vector<Field> fields;
  Split(first.Begin, first.End, layout.Delimiter, fields);
  for (const Field& f : fields)
  {
    double v;
    layout.HasHeader = layout.HasHeader || (!ParseNumber(f, v) && !IsMissing(f));
  }
  if (layout.HasHeader)
  {
    for (const Field& f : fields)
    {
      layout.Header.push_back(Normalise(f.Text()));
    }
  }
  layout.NumColumns = fields.size();
}

/// Columns from the header's names (and the format they suggest), or TreeQSM's fixed layout
/// for a table of ten or more unnamed columns.
void AssignColumns(TableLayout& layout)
{
  auto& columns = layout.Columns;
  const auto& header = layout.Header;
  columns.fill(-1);
  layout.Format = QSMFormat::Named;
  if (layout.HasHeader)
  {
    const auto& aliases = QSMColumnAliases();
    for (int r = 0; r < NumberOfRoles; ++r)
    {
      for (const std::string& alias : aliases[r])
      {
        const auto it = std::find(header.begin(), header.end(), alias);
        if (columns[r] < 0 && it != header.end())
        {
          columns[r] = static_cast<int>(it - header.begin());
        }
      }
    }
    const auto has = [&header](const char* n)
    { return std::find(header.begin(), header.end(), n) != header.end(); };
    layout.Format = has("cylid") && has("parentid")     ? QSMFormat::ARchi
      : has("id") && (has("parentid") || has("parent")) ? QSMFormat::SimpleForest
                                                        : QSMFormat::Named;
  }
  else if (layout.NumColumns >= 10)
  {
    layout.Format = QSMFormat::TreeQSMText;
    // TreeQSM 2.0 writes 14 columns (position in branch, then added); 2.4 puts mad and
    // SurfCov between them and UnmodRadius after (17).
    const int treeQSM[] = { Radius,
      Length,
      StartX,
      StartY,
      StartZ,
      AxisX,
      AxisY,
      AxisZ,
      Parent,
      Extension,
      Branch,
      BranchOrder };
    for (int c = 0; c < static_cast<int>(std::min<std::size_t>(layout.NumColumns, 12)); ++c)
    {
      columns[treeQSM[c]] = c;
    }
    if (layout.NumColumns >= 14)
    {
      columns[Added] = layout.NumColumns >= 16 ? 15 : 13;
    }
  }
}

/// The format asked for must be the one found; the column names given replace the found.
bool ApplyReadOptions(const QSMReadOptions& options,
  const std::string& fileName,
  TableLayout& layout,
  std::string& error)
{
  if (options.Format != QSMFormat::Automatic && options.Format != QSMFormat::Named &&
    options.Format != layout.Format)
  {
    error = fileName + ":" + std::to_string(layout.Line) + ": not a " +
      QSMFormatName(options.Format) + " table (" +
      (layout.HasHeader ? "its header reads as " + std::string(QSMFormatName(layout.Format))
                        : std::string("no header")) +
      ")";
    return false;
  }
  if (!options.Columns.empty())
  {
    if (!ApplyColumnNames(options.Columns, layout.Header, layout.Columns, error))
    {
      error = Where(fileName, layout.Line) + error;
      return false;
    }
    if (layout.Format != QSMFormat::TreeQSMText || layout.HasHeader)
    {
      layout.Format = layout.HasHeader ? layout.Format : QSMFormat::Named;
    }
  }
  return true;
}

/// The minimum: id (TreeQSM: the row), parent, radius, start, and end or axis + length; and
/// no column past the table's.
bool CheckColumns(const std::string& fileName, TableLayout& layout, std::string& error)
{
  const auto& columns = layout.Columns;
  layout.RowIds = layout.Format == QSMFormat::TreeQSMText && columns[Id] < 0;
  layout.HasEnd = columns[EndX] >= 0 && columns[EndY] >= 0 && columns[EndZ] >= 0;
  const bool hasAxis =
    columns[AxisX] >= 0 && columns[AxisY] >= 0 && columns[AxisZ] >= 0 && columns[Length] >= 0;
  std::string missing;
  for (const int r : { Id, Parent, Radius, StartX, StartY, StartZ })
  {
    if (columns[r] < 0 && !(r == Id && layout.RowIds))
    {
      missing += std::string(missing.empty() ? "" : ", ") + RoleNames[r];
    }
  }
  if (!layout.HasEnd && !hasAxis)
  {
    missing +=
      std::string(missing.empty() ? "" : ", ") + "endX/endY/endZ (or axisX/Y/Z and length)";
  }
  if (!missing.empty())
  {
    error = Where(fileName, layout.Line) + "no " + missing + " column" +
      (layout.HasHeader ? " in the header" : "") +
      " (name the columns, e.g. id=ID,parent=parentID,radius=r,...)";
    return false;
  }
  for (int c : columns)
  {
    if (c >= static_cast<int>(layout.NumColumns))
    {
      error = Where(fileName, layout.Line) + "column " + std::to_string(c + 1) +
        " named, but the table has " + std::to_string(layout.NumColumns) + " columns";
      return false;
    }
  }
  return true;
}

using RowValues = std::array<double, NumberOfRoles>;

/// A row's value per role (NaN where missing or without a column).
bool ReadRowValues(const Line& line,
  const std::string& fileName,
  const TableLayout& layout,
  std::vector<Field>& fields,
  RowValues& value,
  std::string& error)
{
  Split(line.Begin, line.End, layout.Delimiter, fields);
  if (fields.size() != layout.NumColumns)
  {
    error = Where(fileName, line.Number) + std::to_string(fields.size()) + " fields, expected " +
      std::to_string(layout.NumColumns) + " (as on line " + std::to_string(layout.Line) + ")";
    return false;
  }
  for (int r = 0; r < NumberOfRoles; ++r)
  {
    const int column = layout.Columns[r];
    value[r] = std::numeric_limits<double>::quiet_NaN();
    if (column >= 0 && !ParseNumber(fields[column], value[r]))
    {
      error = Where(fileName, line.Number) + RoleNames[r] + " '" + fields[column].Text() +
        "' is not a number";
      return false;
    }
  }
  return true;
}

/// The cylinder's integer fields: id (or its row), parent, branch, order, extension.
bool ReadRowLinks(const RowValues& value,
  std::size_t row,
  const std::string& fileName,
  const Line& line,
  const TableLayout& layout,
  QSMCylinder& c,
  std::string& error)
{
  const auto integral = [&](int r, long long missingValue, long long& out) -> bool
  {
    const double v = value[r];
    if (std::isnan(v))
    {
      out = missingValue;
      return true;
    }
    if (v != std::floor(v) || std::fabs(v) > 9.007199254740992e15)
    {
      error = Where(fileName, line.Number) + RoleNames[r] + " " + Num(v) + " is not an integer";
      return false;
    }
    out = static_cast<long long>(v);
    return true;
  };
  if (layout.RowIds)
  {
    c.Id = static_cast<long long>(row);
  }
  else if (std::isnan(value[Id]))
  {
    error = Where(fileName, line.Number) + "the cylinder has no id";
    return false;
  }
  long long order = -1;
  if (!(layout.RowIds || integral(Id, 0, c.Id)) || !integral(Parent, -1, c.Parent) ||
    !integral(Branch, -1, c.Branch) || !integral(BranchOrder, -1, order) ||
    !integral(Extension, -1, c.Extension))
  {
    return false;
  }
  c.BranchOrder = static_cast<int>(std::max<long long>(-1, std::min<long long>(order, 1 << 20)));
  return true;
}

/// The cylinder's start, end and radius: finite, within what float holds, of some length.
bool ReadRowGeometry(const RowValues& value,
  const std::string& cylinder,
  const TableLayout& layout,
  QSMCylinder& c,
  std::string& error)
{
  // The mesh and the GPU work in float: far past any tree, values stop being numbers there.
  for (int r = StartX; r <= Radius; ++r)
  {
    if (std::isfinite(value[r]) && std::fabs(value[r]) > MaxMagnitude)
    {
      error =
        cylinder + RoleNames[r] + " " + Num(value[r]) + " is beyond the +-1e30 a table may hold";
      return false;
    }
  }
  c.Start = glm::dvec3(value[StartX], value[StartY], value[StartZ]);
  if (!std::isfinite(c.Start.x) || !std::isfinite(c.Start.y) || !std::isfinite(c.Start.z))
  {
    error = cylinder + "start is not a finite point";
    return false;
  }
  const double length = value[Length];
  if (layout.Columns[Length] >= 0 && !(std::isfinite(length) && length > 0.0) &&
    !(layout.HasEnd && std::isnan(length)))
  {
    error = cylinder + "length " + Num(length) + " (must be positive and finite)";
    return false;
  }
  if (layout.HasEnd)
  {
    c.End = glm::dvec3(value[EndX], value[EndY], value[EndZ]);
  }
  else
  {
    const glm::dvec3 axis(value[AxisX], value[AxisY], value[AxisZ]);
    const double norm = glm::length(axis);
    if (!std::isfinite(norm) || norm == 0.0)
    {
      error = cylinder + "axis is not a finite, non-zero direction";
      return false;
    }
    c.End = c.Start + axis * (length / norm);
  }
  if (!std::isfinite(c.End.x) || !std::isfinite(c.End.y) || !std::isfinite(c.End.z))
  {
    error = cylinder + "end is not a finite point";
    return false;
  }
  const double span = glm::distance(c.Start, c.End);
  if (!(span > 0.0) || !std::isfinite(span))
  {
    error = cylinder + "zero length (start and end coincide)";
    return false;
  }
  c.Radius = value[Radius];
  if (!std::isnan(c.Radius) && !(std::isfinite(c.Radius) && c.Radius > 0.0))
  {
    error = cylinder + "radius " + Num(c.Radius) + " (must be positive and finite)";
    return false;
  }
  return true;
}

/// Ids are unique; the "none" link is -1, or 0 where no cylinder is 0 (aRchi and TreeQSM
/// count from 1).
bool ResolveIds(QSMTable& table, std::string& error)
{
  std::vector<std::pair<long long, std::size_t>> ids(table.Cylinders.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
  {
    ids[i] = { table.Cylinders[i].Id, i };
  }
  std::sort(ids.begin(), ids.end());
  for (std::size_t i = 1; i < ids.size(); ++i)
  {
    if (ids[i].first == ids[i - 1].first)
    {
      const QSMCylinder& c = table.Cylinders[ids[i].second];
      error = Where(table.FileName, c.Line) + "cylinder " + std::to_string(c.Id) +
        ": id already used on line " + std::to_string(table.Cylinders[ids[i - 1].second].Line);
      return false;
    }
  }
  const bool hasZero = !ids.empty() &&
    std::binary_search(ids.begin(),
      ids.end(),
      std::pair<long long, std::size_t>(0, 0),
      [](const auto& a, const auto& b) { return a.first < b.first; });
  for (QSMCylinder& c : table.Cylinders)
  {
    if (c.Parent == 0 && !hasZero)
    {
      c.Parent = -1;
    }
    if (c.Extension == 0 && !hasZero)
    {
      c.Extension = -1;
    }
  }
  return true;
}
} // namespace

const char* QSMFormatName(QSMFormat format)
{
  switch (format)
  {
    case QSMFormat::SimpleForest:
      return "SimpleForest/rTwig CSV";
    case QSMFormat::ARchi:
      return "aRchi CSV";
    case QSMFormat::TreeQSMText:
      return "TreeQSM text";
    case QSMFormat::Named:
      return "CSV with named columns";
    case QSMFormat::TreeQSMMat:
      return "TreeQSM .mat";
    default:
      return "automatic";
  }
}

bool ParseQSMBuffer(const char* data,
  std::size_t size,
  const std::string& fileName,
  const QSMReadOptions& options,
  QSMTable& table,
  std::string& error)
{
  table = QSMTable{};
  table.FileName = fileName;
  if (size >= 3 && static_cast<unsigned char>(data[0]) == 0xEF &&
    static_cast<unsigned char>(data[1]) == 0xBB && static_cast<unsigned char>(data[2]) == 0xBF)
  {
    data += 3; // a UTF-8 byte order mark (spreadsheets write one)
    size -= 3;
  }
  const std::vector<Line> lines = ContentLines(data, size);
  if (lines.empty())
  {
    error = fileName + ": empty file: no cylinders";
    return false;
  }
  TableLayout layout;
  ReadFirstLine(lines.front(), layout);
  AssignColumns(layout);
  if (!ApplyReadOptions(options, fileName, layout, error) || !CheckColumns(fileName, layout, error))
  {
    return false;
  }
  table.Format = layout.Format;
  table.HasBranches = layout.Columns[Branch] >= 0;
  table.HasOrders = layout.Columns[BranchOrder] >= 0;
  table.HasExtensions = layout.Columns[Extension] >= 0;

  // One cylinder a row.
  const std::size_t firstRow = layout.HasHeader ? 1 : 0;
  table.Cylinders.reserve(lines.size() - firstRow);
  std::vector<Field> fields;
  RowValues value;
  for (std::size_t i = firstRow; i < lines.size(); ++i)
  {
    const Line& line = lines[i];
    QSMCylinder c;
    c.Line = line.Number;
    if (!ReadRowValues(line, fileName, layout, fields, value, error) ||
      !ReadRowLinks(value, i - firstRow + 1, fileName, line, layout, c, error) ||
      !ReadRowGeometry(value,
        Where(fileName, line.Number) + "cylinder " + std::to_string(c.Id) + ": ",
        layout,
        c,
        error))
    {
      return false;
    }
    table.MissingRadii += std::isnan(c.Radius) ? 1 : 0;
    c.Added = !std::isnan(value[Added]) && value[Added] != 0.0;
    // TreeQSM numbers from 1: 0 means none.
    if (layout.Format == QSMFormat::TreeQSMText && c.Extension == 0)
    {
      c.Extension = -1;
    }
    table.Cylinders.push_back(c);
  }
  if (table.Cylinders.empty())
  {
    error = fileName + ": no cylinders (only a header)";
    return false;
  }
  if (!ResolveIds(table, error))
  {
    return false;
  }
  if (table.MissingRadii > 0)
  {
    table.Warnings.push_back(fileName + ": " + std::to_string(table.MissingRadii) +
      " cylinder(s) without a radius: their widths follow Expression 1 or their neighbours");
  }
  return true;
}

bool ReadWholeRegularFile(const std::string& fileName, std::string& bytes, std::string& error)
{
  bytes.clear();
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
  std::ifstream in(fileName, std::ios::binary);
  if (!in)
  {
    error = fileName + ": cannot open the file";
    return false;
  }
  bytes.assign(static_cast<std::size_t>(st.st_size), '\0');
  in.read(&bytes[0], static_cast<std::streamsize>(bytes.size()));
  if (static_cast<std::size_t>(in.gcount()) != bytes.size())
  {
    error = fileName + ": cannot read the file";
    return false;
  }
  return true;
}

bool ReadQSMFile(const std::string& fileName,
  const QSMReadOptions& options,
  QSMTable& table,
  std::string& error)
{
  table = QSMTable{};
  std::string text;
  return ReadWholeRegularFile(fileName, text, error) &&
    ParseQSMBuffer(text.data(), text.size(), fileName, options, table, error);
}

} // namespace treeremodel
