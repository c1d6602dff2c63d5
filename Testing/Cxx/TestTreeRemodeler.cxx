// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeRemodeler against the stage-by-stage chain it replaces: the same output to the
// last value, its parameters reaching their stages, failures named by stage, and no
// execution without a change.
#include "TestUtilities.h"

#include "vtkAbstractArray.h"
#include "vtkBranchWrapper.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSkeletonExtractor.h"
#include "vtkSkinWeighter.h"
#include "vtkStringArray.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkWindAnimator.h"
#include "vtkXfrogReader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

using namespace treeremodel;

namespace
{
/// The chain as built by hand before vtkTreeRemodeler.
struct Chain
{
  vtkNew<vtkSkeletonExtractor> Skeleton;
  vtkNew<vtkBranchWrapper> Wrapper;
  vtkNew<vtkSkinWeighter> Weighter;

  explicit Chain(vtkAlgorithm* reader)
  {
    this->Skeleton->SetInputConnection(reader->GetOutputPort(0));
    this->Wrapper->SetInputConnection(this->Skeleton->GetOutputPort());
    this->Weighter->SetInputConnection(this->Wrapper->GetOutputPort());
  }
};

/// Counts events (executions, progress) of an algorithm; keeps the progress values.
class EventCounter : public vtkCommand
{
public:
  static EventCounter* New() { return new EventCounter; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    ++this->Count;
    if (event == vtkCommand::ProgressEvent && data)
    {
      this->Progress.push_back(*static_cast<double*>(data));
    }
  }
  int Count = 0;
  std::vector<double> Progress;
};

void ExpectSameArray(vtkAbstractArray* a, vtkAbstractArray* b, const std::string& what)
{
  ASSERT_NE(b, nullptr) << what << ": missing";
  EXPECT_EQ(a->GetDataType(), b->GetDataType()) << what;
  ASSERT_EQ(a->GetNumberOfComponents(), b->GetNumberOfComponents()) << what;
  ASSERT_EQ(a->GetNumberOfTuples(), b->GetNumberOfTuples()) << what;
  if (auto* sa = vtkStringArray::SafeDownCast(a))
  {
    auto* sb = vtkStringArray::SafeDownCast(b);
    ASSERT_NE(sb, nullptr) << what;
    for (vtkIdType i = 0; i < sa->GetNumberOfValues(); ++i)
    {
      ASSERT_EQ(sa->GetValue(i), sb->GetValue(i)) << what << " value " << i;
    }
    return;
  }
  auto* da = vtkDataArray::SafeDownCast(a);
  auto* db = vtkDataArray::SafeDownCast(b);
  ASSERT_TRUE(da && db) << what;
  for (vtkIdType t = 0; t < da->GetNumberOfTuples(); ++t)
  {
    for (int c = 0; c < da->GetNumberOfComponents(); ++c)
    {
      // Exact: the same code on the same input gives the same bits.
      ASSERT_EQ(da->GetComponent(t, c), db->GetComponent(t, c))
        << what << " tuple " << t << " component " << c;
    }
  }
}

void ExpectSameArrays(vtkFieldData* a, vtkFieldData* b, const std::string& what)
{
  ASSERT_EQ(a->GetNumberOfArrays(), b->GetNumberOfArrays()) << what;
  for (int i = 0; i < a->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* array = a->GetAbstractArray(i);
    ASSERT_NE(array->GetName(), nullptr) << what << " array " << i;
    ExpectSameArray(array, b->GetAbstractArray(array->GetName()), what + " " + array->GetName());
  }
}

void ExpectSameCells(vtkCellArray* a, vtkCellArray* b, const std::string& what)
{
  ASSERT_EQ(a->GetNumberOfCells(), b->GetNumberOfCells()) << what;
  ExpectSameArray(a->GetOffsetsArray(), b->GetOffsetsArray(), what + " offsets");
  ExpectSameArray(a->GetConnectivityArray(), b->GetConnectivityArray(), what + " connectivity");
}

/// Points, cells and every array, value by value, and the active attributes.
void ExpectSamePolyData(vtkPolyData* a, vtkPolyData* b, const std::string& what)
{
  ASSERT_EQ(a->GetNumberOfPoints(), b->GetNumberOfPoints()) << what;
  ASSERT_GT(a->GetNumberOfPoints(), 0) << what;
  ExpectSameArray(a->GetPoints()->GetData(), b->GetPoints()->GetData(), what + " points");
  ExpectSameCells(a->GetVerts(), b->GetVerts(), what + " verts");
  ExpectSameCells(a->GetLines(), b->GetLines(), what + " lines");
  ExpectSameCells(a->GetPolys(), b->GetPolys(), what + " polys");
  ExpectSameCells(a->GetStrips(), b->GetStrips(), what + " strips");
  ExpectSameArrays(a->GetPointData(), b->GetPointData(), what + " point");
  ExpectSameArrays(a->GetCellData(), b->GetCellData(), what + " cell");
  ExpectSameArrays(a->GetFieldData(), b->GetFieldData(), what + " field");
  for (int attribute = 0; attribute < vtkDataSetAttributes::NUM_ATTRIBUTES; ++attribute)
  {
    vtkAbstractArray* pa = a->GetPointData()->GetAbstractAttribute(attribute);
    vtkAbstractArray* pb = b->GetPointData()->GetAbstractAttribute(attribute);
    EXPECT_EQ(pa ? std::string(pa->GetName()) : "", pb ? std::string(pb->GetName()) : "")
      << what << " point attribute " << attribute;
    vtkAbstractArray* ca = a->GetCellData()->GetAbstractAttribute(attribute);
    vtkAbstractArray* cb = b->GetCellData()->GetAbstractAttribute(attribute);
    EXPECT_EQ(ca ? std::string(ca->GetName()) : "", cb ? std::string(cb->GetName()) : "")
      << what << " cell attribute " << attribute;
  }
}

/// A generated tree plus one limb far from the trunk (an orphan), so that every
/// parameter of the remodeler changes the output.
std::string TreeWithOrphan(const std::string& stem)
{
  TreeGeneratorOptions options;
  options.Seed = 5;
  options.Leaves = true;
  const auto path = WriteTemporaryTree(GenerateTree(options), options, stem);
  std::ofstream obj(path, std::ios::app);
  obj << "g Branch999\n";
  for (const double y : { 2.0, 3.0, 4.0 })
  {
    obj << "v 40 " << y << " 0\nv 40.2 " << y << " 0\nv 40.2 " << y << " 0.2\nv 40 " << y
        << " 0.2\nf -4 -3 -2 -1\n";
  }
  return path;
}

/// An empty polydata, or one triangle with no branch table.
vtkNew<vtkPolyData> NotATree(bool withTriangle)
{
  vtkNew<vtkPolyData> data;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> polys;
  if (withTriangle)
  {
    points->InsertNextPoint(0, 0, 0);
    points->InsertNextPoint(1, 0, 0);
    points->InsertNextPoint(0, 1, 0);
    const vtkIdType triangle[3] = { 0, 1, 2 };
    polys->InsertNextCell(3, triangle);
  }
  data->SetPoints(points);
  data->SetPolys(polys);
  return data;
}
} // namespace

TEST(TreeRemodeler, SameOutputAsTheStageByStageChain)
{
  for (const auto layout : { SectionLayout::Quads, SectionLayout::Tube })
  {
    TreeGeneratorOptions options;
    options.Seed = 11;
    options.Layout = layout;
    options.Whorls = layout == SectionLayout::Tube;
    options.Leaves = true;
    const auto path = WriteTemporaryTree(GenerateTree(options), options, "remodeler-same");
    vtkNew<vtkXfrogReader> reader;
    reader->SetFileName(path.c_str());
    Chain chain(reader);
    ASSERT_EQ(UpdateQuietly(chain.Weighter), 1);
    vtkNew<vtkTreeRemodeler> remodeler;
    remodeler->SetInputConnection(reader->GetOutputPort(0));
    ASSERT_EQ(UpdateQuietly(remodeler), 1);
    const std::string what = "layout " + std::to_string(static_cast<int>(layout));
    ExpectSamePolyData(chain.Weighter->GetOutput(), remodeler->GetOutput(), what + " mesh");
    ExpectSamePolyData(
      chain.Skeleton->GetOutput(), remodeler->GetSkeletonOutput(), what + " skeleton");
    EXPECT_EQ(remodeler->GetOutput(1), remodeler->GetSkeletonOutput());
    EXPECT_EQ(remodeler->GetTrianglesPerBone(), chain.Wrapper->GetTrianglesPerBone());
    EXPECT_EQ(remodeler->GetWrapperWarnings(), chain.Wrapper->GetWarnings());
  }
}

TEST(TreeRemodeler, SeveralTreesCarryTheirTreeIdThroughTheChain)
{
  // A stand of 6 trees in one file (issue 12): every output says which tree each bone,
  // branch, point and triangle belongs to, each tree is one closed surface, and the
  // refinement and the wind take the data as they take one tree.
  TreeGeneratorOptions options;
  options.Seed = 5;
  options.ChildrenPerBranch = { 4, 3 };
  options.Trees = 6;
  const GeneratedTree truth = GenerateTree(options);
  const auto path = WriteTemporaryTree(truth, options, "remodeler-stand");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  vtkPolyData* skeleton = remodeler->GetSkeletonOutput();
  vtkPolyData* mesh = remodeler->GetOutput();

  // Branches: the truth's tree, by the trunk each tree grew from.
  auto* names =
    vtkStringArray::SafeDownCast(skeleton->GetFieldData()->GetAbstractArray("BranchName"));
  vtkDataArray* branchTree = skeleton->GetFieldData()->GetArray("BranchTreeId");
  ASSERT_TRUE(names && branchTree);
  std::vector<int> truthOfTree(options.Trees, -1);
  std::size_t wrong = 0;
  for (vtkIdType b = 0; b < names->GetNumberOfValues(); ++b)
  {
    const auto it = std::find_if(truth.Branches.begin(),
      truth.Branches.end(),
      [&](const GroundTruthBranch& g) { return g.Name == names->GetValue(b); });
    ASSERT_NE(it, truth.Branches.end()) << names->GetValue(b);
    const int tree = static_cast<int>(branchTree->GetComponent(b, 0));
    ASSERT_TRUE(tree >= 0 && tree < options.Trees);
    wrong += truthOfTree[tree] >= 0 && truthOfTree[tree] != it->Tree ? 1 : 0;
    truthOfTree[tree] = it->Tree;
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(std::count(truthOfTree.begin(), truthOfTree.end(), -1), 0);

  // Bones, points and triangles carry their branch's tree.
  auto treeOfBranch = [&](vtkIdType b) { return branchTree->GetComponent(b, 0); };
  auto expectTreeIds = [&](vtkDataArray* trees, vtkDataArray* branches, const char* what)
  {
    ASSERT_TRUE(trees && branches) << what;
    ASSERT_EQ(trees->GetNumberOfTuples(), branches->GetNumberOfTuples()) << what;
    std::size_t bad = 0;
    for (vtkIdType i = 0; i < trees->GetNumberOfTuples(); ++i)
    {
      bad += trees->GetComponent(i, 0) ==
          treeOfBranch(static_cast<vtkIdType>(branches->GetComponent(i, 0)))
        ? 0
        : 1;
    }
    EXPECT_EQ(bad, 0u) << what;
  };
  expectTreeIds(skeleton->GetCellData()->GetArray("TreeId"),
    skeleton->GetCellData()->GetArray("BranchId"),
    "skeleton bones");
  expectTreeIds(mesh->GetCellData()->GetArray("TreeId"),
    mesh->GetCellData()->GetArray("BranchId"),
    "triangles");
  expectTreeIds(
    mesh->GetPointData()->GetArray("TreeId"), mesh->GetPointData()->GetArray("BranchId"), "points");
  expectTreeIds(mesh->GetFieldData()->GetArray("BoneTree"),
    mesh->GetFieldData()->GetArray("BoneBranch"),
    "bone table");

  // One closed surface per tree: 6 regions, each open only at its base ring.
  EXPECT_EQ(CountRegions(mesh), options.Trees);
  EXPECT_EQ(CountEdges(mesh, true, false), 4 * options.Trees);
  EXPECT_EQ(CountEdges(mesh, false, true), 0);
  EXPECT_EQ(mesh->GetFieldData()->GetArray("BaseRing")->GetNumberOfTuples(), 4 * options.Trees);

  // Posed and refined: the tree ids follow the refined triangles to their base faces.
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputConnection(remodeler->GetOutputPort(0));
  wind->SetTime(1.5);
  vtkNew<vtkTreeRefinement> refinement;
  refinement->SetInputConnection(wind->GetOutputPort());
  const double* bounds = mesh->GetBounds();
  refinement->SetCameraPosition(bounds[1], bounds[3], bounds[5]);
  ASSERT_EQ(UpdateQuietly(refinement), 1);
  vtkPolyData* refined = refinement->GetOutput();
  EXPECT_GT(refined->GetNumberOfCells(), mesh->GetNumberOfCells());
  expectTreeIds(refined->GetCellData()->GetArray("TreeId"),
    refined->GetCellData()->GetArray("BranchId"),
    "refined triangles");
  EXPECT_EQ(CountRegions(refined), options.Trees);
}

TEST(TreeRemodeler, ParametersReachTheirStages)
{
  const auto path = TreeWithOrphan("remodeler-parameters");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  EXPECT_TRUE(remodeler->GetSimplify());
  EXPECT_EQ(remodeler->GetOrphanPolicy(), vtkSkeletonExtractor::ATTACH_TO_NEAREST_LOWER_LEVEL);
  EXPECT_EQ(remodeler->GetWidthModel(), vtkBranchWrapper::AUTOMATIC);
  std::string warnings;
  ASSERT_EQ(UpdateQuietly(remodeler, nullptr, &warnings), 1);
  // The skeleton's warning about the orphan comes through.
  EXPECT_NE(warnings.find("'Branch999'"), std::string::npos) << warnings;
  vtkNew<vtkPolyData> defaults;
  defaults->DeepCopy(remodeler->GetOutput());

  struct Case
  {
    const char* Name;
    std::function<void(vtkTreeRemodeler*)> SetRemodeler;
    std::function<void(Chain&)> SetChain;
  };
  const Case cases[] = {
    { "Simplify off",
      [](vtkTreeRemodeler* r) { r->SimplifyOff(); },
      [](Chain& c) { c.Skeleton->SimplifyOff(); } },
    { "drop orphans",
      [](vtkTreeRemodeler* r) { r->SetOrphanPolicy(vtkSkeletonExtractor::DROP_ORPHANS); },
      [](Chain& c) { c.Skeleton->SetOrphanPolicy(vtkSkeletonExtractor::DROP_ORPHANS); } },
    { "file widths",
      [](vtkTreeRemodeler* r) { r->SetWidthModel(vtkBranchWrapper::FILE_WIDTHS); },
      [](Chain& c) { c.Wrapper->SetWidthModel(vtkBranchWrapper::FILE_WIDTHS); } },
  };
  for (const Case& test : cases)
  {
    vtkNew<vtkTreeRemodeler> changed;
    changed->SetInputConnection(reader->GetOutputPort(0));
    test.SetRemodeler(changed);
    ASSERT_EQ(UpdateQuietly(changed), 1) << test.Name;
    Chain chain(reader);
    test.SetChain(chain);
    ASSERT_EQ(UpdateQuietly(chain.Skeleton), 1) << test.Name; // its orphan warning, quietly
    ASSERT_EQ(UpdateQuietly(chain.Weighter), 1) << test.Name;
    ExpectSamePolyData(chain.Weighter->GetOutput(), changed->GetOutput(), test.Name);
    ExpectSamePolyData(chain.Skeleton->GetOutput(), changed->GetSkeletonOutput(), test.Name);
    // ... and it is not the default output.
    vtkPolyData* out = changed->GetOutput();
    bool differs = out->GetNumberOfPoints() != defaults->GetNumberOfPoints() ||
      out->GetNumberOfCells() != defaults->GetNumberOfCells();
    for (vtkIdType i = 0; i < out->GetNumberOfPoints() && !differs; ++i)
    {
      double p[3], q[3];
      out->GetPoint(i, p);
      defaults->GetPoint(i, q);
      differs = p[0] != q[0] || p[1] != q[1] || p[2] != q[2];
    }
    EXPECT_TRUE(differs) << test.Name << " did not change the output";
  }
  // Drop: the orphan and its subtree leave the skeleton.
  vtkNew<vtkTreeRemodeler> dropping;
  dropping->SetInputConnection(reader->GetOutputPort(0));
  dropping->SetOrphanPolicy(vtkSkeletonExtractor::DROP_ORPHANS);
  ASSERT_EQ(UpdateQuietly(dropping), 1);
  EXPECT_EQ(dropping->GetSkeletonOutput()
              ->GetFieldData()
              ->GetAbstractArray("BranchName")
              ->GetNumberOfValues() +
      1,
    remodeler->GetSkeletonOutput()
      ->GetFieldData()
      ->GetAbstractArray("BranchName")
      ->GetNumberOfValues());
}

TEST(TreeRemodeler, FailingStageIsNamedAndOutputsStayEmpty)
{
  TreeGeneratorOptions options;
  const auto good = WriteTemporaryTree(GenerateTree(options), options, "remodeler-good");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(good.c_str());
  reader->Update();
  vtkNew<vtkPolyData> tree;
  tree->ShallowCopy(reader->GetOutput(0));

  // A trunk of one point with no width: the skeleton builds, the wrapper fails.
  const std::string point = TemporaryPath("remodeler-one-point.obj");
  std::ofstream(point) << "g Trunk1\nv 1 1 1\nv 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3 4\n";
  vtkNew<vtkXfrogReader> pointReader;
  pointReader->SetFileName(point.c_str());
  ASSERT_EQ(UpdateQuietly(pointReader), 1);

  struct Case
  {
    const char* Name;
    vtkPolyData* Input;
    const char* Stage;
    const char* StageMessage; // a piece of the stage's own error
  };
  auto triangle = NotATree(true);
  const Case cases[] = { { "no branch table", triangle, "skeleton stage", "vtkXfrogReader" },
    { "one-point trunk", pointReader->GetOutput(0), "wrap stage", "'Trunk1'" } };
  for (const Case& test : cases)
  {
    vtkNew<vtkTreeRemodeler> remodeler;
    // A good tree first: a failure must not leave its outputs behind.
    remodeler->SetInputData(tree);
    ASSERT_EQ(UpdateQuietly(remodeler), 1);
    ASSERT_GT(remodeler->GetOutput()->GetNumberOfCells(), 0);
    remodeler->SetInputData(test.Input);
    std::string errors;
    EXPECT_EQ(UpdateQuietly(remodeler, &errors), 0) << test.Name;
    EXPECT_NE(errors.find(test.Stage), std::string::npos) << test.Name << ": " << errors;
    EXPECT_NE(errors.find(test.StageMessage), std::string::npos) << test.Name << ": " << errors;
    EXPECT_NE(errors.find("vtkTreeRemodeler"), std::string::npos) << errors;
    EXPECT_EQ(remodeler->GetOutput()->GetNumberOfPoints(), 0) << test.Name;
    EXPECT_EQ(remodeler->GetOutput()->GetNumberOfCells(), 0) << test.Name;
    EXPECT_EQ(remodeler->GetSkeletonOutput()->GetNumberOfCells(), 0) << test.Name;
    EXPECT_EQ(remodeler->GetOutput()->GetFieldData()->GetNumberOfArrays(), 0) << test.Name;
    EXPECT_EQ(remodeler->GetSkeletonOutput()->GetFieldData()->GetNumberOfArrays(), 0);
  }
}

TEST(TreeRemodeler, EmptyInputGivesEmptyOutputsAsTheChainDoes)
{
  // The stages treat an empty input as nothing to do (a warning, success), and so does
  // the remodeler.
  auto empty = NotATree(false);
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputData(empty);
  std::string errors, warnings;
  EXPECT_EQ(UpdateQuietly(remodeler, &errors, &warnings), 1);
  EXPECT_TRUE(errors.empty()) << errors;
  EXPECT_NE(warnings.find("Empty input"), std::string::npos) << warnings;
  EXPECT_EQ(remodeler->GetOutput()->GetNumberOfCells(), 0);
  EXPECT_EQ(remodeler->GetSkeletonOutput()->GetNumberOfCells(), 0);
}

TEST(TreeRemodeler, ExecutesOnlyWhenSomethingChanged)
{
  TreeGeneratorOptions options;
  const auto path = WriteTemporaryTree(GenerateTree(options), options, "remodeler-mtime");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  vtkNew<EventCounter> executions, reads;
  remodeler->AddObserver(vtkCommand::StartEvent, executions);
  reader->AddObserver(vtkCommand::StartEvent, reads);
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  EXPECT_EQ(executions->Count, 1);
  const auto meshTime = remodeler->GetOutput()->GetMTime();
  const auto cells = remodeler->GetOutput()->GetNumberOfCells();

  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  remodeler->Update(1);         // the skeleton port alone
  remodeler->SetSimplify(true); // unchanged: no Modified
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  EXPECT_EQ(executions->Count, 1) << "nothing changed";
  EXPECT_EQ(remodeler->GetOutput()->GetMTime(), meshTime);

  remodeler->SimplifyOff();
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  EXPECT_EQ(executions->Count, 2);
  EXPECT_EQ(reads->Count, 1) << "the reader must not run again";
  EXPECT_GT(remodeler->GetOutput()->GetNumberOfCells(), cells) << "simplification removes bones";
}

TEST(TreeRemodeler, ProgressRunsThroughTheStages)
{
  TreeGeneratorOptions options;
  const auto path = WriteTemporaryTree(GenerateTree(options), options, "remodeler-progress");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  vtkNew<EventCounter> progress;
  remodeler->AddObserver(vtkCommand::ProgressEvent, progress);
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  const auto& p = progress->Progress;
  ASSERT_FALSE(p.empty());
  for (std::size_t i = 1; i < p.size(); ++i)
  {
    EXPECT_GE(p[i], p[i - 1]) << "progress went back at " << i;
  }
  auto reached = [&](double from, double to)
  { return std::any_of(p.begin(), p.end(), [&](double v) { return v > from && v < to; }); };
  EXPECT_TRUE(reached(0.0, 0.3)) << "inside the skeleton";
  EXPECT_TRUE(reached(0.3, 0.8)) << "inside the wrapper";
  EXPECT_TRUE(reached(0.8, 1.0)) << "inside the weights";
  EXPECT_EQ(p.back(), 1.0);
}
