// SPDX-License-Identifier: BSD-3-Clause
#include "TreeGenerator.h"

#include <glm/geometric.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

using namespace treeremodel;

namespace
{

/// Deliberately independent of ObjParser: just enough OBJ to check what was written.
struct MiniObj
{
  std::size_t GLines = 0, VLines = 0, FLines = 0, SLines = 0, Lines = 0;
  bool AllCrlf = true, AnyCrlf = false;
  std::vector<glm::dvec3> Vertices;
  std::vector<std::vector<long>> Faces;                 ///< resolved to 0-based indices
  std::vector<std::vector<long>> RawFaces;              ///< as written
  std::vector<std::size_t> VerticesAtFace;              ///< vertices seen when the face was read
  std::vector<std::string> FaceKey;                     ///< group (Arbaro: group/sN) per face
  std::map<std::string, std::vector<long>> KeyVertices; ///< vertices written per key
  std::vector<std::string> Groups;                      ///< in file order
  std::vector<std::string> Other;                       ///< mtllib, usemtl, comments
};

MiniObj ParseMini(const std::string& text)
{
  MiniObj m;
  std::string group, key;
  std::size_t pos = 0;
  while (pos < text.size())
  {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos)
    {
      end = text.size();
    }
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++m.Lines;
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
      m.AnyCrlf = true;
    }
    else
    {
      m.AllCrlf = false;
    }
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "v")
    {
      glm::dvec3 p;
      in >> p.x >> p.y >> p.z;
      m.Vertices.push_back(p);
      m.KeyVertices[key].push_back(static_cast<long>(m.Vertices.size()) - 1);
      ++m.VLines;
    }
    else if (tag == "f")
    {
      std::vector<long> raw, resolved;
      long idx;
      while (in >> idx)
      {
        raw.push_back(idx);
        resolved.push_back(idx < 0 ? static_cast<long>(m.Vertices.size()) + idx : idx - 1);
      }
      m.RawFaces.push_back(raw);
      m.Faces.push_back(resolved);
      m.VerticesAtFace.push_back(m.Vertices.size());
      m.FaceKey.push_back(key);
      ++m.FLines;
    }
    else if (tag == "g")
    {
      in >> group;
      key = group;
      m.Groups.push_back(group);
      ++m.GLines;
    }
    else if (tag == "s")
    {
      std::string n;
      in >> n;
      key = n == "off" ? group : group + "/s" + n;
      ++m.SLines;
    }
    else if (!tag.empty())
    {
      m.Other.push_back(line);
    }
  }
  return m;
}

double DistanceToSegment(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b)
{
  const glm::dvec3 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::distance(p, a + t * ab);
}

/// Closest distance to a polyline and the width interpolated there.
double DistanceToPolyline(const GroundTruthBranch& b, const glm::dvec3& p, double* width = nullptr)
{
  double best = glm::distance(p, b.Joints[0]);
  if (width)
  {
    *width = b.Widths[0];
  }
  for (std::size_t i = 0; i + 1 < b.Joints.size(); ++i)
  {
    const double d = DistanceToSegment(p, b.Joints[i], b.Joints[i + 1]);
    if (d < best)
    {
      best = d;
      if (width)
      {
        const glm::dvec3 ab = b.Joints[i + 1] - b.Joints[i];
        const double t = std::clamp(glm::dot(p - b.Joints[i], ab) / glm::dot(ab, ab), 0.0, 1.0);
        *width = b.Widths[i] + t * (b.Widths[i + 1] - b.Widths[i]);
      }
    }
  }
  return best;
}

TreeGeneratorOptions SmallOptions()
{
  TreeGeneratorOptions o;
  o.Seed = 7;
  o.Levels = 3;
  o.ChildrenPerBranch = { 5, 3 };
  return o;
}

std::size_t CountPrefix(const std::vector<std::string>& v, const std::string& prefix)
{
  return static_cast<std::size_t>(std::count_if(
    v.begin(), v.end(), [&](const std::string& s) { return s.rfind(prefix, 0) == 0; }));
}

std::size_t TotalJoints(const GeneratedTree& tree)
{
  std::size_t n = 0;
  for (const auto& b : tree.Branches)
  {
    n += b.Joints.size();
  }
  return n;
}

} // namespace

TEST(TreeGenerator, DeterministicForSeed)
{
  TreeGeneratorOptions o = SmallOptions();
  const GeneratedTree a = GenerateTree(o), b = GenerateTree(o);
  ASSERT_EQ(a.Branches.size(), b.Branches.size());
  for (std::size_t i = 0; i < a.Branches.size(); ++i)
  {
    EXPECT_EQ(a.Branches[i].Joints, b.Branches[i].Joints);
    EXPECT_EQ(a.Branches[i].Widths, b.Branches[i].Widths);
  }
  o.ReverseSomeBranches = o.ShuffleFaces = o.DuplicateSomeSquares = true;
  EXPECT_EQ(XfrogObjText(a, o), XfrogObjText(b, o));

  TreeGeneratorOptions other = o;
  other.Seed = 8;
  const GeneratedTree c = GenerateTree(other);
  EXPECT_NE(XfrogObjText(a, o), XfrogObjText(c, other));
  EXPECT_NE(a.Branches[0].Joints, c.Branches[0].Joints);
}

TEST(TreeGenerator, BranchCountsPerLevel)
{
  TreeGeneratorOptions o;
  o.Seed = 3;
  o.Levels = 4;
  o.ChildrenPerBranch = { 5, 4, 3 };
  const GeneratedTree tree = GenerateTree(o);
  ASSERT_EQ(tree.LevelNames, (std::vector<std::string>{ "Trunk", "Branch", "Twig", "Shoot" }));
  std::vector<int> perLevel(4, 0);
  std::vector<int> children(tree.Branches.size(), 0);
  int previousLevel = 0;
  for (std::size_t i = 0; i < tree.Branches.size(); ++i)
  {
    const auto& b = tree.Branches[i];
    ASSERT_GE(b.Level, previousLevel) << "breadth-first by level";
    previousLevel = b.Level;
    ++perLevel[static_cast<std::size_t>(b.Level)];
    // numbers start at 1 per level, in order
    EXPECT_EQ(b.Name,
      tree.LevelNames[static_cast<std::size_t>(b.Level)] +
        std::to_string(perLevel[static_cast<std::size_t>(b.Level)]));
    if (b.Level == 0)
    {
      EXPECT_EQ(b.Parent, -1);
      continue;
    }
    ASSERT_GE(b.Parent, 0);
    ASSERT_LT(static_cast<std::size_t>(b.Parent), i) << "parents before children";
    EXPECT_EQ(tree.Branches[static_cast<std::size_t>(b.Parent)].Level, b.Level - 1);
    ++children[static_cast<std::size_t>(b.Parent)];
  }
  EXPECT_EQ(perLevel[0], 1);
  int parentsSum[4] = { 0, 0, 0, 0 };
  for (std::size_t i = 0; i < tree.Branches.size(); ++i)
  {
    const int level = tree.Branches[i].Level;
    if (level < 3)
    {
      const int c = o.ChildrenPerBranch[static_cast<std::size_t>(level)];
      EXPECT_GE(children[i], std::max(1, c - 1));
      EXPECT_LE(children[i], c + 1);
      parentsSum[level + 1] += children[i];
    }
    else
    {
      EXPECT_EQ(children[i], 0);
    }
  }
  for (int l = 1; l < 4; ++l)
  {
    EXPECT_EQ(perLevel[static_cast<std::size_t>(l)], parentsSum[l]);
  }
  // sections: lowest level gets SectionsPerBranch, higher ones more, trunk >= 12
  EXPECT_EQ(tree.Branches.back().Joints.size(), static_cast<std::size_t>(o.SectionsPerBranch));
  EXPECT_GE(tree.Branches[0].Joints.size(), 12u);
  for (int l = 0; l + 1 < 4; ++l)
  {
    EXPECT_GT(SectionsForLevel(o, l), SectionsForLevel(o, l + 1));
  }
}

TEST(TreeGenerator, ChildrenAttachOnParentCentreLine)
{
  TreeGeneratorOptions o = SmallOptions();
  o.Levels = 4;
  o.ChildrenPerBranch = { 6, 4, 3 };
  const GeneratedTree tree = GenerateTree(o);
  std::size_t checked = 0;
  for (const auto& b : tree.Branches)
  {
    ASSERT_EQ(b.Joints.size(), b.Widths.size());
    ASSERT_EQ(b.Joints.size(), b.Tangents.size());
    for (std::size_t i = 1; i < b.Widths.size(); ++i)
    {
      EXPECT_LE(b.Widths[i], b.Widths[i - 1]) << "widths taper";
    }
    if (b.Parent < 0)
    {
      continue;
    }
    const auto& p = tree.Branches[static_cast<std::size_t>(b.Parent)];
    double parentWidth = 0.0;
    EXPECT_LT(DistanceToPolyline(p, b.AttachPoint, &parentWidth), 1e-9);
    EXPECT_GT(parentWidth, 0.0);
    EXPECT_LE(glm::distance(b.Joints[0], b.AttachPoint), 0.1 * parentWidth);
    EXPECT_LT(b.Widths[0], parentWidth);
    EXPECT_GE(b.AttachParameter, 0.1);
    EXPECT_LE(b.AttachParameter, 0.95);

    // leaves at 30..70 degrees from the parent's tangent there
    double best = 1e300;
    glm::dvec3 tangent(0.0);
    for (std::size_t i = 0; i + 1 < p.Joints.size(); ++i)
    {
      const double d = DistanceToSegment(b.AttachPoint, p.Joints[i], p.Joints[i + 1]);
      if (d < best)
      {
        best = d;
        tangent = glm::normalize(p.Joints[i + 1] - p.Joints[i]);
      }
    }
    const double angle = std::acos(std::clamp(glm::dot(tangent, b.Tangents[0]), -1.0, 1.0)) *
      180.0 / 3.14159265358979323846;
    EXPECT_GT(angle, 20.0); // segment tangent vs. interpolated frame: a few degrees slack
    EXPECT_LT(angle, 80.0);

    double length = 0.0, parentLength = 0.0;
    for (std::size_t i = 1; i < b.Joints.size(); ++i)
    {
      length += glm::distance(b.Joints[i], b.Joints[i - 1]);
    }
    for (std::size_t i = 1; i < p.Joints.size(); ++i)
    {
      parentLength += glm::distance(p.Joints[i], p.Joints[i - 1]);
    }
    EXPECT_GE(length, 0.35 * parentLength - 1e-9);
    EXPECT_LE(length, 0.6 * parentLength + 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 50u);
}

TEST(TreeGenerator, WhorlsOfThreeShareAttachPoint)
{
  TreeGeneratorOptions o = SmallOptions();
  o.Whorls = true;
  o.ChildrenPerBranch = { 7, 4 };
  const GeneratedTree tree = GenerateTree(o);
  std::map<int, std::map<std::tuple<double, double, double>, std::vector<std::size_t>>> byParent;
  for (std::size_t i = 1; i < tree.Branches.size(); ++i)
  {
    const auto& b = tree.Branches[i];
    byParent[b.Parent][{ b.AttachPoint.x, b.AttachPoint.y, b.AttachPoint.z }].push_back(i);
  }
  ASSERT_FALSE(byParent.empty());
  for (const auto& [parent, points] : byParent)
  {
    for (const auto& [point, kids] : points)
    {
      ASSERT_EQ(kids.size(), 3u) << "parent " << parent;
      // different azimuths: pairwise directions clearly apart
      for (std::size_t a = 0; a < 3; ++a)
      {
        for (std::size_t b = a + 1; b < 3; ++b)
        {
          EXPECT_LT(
            glm::dot(tree.Branches[kids[a]].Tangents[0], tree.Branches[kids[b]].Tangents[0]), 0.95);
        }
      }
    }
  }
}

TEST(TreeGenerator, ZeroWidthTail)
{
  TreeGeneratorOptions o = SmallOptions();
  o.ZeroWidthFraction = 0.25;
  const GeneratedTree tree = GenerateTree(o);
  for (const auto& b : tree.Branches)
  {
    const std::size_t n = b.Widths.size();
    const std::size_t zeros =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.25 * n)));
    EXPECT_GT(b.Widths[0], 0.0);
    for (std::size_t i = 0; i < n; ++i)
    {
      if (i >= n - zeros)
      {
        EXPECT_EQ(b.Widths[i], 0.0);
      }
      else
      {
        EXPECT_GT(b.Widths[i], 0.0);
      }
    }
  }
  // collapsed squares: four equal corners
  const MiniObj m = ParseMini(XfrogObjText(tree, o));
  const auto& trunk = tree.Branches[0];
  const auto& verts = m.KeyVertices.at(trunk.Name);
  ASSERT_EQ(verts.size(), 4 * trunk.Joints.size());
  const std::size_t last = trunk.Joints.size() - 1;
  for (int k = 1; k < 4; ++k)
  {
    EXPECT_EQ(m.Vertices[static_cast<std::size_t>(verts[4 * last])],
      m.Vertices[static_cast<std::size_t>(verts[4 * last + k])]);
  }
}

TEST(TreeGenerator, QuadsLayoutAndSquareGeometry)
{
  TreeGeneratorOptions o = SmallOptions();
  const GeneratedTree tree = GenerateTree(o);
  const std::string text = XfrogObjText(tree, o);
  const MiniObj m = ParseMini(text);
  EXPECT_EQ(m.GLines, tree.Branches.size());
  EXPECT_EQ(m.VLines, 4 * TotalJoints(tree));
  EXPECT_EQ(m.FLines, TotalJoints(tree));
  EXPECT_EQ(m.SLines, 0u);
  EXPECT_FALSE(m.AnyCrlf);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  ASSERT_FALSE(m.Other.empty());
  EXPECT_EQ(m.Other[0].rfind("#", 0), 0u) << "header comment first";
  EXPECT_EQ(CountPrefix(m.Other, "mtllib tree.mtl"), 1u);
  EXPECT_EQ(CountPrefix(m.Other, "usemtl bark"), tree.Branches.size());
  for (const auto& f : m.Faces)
  {
    EXPECT_EQ(f.size(), 4u);
  }

  for (const auto& b : tree.Branches)
  {
    ASSERT_EQ(m.KeyVertices.count(b.Name), 1u) << b.Name;
    const auto& verts = m.KeyVertices.at(b.Name);
    ASSERT_EQ(verts.size(), 4 * b.Joints.size());
    for (std::size_t j = 0; j < b.Joints.size(); ++j)
    {
      glm::dvec3 c[4];
      for (int k = 0; k < 4; ++k)
      {
        c[k] = m.Vertices[static_cast<std::size_t>(verts[4 * j + static_cast<std::size_t>(k)])];
      }
      const glm::dvec3 centre = 0.25 * (c[0] + c[1] + c[2] + c[3]);
      const double tol = 1e-5 * std::max(1.0, glm::length(b.Joints[j]));
      EXPECT_LT(glm::distance(centre, b.Joints[j]), tol);
      for (int k = 0; k < 4; ++k)
      {
        EXPECT_NEAR(glm::distance(c[k], b.Joints[j]), b.Widths[j] / std::sqrt(2.0), tol);
        EXPECT_NEAR(glm::distance(c[k], c[(k + 1) % 4]), b.Widths[j], 2 * tol);
      }
      const glm::dvec3 normal = glm::normalize(glm::cross(c[1] - c[0], c[2] - c[1]));
      EXPECT_GT(glm::dot(normal, b.Tangents[j]), 0.9999);
      // and the tangent follows the centre line itself
      if (b.Joints.size() > 1)
      {
        const std::size_t lo = j == 0 ? 0 : j - 1, hi = std::min(j + 1, b.Joints.size() - 1);
        const glm::dvec3 chord = glm::normalize(b.Joints[hi] - b.Joints[lo]);
        EXPECT_GT(glm::dot(normal, chord), 0.99);
      }
      // parallel transport: neighbouring frames never flip
      if (j > 0)
      {
        EXPECT_GT(glm::dot(b.Sides[j], b.Sides[j - 1]), 0.9);
      }
      EXPECT_NEAR(glm::dot(b.Sides[j], b.Tangents[j]), 0.0, 1e-12);
    }
  }
}

TEST(TreeGenerator, TrianglePairsLayout)
{
  TreeGeneratorOptions o = SmallOptions();
  o.Layout = SectionLayout::TrianglePairs;
  const GeneratedTree tree = GenerateTree(o);
  const MiniObj m = ParseMini(XfrogObjText(tree, o));
  EXPECT_EQ(m.GLines, tree.Branches.size());
  EXPECT_EQ(m.VLines, 4 * TotalJoints(tree));
  EXPECT_EQ(m.FLines, 2 * TotalJoints(tree));
  for (std::size_t i = 0; i < m.Faces.size(); ++i)
  {
    ASSERT_EQ(m.Faces[i].size(), 3u);
    // both triangles of a square use only that square's four vertices
    const long square = m.Faces[i][0] / 4;
    for (const long v : m.Faces[i])
    {
      EXPECT_EQ(v / 4, square);
    }
  }
}

TEST(TreeGenerator, TubeLayout)
{
  TreeGeneratorOptions o = SmallOptions();
  o.Layout = SectionLayout::Tube;
  o.SingleSquareTwigs = true;
  o.ChildrenPerBranch = { 8, 8 };
  const GeneratedTree tree = GenerateTree(o);
  std::size_t expectedFaces = 0, singles = 0;
  for (const auto& b : tree.Branches)
  {
    expectedFaces += b.Joints.size() == 1 ? 1 : 4 * (b.Joints.size() - 1);
    singles += b.Joints.size() == 1 ? 1 : 0;
  }
  ASSERT_GT(singles, 0u) << "seed should produce some single-square twigs";
  const MiniObj m = ParseMini(XfrogObjText(tree, o));
  EXPECT_EQ(m.GLines, tree.Branches.size());
  EXPECT_EQ(m.VLines, 4 * TotalJoints(tree));
  EXPECT_EQ(m.FLines, expectedFaces);
  for (std::size_t i = 0; i < m.Faces.size(); ++i)
  {
    const auto& f = m.Faces[i];
    ASSERT_EQ(f.size(), 4u);
    const std::size_t rings = static_cast<std::size_t>(
      std::count_if(f.begin(), f.end(), [&](long v) { return v / 4 == f[0] / 4; }));
    // a tube quad spans two consecutive rings; a lone ring is one square
    EXPECT_TRUE(rings == 2 || rings == 4);
  }
}

TEST(TreeGenerator, ArbaroLayout)
{
  TreeGeneratorOptions o = SmallOptions();
  o.Layout = SectionLayout::Arbaro;
  o.Leaves = true;
  const GeneratedTree tree = GenerateTree(o);
  ASSERT_EQ(tree.LevelNames, (std::vector<std::string>{ "trunk", "stems_1", "stems_2" }));
  EXPECT_EQ(tree.Branches[0].Name, "trunk/s1");
  const MiniObj m = ParseMini(XfrogObjText(tree, o));
  EXPECT_EQ(m.GLines, 3 + tree.NumLeaves);
  EXPECT_EQ(m.SLines, tree.Branches.size() + 1) << "one per branch plus 's off'";
  EXPECT_EQ(m.FLines, TotalJoints(tree) + tree.NumLeaves);
  std::set<std::string> names;
  for (const auto& b : tree.Branches)
  {
    EXPECT_TRUE(names.insert(b.Name).second) << "unique smoothing groups";
    EXPECT_EQ(b.Name.rfind(tree.LevelNames[static_cast<std::size_t>(b.Level)] + "/s", 0), 0u);
    ASSERT_EQ(m.KeyVertices.count(b.Name), 1u) << b.Name;
    EXPECT_EQ(m.KeyVertices.at(b.Name).size(), 4 * b.Joints.size());
  }
  EXPECT_EQ(m.Groups[0], "trunk");
  EXPECT_EQ(m.Groups[1], "stems_1");
  EXPECT_EQ(m.Groups[2], "stems_2");
}

TEST(TreeGenerator, NameStyles)
{
  TreeGeneratorOptions o = SmallOptions();
  o.Names = NameStyle::Lowercase;
  GeneratedTree tree = GenerateTree(o);
  EXPECT_EQ(tree.LevelNames, (std::vector<std::string>{ "trunk", "limb", "twig" }));
  EXPECT_EQ(tree.Branches[0].Name, "trunk_001");
  EXPECT_EQ(tree.Branches[1].Name, "limb_001");
  EXPECT_EQ(tree.Branches.back().Name.rfind("twig_0", 0), 0u);
  EXPECT_EQ(tree.Branches.back().Name.size(), 8u);

  o.Names = NameStyle::Uppercase;
  tree = GenerateTree(o);
  EXPECT_EQ(tree.LevelNames, (std::vector<std::string>{ "TRUNK", "LIMB", "TWIG" }));
  EXPECT_EQ(tree.Branches[0].Name, "TRUNK1");
  EXPECT_EQ(tree.Branches[2].Name, "LIMB2");

  o.Levels = 5;
  o.Names = NameStyle::Capitalized;
  o.ChildrenPerBranch = { 2 };
  tree = GenerateTree(o);
  EXPECT_EQ(
    tree.LevelNames, (std::vector<std::string>{ "Trunk", "Branch", "Twig", "Shoot", "Sprig" }));
  EXPECT_EQ(tree.Branches.back().Name.rfind("Sprig", 0), 0u);
}

TEST(TreeGenerator, NegativeIndicesAndCrlf)
{
  TreeGeneratorOptions o = SmallOptions();
  o.Leaves = true;
  const GeneratedTree tree = GenerateTree(o);
  const MiniObj absolute = ParseMini(XfrogObjText(tree, o));
  o.NegativeIndices = true;
  o.CrlfLineEnds = true;
  const std::string text = XfrogObjText(tree, o);
  const MiniObj m = ParseMini(text);
  EXPECT_TRUE(m.AllCrlf);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), std::count(text.begin(), text.end(), '\r'));
  ASSERT_EQ(m.FLines, absolute.FLines);
  for (std::size_t i = 0; i < m.RawFaces.size(); ++i)
  {
    for (const long idx : m.RawFaces[i])
    {
      EXPECT_LT(idx, 0);
      EXPECT_GE(idx, -static_cast<long>(m.VerticesAtFace[i]));
    }
    EXPECT_EQ(m.Faces[i], absolute.Faces[i]);
  }
}

TEST(TreeGenerator, ReversedAndShuffledBranchesKeepTheirSquares)
{
  TreeGeneratorOptions o = SmallOptions();
  const GeneratedTree tree = GenerateTree(o);
  const MiniObj plain = ParseMini(XfrogObjText(tree, o));
  o.ReverseSomeBranches = true;
  o.ShuffleFaces = true;
  const MiniObj m = ParseMini(XfrogObjText(tree, o));
  ASSERT_EQ(m.VLines, plain.VLines);
  ASSERT_EQ(m.FLines, plain.FLines);
  std::size_t reversed = 0, shuffled = 0;
  for (const auto& b : tree.Branches)
  {
    const auto& a = plain.KeyVertices.at(b.Name);
    const auto& r = m.KeyVertices.at(b.Name);
    ASSERT_EQ(a.size(), r.size());
    if (b.Joints.size() > 1 &&
      glm::distance(m.Vertices[static_cast<std::size_t>(r[0])],
        plain.Vertices[static_cast<std::size_t>(a[a.size() - 4])]) < 1e-12)
    {
      ++reversed;
    }
    // same set of corner positions
    auto key = [](const glm::dvec3& p) { return std::make_tuple(p.x, p.y, p.z); };
    std::multiset<std::tuple<double, double, double>> sa, sr;
    for (std::size_t i = 0; i < a.size(); ++i)
    {
      sa.insert(key(plain.Vertices[static_cast<std::size_t>(a[i])]));
      sr.insert(key(m.Vertices[static_cast<std::size_t>(r[i])]));
    }
    EXPECT_EQ(sa, sr);
  }
  for (std::size_t i = 1; i < m.Faces.size(); ++i)
  {
    shuffled += m.FaceKey[i] == m.FaceKey[i - 1] && m.Faces[i][0] < m.Faces[i - 1][0] ? 1 : 0;
  }
  EXPECT_GT(reversed, tree.Branches.size() / 4);
  EXPECT_LT(reversed, 3 * tree.Branches.size() / 4);
  EXPECT_GT(shuffled, 0u);
}

TEST(TreeGenerator, DuplicateSquaresAreVerbatim)
{
  TreeGeneratorOptions o = SmallOptions();
  o.ChildrenPerBranch = { 8, 6 };
  o.DuplicateSomeSquares = true;
  const GeneratedTree tree = GenerateTree(o);
  const MiniObj m = ParseMini(XfrogObjText(tree, o));
  const std::size_t squares = m.FLines;
  EXPECT_GT(squares, TotalJoints(tree));
  EXPECT_LT(squares, TotalJoints(tree) + TotalJoints(tree) / 10);
  EXPECT_EQ(m.VLines, 4 * squares);
  // every written square is one of the ground-truth squares
  for (const auto& b : tree.Branches)
  {
    const auto& verts = m.KeyVertices.at(b.Name);
    ASSERT_EQ(verts.size() % 4, 0u);
    std::set<std::tuple<double, double, double>> written;
    for (std::size_t q = 0; q < verts.size() / 4; ++q)
    {
      glm::dvec3 c(0.0);
      for (std::size_t k = 0; k < 4; ++k)
      {
        c += 0.25 * m.Vertices[static_cast<std::size_t>(verts[4 * q + k])];
      }
      double best = 1e300;
      for (const auto& j : b.Joints)
      {
        best = std::min(best, glm::distance(c, j));
      }
      EXPECT_LT(best, 1e-4);
    }
  }
}

TEST(TreeGenerator, SingleSquareTwigsOnlyAtLowestLevel)
{
  TreeGeneratorOptions o = SmallOptions();
  o.ChildrenPerBranch = { 8, 8 };
  o.SingleSquareTwigs = true;
  const GeneratedTree tree = GenerateTree(o);
  std::size_t singles = 0, lowest = 0;
  for (const auto& b : tree.Branches)
  {
    if (b.Joints.size() == 1)
    {
      EXPECT_EQ(b.Level, 2);
      EXPECT_GT(b.Widths[0], 0.0);
      ++singles;
    }
    lowest += b.Level == 2 ? 1 : 0;
  }
  EXPECT_GT(singles, 0u);
  EXPECT_LT(singles, lowest / 5);
}

TEST(TreeGenerator, LeavesPerLowestLevelBranch)
{
  TreeGeneratorOptions o = SmallOptions();
  o.Leaves = true;
  const GeneratedTree tree = GenerateTree(o);
  std::size_t lowest = 0;
  for (const auto& b : tree.Branches)
  {
    lowest += b.Level == 2 ? 1 : 0;
  }
  EXPECT_EQ(tree.NumLeaves, lowest);
  ASSERT_EQ(tree.LeafBranch.size(), lowest);
  const MiniObj m = ParseMini(XfrogObjText(tree, o));
  EXPECT_EQ(CountPrefix(m.Groups, "Leaf"), lowest);
  EXPECT_EQ(CountPrefix(m.Other, "usemtl leaf"), lowest);
  EXPECT_EQ(m.FLines, TotalJoints(tree) + lowest);
  for (std::size_t l = 0; l < lowest; ++l)
  {
    const auto& b = tree.Branches[static_cast<std::size_t>(tree.LeafBranch[l])];
    EXPECT_EQ(b.Level, 2);
    const auto& verts = m.KeyVertices.at("Leaf" + std::to_string(l + 1));
    ASSERT_EQ(verts.size(), 4u);
    // just beyond its own branch tip
    glm::dvec3 c(0.0);
    for (const long v : verts)
    {
      c += 0.25 * m.Vertices[static_cast<std::size_t>(v)];
    }
    double length = 0.0;
    for (std::size_t i = 1; i < b.Joints.size(); ++i)
    {
      length += glm::distance(b.Joints[i], b.Joints[i - 1]);
    }
    EXPECT_LT(glm::distance(c, b.Joints.back()), std::max(length, 4.0 * b.Widths[0]));
  }
}

TEST(TreeGenerator, ZUpGrowsAlongZ)
{
  TreeGeneratorOptions o = SmallOptions();
  o.ZUp = true;
  const GeneratedTree tree = GenerateTree(o);
  const glm::dvec3 tip = tree.Branches[0].Joints.back();
  EXPECT_GT(tip.z, 0.8 * o.TrunkLength);
  EXPECT_LT(std::hypot(tip.x, tip.y), 0.3 * o.TrunkLength);
  o.ZUp = false;
  const glm::dvec3 tipY = GenerateTree(o).Branches[0].Joints.back();
  EXPECT_GT(tipY.y, 0.8 * o.TrunkLength);
}

TEST(TreeGenerator, OptionsForBranchCountWithinTwentyPercent)
{
  for (const int levels : { 4, 5 })
  {
    for (const std::size_t target : { 1000u, 10000u, 100000u })
    {
      TreeGeneratorOptions o = OptionsForBranchCount(target, levels);
      EXPECT_EQ(o.Levels, levels);
      EXPECT_NEAR(ExpectedBranchCount(o), static_cast<double>(target), 0.05 * target);
      for (std::uint32_t seed : { 1u, 2u })
      {
        o.Seed = seed;
        const double n = static_cast<double>(GenerateTree(o).Branches.size());
        EXPECT_NEAR(n, static_cast<double>(target), 0.2 * target)
          << "levels " << levels << " seed " << seed;
      }
    }
  }
}

TEST(TreeGenerator, WritesFileAndReportsErrors)
{
  TreeGeneratorOptions o = SmallOptions();
  o.Leaves = true;
  o.DuplicateSomeSquares = true;
  const GeneratedTree tree = GenerateTree(o);
  const std::string expected = XfrogObjText(tree, o);
  std::ostringstream out;
  EXPECT_EQ(WriteXfrogObj(tree, o, out), expected.size());
  EXPECT_EQ(out.str(), expected);

  const std::string path = testing::TempDir() + "treegenerator_test.obj";
  std::string error;
  ASSERT_TRUE(WriteXfrogObjFile(tree, o, path, error)) << error;
  std::ifstream in(path, std::ios::binary);
  const std::string read((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(read, expected);
  std::remove(path.c_str());

  EXPECT_FALSE(WriteXfrogObjFile(tree, o, "/nonexistent-dir/x/tree.obj", error));
  EXPECT_NE(error.find("/nonexistent-dir/x/tree.obj"), std::string::npos);
}

TEST(TreeGenerator, SeveralTreesStandApartEachWithItsOwnTrunk)
{
  TreeGeneratorOptions one;
  one.Seed = 4;
  TreeGeneratorOptions five = one;
  five.Trees = 5;
  const GeneratedTree a = GenerateTree(one), b = GenerateTree(five);
  // The first tree of five is the tree alone: the same random draws.
  ASSERT_GT(b.Branches.size(), a.Branches.size());
  for (std::size_t i = 0; i < a.Branches.size(); ++i)
  {
    ASSERT_EQ(a.Branches[i].Joints, b.Branches[i].Joints) << i;
    EXPECT_EQ(a.Branches[i].Name, b.Branches[i].Name) << i;
    EXPECT_EQ(b.Branches[i].Tree, 0);
  }
  std::vector<glm::dvec3> bases;
  for (std::size_t i = 0; i < b.Branches.size(); ++i)
  {
    const GroundTruthBranch& g = b.Branches[i];
    if (g.Parent < 0)
    {
      EXPECT_EQ(g.Level, 0);
      EXPECT_EQ(g.Tree, static_cast<int>(bases.size()));
      EXPECT_EQ(g.Name, "Trunk" + std::to_string(bases.size() + 1));
      bases.push_back(g.Joints.front());
    }
    else
    {
      ASSERT_LT(g.Parent, static_cast<int>(i));
      EXPECT_EQ(g.Tree, b.Branches[static_cast<std::size_t>(g.Parent)].Tree) << g.Name;
    }
  }
  ASSERT_EQ(bases.size(), 5u);
  // Twice the trunk length apart by default, on the ground plane (y up).
  for (std::size_t i = 0; i < bases.size(); ++i)
  {
    EXPECT_EQ(bases[i].y, 0.0);
    for (std::size_t j = 0; j < i; ++j)
    {
      EXPECT_GE(glm::distance(bases[i], bases[j]), 2.0 * five.TrunkLength - 1e-9);
    }
  }
}
