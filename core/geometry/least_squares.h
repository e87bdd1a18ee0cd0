#pragma once
// Small dense linear least squares: the normal equations of a few unknowns (a plane or a
// paraboloid through surface samples), solved by Gauss-Jordan elimination with pivoting.
#include <array>
#include <cmath>
#include <optional>
#include <utility>

namespace divitor {

template <int N>
class LeastSquares {
 public:
  // One equation row·x ≈ value.
  void add(const std::array<double, N>& row, double value) {
    for (int p = 0; p < N; ++p) {
      for (int q = 0; q < N; ++q) m_[p][q] += row[p] * row[q];
      m_[p][N] += row[p] * value;
    }
    ++rows_;
  }
  int rows() const { return rows_; }

  // The x minimising the squared residuals; nullopt when the rows do not determine it
  // (a pivot below `tolerance` relative to the largest diagonal entry).
  std::optional<std::array<double, N>> solve(double tolerance = 1e-10) const {
    auto m = m_;
    double scale = 0;
    for (int p = 0; p < N; ++p) scale = std::max(scale, std::fabs(m[p][p]));
    if (scale == 0) return std::nullopt;
    for (int p = 0; p < N; ++p) {
      int pivot = p;
      for (int q = p + 1; q < N; ++q)
        if (std::fabs(m[q][p]) > std::fabs(m[pivot][p])) pivot = q;
      if (std::fabs(m[pivot][p]) < tolerance * scale) return std::nullopt;
      std::swap(m[p], m[pivot]);
      for (int q = 0; q < N; ++q) {
        if (q == p) continue;
        const double f = m[q][p] / m[p][p];
        for (int c = p; c <= N; ++c) m[q][c] -= f * m[p][c];
      }
    }
    std::array<double, N> x{};
    for (int p = 0; p < N; ++p) x[p] = m[p][N] / m[p][p];
    return x;
  }

 private:
  std::array<std::array<double, N + 1>, N> m_{};
  int rows_ = 0;
};

}  // namespace divitor
