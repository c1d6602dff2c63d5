// SPDX-License-Identifier: BSD-3-Clause
#include "TreeDataValidation.h"

#include "BoneAnimation.h"
#include "TreeArrayNames.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkLZ4DataCompressor.h"
#include "vtkLZMADataCompressor.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkType.h"
#include "vtkXMLDataElement.h"
#include "vtkXMLDataParser.h"
#include "vtkZLibDataCompressor.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <type_traits>
#include <vector>

namespace treeremodel
{
namespace
{
const char* const WeighterHint = "run vtkSkinWeighter first";
const char* const WrapperHint = "run vtkBranchWrapper first";
const char* const LeafHint = "run vtkLeafAttacher first";

// Values as a reader would write them: 1000000, -1, nan, 0.5 (indices exactly, others to
// float precision).
std::string Number(double value)
{
  if (value == std::floor(value) && std::fabs(value) < 1e18)
  {
    return std::to_string(static_cast<long long>(value));
  }
  std::ostringstream out;
  out.precision(9);
  out << value;
  return out.str();
}

std::string Plural(vtkIdType n, const char* one, const char* many)
{
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string TupleText(vtkDataArray* array, vtkIdType tuple, int components)
{
  std::string text = "(";
  for (int c = 0; c < components; ++c)
  {
    text += (c ? ", " : "") + Number(array->GetComponent(tuple, c));
  }
  return text + ")";
}

// An integer in [first, end); NaN is none.
bool IsIndex(double value, double first, double end)
{
  return value >= first && value < end && value == std::floor(value);
}

// The first tuple with a non-finite value among its first `components`, or -1. Float and
// double arrays are read in place: points and per-face tables can be large.
vtkIdType FirstNonFinite(vtkDataArray* array, int components)
{
  const vtkIdType n = array->GetNumberOfTuples();
  const int stride = array->GetNumberOfComponents();
  components = std::min(components, stride);
  auto scan = [&](const auto* values) -> vtkIdType
  {
    for (vtkIdType i = 0; i < n; ++i)
    {
      for (int c = 0; c < components; ++c)
      {
        if (!std::isfinite(values[i * stride + c]))
        {
          return i;
        }
      }
    }
    return -1;
  };
  if (auto* floats = vtkFloatArray::FastDownCast(array))
  {
    return scan(floats->GetPointer(0));
  }
  if (auto* doubles = vtkDoubleArray::FastDownCast(array))
  {
    return scan(doubles->GetPointer(0));
  }
  if (array->GetDataType() != VTK_FLOAT && array->GetDataType() != VTK_DOUBLE)
  {
    return -1; // integers are finite
  }
  for (vtkIdType i = 0; i < n; ++i)
  {
    for (int c = 0; c < components; ++c)
    {
      if (!std::isfinite(array->GetComponent(i, c)))
      {
        return i;
      }
    }
  }
  return -1;
}

// `what` names the tuple, e.g. "FaceArea of face": "FaceArea of face 3 is not finite (nan)".
bool AllFinite(vtkDataArray* array, int components, const std::string& what, std::string& error)
{
  const vtkIdType bad = FirstNonFinite(array, components);
  if (bad < 0)
  {
    return true;
  }
  error = what + " " + std::to_string(bad) + " is not finite " +
    TupleText(array, bad, std::min(components, array->GetNumberOfComponents()));
  return false;
}

// Every value must be an integer in [first, end); `describe(tuple, value)` says why not.
template<typename Describe>
bool AllIndices(vtkDataArray* array,
  double first,
  double end,
  const Describe& describe,
  std::string& error)
{
  const vtkIdType n = array->GetNumberOfTuples();
  const int components = array->GetNumberOfComponents();
  for (vtkIdType i = 0; i < n; ++i)
  {
    for (int c = 0; c < components; ++c)
    {
      const double value = array->GetComponent(i, c);
      if (!IsIndex(value, first, end))
      {
        error = describe(i, value);
        return false;
      }
    }
  }
  return true;
}

std::string ComponentsText(int components)
{
  return Plural(components, "component", "components");
}

// The array `name` of `data` (`kind`: point, cell or field), with `tuples` tuples (any
// where negative) of `components` components, one per `item`; nullptr and `error` if not.
vtkDataArray* Need(vtkFieldData* data,
  const char* kind,
  const char* name,
  vtkIdType tuples,
  int components,
  const char* item,
  const char* hint,
  std::string& error)
{
  vtkDataArray* array = data ? data->GetArray(name) : nullptr;
  if (!array)
  {
    error = std::string("no ") + kind + " array " + name + "; " + hint;
    return nullptr;
  }
  if ((tuples >= 0 && array->GetNumberOfTuples() != tuples) ||
    array->GetNumberOfComponents() != components)
  {
    error = std::string(name) + " must hold " +
      (tuples >= 0 ? std::to_string(tuples) + " tuples" : std::string("tuples")) + " of " +
      ComponentsText(components) + " (one per " + item + "); it holds " +
      std::to_string(array->GetNumberOfTuples()) + " of " +
      ComponentsText(array->GetNumberOfComponents());
    return nullptr;
  }
  return array;
}

std::string CellName(const char* kind, vtkIdType size)
{
  return std::string(kind) == "polygon" && size == 3 ? "triangle" : kind;
}

// One of the polydata's four cell arrays: offsets from 0 to the connectivity's end, never
// decreasing, and point ids in [0, points); with `triangles`, only cells of 3 points.
// `firstCell` is the id of its first cell in the polydata's numbering.
template<typename Array>
bool CheckCells(Array* offsetArray,
  Array* idArray,
  vtkIdType firstCell,
  vtkIdType numPoints,
  const char* kind,
  bool triangles,
  std::string& error)
{
  const vtkIdType numOffsets = offsetArray ? offsetArray->GetNumberOfValues() : 0;
  const vtkIdType numIds = idArray ? idArray->GetNumberOfValues() : 0;
  if (numOffsets == 0)
  {
    // vtkCellArray then counts -1 cells: the mesh's cell count and every per-cell array
    // would be off by one against the cells that are there.
    error = "the " + std::string(kind) + " offsets are empty (they start with 0, even for no " +
      "cells); the connectivity holds " + std::to_string(numIds) + " point ids";
    return false;
  }
  const auto* offsets = offsetArray->GetPointer(0);
  const auto* ids = numIds > 0 ? idArray->GetPointer(0) : nullptr;
  if (offsets[0] != 0 || offsets[numOffsets - 1] != numIds)
  {
    error = "the " + std::string(kind) + " offsets run from " + std::to_string(offsets[0]) +
      " to " + std::to_string(offsets[numOffsets - 1]) + ", not from 0 to the " +
      std::to_string(numIds) + " point ids of the connectivity";
    return false;
  }
  for (vtkIdType c = 0; c + 1 < numOffsets; ++c)
  {
    const vtkIdType begin = offsets[c], end = offsets[c + 1];
    if (end < begin || end > numIds)
    {
      error = "the " + std::string(kind) + " offsets of cell " + std::to_string(firstCell + c) +
        " run from " + std::to_string(begin) + " to " + std::to_string(end) +
        ", outside the connectivity's " + std::to_string(numIds) + " point ids or backwards";
      return false;
    }
    if (triangles && end - begin != 3)
    {
      error = "cell " + std::to_string(firstCell + c) + " is a polygon of " +
        std::to_string(end - begin) + " points; only triangles are read";
      return false;
    }
    for (vtkIdType k = begin; k < end; ++k)
    {
      const vtkIdType id = ids[k];
      if (id < 0 || id >= numPoints)
      {
        error = CellName(kind, end - begin) + " " + std::to_string(firstCell + c) +
          " refers to point " + std::to_string(id) + " (the mesh has " +
          Plural(numPoints, "point", "points") + ")";
        return false;
      }
    }
  }
  return true;
}

bool CheckCellArray(vtkCellArray* cells,
  vtkIdType firstCell,
  vtkIdType numPoints,
  const char* kind,
  bool triangles,
  std::string& error)
{
  if (!cells)
  {
    return true;
  }
  return cells->IsStorage64Bit() ? CheckCells(cells->GetOffsetsArray64(),
                                     cells->GetConnectivityArray64(),
                                     firstCell,
                                     numPoints,
                                     kind,
                                     triangles,
                                     error)
                                 : CheckCells(cells->GetOffsetsArray32(),
                                     cells->GetConnectivityArray32(),
                                     firstCell,
                                     numPoints,
                                     kind,
                                     triangles,
                                     error);
}

vtkIdType NumberOfCells(vtkCellArray* cells)
{
  return cells ? std::max<vtkIdType>(cells->GetNumberOfCells(), 0) : 0;
}

bool CheckCellArrays(vtkPolyData* mesh, bool triangles, std::string& error)
{
  const vtkIdType numPoints = mesh->GetNumberOfPoints();
  vtkCellArray* verts = mesh->GetVerts();
  vtkCellArray* lines = mesh->GetLines();
  vtkCellArray* polys = mesh->GetPolys();
  vtkCellArray* strips = mesh->GetStrips();
  const vtkIdType numVerts = NumberOfCells(verts), numLines = NumberOfCells(lines);
  const vtkIdType numPolys = NumberOfCells(polys);
  if (!CheckCellArray(verts, 0, numPoints, "vertex", false, error) ||
    !CheckCellArray(lines, numVerts, numPoints, "line", false, error) ||
    !CheckCellArray(polys, numVerts + numLines, numPoints, "polygon", triangles, error) ||
    !CheckCellArray(strips, numVerts + numLines + numPolys, numPoints, "strip", false, error))
  {
    return false;
  }
  const vtkIdType others = numVerts + numLines + NumberOfCells(strips);
  if (triangles && others > 0)
  {
    error = "the mesh holds " +
      Plural(others, "vertex, line or strip cell", "vertex, line or strip cells") +
      "; only triangles are read";
    return false;
  }
  return true;
}

bool CheckAttributeSizes(vtkFieldData* data,
  vtkIdType expected,
  const char* kind,
  const char* many,
  std::string& error)
{
  for (int i = 0; data && i < data->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* array = data->GetAbstractArray(i);
    if (array && array->GetNumberOfTuples() != expected)
    {
      error = std::string(array->GetName() ? array->GetName() : "an unnamed array") + " (" + kind +
        " data) holds " + std::to_string(array->GetNumberOfTuples()) + " tuples for " +
        std::to_string(expected) + " " + many;
      return false;
    }
  }
  return true;
}

std::string LevelText(const char* name, const char* item, vtkIdType i, double value)
{
  return std::string(name) + " of " + item + " " + std::to_string(i) + " is " + Number(value) +
    " (levels run from 0 to " + std::to_string(MaxTreeLevel) + ")";
}

// BoneParent must reach a root from every bone: ParentFirstOrder leaves out the bones of a
// cycle and those below it.
bool CheckAcyclic(vtkDataArray* parentArray, std::string& error)
{
  BoneTable table;
  const vtkIdType n = parentArray->GetNumberOfTuples();
  table.Parent.resize(static_cast<std::size_t>(n));
  for (vtkIdType k = 0; k < n; ++k)
  {
    table.Parent[static_cast<std::size_t>(k)] = static_cast<int>(parentArray->GetComponent(k, 0));
  }
  const std::vector<int> order = ParentFirstOrder(table);
  if (static_cast<vtkIdType>(order.size()) == n)
  {
    return true;
  }
  std::vector<char> reached(static_cast<std::size_t>(n), 0);
  for (const int k : order)
  {
    reached[static_cast<std::size_t>(k)] = 1;
  }
  int bone = static_cast<int>(std::find(reached.begin(), reached.end(), 0) - reached.begin());
  // Unreached bones only have unreached parents: n steps up land on the cycle.
  for (vtkIdType step = 0; step < n; ++step)
  {
    bone = table.Parent[static_cast<std::size_t>(bone)];
  }
  int smallest = bone;
  for (int k = table.Parent[static_cast<std::size_t>(bone)]; k != bone;
       k = table.Parent[static_cast<std::size_t>(k)])
  {
    smallest = std::min(smallest, k);
  }
  error =
    "BoneParent has a cycle through bone " + std::to_string(smallest) + " (it is its own ancestor)";
  return false;
}

/// The mesh one validation reads, and the counts its parts check against.
struct TreeData
{
  vtkPointData* PointData = nullptr;
  vtkCellData* CellData = nullptr;
  vtkFieldData* FieldData = nullptr;
  vtkIdType NumPoints = 0;
  vtkIdType NumCells = 0; ///< valid once the cell arrays are checked
  vtkIdType NumBones = 0; ///< valid once CheckBoneEnds has run
};

vtkDataArray* NeedBoneArray(const TreeData& tree,
  const char* name,
  int components,
  std::string& error)
{
  return Need(tree.FieldData, "field", name, tree.NumBones, components, "bone", WrapperHint, error);
}

std::string BoneIndexText(const char* what,
  vtkIdType i,
  const char* verb,
  double v,
  vtkIdType bones)
{
  return std::string(what) + " " + std::to_string(i) + verb + Number(v) + " (there are " +
    Plural(bones, "bone", "bones");
}

bool CheckAttributeSizesPart(TreeData& tree, std::string& error)
{
  return CheckAttributeSizes(tree.PointData, tree.NumPoints, "point", "points", error) &&
    CheckAttributeSizes(tree.CellData, tree.NumCells, "cell", "cells", error);
}

/// BoneStart (whose tuples are the bones) and BoneEnd.
bool CheckBoneEnds(TreeData& tree, std::string& error)
{
  vtkFieldData* fd = tree.FieldData;
  vtkDataArray* start = fd ? fd->GetArray(arrays::BoneStart) : nullptr;
  if (!start)
  {
    error = std::string("no bone table (field array BoneStart); ") + WrapperHint;
    return false;
  }
  tree.NumBones = start->GetNumberOfTuples();
  if (!NeedBoneArray(tree, arrays::BoneStart, 3, error) ||
    !AllFinite(start, 3, "BoneStart of bone", error))
  {
    return false;
  }
  vtkDataArray* end = NeedBoneArray(tree, arrays::BoneEnd, 3, error);
  return end && AllFinite(end, 3, "BoneEnd of bone", error);
}

bool CheckBoneLevels(const TreeData& tree, std::string& error)
{
  vtkDataArray* level = NeedBoneArray(tree, arrays::BoneLevel, 1, error);
  return level &&
    AllIndices(
      level,
      0.0,
      MaxTreeLevel + 1.0,
      [](vtkIdType i, double v) { return LevelText(arrays::BoneLevel, "bone", i, v); },
      error);
}

bool CheckBoneBranchWidths(const TreeData& tree, std::string& error)
{
  for (const char* name : { arrays::BoneBranchLength, arrays::BoneBranchRootWidth })
  {
    vtkDataArray* array = NeedBoneArray(tree, name, 1, error);
    if (!array || !AllFinite(array, 1, std::string(name) + " of bone", error))
    {
      return false;
    }
  }
  return true;
}

bool CheckBoneShape(TreeData& tree, std::string& error)
{
  vtkDataArray* arc = NeedBoneArray(tree, arrays::BoneArcLength, 2, error);
  return arc && AllFinite(arc, 2, "BoneArcLength of bone", error) && CheckBoneLevels(tree, error) &&
    CheckBoneBranchWidths(tree, error);
}

bool CheckBoneHierarchy(TreeData& tree, std::string& error)
{
  const vtkIdType numBones = tree.NumBones;
  vtkDataArray* parent = NeedBoneArray(tree, arrays::BoneParent, 1, error);
  if (!parent ||
    !AllIndices(
      parent,
      -1.0,
      static_cast<double>(numBones),
      [numBones](vtkIdType i, double v) {
        return BoneIndexText("BoneParent of bone", i, " is ", v, numBones) + "; -1 marks a root)";
      },
      error))
  {
    return false;
  }
  for (vtkIdType k = 0; k < numBones; ++k)
  {
    if (parent->GetComponent(k, 0) == static_cast<double>(k))
    {
      error = "BoneParent of bone " + std::to_string(k) + " is the bone itself";
      return false;
    }
  }
  if (!CheckAcyclic(parent, error) || !CheckBoneLevels(tree, error))
  {
    return false;
  }
  vtkDataArray* branch = NeedBoneArray(tree, arrays::BoneBranch, 1, error);
  return branch &&
    AllIndices(
      branch,
      0.0,
      static_cast<double>(INT_MAX),
      [](vtkIdType i, double v)
      {
        return "BoneBranch of bone " + std::to_string(i) + " is " + Number(v) +
          " (branch ids are integers from 0)";
      },
      error) &&
    CheckBoneBranchWidths(tree, error);
}

/// FaceArea (finite, not negative) and Level of every face.
bool CheckFaceAreaAndLevel(const TreeData& tree, std::string& error)
{
  vtkDataArray* area =
    Need(tree.CellData, "cell", arrays::FaceArea, tree.NumCells, 1, "face", WeighterHint, error);
  if (!area || !AllFinite(area, 1, "FaceArea of face", error))
  {
    return false;
  }
  for (vtkIdType f = 0; f < tree.NumCells; ++f)
  {
    if (area->GetComponent(f, 0) < 0.0)
    {
      error = "FaceArea of face " + std::to_string(f) + " is negative (" +
        Number(area->GetComponent(f, 0)) + ")";
      return false;
    }
  }
  vtkDataArray* level =
    Need(tree.CellData, "cell", arrays::Level, tree.NumCells, 1, "face", WeighterHint, error);
  return level &&
    AllIndices(
      level,
      0.0,
      MaxTreeLevel + 1.0,
      [](vtkIdType i, double v) { return LevelText(arrays::Level, "face", i, v); },
      error);
}

/// Every face's FaceBones range [offset, offset + count) lies inside FaceBones.
bool CheckFaceRanges(vtkDataArray* offset,
  vtkDataArray* count,
  vtkIdType numFaces,
  vtkIdType numEntries,
  std::string& error)
{
  const std::string entries = Plural(numEntries, "entry", "entries");
  for (vtkIdType f = 0; f < numFaces; ++f)
  {
    const double first = offset->GetComponent(f, 0);
    const double n = count->GetComponent(f, 0);
    if (!IsIndex(first, 0.0, numEntries + 1.0))
    {
      error = "FaceBoneOffset of face " + std::to_string(f) + " is " + Number(first) +
        " (FaceBones has " + entries + ")";
      return false;
    }
    if (!IsIndex(n, 0.0, MaxBonesPerFace + 1.0))
    {
      error = "FaceBoneCount of face " + std::to_string(f) + " is " + Number(n) +
        " (a face lists 0 to " + std::to_string(MaxBonesPerFace) + " bones)";
      return false;
    }
    if (first + n > static_cast<double>(numEntries))
    {
      error = "FaceBoneOffset and FaceBoneCount of face " + std::to_string(f) + " give entries " +
        Number(first) + " to " + Number(first + n - 1) + ", past the end of FaceBones (" + entries +
        ")";
      return false;
    }
  }
  return true;
}

bool CheckPointBones(TreeData& tree, std::string& error);

bool CheckFaceBones(TreeData& tree, std::string& error)
{
  if (!CheckFaceAreaAndLevel(tree, error))
  {
    return false;
  }
  vtkCellData* cd = tree.CellData;
  vtkFieldData* fd = tree.FieldData;
  // Not stored: the readers derive them from the point bones (TreeFaceBones.h), which must
  // hold then.
  if (!(cd && cd->GetAbstractArray(arrays::FaceBoneOffset)) &&
    !(fd && fd->GetAbstractArray(arrays::FaceBones)))
  {
    return CheckPointBones(tree, error);
  }
  const vtkIdType numCells = tree.NumCells;
  vtkDataArray* offset =
    Need(cd, "cell", arrays::FaceBoneOffset, numCells, 1, "face", WeighterHint, error);
  vtkDataArray* count = offset
    ? Need(cd, "cell", arrays::FaceBoneCount, numCells, 1, "face", WeighterHint, error)
    : nullptr;
  vtkDataArray* faceBones =
    count ? Need(fd, "field", arrays::FaceBones, -1, 1, "entry", WeighterHint, error) : nullptr;
  if (!faceBones)
  {
    return false;
  }
  const vtkIdType numEntries = faceBones->GetNumberOfTuples();
  vtkDataArray* weights = Need(
    fd, "field", arrays::FaceBoneWeights, numEntries, 3, "FaceBones entry", WeighterHint, error);
  if (!weights || !AllFinite(weights, 3, "FaceBoneWeights of entry", error) ||
    !CheckFaceRanges(offset, count, numCells, numEntries, error))
  {
    return false;
  }
  const vtkIdType numBones = tree.NumBones;
  return AllIndices(
    faceBones,
    0.0,
    static_cast<double>(numBones),
    [numBones](vtkIdType e, double v)
    { return BoneIndexText("FaceBones entry", e, " names bone ", v, numBones) + ")"; },
    error);
}

bool CheckPointBones(TreeData& tree, std::string& error)
{
  vtkPointData* pd = tree.PointData;
  const vtkIdType numBones = tree.NumBones;
  vtkDataArray* ids =
    Need(pd, "point", arrays::BoneIds, tree.NumPoints, 4, "point", WeighterHint, error);
  if (!ids ||
    !AllIndices(
      ids,
      -1.0,
      static_cast<double>(numBones),
      [numBones](vtkIdType i, double v)
      { return BoneIndexText("BoneIds of point", i, " names bone ", v, numBones) + ")"; },
      error))
  {
    return false;
  }
  vtkDataArray* weights =
    Need(pd, "point", arrays::BoneWeights, tree.NumPoints, 4, "point", WeighterHint, error);
  return weights && AllFinite(weights, 4, "BoneWeights of point", error);
}

/// One finite tuple of `components` (at least, with `atLeast`) per point; `name` is the
/// array's own, or `fallback`.
bool CheckPointTuples(vtkDataArray* array,
  vtkIdType numPoints,
  int components,
  bool atLeast,
  const char* fallback,
  std::string& name,
  std::string& error)
{
  name = array->GetName() ? array->GetName() : fallback;
  const int n = array->GetNumberOfComponents();
  if (array->GetNumberOfTuples() != numPoints || (atLeast ? n < components : n != components))
  {
    error = name + " must hold " + std::to_string(numPoints) + " tuples of " +
      std::to_string(components) + " components (one per point); it holds " +
      std::to_string(array->GetNumberOfTuples()) + " of " + ComponentsText(n);
    return false;
  }
  return AllFinite(array, components, name + " of point", error);
}

bool CheckTextureCoordinates(TreeData& tree, std::string& error)
{
  vtkDataArray* active = tree.PointData->GetTCoords();
  vtkDataArray* named = tree.PointData->GetArray(arrays::TextureCoordinates);
  for (vtkDataArray* tcoords : { active, named == active ? nullptr : named })
  {
    std::string name;
    if (!tcoords)
    {
      continue;
    }
    if (!CheckPointTuples(tcoords, tree.NumPoints, 2, true, "(texture coordinates)", name, error))
    {
      return false;
    }
    for (vtkIdType i = 0; i < tree.NumPoints; ++i)
    {
      const double u = tcoords->GetComponent(i, 0), v = tcoords->GetComponent(i, 1);
      if (std::fabs(u) > MaxTextureCoordinate || std::fabs(v) > MaxTextureCoordinate)
      {
        error = name + " of point " + std::to_string(i) + " is " + TupleText(tcoords, i, 2) +
          ", beyond +-" + Number(MaxTextureCoordinate);
        return false;
      }
    }
  }
  return true;
}

bool CheckNormals(TreeData& tree, std::string& error)
{
  vtkDataArray* normals = tree.PointData->GetNormals();
  std::string name;
  return !normals || CheckPointTuples(normals, tree.NumPoints, 3, false, "(normals)", name, error);
}

bool CheckBonePoseField(TreeData& tree, std::string& error)
{
  vtkDataArray* poses = tree.FieldData ? tree.FieldData->GetArray(arrays::BonePose) : nullptr;
  return !poses || ValidateBonePoses(poses, tree.NumBones, error);
}

/// vtkLeafAttacher's per-leaf cell arrays, those present.
bool CheckLeaves(TreeData& tree, std::string& error)
{
  vtkCellData* cd = tree.CellData;
  if (cd && cd->GetArray(arrays::LeafId))
  {
    vtkDataArray* ids = Need(cd, "cell", arrays::LeafId, tree.NumCells, 1, "cell", LeafHint, error);
    if (!ids ||
      !AllIndices(
        ids,
        static_cast<double>(INT_MIN),
        static_cast<double>(INT_MAX) + 1.0,
        [](vtkIdType i, double v)
        { return "LeafId of cell " + std::to_string(i) + " is " + Number(v) + " (not an int)"; },
        error))
    {
      return false;
    }
  }
  for (const char* name : { arrays::LeafAttachPoint, arrays::LeafAcross })
  {
    if (cd && cd->GetArray(name))
    {
      vtkDataArray* array = Need(cd, "cell", name, tree.NumCells, 3, "cell", LeafHint, error);
      if (!array || !AllFinite(array, 3, std::string(name) + " of cell", error))
      {
        return false;
      }
    }
  }
  return true;
}

/// vtkLeafAttacher's cell LeafBone, if present.
bool CheckLeafBones(TreeData& tree, std::string& error)
{
  vtkCellData* cd = tree.CellData;
  if (!cd || !cd->GetArray(arrays::LeafBone))
  {
    return true;
  }
  const vtkIdType numBones = tree.NumBones;
  vtkDataArray* bones =
    Need(cd, "cell", arrays::LeafBone, tree.NumCells, 1, "cell", LeafHint, error);
  return bones &&
    AllIndices(
      bones,
      0.0,
      static_cast<double>(numBones),
      [numBones](vtkIdType i, double v)
      { return BoneIndexText("LeafBone of cell", i, " names bone ", v, numBones) + ")"; },
      error);
}
} // namespace

bool ValidateBonePoses(vtkDataArray* poses, vtkIdType numberOfBones, std::string& error)
{
  const std::string name = poses && poses->GetName() ? poses->GetName() : arrays::BonePose;
  const int components = poses ? poses->GetNumberOfComponents() : 0;
  if (!poses || (components != 12 && components != 16) ||
    poses->GetNumberOfTuples() != numberOfBones)
  {
    error = name + " must hold one pose per bone (" + std::to_string(numberOfBones) +
      " tuples of 12 or 16 components); it has " +
      (poses ? std::to_string(poses->GetNumberOfTuples()) + " of " + std::to_string(components)
             : std::string("none"));
    return false;
  }
  return AllFinite(poses, 12, name + " of bone", error);
}

bool ValidateRemodelledTree(vtkPolyData* mesh, unsigned parts, std::string& error)
{
  if (!mesh)
  {
    error = "no input";
    return false;
  }
  if (parts & TreeTriangles)
  {
    parts |= TreeCells;
  }
  if (parts & (TreeFaceBones | TreePointBones | TreeBoneShape | TreeBoneHierarchy | TreeBonePose))
  {
    parts |= TreeBoneEnds; // they need the number of bones
  }
  if ((parts & TreeLeafBones) && mesh->GetCellData() &&
    mesh->GetCellData()->GetArray(arrays::LeafBone))
  {
    parts |= TreeBoneEnds;
  }
  if (parts & (TreeLeaves | TreeLeafBones))
  {
    parts |= TreeCells; // the count of cells the leaf arrays are checked against
  }
  TreeData tree;
  tree.NumPoints = mesh->GetNumberOfPoints();
  tree.PointData = mesh->GetPointData();
  tree.CellData = mesh->GetCellData();
  tree.FieldData = mesh->GetFieldData();
  if ((parts & TreePoints) && mesh->GetPoints() &&
    !AllFinite(mesh->GetPoints()->GetData(), 3, "point", error))
  {
    return false;
  }
  if ((parts & TreeCells) && !CheckCellArrays(mesh, (parts & TreeTriangles) != 0, error))
  {
    return false;
  }
  // Only now is the number of cells what the offsets say.
  tree.NumCells = mesh->GetNumberOfCells();
  // In this order: the bone table first, as the later parts index it.
  using PartCheck = bool (*)(TreeData&, std::string&);
  static const std::pair<unsigned, PartCheck> checks[] = {
    { TreeAttributeSizes, CheckAttributeSizesPart },
    { TreeBoneEnds, CheckBoneEnds },
    { TreeBoneShape, CheckBoneShape },
    { TreeBoneHierarchy, CheckBoneHierarchy },
    { TreeFaceBones, CheckFaceBones },
    { TreePointBones, CheckPointBones },
    { TreeTextureCoordinates, CheckTextureCoordinates },
    { TreeNormals, CheckNormals },
    { TreeBonePose, CheckBonePoseField },
    { TreeLeaves, CheckLeaves },
    { TreeLeafBones, CheckLeafBones },
  };
  for (const auto& [part, check] : checks)
  {
    if ((parts & part) && !check(tree, error))
    {
      return false;
    }
  }
  return true;
}
namespace
{
/// The compressor a VTK XML file names on its root (none: nullptr with `known` true).
vtkSmartPointer<vtkDataCompressor> FileCompressor(vtkXMLDataElement* root, bool& known)
{
  const char* name = root->GetAttribute("compressor");
  known = true;
  if (!name)
  {
    return nullptr;
  }
  if (std::strcmp(name, "vtkZLibDataCompressor") == 0)
  {
    return vtkSmartPointer<vtkZLibDataCompressor>::New();
  }
  if (std::strcmp(name, "vtkLZ4DataCompressor") == 0)
  {
    return vtkSmartPointer<vtkLZ4DataCompressor>::New();
  }
  if (std::strcmp(name, "vtkLZMADataCompressor") == 0)
  {
    return vtkSmartPointer<vtkLZMADataCompressor>::New();
  }
  known = false;
  return nullptr;
}

/// How many strings the data of String array `e` holds, read as the reader reads it (whole
/// '\0'-ended strings, and a last one without its end), stopping once past `limit`.
vtkIdType CountStrings(vtkXMLDataParser* parser, vtkXMLDataElement* e, vtkIdType limit)
{
  const char* format = e->GetAttribute("format");
  vtkTypeInt64 offset = 0;
  const bool appended = format && std::strcmp(format, "appended") == 0;
  if (appended && !e->GetScalarAttribute("offset", offset))
  {
    return 0;
  }
  const int ascii = format && std::strcmp(format, "ascii") == 0 ? 1 : 0;
  std::vector<char> chunk(1 << 16);
  vtkIdType strings = 0;
  bool open = false; // the last chunk ended inside a string
  for (vtkTypeUInt64 start = 0; strings <= limit;)
  {
    const std::size_t got = appended
      ? parser->ReadAppendedData(offset, chunk.data(), start, chunk.size())
      : parser->ReadInlineData(e, ascii, chunk.data(), start, chunk.size());
    for (std::size_t k = 0; k < got; ++k)
    {
      strings += chunk[k] == '\0' ? 1 : 0;
      open = chunk[k] != '\0';
    }
    if (got < chunk.size())
    {
      break;
    }
    start += got;
  }
  return strings + (open ? 1 : 0);
}

/// Whether the data of array `e` reaches word `index`, and that word (as a 64-bit integer if
/// the array's type is an integer one; `value` is left alone otherwise).
bool HoldsWord(vtkXMLDataParser* parser, vtkXMLDataElement* e, vtkIdType index, long long& value)
{
  int type = 0;
  const char* format = e->GetAttribute("format");
  if (!format || !e->GetWordTypeAttribute("type", type) || type == VTK_BIT || index < 0)
  {
    return true; // refused or read elsewhere, or nothing to reach
  }
  alignas(8) unsigned char word[16] = {};
  std::size_t got = 0;
  if (std::strcmp(format, "appended") == 0)
  {
    vtkTypeInt64 offset = 0;
    got = e->GetScalarAttribute("offset", offset)
      ? parser->ReadAppendedData(offset, word, static_cast<vtkTypeUInt64>(index), 1, type)
      : 0;
  }
  else
  {
    const int ascii = std::strcmp(format, "ascii") == 0 ? 1 : 0;
    got = parser->ReadInlineData(e, ascii, word, static_cast<vtkTypeUInt64>(index), 1, type);
  }
  switch (type)
  {
    vtkTemplateMacro(value = std::is_integral<VTK_TT>::value
        ? static_cast<long long>(*reinterpret_cast<VTK_TT*>(word))
        : value);
  }
  return got == 1;
}

/// VTK 9.1's reader sizes every array from what the file claims (a piece's points and cells,
/// a field array's NumberOfTuples, the last of a cell array's offsets) before it reads any
/// data: a few hundred bytes claiming 10^11 points end in std::bad_alloc (an abort). Each
/// array's data must reach its last claimed value; reading that one word costs little, and
/// compressed data is decompressed a block at a time.
std::string ClaimedSizeProblem(vtkXMLDataParser* parser,
  vtkXMLDataElement* e,
  const char* holder,
  vtkIdType points,
  vtkIdType cells,
  vtkIdType holderCells,
  vtkIdType lastOffset)
{
  int components = 1;
  e->GetScalarAttribute("NumberOfComponents", components);
  components = std::max(components, 1);
  const char* arrayName = e->GetAttribute("Name");
  vtkIdType values = -1;
  if (std::strcmp(holder, "FieldData") == 0)
  {
    vtkIdType tuples = 0;
    e->GetScalarAttribute("NumberOfTuples", tuples);
    values = std::max<vtkIdType>(tuples, 0) * components;
  }
  else if (std::strcmp(holder, "PointData") == 0 || std::strcmp(holder, "Points") == 0)
  {
    values = points * components;
  }
  else if (std::strcmp(holder, "CellData") == 0)
  {
    values = cells * components;
  }
  else if (arrayName && std::strcmp(arrayName, "offsets") == 0)
  {
    values = holderCells;
  }
  else if (arrayName && std::strcmp(arrayName, "connectivity") == 0)
  {
    values = lastOffset;
  }
  long long last = 0;
  if (values > 0 && !HoldsWord(parser, e, values - 1, last))
  {
    return " claims " + std::to_string(values) + " values, more than its data holds";
  }
  return std::string();
}

/// The last of the offsets of cell array holder `e` (Verts, Lines, Strips, Polys) of `piece`,
/// into `last` when its data reaches it; false when it is negative.
bool LastOffset(vtkXMLDataParser* parser,
  vtkXMLDataElement* e,
  vtkXMLDataElement* piece,
  const char* holder,
  vtkIdType& last)
{
  vtkIdType cells = 0;
  if (!piece->GetScalarAttribute((std::string("NumberOf") + holder).c_str(), cells) || cells <= 0)
  {
    return true;
  }
  for (int c = 0; c < e->GetNumberOfNestedElements(); ++c)
  {
    vtkXMLDataElement* offsets = e->GetNestedElement(c);
    const char* name = offsets->GetAttribute("Name");
    long long value = 0;
    if (name && std::strcmp(name, "offsets") == 0 && HoldsWord(parser, offsets, cells - 1, value))
    {
      last = static_cast<vtkIdType>(std::max(value, 0LL));
      return value >= 0;
    }
  }
  return true;
}

/// VTK 9.1's reader stores every string a String array's data holds, one tuple after the
/// other, without checking them against the array's size: more strings than values write
/// past its end, and a binary point array with fewer strings than points crashes it too
/// (fuzz_vtp_xml found both within minutes). The strings are counted here: a file VTK
/// wrote holds exactly one per value. Every other array's data must reach the last value it
/// claims (ClaimedSizeProblem).
bool CheckArrayData(vtkXMLDataParser* parser, const std::string& file, std::string& error)
{
  vtkXMLDataElement* root = parser->GetRootElement();
  bool known = true;
  vtkSmartPointer<vtkDataCompressor> compressor = FileCompressor(root, known);
  if (!known)
  {
    error = file + ": names a compressor VTK does not have (" +
      std::string(root->GetAttribute("compressor")) + ")";
    return false;
  }
  parser->SetCompressor(compressor);
  auto pieceCount = [](vtkXMLDataElement* piece, bool points)
  {
    vtkIdType n = 0, count = 0;
    for (const char* attribute :
      { "NumberOfVerts", "NumberOfLines", "NumberOfStrips", "NumberOfPolys", "NumberOfCells" })
    {
      count +=
        !points && piece && piece->GetScalarAttribute(attribute, n) ? std::max<vtkIdType>(n, 0) : 0;
    }
    return points ? (piece && piece->GetScalarAttribute("NumberOfPoints", n) ? n : 0) : count;
  };
  bool ok = true;
  vtkIdType lastOffset = 0;
  auto walk = [&](auto&& self,
                vtkXMLDataElement* e,
                vtkXMLDataElement* piece,
                const char* holder,
                std::string path) -> void
  {
    const char* name = e->GetName() ? e->GetName() : "";
    const char* arrayName = e->GetAttribute("Name");
    path += std::string("<") + name +
      (arrayName ? std::string(" Name=\"") + arrayName + "\"" : std::string()) + ">";
    const char* type = e->GetAttribute("type");
    if (holder && type && std::strcmp(type, "String") == 0)
    {
      // point and cell arrays hold one tuple per point or cell of their piece, whatever
      // NumberOfTuples says; field arrays as many as it says
      vtkIdType tuples = 0;
      int components = 1;
      e->GetScalarAttribute("NumberOfComponents", components);
      if (std::strcmp(holder, "FieldData") == 0)
      {
        e->GetScalarAttribute("NumberOfTuples", tuples);
      }
      else
      {
        tuples = pieceCount(piece, std::strcmp(holder, "PointData") == 0);
      }
      const vtkIdType values = std::max<vtkIdType>(tuples, 0) * std::max(components, 1);
      const vtkIdType strings = CountStrings(parser, e, values);
      if (strings != values)
      {
        error = file + ": " + path + " holds " +
          (strings > values ? "more than its " + std::to_string(values)
                            : std::to_string(strings) + " of its " + std::to_string(values)) +
          " strings: its data is damaged";
        ok = false;
      }
      return;
    }
    if (holder && type)
    {
      vtkIdType holderCells = 0;
      if (piece)
      {
        const std::string count = std::string("NumberOf") + holder;
        piece->GetScalarAttribute(count.c_str(), holderCells);
      }
      const std::string problem = ClaimedSizeProblem(parser,
        e,
        holder,
        std::max<vtkIdType>(pieceCount(piece, true), 0),
        pieceCount(piece, false),
        std::max<vtkIdType>(holderCells, 0),
        lastOffset);
      if (!problem.empty())
      {
        error = file + ": " + path + problem;
        ok = false;
      }
      return;
    }
    vtkXMLDataElement* inPiece = std::strcmp(name, "Piece") == 0 ? e : piece;
    static const char* const holders[] = {
      "FieldData", "PointData", "CellData", "Points", "Verts", "Lines", "Strips", "Polys"
    };
    const char* childHolder = nullptr;
    for (const char* h : holders)
    {
      childHolder = std::strcmp(name, h) == 0 ? h : childHolder;
    }
    // a cell array's connectivity holds as many values as its last offset says
    lastOffset = 0;
    if (childHolder && inPiece && !LastOffset(parser, e, inPiece, childHolder, lastOffset))
    {
      error = file + ": " + path + " ends its offsets below 0";
      ok = false;
      return;
    }
    for (int c = 0; c < e->GetNumberOfNestedElements() && ok; ++c)
    {
      self(self, e->GetNestedElement(c), inPiece, childHolder, path);
    }
  };
  walk(walk, root, nullptr, nullptr, std::string());
  return ok;
}
/// What in element `e` (a data array when `isArray`, a holder of arrays when
/// `childrenAreArrays`) VTK 9.1's reader would crash on, as " has ..." text; empty if
/// nothing.
std::string ElementProblem(vtkXMLDataElement* e, bool isArray, bool childrenAreArrays)
{
  const char* name = e->GetName();
  if (isArray && (!e->GetAttribute("type") || !e->GetAttribute("format")))
  {
    return " has no type or format: not a data array VTK can read";
  }
  // An unknown type leaves the reader without an array to fill (fuzz_vtp_xml).
  static const char* const types[] = { "Int8",
    "Int16",
    "Int32",
    "Int64",
    "UInt8",
    "UInt16",
    "UInt32",
    "UInt64",
    "Float32",
    "Float64",
    "String",
    "Bit" };
  const char* type = isArray ? e->GetAttribute("type") : nullptr;
  if (type &&
    std::none_of(std::begin(types),
      std::end(types),
      [type](const char* known) { return std::strcmp(type, known) == 0; }))
  {
    return std::string(" has type \"") + type + "\", which VTK does not know";
  }
  // A negative component count sizes the array's range cache from a huge number (a
  // std::length_error out of the reader, fuzz_vtp_xml).
  int components = 1;
  if (isArray && e->GetAttribute("NumberOfComponents") &&
    (!e->GetScalarAttribute("NumberOfComponents", components) || components < 1 ||
      components > (1 << 20)))
  {
    return std::string(" has NumberOfComponents \"") + e->GetAttribute("NumberOfComponents") +
      "\": not a count of components VTK can hold";
  }
  int length = 0;
  if (name && std::strcmp(name, "InformationKey") == 0 && e->GetScalarAttribute("length", length))
  {
    int values = 0;
    for (int c = 0; c < e->GetNumberOfNestedElements(); ++c)
    {
      const char* child = e->GetNestedElement(c)->GetName();
      values += child && std::strcmp(child, "Value") == 0 ? 1 : 0;
    }
    if (values != length)
    {
      return " says length " + std::to_string(length) + " but holds " + std::to_string(values) +
        " values";
    }
  }
  // Two arrays of one name: the second replaces the first in the data, and VTK 9.1's
  // reader goes on filling the one it freed (fuzz_vtp_xml).
  std::set<std::string> names;
  for (int c = 0; childrenAreArrays && c < e->GetNumberOfNestedElements(); ++c)
  {
    const char* arrayName = e->GetNestedElement(c)->GetAttribute("Name");
    if (arrayName && !names.insert(arrayName).second)
    {
      return std::string(" holds two arrays named \"") + arrayName + "\"";
    }
  }
  return std::string();
}
} // namespace

//------------------------------------------------------------------------------
bool CheckVtpStructure(std::istream& stream, const std::string& file, std::string& error)
{
  // The parser reports through VTK's error macro: a silent observer keeps it off stderr.
  class Quiet : public vtkCommand
  {
  public:
    static Quiet* New() { return new Quiet; }
    void Execute(vtkObject*, unsigned long, void*) override {}
  };
  vtkNew<Quiet> quiet;
  vtkNew<vtkXMLDataParser> parser;
  parser->AddObserver(vtkCommand::ErrorEvent, quiet);
  parser->AddObserver(vtkCommand::WarningEvent, quiet);
  // The parser keeps the stream, so that the string arrays' data can be read after it.
  parser->SetStream(&stream);
  if (!parser->Parse() || !parser->GetRootElement())
  {
    error = file + ": not a VTK XML file (the XML does not parse)";
    return false;
  }
  // Every child of these elements is read as a data array.
  static const char* const arrayParents[] = { "FieldData",
    "PointData",
    "CellData",
    "Points",
    "Verts",
    "Lines",
    "Polys",
    "Strips",
    "Coordinates" };
  auto isArrayParent = [](const char* name)
  {
    return name &&
      std::any_of(std::begin(arrayParents),
        std::end(arrayParents),
        [name](const char* parent) { return std::strcmp(name, parent) == 0; });
  };
  // VTK 9.1's elements keep no line numbers: the element's path names it instead.
  auto step = [](vtkXMLDataElement* e)
  {
    const char* arrayName = e->GetAttribute("Name");
    return std::string("<") + (e->GetName() ? e->GetName() : "?") +
      (arrayName ? std::string(" Name=\"") + arrayName + "\"" : std::string()) + ">";
  };
  bool ok = true;
  auto walk = [&](auto&& self, vtkXMLDataElement* e, bool isArray, std::string path) -> void
  {
    if (!ok)
    {
      return;
    }
    path += step(e);
    const bool childrenAreArrays = isArrayParent(e->GetName());
    const std::string problem = ElementProblem(e, isArray, childrenAreArrays);
    if (!problem.empty())
    {
      error = file + ": " + path + problem;
      ok = false;
      return;
    }
    for (int c = 0; c < e->GetNumberOfNestedElements() && ok; ++c)
    {
      self(self, e->GetNestedElement(c), childrenAreArrays, path);
    }
  };
  walk(walk, parser->GetRootElement(), false, std::string());
  return ok && CheckArrayData(parser, file, error);
}

bool CheckVtpStructure(const std::string& file, std::string& error)
{
  std::ifstream stream(file, std::ios::in | std::ios::binary);
  if (!stream)
  {
    error = file + ": cannot open";
    return false;
  }
  return CheckVtpStructure(stream, file, error);
}

} // namespace treeremodel
