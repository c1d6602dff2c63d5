// SPDX-License-Identifier: BSD-3-Clause
// An animated frame uploads only the bone poses: while vtkWindAnimator re-executes
// at new times (a new shallow copy of the mesh each frame), the mapper's vertex
// buffers are built once, yet every frame draws a new pose. A real change to the
// mesh (new points) still rebuilds them.
#include "TreeTessellationTestHelpers.h"

#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkWindAnimator.h"

#include <iostream>

namespace
{
class CountingMapper : public vtkTreeTessellationMapper
{
public:
  static CountingMapper* New();
  vtkTypeMacro(CountingMapper, vtkTreeTessellationMapper);
  int Rebuilds = 0;

protected:
  CountingMapper() = default;
  void BuildBufferObjects(vtkRenderer* ren, vtkActor* act) override
  {
    this->Superclass::BuildBufferObjects(ren, act);
    ++this->Rebuilds;
  }
};
vtkStandardNewMacro(CountingMapper);
}

int TestTreeAnimationUploads(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 160, 200))
  {
    return EXIT_FAILURE;
  }
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputConnection(scene.Remodeler->GetOutputPort());
  wind->SetWindStrength(3.0);
  vtkNew<CountingMapper> mapper;
  mapper->SetInputConnection(wind->GetOutputPort());
  mapper->ScalarVisibilityOff();
  scene.Actor->SetMapper(mapper);
  treetest::PlaceCamera(scene, scene.Centre, 1.3 * scene.Height);
  vtkCamera* camera = scene.Renderer->GetActiveCamera();

  int failures = 0;
  treetest::DepthImage previous;
  double range[2];
  for (int frame = 0; frame < 4; ++frame)
  {
    mapper->GetInputAlgorithm()->UpdateTimeStep(0.5 + 0.4 * frame);
    if (frame == 0)
    {
      scene.Window->Render();
      camera->GetClippingRange(range);
    }
    camera->SetClippingRange(range);
    scene.Window->Render();
    const treetest::DepthImage depth = treetest::GrabDepth(scene.Window);
    if (!mapper->GetLastDrawPosed())
    {
      std::cerr << "frame " << frame << " was not skinned\n";
      ++failures;
    }
    if (frame > 0)
    {
      const treetest::Difference d =
        treetest::CompareDepth(previous, depth, range, 0.001 * scene.Height);
      std::cout << "frame " << frame << ": silhouette change " << d.Silhouette << "\n";
      if (d.Silhouette <= 0.0)
      {
        std::cerr << "frame " << frame << " draws the same pose as the frame before\n";
        ++failures;
      }
    }
    previous = depth;
  }
  std::cout << "vertex-buffer builds over 4 animated frames: " << mapper->Rebuilds << "\n";
  if (mapper->Rebuilds != 1)
  {
    std::cerr << "animation rebuilt the vertex buffers\n";
    ++failures;
  }

  // New points upstream: the buffers must follow.
  scene.Remodeler->GetOutput()->GetPoints()->Modified();
  scene.Window->Render();
  if (mapper->Rebuilds != 2)
  {
    std::cerr << "changed points did not rebuild the vertex buffers\n";
    ++failures;
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
