// SPDX-License-Identifier: BSD-3-Clause
#include "TreeBufferTexture.h"

#include "vtkOpenGLBufferObject.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkTextureObject.h"
#include "vtk_glew.h"

#include "TreeTableLayout.h"

#include <cstring>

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

void UpdateBufferTextureRanges(vtkOpenGLBufferObject* buffer,
  const std::vector<float>& data,
  const std::vector<std::pair<std::size_t, std::size_t>>& ranges)
{
  if (!buffer || ranges.empty())
  {
    return;
  }
  const std::size_t first = ranges.front().first;
  const std::size_t last = ranges.back().first + ranges.back().second;
  if (first >= last || last > data.size())
  {
    return;
  }
  buffer->Bind();
  // Several ranges: one mapping of their span, written range by range (each
  // glBufferSubData costs the driver a synchronisation; the gaps keep their contents).
  void* mapped = ranges.size() > 1 ? glMapBufferRange(GL_TEXTURE_BUFFER,
                                       static_cast<GLintptr>(first * sizeof(float)),
                                       static_cast<GLsizeiptr>((last - first) * sizeof(float)),
                                       GL_MAP_WRITE_BIT)
                                   : nullptr;
  for (const auto& range : ranges)
  {
    if (range.first < first || range.first + range.second > last)
    {
      continue;
    }
    if (mapped)
    {
      std::memcpy(static_cast<float*>(mapped) + (range.first - first),
        data.data() + range.first,
        range.second * sizeof(float));
    }
    else
    {
      glBufferSubData(GL_TEXTURE_BUFFER,
        static_cast<GLintptr>(range.first * sizeof(float)),
        static_cast<GLsizeiptr>(range.second * sizeof(float)),
        data.data() + range.first);
    }
  }
  if (mapped && glUnmapBuffer(GL_TEXTURE_BUFFER) != GL_TRUE)
  {
    // the store was lost (rare, a display mode change): all of it again
    glBufferSubData(GL_TEXTURE_BUFFER,
      static_cast<GLintptr>(first * sizeof(float)),
      static_cast<GLsizeiptr>((last - first) * sizeof(float)),
      data.data() + first);
  }
  buffer->Release();
}
}
