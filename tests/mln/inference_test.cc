// SPDX-License-Identifier: MIT
// Inference against truth: exact enumeration vs the reference marginals and vs an independent
// brute force on random networks; MC-SAT and Gibbs vs exact.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "curio/core/rng.h"
#include "curio/mln/engine.h"

namespace curio::mln {
namespace {

const std::string kFixtures = std::string(CURIO_FIXTURES_DIR) + "/mln";

#define SKIP_WITHOUT_FIXTURES()                   \
  if (!std::filesystem::exists(kFixtures + "/own")) \
  GTEST_SKIP() << "fixtures absent: " << kFixtures

std::map<std::string, double> ToMap(const std::vector<AtomProbability>& v) {
  std::map<std::string, double> m;
  for (const auto& a : v) m[a.atom] = a.probability;
  return m;
}

Engine Binding(const std::vector<std::string>& dynamic = {}) {
  EngineOptions eo;
  eo.query_predicates = {"RefersTo"};
  eo.dynamic_predicates = dynamic;
  auto e = Engine::FromFiles(kFixtures + "/own/binding.mln", kFixtures + "/own/binding.db", eo);
  CURIO_CHECK(e.ok()) << e.status();
  return std::move(e).value();
}

TEST(MlnBinding, ExactMatchesReference) {
  SKIP_WITHOUT_FIXTURES();
  Engine e = Binding();
  InferenceOptions o;
  o.method = Method::kExact;
  auto m = e.Query(o);
  ASSERT_TRUE(m.ok()) << m.status();
  auto p = ToMap(*m);
  // Analytic: O1 gets unit weight 3.0, O2 1.5 - 1.0, O3 1.5 - 1.0 (one block): e^3/(e^3+2e^0.5).
  const double z = std::exp(3.0) + 2.0 * std::exp(0.5);
  EXPECT_NEAR(p["RefersTo(O1)"], std::exp(3.0) / z, 1e-12);
  EXPECT_NEAR(p["RefersTo(O2)"], std::exp(0.5) / z, 1e-12);
  EXPECT_NEAR(p["RefersTo(O1)"], 0.859, 5e-4);
  EXPECT_NEAR(p["RefersTo(O3)"], 0.071, 5e-4);
  EXPECT_EQ(e.last_summary().exact_components, 1);
}

TEST(MlnBinding, McSatAndGibbsWithin001OfExact) {
  SKIP_WITHOUT_FIXTURES();
  const double z = std::exp(3.0) + 2.0 * std::exp(0.5);
  const double p1 = std::exp(3.0) / z, p2 = std::exp(0.5) / z;  // 0.859, 0.071, 0.071
  for (Method method : {Method::kMcSat, Method::kGibbs}) {
    Engine e = Binding();
    InferenceOptions o;
    o.method = method;
    o.samples = 10000;
    o.seed = 7;
    o.rao_blackwell = false;  // plain indicator counts: the harder check
    auto m = e.Query(o);
    ASSERT_TRUE(m.ok()) << m.status();
    auto p = ToMap(*m);
    RecordProperty(method == Method::kMcSat ? "mcsat" : "gibbs",
                   fmt::format("{:.4f} {:.4f} {:.4f} ess {:.0f}", p["RefersTo(O1)"], p["RefersTo(O2)"], p["RefersTo(O3)"],
                               e.last_summary().min_ess));
    EXPECT_NEAR(p["RefersTo(O1)"], p1, 0.01) << static_cast<int>(method);
    EXPECT_NEAR(p["RefersTo(O2)"], p2, 0.01) << static_cast<int>(method);
    EXPECT_NEAR(p["RefersTo(O3)"], p2, 0.01) << static_cast<int>(method);
    // The block draw makes successive samples nearly independent.
    EXPECT_GT(e.last_summary().min_ess, 5000.0) << static_cast<int>(method);
    // Rao-Blackwellised estimate: the block's conditional is the exact marginal here.
    o.rao_blackwell = true;
    o.samples = 1000;
    auto rb = e.Query(o);
    ASSERT_TRUE(rb.ok());
    auto q = ToMap(*rb);
    EXPECT_NEAR(q["RefersTo(O1)"], p1, 1e-9);
  }
}

// Pure MC-SAT (no interleaved Gibbs sweep) is unbiased too, but autocorrelated: with RefersTo(O1)
// at unit weight 3 the chain leaves O1 only when that clause is not selected (e^-3 per step), so
// 10,000 steps give an ESS of about 600 (standard error 0.014). Its long-run average is exact.
TEST(MlnBinding, PureMcSatIsUnbiased) {
  SKIP_WITHOUT_FIXTURES();
  Engine e = Binding();
  InferenceOptions o;
  o.method = Method::kMcSat;
  o.gibbs_sweeps = 0;
  o.rao_blackwell = false;
  o.samples = 10000;
  o.seed = 7;
  ASSERT_TRUE(e.Query(o).ok());
  EXPECT_LT(e.last_summary().min_ess, 2000.0);
  RecordProperty("ess_10000", fmt::format("{:.0f}", e.last_summary().min_ess));
  o.samples = 200000;
  auto m = e.Query(o);
  ASSERT_TRUE(m.ok()) << m.status();
  auto p = ToMap(*m);
  RecordProperty("p_200000", fmt::format("{:.4f} {:.4f} {:.4f}", p["RefersTo(O1)"], p["RefersTo(O2)"], p["RefersTo(O3)"]));
  const double z = std::exp(3.0) + 2.0 * std::exp(0.5);
  EXPECT_NEAR(p["RefersTo(O1)"], std::exp(3.0) / z, 0.01);
  EXPECT_NEAR(p["RefersTo(O2)"], std::exp(0.5) / z, 0.01);
  EXPECT_NEAR(p["RefersTo(O3)"], std::exp(0.5) / z, 0.01);
}

// binding_hard.mln writes the exactly-one constraint as EXIST o RefersTo(o) plus pairwise
// exclusions; inference recognises the set as a block, so the samplers swap and draw it as one
// variable (plain counts, one chain, 10,000 samples, as for the block version).
TEST(MlnBinding, HardVersionMatchesBlockVersion) {
  SKIP_WITHOUT_FIXTURES();
  EngineOptions eo;
  eo.query_predicates = {"RefersTo"};
  auto e = Engine::FromFiles(kFixtures + "/own/binding_hard.mln", kFixtures + "/own/binding.db", eo);
  ASSERT_TRUE(e.ok()) << e.status();
  const double z = std::exp(3.0) + 2.0 * std::exp(0.5);
  for (Method method : {Method::kExact, Method::kMcSat, Method::kGibbs}) {
    InferenceOptions o;
    o.method = method;
    o.samples = 10000;
    o.seed = 7;
    o.rao_blackwell = false;
    auto m = e->Query(o);
    ASSERT_TRUE(m.ok()) << m.status();
    auto p = ToMap(*m);
    const double tol = method == Method::kExact ? 1e-12 : 0.01;
    RecordProperty(method == Method::kExact ? "exact" : method == Method::kMcSat ? "mcsat" : "gibbs",
                   fmt::format("{:.4f} {:.4f} {:.4f} ess {:.0f}", p["RefersTo(O1)"], p["RefersTo(O2)"], p["RefersTo(O3)"],
                               e->last_summary().min_ess));
    EXPECT_NEAR(p["RefersTo(O1)"], std::exp(3.0) / z, tol) << static_cast<int>(method);
    EXPECT_NEAR(p["RefersTo(O2)"], std::exp(0.5) / z, tol) << static_cast<int>(method);
    EXPECT_NEAR(p["RefersTo(O3)"], std::exp(0.5) / z, tol) << static_cast<int>(method);
    if (method != Method::kExact) {
      EXPECT_GT(e->last_summary().min_ess, 5000.0) << static_cast<int>(method);
    }
  }
}

TEST(MlnBinding, IncrementalEvidenceWithoutRegrounding) {
  SKIP_WITHOUT_FIXTURES();
  Engine e = Binding({"HasProp", "Mentioned"});
  InferenceOptions o;
  ASSERT_TRUE(e.Query(o).ok());
  EXPECT_EQ(e.groundings(), 1);
  // O2 loses "Red": now O1 (3.0), O2 (-2.0 + 0 ... ) recomputed by a fresh engine as truth.
  ASSERT_TRUE(e.SetEvidence("HasProp(O2,Red)", false).ok());
  ASSERT_TRUE(e.SetEvidence("HasProp(O3,Red)", true).ok());
  auto inc = e.Query(o);
  ASSERT_TRUE(inc.ok()) << inc.status();
  EXPECT_EQ(e.groundings(), 1);
  Mln mln;
  ASSERT_TRUE(mln.ParseFile(kFixtures + "/own/binding.mln").ok());
  Database db;
  ASSERT_TRUE(db.Parse(mln, "Mentioned(Red)\nMentioned(Compact)\nHasProp(O1,Red)\nHasProp(O1,Compact)\n"
                            "HasProp(O2,Elongated)\nHasProp(O3,Compact)\nHasProp(O3,Red)\n", "fresh.db").ok());
  EngineOptions eo;
  eo.query_predicates = {"RefersTo"};
  auto fresh = Engine::FromModel(std::move(mln), std::move(db), eo);
  ASSERT_TRUE(fresh.ok());
  auto ref = fresh->Query(o);
  ASSERT_TRUE(ref.ok());
  auto a = ToMap(*inc), b = ToMap(*ref);
  for (const auto& [atom, p] : b) EXPECT_NEAR(a[atom], p, 1e-12) << atom;
  // Soft prior and clearing evidence, still without regrounding.
  ASSERT_TRUE(e.SetPrior("HasProp(O2,Compact)", 0.9).ok());
  ASSERT_TRUE(e.ClearEvidence("Mentioned(Compact)").ok());
  auto after = e.Query(o);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(e.groundings(), 1);
  // A new object forces one regrounding.
  ASSERT_TRUE(e.AddConstant("obj", "O4").ok());
  auto four = e.Query(o);
  ASSERT_TRUE(four.ok()) << four.status();
  EXPECT_EQ(e.groundings(), 2);
  EXPECT_EQ(four->size(), 4u);
}

std::map<std::string, double> ReadReference(const std::string& path) {
  std::map<std::string, double> m;
  std::ifstream in(path);
  std::string atom;
  double p = 0;
  while (in >> atom >> p) m[atom] = p;
  return m;
}

TEST(MlnSmokers, ExactAndMcSatAgainstReference) {
  SKIP_WITHOUT_FIXTURES();
  EngineOptions eo;
  eo.query_predicates = {"Smokes", "Cancer", "Friends"};
  auto e = Engine::FromFiles(kFixtures + "/alchemy2/examples/model.mln",
                             kFixtures + "/alchemy2/examples/evidence.db", eo);
  ASSERT_TRUE(e.ok()) << e.status();
  const auto ref = ReadReference(kFixtures + "/own/alchemy2-example.exact-marginals.txt");
  ASSERT_EQ(ref.size(), 12u);
  InferenceOptions o;
  o.method = Method::kExact;
  auto ex = e->Query(o);
  ASSERT_TRUE(ex.ok()) << ex.status();
  auto pe = ToMap(*ex);
  for (const auto& [atom, p] : ref) EXPECT_NEAR(pe[atom], p, 1e-6) << atom;
  o.method = Method::kMcSat;
  o.samples = 10000;
  o.seed = 1;
  auto mc = e->Query(o);
  ASSERT_TRUE(mc.ok()) << mc.status();
  auto pm = ToMap(*mc);
  double max_err = 0.0;
  for (const auto& [atom, p] : ref) max_err = std::max(max_err, std::fabs(pm[atom] - p));
  EXPECT_LE(max_err, 0.01);
  RecordProperty("mcsat_max_error", std::to_string(max_err));
}

// ---- random networks vs an independent brute force -------------------------------------
struct RandLit {
  int pred;  // 0: P(t), 1: Q(t,t), 2: R(t)
  int args[2];  // >= 0 constant index, -1 = x, -2 = y
  bool neg;
  bool equality = false;
};
struct RandFormula {
  std::vector<RandLit> lits;
  bool conj = false;
  bool hard = false;
  double w = 0;
};

TEST(MlnExact, MatchesBruteForceOnRandomNetworks) {
  const char* kConst[] = {"A", "B", "C"};
  const char* kPred[] = {"P", "Q", "R"};
  const int arity[] = {1, 2, 1};
  Rng rng(2024);
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int nconst = 2 + static_cast<int>(rng.UniformInt(std::uint64_t{2}));  // 2..3
    // atoms: P(c), Q(c,d), R(c)
    auto atom_index = [&](int p, int a, int b) {
      if (p == 0) return a;
      if (p == 1) return nconst + a * nconst + b;
      return nconst + nconst * nconst + a;
    };
    const int natoms = 2 * nconst + nconst * nconst;
    std::vector<RandFormula> fs;
    const int nf = 2 + static_cast<int>(rng.UniformInt(std::uint64_t{4}));
    std::ostringstream mln;
    mln << "t = {";
    for (int c = 0; c < nconst; ++c) mln << (c ? "," : "") << kConst[c];
    mln << "}\nP(t)\nQ(t,t)\nR(t)\n";
    for (int f = 0; f < nf; ++f) {
      RandFormula rf;
      rf.conj = rng.Bernoulli(0.25);
      rf.hard = !rf.conj && rng.Bernoulli(0.15);
      rf.w = std::round(rng.Uniform(-2.5, 2.5) * 100.0) / 100.0;
      const int k = 1 + static_cast<int>(rng.UniformInt(std::uint64_t{3}));
      std::string text;
      for (int l = 0; l < k; ++l) {
        RandLit lit;
        lit.neg = rng.Bernoulli(0.5);
        if (!rf.conj && l > 0 && rng.Bernoulli(0.1)) {
          lit.equality = true;
          lit.pred = -1;
          lit.args[0] = -1;
          lit.args[1] = rng.Bernoulli(0.5) ? -2 : 0;
        } else {
          lit.pred = static_cast<int>(rng.UniformInt(std::uint64_t{3}));
          for (int a = 0; a < 2; ++a) {
            const double u = rng.Uniform();
            lit.args[a] = u < 0.4 ? -1 : u < 0.8 ? -2 : static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(nconst)));
          }
        }
        auto term = [&](int a) { return a == -1 ? std::string("x") : a == -2 ? std::string("y") : std::string(kConst[a]); };
        std::string s;
        if (lit.equality) {
          s = std::string(lit.neg ? "!" : "") + "(" + term(lit.args[0]) + " = " + term(lit.args[1]) + ")";
        } else {
          s = std::string(lit.neg ? "!" : "") + kPred[lit.pred] + "(" + term(lit.args[0]);
          if (arity[lit.pred] == 2) s += "," + term(lit.args[1]);
          s += ")";
        }
        text += (l ? (rf.conj ? " ^ " : " v ") : "") + s;
        rf.lits.push_back(lit);
      }
      // a formula whose variables appear only in equalities would be untyped: ensure x occurs
      bool has_x_in_pred = false, has_y_in_pred = false, uses_y = false;
      for (const RandLit& l : rf.lits) {
        for (int a = 0; a < (l.equality ? 2 : arity[std::max(l.pred, 0)]); ++a) {
          if (!l.equality && l.args[a] == -1) has_x_in_pred = true;
          if (!l.equality && l.args[a] == -2) has_y_in_pred = true;
          if (l.args[a] == -2) uses_y = true;
        }
        if (l.equality) has_x_in_pred = has_x_in_pred || false;
      }
      bool eq_x = false;
      for (const RandLit& l : rf.lits) eq_x = eq_x || l.equality;
      if ((eq_x && !has_x_in_pred) || (uses_y && !has_y_in_pred)) continue;
      if (rf.hard) mln << text << ".\n";
      else mln << rf.w << " " << text << "\n";
      fs.push_back(rf);
    }
    // evidence on a few atoms
    std::ostringstream db;
    std::vector<int> ev(static_cast<std::size_t>(natoms), -1);
    for (int p = 0; p < 3; ++p)
      for (int a = 0; a < nconst; ++a)
        for (int b = 0; b < (arity[p] == 2 ? nconst : 1); ++b) {
          if (!rng.Bernoulli(0.2)) continue;
          const bool v = rng.Bernoulli(0.5);
          ev[static_cast<std::size_t>(atom_index(p, a, b))] = v ? 1 : 0;
          db << (v ? "" : "!") << kPred[p] << "(" << kConst[a];
          if (arity[p] == 2) db << "," << kConst[b];
          db << ")\n";
        }
    // brute force
    std::vector<long double> marg(static_cast<std::size_t>(natoms), 0.0L);
    long double z = 0.0L;
    std::vector<int> x(static_cast<std::size_t>(natoms));
    for (std::uint64_t world = 0; world < (1ULL << natoms); ++world) {
      bool consistent = true;
      for (int a = 0; a < natoms; ++a) {
        x[static_cast<std::size_t>(a)] = static_cast<int>((world >> a) & 1ULL);
        if (ev[static_cast<std::size_t>(a)] >= 0 && ev[static_cast<std::size_t>(a)] != x[static_cast<std::size_t>(a)]) consistent = false;
      }
      if (!consistent) continue;
      long double logw = 0.0L;
      bool ok = true;
      for (const RandFormula& f : fs) {
        // clause (or each conjunct as its own clause) grounded over the variables it uses
        std::vector<std::vector<RandLit>> clauses;
        if (f.conj) for (const RandLit& l : f.lits) clauses.push_back({l});
        else clauses.push_back(f.lits);
        const double w = f.conj ? f.w / static_cast<double>(f.lits.size()) : f.w;
        for (const auto& cl : clauses) {
          bool ux = false, uy = false;
          for (const RandLit& l : cl)
            for (int a = 0; a < (l.equality ? 2 : arity[l.pred]); ++a) {
              ux = ux || l.args[a] == -1;
              uy = uy || l.args[a] == -2;
            }
          for (int vx = 0; vx < (ux ? nconst : 1); ++vx)
            for (int vy = 0; vy < (uy ? nconst : 1); ++vy) {
              bool sat = false;
              for (const RandLit& l : cl) {
                auto val = [&](int a) { return a == -1 ? vx : a == -2 ? vy : a; };
                bool truth;
                if (l.equality) truth = val(l.args[0]) == val(l.args[1]);
                else truth = x[static_cast<std::size_t>(atom_index(l.pred, val(l.args[0]), arity[l.pred] == 2 ? val(l.args[1]) : 0))] == 1;
                if (truth != l.neg) sat = true;
              }
              if (f.hard && !sat) ok = false;
              if (!f.hard && sat) logw += w;
            }
        }
      }
      if (!ok) continue;
      const long double pw = std::exp(logw);
      z += pw;
      for (int a = 0; a < natoms; ++a) if (x[static_cast<std::size_t>(a)]) marg[static_cast<std::size_t>(a)] += pw;
    }
    EngineOptions eo;
    eo.query_predicates = {"P", "Q", "R"};
    auto e = Engine::FromText(mln.str(), db.str(), eo);
    ASSERT_TRUE(e.ok()) << e.status() << "\n" << mln.str();
    InferenceOptions o;
    o.method = Method::kExact;
    auto m = e->Query(o);
    if (z == 0.0L) {
      EXPECT_FALSE(m.ok()) << mln.str() << db.str();
      if (!m.ok()) {
        EXPECT_EQ(m.status().code(), StatusCode::kFailedPrecondition);
      }
      continue;
    }
    ASSERT_TRUE(m.ok()) << m.status() << "\n" << mln.str() << db.str();
    auto got = ToMap(*m);
    for (int p = 0; p < 3; ++p)
      for (int a = 0; a < nconst; ++a)
        for (int b = 0; b < (arity[p] == 2 ? nconst : 1); ++b) {
          std::string name = std::string(kPred[p]) + "(" + kConst[a] + (arity[p] == 2 ? std::string(",") + kConst[b] : "") + ")";
          const double truth = static_cast<double>(marg[static_cast<std::size_t>(atom_index(p, a, b))] / z);
          ASSERT_NEAR(got[name], truth, 1e-9) << name << "\n" << mln.str() << db.str();
          ++compared;
        }
  }
  EXPECT_GT(compared, 500);
}

}  // namespace
}  // namespace curio::mln
