// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeForestMapper refuses placements that scale unevenly or shear (its normals and
// culling assume a rotation, a uniform scale and a translation): each is an error naming
// its block, once, and is not drawn; the other trees, a uniformly scaled and turned one
// among them, are drawn.
#include "TreeForestTestHelpers.h"

#include "vtkActor.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"
#include "vtkTreeForestMapper.h"

#include "TreeRenderTiming.h" // the CLI's camera

#include <iostream>

int TestTreeForestBadScale(int argc, char* argv[])
{
  auto tree = foresttest::SampleTree(argc, argv);
  if (!tree)
  {
    return EXIT_FAILURE;
  }
  foresttest::Checks expect;
  const double d = foresttest::Diagonal(tree);
  // 0: as it is; 1: three times as tall; 2: sheared; 3: 1.7 times its size, turned (accepted);
  // 4: scaled by 1 + 1e-9 unevenly (rounding, accepted).
  std::vector<foresttest::Instance> instances(5);
  for (int k = 0; k < 5; ++k)
  {
    const double t[3] = { 0.8 * d * k, 0.0, 0.0 };
    instances[static_cast<std::size_t>(k)].Matrix =
      foresttest::Placement(k == 3 ? 1.7 : 1.0, k == 3 ? 0.8 : 0.0, t);
  }
  instances[1].Matrix[5] = 3.0;         // y scaled by 3
  instances[2].Matrix[1] = 0.5;         // x += 0.5 y
  instances[4].Matrix[0] *= 1.0 + 1e-9; // within rounding
  auto forest = foresttest::MakeForest({ tree }, instances);
  // block 2 as a subset of a larger forest would number it: its own id is named
  vtkDataArray* id =
    forest->GetPartition(2, 0)->GetFieldData()->GetArray(treeremodel::arrays::ForestTreeId);
  id->SetTuple1(0, 17.0);

  foresttest::ForestView view(forest, 240, 120, false);
  vtkTreeForestMapper* mapper = view.Mapper;
  vtkRenderer* renderer = view.Renderer;
  vtkRenderWindow* window = view.Window;
  vtkNew<foresttest::ErrorCollector> errors;
  mapper->AddObserver(vtkCommand::ErrorEvent, errors);
  const double centre[3] = { 1.8 * d, 0.4 * d, 0.0 };
  treerender::PlaceCamera(renderer, centre, 4.0 * d);
  window->Render();
  window->Render();

  std::cout << "errors:" << errors->Text << "\n";
  expect(errors->Count == 2, "two errors, each once (got " + std::to_string(errors->Count) + ")");
  expect(errors->Text.find("forest block 1 (source-0): TreePlacement scales unevenly or shears") !=
      std::string::npos,
    "the uneven scale's error names block 1");
  expect(errors->Text.find("forest block 2 (source-0, ForestTreeId 17): TreePlacement scales "
                           "unevenly or shears") != std::string::npos,
    "the shear's error names block 2 and its ForestTreeId");
  expect(
    errors->Text.find("lengths 1, 3, 1") != std::string::npos, "the error gives the axes' lengths");
  expect(mapper->GetLastInstancesDrawn() == 3, "the other 3 trees are drawn");
  std::cout << mapper->GetLastPrimitivesGenerated() << " primitives, " << tree->GetNumberOfCells()
            << " base triangles a tree\n";
  expect(mapper->GetLastPrimitivesGenerated() >= 3 * tree->GetNumberOfCells(),
    "the other trees generate primitives");
  double b[6];
  expect(!mapper->GetInstanceBounds(1, b) && !mapper->GetInstanceBounds(2, b),
    "the refused blocks have no bounds");
  expect(mapper->GetInstanceBounds(3, b) && mapper->GetInstanceBounds(4, b),
    "the uniform scale and the rounding are accepted");
  double bounds[6], rest[6];
  mapper->GetBounds(bounds);
  tree->GetBounds(rest);
  expect(bounds[3] < 1.9 * rest[3] + 0.2 * d, "the three times taller tree is not in the bounds");
  return expect.Ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
