// SPDX-License-Identifier: BSD-3-Clause
// The pose table of one tree on the GPU (a buffer texture of Core/TreeTableLayout.h's
// tables::pose rows), kept between frames: the one pose upload of vtkTreeTessellationMapper
// (through TreeGPUTables) and vtkTreeLeafMapper. Packing is TreeTablePacker's
// (PackPoseTable, PackPoseRows, PoseRowRanges); the upload TreeBufferTexture's. Private to
// the module.
#ifndef TreeRemodel_TreePoseUpload_h
#define TreeRemodel_TreePoseUpload_h

#include "vtkSmartPointer.h"
#include "vtkType.h"

#include <cstddef>
#include <utility>
#include <vector>

class vtkDataArray;
class vtkOpenGLBufferObject;
class vtkOpenGLRenderWindow;
class vtkTextureObject;
class vtkWindow;

namespace treeremodel
{
class PoseUpload
{
public:
  /**
   * Packs `poses` (`bones` tuples of 12 or 16 components: rows of [R | t] or a row-major
   * 4 x 4; translations times `scale`) and sends them to the buffer texture. Where the poses
   * carry vtkWindAnimator::POSED_BONES and list the same bones as the last full upload, only
   * those bones' rows are packed and sent (the others still hold the identity there). False,
   * with nothing sent and the next update a full one, where the poses are not of that shape
   * or hold a value that is not finite.
   */
  bool Update(vtkOpenGLRenderWindow* renWin, vtkDataArray* poses, int bones, double scale);

  /// Uploads one identity pose (a sampler needs a texture while nothing is posed); the next
  /// Update is a full one. GetLastUploadedPoses() is 0 then.
  void UploadIdentity(vtkOpenGLRenderWindow* renWin);

  /// The next Update sends every bone (what the rows were packed against changed).
  void ForgetPartial() { this->Partial = false; }

  /// The buffer texture; null before the first upload.
  vtkTextureObject* GetTexture() const { return this->Texture; }

  /// Bones sent by the last upload: every bone for a full one, the posed bones' row ranges
  /// (gaps of up to 16 bones sent with them) for a partial one.
  vtkIdType GetLastUploadedPoses() const { return this->LastUploadedPoses; }

  void ReleaseGraphicsResources(vtkWindow* win);

private:
  vtkSmartPointer<vtkOpenGLBufferObject> Buffer;
  vtkSmartPointer<vtkTextureObject> Texture;
  std::vector<float> Texels; // the whole table, kept between frames
  // with POSED_BONES: the list the full pack in Texels and Buffer was made with, and the
  // float ranges that cover its bones
  std::vector<int> PackedPosedBones;
  std::vector<std::pair<std::size_t, std::size_t>> Ranges;
  vtkIdType RangeBones = 0;
  bool Partial = false; // the next pack may be of PackedPosedBones only
  vtkIdType LastUploadedPoses = 0;
};
} // namespace treeremodel

#endif
