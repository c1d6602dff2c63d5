// SPDX-License-Identifier: BSD-3-Clause
// The viewer's leaves (treerender::LeafLayer::SetTime with the bark's animator output): posed
// by the bark's own BonePose array, with no second animator, they draw exactly what the
// leaves' own animator (the same seed and wind) draws, at several times and strengths. With
// the renderer given, a frame whose camera culls every leaf poses nothing and hides them;
// the next frame that draws leaves poses them first (never a stale pose). Leaves of another
// bone table are posed by their own animator.
#include "TreeLeafTestHelpers.h"

#include "vtkCamera.h"
#include "vtkInformation.h"

namespace
{
/// Depth of the window with only `shown` of the two leaf actors visible.
treetest::DepthImage DrawWith(treetest::LeafScene& scene,
  vtkActor* shown,
  vtkActor* hidden,
  const double range[2])
{
  shown->VisibilityOn();
  hidden->VisibilityOff();
  scene.Tree.Renderer->GetActiveCamera()->SetClippingRange(range);
  scene.Tree.Window->Render();
  return treetest::GrabDepth(scene.Tree.Window);
}
}

int TestTreeLeavesSharedPose(int argc, char* argv[])
{
  treetest::LeafScene scene;
  if (!treetest::StartLeafScene(scene, argc, argv, 2.0))
  {
    return EXIT_FAILURE;
  }
  treetest::Scene& tree = scene.Tree;
  const double h = tree.Height;
  // The viewer's way: the same leaves, posed by the bark's animator (scene.Wind).
  treerender::LeafLayer shared;
  shared.Setup(scene.Leaves, true, 2.0);
  vtkTreeLeafMapper* mapper = shared.LeafMapper();
  mapper->CopyLevelCullDistances(tree.Mapper);
  mapper->SetThinningStartDistance(scene.Layer->LeafMapper()->GetThinningStartDistance());
  tree.Renderer->AddActor(shared.Actor);
  treetest::PlaceCamera(tree, tree.Centre, 0.8 * h);
  tree.Renderer->ResetCameraClippingRange();
  double range[2];
  tree.Renderer->GetActiveCamera()->GetClippingRange(range);
  int failures = 0;
  for (const double strength : { 2.0, 5.0 })
  {
    scene.Wind->SetWindStrength(strength);
    scene.Layer->Wind->SetWindStrength(strength);
    scene.Layer->Flutter->SetWindStrength(strength);
    shared.Flutter->SetWindStrength(strength);
    for (const double t : { 0.4, 1.3, 2.9 })
    {
      treetest::SetLeafSceneTime(scene, t); // the bark, and the leaves' own animator
      shared.SetTime(t, scene.Wind->GetOutput(), tree.Renderer);
      vtkPolyData* posed = shared.Flutter->GetOutput();
      vtkDataArray* barkPoses = scene.Wind->GetOutput()->GetFieldData()->GetArray("BonePose");
      const treetest::DepthImage own = DrawWith(scene, scene.Layer->Actor, shared.Actor, range);
      const treetest::DepthImage bark = DrawWith(scene, shared.Actor, scene.Layer->Actor, range);
      const treetest::Difference d = treetest::CompareDepth(own, bark, range, 1e-4 * h);
      std::cout << "wind " << strength << ", t " << t << ": " << shared.LeavesDrawn()
                << " leaves; own animator vs the bark's poses: silhouette " << d.Silhouette
                << ", depth " << d.Depth << "\n";
      if (!shared.OnBarkPoses || shared.Skipped || !barkPoses ||
        posed->GetFieldData()->GetArray("BonePose") != barkPoses ||
        posed->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()) != t ||
        !mapper->GetLastDrawPosed() || shared.LeavesDrawn() != 82 || d.Silhouette > 1e-3 ||
        d.Depth > 1e-3)
      {
        std::cerr << "the bark's poses must draw the leaves as their own animator does\n";
        ++failures;
      }
    }
  }

  // Far away (3.5 diagonals: the twigs, and all their leaves, culled) nothing is posed.
  treetest::PlaceCamera(tree, tree.Centre, 3.5 * h);
  tree.Renderer->ResetCameraClippingRange();
  scene.Layer->Actor->VisibilityOff();
  vtkPolyData* posed = shared.Flutter->GetOutput();
  const vtkMTimeType before = posed->GetMTime();
  scene.Wind->UpdateTimeStep(3.3);
  shared.SetTime(3.3, scene.Wind->GetOutput(), tree.Renderer);
  tree.Window->Render();
  std::cout << "far: skipped " << shared.Skipped << ", visible " << shared.Actor->GetVisibility()
            << ", " << shared.LeavesDrawn() << " leaves\n";
  if (!shared.Skipped || shared.Actor->GetVisibility() || shared.LeavesDrawn() != 0 ||
    posed->GetMTime() != before || mapper->CountLeavesToDraw(tree.Renderer, shared.Actor) != 0)
  {
    std::cerr << "with every leaf culled the leaves must not be posed, nor drawn\n";
    ++failures;
  }
  // Back near: the first frame poses them at its own time before drawing.
  treetest::PlaceCamera(tree, tree.Centre, 0.8 * h);
  treetest::SetLeafSceneTime(scene, 3.7);
  shared.SetTime(3.7, scene.Wind->GetOutput(), tree.Renderer);
  const treetest::DepthImage own = DrawWith(scene, scene.Layer->Actor, shared.Actor, range);
  const treetest::DepthImage bark = DrawWith(scene, shared.Actor, scene.Layer->Actor, range);
  const treetest::Difference d = treetest::CompareDepth(own, bark, range, 1e-4 * h);
  std::cout << "near again: " << shared.LeavesDrawn() << " leaves, silhouette " << d.Silhouette
            << ", depth " << d.Depth << "\n";
  if (shared.Skipped || posed->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()) != 3.7 ||
    shared.LeavesDrawn() != 82 || d.Silhouette > 1e-3 || d.Depth > 1e-3)
  {
    std::cerr << "leaves seen again must be posed at the frame's time\n";
    ++failures;
  }
  // Cull changes make the count unknown until the next draw: nothing is skipped on it.
  mapper->RemoveAllLevelCullDistances();
  if (mapper->CountLeavesToDraw(tree.Renderer, shared.Actor) != -1)
  {
    std::cerr << "the count must be unknown after the culls changed\n";
    ++failures;
  }

  // A bark of another bone table (one bone moved): the leaves' own animator poses them.
  vtkNew<vtkPolyData> other;
  other->ShallowCopy(scene.Wind->GetOutput());
  vtkDataArray* bones = other->GetFieldData()->GetArray("BoneStart");
  vtkSmartPointer<vtkDataArray> start = vtk::TakeSmartPointer(bones->NewInstance());
  start->DeepCopy(bones);
  start->SetComponent(0, 0, start->GetComponent(0, 0) + 0.01 * h);
  other->GetFieldData()->AddArray(start);
  shared.SetTime(4.1, other, tree.Renderer);
  if (shared.OnBarkPoses ||
    shared.Flutter->GetOutput()->GetFieldData()->GetArray("BonePose") ==
      other->GetFieldData()->GetArray("BonePose"))
  {
    std::cerr << "another tree's poses must not pose these leaves\n";
    ++failures;
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
