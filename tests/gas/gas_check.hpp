// Shared helpers of the gas tests.
#pragma once
#include <cmath>

namespace regolith::gas::test {
/// |measured / expected - 1|: doctest::Approx adds an absolute scale of 1, useless for SI
/// magnitudes like 1e-6 s, so the gas tests state relative tolerances with this.
inline double relative_error(double measured, double expected) { return std::abs(measured / expected - 1.0); }
}  // namespace regolith::gas::test
