// SPDX-License-Identifier: BSD-3-Clause
// A forest's leaves (issue 18): N instances of the sample tree with its leaves, the bark
// drawn by one vtkTreeForestMapper in both modes, the leaves drawn by that same mapper (one
// leaf upload, one instanced draw, flutter on the GPU) against one vtkTreeLeafMapper actor
// per instance (the placement as actor matrix, the instance's bark poses, vtkLeafFlutter at
// the instance's phase), in one run:
//
//   treeremodel-forest-leaves-bench [--instances N] [--frames F] [--size WxH]
//
// Start-up time to the first frame and frames/s, still (posed once) and animated (the wind
// and the flutter at a new time every frame), at paper 13.5 and 66.5 (3.5 diagonals = 66.5),
// the camera in front of the grid's middle front tree looking into it; leaves thinned from
// one diagonal on, as the CLI does, no twig culled (so the far trees keep leaves). Each mode
// runs in a forked child. Run under
// scripts/run-headless.sh.
#include "ForkedRun.h"
#include "TreeForestTestHelpers.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkLeafFlutter.h"
#include "vtkMath.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTreeForestMapper.h"
#include "vtkTreeLeafMapper.h"
#include "vtkWindAnimator.h"

#include "TreeRenderTiming.h" // TimeFrames

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace
{
const double PaperDistances[] = { 13.5, 66.5 };

struct Figures
{
  double StartSeconds = 0.0;
  double Fps[2][2] = { { 0.0, 0.0 }, { 0.0, 0.0 } }; // [still, animated][distance]
  long long Leaves[2] = { 0, 0 };                    // drawn, still, per distance
};

bool SampleWithLeaves(vtkSmartPointer<vtkPolyData>& bark, vtkSmartPointer<vtkPolyData>& leaves)
{
  return foresttest::RemodelWithLeaves(TREEREMODEL_SAMPLE_TREE, bark, leaves);
}

// n instances on a square grid 0.6 diagonals apart, turned and scaled at random (fixed
// seed); `front`: the middle tree of the front row.
std::vector<foresttest::Instance> MakeGrid(vtkPolyData* tree, int n, double front[3])
{
  std::vector<foresttest::Instance> instances;
  const double d = foresttest::Diagonal(tree);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  std::mt19937 random(18);
  std::uniform_real_distribution<double> angle(0.0, 6.283185307179586), size(0.8, 1.2);
  double b[6];
  tree->GetBounds(b);
  for (int k = 0; k < n; ++k)
  {
    foresttest::Instance in;
    const double scale = size(random);
    const double t[3] = { 0.6 * d * (k % side) - scale * 0.5 * (b[0] + b[1]),
      -scale * b[2],
      0.6 * d * (k / side) - scale * 0.5 * (b[4] + b[5]) };
    in.Matrix = foresttest::Placement(scale, angle(random), t);
    instances.push_back(in);
  }
  front[0] = 0.6 * d * (side / 2);
  front[1] = 0.5 * (b[3] - b[2]);
  front[2] = 0.0;
  return instances;
}

void PlaceCamera(vtkRenderer* renderer, const double front[3], double distance, double d)
{
  vtkCamera* camera = renderer->GetActiveCamera();
  const double elevation = 0.15;
  camera->SetFocalPoint(front);
  camera->SetPosition(
    front[0], front[1] + distance * std::sin(elevation), front[2] - distance * std::cos(elevation));
  camera->SetViewUp(0.0, 1.0, 0.0);
  camera->SetViewAngle(30.0);
  camera->SetClippingRange(0.01 * d, distance + 1000.0 * d);
}

// One mode: "forest" (the forest mapper's leaves) or "separate" (a leaf mapper each).
Figures Run(vtkPolyData* bark,
  vtkPolyData* leaves,
  const std::string& mode,
  int n,
  int frames,
  int width,
  int height)
{
  Figures f;
  const double d = foresttest::Diagonal(bark);
  double front[3];
  const std::vector<foresttest::Instance> instances = MakeGrid(bark, n, front);
  const auto start = std::chrono::steady_clock::now();
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkRenderWindow> window;
  foresttest::SetUpWindow(window, renderer, width, height);
  const double strength = 1.0;
  vtkNew<vtkWindAnimator> wind;
  wind->SetInputDataObject(foresttest::MakeForest({ bark }, instances));
  wind->SetWindStrength(strength);
  vtkNew<vtkTreeForestMapper> forest;
  forest->SetInputConnection(wind->GetOutputPort());
  forest->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(forest);
  foresttest::StyleBark(actor);
  renderer->AddActor(actor);
  struct Own
  {
    vtkSmartPointer<vtkPolyData> Leaves;
    vtkSmartPointer<vtkLeafFlutter> Flutter;
    double Phase = 0.0;
  };
  std::vector<Own> own;
  double time = 0.4;
  wind->UpdateTimeStep(time);
  if (mode == "forest")
  {
    forest->SetLeavesData(foresttest::MakeForest({ leaves }, instances));
    forest->SetLeafThinningStartDistance(d);
    forest->SetLeafFlutterStrength(strength);
  }
  else
  {
    forest->DrawLeavesOff();
    auto* posed = vtkPartitionedDataSetCollection::SafeDownCast(wind->GetOutputDataObject(0));
    for (int i = 0; i < n; ++i)
    {
      Own o;
      o.Leaves = vtkSmartPointer<vtkPolyData>::New();
      o.Leaves->ShallowCopy(leaves);
      vtkNew<vtkFieldData> fd;
      fd->ShallowCopy(leaves->GetFieldData());
      fd->AddArray(posed->GetPartition(static_cast<unsigned int>(i), 0)
                     ->GetFieldData()
                     ->GetArray(treeremodel::arrays::BonePose));
      o.Leaves->SetFieldData(fd);
      o.Flutter = vtkSmartPointer<vtkLeafFlutter>::New();
      o.Flutter->SetInputData(o.Leaves);
      o.Flutter->SetWindStrength(strength);
      o.Phase = vtkTreeForestMapper::GetInstanceFlutterPhase(i) /
        (2.0 * vtkMath::Pi() * o.Flutter->GetFrequency());
      o.Flutter->SetTime(time + o.Phase);
      vtkNew<vtkTreeLeafMapper> mapper;
      mapper->SetInputConnection(o.Flutter->GetOutputPort());
      mapper->ScalarVisibilityOff();
      mapper->SetThinningStartDistance(d);
      vtkNew<vtkActor> leafActor;
      leafActor->SetMapper(mapper);
      vtkNew<vtkMatrix4x4> m;
      m->DeepCopy(instances[static_cast<std::size_t>(i)].Matrix.data());
      leafActor->SetUserMatrix(m);
      vtkTreeLeafMapper::SetUpLeafActor(leafActor, nullptr);
      renderer->AddActor(leafActor);
      own.push_back(o);
    }
  }
  const double scale = 3.5 * d / 66.5;
  PlaceCamera(renderer, front, PaperDistances[0] * scale, d);
  window->Render();
  window->WaitForCompletion();
  f.StartSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // an animated frame: the bark's poses and the flutter at the next time
  auto step = [&]()
  {
    time += 1.0 / 30.0;
    wind->UpdateTimeStep(time);
    auto* posed = vtkPartitionedDataSetCollection::SafeDownCast(wind->GetOutputDataObject(0));
    for (std::size_t i = 0; i < own.size(); ++i)
    {
      own[i].Leaves->GetFieldData()->AddArray(posed->GetPartition(static_cast<unsigned int>(i), 0)
                                                ->GetFieldData()
                                                ->GetArray(treeremodel::arrays::BonePose));
      own[i].Leaves->Modified();
      own[i].Flutter->SetTime(time + own[i].Phase);
    }
  };
  for (int i = 0; i < 2; ++i)
  {
    PlaceCamera(renderer, front, PaperDistances[i] * scale, d);
    f.Fps[0][i] = treerender::TimeFrames(window, frames);
    if (mode == "forest")
    {
      f.Leaves[i] = forest->GetLastLeavesDrawn();
    }
    else
    {
      vtkActorCollection* actors = renderer->GetActors();
      actors->InitTraversal();
      while (vtkActor* a = actors->GetNextActor())
      {
        if (auto* m = vtkTreeLeafMapper::SafeDownCast(a->GetMapper()))
        {
          f.Leaves[i] += m->GetLastDrawnLeafCount();
        }
      }
    }
    f.Fps[1][i] = treerender::TimeFrames(window, frames, step);
  }
  return f;
}

bool RunForked(vtkPolyData* bark,
  vtkPolyData* leaves,
  const std::string& mode,
  int n,
  int frames,
  int width,
  int height,
  Figures& f)
{
  return treebench::RunInChild(
    [&] { return Run(bark, leaves, mode, n, frames, width, height); }, f);
}
}

int main(int argc, char* argv[])
{
  int instances = 100, frames = 5, width = 400, height = 300;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    const std::string option = argv[i];
    if (option == "--instances")
    {
      instances = std::atoi(argv[i + 1]);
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
      std::cerr << "usage: treeremodel-forest-leaves-bench [--instances N] [--frames F] "
                   "[--size WxH]\n";
      return 2;
    }
  }
  vtkSmartPointer<vtkPolyData> bark, leaves;
  if (instances < 1 || !SampleWithLeaves(bark, leaves))
  {
    std::cerr << "forest-leaves-bench: the sample tree and its leaves did not remodel\n";
    return 1;
  }
  std::printf("%d instances of the sample tree (%lld base triangles, %lld leaf cells), %dx%d, "
              "%d frames per row\n",
    instances,
    static_cast<long long>(bark->GetNumberOfCells()),
    static_cast<long long>(leaves->GetNumberOfCells()),
    width,
    height,
    frames);
  Figures forest, separate;
  if (!RunForked(bark, leaves, "forest", instances, frames, width, height, forest) ||
    !RunForked(bark, leaves, "separate", instances, frames, width, height, separate))
  {
    std::cerr << "forest-leaves-bench: a run failed\n";
    return 1;
  }
  std::printf("| | forest mapper's leaves | %d vtkTreeLeafMapper actors | ratio |\n"
              "|---|---|---|---|\n",
    instances);
  std::printf("| start-up to first frame (s) | %.2f | %.2f | %.1fx faster |\n",
    forest.StartSeconds,
    separate.StartSeconds,
    separate.StartSeconds / forest.StartSeconds);
  for (int a = 0; a < 2; ++a)
  {
    for (int i = 0; i < 2; ++i)
    {
      std::printf("| frames/s, %s, paper %.1f (leaves drawn: %lld, %lld) | %.2f | %.2f | %.2fx |\n",
        a == 0 ? "still" : "animated",
        PaperDistances[i],
        forest.Leaves[i],
        separate.Leaves[i],
        forest.Fps[a][i],
        separate.Fps[a][i],
        forest.Fps[a][i] / std::max(1e-9, separate.Fps[a][i]));
    }
  }
  return 0;
}
