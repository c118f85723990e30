// SPDX-License-Identifier: MIT
// Markov logic networks in Alchemy's language (Richardson & Domingos, MLJ 2006): types,
// constants, predicates (with exactly-one blocks `P(x,y!)`), weighted first-order formulas, and
// evidence databases. Parsed from `.mln` / `.db` text; Tuffy's `*` closed-world marks and
// pracmln's `?x` variables are read, other dialect constructs are refused with a located message.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "curio/core/result.h"
#include "curio/core/status.h"

namespace curio::mln {

struct TypeInfo {
  std::string name;
  std::vector<int> constants;  // global constant ids, in declaration order
  bool declared = false;       // declared with `name = {...}` (then the list is closed)
  Location where;
};

struct PredicateInfo {
  std::string name;
  std::vector<int> arg_types;
  int block_arg = -1;          // index of the `!` argument: exactly one true per other-args tuple
  bool closed_world = false;   // Tuffy's `*` mark
  Location where;
};

struct Term {
  bool is_variable = false;
  int id = -1;                 // variable index in the formula, or global constant id
  bool per_constant = false;   // `+x`: one weight per constant of x
  Location where;
};

struct FormulaNode {
  enum class Kind : std::uint8_t { kAtom, kEquals, kNot, kAnd, kOr, kImplies, kIff, kExists, kForall };
  Kind kind = Kind::kAtom;
  int predicate = -1;          // kAtom
  std::vector<Term> terms;     // kAtom arguments; kEquals: the two sides
  std::vector<int> children;   // node indices
  std::vector<int> bound_vars; // kExists / kForall
  Location where;
};

struct Formula {
  std::vector<FormulaNode> nodes;
  int root = -1;
  std::vector<std::string> var_names;
  std::vector<int> var_types;  // type id per variable
  double weight = 0.0;
  bool hard = false;
  bool weight_given = false;   // false: no weight in the file (learnable, 0 for inference)
  int weight_variable = -1;    // RockIt `conf:` formulas: weight read from this variable's constant
  std::string text;            // source text of the formula (without weight)
  Location where;
};

struct ParseOptions {
  std::size_t max_file_bytes = 64u << 20;
  int max_include_depth = 16;
  /// Constants of the model after a type declaration (lists and integer ranges `{1,...,n}`);
  /// each costs about 150 bytes, and no predicate over a larger type fits the grounding limits.
  std::size_t max_declared_constants = 5'000'000;
  Status Validate() const;
};

/// A parsed MLN. Constants can be added after parsing (evidence, programmatic use).
class Mln {
 public:
  const std::vector<TypeInfo>& types() const { return types_; }
  const std::vector<PredicateInfo>& predicates() const { return predicates_; }
  const std::vector<Formula>& formulas() const { return formulas_; }
  std::vector<Formula>& mutable_formulas() { return formulas_; }
  const std::vector<std::string>& constant_names() const { return constant_names_; }

  int FindType(std::string_view name) const;
  int FindPredicate(std::string_view name) const;
  int FindConstant(std::string_view name) const;
  /// Adds the type if missing; returns its id.
  int AddType(std::string_view name, Location where = {});
  /// Adds `name` to type `type` (and to the global constant table); returns the constant id.
  /// Fails when the type was declared with a closed `{...}` list that lacks the name.
  Result<int> AddConstant(int type, std::string_view name, const Location& where = {},
                          bool allow_extending_declared = false);
  int AddPredicate(PredicateInfo p);
  void AddFormula(Formula f) { formulas_.push_back(std::move(f)); }
  bool TypeHasConstant(int type, int constant) const;
  std::string AtomString(int predicate, const std::vector<int>& args) const;
  std::string FormulaString(const Formula& f) const;  // canonical printing

  /// Parses `.mln` text (appending to this model). `file` names the text in messages and is the
  /// base of relative `#include` paths.
  Status Parse(std::string_view text, const std::string& file, const ParseOptions& options = {});
  Status ParseFile(const std::string& path, const ParseOptions& options = {});

 private:
  friend class MlnParser;
  std::vector<TypeInfo> types_;
  std::vector<PredicateInfo> predicates_;
  std::vector<Formula> formulas_;
  std::vector<std::string> constant_names_;
  std::unordered_map<std::string, int> type_index_, predicate_index_, constant_index_;
  std::vector<std::vector<char>> type_membership_;  // [type][constant]
};

/// One ground atom of evidence.
struct GroundLiteral {
  int predicate = -1;
  std::vector<int> args;
  bool value = true;
  Location where;
};

/// Evidence database: ground atoms with truth values (`P(A,B)`, `!P(A,B)`). Constants that are
/// not yet known are added to the argument types (Alchemy semantics) unless the type was
/// declared with a closed list.
struct Database {
  std::vector<GroundLiteral> atoms;
  /// `options` applies to pracmln domain declarations (`type = {...}` lines) in the database.
  Status Parse(Mln& mln, std::string_view text, const std::string& file, const ParseOptions& options = {});
  Status ParseFile(Mln& mln, const std::string& path, std::size_t max_bytes = 256u << 20);
};

/// Parses one ground atom such as `HasProp(O1,Red)` or `!Smokes(Ann)` against `mln`.
/// With `add_constants`, unknown constants are added to the argument types.
Result<GroundLiteral> ParseGroundAtom(Mln& mln, std::string_view text, bool add_constants,
                                      const Location& where = {});

/// A query: predicate names, or atoms with variables/constants (`advisedBy(x,y)`, `P(A,x)`).
struct QueryPattern {
  int predicate = -1;
  std::vector<int> args;  // -1 = any
};
Result<std::vector<QueryPattern>> ParseQuery(const Mln& mln, std::string_view text,
                                             const std::string& file = "<query>");

}  // namespace curio::mln
