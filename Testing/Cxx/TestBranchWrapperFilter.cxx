// SPDX-License-Identifier: BSD-3-Clause
// vtkBranchWrapper + vtkSkinWeighter through the pipeline, checked with VTK's own
// topology filters (an independent check of the core's manifold claims).
#include "TestUtilities.h"

#include "vtkBranchWrapper.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkFeatureEdges.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkPolyDataConnectivityFilter.h"
#include "vtkSkeletonExtractor.h"
#include "vtkSkinWeighter.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"
#include "vtkXfrogReader.h"

#include "TreeFaceBones.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <utility>

using namespace treeremodel;

namespace
{
struct Pipeline
{
  vtkNew<vtkXfrogReader> Reader;
  vtkNew<vtkSkeletonExtractor> Skeleton;
  vtkNew<vtkBranchWrapper> Wrapper;
  vtkNew<vtkSkinWeighter> Weighter;

  explicit Pipeline(const std::string& path)
  {
    this->Reader->SetFileName(path.c_str());
    this->Skeleton->SetInputConnection(this->Reader->GetOutputPort());
    this->Wrapper->SetInputConnection(this->Skeleton->GetOutputPort());
    this->Weighter->SetInputConnection(this->Wrapper->GetOutputPort());
  }
};

void CheckMesh(vtkPolyData* mesh, const std::string& what)
{
  SCOPED_TRACE(what);
  ASSERT_GT(mesh->GetNumberOfCells(), 0);
  EXPECT_EQ(CountEdges(mesh, false, true), 0) << "non-manifold edges";
  EXPECT_EQ(CountEdges(mesh, true, false), 4) << "only the trunk base is open";

  EXPECT_EQ(CountRegions(mesh), 1) << "one continuous surface";

  // Consistent orientation: every directed edge appears at most once.
  std::set<std::pair<vtkIdType, vtkIdType>> directed;
  vtkNew<vtkIdList> ids;
  vtkCellArray* polys = mesh->GetPolys();
  polys->InitTraversal();
  int repeated = 0;
  while (polys->GetNextCell(ids))
  {
    ASSERT_EQ(ids->GetNumberOfIds(), 3);
    for (int k = 0; k < 3; ++k)
    {
      repeated += !directed.emplace(ids->GetId(k), ids->GetId((k + 1) % 3)).second;
    }
  }
  EXPECT_EQ(repeated, 0) << "inconsistently oriented faces";

  // Weights: four bones per vertex summing to 1, face lists agree with them.
  auto* boneIds = vtkIntArray::SafeDownCast(mesh->GetPointData()->GetArray("BoneIds"));
  auto* boneWeights = vtkFloatArray::SafeDownCast(mesh->GetPointData()->GetArray("BoneWeights"));
  // the per-face lists as the mapper gets them (derived: the weighter does not store them)
  EXPECT_FALSE(treeremodel::HasStoredFaceBones(mesh));
  const treeremodel::FaceBoneArrays lists = treeremodel::FaceBonesOf(mesh);
  auto* offset = vtkIntArray::SafeDownCast(lists.Offset);
  auto* count = vtkIntArray::SafeDownCast(lists.Count);
  auto* faceBones = vtkIntArray::SafeDownCast(lists.Bones);
  auto* faceWeights = vtkFloatArray::SafeDownCast(lists.Weights);
  ASSERT_TRUE(boneIds && boneWeights && offset && count && faceBones && faceWeights);
  ASSERT_EQ(boneIds->GetNumberOfComponents(), 4);
  const vtkIdType numBones = mesh->GetFieldData()->GetArray("BoneStart")->GetNumberOfTuples();
  for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); ++p)
  {
    double sum = 0.0;
    for (int c = 0; c < 4; ++c)
    {
      sum += boneWeights->GetTypedComponent(p, c);
      const int bone = boneIds->GetTypedComponent(p, c);
      ASSERT_LT(bone, numBones);
      ASSERT_TRUE(bone >= 0 || boneWeights->GetTypedComponent(p, c) == 0.0f);
    }
    ASSERT_NEAR(sum, 1.0, 1e-6) << "point " << p;
  }
  auto weightAt = [&](vtkIdType point, int bone)
  {
    for (int c = 0; c < 4; ++c)
    {
      if (boneIds->GetTypedComponent(point, c) == bone)
      {
        return static_cast<double>(boneWeights->GetTypedComponent(point, c));
      }
    }
    return 0.0;
  };
  polys->InitTraversal();
  for (vtkIdType f = 0; polys->GetNextCell(ids); ++f)
  {
    std::set<int> expected;
    for (int k = 0; k < 3; ++k)
    {
      for (int c = 0; c < 4; ++c)
      {
        if (boneIds->GetTypedComponent(ids->GetId(k), c) >= 0)
        {
          expected.insert(boneIds->GetTypedComponent(ids->GetId(k), c));
        }
      }
    }
    std::set<int> listed;
    for (int e = offset->GetValue(f); e < offset->GetValue(f) + count->GetValue(f); ++e)
    {
      const int bone = faceBones->GetValue(e);
      listed.insert(bone);
      for (int k = 0; k < 3; ++k)
      {
        ASSERT_NEAR(faceWeights->GetTypedComponent(e, k), weightAt(ids->GetId(k), bone), 1e-6);
      }
    }
    ASSERT_EQ(listed, expected) << "face " << f;
  }
}
} // namespace

TEST(BranchWrapperFilter, OneClosedManifoldSkinnedMeshForEveryLayout)
{
  for (const auto layout : { SectionLayout::Quads,
         SectionLayout::TrianglePairs,
         SectionLayout::Tube,
         SectionLayout::Arbaro })
  {
    for (const bool whorls : { false, true })
    {
      TreeGeneratorOptions options;
      options.Seed = 3;
      options.Layout = layout;
      options.Whorls = whorls;
      options.Leaves = true;
      const auto path = WriteTemporaryTree(GenerateTree(options), options, "wrap-layout");
      Pipeline pipeline(path);
      ASSERT_EQ(UpdateQuietly(pipeline.Weighter), 1);
      CheckMesh(pipeline.Weighter->GetOutput(),
        "layout " + std::to_string(static_cast<int>(layout)) + (whorls ? " whorls" : ""));
      EXPECT_GT(pipeline.Wrapper->GetTrianglesPerBone(), 2.0);
      EXPECT_LT(pipeline.Wrapper->GetTrianglesPerBone(), 16.0) << "low-poly budget";
      // Construction influences: 4 int bones and 4 float weights per point.
      vtkPointData* pd = pipeline.Wrapper->GetOutput()->GetPointData();
      ASSERT_NE(vtkIntArray::SafeDownCast(pd->GetArray("InfluenceBones")), nullptr);
      ASSERT_NE(vtkFloatArray::SafeDownCast(pd->GetArray("InfluenceWeights")), nullptr);
      EXPECT_EQ(pd->GetArray("InfluenceBones")->GetNumberOfComponents(), 4);
      EXPECT_EQ(pd->GetArray("InfluenceWeights")->GetNumberOfComponents(), 4);
      // consumed by the weights, which replace them: not passed on
      vtkPointData* weighed = pipeline.Weighter->GetOutput()->GetPointData();
      EXPECT_EQ(weighed->GetArray("InfluenceBones"), nullptr);
      EXPECT_EQ(weighed->GetArray("InfluenceWeights"), nullptr);
    }
  }
}

TEST(BranchWrapperFilter, RandomTreesStayManifold)
{
  for (std::uint32_t seed = 1; seed <= 8; ++seed)
  {
    TreeGeneratorOptions options;
    options.Seed = seed;
    options.Levels = 3 + static_cast<int>(seed % 3);
    options.ChildrenPerBranch = { 4, 3, 2, 2 };
    options.ZeroWidthFraction = seed % 2 ? 0.3 : 0.0;
    options.SingleSquareTwigs = seed % 3 == 0;
    const auto path = WriteTemporaryTree(GenerateTree(options), options, "wrap-random");
    Pipeline pipeline(path);
    pipeline.Skeleton->SetSimplify(seed % 2 == 0);
    pipeline.Wrapper->SetWidthModel(
      seed % 4 == 1 ? vtkBranchWrapper::FILE_WIDTHS : vtkBranchWrapper::EXPRESSION_1);
    ASSERT_EQ(UpdateQuietly(pipeline.Weighter), 1) << "seed " << seed;
    CheckMesh(pipeline.Weighter->GetOutput(), "seed " + std::to_string(seed));
  }
}

TEST(BranchWrapperFilter, SavedVtpHoldsEverythingTheMapperNeeds)
{
  TreeGeneratorOptions options;
  const auto path = WriteTemporaryTree(GenerateTree(options), options, "wrap-vtp");
  Pipeline pipeline(path);
  ASSERT_EQ(UpdateQuietly(pipeline.Weighter), 1);
  const std::string vtp = TemporaryPath("mesh.vtp");
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(vtp.c_str());
  writer->SetInputConnection(pipeline.Weighter->GetOutputPort());
  ASSERT_EQ(writer->Write(), 1);
  vtkNew<vtkXMLPolyDataReader> back;
  back->SetFileName(vtp.c_str());
  back->Update();
  vtkPolyData* mesh = back->GetOutput();
  CheckMesh(mesh, "after a .vtp round trip");
  for (const char* name : { "BoneStart",
         "BoneEnd",
         "BoneLength",
         "BoneArcLength",
         "BoneLevel",
         "BoneBranchWidthRange",
         "BoneBranchRootWidth" })
  {
    EXPECT_TRUE(mesh->GetFieldData()->GetArray(name)) << name;
  }
  for (const char* name : { "BranchId", "Level", "FaceArea" })
  {
    EXPECT_TRUE(mesh->GetCellData()->GetArray(name)) << name;
  }
  EXPECT_TRUE(mesh->GetPointData()->GetTCoords());
}

// The bone table is read from the skeleton input (the wrapper frees its own copy of the bones
// before its peak): each bone's row must be that line's joints, arcs, branch and parent.
TEST(BranchWrapperFilter, BoneTableIsTheSkeletonsBones)
{
  TreeGeneratorOptions options;
  options.Seed = 5;
  const auto path = WriteTemporaryTree(GenerateTree(options), options, "wrap-bones");
  Pipeline pipeline(path);
  ASSERT_EQ(UpdateQuietly(pipeline.Wrapper), 1);
  vtkPolyData* skeleton = pipeline.Skeleton->GetOutput();
  vtkPolyData* mesh = pipeline.Wrapper->GetOutput();
  vtkFieldData* table = mesh->GetFieldData();
  vtkFieldData* branches = skeleton->GetFieldData();
  const vtkIdType numBones = skeleton->GetNumberOfCells();
  ASSERT_GT(numBones, 100);
  ASSERT_EQ(table->GetArray("BoneStart")->GetNumberOfTuples(), numBones);
  // 32-bit ids, as the mesh's: half the memory of VTK's default.
  EXPECT_FALSE(skeleton->GetLines()->IsStorage64Bit());
  vtkDataArray* position = skeleton->GetCellData()->GetArray("PositionAlongBranch");
  vtkDataArray* parentBone = skeleton->GetCellData()->GetArray("ParentBoneId");
  vtkDataArray* boneBranch = skeleton->GetCellData()->GetArray("BranchId");
  vtkNew<vtkIdList> ids;
  for (vtkIdType i = 0; i < numBones; ++i)
  {
    skeleton->GetLines()->GetCellAtId(i, ids);
    ASSERT_EQ(ids->GetNumberOfIds(), 2);
    double a[3], e[3], start[3], end[3];
    skeleton->GetPoint(ids->GetId(0), a);
    skeleton->GetPoint(ids->GetId(1), e);
    table->GetArray("BoneStart")->GetTuple(i, start);
    table->GetArray("BoneEnd")->GetTuple(i, end);
    for (int k = 0; k < 3; ++k)
    {
      ASSERT_FLOAT_EQ(start[k], a[k]) << "bone " << i;
      ASSERT_FLOAT_EQ(end[k], e[k]) << "bone " << i;
    }
    const double length = std::sqrt(vtkMath::Distance2BetweenPoints(a, e));
    ASSERT_NEAR(table->GetArray("BoneLength")->GetComponent(i, 0), length, 1e-6 * (1 + length));
    for (int k = 0; k < 2; ++k)
    {
      ASSERT_FLOAT_EQ(
        table->GetArray("BoneArcLength")->GetComponent(i, k), position->GetComponent(i, k));
    }
    const auto branch = static_cast<vtkIdType>(boneBranch->GetComponent(i, 0));
    ASSERT_EQ(table->GetArray("BoneBranch")->GetComponent(i, 0), branch);
    ASSERT_EQ(table->GetArray("BoneParent")->GetComponent(i, 0), parentBone->GetComponent(i, 0));
    ASSERT_EQ(table->GetArray("BoneLevel")->GetComponent(i, 0),
      branches->GetArray("BranchLevel")->GetComponent(branch, 0));
    ASSERT_EQ(table->GetArray("BoneTree")->GetComponent(i, 0),
      branches->GetArray("BranchTreeId")->GetComponent(branch, 0));
    ASSERT_FLOAT_EQ(table->GetArray("BoneBranchLength")->GetComponent(i, 0),
      branches->GetArray("BranchLength")->GetComponent(branch, 0));
    ASSERT_FLOAT_EQ(table->GetArray("BoneBranchWidthRange")->GetComponent(i, 0),
      branches->GetArray("BranchMinWidth")->GetComponent(branch, 0));
    ASSERT_FLOAT_EQ(table->GetArray("BoneBranchWidthRange")->GetComponent(i, 1),
      branches->GetArray("BranchMaxWidth")->GetComponent(branch, 0));
    // a child is never wider than its hole, so the width it was built with is at most nominal
    ASSERT_LE(table->GetArray("BoneBranchRootWidth")->GetComponent(i, 0),
      branches->GetArray("BranchRootWidth")->GetComponent(branch, 0) * (1 + 1e-6));
  }
}

TEST(BranchWrapperFilter, RejectsInputThatIsNotASkeleton)
{
  TreeGeneratorOptions options;
  const auto path = WriteTemporaryTree(GenerateTree(options), options, "wrap-bad");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkBranchWrapper> wrapper;
  wrapper->SetInputConnection(reader->GetOutputPort()); // the reader, not the skeleton
  std::string errors;
  EXPECT_EQ(UpdateQuietly(wrapper, &errors), 0);
  EXPECT_NE(errors.find("skeleton"), std::string::npos) << errors;
  EXPECT_EQ(wrapper->GetOutput()->GetNumberOfCells(), 0);

  vtkNew<vtkSkinWeighter> weighter;
  weighter->SetInputConnection(reader->GetOutputPort());
  EXPECT_EQ(UpdateQuietly(weighter, &errors), 0);
  EXPECT_NE(errors.find("vtkBranchWrapper"), std::string::npos) << errors;
}
