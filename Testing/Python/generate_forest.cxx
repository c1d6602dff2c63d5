// SPDX-License-Identifier: BSD-3-Clause
// A test forest for the ParaView build, which has no tree-remodel program:
//   generate_forest DIR SOURCES TREES
// writes DIR/tree-<i>.obj (SOURCES small trees, seeds 1, 2, ...) and DIR/forest.csv planting
// TREES copies of them on a grid (what `tree-remodel generate DIR --forest` writes).
#include "TreeGenerator.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

int main(int argc, char* argv[])
{
  if (argc != 4)
  {
    std::cerr << "usage: generate_forest DIR SOURCES TREES\n";
    return 2;
  }
  const std::string dir = argv[1];
  const int sources = std::atoi(argv[2]), trees = std::atoi(argv[3]);
  if (sources < 1 || trees < 1)
  {
    std::cerr << "SOURCES and TREES must be positive\n";
    return 2;
  }
  treeremodel::TreeGeneratorOptions options;
  options.Levels = 2;
  options.Leaves = true;
  for (int i = 0; i < sources; ++i)
  {
    options.Seed = static_cast<std::uint32_t>(i + 1);
    std::string error;
    if (!treeremodel::WriteXfrogObjFile(treeremodel::GenerateTree(options),
          options,
          dir + "/tree-" + std::to_string(i) + ".obj",
          error))
    {
      std::cerr << error << "\n";
      return 1;
    }
  }
  std::ofstream table(dir + "/forest.csv");
  table << "file,x,y,z,rotation,scale\n";
  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(trees))));
  for (int k = 0; k < trees; ++k)
  {
    table << "tree-" << k % sources << ".obj," << 10 * (k % columns) << ",0," << 10 * (k / columns)
          << "," << (k * 137) % 360 << ",1\n";
  }
  return table ? 0 : 1;
}
