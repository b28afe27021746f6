// Test helpers shared by every layer's tests.
#pragma once

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

namespace regolith::test {

/// Relative comparison |a - b| < eps * max(|a|, |b|).
/// Use this, not a bare doctest::Approx: Approx adds an absolute slack of eps (its scale
/// defaults to 1), so for SI values far below 1 (forces of 1e-13 N, times of 1e-5 s) a
/// bare Approx passes anything.
inline doctest::Approx rel(double value, double eps) { return doctest::Approx(value).epsilon(eps).scale(0.0); }

/// |measured / expected - 1|, for checks written as CHECK(relative_error(a, b) < tol).
inline double relative_error(double measured, double expected) { return std::abs(measured / expected - 1.0); }

/// Mean of a series of block results.
inline double mean(const std::vector<double>& v) {
  double m = 0;
  for (const double x : v) m += x;
  return m / static_cast<double>(v.size());
}

/// Covariance of the means of two series of independent blocks (the variance of the mean
/// for a == b): sum (a - a_bar)(b - b_bar) / ((n - 1) n).
inline double covariance_of_means(const std::vector<double>& a, const std::vector<double>& b) {
  const double ma = mean(a), mb = mean(b), n = static_cast<double>(a.size());
  double c = 0;
  for (std::size_t i = 0; i < a.size(); ++i) c += (a[i] - ma) * (b[i] - mb);
  return c / ((n - 1.0) * n);
}

}  // namespace regolith::test
