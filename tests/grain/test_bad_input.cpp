// Bad input to grain/ free functions and value types (the Dem engine has its own checks in
// its constructor): regolith::invalid_argument naming the parameter.
#include <doctest/doctest.h>

#include <regolith/grain/dem.hpp>

#include "bad_input.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <regolith/grain/forces.hpp>
#include <regolith/grain/grains.hpp>
#include <regolith/grain/material.hpp>
#include <regolith/grain/timestep.hpp>

using namespace regolith;
using namespace regolith::grain;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

TEST_CASE("damping_ratio_from_restitution needs e in (0, 1]: e > 1 would be a contact that gains energy") {
  CHECK_THROWS_NAMING(damping_ratio_from_restitution(1.5), invalid_argument, "restitution = 1.5 (valid range: (0, 1])");
  CHECK_THROWS_NAMING(damping_ratio_from_restitution(0.0), invalid_argument, "restitution = 0");
  CHECK_THROWS_NAMING(damping_ratio_from_restitution(-0.2), invalid_argument, "restitution");
  CHECK_THROWS_NAMING(damping_ratio_from_restitution(kNaN), invalid_argument, "restitution = nan");
  CHECK(damping_ratio_from_restitution(1.0) == 0.0);
  // zeta(e) against the closed form at e = 0.8: -ln e / sqrt(pi^2 + ln^2 e).
  CHECK(damping_ratio_from_restitution(0.8) ==
        doctest::Approx(-std::log(0.8) / std::sqrt(std::numbers::pi * std::numbers::pi + std::log(0.8) * std::log(0.8)))
            .epsilon(1e-15));
}

TEST_CASE("Material::validate and pair_properties name the bad field") {
  Material m;
  m.restitution = 1.2;
  CHECK_THROWS_NAMING(m.validate(), invalid_argument, "Material::restitution = 1.2");
  CHECK_THROWS_NAMING(pair_properties(m, Material{}), invalid_argument, "Material::restitution");
  m = Material{};
  m.density = 0.0;
  CHECK_THROWS_NAMING(pair_properties(Material{}, m), invalid_argument, "Material::density");
  m = Material{};
  m.poisson_ratio = 0.7;
  CHECK_THROWS_NAMING(m.validate(), invalid_argument, "Material::poisson_ratio");
  m = Material{};
  m.friction = -0.1;
  CHECK_THROWS_NAMING(m.validate(), invalid_argument, "Material::friction");
  m = Material{};
  m.youngs_modulus = kNaN;
  CHECK_THROWS_NAMING(m.validate(), invalid_argument, "Material::youngs_modulus");
}

TEST_CASE("time-step helpers refuse non-physical arguments") {
  CHECK_THROWS_NAMING(sphere_mass(-1e-3, 2700.0), invalid_argument, "diameter");
  CHECK_THROWS_NAMING(sphere_mass(1e-3, 0.0), invalid_argument, "density");
  CHECK_THROWS_NAMING(undamped_period(0.0, 1.0), invalid_argument, "stiffness");
  CHECK_THROWS_NAMING(undamped_period(1.0, kNaN), invalid_argument, "mass");
  CHECK_THROWS_NAMING(lsd_contact_time(8000.0, 1e-6, 1.0), invalid_argument, "damping ratio zeta = 1");
  CHECK_THROWS_NAMING(lsd_restitution(-0.1), invalid_argument, "damping ratio zeta");
  CHECK_THROWS_NAMING(lsd_critical_time_step(8000.0, 1e-6, 2.0), invalid_argument, "restitution = 2");
  CHECK_THROWS_NAMING(lsd_critical_time_step(-8000.0, 1e-6, 0.8), invalid_argument, "stiffness");
  CHECK_THROWS_NAMING(hertz_contact_time(1e-6, 1e-3, 7e10, 0.0), invalid_argument, "impact speed");
  CHECK_THROWS_NAMING(hertz_max_overlap(1e-6, -1e-3, 7e10, 1.0), invalid_argument, "effective radius");
  CHECK_THROWS_NAMING(hertz_max_overlap(1e-6, 1e-3, 0.0, 1.0), invalid_argument, "effective Young's modulus");
  CHECK_THROWS_NAMING(hertz_max_overlap(1e-6, 1e-3, 7e10, -1.0), invalid_argument, "impact speed");
  CHECK_THROWS_NAMING(plume_surface_time_step(0.0), invalid_argument, "diameter");
  CHECK_THROWS_NAMING(plume_surface_time_step(1e-3, 2700.0, 0.0), invalid_argument, "stiffness");
}

TEST_CASE("Grains::add refuses non-finite positions and velocities and non-positive sizes") {
  Grains g;
  GrainInit gi;
  gi.position = Vec3(0, kNaN, 0);
  CHECK_THROWS_NAMING(g.add(gi, 2700.0), invalid_argument, "grain position [m][1] = nan");
  gi = GrainInit{};
  gi.velocity = Vec3(std::numeric_limits<double>::infinity(), 0, 0);
  CHECK_THROWS_NAMING(g.add(gi, 2700.0), invalid_argument, "grain velocity [m/s][0] = inf");
  gi = GrainInit{};
  gi.angular_velocity = Vec3(0, 0, kNaN);
  CHECK_THROWS_NAMING(g.add(gi, 2700.0), invalid_argument, "grain angular velocity");
  gi = GrainInit{};
  gi.radius = 0.0;
  CHECK_THROWS_NAMING(g.add(gi, 2700.0), invalid_argument, "grain radius");
  gi = GrainInit{};
  CHECK_THROWS_NAMING(g.add(gi, -1.0), invalid_argument, "grain density");
  gi.temperature = 0.0;
  CHECK_THROWS_NAMING(g.add(gi, 2700.0), invalid_argument, "grain temperature");
  CHECK(g.size() == 0);  // nothing half-added
}

TEST_CASE("grain stores refuse negative or absurd sizes before allocating") {
  Grains g;
  volatile Index minus_five = -5;  // not constant-folded into the allocation (GCC 12 -Wstringop-overflow)
  CHECK_THROWS_NAMING(g.reserve(minus_five), invalid_argument, "grains to reserve = -5");
  CHECK_THROWS_NAMING(g.reserve(Index{1} << 50), invalid_argument, "grains to reserve = 1125899906842624");
  FieldForce f;
  volatile Index minus_one = -1;  // not constant-folded into the allocation (GCC 12 -Wstringop-overflow)
  CHECK_THROWS_NAMING(f.resize(minus_one), invalid_argument, "FieldForce grains = -1");
}

TEST_CASE("Dem::outlet_count names the wall index and its range (no std::out_of_range)") {
  DemSettings settings;
  settings.time_step = 1e-6;
  settings.domain = {Vec3::Constant(-0.1), Vec3::Constant(0.1)};
  Dem<LinearSpringDashpot> sim({Material::lunar_regolith()}, settings);
  const int outlet = sim.add_wall(Wall::outlet(Vec3(0.05, 0, 0), -Vec3::UnitX(), "right"));
  CHECK(sim.outlet_count(outlet) == 0);
  CHECK_THROWS_NAMING(static_cast<void>(sim.outlet_count(outlet + 1)), regolith::invalid_argument, "wall");
}

TEST_CASE(
    "verlet_stability_limit and verlet_impact_limit refuse a massless or springless oscillator and negative damping") {
  CHECK_THROWS_NAMING(verlet_stability_limit(8000.0, 0.0, 0.1), invalid_argument, "mass [kg] = 0");
  CHECK_THROWS_NAMING(verlet_stability_limit(8000.0, -1e-6, 0.1), invalid_argument, "mass [kg] = -1e-6");
  CHECK_THROWS_NAMING(verlet_stability_limit(0.0, 1e-6, 0.1), invalid_argument, "stiffness [N/m] = 0");
  CHECK_THROWS_NAMING(verlet_stability_limit(kNaN, 1e-6, 0.1), invalid_argument, "stiffness [N/m] = nan");
  CHECK_THROWS_NAMING(verlet_stability_limit(8000.0, 1e-6, -0.1), invalid_argument, "damping ratio zeta = -0.1");
  CHECK_THROWS_NAMING(verlet_stability_limit(8000.0, 1e-6, kNaN), invalid_argument, "damping ratio zeta = nan");
  CHECK_THROWS_NAMING(verlet_impact_limit(8000.0, 0.0, 0.5), invalid_argument, "mass [kg] = 0");
  CHECK_THROWS_NAMING(verlet_impact_limit(-8000.0, 1e-6, 0.5), invalid_argument, "stiffness [N/m] = -8000");
  CHECK_THROWS_NAMING(verlet_impact_limit(8000.0, 1e-6, kNaN), invalid_argument, "restitution = nan");
  // The undamped limit is 2/omega0 (PHYSICS-NOTES E), the critically damped one (sqrt 2 - 1) 2/omega0.
  CHECK(verlet_stability_limit(8000.0, 2e-6, 0.0) == doctest::Approx(2.0 / std::sqrt(8000.0 / 2e-6)).epsilon(1e-15));
  CHECK(verlet_stability_limit(8000.0, 2e-6, 1.0) ==
        doctest::Approx((std::sqrt(2.0) - 1.0) * 2.0 / std::sqrt(8000.0 / 2e-6)).epsilon(1e-15));
}

namespace {
DemSettings millisecond_settings() {
  DemSettings settings;
  settings.time_step = 1e-3;
  settings.domain = {Vec3::Constant(-0.1), Vec3::Constant(0.1)};
  return settings;
}
}  // namespace

TEST_CASE("HertzMindlin refuses a bound impact speed <= 0 or non-finite: its critical step would be unbounded") {
  const DemSettings settings = millisecond_settings();
  const Material m = Material::lunar_regolith();
  const PairProperties pp = pair_properties(m, m);
  // A Hertz contact at impact speed v has omega0 ~ v^{1/5}: the step bound of v = 0 would be
  // infinite, so a 1 ms step for 1 mm grains would pass. Refused when the law is used.
  for (const double v : {0.0, -1.0, kNaN, std::numeric_limits<double>::infinity()}) {
    CAPTURE(v);
    CHECK_THROWS_NAMING(HertzMindlin{v}.params(pp), invalid_argument, "HertzMindlin::max_impact_speed [m/s]");
    CHECK_THROWS_NAMING((Dem<HertzMindlin>({m}, settings, HertzMindlin{v})), invalid_argument,
                        "HertzMindlin::max_impact_speed [m/s]");
  }
  // With a bound speed the 1 ms step is refused for a 1 mm grain: its critical step is below
  // the Hertz contact time of a 1 m/s impact (closed form, ~10 us).
  Dem<HertzMindlin> hertz({m}, settings, HertzMindlin{1.0});
  GrainInit g;
  g.radius = 0.5e-3;
  CHECK_THROWS_NAMING(hertz.insert(g), invalid_argument, "DEM time step [s] = 0.001");
  const double mass = m.density * 4.0 / 3.0 * std::numbers::pi * std::pow(g.radius, 3);
  CHECK(hertz.critical_step_for(g.radius) < hertz_contact_time(0.5 * mass, 0.5 * g.radius, pp.effective_youngs, 1.0));
  CHECK_THROWS_NAMING(HertzMindlin{1.0}.critical_step(HertzMindlin{1.0}.params(pp), 0.0, 1e-3), invalid_argument,
                      "effective mass [kg] = 0");
  CHECK_THROWS_NAMING(HertzMindlin{1.0}.critical_step(HertzMindlin{1.0}.params(pp), 1e-6, -1e-3), invalid_argument,
                      "effective radius [m] = -0.001");
}

TEST_CASE("LinearSpringDashpot refuses a negative or non-finite tangential rate and a non-finite normal one") {
  const DemSettings settings = millisecond_settings();
  const Material m = Material::lunar_regolith();
  const PairProperties pp = pair_properties(m, m);
  // A negative tangential dashpot pushes the sliding contact along (energy from nothing).
  CHECK_THROWS_NAMING((LinearSpringDashpot{-1.0, -5.0}.params(pp)), invalid_argument,
                      "LinearSpringDashpot::gamma_t [1/s] = -5");
  CHECK_THROWS_NAMING((Dem<LinearSpringDashpot>({m}, settings, LinearSpringDashpot{-1.0, -5.0})), invalid_argument,
                      "LinearSpringDashpot::gamma_t [1/s] = -5");
  CHECK_THROWS_NAMING((LinearSpringDashpot{-1.0, kNaN}.params(pp)), invalid_argument, "LinearSpringDashpot::gamma_t");
  // gamma_n < 0 selects the damping from the restitution; NaN or inf is no choice at all.
  CHECK_THROWS_NAMING((LinearSpringDashpot{kNaN, 0.0}.params(pp)), invalid_argument,
                      "LinearSpringDashpot::gamma_n [1/s] = nan");
  CHECK_THROWS_NAMING((LinearSpringDashpot{std::numeric_limits<double>::infinity(), 0.0}.params(pp)), invalid_argument,
                      "LinearSpringDashpot::gamma_n [1/s] = inf");
  CHECK_NOTHROW(static_cast<void>(LinearSpringDashpot{-1.0, 0.0}.params(pp)));
  CHECK_NOTHROW(static_cast<void>(LinearSpringDashpot{50.0, 10.0}.params(pp)));
}
