// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWindAnimator.h"

#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include "BoneAnimation.h"
#include "SkeletonArrays.h"
#include "TreeDataValidation.h"

#include <algorithm>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkWindAnimator);

vtkWindAnimator::vtkWindAnimator() = default;

int vtkWindAnimator::RequestInformation(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const double range[2] = { this->TimeRange[0], std::max(this->TimeRange[0], this->TimeRange[1]) };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  if (this->NumberOfTimeSteps > 0)
  {
    std::vector<double> steps(static_cast<std::size_t>(this->NumberOfTimeSteps));
    const double span = range[1] - range[0];
    for (std::size_t i = 0; i < steps.size(); ++i)
    {
      steps[i] =
        steps.size() > 1 ? range[0] + span * static_cast<double>(i) / (steps.size() - 1) : range[0];
    }
    outInfo->Set(
      vtkStreamingDemandDrivenPipeline::TIME_STEPS(), steps.data(), static_cast<int>(steps.size()));
  }
  else
  {
    outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  }
  return 1;
}

int vtkWindAnimator::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  if (!input || !output)
  {
    return 0;
  }
  treeremodel::BoneTable bones;
  std::string error;
  // The bone table decides the poses of every frame downstream: checked whole, cycles too.
  if (!treeremodel::ValidateRemodelledTree(input, treeremodel::TreeBoneHierarchy, error) ||
    !treeremodel::BoneTableFromFieldData(input->GetFieldData(), bones, error))
  {
    vtkErrorMacro(<< "Invalid input: " << error << ".");
    output->Initialize();
    return 0;
  }

  double time = this->Time;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    time = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  treeremodel::WindParameters wind;
  wind.Strength = this->WindStrength;
  wind.Direction =
    glm::dvec3(this->WindDirection[0], this->WindDirection[1], this->WindDirection[2]);
  wind.GustStrength = this->GustStrength;
  wind.GustFrequency = this->GustFrequency;
  wind.GustFrontSpeed = this->GustFrontSpeed;
  wind.SwayFrequency = this->SwayFrequency;
  wind.Flexibility = this->Flexibility;
  wind.Seed = this->Seed;
  const std::vector<treeremodel::BonePose> poses = treeremodel::WindPoses(bones, wind, time);

  output->ShallowCopy(input);
  vtkFloatArray* array = treeremodel::NewBonePoseArray(poses);
  output->GetFieldData()->AddArray(array); // replaces an upstream BonePose
  array->Delete();
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), time);
  this->LastTime = time;
  return 1;
}

void vtkWindAnimator::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "WindStrength: " << this->WindStrength << "\n";
  os << indent << "WindDirection: " << this->WindDirection[0] << " " << this->WindDirection[1]
     << " " << this->WindDirection[2] << "\n";
  os << indent << "GustStrength: " << this->GustStrength << "\n";
  os << indent << "GustFrequency: " << this->GustFrequency << "\n";
  os << indent << "GustFrontSpeed: " << this->GustFrontSpeed << "\n";
  os << indent << "SwayFrequency: " << this->SwayFrequency << "\n";
  os << indent << "Flexibility: " << this->Flexibility << "\n";
  os << indent << "Seed: " << this->Seed << "\n";
  os << indent << "Time: " << this->Time << "\n";
  os << indent << "TimeRange: " << this->TimeRange[0] << " " << this->TimeRange[1] << "\n";
  os << indent << "NumberOfTimeSteps: " << this->NumberOfTimeSteps << "\n";
}
