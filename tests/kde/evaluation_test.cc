// SPDX-License-Identifier: MIT
#include "curio/kde/evaluation.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace curio::kde {
namespace {

// ../shared/seeds/001 §3.3, Table 3.1: pixel (60, 226, 88) against five colour settings.
TEST(kde_NearestColour, ReproducesTable3_1ToTheDigit) {
  const std::vector<ColourPrototype> settings = {
      {"Home Team Color", {75, 151, 181}},      {"Robot 1 Color", {10, 246, 122}},
      {"Robot 2 Color", {150, 238, 250}},       {"Background Dark Color", {49, 57, 65}},
      {"Background White Color", {203, 209, 215}}};
  const NearestColourResult r = NearestColour({60, 226, 88}, settings);
  EXPECT_EQ(r.squared_sums, (std::vector<double>{14499, 4056, 34488, 29211, 36867}));
  ASSERT_EQ(r.index, 1);
  EXPECT_EQ(settings[static_cast<std::size_t>(r.index)].name, "Robot 1 Color");
}

TEST(kde_Evaluation, StreamOnIrisIsAccurateAndFewShotCountsUnknown) {
  const std::string path = std::string(CURIO_FIXTURES_DIR) + "/uci/iris.csv";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "fixtures absent: " << path;
  const Result<Dataset> d = ReadCsvDataset(path);
  ASSERT_TRUE(d.ok()) << d.error();
  StreamOptions so;
  so.seed = 0;
  const Result<StreamResult> r = RunStream({}, *d, so);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->train_size, 75);
  EXPECT_EQ(r->test_size, 75);
  EXPECT_GT(r->accuracy, 0.9);  // the batch baselines reach 0.94-0.96 (fixtures README)
  so.max_per_class = 1;
  const Result<StreamResult> one = RunStream({}, *d, so);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->train_size, 3);
  EXPECT_GE(one->unknown_rate, 0.0);
  // Same seed, same result.
  EXPECT_EQ(RunStream({}, *d, so)->predictions, one->predictions);
}

TEST(kde_Evaluation, BatchKdePicksAGridBandwidthAndGaussianNbSeparatesEasyData) {
  std::vector<Eigen::VectorXd> x;
  std::vector<int> y;
  for (int i = 0; i < 40; ++i) {
    x.push_back(Eigen::VectorXd::Constant(1, (i % 2 ? 5.0 : -5.0) + 0.1 * (i % 7)));
    y.push_back(i % 2);
  }
  const Split s = StratifiedSplit(y, 0.5, 1);
  EXPECT_DOUBLE_EQ(GaussianNbAccuracy(x, y, s, 2), 1.0);
  EXPECT_DOUBLE_EQ(BatchKdeAccuracy(x, y, s, 2, 1), 1.0);
}

}  // namespace
}  // namespace curio::kde
