// SPDX-License-Identifier: BSD-3-Clause
// Posing only what can be drawn (vtkWindAnimator::MaximumPosedLevel from
// vtkTreeTessellationMapper::GetDeepestDrawnLevel, the viewer's and the CLI's loop):
// (1) a camera moving from far to near in the wind draws, at every frame, exactly the depth
//     image and primitive count of an animator that poses every bone, bark and leaves: a
//     level that comes back into view is posed in the frame that first draws it;
// (2) the query is conservative: walked finely across each cull distance, culling every
//     level deeper than the one it reports changes nothing that the mapper draws.
#include "TreeLeafTestHelpers.h"

#include "vtkCamera.h"

namespace
{
treetest::DepthImage Draw(treetest::Scene& tree, const double range[2])
{
  tree.Renderer->GetActiveCamera()->SetClippingRange(range);
  tree.Window->Render();
  return treetest::GrabDepth(tree.Window);
}

std::size_t DifferentPixels(const treetest::DepthImage& a, const treetest::DepthImage& b)
{
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.Z.size(); ++i)
  {
    n += a.Z[i] != b.Z[i] ? 1 : 0;
  }
  return n;
}
}

int TestTreeAnimationPosedLevels(int argc, char* argv[])
{
  treetest::LeafScene scene;
  if (!treetest::StartLeafScene(scene, argc, argv, 3.0))
  {
    return EXIT_FAILURE;
  }
  treetest::Scene& tree = scene.Tree;
  const double h = tree.Height;
  vtkTreeTessellationMapper* mapper = tree.Mapper;
  // The viewer's leaves: on the bark's poses, skipped while every leaf is culled.
  scene.Layer->Actor->VisibilityOff();
  treerender::LeafLayer leaves;
  leaves.Setup(scene.Leaves, true, 3.0);
  leaves.LeafMapper()->CopyLevelCullDistances(mapper);
  leaves.LeafMapper()->SetThinningStartDistance(
    scene.Layer->LeafMapper()->GetThinningStartDistance());
  tree.Renderer->AddActor(leaves.Actor);
  vtkWindAnimator* limited = scene.Wind;
  vtkNew<vtkWindAnimator> full; // every bone, the same wind
  full->SetInputConnection(tree.Remodeler->GetOutputPort());
  full->SetWindStrength(3.0);
  full->SetWindDirection(1.0, 0.0, 0.0);
  const vtkIdType bones =
    tree.Remodeler->GetOutput()->GetFieldData()->GetArray("BoneStart")->GetNumberOfTuples();
  int failures = 0;

  // (1) From 4 to 0.6 diagonals: the CLI's culls (twigs beyond 2, branches beyond 3) are
  // crossed between two frames.
  int shallowest = 1000, deepest = -1;
  const int frames = 40;
  for (int i = 0; i < frames; ++i)
  {
    const double d = (4.0 - 3.4 * i / (frames - 1)) * h;
    const double t = 0.1 + 0.13 * i;
    treetest::PlaceCamera(tree, tree.Centre, d);
    const double range[2] = { std::max(0.01 * h, d - 1.5 * h), d + 1.5 * h };
    // the viewer's frame: the query, then the update, then the draw
    const int level = mapper->GetDeepestDrawnLevel(tree.Renderer, tree.Actor);
    limited->SetMaximumPosedLevel(level);
    limited->UpdateTimeStep(t);
    leaves.SetTime(t, limited->GetOutput(), tree.Renderer);
    const treetest::DepthImage some = Draw(tree, range);
    const vtkIdType somePrimitives = mapper->GetLastPrimitivesGenerated();
    const long long someLeaves = leaves.LeavesDrawn();
    const vtkIdType posed = limited->GetLastPosedBones();
    // the same frame with every bone posed
    full->UpdateTimeStep(t);
    mapper->SetBonePoses(full->GetOutput()->GetFieldData()->GetArray("BonePose"));
    leaves.SetTime(t, full->GetOutput(), tree.Renderer);
    const treetest::DepthImage all = Draw(tree, range);
    const std::size_t differ = DifferentPixels(some, all);
    std::cout << "distance " << d / h << " diagonals, t " << t << ": posed levels <= " << level
              << " (" << posed << " of " << bones << " bones), " << somePrimitives
              << " primitives, " << someLeaves << " leaves; " << differ
              << " depth pixels differ from every bone posed\n";
    if (differ != 0 || somePrimitives != mapper->GetLastPrimitivesGenerated() ||
      someLeaves != leaves.LeavesDrawn() || !mapper->GetLastDrawPosed())
    {
      std::cerr << "frame " << i << " drew a pose that every bone posed does not draw\n";
      ++failures;
    }
    mapper->SetBonePoses(nullptr);
    if (i > 0) // the first frame cannot tell (nothing drawn yet): every bone
    {
      shallowest = std::min(shallowest, level);
      deepest = std::max(deepest, level);
      if (level >= 0 && level < 3 && posed == bones)
      {
        std::cerr << "a far frame must pose fewer bones\n";
        ++failures;
      }
    }
  }
  if (!(shallowest >= 0 && shallowest <= 1 && deepest >= 3))
  {
    std::cerr << "the walk must pose only the trunk and limbs far away and the twigs near ("
              << shallowest << " to " << deepest << ")\n";
    ++failures;
  }

  // (2) Conservative: culling every level deeper than the answer changes no primitive count.
  limited->SetMaximumPosedLevel(-1);
  limited->UpdateTimeStep(1.0);
  const double cull2 = mapper->GetLevelCullDistance(2), cull3 = mapper->GetLevelCullDistance(3);
  if (!(cull2 > 0.0 && cull3 > 0.0))
  {
    std::cerr << "the CLI's defaults cull levels 2 and 3\n";
    return EXIT_FAILURE;
  }
  double culls[4];
  for (int l = 0; l < 4; ++l)
  {
    culls[l] = mapper->GetLevelCullDistance(l);
  }
  auto restore = [&]()
  {
    for (int l = 0; l < 4; ++l)
    {
      mapper->SetLevelCullDistance(l, culls[l]);
    }
  };
  int tight = 0; // steps where the answer's own level draws something
  for (const double cull : { cull3, cull2 })
  {
    for (int i = -12; i <= 12; ++i)
    {
      const double d = cull + 0.04 * i * h;
      treetest::PlaceCamera(tree, tree.Centre, d);
      tree.Renderer->ResetCameraClippingRange();
      tree.Window->Render();
      const vtkIdType drawn = mapper->GetLastPrimitivesGenerated();
      const int level = mapper->GetDeepestDrawnLevel(tree.Renderer, tree.Actor);
      for (int l = level + 1; l <= 3; ++l)
      {
        mapper->SetLevelCullDistance(l, 1e-9 * h);
      }
      tree.Window->Render();
      const vtkIdType cut = mapper->GetLastPrimitivesGenerated();
      restore();
      vtkIdType withoutOwn = drawn;
      if (level >= 1)
      {
        mapper->SetLevelCullDistance(level, 1e-9 * h);
        tree.Window->Render();
        withoutOwn = mapper->GetLastPrimitivesGenerated();
        restore();
      }
      tight += withoutOwn < drawn ? 1 : 0;
      std::cout << "at " << d / h << " diagonals: deepest drawn level " << level << ", " << drawn
                << " primitives, " << cut << " with the deeper levels culled, " << withoutOwn
                << " without level " << level << " too\n";
      if (level < 0 || cut != drawn)
      {
        std::cerr << "the mapper drew a level deeper than GetDeepestDrawnLevel reported\n";
        ++failures;
      }
    }
  }
  if (tight < 10)
  {
    std::cerr << "the answer must be the level drawn, not a safe guess (" << tight << ")\n";
    ++failures;
  }
  // Nothing drawn yet with this input: it cannot tell.
  vtkNew<vtkTreeTessellationMapper> fresh;
  fresh->SetInputConnection(limited->GetOutputPort());
  if (fresh->GetDeepestDrawnLevel(tree.Renderer, tree.Actor) != -1)
  {
    std::cerr << "a mapper that has drawn nothing must report every level (-1)\n";
    ++failures;
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
