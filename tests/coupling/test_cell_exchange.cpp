// Back-reaction on one cell's molecules: the impulse and energy asked for arrive exactly,
// the velocity distribution keeps its shape (scaled), and an impossible request throws.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <regolith/core/random.hpp>
#include <regolith/coupling/cell_exchange.hpp>

using namespace regolith;
using namespace regolith::coupling;

namespace {
constexpr double m = 4.652e-26, weight = 1e9;
Array3X gas_cell(int n, std::uint64_t seed) {
  Rng rng(seed, 0, 0);
  Array3X v(3, n);
  for (int i = 0; i < n; ++i) v.col(i) = rng.maxwellian(1000.0, m, Vec3(2000, 0, 0)).array();
  return v;
}
Vec3 momentum(const Array3X& v) { return weight * m * v.matrix().rowwise().sum(); }
double energy(const Array3X& v) { return weight * 0.5 * m * v.matrix().colwise().squaredNorm().sum(); }
}  // namespace

TEST_CASE("one grain-gas step conserves momentum and energy of both phases to round-off") {
  // A 1 um grain in a cell of 200 simulated N2 molecules: drag impulse J on the grain along
  // U - V_p, heat Q dt to the grain; the gas gets -J and the exact discrete energy.
  auto v = gas_cell(200, 1);
  const double m_gas = 200 * weight * m;
  const double m_p = 9.95e-16;
  Vec3 vp(500, 500, 0);
  const Vec3 u = v.matrix().rowwise().mean();
  const Vec3 slip = u - vp;
  // A large step (the grain changes speed by 100 m/s) so that the O(dt^2) term of the exact
  // energy, 1/2 J^2 (1/m_p + 1/M_g) ~ 2e-4 of the total, is far above the 1e-13 tolerance.
  const double drag_impulse = 1e-13, heat = 3e-12;
  const Vec3 j = drag_impulse * slip.normalized();
  const Vec3 p0 = momentum(v) + m_p * vp;
  const double e0 = energy(v) + 0.5 * m_p * vp.squaredNorm();
  const double de = grain_gas_energy(drag_impulse, slip.norm(), m_p, m_gas, heat);
  const auto r = apply_cell_exchange(v, m, weight, -j, de);
  vp += j / m_p;
  const double e1 = energy(v) + 0.5 * m_p * vp.squaredNorm() + heat;  // the grain's thermal energy gained `heat`
  CHECK((momentum(v) + m_p * vp - p0).norm() < 1e-13 * p0.norm());
  CHECK(e1 == regolith::test::rel(e0, 1e-13));
  // Drag work J|slip| = 1.6e-10 J exceeds the 3e-12 J heat given to the grain: the gas warms.
  CHECK(r.phi > 1.0);
}

TEST_CASE("thermal velocities are scaled by phi around the shifted bulk velocity") {
  auto v = gas_cell(50, 2);
  const Array3X before = v;
  const Vec3 u = before.matrix().rowwise().mean();
  const auto r = apply_cell_exchange(v, m, weight, Vec3(1e-20, 0, 0), 5e-16);
  for (int i = 0; i < 50; ++i) {
    const Vec3 expect = r.phi * (before.col(i).matrix() - u) + u + r.bulk_shift;
    CHECK((v.col(i).matrix() - expect).norm() < 1e-9);
  }
  CHECK(r.bulk_shift.x() == regolith::test::rel(1e-20 / (50 * weight * m), 1e-14));
}

TEST_CASE("a cell asked for more heat than it holds throws, or clamps when told to") {
  auto v = gas_cell(20, 3);
  const double e_thermal = energy(v) - 0.5 * 20 * weight * m * v.matrix().rowwise().mean().squaredNorm();
  CHECK_THROWS_AS(apply_cell_exchange(v, m, weight, Vec3::Zero(), -2.0 * e_thermal), numerical_error);
  auto w = gas_cell(20, 3);
  const auto r = apply_cell_exchange(w, m, weight, Vec3::Zero(), -2.0 * e_thermal, true);
  CHECK(r.phi == 0.0);
  Array3X empty(3, 0);
  CHECK_THROWS_AS(apply_cell_exchange(empty, m, weight, Vec3(1, 0, 0), 0.0), numerical_error);
}
