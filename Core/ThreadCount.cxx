// SPDX-License-Identifier: BSD-3-Clause
#include "ThreadCount.h"

#include <algorithm>
#include <atomic>
#include <thread>

namespace treeremodel
{
namespace
{
// Internal: the static Core is linked into several shared libraries and executables, and
// one global defined in each is an ODR violation (AddressSanitizer aborts on it). The
// functions below are exported, so calls resolve to one copy and see its state.
std::atomic<int> ProcessDefaultThreadCount{ 0 };
thread_local int ThreadDefaultThreadCount = 0;
}

unsigned DefaultThreadCount()
{
  if (ThreadDefaultThreadCount > 0)
  {
    return static_cast<unsigned>(ThreadDefaultThreadCount);
  }
  const int process = ProcessDefaultThreadCount.load(std::memory_order_relaxed);
  return process > 0 ? static_cast<unsigned>(process)
                     : std::max(1u, std::thread::hardware_concurrency());
}

unsigned ResolveThreadCount(int requested)
{
  return requested > 0 ? static_cast<unsigned>(requested) : DefaultThreadCount();
}

void SetDefaultThreadCount(int threads)
{
  ProcessDefaultThreadCount.store(std::max(0, threads), std::memory_order_relaxed);
}

ScopedThreadCount::ScopedThreadCount(int threads)
  : Previous(ThreadDefaultThreadCount)
{
  if (threads > 0)
  {
    ThreadDefaultThreadCount = threads;
  }
}

ScopedThreadCount::~ScopedThreadCount()
{
  ThreadDefaultThreadCount = this->Previous;
}
} // namespace treeremodel
