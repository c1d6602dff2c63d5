// SPDX-License-Identifier: BSD-3-Clause
// The generator's QSM writer for the ParaView build, which has no tree-remodel program:
//   generate_qsm OUT FORMAT BRANCHES TRUTH.json   (FORMAT: simpleforest, archi or treeqsm)
#include "QSMGenerator.h"
#include "TreeGenerator.h"

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

int main(int argc, char* argv[])
{
  if (argc != 5)
  {
    std::cerr << "usage: generate_qsm OUT simpleforest|archi|treeqsm BRANCHES TRUTH.json\n";
    return 2;
  }
  const std::string format = argv[2];
  treeremodel::QSMGeneratorOptions options;
  options.Format = format == "archi" ? treeremodel::QSMWriteFormat::ARchi
    : format == "treeqsm"            ? treeremodel::QSMWriteFormat::TreeQSMText
                                     : treeremodel::QSMWriteFormat::SimpleForest;
  const auto tree = treeremodel::OptionsForBranchCount(std::strtoul(argv[3], nullptr, 10), 3);
  const auto qsm = treeremodel::GenerateQSM(tree, options);
  std::string error;
  if (!treeremodel::WriteQSMFile(qsm, options, argv[1], error))
  {
    std::cerr << error << "\n";
    return 1;
  }
  std::ofstream(argv[4]) << treeremodel::QSMTruthJson(qsm) << "\n";
  return 0;
}
