// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWindAnimator.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationIntegerVectorKey.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include "BoneAnimation.h"
#include "SkeletonArrays.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"
#include "TreeFaceBones.h"
#include "TreeForestOutputs.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkWindAnimator);
vtkInformationKeyMacro(vtkWindAnimator, POSED_BONES, IntegerVector);

// What stays while the input does not change: its checked bone table and, per bone, the
// shallowest level that needs it posed (its own, or that of a face weighted to it); and the
// buffers of the last pose.
struct vtkWindAnimator::PoseCache
{
  vtkPolyData* Input = nullptr; // identity only
  vtkMTimeType InputTime = 0;
  treeremodel::BoneTable Bones;
  std::vector<int> PoseLevels;
  int MaskLevel = -2;
  std::vector<char> Mask;
  std::vector<treeremodel::BonePose> Poses;
  treeremodel::WindPoseWorkspace Work; // prepared for Mask
  vtkSmartPointer<vtkFloatArray> Array;
  bool ArrayStale = true;              // Array's unposed bones are not yet the rest pose of Mask
  std::vector<int> PosedIds;           // POSED_BONES: Mask's bones, ascending; empty: every bone
  vtkFloatArray* KeyedArray = nullptr; // identity of the array that carries PosedIds
};

vtkWindAnimator::vtkWindAnimator()
  : Cache(new PoseCache)
{
}

vtkWindAnimator::~vtkWindAnimator() = default;

namespace
{
/// An id read from an array of any type; -1 (no id) for NaN, negatives and values past
/// vtkIdType, which a cast would make undefined.
vtkIdType IdOf(double value)
{
  return treeremodel::IndexFromValue(value, VTK_ID_MAX);
}

// Per bone, the shallowest level of a face weighted to it, or its own level if shallower. A
// face reaches the bones of its corners: those of its stored lists where the mesh has them (as
// the mapper blends them), else its corners' BoneIds, read directly rather than deriving the
// lists (a third of the mesh at 10^5 branches) for this alone.
std::vector<int> BonePoseLevels(vtkPolyData* input, const treeremodel::BoneTable& bones)
{
  std::vector<int> levels(bones.Level);
  vtkDataArray* level = input->GetCellData()->GetArray(treeremodel::arrays::Level);
  if (!level)
  {
    return levels;
  }
  auto lower = [&levels](vtkIdType bone, double faceLevel)
  {
    if (bone >= 0 && bone < static_cast<vtkIdType>(levels.size()))
    {
      int& bl = levels[static_cast<std::size_t>(bone)];
      bl = std::min(bl, static_cast<int>(faceLevel));
    }
  };
  if (treeremodel::HasStoredFaceBones(input))
  {
    const treeremodel::FaceBoneArrays lists = treeremodel::FaceBonesOf(input);
    if (!lists)
    {
      return levels;
    }
    const vtkIdType cells = std::min({ level->GetNumberOfTuples(),
      lists.Offset->GetNumberOfTuples(),
      lists.Count->GetNumberOfTuples() });
    const vtkIdType entries = lists.Bones->GetNumberOfTuples();
    for (vtkIdType c = 0; c < cells; ++c)
    {
      const double l = level->GetComponent(c, 0);
      const vtkIdType first = IdOf(lists.Offset->GetComponent(c, 0));
      const vtkIdType n = IdOf(lists.Count->GetComponent(c, 0));
      if (!(l >= 0.0 && l < VTK_INT_MAX) || first < 0 || n < 0 || first > entries - n)
      {
        continue;
      }
      for (vtkIdType i = first; i < first + n; ++i)
      {
        lower(IdOf(lists.Bones->GetComponent(i, 0)), l);
      }
    }
    return levels;
  }
  vtkCellArray* polys = input->GetPolys();
  const vtkIdType nt = polys ? polys->GetNumberOfCells() : 0;
  const vtkIdType np = input->GetNumberOfPoints();
  std::vector<std::int32_t> trianglesCopy, idsCopy;
  const std::int32_t* tris = nt > 0 && nt == input->GetNumberOfCells()
    ? treeremodel::FlatTriangles(polys, nt, trianglesCopy)
    : nullptr;
  const std::int32_t* ids = treeremodel::FlatPointIds(
    input->GetPointData()->GetArray(treeremodel::arrays::BoneIds), np, 4, idsCopy);
  if (!tris || !ids)
  {
    return levels;
  }
  const vtkIdType cells = std::min(nt, level->GetNumberOfTuples());
  for (vtkIdType c = 0; c < cells; ++c)
  {
    const double l = level->GetComponent(c, 0);
    if (!(l >= 0.0 && l < VTK_INT_MAX))
    {
      continue;
    }
    for (int k = 0; k < 3; ++k)
    {
      const std::int32_t p = tris[3 * c + k];
      for (int slot = 0; p >= 0 && p < np && slot < 4; ++slot)
      {
        lower(ids[4 * static_cast<std::size_t>(p) + slot], l);
      }
    }
  }
  return levels;
}
} // namespace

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
    return treeremodel::MatchOutputsToInput(inputVector, outputVector);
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
  this->LastPosedBones = 0;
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
  if (!this->PoseTree(input, output, time, true))
  {
    return 0;
  }
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), time);
  this->LastTime = time;
  return 1;
}

int vtkWindAnimator::PoseTree(vtkPolyData* input, vtkPolyData* output, double time, bool reuse)
{
  PoseCache& cache = *this->Cache;
  treeremodel::BoneTable ownBones;
  treeremodel::BoneTable& bones = reuse ? cache.Bones : ownBones;
  treeremodel::WindParameters wind;
  if (!this->ReadBones(input, reuse, bones) || !this->TreeWind(input, wind, time))
  {
    output->Initialize();
    return 0;
  }
  std::vector<char> localMask;
  std::vector<char>& mask = reuse ? cache.Mask : localMask;
  if (!reuse || cache.MaskLevel != this->MaximumPosedLevel)
  {
    this->ChooseBonesToPose(input, bones, reuse, mask);
  }
  std::vector<treeremodel::BonePose> localPoses;
  std::vector<treeremodel::BonePose>& poses = reuse ? cache.Poses : localPoses;
  if (reuse)
  {
    // each frame walks the posed bones only, and allocates nothing
    treeremodel::WindPoses(bones, wind, time, cache.Work, poses);
  }
  else
  {
    treeremodel::WindPoses(bones, wind, time, mask, poses);
  }
  this->LastPosedBones += reuse ? static_cast<vtkIdType>(cache.Work.PosedOrder.size())
                                : static_cast<vtkIdType>(std::count(mask.begin(), mask.end(), 1));

  // before PoseArray: the copy drops the output's hold on the last pose array
  output->ShallowCopy(input);
  output->GetFieldData()->AddArray(this->PoseArray(poses, reuse)); // replaces an upstream BonePose
  return 1;
}

bool vtkWindAnimator::ReadBones(vtkPolyData* input, bool reuse, treeremodel::BoneTable& bones)
{
  PoseCache& cache = *this->Cache;
  std::string error;
  const bool cached = reuse && cache.Input == input && cache.InputTime == input->GetMTime();
  if (!cached)
  {
    cache.Input = nullptr;
    // The bone table decides the poses of every frame downstream: checked whole, cycles too.
    if (!treeremodel::ValidateRemodelledTree(input, treeremodel::TreeBoneHierarchy, error) ||
      !treeremodel::BoneTableFromFieldData(input->GetFieldData(), bones, error))
    {
      vtkErrorMacro(<< "Invalid input: " << error << ".");
      return false;
    }
  }
  if (reuse && !cached)
  {
    cache.Input = input;
    cache.InputTime = input->GetMTime();
    cache.PoseLevels = BonePoseLevels(input, bones);
    cache.MaskLevel = -2;
  }
  return true;
}

bool vtkWindAnimator::TreeWind(vtkPolyData* input, treeremodel::WindParameters& wind, double& time)
{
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
      return false;
    }
    time -= delay;
    wind.Direction = local;
  }
  return true;
}

void vtkWindAnimator::ChooseBonesToPose(vtkPolyData* input,
  const treeremodel::BoneTable& bones,
  bool reuse,
  std::vector<char>& mask)
{
  PoseCache& cache = *this->Cache;
  mask = treeremodel::BonesToPose(
    bones, this->MaximumPosedLevel, reuse ? cache.PoseLevels : BonePoseLevels(input, bones));
  cache.MaskLevel = reuse ? this->MaximumPosedLevel : -2;
  if (!reuse)
  {
    return;
  }
  treeremodel::PrepareWindPoses(bones, mask, cache.Work, cache.Poses);
  cache.ArrayStale = true;
  cache.PosedIds.clear();
  if (cache.Work.PosedOrder.size() < bones.size())
  {
    for (std::size_t k = 0; k < mask.size(); ++k)
    {
      if (mask[k])
      {
        cache.PosedIds.push_back(static_cast<int>(k));
      }
    }
  }
  cache.KeyedArray = nullptr;
}

vtkSmartPointer<vtkFloatArray> vtkWindAnimator::PoseArray(
  const std::vector<treeremodel::BonePose>& poses,
  bool reuse)
{
  PoseCache& cache = *this->Cache;
  vtkSmartPointer<vtkFloatArray> array = reuse ? cache.Array : nullptr;
  // Written in place only where nothing but the cache and this output holds it: whoever
  // kept the last pose (a leaf layer, a caller) keeps it unchanged.
  if (array && array->GetReferenceCount() <= 3 && !poses.empty() &&
    array->GetNumberOfTuples() == static_cast<vtkIdType>(poses.size()) &&
    array->GetNumberOfComponents() == 12)
  {
    // 84,000 bones are 4 MB a frame: written in place, no new pages, and once the
    // unposed bones hold the rest pose only the posed bones are written
    float* values = array->GetPointer(0);
    if (cache.ArrayStale)
    {
      std::copy_n(poses.front().data(), 12 * poses.size(), values);
      cache.ArrayStale = false;
    }
    else
    {
      for (const int k : cache.Work.PosedOrder)
      {
        const auto kk = static_cast<std::size_t>(k);
        std::copy_n(poses[kk].data(), 12, values + 12 * kk);
      }
    }
    array->Modified();
  }
  else
  {
    array = vtk::TakeSmartPointer(treeremodel::NewBonePoseArray(poses));
    if (reuse)
    {
      cache.Array = array;
      cache.ArrayStale = false;
      cache.KeyedArray = nullptr; // a new array, maybe at a freed one's address
    }
  }
  if (reuse && array != cache.KeyedArray)
  {
    // which bones moved, for the mapper: it keeps what the others give (bounds, pose rows)
    cache.KeyedArray = array;
    if (cache.PosedIds.empty())
    {
      array->GetInformation()->Remove(POSED_BONES());
    }
    else
    {
      array->GetInformation()->Set(
        POSED_BONES(), cache.PosedIds.data(), static_cast<int>(cache.PosedIds.size()));
    }
  }
  return array;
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
  os << indent << "MaximumPosedLevel: " << this->MaximumPosedLevel << "\n";
}
