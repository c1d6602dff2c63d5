// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeRefinement (CPU) against vtkTreeTessellationMapper (GPU) on the sample tree:
// at every distance the CPU triangle count equals GL_PRIMITIVES_GENERATED exactly, and
// the CPU mesh drawn by vtkPolyDataMapper covers the same pixels at the same depths as
// the GPU tessellation, at the default ChildWeightExponent and at two others. CPU meshes
// built with a diverged evaluation stage (displacement off or doubled, no rounding, another
// exponent, the bark at full resolution against the band-limited one) must fail the same
// comparison.
#include "TreeTessellationTestHelpers.h"

#include "vtkCamera.h"
#include "vtkFloatArray.h"
#include "vtkPolyDataMapper.h"
#include "vtkTreeRefinement.h"

#include <algorithm>
#include <iostream>
#include <vector>

int TestTreeRefinementMatchesGPU(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 200, 250))
  {
    return EXIT_FAILURE;
  }
  const double h = scene.Height;
  vtkTreeTessellationMapper* gpu = scene.Mapper;
  gpu->SetMaxTessellationDistance(3.0 * h);
  gpu->SetTessellationStartDistance(2.5 * h);
  gpu->SetLevelCullDistance(3, 1.8 * h);

  vtkNew<vtkTreeRefinement> cpu;
  cpu->SetInputConnection(scene.Remodeler->GetOutputPort());
  cpu->SetMaxTessellationDistance(3.0 * h);
  cpu->SetTessellationStartDistance(2.5 * h);
  cpu->SetLevelCullDistance(3, 1.8 * h);

  int failures = 0;
  vtkCamera* camera = scene.Renderer->GetActiveCamera();

  // 1. Counts, from close up (levels up to 17 segments) to beyond the start distance, with
  // the defaults and with the rounding floor (RoundingLevel 3) in both control stages.
  for (const double roundingLevel : { 1.0, 3.0 })
    for (double f : { 0.35, 0.7, 1.2, 1.9, 2.7 })
    {
      gpu->SetRoundingLevel(roundingLevel);
      cpu->SetRoundingLevel(roundingLevel);
      treetest::PlaceCamera(scene, scene.Centre, f * h);
      scene.Window->Render();
      const vtkIdType generated = gpu->GetLastPrimitivesGenerated();
      cpu->SetCameraPosition(camera->GetPosition());
      cpu->Update();
      const vtkIdType triangles = cpu->GetOutput()->GetNumberOfCells();
      std::cout << "RoundingLevel " << roundingLevel << ", distance " << f << " x tree size: GPU "
                << generated << ", CPU " << triangles << " triangles\n";
      if (!gpu->GetLastDrawTessellated() || generated != triangles)
      {
        std::cerr << "  the CPU refinement does not generate the GPU's triangles\n";
        ++failures;
      }
      // Beyond the twigs' cull distance whole runs of twig faces are skipped on the CPU;
      // the counts above show that the skipping drops nothing the GPU would draw.
      std::cout << "  patches skipped as culled: " << gpu->GetLastSkippedPatches() << "\n";
      if (f > 2.5 && gpu->GetLastSkippedPatches() == 0)
      {
        std::cerr << "  no culled run was skipped beyond the cull distance\n";
        ++failures;
      }
    }

  // 2. Shape: depth buffers of the two at the same camera and clipping range. The bark in
  // full everywhere (DisplacementLevel 1), so that the controls can see it, and no rounding
  // floor: faces at fractional levels carry the bark where the CPU and Mesa place their
  // short segments differently (see the thresholds).
  gpu->SetRoundingLevel(1.0);
  gpu->SetDisplacementLevel(1.0);
  gpu->SetDisplacementBandLimit(-16.0);
  cpu->SetRoundingLevel(1.0);
  cpu->SetDisplacementLevel(1.0);
  cpu->SetDisplacementBandLimit(-16.0);
  vtkNew<vtkPolyDataMapper> plain;
  plain->ScalarVisibilityOff();
  for (double f : { 0.5, 1.2 })
  {
    treetest::PlaceCamera(scene, scene.Centre, f * h);
    double range[2];
    camera->GetClippingRange(range);
    scene.Actor->SetMapper(gpu);
    scene.Window->Render();
    const treetest::DepthImage fromGPU = treetest::GrabDepth(scene.Window);

    cpu->SetCameraPosition(camera->GetPosition());
    cpu->SetJunctionFalloff(gpu->GetJunctionFalloff());
    cpu->SetWidthMode(gpu->GetWidthMode());
    cpu->Update();
    const treetest::DepthImage fromCPU =
      treetest::DepthOfMesh(scene, plain, cpu->GetOutput(), range);

    // Thresholds: measured on llvmpipe 6e-5 / 0.005 (the CPU places the two short
    // segments of a fractional edge beside the middle, Mesa's tessellator by its own
    // split rule, so displaced vertices sample the map at slightly different places).
    const double tol = 0.002 * h, maxSilhouette = 0.001, maxDepth = 0.01;
    const treetest::Difference match = treetest::CompareDepth(fromGPU, fromCPU, range, tol);
    std::cout << "distance " << f << " x tree size: CPU vs GPU: silhouette " << match.Silhouette
              << ", depth " << match.Depth << "\n";
    if (match.Silhouette > maxSilhouette || match.Depth > maxDepth)
    {
      std::cerr << "  the CPU mesh does not cover the GPU tessellation's pixels and depths\n";
      ++failures;
    }
    // Controls: the CPU mesh of an evaluation stage that diverged (no displacement,
    // twice the displacement, no rounding at all) must fail the same thresholds.
    const char* const names[] = { "no displacement", "twice the displacement", "no refinement" };
    for (int control = 0; control < 3; ++control)
    {
      const double scale = gpu->GetDisplacementScale();
      cpu->SetDisplacementScale(control == 0 ? 0.0 : control == 1 ? 2.0 * scale : scale);
      cpu->SetMaxTessellationLevel(control == 2 ? 1.0 : gpu->GetMaxTessellationLevel());
      cpu->Update();
      const treetest::Difference diverged = treetest::CompareDepth(
        fromGPU, treetest::DepthOfMesh(scene, plain, cpu->GetOutput(), range), range, tol);
      std::cout << "  control, " << names[control] << ": silhouette " << diverged.Silhouette
                << ", depth " << diverged.Depth << "\n";
      if (diverged.Silhouette <= maxSilhouette && diverged.Depth <= maxDepth)
      {
        std::cerr << "  the comparison cannot tell '" << names[control] << "' apart\n";
        ++failures;
      }
    }
    cpu->SetDisplacementScale(gpu->GetDisplacementScale());
    cpu->SetMaxTessellationLevel(gpu->GetMaxTessellationLevel());
  }

  // 3. ChildWeightExponent other than the default, on both sides, matches as well; the CPU left
  // at the default against the GPU at 1 (the paper's plain weights) must not. Between 3 and 6
  // the junctions differ by less than the bark's own CPU/GPU difference, so 6 has no control.
  for (const double exponent : { 1.0, 6.0 })
  {
    treetest::PlaceCamera(scene, scene.Centre, 0.5 * h);
    double range[2];
    camera->GetClippingRange(range);
    gpu->SetChildWeightExponent(exponent);
    scene.Actor->SetMapper(gpu);
    scene.Window->Render();
    const treetest::DepthImage fromGPU = treetest::GrabDepth(scene.Window);
    cpu->SetCameraPosition(camera->GetPosition());
    for (const bool same : { true, false })
    {
      if (!same && exponent != 1.0)
      {
        continue;
      }
      cpu->SetChildWeightExponent(same ? exponent : 3.0);
      cpu->Update();
      const treetest::Difference d = treetest::CompareDepth(
        fromGPU, treetest::DepthOfMesh(scene, plain, cpu->GetOutput(), range), range, 0.002 * h);
      const bool matches = d.Silhouette <= 0.001 && d.Depth <= 0.01;
      std::cout << "ChildWeightExponent " << exponent << ", CPU at " << (same ? exponent : 3.0)
                << ": silhouette " << d.Silhouette << ", depth " << d.Depth << "\n";
      if (matches != same)
      {
        std::cerr << (same ? "  the CPU refinement does not follow the GPU's exponent\n"
                           : "  the comparison cannot tell the exponent apart\n");
        ++failures;
      }
    }
  }
  gpu->SetChildWeightExponent(3.0);

  // 4. The band limit (the default DisplacementBandLimit 1): the GPU samples the mipmap
  // levels the CPU built at the CPU's levels of detail, so the two match; the CPU at full
  // resolution (-16) against it must not. Three times the bark, so that its filtering shows.
  {
    treetest::PlaceCamera(scene, scene.Centre, 0.5 * h);
    double range[2];
    camera->GetClippingRange(range);
    const double scale = gpu->GetDisplacementScale();
    gpu->SetDisplacementScale(3.0 * scale);
    gpu->SetDisplacementBandLimit(1.0);
    scene.Actor->SetMapper(gpu);
    scene.Window->Render();
    const treetest::DepthImage fromGPU = treetest::GrabDepth(scene.Window);
    cpu->SetCameraPosition(camera->GetPosition());
    cpu->SetDisplacementScale(3.0 * scale);
    for (const bool same : { true, false })
    {
      cpu->SetDisplacementBandLimit(same ? 1.0 : -16.0);
      cpu->Update();
      const treetest::Difference d = treetest::CompareDepth(
        fromGPU, treetest::DepthOfMesh(scene, plain, cpu->GetOutput(), range), range, 0.002 * h);
      const bool matches = d.Silhouette <= 0.001 && d.Depth <= 0.01;
      std::cout << "DisplacementBandLimit 1, CPU at " << (same ? 1 : -16) << ": silhouette "
                << d.Silhouette << ", depth " << d.Depth << "\n";
      if (matches != same)
      {
        std::cerr << (same ? "  the CPU refinement does not follow the GPU's band limit\n"
                           : "  the comparison cannot tell the band limit apart\n");
        ++failures;
      }
    }
    gpu->SetDisplacementScale(scale);
    cpu->SetDisplacementScale(scale);
  }
  scene.Actor->SetMapper(gpu);
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
