// SPDX-License-Identifier: BSD-3-Clause
// Conversion between vtkSkeletonExtractor's output arrays and treeremodel::Skeleton,
// shared by the filters that consume a skeleton (private to the module).
#ifndef TreeRemodel_SkeletonArrays_h
#define TreeRemodel_SkeletonArrays_h

#include "Skeleton.h"

#include <string>
#include <vector>

class vtkFieldData;
class vtkPolyData;

namespace treeremodel
{
/// Rebuilds the skeleton from a vtkSkeletonExtractor output. Returns false with a
/// message naming the missing or inconsistent array.
bool SkeletonFromPolyData(vtkPolyData* input, Skeleton& skeleton, std::string& error);

/// Adds the per-bone table the GPU mapper needs to `fd`: BoneStart, BoneEnd (3),
/// BoneLength, BoneArcLength (2: arc at start and end), BoneBranch, BoneLevel,
/// BoneParent, BoneBranchLength, BoneBranchWidthRange (2: min, max),
/// BoneBranchRootWidth (from `rootWidths` when given: the widths the mesh was built with).
void AddBoneTable(const Skeleton& skeleton,
  vtkFieldData* fd,
  const std::vector<double>* rootWidths = nullptr);
} // namespace treeremodel
#endif
