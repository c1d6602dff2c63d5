// SPDX-License-Identifier: BSD-3-Clause
// Animated leaves cost only the posed bones (vtkWindAnimator::POSED_BONES on their BonePose),
// as the bark does (TestTreeAnimationPosedUploads): vtkTreeLeafMapper packs and uploads only
// the posed bones' rows from the second frame of a posed set, and draws exactly what a full
// pack and upload of the same poses draws. A second leaf mapper, given each frame's leaves
// with a copy of the poses without the key (the full path), must give bit for bit the same
// colour and depth image and leaf count, frame after frame, as the posed level goes up,
// down, to every bone and back.
#include "TreeLeafTestHelpers.h"

#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationIntegerVectorKey.h"
#include "vtkPointData.h"
#include "vtkTreeLeafMapper.h"
#include "vtkWindAnimator.h"

#include <iostream>

namespace
{
struct Frame : treetest::FrameImage
{
  vtkIdType Leaves = -1;
};

Frame Draw(treetest::Scene& scene, vtkActor* shown, vtkActor* hidden)
{
  shown->VisibilityOn();
  hidden->VisibilityOff();
  scene.Window->Render();
  Frame f;
  static_cast<treetest::FrameImage&>(f) = treetest::GrabFrame(scene.Window);
  f.Leaves = vtkTreeLeafMapper::SafeDownCast(shown->GetMapper())->GetLastDrawnLeafCount();
  return f;
}
}

int TestTreeLeavesPosedUploads(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 200, 250))
  {
    return EXIT_FAILURE;
  }
  scene.Window->SwapBuffersOff(); // the image is read back from the back buffer
  vtkPolyData* remodelled = treetest::RemodelLeaves(scene);
  if (!remodelled)
  {
    return EXIT_FAILURE;
  }
  vtkNew<vtkPolyData> leaves;
  leaves->DeepCopy(remodelled);
  // The leaves hang on twigs, which a posed level of 0-2 leaves unposed (the identity): hung
  // on their bones' ancestors of level 1 or less, they move with the posed rows.
  vtkDataArray* boneIds = leaves->GetPointData()->GetArray("BoneIds");
  vtkDataArray* parent = leaves->GetFieldData()->GetArray("BoneParent");
  vtkDataArray* boneLevel = leaves->GetFieldData()->GetArray("BoneLevel");
  for (vtkIdType p = 0; p < boneIds->GetNumberOfTuples(); ++p)
  {
    for (int k = 0; k < 4; ++k)
    {
      auto b = static_cast<vtkIdType>(boneIds->GetComponent(p, k));
      while (b >= 0 && boneLevel->GetComponent(b, 0) > 1.0)
      {
        b = static_cast<vtkIdType>(parent->GetComponent(b, 0));
      }
      boneIds->SetComponent(p, k, static_cast<double>(b));
    }
  }
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputData(leaves);
  wind->SetWindStrength(6.0);
  vtkNew<vtkTreeLeafMapper> posed; // the animator's poses and key
  posed->SetInputConnection(wind->GetOutputPort());
  posed->ScalarVisibilityOff();
  vtkNew<vtkTreeLeafMapper> full; // the same poses, without the key
  full->ScalarVisibilityOff();
  vtkNew<vtkPolyData> fullInput;
  full->SetInputData(fullInput);
  scene.Actor->SetMapper(posed); // the leaves alone
  vtkTreeLeafMapper::SetUpLeafActor(scene.Actor, nullptr);
  vtkNew<vtkActor> fullActor;
  fullActor->SetMapper(full);
  vtkTreeLeafMapper::SetUpLeafActor(fullActor, nullptr);
  scene.Renderer->AddActor(fullActor);
  const double h = scene.Height;
  treetest::PlaceCamera(scene, scene.Centre, 0.8 * h);
  const double range[2] = { 0.05 * h, 3.0 * h };
  scene.Renderer->GetActiveCamera()->SetClippingRange(range);
  const vtkIdType bones = leaves->GetFieldData()->GetArray("BoneStart")->GetNumberOfTuples();

  int failures = 0, partial = 0, moved = 0;
  std::vector<unsigned char> previous;
  std::vector<std::pair<int, double>> steps; // posed level, time
  for (const int level : { 1, 2, 0, -1, 1 })
  {
    for (int i = 0; i < 4; ++i)
    {
      steps.emplace_back(level, 0.3 + 0.37 * static_cast<double>(steps.size()));
    }
  }
  for (std::size_t s = 0; s < steps.size(); ++s)
  {
    const auto [level, time] = steps[s];
    wind->SetMaximumPosedLevel(level);
    wind->UpdateTimeStep(time);
    vtkPolyData* out = wind->GetOutput();
    vtkDataArray* poses = out->GetFieldData()->GetArray("BonePose");
    vtkInformation* info = poses->HasInformation() ? poses->GetInformation() : nullptr;
    const bool keyed = info && info->Has(vtkWindAnimator::POSED_BONES());
    const vtkIdType listed = keyed ? info->Length(vtkWindAnimator::POSED_BONES()) : bones;
    vtkNew<vtkFloatArray> copy;
    copy->DeepCopy(poses);
    if (copy->HasInformation())
    {
      copy->GetInformation()->Remove(vtkWindAnimator::POSED_BONES());
    }
    fullInput->ShallowCopy(out);
    vtkNew<vtkFieldData> fd; // the animator's own field data keeps its keyed array
    fd->ShallowCopy(out->GetFieldData());
    fd->AddArray(copy);
    fullInput->SetFieldData(fd);

    const Frame a = Draw(scene, scene.Actor, fullActor);
    const vtkIdType uploaded = posed->GetLastUploadedPoses();
    const Frame b = Draw(scene, fullActor, scene.Actor);
    std::cout << "step " << s << ": level " << level << ", t " << time << ", " << listed << " of "
              << bones << " bones posed, " << uploaded << " uploaded (full path "
              << full->GetLastUploadedPoses() << "); leaves " << a.Leaves << " / " << b.Leaves
              << "\n";
    if (!posed->GetLastDrawPosed() || !full->GetLastDrawPosed())
    {
      std::cerr << "step " << s << ": both must be skinned\n";
      ++failures;
    }
    if (a.Colour != b.Colour || a.Depth.Z != b.Depth.Z || a.Leaves != b.Leaves || a.Leaves <= 0)
    {
      std::cerr << "step " << s << ": the image differs from the full upload's\n";
      ++failures;
    }
    if (full->GetLastUploadedPoses() != bones)
    {
      std::cerr << "step " << s << ": poses without the key must be sent whole\n";
      ++failures;
    }
    // after the first frame of a posed set, only (about) the posed bones are sent
    const bool first = s == 0 || steps[s - 1].first != level;
    if (uploaded < listed || uploaded > bones || (first && uploaded != bones))
    {
      std::cerr << "step " << s << ": " << uploaded << " poses uploaded\n";
      ++failures;
    }
    if (!first && keyed)
    {
      partial += uploaded < bones ? 1 : 0;
    }
    moved += !previous.empty() && a.Colour != previous ? 1 : 0;
    previous = a.Colour;
  }
  if (partial < 6)
  {
    std::cerr << "the frames after the first of a posed set must upload part of the table ("
              << partial << ")\n";
    ++failures;
  }
  if (moved < 10)
  {
    std::cerr << "the leaves must move from frame to frame (" << moved << ")\n";
    ++failures;
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
