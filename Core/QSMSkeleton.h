// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file QSMSkeleton.h
 * @brief The bone hierarchy of a QSM cylinder table: the same Skeleton the Xfrog chain builds.
 *
 * Decisions:
 * - Links: each cylinder's parent must exist; exactly one cylinder has none (the stem base);
 *   every cylinder must reach it through its parents (no cycles). Errors name the file, the
 *   line and the cylinder id.
 * - Branches: a branch continues from a cylinder into one child. With the file's branch ids,
 *   that is a child of the same branch (TreeQSM's extension first, where given); without them,
 *   the child with the longest growth length (its length plus all its descendants'), as
 *   rTwig reconstructs branches. Every other child starts a branch. The level is the depth in
 *   the branch hierarchy (the stem is 0), so the file's branch orders are kept only as data
 *   (a disagreement is a warning).
 * - Joints: the first cylinder's start, the point halfway between each cylinder's end and the
 *   next one's start (so gaps and overlaps close), the last cylinder's end. Widths are measured
 *   diameters: 2 r at the branch ends, r_k + r_k+1 between two cylinders. A cylinder without a
 *   radius takes the width interpolated from its branch's measured neighbours; a branch with
 *   none takes Expression 1 from its parent's width where it attaches.
 * - Attachment: the closest point to the branch's first joint on its parent cylinder's axis
 *   (the segment between that cylinder's joints), so a branch that starts inside its parent
 *   or a little off its surface attaches to the parent's centre line. After simplification
 *   it is re-projected onto the bone that covers that cylinder.
 * - Simplification (on by default): runs of nearly collinear cylinders become one bone. A
 *   joint is dropped when the bone from the last kept joint to the next kept one passes
 *   within Tolerance x its radius and its width is within Tolerance x its width of the
 *   bone's interpolated width (Douglas-Peucker, so the result never strays further).
 * - Children are ordered along their parent by arc length of the attach point; branches are
 *   numbered depth-first from the stem, bones per branch root to tip (the Skeleton contract).
 * - Georeferenced tables: when the tree lies farther from the origin than 100 x its bounding
 *   diagonal (float, which the mesh and the GPU use, would lose millimetres there), the
 *   coordinates are shifted by the stem base, which Origin keeps (a warning says so).
 */
#ifndef treeremodel_QSMSkeleton_h
#define treeremodel_QSMSkeleton_h

#include "QSMTable.h"
#include "Skeleton.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace treeremodel
{

enum class QSMRecenter
{
  Never,
  Automatic, ///< only when float would lose precision (see above)
  Always     ///< the stem base becomes the origin
};

struct QSMSkeletonOptions
{
  bool Simplify = true;
  /// Simplification tolerance, a fraction of the local radius (position) and width (width).
  double Tolerance = 0.5;
  /// With Simplify, a bone spans at most this many times its width (0: no limit), so the
  /// wind can still bend a long straight stem, and its faces stay comparable in area to
  /// the twigs' (the mapper refines by relative face area: with 4, the refined volume of the
  /// real scan fell 12 % short of the cylinders', with 2 it is 9 %; docs/benchmarks.md).
  double MaxBoneLength = 2.0;
  QSMRecenter Recenter = QSMRecenter::Automatic;
  /// A table with several cylinders without a parent holds several trees (a plot): each
  /// such cylinder starts a stem. Off, that is an error (most tables hold one tree, and a
  /// lost parent link would otherwise pass as a second tree).
  bool SeparateTrees = false;
  /// Optional progress and abort (Core/ParallelFor.h), per pass and branch; aborted:
  /// BuildQSMSkeleton fails with "<file>: aborted". Default none.
  WorkControl* Control = nullptr;
};

struct QSMSkeleton
{
  treeremodel::Skeleton Skeleton;      ///< what vtkSkeletonExtractor would write
  std::vector<std::string> LevelNames; ///< "Stem", "Order1", ...
  // Per bone:
  std::vector<long long> BoneFirstCylinderId; ///< file id of the first cylinder the bone covers
  std::vector<int> BoneCylinderCount;         ///< how many cylinders it covers
  // Per branch (skeleton order):
  std::vector<long long> BranchFileId; ///< the file's branch id, -1 when the file has none
  std::vector<int> BranchFileOrder;    ///< the file's branch order, -1 when the file has none
  std::vector<long long> BranchFirstCylinderId;
  // Per cylinder (file order):
  std::vector<int> CylinderBone; ///< the bone that covers it
  glm::dvec3 Origin{ 0.0 };      ///< subtracted from the file's coordinates
  // Figures of the table:
  std::size_t NumberOfCylinders = 0;
  std::size_t NumberOfAddedCylinders = 0;
  std::vector<std::size_t> BranchesPerOrder; ///< per level
  double TotalLength = 0.0;                  ///< sum of cylinder lengths
  double CylinderVolume = 0.0;               ///< sum of pi r^2 l (measured radii only)
  std::vector<std::string> Warnings;
};

/// Builds the hierarchy. Returns false with an error naming the file, line and cylinder.
bool BuildQSMSkeleton(const QSMTable& table,
  const QSMSkeletonOptions& options,
  QSMSkeleton& result,
  std::string& error);

} // namespace treeremodel
#endif
