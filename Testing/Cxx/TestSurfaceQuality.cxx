// SPDX-License-Identifier: BSD-3-Clause
// Close-up quality of the refined surface (issue 20), on the CPU refinement (which the
// GPU matches, Rendering.TestTreeRefinementMatchesGPU) of a generated tree at the paper's
// near distance, with the defaults and with the rounding floor, at level 64 (the measure of
// `treeremodel-bench surface`, Benchmarks/SurfaceQuality.h). Thresholds sit between the figures
// before the issue-20 changes and after them (docs/benchmarks.md), so reverting any one fails.
#include "SurfaceQuality.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkXfrogReader.h"

#include "TreeGenerator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <unistd.h> // for getpid

namespace
{

struct Measured
{
  treebench::SurfaceQuality Plain, Bark;
};

class SurfaceQualityTest : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    auto options = treeremodel::OptionsForBranchCount(60, 3);
    options.Seed = 2011;
    // One file per process: ctest runs this suite's tests at once, each set-up writing it.
    const std::string path = std::string(TREEREMODEL_TEST_TEMP) + "/surface-quality-60-L3-" +
      std::to_string(static_cast<long>(getpid())) + ".obj";
    std::string error;
    ASSERT_TRUE(
      treeremodel::WriteXfrogObjFile(treeremodel::GenerateTree(options), options, path, error))
      << error;
    Reader = vtkXfrogReader::New();
    Reader->SetFileName(path.c_str());
    Remodel = vtkTreeRemodeler::New();
    Remodel->SetInputConnection(Reader->GetOutputPort());
    Remodel->Update();
  }
  static void TearDownTestSuite()
  {
    Remodel->Delete();
    Reader->Delete();
  }

  // The bench's near view: Table 1's 13.5 at 3.5 bounding diagonals = 66.5, from the
  // side and a little above, CLI level falloff.
  static Measured Measure(double roundingLevel, double displacementLevel)
  {
    vtkPolyData* base = Remodel->GetOutput();
    double bounds[6];
    base->GetBounds(bounds);
    const double diagonal = std::sqrt((bounds[1] - bounds[0]) * (bounds[1] - bounds[0]) +
      (bounds[3] - bounds[2]) * (bounds[3] - bounds[2]) +
      (bounds[5] - bounds[4]) * (bounds[5] - bounds[4]));
    const double d = 13.5 * 3.5 / 66.5 * diagonal;
    // y up (the generator's), as treerender::PlaceCamera places the camera
    const double eye[3] = { 0.5 * (bounds[0] + bounds[1]) + d * std::cos(0.15) * std::sin(0.5),
      0.5 * (bounds[2] + bounds[3]) + d * std::sin(0.15),
      0.5 * (bounds[4] + bounds[5]) + d * std::cos(0.15) * std::cos(0.5) };
    Measured m;
    for (const bool bark : { false, true })
    {
      vtkNew<vtkTreeRefinement> refine;
      refine->SetInputData(base);
      refine->SetCameraPosition(const_cast<double*>(eye));
      refine->SetMaxTessellationLevel(64.0);
      refine->SetLevelFalloff(0.6);
      refine->SetRoundingLevel(roundingLevel);
      refine->SetDisplacementLevel(displacementLevel);
      if (!bark)
      {
        refine->SetDisplacementScale(0.0);
      }
      refine->Update();
      std::string error;
      EXPECT_TRUE(treebench::MeasureSurface(
        base, refine->GetOutput(), bark ? m.Bark : m.Plain, error, Remodel->GetOutput(1)))
        << error;
    }
    return m;
  }

  static double Share(long long part, long long whole)
  {
    return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : 0.0;
  }

  static vtkXfrogReader* Reader;
  static vtkTreeRemodeler* Remodel;
};

vtkXfrogReader* SurfaceQualityTest::Reader = nullptr;
vtkTreeRemodeler* SurfaceQualityTest::Remodel = nullptr;

TEST_F(SurfaceQualityTest, TheDefaultsRoundTheTrunkAndFadeTheBark)
{
  vtkNew<vtkTreeRefinement> defaults;
  ASSERT_EQ(defaults->GetRoundingLevel(), 1.0);
  ASSERT_EQ(defaults->GetDisplacementLevel(), 8.0);
  const Measured now = Measure(1.0, 8.0);
  ASSERT_GT(now.Plain.Edges, 10000);
  ASSERT_GT(now.Plain.SectionsCut, 40);
  // The trunk round to 9 % (before: 19 %, the blend of a bone's cylinder with the sphere
  // around its neighbour's end pulled joints towards the axis).
  EXPECT_LT(now.Plain.TrunkRoundness, 0.12);
  // The trunk without creases (1-3 % of its edges above 40 degrees).
  EXPECT_LT(Share(now.Plain.CreasesByLevel[0], now.Plain.EdgesByLevel[0]), 0.045);
  // The bark adds less than the bark-less creases again (the goal; 1.77 times, before 2.6
  // times): it fades where the faces are too coarse for it.
  EXPECT_LT(now.Bark.CreaseFraction(), 2.0 * now.Plain.CreaseFraction());
}

TEST_F(SurfaceQualityTest, TheRoundingFloorRefinesTheThinLimbs)
{
  // RoundingLevel 3 (opt-in: 1.4-2.4 times the triangles near by): no base face left at
  // level 1 (the limbs' squares, 12 % of the creases without it), the thin limbs (level 2)
  // half as creased, and the median section rounder.
  const Measured floor = Measure(3.0, 16.0);
  EXPECT_EQ(floor.Plain.CreasesLevel1, 0);
  EXPECT_LT(Share(floor.Plain.CreasesByLevel[2], floor.Plain.EdgesByLevel[2]), 0.34);
  EXPECT_LT(floor.Plain.MedianRoundness, 0.2); // without: 0.31
  EXPECT_LT(floor.Bark.CreaseFraction(), 1.4 * floor.Plain.CreaseFraction());
}

TEST_F(SurfaceQualityTest, ControlsFailTheThresholds)
{
  // Without the rounding floor the limbs' level-1 faces come back, and with the bark in
  // full wherever the distance allows (DisplacementLevel 1) the bark aliases.
  const Measured before = Measure(1.0, 1.0);
  EXPECT_GT(before.Plain.CreasesLevel1, 0);
  EXPECT_GT(Share(before.Plain.CreasesByLevel[2], before.Plain.EdgesByLevel[2]), 0.34);
  EXPECT_GT(before.Bark.CreaseFraction(), 2.0 * before.Plain.CreaseFraction());
  EXPECT_GT(before.Plain.MedianRoundness, 0.2);
}

TEST_F(SurfaceQualityTest, KnucklesAreMeasuredAgainstTheRoundTubes)
{
  vtkPolyData* base = Remodel->GetOutput();
  vtkPolyData* skeleton = Remodel->GetOutput(1);
  std::string error;
  // The static mesh's ring vertices lie on the tubes: the calibration finds the squares'
  // corners at sqrt(2) half widths, and the median junction stands 3 % of the child's width
  // out (its knuckle vertices).
  treebench::SurfaceQuality still;
  ASSERT_TRUE(treebench::MeasureSurface(base, base, still, error, skeleton)) << error;
  ASSERT_GT(still.Junctions, 50);
  EXPECT_NEAR(still.TubeScale, std::sqrt(2.0), 0.15);
  EXPECT_LT(still.MedianKnuckle, 0.06);
  // Without a skeleton there is nothing to measure against.
  treebench::SurfaceQuality none;
  ASSERT_TRUE(treebench::MeasureSurface(base, base, none, error));
  EXPECT_EQ(none.Junctions, 0);
  // A control: every vertex pushed 30 % further from its bone stands out.
  vtkNew<vtkPolyData> swollen;
  swollen->DeepCopy(base);
  vtkDataArray* ids = swollen->GetPointData()->GetArray("BoneIds");
  vtkDataArray* starts = base->GetFieldData()->GetArray("BoneStart");
  vtkDataArray* ends = base->GetFieldData()->GetArray("BoneEnd");
  ASSERT_TRUE(ids && starts && ends);
  for (vtkIdType p = 0; p < swollen->GetNumberOfPoints(); ++p)
  {
    const auto b = static_cast<vtkIdType>(ids->GetComponent(p, 0));
    double x[3], a[3], e[3];
    swollen->GetPoint(p, x);
    starts->GetTuple(b, a);
    ends->GetTuple(b, e);
    double ab[3] = { e[0] - a[0], e[1] - a[1], e[2] - a[2] };
    const double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    double t =
      l2 > 0 ? ((x[0] - a[0]) * ab[0] + (x[1] - a[1]) * ab[1] + (x[2] - a[2]) * ab[2]) / l2 : 0;
    t = std::min(1.0, std::max(0.0, t));
    for (int k = 0; k < 3; ++k)
    {
      const double foot = a[k] + t * ab[k];
      x[k] = foot + 1.3 * (x[k] - foot);
    }
    swollen->GetPoints()->SetPoint(p, x);
  }
  treebench::SurfaceQuality swell;
  ASSERT_TRUE(treebench::MeasureSurface(base, swollen, swell, error, skeleton)) << error;
  EXPECT_GT(swell.MedianKnuckle, still.MedianKnuckle + 0.1);
  // The refined surface today: its knuckles stand further out than the static mesh's
  // (median 0.23 of the child's width, worst 1.06: the rounding about the child's bone
  // takes the far corners of the junction's faces as its radius). The goal, under
  // 0.1, is not met; this guards against it getting worse.
  const Measured now = Measure(1.0, 8.0);
  EXPECT_EQ(now.Plain.Junctions, still.Junctions);
  EXPECT_LT(now.Plain.MedianKnuckle, 0.3);
  EXPECT_LT(now.Plain.WorstKnuckle, 1.3);
}

}
