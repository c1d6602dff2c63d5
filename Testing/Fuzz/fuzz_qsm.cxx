// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: QSM cylinder tables through the skeleton, wrap, weights and poses, see
// FuzzTargets.h.
#include "FuzzTargets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  treeremodel::fuzz::FuzzQSM(data, size);
  return 0;
}
