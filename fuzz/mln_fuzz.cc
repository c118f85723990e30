// SPDX-License-Identifier: MIT
// .mln and .db parsers: the input as an MLN, as evidence against a fixed MLN, and as a query.
#include <cstdint>
#include <string>

#include "curio/mln/model.h"
#include "fuzz_input.h"

namespace {

constexpr std::string_view kFixedMln = R"(// fixed model for the .db and query paths
colour = {Red, Green, Blue}
Obj(object)
HasColour(object, colour!)
Near(object, object)
1.5 HasColour(o, Red) => Near(o, o)
Near(a, b) => Near(b, a).
)";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = curio::fuzz::AsText(data, size);
  // A 30-byte range `{0,...,n}` declares n constants; under the default limit (5,000,000) one such
  // input takes tens of seconds under ASan, a libFuzzer timeout that is no bug. The limit itself is
  // what this input then reaches (mln_parser_test checks its message).
  curio::mln::ParseOptions options;
  options.max_declared_constants = 100'000;
  {
    curio::mln::Mln mln;
    // `#include` lines resolve against the (nonexistent) folder of the name given here.
    (void)mln.Parse(text, "/nonexistent-curio-fuzz/input.mln", options);
    if (!mln.predicates().empty()) {
      curio::mln::Database db;
      (void)db.Parse(mln, text, "input.db", options);
    }
  }
  curio::mln::Mln fixed;
  if (!fixed.Parse(kFixedMln, "fixed.mln").ok()) __builtin_trap();
  curio::mln::Database db;
  (void)db.Parse(fixed, text, "input.db", options);
  (void)curio::mln::ParseQuery(fixed, text, "input.query");
  (void)curio::mln::ParseGroundAtom(fixed, text, /*add_constants=*/true);
  return 0;
}
