// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file TestQSMGenerator.cxx
 * @brief The QSM writer's cylinders against the generated tree, and its text read back.
 *
 * The text is parsed with plain strtod, independently of the project's QSM reader.
 */
#include "QSMGenerator.h"

#include <glm/geometric.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>

using namespace treeremodel;

namespace
{

constexpr double Pi = 3.14159265358979323846;
const QSMWriteFormat AllFormats[] = { QSMWriteFormat::SimpleForest,
  QSMWriteFormat::ARchi,
  QSMWriteFormat::TreeQSMText };

TreeGeneratorOptions SmallTree(std::uint32_t seed = 5)
{
  TreeGeneratorOptions o;
  o.Seed = seed;
  o.Levels = 4;
  o.ChildrenPerBranch = { 6, 3, 2 };
  return o;
}

QSMGeneratorOptions Everything(QSMWriteFormat format)
{
  QSMGeneratorOptions o;
  o.Format = format;
  o.GapsAndOverlaps = o.WiderChildren = o.OffsetChildren = o.AddedCylinders = true;
  o.StemBaseBelowScan = true;
  return o;
}

long long FirstId(QSMWriteFormat format)
{
  return format == QSMWriteFormat::SimpleForest ? 0 : 1;
}

std::vector<std::string> Lines(const std::string& text)
{
  std::vector<std::string> lines;
  std::size_t pos = 0;
  while (pos < text.size())
  {
    const std::size_t end = text.find('\n', pos);
    EXPECT_NE(end, std::string::npos) << "every line ends in \\n";
    if (end == std::string::npos)
    {
      break;
    }
    lines.push_back(text.substr(pos, end - pos));
    pos = end + 1;
  }
  return lines;
}

/// The text's numeric rows (header checked and dropped), each field read with strtod.
std::vector<std::vector<double>> ParseRows(const std::string& text, QSMWriteFormat format)
{
  std::vector<std::string> lines = Lines(text);
  const char separator = format == QSMWriteFormat::TreeQSMText ? '\t' : ',';
  const std::size_t columns = format == QSMWriteFormat::SimpleForest ? 17 : 16;
  if (format == QSMWriteFormat::SimpleForest)
  {
    EXPECT_EQ(lines.at(0),
      " ID, parentID, startX, startY, startZ, endX, endY, endZ, radius, length, growthLength, "
      "averagePointDistance,segmentID, parentSegmentID, branchOrder, reverseBranchOrder, "
      "branchID");
    lines.erase(lines.begin());
  }
  else if (format == QSMWriteFormat::ARchi)
  {
    EXPECT_EQ(lines.at(0),
      "startX,startY,startZ,endX,endY,endZ,cyl_ID,parent_ID,extension_ID,radius_cyl,length,"
      "volume,axis_ID,segment_ID,node_ID,branching_order");
    lines.erase(lines.begin());
  }
  std::vector<std::vector<double>> rows;
  for (const std::string& line : lines)
  {
    std::vector<double> row;
    const char* p = line.c_str();
    for (;;)
    {
      char* end = nullptr;
      row.push_back(std::strtod(p, &end));
      EXPECT_NE(end, p) << "a number in: " << line;
      if (*end == '\0')
      {
        break;
      }
      EXPECT_EQ(*end, separator) << line;
      p = end + 1;
    }
    EXPECT_EQ(row.size(), columns) << line;
    rows.push_back(row);
  }
  return rows;
}

/// Column of the cylinder id in a parsed row (TreeQSM: the row number itself).
long long RowId(const std::vector<double>& row, QSMWriteFormat format, std::size_t rowIndex)
{
  switch (format)
  {
    case QSMWriteFormat::SimpleForest:
      return static_cast<long long>(row[0]);
    case QSMWriteFormat::ARchi:
      return static_cast<long long>(row[6]);
    case QSMWriteFormat::TreeQSMText:
    default:
      return static_cast<long long>(rowIndex) + 1;
  }
}

double DistanceToSegment(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b)
{
  const glm::dvec3 ab = b - a;
  const double ll = glm::dot(ab, ab);
  const double t = ll > 0.0 ? std::clamp(glm::dot(p - a, ab) / ll, 0.0, 1.0) : 0.0;
  return glm::distance(p, a + t * ab);
}

double DistanceToLine(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b)
{
  const glm::dvec3 axis = glm::normalize(b - a);
  const glm::dvec3 d = p - a;
  return glm::length(d - glm::dot(d, axis) * axis);
}

const QSMGroundTruthCylinder& ParentOf(const GeneratedQSM& qsm, const QSMGroundTruthCylinder& c)
{
  return qsm.Cylinders.at(static_cast<std::size_t>(c.Parent - (qsm.Cylinders.front().Id)));
}

/// Next cylinder of the same branch, or nullptr at the tip.
const QSMGroundTruthCylinder* NextInBranch(const GeneratedQSM& qsm, std::size_t index)
{
  const QSMGroundTruthCylinder& c = qsm.Cylinders[index];
  for (std::size_t j = index + 1; j < qsm.Cylinders.size(); ++j)
  {
    if (qsm.Cylinders[j].Branch == c.Branch &&
      qsm.Cylinders[j].PositionInBranch == c.PositionInBranch + 1)
    {
      return &qsm.Cylinders[j];
    }
  }
  return nullptr;
}

} // namespace

TEST(QSMGenerator, IdsAndParentsInOrder)
{
  for (const QSMWriteFormat format : AllFormats)
  {
    const GeneratedQSM qsm = GenerateQSM(SmallTree(), Everything(format));
    const long long first = FirstId(format);
    ASSERT_GT(qsm.Cylinders.size(), 100u);
    ASSERT_EQ(qsm.BranchFirstCylinder.size(), qsm.Tree.Branches.size());
    ASSERT_EQ(qsm.BranchParentCylinder.size(), qsm.Tree.Branches.size());
    EXPECT_EQ(qsm.Cylinders[0].Parent, first - 1) << "the root's none value";
    std::vector<int> seen(qsm.Tree.Branches.size(), 0);
    for (std::size_t i = 0; i < qsm.Cylinders.size(); ++i)
    {
      const QSMGroundTruthCylinder& c = qsm.Cylinders[i];
      EXPECT_EQ(c.Id, first + static_cast<long long>(i));
      EXPECT_GT(c.Radius, 0.0);
      EXPECT_GT(c.Length, 0.0);
      ASSERT_GE(c.Branch, 0);
      ASSERT_LT(static_cast<std::size_t>(c.Branch), seen.size());
      EXPECT_EQ(c.PositionInBranch, seen[static_cast<std::size_t>(c.Branch)]++);
      if (i == 0)
      {
        continue;
      }
      ASSERT_GE(c.Parent, first) << "only the root has no parent";
      ASSERT_LT(c.Parent, c.Id) << "parents come first";
      const QSMGroundTruthCylinder& p = ParentOf(qsm, c);
      if (c.PositionInBranch > 0)
      {
        EXPECT_EQ(p.Branch, c.Branch);
        EXPECT_EQ(p.PositionInBranch, c.PositionInBranch - 1);
      }
      else
      {
        const int bi = c.Branch;
        EXPECT_EQ(p.Branch, qsm.Tree.Branches[static_cast<std::size_t>(bi)].Parent);
        EXPECT_EQ(qsm.BranchFirstCylinder[static_cast<std::size_t>(bi)], static_cast<int>(i));
        EXPECT_EQ(
          qsm.BranchParentCylinder[static_cast<std::size_t>(bi)], static_cast<int>(p.Id - first));
      }
    }
    EXPECT_EQ(qsm.BranchFirstCylinder[0], 0);
    EXPECT_EQ(qsm.BranchParentCylinder[0], -1);
    for (const int n : seen)
    {
      EXPECT_GT(n, 0) << "every branch has cylinders";
    }
  }
}

TEST(QSMGenerator, PlainCylindersFollowTheJoints)
{
  for (const std::uint32_t seed : { 1u, 2u, 9u })
  {
    QSMGeneratorOptions options;
    const GeneratedQSM qsm = GenerateQSM(SmallTree(seed), options);
    const GeneratedTree& tree = qsm.Tree;
    const double minRadius = 1e-3 * tree.Branches[0].Widths[0];
    std::size_t expected = 0;
    for (const auto& b : tree.Branches)
    {
      expected += std::max<std::size_t>(1, b.Joints.size() - 1);
    }
    ASSERT_EQ(qsm.Cylinders.size(), expected);
    for (std::size_t i = 0; i < qsm.Cylinders.size(); ++i)
    {
      const QSMGroundTruthCylinder& c = qsm.Cylinders[i];
      const GroundTruthBranch& b = tree.Branches[static_cast<std::size_t>(c.Branch)];
      const std::size_t k = static_cast<std::size_t>(c.PositionInBranch);
      ASSERT_LT(k + 1, b.Joints.size());
      EXPECT_FALSE(c.Added);
      EXPECT_EQ(c.End, b.Joints[k + 1]);
      EXPECT_EQ(c.Radius, std::max(minRadius, (b.Widths[k] + b.Widths[k + 1]) / 4.0));
      EXPECT_NEAR(c.Length, glm::distance(c.Start, c.End), 1e-15);
      EXPECT_NEAR(glm::length(c.Axis), 1.0, 1e-12);
      if (k > 0)
      {
        EXPECT_EQ(c.Start, qsm.Cylinders[i - 1].End) << "consecutive cylinders share the joint";
      }
      else if (b.Parent < 0)
      {
        EXPECT_EQ(c.Start, b.Joints[0]);
      }
    }
  }
}

TEST(QSMGenerator, ChildrenStartOnTheirParentCylinder)
{
  QSMGeneratorOptions options = Everything(QSMWriteFormat::SimpleForest);
  options.OffsetChildren = false;
  for (const std::uint32_t seed : { 1u, 3u, 5u, 7u })
  {
    const GeneratedQSM qsm = GenerateQSM(SmallTree(seed), options);
    std::size_t exact = 0;
    for (std::size_t bi = 1; bi < qsm.Tree.Branches.size(); ++bi)
    {
      const GroundTruthBranch& b = qsm.Tree.Branches[bi];
      const QSMGroundTruthCylinder& first =
        qsm.Cylinders[static_cast<std::size_t>(qsm.BranchFirstCylinder[bi])];
      const QSMGroundTruthCylinder& parent =
        qsm.Cylinders[static_cast<std::size_t>(qsm.BranchParentCylinder[bi])];
      EXPECT_EQ(parent.Id, first.Parent);
      EXPECT_LT(DistanceToSegment(first.Start, parent.Start, parent.End), 1e-9) << "branch " << bi;
      // parent cylinders from joint to joint hold the AttachPoint itself
      const GroundTruthBranch& pb = qsm.Tree.Branches[static_cast<std::size_t>(b.Parent)];
      const bool onJoints = pb.Parent < 0 ? !parent.Added : parent.PositionInBranch > 0;
      const QSMGroundTruthCylinder* next =
        NextInBranch(qsm, static_cast<std::size_t>(qsm.BranchParentCylinder[bi]));
      const bool split = parent.Added || (next && next->Added);
      if (onJoints && !split)
      {
        EXPECT_LT(DistanceToSegment(b.AttachPoint, parent.Start, parent.End), 1e-9);
        EXPECT_EQ(first.Start, b.AttachPoint);
        ++exact;
      }
      else
      {
        EXPECT_LT(glm::distance(first.Start, b.AttachPoint), 0.1 * pb.Widths[0]);
      }
    }
    EXPECT_GT(exact, qsm.Tree.Branches.size() / 2);
  }
}

TEST(QSMGenerator, GapsAndOverlapsStayWithinTenPercent)
{
  QSMGeneratorOptions options = Everything(QSMWriteFormat::TreeQSMText);
  const GeneratedQSM qsm = GenerateQSM(SmallTree(), options);
  std::size_t gaps = 0, overlaps = 0;
  for (std::size_t i = 0; i < qsm.Cylinders.size(); ++i)
  {
    const QSMGroundTruthCylinder& c = qsm.Cylinders[i];
    if (c.PositionInBranch == 0)
    {
      continue;
    }
    const QSMGroundTruthCylinder& p = ParentOf(qsm, c);
    const double apart = glm::distance(p.End, c.Start);
    EXPECT_LE(apart, 0.1 * std::min(p.Length, c.Length));
    EXPECT_GT(apart, 0.0) << "every inner joint moves";
    // the joint moved along the branch: projected on the parent's axis, forward is an overlap
    (glm::dot(c.Start - p.End, p.Axis) > 0.0 ? gaps : overlaps)++;
  }
  EXPECT_GT(gaps, qsm.Cylinders.size() / 5);
  EXPECT_GT(overlaps, qsm.Cylinders.size() / 5);
}

TEST(QSMGenerator, OffsetAndWiderChildren)
{
  QSMGeneratorOptions options;
  options.OffsetChildren = options.WiderChildren = true;
  const GeneratedQSM qsm = GenerateQSM(SmallTree(2), options);
  const std::size_t children = qsm.Tree.Branches.size() - 1;
  std::size_t offset = 0, wider = 0;
  for (std::size_t bi = 1; bi < qsm.Tree.Branches.size(); ++bi)
  {
    const QSMGroundTruthCylinder& first =
      qsm.Cylinders[static_cast<std::size_t>(qsm.BranchFirstCylinder[bi])];
    const QSMGroundTruthCylinder& parent =
      qsm.Cylinders[static_cast<std::size_t>(qsm.BranchParentCylinder[bi])];
    const double off = DistanceToLine(first.Start, parent.Start, parent.End);
    if (off > 1e-9)
    {
      ++offset;
      EXPECT_GE(off, 0.3 * parent.Radius * (1 - 1e-9));
      EXPECT_LE(off, 1.3 * parent.Radius * (1 + 1e-9));
      // perpendicular: still within the parent cylinder's length
      const double along = glm::dot(first.Start - parent.Start, parent.Axis);
      EXPECT_GE(along, -1e-9);
      EXPECT_LE(along, parent.Length + 1e-9);
    }
    const double ratio = first.Radius / parent.Radius;
    if (ratio >= 1.2 - 1e-12)
    {
      ++wider;
      EXPECT_LE(ratio, 1.5 + 1e-12);
    }
  }
  EXPECT_GT(offset, children / 6);
  EXPECT_LT(offset, children / 2);
  EXPECT_GT(wider, 0u);
  EXPECT_LT(wider, children / 4);
}

TEST(QSMGenerator, AddedCylindersAndStemBase)
{
  QSMGeneratorOptions options;
  options.Format = QSMWriteFormat::TreeQSMText;
  options.AddedCylinders = options.StemBaseBelowScan = true;
  const GeneratedQSM qsm = GenerateQSM(SmallTree(), options);
  const GroundTruthBranch& trunk = qsm.Tree.Branches[0];

  const QSMGroundTruthCylinder& base = qsm.Cylinders[0];
  EXPECT_TRUE(base.Added);
  EXPECT_EQ(base.End, trunk.Joints[0]);
  EXPECT_NEAR(base.Length, 0.3 * trunk.Widths[0], 1e-12);
  EXPECT_LT(glm::dot(base.Start - trunk.Joints[0], trunk.Joints[1] - trunk.Joints[0]), 0.0)
    << "below the trunk base";
  EXPECT_EQ(qsm.Cylinders[1].Start, trunk.Joints[0]);

  std::size_t added = 0;
  for (std::size_t i = 1; i < qsm.Cylinders.size(); ++i)
  {
    const QSMGroundTruthCylinder& c = qsm.Cylinders[i];
    if (!c.Added)
    {
      continue;
    }
    ++added;
    const QSMGroundTruthCylinder& p = ParentOf(qsm, c);
    ASSERT_EQ(p.Branch, c.Branch) << "a split half continues its branch";
    EXPECT_FALSE(p.Added);
    EXPECT_EQ(p.End, c.Start);
    EXPECT_EQ(p.Radius, c.Radius);
    EXPECT_NEAR(p.Length, c.Length, 1e-12);
    EXPECT_NEAR(glm::dot(p.Axis, c.Axis), 1.0, 1e-12) << "halves of one cylinder";
    EXPECT_NE(NextInBranch(qsm, i), nullptr) << "never the last of a branch";
  }
  EXPECT_GT(added, 3u);
  EXPECT_LT(added, qsm.Cylinders.size() / 8);

  // only TreeQSM writes the flag
  const auto rows = ParseRows(QSMText(qsm, options), options.Format);
  ASSERT_EQ(rows.size(), qsm.Cylinders.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    EXPECT_EQ(rows[i][15], qsm.Cylinders[i].Added ? 1.0 : 0.0);
  }
}

TEST(QSMGenerator, TextRoundTripsTheGroundTruth)
{
  for (const QSMWriteFormat format : AllFormats)
  {
    const QSMGeneratorOptions options = Everything(format);
    const GeneratedQSM qsm = GenerateQSM(SmallTree(), options);
    const auto rows = ParseRows(QSMText(qsm, options), format);
    ASSERT_EQ(rows.size(), qsm.Cylinders.size());
    double volume = 0.0, length = 0.0;
    for (std::size_t i = 0; i < rows.size(); ++i)
    {
      const std::vector<double>& r = rows[i];
      const QSMGroundTruthCylinder& c = qsm.Cylinders[i];
      ASSERT_EQ(RowId(r, format, i), c.Id);
      const GroundTruthBranch& b = qsm.Tree.Branches[static_cast<std::size_t>(c.Branch)];
      const QSMGroundTruthCylinder* next = NextInBranch(qsm, i);
      const double extension = next ? static_cast<double>(next->Id) : 0.0;
      double radius = 0.0, cylinderLength = 0.0;
      switch (format)
      {
        case QSMWriteFormat::SimpleForest:
          EXPECT_EQ(r[1], static_cast<double>(c.Parent));
          EXPECT_EQ(glm::dvec3(r[2], r[3], r[4]), c.Start);
          EXPECT_EQ(glm::dvec3(r[5], r[6], r[7]), c.End);
          radius = r[8];
          cylinderLength = r[9];
          EXPECT_GE(r[10], r[9]) << "growth length includes the cylinder";
          EXPECT_EQ(r[12], c.Branch);
          EXPECT_EQ(r[13], b.Parent);
          EXPECT_EQ(r[14], b.Level);
          EXPECT_GE(r[15], 1.0);
          EXPECT_EQ(r[16], c.Branch);
          break;
        case QSMWriteFormat::ARchi:
          EXPECT_EQ(glm::dvec3(r[0], r[1], r[2]), c.Start);
          EXPECT_EQ(glm::dvec3(r[3], r[4], r[5]), c.End);
          EXPECT_EQ(r[7], static_cast<double>(c.Parent));
          EXPECT_EQ(r[8], extension);
          radius = r[9];
          cylinderLength = r[10];
          EXPECT_NEAR(r[11], Pi * radius * radius * cylinderLength, 1e-15);
          EXPECT_EQ(r[12], c.Branch + 1);
          EXPECT_EQ(r[13], c.Branch + 1);
          EXPECT_EQ(r[14], 0.0);
          EXPECT_EQ(r[15], b.Level);
          break;
        case QSMWriteFormat::TreeQSMText:
          radius = r[0];
          cylinderLength = r[1];
          EXPECT_EQ(glm::dvec3(r[2], r[3], r[4]), c.Start);
          EXPECT_EQ(glm::dvec3(r[5], r[6], r[7]), c.Axis);
          EXPECT_LT(glm::distance(c.Start + cylinderLength * c.Axis, c.End), 1e-12);
          EXPECT_EQ(r[8], static_cast<double>(c.Parent));
          EXPECT_EQ(r[9], extension) << "the next cylinder of the branch";
          EXPECT_EQ(r[10], c.Branch + 1);
          EXPECT_EQ(r[11], b.Level);
          EXPECT_EQ(r[12], c.PositionInBranch + 1);
          EXPECT_EQ(r[13], 0.0) << "mad";
          EXPECT_EQ(r[14], 1.0) << "SurfCov";
          EXPECT_EQ(r[15], c.Added ? 1.0 : 0.0);
          break;
      }
      EXPECT_EQ(radius, c.Radius);
      EXPECT_EQ(cylinderLength, c.Length);
      volume += Pi * radius * radius * cylinderLength;
      length += cylinderLength;
    }
    EXPECT_NEAR(volume, qsm.Volume, 1e-12 * qsm.Volume);
    EXPECT_NEAR(length, qsm.TotalLength, 1e-12 * qsm.TotalLength);
    EXPECT_GT(qsm.Volume, 0.0);
  }
}

TEST(QSMGenerator, SimpleForestGrowthLengthAndReverseOrder)
{
  QSMGeneratorOptions options;
  const GeneratedQSM qsm = GenerateQSM(SmallTree(), options);
  const auto rows = ParseRows(QSMText(qsm, options), options.Format);
  ASSERT_EQ(rows.size(), qsm.Cylinders.size());
  EXPECT_NEAR(rows[0][10], qsm.TotalLength, 1e-12 * qsm.TotalLength) << "the root carries all";
  EXPECT_EQ(rows[0][15], 4.0) << "four levels below the root";
  // growth length: own length plus the children's growth lengths
  std::vector<double> children(rows.size(), 0.0);
  for (std::size_t i = 1; i < rows.size(); ++i)
  {
    children[static_cast<std::size_t>(rows[i][1])] += rows[i][10];
  }
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    EXPECT_NEAR(rows[i][10], rows[i][9] + children[i], 1e-12 * rows[0][10]);
    EXPECT_EQ(rows[i][11], 0.001);
  }
}

TEST(QSMGenerator, OffsetAndScale)
{
  for (const QSMWriteFormat format : AllFormats)
  {
    const QSMGeneratorOptions plain = Everything(format);
    QSMGeneratorOptions moved = plain;
    moved.Offset = glm::dvec3(4.5e5, 5.4e6, 250.0);
    QSMGeneratorOptions small = plain;
    small.Scale = 1e-3;
    const GeneratedQSM a = GenerateQSM(SmallTree(), plain);
    const GeneratedQSM b = GenerateQSM(SmallTree(), moved);
    const GeneratedQSM c = GenerateQSM(SmallTree(), small);
    ASSERT_EQ(a.Cylinders.size(), b.Cylinders.size());
    ASSERT_EQ(a.Cylinders.size(), c.Cylinders.size());
    const auto rowsB = ParseRows(QSMText(b, moved), format);
    const int startColumn = format == QSMWriteFormat::SimpleForest ? 2
      : format == QSMWriteFormat::ARchi                            ? 0
                                                                   : 2;
    for (std::size_t i = 0; i < a.Cylinders.size(); ++i)
    {
      const auto& ca = a.Cylinders[i];
      const auto& cb = b.Cylinders[i];
      const auto& cc = c.Cylinders[i];
      EXPECT_LT(glm::distance(cb.Start - moved.Offset, ca.Start), 1e-8);
      EXPECT_LT(glm::distance(cb.End - moved.Offset, ca.End), 1e-8);
      const glm::dvec3 written(rowsB[i][static_cast<std::size_t>(startColumn)],
        rowsB[i][static_cast<std::size_t>(startColumn) + 1],
        rowsB[i][static_cast<std::size_t>(startColumn) + 2]);
      EXPECT_EQ(written, cb.Start) << "the offset is in the text";
      EXPECT_GT(written.y, 5e6);
      // lengths, radii and axes are computed before the offset: exact
      EXPECT_EQ(ca.Length, cb.Length);
      EXPECT_EQ(ca.Radius, cb.Radius);
      EXPECT_EQ(ca.Axis, cb.Axis);

      EXPECT_NEAR(cc.Radius, 1e-3 * ca.Radius, 1e-15);
      EXPECT_NEAR(cc.Length, 1e-3 * ca.Length, 1e-15);
      EXPECT_LT(glm::distance(cc.Start, 1e-3 * ca.Start), 1e-15);
    }
    EXPECT_NEAR(c.Volume, 1e-9 * a.Volume, 1e-12 * c.Volume);
  }
}

TEST(QSMGenerator, ShuffledRowsHoldTheSameRows)
{
  for (const QSMWriteFormat format : AllFormats)
  {
    QSMGeneratorOptions options = Everything(format);
    const GeneratedQSM qsm = GenerateQSM(SmallTree(), options);
    const std::string ordered = QSMText(qsm, options);
    options.ShuffleRows = true;
    const std::string shuffled = QSMText(qsm, options);
    if (format == QSMWriteFormat::TreeQSMText)
    {
      EXPECT_EQ(shuffled, ordered) << "ids are row numbers: never shuffled";
      continue;
    }
    EXPECT_NE(shuffled, ordered);
    std::vector<std::string> a = Lines(ordered), b = Lines(shuffled);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a[0], b[0]) << "the header stays first";
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
    EXPECT_EQ(shuffled, QSMText(qsm, options)) << "the shuffle is deterministic";
  }
}

TEST(QSMGenerator, DeterministicForSeed)
{
  for (const QSMWriteFormat format : AllFormats)
  {
    QSMGeneratorOptions options = Everything(format);
    options.ShuffleRows = true;
    const std::string a = QSMText(GenerateQSM(SmallTree(4), options), options);
    EXPECT_EQ(a, QSMText(GenerateQSM(SmallTree(4), options), options));
    EXPECT_NE(a, QSMText(GenerateQSM(SmallTree(6), options), options));
  }
  // one option on leaves the others' draws alone
  QSMGeneratorOptions withGaps;
  withGaps.OffsetChildren = true;
  QSMGeneratorOptions withoutGaps = withGaps;
  withGaps.GapsAndOverlaps = true;
  const GeneratedQSM a = GenerateQSM(SmallTree(), withGaps);
  const GeneratedQSM b = GenerateQSM(SmallTree(), withoutGaps);
  for (std::size_t bi = 1; bi < a.Tree.Branches.size(); ++bi)
  {
    EXPECT_EQ(a.Cylinders[static_cast<std::size_t>(a.BranchFirstCylinder[bi])].Start,
      b.Cylinders[static_cast<std::size_t>(b.BranchFirstCylinder[bi])].Start);
  }
}

TEST(QSMGenerator, ZeroWidthsGiveClampedPositiveRadii)
{
  TreeGeneratorOptions tree = SmallTree();
  tree.ZeroWidthFraction = 0.3;
  tree.SingleSquareTwigs = true;
  const GeneratedQSM qsm = GenerateQSM(tree, QSMGeneratorOptions());
  const double minRadius = 1e-3 * qsm.Tree.Branches[0].Widths[0];
  std::size_t clamped = 0;
  for (const auto& c : qsm.Cylinders)
  {
    EXPECT_GE(c.Radius, minRadius);
    EXPECT_GT(c.Length, 0.0);
    clamped += c.Radius == minRadius ? 1 : 0;
  }
  EXPECT_GT(clamped, 0u);
}

TEST(QSMGenerator, TruthJson)
{
  const QSMGeneratorOptions options = Everything(QSMWriteFormat::ARchi);
  const GeneratedQSM qsm = GenerateQSM(SmallTree(), options);
  const nlohmann::json truth = nlohmann::json::parse(QSMTruthJson(qsm));
  ASSERT_EQ(truth.at("cylinders").size(), qsm.Cylinders.size());
  ASSERT_EQ(truth.at("branches").size(), qsm.Tree.Branches.size());
  EXPECT_EQ(truth.at("volume").get<double>(), qsm.Volume);
  EXPECT_EQ(truth.at("totalLength").get<double>(), qsm.TotalLength);
  for (std::size_t i = 0; i < qsm.Cylinders.size(); ++i)
  {
    const auto& j = truth["cylinders"][i];
    const auto& c = qsm.Cylinders[i];
    EXPECT_EQ(j.at("id").get<long long>(), c.Id);
    EXPECT_EQ(j.at("parent").get<long long>(), c.Parent);
    EXPECT_EQ(j.at("branch").get<int>(), c.Branch);
    EXPECT_EQ(j.at("positionInBranch").get<int>(), c.PositionInBranch);
    EXPECT_EQ(j.at("radius").get<double>(), c.Radius);
    EXPECT_EQ(j.at("start")[1].get<double>(), c.Start.y);
    EXPECT_EQ(j.at("end")[2].get<double>(), c.End.z);
    EXPECT_EQ(j.at("added").get<bool>(), c.Added);
  }
  const auto& trunk = truth["branches"][0];
  EXPECT_EQ(trunk.at("parentCylinderId").get<long long>(), 0) << "aRchi's none";
  EXPECT_EQ(trunk.at("firstCylinderId").get<long long>(), 1);
  const auto& last = truth["branches"].back();
  EXPECT_EQ(last.at("level").get<int>(), qsm.Tree.Branches.back().Level);
  EXPECT_EQ(last.at("parentCylinderId").get<long long>(),
    qsm.Cylinders[static_cast<std::size_t>(qsm.BranchParentCylinder.back())].Id);
}

TEST(QSMGenerator, WritesFileAndReportsErrors)
{
  const QSMGeneratorOptions options = Everything(QSMWriteFormat::SimpleForest);
  const GeneratedQSM qsm = GenerateQSM(SmallTree(), options);
  const std::string path = testing::TempDir() + "qsmgenerator_test.csv";
  std::string error;
  ASSERT_TRUE(WriteQSMFile(qsm, options, path, error)) << error;
  std::ifstream in(path, std::ios::binary);
  const std::string read((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(read, QSMText(qsm, options));
  std::remove(path.c_str());

  EXPECT_FALSE(WriteQSMFile(qsm, options, "/nonexistent-dir/x/tree.csv", error));
  EXPECT_NE(error.find("/nonexistent-dir/x/tree.csv"), std::string::npos);
}
