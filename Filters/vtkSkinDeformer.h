// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkSkinDeformer
 * @brief   Poses a skinned tree mesh on the CPU (linear blend skinning).
 *
 * Input: vtkSkinWeighter's output (point `BoneIds` and `BoneWeights`, 4 each) with
 * field data `BonePose` (vtkWindAnimator's, or the user's own: one 12- or
 * 16-component rest-to-posed transform per bone).
 *
 * Output: the same mesh and arrays with every point moved to
 * sum_i w_i P_i(p) / sum_i w_i, point normals (if any) turned alike, and the bone
 * table's `BoneStart` and `BoneEnd` posed; `BonePose` is removed, as the output is
 * already posed. Connectivity is untouched: every vertex shared by a junction stays
 * shared, so the posed mesh is as closed as the rest mesh. Use it to export a posed
 * tree, or to draw one where the tessellation mapper is not used; the mapper skins
 * on the GPU itself (give it the rest mesh with `BonePose`, not this output).
 * Without `BonePose` the input passes through unchanged.
 *
 * @sa vtkWindAnimator vtkSkinWeighter vtkTreeTessellationMapper
 */
#ifndef vtkSkinDeformer_h
#define vtkSkinDeformer_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class TREEREMODELFILTERS_EXPORT vtkSkinDeformer : public vtkPolyDataAlgorithm
{
public:
  static vtkSkinDeformer* New();
  vtkTypeMacro(vtkSkinDeformer, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

protected:
  vtkSkinDeformer() = default;
  ~vtkSkinDeformer() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkSkinDeformer(const vtkSkinDeformer&) = delete;
  void operator=(const vtkSkinDeformer&) = delete;
};

#endif
