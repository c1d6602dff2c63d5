// SPDX-License-Identifier: BSD-3-Clause
#include "vtkSkinWeighter.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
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
  for (vtkIdType i = 0; i < np; ++i)
  {
    for (int c = 0; c < nc; ++c)
    {
      const int bone = static_cast<int>(bones->GetComponent(i, c));
      if (bone >= 0)
      {
        mesh.PointInfluences[static_cast<std::size_t>(i)].push_back(
          { bone, weights->GetComponent(i, c) });
      }
    }
  }
  mesh.Triangles.reserve(static_cast<std::size_t>(nt));
  vtkNew<vtkIdList> ids;
  vtkCellArray* polys = input->GetPolys();
  polys->InitTraversal();
  while (polys->GetNextCell(ids))
  {
    if (ids->GetNumberOfIds() != 3)
    {
      vtkErrorMacro(<< "Input must hold triangles only.");
      return 0;
    }
    mesh.Triangles.push_back({ static_cast<std::int32_t>(ids->GetId(0)),
      static_cast<std::int32_t>(ids->GetId(1)), static_cast<std::int32_t>(ids->GetId(2)) });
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
  for (vtkIdType i = 0; i < np; ++i)
  {
    for (int c = 0; c < 4; ++c)
    {
      boneIds->SetTypedComponent(i, c, skin.BoneIds[static_cast<std::size_t>(i)][c]);
      boneWeights->SetTypedComponent(i, c, skin.BoneWeights[static_cast<std::size_t>(i)][c]);
    }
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
  vtkNew<vtkIntArray> faceCount;
  faceCount->SetName("FaceBoneCount");
  faceCount->SetNumberOfValues(nt);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    faceOffset->SetValue(t, skin.FaceOffset[static_cast<std::size_t>(t)]);
    faceCount->SetValue(t, skin.FaceCount[static_cast<std::size_t>(t)]);
  }
  output->GetCellData()->AddArray(faceOffset);
  output->GetCellData()->AddArray(faceCount);

  const auto ne = static_cast<vtkIdType>(skin.FaceBones.size());
  vtkNew<vtkIntArray> faceBones;
  faceBones->SetName("FaceBones");
  faceBones->SetNumberOfValues(ne);
  vtkNew<vtkFloatArray> faceBoneWeights;
  faceBoneWeights->SetName("FaceBoneWeights");
  faceBoneWeights->SetNumberOfComponents(3);
  faceBoneWeights->SetNumberOfTuples(ne);
  for (vtkIdType e = 0; e < ne; ++e)
  {
    const auto k = static_cast<std::size_t>(e);
    faceBones->SetValue(e, skin.FaceBones[k]);
    faceBoneWeights->SetTuple3(
      e, skin.FaceBoneWeights[k][0], skin.FaceBoneWeights[k][1], skin.FaceBoneWeights[k][2]);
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
