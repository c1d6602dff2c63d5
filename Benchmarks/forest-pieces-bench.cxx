// SPDX-License-Identifier: BSD-3-Clause
// Forests (issue 18): one vtkTreeForestReader asked for pieces 0..N-1 of a forest in turn (a
// process serving several pieces), SplitTrees on: the wall time of all N updates and the
// peak RSS; and a whole forest remodelled, counting its distinct leaf blocks.
//   treeremodel-forest-pieces-bench generate DIR FILES TREES
//       DIR/stand/f_000.obj ... of TREES trees each, DIR/plot.list naming one QSM plot of
//       FILES x TREES trees
//   treeremodel-forest-pieces-bench read FOREST PIECES
//   treeremodel-forest-pieces-bench remodel FOREST
#include "vtkNew.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkTreeForestReader.h"
#include "vtkTreeRemodeler.h"

#include "QSMGenerator.h"
#include "TreeGenerator.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <sys/resource.h>

int main(int argc, char* argv[])
{
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "generate" && argc == 5)
  {
    const std::string dir = argv[2];
    const int files = std::atoi(argv[3]), trees = std::atoi(argv[4]);
    std::filesystem::create_directories(dir + "/stand");
    treeremodel::TreeGeneratorOptions options;
    options.Levels = 3;
    options.ChildrenPerBranch = { 6, 3 };
    options.Leaves = true;
    options.Trees = trees;
    std::string error;
    for (int f = 0; f < files; ++f)
    {
      options.Seed = 3 + f;
      char name[64];
      std::snprintf(name, sizeof(name), "/stand/f_%03d.obj", f);
      if (!treeremodel::WriteXfrogObjFile(
            treeremodel::GenerateTree(options), options, dir + name, error))
      {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 1;
      }
    }
    options.Trees = files * trees;
    options.Seed = 3;
    if (!treeremodel::WriteQSMFile(
          treeremodel::GenerateQSM(options, {}), {}, dir + "/plot.csv", error))
    {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    std::ofstream(dir + "/plot.list") << "plot.csv\n";
    return 0;
  }
  if (mode == "read" && argc == 4)
  {
    const int pieces = std::atoi(argv[3]);
    vtkNew<vtkTreeForestReader> reader;
    reader->SetFileName(argv[2]);
    int planted = 0, blocks = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int p = 0; p < pieces; ++p)
    {
      reader->UpdatePiece(p, pieces, 0);
      vtkPartitionedDataSetCollection* forest = reader->GetOutput();
      blocks = static_cast<int>(forest->GetNumberOfPartitionedDataSets());
      for (int b = 0; b < blocks; ++b)
      {
        planted += forest->GetPartitionedDataSet(b)->GetNumberOfPartitions() > 0 ? 1 : 0;
      }
    }
    const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::printf("%s pieces %d: %d blocks, %d planted over the pieces, %.4f s, peak RSS %.1f MiB\n",
      argv[2],
      pieces,
      blocks,
      planted,
      seconds,
      usage.ru_maxrss / 1024.0);
    return planted == blocks ? 0 : 1;
  }
  if (mode == "remodel" && argc == 3)
  {
    // The whole forest read and remodelled: time, peak RSS and the leaf blocks' objects.
    vtkNew<vtkTreeForestReader> reader;
    reader->SetFileName(argv[2]);
    vtkNew<vtkTreeRemodeler> remodeler;
    remodeler->SetInputConnection(reader->GetOutputPort(0));
    remodeler->SetLeavesConnection(reader->GetOutputPort(1));
    const auto start = std::chrono::steady_clock::now();
    remodeler->Update();
    const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    vtkPartitionedDataSetCollection* leaves = remodeler->GetForestOutput(2);
    std::set<vtkDataObject*> distinct;
    for (unsigned b = 0; b < leaves->GetNumberOfPartitionedDataSets(); ++b)
    {
      if (leaves->GetPartitionedDataSet(b)->GetNumberOfPartitions() > 0)
      {
        distinct.insert(leaves->GetPartitionedDataSet(b)->GetPartition(0));
      }
    }
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::printf("%s: %u trees read and remodelled in %.3f s, %zu distinct leaf objects, peak RSS "
                "%.1f MiB\n",
      argv[2],
      leaves->GetNumberOfPartitionedDataSets(),
      seconds,
      distinct.size(),
      usage.ru_maxrss / 1024.0);
    return 0;
  }
  std::fprintf(stderr,
    "usage: treeremodel-forest-pieces-bench generate DIR FILES TREES | read FOREST PIECES | "
    "remodel FOREST\n");
  return 2;
}
