// SPDX-License-Identifier: BSD-3-Clause
#include "TreeBufferTexture.h"

#include "vtkOpenGLBufferObject.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkTextureObject.h"

#include "TreeTableLayout.h"

namespace treeremodel
{
void UploadBufferTexture(vtkSmartPointer<vtkOpenGLBufferObject>& buffer,
  vtkSmartPointer<vtkTextureObject>& texture,
  vtkOpenGLRenderWindow* renWin,
  const std::vector<float>& data)
{
  if (!buffer)
  {
    buffer = vtkSmartPointer<vtkOpenGLBufferObject>::New();
    buffer->SetType(vtkOpenGLBufferObject::TextureBuffer);
  }
  if (!texture)
  {
    texture = vtkSmartPointer<vtkTextureObject>::New();
  }
  texture->SetContext(renWin);
  constexpr int floatsPerTexel = tables::FloatsPerTexel;
  static const std::vector<float> noData(floatsPerTexel, 0.0f);
  const std::vector<float>& texels = data.empty() ? noData : data;
  buffer->Upload(texels, vtkOpenGLBufferObject::TextureBuffer);
  texture->CreateTextureBuffer(
    static_cast<unsigned int>(texels.size() / floatsPerTexel), floatsPerTexel, VTK_FLOAT, buffer);
}
}
