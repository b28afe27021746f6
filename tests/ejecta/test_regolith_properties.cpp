// Regolith properties (section 2): the worked densities at 60 cm, the closed-form averages
// against an independent quadrature of eq. 2.2, and eq. 2.11 against a quadrature of 2.10.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <regolith/ejecta/regolith_properties.hpp>

namespace ej = regolith::ejecta;

namespace {
// Crater-volume average of f over depth z [m] with cross-section weight w(z'/z) (adaptive G-K).
template <class F, class W>
double average(F f, W w, double z) {
  using boost::math::quadrature::gauss_kronrod;
  const double num =
      gauss_kronrod<double, 61>::integrate([&](double zp) { return f(zp) * w(zp / z); }, 0.0, z, 15, 1e-14);
  const double den = gauss_kronrod<double, 61>::integrate([&](double zp) { return w(zp / z); }, 0.0, z, 15, 1e-14);
  return num / den;
}
}  // namespace

TEST_CASE("regolith densities averaged to 60 cm are the printed 1.648, 1.604 and 1.584 g/cm^3") {
  // The reference rounds to 1.65, 1.60, 1.58 in the text; docs/physics-notes.md D gives 4 digits.
  CHECK(ej::bulk_density_depth_average(0.60) == regolith::test::rel(1648.0, 5e-4));
  CHECK(ej::bulk_density_ellipsoid_average(0.60) == regolith::test::rel(1604.0, 5e-4));
  CHECK(ej::bulk_density_paraboloid_average(0.60) == regolith::test::rel(1584.0, 5e-4));
  CHECK(ej::bulk_density(0.0) == regolith::test::rel(1301.33, 1e-5));  // "1.30 g/cm^3 at the surface"
  CHECK(ej::bulk_density(1e3) == regolith::test::rel(1920.0, 1e-4));   // -> 1.92 at depth
}

TEST_CASE("closed-form density averages equal a quadrature of eq. 2.2 at all depths") {
  auto rho = [](double z) { return ej::bulk_density(z); };
  for (double z : {1e-4, 5e-3, 0.02, 0.1, 0.6, 3.0, 20.0}) {
    CHECK(ej::bulk_density_depth_average(z) == regolith::test::rel(average(
                                                                       rho, [](double) { return 1.0; }, z),
                                                                   1e-12));
    CHECK(ej::bulk_density_ellipsoid_average(z) ==
          regolith::test::rel(average(
                                  rho, [](double t) { return 1.0 - t * t; }, z),
                              1e-11));
    CHECK(ej::bulk_density_paraboloid_average(z) == regolith::test::rel(average(
                                                                            rho, [](double t) { return 1.0 - t; }, z),
                                                                        1e-11));
  }
  // Volume averages weight the loose top more: depth > ellipsoid > paraboloid (Fig. 1).
  CHECK(ej::bulk_density_depth_average(0.6) > ej::bulk_density_ellipsoid_average(0.6));
  CHECK(ej::bulk_density_ellipsoid_average(0.6) > ej::bulk_density_paraboloid_average(0.6));
}

TEST_CASE("eq. 2.11 is the paraboloid-volume average of the shear strength of eq. 2.10") {
  auto tau = [](double z) { return ej::shear_strength(z); };
  for (double z : {0.1, 0.4, 0.7, 1.5, 2.4, 3.0, 6.0}) {
    // 2.10 is discontinuous at 50 and 250 cm: integrate piecewise.
    using boost::math::quadrature::gauss_kronrod;
    auto w = [z](double zp) { return 1.0 - zp / z; };
    double num = 0;
    double lo = 0;
    for (double edge : {0.5, 2.5, 1e9}) {
      const double hi = std::min(edge, z);
      if (hi > lo)
        num += gauss_kronrod<double, 61>::integrate([&](double zp) { return tau(zp) * w(zp); }, lo, hi, 15, 1e-14);
      lo = hi;
    }
    const double avg = num / (0.5 * z);
    CHECK(ej::shear_strength_paraboloid_average(z) == regolith::test::rel(avg, 1e-12));
    // Printed 2.11: its middle-piece coefficients 7.163 and 118.33 should be 7.111 and 117.04
    // (exact average of 2.10), an error below 3e-4 relative.
    CHECK(ej::shear_strength_paraboloid_average_printed(z) == regolith::test::rel(avg, 3e-4));
  }
}

TEST_CASE("regolith inputs out of range throw") {
  CHECK_THROWS_AS((void)ej::bulk_density(-0.1), regolith::invalid_argument);
  CHECK_THROWS_AS((void)ej::bulk_density_from_porosity(3100, 1.0), regolith::invalid_argument);
  CHECK(ej::bulk_density_from_porosity(3100, 0.46) == regolith::test::rel(1674.0, 1e-12));
}
