// SPDX-License-Identifier: BSD-3-Clause
#include "QSMSkeleton.h"

#include "BranchWrapper.h" // Expression1Width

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

/// One branch while it is built: its cylinders (table indices) root to tip.
struct BranchWork
{
  std::vector<int> Cylinders;
  int Parent = -1;         ///< work index
  int ParentPosition = -1; ///< the parent cylinder's position in the parent branch
  int Level = 0;
  std::vector<dvec3> Joints;
  std::vector<double> Widths;
  std::vector<int> Kept; ///< joints kept by simplification (indices into Joints)
  // Attachment on the simplified parent:
  int AttachBone = -1; ///< local bone of the parent
  double AttachT = 0.0;
  dvec3 AttachPoint{ 0.0 };
  double AttachArc = 0.0;
  double RootWidth = 0.0;
  std::vector<double> KeptArc; ///< arc length at each kept joint
};

std::string Where(const QSMTable& table, const QSMCylinder& c)
{
  return table.FileName + ":" + std::to_string(c.Line) + ": cylinder " + std::to_string(c.Id) +
    ": ";
}

void ClosestOnSegment(const dvec3& p, const dvec3& a, const dvec3& b, double& t, dvec3& q)
{
  const dvec3 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  q = a + t * ab;
}

/// Douglas-Peucker over joints [0, n): keeps the ends and every joint the bone between its
/// kept neighbours would miss by more than the tolerance (position and width).
std::vector<int> SimplifyJoints(const std::vector<dvec3>& joints,
  const std::vector<double>& widths,
  double tolerance,
  double maxLengthFactor,
  double floor)
{
  const int n = static_cast<int>(joints.size());
  std::vector<char> keep(static_cast<std::size_t>(n), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<int, int>> stack{ { 0, n - 1 } };
  while (!stack.empty())
  {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double worst = 1.0;
    int split = -1;
    for (int j = a + 1; j < b; ++j)
    {
      double t;
      dvec3 q;
      ClosestOnSegment(joints[j], joints[a], joints[b], t, q);
      const double w = widths[a] * (1.0 - t) + widths[b] * t;
      const double positionTolerance = std::max(floor, tolerance * 0.5 * widths[j]);
      const double widthTolerance = std::max(floor, tolerance * widths[j]);
      const double excess = std::max(
        glm::distance(joints[j], q) / positionTolerance, std::fabs(widths[j] - w) / widthTolerance);
      if (excess > worst)
      {
        worst = excess;
        split = j;
      }
    }
    // A bone longer than maxLengthFactor x its width is split in the middle too: the wind
    // bends a tree at its joints, and the mapper refines faces by their area.
    const double width = std::max(floor, std::max(widths[a], widths[b]));
    if (split < 0 && b - a > 1 && maxLengthFactor > 0.0 &&
      glm::distance(joints[a], joints[b]) > maxLengthFactor * width)
    {
      split = (a + b) / 2;
    }
    if (split >= 0)
    {
      keep[split] = 1;
      stack.push_back({ a, split });
      stack.push_back({ split, b });
    }
  }
  std::vector<int> kept;
  for (int j = 0; j < n; ++j)
  {
    if (keep[j])
    {
      kept.push_back(j);
    }
  }
  return kept;
}

/// Fills missing (NaN) radii of one branch from its measured ones, linearly by position.
/// Returns false when the branch has no measured radius at all.
bool FillRadii(std::vector<double>& radii)
{
  std::vector<int> known;
  for (int k = 0; k < static_cast<int>(radii.size()); ++k)
  {
    if (!std::isnan(radii[k]))
    {
      known.push_back(k);
    }
  }
  if (known.empty())
  {
    return false;
  }
  for (int k = 0; k < static_cast<int>(radii.size()); ++k)
  {
    if (!std::isnan(radii[k]))
    {
      continue;
    }
    const auto next = std::lower_bound(known.begin(), known.end(), k);
    if (next == known.begin())
    {
      radii[k] = radii[*next];
    }
    else if (next == known.end())
    {
      radii[k] = radii[known.back()];
    }
    else
    {
      const int a = *(next - 1), b = *next;
      const double s = static_cast<double>(k - a) / (b - a);
      radii[k] = radii[a] * (1.0 - s) + radii[b] * s;
    }
  }
  return true;
}

} // namespace

bool BuildQSMSkeleton(const QSMTable& table,
  const QSMSkeletonOptions& options,
  QSMSkeleton& out,
  std::string& error)
{
  out = QSMSkeleton{};
  const auto& cyl = table.Cylinders;
  const int n = static_cast<int>(cyl.size());
  if (n == 0)
  {
    error = table.FileName + ": no cylinders";
    return false;
  }

  // Parent links by id.
  std::vector<std::pair<long long, int>> ids(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
  {
    ids[i] = { cyl[i].Id, i };
  }
  std::sort(ids.begin(), ids.end());
  std::vector<int> parent(static_cast<std::size_t>(n), -1);
  std::vector<int> roots;
  for (int i = 0; i < n; ++i)
  {
    if (cyl[i].Parent < 0)
    {
      roots.push_back(i);
      continue;
    }
    const auto it = std::lower_bound(ids.begin(), ids.end(), std::make_pair(cyl[i].Parent, -1));
    if (it == ids.end() || it->first != cyl[i].Parent)
    {
      error = Where(table, cyl[i]) + "parent " + std::to_string(cyl[i].Parent) + " does not exist";
      return false;
    }
    if (it->second == i)
    {
      error = Where(table, cyl[i]) + "is its own parent";
      return false;
    }
    parent[i] = it->second;
  }
  if (roots.size() > 1 && !options.SeparateTrees)
  {
    std::ostringstream list;
    for (std::size_t k = 0; k < std::min<std::size_t>(roots.size(), 4); ++k)
    {
      list << (k ? ", " : "") << "cylinder " << cyl[roots[k]].Id << " (line " << cyl[roots[k]].Line
           << ")";
    }
    error = table.FileName + ": " + std::to_string(roots.size()) + " cylinders have no parent (" +
      list.str() + (roots.size() > 4 ? ", ..." : "") +
      "): one tree needs exactly one stem base; split the table into one tree per file, or "
      "keep them as separate trees (SeparateTrees, --separate-trees)";
    return false;
  }

  // Children (CSR), then the cylinders reachable from the root, parents first.
  std::vector<int> childStart(static_cast<std::size_t>(n) + 1, 0),
    children(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
  {
    if (parent[i] >= 0)
    {
      ++childStart[parent[i] + 1];
    }
  }
  std::partial_sum(childStart.begin(), childStart.end(), childStart.begin());
  {
    std::vector<int> fill(childStart.begin(), childStart.end() - 1);
    for (int i = 0; i < n; ++i)
    {
      if (parent[i] >= 0)
      {
        children[fill[parent[i]]++] = i;
      }
    }
  }
  std::vector<int> order;
  order.reserve(static_cast<std::size_t>(n));
  if (!roots.empty())
  {
    order = roots;
    for (std::size_t k = 0; k < order.size(); ++k)
    {
      for (int c = childStart[order[k]]; c < childStart[order[k] + 1]; ++c)
      {
        order.push_back(children[c]);
      }
    }
  }
  if (static_cast<int>(order.size()) < n)
  {
    // Unreached cylinders: their parent links run in a circle somewhere above them.
    std::vector<char> reached(static_cast<std::size_t>(n), 0);
    for (int i : order)
    {
      reached[i] = 1;
    }
    int i = 0;
    while (reached[i])
    {
      ++i;
    }
    std::vector<int> seen(static_cast<std::size_t>(n), 0);
    while (!seen[i])
    {
      seen[i] = 1;
      i = parent[i];
    }
    std::ostringstream cycle;
    int j = i;
    int shown = 0;
    do
    {
      cycle << (shown ? " -> " : "") << cyl[j].Id;
      j = parent[j];
    } while (j != i && ++shown < 8);
    cycle << (j == i ? " -> " + std::to_string(cyl[i].Id) : " -> ...");
    error = Where(table, cyl[i]) + "its parent links form a cycle (" + cycle.str() + ")" +
      (roots.empty() ? "; no cylinder is the stem base" : "");
    return false;
  }

  // Growth length: a cylinder's length plus all its descendants'.
  std::vector<double> growth(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
  {
    growth[i] = glm::distance(cyl[i].Start, cyl[i].End);
  }
  for (int k = n - 1; k > 0; --k)
  {
    if (parent[order[k]] >= 0)
    {
      growth[parent[order[k]]] += growth[order[k]];
    }
  }

  // The child each cylinder's branch continues into (-1: the branch ends).
  std::vector<int> next(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i)
  {
    int best = -1;
    for (int c = childStart[i]; c < childStart[i + 1]; ++c)
    {
      const int child = children[c];
      if (table.HasExtensions && cyl[i].Extension >= 0 && cyl[child].Id == cyl[i].Extension)
      {
        best = child;
        break;
      }
      if (table.HasBranches && cyl[child].Branch != cyl[i].Branch)
      {
        continue;
      }
      if (best < 0 || growth[child] > growth[best] ||
        (growth[child] == growth[best] && child < best))
      {
        best = child;
      }
    }
    next[i] = best;
  }

  // Branches, parents first (the order is breadth-first over the cylinders).
  std::vector<BranchWork> works;
  std::vector<int> cylinderBranch(static_cast<std::size_t>(n), -1),
    cylinderPosition(static_cast<std::size_t>(n), -1);
  for (const int start : order)
  {
    if (cylinderBranch[start] >= 0)
    {
      continue;
    }
    BranchWork w;
    if (parent[start] >= 0)
    {
      w.Parent = cylinderBranch[parent[start]];
      w.ParentPosition = cylinderPosition[parent[start]];
      w.Level = works[w.Parent].Level + 1;
    }
    const int index = static_cast<int>(works.size());
    for (int c = start; c >= 0; c = next[c])
    {
      cylinderBranch[c] = index;
      cylinderPosition[c] = static_cast<int>(w.Cylinders.size());
      w.Cylinders.push_back(c);
    }
    works.push_back(std::move(w));
  }

  // Joints and widths, recentred where float would lose the tree.
  dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const QSMCylinder& c : cyl)
  {
    lo = glm::min(lo, glm::min(c.Start, c.End));
    hi = glm::max(hi, glm::max(c.Start, c.End));
  }
  const double diagonal = glm::distance(lo, hi);
  const bool recenter = options.Recenter == QSMRecenter::Always ||
    (options.Recenter == QSMRecenter::Automatic && glm::length(0.5 * (lo + hi)) > 100.0 * diagonal);
  out.Origin = recenter ? cyl[roots.front()].Start : dvec3(0.0);
  if (recenter)
  {
    std::ostringstream s;
    s.precision(12);
    s << table.FileName << ": coordinates shifted by (" << -out.Origin.x << ", " << -out.Origin.y
      << ", " << -out.Origin.z << ") to put the stem base at the origin (QSMOrigin keeps it)";
    out.Warnings.push_back(s.str());
  }
  const double coincident = 1e-9 * std::max(diagonal, std::numeric_limits<double>::min());
  std::size_t expression1Branches = 0;
  for (std::size_t b = 0; b < works.size(); ++b)
  {
    BranchWork& w = works[b];
    const std::size_t m = w.Cylinders.size();
    std::vector<double> radii(m);
    for (std::size_t k = 0; k < m; ++k)
    {
      radii[k] = cyl[w.Cylinders[k]].Radius;
    }
    const bool measured = FillRadii(radii);
    w.Joints.resize(m + 1);
    w.Widths.resize(m + 1);
    w.Joints[0] = cyl[w.Cylinders[0]].Start - out.Origin;
    w.Joints[m] = cyl[w.Cylinders[m - 1]].End - out.Origin;
    for (std::size_t k = 1; k < m; ++k)
    {
      w.Joints[k] = 0.5 * (cyl[w.Cylinders[k - 1]].End + cyl[w.Cylinders[k]].Start) - out.Origin;
    }
    if (measured)
    {
      w.Widths[0] = 2.0 * radii[0];
      w.Widths[m] = 2.0 * radii[m - 1];
      for (std::size_t k = 1; k < m; ++k)
      {
        w.Widths[k] = radii[k - 1] + radii[k];
      }
    }
    else if (w.Parent < 0)
    {
      error = Where(table, cyl[w.Cylinders[0]]) + "no cylinder of the stem has a radius";
      return false;
    }
    // Widths without a radius are set once the parent's attach width is known (below).
    w.Kept.clear();
    if (!measured)
    {
      w.Widths.assign(m + 1, std::numeric_limits<double>::quiet_NaN());
      ++expression1Branches;
    }
  }
  if (expression1Branches > 0)
  {
    out.Warnings.push_back(table.FileName + ": " + std::to_string(expression1Branches) +
      " branch(es) without any radius take Expression 1 from their parent's width");
  }

  // Attach points and simplification, parents first.
  for (std::size_t b = 0; b < works.size(); ++b)
  {
    BranchWork& w = works[b];
    if (w.Parent >= 0)
    {
      BranchWork& p = works[w.Parent];
      // The parent cylinder's axis, then the simplified bone that covers it.
      double t;
      dvec3 onAxis;
      ClosestOnSegment(
        w.Joints[0], p.Joints[w.ParentPosition], p.Joints[w.ParentPosition + 1], t, onAxis);
      const auto bone = std::upper_bound(p.Kept.begin(), p.Kept.end(), w.ParentPosition);
      w.AttachBone = std::clamp(static_cast<int>(bone - p.Kept.begin()) - 1,
        0,
        std::max(0, static_cast<int>(p.Kept.size()) - 2));
      const int a = p.Kept[w.AttachBone];
      const int e = p.Kept[std::min<std::size_t>(w.AttachBone + 1, p.Kept.size() - 1)];
      ClosestOnSegment(onAxis, p.Joints[a], p.Joints[e], w.AttachT, w.AttachPoint);
      w.RootWidth = p.Widths[a] * (1.0 - w.AttachT) + p.Widths[e] * w.AttachT;
      w.AttachArc = p.KeptArc[w.AttachBone] * (1.0 - w.AttachT) +
        p.KeptArc[std::min<std::size_t>(w.AttachBone + 1, p.KeptArc.size() - 1)] * w.AttachT;
      if (std::isnan(w.Widths[0]))
      {
        double length = 0.0;
        for (std::size_t k = 1; k < w.Joints.size(); ++k)
        {
          length += glm::distance(w.Joints[k - 1], w.Joints[k]);
        }
        double arc = 0.0;
        for (std::size_t k = 0; k < w.Joints.size(); ++k)
        {
          arc += k ? glm::distance(w.Joints[k - 1], w.Joints[k]) : 0.0;
          w.Widths[k] = Expression1Width(length > 0.0 ? arc / length : 0.0, w.RootWidth);
        }
      }
    }
    else
    {
      w.AttachPoint = w.Joints[0];
      w.RootWidth = w.Widths[0];
    }

    // Coincident joints go first (the tip stays); then the collinear runs.
    std::vector<int> distinct{ 0 };
    for (int j = 1; j < static_cast<int>(w.Joints.size()); ++j)
    {
      if (glm::distance(w.Joints[j], w.Joints[distinct.back()]) > coincident)
      {
        distinct.push_back(j);
      }
      else if (j == static_cast<int>(w.Joints.size()) - 1 && distinct.size() > 1)
      {
        distinct.back() = j;
      }
    }
    if (options.Simplify && distinct.size() > 2)
    {
      std::vector<dvec3> joints;
      std::vector<double> widths;
      for (int j : distinct)
      {
        joints.push_back(w.Joints[j]);
        widths.push_back(w.Widths[j]);
      }
      for (int k :
        SimplifyJoints(joints, widths, options.Tolerance, options.MaxBoneLength, coincident))
      {
        w.Kept.push_back(distinct[k]);
      }
    }
    else
    {
      w.Kept = distinct;
    }
    w.KeptArc.assign(w.Kept.size(), 0.0);
    for (std::size_t k = 1; k < w.Kept.size(); ++k)
    {
      w.KeptArc[k] = w.KeptArc[k - 1] + glm::distance(w.Joints[w.Kept[k - 1]], w.Joints[w.Kept[k]]);
    }
  }

  // Depth-first output order, children along their parent.
  std::vector<std::vector<int>> branchChildren(works.size());
  std::vector<int> stems; // one per tree, in file order
  for (std::size_t b = 0; b < works.size(); ++b)
  {
    if (works[b].Parent < 0)
    {
      stems.push_back(static_cast<int>(b));
    }
    else
    {
      branchChildren[works[b].Parent].push_back(static_cast<int>(b));
    }
  }
  for (auto& list : branchChildren)
  {
    std::sort(list.begin(),
      list.end(),
      [&works](int a, int b)
      {
        return works[a].AttachArc != works[b].AttachArc ? works[a].AttachArc < works[b].AttachArc
                                                        : a < b;
      });
  }
  std::vector<int> outOrder, outIndex(works.size(), -1), outTree;
  for (std::size_t tree = 0; tree < stems.size(); ++tree)
  {
    for (std::vector<int> stack{ stems[tree] }; !stack.empty();)
    {
      const int b = stack.back();
      stack.pop_back();
      outIndex[b] = static_cast<int>(outOrder.size());
      outOrder.push_back(b);
      outTree.push_back(static_cast<int>(tree));
      stack.insert(stack.end(), branchChildren[b].rbegin(), branchChildren[b].rend());
    }
  }
  out.Skeleton.NumTrees = static_cast<int>(stems.size());

  // File branch ids name the branches where they are unique.
  std::vector<long long> fileIds;
  for (const BranchWork& w : works)
  {
    fileIds.push_back(cyl[w.Cylinders[0]].Branch);
  }
  std::vector<long long> sortedIds = fileIds;
  std::sort(sortedIds.begin(), sortedIds.end());

  Skeleton& skeleton = out.Skeleton;
  skeleton.Branches.resize(works.size());
  out.BranchFileId.resize(works.size());
  out.BranchFileOrder.resize(works.size());
  out.BranchFirstCylinderId.resize(works.size());
  out.CylinderBone.assign(static_cast<std::size_t>(n), -1);
  std::size_t orderDisagreements = 0;
  int maxLevel = 0;
  for (std::size_t o = 0; o < outOrder.size(); ++o)
  {
    const int b = outOrder[o];
    const BranchWork& w = works[b];
    SkeletonBranch& sb = skeleton.Branches[o];
    const QSMCylinder& first = cyl[w.Cylinders[0]];
    const long long fileId = fileIds[b];
    const bool unique = table.HasBranches &&
      std::upper_bound(sortedIds.begin(), sortedIds.end(), fileId) -
          std::lower_bound(sortedIds.begin(), sortedIds.end(), fileId) ==
        1;
    sb.Name = w.Parent < 0
      ? (stems.size() > 1 ? "Stem" + std::to_string(outTree[o] + 1) : std::string("Stem"))
      : unique ? "Branch" + std::to_string(fileId)
               : "Branch" + std::to_string(o) + "@" + std::to_string(first.Id);
    sb.Tree = outTree[o];
    sb.Level = w.Level;
    maxLevel = std::max(maxLevel, w.Level);
    sb.Parent = w.Parent < 0 ? -1 : outIndex[w.Parent];
    sb.InputIndex = b;
    sb.AttachPoint = w.AttachPoint;
    sb.RootWidth = w.RootWidth;
    sb.RootDistance = glm::distance(w.Joints[0], w.AttachPoint);
    sb.Normal = glm::normalize(first.End - first.Start);
    for (int c : branchChildren[b])
    {
      sb.Children.push_back(outIndex[c]);
    }
    for (int k : w.Kept)
    {
      sb.Joints.push_back(w.Joints[k]);
      sb.Widths.push_back(w.Widths[k]);
      sb.JointInput.push_back(k);
    }
    if (sb.Parent >= 0)
    {
      const SkeletonBranch& ps = skeleton.Branches[sb.Parent];
      sb.AttachBone = ps.FirstBone + w.AttachBone;
      sb.AttachParameter = w.AttachT;
    }
    AppendBranchBones(skeleton, static_cast<int>(o));
    // The cylinders between each bone's joints (a one-joint branch: all of them).
    const std::size_t nj = sb.Joints.size();
    for (int k = 0; k < sb.NumBones; ++k)
    {
      const std::size_t i0 = k, i1 = std::min<std::size_t>(k + 1, nj - 1);
      const int from = w.Kept[i0];
      const int to = nj > 1 ? w.Kept[i1] : static_cast<int>(w.Cylinders.size());
      out.BoneFirstCylinderId.push_back(
        cyl[w.Cylinders[std::min<std::size_t>(from, w.Cylinders.size() - 1)]].Id);
      out.BoneCylinderCount.push_back(std::max(1, to - from));
      for (int c = from; c < std::max(to, from + 1) && c < static_cast<int>(w.Cylinders.size());
           ++c)
      {
        out.CylinderBone[w.Cylinders[c]] = sb.FirstBone + k;
      }
    }
    // Cylinders before the first kept joint or after the last (coincident ones) join the ends.
    for (std::size_t c = 0; c < w.Cylinders.size(); ++c)
    {
      if (out.CylinderBone[w.Cylinders[c]] < 0)
      {
        out.CylinderBone[w.Cylinders[c]] = sb.FirstBone + sb.NumBones - 1;
      }
    }
    out.BranchFileId[o] = fileId;
    out.BranchFileOrder[o] = first.BranchOrder;
    out.BranchFirstCylinderId[o] = first.Id;
    orderDisagreements += table.HasOrders && first.BranchOrder != w.Level ? 1 : 0;
  }
  skeleton.NumLevels = maxLevel + 1;
  out.LevelNames.push_back("Stem");
  for (int l = 1; l <= maxLevel; ++l)
  {
    out.LevelNames.push_back("Order" + std::to_string(l));
  }
  if (orderDisagreements > 0)
  {
    out.Warnings.push_back(table.FileName + ": " + std::to_string(orderDisagreements) +
      " branch(es) whose file branch order differs from their depth in the parent links (the "
      "depth is the level; QSMBranchOrder keeps the file's)");
  }

  // Figures.
  out.NumberOfCylinders = static_cast<std::size_t>(n);
  out.BranchesPerOrder.assign(static_cast<std::size_t>(maxLevel) + 1, 0);
  for (const SkeletonBranch& sb : skeleton.Branches)
  {
    ++out.BranchesPerOrder[sb.Level];
  }
  for (const QSMCylinder& c : cyl)
  {
    const double length = glm::distance(c.Start, c.End);
    out.TotalLength += length;
    out.CylinderVolume += std::isnan(c.Radius) ? 0.0 : M_PI * c.Radius * c.Radius * length;
    out.NumberOfAddedCylinders += c.Added ? 1 : 0;
  }
  out.Warnings.insert(out.Warnings.begin(), table.Warnings.begin(), table.Warnings.end());
  return true;
}

} // namespace treeremodel
