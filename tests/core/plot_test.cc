// SPDX-License-Identifier: MIT
#include "curio/core/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace curio {
namespace {

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(Plot, NiceTicksUseOneTwoFiveSteps) {
  auto near = [](const std::vector<double>& got, const std::vector<double>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << i;
  };
  near(NiceTicks(0, 1, 5), {0, 0.2, 0.4, 0.6, 0.8, 1.0});
  near(NiceTicks(0, 100, 5), {0, 20, 40, 60, 80, 100});
  const std::vector<double> t = NiceTicks(-3.2, 7.9, 5);
  ASSERT_FALSE(t.empty());
  EXPECT_GE(t.front(), -3.2);
  EXPECT_LE(t.back(), 7.9);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 2.0);
}

TEST(Plot, OneLinePerSeriesLegendAndEscapedText) {
  PlotOptions o;
  o.title = "gain <situated> & more";
  o.x_label = "time (s)";
  o.y_label = "gain";
  const std::vector<PlotSeries> s = {{"o1 colour", {0, 1, 2}, {0.5, 0.4, 0.1}},
                                     {"o2 \"shape\"", {0, 2}, {1.0, 0.0}}};
  auto svg = LinePlotSvg(o, s);
  ASSERT_TRUE(svg.ok()) << svg.status();
  EXPECT_EQ(svg->rfind("<?xml", 0), 0u);
  EXPECT_NE(svg->find("</svg>"), std::string::npos);
  EXPECT_EQ(Count(*svg, "<path "), 2);
  EXPECT_NE(svg->find("gain &lt;situated&gt; &amp; more"), std::string::npos);
  EXPECT_NE(svg->find("o2 &quot;shape&quot;"), std::string::npos);
  EXPECT_EQ(svg->find("<situated>"), std::string::npos);
  // Deterministic: the same input gives the same bytes.
  EXPECT_EQ(*svg, *LinePlotSvg(o, s));
}

TEST(Plot, NonFiniteValuesBreakTheLineAndStepsAddCorners) {
  PlotOptions o;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto broken = LinePlotSvg(o, {{"a", {0, 1, 2, 3}, {1, 2, nan, 3}}});
  ASSERT_TRUE(broken.ok());
  EXPECT_EQ(Count(*broken, " M"), 1);  // a second sub-path starts after the gap
  o.steps = true;
  auto steps = LinePlotSvg(o, {{"a", {0, 1, 2}, {1, 2, 3}}});
  ASSERT_TRUE(steps.ok());
  EXPECT_EQ(Count(*steps, " L"), 4);  // two corners plus two risers
}

TEST(Plot, RejectsMismatchedSeriesAndBadOptions) {
  PlotOptions o;
  auto bad = LinePlotSvg(o, {{"a", {0, 1}, {1}}});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("2 x values but 1 y values"), std::string::npos);
  o.width = 10;
  EXPECT_FALSE(LinePlotSvg(o, {}).ok());
  o.width = 600;
  o.y_min = 1.0;
  o.y_max = 0.0;
  EXPECT_FALSE(LinePlotSvg(o, {}).ok());
}

TEST(Plot, EmptyDataStillDrawsAxes) {
  auto svg = LinePlotSvg(PlotOptions{}, {});
  ASSERT_TRUE(svg.ok());
  EXPECT_EQ(Count(*svg, "<path "), 0);
  EXPECT_GT(Count(*svg, "<text "), 4);
}

}  // namespace
}  // namespace curio
