#include "core/geometry/polynomial_fit.h"

#include <cmath>
#include <utility>

namespace divitor {

std::vector<double> fitPolynomial(const std::vector<double>& u, const std::vector<double>& w, int degree) {
  const size_t n = static_cast<size_t>(degree) + 1;
  std::vector<std::vector<double>> a(n, std::vector<double>(n + 1, 0.0));
  for (size_t k = 0; k < u.size(); ++k) {
    std::vector<double> pw(2 * n, 1.0);
    for (size_t i = 1; i < pw.size(); ++i) pw[i] = pw[i - 1] * u[k];
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) a[i][j] += pw[i + j];
      a[i][n] += pw[i] * w[k];
    }
  }
  for (size_t col = 0; col < n; ++col) {
    size_t pivot = col;
    for (size_t r = col + 1; r < n; ++r)
      if (std::fabs(a[r][col]) > std::fabs(a[pivot][col])) pivot = r;
    std::swap(a[col], a[pivot]);
    if (std::fabs(a[col][col]) < 1e-12) return {};
    for (size_t r = 0; r < n; ++r) {
      if (r == col) continue;
      const double f = a[r][col] / a[col][col];
      for (size_t c = col; c <= n; ++c) a[r][c] -= f * a[col][c];
    }
  }
  std::vector<double> coef(n);
  for (size_t i = 0; i < n; ++i) coef[i] = a[i][n] / a[i][i];
  return coef;
}

double polynomialDerivative(const std::vector<double>& c, double u, int order) {
  double sum = 0;
  for (size_t i = static_cast<size_t>(order); i < c.size(); ++i) {
    double f = 1;
    for (int k = 0; k < order; ++k) f *= static_cast<double>(i - static_cast<size_t>(k));
    sum += c[i] * f * std::pow(u, static_cast<double>(i - static_cast<size_t>(order)));
  }
  return sum;
}

}  // namespace divitor
