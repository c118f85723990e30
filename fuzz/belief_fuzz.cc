// SPDX-License-Identifier: MIT
// Belief readers: scenes, referring expressions (JSON and the CLI's --ref text, checked against a
// fixed scene) and single beliefs.
#include <cstdint>
#include <optional>

#include "curio/belief/belief.h"
#include "curio/belief/scene_io.h"
#include "curio/core/json.h"
#include "fuzz_input.h"

namespace {

constexpr std::string_view kFixedScene = R"({"schema": "curio.scene", "schema_version": 1,
 "features": {"colour": ["red", "green", "blue"], "shape": ["compact", "elongated"]},
 "objects": [{"id": "o1", "posteriors": {"colour": {"red": 0.8, "blue": 0.1},
                                         "shape": {"compact": 0.7}}},
             {"id": "o2", "posteriors": {"colour": {"blue": 0.9}, "shape": {"elongated": 0.6}}}]})";

const curio::belief::Scene& FixedScene() {
  static const std::optional<curio::belief::Scene> scene = [] {
    auto j = curio::json::Parse(kFixedScene, "fixed.json");
    if (!j.ok()) __builtin_trap();
    auto s = curio::belief::SceneFromJson(*j, "fixed.json");
    if (!s.ok()) __builtin_trap();
    return std::optional<curio::belief::Scene>(std::move(*s));
  }();
  return *scene;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace belief = curio::belief;
  const std::string_view text = curio::fuzz::AsText(data, size);
  const belief::Scene& fixed = FixedScene();
  (void)belief::ExpressionFromText(text, fixed);
  auto j = curio::json::Parse(text, "input.json");
  if (!j.ok()) return 0;
  auto scene = belief::SceneFromJson(*j, "scene.json");
  (void)belief::ExpressionFromJson(*j, fixed, "expression.json");
  if (scene.ok()) (void)belief::ExpressionFromJson(*j, *scene, "expression.json");
  (void)belief::BeliefFromJson(*j, curio::Location{"belief.json", 0, 0, ""});
  return 0;
}
