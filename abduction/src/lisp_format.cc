// SPDX-License-Identifier: MIT
// The lisp format of Phillip / open-David: `(B (name r) (=> lhs rhs))`, `(O (name p) (^ ...))`.
// Terms starting with an upper-case letter are constants, all others variables (Phillip
// define.inline.h); `(p x :0.6)` gives an antecedent weight or an observation cost.
#include <fmt/format.h>

#include <cctype>
#include <filesystem>
#include <memory>

#include "curio/abduction/format.h"
#include "curio/core/file.h"
#include "curio/core/text.h"
#include "format_internal.h"

namespace curio::abduction {

bool IsLispConstant(std::string_view symbol) {
  return !symbol.empty() && std::isupper(static_cast<unsigned char>(symbol[0]));
}

namespace internal {
namespace {

struct Sexp {
  bool is_list = false;
  std::string atom;
  std::vector<Sexp> items;
  int line = 0;
  int column = 0;
};

class Reader {
 public:
  Reader(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  Result<std::vector<Sexp>> ReadAll() {
    std::vector<Sexp> out;
    while (true) {
      Skip();
      if (pos_ >= text_.size()) return out;
      if (text_[pos_] == ')') return InvalidData("unbalanced ')'", Here());
      if (text_[pos_] != '(')
        return InvalidData(fmt::format("expected '(' to start a statement, got '{}'",
                                       text::Printable(text_.substr(pos_, 12))),
                           Here());
      CURIO_ASSIGN_OR_RETURN(Sexp s, Read(0));
      out.push_back(std::move(s));
    }
  }

 private:
  static constexpr int kMaxNesting = 200;
  Location Here() const { return {file_, line_, column_, {}}; }
  char Advance() {
    const char c = text_[pos_++];
    if (c == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    return c;
  }
  void Skip() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ';') {
        while (pos_ < text_.size() && text_[pos_] != '\n') Advance();
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        Advance();
      } else {
        break;
      }
    }
  }
  Result<Sexp> Read(int nesting) {
    Skip();
    Sexp s;
    s.line = line_;
    s.column = column_;
    if (pos_ >= text_.size()) return InvalidData("unexpected end of input", Here());
    if (text_[pos_] == '(') {
      if (nesting > kMaxNesting)
        return InvalidData(fmt::format("nesting deeper than {} lists", kMaxNesting), Here());
      Advance();
      s.is_list = true;
      while (true) {
        Skip();
        if (pos_ >= text_.size())
          return InvalidData(fmt::format("expected ')' to close the list opened at {}:{}, got end "
                                         "of input",
                                         s.line, s.column),
                             Here());
        if (text_[pos_] == ')') {
          Advance();
          return s;
        }
        CURIO_ASSIGN_OR_RETURN(Sexp child, Read(nesting + 1));
        s.items.push_back(std::move(child));
      }
    }
    if (text_[pos_] == ')') return InvalidData("unbalanced ')'", Here());
    if (text_[pos_] == '"') {
      Advance();
      while (pos_ < text_.size() && text_[pos_] != '"') s.atom += Advance();
      if (pos_ >= text_.size())
        return InvalidData("unterminated string", {file_, s.line, s.column, {}});
      Advance();
      return s;
    }
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])) &&
           text_[pos_] != '(' && text_[pos_] != ')' && text_[pos_] != ';')
      s.atom += Advance();
    return s;
  }

  std::string_view text_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

class Converter {
 public:
  Converter(std::string file, const KbDefaults& defaults)
      : file_(std::move(file)), defaults_(defaults) {}

  Result<Document> Run(const std::vector<Sexp>& statements) {
    Document doc;
    for (const Sexp& s : statements) {
      if (s.items.empty() || s.items[0].is_list)
        return Error(s, "expected (B ...) or (O ...)");
      const std::string& head = s.items[0].atom;
      if (head == "B") {
        CURIO_RETURN_IF_ERROR(ConvertRule(s, doc.kb));
      } else if (head == "O") {
        CURIO_ASSIGN_OR_RETURN(Problem p, ConvertObservation(s));
        doc.problems.push_back(std::move(p));
      } else {
        return Error(s, fmt::format("unknown statement \"({}\"; expected (B ...) or (O ...)",
                                    text::Printable(head)));
      }
    }
    CURIO_RETURN_IF_ERROR(doc.kb.Validate());
    return doc;
  }

 private:
  Location Where(const Sexp& s) const { return {file_, s.line, s.column, {}}; }
  Status Error(const Sexp& s, const std::string& msg) const { return InvalidData(msg, Where(s)); }
  static bool IsForm(const Sexp& s, const char* name) {
    return s.is_list && !s.items.empty() && !s.items[0].is_list && s.items[0].atom == name;
  }

  // (name x) -> x
  Result<std::optional<std::string>> NameOf(const Sexp& stmt, std::size_t& next) const {
    next = 1;
    if (stmt.items.size() > 1 && IsForm(stmt.items[1], "name")) {
      const Sexp& n = stmt.items[1];
      if (n.items.size() != 2 || n.items[1].is_list) return Error(n, "expected (name <symbol>)");
      next = 2;
      return std::optional<std::string>(n.items[1].atom);
    }
    return std::optional<std::string>();
  }

  // A literal (pred t1 ... tn [:num]); returns the parameter number if present.
  Result<Literal> ConvertLiteral(const Sexp& s, std::optional<double>* param) const {
    if (!s.is_list || s.items.empty())
      return Error(s, fmt::format("expected a literal (pred term ...), got \"{}\"",
                                  text::Printable(s.atom)));
    if (s.items[0].is_list) return Error(s, "expected a predicate name, got a list");
    Literal lit;
    lit.predicate = s.items[0].atom;
    if (lit.predicate == "!" || lit.predicate == "not" ||
        (lit.predicate.size() > 1 && lit.predicate[0] == '!' && lit.predicate != "!="))
      return Unsupported(
          fmt::format("negated literal \"{}\" is not supported (Horn rules only)",
                      text::Printable(lit.predicate)),
          Where(s));
    for (std::size_t i = 1; i < s.items.size(); ++i) {
      const Sexp& a = s.items[i];
      if (a.is_list)
        return Error(a, fmt::format("literal \"{}\": argument {} is a list; terms are symbols",
                                    lit.predicate, i));
      if (!a.atom.empty() && a.atom[0] == ':') {
        if (i + 1 != s.items.size())
          return Error(a, fmt::format("literal \"{}\": parameter \"{}\" must come last",
                                      lit.predicate, text::Printable(a.atom)));
        // Phillip parameters look like ":0.6" or ":0.6:extra"; the first field is the number.
        const std::string_view body = std::string_view(a.atom).substr(1);
        const std::string_view first = body.substr(0, body.find(':'));
        const std::optional<double> v = text::ParseDouble(first);
        if (!v || *v < 0.0)
          return Error(a, fmt::format("literal \"{}\": expected a number >= 0 after ':', got "
                                      "\"{}\"",
                                      lit.predicate, text::Printable(a.atom)));
        if (param != nullptr) *param = *v;
        continue;
      }
      lit.args.push_back(IsLispConstant(a.atom) ? Term::Const(a.atom) : Term::Var(a.atom));
    }
    return lit;
  }

  // A literal or (^ lit ...).
  Result<std::vector<std::pair<Literal, std::optional<double>>>> ConvertConjunction(
      const Sexp& s) const {
    std::vector<std::pair<Literal, std::optional<double>>> out;
    std::vector<const Sexp*> items;
    if (IsForm(s, "^")) {
      for (std::size_t i = 1; i < s.items.size(); ++i) items.push_back(&s.items[i]);
      if (items.empty()) return Error(s, "empty conjunction (^)");
    } else {
      items.push_back(&s);
    }
    for (const Sexp* it : items) {
      if (IsForm(*it, "v")) return Unsupported("disjunction (v ...) is not supported", Where(*it));
      std::optional<double> param;
      CURIO_ASSIGN_OR_RETURN(Literal lit, ConvertLiteral(*it, &param));
      out.emplace_back(std::move(lit), param);
    }
    return out;
  }

  Status ConvertRule(const Sexp& s, KnowledgeBase& kb) {
    std::size_t next = 1;
    CURIO_ASSIGN_OR_RETURN(std::optional<std::string> name, NameOf(s, next));
    if (next >= s.items.size()) return Error(s, "(B ...) without a rule");
    if (next + 1 != s.items.size())
      return Error(s.items[next + 1], "(B ...) holds more than one rule");
    const Sexp& body = s.items[next];
    if (IsForm(body, "xor")) {
      // Phillip kb.cpp insert_inconsistency: exactly two non-equality literals.
      if (body.items.size() != 3)
        return Error(body, fmt::format("(xor ...) takes exactly two literals, got {}",
                                       body.items.size() - 1));
      Exclusion x;
      x.where = Where(s);
      CURIO_ASSIGN_OR_RETURN(x.a, ConvertLiteral(body.items[1], nullptr));
      CURIO_ASSIGN_OR_RETURN(x.b, ConvertLiteral(body.items[2], nullptr));
      if (x.a.IsBuiltin() || x.b.IsBuiltin())
        return Error(body, "(xor ...) literals cannot be equalities");
      kb.exclusions.push_back(std::move(x));
      return Status::Ok();
    }
    if (IsForm(body, "unipp"))
      // Phillip postpones such a unification while building its proof graph until another
      // unification can equate the '*' arguments: an order-dependent pruning of the candidates,
      // not a constraint on proofs with a cost meaning curio could honour exactly.
      return Unsupported(
          "(unipp ...) unification postponement is not supported: Phillip applies it while "
          "building its candidate graph (a search-order heuristic), not as a constraint on "
          "proofs; remove it, or express the intended restriction with (xor ...) or (!= x y)",
          Where(body));
    if (IsForm(body, "nil"))
      return Unsupported("constraint \"(nil\" is not supported", Where(body));
    if (!IsForm(body, "=>") || body.items.size() != 3)
      return Error(body, "expected (=> antecedents consequents)");
    Rule r;
    r.where = Where(s);
    r.name = name ? *name : fmt::format("{}:{}", std::filesystem::path(file_).filename().string(),
                                        s.line);
    CURIO_ASSIGN_OR_RETURN(auto lhs, ConvertConjunction(body.items[1]));
    CURIO_ASSIGN_OR_RETURN(auto rhs, ConvertConjunction(body.items[2]));
    for (auto& [lit, w] : lhs) {
      Antecedent a;
      a.literal = std::move(lit);
      if (w && a.literal.IsBuiltin())
        return Error(body.items[1], "a weight on a built-in literal has no meaning");
      a.weight = w;
      r.body.push_back(std::move(a));
    }
    for (auto& [lit, w] : rhs) r.head.push_back(std::move(lit));
    FillDefaultWeights(r, defaults_);
    kb.rules.push_back(std::move(r));
    return Status::Ok();
  }

  Result<Problem> ConvertObservation(const Sexp& s) const {
    std::size_t next = 1;
    CURIO_ASSIGN_OR_RETURN(std::optional<std::string> name, NameOf(s, next));
    Problem p;
    p.where = Where(s);
    p.name = name ? *name : fmt::format("{}:{}", std::filesystem::path(file_).filename().string(),
                                        s.line);
    bool have_obs = false;
    for (std::size_t i = next; i < s.items.size(); ++i) {
      const Sexp& part = s.items[i];
      // (req ...) holds gold labels for learning in Phillip; it does not change inference.
      if (IsForm(part, "req") || IsForm(part, "label")) continue;
      if (have_obs) return Error(part, "(O ...) holds more than one observation conjunction");
      CURIO_ASSIGN_OR_RETURN(auto lits, ConvertConjunction(part));
      for (auto& [lit, c] : lits)
        p.observations.push_back(Observation{std::move(lit), c ? *c : defaults_.observation_cost});
      have_obs = true;
    }
    if (!have_obs) return Error(s, "(O ...) without observations");
    return p;
  }

  std::string file_;
  KbDefaults defaults_;
};

std::string LispTerm(const Term& t, bool& lossy) {
  if (t.kind == Term::Kind::kCompound) lossy = true;
  if (t.kind == Term::Kind::kConstant && !IsLispConstant(t.name)) lossy = true;
  if (t.kind == Term::Kind::kVariable && IsLispConstant(t.name)) {
    lossy = true;
    return "_" + t.name;
  }
  return t.kind == Term::Kind::kCompound ? t.ToString() : t.name;
}

std::string LispLiteral(const Literal& l, std::optional<double> param, bool& lossy) {
  std::string s = "(" + l.predicate;
  for (const Term& t : l.args) s += " " + LispTerm(t, lossy);
  if (param) s += " :" + FormatNumber(*param);
  return s + ")";
}

}  // namespace

Result<Document> ParseLisp(std::string_view text, const std::string& file,
                           const KbDefaults& defaults) {
  CURIO_ASSIGN_OR_RETURN(std::vector<Sexp> stmts, Reader(text, file).ReadAll());
  return Converter(file, defaults).Run(stmts);
}

}  // namespace internal

Status KbDefaults::Validate() const {
  if (!(observation_cost > 0.0) || !std::isfinite(observation_cost))
    return InvalidArgument(fmt::format("KbDefaults::observation_cost = {}; must be > 0",
                                       observation_cost));
  if (!(total_weight > 0.0) || !std::isfinite(total_weight))
    return InvalidArgument(fmt::format("KbDefaults::total_weight = {}; must be > 0", total_weight));
  return Status::Ok();
}

Result<Document> ParseDocument(std::string_view text, const std::string& file, Syntax syntax,
                               const KbDefaults& defaults) {
  CURIO_RETURN_IF_ERROR(defaults.Validate());
  if (syntax == Syntax::kAuto) {
    syntax = Syntax::kNative;
    std::size_t i = 0;
    while (i < text.size()) {
      const char c = text[i];
      if (c == ';' || c == '%' || c == '#') {
        while (i < text.size() && text[i] != '\n') ++i;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
      } else {
        if (c == '(') syntax = Syntax::kLisp;
        break;
      }
    }
  }
  return syntax == Syntax::kLisp ? internal::ParseLisp(text, file, defaults)
                                 : internal::ParseNative(text, file, defaults);
}

Result<Document> ReadDocument(const std::string& path, Syntax syntax, const KbDefaults& defaults) {
  CURIO_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParseDocument(text, path, syntax, defaults);
}

std::string WriteNative(const Document& doc) { return internal::WriteNativeText(doc); }

Result<std::string> WriteLisp(const Document& doc, bool allow_lossy) {
  bool lossy = false;
  std::string out;
  for (const Rule& r : doc.kb.rules) {
    std::string lhs;
    int n = 0;
    for (const Antecedent& a : r.body) {
      if (a.mode != Mode::kAssume || a.fixed_cost) lossy = true;
      lhs += (n++ ? " " : "") + internal::LispLiteral(a.literal, a.weight, lossy);
    }
    if (r.body.size() > 1) lhs = "(^ " + lhs + ")";
    std::string rhs;
    for (std::size_t i = 0; i < r.head.size(); ++i)
      rhs += (i ? " " : "") + internal::LispLiteral(r.head[i], std::nullopt, lossy);
    if (r.head.size() > 1) rhs = "(^ " + rhs + ")";
    out += "(B (name " + r.name + ") (=> " + lhs + " " + rhs + "))\n";
  }
  for (const Exclusion& x : doc.kb.exclusions)
    out += "(B (xor " + internal::LispLiteral(x.a, std::nullopt, lossy) + " " +
           internal::LispLiteral(x.b, std::nullopt, lossy) + "))\n";
  if (!doc.kb.facts.empty()) lossy = true;
  for (const Problem& p : doc.problems) {
    if (!p.facts.empty() || !p.negative_facts.empty()) lossy = true;
    std::string obs;
    for (std::size_t i = 0; i < p.observations.size(); ++i)
      obs += (i ? " " : "") +
             internal::LispLiteral(p.observations[i].literal, p.observations[i].cost, lossy);
    out += "(O (name " + p.name + ") (^ " + obs + "))\n";
  }
  if (lossy && !allow_lossy)
    return Unsupported(
        "the document uses constructs the lisp format cannot express (prove/assert modes, fixed "
        "costs, facts, compound terms, lower-case constants or upper-case variables)");
  return out;
}

}  // namespace curio::abduction
