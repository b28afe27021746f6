// Closed-form free-molecular references: limits they must reach and an independent
// Monte Carlo for the free jet (molecules emitted from the disk counted in a thin slab).
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <numbers>
#include <regolith/gas/free_molecular_flows.hpp>
#include <regolith/gas/inflow.hpp>

using namespace regolith;
using namespace regolith::gas;
using regolith::test::rel;

TEST_CASE("plates at equal temperature carry no heat and split the density evenly") {
  const auto s = free_molecular_plates(1e20, 300, 300, 6.63e-26);
  CHECK(s.heat_flux == 0.0);
  CHECK(s.density_from_plate1 == rel(0.5e20, 1e-15));
  const double c_mean = std::sqrt(8 * constants::boltzmann * 300 / (std::numbers::pi * 6.63e-26));
  // Equilibrium gas: one-way flux n c_mean / 4.
  CHECK(s.number_flux == rel(1e20 * c_mean / 4, 1e-14));
}

TEST_CASE("plates: hot-side density is lower by sqrt(T_cold/T_hot) and heat flows hot to cold") {
  const auto s = free_molecular_plates(1e20, 400, 100, 6.63e-26, 0.0);
  CHECK(s.density_from_plate1 / s.density_from_plate2 == rel(0.5, 1e-14));  // sqrt(100/400)
  CHECK(s.heat_flux > 0);
  CHECK(s.heat_flux == rel(s.number_flux * 2 * constants::boltzmann * 300, 1e-14));
}

TEST_CASE("free jet: effusion limit, far-field 1/z^2 and a Monte Carlo of the emitted molecules") {
  const double m = 29.9e-27, n0 = 1e20, T = 553, R = 0.81;
  // s = 0: n = n0 (1 - cos theta_max) / 2.
  for (double z : {0.1, 1.0, 10.0}) {
    const double th = std::atan2(R, z);
    CHECK(free_jet_centreline_density(n0, T, 0.0, R, z, m) == rel(n0 * (1 - std::cos(th)) / 2, 1e-12));
  }
  // Far field, s = 3.6 (the reference's nozzle exit): n z^2 -> n0 I2(s) R^2 / sqrt(pi).
  const double U = 2779, s = U * std::sqrt(m / (2 * constants::boltzmann * T)), sp = std::sqrt(std::numbers::pi);
  const double i2 = 0.5 * s * std::exp(-s * s) + (s * s + 0.5) * 0.5 * sp * std::erfc(-s);
  const double far = free_jet_centreline_density(n0, T, U, R, 2000.0, m) * 2000.0 * 2000.0;
  CHECK(far == rel(n0 * i2 * R * R / sp, 1e-5));
  // Monte Carlo: emit molecules from the disk (flux-weighted, DiskInflow) and count those that cross a small
  // disk of radius a on the axis at z; density = crossing flux / mean axial speed of crossers, i.e.
  // n = sum(1/|v_z|) * (emission rate per molecule) / (pi a^2). Statistical sigma ~ 1/sqrt(hits).
  const double z = 3.0, a = 0.15;
  DiskInflow disk(Vec3::Zero(), Vec3::UnitZ(), R, {{n0, T, Vec3(0, 0, U)}}, m);
  Rng rng(8, 0, 0);
  const double rate = disk.number_rate();
  const double dt = 1.0, weight = rate / 200000.0;  // 200 000 molecules
  double sum_inv_vz = 0;
  std::size_t hits = 0, emitted = disk.emit(dt, weight, rng, [&](const Emitted&e) {
    const double t = (z - e.position.z()) / e.velocity.z();
    const Vec3 p = e.position + t * e.velocity;
    if (p.head<2>().squaredNorm() < a * a) {
      sum_inv_vz += 1.0 / e.velocity.z();
      ++hits;
    }
  });
  const double n_mc = sum_inv_vz * weight / dt / (std::numbers::pi * a * a);
  // The probe disk averages n over radius a: correct to second order with the exact curvature is
  // unnecessary at a/z = 0.05 (relative effect ~ (a/z)^2 ~ 0.3%), below the 4 sigma used here.
  const double exact = free_jet_centreline_density(n0, T, U, R, z, m);
  CHECK(emitted > 190000);
  CHECK(hits > 2000);
  CHECK(std::abs(n_mc / exact - 1) < 4.0 / std::sqrt(static_cast<double>(hits)) + 0.005);
}
