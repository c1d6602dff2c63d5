// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWindAnimator.h"

#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include "BoneAnimation.h"
#include "SkeletonArrays.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"

#include <algorithm>
#include <cmath>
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

vtkTypeBool vtkWindAnimator::ProcessRequest(vtkInformation* request,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA_OBJECT()))
  {
    // The output's type follows the input's: a forest gives a forest.
    const bool forest =
      vtkPartitionedDataSetCollection::SafeDownCast(vtkDataObject::GetData(inputVector[0], 0));
    vtkInformation* info = outputVector->GetInformationObject(0);
    vtkDataObject* output = info->Get(vtkDataObject::DATA_OBJECT());
    if (forest ? !vtkPartitionedDataSetCollection::SafeDownCast(output)
               : !vtkPolyData::SafeDownCast(output))
    {
      vtkSmartPointer<vtkDataObject> created;
      if (forest)
      {
        created = vtkSmartPointer<vtkPartitionedDataSetCollection>::New();
      }
      else
      {
        created = vtkSmartPointer<vtkPolyData>::New();
      }
      info->Set(vtkDataObject::DATA_OBJECT(), created);
    }
    return 1;
  }
  return this->Superclass::ProcessRequest(request, inputVector, outputVector);
}

int vtkWindAnimator::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPartitionedDataSetCollection");
  return 1;
}

int vtkWindAnimator::FillOutputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkDataObject");
  return 1;
}

int vtkWindAnimator::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  double time = this->Time;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    time = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  auto* forest = vtkPartitionedDataSetCollection::GetData(inputVector[0], 0);
  auto* forestOutput = vtkPartitionedDataSetCollection::GetData(outputVector, 0);
  if (forest && forestOutput)
  {
    // Tree by tree: each instance keeps its shared geometry and gets poses of its own.
    forestOutput->Initialize();
    forestOutput->CopyStructure(forest);
    forestOutput->GetFieldData()->ShallowCopy(forest->GetFieldData());
    const unsigned int blocks = forest->GetNumberOfPartitionedDataSets();
    for (unsigned int b = 0; b < blocks; ++b)
    {
      vtkPartitionedDataSet* in = forest->GetPartitionedDataSet(b);
      vtkNew<vtkPartitionedDataSet> out;
      for (unsigned int p = 0; in && p < in->GetNumberOfPartitions(); ++p)
      {
        auto* tree = vtkPolyData::SafeDownCast(in->GetPartition(p));
        if (!tree)
        {
          continue;
        }
        vtkNew<vtkPolyData> posed;
        if (!this->PoseTree(tree, posed, time))
        {
          const char* name = forest->HasMetaData(b)
            ? forest->GetMetaData(b)->Get(vtkCompositeDataSet::NAME())
            : nullptr;
          vtkErrorMacro(<< "Tree " << b << " (" << (name ? name : "unnamed")
                        << ") cannot be posed.");
          forestOutput->Initialize();
          return 0;
        }
        out->SetPartition(p, posed);
      }
      forestOutput->SetPartitionedDataSet(b, out);
      if (forest->HasMetaData(b))
      {
        forestOutput->GetMetaData(b)->Copy(forest->GetMetaData(b));
      }
      this->UpdateProgress(static_cast<double>(b + 1) / blocks);
    }
    forestOutput->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), time);
    this->LastTime = time;
    return 1;
  }
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (!input || !output)
  {
    return 0;
  }
  if (!this->PoseTree(input, output, time))
  {
    return 0;
  }
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), time);
  this->LastTime = time;
  return 1;
}

int vtkWindAnimator::PoseTree(vtkPolyData* input, vtkPolyData* output, double time)
{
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
  // A forest's tree (vtkTreeForestReader's TreePlacement): its geometry is in its source
  // coordinates, so the wind turns into them, and the gust front reaches the tree when it has come
  // as far downwind as the tree stands.
  auto* placement = vtkDataArray::SafeDownCast(
    input->GetFieldData()->GetAbstractArray(treeremodel::arrays::TreePlacement));
  if (placement && placement->GetNumberOfComponents() == 16 && placement->GetNumberOfTuples() == 1)
  {
    double m[16];
    placement->GetTuple(0, m);
    const glm::dvec3 world = glm::length(wind.Direction) > 0.0 ? glm::normalize(wind.Direction)
                                                               : glm::dvec3(1.0, 0.0, 0.0);
    const glm::dvec3 position(m[3], m[7], m[11]);
    const glm::dvec3 local(m[0] * world.x + m[4] * world.y + m[8] * world.z,
      m[1] * world.x + m[5] * world.y + m[9] * world.z,
      m[2] * world.x + m[6] * world.y + m[10] * world.z);
    const double delay = glm::dot(position, world) / this->GustFrontSpeed;
    if (!std::isfinite(delay) || !std::isfinite(glm::length(local)))
    {
      vtkErrorMacro(<< "Invalid input: TreePlacement is not finite.");
      output->Initialize();
      return 0;
    }
    time -= delay;
    wind.Direction = local;
  }
  const std::vector<treeremodel::BonePose> poses = treeremodel::WindPoses(bones, wind, time);

  output->ShallowCopy(input);
  vtkFloatArray* array = treeremodel::NewBonePoseArray(poses);
  output->GetFieldData()->AddArray(array); // replaces an upstream BonePose
  array->Delete();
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
