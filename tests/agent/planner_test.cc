// SPDX-License-Identifier: MIT
// The planner against truth: exhaustive shortest paths over every state of small random STRIPS
// tasks (all 2^n fact sets), plus the parser's corpus of broken domains with exact messages.
#include "curio/agent/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "curio/core/rng.h"

namespace curio::agent {
namespace {

constexpr const char* kBlocks = R"(
; two rooms and a robot carrying one ball
(define (domain gripper)
  (:requirements :strips :typing :action-costs :negative-preconditions :equality)
  (:types room ball - object)
  (:predicates (at-robby ?r - room) (at ?b - ball ?r - room) (carry ?b - ball) (free))
  (:functions (move-cost ?from - room ?to - room) - number (total-cost) - number)
  (:action move :parameters (?from ?to - room)
    :precondition (and (at-robby ?from) (not (= ?from ?to)))
    :effect (and (at-robby ?to) (not (at-robby ?from)) (increase (total-cost) (move-cost ?from ?to))))
  (:action pick :parameters (?b - ball ?r - room)
    :precondition (and (at ?b ?r) (at-robby ?r) (free))
    :effect (and (carry ?b) (not (at ?b ?r)) (not (free)) (increase (total-cost) 1)))
  (:action drop :parameters (?b - ball ?r - room)
    :precondition (and (carry ?b) (at-robby ?r))
    :effect (and (at ?b ?r) (free) (not (carry ?b)) (increase (total-cost) 1))))
)";

constexpr const char* kBlocksProblem = R"(
(define (problem two-balls) (:domain gripper)
  (:objects a b - room b1 b2 - ball)
  (:init (at-robby a) (at b1 a) (at b2 a) (free)
         (= (move-cost a b) 3) (= (move-cost b a) 3))
  (:goal (and (at b1 b) (at b2 b)))
  (:metric minimize (total-cost)))
)";

TEST(agent_Planner, SolvesGripperOptimally) {
  auto domain = ParseDomain(kBlocks, "gripper.pddl");
  ASSERT_TRUE(domain.ok()) << domain.error();
  auto problem = ParseProblem(kBlocksProblem, "p.pddl", *domain);
  ASSERT_TRUE(problem.ok()) << problem.error();
  auto plan = Solve(*domain, *problem);
  ASSERT_TRUE(plan.ok()) << plan.error();
  // pick, move(3), drop, move(3), pick, move(3), drop = 4 + 9 = 13.
  EXPECT_DOUBLE_EQ(plan->cost, 13.0);
  EXPECT_EQ(plan->steps.size(), 7U);
  EXPECT_EQ(plan->steps.front().ToString(), "(pick b1 a)");
}

TEST(agent_Planner, ReportsUnreachableGoal) {
  auto domain = ParseDomain(kBlocks, "gripper.pddl");
  ASSERT_TRUE(domain.ok());
  auto problem = ParseProblem(
      "(define (problem p) (:domain gripper) (:objects a b - room b1 - ball)"
      " (:init (at-robby a) (free) (= (move-cost a b) 1) (= (move-cost b a) 1))"
      " (:goal (carry b1)))",
      "p.pddl",
      *domain);
  ASSERT_TRUE(problem.ok()) << problem.error();
  auto plan = Solve(*domain, *problem);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.error().code(), StatusCode::kFailedPrecondition);
}

TEST(agent_Planner, MissingCostValueIsNamed) {
  auto domain = ParseDomain(kBlocks, "gripper.pddl");
  ASSERT_TRUE(domain.ok());
  auto problem = ParseProblem(
      "(define (problem p) (:domain gripper) (:objects a b - room)"
      " (:init (at-robby a) (free)) (:goal (at-robby b)))",
      "p.pddl",
      *domain);
  ASSERT_TRUE(problem.ok());
  auto task = Ground(*domain, *problem);
  ASSERT_FALSE(task.ok());
  EXPECT_EQ(task.error().message(),
            "action (move a b) needs the cost (move-cost a b), which the problem's :init does not "
            "give");
}

// --- exhaustive truth ----------------------------------------------------------------------
// Random task over n facts: every state is a bitmask; Dijkstra over the explicit graph of all
// 2^n states gives the true optimal cost.
struct RandomTask {
  GroundTask task;
};

GroundTask MakeRandomTask(Rng& rng, std::size_t n_facts, std::size_t n_actions) {
  GroundTask t;
  for (std::size_t f = 0; f < n_facts; ++f) {
    GroundAtom atom{"f" + std::to_string(f), {}};
    t.index[atom.ToString()] = f;
    t.facts.push_back(atom);
  }
  for (std::size_t a = 0; a < n_actions; ++a) {
    GroundAction ga;
    ga.name = "a" + std::to_string(a);
    for (std::size_t f = 0; f < n_facts; ++f) {
      const double u = rng.Uniform();
      if (u < 0.2)
        ga.pre_pos.push_back(f);
      else if (u < 0.28)
        ga.pre_neg.push_back(f);
      const double v = rng.Uniform();
      if (v < 0.25)
        ga.add.push_back(f);
      else if (v < 0.4)
        ga.del.push_back(f);
    }
    ga.cost = static_cast<double>(rng.UniformInt(std::int64_t{0}, std::int64_t{5}));
    t.actions.push_back(ga);
  }
  for (std::size_t f = 0; f < n_facts; ++f)
    if (rng.Bernoulli(0.3)) t.init.push_back(f);
  for (std::size_t f = 0; f < n_facts; ++f) {
    const double u = rng.Uniform();
    if (u < 0.3)
      t.goal_pos.push_back(f);
    else if (u < 0.4)
      t.goal_neg.push_back(f);
  }
  return t;
}

double ExhaustiveOptimalCost(const GroundTask& t) {
  const std::size_t n = t.facts.size();
  const std::size_t states = std::size_t{1} << n;
  auto goal = [&](std::size_t s) {
    for (auto f : t.goal_pos)
      if (((s >> f) & 1U) == 0) return false;
    for (auto f : t.goal_neg)
      if (((s >> f) & 1U) != 0) return false;
    return true;
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(states, inf);
  std::vector<bool> done(states, false);
  std::size_t s0 = 0;
  for (auto f : t.init) s0 |= std::size_t{1} << f;
  dist[s0] = 0.0;
  for (std::size_t iter = 0; iter < states; ++iter) {
    std::size_t u = states;
    for (std::size_t s = 0; s < states; ++s)
      if (!done[s] && dist[s] < inf && (u == states || dist[s] < dist[u])) u = s;
    if (u == states) break;
    done[u] = true;
    for (const auto& a : t.actions) {
      bool ok = true;
      for (auto f : a.pre_pos) ok = ok && ((u >> f) & 1U) != 0;
      for (auto f : a.pre_neg) ok = ok && ((u >> f) & 1U) == 0;
      if (!ok) continue;
      std::size_t v = u;
      for (auto f : a.del) v &= ~(std::size_t{1} << f);
      for (auto f : a.add) v |= std::size_t{1} << f;
      dist[v] = std::min(dist[v], dist[u] + a.cost);
    }
  }
  double best = inf;
  for (std::size_t s = 0; s < states; ++s)
    if (goal(s)) best = std::min(best, dist[s]);
  return best;
}

TEST(agent_Planner, MatchesExhaustiveSearchOnRandomTasks) {
  Rng rng(20260613);
  int solved = 0, unsolvable = 0;
  for (int trial = 0; trial < 300; ++trial) {
    GroundTask task = MakeRandomTask(
        rng, 3 + static_cast<std::size_t>(trial % 5), 4 + static_cast<std::size_t>(trial % 7));
    const double truth = ExhaustiveOptimalCost(task);
    for (Heuristic h : {Heuristic::kHMax, Heuristic::kBlind}) {
      PlannerOptions options;
      options.heuristic = h;
      auto plan = FindPlan(task, options);
      if (truth == std::numeric_limits<double>::infinity()) {
        ASSERT_FALSE(plan.ok()) << "trial " << trial;
        EXPECT_EQ(plan.error().code(), StatusCode::kFailedPrecondition);
        continue;
      }
      ASSERT_TRUE(plan.ok()) << "trial " << trial << ": " << plan.error();
      EXPECT_DOUBLE_EQ(plan->cost, truth) << "trial " << trial;
      // The plan is executable and reaches the goal.
      auto final_state = Simulate(task, plan->steps);
      ASSERT_TRUE(final_state.ok()) << final_state.error();
      for (auto f : task.goal_pos)
        EXPECT_TRUE(std::binary_search(final_state->begin(), final_state->end(), f));
      for (auto f : task.goal_neg)
        EXPECT_FALSE(std::binary_search(final_state->begin(), final_state->end(), f));
      double sum = 0.0;
      for (const auto& s : plan->steps) sum += s.cost;
      EXPECT_DOUBLE_EQ(sum, plan->cost);
    }
    (truth == std::numeric_limits<double>::infinity() ? unsolvable : solved)++;
  }
  // The generator produces both kinds, so both branches above were exercised.
  EXPECT_GT(solved, 100);
  EXPECT_GT(unsolvable, 10);
}

TEST(agent_Planner, HMaxExpandsNoMoreThanBlind) {
  auto domain = ParseDomain(kBlocks, "gripper.pddl");
  ASSERT_TRUE(domain.ok());
  auto problem = ParseProblem(kBlocksProblem, "p.pddl", *domain);
  ASSERT_TRUE(problem.ok());
  auto task = Ground(*domain, *problem);
  ASSERT_TRUE(task.ok());
  PlannerOptions blind;
  blind.heuristic = Heuristic::kBlind;
  auto a = FindPlan(*task);
  auto b = FindPlan(*task, blind);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_DOUBLE_EQ(a->cost, b->cost);
  EXPECT_LE(a->expanded, b->expanded);
}

TEST(agent_Planner, SimulateNamesInapplicableStep) {
  auto domain = ParseDomain(kBlocks, "gripper.pddl");
  ASSERT_TRUE(domain.ok());
  auto problem = ParseProblem(kBlocksProblem, "p.pddl", *domain);
  ASSERT_TRUE(problem.ok());
  auto task = Ground(*domain, *problem);
  ASSERT_TRUE(task.ok());
  std::vector<GroundAction> steps;
  for (const auto& a : task->actions)
    if (a.ToString() == "(drop b1 b)") steps.push_back(a);
  ASSERT_EQ(steps.size(), 1U);
  auto r = Simulate(*task, steps);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message(), "step 1 (drop b1 b) is not applicable: (at-robby b) is false");
}

// --- broken domains: tests/data/agent/broken_domains/*.pddl with expected messages ---------
TEST(agent_Planner, BrokenDomainCorpus) {
  const std::string dir = std::string(CURIO_TEST_DATA_DIR) + "/agent/broken_domains";
  std::ifstream index(dir + "/expected.txt");
  ASSERT_TRUE(index.good()) << dir;
  std::string line;
  int cases = 0;
  while (std::getline(index, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << line;
    const std::string file = line.substr(0, tab);
    const std::string expected = line.substr(tab + 1);
    std::ifstream in(dir + "/" + file);
    ASSERT_TRUE(in.good()) << file;
    std::stringstream ss;
    ss << in.rdbuf();
    auto d = ParseDomain(ss.str(), file);
    ASSERT_FALSE(d.ok()) << file;
    EXPECT_EQ(d.error().ToString(), expected) << file;
    ++cases;
  }
  EXPECT_GE(cases, 8);
}

}  // namespace
}  // namespace curio::agent
