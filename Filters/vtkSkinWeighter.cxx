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
#include "TreeFaceBones.h"
#include "TreeWorkControl.h"

#include <algorithm>
#include <cstdint>
#include <vector>

vtkStandardNewMacro(vtkSkinWeighter);

namespace
{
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

/// SelectedBone (if any) is one of the tree's bones: vtkBranchWrapper's bone table, else those
/// the influences name. Reports an error if not.
bool SelectedBoneExists(vtkAlgorithm* self, vtkPolyData* input, vtkDataArray* bones, int selected)
{
  if (selected < 0)
  {
    return true;
  }
  vtkDataArray* table = input->GetFieldData()->GetArray(treeremodel::arrays::BoneStart);
  double largest = -1.0;
  for (vtkIdType i = 0; !table && i < bones->GetNumberOfTuples(); ++i)
  {
    for (int c = 0; c < bones->GetNumberOfComponents(); ++c)
    {
      largest = std::max(largest, bones->GetComponent(i, c));
    }
  }
  const vtkIdType count =
    table ? table->GetNumberOfTuples() : static_cast<vtkIdType>(largest + 1.0);
  if (selected >= count)
  {
    vtkErrorWithObjectMacro(self,
      << "SelectedBone " << selected << " is out of range: the tree has " << count << " bones.");
    return false;
  }
  return true;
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
  if (!SelectedBoneExists(this, input, bones, this->SelectedBone))
  {
    return 0;
  }
  // vtkBranchWrapper's own arrays are read in place; other types (an older file with double
  // weights) are converted once, ids that are not integers within int as no bone
  std::vector<std::int32_t> influenceBonesCopy;
  std::vector<float> influenceWeightsCopy;
  const std::int32_t* influenceBones = treeremodel::FlatPointIds(bones, np, nc, influenceBonesCopy);
  const float* influenceWeights =
    treeremodel::FlatPointWeights(weights, np, nc, influenceWeightsCopy);
  if (!influenceBones || !influenceWeights)
  {
    vtkErrorMacro(<< "InfluenceBones and InfluenceWeights must have one tuple per point.");
    return 0;
  }
  std::vector<std::int32_t> trianglesCopy;
  const std::int32_t* tris = treeremodel::FlatTriangles(input->GetPolys(), nt, trianglesCopy);
  if (!tris)
  {
    vtkErrorMacro(<< "Input must hold triangles only.");
    return 0;
  }
  const vtkIdType missing = treeremodel::FirstTriangleWithMissingPoint(tris, nt, np);
  if (missing >= 0)
  {
    vtkErrorMacro(<< "Triangle " << missing << " refers to a missing point.");
    return 0;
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
  if (!this->KeepInfluences)
  {
    // consumed here: the normalised BoneIds/BoneWeights below replace them
    output->GetPointData()->RemoveArray(treeremodel::arrays::InfluenceBones);
    output->GetPointData()->RemoveArray(treeremodel::arrays::InfluenceWeights);
  }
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
    static_cast<std::size_t>(np), nc, influenceBones, influenceWeights, ids, ws));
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

  if (this->StoreFaceBones)
  {
    const treeremodel::FaceBoneArrays lists = treeremodel::DeriveFaceBones(output);
    if (!lists)
    {
      vtkErrorMacro(<< "Cannot list the faces' bones.");
      output->Initialize();
      return 0;
    }
    treeremodel::AddFaceBones(output, lists);
    if (aborted())
    {
      return 0;
    }
  }
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkSkinWeighter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SelectedBone: " << this->SelectedBone << "\n";
  os << indent << "StoreFaceBones: " << (this->StoreFaceBones ? "On" : "Off") << "\n";
  os << indent << "KeepInfluences: " << (this->KeepInfluences ? "On" : "Off") << "\n";
  os << indent << "NumberOfTruncatedVertices: " << this->NumberOfTruncatedVertices << "\n";
}
