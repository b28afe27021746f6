// Relative-tolerance comparison for doctest: doctest::Approx adds an absolute floor of
// epsilon * 1 (scale 1), which makes checks of small SI quantities vacuous; scale 0 removes it.
#pragma once
#include <doctest/doctest.h>

inline doctest::Approx rel_approx(double value, double epsilon) {
  return doctest::Approx(value).epsilon(epsilon).scale(0.0);
}
