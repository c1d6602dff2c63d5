// SPDX-License-Identifier: BSD-3-Clause
#include "BranchWrapper.h"
#include "ChainTestUtilities.h"
#include "Skeleton.h"
#include "SkinWeights.h"
#include "TreeGenerator.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

using glm::dvec3;
using namespace treeremodel;

namespace
{

double ScaleOf(const WrappedMesh& m)
{
  dvec3 lo(1e300), hi(-1e300);
  for (const dvec3& p : m.Points)
  {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  return glm::distance(lo, hi);
}

dvec3 ClosestOnSegment(const dvec3& p, const dvec3& a, const dvec3& b)
{
  const dvec3 d = b - a;
  const double l2 = glm::dot(d, d);
  const double t = l2 > 0.0 ? std::min(1.0, std::max(0.0, glm::dot(p - a, d) / l2)) : 0.0;
  return a + t * d;
}

std::uint64_t Key(int a, int b)
{
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
    static_cast<std::uint32_t>(b);
}

// --- Moller 1997 triangle-triangle intersection (with the coplanar case) ---

bool CoplanarOverlap(const dvec3& n, const dvec3* a, const dvec3* b)
{
  // project on the dominant plane, then edge-edge and containment tests
  int i0 = 0, i1 = 1;
  const dvec3 an = glm::abs(n);
  if (an.x >= an.y && an.x >= an.z)
  {
    i0 = 1;
    i1 = 2;
  }
  else if (an.y >= an.z)
  {
    i0 = 0;
    i1 = 2;
  }
  auto p2 = [&](const dvec3& p) { return glm::dvec2(p[i0], p[i1]); };
  auto cross2 = [](glm::dvec2 u, glm::dvec2 v) { return u.x * v.y - u.y * v.x; };
  auto segs = [&](glm::dvec2 p, glm::dvec2 q, glm::dvec2 r, glm::dvec2 s)
  {
    const double d1 = cross2(q - p, r - p), d2 = cross2(q - p, s - p);
    const double d3 = cross2(s - r, p - r), d4 = cross2(s - r, q - r);
    return d1 * d2 < 0.0 && d3 * d4 < 0.0;
  };
  auto inside = [&](glm::dvec2 p, const dvec3* t)
  {
    const glm::dvec2 A = p2(t[0]), B = p2(t[1]), C = p2(t[2]);
    const double s1 = cross2(B - A, p - A), s2 = cross2(C - B, p - B), s3 = cross2(A - C, p - C);
    return (s1 > 0 && s2 > 0 && s3 > 0) || (s1 < 0 && s2 < 0 && s3 < 0);
  };
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      if (segs(p2(a[i]), p2(a[(i + 1) % 3]), p2(b[j]), p2(b[(j + 1) % 3])))
      {
        return true;
      }
    }
  }
  return inside(p2(a[0]), b) || inside(p2(b[0]), a);
}

bool Intervals(const dvec3* v, const double* d, const dvec3& D, double& t0, double& t1)
{
  // the vertex alone on its side of the other plane
  int k;
  if (d[0] * d[1] > 0.0)
  {
    k = 2;
  }
  else if (d[0] * d[2] > 0.0)
  {
    k = 1;
  }
  else if (d[1] * d[2] > 0.0 || d[0] != 0.0)
  {
    k = 0;
  }
  else if (d[1] != 0.0)
  {
    k = 1;
  }
  else
  {
    k = 2;
  }
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const double pk = glm::dot(D, v[k]), pi = glm::dot(D, v[i]), pj = glm::dot(D, v[j]);
  t0 = pk + (pi - pk) * d[k] / (d[k] - d[i]);
  t1 = pk + (pj - pk) * d[k] / (d[k] - d[j]);
  if (t0 > t1)
  {
    std::swap(t0, t1);
  }
  return true;
}

bool TrianglesIntersect(const dvec3* a, const dvec3* b)
{
  const dvec3 n2 = glm::cross(b[1] - b[0], b[2] - b[0]);
  const double d2 = -glm::dot(n2, b[0]);
  double da[3];
  for (int i = 0; i < 3; ++i)
  {
    da[i] = glm::dot(n2, a[i]) + d2;
  }
  if ((da[0] > 0 && da[1] > 0 && da[2] > 0) || (da[0] < 0 && da[1] < 0 && da[2] < 0))
  {
    return false;
  }
  const dvec3 n1 = glm::cross(a[1] - a[0], a[2] - a[0]);
  const double d1 = -glm::dot(n1, a[0]);
  double db[3];
  for (int i = 0; i < 3; ++i)
  {
    db[i] = glm::dot(n1, b[i]) + d1;
  }
  if ((db[0] > 0 && db[1] > 0 && db[2] > 0) || (db[0] < 0 && db[1] < 0 && db[2] < 0))
  {
    return false;
  }
  if (da[0] == 0 && da[1] == 0 && da[2] == 0)
  {
    return CoplanarOverlap(n1, a, b);
  }
  const dvec3 D = glm::cross(n1, n2);
  double a0, a1, b0, b1;
  Intervals(a, da, D, a0, a1);
  Intervals(b, db, D, b0, b1);
  return !(a1 < b0 || b1 < a0);
}

struct MeshReport
{
  std::size_t Components = 0;
  std::size_t BoundaryEdges = 0;
  std::size_t NonManifoldEdges = 0;
  std::size_t BadBoundary = 0;
  double Volume = 0.0;
  double MinArea = 1e300, MinAngle = 1e300;
  std::size_t InwardBranches = 0; ///< not counting displaced children (see CheckMesh)
  std::size_t InwardDisplaced = 0;
  std::size_t Displaced = 0;
  std::size_t Branches = 0;
};

/// Displaced children over all the trees a test wrapped: they must stay rare.
struct DisplacedTally
{
  std::size_t Displaced = 0, Branches = 0, Inward = 0;
  void Add(const MeshReport& r)
  {
    Displaced += r.Displaced;
    Branches += r.Branches;
    Inward += r.InwardDisplaced;
  }
  void Check(const char* test) const
  {
    std::printf("[ displaced ] %s: %zu of %zu children displaced (%zu of them inward)\n",
      test,
      Displaced,
      Branches,
      Inward);
    EXPECT_LT(double(Displaced), 0.05 * double(Branches)) << test;
  }
};

/// The topological and geometric checks every wrapped tree must pass.
MeshReport CheckMesh(const Skeleton& s, const WrappedMesh& m, const std::string& what)
{
  MeshReport r;
  const std::size_t nv = m.Points.size(), nf = m.Triangles.size();
  EXPECT_EQ(m.TextureCoords.size(), nv) << what;
  EXPECT_EQ(m.PointBranch.size(), nv) << what;
  EXPECT_EQ(m.PointJoint.size(), nv) << what;
  EXPECT_EQ(m.PointInfluenceBones.size(), nv) << what;
  EXPECT_EQ(m.PointInfluenceWeights.size(), nv) << what;
  EXPECT_EQ(m.OverfullVertices, 0u) << what;
  EXPECT_EQ(m.TriangleBranch.size(), nf) << what;
  EXPECT_EQ(m.TriangleLevel.size(), nf) << what;
  EXPECT_EQ(m.TriangleArea.size(), nf) << what;
  EXPECT_EQ(m.BaseRing.size(), 4u) << what;
  // Construction weights: a positive multiple of 0.5 in each used slot, 0 in the rest.
  std::size_t badWeights = 0;
  for (std::size_t v = 0; v < nv && v < m.PointInfluenceWeights.size(); ++v)
  {
    for (int k = 0; k < MaxPointInfluences; ++k)
    {
      const float w = m.PointInfluenceWeights[v][k];
      const bool used = m.PointInfluenceBones[v][k] >= 0;
      badWeights += used ? !(w > 0.f && std::fmod(w, 0.5f) == 0.f) : w != 0.f;
    }
  }
  EXPECT_EQ(badWeights, 0u) << what;

  // Directed edges: each used once, each interior one once in each direction.
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(3 * nf);
  for (const auto& t : m.Triangles)
  {
    for (int i = 0; i < 3; ++i)
    {
      if (++directed[Key(t[i], t[(i + 1) % 3])] > 1)
      {
        ++r.NonManifoldEdges;
      }
    }
  }
  std::set<std::uint64_t> expectedBoundary;
  for (int i = 0; i < 4 && m.BaseRing.size() == 4; ++i)
  {
    expectedBoundary.insert(Key(m.BaseRing[i], m.BaseRing[(i + 1) % 4]));
  }
  for (const auto& e : directed)
  {
    const int a = static_cast<int>(e.first >> 32), b = static_cast<int>(e.first & 0xffffffffu);
    if (!directed.count(Key(b, a)))
    {
      ++r.BoundaryEdges;
      if (!expectedBoundary.count(e.first))
      {
        ++r.BadBoundary;
      }
    }
  }

  // Connected components (union-find over triangle corners); every point is used.
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x)
  {
    while (parent[x] != x)
    {
      x = parent[x] = parent[parent[x]];
    }
    return x;
  };
  std::vector<char> used(nv, 0);
  for (const auto& t : m.Triangles)
  {
    for (int i = 0; i < 3; ++i)
    {
      used[t[i]] = 1;
      parent[find(t[i])] = find(t[(i + 1) % 3]);
    }
  }
  for (std::size_t v = 0; v < nv; ++v)
  {
    EXPECT_TRUE(used[v]) << what << ": unused point " << v;
    r.Components += find(static_cast<int>(v)) == static_cast<int>(v) ? 1 : 0;
  }

  // Signed volume of the surface closed by a fan over the base ring.
  const double scale = ScaleOf(m);
  auto vol = [](const dvec3& a, const dvec3& b, const dvec3& c)
  { return glm::dot(a, glm::cross(b, c)) / 6.0; };
  for (const auto& t : m.Triangles)
  {
    r.Volume += vol(m.Points[t[0]], m.Points[t[1]], m.Points[t[2]]);
  }
  if (m.BaseRing.size() == 4)
  {
    dvec3 c(0.0);
    for (int id : m.BaseRing)
    {
      c += 0.25 * m.Points[id];
    }
    for (int i = 0; i < 4; ++i)
    {
      r.Volume += vol(c, m.Points[m.BaseRing[(i + 1) % 4]], m.Points[m.BaseRing[i]]);
    }
  }

  // Degeneracy, and per branch: normals point away from the branch's bones on average.
  std::vector<double> outward(s.Branches.size(), 0.0);
  for (std::size_t f = 0; f < nf; ++f)
  {
    const auto& t = m.Triangles[f];
    const dvec3 p[3] = { m.Points[t[0]], m.Points[t[1]], m.Points[t[2]] };
    const dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double area = 0.5 * glm::length(n);
    r.MinArea = std::min(r.MinArea, area / (scale * scale));
    EXPECT_NEAR(m.TriangleArea[f], area, 1e-9 * area + 1e-300) << what;
    for (int i = 0; i < 3; ++i)
    {
      const dvec3 e1 = glm::normalize(p[(i + 1) % 3] - p[i]);
      const dvec3 e2 = glm::normalize(p[(i + 2) % 3] - p[i]);
      r.MinAngle = std::min(r.MinAngle, std::acos(std::min(1.0, glm::dot(e1, e2))));
    }
    const int b = m.TriangleBranch[f];
    EXPECT_EQ(m.TriangleLevel[f], s.Branches[b].Level) << what;
    const dvec3 c = (p[0] + p[1] + p[2]) / 3.0;
    dvec3 best = s.Bones[s.Branches[b].FirstBone].Start;
    double bestD = 1e300;
    for (int k = 0; k < s.Branches[b].NumBones; ++k)
    {
      const Bone& bone = s.Bones[s.Branches[b].FirstBone + k];
      const dvec3 q = ClosestOnSegment(c, bone.Start, bone.End);
      const double d = glm::distance(q, c);
      if (d < bestD)
      {
        bestD = d;
        best = q;
      }
    }
    outward[b] += glm::dot(n, c - best);
  }
  // A child attached where its parent still runs inside the grandparent has its knuckle where
  // the parent emerges, away from its bones (documented, recorded by the wrapper): its normals
  // may point towards its bones on average. Exempt exactly those, and only while they are rare.
  EXPECT_EQ(m.BranchDisplaced.size(), s.Branches.size()) << what;
  std::size_t displaced = 0;
  for (std::size_t b = 0; b < outward.size(); ++b)
  {
    const bool exempt = b < m.BranchDisplaced.size() && m.BranchDisplaced[b];
    displaced += exempt ? 1 : 0;
    if (!(outward[b] > 0.0))
    {
      (exempt ? r.InwardDisplaced : r.InwardBranches) += 1;
    }
  }
  EXPECT_EQ(displaced, m.DisplacedBranches) << what;
  r.Displaced = displaced;
  r.Branches = s.Branches.size();

  EXPECT_EQ(r.NonManifoldEdges, 0u) << what;
  EXPECT_EQ(r.BoundaryEdges, 4u) << what;
  EXPECT_EQ(r.BadBoundary, 0u) << what;
  EXPECT_EQ(r.Components, 1u) << what;
  EXPECT_GT(r.Volume, 0.0) << what;
  EXPECT_GT(r.MinArea, 1e-12) << what;
  EXPECT_GT(r.MinAngle, 1e-4) << what;
  EXPECT_EQ(r.InwardBranches, 0u) << what;

  // Openings: four parent points per child, no two children on the same hole, the hole
  // left open by the parent, and the child never wider than the hole.
  EXPECT_EQ(m.BranchOpening.size(), s.Branches.size()) << what;
  std::set<std::array<int, 4>> holes;
  std::set<std::array<int, 3>> faces;
  for (const auto& t : m.Triangles)
  {
    std::array<int, 3> k = { t[0], t[1], t[2] };
    std::sort(k.begin(), k.end());
    faces.insert(k);
  }
  for (std::size_t b = 1; b < s.Branches.size() && m.BranchOpening.size() == s.Branches.size(); ++b)
  {
    const auto& o = m.BranchOpening[b];
    std::array<int, 4> k = { o[0], o[1], o[2], o[3] };
    std::sort(k.begin(), k.end());
    EXPECT_TRUE(holes.insert(k).second) << what << ": two children share a hole";
    double minEdge = 1e300;
    for (int i = 0; i < 4; ++i)
    {
      EXPECT_EQ(m.PointBranch[o[i]], s.Branches[b].Parent) << what;
      minEdge = std::min(minEdge, glm::distance(m.Points[o[i]], m.Points[o[(i + 1) % 4]]));
      // the hole's own boundary is used by the child (once) and not by the parent
      const int e = directed.count(Key(o[i], o[(i + 1) % 4])) ? 1 : 0;
      EXPECT_EQ(e, 1) << what;
    }
    for (int i = 0; i < 4; ++i)
    {
      std::array<int, 3> f = { o[i], o[(i + 1) % 4], o[(i + 2) % 4] };
      std::sort(f.begin(), f.end());
      EXPECT_FALSE(faces.count(f)) << what << ": hole covered";
    }
    EXPECT_LE(m.BranchRootWidth[b], minEdge * (1.0 + 1e-9)) << what;
  }
  // Ring sides of a child (rings are 4 consecutive points of one branch) fit the hole.
  for (std::size_t v = 0; v + 3 < nv; ++v)
  {
    const int b = m.PointBranch[v];
    if (b <= 0 || m.TextureCoords[v].x != 0.0 || m.PointBranch[v + 3] != b ||
      m.TextureCoords[v + 1].x != 0.25)
    {
      continue;
    }
    const auto& o = m.BranchOpening[b];
    double maxEdge = 0.0;
    for (int i = 0; i < 4; ++i)
    {
      maxEdge = std::max(maxEdge, glm::distance(m.Points[o[i]], m.Points[o[(i + 1) % 4]]));
    }
    EXPECT_LE(glm::distance(m.Points[v], m.Points[v + 1]), maxEdge * (1.0 + 1e-9)) << what;
  }
  return r;
}

/// Junction self-intersection: the child's triangles touching its hole against the
/// parent's triangles touching it, shrunk a little so shared corners/edges do not count.
std::size_t JunctionIntersections(const Skeleton& s, const WrappedMesh& m)
{
  std::vector<std::vector<int>> pointTris(m.Points.size());
  for (std::size_t f = 0; f < m.Triangles.size(); ++f)
  {
    for (int id : m.Triangles[f])
    {
      pointTris[id].push_back(static_cast<int>(f));
    }
  }
  auto shrunk = [&](int f, dvec3* p)
  {
    const auto& t = m.Triangles[f];
    const dvec3 c = (m.Points[t[0]] + m.Points[t[1]] + m.Points[t[2]]) / 3.0;
    for (int i = 0; i < 3; ++i)
    {
      p[i] = c + (1.0 - 1e-4) * (m.Points[t[i]] - c);
    }
  };
  std::size_t hits = 0;
  for (std::size_t b = 1; b < s.Branches.size(); ++b)
  {
    const int parent = s.Branches[b].Parent;
    std::set<int> child, par;
    for (int id : m.BranchOpening[b])
    {
      for (int f : pointTris[id])
      {
        (m.TriangleBranch[f] == static_cast<int>(b) ? child : par).insert(f);
      }
    }
    // the parent's triangles around the knuckle: one ring of neighbours further
    std::set<int> more = par;
    for (int f : par)
    {
      for (int id : m.Triangles[f])
      {
        for (int g : pointTris[id])
        {
          if (m.TriangleBranch[g] == parent)
          {
            more.insert(g);
          }
        }
      }
    }
    for (int fc : child)
    {
      dvec3 a[3];
      shrunk(fc, a);
      for (int fp : more)
      {
        dvec3 q[3];
        shrunk(fp, q);
        hits += TrianglesIntersect(a, q) ? 1 : 0;
      }
    }
  }
  return hits;
}

TreeGeneratorOptions Small(std::uint32_t seed)
{
  TreeGeneratorOptions o;
  o.Seed = seed;
  o.Levels = 3;
  o.ChildrenPerBranch = { 4, 3, 2, 2 };
  o.SectionsPerBranch = 5;
  return o;
}

void WrapAndCheck(const TreeGeneratorOptions& go,
  bool simplify,
  WidthModel widths,
  const std::string& what,
  MeshReport* report = nullptr,
  std::size_t* bones = nullptr,
  std::size_t* triangles = nullptr)
{
  const Skeleton s = SkeletonOf(GenerateTree(go), simplify);
  ASSERT_FALSE(s.Branches.empty()) << what;
  BranchWrapperOptions wo;
  wo.Widths = widths;
  WrappedMesh m;
  std::string error;
  ASSERT_TRUE(WrapSkeleton(s, wo, m, error)) << what << ": " << error;
  const MeshReport r = CheckMesh(s, m, what);
  if (report)
  {
    *report = r;
  }
  if (bones)
  {
    *bones += s.Bones.size();
  }
  if (triangles)
  {
    *triangles += m.Triangles.size();
  }
}

} // namespace

TEST(BranchWrapper, Expression1Width)
{
  EXPECT_DOUBLE_EQ(Expression1Width(0.0, 2.0), 2.0);
  EXPECT_NEAR(Expression1Width(1.0, 2.0), 0.0, 1e-15);
  double prev = Expression1Width(0.0, 1.0);
  for (int i = 1; i <= 100; ++i)
  {
    const double w = Expression1Width(i / 100.0, 1.0);
    EXPECT_LT(w, prev);
    prev = w;
  }
  EXPECT_DOUBLE_EQ(Expression1Width(-1.0, 1.0), 1.0); // clamped to the branch
  EXPECT_DOUBLE_EQ(Expression1Width(2.0, 1.0), 0.0);
}

TEST(BranchWrapper, StraightTrunkIsAClosedBox)
{
  SkeletonBranchInput in;
  in.Name = "Trunk1";
  in.Joints = { dvec3(0, 0, 0), dvec3(0, 1, 0), dvec3(0, 2, 0) };
  in.Widths = { 1.0, 0.8, 0.5 };
  Skeleton s;
  std::string error;
  ASSERT_TRUE(BuildSkeleton({ in }, SkeletonOptions(), s, error)) << error;
  WrappedMesh m;
  ASSERT_TRUE(WrapSkeleton(s, BranchWrapperOptions(), m, error)) << error;
  // two rings (the tip is the apex), one apex
  EXPECT_EQ(m.Points.size(), 9u);
  EXPECT_EQ(m.Triangles.size(), 8u + 4u);
  CheckMesh(s, m, "straight");
  // base ring width = root width, ring corners at +-w/2 about the axis
  for (int id : m.BaseRing)
  {
    EXPECT_NEAR(std::abs(m.Points[id].x), 0.5, 1e-12);
    EXPECT_NEAR(std::abs(m.Points[id].z), 0.5, 1e-12);
  }
  const SkinWeights w = ComputeSkinWeights(m);
  for (int id : m.BaseRing)
  {
    EXPECT_EQ(w.BoneIds[id][0], 0);
    EXPECT_FLOAT_EQ(w.BoneWeights[id][0], 1.f);
  }
}

TEST(BranchWrapper, ParallelTransportDoesNotTwist)
{
  // Along x, then y, then z: the paper's closest-axis frames turn by 90 degrees at each
  // change of axis; parallel transport only by the bend.
  SkeletonBranchInput in;
  in.Name = "Trunk1";
  in.Joints = { dvec3(0, 0, 0),
    dvec3(1, 0, 0),
    dvec3(2, 0, 0),
    dvec3(2, 1, 0),
    dvec3(2, 2, 0),
    dvec3(2, 2, 1),
    dvec3(2, 2, 2),
    dvec3(2.5, 2.7, 2.9) };
  in.Widths.assign(in.Joints.size(), 0.2);
  Skeleton s;
  std::string error;
  ASSERT_TRUE(BuildSkeleton({ in }, SkeletonOptions(), s, error)) << error;
  BranchWrapperOptions wo;
  wo.Widths = WidthModel::FileWidths;
  WrappedMesh m;
  ASSERT_TRUE(WrapSkeleton(s, wo, m, error)) << error;
  CheckMesh(s, m, "bent");
  const std::vector<dvec3>& J = s.Branches[0].Joints;
  const int rings = static_cast<int>(J.size()) - 1;
  ASSERT_EQ(m.Points.size(), static_cast<std::size_t>(4 * rings + 1));
  auto tangent = [&](int j)
  {
    dvec3 t(0.0);
    if (j > 0)
    {
      t += glm::normalize(J[j] - J[j - 1]);
    }
    if (j + 1 < static_cast<int>(J.size()))
    {
      t += glm::normalize(J[j + 1] - J[j]);
    }
    return glm::normalize(t);
  };
  auto transport = [](const dvec3& x, const dvec3& a, const dvec3& b)
  {
    const dvec3 k = glm::cross(a, b);
    const double c = glm::dot(a, b);
    return x * c + glm::cross(k, x) + k * (glm::dot(k, x) / (1.0 + c));
  };
  auto twist = [](const dvec3& a, const dvec3& b, const dvec3& t)
  { return std::abs(std::atan2(glm::dot(glm::cross(a, b), t), glm::dot(a, b))); };
  double maxTwist = 0.0, maxPaperTwist = 0.0;
  for (int k = 0; k + 1 < rings; ++k)
  {
    const dvec3 u0 = glm::normalize(m.Points[4 * k] - m.Points[4 * k + 1]);
    const dvec3 u1 = glm::normalize(m.Points[4 * k + 4] - m.Points[4 * k + 5]);
    const dvec3 v0 = glm::normalize(m.Points[4 * k + 1] - m.Points[4 * k + 2]);
    const dvec3 t0 = tangent(k), t1 = tangent(k + 1);
    EXPECT_NEAR(glm::dot(u0, t0), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(glm::cross(u0, v0), t0), 1.0, 1e-12); // CCW about the tangent
    maxTwist = std::max(maxTwist, twist(transport(u0, t0, t1), u1, t1));
    // The paper's frame: the closest global axis a to the tangent; u from the next axis.
    auto paperU = [](const dvec3& t)
    {
      const dvec3 at = glm::abs(t);
      const int a = at.x >= at.y && at.x >= at.z ? 0 : (at.y >= at.z ? 1 : 2);
      dvec3 e(0.0);
      e[(a + 1) % 3] = 1.0;
      return glm::normalize(e - t * glm::dot(e, t));
    };
    maxPaperTwist = std::max(maxPaperTwist, twist(transport(paperU(t0), t0, t1), paperU(t1), t1));
  }
  EXPECT_LT(maxTwist, 1e-6);
  EXPECT_GT(maxPaperTwist, 1.0); // ~90 degrees somewhere
  std::printf("[ twist ] parallel transport %.3g rad, closest-axis method %.3g rad\n",
    maxTwist,
    maxPaperTwist);
}

TEST(BranchWrapper, ChildOpeningOrientationAndWeights)
{
  // Trunk up y, one limb towards +x: the limb's first ring is the trunk's +x face.
  SkeletonBranchInput trunk, limb;
  trunk.Name = "Trunk1";
  trunk.Joints = { dvec3(0, 0, 0), dvec3(0, 2, 0), dvec3(0, 4, 0) };
  trunk.Widths = { 1.0, 0.8, 0.5 };
  limb.Name = "Branch1";
  limb.Level = 1;
  limb.Joints = { dvec3(0.05, 2.0, 0), dvec3(1.5, 2.4, 0), dvec3(3.0, 2.8, 0) };
  limb.Widths = { 0.4, 0.3, 0.1 };
  for (bool simplify : { true, false })
  {
    SkeletonOptions so;
    so.Simplify = simplify;
    Skeleton s;
    std::string error;
    ASSERT_TRUE(BuildSkeleton({ trunk, limb }, so, s, error)) << error;
    WrappedMesh m;
    ASSERT_TRUE(WrapSkeleton(s, BranchWrapperOptions(), m, error)) << error;
    CheckMesh(s, m, "limb");
    const auto& o = m.BranchOpening[1];
    dvec3 c(0.0);
    for (int id : o)
    {
      c += 0.25 * m.Points[id];
    }
    EXPECT_GT(c.x, 0.3); // on the +x side of the trunk
    // counter-clockwise about +x seen from outside
    const dvec3 n = glm::cross(m.Points[o[1]] - m.Points[o[0]], m.Points[o[2]] - m.Points[o[1]]);
    EXPECT_GT(glm::normalize(n).x, 0.99);
    EXPECT_NEAR(m.BranchRootWidth[1], std::min(s.Branches[1].RootWidth, 0.8), 0.3);
    const SkinWeights w = ComputeSkinWeights(m);
    for (int id : o)
    {
      bool hasChild = false, hasParent = false;
      float sum = 0.f;
      for (int k = 0; k < 4; ++k)
      {
        const int bone = w.BoneIds[id][k];
        sum += w.BoneWeights[id][k];
        hasChild |= bone == s.Branches[1].FirstBone;
        hasParent |= bone >= 0 && s.Bones[bone].Branch == 0;
      }
      EXPECT_TRUE(hasChild);
      EXPECT_TRUE(hasParent);
      EXPECT_NEAR(sum, 1.f, 1e-6);
    }
  }
}

TEST(BranchWrapper, GeneratorLayouts)
{
  struct Case
  {
    std::string Name;
    TreeGeneratorOptions Options;
  };
  std::vector<Case> cases;
  for (int levels : { 3, 4, 5 })
  {
    TreeGeneratorOptions o = Small(7);
    o.Levels = levels;
    o.ChildrenPerBranch = { 3, 2, 2, 2 };
    cases.push_back({ "levels" + std::to_string(levels), o });
  }
  {
    TreeGeneratorOptions o = Small(3);
    o.Whorls = true;
    cases.push_back({ "whorls", o });
    o.Levels = 4;
    cases.push_back({ "whorls4", o });
  }
  {
    TreeGeneratorOptions o = Small(4);
    o.ZeroWidthFraction = 0.3;
    cases.push_back({ "zerowidth", o });
  }
  {
    TreeGeneratorOptions o = Small(5);
    o.SingleSquareTwigs = true;
    o.ChildrenPerBranch = { 6, 5, 5 };
    cases.push_back({ "singlesquare", o });
  }
  {
    TreeGeneratorOptions o = Small(6);
    o.DuplicateSomeSquares = true;
    o.ZUp = true;
    cases.push_back({ "duplicates-zup", o });
  }
  DisplacedTally tally;
  for (const Case& c : cases)
  {
    for (bool simplify : { true, false })
    {
      for (WidthModel wm : { WidthModel::Expression1, WidthModel::FileWidths })
      {
        MeshReport r;
        WrapAndCheck(c.Options,
          simplify,
          wm,
          c.Name + (simplify ? " simplified" : " full") +
            (wm == WidthModel::Expression1 ? " expr1" : " file"),
          &r);
        tally.Add(r);
      }
    }
  }
  tally.Check("GeneratorLayouts");
}

TEST(BranchWrapper, RandomTrees)
{
  std::size_t bones[2] = { 0, 0 }, triangles[2] = { 0, 0 };
  double minAngle = 1e300;
  DisplacedTally tally;
  for (std::uint32_t seed = 1; seed <= 20; ++seed)
  {
    TreeGeneratorOptions o = Small(seed);
    o.Levels = 2 + seed % 3;
    o.Whorls = seed % 4 == 0;
    o.ZeroWidthFraction = seed % 5 == 0 ? 0.25 : 0.0;
    o.SingleSquareTwigs = seed % 3 == 0;
    for (int simplify = 0; simplify < 2; ++simplify)
    {
      MeshReport r;
      WrapAndCheck(o,
        simplify != 0,
        seed % 2 ? WidthModel::Expression1 : WidthModel::FileWidths,
        "seed " + std::to_string(seed) + (simplify ? " simplified" : " full"),
        &r,
        &bones[simplify],
        &triangles[simplify]);
      minAngle = std::min(minAngle, r.MinAngle);
      tally.Add(r);
    }
  }
  tally.Check("RandomTrees");
  const double perBone = double(triangles[1]) / double(bones[1]);
  std::printf("[ triangles/bone ] simplified %.2f, full %.2f; min angle %.3g deg\n",
    perBone,
    double(triangles[0]) / double(bones[0]),
    minAngle * 180.0 / 3.14159265358979);
  EXPECT_LE(perBone, 12.0);
}

// WrapSkeletonFreeingBones (vtkBranchWrapper's) reads where the children attach before it frees
// the bones: the mesh is the one WrapSkeleton makes, square and round sections alike.
TEST(BranchWrapper, FreeingTheBonesWrapsTheSameMesh)
{
  for (std::uint32_t seed : { 2u, 7u })
  {
    const Skeleton s = SkeletonOf(GenerateTree(Small(seed)), true);
    ASSERT_GT(s.Branches.size(), 10u);
    for (const bool round : { false, true })
    {
      SCOPED_TRACE("seed " + std::to_string(seed) + (round ? " round" : " square"));
      BranchWrapperOptions wo;
      wo.Widths = seed % 2 ? WidthModel::FileWidths : WidthModel::Expression1;
      wo.RoundSections = round;
      WrappedMesh kept, freed;
      std::string error;
      ASSERT_TRUE(WrapSkeleton(s, wo, kept, error)) << error;
      Skeleton copy = s;
      ASSERT_TRUE(WrapSkeletonFreeingBones(copy, wo, freed, error)) << error;
      EXPECT_TRUE(copy.Bones.empty());
      ASSERT_EQ(copy.Branches.size(), s.Branches.size());
      EXPECT_EQ(copy.Branches.back().Widths, s.Branches.back().Widths)
        << "branches kept as they were";
      EXPECT_EQ(freed.Points, kept.Points);
      EXPECT_TRUE(freed.Triangles == kept.Triangles);
      EXPECT_TRUE(freed.PointInfluenceBones == kept.PointInfluenceBones);
      EXPECT_TRUE(freed.PointInfluenceWeights == kept.PointInfluenceWeights);
      EXPECT_TRUE(freed.TriangleArea == kept.TriangleArea);
      EXPECT_EQ(freed.BranchRootWidth, kept.BranchRootWidth);
      CheckMesh(s, freed, "freed bones");
    }
  }
}

TEST(BranchWrapper, JunctionsDoNotSelfIntersect)
{
  std::size_t total = 0, children = 0;
  for (std::uint32_t seed = 1; seed <= 4; ++seed)
  {
    TreeGeneratorOptions o = Small(seed);
    o.Whorls = seed == 4;
    for (bool simplify : { true, false })
    {
      const Skeleton s = SkeletonOf(GenerateTree(o), simplify);
      WrappedMesh m;
      std::string error;
      ASSERT_TRUE(WrapSkeleton(s, BranchWrapperOptions(), m, error)) << error;
      const std::size_t hits = JunctionIntersections(s, m);
      EXPECT_EQ(hits, 0u) << "seed " << seed << (simplify ? " simplified" : " full");
      total += hits;
      children += s.Branches.size() - 1;
    }
  }
  std::printf(
    "[ junctions ] %zu intersecting triangle pairs over %zu junctions\n", total, children);
}

TEST(BranchWrapper, MoollerTriangleTest)
{
  const dvec3 a[3] = { dvec3(0, 0, 0), dvec3(1, 0, 0), dvec3(0, 1, 0) };
  const dvec3 crossing[3] = { dvec3(0.2, 0.2, -1), dvec3(0.2, 0.2, 1), dvec3(0.3, 0.5, 1) };
  const dvec3 above[3] = { dvec3(0, 0, 1), dvec3(1, 0, 1), dvec3(0, 1, 1) };
  const dvec3 beside[3] = { dvec3(2, 0, -1), dvec3(2, 0, 1), dvec3(3, 1, 0) };
  const dvec3 coplanar[3] = { dvec3(0.2, 0.2, 0), dvec3(2, 0.2, 0), dvec3(0.2, 2, 0) };
  EXPECT_TRUE(TrianglesIntersect(a, crossing));
  EXPECT_FALSE(TrianglesIntersect(a, above));
  EXPECT_FALSE(TrianglesIntersect(a, beside));
  EXPECT_TRUE(TrianglesIntersect(a, coplanar));
}

TEST(BranchWrapper, Timing)
{
  for (std::size_t n : { std::size_t(1000), std::size_t(10000), std::size_t(100000) })
  {
    const GeneratedTree tree = GenerateTree(OptionsForBranchCount(n, 4));
    const Skeleton s = SkeletonOf(tree, true);
    const auto t0 = std::chrono::steady_clock::now();
    WrappedMesh m;
    std::string error;
    ASSERT_TRUE(WrapSkeleton(s, BranchWrapperOptions(), m, error)) << error;
    const auto t1 = std::chrono::steady_clock::now();
    const SkinWeights w = ComputeSkinWeights(m);
    const auto t2 = std::chrono::steady_clock::now();
    const double wrap = std::chrono::duration<double>(t1 - t0).count();
    const double skin = std::chrono::duration<double>(t2 - t1).count();
    std::printf("[ timing ] %zu branches, %zu bones, %zu triangles: wrap %.3f s, skin %.3f s, "
                "%.1f ns/bone, %.2f triangles/bone, %zu truncated\n",
      s.Branches.size(),
      s.Bones.size(),
      m.Triangles.size(),
      wrap,
      skin,
      1e9 * (wrap + skin) / double(s.Bones.size()),
      double(m.Triangles.size()) / s.Bones.size(),
      w.TruncatedVertices);
    EXPECT_EQ(w.BoneIds.size(), m.Points.size());
  }
}
