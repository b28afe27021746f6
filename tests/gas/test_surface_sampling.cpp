// Surface sampling of a free-molecular gas at rest on a diffuse wall: pressure n k T
// (incident n k T / 2 plus re-emitted n k T / 2 at equal temperature), zero shear, and
// heat flux from the effusion energy balance; errors shrink as 1/sqrt(batches).
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <numbers>
#include <regolith/gas/inflow.hpp>
#include <regolith/gas/surface_sampling.hpp>
#include <regolith/gas/wall_models.hpp>

using namespace regolith;
using namespace regolith::gas;
using regolith::test::rel;

namespace {
constexpr double kB = constants::boltzmann, m_ar = 6.63e-26;

// Bombards one wall element of area A with the flux of a gas (n, T) at rest for `steps`
// steps: incident molecules from the flux-weighted Maxwellian, re-emitted diffusely at T_w.
SurfaceSampler bombard(double n, double T, double Tw, int steps, int per_step, std::uint64_t seed) {
  const double area = 1e-4, dt = 1e-6;
  const Vec3 into_gas = Vec3::UnitZ();
  const double weight = inflow_number_flux(n, T, m_ar, Vec3::Zero(), -into_gas) * area * dt / per_step;
  SurfaceSampler sampler({{area, into_gas, Vec3::UnitX()}}, weight, dt, 20);
  for (int s = 0; s < steps; ++s) {
    Rng rng(seed, static_cast<std::uint64_t>(s), 0);
    for (int k = 0; k < per_step; ++k) {
      WallHit hit;
      hit.velocity = rng.flux_maxwellian(T, m_ar, Vec3::Zero(), -into_gas);  // moving towards the wall
      hit.mass = m_ar;
      hit.normal = into_gas;
      hit.wall_temperature = Tw;
      const Vec3 v_in = hit.velocity;
      Diffuse{}.reflect(hit, rng);
      sampler.record({static_cast<std::uint64_t>(k), 0, m_ar, v_in, hit.velocity, 0.0, 0.0});
    }
    sampler.end_step();
  }
  return sampler;
}
}  // namespace

TEST_CASE("a diffuse wall in equilibrium with the gas feels pressure n k T, no shear and no heat") {
  const double n = 1e20, T = 300;
  const auto f = bombard(n, T, T, 400, 500, 1).fields(0);
  REQUIRE(f.batches == 20);
  const double c_mean = std::sqrt(8 * kB * T / (std::numbers::pi * m_ar));
  CHECK(f.number_flux == rel(n * c_mean / 4, 1e-12));  // the count per step is exact here
  CHECK(std::abs(f.pressure - n * kB * T) < 5 * f.pressure_error);
  CHECK(f.pressure_error < 0.005 * n * kB * T);
  CHECK(std::abs(f.shear_stress) < 5 * f.shear_stress_error);
  CHECK(std::abs(f.heat_flux) < 5 * f.heat_flux_error);
}

TEST_CASE("a cold diffuse wall receives the effusion heat flux 2 k (T - T_w) per incident molecule") {
  const double n = 1e20, T = 1000, Tw = 200;
  const auto f = bombard(n, T, Tw, 400, 500, 2).fields(0);
  const double flux = n * std::sqrt(8 * kB * T / (std::numbers::pi * m_ar)) / 4;
  const double q = flux * 2 * kB * (T - Tw);
  CHECK(std::abs(f.heat_flux - q) < 5 * f.heat_flux_error);
  CHECK(f.heat_flux_error < 0.01 * q);
  // Pressure: incident n k T / 2 plus re-emitted momentum flux Gamma m sqrt(pi k T_w / (2 m)).
  const double p = 0.5 * n * kB * T + flux * m_ar * std::sqrt(std::numbers::pi * kB * Tw / (2 * m_ar));
  CHECK(std::abs(f.pressure - p) < 5 * f.pressure_error);
}

TEST_CASE("standard errors fall as 1/sqrt(batches)") {
  const auto a = bombard(1e20, 300, 300, 100, 200, 3).fields(0);
  const auto b = bombard(1e20, 300, 300, 1600, 200, 3).fields(0);
  // 16x the batches: errors 4x smaller; the ratio of two noisy sd estimates from 5 and 80
  // batches scatters by ~35%, so accept 2-8.
  CHECK(a.pressure_error / b.pressure_error > 2.0);
  CHECK(a.pressure_error / b.pressure_error < 8.0);
}

TEST_CASE("hit logs merge in molecule order whatever the thread split") {
  HitLog t0, t1;
  t1.add({5, 0, 1.0, Vec3(0, 0, -1), Vec3(0, 0, 1)});
  t0.add({2, 0, 1.0, Vec3(0, 0, -2), Vec3(0, 0, 2)});
  t0.add({9, 0, 1.0, Vec3(0, 0, -3), Vec3(0, 0, 3)});
  std::vector<HitLog> logs{t0, t1};
  const auto merged = HitLog::merge(logs);
  REQUIRE(merged.size() == 3);
  CHECK(merged[0].molecule == 2);
  CHECK(merged[1].molecule == 5);
  CHECK(merged[2].molecule == 9);
}
