// SPDX-License-Identifier: BSD-3-Clause
// The mapper draws the same tree whatever its units: the sample tree scaled by 2^66
// (about 7e19) and 2^-50 (about 9e-16) gives the unit tree's primitive count and,
// pixel for pixel, its image. Without the mapper's model scale, float squares of
// eye distances overflow at the first (no refinement, black normals) and the default
// distances were clamped at the second (more primitives).
#include "TreeTessellationTestHelpers.h"

#include "vtkUnsignedCharArray.h"

#include <cmath>
#include <iostream>
#include <vector>

namespace
{
struct Frame
{
  vtkIdType Primitives = -1;
  bool Tessellated = false;
  std::vector<unsigned char> Rgb;
};

bool Draw(int argc, char* argv[], double modelScale, Frame& frame)
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 120, 150, modelScale))
  {
    return false;
  }
  scene.Mapper->SetDisplacementScale(0.3); // displacement and its fade take part too
  treetest::PlaceCamera(scene, scene.Centre, 1.5 * scene.Height);
  scene.Window->Render();
  frame.Primitives = scene.Mapper->GetLastPrimitivesGenerated();
  frame.Tessellated = scene.Mapper->GetLastDrawTessellated();
  vtkNew<vtkUnsignedCharArray> pixels;
  scene.Window->GetPixelData(0, 0, 119, 149, 0, pixels);
  frame.Rgb.assign(pixels->GetPointer(0), pixels->GetPointer(0) + pixels->GetNumberOfValues());
  return true;
}
}

int TestTreeTessellationScale(int argc, char* argv[])
{
  Frame unit;
  if (!Draw(argc, argv, 1.0, unit) || !unit.Tessellated)
  {
    std::cerr << "the unit-size tree was not tessellated\n";
    return EXIT_FAILURE;
  }
  std::size_t treePixels = 0;
  for (std::size_t i = 0; i < unit.Rgb.size(); i += 3)
  {
    treePixels += (unit.Rgb[i] + unit.Rgb[i + 1] + unit.Rgb[i + 2] < 3 * 250) ? 1 : 0;
  }
  std::cout << "unit size: " << unit.Primitives << " primitives, " << treePixels
            << " tree pixels\n";

  int failures = 0;
  for (const double scale : { std::ldexp(1.0, 66), std::ldexp(1.0, -50) })
  {
    Frame scaled;
    if (!Draw(argc, argv, scale, scaled))
    {
      std::cerr << "scale " << scale << ": the tree did not go through the pipeline\n";
      ++failures;
      continue;
    }
    // pixels whose colour differs by more than a rounding step
    std::size_t differing = 0;
    for (std::size_t i = 0; i < unit.Rgb.size() && i < scaled.Rgb.size(); i += 3)
    {
      int d = 0;
      for (int c = 0; c < 3; ++c)
      {
        d = std::max(d, std::abs(int(unit.Rgb[i + c]) - int(scaled.Rgb[i + c])));
      }
      differing += d > 8 ? 1 : 0;
    }
    std::cout << "scale " << scale << ": " << scaled.Primitives << " primitives, " << differing
              << " pixels differ\n";
    if (!scaled.Tessellated || scaled.Primitives != unit.Primitives)
    {
      std::cerr << "  expected " << unit.Primitives << " tessellated primitives\n";
      ++failures;
    }
    if (scaled.Rgb.size() != unit.Rgb.size() || differing > treePixels / 100)
    {
      std::cerr << "  the image differs from the unit-size tree's in more than 1% of its "
                << treePixels << " tree pixels\n";
      ++failures;
    }
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
