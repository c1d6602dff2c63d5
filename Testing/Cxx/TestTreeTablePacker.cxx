// SPDX-License-Identifier: BSD-3-Clause
// The tessellation mapper's tables, packed without GL (Rendering/TreeTablePacker.h): every
// field of every record in the slot Core/TreeTableLayout.h gives it, and the same
// slots in the #defines the shaders read.
#include "TreeArrayNames.h"
#include "TreeFaceBones.h"
#include "TreeTableLayout.h"
#include "TreeTablePacker.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationIntegerVectorKey.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTreeRemodeler.h"
#include "vtkWindAnimator.h"
#include "vtkXfrogReader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace treeremodel;
namespace layout = treeremodel::tables;

namespace
{
vtkSmartPointer<vtkPolyData> SampleTree()
{
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(TREEREMODEL_TEST_DATA "/sample-tree.obj");
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort());
  remodeler->Update();
  vtkSmartPointer<vtkPolyData> mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->ShallowCopy(remodeler->GetOutput());
  return mesh;
}

vtkDataArray* Field(vtkPolyData* mesh, const char* name)
{
  return mesh->GetFieldData()->GetArray(name);
}
}

TEST(TreeTablePacker, EveryFieldInItsSlot)
{
  vtkSmartPointer<vtkPolyData> mesh = SampleTree();
  ASSERT_GT(mesh->GetNumberOfCells(), 0);
  ASSERT_TRUE(HasTreeTableArrays(mesh));
  TreeTableSummary summary;
  TreeTableTexels texels;
  std::string why;
  const std::size_t maxRun = 256;
  ASSERT_TRUE(PackTreeTables(mesh, maxRun, summary, texels, why)) << why;

  const vtkIdType numFaces = mesh->GetNumberOfCells();
  const FaceBoneArrays lists = FaceBonesOf(mesh); // derived: the remodeler stores none
  ASSERT_FALSE(HasStoredFaceBones(mesh));
  ASSERT_TRUE(lists);
  vtkDataArray* bonesOf = lists.Bones;
  vtkDataArray* weightsOf = lists.Weights;
  vtkDataArray* start = Field(mesh, arrays::BoneStart);
  vtkDataArray* end = Field(mesh, arrays::BoneEnd);
  const vtkIdType numBones = start->GetNumberOfTuples();
  ASSERT_EQ(texels.Faces.size(), static_cast<std::size_t>(layout::face::Floats * numFaces));
  ASSERT_EQ(texels.Bones.size(), static_cast<std::size_t>(layout::bone::Floats * numBones));
  ASSERT_EQ(texels.FaceBones.size() % layout::faceBone::Floats, 0u);
  EXPECT_EQ(summary.NumberOfBones, numBones);
  const double scale = summary.ModelScale;
  EXPECT_EQ(scale, std::exp2(std::round(std::log2(scale)))); // a power of two

  vtkDataArray* level = mesh->GetCellData()->GetArray(arrays::Level);
  vtkDataArray* area = mesh->GetCellData()->GetArray(arrays::FaceArea);
  vtkDataArray* offset = lists.Offset;
  vtkDataArray* count = lists.Count;
  vtkIdType npts;
  const vtkIdType* pts;
  vtkCellArray* polys = mesh->GetPolys();
  polys->InitTraversal();
  std::size_t nextEntry = 0;
  for (vtkIdType f = 0; f < numFaces && polys->GetNextCell(npts, pts); ++f)
  {
    const float* t = &texels.Faces[static_cast<std::size_t>(layout::face::Floats * f)];
    double c[3] = { 0.0, 0.0, 0.0 };
    for (int k = 0; k < 3; ++k)
    {
      double p[3];
      mesh->GetPoint(pts[k], p);
      for (int j = 0; j < 3; ++j)
      {
        c[j] += p[j] / 3.0;
      }
    }
    for (int j = 0; j < 3; ++j)
    {
      EXPECT_NEAR(t[layout::face::Centroid + j], c[j] * scale, 1e-5);
    }
    EXPECT_FLOAT_EQ(t[layout::face::Area], area->GetComponent(f, 0) * scale * scale);
    EXPECT_EQ(t[layout::face::Level], level->GetComponent(f, 0));
    EXPECT_EQ(t[layout::face::BoneCount], count->GetComponent(f, 0));
    for (int k = 0; k < 3; ++k)
    {
      const float n = t[layout::face::Neighbours + k];
      EXPECT_TRUE(n == -1.0f || (n >= 0.0f && n < numFaces)) << "face " << f;
    }
    // the face's entries, rewritten in face order: the input's bones and weights
    const std::size_t entry = static_cast<std::size_t>(t[layout::face::EntryOffsetLow]) +
      (static_cast<std::size_t>(t[layout::face::EntryOffsetHigh]) << 24);
    EXPECT_EQ(entry, nextEntry);
    const vtkIdType first = static_cast<vtkIdType>(offset->GetComponent(f, 0));
    for (vtkIdType e = 0; e < static_cast<vtkIdType>(count->GetComponent(f, 0)); ++e)
    {
      const float* r = &texels.FaceBones[layout::faceBone::Floats * (entry + e)];
      EXPECT_EQ(r[layout::faceBone::Bone], bonesOf->GetComponent(first + e, 0));
      for (int k = 0; k < 3; ++k)
      {
        EXPECT_FLOAT_EQ(r[layout::faceBone::Weights + k], weightsOf->GetComponent(first + e, k));
        EXPECT_GE(r[layout::faceBone::CornerDistances + k], 0.0f);
      }
      ++nextEntry;
    }
  }
  EXPECT_EQ(nextEntry * layout::faceBone::Floats, texels.FaceBones.size());

  for (vtkIdType b = 0; b < numBones; ++b)
  {
    const float* t = &texels.Bones[static_cast<std::size_t>(layout::bone::Floats * b)];
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_FLOAT_EQ(t[layout::bone::Start + k], start->GetComponent(b, k) * scale);
      EXPECT_FLOAT_EQ(t[layout::bone::End + k], end->GetComponent(b, k) * scale);
    }
    EXPECT_EQ(t[layout::bone::Level], Field(mesh, arrays::BoneLevel)->GetComponent(b, 0));
    EXPECT_FLOAT_EQ(t[layout::bone::BranchRootWidth],
      Field(mesh, arrays::BoneBranchRootWidth)->GetComponent(b, 0) * scale);
  }

  // The runs cover the faces in order, each of one level and at most maxRun long.
  std::size_t covered = 0;
  for (const PatchRun& run : summary.Runs)
  {
    EXPECT_EQ(run.First, covered);
    EXPECT_GE(run.Count, 1u);
    EXPECT_LE(run.Count, maxRun);
    for (std::size_t f = run.First; f < run.First + run.Count; ++f)
    {
      EXPECT_EQ(level->GetComponent(static_cast<vtkIdType>(f), 0), run.Level);
    }
    covered += run.Count;
  }
  EXPECT_EQ(covered, static_cast<std::size_t>(numFaces));
}

// A mesh that stores its per-face bone lists (StoreFaceBones, or a file written before they
// were derived) packs into exactly the tables of one that does not.
TEST(TreeTablePacker, StoredFaceBonesPackAsDerivedOnes)
{
  vtkSmartPointer<vtkPolyData> derived = SampleTree();
  vtkNew<vtkPolyData> stored;
  stored->ShallowCopy(derived);
  AddFaceBones(stored, DeriveFaceBones(derived));
  ASSERT_TRUE(HasStoredFaceBones(stored));
  ASSERT_TRUE(HasTreeTableArrays(stored));
  TreeTableSummary fromDerived, fromStored;
  TreeTableTexels derivedTexels, storedTexels;
  std::string why;
  ASSERT_TRUE(PackTreeTables(derived, 256, fromDerived, derivedTexels, why)) << why;
  ASSERT_TRUE(PackTreeTables(stored, 256, fromStored, storedTexels, why)) << why;
  EXPECT_EQ(derivedTexels.Faces, storedTexels.Faces);
  EXPECT_EQ(derivedTexels.FaceBones, storedTexels.FaceBones);
  EXPECT_EQ(derivedTexels.Bones, storedTexels.Bones);

  // A stored list wins over the points: a corrupted one is what the tables show.
  vtkDataArray* storedWeights = stored->GetFieldData()->GetArray(arrays::FaceBoneWeights);
  storedWeights->SetComponent(0, 0, storedWeights->GetComponent(0, 0) + 0.125);
  ASSERT_TRUE(PackTreeTables(stored, 256, fromStored, storedTexels, why)) << why;
  EXPECT_NE(derivedTexels.FaceBones, storedTexels.FaceBones);
}

TEST(TreeTablePacker, LevelAndPoseTables)
{
  const std::vector<float> levels = PackLevelTable({ 0.0, 2.0 }, { 1.0, 0.5 }, 0.25);
  ASSERT_EQ(levels.size(), 2u * layout::level::Floats);
  EXPECT_EQ(levels[layout::level::Floats + layout::level::CullDistance], 0.5f);
  EXPECT_EQ(levels[layout::level::Floats + layout::level::Weight], 0.5f);

  vtkNew<vtkFloatArray> poses;
  poses->SetNumberOfComponents(12);
  const float pose[12] = { 1, 0, 0, 4, 0, 1, 0, 8, 0, 0, 1, 12 };
  poses->InsertNextTypedTuple(pose);
  const std::vector<float> table = PackPoseTable(poses, 1, 0.5);
  ASSERT_EQ(table.size(), static_cast<std::size_t>(layout::pose::Floats));
  EXPECT_EQ(table[layout::pose::Rows + 3], 2.0f); // translations scaled
  EXPECT_EQ(table[layout::pose::Rows + 5], 1.0f); // rotations not
  EXPECT_EQ(table[layout::pose::Rows + 11], 6.0f);
}

TEST(TreeTablePacker, ShadersGetTheSameSlots)
{
  const std::string defines = layout::TableLayoutGLSLDefines();
  EXPECT_NE(defines.find("#define TREE_FACE_TEXELS 3\n"), std::string::npos);
  EXPECT_NE(defines.find("#define TREE_FACE_AREA " + std::to_string(layout::face::Area) + "\n"),
    std::string::npos);
  EXPECT_NE(defines.find("#define TREE_BONE_LEVEL " + std::to_string(layout::bone::Level) + "\n"),
    std::string::npos);
  EXPECT_NE(defines.find("#define TREE_TEXEL(field) ((field) / 4)\n"), std::string::npos);
}

TEST(TreeTablePacker, LeafInstanceShadersGetTheSameSlots)
{
  // The leaf shader reads texel TEXEL, component COMPONENT of each scalar: both from the slot.
  namespace slot = treeremodel::leafinstance;
  const std::string defines = treeremodel::LeafInstanceLayoutGLSLDefines();
  auto has = [&defines](const std::string& name, int value)
  {
    return defines.find("#define TREE_LEAF_INSTANCE_" + name + " " + std::to_string(value) +
             "\n") != std::string::npos;
  };
  EXPECT_TRUE(has("TEXELS", slot::Floats / 4));
  EXPECT_TRUE(has("ROWS", slot::Rows / 4));
  EXPECT_TRUE(has("EYE", slot::Eye / 4));
  EXPECT_TRUE(has("TO_WORLD_TEXEL", slot::ToWorld / 4));
  EXPECT_TRUE(has("TO_WORLD_COMPONENT", slot::ToWorld % 4));
  EXPECT_TRUE(has("POSE_BASE_TEXEL", slot::PoseBase / 4));
  EXPECT_TRUE(has("POSE_BASE_COMPONENT", slot::PoseBase % 4));
  EXPECT_TRUE(has("FLUTTER_PHASE_TEXEL", slot::FlutterPhase / 4));
  EXPECT_TRUE(has("FLUTTER_PHASE_COMPONENT", slot::FlutterPhase % 4));
}

TEST(TreeTablePacker, RefusesAPlainMesh)
{
  vtkNew<vtkPolyData> mesh;
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0, 0, 0);
  points->InsertNextPoint(1, 0, 0);
  points->InsertNextPoint(0, 1, 0);
  vtkNew<vtkCellArray> polys;
  const vtkIdType triangle[3] = { 0, 1, 2 };
  polys->InsertNextCell(3, triangle);
  mesh->SetPoints(points);
  mesh->SetPolys(polys);
  EXPECT_FALSE(HasTreeTableArrays(mesh));
  TreeTableSummary summary;
  TreeTableTexels texels;
  std::string why;
  EXPECT_FALSE(PackTreeTables(mesh, 256, summary, texels, why));
  EXPECT_EQ(why, "no array FaceArea; run vtkSkinWeighter first");
}

// The posed rows an animated frame sends: runs of posed bones, gaps of up to 16 bones sent
// with their run, in floats of the pose table; only ascending ids in range are a list.
TEST(TreeTablePacker, PosedRowRanges)
{
  constexpr std::size_t floats = tables::pose::Floats;
  const int ids[] = { 0, 1, 2, 20, 37, 100 };
  vtkIdType covered = 0;
  const auto ranges = PoseRowRanges(ids, 6, covered);
  ASSERT_EQ(ranges.size(), 3u); // 0-2, 20-37 (a gap of 16), 100
  EXPECT_EQ(ranges[0], std::make_pair(std::size_t(0), 3 * floats));
  EXPECT_EQ(ranges[1], std::make_pair(20 * floats, 18 * floats));
  EXPECT_EQ(ranges[2], std::make_pair(100 * floats, floats));
  EXPECT_EQ(covered, 3 + 18 + 1);
  EXPECT_TRUE(PoseRowRanges(ids, 0, covered).empty());
  EXPECT_EQ(covered, 0);

  vtkNew<vtkFloatArray> poses;
  poses->SetNumberOfComponents(12);
  poses->SetNumberOfTuples(101);
  int count = -1;
  EXPECT_EQ(PosedBonesOf(poses, 101, count), nullptr); // no key: every bone
  EXPECT_EQ(count, 0);
  poses->GetInformation()->Set(vtkWindAnimator::POSED_BONES(), ids, 6);
  EXPECT_EQ(
    PosedBonesOf(poses, 101, count), poses->GetInformation()->Get(vtkWindAnimator::POSED_BONES()));
  EXPECT_EQ(count, 6);
  EXPECT_TRUE(SameBones({ 0, 1, 2, 20, 37, 100 }, ids, 6));
  EXPECT_FALSE(SameBones({ 0, 1, 2, 20, 37 }, ids, 6));
  EXPECT_EQ(PosedBonesOf(poses, 100, count), nullptr); // 100 is past the table
  const int unordered[] = { 3, 2 };
  poses->GetInformation()->Set(vtkWindAnimator::POSED_BONES(), unordered, 2);
  EXPECT_EQ(PosedBonesOf(poses, 101, count), nullptr);
}
