// SPDX-License-Identifier: MIT
#pragma once

// Readers and writers for knowledge bases and observations: the native line format (documented in
// docs/abduction.md) and the lisp format of Phillip / open-David (`(B (name r) (=> lhs rhs))`,
// `(O (name p) (^ ...))`).

#include <string>
#include <string_view>
#include <vector>

#include "curio/abduction/logic.h"
#include "curio/core/result.h"

namespace curio::abduction {

/// Defaults applied by the readers where the input gives no number, matching Phillip / open-David
/// (Phillip src/ilp/ilp_weight.cpp: the antecedents of a rule without weights share a total of
/// 1.2 equally; observations cost 10).
struct KbDefaults {
  double observation_cost = 10.0;     // > 0
  double total_weight = 1.2;          // > 0; split equally over antecedents without a weight
  Status Validate() const;
};

/// A parsed file: rules and facts (the KB part) and any number of problems (observations).
struct Document {
  KnowledgeBase kb;
  std::vector<Problem> problems;
};

enum class Syntax : std::uint8_t { kAuto, kNative, kLisp };

/// Parses `text` (from `file`, used in messages). kAuto picks lisp when the first non-comment
/// character is '('. Weights of antecedents left unweighted are filled in from `defaults`, so
/// every Antecedent of the result has a weight. Errors are InvalidData with file:line:column,
/// e.g. `kb.lisp:3:18: expected ')' to close "(=>" opened at 3:9, got end of input`.
/// The result is validated (KnowledgeBase::Validate): arity clashes are errors here.
Result<Document> ParseDocument(std::string_view text, const std::string& file,
                               Syntax syntax = Syntax::kAuto, const KbDefaults& defaults = {});
/// Reads and parses a file (ReadFile size limits apply).
Result<Document> ReadDocument(const std::string& path, Syntax syntax = Syntax::kAuto,
                              const KbDefaults& defaults = {});

/// Native format text; ParseDocument(WriteNative(d)) == d.
std::string WriteNative(const Document& doc);
/// Lisp (Phillip / open-David) text with explicit `:w` weights and `:c` costs, so the engines read
/// the same numbers. Modes prove/assert and fixed costs have no lisp form: they are written as
/// comments and reported as an error unless `allow_lossy`.
Result<std::string> WriteLisp(const Document& doc, bool allow_lossy = false);

/// Lisp term convention (Phillip define.inline.h): a symbol starting with an upper-case letter is
/// a constant, anything else is a variable. The native format uses the Prolog convention instead
/// (upper case or '_' = variable).
bool IsLispConstant(std::string_view symbol);

}  // namespace curio::abduction
