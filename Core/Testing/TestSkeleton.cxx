// SPDX-License-Identifier: BSD-3-Clause
#include "Skeleton.h"
#include "TreeGenerator.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

using glm::dvec3;
using namespace treeremodel;

namespace
{

// A straight branch from a to b with `joints` sections, widths linear from w0 to w1.
SkeletonBranchInput
Line(const std::string& name, int level, dvec3 a, dvec3 b, int joints, double w0, double w1)
{
  SkeletonBranchInput in;
  in.Name = name;
  in.Level = level;
  for (int i = 0; i < joints; ++i)
  {
    const double t = joints > 1 ? double(i) / (joints - 1) : 0.0;
    in.Joints.push_back(a + t * (b - a));
    in.Widths.push_back(w0 + t * (w1 - w0));
  }
  return in;
}

SkeletonBranchInput Reversed(SkeletonBranchInput in)
{
  std::reverse(in.Joints.begin(), in.Joints.end());
  std::reverse(in.Widths.begin(), in.Widths.end());
  return in;
}

// Trunk along +Y from the origin, 11 joints, widths 1 -> 0.2.
SkeletonBranchInput Trunk()
{
  return Line("Trunk1", 0, dvec3(0.0), dvec3(0, 10, 0), 11, 1.0, 0.2);
}

// A level-1 branch leaving the trunk at height y towards direction d (root offset 0.2).
SkeletonBranchInput Limb(const std::string& name, double y, dvec3 d, int joints = 5)
{
  const dvec3 root = dvec3(0, y, 0) + 0.2 * d;
  return Line(name, 1, root, root + 3.0 * d, joints, 0.4, 0.1);
}

int IndexOf(const Skeleton& s, const std::string& name)
{
  for (std::size_t i = 0; i < s.Branches.size(); ++i)
  {
    if (s.Branches[i].Name == name)
    {
      return static_cast<int>(i);
    }
  }
  return -1;
}

const SkeletonBranch& ByName(const Skeleton& s, const std::string& name)
{
  const int i = IndexOf(s, name);
  EXPECT_GE(i, 0) << name;
  return s.Branches.at(std::max(0, i));
}

bool Near(const dvec3& a, const dvec3& b, double tol = 1e-9)
{
  return glm::distance(a, b) <= tol;
}

bool Contains(const std::vector<std::string>& v, const std::string& a, const std::string& b = "")
{
  for (const std::string& s : v)
  {
    if (s.find(a) != std::string::npos && s.find(b) != std::string::npos)
    {
      return true;
    }
  }
  return false;
}

// Structural invariants every skeleton must satisfy.
void CheckInvariants(const Skeleton& s)
{
  ASSERT_FALSE(s.Branches.empty());
  EXPECT_EQ(s.Branches[0].Level, 0);
  EXPECT_EQ(s.Branches[0].Parent, -1);
  // Depth-first order, tree after tree: a preorder walk over Children from each trunk in
  // turn visits 0, 1, 2, ...
  std::vector<int> stack, walk;
  int trees = 0;
  for (std::size_t root = 0; root < s.Branches.size(); ++root)
  {
    if (s.Branches[root].Parent >= 0)
    {
      continue;
    }
    EXPECT_EQ(s.Branches[root].Tree, trees++);
    stack.push_back(static_cast<int>(root));
    while (!stack.empty())
    {
      const int b = stack.back();
      stack.pop_back();
      walk.push_back(b);
      const auto& c = s.Branches[b].Children;
      stack.insert(stack.end(), c.rbegin(), c.rend());
    }
  }
  EXPECT_EQ(trees, s.NumTrees);
  ASSERT_EQ(walk.size(), s.Branches.size());
  for (std::size_t i = 0; i < walk.size(); ++i)
  {
    ASSERT_EQ(walk[i], static_cast<int>(i));
  }
  int nextBone = 0;
  for (std::size_t i = 0; i < s.Branches.size(); ++i)
  {
    const SkeletonBranch& b = s.Branches[i];
    SCOPED_TRACE(b.Name);
    ASSERT_FALSE(b.Joints.empty());
    ASSERT_EQ(b.Joints.size(), b.Widths.size());
    ASSERT_EQ(b.Joints.size(), b.JointInput.size());
    EXPECT_EQ(b.FirstBone, nextBone);
    EXPECT_EQ(b.NumBones, std::max<int>(1, static_cast<int>(b.Joints.size()) - 1));
    nextBone += b.NumBones;
    EXPECT_EQ(b.Parent < 0, b.Level == 0); // trunks, and only trunks, start trees
    if (b.Parent >= 0)
    {
      ASSERT_LT(b.Parent, static_cast<int>(i));
      EXPECT_EQ(b.Tree, s.Branches[b.Parent].Tree);
      const SkeletonBranch& p = s.Branches[b.Parent];
      EXPECT_LT(p.Level, b.Level);
      EXPECT_NE(
        std::find(p.Children.begin(), p.Children.end(), static_cast<int>(i)), p.Children.end());
      ASSERT_GE(b.AttachBone, p.FirstBone);
      ASSERT_LT(b.AttachBone, p.FirstBone + p.NumBones);
      const Bone& ab = s.Bones[b.AttachBone];
      EXPECT_TRUE(Near(ab.Start + b.AttachParameter * (ab.End - ab.Start), b.AttachPoint, 1e-7));
      const double pw = ab.StartWidth + b.AttachParameter * (ab.EndWidth - ab.StartWidth);
      EXPECT_NEAR(pw, b.RootWidth, 1e-9);
    }
    for (std::size_t k = 1; k < b.Children.size(); ++k)
    {
      const SkeletonBranch& c0 = s.Branches[b.Children[k - 1]];
      const SkeletonBranch& c1 = s.Branches[b.Children[k]];
      const Bone& b0 = s.Bones[c0.AttachBone];
      const Bone& b1 = s.Bones[c1.AttachBone];
      EXPECT_LE(b0.ArcStart + c0.AttachParameter * b0.Length,
        b1.ArcStart + c1.AttachParameter * b1.Length + 1e-9);
    }
    double length = 0.0;
    for (int k = 0; k < b.NumBones; ++k)
    {
      const Bone& bone = s.Bones[b.FirstBone + k];
      EXPECT_EQ(bone.Branch, static_cast<int>(i));
      EXPECT_EQ(bone.Level, b.Level);
      const std::size_t j1 = std::min<std::size_t>(k + 1, b.Joints.size() - 1);
      EXPECT_EQ(bone.Start, b.Joints[k]);
      EXPECT_EQ(bone.End, b.Joints[j1]);
      EXPECT_EQ(bone.StartWidth, b.Widths[k]);
      EXPECT_EQ(bone.EndWidth, b.Widths[j1]);
      EXPECT_NEAR(bone.Length, glm::distance(bone.Start, bone.End), 1e-12);
      EXPECT_NEAR(bone.ArcStart, length, 1e-9);
      length += bone.Length;
      EXPECT_NEAR(bone.ArcEnd, length, 1e-9);
      const int expectParent = k > 0 ? b.FirstBone + k - 1 : (b.Parent >= 0 ? b.AttachBone : -1);
      EXPECT_EQ(bone.ParentBone, expectParent);
    }
    EXPECT_NEAR(b.Length, length, 1e-9);
    EXPECT_EQ(b.MinWidth, *std::min_element(b.Widths.begin(), b.Widths.end()));
    EXPECT_EQ(b.MaxWidth, *std::max_element(b.Widths.begin(), b.Widths.end()));
  }
  EXPECT_EQ(nextBone, static_cast<int>(s.Bones.size()));
}

Skeleton Build(const std::vector<SkeletonBranchInput>& in, SkeletonOptions opt = {})
{
  Skeleton s;
  std::string error;
  EXPECT_TRUE(BuildSkeleton(in, opt, s, error)) << error;
  if (!s.Branches.empty())
  {
    CheckInvariants(s);
  }
  return s;
}

std::string BuildError(const std::vector<SkeletonBranchInput>& in, SkeletonOptions opt = {})
{
  Skeleton s;
  std::string error;
  EXPECT_FALSE(BuildSkeleton(in, opt, s, error));
  EXPECT_TRUE(s.Branches.empty());
  return error;
}

} // namespace

TEST(Skeleton, SimpleTreeUnsimplified)
{
  // Input order deliberately not depth-first; limbs listed top to bottom.
  std::vector<SkeletonBranchInput> in{ Limb("Branch3", 8.0, dvec3(1, 0, 0)),
    Trunk(),
    Limb("Branch1", 2.0, dvec3(0, 0, 1)),
    Limb("Branch2", 5.0, dvec3(-1, 0, 0)) };
  SkeletonOptions opt;
  opt.Simplify = false;
  const Skeleton s = Build(in, opt);
  ASSERT_EQ(s.Branches.size(), 4u);
  EXPECT_TRUE(s.Warnings.empty());
  EXPECT_EQ(s.NumLevels, 2);
  EXPECT_EQ(s.Branches[0].Name, "Trunk1");
  EXPECT_EQ(s.Branches[0].InputIndex, 1);
  EXPECT_EQ(s.Branches[1].Name, "Branch1");
  EXPECT_EQ(s.Branches[2].Name, "Branch2");
  EXPECT_EQ(s.Branches[3].Name, "Branch3");
  EXPECT_EQ(s.Branches[3].InputIndex, 0);
  EXPECT_EQ(s.Branches[0].Children, (std::vector<int>{ 1, 2, 3 }));
  EXPECT_EQ(s.Branches[0].Joints.size(), 11u);
  EXPECT_EQ(s.Branches[0].NumBones, 10);
  EXPECT_EQ(s.Bones.size(), 10u + 3 * 4u);
  EXPECT_DOUBLE_EQ(s.Branches[0].RootWidth, 1.0);
  EXPECT_DOUBLE_EQ(s.Branches[0].Length, 10.0);
  const SkeletonBranch& b2 = s.Branches[2];
  EXPECT_TRUE(Near(b2.AttachPoint, dvec3(0, 5, 0)));
  // y=5 is joint 5 of the trunk: the end of bone 4 (ties go to the lower bone).
  EXPECT_EQ(b2.AttachBone, 4);
  EXPECT_NEAR(b2.AttachParameter, 1.0, 1e-12);
  EXPECT_NEAR(b2.RootWidth, 0.6, 1e-12);
  EXPECT_NEAR(b2.RootDistance, 0.2, 1e-12);
  EXPECT_FALSE(b2.Reversed);
  EXPECT_NEAR(b2.Length, 3.0, 1e-12);
  EXPECT_EQ(s.Bones[b2.FirstBone].ParentBone, 4);
  EXPECT_EQ(s.Bones[0].ParentBone, -1);
  EXPECT_NEAR(s.Branches[1].AttachParameter, 1.0, 1e-12);
  EXPECT_EQ(s.Branches[1].AttachBone, 1);
}

TEST(Skeleton, SimplifyRedefinesParentsByChildAttachPoints)
{
  // Limb roots between trunk joints (y = 2.5, 5.25, 8) and a trunk overshoot above 8.
  std::vector<SkeletonBranchInput> in{ Trunk(),
    Limb("Branch1", 2.5, dvec3(0, 0, 1)),
    Limb("Branch2", 5.25, dvec3(-1, 0, 0)),
    Limb("Branch3", 8.0, dvec3(1, 0, 0)) };
  // A twig on Branch2 so Branch2 is simplified too, another limb without children keeps all.
  const dvec3 twigRoot = dvec3(-1.2, 5.25, 0) + dvec3(0, 0.05, 0);
  in.push_back(Line("Twig1", 2, twigRoot, twigRoot + dvec3(0, 1, 0), 4, 0.1, 0.05));
  const Skeleton s = Build(in);
  ASSERT_EQ(s.Branches.size(), 5u);
  const SkeletonBranch& t = s.Branches[0];
  ASSERT_EQ(t.Joints.size(), 4u);
  EXPECT_TRUE(Near(t.Joints[0], dvec3(0, 0, 0)));
  EXPECT_TRUE(Near(t.Joints[1], dvec3(0, 2.5, 0)));
  EXPECT_TRUE(Near(t.Joints[2], dvec3(0, 5.25, 0)));
  EXPECT_TRUE(Near(t.Joints[3], dvec3(0, 8, 0)));
  EXPECT_NEAR(t.Widths[1], 1.0 - 0.08 * 2.5, 1e-12);
  EXPECT_NEAR(t.Widths[2], 1.0 - 0.08 * 5.25, 1e-12);
  EXPECT_EQ(t.JointInput, (std::vector<int>{ 0, -1, -1, 8 }));
  EXPECT_NEAR(t.Length, 8.0, 1e-12);
  EXPECT_EQ(t.NumBones, 3);
  // Each child attaches at the end of the bone that ends at its attach joint.
  for (int k = 0; k < 3; ++k)
  {
    const SkeletonBranch& c = s.Branches[t.Children[k]];
    EXPECT_EQ(c.AttachBone, k);
    EXPECT_EQ(c.AttachParameter, 1.0);
    EXPECT_TRUE(Near(s.Bones[c.AttachBone].End, c.AttachPoint));
  }
  const SkeletonBranch& b2 = ByName(s, "Branch2");
  ASSERT_EQ(b2.Joints.size(), 2u);
  EXPECT_TRUE(Near(b2.Joints[1], dvec3(-1.2, 5.25, 0)));
  EXPECT_NEAR(b2.Length, 1.0, 1e-12);
  const SkeletonBranch& twig = ByName(s, "Twig1");
  EXPECT_EQ(twig.Joints.size(), 4u);
  EXPECT_EQ(twig.Parent, IndexOf(s, "Branch2"));
  EXPECT_EQ(twig.AttachBone, b2.FirstBone);
  EXPECT_EQ(ByName(s, "Branch1").Joints.size(), 5u);
  EXPECT_EQ(ByName(s, "Branch3").Joints.size(), 5u);
}

TEST(Skeleton, Whorls)
{
  std::vector<SkeletonBranchInput> in{ Trunk() };
  const double pi = std::acos(-1.0);
  for (int w = 0; w < 2; ++w)
  {
    for (int k = 0; k < 3; ++k)
    {
      const double a = 2 * pi * k / 3 + w;
      in.push_back(Limb("Branch" + std::to_string(3 * w + k + 1),
        3.3 + 4 * w,
        dvec3(std::cos(a), 0.0, std::sin(a))));
    }
  }
  for (bool simplify : { false, true })
  {
    SCOPED_TRACE(simplify);
    SkeletonOptions opt;
    opt.Simplify = simplify;
    const Skeleton s = Build(in, opt);
    ASSERT_EQ(s.Branches.size(), 7u);
    const SkeletonBranch& t = s.Branches[0];
    ASSERT_EQ(t.Children.size(), 6u);
    for (int k = 0; k < 6; ++k)
    {
      // Equal attach positions keep input order.
      EXPECT_EQ(s.Branches[t.Children[k]].Name, "Branch" + std::to_string(k + 1));
      EXPECT_TRUE(Near(s.Branches[t.Children[k]].AttachPoint, dvec3(0, k < 3 ? 3.3 : 7.3, 0)));
    }
    if (simplify)
    {
      // One joint per whorl, shared by its three children.
      ASSERT_EQ(t.Joints.size(), 3u);
      EXPECT_TRUE(Near(t.Joints[1], dvec3(0, 3.3, 0)));
      EXPECT_TRUE(Near(t.Joints[2], dvec3(0, 7.3, 0)));
      for (int k = 0; k < 6; ++k)
      {
        const SkeletonBranch& c = s.Branches[t.Children[k]];
        EXPECT_EQ(c.AttachBone, k < 3 ? 0 : 1);
        EXPECT_EQ(c.AttachParameter, 1.0);
      }
    }
  }
}

TEST(Skeleton, NearWhorlMergesIntoOneJoint)
{
  // Three children whose attach points differ by 0.01 (parent width 0.6 there).
  std::vector<SkeletonBranchInput> in{ Trunk(),
    Limb("Branch1", 5.0, dvec3(1, 0, 0)),
    Limb("Branch2", 5.01, dvec3(-1, 0, 0)),
    Limb("Branch3", 5.02, dvec3(0, 0, 1)),
    Limb("Branch4", 7.0, dvec3(0, 0, 1)) };
  const Skeleton merged = Build(in);
  ASSERT_EQ(merged.Branches[0].Joints.size(), 3u);
  for (int k = 1; k <= 3; ++k)
  {
    const SkeletonBranch& c = ByName(merged, "Branch" + std::to_string(k));
    EXPECT_TRUE(Near(c.AttachPoint, dvec3(0, 5, 0)));
    EXPECT_EQ(c.AttachBone, 0);
    EXPECT_NEAR(c.RootWidth, 0.6, 1e-12);
  }
  SkeletonOptions exact;
  exact.AttachMergeFactor = 0.0;
  const Skeleton s = Build(in, exact);
  EXPECT_EQ(s.Branches[0].Joints.size(), 5u);
  EXPECT_TRUE(Near(ByName(s, "Branch3").AttachPoint, dvec3(0, 5.02, 0)));
}

TEST(Skeleton, ChildPastTipOrBeforeRootClampsToTheEnd)
{
  std::vector<SkeletonBranchInput> in{ Trunk(), Limb("Branch1", 5.0, dvec3(1, 0, 0)) };
  in.push_back(Line("Branch2", 1, dvec3(0.1, 10.5, 0), dvec3(0.1, 13, 0), 4, 0.3, 0.1));
  in.push_back(Line("Branch3", 1, dvec3(0.2, -0.5, 0), dvec3(3, -1, 0), 4, 0.3, 0.1));
  for (bool simplify : { false, true })
  {
    SCOPED_TRACE(simplify);
    SkeletonOptions opt;
    opt.Simplify = simplify;
    const Skeleton s = Build(in, opt);
    EXPECT_TRUE(s.Warnings.empty());
    const SkeletonBranch& t = s.Branches[0];
    ASSERT_EQ(t.Children.size(), 3u);
    const SkeletonBranch& below = s.Branches[t.Children[0]];
    const SkeletonBranch& above = s.Branches[t.Children[2]];
    EXPECT_EQ(below.Name, "Branch3");
    EXPECT_EQ(above.Name, "Branch2");
    EXPECT_TRUE(Near(below.AttachPoint, dvec3(0, 0, 0)));
    EXPECT_TRUE(Near(above.AttachPoint, dvec3(0, 10, 0)));
    EXPECT_EQ(below.AttachBone, 0);
    EXPECT_EQ(below.AttachParameter, 0.0);
    EXPECT_DOUBLE_EQ(below.RootWidth, 1.0);
    EXPECT_EQ(above.AttachBone, t.NumBones - 1);
    EXPECT_EQ(above.AttachParameter, 1.0);
    EXPECT_NEAR(above.RootWidth, 0.2, 1e-12);
    if (simplify)
    {
      // Root (shared by Branch3), y=5, tip.
      ASSERT_EQ(t.Joints.size(), 3u);
      EXPECT_TRUE(Near(t.Joints.back(), dvec3(0, 10, 0)));
    }
  }
}

TEST(Skeleton, SingleJointBranches)
{
  std::vector<SkeletonBranchInput> in{
    Trunk(), Limb("Branch1", 2.0, dvec3(1, 0, 0)), Limb("Branch2", 6.0, dvec3(-1, 0, 0))
  };
  // A one-section limb, parent of two twigs; and a one-section twig on Branch1.
  in.push_back(Line("Branch3", 1, dvec3(0, 4, 0.2), dvec3(0), 1, 0.3, 0.3));
  in.back().Normal = dvec3(0, 0, 1);
  in.push_back(Line("Twig1", 2, dvec3(0, 4, 0.25), dvec3(0, 4, 2), 3, 0.1, 0.05));
  in.push_back(Line("Twig2", 2, dvec3(0, 4.05, 0.2), dvec3(0, 6, 0.2), 3, 0.1, 0.05));
  in.push_back(Line("Twig3", 2, dvec3(2.2, 2.05, 0), dvec3(0), 1, 0.05, 0.05));
  for (bool simplify : { false, true })
  {
    SCOPED_TRACE(simplify);
    SkeletonOptions opt;
    opt.Simplify = simplify;
    const Skeleton s = Build(in, opt);
    EXPECT_TRUE(s.Warnings.empty());
    const SkeletonBranch& b3 = ByName(s, "Branch3");
    EXPECT_EQ(b3.Parent, 0);
    EXPECT_TRUE(Near(b3.AttachPoint, dvec3(0, 4, 0)));
    EXPECT_EQ(b3.Normal, dvec3(0, 0, 1));
    ASSERT_EQ(b3.Joints.size(), 1u);
    ASSERT_EQ(b3.NumBones, 1);
    const Bone& bone = s.Bones[b3.FirstBone];
    EXPECT_EQ(bone.Length, 0.0);
    EXPECT_EQ(bone.Start, bone.End);
    ASSERT_EQ(b3.Children.size(), 2u);
    for (int c : b3.Children)
    {
      EXPECT_EQ(s.Branches[c].AttachBone, b3.FirstBone);
      EXPECT_EQ(s.Branches[c].AttachParameter, 0.0);
      EXPECT_TRUE(Near(s.Branches[c].AttachPoint, dvec3(0, 4, 0.2)));
      EXPECT_NEAR(s.Branches[c].RootWidth, 0.3, 1e-12);
      EXPECT_EQ(s.Bones[s.Branches[c].FirstBone].ParentBone, b3.FirstBone);
    }
    const SkeletonBranch& twig3 = ByName(s, "Twig3");
    EXPECT_EQ(twig3.Parent, IndexOf(s, "Branch1"));
    EXPECT_EQ(twig3.Joints.size(), 1u);
    EXPECT_EQ(twig3.NumBones, 1);
    EXPECT_EQ(twig3.Length, 0.0);
    EXPECT_TRUE(Near(twig3.AttachPoint, dvec3(2.2, 2, 0)));
    if (simplify)
    {
      // Branch1 ends at Twig3's attach point.
      const SkeletonBranch& b1 = ByName(s, "Branch1");
      ASSERT_EQ(b1.Joints.size(), 2u);
      EXPECT_TRUE(Near(b1.Joints[1], dvec3(2.2, 2, 0)));
    }
  }
}

TEST(Skeleton, CoincidentJoints)
{
  SkeletonBranchInput t = Trunk();
  // Duplicate joint 3 (narrower copy first) and the tip.
  t.Joints.insert(t.Joints.begin() + 3, t.Joints[3]);
  t.Widths.insert(t.Widths.begin() + 3, 0.1);
  t.Joints.push_back(t.Joints.back());
  t.Widths.push_back(t.Widths.back());
  SkeletonBranchInput twig = Line("Branch1", 1, dvec3(0.2, 5, 0), dvec3(3, 5, 0), 2, 0.2, 0.2);
  twig.Joints.push_back(twig.Joints[1] + dvec3(1e-14, 0, 0));
  twig.Widths.push_back(0.3);
  SkeletonOptions opt;
  opt.Simplify = false;
  const Skeleton s = Build({ t, twig }, opt);
  const SkeletonBranch& tr = s.Branches[0];
  ASSERT_EQ(tr.Joints.size(), 11u);
  EXPECT_NEAR(tr.Widths[3], 1.0 - 0.08 * 3, 1e-12); // the wider copy
  EXPECT_EQ(tr.JointInput[4], 5);
  for (int k = 0; k < tr.NumBones; ++k)
  {
    EXPECT_GT(s.Bones[tr.FirstBone + k].Length, 0.0);
  }
  const SkeletonBranch& b1 = ByName(s, "Branch1");
  ASSERT_EQ(b1.Joints.size(), 2u);
  EXPECT_EQ(b1.Widths[1], 0.3);
  EXPECT_TRUE(Contains(s.Warnings, "coincident", "'Trunk1'"));
  EXPECT_TRUE(Contains(s.Warnings, "3 coincident", "'Branch1'"));
  // A branch made of one point repeated is a one-joint branch.
  SkeletonBranchInput dot = Line("Branch2", 1, dvec3(0.2, 7, 0), dvec3(0.2, 7, 0), 4, 0.1, 0.1);
  const Skeleton s2 = Build({ Trunk(), dot });
  EXPECT_EQ(ByName(s2, "Branch2").Joints.size(), 1u);
}

TEST(Skeleton, ZeroWidths)
{
  // The trunk's top is zero width; a zero-width limb grows from there (on the centre line)
  // and carries a zero-width twig. A whole zero-width limb on a normal trunk section too.
  SkeletonBranchInput t = Trunk();
  for (int k = 8; k < 11; ++k)
  {
    t.Widths[k] = 0.0;
  }
  std::vector<SkeletonBranchInput> in{ t };
  in.push_back(Line("Branch1", 1, dvec3(0, 9, 0), dvec3(2, 10, 0), 3, 0.0, 0.0));
  in.push_back(Line("Branch2", 1, dvec3(0.1, 3, 0), dvec3(2, 3, 0), 3, 0.0, 0.0));
  in.push_back(Limb("Branch3", 5.0, dvec3(0, 0, 1)));
  in.push_back(Line("Twig1", 2, dvec3(1, 9.5, 0), dvec3(1, 11, 0), 3, 0.0, 0.0));
  in.push_back(Line("Twig2", 2, dvec3(1.0, 3.0, 0), dvec3(1, 4, 0), 3, 0.05, 0.0));
  for (bool simplify : { false, true })
  {
    SCOPED_TRACE(simplify);
    SkeletonOptions opt;
    opt.Simplify = simplify;
    const Skeleton s = Build(in, opt);
    EXPECT_TRUE(s.Warnings.empty()) << s.Warnings.front();
    ASSERT_EQ(s.Branches.size(), 6u);
    const SkeletonBranch& b1 = ByName(s, "Branch1");
    EXPECT_EQ(b1.Parent, 0);
    EXPECT_EQ(b1.RootWidth, 0.0);
    EXPECT_EQ(b1.MaxWidth, 0.0);
    EXPECT_EQ(ByName(s, "Twig1").Parent, IndexOf(s, "Branch1"));
    EXPECT_EQ(ByName(s, "Twig1").RootWidth, 0.0);
    EXPECT_EQ(ByName(s, "Twig2").Parent, IndexOf(s, "Branch2"));
    EXPECT_EQ(ByName(s, "Branch2").MinWidth, 0.0);
    EXPECT_GT(ByName(s, "Branch2").RootWidth, 0.0);
    EXPECT_EQ(s.Branches[0].MinWidth, 0.0);
  }
  // A trunk of zero width everywhere keeps its file order.
  SkeletonBranchInput flat = Reversed(Line("Trunk1", 0, dvec3(0), dvec3(0, 4, 0), 5, 0, 0));
  const Skeleton s = Build({ flat, Line("Branch1", 1, dvec3(0, 2, 0), dvec3(1, 2, 0), 2, 0, 0) });
  EXPECT_TRUE(Near(s.Branches[0].Joints[0], dvec3(0, 4, 0)));
  EXPECT_FALSE(s.Branches[0].Reversed);
  EXPECT_EQ(s.Branches[1].Parent, 0);
}

namespace
{
// Trunk with three limbs; one limb (Branch4) far away with two twigs, and a twig far from all
// limbs but close to the trunk.
std::vector<SkeletonBranchInput> OrphanTree()
{
  std::vector<SkeletonBranchInput> in{ Trunk(),
    Limb("Branch1", 2.0, dvec3(1, 0, 0)),
    Limb("Branch2", 5.0, dvec3(-1, 0, 0)),
    Limb("Branch3", 9.0, dvec3(0, 0, 1)) };
  in.push_back(Line("Branch4", 1, dvec3(20, 0, 0), dvec3(20, 4, 0), 4, 0.3, 0.1));
  in.push_back(Line("Twig1", 2, dvec3(20.05, 1, 0), dvec3(21, 1, 0), 3, 0.05, 0.01));
  in.push_back(Line("Twig2", 2, dvec3(20.05, 3, 0), dvec3(21, 3, 0), 3, 0.05, 0.01));
  in.push_back(Line("Twig3", 2, dvec3(0, 7, -0.1), dvec3(0, 7, -1), 3, 0.05, 0.01));
  in.push_back(Line("Twig4", 2, dvec3(1.2, 2.05, 0), dvec3(1.2, 3, 0), 3, 0.05, 0.01));
  in.push_back(Line("Twig5", 2, dvec3(-1.2, 5.05, 0), dvec3(-1.2, 6, 0), 3, 0.05, 0.01));
  return in;
}
} // namespace

TEST(Skeleton, OrphanAttachesToNearestLowerLevel)
{
  const Skeleton s = Build(OrphanTree());
  ASSERT_EQ(s.Branches.size(), 10u);
  EXPECT_TRUE(s.DroppedInputs.empty());
  // Branch4 is 20 from the trunk: an orphan, attached to the trunk anyway (its only lower level).
  const SkeletonBranch& b4 = ByName(s, "Branch4");
  EXPECT_TRUE(b4.Orphan);
  EXPECT_EQ(b4.Parent, 0);
  EXPECT_NEAR(b4.RootDistance, 20.0, 1e-9);
  EXPECT_TRUE(Contains(s.Warnings, "'Branch4'", "20"));
  // Its twigs are fine w.r.t. level 1.
  EXPECT_EQ(ByName(s, "Twig1").Parent, IndexOf(s, "Branch4"));
  EXPECT_FALSE(ByName(s, "Twig1").Orphan);
  // Twig3 is far from every limb but touches the trunk.
  const SkeletonBranch& t3 = ByName(s, "Twig3");
  EXPECT_TRUE(t3.Orphan);
  EXPECT_EQ(t3.Parent, 0);
  EXPECT_TRUE(Near(t3.AttachPoint, dvec3(0, 7, 0)));
  EXPECT_NEAR(t3.RootDistance, 0.1, 1e-9);
  EXPECT_TRUE(Contains(s.Warnings, "'Twig3'", "attached to 'Trunk1'"));
  EXPECT_EQ(s.Warnings.size(), 2u);
}

TEST(Skeleton, OrphanDropWithDescendants)
{
  SkeletonOptions opt;
  opt.Orphans = OrphanPolicy::Drop;
  const Skeleton s = Build(OrphanTree(), opt);
  ASSERT_EQ(s.Branches.size(), 6u);
  EXPECT_EQ(IndexOf(s, "Branch4"), -1);
  EXPECT_EQ(IndexOf(s, "Twig1"), -1);
  EXPECT_EQ(IndexOf(s, "Twig2"), -1);
  EXPECT_EQ(IndexOf(s, "Twig3"), -1);
  EXPECT_EQ(s.DroppedInputs, (std::vector<int>{ 4, 5, 6, 7 }));
  EXPECT_TRUE(Contains(s.Warnings, "'Branch4'", "dropped"));
  EXPECT_TRUE(Contains(s.Warnings, "'Twig1'", "parent 'Branch4'"));
  EXPECT_TRUE(Contains(s.Warnings, "'Twig2'", "parent 'Branch4'"));
  EXPECT_TRUE(Contains(s.Warnings, "'Twig3'", "orphan"));
  EXPECT_EQ(s.Warnings.size(), 4u);
  EXPECT_EQ(ByName(s, "Twig4").Parent, IndexOf(s, "Branch1"));
}

TEST(Skeleton, LevelsInWrongOrder)
{
  // Limbs labelled level 2 and the twigs near their tips level 1.
  std::vector<SkeletonBranchInput> in{ Trunk() };
  const dvec3 dirs[] = { dvec3(1, 0, 0), dvec3(-1, 0, 0), dvec3(0, 0, 1) };
  for (int k = 0; k < 3; ++k)
  {
    const dvec3 root = dvec3(0, 2 + 3 * k, 0) + 0.2 * dirs[k];
    in.push_back(
      Line("Branch" + std::to_string(k + 1), 2, root, root + 6.0 * dirs[k], 7, 0.4, 0.1));
    const dvec3 twig = root + 5.0 * dirs[k] + dvec3(0, 0.05, 0);
    in.push_back(
      Line("Twig" + std::to_string(k + 1), 1, twig, twig + dvec3(0, 1, 0), 3, 0.05, 0.01));
  }
  const std::string error = BuildError(in);
  EXPECT_NE(error.find("level 1 branches do not grow from level 0"), std::string::npos) << error;
  EXPECT_NE(error.find("wrong order"), std::string::npos) << error;
  // With the right labels it builds without warnings.
  for (auto& b : in)
  {
    b.Level = b.Level == 0 ? 0 : 3 - b.Level;
  }
  const Skeleton s = Build(in);
  EXPECT_TRUE(s.Warnings.empty());
  EXPECT_EQ(ByName(s, "Twig2").Parent, IndexOf(s, "Branch2"));
}

TEST(Skeleton, ReversedTrunkAndTipToRootChildren)
{
  std::vector<SkeletonBranchInput> in{ Reversed(Trunk()),
    Reversed(Limb("Branch1", 2.0, dvec3(1, 0, 0))),
    Limb("Branch2", 5.0, dvec3(-1, 0, 0)) };
  // A child whose tip is wider than its root: proximity decides, not width.
  in.push_back(Reversed(Line("Branch3", 1, dvec3(0, 7, 0.2), dvec3(0, 7, 3), 4, 0.1, 0.3)));
  SkeletonOptions opt;
  opt.Simplify = false;
  const Skeleton s = Build(in, opt);
  const SkeletonBranch& t = s.Branches[0];
  EXPECT_TRUE(t.Reversed);
  EXPECT_TRUE(Near(t.Joints[0], dvec3(0)));
  EXPECT_EQ(t.Widths[0], 1.0);
  EXPECT_EQ(t.JointInput[0], 10);
  EXPECT_EQ(t.RootWidth, 1.0);
  const SkeletonBranch& b1 = ByName(s, "Branch1");
  EXPECT_TRUE(b1.Reversed);
  EXPECT_TRUE(Near(b1.Joints[0], dvec3(0.2, 2, 0)));
  EXPECT_TRUE(Near(b1.AttachPoint, dvec3(0, 2, 0)));
  EXPECT_FALSE(ByName(s, "Branch2").Reversed);
  const SkeletonBranch& b3 = ByName(s, "Branch3");
  EXPECT_TRUE(b3.Reversed);
  EXPECT_TRUE(Near(b3.Joints[0], dvec3(0, 7, 0.2)));
  EXPECT_EQ(b3.Widths[0], 0.1);
  EXPECT_EQ(s.Branches[0].Children.size(), 3u);
}

TEST(Skeleton, SeveralTrunksAreSeveralTrees)
{
  // Trees in file order of their trunks; each limb joins the trunk it leaves, wherever it is
  // listed; each tree's branches and bones are one contiguous range.
  auto t2 = Line("Trunk2", 0, dvec3(20, 0, 0), dvec3(20, 10, 0), 11, 1.0, 0.2);
  auto far = Limb("Branch3", 4.0, dvec3(-1, 0, 0));
  for (dvec3& j : far.Joints)
  {
    j += dvec3(20, 0, 0);
  }
  const Skeleton s = Build({ Limb("Branch1", 3.0, dvec3(1, 0, 0)),
    t2,
    far,
    Trunk(),
    Limb("Branch2", 6.0, dvec3(0, 0, 1)) });
  ASSERT_EQ(s.NumTrees, 2);
  ASSERT_EQ(s.Branches.size(), 5u);
  EXPECT_EQ(s.Branches[0].Name, "Trunk2"); // listed before Trunk1
  EXPECT_EQ(ByName(s, "Branch3").Tree, 0);
  EXPECT_EQ(s.Branches[ByName(s, "Branch3").Parent].Name, "Trunk2");
  for (const char* name : { "Trunk1", "Branch1", "Branch2" })
  {
    EXPECT_EQ(ByName(s, name).Tree, 1) << name;
  }
  EXPECT_EQ(s.Branches[ByName(s, "Branch1").Parent].Name, "Trunk1");
  EXPECT_EQ(ByName(s, "Trunk1").Parent, -1);
  for (std::size_t k = 0; k < s.Bones.size(); ++k)
  {
    EXPECT_EQ(s.Bones[k].Tree, s.Branches[s.Bones[k].Branch].Tree);
    EXPECT_TRUE(k == 0 || s.Bones[k - 1].Tree <= s.Bones[k].Tree);
  }
  EXPECT_EQ(s.Bones[ByName(s, "Trunk1").FirstBone].ParentBone, -1);
}

TEST(Skeleton, ValidationErrors)
{
  auto limb = Limb("Branch1", 2.0, dvec3(1, 0, 0));
  EXPECT_NE(BuildError({}).find("no branches"), std::string::npos);
  EXPECT_NE(BuildError({ limb }).find("level 0"), std::string::npos);
  auto t2 = Trunk();
  t2.Name = "Trunk2";
  // Two trunks are two trees, unless one tree is asked for.
  SkeletonOptions oneTree;
  oneTree.SeveralTrees = false;
  std::string e = BuildError({ Trunk(), t2, limb }, oneTree);
  EXPECT_NE(e.find("'Trunk1'"), std::string::npos) << e;
  EXPECT_NE(e.find("'Trunk2'"), std::string::npos) << e;
  auto gap = Limb("Twig7", 2.0, dvec3(1, 0, 0));
  gap.Level = 2;
  e = BuildError({ Trunk(), gap });
  EXPECT_NE(e.find("level 1"), std::string::npos) << e;
  EXPECT_NE(e.find("'Twig7'"), std::string::npos) << e;
  auto far = gap;
  far.Level = 1000000000;
  e = BuildError({ Trunk(), limb, far });
  EXPECT_NE(e.find("'Twig7'"), std::string::npos) << e;
  auto neg = limb;
  neg.Level = -1;
  EXPECT_NE(BuildError({ Trunk(), neg }).find("'Branch1'"), std::string::npos);
  auto empty1 = limb, empty2 = limb;
  empty1.Name = "Empty1";
  empty1.Joints.clear();
  empty1.Widths.clear();
  empty2.Name = "Empty2";
  empty2.Joints.clear();
  empty2.Widths.clear();
  e = BuildError({ Trunk(), empty1, limb, empty2 });
  EXPECT_NE(e.find("'Empty1'"), std::string::npos) << e;
  EXPECT_NE(e.find("'Empty2'"), std::string::npos) << e;
  auto nan = limb;
  nan.Joints[2].y = std::numeric_limits<double>::quiet_NaN();
  e = BuildError({ Trunk(), nan });
  EXPECT_NE(e.find("'Branch1'"), std::string::npos) << e;
  EXPECT_NE(e.find("non-finite"), std::string::npos) << e;
  auto inf = Trunk();
  inf.Joints[0].x = std::numeric_limits<double>::infinity();
  EXPECT_NE(BuildError({ inf, limb }).find("'Trunk1'"), std::string::npos);
  auto widths = limb;
  widths.Widths.pop_back();
  EXPECT_NE(BuildError({ Trunk(), widths }).find("'Branch1'"), std::string::npos);
  auto negw = limb;
  negw.Widths[0] = -1;
  EXPECT_NE(BuildError({ Trunk(), negw }).find("'Branch1'"), std::string::npos);
  // A trunk alone is a valid skeleton.
  const Skeleton s = Build({ Trunk() });
  EXPECT_EQ(s.Branches.size(), 1u);
  EXPECT_EQ(s.Bones.size(), 10u);
}

namespace
{
// A deterministic synthetic tree with ground truth, independent of TreeGenerator: crooked
// branches, phyllotactic directions, optional whorls, zero-width tips, one-section twigs.
struct SynthBranch
{
  SkeletonBranchInput In;
  int Parent = -1;
  dvec3 Attach{ 0.0 };
  double ParentWidth = 0.0;
};

struct SynthOptions
{
  unsigned Seed = 1;
  int Levels = 3;
  std::vector<int> Children{ 6, 4, 3, 3 };
  int Sections = 8;
  bool Whorls = false;
  double ZeroWidthFraction = 0.0;
  bool SingleSectionTwigs = false;
  bool Reverse = false;
};

dvec3 AnyPerpendicular(const dvec3& d)
{
  const dvec3 a = std::abs(d.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
  return glm::normalize(glm::cross(d, a));
}

std::vector<SynthBranch> Synthesize(const SynthOptions& o)
{
  std::mt19937 rng(o.Seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<SynthBranch> out;
  const char* names[] = { "Trunk", "Branch", "Twig", "Shoot", "Tip" };
  std::vector<int> counter(o.Levels, 0);
  auto make = [&](int level, dvec3 root, dvec3 dir, double length, double w0)
  {
    SynthBranch b;
    b.In.Level = level;
    b.In.Name = names[level] + std::to_string(++counter[level]);
    const int sections = o.Sections * (o.Levels - level);
    const dvec3 side = AnyPerpendicular(dir), side2 = glm::cross(dir, side);
    dvec3 p = root;
    for (int k = 0; k < sections; ++k)
    {
      const double t = double(k) / (sections - 1);
      b.In.Joints.push_back(p);
      b.In.Widths.push_back(t > 1.0 - o.ZeroWidthFraction ? 0.0 : w0 * (1.0 - 0.7 * t));
      // Crooked: small sideways wander per section.
      const double step = length / (sections - 1);
      p +=
        step * glm::normalize(dir + 0.15 * (u(rng) - 0.5) * side + 0.15 * (u(rng) - 0.5) * side2);
    }
    return b;
  };
  out.push_back(make(0, dvec3(0), dvec3(0, 1, 0), 10.0, 0.8));
  const double golden = 2.399963;
  for (std::size_t i = 0; i < out.size(); ++i)
  {
    const int level = out[i].In.Level;
    if (level + 1 >= o.Levels)
    {
      continue;
    }
    const int nc = o.Children[std::min<std::size_t>(level, o.Children.size() - 1)];
    const std::vector<dvec3> J = out[i].In.Joints;
    const std::vector<double> W = out[i].In.Widths;
    std::vector<double> arc(J.size(), 0.0);
    for (std::size_t k = 1; k < J.size(); ++k)
    {
      arc[k] = arc[k - 1] + glm::distance(J[k - 1], J[k]);
    }
    double azimuth = u(rng) * 6.28;
    double s = 0.0;
    for (int c = 0; c < nc; ++c)
    {
      const int group = o.Whorls ? 3 : 1;
      if (c % group == 0)
      {
        s = (0.2 + 0.75 * (c / group + u(rng)) / ((nc + group - 1) / group)) * arc.back();
      }
      // Point on the parent's centre line at arc length s.
      std::size_t k = 0;
      while (k + 2 < J.size() && arc[k + 1] < s)
      {
        ++k;
      }
      const double t = std::clamp((s - arc[k]) / (arc[k + 1] - arc[k]), 0.0, 1.0);
      const dvec3 attach = J[k] + t * (J[k + 1] - J[k]);
      const double pw = W[k] + t * (W[k + 1] - W[k]);
      const dvec3 tangent = glm::normalize(J[k + 1] - J[k]);
      azimuth += o.Whorls ? 2.0944 : golden;
      const double elevation = (50.0 + 40.0 * u(rng)) * 3.14159265 / 180.0;
      const dvec3 side = AnyPerpendicular(tangent), side2 = glm::cross(tangent, side);
      const dvec3 dir = std::cos(elevation) * tangent +
        std::sin(elevation) * (std::cos(azimuth) * side + std::sin(azimuth) * side2);
      const double length = arc.back() * (0.3 + 0.15 * u(rng));
      // The root sits on the parent's surface straight out from the attach point.
      const dvec3 radial = glm::normalize(dir - glm::dot(dir, tangent) * tangent);
      SynthBranch b = make(level + 1, attach + 0.2 * pw * radial, dir, length, 0.6 * pw);
      b.Parent = static_cast<int>(i);
      b.Attach = attach;
      b.ParentWidth = pw;
      if (o.SingleSectionTwigs && level + 2 == o.Levels && u(rng) < 0.2)
      {
        b.In.Joints.resize(1);
        b.In.Widths.resize(1);
      }
      out.push_back(b);
    }
  }
  if (o.Reverse)
  {
    for (SynthBranch& b : out)
    {
      if (u(rng) < 0.5)
      {
        b.In = Reversed(b.In);
      }
    }
  }
  return out;
}

std::vector<SkeletonBranchInput> Inputs(const std::vector<SynthBranch>& tree)
{
  std::vector<SkeletonBranchInput> in;
  in.reserve(tree.size());
  for (const SynthBranch& b : tree)
  {
    in.push_back(b.In);
  }
  return in;
}
} // namespace

TEST(Skeleton, SyntheticTreesMatchGroundTruth)
{
  int checked = 0, ambiguous = 0;
  for (unsigned seed = 1; seed <= 6; ++seed)
  {
    for (int levels = 3; levels <= 5; ++levels)
    {
      SynthOptions o;
      o.Seed = seed;
      o.Levels = levels;
      o.Children = levels == 5 ? std::vector<int>{ 6, 4, 3, 2 } : std::vector<int>{ 8, 5, 3 };
      o.Whorls = seed % 2 == 0;
      o.ZeroWidthFraction = seed % 3 == 0 ? 0.2 : 0.0;
      o.SingleSectionTwigs = seed >= 4;
      o.Reverse = seed != 1;
      SCOPED_TRACE("seed " + std::to_string(seed) + " levels " + std::to_string(levels));
      const std::vector<SynthBranch> tree = Synthesize(o);
      for (bool simplify : { false, true })
      {
        SkeletonOptions opt;
        opt.Simplify = simplify;
        const Skeleton s = Build(Inputs(tree), opt);
        ASSERT_EQ(s.Branches.size(), tree.size());
        EXPECT_TRUE(s.Warnings.empty()) << s.Warnings.front();
        for (const SkeletonBranch& b : s.Branches)
        {
          const SynthBranch& truth = tree[b.InputIndex];
          ASSERT_EQ(b.Name, truth.In.Name);
          if (truth.Parent < 0)
          {
            continue;
          }
          ASSERT_GE(b.Parent, 0);
          ++checked;
          if (s.Branches[b.Parent].Name != tree[truth.Parent].In.Name)
          {
            // Synthetic branches may cross: then the found parent must be the closer one.
            const std::vector<dvec3>& pj = tree[truth.Parent].In.Joints;
            double d = std::numeric_limits<double>::infinity();
            for (std::size_t k = 0; k + 1 < pj.size(); ++k)
            {
              const dvec3 e = pj[k + 1] - pj[k];
              const double t =
                std::clamp(glm::dot(b.Joints[0] - pj[k], e) / glm::dot(e, e), 0.0, 1.0);
              d = std::min(d, glm::distance(b.Joints[0], pj[k] + t * e));
            }
            EXPECT_LE(b.RootDistance, d + 1e-12) << b.Name;
            ++ambiguous;
            continue;
          }
          EXPECT_LE(
            glm::distance(b.AttachPoint, truth.Attach), std::max(0.25 * truth.ParentWidth, 1e-9))
            << b.Name;
        }
        if (!simplify)
        {
          continue;
        }
        // Higher-level branches with children: root + attach points, ending at the last.
        for (const SkeletonBranch& b : s.Branches)
        {
          if (b.Children.empty())
          {
            EXPECT_EQ(
              b.Joints.size(), std::max<std::size_t>(1, tree[b.InputIndex].In.Joints.size()));
            continue;
          }
          std::vector<dvec3> expect{ b.Joints.front() };
          for (int c : b.Children)
          {
            if (glm::distance(expect.back(), s.Branches[c].AttachPoint) > 1e-7)
            {
              expect.push_back(s.Branches[c].AttachPoint);
            }
          }
          ASSERT_EQ(b.Joints.size(), expect.size()) << b.Name;
          for (std::size_t k = 0; k < expect.size(); ++k)
          {
            EXPECT_TRUE(Near(b.Joints[k], expect[k], 1e-7)) << b.Name;
          }
          EXPECT_TRUE(Near(b.Joints.back(), s.Branches[b.Children.back()].AttachPoint));
          if (o.Whorls && b.Children.size() >= 3)
          {
            EXPECT_LE(b.Joints.size(), 1 + (b.Children.size() + 2) / 3) << b.Name;
          }
        }
      }
    }
  }
  std::printf("[ SKELETON ] %d parents checked, %d ambiguous (crossing synthetic branches)\n",
    checked,
    ambiguous);
  EXPECT_GT(checked, 1000);
  EXPECT_LE(ambiguous * 200, checked);
}

TEST(Skeleton, GeneratedTreesMatchGroundTruth)
{
  int checked = 0, ambiguous = 0, whorlParents = 0;
  for (std::uint32_t seed = 1; seed <= 5; ++seed)
  {
    for (int levels = 3; levels <= 5; ++levels)
    {
      TreeGeneratorOptions o;
      o.Seed = seed;
      o.Levels = levels;
      o.Whorls = seed % 2 == 0;
      o.ZeroWidthFraction = seed % 3 == 0 ? 0.25 : 0.0;
      o.SingleSquareTwigs = seed >= 3;
      SCOPED_TRACE("seed " + std::to_string(seed) + " levels " + std::to_string(levels));
      const GeneratedTree tree = GenerateTree(o);
      ASSERT_FALSE(tree.Branches.empty());
      // Skeleton input straight from the ground truth; every third branch tip->root (the
      // trunk included for odd seeds).
      std::vector<SkeletonBranchInput> in;
      for (std::size_t i = 0; i < tree.Branches.size(); ++i)
      {
        const GroundTruthBranch& g = tree.Branches[i];
        SkeletonBranchInput b;
        b.Name = g.Name;
        b.Level = g.Level;
        b.Joints = g.Joints;
        b.Widths = g.Widths;
        const bool reverse = i == 0 ? seed % 2 == 1 : (i + seed) % 3 == 0;
        in.push_back(reverse ? Reversed(b) : b);
      }
      // Parent width at the true attach point, from the truth polyline.
      auto truthWidthAt = [&](const GroundTruthBranch& p, const dvec3& q, double& dist)
      {
        double w = p.Widths[0];
        dist = glm::distance(q, p.Joints[0]);
        for (std::size_t k = 0; k + 1 < p.Joints.size(); ++k)
        {
          const dvec3 e = p.Joints[k + 1] - p.Joints[k];
          const double t = std::clamp(glm::dot(q - p.Joints[k], e) / glm::dot(e, e), 0.0, 1.0);
          const double d = glm::distance(q, p.Joints[k] + t * e);
          if (d < dist)
          {
            dist = d;
            w = p.Widths[k] + t * (p.Widths[k + 1] - p.Widths[k]);
          }
        }
        return w;
      };
      for (bool simplify : { false, true })
      {
        SkeletonOptions opt;
        opt.Simplify = simplify;
        const Skeleton s = Build(in, opt);
        ASSERT_EQ(s.Branches.size(), tree.Branches.size());
        EXPECT_TRUE(s.Warnings.empty()) << s.Warnings.front();
        for (const SkeletonBranch& b : s.Branches)
        {
          const GroundTruthBranch& g = tree.Branches[b.InputIndex];
          ASSERT_EQ(b.Name, g.Name);
          // Root detection: the output starts at the true root (minus coincident joints).
          EXPECT_TRUE(Near(b.Joints.front(), g.Joints.front())) << b.Name;
          if (g.Parent < 0)
          {
            continue;
          }
          ASSERT_GE(b.Parent, 0);
          ++checked;
          const GroundTruthBranch& gp = tree.Branches[g.Parent];
          if (s.Branches[b.Parent].Name != gp.Name)
          {
            // Generated branches can cross: then the found parent must be the closer one.
            double d = 0.0;
            truthWidthAt(gp, b.Joints.front(), d);
            EXPECT_LE(b.RootDistance, d + 1e-12) << b.Name;
            ++ambiguous;
            continue;
          }
          double unused = 0.0;
          const double pw = truthWidthAt(gp, g.AttachPoint, unused);
          EXPECT_LE(glm::distance(b.AttachPoint, g.AttachPoint), std::max(0.25 * pw, 1e-9))
            << b.Name << " on " << gp.Name;
        }
        if (!simplify)
        {
          continue;
        }
        for (const SkeletonBranch& b : s.Branches)
        {
          if (b.Children.empty())
          {
            continue;
          }
          // Root joint, then the children's attach points, ending at the last child.
          std::vector<dvec3> expect{ b.Joints.front() };
          for (int c : b.Children)
          {
            if (!Near(expect.back(), s.Branches[c].AttachPoint, 1e-12))
            {
              expect.push_back(s.Branches[c].AttachPoint);
            }
          }
          ASSERT_EQ(b.Joints.size(), expect.size()) << b.Name;
          for (std::size_t k = 0; k < expect.size(); ++k)
          {
            EXPECT_TRUE(Near(b.Joints[k], expect[k], 1e-12)) << b.Name;
          }
          EXPECT_TRUE(Near(b.Joints.back(), s.Branches[b.Children.back()].AttachPoint));
          if (o.Whorls)
          {
            // Whorls of three share one joint.
            EXPECT_LE(3 * (b.Joints.size() - 1), b.Children.size()) << b.Name;
            ++whorlParents;
          }
        }
      }
    }
  }
  std::printf("[ SKELETON ] generator: %d parents checked, %d ambiguous, %d whorl parents\n",
    checked,
    ambiguous,
    whorlParents);
  EXPECT_GT(checked, 1000);
  EXPECT_GT(whorlParents, 50);
  EXPECT_LE(ambiguous * 200, checked);
}

TEST(Skeleton, ScalingSanity)
{
  // Not a timing assertion: prints the build time for ~10^3, 10^4 and 10^5 branches.
  const std::vector<std::vector<int>> shapes{ { 10, 10, 10 }, { 20, 20, 25 }, { 40, 50, 50 } };
  for (const auto& shape : shapes)
  {
    SynthOptions o;
    o.Levels = 4;
    o.Children = shape;
    o.Sections = 3; // lowest level 3 sections, trunk 12
    const std::vector<SkeletonBranchInput> in = Inputs(Synthesize(o));
    Skeleton s;
    std::string error;
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(BuildSkeleton(in, SkeletonOptions(), s, error)) << error;
    const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::size_t joints = 0;
    for (const auto& b : in)
    {
      joints += b.Joints.size();
    }
    std::printf("[ SKELETON ] %zu branches, %zu joints, %zu bones (simplified): %.1f ms\n",
      in.size(),
      joints,
      s.Bones.size(),
      ms);
    EXPECT_EQ(s.Branches.size() + s.DroppedInputs.size(), in.size());
  }
}

TEST(Skeleton, ANamedParentIsTakenWhereItIsNearEnough)
{
  // Two limbs cross where a twig starts (issue 12): the twig's root is nearer Branch2's
  // centre line, but the reader saw that Branch1 holds it. The named parent wins, attached at
  // the closest point on its own bones; a parent of the wrong level, or one beyond the orphan
  // distance, is not taken and the nearest level-1 branch is.
  auto limb = [](const std::string& name, dvec3 root, dvec3 d)
  { return Line(name, 1, root, root + 4.0 * d, 5, 0.4, 0.1); };
  const dvec3 crossing(1.5, 5.0, 0.0);
  SkeletonBranchInput twig =
    Line("Twig1", 2, crossing + dvec3(0, 0, 0.02), crossing + dvec3(0, 0, 1.5), 4, 0.1, 0.02);
  std::vector<SkeletonBranchInput> in{ Trunk(),
    limb("Branch1", dvec3(0.2, 4.0, 0.0), glm::normalize(dvec3(1.3, 1.0, 0.0))),
    limb("Branch2", dvec3(0.2, 5.0, 0.02), dvec3(1, 0, 0)),
    twig };
  SkeletonOptions opt;
  opt.Simplify = false;
  // Unnamed: the nearest, Branch2 (its centre line passes through the root, Branch1's 0.02
  // from it).
  const Skeleton nearest = Build(in, opt);
  const SkeletonBranch& free = ByName(nearest, "Twig1");
  EXPECT_EQ(nearest.Branches[static_cast<std::size_t>(free.Parent)].Name, "Branch2");

  in[3].Parent = 1;
  const Skeleton named = Build(in, opt);
  const SkeletonBranch& held = ByName(named, "Twig1");
  const SkeletonBranch& branch1 = ByName(named, "Branch1");
  EXPECT_EQ(named.Branches[static_cast<std::size_t>(held.Parent)].Name, "Branch1");
  // The closest point on Branch1's centre line, its width there, and a bone of Branch1.
  const dvec3 a = in[1].Joints.front(), b = in[1].Joints.back();
  const double t = glm::dot(twig.Joints.front() - a, b - a) / glm::dot(b - a, b - a);
  EXPECT_TRUE(Near(held.AttachPoint, a + t * (b - a), 1e-9));
  EXPECT_NEAR(held.RootWidth, 0.4 + t * (0.1 - 0.4), 1e-9);
  EXPECT_GE(held.AttachBone, branch1.FirstBone);
  EXPECT_LT(held.AttachBone, branch1.FirstBone + branch1.NumBones);
  EXPECT_TRUE(named.Warnings.empty());

  // The trunk is level 0, not the level above the twig: ignored.
  in[3].Parent = 0;
  const Skeleton wrongLevel = Build(in, opt);
  const SkeletonBranch& ignored = ByName(wrongLevel, "Twig1");
  EXPECT_EQ(wrongLevel.Branches[static_cast<std::size_t>(ignored.Parent)].Name, "Branch2");

  // Out of range: ignored.
  in[3].Parent = 17;
  const Skeleton outOfRange = Build(in, opt);
  EXPECT_EQ(outOfRange.Branches[static_cast<std::size_t>(ByName(outOfRange, "Twig1").Parent)].Name,
    "Branch2");

  // A named parent far from the root (a limb on the other side of the trunk): the twig would
  // be its orphan, so the level is searched and the nearest branch holds it, with no warning.
  in.push_back(limb("Branch3", dvec3(-0.2, 2.0, 0.0), dvec3(-1, 0, 0)));
  in[3].Parent = 4;
  const Skeleton far = Build(in, opt);
  const SkeletonBranch& rescued = ByName(far, "Twig1");
  EXPECT_EQ(far.Branches[static_cast<std::size_t>(rescued.Parent)].Name, "Branch2");
  EXPECT_FALSE(rescued.Orphan);
  EXPECT_TRUE(far.Warnings.empty());
}
