// Test helpers shared by every layer's tests.
#pragma once

#include <doctest/doctest.h>

#include <cmath>

namespace regolith::test {

/// Relative comparison |a - b| < eps * max(|a|, |b|).
/// Use this, not a bare doctest::Approx: Approx adds an absolute slack of eps (its scale
/// defaults to 1), so for SI values far below 1 (forces of 1e-13 N, times of 1e-5 s) a
/// bare Approx passes anything.
inline doctest::Approx rel(double value, double eps) { return doctest::Approx(value).epsilon(eps).scale(0.0); }

/// |measured / expected - 1|, for checks written as CHECK(relative_error(a, b) < tol).
inline double relative_error(double measured, double expected) { return std::abs(measured / expected - 1.0); }

}  // namespace regolith::test
