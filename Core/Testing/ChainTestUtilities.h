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

#include <string>
#include <vector>

namespace treeremodel
{
/// The skeleton of a generated tree, from its ground-truth joints and widths.
inline Skeleton SkeletonOf(const GeneratedTree& tree, bool simplify = true)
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

/// Skeleton onwards (the million-branch test starts here).
} // namespace treeremodel

#endif
