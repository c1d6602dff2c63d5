// SPDX-License-Identifier: BSD-3-Clause
#include "BranchWrapper.h"
#include "ChainTestUtilities.h"
#include "Skeleton.h"
#include "SkinWeights.h"
#include "TreeGenerator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using glm::dvec3;
using namespace treeremodel;

namespace
{

/// Construction influences from per-vertex lists (at most MaxPointInfluences each).
void SetInfluences(WrappedMesh& m, const std::vector<std::vector<BoneInfluence>>& lists)
{
  m.PointInfluenceBones.assign(lists.size(), {});
  m.PointInfluenceWeights.assign(lists.size(), {});
  for (std::size_t v = 0; v < lists.size(); ++v)
  {
    m.PointInfluenceBones[v].fill(-1);
    m.PointInfluenceWeights[v].fill(0.f);
    for (std::size_t k = 0; k < lists[v].size() && k < MaxPointInfluences; ++k)
    {
      m.PointInfluenceBones[v][k] = lists[v][k].Bone;
      m.PointInfluenceWeights[v][k] = static_cast<float>(lists[v][k].Weight);
    }
  }
}

/// Vertex weights normalised and owned by the right branches; face lists consistent.
void CheckWeights(const Skeleton& s,
  const WrappedMesh& m,
  const SkinWeights& w,
  const std::string& what)
{
  ASSERT_EQ(w.BoneIds.size(), m.Points.size()) << what;
  ASSERT_EQ(w.BoneWeights.size(), m.Points.size()) << what;
  for (std::size_t v = 0; v < m.Points.size(); ++v)
  {
    double sum = 0.0;
    const int own = m.PointBranch[v];
    for (int k = 0; k < 4; ++k)
    {
      const int bone = w.BoneIds[v][k];
      if (bone < 0)
      {
        EXPECT_EQ(w.BoneWeights[v][k], 0.f) << what;
        continue;
      }
      ASSERT_LT(bone, static_cast<int>(s.Bones.size())) << what;
      EXPECT_GT(w.BoneWeights[v][k], 0.f) << what;
      sum += w.BoneWeights[v][k];
      // Own branch, or a child attached at this (knuckle) vertex; a vertex shared by
      // two children on adjacent knuckle sides carries both: siblings, same parent.
      const int bb = s.Bones[bone].Branch;
      const bool ok =
        bb == own || (s.Branches[bb].Parent == own && bone == s.Branches[bb].FirstBone);
      EXPECT_TRUE(ok) << what << ": vertex " << v << " of branch " << own << " has bone " << bone
                      << " of branch " << bb;
      for (int k2 = 0; k2 < k; ++k2)
      {
        EXPECT_NE(w.BoneIds[v][k2], bone) << what << ": duplicate bone";
      }
    }
    EXPECT_NEAR(sum, 1.0, 1e-6) << what << ": vertex " << v;
  }

  const std::size_t nf = m.Triangles.size();
  ASSERT_EQ(w.FaceOffset.size(), nf) << what;
  ASSERT_EQ(w.FaceCount.size(), nf) << what;
  ASSERT_EQ(w.FaceBones.size(), w.FaceBoneWeights.size()) << what;
  std::size_t expectOffset = 0;
  for (std::size_t f = 0; f < nf; ++f)
  {
    ASSERT_EQ(static_cast<std::size_t>(w.FaceOffset[f]), expectOffset) << what;
    expectOffset += w.FaceCount[f];
    const auto& t = m.Triangles[f];
    const int begin = w.FaceOffset[f], end = begin + w.FaceCount[f];
    for (int e = begin; e < end; ++e)
    {
      const int bone = w.FaceBones[e];
      for (int e2 = begin; e2 < e; ++e2)
      {
        EXPECT_NE(w.FaceBones[e2], bone) << what;
      }
      bool somewhere = false;
      for (int c = 0; c < 3; ++c)
      {
        float expect = 0.f;
        for (int k = 0; k < 4; ++k)
        {
          if (w.BoneIds[t[c]][k] == bone)
          {
            expect = w.BoneWeights[t[c]][k];
          }
        }
        EXPECT_EQ(w.FaceBoneWeights[e][c], expect) << what;
        somewhere |= expect > 0.f;
      }
      EXPECT_TRUE(somewhere) << what;
    }
    // every bone of every corner is listed
    for (int c = 0; c < 3; ++c)
    {
      for (int k = 0; k < 4; ++k)
      {
        const int bone = w.BoneIds[t[c]][k];
        if (bone < 0)
        {
          continue;
        }
        bool found = false;
        for (int e = begin; e < end; ++e)
        {
          found |= w.FaceBones[e] == bone;
        }
        EXPECT_TRUE(found) << what;
      }
    }
  }
  EXPECT_EQ(expectOffset, w.FaceBones.size()) << what;
}

} // namespace

TEST(SkinWeights, SumsDuplicatesTruncatesAndNormalises)
{
  WrappedMesh m;
  m.Points = { dvec3(0), dvec3(1, 0, 0), dvec3(0, 1, 0) };
  m.Triangles = { { 0, 1, 2 } };
  SetInfluences(m,
    {
      { { 3, 0.5 }, { 4, 0.5 }, { 3, 1.0 } }, // 3 summed to 1.5
      { { 2, 0.2 }, { 3, 0.3 }, { 4, 0.4 }, { 5, 0.5 } },
      { { 7, 1.0 } },
    });
  const SkinWeights w = ComputeSkinWeights(m);
  EXPECT_EQ(w.BoneIds[0][0], 3);
  EXPECT_FLOAT_EQ(w.BoneWeights[0][0], 0.75f);
  EXPECT_EQ(w.BoneIds[0][1], 4);
  EXPECT_FLOAT_EQ(w.BoneWeights[0][1], 0.25f);
  EXPECT_EQ(w.BoneIds[0][2], -1);
  EXPECT_EQ(w.TruncatedVertices, 0u);
  EXPECT_EQ(w.BoneIds[1][0], 5);
  EXPECT_EQ(w.BoneIds[1][3], 2);
  EXPECT_FLOAT_EQ(w.BoneWeights[1][0], 0.5f / 1.4f);
  ASSERT_EQ(w.FaceCount[0], 5); // 3 4 | 5 4 3 2 | 7, without repeats: 3 4 5 2 7
  for (int e = 0; e < w.FaceCount[0]; ++e)
  {
    if (w.FaceBones[e] == 7)
    {
      EXPECT_EQ(w.FaceBoneWeights[e][0], 0.f);
      EXPECT_EQ(w.FaceBoneWeights[e][1], 0.f);
      EXPECT_EQ(w.FaceBoneWeights[e][2], 1.f);
    }
  }

  // Wider influence arrays (a file with more slots than the wrapper's four): five bones, the
  // weakest dropped and counted.
  const std::int32_t bones[8] = { 1, 2, 3, 4, 5, -1, -1, -1 };
  const float weights[8] = { 0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.f, 0.f, 0.f };
  std::int32_t ids[4];
  float kept[4];
  EXPECT_EQ(ComputeVertexWeights(1, 8, bones, weights, ids, kept), 1u);
  EXPECT_EQ(ids[0], 5);
  EXPECT_EQ(ids[3], 2); // the smallest (bone 1) dropped
  EXPECT_FLOAT_EQ(kept[0], 0.5f / 1.4f);
}

TEST(SkinWeights, GeneratedTrees)
{
  std::size_t faces = 0, bones = 0, entries = 0, silent = 0, allBones = 0;
  for (std::uint32_t seed = 1; seed <= 12; ++seed)
  {
    TreeGeneratorOptions o;
    o.Seed = seed;
    o.Levels = 2 + seed % 3;
    o.ChildrenPerBranch = { 4, 3, 2, 2 };
    o.SectionsPerBranch = 5;
    o.Whorls = seed % 3 == 0;
    o.ZeroWidthFraction = seed % 4 == 0 ? 0.3 : 0.0;
    o.SingleSquareTwigs = seed % 2 == 0;
    for (bool simplify : { true, false })
    {
      const Skeleton s = SkeletonOf(GenerateTree(o), simplify);
      WrappedMesh m;
      std::string error;
      ASSERT_TRUE(WrapSkeleton(s, BranchWrapperOptions(), m, error)) << error;
      const SkinWeights w = ComputeSkinWeights(m);
      const std::string what = "seed " + std::to_string(seed) + (simplify ? " simplified" : "");
      CheckWeights(s, m, w, what);
      EXPECT_EQ(w.TruncatedVertices, 0u) << what;
      // every branch and every bone drives some triangles (a bone whose joints lie inside
      // the parent, or whose rings were dropped, weights the ring that replaced them)
      std::vector<int> perBone(s.Bones.size(), 0), perBranch(s.Branches.size(), 0);
      for (int b : w.FaceBones)
      {
        ++perBone[b];
        ++perBranch[s.Bones[b].Branch];
      }
      for (std::size_t b = 0; b < perBranch.size(); ++b)
      {
        EXPECT_GT(perBranch[b], 0) << what << " branch " << b;
      }
      const auto none = std::count(perBone.begin(), perBone.end(), 0);
      EXPECT_EQ(none, 0) << what << ": bones driving no vertex";
      silent += none;
      allBones += s.Bones.size();
      if (simplify)
      {
        faces += m.Triangles.size();
        bones += s.Bones.size();
        entries += w.FaceBones.size();
      }
    }
  }
  std::printf("[ skin ] simplified trees: %.2f triangles/bone, %.2f bones/face; %zu of %zu bones "
              "drive no vertex\n",
    double(faces) / double(bones),
    double(entries) / double(faces),
    silent,
    allBones);
  EXPECT_LE(double(faces) / double(bones), 12.0);
}
