// SPDX-License-Identifier: MIT
// Colour and depth image readers (PNG, TIFF, anything OpenCV decodes) through a temporary file.
#include <cstdint>

#include "curio/perception3d/io.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  curio::fuzz::TempInputFile file(curio::fuzz::AsText(data, size), "image", ".png");
  if (!file.written()) return 0;
  (void)curio::perception3d::ReadColorImage(file.path());
  (void)curio::perception3d::ReadDepthImage(file.path(), 0.001);
  return 0;
}
