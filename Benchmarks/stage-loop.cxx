// SPDX-License-Identifier: BSD-3-Clause
// The reader, or the wrapper and weights, in a loop, for instruction counts and wall times of
// one library against another (docs/benchmarks.md, issue 15). Linked to the Filters library
// only, with no copy of the cores of its own, so that LD_LIBRARY_PATH picks the build measured:
//   treeremodel-stage-loop read FILE.obj [N]   N reads in one process (default 3): seconds,
//                                              minor faults and system seconds of each
//   treeremodel-stage-loop wrap FILE.obj [N]   read and skeleton once, then N wraps and weights
//                                              (default 1): seconds and minor faults of each
//   treeremodel-stage-loop wind MESH.vtp       one vtkWindAnimator frame posing levels 0-1
//                                              (MaximumPosedLevel reads every face's bones):
//                                              seconds, minor faults, peak growth
// Under valgrind: valgrind --tool=callgrind treeremodel-stage-loop read FILE 2, then
// callgrind_annotate --inclusive=yes for vtkXfrogReader::RequestData and ParseChunks.
#include "vtkBranchWrapper.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkSkeletonExtractor.h"
#include "vtkSkinWeighter.h"
#include "vtkWindAnimator.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXfrogReader.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace
{
/// The clock and the process's resource use at one moment; two of them bound a measurement.
struct Instant
{
  std::chrono::steady_clock::time_point Time;
  rusage Usage{};

  static Instant Now()
  {
    Instant now;
    getrusage(RUSAGE_SELF, &now.Usage);
    now.Time = std::chrono::steady_clock::now();
    return now;
  }
};

double Seconds(const Instant& a, const Instant& b)
{
  return std::chrono::duration<double>(b.Time - a.Time).count();
}

long MinorFaults(const Instant& a, const Instant& b)
{
  return b.Usage.ru_minflt - a.Usage.ru_minflt;
}

double SystemSeconds(const Instant& a, const Instant& b)
{
  const auto seconds = [](const rusage& u) {
    return static_cast<double>(u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_stime.tv_usec);
  };
  return seconds(b.Usage) - seconds(a.Usage);
}

int ReadLoop(const char* path, int reads)
{
  for (int i = 0; i < reads; ++i)
  {
    const Instant t0 = Instant::Now();
    vtkNew<vtkXfrogReader> reader;
    reader->SetFileName(path);
    reader->Update();
    const Instant t1 = Instant::Now();
    if (reader->GetOutput()->GetNumberOfCells() == 0)
    {
      std::fprintf(stderr, "treeremodel-stage-loop: %s: nothing read\n", path);
      return 1;
    }
    std::printf("read %d: %.4f s, %ld minor faults, %.3f system s, %lld cells\n",
      i,
      Seconds(t0, t1),
      MinorFaults(t0, t1),
      SystemSeconds(t0, t1),
      static_cast<long long>(reader->GetOutput()->GetNumberOfCells()));
  }
  return 0;
}

int Wrap(const char* path, int rounds)
{
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path);
  vtkNew<vtkSkeletonExtractor> extractor;
  extractor->SetInputConnection(reader->GetOutputPort());
  extractor->Update();
  vtkNew<vtkBranchWrapper> wrapper;
  wrapper->SetInputConnection(extractor->GetOutputPort());
  vtkNew<vtkSkinWeighter> weighter;
  weighter->SetInputConnection(wrapper->GetOutputPort());
  for (int i = 0; i < rounds; ++i)
  {
    wrapper->Modified(); // the first round pays the process's first touches, the rest do not
    const Instant t0 = Instant::Now();
    wrapper->Update();
    const Instant t1 = Instant::Now();
    weighter->Update();
    const Instant t2 = Instant::Now();
    if (weighter->GetOutput()->GetNumberOfCells() == 0)
    {
      std::fprintf(stderr, "treeremodel-stage-loop: %s: nothing wrapped\n", path);
      return 1;
    }
    std::printf("wrap %.4f s, weigh %.4f s, %ld minor faults, %lld triangles\n",
      Seconds(t0, t1),
      Seconds(t1, t2),
      MinorFaults(t0, t2),
      static_cast<long long>(weighter->GetOutput()->GetNumberOfCells()));
  }
  return 0;
}

// The memory a pose asks for beyond the mesh: the peak's growth over the read.
int Wind(const char* path)
{
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path);
  reader->Update();
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputConnection(reader->GetOutputPort());
  wind->SetMaximumPosedLevel(1);
  const Instant t0 = Instant::Now();
  wind->UpdateTimeStep(1.0);
  const Instant t1 = Instant::Now();
  if (wind->GetLastPosedBones() <= 0)
  {
    std::fprintf(stderr, "treeremodel-stage-loop: %s: nothing posed\n", path);
    return 1;
  }
  std::printf("wind %.4f s, %ld minor faults, peak +%ld KB over the read's %ld KB, %d bones "
              "posed\n",
    Seconds(t0, t1),
    MinorFaults(t0, t1),
    t1.Usage.ru_maxrss - t0.Usage.ru_maxrss,
    t0.Usage.ru_maxrss,
    wind->GetLastPosedBones());
  return 0;
}
} // namespace

int main(int argc, char* argv[])
{
  const std::string mode = argc > 2 ? argv[1] : "";
  if (mode == "read")
  {
    return ReadLoop(argv[2], argc > 3 ? std::max(1, std::atoi(argv[3])) : 3);
  }
  if (mode == "wrap")
  {
    return Wrap(argv[2], argc > 3 ? std::max(1, std::atoi(argv[3])) : 1);
  }
  if (mode == "wind")
  {
    return Wind(argv[2]);
  }
  std::fprintf(stderr,
    "usage: treeremodel-stage-loop read FILE.obj [N] | wrap FILE.obj [N] | wind MESH.vtp\n");
  return 2;
}
