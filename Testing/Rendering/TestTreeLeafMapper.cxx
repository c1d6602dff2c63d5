// SPDX-License-Identifier: BSD-3-Clause
// The leaves skinned on the GPU (vtkTreeLeafMapper) against the same leaves posed on the CPU
// (vtkSkinDeformer) and drawn by vtkPolyDataMapper: same pixels and depths at two times in a
// strong wind. The rest-pose leaves must fail that comparison (the poses matter), and
// without BonePose the mapper draws the rest pose.
#include "TreeLeafTestHelpers.h"

#include "vtkCamera.h"
#include "vtkPolyDataMapper.h"
#include "vtkSkinDeformer.h"
#include "vtkTreeLeafMapper.h"
#include "vtkWindAnimator.h"

#include <iostream>

int TestTreeLeafMapper(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 200, 250))
  {
    return EXIT_FAILURE;
  }
  if (!treetest::RemodelLeaves(scene))
  {
    return EXIT_FAILURE;
  }
  vtkTreeRemodeler* remodeler = scene.Remodeler;
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputConnection(remodeler->GetOutputPort(2));
  wind->SetWindStrength(4.0);
  vtkNew<vtkSkinDeformer> deformer;
  deformer->SetInputConnection(wind->GetOutputPort());
  vtkNew<vtkTreeLeafMapper> gpu;
  gpu->SetInputConnection(wind->GetOutputPort());
  gpu->ScalarVisibilityOff();
  vtkNew<vtkPolyDataMapper> cpu;
  cpu->SetInputConnection(deformer->GetOutputPort());
  cpu->ScalarVisibilityOff();
  vtkNew<vtkPolyDataMapper> rest;
  rest->SetInputConnection(remodeler->GetOutputPort(2));
  rest->ScalarVisibilityOff();
  scene.Actor->SetMapper(gpu); // the leaves alone
  scene.Actor->GetProperty()->BackfaceCullingOff();

  const double h = scene.Height;
  treetest::PlaceCamera(scene, scene.Centre, 0.8 * h);
  vtkCamera* camera = scene.Renderer->GetActiveCamera();
  camera->SetClippingRange(0.05 * h, 2.0 * h); // fixed: posed leaves leave the rest bounds
  double range[2];
  camera->GetClippingRange(range);
  int failures = 0;
  for (const double time : { 0.7, 2.3 })
  {
    wind->SetTime(time);
    scene.Actor->SetMapper(gpu);
    scene.Window->Render();
    camera->SetClippingRange(range);
    scene.Window->Render();
    if (!gpu->GetLastDrawPosed())
    {
      std::cerr << "the leaf mapper did not skin the draw\n";
      return EXIT_FAILURE;
    }
    const treetest::DepthImage fromGPU = treetest::GrabDepth(scene.Window);
    scene.Actor->SetMapper(cpu);
    scene.Window->Render();
    camera->SetClippingRange(range);
    scene.Window->Render();
    const treetest::DepthImage fromCPU = treetest::GrabDepth(scene.Window);
    scene.Actor->SetMapper(rest);
    scene.Window->Render();
    camera->SetClippingRange(range);
    scene.Window->Render();
    const treetest::DepthImage fromRest = treetest::GrabDepth(scene.Window);

    const double tol = 0.002 * h;
    const treetest::Difference same = treetest::CompareDepth(fromGPU, fromCPU, range, tol);
    const treetest::Difference moved = treetest::CompareDepth(fromGPU, fromRest, range, tol);
    std::cout << "t " << time << ": GPU vs CPU silhouette " << same.Silhouette << ", depth "
              << same.Depth << "; GPU vs rest silhouette " << moved.Silhouette << "\n";
    if (same.Silhouette > 0.01 || same.Depth > 0.01)
    {
      std::cerr << "GPU-skinned leaves differ from the CPU-posed ones at t " << time << "\n";
      ++failures;
    }
    if (moved.Silhouette < 0.2)
    {
      std::cerr << "the posed leaves look like the rest pose at t " << time << "\n";
      ++failures;
    }
  }
  // No poses: the rest pose, not posed.
  gpu->SetInputConnection(remodeler->GetOutputPort(2));
  scene.Actor->SetMapper(gpu);
  scene.Window->Render();
  camera->SetClippingRange(range);
  scene.Window->Render();
  const treetest::DepthImage unposed = treetest::GrabDepth(scene.Window);
  scene.Actor->SetMapper(rest);
  scene.Window->Render();
  camera->SetClippingRange(range);
  scene.Window->Render();
  const treetest::Difference restSame =
    treetest::CompareDepth(unposed, treetest::GrabDepth(scene.Window), range, 0.002 * h);
  if (gpu->GetLastDrawPosed() || restSame.Silhouette > 0.01)
  {
    std::cerr << "without BonePose the leaf mapper should draw the rest pose\n";
    ++failures;
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
