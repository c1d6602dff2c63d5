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

#include <cstdint>

#include <string>
#include <vector>

namespace treeremodel
{
class WorkControl;

/// One square plane (or ring) of a branch.
struct CrossSection
{
  glm::dvec3 Center{ 0.0 };
  double Width = 0.0;       ///< square: its side; round ring: its diameter
  glm::dvec3 Normal{ 0.0 }; ///< plane normal (unit, or zero when degenerate)
  /// Faces of this section (indices into ObjMesh): XfrogTree::SectionFaces
  /// [FaceBegin, FaceBegin + FaceCount). One flat array, not one per section.
  /// 32-bit like every face index here (a smaller table: less memory to touch).
  std::uint32_t FaceBegin = 0;
  std::uint32_t FaceCount = 0;
};

/// A branch's cross-sections: a read-only view into XfrogTree::SectionStorage
/// (a few flat arrays for the whole tree, not one allocation per branch).
class SectionList
{
public:
  SectionList() = default;
  SectionList(const CrossSection* first, std::size_t count)
    : First(first)
    , Count(count)
  {
  }
  std::size_t size() const { return this->Count; }
  bool empty() const { return this->Count == 0; }
  const CrossSection* begin() const { return this->First; }
  const CrossSection* end() const { return this->First + this->Count; }
  const CrossSection& operator[](std::size_t i) const { return this->First[i]; }
  const CrossSection& front() const { return this->First[0]; }
  const CrossSection& back() const { return this->First[this->Count - 1]; }

private:
  const CrossSection* First = nullptr;
  std::size_t Count = 0;
};

struct XfrogBranch
{
  std::string Name;      ///< e.g. "Branch12" (Arbaro: "stems_1/s7")
  std::string LevelName; ///< e.g. "Branch"
  long Number = 0;       ///< e.g. 12
  int Level = -1;        ///< index into XfrogTree::LevelNames, 0 = trunk level
  /// Index into XfrogTree::Branches of the piece this one hangs from, where the pieces'
  /// geometry gave the levels (no branch groups); -1 for a trunk, and where group names
  /// gave the levels (the skeleton then finds the parent).
  int Parent = -1;
  /// In file order, duplicates merged. Ordering root->tip is the skeleton's job.
  SectionList Sections;
};

struct XfrogTree
{
  // Move-only: the branches' SectionList views point into SectionStorage's
  // buffers, which a move keeps and a copy would not.
  XfrogTree() = default;
  XfrogTree(XfrogTree&&) = default;
  XfrogTree& operator=(XfrogTree&&) = default;
  XfrogTree(const XfrogTree&) = delete;
  XfrogTree& operator=(const XfrogTree&) = delete;

  std::vector<std::string> LevelNames; ///< root level first
  bool LevelsInferred = false;         ///< true when the order was not given
  std::vector<XfrogBranch> Branches;   ///< sorted by (Level, Number)
  /// Backs the XfrogBranch::Sections views: one array per builder thread, each
  /// holding its branches' sections back to back: a few big blocks instead of
  /// one small allocation per branch.
  std::vector<LargeVector<CrossSection>> SectionStorage;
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
  std::vector<std::string> LeafPatterns{ "leaf",
    "leaves",
    "needle",
    "flower",
    "blossom",
    "frond",
    "foliage" }; // Blender names its leaf object "leaves"
  /// Optional progress and abort (Core/ParallelFor.h); aborted: BuildXfrogTree fails with
  /// "<file>: aborted". Default none.
  WorkControl* Control = nullptr;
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

struct SkeletonBranchInput; // Skeleton.h

/// The skeleton's input of each branch (BuildSkeleton, Skeleton.h), in branch order: name,
/// level, the reader's parent, section centres as joints, their widths and the first
/// section's normal.
std::vector<SkeletonBranchInput> SkeletonInputs(const XfrogTree& tree);

} // namespace treeremodel
#endif
