// SPDX-License-Identifier: BSD-3-Clause
// Close-up quality of the refined surface (issue 20), on the CPU refinement (which the
// GPU matches, Rendering.TestTreeRefinementMatchesGPU) of a generated tree at the paper's
// near distance, with the defaults and with the rounding floor, at level 64 (the measure of
// `treeremodel-bench surface`, Benchmarks/SurfaceQuality.h). Thresholds sit between the figures
// before the issue-20 changes and after them (docs/benchmarks.md), so reverting any one fails.
#include "SurfaceQuality.h"

#include "vtkCell.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkXfrogReader.h"

#include "TreeArrayNames.h"
#include "TreeGenerator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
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
    Reader = vtkXfrogReader::New();
    Remodel = vtkTreeRemodeler::New();
    ASSERT_TRUE(Load(60, 3, Reader, Remodel));
  }
  static void TearDownTestSuite()
  {
    Remodel->Delete();
    Reader->Delete();
  }

  // Generates OptionsForBranchCount(branches, levels) (seed 2011, the bench's trees) and
  // remodels it.
  static bool Load(std::size_t branches,
    int levels,
    vtkXfrogReader* reader,
    vtkTreeRemodeler* remodel)
  {
    auto options = treeremodel::OptionsForBranchCount(branches, levels);
    options.Seed = 2011;
    // One file per process: ctest runs this suite's tests at once, each set-up writing it.
    const std::string path = std::string(TREEREMODEL_TEST_TEMP) + "/surface-quality-" +
      std::to_string(branches) + "-L" + std::to_string(levels) + "-" +
      std::to_string(static_cast<long>(getpid())) + ".obj";
    std::string error;
    if (!treeremodel::WriteXfrogObjFile(treeremodel::GenerateTree(options), options, path, error))
    {
      ADD_FAILURE() << error;
      return false;
    }
    reader->SetFileName(path.c_str());
    remodel->SetInputConnection(reader->GetOutputPort());
    remodel->Update();
    return remodel->GetOutput()->GetNumberOfCells() > 0;
  }

  // The bench's near view: Table 1's 13.5 at 3.5 bounding diagonals = 66.5, from the
  // side and a little above, CLI level falloff. The bark-less surface only when `bark` is
  // false (Measured::Bark then stays empty).
  static Measured Measure(double roundingLevel,
    double displacementLevel,
    double childWeightExponent = 3.0,
    vtkTreeRemodeler* remodel = nullptr,
    bool bark = true,
    double displacementBandLimit = 1.0)
  {
    remodel = remodel ? remodel : Remodel;
    vtkPolyData* base = remodel->GetOutput();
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
    for (const bool withBark : { false, true })
    {
      if (withBark && !bark)
      {
        break;
      }
      vtkNew<vtkTreeRefinement> refine;
      refine->SetInputData(base);
      refine->SetCameraPosition(const_cast<double*>(eye));
      refine->SetMaxTessellationLevel(64.0);
      refine->SetLevelFalloff(0.6);
      refine->SetRoundingLevel(roundingLevel);
      refine->SetDisplacementLevel(displacementLevel);
      refine->SetChildWeightExponent(childWeightExponent);
      refine->SetDisplacementBandLimit(displacementBandLimit);
      if (!withBark)
      {
        refine->SetDisplacementScale(0.0);
      }
      refine->Update();
      std::string error;
      EXPECT_TRUE(treebench::MeasureSurface(
        base, refine->GetOutput(), withBark ? m.Bark : m.Plain, error, remodel->GetOutput(1)))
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
  ASSERT_EQ(defaults->GetChildWeightExponent(), 3.0);
  const Measured now = Measure(1.0, 8.0);
  ASSERT_GT(now.Plain.Edges, 10000);
  ASSERT_GT(now.Plain.SectionsCut, 40);
  ASSERT_GE(now.Plain.TrunkSectionsCut, 1); // mid-bone, away from openings: 1 on this tree
  // The trunk within the roundness goal, 5 % (1.5 %; 9 % with ChildWeightExponent 1,
  // the children's first bones pushing the trunk's faces around their openings out, and 19 %
  // before that, when the blend of a bone's cylinder with the sphere around its neighbour's
  // end pulled joints towards the axis).
  EXPECT_LT(now.Plain.TrunkRoundness, 0.05);
  // ... also cut at eighths of its bones, away from openings (4 sections; 2.7 %, 12 % with
  // ChildWeightExponent 1).
  ASSERT_GE(now.Plain.TrunkEighthsCut, 3);
  EXPECT_LT(now.Plain.TrunkEighthsRoundness, 0.05);
  // The trunk without creases (1-3 % of its edges above 40 degrees).
  EXPECT_LT(Share(now.Plain.CreasesByLevel[0], now.Plain.EdgesByLevel[0]), 0.045);
  // The bark adds less than the bark-less creases again (the goal; 1.77 times, before 2.6
  // times): it fades where the faces are too coarse for it.
  EXPECT_LT(now.Bark.CreaseFraction(), 2.0 * now.Plain.CreaseFraction());
}

TEST_F(SurfaceQualityTest, TheBandLimitKeepsTheBarkWithoutItsAliasing)
{
  // The map sampled at the mipmap level each bone's faces can carry (DisplacementBandLimit 1,
  // the default): the bark adds a tenth to the bark-less creases (1.12 times) where at full
  // resolution it adds 85 % (the control, band limit off), and its relief still shows: the
  // trunk's sections stand 9 % off a circle with it, 1.5 % without.
  vtkNew<vtkTreeRefinement> defaults;
  ASSERT_EQ(defaults->GetDisplacementBandLimit(), 1.0);
  const Measured now = Measure(1.0, 8.0);
  EXPECT_LT(now.Bark.CreaseFraction(), 1.4 * now.Plain.CreaseFraction());
  ASSERT_GE(now.Bark.TrunkSectionsCut, 1);
  EXPECT_GT(now.Bark.TrunkRoundness, now.Plain.TrunkRoundness + 0.04);
  const Measured control = Measure(1.0, 8.0, 3.0, nullptr, true, -16.0);
  EXPECT_GT(control.Bark.CreaseFraction(), 1.4 * control.Plain.CreaseFraction());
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
  // Without the rounding floor the limbs' level-1 faces come back, with the bark in full
  // wherever the distance allows (DisplacementLevel 1) and at full resolution
  // (DisplacementBandLimit -16) the bark aliases, and with the children's first bones not
  // sharpened (ChildWeightExponent 1) the trunk bulges around their openings.
  const Measured before = Measure(1.0, 1.0, 1.0, nullptr, true, -16.0);
  EXPECT_GT(before.Plain.CreasesLevel1, 0);
  EXPECT_GT(Share(before.Plain.CreasesByLevel[2], before.Plain.EdgesByLevel[2]), 0.34);
  EXPECT_GT(before.Bark.CreaseFraction(), 2.0 * before.Plain.CreaseFraction());
  EXPECT_GT(before.Plain.MedianRoundness, 0.2);
  EXPECT_GT(before.Plain.TrunkRoundness, 0.05);
  EXPECT_GT(before.Plain.TrunkEighthsRoundness, 0.05);
}

TEST_F(SurfaceQualityTest, TheDefaultsRoundTheTrunkOfALargerTree)
{
  // The bench's 300-branch, 4-level tree near by, without bark: the trunk within 5 % with
  // the defaults (1.7 % at its one bone middle away from openings), and not without the
  // sharpening (8.7 %, the control).
  vtkNew<vtkXfrogReader> reader;
  vtkNew<vtkTreeRemodeler> remodel;
  ASSERT_TRUE(Load(300, 4, reader, remodel));
  const Measured now = Measure(1.0, 8.0, 3.0, remodel, false);
  ASSERT_GE(now.Plain.TrunkSectionsCut, 1);
  ASSERT_GE(now.Plain.TrunkEighthsCut, 2);
  EXPECT_LT(now.Plain.TrunkRoundness, 0.05);
  EXPECT_LT(now.Plain.TrunkEighthsRoundness, 0.05); // 1.8 %
  // Some limbs here run inside a neighbour (displaced children): their cut meets only the
  // neighbour's tube, which is left out rather than measured as theirs (6 cuts).
  EXPECT_GE(now.Plain.SectionsOnAnotherBranch, 1);
  const Measured control = Measure(1.0, 8.0, 1.0, remodel, false);
  EXPECT_GT(control.Plain.TrunkRoundness, 0.05);
  EXPECT_GT(control.Plain.TrunkEighthsRoundness, 0.05); // 8.9 %
}

// A copy of the base mesh with some vertices moved: `move` gets the vertex, its bones and
// weights (4 each) and changes the point in place.
template<typename Move>
vtkSmartPointer<vtkPolyData> Moved(vtkPolyData* base, const Move& move)
{
  auto moved = vtkSmartPointer<vtkPolyData>::New();
  moved->DeepCopy(base);
  vtkDataArray* ids = moved->GetPointData()->GetArray(treeremodel::arrays::BoneIds);
  vtkDataArray* weights = moved->GetPointData()->GetArray(treeremodel::arrays::BoneWeights);
  EXPECT_TRUE(ids && weights && ids->GetNumberOfComponents() == 4);
  for (vtkIdType p = 0; ids && weights && p < moved->GetNumberOfPoints(); ++p)
  {
    double x[3], b[4], w[4];
    moved->GetPoint(p, x);
    ids->GetTuple(p, b);
    weights->GetTuple(p, w);
    move(x, b, w);
    moved->GetPoints()->SetPoint(p, x);
  }
  return moved;
}

// p pushed away from the line of bone b by `by` (a length), or scaled from it by 1 + `by`
// (relative).
void PushFromBone(vtkPolyData* base, vtkIdType b, double x[3], double by, bool relative)
{
  double a[3], e[3];
  base->GetFieldData()->GetArray(treeremodel::arrays::BoneStart)->GetTuple(b, a);
  base->GetFieldData()->GetArray(treeremodel::arrays::BoneEnd)->GetTuple(b, e);
  const double ab[3] = { e[0] - a[0], e[1] - a[1], e[2] - a[2] };
  const double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
  double t =
    l2 > 0 ? ((x[0] - a[0]) * ab[0] + (x[1] - a[1]) * ab[1] + (x[2] - a[2]) * ab[2]) / l2 : 0;
  t = std::min(1.0, std::max(0.0, t));
  double r[3], length = 0.0;
  for (int k = 0; k < 3; ++k)
  {
    r[k] = x[k] - (a[k] + t * ab[k]);
    length += r[k] * r[k];
  }
  length = std::sqrt(length);
  const double f = relative ? by : (length > 0.0 ? by / length : 0.0);
  for (int k = 0; k < 3; ++k)
  {
    x[k] += f * r[k];
  }
}

TEST_F(SurfaceQualityTest, KnucklesAreMeasuredAgainstTheRoundTubes)
{
  vtkPolyData* base = Remodel->GetOutput();
  vtkPolyData* skeleton = Remodel->GetOutput(1);
  std::string error;
  // The static mesh's vertices lie on the tubes: the calibration finds the squares' corners
  // at sqrt(2) half widths, and measured at its vertices alone the median collar stands
  // about 0 out. Its flat faces do not: the funnel from a knuckle's opening (the parent's
  // width across) to the child's first ring stands out of both tubes, 0.10 of the child's
  // width at the median junction.
  const treebench::KnuckleOptions defaults;
  treebench::SurfaceQuality still, corners;
  ASSERT_TRUE(treebench::MeasureSurface(base, base, still, error, skeleton)) << error;
  ASSERT_TRUE(
    treebench::MeasureSurface(base, base, corners, error, skeleton, { defaults.Blend, 1 }))
    << error;
  ASSERT_GT(still.Junctions, 50);
  EXPECT_NEAR(still.TubeScale, std::sqrt(2.0), 0.15);
  EXPECT_LT(corners.MedianKnuckle, 0.02);
  EXPECT_GT(still.MedianKnuckle, 0.05);
  EXPECT_LT(still.MedianKnuckle, 0.15);
  // The fillet only forgives: never more than the sharp union, and at most a quarter of the
  // blend (0.4 widths) less; with no blend it is the sharp union.
  EXPECT_LE(still.MedianKnuckle, still.SharpMedianKnuckle);
  EXPECT_GE(still.WorstKnuckle, still.SharpWorstKnuckle - 0.25 * defaults.Blend);
  treebench::SurfaceQuality sharp;
  ASSERT_TRUE(
    treebench::MeasureSurface(base, base, sharp, error, skeleton, { 0.0, defaults.Samples }))
    << error;
  EXPECT_EQ(sharp.MedianKnuckle, still.SharpMedianKnuckle);
  EXPECT_EQ(sharp.WorstKnuckle, still.SharpWorstKnuckle);
  // Without a skeleton there is nothing to measure against.
  treebench::SurfaceQuality none;
  ASSERT_TRUE(treebench::MeasureSurface(base, base, none, error));
  EXPECT_EQ(none.Junctions, 0);

  // A control: every vertex pushed 30 % further from its first bone stands out past the goal.
  const auto swollen = Moved(base,
    [base](double x[3], const double b[4], const double*)
    { PushFromBone(base, static_cast<vtkIdType>(b[0]), x, 0.3, true); });
  treebench::SurfaceQuality swell;
  ASSERT_TRUE(treebench::MeasureSurface(base, swollen, swell, error, skeleton)) << error;
  EXPECT_GT(swell.MedianKnuckle, still.MedianKnuckle + 0.1);
  EXPECT_GT(swell.MedianKnuckle, 0.1);

  // A control on the collar alone: only the vertices that weigh a child's first bone (its
  // first rings, the knuckle's opening) pushed from that bone by 0.3 of the child's round
  // width, a flare at every child's root and nothing else moved. A measure that left the
  // collar faces out, or forgave a swollen root as a fillet, would not see it.
  vtkDataArray* widths = skeleton->GetPointData()->GetArray(treeremodel::arrays::Width);
  vtkDataArray* arcs = base->GetFieldData()->GetArray(treeremodel::arrays::BoneArcLength);
  vtkDataArray* levels = base->GetFieldData()->GetArray(treeremodel::arrays::BoneLevel);
  ASSERT_TRUE(widths && arcs && levels);
  const double scale = still.TubeScale;
  const auto flared = Moved(base,
    [&](double x[3], const double b[4], const double w[4])
    {
      for (int k = 0; k < 4; ++k)
      {
        const auto bone = static_cast<vtkIdType>(b[k]);
        if (w[k] > 0.0 && bone >= 0 && arcs->GetComponent(bone, 0) <= 0.0 &&
          levels->GetComponent(bone, 0) >= 1.0)
        {
          const double width =
            scale * widths->GetComponent(skeleton->GetCell(bone)->GetPointId(0), 0);
          PushFromBone(base, bone, x, 0.3 * width, false);
          return;
        }
      }
    });
  treebench::SurfaceQuality flare;
  ASSERT_TRUE(treebench::MeasureSurface(base, flared, flare, error, skeleton)) << error;
  EXPECT_GT(flare.MedianKnuckle, 0.1);
  EXPECT_GT(flare.MedianKnuckle, still.MedianKnuckle + 0.1);
  EXPECT_GT(flare.KnucklesAboveGoal, still.Junctions / 2);

  // A control on the neighbours: only the roots of level-2 and -3 branches flared so. A
  // level-1 limb's collar on the trunk stays as it was (those roots are junctions of their
  // own), where the measure as it was (every vertex near by against every tube) counts them
  // at the limb's junction too.
  const auto deeper = Moved(base,
    [&](double x[3], const double b[4], const double w[4])
    {
      for (int k = 0; k < 4; ++k)
      {
        const auto bone = static_cast<vtkIdType>(b[k]);
        if (w[k] > 0.0 && bone >= 0 && arcs->GetComponent(bone, 0) <= 0.0 &&
          levels->GetComponent(bone, 0) >= 2.0)
        {
          const double width =
            scale * widths->GetComponent(skeleton->GetCell(bone)->GetPointId(0), 0);
          PushFromBone(base, bone, x, 0.3 * width, false);
          return;
        }
      }
    });
  const treebench::KnuckleOptions asBefore{ 0.0, 1, false };
  treebench::SurfaceQuality deep, deepBefore, stillBefore;
  ASSERT_TRUE(treebench::MeasureSurface(base, deeper, deep, error, skeleton)) << error;
  ASSERT_TRUE(treebench::MeasureSurface(base, deeper, deepBefore, error, skeleton, asBefore));
  ASSERT_TRUE(treebench::MeasureSurface(base, base, stillBefore, error, skeleton, asBefore));
  ASSERT_EQ(deep.KnuckleByJunction.size(), still.KnuckleByJunction.size());
  ASSERT_EQ(deepBefore.KnuckleByJunction.size(), still.KnuckleByJunction.size());
  int limbs = 0, limbsChanged = 0, limbsChangedBefore = 0, deeperJunctions = 0, deeperRose = 0;
  for (std::size_t i = 0; i < still.KnuckleByJunction.size(); ++i)
  {
    if (still.KnuckleLevel[i] == 1)
    {
      ++limbs;
      limbsChanged += deep.KnuckleByJunction[i] != still.KnuckleByJunction[i];
      limbsChangedBefore +=
        deepBefore.KnuckleByJunction[i] > stillBefore.KnuckleByJunction[i] + 0.05;
    }
    else
    {
      ++deeperJunctions;
      deeperRose += deep.KnuckleByJunction[i] > still.KnuckleByJunction[i] + 0.1;
    }
  }
  EXPECT_GT(limbs, 5);
  EXPECT_EQ(limbsChanged, 0);
  EXPECT_GT(limbsChangedBefore, 0);
  EXPECT_GT(deeperRose, deeperJunctions / 2);

  // The refined surface today (near view, defaults): its collars stand about as far out as
  // the static mesh's faces (median 0.12 of the child's width, worst 0.49: the refinement
  // rounds the base mesh's funnels, it does not narrow them). The goal, under 0.1,
  // is not met; this guards against it getting worse.
  const Measured now = Measure(1.0, 8.0);
  EXPECT_EQ(now.Plain.Junctions, still.Junctions);
  EXPECT_LT(now.Plain.MedianKnuckle, 0.15);
  EXPECT_LT(now.Plain.WorstKnuckle, 0.65);
}

}
