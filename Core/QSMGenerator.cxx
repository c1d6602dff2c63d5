// SPDX-License-Identifier: BSD-3-Clause
#include "QSMGenerator.h"

#include "GeneratorRandom.h"
#include "QSMTable.h" // the column roles

#include <glm/geometric.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <random>

namespace treeremodel
{
namespace
{

constexpr double Pi = GeneratorPi;
using Random = GeneratorRandom;

/// One stream per feature, so switching one option on leaves the others' draws alone.
enum class Stream : std::uint32_t
{
  Split = 1,
  Offset,
  Wider,
  Gaps,
  Shuffle
};

Random StreamFor(std::uint32_t seed, Stream stream)
{
  return Random(seed * 2246822519u + static_cast<std::uint32_t>(stream) * 3266489917u + 374761393u);
}

glm::dvec3 AnyPerpendicular(const glm::dvec3& t)
{
  const glm::dvec3 a = std::abs(t.x) < 0.6 ? glm::dvec3(1, 0, 0)
    : std::abs(t.y) < 0.6                  ? glm::dvec3(0, 1, 0)
                                           : glm::dvec3(0, 0, 1);
  return glm::normalize(glm::cross(t, a));
}

/// A cylinder before ordering, scaling and offsetting.
struct ChainCylinder
{
  glm::dvec3 Start{ 0.0 }, End{ 0.0 };
  double Radius = 0.0;
  bool Added = false;
  /// Interval along the branch's joint polyline (the stem base below the scan is negative).
  double ArcStart = 0.0, ArcEnd = 0.0;
  /// True when Start and End are the joints themselves, so an AttachPoint is exactly on it.
  bool OnJoints = false;
  /// Where child branches start, as fractions of the unperturbed axis.
  std::vector<double> ChildStarts;
};

struct BranchChain
{
  std::vector<ChainCylinder> Cylinders;
  int ParentCylinder = -1; ///< in the parent branch's chain
  std::vector<int> Children;
};

struct ChainPoint
{
  glm::dvec3 Position;
  double Arc;
  std::size_t Width; ///< joint index whose width applies
  bool IsJoint;      ///< a joint of the branch (not the AttachPoint or a moved start)
};

/// Joint-to-joint cylinders of `points`, skipping points that would give zero length.
std::vector<ChainCylinder> CylindersThrough(const std::vector<ChainPoint>& points,
  const std::vector<double>& widths,
  double minRadius)
{
  std::vector<ChainCylinder> cylinders;
  std::size_t from = 0;
  for (std::size_t i = 1; i < points.size(); ++i)
  {
    if (glm::distance(points[i].Position, points[from].Position) <= 0.0)
    {
      continue;
    }
    ChainCylinder c;
    c.Start = points[from].Position;
    c.End = points[i].Position;
    c.Radius = std::max(minRadius, 0.25 * (widths[points[from].Width] + widths[points[i].Width]));
    c.ArcStart = points[from].Arc;
    c.ArcEnd = points[i].Arc;
    c.OnJoints = points[from].IsJoint && points[i].IsJoint;
    cylinders.push_back(c);
    from = i;
  }
  return cylinders;
}

/// Parameter of the point of segment [a, b] closest to p, in [0, 1].
double ClosestParameter(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b)
{
  const glm::dvec3 ab = b - a;
  const double ll = glm::dot(ab, ab);
  return ll > 0.0 ? std::min(1.0, std::max(0.0, glm::dot(p - a, ab) / ll)) : 0.0;
}

/// The cylinder of `chain` whose [ArcStart, ArcEnd) holds `arc` (the last at the tip).
int CylinderAtArc(const BranchChain& chain, double arc)
{
  const int n = static_cast<int>(chain.Cylinders.size());
  for (int i = 0; i < n; ++i)
  {
    if (arc < chain.Cylinders[static_cast<std::size_t>(i)].ArcEnd)
    {
      return i;
    }
  }
  return n - 1;
}

double ArcLength(const std::vector<glm::dvec3>& joints)
{
  double length = 0.0;
  for (std::size_t i = 1; i < joints.size(); ++i)
  {
    length += glm::distance(joints[i], joints[i - 1]);
  }
  return length;
}

/// Where a child branch leaves its parent's chain.
struct ParentAttachment
{
  glm::dvec3 Position{ 0.0 };
  double ParentRadius = 0.0;
  glm::dvec3 ParentAxis{ 0.0 };
};

/// The points branch bi's cylinders run through: a stem's joints, or a child's start on its
/// parent's cylinder followed by its joints. Links a child into its parent's chain (parents
/// come first).
std::vector<ChainPoint> ChainPoints(const GeneratedTree& tree,
  std::size_t bi,
  std::vector<BranchChain>& chains,
  ParentAttachment& start)
{
  const GroundTruthBranch& b = tree.Branches[bi];
  BranchChain& chain = chains[bi];
  std::vector<double> arc(1, 0.0);
  for (std::size_t i = 1; i < b.Joints.size(); ++i)
  {
    arc.push_back(arc.back() + glm::distance(b.Joints[i], b.Joints[i - 1]));
  }

  std::vector<ChainPoint> points;
  if (b.Parent < 0)
  {
    for (std::size_t i = 0; i < b.Joints.size(); ++i)
    {
      points.push_back({ b.Joints[i], arc[i], i, true });
    }
    return points;
  }
  BranchChain& parentChain = chains[static_cast<std::size_t>(b.Parent)];
  const GroundTruthBranch& parent = tree.Branches[static_cast<std::size_t>(b.Parent)];
  chain.ParentCylinder = CylinderAtArc(parentChain, b.AttachParameter * ArcLength(parent.Joints));
  parentChain.Children.push_back(static_cast<int>(bi));
  ChainCylinder& pc = parentChain.Cylinders[static_cast<std::size_t>(chain.ParentCylinder)];
  const double u = ClosestParameter(b.AttachPoint, pc.Start, pc.End);
  pc.ChildStarts.push_back(u);
  // off the joints the AttachPoint is only near the written axis: start on the axis
  start.Position = pc.OnJoints ? b.AttachPoint : pc.Start + u * (pc.End - pc.Start);
  start.ParentRadius = pc.Radius;
  start.ParentAxis = glm::normalize(pc.End - pc.Start);

  points.push_back({ start.Position, 0.0, 0, false });
  if (b.Joints.size() == 1)
  {
    points.push_back({ b.Joints[0], 0.0, 0, true });
  }
  for (std::size_t i = 1; i < b.Joints.size(); ++i)
  {
    points.push_back({ b.Joints[i], arc[i], i, true });
  }
  return points;
}

/// Moves a child's first point off its parent's axis, towards the child, so it leaves its
/// parent's surface the way a scanned one would.
void OffsetChildStart(std::vector<ChainPoint>& points, const ParentAttachment& start, double factor)
{
  std::size_t next = 1;
  while (next + 1 < points.size() && glm::distance(points[next].Position, start.Position) <= 0.0)
  {
    ++next;
  }
  glm::dvec3 side = points[next].Position - start.Position;
  side -= glm::dot(side, start.ParentAxis) * start.ParentAxis;
  const double sideLength = glm::length(side);
  side = sideLength > 1e-12 ? side / sideLength : AnyPerpendicular(start.ParentAxis);
  points.front().Position = start.Position + factor * start.ParentRadius * side;
}

/// The stem's first cylinder continued below the scan, as an added cylinder.
void AddStemBase(std::vector<ChainCylinder>& cylinders, double rootWidth)
{
  const ChainCylinder& first = cylinders.front();
  const double below = 0.3 * rootWidth;
  ChainCylinder base;
  base.End = first.Start;
  base.Start = first.Start - below * glm::normalize(first.End - first.Start);
  base.Radius = first.Radius;
  base.Added = true;
  base.ArcStart = -below;
  base.ArcEnd = 0.0;
  cylinders.insert(cylinders.begin(), base);
}

/// Appends `cylinders` to the chain, splitting some inner ones in two (the second half an added
/// cylinder). Draws for every cylinder, split or not.
void AppendSplitCylinders(const std::vector<ChainCylinder>& cylinders,
  const QSMGeneratorOptions& options,
  Random& splitRng,
  BranchChain& chain)
{
  for (std::size_t i = 0; i < cylinders.size(); ++i)
  {
    const bool inner = i > 0 && i + 1 < cylinders.size();
    if (!splitRng.Chance(0.05) || !inner || !options.AddedCylinders || cylinders[i].Added)
    {
      chain.Cylinders.push_back(cylinders[i]);
      continue;
    }
    ChainCylinder first = cylinders[i], second = cylinders[i];
    first.End = second.Start = 0.5 * (cylinders[i].Start + cylinders[i].End);
    first.ArcEnd = second.ArcStart = 0.5 * (cylinders[i].ArcStart + cylinders[i].ArcEnd);
    first.OnJoints = second.OnJoints = false;
    second.Added = true;
    chain.Cylinders.push_back(first);
    chain.Cylinders.push_back(second);
  }
}

/// The chains of every branch, parents first, with child starts, splits and stem base.
std::vector<BranchChain> BuildChains(const GeneratedTree& tree,
  const QSMGeneratorOptions& options,
  std::uint32_t seed)
{
  const GroundTruthBranch& trunk = tree.Branches.front();
  const double rootWidth = trunk.Widths.front();
  // a radius must be positive even where the generator's widths reach zero
  const double minRadius = rootWidth > 0.0 ? 1e-3 * rootWidth : 1e-9;
  Random splitRng = StreamFor(seed, Stream::Split);
  Random offsetRng = StreamFor(seed, Stream::Offset);
  Random widerRng = StreamFor(seed, Stream::Wider);

  std::vector<BranchChain> chains(tree.Branches.size());
  for (std::size_t bi = 0; bi < tree.Branches.size(); ++bi)
  {
    const GroundTruthBranch& b = tree.Branches[bi];
    ParentAttachment start;
    std::vector<ChainPoint> points = ChainPoints(tree, bi, chains, start);

    // draw for every child whether asked or not: the options stay independent
    const bool offset = offsetRng.Chance(0.3);
    const double offsetFactor = offsetRng.Uniform(0.3, 1.3);
    const bool wider = widerRng.Chance(0.1);
    const double widerFactor = widerRng.Uniform(1.2, 1.5);
    if (b.Parent >= 0 && options.OffsetChildren && offset)
    {
      OffsetChildStart(points, start, offsetFactor);
    }

    std::vector<ChainCylinder> cylinders = CylindersThrough(points, b.Widths, minRadius);
    if (cylinders.empty())
    {
      // every point coincides: keep the branch with a tiny cylinder along its tangent
      ChainCylinder c;
      c.Start = points.front().Position;
      c.End = c.Start + 1e-6 * std::max(rootWidth, 1e-3) * b.Tangents.front();
      c.Radius = std::max(minRadius, 0.5 * b.Widths.front());
      cylinders.push_back(c);
    }
    if (b.Parent >= 0 && options.WiderChildren && wider)
    {
      cylinders.front().Radius = widerFactor * start.ParentRadius;
    }
    if (b.Parent < 0 && options.StemBaseBelowScan)
    {
      AddStemBase(cylinders, rootWidth);
    }
    AppendSplitCylinders(cylinders, options, splitRng, chains[bi]);
  }
  return chains;
}

/// Move every inner joint of every chain apart or together (see the header).
void AddGapsAndOverlaps(std::vector<BranchChain>& chains, std::uint32_t seed)
{
  Random rng = StreamFor(seed, Stream::Gaps);
  for (BranchChain& chain : chains)
  {
    std::vector<ChainCylinder>& cylinders = chain.Cylinders;
    std::vector<double> lengths;
    std::vector<glm::dvec3> axes;
    for (const ChainCylinder& c : cylinders)
    {
      lengths.push_back(glm::distance(c.Start, c.End));
      axes.push_back((c.End - c.Start) / lengths.back());
    }
    for (std::size_t i = 1; i < cylinders.size(); ++i)
    {
      const double shorter = std::min(lengths[i - 1], lengths[i]);
      double shift = 0.5 * rng.Uniform(0.01, 0.08) * shorter;
      const bool gap = rng.Chance(0.5);
      // a gap must not uncover a child's start near this joint
      const double endLimit = 1.0 - shift / lengths[i - 1], startLimit = shift / lengths[i];
      const auto& before = cylinders[i - 1].ChildStarts;
      const auto& after = cylinders[i].ChildStarts;
      const bool uncovers =
        std::any_of(before.begin(), before.end(), [&](double u) { return u >= endLimit; }) ||
        std::any_of(after.begin(), after.end(), [&](double u) { return u <= startLimit; });
      if (!gap || uncovers)
      {
        shift = -shift;
      }
      cylinders[i - 1].End -= shift * axes[i - 1];
      cylinders[i].Start += shift * axes[i];
    }
  }
}

/// Append the shortest text that reads back as exactly `v`.
void AppendNumber(std::string& text, double v)
{
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  text.append(buf, r.ptr);
}

void AppendInteger(std::string& text, long long v)
{
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  text.append(buf, r.ptr);
}

long long FirstId(QSMWriteFormat format)
{
  return format == QSMWriteFormat::SimpleForest ? 0 : 1;
}

} // namespace

GeneratedQSM GenerateQSM(const TreeGeneratorOptions& treeOptions,
  const QSMGeneratorOptions& options)
{
  GeneratedQSM qsm;
  qsm.Tree = GenerateTree(treeOptions);
  qsm.Seed = treeOptions.Seed;
  std::vector<BranchChain> chains = BuildChains(qsm.Tree, options, qsm.Seed);
  if (options.GapsAndOverlaps)
  {
    AddGapsAndOverlaps(chains, qsm.Seed);
  }

  const long long firstId = FirstId(options.Format);
  const long long noneId = firstId - 1;
  qsm.BranchFirstCylinder.assign(chains.size(), -1);
  qsm.BranchParentCylinder.assign(chains.size(), -1);
  std::vector<int> pending; // branches still to write, as a stack: each tree's stem in turn
  for (std::size_t b = qsm.Tree.Branches.size(); b-- > 0;)
  {
    if (qsm.Tree.Branches[b].Parent < 0)
    {
      pending.push_back(static_cast<int>(b));
    }
  }
  while (!pending.empty())
  {
    const int bi = pending.back();
    pending.pop_back();
    const BranchChain& chain = chains[static_cast<std::size_t>(bi)];
    const int first = static_cast<int>(qsm.Cylinders.size());
    qsm.BranchFirstCylinder[static_cast<std::size_t>(bi)] = first;
    if (chain.ParentCylinder >= 0)
    {
      const int parentBranch = qsm.Tree.Branches[static_cast<std::size_t>(bi)].Parent;
      qsm.BranchParentCylinder[static_cast<std::size_t>(bi)] =
        qsm.BranchFirstCylinder[static_cast<std::size_t>(parentBranch)] + chain.ParentCylinder;
    }
    for (std::size_t k = 0; k < chain.Cylinders.size(); ++k)
    {
      const ChainCylinder& c = chain.Cylinders[k];
      QSMGroundTruthCylinder out;
      out.Id = firstId + static_cast<long long>(qsm.Cylinders.size());
      const int parentIndex = k > 0 ? first + static_cast<int>(k) - 1
                                    : qsm.BranchParentCylinder[static_cast<std::size_t>(bi)];
      out.Parent = parentIndex < 0 ? noneId : firstId + parentIndex;
      out.Branch = bi;
      out.PositionInBranch = static_cast<int>(k);
      out.Start = options.Scale * c.Start + options.Offset;
      out.End = options.Scale * c.End + options.Offset;
      out.Radius = options.Scale * c.Radius;
      out.Length = options.Scale * glm::distance(c.Start, c.End);
      out.Axis = glm::normalize(c.End - c.Start);
      out.Added = c.Added;
      qsm.Volume += Pi * out.Radius * out.Radius * out.Length;
      qsm.TotalLength += out.Length;
      qsm.Cylinders.push_back(out);
    }
    // children by parent cylinder, then branch index; reversed onto the stack
    std::vector<int> children = chain.Children;
    std::stable_sort(children.begin(),
      children.end(),
      [&](int a, int b)
      {
        return chains[static_cast<std::size_t>(a)].ParentCylinder <
          chains[static_cast<std::size_t>(b)].ParentCylinder;
      });
    pending.insert(pending.end(), children.rbegin(), children.rend());
  }
  return qsm;
}

namespace
{
/// Per cylinder, the columns that follow from the whole table: the next cylinder of the same
/// branch (extension), the length of it and everything it carries (growth length), and the
/// reverse branch order (1 at the tips).
struct CylinderTopology
{
  std::vector<long long> Extension;
  std::vector<double> GrowthLength;
  std::vector<int> ReverseOrder;
};

CylinderTopology ComputeTopology(const std::vector<QSMGroundTruthCylinder>& cylinders,
  long long firstId)
{
  const std::size_t n = cylinders.size();
  const long long noneId = firstId - 1;
  CylinderTopology t;
  t.Extension.assign(n, noneId);
  t.GrowthLength.assign(n, 0.0);
  t.ReverseOrder.assign(n, 1);
  // children come after their parents: one backward pass sums up the tree
  for (std::size_t i = n; i-- > 0;)
  {
    const QSMGroundTruthCylinder& c = cylinders[i];
    t.GrowthLength[i] += c.Length;
    if (c.Parent == noneId)
    {
      continue;
    }
    const auto p = static_cast<std::size_t>(c.Parent - firstId);
    t.GrowthLength[p] += t.GrowthLength[i];
    const bool continuation = cylinders[p].Branch == c.Branch;
    if (continuation)
    {
      t.Extension[p] = firstId + static_cast<long long>(i);
    }
    t.ReverseOrder[p] = std::max(t.ReverseOrder[p], t.ReverseOrder[i] + (continuation ? 0 : 1));
  }
  return t;
}

/// The order the rows are written in: the cylinders' own, or shuffled where asked (never for
/// TreeQSM text, whose ids are row numbers).
std::vector<std::size_t> RowOrder(const GeneratedQSM& qsm, const QSMGeneratorOptions& options)
{
  const std::size_t n = qsm.Cylinders.size();
  std::vector<std::size_t> rows(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    rows[i] = i;
  }
  if (options.ShuffleRows && options.Format != QSMWriteFormat::TreeQSMText)
  {
    Random rng = StreamFor(qsm.Seed, Stream::Shuffle);
    for (std::size_t i = n; i > 1; --i)
    {
      std::swap(
        rows[i - 1], rows[static_cast<std::size_t>(rng.Integer(0, static_cast<int>(i - 1)))]);
    }
  }
  return rows;
}

/// The values a format's row can hold, per cylinder (BranchOrder: the branch's level).
using Field = qsm::Column;

/// A format's header line ("" for none), separator and columns.
struct RowLayout
{
  const char* Header;
  char Separator;
  std::vector<Field> Columns;
};

const RowLayout& LayoutOf(QSMWriteFormat format)
{
  using F = Field;
  // A row a format, kept as a table.
  // clang-format off
  static const RowLayout simpleForest{ " ID, parentID, startX, startY, startZ, endX, endY, endZ, "
                                       "radius, length, growthLength, averagePointDistance,"
                                       "segmentID, parentSegmentID, branchOrder, "
                                       "reverseBranchOrder, branchID\n",
    ',',
    { F::Id, F::Parent, F::StartX, F::StartY, F::StartZ, F::EndX, F::EndY, F::EndZ, F::Radius,
      F::Length, F::GrowthLength, F::PointDistance, F::Branch, F::ParentBranch,
      F::BranchOrder, F::ReverseOrder, F::Branch } };
  static const RowLayout aRchi{ "startX,startY,startZ,endX,endY,endZ,cyl_ID,parent_ID,"
                                "extension_ID,radius_cyl,length,volume,axis_ID,segment_ID,"
                                "node_ID,branching_order\n",
    ',',
    { F::StartX, F::StartY, F::StartZ, F::EndX, F::EndY, F::EndZ, F::Id, F::Parent, F::Extension,
      F::Radius, F::Length, F::Volume, F::BranchNumber, F::BranchNumber, F::Zero,
      F::BranchOrder } };
  // mad (0) and SurfCov (1) of a perfect fit, where TreeQSM 2.4 writes them
  static const RowLayout treeQSM{ "", '\t',
    { F::Radius, F::Length, F::StartX, F::StartY, F::StartZ, F::AxisX, F::AxisY, F::AxisZ,
      F::Parent, F::Extension, F::BranchNumber, F::BranchOrder, F::PositionInBranch, F::Zero,
      F::One, F::Added } };
  // clang-format on
  switch (format)
  {
    case QSMWriteFormat::SimpleForest:
      return simpleForest;
    case QSMWriteFormat::ARchi:
      return aRchi;
    case QSMWriteFormat::TreeQSMText:
      break;
  }
  return treeQSM;
}

/// Appends cylinder `i`'s `field`: integers as integers, lengths as numbers.
void AppendField(std::string& text,
  Field field,
  const GeneratedQSM& qsm,
  const QSMGeneratorOptions& options,
  const CylinderTopology& topology,
  std::size_t i)
{
  const QSMGroundTruthCylinder& c = qsm.Cylinders[i];
  const GroundTruthBranch& b = qsm.Tree.Branches[static_cast<std::size_t>(c.Branch)];
  switch (field)
  {
    case Field::Id:
      return AppendInteger(text, c.Id);
    case Field::Parent:
      return AppendInteger(text, c.Parent);
    case Field::StartX:
      return AppendNumber(text, c.Start.x);
    case Field::StartY:
      return AppendNumber(text, c.Start.y);
    case Field::StartZ:
      return AppendNumber(text, c.Start.z);
    case Field::EndX:
      return AppendNumber(text, c.End.x);
    case Field::EndY:
      return AppendNumber(text, c.End.y);
    case Field::EndZ:
      return AppendNumber(text, c.End.z);
    case Field::AxisX:
      return AppendNumber(text, c.Axis.x);
    case Field::AxisY:
      return AppendNumber(text, c.Axis.y);
    case Field::AxisZ:
      return AppendNumber(text, c.Axis.z);
    case Field::Radius:
      return AppendNumber(text, c.Radius);
    case Field::Length:
      return AppendNumber(text, c.Length);
    case Field::Volume:
      return AppendNumber(text, Pi * c.Radius * c.Radius * c.Length);
    case Field::GrowthLength:
      return AppendNumber(text, topology.GrowthLength[i]);
    case Field::PointDistance:
      return AppendNumber(text, 0.001 * options.Scale);
    case Field::Branch:
      return AppendInteger(text, c.Branch);
    case Field::BranchNumber:
      return AppendInteger(text, c.Branch + 1);
    case Field::ParentBranch:
      return AppendInteger(text, b.Parent);
    case Field::BranchOrder:
      return AppendInteger(text, b.Level);
    case Field::ReverseOrder:
      return AppendInteger(text, topology.ReverseOrder[i]);
    case Field::Extension:
      return AppendInteger(text, topology.Extension[i]);
    case Field::PositionInBranch:
      return AppendInteger(text, c.PositionInBranch + 1);
    case Field::Added:
      return AppendInteger(text, c.Added ? 1 : 0);
    case Field::Zero:
      return AppendInteger(text, 0);
    case Field::One:
      return AppendInteger(text, 1);
  }
}
} // namespace

std::string QSMText(const GeneratedQSM& qsm, const QSMGeneratorOptions& options)
{
  const CylinderTopology topology = ComputeTopology(qsm.Cylinders, FirstId(options.Format));
  const std::vector<std::size_t> rows = RowOrder(qsm, options);
  const RowLayout& layout = LayoutOf(options.Format);
  std::string text;
  text.reserve(256 * (qsm.Cylinders.size() + 1));
  text += layout.Header;
  for (const std::size_t i : rows)
  {
    for (std::size_t k = 0; k < layout.Columns.size(); ++k)
    {
      AppendField(text, layout.Columns[k], qsm, options, topology, i);
      text.push_back(k + 1 < layout.Columns.size() ? layout.Separator : '\n');
    }
  }
  return text;
}

bool WriteQSMFile(const GeneratedQSM& qsm,
  const QSMGeneratorOptions& options,
  const std::string& path,
  std::string& error)
{
  std::ofstream out(path, std::ios::binary);
  if (!out)
  {
    error = "cannot open '" + path + "' for writing";
    return false;
  }
  const std::string text = QSMText(qsm, options);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out)
  {
    error = "error while writing '" + path + "'";
    return false;
  }
  return true;
}

std::string QSMTruthJson(const GeneratedQSM& qsm)
{
  const auto point = [](const glm::dvec3& p) { return nlohmann::json::array({ p.x, p.y, p.z }); };
  const long long noneId = qsm.Cylinders.empty() ? -1 : qsm.Cylinders.front().Parent;
  nlohmann::json cylinders = nlohmann::json::array();
  for (const QSMGroundTruthCylinder& c : qsm.Cylinders)
  {
    cylinders.push_back({ { "id", c.Id },
      { "parent", c.Parent },
      { "branch", c.Branch },
      { "positionInBranch", c.PositionInBranch },
      { "radius", c.Radius },
      { "length", c.Length },
      { "start", point(c.Start) },
      { "end", point(c.End) },
      { "axis", point(c.Axis) },
      { "added", c.Added } });
  }
  nlohmann::json branches = nlohmann::json::array();
  for (std::size_t i = 0; i < qsm.Tree.Branches.size(); ++i)
  {
    const int first = qsm.BranchFirstCylinder[i];
    const int parent = qsm.BranchParentCylinder[i];
    branches.push_back({ { "level", qsm.Tree.Branches[i].Level },
      { "parent", qsm.Tree.Branches[i].Parent },
      { "firstCylinderId", qsm.Cylinders[static_cast<std::size_t>(first)].Id },
      { "parentCylinderId",
        parent < 0 ? noneId : qsm.Cylinders[static_cast<std::size_t>(parent)].Id } });
  }
  nlohmann::json truth = { { "cylinders", std::move(cylinders) },
    { "branches", std::move(branches) },
    { "volume", qsm.Volume },
    { "totalLength", qsm.TotalLength } };
  return truth.dump(1);
}

} // namespace treeremodel
