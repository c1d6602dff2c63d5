// SPDX-License-Identifier: BSD-3-Clause
// Benchmarks, each beside the baseline its issue names, in one run:
//
//   treeremodel-bench reader   [--branches N] [--dir D]   vtkXfrogReader vs vtkOBJReader
//   treeremodel-bench skeleton [--dir D]                  vtkSkeletonExtractor at 1e3..1e5
//                                                          branches vs vtkOBJReader's read
//   treeremodel-bench wrap     [--dir D]                  vtkBranchWrapper + vtkSkinWeighter at
//                                                          1e3..1e5 branches, and the whole
//                                                          remodel vs vtkOBJReader's read
//   treeremodel-bench table1   [--frames N] [--size WxH] [--obj FILE] [--plot OUT.png]
//                              [--defaults]                paper Table 1: tessellated frames/s
//                                                          at four distances vs the static mesh
//                                                          (the paper's set-up, or the mapper's
//                                                          defaults)
//                                                          (run under scripts/run-headless.sh)
//   treeremodel-bench write    [--branches N] [--dir D]   remodel --skeleton --mesh: writing
//                                                          with zlib, LZ4 and no compression
//                                                          vs computing (issue 19)
//   treeremodel-bench pages                               why the reader avoids huge pages:
//                                                          first touch of 100 MB, 4 KiB pages
//                                                          vs MADV_HUGEPAGE, at once and
//                                                          after a pause
//   treeremodel-bench animation [--frames N] [--size WxH] [--obj FILE] [--rounds R]
//                                                          issue 6: frames/s animated (wind
//                                                          animator every frame) vs static,
//                                                          same mapper, Table 1 distances
//
// Each measurement runs in a forked child so its peak memory is its own.
// Trees come from the project's generator and are cached in --dir.

#include "ForkedRun.h"
#include "TreeArrayNames.h"
#include "vtkAxis.h"
#include "vtkBranchWrapper.h"
#include "vtkCellData.h"
#include "vtkChartXY.h"
#include "vtkContextScene.h"
#include "vtkContextView.h"
#include "vtkDelimitedTextReader.h"
#include "vtkDemandDrivenPipeline.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkOBJReader.h"
#include "vtkObjectFactory.h"
#include "vtkPen.h"
#include "vtkPlot.h"
#include "vtkPolyData.h"
#include "vtkQSMReader.h"
#include "vtkSkeletonExtractor.h"
#include "vtkSkinWeighter.h"
#include "vtkTable.h"
#include "vtkTextProperty.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkTreeTessellationMapper.h"
#include "vtkWindAnimator.h"
#include "vtkXMLPolyDataWriter.h"
#include "vtkXMLWriter.h"
#include "vtkXfrogReader.h"

#include "MeshVolume.h"
#include "QSMGenerator.h"
#include "TreeGenerator.h"
#include "TreeRenderTiming.h"
#include "TreeWindowImage.h"

#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

namespace
{
using Clock = std::chrono::steady_clock;

struct Measurement
{
  double Seconds = 0.0;
  double PeakMiB = 0.0; ///< peak resident memory of the measured step (above the baseline)
  long Cells = 0;
};

double ResidentMiB()
{
  long pages = 0, resident = 0;
  std::ifstream statm("/proc/self/statm");
  statm >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

/// Runs `work` in a forked child and returns what it computed (a plain struct),
/// so each measurement has the process, and its peak memory, to itself.
template<typename Result>
Result RunInChild(const std::function<Result()>& work)
{
  Result r{};
  if (!treebench::RunInChild(work, r))
  {
    std::cerr << "benchmark child failed\n";
    std::exit(1);
  }
  return r;
}

/// Times `work` (which returns a cell count) in a child, with its peak memory.
Measurement InChild(const std::function<long()>& work)
{
  return RunInChild<Measurement>(
    [&]
    {
      Measurement m;
      const double before = ResidentMiB();
      const auto start = Clock::now();
      m.Cells = work();
      m.Seconds = std::chrono::duration<double>(Clock::now() - start).count();
      rusage usage{};
      getrusage(RUSAGE_SELF, &usage);
      m.PeakMiB = usage.ru_maxrss / 1024.0 - before;
      return m;
    });
}

std::string TreeFile(const std::string& dir, std::size_t branches, int levels)
{
  const std::string path =
    dir + "/bench-tree-" + std::to_string(branches) + "-L" + std::to_string(levels) + ".obj";
  struct stat info
  {
  };
  if (stat(path.c_str(), &info) == 0 && info.st_size > 0)
  {
    return path;
  }
  auto options = treeremodel::OptionsForBranchCount(branches, levels);
  options.Seed = 2011;
  const auto tree = treeremodel::GenerateTree(options);
  std::string error;
  if (!treeremodel::WriteXfrogObjFile(tree, options, path, error))
  {
    std::cerr << error << "\n";
    std::exit(1);
  }
  return path;
}

double FileMiB(const std::string& path)
{
  struct stat info
  {
  };
  stat(path.c_str(), &info);
  return info.st_size / (1024.0 * 1024.0);
}

long ReadXfrog(const std::string& path)
{
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  return reader->GetOutput()->GetNumberOfCells();
}

long ReadVtkObj(const std::string& path)
{
  vtkNew<vtkOBJReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  return reader->GetOutput()->GetNumberOfCells();
}

int BenchReader(std::size_t branches, const std::string& dir)
{
  const std::string path = TreeFile(dir, branches, 4);
  const double mib = FileMiB(path);
  std::cout << "file: " << path << " (" << mib << " MiB, " << branches << " branches requested)\n";
  // Warm the page cache so both readers start from the same state, then
  // alternate the two readers so machine noise hits both alike.
  InChild([&] { return ReadXfrog(path); });
  constexpr int runs = 5;
  std::vector<Measurement> ourRuns, theirRuns;
  for (int i = 0; i < runs; ++i)
  {
    ourRuns.push_back(InChild([&] { return ReadXfrog(path); }));
    theirRuns.push_back(InChild([&] { return ReadVtkObj(path); }));
  }
  auto median = [](std::vector<Measurement> m)
  {
    std::sort(m.begin(),
      m.end(),
      [](const Measurement& a, const Measurement& b) { return a.Seconds < b.Seconds; });
    return m[m.size() / 2];
  };
  const Measurement ours = median(ourRuns), theirs = median(theirRuns);
  std::printf("median of %d alternating runs, each in a fresh process\n", runs);
  std::printf("%-14s %10s %10s %14s %12s\n", "reader", "seconds", "MB/s", "peak MiB", "cells");
  std::printf("%-14s %10.3f %10.1f %14.1f %12ld\n",
    "vtkXfrogReader",
    ours.Seconds,
    mib / ours.Seconds,
    ours.PeakMiB,
    ours.Cells);
  std::printf("%-14s %10.3f %10.1f %14.1f %12ld\n",
    "vtkOBJReader",
    theirs.Seconds,
    mib / theirs.Seconds,
    theirs.PeakMiB,
    theirs.Cells);
  std::printf("speed-up: %.1fx   vtkXfrogReader peak memory / file size: %.2fx\n",
    theirs.Seconds / ours.Seconds,
    ours.PeakMiB / mib);

  // Warm: as in a running application (or Google Benchmark's repeated
  // iterations), both readers read again and again in one process, so the
  // allocator reuses memory instead of faulting in fresh pages.
  struct WarmTimes
  {
    double Ours, Theirs;
  };
  const WarmTimes warm = RunInChild<WarmTimes>(
    [&]
    {
      std::vector<double> o, t;
      for (int i = 0; i < runs + 1; ++i)
      {
        auto start = Clock::now();
        ReadXfrog(path);
        o.push_back(std::chrono::duration<double>(Clock::now() - start).count());
        start = Clock::now();
        ReadVtkObj(path);
        t.push_back(std::chrono::duration<double>(Clock::now() - start).count());
      }
      o.erase(o.begin()); // the first round faults everything in
      t.erase(t.begin());
      std::sort(o.begin(), o.end());
      std::sort(t.begin(), t.end());
      return WarmTimes{ o[o.size() / 2], t[t.size() / 2] };
    });
  std::printf("warm (one process, median of %d alternating reads after a first round):\n", runs);
  std::printf("%-14s %10.3f %10.1f\n", "vtkXfrogReader", warm.Ours, mib / warm.Ours);
  std::printf("%-14s %10.3f %10.1f\n", "vtkOBJReader", warm.Theirs, mib / warm.Theirs);
  std::printf("warm speed-up: %.1fx\n", warm.Theirs / warm.Ours);
  return 0;
}

int BenchSkeleton(const std::string& dir)
{
  std::printf("%-9s %9s %12s %14s %14s %10s\n",
    "branches",
    "MiB",
    "extract s",
    "us/branch",
    "vtkOBJReader s",
    "ratio");
  for (const std::size_t target : { 1000u, 10000u, 100000u })
  {
    const std::string path = TreeFile(dir, target, 4);
    long numBranches = 0;
    // Time the extraction alone: the reader runs first, outside the clock.
    Measurement best{ 1e300 };
    for (int i = 0; i < 3; ++i)
    {
      const Measurement m = RunInChild<Measurement>(
        [&]
        {
          vtkNew<vtkXfrogReader> reader;
          reader->SetFileName(path.c_str());
          reader->Update();
          vtkNew<vtkSkeletonExtractor> extractor;
          extractor->SetInputConnection(reader->GetOutputPort());
          const auto start = Clock::now();
          extractor->Update();
          Measurement r;
          r.Seconds = std::chrono::duration<double>(Clock::now() - start).count();
          r.Cells = reader->GetNumberOfBranches();
          return r;
        });
      if (m.Seconds < best.Seconds)
      {
        best = m;
      }
      numBranches = m.Cells;
    }
    const auto obj = InChild([&] { return ReadVtkObj(path); });
    std::printf("%-9ld %9.1f %12.4f %14.2f %14.3f %9.1fx\n",
      numBranches,
      FileMiB(path),
      best.Seconds,
      1e6 * best.Seconds / numBranches,
      obj.Seconds,
      obj.Seconds / best.Seconds);
  }
  return 0;
}
/// Times of one remodel, measured in one child process, with each stage's system time and
/// minor faults (fresh pages touched: what makes a stage slow on a freshly started machine,
/// issue 19) and the peak resident memory of the whole run.
struct RemodelTimes
{
  double Read = 0.0, Extract = 0.0, Wrap = 0.0, Weigh = 0.0;
  double System[4] = { 0.0, 0.0, 0.0, 0.0 }; ///< read, extract, wrap, weigh
  long Faults[4] = { 0, 0, 0, 0 };
  double PeakMiB = 0.0;
  long Bones = 0, Triangles = 0;
};

RemodelTimes TimeRemodel(const std::string& path)
{
  return RunInChild<RemodelTimes>(
    [&]
    {
      RemodelTimes t;
      auto usage = []
      {
        rusage u{};
        getrusage(RUSAGE_SELF, &u);
        return u;
      };
      // Seconds since the previous lap; the stage's system time and faults into slot `stage`.
      auto lap = [&t, &usage, last = Clock::now(), before = usage()](int stage) mutable
      {
        const auto now = Clock::now();
        const rusage u = usage();
        const double s = std::chrono::duration<double>(now - last).count();
        if (stage >= 0)
        {
          t.System[stage] = (u.ru_stime.tv_sec - before.ru_stime.tv_sec) +
            1e-6 * (u.ru_stime.tv_usec - before.ru_stime.tv_usec);
          t.Faults[stage] = u.ru_minflt - before.ru_minflt;
        }
        last = now;
        before = u;
        return s;
      };
      vtkNew<vtkXfrogReader> reader;
      reader->SetFileName(path.c_str());
      vtkNew<vtkSkeletonExtractor> extractor;
      extractor->SetInputConnection(reader->GetOutputPort());
      // As the CLI: the reader's mesh goes once the skeleton is built.
      vtkDemandDrivenPipeline::SafeDownCast(reader->GetExecutive())->SetReleaseDataFlag(0, 1);
      vtkNew<vtkBranchWrapper> wrapper;
      wrapper->SetInputConnection(extractor->GetOutputPort());
      vtkNew<vtkSkinWeighter> weighter;
      weighter->SetInputConnection(wrapper->GetOutputPort());
      lap(-1);
      reader->Update();
      t.Read = lap(0);
      extractor->Update();
      t.Extract = lap(1);
      wrapper->Update();
      t.Wrap = lap(2);
      weighter->Update();
      t.Weigh = lap(3);
      t.Bones = extractor->GetOutput()->GetNumberOfCells();
      t.Triangles = weighter->GetOutput()->GetNumberOfCells();
      t.PeakMiB = usage().ru_maxrss / 1024.0;
      return t;
    });
}

int BenchWrap(const std::string& dir)
{
  std::printf("%-9s %9s %10s %9s %9s %9s %9s %10s %10s %12s %9s\n",
    "branches",
    "bones",
    "triangles",
    "read s",
    "extract",
    "wrap s",
    "weigh s",
    "ns/bone",
    "whole/bone",
    "vtkOBJReader",
    "ratio");
  struct Row
  {
    std::size_t Target;
    double FileMiB;
    RemodelTimes Best;
  };
  std::vector<Row> rows;
  for (const std::size_t target : { 1000u, 10000u, 100000u })
  {
    const std::string path = TreeFile(dir, target, 4);
    // Alternating rounds, each the remodel then vtkOBJReader, and the best of each: one slow
    // round (a load spike, the first touch of fresh memory) cannot tilt the ratio either way.
    // The small trees take hundredths of a second, where this VM's speed wanders most: more
    // rounds there (9, 5, 3), so the per-bone comparison across the sizes is of their floors.
    const int rounds = target <= 1000u ? 9 : target <= 10000u ? 5 : 3;
    RemodelTimes best;
    double bestWhole = 1e300;
    double objSeconds = 1e300;
    for (int i = 0; i < rounds; ++i)
    {
      const RemodelTimes t = TimeRemodel(path);
      const double whole = t.Read + t.Extract + t.Wrap + t.Weigh;
      if (whole < bestWhole)
      {
        bestWhole = whole;
        best = t;
      }
      objSeconds = std::min(objSeconds, InChild([&] { return ReadVtkObj(path); }).Seconds);
    }
    const double whole = bestWhole;
    std::printf("%-9zu %9ld %10ld %9.3f %9.3f %9.3f %9.3f %10.0f %10.0f %12.3f %8.1fx\n",
      target,
      best.Bones,
      best.Triangles,
      best.Read,
      best.Extract,
      best.Wrap,
      best.Weigh,
      1e9 * (best.Wrap + best.Weigh) / best.Bones,
      1e9 * whole / best.Bones,
      objSeconds,
      objSeconds / whole);
    rows.push_back({ target, FileMiB(path), best });
  }
  std::printf(
    "ns/bone: wrap + weigh; whole/bone: read + extract + wrap + weigh, ns per bone\n"
    "ratio = vtkOBJReader read time / whole remodel; both the best of 9 / 5 / 3 alternating "
    "rounds (10^3 / 10^4 / 10^5)\n");
  std::printf("\nthe same runs: system s / minor faults per stage, peak resident memory\n");
  std::printf("%-9s %18s %18s %18s %18s %10s %8s\n",
    "branches",
    "read",
    "extract",
    "wrap",
    "weigh",
    "peak MiB",
    "x file");
  for (const Row& row : rows)
  {
    std::printf("%-9zu", row.Target);
    for (int stage = 0; stage < 4; ++stage)
    {
      std::printf(" %7.3f / %8ld", row.Best.System[stage], row.Best.Faults[stage]);
    }
    std::printf(" %10.0f %7.1fx\n", row.Best.PeakMiB, row.Best.PeakMiB / row.FileMiB);
  }
  return 0;
}

// Issue 19: what `remodel --skeleton --mesh` spends writing its outputs beside computing
// them, per compressor (VTK XML, appended raw binary), with the minor faults and system time
// of each step, so a regression of the page-fault kind shows at once.
struct WriteTimes
{
  double Compute = 0.0, ComputeSystem = 0.0;
  long ComputeFaults = 0;
  double Write[3] = { 0.0, 0.0, 0.0 }, WriteSystem[3] = { 0.0, 0.0, 0.0 };
  long WriteFaults[3] = { 0, 0, 0 };
  double MiB[3] = { 0.0, 0.0, 0.0 };
  double PeakMiB = 0.0;
  long Triangles = 0;
};

int BenchWrite(std::size_t branches, const std::string& dir)
{
  const std::string path = TreeFile(dir, branches, 4);
  const int compressors[3] = { vtkXMLWriter::ZLIB, vtkXMLWriter::LZ4, vtkXMLWriter::NONE };
  const char* names[3] = { "zlib", "lz4", "none" };
  const WriteTimes t = RunInChild<WriteTimes>(
    [&]
    {
      WriteTimes w;
      auto usage = []
      {
        rusage u{};
        getrusage(RUSAGE_SELF, &u);
        return u;
      };
      auto seconds = [](const timeval& a, const timeval& b)
      { return (b.tv_sec - a.tv_sec) + 1e-6 * (b.tv_usec - a.tv_usec); };
      // The CLI's pipeline: the skeleton first, then the reader's mesh is released before
      // the remodeler wraps the skeleton.
      vtkNew<vtkXfrogReader> reader;
      reader->SetFileName(path.c_str());
      vtkNew<vtkSkeletonExtractor> extractor;
      extractor->SetInputConnection(reader->GetOutputPort());
      vtkDemandDrivenPipeline::SafeDownCast(reader->GetExecutive())->SetReleaseDataFlag(0, 1);
      vtkNew<vtkTreeRemodeler> remodeler;
      remodeler->SetInputConnection(extractor->GetOutputPort());
      rusage u0 = usage();
      auto start = Clock::now();
      remodeler->Update();
      w.Compute = std::chrono::duration<double>(Clock::now() - start).count();
      rusage u1 = usage();
      w.ComputeSystem = seconds(u0.ru_stime, u1.ru_stime);
      w.ComputeFaults = u1.ru_minflt - u0.ru_minflt;
      w.Triangles = remodeler->GetOutput()->GetNumberOfCells();
      for (int c = 0; c < 3; ++c)
      {
        const std::string out = dir + "/bench-write-" + names[c];
        u0 = usage();
        start = Clock::now();
        double bytes = 0.0;
        for (const auto& [suffix, data] :
          { std::pair<const char*, vtkPolyData*>{ "-skeleton.vtp", remodeler->GetSkeletonOutput() },
            { "-mesh.vtp", remodeler->GetOutput() } })
        {
          vtkNew<vtkXMLPolyDataWriter> writer;
          writer->SetFileName((out + suffix).c_str());
          writer->SetInputData(data);
          writer->SetDataModeToAppended();
          writer->EncodeAppendedDataOff();
          writer->SetCompressorType(compressors[c]);
          writer->Write();
          bytes += FileMiB(out + suffix);
        }
        w.Write[c] = std::chrono::duration<double>(Clock::now() - start).count();
        u1 = usage();
        w.WriteSystem[c] = seconds(u0.ru_stime, u1.ru_stime);
        w.WriteFaults[c] = u1.ru_minflt - u0.ru_minflt;
        w.MiB[c] = bytes;
        std::remove((out + "-skeleton.vtp").c_str());
        std::remove((out + "-mesh.vtp").c_str());
      }
      w.PeakMiB = usage().ru_maxrss / 1024.0;
      return w;
    });
  std::printf("%s: %.1f MiB, %ld triangles\n", path.c_str(), FileMiB(path), t.Triangles);
  std::printf("compute (read, skeleton, wrap, weigh): %.3f s, %.3f s system, %ld minor faults; "
              "peak %.0f MiB = %.1fx the file\n",
    t.Compute,
    t.ComputeSystem,
    t.ComputeFaults,
    t.PeakMiB,
    t.PeakMiB / FileMiB(path));
  std::printf("%-6s %9s %9s %10s %9s %16s\n",
    "writer",
    "write s",
    "system s",
    "faults",
    "MiB",
    "write / compute");
  for (int c = 0; c < 3; ++c)
  {
    std::printf("%-6s %9.3f %9.3f %10ld %9.1f %15.2fx\n",
      names[c],
      t.Write[c],
      t.WriteSystem[c],
      t.WriteFaults[c],
      t.MiB[c],
      t.Write[c] / t.Compute);
  }
  return 0;
}

// Paper Table 1 (Reynolds et al. 2011): a maple at four viewer distances, frames/s of
// the remodelled, tessellated tree against 1660 frames/s of the static original.
struct Table1Row
{
  double PaperDistance;
  double PaperFps;
};
const Table1Row PaperTable1[] = { { 13.5, 120.0 },
  { 25.0, 255.0 },
  { 45.5, 350.0 },
  { 66.5, 400.0 } };
const double PaperStaticFps = 1660.0;

// The plot of measured and paper ratios, written with VTK's charts (no matplotlib here).
bool PlotTable1(const std::string& path,
  const std::vector<double>& paperDistance,
  const std::vector<double>& measured,
  const std::vector<double>& paper)
{
  vtkNew<vtkTable> table;
  vtkNew<vtkDoubleArray> x, m, q;
  x->SetName("paper distance");
  m->SetName("measured fps / static fps");
  q->SetName("paper fps / static fps");
  for (std::size_t i = 0; i < paperDistance.size(); ++i)
  {
    x->InsertNextValue(paperDistance[i]);
    m->InsertNextValue(measured[i]);
    q->InsertNextValue(paper[i]);
  }
  table->AddColumn(x);
  table->AddColumn(m);
  table->AddColumn(q);
  vtkNew<vtkContextView> view;
  view->GetRenderWindow()->SetOffScreenRendering(1);
  view->GetRenderWindow()->SetSize(640, 420);
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetShowLegend(true);
  chart->SetTitle("Table 1: tessellated frames/s relative to the static mesh");
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle("viewer distance (paper units; scaled to the tree)");
  chart->GetAxis(vtkAxis::LEFT)->SetTitle("fps / fps static");
  const unsigned char colours[2][3] = { { 200, 80, 40 }, { 40, 90, 200 } };
  for (int c = 0; c < 2; ++c)
  {
    vtkPlot* line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, c + 1);
    line->SetColor(colours[c][0], colours[c][1], colours[c][2], 255);
    line->SetWidth(2.0);
  }
  view->GetRenderWindow()->Render();
  std::string error;
  return treerender::WriteWindowPng(view->GetRenderWindow(), path, error);
}

// The sample tree (or --obj) remodelled: the reader, then skeleton, wrapper and weights.
struct Remodelled
{
  vtkNew<vtkXfrogReader> Reader;
  vtkNew<vtkTreeRemodeler> Remodeler;

  explicit Remodelled(const std::string& obj)
  {
    this->Reader->SetFileName(obj.c_str());
    this->Remodeler->SetInputConnection(this->Reader->GetOutputPort(0));
    this->Remodeler->Update();
  }
};

// The paper's set-up of Table 1 for this tree: the largest subdivision near, lower
// levels refining first, and distance culling of small branches (its Figure 4):
// the twigs (the highest level) beyond 2 bounding diagonals, the level below them
// beyond 3. `defaults` leaves the mapper as constructed (no culling, level 16).
void ConfigureTable1(vtkTreeTessellationMapper* mapper,
  vtkPolyData* base,
  double diagonal,
  bool defaults)
{
  if (defaults)
  {
    return;
  }
  int levels = 1;
  if (vtkDataArray* level = base->GetCellData()->GetArray(treeremodel::arrays::Level))
  {
    levels = static_cast<int>(level->GetRange()[1]) + 1;
  }
  mapper->SetMaxTessellationLevel(64.0);
  mapper->SetLevelFalloff(0.6);
  if (levels >= 2)
  {
    mapper->SetLevelCullDistance(levels - 1, 2.0 * diagonal);
  }
  if (levels >= 3)
  {
    mapper->SetLevelCullDistance(levels - 2, 3.0 * diagonal);
  }
}

int BenchTable1(const std::string& obj,
  int frames,
  int width,
  int height,
  const std::string& plot,
  bool defaults)
{
  Remodelled tree(obj);
  vtkTreeRemodeler* remodeler = tree.Remodeler;
  vtkXfrogReader* reader = tree.Reader;
  vtkPolyData* base = remodeler->GetOutput();
  vtkPolyData* original = reader->GetOutput(0);
  if (base->GetNumberOfCells() == 0 || original->GetNumberOfCells() == 0)
  {
    std::cerr << "table1: " << obj << " did not remodel\n";
    return 1;
  }

  treerender::Scene tessellated(width, height), plain(width, height);
  vtkNew<vtkTreeTessellationMapper> mapper;
  mapper->SetInputData(base);
  mapper->ScalarVisibilityOff();
  tessellated.Actor->SetMapper(mapper);
  vtkNew<vtkPolyDataMapper> staticMapper;
  staticMapper->SetInputData(original);
  staticMapper->ScalarVisibilityOff();
  plain.Actor->SetMapper(staticMapper);

  double centre[3];
  const double diagonal = treerender::CentreAndDiagonal(base, centre);
  // Scale: the paper's farthest distance (66.5) becomes 3.5 diagonals, half a diagonal
  // beyond the mapper's default MaxTessellationDistance = TessellationStartDistance =
  // 3 diagonals, where every face is past the start and the base mesh alone is drawn.
  const double scale = 3.5 * diagonal / 66.5;
  const long long staticTriangles = treerender::TriangleCount(original);
  ConfigureTable1(mapper, base, diagonal, defaults);
  std::printf("mapper: %s (MaxTessellationLevel %g, LevelFalloff %g, cull distances",
    defaults ? "defaults" : "the paper's set-up",
    mapper->GetMaxTessellationLevel(),
    mapper->GetLevelFalloff());
  for (int l = 0; l < 8; ++l)
  {
    if (mapper->GetLevelCullDistance(l) > 0.0)
    {
      std::printf(" level %d: %.2f diagonals", l, mapper->GetLevelCullDistance(l) / diagonal);
    }
  }
  std::printf(")\n");
  std::printf("Table 1 on %s: base mesh %lld triangles, static input %lld triangles, "
              "%dx%d window, %d frames each\n",
    obj.c_str(),
    static_cast<long long>(base->GetNumberOfCells()),
    staticTriangles,
    width,
    height,
    frames);
  std::printf("distance scale: world = paper x %.4g (paper 66.5 = 3.5 x bounds diagonal %.4g)\n",
    scale,
    diagonal);
  std::printf("%8s %9s %7s %11s %9s %11s %9s %9s\n",
    "paper d",
    "world d",
    "x diag",
    "primitives",
    "fps",
    "fps static",
    "ratio",
    "paper");
  std::vector<double> paperDistance, measured, paper;
  for (const Table1Row& row : PaperTable1)
  {
    const double d = row.PaperDistance * scale;
    treerender::PlaceCamera(tessellated.Renderer, centre, d);
    const double fps = treerender::TimeFrames(tessellated.Window, frames);
    const long long primitives = static_cast<long long>(mapper->GetLastPrimitivesGenerated());
    treerender::PlaceCamera(plain.Renderer, centre, d);
    const double fpsStatic = treerender::TimeFrames(plain.Window, frames);
    const double ratio = fps / fpsStatic, paperRatio = row.PaperFps / PaperStaticFps;
    std::printf("%8.1f %9.3g %7.3f %11lld %9.1f %11.1f %9.3f %9.3f\n",
      row.PaperDistance,
      d,
      d / diagonal,
      primitives,
      fps,
      fpsStatic,
      ratio,
      paperRatio);
    paperDistance.push_back(row.PaperDistance);
    measured.push_back(ratio);
    paper.push_back(paperRatio);
  }
  if (!plot.empty())
  {
    if (!PlotTable1(plot, paperDistance, measured, paper))
    {
      std::cerr << "table1: cannot write " << plot << "\n";
      return 1;
    }
    std::printf("plot -> %s\n", plot.c_str());
  }
  return 0;
}

// vtkTreeTessellationMapper counting and timing its vertex-buffer rebuilds (the
// superclass's BuildBufferObjects), to see what an animated frame uploads again.
class CountingTessellationMapper : public vtkTreeTessellationMapper
{
public:
  static CountingTessellationMapper* New();
  vtkTypeMacro(CountingTessellationMapper, vtkTreeTessellationMapper);
  int Rebuilds = 0;
  double RebuildSeconds = 0.0;

protected:
  CountingTessellationMapper() = default;
  void BuildBufferObjects(vtkRenderer* ren, vtkActor* act) override
  {
    const auto start = Clock::now();
    this->Superclass::BuildBufferObjects(ren, act);
    this->RebuildSeconds += std::chrono::duration<double>(Clock::now() - start).count();
    ++this->Rebuilds;
  }
};
vtkStandardNewMacro(CountingTessellationMapper);

// Issue 6: the cost of animation. At the Table 1 distances, the same mapper draws the
// tree static and animated (vtkWindAnimator executing every frame at a new time, the
// mapper skinning), alternately, `rounds` times; the median frame rate of each is
// reported, with their ratio (goal: >= 0.8). Two more modes find where the time
// goes: "posed still", one fixed pose set once with SetBonePoses (the skinning in the
// evaluation stage alone, nothing uploaded per frame), and "SetPoses", the animator's
// poses copied into that one array every frame (animator and pose upload, but the
// mapper's input polydata never changes, so no vertex buffer is rebuilt).
int BenchAnimation(const std::string& obj, int frames, int width, int height, int rounds)
{
  Remodelled tree(obj);
  vtkTreeRemodeler* remodeler = tree.Remodeler;
  vtkPolyData* base = remodeler->GetOutput();
  if (base->GetNumberOfCells() == 0)
  {
    std::cerr << "animation: " << obj << " did not remodel\n";
    return 1;
  }
  vtkNew<vtkWindAnimator> animator; // defaults: wind 1, gusts
  animator->SetInputConnection(remodeler->GetOutputPort());

  treerender::Scene scene(width, height);
  vtkNew<CountingTessellationMapper> mapper; // the mapper's defaults, as table1
  mapper->ScalarVisibilityOff();
  scene.Actor->SetMapper(mapper);
  double time = 0.0;
  const double step = 1.0 / 24.0; // 24 frames/s of animation time per frame
  auto nextTime = [&]() { animator->UpdateTimeStep(time += step); };
  vtkNew<vtkFloatArray> ownPoses; // the SetBonePoses mode's one array
  auto nextPoses = [&]()
  {
    nextTime();
    ownPoses->DeepCopy(
      animator->GetOutput()->GetFieldData()->GetArray(treeremodel::arrays::BonePose));
    ownPoses->Modified();
  };

  // The animator alone, without drawing: its share of an animated frame.
  const int executions = std::max(frames, 50);
  const auto start = Clock::now();
  for (int i = 0; i < executions; ++i)
  {
    nextTime();
  }
  const double animatorMs =
    1e3 * std::chrono::duration<double>(Clock::now() - start).count() / executions;

  double centre[3];
  const double diagonal = treerender::CentreAndDiagonal(base, centre);
  const double scale = 3.5 * diagonal / 66.5; // as table1: paper 66.5 = 3.5 diagonals
  std::printf("Animation cost on %s: base mesh %lld triangles, %lld bones, %dx%d window, "
              "%d frames per measurement, median of %d alternating rounds\n",
    obj.c_str(),
    static_cast<long long>(base->GetNumberOfCells()),
    static_cast<long long>(
      base->GetFieldData()->GetArray(treeremodel::arrays::BoneStart)->GetNumberOfTuples()),
    width,
    height,
    frames,
    rounds);
  std::printf("vtkWindAnimator alone: %.3f ms per execution (poses of every bone)\n", animatorMs);
  std::printf("%8s %7s %11s %10s %10s %7s %12s %12s\n",
    "paper d",
    "x diag",
    "primitives",
    "fps static",
    "fps anim",
    "ratio",
    "posed still",
    "SetPoses");
  auto median = [](std::vector<double> v)
  {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  bool allPosed = true;
  // Vertex-buffer rebuilds per mode, over the timed frames (not the warm-up frames).
  enum
  {
    Still,
    Animated,
    PosedStill,
    SetPoses,
    Modes
  };
  int rebuilds[Modes] = {}, timedFrames[Modes] = {};
  double rebuildSeconds[Modes] = {};
  auto timed = [&](int mode, const std::function<void()>& beforeFrame)
  {
    int calls = 0, r0 = 0;
    double s0 = 0.0;
    auto counted = [&]()
    {
      if (++calls == 2) // before the first timed frame, after the warm-up frame
      {
        r0 = mapper->Rebuilds;
        s0 = mapper->RebuildSeconds;
      }
      if (beforeFrame)
      {
        beforeFrame();
      }
    };
    const double fps = treerender::TimeFrames(scene.Window, frames, counted);
    rebuilds[mode] += mapper->Rebuilds - r0;
    rebuildSeconds[mode] += mapper->RebuildSeconds - s0;
    timedFrames[mode] += frames;
    allPosed = allPosed && mapper->GetLastDrawPosed() == (mode != Still);
    return fps;
  };
  for (const Table1Row& row : PaperTable1)
  {
    const double d = row.PaperDistance * scale;
    treerender::PlaceCamera(scene.Renderer, centre, d);
    std::vector<double> still, animated, posedStill, setPoses;
    long long primitives = 0;
    for (int r = 0; r < rounds; ++r)
    {
      mapper->SetInputConnection(remodeler->GetOutputPort());
      mapper->SetBonePoses(nullptr);
      still.push_back(timed(Still, nullptr));
      primitives = static_cast<long long>(mapper->GetLastPrimitivesGenerated());

      mapper->SetInputConnection(animator->GetOutputPort());
      animated.push_back(timed(Animated, nextTime));

      mapper->SetInputConnection(remodeler->GetOutputPort());
      nextPoses();
      mapper->SetBonePoses(ownPoses);
      posedStill.push_back(timed(PosedStill, nullptr));
      setPoses.push_back(timed(SetPoses, nextPoses));
    }
    const double fs = median(still), fa = median(animated);
    std::printf("%8.1f %7.3f %11lld %10.1f %10.1f %7.3f %12.1f %12.1f\n",
      row.PaperDistance,
      d / diagonal,
      primitives,
      fs,
      fa,
      fa / fs,
      median(posedStill),
      median(setPoses));
  }
  const char* names[Modes] = { "static", "animated", "posed still", "SetPoses" };
  std::printf("vertex buffers rebuilt (base mesh VBO/IBO, vtkOpenGLPolyDataMapper):");
  for (int m = 0; m < Modes; ++m)
  {
    std::printf("%s %s %d of %d frames (%.3f ms each)",
      m ? "," : "",
      names[m],
      rebuilds[m],
      timedFrames[m],
      rebuilds[m] ? 1e3 * rebuildSeconds[m] / rebuilds[m] : 0.0);
  }
  std::printf("\n");
  if (!allPosed)
  {
    std::cerr << "animation: a draw was not posed as its mode says\n";
    return 1;
  }
  return 0;
}
/// Milliseconds to allocate and first-touch `bytes` of fresh memory in a fresh
/// child process, on plain pages or advised onto transparent huge pages.
double FirstTouchMs(std::size_t bytes, bool huge)
{
  return RunInChild<double>(
    [&]
    {
      const auto start = Clock::now();
      constexpr std::size_t hugePage = std::size_t(2) << 20;
      auto* p = static_cast<unsigned char*>(std::aligned_alloc(hugePage, bytes));
      if (!p)
      {
        return -1.0;
      }
      if (huge)
      {
        madvise(p, bytes, MADV_HUGEPAGE);
      }
      std::memset(p, 1, bytes);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      const bool touched = p[bytes / 2] == 1;
      std::free(p);
      return touched ? ms : -1.0;
    });
}

int BenchPages()
{
  constexpr std::size_t bytes = std::size_t(100) << 20;
  constexpr int runs = 6;
  std::cout << "first touch of 100 MB of fresh memory, each in a fresh process, " << runs
            << " runs 2 s apart (ms)\n";
  for (const bool huge : { false, true })
  {
    std::vector<double> ms;
    for (int i = 0; i < runs; ++i)
    {
      sleep(2);
      ms.push_back(FirstTouchMs(bytes, huge));
    }
    std::printf("%-14s", huge ? "MADV_HUGEPAGE" : "4 KiB pages");
    for (const double m : ms)
    {
      std::printf(" %7.1f", m);
    }
    std::sort(ms.begin(), ms.end());
    std::printf("   median %.1f, max %.1f\n", 0.5 * (ms[runs / 2 - 1] + ms[runs / 2]), ms.back());
  }
  return 0;
}
} // namespace

// QSM cylinder tables (issue 13): the whole remodel of a generated QSM against VTK's own
// vtkDelimitedTextReader reading the same CSV, and the refined mesh's volume against the
// cylinder volume.
std::string QSMFile(const std::string& dir, std::size_t cylinders, std::size_t& written)
{
  // About 7.5 cylinders a branch at 4 levels: aim the branch count at the cylinders asked for.
  auto options =
    treeremodel::OptionsForBranchCount(std::max<std::size_t>(1, cylinders * 2 / 15), 4);
  options.Seed = 2011;
  const std::string path = dir + "/bench-qsm-" + std::to_string(cylinders) + ".csv";
  const auto qsm = treeremodel::GenerateQSM(options, {});
  written = qsm.Cylinders.size();
  struct stat info
  {
  };
  if (stat(path.c_str(), &info) == 0 && info.st_size > 0)
  {
    return path;
  }
  std::string error;
  if (!treeremodel::WriteQSMFile(qsm, {}, path, error))
  {
    std::cerr << error << "\n";
    std::exit(1);
  }
  return path;
}

struct QSMTimes
{
  double Read = 0.0, Remodel = 0.0;
  long Bones = 0, Triangles = 0;
};

QSMTimes TimeQSMRemodel(const std::string& path, bool warm)
{
  return RunInChild<QSMTimes>(
    [&]
    {
      QSMTimes t;
      if (warm)
      {
        // Once before timing, so one-time costs (library initialisation, the first thread
        // starts, the allocator's first pages) do not count: the steady per-cylinder cost.
        vtkNew<vtkQSMReader> reader;
        reader->SetFileName(path.c_str());
        vtkNew<vtkTreeRemodeler> remodeler;
        remodeler->SetInputConnection(reader->GetOutputPort());
        remodeler->Update();
      }
      const auto start = Clock::now();
      vtkNew<vtkQSMReader> reader;
      reader->SetFileName(path.c_str());
      vtkNew<vtkTreeRemodeler> remodeler;
      remodeler->SetInputConnection(reader->GetOutputPort());
      reader->Update();
      t.Read = std::chrono::duration<double>(Clock::now() - start).count();
      remodeler->Update();
      t.Remodel = std::chrono::duration<double>(Clock::now() - start).count();
      t.Bones = reader->GetOutput()->GetNumberOfCells();
      t.Triangles = remodeler->GetOutput()->GetNumberOfCells();
      return t;
    });
}

long ReadDelimitedText(const std::string& path)
{
  vtkNew<vtkDelimitedTextReader> reader;
  reader->SetFileName(path.c_str());
  reader->SetFieldDelimiterCharacters(",");
  reader->SetHaveHeaders(true);
  reader->SetDetectNumericColumns(true); // numbers, as the remodel needs them
  reader->Update();
  return reader->GetOutput()->GetNumberOfRows();
}

/// The refined mesh (highest level, no displacement) of a QSM and its enclosed volume over
/// the cylinder volume; the base mesh's figure too.
void QSMVolume(const std::string& path, bool simplify, double& base, double& refined, long& bones)
{
  vtkNew<vtkQSMReader> reader;
  reader->SetFileName(path.c_str());
  reader->SetSimplify(simplify);
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort());
  vtkNew<vtkTreeRefinement> refinement;
  refinement->SetInputConnection(remodeler->GetOutputPort());
  refinement->SetMaxTessellationLevel(64.0);
  refinement->SetMaxTessellationDistance(1e6);
  refinement->SetLevelFalloff(1.0);
  refinement->SetDisplacementScale(0.0);
  remodeler->Update();
  vtkPolyData* mesh = remodeler->GetOutput();
  double b[6];
  reader->GetOutput()->GetPoint(0, b); // the stem base: the camera, and the volume's apex
  refinement->SetCameraPosition(b[0], b[1], b[2]);
  refinement->Update();
  auto volumeOf = [&](vtkPolyData* data)
  {
    std::vector<glm::dvec3> points(static_cast<std::size_t>(data->GetNumberOfPoints()));
    for (vtkIdType i = 0; i < data->GetNumberOfPoints(); ++i)
    {
      data->GetPoint(i, &points[static_cast<std::size_t>(i)].x);
    }
    std::vector<std::array<vtkIdType, 3>> triangles;
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < data->GetNumberOfCells(); ++c)
    {
      data->GetCellPoints(c, ids);
      triangles.push_back({ ids->GetId(0), ids->GetId(1), ids->GetId(2) });
    }
    return treeremodel::EnclosedVolume(points, triangles, glm::dvec3(b[0], b[1], b[2]));
  };
  base = volumeOf(mesh) / reader->GetCylinderVolume();
  refined = volumeOf(refinement->GetOutput()) / reader->GetCylinderVolume();
  bones = reader->GetNumberOfBones();
}

int BenchQSM(const std::string& dir, const std::string& file)
{
  std::printf("%-10s %8s %9s %10s %9s %11s %8s %8s %17s %9s\n",
    "cylinders",
    "MiB",
    "bones",
    "triangles",
    "read s",
    "remodel s",
    "us/cyl",
    "warm",
    "DelimitedText s",
    "ratio");
  for (const std::size_t target : { 1000u, 10000u, 100000u })
  {
    std::size_t cylinders = 0;
    const std::string path = QSMFile(dir, target, cylinders);
    QSMTimes best, warm;
    best.Remodel = warm.Remodel = 1e300;
    for (int i = 0; i < 3; ++i)
    {
      const QSMTimes t = TimeQSMRemodel(path, false);
      best = t.Remodel < best.Remodel ? t : best;
      const QSMTimes w = TimeQSMRemodel(path, true);
      warm = w.Remodel < warm.Remodel ? w : warm;
    }
    Measurement text;
    text.Seconds = 1e300;
    for (int i = 0; i < 3; ++i)
    {
      const Measurement m = InChild([&] { return ReadDelimitedText(path); });
      text = m.Seconds < text.Seconds ? m : text;
    }
    std::printf("%-10zu %8.1f %9ld %10ld %9.4f %11.4f %8.2f %8.2f %17.3f %8.1fx\n",
      cylinders,
      FileMiB(path),
      best.Bones,
      best.Triangles,
      best.Read,
      best.Remodel,
      1e6 * best.Remodel / cylinders,
      1e6 * warm.Remodel / cylinders,
      text.Seconds,
      text.Seconds / best.Remodel);
  }
  std::printf("ratio = vtkDelimitedTextReader read time / whole remodel (read, skeleton, wrap, "
              "weigh); best of 3 each, each run in a fresh process; us/cyl: the remodel's time\n"
              "per cylinder, cold (the process's first remodel) and warm (after one untimed "
              "remodel in the same process)\n\n");
  std::printf("%-34s %10s %6s %12s %14s\n",
    "volume / cylinder volume",
    "simplified",
    "bones",
    "base mesh",
    "refined (64)");
  std::vector<std::string> files;
  std::size_t unused = 0;
  files.push_back(QSMFile(dir, 1000, unused));
  if (!file.empty())
  {
    files.push_back(file);
  }
  for (const std::string& path : files)
  {
    for (const bool simplify : { false, true })
    {
      double base = 0.0, refined = 0.0;
      long bones = 0;
      QSMVolume(path, simplify, base, refined, bones);
      const std::string name = path.size() > 34 ? "..." + path.substr(path.size() - 31) : path;
      std::printf("%-34s %10s %6ld %12.3f %14.3f\n",
        name.c_str(),
        simplify ? "yes" : "no",
        bones,
        base,
        refined);
    }
  }
  return 0;
}

// Benchmarks/surface-bench.cxx (issue 20).
int BenchSurface(const std::string& sampleTree,
  const std::string& dir,
  const std::string& variants);

int main(int argc, char* argv[])
{
  if (argc < 2)
  {
    std::cerr
      << "usage: treeremodel-bench reader|skeleton|wrap [--branches N] [--dir D]\n"
         "       treeremodel-bench qsm [--dir D] [--qsm FILE.csv]\n"
         "       treeremodel-bench write [--branches N] [--dir D]\n"
         "       treeremodel-bench pages\n"
         "       treeremodel-bench surface [--obj FILE] [--dir D] [--variants RL/DL[/CW],...]\n"
         "       treeremodel-bench table1 [--frames N] [--size WxH] [--obj FILE] "
         "[--plot OUT.png] [--defaults]\n"
         "       treeremodel-bench animation [--frames N] [--size WxH] [--obj FILE] "
         "[--rounds R]\n";
    return 2;
  }
  const std::string what = argv[1];
  std::size_t branches = 100000;
  std::string dir = ".";
  int frames = 20, width = 400, height = 500, rounds = 3;
  std::string obj = TREEREMODEL_SAMPLE_TREE, plot, qsmFile, variants;
  bool defaults = false;
  for (int i = 2; i < argc; i += 2)
  {
    if (!std::strcmp(argv[i], "--defaults"))
    {
      defaults = true; // a flag: no value follows
      --i;
      continue;
    }
    if (i + 1 >= argc)
    {
      break;
    }
    if (!std::strcmp(argv[i], "--branches"))
    {
      branches = std::stoul(argv[i + 1]);
    }
    else if (!std::strcmp(argv[i], "--dir"))
    {
      dir = argv[i + 1];
    }
    else if (!std::strcmp(argv[i], "--frames"))
    {
      frames = std::max(1, std::atoi(argv[i + 1]));
    }
    else if (!std::strcmp(argv[i], "--size"))
    {
      if (std::sscanf(argv[i + 1], "%dx%d", &width, &height) != 2 || width < 1 || height < 1)
      {
        std::cerr << "--size needs WIDTHxHEIGHT\n";
        return 2;
      }
    }
    else if (!std::strcmp(argv[i], "--obj"))
    {
      obj = argv[i + 1];
    }
    else if (!std::strcmp(argv[i], "--variants"))
    {
      variants = argv[i + 1];
    }
    else if (!std::strcmp(argv[i], "--rounds"))
    {
      rounds = std::max(1, std::atoi(argv[i + 1]));
    }
    else if (!std::strcmp(argv[i], "--qsm"))
    {
      qsmFile = argv[i + 1];
    }
    else if (!std::strcmp(argv[i], "--plot"))
    {
      plot = argv[i + 1];
    }
  }
  if (what == "reader")
  {
    return BenchReader(branches, dir);
  }
  if (what == "pages")
  {
    return BenchPages();
  }
  if (what == "skeleton")
  {
    return BenchSkeleton(dir);
  }
  if (what == "table1")
  {
    return BenchTable1(obj, frames, width, height, plot, defaults);
  }
  if (what == "animation")
  {
    return BenchAnimation(obj, frames, width, height, rounds);
  }
  if (what == "wrap")
  {
    return BenchWrap(dir);
  }
  if (what == "surface")
  {
    return BenchSurface(obj, dir, variants);
  }
  if (what == "write")
  {
    return BenchWrite(branches, dir);
  }
  if (what == "qsm")
  {
    return BenchQSM(dir, qsmFile);
  }
  std::cerr << "unknown benchmark " << what << "\n";
  return 2;
}
