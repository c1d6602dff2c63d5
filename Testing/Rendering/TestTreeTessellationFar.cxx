// SPDX-License-Identifier: BSD-3-Clause
// Regression image of vtkTreeTessellationMapper on the sample tree, far away, with the finest level
// (shoots) culled face by face.
#include "TreeTessellationTestHelpers.h"

int TestTreeTessellationFar(int argc, char* argv[])
{
  return treetest::RenderAndCompare(argc,
    argv,
    [](treetest::Scene& scene)
    {
      scene.Mapper->SetLevelCullDistance(3, 2.0 * scene.Height);
      treetest::PlaceCamera(scene, scene.Centre, 2.6 * scene.Height);
    });
}
