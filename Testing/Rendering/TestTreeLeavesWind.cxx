// SPDX-License-Identifier: BSD-3-Clause
// Regression image of the sample tree with its leaves in a strong wind at t = 1 s, one
// bounding diagonal away; TestTreeLeavesWindLater draws t = 1.5 s.
#include "TreeLeafTestHelpers.h"

int TestTreeLeavesWind(int argc, char* argv[])
{
  treetest::LeafScene scene;
  if (!treetest::StartLeafScene(scene, argc, argv, treetest::WindStrength))
  {
    return EXIT_FAILURE;
  }
  treetest::SetLeafSceneTime(scene, 1.0);
  return treetest::CompareLeafImage(argc, argv, scene, treetest::WindDistance, 82);
}
