// SPDX-License-Identifier: BSD-3-Clause
// Forests (issue 18): vtkTreeForestReader's blocks, names, shared sources and placements,
// its failures and piece requests; vtkTreeRemodeler on a collection against each file
// remodelled alone; the shared wind field's gust front; the .vtpc round trip; files of
// several trees (a QSM plot, an OBJ stand) split into one block per tree.
#include "TestUtilities.h"

#include "vtkCellData.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkIntArray.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkQSMReader.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTreeForestReader.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkWindAnimator.h"
#include "vtkXMLPartitionedDataSetCollectionReader.h"
#include "vtkXMLPartitionedDataSetCollectionWriter.h"
#include "vtkXfrogReader.h"

#include "QSMGenerator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

using namespace treeremodel;
namespace fs = std::filesystem;

namespace
{
/// A fresh folder under the test temporary folder.
std::string Folder(const std::string& name)
{
  const fs::path path = fs::path(TemporaryPath("forest-" + name));
  fs::remove_all(path);
  fs::create_directories(path);
  return path.string();
}

/// A small generated tree (seed `seed`) written to `folder`/`stem`.obj.
std::string SmallTree(const std::string& folder,
  const std::string& stem,
  unsigned seed,
  bool leaves = false)
{
  TreeGeneratorOptions options;
  options.Seed = seed;
  options.Levels = 2;
  options.ChildrenPerBranch = { 4 };
  options.SectionsPerBranch = 4;
  options.Leaves = leaves;
  const std::string path = folder + "/" + stem + ".obj";
  std::string error;
  if (!WriteXfrogObjFile(GenerateTree(options), options, path, error))
  {
    throw std::runtime_error(error);
  }
  return path;
}

void WriteText(const std::string& path, const std::string& text)
{
  std::ofstream(path) << text;
}

vtkPolyData* Tree(vtkPartitionedDataSetCollection* forest, unsigned block)
{
  vtkPartitionedDataSet* p = forest->GetPartitionedDataSet(block);
  return p && p->GetNumberOfPartitions() > 0 ? vtkPolyData::SafeDownCast(p->GetPartition(0))
                                             : nullptr;
}

std::string Name(vtkPartitionedDataSetCollection* forest, unsigned block)
{
  return forest->HasMetaData(block) && forest->GetMetaData(block)->Has(vtkCompositeDataSet::NAME())
    ? forest->GetMetaData(block)->Get(vtkCompositeDataSet::NAME())
    : std::string();
}

vtkIdType IdOf(vtkPolyData* tree, const char* name)
{
  auto* a = vtkIdTypeArray::SafeDownCast(tree->GetFieldData()->GetAbstractArray(name));
  return a && a->GetNumberOfValues() == 1 ? a->GetValue(0) : -1;
}

std::vector<std::string> Failed(vtkPartitionedDataSetCollection* forest)
{
  std::vector<std::string> failed;
  auto* a = vtkStringArray::SafeDownCast(forest->GetFieldData()->GetAbstractArray("FailedTrees"));
  for (vtkIdType i = 0; a && i < a->GetNumberOfValues(); ++i)
  {
    failed.push_back(a->GetValue(i));
  }
  return failed;
}

double MaxDifference(vtkDataArray* a, vtkDataArray* b)
{
  if (!a || !b || a->GetNumberOfValues() != b->GetNumberOfValues())
  {
    return HUGE_VAL;
  }
  double worst = 0.0;
  for (vtkIdType i = 0; i < a->GetNumberOfValues(); ++i)
  {
    worst = std::max(
      worst, std::abs(a->GetVariantValue(i).ToDouble() - b->GetVariantValue(i).ToDouble()));
  }
  return worst;
}

/// The placement table of the tests: 5 rows over two sources, rotations and scales.
std::string PlacementTable(const std::string& folder)
{
  SmallTree(folder, "oak", 3, true);
  SmallTree(folder, "ash", 7, true);
  const std::string table = folder + "/stand.csv";
  WriteText(table,
    "file,x,y,z,rotation,scale\n"
    "# two sources, five trees\n"
    "oak.obj,0,0,0,0,1\n"
    "ash.obj,10,0,0,45,1.5\n"
    "oak.obj,1,2,3,90,2\n"
    "\n"
    "oak.obj,-5,0,4,180,0.5\n"
    "ash.obj,20,0,0,0,1\n");
  return table;
}
} // namespace

TEST(ForestReader, DirectoryGivesOneNamedBlockPerFileSortedByName)
{
  const std::string folder = Folder("dir");
  SmallTree(folder, "c-tree", 1);
  SmallTree(folder, "a-tree", 2);
  SmallTree(folder, "b-tree", 3);
  WriteText(folder + "/placement.csv", "file,x,y,z\na-tree.obj,0,0,0\n"); // skipped: a table
  WriteText(folder + "/notes.md", "not a tree\n");
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName(folder.c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  vtkPartitionedDataSetCollection* forest = reader->GetOutput();
  ASSERT_EQ(forest->GetNumberOfPartitionedDataSets(), 3u);
  const char* names[] = { "a-tree", "b-tree", "c-tree" };
  for (unsigned i = 0; i < 3; ++i)
  {
    EXPECT_EQ(Name(forest, i), names[i]);
    vtkPolyData* tree = Tree(forest, i);
    ASSERT_NE(tree, nullptr);
    EXPECT_GT(tree->GetNumberOfCells(), 0);
    EXPECT_EQ(IdOf(tree, "ForestTreeId"), static_cast<vtkIdType>(i));
    EXPECT_EQ(IdOf(tree, "TreeSourceId"), static_cast<vtkIdType>(i));
    EXPECT_EQ(tree->GetFieldData()->GetAbstractArray("TreePlacement"), nullptr);
    auto* source =
      vtkStringArray::SafeDownCast(tree->GetFieldData()->GetAbstractArray("TreeSource"));
    ASSERT_NE(source, nullptr);
    EXPECT_EQ(fs::path(std::string(source->GetValue(0))).filename().string(),
      std::string(names[i]) + ".obj");
  }
  EXPECT_TRUE(Failed(forest).empty());
  auto* up = vtkIntArray::SafeDownCast(forest->GetFieldData()->GetAbstractArray("ForestUpAxis"));
  ASSERT_NE(up, nullptr);
  EXPECT_EQ(up->GetValue(0), 1);
  // The same tree as read alone.
  vtkNew<vtkXfrogReader> alone;
  alone->SetFileName((folder + "/b-tree.obj").c_str());
  alone->Update();
  EXPECT_EQ(MaxDifference(
              Tree(forest, 1)->GetPoints()->GetData(), alone->GetOutput()->GetPoints()->GetData()),
    0.0);
}

TEST(ForestReader, ListFileResolvesPathsAgainstItsFolder)
{
  const std::string folder = Folder("list");
  fs::create_directories(folder + "/sub");
  SmallTree(folder + "/sub", "one", 4);
  SmallTree(folder, "two", 5);
  WriteText(
    folder + "/trees.list", "# the stand\nsub/one.obj\n\n" + folder + "/two.obj  # absolute\n");
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName((folder + "/trees.list").c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  ASSERT_EQ(reader->GetOutput()->GetNumberOfPartitionedDataSets(), 2u);
  EXPECT_EQ(Name(reader->GetOutput(), 0), "one");
  EXPECT_EQ(Name(reader->GetOutput(), 1), "two");
  EXPECT_NE(Tree(reader->GetOutput(), 0), nullptr);
  EXPECT_NE(Tree(reader->GetOutput(), 1), nullptr);
}

TEST(ForestReader, PlacementTableSharesSourcesAndPlacesExactly)
{
  const std::string table = PlacementTable(Folder("table"));
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName(table.c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  vtkPartitionedDataSetCollection* forest = reader->GetOutput();
  ASSERT_EQ(forest->GetNumberOfPartitionedDataSets(), 5u);
  EXPECT_EQ(reader->GetNumberOfSources(), 2);
  EXPECT_EQ(Name(forest, 0), "oak#1");
  EXPECT_EQ(Name(forest, 3), "oak#4");
  EXPECT_EQ(Name(forest, 4), "ash#5");
  const vtkIdType expectedSource[5] = { 0, 1, 0, 0, 1 };
  for (unsigned i = 0; i < 5; ++i)
  {
    ASSERT_NE(Tree(forest, i), nullptr);
    EXPECT_EQ(IdOf(Tree(forest, i), "TreeSourceId"), expectedSource[i]);
    EXPECT_EQ(IdOf(Tree(forest, i), "ForestTreeId"), static_cast<vtkIdType>(i));
  }
  // Shallow copies of one read: the same points, cells and arrays, own field data.
  vtkPolyData* a = Tree(forest, 0);
  vtkPolyData* b = Tree(forest, 2);
  EXPECT_EQ(a->GetPoints(), b->GetPoints());
  EXPECT_EQ(a->GetPolys(), b->GetPolys());
  EXPECT_EQ(a->GetCellData()->GetArray("BranchId"), b->GetCellData()->GetArray("BranchId"));
  EXPECT_NE(a->GetFieldData(), b->GetFieldData());
  EXPECT_NE(a->GetPoints(), Tree(forest, 1)->GetPoints());
  // Leaves, block for block, shared the same way.
  vtkPartitionedDataSetCollection* leaves = reader->GetLeavesOutput();
  ASSERT_EQ(leaves->GetNumberOfPartitionedDataSets(), 5u);
  ASSERT_NE(Tree(leaves, 0), nullptr);
  EXPECT_GT(Tree(leaves, 0)->GetNumberOfCells(), 0);
  EXPECT_EQ(Tree(leaves, 0)->GetPoints(), Tree(leaves, 2)->GetPoints());
  // Row 3: (1, 2, 3), 90 degrees about y, scale 2: translate * rotate * scale, row-major.
  auto* m = vtkDoubleArray::SafeDownCast(b->GetFieldData()->GetAbstractArray("TreePlacement"));
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(m->GetNumberOfComponents(), 16);
  const double expected[16] = { 0, 0, 2, 1, 0, 2, 0, 2, -2, 0, 0, 3, 0, 0, 0, 1 };
  for (int k = 0; k < 16; ++k)
  {
    EXPECT_NEAR(m->GetValue(k), expected[k], 1e-12) << "component " << k;
  }
  // Row 4: 180 degrees, scale 0.5 at (-5, 0, 4).
  auto* m4 = vtkDoubleArray::SafeDownCast(
    Tree(forest, 3)->GetFieldData()->GetAbstractArray("TreePlacement"));
  const double expected4[16] = { -0.5, 0, 0, -5, 0, 0.5, 0, 0, 0, 0, -0.5, 4, 0, 0, 0, 1 };
  for (int k = 0; k < 16; ++k)
  {
    EXPECT_NEAR(m4->GetValue(k), expected4[k], 1e-12) << "component " << k;
  }
  // ApplyPlacement bakes the matrix into a copy of the points of the instance's own.
  double source0[3];
  a->GetPoint(0, source0);
  vtkNew<vtkTreeForestReader> baked;
  baked->SetFileName(table.c_str());
  baked->ApplyPlacementOn();
  ASSERT_EQ(UpdateQuietly(baked), 1);
  vtkPolyData* moved = Tree(baked->GetOutput(), 2);
  double p[3];
  moved->GetPoint(0, p);
  EXPECT_NEAR(p[0], 2 * source0[2] + 1, 1e-9);
  EXPECT_NEAR(p[1], 2 * source0[1] + 2, 1e-9);
  EXPECT_NEAR(p[2], -2 * source0[0] + 3, 1e-9);
  EXPECT_EQ(moved->GetFieldData()->GetAbstractArray("TreePlacement"), nullptr);
  EXPECT_NE(moved->GetPoints(), Tree(baked->GetOutput(), 3)->GetPoints());
  double unmoved[3];
  Tree(baked->GetOutput(), 0)->GetPoint(0, unmoved); // row 1: identity placement
  EXPECT_NEAR(unmoved[0], source0[0], 1e-12);
  // Up axis z turns in the xy plane.
  reader->SetUpAxis(2);
  ASSERT_EQ(UpdateQuietly(reader), 1);
  auto* mz = vtkDoubleArray::SafeDownCast(
    Tree(reader->GetOutput(), 2)->GetFieldData()->GetAbstractArray("TreePlacement"));
  const double expectedZ[16] = { 0, -2, 0, 1, 2, 0, 0, 2, 0, 0, 2, 3, 0, 0, 0, 1 };
  for (int k = 0; k < 16; ++k)
  {
    EXPECT_NEAR(mz->GetValue(k), expectedZ[k], 1e-12) << "component " << k;
  }
}

TEST(ForestReader, BadTreesAreNamedWithFileAndLineAndTheRestLoads)
{
  const std::string folder = Folder("bad");
  SmallTree(folder, "good", 2);
  WriteText(folder + "/garbage.obj", "v 1 2\nf 1 2 3\n");
  const std::string table = folder + "/stand.csv";
  WriteText(table,
    "file,x,y,z,rotation,scale\n"
    "good.obj,0,0,0,0,1\n"
    "missing.obj,1,0,0,0,1\n"
    "good.obj,2,zero,0,0,1\n"
    "garbage.obj,3,0,0,0,1\n"
    "good.obj,4,0,0,0,-1\n"
    "good.obj,5,0,0,0,1\n");
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName(table.c_str());
  std::string errors, warnings;
  ASSERT_EQ(UpdateQuietly(reader, &errors, &warnings), 1) << errors;
  vtkPartitionedDataSetCollection* forest = reader->GetOutput();
  ASSERT_EQ(forest->GetNumberOfPartitionedDataSets(), 6u);
  const std::vector<std::string> failed = Failed(forest);
  ASSERT_EQ(failed.size(), 4u);
  EXPECT_EQ(failed[0].rfind(table + ":3: no such tree file", 0), 0u) << failed[0];
  EXPECT_NE(failed[0].find("missing.obj"), std::string::npos);
  EXPECT_EQ(failed[1].rfind(table + ":4: bad number 'zero' in column y", 0), 0u) << failed[1];
  EXPECT_EQ(failed[2].rfind(table + ":5: ", 0), 0u) << failed[2];
  EXPECT_NE(failed[2].find("garbage.obj"), std::string::npos) << failed[2];
  EXPECT_EQ(failed[3].rfind(table + ":6: scale -1 is not positive", 0), 0u) << failed[3];
  EXPECT_NE(warnings.find("missing.obj"), std::string::npos);
  for (unsigned i : { 0u, 5u })
  {
    EXPECT_NE(Tree(forest, i), nullptr) << "block " << i;
  }
  for (unsigned i : { 1u, 2u, 3u, 4u })
  {
    EXPECT_EQ(forest->GetPartitionedDataSet(i)->GetNumberOfPartitions(), 0u) << "block " << i;
  }

  // A list file's missing tree, by its line.
  WriteText(folder + "/trees.list", "good.obj\n# none\nnope.obj\n");
  reader->SetFileName((folder + "/trees.list").c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  ASSERT_EQ(Failed(reader->GetOutput()).size(), 1u);
  EXPECT_EQ(
    Failed(reader->GetOutput())[0].rfind(folder + "/trees.list:3: no such tree file", 0), 0u);

  // Strict: any failure is an error, and nothing comes out.
  reader->SetFileName(table.c_str());
  reader->StrictOn();
  ASSERT_EQ(UpdateQuietly(reader, &errors), 0);
  EXPECT_NE(errors.find(":4: bad number"), std::string::npos) << errors;
  EXPECT_EQ(reader->GetOutput()->GetNumberOfPartitionedDataSets(), 0u);
  EXPECT_EQ(reader->GetLeavesOutput()->GetNumberOfPartitionedDataSets(), 0u);

  // A table without the needed columns, or no forest at all, is always an error.
  WriteText(folder + "/nocols.csv", "file,x,y\ngood.obj,0,0\n");
  reader->StrictOff();
  reader->SetFileName((folder + "/nocols.csv").c_str());
  ASSERT_EQ(UpdateQuietly(reader, &errors), 0);
  EXPECT_NE(
    errors.find("nocols.csv:1: the placement table's header has no column 'z'"), std::string::npos)
    << errors;
  reader->SetFileName((folder + "/no-such-forest").c_str());
  ASSERT_EQ(UpdateQuietly(reader, &errors), 0);
  EXPECT_NE(errors.find("no-such-forest"), std::string::npos);
}

TEST(ForestReader, ForestOfWhichNoTreeLoadsFailsWithoutStrict)
{
  const std::string folder = Folder("none-loaded");
  SmallTree(folder, "good", 2);
  WriteText(folder + "/garbage.obj", "v 1 2\nf 1 2 3\n");
  const std::string table = folder + "/stand.csv";
  WriteText(table, "file,x,y,z\nmissing.obj,0,0,0\ngarbage.obj,1,0,0\ngood.obj,2,0,0\n");
  WriteText(folder + "/none.csv", "file,x,y,z\nmissing.obj,0,0,0\ngarbage.obj,1,0,0\n");
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName((folder + "/none.csv").c_str());
  std::string errors;
  ASSERT_EQ(UpdateQuietly(reader, &errors), 0);
  EXPECT_NE(errors.find("No tree of the forest " + folder + "/none.csv loaded"), std::string::npos)
    << errors;
  EXPECT_NE(errors.find("none.csv:2: no such tree file"), std::string::npos) << errors;
  EXPECT_NE(errors.find("none.csv:3: "), std::string::npos) << errors;
  EXPECT_EQ(reader->GetFailures().size(), 2u);
  EXPECT_EQ(reader->GetOutput()->GetNumberOfPartitionedDataSets(), 0u);
  EXPECT_EQ(reader->GetLeavesOutput()->GetNumberOfPartitionedDataSets(), 0u);

  // A piece that holds only failed trees is no error: the other piece has the good one.
  reader->SetFileName(table.c_str());
  vtkNew<MessageCollector> quiet;
  reader->AddObserver(vtkCommand::WarningEvent, quiet);
  reader->AddObserver(vtkCommand::ErrorEvent, quiet);
  ASSERT_EQ(reader->UpdatePiece(0, 2, 0), 1) << quiet->Errors;
  EXPECT_EQ(reader->GetFailures().size(), 1u);
  ASSERT_EQ(reader->UpdatePiece(1, 2, 0), 1) << quiet->Errors;
  EXPECT_NE(Tree(reader->GetOutput(), 2), nullptr);
  EXPECT_TRUE(quiet->Errors.empty()) << quiet->Errors;
}

TEST(ForestReader, VtpFormsThatCrashVTKsXMLReaderAreRefusedByName)
{
  // The files that crash VTK 9.1's vtkXMLPolyDataReader (Testing/Fuzz/vtk-xml-reader-crashes):
  // the forest lists each one beside a good tree, and loads the good tree.
  const std::string folder = Folder("vtp-crashes");
  SmallTree(folder, "good", 2);
  const std::filesystem::path crashes =
    std::filesystem::path(TREEREMODEL_TEST_DATA) / ".." / "Fuzz" / "vtk-xml-reader-crashes";
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(crashes))
  {
    if (entry.path().extension() == ".vtp")
    {
      names.push_back(entry.path().filename().string());
      std::filesystem::copy_file(entry.path(),
        folder + "/" + names.back(),
        std::filesystem::copy_options::overwrite_existing);
    }
  }
  ASSERT_GE(names.size(), 3u);
  std::string list = "good.obj\n";
  for (const std::string& name : names)
  {
    list += name + "\n";
  }
  WriteText(folder + "/trees.list", list);
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName((folder + "/trees.list").c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  const std::vector<std::string> failed = Failed(reader->GetOutput());
  ASSERT_EQ(failed.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i)
  {
    EXPECT_EQ(failed[i].rfind(folder + "/trees.list:" + std::to_string(i + 2) + ": ", 0), 0u)
      << failed[i];
    EXPECT_NE(failed[i].find(names[i] + ": <VTKFile"), std::string::npos) << failed[i];
  }
  EXPECT_NE(Tree(reader->GetOutput(), 0), nullptr);
}

TEST(ForestReader, PiecesSplitTheTreesWithNoneTwiceAndNoneMissing)
{
  const std::string folder = Folder("pieces");
  SmallTree(folder, "t", 1);
  std::string rows = "file,x,y,z\n";
  const int trees = 7;
  for (int i = 0; i < trees; ++i)
  {
    rows += "t.obj," + std::to_string(3 * i) + ",0,0\n";
  }
  WriteText(folder + "/stand.csv", rows);
  for (int pieces : { 1, 2, 3, 8 })
  {
    std::multiset<vtkIdType> seen;
    for (int piece = 0; piece < pieces; ++piece)
    {
      vtkNew<vtkTreeForestReader> reader;
      reader->SetFileName((folder + "/stand.csv").c_str());
      reader->UpdatePiece(piece, pieces, 0);
      vtkPartitionedDataSetCollection* forest = reader->GetOutput();
      ASSERT_EQ(forest->GetNumberOfPartitionedDataSets(), static_cast<unsigned>(trees));
      for (unsigned b = 0; b < static_cast<unsigned>(trees); ++b)
      {
        if (vtkPolyData* tree = Tree(forest, b))
        {
          seen.insert(IdOf(tree, "ForestTreeId"));
          EXPECT_EQ(IdOf(tree, "ForestTreeId"), static_cast<vtkIdType>(b));
        }
      }
    }
    ASSERT_EQ(seen.size(), static_cast<std::size_t>(trees)) << pieces << " pieces";
    for (vtkIdType i = 0; i < trees; ++i)
    {
      EXPECT_EQ(seen.count(i), 1u) << "tree " << i << " of " << pieces << " pieces";
    }
  }
}

TEST(ForestRemodeler, EachTreeEqualsItsFileRemodelledAloneAndInstancesShare)
{
  const std::string folder = Folder("remodel");
  const std::string table = PlacementTable(folder);
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName(table.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  vtkSMPTools::Initialize(2);
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  vtkPartitionedDataSetCollection* meshes = remodeler->GetForestOutput(0);
  vtkPartitionedDataSetCollection* skeletons = remodeler->GetForestOutput(1);
  vtkPartitionedDataSetCollection* leaves = remodeler->GetForestOutput(2);
  ASSERT_NE(meshes, nullptr);
  ASSERT_NE(skeletons, nullptr);
  ASSERT_NE(leaves, nullptr);
  EXPECT_EQ(remodeler->GetOutput(), nullptr) << "a forest gives collections";
  ASSERT_EQ(meshes->GetNumberOfPartitionedDataSets(), 5u);
  EXPECT_EQ(Name(meshes, 2), "oak#3");
  EXPECT_NE(meshes->GetFieldData()->GetAbstractArray("ForestUpAxis"), nullptr);
  for (const char* stem : { "oak", "ash" })
  {
    vtkNew<vtkXfrogReader> file;
    file->SetFileName((folder + "/" + stem + ".obj").c_str());
    vtkNew<vtkTreeRemodeler> alone;
    alone->SetInputConnection(file->GetOutputPort(0));
    alone->SetLeavesConnection(file->GetOutputPort(1));
    alone->Update();
    vtkPolyData* mesh = alone->GetOutput();
    ASSERT_GT(mesh->GetNumberOfCells(), 0);
    for (unsigned b = 0; b < 5; ++b)
    {
      if (Name(meshes, b).rfind(stem, 0) != 0)
      {
        continue;
      }
      vtkPolyData* tree = Tree(meshes, b);
      ASSERT_NE(tree, nullptr);
      EXPECT_EQ(tree->GetNumberOfCells(), mesh->GetNumberOfCells());
      EXPECT_EQ(MaxDifference(tree->GetPoints()->GetData(), mesh->GetPoints()->GetData()), 0.0);
      for (const char* array : { "BoneStart", "BoneParent", "BoneLevel" })
      {
        EXPECT_EQ(
          MaxDifference(vtkDataArray::SafeDownCast(tree->GetFieldData()->GetAbstractArray(array)),
            vtkDataArray::SafeDownCast(mesh->GetFieldData()->GetAbstractArray(array))),
          0.0)
          << array;
      }
      for (const char* array : { "BoneIds", "BoneWeights" })
      {
        EXPECT_EQ(MaxDifference(
                    tree->GetPointData()->GetArray(array), mesh->GetPointData()->GetArray(array)),
          0.0)
          << array;
      }
      EXPECT_EQ(
        Tree(skeletons, b)->GetNumberOfCells(), alone->GetSkeletonOutput()->GetNumberOfCells());
      EXPECT_EQ(Tree(leaves, b)->GetNumberOfCells(), alone->GetLeavesOutput()->GetNumberOfCells());
      EXPECT_GT(Tree(leaves, b)->GetNumberOfCells(), 0);
      EXPECT_EQ(IdOf(tree, "ForestTreeId"), static_cast<vtkIdType>(b));
      EXPECT_NE(tree->GetFieldData()->GetAbstractArray("TreePlacement"), nullptr);
    }
  }
  // One remodel per source: the instances share it.
  EXPECT_EQ(Tree(meshes, 0)->GetPoints(), Tree(meshes, 2)->GetPoints());
  EXPECT_EQ(Tree(meshes, 0)->GetPoints(), Tree(meshes, 3)->GetPoints());
  EXPECT_EQ(Tree(meshes, 1)->GetPoints(), Tree(meshes, 4)->GetPoints());
  EXPECT_NE(Tree(meshes, 0)->GetPoints(), Tree(meshes, 1)->GetPoints());
  EXPECT_NE(Tree(meshes, 0)->GetFieldData(), Tree(meshes, 2)->GetFieldData());
  vtkSMPTools::Initialize(0);
}

TEST(ForestRemodeler, TreeThatFailsIsReportedOrFailsWhenStrict)
{
  const std::string folder = Folder("remodel-bad");
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName(SmallTree(folder, "fine", 9).c_str());
  reader->Update();
  vtkNew<vtkPartitionedDataSetCollection> forest;
  forest->SetNumberOfPartitionedDataSets(3);
  forest->SetPartition(0, 0, Tree(reader->GetOutput(), 0));
  vtkNew<vtkPolyData> broken; // no branches: the skeleton stage fails
  vtkNew<vtkStringArray> source;
  source->SetName("TreeSource");
  source->InsertNextValue("broken.obj");
  broken->GetFieldData()->AddArray(source);
  forest->SetPartition(1, 0, broken);
  forest->SetPartitionedDataSet(2, vtkNew<vtkPartitionedDataSet>()); // another rank's tree
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputData(forest);
  std::string errors, warnings;
  ASSERT_EQ(UpdateQuietly(remodeler, &errors, &warnings), 1) << errors;
  vtkPartitionedDataSetCollection* meshes = remodeler->GetForestOutput(0);
  ASSERT_EQ(meshes->GetNumberOfPartitionedDataSets(), 3u);
  ASSERT_NE(Tree(meshes, 0), nullptr);
  EXPECT_GT(Tree(meshes, 0)->GetNumberOfCells(), 0);
  EXPECT_EQ(meshes->GetPartitionedDataSet(1)->GetNumberOfPartitions(), 0u);
  EXPECT_EQ(meshes->GetPartitionedDataSet(2)->GetNumberOfPartitions(), 0u);
  ASSERT_EQ(Failed(meshes).size(), 1u);
  EXPECT_EQ(Failed(meshes)[0].rfind("broken.obj: ", 0), 0u) << Failed(meshes)[0];
  EXPECT_NE(warnings.find("broken.obj"), std::string::npos);
  remodeler->StrictOn();
  ASSERT_EQ(UpdateQuietly(remodeler, &errors), 0);
  EXPECT_NE(errors.find("broken.obj"), std::string::npos);
  EXPECT_EQ(remodeler->GetForestOutput(0)->GetNumberOfPartitionedDataSets(), 0u);
  EXPECT_EQ(remodeler->GetForestOutput(2)->GetNumberOfPartitionedDataSets(), 0u);

  // Every tree failing is an error without Strict too, naming the first failure.
  vtkNew<vtkPartitionedDataSetCollection> allBroken;
  allBroken->SetNumberOfPartitionedDataSets(2);
  allBroken->SetPartition(0, 0, broken);
  allBroken->SetPartitionedDataSet(1, vtkNew<vtkPartitionedDataSet>());
  remodeler->StrictOff();
  remodeler->SetInputData(allBroken);
  ASSERT_EQ(UpdateQuietly(remodeler, &errors), 0);
  EXPECT_NE(errors.find("No tree of the forest"), std::string::npos) << errors;
  EXPECT_NE(errors.find("broken.obj"), std::string::npos) << errors;
  EXPECT_EQ(remodeler->GetForestOutput(0)->GetNumberOfPartitionedDataSets(), 0u);
}

// A stand of sources without leaves holds one empty leaf block per source, not one per
// instance, in the reader's and the remodeler's leaves; sources with leaves keep a block of
// their own per instance (their own ForestTreeId).
TEST(ForestRemodeler, InstancesOfASourceWithoutLeavesShareOneEmptyLeafBlock)
{
  const std::string folder = Folder("shared-no-leaves");
  SmallTree(folder, "bare", 5);
  SmallTree(folder, "pine", 11);
  SmallTree(folder, "leafy", 6, true);
  WriteText(folder + "/stand.csv",
    "file,x,y,z\n"
    "bare.obj,0,0,0\n"
    "leafy.obj,10,0,0\n"
    "bare.obj,20,0,0\n"
    "leafy.obj,30,0,0\n"
    "pine.obj,40,0,0\n"
    "bare.obj,50,0,0\n"
    "pine.obj,60,0,0\n");
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName((folder + "/stand.csv").c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  vtkPartitionedDataSetCollection* meshes = remodeler->GetForestOutput(0);
  ASSERT_EQ(meshes->GetNumberOfPartitionedDataSets(), 7u);
  const std::vector<unsigned> bare = { 0, 2, 5 }, pine = { 4, 6 }, leafy = { 1, 3 };
  for (vtkPartitionedDataSetCollection* leaves :
    { reader->GetLeavesOutput(), remodeler->GetForestOutput(2) })
  {
    SCOPED_TRACE(leaves == reader->GetLeavesOutput() ? "reader" : "remodeler");
    ASSERT_EQ(leaves->GetNumberOfPartitionedDataSets(), 7u);
    for (const std::vector<unsigned>* source : { &bare, &pine })
    {
      vtkPolyData* first = Tree(leaves, source->front());
      ASSERT_NE(first, nullptr);
      EXPECT_EQ(first->GetNumberOfPoints(), 0);
      EXPECT_EQ(first->GetNumberOfCells(), 0);
      for (unsigned b : *source)
      {
        EXPECT_EQ(Tree(leaves, b), first) << "block " << b << " shares its source's";
        EXPECT_EQ(IdOf(Tree(leaves, b), "TreeSourceId"), IdOf(Tree(meshes, b), "TreeSourceId"));
      }
    }
    EXPECT_NE(Tree(leaves, bare.front()), Tree(leaves, pine.front())) << "one per source";
    EXPECT_EQ(IdOf(Tree(leaves, 0), "ForestTreeId"), -1) << "no one instance's";
    for (unsigned b : leafy)
    {
      ASSERT_NE(Tree(leaves, b), nullptr);
      EXPECT_GT(Tree(leaves, b)->GetNumberOfCells(), 0);
      EXPECT_EQ(IdOf(Tree(leaves, b), "ForestTreeId"), static_cast<vtkIdType>(b));
    }
    EXPECT_NE(Tree(leaves, 1), Tree(leaves, 3));
    EXPECT_EQ(Tree(leaves, 1)->GetPoints(), Tree(leaves, 3)->GetPoints());
  }
  // The bark and the skeleton stay one block per instance, with its own field data.
  for (unsigned b = 0; b < 7; ++b)
  {
    ASSERT_NE(Tree(meshes, b), nullptr);
    EXPECT_EQ(IdOf(Tree(meshes, b), "ForestTreeId"), static_cast<vtkIdType>(b));
    EXPECT_EQ(
      IdOf(Tree(remodeler->GetForestOutput(1), b), "ForestTreeId"), static_cast<vtkIdType>(b));
  }
}

// What the reader counts (tree-remodel info): the forest's trees, the distinct source trees
// and the distinct files, split or not.
TEST(ForestReader, CountsTreesSourceTreesAndFiles)
{
  const std::string folder = Folder("counts");
  TreeGeneratorOptions options;
  options.Seed = 4;
  options.Levels = 2;
  options.ChildrenPerBranch = { 4 };
  options.SectionsPerBranch = 4;
  options.Trees = 3;
  std::string error;
  ASSERT_TRUE(WriteXfrogObjFile(GenerateTree(options), options, folder + "/three.obj", error))
    << error;
  SmallTree(folder, "one", 2);
  WriteText(folder + "/stand.csv",
    "file,x,y,z\nthree.obj,0,0,0\none.obj,10,0,0\nthree.obj,20,0,0\ngone.obj,30,0,0\n");
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName((folder + "/stand.csv").c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  EXPECT_EQ(reader->GetNumberOfTrees(), 3 + 1 + 3 + 1) << "each row of three.obj: 3 blocks";
  EXPECT_EQ(reader->GetNumberOfSources(), 3 + 1);
  EXPECT_EQ(reader->GetNumberOfSourceFiles(), 2) << "gone.obj was not read";
  EXPECT_EQ(reader->GetFailures().size(), 1u);
  reader->SplitTreesOff();
  ASSERT_EQ(UpdateQuietly(reader), 1);
  EXPECT_EQ(reader->GetNumberOfTrees(), 4);
  EXPECT_EQ(reader->GetNumberOfSources(), 2);
  EXPECT_EQ(reader->GetNumberOfSourceFiles(), 2);
}

TEST(ForestWind, GustFrontShiftsEachTreeByItsPositionDownwind)
{
  const std::string folder = Folder("wind");
  SmallTree(folder, "t", 11);
  const double speed = 4.0, distance = 6.0;
  // Two trees at one place, one a gust front's `distance` downwind, one across the wind.
  WriteText(
    folder + "/stand.csv", "file,x,y,z\nt.obj,0,0,0\nt.obj,0,0,0\nt.obj,6,0,0\nt.obj,0,0,6\n");
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName((folder + "/stand.csv").c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort());
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputConnection(remodeler->GetOutputPort());
  wind->SetWindDirection(1, 0, 0);
  wind->SetGustFrontSpeed(speed);
  auto posesAt = [&](double time)
  {
    wind->UpdateTimeStep(time);
    auto* forest = vtkPartitionedDataSetCollection::SafeDownCast(wind->GetOutputDataObject(0));
    std::vector<vtkSmartPointer<vtkDataArray>> poses;
    for (unsigned b = 0; forest && b < forest->GetNumberOfPartitionedDataSets(); ++b)
    {
      vtkPolyData* tree = Tree(forest, b);
      auto copy = vtkSmartPointer<vtkDataArray>::Take(tree
          ? vtkDataArray::SafeDownCast(tree->GetFieldData()->GetArray("BonePose"))->NewInstance()
          : nullptr);
      if (copy)
      {
        copy->DeepCopy(tree->GetFieldData()->GetArray("BonePose"));
      }
      poses.push_back(copy);
    }
    return poses;
  };
  const double t = 3.0;
  const auto now = posesAt(t);
  ASSERT_EQ(now.size(), 4u);
  for (const auto& p : now)
  {
    ASSERT_NE(p, nullptr);
  }
  EXPECT_EQ(MaxDifference(now[0], now[1]), 0.0) << "trees at one place pose alike";
  EXPECT_EQ(MaxDifference(now[0], now[3]), 0.0)
    << "across the wind, the front reaches both at once";
  EXPECT_GT(MaxDifference(now[0], now[2]), 1e-4) << "downwind, the front comes later";
  const auto earlier = posesAt(t - distance / speed);
  EXPECT_LT(MaxDifference(now[2], earlier[0]), 1e-6)
    << "the downwind tree poses now as the upwind one did distance/speed before";
  // Per-instance poses, shared geometry.
  auto* forest = vtkPartitionedDataSetCollection::SafeDownCast(wind->GetOutputDataObject(0));
  EXPECT_EQ(Tree(forest, 0)->GetPoints(), Tree(forest, 2)->GetPoints());
  EXPECT_NE(Tree(forest, 0)->GetFieldData()->GetArray("BonePose"),
    Tree(forest, 2)->GetFieldData()->GetArray("BonePose"));

  // The refinement takes the collection too, tree by tree.
  vtkNew<vtkTreeRefinement> refinement;
  refinement->SetInputConnection(wind->GetOutputPort());
  ASSERT_EQ(UpdateQuietly(refinement), 1);
  auto* refined = vtkPartitionedDataSetCollection::SafeDownCast(refinement->GetOutputDataObject(0));
  ASSERT_NE(refined, nullptr);
  ASSERT_EQ(refined->GetNumberOfPartitionedDataSets(), 4u);
  for (unsigned b = 0; b < 4; ++b)
  {
    ASSERT_NE(Tree(refined, b), nullptr);
    EXPECT_GT(Tree(refined, b)->GetNumberOfCells(), Tree(forest, b)->GetNumberOfCells());
  }
}

TEST(ForestWriter, VtpcRoundTripKeepsBlocksNamesAndFieldData)
{
  const std::string folder = Folder("vtpc");
  const std::string table = PlacementTable(folder);
  WriteText(table, "file,x,y,z\noak.obj,0,0,0\nmissing.obj,1,0,0\nash.obj,2,0,0\n");
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName(table.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort());
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  vtkNew<vtkXMLPartitionedDataSetCollectionWriter> writer;
  writer->SetInputData(remodeler->GetForestOutput(0));
  writer->SetFileName((folder + "/forest.vtpc").c_str());
  ASSERT_EQ(writer->Write(), 1);
  vtkNew<vtkXMLPartitionedDataSetCollectionReader> back;
  back->SetFileName((folder + "/forest.vtpc").c_str());
  back->Update();
  auto* forest = vtkPartitionedDataSetCollection::SafeDownCast(back->GetOutputDataObject(0));
  ASSERT_NE(forest, nullptr);
  ASSERT_EQ(forest->GetNumberOfPartitionedDataSets(), 3u);
  EXPECT_EQ(Name(forest, 0), "oak#1");
  EXPECT_EQ(Name(forest, 2), "ash#3");
  ASSERT_NE(Tree(forest, 0), nullptr);
  EXPECT_EQ(Tree(forest, 0)->GetNumberOfCells(),
    Tree(remodeler->GetForestOutput(0), 0)->GetNumberOfCells());
  EXPECT_EQ(IdOf(Tree(forest, 2), "ForestTreeId"), 2);
  EXPECT_EQ(forest->GetPartitionedDataSet(1)->GetNumberOfPartitions(), 0u);
}

namespace
{
/// A generated plot of `trees` trees as one SimpleForest table, `folder`/plot.csv, and each
/// tree's own rows (the same ids) as `folder`/tree<t>.csv; the ground truth.
GeneratedQSM QSMPlot(const std::string& folder, int trees)
{
  TreeGeneratorOptions options;
  options.Seed = 21;
  options.Levels = 3;
  options.ChildrenPerBranch = { 4, 2 };
  options.SectionsPerBranch = 5;
  options.Trees = trees;
  const QSMGeneratorOptions format;
  GeneratedQSM plot = GenerateQSM(options, format);
  const std::string text = QSMText(plot, format);
  WriteText(folder + "/plot.csv", text);
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
  {
    lines.push_back(text.substr(start, end - start + 1));
  }
  if (lines.size() != plot.Cylinders.size() + 1)
  {
    throw std::runtime_error("the plot's rows are not one per cylinder");
  }
  for (int t = 0; t < trees; ++t)
  {
    std::string rows = lines[0];
    for (std::size_t c = 0; c < plot.Cylinders.size(); ++c)
    {
      // Rows are in id order, one per cylinder (checked by the ids the reader keeps).
      if (plot.Tree.Branches[plot.Cylinders[c].Branch].Tree == t)
      {
        rows += lines[c + 1];
      }
    }
    WriteText(folder + "/tree" + std::to_string(t) + ".csv", rows);
  }
  return plot;
}

std::set<vtkIdType> CylinderIdsOf(vtkPolyData* tree)
{
  std::set<vtkIdType> ids;
  vtkDataArray* a = tree->GetFieldData()->GetArray("QSMCylinderIds");
  for (vtkIdType i = 0; a && i < a->GetNumberOfTuples(); ++i)
  {
    ids.insert(static_cast<vtkIdType>(a->GetComponent(i, 0)));
  }
  return ids;
}

std::vector<std::string> Strings(vtkPolyData* data, const char* name)
{
  std::vector<std::string> values;
  auto* a = vtkStringArray::SafeDownCast(data->GetFieldData()->GetAbstractArray(name));
  for (vtkIdType i = 0; a && i < a->GetNumberOfValues(); ++i)
  {
    values.push_back(a->GetValue(i));
  }
  return values;
}

bool Inside(const double inner[6], const double outer[6], double tolerance)
{
  for (int k = 0; k < 3; ++k)
  {
    if (inner[2 * k] < outer[2 * k] - tolerance || inner[2 * k + 1] > outer[2 * k + 1] + tolerance)
    {
      return false;
    }
  }
  return true;
}
} // namespace

TEST(ForestSplit, QSMPlotGivesOneSkeletonPerTreeEqualToThatTreeAlone)
{
  const std::string folder = Folder("split-qsm");
  const int trees = 3;
  const GeneratedQSM truth = QSMPlot(folder, trees);
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName((folder + "/plot.csv").c_str());
  EXPECT_TRUE(reader->GetSplitTrees()) << "on by default";
  ASSERT_EQ(UpdateQuietly(reader), 1);
  vtkPartitionedDataSetCollection* forest = reader->GetOutput();
  ASSERT_EQ(forest->GetNumberOfPartitionedDataSets(), static_cast<unsigned>(trees));
  EXPECT_EQ(reader->GetNumberOfSources(), trees);
  for (int t = 0; t < trees; ++t)
  {
    SCOPED_TRACE("tree " + std::to_string(t));
    const auto b = static_cast<unsigned>(t);
    EXPECT_EQ(Name(forest, b), "plot#tree" + std::to_string(t));
    vtkPolyData* tree = Tree(forest, b);
    ASSERT_NE(tree, nullptr);
    EXPECT_EQ(IdOf(tree, "ForestTreeId"), t);
    EXPECT_EQ(IdOf(tree, "TreeSourceId"), t) << "each tree its own source";
    auto* source =
      vtkStringArray::SafeDownCast(tree->GetFieldData()->GetAbstractArray("TreeSource"));
    ASSERT_NE(source, nullptr);
    EXPECT_EQ(source->GetValue(0), folder + "/plot.csv#tree" + std::to_string(t));

    // The truth: this tree's cylinders, and the box around their ends.
    std::set<vtkIdType> ids;
    double box[6] = { HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL };
    for (const auto& cylinder : truth.Cylinders)
    {
      if (truth.Tree.Branches[cylinder.Branch].Tree == t)
      {
        ids.insert(static_cast<vtkIdType>(cylinder.Id));
        for (const glm::dvec3& p : { cylinder.Start, cylinder.End })
        {
          for (int k = 0; k < 3; ++k)
          {
            box[2 * k] = std::min(box[2 * k], p[k]);
            box[2 * k + 1] = std::max(box[2 * k + 1], p[k]);
          }
        }
      }
    }
    ASSERT_FALSE(ids.empty());
    EXPECT_EQ(CylinderIdsOf(tree), ids);
    double bounds[6];
    tree->GetBounds(bounds);
    EXPECT_TRUE(Inside(bounds, box, 1e-9));
    EXPECT_TRUE(Inside(box, bounds, 0.05 * (box[3] - box[2]))) << "the whole tree is there";
    vtkDataArray* treeIds = tree->GetCellData()->GetArray("TreeId");
    ASSERT_NE(treeIds, nullptr);
    EXPECT_EQ(treeIds->GetRange()[0], 0.0);
    EXPECT_EQ(treeIds->GetRange()[1], 0.0);

    // The same skeleton as the tree's own rows read alone.
    vtkNew<vtkQSMReader> alone;
    alone->SetFileName((folder + "/tree" + std::to_string(t) + ".csv").c_str());
    ASSERT_EQ(UpdateQuietly(alone), 1);
    vtkPolyData* own = alone->GetOutput();
    ASSERT_EQ(tree->GetNumberOfCells(), own->GetNumberOfCells());
    EXPECT_EQ(MaxDifference(tree->GetPoints()->GetData(), own->GetPoints()->GetData()), 0.0);
    for (const char* array :
      { "BoneId", "BranchId", "ParentBoneId", "Level", "QSMCylinderId", "QSMCylinderCount" })
    {
      EXPECT_EQ(
        MaxDifference(tree->GetCellData()->GetArray(array), own->GetCellData()->GetArray(array)),
        0.0)
        << array;
    }
    for (const char* array : { "BranchParent",
           "BranchFirstBone",
           "BranchAttachBone",
           "BranchAttachParameter",
           "QSMBranchId",
           "QSMCylinderBone",
           "QSMCylinderIds" })
    {
      EXPECT_EQ(
        MaxDifference(tree->GetFieldData()->GetArray(array), own->GetFieldData()->GetArray(array)),
        0.0)
        << array;
    }
    EXPECT_EQ(MaxDifference(
                tree->GetPointData()->GetArray("Width"), own->GetPointData()->GetArray("Width")),
      0.0);
    // The names, but for the stem's: the plot numbers its stems.
    std::vector<std::string> branchNames = Strings(tree, "BranchName");
    ASSERT_FALSE(branchNames.empty());
    EXPECT_EQ(branchNames[0], "Stem" + std::to_string(t + 1));
    branchNames[0] = "Stem";
    EXPECT_EQ(branchNames, Strings(own, "BranchName"));
  }

  // Without the split: the file is one block of three trees.
  reader->SplitTreesOff();
  ASSERT_EQ(UpdateQuietly(reader), 1);
  ASSERT_EQ(reader->GetOutput()->GetNumberOfPartitionedDataSets(), 1u);
  EXPECT_EQ(Name(reader->GetOutput(), 0), "plot");
  ASSERT_NE(Tree(reader->GetOutput(), 0), nullptr);
  EXPECT_EQ(
    Tree(reader->GetOutput(), 0)->GetCellData()->GetArray("TreeId")->GetRange()[1], trees - 1.0);
}

TEST(ForestSplit, RemodelerRemodelsEveryTreeOfAPlotAsThatTreeAlone)
{
  const std::string folder = Folder("split-remodel");
  const int trees = 3;
  QSMPlot(folder, trees);
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName((folder + "/plot.csv").c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  vtkPartitionedDataSetCollection* meshes = remodeler->GetForestOutput(0);
  ASSERT_NE(meshes, nullptr);
  ASSERT_EQ(meshes->GetNumberOfPartitionedDataSets(), static_cast<unsigned>(trees));
  EXPECT_TRUE(Failed(meshes).empty());
  for (int t = 0; t < trees; ++t)
  {
    SCOPED_TRACE("tree " + std::to_string(t));
    vtkPolyData* mesh = Tree(meshes, static_cast<unsigned>(t));
    ASSERT_NE(mesh, nullptr);
    vtkDataArray* baseRing = mesh->GetFieldData()->GetArray("BaseRing");
    ASSERT_NE(baseRing, nullptr);
    EXPECT_EQ(baseRing->GetNumberOfValues(), 4) << "one trunk base: one tree";
    vtkNew<vtkQSMReader> file;
    file->SetFileName((folder + "/tree" + std::to_string(t) + ".csv").c_str());
    vtkNew<vtkTreeRemodeler> alone;
    alone->SetInputConnection(file->GetOutputPort());
    ASSERT_EQ(UpdateQuietly(alone), 1);
    ASSERT_EQ(mesh->GetNumberOfCells(), alone->GetOutput()->GetNumberOfCells());
    EXPECT_EQ(
      MaxDifference(mesh->GetPoints()->GetData(), alone->GetOutput()->GetPoints()->GetData()), 0.0);
    EXPECT_EQ(MaxDifference(mesh->GetPointData()->GetArray("BoneIds"),
                alone->GetOutput()->GetPointData()->GetArray("BoneIds")),
      0.0);
  }

  // A tree that fails to remodel is named by its file and tree; the others remodel.
  vtkNew<vtkPartitionedDataSetCollection> forest;
  forest->ShallowCopy(reader->GetOutput());
  vtkNew<vtkPolyData> broken; // tree 1's field data (its name), no bones
  broken->GetFieldData()->ShallowCopy(Tree(reader->GetOutput(), 1)->GetFieldData());
  forest->SetPartition(1, 0, broken);
  vtkNew<vtkTreeRemodeler> again;
  again->SetInputData(forest);
  ASSERT_EQ(UpdateQuietly(again), 1);
  ASSERT_EQ(Failed(again->GetForestOutput(0)).size(), 1u);
  EXPECT_EQ(Failed(again->GetForestOutput(0))[0].rfind(folder + "/plot.csv#tree1: ", 0), 0u)
    << Failed(again->GetForestOutput(0))[0];
  EXPECT_NE(Tree(again->GetForestOutput(0), 0), nullptr);
  EXPECT_NE(Tree(again->GetForestOutput(0), 2), nullptr);
}

TEST(ForestSplit, PiecesAndPlacementsTakeEachTreeOfAPlotOnce)
{
  const std::string folder = Folder("split-pieces");
  const int trees = 3;
  QSMPlot(folder, trees);
  SmallTree(folder, "single", 5);
  // Two rows plant the plot (3 trees each), one the single tree: 7 blocks.
  WriteText(folder + "/stand.csv",
    "file,x,y,z,rotation\nplot.csv,0,0,0,0\nsingle.obj,50,0,0,0\nplot.csv,0,0,80,90\n");
  const std::vector<std::string> names = { "plot#1#tree0",
    "plot#1#tree1",
    "plot#1#tree2",
    "single#2",
    "plot#3#tree0",
    "plot#3#tree1",
    "plot#3#tree2" };
  const vtkIdType sources[7] = { 0, 1, 2, 3, 0, 1, 2 };
  vtkNew<vtkTreeForestReader> whole;
  whole->SetFileName((folder + "/stand.csv").c_str());
  ASSERT_EQ(UpdateQuietly(whole), 1);
  ASSERT_EQ(whole->GetOutput()->GetNumberOfPartitionedDataSets(), names.size());
  EXPECT_EQ(whole->GetNumberOfSources(), 4);
  // Instances of one tree share it; each has its row's placement.
  EXPECT_EQ(Tree(whole->GetOutput(), 1)->GetPoints(), Tree(whole->GetOutput(), 5)->GetPoints());
  EXPECT_NE(Tree(whole->GetOutput(), 1)->GetPoints(), Tree(whole->GetOutput(), 2)->GetPoints());
  auto* m = vtkDoubleArray::SafeDownCast(
    Tree(whole->GetOutput(), 6)->GetFieldData()->GetAbstractArray("TreePlacement"));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->GetValue(11), 80.0);
  for (int pieces : { 2, 3 })
  {
    std::multiset<vtkIdType> seen;
    for (int piece = 0; piece < pieces; ++piece)
    {
      vtkNew<vtkTreeForestReader> reader;
      reader->SetFileName((folder + "/stand.csv").c_str());
      vtkNew<MessageCollector> quiet;
      reader->AddObserver(vtkCommand::WarningEvent, quiet);
      ASSERT_EQ(reader->UpdatePiece(piece, pieces, 0), 1);
      vtkPartitionedDataSetCollection* forest = reader->GetOutput();
      ASSERT_EQ(forest->GetNumberOfPartitionedDataSets(), names.size()) << "piece " << piece;
      for (unsigned b = 0; b < names.size(); ++b)
      {
        EXPECT_EQ(Name(forest, b), names[b]);
        if (vtkPolyData* tree = Tree(forest, b))
        {
          seen.insert(IdOf(tree, "ForestTreeId"));
          EXPECT_EQ(IdOf(tree, "ForestTreeId"), static_cast<vtkIdType>(b));
          EXPECT_EQ(IdOf(tree, "TreeSourceId"), sources[b]) << "the same in every piece";
          EXPECT_EQ(tree->GetNumberOfCells(), Tree(whole->GetOutput(), b)->GetNumberOfCells());
        }
      }
    }
    ASSERT_EQ(seen.size(), names.size()) << pieces << " pieces";
    for (vtkIdType i = 0; i < static_cast<vtkIdType>(names.size()); ++i)
    {
      EXPECT_EQ(seen.count(i), 1u) << "tree " << i << " of " << pieces << " pieces";
    }
  }
}

// One reader asked for several pieces in turn: the tree counts of the files of several trees
// are kept from its first update, so a later piece reads only the files that hold its trees
// (its source counts say which were read), with the same blocks, names and source ids as a
// reader of the whole forest; a file that changes is counted again.
TEST(ForestSplit, OneReaderServingPiecesInTurnReadsOnlyTheFilesOfItsTrees)
{
  const std::string folder = Folder("split-pieces-in-turn");
  auto stand = [&folder](const std::string& stem, int trees, unsigned seed)
  {
    TreeGeneratorOptions options;
    options.Seed = seed;
    options.Levels = 2;
    options.ChildrenPerBranch = { 4 };
    options.SectionsPerBranch = 4;
    options.Trees = trees;
    std::string error;
    if (!WriteXfrogObjFile(GenerateTree(options), options, folder + "/" + stem + ".obj", error))
    {
      throw std::runtime_error(error);
    }
  };
  stand("a", 3, 4);
  stand("b", 2, 5);
  WriteText(folder + "/stand.list", "a.obj\nb.obj\n");
  vtkNew<vtkTreeForestReader> whole;
  whole->SetFileName((folder + "/stand.list").c_str());
  ASSERT_EQ(UpdateQuietly(whole), 1);
  ASSERT_EQ(whole->GetNumberOfTrees(), 5);
  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName((folder + "/stand.list").c_str());
  const int pieces = 5; // one tree each
  for (int piece = 0; piece < pieces; ++piece)
  {
    SCOPED_TRACE("piece " + std::to_string(piece));
    ASSERT_EQ(reader->UpdatePiece(piece, pieces, 0), 1);
    vtkPartitionedDataSetCollection* forest = reader->GetOutput();
    ASSERT_EQ(forest->GetNumberOfPartitionedDataSets(), 5u);
    for (unsigned b = 0; b < 5; ++b)
    {
      EXPECT_EQ(Name(forest, b), Name(whole->GetOutput(), b));
      vtkPolyData* tree = Tree(forest, b);
      EXPECT_EQ(tree != nullptr, b == static_cast<unsigned>(piece));
      if (tree)
      {
        EXPECT_EQ(IdOf(tree, "TreeSourceId"), IdOf(Tree(whole->GetOutput(), b), "TreeSourceId"));
        EXPECT_EQ(tree->GetNumberOfCells(), Tree(whole->GetOutput(), b)->GetNumberOfCells());
      }
    }
    // The first update reads both files to count their trees; later ones only their tree's.
    EXPECT_EQ(reader->GetNumberOfSourceFiles(), piece == 0 ? 2 : 1);
    EXPECT_EQ(reader->GetNumberOfSources(), piece == 0 ? 5 : (piece < 3 ? 3 : 2));
  }
  // b.obj changes (another size): counted again, the blocks follow.
  stand("b", 4, 6);
  reader->Modified();
  ASSERT_EQ(reader->UpdatePiece(4, pieces, 0), 1);
  EXPECT_EQ(reader->GetOutput()->GetNumberOfPartitionedDataSets(), 7u);
  EXPECT_EQ(reader->GetFailures().size(), 0u);
}

TEST(ForestSplit, ObjWithSeveralTrunksGivesEachTreeItsBranchesAndLeaves)
{
  const std::string folder = Folder("split-obj");
  TreeGeneratorOptions options;
  options.Seed = 8;
  options.Levels = 3;
  options.ChildrenPerBranch = { 4, 2 };
  options.SectionsPerBranch = 4;
  options.Leaves = true;
  options.Trees = 3;
  const GeneratedTree truth = GenerateTree(options);
  const std::string path = folder + "/stand.obj";
  std::string error;
  ASSERT_TRUE(WriteXfrogObjFile(truth, options, path, error)) << error;

  // The whole file remodelled as one (the split off): each tree's part, by TreeId.
  vtkNew<vtkXfrogReader> file;
  file->SetFileName(path.c_str());
  vtkNew<vtkTreeRemodeler> all;
  all->SetInputConnection(file->GetOutputPort(0));
  all->SetLeavesConnection(file->GetOutputPort(1));
  ASSERT_EQ(UpdateQuietly(all), 1);
  const vtkIdType allLeaves = file->GetOutput(1)->GetNumberOfCells();
  ASSERT_GT(allLeaves, 0);

  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  vtkPartitionedDataSetCollection* forest = reader->GetOutput();
  ASSERT_EQ(forest->GetNumberOfPartitionedDataSets(), static_cast<unsigned>(options.Trees));
  vtkIdType leaves = 0;
  for (int t = 0; t < options.Trees; ++t)
  {
    SCOPED_TRACE("tree " + std::to_string(t));
    const auto b = static_cast<unsigned>(t);
    EXPECT_EQ(Name(forest, b), "stand#tree" + std::to_string(t));
    vtkPolyData* tree = Tree(forest, b);
    ASSERT_NE(tree, nullptr);
    EXPECT_EQ(IdOf(tree, "TreeSourceId"), t);
    // Its branches are the generator's branches of one tree, all of them.
    std::multiset<std::string> names;
    for (const std::string& name : Strings(tree, "BranchName"))
    {
      names.insert(name);
    }
    std::multiset<std::string> expected;
    for (const auto& branch : truth.Branches)
    {
      if (branch.Tree == t)
      {
        expected.insert(branch.Name);
      }
    }
    EXPECT_EQ(names, expected);
    // Its leaves: on its own branches.
    vtkPolyData* treeLeaves = Tree(reader->GetLeavesOutput(), b);
    ASSERT_NE(treeLeaves, nullptr);
    EXPECT_GT(treeLeaves->GetNumberOfCells(), 0);
    leaves += treeLeaves->GetNumberOfCells();
    vtkDataArray* leafBranch = treeLeaves->GetCellData()->GetArray("BranchId");
    ASSERT_NE(leafBranch, nullptr);
    EXPECT_LT(leafBranch->GetRange()[1], static_cast<double>(names.size()));

    // Remodelled: the whole file's tree t, bone for bone and triangle for triangle.
    vtkPolyData* mesh = Tree(remodeler->GetForestOutput(0), b);
    vtkPolyData* bones = Tree(remodeler->GetForestOutput(1), b);
    ASSERT_TRUE(mesh && bones);
    EXPECT_EQ(mesh->GetFieldData()->GetArray("BaseRing")->GetNumberOfValues(), 4);
    auto countOf = [t](vtkDataArray* ids)
    {
      vtkIdType n = 0;
      for (vtkIdType i = 0; ids && i < ids->GetNumberOfTuples(); ++i)
      {
        n += ids->GetComponent(i, 0) == t ? 1 : 0;
      }
      return n;
    };
    EXPECT_EQ(bones->GetNumberOfCells(),
      countOf(all->GetSkeletonOutput()->GetCellData()->GetArray("TreeId")));
    EXPECT_EQ(
      mesh->GetNumberOfCells(), countOf(all->GetOutput()->GetCellData()->GetArray("TreeId")));
    EXPECT_EQ(
      Tree(remodeler->GetForestOutput(2), b)->GetNumberOfCells(), treeLeaves->GetNumberOfCells());
    EXPECT_EQ(treeLeaves->GetNumberOfCells(),
      countOf(all->GetLeavesOutput()->GetCellData()->GetArray("TreeId")))
      << "the leaves the whole file hangs on tree t";
    double wholeBox[6] = { HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL };
    vtkPolyData* wholeMesh = all->GetOutput();
    vtkDataArray* pointTree = wholeMesh->GetPointData()->GetArray("TreeId");
    for (vtkIdType p = 0; p < wholeMesh->GetNumberOfPoints(); ++p)
    {
      if (pointTree->GetComponent(p, 0) == t)
      {
        double x[3];
        wholeMesh->GetPoint(p, x);
        for (int k = 0; k < 3; ++k)
        {
          wholeBox[2 * k] = std::min(wholeBox[2 * k], x[k]);
          wholeBox[2 * k + 1] = std::max(wholeBox[2 * k + 1], x[k]);
        }
      }
    }
    double box[6];
    mesh->GetBounds(box);
    for (int k = 0; k < 6; ++k)
    {
      EXPECT_NEAR(box[k], wholeBox[k], 1e-9) << "bound " << k;
    }
  }
  EXPECT_EQ(leaves, allLeaves) << "every leaf in one tree";

  // Without the split: one block, all three trees.
  reader->SplitTreesOff();
  ASSERT_EQ(UpdateQuietly(reader), 1);
  ASSERT_EQ(reader->GetOutput()->GetNumberOfPartitionedDataSets(), 1u);
  EXPECT_EQ(
    Tree(reader->GetOutput(), 0)->GetNumberOfCells(), file->GetOutput()->GetNumberOfCells());
}
