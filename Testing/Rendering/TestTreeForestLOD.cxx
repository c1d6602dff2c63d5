// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeForestMapper's level of detail per instance: copies of the sample tree placed
// ever farther along the view direction generate ever fewer primitives; beyond the
// tessellation distance a tree is its base mesh, beyond the twigs' cull distance its
// trunk and limbs (levels 0-1) only; a tree behind the camera is not drawn; the one
// instanced draw generates what the instances drawn one by one generate.
#include "TreeForestTestHelpers.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkMath.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"
#include "vtkTreeForestMapper.h"

#include <iostream>

int TestTreeForestLOD(int argc, char* argv[])
{
  auto tree = foresttest::SampleTree(argc, argv);
  if (!tree)
  {
    return EXIT_FAILURE;
  }
  foresttest::Checks expect;
  const double d = foresttest::Diagonal(tree);
  double b[6];
  tree->GetBounds(b);
  const double centre[3] = { 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]) };
  vtkIdType trunkAndLimbs = 0;
  vtkDataArray* level = tree->GetCellData()->GetArray(treeremodel::arrays::Level);
  for (vtkIdType c = 0; c < tree->GetNumberOfCells(); ++c)
  {
    trunkAndLimbs += level->GetComponent(c, 0) <= 1.0 ? 1 : 0;
  }

  // The camera looks at the first tree from 1.2 diagonals; tree k sits k diagonals
  // farther along the view direction, the last one behind the camera.
  const double eye[3] = { centre[0] + 0.3 * d, centre[1] + 0.2 * d, centre[2] + 1.1 * d };
  double dir[3] = { centre[0] - eye[0], centre[1] - eye[1], centre[2] - eye[2] };
  vtkMath::Normalize(dir);
  const int trees = 8;
  std::vector<foresttest::Instance> instances;
  for (int k = 0; k < trees; ++k)
  {
    const double along = k == trees - 1 ? -3.0 * d : 1.0 * d * k;
    const double t[3] = { along * dir[0], along * dir[1], along * dir[2] };
    foresttest::Instance in;
    in.Matrix = foresttest::Placement(1.0, 0.4 * k, t);
    instances.push_back(in);
  }
  // an instance turned about its own centre keeps its distance: rotate about the centre
  for (auto& in : instances)
  {
    vtkNew<vtkMatrix4x4> m;
    m->DeepCopy(in.Matrix.data());
    double c[4] = { centre[0], centre[1], centre[2], 1.0 }, moved[4];
    m->MultiplyPoint(c, moved);
    for (int i = 0; i < 3; ++i)
    {
      // R c + t' = c + t
      double& t = in.Matrix[static_cast<std::size_t>(4 * i + 3)];
      t = c[i] + 2.0 * t - moved[i];
    }
  }
  foresttest::ForestView view(foresttest::MakeForest({ tree }, instances), 200, 160, false);
  vtkTreeForestMapper* mapper = view.Mapper;
  vtkRenderWindow* window = view.Window;
  vtkCamera* camera = view.Renderer->GetActiveCamera();
  camera->SetFocalPoint(centre[0], centre[1], centre[2]);
  camera->SetPosition(eye[0], eye[1], eye[2]);
  camera->SetViewUp(0.0, 1.0, 0.0);
  camera->SetClippingRange(0.01 * d, 40.0 * d);
  const double twigCull = 5.5 * d;
  mapper->SetLevelCullDistance(2, twigCull);
  mapper->SetLevelCullDistance(3, twigCull);
  mapper->SetLevelCullDistance(4, twigCull);
  mapper->SetLevelCullDistance(5, twigCull);
  mapper->PerInstanceStatisticsOn();
  window->Render();

  // default MaxTessellationDistance: 3 diagonals of the source tree
  const double start = 3.0 * d;
  vtkIdType previous = -1;
  for (int k = 0; k < trees; ++k)
  {
    const vtkIdType p = mapper->GetLastInstancePrimitivesGenerated(k);
    const double distance = vtkMath::Distance2BetweenPoints(centre, eye) > 0.0
      ? std::sqrt(vtkMath::Distance2BetweenPoints(centre, eye)) + 1.0 * d * k
      : 0.0; // from the eye to the tree's centre
    std::cout << "tree " << k << " at "
              << (k == trees - 1 ? std::string("the back of the camera")
                                 : std::to_string(distance / d) + " diagonals")
              << ": " << p << " primitives\n";
    if (k == trees - 1)
    {
      expect(p == 0, "the tree behind the camera is not drawn");
      continue;
    }
    expect(previous < 0 || p <= previous,
      "primitives fall with distance (tree " + std::to_string(k) + ")");
    if (distance - 0.5 * d > start && distance + 0.5 * d < twigCull)
    {
      expect(p == tree->GetNumberOfCells(), "beyond the tessellation distance: the base mesh");
    }
    if (distance - 0.5 * d > twigCull)
    {
      expect(p == trunkAndLimbs,
        "beyond the twigs' cull distance: levels 0-1 only (" + std::to_string(trunkAndLimbs) + ")");
    }
    previous = p;
  }
  expect(mapper->GetLastInstancePrimitivesGenerated(0) >
      4 * mapper->GetLastInstancePrimitivesGenerated(trees - 2),
    "the nearest tree is refined far more than the farthest");
  expect(mapper->GetLastInstancesDrawn() == trees - 1, "every tree but the one behind is drawn");
  vtkIdType sum = 0;
  for (int k = 0; k < trees; ++k)
  {
    sum += mapper->GetLastInstancePrimitivesGenerated(k);
  }
  mapper->PerInstanceStatisticsOff();
  window->Render();
  std::cout << "instanced: " << mapper->GetLastPrimitivesGenerated() << " primitives, one by one "
            << sum << "\n";
  expect(mapper->GetLastPrimitivesGenerated() == sum, "instanced = the sum of the instances");
  expect(mapper->GetLastInstancesDrawn() == trees - 1, "instanced: the one behind not drawn");
  expect(mapper->GetNumberOfTableUploads() == 1, "one table upload for one source tree");

  // Bad blocks: a placement of 15 components, a non-polydata partition. Each is an
  // error naming its block, once; the other trees are drawn.
  auto bad = foresttest::MakeForest({ tree }, instances);
  vtkPolyData* second = vtkPolyData::SafeDownCast(bad->GetPartition(1, 0));
  vtkNew<vtkDoubleArray> wrong;
  wrong->SetName(treeremodel::arrays::TreePlacement);
  wrong->SetNumberOfComponents(15);
  wrong->InsertNextTuple(std::vector<double>(15, 1.0).data());
  second->GetFieldData()->AddArray(wrong);
  vtkNew<vtkImageData> image;
  bad->GetPartitionedDataSet(2)->SetPartition(0, image);
  vtkNew<foresttest::ErrorCollector> errors;
  mapper->AddObserver(vtkCommand::ErrorEvent, errors);
  mapper->SetInputDataObject(bad);
  window->Render();
  window->Render();
  std::cout << "errors:" << errors->Text << "\n";
  expect(errors->Count == 2, "two errors, each once (got " + std::to_string(errors->Count) + ")");
  expect(errors->Text.find("forest block 1 (source-0): TreePlacement") != std::string::npos,
    "the placement error names its block");
  expect(errors->Text.find("forest block 2") != std::string::npos &&
      errors->Text.find("vtkImageData") != std::string::npos,
    "the partition error names its block and type");
  expect(mapper->GetLastInstancesDrawn() == trees - 3, "the other trees are drawn");
  return expect.Ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
