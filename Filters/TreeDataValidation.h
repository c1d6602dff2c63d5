// SPDX-License-Identifier: BSD-3-Clause
// The input check of the remodelled-tree contract (vtkSkinWeighter's output, the arrays of
// docs/design.md). A .vtp read back is hostile input: every consumer (vtkTreeRefinement,
// vtkSkinDeformer, vtkWindAnimator, vtkTreeTessellationMapper) runs this check on the parts
// it reads before it follows any index, so a bad file fails with a message naming the array
// and the first bad tuple instead of corrupting memory. A private header of the module; the
// functions are exported for TreeRemodel::Rendering.
#ifndef TreeRemodel_TreeDataValidation_h
#define TreeRemodel_TreeDataValidation_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkType.h"                  // for vtkIdType

#include <climits> // for INT_MIN, INT_MAX
#include <iosfwd>
#include <string>

class vtkDataArray;
class vtkPolyData;

namespace treeremodel
{
/// What ValidateRemodelledTree checks; each caller names the parts it reads (combine
/// with |). A part that needs the number of bones also checks TreeBoneEnds.
enum RemodelledTreePart : unsigned
{
  /// Point coordinates are finite.
  TreePoints = 1u << 0,
  /// Every cell array (verts, lines, polys, strips) has well-formed offsets, and its point
  /// ids lie in [0, points).
  TreeCells = 1u << 1,
  /// TreeCells, and the cells are triangles only (polys of 3 points, nothing else).
  TreeTriangles = 1u << 2,
  /// Every point-data (cell-data) array holds one tuple per point (cell).
  TreeAttributeSizes = 1u << 3,
  /// Cell FaceArea (finite, not negative), Level (one value per cell) and the per-face bone
  /// lists: where stored, FaceBoneOffset, FaceBoneCount (one value per cell) and field
  /// FaceBones (bone ids), FaceBoneWeights (3 finite weights per entry), every face's entry
  /// range inside FaceBones; where not, TreePointBones, which they are derived from
  /// (TreeFaceBones.h).
  TreeFaceBones = 1u << 4,
  /// Point BoneIds (ids in [-1, bones)) and BoneWeights (finite), 4 components each.
  TreePointBones = 1u << 5,
  /// The active texture coordinates and TextureCoordinates, where present: one finite
  /// tuple of at least 2 components per point, within +-MaxTextureCoordinate.
  TreeTextureCoordinates = 1u << 6,
  /// The active point normals, where present: one finite 3-component tuple per point.
  TreeNormals = 1u << 7,
  /// Field BoneStart and BoneEnd (3 finite components); BoneStart's tuples are the bones.
  TreeBoneEnds = 1u << 8,
  /// TreeBoneEnds and BoneArcLength (2), BoneLevel, BoneBranchLength, BoneBranchRootWidth:
  /// the bone table the refinement and the mapper read.
  TreeBoneShape = 1u << 9,
  /// TreeBoneEnds and BoneParent (ids in [-1, bones), no cycle), BoneLevel, BoneBranch,
  /// BoneBranchLength, BoneBranchRootWidth: what BoneTableFromFieldData reads.
  TreeBoneHierarchy = 1u << 10,
  /// Field BonePose, where present (ValidateBonePoses).
  TreeBonePose = 1u << 11,
  /// Leaves (vtkLeafAttacher's output), where their arrays are present: cell LeafId (one
  /// integer within int per cell), LeafAttachPoint and LeafAcross (3 finite components).
  TreeLeaves = 1u << 12,
  /// Cell LeafBone, where present: one bone id in [0, bones) per cell.
  TreeLeafBones = 1u << 13,
};

/// Levels (face Level, BoneLevel) run from 0 to this: consumers size per-level tables.
/// Everything a remodelled tree holds (what `tree-remodel render` checks in a saved .vtp).
constexpr unsigned AllTreeParts = TreePoints | TreeCells | TreeTriangles | TreeAttributeSizes |
  TreeFaceBones | TreePointBones | TreeTextureCoordinates | TreeNormals | TreeBoneEnds |
  TreeBoneShape | TreeBoneHierarchy | TreeBonePose | TreeLeaves | TreeLeafBones;

constexpr int MaxTreeLevel = 65535;

/// Texture coordinates lie within +-this (the wrapper's are 0..1 around, length over root
/// width along): the displacement map is sampled at them times its size in int texels.
constexpr double MaxTextureCoordinate = 1048576.0;

/// Bones one face may list: four for each of its three corners (vtkSkinWeighter).
constexpr int MaxBonesPerFace = 12;

/// A value read from an array of any type (GetComponent) as an index in [0, end): the
/// index, or -1 where it is none (NaN, infinite, negative, fractional, at or past `end`),
/// with no undefined cast. Code that reads an id that no check above covers converts it
/// with this.
inline vtkIdType IndexFromValue(double value, vtkIdType end)
{
  // NaN fails the first comparison; below 2^63 the cast is defined
  return value >= 0.0 && value < static_cast<double>(end) &&
      value == static_cast<double>(static_cast<vtkIdType>(value))
    ? static_cast<vtkIdType>(value)
    : -1;
}

/// A value read from an array of any type as an int: false (and `out` as it was) where it is
/// no integer within int (NaN, infinite, fractional or beyond), which a cast would make
/// undefined.
inline bool IntFromValue(double value, int& out)
{
  if (!(value >= static_cast<double>(INT_MIN) && value <= static_cast<double>(INT_MAX)) ||
    value != static_cast<double>(static_cast<int>(value)))
  {
    return false;
  }
  out = static_cast<int>(value);
  return true;
}

/// Checks the `parts` of `mesh` that its caller reads. Returns false with `error` naming
/// the array and its first bad tuple, e.g. "triangle 17 refers to point 1000000 (the mesh
/// has 5064 points)"; true leaves `error` as it is.
TREEREMODELFILTERS_EXPORT bool ValidateRemodelledTree(vtkPolyData* mesh,
  unsigned parts,
  std::string& error);

/// Checks a bone pose array (BonePose, or one given to the mapper): one tuple of 12 or 16
/// components per bone, the 12 that are read finite.
TREEREMODELFILTERS_EXPORT bool ValidateBonePoses(vtkDataArray* poses,
  vtkIdType numberOfBones,
  std::string& error);

/// VTK 9.1's vtkXMLPolyDataReader dereferences attributes it never checks: a data array
/// without `type` or `format`, or an `InformationKey` with fewer `Value`s than its `length`,
/// crash it (found by fuzz_vtp_xml; Testing/Fuzz/vtk-xml-reader-crashes). Run this on a
/// `.vtp` before the reader sees it: it parses the XML (VTK's own parser, which stops at the
/// appended data) and refuses those forms, naming the file and the element.
/// The arrays' data are read too, a word or a string count each: a String array must hold
/// one string per value (more are written past the array's end), an unknown type or a
/// component count below 1, two arrays
/// of one name in one holder, and an array whose data does not reach the size its piece,
/// NumberOfTuples or last offset claims (the reader allocates that first: std::bad_alloc)
/// are refused.
TREEREMODELFILTERS_EXPORT bool CheckVtpStructure(const std::string& file, std::string& error);
/// The same on a stream already open (the fuzzer's bytes); `file` names it in the error.
TREEREMODELFILTERS_EXPORT bool CheckVtpStructure(std::istream& stream,
  const std::string& file,
  std::string& error);
} // namespace treeremodel
#endif
