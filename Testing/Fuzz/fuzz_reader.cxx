// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: the reader core (ParseObjBuffer + BuildXfrogTree), see FuzzTargets.h.
#include "FuzzTargets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  treeremodel::fuzz::FuzzReader(data, size);
  return 0;
}
