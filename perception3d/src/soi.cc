// SPDX-License-Identifier: MIT
// SOI extraction: height band + hull test, flying-pixel rejection, union-find clustering on the
// image grid with depth-dependent adjacency (cf. Trevor et al. 2013, organized connected
// components; tabletop_object_detector's prism-over-hull idea).
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "curio/perception3d/attention.h"
#include "grid.h"
#include "hull.h"
#include "soi_internal.h"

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
  const int w = cloud.width;
  soi.x0 = cloud.width;
  soi.y0 = cloud.height;
  soi.x1 = -1;
  soi.y1 = -1;
  // Pass 1: bounding box, centroid and the footprint's 2D scatter in plane coordinates.
  const Eigen::Vector3f ax = frame.rotation.row(0).transpose(), ay = frame.rotation.row(1).transpose();
  double sx = 0, sy = 0, sz = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
  std::size_t n = 0;
  int y = -1, row_end = 0;  // pixels ascend, so the row advances without a division.
  for (int i : soi.pixels) {
    if (i >= row_end) {
      y = i / w;
      row_end = (y + 1) * w;
    }
    const int x = i - y * w;
    soi.x0 = std::min(soi.x0, x);
    soi.x1 = std::max(soi.x1, x);
    soi.y0 = std::min(soi.y0, y);
    soi.y1 = std::max(soi.y1, y);
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    if (!p.allFinite()) continue;
    sx += p.x(), sy += p.y(), sz += p.z();
    const Eigen::Vector3f r = p - frame.origin;
    const double u = ax.dot(r), v = ay.dot(r);
    su += u, sv += v, suu += u * u, suv += u * v, svv += v * v;
    ++n;
  }
  if (n == 0) return;
  const double inv = 1.0 / static_cast<double>(n);
  soi.centroid = Eigen::Vector3f(static_cast<float>(sx * inv), static_cast<float>(sy * inv),
                                 static_cast<float>(sz * inv));
  const Eigen::Vector2d mean2(su * inv, sv * inv);
  Eigen::Matrix2d cov;
  cov << suu - su * mean2.x(), suv - su * mean2.y(), suv - su * mean2.y(), svv - sv * mean2.y();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  Eigen::Vector2d major = es.eigenvectors().col(1);
  if (major.x() < 0 || (major.x() == 0 && major.y() < 0)) major = -major;  // canonical sign.
  const Eigen::Vector2d minor(-major.y(), major.x());
  // Pass 2: extents along the footprint's principal axes and the height.
  double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (int i : soi.pixels) {
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    if (!p.allFinite()) continue;
    const Eigen::Vector3f q = frame.ToPlane(p);
    const Eigen::Vector2d d(static_cast<double>(q.x()) - mean2.x(), static_cast<double>(q.y()) - mean2.y());
    const double c[3] = {d.dot(major), d.dot(minor), static_cast<double>(q.z())};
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
  const internal::CandidateTest owner(o, po, support);
  const internal::CandidateParams test = owner.params();
  const float max_z = static_cast<float>(po.max_range_m);
  const Eigen::Vector3f* pts = cloud.points.data();
  std::vector<std::uint8_t> cand(cloud.size(), 0);
  std::vector<int> cand_pixels;
  for (int y = 0; y < h; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = row + static_cast<std::size_t>(x);
      const Eigen::Vector3f& p = pts[i];
      if (!(p.z() > 0 && p.z() < max_z)) continue;  // false for NaN.
      if (!test(pts, w, h, x, y, i, p, test.Height(p))) continue;
      cand[i] = 1;
      cand_pixels.push_back(static_cast<int>(i));
    }
  }
  return internal::ClusterCandidates(o, cloud, owner.frame(), cand, cand_pixels);
}

namespace internal {

std::vector<Soi> ClusterCandidates(const SoiOptions& o, const OrganizedCloud& cloud,
                                   const PlaneFrame& frame, const std::vector<std::uint8_t>& cand,
                                   const std::vector<int>& cand_pixels) {
  const int w = cloud.width;
  const std::size_t n = cloud.size();
  const Eigen::Vector3f* pts = cloud.points.data();
  const float adj0 = static_cast<float>(o.adjacency_t0_m), adj_k = static_cast<float>(o.adjacency_k_per_m);
  // Connected components in one raster pass over the candidates (8-neighbours already visited:
  // left, up-left, up, up-right) with union-find on provisional labels (Wu, Otoo & Suzuki 2009);
  // neighbours join when |p - q| < t0 + k z^2.
  // Provisional labels are read only where they were written (candidates, in raster order).
  const std::unique_ptr<int[]> label = std::make_unique_for_overwrite<int[]>(n);
  std::vector<int> parent;
  parent.reserve(cand_pixels.size() / 8 + 16);
  auto find = [&parent](int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  };
  int y = -1, row_end = 0;
  for (int i : cand_pixels) {
    if (i >= row_end) {
      y = i / w;
      row_end = (y + 1) * w;
    }
    const int x = i - y * w;
    const Eigen::Vector3f& p = pts[static_cast<std::size_t>(i)];
    const float t = adj0 + adj_k * p.z() * p.z();
    const float t2 = t * t;
    int mine = -1;
    const int nb[4] = {x > 0 ? i - 1 : -1, (x > 0 && y > 0) ? i - w - 1 : -1, y > 0 ? i - w : -1,
                       (x + 1 < w && y > 0) ? i - w + 1 : -1};
    for (int j : nb) {
      if (j < 0 || !cand[static_cast<std::size_t>(j)]) continue;
      if (!((pts[static_cast<std::size_t>(j)] - p).squaredNorm() < t2)) continue;
      if (label[static_cast<std::size_t>(j)] == mine) continue;  // already joined (common case).
      const int r = find(label[static_cast<std::size_t>(j)]);
      if (mine < 0) {
        mine = r;
      } else if (r != mine) {  // the smaller label becomes the root.
        if (r < mine) {
          parent[static_cast<std::size_t>(mine)] = r;
          mine = r;
        } else {
          parent[static_cast<std::size_t>(r)] = mine;
        }
      }
    }
    if (mine < 0) {
      mine = static_cast<int>(parent.size());
      parent.push_back(mine);
    }
    label[static_cast<std::size_t>(i)] = mine;
  }
  std::vector<int> size(parent.size(), 0);
  for (int i : cand_pixels) {
    const int r = find(label[static_cast<std::size_t>(i)]);
    label[static_cast<std::size_t>(i)] = r;
    ++size[static_cast<std::size_t>(r)];
  }
  // SOIs in raster order of their first pixel; pixels ascending.
  std::vector<int> soi_of(parent.size(), -1);
  std::vector<Soi> sois;
  for (int i : cand_pixels) {
    const auto r = static_cast<std::size_t>(label[static_cast<std::size_t>(i)]);
    if (size[r] < o.min_points) continue;
    if (soi_of[r] < 0) {
      soi_of[r] = static_cast<int>(sois.size());
      sois.emplace_back();
      sois.back().pixels.reserve(static_cast<std::size_t>(size[r]));
    }
    sois[static_cast<std::size_t>(soi_of[r])].pixels.push_back(i);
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

}  // namespace internal
}  // namespace curio::perception3d
