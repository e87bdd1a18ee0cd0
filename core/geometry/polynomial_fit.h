#pragma once
// Least-squares polynomials of one variable: w(u) = c0 + c1·u + … + cd·u^d from samples,
// by the normal equations with partial pivoting (a handful of coefficients; scale u to
// about unit range for conditioning), and its derivatives.
#include <vector>

namespace divitor {

// Coefficients c0..cd; empty when the samples do not determine them (fewer than d + 1
// distinct u, or a pivot below 1e-12): the caller lowers the degree.
std::vector<double> fitPolynomial(const std::vector<double>& u, const std::vector<double>& w, int degree);

// d^order w / du^order at u (order 0: the value).
double polynomialDerivative(const std::vector<double>& coefficients, double u, int order);

}  // namespace divitor
