// SPDX-License-Identifier: BSD-3-Clause
// The one place that decides how many threads a core uses when its caller names none (a
// thread count of 0). No VTK: the cores stay plain C++.
#ifndef TreeRemodel_ThreadCount_h
#define TreeRemodel_ThreadCount_h

namespace treeremodel
{
/// Threads for a core: `requested` when above 0, else DefaultThreadCount(). At least 1.
unsigned ResolveThreadCount(int requested);

/// The threads a core uses when told 0: this thread's ScopedThreadCount where one is alive,
/// else the process-wide default (SetDefaultThreadCount), else
/// std::thread::hardware_concurrency() (1 where that is unknown).
unsigned DefaultThreadCount();

/// Sets the process-wide default; `threads` <= 0 goes back to hardware_concurrency().
void SetDefaultThreadCount(int threads);

/// While alive, DefaultThreadCount() on the thread that made it is `threads` (<= 0: no
/// override). Work that already runs one job per core (vtkTreeRemodeler's trees of a forest,
/// over vtkSMPTools) makes one of 1 in each job, so trees x threads do not oversubscribe the
/// cores. Threads a core starts do not inherit it: they are told their count explicitly.
class ScopedThreadCount
{
public:
  explicit ScopedThreadCount(int threads);
  ~ScopedThreadCount();
  ScopedThreadCount(const ScopedThreadCount&) = delete;
  ScopedThreadCount& operator=(const ScopedThreadCount&) = delete;

private:
  int Previous;
};
} // namespace treeremodel

#endif
