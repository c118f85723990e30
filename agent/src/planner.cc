// SPDX-License-Identifier: MIT
#include "curio/agent/planner.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <functional>
#include <limits>
#include <queue>
#include <set>
#include <unordered_map>
#include <utility>

#include "curio/core/file.h"
#include "curio/core/text.h"

namespace curio::agent {
namespace {

// ---------------------------------------------------------------------------------------------
// S-expressions with source positions.
struct SExpr {
  bool is_atom = false;
  std::string atom;  // lower-cased (PDDL is case-insensitive)
  std::vector<SExpr> list;
  int line = 0;
  int column = 0;
};

class Reader {
 public:
  Reader(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  Result<SExpr> ReadDocument() {
    SkipSpace();
    if (pos_ >= text_.size()) return Error("empty document, expected '(define ...)'");
    CURIO_ASSIGN_OR_RETURN(SExpr e, Read());
    SkipSpace();
    if (pos_ < text_.size()) return Error("unexpected text after the closing ')' of define");
    return e;
  }

  Location Here() const { return Location{file_, line_, column_, ""}; }
  const std::string& file() const { return file_; }

 private:
  Status Error(const std::string& message) const { return InvalidData(message, Here()); }

  void Advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++pos_;
  }

  void SkipSpace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ';') {
        while (pos_ < text_.size() && text_[pos_] != '\n') Advance();
      } else if (std::isspace(static_cast<unsigned char>(c)) != 0) {
        Advance();
      } else {
        break;
      }
    }
  }

  Result<SExpr> Read() {
    SkipSpace();
    if (pos_ >= text_.size()) return Error("unexpected end of file, missing ')'");
    SExpr e;
    e.line = line_;
    e.column = column_;
    const char c = text_[pos_];
    if (c == ')') return Error("unexpected ')'");
    if (c == '(') {
      Advance();
      ++depth_;
      if (depth_ > 64) return Error("expressions nested deeper than 64 levels");
      while (true) {
        SkipSpace();
        if (pos_ >= text_.size()) {
          return InvalidData("unexpected end of file, missing ')' for '(' opened here",
                             Location{file_, e.line, e.column, ""});
        }
        if (text_[pos_] == ')') {
          Advance();
          --depth_;
          return e;
        }
        CURIO_ASSIGN_OR_RETURN(SExpr child, Read());
        e.list.push_back(std::move(child));
      }
    }
    e.is_atom = true;
    while (pos_ < text_.size()) {
      const char d = text_[pos_];
      if (d == '(' || d == ')' || d == ';' || std::isspace(static_cast<unsigned char>(d)) != 0)
        break;
      if (std::isprint(static_cast<unsigned char>(d)) == 0)
        return Error(fmt::format("unexpected byte 0x{:02x}", static_cast<unsigned char>(d)));
      e.atom.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(d))));
      Advance();
    }
    return e;
  }

  std::string_view text_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
  int depth_ = 0;
};

Status ErrorAt(const std::string& file, const SExpr& e, const std::string& message) {
  return InvalidData(message, Location{file, e.line, e.column, ""});
}

std::string Describe(const SExpr& e) {
  if (e.is_atom) return "'" + e.atom + "'";
  if (!e.list.empty() && e.list[0].is_atom) return "'(" + e.list[0].atom + " ...)'";
  return "a list";
}

bool IsKeyword(const SExpr& e, std::string_view word) { return e.is_atom && e.atom == word; }

// Parses "a b - t c ?x - u" typed lists. Untyped names are of type "object".
Result<std::vector<TypedName>> ParseTypedList(const std::string& file,
                                              const SExpr& list,
                                              std::size_t from,
                                              bool variables) {
  std::vector<TypedName> out;
  std::vector<std::string> pending;
  for (std::size_t i = from; i < list.list.size(); ++i) {
    const SExpr& e = list.list[i];
    if (!e.is_atom) return ErrorAt(file, e, "expected a name in a typed list, got " + Describe(e));
    if (e.atom == "-") {
      if (i + 1 >= list.list.size() || !list.list[i + 1].is_atom)
        return ErrorAt(file, e, "expected a type name after '-'");
      if (pending.empty()) return ErrorAt(file, e, "'-' without names before it");
      for (auto& n : pending) out.push_back({std::move(n), list.list[i + 1].atom});
      pending.clear();
      ++i;
      continue;
    }
    if (variables != (e.atom[0] == '?'))
      return ErrorAt(file,
                     e,
                     variables ? "expected a variable '?name', got '" + e.atom + "'"
                               : "expected a name, got the variable '" + e.atom + "'");
    pending.push_back(e.atom);
  }
  for (auto& n : pending) out.push_back({std::move(n), "object"});
  return out;
}

struct SchemaContext {
  const std::string& file;
  const Domain& domain;
  const std::vector<TypedName>& params;
};

Status CheckTerm(const SchemaContext& ctx, const SExpr& term) {
  if (!term.is_atom) return ErrorAt(ctx.file, term, "expected a term, got " + Describe(term));
  if (term.atom[0] == '?') {
    for (const auto& p : ctx.params)
      if (p.name == term.atom) return Status::Ok();
    return ErrorAt(ctx.file, term, "unknown variable '" + term.atom + "'");
  }
  for (const auto& c : ctx.domain.constants)
    if (c.name == term.atom) return Status::Ok();
  return ErrorAt(ctx.file, term, "unknown constant '" + term.atom + "'");
}

Result<Literal> ParseAtom(const SchemaContext& ctx, const SExpr& e, bool positive) {
  if (e.is_atom || e.list.empty() || !e.list[0].is_atom)
    return ErrorAt(ctx.file, e, "expected an atom '(predicate args...)', got " + Describe(e));
  Literal lit;
  lit.predicate = e.list[0].atom;
  lit.positive = positive;
  if (lit.predicate == "=") {
    if (e.list.size() != 3) return ErrorAt(ctx.file, e, "'=' takes exactly two terms");
  } else {
    auto it = ctx.domain.predicates.find(lit.predicate);
    if (it == ctx.domain.predicates.end())
      return ErrorAt(ctx.file, e.list[0], "unknown predicate '" + lit.predicate + "'");
    if (it->second != e.list.size() - 1)
      return ErrorAt(ctx.file,
                     e,
                     fmt::format("predicate '{}' takes {} argument(s), got {}",
                                 lit.predicate,
                                 it->second,
                                 e.list.size() - 1));
  }
  for (std::size_t i = 1; i < e.list.size(); ++i) {
    CURIO_RETURN_IF_ERROR(CheckTerm(ctx, e.list[i]));
    lit.args.push_back(e.list[i].atom);
  }
  return lit;
}

// A conjunction of literals (precondition or goal).
Status ParseConjunction(const SchemaContext& ctx, const SExpr& e, std::vector<Literal>& out) {
  if (!e.is_atom && e.list.empty()) return Status::Ok();  // "()" = true
  if (!e.is_atom && IsKeyword(e.list[0], "and")) {
    for (std::size_t i = 1; i < e.list.size(); ++i)
      CURIO_RETURN_IF_ERROR(ParseConjunction(ctx, e.list[i], out));
    return Status::Ok();
  }
  if (!e.is_atom && IsKeyword(e.list[0], "not")) {
    if (e.list.size() != 2) return ErrorAt(ctx.file, e, "'not' takes exactly one atom");
    CURIO_ASSIGN_OR_RETURN(Literal lit, ParseAtom(ctx, e.list[1], false));
    out.push_back(std::move(lit));
    return Status::Ok();
  }
  if (!e.is_atom && (IsKeyword(e.list[0], "or") || IsKeyword(e.list[0], "imply") ||
                     IsKeyword(e.list[0], "forall") || IsKeyword(e.list[0], "exists")))
    return Unsupported("'" + e.list[0].atom + "' is not supported; use a conjunction of literals",
                       Location{ctx.file, e.line, e.column, ""});
  CURIO_ASSIGN_OR_RETURN(Literal lit, ParseAtom(ctx, e, true));
  out.push_back(std::move(lit));
  return Status::Ok();
}

Status ParseEffect(const SchemaContext& ctx, const SExpr& e, ActionSchema& a) {
  if (!e.is_atom && e.list.empty()) return Status::Ok();
  if (!e.is_atom && IsKeyword(e.list[0], "and")) {
    for (std::size_t i = 1; i < e.list.size(); ++i)
      CURIO_RETURN_IF_ERROR(ParseEffect(ctx, e.list[i], a));
    return Status::Ok();
  }
  if (!e.is_atom && IsKeyword(e.list[0], "increase")) {
    if (e.list.size() != 3 || e.list[1].is_atom || e.list[1].list.size() != 1 ||
        !IsKeyword(e.list[1].list[0], "total-cost"))
      return ErrorAt(ctx.file, e, "only '(increase (total-cost) <cost>)' is supported");
    const SExpr& v = e.list[2];
    if (v.is_atom) {
      auto d = text::ParseDouble(v.atom);
      if (!d || *d < 0.0)
        return ErrorAt(ctx.file, v, "action cost '" + v.atom + "' must be a number >= 0");
      a.cost += *d;
      return Status::Ok();
    }
    if (v.list.empty() || !v.list[0].is_atom)
      return ErrorAt(ctx.file, v, "expected a cost function '(f args...)'");
    auto it = ctx.domain.functions.find(v.list[0].atom);
    if (it == ctx.domain.functions.end())
      return ErrorAt(ctx.file, v.list[0], "unknown function '" + v.list[0].atom + "'");
    if (it->second != v.list.size() - 1)
      return ErrorAt(ctx.file,
                     v,
                     fmt::format("function '{}' takes {} argument(s), got {}",
                                 it->first,
                                 it->second,
                                 v.list.size() - 1));
    if (!a.cost_function.empty())
      return ErrorAt(ctx.file, v, "at most one cost function per action");
    a.cost_function = v.list[0].atom;
    for (std::size_t i = 1; i < v.list.size(); ++i) {
      CURIO_RETURN_IF_ERROR(CheckTerm(ctx, v.list[i]));
      a.cost_args.push_back(v.list[i].atom);
    }
    return Status::Ok();
  }
  if (!e.is_atom && IsKeyword(e.list[0], "not")) {
    if (e.list.size() != 2) return ErrorAt(ctx.file, e, "'not' takes exactly one atom");
    CURIO_ASSIGN_OR_RETURN(Literal lit, ParseAtom(ctx, e.list[1], false));
    if (lit.predicate == "=") return ErrorAt(ctx.file, e, "an effect cannot change '='");
    a.del.push_back(std::move(lit));
    return Status::Ok();
  }
  if (!e.is_atom && (IsKeyword(e.list[0], "when") || IsKeyword(e.list[0], "forall")))
    return Unsupported("conditional and universal effects are not supported",
                       Location{ctx.file, e.line, e.column, ""});
  CURIO_ASSIGN_OR_RETURN(Literal lit, ParseAtom(ctx, e, true));
  if (lit.predicate == "=") return ErrorAt(ctx.file, e, "an effect cannot change '='");
  a.add.push_back(std::move(lit));
  return Status::Ok();
}

Result<ActionSchema> ParseAction(const std::string& file, const Domain& domain, const SExpr& e) {
  if (e.list.size() < 2 || !e.list[1].is_atom)
    return ErrorAt(file, e, "expected '(:action name :parameters ... )'");
  ActionSchema a;
  a.name = e.list[1].atom;
  const SExpr* pre = nullptr;
  const SExpr* eff = nullptr;
  for (std::size_t i = 2; i < e.list.size(); i += 2) {
    const SExpr& key = e.list[i];
    if (!key.is_atom || i + 1 >= e.list.size())
      return ErrorAt(
          file, key, "expected ':parameters', ':precondition' or ':effect' with a value");
    const SExpr& val = e.list[i + 1];
    if (key.atom == ":parameters") {
      if (val.is_atom) return ErrorAt(file, val, "':parameters' expects a list");
      CURIO_ASSIGN_OR_RETURN(a.parameters, ParseTypedList(file, val, 0, true));
      for (const auto& p : a.parameters)
        if (p.type != "object" && !domain.type_parent.contains(p.type))
          return ErrorAt(file, val, "unknown type '" + p.type + "' of parameter " + p.name);
    } else if (key.atom == ":precondition") {
      pre = &val;
    } else if (key.atom == ":effect") {
      eff = &val;
    } else {
      return ErrorAt(file, key, "unknown action field '" + key.atom + "'");
    }
  }
  SchemaContext ctx{file, domain, a.parameters};
  if (pre != nullptr) CURIO_RETURN_IF_ERROR(ParseConjunction(ctx, *pre, a.precondition));
  if (eff == nullptr) return ErrorAt(file, e, "action '" + a.name + "' has no :effect");
  CURIO_RETURN_IF_ERROR(ParseEffect(ctx, *eff, a));
  return a;
}

Status ExpectDefine(const std::string& file,
                    const SExpr& doc,
                    std::string_view kind,
                    std::string& name) {
  if (doc.is_atom || doc.list.size() < 2 || !IsKeyword(doc.list[0], "define") ||
      doc.list[1].is_atom || doc.list[1].list.size() != 2 ||
      !IsKeyword(doc.list[1].list[0], kind) || !doc.list[1].list[1].is_atom)
    return ErrorAt(file, doc, fmt::format("expected '(define ({} name) ...)'", kind));
  name = doc.list[1].list[1].atom;
  return Status::Ok();
}

std::string AtomKey(const std::string& predicate, const std::vector<std::string>& args) {
  std::string s = "(" + predicate;
  for (const auto& a : args) s += " " + a;
  return s + ")";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
bool Domain::IsA(const std::string& type, const std::string& ancestor) const {
  std::string t = type;
  for (int guard = 0; guard < 64; ++guard) {
    if (t == ancestor) return true;
    auto it = type_parent.find(t);
    if (it == type_parent.end()) return false;
    t = it->second;
  }
  return false;
}

std::string GroundAtom::ToString() const { return AtomKey(predicate, args); }
std::string GroundAction::ToString() const { return AtomKey(name, args); }

std::size_t GroundTask::FactId(const GroundAtom& atom) const {
  auto it = index.find(atom.ToString());
  return it == index.end() ? facts.size() : it->second;
}

Result<Domain> ParseDomain(std::string_view text, const std::string& file) {
  Reader reader(text, file);
  CURIO_ASSIGN_OR_RETURN(SExpr doc, reader.ReadDocument());
  Domain d;
  CURIO_RETURN_IF_ERROR(ExpectDefine(file, doc, "domain", d.name));
  std::vector<const SExpr*> actions;
  for (std::size_t i = 2; i < doc.list.size(); ++i) {
    const SExpr& sec = doc.list[i];
    if (sec.is_atom || sec.list.empty() || !sec.list[0].is_atom)
      return ErrorAt(
          file, sec, "expected a section such as '(:predicates ...)', got " + Describe(sec));
    const std::string& key = sec.list[0].atom;
    if (key == ":requirements") {
      for (std::size_t j = 1; j < sec.list.size(); ++j) {
        const SExpr& r = sec.list[j];
        static const std::set<std::string> kOk = {
            ":strips", ":typing", ":action-costs", ":negative-preconditions", ":equality"};
        if (!r.is_atom || !kOk.contains(r.atom))
          return Unsupported("requirement " + Describe(r) + " is not supported",
                             Location{file, r.line, r.column, ""});
      }
    } else if (key == ":types") {
      CURIO_ASSIGN_OR_RETURN(auto types, ParseTypedList(file, sec, 1, false));
      for (const auto& t : types) {
        if (t.name == "object") return ErrorAt(file, sec, "type 'object' is predefined");
        d.type_parent[t.name] = t.type;
      }
    } else if (key == ":constants") {
      CURIO_ASSIGN_OR_RETURN(d.constants, ParseTypedList(file, sec, 1, false));
    } else if (key == ":predicates" || key == ":functions") {
      for (std::size_t j = 1; j < sec.list.size(); ++j) {
        const SExpr& p = sec.list[j];
        if (p.is_atom && p.atom == "-" && key == ":functions") {
          ++j;  // "- number" after a function declaration
          continue;
        }
        if (p.is_atom || p.list.empty() || !p.list[0].is_atom)
          return ErrorAt(file, p, "expected a declaration '(name ?args...)', got " + Describe(p));
        CURIO_ASSIGN_OR_RETURN(auto args, ParseTypedList(file, p, 1, true));
        auto& table = key == ":predicates" ? d.predicates : d.functions;
        if (table.contains(p.list[0].atom))
          return ErrorAt(file, p, "'" + p.list[0].atom + "' declared twice");
        if (key == ":functions" && p.list[0].atom == "total-cost") continue;
        table[p.list[0].atom] = args.size();
      }
    } else if (key == ":action") {
      actions.push_back(&sec);
    } else {
      return ErrorAt(file, sec.list[0], "unknown domain section '" + key + "'");
    }
  }
  for (const auto& [t, parent] : d.type_parent)
    if (parent != "object" && !d.type_parent.contains(parent))
      return InvalidData("type '" + t + "' derives from undeclared type '" + parent + "'",
                         Location{file, doc.line, doc.column, ""});
  std::set<std::string> names;
  for (const SExpr* a : actions) {
    CURIO_ASSIGN_OR_RETURN(ActionSchema schema, ParseAction(file, d, *a));
    if (!names.insert(schema.name).second)
      return ErrorAt(file, *a, "action '" + schema.name + "' defined twice");
    d.actions.push_back(std::move(schema));
  }
  return d;
}

Result<Domain> LoadDomain(const std::string& path) {
  CURIO_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParseDomain(text, path);
}

Result<Problem> ParseProblem(std::string_view text, const std::string& file, const Domain& domain) {
  Reader reader(text, file);
  CURIO_ASSIGN_OR_RETURN(SExpr doc, reader.ReadDocument());
  Problem p;
  CURIO_RETURN_IF_ERROR(ExpectDefine(file, doc, "problem", p.name));
  std::vector<TypedName> all = domain.constants;
  const SExpr* init = nullptr;
  const SExpr* goal = nullptr;
  for (std::size_t i = 2; i < doc.list.size(); ++i) {
    const SExpr& sec = doc.list[i];
    if (sec.is_atom || sec.list.empty() || !sec.list[0].is_atom)
      return ErrorAt(file, sec, "expected a section such as '(:init ...)', got " + Describe(sec));
    const std::string& key = sec.list[0].atom;
    if (key == ":domain") {
      if (sec.list.size() != 2 || !sec.list[1].is_atom || sec.list[1].atom != domain.name)
        return ErrorAt(file, sec, "problem is for another domain (expected '" + domain.name + "')");
    } else if (key == ":objects") {
      CURIO_ASSIGN_OR_RETURN(auto objs, ParseTypedList(file, sec, 1, false));
      for (const auto& o : objs) {
        if (o.type != "object" && !domain.type_parent.contains(o.type))
          return ErrorAt(file, sec, "unknown type '" + o.type + "' of object '" + o.name + "'");
        p.objects.push_back(o);
        all.push_back(o);
      }
    } else if (key == ":init") {
      init = &sec;
    } else if (key == ":goal") {
      if (sec.list.size() != 2) return ErrorAt(file, sec, "':goal' takes one formula");
      goal = &sec.list[1];
    } else if (key == ":metric") {
      continue;  // always minimise total-cost
    } else {
      return ErrorAt(file, sec.list[0], "unknown problem section '" + key + "'");
    }
  }
  Domain with_objects = domain;
  with_objects.constants = all;
  const std::vector<TypedName> no_params;
  SchemaContext octx{file, with_objects, no_params};
  if (init != nullptr) {
    for (std::size_t j = 1; j < init->list.size(); ++j) {
      const SExpr& a = init->list[j];
      if (!a.is_atom && a.list.size() == 3 && IsKeyword(a.list[0], "=")) {
        const SExpr& f = a.list[1];
        if (f.is_atom || f.list.empty() || !f.list[0].is_atom ||
            !domain.functions.contains(f.list[0].atom))
          return ErrorAt(file, f, "expected '(= (function args) number)' with a declared function");
        std::vector<std::string> args;
        for (std::size_t k = 1; k < f.list.size(); ++k) {
          CURIO_RETURN_IF_ERROR(CheckTerm(octx, f.list[k]));
          args.push_back(f.list[k].atom);
        }
        auto v = a.list[2].is_atom ? text::ParseDouble(a.list[2].atom) : std::optional<double>();
        if (!v || *v < 0.0) return ErrorAt(file, a.list[2], "function value must be a number >= 0");
        p.function_values[AtomKey(f.list[0].atom, args)] = *v;
        continue;
      }
      CURIO_ASSIGN_OR_RETURN(Literal lit, ParseAtom(octx, a, true));
      p.init.push_back({lit.predicate, lit.args});
    }
  }
  if (goal == nullptr) return ErrorAt(file, doc, "problem has no ':goal'");
  std::vector<Literal> lits;
  CURIO_RETURN_IF_ERROR(ParseConjunction(octx, *goal, lits));
  for (auto& l : lits) {
    if (l.predicate == "=") return ErrorAt(file, *goal, "'=' in a goal is not supported");
    (l.positive ? p.goal_positive : p.goal_negative).push_back({l.predicate, l.args});
  }
  return p;
}

// ---------------------------------------------------------------------------------------------
Status GroundOptions::Validate() const {
  if (max_actions < 1) return InvalidArgument("GroundOptions::max_actions = 0; must be >= 1");
  return Status::Ok();
}

Status PlannerOptions::Validate() const {
  if (max_expansions < 1)
    return InvalidArgument("PlannerOptions::max_expansions = 0; must be >= 1");
  return Status::Ok();
}

Result<GroundTask> Ground(const Domain& domain,
                          const Problem& problem,
                          const GroundOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  std::vector<TypedName> objects = domain.constants;
  for (const auto& o : problem.objects) objects.push_back(o);
  // Static predicates: never added or deleted by any action; checked against init while grounding.
  std::set<std::string> fluent;
  for (const auto& a : domain.actions) {
    for (const auto& l : a.add) fluent.insert(l.predicate);
    for (const auto& l : a.del) fluent.insert(l.predicate);
  }
  std::set<std::string> init_keys;
  for (const auto& atom : problem.init) init_keys.insert(atom.ToString());

  GroundTask task;
  auto intern = [&task](const std::string& pred, std::vector<std::string> args) {
    GroundAtom atom{pred, std::move(args)};
    std::string key = atom.ToString();
    auto it = task.index.find(key);
    if (it != task.index.end()) return it->second;
    const std::size_t id = task.facts.size();
    task.facts.push_back(std::move(atom));
    task.index.emplace(std::move(key), id);
    return id;
  };
  for (const auto& atom : problem.init) task.init.push_back(intern(atom.predicate, atom.args));

  for (const auto& schema : domain.actions) {
    std::vector<std::vector<const TypedName*>> domains;
    for (const auto& param : schema.parameters) {
      std::vector<const TypedName*> candidates;
      for (const auto& o : objects)
        if (domain.IsA(o.type, param.type)) candidates.push_back(&o);
      domains.push_back(std::move(candidates));
    }
    std::map<std::string, std::string> binding;
    auto resolve = [&binding](const std::string& term) {
      auto it = binding.find(term);
      return it == binding.end() ? term : it->second;
    };
    auto ground_args = [&resolve](const Literal& l) {
      std::vector<std::string> args;
      args.reserve(l.args.size());
      for (const auto& t : l.args) args.push_back(resolve(t));
      return args;
    };
    Status status;
    std::function<void(std::size_t)> recurse = [&](std::size_t k) {
      if (!status.ok()) return;
      if (k == schema.parameters.size()) {
        GroundAction ga;
        ga.name = schema.name;
        for (const auto& p : schema.parameters) ga.args.push_back(binding[p.name]);
        for (const auto& l : schema.precondition) {
          auto args = ground_args(l);
          if (l.predicate == "=") {
            if ((args[0] == args[1]) != l.positive) return;
            continue;
          }
          if (!fluent.contains(l.predicate)) {
            if (init_keys.contains(AtomKey(l.predicate, args)) != l.positive) return;
            continue;
          }
          (l.positive ? ga.pre_pos : ga.pre_neg).push_back(intern(l.predicate, std::move(args)));
        }
        for (const auto& l : schema.add) ga.add.push_back(intern(l.predicate, ground_args(l)));
        for (const auto& l : schema.del) ga.del.push_back(intern(l.predicate, ground_args(l)));
        ga.cost = schema.cost;
        if (!schema.cost_function.empty()) {
          std::vector<std::string> args;
          for (const auto& t : schema.cost_args) args.push_back(resolve(t));
          const std::string key = AtomKey(schema.cost_function, args);
          auto it = problem.function_values.find(key);
          if (it == problem.function_values.end()) {
            status = InvalidData("action " + ga.ToString() + " needs the cost " + key +
                                 ", which the problem's :init does not give");
            return;
          }
          ga.cost += it->second;
        }
        for (auto* v : {&ga.pre_pos, &ga.pre_neg, &ga.add, &ga.del}) {
          std::sort(v->begin(), v->end());
          v->erase(std::unique(v->begin(), v->end()), v->end());
        }
        if (task.actions.size() >= options.max_actions) {
          status = ResourceExhausted(fmt::format(
              "grounding exceeds GroundOptions::max_actions = {}", options.max_actions));
          return;
        }
        task.actions.push_back(std::move(ga));
        return;
      }
      for (const TypedName* o : domains[k]) {
        binding[schema.parameters[k].name] = o->name;
        recurse(k + 1);
      }
      binding.erase(schema.parameters[k].name);
    };
    recurse(0);
    CURIO_RETURN_IF_ERROR(status);
  }
  for (const auto& g : problem.goal_positive) task.goal_pos.push_back(intern(g.predicate, g.args));
  for (const auto& g : problem.goal_negative) task.goal_neg.push_back(intern(g.predicate, g.args));
  std::sort(task.init.begin(), task.init.end());
  task.init.erase(std::unique(task.init.begin(), task.init.end()), task.init.end());
  return task;
}

// ---------------------------------------------------------------------------------------------
namespace {

using Bits = std::vector<std::uint64_t>;

struct BitsHash {
  std::size_t operator()(const Bits& b) const {
    std::uint64_t h = 1469598103934665603ULL;
    for (std::uint64_t w : b) {
      h ^= w;
      h *= 1099511628211ULL;
    }
    return static_cast<std::size_t>(h);
  }
};

bool Test(const Bits& b, std::size_t i) { return ((b[i / 64] >> (i % 64)) & 1U) != 0; }
void Set(Bits& b, std::size_t i) { b[i / 64] |= (std::uint64_t{1} << (i % 64)); }
void Clear(Bits& b, std::size_t i) { b[i / 64] &= ~(std::uint64_t{1} << (i % 64)); }

bool Applicable(const GroundAction& a, const Bits& s) {
  for (std::size_t f : a.pre_pos)
    if (!Test(s, f)) return false;
  for (std::size_t f : a.pre_neg)
    if (Test(s, f)) return false;
  return true;
}

Bits Apply(const GroundAction& a, const Bits& s) {
  Bits t = s;
  for (std::size_t f : a.del) Clear(t, f);
  for (std::size_t f : a.add) Set(t, f);
  return t;
}

bool IsGoal(const GroundTask& task, const Bits& s) {
  for (std::size_t f : task.goal_pos)
    if (!Test(s, f)) return false;
  for (std::size_t f : task.goal_neg)
    if (Test(s, f)) return false;
  return true;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// h_max (Bonet & Geffner 2001): cost of the most expensive goal fact in the delete (and negative
// precondition) relaxation; admissible. Negative goals count 0.
double HMax(const GroundTask& task, const Bits& s, std::vector<double>& cost) {
  cost.assign(task.facts.size(), kInf);
  for (std::size_t f = 0; f < task.facts.size(); ++f)
    if (Test(s, f)) cost[f] = 0.0;
  bool changed = true;
  while (changed) {
    changed = false;
    for (const auto& a : task.actions) {
      double pre = 0.0;
      for (std::size_t f : a.pre_pos) pre = std::max(pre, cost[f]);
      if (pre == kInf) continue;
      const double c = pre + a.cost;
      for (std::size_t f : a.add) {
        if (c < cost[f]) {
          cost[f] = c;
          changed = true;
        }
      }
    }
  }
  double h = 0.0;
  for (std::size_t f : task.goal_pos) h = std::max(h, cost[f]);
  return h;
}

}  // namespace

std::string Plan::Summary() const {
  std::string s = fmt::format("plan of {} step(s), cost {:g} ({} expanded, {} generated)",
                              steps.size(),
                              cost,
                              expanded,
                              generated);
  for (const auto& a : steps) s += "\n  " + a.ToString();
  return s;
}

Result<Plan> FindPlan(const GroundTask& task, const PlannerOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  const std::size_t words = (task.facts.size() + 63) / 64;
  Bits start(std::max<std::size_t>(words, 1), 0);
  for (std::size_t f : task.init) Set(start, f);

  struct Node {
    Bits state;
    double g;
    std::size_t parent;  // index into nodes, or npos for the start
    std::size_t action;  // index into task.actions
  };
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<Node> nodes;
  std::unordered_map<Bits, std::size_t, BitsHash> best;  // state -> node index with lowest g
  // (f, h, insertion) ordered; lower h first among equal f finds goals sooner, insertion makes
  // the order deterministic.
  using Entry = std::tuple<double, double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  std::vector<double> scratch;
  auto heuristic = [&](const Bits& s) {
    return options.heuristic == Heuristic::kHMax ? HMax(task, s, scratch) : 0.0;
  };
  Plan plan;
  const double h0 = heuristic(start);
  if (h0 == kInf) return FailedPrecondition("no plan reaches the goal (relaxed goal unreachable)");
  nodes.push_back({start, 0.0, kNone, kNone});
  best.emplace(start, 0);
  open.emplace(h0, h0, 0);
  while (!open.empty()) {
    auto [f, h, idx] = open.top();
    open.pop();
    const Node node = nodes[idx];
    if (node.g > nodes[best[node.state]].g) continue;  // stale entry
    if (best[node.state] != idx) continue;
    if (IsGoal(task, node.state)) {
      plan.cost = node.g;
      for (std::size_t i = idx; nodes[i].parent != kNone; i = nodes[i].parent)
        plan.steps.push_back(task.actions[nodes[i].action]);
      std::reverse(plan.steps.begin(), plan.steps.end());
      return plan;
    }
    if (++plan.expanded > options.max_expansions)
      return ResourceExhausted(fmt::format("search exceeds PlannerOptions::max_expansions = {}",
                                           options.max_expansions));
    for (std::size_t ai = 0; ai < task.actions.size(); ++ai) {
      const GroundAction& a = task.actions[ai];
      if (!Applicable(a, node.state)) continue;
      Bits next = Apply(a, node.state);
      const double g = node.g + a.cost;
      auto it = best.find(next);
      if (it != best.end() && nodes[it->second].g <= g) continue;
      const double hn = heuristic(next);
      if (hn == kInf) continue;
      ++plan.generated;
      const std::size_t id = nodes.size();
      nodes.push_back({next, g, idx, ai});
      if (it != best.end()) {
        it->second = id;
      } else {
        best.emplace(std::move(next), id);
      }
      open.emplace(g + hn, hn, id);
    }
  }
  return FailedPrecondition("no plan reaches the goal");
}

Result<Plan> Solve(const Domain& domain, const Problem& problem, const PlannerOptions& options) {
  CURIO_ASSIGN_OR_RETURN(GroundTask task, Ground(domain, problem));
  return FindPlan(task, options);
}

Result<std::vector<std::size_t>> Simulate(const GroundTask& task,
                                          const std::vector<GroundAction>& steps) {
  const std::size_t words = (task.facts.size() + 63) / 64;
  Bits s(std::max<std::size_t>(words, 1), 0);
  for (std::size_t f : task.init) Set(s, f);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const GroundAction& a = steps[i];
    for (std::size_t f : a.pre_pos) {
      if (f >= task.facts.size())
        return InvalidArgument(fmt::format("step {} {} is not of this task", i + 1, a.ToString()));
      if (!Test(s, f))
        return InvalidArgument(fmt::format("step {} {} is not applicable: {} is false",
                                           i + 1,
                                           a.ToString(),
                                           task.facts[f].ToString()));
    }
    for (std::size_t f : a.pre_neg) {
      if (f >= task.facts.size())
        return InvalidArgument(fmt::format("step {} {} is not of this task", i + 1, a.ToString()));
      if (Test(s, f))
        return InvalidArgument(fmt::format("step {} {} is not applicable: {} is true",
                                           i + 1,
                                           a.ToString(),
                                           task.facts[f].ToString()));
    }
    for (std::size_t f : a.add)
      if (f >= task.facts.size())
        return InvalidArgument(fmt::format("step {} {} is not of this task", i + 1, a.ToString()));
    s = Apply(a, s);
  }
  std::vector<std::size_t> out;
  for (std::size_t f = 0; f < task.facts.size(); ++f)
    if (Test(s, f)) out.push_back(f);
  return out;
}

}  // namespace curio::agent
