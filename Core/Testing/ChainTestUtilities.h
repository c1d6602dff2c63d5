// SPDX-License-Identifier: BSD-3-Clause
// Helpers shared by the Core tests that run the whole chain.
#ifndef treeremodel_ChainTestUtilities_h
#define treeremodel_ChainTestUtilities_h

#include "BranchWrapper.h"
#include "Skeleton.h"
#include "SkinWeights.h"
#include "TreeGenerator.h"
#include "TreeRefinement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

namespace treeremodel
{
/// The skeleton's inputs for a generated tree: its ground-truth joints and widths.
inline std::vector<SkeletonBranchInput> SkeletonInputsOf(const GeneratedTree& tree)
{
  std::vector<SkeletonBranchInput> in;
  for (const GroundTruthBranch& g : tree.Branches)
  {
    SkeletonBranchInput b;
    b.Name = g.Name;
    b.Level = g.Level;
    b.Joints = g.Joints;
    b.Widths = g.Widths;
    b.Normal = g.Tangents.empty() ? glm::dvec3(0, 1, 0) : g.Tangents.front();
    in.push_back(b);
  }
  return in;
}

/// The skeleton of a generated tree, from its ground-truth joints and widths.
inline Skeleton SkeletonOf(const GeneratedTree& tree, bool simplify = true)
{
  const std::vector<SkeletonBranchInput> in = SkeletonInputsOf(tree);
  SkeletonOptions so;
  so.Simplify = simplify;
  Skeleton s;
  std::string error;
  EXPECT_TRUE(BuildSkeleton(in, so, s, error)) << error;
  return s;
}

/// vtkSkinWeighter's output as vtkTreeRefinement converts it (the mapper's float tables).
inline RefinementInput RefinementInputOf(const Skeleton& s,
  const WrappedMesh& m,
  const SkinWeights& w)
{
  RefinementInput in;
  for (const glm::dvec3& p : m.Points)
  {
    in.Points.emplace_back(p);
  }
  in.TCoords = m.TextureCoords;
  for (std::size_t f = 0; f < m.Triangles.size(); ++f)
  {
    const auto& t = m.Triangles[f];
    in.Faces.push_back({ { t[0], t[1], t[2] } });
    in.FaceArea.push_back(static_cast<float>(m.TriangleArea[f]));
    in.FaceLevel.push_back(m.TriangleLevel[f]);
  }
  in.FaceBoneOffset = w.FaceOffset;
  in.FaceBoneCount = w.FaceCount;
  in.FaceBones = w.FaceBones;
  for (const auto& e : w.FaceBoneWeights)
  {
    in.FaceBoneWeights.emplace_back(e[0], e[1], e[2]);
  }
  for (const Bone& bone : s.Bones)
  {
    const SkeletonBranch& owner = s.Branches[static_cast<std::size_t>(bone.Branch)];
    in.BoneStart.emplace_back(bone.Start);
    in.BoneEnd.emplace_back(bone.End);
    in.BoneArcLength.emplace_back(bone.ArcStart, bone.ArcEnd);
    in.BoneLevel.push_back(static_cast<float>(owner.Level));
    in.BoneBranchLength.push_back(static_cast<float>(owner.Length));
    in.BoneBranchRootWidth.push_back(
      static_cast<float>(m.BranchRootWidth[static_cast<std::size_t>(bone.Branch)]));
  }
  return in;
}

inline std::uint64_t EdgeKey(std::int64_t a, std::int64_t b)
{
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

/// One connected manifold surface per tree whose only boundary is its trunk base (baseRing:
/// 4 ids per tree). With `triangleTree` (per triangle), each surface is exactly one tree's
/// triangles. Sorted edge keys, not a hash map: 8 bytes per directed edge, so the
/// million-branch mesh fits too.
inline void ExpectClosedManifold(const std::vector<std::array<std::int32_t, 3>>& triangles,
  std::size_t numPoints,
  const std::vector<std::int32_t>& baseRing,
  const std::string& what,
  std::size_t trees = 1,
  const std::vector<int>* triangleTree = nullptr)
{
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * triangles.size());
  std::vector<int> parent(numPoints);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x)
  {
    while (parent[x] != x)
    {
      x = parent[x] = parent[parent[x]];
    }
    return x;
  };
  std::vector<char> used(numPoints, 0);
  std::size_t degenerate = 0;
  for (const auto& t : triangles)
  {
    for (int i = 0; i < 3; ++i)
    {
      ASSERT_TRUE(t[i] >= 0 && static_cast<std::size_t>(t[i]) < numPoints) << what;
    }
    degenerate += t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ? 1 : 0;
    for (int i = 0; i < 3; ++i)
    {
      used[t[i]] = 1;
      directed.push_back(EdgeKey(t[i], t[(i + 1) % 3]));
      parent[find(t[i])] = find(t[(i + 1) % 3]);
    }
  }
  EXPECT_EQ(degenerate, 0u) << what;
  std::sort(directed.begin(), directed.end());
  const std::size_t repeated =
    static_cast<std::size_t>(directed.end() - std::unique(directed.begin(), directed.end()));
  EXPECT_EQ(repeated, 0u) << what << ": an edge used twice in one direction";
  std::size_t boundary = 0, badBoundary = 0;
  for (const std::uint64_t e : directed)
  {
    const auto a = static_cast<std::int64_t>(e >> 32);
    const auto b = static_cast<std::int64_t>(e & 0xffffffffu);
    if (!std::binary_search(directed.begin(), directed.end(), EdgeKey(b, a)))
    {
      ++boundary;
      bool base = false;
      for (std::size_t i = 0; i < baseRing.size(); ++i)
      {
        const std::size_t next = i - i % 4 + (i + 1) % 4; // within this tree's ring
        base |= baseRing[i] == a && next < baseRing.size() && baseRing[next] == b;
      }
      badBoundary += base ? 0 : 1;
    }
  }
  EXPECT_EQ(baseRing.size(), 4 * trees) << what;
  EXPECT_EQ(boundary, 4 * trees) << what;
  EXPECT_EQ(badBoundary, 0u) << what;
  std::size_t components = 0, unused = 0;
  for (std::size_t v = 0; v < numPoints; ++v)
  {
    unused += used[v] ? 0 : 1;
    components += find(static_cast<int>(v)) == static_cast<int>(v) ? 1 : 0;
  }
  EXPECT_EQ(unused, 0u) << what;
  EXPECT_EQ(components, trees) << what;
  if (triangleTree && triangleTree->size() == triangles.size())
  {
    // Each surface holds one tree, each tree one surface.
    std::vector<int> treeOfComponent(numPoints, -1), componentOfTree(trees, -1);
    std::size_t mixed = 0;
    for (std::size_t f = 0; f < triangles.size(); ++f)
    {
      const int c = find(triangles[f][0]);
      const int t = (*triangleTree)[f];
      ASSERT_TRUE(t >= 0 && static_cast<std::size_t>(t) < trees) << what;
      mixed += (treeOfComponent[c] >= 0 && treeOfComponent[c] != t) ||
          (componentOfTree[t] >= 0 && componentOfTree[t] != c)
        ? 1
        : 0;
      treeOfComponent[c] = t;
      componentOfTree[t] = c;
    }
    EXPECT_EQ(mixed, 0u) << what << ": a surface mixes trees, or a tree has two surfaces";
  }
}

} // namespace treeremodel

#endif
