// Every public entry of the layer refuses bad parameters with regolith::invalid_argument
// naming the parameter; a solve that cannot converge throws regolith::numerical_error.
#include <doctest/doctest.h>

#include "bad_input.hpp"

#include <cmath>
#include <limits>
#include <regolith/gas.hpp>
#include <regolith/layer.hpp>

using namespace regolith;
using namespace regolith::layer;

namespace {
const double not_a_number = std::numeric_limits<double>::quiet_NaN();

WallGas good_gas() { return WallGas::from_species(gas::species("N2")); }

EdgeState good_edge() {
  return {{0.0, 0.1, 0.2, 0.3},
          {0.0, 100.0, 190.0, 260.0},
          {3000.0, 2990.0, 2960.0, 2900.0},
          {2000.0, 1990.0, 1980.0, 1970.0}};
}
}  // namespace

TEST_CASE("similarity solutions refuse bad coefficients and outer boundaries") {
  CHECK_THROWS_NAMING(falkner_skan(0.0, 1.0), invalid_argument, "similarity coefficient a");
  CHECK_THROWS_NAMING(falkner_skan(not_a_number, 1.0), invalid_argument, "similarity coefficient a");
  CHECK_THROWS_NAMING(falkner_skan(1.0, -0.1), invalid_argument, "pressure gradient");
  CHECK_THROWS_NAMING(falkner_skan(1.0, not_a_number), invalid_argument, "pressure gradient");
  CHECK_THROWS_NAMING(falkner_skan(1.0, 1.0, 2.0), invalid_argument, "eta_max");
  CHECK_THROWS_NAMING(blasius(not_a_number), invalid_argument, "eta_max");
  CHECK_THROWS_NAMING(hiemenz(-1.0), invalid_argument, "eta_max");
  CHECK_THROWS_NAMING(homann(100.0), invalid_argument, "eta_max");
}

TEST_CASE("the wall gas refuses bad transport and state") {
  WallGas g = good_gas();
  g.mu_ref = -1.0;
  CHECK_THROWS_NAMING(g.validate(), invalid_argument, "mu_ref");
  g = good_gas();
  g.t_ref = not_a_number;
  CHECK_THROWS_NAMING(g.validate(), invalid_argument, "t_ref");
  g = good_gas();
  g.omega = 2.0;
  CHECK_THROWS_NAMING(g.validate(), invalid_argument, "omega");
  g = good_gas();
  g.prandtl = 0.0;
  CHECK_THROWS_NAMING(g.validate(), invalid_argument, "prandtl");
  g = good_gas();
  g.molecular_mass = 0.0;
  CHECK_THROWS_NAMING(g.validate(), invalid_argument, "molecular_mass");
  g = good_gas();
  g.gamma = 1.0;
  CHECK_THROWS_NAMING(g.validate(), invalid_argument, "gamma");
  CHECK_THROWS_NAMING(eucken_prandtl(2.0), invalid_argument, "gamma");
  g = good_gas();
  CHECK_THROWS_NAMING(g.viscosity(-10.0), invalid_argument, "temperature");
  CHECK_THROWS_NAMING(g.density(0.0, 300.0), invalid_argument, "pressure");
  CHECK_THROWS_NAMING(g.density(1e3, not_a_number), invalid_argument, "temperature");
  CHECK_THROWS_NAMING(g.mean_free_path(1e3, -5.0), invalid_argument, "temperature");
  gas::Species s = gas::species("N2");
  s.mass = -1.0;
  CHECK_THROWS_NAMING(WallGas::from_species(s), invalid_argument, "mass");
}

TEST_CASE("the stagnation point refuses negative temperatures, zero strain and bad numerics") {
  const WallGas g = good_gas();
  const StagnationEdge e{.strain_rate = 1e3, .pressure = 3e3, .edge_temperature = 2000.0, .wall_temperature = 200.0};
  StagnationEdge b = e;
  b.strain_rate = 0.0;
  CHECK_THROWS_NAMING(solve_stagnation(g, b), invalid_argument, "strain_rate");
  b = e;
  b.pressure = not_a_number;
  CHECK_THROWS_NAMING(solve_stagnation(g, b), invalid_argument, "pressure");
  b = e;
  b.edge_temperature = -2000.0;
  CHECK_THROWS_NAMING(solve_stagnation(g, b), invalid_argument, "edge_temperature");
  b = e;
  b.wall_temperature = 0.0;
  CHECK_THROWS_NAMING(solve_stagnation(g, b), invalid_argument, "wall_temperature");
  CHECK_THROWS_NAMING(solve_stagnation(g, e, {.points = 5}), invalid_argument, "points");
  CHECK_THROWS_NAMING(solve_stagnation(g, e, {.eta_max = not_a_number}), invalid_argument, "eta_max");
  CHECK_THROWS_NAMING(solve_stagnation(g, e, {.stretch = -1.0}), invalid_argument, "stretch");
  CHECK_THROWS_NAMING(solve_stagnation(g, e, {.tolerance = 0.0}), invalid_argument, "tolerance");
  CHECK_THROWS_NAMING(solve_stagnation(g, e, {.max_iterations = 0}), invalid_argument, "max_iterations");
  WallGas bad = g;
  bad.prandtl = not_a_number;
  CHECK_THROWS_NAMING(solve_stagnation(bad, e), invalid_argument, "prandtl");
}

TEST_CASE("the march refuses non-monotone radii, NaN, negative temperatures and mismatched sizes") {
  const WallGas g = good_gas();
  EdgeState e = good_edge();
  e.radius[2] = 0.05;
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "edge radius[2]");
  e = good_edge();
  e.radius[1] = not_a_number;
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "edge radius[1]");
  e = good_edge();
  e.radius[0] = -0.1;
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "edge radius[0]");
  e = good_edge();
  e.velocity[0] = 10.0;
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "stagnation point");
  e = good_edge();
  e.velocity[2] = 0.0;
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "edge velocity[2]");
  e = good_edge();
  e.velocity[3] = not_a_number;
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "edge velocity[3]");
  e = good_edge();
  e.temperature[1] = -100.0;
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "edge temperature[1]");
  e = good_edge();
  e.pressure[2] = 0.0;
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "edge pressure[2]");
  e = good_edge();
  e.pressure.pop_back();
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "edge pressure count");
  e = good_edge();
  e.radius.resize(1);
  CHECK_THROWS_NAMING(march(g, e), invalid_argument, "edge radius count");
  MarchSettings s;
  s.wall_temperature = -200.0;
  CHECK_THROWS_NAMING(march(g, good_edge(), s), invalid_argument, "wall_temperature");
  s = {};
  s.transition_re_theta = 0.0;
  CHECK_THROWS_NAMING(march(g, good_edge(), s), invalid_argument, "transition_re_theta");
  s = {};
  s.continuum_knudsen = not_a_number;
  CHECK_THROWS_NAMING(march(g, good_edge(), s), invalid_argument, "continuum_knudsen");
  s = {};
  s.numerics.points = 3;
  CHECK_THROWS_NAMING(march(g, good_edge(), s), invalid_argument, "points");
}

TEST_CASE("the station solver refuses bad grids, states and coefficients") {
  const Numerics num;
  const auto eta = num.grid();
  StationState x = initial_state(eta, 0.1);
  StationCoefficients c;
  c.theta_wall = 0.1;
  CHECK_THROWS_NAMING(solve_station({0.0, 1.0}, c, x, num), invalid_argument, "eta grid size");
  CHECK_THROWS_NAMING(solve_station({0.0, 2.0, 1.0}, c, x, num), invalid_argument, "eta[j]");
  CHECK_THROWS_NAMING(initial_state({0.0, 1.0, 2.0}, -0.1), invalid_argument, "theta_wall");
  StationCoefficients b = c;
  b.beta = not_a_number;
  CHECK_THROWS_NAMING(solve_station(eta, b, x, num), invalid_argument, "station beta");
  b = c;
  b.theta_wall = 0.0;
  CHECK_THROWS_NAMING(solve_station(eta, b, x, num), invalid_argument, "theta_wall");
  b = c;
  b.h_F.assign(3, 0.0);
  CHECK_THROWS_NAMING(solve_station(eta, b, x, num), invalid_argument, "station history size");
  StationState y = x;
  y.theta[5] = -1.0;
  CHECK_THROWS_NAMING(solve_station(eta, c, y, num), invalid_argument, "state theta");
  y = x;
  y.F.pop_back();
  CHECK_THROWS_NAMING(integrals(eta, y), invalid_argument, "state F size");
}

TEST_CASE("a solve that cannot converge throws numerical_error") {
  const WallGas g = good_gas();
  const StagnationEdge e{.strain_rate = 1e3, .pressure = 3e3, .edge_temperature = 2000.0, .wall_temperature = 200.0};
  // Newton needs ~5 iterations from the starting profile; one is not enough.
  CHECK_THROWS_AS(static_cast<void>(solve_stagnation(g, e, {.max_iterations = 1})), numerical_error);
  // An edge decelerating as x^-0.2 (planar beta = -0.5, below the Falkner-Skan separation
  // value -0.1988) has no attached layer at its start.
  EdgeState d;
  for (int i = 1; i <= 10; ++i) {
    const double x = 0.01 * i;
    d.radius.push_back(x);
    d.velocity.push_back(10.0 * std::pow(x, -0.2));
    d.pressure.push_back(1e4);
    d.temperature.push_back(300.0);
  }
  MarchSettings s;
  s.geometry = Geometry::planar;
  s.wall_temperature = 300.0;
  CHECK_THROWS_AS(static_cast<void>(march(g, d, s)), numerical_error);
}
