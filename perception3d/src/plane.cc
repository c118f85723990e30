// SPDX-License-Identifier: MIT
// Plane detection: RANSAC (Fischler & Bolles 1981) or particle swarm (Zhou et al. 2011) on a
// pixel subsample, total-least-squares refinement on all inliers, supporting-plane choice.
#include "curio/perception3d/plane.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "curio/core/rng.h"
#include "curio/core/timer.h"
#include "grid.h"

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

// Andrew's monotone chain convex hull, counter-clockwise, without collinear points.
std::vector<Eigen::Vector2f> ConvexHull(std::vector<Eigen::Vector2f> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2f> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

double PolygonArea(const std::vector<Eigen::Vector2f>& h) {
  double a = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& p = h[i];
    const auto& q = h[(i + 1) % h.size()];
    a += static_cast<double>(p.x()) * q.y() - static_cast<double>(q.x()) * p.y();
  }
  return std::abs(a) / 2;
}

struct Sample {
  std::vector<Eigen::Vector3f> p;  // subsample points.
  std::vector<float> band;         // t(z) per point.
  std::vector<int> gx, gy;         // subsample grid coordinates.
  int grid_w = 0, grid_h = 0;
};

// Soft inlier score of a plane over the active sample points (truncated quadratic, MSAC-like,
// Torr & Zisserman 2000 eq. 7): sum of max(0, 1 - (h/t)^2).
double Score(const Plane& pl, const Sample& s, const std::vector<int>& active) {
  double score = 0;
  for (int i : active) {
    const std::size_t k = static_cast<std::size_t>(i);
    const float r = pl.Height(s.p[k]) / s.band[k];
    if (r > -1.0f && r < 1.0f) score += 1.0 - static_cast<double>(r * r);
  }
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
  if (max_planes < 1) return bad("max_planes", max_planes, ">= 1");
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
  if (hull.size() < 3) return false;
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

// Least-squares refit on the full-resolution inliers (in the largest sample component's hull
// region is not required: the band test alone), accumulating the scatter in one pass.
Plane Refine(const PlaneFitOptions& o, Plane plane, const OrganizedCloud& cloud,
             const std::vector<std::uint8_t>& taken) {
  const float max_z = static_cast<float>(o.max_range_m);
  for (int round = 0; round <= o.refine_rounds; ++round) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    std::size_t n = 0;
    double sq = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (taken[i]) continue;
      const Eigen::Vector3f& p = cloud.points[i];
      if (!(p.z() > 0 && p.z() < max_z)) continue;
      const float h = plane.Height(p);
      if (std::abs(h) >= InlierBand(o, p.z())) continue;
      const Eigen::Vector3d q = p.cast<double>();
      sum += q;
      outer += q * q.transpose();
      sq += static_cast<double>(h) * h;
      ++n;
    }
    if (n < 3) break;
    plane.inliers = n;
    plane.rms_residual_m = std::sqrt(sq / static_cast<double>(n));
    const Eigen::Vector3d mean = sum / static_cast<double>(n);
    plane.centroid = mean.cast<float>();
    if (round == o.refine_rounds) break;
    const Eigen::Matrix3d scatter = outer - static_cast<double>(n) * mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
    if (es.info() != Eigen::Success) break;
    Eigen::Vector3d nrm = es.eigenvectors().col(0);
    double d = -nrm.dot(mean);
    if (d < 0) {
      nrm = -nrm;
      d = -d;
    }
    plane.normal = nrm.cast<float>();
    plane.d = static_cast<float>(d);
  }
  return plane;
}

// Hypothesis search over the active sample points: RANSAC or PSO. Returns the best plane and
// the number of hypotheses scored.
std::optional<Plane> Search(const PlaneFitOptions& o, const Sample& s,
                            const std::vector<int>& active, const std::vector<int>& score_set,
                            const Eigen::Vector3f& up, float cos_max, float roll, Rng& rng,
                            int& hypotheses) {
  const std::uint64_t n = active.size();
  if (n < 3) return std::nullopt;
  auto random_plane = [&]() -> std::optional<Plane> {
    for (int tries = 0; tries < 20; ++tries) {
      const auto a = static_cast<std::size_t>(active[rng.UniformInt(n)]);
      const auto b = static_cast<std::size_t>(active[rng.UniformInt(n)]);
      const auto c = static_cast<std::size_t>(active[rng.UniformInt(n)]);
      auto pl = PlaneFrom3(s.p[a], s.p[b], s.p[c]);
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
      const double sc = Score(*pl, s, score_set);
      if (sc > best_score) {
        best_score = sc;
        best = pl;
        // Adaptive stopping (Hartley & Zisserman eq. 4.18) at 99.9 % confidence, with the
        // soft score as the inlier-ratio estimate.
        const double w = std::clamp(sc / static_cast<double>(score_set.size()), 1e-3, 0.999);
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
    return Score(pl, s, score_set);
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

Result<PlaneFitResult> FitPlanes(const PlaneFitOptions& o, const OrganizedCloud& cloud) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  CURIO_RETURN_IF_ERROR(RequireOrganized(cloud, "cloud"));
  Timer timer;
  PlaneFitResult result;
  Rng rng(o.seed);
  const Eigen::Vector3f up = o.up ? o.up->normalized() : Eigen::Vector3f(0, -1, 0);
  const float cos_max = static_cast<float>(std::cos(o.max_tilt_deg * std::numbers::pi / 180));
  const float max_z = static_cast<float>(o.max_range_m);
  const float roll = o.up ? 1.0f : static_cast<float>(std::sin(o.max_roll_deg * std::numbers::pi / 180));

  const float focal = internal::EstimateFocalLength(cloud);
  // Subsample on a grid.
  Sample s;
  const int step = o.subsample_step;
  s.grid_w = (cloud.width + step - 1) / step;
  s.grid_h = (cloud.height + step - 1) / step;
  std::vector<int> grid_index(static_cast<std::size_t>(s.grid_w * s.grid_h), -1);
  std::size_t valid = 0;
  for (int y = 0; y < cloud.height; ++y)
    for (int x = 0; x < cloud.width; ++x) {
      const Eigen::Vector3f& p = cloud.points[cloud.Index(x, y)];
      if (!(p.z() > 0 && p.z() < max_z)) continue;
      ++valid;
      if (x % step != 0 || y % step != 0) continue;
      grid_index[static_cast<std::size_t>((y / step) * s.grid_w + x / step)] =
          static_cast<int>(s.p.size());
      s.p.push_back(p);
      s.band.push_back(InlierBand(o, p.z()));
      s.gx.push_back(x / step);
      s.gy.push_back(y / step);
    }
  result.summary.valid_points = valid;
  result.summary.sample_points = s.p.size();
  if (valid == 0) return InvalidData("cloud has no valid points within range");

  std::vector<int> active(s.p.size());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = static_cast<int>(i);
  std::vector<std::uint8_t> taken(cloud.size(), 0);
  const std::size_t min_inliers =
      static_cast<std::size_t>(std::ceil(o.min_plane_fraction * static_cast<double>(valid)));
  constexpr std::size_t kScorePoints = 3000;
  constexpr int kMinComponentCells = 25;

  for (int plane_no = 0; plane_no < o.max_planes; ++plane_no) {
    // Score set: an evenly strided subset of the active points (deterministic).
    std::vector<int> score_set;
    const std::size_t stride = std::max<std::size_t>(1, active.size() / kScorePoints);
    for (std::size_t i = 0; i < active.size(); i += stride) score_set.push_back(active[i]);
    auto best = Search(o, s, active, score_set, up, cos_max, roll, rng, result.summary.hypotheses);
    if (!best) break;
    // Keep the sizeable 8-connected components of sample inliers (objects on a table cut it into
    // pieces): isolated coplanar points (wall/floor crossings, noise) are rejected before the
    // refit and the hull.
    std::vector<int> is_inlier(grid_index.size(), 0);
    for (int i : active) {
      const auto k = static_cast<std::size_t>(i);
      if (std::abs(best->Height(s.p[k])) < s.band[k])
        is_inlier[static_cast<std::size_t>(s.gy[k] * s.grid_w + s.gx[k])] = 1;
    }
    const std::vector<int> comp = internal::SizeableComponents(is_inlier, s.grid_w, s.grid_h,
                                                               kMinComponentCells, 0.02);
    std::vector<Eigen::Vector3f> pts;
    for (int g : comp) pts.push_back(s.p[static_cast<std::size_t>(grid_index[static_cast<std::size_t>(g)])]);
    auto ls = FitPlaneLeastSquares(pts);
    if (!ls) break;
    Plane plane = Refine(o, *ls, cloud, taken);
    if (plane.inliers < min_inliers) break;
    // Hull of the component's points in plane coordinates.
    plane.centroid = ls->centroid;
    const PlaneFrame frame = MakePlaneFrame(plane);
    std::vector<Eigen::Vector2f> q;
    q.reserve(pts.size());
    for (const auto& p : pts) {
      if (std::abs(plane.Height(p)) < InlierBand(o, p.z())) q.push_back(frame.ToPlane(p).head<2>());
    }
    plane.hull = ConvexHull(std::move(q));
    plane.area_m2 = PolygonArea(plane.hull);
    // Remove this plane's inliers (full resolution and sample), summing their footprints.
    double footprint = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3f& p = cloud.points[i];
      if (taken[i] || !(p.z() > 0 && p.z() < max_z) || !(std::abs(plane.Height(p)) < InlierBand(o, p.z())))
        continue;
      taken[i] = 1;
      footprint += static_cast<double>(p.z()) * p.z() * p.z();
    }
    plane.coverage = plane.area_m2 > 0 && plane.d > 0
                         ? footprint / (static_cast<double>(focal) * focal * plane.d) / plane.area_m2
                         : 0.0;
    std::vector<int> rest;
    for (int i : active) {
      const auto k = static_cast<std::size_t>(i);
      if (!(std::abs(plane.Height(s.p[k])) < s.band[k])) rest.push_back(i);
    }
    active.swap(rest);
    result.planes.push_back(std::move(plane));
  }

  // Supporting plane: within the tilt of up, near enough, large enough; the most inliers wins.
  std::string why;
  for (std::size_t i = 0; i < result.planes.size(); ++i) {
    const Plane& pl = result.planes[i];
    if (!TiltOk(pl, up, cos_max, roll)) continue;
    if (pl.d > o.max_support_distance_m) {
      why = fmt::format("plane {} is {:.2f} m from the camera (max_support_distance_m {})", i, pl.d,
                        o.max_support_distance_m);
      continue;
    }
    if (pl.area_m2 < o.min_support_area_m2) {
      why = fmt::format("plane {} covers {:.3f} m^2 (min_support_area_m2 {})", i, pl.area_m2,
                        o.min_support_area_m2);
      continue;
    }
    if (pl.coverage < o.min_support_coverage) {
      why = fmt::format("plane {} is sparse: inliers cover {:.0f} % of its hull (min_support_coverage {})",
                        i, 100 * pl.coverage, o.min_support_coverage);
      continue;
    }
    if (!result.supporting ||
        pl.inliers > result.planes[static_cast<std::size_t>(*result.supporting)].inliers)
      result.supporting = static_cast<int>(i);
  }
  if (!result.supporting) {
    result.summary.why_no_support =
        result.planes.empty()
            ? fmt::format("no plane within {} deg of up has {:.0f} % of the points",
                          o.max_tilt_deg, 100 * o.min_plane_fraction)
            : (why.empty() ? "no plane is roughly horizontal" : why);
  }
  result.summary.seconds = timer.ElapsedSeconds();
  return result;
}

}  // namespace curio::perception3d
