// SPDX-License-Identifier: BSD-3-Clause
#include "QSMSkeleton.h"

#include "BranchWrapper.h" // Expression1Width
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

/// BuildQSMSkeleton's passes over one table, in order; those that can fail set the error.
class QSMSkeletonBuilder
{
public:
  QSMSkeletonBuilder(const QSMTable& table,
    const QSMSkeletonOptions& options,
    QSMSkeleton& out,
    std::string& error)
    : Table(table)
    , Cyl(table.Cylinders)
    , N(static_cast<int>(table.Cylinders.size()))
    , Options(options)
    , Out(out)
    , Error(error)
  {
  }

  bool Run();

private:
  bool LinkParents();
  bool OrderCylinders();
  void ReportCycle();
  void ChooseContinuations();
  void CollectBranches();
  bool SetJointsAndWidths();
  void AttachToParent(BranchWork& w);
  void SimplifyBranch(BranchWork& w) const;
  void OrderOutput();
  void EmitBranches();
  void EmitBranchBones(const BranchWork& w, const SkeletonBranch& sb);
  void AddFigures();

  const QSMTable& Table;
  const std::vector<QSMCylinder>& Cyl;
  const int N;
  const QSMSkeletonOptions& Options;
  QSMSkeleton& Out;
  std::string& Error;

  // Per cylinder (table order).
  std::vector<int> Parent;
  std::vector<int> ChildStart, Children; ///< CSR
  std::vector<int> Next;                 ///< the child its branch continues into, or -1
  std::vector<int> Roots;
  std::vector<int> Order; ///< breadth-first from the roots, parents first
  // Per branch (work order, parents first).
  std::vector<BranchWork> Works;
  std::vector<std::vector<int>> BranchChildren; ///< sorted along the parent
  std::vector<int> Stems;                       ///< one per tree, in file order
  std::vector<int> OutOrder, OutIndex, OutTree; ///< depth-first output order
  double Coincident = 0.0;                      ///< joints closer than this are one
};

bool QSMSkeletonBuilder::Run()
{
  Out = QSMSkeleton{};
  if (N == 0)
  {
    Error = Table.FileName + ": no cylinders";
    return false;
  }
  // Progress after each pass and per branch attached; aborted, the result is left empty.
  const WorkRange work(Options.Control);
  const auto at = [&](double fraction)
  {
    if (ReportOrStop(work, fraction, Table.FileName, Error))
    {
      return true;
    }
    Out = QSMSkeleton{};
    return false;
  };
  if (!at(0.0) || !LinkParents() || !OrderCylinders() || !at(0.2))
  {
    return false;
  }
  ChooseContinuations();
  CollectBranches();
  if (!SetJointsAndWidths() || !at(0.4))
  {
    return false;
  }
  // Attach points and simplification, parents first.
  const WorkRange attach = work.Part(0.4, 0.8);
  for (std::size_t k = 0; k < Works.size(); ++k)
  {
    BranchWork& w = Works[k];
    if (w.Parent >= 0)
    {
      AttachToParent(w);
    }
    else
    {
      w.AttachPoint = w.Joints[0];
      w.RootWidth = w.Widths[0];
    }
    SimplifyBranch(w);
    if (!attach.Step(k + 1, Works.size()))
    {
      Error = Table.FileName + ": " + WorkAbortedMessage;
      Out = QSMSkeleton{};
      return false;
    }
  }
  OrderOutput();
  EmitBranches();
  AddFigures();
  return at(1.0);
}

/// Parent links by id; the roots. One root unless SeparateTrees.
bool QSMSkeletonBuilder::LinkParents()
{
  std::vector<std::pair<long long, int>> ids(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i)
  {
    ids[i] = { Cyl[i].Id, i };
  }
  std::sort(ids.begin(), ids.end());
  Parent.assign(static_cast<std::size_t>(N), -1);
  for (int i = 0; i < N; ++i)
  {
    if (Cyl[i].Parent < 0)
    {
      Roots.push_back(i);
      continue;
    }
    const auto it = std::lower_bound(ids.begin(), ids.end(), std::make_pair(Cyl[i].Parent, -1));
    if (it == ids.end() || it->first != Cyl[i].Parent)
    {
      Error = Where(Table, Cyl[i]) + "parent " + std::to_string(Cyl[i].Parent) + " does not exist";
      return false;
    }
    if (it->second == i)
    {
      Error = Where(Table, Cyl[i]) + "is its own parent";
      return false;
    }
    Parent[i] = it->second;
  }
  if (Roots.size() > 1 && !Options.SeparateTrees)
  {
    std::ostringstream list;
    for (std::size_t k = 0; k < std::min<std::size_t>(Roots.size(), 4); ++k)
    {
      list << (k ? ", " : "") << "cylinder " << Cyl[Roots[k]].Id << " (line " << Cyl[Roots[k]].Line
           << ")";
    }
    Error = Table.FileName + ": " + std::to_string(Roots.size()) + " cylinders have no parent (" +
      list.str() + (Roots.size() > 4 ? ", ..." : "") +
      "): one tree needs exactly one stem base; split the table into one tree per file, or "
      "keep them as separate trees (SeparateTrees, --separate-trees)";
    return false;
  }
  return true;
}

/// Children (CSR), then the cylinders reachable from the roots, parents first; every
/// cylinder must be reached.
bool QSMSkeletonBuilder::OrderCylinders()
{
  ChildStart.assign(static_cast<std::size_t>(N) + 1, 0);
  Children.assign(static_cast<std::size_t>(N), 0);
  for (int i = 0; i < N; ++i)
  {
    if (Parent[i] >= 0)
    {
      ++ChildStart[Parent[i] + 1];
    }
  }
  std::partial_sum(ChildStart.begin(), ChildStart.end(), ChildStart.begin());
  std::vector<int> fill(ChildStart.begin(), ChildStart.end() - 1);
  for (int i = 0; i < N; ++i)
  {
    if (Parent[i] >= 0)
    {
      Children[fill[Parent[i]]++] = i;
    }
  }
  Order.reserve(static_cast<std::size_t>(N));
  if (!Roots.empty())
  {
    Order = Roots;
    for (std::size_t k = 0; k < Order.size(); ++k)
    {
      for (int c = ChildStart[Order[k]]; c < ChildStart[Order[k] + 1]; ++c)
      {
        Order.push_back(Children[c]);
      }
    }
  }
  if (static_cast<int>(Order.size()) < N)
  {
    ReportCycle();
    return false;
  }
  return true;
}

/// Unreached cylinders: their parent links run in a circle somewhere above them.
void QSMSkeletonBuilder::ReportCycle()
{
  std::vector<char> reached(static_cast<std::size_t>(N), 0);
  for (int i : Order)
  {
    reached[i] = 1;
  }
  int i = 0;
  while (reached[i])
  {
    ++i;
  }
  std::vector<int> seen(static_cast<std::size_t>(N), 0);
  while (!seen[i])
  {
    seen[i] = 1;
    i = Parent[i];
  }
  std::ostringstream cycle;
  int j = i;
  int shown = 0;
  do
  {
    cycle << (shown ? " -> " : "") << Cyl[j].Id;
    j = Parent[j];
  } while (j != i && ++shown < 8);
  cycle << (j == i ? " -> " + std::to_string(Cyl[i].Id) : " -> ...");
  Error = Where(Table, Cyl[i]) + "its parent links form a cycle (" + cycle.str() + ")" +
    (Roots.empty() ? "; no cylinder is the stem base" : "");
}

/// The child each cylinder's branch continues into: the file's extension link, else the
/// child of the same file branch with the longest growth (its length plus its descendants').
void QSMSkeletonBuilder::ChooseContinuations()
{
  std::vector<double> growth(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i)
  {
    growth[i] = glm::distance(Cyl[i].Start, Cyl[i].End);
  }
  for (int k = N - 1; k > 0; --k)
  {
    if (Parent[Order[k]] >= 0)
    {
      growth[Parent[Order[k]]] += growth[Order[k]];
    }
  }
  Next.assign(static_cast<std::size_t>(N), -1);
  for (int i = 0; i < N; ++i)
  {
    int best = -1;
    for (int c = ChildStart[i]; c < ChildStart[i + 1]; ++c)
    {
      const int child = Children[c];
      if (Table.HasExtensions && Cyl[i].Extension >= 0 && Cyl[child].Id == Cyl[i].Extension)
      {
        best = child;
        break;
      }
      if (Table.HasBranches && Cyl[child].Branch != Cyl[i].Branch)
      {
        continue;
      }
      if (best < 0 || growth[child] > growth[best] ||
        (growth[child] == growth[best] && child < best))
      {
        best = child;
      }
    }
    Next[i] = best;
  }
}

/// Branches, parents first (the order is breadth-first over the cylinders).
void QSMSkeletonBuilder::CollectBranches()
{
  std::vector<int> cylinderBranch(static_cast<std::size_t>(N), -1),
    cylinderPosition(static_cast<std::size_t>(N), -1);
  for (const int start : Order)
  {
    if (cylinderBranch[start] >= 0)
    {
      continue;
    }
    BranchWork w;
    if (Parent[start] >= 0)
    {
      w.Parent = cylinderBranch[Parent[start]];
      w.ParentPosition = cylinderPosition[Parent[start]];
      w.Level = Works[w.Parent].Level + 1;
    }
    const int index = static_cast<int>(Works.size());
    for (int c = start; c >= 0; c = Next[c])
    {
      cylinderBranch[c] = index;
      cylinderPosition[c] = static_cast<int>(w.Cylinders.size());
      w.Cylinders.push_back(c);
    }
    Works.push_back(std::move(w));
  }
}

/// Joints and widths, recentred where float would lose the tree. Branches without any
/// radius get NaN widths, set from their parent in AttachToParent.
bool QSMSkeletonBuilder::SetJointsAndWidths()
{
  dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const QSMCylinder& c : Cyl)
  {
    lo = glm::min(lo, glm::min(c.Start, c.End));
    hi = glm::max(hi, glm::max(c.Start, c.End));
  }
  const double diagonal = glm::distance(lo, hi);
  const bool recenter = Options.Recenter == QSMRecenter::Always ||
    (Options.Recenter == QSMRecenter::Automatic && glm::length(0.5 * (lo + hi)) > 100.0 * diagonal);
  Out.Origin = recenter ? Cyl[Roots.front()].Start : dvec3(0.0);
  if (recenter)
  {
    std::ostringstream s;
    s.precision(12);
    s << Table.FileName << ": coordinates shifted by (" << -Out.Origin.x << ", " << -Out.Origin.y
      << ", " << -Out.Origin.z << ") to put the stem base at the origin (QSMOrigin keeps it)";
    Out.Warnings.push_back(s.str());
  }
  Coincident = 1e-9 * std::max(diagonal, std::numeric_limits<double>::min());
  std::size_t expression1Branches = 0;
  for (BranchWork& w : Works)
  {
    const std::size_t m = w.Cylinders.size();
    std::vector<double> radii(m);
    for (std::size_t k = 0; k < m; ++k)
    {
      radii[k] = Cyl[w.Cylinders[k]].Radius;
    }
    const bool measured = FillRadii(radii);
    w.Joints.resize(m + 1);
    w.Widths.resize(m + 1);
    w.Joints[0] = Cyl[w.Cylinders[0]].Start - Out.Origin;
    w.Joints[m] = Cyl[w.Cylinders[m - 1]].End - Out.Origin;
    for (std::size_t k = 1; k < m; ++k)
    {
      w.Joints[k] = 0.5 * (Cyl[w.Cylinders[k - 1]].End + Cyl[w.Cylinders[k]].Start) - Out.Origin;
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
      Error = Where(Table, Cyl[w.Cylinders[0]]) + "no cylinder of the stem has a radius";
      return false;
    }
    w.Kept.clear();
    if (!measured)
    {
      w.Widths.assign(m + 1, std::numeric_limits<double>::quiet_NaN());
      ++expression1Branches;
    }
  }
  if (expression1Branches > 0)
  {
    Out.Warnings.push_back(Table.FileName + ": " + std::to_string(expression1Branches) +
      " branch(es) without any radius take Expression 1 from their parent's width");
  }
  return true;
}

/// Where `w` leaves its (already simplified) parent, its root width there, and Expression 1
/// widths where it has no radius.
void QSMSkeletonBuilder::AttachToParent(BranchWork& w)
{
  BranchWork& p = Works[w.Parent];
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

/// The joints `w` keeps, and their arcs: coincident joints go first (the tip stays); then,
/// with Simplify, the collinear runs.
void QSMSkeletonBuilder::SimplifyBranch(BranchWork& w) const
{
  std::vector<int> distinct{ 0 };
  for (int j = 1; j < static_cast<int>(w.Joints.size()); ++j)
  {
    if (glm::distance(w.Joints[j], w.Joints[distinct.back()]) > Coincident)
    {
      distinct.push_back(j);
    }
    else if (j == static_cast<int>(w.Joints.size()) - 1 && distinct.size() > 1)
    {
      distinct.back() = j;
    }
  }
  if (Options.Simplify && distinct.size() > 2)
  {
    std::vector<dvec3> joints;
    std::vector<double> widths;
    for (int j : distinct)
    {
      joints.push_back(w.Joints[j]);
      widths.push_back(w.Widths[j]);
    }
    for (int k :
      SimplifyJoints(joints, widths, Options.Tolerance, Options.MaxBoneLength, Coincident))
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

/// Depth-first output order, children along their parent.
void QSMSkeletonBuilder::OrderOutput()
{
  BranchChildren.assign(Works.size(), {});
  for (std::size_t b = 0; b < Works.size(); ++b)
  {
    if (Works[b].Parent < 0)
    {
      Stems.push_back(static_cast<int>(b));
    }
    else
    {
      BranchChildren[Works[b].Parent].push_back(static_cast<int>(b));
    }
  }
  for (auto& list : BranchChildren)
  {
    std::sort(list.begin(),
      list.end(),
      [this](int a, int b)
      {
        return Works[a].AttachArc != Works[b].AttachArc ? Works[a].AttachArc < Works[b].AttachArc
                                                        : a < b;
      });
  }
  OutIndex.assign(Works.size(), -1);
  for (std::size_t tree = 0; tree < Stems.size(); ++tree)
  {
    for (std::vector<int> stack{ Stems[tree] }; !stack.empty();)
    {
      const int b = stack.back();
      stack.pop_back();
      OutIndex[b] = static_cast<int>(OutOrder.size());
      OutOrder.push_back(b);
      OutTree.push_back(static_cast<int>(tree));
      stack.insert(stack.end(), BranchChildren[b].rbegin(), BranchChildren[b].rend());
    }
  }
  Out.Skeleton.NumTrees = static_cast<int>(Stems.size());
}

/// The skeleton's branches and bones in output order, with their file ids and names (file
/// branch ids name the branches where they are unique), and the levels.
void QSMSkeletonBuilder::EmitBranches()
{
  std::vector<long long> fileIds;
  for (const BranchWork& w : Works)
  {
    fileIds.push_back(Cyl[w.Cylinders[0]].Branch);
  }
  std::vector<long long> sortedIds = fileIds;
  std::sort(sortedIds.begin(), sortedIds.end());

  Skeleton& skeleton = Out.Skeleton;
  skeleton.Branches.resize(Works.size());
  Out.BranchFileId.resize(Works.size());
  Out.BranchFileOrder.resize(Works.size());
  Out.BranchFirstCylinderId.resize(Works.size());
  Out.CylinderBone.assign(static_cast<std::size_t>(N), -1);
  std::size_t orderDisagreements = 0;
  int maxLevel = 0;
  for (std::size_t o = 0; o < OutOrder.size(); ++o)
  {
    const int b = OutOrder[o];
    const BranchWork& w = Works[b];
    SkeletonBranch& sb = skeleton.Branches[o];
    const QSMCylinder& first = Cyl[w.Cylinders[0]];
    const long long fileId = fileIds[b];
    const bool unique = Table.HasBranches &&
      std::upper_bound(sortedIds.begin(), sortedIds.end(), fileId) -
          std::lower_bound(sortedIds.begin(), sortedIds.end(), fileId) ==
        1;
    sb.Name = w.Parent < 0
      ? (Stems.size() > 1 ? "Stem" + std::to_string(OutTree[o] + 1) : std::string("Stem"))
      : unique ? "Branch" + std::to_string(fileId)
               : "Branch" + std::to_string(o) + "@" + std::to_string(first.Id);
    sb.Tree = OutTree[o];
    sb.Level = w.Level;
    maxLevel = std::max(maxLevel, w.Level);
    sb.Parent = w.Parent < 0 ? -1 : OutIndex[w.Parent];
    sb.InputIndex = b;
    sb.AttachPoint = w.AttachPoint;
    sb.RootWidth = w.RootWidth;
    sb.RootDistance = glm::distance(w.Joints[0], w.AttachPoint);
    sb.Normal = glm::normalize(first.End - first.Start);
    for (int c : BranchChildren[b])
    {
      sb.Children.push_back(OutIndex[c]);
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
    EmitBranchBones(w, sb);
    Out.BranchFileId[o] = fileId;
    Out.BranchFileOrder[o] = first.BranchOrder;
    Out.BranchFirstCylinderId[o] = first.Id;
    orderDisagreements += Table.HasOrders && first.BranchOrder != w.Level ? 1 : 0;
  }
  skeleton.NumLevels = maxLevel + 1;
  Out.LevelNames.push_back("Stem");
  for (int l = 1; l <= maxLevel; ++l)
  {
    Out.LevelNames.push_back("Order" + std::to_string(l));
  }
  if (orderDisagreements > 0)
  {
    Out.Warnings.push_back(Table.FileName + ": " + std::to_string(orderDisagreements) +
      " branch(es) whose file branch order differs from their depth in the parent links (the "
      "depth is the level; QSMBranchOrder keeps the file's)");
  }
}

/// The cylinders between each of `sb`'s bones' joints (a one-joint branch: all of them).
void QSMSkeletonBuilder::EmitBranchBones(const BranchWork& w, const SkeletonBranch& sb)
{
  const std::size_t nj = sb.Joints.size();
  for (int k = 0; k < sb.NumBones; ++k)
  {
    const std::size_t i0 = k, i1 = std::min<std::size_t>(k + 1, nj - 1);
    const int from = w.Kept[i0];
    const int to = nj > 1 ? w.Kept[i1] : static_cast<int>(w.Cylinders.size());
    Out.BoneFirstCylinderId.push_back(
      Cyl[w.Cylinders[std::min<std::size_t>(from, w.Cylinders.size() - 1)]].Id);
    Out.BoneCylinderCount.push_back(std::max(1, to - from));
    for (int c = from; c < std::max(to, from + 1) && c < static_cast<int>(w.Cylinders.size()); ++c)
    {
      Out.CylinderBone[w.Cylinders[c]] = sb.FirstBone + k;
    }
  }
  // Cylinders before the first kept joint or after the last (coincident ones) join the ends.
  for (std::size_t c = 0; c < w.Cylinders.size(); ++c)
  {
    if (Out.CylinderBone[w.Cylinders[c]] < 0)
    {
      Out.CylinderBone[w.Cylinders[c]] = sb.FirstBone + sb.NumBones - 1;
    }
  }
}

/// Figures of the table, and its reader's warnings first.
void QSMSkeletonBuilder::AddFigures()
{
  Out.NumberOfCylinders = static_cast<std::size_t>(N);
  Out.BranchesPerOrder.assign(static_cast<std::size_t>(Out.Skeleton.NumLevels), 0);
  for (const SkeletonBranch& sb : Out.Skeleton.Branches)
  {
    ++Out.BranchesPerOrder[sb.Level];
  }
  for (const QSMCylinder& c : Cyl)
  {
    const double length = glm::distance(c.Start, c.End);
    Out.TotalLength += length;
    Out.CylinderVolume += std::isnan(c.Radius) ? 0.0 : M_PI * c.Radius * c.Radius * length;
    Out.NumberOfAddedCylinders += c.Added ? 1 : 0;
  }
  Out.Warnings.insert(Out.Warnings.begin(), Table.Warnings.begin(), Table.Warnings.end());
}

} // namespace

bool BuildQSMSkeleton(const QSMTable& table,
  const QSMSkeletonOptions& options,
  QSMSkeleton& out,
  std::string& error)
{
  return QSMSkeletonBuilder(table, options, out, error).Run();
}

} // namespace treeremodel
