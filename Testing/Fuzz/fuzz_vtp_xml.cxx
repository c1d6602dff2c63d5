// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer target: bytes read as a .vtp by vtkXMLPolyDataReader (from memory), then the same
// checks and consumers as fuzz_vtp, see FuzzTreeVtp.h.
#include "FuzzTreeVtp.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  treeremodel::fuzz::FuzzTreeVtpXml(data, size);
  return 0;
}
