// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: parse, tree, skeleton, wrapper, skin weights, see FuzzTargets.h.
// FUZZ_CHAIN_VERBOSE=1 prints how far each input got.
#include "FuzzTargets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  treeremodel::fuzz::FuzzChain(data, size);
  return 0;
}
