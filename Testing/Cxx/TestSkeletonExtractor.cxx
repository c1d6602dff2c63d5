// SPDX-License-Identifier: BSD-3-Clause
// vtkSkeletonExtractor through the pipeline, checked against the generator's ground truth.
#include "TestUtilities.h"

#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSkeletonExtractor.h"
#include "vtkStringArray.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"
#include "vtkXfrogReader.h"

#include <gtest/gtest.h>

#include <map>

using namespace treeremodel;

namespace
{
struct SkeletonTables
{
  vtkStringArray* Name;
  vtkIntArray* Level;
  vtkIntArray* Parent;
  vtkDoubleArray* AttachPoint;
  vtkIntArray* AttachBone;
  vtkIntArray* FirstBone;
  vtkIntArray* NumBones;
};

SkeletonTables Tables(vtkPolyData* skeleton)
{
  vtkFieldData* fd = skeleton->GetFieldData();
  return { vtkStringArray::SafeDownCast(fd->GetAbstractArray("BranchName")),
    vtkIntArray::SafeDownCast(fd->GetArray("BranchLevel")),
    vtkIntArray::SafeDownCast(fd->GetArray("BranchParent")),
    vtkDoubleArray::SafeDownCast(fd->GetArray("BranchAttachPoint")),
    vtkIntArray::SafeDownCast(fd->GetArray("BranchAttachBone")),
    vtkIntArray::SafeDownCast(fd->GetArray("BranchFirstBone")),
    vtkIntArray::SafeDownCast(fd->GetArray("BranchNumberOfBones")) };
}

/// Width of the ground-truth parent polyline at its point closest to `p`.
double WidthAt(const GroundTruthBranch& branch, const glm::dvec3& p)
{
  double best = 1e300, width = branch.Widths.empty() ? 0.0 : branch.Widths[0];
  for (std::size_t j = 0; j + 1 < branch.Joints.size(); ++j)
  {
    const glm::dvec3 a = branch.Joints[j], d = branch.Joints[j + 1] - a;
    const double len2 = glm::dot(d, d);
    const double t = len2 > 0 ? glm::clamp(glm::dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
    const double dist = glm::length(a + t * d - p);
    if (dist < best)
    {
      best = dist;
      width = glm::mix(branch.Widths[j], branch.Widths[j + 1], t);
    }
  }
  return width;
}
} // namespace

TEST(SkeletonExtractor, HierarchyMatchesGroundTruthForEveryLayout)
{
  for (const auto layout : { SectionLayout::Quads,
         SectionLayout::TrianglePairs,
         SectionLayout::Tube,
         SectionLayout::Arbaro })
  {
    for (const bool simplify : { true, false })
    {
      TreeGeneratorOptions options;
      options.Seed = 21;
      options.Levels = 4;
      options.ChildrenPerBranch = { 5, 3, 2 };
      options.Layout = layout;
      options.ReverseSomeBranches = true;
      options.Whorls = layout == SectionLayout::Quads;
      const auto tree = GenerateTree(options);
      const auto path = WriteTemporaryTree(tree, options, "skeleton-layout");

      vtkNew<vtkXfrogReader> reader;
      reader->SetFileName(path.c_str());
      vtkNew<vtkSkeletonExtractor> extractor;
      extractor->SetInputConnection(reader->GetOutputPort());
      extractor->SetSimplify(simplify);
      ASSERT_EQ(UpdateQuietly(extractor), 1);
      vtkPolyData* skeleton = extractor->GetOutput();
      const auto t = Tables(skeleton);
      ASSERT_TRUE(t.Name && t.Level && t.Parent && t.AttachPoint && t.AttachBone && t.FirstBone &&
        t.NumBones);
      ASSERT_EQ(t.Name->GetNumberOfValues(), static_cast<vtkIdType>(tree.Branches.size()));

      std::map<std::string, const GroundTruthBranch*> truthByName;
      for (const auto& b : tree.Branches)
      {
        truthByName[b.Name] = &b;
      }
      auto* boneBranch = vtkIntArray::SafeDownCast(skeleton->GetCellData()->GetArray("BranchId"));
      auto* parentBone =
        vtkIntArray::SafeDownCast(skeleton->GetCellData()->GetArray("ParentBoneId"));
      ASSERT_TRUE(boneBranch && parentBone);
      ASSERT_TRUE(skeleton->GetPointData()->GetArray("Width"));
      ASSERT_TRUE(skeleton->GetCellData()->GetArray("PositionAlongBranch"));

      for (vtkIdType b = 0; b < t.Name->GetNumberOfValues(); ++b)
      {
        const auto& truth = *truthByName.at(t.Name->GetValue(b));
        EXPECT_EQ(t.Level->GetValue(b), truth.Level);
        const int parent = t.Parent->GetValue(b);
        const int firstBone = t.FirstBone->GetValue(b);
        ASSERT_GE(t.NumBones->GetValue(b), 1) << truth.Name;
        if (truth.Parent < 0)
        {
          EXPECT_EQ(parent, -1);
          EXPECT_EQ(parentBone->GetValue(firstBone), -1);
          continue;
        }
        ASSERT_GE(parent, 0) << truth.Name;
        ASSERT_LT(parent, b) << "parents come before children";
        const auto& truthParent = tree.Branches[truth.Parent];
        EXPECT_EQ(t.Name->GetValue(parent), truthParent.Name) << truth.Name;
        double a[3];
        t.AttachPoint->GetTypedTuple(b, a);
        const glm::dvec3 attach(a[0], a[1], a[2]);
        EXPECT_LE(glm::length(attach - truth.AttachPoint),
          0.25 * WidthAt(truthParent, truth.AttachPoint) + 1e-6)
          << truth.Name;
        // The first bone leaves from a bone of the parent.
        const int attachBone = t.AttachBone->GetValue(b);
        EXPECT_EQ(parentBone->GetValue(firstBone), attachBone);
        EXPECT_EQ(boneBranch->GetValue(attachBone), parent);
      }
    }
  }
}

TEST(SkeletonExtractor, OutputSurvivesAVtpRoundTrip)
{
  TreeGeneratorOptions options;
  const auto tree = GenerateTree(options);
  const auto path = WriteTemporaryTree(tree, options, "skeleton-vtp");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkSkeletonExtractor> extractor;
  extractor->SetInputConnection(reader->GetOutputPort());
  ASSERT_EQ(UpdateQuietly(extractor), 1);

  const std::string vtp = TemporaryPath("skeleton.vtp");
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(vtp.c_str());
  writer->SetInputConnection(extractor->GetOutputPort());
  ASSERT_EQ(writer->Write(), 1);
  vtkNew<vtkXMLPolyDataReader> back;
  back->SetFileName(vtp.c_str());
  back->Update();
  vtkPolyData* in = back->GetOutput();
  EXPECT_EQ(in->GetNumberOfCells(), extractor->GetOutput()->GetNumberOfCells());
  for (const char* name : { "BoneId", "BranchId", "Level", "ParentBoneId", "PositionAlongBranch" })
  {
    EXPECT_TRUE(in->GetCellData()->GetArray(name)) << name;
  }
  for (const char* name :
    { "BranchLevel", "BranchParent", "BranchAttachPoint", "BranchAttachBone", "BranchLength" })
  {
    EXPECT_TRUE(in->GetFieldData()->GetArray(name)) << name;
  }
  EXPECT_TRUE(in->GetFieldData()->GetAbstractArray("BranchName"));
}

TEST(SkeletonExtractor, AttachesGroupLessPiecesToTheReadersParents)
{
  // Without branch groups the reader finds each piece's parent from the pieces' geometry
  // (BranchPieceParent, issue 12); the skeleton attaches each piece there, not to whichever
  // branch of the level above passes nearest (in a crowded crown, a cousin crossing its root).
  // With branch groups there is no such parent (-1 everywhere).
  for (const auto grouping : { BranchGrouping::None, BranchGrouping::PerBranch })
  {
    // 1,000 branches, seed 5: a crown where the nearest level-above branch is not the parent
    TreeGeneratorOptions options = OptionsForBranchCount(1000, 4);
    options.Seed = 5;
    options.Layout = SectionLayout::Tube;
    options.Grouping = grouping;
    const auto tree = GenerateTree(options);
    const auto path = WriteTemporaryTree(tree, options, "skeleton-piece-parents");
    vtkNew<vtkXfrogReader> reader;
    reader->SetFileName(path.c_str());
    ASSERT_EQ(UpdateQuietly(reader), 1);
    vtkFieldData* rfd = reader->GetOutput()->GetFieldData();
    auto* readerNames = vtkStringArray::SafeDownCast(rfd->GetAbstractArray("BranchName"));
    auto* readerLevels = vtkIntArray::SafeDownCast(rfd->GetArray("BranchLevel"));
    auto* pieceParents = vtkIntArray::SafeDownCast(rfd->GetArray("BranchPieceParent"));
    ASSERT_TRUE(readerNames && readerLevels && pieceParents);
    ASSERT_EQ(pieceParents->GetNumberOfValues(), readerNames->GetNumberOfValues());

    vtkNew<vtkSkeletonExtractor> extractor;
    extractor->SetInputConnection(reader->GetOutputPort());
    ASSERT_EQ(UpdateQuietly(extractor), 1);
    const auto t = Tables(extractor->GetOutput());
    ASSERT_TRUE(t.Name && t.Parent);
    std::map<std::string, std::string> skeletonParent;
    for (vtkIdType b = 0; b < t.Name->GetNumberOfValues(); ++b)
    {
      const int parent = t.Parent->GetValue(b);
      skeletonParent[t.Name->GetValue(b)] = parent < 0 ? "" : t.Name->GetValue(parent);
    }
    std::size_t named = 0;
    for (vtkIdType b = 0; b < readerNames->GetNumberOfValues(); ++b)
    {
      const int parent = pieceParents->GetValue(b);
      const std::string name = readerNames->GetValue(b);
      if (grouping == BranchGrouping::PerBranch)
      {
        EXPECT_EQ(parent, -1) << name;
        continue;
      }
      ASSERT_LT(parent, readerNames->GetNumberOfValues()) << name;
      EXPECT_EQ(parent < 0, readerLevels->GetValue(b) == 0) << name;
      if (parent >= 0)
      {
        EXPECT_EQ(readerLevels->GetValue(parent), readerLevels->GetValue(b) - 1) << name;
        EXPECT_EQ(skeletonParent.at(name), readerNames->GetValue(parent)) << name;
        ++named;
      }
    }
    if (grouping == BranchGrouping::None)
    {
      EXPECT_EQ(named + 1, static_cast<std::size_t>(readerNames->GetNumberOfValues()));
    }

    // A table of the wrong size is an inconsistent input, not a silent guess.
    vtkNew<vtkPolyData> bad;
    bad->ShallowCopy(reader->GetOutput());
    vtkNew<vtkFieldData> fd;
    fd->DeepCopy(rfd);
    vtkNew<vtkIntArray> shortTable;
    shortTable->SetName("BranchPieceParent");
    shortTable->SetNumberOfValues(2);
    shortTable->FillValue(-1);
    fd->AddArray(shortTable);
    bad->SetFieldData(fd);
    vtkNew<vtkSkeletonExtractor> rejecting;
    rejecting->SetInputData(bad);
    std::string errors;
    EXPECT_EQ(UpdateQuietly(rejecting, &errors), 0);
    EXPECT_NE(errors.find("Inconsistent branch table"), std::string::npos) << errors;
  }
}

TEST(SkeletonExtractor, RejectsInputWithoutBranchTable)
{
  vtkNew<vtkPolyData> plain;
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0, 0, 0);
  points->InsertNextPoint(1, 0, 0);
  points->InsertNextPoint(0, 1, 0);
  plain->SetPoints(points);
  vtkNew<vtkCellArray> polys;
  const vtkIdType tri[3] = { 0, 1, 2 };
  polys->InsertNextCell(3, tri);
  plain->SetPolys(polys);
  vtkNew<vtkSkeletonExtractor> extractor;
  extractor->SetInputData(plain);
  std::string errors;
  EXPECT_EQ(UpdateQuietly(extractor, &errors), 0);
  EXPECT_NE(errors.find("vtkXfrogReader"), std::string::npos) << errors;
  EXPECT_EQ(extractor->GetOutput()->GetNumberOfCells(), 0);
}

TEST(SkeletonExtractor, ReExecutesOnlyWhenAParameterChanges)
{
  TreeGeneratorOptions options;
  const auto tree = GenerateTree(options);
  const auto path = WriteTemporaryTree(tree, options, "skeleton-mtime");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkSkeletonExtractor> extractor;
  extractor->SetInputConnection(reader->GetOutputPort());
  ASSERT_EQ(UpdateQuietly(extractor), 1);
  const auto simplified = extractor->GetOutput()->GetNumberOfCells();
  const auto readTime = reader->GetOutput()->GetMTime();
  extractor->SimplifyOff();
  ASSERT_EQ(UpdateQuietly(extractor), 1);
  EXPECT_EQ(reader->GetOutput()->GetMTime(), readTime) << "the reader must not run again";
  EXPECT_GT(extractor->GetOutput()->GetNumberOfCells(), simplified)
    << "simplification removes bones";
}
