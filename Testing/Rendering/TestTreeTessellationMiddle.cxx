// SPDX-License-Identifier: BSD-3-Clause
// Regression image of vtkTreeTessellationMapper on the sample tree, the whole tree at a middle
// distance: trunk and limbs refined, twigs at level 1.
#include "TreeTessellationTestHelpers.h"

int TestTreeTessellationMiddle(int argc, char* argv[])
{
  return treetest::RenderAndCompare(argc,
    argv,
    [](treetest::Scene& scene) { treetest::PlaceCamera(scene, scene.Centre, 1.3 * scene.Height); });
}
