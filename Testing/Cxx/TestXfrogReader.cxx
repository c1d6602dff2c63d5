// SPDX-License-Identifier: BSD-3-Clause
// vtkXfrogReader through the VTK pipeline: arrays, ground truth, errors, re-execution.
#include "TestUtilities.h"

#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"
#include "vtkXfrogReader.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

using namespace treeremodel;

namespace
{
/// Counts executions of an algorithm.
class ExecutionCounter : public vtkCommand
{
public:
  static ExecutionCounter* New() { return new ExecutionCounter; }
  void Execute(vtkObject*, unsigned long, void*) override { ++this->Count; }
  int Count = 0;
};
} // namespace

TEST(XfrogReader, MatchesGroundTruthForEveryLayout)
{
  for (const auto layout : { SectionLayout::Quads,
         SectionLayout::TrianglePairs,
         SectionLayout::Tube,
         SectionLayout::Arbaro })
  {
    TreeGeneratorOptions options;
    options.Seed = 11;
    options.Layout = layout;
    options.Leaves = layout != SectionLayout::Arbaro;
    options.ShuffleFaces = true;
    const auto tree = GenerateTree(options);
    const auto path = WriteTemporaryTree(tree, options, "reader-layout");

    vtkNew<vtkXfrogReader> reader;
    reader->SetFileName(path.c_str());
    ASSERT_EQ(UpdateQuietly(reader), 1) << path;
    vtkPolyData* out = reader->GetOutput(0);
    ASSERT_EQ(reader->GetNumberOfBranches(), static_cast<vtkIdType>(tree.Branches.size()));
    EXPECT_TRUE(reader->GetLevelsWereInferred());
    ASSERT_EQ(reader->GetNumberOfLevels(), static_cast<int>(tree.LevelNames.size()));
    for (int l = 0; l < reader->GetNumberOfLevels(); ++l)
    {
      EXPECT_EQ(reader->GetLevelName(l), tree.LevelNames[l]);
    }

    // Every branch name present once with the right level, and as many
    // cross-sections as the generator wrote.
    auto* names = vtkStringArray::SafeDownCast(out->GetFieldData()->GetAbstractArray("BranchName"));
    auto* levels = vtkIntArray::SafeDownCast(out->GetFieldData()->GetArray("BranchLevel"));
    auto* offsets = vtkIntArray::SafeDownCast(out->GetFieldData()->GetArray("BranchSectionOffset"));
    ASSERT_TRUE(names && levels && offsets);
    std::map<std::string, vtkIdType> byName;
    for (vtkIdType b = 0; b < names->GetNumberOfValues(); ++b)
    {
      byName[names->GetValue(b)] = b;
    }
    ASSERT_EQ(byName.size(), tree.Branches.size());
    for (const auto& truth : tree.Branches)
    {
      ASSERT_TRUE(byName.count(truth.Name)) << truth.Name;
      const vtkIdType b = byName[truth.Name];
      EXPECT_EQ(levels->GetValue(b), truth.Level) << truth.Name;
      EXPECT_EQ(
        offsets->GetValue(b + 1) - offsets->GetValue(b), static_cast<int>(truth.Joints.size()))
        << truth.Name;
    }

    // Cell data agrees with the branch table.
    auto* cellBranch = vtkIntArray::SafeDownCast(out->GetCellData()->GetArray("BranchId"));
    auto* cellLevel = vtkIntArray::SafeDownCast(out->GetCellData()->GetArray("Level"));
    ASSERT_TRUE(cellBranch && cellLevel);
    ASSERT_EQ(cellBranch->GetNumberOfValues(), out->GetNumberOfCells());
    for (vtkIdType c = 0; c < out->GetNumberOfCells(); ++c)
    {
      ASSERT_EQ(cellLevel->GetValue(c), levels->GetValue(cellBranch->GetValue(c)));
    }

    // Leaves go to port 1, each tagged with the branch the generator put it on.
    if (options.Leaves)
    {
      vtkPolyData* leaves = reader->GetOutput(1);
      EXPECT_EQ(reader->GetNumberOfLeaves(), static_cast<vtkIdType>(tree.NumLeaves));
      auto* leafId = vtkIntArray::SafeDownCast(leaves->GetCellData()->GetArray("LeafId"));
      auto* leafBranch = vtkIntArray::SafeDownCast(leaves->GetCellData()->GetArray("BranchId"));
      ASSERT_TRUE(leafId && leafBranch);
      int right = 0;
      std::set<int> seen;
      for (vtkIdType c = 0; c < leaves->GetNumberOfCells(); ++c)
      {
        if (!seen.insert(leafId->GetValue(c)).second)
        {
          continue;
        }
        const int truthBranch = tree.LeafBranch[leafId->GetValue(c)];
        right += leafBranch->GetValue(c) >= 0 &&
          names->GetValue(leafBranch->GetValue(c)) == tree.Branches[truthBranch].Name;
      }
      EXPECT_EQ(right, static_cast<int>(tree.NumLeaves));
    }
  }
}

TEST(XfrogReader, SectionTableMatchesGroundTruthCentres)
{
  TreeGeneratorOptions options;
  options.Seed = 5;
  options.Layout = SectionLayout::TrianglePairs;
  options.ReverseSomeBranches = true;
  const auto tree = GenerateTree(options);
  const auto path = WriteTemporaryTree(tree, options, "reader-centres");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  vtkFieldData* fd = reader->GetOutput()->GetFieldData();
  auto* names = vtkStringArray::SafeDownCast(fd->GetAbstractArray("BranchName"));
  auto* offsets = vtkIntArray::SafeDownCast(fd->GetArray("BranchSectionOffset"));
  auto* centers = vtkDoubleArray::SafeDownCast(fd->GetArray("SectionCenter"));
  auto* widths = vtkDoubleArray::SafeDownCast(fd->GetArray("SectionWidth"));
  ASSERT_TRUE(names && offsets && centers && widths);
  std::map<std::string, const GroundTruthBranch*> truthByName;
  for (const auto& b : tree.Branches)
  {
    truthByName[b.Name] = &b;
  }
  for (vtkIdType b = 0; b < names->GetNumberOfValues(); ++b)
  {
    const auto* truth = truthByName.at(names->GetValue(b));
    // Each read section matches some ground-truth joint (file order may be reversed).
    for (int s = offsets->GetValue(b); s < offsets->GetValue(b + 1); ++s)
    {
      double c[3];
      centers->GetTypedTuple(s, c);
      double best = 1e300, bestWidth = 0.0;
      for (std::size_t j = 0; j < truth->Joints.size(); ++j)
      {
        const double d = glm::length(truth->Joints[j] - glm::dvec3(c[0], c[1], c[2]));
        if (d < best)
        {
          best = d;
          bestWidth = truth->Widths[j];
        }
      }
      EXPECT_LT(best, 1e-4) << truth->Name << " section " << s;
      EXPECT_NEAR(widths->GetValue(s), bestWidth, 1e-4 + 1e-4 * bestWidth) << truth->Name;
    }
  }
}

TEST(XfrogReader, GivenLevelNamesAreUsed)
{
  TreeGeneratorOptions options;
  options.Names = NameStyle::Uppercase;
  const auto tree = GenerateTree(options);
  const auto path = WriteTemporaryTree(tree, options, "reader-levels");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  std::string list;
  for (const auto& name : tree.LevelNames)
  {
    list += (list.empty() ? "" : ", ") + name;
  }
  reader->SetLevelNames(list.c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  EXPECT_FALSE(reader->GetLevelsWereInferred());
  EXPECT_EQ(reader->GetNumberOfBranches(), static_cast<vtkIdType>(tree.Branches.size()));

  // A list that misses a level is an error naming the group.
  reader->SetLevelNames(tree.LevelNames[0].c_str());
  std::string message;
  EXPECT_EQ(UpdateQuietly(reader, &message), 0);
  EXPECT_NE(message.find(tree.LevelNames[1]), std::string::npos) << message;
  EXPECT_EQ(reader->GetOutput()->GetNumberOfCells(), 0);
}

TEST(XfrogReader, BadInputFailsThroughThePipelineAndLeavesOutputEmpty)
{
  struct Case
  {
    const char* Name;
    std::string Text;
    const char* Expect; // substring of the message
  };
  const std::vector<Case> cases{
    { "empty", "", "empty" },
    { "garbage", std::string("v 1 2 3\n\x01\x02\x7f\x00zz", 14), ":2" },
    { "short-vertex", "v 1 2 3\nv 1 2\n", ":2" },
    { "nan", "v 1 2 3\nv nan 0 0\n", ":2" },
    { "index-zero", "v 0 0 0\nv 1 0 0\nv 1 1 0\ng Trunk1\nf 0 1 2\n", ":5" },
    { "index-range", "v 0 0 0\nv 1 0 0\nv 1 1 0\ng Trunk1\nf 1 2 9\n", ":5" },
    { "two-vertex-face", "v 0 0 0\nv 1 0 0\ng Trunk1\nf 1 2\n", ":4" },
    { "no-branches", "v 0 0 0\nv 1 0 0\nv 1 1 0\ng Leaf1\nf 1 2 3\n", "branch" },
  };
  // A good read first, so we also check a failed read clears the old output.
  TreeGeneratorOptions options;
  const auto tree = GenerateTree(options);
  const auto good = WriteTemporaryTree(tree, options, "reader-good");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(good.c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  ASSERT_GT(reader->GetOutput()->GetNumberOfCells(), 0);

  for (const auto& c : cases)
  {
    const std::string path = TemporaryPath(std::string("bad-") + c.Name + ".obj");
    std::ofstream(path, std::ios::binary) << c.Text;
    reader->SetFileName(path.c_str());
    std::string message;
    EXPECT_EQ(UpdateQuietly(reader, &message), 0) << c.Name;
    EXPECT_NE(message.find(path), std::string::npos) << c.Name << ": " << message;
    EXPECT_NE(message.find(c.Expect), std::string::npos) << c.Name << ": " << message;
    EXPECT_EQ(reader->GetOutput(0)->GetNumberOfCells(), 0) << c.Name;
    EXPECT_EQ(reader->GetOutput(0)->GetNumberOfPoints(), 0) << c.Name;
    EXPECT_EQ(reader->GetOutput(1)->GetNumberOfCells(), 0) << c.Name;
  }
  for (const std::string path : { std::string(TREEREMODEL_TEST_TEMP) + "/does-not-exist.obj",
         std::string(TREEREMODEL_TEST_TEMP) })
  {
    reader->SetFileName(path.c_str());
    std::string message;
    EXPECT_EQ(UpdateQuietly(reader, &message), 0) << path;
    EXPECT_NE(message.find(path), std::string::npos) << message;
  }
}

TEST(XfrogReader, ExecutesOnlyWhenSomethingChanged)
{
  TreeGeneratorOptions options;
  const auto tree = GenerateTree(options);
  const auto path = WriteTemporaryTree(tree, options, "reader-mtime");
  vtkNew<vtkXfrogReader> reader;
  vtkNew<ExecutionCounter> counter;
  reader->AddObserver(vtkCommand::StartEvent, counter);
  reader->SetFileName(path.c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  ASSERT_EQ(UpdateQuietly(reader), 1);
  EXPECT_EQ(counter->Count, 1);
  reader->SetFileName(path.c_str()); // same value: no change
  ASSERT_EQ(UpdateQuietly(reader), 1);
  EXPECT_EQ(counter->Count, 1);
  reader->SetLeafPatterns("leaf");
  ASSERT_EQ(UpdateQuietly(reader), 1);
  EXPECT_EQ(counter->Count, 2);
}
