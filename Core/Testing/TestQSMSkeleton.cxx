// SPDX-License-Identifier: BSD-3-Clause
// QSMs the generator writes, in each format and with each oddity of real scans, read back
// and remodelled: the hierarchy against the ground truth, one manifold, weights summing to 1,
// and the refined mesh's volume against the cylinder volume.
#include "BranchWrapper.h"
#include "ChainTestUtilities.h"
#include "MeshVolume.h"
#include "QSMGenerator.h"
#include "QSMSkeleton.h"
#include "QSMTable.h"
#include "SkinWeights.h"
#include "TreeRefinement.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace treeremodel;

namespace
{
struct Case
{
  std::string Name;
  QSMGeneratorOptions Options;
};

std::vector<Case> Cases()
{
  std::vector<Case> cases;
  for (const QSMWriteFormat format :
    { QSMWriteFormat::SimpleForest, QSMWriteFormat::ARchi, QSMWriteFormat::TreeQSMText })
  {
    const std::string name = format == QSMWriteFormat::SimpleForest ? "simpleforest"
      : format == QSMWriteFormat::ARchi                             ? "archi"
                                                                    : "treeqsm";
    QSMGeneratorOptions o;
    o.Format = format;
    cases.push_back({ name, o });
    QSMGeneratorOptions odd = o;
    odd.GapsAndOverlaps = odd.WiderChildren = odd.OffsetChildren = odd.AddedCylinders =
      odd.StemBaseBelowScan = true;
    cases.push_back({ name + "-oddities", odd });
    QSMGeneratorOptions geo = o;
    geo.Offset = glm::dvec3(451234.5, 5412345.25, 253.0);
    geo.ShuffleRows = format != QSMWriteFormat::TreeQSMText;
    cases.push_back({ name + "-georeferenced-shuffled", geo });
    QSMGeneratorOptions small = o;
    small.Scale = 1e-3; // millimetre cylinders
    cases.push_back({ name + "-millimetres", small });
  }
  return cases;
}

TreeGeneratorOptions TreeOptions(std::uint32_t seed)
{
  TreeGeneratorOptions tree;
  tree.Seed = seed;
  tree.Levels = 3;
  tree.ChildrenPerBranch = { 5, 3 };
  tree.SectionsPerBranch = 6;
  return tree;
}

struct Read
{
  QSMTable Table;
  QSMSkeleton Qsm;
};

bool ReadBack(const GeneratedQSM& qsm,
  const QSMGeneratorOptions& options,
  bool simplify,
  Read& read,
  std::string& error)
{
  const std::string text = QSMText(qsm, options);
  QSMSkeletonOptions so;
  so.Simplify = simplify;
  return ParseQSMBuffer(text.data(), text.size(), "generated", {}, read.Table, error) &&
    BuildQSMSkeleton(read.Table, so, read.Qsm, error);
}

/// The ground-truth branch of a skeleton branch, through its first cylinder's id.
int TruthBranch(const GeneratedQSM& qsm, long long firstCylinderId)
{
  for (const QSMGroundTruthCylinder& c : qsm.Cylinders)
  {
    if (c.Id == firstCylinderId)
    {
      return c.Branch;
    }
  }
  return -2;
}
} // namespace

TEST(QSMSkeleton, HierarchyMatchesGroundTruthInEveryFormat)
{
  for (const Case& test : Cases())
  {
    for (const bool simplify : { false, true })
    {
      const std::string what = test.Name + (simplify ? " simplified" : "");
      const GeneratedQSM qsm = GenerateQSM(TreeOptions(7), test.Options);
      Read read;
      std::string error;
      ASSERT_TRUE(ReadBack(qsm, test.Options, simplify, read, error)) << what << ": " << error;
      const Skeleton& s = read.Qsm.Skeleton;
      ASSERT_EQ(s.Branches.size(), qsm.Tree.Branches.size()) << what;
      EXPECT_NEAR(read.Qsm.CylinderVolume, qsm.Volume, 1e-9 * qsm.Volume) << what;
      EXPECT_EQ(read.Qsm.NumberOfCylinders, qsm.Cylinders.size()) << what;
      const double scale = test.Options.Scale;
      for (std::size_t b = 0; b < s.Branches.size(); ++b)
      {
        const SkeletonBranch& branch = s.Branches[b];
        const int truth = TruthBranch(qsm, read.Qsm.BranchFirstCylinderId[b]);
        ASSERT_GE(truth, 0) << what;
        const GroundTruthBranch& g = qsm.Tree.Branches[truth];
        EXPECT_EQ(branch.Level, g.Level) << what << " branch " << b;
        if (branch.Parent < 0)
        {
          EXPECT_EQ(g.Parent, -1) << what;
          continue;
        }
        const int parentTruth = TruthBranch(qsm, read.Qsm.BranchFirstCylinderId[branch.Parent]);
        EXPECT_EQ(parentTruth, g.Parent) << what << " branch " << b;
        // Attach point: on the parent's centre line, where the generator put it.
        const glm::dvec3 attach = scale * g.AttachPoint + test.Options.Offset - read.Qsm.Origin;
        const double parentWidth = s.Branches[branch.Parent].MaxWidth;
        const double limit = (simplify ? 0.5 : 0.1) * parentWidth;
        EXPECT_LE(glm::distance(branch.AttachPoint, attach), limit) << what << " branch " << b;
        // No overshoot: the branch ends where its last cylinder ends.
        const glm::dvec3 tip = scale * g.Joints.back() + test.Options.Offset - read.Qsm.Origin;
        EXPECT_LE(glm::distance(branch.Joints.back(), tip), 0.1 * scale * g.Widths.front() + 1e-9)
          << what << " branch " << b;
      }
      for (int bone : read.Qsm.CylinderBone)
      {
        EXPECT_TRUE(bone >= 0 && bone < static_cast<int>(s.Bones.size())) << what;
      }
      if (simplify)
      {
        // These cylinders follow curved joints a width or two apart: bones of at most
        // MaxBoneLength (2) widths keep most of them; without the limit, collinear runs merge.
        EXPECT_LE(s.Bones.size(), read.Qsm.NumberOfCylinders) << what;
        QSMSkeletonOptions unlimited;
        unlimited.MaxBoneLength = 0.0;
        QSMSkeleton merged;
        ASSERT_TRUE(BuildQSMSkeleton(read.Table, unlimited, merged, error)) << error;
        EXPECT_LT(merged.Skeleton.Bones.size(), read.Qsm.NumberOfCylinders) << what;
      }
    }
  }
}

TEST(QSMSkeleton, APlotOfSeveralTreesNeedsSeparateTrees)
{
  // Four parentless cylinders: an error naming them, unless they are asked to be trees;
  // then each stem starts its own tree, and every branch joins its own.
  TreeGeneratorOptions trees = TreeOptions(3);
  trees.Trees = 4;
  for (const Case& test : Cases())
  {
    const GeneratedQSM qsm = GenerateQSM(trees, test.Options);
    const std::string text = QSMText(qsm, test.Options);
    QSMTable table;
    std::string error;
    ASSERT_TRUE(ParseQSMBuffer(text.data(), text.size(), "plot.csv", {}, table, error)) << error;
    QSMSkeleton one;
    EXPECT_FALSE(BuildQSMSkeleton(table, {}, one, error)) << test.Name;
    EXPECT_NE(error.find("plot.csv: 4 cylinders have no parent"), std::string::npos) << error;
    EXPECT_NE(error.find("--separate-trees"), std::string::npos) << error;
    EXPECT_TRUE(one.Skeleton.Branches.empty());

    QSMSkeletonOptions separate;
    separate.SeparateTrees = true;
    QSMSkeleton plot;
    ASSERT_TRUE(BuildQSMSkeleton(table, separate, plot, error)) << test.Name << ": " << error;
    const Skeleton& s = plot.Skeleton;
    ASSERT_EQ(s.NumTrees, 4) << test.Name;
    ASSERT_EQ(s.Branches.size(), qsm.Tree.Branches.size()) << test.Name;
    std::vector<int> truthOfTree(4, -1);
    std::size_t wrong = 0;
    for (std::size_t b = 0; b < s.Branches.size(); ++b)
    {
      const SkeletonBranch& branch = s.Branches[b];
      const int truth = TruthBranch(qsm, plot.BranchFirstCylinderId[b]);
      ASSERT_GE(truth, 0) << test.Name;
      const GroundTruthBranch& g = qsm.Tree.Branches[static_cast<std::size_t>(truth)];
      wrong += truthOfTree[branch.Tree] >= 0 && truthOfTree[branch.Tree] != g.Tree ? 1 : 0;
      truthOfTree[branch.Tree] = g.Tree;
      if (branch.Parent >= 0)
      {
        EXPECT_EQ(TruthBranch(qsm, plot.BranchFirstCylinderId[branch.Parent]), g.Parent)
          << test.Name << " branch " << b;
        EXPECT_EQ(s.Branches[branch.Parent].Tree, branch.Tree) << test.Name;
      }
      else
      {
        EXPECT_EQ(branch.Name, "Stem" + std::to_string(branch.Tree + 1)) << test.Name;
      }
    }
    EXPECT_EQ(wrong, 0u) << test.Name;
    EXPECT_EQ(std::count(truthOfTree.begin(), truthOfTree.end(), -1), 0) << test.Name;
    // One closed surface per tree.
    WrappedMesh mesh;
    BranchWrapperOptions wo;
    wo.Widths = WidthModel::FileWidths;
    wo.RoundSections = true;
    ASSERT_TRUE(WrapSkeleton(s, wo, mesh, error)) << test.Name << ": " << error;
    std::vector<int> triangleTree;
    for (const std::int32_t branch : mesh.TriangleBranch)
    {
      triangleTree.push_back(s.Branches[static_cast<std::size_t>(branch)].Tree);
    }
    ExpectClosedManifold(
      mesh.Triangles, mesh.Points.size(), mesh.BaseRing, test.Name, 4, &triangleTree);
  }
}

TEST(QSMSkeleton, BranchesWithoutIdsFollowTheLongestGrowth)
{
  // The same table without its branch ids: a cylinder with k children starts k - 1 branches
  // (a child at its parent's tip continues it), and at each fork the branch goes on into the
  // child with the longest growth (rTwig's rule).
  const GeneratedQSM qsm = GenerateQSM(TreeOptions(11), {});
  const std::string text = QSMText(qsm, {});
  QSMTable table;
  std::string error;
  ASSERT_TRUE(ParseQSMBuffer(text.data(), text.size(), "generated", {}, table, error)) << error;
  table.HasBranches = table.HasOrders = false;
  for (QSMCylinder& c : table.Cylinders)
  {
    c.Branch = -1;
    c.BranchOrder = -1;
  }
  QSMSkeletonOptions options;
  options.Simplify = false;
  QSMSkeleton result;
  ASSERT_TRUE(BuildQSMSkeleton(table, options, result, error)) << error;
  // Ids are row numbers from 0 in this layout.
  std::vector<std::vector<std::size_t>> children(qsm.Cylinders.size());
  for (std::size_t i = 1; i < qsm.Cylinders.size(); ++i)
  {
    children[static_cast<std::size_t>(qsm.Cylinders[i].Parent)].push_back(i);
  }
  std::size_t expected = 1;
  for (const auto& c : children)
  {
    expected += c.empty() ? 0 : c.size() - 1;
  }
  EXPECT_EQ(result.Skeleton.Branches.size(), expected);
  EXPECT_LT(expected, qsm.Tree.Branches.size()) << "no child sits at a tip: a weak test";
  // Growth of each cylinder, then: a branch's next cylinder is its longest-growing child.
  std::vector<double> growth(qsm.Cylinders.size(), 0.0);
  for (std::size_t i = qsm.Cylinders.size(); i-- > 0;)
  {
    growth[i] += glm::distance(qsm.Cylinders[i].Start, qsm.Cylinders[i].End);
    if (qsm.Cylinders[i].Parent >= 0)
    {
      growth[static_cast<std::size_t>(qsm.Cylinders[i].Parent)] += growth[i];
    }
  }
  for (std::size_t i = 0; i < qsm.Cylinders.size(); ++i)
  {
    if (children[i].size() < 2)
    {
      continue;
    }
    const int bone = result.CylinderBone[i];
    double longest = 0.0;
    int continuing = -1;
    for (std::size_t c : children[i])
    {
      longest = std::max(longest, growth[c]);
      continuing = result.CylinderBone[c] == bone + 1 &&
          result.Skeleton.Bones[bone].Branch == result.Skeleton.Bones[bone + 1].Branch
        ? static_cast<int>(c)
        : continuing;
    }
    ASSERT_GE(continuing, 0) << "cylinder " << i;
    EXPECT_EQ(growth[static_cast<std::size_t>(continuing)], longest) << "cylinder " << i;
  }
}

TEST(QSMSkeleton, RemodelsIntoOneManifoldWithWeights)
{
  for (const Case& test : Cases())
  {
    for (const std::uint32_t seed : { 3u, 5u })
    {
      const std::string what = test.Name + " seed " + std::to_string(seed);
      const GeneratedQSM qsm = GenerateQSM(TreeOptions(seed), test.Options);
      Read read;
      std::string error;
      ASSERT_TRUE(ReadBack(qsm, test.Options, true, read, error)) << what << ": " << error;
      BranchWrapperOptions wo;
      wo.Widths = WidthModel::FileWidths;
      wo.RoundSections = true;
      WrappedMesh mesh;
      ASSERT_TRUE(WrapSkeleton(read.Qsm.Skeleton, wo, mesh, error)) << what << ": " << error;
      ExpectClosedManifold(mesh.Triangles, mesh.Points.size(), mesh.BaseRing, what);
      const SkinWeights weights = ComputeSkinWeights(mesh, 1);
      std::size_t badSums = 0;
      for (const auto& w : weights.BoneWeights)
      {
        badSums += std::fabs(w[0] + w[1] + w[2] + w[3] - 1.0f) <= 1e-5f ? 0 : 1;
      }
      EXPECT_EQ(badSums, 0u) << what;
    }
  }
}

/// The refined mesh at the highest level, without displacement, and its enclosed volume.
double RefinedVolume(const QSMSkeleton& qsm, double& baseVolume)
{
  BranchWrapperOptions wo;
  wo.Widths = WidthModel::FileWidths;
  wo.RoundSections = true;
  WrappedMesh mesh;
  std::string error;
  EXPECT_TRUE(WrapSkeleton(qsm.Skeleton, wo, mesh, error)) << error;
  const SkinWeights weights = ComputeSkinWeights(mesh, 1);
  glm::dvec3 apex(0.0);
  for (const std::int32_t v : mesh.BaseRing)
  {
    apex += mesh.Points[static_cast<std::size_t>(v)] / static_cast<double>(mesh.BaseRing.size());
  }
  baseVolume = EnclosedVolume(mesh.Points, mesh.Triangles, apex);
  RefinementParameters parameters;
  parameters.MaxTessellationLevel = 64.0;
  parameters.MaxTessellationDistance = 1e6;
  parameters.LevelFalloff = 1.0;
  parameters.DisplacementScale = 0.0;
  parameters.CameraPosition = qsm.Skeleton.Branches.front().Joints.front();
  const RefinementResult refined =
    RefineTree(RefinementInputOf(qsm.Skeleton, mesh, weights), parameters, 1);
  EXPECT_TRUE(refined.Error.empty()) << refined.Error;
  return EnclosedVolume(refined.Points, refined.Triangles, apex);
}

TEST(QSMSkeleton, RefinedVolumeIsTheCylinderVolume)
{
  // Forestry users compare volumes: within 10 % of sum(pi r^2 l) for every bone of the table
  // refined. The base mesh alone, squares whose corners lie on the measured circles, holds
  // about 2/pi of it: the rounding (Expression 3) makes it round. Simplified, the longer bones
  // make the thin twigs' faces small beside the stem's, Expression 2 leaves them at level 1
  // (square), and the figure drops (docs/benchmarks.md has both).
  for (const std::uint32_t seed : { 3u, 8u })
  {
    const GeneratedQSM qsm = GenerateQSM(TreeOptions(seed), {});
    for (const bool simplify : { false, true })
    {
      Read read;
      std::string error;
      ASSERT_TRUE(ReadBack(qsm, {}, simplify, read, error)) << error;
      double base = 0.0;
      const double refined = RefinedVolume(read.Qsm, base);
      const double ratio = refined / read.Qsm.CylinderVolume;
      std::printf("seed %u%s: %zu bones, cylinder volume %.6g, base mesh %.4f x, refined %.4f x\n",
        seed,
        simplify ? " simplified" : "",
        read.Qsm.Skeleton.Bones.size(),
        read.Qsm.CylinderVolume,
        base / read.Qsm.CylinderVolume,
        ratio);
      EXPECT_NEAR(ratio, 1.0, simplify ? 0.2 : 0.1) << "seed " << seed;
      EXPECT_NEAR(base / read.Qsm.CylinderVolume, 2.0 / M_PI, 0.12) << "seed " << seed;
    }
  }
}
