// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkSkinWeighter
 * @brief   Bone weights of a wrapped tree, known from its construction (paper 3.2).
 *
 * Every vertex of vtkBranchWrapper's mesh already knows the bones it was built
 * around: 0.5 from each of the two bones meeting at its joint, 1.0 from the
 * single bone at a branch end; vertices shared at a junction carry the influences
 * of both branches. This filter accumulates them, keeps the four strongest and
 * normalises them to sum to 1.
 *
 * Output: the input mesh plus point data `BoneIds` (4 ints, -1 unused) and
 * `BoneWeights` (4 floats summing to 1), less the construction influences they replace
 * (`InfluenceBones`, `InfluenceWeights`; see KeepInfluences); optionally
 * `SelectedBoneWeight` (see SetSelectedBone). With the bone table that vtkBranchWrapper put in
 * field data, a saved .vtp holds everything the tessellation mapper needs.
 *
 * The per-face bone lists the tessellation blends (every bone reaching any of a face's
 * three vertices, with its weight at each vertex: cell data `FaceBoneOffset`,
 * `FaceBoneCount`, field data `FaceBones`, `FaceBoneWeights`) follow from the triangles
 * and the point weights, and the mapper, vtkTreeRefinement and vtkWindAnimator derive
 * them when a mesh does not store them (Filters/TreeFaceBones.h). They are about a third
 * of the mesh, so they are stored only with StoreFaceBones on.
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

  ///@{
  /**
   * Also store the per-face bone lists (cell data FaceBoneOffset and FaceBoneCount, field
   * data FaceBones and FaceBoneWeights) in the output, for tools outside this plugin that
   * read them from a saved .vtp. The plugin's own consumers derive them. Default: off.
   */
  vtkSetMacro(StoreFaceBones, bool);
  vtkGetMacro(StoreFaceBones, bool);
  vtkBooleanMacro(StoreFaceBones, bool);
  ///@}

  ///@{
  /**
   * Pass the wrapper's construction influences (point data InfluenceBones and
   * InfluenceWeights, 8 slots each: twice the size of BoneIds and BoneWeights) on to the
   * output. No consumer reads them after this filter. Default: off.
   */
  vtkSetMacro(KeepInfluences, bool);
  vtkGetMacro(KeepInfluences, bool);
  vtkBooleanMacro(KeepInfluences, bool);
  ///@}

  /// Vertices of the last output that had more than four influences (the four
  /// strongest were kept and renormalised).
  vtkIdType GetNumberOfTruncatedVertices() const { return this->NumberOfTruncatedVertices; }

protected:
  vtkSkinWeighter() = default;
  ~vtkSkinWeighter() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int SelectedBone = -1;
  bool StoreFaceBones = false;
  bool KeepInfluences = false;

private:
  vtkSkinWeighter(const vtkSkinWeighter&) = delete;
  void operator=(const vtkSkinWeighter&) = delete;

  vtkIdType NumberOfTruncatedVertices = 0;
};

#endif
