// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file Skeleton.h
 * @brief Bone hierarchy of a tree from its branch cross-sections (paper 3.1, no VTK).
 *
 * Decisions (the contract beyond the field comments):
 * - Order: a branch's joints may come in any order (an Xfrog group's faces shuffled). When
 *   the file order is not a shortest path through them (its length exceeds the minimum
 *   spanning tree's), they are put in the order of that tree's longest path, joints off it
 *   beside their nearest path joint; a warning names the branches.
 * - Joints closer than CoincidenceTolerance x (bounding-box diagonal of all joints) to the
 *   previous joint of the same branch are removed; the kept joint takes the wider width of the
 *   two (a duplicated square must not thin the branch). One summary warning names the branches.
 * - Trees: each level-0 branch is the trunk of a tree. A child joins the tree of the branch it
 *   attaches to (level L-1 of every tree is searched), so trees come apart where their crowns
 *   do; a child nearer another tree's limb than its own joins that tree.
 * - Orientation: a trunk's root is its wider end (ties keep file order). A branch of level
 *   L > 0 has its root at the end closer to the bone segments of level L-1 (ties: the wider
 *   end, then file order). An orphan attached to a lower level is oriented against all lower
 *   levels instead. Reversed tells whether the joints were flipped.
 * - Parent: the closest point on the bone segments of level L-1 to the root joint (exact
 *   point-to-segment distance through a per-level AABB tree; a one-joint branch is a point).
 *   Ties go to the lower input index, then the lower bone. A root past the parent's tip or
 *   before its root attaches to that end (parameter 1 or 0). A branch whose input names its
 *   parent (SkeletonBranchInput::Parent, of level L-1) takes the closest point on that
 *   branch's segments instead: the reader saw which piece holds it, where the nearest one
 *   may be a cousin crossing its root. Should that parent be farther than the orphan
 *   distance, the named parent is dropped and the level is searched as above.
 * - Orphan: a root farther than OrphanDistanceFactor x max(parent width at the closest point,
 *   own root width, 1e-6 x bounding-box diagonal) from level L-1. Each orphan gets a warning
 *   naming it and the distance. AttachToNearestLowerLevel: attaches to the closest point of all
 *   levels 0..L-1 (equal distances prefer the higher level). Drop: the orphan and all its
 *   descendants are left out (each descendant gets its own warning), and DroppedInputs lists
 *   them. If more than half the branches of a level are orphans w.r.t. level L-1, BuildSkeleton
 *   fails ("levels in the wrong order").
 * - Children are ordered by arc length of the attach point along the parent's original
 *   skeleton (the same as bone index, then parameter), ties by input index.
 * - Simplification (paper 3.1): a branch without children keeps its joints (so does every
 *   branch of the deepest level). A branch with children becomes its root joint followed by the
 *   attach points of its children in order; attach points within the coincidence tolerance of
 *   the previous joint, or within AttachMergeFactor x (parent width there), share that joint
 *   (whorls, or children attached at the root); the branch ends at its last child's attach
 *   point. New joints get the original branch width interpolated at the attach point.
 *   AttachPoint/RootWidth are those on the original (unsimplified) parent, so the simplified
 *   parent passes exactly through them; a child merged into a shared joint gets that joint
 *   (itself an attach point on the original parent) as AttachPoint, its width as RootWidth.
 * - Every branch has at least one bone: a one-joint branch gets one zero-length bone from the
 *   joint to itself. A child's AttachBone is, after simplification, the bone that ends at its
 *   attach joint with parameter 1, or the parent's first bone with parameter 0 when it attaches
 *   at the parent's root joint (always so for a one-joint parent). Without simplification it is
 *   the original bone and parameter of the closest point.
 */
#ifndef treeremodel_Skeleton_h
#define treeremodel_Skeleton_h

#include <glm/vec3.hpp>

#include <string>
#include <vector>

namespace treeremodel
{
class WorkControl;

/// What the skeleton needs of one branch: its cross-section centres and widths (in any
/// order, see "Order" above), and the level it belongs to.
struct SkeletonBranchInput
{
  std::string Name;
  int Level = 0;
  std::vector<glm::dvec3> Joints;
  std::vector<double> Widths;
  glm::dvec3 Normal{ 0.0 }; ///< a section normal, used for one-section branches
  /// Input index of the branch this one hangs from, where the reader knows it (pieces
  /// without branch groups, whose levels come from that hierarchy); -1: found here. A
  /// parent that is not of level Level - 1 is ignored (see "Parent" above).
  int Parent = -1;
};

enum class OrphanPolicy
{
  AttachToNearestLowerLevel, ///< warn, then attach to the closest branch of any lower level
  Drop                       ///< warn, then leave the branch (and its subtree) out
};

struct SkeletonOptions
{
  bool Simplify = true;
  /// A root farther than OrphanDistanceFactor x (parent width at the closest point,
  /// at least the branch's own root width) from level L-1 makes the branch an orphan.
  double OrphanDistanceFactor = 4.0;
  OrphanPolicy Orphans = OrphanPolicy::AttachToNearestLowerLevel;
  /// Consecutive joints closer than this x (bounding-box diagonal) are one joint; attach
  /// points closer than that share one joint after simplification.
  double CoincidenceTolerance = 1e-9;
  /// With Simplify, a child whose attach point is within AttachMergeFactor x (parent width
  /// there) of the previous joint of the simplified parent shares that joint: whorl children
  /// whose first sections sit around the parent project to slightly different points on a
  /// crooked centre line. 0 merges only coincident attach points.
  double AttachMergeFactor = 0.1;
  /// Threads for the closest-point queries; 0 = treeremodel::DefaultThreadCount().
  int NumThreads = 0;
  /// Each level-0 branch starts a tree of its own (a plant group, a stand); false makes more
  /// than one trunk an error.
  bool SeveralTrees = true;
  /// Optional progress and abort (Core/ParallelFor.h), per level attached; aborted:
  /// BuildSkeleton fails with "skeleton: aborted". Default none.
  WorkControl* Control = nullptr;
};

struct Bone
{
  int Branch = -1;
  int Level = 0;
  int Tree = 0; ///< the tree of its branch
  glm::dvec3 Start{ 0.0 }, End{ 0.0 };
  double StartWidth = 0.0, EndWidth = 0.0;
  double Length = 0.0;
  double ArcStart = 0.0, ArcEnd = 0.0; ///< arc length along the branch at both ends
  int ParentBone = -1; ///< previous bone of the branch; for a first bone the parent's attach bone
};

struct SkeletonBranch
{
  std::string Name;
  int Level = 0;
  int Parent = -1;     ///< branch index, -1 for a trunk only (orphans never become roots)
  int Tree = 0;        ///< which tree (0..Skeleton::NumTrees-1, in the order of their trunks)
  int AttachBone = -1; ///< global bone index on the parent
  double AttachParameter = 0.0; ///< 0..1 along AttachBone
  glm::dvec3 AttachPoint{ 0.0 };
  double RootWidth = 0.0; ///< parent's width at the attach point (own root width for the trunk)
  std::vector<glm::dvec3> Joints;  ///< root to tip (after simplification)
  std::vector<double> Widths;      ///< per joint
  std::vector<int> Children;       ///< ordered by attach position along this branch
  int FirstBone = 0, NumBones = 0; ///< range into Skeleton::Bones
  double Length = 0.0, MinWidth = 0.0, MaxWidth = 0.0;
  int InputIndex = -1; ///< index in the input vector
  /// Per joint, the index of the input joint it came from; -1 for a joint made by
  /// simplification at an attach point that is not an original joint.
  std::vector<int> JointInput;
  bool Reversed = false;     ///< joints run opposite to the input order
  bool Orphan = false;       ///< root too far from level L-1, attached to a lower level
  double RootDistance = 0.0; ///< distance from the root joint to AttachPoint (0 for the trunk)
  glm::dvec3 Normal{ 0.0 };  ///< copied from the input
};

struct Skeleton
{
  /// Depth-first from each trunk, parents first; tree after tree, so a tree's branches (and
  /// bones) are one contiguous range.
  std::vector<SkeletonBranch> Branches;
  std::vector<Bone> Bones; ///< grouped per branch, root to tip
  std::vector<std::string> Warnings;
  std::vector<int> DroppedInputs; ///< input indices left out by OrphanPolicy::Drop, ascending
  int NumLevels = 0;
  int NumTrees = 0;
};

/// Build the hierarchy. Branch levels must run 0..n-1; each level-0 branch (a trunk) starts
/// a tree (exactly one trunk without SkeletonOptions::SeveralTrees); otherwise returns false
/// with an error naming the offender.
/// Every branch needs at least one joint, one width per joint (finite, >= 0) and finite
/// coordinates. On failure the skeleton is left empty.
bool BuildSkeleton(const std::vector<SkeletonBranchInput>& branches,
  const SkeletonOptions& options,
  Skeleton& skeleton,
  std::string& error);

/// Appends the bones of `skeleton.Branches[branch]` (its joints, widths, Parent and, for a
/// child, AttachBone already set; parents' bones already appended) and sets its FirstBone,
/// NumBones, Length, MinWidth and MaxWidth: one bone per pair of consecutive joints, a
/// one-joint branch one zero-length bone. Shared by BuildSkeleton and BuildQSMSkeleton.
void AppendBranchBones(Skeleton& skeleton, int branch);

} // namespace treeremodel
#endif
