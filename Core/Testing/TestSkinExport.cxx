// SPDX-License-Identifier: BSD-3-Clause
// SkinExport: the joint merge, the per-vertex joints and weights, and joint transforms
// whose skin matrices reproduce the bone poses.
#include "SkinExport.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

namespace
{
using treeremodel::BoneTable;

/// A trunk of 3 bones (branch 0), a long limb of 2 bones on trunk bone 1 (branch 1), a
/// short twig of 1 bone on the limb's bone 4 (branch 2) and a medium twig of 2 bones on
/// trunk bone 2 (branch 3).
BoneTable SmallTree()
{
  BoneTable t;
  auto bone = [&](glm::vec3 s, glm::vec3 e, int parent, int branch, int level, float length)
  {
    t.Start.push_back(s);
    t.End.push_back(e);
    t.Parent.push_back(parent);
    t.Branch.push_back(branch);
    t.Level.push_back(level);
    t.BranchLength.push_back(length);
    t.BranchRootWidth.push_back(0.1f);
  };
  bone({ 0, 0, 0 }, { 0, 1, 0 }, -1, 0, 0, 3);
  bone({ 0, 1, 0 }, { 0, 2, 0 }, 0, 0, 0, 3);
  bone({ 0, 2, 0 }, { 0, 3, 0 }, 1, 0, 0, 3);
  bone({ 0, 1, 0 }, { 1, 1.5, 0 }, 1, 1, 1, 2);
  bone({ 1, 1.5, 0 }, { 2, 2, 0 }, 3, 1, 1, 2);
  bone({ 2, 2, 0 }, { 2, 2.3, 0 }, 4, 2, 2, 0.3f);
  bone({ 0, 2, 0 }, { 0, 2.5, 0.5f }, 2, 3, 1, 0.8f);
  bone({ 0, 2.5, 0.5f }, { 0, 2.8, 0.9f }, 6, 3, 1, 0.8f);
  return t;
}
} // namespace

TEST(SkinExport, NoCapKeepsOneJointPerBone)
{
  const BoneTable t = SmallTree();
  const treeremodel::JointMerge m = treeremodel::MergeJoints(t, 0);
  ASSERT_TRUE(m.Error.empty());
  ASSERT_EQ(m.JointBone.size(), t.size());
  for (std::size_t k = 0; k < t.size(); ++k)
  {
    EXPECT_EQ(m.BoneJoint[k], static_cast<int>(k));
    EXPECT_EQ(m.JointParent[k], t.Parent[k]);
  }
  EXPECT_EQ(m.MergedBranches, 0);
}

TEST(SkinExport, MergesTheShortestBranchesIntoTheBoneTheyLeaveFrom)
{
  const BoneTable t = SmallTree();
  // 8 bones, at most 7: the shortest branch (the 1-bone twig) goes into limb bone 4.
  treeremodel::JointMerge m = treeremodel::MergeJoints(t, 7);
  ASSERT_TRUE(m.Error.empty()) << m.Error;
  EXPECT_EQ(m.JointBone.size(), 7u);
  EXPECT_EQ(m.MergedBranches, 1);
  EXPECT_EQ(m.BoneJoint[5], m.BoneJoint[4]);
  // At most 4: then the medium twig (2 bones) into trunk bone 2, and the limb (2 bones)
  // into trunk bone 1, carrying the twig merged into it.
  m = treeremodel::MergeJoints(t, 4);
  ASSERT_TRUE(m.Error.empty()) << m.Error;
  EXPECT_EQ(m.JointBone, (std::vector<int>{ 0, 1, 2 }));
  EXPECT_EQ(m.MergedBranches, 3);
  EXPECT_EQ(m.BoneJoint[6], 2);
  EXPECT_EQ(m.BoneJoint[7], 2);
  EXPECT_EQ(m.BoneJoint[3], 1);
  EXPECT_EQ(m.BoneJoint[4], 1);
  EXPECT_EQ(m.BoneJoint[5], 1);
  EXPECT_EQ(m.JointParent, (std::vector<int>{ -1, 0, 1 }));
  // Fewer than the trunk's three bones is impossible.
  m = treeremodel::MergeJoints(t, 2);
  EXPECT_NE(m.Error.find("needs 3"), std::string::npos) << m.Error;
}

TEST(SkinExport, JointWeightsSumMergedBonesSortAndZeroTheUnused)
{
  std::vector<int> boneJoint{ 0, 1, 1, 2, 3, 4 };
  std::array<std::uint16_t, 4> j;
  std::array<float, 4> w;
  const int ids[4] = { 1, 2, 3, -1 };
  const float weights[4] = { 0.25f, 0.25f, 0.5f, 0.0f };
  treeremodel::JointWeights(ids, weights, 4, boneJoint, j, w);
  // bones 1 and 2 share joint 1: 0.5 each for joints 1 and 2, order kept on a tie.
  EXPECT_EQ(j[0], 1);
  EXPECT_EQ(j[1], 2);
  EXPECT_EQ(j[2], 0);
  EXPECT_EQ(j[3], 0);
  EXPECT_FLOAT_EQ(w[0], 0.5f);
  EXPECT_FLOAT_EQ(w[1], 0.5f);
  EXPECT_EQ(w[2], 0.0f);
  EXPECT_EQ(w[3], 0.0f);
  const int more[4] = { 5, 4, 3, 0 };
  const float unnormalised[4] = { 1.0f, 3.0f, 0.0f, 4.0f };
  treeremodel::JointWeights(more, unnormalised, 4, boneJoint, j, w);
  EXPECT_EQ(j[0], 0);
  EXPECT_EQ(j[1], 3);
  EXPECT_EQ(j[2], 4);
  EXPECT_EQ(j[3], 0);
  EXPECT_FLOAT_EQ(w[0] + w[1] + w[2] + w[3], 1.0f);
  EXPECT_FLOAT_EQ(w[0], 0.5f);
  EXPECT_EQ(w[3], 0.0f);
}

TEST(SkinExport, LocalTransformsReproduceThePoses)
{
  const BoneTable t = SmallTree();
  // Local rotations stacked as the wind stacks them.
  std::vector<glm::mat3> local;
  for (std::size_t k = 0; k < t.size(); ++k)
  {
    local.push_back(glm::mat3(glm::rotate(glm::mat4(1.0f),
      0.1f * static_cast<float>(k + 1),
      glm::normalize(glm::vec3(1.0f, 0.3f * k, -0.5f)))));
  }
  const std::vector<treeremodel::BonePose> poses = treeremodel::ComposeBonePoses(t, local);
  for (int cap : { 0, 5, 3 })
  {
    const treeremodel::JointMerge m = treeremodel::MergeJoints(t, cap);
    ASSERT_TRUE(m.Error.empty());
    const std::vector<treeremodel::BonePose> skin =
      treeremodel::JointSkinMatrices(t, m, treeremodel::JointLocalTransforms(t, m, poses));
    for (std::size_t j = 0; j < m.JointBone.size(); ++j)
    {
      const auto& expected = poses[static_cast<std::size_t>(m.JointBone[j])];
      for (int i = 0; i < 12; ++i)
      {
        EXPECT_NEAR(
          skin[j][static_cast<std::size_t>(i)], expected[static_cast<std::size_t>(i)], 2e-6f)
          << "cap " << cap << ", joint " << j << ", entry " << i;
      }
    }
    // The rest pose: identity skin matrices.
    const std::vector<treeremodel::BonePose> restSkin =
      treeremodel::JointSkinMatrices(t, m, treeremodel::JointLocalTransforms(t, m, {}));
    for (const auto& s : restSkin)
    {
      for (int i = 0; i < 12; ++i)
      {
        EXPECT_NEAR(s[static_cast<std::size_t>(i)],
          treeremodel::IdentityPose()[static_cast<std::size_t>(i)],
          1e-6f);
      }
    }
  }
}

TEST(SkinExport, NormalMapOfAFlatDisplacementFacesOutward)
{
  treeremodel::refine::DisplacementMap flat;
  flat.Width = 8;
  flat.Height = 4;
  flat.Values.assign(32, 0.37f);
  const treeremodel::NormalMap map = treeremodel::BakeNormalMap(flat, 0.15);
  ASSERT_EQ(map.Width, 8);
  ASSERT_EQ(map.Height, 4);
  const std::vector<std::uint8_t> rgb = treeremodel::EncodeNormalMap(map);
  ASSERT_EQ(rgb.size(), 3u * 32u);
  for (std::size_t k = 0; k < 32; ++k)
  {
    EXPECT_EQ(map.Normals[k], glm::vec3(0.0f, 0.0f, 1.0f));
    // (0.5, 0.5, 1) in 8 bits: 128 (127.5 rounded), 128, 255.
    EXPECT_EQ(rgb[3 * k + 0], 128);
    EXPECT_EQ(rgb[3 * k + 1], 128);
    EXPECT_EQ(rgb[3 * k + 2], 255);
  }
  // No map at all: one flat texel.
  const treeremodel::NormalMap none = treeremodel::BakeNormalMap({}, 0.15);
  ASSERT_EQ(none.Normals.size(), 1u);
  EXPECT_EQ(none.Normals[0], glm::vec3(0.0f, 0.0f, 1.0f));
}

TEST(SkinExport, NormalMapOfTheBarkIsUnitAndTiltsAgainstTheSlope)
{
  treeremodel::refine::DisplacementMap bark;
  bark.Width = bark.Height = 64;
  bark.Values = treeremodel::refine::BuildBarkMap(64);
  const treeremodel::NormalMap map = treeremodel::BakeNormalMap(bark, 0.15);
  ASSERT_EQ(map.Normals.size(), 64u * 64u);
  double tilted = 0.0;
  for (const glm::vec3& n : map.Normals)
  {
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
    EXPECT_GT(n.z, 0.0f);
    tilted = std::max(tilted, static_cast<double>(std::sqrt(n.x * n.x + n.y * n.y)));
  }
  EXPECT_GT(tilted, 0.05); // the furrows show
  // A ramp up in u (h = u, wrapping aside): the normal leans to -u by atan(scale / pi).
  treeremodel::refine::DisplacementMap ramp;
  ramp.Width = 16;
  ramp.Height = 2;
  for (int j = 0; j < 2; ++j)
  {
    for (int i = 0; i < 16; ++i)
    {
      ramp.Values.push_back(static_cast<float>(i) / 16.0f);
    }
  }
  const double scale = 0.5;
  const treeremodel::NormalMap leaning = treeremodel::BakeNormalMap(ramp, scale);
  const glm::vec3 n = leaning.Normals[5]; // inside the ramp, away from the wrap
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(n.x / n.z, -scale / pi, 1e-5);
  EXPECT_NEAR(n.y, 0.0f, 1e-6f);
  // Twice the scale leans it further.
  EXPECT_LT(treeremodel::BakeNormalMap(ramp, 2 * scale).Normals[5].x, n.x);
}
