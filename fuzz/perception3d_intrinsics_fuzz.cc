// SPDX-License-Identifier: MIT
// Camera intrinsics readers: the input as Open3D/curio JSON and as PCL ImageGrabber XML.
#include <cstdint>

#include "curio/perception3d/io.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = curio::fuzz::AsText(data, size);
  for (const char* extension : {".json", ".xml"}) {
    curio::fuzz::TempInputFile file(text, "intrinsics", extension);
    if (file.written()) (void)curio::perception3d::ReadIntrinsics(file.path());
  }
  return 0;
}
