// SPDX-License-Identifier: BSD-3-Clause
// Shared set-up of the tessellation mapper tests: the sample tree through the whole
// pipeline, a small window, and a camera at a given distance from the tree.
#ifndef TreeTessellationTestHelpers_h
#define TreeTessellationTestHelpers_h

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRegressionTestImage.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkTesting.h"
#include "vtkTreeRemodeler.h"
#include "vtkTreeTessellationMapper.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXfrogReader.h"

#include "TreeRenderTiming.h" // the CLI's camera, shared

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace treetest
{
struct Scene
{
  vtkSmartPointer<vtkTesting> Testing; // the test's arguments (data folder, baseline)
  // The remodelled tree: its output is vtkSkinWeighter's, the mapper's input.
  vtkSmartPointer<vtkTreeRemodeler> Remodeler;
  vtkSmartPointer<vtkTreeTessellationMapper> Mapper;
  vtkSmartPointer<vtkActor> Actor;
  vtkSmartPointer<vtkRenderer> Renderer;
  vtkSmartPointer<vtkRenderWindow> Window;
  double Centre[3] = { 0.0, 0.0, 0.0 };
  double Height = 1.0;
};

/// Reads the sample tree, scaled by `modelScale` about the origin (1: as it is), and
/// runs it through the pipeline; false if that fails.
inline bool BuildScene(Scene& scene,
  vtkTesting* testing,
  int width = 240,
  int height = 300,
  double modelScale = 1.0)
{
  const std::string sample = std::string(testing->GetDataRoot()) + "/sample-tree.obj";
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(sample.c_str());
  if (modelScale != 1.0)
  {
    // The tree's units are in its text: the reader's section tables, not only its
    // points, carry them. A copy with every `v` scaled goes to the temporary folder.
    std::ifstream in(sample);
    const std::string copy = std::string(testing->GetTempDirectory()) + "/sample-tree-scaled.obj";
    std::ofstream out(copy);
    std::string line;
    while (std::getline(in, line))
    {
      double x, y, z;
      if (line.compare(0, 2, "v ") == 0 &&
        std::sscanf(line.c_str() + 2, "%lf %lf %lf", &x, &y, &z) == 3)
      {
        char scaled[128];
        std::snprintf(scaled,
          sizeof(scaled),
          "v %.17g %.17g %.17g",
          modelScale * x,
          modelScale * y,
          modelScale * z);
        line = scaled;
      }
      out << line << "\n";
    }
    if (!in.eof() || !out)
    {
      return false;
    }
    reader->SetFileName(copy.c_str());
  }
  scene.Remodeler = vtkSmartPointer<vtkTreeRemodeler>::New();
  scene.Remodeler->SetInputConnection(reader->GetOutputPort());
  scene.Remodeler->Update();
  vtkPolyData* mesh = scene.Remodeler->GetOutput();
  if (mesh->GetNumberOfCells() == 0)
  {
    return false;
  }
  double b[6];
  mesh->GetBounds(b);
  for (int i = 0; i < 3; ++i)
  {
    scene.Centre[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
  }
  scene.Height = std::sqrt(
    (b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));

  scene.Mapper = vtkSmartPointer<vtkTreeTessellationMapper>::New();
  scene.Mapper->SetInputConnection(scene.Remodeler->GetOutputPort());
  scene.Mapper->ScalarVisibilityOff();
  scene.Actor = vtkSmartPointer<vtkActor>::New();
  scene.Actor->SetMapper(scene.Mapper);
  scene.Actor->GetProperty()->SetColor(0.55, 0.40, 0.28); // bark brown
  scene.Actor->GetProperty()->SetAmbient(0.15);
  scene.Actor->GetProperty()->SetDiffuse(0.85);
  scene.Actor->GetProperty()->SetSpecular(0.1);

  scene.Renderer = vtkSmartPointer<vtkRenderer>::New();
  scene.Renderer->AddActor(scene.Actor);
  scene.Renderer->SetBackground(1.0, 1.0, 1.0);
  scene.Window = vtkSmartPointer<vtkRenderWindow>::New();
  scene.Window->SetSize(width, height);
  scene.Window->SetMultiSamples(0);
  scene.Window->AddRenderer(scene.Renderer);
  return true;
}

/// BuildScene with a vtkTesting made from the test's arguments; says why on failure.
inline bool StartScene(Scene& scene,
  int argc,
  char* argv[],
  int width = 240,
  int height = 300,
  double modelScale = 1.0)
{
  scene.Testing = vtkSmartPointer<vtkTesting>::New();
  for (int i = 0; i < argc; ++i)
  {
    scene.Testing->AddArgument(argv[i]);
  }
  if (!BuildScene(scene, scene.Testing, width, height, modelScale))
  {
    std::cerr << "the sample tree did not go through the pipeline\n";
    return false;
  }
  return true;
}

/// Camera looking at `target` from `distance` away, slightly from above and the side:
/// the camera of `tree-remodel render` and the benchmarks.
inline void PlaceCamera(Scene& scene, const double target[3], double distance)
{
  treerender::PlaceCamera(scene.Renderer, target, distance);
}

/// The regression-image tests' common path: the sample tree through the pipeline,
/// `configure` (culling, camera...) applied to the scene, one render that must
/// tessellate, then the image compared with its baseline.
template<typename Configure>
int RenderAndCompare(int argc, char* argv[], Configure configure, bool expectPosed = false)
{
  Scene scene;
  if (!StartScene(scene, argc, argv))
  {
    return EXIT_FAILURE;
  }
  configure(scene);
  vtkNew<vtkRenderWindowInteractor> interactor;
  interactor->SetRenderWindow(scene.Window);
  scene.Window->Render();
  std::cout << "primitives generated: " << scene.Mapper->GetLastPrimitivesGenerated()
            << " (base triangles: " << scene.Remodeler->GetOutput()->GetNumberOfCells()
            << ", patches skipped as culled: " << scene.Mapper->GetLastSkippedPatches() << ")\n";
  if (!scene.Mapper->GetLastDrawTessellated())
  {
    std::cerr << "the mapper did not tessellate\n";
    return EXIT_FAILURE;
  }
  if (scene.Mapper->GetLastDrawPosed() != expectPosed)
  {
    std::cerr << "the mapper " << (expectPosed ? "did not skin" : "skinned") << " the tree\n";
    return EXIT_FAILURE;
  }
  const int result = vtkRegressionTestImage(scene.Window);
  if (result == vtkRegressionTester::DO_INTERACTOR)
  {
    interactor->Start();
  }
  return result == vtkRegressionTester::FAILED ? EXIT_FAILURE : EXIT_SUCCESS;
}

// --- depth-buffer comparison (CPU refinement against GPU tessellation) ---

struct DepthImage
{
  int Width = 0, Height = 0;
  std::vector<float> Z;
};

inline DepthImage GrabDepth(vtkRenderWindow* window)
{
  DepthImage image;
  const int* size = window->GetSize();
  image.Width = size[0];
  image.Height = size[1];
  image.Z.resize(static_cast<std::size_t>(size[0]) * size[1]);
  window->GetZbufferData(0, 0, size[0] - 1, size[1] - 1, image.Z.data());
  return image;
}

/// The depths of `mesh` (a CPU refinement's output) drawn untessellated by `plain` in the
/// scene's actor, at the clipping range of the GPU image it is compared with. `mesh` is copied,
/// so that its filter may run again for the next comparison.
inline DepthImage DepthOfMesh(Scene& scene,
  vtkPolyDataMapper* plain,
  vtkPolyData* mesh,
  const double range[2])
{
  vtkNew<vtkPolyData> copy;
  copy->DeepCopy(mesh);
  plain->SetInputData(copy);
  scene.Actor->SetMapper(plain);
  scene.Renderer->GetActiveCamera()->SetClippingRange(range[0], range[1]);
  scene.Window->Render();
  return GrabDepth(scene.Window);
}

/// A rendered frame read back: its RGBA bytes and depths.
struct FrameImage
{
  std::vector<unsigned char> Colour;
  DepthImage Depth;
};

/// The frame just rendered in `window`, read from the back buffer (so the window renders
/// with SwapBuffersOff).
inline FrameImage GrabFrame(vtkRenderWindow* window)
{
  FrameImage frame;
  const int* size = window->GetSize();
  vtkNew<vtkUnsignedCharArray> pixels;
  window->GetRGBACharPixelData(0, 0, size[0] - 1, size[1] - 1, 0, pixels);
  frame.Colour.assign(pixels->GetPointer(0), pixels->GetPointer(0) + pixels->GetNumberOfValues());
  frame.Depth = GrabDepth(window);
  return frame;
}

struct Difference
{
  double Silhouette = 0.0; // pixels covered by one image only, over pixels covered by either
  double Depth = 0.0; // of the pixels covered by both, those whose depths differ by more than tol
};

// Eye-space depth of a window depth value, for the given clipping range.
inline double EyeDepth(float z, double nearZ, double farZ)
{
  const double ndc = 2.0 * z - 1.0;
  return 2.0 * nearZ * farZ / (farZ + nearZ - ndc * (farZ - nearZ));
}

// Rasterisers may place an edge a pixel apart: a pixel of one image differs only if no
// pixel of the other within one pixel has the same coverage (silhouette) or, where both
// are covered, a depth within tol.
inline Difference CompareDepth(const DepthImage& a,
  const DepthImage& b,
  const double range[2],
  double tol)
{
  auto matches =
    [&](const DepthImage& from, const DepthImage& to, int x, int y, bool& covered, bool& depthMatch)
  {
    const float z = from.Z[static_cast<std::size_t>(y) * from.Width + x];
    const bool c = z < 1.0f;
    const double d = c ? EyeDepth(z, range[0], range[1]) : 0.0;
    bool coverMatch = false;
    depthMatch = false;
    for (int j = std::max(0, y - 1); j <= std::min(to.Height - 1, y + 1); ++j)
    {
      for (int i = std::max(0, x - 1); i <= std::min(to.Width - 1, x + 1); ++i)
      {
        const float w = to.Z[static_cast<std::size_t>(j) * to.Width + i];
        const bool cw = w < 1.0f;
        coverMatch = coverMatch || cw == c;
        depthMatch =
          depthMatch || (c && cw && std::fabs(EyeDepth(w, range[0], range[1]) - d) <= tol);
      }
    }
    covered = c;
    return coverMatch;
  };
  std::size_t either = 0, one = 0, both = 0, far = 0;
  for (int y = 0; y < a.Height; ++y)
  {
    for (int x = 0; x < a.Width; ++x)
    {
      bool ca, cb, da, db;
      const bool ma = matches(a, b, x, y, ca, da);
      const bool mb = matches(b, a, x, y, cb, db);
      either += (ca || cb) ? 1 : 0;
      one += (!ma || !mb) ? 1 : 0;
      if (ca && cb)
      {
        ++both;
        far += (!da || !db) ? 1 : 0;
      }
    }
  }
  Difference d;
  d.Silhouette = either ? static_cast<double>(one) / either : 1.0;
  d.Depth = both ? static_cast<double>(far) / both : 1.0;
  return d;
}
} // namespace treetest

#endif
