// SPDX-License-Identifier: BSD-3-Clause
// GL_PRIMITIVES_GENERATED of vtkTreeTessellationMapper falls monotonically as the
// viewer moves away; beyond TessellationStartDistance every face is drawn once;
// a level cull distance removes that level's faces.
#include "TreeTessellationTestHelpers.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"

#include <iostream>
#include <vector>

int TestTreeTessellationPrimitives(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 120, 150))
  {
    return EXIT_FAILURE;
  }
  const vtkIdType baseTriangles = scene.Remodeler->GetOutput()->GetNumberOfCells();
  const double h = scene.Height;
  scene.Mapper->SetMaxTessellationDistance(3.0 * h);
  scene.Mapper->SetTessellationStartDistance(2.5 * h);

  int failures = 0;
  std::vector<vtkIdType> counts;
  const double factors[] = { 0.2, 0.4, 0.8, 1.4, 2.0, 2.6, 4.0 };
  for (double f : factors)
  {
    treetest::PlaceCamera(scene, scene.Centre, f * h);
    scene.Window->Render();
    const vtkIdType n = scene.Mapper->GetLastPrimitivesGenerated();
    std::cout << "distance " << f << " x tree size: " << n << " primitives\n";
    if (!scene.Mapper->GetLastDrawTessellated())
    {
      std::cerr << "  not tessellated\n";
      ++failures;
    }
    counts.push_back(n);
  }
  for (std::size_t i = 1; i < counts.size(); ++i)
  {
    if (counts[i] > counts[i - 1])
    {
      std::cerr << "primitives rose from " << counts[i - 1] << " to " << counts[i]
                << " moving away\n";
      ++failures;
    }
  }
  if (counts.front() <= 2 * baseTriangles)
  {
    std::cerr << "close up, " << counts.front() << " primitives: the base mesh has "
              << baseTriangles << ", tessellation did not refine\n";
    ++failures;
  }
  // beyond the start distance (2.6 and 4.0) every face is drawn unrefined
  if (counts[counts.size() - 1] != baseTriangles || counts[counts.size() - 2] != baseTriangles)
  {
    std::cerr << "beyond TessellationStartDistance expected " << baseTriangles << " primitives\n";
    ++failures;
  }

  // culling the finest level (3) beyond 3 x the tree size removes its faces at 4 x
  vtkIdType levelThree = 0;
  vtkDataArray* level = scene.Remodeler->GetOutput()->GetCellData()->GetArray("Level");
  for (vtkIdType c = 0; c < baseTriangles; ++c)
  {
    levelThree += level->GetComponent(c, 0) == 3 ? 1 : 0;
  }
  scene.Mapper->SetLevelCullDistance(3, 3.0 * h);
  scene.Window->Render();
  const vtkIdType culled = scene.Mapper->GetLastPrimitivesGenerated();
  std::cout << "level 3 culled: " << culled << " primitives (" << levelThree << " level-3 faces)\n";
  if (levelThree == 0 || culled != baseTriangles - levelThree)
  {
    std::cerr << "expected " << baseTriangles - levelThree << " primitives with level 3 culled\n";
    ++failures;
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
