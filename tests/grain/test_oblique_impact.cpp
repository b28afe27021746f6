// Chung & Ooi (2011) tests 6-7: oblique impact of a sphere on a plane, and a sphere
// launched sliding on a plane. References (rigid-body impulse theory with Coulomb
// friction, docs/physics-notes.md E), for a sphere (I = 2/5 m R^2) of restitution e:
// - gross sliding throughout iff tan(theta) >= (7/2) mu (1+e): e_t = 1 - mu (1+e)/tan(theta),
//   R omega' = (5/2) mu (1+e) V_n;
// - with a linear tangential spring k_t = (2/7) k_n and e = 1 the tangential oscillation has
//   the normal period, so a contact that sticks throughout (tan(theta) <= (7/2) mu) ends
//   with the contact-point slip reversed: e_t = 3/7, R omega' = (10/7) V_t (the spring-model
//   counterpart of the rigid-body e_t = 5/7, which the next test recovers for rolling);
// - a spinning sphere dropped on a plane slides throughout iff
//   chi = (7/2) mu (1+e) V_n / (R omega_0) <= 1; its contact-point slip drops by (7/2) mu (1+e) V_n.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <numbers>
#include <regolith/grain.hpp>

using namespace regolith;
using namespace regolith::grain;

namespace {
struct Rebound {
  Vec3 v, w;
};

Rebound impact(const Material& mat, double radius, const Vec3& v0, const Vec3& w0) {
  const double m = sphere_mass(2.0 * radius, mat.density);
  const double tc = std::numbers::pi / std::sqrt(mat.normal_stiffness / m);
  DemSettings s;
  s.time_step = tc / 400.0;
  s.domain = {Vec3(-1, -1, -1), Vec3(1, 1, 1)};
  s.skin = 1e-4;
  Dem<LinearSpringDashpot, VelocityVerlet> sim({mat}, s);
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  sim.insert({.position = Vec3(0, 0, radius + 1e-7), .velocity = v0, .radius = radius, .angular_velocity = w0});
  bool touched = false;
  for (int k = 0; k < 100000; ++k) {
    sim.step();
    const double gap = sim.grains().position(0).z() - radius;
    if (gap < 0.0) touched = true;
    if (touched && gap > 1e-6) break;
  }
  REQUIRE(touched);
  return {sim.grains().velocity(0), sim.grains().angular_velocity(0)};
}
// A rough plane z = 0 under gravity g, stepped at 1/100 of the contact time of a grain of mass m.
Dem<LinearSpringDashpot, VelocityVerlet, Gravity> rough_plane(const Material& mat, double m, double g) {
  DemSettings s;
  s.time_step = std::numbers::pi * std::sqrt(m / mat.normal_stiffness) / 100.0;
  s.domain = {Vec3(-1, -1, -1), Vec3(1, 1, 1)};
  s.skin = 1e-4;
  Dem<LinearSpringDashpot, VelocityVerlet, Gravity> sim({mat}, s, {}, {}, Gravity{Vec3(0, 0, -g)});
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  return sim;
}
}  // namespace

TEST_CASE("Oblique impacts follow the sliding and sticking regimes of impulse theory") {
  Material mat = Material::lunar_regolith();
  mat.normal_stiffness = 8000.0;
  mat.tangential_stiffness = 2.0 / 7.0 * mat.normal_stiffness;
  mat.friction = 0.3;
  const double radius = 0.5e-3, vn = 0.2;
  for (const double e : {1.0, 0.8}) {
    mat.restitution = e;
    const double sliding_from = 3.5 * mat.friction * (1.0 + e);
    for (const double tan_theta : {1.05 * sliding_from, 1.5 * sliding_from, 3.0 * sliding_from, 10.0 * sliding_from}) {
      CAPTURE(e);
      CAPTURE(tan_theta);
      const double vt = vn * tan_theta;
      const auto r = impact(mat, radius, Vec3(vt, 0, -vn), Vec3::Zero());
      CHECK(r.v.z() / vn == regolith::test::rel(e, 0.005));
      CHECK(r.v.x() / vt == regolith::test::rel(1.0 - mat.friction * (1.0 + e) / tan_theta, 0.005));
      // sliding to +x: friction along -x at the contact point -R z spins the sphere about +y
      CHECK(r.w.y() * radius == regolith::test::rel(2.5 * mat.friction * (1.0 + e) * vn, 0.005));
    }
  }
  mat.restitution = 1.0;
  for (const double tan_theta : {0.1, 0.5, 0.9}) {
    CAPTURE(tan_theta);
    const double t = tan_theta * 3.5 * mat.friction;  // below the sticking bound (7/2) mu
    const double vt = vn * t;
    const auto r = impact(mat, radius, Vec3(vt, 0, -vn), Vec3::Zero());
    CHECK(r.v.x() / vt == regolith::test::rel(3.0 / 7.0, 0.005));
    CHECK(r.w.y() * radius == regolith::test::rel(10.0 / 7.0 * vt, 0.005));
  }
}

TEST_CASE("A spinning sphere dropped on a plane loses (7/2) mu (1+e) V_n of contact-point slip when chi <= 1") {
  Material mat = Material::lunar_regolith();
  mat.tangential_stiffness = 2.0 / 7.0 * mat.normal_stiffness;
  mat.friction = 0.2;
  mat.restitution = 0.8;
  const double radius = 0.5e-3, vn = 0.1;
  for (const double chi : {0.2, 0.5, 0.9}) {
    CAPTURE(chi);
    const double omega0 = 3.5 * mat.friction * (1.0 + mat.restitution) * vn / (chi * radius);
    const auto r = impact(mat, radius, Vec3(0, 0, -vn), Vec3(0, omega0, 0));
    // contact-point slip u = v_x - R w_y (contact point at -R z)
    const double u0 = -radius * omega0, u1 = r.v.x() - radius * r.w.y();
    CHECK((u1 - u0) == regolith::test::rel(3.5 * mat.friction * (1.0 + mat.restitution) * vn, 0.005));
  }
}

TEST_CASE("A sphere launched sliding on a rough plane rolls at 5/7 of its speed from t = 2 v0 / (7 mu g)") {
  Material mat = Material::lunar_regolith();  // k_t = k_n as in Table II
  mat.restitution = 0.5;
  mat.friction = 0.2;
  const double radius = 0.5e-3, v0 = 0.1, g = lunar::surface_gravity_dem;
  const double m = sphere_mass(2.0 * radius, mat.density);
  auto sim = rough_plane(mat, m, g);
  // start at the static overlap m g / k_n so the sphere stays in contact
  sim.insert(
      {.position = Vec3(0, 0, radius - m * g / mat.normal_stiffness), .velocity = Vec3(v0, 0, 0), .radius = radius});
  const double t_roll = 2.0 * v0 / (7.0 * mat.friction * g), v_roll = 5.0 / 7.0 * v0;
  double prev_slip = v0, t_cross = -1.0, v_cross = 0.0;
  while (sim.time() < 2.0 * t_roll) {
    const double t0 = sim.time(), vx0 = sim.grains().velocity(0).x();
    sim.step();
    const double slip = sim.grains().velocity(0).x() - radius * sim.grains().angular_velocity(0).y();
    if (t_cross < 0.0 && prev_slip > 0.0 && slip <= 0.0) {
      const double f = prev_slip / (prev_slip - slip);
      t_cross = t0 + f * sim.time_step();
      v_cross = vx0 + f * (sim.grains().velocity(0).x() - vx0);
    }
    prev_slip = slip;
  }
  CHECK(t_cross == regolith::test::rel(t_roll, 0.005));
  CHECK(v_cross == regolith::test::rel(v_roll, 0.005));
  // rolling persists (elastic tangential spring, no rolling resistance)
  CHECK(sim.grains().velocity(0).x() == regolith::test::rel(v_roll, 0.005));
}

TEST_CASE("A sphere that does not rotate slides to rest at the Coulomb deceleration mu g (the reference's grains)") {
  // GrainInit::rotates = false: infinite moment of inertia, so friction never spins the grain
  // up to rolling; it decelerates at mu g throughout and stops after t = v0 / (mu g), having
  // slid v0^2 / (2 mu g) (a block on a rough plane).
  Material mat = Material::lunar_regolith();
  mat.restitution = 0.5;
  mat.friction = 0.2;
  const double radius = 0.5e-3, v0 = 0.1, g = lunar::surface_gravity_dem;
  const double m = sphere_mass(2.0 * radius, mat.density);
  auto sim = rough_plane(mat, m, g);
  sim.insert({.position = Vec3(0, 0, radius - m * g / mat.normal_stiffness),
              .velocity = Vec3(v0, 0, 0),
              .radius = radius,
              .angular_velocity = Vec3(0, 3.0, 0),  // ignored: the grain does not rotate
              .rotates = false});
  CHECK_FALSE(sim.grains().rotates(0));
  CHECK(sim.grains().angular_velocity(0).norm() == 0.0);
  const double a = mat.friction * g, t_stop = v0 / a, x_stop = v0 * v0 / (2.0 * a);
  double t_half = -1.0;
  while (sim.time() < 1.5 * t_stop) {
    sim.step();
    if (t_half < 0.0 && sim.grains().velocity(0).x() <= 0.5 * v0) t_half = sim.time();
  }
  CHECK(sim.grains().angular_velocity(0).norm() == 0.0);
  CHECK(t_half == regolith::test::rel(0.5 * t_stop, 0.005));                  // constant deceleration mu g
  CHECK(sim.grains().position(0).x() == regolith::test::rel(x_stop, 0.005));  // at rest where kinematics says
  CHECK(std::abs(sim.grains().velocity(0).x()) < 1e-3 * v0);
}
