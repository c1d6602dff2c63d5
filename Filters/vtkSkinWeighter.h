// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkSkinWeighter
 * @brief   Bone weights of a wrapped tree, known from its construction (paper 3.2).
 *
 * Every vertex of vtkBranchWrapper's mesh already knows the bones it was built
 * around: 0.5 from each of the two bones meeting at its joint, 1.0 from the
 * single bone at a branch end; vertices shared at a junction carry the influences
 * of both branches. This filter accumulates them, keeps the four strongest,
 * normalises them to sum to 1, and lists per face every bone that reaches any of
 * its three vertices with its weight at each vertex (0 where it does not reach).
 *
 * Output: the input mesh plus point data `BoneIds` (4 ints, -1 unused) and
 * `BoneWeights` (4 floats summing to 1); cell data `FaceBoneOffset` and
 * `FaceBoneCount`; field data `FaceBones` (bone id per entry) and
 * `FaceBoneWeights` (3 floats per entry: the weight at the face's vertices 0, 1, 2).
 * Optionally `SelectedBoneWeight` (see SetSelectedBone).
 * Face f's entries are [FaceBoneOffset[f], FaceBoneOffset[f] + FaceBoneCount[f]).
 * With the bone table that vtkBranchWrapper put in field data, a saved .vtp holds
 * everything the tessellation mapper needs.
 *
 * @sa vtkBranchWrapper
 */
#ifndef vtkSkinWeighter_h
#define vtkSkinWeighter_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class TREEREMODELFILTERS_EXPORT vtkSkinWeighter : public vtkPolyDataAlgorithm
{
public:
  static vtkSkinWeighter* New();
  vtkTypeMacro(vtkSkinWeighter, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Also output point data `SelectedBoneWeight`: the weight of this bone at every
   * vertex (0 where it does not reach), to colour the mesh by one bone's influence
   * (paper, Figure 3b). A bone the tree does not have (vtkBranchWrapper's bone table,
   * else the bones the influences name) is an error: no output. Default: -1 (no such
   * array).
   */
  vtkSetClampMacro(SelectedBone, int, -1, VTK_INT_MAX);
  vtkGetMacro(SelectedBone, int);
  ///@}

  /// Vertices of the last output that had more than four influences (the four
  /// strongest were kept and renormalised).
  vtkIdType GetNumberOfTruncatedVertices() const { return this->NumberOfTruncatedVertices; }

protected:
  vtkSkinWeighter() = default;
  ~vtkSkinWeighter() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int SelectedBone = -1;

private:
  vtkSkinWeighter(const vtkSkinWeighter&) = delete;
  void operator=(const vtkSkinWeighter&) = delete;

  vtkIdType NumberOfTruncatedVertices = 0;
};

#endif
