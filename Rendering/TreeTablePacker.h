// SPDX-License-Identifier: BSD-3-Clause
// The CPU side of vtkTreeTessellationMapper's buffer textures: packs a remodelled tree
// (vtkSkinWeighter's output) into the face, face-bone, bone, level and pose tables of
// Core/TreeTableLayout.h. No GL: the mapper uploads what this returns (private to the module).
#ifndef TreeRemodel_TreeTablePacker_h
#define TreeRemodel_TreeTablePacker_h

#include "TreeArrayNames.h"
#include "TreeRemodelRenderingModule.h" // for export macro

#include "vtkType.h" // for vtkIdType

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

class vtkDataArray;
class vtkPolyData;

namespace treeremodel
{
/// The cell and field arrays the face and bone tables are built from, besides the per-face
/// bone lists (Filters/TreeFaceBones.h: stored, or derived from the points' BoneIds and
/// BoneWeights; TreeFaceBoneArrays names both).
constexpr const char* TreeTableCellArrays[] = { arrays::FaceArea, arrays::Level };
constexpr const char* TreeTableFieldArrays[] = { arrays::BoneStart,
  arrays::BoneEnd,
  arrays::BoneArcLength,
  arrays::BoneLevel,
  arrays::BoneBranchLength,
  arrays::BoneBranchRootWidth };
constexpr const char* TreeFaceBoneCellArrays[] = { arrays::FaceBoneOffset, arrays::FaceBoneCount };
constexpr const char* TreeFaceBoneFieldArrays[] = { arrays::FaceBones, arrays::FaceBoneWeights };
constexpr const char* TreeFaceBonePointArrays[] = { arrays::BoneIds, arrays::BoneWeights };

/// Whether `poly` carries every array above and the per-face bone lists or the point bones
/// they are derived from (else it is a plain mesh).
TREEREMODELRENDERING_EXPORT bool HasTreeTableArrays(vtkPolyData* poly);

/// Consecutive faces of one level (a branch's), with a sphere around their centroids in
/// model coordinates: a run whose every face is culled need not be drawn.
struct PatchRun
{
  std::size_t First = 0, Count = 0;
  int Level = 0;
  double Centre[3] = { 0.0, 0.0, 0.0 };
  double Radius = 0.0;
};

/// The face, face-bone and bone tables, in the layout of TreeTableLayout.h.
struct TreeTableTexels
{
  std::vector<float> Faces;
  std::vector<float> FaceBones;
  std::vector<float> Bones;
};

/// What drawing needs of the packed tables once they are uploaded.
struct TreeTableSummary
{
  std::vector<PatchRun> Runs;
  double MaxFaceArea = 1.0;
  double InputDiagonal = 1.0; ///< of the input's bounds; 1 where they are empty
  /// Power of two that the tables and the shaders multiply model coordinates by, so
  /// that the tree is about unit size on the GPU.
  double ModelScale = 1.0;
  int NumberOfLevels = 1;
  int NumberOfBones = 0;
};

/// Packs the face, face-bone and bone tables of `poly`, and cuts its faces into runs of
/// at most `maxRunLength`. Returns false with the reason where the input cannot be
/// tessellated (not triangles, missing or inconsistent arrays, out-of-range bone lists).
TREEREMODELRENDERING_EXPORT bool PackTreeTables(vtkPolyData* poly,
  std::size_t maxRunLength,
  TreeTableSummary& summary,
  TreeTableTexels& texels,
  std::string& why);

/// The level table: per level its cull distance (`cullDistances[l]`, model units; 0:
/// never) and weight, lengths times `modelScale`.
TREEREMODELRENDERING_EXPORT std::vector<float> PackLevelTable(
  const std::vector<double>& cullDistances,
  const std::vector<double>& weights,
  double modelScale);

/// `treeInstances` (vtkTreeForestMapper): one record per drawn instance of a source tree:
/// rows 0-2 of its TreePlacement (model units) and where its bone poses start in the pose
/// table (in bones). The shaders read it only where TREE_INSTANCED is defined.
namespace instance
{
constexpr int Rows = 0;      ///< 12: row i is floats 4i..4i+3, translation at 4i+3
constexpr int PoseBase = 12; ///< first bone of the instance's poses
constexpr int Floats = 16;
}

/// The instance layout as GLSL #defines (TREE_INSTANCE_TEXELS, _ROWS, _POSE_BASE).
TREEREMODELRENDERING_EXPORT std::string InstanceLayoutGLSLDefines();

/// `leafInstances` (vtkTreeForestMapper's leaves): one record per drawn instance of a leaf
/// geometry. The leaf shader reads it only where TREE_LEAF_INSTANCED is defined.
namespace leafinstance
{
constexpr int Rows = 0;          ///< 12: rows 0-2 of the placement, row i floats 4i..4i+3
constexpr int Eye = 12;          ///< 3: the eye in the source tree's coordinates
constexpr int ToWorld = 15;      ///< the largest stretch of actor matrix x placement
constexpr int PoseBase = 16;     ///< first bone of the instance's poses (0: the rest pose)
constexpr int FlutterPhase = 17; ///< added to the flutter's turn, radians
constexpr int Floats = 20;
}

/// The leaf instance layout as GLSL #defines (TREE_LEAF_INSTANCE_TEXELS, _ROWS and _EYE as
/// texels, and _TEXEL/_COMPONENT pairs for TO_WORLD, POSE_BASE and FLUTTER_PHASE).
TREEREMODELRENDERING_EXPORT std::string LeafInstanceLayoutGLSLDefines();

/// The pose table of `numberOfBones` poses (12 or 16 components each, already
/// validated), translations times `modelScale`.
TREEREMODELRENDERING_EXPORT std::vector<float> PackPoseTable(vtkDataArray* poses,
  int numberOfBones,
  double modelScale);
/// The same into `texels` (resized; an animated mapper keeps one buffer between frames),
/// for poses not yet validated: false if a value is not finite.
TREEREMODELRENDERING_EXPORT bool PackPoseTable(vtkDataArray* poses,
  int numberOfBones,
  double modelScale,
  std::vector<float>& texels);
/// Repacks only the rows of `bones` (ids in range) into `texels`, a pose table packed
/// before from an array of the same shape: false if one of their values is not finite.
TREEREMODELRENDERING_EXPORT bool PackPoseRows(vtkDataArray* poses,
  const std::vector<int>& bones,
  double modelScale,
  std::vector<float>& texels);

/// The bone ids 0, 1, ..., N - 1 as a range (for code that takes a list of bones).
struct AllBones
{
  struct Iterator
  {
    vtkIdType B;
    vtkIdType operator*() const { return this->B; }
    Iterator& operator++()
    {
      ++this->B;
      return *this;
    }
    bool operator!=(const Iterator& o) const { return this->B != o.B; }
  };
  vtkIdType N;
  Iterator begin() const { return { 0 }; }
  Iterator end() const { return { this->N }; }
};

/// vtkWindAnimator::POSED_BONES of `poses` (its `count` ids), if it lists ascending ids
/// below `bones`; else nullptr and a count of 0 (every bone is posed).
TREEREMODELRENDERING_EXPORT const int* PosedBonesOf(vtkDataArray* poses,
  vtkIdType bones,
  int& count);

/// Whether `kept` is the list of `count` ids at `ids` (not null).
TREEREMODELRENDERING_EXPORT bool SameBones(const std::vector<int>& kept, const int* ids, int count);

/// The float ranges (first, count) of a pose table that cover the rows of the `count`
/// ascending bone ids at `ids`: runs of bones, each gap of up to 16 bones sent with its run
/// (fewer calls). `bonesCovered` is how many bones the ranges hold.
TREEREMODELRENDERING_EXPORT std::vector<std::pair<std::size_t, std::size_t>> PoseRowRanges(
  const int* ids,
  int count,
  vtkIdType& bonesCovered);
} // namespace treeremodel
#endif
