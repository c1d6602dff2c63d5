// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file XfrogTree.h
 * @brief Turns a parsed OBJ into Xfrog branches, levels and cross-sections (no VTK).
 *
 * Xfrog exports each branch as group `<LevelName><N>` holding one small square
 * plane per segmentation point (a quad or two triangles). Also accepted: the tube
 * form (the same rings joined into an open tube) and Arbaro-style files where one
 * group holds a whole level and each branch is one smoothing group (`s N`).
 */
#ifndef treeremodel_XfrogTree_h
#define treeremodel_XfrogTree_h

#include "ObjParser.h"

#include <glm/vec3.hpp>

#include <string>
#include <vector>

namespace treeremodel
{

/// One square plane (or ring) of a branch.
struct CrossSection
{
  glm::dvec3 Center{ 0.0 };
  double Width = 0.0;       ///< square: its side; round ring: its diameter
  glm::dvec3 Normal{ 0.0 }; ///< plane normal (unit, or zero when degenerate)
  /// Faces of this section (indices into ObjMesh): XfrogTree::SectionFaces
  /// [FaceBegin, FaceBegin + FaceCount). One flat array, not one per section.
  std::size_t FaceBegin = 0;
  std::size_t FaceCount = 0;
};

struct XfrogBranch
{
  std::string Name;      ///< e.g. "Branch12" (Arbaro: "stems_1/s7")
  std::string LevelName; ///< e.g. "Branch"
  long Number = 0;       ///< e.g. 12
  int Level = -1;        ///< index into XfrogTree::LevelNames, 0 = trunk level
  /// In file order, duplicates merged. Ordering root->tip is the skeleton's job.
  std::vector<CrossSection> Sections;
};

struct XfrogTree
{
  std::vector<std::string> LevelNames; ///< root level first
  bool LevelsInferred = false;         ///< true when the order was not given
  std::vector<XfrogBranch> Branches;   ///< sorted by (Level, Number)
  /// Faces of all sections, in branch then section order (see CrossSection).
  std::vector<std::int32_t> SectionFaces;
  std::vector<std::int32_t> LeafFaces; ///< faces of leaf/non-branch groups
  std::vector<std::int32_t> LeafId;    ///< per LeafFaces entry: connected leaf index
  /// Per LeafFaces entry: the branch with the section centre nearest to the leaf
  /// (probing its centroid and edge midpoints), or -1 without branches.
  std::vector<std::int32_t> LeafBranch;
  std::vector<std::string> Warnings; ///< non-fatal findings (degenerate sections...)
};

struct XfrogTreeOptions
{
  /// Level prefixes root first (e.g. {"Trunk","Branch","Twig"}); empty = infer.
  std::vector<std::string> LevelNames;
  /// Case-insensitive substrings marking non-branch groups.
  std::vector<std::string> LeafPatterns{ "leaf", "needle", "flower", "blossom", "frond" };
};

/// Split "Branch12" -> ("Branch", 12). Returns false if the name has no trailing
/// number or no prefix.
bool SplitBranchName(const std::string& name, std::string& prefix, long& number);

/// Width of a ring of points around its centre (see CrossSection::Width).
double RingWidth(const std::vector<glm::dvec3>& ring, const glm::dvec3& center);

/// Build the tree. `fileName` is only used in messages. Returns false with a
/// message naming the file (and group or line) on error.
bool BuildXfrogTree(const ObjMesh& mesh,
  const std::string& fileName,
  const XfrogTreeOptions& options,
  XfrogTree& tree,
  std::string& error);

} // namespace treeremodel
#endif
