// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file BranchWrapper.h
 * @brief One continuous, manifold, low-poly mesh around a tree skeleton (paper 3.2, no VTK).
 *
 * Walks each branch from root to tip placing a ring of four vertices around every
 * joint (parallel-transported frames, so rings never twist), joins consecutive rings
 * with triangles and recurses into the children. Where a child joins, two parallel
 * rings on the parent form a knuckle; the knuckle side facing the child is left open
 * and its four vertices become the child's first ring, so parent and child share
 * them. Tips are closed by an apex vertex; the trunk base stays open.
 *
 * Decisions:
 * - Frames: a frame per joint, parallel-transported (minimal rotation between joint tangents,
 *   tangent = normalised sum of the adjacent bone directions). Rings elsewhere (knuckles) take
 *   the previous joint's frame turned onto their own tangent. Ring slots (+u+v) (-u+v) (-u-v)
 *   (+u-v), CCW about the tangent; side i (slots i, i+1) faces +v, -u, -v, +u.
 * - Knuckle: two parallel rings at the child's attach arc +- (its nominal root width)/2, kept
 *   past the parent's root ring (a child: past its hole and where its rings clear its own
 *   parent, see Clear below) and 0.25 width before the apex. Children in attach order: one
 *   overlapping the previous knuckle shares it through the best free side whose normal . its
 *   direction > 0.5 (a side turned further away leaves it no joint that clears the hole),
 *   else gets its own knuckle moved forward past the occupied interval (so intervals never
 *   overlap and no side holds two children). A knuckle may end half its length past the
 *   parent's tip: a simplified branch ends exactly at its last child, whose knuckle is then
 *   centred on the tip, and the tip (apex) moves on by design, without a warning. A knuckle
 *   pushed further (crowding) is narrowed (the child narrows with it) or, with no room at all,
 *   the parent continues straight past its tip (a warning counts these).
 * - Crowding: when the knuckles need more length (plus 0.1 width gaps) than the branch has,
 *   all its knuckles and children are narrowed by supply/demand (at least 0.25, a few passes),
 *   so that crowded twigs keep their joints in front of their holes.
 * - Widths: a branch is never thinner than any child still ahead of it (a simplified branch
 *   ends at its last child, where Expression 1 would be 0), but a child never wider than its
 *   hole. A child's root width is min(nominal, hole edges); FileWidths are clamped to it too.
 * - Clear: a child's ring of width w at c with tangent t clears its hole when t . n >= 0.2 and
 *   every corner, whatever the ring's turn, is 0.15 root width in front of the hole's plane:
 *   (c - hole) . n - (w / sqrt 2) sin(t, n) >= 0.15 root width. The parent's knuckle lies
 *   behind that plane, so segments between clear rings cannot cut it. A child skips its joints
 *   up to its hole and those not clear (with w = root width, the widest a ring can be); with
 *   none left, the hole is closed by an apex pushed out by the child's width.
 * - Collar: unless the child's first ring (or bare apex) lies inside the prism its hole sweeps
 *   along n, a ring 0.9 x min(root width, next ring width) wide is put 0.15 root width in front
 *   of the hole, square to it; the first segment then stays in the prism (cannot reach the
 *   parent beside the hole) and the second in front of the plane. Checked by the Moller test
 *   (JunctionsDoNotSelfIntersect).
 * - Displaced children (known limit, kept): a child attached where its parent still runs
 *   inside the grandparent (before the parent's first knuckle position: past its hole and
 *   where its rings clear) gets its knuckle where the parent emerges, which can be parent
 *   widths from its bones (the skeleton itself runs inside the grandparent there, so there is
 *   no surface to attach to). Its mesh can then lie beside its bones and its normals face
 *   them on average. WrappedMesh::BranchDisplaced records these children, DisplacedBranches
 *   counts them (a warning too); about 3-4% of the branches of the generated test trees.
 * - Joint rings within 0.05 width of a knuckle, or within 0.02 width of the previous ring, are
 *   dropped.
 * - Influences: joint ring 0.5/0.5, end ring 1.0, knuckle rings as the joint they surround
 *   (else 1.0 of the containing bone), collar 1.0 of the first bone, apex 1.0 of the last bone;
 *   hole vertices add 1.0 of the child's first bone, so two siblings on adjacent sides both
 *   reach their shared edge. A bone that drives no ring (its joints skipped or dropped) adds
 *   0.5 to the ring closest by arc with a free slot (knuckle rings keep two for children), so
 *   every bone drives some vertex and no vertex needs more than four.
 *
 * Performance: the triangles go, in order, to an OpenMesh halfedge mesh (connectivity only,
 * kept private to the .cxx) whose add_face refuses non-manifold additions; it runs on a second
 * thread while the rings are placed (consecutive triangle pairs of a ring join go in as one
 * quad: half the calls), so the wrapper never waits for it on two cores. All arrays are
 * reserved to an upper bound first (they never move while the checker reads them). While the
 * checker is held, the influence weights are kept in halves (one byte a slot), the bones are
 * freed first where the caller allows it (WrapSkeletonFreeingBones), and the per-triangle
 * levels and areas wait until it is freed: the wrap's end is a remodel's peak. The
 * result is flat arrays in the VTK layouts (influences as 4 int32 + 4 float slots per point,
 * no per-point allocations). All but the points are LargeVectors, so vtkBranchWrapper hands
 * their buffers to VTK arrays (release()) instead of copying them: no second copy of the mesh
 * in memory and no fresh pages touched for it (issue 19).
 */
#ifndef treeremodel_BranchWrapper_h
#define treeremodel_BranchWrapper_h

#include "LargeAllocation.h"
#include "Skeleton.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace treeremodel
{

enum class WidthModel
{
  Expression1, ///< paper's 1/x curve from the root width (parent's width at the attach point)
  FileWidths   ///< the widths read from the file, interpolated along the bones
};

/// Expression 1 of the paper: width at normalised position x (0 root .. 1 tip) of a
/// branch whose root width is `rootWidth`: ((1 / (3x + 1)) - 0.25) / 0.75 * rootWidth.
double Expression1Width(double x, double rootWidth);

/// Influence of one bone on one vertex.
struct BoneInfluence
{
  int Bone = -1;
  double Weight = 0.0;
};

/// Construction influences kept per vertex: the four SkinWeights keeps (the strongest when
/// there are more, which only a knuckle vertex shared by several openings can be offered; on
/// generated trees and the sample tree no vertex is offered more than four).
constexpr int MaxPointInfluences = 4;

struct WrappedMesh
{
  std::vector<glm::dvec3> Points;
  /// Counter-clockwise seen from outside; laid out as a flat connectivity array (3 ids each).
  LargeVector<std::array<std::int32_t, 3>> Triangles;
  // Per point:
  LargeVector<glm::vec2> TextureCoords;  ///< u around the branch (0..1), v along (arc / width)
  LargeVector<std::int32_t> PointBranch; ///< branch whose ring created the point
  LargeVector<std::int32_t> PointJoint;  ///< joint index within that branch (-1: knuckle/apex)
  /// Construction-time influences, before normalisation (SkinWeights normalises):
  /// 0.5 + 0.5 for the two bones at a joint, 1.0 at a branch end, accumulated where
  /// a vertex is shared by a parent's knuckle and a child's first ring, plus 0.5 of each bone
  /// that drives no ring of its own (see Influences above). In insertion order, padded with
  /// bone -1 / weight 0; a bone offered twice is summed in its slot. Weights are multiples of
  /// 0.5, exact in float.
  LargeVector<std::array<std::int32_t, MaxPointInfluences>> PointInfluenceBones;
  LargeVector<std::array<float, MaxPointInfluences>> PointInfluenceWeights;
  /// Vertices that were offered more than MaxPointInfluences bones (the strongest kept).
  std::size_t OverfullVertices = 0;
  // Per triangle:
  LargeVector<std::int32_t> TriangleBranch;
  LargeVector<std::int32_t> TriangleLevel;
  LargeVector<double> TriangleArea;
  // Per branch:
  /// The child's first ring: the four ids of the hole left in its parent's knuckle,
  /// counter-clockwise about the hole's outward normal (-1s for the trunk).
  std::vector<std::array<std::int32_t, 4>> BranchOpening;
  /// Root width used (for a child at most the edges of its hole; Expression1 scales by it).
  std::vector<double> BranchRootWidth;
  /// 1 for a child whose knuckle was placed where its parent clears the grandparent, because
  /// it attaches where the parent still runs inside the grandparent (see "Known limit"): its
  /// first ring can lie away from its own bones. 0 elsewhere.
  std::vector<std::uint8_t> BranchDisplaced;
  std::size_t DisplacedBranches = 0; ///< how many BranchDisplaced are 1
  // Boundary: the open ring at each trunk's base (point ids, in order; 4 per tree, trees in
  // skeleton order).
  std::vector<std::int32_t> BaseRing;
  std::vector<std::string> Warnings;

  /// Number of influences of vertex v (its used slots).
  int InfluenceCount(std::size_t v) const
  {
    int n = 0;
    while (n < MaxPointInfluences && PointInfluenceBones[v][n] >= 0)
    {
      ++n;
    }
    return n;
  }
};

struct BranchWrapperOptions
{
  WidthModel Widths = WidthModel::Expression1;
  /// Widths below this fraction of the branch's root width are raised to it, so no
  /// ring collapses (zero-width tips are closed by the apex instead).
  double MinimumWidthFraction = 0.05;
  /// The widths are diameters of round sections (measured, as a QSM's), not the sides of
  /// square ones (Xfrog's): each ring's corners then lie on the circle of that diameter (its
  /// side is width / sqrt 2), so the rounded surface the mapper draws (Expression 3, which
  /// rounds through the corners) has the measured diameter and encloses the measured volume.
  bool RoundSections = false;
  /// Threads: 0 = DefaultThreadCount() (Core/ThreadCount.h), 1 = none. With two or more,
  /// OpenMesh's manifold checks (add_face) run on a second thread while the wrapper places
  /// the next rings.
  int NumberOfThreads = 0;
  /// Optional progress and abort (Core/ParallelFor.h), per branch; aborted: WrapSkeleton
  /// fails with "wrapper: aborted". Default none.
  WorkControl* Control = nullptr;
};

/// Wrap `skeleton`. Returns false with an error naming the branch on failure.
bool WrapSkeleton(const Skeleton& skeleton,
  const BranchWrapperOptions& options,
  WrappedMesh& mesh,
  std::string& error);

/// WrapSkeleton for a caller done with `skeleton`'s bones: it reads where each child attaches
/// along its parent, then frees them before it places the first ring (the wrapper reads only
/// the branches). At 10^5 branches the bones are about 85 MB that would otherwise sit beside
/// the mesh and the halfedge check at a remodel's peak (issue 19). The branches are kept;
/// Bones is empty afterwards.
bool WrapSkeletonFreeingBones(Skeleton& skeleton,
  const BranchWrapperOptions& options,
  WrappedMesh& mesh,
  std::string& error);

} // namespace treeremodel
#endif
