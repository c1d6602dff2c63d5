// SPDX-License-Identifier: BSD-3-Clause
// Regression image of the sample tree in a strong wind (vtkWindAnimator at a fixed
// time), skinned by vtkTreeTessellationMapper: limbs and twigs bent downwind, every
// junction closed. The camera sits where TestTreeTessellationMiddle's does.
#include "TreeTessellationTestHelpers.h"

#include "vtkWindAnimator.h"

int TestTreeAnimationPosed(int argc, char* argv[])
{
  vtkNew<vtkWindAnimator> wind;
  return treetest::RenderAndCompare(
    argc,
    argv,
    [&](treetest::Scene& scene)
    {
      wind->SetInputConnection(scene.Remodeler->GetOutputPort());
      wind->SetWindStrength(3.0);
      wind->SetWindDirection(1.0, 0.0, 0.0);
      scene.Mapper->SetInputConnection(wind->GetOutputPort());
      // the pipeline's time request, as ParaView's animation toolbar makes it
      scene.Mapper->GetInputAlgorithm()->UpdateTimeStep(2.0);
      treetest::PlaceCamera(scene, scene.Centre, 1.3 * scene.Height);
    },
    /*expectPosed=*/true);
}
