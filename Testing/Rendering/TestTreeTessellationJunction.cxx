// SPDX-License-Identifier: BSD-3-Clause
// Regression image of a junction close up: the largest limb where it leaves the trunk,
// refined to the maximum level, rounded (Expression 3) and blended into the trunk with
// the slower fall-off of the trunk's bone (JunctionFalloff), bark displaced.
#include "TreeTessellationTestHelpers.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkMath.h"

int TestTreeTessellationJunction(int argc, char* argv[])
{
  return treetest::RenderAndCompare(argc,
    argv,
    [](treetest::Scene& scene)
    {
      // The first bone of the widest level-1 branch starts at its junction with the trunk.
      vtkFieldData* fd = scene.Remodeler->GetOutput()->GetFieldData();
      vtkDataArray* start = fd->GetArray("BoneStart");
      vtkDataArray* level = fd->GetArray("BoneLevel");
      vtkDataArray* parent = fd->GetArray("BoneParent");
      vtkDataArray* width = fd->GetArray("BoneBranchRootWidth");
      vtkIdType best = -1;
      for (vtkIdType b = 0; b < start->GetNumberOfTuples(); ++b)
      {
        const vtkIdType p = static_cast<vtkIdType>(parent->GetComponent(b, 0));
        if (level->GetComponent(b, 0) == 1 && p >= 0 && level->GetComponent(p, 0) == 0 &&
          (best < 0 || width->GetComponent(b, 0) > width->GetComponent(best, 0)))
        {
          best = b;
        }
      }
      if (best < 0)
      {
        return; // RenderAndCompare then fails on the image
      }
      // Seen from the side, across both the limb and the trunk (+y), twelve limb widths
      // away, centred a little out along the limb and below it.
      double s[3], e[3];
      start->GetTuple(best, s);
      fd->GetArray("BoneEnd")->GetTuple(best, e);
      const double w = width->GetComponent(best, 0);
      double d[3] = { e[0] - s[0], e[1] - s[1], e[2] - s[2] };
      vtkMath::Normalize(d);
      const double up[3] = { 0.0, 1.0, 0.0 };
      double side[3];
      vtkMath::Cross(d, up, side);
      if (vtkMath::Normalize(side) == 0.0)
      {
        side[0] = 1.0;
      }
      vtkCamera* camera = scene.Renderer->GetActiveCamera();
      const double focus[3] = {
        s[0] + 1.5 * w * d[0], s[1] + 1.5 * w * d[1] - w, s[2] + 1.5 * w * d[2]
      };
      camera->SetFocalPoint(focus);
      camera->SetPosition(focus[0] - 12.0 * w * side[0],
        focus[1] - 12.0 * w * side[1] + 3.0 * w,
        focus[2] - 12.0 * w * side[2]);
      camera->SetViewUp(0.0, 1.0, 0.0);
      camera->SetViewAngle(30.0);
      scene.Renderer->ResetCameraClippingRange();
    });
}
