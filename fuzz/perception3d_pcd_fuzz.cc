// SPDX-License-Identifier: MIT
// PCD reader (ascii, binary, binary_compressed) through a temporary file.
#include <cstdint>

#include "curio/perception3d/io.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  curio::fuzz::TempInputFile file(curio::fuzz::AsText(data, size), "cloud", ".pcd");
  if (file.written()) (void)curio::perception3d::ReadPcd(file.path());
  return 0;
}
