// Free-molecular sphere coefficients against 40-digit evaluations (mpmath), their
// limits (Epstein drag, large-S asymptotes), an independent heat formula, and a Monte
// Carlo of molecules striking a diffusely re-emitting sphere (Gallis et al. 2001 style).
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <numbers>
#include <regolith/core/random.hpp>
#include <regolith/coupling/free_molecular.hpp>

using namespace regolith;
using namespace regolith::coupling;

TEST_CASE("sphere coefficients match 40-digit reference values across the series thresholds") {
  // Reference numbers: mpmath at 40 digits from the closed forms of docs/physics-notes.md A (eq. 18
  // corrected, eq. 20, eq. 22 corrected). Columns: S, S C_D (no re-emission), S St', r'.
  struct Row {
    double s, scd, sst, r;
  };
  const Row rows[] = {
      {0.001, 3.0090117140568797, 0.141047442902733, 2.6666663111112804},
      {0.05, 3.0105153492237282, 0.14116490600912833, 2.6657788347808761},
      {0.0999, 3.0150128277762984, 0.14151614641395102, 2.6631350063026013},
      {0.3, 3.0628285732916129, 0.14524121855155402, 2.6359842989444214},
      {3.0, 6.6481482765840458, 0.39583329249401807, 2.0994154618400732},
      {12.0, 24.166377314814815, 1.5052083333333333, 2.0068963860053825},
  };
  for (const auto& row : rows) {
    CAPTURE(row.s);
    CHECK(reduced_drag_coefficient(row.s, 0.0, 0.0) == regolith::test::rel(row.scd, 1e-14));
    CHECK(reduced_stanton_number(row.s) == regolith::test::rel(row.sst, 1e-14));
    CHECK(recovery_factor(row.s) == regolith::test::rel(row.r, 1e-13));
  }
  // docs/physics-notes.md A check values.
  CHECK(drag_coefficient(1.0) == regolith::test::rel(4.753749922058571, 1e-14));
  CHECK(stanton_number(1.0) == regolith::test::rel(0.1839506172668587, 1e-14));
  CHECK(recovery_factor(1.0) == regolith::test::rel(2.427359360442372, 1e-14));
  CHECK(recovery_factor(0.0) == regolith::test::rel(8.0 / 3.0, 1e-15));
}

TEST_CASE("the series and closed forms join continuously at their thresholds") {
  for (double s0 : {0.02, 0.1, 0.4}) {
    const double lo = std::nextafter(s0, 0.0), hi = s0;
    CHECK(reduced_drag_coefficient(lo) == regolith::test::rel(reduced_drag_coefficient(hi), 1e-13));
    CHECK(reduced_stanton_number(lo) == regolith::test::rel(reduced_stanton_number(hi), 1e-14));
    CHECK(recovery_factor(lo) == regolith::test::rel(recovery_factor(hi), 1e-13));
  }
}

TEST_CASE("large speed ratios approach the hypersonic asymptotes") {
  const double s = 40.0;
  // C_D -> 2 + 2/S^2 - 1/(2 S^4) + re-emission term; St' -> 1/8 + 1/(16 S^2); r' -> 2 + 1/S^2.
  const double wall = 2 * std::sqrt(std::numbers::pi) / (3 * s);
  CHECK(drag_coefficient(s) == regolith::test::rel(2 + 2 / (s * s) - 0.5 / std::pow(s, 4) + wall, 1e-12));
  CHECK(stanton_number(s) == regolith::test::rel(0.125 + 1 / (16 * s * s), 1e-6));
  CHECK(recovery_factor(s) == regolith::test::rel(2 + 1 / (s * s), 1e-6));
  CHECK_THROWS_AS(drag_coefficient(0.0), invalid_argument);
  CHECK_THROWS_AS(speed_ratio(1.0, -3.0, 1e-26), invalid_argument);
}

TEST_CASE("at vanishing speed ratio the drag is Epstein's: (4 pi/3) a^2 n m c_mean U (1 + pi/8)") {
  const double n = 1e21, T = 300, m = 4.65e-26, a = 5e-6, U = 1e-3;
  const LocalGas gas{n, T, m, Vec3(U, 0, 0), 2.0};
  const SphereState grain{a, Vec3::Zero(), T};
  const auto ex = sphere_exchange(FreeMolecularSphere{}, gas, grain);
  const double c_mean = std::sqrt(8 * constants::boltzmann * T / (std::numbers::pi * m));
  const double epstein = 4 * std::numbers::pi / 3 * a * a * n * m * c_mean * U * (1 + std::numbers::pi / 8);
  CHECK(ex.force.x() == regolith::test::rel(epstein, 1e-9));  // O(S^2) = 1e-11 correction
  CHECK(std::abs(ex.force.y()) == 0.0);
}

TEST_CASE("heat to the grain equals the independent finite form of docs/physics-notes.md A, also at S = 0") {
  const double n = 8e21, m = 4.65e-26, a = 0.5e-6;
  for (double s : {0.0, 1e-9, 0.05, 0.7, 2.0, 8.0}) {
    for (auto [T, Tw] : {std::pair{1000.0, 200.0}, {300.0, 400.0}}) {
      CAPTURE(s);
      CAPTURE(Tw);
      const double U = s * std::sqrt(2 * constants::boltzmann * T / m);
      const LocalGas gas{n, T, m, Vec3(0, U, 0), 2.0};
      const SphereState grain{a, Vec3::Zero(), Tw};
      const double q1 = sphere_exchange(FreeMolecularSphere{}, gas, grain).heat_rate;
      const double q2 = sphere_heat_rate_direct(gas, grain);
      CHECK(q1 == regolith::test::rel(q2, 1e-12));
    }
  }
  // Eq. 19 as printed gives 0.085x this for gamma = 1.4: the test would catch that form.
}

TEST_CASE("Monte Carlo of molecules hitting a diffuse sphere reproduces drag and heat") {
  // Grain at rest, gas drifting with S = 0.8, N2 (zeta = 2), T = 1000 K, T_w = 200 K.
  // Molecules with velocity c strike at rate n pi a^2 |c|; each gives momentum
  // m c + (2/3) m sqrt(pi k T_w / (2 m)) c_hat and energy 1/2 m c^2 + e_int - (2 + zeta/2) k T_w,
  // with <e_int> = (zeta/2) k T. We average these |c|-weighted over Maxwellian samples.
  const double n = 1e20, T = 1000, Tw = 200, m = 4.65e-26, a = 1e-6, zeta = 2.0, k = constants::boltzmann;
  const double vmp = std::sqrt(2 * k * T / m);
  const Vec3 U(0.8 * vmp, 0, 0);
  const LocalGas gas{n, T, m, U, zeta};
  const SphereState grain{a, Vec3::Zero(), Tw};
  const auto ex = sphere_exchange(FreeMolecularSphere{}, gas, grain);

  Rng rng(20240306, 0, 0);
  const int samples = 400000;
  double fx = 0, fx2 = 0, q = 0, q2 = 0;
  const double reemit = (2.0 / 3.0) * m * std::sqrt(std::numbers::pi * k * Tw / (2 * m));
  for (int i = 0; i < samples; ++i) {
    const Vec3 c = rng.maxwellian(T, m, U);
    const double speed = c.norm();
    const double px = speed * (m * c.x() + reemit * c.x() / speed);
    const double e = speed * (0.5 * m * speed * speed + 0.5 * zeta * k * T - (2 + 0.5 * zeta) * k * Tw);
    fx += px;
    fx2 += px * px;
    q += e;
    q2 += e * e;
  }
  const double scale = n * std::numbers::pi * a * a;
  const double mean_f = fx / samples, mean_q = q / samples;
  const double sigma_f = std::sqrt((fx2 / samples - mean_f * mean_f) / samples);
  const double sigma_q = std::sqrt((q2 / samples - mean_q * mean_q) / samples);
  // 4 sigma (sigma estimated from the samples: ~0.2% of the drag, ~0.3% of the heat).
  CHECK(std::abs(scale * mean_f - ex.force.x()) < 4 * scale * sigma_f);
  CHECK(std::abs(scale * mean_q - ex.heat_rate) < 4 * scale * sigma_q);
  CHECK(sigma_f / mean_f < 0.005);
}

TEST_CASE("tabulated sphere coefficients track the closed forms to their interpolation error") {
  const TabulatedSphere linear(20.0, 2001, Interpolation::linear);
  const TabulatedSphere cubic(20.0, 401, Interpolation::cubic);
  const FreeMolecularSphere exact;
  // Linear, h = 0.01: error <= h^2/8 max|f''| ~ 1e-5 * O(1); cubic, h = 0.05: O(h^4).
  for (double s = 0.0; s < 25.0; s += 0.0137) {
    CAPTURE(s);
    CHECK(linear.reduced_drag_body(s) == regolith::test::rel(exact.reduced_drag_body(s), 2e-5));
    CHECK(linear.recovery_factor(s) == regolith::test::rel(exact.recovery_factor(s), 2e-5));
    CHECK(cubic.reduced_drag_body(s) == regolith::test::rel(exact.reduced_drag_body(s), 1e-7));
    CHECK(cubic.reduced_stanton(s) == regolith::test::rel(exact.reduced_stanton(s), 1e-7));
  }
  const auto e = linear.drag_table().max_error([](double s) { return reduced_drag_coefficient(s, 0.0, 0.0); });
  CHECK(e.max_rel < 2e-5);
}
