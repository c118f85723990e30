// SPDX-License-Identifier: MIT
// Plane detection: RANSAC (Fischler & Bolles 1981) or particle swarm (Zhou et al. 2011) on a
// pixel subsample, total-least-squares refinement on all inliers, supporting-plane choice.
#include "curio/perception3d/plane.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "curio/core/rng.h"
#include "curio/core/timer.h"
#include "grid.h"
#include "hull.h"
#include "plane_internal.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace curio::perception3d {
namespace {


// Plane through three points, oriented towards the camera; nullopt when degenerate.
std::optional<Plane> PlaneFrom3(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                const Eigen::Vector3f& c) {
  Eigen::Vector3f n = (b - a).cross(c - a);
  const float len = n.norm();
  if (!(len > 1e-9f)) return std::nullopt;
  n /= len;
  float d = -n.dot(a);
  if (d < 0) {
    n = -n;
    d = -d;
  }
  Plane p;
  p.normal = n;
  p.d = d;
  return p;
}

Plane FromAngles(double theta, double phi, double d) {
  Plane p;
  p.normal = Eigen::Vector3f(static_cast<float>(std::sin(theta) * std::cos(phi)),
                             static_cast<float>(std::sin(theta) * std::sin(phi)),
                             static_cast<float>(std::cos(theta)));
  p.d = static_cast<float>(d);
  return p;
}

// The pixel subsample, structure of arrays (no per-point allocation in the hypothesis loops).
struct Sample {
  std::vector<float> x, y, z;
  std::vector<float> band;   // t(z) per point.
  std::vector<int> cell;     // subsample grid cell gy * grid_w + gx.
  int grid_w = 0, grid_h = 0;
  std::size_t size() const { return x.size(); }
  Eigen::Vector3f P(std::size_t k) const { return {x[k], y[k], z[k]}; }
};

// The points a hypothesis is scored on, contiguous so that the score loop vectorises.
struct ScoreSet {
  std::vector<float> x, y, z, inv_band;
};

// Soft inlier score of a plane over the score set (truncated quadratic, MSAC-like, Torr &
// Zisserman 2000 eq. 7): sum of max(0, 1 - (h/t)^2). Eight independent lanes keep the float
// reduction vectorisable and the result deterministic.
double Score(const Plane& pl, const ScoreSet& s) {
  constexpr std::size_t kLanes = 8;
  const float nx = pl.normal.x(), ny = pl.normal.y(), nz = pl.normal.z(), d = pl.d;
  float acc[kLanes] = {};
  const std::size_t n = s.x.size(), whole = n - n % kLanes;
  for (std::size_t i = 0; i < whole; i += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) {
      const std::size_t k = i + l;
      const float r = (nx * s.x[k] + ny * s.y[k] + nz * s.z[k] + d) * s.inv_band[k];
      acc[l] += std::max(0.0f, 1.0f - r * r);
    }
  for (std::size_t k = whole; k < n; ++k) {
    const float r = (nx * s.x[k] + ny * s.y[k] + nz * s.z[k] + d) * s.inv_band[k];
    acc[0] += std::max(0.0f, 1.0f - r * r);
  }
  double score = 0;
  for (float v : acc) score += static_cast<double>(v);
  return score;
}

bool TiltOk(const Plane& pl, const Eigen::Vector3f& up, float cos_max, float max_roll_sin) {
  return pl.normal.dot(up) >= cos_max && std::abs(pl.normal.x()) <= max_roll_sin;
}

}  // namespace

Status PlaneFitOptions::Validate() const {
  auto bad = [](const char* f, double v, const char* rule) {
    return InvalidArgument(fmt::format("PlaneFitOptions::{} = {}; must be {}", f, v, rule));
  };
  if (subsample_step < 1) return bad("subsample_step", subsample_step, ">= 1");
  if (ransac_iterations < 1) return bad("ransac_iterations", ransac_iterations, ">= 1");
  if (pso_particles < 4) return bad("pso_particles", pso_particles, ">= 4");
  if (pso_iterations < 1) return bad("pso_iterations", pso_iterations, ">= 1");
  if (!(inlier_t0_m > 0)) return bad("inlier_t0_m", inlier_t0_m, "> 0");
  if (!(inlier_k_per_m >= 0)) return bad("inlier_k_per_m", inlier_k_per_m, ">= 0");
  if (refine_rounds < 0) return bad("refine_rounds", refine_rounds, ">= 0");
  if (max_planes < 1 || max_planes > 64) return bad("max_planes", max_planes, "in [1, 64]");
  if (!(min_plane_fraction > 0 && min_plane_fraction <= 1))
    return bad("min_plane_fraction", min_plane_fraction, "in (0, 1]");
  if (!(max_range_m > 0)) return bad("max_range_m", max_range_m, "> 0");
  if (!(max_tilt_deg > 0 && max_tilt_deg <= 90)) return bad("max_tilt_deg", max_tilt_deg, "in (0, 90]");
  if (!(max_roll_deg > 0 && max_roll_deg <= 90)) return bad("max_roll_deg", max_roll_deg, "in (0, 90]");
  if (!(min_support_area_m2 >= 0)) return bad("min_support_area_m2", min_support_area_m2, ">= 0");
  if (!(min_support_coverage >= 0 && min_support_coverage <= 1))
    return bad("min_support_coverage", min_support_coverage, "in [0, 1]");
  if (!(max_support_distance_m > 0))
    return bad("max_support_distance_m", max_support_distance_m, "> 0");
  if (up && !(up->allFinite() && up->norm() > 1e-6f))
    return InvalidArgument("PlaneFitOptions::up must be a finite non-zero vector");
  return Status::Ok();
}

PlaneFrame MakePlaneFrame(const Plane& plane) {
  PlaneFrame f;
  const Eigen::Vector3f n = plane.normal;
  Eigen::Vector3f ax = Eigen::Vector3f::UnitX() - n * n.x();
  if (ax.norm() < 1e-3f) ax = Eigen::Vector3f::UnitZ() - n * n.z();
  ax.normalize();
  const Eigen::Vector3f ay = n.cross(ax);
  f.rotation.row(0) = ax.transpose();
  f.rotation.row(1) = ay.transpose();
  f.rotation.row(2) = n.transpose();
  // Origin: the centroid projected onto the plane, so plane-frame z equals Height().
  f.origin = plane.centroid - n * plane.Height(plane.centroid);
  return f;
}

bool InsideHull(const std::vector<Eigen::Vector2f>& hull, const Eigen::Vector2f& q, float margin_m) {
  if (hull.size() < 3 || !q.allFinite()) return false;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2f a = hull[i];
    const Eigen::Vector2f e = hull[(i + 1) % hull.size()] - a;
    const float len = e.norm();
    if (len <= 0) continue;
    // Counter-clockwise hull: inside is to the left of every edge.
    const float side = (e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x())) / len;
    if (side < -margin_m) return false;
  }
  return true;
}

std::optional<Plane> FitPlaneLeastSquares(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() < 3) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p.cast<double>();
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d q = p.cast<double>() - mean;
    scatter += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
  if (es.info() != Eigen::Success || !(es.eigenvalues()(1) > 1e-12)) return std::nullopt;
  Eigen::Vector3d n = es.eigenvectors().col(0);
  double d = -n.dot(mean);
  if (d < 0) {
    n = -n;
    d = -d;
  }
  Plane p;
  p.normal = n.cast<float>();
  p.d = static_cast<float>(d);
  p.centroid = mean.cast<float>();
  p.inliers = points.size();
  return p;
}

std::vector<std::uint8_t> PlaneInlierMask(const PlaneFitOptions& o, const Plane& plane,
                                          const OrganizedCloud& cloud) {
  std::vector<std::uint8_t> mask(cloud.size(), 0);
  const float max_z = static_cast<float>(o.max_range_m);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!(p.z() > 0 && p.z() < max_z)) continue;  // false for NaN.
    mask[i] = std::abs(plane.Height(p)) < InlierBand(o, p.z()) ? 1 : 0;
  }
  return mask;
}

namespace {

// Hypothesis search over the active sample points: RANSAC or PSO. Returns the best plane and
// the number of hypotheses scored.
std::optional<Plane> Search(const PlaneFitOptions& o, const Sample& s,
                            const std::vector<int>& active, const ScoreSet& score_set,
                            const Eigen::Vector3f& up, float cos_max, float roll, Rng& rng,
                            int& hypotheses) {
  const std::uint64_t n = active.size();
  if (n < 3) return std::nullopt;
  auto random_plane = [&]() -> std::optional<Plane> {
    for (int tries = 0; tries < 20; ++tries) {
      const auto a = static_cast<std::size_t>(active[rng.UniformInt(n)]);
      const auto b = static_cast<std::size_t>(active[rng.UniformInt(n)]);
      const auto c = static_cast<std::size_t>(active[rng.UniformInt(n)]);
      auto pl = PlaneFrom3(s.P(a), s.P(b), s.P(c));
      if (pl && TiltOk(*pl, up, cos_max, roll)) return pl;
    }
    return std::nullopt;
  };
  std::optional<Plane> best;
  double best_score = 0;
  if (o.method == PlaneFitMethod::kRansac) {
    int needed = o.ransac_iterations;
    for (int it = 0; it < needed && it < o.ransac_iterations; ++it) {
      auto pl = random_plane();
      if (!pl) continue;
      ++hypotheses;
      const double sc = Score(*pl, score_set);
      if (sc > best_score) {
        best_score = sc;
        best = pl;
        // Adaptive stopping (Hartley & Zisserman eq. 4.18) at 99.9 % confidence, with the
        // soft score as the inlier-ratio estimate.
        const double w = std::clamp(sc / static_cast<double>(score_set.x.size()), 1e-3, 0.999);
        const double k = std::log(1 - 0.999) / std::log(1 - w * w * w);
        needed = std::max(30, static_cast<int>(std::ceil(k)));
      }
    }
    return best;
  }
  // PSO over (theta, phi, d): inertia 0.72, cognitive/social 1.49 (Clerc & Kennedy 2002).
  struct Particle {
    Eigen::Vector3d x, v, best_x;
    double best = -1;
  };
  auto to_params = [](const Plane& p) {
    return Eigen::Vector3d(std::acos(std::clamp(static_cast<double>(p.normal.z()), -1.0, 1.0)),
                           std::atan2(static_cast<double>(p.normal.y()), static_cast<double>(p.normal.x())),
                           static_cast<double>(p.d));
  };
  auto fitness = [&](const Eigen::Vector3d& x) {
    const Plane pl = FromAngles(x[0], x[1], x[2]);
    ++hypotheses;
    if (!TiltOk(pl, up, cos_max, roll) || x[2] <= 0) return 0.0;
    return Score(pl, score_set);
  };
  std::vector<Particle> swarm;
  Eigen::Vector3d gbest = Eigen::Vector3d::Zero();
  double gscore = -1;
  for (int i = 0; i < o.pso_particles; ++i) {
    auto pl = random_plane();
    if (!pl) continue;
    Particle p;
    p.x = to_params(*pl);
    p.v = Eigen::Vector3d(rng.Normal(0, 0.05), rng.Normal(0, 0.05), rng.Normal(0, 0.02));
    p.best_x = p.x;
    p.best = fitness(p.x);
    if (p.best > gscore) {
      gscore = p.best;
      gbest = p.x;
    }
    swarm.push_back(p);
  }
  if (swarm.empty()) return std::nullopt;
  for (int it = 0; it < o.pso_iterations; ++it) {
    for (auto& p : swarm) {
      for (int k = 0; k < 3; ++k) {
        p.v[k] = 0.72 * p.v[k] + 1.49 * rng.Uniform() * (p.best_x[k] - p.x[k]) +
                 1.49 * rng.Uniform() * (gbest[k] - p.x[k]);
      }
      p.x += p.v;
      const double f = fitness(p.x);
      if (f > p.best) {
        p.best = f;
        p.best_x = p.x;
      }
      if (f > gscore) {
        gscore = f;
        gbest = p.x;
      }
    }
  }
  if (gscore <= 0) return std::nullopt;
  return FromAngles(gbest[0], gbest[1], gbest[2]);
}

}  // namespace


namespace {

// Total-least-squares refits (normal = eigenvector of the smallest eigenvalue of the scatter) on
// the active sample points within the plane's band; the last round only counts. Returns the
// plane with the sample inlier count and the sum of z^3 over those inliers (for the coverage).
struct SampleFit {
  Plane plane;
  std::size_t inliers = 0;
  double footprint = 0;
};

SampleFit RefineOnSample(const PlaneFitOptions& o, Plane plane, const Sample& s,
                         const std::vector<int>& active) {
  SampleFit out;
  for (int round = 0; round <= o.refine_rounds; ++round) {
    const float nx = plane.normal.x(), ny = plane.normal.y(), nz = plane.normal.z(), d = plane.d;
    double sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0, foot = 0;
    std::size_t n = 0;
    for (int i : active) {
      const auto k = static_cast<std::size_t>(i);
      const float h = nx * s.x[k] + ny * s.y[k] + nz * s.z[k] + d;
      if (!(std::abs(h) < s.band[k])) continue;
      const double x = s.x[k], y = s.y[k], z = s.z[k];
      sx += x, sy += y, sz += z;
      xx += x * x, xy += x * y, xz += x * z, yy += y * y, yz += y * z, zz += z * z;
      foot += z * z * z;
      ++n;
    }
    if (n < 3) break;
    out.inliers = n;
    out.footprint = foot;
    const double inv = 1.0 / static_cast<double>(n);
    const Eigen::Vector3d mean(sx * inv, sy * inv, sz * inv);
    plane.centroid = mean.cast<float>();
    if (round == o.refine_rounds) break;
    Eigen::Matrix3d outer;
    outer << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    const Eigen::Matrix3d scatter = outer - static_cast<double>(n) * mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
    if (es.info() != Eigen::Success) break;
    Eigen::Vector3d nrm = es.eigenvectors().col(0);
    double dd = -nrm.dot(mean);
    if (dd < 0) {
      nrm = -nrm;
      dd = -dd;
    }
    plane.normal = nrm.cast<float>();
    plane.d = static_cast<float>(dd);
  }
  out.plane = plane;
  return out;
}

// Whether a plane qualifies as the support; `why` says why not (empty for a tilted plane).
bool SupportOk(const PlaneFitOptions& o, const Plane& pl, std::size_t i, const Eigen::Vector3f& up,
               float cos_max, float roll, std::string* why) {
  if (!TiltOk(pl, up, cos_max, roll)) return false;
  if (pl.d > o.max_support_distance_m) {
    *why = fmt::format("plane {} is {:.2f} m from the camera (max_support_distance_m {})", i, pl.d,
                       o.max_support_distance_m);
    return false;
  }
  if (pl.area_m2 < o.min_support_area_m2) {
    *why = fmt::format("plane {} covers {:.3f} m^2 (min_support_area_m2 {})", i, pl.area_m2,
                       o.min_support_area_m2);
    return false;
  }
  if (pl.coverage < o.min_support_coverage) {
    *why = fmt::format("plane {} is sparse: inliers cover {:.0f} % of its hull (min_support_coverage {})",
                       i, 100 * pl.coverage, o.min_support_coverage);
    return false;
  }
  return true;
}

}  // namespace

namespace internal {

void ChooseSupport(const PlaneFitOptions& o, SampleStage& st) {
  PlaneFitResult& result = st.result;
  std::string why;
  result.supporting.reset();
  for (std::size_t i = 0; i < result.planes.size(); ++i) {
    const Plane& pl = result.planes[i];
    if (!SupportOk(o, pl, i, st.up, st.cos_max, st.roll, &why)) continue;
    if (!result.supporting ||
        pl.inliers > result.planes[static_cast<std::size_t>(*result.supporting)].inliers)
      result.supporting = static_cast<int>(i);
  }
  result.summary.why_no_support.clear();
  if (!result.supporting) {
    result.summary.why_no_support =
        result.planes.empty()
            ? fmt::format("no plane within {} deg of up has {:.0f} % of the points",
                          o.max_tilt_deg, 100 * o.min_plane_fraction)
            : (why.empty() ? "no plane is roughly horizontal" : why);
  }
}

namespace {

// One point of ClassifyRow, scalar (the tail of a row, and the whole row without SSE2).
inline void ClassifyPoint(const std::array<std::array<float, 4>, kMaxPassPlanes>& coef, std::size_t planes,
                          const Eigen::Vector3f& p, float max_z, float t0, float tk, const BandSpec& band,
                          std::int8_t& label, std::uint8_t& in_band, PassAccumulator& acc) {
  const float z = p.z();
  label = -1;
  in_band = 0;
  if (!(z > 0 && z < max_z)) return;  // false for NaN.
  ++acc.valid;
  const float t = t0 + tk * z * z;
  for (std::size_t k = 0; k < planes; ++k) {
    const float hk = coef[k][0] * p.x() + coef[k][1] * p.y() + coef[k][2] * z + coef[k][3];
    if (!(std::abs(hk) < t)) continue;
    label = static_cast<std::int8_t>(k);
    ++acc.count[k];
    acc.sq[k] += static_cast<double>(hk) * hk;
    acc.foot[k] += static_cast<double>(z) * z * z;
    break;
  }
  if (band.plane >= 0) {
    const auto& c = coef[static_cast<std::size_t>(band.plane)];
    const float hb = c[0] * p.x() + c[1] * p.y() + c[2] * z + c[3];
    in_band = hb > band.band0 + band.band_k * z * z && hb < band.max_h ? 1 : 0;
  }
}

}  // namespace

void ClassifyRow(const std::array<std::array<float, 4>, kMaxPassPlanes>& coef, std::size_t planes,
                 const Eigen::Vector3f* points, int w, float max_z, float t0, float tk,
                 const BandSpec& band, std::int8_t* labels, std::uint8_t* band_mask,
                 PassAccumulator& acc) {
  int x = 0;
#if defined(__SSE2__)
  // Four points (12 floats, three loads) at a time, deinterleaved into x, y and z lanes.
  const float* f = points->data();
  const __m128 zero = _mm_setzero_ps(), vmax = _mm_set1_ps(max_z), vt0 = _mm_set1_ps(t0),
               vtk = _mm_set1_ps(tk);
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  const bool has_band = band.plane >= 0;
  const auto bp = static_cast<std::size_t>(has_band ? band.plane : 0);
  const __m128 b0 = _mm_set1_ps(band.band0), bk = _mm_set1_ps(band.band_k), bmax = _mm_set1_ps(band.max_h);
  __m128i valid4 = _mm_setzero_si128();
  __m128i count4[kMaxPassPlanes];
  __m128 sq4[kMaxPassPlanes], foot4[kMaxPassPlanes];
  for (std::size_t k = 0; k < planes; ++k) {
    count4[k] = _mm_setzero_si128();
    sq4[k] = foot4[k] = zero;
  }
  for (; x + 4 <= w; x += 4) {
    const float* q = f + 3 * static_cast<std::size_t>(x);
    const __m128 a = _mm_loadu_ps(q), b = _mm_loadu_ps(q + 4), c = _mm_loadu_ps(q + 8);
    // a = x0 y0 z0 x1, b = y1 z1 x2 y2, c = z2 x3 y3 z3.
    const __m128 px = _mm_shuffle_ps(a, _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 1, 2, 2)), _MM_SHUFFLE(2, 0, 3, 0));
    const __m128 py = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 1, 1)),
                                     _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 2, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0));
    const __m128 pz = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 1, 2, 2)),
                                     _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 3, 0, 0)), _MM_SHUFFLE(2, 0, 2, 0));
    const __m128 valid = _mm_and_ps(_mm_cmpgt_ps(pz, zero), _mm_cmplt_ps(pz, vmax));  // NaN: false.
    valid4 = _mm_sub_epi32(valid4, _mm_castps_si128(valid));
    const __m128 zz = _mm_mul_ps(pz, pz);
    const __m128 t = _mm_add_ps(vt0, _mm_mul_ps(vtk, zz));
    const __m128 zzz = _mm_mul_ps(zz, pz);
    __m128 open = valid;  // in range and not yet claimed by a plane.
    __m128i label = _mm_set1_epi32(-1);
    __m128 hb = zero;
    for (std::size_t k = 0; k < planes; ++k) {
      const auto& ck = coef[k];
      const __m128 hk = _mm_add_ps(
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(ck[0]), px), _mm_mul_ps(_mm_set1_ps(ck[1]), py)),
                     _mm_mul_ps(_mm_set1_ps(ck[2]), pz)),
          _mm_set1_ps(ck[3]));
      if (k == bp) hb = hk;
      const __m128 in = _mm_and_ps(open, _mm_cmplt_ps(_mm_and_ps(hk, abs_mask), t));
      open = _mm_andnot_ps(in, open);
      const __m128i ini = _mm_castps_si128(in);
      label = _mm_or_si128(_mm_and_si128(ini, _mm_set1_epi32(static_cast<int>(k))), _mm_andnot_si128(ini, label));
      count4[k] = _mm_sub_epi32(count4[k], ini);
      sq4[k] = _mm_add_ps(sq4[k], _mm_and_ps(in, _mm_mul_ps(hk, hk)));
      foot4[k] = _mm_add_ps(foot4[k], _mm_and_ps(in, zzz));
    }
    const __m128i l16 = _mm_packs_epi32(label, label);
    const int l8 = _mm_cvtsi128_si32(_mm_packs_epi16(l16, l16));
    std::memcpy(labels + x, &l8, 4);
    int m8 = 0;
    if (has_band) {
      const __m128 lo = _mm_add_ps(b0, _mm_mul_ps(bk, zz));
      const __m128 inb = _mm_and_ps(valid, _mm_and_ps(_mm_cmpgt_ps(hb, lo), _mm_cmplt_ps(hb, bmax)));
      const __m128i one = _mm_and_si128(_mm_castps_si128(inb), _mm_set1_epi32(1));
      const __m128i o16 = _mm_packs_epi32(one, one);
      m8 = _mm_cvtsi128_si32(_mm_packus_epi16(o16, o16));
    }
    std::memcpy(band_mask + x, &m8, 4);
  }
  auto lanes_i = [](__m128i v) {
    alignas(16) std::int32_t l[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(l), v);
    return static_cast<std::size_t>(l[0]) + static_cast<std::size_t>(l[1]) + static_cast<std::size_t>(l[2]) +
           static_cast<std::size_t>(l[3]);
  };
  auto lanes_f = [](__m128 v) {
    alignas(16) float l[4];
    _mm_store_ps(l, v);
    return static_cast<double>(l[0]) + l[1] + l[2] + l[3];
  };
  acc.valid += lanes_i(valid4);
  for (std::size_t k = 0; k < planes; ++k) {
    acc.count[k] += lanes_i(count4[k]);
    acc.sq[k] += lanes_f(sq4[k]);
    acc.foot[k] += lanes_f(foot4[k]);
  }
#endif
  for (; x < w; ++x)
    ClassifyPoint(coef, planes, points[x], max_z, t0, tk, band, labels[x], band_mask[x], acc);
}

void FinishStats(SampleStage& st, const PassTotals& totals) {
  PlaneFitResult& result = st.result;
  result.summary.valid_points = totals.valid;
  for (std::size_t k = 0; k < result.planes.size(); ++k) {
    Plane& pl = result.planes[k];
    pl.inliers = totals.count[k];
    pl.rms_residual_m = totals.count[k] > 0 ? std::sqrt(totals.sq[k] / static_cast<double>(totals.count[k])) : 0.0;
    pl.coverage = pl.area_m2 > 0 && pl.d > 0
                      ? totals.foot[k] / (static_cast<double>(st.focal) * st.focal * pl.d) / pl.area_m2
                      : 0.0;
  }
}

Result<SampleStage> FitPlanesOnSample(const PlaneFitOptions& o, const OrganizedCloud& cloud) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  CURIO_RETURN_IF_ERROR(RequireOrganized(cloud, "cloud"));
  SampleStage st;
  PlaneFitResult& result = st.result;
  Rng rng(o.seed);
  st.up = o.up ? o.up->normalized() : Eigen::Vector3f(0, -1, 0);
  st.cos_max = static_cast<float>(std::cos(o.max_tilt_deg * std::numbers::pi / 180));
  st.roll = o.up ? 1.0f : static_cast<float>(std::sin(o.max_roll_deg * std::numbers::pi / 180));
  const Eigen::Vector3f up = st.up;
  const float cos_max = st.cos_max, roll = st.roll;
  const float max_z = static_cast<float>(o.max_range_m);
  st.focal = EstimateFocalLength(cloud);
  const float focal = st.focal;
  const float t0 = static_cast<float>(o.inlier_t0_m), tk = static_cast<float>(o.inlier_k_per_m);

  // Subsample on a grid (every step-th pixel in x and y).
  Sample s;
  const int step = o.subsample_step;
  s.grid_w = (cloud.width + step - 1) / step;
  s.grid_h = (cloud.height + step - 1) / step;
  const std::size_t cells = static_cast<std::size_t>(s.grid_w) * static_cast<std::size_t>(s.grid_h);
  std::vector<int> sample_of_cell(cells, -1);
  for (auto* v : {&s.x, &s.y, &s.z, &s.band}) v->reserve(cells);
  s.cell.reserve(cells);
  for (int y = 0; y < cloud.height; y += step)
    for (int x = 0; x < cloud.width; x += step) {
      const Eigen::Vector3f& p = cloud.points[cloud.Index(x, y)];
      if (!(p.z() > 0 && p.z() < max_z)) continue;  // false for NaN.
      const int cell = (y / step) * s.grid_w + x / step;
      sample_of_cell[static_cast<std::size_t>(cell)] = static_cast<int>(s.size());
      s.x.push_back(p.x());
      s.y.push_back(p.y());
      s.z.push_back(p.z());
      s.band.push_back(t0 + tk * p.z() * p.z());
      s.cell.push_back(cell);
    }
  result.summary.sample_points = s.size();

  std::vector<int> active(s.size());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = static_cast<int>(i);
  const double min_sample_inliers = o.min_plane_fraction * static_cast<double>(s.size());
  const double cell_area = static_cast<double>(step) * step;  // pixels per sample point.
  constexpr std::size_t kScorePoints = 3000;
  constexpr int kMinComponentCells = 25;
  std::vector<int> is_inlier(cells, 0);
  ScoreSet score_set;
  std::string why;

  for (int plane_no = 0; plane_no < o.max_planes; ++plane_no) {
    // Score set: an evenly strided subset of the active points (deterministic).
    score_set.x.clear(), score_set.y.clear(), score_set.z.clear(), score_set.inv_band.clear();
    const std::size_t stride = std::max<std::size_t>(1, active.size() / kScorePoints);
    for (std::size_t i = 0; i < active.size(); i += stride) {
      const auto k = static_cast<std::size_t>(active[i]);
      score_set.x.push_back(s.x[k]);
      score_set.y.push_back(s.y[k]);
      score_set.z.push_back(s.z[k]);
      score_set.inv_band.push_back(1.0f / s.band[k]);
    }
    auto best = Search(o, s, active, score_set, up, cos_max, roll, rng, result.summary.hypotheses);
    if (!best) break;
    // Keep the sizeable 8-connected components of sample inliers (objects on a table cut it into
    // pieces): isolated coplanar points (wall/floor crossings, noise) are rejected before the
    // refit and the hull.
    std::fill(is_inlier.begin(), is_inlier.end(), 0);
    for (int i : active) {
      const auto k = static_cast<std::size_t>(i);
      if (std::abs(best->Height(s.P(k))) < s.band[k]) is_inlier[static_cast<std::size_t>(s.cell[k])] = 1;
    }
    const std::vector<int> comp = SizeableComponents(is_inlier, s.grid_w, s.grid_h,
                                                               kMinComponentCells, 0.02);
    std::vector<Eigen::Vector3f> pts;
    pts.reserve(comp.size());
    for (int g : comp) pts.push_back(s.P(static_cast<std::size_t>(sample_of_cell[static_cast<std::size_t>(g)])));
    auto ls = FitPlaneLeastSquares(pts);
    if (!ls) break;
    SampleFit fit = RefineOnSample(o, *ls, s, active);
    if (static_cast<double>(fit.inliers) < min_sample_inliers) break;
    Plane plane = fit.plane;
    plane.centroid = ls->centroid;
    // Hull of the component's points in plane coordinates. Points on a plane map to the image by
    // a homography, which keeps convex hulls, so only the extreme cells of each sample row and
    // column can be hull vertices: 4 per row/column instead of all of them.
    const PlaneFrame frame = MakePlaneFrame(plane);
    std::fill(is_inlier.begin(), is_inlier.end(), 0);
    for (int g : comp) {
      const auto k = static_cast<std::size_t>(sample_of_cell[static_cast<std::size_t>(g)]);
      if (std::abs(plane.Height(s.P(k))) < s.band[k]) is_inlier[static_cast<std::size_t>(g)] = 1;
    }
    std::vector<int> row_lo(static_cast<std::size_t>(s.grid_h), -1), row_hi(row_lo);
    std::vector<int> col_lo(static_cast<std::size_t>(s.grid_w), -1), col_hi(col_lo);
    for (int g : comp) {
      if (!is_inlier[static_cast<std::size_t>(g)]) continue;
      const auto gy = static_cast<std::size_t>(g / s.grid_w), gx = static_cast<std::size_t>(g % s.grid_w);
      if (row_lo[gy] < 0 || g < row_lo[gy]) row_lo[gy] = g;
      if (g > row_hi[gy]) row_hi[gy] = g;
      if (col_lo[gx] < 0 || g < col_lo[gx]) col_lo[gx] = g;
      if (g > col_hi[gx]) col_hi[gx] = g;
    }
    std::vector<Eigen::Vector2f> q;
    for (const auto* ends : {&row_lo, &row_hi, &col_lo, &col_hi})
      for (int g : *ends)
        if (g >= 0)
          q.push_back(frame.ToPlane(s.P(static_cast<std::size_t>(sample_of_cell[static_cast<std::size_t>(g)]))).head<2>());
    plane.hull = ConvexHull(std::move(q));
    plane.area_m2 = PolygonArea(plane.hull);
    // Estimates from the sample; the full-resolution pass below replaces them.
    plane.inliers = static_cast<std::size_t>(static_cast<double>(fit.inliers) * cell_area);
    plane.coverage = plane.area_m2 > 0 && plane.d > 0
                         ? fit.footprint * cell_area / (static_cast<double>(focal) * focal * plane.d) / plane.area_m2
                         : 0.0;
    std::vector<int> rest;
    rest.reserve(active.size());
    for (int i : active) {
      const auto k = static_cast<std::size_t>(i);
      if (!(std::abs(plane.Height(s.P(k))) < s.band[k])) rest.push_back(i);
    }
    active.swap(rest);
    result.planes.push_back(std::move(plane));
    // Planes come out largest first, so a later one would not be preferred over a support.
    if (o.stop_at_support &&
        SupportOk(o, result.planes.back(), result.planes.size() - 1, up, cos_max, roll, &why))
      break;
  }

  // The support as the subsample estimates judge it; the full-resolution pass confirms it.
  ChooseSupport(o, st);
  return st;
}

}  // namespace internal

Result<PlaneFitResult> FitPlanes(const PlaneFitOptions& o, const OrganizedCloud& cloud) {
  Timer timer;
  CURIO_ASSIGN_OR_RETURN(internal::SampleStage st, internal::FitPlanesOnSample(o, cloud));
  const internal::PassTotals totals =
      internal::ClassifyPixels(o, cloud, st, internal::BandSpec{}, [](int, const std::int8_t*, const std::uint8_t*) {});
  if (totals.valid == 0) return InvalidData("cloud has no valid points within range");
  internal::FinishStats(st, totals);
  internal::ChooseSupport(o, st);
  st.result.summary.seconds = timer.ElapsedSeconds();
  return std::move(st.result);
}

}  // namespace curio::perception3d
