// SPDX-License-Identifier: BSD-3-Clause
// vtkQSMReader in the pipeline: the skeleton contract, the chain after it (stage by stage
// and in vtkTreeRemodeler), measured widths kept, bad input failing with an empty output,
// and execution only on change.
#include "vtkBranchWrapper.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkQSMReader.h"
#include "vtkSkinWeighter.h"
#include "vtkStringArray.h"
#include "vtkTreeRemodeler.h"
#include "vtkWindAnimator.h"

#include "QSMGenerator.h"
#include "TestUtilities.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

using namespace treeremodel;

namespace
{
class ExecutionCounter : public vtkCommand
{
public:
  static ExecutionCounter* New() { return new ExecutionCounter; }
  void Execute(vtkObject*, unsigned long event, void*) override
  {
    this->Count += event == vtkCommand::StartEvent ? 1 : 0;
    this->Progress += event == vtkCommand::ProgressEvent ? 1 : 0;
  }
  int Count = 0;
  int Progress = 0;
};

TreeGeneratorOptions SmallTree(std::uint32_t seed = 4)
{
  TreeGeneratorOptions tree;
  tree.Seed = seed;
  tree.Levels = 3;
  tree.ChildrenPerBranch = { 5, 3 };
  return tree;
}

std::string WriteQSM(const GeneratedQSM& qsm,
  const QSMGeneratorOptions& options,
  const std::string& name)
{
  const std::string path = TemporaryPath(name);
  std::string error;
  EXPECT_TRUE(WriteQSMFile(qsm, options, path, error)) << error;
  return path;
}

std::string WriteText(const std::string& text, const std::string& name)
{
  const std::string path = TemporaryPath(name);
  std::ofstream(path) << text;
  return path;
}
} // namespace

TEST(QSMReader, WritesTheSkeletonContract)
{
  for (const QSMWriteFormat format :
    { QSMWriteFormat::SimpleForest, QSMWriteFormat::ARchi, QSMWriteFormat::TreeQSMText })
  {
    QSMGeneratorOptions options;
    options.Format = format;
    const GeneratedQSM qsm = GenerateQSM(SmallTree(), options);
    const std::string path = WriteQSM(
      qsm, options, format == QSMWriteFormat::TreeQSMText ? "reader-qsm.txt" : "reader-qsm.csv");
    vtkNew<vtkQSMReader> reader;
    reader->SetFileName(path.c_str());
    std::string errors;
    ASSERT_EQ(UpdateQuietly(reader, &errors), 1) << errors;
    vtkPolyData* out = reader->GetOutput();
    EXPECT_EQ(reader->GetNumberOfCylinders(), static_cast<vtkIdType>(qsm.Cylinders.size()));
    EXPECT_EQ(reader->GetNumberOfBranches(), static_cast<vtkIdType>(qsm.Tree.Branches.size()));
    EXPECT_EQ(reader->GetNumberOfBones(), out->GetNumberOfCells());
    EXPECT_LT(reader->GetNumberOfBones(), reader->GetNumberOfCylinders()); // simplified
    EXPECT_NEAR(reader->GetCylinderVolume(), qsm.Volume, 1e-9 * qsm.Volume);
    EXPECT_EQ(reader->GetNumberOfOrders(), 3);
    // vtkBranchWrapper reads it back as it reads vtkSkeletonExtractor's output.
    vtkNew<vtkBranchWrapper> wrapper;
    wrapper->SetInputConnection(reader->GetOutputPort());
    ASSERT_EQ(UpdateQuietly(wrapper, &errors), 1) << errors;
    EXPECT_GT(wrapper->GetOutput()->GetNumberOfCells(), 0);
    vtkFieldData* fd = out->GetFieldData();
    for (const char* name : { "BranchParent",
           "BranchAttachPoint",
           "BranchSourceId",
           "LevelNames",
           "MeasuredWidths",
           "QSMBranchId",
           "QSMBranchOrder",
           "QSMCylinderIds",
           "QSMCylinderBone",
           "QSMOrigin",
           "QSMBranchFirstCylinderId" })
    {
      EXPECT_NE(fd->GetAbstractArray(name), nullptr) << name;
    }
    for (const char* name : { "BoneId",
           "BranchId",
           "Level",
           "ParentBoneId",
           "PositionAlongBranch",
           "NormalizedPosition",
           "QSMCylinderId",
           "QSMCylinderCount" })
    {
      ASSERT_NE(out->GetCellData()->GetArray(name), nullptr) << name;
      EXPECT_EQ(out->GetCellData()->GetArray(name)->GetNumberOfTuples(), out->GetNumberOfCells());
    }
    // Every cylinder is covered by a bone, and the bones' cylinder counts add up.
    vtkDataArray* counts = out->GetCellData()->GetArray("QSMCylinderCount");
    double covered = 0.0;
    for (vtkIdType b = 0; b < counts->GetNumberOfTuples(); ++b)
    {
      covered += counts->GetComponent(b, 0);
    }
    EXPECT_EQ(covered, static_cast<double>(qsm.Cylinders.size()));
    // Widths are the measured diameters: the trunk base is twice its first radius.
    EXPECT_NEAR(out->GetPointData()->GetArray("Width")->GetComponent(0, 0),
      2.0 * qsm.Cylinders.front().Radius,
      1e-12);
  }
}

TEST(QSMReader, RemodelsAsTheStageByStageChain)
{
  const GeneratedQSM qsm = GenerateQSM(SmallTree(), {});
  const std::string path = WriteQSM(qsm, {}, "remodel-qsm.csv");
  vtkNew<vtkQSMReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort());
  std::string errors;
  ASSERT_EQ(UpdateQuietly(remodeler, &errors), 1) << errors;
  vtkPolyData* mesh = remodeler->GetOutput();
  ASSERT_GT(mesh->GetNumberOfCells(), 0);
  ASSERT_NE(mesh->GetPointData()->GetArray("BoneIds"), nullptr);
  // The skeleton stage is skipped: port 1 is the reader's skeleton.
  EXPECT_EQ(
    remodeler->GetSkeletonOutput()->GetNumberOfCells(), reader->GetOutput()->GetNumberOfCells());
  EXPECT_EQ(CountEdges(mesh, false, true), 0); // manifold
  EXPECT_EQ(CountEdges(mesh, true, false), 4); // only the trunk base is open
  EXPECT_EQ(CountRegions(mesh), 1);
  vtkDataArray* weights = mesh->GetPointData()->GetArray("BoneWeights");
  for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); ++p)
  {
    double sum = 0.0;
    for (int c = 0; c < 4; ++c)
    {
      sum += weights->GetComponent(p, c);
    }
    ASSERT_NEAR(sum, 1.0, 1e-5) << "point " << p;
  }

  vtkNew<vtkBranchWrapper> wrapper;
  wrapper->SetInputConnection(reader->GetOutputPort());
  vtkNew<vtkSkinWeighter> weighter;
  weighter->SetInputConnection(wrapper->GetOutputPort());
  ASSERT_EQ(UpdateQuietly(weighter), 1);
  EXPECT_EQ(weighter->GetOutput()->GetNumberOfPoints(), mesh->GetNumberOfPoints());
  EXPECT_EQ(weighter->GetOutput()->GetNumberOfCells(), mesh->GetNumberOfCells());
  for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); p += 17)
  {
    double a[3], b[3];
    mesh->GetPoint(p, a);
    weighter->GetOutput()->GetPoint(p, b);
    EXPECT_EQ(a[0], b[0]);
    EXPECT_EQ(a[2], b[2]);
  }

  // AUTOMATIC keeps the measured widths; EXPRESSION_1 (asked for) gives another mesh.
  double automaticBounds[6], expressionBounds[6];
  mesh->GetBounds(automaticBounds);
  remodeler->SetWidthModel(vtkBranchWrapper::EXPRESSION_1);
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  remodeler->GetOutput()->GetBounds(expressionBounds);
  double differ = 0.0;
  for (int i = 0; i < 6; ++i)
  {
    differ = std::max(differ, std::fabs(automaticBounds[i] - expressionBounds[i]));
  }
  EXPECT_GT(differ, 0.0);

  // The wind poses it like any other tree.
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputConnection(remodeler->GetOutputPort());
  wind->SetTime(1.0);
  ASSERT_EQ(UpdateQuietly(wind), 1);
  EXPECT_NE(wind->GetOutput()->GetFieldData()->GetArray("BonePose"), nullptr);
}

TEST(QSMReader, RoundSectionsMakeTheMeasuredRadius)
{
  // One straight stem of radius 0.1: the base mesh's ring corners lie on that circle.
  std::string text = "ID,parentID,startX,startY,startZ,endX,endY,endZ,radius\n";
  for (int i = 0; i < 6; ++i)
  {
    text += std::to_string(i) + "," + std::to_string(i - 1) + ",0,0," + std::to_string(i) +
      ",0,0," + std::to_string(i + 1) + ",0.1\n";
  }
  vtkNew<vtkQSMReader> reader;
  reader->SetFileName(WriteText(text, "round-stem.csv").c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort());
  ASSERT_EQ(UpdateQuietly(remodeler), 1);
  vtkPolyData* mesh = remodeler->GetOutput();
  double largest = 0.0;
  for (vtkIdType p = 0; p < mesh->GetNumberOfPoints(); ++p)
  {
    double x[3];
    mesh->GetPoint(p, x);
    if (x[2] > 0.01 && x[2] < 5.99)
    {
      largest = std::max(largest, std::hypot(x[0], x[1]));
    }
  }
  EXPECT_NEAR(largest, 0.1, 1e-6);
}

TEST(QSMReader, BadInputFailsThroughThePipelineAndLeavesOutputEmpty)
{
  const GeneratedQSM qsm = GenerateQSM(SmallTree(), {});
  const std::string good = WriteQSM(qsm, {}, "bad-base.csv");
  vtkNew<vtkQSMReader> reader;
  reader->SetFileName(good.c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  ASSERT_GT(reader->GetOutput()->GetNumberOfCells(), 0);

  const std::string header = "ID,parentID,startX,startY,startZ,endX,endY,endZ,radius\n";
  const std::pair<std::string, std::string> cases[] = {
    { header + "0,-1,0,0,0,0,0,1,0.1\n1,5,0,0,1,0,0,2,0.1\n",
      "bad-parent.csv:3: cylinder 1: parent 5" },
    { header + "0,-1,0,0,0,0,0,1,-0.1\n", "bad-radius.csv:2: cylinder 0: radius -0.1" },
    { "ID,parentID,startX\n0,-1,0\n", "bad-columns.csv:1: no" },
    { header + "0,1,0,0,0,0,0,1,0.1\n1,0,0,0,1,0,0,2,0.1\n", "cycle" },
  };
  const char* names[] = { "bad-parent.csv", "bad-radius.csv", "bad-columns.csv", "bad-cycle.csv" };
  for (int i = 0; i < 4; ++i)
  {
    const std::string path = WriteText(cases[i].first, names[i]);
    reader->SetFileName(path.c_str());
    std::string errors;
    EXPECT_EQ(UpdateQuietly(reader, &errors), 0) << names[i];
    EXPECT_NE(errors.find(cases[i].second), std::string::npos) << errors;
    EXPECT_EQ(reader->GetOutput()->GetNumberOfCells(), 0) << names[i];
    EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 0) << names[i];
    EXPECT_EQ(reader->GetNumberOfCylinders(), 0) << names[i];
  }
  reader->SetFileName(nullptr);
  std::string errors;
  EXPECT_EQ(UpdateQuietly(reader, &errors), 0);
  EXPECT_NE(errors.find("No FileName"), std::string::npos) << errors;
}

TEST(QSMReader, ExecutesOnlyWhenSomethingChangedAndReportsProgress)
{
  const GeneratedQSM qsm = GenerateQSM(SmallTree(), {});
  const std::string path = WriteQSM(qsm, {}, "mtime-qsm.csv");
  vtkNew<vtkQSMReader> reader;
  vtkNew<ExecutionCounter> counter;
  reader->AddObserver(vtkCommand::StartEvent, counter);
  reader->AddObserver(vtkCommand::ProgressEvent, counter);
  reader->SetFileName(path.c_str());
  ASSERT_EQ(UpdateQuietly(reader), 1);
  ASSERT_EQ(UpdateQuietly(reader), 1);
  EXPECT_EQ(counter->Count, 1);
  EXPECT_GE(counter->Progress, 3);
  const vtkIdType simplified = reader->GetNumberOfBones();
  reader->SimplifyOff();
  ASSERT_EQ(UpdateQuietly(reader), 1);
  EXPECT_EQ(counter->Count, 2);
  EXPECT_EQ(reader->GetNumberOfBones(), static_cast<vtkIdType>(qsm.Cylinders.size()));
  EXPECT_LT(simplified, reader->GetNumberOfBones());
}
