// SPDX-License-Identifier: BSD-3-Clause
// With Tessellation off, vtkTreeTessellationMapper draws the base mesh through the
// standard vtkOpenGLPolyDataMapper path: one primitive per base triangle. Switching
// it back on tessellates again; an input without the skinning arrays falls back.
#include "TreeTessellationTestHelpers.h"

#include "vtkPolyData.h"

#include <iostream>

int TestTreeTessellationFallback(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 120, 150))
  {
    return EXIT_FAILURE;
  }
  const vtkIdType baseTriangles = scene.Remodeler->GetOutput()->GetNumberOfCells();
  treetest::PlaceCamera(scene, scene.Centre, 0.5 * scene.Height);
  int failures = 0;

  scene.Mapper->TessellationOff();
  scene.Window->Render();
  std::cout << "tessellation off: " << scene.Mapper->GetLastPrimitivesGenerated() << " primitives, "
            << baseTriangles << " base triangles\n";
  if (scene.Mapper->GetLastDrawTessellated() ||
    scene.Mapper->GetLastPrimitivesGenerated() != baseTriangles)
  {
    std::cerr << "the standard path should draw the base triangles\n";
    ++failures;
  }

  scene.Mapper->TessellationOn();
  scene.Window->Render();
  std::cout << "tessellation on: " << scene.Mapper->GetLastPrimitivesGenerated() << " primitives\n";
  if (!scene.Mapper->GetLastDrawTessellated() ||
    scene.Mapper->GetLastPrimitivesGenerated() <= baseTriangles)
  {
    std::cerr << "switching tessellation back on should refine again\n";
    ++failures;
  }

  // A plain mesh (no bone tables) is drawn as it is, with a warning.
  vtkNew<vtkPolyData> plain;
  plain->SetPoints(scene.Remodeler->GetOutput()->GetPoints());
  plain->SetPolys(scene.Remodeler->GetOutput()->GetPolys());
  scene.Mapper->SetInputData(plain);
  scene.Window->Render();
  std::cout << "plain mesh: " << scene.Mapper->GetLastPrimitivesGenerated() << " primitives\n";
  if (scene.Mapper->GetLastDrawTessellated() ||
    scene.Mapper->GetLastPrimitivesGenerated() != baseTriangles)
  {
    std::cerr << "an input without skinning arrays should fall back to the base mesh\n";
    ++failures;
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
