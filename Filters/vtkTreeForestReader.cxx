// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeForestReader.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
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
#include "vtkSkeletonExtractor.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXfrogReader.h"

#include "SkeletonArrays.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"
#include "TreeFaceBones.h"
#include "TreeFilterMessages.h"

#include <algorithm>
#include <array>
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

/// One tree of a file: the whole file's data, or one tree split from it.
struct SourceTree
{
  vtkSmartPointer<vtkPolyData> Tree;
  vtkSmartPointer<vtkPolyData> Leaves;
};

/// One distinct file, read once.
struct Source
{
  std::vector<SourceTree> Trees; // one, unless the file was split into its trees
  std::string Error;
  std::vector<std::string> Warnings;
  vtkIdType FirstId = 0; // TreeSourceId of its first tree
};

/// A block of the forest: tree `Tree` of the `Count` the layout counted in the file entry
/// `Entry` names.
struct Block
{
  int Entry = 0;
  int Tree = 0;
  int Count = 1;
  std::string Name;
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

/// A copy of every array of `in` that `out` lacks, tuple i from `in`'s tuple from[i].
void CopyMissingArrays(vtkFieldData* in, vtkFieldData* out, const std::vector<vtkIdType>& from)
{
  for (int a = 0; a < in->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* array = in->GetAbstractArray(a);
    if (!array || !array->GetName() || out->GetAbstractArray(array->GetName()))
    {
      continue;
    }
    auto copy = vtkSmartPointer<vtkAbstractArray>::Take(array->NewInstance());
    copy->SetName(array->GetName());
    copy->SetNumberOfComponents(array->GetNumberOfComponents());
    copy->SetNumberOfTuples(static_cast<vtkIdType>(from.size()));
    for (std::size_t i = 0; i < from.size(); ++i)
    {
      copy->SetTuple(static_cast<vtkIdType>(i), from[i], array);
    }
    out->AddArray(copy);
  }
}

/// The indices whose entry in `map` is kept (not negative).
std::vector<vtkIdType> Kept(const std::vector<int>& map)
{
  std::vector<vtkIdType> kept;
  for (std::size_t i = 0; i < map.size(); ++i)
  {
    if (map[i] >= 0)
    {
      kept.push_back(static_cast<vtkIdType>(i));
    }
  }
  return kept;
}

/// The QSM's tables of one tree into `out`: per branch and per cylinder (their bone
/// renumbered) the tree's rows; the rest of `in` not in `out` (LevelNames, QSMOrigin...) shared.
void SliceQSMTables(vtkFieldData* in,
  vtkFieldData* out,
  const std::vector<int>& branchOf,
  const std::vector<int>& boneOf)
{
  vtkNew<vtkFieldData> perBranch;
  for (const char* name :
    { names::QSMBranchId, names::QSMBranchOrder, names::QSMBranchFirstCylinderId })
  {
    vtkAbstractArray* array = in->GetAbstractArray(name);
    if (array && array->GetNumberOfTuples() == static_cast<vtkIdType>(branchOf.size()))
    {
      perBranch->AddArray(array);
    }
  }
  vtkNew<vtkFieldData> perCylinder;
  std::vector<vtkIdType> cylinders;
  vtkDataArray* cylinderBone = in->GetArray(names::QSMCylinderBone);
  if (cylinderBone)
  {
    for (vtkIdType c = 0; c < cylinderBone->GetNumberOfTuples(); ++c)
    {
      const double bone = cylinderBone->GetComponent(c, 0);
      if (bone >= 0 && bone < static_cast<double>(boneOf.size()) &&
        boneOf[static_cast<std::size_t>(bone)] >= 0)
      {
        cylinders.push_back(c);
      }
    }
    for (const char* name : { names::QSMCylinderIds, names::QSMCylinderBone })
    {
      vtkAbstractArray* array = in->GetAbstractArray(name);
      if (array && array->GetNumberOfTuples() == cylinderBone->GetNumberOfTuples())
      {
        perCylinder->AddArray(array);
      }
    }
  }
  vtkNew<vtkFieldData> sliced;
  CopyMissingArrays(perBranch, sliced, Kept(branchOf));
  CopyMissingArrays(perCylinder, sliced, cylinders);
  if (vtkDataArray* bones = sliced->GetArray(names::QSMCylinderBone))
  {
    for (vtkIdType c = 0; c < bones->GetNumberOfTuples(); ++c)
    {
      bones->SetComponent(c, 0, boneOf[static_cast<std::size_t>(bones->GetComponent(c, 0))]);
    }
  }
  for (int a = 0; a < sliced->GetNumberOfArrays(); ++a)
  {
    out->AddArray(sliced->GetAbstractArray(a));
  }
  for (int a = 0; a < in->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* array = in->GetAbstractArray(a);
    if (array->GetName() && !out->GetAbstractArray(array->GetName()) &&
      !perBranch->GetAbstractArray(array->GetName()) &&
      !perCylinder->GetAbstractArray(array->GetName()))
    {
      out->AddArray(array); // the whole file's: shared
    }
  }
}

/**
 * Tree `tree` of a skeleton of several (vtkQSMReader's with SeparateTrees) as a skeleton of
 * its own: its branches and bones in their order, renumbered from 0, tree 0, so
 * vtkTreeRemodeler takes it as a one-tree file. The other per-bone and per-joint arrays
 * (QSMCylinderId...) follow their bones, the QSM's per-branch and per-cylinder tables their
 * branches and bones; the rest of the field data (LevelNames, QSMOrigin...) is shared.
 */
vtkSmartPointer<vtkPolyData> SkeletonTree(vtkPolyData* input,
  const treeremodel::Skeleton& all,
  int tree)
{
  treeremodel::Skeleton one;
  one.NumTrees = 1;
  std::vector<int> branchOf(all.Branches.size(), -1), boneOf(all.Bones.size(), -1);
  std::vector<vtkIdType> oldBones;
  vtkDataArray* sourceIds = input->GetFieldData()->GetArray(names::BranchSourceId);
  for (std::size_t b = 0; b < all.Branches.size(); ++b)
  {
    const treeremodel::SkeletonBranch& branch = all.Branches[b];
    if (branch.Tree != tree)
    {
      continue;
    }
    branchOf[b] = static_cast<int>(one.Branches.size());
    one.Branches.push_back(branch);
    one.Branches.back().FirstBone = static_cast<int>(oldBones.size());
    one.Branches.back().InputIndex =
      sourceIds && sourceIds->GetNumberOfTuples() == static_cast<vtkIdType>(all.Branches.size())
      ? static_cast<int>(sourceIds->GetComponent(static_cast<vtkIdType>(b), 0))
      : branch.InputIndex;
    for (int k = 0; k < branch.NumBones; ++k)
    {
      boneOf[static_cast<std::size_t>(branch.FirstBone + k)] = static_cast<int>(oldBones.size());
      oldBones.push_back(branch.FirstBone + k);
    }
  }
  // Parents and attach bones lie in the same tree (the trees come from the hierarchy).
  auto remap = [](const std::vector<int>& map, int old) { return old >= 0 ? map[old] : -1; };
  for (treeremodel::SkeletonBranch& branch : one.Branches)
  {
    branch.Tree = 0;
    branch.Parent = remap(branchOf, branch.Parent);
    branch.AttachBone = remap(boneOf, branch.AttachBone);
    for (int& child : branch.Children)
    {
      child = remap(branchOf, child);
    }
    one.NumLevels = std::max(one.NumLevels, branch.Level + 1);
  }
  for (const vtkIdType old : oldBones)
  {
    treeremodel::Bone bone = all.Bones[static_cast<std::size_t>(old)];
    bone.Branch = branchOf[static_cast<std::size_t>(bone.Branch)];
    bone.ParentBone = remap(boneOf, bone.ParentBone);
    bone.Tree = 0;
    one.Bones.push_back(bone);
  }
  auto output = vtkSmartPointer<vtkPolyData>::New();
  treeremodel::SkeletonToPolyData(one, output);

  // Per bone and per joint: the old bone's cell and its end points.
  CopyMissingArrays(input->GetCellData(), output->GetCellData(), oldBones);
  std::vector<vtkIdType> pointFrom(static_cast<std::size_t>(output->GetNumberOfPoints()), 0);
  for (std::size_t i = 0; i < oldBones.size(); ++i)
  {
    vtkIdType n = 0, m = 0;
    const vtkIdType *oldEnds = nullptr, *newEnds = nullptr;
    input->GetCellPoints(oldBones[i], n, oldEnds);
    output->GetCellPoints(static_cast<vtkIdType>(i), m, newEnds);
    for (vtkIdType k = 0; k < std::min(n, m); ++k)
    {
      pointFrom[static_cast<std::size_t>(newEnds[k])] = oldEnds[k];
    }
  }
  CopyMissingArrays(input->GetPointData(), output->GetPointData(), pointFrom);

  SliceQSMTables(input->GetFieldData(), output->GetFieldData(), branchOf, boneOf);
  return output;
}

/// A skeleton's trees (TreeId) as skeletons of their own; one tree stays whole.
bool SplitSkeleton(const SourceTree& whole, std::vector<SourceTree>& trees, std::string& error)
{
  treeremodel::Skeleton all;
  if (!treeremodel::SkeletonFromPolyData(whole.Tree, all, error))
  {
    return false;
  }
  if (all.NumTrees <= 1)
  {
    trees.push_back(whole);
    return true;
  }
  for (int t = 0; t < all.NumTrees; ++t)
  {
    SourceTree tree;
    tree.Tree = SkeletonTree(whole.Tree, all, t);
    tree.Leaves = vtkSmartPointer<vtkPolyData>::New(); // a QSM has none
    trees.push_back(tree);
  }
  return true;
}

/// The polygons `cells` of `in` (polygons only) with their points, point and cell data.
vtkSmartPointer<vtkPolyData> SubsetPolygons(vtkPolyData* in, const std::vector<vtkIdType>& cells)
{
  std::vector<vtkIdType> pointOf(static_cast<std::size_t>(in->GetNumberOfPoints()), -1);
  std::vector<vtkIdType> pointFrom;
  vtkNew<vtkCellArray> polys;
  polys->AllocateEstimate(static_cast<vtkIdType>(cells.size()), 4);
  vtkCellArray* inPolys = in->GetPolys();
  std::vector<vtkIdType> ids;
  for (const vtkIdType c : cells)
  {
    vtkIdType n = 0;
    const vtkIdType* pts = nullptr;
    inPolys->GetCellAtId(c, n, pts);
    ids.resize(static_cast<std::size_t>(n));
    for (vtkIdType k = 0; k < n; ++k)
    {
      vtkIdType& mapped = pointOf[static_cast<std::size_t>(pts[k])];
      if (mapped < 0)
      {
        mapped = static_cast<vtkIdType>(pointFrom.size());
        pointFrom.push_back(pts[k]);
      }
      ids[static_cast<std::size_t>(k)] = mapped;
    }
    polys->InsertNextCell(n, ids.data());
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  if (in->GetPoints())
  {
    vtkNew<vtkPoints> points;
    points->SetDataType(in->GetPoints()->GetDataType());
    points->SetNumberOfPoints(static_cast<vtkIdType>(pointFrom.size()));
    for (std::size_t i = 0; i < pointFrom.size(); ++i)
    {
      points->GetData()->SetTuple(
        static_cast<vtkIdType>(i), pointFrom[i], in->GetPoints()->GetData());
    }
    out->SetPoints(points);
  }
  out->SetPolys(polys);
  CopyMissingArrays(in->GetPointData(), out->GetPointData(), pointFrom);
  CopyMissingArrays(in->GetCellData(), out->GetCellData(), cells);
  for (int attribute = 0; attribute < vtkDataSetAttributes::NUM_ATTRIBUTES; ++attribute)
  {
    for (vtkDataSetAttributes* data : { static_cast<vtkDataSetAttributes*>(in->GetPointData()),
           static_cast<vtkDataSetAttributes*>(in->GetCellData()) })
    {
      vtkAbstractArray* active = data->GetAbstractAttribute(attribute);
      vtkDataSetAttributes* target = data == in->GetPointData()
        ? static_cast<vtkDataSetAttributes*>(out->GetPointData())
        : static_cast<vtkDataSetAttributes*>(out->GetCellData());
      if (active && active->GetName())
      {
        target->SetActiveAttribute(active->GetName(), attribute);
      }
    }
  }
  return out;
}

/// Sets `name`'s values (an int array of `data`) through `map` (-1 stays -1).
void RenumberValues(vtkFieldData* data, const char* name, const std::vector<int>& map)
{
  vtkDataArray* array = data->GetArray(name);
  for (vtkIdType i = 0; array && i < array->GetNumberOfTuples(); ++i)
  {
    const double old = array->GetComponent(i, 0);
    array->SetComponent(i,
      0,
      old >= 0 && old < static_cast<double>(map.size()) ? map[static_cast<std::size_t>(old)] : -1);
  }
}

/// Squared distance from `p` to the box `b` (xmin, xmax, ...).
double BoxDistance2(const double p[3], const double b[6])
{
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k)
  {
    const double d = std::max({ b[2 * k] - p[k], 0.0, p[k] - b[2 * k + 1] });
    d2 += d * d;
  }
  return d2;
}

/// Each tree's leaves: a leaf (its LeafId's faces) goes with the tree of its first face's
/// branch, or, on no known branch, with the tree whose bounds lie nearest that face;
/// LeafId (compact again) and BranchId renumbered per tree.
void SplitLeaves(vtkPolyData* leaves,
  const std::vector<int>& treeOf,
  const std::vector<std::vector<int>>& branchOf,
  std::vector<SourceTree>& trees)
{
  vtkDataArray* leafId = leaves ? leaves->GetCellData()->GetArray(names::LeafId) : nullptr;
  vtkDataArray* leafBranch = leaves ? leaves->GetCellData()->GetArray(names::BranchId) : nullptr;
  if (!leafId || leaves->GetNumberOfCells() != leaves->GetNumberOfPolys())
  {
    for (SourceTree& tree : trees)
    {
      tree.Leaves = vtkSmartPointer<vtkPolyData>::New();
    }
    return;
  }
  std::vector<std::array<double, 6>> bounds(trees.size());
  for (std::size_t t = 0; t < trees.size(); ++t)
  {
    trees[t].Tree->GetBounds(bounds[t].data());
  }
  std::map<vtkIdType, int> treeOfLeaf;
  std::vector<std::vector<vtkIdType>> faces(trees.size());
  vtkCellArray* polys = leaves->GetPolys();
  for (vtkIdType c = 0; c < leaves->GetNumberOfCells(); ++c)
  {
    const auto leaf = static_cast<vtkIdType>(leafId->GetComponent(c, 0));
    auto found = treeOfLeaf.find(leaf);
    if (found == treeOfLeaf.end())
    {
      const double b = leafBranch ? leafBranch->GetComponent(c, 0) : -1.0;
      int t =
        b >= 0 && b < static_cast<double>(treeOf.size()) ? treeOf[static_cast<std::size_t>(b)] : -1;
      vtkIdType n = 0;
      const vtkIdType* pts = nullptr;
      polys->GetCellAtId(c, n, pts);
      if (t < 0 && n > 0)
      {
        double p[3];
        leaves->GetPoint(pts[0], p);
        double best = HUGE_VAL;
        for (std::size_t k = 0; k < trees.size(); ++k)
        {
          const double d2 = BoxDistance2(p, bounds[k].data());
          if (d2 < best)
          {
            best = d2;
            t = static_cast<int>(k);
          }
        }
      }
      found = treeOfLeaf.emplace(leaf, std::max(t, 0)).first;
    }
    faces[static_cast<std::size_t>(found->second)].push_back(c);
  }
  for (std::size_t t = 0; t < trees.size(); ++t)
  {
    trees[t].Leaves = SubsetPolygons(leaves, faces[t]);
    RenumberValues(trees[t].Leaves->GetCellData(), names::BranchId, branchOf[t]);
    std::map<double, vtkIdType> compact;
    vtkDataArray* ids = trees[t].Leaves->GetCellData()->GetArray(names::LeafId);
    for (vtkIdType c = 0; ids && c < ids->GetNumberOfTuples(); ++c)
    {
      const auto next = static_cast<vtkIdType>(compact.size());
      ids->SetComponent(c, 0, compact.emplace(ids->GetComponent(c, 0), next).first->second);
    }
  }
}

/// Each reader branch's tree (-1: left out of the skeleton), as vtkSkeletonExtractor (with
/// its defaults, as vtkTreeRemodeler's) assigns them; the number of trees, or -1 with `error`.
int TreesOfBranches(vtkPolyData* mesh,
  vtkIdType numBranches,
  std::vector<int>& treeOf,
  std::string& error)
{
  vtkNew<vtkSkeletonExtractor> extractor;
  extractor->SetInputData(mesh);
  vtkNew<treeremodel::MessageRecorder> messages;
  messages->Watch(extractor);
  extractor->Update();
  vtkPolyData* skeleton = extractor->GetOutput();
  vtkDataArray* source = skeleton->GetFieldData()->GetArray(names::BranchSourceId);
  vtkDataArray* tree = skeleton->GetFieldData()->GetArray(names::BranchTreeId);
  if (!messages->Errors.empty() || !source || !tree)
  {
    error =
      messages->Errors.empty() ? "the skeleton gives no BranchTreeId" : messages->Errors.front();
    return -1;
  }
  treeOf.assign(static_cast<std::size_t>(numBranches), -1);
  int numTrees = 0;
  for (vtkIdType b = 0; b < source->GetNumberOfTuples(); ++b)
  {
    const double id = source->GetComponent(b, 0);
    if (id >= 0 && id < static_cast<double>(numBranches))
    {
      treeOf[static_cast<std::size_t>(id)] = static_cast<int>(tree->GetComponent(b, 0));
      numTrees = std::max(numTrees, treeOf[static_cast<std::size_t>(id)] + 1);
    }
  }
  return numTrees;
}

/**
 * An Xfrog file's trees (vtkXfrogReader's port 0 and 1) as files of their own. Which tree a
 * branch belongs to is the skeleton's decision (vtkSkeletonExtractor's BranchTreeId: each
 * trunk starts a tree, a branch joins the tree of the branch it attaches to), so each
 * tree's branches are exactly those vtkTreeRemodeler would give that tree in the whole
 * file. Each tree gets its branches' faces, renumbered branch and section tables, and the
 * leaves of its branches (a leaf on no known branch: the tree whose bounds lie nearest).
 */
bool SplitMesh(const SourceTree& whole, std::vector<SourceTree>& trees, std::string& error)
{
  vtkPolyData* mesh = whole.Tree;
  vtkFieldData* fd = mesh->GetFieldData();
  vtkDataArray* levels = fd->GetArray(names::BranchLevel);
  vtkDataArray* offsets = fd->GetArray(names::BranchSectionOffset);
  vtkDataArray* faceBranch = mesh->GetCellData()->GetArray(names::BranchId);
  const vtkIdType numBranches = levels ? levels->GetNumberOfTuples() : 0;
  int trunks = 0;
  for (vtkIdType b = 0; b < numBranches; ++b)
  {
    trunks += levels->GetComponent(b, 0) == 0.0 ? 1 : 0;
  }
  if (trunks <= 1)
  {
    trees.push_back(whole); // one trunk, one tree (vtkSkeletonExtractor's rule)
    return true;
  }
  if (!offsets || offsets->GetNumberOfTuples() != numBranches + 1 || !faceBranch ||
    mesh->GetNumberOfCells() != mesh->GetNumberOfPolys())
  {
    error = "not vtkXfrogReader's branch tables (BranchLevel, BranchSectionOffset, BranchId)";
    return false;
  }
  std::vector<int> treeOf;
  const int numTrees = TreesOfBranches(mesh, numBranches, treeOf, error);
  if (numTrees < 0)
  {
    return false;
  }
  trees.resize(static_cast<std::size_t>(numTrees));
  std::vector<std::vector<int>> branchOf(
    trees.size(), std::vector<int>(static_cast<std::size_t>(numBranches), -1));
  std::vector<std::vector<vtkIdType>> kept(trees.size()), sections(trees.size());
  for (vtkIdType b = 0; b < numBranches; ++b)
  {
    const int t = treeOf[static_cast<std::size_t>(b)];
    if (t >= 0)
    {
      branchOf[static_cast<std::size_t>(t)][static_cast<std::size_t>(b)] =
        static_cast<int>(kept[static_cast<std::size_t>(t)].size());
      kept[static_cast<std::size_t>(t)].push_back(b);
      for (auto k = static_cast<vtkIdType>(offsets->GetComponent(b, 0));
           k < static_cast<vtkIdType>(offsets->GetComponent(b + 1, 0));
           ++k)
      {
        sections[static_cast<std::size_t>(t)].push_back(k);
      }
    }
  }
  std::vector<std::vector<vtkIdType>> faces(trees.size());
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
  {
    const double b = faceBranch->GetComponent(c, 0);
    if (b >= 0 && b < static_cast<double>(numBranches) && treeOf[static_cast<std::size_t>(b)] >= 0)
    {
      faces[static_cast<std::size_t>(treeOf[static_cast<std::size_t>(b)])].push_back(c);
    }
  }
  const vtkIdType numSections = static_cast<vtkIdType>(offsets->GetComponent(numBranches, 0));
  for (std::size_t t = 0; t < trees.size(); ++t)
  {
    SourceTree& one = trees[t];
    one.Tree = SubsetPolygons(mesh, faces[t]);
    RenumberValues(one.Tree->GetCellData(), names::BranchId, branchOf[t]);
    vtkNew<vtkFieldData> perBranch, perSection;
    for (int a = 0; a < fd->GetNumberOfArrays(); ++a)
    {
      vtkAbstractArray* array = fd->GetAbstractArray(a);
      if (array == offsets)
      {
        continue;
      }
      if (array->GetNumberOfTuples() == numBranches &&
        Lower(array->GetName() ? array->GetName() : "").rfind("branch", 0) == 0)
      {
        perBranch->AddArray(array);
      }
      else if (array->GetNumberOfTuples() == numSections &&
        Lower(array->GetName() ? array->GetName() : "").rfind("section", 0) == 0)
      {
        perSection->AddArray(array);
      }
    }
    vtkFieldData* out = one.Tree->GetFieldData();
    CopyMissingArrays(perBranch, out, kept[t]);
    CopyMissingArrays(perSection, out, sections[t]);
    RenumberValues(out, names::BranchPieceParent, branchOf[t]);
    auto newOffsets = vtkSmartPointer<vtkDataArray>::Take(offsets->NewInstance());
    newOffsets->SetName(offsets->GetName());
    newOffsets->SetNumberOfTuples(static_cast<vtkIdType>(kept[t].size()) + 1);
    double offset = 0.0;
    newOffsets->SetComponent(0, 0, 0.0);
    for (std::size_t k = 0; k < kept[t].size(); ++k)
    {
      offset += offsets->GetComponent(kept[t][k] + 1, 0) - offsets->GetComponent(kept[t][k], 0);
      newOffsets->SetComponent(static_cast<vtkIdType>(k) + 1, 0, offset);
    }
    out->AddArray(newOffsets);
    for (int a = 0; a < fd->GetNumberOfArrays(); ++a)
    {
      vtkAbstractArray* array = fd->GetAbstractArray(a);
      if (array->GetName() && !out->GetAbstractArray(array->GetName()))
      {
        out->AddArray(array); // the whole file's (LevelNames): shared
      }
    }
  }
  SplitLeaves(whole.Leaves, treeOf, branchOf, trees);
  return true;
}

/// Files that may hold several trees (a .vtp, a remodelled tree, stays one block).
bool IsSplittable(const std::string& file)
{
  const std::string ext = Lower(fs::path(file).extension().string());
  return ext != ".vtp";
}

Source ReadSource(const std::string& file, bool split)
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
    qsm->SeparateTreesOn(); // a forest's table may be a plot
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
    if (!treeremodel::IsRemodelledMesh(tree))
    {
      source.Error = file + " is not a remodelled tree (no cell FaceArea and point BoneIds)";
      return source;
    }
    if (!treeremodel::ValidateRemodelledTree(tree, treeremodel::AllTreeParts, invalid))
    {
      source.Error = file + ": not a valid remodelled tree: " + invalid;
      return source;
    }
  }
  SourceTree whole;
  whole.Tree = vtkSmartPointer<vtkPolyData>::New();
  whole.Tree->ShallowCopy(tree);
  whole.Leaves = vtkSmartPointer<vtkPolyData>::New();
  if (reader->GetNumberOfOutputPorts() > 1)
  {
    whole.Leaves->ShallowCopy(reader->GetOutputDataObject(1));
  }
  std::string error;
  if (!split || !IsSplittable(file))
  {
    source.Trees.push_back(whole);
  }
  else if (ext == ".obj" ? !SplitMesh(whole, source.Trees, error)
                         : !SplitSkeleton(whole, source.Trees, error))
  {
    source.Error = file + ": cannot split its trees: " + error;
    source.Trees.clear();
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

/// Block i's tree and leaves (unless `treeLeaves` is null): shallow copies of its source's,
/// with field data of their own (TreeSourceId `id`, TreeSource `label`).
void PlantTree(const Entry& entry,
  const SourceTree& source,
  vtkIdType id,
  const std::string& label,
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
  sourceId->SetValue(0, id);
  auto sourcePath = OneValue<vtkStringArray>(names::TreeSource);
  sourcePath->SetValue(0, label);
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
  if (!treeLeaves)
  {
    return; // the source's shared empty leaves (SharedNoLeaves)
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

/// Whether `data` holds nothing: a tree without leaves.
bool IsEmpty(vtkPolyData* data)
{
  return !data || (data->GetNumberOfPoints() == 0 && data->GetNumberOfCells() == 0);
}

/// The one empty leaf block that every instance of source tree `id` without leaves shares
/// (field data: its TreeSourceId and TreeSource), so a large stand holds one per source, not
/// one per instance.
vtkPolyData* SharedNoLeaves(std::map<vtkIdType, vtkSmartPointer<vtkPolyData>>& shared,
  vtkIdType id,
  const std::string& label)
{
  vtkSmartPointer<vtkPolyData>& leaves = shared[id];
  if (!leaves)
  {
    leaves = vtkSmartPointer<vtkPolyData>::New();
    auto sourceId = OneValue<vtkIdTypeArray>(names::TreeSourceId);
    sourceId->SetValue(0, id);
    auto sourcePath = OneValue<vtkStringArray>(names::TreeSource);
    sourcePath->SetValue(0, label);
    leaves->GetFieldData()->AddArray(sourceId);
    leaves->GetFieldData()->AddArray(sourcePath);
  }
  return leaves;
}

/// The file an entry names, read (and split) once; each of its trees a source id of its own.
const Source& SourceOf(vtkAlgorithm* owner,
  const Entry& entry,
  bool split,
  std::map<std::string, Source>& sources,
  std::map<std::string, vtkIdType>& ids,
  vtkIdType& nextId)
{
  auto found = sources.find(entry.Path);
  if (found == sources.end())
  {
    Source source = ReadSource(entry.Path, split);
    const auto reserved = ids.find(entry.Path);
    source.FirstId = reserved != ids.end() ? reserved->second : nextId;
    if (reserved == ids.end())
    {
      ids[entry.Path] = nextId;
      nextId += static_cast<vtkIdType>(std::max<std::size_t>(1, source.Trees.size()));
    }
    for (const auto& warning : source.Warnings)
    {
      vtkWarningWithObjectMacro(owner, << entry.Path << ": " << warning);
    }
    found = sources.emplace(entry.Path, std::move(source)).first;
  }
  return found->second;
}

/// What the tree-count cache knows a file by: its path, size and modification time; empty
/// where it cannot be looked at (then it is read).
std::string CountKey(const std::string& path)
{
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto time = ec ? fs::file_time_type() : fs::last_write_time(path, ec);
  return ec ? std::string()
            : path + "\n" + std::to_string(size) + "\n" +
      std::to_string(static_cast<long long>(time.time_since_epoch().count()));
}

/// The forest's blocks: one per entry, or with `split` one per tree of the entry's file. The
/// block count must be the same in every piece, so every such file is counted here: by its
/// count in `known` (an earlier update's, the same file unchanged), else by reading it. The
/// counts go to `counted`. Every file gets its source ids here, in entry order, so they are
/// the same in all pieces.
std::vector<Block> LayOutBlocks(vtkAlgorithm* owner,
  const std::vector<Entry>& entries,
  bool split,
  const std::map<std::string, int>& known,
  std::map<std::string, int>& counted,
  std::map<std::string, Source>& sources,
  std::map<std::string, vtkIdType>& ids,
  vtkIdType& nextId)
{
  std::vector<Block> blocks;
  for (std::size_t n = 0; n < entries.size(); ++n)
  {
    const Entry& entry = entries[n];
    std::size_t count = 1;
    if (split && entry.Error.empty() && IsSplittable(entry.Path) && !owner->GetAbortExecute())
    {
      const std::string key = CountKey(entry.Path);
      const auto cached = key.empty() ? known.end() : known.find(key);
      if (cached != known.end() && !sources.count(entry.Path))
      {
        // Counted before: read only by the pieces that hold its trees.
        count = static_cast<std::size_t>(cached->second);
        if (!ids.count(entry.Path))
        {
          ids[entry.Path] = nextId;
          nextId += static_cast<vtkIdType>(count);
        }
      }
      else
      {
        const Source& source = SourceOf(owner, entry, split, sources, ids, nextId);
        count = std::max<std::size_t>(1, source.Trees.size());
      }
      if (!key.empty())
      {
        counted[key] = static_cast<int>(count);
      }
      owner->UpdateProgress(0.5 * static_cast<double>(n + 1) / entries.size());
    }
    else if (entry.Error.empty() && !ids.count(entry.Path))
    {
      ids[entry.Path] = nextId++; // one tree: read by the piece that holds it
    }
    for (std::size_t k = 0; k < count; ++k)
    {
      Block block;
      block.Entry = static_cast<int>(n);
      block.Tree = static_cast<int>(k);
      block.Name = count > 1 ? entry.Name + "#tree" + std::to_string(k) : entry.Name;
      block.Count = static_cast<int>(count);
      blocks.push_back(block);
    }
  }
  return blocks;
}

/// Every block named, and blocks [first, last) read (each source once) and planted; the
/// number planted. Warnings, progress and abort go through `owner`.
int LoadBlocks(vtkAlgorithm* owner,
  const std::vector<Entry>& entries,
  const std::vector<Block>& blocks,
  int first,
  int last,
  bool split,
  bool applyPlacement,
  vtkPartitionedDataSetCollection* trees,
  vtkPartitionedDataSetCollection* leaves,
  std::map<std::string, Source>& sources,
  std::map<std::string, vtkIdType>& ids,
  vtkIdType& nextId,
  std::vector<std::string>& failures)
{
  const int total = static_cast<int>(blocks.size());
  trees->SetNumberOfPartitionedDataSets(static_cast<unsigned int>(total));
  leaves->SetNumberOfPartitionedDataSets(static_cast<unsigned int>(total));
  const double start = split ? 0.5 : 0.0;
  std::map<vtkIdType, vtkSmartPointer<vtkPolyData>> noLeaves; // by TreeSourceId
  int loaded = 0;
  for (int i = 0; i < total; ++i)
  {
    const Entry& entry = entries[static_cast<std::size_t>(blocks[i].Entry)];
    for (vtkPartitionedDataSetCollection* forest : { trees, leaves })
    {
      forest->SetPartitionedDataSet(static_cast<unsigned int>(i), vtkNew<vtkPartitionedDataSet>());
      forest->GetMetaData(static_cast<unsigned int>(i))
        ->Set(vtkCompositeDataSet::NAME(), blocks[i].Name.c_str());
    }
    if (i < first || i >= last || owner->GetAbortExecute())
    {
      continue; // another piece's tree, or aborted: named, with no partition
    }
    if (!entry.Error.empty())
    {
      failures.push_back(entry.Where + ": " + entry.Error);
      continue;
    }
    const Source& source = SourceOf(owner, entry, split, sources, ids, nextId);
    if (!source.Error.empty())
    {
      failures.push_back(entry.Where + ": " + source.Error);
      continue;
    }
    if (source.Trees.empty())
    {
      failures.push_back(entry.Where + ": no tree in " + entry.Path);
      continue;
    }
    if (source.Trees.size() != static_cast<std::size_t>(blocks[i].Count))
    {
      // Counted by an earlier update, then changed within its file system's time resolution.
      failures.push_back(entry.Where + ": " + entry.Path + " changed while the forest was read (" +
        std::to_string(source.Trees.size()) + " trees, " + std::to_string(blocks[i].Count) +
        " counted)");
      continue;
    }
    const auto k = static_cast<std::size_t>(blocks[i].Tree);
    const vtkIdType id = source.FirstId + static_cast<vtkIdType>(k);
    const std::string label =
      source.Trees.size() > 1 ? entry.Path + "#tree" + std::to_string(k) : entry.Path;
    const bool leafless = IsEmpty(source.Trees[k].Leaves);
    vtkNew<vtkPolyData> tree;
    vtkSmartPointer<vtkPolyData> treeLeaves = leafless
      ? vtkSmartPointer<vtkPolyData>(SharedNoLeaves(noLeaves, id, label))
      : vtkSmartPointer<vtkPolyData>::New();
    PlantTree(
      entry, source.Trees[k], id, label, i, applyPlacement, tree, leafless ? nullptr : treeLeaves);
    trees->SetPartition(static_cast<unsigned int>(i), 0, tree);
    leaves->SetPartition(static_cast<unsigned int>(i), 0, treeLeaves);
    ++loaded;
    owner->UpdateProgress(
      start + (1.0 - start) * static_cast<double>(i - first + 1) / std::max(1, last - first));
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
  this->NumberOfSourceFiles = 0;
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

  std::map<std::string, Source> sources; // by path: each file read once
  std::map<std::string, vtkIdType> ids;  // by path: the TreeSourceId of its first tree
  vtkIdType nextId = 0;
  std::map<std::string, int> counted;
  const std::vector<Block> blocks =
    LayOutBlocks(this, entries, this->SplitTrees, this->TreeCounts, counted, sources, ids, nextId);
  this->TreeCounts = counted; // this forest's files only

  // This piece's share of the blocks.
  const int total = static_cast<int>(blocks.size());
  int piece = 0, pieces = 1;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES()))
  {
    pieces = std::max(1, outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES()));
    piece = std::min(pieces - 1,
      std::max(0, outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())));
  }
  const int first = static_cast<int>(static_cast<long long>(total) * piece / pieces);
  const int last = static_cast<int>(static_cast<long long>(total) * (piece + 1) / pieces);

  std::vector<std::string> failures;
  const int loaded = LoadBlocks(this,
    entries,
    blocks,
    first,
    last,
    this->SplitTrees,
    this->ApplyPlacement,
    output,
    leavesOutput,
    sources,
    ids,
    nextId,
    failures);
  this->NumberOfTrees = total;
  this->NumberOfSources = 0;
  this->NumberOfSourceFiles = 0;
  for (const auto& source : sources)
  {
    this->NumberOfSources += static_cast<int>(source.second.Trees.size());
    this->NumberOfSourceFiles += source.second.Error.empty() ? 1 : 0;
  }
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
  os << indent << "SplitTrees: " << (this->SplitTrees ? "on" : "off") << "\n";
}
