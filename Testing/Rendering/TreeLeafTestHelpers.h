// SPDX-License-Identifier: BSD-3-Clause
// Shared set-up of the leaf tests: the sample tree with its leaves, drawn as `tree-remodel
// render` draws them (the CLI's level of detail for the bark and the leaves, the built-in
// alpha-tested leaf, vtkTreeLeafMapper), optionally in the wind.
#ifndef TreeLeafTestHelpers_h
#define TreeLeafTestHelpers_h

#include "TreeTessellationTestHelpers.h"

#include "vtkAlgorithm.h"
#include "vtkUnsignedCharArray.h"
#include "vtkWindAnimator.h"

#include "TreeLeafActor.h"     // the CLI's leaf actor
#include "TreeMapperOptions.h" // the CLI's level-of-detail defaults

#include <memory>

namespace treetest
{
/// Gives `scene`'s remodeler the sample tree's leaves (the reader's port 1) and updates it:
/// its leaves output (port 2), or null, saying why, where the tree has no leaves.
inline vtkPolyData* RemodelLeaves(Scene& scene)
{
  vtkAlgorithm* reader = scene.Remodeler->GetInputAlgorithm(0, 0);
  scene.Remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  scene.Remodeler->Update();
  vtkPolyData* leaves = scene.Remodeler->GetLeavesOutput();
  if (leaves->GetNumberOfCells() == 0)
  {
    std::cerr << "the sample tree has no leaves\n";
    return nullptr;
  }
  return leaves;
}

struct LeafScene
{
  Scene Tree;
  vtkSmartPointer<vtkPolyData> Leaves; // vtkTreeRemodeler's port 2
  vtkNew<vtkWindAnimator> Wind;        // the bark's, when animated
  std::unique_ptr<treerender::LeafLayer> Layer;
};

/// The sample tree and its leaves with the CLI's defaults; `wind` > 0 poses both (the same
/// seed and direction) through the pipeline. False, saying why, on failure.
inline bool StartLeafScene(LeafScene& scene, int argc, char* argv[], double wind = 0.0)
{
  if (!StartScene(scene.Tree, argc, argv))
  {
    return false;
  }
  scene.Leaves = RemodelLeaves(scene.Tree);
  if (!scene.Leaves)
  {
    return false;
  }
  nlohmann::json parameters;
  std::string error;
  if (!treerender::ApplyMapperOptions({},
        true,
        scene.Tree.Mapper,
        scene.Tree.Remodeler->GetOutput(),
        scene.Tree.Height,
        parameters,
        error))
  {
    std::cerr << error << "\n";
    return false;
  }
  if (wind > 0.0)
  {
    scene.Wind->SetInputConnection(scene.Tree.Remodeler->GetOutputPort());
    scene.Wind->SetWindStrength(wind);
    scene.Wind->SetWindDirection(1.0, 0.0, 0.0);
    scene.Tree.Mapper->SetInputConnection(scene.Wind->GetOutputPort());
  }
  scene.Layer = std::make_unique<treerender::LeafLayer>();
  scene.Layer->Setup(scene.Leaves, wind > 0.0, wind);
  scene.Layer->Wind->SetWindDirection(1.0, 0.0, 0.0);
  if (!treerender::ApplyLeafOptions({},
        true,
        scene.Layer->LeafMapper(),
        scene.Tree.Mapper,
        scene.Tree.Height,
        parameters,
        error))
  {
    std::cerr << error << "\n";
    return false;
  }
  scene.Tree.Renderer->AddActor(scene.Layer->Actor);
  return true;
}

/// Poses the bark and the leaves at `seconds` (as an animation's time request would).
inline void SetLeafSceneTime(LeafScene& scene, double seconds)
{
  scene.Tree.Mapper->GetInputAlgorithm()->UpdateTimeStep(seconds);
  scene.Layer->SetTime(seconds);
}

/// The window's pixels that are leaf green (the bark is brown, the background white).
inline std::vector<char> GreenMask(vtkRenderWindow* window)
{
  const int* size = window->GetSize();
  vtkNew<vtkUnsignedCharArray> rgb;
  window->GetPixelData(0, 0, size[0] - 1, size[1] - 1, 1, rgb);
  std::vector<char> mask(static_cast<std::size_t>(size[0]) * size[1]);
  for (std::size_t i = 0; i < mask.size(); ++i)
  {
    const unsigned char* p = rgb->GetPointer(static_cast<vtkIdType>(3 * i));
    mask[i] = p[1] > p[0] + 20 && p[1] > p[2] + 20 ? 1 : 0;
  }
  return mask;
}

inline std::size_t Count(const std::vector<char>& mask)
{
  return static_cast<std::size_t>(std::count(mask.begin(), mask.end(), 1));
}

/// Renders the leaf scene at `diagonals` bounding diagonals from the tree's centre and
/// compares the image with its baseline; the leaves must be drawn (at least `minLeaves` of
/// them, and green pixels) and the bark tessellated.
inline int CompareLeafImage(int argc,
  char* argv[],
  LeafScene& scene,
  double diagonals,
  vtkIdType minLeaves)
{
  PlaceCamera(scene.Tree, scene.Tree.Centre, diagonals * scene.Tree.Height);
  vtkNew<vtkRenderWindowInteractor> interactor;
  interactor->SetRenderWindow(scene.Tree.Window);
  scene.Tree.Renderer->ResetCameraClippingRange();
  scene.Tree.Window->Render();
  vtkTreeLeafMapper* leaves = scene.Layer->LeafMapper();
  const std::size_t green = Count(GreenMask(scene.Tree.Window));
  std::cout << "leaves drawn " << leaves->GetLastDrawnLeafCount() << " of "
            << treerender::LeafCount(scene.Leaves) << ", card area "
            << leaves->GetLastDrawnCardArea() << ", " << green << " leaf pixels, "
            << scene.Tree.Mapper->GetLastPrimitivesGenerated() << " bark primitives\n";
  if (!scene.Tree.Mapper->GetLastDrawTessellated() || leaves->GetLastDrawnLeafCount() < minLeaves ||
    green < 30)
  {
    std::cerr << "expected a tessellated tree with at least " << minLeaves << " leaves\n";
    return EXIT_FAILURE;
  }
  const int result = vtkRegressionTestImage(scene.Tree.Window);
  if (result == vtkRegressionTester::DO_INTERACTOR)
  {
    interactor->Start();
  }
  return result == vtkRegressionTester::FAILED ? EXIT_FAILURE : EXIT_SUCCESS;
}

/// The wind pair's strength and camera distance (bounding diagonals).
constexpr double WindStrength = 3.0;
constexpr double WindDistance = 1.0;

/// The window's bark-brown pixels.
inline std::vector<char> BarkMask(vtkRenderWindow* window)
{
  const int* size = window->GetSize();
  vtkNew<vtkUnsignedCharArray> rgb;
  window->GetPixelData(0, 0, size[0] - 1, size[1] - 1, 1, rgb);
  std::vector<char> mask(static_cast<std::size_t>(size[0]) * size[1]);
  for (std::size_t i = 0; i < mask.size(); ++i)
  {
    const unsigned char* p = rgb->GetPointer(static_cast<vtkIdType>(3 * i));
    mask[i] = p[0] > p[1] + 15 && p[1] > p[2] ? 1 : 0; // brown
  }
  return mask;
}

/// Pixels where two masks differ.
inline std::size_t Changed(const std::vector<char>& a, const std::vector<char>& b)
{
  std::size_t changed = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    changed += a[i] != b[i] ? 1 : 0;
  }
  return changed;
}
} // namespace treetest

#endif
