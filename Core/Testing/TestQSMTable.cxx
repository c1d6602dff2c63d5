// SPDX-License-Identifier: BSD-3-Clause
// The QSM table parser and the hierarchy built from it, on small tables written here: every
// format, the minimum columns, the columns named by hand, and every bad input.
#include "QSMSkeleton.h"
#include "QSMTable.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace treeremodel;

namespace
{
bool Parse(const std::string& text,
  QSMTable& table,
  std::string& error,
  const QSMReadOptions& options = {})
{
  return ParseQSMBuffer(text.data(), text.size(), "tree.csv", options, table, error);
}

bool Build(const std::string& text,
  QSMSkeleton& qsm,
  std::string& error,
  const QSMSkeletonOptions& options = {})
{
  QSMTable table;
  return Parse(text, table, error) && BuildQSMSkeleton(table, options, qsm, error);
}

// A stem of three cylinders up +z (ids 0-2) and one branch of two cylinders (3-4) leaving
// the middle cylinder's end along +x, in SimpleForest's layout.
const std::string SimpleForestHeader =
  " ID, parentID, startX, startY, startZ, endX, endY, endZ, radius, length, growthLength, "
  "averagePointDistance,segmentID, parentSegmentID, branchOrder, reverseBranchOrder, branchID\n";
std::string SimpleForestRow(int id,
  int parent,
  double x0,
  double y0,
  double z0,
  double x1,
  double y1,
  double z1,
  double r,
  int order,
  int branch)
{
  const double l = std::sqrt((x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0) + (z1 - z0) * (z1 - z0));
  char line[512];
  std::snprintf(line,
    sizeof(line),
    "%d,%d,%g,%g,%g,%g,%g,%g,%g,%g,0,0.001,0,-1,%d,1,%d\n",
    id,
    parent,
    x0,
    y0,
    z0,
    x1,
    y1,
    z1,
    r,
    l,
    order,
    branch);
  return line;
}
std::string SmallSimpleForest()
{
  return SimpleForestHeader + SimpleForestRow(0, -1, 0, 0, 0, 0, 0, 1, 0.1, 0, 0) +
    SimpleForestRow(1, 0, 0, 0, 1, 0, 0, 2, 0.09, 0, 0) +
    SimpleForestRow(2, 1, 0, 0, 2, 0, 0, 3, 0.08, 0, 0) +
    SimpleForestRow(3, 1, 0, 0, 2, 0.5, 0, 2.1, 0.03, 1, 1) +
    SimpleForestRow(4, 3, 0.5, 0, 2.1, 1, 0, 2.2, 0.02, 1, 1);
}
} // namespace

TEST(QSMTable, SimpleForestByHeader)
{
  QSMTable table;
  std::string error;
  ASSERT_TRUE(Parse(SmallSimpleForest(), table, error)) << error;
  EXPECT_EQ(table.Format, QSMFormat::SimpleForest);
  ASSERT_EQ(table.Cylinders.size(), 5u);
  EXPECT_TRUE(table.HasBranches);
  EXPECT_TRUE(table.HasOrders);
  EXPECT_EQ(table.Cylinders[0].Parent, -1);
  EXPECT_EQ(table.Cylinders[4].Parent, 3);
  EXPECT_EQ(table.Cylinders[3].Branch, 1);
  EXPECT_DOUBLE_EQ(table.Cylinders[2].End.z, 3.0);
  EXPECT_DOUBLE_EQ(table.Cylinders[4].Radius, 0.02);
  EXPECT_EQ(table.Cylinders[2].Line, 4u); // header is line 1
}

TEST(QSMTable, ARchiByHeaderCountsFromOne)
{
  const std::string text =
    "startX,startY,startZ,endX,endY,endZ,cyl_ID,parent_ID,extension_ID,radius_cyl,length,volume,"
    "axis_ID,segment_ID,node_ID,branching_order\n"
    "0,0,0,0,0,1,1,0,2,0.1,1,0,1,1,0,0\n"
    "0,0,1,0,0,2,2,1,0,0.09,1,0,1,1,0,0\n"
    "0,0,1,1,0,1.5,3,1,0,0.04,1.118,0,2,2,0,1\n";
  QSMTable table;
  std::string error;
  ASSERT_TRUE(Parse(text, table, error)) << error;
  EXPECT_EQ(table.Format, QSMFormat::ARchi);
  EXPECT_EQ(table.Cylinders[0].Parent, -1); // 0 is "none": no cylinder has id 0
  EXPECT_EQ(table.Cylinders[0].Extension, 2);
  EXPECT_EQ(table.Cylinders[1].Extension, -1);
  EXPECT_EQ(table.Cylinders[2].Branch, 2);
  QSMSkeleton qsm;
  ASSERT_TRUE(BuildQSMSkeleton(table, {}, qsm, error)) << error;
  ASSERT_EQ(qsm.Skeleton.Branches.size(), 2u);
  EXPECT_EQ(qsm.Skeleton.Branches[1].Parent, 0);
  EXPECT_EQ(qsm.BranchFileId[1], 2);
}

TEST(QSMTable, TreeQSMTextAxisAndLength)
{
  // radius length start(3) axis(3) parent extension branch order position added
  const std::string text = "0.1\t2\t0\t0\t0\t0\t0\t1\t0\t2\t1\t0\t1\t0\n"
                           "0.08\t1\t0\t0\t2\t0\t0\t1\t1\t0\t1\t0\t2\t1\n"
                           "0.03\t1\t0\t0\t2\t2\t0\t0\t1\t0\t2\t1\t1\t0\n";
  QSMTable table;
  std::string error;
  ASSERT_TRUE(Parse(text, table, error)) << error;
  EXPECT_EQ(table.Format, QSMFormat::TreeQSMText);
  ASSERT_EQ(table.Cylinders.size(), 3u);
  EXPECT_EQ(table.Cylinders[0].Id, 1); // ids are row numbers from 1
  EXPECT_EQ(table.Cylinders[0].Parent, -1);
  EXPECT_EQ(table.Cylinders[2].Parent, 1);
  // The axis is normalised: length 1 along (1, 0, 0) from (0, 0, 2).
  EXPECT_DOUBLE_EQ(table.Cylinders[2].End.x, 1.0);
  EXPECT_DOUBLE_EQ(table.Cylinders[1].End.z, 3.0);
  EXPECT_TRUE(table.Cylinders[1].Added);
  EXPECT_EQ(table.Cylinders[0].Extension, 2);
  QSMSkeleton qsm;
  ASSERT_TRUE(BuildQSMSkeleton(table, {}, qsm, error)) << error;
  EXPECT_EQ(qsm.NumberOfAddedCylinders, 1u);
  ASSERT_EQ(qsm.Skeleton.Branches.size(), 2u);
  // The branch leaves the first cylinder's end: it attaches at z = 2 on the stem.
  EXPECT_NEAR(qsm.Skeleton.Branches[1].AttachPoint.z, 2.0, 1e-12);
}

TEST(QSMTable, MinimumColumnsDeriveBranchesFromGrowthLength)
{
  // No branch or order columns: at the fork, the child with the longer growth continues.
  const std::string text = "id;parent;start_x;start_y;start_z;end_x;end_y;end_z;radius\n"
                           "10;NA;0;0;0;0;0;1;0.1\n"
                           "11;10;0;0;1;0.3;0;1.2;0.02\n" // short side twig
                           "12;10;0;0;1;0;0;2;0.09\n"
                           "13;12;0;0;2;0;0;3;0.08\n";
  QSMSkeleton qsm;
  std::string error;
  ASSERT_TRUE(Build(text, qsm, error)) << error;
  const Skeleton& s = qsm.Skeleton;
  ASSERT_EQ(s.Branches.size(), 2u);
  EXPECT_EQ(s.Branches[0].Name, "Stem");
  EXPECT_NEAR(s.Branches[0].Joints.back().z, 3.0, 1e-12); // the stem runs through 12 and 13
  EXPECT_EQ(s.Branches[1].Parent, 0);
  EXPECT_EQ(s.Branches[1].Level, 1);
  EXPECT_EQ(qsm.BranchFileId[1], -1);
  EXPECT_EQ(qsm.BranchFirstCylinderId[1], 11);
}

TEST(QSMTable, NamedColumns)
{
  const std::string text = "a b c d e f g h i\n"
                           "1 0 0 0 0 0 0 1 0.1\n"
                           "2 1 0 0 1 0 0 2 0.05\n";
  QSMTable table;
  std::string error;
  EXPECT_FALSE(Parse(text, table, error));
  EXPECT_NE(error.find("no id, parent, radius"), std::string::npos) << error;
  QSMReadOptions options;
  options.Columns = "id=a,parent=b,startX=c,startY=d,startZ=e,endX=f,endY=g,endZ=h,radius=i";
  ASSERT_TRUE(Parse(text, table, error, options)) << error;
  EXPECT_EQ(table.Format, QSMFormat::Named);
  EXPECT_EQ(table.Cylinders[1].Parent, 1);
  options.Columns = "id=a,parent=nosuch";
  EXPECT_FALSE(Parse(text, table, error, options));
  EXPECT_NE(error.find("no column 'nosuch'"), std::string::npos) << error;
}

TEST(QSMTable, WidthsAreMeasuredDiameters)
{
  QSMSkeleton qsm;
  std::string error;
  QSMSkeletonOptions options;
  options.Simplify = false;
  ASSERT_TRUE(Build(SmallSimpleForest(), qsm, error, options)) << error;
  const SkeletonBranch& stem = qsm.Skeleton.Branches[0];
  ASSERT_EQ(stem.Joints.size(), 4u);
  EXPECT_DOUBLE_EQ(stem.Widths[0], 0.2);        // 2 r at the base
  EXPECT_DOUBLE_EQ(stem.Widths[1], 0.1 + 0.09); // r + r' between two cylinders
  EXPECT_DOUBLE_EQ(stem.Widths[3], 0.16);
  const SkeletonBranch& branch = qsm.Skeleton.Branches[1];
  EXPECT_EQ(branch.Name, "Branch1");
  EXPECT_EQ(branch.Level, 1);
  EXPECT_NEAR(branch.AttachPoint.z, 2.0, 1e-12);
  EXPECT_NEAR(branch.RootWidth, 0.09 + 0.08, 1e-12);
  // Bone hierarchy: the branch's first bone hangs from the stem bone that ends at z = 2.
  const Bone& first = qsm.Skeleton.Bones[branch.FirstBone];
  EXPECT_EQ(first.ParentBone, 1);
  EXPECT_EQ(branch.AttachBone, 1);
  EXPECT_NEAR(branch.AttachParameter, 1.0, 1e-12);
  EXPECT_NEAR(qsm.CylinderVolume,
    M_PI * (0.01 + 0.0081 + 0.0064) + M_PI * 0.0009 * std::sqrt(0.26) +
      M_PI * 0.0004 * std::sqrt(0.26),
    1e-9);
  EXPECT_EQ(qsm.CylinderBone, (std::vector<int>{ 0, 1, 2, 3, 4 }));
}

TEST(QSMTable, SimplificationMergesCollinearRuns)
{
  // 50 collinear cylinders of equal radius make one bone; a kink keeps its joint.
  std::string text = SimpleForestHeader;
  for (int i = 0; i < 50; ++i)
  {
    text += SimpleForestRow(i, i - 1, 0, 0, i * 0.1, 0, 0, (i + 1) * 0.1, 0.05, 0, 0);
  }
  text += SimpleForestRow(50, 49, 0, 0, 5, 1, 0, 6, 0.05, 0, 0);
  QSMSkeleton qsm;
  std::string error;
  QSMSkeletonOptions unlimited;
  unlimited.MaxBoneLength = 0.0;
  ASSERT_TRUE(Build(text, qsm, error, unlimited)) << error;
  ASSERT_EQ(qsm.Skeleton.Bones.size(), 2u);
  EXPECT_EQ(qsm.BoneCylinderCount[0], 50);
  EXPECT_EQ(qsm.BoneCylinderCount[1], 1);
  EXPECT_EQ(qsm.CylinderBone[49], 0);
  EXPECT_EQ(qsm.CylinderBone[50], 1);
  EXPECT_NEAR(qsm.Skeleton.Bones[0].End.z, 5.0, 1e-12);
  // By default a bone spans at most 4 widths (a straight stem still bends in the wind).
  ASSERT_TRUE(Build(text, qsm, error)) << error;
  EXPECT_GT(qsm.Skeleton.Bones.size(), 2u);
  EXPECT_LT(qsm.Skeleton.Bones.size(), 51u);
  for (std::size_t b = 0; b < qsm.Skeleton.Bones.size(); ++b)
  {
    EXPECT_TRUE(qsm.Skeleton.Bones[b].Length <= 4.0 * 0.1 + 1e-12 || qsm.BoneCylinderCount[b] == 1)
      << "bone " << b << ": " << qsm.Skeleton.Bones[b].Length;
  }
  QSMSkeletonOptions off;
  off.Simplify = false;
  ASSERT_TRUE(Build(text, qsm, error, off)) << error;
  EXPECT_EQ(qsm.Skeleton.Bones.size(), 51u);
}

TEST(QSMTable, GeoreferencedCoordinatesAreRecentred)
{
  std::string text = SimpleForestHeader;
  text += SimpleForestRow(0, -1, 450000, 5400000, 250, 450000, 5400000, 251, 0.1, 0, 0);
  text += SimpleForestRow(1, 0, 450000, 5400000, 251, 450000, 5400000, 252, 0.1, 0, 0);
  QSMSkeleton qsm;
  std::string error;
  ASSERT_TRUE(Build(text, qsm, error)) << error;
  EXPECT_DOUBLE_EQ(qsm.Origin.x, 450000.0);
  EXPECT_DOUBLE_EQ(qsm.Origin.z, 250.0);
  EXPECT_DOUBLE_EQ(qsm.Skeleton.Branches[0].Joints.back().z, 2.0);
  ASSERT_FALSE(qsm.Warnings.empty());
  EXPECT_NE(qsm.Warnings.front().find("shifted"), std::string::npos);
  QSMSkeletonOptions never;
  never.Recenter = QSMRecenter::Never;
  ASSERT_TRUE(Build(text, qsm, error, never)) << error;
  EXPECT_DOUBLE_EQ(qsm.Skeleton.Branches[0].Joints.back().z, 252.0);
}

TEST(QSMTable, MissingRadiusIsFilled)
{
  std::string text = SmallSimpleForest();
  // Cylinder 1's radius missing: its neighbours' average; the branch's both: Expression 1.
  text.replace(text.find(",0.09,"), 6, ",NA,");
  text.replace(text.find(",0.03,"), 6, ",,");
  text.replace(text.find(",0.02,"), 6, ",NaN,");
  QSMSkeleton qsm;
  std::string error;
  QSMSkeletonOptions options;
  options.Simplify = false;
  ASSERT_TRUE(Build(text, qsm, error, options)) << error;
  EXPECT_NEAR(qsm.Skeleton.Branches[0].Widths[1], 0.1 + 0.09, 1e-12);
  const SkeletonBranch& branch = qsm.Skeleton.Branches[1];
  EXPECT_NEAR(branch.Widths.front(), branch.RootWidth, 1e-12); // Expression 1 at x = 0
  EXPECT_NEAR(branch.Widths.back(), 0.0, 1e-12);               // ... and 0 at the tip
  EXPECT_GE(qsm.Warnings.size(), 2u);
}

// Bad input: each error names the file, the line and the cylinder.
struct BadTable
{
  const char* Name;
  std::string Text;
  const char* Expected;
};

TEST(QSMTable, BadInputNamesFileLineAndCylinder)
{
  const std::string ok = SmallSimpleForest();
  auto replaced = [&ok](const std::string& from, const std::string& to)
  {
    std::string t = ok;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  const BadTable cases[] = {
    { "empty", "", "tree.csv: empty file" },
    { "header only", SimpleForestHeader, "only a header" },
    { "missing column",
      "ID,parentID,startX,startY,startZ,endX,endY,endZ\n0,-1,0,0,0,0,0,1\n",
      "tree.csv:1: no radius column" },
    { "short row", ok + "5,4,1,0\n", "tree.csv:7: 4 fields, expected 17" },
    { "not a number", replaced("0.08", "abc"), "tree.csv:4: radius 'abc' is not a number" },
    { "negative radius", replaced("0.08", "-0.08"), "tree.csv:4: cylinder 2: radius -0.08" },
    { "zero radius", replaced("0.08", "0"), "tree.csv:4: cylinder 2: radius 0" },
    { "infinite radius", replaced("0.08", "inf"), "tree.csv:4: cylinder 2: radius inf" },
    { "huge radius", replaced("0.08", "5e307"), "tree.csv:4: cylinder 2: radius 5e+307 is beyond" },
    { "huge coordinate",
      replaced("0,0,2,0,0,3", "0,0,2,0,0,3e31"),
      "tree.csv:4: cylinder 2: endZ 3e+31 is beyond" },
    { "nan coordinate", replaced("0,0,2,0,0,3", "0,0,nan,0,0,3"), "tree.csv:4: cylinder 2: start" },
    { "zero length",
      replaced("0,0,2,0,0,3", "0,0,2,0,0,2"),
      "tree.csv:4: cylinder 2: zero length" },
    { "fractional id", replaced("\n2,1,", "\n2.5,1,"), "tree.csv:4: id 2.5 is not an integer" },
    { "duplicate id",
      replaced("\n2,1,", "\n1,1,"),
      "tree.csv:4: cylinder 1: id already used on line 3" },
    { "missing parent",
      replaced("\n2,1,", "\n2,77,"),
      "tree.csv:4: cylinder 2: parent 77 does not exist" },
    { "own parent", replaced("\n2,1,", "\n2,2,"), "tree.csv:4: cylinder 2: is its own parent" },
    { "cycle",
      replaced("\n4,3,", "\n4,5,") + SimpleForestRow(5, 4, 1, 0, 2.2, 1, 0, 2.5, 0.01, 1, 1),
      "its parent links form a cycle" },
    { "two roots",
      replaced("\n3,1,", "\n3,-1,"),
      "2 cylinders have no parent (cylinder 0 (line 2), cylinder 3 (line 5))" },
  };
  for (const BadTable& bad : cases)
  {
    QSMTable table;
    QSMSkeleton qsm;
    std::string error;
    const bool parsed = Parse(bad.Text, table, error);
    const bool built = parsed && BuildQSMSkeleton(table, {}, qsm, error);
    EXPECT_FALSE(built) << bad.Name;
    EXPECT_NE(error.find(bad.Expected), std::string::npos)
      << bad.Name << ": '" << error << "' lacks '" << bad.Expected << "'";
    if (!parsed)
    {
      EXPECT_TRUE(table.Cylinders.empty() || !error.empty()) << bad.Name;
    }
    else if (!built)
    {
      EXPECT_TRUE(qsm.Skeleton.Branches.empty()) << bad.Name;
    }
  }
}

TEST(QSMTable, RefusesWhatIsNotARegularFile)
{
  QSMTable table;
  std::string error;
  EXPECT_FALSE(ReadQSMFile("/dev/null", {}, table, error));
  EXPECT_NE(error.find("/dev/null: not a regular file"), std::string::npos) << error;
  EXPECT_FALSE(ReadQSMFile("/no/such/file.csv", {}, table, error));
  EXPECT_NE(error.find("/no/such/file.csv: cannot open"), std::string::npos) << error;
}
