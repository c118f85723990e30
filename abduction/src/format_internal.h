// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <string_view>

#include "curio/abduction/format.h"

namespace curio::abduction::internal {

/// Gives every non-builtin antecedent without a weight total_weight / n (n = non-builtin
/// antecedents), as Phillip's weighted converter does.
void FillDefaultWeights(Rule& rule, const KbDefaults& defaults);
Result<Document> ParseNative(std::string_view text, const std::string& file,
                             const KbDefaults& defaults);
Result<Document> ParseLisp(std::string_view text, const std::string& file,
                           const KbDefaults& defaults);
std::string WriteNativeText(const Document& doc);
/// Shortest decimal text that reads back to the same double.
std::string FormatNumber(double x);

}  // namespace curio::abduction::internal
