// SPDX-License-Identifier: BSD-3-Clause
// Shared set-up of the tessellation mapper tests: the sample tree through the whole
// pipeline, a small window, and a camera at a given distance from the tree.
#ifndef TreeTessellationTestHelpers_h
#define TreeTessellationTestHelpers_h

#include "vtkActor.h"
#include "vtkBranchWrapper.h"
#include "vtkCamera.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkProperty.h"
#include "vtkRegressionTestImage.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkSkeletonExtractor.h"
#include "vtkSkinWeighter.h"
#include "vtkSmartPointer.h"
#include "vtkTesting.h"
#include "vtkTreeTessellationMapper.h"
#include "vtkXfrogReader.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

namespace treetest
{
struct Scene
{
  vtkSmartPointer<vtkSkinWeighter> Weighter;
  vtkSmartPointer<vtkTreeTessellationMapper> Mapper;
  vtkSmartPointer<vtkActor> Actor;
  vtkSmartPointer<vtkRenderer> Renderer;
  vtkSmartPointer<vtkRenderWindow> Window;
  double Centre[3] = { 0.0, 0.0, 0.0 };
  double Height = 1.0;
};

/// Reads the sample tree and runs it through the pipeline; false if that fails.
inline bool BuildScene(Scene& scene, vtkTesting* testing, int width = 240, int height = 300)
{
  const std::string sample = std::string(testing->GetDataRoot()) + "/sample-tree.obj";
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(sample.c_str());
  vtkNew<vtkSkeletonExtractor> skeleton;
  skeleton->SetInputConnection(reader->GetOutputPort());
  vtkNew<vtkBranchWrapper> wrapper;
  wrapper->SetInputConnection(skeleton->GetOutputPort());
  scene.Weighter = vtkSmartPointer<vtkSkinWeighter>::New();
  scene.Weighter->SetInputConnection(wrapper->GetOutputPort());
  scene.Weighter->Update();
  vtkPolyData* mesh = scene.Weighter->GetOutput();
  if (mesh->GetNumberOfCells() == 0)
  {
    return false;
  }
  double b[6];
  mesh->GetBounds(b);
  for (int i = 0; i < 3; ++i)
  {
    scene.Centre[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
  }
  scene.Height = std::sqrt(
    (b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));

  scene.Mapper = vtkSmartPointer<vtkTreeTessellationMapper>::New();
  scene.Mapper->SetInputConnection(scene.Weighter->GetOutputPort());
  scene.Mapper->ScalarVisibilityOff();
  scene.Actor = vtkSmartPointer<vtkActor>::New();
  scene.Actor->SetMapper(scene.Mapper);
  scene.Actor->GetProperty()->SetColor(0.55, 0.40, 0.28); // bark brown
  scene.Actor->GetProperty()->SetAmbient(0.15);
  scene.Actor->GetProperty()->SetDiffuse(0.85);
  scene.Actor->GetProperty()->SetSpecular(0.1);

  scene.Renderer = vtkSmartPointer<vtkRenderer>::New();
  scene.Renderer->AddActor(scene.Actor);
  scene.Renderer->SetBackground(1.0, 1.0, 1.0);
  scene.Window = vtkSmartPointer<vtkRenderWindow>::New();
  scene.Window->SetSize(width, height);
  scene.Window->SetMultiSamples(0);
  scene.Window->AddRenderer(scene.Renderer);
  return true;
}

/// Camera looking at `target` from `distance` away, slightly from above and the side.
inline void PlaceCamera(Scene& scene, const double target[3], double distance)
{
  vtkCamera* camera = scene.Renderer->GetActiveCamera();
  const double azimuth = 0.5, elevation = 0.15; // radians
  camera->SetFocalPoint(target[0], target[1], target[2]);
  // the sample tree grows along +y
  camera->SetPosition(target[0] + distance * std::cos(elevation) * std::sin(azimuth),
    target[1] + distance * std::sin(elevation),
    target[2] + distance * std::cos(elevation) * std::cos(azimuth));
  camera->SetViewUp(0.0, 1.0, 0.0);
  camera->SetViewAngle(30.0);
  scene.Renderer->ResetCameraClippingRange();
}

/// The regression-image tests' common path: the sample tree through the pipeline,
/// `configure` (culling, camera...) applied to the scene, one render that must
/// tessellate, then the image compared with its baseline.
template<typename Configure>
int RenderAndCompare(int argc, char* argv[], Configure configure)
{
  vtkNew<vtkTesting> testing;
  for (int i = 0; i < argc; ++i)
  {
    testing->AddArgument(argv[i]);
  }
  Scene scene;
  if (!BuildScene(scene, testing))
  {
    std::cerr << "the sample tree did not go through the pipeline\n";
    return EXIT_FAILURE;
  }
  configure(scene);
  vtkNew<vtkRenderWindowInteractor> interactor;
  interactor->SetRenderWindow(scene.Window);
  scene.Window->Render();
  std::cout << "primitives generated: " << scene.Mapper->GetLastPrimitivesGenerated()
            << " (base triangles: " << scene.Weighter->GetOutput()->GetNumberOfCells() << ")\n";
  if (!scene.Mapper->GetLastDrawTessellated())
  {
    std::cerr << "the mapper did not tessellate\n";
    return EXIT_FAILURE;
  }
  const int result = vtkRegressionTestImage(scene.Window);
  if (result == vtkRegressionTester::DO_INTERACTOR)
  {
    interactor->Start();
  }
  return result == vtkRegressionTester::FAILED ? EXIT_FAILURE : EXIT_SUCCESS;
}
} // namespace treetest

#endif
