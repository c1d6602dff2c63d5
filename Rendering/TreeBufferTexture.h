// SPDX-License-Identifier: BSD-3-Clause
// Uploads a float table (Core/TreeTableLayout.h's texels) into a buffer texture: the one
// upload path of vtkTreeTessellationMapper's tables and vtkTreeForestMapper's instance and
// pose tables (private to the module).
#ifndef TreeRemodel_TreeBufferTexture_h
#define TreeRemodel_TreeBufferTexture_h

#include "vtkSmartPointer.h"

#include <cstddef>
#include <utility>
#include <vector>

class vtkOpenGLBufferObject;
class vtkOpenGLRenderWindow;
class vtkTextureObject;

namespace treeremodel
{
/// Uploads `data` (treeremodel::tables::FloatsPerTexel floats a texel) into `buffer` and
/// makes `texture` a buffer texture over it in `renWin`'s context, creating either where
/// it is null. A buffer texture cannot be empty: no data uploads one zero texel.
void UploadBufferTexture(vtkSmartPointer<vtkOpenGLBufferObject>& buffer,
  vtkSmartPointer<vtkTextureObject>& texture,
  vtkOpenGLRenderWindow* renWin,
  const std::vector<float>& data);

/// Rewrites the float ranges [first, first + count) of a buffer that UploadBufferTexture
/// filled with `data` (same size: the texture stays as it is), one glBufferSubData each:
/// an animated frame sends only its posed bones' rows.
void UpdateBufferTextureRanges(vtkOpenGLBufferObject* buffer,
  const std::vector<float>& data,
  const std::vector<std::pair<std::size_t, std::size_t>>& ranges);
}

#endif
