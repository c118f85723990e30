// SPDX-License-Identifier: MIT
#include "colour.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace curio::perception3d::internal {
namespace {

// sRGB decoding (IEC 61966-2-1), tabulated for the 256 byte values.
const std::array<float, 256>& LinearTable() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double v = i / 255.0;
      t[static_cast<std::size_t>(i)] =
          static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table;
}

float LabF(float t) {
  constexpr float kDelta = 6.0f / 29.0f;
  return t > kDelta * kDelta * kDelta ? std::cbrt(t) : t / (3 * kDelta * kDelta) + 4.0f / 29.0f;
}

}  // namespace

Eigen::Vector3f RgbToLab(Rgb8 c) {
  const auto& lin = LinearTable();
  const float r = lin[c.r], g = lin[c.g], b = lin[c.b];
  const float x = (0.4124f * r + 0.3576f * g + 0.1805f * b) / 0.95047f;
  const float y = 0.2126f * r + 0.7152f * g + 0.0722f * b;
  const float z = (0.0193f * r + 0.1192f * g + 0.9505f * b) / 1.08883f;
  const float fx = LabF(x), fy = LabF(y), fz = LabF(z);
  return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

std::vector<Eigen::Vector3f> ToLab(const std::vector<Rgb8>& colors) {
  std::vector<Eigen::Vector3f> out(colors.size());
  for (std::size_t i = 0; i < colors.size(); ++i) out[i] = RgbToLab(colors[i]);
  return out;
}

Eigen::Vector3f RgbToHsl(Rgb8 c) {
  const float r = c.r / 255.0f, g = c.g / 255.0f, b = c.b / 255.0f;
  const float mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const float l = (mx + mn) / 2;
  const float d = mx - mn;
  if (d <= 0) return {0, 0, l};
  const float s = d / (1 - std::abs(2 * l - 1));
  float hue;
  if (mx == r) hue = std::fmod((g - b) / d, 6.0f);
  else if (mx == g) hue = (b - r) / d + 2;
  else hue = (r - g) / d + 4;
  hue *= 60;
  if (hue < 0) hue += 360;
  return {hue, std::min(1.0f, s), l};
}

}  // namespace curio::perception3d::internal
