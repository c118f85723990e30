// SPDX-License-Identifier: MIT
// Abduction knowledge bases and observations in both formats (native and Phillip lisp): the input
// under each syntax; a parsed document must survive writing and reading back.
#include <cstdint>
#include <cstdio>
#include <string>

#include "curio/abduction/format.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ab = curio::abduction;
  const std::string_view text = curio::fuzz::AsText(data, size);
  for (ab::Syntax syntax : {ab::Syntax::kAuto, ab::Syntax::kNative, ab::Syntax::kLisp}) {
    auto doc = ab::ParseDocument(text, "input.kb", syntax);
    if (!doc.ok()) continue;
    // WriteNative documents ParseDocument(WriteNative(d)) == d: the text must parse again.
    const std::string native = ab::WriteNative(*doc);
    auto again = ab::ParseDocument(native, "rewritten.kb", ab::Syntax::kNative);
    if (!again.ok()) {
      std::fprintf(stderr, "abduction_fuzz: WriteNative output does not parse: %s\n--- text:\n%s\n",
                   again.status().ToString().c_str(), native.c_str());
      __builtin_trap();
    }
    (void)ab::WriteLisp(*doc, /*allow_lossy=*/true);
  }
  return 0;
}
