// SPDX-License-Identifier: BSD-3-Clause
// Conversion between vtkSkeletonExtractor's output arrays and treeremodel::Skeleton,
// shared by the filters that consume a skeleton (private to the module).
#ifndef TreeRemodel_SkeletonArrays_h
#define TreeRemodel_SkeletonArrays_h

#include "BoneAnimation.h"
#include "Skeleton.h"

#include <string>
#include <vector>

class vtkDataArray;
class vtkFieldData;
class vtkFloatArray;
class vtkPolyData;

namespace treeremodel
{
/// Writes `skeleton` into `output` as vtkSkeletonExtractor's contract: one 2-point line per
/// bone, point Width, cell BoneId/BranchId/Level/ParentBoneId/PositionAlongBranch/
/// NormalizedPosition and the per-branch field arrays (docs/design.md). LevelNames is left
/// to the caller.
void SkeletonToPolyData(const Skeleton& skeleton, vtkPolyData* output);

/// Rebuilds the skeleton from a vtkSkeletonExtractor output. Returns false with a
/// message naming the missing or inconsistent array.
bool SkeletonFromPolyData(vtkPolyData* input, Skeleton& skeleton, std::string& error);

/// Adds the per-bone table the GPU mapper needs to `fd`: BoneStart, BoneEnd (3),
/// BoneLength, BoneArcLength (2: arc at start and end), BoneBranch, BoneLevel,
/// BoneParent, BoneBranchLength, BoneBranchWidthRange (2: min, max),
/// BoneBranchRootWidth (from `rootWidths` when given: the widths the mesh was built with),
/// BoneTree. The bones are read from `skeletonData` (a skeleton that SkeletonFromPolyData
/// accepted), the rest from `skeleton`'s branches: its Bones are not needed (the wrapper
/// frees them). Returns false with a message on a bone that does not fit.
bool AddBoneTable(vtkPolyData* skeletonData,
  const Skeleton& skeleton,
  vtkFieldData* fd,
  const std::vector<double>* rootWidths,
  std::string& error);

/// Reads the rest-pose bone table (BoneStart, BoneEnd, BoneParent, BoneLevel,
/// BoneBranch, BoneBranchLength, BoneBranchRootWidth) back from `fd`. Returns false
/// with a message naming what is missing or wrong.
bool BoneTableFromFieldData(vtkFieldData* fd, BoneTable& bones, std::string& error);

/// Reads `numberOfBones` poses from `array` (12 or 16 components). Returns false with
/// a message when its shape does not fit or a value is not finite.
bool BonePosesFromArray(vtkDataArray* array,
  std::size_t numberOfBones,
  std::vector<BonePose>& poses,
  std::string& error);

/// A new `BonePose` array (12 components) holding `poses`; the caller owns it.
vtkFloatArray* NewBonePoseArray(const std::vector<BonePose>& poses);
} // namespace treeremodel
#endif
