// SPDX-License-Identifier: BSD-3-Clause
#include "TreeGenerator.h"

#include "GeneratorRandom.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>

namespace treeremodel
{

std::array<glm::dvec3, 4> LeafCardCorners(const GroundTruthBranch& b)
{
  double length = 0.0;
  for (std::size_t i = 1; i < b.Joints.size(); ++i)
  {
    length += glm::distance(b.Joints[i], b.Joints[i - 1]);
  }
  const double size = std::max(0.3 * length, 4.0 * b.Widths.front());
  const glm::dvec3 tip = b.Joints.back();
  const glm::dvec3 t = b.Tangents.back();
  const glm::dvec3 s = b.Sides.back();
  const double n0 = 0.05 * size, n1 = 1.05 * size, w = 0.35 * size;
  return { tip + n0 * t - w * s, tip + n0 * t + w * s, tip + n1 * t + w * s, tip + n1 * t - w * s };
}

namespace
{

constexpr double Pi = GeneratorPi;
using Random = GeneratorRandom;

glm::dvec3 AnyPerpendicular(const glm::dvec3& t)
{
  const glm::dvec3 a = std::abs(t.x) < 0.6 ? glm::dvec3(1, 0, 0)
    : std::abs(t.y) < 0.6                  ? glm::dvec3(0, 1, 0)
                                           : glm::dvec3(0, 0, 1);
  return glm::normalize(glm::cross(t, a));
}

/// `v` made perpendicular to unit `t` and unit length (any perpendicular if parallel).
glm::dvec3 Orthogonalize(const glm::dvec3& v, const glm::dvec3& t)
{
  const glm::dvec3 p = v - glm::dot(v, t) * t;
  const double len = glm::length(p);
  return len > 1e-12 ? p / len : AnyPerpendicular(t);
}

/// Tangents per joint and a rotation-minimizing side vector (double reflection,
/// Wang et al. 2008) so the squares never twist or flip along the branch.
void ComputeFrames(GroundTruthBranch& b, const glm::dvec3& firstDir, const glm::dvec3& firstSide)
{
  const std::size_t n = b.Joints.size();
  b.Tangents.resize(n);
  b.Sides.resize(n);
  if (n == 1)
  {
    b.Tangents[0] = firstDir;
  }
  else
  {
    b.Tangents[0] = glm::normalize(b.Joints[1] - b.Joints[0]);
    b.Tangents[n - 1] = glm::normalize(b.Joints[n - 1] - b.Joints[n - 2]);
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
      b.Tangents[i] = glm::normalize(glm::normalize(b.Joints[i] - b.Joints[i - 1]) +
        glm::normalize(b.Joints[i + 1] - b.Joints[i]));
    }
  }
  b.Sides[0] = Orthogonalize(firstSide, b.Tangents[0]);
  for (std::size_t i = 0; i + 1 < n; ++i)
  {
    const glm::dvec3 v1 = b.Joints[i + 1] - b.Joints[i];
    const double c1 = glm::dot(v1, v1);
    glm::dvec3 r = b.Sides[i];
    glm::dvec3 t = b.Tangents[i];
    if (c1 > 0.0)
    {
      r -= (2.0 / c1) * glm::dot(v1, r) * v1;
      t -= (2.0 / c1) * glm::dot(v1, t) * v1;
    }
    const glm::dvec3 v2 = b.Tangents[i + 1] - t;
    const double c2 = glm::dot(v2, v2);
    if (c2 > 1e-30)
    {
      r -= (2.0 / c2) * glm::dot(v2, r) * v2;
    }
    b.Sides[i + 1] = Orthogonalize(r, b.Tangents[i + 1]);
  }
}

/// Centre line from `root` along `dir`, bending a little at every joint; `up`
/// pulls the direction back towards the sky (phototropism) by `lift`.
void Grow(Random& rng,
  GroundTruthBranch& b,
  const glm::dvec3& root,
  const glm::dvec3& dir,
  const glm::dvec3& side,
  const glm::dvec3& up,
  double length,
  int n,
  double bend,
  double lift)
{
  b.Joints.resize(static_cast<std::size_t>(n));
  b.Joints[0] = root;
  const double step = n > 1 ? length / (n - 1) : 0.0;
  glm::dvec3 d = dir;
  for (int i = 1; i < n; ++i)
  {
    b.Joints[i] = b.Joints[i - 1] + step * d;
    const glm::dvec3 u = AnyPerpendicular(d);
    const glm::dvec3 v = glm::cross(d, u);
    const double phi = rng.Uniform(0.0, 2.0 * Pi);
    const double amount = bend * rng.Uniform(0.3, 1.0);
    d = glm::normalize(d + amount * (std::cos(phi) * u + std::sin(phi) * v) + lift * (up - d));
  }
  ComputeFrames(b, dir, side);
}

/// Linear taper root->tip, then the zero-width tail.
void SetWidths(Random& rng, GroundTruthBranch& b, double rootWidth, double zeroFraction)
{
  const std::size_t n = b.Joints.size();
  const double tipRatio = rng.Uniform(0.25, 0.4);
  b.Widths.resize(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double t = n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0;
    b.Widths[i] = rootWidth * (1.0 - (1.0 - tipRatio) * t);
  }
  if (zeroFraction > 0.0 && n > 1)
  {
    // keep the root so every branch still has a width to attach children to
    const std::size_t zeros = std::min(n - 1,
      std::max<std::size_t>(
        1, static_cast<std::size_t>(std::lround(zeroFraction * static_cast<double>(n)))));
    std::fill(b.Widths.end() - static_cast<std::ptrdiff_t>(zeros), b.Widths.end(), 0.0);
  }
}

int ChildCount(int base, int jitter, bool whorls)
{
  int c = std::max(1, base + jitter);
  if (whorls)
  {
    c = std::max(3, (c + 1) / 3 * 3);
  }
  return c;
}

int BaseChildren(const TreeGeneratorOptions& options, int parentLevel)
{
  const auto& c = options.ChildrenPerBranch;
  if (c.empty())
  {
    return 1;
  }
  return c[std::min(static_cast<std::size_t>(parentLevel), c.size() - 1)];
}

int ClampLevels(int levels)
{
  return std::min(5, std::max(1, levels));
}

double MeanChildren(int base, bool whorls)
{
  return (ChildCount(base, -1, whorls) + ChildCount(base, 0, whorls) +
           ChildCount(base, 1, whorls)) /
    3.0;
}

/// Attach point, width and frame at arc fraction `t` of `p`.
struct Station
{
  glm::dvec3 Point, Tangent, Side;
  double Width;
};

Station StationAt(const GroundTruthBranch& p, const std::vector<double>& arc, double t)
{
  const double target = t * arc.back();
  std::size_t k =
    static_cast<std::size_t>(std::upper_bound(arc.begin(), arc.end(), target) - arc.begin());
  k = std::min(std::max<std::size_t>(k, 1), arc.size() - 1) - 1;
  const double segment = arc[k + 1] - arc[k];
  const double s = segment > 0.0 ? std::min(1.0, std::max(0.0, (target - arc[k]) / segment)) : 0.0;
  Station st;
  st.Point = p.Joints[k] + s * (p.Joints[k + 1] - p.Joints[k]);
  st.Width = p.Widths[k] + s * (p.Widths[k + 1] - p.Widths[k]);
  st.Tangent = glm::normalize(p.Tangents[k] + s * (p.Tangents[k + 1] - p.Tangents[k]));
  st.Side = Orthogonalize(p.Sides[k] + s * (p.Sides[k + 1] - p.Sides[k]), st.Tangent);
  return st;
}

std::string BranchName(const TreeGeneratorOptions& options, int level, long number)
{
  char buf[64];
  if (options.Names == NameStyle::Lowercase)
  {
    std::snprintf(buf, sizeof(buf), "%03ld", number);
  }
  else
  {
    std::snprintf(buf, sizeof(buf), "%ld", number);
  }
  return LevelPrefix(options, level) + buf;
}

/// Append-only text buffer, flushed to a stream in large blocks when it has one.
class ObjText
{
public:
  explicit ObjText(std::ostream* out, const char* eol)
    : Out(out)
    , Eol(eol)
  {
    this->Text.reserve(out ? (8u << 20) : (1u << 20));
  }

  void Raw(const char* s) { this->Text.append(s); }
  void Raw(const std::string& s) { this->Text.append(s); }
  void EndLine()
  {
    this->Text.append(this->Eol);
    if (this->Out && this->Text.size() > (4u << 20))
    {
      this->Flush();
    }
  }
  void Line(const std::string& s)
  {
    this->Text.append(s);
    this->EndLine();
  }
  void Number(double v)
  {
    char buf[40];
    buf[0] = ' ';
    const auto r = std::to_chars(buf + 1, buf + sizeof(buf), v, std::chars_format::general, 6);
    this->Text.append(buf, r.ptr);
  }
  void Integer(long long v)
  {
    char buf[24];
    buf[0] = ' ';
    const auto r = std::to_chars(buf + 1, buf + sizeof(buf), v);
    this->Text.append(buf, r.ptr);
  }
  void Vertex(const glm::dvec3& p)
  {
    this->Text.push_back('v');
    this->Number(p.x);
    this->Number(p.y);
    this->Number(p.z);
    this->EndLine();
  }
  void Flush()
  {
    if (this->Out)
    {
      this->Out->write(this->Text.data(), static_cast<std::streamsize>(this->Text.size()));
      this->Written += this->Text.size();
      this->Text.clear();
    }
  }
  std::size_t Size() const { return this->Written + this->Text.size(); }
  std::string Take() { return std::move(this->Text); }

private:
  std::ostream* Out;
  const char* Eol;
  std::string Text;
  std::size_t Written = 0;
};

/// Writes branches and leaves; vertex numbering is global across the file.
class Writer
{
public:
  Writer(const GeneratedTree& tree, const TreeGeneratorOptions& options, ObjText& text)
    : Tree(tree)
    , Options(options)
    , Text(text)
    , Rng(
        options.Seed * 2654435761u + 0x9E3779B9u) // own stream: layout tweaks don't move the shape
  {
  }

  void Run()
  {
    const char* layout[] = { "quads", "triangle pairs", "tube", "arbaro" };
    char header[256];
    std::snprintf(header,
      sizeof(header),
      "# Xfrog-style tree export (synthetic, TreeRemodel TreeGenerator), seed %u",
      this->Options.Seed);
    this->Text.Line(header);
    std::snprintf(header,
      sizeof(header),
      "# %zu branches, %zu levels, layout %s, %zu leaves",
      this->Tree.Branches.size(),
      this->Tree.LevelNames.size(),
      layout[static_cast<int>(this->Options.Layout)],
      this->Tree.NumLeaves);
    this->Text.Line(header);
    this->Text.Line("mtllib tree.mtl");

    const bool arbaro = this->Options.Layout == SectionLayout::Arbaro;
    int group = -1;
    for (std::size_t i = 0; i < this->Tree.Branches.size(); ++i)
    {
      const GroundTruthBranch& b = this->Tree.Branches[i];
      if (arbaro)
      {
        if (b.Level != group)
        {
          group = b.Level;
          this->Text.Line("g " + this->Tree.LevelNames[static_cast<std::size_t>(group)]);
          this->Text.Line("usemtl bark");
        }
        this->Text.Raw("s");
        this->Text.Integer(static_cast<long long>(i + 1));
        this->Text.EndLine();
      }
      else if (this->Options.Grouping == BranchGrouping::PerBranch)
      {
        this->Text.Line("g " + b.Name);
        this->Text.Line("usemtl bark");
      }
      else if (i == 0)
      {
        if (this->Options.Grouping == BranchGrouping::OneObject)
        {
          this->Text.Line("o tree");
        }
        this->Text.Line("usemtl bark");
      }
      this->WriteBranch(b);
    }
    if (arbaro && this->Tree.NumLeaves > 0)
    {
      this->Text.Line("s off");
    }
    for (std::size_t l = 0; l < this->Tree.LeafBranch.size(); ++l)
    {
      this->WriteLeaf(
        l + 1, this->Tree.Branches[static_cast<std::size_t>(this->Tree.LeafBranch[l])]);
    }
    this->Text.Flush();
  }

private:
  void WriteBranch(const GroundTruthBranch& b)
  {
    const int n = static_cast<int>(b.Joints.size());
    const bool reverse = this->Options.ReverseSomeBranches && this->Rng.Chance(0.5);
    this->Order.clear();
    for (int i = 0; i < n; ++i)
    {
      const int j = reverse ? n - 1 - i : i;
      this->Order.push_back(j);
      if (this->Options.DuplicateSomeSquares && this->Rng.Chance(0.05))
      {
        this->Order.push_back(j);
      }
    }

    if (this->Options.Layout == SectionLayout::Tube &&
      (this->Options.RingVertices != 4 || this->Options.TipEnd != TubeEnd::Open ||
        this->Options.CapBase))
    {
      this->WriteRingTube(b);
      return;
    }
    const long long first = this->VertexCount + 1;
    for (const int j : this->Order)
    {
      const glm::dvec3& c = b.Joints[static_cast<std::size_t>(j)];
      const double h = 0.5 * b.Widths[static_cast<std::size_t>(j)];
      const glm::dvec3 s = h * b.Sides[static_cast<std::size_t>(j)];
      const glm::dvec3 v = h *
        glm::cross(b.Tangents[static_cast<std::size_t>(j)], b.Sides[static_cast<std::size_t>(j)]);
      // counter-clockwise seen from the tip, so the face normal is the tangent
      this->Text.Vertex(c + s + v);
      this->Text.Vertex(c - s + v);
      this->Text.Vertex(c - s - v);
      this->Text.Vertex(c + s - v);
    }
    this->VertexCount += 4 * static_cast<long long>(this->Order.size());

    this->Faces.clear();
    const long long squares = static_cast<long long>(this->Order.size());
    switch (this->Options.Layout)
    {
      case SectionLayout::Quads:
      case SectionLayout::Arbaro:
        for (long long q = 0; q < squares; ++q)
        {
          const long long a = first + 4 * q;
          this->Faces.push_back({ a, a + 1, a + 2, a + 3 });
        }
        break;
      case SectionLayout::TrianglePairs:
        for (long long q = 0; q < squares; ++q)
        {
          const long long a = first + 4 * q;
          this->Faces.push_back({ a, a + 1, a + 2, 0 });
          this->Faces.push_back({ a, a + 2, a + 3, 0 });
        }
        break;
      case SectionLayout::Tube:
        if (squares == 1)
        {
          this->Faces.push_back({ first, first + 1, first + 2, first + 3 });
        }
        for (long long q = 0; q + 1 < squares; ++q)
        {
          const long long a = first + 4 * q;
          const long long c = a + 4;
          for (long long k = 0; k < 4; ++k)
          {
            const long long k1 = (k + 1) % 4;
            this->Faces.push_back({ a + k, a + k1, c + k1, c + k });
          }
        }
        break;
    }
    if (this->Options.ShuffleFaces)
    {
      for (std::size_t i = this->Faces.size(); i > 1; --i)
      {
        std::swap(this->Faces[i - 1],
          this->Faces[static_cast<std::size_t>(this->Rng.Integer(0, static_cast<int>(i - 1)))]);
      }
    }
    for (const auto& f : this->Faces)
    {
      this->WriteFace(f);
    }
  }

  /// The tube layout with rings of RingVertices vertices on the circle of the joint's width
  /// (diameter), its tip open, closed by an apex at the last joint (a cone: the last ring is
  /// left out), by one polygon or by a centre fan, and its base open or capped.
  void WriteRingTube(const GroundTruthBranch& b)
  {
    const int n = static_cast<int>(this->Order.size());
    const int k = std::max(3, this->Options.RingVertices);
    const bool apex = this->Options.TipEnd == TubeEnd::Apex && n >= 2;
    const int rings = apex ? n - 1 : n;
    const long long first = this->VertexCount + 1;
    for (int r = 0; r < rings; ++r)
    {
      const auto j = static_cast<std::size_t>(this->Order[static_cast<std::size_t>(r)]);
      // Four vertices make a square of side Width (Xfrog's); more or fewer lie on the circle
      // of diameter Width.
      const double radius = (k == 4 ? 0.5 * std::sqrt(2.0) : 0.5) * b.Widths[j];
      const glm::dvec3 u = b.Sides[j], v = glm::cross(b.Tangents[j], b.Sides[j]);
      for (int i = 0; i < k; ++i)
      {
        const double a = 2.0 * Pi * (i + 0.5) / k;
        this->Text.Vertex(b.Joints[j] + radius * (std::cos(a) * u + std::sin(a) * v));
      }
    }
    this->VertexCount += static_cast<long long>(rings) * k;
    auto ring = [first, k](int r, int i)
    { return first + static_cast<long long>(r) * k + (i % k); };
    this->Faces.clear();
    std::vector<std::vector<long long>> polygons;
    for (int r = 0; r + 1 < rings; ++r)
    {
      for (int i = 0; i < k; ++i)
      {
        this->Faces.push_back({ ring(r, i), ring(r, i + 1), ring(r + 1, i + 1), ring(r + 1, i) });
      }
    }
    // Ends: a point (apex or fan centre) joined to a ring by triangles, or one polygon.
    auto point = [this](const glm::dvec3& p)
    {
      this->Text.Vertex(p);
      return ++this->VertexCount;
    };
    auto fan = [&](int r, long long centre, bool outward)
    {
      for (int i = 0; i < k; ++i)
      {
        if (outward)
        {
          this->Faces.push_back({ ring(r, i), ring(r, i + 1), centre, 0 });
        }
        else
        {
          this->Faces.push_back({ ring(r, i + 1), ring(r, i), centre, 0 });
        }
      }
    };
    auto polygon = [&](int r, bool outward)
    {
      std::vector<long long> p;
      for (int i = 0; i < k; ++i)
      {
        p.push_back(ring(r, outward ? i : k - i));
      }
      polygons.push_back(p);
    };
    const auto last = static_cast<std::size_t>(this->Order.back());
    const auto firstJoint = static_cast<std::size_t>(this->Order.front());
    if (apex)
    {
      fan(rings - 1, point(b.Joints[last]), true);
    }
    else if (this->Options.TipEnd == TubeEnd::CentreFan)
    {
      fan(rings - 1, point(b.Joints[last]), true);
    }
    else if (this->Options.TipEnd == TubeEnd::Polygon)
    {
      polygon(rings - 1, true);
    }
    if (this->Options.CapBase && rings >= 1)
    {
      if (k >= 5)
      {
        polygon(0, false);
      }
      else
      {
        fan(0, point(b.Joints[firstJoint]), false);
      }
    }
    if (this->Options.ShuffleFaces)
    {
      for (std::size_t i = this->Faces.size(); i > 1; --i)
      {
        std::swap(this->Faces[i - 1],
          this->Faces[static_cast<std::size_t>(this->Rng.Integer(0, static_cast<int>(i - 1)))]);
      }
    }
    for (const auto& f : this->Faces)
    {
      this->WriteFace(f);
    }
    for (const auto& p : polygons)
    {
      this->Text.Raw("f");
      for (const long long idx : p)
      {
        this->Text.Integer(this->Options.NegativeIndices ? idx - this->VertexCount - 1 : idx);
      }
      this->Text.EndLine();
    }
  }

  /// A leaf quad in the plane of the tip's tangent and side, just beyond the tip.
  void WriteLeaf(std::size_t number, const GroundTruthBranch& b)
  {
    if (this->Options.Grouping == BranchGrouping::PerBranch)
    {
      this->Text.Line("g Leaf" + std::to_string(number));
      this->Text.Line("usemtl leaf");
    }
    for (const glm::dvec3& corner : LeafCardCorners(b))
    {
      this->Text.Vertex(corner);
    }
    const long long a = this->VertexCount + 1;
    this->VertexCount += 4;
    this->WriteFace({ a, a + 1, a + 2, a + 3 });
  }

  void WriteFace(const std::array<long long, 4>& f)
  {
    this->Text.Raw("f");
    for (const long long idx : f)
    {
      if (idx == 0)
      {
        break; // triangle
      }
      this->Text.Integer(this->Options.NegativeIndices ? idx - this->VertexCount - 1 : idx);
    }
    this->Text.EndLine();
  }

  const GeneratedTree& Tree;
  const TreeGeneratorOptions& Options;
  ObjText& Text;
  Random Rng;
  long long VertexCount = 0;
  std::vector<int> Order;
  std::vector<std::array<long long, 4>> Faces;
};

/// Grows the branches of levels 1.. of the tree whose trunk is tree.Branches[trunkIndex]
/// (the last branch so far), level by level, appended after it.
void GrowLevels(Random& rng,
  const TreeGeneratorOptions& options,
  int levels,
  const glm::dvec3& up,
  double zeroFraction,
  std::size_t trunkIndex,
  GeneratedTree& tree,
  std::vector<double>& arc)
{
  std::size_t levelBegin = trunkIndex, levelEnd = trunkIndex + 1;
  for (int level = 1; level < levels; ++level)
  {
    const int base = BaseChildren(options, level - 1);
    const int sections = SectionsForLevel(options, level);
    const bool lowest = level == levels - 1;
    for (std::size_t pi = levelBegin; pi < levelEnd; ++pi)
    {
      // copy what we need: push_back below may reallocate Branches
      const GroundTruthBranch parent = tree.Branches[pi];
      arc.assign(1, 0.0);
      for (std::size_t i = 1; i < parent.Joints.size(); ++i)
      {
        arc.push_back(arc.back() + glm::distance(parent.Joints[i], parent.Joints[i - 1]));
      }
      const double parentLength = arc.back();
      // attach only where the parent still has width (before its zero tail)
      double hi = 0.95;
      const auto firstZero = std::find(parent.Widths.begin(), parent.Widths.end(), 0.0);
      if (firstZero != parent.Widths.end())
      {
        hi = std::min(hi,
          0.98 * arc[static_cast<std::size_t>(firstZero - parent.Widths.begin())] / parentLength);
      }
      const double lo = std::min(0.1, 0.5 * hi);

      const int count = ChildCount(base, rng.Integer(-1, 1), options.Whorls);
      const int perGroup = options.Whorls ? 3 : 1;
      for (int g = 0; g < count / perGroup; ++g)
      {
        const double t = rng.Uniform(lo, hi);
        const Station st = StationAt(parent, arc, t);
        const glm::dvec3 v = glm::cross(st.Tangent, st.Side);
        const double phi0 = rng.Uniform(0.0, 2.0 * Pi);
        for (int j = 0; j < perGroup; ++j)
        {
          const double phi =
            phi0 + j * (2.0 * Pi / 3.0) + (perGroup > 1 ? rng.Uniform(-0.2, 0.2) : 0.0);
          const double theta = rng.Uniform(30.0, 70.0) * (Pi / 180.0);
          const glm::dvec3 radial = std::cos(phi) * st.Side + std::sin(phi) * v;
          const glm::dvec3 dir =
            glm::normalize(std::cos(theta) * st.Tangent + std::sin(theta) * radial);
          // root a little off the centre line towards the child, still inside the parent
          const glm::dvec3 root = st.Point + rng.Uniform(0.0, 0.08) * st.Width * radial;
          int n = sections;
          if (lowest && options.SingleSquareTwigs && rng.Chance(0.05))
          {
            n = 1;
          }
          GroundTruthBranch child;
          child.Level = level;
          child.Tree = parent.Tree;
          child.Parent = static_cast<int>(pi);
          child.AttachPoint = st.Point;
          child.AttachParameter = t;
          Grow(rng,
            child,
            root,
            dir,
            Orthogonalize(st.Tangent, dir),
            up,
            parentLength * rng.Uniform(0.35, 0.6),
            n,
            0.1,
            0.03);
          SetWidths(rng, child, st.Width * rng.Uniform(0.6, 0.8), zeroFraction);
          tree.Branches.push_back(std::move(child));
        }
      }
    }
    levelBegin = levelEnd;
    levelEnd = tree.Branches.size();
  }
}

} // namespace

int SectionsForLevel(const TreeGeneratorOptions& options, int level)
{
  const int levels = ClampLevels(options.Levels);
  const int lowest = std::max(1, options.SectionsPerBranch);
  int n = static_cast<int>(std::lround(lowest * std::pow(1.5, levels - 1 - level)));
  if (level < levels - 1)
  {
    n = std::max(n, 3); // a parent needs segments to attach children between joints
  }
  if (level == 0)
  {
    n = std::max(n, 12);
  }
  return n;
}

std::string LevelPrefix(const TreeGeneratorOptions& options, int level)
{
  static const char* const capitalized[] = { "Trunk", "Branch", "Twig", "Shoot", "Sprig" };
  static const char* const lowercase[] = { "trunk_", "limb_", "twig_", "shoot_", "sprig_" };
  static const char* const uppercase[] = { "TRUNK", "LIMB", "TWIG", "SHOOT", "SPRIG" };
  level = std::min(4, std::max(0, level));
  if (options.Layout == SectionLayout::Arbaro)
  {
    return level == 0 ? std::string("trunk") : "stems_" + std::to_string(level);
  }
  switch (options.Names)
  {
    case NameStyle::Lowercase:
      return lowercase[level];
    case NameStyle::Uppercase:
      return uppercase[level];
    case NameStyle::Capitalized:
    default:
      return capitalized[level];
  }
}

double ExpectedBranchCount(const TreeGeneratorOptions& options)
{
  const int levels = ClampLevels(options.Levels);
  double total = 1.0, perLevel = 1.0;
  for (int l = 1; l < levels; ++l)
  {
    perLevel *= MeanChildren(BaseChildren(options, l - 1), options.Whorls);
    total += perLevel;
  }
  return total;
}

TreeGeneratorOptions OptionsForBranchCount(std::size_t targetBranches, int levels)
{
  TreeGeneratorOptions options;
  options.Levels = ClampLevels(levels);
  options.ChildrenPerBranch.assign(static_cast<std::size_t>(std::max(1, options.Levels - 1)), 1);
  if (options.Levels == 1)
  {
    return options;
  }
  const double target = std::max(1.0, static_cast<double>(targetBranches));
  // equal fan-out c with 1 + c + ... + c^(levels-1) = target, by bisection
  double lo = 1.0, hi = std::max(2.0, target);
  for (int it = 0; it < 200; ++it)
  {
    const double c = 0.5 * (lo + hi);
    double sum = 0.0, power = 1.0;
    for (int l = 0; l < options.Levels; ++l, power *= c)
    {
      sum += power;
    }
    (sum < target ? lo : hi) = c;
  }
  // Search integer fan-outs around c. The trunk's +-1 jitter scales the whole tree,
  // so prefer mixes with a wider first level: minimize |mean - target| + 2 sigma.
  const int slots = options.Levels - 1;
  const int cLow = std::max(1, static_cast<int>(lo / 2.0));
  const int cHigh = static_cast<int>(3.0 * lo) + 2;
  std::vector<int> trial(static_cast<std::size_t>(slots), cLow), best = trial;
  double bestScore = -1.0;
  for (;;)
  {
    options.ChildrenPerBranch = trial;
    // Var(total) = sum over levels of (#parents) * Var(jitter) * (subtree size)^2
    double variance = 0.0, parents = 1.0;
    for (int l = 0; l < slots; ++l)
    {
      double subtree = 1.0, below = 1.0;
      for (int k = l + 1; k < slots; ++k)
      {
        below *= MeanChildren(trial[static_cast<std::size_t>(k)], false);
        subtree += below;
      }
      const double m = MeanChildren(trial[static_cast<std::size_t>(l)], false);
      double jitterVar = 0.0;
      for (int j = -1; j <= 1; ++j)
      {
        const double d = ChildCount(trial[static_cast<std::size_t>(l)], j, false) - m;
        jitterVar += d * d / 3.0;
      }
      variance += parents * jitterVar * subtree * subtree;
      parents *= m;
    }
    const double score =
      std::abs(ExpectedBranchCount(options) - target) + 2.0 * std::sqrt(variance);
    if (bestScore < 0.0 || score < bestScore)
    {
      bestScore = score;
      best = trial;
    }
    int l = 0;
    while (l < slots && ++trial[static_cast<std::size_t>(l)] > cHigh)
    {
      trial[static_cast<std::size_t>(l++)] = cLow;
    }
    if (l == slots)
    {
      break;
    }
  }
  options.ChildrenPerBranch = best;
  return options;
}

GeneratedTree GenerateTree(const TreeGeneratorOptions& options)
{
  GeneratedTree tree;
  Random rng(options.Seed);
  const int levels = ClampLevels(options.Levels);
  const glm::dvec3 up = options.ZUp ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
  const double zeroFraction = std::min(1.0, std::max(0.0, options.ZeroWidthFraction));

  for (int l = 0; l < levels; ++l)
  {
    std::string name = LevelPrefix(options, l);
    if (!name.empty() && name.back() == '_')
    {
      name.pop_back();
    }
    tree.LevelNames.push_back(name);
  }

  // Several trees stand on a square grid in the ground plane, far enough apart that no
  // crown reaches another (so each branch's true parent is also its nearest).
  const int trees = std::max(1, options.Trees);
  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(trees))));
  const double spacing =
    options.TreeSpacing > 0.0 ? options.TreeSpacing : 2.0 * options.TrunkLength;
  const glm::dvec3 across = glm::dvec3(1, 0, 0);
  const glm::dvec3 depthAxis = glm::cross(across, up);
  std::vector<double> arc;
  for (int treeIndex = 0; treeIndex < trees; ++treeIndex)
  {
    const glm::dvec3 base = trees == 1 ? glm::dvec3(0.0)
                                       : spacing *
        (static_cast<double>(treeIndex % columns) * across +
          static_cast<double>(treeIndex / columns) * depthAxis);
    // Trunk: straight up with gentle wobble pulled back to vertical.
    {
      GroundTruthBranch trunk;
      trunk.Level = 0;
      trunk.Tree = treeIndex;
      Grow(rng,
        trunk,
        base,
        up,
        glm::dvec3(1, 0, 0),
        up,
        options.TrunkLength,
        SectionsForLevel(options, 0),
        0.04,
        0.2);
      SetWidths(rng, trunk, options.TrunkWidth, zeroFraction);
      trunk.AttachPoint = base;
      tree.Branches.push_back(std::move(trunk));
    }
    GrowLevels(rng, options, levels, up, zeroFraction, tree.Branches.size() - 1, tree, arc);
  }
  std::vector<long> numbers(static_cast<std::size_t>(levels), 0);
  for (std::size_t i = 0; i < tree.Branches.size(); ++i)
  {
    GroundTruthBranch& b = tree.Branches[i];
    if (options.Layout == SectionLayout::Arbaro)
    {
      // smoothing groups are numbered through the file, in branch order
      b.Name = tree.LevelNames[static_cast<std::size_t>(b.Level)] + "/s" + std::to_string(i + 1);
    }
    else
    {
      b.Name = BranchName(options, b.Level, ++numbers[static_cast<std::size_t>(b.Level)]);
    }
    if (options.Leaves && b.Level == levels - 1)
    {
      tree.LeafBranch.push_back(static_cast<int>(i));
      // Truth: the segment of the branch's joints nearest to the card.
      int segment = 0;
      glm::dvec3 attach = b.Joints.front();
      double best = std::numeric_limits<double>::infinity();
      for (const glm::dvec3& corner : LeafCardCorners(b))
      {
        for (std::size_t k = 0; k + 1 < std::max<std::size_t>(b.Joints.size(), 2); ++k)
        {
          const glm::dvec3 a = b.Joints[k], e = b.Joints[std::min(k + 1, b.Joints.size() - 1)];
          const glm::dvec3 d = e - a;
          const double dd = glm::dot(d, d);
          const double t = dd > 0.0 ? std::clamp(glm::dot(corner - a, d) / dd, 0.0, 1.0) : 0.0;
          const glm::dvec3 c = a + t * d;
          if (glm::distance(c, corner) < best)
          {
            best = glm::distance(c, corner);
            segment = static_cast<int>(k);
            attach = c;
          }
        }
      }
      tree.LeafSegment.push_back(segment);
      tree.LeafAttachPoint.push_back(attach);
    }
  }
  tree.NumLeaves = tree.LeafBranch.size();
  return tree;
}

std::size_t WriteXfrogObj(const GeneratedTree& tree,
  const TreeGeneratorOptions& options,
  std::ostream& out)
{
  ObjText text(&out, options.CrlfLineEnds ? "\r\n" : "\n");
  Writer(tree, options, text).Run();
  return text.Size();
}

std::string XfrogObjText(const GeneratedTree& tree, const TreeGeneratorOptions& options)
{
  ObjText text(nullptr, options.CrlfLineEnds ? "\r\n" : "\n");
  Writer(tree, options, text).Run();
  return text.Take();
}

bool WriteXfrogObjFile(const GeneratedTree& tree,
  const TreeGeneratorOptions& options,
  const std::string& path,
  std::string& error)
{
  std::ofstream out(path, std::ios::binary);
  if (!out)
  {
    error = "cannot open '" + path + "' for writing";
    return false;
  }
  WriteXfrogObj(tree, options, out);
  out.close();
  if (!out)
  {
    error = "error while writing '" + path + "'";
    return false;
  }
  return true;
}

} // namespace treeremodel
