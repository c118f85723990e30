// SPDX-License-Identifier: MIT
#include "curio/belief/fuzzy.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

namespace curio::belief {

Result<Trapezoid> Trapezoid::Make(double a, double b, double c, double d) {
  if (!(std::isfinite(a) && std::isfinite(d) && a <= b && b <= c && c <= d))
    return InvalidData(fmt::format("trapezoid [{}, {}, {}, {}]: need finite a <= b <= c <= d", a,
                                   b, c, d));
  return Trapezoid{a, b, c, d};
}

double Trapezoid::Membership(double x) const {
  if (x < a || x > d) return 0.0;
  if (x >= b && x <= c) return 1.0;
  if (x < b) return (x - a) / (b - a);  // b > a here, since x in [a, b).
  return (d - x) / (d - c);             // c < d here, since x in (c, d].
}

double Trapezoid::Area() const { return ((d - a) + (c - b)) / 2.0; }

std::ostream& operator<<(std::ostream& os, const Trapezoid& t) {
  return os << "[" << t.a << ", " << t.b << ", " << t.c << ", " << t.d << "]";
}

namespace {

// One-sided limits of the membership: on each open interval between breakpoints both sets are
// linear, so their values at the interval's ends (from inside) define the pieces exactly.
double FromRight(const Trapezoid& t, double x) {
  if (x < t.a || x >= t.d) return 0.0;
  if (x < t.b) return (x - t.a) / (t.b - t.a);
  if (x < t.c) return 1.0;
  return (t.d - x) / (t.d - t.c);
}

double FromLeft(const Trapezoid& t, double x) {
  if (x <= t.a || x > t.d) return 0.0;
  if (x <= t.b) return (x - t.a) / (t.b - t.a);
  if (x <= t.c) return 1.0;
  return (t.d - x) / (t.d - t.c);
}

}  // namespace

double IntersectionArea(const Trapezoid& A, const Trapezoid& B) {
  std::vector<double> xs = {A.a, A.b, A.c, A.d, B.a, B.b, B.c, B.d};
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  double area = 0.0;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double x0 = xs[i], x1 = xs[i + 1];
    const double h = x1 - x0;
    if (h <= 0.0) continue;
    const double a0 = FromRight(A, x0), a1 = FromLeft(A, x1);
    const double b0 = FromRight(B, x0), b1 = FromLeft(B, x1);
    const double d0 = a0 - b0, d1 = a1 - b1;
    if (d0 * d1 < 0.0) {  // the lines cross inside: split at the crossing.
      const double t = d0 / (d0 - d1);
      const double xm = x0 + t * h;
      const double m = a0 + t * (a1 - a0);
      area += 0.5 * (std::min(a0, b0) + m) * (xm - x0) + 0.5 * (m + std::min(a1, b1)) * (x1 - xm);
    } else {
      area += 0.5 * (std::min(a0, b0) + std::min(a1, b1)) * h;
    }
  }
  return area;
}

double Match(const Trapezoid& observed, const Trapezoid& description) {
  const double area = observed.Area();
  if (area <= 0.0) return description.Membership(observed.a);
  return std::clamp(IntersectionArea(observed, description) / area, 0.0, 1.0);
}

double Lukasiewicz(std::span<const double> degrees) {
  double t = 1.0;
  for (double x : degrees) t = std::max(t + x - 1.0, 0.0);
  return t;
}

double Lukasiewicz(std::initializer_list<double> degrees) {
  return Lukasiewicz(std::span<const double>(degrees.begin(), degrees.size()));
}

}  // namespace curio::belief
