// SPDX-License-Identifier: MIT
#pragma once

// The two stages of FitPlanes, exposed so that Attend can fuse its per-pixel work (SOI candidates,
// table mask) into the single full-resolution pass: (1) hypotheses, refits, hulls and a
// provisional support choice on the subsample; (2) one pass over all pixels that labels each
// with its plane and gathers exact inlier statistics, calling a per-pixel hook (a template, so
// the hook is inlined: no std::function in the loop).

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/plane.h"

namespace curio::perception3d::internal {

struct SampleStage {
  PlaneFitResult result;  // planes with subsample estimates; `supporting` judged on them.
  float focal = 525;      // estimated focal length, pixels.
  Eigen::Vector3f up = Eigen::Vector3f(0, -1, 0);
  float cos_max = 0, roll = 1;
};

/// Per-plane totals of the full-resolution pass.
struct PassTotals {
  std::size_t valid = 0;            // pixels with 0 < z < max_range.
  std::vector<std::size_t> count;   // inliers claimed by each plane.
  std::vector<double> sq, foot;     // sum of h^2 and of z^3 over them.
};

/// Stage 1; fails as FitPlanes does on invalid options or a cloud that is not a usable grid.
Result<SampleStage> FitPlanesOnSample(const PlaneFitOptions& o, const OrganizedCloud& cloud);

/// Stage 2: sets st.result.labels and returns the totals. `on_pixel(i, x, y, p, label)` is called
/// for every pixel in range, in raster order, label being the plane index or -1.
template <typename OnPixel>
PassTotals ClassifyPixels(const PlaneFitOptions& o, const OrganizedCloud& cloud, SampleStage& st,
                          const OnPixel& on_pixel) {
  constexpr std::size_t kMaxPlanes = 64;  // PlaneFitOptions::max_planes <= 64.
  PlaneFitResult& r = st.result;
  const std::size_t np = r.planes.size();
  std::array<std::array<float, 4>, kMaxPlanes> coef{};
  for (std::size_t k = 0; k < np; ++k)
    coef[k] = {r.planes[k].normal.x(), r.planes[k].normal.y(), r.planes[k].normal.z(), r.planes[k].d};
  std::array<std::size_t, kMaxPlanes> count{};
  std::array<double, kMaxPlanes> sq{}, foot{};
  r.labels.assign(cloud.size(), -1);
  std::int8_t* labels = r.labels.data();
  const Eigen::Vector3f* pts = cloud.points.data();
  const float max_z = static_cast<float>(o.max_range_m);
  const float t0 = static_cast<float>(o.inlier_t0_m), tk = static_cast<float>(o.inlier_k_per_m);
  const int w = cloud.width, h = cloud.height;
  const OnPixel hook = on_pixel;  // a local copy: its captures stay in registers.
  std::size_t valid = 0;
  for (int y = 0; y < h; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = row + static_cast<std::size_t>(x);
      const Eigen::Vector3f& p = pts[i];
      const float z = p.z();
      if (!(z > 0 && z < max_z)) continue;  // false for NaN.
      ++valid;
      const float band = t0 + tk * z * z;
      int label = -1;
      for (std::size_t k = 0; k < np; ++k) {
        const float hk = coef[k][0] * p.x() + coef[k][1] * p.y() + coef[k][2] * z + coef[k][3];
        if (!(std::abs(hk) < band)) continue;
        label = static_cast<int>(k);
        ++count[k];
        sq[k] += static_cast<double>(hk) * hk;
        foot[k] += static_cast<double>(z) * z * z;
        break;
      }
      labels[i] = static_cast<std::int8_t>(label);
      hook(i, x, y, p, label);
    }
  }
  PassTotals t;
  t.valid = valid;
  t.count.assign(count.begin(), count.begin() + static_cast<std::ptrdiff_t>(np));
  t.sq.assign(sq.begin(), sq.begin() + static_cast<std::ptrdiff_t>(np));
  t.foot.assign(foot.begin(), foot.begin() + static_cast<std::ptrdiff_t>(np));
  return t;
}

/// Replaces the estimates by the pass's exact inlier counts, residuals and coverages.
void FinishStats(SampleStage& st, const PassTotals& totals);

/// Chooses the support among st.result.planes (tilt, distance, area, coverage; most inliers
/// wins) and sets supporting / summary.why_no_support.
void ChooseSupport(const PlaneFitOptions& o, SampleStage& st);

}  // namespace curio::perception3d::internal
