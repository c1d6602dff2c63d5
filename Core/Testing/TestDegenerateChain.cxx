// SPDX-License-Identifier: BSD-3-Clause
// Degenerate geometry through the whole chain (issue #7): OBJ text -> ParseObjBuffer ->
// BuildXfrogTree -> BuildSkeleton -> WrapSkeleton -> skin weights -> CPU refinement, as the
// filters run it. Every case either works (one connected, manifold surface open only at the
// trunk base, weights summing to 1, every output finite, in float too) or fails with an error
// naming the file and line, or the branch, and leaves that stage's output empty.
#include "BranchWrapper.h"
#include "ChainTestUtilities.h"
#include "ObjParser.h"
#include "Skeleton.h"
#include "SkinWeights.h"
#include "TreeGenerator.h"
#include "TreeRefinement.h"
#include "XfrogTree.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <set>
#include <string>
#include <vector>

using glm::dvec3;
using namespace treeremodel;

namespace
{

constexpr double FloatMax = static_cast<double>(std::numeric_limits<float>::max());

struct ChainOptions
{
  std::vector<std::string> LevelNames; ///< empty: inferred
  bool Simplify = true;
  WidthModel Widths = WidthModel::Expression1;
  int Threads = 1; ///< parse, skeleton, wrapper, weights, refinement
  bool Refine = true;
};

struct ChainResult
{
  std::string Stage; ///< "parse", "tree", "skeleton", "wrap", "refine" (stopped there) or "done"
  std::string Error;
  XfrogTree Tree;
  Skeleton Skel;
  WrappedMesh Mesh;
  SkinWeights Weights;
  RefinementResult Refined;
};

/// The branch table as vtkSkeletonExtractor builds it from the reader's section tables.
std::vector<SkeletonBranchInput> InputsOf(const XfrogTree& tree)
{
  std::vector<SkeletonBranchInput> branches(tree.Branches.size());
  for (std::size_t b = 0; b < tree.Branches.size(); ++b)
  {
    const XfrogBranch& in = tree.Branches[b];
    branches[b].Name = in.Name;
    branches[b].Level = in.Level;
    for (const CrossSection& s : in.Sections)
    {
      branches[b].Joints.push_back(s.Center);
      branches[b].Widths.push_back(s.Width);
    }
    if (!in.Sections.empty())
    {
      branches[b].Normal = in.Sections.front().Normal;
    }
  }
  return branches;
}

void RunFromInputs(const std::vector<SkeletonBranchInput>& inputs,
  const ChainOptions& options,
  ChainResult& r)
{
  SkeletonOptions so;
  so.Simplify = options.Simplify;
  so.NumThreads = options.Threads;
  if (!BuildSkeleton(inputs, so, r.Skel, r.Error))
  {
    r.Stage = "skeleton";
    return;
  }
  BranchWrapperOptions wo;
  wo.Widths = options.Widths;
  wo.NumberOfThreads = options.Threads;
  if (!WrapSkeleton(r.Skel, wo, r.Mesh, r.Error))
  {
    r.Stage = "wrap";
    return;
  }
  r.Weights = ComputeSkinWeights(r.Mesh, options.Threads);
  if (options.Refine)
  {
    // A view from 1.5 tree sizes away, where the base mesh is refined (levels above 1).
    dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (const dvec3& p : r.Mesh.Points)
    {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    RefinementParameters p;
    p.CameraPosition = 0.5 * lo + 0.5 * hi + 0.75 * (hi - lo) * dvec3(1.0, 0.3, 1.0);
    r.Refined = RefineTree(RefinementInputOf(r.Skel, r.Mesh, r.Weights),
      p,
      static_cast<unsigned>(std::max(1, options.Threads)));
    if (!r.Refined.Error.empty())
    {
      r.Stage = "refine";
      r.Error = r.Refined.Error;
      return;
    }
  }
  r.Stage = "done";
}

ChainResult RunChain(const std::string& text, const std::string& name, const ChainOptions& options)
{
  ChainResult r;
  ObjMesh obj;
  ObjParseOptions po;
  po.NumThreads = options.Threads;
  if (!ParseObjBuffer(text.data(), text.size(), name, obj, r.Error, po))
  {
    r.Stage = "parse";
    return r;
  }
  XfrogTreeOptions to;
  to.LevelNames = options.LevelNames;
  if (!BuildXfrogTree(obj, name, to, r.Tree, r.Error))
  {
    r.Stage = "tree";
    return r;
  }
  RunFromInputs(InputsOf(r.Tree), options, r);
  return r;
}

double Diagonal(const std::vector<dvec3>& points)
{
  dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const dvec3& p : points)
  {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  return glm::distance(lo, hi);
}

bool Finite(const dvec3& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
bool FiniteInFloat(const dvec3& p)
{
  return Finite(p) && std::abs(p.x) <= FloatMax && std::abs(p.y) <= FloatMax &&
    std::abs(p.z) <= FloatMax;
}

/// `zeroNormals`: refined normals may be zero (not NaN) where float collapsed a base triangle.
void ExpectWorks(const ChainResult& r, const std::string& what, bool zeroNormals = false)
{
  ASSERT_EQ(r.Stage, "done") << what << ": " << r.Error;
  const WrappedMesh& m = r.Mesh;
  ASSERT_FALSE(m.Points.empty()) << what;
  ASSERT_FALSE(m.Triangles.empty()) << what;
  std::size_t notFinite = 0;
  for (const dvec3& p : m.Points)
  {
    notFinite += FiniteInFloat(p) ? 0 : 1; // VTK and the GPU get them as float
  }
  EXPECT_EQ(notFinite, 0u) << what << ": mesh points not finite (in float)";
  for (const Bone& b : r.Skel.Bones)
  {
    EXPECT_TRUE(FiniteInFloat(b.Start) && FiniteInFloat(b.End)) << what;
    EXPECT_TRUE(std::isfinite(b.Length) && std::isfinite(b.StartWidth)) << what;
  }
  for (std::size_t f = 0; f < m.TriangleArea.size(); ++f)
  {
    EXPECT_TRUE(std::isfinite(m.TriangleArea[f]) && m.TriangleArea[f] >= 0.0) << what;
  }
  for (const auto& tc : m.TextureCoords)
  {
    ASSERT_TRUE(std::isfinite(tc.x) && std::isfinite(tc.y)) << what;
  }
  std::vector<int> triangleTree(m.TriangleBranch.size(), 0);
  for (std::size_t f = 0; f < triangleTree.size(); ++f)
  {
    triangleTree[f] = r.Skel.Branches[static_cast<std::size_t>(m.TriangleBranch[f])].Tree;
  }
  ExpectClosedManifold(m.Triangles,
    m.Points.size(),
    m.BaseRing,
    what,
    static_cast<std::size_t>(std::max(1, r.Skel.NumTrees)),
    &triangleTree);

  // Weights: at most four valid bones per vertex, summing to 1.
  const SkinWeights& w = r.Weights;
  ASSERT_EQ(w.BoneIds.size(), m.Points.size()) << what;
  const auto numBones = static_cast<std::int32_t>(r.Skel.Bones.size());
  std::size_t badSums = 0, badBones = 0;
  for (std::size_t v = 0; v < w.BoneIds.size(); ++v)
  {
    float sum = 0.0f;
    for (int k = 0; k < 4; ++k)
    {
      const std::int32_t b = w.BoneIds[v][k];
      const float x = w.BoneWeights[v][k];
      badBones += (b < -1 || b >= numBones || !std::isfinite(x) || x < 0.0f) ? 1 : 0;
      sum += x;
    }
    badSums += std::abs(sum - 1.0f) <= 1e-5f ? 0 : 1;
  }
  EXPECT_EQ(badSums, 0u) << what << ": vertex weights not summing to 1";
  EXPECT_EQ(badBones, 0u) << what;
  ASSERT_EQ(w.FaceOffset.size(), m.Triangles.size()) << what;
  for (const auto& e : w.FaceBoneWeights)
  {
    EXPECT_TRUE(std::isfinite(e[0]) && std::isfinite(e[1]) && std::isfinite(e[2])) << what;
  }

  // CPU refinement, where it ran: finite points and normals, triangles naming its points.
  const RefinementResult& q = r.Refined;
  if (!q.Triangles.empty())
  {
    std::size_t bad = 0;
    for (std::size_t i = 0; i < q.Points.size(); ++i)
    {
      const glm::vec3& p = q.Points[i];
      const glm::vec3& n = q.Normals[i];
      bad += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(n.x) &&
          std::isfinite(n.y) && std::isfinite(n.z)
        ? 0
        : 1;
    }
    EXPECT_EQ(bad, 0u) << what << ": refined points or normals not finite";
    std::size_t notUnit = 0;
    for (const glm::vec3& n : q.Normals)
    {
      const double l = glm::length(glm::dvec3(n));
      notUnit += std::abs(l - 1.0) < 1e-3 || (zeroNormals && l == 0.0) ? 0 : 1;
    }
    EXPECT_EQ(notUnit, 0u) << what << ": refined normals not of unit length";
    for (const auto& t : q.Triangles)
    {
      for (std::int64_t id : t)
      {
        ASSERT_TRUE(id >= 0 && static_cast<std::size_t>(id) < q.Points.size()) << what;
      }
    }
    EXPECT_GT(q.Triangles.size(), m.Triangles.size() / 2) << what; // not all culled
  }
}

/// A case that must fail at `stage` with a message naming `mention`, leaving nothing behind.
void ExpectFails(const ChainResult& r,
  const std::string& stage,
  const std::string& mention,
  const std::string& what)
{
  EXPECT_EQ(r.Stage, stage) << what << ": " << r.Error;
  EXPECT_NE(r.Error.find(mention), std::string::npos) << what << ": " << r.Error;
  if (stage == "parse" || stage == "tree")
  {
    EXPECT_TRUE(r.Tree.Branches.empty()) << what;
  }
  if (stage == "parse" || stage == "tree" || stage == "skeleton")
  {
    EXPECT_TRUE(r.Skel.Branches.empty() && r.Skel.Bones.empty()) << what;
  }
  EXPECT_TRUE(r.Mesh.Points.empty() && r.Mesh.Triangles.empty()) << what;
  EXPECT_TRUE(r.Refined.Points.empty() && r.Refined.Triangles.empty()) << what;
}

/// Hand-made Xfrog OBJ text: one group per branch, one quad per square.
struct ObjWriter
{
  std::string Text;
  int Vertices = 0;
  void Group(const std::string& name) { this->Text += "g " + name + "\n"; }
  /// A square of side `width` centred at `c` in the plane normal to `t` (any frame if t = 0).
  void Square(const dvec3& c, const dvec3& t, double width)
  {
    dvec3 n = glm::length(t) > 0.0 ? glm::normalize(t) : dvec3(0, 1, 0);
    const dvec3 a = std::abs(n.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 0, 1);
    const dvec3 s = 0.5 * width * glm::normalize(glm::cross(n, a));
    const dvec3 u = glm::cross(n, s);
    for (const dvec3& p : { c + s + u, c - s + u, c - s - u, c + s - u })
    {
      this->Vertex(p);
    }
    this->Face();
  }
  void Vertex(const dvec3& p)
  {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
    this->Text += buf;
    ++this->Vertices;
  }
  void Face()
  {
    char buf[64];
    const int v = this->Vertices;
    std::snprintf(buf, sizeof(buf), "f %d %d %d %d\n", v - 3, v - 2, v - 1, v);
    this->Text += buf;
  }
  /// A branch: one square per joint, facing along the polyline.
  void Branch(const std::string& name,
    const std::vector<dvec3>& joints,
    const std::vector<double>& widths)
  {
    this->Group(name);
    for (std::size_t j = 0; j < joints.size(); ++j)
    {
      dvec3 t(0.0);
      if (j + 1 < joints.size())
      {
        t += joints[j + 1] - joints[j];
      }
      if (j > 0)
      {
        t += joints[j] - joints[j - 1];
      }
      this->Square(joints[j], t, widths[j]);
    }
  }
};

/// A generated tree written square by square from its ground truth, scaled about the origin
/// and moved, with 9 significant digits (the generator writes 6).
std::string GeneratedText(const GeneratedTree& tree, double scale, const dvec3& offset)
{
  ObjWriter w;
  for (const GroundTruthBranch& b : tree.Branches)
  {
    w.Group(b.Name);
    for (std::size_t j = 0; j < b.Joints.size(); ++j)
    {
      const double h = 0.5 * b.Widths[j];
      const dvec3 s = h * b.Sides[j], v = h * glm::cross(b.Tangents[j], b.Sides[j]);
      const dvec3 c = b.Joints[j];
      for (const dvec3& p : { c + s + v, c - s + v, c - s - v, c + s - v })
      {
        w.Vertex(scale * p + offset);
      }
      w.Face();
    }
  }
  return w.Text;
}

TreeGeneratorOptions SmallTree(std::uint32_t seed)
{
  TreeGeneratorOptions o;
  o.Seed = seed;
  o.Levels = 3;
  o.ChildrenPerBranch = { 4, 3 };
  o.SectionsPerBranch = 5;
  return o;
}

/// Every option combination the filters expose that changes the chain's geometry.
std::vector<std::pair<std::string, ChainOptions>> Variants()
{
  std::vector<std::pair<std::string, ChainOptions>> v;
  for (bool simplify : { true, false })
  {
    for (WidthModel wm : { WidthModel::Expression1, WidthModel::FileWidths })
    {
      ChainOptions o;
      o.Simplify = simplify;
      o.Widths = wm;
      v.emplace_back(std::string(simplify ? "simplified" : "full") +
          (wm == WidthModel::Expression1 ? " expr1" : " file-widths"),
        o);
    }
  }
  v.back().second.Threads = 2; // the parallel parse and the wrapper's checker thread too
  return v;
}

void ExpectWorksForEveryVariant(const std::string& text, const std::string& what)
{
  for (const auto& v : Variants())
  {
    ExpectWorks(RunChain(text, what + ".obj", v.second), what + " " + v.first);
  }
}

std::vector<dvec3> Line(const dvec3& a, const dvec3& b, int n)
{
  std::vector<dvec3> joints;
  for (int i = 0; i < n; ++i)
  {
    joints.push_back(a + (b - a) * (n > 1 ? double(i) / (n - 1) : 0.0));
  }
  return joints;
}
std::vector<double> Taper(double w0, double w1, int n)
{
  std::vector<double> widths;
  for (int i = 0; i < n; ++i)
  {
    widths.push_back(w0 + (w1 - w0) * (n > 1 ? double(i) / (n - 1) : 0.0));
  }
  return widths;
}

} // namespace

//------------------------------------------------------------------------------
TEST(DegenerateChain, OneBranchTrees)
{
  {
    ObjWriter w; // a trunk and nothing else
    w.Branch("Trunk1", Line(dvec3(0), dvec3(0, 5, 0), 6), Taper(0.8, 0.2, 6));
    ExpectWorksForEveryVariant(w.Text, "trunk-only");
  }
  {
    ObjWriter w; // a trunk of one square: one zero-length bone
    w.Branch("Trunk1", { dvec3(1, 2, 3) }, { 0.5 });
    ExpectWorksForEveryVariant(w.Text, "trunk-one-square");
    const ChainResult r = RunChain(w.Text, "trunk-one-square.obj", ChainOptions());
    ASSERT_EQ(r.Skel.Bones.size(), 1u);
    EXPECT_EQ(r.Skel.Bones[0].Length, 0.0);
  }
  {
    // The generator's one-level tree.
    TreeGeneratorOptions o;
    o.Levels = 1;
    ExpectWorksForEveryVariant(GeneratedText(GenerateTree(o), 1.0, dvec3(0)), "generated-trunk");
  }
}

TEST(DegenerateChain, SingleSquareBranchesAtEveryLevel)
{
  const int levels = 4;
  for (bool trunkSingle : { false, true })
  {
    ObjWriter w;
    // A trunk, a limb, a twig and a shoot, each the single square of its level where asked,
    // each child starting on (within a width of) its parent's last joint.
    dvec3 at(0, 4, 0);
    double width = 0.8;
    if (trunkSingle)
    {
      w.Branch("Trunk1", { at }, { width });
    }
    else
    {
      w.Branch("Trunk1", Line(dvec3(0), at, 5), Taper(1.0, width, 5));
    }
    const char* names[] = { "Trunk", "Limb", "Twig", "Shoot" };
    for (int level = 1; level < levels; ++level)
    {
      const dvec3 next = at + dvec3(0.3 * width, 0.2 * width, 0.1 * width * level);
      width *= 0.5;
      for (int k = 1; k <= 2; ++k) // two siblings: both single squares at one point
      {
        w.Branch(names[level] + std::to_string(k), { next + dvec3(0, 0, 0.01 * k) }, { width });
      }
      at = next + dvec3(0, 0, 0.01);
    }
    const std::string what = trunkSingle ? "all-single-squares" : "single-squares-on-a-trunk";
    for (auto v : Variants())
    {
      v.second.LevelNames = { "Trunk", "Limb", "Twig", "Shoot" };
      const ChainResult r = RunChain(w.Text, what + ".obj", v.second);
      ExpectWorks(r, what + " " + v.first);
      EXPECT_EQ(r.Skel.Branches.size(), 1u + 2u * (levels - 1)) << what;
    }
  }
  // Generated trees whose whole lowest level is single squares, and a few of them.
  TreeGeneratorOptions o = SmallTree(5);
  o.SingleSquareTwigs = true;
  o.ChildrenPerBranch = { 6, 5 };
  ExpectWorksForEveryVariant(GeneratedText(GenerateTree(o), 1.0, dvec3(0)), "single-square-twigs");
  GeneratedTree tree = GenerateTree(SmallTree(6));
  for (GroundTruthBranch& b : tree.Branches)
  {
    if (b.Level == 2)
    {
      b.Joints.resize(1);
      b.Widths.resize(1);
      b.Tangents.resize(1);
      b.Sides.resize(1);
    }
  }
  ExpectWorksForEveryVariant(GeneratedText(tree, 1.0, dvec3(0)), "all-twigs-single");
}

TEST(DegenerateChain, CollinearJoints)
{
  {
    // A long perfectly straight trunk, and a limb continuing it from its tip (collinear
    // with its parent's bones, attached at parameter 1).
    ObjWriter w;
    w.Branch("Trunk1", Line(dvec3(0), dvec3(0, 8, 0), 17), Taper(1.0, 0.3, 17));
    w.Branch("Branch1", Line(dvec3(0, 8, 0), dvec3(0, 11, 0), 4), Taper(0.3, 0.1, 4));
    ExpectWorksForEveryVariant(w.Text, "continuation");
  }
  {
    // A limb starting on the trunk's axis and running along it, inside and out of the
    // trunk (parallel to its parent's tangent), and one along the axis downwards.
    ObjWriter w;
    w.Branch("Trunk1", Line(dvec3(0), dvec3(0, 8, 0), 9), Taper(1.0, 0.3, 9));
    w.Branch("Branch1", Line(dvec3(0, 3, 0), dvec3(0, 10, 0), 5), Taper(0.4, 0.1, 5));
    w.Branch("Branch2", Line(dvec3(0, 5, 0), dvec3(0, 1, 0), 4), Taper(0.3, 0.1, 4));
    ExpectWorksForEveryVariant(w.Text, "along-the-parent");
  }
  {
    // A branch that folds back on its own line: a 180-degree turn (the tangents at the
    // turn cancel), and one that zig-zags on one line.
    ObjWriter w;
    w.Branch("Trunk1",
      { dvec3(0, 0, 0), dvec3(0, 2, 0), dvec3(0, 4, 0), dvec3(0, 3, 0), dvec3(0, 5, 0) },
      { 1.0, 0.9, 0.8, 0.7, 0.6 });
    w.Branch("Branch1",
      { dvec3(0.5, 2, 0), dvec3(2, 2, 0), dvec3(1, 2, 0), dvec3(3, 2, 0), dvec3(1.5, 2, 0) },
      { 0.4, 0.35, 0.3, 0.25, 0.2 });
    ExpectWorksForEveryVariant(w.Text, "fold-back");
  }
}

TEST(DegenerateChain, CoincidentJointsAndZeroLengthBones)
{
  {
    // Duplicated squares: consecutive, and a whole branch of one point repeated.
    ObjWriter w;
    std::vector<dvec3> trunk = Line(dvec3(0), dvec3(0, 6, 0), 7);
    trunk.insert(trunk.begin() + 3, trunk[3]);
    trunk.insert(trunk.begin() + 3, trunk[3]);
    w.Branch("Trunk1", trunk, Taper(1.0, 0.3, 9));
    w.Branch("Branch1", std::vector<dvec3>(4, dvec3(0.6, 3, 0)), { 0.3, 0.3, 0.3, 0.3 });
    w.Branch("Branch2", Line(dvec3(-0.4, 4, 0), dvec3(-3, 5, 0), 4), Taper(0.3, 0.1, 4));
    ExpectWorksForEveryVariant(w.Text, "duplicates");
  }
  {
    // Joints a hair apart (just above and just below the coincidence tolerance): near-zero
    // length bones, and a non-consecutive repeat (A B A).
    ObjWriter w;
    std::vector<dvec3> trunk = Line(dvec3(0), dvec3(0, 6, 0), 7);
    trunk.insert(trunk.begin() + 2, trunk[2] + dvec3(0, 1e-7, 0));
    trunk.insert(trunk.begin() + 5, trunk[5] + dvec3(0, 1e-12, 0));
    w.Branch("Trunk1", trunk, Taper(1.0, 0.3, 9));
    w.Branch("Branch1",
      { dvec3(0.5, 3, 0), dvec3(2, 3.5, 0), dvec3(0.5, 3, 0), dvec3(3, 4, 0) },
      { 0.3, 0.25, 0.2, 0.1 });
    ExpectWorksForEveryVariant(w.Text, "near-coincident");
  }
  {
    // Identical siblings: eight copies of one limb at one point.
    ObjWriter w;
    w.Branch("Trunk1", Line(dvec3(0), dvec3(0, 6, 0), 7), Taper(1.0, 0.3, 7));
    for (int k = 1; k <= 8; ++k)
    {
      w.Branch("Branch" + std::to_string(k),
        Line(dvec3(0.4, 3, 0), dvec3(3, 4, 0), 4),
        Taper(0.3, 0.1, 4));
    }
    ExpectWorksForEveryVariant(w.Text, "identical-siblings");
  }
  {
    // The generator's duplicated squares in every layout.
    for (SectionLayout layout :
      { SectionLayout::Quads, SectionLayout::TrianglePairs, SectionLayout::Tube })
    {
      TreeGeneratorOptions o = SmallTree(8);
      o.DuplicateSomeSquares = true;
      o.Layout = layout;
      ExpectWorks(RunChain(XfrogObjText(GenerateTree(o), o), "dup.obj", ChainOptions()),
        "generated duplicates, layout " + std::to_string(static_cast<int>(layout)));
    }
  }
  {
    // Every point of the file the same: all squares zero-width and coincident.
    ObjWriter w;
    w.Branch("Trunk1", std::vector<dvec3>(5, dvec3(1, 1, 1)), std::vector<double>(5, 0.0));
    const ChainResult r = RunChain(w.Text, "one-point.obj", ChainOptions());
    ExpectFails(r, "wrap", "Trunk1", "one point");
  }
}

TEST(DegenerateChain, ZeroWidths)
{
  {
    // A child branch of zero width throughout (its squares collapsed to points).
    ObjWriter w;
    w.Branch("Trunk1", Line(dvec3(0), dvec3(0, 6, 0), 7), Taper(1.0, 0.3, 7));
    w.Branch("Branch1", Line(dvec3(0.4, 3, 0), dvec3(3, 4, 0), 4), { 0.0, 0.0, 0.0, 0.0 });
    w.Branch("Branch2", Line(dvec3(-0.4, 2, 0), dvec3(-3, 3, 0), 4), Taper(0.3, 0.1, 4));
    ExpectWorksForEveryVariant(w.Text, "zero-width-limb");
  }
  {
    // A trunk of zero width. Inferred, the levels come out wrong (the limb is wider): an
    // error naming the branch. Given, the trunk gets the wrapper's minimum width.
    ObjWriter w;
    w.Branch("Trunk1", Line(dvec3(0), dvec3(0, 6, 0), 7), std::vector<double>(7, 0.0));
    w.Branch("Branch1", Line(dvec3(0.0, 3, 0), dvec3(3, 4, 0), 4), Taper(0.3, 0.1, 4));
    for (auto v : Variants())
    {
      ExpectFails(RunChain(w.Text, "zero-width-trunk.obj", v.second),
        "skeleton",
        "'Trunk1'",
        "zero-width trunk, inferred levels " + v.first);
      v.second.LevelNames = { "Trunk", "Branch" };
      ExpectWorks(RunChain(w.Text, "zero-width-trunk.obj", v.second),
        "zero-width trunk, given levels " + v.first);
    }
  }
  {
    // The last third of every branch zero width, in every generated layout.
    for (SectionLayout layout :
      { SectionLayout::Quads, SectionLayout::TrianglePairs, SectionLayout::Tube })
    {
      TreeGeneratorOptions o = SmallTree(9);
      o.ZeroWidthFraction = 1.0 / 3.0;
      o.Layout = layout;
      const std::string text = XfrogObjText(GenerateTree(o), o);
      ExpectWorksForEveryVariant(text, "zero-width-third-" + std::to_string(int(layout)));
    }
  }
}
TEST(DegenerateChain, CoordinatesNearFloatLimits)
{
  const GeneratedTree tree = GenerateTree(SmallTree(3));
  // Through the wrapper and the weights every scale works: the chain computes in double
  // and the mesh stays within float (checked in ExpectWorks). The CPU refinement (float,
  // as on the GPU) refines a far-from-unit tree at unit size: the same triangles at every
  // scale it accepts; beyond float's range of face areas it refuses the input clearly.
  std::size_t unitTriangles = 0;
  double unitSize = 0.0;
  for (double scale : { 1.0, 1e-20, 1e-10, 1e10, 1e18 })
  {
    const std::string what = "scale " + std::to_string(std::log10(scale));
    const ChainResult r = RunChain(GeneratedText(tree, scale, dvec3(0)), "scaled.obj", {});
    ExpectWorks(r, what);
    unitTriangles = unitTriangles ? unitTriangles : r.Refined.Triangles.size();
    EXPECT_EQ(r.Refined.Triangles.size(), unitTriangles) << what;
    // The mesh scales with the tree (no absolute floor on its widths: it once made a
    // 1e-20 tree's rings 1e-13 wide).
    const double size = Diagonal(r.Mesh.Points) / scale;
    unitSize = unitSize > 0.0 ? unitSize : size;
    EXPECT_NEAR(size, unitSize, 1e-6 * unitSize) << what;
  }
  for (double scale : { 1e-30, 1e20, 1e30, 1e36, 2.5e37 }) // 2.5e37: top at 1e38, near FLT_MAX
  {
    const std::string what = "scale " + std::to_string(std::log10(scale));
    const std::string text = GeneratedText(tree, scale, dvec3(0));
    for (const auto& v : Variants())
    {
      ChainOptions o = v.second;
      o.Refine = false;
      ExpectWorks(RunChain(text, "scaled.obj", o), what + " " + v.first);
    }
    const ChainResult r = RunChain(text, "scaled.obj", {});
    EXPECT_EQ(r.Stage, "refine") << what;
    EXPECT_NE(r.Error.find("float"), std::string::npos) << what << ": " << r.Error;
    EXPECT_TRUE(r.Refined.Points.empty() && r.Refined.Triangles.empty()) << what;
  }
  // Coordinates past FLT_MAX are a parse error naming the line.
  ExpectFails(RunChain(GeneratedText(tree, 1e38, dvec3(0)), "huge.obj", {}),
    "parse",
    "huge.obj:",
    "scale 1e38");

  // A 10-unit tree 1e6 and 1e7 units from the origin. Float positions keep 0.1 and 1 unit
  // there: at 1e6 it still works; at 1e7 the squares collapse, so inferring the levels fails
  // naming the file, and with the levels given the chain still closes a finite mesh (the
  // float tables of the refinement then hold collapsed triangles, whose normals are zero).
  ExpectWorks(RunChain(GeneratedText(tree, 1.0, dvec3(1e6, 0, 1e6)), "offset.obj", {}), "1e6");
  const std::string far = GeneratedText(tree, 1.0, dvec3(1e7, 1e7, -1e7));
  ExpectFails(RunChain(far, "offset-1e7.obj", {}), "tree", "offset-1e7.obj: ", "1e7 inferred");
  for (auto v : Variants())
  {
    v.second.LevelNames = tree.LevelNames;
    const ChainResult r = RunChain(far, "offset-1e7.obj", v.second);
    if (r.Stage != "done")
    {
      ADD_FAILURE() << "1e7 given " << v.first << ": " << r.Stage << ": " << r.Error;
      continue;
    }
    ExpectWorks(r, "1e7 given levels " + v.first, true);
  }
}

// A million-branch level, built in memory as core input structs (a file would be ~0.5 GB):
// a trunk, 1000 limbs, 1000 twigs on each. It must finish in bounded time (ctest TIMEOUT) and
// memory, and give one closed manifold with normalised weights like any tree. Under the
// sanitizers (TREEREMODEL_SANITIZED) it defaults to 100 000 twigs (same shape, 100 per limb);
// TREEREMODEL_MILLION_BRANCHES=N overrides. The refinement is left out (25 M base triangles).
TEST(DegenerateChain, MeshDoesNotDependOnTheUnits)
{
  // The same tree in units 2^-50 to 2^60 times apart wraps to the same triangles, with
  // every point where the unit mesh's point goes. (An absolute threshold in the
  // wrapper's ring frames once gave a 1e-15 tree other rings at its openings.)
  TreeGeneratorOptions options = SmallTree(12);
  options.Levels = 4;
  options.ChildrenPerBranch = { 5, 3, 2 };
  const GeneratedTree tree = GenerateTree(options);
  const ChainResult unit = RunChain(GeneratedText(tree, 1.0, dvec3(0)), "unit.obj", {});
  ExpectWorks(unit, "unit");
  const double size = Diagonal(unit.Mesh.Points);
  for (const int exponent : { -50, -20, 20, 60 })
  {
    const double scale = std::ldexp(1.0, exponent);
    const std::string what = "scale 2^" + std::to_string(exponent);
    const ChainResult r = RunChain(GeneratedText(tree, scale, dvec3(0)), "scaled.obj", {});
    ExpectWorks(r, what);
    ASSERT_EQ(r.Mesh.Triangles.size(), unit.Mesh.Triangles.size()) << what;
    const auto differs = std::mismatch(
      unit.Mesh.Triangles.begin(), unit.Mesh.Triangles.end(), r.Mesh.Triangles.begin());
    ASSERT_TRUE(differs.first == unit.Mesh.Triangles.end())
      << what << ": triangle " << (differs.first - unit.Mesh.Triangles.begin()) << " differs";
    ASSERT_EQ(r.Mesh.Points.size(), unit.Mesh.Points.size()) << what;
    double worst = 0.0;
    for (std::size_t i = 0; i < unit.Mesh.Points.size(); ++i)
    {
      worst = std::max(worst, glm::distance(r.Mesh.Points[i] / scale, unit.Mesh.Points[i]));
    }
    EXPECT_LT(worst, 1e-6 * size) << what;
  }
}

TEST(DegenerateChain, MillionBranchLevel)
{
#ifdef TREEREMODEL_SANITIZED
  long twigs = 100000;
#else
  long twigs = 1000000;
#endif
  if (const char* n = std::getenv("TREEREMODEL_MILLION_BRANCHES"))
  {
    twigs = std::max(1L, std::atol(n));
  }
  const int limbs = 1000;
  const long perLimb = std::max(1L, twigs / limbs);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<SkeletonBranchInput> in;
  in.reserve(1 + limbs + static_cast<std::size_t>(limbs * perLimb));
  SkeletonBranchInput trunk;
  trunk.Name = "Trunk1";
  trunk.Joints = Line(dvec3(0), dvec3(0, 100, 0), 12);
  trunk.Widths = Taper(4.0, 1.0, 12);
  in.push_back(trunk);
  const double golden = 2.399963229728653;
  for (int l = 0; l < limbs; ++l)
  {
    const double y = 10.0 + 85.0 * l / limbs;
    const dvec3 dir(std::cos(golden * l), 0.3, std::sin(golden * l));
    SkeletonBranchInput limb;
    limb.Name = "Limb" + std::to_string(l + 1);
    limb.Level = 1;
    limb.Joints = Line(dvec3(0, y, 0), dvec3(0, y, 0) + 30.0 * dir, 3);
    limb.Widths = Taper(0.6, 0.1, 3);
    in.push_back(limb);
  }
  for (int l = 0; l < limbs; ++l)
  {
    const dvec3 a = in[1 + l].Joints.front(), b = in[1 + l].Joints.back();
    const dvec3 side = glm::normalize(glm::cross(b - a, dvec3(0, 1, 0)));
    for (long k = 0; k < perLimb; ++k)
    {
      const double t = 0.1 + 0.85 * (k + 0.5) / perLimb;
      const dvec3 root = a + t * (b - a);
      SkeletonBranchInput twig;
      twig.Name = "Twig" + std::to_string(l * perLimb + k + 1);
      twig.Level = 2;
      const double turn = golden * k;
      twig.Joints = { root,
        root +
          1.5 *
            (std::cos(turn) * side + dvec3(0, 0.5, 0) +
              std::sin(turn) * glm::cross(side, glm::normalize(b - a))) };
      twig.Widths = { 0.01, 0.002 };
      in.push_back(std::move(twig));
    }
  }
  ChainOptions o;
  o.Threads = 0;
  o.Refine = false;
  ChainResult r;
  RunFromInputs(in, o, r);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  in.clear();
  in.shrink_to_fit();
  ExpectWorks(r, "million");
  EXPECT_EQ(r.Skel.Branches.size(), 1u + limbs + static_cast<std::size_t>(limbs * perLimb));
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak = 1024.0 * static_cast<double>(usage.ru_maxrss); // bytes (Linux: KiB)
  const double branches = static_cast<double>(r.Skel.Branches.size());
  std::printf("[ million ] %.0f branches, %zu bones, %zu points, %zu triangles: chain %.1f s, "
              "peak RSS %.0f MB (%.0f bytes/branch)\n",
    branches,
    r.Skel.Bones.size(),
    r.Mesh.Points.size(),
    r.Mesh.Triangles.size(),
    seconds,
    peak / 1e6,
    peak / branches);
#ifndef TREEREMODEL_SANITIZED
  // Linear in the branches: the whole chain, its checks included, under 16 KB a branch.
  EXPECT_LT(peak / branches, 16384.0);
#endif
}

TEST(DegenerateChain, ShuffledSectionsGiveTheOrderedTree)
{
  // Squares listed in random order within each group: the face order must not decide the
  // tree (issue 12). Same parents, joints, attach points and mesh as the ordered file.
  for (const std::uint32_t seed : { 1u, 2u, 3u })
  {
    TreeGeneratorOptions o;
    o.Seed = seed;
    o.Levels = 4;
    o.ChildrenPerBranch = { 5, 3, 2 };
    const GeneratedTree tree = GenerateTree(o);
    const ChainResult ordered = RunChain(XfrogObjText(tree, o), "ordered.obj", {});
    o.ShuffleFaces = true;
    const ChainResult shuffled = RunChain(XfrogObjText(tree, o), "shuffled.obj", {});
    ASSERT_EQ(ordered.Stage, "done") << ordered.Error;
    ASSERT_EQ(shuffled.Stage, "done") << shuffled.Error;
    const double tol = 1e-9 * Diagonal(ordered.Mesh.Points);
    ASSERT_EQ(ordered.Skel.Branches.size(), shuffled.Skel.Branches.size());
    std::size_t differ = 0;
    for (std::size_t b = 0; b < ordered.Skel.Branches.size(); ++b)
    {
      const SkeletonBranch& x = ordered.Skel.Branches[b];
      const SkeletonBranch& y = shuffled.Skel.Branches[b];
      EXPECT_EQ(x.Name, y.Name);
      EXPECT_EQ(x.Parent, y.Parent) << x.Name;
      EXPECT_LE(glm::distance(x.AttachPoint, y.AttachPoint), tol) << x.Name;
      ASSERT_EQ(x.Joints.size(), y.Joints.size()) << x.Name;
      for (std::size_t j = 0; j < x.Joints.size(); ++j)
      {
        differ += glm::distance(x.Joints[j], y.Joints[j]) <= tol ? 0 : 1;
      }
    }
    EXPECT_EQ(differ, 0u) << "seed " << seed;
    EXPECT_EQ(ordered.Mesh.Triangles.size(), shuffled.Mesh.Triangles.size()) << "seed " << seed;
    // The reordering is reported; the ordered file needs none.
    bool reported = false;
    for (const std::string& w : shuffled.Skel.Warnings)
    {
      reported |= w.find("were put in order") != std::string::npos;
    }
    EXPECT_TRUE(reported);
    for (const std::string& w : ordered.Skel.Warnings)
    {
      EXPECT_EQ(w.find("were put in order"), std::string::npos) << w;
    }
  }
}

TEST(DegenerateChain, TubesOfAnyRingSizeAndEndForm)
{
  // Rings of 3 to 12 vertices, tips open, closed by an apex (Arbaro's cone), a polygon or a
  // centre fan, bases open or capped (issue 12): the same skeleton as the ground truth.
  const std::pair<TubeEnd, const char*> ends[] = { { TubeEnd::Open, "open" },
    { TubeEnd::Apex, "apex" },
    { TubeEnd::Polygon, "polygon" },
    { TubeEnd::CentreFan, "fan" } };
  for (int k = 3; k <= 12; ++k)
  {
    for (const auto& [end, endName] : ends)
    {
      for (const bool capBase : { false, true })
      {
        if (end == TubeEnd::Polygon && k == 4 && capBase)
        {
          continue; // a quad cap is a quad: nothing tells it from the tube's own faces
        }
        TreeGeneratorOptions o;
        o.Seed = static_cast<std::uint32_t>(k);
        o.Levels = 3;
        o.ChildrenPerBranch = { 3, 2 };
        o.SectionsPerBranch = 5;
        o.Layout = SectionLayout::Tube;
        o.RingVertices = k;
        o.TipEnd = end;
        o.CapBase = capBase;
        o.ShuffleFaces = k % 2 == 0;
        const GeneratedTree tree = GenerateTree(o);
        const std::string what =
          std::to_string(k) + "-rings-" + endName + (capBase ? "-capped" : "");
        ChainOptions unsimplified; // so that every branch keeps its tip
        unsimplified.Simplify = false;
        const ChainResult r = RunChain(XfrogObjText(tree, o), what + ".obj", unsimplified);
        ExpectWorks(r, what);
        if (r.Stage != "done")
        {
          continue;
        }
        ASSERT_EQ(r.Tree.Branches.size(), tree.Branches.size()) << what;
        const double extent = Diagonal(r.Mesh.Points);
        for (const SkeletonBranch& b : r.Skel.Branches)
        {
          const GroundTruthBranch* truth = nullptr;
          for (const GroundTruthBranch& g : tree.Branches)
          {
            truth = g.Name == b.Name ? &g : truth;
          }
          ASSERT_NE(truth, nullptr) << what << ": " << b.Name;
          // The tip is the last joint (the apex, or the last ring's centre).
          EXPECT_LE(
            glm::distance(b.Joints.back(), truth->Joints.back()), 1e-5 * extent) // float positions
            << what << ": " << b.Name;
          EXPECT_LE(glm::distance(b.Joints.front(), truth->Joints.front()), 1e-5 * extent)
            << what << ": " << b.Name;
          if (b.Parent >= 0)
          {
            const std::string& parentName = r.Skel.Branches[b.Parent].Name;
            EXPECT_EQ(parentName, tree.Branches[truth->Parent].Name) << what << ": " << b.Name;
            EXPECT_LE(glm::distance(b.AttachPoint, truth->AttachPoint),
              0.1 * tree.Branches[truth->Parent].Widths.front())
              << what << ": " << b.Name;
          }
        }
        // One cross-section per ground-truth joint: the apex is a section, a flat cap none.
        std::size_t sections = 0, truthJoints = 0;
        for (const XfrogBranch& b : r.Tree.Branches)
        {
          sections += b.Sections.size();
        }
        for (const GroundTruthBranch& g : tree.Branches)
        {
          truthJoints += g.Joints.size();
        }
        EXPECT_EQ(sections, truthJoints) << what;
      }
    }
  }
}

TEST(DegenerateChain, ConnectedPiecesWithoutGroups)
{
  // No groups at all, or one object for the whole tree with the leaves mixed in (Blender):
  // each connected tube is a branch, its parent and level come from the geometry, small
  // pieces are leaves (issue 12). The same hierarchy as the ground truth.
  const std::pair<BranchGrouping, const char*> groupings[] = {
    { BranchGrouping::None, "no-groups" }, { BranchGrouping::OneObject, "one-object" }
  };
  for (const auto& [grouping, groupingName] : groupings)
  {
    for (const int k : { 4, 8 })
    {
      for (const TubeEnd end : { TubeEnd::Open, TubeEnd::Apex })
      {
        TreeGeneratorOptions o;
        o.Seed = static_cast<std::uint32_t>(10 + k);
        o.Levels = 3;
        o.ChildrenPerBranch = { 4, 3 };
        o.SectionsPerBranch = 5;
        o.Layout = SectionLayout::Tube;
        o.RingVertices = k;
        o.TipEnd = end;
        o.Grouping = grouping;
        o.Leaves = true;
        const GeneratedTree tree = GenerateTree(o);
        const std::string what = std::string(groupingName) + "-" + std::to_string(k) +
          (end == TubeEnd::Apex ? "-apex" : "-open");
        ChainOptions unsimplified;
        unsimplified.Simplify = false;
        const ChainResult r = RunChain(XfrogObjText(tree, o), what + ".obj", unsimplified);
        ExpectWorks(r, what);
        if (r.Stage != "done")
        {
          continue;
        }
        ASSERT_EQ(r.Skel.Branches.size(), tree.Branches.size()) << what;
        // Pieces are numbered in file order, as the generator writes the branches.
        auto truthOf = [&tree](const std::string& name)
        {
          const std::size_t slash = name.rfind('/');
          const long number = slash == std::string::npos ? 0 : std::stol(name.substr(slash + 1));
          return number >= 1 && number <= static_cast<long>(tree.Branches.size())
            ? static_cast<int>(number - 1)
            : -1;
        };
        for (const SkeletonBranch& b : r.Skel.Branches)
        {
          const int t = truthOf(b.Name);
          ASSERT_GE(t, 0) << what << ": " << b.Name;
          const GroundTruthBranch& g = tree.Branches[static_cast<std::size_t>(t)];
          EXPECT_EQ(b.Level, g.Level) << what << ": " << b.Name;
          if (b.Parent >= 0)
          {
            EXPECT_EQ(truthOf(r.Skel.Branches[b.Parent].Name), g.Parent) << what << ": " << b.Name;
            EXPECT_LE(glm::distance(b.AttachPoint, g.AttachPoint),
              0.1 * tree.Branches[static_cast<std::size_t>(g.Parent)].Widths.front())
              << what << ": " << b.Name;
          }
        }
        // The leaf cards went to the leaves, each on its branch.
        std::set<std::int32_t> leaves(r.Tree.LeafId.begin(), r.Tree.LeafId.end());
        EXPECT_EQ(leaves.size(), tree.NumLeaves) << what;
      }
    }
  }
}

TEST(DegenerateChain, SeveralTreesInOneFile)
{
  // A plant group or a stand in one file (issue 12): each trunk starts a tree, in every
  // layout (Xfrog groups, Arbaro's level groups, tubes without groups, one object with
  // leaves, shuffled faces). Every branch joins its own tree with its true parent; each tree
  // is one closed surface of its own.
  struct Form
  {
    const char* Name;
    SectionLayout Layout;
    BranchGrouping Grouping;
    bool Shuffle;
    int Trees;
  };
  const Form forms[] = { { "xfrog", SectionLayout::Quads, BranchGrouping::PerBranch, false, 11 },
    { "xfrog-shuffled", SectionLayout::Quads, BranchGrouping::PerBranch, true, 4 },
    { "arbaro", SectionLayout::Arbaro, BranchGrouping::PerBranch, false, 7 },
    { "tubes-no-groups", SectionLayout::Tube, BranchGrouping::None, false, 5 },
    { "one-object", SectionLayout::Tube, BranchGrouping::OneObject, true, 3 } };
  for (const Form& form : forms)
  {
    for (const bool simplify : { true, false })
    {
      TreeGeneratorOptions o;
      o.Seed = 7;
      o.Levels = 3;
      o.ChildrenPerBranch = { 4, 3 };
      o.SectionsPerBranch = 5;
      o.Layout = form.Layout;
      o.Grouping = form.Grouping;
      o.ShuffleFaces = form.Shuffle;
      o.Leaves = form.Grouping == BranchGrouping::OneObject;
      o.RingVertices = form.Layout == SectionLayout::Tube ? 6 : 4;
      o.Trees = form.Trees;
      const GeneratedTree tree = GenerateTree(o);
      const std::string what = std::string(form.Name) + (simplify ? "" : "-unsimplified");
      ChainOptions options;
      options.Simplify = simplify;
      const ChainResult r = RunChain(XfrogObjText(tree, o), what + ".obj", options);
      ExpectWorks(r, what);
      if (r.Stage != "done")
      {
        continue;
      }
      ASSERT_EQ(r.Skel.NumTrees, form.Trees) << what;
      ASSERT_EQ(r.Skel.Branches.size(), tree.Branches.size()) << what;
      const bool pieces = form.Grouping != BranchGrouping::PerBranch;
      // Group names name the branches; pieces are numbered in file order.
      auto truthOf = [&](const std::string& name) -> int
      {
        if (pieces)
        {
          const std::size_t slash = name.rfind('/');
          const long n = slash == std::string::npos ? 0 : std::stol(name.substr(slash + 1));
          return n >= 1 && n <= static_cast<long>(tree.Branches.size()) ? static_cast<int>(n - 1)
                                                                        : -1;
        }
        for (std::size_t g = 0; g < tree.Branches.size(); ++g)
        {
          if (tree.Branches[g].Name == name)
          {
            return static_cast<int>(g);
          }
        }
        return -1;
      };
      // The trees in the skeleton's order, against the generator's.
      std::vector<int> truthTreeOf(static_cast<std::size_t>(form.Trees), -1);
      std::size_t wrongParents = 0, wrongTrees = 0, farAttach = 0, overshoot = 0;
      for (const SkeletonBranch& b : r.Skel.Branches)
      {
        const int t = truthOf(b.Name);
        ASSERT_GE(t, 0) << what << ": " << b.Name;
        const GroundTruthBranch& g = tree.Branches[static_cast<std::size_t>(t)];
        int& mapped = truthTreeOf[static_cast<std::size_t>(b.Tree)];
        wrongTrees += mapped >= 0 && mapped != g.Tree ? 1 : 0;
        mapped = g.Tree;
        EXPECT_EQ(b.Level, g.Level) << what << ": " << b.Name;
        EXPECT_EQ(b.Parent < 0, g.Parent < 0) << what << ": " << b.Name;
        if (b.Parent >= 0 && g.Parent >= 0)
        {
          wrongParents += truthOf(r.Skel.Branches[b.Parent].Name) == g.Parent ? 0 : 1;
          farAttach += glm::distance(b.AttachPoint, g.AttachPoint) <=
              0.1 * tree.Branches[static_cast<std::size_t>(g.Parent)].Widths.front()
            ? 0
            : 1;
        }
        // No overshoot: unsimplified, the tip is the true tip; simplified, a branch with
        // children ends at its last child's attach point.
        if (!simplify)
        {
          overshoot +=
            glm::distance(b.Joints.back(), g.Joints.back()) <= 1e-5 * Diagonal(r.Mesh.Points) ? 0
                                                                                              : 1;
        }
        else if (!b.Children.empty())
        {
          const SkeletonBranch& last = r.Skel.Branches[static_cast<std::size_t>(b.Children.back())];
          overshoot += glm::distance(b.Joints.back(), last.AttachPoint) <= 1e-9 * b.Length ? 0 : 1;
        }
      }
      EXPECT_EQ(wrongParents, 0u) << what;
      EXPECT_EQ(wrongTrees, 0u) << what;
      EXPECT_EQ(farAttach, 0u) << what;
      EXPECT_EQ(overshoot, 0u) << what;
      std::set<int> trees(truthTreeOf.begin(), truthTreeOf.end());
      EXPECT_EQ(trees.size(), static_cast<std::size_t>(form.Trees)) << what;
      EXPECT_EQ(*trees.begin(), 0) << what;
      // Bones carry their branch's tree, and the trees' bones are contiguous.
      for (std::size_t k = 0; k < r.Skel.Bones.size(); ++k)
      {
        const Bone& bone = r.Skel.Bones[k];
        EXPECT_EQ(bone.Tree, r.Skel.Branches[static_cast<std::size_t>(bone.Branch)].Tree) << what;
        EXPECT_TRUE(k == 0 || r.Skel.Bones[k - 1].Tree <= bone.Tree) << what;
      }
      if (o.Leaves)
      {
        std::set<std::int32_t> leaves(r.Tree.LeafId.begin(), r.Tree.LeafId.end());
        EXPECT_EQ(leaves.size(), tree.NumLeaves) << what;
      }
    }
  }
}

TEST(DegenerateChain, WeldedSurfaceIsRefusedNamingTheObject)
{
  // One surface for the whole tree (a laser-scan mesher's): no per-branch pieces.
  std::string text = "o scan\n";
  const int rings = 30, k = 8;
  for (int r = 0; r < rings; ++r)
  {
    for (int i = 0; i < k; ++i)
    {
      const double a = 6.283185307179586 * i / k, radius = 1.0 + 0.5 * std::sin(0.7 * r * i);
      text += "v " + std::to_string(radius * std::cos(a)) + " " + std::to_string(0.3 * r) + " " +
        std::to_string(radius * std::sin(a) + 0.2 * (i % 3)) + "\n";
    }
  }
  // Faces that join ring r to ring r + 1 and, across, ring r + 2: not a tube of rings.
  for (int r = 0; r + 2 < rings; ++r)
  {
    for (int i = 0; i < k; ++i)
    {
      const int a = r * k + i + 1, b = r * k + (i + 1) % k + 1;
      text += "f " + std::to_string(a) + " " + std::to_string(b) + " " +
        std::to_string(b + k + (i % 2 ? k : 0)) + "\n";
    }
  }
  const ChainResult r = RunChain(text, "scan.obj", {});
  EXPECT_NE(r.Stage, "done");
  EXPECT_NE(r.Error.find("scan.obj:"), std::string::npos) << r.Error;
  EXPECT_NE(r.Error.find("'scan'"), std::string::npos) << r.Error;
  EXPECT_NE(r.Error.find("holds no cross-sections or tubes"), std::string::npos) << r.Error;
}
