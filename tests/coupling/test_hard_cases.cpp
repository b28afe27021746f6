// Hard cases of the free-molecular sphere: the coefficients, the tables and the
// exchange from S = 0 to S = 1e8, against the limits theory gives - Epstein drag at S -> 0,
// the hypersonic asymptotes S C_D -> 2S + 2/S, S St' -> S/8 + 1/(16 S), r' -> 2 + 1/S^2 and
// the heat flux -> 1/2 alpha rho U^3 pi a^2 as S -> infinity - and the monotonicity of
// C_D, St' and r' (all fall with S) and of S C_D and S St' (both rise).
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <regolith/coupling/free_molecular.hpp>
#include <string>
#include <vector>

using namespace regolith;
using namespace regolith::coupling;

namespace {
constexpr double eps = std::numeric_limits<double>::epsilon();

// S = 0, then 1e-12 ... 1e8 in steps of 10^(1/16), plus both sides of every switch in the
// implementation (series thresholds 0.1 and 0.4, the former 0.02) and of a table end at 20.
std::vector<double> speed_ratios() {
  std::vector<double> s{0.0};
  for (int k = -12 * 16; k <= 8 * 16; ++k) s.push_back(std::pow(10.0, k / 16.0));
  for (double edge : {0.02, 0.1, 0.4, 20.0}) {
    s.push_back(std::nextafter(edge, 0.0));
    s.push_back(edge);
    s.push_back(std::nextafter(edge, 1.0e9));
  }
  std::sort(s.begin(), s.end());
  return s;
}

// f(s[i+1]) >= f(s[i]) up to a few rounding errors of the larger value (neighbouring S
// below 1e-8 give values that differ only in round-off).
template <class F>
void check_rising(const std::vector<double>& s, F f, const std::string& what) {
  for (std::size_t i = 0; i + 1 < s.size(); ++i) {
    const double a = f(s[i]), b = f(s[i + 1]);
    CAPTURE(what);
    CAPTURE(s[i]);
    CAPTURE(s[i + 1]);
    REQUIRE(std::isfinite(a));
    CHECK(b >= a - 8 * eps * std::abs(a));
  }
}
}  // namespace

TEST_CASE("sphere coefficients from S = 0 to 1e8: finite, monotone, bounded by their limits") {
  const auto s = speed_ratios();
  const double sp = std::sqrt(std::numbers::pi);
  check_rising(
      s, [](double x) { return reduced_drag_coefficient(x, 0.0, 0.0); }, "S C_D rises");
  check_rising(
      s, [](double x) { return reduced_drag_coefficient(x, 1.0, 1.0); }, "S C_D (diffuse) rises");
  check_rising(
      s, [](double x) { return reduced_stanton_number(x); }, "S St' rises");
  check_rising(
      s, [](double x) { return -recovery_factor(x); }, "r' falls");
  std::vector<double> positive(s.begin() + 1, s.end());
  check_rising(
      positive, [](double x) { return -drag_coefficient(x, 0.0, 0.0); }, "C_D falls");
  check_rising(
      positive, [](double x) { return -stanton_number(x); }, "St' falls");
  for (double x : s) {
    CAPTURE(x);
    // Bounds from the limits: 2 <= r' <= 8/3; C_D >= 2 (its large-S limit from above);
    // St' >= 1/8; S C_D and S St' above both their S = 0 values and their leading terms 2S, S/8.
    CHECK(recovery_factor(x) >= 2.0);
    CHECK(recovery_factor(x) <= 8.0 / 3.0 * (1 + eps));
    CHECK(reduced_drag_coefficient(x, 0.0, 0.0) >= std::max(16.0 / (3.0 * sp) * (1 - eps), 2.0 * x * (1 - eps)));
    CHECK(reduced_stanton_number(x) >= std::max(1.0 / (4.0 * sp) * (1 - eps), x / 8.0 * (1 - eps)));
    if (x > 0) {
      CHECK(drag_coefficient(x, 0.0, 0.0) >= 2.0 * (1 - eps));
      CHECK(stanton_number(x) >= 0.125 * (1 - eps));
    }
  }
}

TEST_CASE("sphere coefficients meet their asymptotes at S = 1e-12 and S = 1e8") {
  const double sp = std::sqrt(std::numbers::pi);
  // S -> 0: S C_D -> 16/(3 sqrt(pi)) (+ 2 sqrt(pi)/3 re-emitted), S St' -> 1/(4 sqrt(pi)),
  // r' -> 8/3; the first corrections are O(S^2) = 1e-24.
  const double lo = 1e-12;
  CHECK(reduced_drag_coefficient(lo, 0.0, 0.0) == regolith::test::rel(16.0 / (3.0 * sp), 2 * eps));
  CHECK(reduced_drag_coefficient(lo) == regolith::test::rel(16.0 / (3.0 * sp) + 2.0 * sp / 3.0, 2 * eps));
  CHECK(reduced_stanton_number(lo) == regolith::test::rel(1.0 / (4.0 * sp), 2 * eps));
  CHECK(recovery_factor(lo) == regolith::test::rel(8.0 / 3.0, 2 * eps));
  // S -> inf: the next terms beyond those written are O(S^-3) relative, 1e-24 at 1e8.
  for (double hi : {1e4, 1e6, 1e8}) {
    CAPTURE(hi);
    CHECK(reduced_drag_coefficient(hi, 0.0, 0.0) == regolith::test::rel(2 * hi + 2 / hi, 4 * eps));
    CHECK(reduced_stanton_number(hi) == regolith::test::rel(hi / 8 + 1 / (16 * hi), 4 * eps));
    CHECK(recovery_factor(hi) == regolith::test::rel(2 + 1 / (hi * hi), 4 * eps));
  }
}

TEST_CASE("TabulatedSphere stays monotone, finite and continuous with the closed forms from S = 0 to 1e8") {
  const auto s = speed_ratios();
  const TabulatedSphere linear(20.0, 2001, Interpolation::linear);
  const TabulatedSphere cubic(20.0, 401, Interpolation::cubic);
  // Linear interpolation of monotone nodes is monotone; beyond the table the closed forms
  // take over, so the sequence must stay monotone across S = 20 too.
  check_rising(
      s, [&](double x) { return linear.reduced_drag_body(x); }, "table S C_D rises");
  check_rising(
      s, [&](double x) { return linear.reduced_stanton(x); }, "table S St' rises");
  check_rising(
      s, [&](double x) { return -linear.recovery_factor(x); }, "table r' falls");
  const FreeMolecularSphere exact;
  for (double x : s) {
    CAPTURE(x);
    // Within the table: the interpolation error bound of the existing table test (h^2/8 |f''|
    // for h = 0.01, O(h^4) for the cubic); beyond it, the closed forms themselves.
    if (x <= 20.0) {
      CHECK(linear.reduced_drag_body(x) == regolith::test::rel(exact.reduced_drag_body(x), 2e-5));
      CHECK(linear.reduced_stanton(x) == regolith::test::rel(exact.reduced_stanton(x), 2e-5));
      CHECK(linear.recovery_factor(x) == regolith::test::rel(exact.recovery_factor(x), 2e-5));
      CHECK(cubic.reduced_drag_body(x) == regolith::test::rel(exact.reduced_drag_body(x), 1e-7));
      CHECK(cubic.reduced_stanton(x) == regolith::test::rel(exact.reduced_stanton(x), 1e-7));
      CHECK(cubic.recovery_factor(x) == regolith::test::rel(exact.recovery_factor(x), 1e-7));
    } else {
      CHECK(linear.reduced_drag_body(x) == exact.reduced_drag_body(x));
      CHECK(linear.reduced_stanton(x) == exact.reduced_stanton(x));
      CHECK(linear.recovery_factor(x) == exact.recovery_factor(x));
      CHECK(cubic.reduced_drag_body(x) == exact.reduced_drag_body(x));
    }
  }
  // The table's last node is the closed form at S = 20, so the switch is continuous.
  CHECK(linear.reduced_drag_body(20.0) ==
        regolith::test::rel(exact.reduced_drag_body(std::nextafter(20.0, 21.0)), 1e-14));
}

TEST_CASE(
    "sphere_exchange from S = 0 to 1e8: Epstein at rest, rho U^2 pi a^2 and 1/2 alpha rho U^3 pi a^2 at S -> inf") {
  // N2-like gas at 300 K; the speed ratio is set by the gas velocity (U = S vmp, up to
  // 4e10 m/s at S = 1e8: a numerical range, not a physical flow).
  const double n = 1e21, T = 300, m = 4.65e-26, a = 5e-6, zeta = 2.0, Tw = 250, alpha = 0.9;
  const double vmp = std::sqrt(2 * constants::boltzmann * T / m), rho = n * m, area = std::numbers::pi * a * a;
  const double sp = std::sqrt(std::numbers::pi);
  double last_force = 0.0;
  for (int k = -12 * 4; k <= 8 * 4; ++k) {
    const double s = k == -48 ? 0.0 : std::pow(10.0, k / 4.0);
    CAPTURE(s);
    const double U = s * vmp;
    const LocalGas gas{n, T, m, Vec3(0.6 * U, 0.0, -0.8 * U), zeta};
    const SphereState grain{a, Vec3::Zero(), Tw};
    const auto ex = sphere_exchange(FreeMolecularSphere{}, gas, grain, alpha);
    const auto tab = sphere_exchange(TabulatedSphere{}, gas, grain, alpha);
    REQUIRE(ex.force.allFinite());
    REQUIRE(std::isfinite(ex.heat_rate));
    REQUIRE(tab.force.allFinite());
    REQUIRE(std::isfinite(tab.heat_rate));
    if (s == 0.0)
      CHECK(ex.speed_ratio == 0.0);
    else
      CHECK(ex.speed_ratio == regolith::test::rel(s, 4 * eps));
    // The drag is along U - V_p, and grows with S.
    const double f = ex.force.norm();
    CHECK(std::abs(ex.force.y()) == 0.0);
    CHECK(std::abs(ex.force.x() * 0.8 + ex.force.z() * 0.6) <= 1e-15 * f);
    CHECK(f >= last_force);
    last_force = f;
    // The heat equals the independent finite form of docs/physics-notes.md A at every S.
    const double direct = sphere_heat_rate_direct(gas, grain, alpha);
    CHECK(ex.heat_rate == regolith::test::rel(direct, 1e-12));
    if (s > 0 && s < 1e-4) {
      // Epstein with accommodation alpha: (4/3) pi a^2 n m c_mean U (1 + alpha pi/8 sqrt(Tw/T)),
      // O(S^2) corrections.
      const double c_mean = std::sqrt(8 * constants::boltzmann * T / (std::numbers::pi * m));
      const double epstein =
          4.0 / 3.0 * area * n * m * c_mean * U * (1 + alpha * std::numbers::pi / 8 * std::sqrt(Tw / T));
      CHECK(f == regolith::test::rel(epstein, 1e-7));
    }
    if (s >= 1e4) {
      // Drag rho U^2 pi a^2 (C_D -> 2) up to the re-emission term alpha sqrt(pi Tw/T) / (3 S)
      // and 1/S^2; heat 1/2 alpha rho U^3 pi a^2 up to O(1/S^2) and the wall term
      // O(Tw / (T S^2)). Tolerances: the first neglected term, doubled.
      const double wall = alpha * 2 * sp / 3 * std::sqrt(Tw / T);
      CHECK(f == regolith::test::rel(rho * U * U * area * (1 + wall / (2 * s)), 2 / (s * s) + 1e-15));
      CHECK(ex.heat_rate == regolith::test::rel(0.5 * alpha * rho * U * U * U * area, 10 / (s * s) + 1e-15));
    }
  }
  // At S = 0 exactly: no force, conduction heat alpha p sqrt(RT/2) pi a^2 [(1 + (4 + zeta)(1 - Tw/T)) G(0) -
  // 2/sqrt(pi)], G(0) = 2/sqrt(pi) * 1/2 + 1/sqrt(pi) = 2/sqrt(pi).
  const auto rest = sphere_exchange(FreeMolecularSphere{}, LocalGas{n, T, m, Vec3::Zero(), zeta},
                                    SphereState{a, Vec3::Zero(), Tw}, alpha);
  CHECK(rest.force.norm() == 0.0);
  const double p = n * constants::boltzmann * T;
  const double conduction = area * alpha * p * std::sqrt(constants::boltzmann / m * T / 2) *
                            ((1 + (4 + zeta) * (1 - Tw / T)) * 2 / sp - 2 / sp);
  CHECK(rest.heat_rate == regolith::test::rel(conduction, 1e-13));
}
