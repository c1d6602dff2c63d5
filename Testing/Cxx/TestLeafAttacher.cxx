// SPDX-License-Identifier: BSD-3-Clause
// Leaves through the chain: vtkTreeRemodeler's port 2 (vtkLeafAttacher) against the
// generator's ground truth (the segment of the branch's joints each leaf hangs from, its
// attach point), posed by vtkWindAnimator + vtkSkinDeformer, and the refusals.
#include "TestUtilities.h"

#include "LeafAttachment.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkIntArray.h"
#include "vtkLeafAttacher.h"
#include "vtkLeafFlutter.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSkinDeformer.h"
#include "vtkStringArray.h"
#include "vtkTreeRemodeler.h"
#include "vtkWindAnimator.h"
#include "vtkXfrogReader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace treeremodel;

namespace
{
glm::dvec3 Tuple3(vtkDataArray* array, vtkIdType i)
{
  double v[3];
  array->GetTuple(i, v);
  return { v[0], v[1], v[2] };
}

double DistanceToSegment(glm::dvec3 a, glm::dvec3 b, glm::dvec3 p)
{
  const glm::dvec3 d = b - a;
  const double dd = glm::dot(d, d);
  const double t = dd > 0.0 ? glm::clamp(glm::dot(p - a, d) / dd, 0.0, 1.0) : 0.0;
  return glm::distance(a + t * d, p);
}

double Diagonal(vtkPolyData* data)
{
  return data->GetLength();
}

struct LeafPipeline
{
  vtkNew<vtkXfrogReader> Reader;
  vtkNew<vtkTreeRemodeler> Remodeler;
  GeneratedTree Truth;

  LeafPipeline(int trees, std::uint32_t seed)
  {
    TreeGeneratorOptions options;
    options.Seed = seed;
    options.Levels = 3;
    options.ChildrenPerBranch = { 4, 3 };
    options.Leaves = true;
    options.Trees = trees;
    this->Truth = GenerateTree(options);
    this->Reader->SetFileName(
      WriteTemporaryTree(this->Truth, options, "leaf-attacher-" + std::to_string(trees)).c_str());
    this->Remodeler->SetInputConnection(this->Reader->GetOutputPort(0));
    this->Remodeler->SetLeavesConnection(this->Reader->GetOutputPort(1));
  }
};
} // namespace

TEST(LeafAttacher, GeneratedLeavesHangFromTheirTruthBone)
{
  for (const int trees : { 1, 2 })
  {
    LeafPipeline p(trees, 2011);
    std::string errors;
    ASSERT_EQ(UpdateQuietly(p.Remodeler, &errors), 1) << errors;
    vtkPolyData* leaves = p.Remodeler->GetLeavesOutput();
    vtkPolyData* mesh = p.Remodeler->GetOutput();
    const double tol = 1e-5 * Diagonal(mesh);
    ASSERT_GT(p.Truth.NumLeaves, 10u);
    vtkDataArray* leafId = leaves->GetCellData()->GetArray("LeafId");
    vtkDataArray* bone = leaves->GetCellData()->GetArray("LeafBone");
    vtkDataArray* attach = leaves->GetCellData()->GetArray("LeafAttachPoint");
    vtkDataArray* branch = leaves->GetCellData()->GetArray("BranchId");
    vtkDataArray* tree = leaves->GetCellData()->GetArray("TreeId");
    vtkDataArray* size = leaves->GetCellData()->GetArray("LeafSize");
    vtkDataArray* normal = leaves->GetCellData()->GetArray("LeafNormal");
    vtkFieldData* fd = leaves->GetFieldData();
    vtkDataArray* start = fd->GetArray("BoneStart");
    vtkDataArray* end = fd->GetArray("BoneEnd");
    auto* names = vtkStringArray::SafeDownCast(fd->GetAbstractArray("BranchName"));
    ASSERT_TRUE(
      leafId && bone && attach && branch && tree && size && normal && start && end && names);
    ASSERT_TRUE(leaves->GetPointData()->GetArray("BoneIds"));
    ASSERT_EQ(leaves->GetPointData()->GetArray("BoneWeights")->GetNumberOfComponents(), 4);
    EXPECT_EQ(static_cast<std::size_t>(leafId->GetRange()[1]) + 1, p.Truth.NumLeaves);
    // The bone table is the mesh's: the wind poses both alike.
    EXPECT_EQ(
      start->GetNumberOfTuples(), mesh->GetFieldData()->GetArray("BoneStart")->GetNumberOfTuples());
    int checked = 0;
    std::vector<int> treesSeen(static_cast<std::size_t>(trees), 0);
    for (vtkIdType c = 0; c < leaves->GetNumberOfCells(); ++c)
    {
      const auto l = static_cast<std::size_t>(leafId->GetComponent(c, 0));
      ASSERT_LT(l, p.Truth.NumLeaves);
      const GroundTruthBranch& tb =
        p.Truth.Branches[static_cast<std::size_t>(p.Truth.LeafBranch[l])];
      const auto k = static_cast<std::size_t>(p.Truth.LeafSegment[l]);
      const auto b = static_cast<vtkIdType>(bone->GetComponent(c, 0));
      ASSERT_GE(b, 0);
      // Its branch, by name, and the bone spanning the truth segment.
      EXPECT_EQ(names->GetValue(static_cast<vtkIdType>(branch->GetComponent(c, 0))), tb.Name);
      EXPECT_LT(glm::distance(Tuple3(start, b), tb.Joints[k]), tol) << "leaf " << l;
      EXPECT_LT(glm::distance(Tuple3(end, b), tb.Joints[k + 1]), tol) << "leaf " << l;
      const glm::dvec3 a = Tuple3(attach, c);
      EXPECT_LT(glm::distance(a, p.Truth.LeafAttachPoint[l]), tol) << "leaf " << l;
      EXPECT_LT(DistanceToSegment(Tuple3(start, b), Tuple3(end, b), a), tol);
      EXPECT_EQ(static_cast<int>(tree->GetComponent(c, 0)), tb.Tree);
      ++treesSeen[static_cast<std::size_t>(tb.Tree)];
      // The card: side 0.7 x 1.0 of its size parameter; its normal is the tip's frame's.
      const auto corners = LeafCardCorners(tb);
      EXPECT_NEAR(size->GetComponent(c, 0), glm::distance(corners[0], corners[2]), tol);
      const glm::dvec3 n =
        glm::normalize(glm::cross(corners[1] - corners[0], corners[2] - corners[1]));
      EXPECT_NEAR(std::abs(glm::dot(Tuple3(normal, c), n)), 1.0, 1e-6);
      ++checked;
    }
    EXPECT_EQ(static_cast<std::size_t>(checked), p.Truth.NumLeaves); // one quad per leaf
    for (const int seen : treesSeen)
    {
      EXPECT_GT(seen, 0);
    }
    // Rigid, and on the leaf's bone.
    vtkDataArray* ids = leaves->GetPointData()->GetArray("BoneIds");
    vtkDataArray* weights = leaves->GetPointData()->GetArray("BoneWeights");
    for (vtkIdType c = 0; c < leaves->GetNumberOfCells(); ++c)
    {
      vtkIdType n = 0;
      const vtkIdType* pts = nullptr;
      leaves->GetPolys()->GetCellAtId(c, n, pts);
      for (vtkIdType i = 0; i < n; ++i)
      {
        EXPECT_EQ(ids->GetComponent(pts[i], 0), bone->GetComponent(c, 0));
        EXPECT_EQ(weights->GetComponent(pts[i], 0), 1.0);
      }
    }
  }
}

TEST(LeafAttacher, PosedLeavesKeepTheirAttachPointOnThePosedBone)
{
  // Each leaf's own flutter turns its rest position, after the animator (whose time request
  // it reads) and before the skinning.
  LeafPipeline p(1, 7);
  vtkNew<vtkWindAnimator> barkWind, leafWind;
  vtkNew<vtkLeafFlutter> flutter;
  vtkNew<vtkSkinDeformer> leafPose;
  barkWind->SetInputConnection(p.Remodeler->GetOutputPort(0));
  leafWind->SetInputConnection(p.Remodeler->GetOutputPort(2));
  flutter->SetInputConnection(leafWind->GetOutputPort());
  leafPose->SetInputConnection(flutter->GetOutputPort());
  p.Remodeler->Update();
  vtkPolyData* rest = p.Remodeler->GetLeavesOutput();
  const double tol = 1e-5 * Diagonal(p.Remodeler->GetOutput());
  vtkDataArray* attach = rest->GetCellData()->GetArray("LeafAttachPoint");
  vtkDataArray* ids = rest->GetPointData()->GetArray("BoneIds");
  vtkDataArray* weights = rest->GetPointData()->GetArray("BoneWeights");
  ASSERT_TRUE(attach && ids && weights);
  double largestMove = 0.0;
  for (const double strength : { 1.0, 4.0 })
  {
    barkWind->SetWindStrength(strength);
    leafWind->SetWindStrength(strength);
    flutter->SetWindStrength(strength);
    for (const double time : { 0.4, 1.3, 2.9 })
    {
      barkWind->UpdateTimeStep(time);
      leafPose->UpdateTimeStep(time);
      vtkDataArray* barkPose = barkWind->GetOutput()->GetFieldData()->GetArray("BonePose");
      vtkDataArray* leafPoses = leafWind->GetOutput()->GetFieldData()->GetArray("BonePose");
      ASSERT_TRUE(barkPose && leafPoses);
      // The time request reached the flutter too.
      EXPECT_EQ(flutter->GetOutput()->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()), time);
      // The same poses as the bark's.
      ASSERT_EQ(barkPose->GetNumberOfTuples(), leafPoses->GetNumberOfTuples());
      for (vtkIdType b = 0; b < barkPose->GetNumberOfTuples(); ++b)
      {
        for (int k = 0; k < 12; ++k)
        {
          ASSERT_EQ(barkPose->GetComponent(b, k), leafPoses->GetComponent(b, k));
        }
      }
      vtkPolyData* posed = leafPose->GetOutput();
      ASSERT_EQ(posed->GetNumberOfPoints(), rest->GetNumberOfPoints());
      vtkDataArray* posedStart = posed->GetFieldData()->GetArray("BoneStart");
      vtkDataArray* posedEnd = posed->GetFieldData()->GetArray("BoneEnd");
      auto applyPose = [&](vtkIdType bone, glm::dvec3 x)
      {
        double m[12];
        leafPoses->GetTuple(bone, m);
        return glm::dvec3(m[0] * x.x + m[1] * x.y + m[2] * x.z + m[3],
          m[4] * x.x + m[5] * x.y + m[6] * x.z + m[7],
          m[8] * x.x + m[9] * x.y + m[10] * x.z + m[11]);
      };
      for (vtkIdType c = 0; c < rest->GetNumberOfCells(); ++c)
      {
        vtkIdType n = 0;
        const vtkIdType* pts = nullptr;
        rest->GetPolys()->GetCellAtId(c, n, pts);
        // The attach point moves with the leaf's bones (its first vertex's weights).
        const glm::dvec3 a = Tuple3(attach, c);
        glm::dvec3 posedAttach(0.0);
        for (int k = 0; k < 4; ++k)
        {
          const auto bone = static_cast<vtkIdType>(ids->GetComponent(pts[0], k));
          if (bone >= 0)
          {
            posedAttach += weights->GetComponent(pts[0], k) * applyPose(bone, a);
          }
        }
        const auto bone = static_cast<vtkIdType>(ids->GetComponent(pts[0], 0));
        EXPECT_LT(
          DistanceToSegment(Tuple3(posedStart, bone), Tuple3(posedEnd, bone), posedAttach), tol)
          << "leaf cell " << c << " at t " << time << ", wind " << strength;
        for (vtkIdType i = 0; i < n; ++i)
        {
          const glm::dvec3 r = Tuple3(rest->GetPoints()->GetData(), pts[i]);
          const glm::dvec3 q = Tuple3(posed->GetPoints()->GetData(), pts[i]);
          // Rigid: every corner keeps its distance from the attach point.
          EXPECT_NEAR(glm::distance(q, posedAttach), glm::distance(r, a), tol);
          largestMove = std::max(largestMove, glm::distance(q, r));
        }
      }
    }
  }
  // The wind does move them (a deformer that did nothing would pass the rest).
  EXPECT_GT(largestMove, 0.01 * Diagonal(p.Remodeler->GetOutput()));
}

TEST(LeafAttacher, UnknownBranchesGoToTheNearestBoneWithAWarning)
{
  LeafPipeline p(1, 3);
  ASSERT_EQ(UpdateQuietly(p.Remodeler), 1);
  vtkNew<vtkPolyData> leaves;
  leaves->DeepCopy(p.Reader->GetOutput(1));
  vtkDataArray* branch = leaves->GetCellData()->GetArray("BranchId");
  for (vtkIdType c = 0; c < branch->GetNumberOfTuples(); ++c)
  {
    branch->SetComponent(c, 0, -1);
  }
  vtkNew<vtkLeafAttacher> attacher;
  attacher->SetInputData(leaves);
  attacher->SetMeshData(p.Remodeler->GetOutput());
  attacher->SetSkeletonData(p.Remodeler->GetSkeletonOutput());
  std::string errors, warnings;
  ASSERT_EQ(UpdateQuietly(attacher, &errors, &warnings), 1) << errors;
  EXPECT_NE(warnings.find("attached to the nearest bone"), std::string::npos) << warnings;
  EXPECT_EQ(
    static_cast<std::size_t>(attacher->GetNumberOfUnknownBranchLeaves()), p.Truth.NumLeaves);
  // The nearest bone of the whole tree is at least as near as the one of its branch.
  vtkPolyData* known = p.Remodeler->GetLeavesOutput();
  vtkPolyData* nearest = attacher->GetOutput();
  vtkDataArray* knownAttach = known->GetCellData()->GetArray("LeafAttachPoint");
  vtkDataArray* nearestAttach = nearest->GetCellData()->GetArray("LeafAttachPoint");
  for (vtkIdType c = 0; c < known->GetNumberOfCells(); ++c)
  {
    vtkIdType n = 0;
    const vtkIdType* pts = nullptr;
    known->GetPolys()->GetCellAtId(c, n, pts);
    double dKnown = 1e300, dNearest = 1e300;
    for (vtkIdType i = 0; i < n; ++i)
    {
      const glm::dvec3 x = Tuple3(known->GetPoints()->GetData(), pts[i]);
      dKnown = std::min(dKnown, glm::distance(x, Tuple3(knownAttach, c)));
      dNearest = std::min(dNearest, glm::distance(x, Tuple3(nearestAttach, c)));
    }
    EXPECT_LE(dNearest, dKnown + 1e-9);
  }
}

// A leaf far from every branch (a stray card above the crown, whose reader branch is only
// the least far): hung on the nearest bone of the whole tree, with a warning.
TEST(LeafAttacher, AStrayLeafGoesToTheNearestBoneWithAWarning)
{
  LeafPipeline p(1, 3);
  ASSERT_EQ(UpdateQuietly(p.Remodeler), 1);
  vtkPolyData* mesh = p.Remodeler->GetOutput();
  vtkNew<vtkPolyData> leaves;
  leaves->DeepCopy(p.Reader->GetOutput(1));
  // Leaf 0 moved one tree diagonal above the top of the tree.
  double bounds[6];
  mesh->GetBounds(bounds);
  const double lift = Diagonal(mesh) + (bounds[3] - bounds[2]);
  vtkDataArray* ids = leaves->GetCellData()->GetArray("LeafId");
  std::vector<char> moved(static_cast<std::size_t>(leaves->GetNumberOfPoints()), 0);
  for (vtkIdType c = 0; c < leaves->GetNumberOfCells(); ++c)
  {
    if (ids->GetComponent(c, 0) != 0)
    {
      continue;
    }
    vtkIdType n = 0;
    const vtkIdType* pts = nullptr;
    leaves->GetPolys()->GetCellAtId(c, n, pts);
    for (vtkIdType i = 0; i < n; ++i)
    {
      if (!moved[static_cast<std::size_t>(pts[i])])
      {
        moved[static_cast<std::size_t>(pts[i])] = 1;
        double x[3];
        leaves->GetPoint(pts[i], x);
        leaves->GetPoints()->SetPoint(pts[i], x[0], x[1] + lift, x[2]);
      }
    }
  }
  vtkNew<vtkLeafAttacher> attacher;
  attacher->SetInputData(leaves);
  attacher->SetMeshData(mesh);
  attacher->SetSkeletonData(p.Remodeler->GetSkeletonOutput());
  std::string errors, warnings;
  ASSERT_EQ(UpdateQuietly(attacher, &errors, &warnings), 1) << errors;
  EXPECT_NE(warnings.find("1 leaves sit far from every branch"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("attached to the nearest bone"), std::string::npos) << warnings;
  // Its bone is the nearest of all (brute force over the bone table), its attach point on it.
  vtkPolyData* out = attacher->GetOutput();
  vtkDataArray* starts = out->GetFieldData()->GetArray("BoneStart");
  vtkDataArray* ends = out->GetFieldData()->GetArray("BoneEnd");
  vtkDataArray* bone = out->GetCellData()->GetArray("LeafBone");
  vtkDataArray* attach = out->GetCellData()->GetArray("LeafAttachPoint");
  for (vtkIdType c = 0; c < out->GetNumberOfCells(); ++c)
  {
    if (out->GetCellData()->GetArray("LeafId")->GetComponent(c, 0) != 0)
    {
      continue;
    }
    vtkIdType n = 0;
    const vtkIdType* pts = nullptr;
    out->GetPolys()->GetCellAtId(c, n, pts);
    double best = 1e300;
    for (vtkIdType b = 0; b < starts->GetNumberOfTuples(); ++b)
    {
      for (vtkIdType i = 0; i < n; ++i)
      {
        best = std::min(best,
          DistanceToSegment(
            Tuple3(starts, b), Tuple3(ends, b), Tuple3(out->GetPoints()->GetData(), pts[i])));
      }
    }
    const auto b = static_cast<vtkIdType>(bone->GetComponent(c, 0));
    double mine = 1e300;
    for (vtkIdType i = 0; i < n; ++i)
    {
      mine = std::min(mine,
        DistanceToSegment(
          Tuple3(starts, b), Tuple3(ends, b), Tuple3(out->GetPoints()->GetData(), pts[i])));
    }
    EXPECT_NEAR(mine, best, 1e-9 * Diagonal(mesh));
    EXPECT_GT(best, 0.5 * Diagonal(mesh)); // it really is far
    EXPECT_LT(DistanceToSegment(Tuple3(starts, b), Tuple3(ends, b), Tuple3(attach, c)),
      1e-9 * Diagonal(mesh));
  }
  // The other leaves are not far: no warning for the tree as generated.
  vtkNew<vtkLeafAttacher> plain;
  plain->SetInputData(p.Reader->GetOutput(1));
  plain->SetMeshData(mesh);
  plain->SetSkeletonData(p.Remodeler->GetSkeletonOutput());
  warnings.clear();
  ASSERT_EQ(UpdateQuietly(plain, &errors, &warnings), 1) << errors;
  EXPECT_EQ(warnings.find("far from every branch"), std::string::npos) << warnings;
}

TEST(LeafAttacher, RefusesATreeWithoutBones)
{
  LeafPipeline p(1, 5);
  ASSERT_EQ(UpdateQuietly(p.Remodeler), 1);
  vtkNew<vtkPolyData> bare;
  bare->ShallowCopy(p.Remodeler->GetOutput());
  vtkNew<vtkFieldData> none;
  bare->SetFieldData(none);
  vtkNew<vtkLeafAttacher> attacher;
  attacher->SetInputConnection(p.Reader->GetOutputPort(1));
  attacher->SetMeshData(bare);
  std::string errors;
  EXPECT_EQ(UpdateQuietly(attacher, &errors), 0);
  EXPECT_NE(errors.find("no bone table"), std::string::npos) << errors;
  EXPECT_EQ(attacher->GetOutput()->GetNumberOfCells(), 0);
  // Leaves without LeafId are refused too.
  vtkNew<vtkPolyData> noIds;
  noIds->DeepCopy(p.Reader->GetOutput(1));
  noIds->GetCellData()->RemoveArray("LeafId");
  attacher->SetInputData(noIds);
  attacher->SetMeshData(p.Remodeler->GetOutput());
  EXPECT_EQ(UpdateQuietly(attacher, &errors), 0);
  EXPECT_NE(errors.find("LeafId"), std::string::npos) << errors;
}

TEST(LeafAttacher, RemodelerWithoutLeavesHasAnEmptyLeafPort)
{
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(TREEREMODEL_TEST_DATA "/sample-tree.obj");
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  EXPECT_EQ(remodeler->GetLeavesOutput()->GetNumberOfCells(), 0);
  // With them: the sample tree's 82 leaf groups, every leaf on a known branch.
  remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  std::string warnings;
  ASSERT_EQ(UpdateQuietly(remodeler, nullptr, &warnings), 1);
  vtkPolyData* leaves = remodeler->GetLeavesOutput();
  ASSERT_GT(leaves->GetNumberOfCells(), 0);
  EXPECT_EQ(warnings.find("nearest bone"), std::string::npos) << warnings;
  vtkDataArray* bone = leaves->GetCellData()->GetArray("LeafBone");
  ASSERT_TRUE(bone);
  EXPECT_GE(bone->GetRange()[0], 0.0);
}

TEST(LeafFlutter, TurnsEachLeafAboutItsAttachPoint)
{
  LeafPipeline p(1, 9);
  vtkNew<vtkLeafFlutter> flutter;
  flutter->SetInputConnection(p.Remodeler->GetOutputPort(2));
  flutter->SetWindStrength(2.0);
  p.Remodeler->Update();
  vtkPolyData* rest = p.Remodeler->GetLeavesOutput();
  vtkDataArray* attach = rest->GetCellData()->GetArray("LeafAttachPoint");
  const double size = Diagonal(p.Remodeler->GetOutput());
  double largestTipMove = 0.0;
  std::vector<double> angles; // per leaf at the first time: the phases differ
  for (const double time : { 0.25, 0.9, 1.6 })
  {
    flutter->SetTime(time);
    flutter->Update();
    vtkPolyData* moved = flutter->GetOutput();
    ASSERT_EQ(moved->GetNumberOfPoints(), rest->GetNumberOfPoints());
    for (vtkIdType c = 0; c < rest->GetNumberOfCells(); ++c)
    {
      vtkIdType n = 0;
      const vtkIdType* pts = nullptr;
      rest->GetPolys()->GetCellAtId(c, n, pts);
      const glm::dvec3 a = Tuple3(attach, c);
      double tipMove = 0.0, tipDistance = 0.0;
      for (vtkIdType i = 0; i < n; ++i)
      {
        const glm::dvec3 r = Tuple3(rest->GetPoints()->GetData(), pts[i]);
        const glm::dvec3 q = Tuple3(moved->GetPoints()->GetData(), pts[i]);
        // Rigid about the attach point: the base stays, every corner keeps its distance.
        EXPECT_NEAR(glm::distance(q, a), glm::distance(r, a), 1e-6 * size);
        for (vtkIdType j = 0; j < i; ++j)
        {
          EXPECT_NEAR(glm::distance(q, Tuple3(moved->GetPoints()->GetData(), pts[j])),
            glm::distance(r, Tuple3(rest->GetPoints()->GetData(), pts[j])),
            1e-6 * size);
        }
        if (glm::distance(r, a) > tipDistance)
        {
          tipDistance = glm::distance(r, a);
          tipMove = glm::distance(q, r);
        }
      }
      // At most the angle bound (min(1, 0.15 x 2) = 0.3 rad) at the tip.
      EXPECT_LE(tipMove, 2.0 * std::sin(0.15) * tipDistance + 1e-9 * size);
      largestTipMove = std::max(largestTipMove, tipMove / tipDistance);
      if (time == 0.25)
      {
        angles.push_back(tipMove / tipDistance);
      }
    }
  }
  EXPECT_GT(largestTipMove, 0.1); // the tips do move
  std::sort(angles.begin(), angles.end());
  EXPECT_GT(angles.back() - angles.front(), 0.05); // each leaf its own phase
  // No wind, no flutter.
  flutter->SetWindStrength(0.0);
  flutter->Update();
  for (vtkIdType i = 0; i < rest->GetNumberOfPoints(); ++i)
  {
    EXPECT_EQ(Tuple3(flutter->GetOutput()->GetPoints()->GetData(), i),
      Tuple3(rest->GetPoints()->GetData(), i));
  }
}

// Thinning with distance (vtkTreeLeafMapper's level of detail, Core/LeafAttachment.h): the
// count of drawn leaves falls monotonically, the covered area (sum of squared card scales)
// stays that of all the leaves, and each leaf's size changes continuously with distance.
TEST(LeafThinning, FewerLargerCardsKeepTheCoveredArea)
{
  LeafThinningOptions options;
  options.StartDistance = 10.0;
  for (const int leaves : { 82, 10800 })
  {
    std::vector<double> ranks;
    for (int id = 0; id < leaves; ++id)
    {
      ranks.push_back(LeafRank(id));
      ASSERT_GE(ranks.back(), 0.0);
      ASSERT_LT(ranks.back(), 1.0);
      ASSERT_EQ(ranks.back(), LeafRank(id)); // stable
    }
    int previous = leaves + 1;
    for (double d = 1.0; d <= 200.0; d *= 1.05)
    {
      int drawn = 0;
      double area = 0.0;
      for (const double rank : ranks)
      {
        const double scale = LeafCardScale(rank, d, options);
        ASSERT_GE(scale, 0.0);
        drawn += scale > 0.0 ? 1 : 0;
        area += scale * scale;
      }
      EXPECT_LE(drawn, previous) << leaves << " leaves at " << d;
      previous = drawn;
      // A few leaves cannot share the area as finely as many: 82 within 8 %, 10800 within 1 %.
      EXPECT_NEAR(area / leaves, 1.0, leaves < 1000 ? 0.08 : 0.01) << leaves << " leaves at " << d;
      if (d <= options.StartDistance)
      {
        EXPECT_EQ(drawn, leaves);
        EXPECT_DOUBLE_EQ(area, leaves);
      }
    }
    // Far away: the minimum share, each card 1 / sqrt(share) times larger.
    const double far = 1000.0;
    int drawn = 0;
    double largest = 0.0;
    for (const double rank : ranks)
    {
      const double scale = LeafCardScale(rank, far, options);
      drawn += scale > 0.0 ? 1 : 0;
      largest = std::max(largest, scale);
    }
    EXPECT_NEAR(static_cast<double>(drawn) / leaves,
      options.MinimumFraction * (1.0 + options.FadeWidth),
      leaves < 1000 ? 0.03 : 0.002);
    EXPECT_GT(largest, 2.5);
    EXPECT_LT(largest, 1.0 / std::sqrt(options.MinimumFraction));
  }
  EXPECT_DOUBLE_EQ(LeafKeptFraction(5.0, options), 1.0);
  EXPECT_DOUBLE_EQ(LeafKeptFraction(20.0, options), 0.25);
  EXPECT_DOUBLE_EQ(LeafKeptFraction(1e6, options), options.MinimumFraction);
  options.StartDistance = 0.0; // off
  EXPECT_DOUBLE_EQ(LeafCardScale(0.99, 1e6, options), 1.0);
}

TEST(LeafThinning, NoLeafPops)
{
  LeafThinningOptions options;
  options.StartDistance = 10.0;
  // The steepest change of any leaf's scale between two distances 1e-3 apart (a ten-thousandth
  // of the start distance): a pop (a leaf appearing or vanishing at once) would be a jump of
  // about 1; a continuous scale changes by at most about 3 per unit of distance here.
  const double step = 1e-3;
  for (int id = 0; id < 82; ++id)
  {
    const double rank = LeafRank(id);
    double steepest = 0.0, wasDropped = -1.0;
    for (double d = 5.0; d < 60.0; d += step)
    {
      const double a = LeafCardScale(rank, d, options);
      const double b = LeafCardScale(rank, d + step, options);
      steepest = std::max(steepest, std::fabs(b - a));
      if (a > 0.0 && b == 0.0)
      {
        wasDropped = d;
        EXPECT_LT(a, 1e-2) << "leaf " << id << " vanished at " << d;
      }
    }
    EXPECT_LT(steepest, 1e-2) << "leaf " << id;
    // Every leaf above the far share goes, fading out, somewhere past the start.
    if (rank > options.MinimumFraction * (1.0 + options.FadeWidth))
    {
      EXPECT_GT(wasDropped, options.StartDistance) << "leaf " << id << " of rank " << rank;
    }
  }
}
