// Constants against the values their sources print.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <regolith/core/constants.hpp>

namespace lunar = regolith::lunar;

TEST_CASE("CODATA 2018 constants are consistent: R = k N_A and the atomic mass unit is 1e-3 kg/mol / N_A") {
  CHECK(regolith::constants::gas_constant == regolith::test::rel(8.314462618, 1e-10));
  // m_u = M_u / N_A with M_u = 0.99999999965e-3 kg/mol (CODATA 2018).
  CHECK(regolith::constants::atomic_mass_unit ==
        regolith::test::rel(0.99999999965e-3 / regolith::constants::avogadro, 1e-10));
}

TEST_CASE("lunar constants reproduce the ejecta model's derived numbers") {
  // docs/physics-notes.md D: escape speed 2375.94 m/s (eq. 4.28 prints 2.376 km/s).
  CHECK(lunar::escape_speed() == regolith::test::rel(2375.94, 2e-6));
  // Section 5: g = GM/r_m^2 = 1.625 m/s^2 as printed (1.6246 before rounding).
  CHECK(lunar::surface_gravity() == regolith::test::rel(lunar::surface_gravity_quoted, 5e-4));
  // Eq. 4.92: 2 pi 1737.1 km / 27.322 d = 4.6236 m/s, printed rounded to 4.62 m/s.
  CHECK(std::round(lunar::equatorial_rotation_speed * 100.0) / 100.0 == 4.62);
  CHECK(lunar::equatorial_rotation_speed == regolith::test::rel(4.62358, 1e-5));
  // docs/physics-notes.md D: f = 2 Omega = 5.3233e-6 rad/s (the printed 5.328e-6 is a misprint).
  CHECK(lunar::coriolis_parameter == regolith::test::rel(5.3233e-6, 1e-4));
}
