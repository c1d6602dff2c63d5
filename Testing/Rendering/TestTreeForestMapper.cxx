// SPDX-License-Identifier: BSD-3-Clause
// Regression image of vtkTreeForestMapper: 3 source trees, 9 instances on a grid, turned
// and scaled, the twigs of the far ones culled; one table upload per source tree.
#include "TreeForestTestHelpers.h"

#include "vtkActor.h"
#include "vtkRegressionTestImage.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"
#include "vtkTreeForestMapper.h"

#include "TreeRenderTiming.h" // the CLI's camera

#include <iostream>

int TestTreeForestMapper(int argc, char* argv[])
{
  vtkNew<vtkTesting> testing;
  for (int i = 0; i < argc; ++i)
  {
    testing->AddArgument(argv[i]);
  }
  foresttest::NineTrees scene;
  if (!foresttest::MakeNineTrees(scene,
        std::string(testing->GetDataRoot()) + "/sample-tree.obj",
        testing->GetTempDirectory()))
  {
    std::cerr << "the source trees did not go through the pipeline\n";
    return EXIT_FAILURE;
  }
  vtkNew<vtkTreeForestMapper> mapper;
  mapper->SetInputDataObject(scene.Forest);
  mapper->ScalarVisibilityOff();
  for (int level = 2; level < 6; ++level)
  {
    mapper->SetLevelCullDistance(level, scene.TwigCullDistance);
  }
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  foresttest::StyleBark(actor);
  vtkNew<vtkRenderer> renderer;
  renderer->AddActor(actor);
  vtkNew<vtkRenderWindow> window;
  foresttest::SetUpWindow(window, renderer, 320, 240);
  treerender::PlaceCamera(renderer, scene.Centre, scene.CameraDistance);
  window->Render();
  window->Render(); // a second frame must not upload the tables again

  foresttest::Checks expect;
  expect(mapper->GetLastDrawTessellated(), "the forest was tessellated");
  expect(mapper->GetNumberOfSourceTrees() == 3, "3 source trees");
  expect(mapper->GetNumberOfTableUploads() == 3,
    "one table upload per source tree, got " + std::to_string(mapper->GetNumberOfTableUploads()));
  for (int s = 0; s < mapper->GetNumberOfSourceTrees(); ++s)
  {
    std::cout << "source tree " << mapper->GetSourceTreeId(s) << ": "
              << mapper->GetSourceInstances(s) << " instances, "
              << mapper->GetLastSourceInstancesDrawn(s) << " drawn, "
              << mapper->GetLastSourcePrimitivesGenerated(s) << " primitives\n";
    expect(mapper->GetSourceInstances(s) == 3, "3 instances of each source tree");
    expect(mapper->GetLastSourcePrimitivesGenerated(s) > 3 *
          scene.Sources[static_cast<std::size_t>(mapper->GetSourceTreeId(s))]->GetNumberOfCells() /
          4,
      "each source tree's instances generate primitives");
  }
  expect(mapper->GetLastInstancesDrawn() == 9, "all 9 instances drawn");
  double bounds[6];
  mapper->GetBounds(bounds);
  expect(bounds[1] - bounds[0] > 1.2 * scene.Size && bounds[5] - bounds[4] > 1.2 * scene.Size,
    "the forest's bounds span the grid");

  const int result = vtkRegressionTestImage(window);
  if (result == vtkRegressionTester::DO_INTERACTOR)
  {
    vtkNew<vtkRenderWindowInteractor> interactor;
    interactor->SetRenderWindow(window);
    interactor->Start();
  }
  return expect.Ok && result != vtkRegressionTester::FAILED ? EXIT_SUCCESS : EXIT_FAILURE;
}
