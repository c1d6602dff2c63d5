// SPDX-License-Identifier: BSD-3-Clause
// The posed tree on the GPU against the posed CPU refinement (vtkTreeRefinement reads
// the same BonePose): same triangle count, same pixels and depths. The rest-pose CPU
// mesh must fail the comparison (the poses matter), and poses given to the mapper
// directly (SetBonePoses) must draw what the pipeline's poses draw.
#include "TreeTessellationTestHelpers.h"

#include "vtkCamera.h"
#include "vtkFieldData.h"
#include "vtkPolyDataMapper.h"
#include "vtkTreeRefinement.h"
#include "vtkWindAnimator.h"

#include <iostream>

int TestTreeAnimationMatchesCPU(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 200, 250))
  {
    return EXIT_FAILURE;
  }
  const double h = scene.Height;
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputConnection(scene.Remodeler->GetOutputPort());
  wind->SetWindStrength(3.0);
  wind->SetTime(2.0);
  vtkTreeTessellationMapper* gpu = scene.Mapper;
  gpu->SetInputConnection(wind->GetOutputPort());

  vtkNew<vtkTreeRefinement> cpu;
  cpu->SetInputConnection(wind->GetOutputPort());
  vtkNew<vtkTreeRefinement> restCpu;
  restCpu->SetInputConnection(scene.Remodeler->GetOutputPort());
  vtkNew<vtkPolyDataMapper> plain;
  plain->ScalarVisibilityOff();
  vtkCamera* camera = scene.Renderer->GetActiveCamera();

  int failures = 0;
  const double tol = 0.002 * h, maxSilhouette = 0.001, maxDepth = 0.01;
  for (double f : { 0.5, 1.2 })
  {
    treetest::PlaceCamera(scene, scene.Centre, f * h);
    double range[2];
    camera->GetClippingRange(range);
    scene.Actor->SetMapper(gpu);
    scene.Window->Render();
    if (!gpu->GetLastDrawTessellated() || !gpu->GetLastDrawPosed())
    {
      std::cerr << "the mapper did not draw the posed tessellation\n";
      return EXIT_FAILURE;
    }
    const vtkIdType generated = gpu->GetLastPrimitivesGenerated();
    const treetest::DepthImage fromGPU = treetest::GrabDepth(scene.Window);

    // Poses handed to the mapper directly, on the unanimated input.
    vtkNew<vtkPolyData> poses;
    wind->Update();
    poses->GetFieldData()->AddArray(wind->GetOutput()->GetFieldData()->GetArray("BonePose"));
    gpu->SetInputConnection(scene.Remodeler->GetOutputPort());
    gpu->SetBonePoses(poses->GetFieldData()->GetArray("BonePose"));
    camera->SetClippingRange(range);
    scene.Window->Render();
    const treetest::Difference direct =
      treetest::CompareDepth(fromGPU, treetest::GrabDepth(scene.Window), range, tol);
    std::cout << "distance " << f << ": SetBonePoses vs pipeline poses: silhouette "
              << direct.Silhouette << ", depth " << direct.Depth << "\n";
    if (!gpu->GetLastDrawPosed() || direct.Silhouette > 0.0 || direct.Depth > 0.0)
    {
      std::cerr << "  poses set on the mapper do not draw what the pipeline's poses draw\n";
      ++failures;
    }
    gpu->SetBonePoses(nullptr);
    gpu->SetInputConnection(wind->GetOutputPort());

    for (vtkTreeRefinement* refinement : { cpu.Get(), restCpu.Get() })
    {
      refinement->SetCameraPosition(camera->GetPosition());
      refinement->Update();
      vtkPolyData* mesh = refinement->GetOutput();
      const treetest::Difference d = treetest::CompareDepth(
        fromGPU, treetest::DepthOfMesh(scene, plain, mesh, range), range, tol);
      const bool posed = refinement == cpu.Get();
      std::cout << "distance " << f << ": " << (posed ? "posed" : "rest-pose")
                << " CPU refinement vs GPU: " << mesh->GetNumberOfCells() << " vs " << generated
                << " triangles, silhouette " << d.Silhouette << ", depth " << d.Depth << "\n";
      const bool matches = d.Silhouette <= maxSilhouette && d.Depth <= maxDepth;
      if (posed && (!matches || mesh->GetNumberOfCells() != generated))
      {
        std::cerr << "  the posed CPU refinement does not match the GPU\n";
        ++failures;
      }
      if (!posed && matches)
      {
        std::cerr << "  the comparison cannot tell the rest pose from the posed tree\n";
        ++failures;
      }
    }
    scene.Actor->SetMapper(gpu);
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
