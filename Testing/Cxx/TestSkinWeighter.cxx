// SPDX-License-Identifier: BSD-3-Clause
// vtkSkinWeighter's SelectedBone output (paper, Figure 3b): the one bone's weight at every
// vertex, as the skin and the face lists give it, a different field for another bone, a
// partition of unity over all bones, and a bone the tree does not have refused.
#include "TestUtilities.h"

#include "vtkBranchWrapper.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSkeletonExtractor.h"
#include "vtkSkinWeighter.h"
#include "vtkXfrogReader.h"

#include "TreeArrayNames.h"
#include "TreeFaceBones.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace treeremodel;

namespace
{
struct WeightedTree
{
  vtkNew<vtkXfrogReader> Reader;
  vtkNew<vtkSkeletonExtractor> Skeleton;
  vtkNew<vtkBranchWrapper> Wrapper;
  vtkNew<vtkSkinWeighter> Weighter;

  WeightedTree()
  {
    TreeGeneratorOptions options;
    options.Seed = 4;
    options.Levels = 3;
    options.ChildrenPerBranch = { 3, 2 };
    const auto path = WriteTemporaryTree(GenerateTree(options), options, "skin-selected");
    this->Reader->SetFileName(path.c_str());
    this->Skeleton->SetInputConnection(this->Reader->GetOutputPort());
    this->Wrapper->SetInputConnection(this->Skeleton->GetOutputPort());
    this->Weighter->SetInputConnection(this->Wrapper->GetOutputPort());
  }

  vtkIdType Bones()
  {
    return this->Wrapper->GetOutput()
      ->GetFieldData()
      ->GetArray(arrays::BoneStart)
      ->GetNumberOfTuples();
  }

  /// SelectedBoneWeight for `bone` (empty where the filter failed or wrote none).
  std::vector<double> Selected(int bone, std::string* errors = nullptr)
  {
    this->Weighter->SetSelectedBone(bone);
    std::vector<double> values;
    if (UpdateQuietly(this->Weighter, errors) != 1)
    {
      return values;
    }
    vtkDataArray* a = this->Weighter->GetOutput()->GetPointData()->GetArray("SelectedBoneWeight");
    for (vtkIdType i = 0; a && i < a->GetNumberOfTuples(); ++i)
    {
      values.push_back(a->GetComponent(i, 0));
    }
    return values;
  }
};
} // namespace

TEST(SkinWeighter, SelectedBoneWeightIsThatBonesSkinWeight)
{
  WeightedTree tree;
  ASSERT_TRUE(tree.Selected(-1).empty()) << "no SelectedBoneWeight unless asked";
  ASSERT_EQ(UpdateQuietly(tree.Weighter), 1);
  ASSERT_EQ(tree.Weighter->GetOutput()->GetPointData()->GetArray("SelectedBoneWeight"), nullptr);
  const vtkIdType bones = tree.Bones();
  ASSERT_GT(bones, 4);

  const int bone = 1;
  const std::vector<double> selected = tree.Selected(bone);
  vtkPolyData* mesh = tree.Weighter->GetOutput();
  const vtkIdType np = mesh->GetNumberOfPoints();
  ASSERT_EQ(static_cast<vtkIdType>(selected.size()), np);
  vtkPointData* pd = mesh->GetPointData();
  ASSERT_NE(pd->GetScalars(), nullptr);
  EXPECT_STREQ(pd->GetScalars()->GetName(), "SelectedBoneWeight") << "the active scalars";

  // Each vertex: the weight its BoneIds/BoneWeights give the bone, 0 where it has none.
  vtkDataArray* ids = pd->GetArray("BoneIds");
  vtkDataArray* weights = pd->GetArray("BoneWeights");
  ASSERT_TRUE(ids && weights);
  vtkIdType reached = 0;
  for (vtkIdType i = 0; i < np; ++i)
  {
    double expected = 0.0;
    for (int c = 0; c < 4; ++c)
    {
      if (static_cast<int>(ids->GetComponent(i, c)) == bone)
      {
        expected = weights->GetComponent(i, c);
      }
    }
    ASSERT_FLOAT_EQ(selected[static_cast<std::size_t>(i)], expected) << "vertex " << i;
    reached += expected > 0.0 ? 1 : 0;
  }
  EXPECT_GT(reached, 0) << "bone " << bone << " moves some vertices";
  EXPECT_LT(reached, np / 2) << "but not most of the tree";

  // The face lists say the same: where a face lists the bone, its weights at the face's
  // three vertices are the selected ones.
  const treeremodel::FaceBoneArrays lists = treeremodel::FaceBonesOf(mesh);
  vtkDataArray* offset = lists.Offset;
  vtkDataArray* count = lists.Count;
  vtkDataArray* faceBones = lists.Bones;
  vtkDataArray* faceWeights = lists.Weights;
  ASSERT_TRUE(offset && count && faceBones && faceWeights);
  vtkNew<vtkIdList> corners;
  vtkIdType listed = 0;
  for (vtkIdType f = 0; f < mesh->GetNumberOfCells(); ++f)
  {
    mesh->GetCellPoints(f, corners);
    ASSERT_EQ(corners->GetNumberOfIds(), 3);
    const auto first = static_cast<vtkIdType>(offset->GetComponent(f, 0));
    for (vtkIdType e = first; e < first + static_cast<vtkIdType>(count->GetComponent(f, 0)); ++e)
    {
      if (static_cast<int>(faceBones->GetComponent(e, 0)) != bone)
      {
        continue;
      }
      ++listed;
      for (int k = 0; k < 3; ++k)
      {
        EXPECT_FLOAT_EQ(
          faceWeights->GetComponent(e, k), selected[static_cast<std::size_t>(corners->GetId(k))])
          << "face " << f << " corner " << k;
      }
    }
  }
  EXPECT_GT(listed, 0);

  // Another bone is another field.
  const std::vector<double> other = tree.Selected(bone + 2);
  ASSERT_EQ(other.size(), selected.size());
  vtkIdType differ = 0;
  for (std::size_t i = 0; i < other.size(); ++i)
  {
    differ += std::abs(other[i] - selected[i]) > 1e-6 ? 1 : 0;
  }
  EXPECT_GT(differ, 0) << "bones " << bone << " and " << bone + 2 << " give the same weights";

  // Over all the bones, every vertex's selected weights sum to 1 (its skin is normalised).
  std::vector<double> sum(selected.size(), 0.0);
  for (int b = 0; b < bones; ++b)
  {
    const std::vector<double> w = tree.Selected(b);
    ASSERT_EQ(w.size(), sum.size()) << "bone " << b;
    for (std::size_t i = 0; i < w.size(); ++i)
    {
      ASSERT_GE(w[i], 0.0);
      sum[i] += w[i];
    }
  }
  for (std::size_t i = 0; i < sum.size(); ++i)
  {
    ASSERT_NEAR(sum[i], 1.0, 1e-5) << "vertex " << i;
  }
}

TEST(SkinWeighter, SelectedBoneOutOfRangeIsAnError)
{
  WeightedTree tree;
  ASSERT_FALSE(tree.Selected(0).empty());
  const auto bones = static_cast<int>(tree.Bones());
  EXPECT_FALSE(tree.Selected(bones - 1).empty()) << "the last bone is a bone";
  for (const int bone : { bones, bones + 100 })
  {
    std::string errors;
    EXPECT_TRUE(tree.Selected(bone, &errors).empty()) << "bone " << bone;
    EXPECT_NE(
      errors.find("SelectedBone " + std::to_string(bone) + " is out of range"), std::string::npos)
      << errors;
    EXPECT_NE(errors.find(std::to_string(bones) + " bones"), std::string::npos) << errors;
    EXPECT_EQ(tree.Weighter->GetOutput()->GetNumberOfPoints(), 0) << "no half output";
  }
  // Below -1 is clamped to -1: no array, no error.
  tree.Weighter->SetSelectedBone(-5);
  EXPECT_EQ(tree.Weighter->GetSelectedBone(), -1);
  std::string errors;
  EXPECT_EQ(UpdateQuietly(tree.Weighter, &errors), 1) << errors;
  EXPECT_EQ(tree.Weighter->GetOutput()->GetPointData()->GetArray("SelectedBoneWeight"), nullptr);
}

// The per-face bone lists are derived data: stored only with StoreFaceBones, and then exactly
// what the readers derive from the point bones (so a file written either way draws the same).
TEST(SkinWeighter, StoredFaceBonesAreTheDerivedOnes)
{
  WeightedTree tree;
  ASSERT_EQ(UpdateQuietly(tree.Weighter), 1);
  vtkNew<vtkPolyData> derivedFrom;
  derivedFrom->ShallowCopy(tree.Weighter->GetOutput());
  EXPECT_FALSE(HasStoredFaceBones(derivedFrom)) << "not stored by default";
  EXPECT_EQ(derivedFrom->GetFieldData()->GetArray(arrays::FaceBones), nullptr);

  tree.Weighter->StoreFaceBonesOn();
  ASSERT_EQ(UpdateQuietly(tree.Weighter), 1);
  vtkPolyData* stored = tree.Weighter->GetOutput();
  ASSERT_TRUE(HasStoredFaceBones(stored));
  const FaceBoneArrays kept = FaceBonesOf(stored);
  const FaceBoneArrays derived = FaceBonesOf(derivedFrom);
  ASSERT_TRUE(kept && derived);
  const vtkIdType faces = stored->GetNumberOfCells();
  ASSERT_EQ(kept.Offset->GetNumberOfTuples(), faces);
  ASSERT_EQ(derived.Offset->GetNumberOfTuples(), faces);
  ASSERT_EQ(kept.Bones->GetNumberOfTuples(), derived.Bones->GetNumberOfTuples());
  ASSERT_GT(kept.Bones->GetNumberOfTuples(), faces) << "faces near joints list several bones";
  for (vtkIdType f = 0; f < faces; ++f)
  {
    ASSERT_EQ(kept.Offset->GetComponent(f, 0), derived.Offset->GetComponent(f, 0)) << f;
    ASSERT_EQ(kept.Count->GetComponent(f, 0), derived.Count->GetComponent(f, 0)) << f;
  }
  for (vtkIdType e = 0; e < kept.Bones->GetNumberOfTuples(); ++e)
  {
    ASSERT_EQ(kept.Bones->GetComponent(e, 0), derived.Bones->GetComponent(e, 0)) << e;
    for (int c = 0; c < 3; ++c)
    {
      ASSERT_EQ(kept.Weights->GetComponent(e, c), derived.Weights->GetComponent(e, c)) << e;
    }
  }

  // Nothing to derive them from: no lists, rather than a guess.
  derivedFrom->GetPointData()->RemoveArray(arrays::BoneWeights);
  EXPECT_FALSE(DeriveFaceBones(derivedFrom));
}

// The construction influences are consumed: passed on only with KeepInfluences, unchanged.
TEST(SkinWeighter, InfluencesArePassedOnlyWhenKept)
{
  WeightedTree tree;
  ASSERT_EQ(UpdateQuietly(tree.Weighter), 1);
  EXPECT_EQ(tree.Weighter->GetOutput()->GetPointData()->GetArray(arrays::InfluenceBones), nullptr);
  EXPECT_EQ(
    tree.Weighter->GetOutput()->GetPointData()->GetArray(arrays::InfluenceWeights), nullptr);
  ASSERT_NE(tree.Weighter->GetOutput()->GetPointData()->GetArray(arrays::BoneIds), nullptr);
  tree.Weighter->KeepInfluencesOn();
  ASSERT_EQ(UpdateQuietly(tree.Weighter), 1);
  vtkPointData* kept = tree.Weighter->GetOutput()->GetPointData();
  vtkPointData* wrapped = tree.Wrapper->GetOutput()->GetPointData();
  EXPECT_EQ(kept->GetArray(arrays::InfluenceBones), wrapped->GetArray(arrays::InfluenceBones));
  EXPECT_EQ(kept->GetArray(arrays::InfluenceWeights), wrapped->GetArray(arrays::InfluenceWeights));
  EXPECT_NE(kept->GetArray(arrays::InfluenceWeights), nullptr);
}

// A triangle naming a point the mesh does not have is refused by name, by the weighter and by
// the face-list derivation alike (FirstTriangleWithMissingPoint), and the same mesh unbroken
// is accepted.
TEST(SkinWeighter, TriangleWithAMissingPointIsRefusedByName)
{
  WeightedTree tree;
  ASSERT_EQ(UpdateQuietly(tree.Wrapper), 1);
  vtkNew<vtkPolyData> broken;
  broken->DeepCopy(tree.Wrapper->GetOutput());
  const vtkIdType np = broken->GetNumberOfPoints();
  ASSERT_GT(broken->GetNumberOfCells(), 8);
  vtkNew<vtkSkinWeighter> weighter;
  weighter->SetInputData(broken);
  std::string errors;
  ASSERT_EQ(UpdateQuietly(weighter, &errors), 1) << errors;
  EXPECT_TRUE(FaceBonesOf(weighter->GetOutput()).Offset) << "the control derives its lists";

  vtkDataArray* connectivity = broken->GetPolys()->GetConnectivityArray();
  connectivity->SetComponent(3 * 7 + 1, 0, static_cast<double>(np + 3));
  broken->Modified();
  EXPECT_EQ(UpdateQuietly(weighter, &errors), 0);
  EXPECT_NE(errors.find("Triangle 7 refers to a missing point"), std::string::npos) << errors;
  EXPECT_EQ(weighter->GetOutput()->GetNumberOfPoints(), 0) << "no half output";

  const std::int32_t ids[] = { 0, 1, 2, 2, 1, static_cast<std::int32_t>(np) };
  EXPECT_EQ(FirstTriangleWithMissingPoint(ids, 2, np), 1);
  EXPECT_EQ(FirstTriangleWithMissingPoint(ids, 1, np), -1);
  EXPECT_EQ(FirstTriangleWithMissingPoint(ids, 2, np + 1), -1);
}
