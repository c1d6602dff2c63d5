// SPDX-License-Identifier: BSD-3-Clause
// The rest pose (vtkWindAnimator with no wind) skins every vertex and must draw the
// unanimated image: compared with TestTreeTessellationMiddle's baseline.
#include "TreeTessellationTestHelpers.h"

#include "vtkWindAnimator.h"

int TestTreeAnimationRestPose(int argc, char* argv[])
{
  vtkNew<vtkWindAnimator> calm;
  return treetest::RenderAndCompare(
    argc,
    argv,
    [&](treetest::Scene& scene)
    {
      calm->SetInputConnection(scene.Remodeler->GetOutputPort());
      calm->SetWindStrength(0.0);
      calm->SetTime(3.0);
      scene.Mapper->SetInputConnection(calm->GetOutputPort());
      treetest::PlaceCamera(scene, scene.Centre, 1.3 * scene.Height);
    },
    /*expectPosed=*/true);
}
