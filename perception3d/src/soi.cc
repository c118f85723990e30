// SPDX-License-Identifier: MIT
// SOI extraction: height band + hull test, flying-pixel rejection, union-find clustering on the
// image grid with depth-dependent adjacency (cf. Trevor et al. 2013, organized connected
// components; tabletop_object_detector's prism-over-hull idea).
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "curio/perception3d/attention.h"
#include "grid.h"

namespace curio::perception3d {

std::vector<std::uint8_t> Soi::Mask(int width, int height) const {
  std::vector<std::uint8_t> m(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  for (int i : pixels) m[static_cast<std::size_t>(i)] = 1;
  return m;
}

Status SoiOptions::Validate() const {
  auto bad = [](const char* f, double v, const char* rule) {
    return InvalidArgument(fmt::format("SoiOptions::{} = {}; must be {}", f, v, rule));
  };
  if (!(min_height_m >= 0)) return bad("min_height_m", min_height_m, ">= 0");
  if (!(max_height_m > min_height_m)) return bad("max_height_m", max_height_m, "> min_height_m");
  if (!std::isfinite(hull_margin_m)) return bad("hull_margin_m", hull_margin_m, "finite");
  if (!(adjacency_t0_m > 0)) return bad("adjacency_t0_m", adjacency_t0_m, "> 0");
  if (!(adjacency_k_per_m >= 0)) return bad("adjacency_k_per_m", adjacency_k_per_m, ">= 0");
  if (!(flying_t0_m > 0)) return bad("flying_t0_m", flying_t0_m, "> 0");
  if (!(flying_k_per_m >= 0)) return bad("flying_k_per_m", flying_k_per_m, ">= 0");
  if (!(min_extent_m >= 0)) return bad("min_extent_m", min_extent_m, ">= 0");
  if (min_points < 1) return bad("min_points", min_points, ">= 1");
  return Status::Ok();
}

void ComputeSoiGeometry(const OrganizedCloud& cloud, const PlaneFrame& frame, Soi& soi) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector2d mean2 = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  std::size_t n = 0;
  soi.x0 = cloud.width;
  soi.y0 = cloud.height;
  soi.x1 = -1;
  soi.y1 = -1;
  std::vector<Eigen::Vector3f> q;
  q.reserve(soi.pixels.size());
  for (int i : soi.pixels) {
    const int x = i % cloud.width, y = i / cloud.width;
    soi.x0 = std::min(soi.x0, x);
    soi.x1 = std::max(soi.x1, x);
    soi.y0 = std::min(soi.y0, y);
    soi.y1 = std::max(soi.y1, y);
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    if (!p.allFinite()) continue;
    sum += p.cast<double>();
    q.push_back(frame.ToPlane(p));
    mean2 += q.back().head<2>().cast<double>();
    ++n;
  }
  if (n == 0) return;
  soi.centroid = (sum / static_cast<double>(n)).cast<float>();
  mean2 /= static_cast<double>(n);
  for (const auto& v : q) {
    const Eigen::Vector2d d = v.head<2>().cast<double>() - mean2;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  Eigen::Vector2d major = es.eigenvectors().col(1);
  if (major.x() < 0 || (major.x() == 0 && major.y() < 0)) major = -major;  // canonical sign.
  const Eigen::Vector2d minor(-major.y(), major.x());
  double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (const auto& v : q) {
    const Eigen::Vector2d d = v.head<2>().cast<double>() - mean2;
    const double c[3] = {d.dot(major), d.dot(minor), static_cast<double>(v.z())};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k]);
      hi[k] = std::max(hi[k], c[k]);
    }
  }
  // The box stands on the plane: its bottom is at height 0.
  lo[2] = std::min(lo[2], 0.0);
  const Eigen::Vector2d c2 = mean2 + major * (lo[0] + hi[0]) / 2 + minor * (lo[1] + hi[1]) / 2;
  soi.box.center = Eigen::Vector3f(static_cast<float>(c2.x()), static_cast<float>(c2.y()),
                                   static_cast<float>((lo[2] + hi[2]) / 2));
  soi.box.size = Eigen::Vector3f(static_cast<float>(hi[0] - lo[0]), static_cast<float>(hi[1] - lo[1]),
                                 static_cast<float>(hi[2] - lo[2]));
  soi.box.yaw_rad = static_cast<float>(std::atan2(major.y(), major.x()));
}

Result<std::vector<Soi>> ExtractSois(const SoiOptions& o, const PlaneFitOptions& po,
                                     const OrganizedCloud& cloud, const Plane& support) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  CURIO_RETURN_IF_ERROR(po.Validate());
  CURIO_RETURN_IF_ERROR(RequireOrganized(cloud, "cloud"));
  const int w = cloud.width, h = cloud.height;
  const std::size_t n = cloud.size();
  const PlaneFrame frame = MakePlaneFrame(support);
  const float max_z = static_cast<float>(po.max_range_m);
  const auto fly = [&](float z) { return static_cast<float>(o.flying_t0_m + o.flying_k_per_m * z * z); };
  const auto adj = [&](float z) {
    return static_cast<float>(o.adjacency_t0_m + o.adjacency_k_per_m * z * z);
  };

  // Candidates: in the height band, not flying, inside the hull.
  std::vector<int> cand(n, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = cloud.Index(x, y);
      const Eigen::Vector3f& p = cloud.points[i];
      if (!(p.z() > 0 && p.z() < max_z)) continue;
      const float ht = support.Height(p);
      if (ht < InlierBand(po, p.z()) + static_cast<float>(o.min_height_m) ||
          ht > static_cast<float>(o.max_height_m))
        continue;
      const float t = fly(p.z());
      bool flying = false;
      const int nx[4] = {x - 1, x + 1, x, x};
      const int ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4 && !flying; ++k) {
        if (nx[k] < 0 || nx[k] >= w || ny[k] < 0 || ny[k] >= h) continue;
        const float zq = cloud.points[cloud.Index(nx[k], ny[k])].z();
        if (std::isfinite(zq) && std::abs(zq - p.z()) > t) flying = true;
      }
      if (flying) continue;
      if (!InsideHull(support.hull, frame.ToPlane(p).head<2>(), static_cast<float>(o.hull_margin_m)))
        continue;
      cand[i] = 1;
    }
  }
  // Union-find over 8-neighbours with depth-dependent adjacency.
  internal::UnionFind uf(n);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      if (!cand[static_cast<std::size_t>(i)]) continue;
      const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
      const float t = adj(p.z());
      const int nb[4] = {x > 0 ? i - 1 : -1, y > 0 ? i - w : -1, (x > 0 && y > 0) ? i - w - 1 : -1,
                         (x + 1 < w && y > 0) ? i - w + 1 : -1};
      for (int j : nb) {
        if (j < 0 || !cand[static_cast<std::size_t>(j)]) continue;
        if ((cloud.points[static_cast<std::size_t>(j)] - p).norm() < t) uf.Unite(i, j);
      }
    }
  }
  std::vector<int> comp_of(n, -1);
  std::vector<Soi> sois;
  for (std::size_t i = 0; i < n; ++i) {
    if (!cand[i]) continue;
    const auto r = static_cast<std::size_t>(uf.Find(static_cast<int>(i)));
    if (uf.Size(static_cast<int>(r)) < o.min_points) continue;
    if (comp_of[r] < 0) {
      comp_of[r] = static_cast<int>(sois.size());
      sois.emplace_back();
    }
    sois[static_cast<std::size_t>(comp_of[r])].pixels.push_back(static_cast<int>(i));
  }
  std::vector<Soi> kept;
  for (auto& s : sois) {
    ComputeSoiGeometry(cloud, frame, s);
    const float extent = std::max({s.box.size.x(), s.box.size.y(), s.box.size.z()});
    if (extent < static_cast<float>(o.min_extent_m)) continue;
    s.id = static_cast<int>(kept.size());
    kept.push_back(std::move(s));
  }
  return kept;
}

}  // namespace curio::perception3d
