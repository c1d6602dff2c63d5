// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeForestMapper's leaves (issue 18): four instances of the sample tree with its leaves,
// posed by the wind, fluttering, thinned and culled with distance, against the same trees
// drawn by one vtkTreeTessellationMapper and one vtkTreeLeafMapper (after vtkLeafFlutter at
// the instance's phase) each with the placement as actor matrix: the same pixels and the
// same leaves drawn, instance by instance. Then: one leaf upload for the four, a far instance
// drawing fewer leaves, an instance outside the view drawing none, leaves moving with the
// wind and with the flutter alone, DrawLeaves off, and leaves that do not fit their tree.
#include "TreeForestTestHelpers.h"

#include "vtkActor.h"
#include "vtkLeafFlutter.h"
#include "vtkMath.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTreeForestMapper.h"
#include "vtkTreeLeafMapper.h"
#include "vtkTreeTessellationMapper.h"
#include "vtkUnsignedCharArray.h"
#include "vtkWindAnimator.h"

#include "TreeRenderTiming.h" // the CLI's camera

#include <iostream>

namespace
{
/// Leaf-green pixels of an image of foresttest::Capture.
std::vector<char> Green(const std::vector<unsigned char>& rgb)
{
  std::vector<char> mask(rgb.size() / 3);
  for (std::size_t i = 0; i < mask.size(); ++i)
  {
    const unsigned char* p = &rgb[3 * i];
    mask[i] = p[1] > p[0] + 20 && p[1] > p[2] + 20 ? 1 : 0;
  }
  return mask;
}

std::size_t CountOf(const std::vector<char>& m)
{
  return static_cast<std::size_t>(std::count(m.begin(), m.end(), 1));
}

std::size_t Changed(const std::vector<char>& a, const std::vector<char>& b)
{
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
  {
    n += a[i] != b[i] ? 1 : 0;
  }
  return n;
}

/// The sample tree's bark and leaves (vtkTreeRemodeler's ports 0 and 2).
bool SampleWithLeaves(int argc,
  char* argv[],
  vtkSmartPointer<vtkPolyData>& bark,
  vtkSmartPointer<vtkPolyData>& leaves)
{
  return foresttest::RemodelWithLeaves(
    std::string(foresttest::TestingOf(argc, argv)->GetDataRoot()) + "/sample-tree.obj",
    bark,
    leaves);
}
}

int TestTreeForestLeaves(int argc, char* argv[])
{
  vtkSmartPointer<vtkPolyData> bark, leaves;
  if (!SampleWithLeaves(argc, argv, bark, leaves))
  {
    std::cerr << "the sample tree and its leaves did not go through the pipeline\n";
    return EXIT_FAILURE;
  }
  foresttest::Checks expect;
  const double d = foresttest::Diagonal(bark);
  double b[6];
  bark->GetBounds(b);
  // three near instances, one far behind them (from the camera)
  const double spots[4][5] = { // x, z (diagonals), scale, angle
    { 0.0, 0.0, 1.0, 0.0 },
    { 0.7, 0.2, 0.8, 1.3 },
    { -0.6, -0.3, 1.1, 2.5 },
    { 0.3, -5.0, 1.0, 4.0 }
  };
  std::vector<foresttest::Instance> instances;
  for (const auto& spot : spots)
  {
    foresttest::Instance in;
    const double s = spot[2];
    const double t[3] = {
      spot[0] * d - s * 0.5 * (b[0] + b[1]), -s * b[2], spot[1] * d - s * 0.5 * (b[4] + b[5])
    };
    in.Matrix = foresttest::Placement(s, spot[3], t);
    instances.push_back(in);
  }
  auto barkForest = foresttest::MakeForest({ bark }, instances);
  auto leafForest = foresttest::MakeForest({ leaves }, instances);

  // the bark posed by the wind at 0.4 s (a BonePose per instance, the gust front's times)
  const double time = 0.4, strength = 3.0;
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputDataObject(barkForest);
  wind->SetWindStrength(strength);
  wind->SetWindDirection(1.0, 0.0, 0.0);
  wind->UpdateTimeStep(time);
  auto posed = vtkSmartPointer<vtkPartitionedDataSetCollection>::New();
  posed->ShallowCopy(wind->GetOutputDataObject(0));
  posed->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), time);

  foresttest::ForestView view(posed, 320, 240);
  vtkTreeForestMapper* forest = view.Mapper;
  vtkRenderer* renderer = view.Renderer;
  vtkRenderWindow* window = view.Window;
  forest->SetLeavesData(leafForest);
  const double cull = 7.0 * d, thin = 1.5 * d; // the far instance loses some twigs
  for (int level = 2; level < 6; ++level)
  {
    forest->SetLevelCullDistance(level, cull);
  }
  forest->SetLeafThinningStartDistance(thin);
  forest->SetLeafFlutterStrength(strength);

  // the same trees, one bark mapper and one leaf mapper each
  std::vector<vtkSmartPointer<vtkTreeLeafMapper>> leafMappers;
  std::vector<vtkSmartPointer<vtkActor>> actors;
  std::vector<vtkSmartPointer<vtkLeafFlutter>> flutters;
  for (std::size_t i = 0; i < instances.size(); ++i)
  {
    vtkNew<vtkMatrix4x4> m;
    m->DeepCopy(instances[i].Matrix.data());
    auto* tree = vtkPolyData::SafeDownCast(posed->GetPartition(static_cast<unsigned int>(i), 0));
    auto barkMapper = vtkSmartPointer<vtkTreeTessellationMapper>::New();
    barkMapper->SetInputData(tree);
    barkMapper->ScalarVisibilityOff();
    for (int level = 2; level < 6; ++level)
    {
      barkMapper->SetLevelCullDistance(level, cull);
    }
    auto barkActor = vtkSmartPointer<vtkActor>::New();
    barkActor->SetMapper(barkMapper);
    barkActor->SetUserMatrix(m);
    foresttest::StyleBark(barkActor);
    // the leaves with their bark's poses, fluttered at the instance's phase
    vtkNew<vtkPolyData> own;
    own->ShallowCopy(leaves);
    vtkNew<vtkFieldData> fd;
    fd->ShallowCopy(leaves->GetFieldData());
    fd->AddArray(tree->GetFieldData()->GetArray(treeremodel::arrays::BonePose));
    own->SetFieldData(fd);
    auto flutter = vtkSmartPointer<vtkLeafFlutter>::New();
    flutter->SetInputData(own);
    flutter->SetWindStrength(strength);
    flutter->SetTime(time +
      vtkTreeForestMapper::GetInstanceFlutterPhase(static_cast<vtkIdType>(i)) /
        (2.0 * vtkMath::Pi() * flutter->GetFrequency()));
    auto leafMapper = vtkSmartPointer<vtkTreeLeafMapper>::New();
    leafMapper->SetInputConnection(flutter->GetOutputPort());
    leafMapper->ScalarVisibilityOff();
    leafMapper->SetThinningStartDistance(thin);
    leafMapper->CopyLevelCullDistances(barkMapper);
    auto leafActor = vtkSmartPointer<vtkActor>::New();
    leafActor->SetMapper(leafMapper);
    leafActor->SetUserMatrix(m);
    vtkTreeLeafMapper::SetUpLeafActor(leafActor, nullptr);
    for (vtkActor* a : { barkActor.Get(), leafActor.Get() })
    {
      a->VisibilityOff();
      renderer->AddActor(a);
      actors.push_back(a);
    }
    leafMappers.push_back(leafMapper);
    flutters.push_back(flutter);
  }
  const double centre[3] = { 0.05 * d, 0.35 * d, -0.05 * d };
  treerender::PlaceCamera(renderer, centre, 2.2 * d);

  window->Render();
  const std::vector<unsigned char> instanced = foresttest::Capture(window);
  std::vector<vtkIdType> forestLeaves;
  for (vtkIdType i = 0; i < 4; ++i)
  {
    forestLeaves.push_back(forest->GetLastInstanceLeavesDrawn(i));
  }
  const vtkIdType forestTotal = forest->GetLastLeavesDrawn();
  expect(forest->GetLastDrawTessellated(), "the forest was tessellated");
  expect(forest->GetNumberOfLeafGeometries() == 1, "the four instances share one leaf upload");
  expect(forest->GetLastLeafInstancesDrawn() == 4, "every instance drew its leaves");
  expect(
    forest->GetNumberOfSourceTrees() == 1 && forest->GetLastSourceLeavesDrawn(0) == forestTotal,
    "the source's leaves are the sum");

  view.Actor->VisibilityOff();
  for (auto& a : actors)
  {
    a->VisibilityOn();
  }
  window->Render();
  const std::vector<unsigned char> separate = foresttest::Capture(window);
  vtkIdType separateTotal = 0;
  for (std::size_t i = 0; i < leafMappers.size(); ++i)
  {
    const vtkIdType n = leafMappers[i]->GetLastDrawnLeafCount();
    separateTotal += n;
    std::cout << "instance " << i << ": leaves drawn, forest " << forestLeaves[i] << ", separate "
              << n << "\n";
    expect(forestLeaves[i] == n,
      "instance " + std::to_string(i) + " draws the leaves its own leaf mapper draws");
  }
  const double difference = foresttest::PixelDifference(instanced, separate, 40);
  const std::size_t green = CountOf(Green(instanced));
  std::cout << "leaves drawn: forest " << forestTotal << ", separate " << separateTotal
            << " of 4 x " << leaves->GetNumberOfCells() << " cells; " << green
            << " leaf pixels; pixels differing: " << 100.0 * difference << " %\n";
  expect(green > 300, "the leaves cover the view"); // the sample tree's 82 leaves, 4 times
  expect(
    Changed(Green(instanced), Green(separate)) < green / 50, "the leaves are where theirs are");
  expect(difference < 0.005, "the forest's image equals the separate mappers' image");
  expect(forestLeaves[3] > 0 && forestLeaves[3] < forestLeaves[0] / 2,
    "the far instance draws far fewer leaves (thinned)");
  for (auto& a : actors)
  {
    a->VisibilityOff();
  }
  view.Actor->VisibilityOn();

  // An instance out of the view is culled whole: bark and leaves.
  std::vector<foresttest::Instance> aside = instances;
  aside[3].Matrix[3] += 30.0 * d;
  forest->SetInputDataObject(foresttest::MakeForest({ bark }, aside));
  forest->SetLeavesData(foresttest::MakeForest({ leaves }, aside));
  window->Render();
  expect(forest->GetLastInstancesDrawn() == 3, "the instance out of view is culled");
  expect(forest->GetLastLeafInstancesDrawn() == 3 && forest->GetLastInstanceLeavesDrawn(3) == -1,
    "its leaves are not drawn");
  expect(forest->GetLastInstanceLeavesDrawn(0) > 0, "the others' are");

  // The wind moves the leaves; the flutter alone moves them too; no flutter, no move.
  forest->SetInputConnection(wind->GetOutputPort());
  forest->SetLeavesData(leafForest);
  auto greenAt = [&](double t)
  {
    wind->UpdateTimeStep(t);
    window->Render();
    return Green(foresttest::Capture(window));
  };
  const std::vector<char> at0 = greenAt(0.0), at05 = greenAt(0.5);
  std::cout << "wind: " << Changed(at0, at05) << " leaf pixels changed over 0.5 s of "
            << CountOf(at0) << "\n";
  expect(Changed(at0, at05) > CountOf(at0) / 10, "the leaves move with the wind");
  forest->SetInputDataObject(barkForest); // still bark: no time, LeafFlutterTime
  auto greenFlutter = [&](double t)
  {
    forest->SetLeafFlutterTime(t);
    window->Render();
    return Green(foresttest::Capture(window));
  };
  const std::vector<char> f0 = greenFlutter(0.0), f1 = greenFlutter(0.15);
  std::cout << "flutter: " << Changed(f0, f1) << " leaf pixels changed over 0.15 s\n";
  expect(Changed(f0, f1) > CountOf(f0) / 50, "the flutter moves the leaves");
  forest->SetLeafFlutterStrength(0.0);
  const std::vector<char> s0 = greenFlutter(0.0), s1 = greenFlutter(0.15);
  expect(Changed(s0, s1) == 0, "without flutter still bark keeps still leaves");

  // DrawLeaves off: the bark only.
  forest->DrawLeavesOff();
  window->Render();
  expect(forest->GetLastLeavesDrawn() == 0 && CountOf(Green(foresttest::Capture(window))) == 0,
    "DrawLeaves off draws no leaves");
  forest->DrawLeavesOn();

  // Leaves that do not fit their tree (another bone table): an error naming the block; the
  // other instances' leaves and every bark are drawn.
  auto bad = foresttest::MakeForest({ leaves }, instances);
  auto* badLeaves = vtkPolyData::SafeDownCast(bad->GetPartition(1, 0));
  vtkNew<vtkFieldData> badFields;
  badFields->DeepCopy(badLeaves->GetFieldData());
  vtkDataArray* starts = badFields->GetArray(treeremodel::arrays::BoneStart);
  starts->SetNumberOfTuples(starts->GetNumberOfTuples() - 1);
  badLeaves->SetFieldData(badFields);
  vtkNew<foresttest::ErrorCollector> errors;
  forest->AddObserver(vtkCommand::ErrorEvent, errors);
  forest->SetLeavesData(bad);
  window->Render();
  std::cout << "errors:" << errors->Text << "\n";
  expect(errors->Count == 1 && errors->Text.find("forest block 1") != std::string::npos,
    "one error naming the leaves' block");
  expect(forest->GetLastInstancesDrawn() == 4 && forest->GetLastLeafInstancesDrawn() == 3 &&
      forest->GetLastInstanceLeavesDrawn(1) == -1,
    "the bark and the other leaves are drawn");
  window->Render();
  expect(errors->Count == 1, "reported once");
  return expect.Ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
