// SPDX-License-Identifier: BSD-3-Clause
// vtkWindAnimator, vtkSkinDeformer and the posed vtkTreeRefinement through the
// pipeline: time information, determinism, shallow outputs, closed posed surfaces,
// and errors on input that cannot be posed. Also the refinement parameters it shares
// with the mapper (defaults, ranges, MTime) and the displacement image conversion.
#include "TestUtilities.h"

#include "TreeFaceBones.h"
#include "TreeRefinementMath.h"
#include "TreeRefinementParameters.h"

#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationIntegerVectorKey.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkShortArray.h"
#include "vtkSkinDeformer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkUnsignedCharArray.h"
#include "vtkWindAnimator.h"
#include "vtkXfrogReader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace treeremodel;

namespace
{
struct AnimatedPipeline
{
  vtkNew<vtkXfrogReader> Reader;
  vtkNew<vtkTreeRemodeler> Remodeler;
  vtkNew<vtkWindAnimator> Wind;
  vtkNew<vtkSkinDeformer> Deformer;

  AnimatedPipeline()
  {
    this->Reader->SetFileName(TREEREMODEL_TEST_DATA "/sample-tree.obj");
    this->Remodeler->SetInputConnection(this->Reader->GetOutputPort());
    this->Wind->SetInputConnection(this->Remodeler->GetOutputPort());
    this->Deformer->SetInputConnection(this->Wind->GetOutputPort());
  }
};

vtkDataArray* Poses(vtkPolyData* mesh)
{
  return mesh->GetFieldData()->GetArray("BonePose");
}

double MaxDifference(vtkDataArray* a, vtkDataArray* b)
{
  double d = 0.0;
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
  {
    for (int c = 0; c < a->GetNumberOfComponents(); ++c)
    {
      d = std::max(d, std::fabs(a->GetComponent(i, c) - b->GetComponent(i, c)));
    }
  }
  return d;
}

bool AllFinite(vtkPoints* points)
{
  for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i)
  {
    double p[3];
    points->GetPoint(i, p);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    {
      return false;
    }
  }
  return true;
}
} // namespace

TEST(WindAnimator, ReportsItsTimeStepsAndPosesAtTheRequestedTime)
{
  AnimatedPipeline p;
  p.Wind->SetTimeRange(0.0, 4.0);
  p.Wind->SetNumberOfTimeSteps(97);
  p.Wind->UpdateInformation();
  vtkInformation* info = p.Wind->GetOutputInformation(0);
  ASSERT_TRUE(info->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS()));
  EXPECT_EQ(info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()), 97);
  const double* range = info->Get(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  EXPECT_EQ(range[0], 0.0);
  EXPECT_EQ(range[1], 4.0);
  const double* steps = info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  EXPECT_DOUBLE_EQ(steps[1], 4.0 / 96.0);

  ASSERT_EQ(p.Wind->UpdateTimeStep(1.5), 1);
  vtkPolyData* out = p.Wind->GetOutput();
  EXPECT_EQ(out->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()), 1.5);
  EXPECT_EQ(p.Wind->GetLastTime(), 1.5);
  vtkDataArray* poses = Poses(out);
  ASSERT_NE(poses, nullptr);
  EXPECT_EQ(poses->GetNumberOfComponents(), 12);
  EXPECT_EQ(poses->GetNumberOfTuples(),
    p.Remodeler->GetOutput()->GetFieldData()->GetArray("BoneStart")->GetNumberOfTuples());
  vtkNew<vtkFloatArray> first;
  first->DeepCopy(poses);

  // The output shares the input's geometry and arrays: only the poses are new.
  EXPECT_EQ(out->GetPoints(), p.Remodeler->GetOutput()->GetPoints());
  EXPECT_EQ(out->GetPointData()->GetArray("BoneWeights"),
    p.Remodeler->GetOutput()->GetPointData()->GetArray("BoneWeights"));
  EXPECT_EQ(Poses(p.Remodeler->GetOutput()), nullptr);

  ASSERT_EQ(p.Wind->UpdateTimeStep(2.5), 1);
  EXPECT_GT(MaxDifference(first, Poses(p.Wind->GetOutput())), 1e-3) << "the tree moves";
  ASSERT_EQ(p.Wind->UpdateTimeStep(1.5), 1);
  EXPECT_EQ(MaxDifference(first, Poses(p.Wind->GetOutput())), 0.0) << "deterministic";

  // No wind: the identity exactly.
  p.Wind->SetWindStrength(0.0);
  ASSERT_EQ(p.Wind->UpdateTimeStep(1.5), 1);
  vtkDataArray* calm = Poses(p.Wind->GetOutput());
  for (vtkIdType b = 0; b < calm->GetNumberOfTuples(); ++b)
  {
    for (int c = 0; c < 12; ++c)
    {
      ASSERT_EQ(calm->GetComponent(b, c), (c == 0 || c == 5 || c == 10) ? 1.0 : 0.0);
    }
  }
}

TEST(WindAnimator, RejectsInputWithoutBones)
{
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(TREEREMODEL_TEST_DATA "/sample-tree.obj");
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputConnection(reader->GetOutputPort());
  std::string errors;
  EXPECT_EQ(UpdateQuietly(wind, &errors), 0);
  EXPECT_NE(errors.find("BoneStart"), std::string::npos) << errors;
  EXPECT_EQ(wind->GetOutput()->GetNumberOfPoints(), 0);
}

// MaximumPosedLevel L: every bone that drawing the levels <= L needs (its own level, or a
// face of those levels weighted to it) has exactly the full animator's pose; the rest keep
// the rest pose, and going back to -1 poses every bone again.
TEST(WindAnimator, MaximumPosedLevelPosesTheDrawnLevelsExactly)
{
  AnimatedPipeline full;
  vtkNew<vtkWindAnimator> limited;
  limited->SetInputConnection(full.Remodeler->GetOutputPort());
  full.Wind->Update();
  vtkPolyData* mesh = full.Remodeler->GetOutput();
  vtkDataArray* boneLevel = mesh->GetFieldData()->GetArray("BoneLevel");
  vtkDataArray* faceLevel = mesh->GetCellData()->GetArray("Level");
  const treeremodel::FaceBoneArrays lists = treeremodel::FaceBonesOf(mesh);
  vtkDataArray* offset = lists.Offset;
  vtkDataArray* count = lists.Count;
  vtkDataArray* faceBones = lists.Bones;
  ASSERT_TRUE(boneLevel && faceLevel && offset && count && faceBones);
  const vtkIdType bones = boneLevel->GetNumberOfTuples();
  int deepest = 0;
  for (vtkIdType b = 0; b < bones; ++b)
  {
    deepest = std::max(deepest, static_cast<int>(boneLevel->GetComponent(b, 0)));
  }
  ASSERT_GE(deepest, 2) << "the sample tree has trunk, branches and twigs";
  for (const double strength : { 0.5, 1.0, 3.0 })
  {
    full.Wind->SetWindStrength(strength);
    limited->SetWindStrength(strength);
    // up and back down: a bone posed before and left out now returns to the rest pose
    std::vector<int> levels;
    for (int level = 0; level < deepest; ++level)
    {
      levels.push_back(level);
    }
    levels.insert(levels.end(), levels.rbegin() + 1, levels.rend());
    for (const int level : levels)
    {
      limited->SetMaximumPosedLevel(level);
      // the faces of the levels <= L and the bones they need
      std::vector<char> needed(static_cast<std::size_t>(bones), 0);
      for (vtkIdType b = 0; b < bones; ++b)
      {
        needed[static_cast<std::size_t>(b)] = boneLevel->GetComponent(b, 0) <= level;
      }
      for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c)
      {
        if (faceLevel->GetComponent(c, 0) <= level)
        {
          const auto first = static_cast<vtkIdType>(offset->GetComponent(c, 0));
          for (vtkIdType i = 0; i < count->GetComponent(c, 0); ++i)
          {
            needed[static_cast<std::size_t>(faceBones->GetComponent(first + i, 0))] = 1;
          }
        }
      }
      for (const double time : { 0.3, 1.7, 4.2 })
      {
        ASSERT_EQ(full.Wind->UpdateTimeStep(time), 1);
        ASSERT_EQ(limited->UpdateTimeStep(time), 1);
        vtkDataArray* all = Poses(full.Wind->GetOutput());
        vtkDataArray* some = Poses(limited->GetOutput());
        ASSERT_EQ(some->GetNumberOfTuples(), bones);
        EXPECT_LT(limited->GetLastPosedBones(), bones) << "level " << level;
        // POSED_BONES lists the posed bones, ascending: every bone drawn, and no other
        // bone but an identity
        ASSERT_TRUE(
          some->HasInformation() && some->GetInformation()->Has(vtkWindAnimator::POSED_BONES()))
          << "level " << level;
        EXPECT_FALSE(
          all->HasInformation() && all->GetInformation()->Has(vtkWindAnimator::POSED_BONES()))
          << "every bone posed: no key";
        const int listed = some->GetInformation()->Length(vtkWindAnimator::POSED_BONES());
        const int* ids = some->GetInformation()->Get(vtkWindAnimator::POSED_BONES());
        EXPECT_EQ(listed, limited->GetLastPosedBones());
        std::vector<char> inList(static_cast<std::size_t>(bones), 0);
        for (int i = 0; i < listed; ++i)
        {
          ASSERT_TRUE(ids[i] >= 0 && ids[i] < bones && (i == 0 || ids[i] > ids[i - 1]));
          inList[static_cast<std::size_t>(ids[i])] = 1;
        }
        vtkIdType rest = 0;
        for (vtkIdType b = 0; b < bones; ++b)
        {
          bool same = true, identity = true;
          for (int c = 0; c < 12; ++c)
          {
            same = same && some->GetComponent(b, c) == all->GetComponent(b, c);
            identity =
              identity && some->GetComponent(b, c) == ((c == 0 || c == 5 || c == 10) ? 1.0 : 0.0);
          }
          ASSERT_TRUE(inList[static_cast<std::size_t>(b)] || identity)
            << "bone " << b << " is not listed as posed but moved";
          ASSERT_TRUE(inList[static_cast<std::size_t>(b)] || !needed[static_cast<std::size_t>(b)])
            << "bone " << b << " is drawn but not listed as posed";
          if (needed[static_cast<std::size_t>(b)])
          {
            ASSERT_TRUE(same) << "bone " << b << " of level " << boneLevel->GetComponent(b, 0)
                              << ", posed levels <= " << level << ", t = " << time << ", strength "
                              << strength;
          }
          else
          {
            ASSERT_TRUE(identity) << "bone " << b << " not drawn keeps the rest pose";
            ++rest;
          }
        }
        EXPECT_GT(rest, 0);
      }
    }
  }
  // Every level again, at the same time: the limit's change alone re-executes.
  limited->SetMaximumPosedLevel(-1);
  ASSERT_EQ(limited->UpdateTimeStep(4.2), 1);
  EXPECT_EQ(limited->GetLastPosedBones(), bones);
  EXPECT_EQ(MaxDifference(Poses(limited->GetOutput()), Poses(full.Wind->GetOutput())), 0.0);
  vtkDataArray* every = Poses(limited->GetOutput());
  EXPECT_FALSE(
    every->HasInformation() && every->GetInformation()->Has(vtkWindAnimator::POSED_BONES()))
    << "every bone posed again: the key goes";
}

// A mesh that stores its face lists (StoreFaceBones) and one that derives them need the same
// bones posed at each MaximumPosedLevel: the animator reads the stored lists of the one and the
// corners' BoneIds of the other, which name the same bones.
TEST(WindAnimator, MaximumPosedLevelIsTheSameWithStoredFaceLists)
{
  AnimatedPipeline derived;
  derived.Remodeler->Update();
  vtkNew<vtkPolyData> stored;
  stored->ShallowCopy(derived.Remodeler->GetOutput());
  treeremodel::AddFaceBones(stored, treeremodel::DeriveFaceBones(stored));
  ASSERT_TRUE(treeremodel::HasStoredFaceBones(stored));
  vtkNew<vtkWindAnimator> fromStored;
  fromStored->SetInputData(stored);
  int posedAtLevel0 = -1;
  for (const int level : { 0, 1, 2 })
  {
    derived.Wind->SetMaximumPosedLevel(level);
    fromStored->SetMaximumPosedLevel(level);
    ASSERT_EQ(derived.Wind->UpdateTimeStep(1.3), 1);
    ASSERT_EQ(fromStored->UpdateTimeStep(1.3), 1);
    EXPECT_EQ(fromStored->GetLastPosedBones(), derived.Wind->GetLastPosedBones()) << level;
    EXPECT_EQ(MaxDifference(Poses(fromStored->GetOutput()), Poses(derived.Wind->GetOutput())), 0.0)
      << level;
    if (level == 0)
    {
      posedAtLevel0 = derived.Wind->GetLastPosedBones();
    }
  }
  // the limit matters: level 0 poses fewer bones than level 2
  EXPECT_LT(posedAtLevel0, derived.Wind->GetLastPosedBones());
}

// The pose array is reused between frames (no new 12-float array per bone each frame), and
// marked modified so that the mapper uploads it again.
TEST(WindAnimator, ReusesItsPoseArrayAndMarksItModified)
{
  AnimatedPipeline p;
  ASSERT_EQ(p.Wind->UpdateTimeStep(1.0), 1);
  vtkDataArray* first = Poses(p.Wind->GetOutput());
  const vtkMTimeType firstTime = first->GetMTime();
  vtkNew<vtkFloatArray> copy;
  copy->DeepCopy(first);
  ASSERT_EQ(p.Wind->UpdateTimeStep(2.0), 1);
  vtkDataArray* second = Poses(p.Wind->GetOutput());
  EXPECT_EQ(second, first);
  EXPECT_GT(second->GetMTime(), firstTime);
  EXPECT_GT(MaxDifference(copy, second), 1e-3) << "the values are the new time's";
}

TEST(SkinDeformer, StrongWindKeepsTheBaseMeshOneClosedSurface)
{
  AnimatedPipeline p;
  p.Wind->SetWindStrength(4.0);
  ASSERT_EQ(p.Deformer->UpdateTimeStep(2.0), 1);
  vtkPolyData* rest = p.Remodeler->GetOutput();
  vtkPolyData* posed = p.Deformer->GetOutput();
  ASSERT_EQ(posed->GetNumberOfPoints(), rest->GetNumberOfPoints());
  ASSERT_EQ(posed->GetNumberOfCells(), rest->GetNumberOfCells());
  EXPECT_EQ(posed->GetPolys(), rest->GetPolys()) << "connectivity is shared, not rebuilt";
  EXPECT_TRUE(AllFinite(posed->GetPoints()));
  EXPECT_EQ(Poses(posed), nullptr) << "the output is posed already";

  // Moved, but still one closed manifold surface open only at the trunk base.
  EXPECT_GT(MaxDifference(posed->GetPoints()->GetData(), rest->GetPoints()->GetData()), 1e-3);
  EXPECT_EQ(CountEdges(posed, false, true), 0);
  EXPECT_EQ(CountEdges(posed, true, false), 4);
  EXPECT_EQ(CountRegions(posed), 1);

  // The posed bones: each bone's end moved by its own pose; the trunk's root stays.
  vtkDataArray* restStart = rest->GetFieldData()->GetArray("BoneStart");
  vtkDataArray* posedStart = posed->GetFieldData()->GetArray("BoneStart");
  ASSERT_NE(posedStart, restStart);
  double a[3], b[3];
  restStart->GetTuple(0, a);
  posedStart->GetTuple(0, b);
  EXPECT_NEAR(a[0], b[0], 1e-5);
  EXPECT_NEAR(a[1], b[1], 1e-5);
  EXPECT_NEAR(a[2], b[2], 1e-5);
  EXPECT_GT(MaxDifference(restStart, posedStart), 1e-3);
}

TEST(SkinDeformer, PassesAnUnposedMeshThroughAndRejectsBadPoses)
{
  AnimatedPipeline p;
  vtkNew<vtkSkinDeformer> direct;
  direct->SetInputConnection(p.Remodeler->GetOutputPort());
  ASSERT_EQ(UpdateQuietly(direct), 1);
  EXPECT_EQ(direct->GetOutput()->GetPoints(), p.Remodeler->GetOutput()->GetPoints());

  // A BonePose of the wrong shape: a clear error naming the array, no output.
  vtkNew<vtkPolyData> bad;
  bad->ShallowCopy(p.Remodeler->GetOutput());
  vtkNew<vtkFloatArray> poses;
  poses->SetName("BonePose");
  poses->SetNumberOfComponents(9);
  poses->SetNumberOfTuples(3);
  poses->FillValue(0.0f);
  bad->GetFieldData()->AddArray(poses);
  vtkNew<vtkSkinDeformer> deformer;
  deformer->SetInputData(bad);
  std::string errors;
  EXPECT_EQ(UpdateQuietly(deformer, &errors), 0);
  EXPECT_NE(errors.find("BonePose"), std::string::npos) << errors;
  vtkNew<vtkTreeRefinement> refinement;
  refinement->SetInputData(bad);
  EXPECT_EQ(UpdateQuietly(refinement, &errors), 0);
  EXPECT_NE(errors.find("BonePose"), std::string::npos) << errors;
}

TEST(TreeRefinement, PosedRefinementStaysOneClosedSurface)
{
  AnimatedPipeline p;
  p.Wind->SetWindStrength(4.0);
  p.Wind->SetTime(2.0);
  vtkNew<vtkTreeRefinement> posed, rest;
  posed->SetInputConnection(p.Wind->GetOutputPort());
  rest->SetInputConnection(p.Remodeler->GetOutputPort());
  p.Remodeler->Update();
  double bounds[6];
  p.Remodeler->GetOutput()->GetBounds(bounds);
  const double eye[3] = { 0.5 * (bounds[0] + bounds[1]),
    0.5 * (bounds[2] + bounds[3]),
    bounds[5] + 0.5 * (bounds[3] - bounds[2]) };
  posed->SetCameraPosition(eye);
  rest->SetCameraPosition(eye);
  ASSERT_EQ(UpdateQuietly(posed), 1);
  ASSERT_EQ(UpdateQuietly(rest), 1);
  vtkPolyData* a = posed->GetOutput();
  vtkPolyData* r = rest->GetOutput();
  ASSERT_GT(a->GetNumberOfCells(), p.Remodeler->GetOutput()->GetNumberOfCells());
  EXPECT_EQ(a->GetNumberOfCells(), r->GetNumberOfCells()) << "levels come from the rest pose";
  EXPECT_TRUE(AllFinite(a->GetPoints()));
  EXPECT_GT(MaxDifference(a->GetPoints()->GetData(), r->GetPoints()->GetData()), 1e-3);
  EXPECT_EQ(CountEdges(a, false, true), 0);
  EXPECT_EQ(CountEdges(a, true, false), CountEdges(r, true, false)) << "no new boundary";
  EXPECT_EQ(CountRegions(a), 1);
}

// The defaults and ranges the mapper's accessors and vtkTreeRefinement's had before
// they were written once (treeremodel::refine::Parameters).
TEST(TreeRefinement, ParametersKeepTheirDefaultsRangesAndMTime)
{
  vtkNew<vtkTreeRefinement> r;
  EXPECT_EQ(r->GetMaxTessellationLevel(), 16.0);
  EXPECT_EQ(r->GetMaxTessellationDistance(), 0.0);
  EXPECT_EQ(r->GetTessellationStartDistance(), 0.0);
  EXPECT_EQ(r->GetLevelFalloff(), 0.5);
  EXPECT_EQ(r->GetWidthMode(), 1);
  EXPECT_EQ(r->GetMinimumWidthFraction(), 0.05);
  EXPECT_EQ(r->GetJunctionFalloff(), 2.0);
  EXPECT_EQ(r->GetDisplacementScale(), 0.15);
  EXPECT_EQ(r->GetLevelCullDistance(0), 0.0);

  EXPECT_EQ(r->GetMaxTessellationLevelMinValue(), 1.0);
  EXPECT_EQ(r->GetMaxTessellationLevelMaxValue(), 64.0);
  EXPECT_EQ(r->GetMaxTessellationDistanceMaxValue(), VTK_DOUBLE_MAX);
  EXPECT_EQ(r->GetTessellationStartDistanceMinValue(), 0.0);
  EXPECT_EQ(r->GetWidthModeMaxValue(), 1);
  EXPECT_EQ(r->GetJunctionFalloffMaxValue(), 1000.0);
  r->SetMaxTessellationLevel(100.0);
  EXPECT_EQ(r->GetMaxTessellationLevel(), 64.0);
  r->SetLevelFalloff(-1.0);
  EXPECT_EQ(r->GetLevelFalloff(), 0.0);
  r->SetJunctionFalloff(0.5);
  EXPECT_EQ(r->GetJunctionFalloff(), 1.0);
  r->SetWidthMode(7);
  EXPECT_EQ(r->GetWidthMode(), 1);
  r->SetMinimumWidthFraction(2.0);
  EXPECT_EQ(r->GetMinimumWidthFraction(), 1.0);
  r->SetDisplacementScale(-3.0); // not clamped
  EXPECT_EQ(r->GetDisplacementScale(), -3.0);

  // Modified() on a change only, the cull distances included.
  vtkMTimeType t = r->GetMTime();
  r->SetMaxTessellationLevel(64.0);
  r->SetDisplacementScale(-3.0);
  r->SetLevelCullDistance(2, 0.0);
  r->RemoveAllLevelCullDistances();
  EXPECT_EQ(r->GetMTime(), t);
  r->SetLevelCullDistance(2, 5.0);
  EXPECT_GT(r->GetMTime(), t);
  EXPECT_EQ(r->GetLevelCullDistance(2), 5.0);
  t = r->GetMTime();
  r->SetLevelCullDistance(2, 5.0);
  EXPECT_EQ(r->GetMTime(), t);
  r->SetLevelCullDistance(3, -1.0); // counts as 0: no change
  EXPECT_EQ(r->GetMTime(), t);
  r->RemoveAllLevelCullDistances();
  EXPECT_GT(r->GetMTime(), t);
  EXPECT_EQ(r->GetLevelCullDistance(2), 0.0);
  t = r->GetMTime();
  r->SetTessellationStartDistance(1.0);
  EXPECT_GT(r->GetMTime(), t);
}

TEST(TreeRefinement, DisplacementImagesAreScaledByTheirTypeRange)
{
  auto convert = [](vtkDataArray* scalars, int width, treeremodel::refine::DisplacementMap& map)
  {
    vtkNew<vtkImageData> image;
    image->SetDimensions(width, 1, 1);
    if (scalars)
    {
      image->GetPointData()->SetScalars(scalars);
    }
    std::string error;
    const bool ok = treeremodel::DisplacementMapFromImage(image, map, error);
    EXPECT_EQ(ok, error.empty()) << error;
    return ok;
  };
  treeremodel::refine::DisplacementMap map;
  vtkNew<vtkUnsignedCharArray> bytes;
  bytes->SetNumberOfComponents(2); // only the first component is read
  bytes->InsertNextTuple2(0, 9);
  bytes->InsertNextTuple2(255, 9);
  bytes->InsertNextTuple2(51, 9);
  ASSERT_TRUE(convert(bytes, 3, map));
  EXPECT_EQ(map.Width, 3);
  EXPECT_EQ(map.Height, 1);
  ASSERT_EQ(map.Values.size(), 3u);
  EXPECT_EQ(map.Values[0], 0.0f);
  EXPECT_EQ(map.Values[1], 1.0f);
  EXPECT_EQ(map.Values[2], 0.2f);

  vtkNew<vtkShortArray> shorts;
  shorts->InsertNextValue(VTK_SHORT_MIN);
  shorts->InsertNextValue(VTK_SHORT_MAX);
  ASSERT_TRUE(convert(shorts, 2, map));
  EXPECT_EQ(map.Values[0], 0.0f);
  EXPECT_EQ(map.Values[1], 1.0f);

  vtkNew<vtkFloatArray> floats; // used as they are
  floats->InsertNextValue(0.25f);
  floats->InsertNextValue(1.5f);
  ASSERT_TRUE(convert(floats, 2, map));
  EXPECT_EQ(map.Values[0], 0.25f);
  EXPECT_EQ(map.Values[1], 1.5f);

  treeremodel::refine::DisplacementMap untouched;
  EXPECT_FALSE(convert(nullptr, 2, untouched));
  EXPECT_FALSE(convert(floats, 3, untouched)); // fewer values than points
  EXPECT_TRUE(untouched.Values.empty());
}
