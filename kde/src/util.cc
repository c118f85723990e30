// SPDX-License-Identifier: MIT
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "internal.h"

namespace curio::kde::internal {

double LogGaussianAtZero(const Eigen::VectorXd& delta, const Eigen::MatrixXd& cov) {
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  const auto d = static_cast<double>(delta.size());
  if (llt.info() != Eigen::Success) {
    Eigen::MatrixXd c = cov;
    c.diagonal().array() += 1e-12 * std::max(cov.trace() / d, 1e-300);
    llt.compute(c);
  }
  const Eigen::MatrixXd l = llt.matrixL();
  double log_det = 0.0;
  for (Eigen::Index i = 0; i < l.rows(); ++i) log_det += 2.0 * std::log(l(i, i));
  const double m2 = l.triangularView<Eigen::Lower>().solve(delta).squaredNorm();
  return -0.5 * (d * std::log(2.0 * std::numbers::pi) + log_det + m2);
}

json::Json ToJsonArray(const Eigen::VectorXd& v) {
  json::Json a = json::Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

json::Json ToJsonArray(const Eigen::MatrixXd& m) {
  json::Json a = json::Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) a.push_back(m(r, c));
  return a;
}

namespace {
Result<std::vector<double>> Numbers(const json::Json& object, std::string_view key,
                                    std::size_t expected, const Location& where) {
  CURIO_ASSIGN_OR_RETURN(const json::Json* v, json::Member(object, key, where));
  Location at = where;
  at.field = json::Field(where.field, key);
  if (!v->is_array())
    return InvalidData(fmt::format("expected array, got {}", json::TypeName(*v)), at);
  if (v->size() != expected)
    return InvalidData(fmt::format("expected {} numbers, got {}", expected, v->size()), at);
  std::vector<double> out;
  out.reserve(expected);
  for (std::size_t i = 0; i < v->size(); ++i) {
    const json::Json& e = (*v)[i];
    if (!e.is_number() || !std::isfinite(e.get<double>())) {
      at.field = json::Field(json::Field(where.field, key), fmt::format("[{}]", i));
      return InvalidData("expected a finite number", at);
    }
    out.push_back(e.get<double>());
  }
  return out;
}
}  // namespace

Result<Eigen::VectorXd> VectorFromJson(const json::Json& object, std::string_view key, int size,
                                       const Location& where) {
  CURIO_ASSIGN_OR_RETURN(std::vector<double> v,
                         Numbers(object, key, static_cast<std::size_t>(size), where));
  return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), size));
}

Result<Eigen::MatrixXd> MatrixFromJson(const json::Json& object, std::string_view key, int rows,
                                       const Location& where) {
  const auto n = static_cast<std::size_t>(rows);
  CURIO_ASSIGN_OR_RETURN(std::vector<double> v, Numbers(object, key, n * n, where));
  Eigen::MatrixXd m(rows, rows);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < rows; ++c)
      m(r, c) = v[static_cast<std::size_t>(r) * n + static_cast<std::size_t>(c)];
  return m;
}

Eigen::VectorXd ProjectToSimplex(const Eigen::VectorXd& w) {
  const Eigen::Index n = w.size();
  std::vector<double> u(w.data(), w.data() + n);
  std::sort(u.begin(), u.end(), std::greater<>());
  double cum = 0.0, theta = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    cum += u[static_cast<std::size_t>(j)];
    const double t = (cum - 1.0) / static_cast<double>(j + 1);
    if (u[static_cast<std::size_t>(j)] - t > 0.0) theta = t;
  }
  return (w.array() - theta).max(0.0).matrix();
}

}  // namespace curio::kde::internal
