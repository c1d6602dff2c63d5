// SPDX-License-Identifier: BSD-3-Clause
// Forests (issue 18): N instances of a few source trees drawn by one vtkTreeForestMapper
// (one table set per source, instanced draws) against N vtkTreeTessellationMappers (one
// actor each, the placement as actor matrix), in one run:
//
//   treeremodel-forest-bench [--instances N] [--stand M] [--frames F] [--size WxH]
//
// Start-up time to the first frame, memory (peak RSS growth: llvmpipe keeps its buffers
// in the process) and frames/s at the Table 1 distances (paper 66.5 = 3.5 diagonals of the
// sample tree), the camera at that distance in front of the forest's middle front tree,
// looking into the stand; then frames/s of an M-instance stand with the forest mapper
// alone. Each mode runs in a forked child, so its memory is its own. Run under
// scripts/run-headless.sh.
#include "ForkedRun.h"
#include "TreeForestTestHelpers.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTreeForestMapper.h"
#include "vtkTreeTessellationMapper.h"

#include "TreeRenderTiming.h" // TimeFrames, the CLI's camera

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace
{
const double PaperDistances[] = { 13.5, 25.0, 45.5, 66.5 };

long StatusKiB(const char* field)
{
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(field);
  while (std::getline(in, line))
  {
    if (line.compare(0, n, field) == 0)
    {
      return std::stol(line.substr(n + 1));
    }
  }
  return -1;
}

// The paper's set-up of Table 1 (treeremodel-bench table1), distances relative to d.
template<typename Mapper>
void PaperSetUp(Mapper* mapper, double d)
{
  mapper->ScalarVisibilityOff();
  mapper->SetMaxTessellationLevel(64.0);
  mapper->SetLevelFalloff(0.6);
  mapper->SetLevelCullDistance(3, 2.0 * d);
  mapper->SetLevelCullDistance(2, 3.0 * d);
}

struct Stand
{
  std::vector<foresttest::Instance> Instances;
  double Front[3] = { 0.0, 0.0, 0.0 }; // centre of the middle tree of the front row
  double Inward[3] = { 0.0, 0.0, 1.0 };
};

// n instances on a square grid 0.6 diagonals apart, turned and scaled at random
// (fixed seed), the sources taking turns.
Stand MakeStand(const std::vector<vtkSmartPointer<vtkPolyData>>& sources, int n)
{
  Stand stand;
  const double d = foresttest::Diagonal(sources[0]);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  std::mt19937 random(18);
  std::uniform_real_distribution<double> angle(0.0, 6.283185307179586), size(0.8, 1.2);
  for (int k = 0; k < n; ++k)
  {
    foresttest::Instance in;
    in.Source = k % static_cast<int>(sources.size());
    double b[6];
    sources[static_cast<std::size_t>(in.Source)]->GetBounds(b);
    const double scale =
      size(random) * d / foresttest::Diagonal(sources[static_cast<std::size_t>(in.Source)]);
    const double t[3] = { 0.6 * d * (k % side) - scale * 0.5 * (b[0] + b[1]),
      -scale * b[2],
      0.6 * d * (k / side) - scale * 0.5 * (b[4] + b[5]) };
    in.Matrix = foresttest::Placement(scale, angle(random), t);
    stand.Instances.push_back(in);
  }
  double b[6];
  sources[0]->GetBounds(b);
  stand.Front[0] = 0.6 * d * (side / 2);
  stand.Front[1] = 0.5 * (b[3] - b[2]);
  stand.Front[2] = 0.0;
  return stand;
}

// The camera `distance` in front of the stand's front middle tree, looking into the stand
// (slightly from above).
void PlaceCamera(vtkRenderer* renderer, const Stand& stand, double distance, double d)
{
  vtkCamera* camera = renderer->GetActiveCamera();
  const double elevation = 0.15;
  camera->SetFocalPoint(stand.Front);
  camera->SetPosition(stand.Front[0],
    stand.Front[1] + distance * std::sin(elevation),
    stand.Front[2] - distance * std::cos(elevation));
  camera->SetViewUp(0.0, 1.0, 0.0);
  camera->SetViewAngle(30.0);
  camera->SetClippingRange(0.01 * d, distance + 1000.0 * d);
}

struct Figures
{
  double StartSeconds = 0.0;
  long RssGrowthKiB = 0;
  double Fps[4] = { 0.0, 0.0, 0.0, 0.0 };
  long long Primitives[4] = { 0, 0, 0, 0 };
  long long Drawn[4] = { 0, 0, 0, 0 };
};

// One mode: "forest" or "separate", n instances; the figures into `out` (a pipe).
Figures Run(const std::vector<vtkSmartPointer<vtkPolyData>>& sources,
  const std::string& mode,
  int n,
  int frames,
  int width,
  int height,
  bool distances)
{
  Figures f;
  const double d = foresttest::Diagonal(sources[0]);
  const Stand stand = MakeStand(sources, n);
  const long rssBefore = StatusKiB("VmRSS:");
  const auto start = std::chrono::steady_clock::now();
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1.0, 1.0, 1.0);
  vtkNew<vtkRenderWindow> window;
  window->SetSize(width, height);
  window->SetMultiSamples(0);
  window->AddRenderer(renderer);
  vtkNew<vtkTreeForestMapper> forest;
  std::vector<vtkSmartPointer<vtkTreeTessellationMapper>> mappers;
  auto style = [](vtkActor* a) { a->GetProperty()->SetColor(0.55, 0.40, 0.28); };
  if (mode == "forest")
  {
    forest->SetInputDataObject(foresttest::MakeForest(sources, stand.Instances));
    PaperSetUp(forest.Get(), d);
    vtkNew<vtkActor> actor;
    actor->SetMapper(forest);
    style(actor);
    renderer->AddActor(actor);
  }
  else
  {
    for (const foresttest::Instance& in : stand.Instances)
    {
      auto mapper = vtkSmartPointer<vtkTreeTessellationMapper>::New();
      mapper->SetInputData(sources[static_cast<std::size_t>(in.Source)]);
      PaperSetUp(mapper.Get(), d);
      vtkNew<vtkActor> actor;
      actor->SetMapper(mapper);
      vtkNew<vtkMatrix4x4> m;
      m->DeepCopy(in.Matrix.data());
      actor->SetUserMatrix(m);
      style(actor);
      renderer->AddActor(actor);
      mappers.push_back(mapper);
    }
  }
  const double scale = 3.5 * d / 66.5; // as table1: paper 66.5 = 3.5 diagonals
  PlaceCamera(renderer, stand, PaperDistances[0] * scale, d);
  window->Render();
  window->WaitForCompletion();
  f.StartSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  f.RssGrowthKiB = StatusKiB("VmHWM:") - rssBefore;
  for (int i = 0; i < (distances ? 4 : 1); ++i)
  {
    const int at = distances ? i : 0;
    PlaceCamera(renderer, stand, PaperDistances[distances ? i : 3] * scale, d);
    f.Fps[at] = treerender::TimeFrames(window, frames);
    if (mode == "forest")
    {
      f.Primitives[at] = forest->GetLastPrimitivesGenerated();
      f.Drawn[at] = forest->GetLastInstancesDrawn();
    }
    else
    {
      for (auto& m : mappers)
      {
        f.Primitives[at] += std::max<vtkIdType>(m->GetLastPrimitivesGenerated(), 0);
      }
    }
  }
  return f;
}

// Runs one mode in a forked child and returns its figures.
bool RunForked(const std::vector<vtkSmartPointer<vtkPolyData>>& sources,
  const std::string& mode,
  int n,
  int frames,
  int width,
  int height,
  bool distances,
  Figures& f)
{
  return treebench::RunInChild(
    [&] { return Run(sources, mode, n, frames, width, height, distances); }, f);
}
}

int main(int argc, char* argv[])
{
  int instances = 1000, stand = 10000, frames = 5, width = 400, height = 300;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    const std::string option = argv[i];
    if (option == "--instances")
    {
      instances = std::atoi(argv[i + 1]);
    }
    else if (option == "--stand")
    {
      stand = std::atoi(argv[i + 1]);
    }
    else if (option == "--frames")
    {
      frames = std::atoi(argv[i + 1]);
    }
    else if (option == "--size" && std::sscanf(argv[i + 1], "%dx%d", &width, &height) == 2)
    {
    }
    else
    {
      std::cerr << "usage: treeremodel-forest-bench [--instances N] [--stand M] [--frames F] "
                   "[--size WxH]\n";
      return 2;
    }
  }
  const std::string temp = "/tmp";
  const auto sources = foresttest::SourceTrees(TREEREMODEL_SAMPLE_TREE, temp, 3);
  if (sources.size() != 3)
  {
    std::cerr << "forest-bench: the source trees did not remodel\n";
    return 1;
  }
  std::printf("%d instances of 3 source trees (the sample tree, %lld base triangles, and two "
              "generated trees of %lld and %lld), %dx%d, %d frames per distance\n",
    instances,
    static_cast<long long>(sources[0]->GetNumberOfCells()),
    static_cast<long long>(sources[1]->GetNumberOfCells()),
    static_cast<long long>(sources[2]->GetNumberOfCells()),
    width,
    height,
    frames);
  Figures forest, separate;
  if (!RunForked(sources, "forest", instances, frames, width, height, true, forest) ||
    !RunForked(sources, "separate", instances, frames, width, height, true, separate))
  {
    std::cerr << "forest-bench: a run failed\n";
    return 1;
  }
  std::printf(
    "| | forest mapper | %d tessellation mappers | ratio |\n|---|---|---|---|\n", instances);
  std::printf("| start-up to first frame (s) | %.2f | %.2f | %.1fx faster |\n",
    forest.StartSeconds,
    separate.StartSeconds,
    separate.StartSeconds / forest.StartSeconds);
  std::printf("| peak RSS growth (MiB) | %.1f | %.1f | %.1fx less |\n",
    forest.RssGrowthKiB / 1024.0,
    separate.RssGrowthKiB / 1024.0,
    static_cast<double>(separate.RssGrowthKiB) / std::max(1L, forest.RssGrowthKiB));
  for (int i = 0; i < 4; ++i)
  {
    // (the separate mappers' counts are not summed: a mapper the renderer culls keeps
    // its last count)
    std::printf("| frames/s at paper %.1f (forest: %lld primitives, %lld trees drawn) | "
                "%.2f | %.2f | %.2fx |\n",
      PaperDistances[i],
      forest.Primitives[i],
      forest.Drawn[i],
      forest.Fps[i],
      separate.Fps[i],
      forest.Fps[i] / std::max(1e-9, separate.Fps[i]));
  }
  if (stand > 0)
  {
    Figures big;
    if (!RunForked(sources, "forest", stand, frames, width, height, false, big))
    {
      std::cerr << "forest-bench: the stand failed\n";
      return 1;
    }
    std::printf("%d-instance stand, forest mapper, paper 66.5: start-up %.2f s, peak RSS growth "
                "%.1f MiB, %.2f frames/s (%lld primitives, %lld trees drawn)\n",
      stand,
      big.StartSeconds,
      big.RssGrowthKiB / 1024.0,
      big.Fps[0],
      big.Primitives[0],
      big.Drawn[0]);
  }
  return 0;
}
