// SPDX-License-Identifier: MIT
#include "curio/kde/online_kde.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "curio/core/rng.h"
#include "curio/kde/evaluation.h"

namespace curio::kde {
namespace {

OnlineKde Make(int dim, OnlineKdeOptions o = {}) {
  Result<OnlineKde> k = OnlineKde::Create(o, dim);
  EXPECT_TRUE(k.ok()) << k.error();
  return std::move(k).value();
}

TEST(kde_OnlineKde, OptionsValidateNamesFieldAndRule) {
  OnlineKdeOptions o;
  o.compression_threshold = 0.0;
  EXPECT_EQ(o.Validate().message(), "OnlineKdeOptions::compression_threshold = 0; must be > 0");
  o = {};
  o.forgetting = 1.5;
  EXPECT_EQ(o.Validate().message(), "OnlineKdeOptions::forgetting = 1.5; must be in (0, 1]");
  EXPECT_FALSE(OnlineKde::Create({}, 0).ok());
}

TEST(kde_OnlineKde, RejectsDimensionMismatchAndNaNWithoutChangingTheModel) {
  OnlineKde k = Make(2);
  ASSERT_TRUE(k.Update(Eigen::Vector2d(0, 0)).ok());
  const Status s = k.Update(Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "dimension mismatch: the model has 2 features, the point has 3");
  const Status n = k.Update(Eigen::Vector2d(0, std::nan("")));
  EXPECT_EQ(n.message(), "feature 1 is nan; features must be finite");
  EXPECT_EQ(k.num_components(), 1);
  EXPECT_EQ(k.Update(Eigen::Vector2d(1, 1), 0.0).message(), "update weight = 0; must be > 0");
}

TEST(kde_OnlineKde, CompressionKeepsMassAndMomentsAndRespectsBudget) {
  OnlineKdeOptions o;
  o.compression_threshold = 0.02;  // Maggot's default: a coarse model, far below 300 components
  OnlineKde k = Make(2, o);
  Rng rng(7);
  for (int i = 0; i < 300; ++i) {
    const double c = rng.Bernoulli(0.5) ? -2.0 : 2.0;
    ASSERT_TRUE(k.Update(Eigen::Vector2d(c + rng.Normal(), 0.5 * rng.Normal())).ok());
  }
  // Moments before and after a forced compression.
  const Gaussian before = k.SampleMoments();
  double mass = 0.0;
  for (const Component& c : k.components()) mass += c.weight;
  EXPECT_NEAR(mass, 1.0, 1e-12);
  k.Compress();
  const Gaussian after = k.SampleMoments();
  mass = 0.0;
  for (const Component& c : k.components()) mass += c.weight;
  EXPECT_NEAR(mass, 1.0, 1e-12);
  EXPECT_TRUE(after.mean.isApprox(before.mean, 1e-9)) << after.mean << "\n" << before.mean;
  EXPECT_TRUE(after.cov.isApprox(before.cov, 1e-9)) << after.cov << "\n" << before.cov;
  EXPECT_LE(k.num_components(), 2 * 15);
  EXPECT_GE(k.compression_stats().compressions, 1);
}

// Known 1-D Gaussian mixtures: weights, means and standard deviations.
struct Mixture1 {
  const char* name;
  std::vector<double> w, mean, sd;
};

double Normal1(double x, double m, double s) {
  return std::exp(-0.5 * (x - m) * (x - m) / (s * s)) / (s * std::sqrt(2.0 * std::numbers::pi));
}

double TrueDensity1(const Mixture1& t, double x) {
  double p = 0.0;
  for (std::size_t i = 0; i < t.w.size(); ++i) p += t.w[i] * Normal1(x, t.mean[i], t.sd[i]);
  return p;
}

double Draw1(const Mixture1& t, Rng& rng) {
  const std::size_t c = rng.Categorical(t.w);
  return rng.Normal(t.mean[c], t.sd[c]);
}

// Hellinger distance sqrt(1 - int sqrt(p q)) by the trapezoid rule on [-10, 10] (the truth has
// mass < 1e-9 outside; discretisation error << 1e-4).
template <typename F>
double HellingerToTruth1(const Mixture1& t, F&& density) {
  const int n = 2000;
  const double lo = -10.0, hi = 10.0, dx = (hi - lo) / n;
  double bc = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double x = lo + i * dx;
    const double w = (i == 0 || i == n) ? 0.5 : 1.0;
    bc += w * dx * std::sqrt(std::max(0.0, density(x)) * TrueDensity1(t, x));
  }
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

const Mixture1 kBimodal{"0.4 N(-2, 0.5^2) + 0.6 N(1.5, 1)", {0.4, 0.6}, {-2.0, 1.5}, {0.5, 1.0}};

// The oracle test: on known mixtures (unimodal, skewed, bimodal, trimodal) and several
// seeds, a stream of 600 points through the default oKDE (two-stage plug-in bandwidth, D_th 0.005)
// is no worse than 1.2x a batch KDE whose bandwidth is chosen by 5-fold likelihood
// cross-validation on the same points, in Hellinger distance to the true density.
TEST(kde_OnlineKde, OnlineIsWithin1_2xOfCrossValidatedBatchKdeOnKnownMixtures) {
  const std::vector<Mixture1> mixtures = {
      kBimodal,
      {"N(0, 1)", {1.0}, {0.0}, {1.0}},
      {"0.75 N(0, 1) + 0.25 N(1.5, 1/3^2)", {0.75, 0.25}, {0.0, 1.5}, {1.0, 1.0 / 3.0}},
      {"0.3 N(-3, .6^2) + 0.4 N(0, .6^2) + 0.3 N(3, .6^2)",
       {0.3, 0.4, 0.3},
       {-3.0, 0.0, 3.0},
       {0.6, 0.6, 0.6}},
  };
  std::vector<double> grid;
  for (int i = 0; i < 40; ++i) grid.push_back(0.08 * std::pow(1.07, i));
  for (const Mixture1& t : mixtures) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      Rng rng(seed);
      OnlineKde k = Make(1);
      std::vector<Eigen::VectorXd> pts;
      for (int i = 0; i < 600; ++i) {
        pts.push_back(Eigen::VectorXd::Constant(1, Draw1(t, rng)));
        ASSERT_TRUE(k.Update(pts.back()).ok());
      }
      const BatchKde batch = BatchKde::Fit(pts, grid, 5, seed);
      const double h_online = HellingerToTruth1(
          t, [&](double x) { return *k.Evaluate(Eigen::VectorXd::Constant(1, x)); });
      const double h_batch = HellingerToTruth1(
          t, [&](double x) { return std::exp(batch.LogDensity(Eigen::VectorXd::Constant(1, x))); });
      EXPECT_LE(h_online, 1.2 * h_batch)
          << t.name << " seed " << seed << ": online H " << h_online << " (h "
          << std::sqrt(k.bandwidth()(0, 0)) << ", " << k.num_components()
          << " components), batch H " << h_batch << " (h " << batch.bandwidth() << ")";
      EXPECT_LT(k.num_components(), 40) << "the stream must have been compressed";
    }
  }
}

// The two-stage pilot is what makes this possible: Silverman's normal-reference pilot (Kristan et
// al. 2011 eq. 15) oversmooths multimodal densities. Uncompressed, on the trimodal mixture, its
// bandwidth is measurably wider and its error larger.
TEST(kde_OnlineKde, TwoStagePilotIsNarrowerThanNormalReferenceOnATrimodalMixture) {
  const Mixture1 t{"trimodal", {0.3, 0.4, 0.3}, {-3.0, 0.0, 3.0}, {0.6, 0.6, 0.6}};
  Rng rng(4);
  OnlineKdeOptions two, nr;
  two.component_budget = nr.component_budget = 100000;  // no compression: bandwidth only
  nr.bandwidth_pilot = BandwidthPilot::kNormalReference;
  OnlineKde a = Make(1, two), b = Make(1, nr);
  for (int i = 0; i < 400; ++i) {
    const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, Draw1(t, rng));
    ASSERT_TRUE(a.Update(x).ok());
    ASSERT_TRUE(b.Update(x).ok());
  }
  EXPECT_LT(a.bandwidth()(0, 0), 0.8 * b.bandwidth()(0, 0));
  auto at = [](const OnlineKde& k) {
    return [&k](double x) { return *k.Evaluate(Eigen::VectorXd::Constant(1, x)); };
  };
  EXPECT_LT(HellingerToTruth1(t, at(a)), HellingerToTruth1(t, at(b)));
}

// On N(0, 1) (whitened: the sample itself) both pilots approach the AMISE optimum
// h = (4 / (3 N))^{1/5} as N grows.
TEST(kde_OnlineKde, PluginBandwidthApproachesTheAmiseOptimumOnANormal) {
  Rng rng(3);
  std::vector<Component> comps;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    Component c;
    c.weight = 1.0 / n;
    c.mean = Eigen::VectorXd::Constant(1, rng.Normal());
    c.cov = Eigen::MatrixXd::Zero(1, 1);
    comps.push_back(c);
  }
  Eigen::MatrixXd p0;
  double var = 0.0, mean = 0.0;
  for (const Component& c : comps) mean += c.mean(0) / n;
  for (const Component& c : comps) var += (c.mean(0) - mean) * (c.mean(0) - mean) / (n - 1);
  const double h_amise = std::pow(4.0 / (3.0 * n), 0.2) * std::sqrt(var);
  for (BandwidthPilot pilot : {BandwidthPilot::kTwoStage, BandwidthPilot::kNormalReference}) {
    const Eigen::MatrixXd h =
        internal::PluginBandwidth(comps, n, BandwidthMethod::kExact, pilot, 1e-7, 0.0, &p0);
    EXPECT_NEAR(std::sqrt(h(0, 0)) / h_amise, 1.0, 0.15);
  }
}

TEST(kde_OnlineKde, OnlineIsWithin1_2xOfBatchKdeOnA2dMixture) {
  Rng rng(11);
  OnlineKde k = Make(2);
  std::vector<Eigen::VectorXd> pts;
  auto truth = [](const Eigen::Vector2d& x) {
    auto n = [](const Eigen::Vector2d& v, const Eigen::Vector2d& m, double s) {
      return std::exp(-0.5 * (v - m).squaredNorm() / (s * s)) / (2.0 * std::numbers::pi * s * s);
    };
    return 0.5 * n(x, {-1.5, 0.0}, 0.6) + 0.5 * n(x, {1.5, 0.5}, 0.8);
  };
  for (int i = 0; i < 500; ++i) {
    const bool a = rng.Bernoulli(0.5);
    Eigen::Vector2d x = a ? Eigen::Vector2d(-1.5 + 0.6 * rng.Normal(), 0.6 * rng.Normal())
                          : Eigen::Vector2d(1.5 + 0.8 * rng.Normal(), 0.5 + 0.8 * rng.Normal());
    pts.push_back(x);
    ASSERT_TRUE(k.Update(x).ok());
  }
  std::vector<double> grid;
  for (int i = 0; i < 40; ++i) grid.push_back(0.05 * std::pow(1.08, i));
  const BatchKde batch = BatchKde::Fit(pts, grid, 5, 11);
  double bc_online = 0.0, bc_batch = 0.0;
  const double lo = -6.0, hi = 6.0, dx = 0.04;
  for (double x = lo; x <= hi; x += dx)
    for (double y = lo; y <= hi; y += dx) {
      const Eigen::Vector2d p(x, y);
      const double t = truth(p);
      bc_online += dx * dx * std::sqrt(*k.Evaluate(p) * t);
      bc_batch += dx * dx * std::sqrt(std::exp(batch.LogDensity(p)) * t);
    }
  const double h_online = std::sqrt(std::max(0.0, 1.0 - bc_online));
  const double h_batch = std::sqrt(std::max(0.0, 1.0 - bc_batch));
  EXPECT_LE(h_online, 1.2 * h_batch)
      << "components " << k.num_components() << " online " << h_online << " batch " << h_batch;
}

TEST(kde_OnlineKde, KdeIntegratesToOne) {
  Rng rng(5);
  OnlineKde k = Make(1);
  for (int i = 0; i < 200; ++i)
    ASSERT_TRUE(k.Update(Eigen::VectorXd::Constant(1, Draw1(kBimodal, rng))).ok());
  double mass = 0.0;
  for (double x = -12.0; x <= 12.0; x += 0.005)
    mass += 0.005 * *k.Evaluate(Eigen::VectorXd::Constant(1, x));
  EXPECT_NEAR(mass, 1.0, 1e-4);
}

TEST(kde_OnlineKde, UnlearningLowersDensityAtTheNegativeAndNotFarFromIt) {
  Rng rng(9);
  OnlineKde k = Make(1);
  for (int i = 0; i < 300; ++i)
    ASSERT_TRUE(k.Update(Eigen::VectorXd::Constant(1, rng.Normal(0.0, 1.0))).ok());
  auto p = [&](double x) { return *k.Evaluate(Eigen::VectorXd::Constant(1, x)); };
  const double at_before = p(1.0), far_before = p(-2.0);
  // Target of Kristan et al. 2010: p (1 - p_neg / max p_neg), p_neg the kernel at the negative with
  // H_neg = 2.5^2 H, renormalised. The mass it removes, m = int p p_neg / max p_neg:
  const double var_neg = 2.5 * 2.5 * k.bandwidth()(0, 0);
  double removed = 0.0;
  for (double x = -12.0; x <= 12.0; x += 0.005)
    removed += 0.005 * p(x) * std::exp(-0.5 * (x - 1.0) * (x - 1.0) / var_neg);
  const std::vector<Eigen::VectorXd> neg = {Eigen::VectorXd::Constant(1, 1.0)};
  ASSERT_TRUE(k.Unlearn(neg).ok());
  double mass = 0.0;
  for (const Component& c : k.components()) mass += c.weight;
  EXPECT_NEAR(mass, 1.0, 1e-12);
  EXPECT_LT(p(1.0), 0.2 * at_before) << "density at the negative must drop";
  // Three negative widths away the target only renormalises: p(-2) grows by 1 / (1 - m) (here
  // m ~ 0.44); the crumbling and the L2 weight refit approximate it within 10 %.
  const double expected = far_before / (1.0 - removed);
  EXPECT_NEAR(p(-2.0) / expected, 1.0, 0.1) << "removed mass " << removed;
}

TEST(kde_OnlineKde, UnlearnRejectsBadInput) {
  OnlineKde k = Make(2);
  const std::vector<Eigen::VectorXd> neg = {Eigen::Vector2d(0, 0)};
  EXPECT_EQ(k.Unlearn(neg).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(k.Update(Eigen::Vector2d(0, 0)).ok());
  const std::vector<Eigen::VectorXd> wrong = {Eigen::Vector3d(0, 0, 0)};
  EXPECT_EQ(k.Unlearn(wrong).message(),
            "dimension mismatch: the model has 2 features, the point has 3");
}

TEST(kde_OnlineKde, ForgettingFollowsAShiftedStream) {
  OnlineKdeOptions o;
  o.forgetting = 0.95;
  OnlineKde k = Make(1, o);
  OnlineKde still = Make(1);
  Rng rng(4);
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, rng.Normal(i < 150 ? 0.0 : 5.0, 1.0));
    ASSERT_TRUE(k.Update(x).ok());
    ASSERT_TRUE(still.Update(x).ok());
  }
  const Eigen::VectorXd at0 = Eigen::VectorXd::Constant(1, 0.0),
                        at5 = Eigen::VectorXd::Constant(1, 5.0);
  EXPECT_GT(*k.Evaluate(at5), *k.Evaluate(at0));          // forgets the old mode
  EXPECT_LT(*still.Evaluate(at5), *still.Evaluate(at0));  // 150 vs 50 points without forgetting
  EXPECT_LT(k.effective_sample_count(), 21.0);            // N_eff -> 1/(1-f) = 20
}

TEST(kde_OnlineKde, SingularDirectionsAreRegularised) {
  // Points on a line in 3-D: the sample covariance is rank 1, the bandwidth must stay PD.
  OnlineKde k = Make(3);
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(k.Update(Eigen::Vector3d(0.1 * i, 0.2 * i, 0.0)).ok());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(k.bandwidth());
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  EXPECT_TRUE(std::isfinite(*k.Evaluate(Eigen::Vector3d(1.0, 2.0, 0.5))));
}

TEST(kde_OnlineKde, JsonRoundTripGivesIdenticalDensities) {
  Rng rng(2);
  OnlineKde k = Make(2);
  for (int i = 0; i < 80; ++i)
    ASSERT_TRUE(k.Update(Eigen::Vector2d(rng.Normal(), rng.Normal())).ok());
  const Result<OnlineKde> back = OnlineKde::FromJson(json::Parse(k.ToJson().dump()).value(), {});
  ASSERT_TRUE(back.ok()) << back.error();
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector2d x(rng.Normal(), rng.Normal());
    EXPECT_EQ(*k.Evaluate(x), *back->Evaluate(x));
  }
}

}  // namespace
}  // namespace curio::kde
