// SPDX-License-Identifier: BSD-3-Clause
// What a render window shows, written as PNG: shared by tree-remodel and tree-viewer.
#ifndef TreeWindowImage_h
#define TreeWindowImage_h

#include "TreeOutputFiles.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkRenderWindow.h"
#include "vtkWindowToImageFilter.h"

#include <cstdio>
#include <string>
#include <vector>

namespace treerender
{
/// Writes what `window` shows to `file` as PNG, directly (see WriteWindowPng for a safe
/// output): false when the writer failed.
inline bool WriteWindowPngFile(vtkRenderWindow* window, const std::string& file)
{
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  vtkNew<vtkPNGWriter> png;
  png->SetFileName(file.c_str());
  png->SetInputConnection(grab->GetOutputPort());
  png->Write();
  return png->GetErrorCode() == 0;
}

/// Writes what `window` shows to `path` as PNG, through a temporary renamed into place
/// (treefiles::OutputSet: never a half-written image, never a device or link replaced).
/// `inputs`: files the run read, which the image must not overwrite.
inline bool WriteWindowPng(vtkRenderWindow* window,
  const std::string& path,
  std::string& error,
  const std::vector<std::string>& inputs = {})
{
  treefiles::OutputSet out;
  if (!out.Add(path, inputs, error))
  {
    return false;
  }
  const std::string temporary = out.Temporary(path);
  if (temporary.empty() || !WriteWindowPngFile(window, temporary))
  {
    error = "cannot write " + path;
    return false;
  }
  return out.Commit(error);
}
} // namespace treerender
#endif
