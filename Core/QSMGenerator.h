// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file QSMGenerator.h
 * @brief Writes the generator's synthetic trees as QSM cylinder tables, with ground truth (no VTK).
 *
 * A QSM (quantitative structure model) describes a laser-scanned tree as fitted
 * cylinders. This writes GenerateTree()'s trees in three QSM layouts so the QSM
 * reader can be tested against exactly known cylinders.
 *
 * Geometry (before Scale and Offset; a written point is Scale * p + Offset):
 * - Every branch becomes a chain of cylinders joint to joint: cylinder k runs from
 *   joint k to joint k+1 with radius (Widths[k] + Widths[k+1]) / 4, clamped to at
 *   least 1e-3 x the trunk's root width. Leaves are not written.
 * - A child's first cylinder starts on its parent cylinder's axis and ends at
 *   Joints[1] (single-joint child: at Joints[0]); a joint that would give a zero
 *   length cylinder is skipped. The start is the AttachPoint itself, except where
 *   the parent cylinder is itself a child's first cylinder (which starts at the
 *   parent's AttachPoint, not at its Joints[0]) or a split half: there it is the
 *   point of that cylinder's axis segment closest to the AttachPoint.
 * - The parent cylinder of a child's first cylinder is the parent branch's cylinder
 *   whose arc-length interval contains AttachParameter x the parent's joint arc
 *   length (intervals [start, end); the last cylinder at the tip). Within a branch,
 *   cylinder k+1's parent is cylinder k.
 * - OffsetChildren (~30 % of children): the start moves perpendicular to the parent
 *   cylinder's axis, towards the child, by 0.3..1.3 x the parent cylinder's radius.
 * - WiderChildren (~10 % of children): the first radius is 1.2..1.5 x the parent
 *   cylinder's radius.
 * - AddedCylinders (~5 % of the cylinders that are neither first nor last of their
 *   branch): split at the midpoint into two cylinders of the same radius, the second
 *   flagged Added.
 * - StemBaseBelowScan: a first trunk cylinder from Joints[0] - 0.3 x root width x
 *   (unit first trunk direction) to Joints[0], radius of the next one, flagged Added.
 * - GapsAndOverlaps: at every joint between two consecutive cylinders of a branch
 *   (split points and the stem base included) the end of the first moves back (gap)
 *   or forward (overlap) along its own axis by d/2 and the start of the second moves
 *   forward (gap) or back (overlap) along its own axis by d/2, where d is 1..8 % of
 *   the shorter original cylinder, so the two ends differ by at most 10 % of the
 *   shorter written cylinder. A gap that would uncover a child's start becomes an
 *   overlap, so every child start stays on its parent cylinder's written segment.
 * - Lengths, the TreeQSM axis and the volume are computed before Offset (exact even
 *   for georeferenced coordinates); Length = Scale x |end - start|.
 *
 * Order: tree after tree (TreeGeneratorOptions::Trees), each depth-first over branches,
 * parents before children: a branch's cylinders root to tip, then its child branches (by parent
 * cylinder, then branch index), each with its own subtree. ShuffleRows then permutes the rows (ids
 * stay).
 *
 * Ids (Id == row number before shuffling, counted from the format's first id):
 * - SimpleForest: ID from 0, root parentID -1, segmentID and branchID = branch index
 *   (trunk 0), parentSegmentID = parent branch index or -1, branchOrder = level.
 * - ARchi: cyl_ID from 1, root parent_ID 0, axis_ID = segment_ID = branch index + 1,
 *   branching_order = level (0 for the stem), extension_ID = next cylinder of the
 *   branch or 0, node_ID 0.
 * - TreeQSMText: ids are 1-based row numbers, parent 0 = none, branch = branch index
 *   + 1, order = level, positionInBranch from 1, extension = next cylinder or 0.
 *
 * Columns:
 * - SimpleForest / rTwig CSV, 17 columns, header " ID, parentID, startX, startY,
 *   startZ, endX, endY, endZ, radius, length, growthLength, averagePointDistance,
 *   segmentID, parentSegmentID, branchOrder, reverseBranchOrder, branchID" (the real
 *   header: leading space, no space before segmentID). growthLength = own length plus
 *   all descendants'; averagePointDistance = 0.001 x Scale; reverseBranchOrder = 1 at
 *   tips, +1 across every branching towards the root (max over descendants).
 * - aRchi CSV, 16 columns, header "startX,startY,startZ,endX,endY,endZ,cyl_ID,
 *   parent_ID,extension_ID,radius_cyl,length,volume,axis_ID,segment_ID,node_ID,
 *   branching_order"; volume = pi r^2 length.
 * - TreeQSM text, 16 tab-separated columns, no header: radius, length, start x y z,
 *   axis x y z (unit), parent, extension, branch, branchOrder, positionInBranch,
 *   mad (0), SurfCov (1), added (0/1): TreeQSM 2.4's cylinder columns without the
 *   last, UnmodRadius (TreeQSM 2.0 wrote the 14 without mad and SurfCov).
 * Numbers are written in the shortest form that round-trips the double exactly;
 * lines end in "\n".
 */
#ifndef treeremodel_QSMGenerator_h
#define treeremodel_QSMGenerator_h

#include "TreeGenerator.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace treeremodel
{

enum class QSMWriteFormat
{
  SimpleForest, ///< SimpleForest / rTwig cylinder CSV
  ARchi,        ///< aRchi cylinder CSV
  TreeQSMText   ///< TreeQSM's tab-separated cylinder text (cylinder.txt)
};

struct QSMGeneratorOptions
{
  QSMWriteFormat Format = QSMWriteFormat::SimpleForest;
  /// Consecutive cylinders of a branch: each inner joint is moved apart (gap) or
  /// together (overlap) by up to 10 % of the shorter cylinder, along the branch.
  bool GapsAndOverlaps = false;
  /// ~10 % of children get a first radius 1.2-1.5x their parent's radius at the attach point.
  bool WiderChildren = false;
  /// ~30 % of children start not on the parent's axis but offset perpendicular to it by
  /// 0.3..1.3 x the parent's radius there (inside the radius or a little off its surface).
  bool OffsetChildren = false;
  /// ~5 % of the inner cylinders are split in two and the second half flagged "added"
  /// (TreeQSM's gap-filling cylinders); only TreeQSMText writes the flag.
  bool AddedCylinders = false;
  /// An extra first trunk cylinder reaching 0.3 trunk widths below the trunk base, flagged added.
  bool StemBaseBelowScan = false;
  /// Added to every coordinate (georeferenced data: e.g. (4.5e5, 5.4e6, 250)).
  glm::dvec3 Offset{ 0.0 };
  /// Rows in random order (ids unchanged); ignored for TreeQSMText, whose ids are row numbers.
  bool ShuffleRows = false;
  /// Multiplies every length (a 1e-3 scale gives millimetre cylinders).
  double Scale = 1.0;
};

struct QSMGroundTruthCylinder
{
  long long Id = 0;         ///< as written in the file
  long long Parent = -1;    ///< parent's Id as written; the format's "none" value for the root
  int Branch = 0;           ///< index into GeneratedTree::Branches
  int PositionInBranch = 0; ///< 0 for the branch's first cylinder
  glm::dvec3 Start{ 0.0 }, End{ 0.0 }; ///< as written (offset and scale included)
  double Radius = 0.0;                 ///< as written (scale included)
  double Length = 0.0;                 ///< as written: Scale x |end - start| before the offset
  glm::dvec3 Axis{ 0.0 };              ///< unit end - start, computed before the offset
  bool Added = false;
};

struct GeneratedQSM
{
  GeneratedTree Tree;                            ///< the tree it came from
  std::vector<QSMGroundTruthCylinder> Cylinders; ///< in id order (parents before children)
  std::vector<int> BranchFirstCylinder; ///< per branch: index into Cylinders of its first cylinder
  /// Per branch: index into Cylinders of the parent cylinder it starts from (-1 for the trunk).
  std::vector<int> BranchParentCylinder;
  double Volume = 0.0;      ///< sum of pi r^2 l over the cylinders
  double TotalLength = 0.0; ///< sum of l
  std::uint32_t Seed = 1;   ///< the tree's seed (ShuffleRows draws from it)
};

/// Generate the tree and its cylinders (deterministic for the tree's seed). Ids follow
/// options.Format: write the result with the same options.
GeneratedQSM GenerateQSM(const TreeGeneratorOptions& tree, const QSMGeneratorOptions& options);

/// The file text in options.Format.
std::string QSMText(const GeneratedQSM& qsm, const QSMGeneratorOptions& options);

/// Write QSMText to `path`; returns false (and sets `error`) on I/O error.
bool WriteQSMFile(const GeneratedQSM& qsm,
  const QSMGeneratorOptions& options,
  const std::string& path,
  std::string& error);

/// The ground truth as JSON text: "cylinders" (id, parent, branch, positionInBranch,
/// radius, length, start, end, axis, added), "branches" (level, parent, firstCylinderId,
/// parentCylinderId: the format's none value for the trunk), "volume", "totalLength".
std::string QSMTruthJson(const GeneratedQSM& qsm);

} // namespace treeremodel
#endif
