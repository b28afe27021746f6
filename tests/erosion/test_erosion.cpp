// Erosion laws against hand-computed values, zero at and below their thresholds; the
// Apollo fit as read; the calibration against an analytic integral; the injector's mass
// bookkeeping (eroded = released + held, per ring), its grains and their sizes.
#include <doctest/doctest.h>

#include "bad_input.hpp"
#include "regolith_test.hpp"

#include <cmath>
#include <numbers>
#include <regolith/erosion.hpp>
#include <regolith/gas.hpp>
#include <vector>

using namespace regolith;
using namespace regolith::erosion;
using regolith::test::rel;

TEST_CASE("eq. 23: alpha' (tau - tau_cs), zero at and below the cohesive strength") {
  const Viscous<> law{.coefficient = 1e-3, .threshold = ConstantThreshold{2.0}};
  CHECK(law.mass_flux({.shear = 1.0}) == 0.0);
  CHECK(law.mass_flux({.shear = 2.0}) == 0.0);
  CHECK(law.mass_flux({.shear = 5.0}) == rel(3e-3, 1e-15));  // 1e-3 s/m x 3 Pa = 3e-3 kg/(m^2 s)
  CHECK(law.mass_flux({.shear = -4.0}) == 0.0);              // a shear against the flow never erodes negatively
}

TEST_CASE("eq. 25: tau_c = c + P tan(phi); eq. 24: Roberts' 2 (tau - tau_c) / (a u)") {
  const CoulombThreshold th{.cohesion = 100.0, .repose_angle = std::numbers::pi / 6};
  // tan 30 deg = 1/sqrt(3): 100 + 50/sqrt(3) = 128.86751345948129 Pa
  CHECK(th({.shear = 0, .static_pressure = 50.0}) == rel(128.86751345948129, 1e-15));
  const Roberts<> law{.speed_fraction = 0.5, .threshold = th};
  const SurfaceLoad load{.shear = 200.0, .static_pressure = 50.0, .gas_speed = 1000.0};
  const double m = law.mass_flux(load);
  CHECK(m == rel(2.0 * (200.0 - 128.86751345948129) / 500.0, 1e-14));
  // Units: the flux m' [kg/(m^2 s)] carried off at the grain speed a u [m/s] is a momentum
  // flux [Pa] equal to twice the excess shear.
  CHECK(m * 0.5 * 1000.0 == rel(2.0 * (200.0 - 128.86751345948129), 1e-14));
  CHECK(law.mass_flux({.shear = 128.0, .static_pressure = 50.0, .gas_speed = 1000.0}) == 0.0);
  CHECK(law.mass_flux({.shear = 200.0, .static_pressure = 50.0, .gas_speed = 0.0}) == 0.0);
  // A higher surface pressure raises the threshold above the load: no erosion.
  CHECK(law.mass_flux({.shear = 200.0, .static_pressure = 200.0, .gas_speed = 1000.0}) == 0.0);
}

TEST_CASE("eq. 26: K (tau - tau_c)^beta, with beta = 1 the linear law") {
  const PowerLaw<> lin{.coefficient = 2e-4, .exponent = 1.0, .threshold = ConstantThreshold{10.0}};
  const PowerLaw<> pow15{.coefficient = 2e-4, .exponent = 1.5, .threshold = ConstantThreshold{10.0}};
  CHECK(lin.mass_flux({.shear = 30.0}) == rel(2e-4 * 20.0, 1e-15));
  CHECK(pow15.mass_flux({.shear = 30.0}) == rel(2e-4 * 89.442719099991587, 1e-14));  // 20^1.5
  CHECK(pow15.mass_flux({.shear = 10.0}) == 0.0);
  CHECK(NoErosion{}.mass_flux({.shear = 1e6}) == 0.0);
  CHECK(dynamic_pressure(2e-4, 1500.0) == rel(225.0, 1e-15));  // eq. 28: 0.5 x 2e-4 x 1500^2
}

TEST_CASE("eq. 27 read with h in km: 2.2 kg/s at touchdown, 0.639 kg/s at 4 m") {
  const ApolloErosionRate apollo;
  CHECK(apollo(0.0) == rel(2.2, 1e-15));
  CHECK(apollo(4.0) == rel(2.2 * 0.2905440729744046, 1e-14));  // e^-1.236
  CHECK(apollo(4.0) == rel(0.6392, 1e-3));
}

TEST_CASE("the calibrated power law integrates to the Apollo rate; K matches the analytic integral") {
  // Load tau(r) = tau0 exp(-r^2/R^2) over rings to 10 m, threshold tau_c: the linear law's
  // total rate per unit K is pi R^2 [tau0 (1 - e^(-x)) - tau_c x], x = ln(tau0/tau_c), the
  // closed form of the integral of (tau - tau_c)+ 2 pi r dr.
  const double tau0 = 400.0, tau_c = 50.0, big_r = 3.0;
  const auto rings = GroundRings::uniform(0.0, 1.0, 10.0, 4000);
  std::vector<double> areas(rings.rings());
  std::vector<SurfaceLoad> loads(rings.rings());
  for (std::size_t i = 0; i < rings.rings(); ++i) {
    areas[i] = rings.area(i);
    // the ring's area-mean load (midpoint in r^2, exact enough for the 2.5 mm rings)
    const double r = std::sqrt(0.5 * (rings.edges[i] * rings.edges[i] + rings.edges[i + 1] * rings.edges[i + 1]));
    loads[i].shear = tau0 * std::exp(-r * r / (big_r * big_r));
  }
  const PowerLaw<> law{.coefficient = 0.0, .exponent = 1.0, .threshold = ConstantThreshold{tau_c}};
  const double target = ApolloErosionRate{}(4.0);
  const auto fitted = calibrate_coefficient(law, areas, loads, target);
  CHECK(total_rate(fitted, areas, loads) == rel(target, 1e-12));
  const double x = std::log(tau0 / tau_c);
  const double per_k = std::numbers::pi * big_r * big_r * (tau0 * (1 - std::exp(-x)) - tau_c * x);
  // The ring sum is the midpoint rule in r^2 on 2.5 mm rings, except at the threshold's kink:
  // relative error ~ (dr / r_c)^2 ~ 1e-6.
  CHECK(fitted.coefficient == rel(target / per_k, 1e-5));
  SUBCASE("no load above the threshold: no coefficient can do it") {
    const PowerLaw<> high{.coefficient = 1.0, .exponent = 1.0, .threshold = ConstantThreshold{1e4}};
    CHECK_THROWS_AS((void)calibrate_coefficient(high, areas, loads, target), invalid_argument);
  }
}

TEST_CASE("the injector: eroded = released + held per ring, grains at rest on the ground inside their ring") {
  const auto rings = GroundRings{.ground = 4.0, .gas_side = -1.0, .edges = {0.0, 0.5, 1.0, 2.0, 5.0}};
  const double d = 1e-3;
  Injector inj(rings, InjectorSettings{.grain_density = 2700, .parcel_weight = 50.0, .temperature = 200, .seed = 7},
               Monodisperse{d});
  const double parcel = 50.0 * 2700 * std::numbers::pi / 6 * d * d * d;
  CHECK(inj.grain_mass(d) * 50.0 == rel(parcel, 1e-15));
  const std::vector<double> flux{0.0, 1e-3, 4e-3, 2e-4};
  long long released = 0;
  for (int s = 0; s < 700; ++s) {
    const double dt = 1e-3 * (1 + s % 7);  // unequal steps
    for (const auto& g : inj.erode(flux, dt)) {
      ++released;
      const double r = std::hypot(g.init.position[1], g.init.position[2]);
      CHECK(r >= rings.edges[g.ring]);
      CHECK(r <= rings.edges[g.ring + 1]);
      CHECK(g.init.position[0] == rel(4.0 - 0.5 * d, 1e-15));  // resting on the ground, on the gas side
      CHECK(g.init.velocity.norm() == 0.0);
      CHECK(g.init.temperature == 200.0);
      CHECK(g.init.radius == 0.5 * d);
    }
  }
  double time = 0;
  for (int s = 0; s < 700; ++s) time += 1e-3 * (1 + s % 7);
  CHECK(inj.eroded_mass()[0] == 0.0);  // no flux on the inner ring
  for (std::size_t i = 1; i < rings.rings(); ++i) {
    const double expect = flux[i] * rings.area(i) * time;  // independent: flux x area x time
    CHECK(inj.eroded_mass()[i] == rel(expect, 1e-12));
    CHECK(inj.released_mass()[i] + inj.held_mass()[i] == rel(inj.eroded_mass()[i], 1e-12));
    CHECK(inj.held_mass()[i] < parcel);  // never holds a whole grain back
    CHECK(inj.released_mass()[i] == rel(static_cast<double>(inj.released_grains()[i]) * parcel, 1e-12));
  }
  CHECK(inj.released_grains()[0] == 0);
  CHECK(released > 1000);
  CHECK(inj.total_released() + inj.total_held() == rel(inj.total_eroded(), 1e-12));
}

TEST_CASE("the same grains whatever the step length; sizes drawn by number give the soil's mass fractions") {
  const auto rings = GroundRings::uniform(0.0, 1.0, 2.0, 3);
  const std::vector<double> flux{2e-3, 2e-3, 2e-3};
  Injector one(rings, InjectorSettings{.parcel_weight = 1.0, .seed = 3}, Monodisperse{5e-4});
  Injector many(rings, InjectorSettings{.parcel_weight = 1.0, .seed = 3}, Monodisperse{5e-4});
  const auto a = one.erode(flux, 0.1);
  std::vector<ErodedGrain> b;
  for (int k = 0; k < 8; ++k)
    for (const auto& g : many.erode(flux, 0.0125)) b.push_back(g);
  // same count up to the grain straddling the end, same positions in each ring's order
  REQUIRE(a.size() > 20);
  std::size_t matched = 0;
  for (std::uint32_t ring = 0; ring < 3; ++ring) {
    std::vector<Vec3> pa, pb;
    for (const auto& g : a)
      if (g.ring == ring) pa.push_back(g.init.position);
    for (const auto& g : b)
      if (g.ring == ring) pb.push_back(g.init.position);
    const std::size_t n = std::min(pa.size(), pb.size());
    CHECK(pa.size() - n + pb.size() - n <= 1);
    for (std::size_t k = 0; k < n; ++k) matched += pa[k] == pb[k];
  }
  CHECK(matched + 3 >= a.size());
  // Two sizes by number, 90 % of 1 mm and 10 % of 2 mm: the 2 mm grains carry
  // 0.8 / (0.9 + 0.8) = 47.06 % of the mass. ~3000 grains: the number fraction's sigma is
  // sqrt(0.09 / 3000) = 0.0055, the mass fraction's 8 / (1 + 0.7)^2 x that = 0.015; 4 sigma.
  const auto two_sizes = [](Rng& rng) { return rng.uniform() < 0.1 ? 2e-3 : 1e-3; };
  Injector poly(GroundRings::uniform(0.0, 1.0, 3.0, 1), InjectorSettings{.parcel_weight = 1.0, .seed = 5}, two_sizes);
  double big = 0, all = 0;
  long long grains = 0;
  for (int s = 0; s < 100; ++s)
    for (const auto& g : poly.erode(std::vector<double>{2e-4}, 0.1)) {
      ++grains;
      all += g.mass;
      if (g.init.radius > 0.75e-3) big += g.mass;
    }
  REQUIRE(grains > 2500);
  CHECK(std::abs(big / all - 0.8 / 1.7) < 4 * 0.015);
}

TEST_CASE("erosion input is checked, naming the parameter") {
  CHECK_THROWS_NAMING((Roberts<>{.speed_fraction = 0.0}.validate()), invalid_argument, "speed_fraction");
  CHECK_THROWS_NAMING((Roberts<>{.speed_fraction = 1.5}.validate()), invalid_argument, "speed_fraction");
  CHECK_THROWS_NAMING((CoulombThreshold{.cohesion = 0, .repose_angle = 2.0}.validate()), invalid_argument,
                      "repose_angle");
  CHECK_THROWS_NAMING((PowerLaw<>{.coefficient = -1.0}.validate()), invalid_argument, "coefficient");
  CHECK_THROWS_NAMING((PowerLaw<>{.coefficient = 1.0, .exponent = 0.0}.validate()), invalid_argument, "exponent");
  CHECK_THROWS_NAMING(PowerLaw<>{.coefficient = 1.0}.mass_flux({.shear = std::nan("")}), invalid_argument, "shear");
  CHECK_THROWS_NAMING(ApolloErosionRate{}(-1.0), invalid_argument, "hover_height");
  CHECK_THROWS_NAMING(Injector(GroundRings{.ground = 0, .gas_side = 0.0, .edges = {0, 1}}), invalid_argument,
                      "gas_side");
  CHECK_THROWS_NAMING(Injector(GroundRings{.ground = 0, .gas_side = 1.0, .edges = {0, 1, 1}}), invalid_argument,
                      "edges[2]");
  CHECK_THROWS_NAMING(Injector(GroundRings{.ground = 0, .gas_side = 1.0, .edges = {1}}), invalid_argument, "edges");
  CHECK_THROWS_NAMING(Injector(GroundRings::uniform(0, 1, 1, 2), InjectorSettings{.parcel_weight = 0.0}),
                      invalid_argument, "parcel_weight");
  Injector inj(GroundRings::uniform(0, 1, 1, 2));
  CHECK_THROWS_NAMING(inj.erode(std::vector<double>{1.0}, 0.1), invalid_argument, "mass_flux.size()");
  CHECK_THROWS_NAMING(inj.erode(std::vector<double>{1.0, -1.0}, 0.1), invalid_argument, "mass_flux[1]");
  CHECK_THROWS_NAMING(inj.erode(std::vector<double>{1.0, 1.0}, -0.1), invalid_argument, "dt");
  const auto bad_sizes = [](Rng&) { return -1.0; };
  CHECK_THROWS_NAMING(Injector(GroundRings::uniform(0, 1, 1, 2), InjectorSettings{}, bad_sizes), invalid_argument,
                      "diameter sampler");
}

TEST_CASE("loads 10 cm above the ground of a uniform drifting gas: rho U^2/2, n k T and |U| exactly") {
  using namespace regolith::gas;
  // Exact-moment load: every cell's mass-weighted U and T_tr are the state's to round-off,
  // so the probed loads are the closed forms, whatever the interpolation weights.
  const Mixture mix(species("H2O"));
  const AxisymmetricGrid grid(0.0, 1.0, 2.0, {5, 8});
  const auto walls = BoxWalls(grid, Diffuse{}).wall(0, Side::upper, 200.0, Vec3::Zero(), 8);
  Dsmc gas(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{1e-6, 1e15, 4}, walls);
  const double n = 1e20, t = 300.0;
  const Vec3 u(-400.0, 250.0, 0.0);  // toward the ground at x = 1, and radially outward
  gas.load(GasState{.number_density = n, .temperature = t, .drift = u}, LoadOptions{.exact_moments = true});
  const DsmcView view(gas);
  const auto elements = walls.surface_elements();
  const auto loads = loads_above(grid, view, elements, 0.10);
  REQUIRE(loads.size() == 8);
  double min_n = 1e300, max_n = 0;
  for (std::uint32_t c = 0; c < gas.cell_count(); ++c) {
    min_n = std::min(min_n, view.state(c).number_density);
    max_n = std::max(max_n, view.state(c).number_density);
  }
  for (std::size_t i = 0; i < loads.size(); ++i) {
    // density is drawn (Poisson per cell): the check divides it out with the cell's own n
    CHECK(loads[i].gas_speed == rel(u.norm(), 1e-12));
    CHECK(loads[i].shear / loads[i].static_pressure ==
          rel(0.5 * mix[0].mass * u.squaredNorm() / (constants::boltzmann * t), 1e-12));
    CHECK(loads[i].shear >= 0.5 * min_n * mix[0].mass * u.squaredNorm() * (1 - 1e-12));
    CHECK(loads[i].shear <= 0.5 * max_n * mix[0].mass * u.squaredNorm() * (1 + 1e-12));
  }
  const GroundRings rings = rings_from_elements(elements);
  CHECK(rings.ground == 1.0);
  CHECK(rings.gas_side == -1.0);
  REQUIRE(rings.edges.size() == 9);
  CHECK(rings.edges.front() == 0.0);
  CHECK(rings.edges.back() == rel(2.0, 1e-15));
  for (std::size_t i = 0; i < rings.rings(); ++i) CHECK(rings.area(i) == rel(elements[i].area, 1e-12));
}
