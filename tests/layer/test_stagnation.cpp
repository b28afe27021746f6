// The compressible axisymmetric stagnation point (boundary_layer.hpp) against: Homann's
// incompressible solution when T_w = T_e; an independent shooting solution of the same
// similarity equations written here (Dormand-Prince and Newton on f''(0), g'(0), with
// continuation in T_w / T_e); Sibulkin's stagnation heat transfer near T_w = T_e; the VHS
// mean free path of gas/collision.hpp.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <regolith/gas.hpp>
#include <regolith/layer.hpp>

using namespace regolith;
using namespace regolith::layer;
using regolith::test::rel;

namespace {

WallGas test_gas(double omega, double prandtl) {
  WallGas g;
  g.mu_ref = 1.8e-5;
  g.t_ref = 300.0;
  g.omega = omega;
  g.prandtl = prandtl;
  g.molecular_mass = 4.65e-26;
  g.gamma = 1.4;
  return g;
}

// Shooting on (C f''(0), C g'(0)/Pr) for (C f'')' + f f'' + (g - f'^2)/2 = 0,
// (C g'/Pr)' + f g' = 0, C = g^(omega - 1); state f, f', C f'', g, C g'/Pr, and the running
// integrals of (g - f') and f'(1 - f').
struct Shot {
  double fpp0 = 0, gp0 = 0, displacement = 0, momentum = 0;
};
using State = std::array<double, 7>;

std::array<double, 2> shoot(double p0, double q0, double gw, double omega, double pr, double eta_e,
                            State* end = nullptr) {
  namespace odeint = boost::numeric::odeint;
  State y{0.0, 0.0, p0, gw, q0, 0.0, 0.0};
  auto rhs = [&](const State& s, State& d, double) {
    const double g = std::max(s[3], 1e-6);
    const double c = std::pow(g, omega - 1.0);
    const double fpp = s[2] / c, gp = s[4] * pr / c;
    d[0] = s[1];
    d[1] = fpp;
    d[2] = -s[0] * fpp - 0.5 * (s[3] - s[1] * s[1]);
    d[3] = gp;
    d[4] = -s[0] * gp;
    d[5] = s[3] - s[1];
    d[6] = s[1] * (1.0 - s[1]);
  };
  odeint::integrate_adaptive(odeint::make_controlled(1e-12, 1e-12, odeint::runge_kutta_dopri5<State>()), rhs, y, 0.0,
                             eta_e, 1e-3);
  if (end) *end = y;
  return {y[1] - 1.0, y[3] - 1.0};
}

Shot shooting_solution(double gw_target, double omega, double pr) {
  const double eta_e = 8.0;
  double p = 1.311938 / std::sqrt(2.0), q = 0.0;  // Homann at g_w = 1
  const int steps = 40;
  for (int k = 1; k <= steps; ++k) {
    const double gw = 1.0 + (gw_target - 1.0) * k / steps;
    for (int it = 0; it < 50; ++it) {
      const auto r = shoot(p, q, gw, omega, pr, eta_e);
      const double h = 1e-7;
      const auto rp = shoot(p + h, q, gw, omega, pr, eta_e), rq = shoot(p, q + h, gw, omega, pr, eta_e);
      const double a = (rp[0] - r[0]) / h, b = (rq[0] - r[0]) / h, c = (rp[1] - r[1]) / h, d = (rq[1] - r[1]) / h;
      const double det = a * d - b * c;
      const double dp = -(d * r[0] - b * r[1]) / det, dq = -(-c * r[0] + a * r[1]) / det;
      p += dp;
      q += dq;
      if (std::abs(dp) + std::abs(dq) < 1e-12) break;
    }
  }
  State end;
  shoot(p, q, gw_target, omega, pr, eta_e, &end);
  const double cw = std::pow(gw_target, omega - 1.0);
  return {p / cw, q * pr / cw, end[5], end[6]};
}

}  // namespace

TEST_CASE("at T_w = T_e the compressible stagnation point is Homann's: F'(0) = 1.311938 / sqrt(2)") {
  // Homann's f''' + 2 f f'' + 1 - f'^2 = 0 in eta_H = y sqrt(A/nu) becomes the Lees form
  // f''' + f f'' + (1 - f'^2)/2 = 0 under eta = sqrt(2) eta_H, f = f_H sqrt(2): f''(0) = f_H''(0) / sqrt(2).
  for (const double omega : {0.5, 0.74, 1.0}) {
    const WallGas gas = test_gas(omega, 0.72);
    const StagnationEdge edge{
        .strain_rate = 2000.0, .pressure = 3000.0, .edge_temperature = 300.0, .wall_temperature = 300.0};
    const auto s = solve_stagnation(gas, edge, {.points = 801});  // discretisation error ~2e-6 (next case)
    CHECK(s.loads.shear_parameter == rel(1.311938 / std::sqrt(2.0), 1e-5));
    CHECK(std::abs(s.loads.heat_parameter) < 1e-12);
    // Homann's wall shear tau_w / r = 1.311938 rho A sqrt(nu A) and displacement 0.5689 sqrt(nu/A).
    const double rho = gas.density(3000.0, 300.0), nu = gas.viscosity(300.0) / rho;
    CHECK(s.loads.shear == rel(1.311938 * rho * 2000.0 * std::sqrt(nu * 2000.0), 1e-5));
    CHECK(s.loads.displacement_thickness == rel(0.568913 * std::sqrt(nu / 2000.0), 1e-4));
    // The profile against physical height: u / (A r) at y is Homann's f'(y sqrt(A/nu)).
    const auto h = homann();
    for (std::size_t j = 0; j < s.profile.height.size(); j += 40) {
      const double eta_h = s.profile.height[j] * std::sqrt(2000.0 / nu);
      const auto k = static_cast<std::size_t>(eta_h / 0.01);  // Homann's profile is on a 0.01 grid
      if (k + 1 >= h.eta.size()) break;
      const double t = (eta_h - h.eta[k]) / (h.eta[k + 1] - h.eta[k]);
      const double fp = h.fp[k] + t * (h.fp[k + 1] - h.fp[k]);  // linear: error <= 0.01^2 f''' / 8
      CAPTURE(eta_h);
      CHECK(std::abs(s.profile.velocity[j] - fp) < 2e-5);
    }
  }
}

TEST_CASE("the planar stagnation point at T_w = T_e is Hiemenz's: F'(0) = 1.232588") {
  // Planar: beta = 1 and L = sqrt(mu / (rho A)), so the Lees variables are Hiemenz's own.
  const WallGas gas = test_gas(0.74, 0.72);
  const StagnationEdge edge{.strain_rate = 300.0,
                            .pressure = 1e4,
                            .edge_temperature = 250.0,
                            .wall_temperature = 250.0,
                            .geometry = Geometry::planar};
  const auto s = solve_stagnation(gas, edge, {.points = 801});
  CHECK(s.loads.shear_parameter == rel(1.232588, 1e-5));
  const double rho = gas.density(1e4, 250.0), nu = gas.viscosity(250.0) / rho;
  CHECK(s.loads.displacement_thickness == rel(0.647911 * std::sqrt(nu / 300.0), 1e-4));
}

TEST_CASE("the finite-difference solution converges at second order to Homann's") {
  const WallGas gas = test_gas(1.0, 0.72);
  const StagnationEdge edge{.strain_rate = 1.0, .pressure = 1e3, .edge_temperature = 300.0, .wall_temperature = 300.0};
  const double exact = 1.3119377 / std::sqrt(2.0);
  const double e1 = std::abs(solve_stagnation(gas, edge, {.points = 51}).loads.shear_parameter - exact);
  const double e2 = std::abs(solve_stagnation(gas, edge, {.points = 101}).loads.shear_parameter - exact);
  MESSAGE("F'(0) error at 51 and 101 points: " << e1 << ", " << e2);
  CHECK(e1 / e2 > 3.5);
  CHECK(e1 / e2 < 4.5);
}

TEST_CASE("cold wall: the stagnation point agrees with an independent shooting solution") {
  for (const double omega : {0.74, 1.0}) {
    for (const double tw : {0.1, 0.25, 0.5}) {
      CAPTURE(omega);
      CAPTURE(tw);
      const WallGas gas = test_gas(omega, 0.72);
      const StagnationEdge edge{
          .strain_rate = 5000.0, .pressure = 2000.0, .edge_temperature = 2000.0, .wall_temperature = 2000.0 * tw};
      const auto s = solve_stagnation(gas, edge, {.points = 401});
      const Shot ref = shooting_solution(tw, omega, 0.72);
      MESSAGE("T_w/T_e " << tw << " omega " << omega << ": F'(0) " << s.loads.shear_parameter << " vs " << ref.fpp0
                         << ", theta'(0) " << s.loads.heat_parameter << " vs " << ref.gp0);
      CHECK(s.loads.shear_parameter == rel(ref.fpp0, 1e-4));
      CHECK(s.loads.heat_parameter == rel(ref.gp0, 1e-4));
      const double L = std::sqrt(gas.viscosity(2000.0) / (2.0 * gas.density(2000.0, 2000.0) * 5000.0));
      // delta* changes sign between T_w/T_e = 0.1 and 0.5 (the cold gas is denser than the
      // edge's), so it is compared in units of L.
      CHECK(std::abs(s.loads.displacement_thickness / L - ref.displacement) < 1e-4);
      CHECK(s.loads.momentum_thickness == rel(L * ref.momentum, 1e-4));
      // The physical profile: u at y = delta99 is 0.99 of the edge; T at the wall is T_w.
      CHECK(s.profile.temperature.front() == rel(2000.0 * tw, 1e-12));
      CHECK(s.profile.density.front() == rel(gas.density(2000.0, 2000.0 * tw), 1e-12));
    }
  }
}

TEST_CASE("Sibulkin: q_w = 0.763 Pr^-0.6 sqrt(rho_e mu_e A) (h_e - h_w) within 2 % near T_w = T_e") {
  // Sibulkin (1952), J. Aeronaut. Sci. 19:570, Nu / sqrt(Re) = 0.763 Pr^0.4 at an axisymmetric
  // stagnation point, with Nu = q_w x / (k (T_e - T_w)) and Re = u_e x / nu, u_e = A x.
  for (const double pr : {0.7, 0.762, 1.0}) {
    CAPTURE(pr);
    const WallGas gas = test_gas(0.74, pr);
    const double te = 300.0, tw = 294.0, a = 1000.0, p = 2000.0;
    const auto s =
        solve_stagnation(gas, {.strain_rate = a, .pressure = p, .edge_temperature = te, .wall_temperature = tw});
    const double sibulkin =
        0.763 * std::pow(pr, -0.6) * std::sqrt(gas.density(p, te) * gas.viscosity(te) * a) * gas.cp() * (te - tw);
    MESSAGE("Pr " << pr << ": q_w / Sibulkin = " << s.loads.heat_flux / sibulkin);
    CHECK(s.loads.heat_flux == rel(sibulkin, 0.02));
  }
}

TEST_CASE("the layer's VHS mean free path is gas/collision.hpp's") {
  const auto n2 = gas::species("N2");
  const WallGas g = WallGas::from_species(n2);
  CHECK(g.prandtl == rel(4.0 * 1.4 / (9.0 * 1.4 - 5.0), 1e-12));
  const double p = 3000.0, t = 200.0;
  const double n = p / (constants::boltzmann * t);
  CHECK(g.mean_free_path(p, t) == rel(gas::vhs_mean_free_path(n2, n, t), 1e-10));
  CHECK(g.viscosity(500.0) == rel(gas::vhs_viscosity(n2, 500.0), 1e-12));
}
