// Test helpers shared by every layer's tests.
#pragma once

#include <doctest/doctest.h>

namespace regolith::test {

/// Relative comparison |a - b| < eps * max(|a|, |b|).
/// Use this, not a bare doctest::Approx: Approx adds an absolute slack of eps (its scale
/// defaults to 1), so for SI values far below 1 (forces of 1e-13 N, times of 1e-5 s) a
/// bare Approx passes anything.
inline doctest::Approx rel(double value, double eps) { return doctest::Approx(value).epsilon(eps).scale(0.0); }

}  // namespace regolith::test
