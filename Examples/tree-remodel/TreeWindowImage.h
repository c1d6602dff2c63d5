// SPDX-License-Identifier: BSD-3-Clause
// What a render window shows, written as PNG: shared by tree-remodel and tree-viewer.
#ifndef TreeWindowImage_h
#define TreeWindowImage_h

#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkRenderWindow.h"
#include "vtkWindowToImageFilter.h"

#include <cstdio>
#include <string>

namespace treerender
{
/// Writes what `window` shows to `path` as PNG, atomically (path.tmp, then renamed), so
/// a failure never leaves a half-written image.
inline bool WriteWindowPng(vtkRenderWindow* window, const std::string& path, std::string& error)
{
  const std::string temporary = path + ".tmp";
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  vtkNew<vtkPNGWriter> png;
  png->SetFileName(temporary.c_str());
  png->SetInputConnection(grab->GetOutputPort());
  png->Write();
  if (png->GetErrorCode() != 0 || std::rename(temporary.c_str(), path.c_str()) != 0)
  {
    std::remove(temporary.c_str());
    error = "cannot write " + path;
    return false;
  }
  return true;
}
} // namespace treerender
#endif
