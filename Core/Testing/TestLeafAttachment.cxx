// SPDX-License-Identifier: BSD-3-Clause
#include "LeafAttachment.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

using namespace treeremodel;

namespace
{
/// A trunk of two bones up the y axis (branch 0) and a twig of one bone along x from
/// its middle joint (branch 1); reader branches 5 and 7 are skeleton branches 0 and 1.
LeafAttachmentInput TwoBranches()
{
  LeafAttachmentInput in;
  in.BoneStart = { { 0, 0, 0 }, { 0, 2, 0 }, { 0, 2, 0 } };
  in.BoneEnd = { { 0, 2, 0 }, { 0, 4, 0 }, { 2, 2, 0 } };
  in.BoneBranch = { 0, 0, 1 };
  in.BoneParent = { -1, 0, 0 };
  in.BoneTree = { 0, 0, 0 };
  in.SourceBranchToBranch = { -1, -1, -1, -1, -1, 0, -1, 1 };
  return in;
}

/// Adds a one-polygon leaf.
void AddLeaf(LeafAttachmentInput& in, const std::vector<glm::dvec3>& corners, int sourceBranch)
{
  const auto first = static_cast<std::int64_t>(in.Points.size());
  if (in.FaceOffsets.empty())
  {
    in.FaceOffsets.push_back(0);
  }
  for (std::size_t k = 0; k < corners.size(); ++k)
  {
    in.Points.push_back(corners[k]);
    in.FaceConnectivity.push_back(first + static_cast<std::int64_t>(k));
  }
  in.FaceOffsets.push_back(static_cast<std::int64_t>(in.FaceConnectivity.size()));
  in.FaceLeaf.push_back(static_cast<int>(in.FaceLeaf.size()));
  in.FaceSourceBranch.push_back(sourceBranch);
}

/// Adds a square leaf card of side `side` in the plane z = c.z, centred at c.
void AddCard(LeafAttachmentInput& in, glm::dvec3 c, double side, int sourceBranch)
{
  const double h = side / 2;
  AddLeaf(in,
    { c + glm::dvec3(-h, -h, 0),
      c + glm::dvec3(h, -h, 0),
      c + glm::dvec3(h, h, 0),
      c + glm::dvec3(-h, h, 0) },
    sourceBranch);
}
} // namespace

TEST(LeafAttachment, RigidOnTheClosestBoneOfItsBranch)
{
  LeafAttachmentInput in = TwoBranches();
  // Beside the twig at x = 1.5, closer to the twig than to the trunk.
  AddCard(in, { 1.5, 2.6, 0.0 }, 0.4, 7);
  const LeafAttachmentResult r = AttachLeaves(in);
  ASSERT_TRUE(r.Ok) << r.Error;
  ASSERT_EQ(r.Leaves.size(), 1u);
  const auto& leaf = r.Leaves[0];
  EXPECT_EQ(leaf.Bone, 2);
  EXPECT_EQ(leaf.OtherBone, -1);
  EXPECT_EQ(leaf.Branch, 1);
  EXPECT_TRUE(leaf.BranchKnown);
  // The stalk is the card's lower edge (y = 2.4): its closest twig points lie at
  // x = 1.3 .. 1.7 on the bone; the first corner found is (1.3, 2.4).
  EXPECT_NEAR(leaf.AttachPoint.y, 2.0, 1e-12);
  EXPECT_NEAR(leaf.AttachPoint.x, 1.3, 1e-12);
  EXPECT_NEAR(leaf.Parameter, 0.65, 1e-12);
  EXPECT_NEAR(leaf.Size, 0.4 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(std::abs(leaf.Normal.z), 1.0, 1e-12);
  EXPECT_TRUE(r.Warnings.empty());
  // Texture coordinates span the card: v from the stalk edge (y = 2.4, nearest the twig)
  // to the far edge, u across.
  float vLow = 1, vHigh = 0, uLow = 1, uHigh = 0;
  for (int p = 0; p < 4; ++p)
  {
    uLow = std::min(uLow, r.PointTCoords[2 * p]);
    uHigh = std::max(uHigh, r.PointTCoords[2 * p]);
    vLow = std::min(vLow, r.PointTCoords[2 * p + 1]);
    vHigh = std::max(vHigh, r.PointTCoords[2 * p + 1]);
  }
  EXPECT_FLOAT_EQ(uLow, 0.0f);
  EXPECT_FLOAT_EQ(uHigh, 1.0f);
  EXPECT_FLOAT_EQ(vLow, 0.0f);
  EXPECT_FLOAT_EQ(vHigh, 1.0f);
  EXPECT_LT(r.PointTCoords[1] + r.PointTCoords[3], r.PointTCoords[5] + r.PointTCoords[7]);
  for (int p = 0; p < 4; ++p)
  {
    EXPECT_EQ(r.PointBoneIds[4 * p], 2);
    EXPECT_EQ(r.PointBoneIds[4 * p + 1], -1);
    EXPECT_FLOAT_EQ(r.PointBoneWeights[4 * p], 1.0f);
  }
}

TEST(LeafAttachment, ItsBranchWinsOverANearerOne)
{
  LeafAttachmentInput in = TwoBranches();
  // Nearer the trunk (x = 0.3) but read as sitting on the twig (reader branch 7).
  AddCard(in, { 0.3, 3.0, 0.0 }, 0.1, 7);
  const LeafAttachmentResult r = AttachLeaves(in);
  ASSERT_TRUE(r.Ok) << r.Error;
  EXPECT_EQ(r.Leaves[0].Bone, 2);
  // Without a known branch the nearest bone (the trunk's upper one) is taken, with a warning.
  in.FaceSourceBranch[0] = -1;
  const LeafAttachmentResult u = AttachLeaves(in);
  ASSERT_TRUE(u.Ok) << u.Error;
  EXPECT_EQ(u.Leaves[0].Bone, 1);
  EXPECT_FALSE(u.Leaves[0].BranchKnown);
  EXPECT_EQ(u.UnknownBranchLeaves, 1);
  ASSERT_EQ(u.Warnings.size(), 1u);
  EXPECT_NE(u.Warnings[0].find("nearest bone"), std::string::npos);
  // A reader branch the skeleton does not hold counts as unknown too.
  in.FaceSourceBranch[0] = 3;
  EXPECT_EQ(AttachLeaves(in).Leaves[0].Bone, 1);
}

TEST(LeafAttachment, BlendedAcrossAJointItSitsOn)
{
  LeafAttachmentInput in = TwoBranches();
  // Its nearest corner is level with the trunk's middle joint (0, 2, 0).
  AddLeaf(in, { { -0.2, 2.0, 0.0 }, { -1.0, 2.5, 0.0 }, { -1.0, 1.5, 0.0 } }, 5);
  const LeafAttachmentResult r = AttachLeaves(in);
  ASSERT_TRUE(r.Ok) << r.Error;
  const auto& leaf = r.Leaves[0];
  EXPECT_EQ(leaf.Branch, 0);
  ASSERT_NE(leaf.OtherBone, -1);
  EXPECT_TRUE((leaf.Bone == 0 && leaf.OtherBone == 1) || (leaf.Bone == 1 && leaf.OtherBone == 0));
  EXPECT_EQ(leaf.AttachPoint, glm::dvec3(0, 2, 0));
  for (int p = 0; p < 3; ++p)
  {
    EXPECT_FLOAT_EQ(r.PointBoneWeights[4 * p] + r.PointBoneWeights[4 * p + 1], 1.0f);
    EXPECT_FLOAT_EQ(r.PointBoneWeights[4 * p], 0.5f);
  }
  // The twig's bone starts there too, but belongs to another branch: never blended in.
  EXPECT_NE(leaf.Bone, 2);
  EXPECT_NE(leaf.OtherBone, 2);
}

TEST(LeafAttachment, BadInputIsAnError)
{
  LeafAttachmentInput in = TwoBranches();
  AddCard(in, { 1.0, 2.5, 0.0 }, 0.2, 7);
  LeafAttachmentInput noBones = in;
  noBones.BoneStart.clear();
  noBones.BoneEnd.clear();
  noBones.BoneBranch.clear();
  noBones.BoneParent.clear();
  noBones.BoneTree.clear();
  LeafAttachmentResult r = AttachLeaves(noBones);
  EXPECT_FALSE(r.Ok);
  EXPECT_NE(r.Error.find("no bones"), std::string::npos);
  LeafAttachmentInput badPoint = in;
  badPoint.FaceConnectivity[2] = 99;
  r = AttachLeaves(badPoint);
  EXPECT_FALSE(r.Ok);
  EXPECT_NE(r.Error.find("point 99"), std::string::npos);
  LeafAttachmentInput badSizes = in;
  badSizes.BoneParent.pop_back();
  EXPECT_FALSE(AttachLeaves(badSizes).Ok);
}

TEST(LeafAttachment, AStrayLeafGoesToTheNearestBoneWithAWarning)
{
  LeafAttachmentInput in = TwoBranches();
  // Read as on the twig (reader branch 7), but far above the whole tree: nearest to the
  // trunk's upper bone (0, 2, 0)-(0, 4, 0), 6 above its end.
  AddCard(in, { 0.0, 10.0, 0.0 }, 0.1, 7);
  const LeafAttachmentResult r = AttachLeaves(in);
  ASSERT_TRUE(r.Ok) << r.Error;
  EXPECT_EQ(r.Leaves[0].Bone, 1);
  EXPECT_EQ(r.FarLeaves, 1);
  EXPECT_NEAR(r.FarthestLeafGap, std::sqrt(0.05 * 0.05 + 5.95 * 5.95), 1e-9);
  EXPECT_EQ(r.Leaves[0].AttachPoint, glm::dvec3(0, 4, 0));
  ASSERT_EQ(r.Warnings.size(), 1u);
  EXPECT_NE(r.Warnings[0].find("1 leaves sit far from every branch"), std::string::npos);
  EXPECT_NE(r.Warnings[0].find("attached to the nearest bone"), std::string::npos);
  // Beside the twig it stays on the twig, without a warning.
  in = TwoBranches();
  AddCard(in, { 1.0, 2.1, 0.0 }, 0.1, 7);
  const LeafAttachmentResult near = AttachLeaves(in);
  EXPECT_EQ(near.Leaves[0].Bone, 2);
  EXPECT_EQ(near.FarLeaves, 0);
  EXPECT_TRUE(near.Warnings.empty());
}
