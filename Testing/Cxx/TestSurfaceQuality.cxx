// SPDX-License-Identifier: BSD-3-Clause
// Close-up quality of the refined surface (issue 20), on the CPU refinement (which the
// GPU matches, Rendering.TestTreeRefinementMatchesGPU) of a generated tree at the paper's
// near distance, with the defaults and with the rounding floor, at level 64 (the measure of
// `treeremodel-bench surface`, Benchmarks/SurfaceQuality.h). Thresholds sit between the figures
// before the issue-20 changes and after them (docs/benchmarks.md), so reverting any one fails.
#include "SurfaceQuality.h"

#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkXfrogReader.h"

#include "TreeGenerator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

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
    const std::string path = std::string(TREEREMODEL_TEST_TEMP) + "/surface-quality-60-L3.obj";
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
      EXPECT_TRUE(
        treebench::MeasureSurface(base, refine->GetOutput(), bark ? m.Bark : m.Plain, error))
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

}
