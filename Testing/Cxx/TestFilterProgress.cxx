// SPDX-License-Identifier: BSD-3-Clause
// Progress and abort of the long filters: each reports progress rising to 1 (values of its
// own between the executive's 0 and 1), and SetAbortExecute from a progress observer makes
// RequestData fail ("aborted") with an empty output, and a later update runs again in full.
#include "TestUtilities.h"

#include "vtkBranchWrapper.h"
#include "vtkCommand.h"
#include "vtkPolyData.h"
#include "vtkQSMReader.h"
#include "vtkSkeletonExtractor.h"
#include "vtkSkinWeighter.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkXfrogReader.h"

#include "QSMGenerator.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace treeremodel;

namespace
{
/// Records an algorithm's progress; with AbortAbove >= 0, aborts it at the first value
/// above that.
class ProgressRecorder : public vtkCommand
{
public:
  static ProgressRecorder* New() { return new ProgressRecorder; }
  void Execute(vtkObject* caller, unsigned long, void* data) override
  {
    const double progress = *static_cast<double*>(data);
    this->Seen.push_back(progress);
    if (this->AbortAbove >= 0.0 && progress > this->AbortAbove)
    {
      static_cast<vtkAlgorithm*>(caller)->SetAbortExecute(1);
      this->AbortAbove = -1.0;
    }
  }
  std::vector<double> Seen;
  double AbortAbove = -1.0;
};

/// Progress of one update of `filter` (its inputs already up to date), aborted at the first
/// value above `abortAbove` where that is >= 0. Returns the executive's result.
int Run(vtkAlgorithm* filter, std::vector<double>& seen, std::string& errors, double abortAbove)
{
  vtkNew<ProgressRecorder> recorder;
  recorder->AbortAbove = abortAbove;
  const auto tag = filter->AddObserver(vtkCommand::ProgressEvent, recorder);
  filter->Modified();
  const int result = UpdateQuietly(filter, &errors);
  filter->RemoveObserver(tag);
  filter->SetAbortExecute(0);
  seen = recorder->Seen;
  return result;
}

void ExpectProgressAndAbort(vtkAlgorithm* filter, const char* what, std::size_t ownValues)
{
  SCOPED_TRACE(what);
  std::vector<double> seen;
  std::string errors;
  ASSERT_EQ(Run(filter, seen, errors, -1.0), 1) << errors;
  const vtkIdType cells =
    vtkPolyData::SafeDownCast(filter->GetOutputDataObject(0))->GetNumberOfCells();
  ASSERT_GT(cells, 0);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < seen.size(); ++i)
  {
    EXPECT_GE(seen[i], 0.0);
    EXPECT_LE(seen[i], 1.0);
    if (i > 0)
    {
      EXPECT_GE(seen[i], seen[i - 1]) << "report " << i;
    }
    inside += seen[i] > 0.0 && seen[i] < 1.0;
  }
  EXPECT_GE(inside, ownValues) << "the filter's own progress between 0 and 1";

  // Aborted at its first report of its own: fails, empty, no 1.
  ASSERT_EQ(Run(filter, seen, errors, 0.0), 0);
  EXPECT_NE(errors.find("aborted"), std::string::npos) << errors;
  vtkPolyData* output = vtkPolyData::SafeDownCast(filter->GetOutputDataObject(0));
  EXPECT_EQ(output->GetNumberOfPoints(), 0);
  EXPECT_EQ(output->GetNumberOfCells(), 0);
  ASSERT_FALSE(seen.empty());
  EXPECT_LT(seen.back(), 1.0);

  // Not sticky: the next update runs in full again.
  ASSERT_EQ(Run(filter, seen, errors, -1.0), 1) << errors;
  EXPECT_EQ(vtkPolyData::SafeDownCast(filter->GetOutputDataObject(0))->GetNumberOfCells(), cells);
}
} // namespace

TEST(FilterProgress, EachLongFilterRisesToOneAndStopsWhenAborted)
{
  const TreeGeneratorOptions options = OptionsForBranchCount(600, 3);
  const std::string path = WriteTemporaryTree(GenerateTree(options), options, "progress");
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  vtkNew<vtkSkeletonExtractor> skeleton;
  skeleton->SetInputConnection(reader->GetOutputPort());
  vtkNew<vtkBranchWrapper> wrapper;
  wrapper->SetInputConnection(skeleton->GetOutputPort());
  vtkNew<vtkSkinWeighter> weighter;
  weighter->SetInputConnection(wrapper->GetOutputPort());
  vtkNew<vtkTreeRefinement> refinement;
  refinement->SetInputConnection(weighter->GetOutputPort());
  ASSERT_EQ(UpdateQuietly(weighter), 1);
  double bounds[6];
  weighter->GetOutput()->GetBounds(bounds);
  const double eye[3] = { 0.5 * (bounds[0] + bounds[1]),
    0.5 * (bounds[2] + bounds[3]),
    bounds[5] + 0.2 * (bounds[3] - bounds[2]) };
  refinement->SetCameraPosition(eye);
  ASSERT_EQ(UpdateQuietly(refinement), 1);

  ExpectProgressAndAbort(reader, "vtkXfrogReader", 5);
  ASSERT_EQ(UpdateQuietly(weighter), 1);
  ExpectProgressAndAbort(skeleton, "vtkSkeletonExtractor", 3);
  ASSERT_EQ(UpdateQuietly(weighter), 1);
  ExpectProgressAndAbort(wrapper, "vtkBranchWrapper", 20);
  ASSERT_EQ(UpdateQuietly(weighter), 1);
  ExpectProgressAndAbort(weighter, "vtkSkinWeighter", 2);
  ASSERT_EQ(UpdateQuietly(refinement), 1);
  ExpectProgressAndAbort(refinement, "vtkTreeRefinement", 20);

  // The three stages in one: its stages' progress mapped onto its own, and an abort stops
  // the stage that runs.
  vtkNew<vtkTreeRemodeler> remodel;
  remodel->SetInputConnection(reader->GetOutputPort());
  ASSERT_EQ(UpdateQuietly(remodel), 1);
  ExpectProgressAndAbort(remodel, "vtkTreeRemodeler", 20);

  const GeneratedQSM qsm = GenerateQSM(options, QSMGeneratorOptions());
  const std::string qsmPath = TemporaryPath("progress-qsm.csv");
  std::string error;
  ASSERT_TRUE(WriteQSMFile(qsm, QSMGeneratorOptions(), qsmPath, error)) << error;
  vtkNew<vtkQSMReader> qsmReader;
  qsmReader->SetFileName(qsmPath.c_str());
  ExpectProgressAndAbort(qsmReader, "vtkQSMReader", 5);
}
