// SPDX-License-Identifier: BSD-3-Clause
#include "vtkSkeletonExtractor.h"

#include "TreeArrayNames.h"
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

#include "LargeAllocation.h"
#include "Skeleton.h"
#include "SkeletonArrays.h"
#include "TreeWorkControl.h"

#include <algorithm>
#include <initializer_list>

vtkStandardNewMacro(vtkSkeletonExtractor);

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
  const int ok = this->Extract(input, output);
  // The per-branch lists just freed (about 200 bytes a section) stay resident otherwise.
  auto* centers = input->GetFieldData()->GetAbstractArray(treeremodel::arrays::SectionCenter);
  treeremodel::ReleaseFreedHeap(
    centers ? 200 * static_cast<std::size_t>(centers->GetNumberOfTuples()) : 0);
  return ok;
}

//------------------------------------------------------------------------------
int vtkSkeletonExtractor::Extract(vtkPolyData* input, vtkPolyData* output)
{
  vtkFieldData* fd = input->GetFieldData();
  auto* names = vtkStringArray::SafeDownCast(fd->GetAbstractArray(treeremodel::arrays::BranchName));
  auto* levels = vtkIntArray::SafeDownCast(fd->GetArray(treeremodel::arrays::BranchLevel));
  auto* offsets = vtkIntArray::SafeDownCast(fd->GetArray(treeremodel::arrays::BranchSectionOffset));
  auto* centers = vtkDoubleArray::SafeDownCast(fd->GetArray(treeremodel::arrays::SectionCenter));
  auto* widths = vtkDoubleArray::SafeDownCast(fd->GetArray(treeremodel::arrays::SectionWidth));
  auto* normals = vtkDoubleArray::SafeDownCast(fd->GetArray(treeremodel::arrays::SectionNormal));
  // optional: the reader's parents of group-less pieces
  auto* pieceParents =
    vtkIntArray::SafeDownCast(fd->GetArray(treeremodel::arrays::BranchPieceParent));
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
    normals->GetNumberOfTuples() != numSections || offsets->GetValue(numBranches) != numSections ||
    (pieceParents && pieceParents->GetNumberOfValues() != numBranches))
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
    branch.Parent = pieceParents ? pieceParents->GetValue(b) : -1;
    const int first = offsets->GetValue(b);
    const int last = offsets->GetValue(b + 1);
    if (first < 0 || last < first || last > numSections)
    {
      vtkErrorMacro(<< "Bad section range for branch '" << branch.Name << "'.");
      return 0;
    }
    branch.Joints.reserve(static_cast<std::size_t>(last - first));
    branch.Widths.reserve(static_cast<std::size_t>(last - first));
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

  treeremodel::SkeletonOptions options;
  treeremodel::WorkControl control = treeremodel::AlgorithmWorkControl(this, 0.2, 0.7);
  options.Control = &control;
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
  treeremodel::SkeletonToPolyData(skeleton, output);
  vtkFieldData* ofd = output->GetFieldData();
  if (auto* levelNames = fd->GetAbstractArray(treeremodel::arrays::LevelNames))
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
