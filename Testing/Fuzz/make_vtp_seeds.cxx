// SPDX-License-Identifier: BSD-3-Clause
// Writes the .vtp fuzzers' seeds (FuzzTreeVtp.h, WriteVtpSeeds).
//   make_vtp_seeds OUTDIR
#include "FuzzTreeVtp.h"

int main(int argc, char** argv)
{
  if (argc != 2)
  {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  const int written = treeremodel::fuzz::WriteVtpSeeds(argv[1]);
  std::printf("%d seeds in %s\n", written, argv[1]);
  return written > 0 ? 0 : 1;
}
