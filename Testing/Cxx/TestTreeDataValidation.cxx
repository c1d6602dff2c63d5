// SPDX-License-Identifier: BSD-3-Clause
// The remodelled-tree input check (issue 14, Filters/TreeDataValidation.h): the sample tree
// passes it whole; each corruption of TreeCorruptions.h is refused, through the pipeline,
// by every filter that reads the broken array (an error naming the array and the bad tuple,
// an empty output), and passed by those that do not read it.
#include "TestUtilities.h"
#include "TreeCorruptions.h"

#include "TreeDataValidation.h"
#include "TreeFaceBones.h"

#include "vtkBranchWrapper.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkLeafFlutter.h"
#include "vtkSkinDeformer.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkWindAnimator.h"
#include "vtkXfrogReader.h"

#include <gtest/gtest.h>

#include <iterator>
#include <limits>
#include <random>
#include <string>

using namespace treeremodel;

namespace
{
constexpr unsigned EveryPart = TreePoints | TreeCells | TreeTriangles | TreeAttributeSizes |
  TreeFaceBones | TreePointBones | TreeTextureCoordinates | TreeNormals | TreeBoneEnds |
  TreeBoneShape | TreeBoneHierarchy | TreeBonePose | TreeLeaves | TreeLeafBones;

class TreeDataValidation : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    vtkNew<vtkXfrogReader> reader;
    reader->SetFileName(TREEREMODEL_TEST_DATA "/sample-tree.obj");
    vtkNew<vtkTreeRemodeler> remodeler;
    remodeler->SetInputConnection(reader->GetOutputPort());
    remodeler->Update();
    Tree = vtkPolyData::New();
    Tree->DeepCopy(remodeler->GetOutput(0));
    // Stored per-face bone lists, as in a file written with StoreFaceBones or before they were
    // derived: the corruptions break them. DerivedFaceBones... below covers the default.
    AddFaceBones(Tree, DeriveFaceBones(Tree));
    Skeleton = vtkPolyData::New();
    Skeleton->DeepCopy(remodeler->GetOutput(1));
  }
  static void TearDownTestSuite()
  {
    Tree->Delete();
    Tree = nullptr;
    Skeleton->Delete();
    Skeleton = nullptr;
  }
  static vtkPolyData* Tree;
  static vtkPolyData* Skeleton; // vtkSkeletonExtractor's contract, the wrapper's input
};
vtkPolyData* TreeDataValidation::Tree = nullptr;
vtkPolyData* TreeDataValidation::Skeleton = nullptr;

// vtkSkinDeformer only reads the skinning arrays of a posed input.
vtkSmartPointer<vtkPolyData> Posed(vtkPolyData* mesh)
{
  auto posed = vtkSmartPointer<vtkPolyData>::New();
  posed->ShallowCopy(mesh);
  if (!posed->GetFieldData()->GetArray("BonePose"))
  {
    vtkNew<vtkFieldData> fd; // the input's own field data stays unposed
    fd->ShallowCopy(mesh->GetFieldData());
    fd->AddArray(treecorrupt::IdentityPoses(treecorrupt::NumberOfBones(mesh)));
    posed->SetFieldData(fd);
  }
  return posed;
}

struct FilterRun
{
  int Result = 0;
  std::string Errors;
  vtkIdType OutputPoints = 0, OutputCells = 0;
};

template<typename Filter>
FilterRun RunFilter(vtkPolyData* input)
{
  vtkNew<Filter> filter;
  filter->SetInputData(input);
  FilterRun run;
  run.Result = UpdateQuietly(filter, &run.Errors);
  run.OutputPoints = filter->GetOutput()->GetNumberOfPoints();
  run.OutputCells = filter->GetOutput()->GetNumberOfCells();
  return run;
}
} // namespace

TEST_F(TreeDataValidation, TheRemodelledTreePassesWhole)
{
  std::string error;
  EXPECT_TRUE(ValidateRemodelledTree(Tree, EveryPart, error)) << error;
  vtkNew<vtkPolyData> copy;
  copy->DeepCopy(Tree);
  EXPECT_TRUE(ValidateRemodelledTree(copy, EveryPart, error)) << error;

  const FilterRun refined = RunFilter<vtkTreeRefinement>(Tree);
  EXPECT_EQ(refined.Result, 1) << refined.Errors;
  EXPECT_GT(refined.OutputCells, Tree->GetNumberOfCells());
  const FilterRun posed = RunFilter<vtkSkinDeformer>(Posed(Tree));
  EXPECT_EQ(posed.Result, 1) << posed.Errors;
  EXPECT_EQ(posed.OutputPoints, Tree->GetNumberOfPoints());
  const FilterRun wind = RunFilter<vtkWindAnimator>(Tree);
  EXPECT_EQ(wind.Result, 1) << wind.Errors;
  EXPECT_EQ(wind.OutputCells, Tree->GetNumberOfCells());
}

// The remodeler's own output stores no per-face bone lists: its readers derive them from the
// point bones, so a bad BoneIds is refused by every one that blends faces, and the refinement
// is the same either way.
TEST_F(TreeDataValidation, DerivedFaceBonesAreCheckedThroughThePointBones)
{
  vtkNew<vtkPolyData> derived;
  derived->DeepCopy(Tree);
  derived->GetCellData()->RemoveArray("FaceBoneOffset");
  derived->GetCellData()->RemoveArray("FaceBoneCount");
  derived->GetFieldData()->RemoveArray("FaceBones");
  derived->GetFieldData()->RemoveArray("FaceBoneWeights");
  ASSERT_FALSE(HasStoredFaceBones(derived));
  std::string error;
  EXPECT_TRUE(ValidateRemodelledTree(derived, EveryPart, error)) << error;

  vtkNew<vtkTreeRefinement> fromStored, fromDerived;
  fromStored->SetInputData(Tree);
  fromDerived->SetInputData(derived);
  ASSERT_EQ(UpdateQuietly(fromStored), 1);
  ASSERT_EQ(UpdateQuietly(fromDerived), 1);
  vtkPolyData* a = fromStored->GetOutput();
  vtkPolyData* b = fromDerived->GetOutput();
  ASSERT_GT(a->GetNumberOfCells(), Tree->GetNumberOfCells());
  ASSERT_EQ(a->GetNumberOfCells(), b->GetNumberOfCells());
  ASSERT_EQ(a->GetNumberOfPoints(), b->GetNumberOfPoints());
  for (vtkIdType i = 0; i < a->GetNumberOfPoints(); i += 17)
  {
    double p[3], q[3];
    a->GetPoint(i, p);
    b->GetPoint(i, q);
    ASSERT_EQ(p[0], q[0]) << i;
    ASSERT_EQ(p[1], q[1]) << i;
    ASSERT_EQ(p[2], q[2]) << i;
  }

  const vtkIdType bones = treecorrupt::NumberOfBones(Tree);
  vtkNew<vtkPolyData> bad;
  bad->DeepCopy(derived);
  bad->GetPointData()->GetArray("BoneIds")->SetComponent(3, 0, static_cast<double>(bones));
  const std::string expected = "BoneIds of point 3 names bone " + std::to_string(bones);
  ASSERT_FALSE(ValidateRemodelledTree(bad, TreeFaceBones, error));
  EXPECT_NE(error.find(expected), std::string::npos) << error;
  const FilterRun refined = RunFilter<vtkTreeRefinement>(bad);
  EXPECT_EQ(refined.Result, 0);
  EXPECT_NE(refined.Errors.find("Invalid input: " + expected), std::string::npos) << refined.Errors;
  EXPECT_EQ(refined.OutputCells, 0);

  bad->DeepCopy(derived);
  bad->GetPointData()->RemoveArray("BoneWeights");
  ASSERT_FALSE(ValidateRemodelledTree(bad, TreeFaceBones, error));
  EXPECT_NE(error.find("BoneWeights"), std::string::npos) << error;
}

TEST_F(TreeDataValidation, EachCorruptionIsRefusedByItsReaders)
{
  for (const treecorrupt::Corruption& c : treecorrupt::Corruptions(Tree))
  {
    SCOPED_TRACE(c.Name);
    const vtkSmartPointer<vtkPolyData> bad = treecorrupt::Corrupted(Tree, c);
    std::string error;
    EXPECT_FALSE(ValidateRemodelledTree(bad, EveryPart, error));
    EXPECT_NE(error.find(c.Expected), std::string::npos) << error;

    const std::pair<unsigned, FilterRun> runs[] = {
      { treecorrupt::Refinement, RunFilter<vtkTreeRefinement>(bad) },
      { treecorrupt::Deformer, RunFilter<vtkSkinDeformer>(Posed(bad)) },
      { treecorrupt::Wind, RunFilter<vtkWindAnimator>(bad) },
    };
    for (const auto& [reader, run] : runs)
    {
      SCOPED_TRACE("reader " + std::to_string(reader));
      if (c.ReadBy & reader)
      {
        EXPECT_EQ(run.Result, 0) << "accepted";
        EXPECT_NE(run.Errors.find("Invalid input: " + c.Expected), std::string::npos) << run.Errors;
        EXPECT_EQ(run.OutputPoints, 0);
        EXPECT_EQ(run.OutputCells, 0);
      }
      else
      {
        // a filter that never reads the broken array keeps working
        EXPECT_EQ(run.Result, 1) << run.Errors;
      }
    }
    // The corruption went to the copy only.
    EXPECT_TRUE(ValidateRemodelledTree(Tree, EveryPart, error)) << error;
  }
}

TEST_F(TreeDataValidation, ErrorsNameTheArrayAndTheFirstBadTuple)
{
  vtkNew<vtkPolyData> bad;
  bad->DeepCopy(Tree);
  const vtkIdType points = Tree->GetNumberOfPoints();
  treecorrupt::SetConnectivity(bad, 3 * 17 + 2, 1000000);
  treecorrupt::SetConnectivity(bad, 3 * 20, -1); // a later one is not the one reported
  std::string error;
  ASSERT_FALSE(ValidateRemodelledTree(bad, TreeCells, error));
  EXPECT_EQ(error,
    "triangle 17 refers to point 1000000 (the mesh has " + std::to_string(points) + " points)");
  // The parts a caller does not ask for are not read.
  error.clear();
  EXPECT_TRUE(ValidateRemodelledTree(bad, TreePointBones | TreeBoneHierarchy, error)) << error;
  EXPECT_TRUE(error.empty());

  vtkNew<vtkPolyData> ids;
  ids->DeepCopy(Tree);
  ids->GetPointData()->GetArray("BoneIds")->SetComponent(3, 0, 99);
  ids->GetPointData()->GetArray("BoneIds")->SetComponent(8, 0, -2);
  const vtkIdType bones = treecorrupt::NumberOfBones(Tree);
  ASSERT_GT(bones, 99);
  EXPECT_TRUE(ValidateRemodelledTree(ids, EveryPart & ~TreePointBones, error)) << error;
  ids->GetPointData()->GetArray("BoneIds")->SetComponent(3, 0, static_cast<double>(bones));
  ASSERT_FALSE(ValidateRemodelledTree(ids, TreePointBones, error));
  EXPECT_EQ(error,
    "BoneIds of point 3 names bone " + std::to_string(bones) + " (there are " +
      std::to_string(bones) + " bones)");

  // A missing array is named, with the stage that writes it.
  vtkNew<vtkPolyData> bare;
  bare->DeepCopy(Tree);
  bare->GetCellData()->RemoveArray("FaceBoneCount");
  ASSERT_FALSE(ValidateRemodelledTree(bare, TreeFaceBones, error));
  EXPECT_EQ(error, "no cell array FaceBoneCount; run vtkSkinWeighter first");
  bare->GetFieldData()->RemoveArray("BoneStart");
  ASSERT_FALSE(ValidateRemodelledTree(bare, TreeBoneHierarchy, error));
  EXPECT_EQ(error, "no bone table (field array BoneStart); run vtkBranchWrapper first");
  ASSERT_FALSE(ValidateRemodelledTree(nullptr, TreePoints, error));
}

TEST_F(TreeDataValidation, ACycleAnywhereInTheHierarchyIsNamed)
{
  vtkNew<vtkPolyData> bad;
  bad->DeepCopy(Tree);
  vtkDataArray* parent = bad->GetFieldData()->GetArray("BoneParent");
  const vtkIdType last = parent->GetNumberOfTuples() - 1;
  // The top of the last bone's ancestry (the bone below the trunk's first) hangs from the
  // last bone: a cycle through many bones.
  vtkIdType top = last;
  while (parent->GetComponent(top, 0) > 0)
  {
    top = static_cast<vtkIdType>(parent->GetComponent(top, 0));
  }
  ASSERT_NE(top, last);
  parent->SetComponent(top, 0, static_cast<double>(last));
  std::string error;
  ASSERT_FALSE(ValidateRemodelledTree(bad, TreeBoneHierarchy, error));
  EXPECT_EQ(error.find("BoneParent has a cycle through bone "), 0u) << error;
  // Itself as parent is a cycle of one.
  parent->SetComponent(top, 0, static_cast<double>(top));
  ASSERT_FALSE(ValidateRemodelledTree(bad, TreeBoneHierarchy, error));
  EXPECT_EQ(error, "BoneParent of bone " + std::to_string(top) + " is the bone itself");
}

TEST_F(TreeDataValidation, AnEmptyTreeIsStillEmptyNotAnError)
{
  vtkNew<vtkPolyData> empty;
  std::string error;
  EXPECT_TRUE(ValidateRemodelledTree(empty, TreePoints | TreeTriangles | TreeAttributeSizes, error))
    << error;
  const FilterRun refined = RunFilter<vtkTreeRefinement>(empty);
  EXPECT_EQ(refined.Result, 1) << refined.Errors;
  EXPECT_EQ(refined.OutputCells, 0);
}

// The skeleton a wrapper reads back: its ParentBoneId becomes the mesh's BoneParent.
TEST_F(TreeDataValidation, AHostileSkeletonIsRefusedByTheWrapper)
{
  const FilterRun valid = RunFilter<vtkBranchWrapper>(Skeleton);
  ASSERT_EQ(valid.Result, 1) << valid.Errors;

  vtkNew<vtkPolyData> cycle;
  cycle->DeepCopy(Skeleton);
  cycle->GetCellData()->GetArray("ParentBoneId")->SetComponent(0, 0, 1);
  FilterRun run = RunFilter<vtkBranchWrapper>(cycle);
  EXPECT_EQ(run.Result, 0);
  EXPECT_NE(run.Errors.find("ParentBoneId has a cycle"), std::string::npos) << run.Errors;
  EXPECT_EQ(run.OutputPoints, 0);

  vtkNew<vtkPolyData> far;
  far->DeepCopy(Skeleton);
  far->GetLines()->GetConnectivityArray()->SetComponent(1, 0, 1000000);
  run = RunFilter<vtkBranchWrapper>(far);
  EXPECT_EQ(run.Result, 0);
  EXPECT_NE(run.Errors.find("skeleton input: line 0 refers to point 1000000"), std::string::npos)
    << run.Errors;
  EXPECT_EQ(run.OutputPoints, 0);
}

// Ids read from an array of any type convert only where they are what they claim.
TEST(TreeDataConversions, IdsConvertOnlyInRange)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(IndexFromValue(0.0, 5), 0);
  EXPECT_EQ(IndexFromValue(4.0, 5), 4);
  for (const double bad : { 5.0, -1.0, 2.5, nan, inf, -inf, 1.8e19, 9.3e18 })
  {
    EXPECT_EQ(IndexFromValue(bad, 5), -1) << bad;
  }
  EXPECT_EQ(IndexFromValue(9.2e18, VTK_ID_MAX), static_cast<vtkIdType>(9.2e18));
  EXPECT_EQ(IndexFromValue(1.8e19, VTK_ID_MAX), -1);
  int out = 7;
  EXPECT_TRUE(IntFromValue(-1.0, out));
  EXPECT_EQ(out, -1);
  EXPECT_TRUE(IntFromValue(2147483647.0, out));
  EXPECT_EQ(out, 2147483647);
  for (const double bad : { 2147483648.0, -2147483649.0, 0.5, nan, inf, 1.8e19 })
  {
    out = 7;
    EXPECT_FALSE(IntFromValue(bad, out)) << bad;
    EXPECT_EQ(out, 7) << bad;
  }
}

// A saved skeleton's ids are doubles in a .vtp as well: 1.8e19 is refused, not cast.
TEST_F(TreeDataValidation, AHugeSkeletonIdIsRefusedNotCast)
{
  for (const char* name : { "ParentBoneId", "BranchId" })
  {
    SCOPED_TRACE(name);
    vtkNew<vtkPolyData> huge;
    huge->DeepCopy(Skeleton);
    vtkNew<vtkDoubleArray> ids;
    ids->DeepCopy(huge->GetCellData()->GetArray(name));
    ids->SetName(name);
    ids->SetComponent(2, 0, 1.8e19);
    huge->GetCellData()->AddArray(ids);
    const FilterRun run = RunFilter<vtkBranchWrapper>(huge);
    EXPECT_EQ(run.Result, 0);
    EXPECT_NE(
      run.Errors.find("bone 2 refers to a missing branch or parent bone"), std::string::npos)
      << run.Errors;
    EXPECT_EQ(run.OutputPoints, 0);
  }
}

// The leaves' own arrays (vtkLeafAttacher's): each bad LeafId is refused by the flutter,
// which reads it, before it becomes an int; a LeafBone outside the bone table by the check
// of the leaf bones, which the flutter does not read.
TEST_F(TreeDataValidation, LeafIdsAndLeafBonesAreCheckedBeforeTheyAreRead)
{
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(TREEREMODEL_TEST_DATA "/sample-tree.obj");
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  remodeler->Update();
  vtkPolyData* leaves = remodeler->GetLeavesOutput();
  ASSERT_GT(leaves->GetNumberOfCells(), 10);
  std::string error;
  constexpr unsigned leafParts = TreePoints | TreeCells | TreePointBones | TreeBoneHierarchy |
    TreeLeaves | TreeLeafBones; // leaves are quads: no TreeTriangles
  ASSERT_TRUE(ValidateRemodelledTree(leaves, leafParts, error)) << error;
  const FilterRun fluttered = RunFilter<vtkLeafFlutter>(leaves);
  ASSERT_EQ(fluttered.Result, 1) << fluttered.Errors;
  ASSERT_EQ(fluttered.OutputCells, leaves->GetNumberOfCells());

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::pair<double, std::string> badIds[] = {
    { 1.8e19, "1.8e+19" }, { nan, "nan" }, { 2147483648.0, "2147483648" }, { 0.5, "0.5" }
  };
  for (const auto& [value, shown] : badIds)
  {
    SCOPED_TRACE(shown);
    vtkNew<vtkPolyData> bad;
    bad->DeepCopy(leaves);
    vtkNew<vtkDoubleArray> ids;
    ids->DeepCopy(bad->GetCellData()->GetArray("LeafId"));
    ids->SetName("LeafId");
    ids->SetComponent(3, 0, value);
    bad->GetCellData()->AddArray(ids);
    const std::string expected = "LeafId of cell 3 is " + shown + " (not an int)";
    EXPECT_FALSE(ValidateRemodelledTree(bad, TreeLeaves, error));
    EXPECT_NE(error.find(expected), std::string::npos) << error;
    const FilterRun run = RunFilter<vtkLeafFlutter>(bad);
    EXPECT_EQ(run.Result, 0);
    EXPECT_NE(run.Errors.find("Invalid leaves: " + expected), std::string::npos) << run.Errors;
    EXPECT_EQ(run.OutputPoints, 0);
    EXPECT_EQ(run.OutputCells, 0);
  }

  const vtkIdType bones = treecorrupt::NumberOfBones(leaves);
  for (const double value : { static_cast<double>(bones), -1.0, 1.8e19, nan })
  {
    SCOPED_TRACE(value);
    vtkNew<vtkPolyData> bad;
    bad->DeepCopy(leaves);
    vtkNew<vtkDoubleArray> ids;
    ids->DeepCopy(bad->GetCellData()->GetArray("LeafBone"));
    ids->SetName("LeafBone");
    ids->SetComponent(5, 0, value);
    bad->GetCellData()->AddArray(ids);
    EXPECT_FALSE(ValidateRemodelledTree(bad, TreeLeafBones, error));
    EXPECT_NE(error.find("LeafBone of cell 5 names bone "), std::string::npos) << error;
    EXPECT_NE(error.find("(there are " + std::to_string(bones) + " bones)"), std::string::npos)
      << error;
    EXPECT_FALSE(ValidateRemodelledTree(bad, leafParts, error));
    const FilterRun run = RunFilter<vtkLeafFlutter>(bad); // reads no bone
    EXPECT_EQ(run.Result, 1) << run.Errors;
  }
}

TEST_F(TreeDataValidation, RandomCorruptionsNeverCrashAConsumer)
{
  // Issue 14's fuzzing of the .vtp path, as a seeded random search run in every suite
  // (the ASan build included): a random value (an index past a table, -1, a huge or
  // non-finite number) in a random tuple of a random array, or an array cut short. Each
  // consumer either works or fails with an error and an empty output; none may crash.
  std::mt19937 random(2011);
  const double integers[] = { -1.0, 0.0, 1.0, 2534.0, 2535.0, 1e6, 2147483647.0, -2147483648.0 };
  const double reals[] = { -1.0,
    1e6,
    -1e30,
    1e38,
    std::numeric_limits<double>::quiet_NaN(),
    std::numeric_limits<double>::infinity(),
    -std::numeric_limits<double>::infinity() };
  int refused = 0;
  for (int trial = 0; trial < 300; ++trial)
  {
    vtkNew<vtkPolyData> bad;
    bad->DeepCopy(Tree);
    std::vector<vtkDataArray*> arrays{ bad->GetPoints()->GetData(),
      bad->GetPolys()->GetConnectivityArray(),
      bad->GetPolys()->GetOffsetsArray() };
    for (vtkFieldData* data : { static_cast<vtkFieldData*>(bad->GetPointData()),
           static_cast<vtkFieldData*>(bad->GetCellData()),
           bad->GetFieldData() })
    {
      for (int i = 0; i < data->GetNumberOfArrays(); ++i)
      {
        if (data->GetArray(i))
        {
          arrays.push_back(data->GetArray(i));
        }
      }
    }
    vtkDataArray* array = arrays[random() % arrays.size()];
    const vtkIdType tuples = array->GetNumberOfTuples();
    std::string what = std::string(array->GetName() ? array->GetName() : "(cells)");
    if (tuples > 1 && random() % 8 == 0)
    {
      array->SetNumberOfTuples(tuples / 2); // cut short
      what += " cut to half";
    }
    else if (tuples > 0)
    {
      const bool real = array->GetDataType() == VTK_FLOAT || array->GetDataType() == VTK_DOUBLE;
      const double value =
        real ? reals[random() % std::size(reals)] : integers[random() % std::size(integers)];
      const vtkIdType tuple = static_cast<vtkIdType>(random() % tuples);
      const int component = static_cast<int>(random() % array->GetNumberOfComponents());
      array->SetComponent(tuple, component, value);
      what += "[" + std::to_string(tuple) + "][" + std::to_string(component) +
        "] = " + std::to_string(value);
    }
    array->Modified();
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + what);
    std::string error;
    refused += ValidateRemodelledTree(bad, EveryPart, error) ? 0 : 1;
    for (const FilterRun& run : { RunFilter<vtkTreeRefinement>(bad),
           RunFilter<vtkSkinDeformer>(Posed(bad)),
           RunFilter<vtkWindAnimator>(bad) })
    {
      if (run.Result == 0)
      {
        EXPECT_FALSE(run.Errors.empty());
        EXPECT_EQ(run.OutputPoints, 0);
        EXPECT_EQ(run.OutputCells, 0);
      }
    }
  }
  // Both paths taken: many corruptions break the contract, some (a weight of 1, a bone id of
  // 0) keep it.
  EXPECT_GT(refused, 60);
  EXPECT_LT(refused, 300);
}
