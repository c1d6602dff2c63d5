// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file LeafAttachment.h
 * @brief Hangs leaf cards on the bones of a remodelled tree (no VTK).
 *
 * Each leaf (the faces sharing one leaf id) hangs from the closest point of its
 * branch's bones to the leaf: the minimum over the leaf's vertices of the distance to
 * each bone segment. That vertex is the stalk, the closest point on the bone the
 * attach point. Where the branch is unknown (-1, or a reader branch the skeleton does
 * not hold) the nearest bone of the whole tree is taken, and a warning counts those
 * leaves. A leaf with no bone near it at all (a stray card: farther than 5 times its own
 * extent and 5 % of the skeleton's diagonal from every bone) goes to the nearest bone of the
 * whole tree, and a second warning counts those.
 *
 * Weights: rigid on that one bone (weight 1), except where the attach point sits on a
 * joint between two bones of the branch (within JointTolerance of the bone's length
 * from its start or end): it is then snapped onto the joint and the leaf is blended
 * 0.5 / 0.5 across the two bones. Both bones carry the joint to the same posed place
 * (a bone turns about its own start, which its parent carries), so the attach point
 * stays on the posed skeleton either way.
 */
#ifndef treeremodel_LeafAttachment_h
#define treeremodel_LeafAttachment_h

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace treeremodel
{

struct LeafAttachmentInput
{
  // The bone table of the skinned mesh (`BoneStart`, `BoneEnd`, `BoneBranch`,
  // `BoneParent`, `BoneTree`; the last may be empty: one tree).
  std::vector<glm::dvec3> BoneStart;
  std::vector<glm::dvec3> BoneEnd;
  std::vector<int> BoneBranch;
  std::vector<int> BoneParent;
  std::vector<int> BoneTree;
  /// Per reader branch id: the skeleton branch (from the skeleton's `BranchSourceId`),
  /// -1 where the skeleton has none (a dropped orphan).
  std::vector<int> SourceBranchToBranch;

  // The leaves: points, polygons (offsets with faces + 1 entries, then connectivity),
  // and per face its leaf id (>= 0) and its reader branch id (-1: unknown).
  std::vector<glm::dvec3> Points;
  std::vector<std::int64_t> FaceOffsets;
  std::vector<std::int64_t> FaceConnectivity;
  std::vector<int> FaceLeaf;
  std::vector<int> FaceSourceBranch;

  /// A joint within this fraction of the bone's length from the closest point blends.
  double JointTolerance = 1e-3;
};

struct LeafAttachmentResult
{
  bool Ok = false;
  std::string Error;
  std::vector<std::string> Warnings;

  /// Per point, 4 each: bone ids (-1 unused) and weights summing to 1. A point no face
  /// uses gets ids -1 and weights 0 (a reader's output has none).
  std::vector<int> PointBoneIds;
  std::vector<float> PointBoneWeights;
  /// Per point, 2 each: the leaf's own texture coordinates in its plane, v from the
  /// stalk (0) to the far end (1) along the line from the attach point through the
  /// leaf's centroid, u across it (0..1), so one leaf image fits every card.
  std::vector<float> PointTCoords;

  /// Per leaf id (0 .. max id); a leaf id no face uses keeps Bone -1.
  struct Leaf
  {
    int Bone = -1;            ///< the bone it hangs from (the stronger of a blend)
    int OtherBone = -1;       ///< the second bone of a joint blend, else -1
    int Branch = -1;          ///< skeleton branch (the bone's)
    int Tree = 0;             ///< the bone's tree
    bool BranchKnown = false; ///< false: attached to the nearest bone of the whole tree
    glm::dvec3 AttachPoint{ 0.0 };
    double Parameter = 0.0;   ///< 0..1 along Bone
    glm::dvec3 Normal{ 0.0 }; ///< unit, area weighted (Newell); zero if degenerate
    glm::dvec3 Across{ 0.0 }; ///< unit, in its plane across its length (the flutter axis)
    double Size = 0.0;        ///< largest distance between two of its vertices
  };
  std::vector<Leaf> Leaves;
  int UnknownBranchLeaves = 0;
  /// Leaves whose nearest vertex is farther from every bone of the tree than 5 times their
  /// extent and 5 % of the skeleton's bounding diagonal: attached to the nearest bone of the
  /// whole tree, with a warning. The largest such distance.
  int FarLeaves = 0;
  double FarthestLeafGap = 0.0;
};

/// Closest point of segment [a, b] to p; `t` gets its parameter (0 for a point bone).
glm::dvec3 ClosestPointOnSegment(const glm::dvec3& a,
  const glm::dvec3& b,
  const glm::dvec3& p,
  double& t);

/// Attach every leaf. Errors (no bones, a face naming a missing point, table sizes
/// that disagree) leave Ok false and name what is wrong.
LeafAttachmentResult AttachLeaves(const LeafAttachmentInput& input);

/// A leaf's own flutter in the wind, on top of its bone's pose: the leaf turns rigidly
/// about the axis through its attach point across it (its normal x the direction to its
/// centroid) by min(1, Amplitude x strength) x sin(2 pi Frequency t + phase) radians, the
/// phase a hash of the leaf id and the seed. The attach point stays; the tip moves.
struct LeafFlutterOptions
{
  double Amplitude = 0.15; ///< radians at wind strength 1
  double Frequency = 1.7;  ///< Hz
  std::uint32_t Seed = 2011;
};

/// The fluttered rest position of a point of leaf `leaf` (pivot: its attach point, axis:
/// unit or zero, zero leaves it still); applied before the bone's pose.
glm::dvec3 FlutterPoint(const glm::dvec3& point,
  int leaf,
  const glm::dvec3& pivot,
  const glm::dvec3& axis,
  double time,
  double strength,
  const LeafFlutterOptions& options);

/// The same turn for a direction (a normal).
glm::dvec3 FlutterDirection(const glm::dvec3& direction,
  int leaf,
  const glm::dvec3& axis,
  double time,
  double strength,
  const LeafFlutterOptions& options);

/// Thinning leaves with distance (vtkTreeLeafMapper's level of detail). Beyond
/// StartDistance a growing share of the leaves is dropped, by a stable per-leaf rank, and
/// the survivors grow so that the crown's covered area (the sum of the cards' areas) stays
/// that of all the leaves: fewer, larger cards. The kept fraction is
/// f(d) = max(MinimumFraction, (StartDistance / d)^Exponent) beyond StartDistance, 1 before
/// (with Exponent 2 a kept card keeps its size on screen). A leaf of rank r keeps its full
/// share while r <= f, fades linearly to nothing over r in [f, f (1 + FadeWidth)], and every
/// card is scaled by 1 / sqrt(I(f)), I the mean squared fade over ranks 0..1, so the expected
/// total area is constant and each leaf's size is continuous in d: no leaf pops.
struct LeafThinningOptions
{
  double StartDistance = 0.0;   ///< world units; <= 0: no thinning
  double Exponent = 2.0;        ///< how fast the kept fraction falls with distance
  double MinimumFraction = 0.1; ///< never fewer than this share of the leaves
  double FadeWidth = 0.25;      ///< the fade's width, relative to the kept fraction
};

/// A leaf's stable rank in [0, 1): the fractional part of (id + 1) x the golden ratio's
/// inverse, a low-discrepancy sequence, so any leading share of ranks is spread evenly over
/// the leaf ids (the kept area tracks its expectation closely even for a few leaves) and
/// neighbours along a twig get ranks far apart.
double LeafRank(long long leafId);

/// The kept fraction f(d), in [MinimumFraction, 1] (1 when thinning is off).
double LeafKeptFraction(double distance, const LeafThinningOptions& options);

/// The scale of a card of rank `rank` at `distance` about its attach point: 0 for a dropped
/// leaf, 1 before StartDistance, up to 1 / sqrt(MinimumFraction) far away.
double LeafCardScale(double rank, double distance, const LeafThinningOptions& options);

} // namespace treeremodel
#endif
