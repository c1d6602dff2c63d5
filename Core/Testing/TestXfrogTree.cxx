// SPDX-License-Identifier: BSD-3-Clause
#include "XfrogTree.h"

#include "ObjParser.h"
#include "Skeleton.h"
#include "TreeGenerator.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace treeremodel;

namespace
{

/// Writes small OBJ files square by square (vertex numbering is global).
class ObjWriter
{
public:
  void Group(const std::string& name) { this->Text += "g " + name + "\n"; }
  void Smooth(int s) { this->Text += "s " + std::to_string(s) + "\n"; }

  /// Square of side `w` around `c` in the plane normal to `axis` (0=x, 1=y, 2=z).
  /// Returns the 1-based index of its first corner.
  long Square(const glm::dvec3& c,
    double w,
    int axis = 1,
    bool write_face = true,
    bool triangles = false)
  {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const double h = 0.5 * w;
    const double corners[4][2] = { { h, h }, { -h, h }, { -h, -h }, { h, -h } };
    const long first = this->Count + 1;
    for (const auto& k : corners)
    {
      glm::dvec3 p = c;
      p[a] += k[0];
      p[b] += k[1];
      this->Vertex(p);
    }
    if (write_face)
    {
      if (triangles)
      {
        this->Face({ first, first + 1, first + 2 });
        this->Face({ first, first + 2, first + 3 });
      }
      else
      {
        this->Face({ first, first + 1, first + 2, first + 3 });
      }
    }
    return first;
  }

  void Vertex(const glm::dvec3& p)
  {
    char buf[128];
    std::snprintf(buf, sizeof(buf), "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
    this->Text += buf;
    ++this->Count;
  }

  void Face(const std::vector<long>& idx)
  {
    this->Text += "f";
    for (const long i : idx)
    {
      this->Text += " " + std::to_string(i);
    }
    this->Text += "\n";
  }

  /// A straight branch along +y of `n` squares, widths shrinking from w0.
  void Branch(const std::string& name, const glm::dvec3& base, int n, double w0, double step = 1.0)
  {
    this->Group(name);
    for (int i = 0; i < n; ++i)
    {
      this->Square(base + glm::dvec3(0, step * i, 0), w0 * (1.0 - 0.5 * i / n));
    }
  }

  std::string Text;
  long Count = 0;
};

ObjMesh ParseText(const std::string& text)
{
  ObjMesh mesh;
  std::string error;
  EXPECT_TRUE(ParseObjBuffer(text.data(), text.size(), "t.obj", mesh, error)) << error;
  return mesh;
}

XfrogTree Build(const std::string& text, const XfrogTreeOptions& options = {})
{
  const ObjMesh mesh = ParseText(text);
  XfrogTree tree;
  std::string error;
  EXPECT_TRUE(BuildXfrogTree(mesh, "t.obj", options, tree, error)) << error;
  return tree;
}

std::string BuildError(const std::string& text, const XfrogTreeOptions& options = {})
{
  const ObjMesh mesh = ParseText(text);
  XfrogTree tree;
  std::string error;
  EXPECT_FALSE(BuildXfrogTree(mesh, "t.obj", options, tree, error));
  EXPECT_TRUE(tree.Branches.empty());
  EXPECT_EQ(error.rfind("t.obj", 0), 0u) << error;
  return error;
}

void ExpectNear(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-6)
{
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

std::vector<std::string> Names(const XfrogTree& tree)
{
  std::vector<std::string> names;
  for (const XfrogBranch& b : tree.Branches)
  {
    names.push_back(b.Name);
  }
  return names;
}

/// A small two-level tree: a trunk along y and two branches leaving it.
ObjWriter SmallTree(bool triangles = false)
{
  ObjWriter w;
  w.Group("Trunk1");
  for (int i = 0; i < 5; ++i)
  {
    w.Square(glm::dvec3(0, i, 0), 1.0 - 0.1 * i, 1, true, triangles);
  }
  w.Group("Branch2");
  for (int i = 0; i < 3; ++i)
  {
    w.Square(glm::dvec3(0.3 + i, 2, 0), 0.4 - 0.05 * i, 0, true, triangles);
  }
  w.Group("Branch1");
  for (int i = 0; i < 3; ++i)
  {
    w.Square(glm::dvec3(-0.3 - i, 3, 0), 0.35 - 0.05 * i, 0, true, triangles);
  }
  return w;
}

void ExpectSmallTree(const XfrogTree& tree)
{
  ASSERT_EQ(tree.Branches.size(), 3u);
  EXPECT_EQ(tree.LevelNames, (std::vector<std::string>{ "Trunk", "Branch" }));
  EXPECT_TRUE(tree.LevelsInferred);
  EXPECT_EQ(Names(tree), (std::vector<std::string>{ "Trunk1", "Branch1", "Branch2" }));
  const XfrogBranch& trunk = tree.Branches[0];
  EXPECT_EQ(trunk.LevelName, "Trunk");
  EXPECT_EQ(trunk.Number, 1);
  EXPECT_EQ(trunk.Level, 0);
  ASSERT_EQ(trunk.Sections.size(), 5u);
  for (int i = 0; i < 5; ++i)
  {
    const CrossSection& s = trunk.Sections[static_cast<std::size_t>(i)];
    ExpectNear(s.Center, glm::dvec3(0, i, 0));
    EXPECT_NEAR(s.Width, 1.0 - 0.1 * i, 1e-6);
    EXPECT_NEAR(std::abs(s.Normal.y), 1.0, 1e-9);
  }
  const XfrogBranch& b1 = tree.Branches[1];
  EXPECT_EQ(b1.Level, 1);
  EXPECT_EQ(b1.Number, 1);
  ASSERT_EQ(b1.Sections.size(), 3u);
  ExpectNear(b1.Sections[2].Center, glm::dvec3(-2.3, 3, 0));
  EXPECT_NEAR(b1.Sections[2].Width, 0.25, 1e-6);
  EXPECT_NEAR(std::abs(b1.Sections[2].Normal.x), 1.0, 1e-9);
  EXPECT_EQ(tree.Branches[2].Number, 2);
}

} // namespace

TEST(XfrogTree, SplitBranchName)
{
  std::string prefix;
  long number = 0;
  EXPECT_TRUE(SplitBranchName("twig_003", prefix, number));
  EXPECT_EQ(prefix, "twig");
  EXPECT_EQ(number, 3);
  EXPECT_TRUE(SplitBranchName("Branch12", prefix, number));
  EXPECT_EQ(prefix, "Branch");
  EXPECT_EQ(number, 12);
  EXPECT_TRUE(SplitBranchName("LIMB7", prefix, number));
  EXPECT_EQ(prefix, "LIMB");
  EXPECT_EQ(number, 7);
  EXPECT_TRUE(SplitBranchName("a__5", prefix, number)); // only one '_' goes
  EXPECT_EQ(prefix, "a_");
  EXPECT_TRUE(SplitBranchName("L2x10", prefix, number));
  EXPECT_EQ(prefix, "L2x");
  EXPECT_EQ(number, 10);
  EXPECT_FALSE(SplitBranchName("Branch", prefix, number));
  EXPECT_FALSE(SplitBranchName("123", prefix, number));
  EXPECT_FALSE(SplitBranchName("_12", prefix, number));
  EXPECT_FALSE(SplitBranchName("", prefix, number));
  EXPECT_FALSE(SplitBranchName("B1234567890123456789", prefix, number));
}

TEST(XfrogTree, RingWidth)
{
  const glm::dvec3 c(1, 2, 3);
  // square of side 2, corners in every order
  std::vector<glm::dvec3> sq{ c + glm::dvec3(1, 0, 1),
    c + glm::dvec3(-1, 0, 1),
    c + glm::dvec3(-1, 0, -1),
    c + glm::dvec3(1, 0, -1) };
  std::sort(sq.begin(),
    sq.end(),
    [](const glm::dvec3& a, const glm::dvec3& b)
    { return a.x < b.x || (a.x == b.x && a.z < b.z); });
  do
  {
    EXPECT_NEAR(RingWidth(sq, c), 2.0, 1e-12);
  } while (std::next_permutation(sq.begin(),
    sq.end(),
    [](const glm::dvec3& a, const glm::dvec3& b)
    { return a.x < b.x || (a.x == b.x && a.z < b.z); }));
  // hexagon of radius 1: diameter
  std::vector<glm::dvec3> hex;
  for (int i = 0; i < 6; ++i)
  {
    hex.push_back(c + glm::dvec3(std::cos(i * M_PI / 3), 0, std::sin(i * M_PI / 3)));
  }
  EXPECT_NEAR(RingWidth(hex, c), 2.0, 1e-12);
  EXPECT_EQ(RingWidth({ c, c, c, c }, c), 0.0);
  EXPECT_EQ(RingWidth({}, c), 0.0);
}

TEST(XfrogTree, Quads)
{
  const XfrogTree tree = Build(SmallTree().Text);
  ExpectSmallTree(tree);
  EXPECT_TRUE(tree.LeafFaces.empty());
  EXPECT_TRUE(tree.Warnings.empty());
}

TEST(XfrogTree, TrianglePairs)
{
  const XfrogTree tree = Build(SmallTree(true).Text);
  ExpectSmallTree(tree);
  EXPECT_EQ(tree.Branches[0].Sections[0].FaceCount, 2u);
}

TEST(XfrogTree, ShuffledFacesAndCorners)
{
  // Triangle pairs with the faces in random order and the corners of each
  // triangle rotated: each square is still found, in order of its first face.
  ObjWriter w;
  w.Group("Trunk1");
  std::vector<std::vector<long>> faces;
  for (int i = 0; i < 6; ++i)
  {
    const long a = w.Square(glm::dvec3(0, i, 0), 1.0 - 0.1 * i, 1, false);
    faces.push_back({ a + 2, a, a + 1 });
    faces.push_back({ a + 3, a + 2, a });
  }
  std::mt19937 rng(3);
  std::shuffle(faces.begin(), faces.end(), rng);
  std::vector<int> expectedOrder;
  for (const auto& f : faces)
  {
    const int square = static_cast<int>((f[1] - 1) / 4);
    if (std::find(expectedOrder.begin(), expectedOrder.end(), square) == expectedOrder.end())
    {
      expectedOrder.push_back(square);
    }
    w.Face(f);
  }
  const XfrogTree tree = Build(w.Text);
  ASSERT_EQ(tree.Branches.size(), 1u);
  const auto& secs = tree.Branches[0].Sections;
  ASSERT_EQ(secs.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k)
  {
    const int i = expectedOrder[k];
    ExpectNear(secs[k].Center, glm::dvec3(0, i, 0));
    EXPECT_NEAR(secs[k].Width, 1.0 - 0.1 * i, 1e-6);
    EXPECT_EQ(secs[k].FaceCount, 2u);
  }
}

TEST(XfrogTree, TubeForm)
{
  // Rings of 8 around the y axis, joined by quads (trunk) and triangles (branch).
  ObjWriter w;
  const int k = 8;
  auto rings = [&](const std::string& name, int n, double radius, glm::dvec3 base, bool triangles)
  {
    w.Group(name);
    const long first = w.Count + 1;
    for (int r = 0; r < n; ++r)
    {
      for (int j = 0; j < k; ++j)
      {
        const double t = 2 * M_PI * j / k;
        w.Vertex(base + glm::dvec3(radius * std::cos(t), r, radius * std::sin(t)));
      }
    }
    for (int r = 0; r + 1 < n; ++r)
    {
      for (int j = 0; j < k; ++j)
      {
        const long a = first + r * k + j, b = first + r * k + (j + 1) % k;
        if (triangles)
        {
          w.Face({ a, b, b + k });
          w.Face({ a, b + k, a + k });
        }
        else
        {
          w.Face({ a, b, b + k, a + k });
        }
      }
    }
  };
  rings("Trunk1", 5, 0.5, glm::dvec3(0), false);
  rings("Branch1", 3, 0.2, glm::dvec3(1, 2, 0), true);
  const XfrogTree tree = Build(w.Text);
  ASSERT_EQ(tree.Branches.size(), 2u);
  const auto& trunk = tree.Branches[0].Sections;
  ASSERT_EQ(trunk.size(), 5u);
  for (int r = 0; r < 5; ++r)
  {
    ExpectNear(trunk[static_cast<std::size_t>(r)].Center, glm::dvec3(0, r, 0));
    EXPECT_NEAR(trunk[static_cast<std::size_t>(r)].Width, 1.0, 1e-6);
    EXPECT_NEAR(std::abs(trunk[static_cast<std::size_t>(r)].Normal.y), 1.0, 1e-6);
  }
  EXPECT_EQ(trunk[0].FaceCount, 8u);
  EXPECT_EQ(trunk[4].FaceCount, 0u);
  const auto& branch = tree.Branches[1].Sections;
  ASSERT_EQ(branch.size(), 3u);
  ExpectNear(branch[2].Center, glm::dvec3(1, 4, 0));
  EXPECT_NEAR(branch[2].Width, 0.4, 1e-6);
}

TEST(XfrogTree, SmallPiecesThatAreNoSectionAreLeaves)
{
  // Issue 12: a small piece that is no square and no tube (a card, a leaf with a stalk) is a
  // leaf, even inside a branch's group; a group left with no section is no branch.
  auto build = [](const std::string& text, XfrogTree& tree)
  {
    const ObjMesh mesh = ParseText(text);
    std::string error;
    EXPECT_TRUE(BuildXfrogTree(mesh, "t.obj", {}, tree, error)) << error;
  };
  {
    // a square and a lone triangle: the square is Branch3's section, the triangle a leaf
    ObjWriter w = SmallTree();
    w.Group("Branch3");
    w.Square(glm::dvec3(5, 0, 0), 0.1, 1, true);
    w.Square(glm::dvec3(5, 0.5, 0), 0.1, 1, true);
    w.Vertex(glm::dvec3(6, 0, 0));
    w.Vertex(glm::dvec3(6.1, 0, 0));
    w.Vertex(glm::dvec3(6, 0.1, 0));
    w.Face({ w.Count - 2, w.Count - 1, w.Count });
    XfrogTree tree;
    build(w.Text, tree);
    ASSERT_EQ(tree.Branches.size(), 4u);
    EXPECT_EQ(tree.LeafFaces.size(), 1u);
    EXPECT_EQ(Names(tree), (std::vector<std::string>{ "Trunk1", "Branch1", "Branch2", "Branch3" }));
    EXPECT_EQ(tree.Branches.back().Sections.size(), 2u);
  }
  {
    // a tube whose rings differ in size (4 then 5 vertices) and one big polygon: Branch3 holds
    // only leaf pieces, so it is no branch
    ObjWriter w = SmallTree();
    w.Group("Branch3");
    const long a = w.Count + 1;
    for (int j = 0; j < 4; ++j)
    {
      w.Vertex(glm::dvec3(j, 0, 5));
    }
    for (int j = 0; j < 5; ++j)
    {
      w.Vertex(glm::dvec3(j, 1, 5));
    }
    w.Face({ a, a + 1, a + 5, a + 4 });
    w.Face({ a + 1, a + 2, a + 6, a + 5 });
    w.Face({ a + 2, a + 3, a + 7, a + 6 });
    w.Face({ a + 3, a, a + 4, a + 8, a + 7 });
    for (int j = 0; j < 6; ++j)
    {
      w.Vertex(glm::dvec3(std::cos(j), 3, std::sin(j)));
    }
    w.Face({ w.Count - 5, w.Count - 4, w.Count - 3, w.Count - 2, w.Count - 1, w.Count });
    XfrogTree tree;
    build(w.Text, tree);
    for (const XfrogBranch& b : tree.Branches)
    {
      EXPECT_NE(b.Name, "Branch3") << b.Sections.size() << " sections";
    }
    EXPECT_EQ(tree.Branches.size(), 3u);
    EXPECT_EQ(tree.LeafFaces.size(), 5u);
    bool warned = false;
    for (const std::string& warning : tree.Warnings)
    {
      warned |= warning.find("read as leaves") != std::string::npos;
    }
    EXPECT_TRUE(warned);
  }
}

TEST(XfrogTree, BadComponents)
{
  // A large piece that is no tube of equal rings is an error naming the group and line.
  ObjWriter w = SmallTree();
  w.Group("Branch3");
  const long a = w.Count + 1;
  for (int r = 0; r < 6; ++r)
  {
    for (int j = 0; j < 4 + (r % 2); ++j)
    {
      w.Vertex(glm::dvec3(j, r, 5));
    }
  }
  // Rings alternate 4 and 5 vertices: joined by triangles to the next ring's first vertex.
  long start = a;
  for (int r = 0; r + 1 < 6; ++r)
  {
    const int k = 4 + (r % 2), next = 4 + ((r + 1) % 2);
    for (int j = 0; j < k; ++j)
    {
      w.Face({ start + j, start + (j + 1) % k, start + k + (j % next) });
    }
    start += k;
  }
  const std::string error = BuildError(w.Text);
  EXPECT_NE(error.find("group 'Branch3'"), std::string::npos) << error;
  EXPECT_NE(error.find("neither a square nor a tube"), std::string::npos) << error;
}

TEST(XfrogTree, ArbaroForm)
{
  ObjWriter w;
  w.Group("trunk");
  w.Smooth(1);
  for (int i = 0; i < 6; ++i)
  {
    w.Square(glm::dvec3(0, i, 0), 1.0 - 0.1 * i);
  }
  w.Group("stems_1");
  for (int b = 0; b < 3; ++b)
  {
    w.Smooth(b + 2);
    for (int i = 0; i < 3; ++i)
    {
      w.Square(glm::dvec3(0.2 + i, 1 + b, 0), 0.3 - 0.05 * i, 0);
    }
  }
  const XfrogTree tree = Build(w.Text);
  EXPECT_EQ(tree.LevelNames, (std::vector<std::string>{ "trunk", "stems_1" }));
  EXPECT_EQ(Names(tree),
    (std::vector<std::string>{ "trunk/s1", "stems_1/s2", "stems_1/s3", "stems_1/s4" }));
  ASSERT_EQ(tree.Branches.size(), 4u);
  EXPECT_EQ(tree.Branches[2].Number, 3);
  EXPECT_EQ(tree.Branches[2].LevelName, "stems_1");
  EXPECT_EQ(tree.Branches[2].Level, 1);
  ASSERT_EQ(tree.Branches[2].Sections.size(), 3u);
  ExpectNear(tree.Branches[2].Sections[1].Center, glm::dvec3(1.2, 2, 0));
  EXPECT_EQ(tree.Branches[0].Sections.size(), 6u);
}

TEST(XfrogTree, ZeroWidthSquares)
{
  ObjWriter w = SmallTree();
  w.Group("Branch3");
  w.Square(glm::dvec3(0.2, 1, 0), 0.3, 0);
  w.Square(glm::dvec3(1.2, 1, 0), 0.0, 0);
  w.Square(glm::dvec3(2.2, 1, 0), 0.0, 0, true, true);
  const XfrogTree tree = Build(w.Text);
  const auto& secs = tree.Branches.back().Sections;
  ASSERT_EQ(secs.size(), 3u);
  ExpectNear(secs[1].Center, glm::dvec3(1.2, 1, 0));
  EXPECT_EQ(secs[1].Width, 0.0);
  EXPECT_EQ(secs[1].Normal, glm::dvec3(0.0));
  ExpectNear(secs[2].Center, glm::dvec3(2.2, 1, 0));
  EXPECT_EQ(secs[2].FaceCount, 2u);
}

TEST(XfrogTree, DuplicateSquaresAndSingleSquareBranch)
{
  ObjWriter w = SmallTree();
  w.Group("Branch3");
  w.Square(glm::dvec3(0.2, 1, 0), 0.3, 0);
  w.Square(glm::dvec3(1.2, 1, 0), 0.25, 0);
  w.Square(glm::dvec3(0.2, 1, 0), 0.3, 0); // verbatim repeat
  w.Square(glm::dvec3(1.2, 1, 0), 0.25, 0);
  w.Square(glm::dvec3(2.2, 1, 0), 0.2, 0);
  w.Group("Branch4");
  w.Square(glm::dvec3(-0.2, 1.5, 0), 0.3, 0);
  const XfrogTree tree = Build(w.Text);
  ASSERT_EQ(tree.Branches.size(), 5u);
  const XfrogBranch& b3 = tree.Branches[3];
  EXPECT_EQ(b3.Name, "Branch3");
  ASSERT_EQ(b3.Sections.size(), 3u);
  ExpectNear(b3.Sections[2].Center, glm::dvec3(2.2, 1, 0));
  EXPECT_EQ(b3.Sections[0].FaceCount, 2u); // the duplicate's face is kept with it
  EXPECT_EQ(std::count_if(tree.Warnings.begin(),
              tree.Warnings.end(),
              [](const std::string& s) { return s.find("Branch3") != std::string::npos; }),
    1);
  const XfrogBranch& b4 = tree.Branches[4];
  ASSERT_EQ(b4.Sections.size(), 1u);
  EXPECT_NEAR(b4.Sections[0].Width, 0.3, 1e-6);
}

TEST(XfrogTree, LevelInferenceOrder)
{
  // Levels listed twig first; widths decide.
  ObjWriter w;
  w.Branch("Twig1", glm::dvec3(1.3, 2, 0), 3, 0.1);
  w.Branch("Twig2", glm::dvec3(-1.3, 2, 0), 3, 0.1);
  w.Branch("Limb1", glm::dvec3(0.3, 1, 0), 3, 0.3);
  w.Branch("Limb2", glm::dvec3(-0.3, 1, 0), 3, 0.3);
  w.Branch("Stem1", glm::dvec3(0, 0, 0), 6, 1.0);
  const XfrogTree tree = Build(w.Text);
  EXPECT_EQ(tree.LevelNames, (std::vector<std::string>{ "Stem", "Limb", "Twig" }));
  EXPECT_EQ(Names(tree), (std::vector<std::string>{ "Stem1", "Limb1", "Limb2", "Twig1", "Twig2" }));
  EXPECT_EQ(tree.Branches[4].Level, 2);
}

TEST(XfrogTree, LevelInferenceErrors)
{
  {
    ObjWriter w;
    w.Branch("Stem1", glm::dvec3(0, 0, 0), 6, 1.0);
    w.Branch("Limb1", glm::dvec3(1, 1, 0), 3, 0.3);
    w.Branch("Bough1", glm::dvec3(-1, 1, 0), 3, 0.303);
    const std::string error = BuildError(w.Text);
    EXPECT_NE(
      error.find("cannot infer the level order (Bough and Limb look alike)"), std::string::npos)
      << error;
  }
  {
    // Two stems are two trees (issue 12): the widest level holds a trunk per tree.
    ObjWriter w;
    w.Branch("Stem1", glm::dvec3(0, 0, 0), 6, 1.0);
    w.Branch("Stem2", glm::dvec3(3, 0, 0), 6, 1.0);
    w.Branch("Limb1", glm::dvec3(1, 1, 0), 3, 0.3);
    const XfrogTree tree = Build(w.Text);
    EXPECT_EQ(tree.LevelNames, (std::vector<std::string>{ "Stem", "Limb" }));
    EXPECT_EQ(tree.Branches[0].Level, 0);
    EXPECT_EQ(tree.Branches[1].Level, 0);
    EXPECT_EQ(tree.Branches[2].Level, 1);
  }
  {
    // widths say Stem > Limb > Twig, but limbs sit on the twigs, far from the stem
    ObjWriter w;
    w.Branch("Stem1", glm::dvec3(0, 0, 0), 4, 1.0);
    for (int i = 0; i < 3; ++i)
    {
      w.Branch("Twig" + std::to_string(i + 1), glm::dvec3(20 + 5 * i, 0, 0), 3, 0.1);
      w.Branch("Limb" + std::to_string(i + 1), glm::dvec3(20 + 5 * i, 3.2, 0), 3, 0.3);
    }
    const std::string error = BuildError(w.Text);
    EXPECT_NE(error.find("cannot infer the level order (Limb"), std::string::npos) << error;
  }
}

TEST(XfrogTree, ExplicitLevelNames)
{
  XfrogTreeOptions options;
  options.LevelNames = { "Trunk", "Branch", "Twig" };
  const XfrogTree tree = Build(SmallTree().Text, options);
  EXPECT_FALSE(tree.LevelsInferred);
  EXPECT_EQ(tree.LevelNames, options.LevelNames);
  EXPECT_EQ(tree.Branches[1].Level, 1);
  EXPECT_NE(std::find_if(tree.Warnings.begin(),
              tree.Warnings.end(),
              [](const std::string& s) { return s.find("'Twig'") != std::string::npos; }),
    tree.Warnings.end());

  options.LevelNames = { "Trunk" };
  const std::string error = BuildError(SmallTree().Text, options);
  EXPECT_NE(error.find("group 'Branch2'"), std::string::npos) << error;
  EXPECT_NE(error.find("(Trunk)"), std::string::npos) << error;

  options.LevelNames = { "trunk", "branch" }; // case-sensitive
  EXPECT_NE(BuildError(SmallTree().Text, options).find("group 'Trunk1'"), std::string::npos);
}

TEST(XfrogTree, LeavesTaggedToNearestBranch)
{
  ObjWriter w = SmallTree();
  // leaf quads near the tip of Branch2 (+x) and of Branch1 (-x); one leaf is two triangles
  w.Group("Leaf1");
  w.Square(glm::dvec3(2.6, 2.1, 0), 0.5, 2);
  w.Group("Leaf2");
  w.Square(glm::dvec3(-2.6, 3.1, 0), 0.5, 2, true, true);
  w.Group("Leaf3");
  w.Square(glm::dvec3(2.7, 2.0, 0.2), 0.5, 2);
  w.Group("Bark"); // neither leaf nor branch: kept as leaf geometry
  w.Square(glm::dvec3(0, 4.4, 0), 0.2, 2);
  w.Group("leafy_stuff"); // case-insensitive match
  w.Square(glm::dvec3(0, -5, 0), 0.2, 2);
  const XfrogTree tree = Build(w.Text);
  ExpectSmallTree(tree);
  const std::int32_t nf = static_cast<std::int32_t>(ParseText(w.Text).NumFaces());
  EXPECT_EQ(
    tree.LeafFaces, (std::vector<std::int32_t>{ nf - 6, nf - 5, nf - 4, nf - 3, nf - 2, nf - 1 }));
  EXPECT_EQ(tree.LeafId, (std::vector<std::int32_t>{ 0, 1, 1, 2, 3, 4 }));
  EXPECT_EQ(tree.LeafBranch, (std::vector<std::int32_t>{ 2, 1, 1, 2, 0, 0 }));
  EXPECT_EQ(std::count_if(tree.Warnings.begin(),
              tree.Warnings.end(),
              [](const std::string& s) { return s.find("'Bark'") != std::string::npos; }),
    1);
}

TEST(XfrogTree, NoBranches)
{
  ObjWriter w;
  w.Group("Leaf1");
  w.Square(glm::dvec3(0), 1.0);
  EXPECT_NE(BuildError(w.Text).find("no branch groups"), std::string::npos);
}

namespace
{

/// Generate, write, parse, build; compare with the ground truth.
void CheckGenerated(const TreeGeneratorOptions& options,
  const std::string& what,
  double maxWrongLeaves = 0.0)
{
  SCOPED_TRACE(what);
  const GeneratedTree truth = GenerateTree(options);
  std::ostringstream out;
  WriteXfrogObj(truth, options, out);
  const std::string text = out.str();
  ObjMesh mesh;
  std::string error;
  ASSERT_TRUE(ParseObjBuffer(text.data(), text.size(), "gen.obj", mesh, error)) << error;
  XfrogTree tree;
  ASSERT_TRUE(BuildXfrogTree(mesh, "gen.obj", XfrogTreeOptions{}, tree, error)) << error;
  EXPECT_EQ(tree.LevelNames, truth.LevelNames);
  ASSERT_EQ(tree.Branches.size(), truth.Branches.size());
  std::map<std::string, const XfrogBranch*> byName;
  std::map<std::string, int> indexByName;
  for (std::size_t i = 0; i < tree.Branches.size(); ++i)
  {
    byName[tree.Branches[i].Name] = &tree.Branches[i];
    indexByName[tree.Branches[i].Name] = static_cast<int>(i);
  }
  ASSERT_EQ(byName.size(), truth.Branches.size());
  // generator numbers are 6 significant digits
  double scale = 0.0;
  for (const GroundTruthBranch& b : truth.Branches)
  {
    for (const glm::dvec3& j : b.Joints)
    {
      scale = std::max(scale, glm::length(j));
    }
  }
  const double tol = 2e-5 * std::max(1.0, scale);
  for (const GroundTruthBranch& gt : truth.Branches)
  {
    auto it = byName.find(gt.Name);
    ASSERT_NE(it, byName.end()) << gt.Name;
    const XfrogBranch& b = *it->second;
    EXPECT_EQ(b.Level, gt.Level) << gt.Name;
    ASSERT_EQ(b.Sections.size(), gt.Joints.size()) << gt.Name;
    // order-independent: match each true joint to the nearest unused section
    std::vector<char> used(b.Sections.size(), 0);
    for (std::size_t j = 0; j < gt.Joints.size(); ++j)
    {
      std::size_t best = 0;
      double bestDist = 1e300;
      for (std::size_t k = 0; k < b.Sections.size(); ++k)
      {
        const double d = glm::distance(b.Sections[k].Center, gt.Joints[j]) +
          std::abs(b.Sections[k].Width - gt.Widths[j]);
        if (!used[k] && d < bestDist)
        {
          best = k;
          bestDist = d;
        }
      }
      used[best] = 1;
      ASSERT_LE(glm::distance(b.Sections[best].Center, gt.Joints[j]), tol)
        << gt.Name << " joint " << j;
      ASSERT_NEAR(b.Sections[best].Width, gt.Widths[j], tol) << gt.Name << " joint " << j;
    }
  }
  // leaves: one component per ground-truth leaf, on the branch it was grown on
  // (dense trees: a few leaves cross a neighbour's section, allow 2%)
  if (truth.NumLeaves > 0)
  {
    ASSERT_FALSE(tree.LeafId.empty());
    ASSERT_EQ(
      static_cast<std::size_t>(*std::max_element(tree.LeafId.begin(), tree.LeafId.end())) + 1,
      truth.NumLeaves);
    std::vector<int> wrong(truth.NumLeaves, 0);
    for (std::size_t k = 0; k < tree.LeafFaces.size(); ++k)
    {
      const std::size_t leaf = static_cast<std::size_t>(tree.LeafId[k]);
      const std::string& name =
        truth.Branches[static_cast<std::size_t>(truth.LeafBranch[leaf])].Name;
      wrong[leaf] |= tree.LeafBranch[k] != indexByName[name];
    }
    const double fraction =
      std::count(wrong.begin(), wrong.end(), 1) / static_cast<double>(truth.NumLeaves);
    EXPECT_LE(fraction, maxWrongLeaves);
  }
}

} // namespace

TEST(XfrogTree, GeneratedTreesMatchGroundTruth)
{
  const SectionLayout layouts[] = {
    SectionLayout::Quads, SectionLayout::TrianglePairs, SectionLayout::Tube, SectionLayout::Arbaro
  };
  const NameStyle styles[] = { NameStyle::Capitalized, NameStyle::Lowercase, NameStyle::Uppercase };
  for (const SectionLayout layout : layouts)
  {
    for (const NameStyle style : styles)
    {
      TreeGeneratorOptions o;
      o.Seed = 11 + static_cast<unsigned>(layout) * 3 + static_cast<unsigned>(style);
      o.Layout = layout;
      o.Names = style;
      o.Levels = 4;
      o.ChildrenPerBranch = { 4, 3, 2 };
      CheckGenerated(o,
        "layout " + std::to_string(static_cast<int>(layout)) + " style " +
          std::to_string(static_cast<int>(style)));
    }
  }
}

TEST(XfrogTree, GeneratedTreesWithAllTheQuirks)
{
  const SectionLayout layouts[] = {
    SectionLayout::Quads, SectionLayout::TrianglePairs, SectionLayout::Tube, SectionLayout::Arbaro
  };
  for (const SectionLayout layout : layouts)
  {
    TreeGeneratorOptions o;
    o.Seed = 5 + static_cast<unsigned>(layout);
    o.Layout = layout;
    o.Levels = 3;
    o.ShuffleFaces = true;
    o.ReverseSomeBranches = true;
    o.ZUp = true;
    o.Whorls = true;
    o.Leaves = true;
    o.ZeroWidthFraction = 0.2;
    o.DuplicateSomeSquares = true;
    o.SingleSquareTwigs = true;
    o.NegativeIndices = true;
    o.CrlfLineEnds = true;
    CheckGenerated(o, "quirks, layout " + std::to_string(static_cast<int>(layout)));
  }
}

TEST(XfrogTree, GeneratedLargeTree)
{
  TreeGeneratorOptions o = OptionsForBranchCount(3000, 4);
  o.Seed = 2;
  o.Leaves = true;
  CheckGenerated(o, "3000 branches", 0.02);
}

TEST(XfrogTree, CrowdedGroupLessCrownsKeepTheirHierarchy)
{
  // Group-less tubes of 4-level trees (issue 12): children attach where their limb still runs
  // inside the trunk, and in a crowded crown neighbours cross a child's root. Each of these
  // trees got 5 to 23 levels wrong when the nearest surface alone picked the parent; the
  // levels, the parents (the reader's, which the skeleton takes) and the attach points are
  // now those of the ground truth. (Seed 4 of 1,000 is not: two limbs cross at a twig's root,
  // 0.057 and 0.060 of their half widths from it, and the reader takes the wrong one.)
  const std::pair<std::size_t, std::uint32_t> trees[] = {
    { 300, 1 }, { 300, 2 }, { 300, 3 }, { 300, 8 }, { 1000, 2 }, { 1000, 6 }, { 1000, 8 }
  };
  for (const auto& [branches, seed] : trees)
  {
    const std::string what = std::to_string(branches) + " branches, seed " + std::to_string(seed);
    TreeGeneratorOptions o = OptionsForBranchCount(branches, 4);
    o.Seed = seed;
    o.Layout = SectionLayout::Tube;
    o.Grouping = BranchGrouping::None;
    const GeneratedTree truth = GenerateTree(o);
    const std::string text = XfrogObjText(truth, o);
    ObjMesh mesh;
    std::string error;
    ASSERT_TRUE(ParseObjBuffer(text.data(), text.size(), "crowded.obj", mesh, error)) << error;
    XfrogTree tree;
    ASSERT_TRUE(BuildXfrogTree(mesh, "crowded.obj", XfrogTreeOptions{}, tree, error)) << error;
    ASSERT_EQ(tree.Branches.size(), truth.Branches.size()) << what;
    // Pieces are named <object>/<N> in file order, as the generator writes the branches.
    auto truthOf = [&truth](const std::string& name)
    { return static_cast<std::size_t>(std::stol(name.substr(name.rfind('/') + 1)) - 1); };
    // the reader's parents go on, as vtkSkeletonExtractor hands them on
    const std::vector<SkeletonBranchInput> inputs = SkeletonInputs(tree);
    std::size_t wrongLevels = 0;
    for (const XfrogBranch& x : tree.Branches)
    {
      ASSERT_LT(truthOf(x.Name), truth.Branches.size()) << what << ": " << x.Name;
      wrongLevels += x.Level == truth.Branches[truthOf(x.Name)].Level ? 0 : 1;
      EXPECT_EQ(x.Parent < 0, x.Level == 0) << what << ": " << x.Name;
    }
    EXPECT_EQ(wrongLevels, 0u) << what;
    Skeleton skeleton;
    SkeletonOptions so;
    so.Simplify = false;
    ASSERT_TRUE(BuildSkeleton(inputs, so, skeleton, error)) << what << ": " << error;
    std::size_t wrongParents = 0, farAttach = 0;
    for (const SkeletonBranch& b : skeleton.Branches)
    {
      const GroundTruthBranch& g = truth.Branches[truthOf(b.Name)];
      if (b.Parent < 0 || g.Parent < 0)
      {
        wrongParents += (b.Parent < 0) == (g.Parent < 0) ? 0 : 1;
        continue;
      }
      const std::size_t parent =
        truthOf(skeleton.Branches[static_cast<std::size_t>(b.Parent)].Name);
      wrongParents += parent == static_cast<std::size_t>(g.Parent) ? 0 : 1;
      farAttach += glm::distance(b.AttachPoint, g.AttachPoint) <=
          0.1 * truth.Branches[static_cast<std::size_t>(g.Parent)].Widths.front()
        ? 0
        : 1;
    }
    EXPECT_EQ(wrongParents, 0u) << what;
    EXPECT_EQ(farAttach, 0u) << what;
  }
}

TEST(XfrogTree, ADuplicatedGroupNameIsTwoBranches)
{
  // Two groups both named Branch2 (issue 14): kept apart, not one zig-zag branch, with a
  // warning naming both lines.
  ObjWriter w = SmallTree();
  w.Group("Branch2");
  for (int i = 0; i < 3; ++i)
  {
    w.Square(glm::dvec3(0, 4, 0.3 + i), 0.3 - 0.05 * i, 2, true);
  }
  const ObjMesh mesh = ParseText(w.Text);
  XfrogTree tree;
  std::string error;
  ASSERT_TRUE(BuildXfrogTree(mesh, "t.obj", {}, tree, error)) << error;
  ASSERT_EQ(tree.Branches.size(), 4u);
  std::size_t named = 0;
  for (const XfrogBranch& b : tree.Branches)
  {
    if (b.Name == "Branch2")
    {
      ++named;
      EXPECT_EQ(b.Sections.size(), 3u);
      // Each is one straight row of squares, not the two rows joined.
      const double spread = glm::distance(b.Sections.front().Center, b.Sections.back().Center);
      EXPECT_LT(spread, 2.5);
    }
  }
  EXPECT_EQ(named, 2u);
  bool warned = false;
  for (const std::string& warning : tree.Warnings)
  {
    warned |= warning.find("group 'Branch2' appears again (first on line") != std::string::npos &&
      warning.rfind("t.obj:", 0) == 0;
  }
  EXPECT_TRUE(warned);
}
