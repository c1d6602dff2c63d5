// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file TreeGenerator.h
 * @brief Writes synthetic trees in the Xfrog OBJ layout, with ground truth (no VTK).
 *
 * Used by tests and benchmarks: every branch's level, parent, attach point,
 * joints (root to tip) and widths are known exactly.
 */
#ifndef treeremodel_TreeGenerator_h
#define treeremodel_TreeGenerator_h

#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace treeremodel
{

enum class SectionLayout
{
  Quads,         ///< one quad per square (Xfrog default)
  TrianglePairs, ///< two triangles per square
  Tube,          ///< consecutive rings joined into an open tube of quads
  Arbaro         ///< one group per level, one smoothing group per branch, squares as quads
};

/// How the Tube layout closes a branch's tip.
enum class TubeEnd
{
  Open,     ///< the last ring is the tube's edge
  Apex,     ///< triangles to one vertex at the last joint (Arbaro's cone; no last ring)
  Polygon,  ///< one polygon over the last ring
  CentreFan ///< triangles to a centre vertex in the last ring's plane (a flat cap)
};

/// How branches are told apart in the file.
enum class BranchGrouping
{
  PerBranch, ///< a group per branch (Xfrog), or per level with smoothing groups (Arbaro)
  None,      ///< no `g` or `o` at all: each branch is its own connected tube
  OneObject  ///< `o tree` for everything, leaves mixed in (Blender)
};

enum class NameStyle
{
  Capitalized, ///< Trunk1, Branch12, Twig3, Shoot4, Sprig5
  Lowercase,   ///< trunk_001, limb_012, twig_003 ... (level names drop the '_')
  Uppercase    ///< TRUNK1, LIMB7, TWIG3 ...
};

struct TreeGeneratorOptions
{
  std::uint32_t Seed = 1;
  int Levels = 3; ///< 1..5, including the trunk level
  /// Children per parent branch for levels 1..Levels-1 (missing entries repeat the last).
  std::vector<int> ChildrenPerBranch{ 6, 4, 3, 3 };
  int SectionsPerBranch = 8; ///< cross-sections of the lowest level; higher get more
  double TrunkLength = 10.0;
  double TrunkWidth = 0.8;
  /// Arbaro ignores Names: groups are "trunk", "stems_1", "stems_2"...
  SectionLayout Layout = SectionLayout::Quads;
  NameStyle Names = NameStyle::Capitalized;
  bool ShuffleFaces = false;        ///< list faces of a branch in random order
  bool ReverseSomeBranches = false; ///< list sections tip->root for ~half the branches
  bool ZUp = false;                 ///< default Y is up
  /// Children leave in whorls of 3 at one point; the per-branch child count is then
  /// rounded to a multiple of 3 (at least 3).
  bool Whorls = false;
  bool Leaves = false; ///< add a "Leaf<N>" group per lowest-level branch tip
  /// Last fraction of each branch's joints get width exactly 0 (at least one, never
  /// the root); children then attach only where the parent still has width.
  double ZeroWidthFraction = 0.0;
  /// Repeat ~5% of squares verbatim (new vertices, same coordinates); in the Tube
  /// layout the ring is repeated in sequence, giving a zero-length tube segment.
  bool DuplicateSomeSquares = false;
  bool SingleSquareTwigs = false; ///< a few lowest-level branches have one square
  bool NegativeIndices = false;   ///< write face indices relative (negative)
  /// Tube layout: vertices per ring (3..12; 4 with the other two defaults writes the classic
  /// tube). Other than 4, they lie on the circle of the joint's width (a diameter).
  int RingVertices = 4;
  TubeEnd TipEnd = TubeEnd::Open; ///< Tube layout: how each tip is closed
  /// Tube layout: close each base too (a polygon for 5+ vertices a ring, else a centre fan).
  bool CapBase = false;
  /// None and OneObject need the Tube layout (a branch is then one connected piece).
  BranchGrouping Grouping = BranchGrouping::PerBranch;
  bool CrlfLineEnds = false;
  /// Trees in the file (a plant group, a stand): each with its own trunk, on a square grid
  /// in the ground plane, TreeSpacing apart (0: twice the trunk length, so that no crown
  /// reaches another). Branch numbers run on through the trees (Trunk1, Trunk2, ...).
  int Trees = 1;
  double TreeSpacing = 0.0;
};

struct GroundTruthBranch
{
  std::string Name; ///< group name as written (Arbaro: "<group>/s<N>")
  int Level = 0;
  int Tree = 0;                   ///< which tree (0 .. Trees-1)
  int Parent = -1;                ///< index into GeneratedTree::Branches, -1 for a trunk
  glm::dvec3 AttachPoint{ 0.0 };  ///< on the parent's centre line
  std::vector<glm::dvec3> Joints; ///< root to tip, square centres as written
  std::vector<double> Widths;     ///< per joint (square side)
  /// Per joint: unit plane normal (the branch tangent) and unit frame side. The
  /// square's corners are Joint + Width/2 * (+-Side +-cross(Tangent, Side)).
  std::vector<glm::dvec3> Tangents;
  std::vector<glm::dvec3> Sides;
  double AttachParameter = 0.0; ///< 0..1 along the parent's arc length (0 for the trunk)
};

struct GeneratedTree
{
  std::vector<std::string> LevelNames;     ///< prefixes, root level first
  std::vector<GroundTruthBranch> Branches; ///< parents before children
  std::size_t NumLeaves = 0;
  std::vector<int> LeafBranch; ///< per leaf (in file order): the branch it sits on
  /// Per leaf, ground truth from the branch's joints: the segment it hangs from (joint k
  /// to k + 1 of its branch), and the closest point of the branch's centre line to the
  /// card (its attach point).
  std::vector<int> LeafSegment;
  std::vector<glm::dvec3> LeafAttachPoint;
};

/// The four corners of the leaf card written for branch `b` (a quad in the plane of the
/// tip's tangent and side, just beyond the tip).
std::array<glm::dvec3, 4> LeafCardCorners(const GroundTruthBranch& b);

/// Build the tree structure and ground truth (deterministic for a seed).
/// Level-L branches get ChildrenPerBranch[L] +-1 (at least 1) children each.
GeneratedTree GenerateTree(const TreeGeneratorOptions& options);

/// Squares (joints) of a level-`level` branch: SectionsPerBranch for the lowest
/// level, x1.5 per level towards the trunk, the trunk at least 12.
int SectionsForLevel(const TreeGeneratorOptions& options, int level);

/// Group name prefix of a level for the options' naming style and layout.
std::string LevelPrefix(const TreeGeneratorOptions& options, int level);

/// Expected number of branches (mean over seeds, whorl rounding included).
double ExpectedBranchCount(const TreeGeneratorOptions& options);

/// Default options whose ChildrenPerBranch makes about `targetBranches` branches:
/// the mean within ~1%, a single seed within ~15% (the +-1 jitter of the wide first
/// levels dominates, so those are made wider). A one-level tree is just the trunk.
TreeGeneratorOptions OptionsForBranchCount(std::size_t targetBranches, int levels);

/// The OBJ text WriteXfrogObj would write.
std::string XfrogObjText(const GeneratedTree& tree, const TreeGeneratorOptions& options);

/// Write it as an Xfrog OBJ. Returns bytes written.
std::size_t WriteXfrogObj(const GeneratedTree& tree,
  const TreeGeneratorOptions& options,
  std::ostream& out);

/// Convenience: generate and write to `path`; returns false on I/O error.
bool WriteXfrogObjFile(const GeneratedTree& tree,
  const TreeGeneratorOptions& options,
  const std::string& path,
  std::string& error);

} // namespace treeremodel
#endif
