// SPDX-License-Identifier: MIT
#include "curio/abduction/logic.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace curio::abduction {

bool Term::IsGround() const {
  if (kind == Kind::kVariable) return false;
  for (const Term& a : args)
    if (!a.IsGround()) return false;
  return true;
}

bool operator<(const Term& a, const Term& b) {
  if (a.kind != b.kind) return a.kind < b.kind;
  if (a.name != b.name) return a.name < b.name;
  return std::lexicographical_compare(a.args.begin(), a.args.end(), b.args.begin(), b.args.end());
}

bool operator<(const Literal& a, const Literal& b) {
  if (a.predicate != b.predicate) return a.predicate < b.predicate;
  return std::lexicographical_compare(a.args.begin(), a.args.end(), b.args.begin(), b.args.end());
}

std::string Term::ToString() const {
  if (kind != Kind::kCompound) return name;
  std::string s = name + "(";
  for (std::size_t i = 0; i < args.size(); ++i) s += (i ? ", " : "") + args[i].ToString();
  return s + ")";
}

bool Literal::IsGround() const {
  for (const Term& a : args)
    if (!a.IsGround()) return false;
  return true;
}

std::string Literal::ToString() const {
  if (IsBuiltin() && args.size() == 2)
    return args[0].ToString() + " " + predicate + " " + args[1].ToString();
  std::string s = predicate;
  if (args.empty()) return s;
  s += "(";
  for (std::size_t i = 0; i < args.size(); ++i) s += (i ? ", " : "") + args[i].ToString();
  return s + ")";
}

std::string_view ModeName(Mode mode) {
  switch (mode) {
    case Mode::kAssume: return "assume";
    case Mode::kProve: return "prove";
    case Mode::kAssert: return "assert";
  }
  return "?";
}

namespace {

struct ArityUse {
  int arity;
  Location where;
  std::string what;
};

// Records the first use of each predicate and reports a second use with another arity.
class ArityChecker {
 public:
  Status Use(const Literal& lit, const Location& where, const std::string& what) {
    if (lit.IsBuiltin()) {
      if (lit.arity() != 2)
        return InvalidData(fmt::format("{}: built-in \"{}\" takes 2 arguments, got {}", what,
                                       lit.predicate, lit.arity()),
                           where);
      return Status::Ok();
    }
    auto [it, inserted] = first_.emplace(lit.predicate, ArityUse{lit.arity(), where, what});
    if (!inserted && it->second.arity != lit.arity()) {
      const ArityUse& u = it->second;
      return InvalidData(
          fmt::format("{}: arity clash: predicate \"{}\" used with {} argument(s) here and {} in "
                      "{}{}",
                      what, lit.predicate, lit.arity(), u.arity, u.what,
                      u.where.empty() ? "" : " at " + u.where.ToString()),
          where);
    }
    return Status::Ok();
  }

 private:
  std::map<std::string, ArityUse> first_;
};

bool FiniteNonNegative(double x) { return std::isfinite(x) && x >= 0.0; }

}  // namespace

Status KnowledgeBase::Validate() const {
  ArityChecker arity;
  for (const Rule& r : rules) {
    const std::string what = fmt::format("rule \"{}\"", r.name);
    if (r.head.empty()) return InvalidData(what + ": empty head", r.where);
    if (r.body.empty()) return InvalidData(what + ": empty body", r.where);
    bool has_non_builtin_head = false;
    for (const Literal& h : r.head) {
      if (h.IsInequality())
        return InvalidData(what + ": \"!=\" is not allowed in a head (use it in the body)",
                           r.where);
      if (!h.IsBuiltin()) has_non_builtin_head = true;
      CURIO_RETURN_IF_ERROR(arity.Use(h, r.where, what));
    }
    if (!has_non_builtin_head) return InvalidData(what + ": head has no literal to explain", r.where);
    for (const Antecedent& a : r.body) {
      CURIO_RETURN_IF_ERROR(arity.Use(a.literal, r.where, what));
      if (a.weight && !FiniteNonNegative(*a.weight))
        return InvalidData(fmt::format("{}: antecedent {}: weight {} must be finite and >= 0",
                                       what, a.literal.ToString(), *a.weight),
                           r.where);
      if (a.fixed_cost && !FiniteNonNegative(*a.fixed_cost))
        return InvalidData(fmt::format("{}: antecedent {}: cost {} must be finite and >= 0", what,
                                       a.literal.ToString(), *a.fixed_cost),
                           r.where);
      if (a.literal.IsBuiltin() && a.mode != Mode::kAssume)
        return InvalidData(fmt::format("{}: built-in {} cannot be marked prove or assert", what,
                                       a.literal.ToString()),
                           r.where);
    }
  }
  for (const Literal& f : facts) {
    if (f.IsBuiltin()) return InvalidData("fact " + f.ToString() + ": built-ins cannot be facts");
    if (!f.IsGround()) return InvalidData("fact " + f.ToString() + ": facts must be ground");
    CURIO_RETURN_IF_ERROR(arity.Use(f, {}, "fact " + f.ToString()));
  }
  for (const Exclusion& x : exclusions) {
    const std::string what = fmt::format("xor {} {}", x.a.ToString(), x.b.ToString());
    for (const Literal* l : {&x.a, &x.b}) {
      if (l->IsBuiltin()) return InvalidData(what + ": built-ins cannot be excluded", x.where);
      CURIO_RETURN_IF_ERROR(arity.Use(*l, x.where, what));
    }
  }
  return Status::Ok();
}

}  // namespace curio::abduction
