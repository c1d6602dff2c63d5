// SPDX-License-Identifier: BSD-3-Clause
// The per-face bone lists of a remodelled tree: for each triangle, every bone that reaches any
// of its three corners, with that bone's weight at each corner (docs/design.md, vtkSkinWeighter).
// They are a function of the triangles and the vertices' BoneIds/BoneWeights, and at 10^5
// branches they are about a third of the mesh (326 MiB), so vtkSkinWeighter stores them only on
// request; whoever reads them (the tessellation mapper's tables, vtkTreeRefinement,
// vtkWindAnimator) asks FaceBonesOf, which returns the stored arrays of a mesh that has them and
// derives them for one that does not. A private header of the module; the functions are exported
// for TreeRemodel::Rendering.
#ifndef TreeRemodel_TreeFaceBones_h
#define TreeRemodel_TreeFaceBones_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkSmartPointer.h"          // for vtkSmartPointer
#include "vtkType.h"                  // for vtkIdType

#include <cstdint>
#include <vector>

class vtkCellArray;
class vtkDataArray;
class vtkPolyData;

namespace treeremodel
{
/// The four arrays, named as vtkSkinWeighter stores them: per face `FaceBoneOffset` and
/// `FaceBoneCount` (face f's entries are [offset, offset + count)), per entry `FaceBones` (a
/// bone id) and `FaceBoneWeights` (3 components: the weight at corners 0, 1, 2).
struct FaceBoneArrays
{
  vtkSmartPointer<vtkDataArray> Offset;
  vtkSmartPointer<vtkDataArray> Count;
  vtkSmartPointer<vtkDataArray> Bones;
  vtkSmartPointer<vtkDataArray> Weights;
  /// Whether all four are there.
  explicit operator bool() const
  {
    return this->Offset && this->Count && this->Bones && this->Weights;
  }
};

/// Whether `mesh` is a remodelled tree mesh, vtkSkinWeighter's output or one saved from it: it
/// has the wrapper's cell FaceArea and the weighter's point BoneIds (validate the rest).
TREEREMODELFILTERS_EXPORT bool IsRemodelledMesh(vtkPolyData* mesh);

/// Whether `mesh` stores the lists (cell FaceBoneOffset or field FaceBones: a mesh weighed with
/// StoreFaceBones on, or written before the weighter stopped storing them).
TREEREMODELFILTERS_EXPORT bool HasStoredFaceBones(vtkPolyData* mesh);

/// The lists derived from `mesh`'s triangles and point BoneIds / BoneWeights (4 components, one
/// tuple per point; other array types than int / float are converted). Empty when the cells are
/// not triangles only, a triangle names a missing point, or the point arrays are missing or
/// misshapen. Bone ids are copied as they are (-1 slots skipped): the caller's validation
/// (TreePointBones) keeps them in range. `threads` as Core/ParallelFor.h (0: the default).
TREEREMODELFILTERS_EXPORT FaceBoneArrays DeriveFaceBones(vtkPolyData* mesh, int threads = 0);

/// The stored lists where `mesh` has them (whatever they hold: validate them with
/// TreeFaceBones), else DeriveFaceBones.
TREEREMODELFILTERS_EXPORT FaceBoneArrays FaceBonesOf(vtkPolyData* mesh);

/// Adds the lists to `mesh`: Offset and Count to the cell data, Bones and Weights to the field
/// data.
TREEREMODELFILTERS_EXPORT void AddFaceBones(vtkPolyData* mesh, const FaceBoneArrays& lists);

/// A point array of `components` per tuple and `numberOfPoints` tuples as flat int32 bone ids:
/// the array's own values when it is a vtkIntArray, else converted into `copy`, where a value
/// that is not an integer within int (NaN, fractional, negative, too large) becomes -1, no bone.
/// Null when the array is missing or of another shape.
TREEREMODELFILTERS_EXPORT const std::int32_t* FlatPointIds(vtkDataArray* array,
  vtkIdType numberOfPoints,
  int components,
  std::vector<std::int32_t>& copy);

/// The same for weights, as float: a vtkFloatArray's own values, else converted into `copy`.
TREEREMODELFILTERS_EXPORT const float* FlatPointWeights(vtkDataArray* array,
  vtkIdType numberOfPoints,
  int components,
  std::vector<float>& copy);

/// Triangles as a flat id array: the connectivity itself when it is 32-bit, else converted into
/// `copy`. Null when a cell is not a triangle (the offsets are not 0, 3, 6, ...). Point ids
/// are not checked.
TREEREMODELFILTERS_EXPORT const std::int32_t* FlatTriangles(vtkCellArray* polys,
  vtkIdType numberOfTriangles,
  std::vector<std::int32_t>& copy);

/// The first of `numberOfTriangles` flat triangles (FlatTriangles) with a point id outside
/// [0, numberOfPoints), or -1 when every id names a point.
TREEREMODELFILTERS_EXPORT vtkIdType FirstTriangleWithMissingPoint(const std::int32_t* triangles,
  vtkIdType numberOfTriangles,
  vtkIdType numberOfPoints);
} // namespace treeremodel

#endif
