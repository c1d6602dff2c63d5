// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeLeafMapper
 * @brief   Draws the leaves of a remodelled tree, skinned on the GPU by the bark's poses.
 *
 * Input: vtkLeafAttacher's output (vtkTreeRemodeler's port 2), optionally through
 * vtkWindAnimator, which adds field `BonePose`: point `BoneIds`/`BoneWeights` (4 each) and
 * the bone table. The vertex stage moves each point and its normal by linear blend
 * skinning with the poses (uploaded to a buffer texture, 3 texels per bone, when the array
 * or its MTime changes), as vtkSkinDeformer does on the CPU; everything else (lighting,
 * texture, colour, the actor's property and shader replacements) is
 * vtkOpenGLPolyDataMapper's. Without `BonePose`, or with poses or point bones that do
 * not fit the bone table, the rest pose is drawn (a warning once per input change).
 *
 * Coordinate shift and scale is off: the poses act on model coordinates.
 *
 * @sa vtkLeafAttacher vtkWindAnimator vtkSkinDeformer vtkTreeTessellationMapper
 */
#ifndef vtkTreeLeafMapper_h
#define vtkTreeLeafMapper_h

#include "TreeRemodelRenderingModule.h" // for export macro
#include "vtkOpenGLPolyDataMapper.h"
#include "vtkSmartPointer.h" // for vtkSmartPointer

class vtkOpenGLBufferObject;
class vtkTextureObject;

class TREEREMODELRENDERING_EXPORT vtkTreeLeafMapper : public vtkOpenGLPolyDataMapper
{
public:
  static vtkTreeLeafMapper* New();
  vtkTypeMacro(vtkTreeLeafMapper, vtkOpenGLPolyDataMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Whether the last draw was skinned with the input's BonePose (false before any draw).
  bool GetLastDrawPosed() const { return this->LastDrawPosed; }

  void ReleaseGraphicsResources(vtkWindow* window) override;

protected:
  vtkTreeLeafMapper();
  ~vtkTreeLeafMapper() override;

  void RenderPieceStart(vtkRenderer* ren, vtkActor* act) override;
  void RenderPieceFinish(vtkRenderer* ren, vtkActor* act) override;
  void ReplaceShaderValues(std::map<vtkShader::Type, vtkShader*> shaders,
    vtkRenderer* ren,
    vtkActor* act) override;
  void SetMapperShaderParameters(vtkOpenGLHelper& cellBO, vtkRenderer* ren, vtkActor* act) override;

private:
  vtkTreeLeafMapper(const vtkTreeLeafMapper&) = delete;
  void operator=(const vtkTreeLeafMapper&) = delete;

  void UpdatePoses(vtkRenderer* ren);

  vtkSmartPointer<vtkOpenGLBufferObject> PoseBuffer;
  vtkSmartPointer<vtkTextureObject> PoseTexture;
  vtkDataArray* PoseArray = nullptr; // identity only: never dereferenced unless current
  vtkMTimeType PoseArrayMTime = 0;
  vtkMTimeType InputMTime = 0;
  bool Posed = false;
  bool LastDrawPosed = false;
  bool Warned = false;
};

#endif
