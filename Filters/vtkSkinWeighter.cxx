// SPDX-License-Identifier: BSD-3-Clause
#include "vtkSkinWeighter.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

#include "SkinWeights.h"

#include <algorithm>

vtkStandardNewMacro(vtkSkinWeighter);

//------------------------------------------------------------------------------
int vtkSkinWeighter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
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
  vtkDataArray* bones = input->GetPointData()->GetArray("InfluenceBones");
  vtkDataArray* weights = input->GetPointData()->GetArray("InfluenceWeights");
  if (!bones || !weights || bones->GetNumberOfComponents() != weights->GetNumberOfComponents())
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

  treeremodel::WrappedMesh mesh;
  mesh.Points.resize(static_cast<std::size_t>(np));
  mesh.PointInfluences.resize(static_cast<std::size_t>(np));
  const int nc = bones->GetNumberOfComponents();
  auto* bonesInt = vtkIntArray::SafeDownCast(bones);
  auto* weightsDouble = vtkDoubleArray::SafeDownCast(weights);
  for (vtkIdType i = 0; i < np; ++i)
  {
    auto& influences = mesh.PointInfluences[static_cast<std::size_t>(i)];
    for (int c = 0; c < nc; ++c)
    {
      // Typed access when the arrays are what vtkBranchWrapper writes (they may
      // come back from a file as other types).
      const int bone = bonesInt ? bonesInt->GetTypedComponent(i, c)
                                : static_cast<int>(bones->GetComponent(i, c));
      if (bone >= 0)
      {
        influences.push_back({ bone,
          weightsDouble ? weightsDouble->GetTypedComponent(i, c) : weights->GetComponent(i, c) });
      }
    }
  }
  mesh.Triangles.reserve(static_cast<std::size_t>(nt));
  vtkCellArray* polys = input->GetPolys();
  bool triangles = true;
  polys->Visit([&](auto* state) {
    for (vtkIdType c = 0; c < state->GetNumberOfCells(); ++c)
    {
      const auto range = state->GetCellRange(c);
      if (range.size() != 3)
      {
        triangles = false;
        return;
      }
      mesh.Triangles.push_back({ static_cast<std::int32_t>(range[0]),
        static_cast<std::int32_t>(range[1]), static_cast<std::int32_t>(range[2]) });
    }
  });
  if (!triangles)
  {
    vtkErrorMacro(<< "Input must hold triangles only.");
    return 0;
  }
  this->UpdateProgress(0.3);

  const treeremodel::SkinWeights skin = treeremodel::ComputeSkinWeights(mesh);
  this->NumberOfTruncatedVertices = static_cast<vtkIdType>(skin.TruncatedVertices);
  this->UpdateProgress(0.8);

  output->ShallowCopy(input);
  vtkNew<vtkIntArray> boneIds;
  boneIds->SetName("BoneIds");
  boneIds->SetNumberOfComponents(4);
  boneIds->SetNumberOfTuples(np);
  vtkNew<vtkFloatArray> boneWeights;
  boneWeights->SetName("BoneWeights");
  boneWeights->SetNumberOfComponents(4);
  boneWeights->SetNumberOfTuples(np);
  for (std::size_t i = 0; i < skin.BoneIds.size(); ++i)
  {
    std::copy_n(skin.BoneIds[i].data(), 4, boneIds->GetPointer(0) + 4 * i);
    std::copy_n(skin.BoneWeights[i].data(), 4, boneWeights->GetPointer(0) + 4 * i);
  }
  output->GetPointData()->AddArray(boneIds);
  output->GetPointData()->AddArray(boneWeights);
  if (this->SelectedBone >= 0)
  {
    vtkNew<vtkFloatArray> selected;
    selected->SetName("SelectedBoneWeight");
    selected->SetNumberOfValues(np);
    for (vtkIdType i = 0; i < np; ++i)
    {
      float w = 0.0f;
      for (int c = 0; c < 4; ++c)
      {
        if (skin.BoneIds[static_cast<std::size_t>(i)][c] == this->SelectedBone)
        {
          w = skin.BoneWeights[static_cast<std::size_t>(i)][c];
        }
      }
      selected->SetValue(i, w);
    }
    output->GetPointData()->AddArray(selected);
    output->GetPointData()->SetActiveScalars("SelectedBoneWeight");
  }

  vtkNew<vtkIntArray> faceOffset;
  faceOffset->SetName("FaceBoneOffset");
  faceOffset->SetNumberOfValues(nt);
  std::copy(skin.FaceOffset.begin(), skin.FaceOffset.end(), faceOffset->GetPointer(0));
  vtkNew<vtkIntArray> faceCount;
  faceCount->SetName("FaceBoneCount");
  faceCount->SetNumberOfValues(nt);
  std::copy(skin.FaceCount.begin(), skin.FaceCount.end(), faceCount->GetPointer(0));
  output->GetCellData()->AddArray(faceOffset);
  output->GetCellData()->AddArray(faceCount);

  const auto ne = static_cast<vtkIdType>(skin.FaceBones.size());
  vtkNew<vtkIntArray> faceBones;
  faceBones->SetName("FaceBones");
  faceBones->SetNumberOfValues(ne);
  std::copy(skin.FaceBones.begin(), skin.FaceBones.end(), faceBones->GetPointer(0));
  vtkNew<vtkFloatArray> faceBoneWeights;
  faceBoneWeights->SetName("FaceBoneWeights");
  faceBoneWeights->SetNumberOfComponents(3);
  faceBoneWeights->SetNumberOfTuples(ne);
  for (std::size_t e = 0; e < skin.FaceBoneWeights.size(); ++e)
  {
    std::copy_n(skin.FaceBoneWeights[e].data(), 3, faceBoneWeights->GetPointer(0) + 3 * e);
  }
  output->GetFieldData()->AddArray(faceBones);
  output->GetFieldData()->AddArray(faceBoneWeights);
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
