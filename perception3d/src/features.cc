// SPDX-License-Identifier: MIT
#include "curio/perception3d/features.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "colour.h"

namespace curio::perception3d {
namespace {

double Median(std::vector<float> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

double CircularMedianDeg(const std::vector<float>& angles) {
  if (angles.empty()) return 0;
  // Histogram at 1-degree resolution; the median is searched over bin centres, which bounds the
  // error by 0.5 degrees and keeps the cost O(n + 360^2).
  std::array<double, 360> hist{};
  for (float a : angles) {
    double x = std::fmod(static_cast<double>(a), 360.0);
    if (x < 0) x += 360;
    hist[static_cast<std::size_t>(std::min(359.0, std::floor(x)))] += 1;
  }
  double best = 0, best_cost = 1e300;
  for (int c = 0; c < 360; ++c) {
    double cost = 0;
    for (int b = 0; b < 360; ++b) {
      if (hist[static_cast<std::size_t>(b)] == 0) continue;
      const int d = std::abs(b - c);
      cost += hist[static_cast<std::size_t>(b)] * std::min(d, 360 - d);
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = c + 0.5;
    }
  }
  return best;
}

Result<SoiFeatures> ComputeFeatures(const OrganizedCloud& cloud, const Soi& soi, const Plane& support) {
  SoiFeatures f;
  std::vector<Eigen::Vector3d> pts;
  for (int i : soi.pixels) {
    if (i < 0 || static_cast<std::size_t>(i) >= cloud.size())
      return InvalidData(fmt::format("SOI {} holds pixel {} outside the cloud", soi.id, i));
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    if (p.allFinite()) pts.push_back(p.cast<double>());
  }
  if (pts.size() < 3)
    return InvalidData(fmt::format("SOI {} has {} valid points; features need >= 3", soi.id, pts.size()));
  // Colour.
  if (cloud.has_color()) {
    std::vector<float> hues, sats, lights;
    for (int i : soi.pixels) {
      const Eigen::Vector3f hsl = internal::RgbToHsl(cloud.colors[static_cast<std::size_t>(i)]);
      sats.push_back(hsl[1]);
      lights.push_back(hsl[2]);
      const bool chromatic = hsl[1] > 0.2f && hsl[2] > 0.1f && hsl[2] < 0.9f;
      if (chromatic) {
        hues.push_back(hsl[0]);
        f.colour_histogram[static_cast<std::size_t>(std::min(kHueBins - 1, static_cast<int>(hsl[0] / 30.0f)))] += 1;
      } else {
        const int bin = hsl[2] <= 0.25f ? 0 : (hsl[2] >= 0.75f ? 2 : 1);
        f.colour_histogram[static_cast<std::size_t>(kHueBins + bin)] += 1;
      }
    }
    const double n = static_cast<double>(soi.pixels.size());
    for (double& v : f.colour_histogram) v /= n;
    f.chromatic_fraction = static_cast<double>(hues.size()) / n;
    f.hue_valid = f.chromatic_fraction >= 0.1;
    f.hue_deg = f.hue_valid ? CircularMedianDeg(hues) : 0.0;
    f.saturation = Median(sats);
    f.lightness = Median(lights);
  }
  // Shape: PCA of the 3D points.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(1e-12);  // ascending.
  f.extents_m = Eigen::Vector3d(4 * std::sqrt(ev[2]), 4 * std::sqrt(ev[1]), 4 * std::sqrt(ev[0]));
  f.elongation = std::sqrt(ev[2] / ev[1]);
  f.flatness = std::sqrt(ev[1] / ev[0]);
  double top = 0;
  for (const auto& p : pts) top = std::max(top, static_cast<double>(support.Height(p.cast<float>())));
  f.height_m = top;
  // Compactness of the image mask: 4 pi A / P^2 with P counted as boundary edges.
  const int w = cloud.width;
  std::vector<std::uint8_t> mask = soi.Mask(cloud.width, cloud.height);
  double perimeter = 0;
  for (int i : soi.pixels) {
    const int x = i % w, y = i / w;
    const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
    for (int k = 0; k < 4; ++k) {
      const bool inside = nx[k] >= 0 && ny[k] >= 0 && nx[k] < w && ny[k] < cloud.height &&
                          mask[static_cast<std::size_t>(ny[k] * w + nx[k])];
      perimeter += inside ? 0 : 1;
    }
  }
  // Boundary edges overestimate a smooth perimeter by 4/pi (the L1 metric); correct for it.
  perimeter *= std::numbers::pi / 4;
  f.compactness = perimeter > 0 ? std::min(1.0, 4 * std::numbers::pi * static_cast<double>(soi.pixels.size()) /
                                                    (perimeter * perimeter))
                                : 0.0;
  return f;
}

const std::vector<std::string>& FeatureNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"hue_cos", "hue_sin", "saturation", "lightness"};
    for (int b = 0; b < kHueBins; ++b) n.push_back(fmt::format("hist_h{:02d}", b));
    for (const char* s : {"hist_dark", "hist_grey", "hist_light", "extent_1_m", "extent_2_m",
                          "extent_3_m", "elongation", "flatness", "compactness", "height_m"})
      n.emplace_back(s);
    return n;
  }();
  return names;
}

Eigen::VectorXd FeatureVector(const SoiFeatures& f) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(FeatureNames().size()));
  Eigen::Index k = 0;
  const double h = f.hue_deg * std::numbers::pi / 180;
  v[k++] = f.hue_valid ? std::cos(h) : 0.0;
  v[k++] = f.hue_valid ? std::sin(h) : 0.0;
  v[k++] = f.saturation;
  v[k++] = f.lightness;
  for (double b : f.colour_histogram) v[k++] = b;
  for (int i = 0; i < 3; ++i) v[k++] = f.extents_m[i];
  v[k++] = f.elongation;
  v[k++] = f.flatness;
  v[k++] = f.compactness;
  v[k++] = f.height_m;
  return v;
}

}  // namespace curio::perception3d
