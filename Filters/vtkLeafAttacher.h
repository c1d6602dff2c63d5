// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkLeafAttacher
 * @brief   Hangs the reader's leaves on the bones of the remodelled tree.
 *
 * Input port 0: the leaves, vtkXfrogReader's port 1 (polygons with cell `LeafId` and
 * `BranchId`, the reader's branch each sits on). Input port 1: the skinned mesh
 * (vtkSkinWeighter's or vtkTreeRemodeler's port 0), for its bone table. Input port 2
 * (optional): the skeleton (vtkSkeletonExtractor's output, vtkTreeRemodeler's port 1),
 * whose `BranchSourceId` maps the reader's branch ids onto the skeleton's branches;
 * without it every leaf goes to the nearest bone, with a warning.
 *
 * Each leaf hangs from the closest point of its branch's bones (the nearest bone of the
 * tree where the branch is unknown, with a warning), rigidly, or blended 0.5 / 0.5
 * across a joint its stalk sits on (treeremodel::AttachLeaves, Core/LeafAttachment.h).
 *
 * Output: the leaf polygons with
 * - point `BoneIds` (int x4, -1 unused), `BoneWeights` (float x4, sum 1), as the mesh's,
 *   point `Normals` (the leaf's normal), so vtkSkinDeformer poses them, and point
 *   `TextureCoordinates` (active; per leaf, v from the stalk to the far end, u across);
 * - cell `LeafId` (kept), `BranchId` (now the skeleton's branch, -1 none),
 *   `SourceBranchId` (the reader's), `LeafBone` (the bone it hangs from),
 *   `LeafAttachPoint` (double x3), `LeafSize` (double: the largest distance between two
 *   of its vertices), `LeafNormal` (double x3, unit), `LeafAcross` (double x3, unit, in
 *   its plane across its length: vtkLeafFlutter's axis), `TreeId` (the bone's tree);
 * - the mesh's bone and branch tables (every field array whose name starts with `Bone`
 *   or `Branch`, and `LevelNames`), so vtkWindAnimator and vtkSkinDeformer pose the
 *   leaves with the bark's poses.
 *
 * @warning A mesh without a bone table (`BoneStart`, `BoneEnd`, `BoneBranch`,
 * `BoneParent`) or leaves that are not polygons with `LeafId` are refused: RequestData
 * returns 0 with an error, and the output is empty. Empty leaves give an empty output.
 *
 * @sa vtkTreeRemodeler vtkXfrogReader vtkSkinDeformer vtkWindAnimator
 */
#ifndef vtkLeafAttacher_h
#define vtkLeafAttacher_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class TREEREMODELFILTERS_EXPORT vtkLeafAttacher : public vtkPolyDataAlgorithm
{
public:
  static vtkLeafAttacher* New();
  vtkTypeMacro(vtkLeafAttacher, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The skinned mesh (input port 1).
  void SetMeshConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }
  void SetMeshData(vtkDataObject* mesh) { this->SetInputData(1, mesh); }
  /// The skeleton (input port 2, optional).
  void SetSkeletonConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(2, output); }
  void SetSkeletonData(vtkDataObject* skeleton) { this->SetInputData(2, skeleton); }

  /// Leaves of the last execution attached to the nearest bone, their branch unknown.
  vtkGetMacro(NumberOfUnknownBranchLeaves, int);

  /// Leaves (distinct `LeafId`s) of the last execution.
  vtkGetMacro(NumberOfLeaves, int);

protected:
  vtkLeafAttacher();
  ~vtkLeafAttacher() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkLeafAttacher(const vtkLeafAttacher&) = delete;
  void operator=(const vtkLeafAttacher&) = delete;

  int NumberOfUnknownBranchLeaves = 0;
  int NumberOfLeaves = 0;
};

#endif
