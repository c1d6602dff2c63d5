// SPDX-License-Identifier: BSD-3-Clause
#include "XfrogTree.h"
#include "ParallelFor.h"
#include "Skeleton.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <thread>
#include <unordered_map>

namespace treeremodel
{
namespace
{

using Int32 = std::int32_t;

/// Node counts of the balanced kd-trees below, which halve their items (n / 2 and
/// n - n / 2) down to leaves of at most LeafSize: a subtree's size fixes its node count, so
/// each subtree owns a known index range and the top levels build on two threads.
struct BalancedTreeSize
{
  static constexpr Int32 LeafSize = 8;

  /// Nodes of a subtree over n items: 1 for a leaf, else 1 plus its halves'. Memoised (two
  /// sizes per depth); call it for the whole tree before the build reads Known from threads.
  Int32 Count(Int32 n)
  {
    if (n <= LeafSize)
    {
      return 1;
    }
    const auto it = this->Memo.find(n);
    if (it != this->Memo.end())
    {
      return it->second;
    }
    const Int32 count = 1 + this->Count(n / 2) + this->Count(n - n / 2);
    this->Memo.emplace(n, count);
    return count;
  }

  /// Count(n) of a size that Count has filled: read-only, safe from several threads.
  Int32 Known(Int32 n) const { return n <= LeafSize ? 1 : this->Memo.at(n); }

  void Clear() { this->Memo.clear(); }

private:
  std::unordered_map<Int32, Int32> Memo;
};

/// Kd-tree for nearest-point queries. Section centres lie on curves, so a
/// uniform grid ends up with most cells empty and a few crowded ones. Points
/// are copied and reordered in place so that building and searching stream
/// through memory instead of chasing indices. They are kept as floats relative to
/// the box centre: 16-byte items halve what the build moves and the fresh memory it
/// touches (a section centre per item: hundreds of thousands in a large tree), and distances are
/// still taken in double, so even georeferenced trees keep their precision.
class PointGrid
{
public:
  void Build(const std::vector<glm::dvec3>& points)
  {
    glm::dvec3 lo(0.0), hi(0.0);
    if (!points.empty())
    {
      lo = hi = points[0];
    }
    for (const glm::dvec3& p : points)
    {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    this->Origin = 0.5 * (lo + hi);
    this->Items.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
    {
      const glm::dvec3 local = points[i] - this->Origin;
      this->Items[i] = Item{
        { static_cast<float>(local.x), static_cast<float>(local.y), static_cast<float>(local.z) },
        static_cast<Int32>(i)
      };
    }
    this->Nodes.clear();
    this->Sizes.Clear();
    // Every subtree's node count is known from its size, so each subtree writes its own
    // index range and the top levels build on two threads.
    this->Nodes.resize(points.empty()
        ? 0
        : static_cast<std::size_t>(this->Sizes.Count(static_cast<Int32>(points.size()))));
    if (!points.empty())
    {
      Box box;
      for (int a = 0; a < 3; ++a)
      {
        box.Lo[a] = box.Hi[a] = this->Items[0].P[a];
      }
      for (const Item& it : this->Items)
      {
        for (int a = 0; a < 3; ++a)
        {
          box.Lo[a] = std::min(box.Lo[a], static_cast<double>(it.P[a]));
          box.Hi[a] = std::max(box.Hi[a], static_cast<double>(it.P[a]));
        }
      }
      this->BuildNode(0, 0, static_cast<Int32>(points.size()), box, 0);
    }
  }

  /// Index of the nearest point (-1 if none); `dist` gets its distance.
  /// Points no nearer than `bound` are not reported (a cheap second probe).
  Int32 Nearest(const glm::dvec3& q,
    double& dist,
    double bound = std::numeric_limits<double>::infinity()) const
  {
    double best2 = bound * bound;
    Int32 best = -1;
    if (!this->Nodes.empty())
    {
      const double p[3] = { q.x - this->Origin.x, q.y - this->Origin.y, q.z - this->Origin.z };
      this->Search(0, p, best2, best);
    }
    dist = std::sqrt(best2);
    return best;
  }

private:
  static constexpr Int32 LeafSize = BalancedTreeSize::LeafSize;

  struct Item
  {
    float P[3]; // relative to Origin
    Int32 Id;
  };

  struct Node
  {
    Int32 Begin, End;  // range in Items
    Int32 Left, Right; // children, -1 for a leaf
    int Axis;
    double Split;
  };

  struct Box
  {
    double Lo[3], Hi[3];
  };

  /// Node `id` over items [begin, end); its left subtree takes the ids right after it, its
  /// right subtree those after the left's. `box` bounds the items (the parent's box cut at
  /// its split: no pass over the items per node). Any split axis keeps the search exact.
  Int32 BuildNode(Int32 id, Int32 begin, Int32 end, const Box& box, int depth)
  {
    this->Nodes[static_cast<std::size_t>(id)] = Node{ begin, end, -1, -1, 0, 0.0 };
    if (end - begin <= LeafSize)
    {
      return id;
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
    {
      axis = box.Hi[a] - box.Lo[a] > box.Hi[axis] - box.Lo[axis] ? a : axis;
    }
    const Int32 mid = begin + (end - begin) / 2;
    std::nth_element(this->Items.begin() + begin,
      this->Items.begin() + mid,
      this->Items.begin() + end,
      [axis](const Item& a, const Item& b) { return a.P[axis] < b.P[axis]; });
    const double split = this->Items[static_cast<std::size_t>(mid)].P[axis];
    Box leftBox = box, rightBox = box;
    leftBox.Hi[axis] = split;
    rightBox.Lo[axis] = split;
    const Int32 left = id + 1;
    const Int32 right = left + this->Sizes.Known(mid - begin);
    // The two halves fill disjoint, pre-sized node ranges: the top split is a task pair.
    RunBoth(
      depth == 0 && end - begin > 200000 && ResolveThreadCount(0) > 1,
      [&] { this->BuildNode(right, mid, end, rightBox, depth + 1); },
      [&] { this->BuildNode(left, begin, mid, leftBox, depth + 1); });
    Node& n = this->Nodes[static_cast<std::size_t>(id)];
    n.Left = left;
    n.Right = right;
    n.Axis = axis;
    n.Split = split;
    return id;
  }

  void Search(Int32 id, const double* q, double& best2, Int32& best) const
  {
    const Node& n = this->Nodes[static_cast<std::size_t>(id)];
    if (n.Left < 0)
    {
      for (Int32 k = n.Begin; k < n.End; ++k)
      {
        const Item& it = this->Items[static_cast<std::size_t>(k)];
        const double dx = double(it.P[0]) - q[0], dy = double(it.P[1]) - q[1],
                     dz = double(it.P[2]) - q[2];
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < best2 || (d2 == best2 && it.Id < best))
        {
          best2 = d2;
          best = it.Id;
        }
      }
      return;
    }
    const double diff = q[n.Axis] - n.Split;
    this->Search(diff < 0.0 ? n.Left : n.Right, q, best2, best);
    if (diff * diff <= best2)
    {
      this->Search(diff < 0.0 ? n.Right : n.Left, q, best2, best);
    }
  }

  glm::dvec3 Origin{ 0.0 };
  std::vector<Item> Items;
  std::vector<Node> Nodes;
  BalancedTreeSize Sizes;
};

/// Bounding-box tree over centre-line segments, each with a width at either end, for the
/// hierarchy of group-less files: exact distances to a piece's centre line, where points
/// sampled along it would need to lie a fraction of a width apart (millions of them in a
/// large crown). Each segment has a key (its piece's width rank): a search takes only keys
/// below a limit, and subtrees are pruned by their box, largest half width and smallest key.
class SegmentTree
{
public:
  struct Segment
  {
    glm::dvec3 A, B;
    double HalfA, HalfB; // half widths at A and B
    Int32 Owner, Key;
    bool RootPart; // in its piece's first width: seen by NearestRatio only
  };

  void Build(std::vector<Segment> segments)
  {
    this->Items = std::move(segments);
    this->Nodes.assign(this->Items.empty()
        ? 0
        : static_cast<std::size_t>(this->Sizes.Count(static_cast<Int32>(this->Items.size()))),
      Node{});
    if (!this->Items.empty())
    {
      this->BuildNode(0, 0, static_cast<Int32>(this->Items.size()), 0);
    }
  }

  /// The owner of the segment minimising (distance - half width there) among the segments
  /// outside a root part with key below `keyLimit`, or -1; `score` gets that minimum.
  Int32 NearestScored(const glm::dvec3& q, Int32 keyLimit, double& score) const
  {
    Best best;
    if (!this->Nodes.empty())
    {
      auto any = [](Int32) { return true; };
      this->Search(0, q, keyLimit, false, best, any);
    }
    score = best.Value;
    return best.Owner;
  }

  /// The owner, accepted by `accept(owner)`, of the segment minimising distance over half
  /// width there among those with key below `keyLimit`, or -1 if none is below `limit`;
  /// `ratio` gets that minimum.
  template<typename Accept>
  Int32 NearestRatio(const glm::dvec3& q,
    Int32 keyLimit,
    double limit,
    double& ratio,
    Accept&& accept) const
  {
    Best best;
    best.Value = limit;
    if (!this->Nodes.empty())
    {
      this->Search(0, q, keyLimit, true, best, accept);
    }
    ratio = best.Value;
    return best.Owner;
  }

private:
  static constexpr Int32 LeafSize = BalancedTreeSize::LeafSize;

  struct Node
  {
    double Lo[3], Hi[3];
    Int32 Begin = 0, End = 0, Left = -1, Right = -1;
    double MaxHalf = 0.0;
    Int32 MinKey = 0;
  };

  struct Best
  {
    double Value = std::numeric_limits<double>::infinity();
    Int32 Owner = -1;
    Int32 Key = std::numeric_limits<Int32>::max();
  };

  /// Node `id` over items [begin, end), split at the median segment midpoint along the
  /// longest axis of the midpoints' box; its left subtree takes the ids right after it.
  void BuildNode(Int32 id, Int32 begin, Int32 end, int depth)
  {
    Node& node = this->Nodes[static_cast<std::size_t>(id)];
    node.Begin = begin;
    node.End = end;
    if (end - begin <= LeafSize)
    {
      for (int a = 0; a < 3; ++a)
      {
        node.Lo[a] = std::numeric_limits<double>::infinity();
        node.Hi[a] = -std::numeric_limits<double>::infinity();
      }
      node.MinKey = std::numeric_limits<Int32>::max();
      for (Int32 k = begin; k < end; ++k)
      {
        const Segment& s = this->Items[static_cast<std::size_t>(k)];
        for (int a = 0; a < 3; ++a)
        {
          node.Lo[a] = std::min({ node.Lo[a], s.A[a], s.B[a] });
          node.Hi[a] = std::max({ node.Hi[a], s.A[a], s.B[a] });
        }
        node.MaxHalf = std::max({ node.MaxHalf, s.HalfA, s.HalfB });
        node.MinKey = std::min(node.MinKey, s.Key);
      }
      return;
    }
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (Int32 k = begin; k < end; ++k)
    {
      const Segment& s = this->Items[static_cast<std::size_t>(k)];
      const glm::dvec3 m = s.A + s.B;
      lo = glm::min(lo, m);
      hi = glm::max(hi, m);
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
    {
      axis = hi[a] - lo[a] > hi[axis] - lo[axis] ? a : axis;
    }
    const Int32 mid = begin + (end - begin) / 2;
    std::nth_element(this->Items.begin() + begin,
      this->Items.begin() + mid,
      this->Items.begin() + end,
      [axis](const Segment& x, const Segment& y)
      { return x.A[axis] + x.B[axis] < y.A[axis] + y.B[axis]; });
    const Int32 left = id + 1;
    const Int32 right = left + this->Sizes.Known(mid - begin);
    // The two halves fill disjoint, pre-sized node ranges: the top split is a task pair.
    RunBoth(
      depth == 0 && end - begin > 100000 && ResolveThreadCount(0) > 1,
      [&] { this->BuildNode(right, mid, end, depth + 1); },
      [&] { this->BuildNode(left, begin, mid, depth + 1); });
    Node& n = this->Nodes[static_cast<std::size_t>(id)];
    const Node& l = this->Nodes[static_cast<std::size_t>(left)];
    const Node& r = this->Nodes[static_cast<std::size_t>(right)];
    n.Left = left;
    n.Right = right;
    for (int a = 0; a < 3; ++a)
    {
      n.Lo[a] = std::min(l.Lo[a], r.Lo[a]);
      n.Hi[a] = std::max(l.Hi[a], r.Hi[a]);
    }
    n.MaxHalf = std::max(l.MaxHalf, r.MaxHalf);
    n.MinKey = std::min(l.MinKey, r.MinKey);
  }

  static double BoxDistance(const Node& n, const glm::dvec3& q)
  {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a)
    {
      const double d = std::max({ n.Lo[a] - q[a], 0.0, q[a] - n.Hi[a] });
      d2 += d * d;
    }
    return std::sqrt(d2);
  }

  /// The smallest value a segment of the subtree can reach (its box's distance less, or
  /// over, its largest half width).
  static double LowerBound(const Node& n, const glm::dvec3& q, bool ratio)
  {
    const double d = BoxDistance(n, q);
    if (!ratio)
    {
      return d - n.MaxHalf;
    }
    return n.MaxHalf > 0.0 ? d / n.MaxHalf : std::numeric_limits<double>::infinity();
  }

  template<typename Accept>
  void Search(Int32 id, const glm::dvec3& q, Int32 keyLimit, bool ratio, Best& best, Accept& accept)
    const
  {
    const Node& n = this->Nodes[static_cast<std::size_t>(id)];
    if (n.MinKey >= keyLimit)
    {
      return;
    }
    if (n.Left < 0)
    {
      for (Int32 k = n.Begin; k < n.End; ++k)
      {
        const Segment& s = this->Items[static_cast<std::size_t>(k)];
        if (s.Key >= keyLimit || (s.RootPart && !ratio))
        {
          continue;
        }
        const glm::dvec3 ab = s.B - s.A;
        const double len2 = glm::dot(ab, ab);
        const double t = len2 > 0.0 ? glm::clamp(glm::dot(q - s.A, ab) / len2, 0.0, 1.0) : 0.0;
        const double d = glm::distance(q, s.A + t * ab);
        const double half = s.HalfA + t * (s.HalfB - s.HalfA);
        double v;
        if (ratio)
        {
          if (!(half > 0.0))
          {
            continue;
          }
          v = d / half;
        }
        else
        {
          v = d - half;
        }
        if ((v < best.Value || (v == best.Value && s.Key < best.Key)) && accept(s.Owner))
        {
          best.Value = v;
          best.Owner = s.Owner;
          best.Key = s.Key;
        }
      }
      return;
    }
    const Node& l = this->Nodes[static_cast<std::size_t>(n.Left)];
    const Node& r = this->Nodes[static_cast<std::size_t>(n.Right)];
    const double bl = LowerBound(l, q, ratio), br = LowerBound(r, q, ratio);
    const Int32 first = bl <= br ? n.Left : n.Right, second = bl <= br ? n.Right : n.Left;
    const double bFirst = std::min(bl, br), bSecond = std::max(bl, br);
    if (bFirst <= best.Value)
    {
      this->Search(first, q, keyLimit, ratio, best, accept);
    }
    if (bSecond <= best.Value)
    {
      this->Search(second, q, keyLimit, ratio, best, accept);
    }
  }

  std::vector<Segment> Items;
  std::vector<Node> Nodes;
  BalancedTreeSize Sizes;
};

double Median(std::vector<double> v)
{
  if (v.empty())
  {
    return 0.0;
  }
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double m = v[mid];
  if (v.size() % 2 == 0)
  {
    m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + mid));
  }
  return m;
}

std::string Lower(std::string s)
{
  for (char& c : s)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return s;
}

/// Cyclic order of 4 corners with the shortest perimeter: for a convex quad
/// that is the order around the normal, and it needs no normal (zero-width
/// and sliver squares have none).
std::array<int, 4> OrderQuad(const glm::dvec3* p)
{
  static const std::array<int, 4> orders[3] = { { 0, 1, 2, 3 }, { 0, 1, 3, 2 }, { 0, 2, 1, 3 } };
  double best = std::numeric_limits<double>::infinity();
  int bestOrder = 0;
  for (int o = 0; o < 3; ++o)
  {
    double perimeter = 0.0;
    for (int i = 0; i < 4; ++i)
    {
      perimeter += glm::distance(p[orders[o][i]], p[orders[o][(i + 1) % 4]]);
    }
    if (perimeter < best)
    {
      best = perimeter;
      bestOrder = o;
    }
  }
  return orders[bestOrder];
}

/// Newell's normal of a closed polygon (unnormalised, twice the area).
glm::dvec3 NewellSum(const glm::dvec3* p, std::size_t n, const std::int32_t* order = nullptr)
{
  glm::dvec3 nrm(0.0);
  for (std::size_t i = 0; i < n; ++i)
  {
    const glm::dvec3& a = p[order ? order[i] : i];
    const glm::dvec3& b = p[order ? order[(i + 1) % n] : (i + 1) % n];
    nrm.x += (a.y - b.y) * (a.z + b.z);
    nrm.y += (a.z - b.z) * (a.x + b.x);
    nrm.z += (a.x - b.x) * (a.y + b.y);
  }
  return nrm;
}

/// NewellSum of a quad: the same sums in the same order, with the corner
/// wrap-around known at compile time (no integer division per corner).
glm::dvec3 NewellSum4(const glm::dvec3* p)
{
  glm::dvec3 nrm(0.0);
  for (std::size_t i = 0; i < 4; ++i)
  {
    const glm::dvec3& a = p[i];
    const glm::dvec3& b = p[(i + 1) & 3];
    nrm.x += (a.y - b.y) * (a.z + b.z);
    nrm.y += (a.z - b.z) * (a.x + b.x);
    nrm.z += (a.x - b.x) * (a.y + b.y);
  }
  return nrm;
}

/// Unit normal, or zero when the polygon has (almost) no area.
glm::dvec3 UnitOrZero(const glm::dvec3& n, double width)
{
  const double len = glm::length(n);
  if (!(len > 0.0) || len <= 1e-9 * width * width)
  {
    return glm::dvec3(0.0);
  }
  return n / len;
}

/// Ends of a branch whatever the file order of its sections: the section
/// farthest from the mean, and the one farthest from that.
void Ends(const SectionList& secs, glm::dvec3& a, glm::dvec3& b)
{
  glm::dvec3 mean(0.0);
  for (const CrossSection& s : secs)
  {
    mean += s.Center;
  }
  mean /= static_cast<double>(secs.size());
  auto farthest = [&secs](const glm::dvec3& from)
  {
    glm::dvec3 best = secs.front().Center;
    double bestD = -1.0;
    for (const CrossSection& s : secs)
    {
      const double d = glm::distance(s.Center, from);
      if (d > bestD)
      {
        bestD = d;
        best = s.Center;
      }
    }
    return best;
  };
  a = farthest(mean);
  b = farthest(a);
}

/// Centre lines of one level: each branch's section centres ordered along
/// its end-to-end axis (a cheap stand-in for the skeleton's ordering).
struct CentreLines
{
  std::vector<glm::dvec3> Points;
  std::vector<Int32> Prev, Next; // neighbours on the same branch, -1 at the ends
  std::vector<Int32> Owner;      // branch index per point
  PointGrid Grid;
  std::vector<std::pair<double, std::size_t>> Order; // Add()'s scratch

  void Add(const SectionList& secs, Int32 owner)
  {
    glm::dvec3 a, b;
    Ends(secs, a, b);
    const glm::dvec3 axis = b - a;
    auto& order = this->Order; // scratch: no allocation per branch
    order.clear();
    for (std::size_t i = 0; i < secs.size(); ++i)
    {
      order.emplace_back(glm::dot(secs[i].Center - a, axis), i);
    }
    std::sort(order.begin(), order.end());
    const Int32 first = static_cast<Int32>(this->Points.size());
    const Int32 n = static_cast<Int32>(secs.size());
    for (Int32 i = 0; i < n; ++i)
    {
      this->Points.push_back(secs[order[static_cast<std::size_t>(i)].second].Center);
      this->Prev.push_back(i > 0 ? first + i - 1 : -1);
      this->Next.push_back(i + 1 < n ? first + i + 1 : -1);
      this->Owner.push_back(owner);
    }
  }

  /// Distance to the nearest centre line, via the segments at the nearest centre.
  double Distance(const glm::dvec3& q) const
  {
    double d = 0.0;
    const Int32 j = this->Grid.Nearest(q, d);
    if (j < 0)
    {
      return d;
    }
    const glm::dvec3& p = this->Points[static_cast<std::size_t>(j)];
    for (const Int32 k :
      { this->Prev[static_cast<std::size_t>(j)], this->Next[static_cast<std::size_t>(j)] })
    {
      if (k >= 0)
      {
        const glm::dvec3 e = this->Points[static_cast<std::size_t>(k)] - p;
        const double len2 = glm::dot(e, e);
        const double t = len2 > 0.0 ? std::min(1.0, std::max(0.0, glm::dot(q - p, e) / len2)) : 0.0;
        d = std::min(d, glm::distance(q, p + t * e));
      }
    }
    return d;
  }
};

/// Where a branch's faces are (its name and number go straight into
/// XfrogTree::Branches, in the same order).
struct BranchInput
{
  const std::string* Group = nullptr;     // its group's name, in ObjMesh::GroupNames
  std::size_t FaceBegin = 0, FaceEnd = 0; // into Builder::BranchFaces
};

/// Cuts branches into cross-sections. One per thread: vertex ids are mapped
/// to a small local range per face set (the id range itself when dense, else
/// the sorted distinct ids), so threads share nothing and no scratch array
/// grows with the whole mesh.
class SectionWorker
{
public:
  SectionWorker(const ObjMesh& mesh, const std::string& fileName)
    : Mesh(&mesh)
    , File(&fileName)
  {
  }

  /// Section faces of the branches done by this worker, in section order;
  /// CrossSection::FaceBegin indexes here until the builder gathers them.
  std::vector<Int32> Faces;
  /// Sections of the branches done by this worker, in branch order (one flat
  /// array instead of one per branch: far fewer allocations and page faults).
  LargeVector<CrossSection> Secs;
  /// Faces of the small pieces of branch groups that are leaves (see BranchSections).
  std::vector<Int32> LeafFaces;
  static constexpr std::size_t MaxLeafPieceFaces = 16;
  /// (branch index, message) in branch order.
  std::vector<std::pair<std::size_t, std::string>> Warnings;

  // Local-index scratch (stamps avoid clearing; stale ones are always older).
  std::vector<Int32> Parent, Stamp, Stamp2, Local;
  Int32 StampValue = 0;

  std::size_t FaceBegin(Int32 f) const
  {
    return static_cast<std::size_t>(this->Mesh->FaceOffsets[static_cast<std::size_t>(f)]);
  }
  std::size_t FaceEnd(Int32 f) const
  {
    return static_cast<std::size_t>(this->Mesh->FaceOffsets[static_cast<std::size_t>(f) + 1]);
  }

  /// Local index of vertex `v` of the face set last given to MapVertices().
  std::size_t Loc(Int32 v) const
  {
    if (this->Dense)
    {
      return static_cast<std::size_t>(v - this->Lo);
    }
    return static_cast<std::size_t>(
      std::lower_bound(this->Sorted.begin(), this->Sorted.end(), v) - this->Sorted.begin());
  }

  /// Union-find over the vertices of `faces`; fills `comp` (per face, in order
  /// of first face) and returns the component count. Also sets up Loc().
  Int32 Components(const Int32* faces, std::size_t n, std::vector<Int32>& comp)
  {
    this->MapVertices(faces, n);
    const Int32 stamp = ++this->StampValue;
    const auto& fv = this->Mesh->FaceVertices;
    for (std::size_t k = 0; k < n; ++k)
    {
      const Int32 f = faces[k];
      for (std::size_t c = this->FaceBegin(f); c < this->FaceEnd(f); ++c)
      {
        const std::size_t v = this->Loc(fv[c]);
        if (this->Stamp[v] != stamp)
        {
          this->Stamp[v] = stamp;
          this->Parent[v] = static_cast<Int32>(v);
        }
      }
      const Int32 a = this->Find(static_cast<Int32>(this->Loc(fv[this->FaceBegin(f)])));
      for (std::size_t c = this->FaceBegin(f) + 1; c < this->FaceEnd(f); ++c)
      {
        const Int32 b = this->Find(static_cast<Int32>(this->Loc(fv[c])));
        if (a != b)
        {
          this->Parent[static_cast<std::size_t>(b)] = a;
        }
      }
    }
    const Int32 compStamp = ++this->StampValue;
    Int32 count = 0;
    comp.resize(n);
    for (std::size_t k = 0; k < n; ++k)
    {
      const std::size_t r = static_cast<std::size_t>(
        this->Find(static_cast<Int32>(this->Loc(fv[this->FaceBegin(faces[k])]))));
      if (this->Stamp2[r] != compStamp)
      {
        this->Stamp2[r] = compStamp;
        this->Local[r] = count++;
      }
      comp[k] = this->Local[r];
    }
    return count;
  }

  /// Sections of one branch, appended to Secs (faces to Faces); `out` only
  /// names the branch in messages.
  bool BranchSections(const BranchInput& in,
    const Int32* faces,
    std::size_t index,
    XfrogBranch& out,
    std::string& error)
  {
    const std::size_t n = in.FaceEnd - in.FaceBegin;
    const std::size_t base = this->Faces.size();
    const std::size_t secBase = this->Secs.size();
    if (this->SeparateQuads(faces, n))
    {
      // Every face is a component of its own (the usual Xfrog export): the
      // same squares as below, in the same order, without union-find.
      for (std::size_t k = 0; k < n; ++k)
      {
        const std::size_t c = this->FaceBegin(faces[k]);
        this->Verts.assign(this->Mesh->FaceVertices.begin() + static_cast<std::ptrdiff_t>(c),
          this->Mesh->FaceVertices.begin() + static_cast<std::ptrdiff_t>(c + 4));
        this->Square(faces + k, 1);
      }
      this->MergeDuplicates(out.Name, secBase, base, index);
      return true;
    }
    const Int32 count = this->Components(faces, n, this->Comp);
    // Faces per component, in file order (counting sort).
    this->CompStart.assign(static_cast<std::size_t>(count) + 1, 0);
    for (std::size_t k = 0; k < n; ++k)
    {
      ++this->CompStart[static_cast<std::size_t>(this->Comp[k]) + 1];
    }
    std::partial_sum(this->CompStart.begin(), this->CompStart.end(), this->CompStart.begin());
    this->CompFaces.resize(n);
    this->Fill.assign(this->CompStart.begin(), this->CompStart.end() - 1);
    for (std::size_t k = 0; k < n; ++k)
    {
      this->CompFaces[this->Fill[static_cast<std::size_t>(this->Comp[k])]++] = faces[k];
    }
    const auto& fv = this->Mesh->FaceVertices;
    for (Int32 c = 0; c < count; ++c)
    {
      const Int32* cf = this->CompFaces.data() + this->CompStart[static_cast<std::size_t>(c)];
      const std::size_t cn = this->CompStart[static_cast<std::size_t>(c) + 1] -
        this->CompStart[static_cast<std::size_t>(c)];
      // Distinct vertices in order of first use.
      const Int32 stamp = ++this->StampValue;
      this->Verts.clear();
      for (std::size_t k = 0; k < cn; ++k)
      {
        for (std::size_t i = this->FaceBegin(cf[k]); i < this->FaceEnd(cf[k]); ++i)
        {
          const std::size_t v = this->Loc(fv[i]);
          if (this->Stamp[v] != stamp)
          {
            this->Stamp[v] = stamp;
            this->Local[v] = static_cast<Int32>(this->Verts.size());
            this->Verts.push_back(fv[i]);
          }
        }
      }
      if (this->Verts.size() == 4)
      {
        this->Square(cf, cn);
      }
      else if (this->Verts.size() < 5 || !this->Tube(cf, cn))
      {
        if (cn <= MaxLeafPieceFaces)
        {
          // A small piece that is no square and no tube: a leaf card or a leaf with its
          // stalk, in the branch's own group (Blender's birch puts them there).
          this->LeafFaces.insert(this->LeafFaces.end(), cf, cf + cn);
          continue;
        }
        const auto& lines = this->Mesh->FaceLine;
        const std::size_t f0 = static_cast<std::size_t>(cf[0]);
        error = *this->File + ":" + (f0 < lines.size() ? std::to_string(lines[f0]) : "?") +
          ": group '" + *in.Group + "'" +
          (out.Name != *in.Group ? " (branch '" + out.Name + "')" : std::string()) +
          ": cross-section component of " + std::to_string(cn) + " face(s) and " +
          std::to_string(this->Verts.size()) +
          " vertices is neither a square nor a tube of equal rings";
        return false;
      }
    }
    this->MergeDuplicates(out.Name, secBase, base, index);
    return true;
  }

private:
  glm::dvec3 Point(Int32 v) const
  {
    const float* p = this->Mesh->Positions.data() + 3 * static_cast<std::size_t>(v);
    return glm::dvec3(p[0], p[1], p[2]);
  }

  Int32 Find(Int32 v)
  {
    while (this->Parent[static_cast<std::size_t>(v)] != v)
    {
      Int32& p = this->Parent[static_cast<std::size_t>(v)];
      p = this->Parent[static_cast<std::size_t>(p)]; // path halving
      v = p;
    }
    return v;
  }

  /// True if every face is a quad and no vertex is used twice in `faces`.
  bool SeparateQuads(const Int32* faces, std::size_t n)
  {
    for (std::size_t k = 0; k < n; ++k)
    {
      if (this->FaceEnd(faces[k]) - this->FaceBegin(faces[k]) != 4)
      {
        return false;
      }
    }
    this->MapVertices(faces, n);
    const Int32 stamp = ++this->StampValue;
    const auto& fv = this->Mesh->FaceVertices;
    for (std::size_t k = 0; k < n; ++k)
    {
      for (std::size_t c = this->FaceBegin(faces[k]); c < this->FaceEnd(faces[k]); ++c)
      {
        const std::size_t v = this->Loc(fv[c]);
        if (this->Stamp[v] == stamp)
        {
          return false;
        }
        this->Stamp[v] = stamp;
      }
    }
    return true;
  }

  void MapVertices(const Int32* faces, std::size_t n)
  {
    const auto& fv = this->Mesh->FaceVertices;
    Int32 lo = std::numeric_limits<Int32>::max(), hi = -1;
    std::size_t corners = 0;
    for (std::size_t k = 0; k < n; ++k)
    {
      for (std::size_t c = this->FaceBegin(faces[k]); c < this->FaceEnd(faces[k]); ++c)
      {
        lo = std::min(lo, fv[c]);
        hi = std::max(hi, fv[c]);
      }
      corners += this->FaceEnd(faces[k]) - this->FaceBegin(faces[k]);
    }
    const std::size_t range = corners ? static_cast<std::size_t>(hi - lo) + 1 : 0;
    this->Lo = lo;
    this->Dense = range <= 4 * corners + 64;
    std::size_t size = range;
    if (!this->Dense)
    {
      this->Sorted.clear();
      for (std::size_t k = 0; k < n; ++k)
      {
        this->Sorted.insert(this->Sorted.end(),
          fv.begin() + static_cast<std::ptrdiff_t>(this->FaceBegin(faces[k])),
          fv.begin() + static_cast<std::ptrdiff_t>(this->FaceEnd(faces[k])));
      }
      std::sort(this->Sorted.begin(), this->Sorted.end());
      this->Sorted.erase(std::unique(this->Sorted.begin(), this->Sorted.end()), this->Sorted.end());
      size = this->Sorted.size();
    }
    if (this->Parent.size() < size)
    {
      this->Parent.resize(size);
      this->Stamp.resize(size, 0);
      this->Stamp2.resize(size, 0);
      this->Local.resize(size);
    }
  }

  void Square(const Int32* cf, std::size_t cn)
  {
    glm::dvec3 p[4];
    CrossSection s;
    for (int i = 0; i < 4; ++i)
    {
      p[i] = this->Point(this->Verts[static_cast<std::size_t>(i)]);
      s.Center += p[i];
    }
    s.Center *= 0.25;
    // OrderQuad() then RingWidth() on the ordered ring, from the 6 corner
    // distances computed once (same sums in the same order: same results).
    static const int orders[3][4] = { { 0, 1, 2, 3 }, { 0, 1, 3, 2 }, { 0, 2, 1, 3 } };
    double d[4][4];
    for (int i = 0; i < 4; ++i)
    {
      d[i][i] = 0.0;
      for (int j = i + 1; j < 4; ++j)
      {
        d[i][j] = d[j][i] = glm::distance(p[i], p[j]);
      }
    }
    auto shortest = [&d](const int* map, double& best)
    {
      best = std::numeric_limits<double>::infinity();
      int bestOrder = 0;
      for (int o = 0; o < 3; ++o)
      {
        double perimeter = 0.0;
        for (int i = 0; i < 4; ++i)
        {
          perimeter += d[map[orders[o][i]]][map[orders[o][(i + 1) % 4]]];
        }
        if (perimeter < best)
        {
          best = perimeter;
          bestOrder = o;
        }
      }
      return bestOrder;
    };
    double perimeter = 0.0;
    const int* order = orders[shortest(orders[0], perimeter)];
    shortest(order, perimeter);
    s.Width = 0.25 * perimeter;
    glm::dvec3 q[4];
    for (int i = 0; i < 4; ++i)
    {
      q[i] = p[order[i]];
    }
    // The ordered ring is robust to triangle winding; the first face picks the side.
    glm::dvec3 nrm = NewellSum4(q);
    const std::size_t f0 = this->FaceBegin(cf[0]), f1 = this->FaceEnd(cf[0]);
    const Int32* fv = this->Mesh->FaceVertices.data();
    const glm::dvec3* first = p; // a lone quad's corners are p, in order
    if (f1 - f0 != 4 || !std::equal(fv + f0, fv + f1, this->Verts.begin()))
    {
      this->Pts.clear();
      for (std::size_t i = f0; i < f1; ++i)
      {
        this->Pts.push_back(this->Point(fv[i]));
      }
      first = this->Pts.data();
    }
    const glm::dvec3 firstNrm = f1 - f0 == 4 ? NewellSum4(first) : NewellSum(first, f1 - f0);
    if (glm::dot(nrm, firstNrm) < 0.0)
    {
      nrm = -nrm;
    }
    s.Normal = UnitOrZero(nrm, s.Width);
    s.FaceBegin = static_cast<std::uint32_t>(this->Faces.size());
    s.FaceCount = static_cast<std::uint32_t>(cn);
    this->Faces.insert(this->Faces.end(), cf, cf + cn);
    this->Secs.push_back(s);
  }

  /// The vertex bits of an edge key (low << 32 | high).
  static constexpr std::uint64_t VertexMask = 0xffffffffu;

  /// Rings of an open tube: BFS layers from one boundary loop.
  /// A tube of rings of k >= 3 vertices (Xfrog's tube form, Arbaro's stems, Blender's
  /// branches): consecutive rings joined by faces. Each end may be open, closed by an apex
  /// (triangles to one vertex: a cone tip, kept as a section of width 0), by a centre fan in
  /// the last ring's plane (a flat cap: no section) or by one polygon of 5 or more vertices.
  /// Rings are found as breadth-first layers from an open end (or, closed at both ends, from
  /// an end polygon's ring or an apex), so face order does not matter.
  bool Tube(const Int32* cf, std::size_t cn)
  {
    if (!this->TubeEdges(cf, cn))
    {
      return false;
    }
    const std::size_t nv = this->Verts.size();
    // Seed: an open end's boundary loop, else a cap polygon's ring.
    if (!this->Boundary.empty())
    {
      const std::size_t seed = this->LoopSeed(this->Boundary);
      return seed != nv && this->TubeFrom(seed, this->Boundary, cf, cn);
    }
    if (const std::size_t seed = this->LoopSeed(this->Caps);
        seed != nv && this->TubeFrom(seed, this->Caps, cf, cn))
    {
      return true;
    }
    if (this->TubeFromApex(cf, cn))
    {
      return true;
    }
    // A ring of three closed at both ends by single triangles.
    const std::size_t seed = this->LoopSeed(this->TriangleCaps);
    return seed != nv && this->TubeFrom(seed, this->TriangleCaps, cf, cn);
  }

  /// Tube(), step 1: the component's unique edges as CSR adjacency (Degree, Adj), with its
  /// boundary edges (one face), for ends closed by a polygon its cap edges (a polygon and
  /// another face, Caps), and for a triangle ring's triangle caps the edges of one triangle
  /// and one quad (TriangleCaps). False where a face repeats a vertex or an edge has more
  /// than two faces.
  bool TubeEdges(const Int32* cf, std::size_t cn)
  {
    const auto& fv = this->Mesh->FaceVertices;
    const std::size_t nv = this->Verts.size();
    // Edge keys (low << 32 | high), shifted left by two: bit 0 marks an edge of a cap
    // polygon (5+ vertices), bit 1 an edge of a triangle, so the faces of one edge still sort
    // next to each other.
    this->Edges.clear();
    for (std::size_t k = 0; k < cn; ++k)
    {
      const std::size_t b = this->FaceBegin(cf[k]), e = this->FaceEnd(cf[k]);
      const std::uint64_t kind = e - b >= 5 ? 1 : (e - b == 3 ? 2 : 0);
      for (std::size_t i = b; i < e; ++i)
      {
        std::uint64_t x = static_cast<std::uint64_t>(this->Local[this->Loc(fv[i])]);
        std::uint64_t y =
          static_cast<std::uint64_t>(this->Local[this->Loc(fv[i + 1 < e ? i + 1 : b])]);
        if (x == y)
        {
          return false;
        }
        this->Edges.push_back((std::min(x, y) << 32 | std::max(x, y)) << 2 | kind);
      }
    }
    std::sort(this->Edges.begin(), this->Edges.end());
    this->Degree.assign(nv + 1, 0);
    this->Unique.clear();
    this->Boundary.clear();
    this->Caps.clear();
    this->TriangleCaps.clear();
    for (std::size_t i = 0; i < this->Edges.size();)
    {
      const std::uint64_t key = this->Edges[i] >> 2;
      std::size_t j = i, polygons = 0, triangles = 0;
      while (j < this->Edges.size() && (this->Edges[j] >> 2) == key)
      {
        polygons += (this->Edges[j] & 1) ? 1 : 0;
        triangles += (this->Edges[j] & 2) ? 1 : 0;
        ++j;
      }
      if (j - i > 2)
      {
        return false; // non-manifold
      }
      this->Unique.push_back(key);
      ++this->Degree[(key >> 32) + 1];
      ++this->Degree[(key & VertexMask) + 1];
      if (j - i == 1)
      {
        this->Boundary.push_back(key);
      }
      else if (polygons == 1)
      {
        this->Caps.push_back(key);
      }
      else if (triangles == 1 && polygons == 0)
      {
        this->TriangleCaps.push_back(key);
      }
      i = j;
    }
    std::partial_sum(this->Degree.begin(), this->Degree.end(), this->Degree.begin());
    this->Adj.resize(2 * this->Unique.size());
    this->Fill.assign(this->Degree.begin(), this->Degree.end() - 1);
    for (const std::uint64_t e : this->Unique)
    {
      const std::size_t a = e >> 32, b = e & VertexMask;
      this->Adj[this->Fill[a]++] = static_cast<Int32>(b);
      this->Adj[this->Fill[b]++] = static_cast<Int32>(a);
    }
    return true;
  }

  /// The loop of `edges` through its earliest vertex: the vertex count when there is none,
  /// or when the edges do not form loops.
  std::size_t LoopSeed(const std::vector<std::uint64_t>& edges)
  {
    const std::size_t nv = this->Verts.size();
    this->BoundaryDegree.assign(nv, 0);
    for (const std::uint64_t e : edges)
    {
      ++this->BoundaryDegree[e >> 32];
      ++this->BoundaryDegree[e & VertexMask];
    }
    std::size_t seed = nv;
    for (std::size_t v = 0; v < nv; ++v)
    {
      if (this->BoundaryDegree[v] != 0 && this->BoundaryDegree[v] != 2)
      {
        return nv;
      }
      seed = seed == nv && this->BoundaryDegree[v] == 2 ? v : seed;
    }
    return seed;
  }

  /// Tube() closed at both ends by apexes or centre fans: from a vertex all of whose faces
  /// are triangles, the farthest from the middle first (a cone's tip), a few tries at most.
  bool TubeFromApex(const Int32* cf, std::size_t cn)
  {
    const auto& fv = this->Mesh->FaceVertices;
    const std::size_t nv = this->Verts.size();
    std::vector<char>& fanOnly = this->FanOnly;
    fanOnly.assign(nv, 1);
    for (std::size_t k = 0; k < cn; ++k)
    {
      const std::size_t b = this->FaceBegin(cf[k]), e = this->FaceEnd(cf[k]);
      for (std::size_t i = b; i < e && e - b != 3; ++i)
      {
        fanOnly[static_cast<std::size_t>(this->Local[this->Loc(fv[i])])] = 0;
      }
    }
    glm::dvec3 mean(0.0);
    for (std::size_t v = 0; v < nv; ++v)
    {
      mean += this->Point(this->Verts[v]) / static_cast<double>(nv);
    }
    std::vector<std::pair<double, std::size_t>> poles;
    for (std::size_t v = 0; v < nv; ++v)
    {
      if (fanOnly[v] && this->Degree[v + 1] - this->Degree[v] >= 3)
      {
        poles.push_back({ -glm::distance(this->Point(this->Verts[v]), mean), v });
      }
    }
    std::sort(poles.begin(), poles.end());
    for (std::size_t i = 0; i < poles.size() && i < 4; ++i)
    {
      if (this->TubeFrom(poles[i].second, {}, cf, cn))
      {
        return true;
      }
    }
    return false;
  }

  /// The layers of a tube in BFS order: [apex] ring ... ring [apex].
  struct TubeLayers
  {
    std::size_t Count = 0;                  ///< layers
    std::size_t RingBegin = 0, RingEnd = 0; ///< the layers that are rings
    std::size_t RingSize = 0;               ///< vertices per ring
  };

  /// Tube() from a seed: the loop through `seed` along `loop` edges, or the single vertex
  /// `seed` (an apex) when `loop` is empty.
  bool TubeFrom(std::size_t seed,
    const std::vector<std::uint64_t>& loop,
    const Int32* cf,
    std::size_t cn)
  {
    TubeLayers layers;
    if (!this->LayerVertices(seed, loop) || !this->SplitLayers(layers))
    {
      return false;
    }
    const std::size_t first = this->Secs.size();
    if (!this->AddRingSections(layers, first))
    {
      return this->DropSections(first);
    }
    this->AddApexSections(layers, first);
    this->AssignFacesToSections(layers, first, cf, cn);
    return true;
  }

  /// TubeFrom(), step 1: every vertex's BFS distance (Dist) from the seed loop, in BFS
  /// order (Queue). False where the seed does not reach every vertex.
  bool LayerVertices(std::size_t seed, const std::vector<std::uint64_t>& loop)
  {
    const std::size_t nv = this->Verts.size();
    this->Dist.assign(nv, -1);
    this->Queue.clear();
    this->Queue.push_back(static_cast<Int32>(seed));
    this->Dist[seed] = 0;
    for (std::size_t h = 0; h < this->Queue.size() && !loop.empty(); ++h)
    {
      // flood along the loop's edges only
      const std::size_t v = static_cast<std::size_t>(this->Queue[h]);
      for (std::size_t i = this->Degree[v]; i < this->Degree[v + 1]; ++i)
      {
        const std::size_t w = static_cast<std::size_t>(this->Adj[i]);
        const std::uint64_t key = static_cast<std::uint64_t>(std::min(v, w)) << 32 | std::max(v, w);
        if (this->Dist[w] < 0 && std::binary_search(loop.begin(), loop.end(), key))
        {
          this->Dist[w] = 0;
          this->Queue.push_back(static_cast<Int32>(w));
        }
      }
    }
    for (std::size_t h = 0; h < this->Queue.size(); ++h)
    {
      const std::size_t v = static_cast<std::size_t>(this->Queue[h]);
      for (std::size_t i = this->Degree[v]; i < this->Degree[v + 1]; ++i)
      {
        const std::size_t w = static_cast<std::size_t>(this->Adj[i]);
        if (this->Dist[w] < 0)
        {
          this->Dist[w] = this->Dist[v] + 1;
          this->Queue.push_back(static_cast<Int32>(w));
        }
      }
    }
    return this->Queue.size() == nv;
  }

  /// TubeFrom(), step 2: the layers (LayerStart), which of them are rings; false unless
  /// every ring has the same size k >= 3 and there are at least two layers.
  bool SplitLayers(TubeLayers& layers)
  {
    const std::size_t nv = this->Verts.size();
    std::vector<std::size_t>& start = this->LayerStart;
    start.assign(1, 0);
    for (std::size_t i = 1; i < nv; ++i)
    {
      if (this->Dist[static_cast<std::size_t>(this->Queue[i])] !=
        this->Dist[static_cast<std::size_t>(this->Queue[i - 1])])
      {
        start.push_back(i);
      }
    }
    start.push_back(nv);
    const std::size_t count = start.size() - 1;
    const bool firstApex = this->LayerSize(0) == 1;
    const bool lastApex = count > 1 && this->LayerSize(count - 1) == 1;
    const std::size_t ringBegin = firstApex ? 1 : 0, ringEnd = count - (lastApex ? 1 : 0);
    if (ringEnd <= ringBegin || ringEnd - ringBegin + (firstApex ? 1 : 0) + (lastApex ? 1 : 0) < 2)
    {
      return false;
    }
    const std::size_t k = this->LayerSize(ringBegin);
    if (k < 3)
    {
      return false;
    }
    for (std::size_t l = ringBegin; l < ringEnd; ++l)
    {
      if (this->LayerSize(l) != k)
      {
        return false;
      }
    }
    layers.Count = count;
    layers.RingBegin = ringBegin;
    layers.RingEnd = ringEnd;
    layers.RingSize = k;
    return true;
  }

  std::size_t LayerSize(std::size_t l) const
  {
    return this->LayerStart[l + 1] - this->LayerStart[l];
  }

  /// TubeFrom(), step 3: a section per ring, each ring walked along same-layer edges
  /// (LayerSection: each layer's section, counted from `first`). False where a ring is
  /// not one closed loop.
  bool AddRingSections(const TubeLayers& layers, std::size_t first)
  {
    const std::size_t k = layers.RingSize;
    std::vector<Int32>& sectionOf = this->LayerSection;
    sectionOf.assign(layers.Count, -1);
    for (std::size_t l = layers.RingBegin; l < layers.RingEnd; ++l)
    {
      const Int32* layer = this->Queue.data() + this->LayerStart[l];
      if (!this->OrderRing(layer, k))
      {
        return false;
      }
      CrossSection s;
      this->Ring.clear();
      for (const Int32 lv : this->Ordered)
      {
        this->Ring.push_back(this->Point(this->Verts[static_cast<std::size_t>(lv)]));
        s.Center += this->Ring.back();
      }
      s.Center /= static_cast<double>(k);
      s.Width = RingWidth(this->Ring, s.Center);
      s.Normal = UnitOrZero(NewellSum(this->Ring.data(), k), s.Width);
      sectionOf[l] = static_cast<Int32>(this->Secs.size() - first);
      this->Secs.push_back(s);
    }
    return true;
  }

  /// The `k` vertices of one layer in loop order (Ordered), from its first vertex; false
  /// where they are not one closed loop of same-layer edges.
  bool OrderRing(const Int32* layer, std::size_t k)
  {
    this->Ordered.assign(1, layer[0]);
    Int32 prev = -1, cur = layer[0];
    for (std::size_t step = 1; step <= k; ++step)
    {
      Int32 next = -1;
      int sameLayer = 0;
      for (std::size_t i = this->Degree[static_cast<std::size_t>(cur)];
           i < this->Degree[static_cast<std::size_t>(cur) + 1];
           ++i)
      {
        const Int32 w = this->Adj[i];
        if (static_cast<std::size_t>(this->Dist[static_cast<std::size_t>(w)]) ==
          static_cast<std::size_t>(this->Dist[static_cast<std::size_t>(layer[0])]))
        {
          ++sameLayer;
          if (w != prev && next < 0)
          {
            next = w;
          }
        }
      }
      if (sameLayer != 2 || next < 0)
      {
        return false;
      }
      if (step == k)
      {
        return next == layer[0];
      }
      if (next == layer[0])
      {
        return false;
      }
      this->Ordered.push_back(next);
      prev = cur;
      cur = next;
    }
    return true;
  }

  /// TubeFrom(), step 4: an apex off the neighbouring ring's plane is a cone tip: the
  /// branch's end, width 0. One in that plane (a centre fan) is a flat cap: its ring
  /// already ends the branch.
  void AddApexSections(const TubeLayers& layers, std::size_t first)
  {
    std::vector<Int32>& sectionOf = this->LayerSection;
    for (const std::size_t l : { std::size_t(0), layers.Count - 1 })
    {
      if (this->LayerSize(l) != 1 || sectionOf[l] >= 0)
      {
        continue;
      }
      const std::size_t ringLayer = l == 0 ? layers.RingBegin : layers.RingEnd - 1;
      const CrossSection& ring = this->Secs[first + static_cast<std::size_t>(sectionOf[ringLayer])];
      const glm::dvec3 apex =
        this->Point(this->Verts[static_cast<std::size_t>(this->Queue[this->LayerStart[l]])]);
      const double height = std::fabs(glm::dot(apex - ring.Center, ring.Normal));
      if (glm::length(ring.Normal) > 0.0 && height <= 0.1 * ring.Width)
      {
        sectionOf[l] = sectionOf[ringLayer];
        continue;
      }
      CrossSection tipSection;
      tipSection.Center = apex;
      tipSection.Width = 0.0;
      tipSection.Normal = ring.Normal;
      sectionOf[l] = static_cast<Int32>(this->Secs.size() - first);
      if (l == 0)
      {
        // A cone at the start: its tip comes first along the tube.
        this->Secs.push_back(tipSection);
        std::rotate(this->Secs.begin() + first, this->Secs.end() - 1, this->Secs.end());
        for (std::size_t m = 1; m < layers.Count; ++m)
        {
          sectionOf[m] += sectionOf[m] >= 0 ? 1 : 0;
        }
        sectionOf[0] = 0;
      }
      else
      {
        this->Secs.push_back(tipSection);
      }
    }
  }

  /// TubeFrom(), step 5: a face belongs to the section of its lowest layer (the last ring
  /// has none, unless an apex follows it); counting sort keeps file order within a section.
  void AssignFacesToSections(const TubeLayers& layers,
    std::size_t first,
    const Int32* cf,
    std::size_t cn)
  {
    const auto& fv = this->Mesh->FaceVertices;
    const std::vector<Int32>& sectionOf = this->LayerSection;
    const std::size_t sections = this->Secs.size() - first;
    this->Keep.resize(cn);
    this->Fill.assign(sections + 1, 0);
    for (std::size_t f = 0; f < cn; ++f)
    {
      std::size_t l = layers.Count - 1;
      for (std::size_t i = this->FaceBegin(cf[f]); i < this->FaceEnd(cf[f]); ++i)
      {
        l = std::min(l,
          static_cast<std::size_t>(
            this->Dist[static_cast<std::size_t>(this->Local[this->Loc(fv[i])])]));
      }
      const Int32 section = sectionOf[l];
      this->Keep[f] = section;
      ++this->Fill[static_cast<std::size_t>(section) + 1];
    }
    const std::size_t base = this->Faces.size();
    for (std::size_t l = 0; l < sections; ++l)
    {
      CrossSection& sec = this->Secs[first + l];
      sec.FaceBegin = static_cast<std::uint32_t>(base + this->Fill[l]);
      sec.FaceCount = static_cast<std::uint32_t>(this->Fill[l + 1]);
      this->Fill[l + 1] += this->Fill[l];
    }
    this->Faces.resize(base + cn);
    for (std::size_t f = 0; f < cn; ++f)
    {
      this->Faces[base + this->Fill[static_cast<std::size_t>(this->Keep[f])]++] = cf[f];
    }
  }

  /// Undoes the sections a failed TubeFrom() added; returns false.
  bool DropSections(std::size_t first)
  {
    this->Secs.resize(first);
    return false;
  }

  /// The branch's sections are Secs[secBase, end); `base`: where the branch
  /// starts in Faces.
  void MergeDuplicates(const std::string& name,
    std::size_t secBase,
    std::size_t base,
    std::size_t index)
  {
    CrossSection* secs = this->Secs.data() + secBase;
    const std::size_t n = this->Secs.size() - secBase;
    if (n < 2)
    {
      return;
    }
    glm::dvec3 lo = secs[0].Center, hi = lo;
    double maxWidth = 0.0;
    for (const CrossSection& s : SectionList(secs, n))
    {
      lo = glm::min(lo, s.Center);
      hi = glm::max(hi, s.Center);
      maxWidth = std::max(maxWidth, s.Width);
    }
    const double extent = glm::distance(lo, hi);
    const double window = 1e-6 * (maxWidth + extent);
    // Sweep along x: only near-equal x can be duplicates.
    this->SortIdx.resize(n);
    std::iota(this->SortIdx.begin(), this->SortIdx.end(), 0);
    std::sort(this->SortIdx.begin(),
      this->SortIdx.end(),
      [&secs](Int32 x, Int32 y)
      {
        return secs[static_cast<std::size_t>(x)].Center.x <
          secs[static_cast<std::size_t>(y)].Center.x;
      });
    this->Keep.assign(n, -1);
    std::size_t merged = 0;
    for (std::size_t i = 0; i < n; ++i)
    {
      const CrossSection& a = secs[static_cast<std::size_t>(this->SortIdx[i])];
      for (std::size_t j = i + 1; j < n; ++j)
      {
        const CrossSection& c = secs[static_cast<std::size_t>(this->SortIdx[j])];
        if (c.Center.x - a.Center.x > window)
        {
          break;
        }
        const double tol = 1e-6 * (std::max(a.Width, c.Width) + extent);
        if (glm::distance(a.Center, c.Center) <= tol && std::abs(a.Width - c.Width) <= tol)
        {
          // the later one in file order goes into the earlier one
          Int32 x = this->SortIdx[i], y = this->SortIdx[j];
          if (x > y)
          {
            std::swap(x, y);
          }
          while (this->Keep[static_cast<std::size_t>(x)] >= 0)
          {
            x = this->Keep[static_cast<std::size_t>(x)];
          }
          while (this->Keep[static_cast<std::size_t>(y)] >= 0)
          {
            y = this->Keep[static_cast<std::size_t>(y)];
          }
          if (x != y)
          {
            this->Keep[static_cast<std::size_t>(std::max(x, y))] = std::min(x, y);
            ++merged;
          }
        }
      }
    }
    if (merged == 0)
    {
      return;
    }
    // A kept section's faces: its own, then its duplicates' in file order.
    std::vector<CrossSection> kept;
    kept.reserve(n - merged);
    std::vector<Int32> newIndex(n, -1), root(n);
    for (std::size_t i = 0; i < n; ++i)
    {
      Int32 r = static_cast<Int32>(i);
      while (this->Keep[static_cast<std::size_t>(r)] >= 0)
      {
        r = this->Keep[static_cast<std::size_t>(r)];
      }
      root[i] = r;
      if (r == static_cast<Int32>(i))
      {
        newIndex[i] = static_cast<Int32>(kept.size());
        kept.push_back(secs[i]);
      }
      else
      {
        kept[static_cast<std::size_t>(newIndex[static_cast<std::size_t>(r)])].FaceCount +=
          secs[i].FaceCount;
      }
    }
    std::size_t next = base;
    for (CrossSection& s : kept)
    {
      s.FaceBegin = static_cast<std::uint32_t>(next);
      next += s.FaceCount;
    }
    const std::vector<Int32> old(
      this->Faces.begin() + static_cast<std::ptrdiff_t>(base), this->Faces.end());
    std::vector<std::size_t> fill(kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k)
    {
      fill[k] = kept[k].FaceBegin;
    }
    for (std::size_t i = 0; i < n; ++i)
    {
      std::size_t& to = fill[static_cast<std::size_t>(newIndex[static_cast<std::size_t>(root[i])])];
      const auto from = old.begin() + static_cast<std::ptrdiff_t>(secs[i].FaceBegin - base);
      std::copy(from,
        from + static_cast<std::ptrdiff_t>(secs[i].FaceCount),
        this->Faces.begin() + static_cast<std::ptrdiff_t>(to));
      to += secs[i].FaceCount;
    }
    std::copy(kept.begin(), kept.end(), secs);
    this->Secs.resize(secBase + kept.size());
    this->Warnings.emplace_back(index,
      "branch '" + name + "': merged " + std::to_string(merged) + " duplicate cross-section(s)");
  }

  const ObjMesh* Mesh;
  const std::string* File;
  Int32 Lo = 0;
  bool Dense = true;
  std::vector<Int32> Sorted; // distinct vertex ids when not dense

  // Per-branch scratch.
  std::vector<Int32> Comp, CompFaces, Verts, Adj, Dist, Queue, Ordered, SortIdx, Keep;
  std::vector<std::size_t> CompStart, Fill, Degree;
  std::vector<int> BoundaryDegree;
  std::vector<std::uint64_t> Edges, Unique, Boundary, Caps, TriangleCaps;
  std::vector<char> FanOnly;
  std::vector<std::size_t> LayerStart;
  std::vector<Int32> LayerSection;
  std::vector<glm::dvec3> Ring, Pts;
};

class Builder
{
public:
  Builder(const ObjMesh& mesh,
    const std::string& fileName,
    const XfrogTreeOptions& options,
    XfrogTree& tree)
    : Mesh(mesh)
    , File(fileName)
    , Options(options)
    , Tree(tree)
  {
  }

  bool Run(std::string& error)
  {
    // Progress after each pass, by its rough share of the time on a large tree.
    const WorkRange work(this->Options.Control);
    const auto at = [&](double fraction)
    { return ReportOrStop(work, fraction, this->File, error); };
    if (!at(0.0) || !this->CheckMesh(error) || !at(0.05) || !this->Classify(error) || !at(0.25) ||
      !this->Sections(error) || !at(0.65) || !this->Levels(error) || !at(0.85))
    {
      return false;
    }
    this->SortBranches();
    this->GatherFaces();
    if (!at(0.9))
    {
      return false;
    }
    this->Leaves();
    return at(1.0);
  }

private:
  glm::dvec3 Point(Int32 v) const
  {
    const float* p = this->Mesh.Positions.data() + 3 * static_cast<std::size_t>(v);
    return glm::dvec3(p[0], p[1], p[2]);
  }

  std::size_t FaceBegin(Int32 f) const
  {
    return static_cast<std::size_t>(this->Mesh.FaceOffsets[static_cast<std::size_t>(f)]);
  }
  std::size_t FaceEnd(Int32 f) const
  {
    return static_cast<std::size_t>(this->Mesh.FaceOffsets[static_cast<std::size_t>(f) + 1]);
  }

  std::string FaceLine(Int32 f) const
  {
    const auto& lines = this->Mesh.FaceLine;
    return static_cast<std::size_t>(f) < lines.size()
      ? std::to_string(lines[static_cast<std::size_t>(f)])
      : "?";
  }

  /// A hand-built mesh may be inconsistent: check what we index with.
  bool CheckMesh(std::string& error)
  {
    const ObjMesh& m = this->Mesh;
    const std::size_t nf = m.NumFaces();
    if (m.FaceOffsets.empty() || m.FaceOffsets[0] != 0 || m.FaceGroup.size() != nf ||
      (!m.FaceSmoothing.empty() && m.FaceSmoothing.size() != nf) ||
      static_cast<std::size_t>(m.FaceOffsets.back()) != m.FaceVertices.size() ||
      m.Positions.size() % 3 != 0)
    {
      error = this->File + ": inconsistent mesh arrays";
      return false;
    }
    for (std::size_t f = 0; f < nf; ++f)
    {
      if (m.FaceOffsets[f + 1] - m.FaceOffsets[f] < 3 || m.FaceGroup[f] < 0 ||
        static_cast<std::size_t>(m.FaceGroup[f]) >= m.GroupNames.size())
      {
        error = this->File + ": inconsistent mesh arrays (face " + std::to_string(f) + ")";
        return false;
      }
    }
    const Int32 np = static_cast<Int32>(m.NumPoints());
    for (const Int32 v : m.FaceVertices)
    {
      if (v < 0 || v >= np)
      {
        error = this->File + ": inconsistent mesh arrays (vertex index " + std::to_string(v) + ")";
        return false;
      }
    }
    if (nf == 0)
    {
      error = this->File + ": no faces";
      return false;
    }
    return true;
  }

  /// `patterns`: the leaf patterns, lower-cased once by the caller.
  static bool IsLeafName(const std::string& name, const std::vector<std::string>& patterns)
  {
    const std::string lower = Lower(name);
    for (const std::string& pattern : patterns)
    {
      if (!pattern.empty() && lower.find(pattern) != std::string::npos)
      {
        return true;
      }
    }
    return false;
  }

  Int32 Smoothing(std::size_t f) const
  {
    return this->Mesh.FaceSmoothing.empty() ? 0 : this->Mesh.FaceSmoothing[f];
  }

  /// Groups faces (counting sort by group) and decides what each group is.
  bool Classify(std::string& error)
  {
    const ObjMesh& m = this->Mesh;
    const std::size_t ng = m.GroupNames.size(), nf = m.NumFaces();
    std::vector<std::size_t> start;
    std::vector<Int32> byGroup;
    this->FacesByGroup(start, byGroup);
    // Arbaro: some branch-like group holds several smoothing groups.
    std::vector<char> leaf;
    const bool arbaro = this->LeafGroups(start, byGroup, leaf);

    this->LeafFace.assign(nf, 0);
    this->BranchFaces.reserve(nf);
    this->Inputs.reserve(ng); // one per group, except in Arbaro files
    this->Tree.Branches.reserve(ng);
    std::vector<std::pair<Int32, Int32>> bySmoothing;
    for (std::size_t g = 0; g < ng; ++g)
    {
      if (start[g] == start[g + 1])
      {
        continue; // no faces: nothing to build
      }
      const std::string& name = m.GroupNames[g];
      std::string prefix;
      long number = 0;
      const bool branch = !leaf[g] && (arbaro || SplitBranchName(name, prefix, number));
      if (!branch)
      {
        if (!leaf[g])
        {
          this->Tree.Warnings.push_back("group '" + name +
            "' is neither a leaf nor named <Level><N>; its faces are kept as leaf geometry");
        }
        for (std::size_t k = start[g]; k < start[g + 1]; ++k)
        {
          this->LeafFace[static_cast<std::size_t>(byGroup[k])] = 1;
        }
      }
      else if (!arbaro)
      {
        this->GroupBranches(name, prefix, number, start[g], start[g + 1], byGroup);
      }
      else
      {
        this->SmoothingBranches(name, start[g], start[g + 1], byGroup, bySmoothing);
      }
    }
    if (this->Inputs.empty() && !this->Pieces(start, byGroup, leaf))
    {
      error = this->File + ": no branch groups (expected groups named <Level><N>, e.g. Branch12)";
      return false;
    }
    return true;
  }

  /// The faces grouped by their group, in file order: group g's are
  /// byGroup[start[g] .. start[g + 1]).
  void FacesByGroup(std::vector<std::size_t>& start, std::vector<Int32>& byGroup) const
  {
    const ObjMesh& m = this->Mesh;
    const std::size_t ng = m.GroupNames.size(), nf = m.NumFaces();
    start.assign(ng + 1, 0);
    for (std::size_t f = 0; f < nf; ++f)
    {
      ++start[static_cast<std::size_t>(m.FaceGroup[f]) + 1];
    }
    std::partial_sum(start.begin(), start.end(), start.begin());
    byGroup.resize(nf);
    {
      std::vector<std::size_t> fill(start.begin(), start.end() - 1);
      for (std::size_t f = 0; f < nf; ++f)
      {
        byGroup[fill[static_cast<std::size_t>(m.FaceGroup[f])]++] = static_cast<Int32>(f);
      }
    }
  }

  /// Which groups are leaves (by name); true for an Arbaro file, where some branch-like
  /// group holds several smoothing groups.
  bool LeafGroups(const std::vector<std::size_t>& start,
    const std::vector<Int32>& byGroup,
    std::vector<char>& leaf) const
  {
    const ObjMesh& m = this->Mesh;
    const std::size_t ng = m.GroupNames.size();
    std::vector<std::string> patterns;
    for (const std::string& pattern : this->Options.LeafPatterns)
    {
      patterns.push_back(Lower(pattern));
    }
    leaf.assign(ng, 0);
    bool arbaro = false;
    for (std::size_t g = 0; g < ng; ++g)
    {
      leaf[g] = IsLeafName(m.GroupNames[g], patterns);
      Int32 first = 0;
      for (std::size_t k = start[g]; k < start[g + 1] && !leaf[g] && !arbaro; ++k)
      {
        const Int32 s = this->Smoothing(static_cast<std::size_t>(byGroup[k]));
        if (s != 0 && first != 0 && s != first)
        {
          arbaro = true;
        }
        first = first ? first : s;
      }
    }

    return arbaro;
  }

  /// The branches of a group named <Level><N>: byGroup[begin, end).
  void GroupBranches(const std::string& name,
    const std::string& prefix,
    long number,
    std::size_t begin,
    std::size_t end,
    const std::vector<Int32>& byGroup)
  {
    // A name given to two groups (`g Branch1` again after other groups) is two branches:
    // its faces run in file order, so a jump starts the second.
    for (std::size_t k = begin; k < end;)
    {
      std::size_t run = k + 1;
      while (run < end && byGroup[run] == byGroup[run - 1] + 1)
      {
        ++run;
      }
      if (k > begin)
      {
        this->Tree.Warnings.push_back(this->File + ":" + this->FaceLine(byGroup[k]) + ": group '" +
          name + "' appears again (first on line " + this->FaceLine(byGroup[begin]) +
          "): read as another branch of that name");
      }
      XfrogBranch& out = this->Tree.Branches.emplace_back();
      out.Name = name;
      out.LevelName = prefix;
      out.Number = number;
      BranchInput b;
      b.Group = &name;
      b.FaceBegin = this->BranchFaces.size();
      this->BranchFaces.insert(this->BranchFaces.end(), byGroup.begin() + k, byGroup.begin() + run);
      b.FaceEnd = this->BranchFaces.size();
      this->Inputs.push_back(b);
      k = run;
    }
  }

  /// Arbaro: the group is a level, each smoothing group one branch.
  void SmoothingBranches(const std::string& name,
    std::size_t begin,
    std::size_t end,
    const std::vector<Int32>& byGroup,
    std::vector<std::pair<Int32, Int32>>& bySmoothing)
  {
    bySmoothing.clear();
    for (std::size_t k = begin; k < end; ++k)
    {
      bySmoothing.emplace_back(this->Smoothing(static_cast<std::size_t>(byGroup[k])), byGroup[k]);
    }
    std::sort(bySmoothing.begin(), bySmoothing.end());
    for (std::size_t k = 0; k < bySmoothing.size();)
    {
      const Int32 s = bySmoothing[k].first;
      XfrogBranch& out = this->Tree.Branches.emplace_back();
      out.Name = name + "/s" + std::to_string(s);
      out.LevelName = name;
      out.Number = s;
      BranchInput b;
      b.Group = &name;
      b.FaceBegin = this->BranchFaces.size();
      for (; k < bySmoothing.size() && bySmoothing[k].first == s; ++k)
      {
        this->BranchFaces.push_back(bySmoothing[k].second);
      }
      b.FaceEnd = this->BranchFaces.size();
      this->Inputs.push_back(b);
    }
  }

  /// No group names a branch (no groups at all, or one object for the whole tree, as Blender
  /// writes): each connected piece of the groups that are not leaves is a branch, named
  /// `<group>/<N>`; pieces that are no tube go to the leaves (Sections), levels come from the
  /// geometry (Levels). False when there is nothing to split.
  bool Pieces(const std::vector<std::size_t>& start,
    const std::vector<Int32>& byGroup,
    const std::vector<char>& leaf)
  {
    const ObjMesh& m = this->Mesh;
    const std::size_t ng = m.GroupNames.size();
    const std::size_t nv = m.Positions.size() / 3;
    std::vector<Int32> parent(nv);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&parent](Int32 v)
    {
      while (parent[static_cast<std::size_t>(v)] != v)
      {
        v = parent[static_cast<std::size_t>(v)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
      }
      return v;
    };
    const auto& fv = m.FaceVertices;
    for (std::size_t g = 0; g < ng; ++g)
    {
      for (std::size_t k = start[g]; k < start[g + 1] && !leaf[g]; ++k)
      {
        const Int32 f = byGroup[k];
        const Int32 a = find(fv[this->FaceBegin(f)]);
        for (std::size_t c = this->FaceBegin(f) + 1; c < this->FaceEnd(f); ++c)
        {
          const Int32 b = find(fv[c]);
          if (a != b)
          {
            parent[static_cast<std::size_t>(b)] = a;
          }
        }
      }
    }
    for (std::size_t g = 0; g < ng; ++g)
    {
      if (leaf[g] || start[g] == start[g + 1])
      {
        continue;
      }
      // The group's faces by piece, pieces in order of their first face.
      std::vector<std::pair<Int32, Int32>> byPiece; // (piece order, face)
      std::unordered_map<Int32, Int32> order;
      for (std::size_t k = start[g]; k < start[g + 1]; ++k)
      {
        const Int32 f = byGroup[k];
        const Int32 root = find(fv[this->FaceBegin(f)]);
        const auto it = order.emplace(root, static_cast<Int32>(order.size())).first;
        byPiece.emplace_back(it->second, f);
      }
      std::stable_sort(byPiece.begin(),
        byPiece.end(),
        [](const auto& x, const auto& y) { return x.first < y.first; });
      const std::string& name = m.GroupNames[g];
      for (std::size_t k = 0; k < byPiece.size();)
      {
        const Int32 piece = byPiece[k].first;
        XfrogBranch& out = this->Tree.Branches.emplace_back();
        out.Name = name + "/" + std::to_string(piece + 1);
        out.Number = piece + 1;
        BranchInput b;
        b.Group = &name;
        b.FaceBegin = this->BranchFaces.size();
        for (; k < byPiece.size() && byPiece[k].first == piece; ++k)
        {
          this->BranchFaces.push_back(byPiece[k].second);
          this->LeafFace[static_cast<std::size_t>(byPiece[k].second)] = 0;
        }
        b.FaceEnd = this->BranchFaces.size();
        this->Inputs.push_back(b);
      }
    }
    // The warnings that sent these groups to the leaves no longer hold.
    auto& w = this->Tree.Warnings;
    w.erase(std::remove_if(w.begin(),
              w.end(),
              [](const std::string& x)
              { return x.find("is neither a leaf nor named <Level><N>") != std::string::npos; }),
      w.end());
    this->PieceMode = !this->Inputs.empty();
    return this->PieceMode;
  }

  /// Worker t's branches [begin, end): their sections (or, in piece mode, whether each is a
  /// leaf). False with `error` at the first that fails.
  bool SectionsOfBranches(std::size_t t, std::size_t begin, std::size_t end, std::string& error)
  {
    SectionWorker& worker = this->Workers[t];
    if (begin < end)
    {
      // Squares give at most one section per face: no regrowth (untouched
      // capacity costs no memory).
      worker.Secs.reserve(
        this->Inputs[end - 1].FaceEnd - this->Inputs[begin].FaceBegin + end - begin);
    }
    for (std::size_t b = begin; b < end; ++b)
    {
      const BranchInput& in = this->Inputs[b];
      XfrogBranch& out = this->Tree.Branches[b];
      this->BranchWorker[b] = static_cast<Int32>(t);
      this->SectionFirst[b] = worker.Secs.size();
      const std::size_t faces = in.FaceEnd - in.FaceBegin;
      if (this->PieceMode && PieceVertices(in) <= 4)
      {
        this->PieceLeaf[b] = 1; // a card: no branch is one square
        continue;
      }
      if (!worker.BranchSections(in, this->BranchFaces.data() + in.FaceBegin, b, out, error))
      {
        if (this->PieceMode && faces <= 64)
        {
          // A small piece that is no tube: a leaf (a card, a leaf with a stalk).
          worker.Secs.resize(this->SectionFirst[b]);
          this->PieceLeaf[b] = 1;
          error.clear();
          continue;
        }
        if (this->PieceMode)
        {
          error = this->File + ":" + this->FaceLine(this->BranchFaces[in.FaceBegin]) + ": '" +
            *in.Group + "' holds no cross-sections or tubes (piece " + std::to_string(out.Number) +
            ", " + std::to_string(faces) +
            " faces, is one welded surface): give each branch its own tube or group";
        }
        return false;
      }
      this->SectionCount[b] = worker.Secs.size() - this->SectionFirst[b];
    }
    return true;
  }

  bool Sections(std::string& error)
  {
    const std::size_t nb = this->Inputs.size();
    // Branches are independent: contiguous runs of them (balanced by face
    // count) go to the threads, and results are merged in branch order.
    const std::size_t nf = this->BranchFaces.size();
    const std::size_t nt =
      std::max<std::size_t>(1, std::min<std::size_t>({ ResolveThreadCount(0), nf / 8192, nb }));
    this->Workers.assign(nt, SectionWorker(this->Mesh, this->File));
    this->BranchWorker.assign(nb, 0);
    std::vector<std::size_t> bounds(nt + 1, nb);
    for (std::size_t t = 0; t < nt; ++t)
    {
      const std::size_t at = nf * t / nt;
      bounds[t] = static_cast<std::size_t>(
        std::lower_bound(this->Inputs.begin(),
          this->Inputs.end(),
          at,
          [](const BranchInput& in, std::size_t f) { return in.FaceBegin < f; }) -
        this->Inputs.begin());
    }
    bounds[0] = 0;
    std::vector<std::string> errors(nt);
    std::vector<char> failed(nt, 0);
    this->SectionFirst.assign(nb, 0);
    this->SectionCount.assign(nb, 0);
    this->PieceLeaf.assign(nb, 0);
    ParallelJobs(nt,
      [&](std::size_t t)
      { failed[t] = !this->SectionsOfBranches(t, bounds[t], bounds[t + 1], errors[t]); });
    for (std::size_t t = 0; t < nt; ++t)
    {
      if (failed[t])
      {
        error = errors[t]; // the first failing branch in file order
        return false;
      }
    }
    for (SectionWorker& worker : this->Workers)
    {
      for (auto& w : worker.Warnings)
      {
        this->Tree.Warnings.push_back(std::move(w.second));
      }
      worker.Warnings.clear();
    }
    std::size_t leafPieceFaces = 0;
    for (SectionWorker& worker : this->Workers)
    {
      for (const Int32 f : worker.LeafFaces)
      {
        this->LeafFace[static_cast<std::size_t>(f)] = 1;
      }
      leafPieceFaces += worker.LeafFaces.size();
      worker.LeafFaces.clear();
    }
    if (leafPieceFaces > 0 && !this->PieceMode)
    {
      this->Tree.Warnings.push_back(std::to_string(leafPieceFaces) +
        " face(s) of small pieces in branch groups that are no square or tube were read as leaves");
    }
    bool emptyBranches = false;
    for (std::size_t b = 0; b < nb; ++b)
    {
      if (this->SectionCount[b] == 0)
      {
        this->PieceLeaf[b] = 1; // every piece of it was a leaf
        emptyBranches = true;
      }
    }
    if ((this->PieceMode || emptyBranches) && !this->DropLeafPieces(error))
    {
      return false;
    }
    // The workers' tables are complete: the views stay valid until GatherFaces.
    for (std::size_t b = 0; b < this->Inputs.size(); ++b)
    {
      this->Tree.Branches[b].Sections =
        SectionList(this->Workers[static_cast<std::size_t>(this->BranchWorker[b])].Secs.data() +
            this->SectionFirst[b],
          this->SectionCount[b]);
    }
    return true;
  }

  /// Distinct vertices of a piece.
  std::size_t PieceVertices(const BranchInput& in) const
  {
    std::vector<Int32> v;
    for (std::size_t k = in.FaceBegin; k < in.FaceEnd && v.size() <= 8; ++k)
    {
      for (std::size_t c = this->FaceBegin(this->BranchFaces[k]);
           c < this->FaceEnd(this->BranchFaces[k]);
           ++c)
      {
        if (std::find(v.begin(), v.end(), this->Mesh.FaceVertices[c]) == v.end())
        {
          v.push_back(this->Mesh.FaceVertices[c]);
        }
      }
    }
    return v.size();
  }

  /// Piece mode: the pieces Sections found to be leaves leave the branch list for the leaves.
  bool DropLeafPieces(std::string& error)
  {
    std::size_t kept = 0, leaves = 0;
    for (std::size_t b = 0; b < this->Inputs.size(); ++b)
    {
      if (this->PieceLeaf[b])
      {
        for (std::size_t k = this->Inputs[b].FaceBegin; k < this->Inputs[b].FaceEnd; ++k)
        {
          this->LeafFace[static_cast<std::size_t>(this->BranchFaces[k])] = 1;
        }
        ++leaves;
        continue;
      }
      if (kept != b)
      {
        this->Inputs[kept] = this->Inputs[b];
        this->Tree.Branches[kept] = std::move(this->Tree.Branches[b]);
        this->SectionFirst[kept] = this->SectionFirst[b];
        this->SectionCount[kept] = this->SectionCount[b];
        this->BranchWorker[kept] = this->BranchWorker[b];
      }
      ++kept;
    }
    if (kept == 0)
    {
      error = this->File + ": no piece is a tube of rings: nothing to read as branches";
      return false;
    }
    this->Inputs.resize(kept);
    this->Tree.Branches.resize(kept);
    this->SectionFirst.resize(kept);
    this->SectionCount.resize(kept);
    this->BranchWorker.resize(kept);
    if (leaves > 0)
    {
      this->Tree.Warnings.push_back(this->PieceMode
          ? std::to_string(kept) + " connected pieces read as branches, " + std::to_string(leaves) +
            " small ones as leaves (the file names no branch groups)"
          : std::to_string(leaves) + " branch group(s) held only leaf pieces: read as leaves");
    }
    return true;
  }

  /// Section faces into XfrogTree::SectionFaces, in (sorted) branch order, and
  /// the workers' section tables into XfrogTree::SectionStorage.
  void GatherFaces()
  {
    auto& tree = this->Tree;
    std::vector<Int32> oldIndex(this->NewIndex.size());
    for (std::size_t i = 0; i < this->NewIndex.size(); ++i)
    {
      oldIndex[static_cast<std::size_t>(this->NewIndex[i])] = static_cast<Int32>(i);
    }
    std::size_t total = 0;
    for (const SectionWorker& worker : this->Workers)
    {
      total += worker.Faces.size();
    }
    tree.SectionFaces.resize(total);
    std::size_t next = 0;
    for (std::size_t b = 0; b < tree.Branches.size(); ++b)
    {
      const std::size_t old = static_cast<std::size_t>(oldIndex[b]);
      SectionWorker& worker = this->Workers[static_cast<std::size_t>(this->BranchWorker[old])];
      // The sections stay where their worker put them (the views already
      // point there); only their face ranges move to the gathered order.
      CrossSection* secs = worker.Secs.data() + this->SectionFirst[old];
      for (std::size_t k = 0; k < this->SectionCount[old]; ++k)
      {
        CrossSection& s = secs[k];
        std::copy_n(worker.Faces.begin() + static_cast<std::ptrdiff_t>(s.FaceBegin),
          s.FaceCount,
          tree.SectionFaces.begin() + static_cast<std::ptrdiff_t>(next));
        s.FaceBegin = static_cast<std::uint32_t>(next);
        next += s.FaceCount;
      }
    }
    for (SectionWorker& worker : this->Workers)
    {
      worker.Faces = std::vector<Int32>();
      // A move keeps the buffer, so the views stay valid.
      tree.SectionStorage.push_back(std::move(worker.Secs));
    }
  }

  static double MaxWidth(const XfrogBranch& b)
  {
    double w = 0.0;
    for (const CrossSection& s : b.Sections)
    {
      w = std::max(w, s.Width);
    }
    return w;
  }

  static std::string JoinNames(const std::vector<std::string>& names)
  {
    std::string s;
    for (const std::string& n : names)
    {
      s += (s.empty() ? "" : ", ") + n;
    }
    return s;
  }

  /// Piece mode: the hierarchy from the geometry. The widest piece is a trunk; each other
  /// piece hangs from the wider piece whose centre line passes nearest its root relative to
  /// that piece's width, if its root lies inside one, else from the wider piece whose surface
  /// is nearest to either of its ends, unless it is trunk-wide and stands apart (another
  /// tree's trunk). Its level is its depth. Given level names name the depths. One tree over
  /// the centre lines' segments answers both searches among the wider pieces.
  bool PieceLevels(std::string& error)
  {
    const std::size_t n = this->Tree.Branches.size();
    PieceRanking p = this->RankPieces();
    SegmentTree tree;
    tree.Build(this->PieceSegments(p));
    // Parents do not depend on one another: found on every core, then depths in width order.
    // A trunk-wide piece far from every wider piece's surface (more than 4 of its widths)
    // stands on its own: it is the trunk of another tree. A thinner one far from the rest
    // still hangs from the nearest wider piece (a detached twig, not a tree).
    std::vector<Int32> parentOf(n, static_cast<Int32>(n > 0 ? p.Rank[0] : 0));
    const std::size_t threads =
      std::max<std::size_t>(1, std::min<std::size_t>(ResolveThreadCount(0), n / 2048));
    ParallelChunks(n,
      threads,
      [&](std::size_t from, std::size_t to, std::size_t)
      {
        for (std::size_t r = std::max<std::size_t>(from, 1); r < to; ++r)
        {
          this->PieceParent(p, tree, r, parentOf);
        }
      });
    this->PieceDepths(p, parentOf);
    (void)error;
    return true;
  }

  /// Pieces by width, widest first, and their root sections.
  struct PieceRanking
  {
    std::vector<double> Width;       ///< per piece: its widest section
    std::vector<std::size_t> Rank;   ///< pieces, widest first (stable)
    std::vector<std::size_t> RankOf; ///< per piece: its place in Rank
    std::vector<glm::dvec3> RootCenter;
    std::vector<double> RootWidth;
  };

  PieceRanking RankPieces() const
  {
    const auto& branches = this->Tree.Branches;
    const std::size_t n = branches.size();
    PieceRanking p;
    p.Width.resize(n);
    for (std::size_t b = 0; b < n; ++b)
    {
      p.Width[b] = MaxWidth(branches[b]);
    }
    p.Rank.resize(n);
    std::iota(p.Rank.begin(), p.Rank.end(), 0);
    std::stable_sort(p.Rank.begin(),
      p.Rank.end(),
      [&p](std::size_t x, std::size_t y) { return p.Width[x] > p.Width[y]; });
    p.RankOf.resize(n);
    for (std::size_t r = 0; r < n; ++r)
    {
      p.RankOf[p.Rank[r]] = r;
    }
    p.RootCenter.assign(n, glm::dvec3(0.0));
    p.RootWidth.assign(n, 0.0);
    return p;
  }

  /// The segments of every piece's centre line (and, into `p`, each root section).
  std::vector<SegmentTree::Segment> PieceSegments(PieceRanking& p) const
  {
    const auto& branches = this->Tree.Branches;
    const std::size_t n = branches.size();
    // Every piece's centre line, one segment between consecutive sections, in one tree. A
    // piece's first width from its root end (its wider end), except the trunk's, is marked:
    // that part of a child lies inside its own parent, where a sibling leaving beside it
    // would otherwise find it nearer than the parent's surface. Only the root test sees it.
    std::vector<SegmentTree::Segment> segments;
    std::vector<double> arc;
    for (std::size_t b = 0; b < n; ++b)
    {
      const SectionList& secs = branches[b].Sections;
      if (secs.empty())
      {
        continue;
      }
      const bool reversed = secs.back().Width > secs.front().Width;
      const CrossSection& rootSection = reversed ? secs.back() : secs.front();
      p.RootCenter[b] = rootSection.Center;
      p.RootWidth[b] = rootSection.Width;
      const double skip = p.RankOf[b] == 0 ? -1.0 : rootSection.Width;
      const Int32 key = static_cast<Int32>(p.RankOf[b]);
      arc.assign(secs.size(), 0.0);
      for (std::size_t k = 1; k < secs.size(); ++k)
      {
        arc[k] = arc[k - 1] + glm::distance(secs[k - 1].Center, secs[k].Center);
      }
      auto add = [&](const glm::dvec3& a, double wa, const glm::dvec3& c, double wc, bool root)
      {
        segments.push_back(
          SegmentTree::Segment{ a, c, 0.5 * wa, 0.5 * wc, static_cast<Int32>(b), key, root });
      };
      for (std::size_t k = 0; k + 1 < secs.size(); ++k)
      {
        const CrossSection& x = secs[k];
        const CrossSection& y = secs[k + 1];
        const double fx = reversed ? arc.back() - arc[k] : arc[k];
        const double fy = reversed ? arc.back() - arc[k + 1] : arc[k + 1];
        if ((fx < skip) == (fy < skip))
        {
          add(x.Center, x.Width, y.Center, y.Width, fx < skip);
          continue;
        }
        // Cut where the root part ends.
        const double f = (skip - fx) / (fy - fx);
        const glm::dvec3 m = x.Center + f * (y.Center - x.Center);
        const double wm = x.Width + f * (y.Width - x.Width);
        add(x.Center, x.Width, m, wm, fx < skip);
        add(m, wm, y.Center, y.Width, fy < skip);
      }
      // The tip always counts, even on a piece shorter than its width.
      const CrossSection& tip = reversed ? secs.front() : secs.back();
      if (secs.size() == 1 || arc.back() < skip)
      {
        add(tip.Center, tip.Width, tip.Center, tip.Width, false);
      }
    }
    return segments;
  }

  /// Sets parentOf of the piece of rank r (> 0) to the wider piece that holds it, or -1 for
  /// another tree's trunk.
  void PieceParent(const PieceRanking& p,
    const SegmentTree& tree,
    std::size_t r,
    std::vector<Int32>& parentOf) const
  {
    const auto& branches = this->Tree.Branches;
    const std::size_t b = p.Rank[r];
    const SectionList& secs = branches[b].Sections;
    if (secs.empty())
    {
      return;
    }
    // A child's root joint sits on or near its parent's centre line. Where it lies inside
    // wider pieces (a limb that still runs inside the trunk, a neighbour crossing a
    // crowded crown), the one whose centre line it is nearest relative to that piece's
    // width there holds it: the true parent's centre line passes close by, a crossing
    // piece's anywhere within its width. A wider sibling leaving from about the same
    // point (a whorl) holds this root in its own root part: its parent holds both.
    const glm::dvec3& root = p.RootCenter[b];
    double ratio = 0.0;
    const Int32 inside = tree.NearestRatio(root,
      static_cast<Int32>(r),
      1.0,
      ratio,
      [&](Int32 c)
      {
        return glm::distance(p.RootCenter[static_cast<std::size_t>(c)], root) >=
          0.5 * p.RootWidth[static_cast<std::size_t>(c)];
      });
    if (inside >= 0 && ratio < 1.0)
    {
      parentOf[b] = inside;
      return;
    }
    // Otherwise a probe half a width beyond each end along the piece: a child starts on
    // or inside its parent, so the probe beyond its root lies in the parent, nearer the
    // parent's centre line than any sibling starting beside it. The score is the distance
    // to a wider piece's surface (its centre line less half its width there).
    const CrossSection& first = secs.front();
    const CrossSection& last = secs.back();
    const glm::dvec3 along = last.Center - first.Center;
    const double length = glm::length(along);
    const glm::dvec3 t = length > 0.0 ? along / length : glm::dvec3(0.0);
    const double reach = 0.5 * std::max(first.Width, last.Width);
    const glm::dvec3 probes[2] = { first.Center - reach * t, last.Center + reach * t };
    // The root is the wider end (a piece tapers): when its probe lies inside a wider
    // piece, that piece holds it, even where the tip pokes deeper into another (a twig
    // curling back into the trunk); otherwise the end nearer a wider surface decides.
    const int wider = last.Width > first.Width ? 1 : 0;
    double best = std::numeric_limits<double>::infinity();
    for (const int end : { wider, 1 - wider })
    {
      double score = 0.0;
      const Int32 c = tree.NearestScored(probes[end], static_cast<Int32>(r), score);
      if (c >= 0 && score < best)
      {
        best = score;
        parentOf[b] = c;
      }
      if (end == wider && best < 0.0 && first.Width != last.Width)
      {
        break;
      }
    }
    if (p.Width[b] >= 0.25 * p.Width[p.Rank[0]] && best > 4.0 * p.Width[b])
    {
      parentOf[b] = -1;
    }
  }

  /// Levels (depths), level names and parents from the parents found.
  void PieceDepths(const PieceRanking& p, const std::vector<Int32>& parentOf)
  {
    auto& branches = this->Tree.Branches;
    const std::size_t n = branches.size();
    std::vector<int> depth(n, 0);
    int maxDepth = 0;
    for (std::size_t r = 1; r < n; ++r)
    {
      const std::size_t b = p.Rank[r];
      depth[b] = parentOf[b] < 0 ? 0 : depth[static_cast<std::size_t>(parentOf[b])] + 1;
      maxDepth = std::max(maxDepth, depth[b]);
    }
    std::vector<std::string> names;
    for (int d = 0; d <= maxDepth; ++d)
    {
      names.push_back(static_cast<std::size_t>(d) < this->Options.LevelNames.size()
          ? this->Options.LevelNames[static_cast<std::size_t>(d)]
          : (d == 0 ? std::string("Trunk") : "Level" + std::to_string(d)));
    }
    for (std::size_t b = 0; b < n; ++b)
    {
      branches[b].Level = depth[b];
      branches[b].LevelName = names[static_cast<std::size_t>(depth[b])];
      branches[b].Parent = depth[b] == 0 ? -1 : parentOf[b];
    }
    this->Tree.LevelNames = names;
    this->Tree.LevelsInferred = this->Options.LevelNames.empty();
  }

  bool Levels(std::string& error)
  {
    if (this->PieceMode)
    {
      return this->PieceLevels(error);
    }
    if (!this->Options.LevelNames.empty())
    {
      return this->NamedLevels(error);
    }
    // Infer: thicker levels come first.
    std::vector<std::string> names;
    std::vector<std::vector<Int32>> members;
    std::vector<std::size_t> order;
    if (!this->OrderLevelsByWidth(names, members, order, error) ||
      !this->CheckLevelStarts(names, members, order, error))
    {
      return false;
    }
    auto& branches = this->Tree.Branches;
    const std::size_t nl = names.size();
    std::vector<int> levelOf(nl);
    for (std::size_t i = 0; i < nl; ++i)
    {
      levelOf[order[i]] = static_cast<int>(i);
      this->Tree.LevelNames.push_back(names[order[i]]);
    }
    for (std::size_t l = 0; l < nl; ++l)
    {
      for (const Int32 b : members[l])
      {
        branches[static_cast<std::size_t>(b)].Level = levelOf[l];
      }
    }
    this->Tree.LevelsInferred = true;
    return true;
  }

  /// Levels from the given level names: each branch's prefix must be one of them.
  bool NamedLevels(std::string& error)
  {
    auto& branches = this->Tree.Branches;
    std::unordered_map<std::string, int> index;
    for (std::size_t i = 0; i < this->Options.LevelNames.size(); ++i)
    {
      index.emplace(this->Options.LevelNames[i], static_cast<int>(i));
    }
    std::vector<char> used(this->Options.LevelNames.size(), 0);
    for (std::size_t b = 0; b < branches.size(); ++b)
    {
      auto it = index.find(branches[b].LevelName);
      if (it == index.end())
      {
        error = this->File + ": group '" + *this->Inputs[b].Group + "': level '" +
          branches[b].LevelName + "' is not among the given level names (" +
          JoinNames(this->Options.LevelNames) + ")";
        return false;
      }
      branches[b].Level = it->second;
      used[static_cast<std::size_t>(it->second)] = 1;
    }
    for (std::size_t i = 0; i < used.size(); ++i)
    {
      if (!used[i])
      {
        this->Tree.Warnings.push_back(
          "level '" + this->Options.LevelNames[i] + "' has no branches");
      }
    }
    this->Tree.LevelNames = this->Options.LevelNames;
    this->Tree.LevelsInferred = false;
    return true;
  }

  /// The levels (distinct prefixes: `names`, their branches `members`), widest median
  /// first (`order`); false where two look alike.
  bool OrderLevelsByWidth(std::vector<std::string>& names,
    std::vector<std::vector<Int32>>& members,
    std::vector<std::size_t>& order,
    std::string& error) const
  {
    const auto& branches = this->Tree.Branches;
    std::unordered_map<std::string, int> index;
    for (std::size_t b = 0; b < branches.size(); ++b)
    {
      auto it = index.emplace(branches[b].LevelName, static_cast<int>(names.size()));
      if (it.second)
      {
        names.push_back(branches[b].LevelName);
        members.emplace_back();
      }
      members[static_cast<std::size_t>(it.first->second)].push_back(static_cast<Int32>(b));
    }
    const std::size_t nl = names.size();
    std::vector<double> median(nl);
    for (std::size_t l = 0; l < nl; ++l)
    {
      std::vector<double> widths;
      widths.reserve(members[l].size());
      for (const Int32 b : members[l])
      {
        widths.push_back(MaxWidth(branches[static_cast<std::size_t>(b)]));
      }
      median[l] = Median(std::move(widths));
    }
    order.resize(nl);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(),
      order.end(),
      [&median](std::size_t a, std::size_t b) { return median[a] > median[b]; });
    for (std::size_t i = 0; i + 1 < nl; ++i)
    {
      const double a = median[order[i]], b = median[order[i + 1]];
      if (a - b <= 0.02 * std::max(a, b))
      {
        error = this->File + ": cannot infer the level order (" + names[order[i]] + " and " +
          names[order[i + 1]] + " look alike); give the level names";
        return false;
      }
    }
    return true;
  }

  /// Each level in `order` should start on the centre lines of the level before it rather
  /// than on those of the level after; false where one does not.
  bool CheckLevelStarts(const std::vector<std::string>& names,
    const std::vector<std::vector<Int32>>& members,
    const std::vector<std::size_t>& order,
    std::string& error)
  {
    const auto& branches = this->Tree.Branches;
    // The widest level holds the trunks: one per tree (a plant group, a stand).
    // Each level should start on the centre lines of the level before it
    // rather than on those of the level after.
    const std::size_t nl = names.size();
    std::vector<std::vector<Int32>> byLevel(nl);
    for (std::size_t i = 0; i < nl; ++i)
    {
      byLevel[i] = members[order[i]];
    }
    if (nl >= 3)
    {
      // The deepest level (most of the points) only competes as "the level
      // after": a strided sample of its branches is enough for a median, and
      // skips most of the search-tree build. Leaves() rebuilds it in full.
      std::vector<std::vector<Int32>> sampled = byLevel;
      auto& deepest = sampled.back();
      const std::size_t stride = deepest.size() / 8192 + 1;
      if (stride > 1)
      {
        std::vector<Int32> kept;
        for (std::size_t m = 0; m < deepest.size(); m += stride)
        {
          kept.push_back(deepest[m]);
        }
        deepest.swap(kept);
        this->LinesComplete = false;
      }
      this->BuildLines(sampled);
    }
    const std::vector<CentreLines>& lines = this->Lines;
    for (std::size_t i = 1; i + 1 < nl; ++i)
    {
      std::vector<double> toPrev, toNext;
      // A median needs no more than a sample: cap the queries per level.
      const auto& level = members[order[i]];
      const std::size_t stride = level.size() / 4096 + 1;
      for (std::size_t m = 0; m < level.size(); m += stride)
      {
        const Int32 b = level[m];
        // The root is the end nearer the level before; this level's children
        // start further along, so from the root the level after is farther.
        glm::dvec3 front, back;
        Ends(branches[static_cast<std::size_t>(b)].Sections, front, back);
        const double dFront = lines[i - 1].Distance(front);
        const double dBack = lines[i - 1].Distance(back);
        toPrev.push_back(std::min(dFront, dBack));
        toNext.push_back(lines[i + 1].Distance(dFront <= dBack ? front : back));
      }
      const double mp = Median(std::move(toPrev)), mn = Median(std::move(toNext));
      if (mp > mn)
      {
        error = this->File + ": cannot infer the level order (" + names[order[i]] +
          " branches start nearer to " + names[order[i + 1]] + " than to " + names[order[i - 1]] +
          "); give the level names";
        return false;
      }
    }
    return true;
  }

  /// Centre lines and search trees per level (branch indices before sorting).
  void BuildLines(const std::vector<std::vector<Int32>>& byLevel)
  {
    const std::size_t nl = byLevel.size();
    this->Lines.assign(nl, CentreLines{});
    auto build = [&](std::size_t i)
    {
      for (const Int32 b : byLevel[i])
      {
        this->Lines[i].Add(this->Tree.Branches[static_cast<std::size_t>(b)].Sections, b);
      }
      this->Lines[i].Grid.Build(this->Lines[i].Points);
    };
    if (nl == 0)
    {
      return;
    }
    // the lowest level is most of the work: give it a thread of its own
    RunBoth(
      ResolveThreadCount(0) > 1,
      [&]
      {
        for (std::size_t i = 0; i + 1 < nl; ++i)
        {
          build(i);
        }
      },
      [&] { build(nl - 1); });
  }

  void SortBranches()
  {
    auto& branches = this->Tree.Branches;
    // Sort compact keys, not the branches (fewer cache misses).
    struct Key
    {
      int Level;
      long Number;
      std::size_t Index;
    };
    std::vector<Key> keys(branches.size());
    for (std::size_t i = 0; i < branches.size(); ++i)
    {
      keys[i] = Key{ branches[i].Level, branches[i].Number, i };
    }
    std::stable_sort(keys.begin(),
      keys.end(),
      [](const Key& a, const Key& b)
      { return a.Level != b.Level ? a.Level < b.Level : a.Number < b.Number; });
    std::vector<std::size_t> order(branches.size());
    for (std::size_t i = 0; i < keys.size(); ++i)
    {
      order[i] = keys[i].Index;
    }
    this->NewIndex.resize(branches.size());
    for (std::size_t i = 0; i < order.size(); ++i)
    {
      this->NewIndex[order[i]] = static_cast<Int32>(i);
    }
    // Permute in place, cycle by cycle (no second array of branches):
    // position j receives the branch that was at order[j].
    std::vector<char> placed(branches.size(), 0);
    for (std::size_t i = 0; i < branches.size(); ++i)
    {
      if (placed[i])
      {
        continue;
      }
      XfrogBranch first = std::move(branches[i]);
      std::size_t j = i;
      for (;;)
      {
        placed[j] = 1;
        const std::size_t from = order[j];
        if (from == i)
        {
          branches[j] = std::move(first);
          break;
        }
        branches[j] = std::move(branches[from]);
        j = from;
      }
    }
    for (XfrogBranch& branch : branches)
    {
      if (branch.Parent >= 0)
      {
        branch.Parent = this->NewIndex[static_cast<std::size_t>(branch.Parent)];
      }
    }
  }

  void Leaves()
  {
    const std::size_t nf = this->Mesh.NumFaces();
    auto& tree = this->Tree;
    for (std::size_t f = 0; f < nf; ++f)
    {
      if (this->LeafFace[f])
      {
        tree.LeafFaces.push_back(static_cast<Int32>(f));
      }
    }
    if (tree.LeafFaces.empty())
    {
      return;
    }
    SectionWorker worker(this->Mesh, this->File);
    const Int32 count =
      worker.Components(tree.LeafFaces.data(), tree.LeafFaces.size(), tree.LeafId);
    // Leaf centroid: mean of its distinct vertices.
    std::vector<glm::dvec3> sum(static_cast<std::size_t>(count), glm::dvec3(0.0));
    std::vector<double> num(static_cast<std::size_t>(count), 0.0);
    const Int32 stamp = ++worker.StampValue;
    const auto& fv = this->Mesh.FaceVertices;
    for (std::size_t k = 0; k < tree.LeafFaces.size(); ++k)
    {
      const Int32 f = tree.LeafFaces[k];
      for (std::size_t i = this->FaceBegin(f); i < this->FaceEnd(f); ++i)
      {
        const std::size_t v = worker.Loc(fv[i]);
        if (worker.Stamp[v] != stamp)
        {
          worker.Stamp[v] = stamp;
          sum[static_cast<std::size_t>(tree.LeafId[k])] += this->Point(fv[i]);
          num[static_cast<std::size_t>(tree.LeafId[k])] += 1.0;
        }
      }
    }
    if (this->Lines.empty() || !this->LinesComplete)
    {
      // not built by the level check: group the (sorted) branches by level
      std::vector<std::vector<Int32>> byLevel(tree.LevelNames.size());
      for (std::size_t b = 0; b < tree.Branches.size(); ++b)
      {
        byLevel[static_cast<std::size_t>(tree.Branches[b].Level)].push_back(static_cast<Int32>(b));
      }
      this->BuildLines(byLevel);
      this->LinesSorted = true;
    }
    // A leaf hangs off its branch by its stem edge, which the centroid misses
    // (about half of the generator's leaves would go to a neighbour), so the
    // edge midpoints are probed too. Corners are not: they reach into the
    // neighbours' space as often as the stem.
    std::vector<Int32> branchOf(static_cast<std::size_t>(count), -1);
    std::vector<std::size_t> leafStart(static_cast<std::size_t>(count) + 1, 0);
    for (const Int32 l : tree.LeafId)
    {
      ++leafStart[static_cast<std::size_t>(l) + 1];
    }
    std::partial_sum(leafStart.begin(), leafStart.end(), leafStart.begin());
    std::vector<Int32> leafFaces(tree.LeafFaces.size());
    {
      std::vector<std::size_t> fill(leafStart.begin(), leafStart.end() - 1);
      for (std::size_t k = 0; k < tree.LeafFaces.size(); ++k)
      {
        leafFaces[fill[static_cast<std::size_t>(tree.LeafId[k])]++] = tree.LeafFaces[k];
      }
    }
    auto probeLeaves = [&](std::size_t begin, std::size_t end)
    {
      for (std::size_t l = begin; l < end; ++l)
      {
        double best = std::numeric_limits<double>::infinity(), d = 0.0;
        auto probe = [&](const glm::dvec3& p)
        {
          for (const CentreLines& lines : this->Lines)
          {
            const Int32 i = lines.Grid.Nearest(p, d, best);
            if (i >= 0 && d < best)
            {
              best = d;
              const Int32 b = lines.Owner[static_cast<std::size_t>(i)];
              branchOf[l] = this->LinesSorted ? b : this->NewIndex[static_cast<std::size_t>(b)];
            }
          }
        };
        for (std::size_t k = leafStart[l]; k < leafStart[l + 1]; ++k)
        {
          const Int32 f = leafFaces[k];
          const std::size_t b = this->FaceBegin(f), e = this->FaceEnd(f);
          for (std::size_t i = b; i < e; ++i)
          {
            probe(0.5 * (this->Point(fv[i]) + this->Point(fv[i + 1 < e ? i + 1 : b])));
          }
        }
        probe(sum[l] / std::max(1.0, num[l]));
      }
    };
    // Queries are independent: split them over the cores.
    const std::size_t nt = std::max<std::size_t>(
      1, std::min<std::size_t>(ResolveThreadCount(0), branchOf.size() / 4096));
    ParallelChunks(
      branchOf.size(), nt, [&](std::size_t b, std::size_t e, std::size_t) { probeLeaves(b, e); });
    tree.LeafBranch.resize(tree.LeafFaces.size());
    for (std::size_t k = 0; k < tree.LeafFaces.size(); ++k)
    {
      tree.LeafBranch[k] = branchOf[static_cast<std::size_t>(tree.LeafId[k])];
    }
  }

  const ObjMesh& Mesh;
  const std::string& File;
  const XfrogTreeOptions& Options;
  XfrogTree& Tree;

  std::vector<BranchInput> Inputs;
  std::vector<CentreLines> Lines; // per level, once built
  bool LinesSorted = false;       // Lines' owners are sorted branch indices
  bool LinesComplete = true;      // false when the level check sampled the deepest level
  std::vector<Int32> NewIndex;    // branch index before sorting -> after
  std::vector<Int32> BranchFaces;
  std::vector<char> LeafFace;
  bool PieceMode = false;      // branches are connected pieces (see Pieces)
  std::vector<char> PieceLeaf; // per input in piece mode: a leaf, not a branch

  std::vector<SectionWorker> Workers; // per thread, from Sections()
  std::vector<Int32> BranchWorker;    // branch index before sorting -> its worker
  // Per branch before sorting: its sections in its worker's Secs.
  std::vector<std::size_t> SectionFirst, SectionCount;
};

} // namespace

bool SplitBranchName(const std::string& name, std::string& prefix, long& number)
{
  std::size_t i = name.size();
  while (i > 0 && std::isdigit(static_cast<unsigned char>(name[i - 1])))
  {
    --i;
  }
  const std::size_t digits = name.size() - i;
  if (digits == 0 || digits > 18)
  {
    return false;
  }
  std::size_t end = i;
  if (end > 0 && name[end - 1] == '_')
  {
    --end; // "twig_003": the separator is not part of the level name
  }
  if (end == 0)
  {
    return false;
  }
  long value = 0;
  for (std::size_t k = i; k < name.size(); ++k)
  {
    value = value * 10 + (name[k] - '0');
  }
  prefix = name.substr(0, end);
  number = value;
  return true;
}

double RingWidth(const std::vector<glm::dvec3>& ring, const glm::dvec3& center)
{
  const std::size_t n = ring.size();
  if (n == 0)
  {
    return 0.0;
  }
  if (n == 4)
  {
    // Mean side of the square, whatever order the corners come in.
    const std::array<int, 4> o = OrderQuad(ring.data());
    double perimeter = 0.0;
    for (int i = 0; i < 4; ++i)
    {
      perimeter += glm::distance(ring[static_cast<std::size_t>(o[static_cast<std::size_t>(i)])],
        ring[static_cast<std::size_t>(o[static_cast<std::size_t>((i + 1) % 4)])]);
    }
    return 0.25 * perimeter;
  }
  double r = 0.0;
  for (const glm::dvec3& p : ring)
  {
    r += glm::distance(p, center);
  }
  return 2.0 * r / static_cast<double>(n);
}

bool BuildXfrogTree(const ObjMesh& mesh,
  const std::string& fileName,
  const XfrogTreeOptions& options,
  XfrogTree& tree,
  std::string& error)
{
  tree = XfrogTree{};
  error.clear();
  Builder builder(mesh, fileName, options, tree);
  if (!builder.Run(error))
  {
    tree = XfrogTree{};
    return false;
  }
  return true;
}

std::vector<SkeletonBranchInput> SkeletonInputs(const XfrogTree& tree)
{
  std::vector<SkeletonBranchInput> inputs(tree.Branches.size());
  for (std::size_t b = 0; b < tree.Branches.size(); ++b)
  {
    const XfrogBranch& x = tree.Branches[b];
    SkeletonBranchInput& in = inputs[b];
    in.Name = x.Name;
    in.Level = x.Level;
    in.Parent = x.Parent;
    in.Joints.reserve(x.Sections.size());
    in.Widths.reserve(x.Sections.size());
    for (const CrossSection& c : x.Sections)
    {
      in.Joints.push_back(c.Center);
      in.Widths.push_back(c.Width);
    }
    if (!x.Sections.empty())
    {
      in.Normal = x.Sections.front().Normal;
    }
  }
  return inputs;
}

} // namespace treeremodel
