// SPDX-License-Identifier: BSD-3-Clause
#include "TreePoseUpload.h"

#include "vtkDataArray.h"
#include "vtkOpenGLBufferObject.h"
#include "vtkTextureObject.h"

#include "TreeBufferTexture.h"
#include "TreeTableLayout.h"
#include "TreeTablePacker.h"

namespace treeremodel
{
bool PoseUpload::Update(vtkOpenGLRenderWindow* renWin, vtkDataArray* poses, int bones, double scale)
{
  const int components = poses ? poses->GetNumberOfComponents() : 0;
  if (!poses || poses->GetNumberOfTuples() != bones || (components != 12 && components != 16))
  {
    this->Partial = false;
    return false;
  }
  int listed = 0;
  const int* posedBones = PosedBonesOf(poses, bones, listed);
  // The same posed bones as the full pack in the buffer: the others still hold the
  // identity there, so only the posed rows are packed, checked and sent.
  if (posedBones && this->Partial && this->Texture &&
    this->Texels.size() == static_cast<std::size_t>(tables::pose::Floats) * bones &&
    SameBones(this->PackedPosedBones, posedBones, listed) &&
    PackPoseRows(poses, this->PackedPosedBones, scale, this->Texels))
  {
    UpdateBufferTextureRanges(this->Buffer, this->Texels, this->Ranges);
    this->LastUploadedPoses = this->RangeBones;
    return true;
  }
  this->Partial = false;
  // Checked while packed: one pass over the poses of each frame.
  if (!PackPoseTable(poses, bones, scale, this->Texels))
  {
    return false;
  }
  UploadBufferTexture(this->Buffer, this->Texture, renWin, this->Texels);
  this->LastUploadedPoses = bones;
  if (posedBones && bones > 0)
  {
    this->PackedPosedBones.assign(posedBones, posedBones + listed);
    this->Ranges = PoseRowRanges(posedBones, listed, this->RangeBones);
    this->Partial = true;
  }
  return true;
}

void PoseUpload::UploadIdentity(vtkOpenGLRenderWindow* renWin)
{
  this->Partial = false;
  this->Texels = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
  UploadBufferTexture(this->Buffer, this->Texture, renWin, this->Texels);
  this->LastUploadedPoses = 0;
}

void PoseUpload::ReleaseGraphicsResources(vtkWindow* win)
{
  if (this->Texture)
  {
    this->Texture->ReleaseGraphicsResources(win);
    this->Texture = nullptr;
  }
  if (this->Buffer)
  {
    this->Buffer->ReleaseGraphicsResources();
    this->Buffer = nullptr;
  }
  this->Partial = false;
}
} // namespace treeremodel
