// SPDX-License-Identifier: BSD-3-Clause
// The one parallel policy of the cores: how work is split over threads (ParallelJobs,
// ParallelChunks, RunBoth; the count from ThreadCount.h) and how a long core reports progress
// and is told to stop (WorkControl, WorkRange).
//
// Plain std::thread, not TBB or vtkSMPTools: the cores stay free of VTK and of a second
// runtime to link into every library, plugin and fuzzer, and their loops are few, coarse
// and evenly sized (one contiguous chunk per thread), which needs no work stealing.
#ifndef TreeRemodel_ParallelFor_h
#define TreeRemodel_ParallelFor_h

#include "ThreadCount.h"

#include <algorithm>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

namespace treeremodel
{
/// Message of a core stopped by its WorkControl (after "<name>: " where the core has one).
constexpr const char* WorkAbortedMessage = "aborted";

/// Progress and abort for a long core. Both callbacks are optional and are called only from
/// the thread that runs the core (the caller's), never from its workers.
///   Progress: fraction done, 0..1, rising; throttled to steps of at least `Step` (default
///             0.01), and 1 is always passed once when the core completes.
///   Abort:    polled between steps; true stops the core, which then fails with
///             WorkAbortedMessage.
class WorkControl
{
public:
  std::function<void(double)> Progress;
  std::function<bool()> Abort;
  double Step = 0.01;

  /// Passes `fraction` on when it has risen by Step since the last call (or reached 1).
  void Report(double fraction)
  {
    fraction = std::min(1.0, std::max(0.0, fraction));
    if (this->Progress && fraction > this->Last &&
      (fraction >= 1.0 || fraction >= this->Last + this->Step || this->Last < 0.0))
    {
      this->Last = fraction;
      this->Progress(fraction);
    }
  }

  /// True once Abort has answered true (it is not asked again).
  bool Aborted()
  {
    if (!this->Stopped && this->Abort && this->Abort())
    {
      this->Stopped = true;
    }
    return this->Stopped;
  }

private:
  double Last = -1.0;
  bool Stopped = false;
};

/// A part [Begin, End] of a WorkControl's 0..1, so that each pass of a core reports its own
/// 0..1. A null control makes every call a no-op (the cores' default).
class WorkRange
{
public:
  explicit WorkRange(WorkControl* control, double begin = 0.0, double end = 1.0)
    : Control(control)
    , Begin(begin)
    , End(end)
  {
  }

  /// Reports `fraction` (0..1 of this part); false when the core is to stop.
  bool Report(double fraction) const
  {
    if (!this->Control)
    {
      return true;
    }
    this->Control->Report(this->Begin + (this->End - this->Begin) * fraction);
    return !this->Control->Aborted();
  }

  /// Reports `done` of `total` every `every` items (and at the end); false: stop.
  bool Step(std::size_t done, std::size_t total, std::size_t every = 256) const
  {
    if (!this->Control || (done % every != 0 && done != total))
    {
      return true;
    }
    return this->Report(total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0);
  }

  /// The part [begin, end] of this one (both 0..1 of it).
  WorkRange Part(double begin, double end) const
  {
    const double w = this->End - this->Begin;
    return WorkRange(this->Control, this->Begin + w * begin, this->Begin + w * end);
  }

  bool Aborted() const { return this->Control && this->Control->Aborted(); }

private:
  WorkControl* Control;
  double Begin;
  double End;
};

/// Reports `fraction` of `work`; where the core is to stop, sets `error` to
/// "<name>: aborted" (or "aborted" for an empty name) and returns false.
inline bool ReportOrStop(const WorkRange& work,
  double fraction,
  const std::string& name,
  std::string& error)
{
  if (work.Report(fraction))
  {
    return true;
  }
  error = name.empty() ? std::string(WorkAbortedMessage) : name + ": " + WorkAbortedMessage;
  return false;
}

/// Runs job(k) for k in [0, jobs): job 0 on the caller's thread, each other one on a thread
/// of its own. One job (or none) runs inline, with no thread started. Workers run with a
/// ScopedThreadCount of 1, so cores they call do not start threads of their own. The first
/// exception a job throws is re-thrown on the caller once every job has finished. Where no
/// thread can be started, the caller runs the jobs left itself.
template<typename Job>
void ParallelJobs(std::size_t jobs, Job&& job)
{
  if (jobs <= 1)
  {
    if (jobs == 1)
    {
      job(std::size_t(0));
    }
    return;
  }
  std::exception_ptr first;
  std::mutex firstMutex;
  auto guarded = [&](std::size_t k)
  {
    try
    {
      job(k);
    }
    catch (...)
    {
      const std::lock_guard<std::mutex> lock(firstMutex);
      if (!first)
      {
        first = std::current_exception();
      }
    }
  };
  std::vector<std::thread> workers;
  workers.reserve(jobs - 1);
  std::size_t started = 1;
  try
  {
    for (; started < jobs; ++started)
    {
      workers.emplace_back(
        [&guarded, k = started]
        {
          const ScopedThreadCount nested(1);
          guarded(k);
        });
    }
  }
  catch (const std::system_error&)
  {
    // no more threads to be had: the caller runs the jobs left
  }
  guarded(0);
  for (std::size_t k = started; k < jobs; ++k)
  {
    guarded(k);
  }
  for (std::thread& w : workers)
  {
    w.join();
  }
  if (first)
  {
    std::rethrow_exception(first);
  }
}

/// Splits [0, n) into `parts` contiguous ranges, part k = [k n / parts, (k + 1) n / parts),
/// and runs fn(begin, end, k) on each through ParallelJobs.
template<typename Fn>
void ParallelChunks(std::size_t n, std::size_t parts, Fn&& fn)
{
  parts = std::max<std::size_t>(1, parts);
  ParallelJobs(parts, [&](std::size_t k) { fn(k * n / parts, (k + 1) * n / parts, k); });
}

/// Parts for a loop of `n` items: ResolveThreadCount(threads), but no more than one per
/// `minPerPart` items (small loops stay on the caller's thread), and at least 1.
inline std::size_t PartCount(std::size_t n, int threads, std::size_t minPerPart)
{
  const std::size_t t = ResolveThreadCount(threads);
  return std::max<std::size_t>(1, std::min(t, n / std::max<std::size_t>(1, minPerPart)));
}

/// Runs a() and b(), b on a second thread where `parallel` (a task pair, for recursive splits
/// such as a search tree's two halves), else one after the other on the caller's thread.
template<typename A, typename B>
void RunBoth(bool parallel, A&& a, B&& b)
{
  if (!parallel)
  {
    a();
    b();
    return;
  }
  ParallelJobs(2,
    [&](std::size_t k)
    {
      if (k == 0)
      {
        a();
      }
      else
      {
        b();
      }
    });
}
} // namespace treeremodel

#endif
