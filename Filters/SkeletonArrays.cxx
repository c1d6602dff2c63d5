// SPDX-License-Identifier: BSD-3-Clause
#include "SkeletonArrays.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>

namespace treeremodel
{
namespace
{
vtkDataArray* Need(vtkFieldData* fd,
  const char* name,
  vtkIdType tuples,
  int components,
  std::string& missing)
{
  vtkDataArray* array = fd->GetArray(name);
  if (!array || array->GetNumberOfTuples() != tuples ||
    array->GetNumberOfComponents() != components)
  {
    missing += missing.empty() ? name : std::string(", ") + name;
    return nullptr;
  }
  return array;
}
template<typename T>
vtkNew<T> MakeArray(const char* name, int components, vtkIdType tuples)
{
  vtkNew<T> array;
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(tuples);
  return array;
}

/// A MakeArray added to `fd`; its values, to be filled.
template<typename ArrayT>
typename ArrayT::ValueType* NewFieldArray(vtkFieldData* fd,
  const char* name,
  int components,
  vtkIdType tuples)
{
  auto array = MakeArray<ArrayT>(name, components, tuples);
  fd->AddArray(array);
  return array->GetPointer(0);
}

/// Points: each branch's joints, with their widths; lines: the bones, which join consecutive
/// joints of a branch, with the bone cell data.
void AddJointsAndBones(const Skeleton& skeleton, vtkPolyData* output)
{
  vtkIdType numJoints = 0;
  for (const auto& branch : skeleton.Branches)
  {
    numJoints += static_cast<vtkIdType>(branch.Joints.size());
  }
  const auto numBones = static_cast<vtkIdType>(skeleton.Bones.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(numJoints);
  auto jointWidth = MakeArray<vtkDoubleArray>(arrays::Width, 1, numJoints);
  vtkNew<vtkCellArray> lines;
  if (numJoints < std::numeric_limits<std::int32_t>::max() / 2)
  {
    // As the mesh's cells: half the memory of 64-bit ids, held through the whole remodel.
    lines->Use32BitStorage();
  }
  lines->AllocateExact(numBones, 2 * numBones);
  vtkIdType joint = 0;
  for (const auto& branch : skeleton.Branches)
  {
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
  }

  auto boneId = MakeArray<vtkIntArray>(arrays::BoneId, 1, numBones);
  auto boneBranch = MakeArray<vtkIntArray>(arrays::BranchId, 1, numBones);
  auto boneLevel = MakeArray<vtkIntArray>(arrays::Level, 1, numBones);
  auto parentBone = MakeArray<vtkIntArray>(arrays::ParentBoneId, 1, numBones);
  auto position = MakeArray<vtkDoubleArray>(arrays::PositionAlongBranch, 2, numBones);
  auto normalized = MakeArray<vtkDoubleArray>(arrays::NormalizedPosition, 2, numBones);
  auto boneTree = MakeArray<vtkIntArray>(arrays::TreeId, 1, numBones);
  for (vtkIdType i = 0; i < numBones; ++i)
  {
    const auto& bone = skeleton.Bones[i];
    boneId->SetValue(i, static_cast<int>(i));
    boneBranch->SetValue(i, bone.Branch);
    boneLevel->SetValue(i, bone.Level);
    parentBone->SetValue(i, bone.ParentBone);
    boneTree->SetValue(i, bone.Tree);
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
  cd->AddArray(boneTree);
  cd->SetActiveScalars(arrays::Level);
}

/// The branch table: one field-data tuple per branch.
void AddBranchTable(const Skeleton& skeleton, vtkPolyData* output)
{
  const auto numOut = static_cast<vtkIdType>(skeleton.Branches.size());
  vtkNew<vtkStringArray> branchName;
  branchName->SetName(arrays::BranchName);
  branchName->SetNumberOfValues(numOut);
  auto branchLevel = MakeArray<vtkIntArray>(arrays::BranchLevel, 1, numOut);
  auto branchParent = MakeArray<vtkIntArray>(arrays::BranchParent, 1, numOut);
  auto attachPoint = MakeArray<vtkDoubleArray>(arrays::BranchAttachPoint, 3, numOut);
  auto attachBone = MakeArray<vtkIntArray>(arrays::BranchAttachBone, 1, numOut);
  auto attachParameter = MakeArray<vtkDoubleArray>(arrays::BranchAttachParameter, 1, numOut);
  auto branchLength = MakeArray<vtkDoubleArray>(arrays::BranchLength, 1, numOut);
  auto rootWidth = MakeArray<vtkDoubleArray>(arrays::BranchRootWidth, 1, numOut);
  auto minWidth = MakeArray<vtkDoubleArray>(arrays::BranchMinWidth, 1, numOut);
  auto maxWidth = MakeArray<vtkDoubleArray>(arrays::BranchMaxWidth, 1, numOut);
  auto firstBone = MakeArray<vtkIntArray>(arrays::BranchFirstBone, 1, numOut);
  auto boneCount = MakeArray<vtkIntArray>(arrays::BranchNumberOfBones, 1, numOut);
  auto sourceId = MakeArray<vtkIntArray>(arrays::BranchSourceId, 1, numOut);
  auto branchTree = MakeArray<vtkIntArray>(arrays::BranchTreeId, 1, numOut);
  for (vtkIdType b = 0; b < numOut; ++b)
  {
    const auto& branch = skeleton.Branches[b];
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
    branchTree->SetValue(b, branch.Tree);
  }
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
         sourceId,
         branchTree })
  {
    ofd->AddArray(array);
  }
}

/// The arrays SkeletonToPolyData writes, as SkeletonFromPolyData reads them back.
struct SkeletonInputArrays
{
  vtkStringArray* Names = nullptr;
  vtkDataArray* Level = nullptr;
  vtkDataArray* Parent = nullptr;
  vtkDataArray* AttachPoint = nullptr;
  vtkDataArray* AttachBone = nullptr;
  vtkDataArray* AttachParameter = nullptr;
  vtkDataArray* Length = nullptr;
  vtkDataArray* RootWidth = nullptr;
  vtkDataArray* MinWidth = nullptr;
  vtkDataArray* MaxWidth = nullptr;
  vtkDataArray* FirstBone = nullptr;
  vtkDataArray* NumBones = nullptr;
  vtkDataArray* BoneBranch = nullptr;
  vtkDataArray* ParentBone = nullptr;
  vtkDataArray* Position = nullptr;
  vtkDataArray* Width = nullptr;
};

/// Finds the skeleton's arrays and checks their sizes and its cells; false with every missing
/// or malformed array named.
bool FindSkeletonArrays(vtkPolyData* input, SkeletonInputArrays& in, std::string& error)
{
  vtkFieldData* fd = input->GetFieldData();
  in.Names = vtkStringArray::SafeDownCast(fd->GetAbstractArray(arrays::BranchName));
  if (!in.Names)
  {
    error = "input is not a skeleton (no BranchName field data): connect vtkSkeletonExtractor";
    return false;
  }
  const vtkIdType nb = in.Names->GetNumberOfValues();
  const vtkIdType nbones = input->GetNumberOfCells();
  // The branch table (a tuple per branch), the bones' cell data and the joints' widths.
  vtkFieldData* cd = input->GetCellData();
  vtkFieldData* pd = input->GetPointData();
  const vtkIdType npoints = input->GetNumberOfPoints();
  const struct
  {
    vtkDataArray* SkeletonInputArrays::*Member;
    vtkFieldData* Data;
    const char* Name;
    vtkIdType Tuples;
    int Components;
  } wanted[] = { { &SkeletonInputArrays::Level, fd, arrays::BranchLevel, nb, 1 },
    { &SkeletonInputArrays::Parent, fd, arrays::BranchParent, nb, 1 },
    { &SkeletonInputArrays::AttachPoint, fd, arrays::BranchAttachPoint, nb, 3 },
    { &SkeletonInputArrays::AttachBone, fd, arrays::BranchAttachBone, nb, 1 },
    { &SkeletonInputArrays::AttachParameter, fd, arrays::BranchAttachParameter, nb, 1 },
    { &SkeletonInputArrays::Length, fd, arrays::BranchLength, nb, 1 },
    { &SkeletonInputArrays::RootWidth, fd, arrays::BranchRootWidth, nb, 1 },
    { &SkeletonInputArrays::MinWidth, fd, arrays::BranchMinWidth, nb, 1 },
    { &SkeletonInputArrays::MaxWidth, fd, arrays::BranchMaxWidth, nb, 1 },
    { &SkeletonInputArrays::FirstBone, fd, arrays::BranchFirstBone, nb, 1 },
    { &SkeletonInputArrays::NumBones, fd, arrays::BranchNumberOfBones, nb, 1 },
    { &SkeletonInputArrays::BoneBranch, cd, arrays::BranchId, nbones, 1 },
    { &SkeletonInputArrays::ParentBone, cd, arrays::ParentBoneId, nbones, 1 },
    { &SkeletonInputArrays::Position, cd, arrays::PositionAlongBranch, nbones, 2 },
    { &SkeletonInputArrays::Width, pd, arrays::Width, npoints, 1 } };
  std::string missing;
  for (const auto& w : wanted)
  {
    in.*w.Member = Need(w.Data, w.Name, w.Tuples, w.Components, missing);
  }
  if (!missing.empty())
  {
    error = "skeleton input lacks or has malformed arrays: " + missing;
    return false;
  }
  if (input->GetNumberOfLines() != nbones)
  {
    error = "skeleton input must hold only line cells (one per bone)";
    return false;
  }
  // A saved skeleton is hostile input too: its line ids are followed below.
  if (!ValidateRemodelledTree(input, TreePoints | TreeCells, error))
  {
    error = "skeleton input: " + error;
    return false;
  }
  return true;
}

/// One bone per line cell; `ends` gets each bone's two point ids.
bool ReadBones(vtkPolyData* input,
  const SkeletonInputArrays& in,
  Skeleton& skeleton,
  std::vector<std::array<vtkIdType, 2>>& ends,
  std::string& error)
{
  const vtkIdType nb = in.Names->GetNumberOfValues();
  const vtkIdType nbones = input->GetNumberOfCells();
  skeleton.Bones.resize(static_cast<std::size_t>(nbones));
  ends.resize(static_cast<std::size_t>(nbones));
  vtkNew<vtkIdList> ids;
  vtkCellArray* lines = input->GetLines();
  lines->InitTraversal();
  for (vtkIdType i = 0; i < nbones; ++i)
  {
    lines->GetNextCell(ids);
    if (ids->GetNumberOfIds() != 2)
    {
      error = "bone " + std::to_string(i) + " is not a 2-point line";
      return false;
    }
    Bone& bone = skeleton.Bones[static_cast<std::size_t>(i)];
    ends[static_cast<std::size_t>(i)] = { ids->GetId(0), ids->GetId(1) };
    double a[3], b[3];
    input->GetPoint(ids->GetId(0), a);
    input->GetPoint(ids->GetId(1), b);
    bone.Start = glm::dvec3(a[0], a[1], a[2]);
    bone.End = glm::dvec3(b[0], b[1], b[2]);
    bone.StartWidth = in.Width->GetComponent(ids->GetId(0), 0);
    bone.EndWidth = in.Width->GetComponent(ids->GetId(1), 0);
    bone.Length = glm::length(bone.End - bone.Start);
    bone.ArcStart = in.Position->GetComponent(i, 0);
    bone.ArcEnd = in.Position->GetComponent(i, 1);
    if (!IntFromValue(in.BoneBranch->GetComponent(i, 0), bone.Branch) ||
      !IntFromValue(in.ParentBone->GetComponent(i, 0), bone.ParentBone) || bone.Branch < 0 ||
      bone.Branch >= nb || bone.ParentBone < -1 || bone.ParentBone >= nbones)
    {
      error = "bone " + std::to_string(i) + " refers to a missing branch or parent bone";
      return false;
    }
  }

  // ParentBoneId becomes the mesh's BoneParent, which poses follow from the roots.
  BoneTable hierarchy;
  for (const Bone& bone : skeleton.Bones)
  {
    hierarchy.Parent.push_back(bone.ParentBone);
  }
  if (ParentFirstOrder(hierarchy).size() != skeleton.Bones.size())
  {
    error = "ParentBoneId has a cycle (a bone is its own ancestor)";
    return false;
  }
  return true;
}

/// One branch per branch-table tuple, its joints gathered from its bones' ends; sets the bones'
/// levels and trees.
bool ReadBranches(vtkPolyData* input,
  const SkeletonInputArrays& in,
  const std::vector<std::array<vtkIdType, 2>>& ends,
  Skeleton& skeleton,
  std::string& error)
{
  const vtkIdType nb = in.Names->GetNumberOfValues();
  const vtkIdType nbones = input->GetNumberOfCells();
  skeleton.Branches.resize(static_cast<std::size_t>(nb));
  for (vtkIdType b = 0; b < nb; ++b)
  {
    SkeletonBranch& branch = skeleton.Branches[static_cast<std::size_t>(b)];
    branch.Name = in.Names->GetValue(b);
    const bool integral = IntFromValue(in.Level->GetComponent(b, 0), branch.Level) &&
      IntFromValue(in.Parent->GetComponent(b, 0), branch.Parent) &&
      IntFromValue(in.AttachBone->GetComponent(b, 0), branch.AttachBone) &&
      IntFromValue(in.FirstBone->GetComponent(b, 0), branch.FirstBone) &&
      IntFromValue(in.NumBones->GetComponent(b, 0), branch.NumBones);
    branch.AttachParameter = in.AttachParameter->GetComponent(b, 0);
    branch.AttachPoint = glm::dvec3(in.AttachPoint->GetComponent(b, 0),
      in.AttachPoint->GetComponent(b, 1),
      in.AttachPoint->GetComponent(b, 2));
    branch.RootWidth = in.RootWidth->GetComponent(b, 0);
    branch.Length = in.Length->GetComponent(b, 0);
    branch.MinWidth = in.MinWidth->GetComponent(b, 0);
    branch.MaxWidth = in.MaxWidth->GetComponent(b, 0);
    branch.InputIndex = static_cast<int>(b);
    if (!integral || branch.NumBones < 1 || branch.FirstBone < 0 ||
      branch.FirstBone + branch.NumBones > nbones || branch.Parent >= b ||
      (branch.Parent >= 0 && (branch.AttachBone < 0 || branch.AttachBone >= nbones)))
    {
      error = "branch '" + branch.Name + "' has an inconsistent bone range or parent";
      return false;
    }
    // Joints: a branch's bones share their joint points; a one-joint branch has a
    // single zero-length bone from the joint to itself.
    vtkIdType last = -1;
    for (int k = 0; k < branch.NumBones; ++k)
    {
      const auto bone = static_cast<std::size_t>(branch.FirstBone + k);
      skeleton.Bones[bone].Level = branch.Level;
      for (const vtkIdType id : ends[bone])
      {
        if (id != last)
        {
          double p[3];
          input->GetPoint(id, p);
          branch.Joints.emplace_back(p[0], p[1], p[2]);
          branch.Widths.push_back(in.Width->GetComponent(id, 0));
          last = id;
        }
      }
    }
    // Trees from the hierarchy itself (parents come first): each root starts one.
    if (branch.Parent >= 0)
    {
      auto& parentBranch = skeleton.Branches[static_cast<std::size_t>(branch.Parent)];
      parentBranch.Children.push_back(static_cast<int>(b));
      branch.Tree = parentBranch.Tree;
    }
    else
    {
      branch.Tree = skeleton.NumTrees++;
    }
    for (int k = 0; k < branch.NumBones; ++k)
    {
      skeleton.Bones[static_cast<std::size_t>(branch.FirstBone + k)].Tree = branch.Tree;
    }
  }
  return true;
}

/// Children ordered along their parent, as the extractor made them.
void SortChildren(Skeleton& skeleton)
{
  for (auto& branch : skeleton.Branches)
  {
    std::stable_sort(branch.Children.begin(),
      branch.Children.end(),
      [&](int x, int y)
      {
        const auto& a = skeleton.Branches[static_cast<std::size_t>(x)];
        const auto& c = skeleton.Branches[static_cast<std::size_t>(y)];
        return a.AttachBone != c.AttachBone ? a.AttachBone < c.AttachBone
                                            : a.AttachParameter < c.AttachParameter;
      });
  }
}
} // namespace

void SkeletonToPolyData(const Skeleton& skeleton, vtkPolyData* output)
{
  AddJointsAndBones(skeleton, output);
  AddBranchTable(skeleton, output);
}

bool SkeletonFromPolyData(vtkPolyData* input, Skeleton& skeleton, std::string& error)
{
  skeleton = Skeleton{};
  SkeletonInputArrays in;
  std::vector<std::array<vtkIdType, 2>> ends;
  if (!FindSkeletonArrays(input, in, error) || !ReadBones(input, in, skeleton, ends, error) ||
    !ReadBranches(input, in, ends, skeleton, error))
  {
    return false;
  }
  SortChildren(skeleton);
  int maxLevel = 0;
  for (const auto& branch : skeleton.Branches)
  {
    maxLevel = std::max(maxLevel, branch.Level);
  }
  skeleton.NumLevels = skeleton.Branches.empty() ? 0 : maxLevel + 1;
  return true;
}

bool AddBoneTable(vtkPolyData* skeletonData,
  const Skeleton& skeleton,
  vtkFieldData* fd,
  const std::vector<double>* rootWidths,
  std::string& error)
{
  const vtkIdType n = skeletonData->GetNumberOfCells();
  vtkCellData* cd = skeletonData->GetCellData();
  std::string missing;
  vtkDataArray* boneBranch = Need(cd, arrays::BranchId, n, 1, missing);
  vtkDataArray* boneParent = Need(cd, arrays::ParentBoneId, n, 1, missing);
  vtkDataArray* position = Need(cd, arrays::PositionAlongBranch, n, 2, missing);
  if (!missing.empty() || skeletonData->GetNumberOfLines() != n)
  {
    error = "skeleton input lacks or has malformed arrays: " + missing;
    return false;
  }
  float* start = NewFieldArray<vtkFloatArray>(fd, arrays::BoneStart, 3, n);
  float* end = NewFieldArray<vtkFloatArray>(fd, arrays::BoneEnd, 3, n);
  float* length = NewFieldArray<vtkFloatArray>(fd, arrays::BoneLength, 1, n);
  float* arc = NewFieldArray<vtkFloatArray>(fd, arrays::BoneArcLength, 2, n);
  int* branch = NewFieldArray<vtkIntArray>(fd, arrays::BoneBranch, 1, n);
  int* level = NewFieldArray<vtkIntArray>(fd, arrays::BoneLevel, 1, n);
  int* parent = NewFieldArray<vtkIntArray>(fd, arrays::BoneParent, 1, n);
  float* branchLength = NewFieldArray<vtkFloatArray>(fd, arrays::BoneBranchLength, 1, n);
  float* widthRange = NewFieldArray<vtkFloatArray>(fd, arrays::BoneBranchWidthRange, 2, n);
  float* rootWidth = NewFieldArray<vtkFloatArray>(fd, arrays::BoneBranchRootWidth, 1, n);
  int* tree = NewFieldArray<vtkIntArray>(fd, arrays::BoneTree, 1, n);
  vtkCellArray* lines = skeletonData->GetLines();
  const vtkIdType nb = static_cast<vtkIdType>(skeleton.Branches.size());
  vtkNew<vtkIdList> ids;
  for (vtkIdType i = 0; i < n; ++i)
  {
    lines->GetCellAtId(i, ids);
    int b = -1;
    if (ids->GetNumberOfIds() != 2 || !IntFromValue(boneBranch->GetComponent(i, 0), b) || b < 0 ||
      b >= nb || !IntFromValue(boneParent->GetComponent(i, 0), parent[i]))
    {
      error = "bone " + std::to_string(i) + " is not a 2-point line of a known branch";
      return false;
    }
    const SkeletonBranch& owner = skeleton.Branches[static_cast<std::size_t>(b)];
    double a[3], e[3];
    skeletonData->GetPoint(ids->GetId(0), a);
    skeletonData->GetPoint(ids->GetId(1), e);
    for (int k = 0; k < 3; ++k)
    {
      start[3 * i + k] = static_cast<float>(a[k]);
      end[3 * i + k] = static_cast<float>(e[k]);
    }
    length[i] = static_cast<float>(glm::length(glm::dvec3(e[0] - a[0], e[1] - a[1], e[2] - a[2])));
    arc[2 * i] = static_cast<float>(position->GetComponent(i, 0));
    arc[2 * i + 1] = static_cast<float>(position->GetComponent(i, 1));
    branch[i] = b;
    tree[i] = owner.Tree;
    level[i] = owner.Level;
    branchLength[i] = static_cast<float>(owner.Length);
    widthRange[2 * i] = static_cast<float>(owner.MinWidth);
    widthRange[2 * i + 1] = static_cast<float>(owner.MaxWidth);
    rootWidth[i] =
      static_cast<float>(rootWidths ? (*rootWidths)[static_cast<std::size_t>(b)] : owner.RootWidth);
  }
  return true;
}

bool BoneTableFromFieldData(vtkFieldData* fd, BoneTable& bones, std::string& error)
{
  vtkDataArray* startArray = fd ? fd->GetArray(arrays::BoneStart) : nullptr;
  if (!startArray || startArray->GetNumberOfComponents() != 3)
  {
    error = "no bone table (field data BoneStart); run vtkBranchWrapper first";
    return false;
  }
  const vtkIdType n = startArray->GetNumberOfTuples();
  std::string missing;
  vtkDataArray* start = Need(fd, arrays::BoneStart, n, 3, missing);
  vtkDataArray* end = Need(fd, arrays::BoneEnd, n, 3, missing);
  vtkDataArray* parent = Need(fd, arrays::BoneParent, n, 1, missing);
  vtkDataArray* level = Need(fd, arrays::BoneLevel, n, 1, missing);
  vtkDataArray* branch = Need(fd, arrays::BoneBranch, n, 1, missing);
  vtkDataArray* branchLength = Need(fd, arrays::BoneBranchLength, n, 1, missing);
  vtkDataArray* rootWidth = Need(fd, arrays::BoneBranchRootWidth, n, 1, missing);
  if (!missing.empty())
  {
    error = "the bone table lacks or has wrongly sized arrays: " + missing;
    return false;
  }
  bones = BoneTable();
  const auto count = static_cast<std::size_t>(n);
  bones.Start.resize(count);
  bones.End.resize(count);
  bones.Parent.resize(count);
  bones.Level.resize(count);
  bones.Branch.resize(count);
  bones.BranchLength.resize(count);
  bones.BranchRootWidth.resize(count);
  for (vtkIdType i = 0; i < n; ++i)
  {
    const auto k = static_cast<std::size_t>(i);
    double s[3], e[3];
    start->GetTuple(i, s);
    end->GetTuple(i, e);
    bones.Start[k] = glm::vec3(s[0], s[1], s[2]);
    bones.End[k] = glm::vec3(e[0], e[1], e[2]);
    // the callers check TreeBoneHierarchy first; this only keeps a cast defined without it
    if (!IntFromValue(parent->GetComponent(i, 0), bones.Parent[k]) ||
      !IntFromValue(level->GetComponent(i, 0), bones.Level[k]) ||
      !IntFromValue(branch->GetComponent(i, 0), bones.Branch[k]))
    {
      error =
        "BoneParent, BoneLevel or BoneBranch of bone " + std::to_string(i) + " is not an integer";
      return false;
    }
    bones.BranchLength[k] = static_cast<float>(branchLength->GetComponent(i, 0));
    bones.BranchRootWidth[k] = static_cast<float>(rootWidth->GetComponent(i, 0));
  }
  error = CheckBoneTable(bones);
  return error.empty();
}

bool BonePosesFromArray(vtkDataArray* array,
  std::size_t numberOfBones,
  std::vector<BonePose>& poses,
  std::string& error)
{
  const int components = array ? array->GetNumberOfComponents() : 0;
  if (!array || (components != 12 && components != 16) ||
    static_cast<std::size_t>(array->GetNumberOfTuples()) != numberOfBones)
  {
    error = std::string("array ") +
      (array && array->GetName() ? array->GetName() : arrays::BonePose) +
      " must hold one pose per bone (" + std::to_string(numberOfBones) +
      " tuples of 12 or 16 components); it has " +
      (array ? std::to_string(array->GetNumberOfTuples()) + " of " + std::to_string(components)
             : std::string("none"));
    return false;
  }
  poses.resize(numberOfBones);
  double m[16];
  for (std::size_t k = 0; k < numberOfBones; ++k)
  {
    array->GetTuple(static_cast<vtkIdType>(k), m);
    for (int i = 0; i < 12; ++i)
    {
      if (!std::isfinite(m[i]))
      {
        error = "bone " + std::to_string(k) + "'s pose is not finite";
        return false;
      }
    }
    poses[k] = PoseFromMatrix4(m);
  }
  return true;
}

vtkFloatArray* NewBonePoseArray(const std::vector<BonePose>& poses)
{
  vtkFloatArray* array = vtkFloatArray::New();
  array->SetName(arrays::BonePose);
  array->SetNumberOfComponents(12);
  array->SetNumberOfTuples(static_cast<vtkIdType>(poses.size()));
  float* out = array->GetPointer(0);
  for (const BonePose& pose : poses)
  {
    out = std::copy(pose.begin(), pose.end(), out);
  }
  return array;
}
} // namespace treeremodel
