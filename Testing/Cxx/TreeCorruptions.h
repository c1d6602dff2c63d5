// SPDX-License-Identifier: BSD-3-Clause
// Hostile remodelled trees (issue 14): a valid vtkTreeRemodeler output with one thing
// broken, as a .vtp could carry it. Shared by the filter tests (TestTreeDataValidation)
// and the mapper's (Rendering/TestTreeTessellationInvalidInput). Each corruption is
// applied to a deep copy, so the tree it starts from stays valid.
#ifndef TreeRemodel_TreeCorruptions_h
#define TreeRemodel_TreeCorruptions_h

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace treecorrupt
{
/// The consumers that read a corrupted array, and so must refuse it.
enum Reader : unsigned
{
  Refinement = 1u << 0, ///< vtkTreeRefinement
  Deformer = 1u << 1,   ///< vtkSkinDeformer (given a BonePose)
  Wind = 1u << 2,       ///< vtkWindAnimator
  Mapper = 1u << 3,     ///< vtkTreeTessellationMapper
};

struct Corruption
{
  std::string Name;
  std::string Expected; ///< in the error: the array and the bad tuple
  unsigned ReadBy;
  std::function<void(vtkPolyData*)> Apply;
};

inline vtkDataArray* Field(vtkPolyData* mesh, const char* name)
{
  return mesh->GetFieldData()->GetArray(name);
}

inline vtkIdType NumberOfBones(vtkPolyData* mesh)
{
  return Field(mesh, "BoneStart")->GetNumberOfTuples();
}

inline void SetConnectivity(vtkPolyData* mesh, vtkIdType index, vtkIdType value)
{
  vtkCellArray* polys = mesh->GetPolys();
  polys->GetConnectivityArray()->SetComponent(index, 0, static_cast<double>(value));
  polys->GetConnectivityArray()->Modified();
  polys->Modified();
}

/// A copy of `mesh`'s cell array `name` with `components` components and `tuples`
/// tuples (the first component repeated, or cut), in place of the original.
inline void ReshapeCellArray(vtkPolyData* mesh, const char* name, int components, vtkIdType tuples)
{
  vtkDataArray* from = mesh->GetCellData()->GetArray(name);
  vtkSmartPointer<vtkDataArray> to = vtk::TakeSmartPointer(from->NewInstance());
  to->SetName(name);
  to->SetNumberOfComponents(components);
  to->SetNumberOfTuples(tuples);
  for (vtkIdType i = 0; i < tuples; ++i)
  {
    for (int c = 0; c < components; ++c)
    {
      to->SetComponent(i, c, from->GetComponent(std::min(i, from->GetNumberOfTuples() - 1), 0));
    }
  }
  mesh->GetCellData()->RemoveArray(name);
  mesh->GetCellData()->AddArray(to);
}

/// Identity poses for `bones` bones (12 components), named BonePose.
inline vtkSmartPointer<vtkFloatArray> IdentityPoses(vtkIdType bones)
{
  auto poses = vtkSmartPointer<vtkFloatArray>::New();
  poses->SetName("BonePose");
  poses->SetNumberOfComponents(12);
  poses->SetNumberOfTuples(bones);
  for (vtkIdType b = 0; b < bones; ++b)
  {
    for (int c = 0; c < 12; ++c)
    {
      poses->SetComponent(b, c, (c == 0 || c == 5 || c == 10) ? 1.0 : 0.0);
    }
  }
  return poses;
}

/// Every corruption of the remodelled tree `mesh` (used for sizes only), which must store its
/// per-face bone lists (TreeFaceBones.h: AddFaceBones), as a file written with them does.
inline std::vector<Corruption> Corruptions(vtkPolyData* mesh)
{
  const vtkIdType points = mesh->GetNumberOfPoints();
  const vtkIdType bones = NumberOfBones(mesh);
  const vtkIdType entries = Field(mesh, "FaceBones")->GetNumberOfTuples();
  const vtkIdType cells = mesh->GetNumberOfCells();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::string pointCount = " (the mesh has " + std::to_string(points) + " points)";
  const std::string boneCount = " (there are " + std::to_string(bones) + " bones)";
  std::vector<Corruption> all;
  for (const vtkIdType id : { vtkIdType(-1), points, vtkIdType(1000000) })
  {
    all.push_back({ "connectivity " + std::to_string(id),
      "triangle 17 refers to point " + std::to_string(id) + pointCount,
      Refinement | Mapper,
      [id](vtkPolyData* m) { SetConnectivity(m, 3 * 17 + 1, id); } });
  }
  all.push_back({ "a quad among the triangles",
    "cell 5 is a polygon of 4 points; only triangles are read",
    Refinement | Mapper,
    [](vtkPolyData* m)
    {
      vtkNew<vtkCellArray> polys;
      vtkNew<vtkIdList> ids, next;
      for (vtkIdType c = 0; c < m->GetPolys()->GetNumberOfCells(); ++c)
      {
        m->GetPolys()->GetCellAtId(c, ids);
        if (c == 5)
        {
          m->GetPolys()->GetCellAtId(c + 1, next);
          ids->InsertNextId(next->GetId(0));
        }
        polys->InsertNextCell(ids);
      }
      m->SetPolys(polys);
    } });
  all.push_back({ "cell offsets running backwards",
    "the polygon offsets of cell 7",
    Refinement | Mapper,
    [](vtkPolyData* m)
    {
      vtkDataArray* offsets = m->GetPolys()->GetOffsetsArray();
      offsets->SetComponent(8, 0, offsets->GetComponent(6, 0));
      offsets->Modified();
    } });
  all.push_back({ "a NaN point",
    "point 3 is not finite (nan,",
    Refinement | Deformer | Mapper,
    [nan](vtkPolyData* m)
    {
      double p[3];
      m->GetPoints()->GetPoint(3, p);
      m->GetPoints()->SetPoint(3, nan, p[1], p[2]);
      m->GetPoints()->Modified();
    } });
  all.push_back({ "BoneIds past the bone table",
    "BoneIds of point 3 names bone 99999" + boneCount,
    Deformer,
    [](vtkPolyData* m)
    {
      m->GetPointData()->GetArray("BoneIds")->SetComponent(3, 1, 99999);
      m->GetPointData()->GetArray("BoneIds")->Modified();
    } });
  all.push_back({ "a NaN bone weight",
    "BoneWeights of point 4 is not finite",
    Deformer,
    [nan](vtkPolyData* m)
    {
      m->GetPointData()->GetArray("BoneWeights")->SetComponent(4, 0, nan);
      m->GetPointData()->GetArray("BoneWeights")->Modified();
    } });
  all.push_back({ "FaceBoneOffset past the end of FaceBones",
    "FaceBoneOffset and FaceBoneCount of face 10 give entries " + std::to_string(entries),
    Refinement | Mapper,
    [entries](vtkPolyData* m)
    {
      m->GetCellData()->GetArray("FaceBoneOffset")->SetComponent(10, 0, entries);
      m->GetCellData()->GetArray("FaceBoneOffset")->Modified();
    } });
  all.push_back({ "a FaceBoneCount of a million",
    "FaceBoneCount of face 11 is 1000000",
    Refinement | Mapper,
    [](vtkPolyData* m)
    {
      m->GetCellData()->GetArray("FaceBoneCount")->SetComponent(11, 0, 1000000);
      m->GetCellData()->GetArray("FaceBoneCount")->Modified();
    } });
  all.push_back({ "FaceBones naming a missing bone",
    "FaceBones entry 7 names bone " + std::to_string(bones) + boneCount,
    Refinement | Mapper,
    [bones](vtkPolyData* m)
    {
      Field(m, "FaceBones")->SetComponent(7, 0, static_cast<double>(bones));
      Field(m, "FaceBones")->Modified();
    } });
  // A .vtp may store any type: a double FaceBones holds what an int one cannot.
  const struct
  {
    const char* Name;
    double Value;
    const char* Shown;
  } badEntries[] = { { "a negative FaceBones entry", -1.0, "-1" },
    { "a FaceBones entry of 1.8e19", 1.8e19, "1.8e+19" },
    { "a NaN FaceBones entry", nan, "nan" },
    { "a fractional FaceBones entry", 2.5, "2.5" } };
  for (const auto& bad : badEntries)
  {
    all.push_back({ bad.Name,
      std::string("FaceBones entry 8 names bone ") + bad.Shown + boneCount,
      Refinement | Mapper,
      [bad](vtkPolyData* m)
      {
        vtkNew<vtkDoubleArray> entries;
        entries->DeepCopy(Field(m, "FaceBones"));
        entries->SetName("FaceBones");
        entries->SetComponent(8, 0, bad.Value);
        m->GetFieldData()->AddArray(entries); // replaces the int array of that name
      } });
  }
  all.push_back({ "a NaN face-bone weight",
    "FaceBoneWeights of entry 9 is not finite",
    Refinement | Mapper,
    [nan](vtkPolyData* m)
    {
      Field(m, "FaceBoneWeights")->SetComponent(9, 2, nan);
      Field(m, "FaceBoneWeights")->Modified();
    } });
  all.push_back({ "FaceArea with 2 components",
    "FaceArea must hold " + std::to_string(cells) + " tuples of 1 component",
    Refinement | Mapper,
    [cells](vtkPolyData* m) { ReshapeCellArray(m, "FaceArea", 2, cells); } });
  all.push_back({ "FaceArea with too few tuples",
    "FaceArea (cell data) holds " + std::to_string(cells - 1) + " tuples for " +
      std::to_string(cells) + " cells",
    Refinement | Mapper,
    [cells](vtkPolyData* m) { ReshapeCellArray(m, "FaceArea", 1, cells - 1); } });
  all.push_back({ "a face Level of a billion",
    "Level of face 2 is 1000000000",
    Refinement | Mapper,
    [](vtkPolyData* m)
    {
      m->GetCellData()->GetArray("Level")->SetComponent(2, 0, 1e9);
      m->GetCellData()->GetArray("Level")->Modified();
    } });
  all.push_back({ "a BoneParent cycle",
    "BoneParent has a cycle through bone 0",
    Wind,
    [](vtkPolyData* m)
    {
      // bone 1 continues the trunk from bone 0; bone 0 now hangs from it
      Field(m, "BoneParent")->SetComponent(0, 0, 1);
      Field(m, "BoneParent")->Modified();
    } });
  all.push_back({ "a BoneParent past the bone table",
    "BoneParent of bone 4 is 5000000",
    Wind,
    [](vtkPolyData* m)
    {
      Field(m, "BoneParent")->SetComponent(4, 0, 5e6);
      Field(m, "BoneParent")->Modified();
    } });
  all.push_back({ "a NaN BoneStart",
    "BoneStart of bone 2 is not finite",
    Refinement | Deformer | Wind | Mapper,
    [nan](vtkPolyData* m)
    {
      Field(m, "BoneStart")->SetComponent(2, 1, nan);
      Field(m, "BoneStart")->Modified();
    } });
  all.push_back({ "BoneArcLength with too few tuples",
    "BoneArcLength must hold " + std::to_string(bones) + " tuples of 2 components",
    Refinement | Mapper,
    [](vtkPolyData* m)
    {
      vtkDataArray* arc = Field(m, "BoneArcLength");
      arc->SetNumberOfTuples(arc->GetNumberOfTuples() - 1);
    } });
  all.push_back({ "TextureCoordinates with 1 component",
    "TextureCoordinates must hold " + std::to_string(points) + " tuples of 2 components",
    Refinement | Mapper,
    [points](vtkPolyData* m)
    {
      vtkNew<vtkFloatArray> uv;
      uv->SetName("TextureCoordinates");
      uv->SetNumberOfTuples(points);
      uv->FillValue(0.5f);
      m->GetPointData()->RemoveArray("TextureCoordinates");
      m->GetPointData()->SetTCoords(uv);
    } });
  all.push_back({ "a BonePose of the wrong size",
    "BonePose must hold one pose per bone (" + std::to_string(bones) + " tuples",
    Refinement | Deformer,
    [bones](vtkPolyData* m) { m->GetFieldData()->AddArray(IdentityPoses(bones - 1)); } });
  all.push_back({ "a NaN BonePose",
    "BonePose of bone 6 is not finite",
    Refinement | Deformer,
    [bones, nan](vtkPolyData* m)
    {
      auto poses = IdentityPoses(bones);
      poses->SetComponent(6, 3, nan);
      m->GetFieldData()->AddArray(poses);
    } });
  return all;
}

/// A deep copy of `tree` with `corruption` applied.
inline vtkSmartPointer<vtkPolyData> Corrupted(vtkPolyData* tree, const Corruption& corruption)
{
  auto copy = vtkSmartPointer<vtkPolyData>::New();
  copy->DeepCopy(tree);
  corruption.Apply(copy);
  return copy;
}
} // namespace treecorrupt
#endif
