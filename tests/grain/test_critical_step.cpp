// The critical time step is safe: two equal grains in a head-on impact, run at
// the Dem's own critical_time_step(), never separate faster than they met, for both contact
// laws, across stiffness 1e2 - 1e10 N/m (Hertz: Young's moduli 1e6 - 1e14 Pa, the same range
// of contact stiffness S_n = 2 E* sqrt(R* delta) at these overlaps), restitution 0.1 - 1,
// impact speeds, and the phase at which the contact begins inside a step (the quantity
// that decides the sign of velocity Verlet's onset error; grain/timestep.hpp derives the
// bound). Where the step is well resolved the rebound is the law's restitution within the
// integrator's error.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <regolith/grain.hpp>
#include <vector>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::grain;

namespace {
constexpr double radius = 0.5e-3;
const std::vector<double> restitutions{0.1, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99, 0.999, 1.0};
constexpr int phases = 12;  // entry phases per configuration, spread over one step

Material material(double restitution) {
  Material mat = Material::lunar_regolith();
  mat.restitution = restitution;
  mat.friction = 0.0;  // head-on: no tangential motion anyway
  return mat;
}

// Head-on impact at relative speed v: the grains start (3 + phase) steps of approach apart
// and run until they separate; returns the separation speed over v.
template <class Sim>
double rebound(Sim& sim, double v, double phase) {
  const double dt = sim.time_step();
  const double gap = (3.0 + phase) * v * dt;
  sim.insert({.position = Vec3(-radius - 0.5 * gap, 0, 0), .velocity = Vec3(0.5 * v, 0, 0), .radius = radius});
  sim.insert({.position = Vec3(radius + 0.5 * gap, 0, 0), .velocity = Vec3(-0.5 * v, 0, 0), .radius = radius});
  const auto overlap = [&] { return 2.0 * radius - (sim.grains().position(1).x() - sim.grains().position(0).x()); };
  bool touched = false;
  for (int s = 0; s < 100000; ++s) {
    sim.step();
    if (overlap() > 0.0) touched = true;
    if (touched && overlap() <= 0.0) break;
  }
  REQUIRE(touched);
  REQUIRE(overlap() <= 0.0);
  return (sim.grains().velocity(1).x() - sim.grains().velocity(0).x()) / v;
}

DemSettings settings(double dt) {
  DemSettings s;
  s.time_step = dt;
  s.domain = {Vec3(-0.05, -0.05, -0.05), Vec3(0.05, 0.05, 0.05)};
  s.skin = 0.2 * radius;
  return s;
}
// The step the Dem reports as critical for grains of this material and law.
template <class Law>
double reported_critical_step(const Material& mat, const Law& law) {
  Dem<Law, VelocityVerlet> probe({mat}, settings(1e-15), law);
  probe.insert({.position = Vec3::Zero(), .radius = radius});
  return probe.critical_time_step();
}

// Velocity Verlet's onset error can only gain where the dashpot cannot pay for it (e above
// the floor of verlet_impact_step_factor, C = 0.14): there the bound is the onset gain
// sqrt(1 + (omega0 dt)^2 / 4) of the rebound speed (timestep.hpp).
double allowed(double e, double omega_dt) {
  return verlet_impact_step_factor(e) > 0.14 ? 1.0 : std::sqrt(1.0 + omega_dt * omega_dt / 4.0);
}
}  // namespace

TEST_CASE("The critical step factor: 2 sqrt(1 - e^2)/e with margin 0.75, below 1 and above the floor") {
  CHECK(verlet_impact_step_factor(0.1) == doctest::Approx(0.75).epsilon(1e-15));
  CHECK(verlet_impact_step_factor(0.9) == doctest::Approx(0.75 * 2.0 * std::sqrt(1.0 - 0.81) / 0.9).epsilon(1e-14));
  CHECK(verlet_impact_step_factor(1.0) == 0.14);
  // Always inside the stability limit of the damped oscillator.
  for (const double e : restitutions)
    CHECK(verlet_impact_step_factor(e) <
          2.0 * (std::sqrt(1.0 + std::pow(damping_ratio_from_restitution(e), 2)) - damping_ratio_from_restitution(e)));
}

TEST_CASE("A linear spring-dashpot impact at the reported critical step never gains energy, k = 1e2 to 1e10 N/m") {
  double worst = 0.0, worst_ratio_over_e = 0.0;
  int runs = 0;
  for (double k = 1e2; k <= 1.01e10; k *= 10.0) {
    for (const double e : restitutions) {
      Material mat = material(e);
      mat.normal_stiffness = k;
      mat.tangential_stiffness = 2.0 / 7.0 * k;  // the tangential mode at the normal frequency
      const double m_eff = 0.5 * sphere_mass(2.0 * radius, mat.density);
      const double omega = std::sqrt(k / m_eff);
      // Speeds with peak overlaps v/omega of 0.01 % and 1 % of the radius (the law is linear:
      // the rebound depends on omega dt, e and the phase only; both are checked anyway).
      for (const double overlap_fraction : {1e-4, 1e-2}) {
        const double v = overlap_fraction * radius * omega;
        const double dt = reported_critical_step(mat, LinearSpringDashpot{});
        const double omega_dt = omega * dt;
        for (int p = 0; p < phases; ++p) {
          Dem<LinearSpringDashpot, VelocityVerlet> sim({mat}, settings(dt));
          CAPTURE(k);
          CAPTURE(e);
          CAPTURE(v);
          CAPTURE(p);
          const double r = rebound(sim, v, (p + 0.5) / phases);
          CHECK(r <= allowed(e, omega_dt));
          CHECK(r >= 0.0);
          worst = std::max(worst, r);
          if (e < 1.0) worst_ratio_over_e = std::max(worst_ratio_over_e, r / e);
          ++runs;
        }
      }
    }
  }
  MESSAGE(runs, " impacts at the critical step: largest rebound ", worst, " (e = 1), largest rebound / e ",
          worst_ratio_over_e);
}

TEST_CASE("A Hertz-Mindlin impact at the reported critical step never gains energy, E = 1e6 to 1e14 Pa") {
  double worst = 0.0;
  int runs = 0;
  for (double youngs = 1e6; youngs <= 1.01e14; youngs *= 100.0) {
    for (const double e : restitutions) {
      Material mat = material(e);
      mat.youngs_modulus = youngs;
      const double m_eff = 0.5 * sphere_mass(2.0 * radius, mat.density), r_eff = 0.5 * radius;
      const double e_star = 1.0 / (2.0 * (1.0 - mat.poisson_ratio * mat.poisson_ratio) / youngs);
      for (const double overlap_fraction : {1e-4, 1e-2}) {
        // The speed whose elastic Hertz peak overlap is this fraction of the radius.
        const double delta = overlap_fraction * radius;
        const double v = std::sqrt(16.0 * e_star * std::sqrt(r_eff) * std::pow(delta, 2.5) / (15.0 * m_eff));
        const HertzMindlin law{.max_impact_speed = v};
        const double dt = reported_critical_step(mat, law);
        const double omega_dt = std::sqrt(2.0 * e_star * std::sqrt(r_eff * delta) / m_eff) * dt;
        for (const double speed : {v, 0.1 * v}) {  // slower impacts see a softer contact
          for (int p = 0; p < phases; ++p) {
            Dem<HertzMindlin, VelocityVerlet> sim({mat}, settings(dt), law);
            CAPTURE(youngs);
            CAPTURE(e);
            CAPTURE(speed);
            CAPTURE(p);
            const double r = rebound(sim, speed, (p + 0.5) / phases);
            CHECK(r <= allowed(e, omega_dt));
            CHECK(r >= 0.0);
            worst = std::max(worst, r);
            ++runs;
          }
        }
      }
    }
  }
  MESSAGE(runs, " Hertz impacts at the critical step: largest rebound ", worst);
}

namespace {
// Independent reference for the damped Hertz law: the ODE m* delta'' = -(4/3) E* sqrt(R*)
// delta^{3/2} - 2 sqrt(5/6) beta sqrt(S_n m*) delta', S_n = 2 E* sqrt(R* delta), integrated by
// classical RK4 with 20000 steps per contact from delta = 0 to its return to 0 (linear
// interpolation of the crossing); returns the rebound speed over v.
double hertz_rebound_rk4(double e_star, double r_eff, double m_eff, double beta, double v) {
  const double kd = 2.0 * std::sqrt(5.0 / 6.0);
  const auto acc = [&](double d, double dd) {
    const double dp = std::max(d, 0.0);
    const double sn = 2.0 * e_star * std::sqrt(r_eff * dp);
    return -(4.0 / 3.0 * e_star * std::sqrt(r_eff) * dp * std::sqrt(dp) + kd * beta * std::sqrt(sn * m_eff) * dd) /
           m_eff;
  };
  const double h = hertz_contact_time(m_eff, r_eff, e_star, v) / 20000.0;
  double d = 0.0, dd = v;
  for (int s = 0; s < 400000; ++s) {
    const double k1x = dd, k1v = acc(d, dd);
    const double k2x = dd + 0.5 * h * k1v, k2v = acc(d + 0.5 * h * k1x, dd + 0.5 * h * k1v);
    const double k3x = dd + 0.5 * h * k2v, k3v = acc(d + 0.5 * h * k2x, dd + 0.5 * h * k2v);
    const double k4x = dd + h * k3v, k4v = acc(d + h * k3x, dd + h * k3v);
    const double d1 = d + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x),
                 dd1 = dd + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (s > 10 && d1 <= 0.0) return -(dd + (dd1 - dd) * d / (d - d1)) / v;
    d = d1, dd = dd1;
  }
  return -1.0;
}
}  // namespace

TEST_CASE("Well resolved (1/16 of the critical step), impacts rebound with the law's restitution") {
  // Velocity Verlet's errors: the dashpot sees the half-step velocity, which changes the
  // dissipated fraction by O(omega0 dt), i.e. ln(ratio) by O(|ln e| omega0 dt), and the onset
  // error is at most (omega0 dt)^2 / 8 of the speed. Tolerance: e (|ln e| omega0 dt + (omega0 dt)^2 / 4),
  // twice both; the worst of 12 entry phases is compared.
  for (const double e : {0.3, 0.5, 0.8, 0.95, 1.0}) {
    CAPTURE(e);
    const double k = 1e6;
    Material mat = material(e);
    mat.normal_stiffness = k;
    mat.tangential_stiffness = 2.0 / 7.0 * k;
    const double m_eff = 0.5 * sphere_mass(2.0 * radius, mat.density);
    const double omega = std::sqrt(k / m_eff);
    const double dt = reported_critical_step(mat, LinearSpringDashpot{}) / 16.0;
    const double tol = e * (std::abs(std::log(e)) * omega * dt + std::pow(omega * dt, 2) / 4.0);
    for (int p = 0; p < phases; ++p) {
      Dem<LinearSpringDashpot, VelocityVerlet> sim({mat}, settings(dt));
      CHECK(rebound(sim, 0.01 * radius * omega, (p + 0.5) / phases) == doctest::Approx(e).epsilon(tol / e));
    }
  }
  for (const double e : {0.3, 0.5, 0.8, 0.95, 1.0}) {
    CAPTURE(e);
    Material mat = material(e);
    const double m_eff = 0.5 * sphere_mass(2.0 * radius, mat.density), r_eff = 0.5 * radius;
    const double e_star = 1.0 / (2.0 * (1.0 - mat.poisson_ratio * mat.poisson_ratio) / mat.youngs_modulus);
    const double v = 1.0;
    const HertzMindlin law{.max_impact_speed = v};
    const double dt = reported_critical_step(mat, law) / 16.0;
    const double delta = hertz_max_overlap(m_eff, r_eff, e_star, v);
    const double omega_dt = std::sqrt(2.0 * e_star * std::sqrt(r_eff * delta) / m_eff) * dt;
    const double reference = hertz_rebound_rk4(e_star, r_eff, m_eff, damping_ratio_from_restitution(e), v);
    const double tol = reference * (std::abs(std::log(reference)) * omega_dt + omega_dt * omega_dt / 4.0);
    CAPTURE(reference);
    for (int p = 0; p < phases; ++p) {
      Dem<HertzMindlin, VelocityVerlet> sim({mat}, settings(dt), law);
      CHECK(rebound(sim, v, (p + 0.5) / phases) == doctest::Approx(reference).epsilon(tol / reference));
    }
  }
}
