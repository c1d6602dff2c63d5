// SPDX-License-Identifier: BSD-3-Clause
// Forests (issue 18): trees remodelled per second by vtkTreeRemodeler on a forest with 1 and
// 2 threads (vtkSMPTools across trees), and the memory each remodelled tree holds, for
// distinct trees and for instances of a few sources.
//
//   treeremodel-forest-remodel-bench [TREES [BRANCHES [REPEATS]]]   (default 32 300 3)
#include "vtkNew.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkTreeForestReader.h"
#include "vtkTreeRemodeler.h"

#include "TreeGenerator.h"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

namespace
{
/// Bytes the heap holds (glibc's count: exact, unlike the resident size, which freed
/// memory reused keeps flat).
double HeapBytes()
{
  const struct mallinfo2 info = mallinfo2();
  return static_cast<double>(info.uordblks + info.hblkhd);
}

/// A forest (table) of `instances` rows over `trees` generated sources in `dir`.
std::string WriteForest(const std::string& dir, int trees, int branches, int instances)
{
  std::filesystem::create_directories(dir);
  std::string rows = "file,x,y,z,rotation,scale\n";
  for (int i = 0; i < trees; ++i)
  {
    auto options = treeremodel::OptionsForBranchCount(static_cast<std::size_t>(branches), 3);
    options.Seed = 100 + static_cast<std::uint32_t>(i);
    std::string error;
    const std::string file = dir + "/tree-" + std::to_string(i) + ".obj";
    if (!treeremodel::WriteXfrogObjFile(treeremodel::GenerateTree(options), options, file, error))
    {
      std::cerr << error << "\n";
      std::exit(1);
    }
  }
  for (int k = 0; k < instances; ++k)
  {
    rows += "tree-" + std::to_string(k % trees) + ".obj," + std::to_string(20 * k) + ",0,0,0,1\n";
  }
  const std::string table = dir + "/forest.csv";
  std::ofstream(table) << rows;
  return table;
}

double Seconds(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
} // namespace

int main(int argc, char* argv[])
{
  const int trees = argc > 1 ? std::max(1, std::atoi(argv[1])) : 32;
  const int branches = argc > 2 ? std::max(1, std::atoi(argv[2])) : 300;
  const int repeats = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  const std::string dir =
    (std::filesystem::temp_directory_path() / "treeremodel-forest-bench").string();
  std::filesystem::remove_all(dir);
  const std::string distinct = WriteForest(dir + "/distinct", trees, branches, trees);
  const std::string shared = WriteForest(dir + "/shared", 4, branches, trees * 8);

  vtkNew<vtkTreeForestReader> reader;
  reader->SetFileName(distinct.c_str());
  reader->Update();
  vtkNew<vtkPartitionedDataSetCollection> forest;
  forest->ShallowCopy(reader->GetOutput());
  vtkNew<vtkPartitionedDataSetCollection> leaves;
  leaves->ShallowCopy(reader->GetLeavesOutput());
  std::printf("forest: %d distinct trees of ~%d branches (%s), SMP backend %s\n",
    trees,
    branches,
    distinct.c_str(),
    vtkSMPTools::GetBackend());

  double best[3] = { 0, 1e300, 1e300 };
  for (int threads : { 1, 2 })
  {
    vtkSMPTools::Initialize(threads);
    for (int r = 0; r < repeats; ++r)
    {
      vtkNew<vtkTreeRemodeler> remodeler;
      remodeler->SetInputData(forest);
      remodeler->SetLeavesData(leaves);
      const auto start = std::chrono::steady_clock::now();
      remodeler->Update();
      best[threads] = std::min(best[threads], Seconds(start));
      if (!remodeler->GetFailures().empty())
      {
        std::cerr << "failed: " << remodeler->GetFailures().front() << "\n";
        return 1;
      }
    }
    std::printf("threads %d (vtkSMPTools::GetEstimatedNumberOfThreads %d): best of %d %.3f s, "
                "%.1f trees/s\n",
      threads,
      vtkSMPTools::GetEstimatedNumberOfThreads(),
      repeats,
      best[threads],
      trees / best[threads]);
  }
  std::printf("2 threads / 1 thread: %.2fx trees/s\n", best[1] / best[2]);

  // Memory: what the remodelled forest holds, per distinct tree and per instance.
  vtkSMPTools::Initialize(1);
  auto held = [](const std::string& table, int count)
  {
    vtkNew<vtkTreeForestReader> r;
    r->SetFileName(table.c_str());
    r->Update();
    const double before = HeapBytes();
    vtkNew<vtkTreeRemodeler> remodeler;
    remodeler->SetInputConnection(r->GetOutputPort(0));
    remodeler->SetLeavesConnection(r->GetOutputPort(1));
    remodeler->Update();
    const double after = HeapBytes();
    std::printf("%s: %d trees, heap +%.1f MiB, %.1f kB per tree\n",
      table.c_str(),
      count,
      (after - before) / 1048576.0,
      (after - before) / 1024.0 / count);
  };
  held(distinct, trees);
  held(shared, trees * 8);
  std::filesystem::remove_all(dir);
  return 0;
}
