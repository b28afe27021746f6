// Tabulated functions: interpolation errors follow the theoretical orders.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <regolith/core/table.hpp>

using regolith::Interpolation;
using regolith::Table1D;

TEST_CASE("linear table error is h^2/8 max|f''| and falls fourfold when h halves") {
  auto f = [](double x) { return std::sin(x); };
  const Table1D coarse(f, 0.0, 3.0, 31, Interpolation::linear);
  const Table1D fine(f, 0.0, 3.0, 61, Interpolation::linear);
  const double h = coarse.spacing();
  const auto e1 = coarse.max_error(f, 20), e2 = fine.max_error(f, 20);
  // Bound h^2/8 max|sin''| = h^2/8; the maximum is attained near x = pi/2 to within a few %.
  CHECK(e1.max_abs <= h * h / 8 * 1.0001);
  CHECK(e1.max_abs >= 0.95 * h * h / 8);
  CHECK(e1.max_abs / e2.max_abs == regolith::test::rel(4.0, 0.03));
  CHECK(coarse(0.0) == 0.0);
  CHECK(coarse(-1.0) == coarse(0.0));  // clamps outside the range
}

TEST_CASE("cubic B-spline table reproduces a smooth function to O(h^4)") {
  auto f = [](double x) { return std::exp(-x) * std::cos(2 * x); };
  const Table1D t1(f, 0.0, 4.0, 41);
  const Table1D t2(f, 0.0, 4.0, 81);
  const auto e1 = t1.max_error(f), e2 = t2.max_error(f);
  CHECK(e1.max_abs < 1e-4);
  // Fourth order: ratio 16 when h halves (allow 10-24 for end effects of the slope estimate).
  CHECK(e1.max_abs / e2.max_abs > 10.0);
  CHECK(e1.max_abs / e2.max_abs < 24.0);
}

TEST_CASE("tables refuse bad ranges, too few points and non-finite values") {
  auto f = [](double x) { return x; };
  CHECK_THROWS_AS(Table1D(f, 1.0, 1.0, 10), regolith::invalid_argument);
  CHECK_THROWS_AS(Table1D(f, 0.0, 1.0, 3, Interpolation::cubic), regolith::invalid_argument);
  CHECK_THROWS_AS(Table1D(f, 0.0, 1.0, 1, Interpolation::linear), regolith::invalid_argument);
  CHECK_THROWS_AS(Table1D([](double x) { return 1.0 / x; }, 0.0, 1.0, 10), regolith::numerical_error);
}
