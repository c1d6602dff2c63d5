// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeForestMapper groups its instances once per change of the forest, not per frame:
// renders and bounds of an unchanged forest do not group again; a vtkWindAnimator's
// output, and the same re-executed at new times (new partitions, new poses, the same geometry and
// placements) poses every frame without grouping again; a placement edited in place, a new forest
// and a changed instance count group again and move the bounds and the image.
#include "TreeForestTestHelpers.h"

#include "vtkActor.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"
#include "vtkTreeForestMapper.h"
#include "vtkWindAnimator.h"

#include "TreeRenderTiming.h" // the CLI's camera

#include <iostream>

int TestTreeForestGroupCache(int argc, char* argv[])
{
  auto tree = foresttest::SampleTree(argc, argv);
  if (!tree)
  {
    return EXIT_FAILURE;
  }
  foresttest::Checks expect;
  const double d = foresttest::Diagonal(tree);
  std::vector<foresttest::Instance> instances;
  for (int k = 0; k < 4; ++k)
  {
    const double t[3] = { 0.7 * d * (k % 2), 0.0, 0.7 * d * (k / 2) };
    foresttest::Instance in;
    in.Matrix = foresttest::Placement(1.0, 0.9 * k, t);
    instances.push_back(in);
  }
  auto forest = foresttest::MakeForest({ tree }, instances);

  foresttest::ForestView view(forest, 240, 180);
  vtkTreeForestMapper* mapper = view.Mapper;
  vtkRenderer* renderer = view.Renderer;
  vtkRenderWindow* window = view.Window;
  const double centre[3] = { 0.35 * d, 0.3 * d, 0.35 * d };
  treerender::PlaceCamera(renderer, centre, 3.5 * d);

  // Unchanged: one grouping for every render and bounds query.
  window->Render();
  expect(mapper->GetNumberOfGroupBuilds() == 1, "the first render groups once");
  double before[6];
  mapper->GetBounds(before);
  for (int frame = 0; frame < 3; ++frame)
  {
    window->Render();
    mapper->GetBounds();
  }
  expect(mapper->GetNumberOfGroupBuilds() == 1,
    "an unchanged forest is not grouped again (" +
      std::to_string(mapper->GetNumberOfGroupBuilds()) + " groupings)");
  expect(mapper->GetLastInstancesDrawn() == 4, "all 4 instances drawn");
  const std::vector<unsigned char> still = foresttest::Capture(window);

  // Animated: the wind animator re-executes each frame with new partitions and poses.
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputData(forest);
  wind->SetWindStrength(3.0);
  mapper->SetInputConnection(wind->GetOutputPort());
  wind->UpdateTimeStep(0.5);
  window->Render();
  const vtkIdType animatedBuilds = mapper->GetNumberOfGroupBuilds();
  expect(animatedBuilds == 1,
    "the animator's output (the same trees and placements, posed) is not grouped again");
  const std::vector<unsigned char> first = foresttest::Capture(window);
  vtkIdType poseUploads = mapper->GetNumberOfPoseUploads();
  std::vector<unsigned char> previous = first;
  double largest = 0.0;
  for (int frame = 1; frame <= 3; ++frame)
  {
    vtkDataObject* output = wind->GetOutputDataObject(0);
    const vtkMTimeType outputTime = output->GetMTime();
    wind->UpdateTimeStep(0.5 + 0.4 * frame);
    expect(output->GetMTime() > outputTime, "the animator re-executed");
    window->Render();
    const std::vector<unsigned char> image = foresttest::Capture(window);
    const double moved = foresttest::PixelDifference(image, previous, 40);
    largest = std::max(largest, moved);
    previous = image;
    expect(mapper->GetNumberOfPoseUploads() > poseUploads,
      "frame " + std::to_string(frame) + ": the new poses are uploaded");
    poseUploads = mapper->GetNumberOfPoseUploads();
  }
  std::cout << "animated: " << mapper->GetNumberOfGroupBuilds() - animatedBuilds
            << " groupings in 3 frames, largest change between frames " << 100.0 * largest
            << " % of pixels; against the rest pose "
            << 100.0 * foresttest::PixelDifference(first, still, 40) << " %\n";
  expect(mapper->GetNumberOfGroupBuilds() == animatedBuilds,
    "re-posed frames are not grouped again (" +
      std::to_string(mapper->GetNumberOfGroupBuilds() - animatedBuilds) + " groupings)");
  expect(largest > 0.002, "the poses move the trees from frame to frame");
  expect(mapper->GetLastInstancesDrawn() == 4, "animated: all 4 instances drawn");

  // A placement edited in place (only that tree's field data changes): grouped again, the
  // tree moves. Static data again, to see the edit itself.
  mapper->SetInputDataObject(forest);
  window->Render();
  const vtkIdType editBuilds = mapper->GetNumberOfGroupBuilds();
  mapper->GetBounds(before);
  const std::vector<unsigned char> unedited = foresttest::Capture(window);
  vtkDataArray* placement =
    forest->GetPartition(3, 0)->GetFieldData()->GetArray(treeremodel::arrays::TreePlacement);
  const double shift[3] = { 0.7 * d + 1.5 * d, 0.0, 0.7 * d };
  const std::array<double, 16> moved = foresttest::Placement(1.0, 0.9 * 3, shift);
  placement->SetTuple(0, moved.data());
  placement->Modified();
  window->Render();
  double after[6];
  mapper->GetBounds(after);
  const std::vector<unsigned char> edited = foresttest::Capture(window);
  std::cout << "edited placement: x up to " << after[1] / d << " diagonals (was " << before[1] / d
            << "); " << 100.0 * foresttest::PixelDifference(edited, unedited, 40)
            << " % of pixels changed\n";
  expect(mapper->GetNumberOfGroupBuilds() == editBuilds + 1, "an edited placement groups again");
  expect(after[1] > before[1] + 1.2 * d, "the moved tree moves the bounds");
  expect(
    foresttest::PixelDifference(edited, unedited, 40) > 0.01, "the moved tree moves the image");
  double instance[6];
  expect(mapper->GetInstanceBounds(3, instance) && instance[0] > before[1] - 0.2 * d,
    "instance 3's bounds are at its new place");

  // Fewer instances: grouped again, the counts follow.
  instances.pop_back();
  mapper->SetInputDataObject(foresttest::MakeForest({ tree }, instances));
  window->Render();
  expect(mapper->GetNumberOfGroupBuilds() == editBuilds + 2, "a new forest groups again");
  expect(mapper->GetSourceInstances(0) == 3 && mapper->GetLastInstancesDrawn() == 3,
    "the new forest's 3 instances are drawn");
  expect(mapper->GetNumberOfTableUploads() == 1, "the shared source is uploaded once");
  return expect.Ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
