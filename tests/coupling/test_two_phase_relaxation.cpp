// The 0D verification case of Bajpai et al. 2024 section II D, integrated with
// Odeint: invariants to round-off, the relaxation time and the temperature overshoot
// docs/physics-notes.md B states, and the long-time equilibrium fixed by the invariants.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <regolith/coupling/two_phase_relaxation.hpp>

using namespace regolith;
using namespace regolith::coupling;

namespace {
// Section II D: N2 (zeta = 2, vibration frozen), n = 8e21 m^-3, grains of 1 um diameter and
// 9.95e-16 kg at 1e10 m^-3; grain specific heat 840 J/(kg K) (not given by the reference;
// docs/physics-notes.md B). Gas 2000 m/s along x at 1000 K; grain 500 m/s along x and y at 200 K.
TwoPhaseCell section_2d_cell() {
  return {.gas_number_density = 8e21,
          .molecular_mass = 4.652e-26,
          .internal_dof = 2.0,
          .grain_number_density = 1e10,
          .grain_radius = 0.5e-6,
          .grain_mass = 9.95e-16,
          .grain_specific_heat = 840.0};
}
TwoPhaseState section_2d_initial() {
  return {.time = 0.0,
          .gas_velocity = Vec3(2000, 0, 0),
          .gas_temperature = 1000.0,
          .grain_velocity = Vec3(500, 500, 0),
          .grain_temperature = 200.0};
}
}  // namespace

TEST_CASE("the two-phase relaxation conserves momentum and energy to round-off") {
  const auto cell = section_2d_cell();
  const auto s0 = section_2d_initial();
  std::vector<double> times;
  for (int i = 1; i <= 100; ++i) times.push_back(1e-4 * i);
  const auto traj = relax_two_phase(cell, s0, times);
  REQUIRE(traj.size() == times.size());
  const Vec3 p0 = s0.momentum(cell);
  const double e0 = s0.energy(cell);
  for (const auto& s : traj) {
    CHECK((s.momentum(cell) - p0).norm() < 1e-12 * p0.norm());
    CHECK(s.energy(cell) == regolith::test::rel(e0, 1e-12));
  }
}

TEST_CASE("the slip velocity falls to 1/e in about 1.7 ms and the grain overshoots the gas temperature") {
  const auto cell = section_2d_cell();
  const auto s0 = section_2d_initial();
  std::vector<double> times;
  for (int i = 1; i <= 2000; ++i) times.push_back(5e-6 * i);  // to 10 ms
  const auto traj = relax_two_phase(cell, s0, times, 1e-10);
  const double slip0 = (s0.gas_velocity - s0.grain_velocity).norm();
  double t_e = -1;
  for (const auto& s : traj)
    if (t_e < 0 && (s.gas_velocity - s.grain_velocity).norm() < slip0 / std::exp(1.0)) t_e = s.time;
  // docs/physics-notes.md B: "about 1.7 ms" (independent route); within 5%.
  CHECK(t_e == regolith::test::rel(1.7e-3, 0.05));
  bool overshoot = false;
  for (const auto& s : traj) overshoot = overshoot || s.grain_temperature > s.gas_temperature;
  CHECK(overshoot);
  // The grain first heats from 200 K towards the gas and friction heats the gas.
  CHECK(traj[10].grain_temperature > 200.0);
}

TEST_CASE("at long times both phases share the velocity and temperature the invariants fix") {
  const auto cell = section_2d_cell();
  const auto s0 = section_2d_initial();
  const auto traj = relax_two_phase(cell, s0, {0.2}, 1e-11);
  const auto& s = traj.back();
  const double rg = cell.gas_density(), rp = cell.grain_density();
  const Vec3 v_eq = s0.momentum(cell) / (rg + rp);
  const double t_eq =
      (s0.energy(cell) - 0.5 * (rg + rp) * v_eq.squaredNorm()) / (rg * cell.gas_cv() + rp * cell.grain_specific_heat);
  CHECK((s.gas_velocity - v_eq).norm() < 1e-6 * v_eq.norm());
  CHECK((s.grain_velocity - v_eq).norm() < 1e-6 * v_eq.norm());
  CHECK(s.gas_temperature == regolith::test::rel(t_eq, 1e-8));
  CHECK(s.grain_temperature == regolith::test::rel(t_eq, 1e-6));
}

TEST_CASE("two-phase input is checked") {
  auto cell = section_2d_cell();
  cell.grain_radius = -1;
  CHECK_THROWS_AS(relax_two_phase(cell, section_2d_initial(), {1e-3}), invalid_argument);
  auto s0 = section_2d_initial();
  s0.gas_temperature = 0;
  CHECK_THROWS_AS(relax_two_phase(section_2d_cell(), s0, {1e-3}), invalid_argument);
}
