// SPDX-License-Identifier: BSD-3-Clause
/**
 * The GL resources of vtkTreeTessellationMapper and their uploads: the face, face-bone and
 * bone tables, the level table, the displacement map and the bone poses (buffer textures
 * but the map, a 2D texture), each sent again only when what it is built from changes
 * (the MTimes and identities it keeps). The tables are packed by TreeTablePacker.h (layout:
 * Core/TreeTableLayout.h), the poses by TreePoseUpload.h; the mapper keeps the pipeline
 * glue, the shaders and the draw. Private to the module.
 *
 * VTK 9.1 internals it relies on (re-check them on a VTK upgrade): vtkTextureObject's
 * CreateTextureBuffer over a vtkOpenGLBufferObject of type TextureBuffer (through
 * TreeBufferTexture.h), that binding such a buffer binds GL_TEXTURE_BUFFER (the partial pose
 * upload writes through it), and Activate/GetTextureUnit handing out the units the shaders'
 * samplers are set to.
 */
#ifndef TreeRemodel_TreeGPUTables_h
#define TreeRemodel_TreeGPUTables_h

#include "vtkSmartPointer.h"
#include "vtkTimeStamp.h"
#include "vtkType.h"

#include "RefinementParameters.h" // for treeremodel::refine::Parameters
#include "TreePoseUpload.h"

#include <array> // for the table textures
#include <cstddef>

class vtkDataArray;
class vtkImageData;
class vtkObject;
class vtkOpenGLBufferObject;
class vtkOpenGLRenderWindow;
class vtkPolyData;
class vtkShaderProgram;
class vtkTextureObject;
class vtkWindow;

namespace treeremodel
{
struct TreeTableSummary;

class TreeGPUTables
{
public:
  /// `owner` (the mapper) reports the warnings.
  explicit TreeGPUTables(vtkObject* owner)
    : Owner(owner)
  {
  }

  /// The newest MTime of what the face and bone tables are built from. Not the polydata's
  /// own: vtkWindAnimator shallow-copies the same arrays into a new output every frame, and
  /// only the poses should go to the GPU again then.
  static vtkMTimeType TreeDataMTime(vtkPolyData* poly);

  /**
   * Packs and uploads the face, face-bone and bone tables of `poly` (patch runs of at most
   * `patchBatch` faces) into `tables`' summary, once per change of what they are built
   * from. False, with a warning once, where `poly` cannot be tessellated (its tables do
   * not pack, or exceed GL_MAX_TEXTURE_BUFFER_SIZE); then nothing is drawn from them.
   */
  bool UpdateTreeData(vtkOpenGLRenderWindow* renWin,
    vtkPolyData* poly,
    std::size_t patchBatch,
    TreeTableSummary& tables);
  /// Whether the tables on the GPU are valid and those of `poly` as it is now.
  bool IsCurrent(vtkPolyData* poly) const;
  /// When the tables were last packed (or found not to pack).
  vtkMTimeType GetTreeDataTime() const { return this->TreeDataTime.GetMTime(); }
  /// How many times the face, face-bone and bone tables were uploaded.
  vtkIdType GetNumberOfTableUploads() const { return this->TableUploads; }

  /// The level table (cull distance and weight per level), again where `ownerMTime` (the
  /// parameters') or the tables are newer than the last upload.
  void UpdateLevelData(vtkOpenGLRenderWindow* renWin,
    const refine::Parameters& parameters,
    vtkMTimeType ownerMTime,
    const TreeTableSummary& tables);
  /// The displacement map `image` (nullptr: the built-in bark map), again when it changes;
  /// an image that does not convert is an error and the built-in map is used.
  void UpdateDisplacementTexture(vtkOpenGLRenderWindow* renWin, vtkImageData* image);
  /**
   * The bone poses (rows of [R | t], 3 texels per bone, translations in the tables' scaled
   * units), when the array or its MTime changes: the one upload per frame of an animation,
   * partial with vtkWindAnimator::POSED_BONES (TreePoseUpload.h). Returns whether the draw
   * is posed: false, with a warning once, for poses that do not fit the bone table.
   */
  bool UpdatePoseData(vtkOpenGLRenderWindow* renWin,
    vtkDataArray* poses,
    const TreeTableSummary& tables);
  /// Bones the last pose upload sent.
  vtkIdType GetLastUploadedPoses() const { return this->Poses.GetLastUploadedPoses(); }

  /// Binds every texture to a unit (the pose table's where `posed`) for the draw; Deactivate
  /// undoes it.
  void Activate(bool posed);
  void Deactivate(bool posed);
  /// Points the program's samplers at the active units (treeFaces, treeFaceBones, treeBones,
  /// treeLevels, treeDisplacement, treeBonePoses) and sets treePosed.
  void SetSamplers(vtkShaderProgram* program, bool posed) const;

  /// Frees the GL objects; the next update uploads everything again.
  void ReleaseGraphicsResources(vtkWindow* win);

private:
  /// The five textures that every tessellated draw binds (the poses apart).
  std::array<vtkTextureObject*, 5> TableTextures() const;
  vtkObject* Owner;

  vtkSmartPointer<vtkOpenGLBufferObject> FaceBuffer;
  vtkSmartPointer<vtkOpenGLBufferObject> FaceBoneBuffer;
  vtkSmartPointer<vtkOpenGLBufferObject> BoneBuffer;
  vtkSmartPointer<vtkOpenGLBufferObject> LevelBuffer;
  vtkSmartPointer<vtkTextureObject> FaceTexture;
  vtkSmartPointer<vtkTextureObject> FaceBoneTexture;
  vtkSmartPointer<vtkTextureObject> BoneTexture;
  vtkSmartPointer<vtkTextureObject> LevelTexture;
  vtkSmartPointer<vtkTextureObject> DisplacementTexture;
  PoseUpload Poses;

  vtkPolyData* TreeDataInput = nullptr; // identity only, never dereferenced stale
  vtkTimeStamp TreeDataTime;
  bool TreeDataValid = false;
  vtkIdType TableUploads = 0;
  vtkTimeStamp LevelDataTime;
  vtkTimeStamp DisplacementTime;
  bool DisplacementIsBuiltIn = false;
  vtkDataArray* PoseArray = nullptr; // identity of the last uploaded poses
  vtkMTimeType PoseArrayMTime = 0;
  bool PoseValid = false;

  // once-only warnings
  bool WarnedBadInput = false;
  bool WarnedBadPoses = false;
};
} // namespace treeremodel

#endif
