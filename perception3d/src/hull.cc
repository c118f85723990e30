// SPDX-License-Identifier: MIT
#include "hull.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "curio/perception3d/plane.h"

namespace curio::perception3d::internal {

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

namespace {

// Half-plane a x + b y + c >= 0: the left side of a hull edge, shifted outwards by the margin
// (the same quantity InsideHull compares).
struct HalfPlane {
  double a, b, c;
  double At(const Eigen::Vector2d& q) const { return a * q.x() + b * q.y() + c; }
};

// Sutherland-Hodgman clipping of a convex polygon by one half-plane (Sutherland & Hodgman 1974).
std::vector<Eigen::Vector2d> Clip(const std::vector<Eigen::Vector2d>& poly, const HalfPlane& h) {
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
    const double sp = h.At(p), sq = h.At(q);
    if (sp >= 0) out.push_back(p);
    if ((sp >= 0) != (sq >= 0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
  }
  return out;
}

}  // namespace

HullTester::HullTester(const std::vector<Eigen::Vector2f>& hull, float margin, int strips)
    : hull_(hull), margin_(margin) {
  if (hull.size() < 3) return;  // InsideHull: nothing is inside.
  if (strips < 1) {
    mode_ = Mode::kExact;
    view_.mode = 1;
    view_.tester = this;
    return;
  }
  std::vector<HalfPlane> planes;
  Eigen::Vector2d lo = hull[0].cast<double>(), hi = lo;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d a = hull[i].cast<double>();
    const Eigen::Vector2d e = hull[(i + 1) % hull.size()].cast<double>() - a;
    lo = lo.cwiseMin(a);
    hi = hi.cwiseMax(a);
    const double len = e.norm();
    if (len <= 0) continue;
    // side(q) = (e.x (q.y - a.y) - e.y (q.x - a.x)) / len >= -margin.
    planes.push_back({-e.y() / len, e.x() / len, (e.y() * a.x() - e.x() * a.y()) / len + margin});
  }
  const double pad = std::abs(static_cast<double>(margin)) + 1.0;
  std::vector<Eigen::Vector2d> poly = {{lo.x() - pad, lo.y() - pad}, {hi.x() + pad, lo.y() - pad},
                                       {hi.x() + pad, hi.y() + pad}, {lo.x() - pad, hi.y() + pad}};
  for (const HalfPlane& h : planes) {
    poly = Clip(poly, h);
    if (poly.size() < 3) return;  // empty (a hull shrunk away): every query is outside.
  }
  // Rounding guard: decided intervals keep 10 micrometres from every border; closer points take
  // the exact test.
  constexpr double kGuard = 1e-5;
  double ylo = poly[0].y(), yhi = ylo;
  for (const auto& v : poly) ylo = std::min(ylo, v.y()), yhi = std::max(yhi, v.y());
  ylo -= kGuard;
  yhi += kGuard;
  const double dy = (yhi - ylo) / strips;
  strips_ = strips;
  y_lo_ = static_cast<float>(ylo);
  y_hi_ = static_cast<float>(yhi);
  inv_dy_ = static_cast<float>(1 / dy);
  // x-interval [L, R] of the region at height y (empty when L > R).
  auto interval = [&](double y, double& l, double& r) {
    l = -std::numeric_limits<double>::infinity();
    r = std::numeric_limits<double>::infinity();
    for (const HalfPlane& h : planes) {
      const double rhs = -(h.b * y + h.c);  // a x >= rhs.
      if (std::abs(h.a) < 1e-12) {
        if (rhs > 0) l = std::numeric_limits<double>::infinity();
      } else if (h.a > 0) {
        l = std::max(l, rhs / h.a);
      } else {
        r = std::min(r, rhs / h.a);
      }
    }
    return l <= r;
  };
  constexpr float kInf = std::numeric_limits<float>::infinity();
  in_lo_.assign(static_cast<std::size_t>(strips), kInf);
  in_hi_.assign(static_cast<std::size_t>(strips), -kInf);
  out_lo_.assign(static_cast<std::size_t>(strips), kInf);
  out_hi_.assign(static_cast<std::size_t>(strips), -kInf);
  for (int k = 0; k < strips; ++k) {
    // The strip is widened by the guard so that a query put into a neighbouring strip by float
    // rounding of its index is still decided correctly.
    const double ya = ylo + k * dy - kGuard, yb = ylo + (k + 1) * dy + kGuard;
    double l0 = 0, r0 = 0, l1 = 0, r1 = 0;
    const bool ok0 = interval(ya, l0, r0), ok1 = interval(yb, l1, r1);
    const auto s = static_cast<std::size_t>(k);
    if (ok0 && ok1) {
      in_lo_[s] = static_cast<float>(std::max(l0, l1) + kGuard);
      in_hi_[s] = static_cast<float>(std::min(r0, r1) - kGuard);
    }
    double olo = std::numeric_limits<double>::infinity(), ohi = -olo;
    if (ok0) olo = std::min(olo, l0), ohi = std::max(ohi, r0);
    if (ok1) olo = std::min(olo, l1), ohi = std::max(ohi, r1);
    for (const auto& v : poly)  // vertices inside the strip widen its outer interval.
      if (v.y() >= ya && v.y() <= yb) olo = std::min(olo, v.x()), ohi = std::max(ohi, v.x());
    if (olo <= ohi) {
      out_lo_[s] = static_cast<float>(olo - kGuard);
      out_hi_[s] = static_cast<float>(ohi + kGuard);
    }
  }
  mode_ = Mode::kStrips;
  view_ = HullStrips{in_lo_.data(), in_hi_.data(), out_lo_.data(), out_hi_.data(), y_lo_, y_hi_,
                     inv_dy_, strips_ - 1, 2, this};
}

bool HullTester::Exact(const Eigen::Vector2f& q) const { return InsideHull(hull_, q, margin_); }

}  // namespace curio::perception3d::internal
