// SPDX-License-Identifier: BSD-3-Clause
#include "vtkSkinDeformer.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"

#include "BoneAnimation.h"
#include "SkeletonArrays.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"

#include <string>
#include <vector>

vtkStandardNewMacro(vtkSkinDeformer);

namespace
{
// Copies `array` (3 components per tuple) with every tuple passed through `move`.
template<typename Move>
vtkSmartPointer<vtkDataArray> Moved(vtkDataArray* array, const Move& move)
{
  vtkSmartPointer<vtkDataArray> out = vtk::TakeSmartPointer(array->NewInstance());
  out->DeepCopy(array);
  vtkSMPTools::For(0,
    array->GetNumberOfTuples(),
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType i = begin; i < end; ++i)
      {
        double v[3];
        array->GetTuple(i, v);
        const glm::vec3 r = move(i, glm::vec3(v[0], v[1], v[2]));
        out->SetTuple3(i, r.x, r.y, r.z);
      }
    });
  return out;
}
} // namespace

int vtkSkinDeformer::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (!input || !output)
  {
    return 0;
  }
  vtkFieldData* fd = input->GetFieldData();
  vtkDataArray* poseArray = fd ? fd->GetArray(treeremodel::arrays::BonePose) : nullptr;
  if (!poseArray)
  {
    output->ShallowCopy(input);
    return 1;
  }
  // What the skinning follows: every bone id of a point, the poses of every bone.
  std::string error;
  if (!treeremodel::ValidateRemodelledTree(input,
        treeremodel::TreePoints | treeremodel::TreePointBones | treeremodel::TreeNormals |
          treeremodel::TreeBonePose,
        error))
  {
    vtkErrorMacro(<< "Invalid input: " << error << ".");
    output->Initialize();
    return 0;
  }
  vtkDataArray* start = fd->GetArray(treeremodel::arrays::BoneStart);
  vtkDataArray* end = fd->GetArray(treeremodel::arrays::BoneEnd);
  vtkDataArray* ids = input->GetPointData()->GetArray(treeremodel::arrays::BoneIds);
  vtkDataArray* weights = input->GetPointData()->GetArray(treeremodel::arrays::BoneWeights);
  const vtkIdType numPoints = input->GetNumberOfPoints();
  std::vector<treeremodel::BonePose> poses;
  const auto numBones = static_cast<std::size_t>(start->GetNumberOfTuples());
  if (!treeremodel::BonePosesFromArray(poseArray, numBones, poses, error))
  {
    vtkErrorMacro(<< "Input's " << error << ".");
    output->Initialize();
    return 0;
  }

  // Bones and weights once, as the skinning reads them (ids in [-1, bones): TreePointBones).
  std::vector<int> boneIds(static_cast<std::size_t>(4 * numPoints));
  std::vector<float> boneWeights(static_cast<std::size_t>(4 * numPoints));
  for (vtkIdType i = 0; i < numPoints; ++i)
  {
    for (int k = 0; k < 4; ++k)
    {
      boneIds[static_cast<std::size_t>(4 * i + k)] = static_cast<int>(ids->GetComponent(i, k));
      boneWeights[static_cast<std::size_t>(4 * i + k)] =
        static_cast<float>(weights->GetComponent(i, k));
    }
  }
  auto skinPoint = [&](vtkIdType i, glm::vec3 p)
  {
    const auto o = static_cast<std::size_t>(4 * i);
    return treeremodel::SkinPoint(p, &boneIds[o], &boneWeights[o], 4, poses);
  };
  auto skinNormal = [&](vtkIdType i, glm::vec3 n)
  {
    const auto o = static_cast<std::size_t>(4 * i);
    return treeremodel::SkinDirection(n, &boneIds[o], &boneWeights[o], 4, poses);
  };
  auto poseOfBone = [&](vtkIdType b, glm::vec3 p)
  { return treeremodel::ApplyPose(poses[static_cast<std::size_t>(b)], p); };

  output->ShallowCopy(input);
  this->UpdateProgress(0.1);
  if (vtkPoints* rest = input->GetPoints()) // none in an empty mesh
  {
    vtkNew<vtkPoints> points;
    points->SetData(Moved(rest->GetData(), skinPoint));
    output->SetPoints(points);
  }
  if (vtkDataArray* normals = input->GetPointData()->GetNormals())
  {
    vtkSmartPointer<vtkDataArray> moved = Moved(normals, skinNormal);
    output->GetPointData()->SetNormals(moved);
  }
  this->UpdateProgress(0.9);
  // The posed bones, so that the output's skeleton matches its surface.
  vtkFieldData* outFd = output->GetFieldData();
  outFd->AddArray(Moved(start, poseOfBone));
  outFd->AddArray(Moved(end, poseOfBone));
  outFd->RemoveArray(treeremodel::arrays::BonePose);
  return 1;
}

void vtkSkinDeformer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}
