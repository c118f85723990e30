// SPDX-License-Identifier: MIT
// Reader tests: language features, the corpus of broken files with their exact messages, and
// every .mln/.db of the shared fixtures (parsed, or refused with the expected message).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include <fmt/format.h>

#include "curio/mln/grounding.h"
#include "curio/mln/model.h"

namespace curio::mln {
namespace {

namespace fs = std::filesystem;

TEST(MlnParser, ParsesDeclarationsAndFormulas) {
  Mln m;
  ASSERT_TRUE(m.Parse("obj = {A, B}\nP(obj)\nQ(obj, obj!)\n1.5 P(x) => Q(x,y)\nP(A).\n", "t.mln").ok());
  ASSERT_EQ(m.predicates().size(), 2u);
  EXPECT_EQ(m.predicates()[1].block_arg, 1);
  ASSERT_EQ(m.formulas().size(), 2u);
  EXPECT_DOUBLE_EQ(m.formulas()[0].weight, 1.5);
  EXPECT_TRUE(m.formulas()[1].hard);
  EXPECT_EQ(m.formulas()[0].text, "P(x) => Q(x,y)");
}

TEST(MlnParser, OperatorsQuantifiersEqualityAndDialects) {
  Mln m;
  const char* text =
      "t = {1,...,3}\n"
      "*E(t)\n"                                   // Tuffy closed-world mark
      "P(t)\nQ(t, t)\n"
      "-0.5 !P(x) v Q(x, y) ^ P(y) => (P(x) <=> !Q(y, x))\n"
      "EXIST y Q(x, y) ^ !(x = y).\n"
      "FORALL x,y Q(x,y) => x != y.\n"
      "log(0.25/0.75) P(?a) ^ E(?a)\n"            // pracmln weight and variables
      "2 P(+x)\n"
      "/* a\n block comment */ 1e-2 E(x) => P(x) // trailing\n";
  ASSERT_TRUE(m.Parse(text, "ops.mln").ok()) << m.Parse(text, "ops.mln");
  ASSERT_EQ(m.formulas().size(), 6u);
  EXPECT_TRUE(m.predicates()[0].closed_world);
  EXPECT_EQ(m.types()[0].constants.size(), 3u);
  EXPECT_EQ(m.formulas()[0].text, "!P(x) v Q(x,y) ^ P(y) => (P(x) <=> !Q(y,x))");
  EXPECT_EQ(m.formulas()[1].text, "EXIST y Q(x,y) ^ !x = y");
  EXPECT_TRUE(m.formulas()[2].hard);
  EXPECT_NEAR(m.formulas()[3].weight, std::log(1.0 / 3.0), 1e-12);
  EXPECT_EQ(m.formulas()[3].var_names[0], "?a");
  EXPECT_TRUE(m.formulas()[4].nodes[0].terms[0].per_constant);
  EXPECT_DOUBLE_EQ(m.formulas()[5].weight, 0.01);
}

TEST(MlnParser, IntegerRangesKeepOrderAndStopAtTheConstantLimit) {
  Mln m;
  ASSERT_TRUE(m.Parse("t = {A, 2,...,4, B, 7,...,7}\nP(t)\n", "r.mln").ok());
  std::vector<std::string> names;
  for (int c : m.types()[0].constants) names.push_back(m.constant_names()[static_cast<std::size_t>(c)]);
  EXPECT_EQ(names, (std::vector<std::string>{"A", "2", "3", "4", "B", "7"}));

  // A 30-byte declaration of 1.7 million constants (found by the mln fuzzer as a 10 s input under
  // ASan) is refused at the '...' before any constant is made.
  ParseOptions o;
  o.max_declared_constants = 1'000'000;
  Mln big;
  const Status s = big.Parse("p={0,...,910000}\nq={0,...,820000}\n", "big.mln", o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(s.ToString(),
            "big.mln:2:6: type 'q' would bring the model to 1730002 constants, more than the limit of "
            "1000000 (ParseOptions::max_declared_constants)");
  EXPECT_EQ(big.constant_names().size(), 910001u);
  o.max_declared_constants = 0;
  EXPECT_EQ(Mln().Parse("p={1}\n", "z.mln", o).code(), StatusCode::kInvalidArgument);
}

TEST(MlnParser, DeepNestingIsALocatedErrorNotAStackOverflow) {
  // The mln fuzzer's input: hundreds of '(' overflowed the stack (ASan stack-overflow).
  Mln deep;
  const Status s = deep.Parse("P(t)\n" + std::string(100'000, '('), "deep.mln");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(s.ToString(), "deep.mln:2:257: formula nested deeper than 256 levels");
  Mln nots;
  EXPECT_EQ(nots.Parse("P(t)\n" + std::string(100'000, '!') + "P(x)\n", "nots.mln").code(),
            StatusCode::kResourceExhausted);
  // 255 levels of parentheses and a negation parse.
  Mln ok;
  const std::string f = std::string(254, '(') + "!P(x)" + std::string(254, ')') + "\n";
  EXPECT_TRUE(ok.Parse("P(t)\n1 " + f, "ok.mln").ok()) << ok.Parse("P(t)\n1 " + f, "ok2.mln");
}

TEST(MlnParser, IncludeAndNegatedEvidence) {
  const fs::path dir = fs::path(CURIO_TEST_OUTPUT_DIR) / "include";
  fs::create_directories(dir);
  std::ofstream(dir / "decl.mln") << "obj = {A, B}\nP(obj)\n";
  std::ofstream(dir / "main.mln") << "#include \"decl.mln\"\n1 P(x)\n";
  Mln m;
  ASSERT_TRUE(m.ParseFile((dir / "main.mln").string()).ok());
  Database db;
  ASSERT_TRUE(db.Parse(m, "!P(A)\nP(B)\n", "e.db").ok());
  ASSERT_EQ(db.atoms.size(), 2u);
  EXPECT_FALSE(db.atoms[0].value);
  EXPECT_TRUE(db.atoms[1].value);
}

// Every file of tests/data/mln/broken is rejected with exactly the message in expected.tsv
// (file names relative to that folder).
TEST(MlnParser, BrokenCorpusExactMessages) {
  const std::string dir = std::string(CURIO_TEST_DATA_DIR) + "/mln/broken";
  std::ifstream in(dir + "/expected.tsv");
  ASSERT_TRUE(in) << dir;
  std::map<std::string, std::string> expected;
  std::string line;
  while (std::getline(in, line)) {
    const auto tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << line;
    expected[line.substr(0, tab)] = line.substr(tab + 1);
  }
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name == "expected.tsv" || name == "model_for_db.mln") continue;
    ++files;
    ASSERT_TRUE(expected.count(name)) << "no expected message for " << name;
    Status s;
    Mln m;
    if (e.path().extension() == ".mln") {
      s = m.ParseFile(e.path().string());
    } else {
      ASSERT_TRUE(m.ParseFile(dir + "/model_for_db.mln").ok());
      Database db;
      s = db.ParseFile(m, e.path().string());
    }
    ASSERT_FALSE(s.ok()) << name;
    std::string msg = s.ToString();
    for (std::size_t p; (p = msg.find(dir + "/")) != std::string::npos;) msg.replace(p, dir.size() + 1, "");
    EXPECT_EQ(msg, expected[name]) << name;
  }
  EXPECT_EQ(files, static_cast<int>(expected.size()));
}

TEST(MlnGrounding, EvidenceErrorsAndLimits) {
  Mln m;
  ASSERT_TRUE(m.Parse("obj = {A, B, C}\nP(obj)\nQ(obj)\nP(x) => Q(x).\n1 P(x) ^ P(y) => Q(x)\n", "g.mln").ok());
  Database contradictory;
  ASSERT_TRUE(contradictory.Parse(m, "P(A)\n!P(A)\n", "c.db").ok());
  GroundingOptions o;
  auto r = Ground(m, contradictory, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().ToString(), "c.db:2:1: contradictory evidence for P(A)");
  Database violated;
  ASSERT_TRUE(violated.Parse(m, "P(B)\n!Q(B)\n", "v.db").ok());
  r = Ground(m, violated, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().ToString(), "g.mln:4:1: hard formula 'P(x) => Q(x)' is violated by the evidence for x=B");
  o.max_ground_clauses = 2;
  o.query_predicates = {m.FindPredicate("Q")};
  r = Ground(m, Database{}, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(r.status().ToString(), "g.mln:4:1: grounding would exceed 2 clauses (GroundingOptions::max_ground_clauses, "
            "--max-ground-clauses) at formula 'P(x) => Q(x)'");
}

TEST(MlnGrounding, PrunesMergesAndJoins) {
  Mln m;
  ASSERT_TRUE(m.Parse("F(p, p)\nS(p)\n1 F(x,y) ^ S(x) => S(y)\n1 F(y,x) ^ S(x) => S(y)\n", "s.mln").ok());
  Database db;
  ASSERT_TRUE(db.Parse(m, "F(A,B)\nF(B,A)\nF(C,C)\nS(C)\n", "s.db").ok());
  GroundingOptions o;
  o.query_predicates = {m.FindPredicate("S")};
  auto net = Ground(m, db, o);
  ASSERT_TRUE(net.ok()) << net.status();
  // F closed world: only the 3 true F tuples are joined; the C,C grounding is satisfied by S(C)
  // evidence... only (A,B) and (B,A): clauses !S(A) v S(B) and !S(B) v S(A), each produced by
  // both formulas and merged with weight 2.
  EXPECT_EQ(net->num_clauses(), 2);
  EXPECT_DOUBLE_EQ(net->weight[0], 2.0);
  EXPECT_EQ(net->stats.clauses_merged, 2u);
  EXPECT_EQ(net->num_atoms(), 3);  // S(A), S(B), S(C) (query atoms)
}

// Which fixture files are refused, and why (docs/mln.md keeps the same table).
const std::map<std::string, std::string> kRefused = {
    {"alchemy2/exdata/univ.mln", "univ.mln:27:8: unknown predicate 'publication'"},
    {"lomrf-data/Examples/Inference/yale_shooting/theory.mln", "LoMRF function terms ('t++') are not supported"},
    {"pracmln/hmm/mlns/hmm.mln", "hmm.mln:8:25: unknown constant 'ART' of type 'time'"},
    {"pracmln/taxonomies/mlns/senses_and_roles.mln", "pracmln directive '#fuzzy' is not supported"},
    {"pracmln/taxonomies/mlns/wts.learned.taxonomy.mln", "pracmln directive '#fuzzy' is not supported"},
    {"pracmln/vegetarians/mlns/vegetarian-motivation-probconstraints.mln", "pracmln directive '#fixweight' is not supported"},
    {"pracmln/vegetarians/mlns/vegetarian-motivation-probconstraints2.mln", "pracmln probability constraints 'P(formula) = p' are not supported"},
    {"probcog/src/test/resources/models/student_course/student_course2.a.mln", "pracmln arithmetic weight expressions are not supported"},
    {"rockit/data/numeric/examples/prog_np.mln", "RockIt/Tuffy numeric predicate definitions ':=' are not supported"},
};

TEST(MlnFixtures, EveryModelParsesOrIsRefusedPrecisely) {
  const std::string root = std::string(CURIO_FIXTURES_DIR) + "/mln";
  if (!fs::exists(root)) GTEST_SKIP() << "fixtures absent: " << root;
  int parsed = 0, refused = 0, dbs = 0;
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::map<std::string, bool> model_ok;
  std::vector<std::pair<std::string, std::string>> table;  // file -> outcome (the note's table)
  for (const fs::path& f : files) {
    if (f.extension() != ".mln") continue;
    const std::string rel = fs::relative(f, root).string();
    Mln m;
    const Status s = m.ParseFile(f.string());
    model_ok[f.string()] = s.ok();
    auto it = kRefused.find(rel);
    if (it == kRefused.end()) {
      EXPECT_TRUE(s.ok()) << rel << ": " << s;
      table.emplace_back(rel, s.ok() ? fmt::format("parsed: {} predicates, {} formulas", m.predicates().size(), m.formulas().size())
                                     : s.ToString());
      ++parsed;
    } else {
      ASSERT_FALSE(s.ok()) << rel;
      EXPECT_NE(s.ToString().find(it->second), std::string::npos) << rel << ": " << s;
      // located: <file>:<line>:<column>: before the message
      EXPECT_TRUE(std::regex_search(s.ToString(), std::regex(std::regex_replace(f.filename().string(), std::regex("\\."), "\\.") + ":[0-9]+:[0-9]+: ")))
          << rel << ": " << s;
      const std::string msg = s.ToString();
      const std::size_t at = msg.find(f.filename().string());
      table.emplace_back(rel, "refused: " + (at == std::string::npos ? msg : msg.substr(at)));
      ++refused;
    }
  }
  // Each .db parses against a model of its folder (or ../mlns) that parses.
  for (const fs::path& f : files) {
    if (f.extension() != ".db") continue;
    std::vector<fs::path> models;
    for (const fs::path& d : {f.parent_path(), f.parent_path().parent_path() / "mlns"})
      if (fs::exists(d))
        for (const auto& e : fs::directory_iterator(d))
          if (e.path().extension() == ".mln" && model_ok[e.path().string()]) models.push_back(e.path());
    if (models.empty()) continue;  // its model is refused
    std::sort(models.begin(), models.end());
    bool ok = false;
    std::string last;
    for (const fs::path& mp : models) {
      Mln m;
      ASSERT_TRUE(m.ParseFile(mp.string()).ok());
      Database db;
      const Status s = db.ParseFile(m, f.string());
      if (s.ok()) { ok = true; break; }
      last = s.ToString();
    }
    EXPECT_TRUE(ok) << fs::relative(f, root).string() << ": " << last;
    table.emplace_back(fs::relative(f, root).string(), ok ? "read" : last);
    ++dbs;
  }
  for (const fs::path& f : files)
    if (f.extension() == ".db" && std::none_of(table.begin(), table.end(), [&](const auto& row) { return row.first == fs::relative(f, root).string(); }))
      table.emplace_back(fs::relative(f, root).string(), "not read: every model of its folder is refused");
  std::sort(table.begin(), table.end());
  fs::create_directories(CURIO_TEST_OUTPUT_DIR);
  std::ofstream out(std::string(CURIO_TEST_OUTPUT_DIR) + "/fixture_table.md");
  out << "| file | outcome |\n|---|---|\n";
  for (const auto& [file, outcome] : table) out << "| " << file << " | " << outcome << " |\n";
  EXPECT_GE(parsed, 38);
  EXPECT_EQ(refused, static_cast<int>(kRefused.size()));
  EXPECT_GE(dbs, 50);
}

}  // namespace
}  // namespace curio::mln
