// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: TreeQSM .mat files (Core/QSMMatFile.h) through the structure check,
// libmatio and the skeleton. libmatio reads files only, so each input goes through a
// scratch file (scripts/fuzz.sh runs it with the others).
#include "QSMMatFile.h"
#include "QSMSkeleton.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  static const std::string path =
    (std::getenv("TMPDIR") ? std::string(std::getenv("TMPDIR")) : std::string("/tmp")) +
    "/fuzz_mat-" + std::to_string(::getpid()) + ".mat";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f)
  {
    return 0;
  }
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  treeremodel::QSMTable table;
  std::string error;
  if (treeremodel::ReadQSMMatFile(path, table, error))
  {
    treeremodel::QSMSkeleton qsm;
    treeremodel::BuildQSMSkeleton(table, {}, qsm, error);
  }
  return 0;
}
