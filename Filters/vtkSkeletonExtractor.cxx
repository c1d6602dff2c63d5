// SPDX-License-Identifier: BSD-3-Clause
#include "vtkSkeletonExtractor.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"

#include "Skeleton.h"

#include <algorithm>
#include <initializer_list>

vtkStandardNewMacro(vtkSkeletonExtractor);

namespace
{
template<typename T>
vtkNew<T> MakeArray(const char* name, int components, vtkIdType tuples)
{
  vtkNew<T> array;
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(tuples);
  return array;
}
} // namespace

//------------------------------------------------------------------------------
vtkSkeletonExtractor::vtkSkeletonExtractor() = default;

//------------------------------------------------------------------------------
int vtkSkeletonExtractor::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  this->Warnings.clear();
  if (!input)
  {
    vtkErrorMacro(<< "No input.");
    return 0;
  }
  vtkFieldData* fd = input->GetFieldData();
  auto* names = vtkStringArray::SafeDownCast(fd->GetAbstractArray("BranchName"));
  auto* levels = vtkIntArray::SafeDownCast(fd->GetArray("BranchLevel"));
  auto* offsets = vtkIntArray::SafeDownCast(fd->GetArray("BranchSectionOffset"));
  auto* centers = vtkDoubleArray::SafeDownCast(fd->GetArray("SectionCenter"));
  auto* widths = vtkDoubleArray::SafeDownCast(fd->GetArray("SectionWidth"));
  auto* normals = vtkDoubleArray::SafeDownCast(fd->GetArray("SectionNormal"));
  if (!names || !levels || !offsets || !centers || !widths || !normals ||
    names->GetNumberOfValues() == 0)
  {
    if (input->GetNumberOfCells() == 0)
    {
      vtkWarningMacro(<< "Empty input: no skeleton.");
      return 1;
    }
    vtkErrorMacro(<< "Input has no branch table (field data BranchName, BranchLevel, "
                     "BranchSectionOffset, SectionCenter, SectionWidth, SectionNormal): "
                     "connect the output of vtkXfrogReader.");
    return 0;
  }
  const vtkIdType numBranches = names->GetNumberOfValues();
  const vtkIdType numSections = centers->GetNumberOfTuples();
  if (levels->GetNumberOfValues() != numBranches ||
    offsets->GetNumberOfValues() != numBranches + 1 || widths->GetNumberOfValues() != numSections ||
    normals->GetNumberOfTuples() != numSections || offsets->GetValue(numBranches) != numSections)
  {
    vtkErrorMacro(<< "Inconsistent branch table in the input field data.");
    return 0;
  }

  std::vector<treeremodel::SkeletonBranchInput> branches(numBranches);
  for (vtkIdType b = 0; b < numBranches; ++b)
  {
    auto& branch = branches[b];
    branch.Name = names->GetValue(b);
    branch.Level = levels->GetValue(b);
    const int first = offsets->GetValue(b);
    const int last = offsets->GetValue(b + 1);
    if (first < 0 || last < first || last > numSections)
    {
      vtkErrorMacro(<< "Bad section range for branch '" << branch.Name << "'.");
      return 0;
    }
    for (int s = first; s < last; ++s)
    {
      double c[3];
      centers->GetTypedTuple(s, c);
      branch.Joints.emplace_back(c[0], c[1], c[2]);
      branch.Widths.push_back(widths->GetValue(s));
    }
    if (last > first)
    {
      double n[3];
      normals->GetTypedTuple(first, n);
      branch.Normal = glm::dvec3(n[0], n[1], n[2]);
    }
  }
  this->UpdateProgress(0.2);
  if (this->GetAbortExecute())
  {
    return 1;
  }

  treeremodel::SkeletonOptions options;
  options.Simplify = this->Simplify;
  options.OrphanDistanceFactor = this->OrphanDistanceFactor;
  options.Orphans = this->OrphanPolicy == DROP_ORPHANS
    ? treeremodel::OrphanPolicy::Drop
    : treeremodel::OrphanPolicy::AttachToNearestLowerLevel;
  treeremodel::Skeleton skeleton;
  std::string error;
  if (!treeremodel::BuildSkeleton(branches, options, skeleton, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  this->Warnings = skeleton.Warnings;
  for (const auto& warning : this->Warnings)
  {
    vtkWarningMacro(<< warning);
  }
  this->UpdateProgress(0.7);

  // Points: each branch's joints; bones join consecutive joints of a branch.
  vtkIdType numJoints = 0;
  for (const auto& branch : skeleton.Branches)
  {
    numJoints += static_cast<vtkIdType>(branch.Joints.size());
  }
  const auto numBones = static_cast<vtkIdType>(skeleton.Bones.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(numJoints);
  auto jointWidth = MakeArray<vtkDoubleArray>("Width", 1, numJoints);
  vtkNew<vtkCellArray> lines;
  lines->AllocateExact(numBones, 2 * numBones);
  auto boneId = MakeArray<vtkIntArray>("BoneId", 1, numBones);
  auto boneBranch = MakeArray<vtkIntArray>("BranchId", 1, numBones);
  auto boneLevel = MakeArray<vtkIntArray>("Level", 1, numBones);
  auto parentBone = MakeArray<vtkIntArray>("ParentBoneId", 1, numBones);
  auto position = MakeArray<vtkDoubleArray>("PositionAlongBranch", 2, numBones);
  auto normalized = MakeArray<vtkDoubleArray>("NormalizedPosition", 2, numBones);

  const auto numOut = static_cast<vtkIdType>(skeleton.Branches.size());
  vtkNew<vtkStringArray> branchName;
  branchName->SetName("BranchName");
  branchName->SetNumberOfValues(numOut);
  auto branchLevel = MakeArray<vtkIntArray>("BranchLevel", 1, numOut);
  auto branchParent = MakeArray<vtkIntArray>("BranchParent", 1, numOut);
  auto attachPoint = MakeArray<vtkDoubleArray>("BranchAttachPoint", 3, numOut);
  auto attachBone = MakeArray<vtkIntArray>("BranchAttachBone", 1, numOut);
  auto attachParameter = MakeArray<vtkDoubleArray>("BranchAttachParameter", 1, numOut);
  auto branchLength = MakeArray<vtkDoubleArray>("BranchLength", 1, numOut);
  auto rootWidth = MakeArray<vtkDoubleArray>("BranchRootWidth", 1, numOut);
  auto minWidth = MakeArray<vtkDoubleArray>("BranchMinWidth", 1, numOut);
  auto maxWidth = MakeArray<vtkDoubleArray>("BranchMaxWidth", 1, numOut);
  auto firstBone = MakeArray<vtkIntArray>("BranchFirstBone", 1, numOut);
  auto boneCount = MakeArray<vtkIntArray>("BranchNumberOfBones", 1, numOut);
  auto sourceId = MakeArray<vtkIntArray>("BranchSourceId", 1, numOut);

  vtkIdType joint = 0;
  for (vtkIdType b = 0; b < numOut; ++b)
  {
    const auto& branch = skeleton.Branches[b];
    const vtkIdType firstJoint = joint;
    for (std::size_t j = 0; j < branch.Joints.size(); ++j, ++joint)
    {
      const auto& p = branch.Joints[j];
      points->SetPoint(joint, p.x, p.y, p.z);
      jointWidth->SetValue(joint, branch.Widths[j]);
    }
    // Bones of a branch run along its joints; a single-joint branch has one
    // zero-length bone from that joint to itself.
    for (int k = 0; k < branch.NumBones; ++k)
    {
      const vtkIdType a = firstJoint + std::min<vtkIdType>(k, joint - firstJoint - 1);
      const vtkIdType c = firstJoint + std::min<vtkIdType>(k + 1, joint - firstJoint - 1);
      const vtkIdType line[2] = { a, c };
      lines->InsertNextCell(2, line);
    }
    branchName->SetValue(b, branch.Name);
    branchLevel->SetValue(b, branch.Level);
    branchParent->SetValue(b, branch.Parent);
    attachPoint->SetTuple3(b, branch.AttachPoint.x, branch.AttachPoint.y, branch.AttachPoint.z);
    attachBone->SetValue(b, branch.AttachBone);
    attachParameter->SetValue(b, branch.AttachParameter);
    branchLength->SetValue(b, branch.Length);
    rootWidth->SetValue(b, branch.RootWidth);
    minWidth->SetValue(b, branch.MinWidth);
    maxWidth->SetValue(b, branch.MaxWidth);
    firstBone->SetValue(b, branch.FirstBone);
    boneCount->SetValue(b, branch.NumBones);
    sourceId->SetValue(b, branch.InputIndex);
  }
  for (vtkIdType i = 0; i < numBones; ++i)
  {
    const auto& bone = skeleton.Bones[i];
    boneId->SetValue(i, static_cast<int>(i));
    boneBranch->SetValue(i, bone.Branch);
    boneLevel->SetValue(i, bone.Level);
    parentBone->SetValue(i, bone.ParentBone);
    position->SetTuple2(i, bone.ArcStart, bone.ArcEnd);
    const double length = skeleton.Branches[bone.Branch].Length;
    const double scale = length > 0.0 ? 1.0 / length : 0.0;
    normalized->SetTuple2(i, bone.ArcStart * scale, bone.ArcEnd * scale);
  }

  output->SetPoints(points);
  output->SetLines(lines);
  output->GetPointData()->AddArray(jointWidth);
  vtkCellData* cd = output->GetCellData();
  cd->AddArray(boneId);
  cd->AddArray(boneBranch);
  cd->AddArray(boneLevel);
  cd->AddArray(parentBone);
  cd->AddArray(position);
  cd->AddArray(normalized);
  cd->SetActiveScalars("Level");
  vtkFieldData* ofd = output->GetFieldData();
  for (vtkAbstractArray* array : std::initializer_list<vtkAbstractArray*>{ branchName,
         branchLevel,
         branchParent,
         attachPoint,
         attachBone,
         attachParameter,
         branchLength,
         rootWidth,
         minWidth,
         maxWidth,
         firstBone,
         boneCount,
         sourceId })
  {
    ofd->AddArray(array);
  }
  if (auto* levelNames = fd->GetAbstractArray("LevelNames"))
  {
    ofd->AddArray(levelNames);
  }
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkSkeletonExtractor::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Simplify: " << this->Simplify << "\n";
  os << indent << "OrphanDistanceFactor: " << this->OrphanDistanceFactor << "\n";
  os << indent << "OrphanPolicy: " << this->OrphanPolicy << "\n";
}
