// SPDX-License-Identifier: BSD-3-Clause
#include "TreeFaceBones.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIntArray.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

#include "SkinWeights.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"

#include <limits>

namespace treeremodel
{
namespace
{
/// `array` (`components` per tuple, `numberOfPoints` tuples) as a flat array of T: its own values
/// when it holds T, else converted into `copy` (`convert` maps each value).
template<typename T, typename TypedArray, typename Convert>
const T* FlatPointArray(vtkDataArray* array,
  vtkIdType numberOfPoints,
  int components,
  std::vector<T>& copy,
  Convert convert)
{
  if (!array || components < 1 || array->GetNumberOfComponents() != components ||
    array->GetNumberOfTuples() != numberOfPoints)
  {
    return nullptr;
  }
  if (auto* typed = TypedArray::SafeDownCast(array))
  {
    return typed->GetPointer(0);
  }
  copy.resize(static_cast<std::size_t>(components) * static_cast<std::size_t>(numberOfPoints));
  for (vtkIdType i = 0; i < numberOfPoints; ++i)
  {
    for (int c = 0; c < components; ++c)
    {
      copy[static_cast<std::size_t>(components) * static_cast<std::size_t>(i) + c] =
        convert(array->GetComponent(i, c));
    }
  }
  return copy.data();
}
} // namespace

const std::int32_t* FlatPointIds(vtkDataArray* array,
  vtkIdType numberOfPoints,
  int components,
  std::vector<std::int32_t>& copy)
{
  return FlatPointArray<std::int32_t, vtkIntArray>(array,
    numberOfPoints,
    components,
    copy,
    [](double v) { return static_cast<std::int32_t>(IndexFromValue(v, VTK_INT_MAX)); });
}

const float* FlatPointWeights(vtkDataArray* array,
  vtkIdType numberOfPoints,
  int components,
  std::vector<float>& copy)
{
  return FlatPointArray<float, vtkFloatArray>(
    array, numberOfPoints, components, copy, [](double v) { return static_cast<float>(v); });
}

bool IsRemodelledMesh(vtkPolyData* mesh)
{
  return mesh && mesh->GetCellData()->GetAbstractArray(arrays::FaceArea) &&
    mesh->GetPointData()->GetAbstractArray(arrays::BoneIds);
}

bool HasStoredFaceBones(vtkPolyData* mesh)
{
  return mesh &&
    (mesh->GetCellData()->GetAbstractArray(arrays::FaceBoneOffset) ||
      mesh->GetFieldData()->GetAbstractArray(arrays::FaceBones));
}

FaceBoneArrays DeriveFaceBones(vtkPolyData* mesh, int threads)
{
  FaceBoneArrays lists;
  vtkCellArray* polys = mesh ? mesh->GetPolys() : nullptr;
  const vtkIdType nt = polys ? polys->GetNumberOfCells() : 0;
  const vtkIdType np = mesh ? mesh->GetNumberOfPoints() : 0;
  // An empty offsets array counts -1 cells. 12 entries a face at most: the running offsets
  // stay within int32.
  if (!polys || nt < 0 || nt != mesh->GetNumberOfCells() ||
    nt > std::numeric_limits<std::int32_t>::max() / MaxBonesPerFace)
  {
    return lists;
  }
  std::vector<std::int32_t> trianglesCopy;
  const std::int32_t* tris = nt > 0 ? FlatTriangles(polys, nt, trianglesCopy) : nullptr;
  if (nt > 0 && !tris)
  {
    return lists;
  }
  if (FirstTriangleWithMissingPoint(tris, nt, np) >= 0)
  {
    return lists;
  }
  std::vector<std::int32_t> idsCopy;
  std::vector<float> weightsCopy;
  // Ids that are not integers within int become -1 (no bone); the validation reports them.
  vtkPointData* pd = mesh->GetPointData();
  const std::int32_t* ids = FlatPointIds(pd->GetArray(arrays::BoneIds), np, 4, idsCopy);
  const float* ws = FlatPointWeights(pd->GetArray(arrays::BoneWeights), np, 4, weightsCopy);
  if (!ids || !ws)
  {
    return lists;
  }

  vtkNew<vtkIntArray> offset;
  offset->SetName(arrays::FaceBoneOffset);
  offset->SetNumberOfValues(nt);
  vtkNew<vtkIntArray> count;
  count->SetName(arrays::FaceBoneCount);
  count->SetNumberOfValues(nt);
  const std::size_t ne = nt > 0 ? CountFaceBones(static_cast<std::size_t>(nt),
                                    tris,
                                    ids,
                                    offset->GetPointer(0),
                                    count->GetPointer(0),
                                    threads)
                                : 0;
  vtkNew<vtkIntArray> bones;
  bones->SetName(arrays::FaceBones);
  bones->SetNumberOfValues(static_cast<vtkIdType>(ne));
  vtkNew<vtkFloatArray> weights;
  weights->SetName(arrays::FaceBoneWeights);
  weights->SetNumberOfComponents(3);
  weights->SetNumberOfTuples(static_cast<vtkIdType>(ne));
  if (ne > 0)
  {
    FillFaceBones(static_cast<std::size_t>(nt),
      tris,
      ids,
      ws,
      offset->GetPointer(0),
      bones->GetPointer(0),
      weights->GetPointer(0),
      threads);
  }
  lists.Offset = offset;
  lists.Count = count;
  lists.Bones = bones;
  lists.Weights = weights;
  return lists;
}

FaceBoneArrays FaceBonesOf(vtkPolyData* mesh)
{
  if (!HasStoredFaceBones(mesh))
  {
    return DeriveFaceBones(mesh);
  }
  FaceBoneArrays lists;
  lists.Offset = mesh->GetCellData()->GetArray(arrays::FaceBoneOffset);
  lists.Count = mesh->GetCellData()->GetArray(arrays::FaceBoneCount);
  lists.Bones = mesh->GetFieldData()->GetArray(arrays::FaceBones);
  lists.Weights = mesh->GetFieldData()->GetArray(arrays::FaceBoneWeights);
  return lists;
}

void AddFaceBones(vtkPolyData* mesh, const FaceBoneArrays& lists)
{
  mesh->GetCellData()->AddArray(lists.Offset);
  mesh->GetCellData()->AddArray(lists.Count);
  mesh->GetFieldData()->AddArray(lists.Bones);
  mesh->GetFieldData()->AddArray(lists.Weights);
}

namespace
{
/// Offsets 0, 3, 6, ... (compared without overflow: a file may hold any offsets).
template<typename Offset>
bool AllTriangles(const Offset* offsets, vtkIdType nt)
{
  if (offsets[0] != 0)
  {
    return false;
  }
  for (vtkIdType c = 0; c < nt; ++c)
  {
    if (offsets[c + 1] != static_cast<Offset>(3 * (c + 1)))
    {
      return false;
    }
  }
  return true;
}
} // namespace

vtkIdType FirstTriangleWithMissingPoint(const std::int32_t* triangles,
  vtkIdType numberOfTriangles,
  vtkIdType numberOfPoints)
{
  for (vtkIdType i = 0; i < 3 * numberOfTriangles; ++i)
  {
    if (triangles[i] < 0 || triangles[i] >= numberOfPoints)
    {
      return i / 3;
    }
  }
  return -1;
}

const std::int32_t* FlatTriangles(vtkCellArray* polys,
  vtkIdType numberOfTriangles,
  std::vector<std::int32_t>& copy)
{
  const vtkIdType nt = numberOfTriangles;
  if (nt < 0 || polys->GetNumberOfConnectivityIds() != 3 * nt ||
    3 * nt > std::numeric_limits<std::int32_t>::max())
  {
    return nullptr;
  }
  if (polys->IsStorage64Bit())
  {
    if (!AllTriangles(polys->GetOffsetsArray64()->GetPointer(0), nt))
    {
      return nullptr;
    }
    const auto* conn = polys->GetConnectivityArray64()->GetPointer(0);
    copy.resize(static_cast<std::size_t>(3 * nt));
    // ids past int32 become -1: a missing point to the caller's range check
    for (vtkIdType i = 0; i < 3 * nt; ++i)
    {
      const auto id = conn[i];
      copy[static_cast<std::size_t>(i)] = id >= 0 && id <= std::numeric_limits<std::int32_t>::max()
        ? static_cast<std::int32_t>(id)
        : -1;
    }
    return copy.data();
  }
  if (!AllTriangles(polys->GetOffsetsArray32()->GetPointer(0), nt))
  {
    return nullptr;
  }
  return polys->GetConnectivityArray32()->GetPointer(0);
}
} // namespace treeremodel
