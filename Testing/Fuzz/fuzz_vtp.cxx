// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: corruption programs on remodelled trees through the input check and the
// GL-free consumers, see FuzzTreeVtp.h.
#include "FuzzTreeVtp.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  treeremodel::fuzz::FuzzTreeVtp(data, size);
  return 0;
}
