// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkSkeletonExtractor
 * @brief   Builds a tree's bone hierarchy from vtkXfrogReader output (paper 3.1).
 *
 * Each cross-section midpoint becomes a joint and consecutive joints become
 * bones, ordered from the branch root (the end meeting the parent level; for the
 * trunk, its widest end) to its tip. Each branch of level L > 0 attaches to the
 * closest point on the bone segments of level L-1 (a BVH over bones keeps this
 * n log n), or, where the reader found which piece holds it (field data
 * `BranchPieceParent`, files without branch groups), on that branch's. With Simplify on, every
 * branch above the lowest level is redefined by its root plus the attach points of its children,
 * ending at the last child.
 *
 * Output: one 2-point line per bone. Point data `Width`. Cell data `BoneId`,
 * `BranchId`, `Level`, `ParentBoneId` (-1 for the trunk's first bone; for a
 * branch's first bone, the parent bone it leaves from), `PositionAlongBranch`
 * (arc length at start and end), `NormalizedPosition` (the same over the branch
 * length), `TreeId`. Field data, one tuple per branch: `BranchName`, `BranchLevel`,
 * `BranchParent` (-1 for the trunk), `BranchAttachPoint` (3), `BranchAttachBone`,
 * `BranchAttachParameter`, `BranchLength`, `BranchRootWidth`, `BranchMinWidth`,
 * `BranchMaxWidth`, `BranchFirstBone`, `BranchNumberOfBones`, `BranchSourceId`
 * (the reader's BranchId), `BranchTreeId`; and `LevelNames`.
 *
 * Several level-0 branches are several trees (a plant group, a stand): each trunk starts a
 * tree and every other branch joins the tree of the branch it attaches to (`TreeId`,
 * `BranchTreeId`: 0, 1, ... in trunk order). Branches are numbered depth-first from each
 * trunk in turn, so a parent always comes before its children and a tree's branches and
 * bones are contiguous.
 *
 * @sa vtkXfrogReader
 */
#ifndef vtkSkeletonExtractor_h
#define vtkSkeletonExtractor_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <string> // for std::string
#include <vector> // for std::vector

class TREEREMODELFILTERS_EXPORT vtkSkeletonExtractor : public vtkPolyDataAlgorithm
{
public:
  static vtkSkeletonExtractor* New();
  vtkTypeMacro(vtkSkeletonExtractor, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Replace every branch above the lowest level by its root plus its children's
   * roots (paper 3.1), removing the overshoot past the last child. Default: on.
   */
  vtkSetMacro(Simplify, bool);
  vtkGetMacro(Simplify, bool);
  vtkBooleanMacro(Simplify, bool);
  ///@}

  ///@{
  /**
   * A branch whose root lies farther than this factor times the parent's width
   * from every branch of the previous level is an orphan (warned about by name).
   * Default: 4.
   */
  vtkSetClampMacro(OrphanDistanceFactor, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(OrphanDistanceFactor, double);
  ///@}

  enum OrphanPolicies
  {
    ATTACH_TO_NEAREST_LOWER_LEVEL = 0,
    DROP_ORPHANS = 1
  };

  ///@{
  /// What to do with orphans. Default: ATTACH_TO_NEAREST_LOWER_LEVEL.
  vtkSetClampMacro(OrphanPolicy, int, ATTACH_TO_NEAREST_LOWER_LEVEL, DROP_ORPHANS);
  vtkGetMacro(OrphanPolicy, int);
  ///@}

  /// Warnings (orphans, merged joints...) of the last execution.
  const std::vector<std::string>& GetWarnings() const { return this->Warnings; }

protected:
  vtkSkeletonExtractor();
  ~vtkSkeletonExtractor() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  bool Simplify = true;
  double OrphanDistanceFactor = 4.0;
  int OrphanPolicy = ATTACH_TO_NEAREST_LOWER_LEVEL;

private:
  vtkSkeletonExtractor(const vtkSkeletonExtractor&) = delete;
  // RequestData's work, so that its per-branch lists are freed before the heap is trimmed.
  int Extract(vtkPolyData* input, vtkPolyData* output);
  void operator=(const vtkSkeletonExtractor&) = delete;

  std::vector<std::string> Warnings;
};

#endif
