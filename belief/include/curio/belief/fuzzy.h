// SPDX-License-Identifier: MIT
#pragma once

// Trapezoidal fuzzy sets and the degree of matching of seed 000 §2.5.3-2.5.4.

#include <initializer_list>
#include <ostream>
#include <span>

#include "curio/core/result.h"

namespace curio::belief {

/// A trapezoidal fuzzy set: support [a, d], core [b, c], a <= b <= c <= d; membership rises
/// linearly on [a, b], is 1 on [b, c] and falls on [c, d]. a == b (or c == d) is a crisp edge.
struct Trapezoid {
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  static Result<Trapezoid> Make(double a, double b, double c, double d);
  double Membership(double x) const;
  /// ∫ membership dx = ((d - a) + (c - b)) / 2.
  double Area() const;
  friend bool operator==(const Trapezoid&, const Trapezoid&) = default;
};
std::ostream& operator<<(std::ostream& os, const Trapezoid& t);

/// ∫ min(A(x), B(x)) dx, exact: both sets are piecewise linear, so the minimum is piecewise
/// linear between the breakpoints of A, B and their crossings, and the trapezoid rule is exact.
double IntersectionArea(const Trapezoid& A, const Trapezoid& B);

/// Eq. (2.2): match(A, B) = ∫ min(A, B) / ∫ A, the degree by which observation A is a (fuzzy)
/// subset of description B. A crisp point observation (zero area) gives B(a).
double Match(const Trapezoid& observed, const Trapezoid& description);

/// The Łukasiewicz t-norm T(x, y) = max(x + y - 1, 0), folded over `degrees` (1 if empty).
double Lukasiewicz(std::span<const double> degrees);
double Lukasiewicz(std::initializer_list<double> degrees);

}  // namespace curio::belief
