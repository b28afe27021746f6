// The reference's worked numbers (size statistics, grains per kg, largest NEO, escape and
// rotation speeds, Coriolis and Rossby numbers), with the misprinted ones corrected as
// docs/physics-notes.md section D explains; each check says which printed value is wrong and why.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <numbers>
#include <regolith/ejecta/ballistics.hpp>
#include <regolith/ejecta/primary_flux.hpp>
#include <regolith/ejecta/selenography.hpp>
#include <regolith/ejecta/size_distribution.hpp>

namespace ej = regolith::ejecta;

TEST_CASE("mass-weighted size statistics are 348.5, 70.72 and 2.912 um (printed 10x low)") {
  // 2.20-2.22 print 34.8, 7.07, 0.291 um: exp(mu) with x in mm is 0.07072 mm = 70.72 um, the
  // printed values divided x by 1e4 instead of 1e3.
  const ej::RegolithSizeDistribution r;
  const auto s = r.mass_weighted_statistics();
  CHECK(s.mean == regolith::test::rel(348.5e-6, 2e-4));
  CHECK(s.median == regolith::test::rel(70.72e-6, 2e-4));
  CHECK(s.mode == regolith::test::rel(2.912e-6, 3e-4));
}

TEST_CASE("number-weighted size statistics are 24.34, 4.939 and 0.2034 nm (printed 10x low)") {
  const ej::RegolithSizeDistribution r;
  CHECK(r.mu_number() == regolith::test::rel(-12.22, 2e-4));  // 2.23 printed right
  const auto s = r.number_weighted_statistics();
  CHECK(s.mean == regolith::test::rel(24.34e-9, 3e-4));
  CHECK(s.median == regolith::test::rel(4.939e-9, 3e-4));
  CHECK(s.mode == regolith::test::rel(0.2034e-9, 3e-4));
}

TEST_CASE("1 ug of regolith at 3.1 g/cm^3 is an 85.09 um sphere (printed 8.509 um is 1 ng)") {
  CHECK(ej::sphere_diameter(1e-9, 3100.0) == regolith::test::rel(85.09e-6, 1e-4));
  CHECK(ej::sphere_diameter(1e-12, 3100.0) == regolith::test::rel(8.509e-6, 1e-4));
}

TEST_CASE("there are 7.043e7 grains above 1 ug per kg of regolith (eq. 2.17's prefactor is 1/2)") {
  // Printed 3.146e7 uses 8.509 um and the prefactor 1/(sigma sqrt(2 pi)); the integral of 2.15
  // gives 1/2 erfc(...). Checked against an independent quadrature of eq. 2.15.
  const ej::RegolithSizeDistribution r(ej::RegolithSizeDistribution::mu_carrier,
                                       ej::RegolithSizeDistribution::sigma_carrier, 3100.0);
  const double d = ej::sphere_diameter(1e-9, 3100.0);
  CHECK(r.number_above_per_kg(d) == regolith::test::rel(7.043e7, 3e-4));
  const double lnd = std::log(d);
  const double numeric = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(
      [&](double t) {
        const double x = std::exp(lnd + t);
        return r.number_pdf_per_kg(x) * x;
      },
      0.0, 30.0, 20, 1e-13);
  CHECK(r.number_above_per_kg(d) == regolith::test::rel(numeric, 1e-9));
}

TEST_CASE("the log-normal mass distribution integrates to one and the number PDF to its total") {
  const ej::RegolithSizeDistribution r;
  using boost::math::quadrature::gauss_kronrod;
  // In ln d: f(d) d(d) = f(d) d d(ln d).
  const double lm = std::log(1e-3) + r.mu();
  auto in_log = [&](auto f) {
    return gauss_kronrod<double, 61>::integrate(
        [&](double t) {
          const double x = std::exp(t);
          return f(x) * x;
        },
        lm - 14 * r.sigma(), lm + 14 * r.sigma(), 20, 1e-13);
  };
  CHECK(in_log([&](double x) { return r.mass_pdf(x); }) == regolith::test::rel(1.0, 1e-10));
  const double ln_num = std::log(1e-3) + r.mu_number();
  const double total = gauss_kronrod<double, 61>::integrate(
      [&](double t) {
        const double x = std::exp(t);
        return r.number_pdf_per_kg(x) * x;
      },
      ln_num - 14 * r.sigma(), ln_num + 14 * r.sigma(), 20, 1e-13);
  CHECK(total == regolith::test::rel(r.number_per_kg_total(), 1e-9));
}

TEST_CASE("a log-normal fit to Table 3 recovers mu = -2.649 and sigma = 1.786") {
  const auto fit = ej::fit_log_normal_mass_cdf(ej::carrier_2003_table);
  MESSAGE("fit mu = " << fit.mu << ", sigma = " << fit.sigma << ", rms = " << fit.rms_percent << " %");
  // The reference prints 4 digits of a fit to its own digitisation: agreement to the last digit.
  CHECK(fit.mu == regolith::test::rel(-2.649, 1e-3));
  CHECK(fit.sigma == regolith::test::rel(1.786, 1e-3));
  CHECK(fit.rms_percent < 1.0);
}

TEST_CASE("the largest expected NEO (5% in 10 years) is 8.60e5 kg, 8.18 m (printed 2.4e5 kg, 5.3 m)") {
  // Eq. 3.5 with its own numbers: (2.89e-11 * 3.793e13 * 10 / 0.05)^(1/0.9) = 8.60e5 kg; the
  // printed 2.4e5 kg does not follow from the printed formula.
  const double m = ej::largest_neo_mass(0.05, 10.0);
  CHECK(m == regolith::test::rel(8.60e5, 2e-3));
  CHECK(ej::sphere_diameter(m, 3000.0) == regolith::test::rel(8.18, 1e-3));
}

TEST_CASE("escape speed 2375.94 m/s and rotation speed 4.62 m/s are right as printed") {
  CHECK(ej::escape_speed() == regolith::test::rel(2375.94, 5e-7));
  CHECK(ej::rotation_speed() == regolith::test::rel(4.62, 1e-3));
}

TEST_CASE("the Coriolis parameter is 2 Omega = 5.3233e-6 rad/s (printed 5.328e-6) and Ro > 128") {
  const double f = ej::coriolis_parameter();
  CHECK(f == regolith::test::rel(5.3233e-6, 1e-4));
  CHECK(f == regolith::test::rel(regolith::lunar::coriolis_parameter, 1e-14));
  // A = v^2/L from the example (70 m/s, 3 km) is 1.633 m/s^2, "basically g".
  CHECK(70.0 * 70.0 / 3000.0 == regolith::test::rel(1.633, 3e-4));
  // Ro ~ 1 needs v = A/f = 306.8 km/s; at escape speed Ro = 129.1 (printed "~128" from the
  // misprinted f and A rounded to 1.63): the conclusion - ignore Coriolis - stands.
  CHECK(70.0 * 70.0 / 3000.0 / f == regolith::test::rel(306.8e3, 1e-3));
  CHECK(ej::rossby_number_hop(ej::escape_speed()) == regolith::test::rel(129.1, 1e-3));
  CHECK(ej::rossby_number_hop(ej::escape_speed()) > 128.0);
  CHECK(ej::rossby_number(70.0, 3000.0) == regolith::test::rel(4383., 1e-3));
}

TEST_CASE("power-law indices convert as eqs. 4.16-4.19 and reproduce Table 5") {
  const auto k = ej::PowerLawIndices::from_alpha(0.44);
  CHECK(k.beta == regolith::test::rel(0.8533, 1e-3));  // granite 0.85
  CHECK(-k.gamma == regolith::test::rel(2.56, 1e-12));
  CHECK(ej::table5::basalt_cour_palais_1969.alpha == regolith::test::rel(-0.6, 1e-12));
  CHECK(-ej::table5::basalt_cour_palais_1969.gamma == regolith::test::rel(3.6, 1e-12));
  CHECK(ej::table5::apollo_carrier_2003.alpha == regolith::test::rel(-0.55, 1e-12));
  CHECK(ej::table5::apollo_carrier_2003.beta == regolith::test::rel(1.1833, 1e-3));  // 1.18
  CHECK(ej::table5::gabbro.beta == regolith::test::rel(0.53, 1e-12));
  for (double a : {-0.6, 0.3, 1.8}) {
    const auto p = ej::PowerLawIndices::from_alpha(a);
    CHECK(p.beta == regolith::test::rel(-p.gamma / 3.0, 1e-12));  // 4.16
    CHECK(p.delta == regolith::test::rel(a / 3.0, 1e-12));        // 4.19
  }
}

TEST_CASE("selenographic distance, bearings and destination (4.80-4.91) are mutually consistent") {
  const double rm = regolith::lunar::radius, d2r = std::numbers::pi / 180;
  // Equator to pole: a quarter meridian, heading north, arriving heading north.
  const ej::LatLon eq{0.0, 0.3}, np{std::numbers::pi / 2, 0.3};
  CHECK(ej::great_circle_distance(eq, np) == regolith::test::rel(std::numbers::pi / 2 * rm, 1e-14));
  CHECK(ej::initial_bearing(eq, np) == doctest::Approx(0.0).epsilon(1e-14));
  // Along the equator eastwards: bearing 90 deg both ends; long way = 2 pi r - short.
  const ej::LatLon e2{0.0, 0.3 + 10 * d2r};
  CHECK(ej::initial_bearing(eq, e2) == regolith::test::rel(std::numbers::pi / 2, 1e-14));
  CHECK(ej::final_bearing(eq, e2) == regolith::test::rel(std::numbers::pi / 2, 1e-14));
  CHECK(ej::great_circle_distance(eq, e2) + ej::great_circle_distance_long(eq, e2) ==
        regolith::test::rel(2 * std::numbers::pi * rm, 1e-14));
  regolith::Rng rng(41, 0);
  for (int i = 0; i < 1000; ++i) {
    const ej::LatLon a{std::asin(rng.uniform(-0.99, 0.99)), rng.uniform(-3.0, 3.0)};
    const ej::LatLon b{std::asin(rng.uniform(-0.99, 0.99)), rng.uniform(-3.0, 3.0)};
    const double D = ej::great_circle_distance(a, b);
    const auto c = ej::destination(a, D, ej::initial_bearing(a, b));
    // Round trip lands on b (compare by distance, longitude wraps).
    CHECK(ej::great_circle_distance(c, b) < 1e-6 * rm * 1e-3);
    // Haversine identities 4.84-4.85.
    const double h = ej::haversine(a, b);
    CHECK(std::cos(D / rm) == doctest::Approx(1 - 2 * h).epsilon(1e-12));
    CHECK(std::sin(D / rm) == doctest::Approx(2 * std::sqrt(h * (1 - h))).epsilon(1e-12));
  }
}
