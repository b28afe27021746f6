// Time-step criteria: the reference's Table III, the velocity-Verlet stability limit of
// docs/physics-notes.md E, and the refusal of unstable steps.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <regolith/grain.hpp>

using namespace regolith;
using namespace regolith::grain;

TEST_CASE("Table III masses and time steps follow dt = T0/(2 pi)^2 of one grain on the k = 8000 N/m spring") {
  // Bajpai et al. 2024 Table III: diameter [m], mass [kg], time step [s]
  struct Row {
    double d, m, dt;
  };
  const std::array<Row, 6> table{{{5e-3, 1.76e-4, 2.5e-5},
                                  {4e-3, 9.05e-5, 1.69e-5},
                                  {2e-3, 1.13e-5, 6.0e-6},
                                  {1e-3, 1.41e-6, 2.11e-6},
                                  {5e-4, 1.76e-7, 7.46e-7},
                                  {1e-4, 1.41e-9, 6.68e-8}}};
  // Inferring the fraction: dt / sqrt(m/k) for the five rows that agree is 1/(2 pi) within
  // the table's three significant figures; the least-squares fraction of T0 = 2 pi sqrt(m/k):
  double num = 0.0, den = 0.0;
  for (std::size_t r = 1; r < table.size(); ++r) {
    const double t0 = undamped_period(8000.0, table[r].m);
    num += table[r].dt * t0, den += t0 * t0;
  }
  CHECK(num / den == regolith::test::rel(1.0 / (4.0 * std::numbers::pi * std::numbers::pi), 0.002));
  for (const auto& row : table) {
    CAPTURE(row.d);
    // masses are printed truncated to 3 figures (1.767e-4 -> 1.76e-4): within 0.5%
    CHECK(sphere_mass(row.d, 2700.0) == regolith::test::rel(row.m, 0.005));
    if (row.d == 5e-3) {
      // the 5 mm entry is 5.6% above the rule followed by the other five rows (2.36e-5 s):
      // a misprint or a different rounding in the reference
      CHECK(plume_surface_time_step(row.d) / row.dt == regolith::test::rel(0.9443, 0.002));
    } else {
      CHECK(plume_surface_time_step(row.d) == regolith::test::rel(row.dt, 0.005));
    }
  }
  // Table II's "time step (min) 1.41e-9 s" is the 0.1 mm grain's mass copied into the step row.
  CHECK(sphere_mass(1e-4, 2700.0) == regolith::test::rel(1.41e-9, 0.005));
}

TEST_CASE(
    "Velocity Verlet on a damped spring is bounded just below (2/omega0)(sqrt(1+zeta^2)-zeta) and grows just above") {
  // independent of the Dem: the bare integrator on x'' = -omega0^2 x - 2 zeta omega0 v_half
  for (const double zeta : {0.0, 0.1, 0.5}) {
    CAPTURE(zeta);
    const double k = 1.0, m = 1.0;
    const double limit = verlet_stability_limit(k, m, zeta);
    CHECK(limit == regolith::test::rel(2.0 * (std::sqrt(1.0 + zeta * zeta) - zeta), 1e-12));
    for (const double factor : {0.98, 1.02}) {
      double x[3] = {1, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0}, f[3] = {-k * x[0], 0, 0}, t[3] = {0, 0, 0};
      const double im = 1.0 / m, ii = 0.0;
      Kinematics kin{x, v, w, f, t, &im, &ii};
      const double dt = factor * limit;
      double amp = 0.0;
      for (int s = 0; s < 4000; ++s) {
        VelocityVerlet{}.before_force(kin, 0, dt);
        f[0] = -k * x[0] - 2.0 * zeta * std::sqrt(k * m) * v[0];
        VelocityVerlet{}.after_force(kin, 0, dt);
        amp = std::max(amp, std::abs(x[0]));
      }
      if (factor < 1.0)
        CHECK(amp <= 1.0 + 1e-12 + 50.0 * (1.0 - factor));  // bounded (undamped: |x| stays O(1))
      else
        CHECK(amp > 1e6);
    }
  }
}

TEST_CASE("The Dem refuses a time step above the contact law's limit with invalid_argument") {
  // Table II's k_t = k_n puts the tangential stability limit (omega_t = sqrt(7/2) omega0) at
  // 1.07 / omega0, above the normal impact limit C(0.8) / omega0 = 0.75 / omega0.
  Material mat = Material::lunar_regolith();
  const double radius = 0.5e-3, m = sphere_mass(2.0 * radius, mat.density);
  const double zeta = damping_ratio_from_restitution(mat.restitution);
  const double normal = std::min(verlet_stability_limit(mat.normal_stiffness, 0.5 * m, zeta),
                                 0.75 / std::sqrt(mat.normal_stiffness / (0.5 * m)));
  const double tangential = 2.0 / std::sqrt(mat.tangential_stiffness / (2.0 / 7.0 * 0.5 * m));
  const double expected = std::min(normal, tangential);
  DemSettings s;
  s.domain = {Vec3(-1e-2, -1e-2, -1e-2), Vec3(1e-2, 1e-2, 1e-2)};
  s.time_step = 0.99 * expected;
  Dem<> sim({mat}, s);
  sim.insert({.position = Vec3::Zero(), .radius = radius});
  CHECK(sim.critical_time_step() == regolith::test::rel(expected, 1e-12));
  CHECK_THROWS_AS(sim.set_time_step(1.01 * expected), regolith::invalid_argument);
  // a lighter grain would make the current step unstable: refused, not inserted
  CHECK_THROWS_AS(sim.insert({.position = Vec3(2e-3, 0, 0), .radius = 0.5 * radius}), regolith::invalid_argument);
  CHECK(sim.grains().size() == 1);
  s.time_step = 1.01 * expected;
  Dem<> bad({mat}, s);
  CHECK_THROWS_AS(bad.insert({.position = Vec3::Zero(), .radius = radius}), regolith::invalid_argument);
  CHECK_THROWS_AS(bad.set_time_step(-1.0), regolith::invalid_argument);
}

TEST_CASE("The stiffest contact of the suite stays bounded for 1e6 steps at 0.95 of the critical step") {
  // A grain rolling without slip down a 10-degree incline under gravity, in permanent
  // contact: Table II's k_t = k_n makes the tangential mode (omega_t = sqrt(7/2) omega0) the
  // fastest of the suite relative to its step; e = 1 leaves it undamped.
  Material mat = Material::lunar_regolith();
  mat.restitution = 1.0;
  mat.friction = 1.0;
  const double radius = 0.5e-3, g = lunar::surface_gravity_dem, tilt = 10.0 * std::numbers::pi / 180.0;
  const double m = sphere_mass(2.0 * radius, mat.density);
  DemSettings s;
  s.domain = {Vec3(-1, -1, -1), Vec3(1, 1, 1)};
  s.skin = 1e-4;
  Dem<LinearSpringDashpot, VelocityVerlet, Gravity> probe({mat}, s, {}, {}, Gravity{});
  probe.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  probe.insert({.position = Vec3(0, 0, 2 * radius), .radius = radius});
  const double dt = 0.95 * probe.critical_time_step();
  s.time_step = dt;
  const Vec3 gvec(g * std::sin(tilt), 0, -g * std::cos(tilt));
  Dem<LinearSpringDashpot, VelocityVerlet, Gravity> sim({mat}, s, {}, {}, Gravity{gvec});
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  const double static_overlap = m * g * std::cos(tilt) / mat.normal_stiffness;
  sim.insert({.position = Vec3(0, 0, radius - 0.5 * static_overlap), .radius = radius});
  auto energy = [&] {
    double pe = 0.0;
    for (Index i = 0; i < sim.grains().size(); ++i) pe += sim.force<Gravity>().potential(sim.grains(), i);
    return sim.kinetic_energy() + sim.contact_energy() + pe;
  };
  const double e0 = energy();
  // energy of the initial normal oscillation (amplitude half the static overlap); near the
  // limit velocity Verlet's measured energy swings by up to 1/(1 - (omega dt/2)^2) ~ 10x it
  const double scale = 0.5 * mat.normal_stiffness * 0.25 * static_overlap * static_overlap;
  double worst = 0.0;
  for (int s2 = 0; s2 < 1000; ++s2) {
    sim.run(1000);
    worst = std::max(worst, std::abs(energy() - e0));
    REQUIRE(sim.grains().position(0).z() < radius);  // never lifts off
  }
  CHECK(worst < 20.0 * scale);
  // it rolled: x = (1/2)(5/7) g sin(tilt) t^2 (rigid rolling, exact for no slip)
  const double t = sim.time();
  CHECK(sim.grains().position(0).x() == regolith::test::rel(0.5 * 5.0 / 7.0 * g * std::sin(tilt) * t * t, 1e-3));
}
