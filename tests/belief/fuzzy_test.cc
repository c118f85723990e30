// SPDX-License-Identifier: MIT
// Fuzzy signature matching (seed 000 §2.5): trapezoids, eq. (2.2), the Łukasiewicz t-norm, and
// the logic of Tables 2.2-2.4 (ranking, a clear winner, near ties flagged, a winner after zoom).
#include <gtest/gtest.h>

#include "curio/belief/binder.h"
#include "curio/belief/fuzzy.h"
#include "curio/core/rng.h"

namespace curio::belief {
namespace {

Trapezoid T(double a, double b, double c, double d) { return Trapezoid::Make(a, b, c, d).value(); }

// Oracle: midpoint rule on a fine grid.
double NumericIntersection(const Trapezoid& A, const Trapezoid& B) {
  const double lo = std::min(A.a, B.a), hi = std::max(A.d, B.d);
  const int n = 200000;
  const double h = (hi - lo) / n;
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = lo + (i + 0.5) * h;
    s += std::min(A.Membership(x), B.Membership(x)) * h;
  }
  return s;
}

TEST(belief_fuzzy, TrapezoidRejectsUnorderedCorners) {
  auto t = Trapezoid::Make(1, 0, 2, 3);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().message(), "trapezoid [1, 0, 2, 3]: need finite a <= b <= c <= d");
}

TEST(belief_fuzzy, MembershipAndAreaOfTheLengthSetOfFig25) {
  // §2.5.3: core [l - εs, l + εs] = [4.09, 4.37], support [4.05, 5.83].
  Trapezoid len = T(4.05, 4.09, 4.37, 5.83);
  EXPECT_DOUBLE_EQ(len.Membership(4.2), 1.0);
  EXPECT_NEAR(len.Membership(4.07), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(len.Membership(6.0), 0.0);
  EXPECT_NEAR(len.Membership(5.1), (5.83 - 5.1) / (5.83 - 4.37), 1e-12);
  EXPECT_NEAR(len.Area(), ((5.83 - 4.05) + (4.37 - 4.09)) / 2, 1e-12);
}

TEST(belief_fuzzy, IntersectionAreaMatchesNumericIntegration) {
  Rng rng(7);
  for (int k = 0; k < 200; ++k) {
    auto random_set = [&]() {
      double x[4];
      for (double& v : x) v = rng.Uniform(0.0, 10.0);
      std::sort(x, x + 4);
      if (k % 5 == 0) x[1] = x[0];  // crisp edges too.
      if (k % 7 == 0) x[2] = x[1];  // triangles too.
      return T(x[0], x[1], x[2], x[3]);
    };
    Trapezoid A = random_set(), B = random_set();
    // The midpoint rule is O(h^2) on linear pieces but errs by up to h (one cell) at each of
    // the at most 4 jumps of crisp edges: tolerance 4h.
    const double h = (std::max(A.d, B.d) - std::min(A.a, B.a)) / 200000;
    EXPECT_NEAR(IntersectionArea(A, B), NumericIntersection(A, B), 4 * h + 1e-9)
        << "seed 7, case " << k << ": A=" << A << " B=" << B;
    EXPECT_NEAR(IntersectionArea(A, B), IntersectionArea(B, A), 1e-12);
  }
}

TEST(belief_fuzzy, MatchFollowsFig27) {
  // (c) A inside B's core: degree 1. Disjoint: 0. Partial overlap: in (0, 1), not symmetric.
  EXPECT_DOUBLE_EQ(Match(T(2, 3, 4, 5), T(0, 1, 6, 7)), 1.0);
  EXPECT_DOUBLE_EQ(Match(T(0, 1, 2, 3), T(4, 5, 6, 7)), 0.0);
  Trapezoid A = T(0, 2, 4, 6), B = T(3, 5, 7, 9);
  const double m = Match(A, B);
  EXPECT_GT(m, 0.0);
  EXPECT_LT(m, 1.0);
  // ∫min: the falling edge of A (4..6) against the rising edge of B (3..5) cross at x = 4.5,
  // height 0.75; the overlap is the triangle-like region from 3 to 6.
  EXPECT_NEAR(IntersectionArea(A, B), NumericIntersection(A, B), 1e-6);
  EXPECT_NEAR(m, IntersectionArea(A, B) / A.Area(), 1e-12);
  EXPECT_NE(Match(A, B), Match(B, T(0, 1, 2, 3)));
  // A narrow observation inside a broad description matches fully; the converse does not.
  EXPECT_DOUBLE_EQ(Match(T(4, 4.1, 4.2, 4.3), T(3, 4, 5, 6)), 1.0);
  EXPECT_LT(Match(T(3, 4, 5, 6), T(4, 4.1, 4.2, 4.3)), 0.2);
  // A crisp point observation gives the description's membership at the point.
  EXPECT_DOUBLE_EQ(Match(T(4.5, 4.5, 4.5, 4.5), T(4, 5, 6, 7)), 0.5);
}

TEST(belief_fuzzy, LukasiewiczTnorm) {
  EXPECT_DOUBLE_EQ(Lukasiewicz({1.0, 0.58}), 0.58);
  EXPECT_NEAR(Lukasiewicz({0.7, 0.6}), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(Lukasiewicz({0.4, 0.5}), 0.0);
  EXPECT_NEAR(Lukasiewicz({0.9, 0.9, 0.9}), 0.7, 1e-12);
  EXPECT_DOUBLE_EQ(Lukasiewicz(std::initializer_list<double>{}), 1.0);
}

// A scene of four cars: per-car degrees of matching for colour and shape, entered as discrete
// fuzzy observations (degree of the described value), so the binder's per-feature degree by
// eq. (2.2) equals the table's column and the overall degree its Łukasiewicz combination.
Scene Cars(const std::vector<std::tuple<std::string, double, double>>& rows) {
  Scene s;
  s.features = {{"colour", {"red", "other"}}, {"shape", {"target", "other"}}};
  for (const auto& [id, colour, shape] : rows) {
    SceneObject o;
    o.id = id;
    o.posteriors["colour"] = {{"red", colour}, {"other", 1.0 - colour}};
    o.posteriors["shape"] = {{"target", shape}, {"other", 1.0 - shape}};
    s.objects.push_back(o);
  }
  return s;
}

const ReferringExpression kTarget{"a red <model>", {{"colour", "red"}, {"shape", "target"}}};

TEST(belief_fuzzy, Table22VanBIsCar68WithoutAmbiguity) {
  FuzzySignatureBinder binder;
  auto r = binder.Bind(Cars({{"66", 1.0, 0.58}, {"67", 1.0, 0.38}, {"68", 1.0, 1.0},
                             {"69", 1.0, 0.0}}),
                       kTarget);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->ranked.size(), 4u);
  EXPECT_EQ(r->outcome, Outcome::kResolved);
  EXPECT_EQ(r->referent, "68");
  std::vector<std::string> order;
  for (const auto& c : r->ranked) order.push_back(c.object);
  EXPECT_EQ(order, (std::vector<std::string>{"68", "66", "67", "69"}));
  EXPECT_NEAR(r->ranked[0].score, 1.0, 1e-12);
  EXPECT_NEAR(r->ranked[1].score, 0.58, 1e-12);
  EXPECT_NEAR(r->ranked[2].score, 0.38, 1e-12);
  EXPECT_NEAR(r->ranked[3].score, 0.0, 1e-12);
  EXPECT_NEAR(r->Probability("68"), 1.0 / 1.96, 1e-12);
}

TEST(belief_fuzzy, Table23CarDIsTooCloseToCall) {
  FuzzySignatureBinder binder;
  auto r = binder.Bind(Cars({{"66", 1.0, 0.65}, {"67", 1.0, 0.84}, {"68", 1.0, 0.0},
                             {"69", 1.0, 0.97}}),
                       kTarget);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome, Outcome::kAmbiguous);
  EXPECT_EQ(r->referent, "");
  // "Cars 66, 67 and 69 match the desired description to some degree, while car 68 can safely
  // be excluded": the SIM zooms on exactly these.
  EXPECT_EQ(r->ambiguous_candidates, (std::vector<std::string>{"69", "67", "66"}));
}

TEST(belief_fuzzy, Table24AfterZoomCar67IsSelected) {
  FuzzySignatureBinder binder;
  auto r = binder.Bind(Cars({{"66", 1.0, 0.30}, {"67", 1.0, 0.70}, {"69", 1.0, 0.21}}), kTarget);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome, Outcome::kResolved);
  EXPECT_EQ(r->referent, "67");
  EXPECT_NEAR(r->ranked[0].score, 0.70, 1e-12);
}

TEST(belief_fuzzy, MeasuredLengthAgainstSmallMercedesUsesEquation22) {
  // The observed length of Fig. 2.5 against a 'small-Mercedes' length set; hue fully red.
  Scene s;
  s.features = {{"length", {"small-mercedes"}}, {"colour", {"red"}}};
  s.symbols["length"]["small-mercedes"] = T(3.8, 4.0, 4.4, 4.7);
  s.symbols["colour"]["red"] = T(-30, -10, 10, 30);
  SceneObject car;
  car.id = "66";
  car.measurements["length"] = T(4.05, 4.09, 4.37, 5.83);
  car.measurements["colour"] = T(-5, -2, 2, 5);
  s.objects.push_back(car);
  const ReferringExpression e{"a red small Mercedes",
                              {{"colour", "red"}, {"length", "small-mercedes"}}};
  const double length_degree = Match(car.measurements["length"], s.symbols["length"]["small-mercedes"]);
  EXPECT_NEAR(FuzzySignatureBinder::Degree(s, car, e.constraints[0]), 1.0, 1e-12);
  EXPECT_NEAR(FuzzySignatureBinder::Degree(s, car, e.constraints[1]), length_degree, 1e-12);
  // The perspective error stretches the support up to 5.83 m, so the match is only partial.
  EXPECT_GT(length_degree, 0.2);
  EXPECT_LT(length_degree, 0.6);
  auto r = FuzzySignatureBinder().Bind(s, e);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->ranked[0].score, length_degree, 1e-12);
}

}  // namespace
}  // namespace curio::belief
