// SPDX-License-Identifier: BSD-3-Clause
// Offscreen scene, camera and frame timing shared by `tree-remodel render` and
// `treeremodel-bench table1`, so the CLI and the benchmark measure the same way.
#ifndef TreeRenderTiming_h
#define TreeRenderTiming_h

#include "TreeArrayNames.h"
#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

namespace treerender
{
struct Scene
{
  vtkSmartPointer<vtkRenderer> Renderer = vtkSmartPointer<vtkRenderer>::New();
  vtkSmartPointer<vtkRenderWindow> Window = vtkSmartPointer<vtkRenderWindow>::New();
  vtkSmartPointer<vtkActor> Actor = vtkSmartPointer<vtkActor>::New();

  Scene(int width, int height)
  {
    this->Window->SetOffScreenRendering(1);
    this->Window->SetSize(width, height);
    this->Window->SetMultiSamples(0);
    this->Window->AddRenderer(this->Renderer);
    this->Renderer->SetBackground(1.0, 1.0, 1.0);
    this->Renderer->AddActor(this->Actor);
    vtkProperty* p = this->Actor->GetProperty();
    p->SetColor(0.55, 0.40, 0.28); // bark brown
    p->SetAmbient(0.15);
    p->SetDiffuse(0.85);
    p->SetSpecular(0.1);
  }
};

/// Centre and diagonal of a data set's bounds.
inline double CentreAndDiagonal(vtkPolyData* data, double centre[3])
{
  double b[6];
  data->GetBounds(b);
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    centre[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
    d2 += (b[2 * i + 1] - b[2 * i]) * (b[2 * i + 1] - b[2 * i]);
  }
  return std::sqrt(d2);
}

/// The axis the tree grows along (0 x, 1 y, 2 z): the trunk's direction from its first bone's
/// start to its last bone's end, snapped to the nearest axis. Xfrog trees grow along +y, laser
/// scans (QSMs) along +z. Without a bone table: y.
inline int TreeUpAxis(vtkPolyData* mesh)
{
  vtkFieldData* fd = mesh->GetFieldData();
  vtkDataArray* start = fd->GetArray(treeremodel::arrays::BoneStart);
  vtkDataArray* end = fd->GetArray(treeremodel::arrays::BoneEnd);
  vtkDataArray* branch = fd->GetArray(treeremodel::arrays::BoneBranch);
  if (!start || !end || !branch || start->GetNumberOfComponents() != 3 ||
    end->GetNumberOfComponents() != 3 || start->GetNumberOfTuples() == 0 ||
    end->GetNumberOfTuples() != start->GetNumberOfTuples() ||
    branch->GetNumberOfTuples() != start->GetNumberOfTuples())
  {
    return 1;
  }
  vtkIdType last = 0;
  while (last + 1 < branch->GetNumberOfTuples() && branch->GetComponent(last + 1, 0) == 0.0)
  {
    ++last;
  }
  int axis = 1;
  double longest = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    const double d = end->GetComponent(last, i) - start->GetComponent(0, i);
    if (std::fabs(d) > longest)
    {
      longest = std::fabs(d);
      axis = i;
    }
  }
  return axis;
}

/// Camera `distance` from `target`, a little from the side and above (`up`: the axis the tree
/// grows along, see TreeUpAxis), 30 degree view angle.
inline void PlaceCamera(vtkRenderer* renderer, const double target[3], double distance, int up = 1)
{
  vtkCamera* camera = renderer->GetActiveCamera();
  const double azimuth = 0.5, elevation = 0.15; // radians
  // The two other axes in cyclic order keep the view right-handed (y up: z ahead, x aside).
  const int ahead = (up + 1) % 3, aside = (up + 2) % 3;
  double position[3], viewUp[3] = { 0.0, 0.0, 0.0 };
  position[up] = target[up] + distance * std::sin(elevation);
  position[ahead] = target[ahead] + distance * std::cos(elevation) * std::cos(azimuth);
  position[aside] = target[aside] + distance * std::cos(elevation) * std::sin(azimuth);
  viewUp[up] = 1.0;
  camera->SetFocalPoint(target[0], target[1], target[2]);
  camera->SetPosition(position);
  camera->SetViewUp(viewUp);
  camera->SetViewAngle(30.0);
  renderer->ResetCameraClippingRange();
}

/// Frames per second over `frames` renders after one warm-up render (shader
/// compilation and uploads); each frame waits for the GPU to finish. `beforeFrame`,
/// if given, runs before every render and is timed with it (an animation step).
inline double TimeFrames(vtkRenderWindow* window,
  int frames,
  const std::function<void()>& beforeFrame = nullptr)
{
  if (beforeFrame)
  {
    beforeFrame();
  }
  window->Render();
  window->WaitForCompletion();
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i)
  {
    if (beforeFrame)
    {
      beforeFrame();
    }
    window->Render();
    window->WaitForCompletion();
  }
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return seconds > 0.0 ? frames / seconds : 0.0;
}

/// Triangles vtkPolyDataMapper draws for the polygons and strips of `data`.
inline long long TriangleCount(vtkPolyData* data)
{
  long long n = 0;
  for (vtkCellArray* cells : { data->GetPolys(), data->GetStrips() })
  {
    if (!cells)
    {
      continue;
    }
    for (vtkIdType c = 0; c < cells->GetNumberOfCells(); ++c)
    {
      n += std::max<vtkIdType>(cells->GetCellSize(c) - 2, 0);
    }
  }
  return n;
}
}

#endif
