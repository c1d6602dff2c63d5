// SPDX-License-Identifier: BSD-3-Clause
// The parallel policy (ParallelJobs, ParallelChunks, RunBoth) and the long cores' progress
// and abort (WorkControl): progress rises to 1 from the caller's thread; an abort stops the
// core early with an "aborted" failure and an empty result.
#include "BranchWrapper.h"
#include "ChainTestUtilities.h"
#include "ObjParser.h"
#include "ParallelFor.h"
#include "QSMGenerator.h"
#include "QSMSkeleton.h"
#include "QSMTable.h"
#include "Skeleton.h"
#include "SkinWeights.h"
#include "TreeGenerator.h"
#include "XfrogTree.h"

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <set>
#include <stdexcept>
#include <thread>

using namespace treeremodel;

TEST(ParallelFor, OneJobRunsInlineAndWorkersRunNestedWorkInline)
{
  const std::thread::id caller = std::this_thread::get_id();
  std::thread::id ran;
  ParallelJobs(1, [&](std::size_t) { ran = std::this_thread::get_id(); });
  EXPECT_EQ(ran, caller);
  {
    // threads = 1 (a vtkSMPTools job's ScopedThreadCount): one part, no thread started
    const ScopedThreadCount one(1);
    EXPECT_EQ(PartCount(1 << 20, 0, 1), 1u);
    std::set<std::thread::id> ids;
    ParallelChunks(1000,
      PartCount(1000, 0, 1),
      [&](std::size_t, std::size_t, std::size_t) { ids.insert(std::this_thread::get_id()); });
    EXPECT_EQ(ids, std::set<std::thread::id>{ caller });
    std::vector<std::thread::id> both;
    RunBoth(
      ResolveThreadCount(0) > 1,
      [&] { both.push_back(std::this_thread::get_id()); },
      [&] { both.push_back(std::this_thread::get_id()); });
    EXPECT_EQ(both, (std::vector<std::thread::id>{ caller, caller }));
  }
  EXPECT_EQ(PartCount(100, 4, 10), 4u);
  EXPECT_EQ(PartCount(100, 4, 50), 2u);
  EXPECT_EQ(PartCount(10, 4, 50), 1u);

  // Four jobs: job 0 on the caller, the others on threads of their own, which resolve a
  // thread count of 0 to 1 (no nested pools).
  std::vector<std::thread::id> where(4);
  std::vector<unsigned> nested(4, 0);
  ParallelJobs(4,
    [&](std::size_t k)
    {
      where[k] = std::this_thread::get_id();
      nested[k] = ResolveThreadCount(0);
    });
  EXPECT_EQ(where[0], caller);
  EXPECT_EQ(std::set<std::thread::id>(where.begin(), where.end()).size(), 4u);
  EXPECT_EQ(nested[0], DefaultThreadCount());
  EXPECT_EQ(nested[1], 1u);
  EXPECT_EQ(nested[3], 1u);
}

TEST(ParallelFor, ChunksCoverTheRangeOnceInOrder)
{
  for (const std::size_t n : { 0u, 1u, 7u, 1000u })
  {
    for (const std::size_t parts : { 1u, 2u, 3u, 8u })
    {
      std::vector<std::atomic<int>> hits(n);
      std::vector<std::pair<std::size_t, std::size_t>> ranges(parts);
      ParallelChunks(n,
        parts,
        [&](std::size_t b, std::size_t e, std::size_t k)
        {
          ranges[k] = { b, e };
          for (std::size_t i = b; i < e; ++i)
          {
            ++hits[i];
          }
        });
      for (std::size_t i = 0; i < n; ++i)
      {
        EXPECT_EQ(hits[i].load(), 1) << n << " in " << parts << ", item " << i;
      }
      for (std::size_t k = 0; k < parts; ++k)
      {
        EXPECT_EQ(ranges[k].first, k * n / parts);
        EXPECT_EQ(ranges[k].second, (k + 1) * n / parts);
      }
    }
  }
}

TEST(ParallelFor, AWorkersExceptionReachesTheCallerAfterAllJobsEnd)
{
  std::atomic<int> done{ 0 };
  EXPECT_THROW(ParallelJobs(4,
                 [&](std::size_t k)
                 {
                   if (k == 2)
                   {
                     throw std::runtime_error("job 2");
                   }
                   ++done;
                 }),
    std::runtime_error);
  EXPECT_EQ(done.load(), 3);
  EXPECT_THROW(RunBoth(
                 true, [] {}, [] { throw std::logic_error("b"); }),
    std::logic_error);
}

TEST(ParallelFor, WorkControlThrottlesRisesAndEndsAtOne)
{
  std::vector<double> seen;
  WorkControl control;
  control.Progress = [&](double f) { seen.push_back(f); };
  const WorkRange all(&control);
  const WorkRange second = all.Part(0.5, 1.0);
  for (int i = 0; i <= 1000; ++i)
  {
    all.Part(0.0, 0.5).Report(i / 1000.0);
  }
  all.Report(0.2); // a step back is not passed on
  for (int i = 0; i <= 1000; ++i)
  {
    EXPECT_TRUE(second.Step(static_cast<std::size_t>(i), 1000, 1));
  }
  ASSERT_GE(seen.size(), 50u);
  EXPECT_LE(seen.size(), 110u); // throttled to steps of 0.01
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (std::size_t i = 1; i < seen.size(); ++i)
  {
    EXPECT_GT(seen[i], seen[i - 1]);
  }
  EXPECT_TRUE(WorkRange(nullptr).Report(0.5)); // no control: never stops
  int asked = 0;
  control.Abort = [&]
  {
    ++asked;
    return true;
  };
  EXPECT_FALSE(all.Report(1.0));
  EXPECT_FALSE(all.Report(1.0));
  EXPECT_EQ(asked, 1); // the answer sticks
}

namespace
{
/// Records a core's progress and, from report `abortAt` on (-1: never), asks it to stop.
struct Recorder
{
  std::vector<double> Seen;
  int AbortAt = -1;
  std::thread::id Caller = std::this_thread::get_id();
  bool OtherThread = false;
  WorkControl Control;

  explicit Recorder(int abortAt = -1)
    : AbortAt(abortAt)
  {
    this->Control.Progress = [this](double f)
    {
      this->OtherThread |= std::this_thread::get_id() != this->Caller;
      this->Seen.push_back(f);
    };
    this->Control.Abort = [this]
    { return this->AbortAt >= 0 && static_cast<int>(this->Seen.size()) >= this->AbortAt; };
  }

  void ExpectRoseToOne(const char* what) const
  {
    ASSERT_GE(this->Seen.size(), 3u) << what;
    EXPECT_FALSE(this->OtherThread) << what;
    EXPECT_EQ(this->Seen.front(), 0.0) << what;
    EXPECT_EQ(this->Seen.back(), 1.0) << what;
    for (std::size_t i = 1; i < this->Seen.size(); ++i)
    {
      EXPECT_GT(this->Seen[i], this->Seen[i - 1]) << what << " report " << i;
    }
  }

  void ExpectStoppedEarly(const char* what) const
  {
    EXPECT_EQ(static_cast<int>(this->Seen.size()), this->AbortAt) << what;
    EXPECT_LT(this->Seen.back(), 1.0) << what;
  }
};

bool Contains(const std::string& text, const std::string& part)
{
  return text.find(part) != std::string::npos;
}

/// Runs a core to the end into `kept` (its progress must rise to one), then again into a
/// fresh output with an abort after `abortAt` reports: that run must fail with an error
/// holding `abortedError`, stop early and leave `isEmpty` true. `reports`, where given,
/// gets the number of progress reports of the full run.
template<typename Output, typename Run, typename IsEmpty>
void ExpectFinishesThenAborts(const char* what,
  int abortAt,
  const std::string& abortedError,
  Output& kept,
  Run run,
  IsEmpty isEmpty,
  std::size_t* reports = nullptr)
{
  std::string error;
  Recorder finish;
  ASSERT_TRUE(run(&finish.Control, kept, error)) << what << ": " << error;
  finish.ExpectRoseToOne(what);
  if (reports)
  {
    *reports = finish.Seen.size();
  }
  Recorder stop(abortAt);
  Output aborted;
  EXPECT_FALSE(run(&stop.Control, aborted, error)) << what;
  EXPECT_TRUE(Contains(error, abortedError)) << what << ": " << error;
  EXPECT_TRUE(isEmpty(aborted)) << what;
  stop.ExpectStoppedEarly(what);
}
} // namespace

TEST(ParallelFor, LongCoresReportProgressToOneAndStopWhenAborted)
{
  const TreeGeneratorOptions go = OptionsForBranchCount(400, 3);
  const GeneratedTree generated = GenerateTree(go);
  const std::string obj = XfrogObjText(generated, go);

  // The OBJ parse and the Xfrog tree.
  ObjMesh mesh;
  ExpectFinishesThenAborts(
    "parse",
    1,
    "gen.obj: aborted",
    mesh,
    [&](WorkControl* control, ObjMesh& out, std::string& error)
    {
      ObjParseOptions po;
      po.Control = control;
      return ParseObjBuffer(obj.data(), obj.size(), "gen.obj", out, error, po);
    },
    [](const ObjMesh& out) { return out.NumFaces() == 0; });
  XfrogTree tree;
  ExpectFinishesThenAborts(
    "tree",
    3,
    "gen.obj: aborted",
    tree,
    [&](WorkControl* control, XfrogTree& out, std::string& error)
    {
      XfrogTreeOptions xo;
      xo.Control = control;
      return BuildXfrogTree(mesh, "gen.obj", xo, out, error);
    },
    [](const XfrogTree& out) { return out.Branches.empty(); });

  // The skeleton, from the ground truth.
  const std::vector<SkeletonBranchInput> inputs = SkeletonInputsOf(generated);
  Skeleton skeleton;
  ExpectFinishesThenAborts(
    "skeleton",
    2,
    "skeleton: aborted",
    skeleton,
    [&](WorkControl* control, Skeleton& out, std::string& error)
    {
      SkeletonOptions so;
      so.Control = control;
      return BuildSkeleton(inputs, so, out, error);
    },
    [](const Skeleton& out) { return out.Branches.empty(); });

  // The wrapper (per branch) and the weights.
  WrappedMesh wrapped;
  std::size_t wrapReports = 0;
  ExpectFinishesThenAborts(
    "wrapper",
    5,
    "wrapper: aborted",
    wrapped,
    [&](WorkControl* control, WrappedMesh& out, std::string& error)
    {
      BranchWrapperOptions wo;
      wo.Control = control;
      return WrapSkeleton(skeleton, wo, out, error);
    },
    [](const WrappedMesh& out) { return out.Triangles.empty(); },
    &wrapReports);
  EXPECT_GE(wrapReports, 20u); // per branch, not per pass
  SkinWeights weights;
  ExpectFinishesThenAborts(
    "weights",
    2,
    "",
    weights,
    [&](WorkControl* control, SkinWeights& out, std::string&)
    {
      out = ComputeSkinWeights(wrapped, 0, control);
      return !out.Aborted;
    },
    [](const SkinWeights& out)
    { return out.Aborted && out.BoneIds.empty() && out.FaceBones.empty(); });
  EXPECT_EQ(weights.BoneIds.size(), wrapped.Points.size());

  // The QSM skeleton.
  const GeneratedQSM qsm = GenerateQSM(go, QSMGeneratorOptions());
  const std::string text = QSMText(qsm, QSMGeneratorOptions());
  QSMTable table;
  std::string error;
  ASSERT_TRUE(ParseQSMBuffer(text.data(), text.size(), "gen.csv", {}, table, error)) << error;
  QSMSkeleton result;
  ExpectFinishesThenAborts(
    "QSM skeleton",
    4,
    "gen.csv: aborted",
    result,
    [&](WorkControl* control, QSMSkeleton& out, std::string& error)
    {
      QSMSkeletonOptions qo;
      qo.Control = control;
      return BuildQSMSkeleton(table, qo, out, error);
    },
    [](const QSMSkeleton& out) { return out.Skeleton.Branches.empty(); });
}
