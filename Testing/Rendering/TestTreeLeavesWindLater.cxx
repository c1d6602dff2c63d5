// SPDX-License-Identifier: BSD-3-Clause
// Regression image of the sample tree with its leaves in a strong wind at t = 1.5 s, 0.5 s
// after TestTreeLeavesWind's, from the same place. It also draws t = 1 s first and checks that
// the leaves moved with the branches: the leaf pixels and the bark pixels both change between
// the two times, the leaves are skinned by the poses, and all 82 are still drawn.
#include "TreeLeafTestHelpers.h"

int TestTreeLeavesWindLater(int argc, char* argv[])
{
  treetest::LeafScene scene;
  if (!treetest::StartLeafScene(scene, argc, argv, treetest::WindStrength))
  {
    return EXIT_FAILURE;
  }
  treetest::PlaceCamera(scene.Tree, scene.Tree.Centre, treetest::WindDistance * scene.Tree.Height);
  scene.Tree.Renderer->ResetCameraClippingRange();
  treetest::SetLeafSceneTime(scene, 1.0);
  scene.Tree.Window->Render();
  const std::vector<char> leavesBefore = treetest::GreenMask(scene.Tree.Window);
  const std::vector<char> barkBefore = treetest::BarkMask(scene.Tree.Window);
  treetest::SetLeafSceneTime(scene, 1.5);
  scene.Tree.Window->Render();
  const std::vector<char> leavesAfter = treetest::GreenMask(scene.Tree.Window);
  const std::vector<char> barkAfter = treetest::BarkMask(scene.Tree.Window);
  const std::size_t leafMoved = treetest::Changed(leavesBefore, leavesAfter);
  const std::size_t barkMoved = treetest::Changed(barkBefore, barkAfter);
  std::cout << "0.5 s apart: " << leafMoved << " of " << treetest::Count(leavesBefore)
            << " leaf pixels changed, " << barkMoved << " of " << treetest::Count(barkBefore)
            << " bark pixels\n";
  if (!scene.Layer->LeafMapper()->GetLastDrawPosed() ||
    leafMoved < 0.05 * treetest::Count(leavesBefore) ||
    barkMoved < 0.02 * treetest::Count(barkBefore))
  {
    std::cerr << "the leaves and the branches should move together in the wind\n";
    return EXIT_FAILURE;
  }
  return treetest::CompareLeafImage(argc, argv, scene, treetest::WindDistance, 82);
}
