// Axisymmetric geometry: the rotated move follows the 3D straight line exactly, annulus
// volumes tile the cylinder, sampled positions are uniform in volume (chi-square), and
// radial-weighting copies keep the expected number of real molecules.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <numbers>
#include <regolith/gas/axisymmetric.hpp>
#include <vector>

using namespace regolith;
using namespace regolith::gas;
using regolith::test::rel;

TEST_CASE("rotated axisymmetric moves reproduce the 3D straight-line radius and conserve angular momentum") {
  Rng rng(1, 0, 0);
  for (int trial = 0; trial < 200; ++trial) {
    const double r0 = rng.uniform(0.0, 2.0);
    const Vec3 v0(rng.normal() * 500, rng.normal() * 500, rng.normal() * 500);
    double x[3] = {0.0, r0, 0.0};
    double v[3] = {v0.x(), v0.y(), v0.z()};
    const double dt = 1e-4;
    for (int k = 1; k <= 50; ++k) {
      axisymmetric_move(x, v, dt);
      const double t = k * dt;
      const double exact_r = std::hypot(r0 + v0.y() * t, v0.z() * t);
      CHECK(x[1] == rel(exact_r, 1e-10));
      CHECK(x[0] == rel(v0.x() * t, 1e-12));
      CHECK(x[2] == 0.0);
    }
    // Speed and r v_theta are invariants of the free flight.
    CHECK(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) == rel(v0.norm(), 1e-12));
    CHECK(x[1] * v[2] == rel(r0 * v0.z(), 1e-9));
  }
}

TEST_CASE("annulus volumes tile the cylinder and positions sample the volume uniformly") {
  const AxisymmetricGrid grid(-1.0, 3.0, 2.0, {8, 10});
  double total = 0;
  for (std::uint32_t c = 0; c < grid.cell_count(); ++c) total += grid.cell_volume(c);
  CHECK(total == rel(std::numbers::pi * 4.0 * 4.0, 1e-13));
  // Sample uniformly in the cylinder's volume by choosing cells by volume; then check the
  // radial histogram in 10 equal-area rings (equal expected counts).
  Rng rng(2, 0, 0);
  const int n = 100000, rings = 10;
  std::vector<double> count(rings, 0);
  for (int i = 0; i < n; ++i) {
    const auto c = grid.cell_of(-1.0 + 4.0 * rng.uniform(), 2.0 * std::sqrt(rng.uniform()), 0.0);
    const Vec3 p = grid.sample_in_cell(c, rng);
    REQUIRE(grid.cell_of(p.x(), p.y(), 0.0) == c);
    const double area_fraction = p.y() * p.y() / 4.0;
    count[std::min(rings - 1, static_cast<int>(area_fraction * rings))] += 1;
  }
  double chi2 = 0;
  for (double k : count) chi2 += (k - n / rings) * (k - n / rings) / (n / rings);
  CHECK(boost::math::cdf(boost::math::complement(boost::math::chi_squared(rings - 1), chi2)) > 1e-3);
}

TEST_CASE("radial weights grow with radius and cloning/removal keeps the expected real count") {
  const AxisymmetricGrid grid(0.0, 1.0, 1.0, {1, 20}, true);
  CHECK(grid.weight_factor(grid.cell_of(0.5, 0.99, 0)) == rel(0.975, 1e-12));
  CHECK(grid.weight_factor(grid.cell_of(0.5, 0.01, 0)) == rel(0.025, 1e-12));
  Rng rng(3, 0, 0);
  for (auto [w1, w2] : {std::pair{0.3, 0.1}, {0.1, 0.3}, {0.55, 0.5}}) {
    const int n = 200000;
    double copies = 0;
    for (int i = 0; i < n; ++i) copies += AxisymmetricGrid::weighting_copies(w1, w2, rng);
    // Real molecules: copies * w2 must equal w1 per molecule on average; the fractional part
    // is Bernoulli, sigma sqrt(f (1 - f) / n).
    const double ratio = w1 / w2, f = ratio - std::floor(ratio);
    CHECK(std::abs(copies / n - ratio) < 5 * std::sqrt(f * (1 - f) / n) + 1e-12);
  }
  const AxisymmetricGrid plain(0.0, 1.0, 1.0, {1, 20}, false);
  CHECK(plain.weight_factor(3) == 1.0);
}
