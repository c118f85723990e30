// SPDX-License-Identifier: MIT
#pragma once

// The two stages of FitPlanes, exposed so that Attend can fuse its per-pixel work (SOI candidates,
// table mask) into the single full-resolution pass: (1) hypotheses, refits, hulls and a
// provisional support choice on the subsample; (2) one pass over all pixels, row by row, that
// labels each with its plane, marks the SOI height band and gathers exact inlier statistics,
// calling a per-row hook (a template, so the hook is inlined: no std::function in the loop).

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "curio/core/result.h"
#include "curio/perception3d/plane.h"

namespace curio::perception3d::internal {

inline constexpr std::size_t kMaxPassPlanes = 64;  // PlaneFitOptions::max_planes <= 64.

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

/// The SOI height band of one plane, tested in the same pass: a pixel in range is in the band
/// when band0 + band_k z^2 < h < max_h, h its height above plane `plane` (-1: no band).
struct BandSpec {
  int plane = -1;
  float band0 = 0, band_k = 0, max_h = 0;
};

/// Running sums of the pass (per-plane lanes are merged row by row).
struct PassAccumulator {
  std::size_t valid = 0;
  std::array<std::size_t, kMaxPassPlanes> count{};
  std::array<double, kMaxPassPlanes> sq{}, foot{};
};

/// The pass over one image row of w points: labels[x] = the first plane (coef rows nx ny nz d)
/// whose inlier band t0 + tk z^2 holds the point, -1 for none or out of range (0 < z < max_z
/// fails, NaN included); band_mask[x] = 1 for points in range in `band`'s height band (when
/// band.plane >= 0). SSE2 on x86-64, four points at a time; the same float arithmetic (same
/// operation order, no contraction) as the scalar form elsewhere.
void ClassifyRow(const std::array<std::array<float, 4>, kMaxPassPlanes>& coef, std::size_t planes,
                 const Eigen::Vector3f* points, int w, float max_z, float t0, float tk,
                 const BandSpec& band, std::int8_t* labels, std::uint8_t* band_mask,
                 PassAccumulator& acc);

/// Stage 2: sets st.result.labels and returns the totals. `on_row(y, labels, band_mask)` is
/// called after each row with that row's labels (plane index or -1) and band mask (see
/// ClassifyRow; all 0 without a band).
template <typename OnRow>
PassTotals ClassifyPixels(const PlaneFitOptions& o, const OrganizedCloud& cloud, SampleStage& st,
                          const BandSpec& band, const OnRow& on_row) {
  PlaneFitResult& r = st.result;
  const std::size_t np = r.planes.size();
  std::array<std::array<float, 4>, kMaxPassPlanes> coef{};
  for (std::size_t k = 0; k < np; ++k)
    coef[k] = {r.planes[k].normal.x(), r.planes[k].normal.y(), r.planes[k].normal.z(), r.planes[k].d};
  r.labels.resize(cloud.size());  // every row is written in full.
  const float max_z = static_cast<float>(o.max_range_m);
  const float t0 = static_cast<float>(o.inlier_t0_m), tk = static_cast<float>(o.inlier_k_per_m);
  const int w = cloud.width, h = cloud.height;
  std::vector<std::uint8_t> band_row(static_cast<std::size_t>(w), 0);
  PassAccumulator acc;
  for (int y = 0; y < h; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    ClassifyRow(coef, np, cloud.points.data() + row, w, max_z, t0, tk, band, r.labels.data() + row,
                band_row.data(), acc);
    on_row(y, static_cast<const std::int8_t*>(r.labels.data() + row),
           static_cast<const std::uint8_t*>(band_row.data()));
  }
  PassTotals t;
  t.valid = acc.valid;
  t.count.assign(acc.count.begin(), acc.count.begin() + static_cast<std::ptrdiff_t>(np));
  t.sq.assign(acc.sq.begin(), acc.sq.begin() + static_cast<std::ptrdiff_t>(np));
  t.foot.assign(acc.foot.begin(), acc.foot.begin() + static_cast<std::ptrdiff_t>(np));
  return t;
}

/// Replaces the estimates by the pass's exact inlier counts, residuals and coverages.
void FinishStats(SampleStage& st, const PassTotals& totals);

/// Chooses the support among st.result.planes (tilt, distance, area, coverage; most inliers
/// wins) and sets supporting / summary.why_no_support.
void ChooseSupport(const PlaneFitOptions& o, SampleStage& st);

}  // namespace curio::perception3d::internal
