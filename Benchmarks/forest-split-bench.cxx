// SPDX-License-Identifier: BSD-3-Clause
// Forests (issue 18): what splitting a file of several trees costs vtkTreeForestReader. A
// generated QSM plot and an OBJ stand of TREES trees are read with SplitTrees on and off
// (one piece), and as piece 0 of 2 (which, split, reads the whole file to count its trees);
// the remodels of the split forest (trees in parallel) and of the file whole beside them.
// Best of REPEATS.
//
//   treeremodel-forest-split-bench [TREES [REPEATS]]   (default 16 5)
#include "vtkNew.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkTreeForestReader.h"
#include "vtkTreeRemodeler.h"

#include "QSMGenerator.h"
#include "TreeGenerator.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h> // for getpid

namespace
{
double Seconds(const std::chrono::steady_clock::time_point& start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Best time of `repeats` reads of `path` (a fresh reader each time).
double ReadTime(const std::string& path, bool split, int piece, int pieces, int repeats)
{
  double best = 1e30;
  for (int r = 0; r < repeats; ++r)
  {
    vtkNew<vtkTreeForestReader> reader;
    reader->SetFileName(path.c_str());
    reader->SetSplitTrees(split);
    const auto start = std::chrono::steady_clock::now();
    reader->UpdatePiece(piece, pieces, 0);
    best = std::min(best, Seconds(start));
  }
  return best;
}

double RemodelTime(const std::string& path, bool split, int repeats)
{
  double best = 1e30;
  for (int r = 0; r < repeats; ++r)
  {
    vtkNew<vtkTreeForestReader> reader;
    reader->SetFileName(path.c_str());
    reader->SetSplitTrees(split);
    reader->Update();
    vtkNew<vtkTreeRemodeler> remodeler;
    remodeler->SetInputConnection(reader->GetOutputPort(0));
    remodeler->SetLeavesConnection(reader->GetOutputPort(1));
    const auto start = std::chrono::steady_clock::now();
    remodeler->Update();
    best = std::min(best, Seconds(start));
  }
  return best;
}

void Report(const char* what, const std::string& path, int repeats)
{
  const double whole = ReadTime(path, false, 0, 1, repeats);
  const double split = ReadTime(path, true, 0, 1, repeats);
  const double wholePiece = ReadTime(path, false, 0, 2, repeats);
  const double splitPiece = ReadTime(path, true, 0, 2, repeats);
  const double remodel = RemodelTime(path, true, repeats);
  const double remodelWhole = RemodelTime(path, false, repeats);
  std::printf("%s: read whole %.4f s, split %.4f s (%.2fx); piece 0 of 2: whole %.4f s, "
              "split %.4f s; remodel split %.4f s, whole %.4f s (%.2fx); split read = %.1f %% "
              "of read + remodel\n",
    what,
    whole,
    split,
    split / whole,
    wholePiece,
    splitPiece,
    remodel,
    remodelWhole,
    remodel / remodelWhole,
    100.0 * split / (split + remodel));
}
} // namespace

int main(int argc, char* argv[])
{
  const int trees = argc > 1 ? std::max(2, std::atoi(argv[1])) : 16;
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const auto dir = std::filesystem::temp_directory_path() /
    ("treeremodel-forest-split-bench-" + std::to_string(static_cast<long>(getpid())));
  std::filesystem::create_directories(dir);
  treeremodel::TreeGeneratorOptions options;
  options.Seed = 3;
  options.Levels = 3;
  options.ChildrenPerBranch = { 6, 3 };
  options.Trees = trees;
  options.Leaves = true;
  std::string error;
  const std::string obj = (dir / "stand.obj").string();
  const std::string qsm = (dir / "plot.csv").string();
  if (!treeremodel::WriteXfrogObjFile(treeremodel::GenerateTree(options), options, obj, error) ||
    !treeremodel::WriteQSMFile(treeremodel::GenerateQSM(options, {}), {}, qsm, error))
  {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  std::printf("%d trees of %d levels, children %d x %d, best of %d\n",
    trees,
    options.Levels,
    options.ChildrenPerBranch[0],
    options.ChildrenPerBranch[1],
    repeats);
  Report("QSM plot", qsm, repeats);
  Report("OBJ stand", obj, repeats);
  std::filesystem::remove_all(dir);
  return 0;
}
