// SPDX-License-Identifier: MIT
// The native line format (docs/abduction.md "Native format").
#include <fmt/format.h>

#include <cctype>
#include <filesystem>

#include "curio/abduction/format.h"
#include "curio/core/text.h"
#include "format_internal.h"

namespace curio::abduction {
namespace internal {

namespace {

enum class Tok : std::uint8_t { kName, kVar, kNumber, kQuoted, kPunct, kEnd };

struct Token {
  Tok kind = Tok::kEnd;
  std::string text;
  int line = 0;
  int column = 0;
};

std::string Describe(const Token& t) {
  switch (t.kind) {
    case Tok::kEnd: return "end of input";
    case Tok::kQuoted: return "'" + text::Printable(t.text) + "'";
    default: return "\"" + text::Printable(t.text) + "\"";
  }
}

class Lexer {
 public:
  Lexer(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  Result<std::vector<Token>> Run() {
    std::vector<Token> out;
    while (true) {
      SkipSpaceAndComments();
      Token t;
      t.line = line_;
      t.column = column_;
      if (pos_ >= text_.size()) {
        t.kind = Tok::kEnd;
        out.push_back(t);
        return out;
      }
      const char c = text_[pos_];
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) ||
                                       text_[pos_] == '_'))
          t.text += Advance();
        t.kind = (std::isupper(static_cast<unsigned char>(c)) || c == '_') ? Tok::kVar : Tok::kName;
      } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                 (c == '-' && pos_ + 1 < text_.size() &&
                  std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])))) {
        t.text += Advance();
        while (pos_ < text_.size()) {
          const char d = text_[pos_];
          const bool digit = std::isdigit(static_cast<unsigned char>(d)) != 0;
          const bool dot_digit = d == '.' && pos_ + 1 < text_.size() &&
                                 std::isdigit(static_cast<unsigned char>(text_[pos_ + 1]));
          const bool exp = (d == 'e' || d == 'E') && pos_ + 1 < text_.size() &&
                           (std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])) ||
                            text_[pos_ + 1] == '-' || text_[pos_ + 1] == '+');
          if (digit || dot_digit) {
            t.text += Advance();
          } else if (exp) {
            t.text += Advance();
            t.text += Advance();
          } else {
            break;
          }
        }
        t.kind = Tok::kNumber;
      } else if (c == '\'') {
        Advance();
        while (true) {
          if (pos_ >= text_.size() || text_[pos_] == '\n')
            return InvalidData("unterminated quoted name (missing ')", {file_, t.line, t.column, {}});
          const char d = Advance();
          if (d == '\'') {
            // '' inside a quoted name is one quote (Prolog's convention; WriteNative writes it).
            if (pos_ < text_.size() && text_[pos_] == '\'') {
              t.text += Advance();
              continue;
            }
            break;
          }
          // \n is a newline and \<c> is c (a lisp string may span lines; WriteNative writes them).
          if (d == '\\' && pos_ < text_.size() && text_[pos_] != '\n') {
            const char e = Advance();
            t.text += e == 'n' ? '\n' : e;
            continue;
          }
          t.text += d;
        }
        t.kind = Tok::kQuoted;
      } else {
        t.kind = Tok::kPunct;
        const std::string_view rest = text_.substr(pos_);
        if (rest.starts_with("->") || rest.starts_with("!=")) {
          t.text += Advance();
          t.text += Advance();
        } else if (std::string_view("(),.:^!?&=").find(c) != std::string_view::npos) {
          t.text += Advance();
        } else {
          return InvalidData(fmt::format("unexpected character '{}'", text::Printable({&c, 1})),
                             {file_, t.line, t.column, {}});
        }
      }
      out.push_back(std::move(t));
    }
  }

 private:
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
  void SkipSpaceAndComments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '%' || c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') Advance();
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        Advance();
      } else {
        break;
      }
    }
  }
  std::string_view text_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

class Parser {
 public:
  Parser(std::vector<Token> toks, std::string file, const KbDefaults& defaults)
      : toks_(std::move(toks)), file_(std::move(file)), defaults_(defaults) {}

  Result<Document> Run() {
    Document doc;
    Problem* current = nullptr;
    while (Peek().kind != Tok::kEnd) {
      const Token& t = Peek();
      if (t.kind == Tok::kName && t.text == "problem" && PeekAt(1).kind != Tok::kPunct) {
        Next();
        const Token name = Next();
        if (name.kind == Tok::kEnd || name.kind == Tok::kPunct)
          return Error(name, "expected a problem name after \"problem\"");
        CURIO_RETURN_IF_ERROR(Expect("."));
        doc.problems.push_back(Problem{name.text, {}, {}, {}, Where(t)});
        current = &doc.problems.back();
      } else if (t.kind == Tok::kName && (t.text == "fact" || t.text == "obs" ||
                                          t.text == "not") &&
                 PeekAt(1).kind != Tok::kPunct) {
        const Token kw = Next();
        CURIO_ASSIGN_OR_RETURN(Literal lit, ParseAtom());
        if (kw.text == "obs") {
          Observation o{std::move(lit), defaults_.observation_cost};
          if (Accept(":")) {
            CURIO_ASSIGN_OR_RETURN(o.cost, ParseNumber("observation cost"));
          }
          CURIO_RETURN_IF_ERROR(Expect("."));
          if (current == nullptr) {
            doc.problems.push_back(Problem{DefaultProblemName(), {}, {}, {}, Where(kw)});
            current = &doc.problems.back();
          }
          current->observations.push_back(std::move(o));
        } else {
          CURIO_RETURN_IF_ERROR(Expect("."));
          if (lit.IsBuiltin()) return Error(kw, "a built-in cannot be a " + kw.text);
          if (!lit.IsGround())
            return Error(kw, fmt::format("{} {} must be ground (variables start with an "
                                         "upper-case letter or '_')",
                                         kw.text, lit.ToString()));
          if (kw.text == "not") {
            if (current == nullptr) return Error(kw, "\"not\" facts belong to a problem");
            current->negative_facts.push_back(std::move(lit));
          } else if (current == nullptr) {
            doc.kb.facts.push_back(std::move(lit));
          } else {
            current->facts.push_back(std::move(lit));
          }
        }
      } else if (t.kind == Tok::kName && t.text == "xor" && PeekAt(1).kind != Tok::kPunct) {
        Next();
        Exclusion x;
        x.where = Where(t);
        CURIO_ASSIGN_OR_RETURN(x.a, ParseAtom());
        CURIO_RETURN_IF_ERROR(Expect(","));
        CURIO_ASSIGN_OR_RETURN(x.b, ParseAtom());
        CURIO_RETURN_IF_ERROR(Expect("."));
        if (x.a.IsBuiltin() || x.b.IsBuiltin())
          return Error(t, "xor literals cannot be built-ins");
        doc.kb.exclusions.push_back(std::move(x));
      } else {
        CURIO_ASSIGN_OR_RETURN(Rule r, ParseRule());
        doc.kb.rules.push_back(std::move(r));
      }
    }
    CURIO_RETURN_IF_ERROR(doc.kb.Validate());
    return doc;
  }

 private:
  std::string DefaultProblemName() const {
    std::string stem = std::filesystem::path(file_).stem().string();
    return stem.empty() ? "problem" : stem;
  }
  Location Where(const Token& t) const { return {file_, t.line, t.column, {}}; }
  Status Error(const Token& t, const std::string& msg) const {
    return InvalidData(msg, Where(t));
  }
  const Token& Peek() const { return toks_[pos_]; }
  const Token& PeekAt(std::size_t k) const {
    return toks_[std::min(pos_ + k, toks_.size() - 1)];
  }
  Token Next() {
    Token t = toks_[pos_];
    if (pos_ + 1 < toks_.size()) ++pos_;
    return t;
  }
  bool IsPunct(const char* p) const { return Peek().kind == Tok::kPunct && Peek().text == p; }
  bool Accept(const char* p) {
    if (!IsPunct(p)) return false;
    Next();
    return true;
  }
  Status Expect(const char* p) {
    if (Accept(p)) return Status::Ok();
    return Error(Peek(), fmt::format("expected \"{}\", got {}", p, Describe(Peek())));
  }
  Result<double> ParseNumber(const std::string& what) {
    const Token t = Next();
    std::optional<double> v;
    if (t.kind == Tok::kNumber) v = text::ParseDouble(t.text);
    if (!v) return Error(t, fmt::format("expected a number for the {}, got {}", what, Describe(t)));
    if (*v < 0.0) return Error(t, fmt::format("{} must be >= 0, got {}", what, t.text));
    return *v;
  }

  Result<Term> ParseTerm() {
    struct Depth {
      int& d;
      explicit Depth(int& x) : d(++x) {}
      ~Depth() { --d; }
    } guard(depth_);
    if (depth_ > kMaxTermDepth)
      return Error(Peek(), fmt::format("term nesting deeper than {}", kMaxTermDepth));
    const Token t = Next();
    switch (t.kind) {
      case Tok::kVar: return Term::Var(t.text);
      case Tok::kNumber: return Term::Const(t.text);
      case Tok::kQuoted:  // 'f$'(X): WriteNative quotes functors that are not plain names.
      case Tok::kName: {
        if (!Accept("(")) return Term::Const(t.text);
        std::vector<Term> args;
        CURIO_RETURN_IF_ERROR(ParseArgs(args, t));
        return Term::Fn(t.text, std::move(args));
      }
      default: return Error(t, "expected a term, got " + Describe(t));
    }
  }
  // After '(' : terms separated by ',' then ')'.
  Status ParseArgs(std::vector<Term>& args, const Token& open) {
    while (true) {
      if (Peek().kind == Tok::kEnd)
        return Error(Peek(), fmt::format("expected ')' to close \"{}(\" opened at {}:{}, got end "
                                         "of input",
                                         open.text, open.line, open.column));
      CURIO_ASSIGN_OR_RETURN(Term a, ParseTerm());
      args.push_back(std::move(a));
      if (Accept(")")) return Status::Ok();
      if (!Accept(","))
        return Error(Peek(), fmt::format("expected ',' or ')' in the arguments of \"{}\", got {}",
                                         open.text, Describe(Peek())));
    }
  }
  Result<Literal> ParseAtom() {
    const Token start = Peek();
    CURIO_ASSIGN_OR_RETURN(Term t, ParseTerm());
    if (IsPunct("=") || IsPunct("!=")) {
      const std::string op = Next().text;
      CURIO_ASSIGN_OR_RETURN(Term rhs, ParseTerm());
      return Literal{op, {std::move(t), std::move(rhs)}};
    }
    if (t.kind == Term::Kind::kVariable)
      return Error(start, fmt::format("expected a literal, got the variable {} (predicates start "
                                      "with a lower-case letter)",
                                      t.name));
    // A quoted name is a predicate too (lisp predicates may hold any non-space bytes).
    if (start.kind == Tok::kNumber)
      return Error(start, "expected a literal, got " + Describe(start));
    return Literal{t.name, std::move(t.args)};
  }

  Result<Rule> ParseRule() {
    Rule r;
    const Token start = Peek();
    r.where = Where(start);
    // A rule name is a plain or a quoted name (WriteNative quotes names like "kb.lisp:3"); a name
    // followed by ':' is always the rule's name.
    if ((start.kind == Tok::kName || start.kind == Tok::kQuoted) && PeekAt(1).kind == Tok::kPunct &&
        PeekAt(1).text == ":") {
      r.name = Next().text;
      Next();
    } else {
      r.name = fmt::format("{}:{}", std::filesystem::path(file_).filename().string(), start.line);
    }
    while (true) {
      Antecedent a;
      if (Accept("!")) a.mode = Mode::kAssert;
      CURIO_ASSIGN_OR_RETURN(a.literal, ParseAtom());
      if (Accept("?")) {
        if (a.mode == Mode::kAssert)
          return Error(Peek(), "antecedent " + a.literal.ToString() +
                                   " cannot be both asserted '!' and proved '?'");
        a.mode = Mode::kProve;
      }
      if (Accept("^")) {
        CURIO_ASSIGN_OR_RETURN(double w, ParseNumber("weight"));
        a.weight = w;
      }
      if (Accept(":")) {
        CURIO_ASSIGN_OR_RETURN(double c, ParseNumber("antecedent cost"));
        a.fixed_cost = c;
      }
      r.body.push_back(std::move(a));
      if (Accept("->")) break;
      if (!Accept(",")) {
        if (Peek().kind == Tok::kEnd || IsPunct("."))
          return Error(Peek(), fmt::format("rule \"{}\": expected \"->\" before {}", r.name,
                                           Describe(Peek())));
        return Error(Peek(), fmt::format("rule \"{}\": expected ',' or \"->\" after an "
                                         "antecedent, got {}",
                                         r.name, Describe(Peek())));
      }
    }
    while (true) {
      CURIO_ASSIGN_OR_RETURN(Literal h, ParseAtom());
      r.head.push_back(std::move(h));
      if (Accept(".")) break;
      if (!Accept("&"))
        return Error(Peek(), fmt::format("rule \"{}\": expected '&' or '.' after a head literal, "
                                         "got {}",
                                         r.name, Describe(Peek())));
    }
    FillDefaultWeights(r, defaults_);
    return r;
  }

  static constexpr int kMaxTermDepth = 200;
  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  int depth_ = 0;
  std::string file_;
  KbDefaults defaults_;
};

bool IsNativeVariableName(std::string_view s) {
  return !s.empty() && (std::isupper(static_cast<unsigned char>(s[0])) || s[0] == '_');
}

bool IsPlainNativeName(std::string_view s) {
  if (s.empty() || !std::islower(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

bool IsNativeNumber(std::string_view s) { return text::ParseDouble(s).has_value() &&
                                                 std::isdigit(static_cast<unsigned char>(
                                                     s.back())); }

std::string QuotedName(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "''";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string NativeName(const std::string& s) {
  if (IsPlainNativeName(s) || IsNativeNumber(s)) return s;
  return QuotedName(s);
}

// A predicate or functor: a number-like name is quoted too, since a number never starts a literal.
std::string NativeFunctor(const std::string& s) {
  return IsPlainNativeName(s) ? s : QuotedName(s);
}

// A variable as a native identifier ([A-Z_][A-Za-z0-9_]*): names that are not plain identifiers
// (lisp variables may hold any non-space bytes) get '_' + the name with '_' written "__" and every
// other byte that is not a letter or digit written "_xx" (hex), so the text always reads back.
std::string NativeVariable(const std::string& name) {
  bool plain = !name.empty();
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') plain = false;
  if (plain) return IsNativeVariableName(name) ? name : "_" + name;
  std::string out = "_";
  for (char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) {
      out += c;
    } else if (c == '_') {
      out += "__";
    } else {
      out += fmt::format("_{:02x}", static_cast<unsigned>(u));
    }
  }
  return out;
}

std::string NativeTerm(const Term& t) {
  switch (t.kind) {
    case Term::Kind::kVariable:
      return NativeVariable(t.name);
    case Term::Kind::kConstant: return NativeName(t.name);
    case Term::Kind::kCompound: {
      std::string s = NativeFunctor(t.name) + "(";
      for (std::size_t i = 0; i < t.args.size(); ++i) s += (i ? ", " : "") + NativeTerm(t.args[i]);
      return s + ")";
    }
  }
  return t.name;
}

std::string NativeLiteral(const Literal& l) {
  if (l.IsBuiltin() && l.args.size() == 2)
    return NativeTerm(l.args[0]) + " " + l.predicate + " " + NativeTerm(l.args[1]);
  std::string s = NativeFunctor(l.predicate);
  if (l.args.empty()) return s;
  s += "(";
  for (std::size_t i = 0; i < l.args.size(); ++i) s += (i ? ", " : "") + NativeTerm(l.args[i]);
  return s + ")";
}

}  // namespace

void FillDefaultWeights(Rule& r, const KbDefaults& defaults) {
  int n = 0;
  for (const Antecedent& a : r.body)
    if (!a.literal.IsBuiltin()) ++n;
  for (Antecedent& a : r.body)
    if (!a.literal.IsBuiltin() && !a.weight) a.weight = defaults.total_weight / n;
}

Result<Document> ParseNative(std::string_view text, const std::string& file,
                             const KbDefaults& defaults) {
  CURIO_ASSIGN_OR_RETURN(std::vector<Token> toks, Lexer(text, file).Run());
  return Parser(std::move(toks), file, defaults).Run();
}

std::string FormatNumber(double x) { return fmt::format("{}", x); }

std::string WriteNativeText(const Document& doc) {
  std::string out;
  for (const Rule& r : doc.kb.rules) {
    out += NativeFunctor(r.name) + ": ";  // a number-like name is quoted: a number is no label
    for (std::size_t i = 0; i < r.body.size(); ++i) {
      const Antecedent& a = r.body[i];
      out += i ? ", " : "";
      if (a.mode == Mode::kAssert) out += "!";
      out += NativeLiteral(a.literal);
      if (a.mode == Mode::kProve) out += "?";
      if (a.weight) out += "^" + FormatNumber(*a.weight);
      if (a.fixed_cost) out += ":" + FormatNumber(*a.fixed_cost);
    }
    out += " -> ";
    for (std::size_t i = 0; i < r.head.size(); ++i)
      out += (i ? " & " : "") + NativeLiteral(r.head[i]);
    out += ".\n";
  }
  for (const Literal& f : doc.kb.facts) out += "fact " + NativeLiteral(f) + ".\n";
  for (const Exclusion& x : doc.kb.exclusions)
    out += "xor " + NativeLiteral(x.a) + ", " + NativeLiteral(x.b) + ".\n";
  for (const Problem& p : doc.problems) {
    out += "problem " + NativeName(p.name) + ".\n";
    for (const Literal& f : p.facts) out += "fact " + NativeLiteral(f) + ".\n";
    for (const Literal& f : p.negative_facts) out += "not " + NativeLiteral(f) + ".\n";
    for (const Observation& o : p.observations)
      out += "obs " + NativeLiteral(o.literal) + " : " + FormatNumber(o.cost) + ".\n";
  }
  return out;
}

}  // namespace internal
}  // namespace curio::abduction
