// SPDX-License-Identifier: BSD-3-Clause
#include "vtkSkinWeighter.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

#include "ParallelFor.h"
#include "SkinWeights.h"
#include "TreeArrayNames.h"
#include "TreeWorkControl.h"

#include <algorithm>
#include <cstdint>
#include <vector>

vtkStandardNewMacro(vtkSkinWeighter);

namespace
{
/// The construction influences as flat int32 / float arrays: vtkBranchWrapper's own arrays are
/// read in place; other types (e.g. an older file with double weights) are converted once.
struct FlatInfluences
{
  std::vector<std::int32_t> BonesCopy;
  std::vector<float> WeightsCopy;
  const std::int32_t* Bones = nullptr;
  const float* Weights = nullptr;

  FlatInfluences(vtkDataArray* bones, vtkDataArray* weights, vtkIdType np, int nc)
  {
    const auto n = static_cast<std::size_t>(np) * static_cast<std::size_t>(nc);
    if (auto* typed = vtkIntArray::SafeDownCast(bones))
    {
      this->Bones = typed->GetPointer(0);
    }
    else
    {
      this->BonesCopy.resize(n);
      for (vtkIdType i = 0; i < np; ++i)
      {
        for (int c = 0; c < nc; ++c)
        {
          this->BonesCopy[static_cast<std::size_t>(i) * nc + c] =
            static_cast<std::int32_t>(bones->GetComponent(i, c));
        }
      }
      this->Bones = this->BonesCopy.data();
    }
    if (auto* typed = vtkFloatArray::SafeDownCast(weights))
    {
      this->Weights = typed->GetPointer(0);
    }
    else
    {
      this->WeightsCopy.resize(n);
      for (vtkIdType i = 0; i < np; ++i)
      {
        for (int c = 0; c < nc; ++c)
        {
          this->WeightsCopy[static_cast<std::size_t>(i) * nc + c] =
            static_cast<float>(weights->GetComponent(i, c));
        }
      }
      this->Weights = this->WeightsCopy.data();
    }
  }
};

/// Triangles as a flat id array: the connectivity itself when it is 32-bit (all cells are
/// triangles iff the offsets are 0, 3, 6, ...), else converted into `copy`. Null if a cell is
/// not a triangle.
const std::int32_t* FlatTriangles(vtkCellArray* polys,
  vtkIdType nt,
  std::vector<std::int32_t>& copy)
{
  const std::int32_t* tris = nullptr;
  bool triangles = polys->GetNumberOfConnectivityIds() == 3 * nt;
  if (triangles && polys->IsStorage64Bit())
  {
    const auto* offsets = polys->GetOffsetsArray64()->GetPointer(0);
    const auto* conn = polys->GetConnectivityArray64()->GetPointer(0);
    copy.resize(static_cast<std::size_t>(3 * nt));
    for (vtkIdType c = 0; c < nt && triangles; ++c)
    {
      triangles = offsets[c + 1] - offsets[c] == 3;
    }
    for (vtkIdType i = 0; i < 3 * nt && triangles; ++i)
    {
      copy[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(conn[i]);
    }
    tris = copy.data();
  }
  else if (triangles)
  {
    const auto* offsets = polys->GetOffsetsArray32()->GetPointer(0);
    for (vtkIdType c = 0; c < nt && triangles; ++c)
    {
      triangles = offsets[c + 1] - offsets[c] == 3;
    }
    tris = polys->GetConnectivityArray32()->GetPointer(0);
  }
  return triangles ? tris : nullptr;
}

/// SelectedBoneWeight: each vertex's weight of `bone` (0 where it has none), the active scalars.
void AddSelectedBoneWeight(vtkPolyData* output,
  vtkIdType np,
  const std::int32_t* ids,
  const float* ws,
  int bone)
{
  vtkNew<vtkFloatArray> selected;
  selected->SetName(treeremodel::arrays::SelectedBoneWeight);
  selected->SetNumberOfValues(np);
  float* sel = selected->GetPointer(0);
  for (vtkIdType i = 0; i < np; ++i)
  {
    float w = 0.0f;
    for (int c = 0; c < 4; ++c)
    {
      if (ids[4 * i + c] == bone)
      {
        w = ws[4 * i + c];
      }
    }
    sel[i] = w;
  }
  output->GetPointData()->AddArray(selected);
  output->GetPointData()->SetActiveScalars(treeremodel::arrays::SelectedBoneWeight);
}

/// The per-face bone lists: cell data FaceBoneOffset / FaceBoneCount into the field data
/// FaceBones / FaceBoneWeights.
void AddFaceBones(vtkAlgorithm* self,
  vtkPolyData* output,
  vtkIdType nt,
  const std::int32_t* tris,
  const std::int32_t* ids,
  const float* ws)
{
  vtkNew<vtkIntArray> faceOffset;
  faceOffset->SetName(treeremodel::arrays::FaceBoneOffset);
  faceOffset->SetNumberOfValues(nt);
  vtkNew<vtkIntArray> faceCount;
  faceCount->SetName(treeremodel::arrays::FaceBoneCount);
  faceCount->SetNumberOfValues(nt);
  const std::size_t ne = treeremodel::CountFaceBones(
    static_cast<std::size_t>(nt), tris, ids, faceOffset->GetPointer(0), faceCount->GetPointer(0));
  output->GetCellData()->AddArray(faceOffset);
  output->GetCellData()->AddArray(faceCount);
  self->UpdateProgress(0.75);

  vtkNew<vtkIntArray> faceBones;
  faceBones->SetName(treeremodel::arrays::FaceBones);
  faceBones->SetNumberOfValues(static_cast<vtkIdType>(ne));
  vtkNew<vtkFloatArray> faceBoneWeights;
  faceBoneWeights->SetName(treeremodel::arrays::FaceBoneWeights);
  faceBoneWeights->SetNumberOfComponents(3);
  faceBoneWeights->SetNumberOfTuples(static_cast<vtkIdType>(ne));
  treeremodel::FillFaceBones(static_cast<std::size_t>(nt),
    tris,
    ids,
    ws,
    faceOffset->GetPointer(0),
    faceBones->GetPointer(0),
    faceBoneWeights->GetPointer(0));
  output->GetFieldData()->AddArray(faceBones);
  output->GetFieldData()->AddArray(faceBoneWeights);
}
} // namespace

//------------------------------------------------------------------------------
int vtkSkinWeighter::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  this->NumberOfTruncatedVertices = 0;
  if (!input || input->GetNumberOfCells() == 0)
  {
    vtkWarningMacro(<< "Empty mesh: no weights.");
    return 1;
  }
  vtkDataArray* bones = input->GetPointData()->GetArray(treeremodel::arrays::InfluenceBones);
  vtkDataArray* weights = input->GetPointData()->GetArray(treeremodel::arrays::InfluenceWeights);
  if (!bones || !weights || bones->GetNumberOfComponents() != weights->GetNumberOfComponents() ||
    bones->GetNumberOfTuples() != input->GetNumberOfPoints() ||
    weights->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    vtkErrorMacro(<< "Input lacks the construction influences (point data InfluenceBones and "
                     "InfluenceWeights): connect the output of vtkBranchWrapper.");
    return 0;
  }
  const vtkIdType np = input->GetNumberOfPoints();
  const vtkIdType nt = input->GetNumberOfPolys();
  if (nt != input->GetNumberOfCells())
  {
    vtkErrorMacro(<< "Input must hold triangles only.");
    return 0;
  }

  const int nc = bones->GetNumberOfComponents();
  if (this->SelectedBone >= 0)
  {
    // The bones: vtkBranchWrapper's bone table, else those the influences name.
    vtkDataArray* table = input->GetFieldData()->GetArray(treeremodel::arrays::BoneStart);
    double largest = -1.0;
    for (vtkIdType i = 0; !table && i < np; ++i)
    {
      for (int c = 0; c < nc; ++c)
      {
        largest = std::max(largest, bones->GetComponent(i, c));
      }
    }
    const vtkIdType count =
      table ? table->GetNumberOfTuples() : static_cast<vtkIdType>(largest + 1.0);
    if (this->SelectedBone >= count)
    {
      vtkErrorMacro(<< "SelectedBone " << this->SelectedBone << " is out of range: the tree has "
                    << count << " bones.");
      return 0;
    }
  }
  const FlatInfluences influences(bones, weights, np, nc);
  std::vector<std::int32_t> trianglesCopy;
  const std::int32_t* tris = FlatTriangles(input->GetPolys(), nt, trianglesCopy);
  if (!tris)
  {
    vtkErrorMacro(<< "Input must hold triangles only.");
    return 0;
  }
  for (vtkIdType i = 0; i < 3 * nt; ++i)
  {
    if (tris[i] < 0 || tris[i] >= np)
    {
      vtkErrorMacro(<< "Triangle " << i / 3 << " refers to a missing point.");
      return 0;
    }
  }
  this->UpdateProgress(0.2);
  const auto aborted = [this, output]
  { return treeremodel::ReportAborted(this, "skin weights", output); };
  if (aborted())
  {
    return 0;
  }

  // Computed straight into the output arrays (no intermediate copies).
  output->ShallowCopy(input);
  vtkNew<vtkIntArray> boneIds;
  boneIds->SetName(treeremodel::arrays::BoneIds);
  boneIds->SetNumberOfComponents(4);
  boneIds->SetNumberOfTuples(np);
  vtkNew<vtkFloatArray> boneWeights;
  boneWeights->SetName(treeremodel::arrays::BoneWeights);
  boneWeights->SetNumberOfComponents(4);
  boneWeights->SetNumberOfTuples(np);
  std::int32_t* ids = boneIds->GetPointer(0);
  float* ws = boneWeights->GetPointer(0);
  this->NumberOfTruncatedVertices = static_cast<vtkIdType>(treeremodel::ComputeVertexWeights(
    static_cast<std::size_t>(np), nc, influences.Bones, influences.Weights, ids, ws));
  output->GetPointData()->AddArray(boneIds);
  output->GetPointData()->AddArray(boneWeights);
  if (this->SelectedBone >= 0)
  {
    AddSelectedBoneWeight(output, np, ids, ws, this->SelectedBone);
  }
  this->UpdateProgress(0.5);
  if (aborted())
  {
    return 0;
  }

  AddFaceBones(this, output, nt, tris, ids, ws);
  if (aborted())
  {
    return 0;
  }
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkSkinWeighter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SelectedBone: " << this->SelectedBone << "\n";
  os << indent << "NumberOfTruncatedVertices: " << this->NumberOfTruncatedVertices << "\n";
}
