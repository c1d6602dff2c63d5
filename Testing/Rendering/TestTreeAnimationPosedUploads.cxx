// SPDX-License-Identifier: BSD-3-Clause
// An animated frame costs only the posed bones (vtkWindAnimator::POSED_BONES on its
// BonePose): the mapper keeps the bounds of the unposed bones, packs and uploads only the
// posed bones' rows, and draws exactly what a full pack and upload of the same poses
// draws. A second mapper on the same animator, given a copy of each frame's poses without
// the key (the full path), must give bit for bit the same bounds, colour and depth image
// and primitive count, frame after frame, as the posed level goes up, down, to every bone
// and back, and when the animator hands out a new pose array.
#include "TreeTessellationTestHelpers.h"

#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationIntegerVectorKey.h"
#include "vtkWindAnimator.h"

#include <cstring>
#include <iostream>

namespace
{
struct Frame : treetest::FrameImage
{
  double Bounds[6];
  vtkIdType Primitives = -1;
};

Frame Draw(treetest::Scene& scene, vtkActor* shown, vtkActor* hidden)
{
  shown->VisibilityOn();
  hidden->VisibilityOff();
  Frame f;
  shown->GetMapper()->GetBounds(f.Bounds);
  scene.Window->Render();
  static_cast<treetest::FrameImage&>(f) = treetest::GrabFrame(scene.Window);
  f.Primitives =
    vtkTreeTessellationMapper::SafeDownCast(shown->GetMapper())->GetLastPrimitivesGenerated();
  return f;
}
}

int TestTreeAnimationPosedUploads(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 200, 250))
  {
    return EXIT_FAILURE;
  }
  scene.Window->SwapBuffersOff(); // the image is read back from the back buffer
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputConnection(scene.Remodeler->GetOutputPort());
  wind->SetWindStrength(8.0);                      // limbs swing out of the rest pose's bounds
  vtkTreeTessellationMapper* posed = scene.Mapper; // the animator's poses and key
  posed->SetInputConnection(wind->GetOutputPort());
  vtkNew<vtkTreeTessellationMapper> full; // the same poses, without the key
  full->SetInputConnection(wind->GetOutputPort());
  full->ScalarVisibilityOff();
  vtkNew<vtkActor> fullActor;
  fullActor->SetMapper(full);
  fullActor->SetProperty(scene.Actor->GetProperty());
  scene.Renderer->AddActor(fullActor);
  const double h = scene.Height;
  treetest::PlaceCamera(scene, scene.Centre, 0.9 * h);
  const double range[2] = { 0.05 * h, 3.0 * h };
  scene.Renderer->GetActiveCamera()->SetClippingRange(range);
  vtkNew<vtkFloatArray> copy;
  const vtkIdType bones =
    scene.Remodeler->GetOutput()->GetFieldData()->GetArray("BoneStart")->GetNumberOfTuples();

  int failures = 0, partial = 0, moved = 0;
  double previous[6] = { 0, 0, 0, 0, 0, 0 };
  vtkSmartPointer<vtkDataArray> held; // makes the animator hand out a new array
  struct Step
  {
    int Level;
    double Time;
    bool Hold;
  };
  std::vector<Step> steps;
  for (const int level : { 1, 2, 0, -1, 1 })
  {
    for (int i = 0; i < 4; ++i)
    {
      steps.push_back(
        { level, 0.3 + 0.37 * static_cast<double>(steps.size()), level == 2 && i == 2 });
    }
  }
  for (std::size_t s = 0; s < steps.size(); ++s)
  {
    const Step& step = steps[s];
    wind->SetMaximumPosedLevel(step.Level);
    wind->UpdateTimeStep(step.Time);
    vtkDataArray* poses = wind->GetOutput()->GetFieldData()->GetArray("BonePose");
    vtkInformation* info = poses->HasInformation() ? poses->GetInformation() : nullptr;
    const bool keyed = info && info->Has(vtkWindAnimator::POSED_BONES());
    if (keyed != (step.Level >= 0))
    {
      std::cerr << "step " << s << ": the key must be there exactly when some bones are left out\n";
      ++failures;
    }
    copy->DeepCopy(poses);
    if (copy->HasInformation())
    {
      copy->GetInformation()->Remove(vtkWindAnimator::POSED_BONES());
    }
    copy->Modified();
    full->SetBonePoses(copy);
    held = step.Hold ? poses : nullptr;

    const Frame a = Draw(scene, scene.Actor, fullActor);
    const vtkIdType uploaded = posed->GetLastUploadedPoses();
    const Frame b = Draw(scene, fullActor, scene.Actor);
    const vtkIdType listed = keyed ? info->Length(vtkWindAnimator::POSED_BONES()) : bones;
    std::cout << "step " << s << ": level " << step.Level << ", t " << step.Time << ", " << listed
              << " of " << bones << " bones posed, " << uploaded << " uploaded; primitives "
              << a.Primitives << " / " << b.Primitives << "\n";
    if (!posed->GetLastDrawPosed() || !full->GetLastDrawPosed())
    {
      std::cerr << "step " << s << ": both must be skinned\n";
      ++failures;
    }
    if (std::memcmp(a.Bounds, b.Bounds, sizeof(a.Bounds)) != 0)
    {
      std::cerr << "step " << s << ": bounds differ: x " << a.Bounds[0] << " " << a.Bounds[1]
                << " against " << b.Bounds[0] << " " << b.Bounds[1] << "\n";
      ++failures;
    }
    if (a.Colour != b.Colour || a.Depth.Z != b.Depth.Z || a.Primitives != b.Primitives)
    {
      std::cerr << "step " << s << ": the image differs from the full upload's\n";
      ++failures;
    }
    // after the first frame of a posed set, only (about) the posed bones are sent
    const bool first = s == 0 || steps[s - 1].Level != step.Level;
    if (uploaded < listed || uploaded > bones || (first && uploaded != bones))
    {
      std::cerr << "step " << s << ": " << uploaded << " poses uploaded\n";
      ++failures;
    }
    if (!first && step.Level >= 0)
    {
      partial += uploaded < bones ? 1 : 0;
      moved += std::memcmp(a.Bounds, previous, sizeof(previous)) != 0 ? 1 : 0;
    }
    std::copy(a.Bounds, a.Bounds + 6, previous);
  }
  if (partial < 8)
  {
    std::cerr << "the frames after the first of a posed set must upload part of the table ("
              << partial << ")\n";
    ++failures;
  }
  if (moved < 4)
  {
    std::cerr << "the posed bones must move the bounds from frame to frame (" << moved << ")\n";
    ++failures;
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
