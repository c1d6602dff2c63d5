// SPDX-License-Identifier: BSD-3-Clause
#include "Skeleton.h"
#include "ParallelFor.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace treeremodel
{
namespace
{
using glm::dvec3;

constexpr double Inf = std::numeric_limits<double>::infinity();

// One input branch while it is being processed (original, deduplicated joints).
struct Work
{
  std::vector<dvec3> J;
  std::vector<double> W;
  std::vector<int> Src; // input joint index per joint
  std::vector<double> Arc;
  int Level = 0;
  bool Reversed = false;
  int Parent = -1;    // work index
  int AttachBone = 0; // local bone on the parent's original skeleton
  double T = 0.0;
  dvec3 AttachPoint{ 0.0 };
  double AttachArc = 0.0;
  double RootWidth = 0.0;
  double RootDistance = 0.0;
  bool Orphan = false;
  bool Dropped = false;

  int NumBones() const { return std::max<int>(1, static_cast<int>(J.size()) - 1); }
  void Reverse()
  {
    std::reverse(J.begin(), J.end());
    std::reverse(W.begin(), W.end());
    std::reverse(Src.begin(), Src.end());
    this->Reversed = !this->Reversed;
  }
  void ComputeArc()
  {
    this->Arc.assign(J.size(), 0.0);
    for (std::size_t i = 1; i < J.size(); ++i)
    {
      this->Arc[i] = this->Arc[i - 1] + glm::distance(J[i - 1], J[i]);
    }
  }
  // Width and arc length at parameter t of local bone b (a one-joint branch is a point).
  double WidthAt(int b, double t) const
  {
    const std::size_t i1 = std::min<std::size_t>(b + 1, W.size() - 1);
    return W[b] * (1.0 - t) + W[i1] * t;
  }
  double ArcAt(int b, double t) const
  {
    const std::size_t i1 = std::min<std::size_t>(b + 1, Arc.size() - 1);
    return Arc[b] * (1.0 - t) + Arc[i1] * t;
  }
};

struct Segment
{
  dvec3 A, B;
  int Work;
  int Bone;
};

struct Hit
{
  double Dist2 = Inf;
  int Work = -1;
  int Bone = -1;
  double T = 0.0;
  dvec3 Point{ 0.0 };

  // Exact ties go to the lower work (input) index, then bone, so results do not depend on
  // the traversal order.
  bool Better(const Hit& o) const
  {
    if (this->Dist2 != o.Dist2)
    {
      return this->Dist2 < o.Dist2;
    }
    return this->Work != o.Work ? this->Work < o.Work : this->Bone < o.Bone;
  }
};

void ClosestOnSegment(const dvec3& p, const dvec3& a, const dvec3& b, double& t, dvec3& q)
{
  const dvec3 d = b - a;
  const double l2 = glm::dot(d, d);
  t = l2 > 0.0 ? std::clamp(glm::dot(p - a, d) / l2, 0.0, 1.0) : 0.0;
  q = a + t * d;
}

// AABB tree over the bone segments of one level: median split on the longest axis of the
// centroid bounds, flat node array (left child follows its parent), branch-and-bound queries.
class SegmentBvh
{
public:
  void Build(std::vector<Segment> segments)
  {
    this->Segs = std::move(segments);
    this->Nodes.clear();
    if (this->Segs.empty())
    {
      return;
    }
    this->Nodes.reserve(2 * this->Segs.size() / LeafSize + 2);
    this->BuildRange(0, static_cast<int>(this->Segs.size()));
  }

  bool Empty() const { return this->Segs.empty(); }

  Hit Closest(const dvec3& p) const
  {
    Hit best;
    if (this->Nodes.empty())
    {
      return best;
    }
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0)
    {
      const Node& node = this->Nodes[stack[--top]];
      if (BoxDist2(node, p) > best.Dist2)
      {
        continue;
      }
      if (node.Count > 0)
      {
        for (int i = node.First; i < node.First + node.Count; ++i)
        {
          const Segment& s = this->Segs[i];
          Hit h;
          ClosestOnSegment(p, s.A, s.B, h.T, h.Point);
          const dvec3 d = h.Point - p;
          h.Dist2 = glm::dot(d, d);
          h.Work = s.Work;
          h.Bone = s.Bone;
          if (h.Better(best))
          {
            best = h;
          }
        }
        continue;
      }
      // Visit the nearer child first (pushed last) so the bound tightens early.
      const int left = static_cast<int>(&node - this->Nodes.data()) + 1;
      const int right = node.Right;
      const double dl = BoxDist2(this->Nodes[left], p);
      const double dr = BoxDist2(this->Nodes[right], p);
      if (dl <= dr)
      {
        stack[top++] = right;
        stack[top++] = left;
      }
      else
      {
        stack[top++] = left;
        stack[top++] = right;
      }
    }
    return best;
  }

private:
  static constexpr int LeafSize = 4;
  struct Node
  {
    dvec3 Min, Max;
    int First = 0, Count = 0; // leaf range when Count > 0
    int Right = -1;
  };

  static double BoxDist2(const Node& n, const dvec3& p)
  {
    const dvec3 d = glm::max(glm::max(n.Min - p, p - n.Max), dvec3(0.0));
    return glm::dot(d, d);
  }

  int BuildRange(int begin, int end)
  {
    const int index = static_cast<int>(this->Nodes.size());
    this->Nodes.emplace_back();
    dvec3 lo(Inf), hi(-Inf), clo(Inf), chi(-Inf);
    for (int i = begin; i < end; ++i)
    {
      const Segment& s = this->Segs[i];
      lo = glm::min(lo, glm::min(s.A, s.B));
      hi = glm::max(hi, glm::max(s.A, s.B));
      const dvec3 c = 0.5 * (s.A + s.B);
      clo = glm::min(clo, c);
      chi = glm::max(chi, c);
    }
    this->Nodes[index].Min = lo;
    this->Nodes[index].Max = hi;
    if (end - begin <= LeafSize)
    {
      this->Nodes[index].First = begin;
      this->Nodes[index].Count = end - begin;
      return index;
    }
    const dvec3 ext = chi - clo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const int mid = begin + (end - begin) / 2;
    std::nth_element(this->Segs.begin() + begin,
      this->Segs.begin() + mid,
      this->Segs.begin() + end,
      [axis](const Segment& a, const Segment& b)
      { return a.A[axis] + a.B[axis] < b.A[axis] + b.B[axis]; });
    this->BuildRange(begin, mid);
    const int right = this->BuildRange(mid, end);
    this->Nodes[index].Right = right;
    return index;
  }

  std::vector<Segment> Segs;
  std::vector<Node> Nodes;
};

/// Runs fn(begin, end) over [0, n) in chunks; threads only pay off for large levels, small
/// ones run inline.
template<typename F>
void ParallelFor(std::size_t n, int threads, F&& fn)
{
  ParallelChunks(
    n, PartCount(n, threads, 1024), [&fn](std::size_t b, std::size_t e, std::size_t) { fn(b, e); });
}

std::string Label(const std::vector<SkeletonBranchInput>& in, std::size_t i)
{
  return "'" + in[i].Name + "' (input #" + std::to_string(i) + ")";
}

std::string NameList(const std::vector<SkeletonBranchInput>& in, const std::vector<int>& ids)
{
  // Long lists are cut so that a broken file does not produce a megabyte of error text.
  std::string s;
  const std::size_t shown = std::min<std::size_t>(ids.size(), 10);
  for (std::size_t k = 0; k < shown; ++k)
  {
    s += (k ? ", " : "") + Label(in, ids[k]);
  }
  if (ids.size() > shown)
  {
    s += " and " + std::to_string(ids.size() - shown) + " more";
  }
  return s;
}

bool Validate(const std::vector<SkeletonBranchInput>& in,
  bool severalTrees,
  int& numLevels,
  std::string& error)
{
  if (in.empty())
  {
    error = "no branches";
    return false;
  }
  std::vector<int> empty;
  int maxLevel = 0;
  for (std::size_t i = 0; i < in.size(); ++i)
  {
    const SkeletonBranchInput& b = in[i];
    if (b.Level < 0)
    {
      error = "branch " + Label(in, i) + " has negative level " + std::to_string(b.Level);
      return false;
    }
    maxLevel = std::max(maxLevel, b.Level);
    if (b.Joints.empty())
    {
      empty.push_back(static_cast<int>(i));
      continue;
    }
    if (b.Widths.size() != b.Joints.size())
    {
      error = "branch " + Label(in, i) + " has " + std::to_string(b.Joints.size()) +
        " joints but " + std::to_string(b.Widths.size()) + " widths";
      return false;
    }
    for (std::size_t j = 0; j < b.Joints.size(); ++j)
    {
      const dvec3& p = b.Joints[j];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      {
        error =
          "branch " + Label(in, i) + " has a non-finite coordinate at joint " + std::to_string(j);
        return false;
      }
      if (!std::isfinite(b.Widths[j]) || b.Widths[j] < 0.0)
      {
        error = "branch " + Label(in, i) + " has an invalid width at joint " + std::to_string(j) +
          " (must be finite and >= 0)";
        return false;
      }
    }
  }
  if (!empty.empty())
  {
    error = std::string(empty.size() == 1 ? "branch" : "branches") +
      " without joints: " + NameList(in, empty);
    return false;
  }
  // A level above the branch count implies a gap; checking first avoids a huge allocation.
  std::vector<int> firstOfLevel(std::min<std::size_t>(maxLevel, in.size()) + 1, -1);
  std::vector<int> trunks;
  for (std::size_t i = 0; i < in.size(); ++i)
  {
    if (in[i].Level == 0)
    {
      trunks.push_back(static_cast<int>(i));
    }
    if (in[i].Level < static_cast<int>(firstOfLevel.size()) && firstOfLevel[in[i].Level] < 0)
    {
      firstOfLevel[in[i].Level] = static_cast<int>(i);
    }
  }
  if (trunks.empty())
  {
    error = "no trunk: no branch has level 0";
    return false;
  }
  if (trunks.size() > 1 && !severalTrees)
  {
    error = "exactly one level-0 branch (the trunk) expected, found " +
      std::to_string(trunks.size()) + ": " + NameList(in, trunks);
    return false;
  }
  for (std::size_t l = 1; static_cast<int>(l) <= maxLevel; ++l)
  {
    if (l >= firstOfLevel.size() || firstOfLevel[l] < 0)
    {
      // Name the first branch above the gap.
      std::size_t offender = 0;
      for (std::size_t i = 0; i < in.size(); ++i)
      {
        if (in[i].Level > static_cast<int>(l))
        {
          offender = i;
          break;
        }
      }
      error = "levels must run 0.." + std::to_string(maxLevel) +
        " without gaps: no branch has level " + std::to_string(l) + ", but branch " +
        Label(in, offender) + " has level " + std::to_string(in[offender].Level);
      return false;
    }
  }
  numLevels = maxLevel + 1;
  return true;
}

/// The order of a branch's joints along the branch, whatever order the file listed them in
/// (Xfrog's face order must not decide the tree): the file order when it already is a
/// shortest path through them (its length equals the minimum spanning tree's), otherwise
/// the longest path of that tree, with any joint off it placed beside its nearest joint on
/// the path, before or after it along the path. O(n^2) for n joints, only when n >= 3.
std::vector<int> ChainOrder(const std::vector<dvec3>& joints, bool& reordered)
{
  const int n = static_cast<int>(joints.size());
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  reordered = false;
  if (n < 3)
  {
    return order;
  }
  // Prim's minimum spanning tree.
  std::vector<double> best(static_cast<std::size_t>(n), Inf);
  std::vector<int> link(static_cast<std::size_t>(n), -1);
  std::vector<char> done(static_cast<std::size_t>(n), 0);
  best[0] = 0.0;
  double weight = 0.0;
  for (int k = 0; k < n; ++k)
  {
    int u = -1;
    for (int v = 0; v < n; ++v)
    {
      u = !done[v] && (u < 0 || best[v] < best[u]) ? v : u;
    }
    done[u] = 1;
    weight += best[u];
    for (int v = 0; v < n; ++v)
    {
      const double d = glm::distance(joints[u], joints[v]);
      if (!done[v] && d < best[v])
      {
        best[v] = d;
        link[v] = u;
      }
    }
  }
  double fileLength = 0.0;
  for (int j = 1; j < n; ++j)
  {
    fileLength += glm::distance(joints[j - 1], joints[j]);
  }
  if (fileLength <= weight * (1.0 + 1e-9))
  {
    return order;
  }
  // The tree's longest path: the farthest joint from any joint, then the farthest from it.
  std::vector<std::vector<int>> adjacent(static_cast<std::size_t>(n));
  for (int v = 1; v < n; ++v)
  {
    adjacent[v].push_back(link[v]);
    adjacent[link[v]].push_back(v);
  }
  auto farthest = [&](int from, std::vector<int>& parent)
  {
    std::vector<double> dist(static_cast<std::size_t>(n), -1.0);
    parent.assign(static_cast<std::size_t>(n), -1);
    std::vector<int> stack{ from };
    dist[from] = 0.0;
    int far = from;
    while (!stack.empty())
    {
      const int u = stack.back();
      stack.pop_back();
      far = dist[u] > dist[far] ? u : far;
      for (int v : adjacent[u])
      {
        if (dist[v] < 0.0)
        {
          dist[v] = dist[u] + glm::distance(joints[u], joints[v]);
          parent[v] = u;
          stack.push_back(v);
        }
      }
    }
    return far;
  };
  std::vector<int> parent;
  const int a = farthest(0, parent);
  const int b = farthest(a, parent);
  std::vector<int> path;
  for (int v = b; v >= 0; v = parent[v])
  {
    path.push_back(v);
  }
  // Joints off the path: beside the path joint their tree branch leaves from.
  std::vector<double> key(static_cast<std::size_t>(n), -1.0);
  for (std::size_t i = 0; i < path.size(); ++i)
  {
    key[path[i]] = static_cast<double>(i);
  }
  for (int v = 0; v < n; ++v)
  {
    if (key[v] >= 0.0)
    {
      continue;
    }
    int anchor = v;
    while (key[anchor] < 0.0)
    {
      anchor = parent[anchor]; // parent leads towards a, the path's far end, through the path
    }
    const std::size_t i = static_cast<std::size_t>(key[anchor]);
    const dvec3 along =
      joints[path[std::min(i + 1, path.size() - 1)]] - joints[path[i > 0 ? i - 1 : 0]];
    const double side = glm::dot(joints[v] - joints[anchor], along);
    key[v] = key[anchor] +
      (side >= 0.0 ? 0.25 : -0.25) * (1.0 - 1.0 / (2.0 + glm::distance(joints[v], joints[anchor])));
  }
  std::stable_sort(order.begin(), order.end(), [&key](int x, int y) { return key[x] < key[y]; });
  reordered = true;
  return order;
}

std::string Num(double v)
{
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

/// BuildSkeleton's passes over one input, in order: Prepare (joints in order, coincident ones
/// merged), OrientTrunks, AttachLevel for each level (parents, orphans), OrderBranches (the
/// depth-first output order, tree after tree), EmitBranches (simplification), EmitBones.
class SkeletonBuilder
{
public:
  SkeletonBuilder(const std::vector<SkeletonBranchInput>& input,
    const SkeletonOptions& options,
    int numLevels,
    Skeleton& out)
    : Input(input)
    , Options(options)
    , NumLevels(numLevels)
    , Out(out)
    , Threads(static_cast<int>(ResolveThreadCount(options.NumThreads)))
    , Bvhs(static_cast<std::size_t>(numLevels))
  {
  }

  /// The work copies: joints in order along each branch, coincident ones merged.
  void Prepare()
  {
    // Tolerances scale with the tree so that units do not matter.
    dvec3 lo(Inf), hi(-Inf);
    for (const SkeletonBranchInput& b : Input)
    {
      for (const dvec3& p : b.Joints)
      {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
    }
    const double extent = glm::distance(lo, hi);
    Tol = std::max(0.0, Options.CoincidenceTolerance) * extent;
    OrphanEps = 1e-6 * extent;

    // Deduplicate consecutive coincident joints.
    Works.assign(Input.size(), Work());
    std::vector<int> deduped;
    std::size_t removedJoints = 0;
    ByLevel.assign(static_cast<std::size_t>(NumLevels), {});
    std::vector<int> reorderedBranches;
    for (std::size_t i = 0; i < Works.size(); ++i)
    {
      const SkeletonBranchInput& b = Input[i];
      Work& w = Works[i];
      w.Level = b.Level;
      ByLevel[b.Level].push_back(static_cast<int>(i));
      w.J.reserve(b.Joints.size());
      w.W.reserve(b.Joints.size());
      w.Src.reserve(b.Joints.size());
      bool reordered = false;
      const std::vector<int> chain = ChainOrder(b.Joints, reordered);
      if (reordered)
      {
        reorderedBranches.push_back(static_cast<int>(i));
      }
      for (const int jj : chain)
      {
        const auto j = static_cast<std::size_t>(jj);
        if (!w.J.empty() && glm::distance(w.J.back(), b.Joints[j]) <= Tol)
        {
          w.W.back() = std::max(w.W.back(), b.Widths[j]);
          ++removedJoints;
          if (deduped.empty() || deduped.back() != static_cast<int>(i))
          {
            deduped.push_back(static_cast<int>(i));
          }
          continue;
        }
        w.J.push_back(b.Joints[j]);
        w.W.push_back(b.Widths[j]);
        w.Src.push_back(static_cast<int>(j));
      }
    }
    if (!reorderedBranches.empty())
    {
      Out.Warnings.push_back("the cross-sections of " + std::to_string(reorderedBranches.size()) +
        " branch(es) were not listed along the branch and were put in order: " +
        NameList(Input, reorderedBranches));
    }
    if (removedJoints > 0)
    {
      Out.Warnings.push_back("removed " + std::to_string(removedJoints) +
        " coincident joint(s) from " + std::to_string(deduped.size()) +
        " branch(es): " + NameList(Input, deduped));
    }
  }

  void OrientTrunks()
  {
    // Each trunk starts a tree; its root is its wider end.
    Trunks = ByLevel[0];
    IsTrunk.assign(Works.size(), 0);
    for (const int trunk : Trunks)
    {
      IsTrunk[trunk] = 1;
      Work& t = Works[trunk];
      if (t.W.back() > t.W.front())
      {
        t.Reverse();
      }
      t.ComputeArc();
      t.RootWidth = t.W.front();
    }
  }

  /// Orients level `level`'s branches and attaches them to level `level` - 1 (orphans to a
  /// lower level, or dropped). False, with `error`, when most of the level is orphaned.
  bool AttachLevel(int level, std::string& error)
  {
    BuildBvh(level - 1);
    const SegmentBvh& bvh = Bvhs[level - 1];
    const std::vector<int>& ids = ByLevel[level];
    std::vector<Hit> hits(ids.size());
    ParallelFor(ids.size(),
      Threads,
      [&](std::size_t b, std::size_t e)
      {
        for (std::size_t k = b; k < e; ++k)
        {
          Work& w = Works[ids[k]];
          auto attach = [&](auto&& query)
          {
            hits[k] = Orient(w, query);
            Attach(w, hits[k]);
            const double limit =
              Options.OrphanDistanceFactor * std::max({ w.RootWidth, w.W.front(), OrphanEps });
            w.Orphan = w.RootDistance > limit;
          };
          const int named = NamedParent(ids[k], level);
          if (named >= 0)
          {
            attach([&](const dvec3& p) { return ClosestOnWork(named, p); });
            if (!w.Orphan)
            {
              continue;
            }
          }
          attach([&bvh](const dvec3& p) { return bvh.Closest(p); });
        }
      });
    std::size_t orphans = 0;
    for (int wi : ids)
    {
      orphans += Works[wi].Orphan ? 1 : 0;
    }
    if (2 * orphans > ids.size())
    {
      // Name one offender, so the message points at something in the file.
      std::size_t first = 0;
      while (!Works[ids[first]].Orphan)
      {
        ++first;
      }
      error = "level " + std::to_string(level) + " branches do not grow from level " +
        std::to_string(level - 1) + ": are the levels in the wrong order? (" +
        std::to_string(orphans) + " of " + std::to_string(ids.size()) + " level " +
        std::to_string(level) + " branches are farther than " + Num(Options.OrphanDistanceFactor) +
        " widths from level " + std::to_string(level - 1) + ", the first branch " +
        Label(Input, ids[first]) + ")";
      Out = Skeleton();
      return false;
    }
    for (std::size_t k = 0; k < ids.size(); ++k)
    {
      Work& w = Works[ids[k]];
      if (w.Orphan)
      {
        std::string msg = "branch " + Label(Input, ids[k]) + " (level " + std::to_string(level) +
          ") is an orphan: its root is " + Num(w.RootDistance) + " from the closest level " +
          std::to_string(level - 1) + " branch " + Label(Input, w.Parent);
        if (Options.Orphans == OrphanPolicy::Drop)
        {
          w.Dropped = true;
          Out.Warnings.push_back(msg + "; dropped with its descendants");
          continue;
        }
        // Closest point over all lower levels; equal distances keep the higher level.
        auto queryAll = [&](const dvec3& p)
        {
          Hit best;
          for (int l = level - 1; l >= 0; --l)
          {
            const Hit h = Bvhs[l].Closest(p);
            if (h.Dist2 < best.Dist2)
            {
              best = h;
            }
          }
          return best;
        };
        const Hit h = Orient(w, queryAll);
        Attach(w, h);
        Out.Warnings.push_back(msg + "; attached to " + Label(Input, h.Work) + " (level " +
          std::to_string(Works[h.Work].Level) + ") at distance " + Num(w.RootDistance));
      }
      else if (Works[w.Parent].Dropped)
      {
        w.Dropped = true;
        Out.Warnings.push_back("branch " + Label(Input, ids[k]) + " dropped because its parent " +
          Label(Input, w.Parent) + " was dropped");
      }
    }
    for (int wi : ids)
    {
      Works[wi].ComputeArc();
    }
    return true;
  }

  /// Children in attach order, then the depth-first output order from each trunk in turn.
  void OrderBranches()
  {
    // Children along the parent's original skeleton.
    Children.assign(Works.size(), {});
    for (std::size_t i = 0; i < Works.size(); ++i)
    {
      if (Works[i].Dropped)
      {
        Out.DroppedInputs.push_back(static_cast<int>(i));
      }
      else if (!IsTrunk[i])
      {
        Children[Works[i].Parent].push_back(static_cast<int>(i));
      }
    }
    for (std::vector<int>& c : Children)
    {
      std::sort(c.begin(),
        c.end(),
        [this](int a, int b)
        {
          return Works[a].AttachArc != Works[b].AttachArc ? Works[a].AttachArc < Works[b].AttachArc
                                                          : a < b;
        });
    }

    // Depth-first output order, children in attach order, one tree after another (so each
    // tree's branches and bones are one contiguous range).
    OutIndex.assign(Works.size(), -1);
    Order.reserve(Works.size());
    TreeOf.reserve(Works.size());
    for (std::size_t tree = 0; tree < Trunks.size(); ++tree)
    {
      std::vector<int> stack{ Trunks[tree] };
      while (!stack.empty())
      {
        const int wi = stack.back();
        stack.pop_back();
        OutIndex[wi] = static_cast<int>(Order.size());
        Order.push_back(wi);
        TreeOf.push_back(static_cast<int>(tree));
        stack.insert(stack.end(), Children[wi].rbegin(), Children[wi].rend());
      }
    }
  }

  /// The output branches: with Simplify, a branch with children becomes its root joint and
  /// their attach points (paper 3.1).
  void EmitBranches()
  {
    Out.NumLevels = NumLevels;
    Out.NumTrees = static_cast<int>(Trunks.size());
    Out.Branches.resize(Order.size());
    AttachJoint.assign(Works.size(), -1);
    std::size_t totalBones = 0;
    for (std::size_t o = 0; o < Order.size(); ++o)
    {
      const int wi = Order[o];
      Work& w = Works[wi];
      SkeletonBranch& sb = Out.Branches[o];
      const SkeletonBranchInput& in = Input[wi];
      sb.Name = in.Name;
      sb.Level = w.Level;
      sb.InputIndex = wi;
      sb.Normal = in.Normal;
      sb.Reversed = w.Reversed;
      sb.Orphan = w.Orphan;
      sb.RootDistance = w.RootDistance;
      sb.RootWidth = w.RootWidth;
      sb.Tree = TreeOf[o];
      sb.AttachPoint = IsTrunk[wi] ? w.J.front() : w.AttachPoint;
      sb.Parent = IsTrunk[wi] ? -1 : OutIndex[w.Parent];
      for (int c : Children[wi])
      {
        sb.Children.push_back(OutIndex[c]);
      }
      if (Options.Simplify && !Children[wi].empty())
      {
        // Root joint, then the children's attach points; coincident ones share a joint.
        sb.Joints = { w.J.front() };
        sb.Widths = { w.W.front() };
        sb.JointInput = { w.Src.front() };
        for (int c : Children[wi])
        {
          Work& cw = Works[c];
          const double merge = std::max(Tol, Options.AttachMergeFactor * cw.RootWidth);
          if (glm::distance(sb.Joints.back(), cw.AttachPoint) <= merge)
          {
            // Whorl: the child moves onto the shared joint, so that AttachPoint stays on its
            // attach bone.
            cw.AttachPoint = sb.Joints.back();
            cw.RootWidth = sb.Widths.back();
            cw.RootDistance = glm::distance(cw.J.front(), cw.AttachPoint);
          }
          else
          {
            sb.Joints.push_back(cw.AttachPoint);
            sb.Widths.push_back(cw.RootWidth);
            // Attach points at an original joint keep track of it.
            const int src = cw.T <= 0.0
              ? w.Src[cw.AttachBone]
              : (cw.T >= 1.0 ? w.Src[std::min<std::size_t>(cw.AttachBone + 1, w.Src.size() - 1)]
                             : -1);
            sb.JointInput.push_back(src);
          }
          AttachJoint[c] = static_cast<int>(sb.Joints.size()) - 1;
        }
      }
      else
      {
        // The hierarchy is complete, so the work copy is no longer needed.
        sb.Joints = std::move(w.J);
        sb.Widths = std::move(w.W);
        sb.JointInput = std::move(w.Src);
      }
      totalBones += std::max<std::size_t>(1, sb.Joints.size() - 1);
    }
    TotalBones = totalBones;
  }

  void EmitBones()
  {
    Out.Bones.reserve(TotalBones);
    for (std::size_t o = 0; o < Order.size(); ++o)
    {
      const int wi = Order[o];
      const Work& w = Works[wi];
      SkeletonBranch& sb = Out.Branches[o];
      if (sb.Parent >= 0)
      {
        const SkeletonBranch& parent = Out.Branches[sb.Parent];
        if (AttachJoint[wi] >= 0)
        {
          sb.AttachBone = parent.FirstBone + std::max(0, AttachJoint[wi] - 1);
          sb.AttachParameter = AttachJoint[wi] > 0 ? 1.0 : 0.0;
        }
        else
        {
          sb.AttachBone = parent.FirstBone + w.AttachBone;
          sb.AttachParameter = w.T;
        }
      }
      AppendBranchBones(Out, static_cast<int>(o));
    }
  }

private:
  void BuildBvh(int level)
  {
    std::vector<Segment> segs;
    for (int wi : ByLevel[level])
    {
      const Work& w = Works[wi];
      if (w.J.size() == 1)
      {
        segs.push_back({ w.J[0], w.J[0], wi, 0 });
      }
      for (std::size_t k = 0; k + 1 < w.J.size(); ++k)
      {
        segs.push_back({ w.J[k], w.J[k + 1], wi, static_cast<int>(k) });
      }
    }
    Bvhs[level].Build(std::move(segs));
  }

  /// The parent the input names for branch `wi` of `level`, or -1 where it names none or one
  /// not of the level above.
  int NamedParent(int wi, int level) const
  {
    const int parent = Input[static_cast<std::size_t>(wi)].Parent;
    return parent >= 0 && static_cast<std::size_t>(parent) < Input.size() && parent != wi &&
        Works[static_cast<std::size_t>(parent)].Level == level - 1
      ? parent
      : -1;
  }

  /// The closest point to p on the bones of one branch (its segments as BuildBvh makes them).
  Hit ClosestOnWork(int wi, const dvec3& p) const
  {
    const Work& w = Works[static_cast<std::size_t>(wi)];
    Hit best;
    const std::size_t segments = w.J.size() == 1 ? 1 : w.J.size() - 1;
    for (std::size_t k = 0; k < segments; ++k)
    {
      Hit h;
      ClosestOnSegment(p, w.J[k], w.J[std::min(k + 1, w.J.size() - 1)], h.T, h.Point);
      const dvec3 d = h.Point - p;
      h.Dist2 = glm::dot(d, d);
      h.Work = wi;
      h.Bone = static_cast<int>(k);
      if (h.Better(best))
      {
        best = h;
      }
    }
    return best;
  }

  /// Flips w so its root is the end nearer to `query`'s geometry; returns the root's hit.
  template<typename Query>
  Hit Orient(Work& w, Query&& query) const
  {
    const Hit front = query(w.J.front());
    if (w.J.size() == 1)
    {
      return front;
    }
    const Hit back = query(w.J.back());
    const double df = std::sqrt(front.Dist2), db = std::sqrt(back.Dist2);
    bool flip = db < df - Tol;
    if (std::abs(db - df) <= Tol)
    {
      flip = w.W.back() > w.W.front();
    }
    if (flip)
    {
      w.Reverse();
      return back;
    }
    return front;
  }

  void Attach(Work& w, const Hit& h) const
  {
    const Work& p = Works[h.Work];
    w.Parent = h.Work;
    w.AttachBone = h.Bone;
    w.T = h.T;
    w.AttachPoint = h.Point;
    w.AttachArc = p.ArcAt(h.Bone, h.T);
    w.RootWidth = p.WidthAt(h.Bone, h.T);
    w.RootDistance = std::sqrt(h.Dist2);
  }

  const std::vector<SkeletonBranchInput>& Input;
  const SkeletonOptions& Options;
  const int NumLevels;
  Skeleton& Out;
  const int Threads;
  double Tol = 0.0, OrphanEps = 0.0;
  std::vector<Work> Works;
  std::vector<std::vector<int>> ByLevel; ///< work indices per level
  std::vector<int> Trunks;               ///< level 0, one per tree
  std::vector<char> IsTrunk;
  std::vector<SegmentBvh> Bvhs; ///< per level, built as the next level attaches
  std::vector<std::vector<int>> Children;
  std::vector<int> Order, OutIndex, TreeOf; ///< output order: work index, its inverse, tree
  std::vector<int> AttachJoint;             ///< joint of the simplified parent a child attaches at
  std::size_t TotalBones = 0;
};

} // namespace

bool BuildSkeleton(const std::vector<SkeletonBranchInput>& input,
  const SkeletonOptions& options,
  Skeleton& skeleton,
  std::string& error)
{
  skeleton = Skeleton();
  error.clear();
  int numLevels = 0;
  if (!Validate(input, options.SeveralTrees, numLevels, error))
  {
    return false;
  }
  // Progress per pass; the levels' attachment is most of the work.
  const WorkRange work(options.Control);
  const auto at = [&](double fraction) { return ReportOrStop(work, fraction, "skeleton", error); };
  SkeletonBuilder builder(input, options, numLevels, skeleton);
  bool ok = at(0.0);
  if (ok)
  {
    builder.Prepare();
    builder.OrientTrunks();
    ok = at(0.1);
  }
  for (int level = 1; ok && level < numLevels; ++level)
  {
    ok = builder.AttachLevel(level, error) && at(0.1 + 0.75 * level / numLevels);
  }
  if (ok)
  {
    builder.OrderBranches();
    builder.EmitBranches();
    ok = at(0.9);
  }
  if (ok)
  {
    builder.EmitBones();
    ok = at(1.0);
  }
  if (!ok)
  {
    skeleton = Skeleton();
  }
  return ok;
}

void AppendBranchBones(Skeleton& skeleton, int branch)
{
  SkeletonBranch& sb = skeleton.Branches[static_cast<std::size_t>(branch)];
  sb.FirstBone = static_cast<int>(skeleton.Bones.size());
  const std::size_t nj = sb.Joints.size();
  sb.NumBones = static_cast<int>(std::max<std::size_t>(1, nj - 1));
  double arc = 0.0;
  for (int k = 0; k < sb.NumBones; ++k)
  {
    const std::size_t i0 = k, i1 = std::min<std::size_t>(k + 1, nj - 1);
    Bone bone;
    bone.Branch = branch;
    bone.Level = sb.Level;
    bone.Tree = sb.Tree;
    bone.Start = sb.Joints[i0];
    bone.End = sb.Joints[i1];
    bone.StartWidth = sb.Widths[i0];
    bone.EndWidth = sb.Widths[i1];
    bone.Length = glm::distance(bone.Start, bone.End);
    bone.ArcStart = arc;
    arc += bone.Length;
    bone.ArcEnd = arc;
    bone.ParentBone = k > 0 ? sb.FirstBone + k - 1 : (sb.Parent >= 0 ? sb.AttachBone : -1);
    skeleton.Bones.push_back(bone);
  }
  sb.Length = arc;
  const auto mm = std::minmax_element(sb.Widths.begin(), sb.Widths.end());
  sb.MinWidth = *mm.first;
  sb.MaxWidth = *mm.second;
}

} // namespace treeremodel
