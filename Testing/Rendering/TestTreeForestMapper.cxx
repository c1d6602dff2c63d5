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
  foresttest::NineTrees scene;
  if (!foresttest::MakeNineTrees(scene, argc, argv))
  {
    return EXIT_FAILURE;
  }
  foresttest::ForestView view(scene.Forest, 320, 240);
  vtkTreeForestMapper* mapper = view.Mapper;
  vtkRenderer* renderer = view.Renderer;
  vtkRenderWindow* window = view.Window;
  for (int level = 2; level < 6; ++level)
  {
    mapper->SetLevelCullDistance(level, scene.TwigCullDistance);
  }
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
