// The radial march (march.hpp) against similarity solutions it must reproduce at every ring
// (the stagnation point u_e = A r, Mangler's axisymmetric Blasius layer at constant u_e, the
// planar Blasius layer, Falkner-Skan edges u_e ~ r^m), against Howarth's linearly retarded flow
// (a non-similar layer: separation at x/L = 0.1199), and its per-ring flags.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <iomanip>
#include <numeric>
#include <regolith/gas.hpp>
#include <regolith/layer.hpp>
#include <vector>

using namespace regolith;
using namespace regolith::layer;
using regolith::test::rel;

namespace {

WallGas air() {
  WallGas g;
  g.mu_ref = 1.8e-5;
  g.t_ref = 300.0;
  g.omega = 0.74;
  g.prandtl = 0.72;
  g.molecular_mass = 4.81e-26;
  g.gamma = 1.4;
  return g;
}

std::vector<double> geometric(double r0, double r1, int n) {
  std::vector<double> r(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) r[static_cast<std::size_t>(i)] = r0 * std::pow(r1 / r0, i / (n - 1.0));
  return r;
}

EdgeState power_law_edge(const std::vector<double>& r, double u1, double m, double p, double t) {
  EdgeState e;
  e.radius = r;
  for (const double x : r) {
    e.velocity.push_back(u1 * std::pow(x, m));
    e.pressure.push_back(p);
    e.temperature.push_back(t);
  }
  return e;
}

// Least-squares slope of ln y against ln x.
double log_log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double a = std::log(x[i]), b = std::log(y[i]);
    sx += a;
    sy += b;
    sxx += a * a;
    sxy += a * b;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

TEST_CASE("u_e = A r: the marched layer is the stagnation-point solution at every ring, cold wall") {
  // A slow edge (u_e <= 1 m/s at 300 K: u_e^2 / (c_p T_e) <= 3.3e-6) so the dissipation and
  // pressure work, absent at r = 0, stay below the tolerance.
  const WallGas gas = air();
  const double a = 100.0, p = 2000.0, te = 300.0, tw = 90.0;
  std::vector<double> r{0.0};
  for (const double x : geometric(1e-4, 1e-2, 40)) r.push_back(x);
  const EdgeState edge = power_law_edge(r, a, 1.0, p, te);
  MarchSettings set;
  set.wall_temperature = tw;
  const auto layer = march(gas, edge, set);
  const auto stag =
      solve_stagnation(gas, {.strain_rate = a, .pressure = p, .edge_temperature = te, .wall_temperature = tw});
  REQUIRE(layer.rings.size() == r.size());
  CHECK_FALSE(layer.separated);
  for (const auto& ring : layer.rings) {
    CAPTURE(ring.radius);
    CHECK(ring.beta == rel(0.5, 1e-12));
    CHECK(ring.loads.heat_flux == rel(stag.loads.heat_flux, 1e-5));
    CHECK(ring.loads.delta99 == rel(stag.loads.delta99, 1e-5));
    CHECK(ring.loads.momentum_thickness == rel(stag.loads.momentum_thickness, 1e-5));
    if (ring.radius > 0.0) CHECK(ring.loads.shear == rel(stag.loads.shear * ring.radius, 1e-5));
  }
}

TEST_CASE("two rings, the first at r = 0: the second is the stagnation solution too") {
  const WallGas gas = air();
  MarchSettings set;
  set.wall_temperature = 150.0;
  const auto layer = march(gas, power_law_edge({0.0, 0.01}, 100.0, 1.0, 2000.0, 300.0), set);
  const auto stag = solve_stagnation(
      gas, {.strain_rate = 100.0, .pressure = 2000.0, .edge_temperature = 300.0, .wall_temperature = 150.0});
  REQUIRE(layer.rings.size() == 2);
  CHECK(layer.rings[1].beta == rel(0.5, 1e-12));
  CHECK(layer.rings[1].loads.shear == rel(stag.loads.shear * 0.01, 1e-5));
}

TEST_CASE("constant u_e: delta99 grows as r^(1/2), Blasius' layer (planar) and Mangler's (axisymmetric)") {
  const WallGas gas = air();
  const double u = 10.0, p = 1e4, t = 300.0;
  const double nu = gas.viscosity(t) / gas.density(p, t);
  const auto r = geometric(0.01, 1.0, 60);
  const auto blasius_layer = blasius();
  for (const Geometry geometry : {Geometry::planar, Geometry::axisymmetric}) {
    // Mangler: the axisymmetric layer on a constant-u_e disk is Blasius' at x / 3.
    const double k = geometry == Geometry::planar ? 1.0 : 1.0 / 3.0;
    MarchSettings set;
    set.wall_temperature = t;
    set.geometry = geometry;
    set.numerics.points = 401;  // thicknesses to ~6e-5 (2.5e-4 at the default 201, second order)
    const auto layer = march(gas, power_law_edge(r, u, 0.0, p, t), set);
    std::vector<double> x, d;
    for (const auto& ring : layer.rings) {
      x.push_back(ring.radius);
      d.push_back(ring.loads.delta99);
      const double re = u * ring.radius * k / nu;
      CHECK(ring.loads.delta99 == rel(blasius_layer.eta99 * ring.radius * k / std::sqrt(re), 2e-4));
      CHECK(ring.loads.shear == rel(blasius_layer.wall_curvature * gas.density(p, t) * u * u / std::sqrt(re), 1e-4));
      CHECK(ring.loads.momentum_thickness == rel(blasius_layer.momentum * ring.radius * k / std::sqrt(re), 1e-4));
    }
    const double slope = log_log_slope(x, d);
    MESSAGE("fitted exponent of delta99(r): " << std::setprecision(10) << slope << " (expected 0.5)");
    CHECK(slope == rel(0.5, 1e-6));
  }
}

TEST_CASE("Falkner-Skan edges u_e ~ r^m stay self-similar with beta = 2m / (m + 2j + 1)") {
  const WallGas gas = air();
  const auto r = geometric(0.01, 0.1, 30);
  struct Case {
    Geometry geometry;
    double m;
  };
  for (const Case cs : {Case{Geometry::planar, 1.0 / 3.0}, Case{Geometry::planar, 1.0},
                        Case{Geometry::axisymmetric, 0.5}, Case{Geometry::axisymmetric, 2.0}}) {
    const int j = geometry_index(cs.geometry);
    const double beta = 2.0 * cs.m / (cs.m + 2.0 * j + 1.0);
    CAPTURE(cs.m);
    CAPTURE(j);
    MarchSettings set;
    set.wall_temperature = 300.0;
    set.geometry = cs.geometry;
    const auto layer = march(gas, power_law_edge(r, 5.0, cs.m, 5000.0, 300.0), set);
    const double fs = falkner_skan(1.0, beta).wall_curvature;
    for (const auto& ring : layer.rings) {
      CHECK(ring.beta == rel(beta, 1e-10));
      CHECK(ring.loads.shear_parameter == rel(fs, 1e-4));
    }
  }
}

TEST_CASE("Howarth's linearly retarded flow u_e = u_0 (1 - x/L) separates at x/L = 0.1199") {
  // Howarth (1938), Proc. R. Soc. A 164:547; 0.1199 as computed accurately by Smith (1954)
  // and quoted in White, "Viscous Fluid Flow", section 4-5.
  const WallGas gas = air();
  std::vector<double> x;
  for (int i = 0; i <= 1300; ++i) x.push_back(1e-4 + 0.13 * i / 1300.0);
  EdgeState edge;
  for (const double xi : x) {
    edge.radius.push_back(xi);
    edge.velocity.push_back(1.0 * (1.0 - xi));
    edge.pressure.push_back(1e5);
    edge.temperature.push_back(300.0);
  }
  MarchSettings set;
  set.wall_temperature = 300.0;
  set.geometry = Geometry::planar;
  const auto layer = march(gas, edge, set);
  REQUIRE(layer.separated);
  MESSAGE("separation at x/L = " << layer.separation_radius << " after " << layer.rings.size() << " stations");
  CHECK(layer.separation_radius == rel(0.1199, 0.01));
}

TEST_CASE("the flags: laminar below the stated Re_theta, continuum below the stated Knudsen number") {
  const WallGas gas = air();
  const double u = 10.0, t = 300.0;
  const auto r = geometric(1e-6, 1e3, 50);  // Re_theta 0.02-530, lambda / delta99 0.35-0.0001
  MarchSettings set;
  set.wall_temperature = t;
  set.geometry = Geometry::planar;
  const double p = 100.0;  // low pressure: lambda ~ 60 um, comparable to the layer near the start
  const auto layer = march(gas, power_law_edge(r, u, 0.0, p, t), set);
  const double nu = gas.viscosity(t) / gas.density(p, t), lambda = gas.mean_free_path(p, t);
  int laminar = 0, continuum = 0;
  for (const auto& ring : layer.rings) {
    // Blasius: Re_theta = 0.664 sqrt(Re_x); theta_m to 2.3e-4 on the default 201 points.
    CHECK(ring.re_theta == rel(0.664112 * std::sqrt(u * ring.radius / nu), 3e-4));
    CHECK(ring.loads.knudsen == rel(lambda / ring.loads.delta99, 1e-12));
    CHECK(ring.laminar == (ring.re_theta < 200.0));
    CHECK(ring.continuum == (ring.loads.knudsen < 0.05));
    laminar += ring.laminar;
    continuum += ring.continuum;
  }
  // Both flags change along this run.
  CHECK(laminar > 0);
  CHECK(laminar < static_cast<int>(layer.rings.size()));
  CHECK(continuum > 0);
  CHECK(continuum < static_cast<int>(layer.rings.size()));
}

TEST_CASE("a non-similar hot, fast, cold-walled radial layer keeps the von Karman momentum balance") {
  // (1/r) d(r rho_e u_e^2 theta_m)/dr + rho_e u_e (du_e/dr) delta* = tau_w (White eq. 4-123 with
  // the axisymmetric r weighting), here from the marched rings by central differences, for an
  // H2O edge that accelerates from a stagnation point to 1.4 km/s at 1300-2000 K over a 200 K
  // ground: dissipation, pressure work and the xi-derivative terms all matter.
  const WallGas gas = WallGas::from_species(gas::species("H2O"));
  EdgeState e;
  const int n = 801;
  for (int i = 0; i < n; ++i) {
    const double r = 2.0 * i / (n - 1.0);
    e.radius.push_back(r);
    e.velocity.push_back(1500.0 * std::tanh(r / 0.3) * (1.0 - 0.05 * r));
    e.pressure.push_back(4000.0 / (1.0 + r * r));
    e.temperature.push_back(2000.0 - 350.0 * r);
  }
  const auto layer = march(gas, e, {});
  REQUIRE(layer.rings.size() == static_cast<std::size_t>(n));
  double worst = 0.0;
  for (int i = 40; i + 1 < n; i += 40) {
    const auto &a = layer.rings[i - 1], &b = layer.rings[i], &c = layer.rings[i + 1];
    auto flux = [&](const Ring& q) {
      const double rho = gas.density(q.pressure, q.edge_temperature);
      return q.radius * rho * q.edge_velocity * q.edge_velocity * q.loads.momentum_thickness;
    };
    const double h = c.radius - a.radius;
    const double lhs = (flux(c) - flux(a)) / h / b.radius + gas.density(b.pressure, b.edge_temperature) *
                                                                b.edge_velocity * (c.edge_velocity - a.edge_velocity) /
                                                                h * b.loads.displacement_thickness;
    CAPTURE(b.radius);
    CHECK(lhs == rel(b.loads.shear, 0.005));
    worst = std::max(worst, std::abs(lhs / b.loads.shear - 1.0));
  }
  MESSAGE("largest momentum-balance defect: " << worst);
}

TEST_CASE("Crocco-Busemann: a fast flat plate at Pr = 1 and C = 1 has T linear-quadratic in u") {
  // With beta = 0, omega = 1 (C = 1) and Pr = 1 the momentum equation is Blasius' whatever T
  // does, and the energy equation with dissipation has the exact solution
  // theta = theta_w + (1 + eps/2 - theta_w) F - (eps/2) F^2 (White section 7-3.2): the
  // wall heat flux is then (1 + eps/2 - theta_w) F'(0), the Reynolds analogy 2 St / c_f = 1.
  WallGas gas = air();
  gas.omega = 1.0;
  gas.prandtl = 1.0;
  const double te = 300.0, tw = 150.0, u = std::sqrt(2.0 * gas.cp() * te);  // eps = 2: Mach 2.2
  const auto r = geometric(0.01, 1.0, 20);
  MarchSettings set;
  set.wall_temperature = tw;
  set.geometry = Geometry::planar;
  set.numerics.points = 401;
  const auto layer = march(gas, power_law_edge(r, u, 0.0, 1e4, te), set);
  const double eps = u * u / (gas.cp() * te), tw_e = tw / te;
  CHECK(eps == rel(2.0, 1e-12));
  for (const auto& ring : layer.rings) {
    CHECK(ring.loads.shear_parameter == rel(0.469600, 1e-4));
    CHECK(ring.loads.heat_parameter == rel((1.0 + eps / 2.0 - tw_e) * ring.loads.shear_parameter, 1e-4));
    const auto& p = ring.profile;
    double worst = 0.0;
    for (std::size_t j = 0; j < p.temperature.size(); ++j) {
      const double f = p.velocity[j] / u;
      const double crocco = tw_e + (1.0 + eps / 2.0 - tw_e) * f - 0.5 * eps * f * f;
      worst = std::max(worst, std::abs(p.temperature[j] / te - crocco));
    }
    CHECK(worst < 2e-5);  // the discretisation's: 4.8e-5, 1.2e-5, 3.0e-6 at 201, 401, 801 nodes
  }
}
