// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeForestReader.h"

#include "vtkCompositeDataSet.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkQSMReader.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXfrogReader.h"

#include "TreeArrayNames.h"
#include "TreeDataValidation.h"
#include "TreeFilterMessages.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

vtkStandardNewMacro(vtkTreeForestReader);

namespace
{
namespace fs = std::filesystem;
namespace names = treeremodel::arrays;

std::string Lower(std::string text)
{
  std::transform(text.begin(),
    text.end(),
    text.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string Trim(const std::string& text)
{
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos)
  {
    return std::string();
  }
  return text.substr(first, text.find_last_not_of(" \t\r\n") - first + 1);
}

/// The line without its `#` comment, trimmed.
std::string Content(const std::string& line)
{
  return Trim(line.substr(0, line.find('#')));
}

std::vector<std::string> SplitComma(const std::string& line)
{
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;)
  {
    const auto comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string::npos)
    {
      return fields;
    }
    start = comma + 1;
  }
}

bool ParseFinite(const std::string& text, double& value)
{
  if (text.empty())
  {
    return false;
  }
  char* end = nullptr;
  errno = 0;
  value = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(value);
}

bool IsTreeFile(const fs::path& path)
{
  const std::string ext = Lower(path.extension().string());
  return ext == ".obj" || ext == ".csv" || ext == ".txt" || ext == ".mat" || ext == ".vtp";
}

/// A .csv whose first line that is not a comment starts with the column `file`.
bool IsPlacementTable(const fs::path& path)
{
  if (Lower(path.extension().string()) != ".csv")
  {
    return false;
  }
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
  {
    const std::string content = Content(line);
    if (!content.empty())
    {
      return Lower(SplitComma(content).front()) == "file";
    }
  }
  return false;
}

/// One tree of the forest, as its list names it.
struct Entry
{
  std::string Path;  // the tree file
  std::string Where; // "list:line", or the path for a directory's file
  std::string Name;
  bool Placed = false;
  double Matrix[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
  std::string Error; // the row itself is bad
};

/// One distinct file, read once.
struct Source
{
  vtkSmartPointer<vtkPolyData> Tree;
  vtkSmartPointer<vtkPolyData> Leaves;
  std::string Error;
  std::vector<std::string> Warnings;
  vtkIdType Id = 0;
};

/// Row-major translate * rotate(about `axis` by `degrees`) * scale.
void PlacementMatrix(const double t[3], double degrees, double scale, int axis, double m[16])
{
  const double a = degrees * 3.14159265358979323846 / 180.0;
  const double c = std::cos(a), s = std::sin(a);
  double r[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
  const int i = (axis + 1) % 3, j = (axis + 2) % 3; // the plane turned, right-handed
  r[i][i] = c;
  r[i][j] = -s;
  r[j][i] = s;
  r[j][j] = c;
  for (int row = 0; row < 3; ++row)
  {
    for (int col = 0; col < 3; ++col)
    {
      m[4 * row + col] = scale * r[row][col];
    }
    m[4 * row + 3] = t[row];
  }
  m[12] = m[13] = m[14] = 0.0;
  m[15] = 1.0;
}

bool ReadLines(const fs::path& path, std::vector<std::string>& lines)
{
  std::ifstream in(path);
  if (!in)
  {
    return false;
  }
  std::string line;
  while (std::getline(in, line))
  {
    lines.push_back(line);
  }
  return !in.bad();
}

/// A file named by a list or table: relative to the list's folder.
fs::path Resolve(const fs::path& list, const std::string& file)
{
  const fs::path path(file);
  return path.is_absolute() ? path : list.parent_path() / path;
}

Source ReadSource(const std::string& file)
{
  Source source;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
  {
    source.Error = "no such tree file '" + file + "'";
    return source;
  }
  const std::string ext = Lower(fs::path(file).extension().string());
  vtkSmartPointer<vtkAlgorithm> reader;
  if (ext == ".obj")
  {
    auto xfrog = vtkSmartPointer<vtkXfrogReader>::New();
    xfrog->SetFileName(file.c_str());
    reader = xfrog;
  }
  else if (ext == ".vtp")
  {
    std::string unreadable;
    if (!treeremodel::CheckVtpStructure(file, unreadable))
    {
      source.Error = unreadable; // a form that would crash VTK 9.1's XML reader
      return source;
    }
    auto xml = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    xml->SetFileName(file.c_str());
    reader = xml;
  }
  else
  {
    auto qsm = vtkSmartPointer<vtkQSMReader>::New();
    qsm->SetFileName(file.c_str());
    reader = qsm;
  }
  vtkNew<treeremodel::MessageRecorder> collector;
  collector->Watch(reader);
  const int ok = reader->GetExecutive()->Update();
  source.Warnings = collector->Warnings;
  auto* tree = vtkPolyData::SafeDownCast(reader->GetOutputDataObject(0));
  if (!ok || !collector->Errors.empty() || !tree)
  {
    source.Error = collector->Errors.empty() ? "cannot read " + file : collector->Errors.front();
    return source;
  }
  if (ext == ".vtp")
  {
    std::string invalid;
    if (!tree->GetFieldData()->GetAbstractArray(names::FaceBones))
    {
      source.Error = file + " is not a remodelled tree (no FaceBones)";
      return source;
    }
    if (!treeremodel::ValidateRemodelledTree(tree, treeremodel::AllTreeParts, invalid))
    {
      source.Error = file + ": not a valid remodelled tree: " + invalid;
      return source;
    }
  }
  source.Tree = vtkSmartPointer<vtkPolyData>::New();
  source.Tree->ShallowCopy(tree);
  source.Leaves = vtkSmartPointer<vtkPolyData>::New();
  if (reader->GetNumberOfOutputPorts() > 1)
  {
    source.Leaves->ShallowCopy(reader->GetOutputDataObject(1));
  }
  return source;
}

/// ApplyPlacement: the points (and active normals) of a deep copy of their own, moved.
void Bake(vtkPolyData* data, const double m[16])
{
  if (!data->GetPoints())
  {
    return;
  }
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(data->GetNumberOfPoints());
  for (vtkIdType i = 0; i < data->GetNumberOfPoints(); ++i)
  {
    double p[3], q[3];
    data->GetPoint(i, p);
    for (int r = 0; r < 3; ++r)
    {
      q[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
    }
    points->SetPoint(i, q);
  }
  data->SetPoints(points);
  if (vtkDataArray* normals = data->GetPointData()->GetNormals())
  {
    vtkSmartPointer<vtkDataArray> turned =
      vtkSmartPointer<vtkDataArray>::Take(normals->NewInstance());
    turned->DeepCopy(normals);
    for (vtkIdType i = 0; i < turned->GetNumberOfTuples(); ++i)
    {
      double n[3], t[3];
      normals->GetTuple(i, n);
      for (int r = 0; r < 3; ++r)
      {
        t[r] = m[4 * r] * n[0] + m[4 * r + 1] * n[1] + m[4 * r + 2] * n[2];
      }
      vtkMath::Normalize(t);
      turned->SetTuple(i, t);
    }
    data->GetPointData()->SetNormals(turned);
  }
  data->GetFieldData()->RemoveArray(names::TreePlacement);
}

template<typename ArrayT>
vtkSmartPointer<ArrayT> OneValue(const char* name, int components = 1)
{
  auto array = vtkSmartPointer<ArrayT>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(1);
  return array;
}

/// A directory's tree files (not its placement tables), sorted by name.
bool DirectoryEntries(const fs::path& root, std::vector<Entry>& entries, std::string& error)
{
  std::error_code ec;
  std::vector<fs::path> files;
  for (const auto& item : fs::directory_iterator(root, ec))
  {
    if (item.is_regular_file(ec) && IsTreeFile(item.path()) && !IsPlacementTable(item.path()))
    {
      files.push_back(item.path());
    }
  }
  if (ec)
  {
    error = "Cannot list the directory " + root.string() + ": " + ec.message();
    return false;
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files)
  {
    Entry entry;
    entry.Path = file.string();
    entry.Where = entry.Path;
    entry.Name = file.stem().string();
    entries.push_back(entry);
  }
  return true;
}

/// The columns a placement table's header names; false if one it needs is missing.
bool TableColumns(const std::vector<std::string>& fields,
  const std::string& where,
  std::map<std::string, std::size_t>& column,
  std::string& error)
{
  for (std::size_t c = 0; c < fields.size(); ++c)
  {
    column[Lower(fields[c])] = c;
  }
  for (const char* needed : { "file", "x", "y", "z" })
  {
    if (!column.count(needed))
    {
      error = where + ": the placement table's header has no column '" + needed +
        "' (it needs file, x, y, z; rotation and scale are optional)";
      return false;
    }
  }
  return true;
}

/// One row of a placement table; a bad row keeps its Error (the tree fails, not the table).
Entry TableRow(const fs::path& root,
  const std::vector<std::string>& fields,
  std::map<std::string, std::size_t>& column,
  int row,
  const std::string& where,
  int upAxis)
{
  Entry entry;
  entry.Where = where;
  const std::string file = fields.size() > column["file"] ? fields[column["file"]] : "";
  entry.Name = (file.empty() ? root.stem().string() : fs::path(file).stem().string()) + "#" +
    std::to_string(row);
  entry.Path = file.empty() ? std::string() : Resolve(root, file).string();
  entry.Placed = true;
  double values[5] = { 0.0, 0.0, 0.0, 0.0, 1.0 };
  const char* const keys[5] = { "x", "y", "z", "rotation", "scale" };
  if (file.empty())
  {
    entry.Error = "the row names no file";
  }
  for (int k = 0; k < 5 && entry.Error.empty(); ++k)
  {
    if (!column.count(keys[k]))
    {
      continue; // rotation and scale are optional
    }
    const std::size_t c = column[keys[k]];
    const std::string text = c < fields.size() ? fields[c] : std::string();
    if (!ParseFinite(text, values[k]))
    {
      entry.Error = std::string("bad number '") + text + "' in column " + keys[k];
    }
    else if (k == 4 && !(values[k] > 0.0))
    {
      entry.Error = "scale " + text + " is not positive";
    }
  }
  PlacementMatrix(values, values[3], values[4], upAxis, entry.Matrix);
  return entry;
}

/// A list file's trees (one a line) or a placement table's rows.
bool ListOrTableEntries(const fs::path& root,
  int upAxis,
  std::vector<Entry>& entries,
  std::string& error)
{
  const bool table = IsPlacementTable(root);
  std::vector<std::string> lines;
  if (!ReadLines(root, lines))
  {
    error = "Cannot read " + root.string();
    return false;
  }
  std::map<std::string, std::size_t> column; // the table's, from its header
  bool header = table;
  int row = 0;
  for (std::size_t n = 0; n < lines.size(); ++n)
  {
    const std::string content = Content(lines[n]);
    if (content.empty())
    {
      continue;
    }
    const std::string where = root.string() + ":" + std::to_string(n + 1);
    if (!table)
    {
      Entry entry;
      entry.Path = Resolve(root, content).string();
      entry.Where = where;
      entry.Name = fs::path(content).stem().string();
      entries.push_back(entry);
      continue;
    }
    const std::vector<std::string> fields = SplitComma(content);
    if (header)
    {
      header = false;
      if (!TableColumns(fields, where, column, error))
      {
        return false;
      }
      continue;
    }
    entries.push_back(TableRow(root, fields, column, ++row, where, upAxis));
  }
  return true;
}

/// The trees FileName names, in block order (see the class doc).
bool ListEntries(const fs::path& root, int upAxis, std::vector<Entry>& entries, std::string& error)
{
  std::error_code ec;
  if (fs::is_directory(root, ec))
  {
    return DirectoryEntries(root, entries, error);
  }
  if (IsPlacementTable(root) || !IsTreeFile(root))
  {
    return ListOrTableEntries(root, upAxis, entries, error);
  }
  Entry entry;
  entry.Path = root.string();
  entry.Where = entry.Path;
  entry.Name = root.stem().string();
  entries.push_back(entry);
  return true;
}

/// Block i's tree and leaves: shallow copies of its source's, with field data of their own.
void PlantTree(const Entry& entry,
  const Source& source,
  int i,
  bool applyPlacement,
  vtkPolyData* tree,
  vtkPolyData* treeLeaves)
{
  // Instances share the source's points, cells and arrays; the field data is their own.
  tree->ShallowCopy(source.Tree);
  vtkNew<vtkFieldData> fields;
  fields->ShallowCopy(source.Tree->GetFieldData());
  tree->SetFieldData(fields);
  auto treeId = OneValue<vtkIdTypeArray>(names::ForestTreeId);
  treeId->SetValue(0, i);
  auto sourceId = OneValue<vtkIdTypeArray>(names::TreeSourceId);
  sourceId->SetValue(0, source.Id);
  auto sourcePath = OneValue<vtkStringArray>(names::TreeSource);
  sourcePath->SetValue(0, entry.Path);
  fields->AddArray(treeId);
  fields->AddArray(sourceId);
  fields->AddArray(sourcePath);
  if (entry.Placed)
  {
    auto placement = OneValue<vtkDoubleArray>(names::TreePlacement, 16);
    std::copy(entry.Matrix, entry.Matrix + 16, placement->GetPointer(0));
    fields->AddArray(placement);
  }
  if (entry.Placed && applyPlacement)
  {
    Bake(tree, entry.Matrix);
  }
  treeLeaves->ShallowCopy(source.Leaves);
  vtkNew<vtkFieldData> leafFields;
  leafFields->ShallowCopy(source.Leaves->GetFieldData());
  for (vtkAbstractArray* array : { static_cast<vtkAbstractArray*>(treeId),
         static_cast<vtkAbstractArray*>(sourceId),
         static_cast<vtkAbstractArray*>(sourcePath) })
  {
    leafFields->AddArray(array);
  }
  if (entry.Placed)
  {
    leafFields->AddArray(fields->GetAbstractArray(names::TreePlacement));
  }
  treeLeaves->SetFieldData(leafFields);
  if (entry.Placed && applyPlacement)
  {
    Bake(treeLeaves, entry.Matrix);
  }
}

/// Every block named, and blocks [first, last) read (each source once) and planted; the
/// number planted. Warnings, progress and abort go through `owner`.
int LoadEntries(vtkAlgorithm* owner,
  const std::vector<Entry>& entries,
  int first,
  int last,
  bool applyPlacement,
  vtkPartitionedDataSetCollection* trees,
  vtkPartitionedDataSetCollection* leaves,
  std::map<std::string, Source>& sources,
  std::vector<std::string>& failures)
{
  const int total = static_cast<int>(entries.size());
  trees->SetNumberOfPartitionedDataSets(static_cast<unsigned int>(total));
  leaves->SetNumberOfPartitionedDataSets(static_cast<unsigned int>(total));
  int loaded = 0;
  for (int i = 0; i < total; ++i)
  {
    const Entry& entry = entries[i];
    for (vtkPartitionedDataSetCollection* forest : { trees, leaves })
    {
      forest->SetPartitionedDataSet(static_cast<unsigned int>(i), vtkNew<vtkPartitionedDataSet>());
      forest->GetMetaData(static_cast<unsigned int>(i))
        ->Set(vtkCompositeDataSet::NAME(), entry.Name.c_str());
    }
    if (i < first || i >= last)
    {
      continue;
    }
    if (!entry.Error.empty())
    {
      failures.push_back(entry.Where + ": " + entry.Error);
      continue;
    }
    auto found = sources.find(entry.Path);
    if (found == sources.end())
    {
      Source source = ReadSource(entry.Path);
      source.Id = static_cast<vtkIdType>(sources.size());
      for (const auto& warning : source.Warnings)
      {
        vtkWarningWithObjectMacro(owner, << entry.Path << ": " << warning);
      }
      found = sources.emplace(entry.Path, std::move(source)).first;
    }
    const Source& source = found->second;
    if (!source.Error.empty())
    {
      failures.push_back(entry.Where + ": " + source.Error);
      continue;
    }
    vtkNew<vtkPolyData> tree;
    vtkNew<vtkPolyData> treeLeaves;
    PlantTree(entry, source, i, applyPlacement, tree, treeLeaves);
    trees->SetPartition(static_cast<unsigned int>(i), 0, tree);
    leaves->SetPartition(static_cast<unsigned int>(i), 0, treeLeaves);
    ++loaded;
    owner->UpdateProgress(static_cast<double>(i - first + 1) / std::max(1, last - first));
    if (owner->GetAbortExecute())
    {
      break;
    }
  }
  return loaded;
}
} // namespace

//------------------------------------------------------------------------------
vtkTreeForestReader::vtkTreeForestReader()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(2);
}

//------------------------------------------------------------------------------
vtkTreeForestReader::~vtkTreeForestReader()
{
  this->SetFileName(nullptr);
}

//------------------------------------------------------------------------------
bool vtkTreeForestReader::IsForest(const char* path)
{
  if (!path || !*path)
  {
    return false;
  }
  std::error_code ec;
  const fs::path file(path);
  return fs::is_directory(file, ec) || IsPlacementTable(file) || !IsTreeFile(file);
}

//------------------------------------------------------------------------------
vtkPartitionedDataSetCollection* vtkTreeForestReader::GetLeavesOutput()
{
  return vtkPartitionedDataSetCollection::SafeDownCast(this->GetOutputDataObject(1));
}

//------------------------------------------------------------------------------
int vtkTreeForestReader::RequestInformation(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  for (int port = 0; port < outputVector->GetNumberOfInformationObjects(); ++port)
  {
    outputVector->GetInformationObject(port)->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkTreeForestReader::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  auto* output = vtkPartitionedDataSetCollection::GetData(outputVector, 0);
  auto* leavesOutput = vtkPartitionedDataSetCollection::GetData(outputVector, 1);
  output->Initialize();
  leavesOutput->Initialize();
  this->Failures.clear();
  this->NumberOfTrees = 0;
  this->NumberOfSources = 0;
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro(<< "No FileName.");
    return 0;
  }
  const fs::path root(this->FileName);
  std::error_code ec;
  if (!fs::exists(root, ec))
  {
    vtkErrorMacro(<< "No such forest: " << root.string());
    return 0;
  }
  std::vector<Entry> entries;
  std::string error;
  if (!ListEntries(root, this->UpAxis, entries, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }

  // This piece's share of the blocks.
  const int total = static_cast<int>(entries.size());
  int piece = 0, pieces = 1;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES()))
  {
    pieces = std::max(1, outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES()));
    piece = std::min(pieces - 1,
      std::max(0, outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())));
  }
  const int first = static_cast<int>(static_cast<long long>(total) * piece / pieces);
  const int last = static_cast<int>(static_cast<long long>(total) * (piece + 1) / pieces);

  std::map<std::string, Source> sources; // by path: each file read once
  std::vector<std::string> failures;
  const int loaded = LoadEntries(
    this, entries, first, last, this->ApplyPlacement, output, leavesOutput, sources, failures);
  this->NumberOfTrees = total;
  this->NumberOfSources = static_cast<int>(std::count_if(sources.begin(),
    sources.end(),
    [](const std::pair<const std::string, Source>& s) { return s.second.Error.empty(); }));
  this->Failures = failures;
  // A forest of which no tree loaded is no forest. Only a reader of the whole forest knows
  // (one piece of several may hold only the failed trees).
  const bool noneLoaded =
    pieces == 1 && loaded == 0 && !failures.empty() && !this->GetAbortExecute();
  for (const auto& failure : failures)
  {
    if (this->Strict)
    {
      vtkErrorMacro(<< "Tree failed (Strict): " << failure);
    }
    else if (noneLoaded)
    {
      vtkErrorMacro(<< "Tree failed: " << failure);
    }
    else
    {
      vtkWarningMacro(<< "Tree failed: " << failure);
    }
  }
  if (noneLoaded)
  {
    vtkErrorMacro(<< "No tree of the forest " << root.string() << " loaded: all " << total
                  << " failed");
  }
  if ((this->Strict && !failures.empty()) || noneLoaded)
  {
    output->Initialize();
    leavesOutput->Initialize();
    return 0;
  }
  auto failed = vtkSmartPointer<vtkStringArray>::New();
  failed->SetName(names::FailedTrees);
  for (const auto& failure : failures)
  {
    failed->InsertNextValue(failure);
  }
  auto up = OneValue<vtkIntArray>(names::ForestUpAxis);
  up->SetValue(0, this->UpAxis);
  for (vtkPartitionedDataSetCollection* forest : { output, leavesOutput })
  {
    forest->GetFieldData()->AddArray(failed);
    forest->GetFieldData()->AddArray(up);
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkTreeForestReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "UpAxis: " << this->UpAxis << "\n";
  os << indent << "Strict: " << (this->Strict ? "on" : "off") << "\n";
  os << indent << "ApplyPlacement: " << (this->ApplyPlacement ? "on" : "off") << "\n";
}
