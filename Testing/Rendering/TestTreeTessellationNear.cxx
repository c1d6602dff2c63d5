// SPDX-License-Identifier: BSD-3-Clause
// Regression image of vtkTreeTessellationMapper on the sample tree, close to the lower trunk and
// the first junctions: refined, round, displaced bark.
#include "TreeTessellationTestHelpers.h"

#include "vtkRegressionTestImage.h"
#include "vtkRenderWindowInteractor.h"

#include <iostream>

int TestTreeTessellationNear(int argc, char* argv[])
{
  vtkNew<vtkTesting> testing;
  for (int i = 0; i < argc; ++i)
  {
    testing->AddArgument(argv[i]);
  }
  treetest::Scene scene;
  if (!treetest::BuildScene(scene, testing))
  {
    std::cerr << "the sample tree did not go through the pipeline\n";
    return EXIT_FAILURE;
  }
  const double target[3] = {
    scene.Centre[0], scene.Centre[1] - 0.25 * scene.Height, scene.Centre[2]
  };
  treetest::PlaceCamera(scene, target, 0.3 * scene.Height);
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
