// SPDX-License-Identifier: BSD-3-Clause
// Regression image of vtkTreeTessellationMapper on the sample tree, close to the lower trunk and
// the first junctions: refined, round, displaced bark.
#include "TreeTessellationTestHelpers.h"

int TestTreeTessellationNear(int argc, char* argv[])
{
  return treetest::RenderAndCompare(argc,
    argv,
    [](treetest::Scene& scene)
    {
      const double target[3] = {
        scene.Centre[0], scene.Centre[1] - 0.25 * scene.Height, scene.Centre[2]
      };
      treetest::PlaceCamera(scene, target, 0.3 * scene.Height);
    });
}
