// SPDX-License-Identifier: BSD-3-Clause
#include "TreeRefinement.h"

#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <utility>

using namespace treeremodel;

namespace
{
// Two triangles of a strip around one bone along x, the second half as large, so the
// shared edge and the faces get different levels.
RefinementInput TwoFaces()
{
  RefinementInput in;
  in.Points = { { 0, 0, 1 }, { 2, 0, 1 }, { 0, 1, 0 }, { 1, 1, 0 } };
  in.Faces = { { { 0, 1, 2 } }, { { 2, 1, 3 } } };
  in.FaceArea = { 1.0f, 0.5f };
  in.FaceLevel = { 0, 0 };
  in.FaceBoneOffset = { 0, 1 };
  in.FaceBoneCount = { 1, 1 };
  in.FaceBones = { 0, 0 };
  in.FaceBoneWeights = { glm::vec3(1.0f), glm::vec3(1.0f) };
  in.BoneStart = { glm::vec3(-1, 0, 0) };
  in.BoneEnd = { glm::vec3(3, 0, 0) };
  in.BoneArcLength = { glm::vec2(0, 4) };
  in.BoneLevel = { 0.0f };
  in.BoneBranchLength = { 4.0f };
  in.BoneBranchRootWidth = { 2.0f };
  return in;
}
}

TEST(TreeRefinement, OddSpacingRoundsUpToOdd)
{
  EXPECT_EQ(OddSegments(1.0f, 64), 1);
  EXPECT_EQ(OddSegments(1.01f, 64), 3);
  EXPECT_EQ(OddSegments(3.0f, 64), 3);
  EXPECT_EQ(OddSegments(16.0f, 64), 17);
  EXPECT_EQ(OddSegments(64.0f, 64), 63); // clamped to max - 1 for an even max
  EXPECT_EQ(OddSegments(0.2f, 64), 1);
}

TEST(TreeRefinement, PatchCountFormula)
{
  auto count = [](float inner, float o0, float o1, float o2)
  {
    FaceTessellation t;
    t.Inner = inner;
    t.Outer = { { o0, o1, o2 } };
    return PatchTriangleCount(t, 64);
  };
  EXPECT_EQ(count(1, 1, 1, 1), 1);
  EXPECT_EQ(count(3, 3, 3, 3), 13); // 9 outer segments + 6 - 2
  EXPECT_EQ(count(1, 3, 1, 1), 9);  // inner 1 + epsilon: 5 outer segments + 6 - 2
  EXPECT_EQ(count(5, 5, 5, 5), 37);
  EXPECT_EQ(count(0, 0, 0, 0), 0);
  EXPECT_EQ(count(16, 16, 16, 16), 3 * 17 + 6 * 64 - 2);
}

TEST(TreeRefinement, GeneratedTrianglesMatchTheCountAndShareEdges)
{
  const RefinementInput in = TwoFaces();
  for (double level : { 1.0, 2.0, 3.5, 6.0, 9.0, 16.0 })
  {
    RefinementParameters p;
    p.CameraPosition = glm::dvec3(0.7, 0.3, 0.6);
    p.MaxTessellationDistance = 1000.0;
    p.MaxTessellationLevel = level;
    p.DisplacementScale = 0.0;
    const RefinementResult r = RefineTree(in, p, 1);
    ASSERT_TRUE(r.Error.empty()) << r.Error;
    std::int64_t expected = 0;
    for (const auto& l : r.Levels)
    {
      expected += PatchTriangleCount(l, 64);
    }
    EXPECT_EQ(static_cast<std::int64_t>(r.Triangles.size()), expected) << "level " << level;
    // watertight inside: every edge used once (boundary) or twice, in opposite directions
    std::map<std::pair<std::int64_t, std::int64_t>, int> directed;
    for (const auto& t : r.Triangles)
    {
      for (int k = 0; k < 3; ++k)
      {
        ++directed[{ t[k], t[(k + 1) % 3] }];
      }
    }
    for (const auto& e : directed)
    {
      EXPECT_EQ(e.second, 1) << "edge used twice in one direction at level " << level;
    }
    // refined points lie on the round surface around the bone (radius interpolated)
    for (const auto& q : r.Points)
    {
      EXPECT_GT(std::hypot(q.y, q.z), 0.69f);
      EXPECT_LT(std::hypot(q.y, q.z), 1.01f);
    }
  }
}

// A level that is not a number (0/0 in Expression 2) is one segment, not a cast of NaN.
TEST(TreeRefinement, NaNLevelIsOneSegment)
{
  EXPECT_EQ(OddSegments(std::numeric_limits<float>::quiet_NaN(), 64), 1);
  FaceTessellation t;
  t.Inner = std::numeric_limits<float>::quiet_NaN();
  t.Outer = { { 3.0f, t.Inner, 1.0f } };
  EXPECT_EQ(PatchTriangleCount(t, 64), 9); // as inner 1, outer (3, 1, 1)
}

// Points of 1e-15 beside areas and bones of unit size (a corrupt file): scaled up with the
// points to unit size the areas leave float range, which is refused, not refined into NaN levels.
// The same tree scaled whole refines.
TEST(TreeRefinement, SizesThatDisagreeWithThePointsAreRefused)
{
  const float s = 1e-15f;
  RefinementInput in = TwoFaces();
  for (auto& q : in.Points)
  {
    q *= s * s;
  }
  RefinementParameters p;
  p.CameraPosition = glm::dvec3(0.7, 0.3, 0.6) * static_cast<double>(s * s);
  RefinementResult r = RefineTree(in, p, 1);
  EXPECT_NE(r.Error.find("do not fit the points' size"), std::string::npos) << r.Error;
  EXPECT_TRUE(r.Triangles.empty());

  in = TwoFaces();
  for (auto& q : in.Points)
  {
    q *= s;
  }
  for (auto& a : in.FaceArea)
  {
    a *= s * s;
  }
  for (auto* v : { &in.BoneStart, &in.BoneEnd })
  {
    for (auto& q : *v)
    {
      q *= s;
    }
  }
  in.BoneArcLength[0] *= s;
  in.BoneBranchLength[0] *= s;
  in.BoneBranchRootWidth[0] *= s;
  p.CameraPosition = glm::dvec3(0.7, 0.3, 0.6) * static_cast<double>(s);
  r = RefineTree(in, p, 1);
  EXPECT_TRUE(r.Error.empty()) << r.Error;
  EXPECT_GT(r.Triangles.size(), 2u);
}

TEST(TreeRefinement, MipLevelsHalveDownToOneTexelAndSampleLikeTextureLod)
{
  refine::DisplacementMap map;
  map.Width = 8;
  map.Height = 2;
  for (int k = 0; k < map.Width * map.Height; ++k)
  {
    map.Values.push_back(static_cast<float>((k * 5) % 7) / 6.0f);
  }
  refine::BuildMipLevels(map);
  // 8 x 2 -> 4 x 1 -> 2 x 1 -> 1 x 1, as GL sizes a mipmap chain
  ASSERT_EQ(map.Mips.size(), 3u);
  EXPECT_EQ(map.Mips[0].Width, 4);
  EXPECT_EQ(map.Mips[0].Height, 1);
  EXPECT_EQ(map.Mips[1].Width, 2);
  EXPECT_EQ(map.Mips[2].Width, 1);
  EXPECT_EQ(map.Mips[2].Height, 1);
  // each texel the mean of its 2 x 2 block, so every level keeps the map's mean
  EXPECT_FLOAT_EQ(map.Mips[0].Values[1],
    0.25f * (map.Values[2] + map.Values[3] + map.Values[10] + map.Values[11]));
  float mean = 0.0f;
  for (const float v : map.Values)
  {
    mean += v / static_cast<float>(map.Values.size());
  }
  EXPECT_NEAR(map.Mips[2].Values[0], mean, 1e-6);

  const glm::vec2 uv(0.3f, 0.7f);
  EXPECT_EQ(map.SampleLod(uv, 0.0f), map.Sample(uv));
  EXPECT_EQ(map.SampleLod(uv, -2.0f), map.Sample(uv));
  EXPECT_EQ(map.SampleLod(uv, 2.0f), map.Mips[1].Sample(uv));
  EXPECT_FLOAT_EQ(
    map.SampleLod(uv, 1.25f), 0.75f * map.Mips[0].Sample(uv) + 0.25f * map.Mips[1].Sample(uv));
  // past the last level: the 1 x 1 mean, wherever it is read
  EXPECT_NEAR(map.SampleLod(glm::vec2(0.9f, 0.1f), 10.0f), mean, 1e-6);
}

TEST(TreeRefinement, TheBandLimitFollowsTheLevelOfTheFaces)
{
  refine::Uniforms u;
  u.DisplacementBandLimit = 1.0f;
  // a 256-texel map: a ring side is 64 texels; at level 64 one texel a segment (lod 1 with
  // the default octave), at level 8 eight (lod 4); never below level 0
  EXPECT_FLOAT_EQ(refine::DisplacementLod(64.0f, 256.0f, u), 1.0f);
  EXPECT_FLOAT_EQ(refine::DisplacementLod(8.0f, 256.0f, u), 4.0f);
  EXPECT_FLOAT_EQ(refine::DisplacementLod(64.0f, 64.0f, u), 0.0f);
  u.DisplacementBandLimit = -16.0f; // off: full resolution
  EXPECT_FLOAT_EQ(refine::DisplacementLod(1.0f, 256.0f, u), 0.0f);
}
