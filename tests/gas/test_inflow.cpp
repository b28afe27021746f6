// Inflow fluxes against a direct Monte Carlo of the volume Maxwellian (an independent
// route: count the molecules that cross, weighting by max(v_n, 0)), the effusion closed
// forms, and the emission of a disk inflow.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <numbers>
#include <regolith/gas/inflow.hpp>

using namespace regolith;
using namespace regolith::gas;

namespace {
constexpr double kB = constants::boltzmann;
constexpr double m_h2o = 29.9e-27;
}  // namespace

TEST_CASE("effusion: number flux n c_mean / 4 and energy flux 2 k T per crossing molecule") {
  const double n = 1e20, T = 553;
  const Vec3 z = Vec3::UnitZ();
  const double c_mean = std::sqrt(8 * kB * T / (std::numbers::pi * m_h2o));
  CHECK(inflow_number_flux(n, T, m_h2o, Vec3::Zero(), z) == regolith::test::rel(n * c_mean / 4, 1e-14));
  CHECK(inflow_energy_flux(n, T, m_h2o, Vec3::Zero(), z) == regolith::test::rel(2 * kB * T * n * c_mean / 4, 1e-14));
}

TEST_CASE("drifting-Maxwellian fluxes equal the Monte Carlo crossing rate of the volume distribution") {
  const double n = 1e20, T = 300;
  const Vec3 z = Vec3::UnitZ();
  const double vmp = std::sqrt(2 * kB * T / m_h2o);
  for (double s : {-0.8, 0.0, 0.5, 2.5}) {
    CAPTURE(s);
    const Vec3 drift(0.7 * vmp, 0, s * vmp);
    Rng rng(6, static_cast<std::uint64_t>(10 * (s + 1)), 0);
    const int samples = 400000;
    double f = 0, f2 = 0, e = 0, e2 = 0;
    for (int i = 0; i < samples; ++i) {
      const Vec3 v = rng.maxwellian(T, m_h2o, drift);
      const double w = std::max(v.z(), 0.0);
      const double en = w * 0.5 * m_h2o * v.squaredNorm();
      f += w;
      f2 += w * w;
      e += en;
      e2 += en * en;
    }
    const double mf = f / samples, me = e / samples;
    const double sf = std::sqrt((f2 / samples - mf * mf) / samples), se = std::sqrt((e2 / samples - me * me) / samples);
    // 4 sigma of the Monte Carlo mean (sigma from the samples, 0.1-0.5 %).
    CHECK(std::abs(n * mf - inflow_number_flux(n, T, m_h2o, drift, z)) < 4 * n * sf);
    CHECK(std::abs(n * me - inflow_energy_flux(n, T, m_h2o, drift, z)) < 4 * n * se);
  }
}

TEST_CASE("a disk inflow emits the expected count with the flux-weighted velocity distribution") {
  // The reference's nozzle exit: 1.62 m diameter, 1.03e-3 kg/m^3, 553 K, 2779 m/s axial (into -z).
  const double rho = 1.03e-3, T = 553, U = 2779, R = 0.81;
  const double n = rho / m_h2o;
  const Vec3 inward(0, 0, -1);
  DiskInflow disk(Vec3(0, 0, 4.0), inward, R, {{n, T, Vec3(0, 0, -U)}}, m_h2o);
  const double gamma = inflow_number_flux(n, T, m_h2o, Vec3(0, 0, -U), inward);
  CHECK(disk.number_rate() == regolith::test::rel(gamma * std::numbers::pi * R * R, 1e-12));
  // Hypersonic exit (s = 3.6): the mass flow is close to rho U A (within the e^{-s^2} and 1/(2s^2) terms).
  CHECK(disk.number_rate() * m_h2o == regolith::test::rel(rho * U * std::numbers::pi * R * R, 0.01));

  const double dt = 1e-6, weight = disk.number_rate() * dt / 1000.3;  // ~1000.3 per step
  Rng rng(7, 0, 0);
  std::size_t total = 0;
  double vz = 0, r2 = 0;
  const int steps = 200;
  for (int step = 0; step < steps; ++step) {
    total += disk.emit(dt, weight, rng, [&](const Emitted& e) {
      vz += e.velocity.z();
      r2 += e.position.head<2>().squaredNorm();
      CHECK(e.remaining_fraction > 0.0);
    });
  }
  // Count: 200 steps x 1000.3; the only randomness is the fractional part (sigma < 0.5 per step).
  CHECK(std::abs(static_cast<double>(total) - steps * 1000.3) < 5 * std::sqrt(steps * 0.25));
  // Mean normal velocity of crossing molecules: <v_n^2>/<v_n> over the volume distribution.
  const double vmp = std::sqrt(2 * kB * T / m_h2o), s = U / vmp, sp = std::sqrt(std::numbers::pi);
  const double I1 = 0.5 * std::exp(-s * s) + s * 0.5 * sp * std::erfc(-s);
  const double I2 = 0.5 * s * std::exp(-s * s) + (s * s + 0.5) * 0.5 * sp * std::erfc(-s);
  const double mean_vn = vmp * I2 / I1;
  CHECK(-vz / static_cast<double>(total) == regolith::test::rel(mean_vn, 5 * vmp * 0.7 / mean_vn / std::sqrt(total)));
  // Uniform in area: <r^2> = R^2 / 2 (sigma R^2 / sqrt(12 N)).
  CHECK(r2 / static_cast<double>(total) == regolith::test::rel(R * R / 2, 5.0 / std::sqrt(3.0 * total)));
}
