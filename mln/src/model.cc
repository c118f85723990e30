// SPDX-License-Identifier: MIT
// Reader of Alchemy's .mln / .db language (Alchemy user's guide §3-4) with the dialect rules in
// docs/mln.md: Tuffy `*` declarations and pracmln `?x` variables are read; other dialect
// constructs are refused with a message naming the construct and its file:line:column.
#include "curio/mln/model.h"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <functional>
#include <optional>

#include "curio/core/file.h"
#include "curio/core/text.h"

using namespace curio::text;  // NOLINT
#include "lexer.h"

namespace curio::mln {

using internal::Token;
using Kind = FormulaNode::Kind;

Status ParseOptions::Validate() const {
  if (max_file_bytes == 0) return InvalidArgument("ParseOptions::max_file_bytes = 0; must be >= 1");
  if (max_declared_constants == 0)
    return InvalidArgument("ParseOptions::max_declared_constants = 0; must be >= 1");
  if (max_include_depth < 0)
    return InvalidArgument(fmt::format("ParseOptions::max_include_depth = {}; must be >= 0",
                                       max_include_depth));
  return Status::Ok();
}

int Mln::FindType(std::string_view name) const {
  auto it = type_index_.find(std::string(name));
  return it == type_index_.end() ? -1 : it->second;
}
int Mln::FindPredicate(std::string_view name) const {
  auto it = predicate_index_.find(std::string(name));
  return it == predicate_index_.end() ? -1 : it->second;
}
int Mln::FindConstant(std::string_view name) const {
  auto it = constant_index_.find(std::string(name));
  return it == constant_index_.end() ? -1 : it->second;
}
int Mln::AddType(std::string_view name, Location where) {
  int t = FindType(name);
  if (t >= 0) return t;
  t = static_cast<int>(types_.size());
  types_.push_back({std::string(name), {}, false, std::move(where)});
  type_index_[std::string(name)] = t;
  type_membership_.emplace_back(constant_names_.size(), 0);
  return t;
}
bool Mln::TypeHasConstant(int type, int constant) const {
  const auto& m = type_membership_[static_cast<std::size_t>(type)];
  return constant >= 0 && static_cast<std::size_t>(constant) < m.size() &&
         m[static_cast<std::size_t>(constant)] != 0;
}
Result<int> Mln::AddConstant(int type, std::string_view name, const Location& where,
                             bool allow_extending_declared) {
  int c = FindConstant(name);
  if (c >= 0 && TypeHasConstant(type, c)) return c;
  TypeInfo& t = types_[static_cast<std::size_t>(type)];
  if (t.declared && !allow_extending_declared) {
    return InvalidData(fmt::format("unknown constant '{}' of type '{}' (declared at {})", name,
                                   t.name, t.where.ToString()),
                       where);
  }
  if (c < 0) {
    c = static_cast<int>(constant_names_.size());
    constant_names_.emplace_back(name);
    constant_index_[std::string(name)] = c;
    for (auto& m : type_membership_) m.push_back(0);
  }
  type_membership_[static_cast<std::size_t>(type)][static_cast<std::size_t>(c)] = 1;
  t.constants.push_back(c);
  return c;
}
int Mln::AddPredicate(PredicateInfo p) {
  const int id = static_cast<int>(predicates_.size());
  predicate_index_[p.name] = id;
  predicates_.push_back(std::move(p));
  return id;
}
std::string Mln::AtomString(int predicate, const std::vector<int>& args) const {
  std::string s = predicates_[static_cast<std::size_t>(predicate)].name + "(";
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (i) s += ',';
    s += constant_names_[static_cast<std::size_t>(args[i])];
  }
  return s + ")";
}

std::string Mln::FormulaString(const Formula& f) const {
  std::function<std::string(int, int)> rec = [&](int n, int parent_prec) -> std::string {
    const FormulaNode& node = f.nodes[static_cast<std::size_t>(n)];
    auto term = [&](const Term& t) {
      std::string s = t.per_constant ? "+" : "";
      return s + (t.is_variable ? f.var_names[static_cast<std::size_t>(t.id)]
                                : constant_names_[static_cast<std::size_t>(t.id)]);
    };
    auto child = [&](std::size_t i, int prec) { return rec(node.children[i], prec); };
    std::string s;
    int prec = 0;
    switch (node.kind) {
      case Kind::kAtom:
        s = predicates_[static_cast<std::size_t>(node.predicate)].name + "(";
        for (std::size_t i = 0; i < node.terms.size(); ++i) s += (i ? "," : "") + term(node.terms[i]);
        return s + ")";
      case Kind::kEquals: return term(node.terms[0]) + " = " + term(node.terms[1]);
      case Kind::kNot: return "!" + child(0, 9);
      case Kind::kAnd: prec = 4; [[fallthrough]];
      case Kind::kOr: {
        if (node.kind == Kind::kOr) prec = 3;
        const char* op = node.kind == Kind::kAnd ? " ^ " : " v ";
        for (std::size_t i = 0; i < node.children.size(); ++i) s += (i ? op : "") + child(i, prec + 1);
        break;
      }
      case Kind::kImplies: prec = 2; s = child(0, 3) + " => " + child(1, 2); break;
      case Kind::kIff: prec = 1; s = child(0, 2) + " <=> " + child(1, 2); break;
      case Kind::kExists:
      case Kind::kForall: {
        prec = 0;
        s = node.kind == Kind::kExists ? "EXIST " : "FORALL ";
        for (std::size_t i = 0; i < node.bound_vars.size(); ++i)
          s += (i ? "," : "") + f.var_names[static_cast<std::size_t>(node.bound_vars[i])];
        s += " " + child(0, 0);
        break;
      }
    }
    return prec < parent_prec ? "(" + s + ")" : s;
  };
  return rec(f.root, 0);
}

// ---------------------------------------------------------------------------------------------
class MlnParser {
 public:
  MlnParser(Mln& mln, const ParseOptions& options) : mln_(mln), options_(options) {}

  /// `first_line`: the line number of text's first line in `file`.
  Status ParseText(std::string_view text_in, const std::string& file, int depth, int first_line = 1) {
    std::string text(text_in);
    CURIO_RETURN_IF_ERROR(internal::StripComments(text, file));
    int line_no = first_line - 1;
    std::size_t pos = 0;
    while (pos <= text.size()) {
      std::size_t nl = text.find('\n', pos);
      if (nl == std::string::npos) nl = text.size();
      ++line_no;
      std::string_view line(text.data() + pos, nl - pos);
      pos = nl + 1;
      if (Trim(line).empty()) continue;
      file_ = file;
      line_ = line_no;
      CURIO_RETURN_IF_ERROR(internal::Tokenize(line, file, line_no, toks_));
      i_ = 0;
      CURIO_RETURN_IF_ERROR(ParseStatement(depth));
    }
    return Status::Ok();
  }

 private:
  Location Loc(int column) const { return {file_, line_, column, ""}; }
  Location Here() const { return Loc(toks_[i_].column); }
  const Token& Peek(std::size_t k = 0) const {
    return toks_[std::min(i_ + k, toks_.size() - 1)];
  }
  bool IsPunct(const std::string& p, std::size_t k = 0) const {
    return Peek(k).kind == Token::Kind::kPunct && Peek(k).text == p;
  }
  bool AtEnd() const { return Peek().kind == Token::Kind::kEnd; }
  Status Error(const std::string& msg) const { return InvalidData(msg, Here()); }
  Status Refuse(const std::string& msg) const { return Unsupported(msg, Here()); }
  Status Expect(const std::string& p) {
    if (!IsPunct(p)) return Error(fmt::format("expected '{}' but found {}", p, Describe(Peek())));
    ++i_;
    return Status::Ok();
  }
  static std::string Describe(const Token& t) {
    if (t.kind == Token::Kind::kEnd) return "end of line";
    return "'" + t.text + "'";
  }

  Status ParseStatement(int depth) {
    // #include "file"
    if (IsPunct("#")) {
      if (Peek(1).kind == Token::Kind::kIdent && Peek(1).text == "include") {
        const Location at = Here();
        i_ += 2;
        if (Peek().kind != Token::Kind::kString)
          return Error("expected a quoted file name after #include");
        std::string name = Peek().text.substr(1, Peek().text.size() - 2);
        if (depth >= options_.max_include_depth)
          return InvalidData(fmt::format("#include nested deeper than {} (cycle?)",
                                         options_.max_include_depth), at);
        std::filesystem::path p(name);
        if (p.is_relative()) p = std::filesystem::path(file_).parent_path() / p;
        ReadFileOptions ro;
        ro.max_bytes = options_.max_file_bytes;
        auto content = ReadFile(p.string(), ro);
        if (!content.ok())
          return Status(content.status().code(),
                        fmt::format("cannot #include \"{}\": {}", name, content.status().message()), at);
        const std::string saved_file = file_;
        const int saved_line = line_;
        auto saved_toks = toks_;
        const std::size_t saved_i = i_;
        CURIO_RETURN_IF_ERROR(ParseText(*content, p.string(), depth + 1));
        file_ = saved_file;
        line_ = saved_line;
        toks_ = std::move(saved_toks);
        i_ = saved_i + 1;
        if (!AtEnd()) return Error("unexpected " + Describe(Peek()) + " after #include");
        return Status::Ok();
      }
      if (Peek(1).kind == Token::Kind::kIdent)
        return Refuse(fmt::format("pracmln directive '#{}' is not supported", Peek(1).text));
      return Error("unexpected '#'");
    }
    // Refuse constructs of other dialects wherever they appear on the line.
    for (std::size_t k = 0; k < toks_.size(); ++k) {
      const Token& t = toks_[k];
      if (t.kind != Token::Kind::kPunct) continue;
      const Location at = Loc(t.column);
      if (t.text == ":-")
        return Unsupported("LoMRF definite-clause syntax ':-' is not supported", at);
      if (t.text == ":=")
        return Unsupported("RockIt/Tuffy numeric predicate definitions ':=' are not supported", at);
      if (t.text == "[" || t.text == "]")
        return Unsupported("bracketed conditions '[...]' (Tuffy/RockIt) are not supported", at);
      if (t.text == "++")
        return Unsupported("LoMRF function terms ('t++') are not supported", at);
    }
    // Type declaration: name = { ... }
    if (Peek().kind == Token::Kind::kIdent && IsPunct("=", 1)) {
      if (IsPunct("{", 2)) return ParseTypeDeclaration();
      if (Peek(2).kind == Token::Kind::kIdent && IsPunct("(", 3))
        return Unsupported("function declarations ('type = f(...)') are not supported",
                           Loc(Peek(2).column));
    }
    // Tuffy closed-world declaration: *pred(types)
    if (IsPunct("*") && Peek(1).kind == Token::Kind::kIdent && IsPunct("(", 2)) {
      ++i_;
      return ParseDeclaration(/*closed_world=*/true);
    }
    // Declaration: pred(types) with a new predicate name and nothing else on the line.
    if (Peek().kind == Token::Kind::kIdent && IsPunct("(", 1) && mln_.FindPredicate(Peek().text) < 0 &&
        LooksLikeDeclaration()) {
      return ParseDeclaration(/*closed_world=*/false);
    }
    return ParseFormulaLine();
  }

  bool LooksLikeDeclaration() const {
    std::size_t k = 2;
    while (true) {
      if (Peek(k).kind != Token::Kind::kIdent) return false;
      ++k;
      if (IsPunct("!", k)) ++k;
      if (IsPunct(")", k)) return Peek(k + 1).kind == Token::Kind::kEnd;
      if (!IsPunct(",", k)) return false;
      ++k;
    }
  }

  Status ParseTypeDeclaration() {
    const Token name = Peek();
    const Location at = Here();
    i_ += 3;  // name = {
    int t = mln_.FindType(name.text);
    if (t >= 0 && mln_.types_[static_cast<std::size_t>(t)].declared) {
      // Alchemy allows repeating a declaration; the lists are merged.
    }
    if (t < 0) t = mln_.AddType(name.text, at);
    TypeInfo& ti = mln_.types_[static_cast<std::size_t>(t)];
    if (!ti.declared) ti.where = at;
    ti.declared = true;
    // An integer range stays one item until the declaration is complete: a 30-byte range of
    // millions of constants must hit the constant limit before it costs memory.
    struct Item {
      std::string name;        // an explicit constant, when not a range
      long long lo = 0, hi = -1;  // a range lo..hi (inclusive) when lo <= hi
      Location where;
    };
    std::vector<Item> items;
    std::size_t pending = 0;  // constants this declaration adds
    const auto check_limit = [&](const Location& where) -> Status {
      if (mln_.constant_names().size() + pending > options_.max_declared_constants)
        return ResourceExhausted(
            fmt::format("type '{}' would bring the model to {} constants, more than the limit of {} "
                        "(ParseOptions::max_declared_constants)",
                        name.text, mln_.constant_names().size() + pending, options_.max_declared_constants),
            where);
      return Status::Ok();
    };
    long long last_int = 0;
    bool have_int = false;
    while (true) {
      if (IsPunct("}")) break;
      if (IsPunct("...")) {
        const Location dots = Here();
        ++i_;
        if (!have_int) return InvalidData("'...' must follow an integer in a type list", dots);
        CURIO_RETURN_IF_ERROR(Expect(","));
        if (Peek().kind != Token::Kind::kNumber)
          return Error("expected the last integer of the range after '...'");
        auto hi = ParseInt(Peek().text);
        if (!hi) return Error("expected an integer after '...'");
        const long long lo = last_int;
        if (*hi < lo) return Error(fmt::format("empty range {}...{}", lo, *hi));
        if (*hi - lo > 50'000'000) return Error("integer range longer than 50,000,000");
        pending += static_cast<std::size_t>(*hi - lo);
        CURIO_RETURN_IF_ERROR(check_limit(dots));
        if (*hi > lo) items.push_back({std::string(), lo + 1, *hi, Here()});
        ++i_;
        have_int = false;
      } else if (Peek().kind == Token::Kind::kIdent || Peek().kind == Token::Kind::kNumber ||
                 Peek().kind == Token::Kind::kString) {
        {
          auto iv = Peek().kind == Token::Kind::kNumber ? ParseInt(Peek().text) : std::nullopt;
          have_int = iv.has_value();
          last_int = have_int ? *iv : 0;
        }
        items.push_back({Peek().text, 0, -1, Here()});
        ++pending;
        CURIO_RETURN_IF_ERROR(check_limit(Here()));
        ++i_;
      } else {
        return Error(fmt::format("expected a constant in the declaration of type '{}' but found {}",
                                 name.text, Describe(Peek())));
      }
      if (IsPunct(",")) {
        ++i_;
        if (IsPunct("}")) return Error("expected a constant after ',' but found '}'");
        continue;
      }
      if (!IsPunct("}"))
        return Error(fmt::format("expected ',' or '}}' but found {}", Describe(Peek())));
    }
    ++i_;
    if (!AtEnd()) return Error("unexpected " + Describe(Peek()) + " after type declaration");
    for (const Item& item : items) {
      if (item.lo > item.hi) {
        auto r = mln_.AddConstant(t, item.name, item.where, /*allow_extending_declared=*/true);
        if (!r.ok()) return r.status();
      }
      for (long long v = item.lo; v <= item.hi; ++v) {
        auto r = mln_.AddConstant(t, std::to_string(v), item.where, /*allow_extending_declared=*/true);
        if (!r.ok()) return r.status();
      }
    }
    return Status::Ok();
  }

  Status ParseDeclaration(bool closed_world) {
    PredicateInfo p;
    p.name = Peek().text;
    p.where = Here();
    p.closed_world = closed_world;
    if (mln_.FindPredicate(p.name) >= 0)
      return Error(fmt::format("predicate '{}' declared twice (first at {})", p.name,
                               mln_.predicates_[static_cast<std::size_t>(mln_.FindPredicate(p.name))]
                                   .where.ToString()));
    i_ += 2;
    while (true) {
      if (Peek().kind != Token::Kind::kIdent)
        return Error(fmt::format("expected a type name in the declaration of '{}' but found {}",
                                 p.name, Describe(Peek())));
      p.arg_types.push_back(mln_.AddType(Peek().text, Here()));
      ++i_;
      if (IsPunct("!")) {
        if (p.block_arg >= 0) return Error(fmt::format("predicate '{}' has more than one '!' argument", p.name));
        p.block_arg = static_cast<int>(p.arg_types.size()) - 1;
        ++i_;
      }
      if (IsPunct(")")) break;
      CURIO_RETURN_IF_ERROR(Expect(","));
    }
    ++i_;
    if (!AtEnd()) return Error("unexpected " + Describe(Peek()) + " after predicate declaration");
    mln_.AddPredicate(std::move(p));
    return Status::Ok();
  }

  // ---- formulas ------------------------------------------------------------------------------
  Result<double> ParseWeightNumber() {
    bool neg = false;
    if (IsPunct("-")) {
      neg = true;
      ++i_;
    } else if (IsPunct("+") && Peek(1).kind == Token::Kind::kNumber) {
      ++i_;
    }
    if (Peek().kind != Token::Kind::kNumber) return Error("expected a number");
    auto v = ParseDouble(Peek().text);
    if (!v) return Error("malformed number '" + Peek().text + "'");
    ++i_;
    return neg ? -*v : *v;
  }

  Status ParseFormulaLine() {
    formula_ = Formula{};
    formula_.where = Here();
    pracmln_vars_ = false;
    for (const Token& t : toks_)
      if (t.kind == Token::Kind::kIdent && t.text[0] == '?') pracmln_vars_ = true;
    var_where_.clear();
    bool negate_formula = false;
    // RockIt `conf: formula` (weight from the value of variable conf).
    std::string weight_var;
    if (Peek().kind == Token::Kind::kIdent && IsPunct(":", 1)) {
      weight_var = Peek().text;
      i_ += 2;
    } else if (Peek().kind == Token::Kind::kNumber ||
               ((IsPunct("-") || IsPunct("+")) && Peek(1).kind == Token::Kind::kNumber)) {
      CURIO_ASSIGN_OR_RETURN(formula_.weight, ParseWeightNumber());
      formula_.weight_given = true;
      if ((IsPunct("*") && !(Peek(1).kind == Token::Kind::kIdent && IsPunct("(", 2))) || IsPunct("/") ||
          (IsPunct("+") && IsPunct("(", 1)) ||
          (IsPunct("-") && IsPunct("(", 1)) || (IsPunct("+") && Peek(1).kind == Token::Kind::kNumber))
        return Refuse("pracmln arithmetic weight expressions are not supported");
    } else if (Peek().kind == Token::Kind::kIdent && (Peek().text == "log" || Peek().text == "logx") &&
               IsPunct("(", 1) && Peek(2).kind != Token::Kind::kIdent) {
      // pracmln: log(p) or log(a/b)
      i_ += 2;
      CURIO_ASSIGN_OR_RETURN(double a, ParseWeightNumber());
      double b = 1.0;
      if (IsPunct("/")) {
        ++i_;
        CURIO_ASSIGN_OR_RETURN(b, ParseWeightNumber());
      }
      CURIO_RETURN_IF_ERROR(Expect(")"));
      if (!(a >= 0.0) || !(b > 0.0)) return Error("log() of a negative number");
      formula_.weight_given = true;
      if (a == 0.0) {  // pracmln: log(0) = -inf, the formula must be false (hard negation)
        negate_formula = true;
        formula_.hard = true;
      } else {
        formula_.weight = std::log(a / b);
      }
    } else if ((IsPunct("-") && Peek(1).text == "float") || Peek().text == "float") {
      // pracmln: float('inf') / -float('inf') = hard formula / hard negation.
      if (IsPunct("-")) {
        negate_formula = true;
        ++i_;
      }
      ++i_;
      CURIO_RETURN_IF_ERROR(Expect("("));
      if (!IsPunct("'") || Peek(1).text != "inf" || !IsPunct("'", 2) || !IsPunct(")", 3))
        return Error("expected float('inf')");
      i_ += 4;
      formula_.hard = true;
      formula_.weight_given = true;
    }
    if (IsPunct("*") && Peek(1).kind == Token::Kind::kIdent)
      return Refuse("Alchemy's '*' sign-expansion operator is not supported");
    if (Peek().kind == Token::Kind::kIdent && Peek().text == "P" && IsPunct("(", 1) &&
        Peek(2).kind == Token::Kind::kIdent && IsPunct("(", 3) && mln_.FindPredicate("P") < 0)
      return Refuse("pracmln probability constraints 'P(formula) = p' are not supported");
    const std::size_t text_start = i_;
    CURIO_ASSIGN_OR_RETURN(int root, ParseExpr());
    if (IsPunct(".")) {
      ++i_;
      if (formula_.weight_given && !formula_.hard)
        return InvalidData("a formula with a weight cannot also end with '.' (hard)", Loc(toks_[i_ - 1].column));
      formula_.hard = true;
    }
    if (!AtEnd()) {
      if (Peek().kind == Token::Kind::kNumber)
        return Refuse("weights after the formula are not supported; put the weight first");
      return Error("unexpected " + Describe(Peek()) + " in formula");
    }
    (void)text_start;
    if (negate_formula) root = AddNode({Kind::kNot, -1, {}, {root}, {}, formula_.where});
    formula_.root = root;
    CURIO_RETURN_IF_ERROR(InferTypes());
    if (!weight_var.empty()) {
      int v = -1;
      for (std::size_t k = 0; k < formula_.var_names.size(); ++k)
        if (formula_.var_names[k] == weight_var) v = static_cast<int>(k);
      if (v < 0)
        return InvalidData(fmt::format("weight variable '{}' does not occur in the formula", weight_var),
                           formula_.where);
      formula_.weight_variable = v;
      formula_.weight_given = true;
    }
    formula_.text = mln_.FormulaString(formula_);
    mln_.AddFormula(std::move(formula_));
    return Status::Ok();
  }

  int AddNode(FormulaNode n) {
    formula_.nodes.push_back(std::move(n));
    return static_cast<int>(formula_.nodes.size()) - 1;
  }

  Result<int> ParseExpr() { return ParseIff(); }
  Result<int> ParseIff() {
    CURIO_ASSIGN_OR_RETURN(int lhs, ParseImplies());
    while (IsPunct("<=>")) {
      const Location at = Here();
      ++i_;
      CURIO_ASSIGN_OR_RETURN(int rhs, ParseImplies());
      lhs = AddNode({Kind::kIff, -1, {}, {lhs, rhs}, {}, at});
    }
    return lhs;
  }
  Result<int> ParseImplies() {
    CURIO_ASSIGN_OR_RETURN(int lhs, ParseOr());
    if (IsPunct("=>")) {
      const Location at = Here();
      ++i_;
      CURIO_ASSIGN_OR_RETURN(int rhs, ParseImplies());
      return AddNode({Kind::kImplies, -1, {}, {lhs, rhs}, {}, at});
    }
    return lhs;
  }
  bool IsOr() const { return (Peek().kind == Token::Kind::kIdent && Peek().text == "v") || IsPunct("|"); }
  Result<int> ParseOr() {
    CURIO_ASSIGN_OR_RETURN(int first, ParseAnd());
    if (!IsOr()) return first;
    FormulaNode n{Kind::kOr, -1, {}, {first}, {}, Here()};
    while (IsOr()) {
      ++i_;
      CURIO_ASSIGN_OR_RETURN(int c, ParseAnd());
      n.children.push_back(c);
    }
    return AddNode(std::move(n));
  }
  Result<int> ParseAnd() {
    CURIO_ASSIGN_OR_RETURN(int first, ParseUnary());
    if (!IsPunct("^") && !IsPunct("&")) return first;
    FormulaNode n{Kind::kAnd, -1, {}, {first}, {}, Here()};
    while (IsPunct("^") || IsPunct("&")) {
      ++i_;
      CURIO_ASSIGN_OR_RETURN(int c, ParseUnary());
      n.children.push_back(c);
    }
    return AddNode(std::move(n));
  }
  static bool IsQuantifier(const Token& t, bool& exists) {
    if (t.kind != Token::Kind::kIdent) return false;
    const std::string s = ToLower(t.text);
    if (s == "exist" || s == "exists") {
      exists = true;
      return true;
    }
    if (s == "forall") {
      exists = false;
      return true;
    }
    return false;
  }
  Result<int> ParseUnary() {
    const Location at = Here();
    // Every '(' , '!' and quantifier recurses through five parse functions: 700 '(' overflowed the
    // stack under ASan (found by the mln fuzzer). No real formula comes near the bound.
    if (nesting_ >= kMaxFormulaNesting)
      return ResourceExhausted(fmt::format("formula nested deeper than {} levels", kMaxFormulaNesting), at);
    ++nesting_;
    struct Leave {
      int& n;
      ~Leave() { --n; }
    } leave{nesting_};
    if (IsPunct("!")) {
      ++i_;
      CURIO_ASSIGN_OR_RETURN(int c, ParseUnary());
      return AddNode({Kind::kNot, -1, {}, {c}, {}, at});
    }
    bool exists = false;
    if (IsQuantifier(Peek(), exists) && Peek(1).kind == Token::Kind::kIdent) {
      ++i_;
      FormulaNode n{exists ? Kind::kExists : Kind::kForall, -1, {}, {}, {}, at};
      while (true) {
        if (Peek().kind != Token::Kind::kIdent || !IsVariableName(Peek().text))
          return Error("expected a variable after " + std::string(exists ? "EXIST" : "FORALL"));
        n.bound_vars.push_back(VarIndex(Peek().text, Here()));
        ++i_;
        if (!IsPunct(",")) break;
        ++i_;
      }
      CURIO_ASSIGN_OR_RETURN(int body, ParseIff());
      n.children.push_back(body);
      return AddNode(std::move(n));
    }
    if (IsPunct("(")) {
      ++i_;
      CURIO_ASSIGN_OR_RETURN(int e, ParseIff());
      CURIO_RETURN_IF_ERROR(Expect(")"));
      return e;
    }
    if (IsPunct("*")) return Refuse("Alchemy's '*' sign-expansion operator is not supported");
    if (IsPunct("+") && Peek(1).kind == Token::Kind::kIdent && !IsPunct("(", 2))
      return Error("a '+' template variable must be a predicate argument");
    if (Peek().kind == Token::Kind::kIdent && IsPunct("(", 1)) return ParseAtom();
    if (Peek().kind == Token::Kind::kIdent || Peek().kind == Token::Kind::kNumber ||
        Peek().kind == Token::Kind::kString) {
      // equality  t = t  /  t != t
      CURIO_ASSIGN_OR_RETURN(Term a, ParseTerm(-1));
      bool negated = false;
      if (IsPunct("!=") || IsPunct("=/=")) {
        negated = true;
      } else if (!IsPunct("=")) {
        if (AtEnd() || IsPunct(")") || IsPunct(".") || IsPunct("^") || IsOr())
          return InvalidData(fmt::format("'{}' is not an atom (missing argument list?)",
                                         toks_[i_ - 1].text), at);
        return Error(fmt::format("expected '=' after term '{}' but found {}", toks_[i_ - 1].text,
                                 Describe(Peek())));
      }
      ++i_;
      CURIO_ASSIGN_OR_RETURN(Term b, ParseTerm(-1));
      int eq = AddNode({Kind::kEquals, -1, {a, b}, {}, {}, at});
      if (negated) return AddNode({Kind::kNot, -1, {}, {eq}, {}, at});
      return eq;
    }
    return Error("expected an atom, '!', '(' or a quantifier but found " + Describe(Peek()));
  }

  bool IsVariableName(const std::string& s) const {
    if (s[0] == '?') return true;
    if (pracmln_vars_) return false;
    return std::islower(static_cast<unsigned char>(s[0])) != 0;
  }
  int VarIndex(const std::string& name, const Location& where) {
    for (std::size_t k = 0; k < formula_.var_names.size(); ++k)
      if (formula_.var_names[k] == name) return static_cast<int>(k);
    formula_.var_names.push_back(name);
    formula_.var_types.push_back(-1);
    var_where_.push_back(where);
    return static_cast<int>(formula_.var_names.size()) - 1;
  }

  // Parses a term; `type` >= 0 is the expected type (constants are checked/added there).
  Result<Term> ParseTerm(int type) {
    Term t;
    t.where = Here();
    if (IsPunct("+")) {
      t.per_constant = true;
      ++i_;
    }
    const Token tok = Peek();
    if (tok.kind == Token::Kind::kIdent && IsPunct("(", 1))
      return Refuse(fmt::format("function term '{}(...)' is not supported", tok.text));
    if (tok.kind == Token::Kind::kIdent && IsVariableName(tok.text)) {
      t.is_variable = true;
      t.id = VarIndex(tok.text, t.where);
      ++i_;
      return t;
    }
    if (t.per_constant) return Error("'+' must be followed by a variable");
    if (tok.kind != Token::Kind::kIdent && tok.kind != Token::Kind::kNumber &&
        tok.kind != Token::Kind::kString)
      return Error("expected a variable or constant but found " + Describe(tok));
    ++i_;
    if (type >= 0) {
      CURIO_ASSIGN_OR_RETURN(t.id, mln_.AddConstant(type, tok.text, t.where));
    } else {
      // equality side: resolved once the variable types are known
      t.id = -2 - static_cast<int>(pending_constants_.size());
      pending_constants_.push_back(tok.text);
    }
    return t;
  }

  Result<int> ParseAtom() {
    const Location at = Here();
    const std::string name = Peek().text;
    const int p = mln_.FindPredicate(name);
    if (p < 0) return InvalidData(fmt::format("unknown predicate '{}'", name), at);
    i_ += 2;
    FormulaNode n{Kind::kAtom, p, {}, {}, {}, at};
    const PredicateInfo& pi = mln_.predicates_[static_cast<std::size_t>(p)];
    while (true) {
      const std::size_t k = n.terms.size();
      if (k >= pi.arg_types.size()) {
        // count the remaining args for the message
        std::size_t count = k + 1;
        for (std::size_t j = i_; j < toks_.size() && !(toks_[j].text == ")" && toks_[j].kind == Token::Kind::kPunct); ++j)
          if (toks_[j].kind == Token::Kind::kPunct && toks_[j].text == ",") ++count;
        return InvalidData(fmt::format("predicate '{}' takes {} argument{} but is given {}", name,
                                       pi.arg_types.size(), pi.arg_types.size() == 1 ? "" : "s",
                                       count), at);
      }
      CURIO_ASSIGN_OR_RETURN(Term t, ParseTerm(pi.arg_types[k]));
      if (IsPunct("!"))
        return Refuse("'!' (exists-unique) on a formula argument is not supported; declare the block on the predicate");
      n.terms.push_back(t);
      if (IsPunct(")")) break;
      if (!IsPunct(","))
        return Error(fmt::format("expected ',' or ')' but found {}", Describe(Peek())));
      ++i_;
    }
    ++i_;
    if (n.terms.size() != pi.arg_types.size())
      return InvalidData(fmt::format("predicate '{}' takes {} argument{} but is given {}", name,
                                     pi.arg_types.size(), pi.arg_types.size() == 1 ? "" : "s",
                                     n.terms.size()), at);
    return AddNode(std::move(n));
  }

  Status SetVarType(int v, int type, const Location& where) {
    int& vt = formula_.var_types[static_cast<std::size_t>(v)];
    if (vt == type) return Status::Ok();
    if (vt < 0) {
      vt = type;
      first_use_[static_cast<std::size_t>(v)] = where;
      return Status::Ok();
    }
    return InvalidData(
        fmt::format("variable '{}' is used as type '{}' at {}:{} and as type '{}'",
                    formula_.var_names[static_cast<std::size_t>(v)],
                    mln_.types_[static_cast<std::size_t>(vt)].name,
                    first_use_[static_cast<std::size_t>(v)].line,
                    first_use_[static_cast<std::size_t>(v)].column,
                    mln_.types_[static_cast<std::size_t>(type)].name),
        where);
  }

  Status InferTypes() {
    first_use_.assign(formula_.var_names.size(), {});
    for (const FormulaNode& n : formula_.nodes) {
      if (n.kind != Kind::kAtom) continue;
      const PredicateInfo& pi = mln_.predicates_[static_cast<std::size_t>(n.predicate)];
      for (std::size_t k = 0; k < n.terms.size(); ++k)
        if (n.terms[k].is_variable)
          CURIO_RETURN_IF_ERROR(SetVarType(n.terms[k].id, pi.arg_types[k], n.terms[k].where));
    }
    // Equalities: propagate types between the two sides until nothing changes.
    bool changed = true;
    while (changed) {
      changed = false;
      for (FormulaNode& n : formula_.nodes) {
        if (n.kind != Kind::kEquals) continue;
        Term& a = n.terms[0];
        Term& b = n.terms[1];
        auto type_of = [&](const Term& t) {
          return t.is_variable ? formula_.var_types[static_cast<std::size_t>(t.id)] : -1;
        };
        int ta = type_of(a), tb = type_of(b);
        if (a.is_variable && b.is_variable) {
          if (ta >= 0 && tb < 0) { CURIO_RETURN_IF_ERROR(SetVarType(b.id, ta, b.where)); changed = true; }
          else if (tb >= 0 && ta < 0) { CURIO_RETURN_IF_ERROR(SetVarType(a.id, tb, a.where)); changed = true; }
          else if (ta >= 0 && tb >= 0 && ta != tb) CURIO_RETURN_IF_ERROR(SetVarType(b.id, ta, b.where));
        }
      }
    }
    for (FormulaNode& n : formula_.nodes) {
      if (n.kind != Kind::kEquals) continue;
      for (int side = 0; side < 2; ++side) {
        Term& t = n.terms[static_cast<std::size_t>(side)];
        if (t.is_variable || t.id >= 0) continue;
        const Term& other = n.terms[static_cast<std::size_t>(1 - side)];
        const std::string& cname = pending_constants_[static_cast<std::size_t>(-2 - t.id)];
        int type = other.is_variable ? formula_.var_types[static_cast<std::size_t>(other.id)] : -1;
        if (type < 0) {
          const int c = mln_.FindConstant(cname);
          if (c < 0) return InvalidData(fmt::format("unknown constant '{}' in equality", cname), t.where);
          t.id = c;
          continue;
        }
        CURIO_ASSIGN_OR_RETURN(t.id, mln_.AddConstant(type, cname, t.where));
      }
    }
    pending_constants_.clear();
    for (std::size_t v = 0; v < formula_.var_names.size(); ++v)
      if (formula_.var_types[v] < 0)
        return InvalidData(fmt::format("variable '{}' has no type (it is not an argument of any predicate)",
                                       formula_.var_names[v]), var_where_[v]);
    return Status::Ok();
  }

  Mln& mln_;
  const ParseOptions options_;  // a copy: the .db reader passes a temporary
  static constexpr int kMaxFormulaNesting = 256;
  int nesting_ = 0;  // ParseUnary calls on the stack
  std::string file_;
  int line_ = 0;
  std::vector<Token> toks_;
  std::size_t i_ = 0;
  Formula formula_;
  bool pracmln_vars_ = false;
  std::vector<Location> var_where_, first_use_;
  std::vector<std::string> pending_constants_;
};

Status Mln::Parse(std::string_view text, const std::string& file, const ParseOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  MlnParser parser(*this, options);
  return parser.ParseText(text, file, 0);
}

Status Mln::ParseFile(const std::string& path, const ParseOptions& options) {
  ReadFileOptions ro;
  ro.max_bytes = options.max_file_bytes;
  CURIO_ASSIGN_OR_RETURN(std::string text, ReadFile(path, ro));
  return Parse(text, path, options);
}

// ---- evidence ---------------------------------------------------------------------------------
namespace {
Result<GroundLiteral> ParseAtomTokens(Mln& mln, const std::vector<Token>& toks, std::size_t& i,
                                      bool add_constants, const std::string& file, int line) {
  auto loc = [&](std::size_t k) { return Location{file, line, toks[std::min(k, toks.size() - 1)].column, ""}; };
  GroundLiteral g;
  g.where = loc(i);
  if (toks[i].kind == Token::Kind::kPunct && toks[i].text == "!") {
    g.value = false;
    ++i;
  }
  if (toks[i].kind == Token::Kind::kNumber)
    return Unsupported("soft evidence (a probability before the atom) is not supported; use Engine::SetPrior", loc(i));
  if (toks[i].kind == Token::Kind::kPunct && toks[i].text == "?")
    return Unsupported("'?' unknown-atom marks in evidence are not supported", loc(i));
  if (toks[i].kind != Token::Kind::kIdent)
    return InvalidData("expected a ground atom but found '" + toks[i].text + "'", loc(i));
  const std::string name = toks[i].text;
  g.predicate = mln.FindPredicate(name);
  if (g.predicate < 0) return InvalidData(fmt::format("unknown predicate '{}'", name), loc(i));
  const PredicateInfo& pi = mln.predicates()[static_cast<std::size_t>(g.predicate)];
  const Location atom_at = loc(i);
  ++i;
  if (!(toks[i].kind == Token::Kind::kPunct && toks[i].text == "("))
    return InvalidData(fmt::format("expected '(' after '{}'", name), loc(i));
  ++i;
  while (true) {
    Token t = toks[i];
    if (t.kind == Token::Kind::kPunct && t.text == "-" && toks[i + 1].kind == Token::Kind::kNumber) {
      ++i;  // negative numeric constant (RockIt confidences)
      t.text = "-" + toks[i].text;
      t.kind = Token::Kind::kNumber;
    }
    if (t.kind != Token::Kind::kIdent && t.kind != Token::Kind::kNumber && t.kind != Token::Kind::kString) {
      return InvalidData(fmt::format("expected a constant but found {}",
                                     t.kind == Token::Kind::kEnd ? "end of line" : "'" + t.text + "'"),
                         loc(i));
    }
    if (g.args.size() >= pi.arg_types.size()) {
      std::size_t given = g.args.size() + 1;
      for (std::size_t j = i; j < toks.size() && toks[j].text != ")"; ++j) given += toks[j].text == "," ? 1 : 0;
      return InvalidData(fmt::format("predicate '{}' takes {} argument{} but is given {}", name,
                                     pi.arg_types.size(), pi.arg_types.size() == 1 ? "" : "s", given), atom_at);
    }
    const int type = pi.arg_types[g.args.size()];
    int c = -1;
    if (add_constants) {
      CURIO_ASSIGN_OR_RETURN(c, mln.AddConstant(type, t.text, loc(i)));
    } else {
      c = mln.FindConstant(t.text);
      if (c < 0 || !mln.TypeHasConstant(type, c))
        return InvalidData(fmt::format("unknown constant '{}' of type '{}'", t.text,
                                       mln.types()[static_cast<std::size_t>(type)].name), loc(i));
    }
    g.args.push_back(c);
    ++i;
    if (toks[i].kind == Token::Kind::kPunct && toks[i].text == ")") break;
    if (!(toks[i].kind == Token::Kind::kPunct && toks[i].text == ","))
      return InvalidData(fmt::format("expected ',' or ')' but found {}",
                                     toks[i].kind == Token::Kind::kEnd ? "end of line" : "'" + toks[i].text + "'"),
                         loc(i));
    ++i;
  }
  ++i;
  if (g.args.size() != pi.arg_types.size())
    return InvalidData(fmt::format("predicate '{}' takes {} argument{} but is given {}", name,
                                   pi.arg_types.size(), pi.arg_types.size() == 1 ? "" : "s",
                                   g.args.size()), atom_at);
  return g;
}
}  // namespace

Result<GroundLiteral> ParseGroundAtom(Mln& mln, std::string_view text, bool add_constants,
                                      const Location& where) {
  std::vector<Token> toks;
  const std::string file = where.file.empty() ? "<atom>" : where.file;
  const int line = where.line == 0 ? 1 : where.line;
  CURIO_RETURN_IF_ERROR(internal::Tokenize(text, file, line, toks));
  std::size_t i = 0;
  CURIO_ASSIGN_OR_RETURN(GroundLiteral g, ParseAtomTokens(mln, toks, i, add_constants, file, line));
  if (toks[i].kind != Token::Kind::kEnd)
    return InvalidData("unexpected '" + toks[i].text + "' after the atom", {file, line, toks[i].column, ""});
  return g;
}

Status Database::Parse(Mln& mln, std::string_view text_in, const std::string& file,
                       const ParseOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  std::string text(text_in);
  CURIO_RETURN_IF_ERROR(internal::StripComments(text, file));
  int line_no = 0;
  std::size_t pos = 0;
  std::vector<Token> toks;
  while (pos <= text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    ++line_no;
    std::string_view line(text.data() + pos, nl - pos);
    pos = nl + 1;
    if (Trim(line).empty()) continue;
    CURIO_RETURN_IF_ERROR(internal::Tokenize(line, file, line_no, toks));
    if (toks.size() >= 3 && toks[0].kind == Token::Kind::kIdent && toks[1].text == "=" &&
        toks[2].text == "{") {
      // pracmln databases may declare domains: read them as a type declaration.
      MlnParser parser(mln, options);
      CURIO_RETURN_IF_ERROR(parser.ParseText(line, file, 0, line_no));
      continue;
    }
    if (toks[0].kind == Token::Kind::kPunct && toks[0].text == "-" && toks.size() >= 3 &&
        toks[1].text == "-")
      return Unsupported("pracmln multi-database separators ('---') are not supported; split the file",
                         {file, line_no, toks[0].column, ""});
    std::size_t i = 0;
    CURIO_ASSIGN_OR_RETURN(GroundLiteral g, ParseAtomTokens(mln, toks, i, true, file, line_no));
    if (toks[i].kind != Token::Kind::kEnd)
      return InvalidData("unexpected '" + toks[i].text + "' after the atom",
                         {file, line_no, toks[i].column, ""});
    atoms.push_back(std::move(g));
  }
  return Status::Ok();
}

Status Database::ParseFile(Mln& mln, const std::string& path, std::size_t max_bytes) {
  ReadFileOptions ro;
  ro.max_bytes = max_bytes;
  CURIO_ASSIGN_OR_RETURN(std::string text, ReadFile(path, ro));
  return Parse(mln, text, path);
}

Result<std::vector<QueryPattern>> ParseQuery(const Mln& mln, std::string_view text,
                                             const std::string& file) {
  std::vector<QueryPattern> out;
  std::string t(text);
  CURIO_RETURN_IF_ERROR(internal::StripComments(t, file));
  std::vector<Token> toks;
  int line_no = 0;
  for (std::string_view line : Split(t, '\n')) {
    ++line_no;
    if (Trim(line).empty()) continue;
    CURIO_RETURN_IF_ERROR(internal::Tokenize(line, file, line_no, toks));
    std::size_t i = 0;
    while (toks[i].kind != Token::Kind::kEnd) {
      const Location at{file, line_no, toks[i].column, ""};
      if (toks[i].kind != Token::Kind::kIdent)
        return InvalidData("expected a predicate name but found '" + toks[i].text + "'", at);
      QueryPattern q;
      q.predicate = mln.FindPredicate(toks[i].text);
      if (q.predicate < 0) return InvalidData(fmt::format("unknown query predicate '{}'", toks[i].text), at);
      const PredicateInfo& pi = mln.predicates()[static_cast<std::size_t>(q.predicate)];
      ++i;
      if (toks[i].text == "(" && toks[i].kind == Token::Kind::kPunct) {
        ++i;
        while (true) {
          const Token& a = toks[i];
          const Location aat{file, line_no, a.column, ""};
          if (a.kind == Token::Kind::kEnd) return InvalidData("unterminated query atom", aat);
          const bool var = a.kind == Token::Kind::kIdent &&
                           (std::islower(static_cast<unsigned char>(a.text[0])) != 0 || a.text[0] == '?');
          if (var) {
            q.args.push_back(-1);
          } else {
            const int c = mln.FindConstant(a.text);
            if (c < 0) return InvalidData(fmt::format("unknown constant '{}' in query", a.text), aat);
            q.args.push_back(c);
          }
          ++i;
          if (toks[i].text == ")") break;
          if (toks[i].text != ",") return InvalidData("expected ',' or ')' in query atom", {file, line_no, toks[i].column, ""});
          ++i;
        }
        ++i;
        if (q.args.size() != pi.arg_types.size())
          return InvalidData(fmt::format("predicate '{}' takes {} arguments but the query gives {}",
                                         pi.name, pi.arg_types.size(), q.args.size()), at);
      } else {
        q.args.assign(pi.arg_types.size(), -1);
      }
      out.push_back(std::move(q));
      if (toks[i].text == ",") ++i;
    }
  }
  return out;
}

}  // namespace curio::mln
