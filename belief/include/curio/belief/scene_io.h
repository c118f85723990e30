// SPDX-License-Identifier: MIT
#pragma once

// Reading scene descriptions and referring expressions (docs/formats.md "## belief").

#include <string>

#include "curio/belief/binder.h"
#include "curio/core/json.h"

namespace curio::belief {

/// {"schema": "curio.scene", "schema_version": 1, "features": {"colour": ["red", ...]},
///  "objects": [{"id": "o1", "posteriors": {"colour": {"red": 0.9, ...}},
///               "measurements": {"colour": [a, b, c, d]}}],
///  "symbols": {"colour": {"red": [a, b, c, d]}}}
/// ("schema" may be omitted; "measurements"/"symbols" are optional). Errors are InvalidData at
/// `file` with the field path, e.g. `scene.json: field "objects[1].posteriors.colour.purple":
/// unknown value "purple" of feature "colour"; known: red, green, blue`.
Result<Scene> SceneFromJson(const json::Json& j, const std::string& file);
/// {"schema": "curio.expression", "schema_version": 1, "text": "the blue object",
///  "constraints": [{"feature": "colour", "value": "blue"}]}; values are checked against
/// `scene`.
Result<ReferringExpression> ExpressionFromJson(const json::Json& j, const Scene& scene,
                                               const std::string& file);
/// Parses "colour=blue,shape=elongated" (the CLI's --ref) and checks it against `scene`.
Result<ReferringExpression> ExpressionFromText(std::string_view text, const Scene& scene);

json::OrderedJson ToJson(const Scene& scene);
json::OrderedJson ToJson(const BindingResult& r);

}  // namespace curio::belief
