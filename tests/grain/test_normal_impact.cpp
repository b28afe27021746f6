// Chung & Ooi (2011) test 1-2: normal impact of a sphere on a wall and of two spheres.
// References: the linear spring-dashpot closed forms of docs/physics-notes.md E (contact ending at
// delta = 0): e = exp(-pi zeta / sqrt(1 - zeta^2)), t_c = pi / (omega0 sqrt(1 - zeta^2));
// and Hertz' delta_max and t_c for an elastic impact.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <numbers>
#include <regolith/grain.hpp>

using namespace regolith;
using namespace regolith::grain;

namespace {

struct ImpactResult {
  double restitution;   // |v_n after| / |v_n before|
  double contact_time;  // s, from interpolated zero crossings of the overlap
  double max_overlap;   // m
};

// Runs until the contact is over and the grains separate; `overlap()` returns the signed
// overlap, `approach()` the normal approach speed.
template <class Sim, class Overlap, class Speed>
ImpactResult measure(Sim& sim, Overlap overlap, Speed normal_speed, double v_in) {
  double prev = overlap(sim), t_start = -1.0, t_end = -1.0, dmax = 0.0;
  for (int s = 0; s < 200000 && t_end < 0.0; ++s) {
    const double t0 = sim.time();
    sim.step();
    const double now = overlap(sim);
    dmax = std::max(dmax, now);
    if (prev <= 0.0 && now > 0.0) t_start = t0 + sim.time_step() * (-prev) / (now - prev);
    if (prev > 0.0 && now <= 0.0) t_end = t0 + sim.time_step() * prev / (prev - now);
    prev = now;
  }
  REQUIRE(t_start >= 0.0);
  REQUIRE(t_end > t_start);
  sim.step();
  return {normal_speed(sim) / v_in, t_end - t_start, dmax};
}

}  // namespace

TEST_CASE(
    "A linear spring-dashpot sphere rebounds from a wall with the set restitution after the analytic contact time") {
  for (const double e : {0.5, 0.8, 0.95, 1.0}) {
    CAPTURE(e);
    Material mat = Material::lunar_regolith();  // Table II: 2700 kg/m^3, k = 8000 N/m
    mat.restitution = e;
    const double radius = 0.5e-3, v_in = 0.1;
    const double m = sphere_mass(2.0 * radius, mat.density);
    const double zeta = damping_ratio_from_restitution(e);
    const double tc = std::numbers::pi / (std::sqrt(mat.normal_stiffness / m) * std::sqrt(1.0 - zeta * zeta));
    DemSettings s;
    s.time_step = tc / 200.0;
    s.domain = {Vec3(-1e-2, -1e-2, -1e-2), Vec3(1e-2, 1e-2, 1e-2)};
    s.skin = 1e-4;
    Dem<LinearSpringDashpot, VelocityVerlet> sim({mat}, s);
    sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
    sim.insert({.position = Vec3(0, 0, radius + 2e-6), .velocity = Vec3(0, 0, -v_in), .radius = radius});
    auto overlap = [&](const auto& d) { return radius - d.grains().position(0).z(); };
    auto speed = [&](const auto& d) { return d.grains().velocity(0).z(); };
    const auto r = measure(sim, overlap, speed, v_in);
    CHECK(r.restitution == regolith::test::rel(e, 0.005));
    CHECK(r.contact_time == regolith::test::rel(tc, 0.005));
  }
}

TEST_CASE(
    "Two equal linear spring-dashpot spheres rebound with the set restitution after the contact time of m* = m/2") {
  for (const double e : {0.5, 0.8, 1.0}) {
    CAPTURE(e);
    Material mat = Material::lunar_regolith();
    mat.restitution = e;
    const double radius = 0.5e-3, v = 0.05;
    const double m_eff = 0.5 * sphere_mass(2.0 * radius, mat.density);
    const double zeta = damping_ratio_from_restitution(e);
    const double tc = std::numbers::pi / (std::sqrt(mat.normal_stiffness / m_eff) * std::sqrt(1.0 - zeta * zeta));
    DemSettings s;
    s.time_step = tc / 200.0;
    s.domain = {Vec3(-1e-2, -1e-2, -1e-2), Vec3(1e-2, 1e-2, 1e-2)};
    s.skin = 1e-4;
    s.sort_every = 0;
    Dem<LinearSpringDashpot, VelocityVerlet> sim({mat}, s);
    sim.insert({.position = Vec3(-radius - 1e-6, 0, 0), .velocity = Vec3(v, 0, 0), .radius = radius});
    sim.insert({.position = Vec3(radius + 1e-6, 0, 0), .velocity = Vec3(-v, 0, 0), .radius = radius});
    auto overlap = [&](const auto& d) {
      return 2.0 * radius - (d.grains().position(1) - d.grains().position(0)).norm();
    };
    auto speed = [&](const auto& d) { return d.grains().velocity(1).x() - d.grains().velocity(0).x(); };
    const auto r = measure(sim, overlap, speed, 2.0 * v);
    CHECK(r.restitution == regolith::test::rel(e, 0.005));
    CHECK(r.contact_time == regolith::test::rel(tc, 0.005));
    // momentum is conserved exactly by the half-list reaction
    CHECK(std::abs(sim.grains().velocity(0).x() + sim.grains().velocity(1).x()) < 1e-15);
  }
}

TEST_CASE("An elastic Hertz impact lasts the Hertz contact time and reaches the Hertz maximum overlap") {
  Material mat = Material::lunar_regolith();
  mat.restitution = 1.0;
  mat.youngs_modulus = 7.0e10;
  mat.poisson_ratio = 0.25;
  const double radius = 0.5e-3, v_in = 1.0;
  const double m = sphere_mass(2.0 * radius, mat.density);
  // sphere on a rigid-wall of the same material: E* from both sides
  const double e_star = 1.0 / (2.0 * (1.0 - 0.25 * 0.25) / 7.0e10);
  const double tc = hertz_contact_time(m, radius, e_star, v_in);
  const double dmax = hertz_max_overlap(m, radius, e_star, v_in);
  DemSettings s;
  s.time_step = tc / 400.0;
  s.domain = {Vec3(-1e-2, -1e-2, -1e-2), Vec3(1e-2, 1e-2, 1e-2)};
  s.skin = 1e-4;
  Dem<HertzMindlin, VelocityVerlet> sim({mat}, s, HertzMindlin{.max_impact_speed = 2.0});
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  sim.insert({.position = Vec3(0, 0, radius + 1e-7), .velocity = Vec3(0, 0, -v_in), .radius = radius});
  auto overlap = [&](const auto& d) { return radius - d.grains().position(0).z(); };
  auto speed = [&](const auto& d) { return d.grains().velocity(0).z(); };
  const auto r = measure(sim, overlap, speed, v_in);
  CHECK(r.contact_time == regolith::test::rel(tc, 0.005));
  CHECK(r.max_overlap == regolith::test::rel(dmax, 0.005));
  CHECK(r.restitution == regolith::test::rel(1.0, 0.001));
}

TEST_CASE("A damped Hertz-Mindlin impact rebounds close to the set restitution") {
  // Tsuji's damping gives e close to, not exactly, the set value (the nonlinear dashpot):
  // within 2% for e = 0.8 (Antypov & Elliott 2011 give the exact map).
  Material mat = Material::lunar_regolith();
  mat.restitution = 0.8;
  const double radius = 0.5e-3, v_in = 1.0;
  const double m = sphere_mass(2.0 * radius, mat.density);
  const double e_star = 1.0 / (2.0 * (1.0 - 0.25 * 0.25) / 7.0e10);
  DemSettings s;
  s.time_step = hertz_contact_time(m, radius, e_star, v_in) / 400.0;
  s.domain = {Vec3(-1e-2, -1e-2, -1e-2), Vec3(1e-2, 1e-2, 1e-2)};
  s.skin = 1e-4;
  Dem<HertzMindlin, VelocityVerlet> sim({mat}, s, HertzMindlin{.max_impact_speed = 2.0});
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  sim.insert({.position = Vec3(0, 0, radius + 1e-7), .velocity = Vec3(0, 0, -v_in), .radius = radius});
  auto overlap = [&](const auto& d) { return radius - d.grains().position(0).z(); };
  auto speed = [&](const auto& d) { return d.grains().velocity(0).z(); };
  const auto r = measure(sim, overlap, speed, v_in);
  CHECK(r.restitution == regolith::test::rel(0.8, 0.02));
}
