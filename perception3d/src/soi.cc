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
  // Pass 1 over the pixels: image box, centroid, and the plane coordinates (u, v, h) of every
  // valid point, kept contiguously (a per-thread buffer, reused) so that pass 2 vectorises.
  thread_local std::vector<float> plane_uvh;
  plane_uvh.resize(3 * soi.pixels.size());
  float* const us = plane_uvh.data();
  float* const vs = us + soi.pixels.size();
  float* const hs = vs + soi.pixels.size();
  const Eigen::Matrix3f& rot = frame.rotation;
  const float r00 = rot(0, 0), r01 = rot(0, 1), r02 = rot(0, 2), r10 = rot(1, 0), r11 = rot(1, 1),
              r12 = rot(1, 2), r20 = rot(2, 0), r21 = rot(2, 1), r22 = rot(2, 2);
  const float ox = frame.origin.x(), oy = frame.origin.y(), oz = frame.origin.z();
  double sx = 0, sy = 0, sz = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
  std::size_t n = 0;
  int y = -1, row_end = 0;  // pixels ascend, so the row advances without a division.
  for (int i : soi.pixels) {
    if (i >= row_end) {
      y = i / w;
      row_end = (y + 1) * w;
      soi.y0 = std::min(soi.y0, y);
      soi.y1 = y;
      soi.x0 = std::min(soi.x0, i - y * w);  // the row's first pixel.
    }
    soi.x1 = std::max(soi.x1, i - y * w);
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    if (!p.allFinite()) continue;
    sx += p.x(), sy += p.y(), sz += p.z();
    const float rx = p.x() - ox, ry = p.y() - oy, rz = p.z() - oz;
    const float u = r00 * rx + r01 * ry + r02 * rz, v = r10 * rx + r11 * ry + r12 * rz;
    us[n] = u;
    vs[n] = v;
    hs[n] = r20 * rx + r21 * ry + r22 * rz;
    const double ud = u, vd = v;
    su += ud, sv += vd, suu += ud * ud, suv += ud * vd, svv += vd * vd;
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
  // Pass 2: extents along the footprint's principal axes and the height (branch-free min/max
  // over the contiguous coordinates).
  const float mu = static_cast<float>(mean2.x()), mv = static_cast<float>(mean2.y());
  const float ma = static_cast<float>(major.x()), mb = static_cast<float>(major.y());
  float lo0 = 1e9f, lo1 = 1e9f, lo2 = 1e9f, hi0 = -1e9f, hi1 = -1e9f, hi2 = -1e9f;
  for (std::size_t k = 0; k < n; ++k) {
    const float du = us[k] - mu, dv = vs[k] - mv;
    const float c0 = du * ma + dv * mb, c1 = dv * ma - du * mb, c2 = hs[k];
    lo0 = c0 < lo0 ? c0 : lo0, hi0 = c0 > hi0 ? c0 : hi0;
    lo1 = c1 < lo1 ? c1 : lo1, hi1 = c1 > hi1 ? c1 : hi1;
    lo2 = c2 < lo2 ? c2 : lo2, hi2 = c2 > hi2 ? c2 : hi2;
  }
  const double lo[3] = {lo0, lo1, std::min(static_cast<double>(lo2), 0.0)};  // the box stands on the plane.
  const double hi[3] = {hi0, hi1, hi2};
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
  internal::Candidates cand(cloud.size());
  Eigen::Vector2f uv;
  for (int y = 0; y < h; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = row + static_cast<std::size_t>(x);
      const Eigen::Vector3f& p = pts[i];
      if (!(p.z() > 0 && p.z() < max_z)) continue;  // false for NaN.
      const float ht = test.Height(p);
      if (!test(pts, w, h, x, y, i, p, ht, uv)) continue;
      cand.Add(i, uv, ht, p.z());
    }
  }
  return internal::ClusterCandidates(o, cloud, owner.frame(), cand);
}

namespace internal {

std::vector<Soi> ClusterCandidates(const SoiOptions& o, const OrganizedCloud& cloud,
                                   const PlaneFrame& frame, const Candidates& cand) {
  const int w = cloud.width;
  const std::size_t nc = cand.size();
  const std::vector<std::uint8_t>& is_cand = cand.mask();
  const std::vector<int>& pixels = cand.pixels();
  const Candidates::Point* pt = cand.points().data();
  const float adj0 = static_cast<float>(o.adjacency_t0_m), adj_k = static_cast<float>(o.adjacency_k_per_m);
  // Connected components in one raster pass over the candidates (8-neighbours already visited:
  // left, up-left, up, up-right) with union-find on provisional labels (Wu, Otoo & Suzuki 2009);
  // neighbours join when |p - q| < t0 + k z^2 (distances in plane coordinates: a rotation).
  std::vector<int> label(nc);  // per candidate.
  std::vector<int> parent;
  parent.reserve(nc / 8 + 16);
  auto find = [&parent](int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  };
  int y = -1, row_end = 0;
  for (std::size_t k = 0; k < nc; ++k) {
    const int i = pixels[k];
    if (i >= row_end) {
      y = i / w;
      row_end = (y + 1) * w;
    }
    const int x = i - y * w;
    const Candidates::Point& p = pt[k];
    const float t = adj0 + adj_k * p.z * p.z;
    const float t2 = t * t;
    int mine = -1;
    const int nb[4] = {x > 0 ? i - 1 : -1, (x > 0 && y > 0) ? i - w - 1 : -1, y > 0 ? i - w : -1,
                       (x + 1 < w && y > 0) ? i - w + 1 : -1};
    for (int j : nb) {
      if (j < 0 || !is_cand[static_cast<std::size_t>(j)]) continue;
      const auto kj = static_cast<std::size_t>(cand.number(static_cast<std::size_t>(j)));
      // A neighbour already in this pixel's set needs no distance test (joining is idempotent):
      // inside a blob only the left neighbour is tested, the row above carries the same label.
      if (label[kj] == mine) continue;
      const Candidates::Point& q = pt[kj];
      const float du = q.u - p.u, dv = q.v - p.v, dh = q.h - p.h;
      if (!(du * du + dv * dv + dh * dh < t2)) continue;
      const int r = find(label[kj]);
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
    label[k] = mine;
  }
  // Flatten: parents have smaller labels, so one ascending sweep maps every label to its root.
  for (std::size_t k = 0; k < parent.size(); ++k)
    parent[k] = parent[static_cast<std::size_t>(parent[k])];
  std::vector<int> size(parent.size(), 0);
  for (std::size_t k = 0; k < nc; ++k) ++size[static_cast<std::size_t>(parent[static_cast<std::size_t>(label[k])])];
  // SOIs in raster order of their first pixel; pixels ascending. Per SOI, sums over its points
  // in plane coordinates: image box, mean and footprint scatter (pass 1), then the extents along
  // the footprint's principal axes (pass 2), both over the candidates in order.
  struct Acc {
    double su = 0, sv = 0, sh = 0, suu = 0, suv = 0, svv = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    float mu = 0, mv = 0, ma = 1, mb = 0;
    float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
  };
  std::vector<int> soi_of(parent.size(), -1);
  std::vector<Soi> sois;
  std::vector<Acc> acc;
  y = -1, row_end = 0;
  for (std::size_t k = 0; k < nc; ++k) {
    const int i = pixels[k];
    if (i >= row_end) {
      y = i / w;
      row_end = (y + 1) * w;
    }
    const auto r = static_cast<std::size_t>(parent[static_cast<std::size_t>(label[k])]);
    if (size[r] < o.min_points) {
      label[k] = -1;
      continue;
    }
    const int x = i - y * w;
    if (soi_of[r] < 0) {
      soi_of[r] = static_cast<int>(sois.size());
      sois.emplace_back();
      sois.back().pixels.reserve(static_cast<std::size_t>(size[r]));
      acc.push_back({});
      acc.back().x0 = acc.back().x1 = x;
      acc.back().y0 = y;
    }
    const auto s = static_cast<std::size_t>(soi_of[r]);
    label[k] = soi_of[r];
    sois[s].pixels.push_back(i);
    Acc& a = acc[s];
    a.x0 = std::min(a.x0, x), a.x1 = std::max(a.x1, x), a.y1 = y;
    const double u = pt[k].u, v = pt[k].v;
    a.su += u, a.sv += v, a.sh += pt[k].h, a.suu += u * u, a.suv += u * v, a.svv += v * v;
  }
  for (std::size_t s = 0; s < sois.size(); ++s) {
    Acc& a = acc[s];
    const double inv = 1.0 / static_cast<double>(sois[s].pixels.size());
    const Eigen::Vector2d mean2(a.su * inv, a.sv * inv);
    Eigen::Matrix2d cov;
    cov << a.suu - a.su * mean2.x(), a.suv - a.su * mean2.y(), a.suv - a.su * mean2.y(),
        a.svv - a.sv * mean2.y();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    Eigen::Vector2d major = es.eigenvectors().col(1);
    if (major.x() < 0 || (major.x() == 0 && major.y() < 0)) major = -major;  // canonical sign.
    a.mu = static_cast<float>(mean2.x()), a.mv = static_cast<float>(mean2.y());
    a.ma = static_cast<float>(major.x()), a.mb = static_cast<float>(major.y());
    // The centroid: the mean in plane coordinates, back in the camera frame.
    sois[s].centroid = frame.ToCamera(Eigen::Vector3f(a.mu, a.mv, static_cast<float>(a.sh * inv)));
  }
  for (std::size_t s = 0; s < sois.size(); ++s) {  // per SOI: the extremes stay in registers.
    Acc& a = acc[s];
    const float mu = a.mu, mv = a.mv, ma = a.ma, mb = a.mb;
    float lo0 = a.lo[0], lo1 = a.lo[1], lo2 = a.lo[2], hi0 = a.hi[0], hi1 = a.hi[1], hi2 = a.hi[2];
    for (int i : sois[s].pixels) {
      const Candidates::Point& q = pt[cand.number(static_cast<std::size_t>(i))];
      const float du = q.u - mu, dv = q.v - mv;
      const float c0 = du * ma + dv * mb, c1 = dv * ma - du * mb;
      lo0 = std::min(lo0, c0), hi0 = std::max(hi0, c0);
      lo1 = std::min(lo1, c1), hi1 = std::max(hi1, c1);
      lo2 = std::min(lo2, q.h), hi2 = std::max(hi2, q.h);
    }
    a.lo[0] = lo0, a.lo[1] = lo1, a.lo[2] = lo2, a.hi[0] = hi0, a.hi[1] = hi1, a.hi[2] = hi2;
  }
  std::vector<Soi> kept;
  for (std::size_t s = 0; s < sois.size(); ++s) {
    const Acc& a = acc[s];
    Soi& soi = sois[s];
    soi.x0 = a.x0, soi.y0 = a.y0, soi.x1 = a.x1, soi.y1 = a.y1;
    const double lo[3] = {a.lo[0], a.lo[1], std::min(static_cast<double>(a.lo[2]), 0.0)};  // stands on the plane.
    const double hi[3] = {a.hi[0], a.hi[1], a.hi[2]};
    const Eigen::Vector2d major(a.ma, a.mb), minor(-a.mb, a.ma), mean2(a.mu, a.mv);
    const Eigen::Vector2d c2 = mean2 + major * (lo[0] + hi[0]) / 2 + minor * (lo[1] + hi[1]) / 2;
    soi.box.center = Eigen::Vector3f(static_cast<float>(c2.x()), static_cast<float>(c2.y()),
                                     static_cast<float>((lo[2] + hi[2]) / 2));
    soi.box.size = Eigen::Vector3f(static_cast<float>(hi[0] - lo[0]), static_cast<float>(hi[1] - lo[1]),
                                   static_cast<float>(hi[2] - lo[2]));
    soi.box.yaw_rad = static_cast<float>(std::atan2(a.mb, a.ma));
    const float extent = std::max({soi.box.size.x(), soi.box.size.y(), soi.box.size.z()});
    if (extent < static_cast<float>(o.min_extent_m)) continue;
    soi.id = static_cast<int>(kept.size());
    kept.push_back(std::move(soi));
  }
  return kept;
}

}  // namespace internal
}  // namespace curio::perception3d
