// SPDX-License-Identifier: BSD-3-Clause
#include "BoneAnimation.h"
#include "BranchWrapper.h"
#include "ChainTestUtilities.h"
#include "Skeleton.h"
#include "SkinWeights.h"
#include "TreeGenerator.h"
#include "TreeRefinement.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace treeremodel;

namespace
{

// Rest-pose bone table of a skeleton, as vtkBranchWrapper writes it.
BoneTable TableOf(const Skeleton& s)
{
  BoneTable t;
  for (const Bone& b : s.Bones)
  {
    const SkeletonBranch& branch = s.Branches[static_cast<std::size_t>(b.Branch)];
    t.Start.emplace_back(b.Start);
    t.End.emplace_back(b.End);
    t.Parent.push_back(b.ParentBone);
    t.Level.push_back(b.Level);
    t.Branch.push_back(b.Branch);
    t.BranchLength.push_back(static_cast<float>(branch.Length));
    t.BranchRootWidth.push_back(static_cast<float>(branch.RootWidth));
  }
  return t;
}

Skeleton GeneratedSkeleton(std::size_t branches, int levels)
{
  return SkeletonOf(GenerateTree(OptionsForBranchCount(branches, levels)));
}

// A straight chain of `n` unit bones along +z, each the child of the previous.
BoneTable Chain(int n)
{
  BoneTable t;
  for (int k = 0; k < n; ++k)
  {
    t.Start.emplace_back(0.0f, 0.0f, static_cast<float>(k));
    t.End.emplace_back(0.0f, 0.0f, static_cast<float>(k + 1));
    t.Parent.push_back(k - 1);
    t.Level.push_back(0);
    t.Branch.push_back(0);
    t.BranchLength.push_back(static_cast<float>(n));
    t.BranchRootWidth.push_back(0.5f);
  }
  return t;
}

float MaxRotationError(const BonePose& m)
{
  // R^T R = I for a rigid transform
  float err = 0.0f;
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      float d = 0.0f;
      for (int k = 0; k < 3; ++k)
      {
        d += m[static_cast<std::size_t>(4 * k + i)] * m[static_cast<std::size_t>(4 * k + j)];
      }
      err = std::max(err, std::fabs(d - (i == j ? 1.0f : 0.0f)));
    }
  }
  return err;
}

/// `one` and a copy of it moved by `offset`, in one table: two trees (the copy's roots have
/// no parent, its parents are shifted by one's size).
BoneTable TwoTreesOf(const BoneTable& one, const glm::vec3& offset)
{
  BoneTable two = one;
  const std::size_t n = one.size();
  for (std::size_t k = 0; k < n; ++k)
  {
    two.Start.push_back(one.Start[k] + offset);
    two.End.push_back(one.End[k] + offset);
    two.Parent.push_back(one.Parent[k] < 0 ? -1 : one.Parent[k] + static_cast<int>(n));
    two.Level.push_back(one.Level[k]);
    two.Branch.push_back(one.Branch[k]);
    two.BranchLength.push_back(one.BranchLength[k]);
    two.BranchRootWidth.push_back(one.BranchRootWidth[k]);
  }
  return two;
}

} // namespace

TEST(BoneAnimation, IdentityRotationsGiveTheRestPoseExactly)
{
  const BoneTable t = Chain(5);
  const std::vector<BonePose> poses =
    ComposeBonePoses(t, std::vector<glm::mat3>(t.size(), glm::mat3(1.0f)));
  ASSERT_EQ(poses.size(), t.size());
  for (const BonePose& p : poses)
  {
    EXPECT_EQ(p, IdentityPose());
  }
  WindParameters calm;
  calm.Strength = 0.0;
  for (const BonePose& p : WindPoses(t, calm, 3.7))
  {
    EXPECT_EQ(p, IdentityPose());
  }
}

TEST(BoneAnimation, RotationsStackFromTheRootToTheTip)
{
  // Turning the first bone by 90 degrees about x swings the whole chain into -y;
  // turning the second back by -90 degrees makes the rest point along z again.
  const BoneTable t = Chain(3);
  const glm::mat3 quarter(glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(1, 0, 0)));
  const glm::mat3 back(glm::rotate(glm::mat4(1.0f), glm::radians(-90.0f), glm::vec3(1, 0, 0)));
  const std::vector<BonePose> poses = ComposeBonePoses(t, { quarter, back, glm::mat3(1.0f) });
  auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-5f; };
  EXPECT_TRUE(near(ApplyPose(poses[0], t.End[0]), glm::vec3(0, -1, 0)));
  // the second bone starts where the first now ends, and points along +z again
  EXPECT_TRUE(near(ApplyPose(poses[1], t.Start[1]), glm::vec3(0, -1, 0)));
  EXPECT_TRUE(near(ApplyPose(poses[1], t.End[1]), glm::vec3(0, -1, 1)));
  EXPECT_TRUE(near(ApplyPose(poses[2], t.End[2]), glm::vec3(0, -1, 2)));
}

TEST(BoneAnimation, RandomPosesKeepEveryJointClosedAndEveryBoneRigid)
{
  const Skeleton s = GeneratedSkeleton(300, 4);
  const BoneTable t = TableOf(s);
  ASSERT_EQ(CheckBoneTable(t), "");
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> angle(-0.6f, 0.6f), axis(-1.0f, 1.0f);
  std::vector<glm::mat3> local(t.size());
  for (auto& r : local)
  {
    glm::vec3 a(axis(rng), axis(rng), axis(rng));
    r = glm::mat3(glm::rotate(glm::mat4(1.0f), angle(rng), glm::normalize(a + glm::vec3(1e-3f))));
  }
  const std::vector<BonePose> poses = ComposeBonePoses(t, local);
  const float scale = glm::length(t.End.back() - t.Start.front()) + 1.0f;
  for (std::size_t k = 0; k < t.size(); ++k)
  {
    EXPECT_LT(MaxRotationError(poses[k]), 1e-5f) << "bone " << k;
    const float rest = glm::length(t.End[k] - t.Start[k]);
    const float posed =
      glm::length(ApplyPose(poses[k], t.End[k]) - ApplyPose(poses[k], t.Start[k]));
    EXPECT_NEAR(posed, rest, 1e-5f * scale) << "bone " << k;
    const int p = t.Parent[k];
    if (p >= 0)
    {
      // a bone turns about its own start, which its parent carries along
      const glm::vec3 byChild = ApplyPose(poses[k], t.Start[k]);
      const glm::vec3 byParent = ApplyPose(poses[static_cast<std::size_t>(p)], t.Start[k]);
      EXPECT_LT(glm::length(byChild - byParent), 1e-4f * scale) << "bone " << k;
    }
  }
}

TEST(BoneAnimation, WindBendsDownwindMoreForSlenderHighLevelBranches)
{
  const Skeleton s = GeneratedSkeleton(300, 4);
  const BoneTable t = TableOf(s);
  WindParameters wind;
  wind.Strength = 1.0;
  wind.Direction = glm::dvec3(1.0, 0.0, 0.0);
  // the generator's trees are Y-up or Z-up; both are across x
  const std::vector<BonePose> poses = WindPoses(t, wind, 1.25);
  ASSERT_EQ(poses.size(), t.size());

  // Every branch's tip moves downwind; the mean turn of a branch's tip direction
  // grows with its level.
  std::map<int, std::pair<double, int>> turnPerLevel;
  int downwind = 0, branches = 0;
  for (const SkeletonBranch& b : s.Branches)
  {
    if (b.NumBones == 0)
    {
      continue;
    }
    const std::size_t last = static_cast<std::size_t>(b.FirstBone + b.NumBones - 1);
    const glm::vec3 moved = ApplyPose(poses[last], t.End[last]) - t.End[last];
    ++branches;
    downwind += moved.x > 0.0f ? 1 : 0;
    const glm::vec3 d0 = glm::normalize(t.End[last] - t.Start[last] + glm::vec3(1e-9f));
    const glm::vec3 d1 = RotateByPose(poses[last], d0);
    auto& acc = turnPerLevel[b.Level];
    acc.first += std::acos(std::min(1.0f, glm::dot(d0, d1)));
    acc.second += 1;
  }
  EXPECT_GT(downwind, 0.9 * branches);
  double previous = -1.0;
  for (const auto& level : turnPerLevel)
  {
    const double mean = level.second.first / level.second.second;
    EXPECT_GT(mean, previous) << "level " << level.first;
    previous = mean;
  }
  EXPECT_GT(turnPerLevel.begin()->second.first, 0.0); // even the trunk moves
}

TEST(BoneAnimation, WindIsDeterministicAndSeeded)
{
  const BoneTable t = TableOf(GeneratedSkeleton(100, 3));
  WindParameters wind;
  wind.Strength = 2.0;
  const auto a = WindPoses(t, wind, 0.8);
  const auto b = WindPoses(t, wind, 0.8);
  EXPECT_EQ(a, b);
  const auto later = WindPoses(t, wind, 1.3);
  EXPECT_NE(a, later);
  WindParameters other = wind;
  other.Seed = wind.Seed + 1;
  EXPECT_NE(a, WindPoses(t, other, 0.8));
  // stronger wind bends further
  WindParameters strong = wind;
  strong.Strength = 4.0;
  const auto c = WindPoses(t, strong, 0.8);
  const std::size_t tip = t.size() - 1;
  EXPECT_GT(glm::length(ApplyPose(c[tip], t.End[tip]) - t.End[tip]),
    glm::length(ApplyPose(a[tip], t.End[tip]) - t.End[tip]));
  for (double time : { 0.0, 0.5, 7.0, 100.0 })
  {
    const double g = WindGust(wind, time);
    EXPECT_GE(g, 0.0);
    EXPECT_LE(g, 1.0);
  }
}

TEST(BoneAnimation, EachTreeGetsTheGustsWhenTheFrontReachesIt)
{
  // Two copies of one tree, the second `distance` downwind (same branch ids, so the same
  // sway phases): only the gusts tell them apart, and they reach the second tree later by
  // distance / GustFrontSpeed.
  const BoneTable a = TableOf(GeneratedSkeleton(100, 3));
  const std::size_t n = a.size();
  auto forest = [&](double distance)
  {
    BoneTable t = a;
    for (std::size_t k = 0; k < n; ++k)
    {
      t.Start.push_back(a.Start[k] + glm::vec3(static_cast<float>(distance), 0.0f, 0.0f));
      t.End.push_back(a.End[k] + glm::vec3(static_cast<float>(distance), 0.0f, 0.0f));
      t.Parent.push_back(a.Parent[k] < 0 ? -1 : a.Parent[k] + static_cast<int>(n));
      t.Level.push_back(a.Level[k]);
      t.Branch.push_back(a.Branch[k]);
      t.BranchLength.push_back(a.BranchLength[k]);
      t.BranchRootWidth.push_back(a.BranchRootWidth[k]);
    }
    return t;
  };
  const BoneTable near = forest(40.0), far = forest(60.0);
  const std::vector<int> trees = BoneTrees(near);
  for (std::size_t k = 0; k < 2 * n; ++k)
  {
    ASSERT_EQ(trees[k], k < n ? 0 : 1) << k;
  }
  WindParameters wind; // blows along +x
  wind.Strength = 2.0;
  WindParameters calm = wind;
  calm.GustStrength = 0.0;
  // Largest difference between the rotations of tree 0 in `x` and those of tree `tree` in
  // `y` (float: the copy's coordinates round differently, so never exactly equal).
  auto difference = [n](const std::vector<glm::mat3>& x, const std::vector<glm::mat3>& y, int tree)
  {
    float largest = 0.0f;
    for (std::size_t k = 0; k < n; ++k)
    {
      for (int c = 0; c < 3; ++c)
      {
        largest = std::max(largest, glm::length(x[k][c] - y[tree * n + k][c]));
      }
    }
    return largest;
  };
  // Without gusts the two sway alike.
  const auto still = WindRotations(near, calm, 3.0);
  EXPECT_LT(difference(still, still, 1), 1e-4f);
  // With gusts they do not.
  float apart = 0.0f;
  for (const double time : { 0.7, 2.9, 6.1 })
  {
    const auto r = WindRotations(near, wind, time);
    apart = std::max(apart, difference(r, r, 1));
  }
  EXPECT_GT(apart, 1e-2f);
  // 20 units farther downwind, the second tree gets the same gusts 20 / GustFrontSpeed s
  // later (with the sway frozen, SwayFrequency 0, the gusts are all that changes in time).
  WindParameters frozen = wind;
  frozen.SwayFrequency = 0.0;
  for (const double time : { 0.7, 2.9, 6.1 })
  {
    const auto x = WindRotations(near, frozen, time);
    const auto y = WindRotations(far, frozen, time + 20.0 / frozen.GustFrontSpeed);
    // tree 1 of x against tree 1 of y: shift x so that its tree 1 is compared
    const std::vector<glm::mat3> x1(x.begin() + static_cast<std::ptrdiff_t>(n), x.end());
    EXPECT_LT(difference(x1, y, 1), 1e-4f) << time;
  }
  // The upwind tree does not depend on where the other stands.
  EXPECT_LT(difference(WindRotations(near, wind, 2.0), WindRotations(far, wind, 2.0), 0), 1e-6f);
}

TEST(BoneAnimation, APreparedWorkspacePosesExactlyTheMaskedBones)
{
  // One tree, and two trees in one table (each tree its own gust front).
  const BoneTable one = TableOf(GeneratedSkeleton(200, 4));
  const BoneTable two = TwoTreesOf(one, glm::vec3(7.0f, 0.0f, 0.0f));
  WindParameters wind;
  wind.Strength = 2.0;
  for (const BoneTable* bones : std::vector<const BoneTable*>{ &one, &two })
  {
    WindPoseWorkspace work;
    std::vector<BonePose> poses;
    // up and down the levels: a bone posed before and left out now returns to rest
    for (const int level : { 0, 2, 1, -1, 0 })
    {
      const std::vector<char> mask = BonesToPose(*bones, level);
      PrepareWindPoses(*bones, mask, work, poses);
      ASSERT_EQ(
        work.PosedOrder.size(), static_cast<std::size_t>(std::count(mask.begin(), mask.end(), 1)));
      for (const double time : { 0.4, 2.5, 7.1 })
      {
        WindPoses(*bones, wind, time, work, poses);
        const std::vector<BonePose> all = WindPoses(*bones, wind, time);
        ASSERT_EQ(poses.size(), bones->size());
        for (std::size_t k = 0; k < bones->size(); ++k)
        {
          ASSERT_EQ(poses[k], mask[k] ? all[k] : IdentityPose())
            << "bone " << k << " of level " << bones->Level[k] << ", mask level " << level
            << ", t = " << time;
        }
      }
    }
  }
}

TEST(BoneAnimation, APreparedWorkspaceFollowsEveryChangeOfTheWind)
{
  // The workspace keeps each bone's wind terms between frames: a change of any wind
  // parameter, without a new PrepareWindPoses, must give that wind's poses, not the last.
  const BoneTable one = TableOf(GeneratedSkeleton(120, 3));
  // two trees: the gust front speed matters
  const BoneTable bones = TwoTreesOf(one, glm::vec3(5.0f, 0.0f, 0.0f));
  const std::vector<char> mask = BonesToPose(bones, 1);
  WindPoseWorkspace work;
  std::vector<BonePose> poses;
  PrepareWindPoses(bones, mask, work, poses);
  WindParameters wind;
  wind.Strength = 2.0;
  std::vector<std::pair<std::string, std::function<void(WindParameters&)>>> changes = {
    { "none", [](WindParameters&) {} },
    { "direction", [](WindParameters& w) { w.Direction = glm::dvec3(0.3, 0.0, 1.0); } },
    { "flexibility", [](WindParameters& w) { w.Flexibility = 1.7; } },
    { "sway frequency", [](WindParameters& w) { w.SwayFrequency = 0.8; } },
    { "gust front speed", [](WindParameters& w) { w.GustFrontSpeed = 0.5; } },
    { "seed", [](WindParameters& w) { w.Seed = 7u; } },
    { "strength", [](WindParameters& w) { w.Strength = 3.0; } },
    { "gust strength", [](WindParameters& w) { w.GustStrength = 1.4; } },
    { "gust frequency", [](WindParameters& w) { w.GustFrequency = 0.4; } },
  };
  const double time = 3.3;
  std::vector<BonePose> last;
  for (const auto& change : changes)
  {
    change.second(wind);
    WindPoses(bones, wind, time, work, poses);
    const std::vector<BonePose> all = WindPoses(bones, wind, time);
    for (std::size_t k = 0; k < bones.size(); ++k)
    {
      ASSERT_EQ(poses[k], mask[k] ? all[k] : IdentityPose())
        << "bone " << k << " after a change of the " << change.first;
    }
    if (!last.empty())
    {
      EXPECT_NE(poses, last) << "the " << change.first << " changed no pose";
    }
    last = poses;
  }
}

TEST(BoneAnimation, ThreadsGiveTheSameRotations)
{
  const BoneTable t = TableOf(GeneratedSkeleton(3000, 4));
  ASSERT_GT(t.size(), 8192u); // the size from which the animator uses every core
  WindParameters wind;
  wind.Strength = 2.0;
  const auto one = WindRotations(t, wind, 1.7, 1);
  EXPECT_EQ(one, WindRotations(t, wind, 1.7, 2));
  EXPECT_EQ(one, WindRotations(t, wind, 1.7, 3));
  EXPECT_EQ(one, WindRotations(t, wind, 1.7));
}

TEST(BoneAnimation, BadHierarchiesAreNamed)
{
  BoneTable t = Chain(3);
  EXPECT_EQ(CheckBoneTable(t), "");
  t.Parent[0] = 2; // 0 -> 2 -> 1 -> 0
  EXPECT_NE(CheckBoneTable(t).find("cycle"), std::string::npos);
  t = Chain(3);
  t.Parent[1] = 7;
  EXPECT_NE(CheckBoneTable(t).find("bone 1"), std::string::npos);
  t = Chain(3);
  t.Level.pop_back();
  EXPECT_NE(CheckBoneTable(t).find("lengths"), std::string::npos);
}

TEST(BoneAnimation, SkinningBlendsTheBonesByWeight)
{
  std::vector<BonePose> poses(2, IdentityPose());
  poses[1][3] = 2.0f; // bone 1 moves by +2 in x
  const int ids[4] = { 0, 1, -1, -1 };
  const float half[4] = { 0.5f, 0.5f, 0.0f, 0.0f };
  const float one[4] = { 0.0f, 1.0f, 0.0f, 0.0f };
  const glm::vec3 p(1.0f, 2.0f, 3.0f);
  EXPECT_EQ(SkinPoint(p, ids, half, 4, poses), glm::vec3(2.0f, 2.0f, 3.0f));
  EXPECT_EQ(SkinPoint(p, ids, one, 4, poses), glm::vec3(3.0f, 2.0f, 3.0f));
  const float none[4] = { 0.0f, 0.0f, 0.0f, 0.0f };
  EXPECT_EQ(SkinPoint(p, ids, none, 4, poses), p);
  const int bad[4] = { 9, -1, -1, -1 }; // out of range: ignored, not read
  EXPECT_EQ(SkinPoint(p, bad, one, 4, poses), p);
}

TEST(BoneAnimation, StrongWindKeepsTheWrappedMeshInOnePiece)
{
  // Every junction vertex is shared by the knuckle and the child's first ring, and
  // skinning moves each vertex once: no junction can open. What can go wrong is a
  // weight pointing at a far bone, stretching an edge; bound the stretch.
  const Skeleton s = GeneratedSkeleton(200, 4);
  WrappedMesh mesh;
  std::string error;
  ASSERT_TRUE(WrapSkeleton(s, BranchWrapperOptions(), mesh, error)) << error;
  const SkinWeights w = ComputeSkinWeights(mesh);
  const BoneTable t = TableOf(s);
  WindParameters wind;
  wind.Strength = 4.0;
  const std::vector<BonePose> poses = WindPoses(t, wind, 2.0);
  std::vector<glm::vec3> posed(mesh.Points.size());
  for (std::size_t v = 0; v < mesh.Points.size(); ++v)
  {
    posed[v] =
      SkinPoint(glm::vec3(mesh.Points[v]), w.BoneIds[v].data(), w.BoneWeights[v].data(), 4, poses);
    ASSERT_TRUE(
      std::isfinite(posed[v].x) && std::isfinite(posed[v].y) && std::isfinite(posed[v].z));
  }
  double maxMove = 0.0, worstStretch = 0.0;
  for (std::size_t v = 0; v < posed.size(); ++v)
  {
    maxMove =
      std::max(maxMove, static_cast<double>(glm::length(posed[v] - glm::vec3(mesh.Points[v]))));
  }
  for (const auto& tri : mesh.Triangles)
  {
    for (int k = 0; k < 3; ++k)
    {
      const auto a = static_cast<std::size_t>(tri[k]),
                 b = static_cast<std::size_t>(tri[(k + 1) % 3]);
      const double rest = glm::length(mesh.Points[a] - mesh.Points[b]);
      const double now = glm::length(posed[a] - posed[b]);
      if (rest > 1e-9)
      {
        worstStretch = std::max(worstStretch, now / rest);
      }
    }
  }
  EXPECT_GT(maxMove, 0.0);      // the wind does something
  EXPECT_LT(worstStretch, 3.0); // and tears nothing apart
}

namespace
{
// The whole core chain on a generated tree, as vtkTreeTessellationMapper uploads it.
RefinementInput RefinementInputOf(const Skeleton& s)
{
  WrappedMesh mesh;
  std::string error;
  EXPECT_TRUE(WrapSkeleton(s, BranchWrapperOptions(), mesh, error)) << error;
  return RefinementInputOf(s, mesh, ComputeSkinWeights(mesh));
}

// Largest distance between the points that the two faces of an edge give it, at a few
// places along every interior edge: the evaluation stage runs once per patch, so any
// disagreement is a crack on screen.
double LargestEdgeGap(const RefinementInput& in,
  const std::vector<glm::vec4>& poseTable,
  float displacementScale,
  bool fadeAtUnwrapConflicts = true)
{
  std::vector<glm::vec4> entries, bones;
  for (std::size_t e = 0; e < in.FaceBones.size(); ++e)
  {
    entries.emplace_back(static_cast<float>(in.FaceBones[e]), in.FaceBoneWeights[e]);
  }
  for (std::size_t b = 0; b < in.BoneStart.size(); ++b)
  {
    bones.emplace_back(in.BoneStart[b], in.BoneArcLength[b].x);
    bones.emplace_back(in.BoneEnd[b], in.BoneArcLength[b].y);
    bones.emplace_back(in.BoneBranchLength[b], in.BoneBranchRootWidth[b], in.BoneLevel[b], 0.0f);
  }
  refine::Uniforms u;
  for (float a : in.FaceArea)
  {
    u.MaxFaceArea = std::max(u.MaxFaceArea, a);
  }
  u.MaxTessellationDistance = 1e6f;
  u.TessellationStartDistance = 1e6f;
  u.DisplacementScale = displacementScale; // at full strength everywhere (eye distance 0,
  u.DisplacementLevel = 1.0f;              // and no fade by the faces' level)
  refine::DisplacementMap bark;
  bark.Width = bark.Height = 256;
  bark.Values = refine::BuildBarkMap(256);
  const auto eye = [](glm::vec3) { return 0.0f; };

  const auto neighbours = FaceNeighbours(in.Faces);
  const std::vector<std::uint8_t> corners = DisplacementCorners(in.Faces, in.TCoords, neighbours);
  auto patchOf = [&](std::size_t f)
  {
    refine::Patch p;
    for (int k = 0; k < 3; ++k)
    {
      p.Position[k] = in.Points[static_cast<std::size_t>(in.Faces[f][k])];
      p.UV[k] = in.TCoords[static_cast<std::size_t>(in.Faces[f][k])];
    }
    refine::FixSeam(p.UV);
    p.Bones = entries.data() + in.FaceBoneOffset[f];
    p.BoneCount = in.FaceBoneCount[f];
    p.BoneTable = bones.data();
    p.Poses = poseTable.empty() ? nullptr : poseTable.data();
    const int c = fadeAtUnwrapConflicts ? corners[f] : 7;
    p.DisplacementCorners = glm::vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    return p;
  };
  double gap = 0.0;
  for (std::size_t f = 0; f < in.Faces.size(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const std::int64_t g = neighbours[f][k];
      if (g < 0 || static_cast<std::size_t>(g) < f)
      {
        continue;
      }
      // edge k of f runs from vertex k+1 to k+2; find the same vertices in g
      const std::int64_t a = in.Faces[f][(k + 1) % 3], b = in.Faces[f][(k + 2) % 3];
      int ga = -1, gb = -1;
      for (int j = 0; j < 3; ++j)
      {
        ga = in.Faces[static_cast<std::size_t>(g)][j] == a ? j : ga;
        gb = in.Faces[static_cast<std::size_t>(g)][j] == b ? j : gb;
      }
      if (ga < 0 || gb < 0)
      {
        continue;
      }
      const refine::Patch pf = patchOf(f), pg = patchOf(static_cast<std::size_t>(g));
      for (float t : { 0.0f, 0.3f, 0.5f, 0.8f })
      {
        glm::vec3 bf(0.0f), bg(0.0f);
        bf[(k + 1) % 3] = 1.0f - t;
        bf[(k + 2) % 3] = t;
        bg[ga] = 1.0f - t;
        bg[gb] = t;
        const glm::vec3 x = refine::PosedEvaluate(pf, bf, u, bark, eye);
        const glm::vec3 y = refine::PosedEvaluate(pg, bg, u, bark, eye);
        gap = std::max(gap, static_cast<double>(glm::length(x - y)));
      }
    }
  }
  return gap;
}

std::vector<glm::vec4> PoseTexels(const std::vector<BonePose>& poses)
{
  std::vector<glm::vec4> texels;
  for (const BonePose& m : poses)
  {
    for (int row = 0; row < 3; ++row)
    {
      texels.emplace_back(m[4 * row], m[4 * row + 1], m[4 * row + 2], m[4 * row + 3]);
    }
  }
  return texels;
}
} // namespace

TEST(BoneAnimation, PosedRefinedSurfaceHasNoCracks)
{
  const Skeleton s = GeneratedSkeleton(150, 4);
  const RefinementInput in = RefinementInputOf(s);
  const BoneTable t = TableOf(s);
  WindParameters wind;
  wind.Strength = 4.0; // a storm
  const std::vector<BonePose> poses = WindPoses(t, wind, 2.0);
  double size = 0.0;
  for (const auto& p : in.Points)
  {
    size = std::max(size, static_cast<double>(glm::length(p - in.Points.front())));
  }
  const std::vector<glm::vec4> posedTexels = PoseTexels(poses);
  EXPECT_LT(LargestEdgeGap(in, {}, 0.0f), 1e-5 * size);
  EXPECT_LT(LargestEdgeGap(in, posedTexels, 0.0f), 1e-5 * size);
  EXPECT_LT(LargestEdgeGap(in, {}, 0.15f), 1e-5 * size);
  EXPECT_LT(LargestEdgeGap(in, posedTexels, 0.15f), 1e-5 * size);
  // Control: where the two faces of an edge unwrap u differently (tip apexes, twisted
  // junction rings), the map must fade out, or displacement alone cracks the surface.
  EXPECT_GT(LargestEdgeGap(in, {}, 0.15f, false), 1e-3 * size);

  // Control: moving every face rigidly with its first bone (no blending across the
  // face) must open cracks at the joints, or the measure could not see one.
  std::vector<BonePose> perFace = poses;
  RefinementInput rigid = in;
  for (std::size_t f = 0; f < rigid.Faces.size(); ++f)
  {
    const int o = rigid.FaceBoneOffset[f];
    for (int k = 1; k < rigid.FaceBoneCount[f]; ++k)
    {
      rigid.FaceBoneWeights[static_cast<std::size_t>(o + k)] = glm::vec3(0.0f);
    }
    rigid.FaceBoneWeights[static_cast<std::size_t>(o)] = glm::vec3(1.0f);
  }
  EXPECT_GT(LargestEdgeGap(rigid, PoseTexels(perFace), 0.0f), 1e-3 * size);

  // And the posed CPU refinement is one closed surface but for the trunk base.
  RefinementInput posedInput = in;
  posedInput.BonePoses = poses;
  RefinementParameters parameters;
  parameters.CameraPosition = glm::dvec3(in.Points.front()) + glm::dvec3(0.0, 0.0, 0.3 * size);
  const RefinementResult r = RefineTree(posedInput, parameters, 2);
  ASSERT_TRUE(r.Error.empty()) << r.Error;
  std::map<std::pair<std::int64_t, std::int64_t>, int> edges;
  for (const auto& tri : r.Triangles)
  {
    for (int k = 0; k < 3; ++k)
    {
      const std::int64_t a = tri[k], b = tri[(k + 1) % 3];
      ++edges[{ std::min(a, b), std::max(a, b) }];
    }
  }
  int boundary = 0, nonManifold = 0;
  for (const auto& e : edges)
  {
    boundary += e.second == 1 ? 1 : 0;
    nonManifold += e.second > 2 ? 1 : 0;
  }
  EXPECT_EQ(nonManifold, 0);
  EXPECT_GT(boundary, 0);          // the open trunk base, refined
  EXPECT_LT(boundary, 4 * 64 + 1); // and nothing else
  for (const auto& p : r.Points)
  {
    ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  }
}
