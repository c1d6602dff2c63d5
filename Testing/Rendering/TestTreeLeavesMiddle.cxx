// SPDX-License-Identifier: BSD-3-Clause
// Regression image of the sample tree with its leaves, as `tree-remodel render` draws it, at
// 1.32 bounding diagonals (the CLI's level of detail: leaves thinned from 1 diagonal on into
// fewer, larger cards; twigs and their leaves culled beyond 2).
#include "TreeLeafTestHelpers.h"

int TestTreeLeavesMiddle(int argc, char* argv[])
{
  treetest::LeafScene scene;
  if (!treetest::StartLeafScene(scene, argc, argv))
  {
    return EXIT_FAILURE;
  }
  return treetest::CompareLeafImage(argc, argv, scene, 1.32, 30);
}
