// Walls, outlets, the external-force hook and run-time failures.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <regolith/grain.hpp>
#include <string>

using namespace regolith;
using namespace regolith::grain;

namespace {
DemSettings box_settings(double dt) {
  DemSettings s;
  s.time_step = dt;
  s.domain = {Vec3::Constant(-0.1), Vec3::Constant(0.1)};
  s.skin = 1e-4;
  return s;
}
}  // namespace

TEST_CASE("An ideal elastic wall returns a bouncing grain to its drop height") {
  // the reference's rebound on non-outlet surfaces: mirror position and velocity
  const double g = lunar::surface_gravity_dem, r = 0.5e-3, h = 0.02, dt = 1e-5;
  Dem<NoContact, VelocityVerlet, Gravity> sim({Material::lunar_regolith()}, box_settings(dt), {}, {}, Gravity{});
  sim.add_wall(Wall::elastic(Vec3::Zero(), Vec3::UnitZ(), "floor"));
  sim.insert({.position = Vec3(0, 0, r + h), .radius = r});
  const double period = 2.0 * std::sqrt(2.0 * h / g);
  double top = 0.0;
  while (sim.time() < 2.5 * period) {
    sim.step();
    if (sim.time() > 1.5 * period) top = std::max(top, sim.grains().position(0).z() - r);
    CHECK(sim.grains().position(0).z() >= r);
  }
  // velocity Verlet is exact for constant gravity; the reflection within a step costs at
  // most g dt^2 of height per bounce
  CHECK(std::abs(top - h) < 4.0 * g * dt * dt + g * dt * dt);
}

TEST_CASE("Outlets remove the grains that cross them, count them and hand over their state") {
  const double r = 0.5e-3;
  Dem<LinearSpringDashpot, VelocityVerlet> sim({Material::lunar_regolith()}, box_settings(1e-6));
  const int outlet = sim.add_wall(Wall::outlet(Vec3(0.01, 0, 0), -Vec3::UnitX(), "right"));
  for (int k = 0; k < 5; ++k)
    sim.insert({.position = Vec3(0.0, 3e-3 * k, 0), .velocity = Vec3(1.0 + k, 0, 0), .radius = r});
  sim.insert({.position = Vec3(0.0, 0.02, 0), .velocity = Vec3(-1, 0, 0), .radius = r});  // moves away
  sim.run(20000);  // 20 ms: all five cross x = 0.01 m
  CHECK(sim.outlet_count(outlet) == 5);
  CHECK(sim.grains().size() == 1);
  REQUIRE(sim.departures().size() == 5);
  for (const auto& d : sim.departures()) {
    CHECK(d.wall == outlet);
    CHECK(d.position.x() >= 0.01);
    CHECK(d.radius == r);
    CHECK(d.velocity.x() == regolith::test::rel(1.0 + static_cast<double>(d.id), 1e-12));
    // crossing time = 0.01 m / v, within one step
    CHECK(std::abs(d.time - 0.01 / d.velocity.x()) <= 1.01e-6);
  }
  const auto taken = sim.take_departures();
  CHECK(taken.size() == 5);
  CHECK(sim.departures().empty());
}

TEST_CASE("The field hook applies a per-grain force and heat rate that follow their grains") {
  // constant force F: x = F t^2 / (2 m); heat Q: dT = Q t / (m c_p)
  Material mat = Material::lunar_regolith();
  // 5e-6 s: omega0 dt = 0.53 for a pair of the small grains, inside the critical step
  // C(0.8) = 0.75 (1e-5 s, omega0 dt = 1.06, would be stable but not impact-safe).
  const double r = 0.5e-3, dt = 5e-6;
  Dem<LinearSpringDashpot, VelocityVerlet, FieldForce> sim({mat}, box_settings(dt));
  sim.insert({.position = Vec3(0, 0, 0), .radius = r});
  sim.insert({.position = Vec3(0.02, 0, 0), .radius = 2 * r});
  auto& field = sim.force<FieldForce>();
  field.resize(2);
  field.force.col(0) = Eigen::Array3d(1e-6, 0, 0);
  field.force.col(1) = Eigen::Array3d(0, 2e-6, 0);
  field.heat = {1e-4, 0.0};
  const double T0 = sim.grains().temperature(0);
  sim.run(1000);
  const double t = sim.time();
  const double m0 = sim.grains().mass(0), m1 = sim.grains().mass(1);
  CHECK(sim.grains().position(0).x() == regolith::test::rel(0.5 * 1e-6 / m0 * t * t, 1e-10));
  CHECK(sim.grains().position(1).y() == regolith::test::rel(0.5 * 2e-6 / m1 * t * t, 1e-10));
  // (the rise is 4e-6 of T0: round-off in T0 + dT limits the comparison to ~1e-8)
  CHECK(sim.grains().temperature(0) - T0 == regolith::test::rel(1e-4 * t / (m0 * mat.specific_heat), 1e-6));
  CHECK(sim.grains().temperature(1) == T0);
}

TEST_CASE("An overlap beyond the set fraction of the radius throws numerical_error naming the pair") {
  const double r = 0.5e-3;
  DemSettings s = box_settings(1e-7);
  s.max_overlap_fraction = 0.2;
  Dem<LinearSpringDashpot, VelocityVerlet> sim({Material::lunar_regolith()}, s);
  sim.insert({.position = Vec3(0, 0, 0), .radius = r});
  sim.insert({.position = Vec3(0.01, 0, 0), .radius = r});
  sim.insert({.position = Vec3(0.01 + 1.7 * r, 0, 0), .radius = r});  // overlap 0.3 R with id 1
  try {
    sim.step();
    FAIL("no exception");
  } catch (const regolith::numerical_error& e) {
    const std::string what = e.what();
    CHECK(what.find("id 1") != std::string::npos);
    CHECK(what.find("id 2") != std::string::npos);
    const auto at = what.find("overlap / radius = ");
    REQUIRE(at != std::string::npos);
    CHECK(std::stod(what.substr(at + 19)) == regolith::test::rel(0.3, 1e-9));
  }
  // a grain pushed into a contact wall likewise names the wall
  Dem<LinearSpringDashpot, VelocityVerlet> walled({Material::lunar_regolith()}, s);
  walled.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ(), 0, "floor"));
  walled.insert({.position = Vec3(0, 0, 0.5 * r), .radius = r});
  CHECK_THROWS_WITH_AS(walled.step(), doctest::Contains("'floor'"), regolith::numerical_error);
}

TEST_CASE("Bad set-up input is refused with invalid_argument") {
  CHECK_THROWS_AS(Wall::contact(Vec3::Zero(), Vec3::Zero()), regolith::invalid_argument);
  Material bad = Material::lunar_regolith();
  bad.restitution = 1.5;
  CHECK_THROWS_AS((Dem<>({bad}, box_settings(1e-6))), regolith::invalid_argument);
  Dem<> sim({Material::lunar_regolith()}, box_settings(1e-6));
  CHECK_THROWS_AS(sim.insert({.radius = -1.0}), regolith::invalid_argument);
  CHECK_THROWS_AS(sim.insert({.material = 3}), regolith::invalid_argument);
}
