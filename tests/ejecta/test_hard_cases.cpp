// Hard cases of the ballistics: launches within 1e-9 (relative) of the escape speed,
// grazing (zenith -> pi/2) and vertical (zenith -> 0) launches, and launch_from at those limits.
// References, all independent of ballistics.hpp's forms and evaluated in long double:
//  - the classical ellipse: a = r_m / (2 (1 - nu)), e^2 = 1 - 4 nu (1 - nu) sin^2(gamma), the
//    launch's eccentric anomaly E0 from 1 - cos E0 = 4 nu (1 - nu) cos^2(gamma) / (e (e + 2 nu - 1))
//    (cancellation-free near e = 1), flight time 2 (pi - E0 + e sin E0) / n, and the ground
//    distance 2 r_m (pi - theta0) from tan(theta0 / 2) = sqrt((1 + e) / (1 - e)) tan(E0 / 2);
//  - the escape limit: a parabola, range 4 r_m gamma, Barker's equation for the time to a height;
//  - the flat-ground hop D = v^2 sin(2 elevation) / g, T = 2 v sin(elevation) / g;
//  - radial Kepler motion for a vertical launch.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <regolith/ejecta/ballistics.hpp>
#include <regolith/ejecta/launch.hpp>

namespace ej = regolith::ejecta;
using regolith::Vec3;

namespace {
using ld = long double;
constexpr double pi = std::numbers::pi;
const ld pi_l = std::acos(ld{-1});

struct Ellipse {
  ld a, e, n, range, time, apex_height;
};
// 1 - v / v_esc in long double from the double v the code sees: v_esc - v is exact in double
// (Sterbenz), whereas 1 - (v / v_esc) would carry the quotient's rounding, 5e-20 / 1e-12 relative.
ld below_escape(double v, double ve) { return ld{ve - v} / ld{ve}; }

// The bound orbit of a surface launch at v = (1 - d) v_esc, zenith gamma, from the classical elements.
Ellipse ellipse(ld d, ld gamma) {
  const ld rm = ej::moon.radius, gm = ej::moon.gm;
  const ld x = 1 - d, nu = x * x, one_minus_nu = d * (2 - d);
  const ld s = std::sin(gamma), c = std::cos(gamma);
  Ellipse o{};
  o.a = rm / (2 * one_minus_nu);
  const ld one_minus_e2 = 4 * nu * one_minus_nu * s * s;
  o.e = std::sqrt(1 - one_minus_e2);
  o.n = std::sqrt(gm / (o.a * o.a * o.a));
  // The launch's eccentric anomaly E0 in (0, pi) from cos E0 = (1 - r_m / a) / e = (2 nu - 1) / e,
  // through whichever of 1 -+ cos E0 has no cancellation: e -+ (2 nu - 1) = 4 nu (1 - nu) cos^2 /
  // (e +- (2 nu - 1)). Then the flight 2 (pi - E0 + e sin E0) / n (formed from pi - E0 when that is
  // small) and the ground distance
  // 2 r_m (pi - theta0), theta0 from tan(theta0 / 2) = sqrt((1 + e) / (1 - e)) tan(E0 / 2).
  const ld q = 4 * nu * one_minus_nu * c * c, one_minus_e = one_minus_e2 / (1 + o.e);
  ld pi_minus_theta0;
  if (2 * nu - 1 >= 0) {  // launch nearer the periapsis: E0 small for a near-escape launch
    const ld e0 = 2 * std::asin(std::sqrt(q / (o.e * (o.e + 2 * nu - 1)) / 2));
    pi_minus_theta0 = pi_l - 2 * std::atan(std::sqrt((1 + o.e) / one_minus_e) * std::tan(e0 / 2));
    o.time = 2 * (pi_l - e0 + o.e * std::sin(e0)) / o.n;
  } else {  // nearer the apoapsis (a grazing launch below the circular speed): phi = pi - E0 small
    const ld phi = 2 * std::asin(std::sqrt(q / (o.e * (o.e + 1 - 2 * nu)) / 2));
    pi_minus_theta0 = 2 * std::atan(std::sqrt(one_minus_e / (1 + o.e)) * std::tan(phi / 2));
    o.time = 2 * (phi + o.e * std::sin(phi)) / o.n;  // sin E0 = sin phi
  }
  o.range = 2 * rm * pi_minus_theta0;
  o.apex_height = o.a * (1 + o.e) - rm;
  return o;
}

// Time from a surface launch at exactly v_esc, zenith gamma, to height h on the way up: the
// parabola p = 2 r_m sin^2(gamma) (h = r_m v_esc sin(gamma), v_esc^2 = 2 GM / r_m), launch true
// anomaly theta0 = pi - 2 gamma, Barker t = sqrt(p^3 / GM) / 2 [D + D^3 / 3], D = tan(theta / 2).
ld parabola_time_to_height(ld gamma, ld h) {
  const ld rm = ej::moon.radius, gm = ej::moon.gm;
  const ld p = 2 * rm * std::sin(gamma) * std::sin(gamma);
  const ld theta0 = pi_l - 2 * gamma;
  const ld theta1 = std::acos(p / (rm + h) - 1);
  auto barker = [&](ld theta) {
    const ld d = std::tan(theta / 2);
    return std::sqrt(p * p * p / gm) / 2 * (d + d * d * d / 3);
  };
  return barker(theta1) - barker(theta0);
}

// Radial Kepler motion: the time from r to the apex r_max = r_m / (1 - nu) of a vertical launch
// at v = (1 - d) v_esc.
ld radial_time_to_apex(ld d, ld r) {
  const ld rm = ej::moon.radius, gm = ej::moon.gm;
  const ld r_max = rm / (d * (2 - d));
  const ld q = r / r_max;
  return std::sqrt(r_max * r_max * r_max / (2 * gm)) * (std::sqrt(q * (1 - q)) + std::acos(std::sqrt(q)));
}
}  // namespace

TEST_CASE("launches within 1e-9 of the escape speed: finite range, time and apex that match the classical ellipse") {
  const double ve = ej::moon.escape_speed(), rm = ej::moon.radius;
  for (double below : {1e-3, 1e-6, 1e-9, 1e-12}) {
    for (double gamma : {1e-3, 0.3, pi / 4, 1.2, pi / 2 - 1e-3}) {
      CAPTURE(below);
      CAPTURE(gamma);
      const ld x = 1 - ld{below};
      const double v = static_cast<double>(x * ve);
      const auto ref = ellipse(below_escape(v, ve), gamma);  // the double v is what the code sees
      const auto range = ej::surface_range(v, gamma);
      const auto time = ej::surface_flight_time(v, gamma);
      REQUIRE(range);
      REQUIRE(time);
      REQUIRE(std::isfinite(*range));
      REQUIRE(std::isfinite(*time));
      // The code forms 1 - nu to a few ulps; a moves as (1 - nu)^-1 and the period as (1 - nu)^-3/2.
      CHECK(*range == regolith::test::rel(static_cast<double>(ref.range), 1e-12));
      CHECK(*time == regolith::test::rel(static_cast<double>(ref.time), 1e-12));
      CHECK(ej::max_height(v, gamma) == regolith::test::rel(static_cast<double>(ref.apex_height), 1e-12));
      CHECK(*ej::apex_time(v, gamma) == regolith::test::rel(static_cast<double>(ref.time / 2), 1e-12));
      // The escape limit: the range of the parabola, 4 r_m gamma, to O(1 - nu) = 2 `below`.
      CHECK(*range == regolith::test::rel(4 * rm * gamma, 4 * below / std::cos(gamma) + 1e-13));
    }
  }
}

TEST_CASE(
    "launches within 1e-9 above, at and below escape: the ascending time to a height is continuous and Barker's") {
  const double ve = ej::moon.escape_speed();
  for (double gamma : {0.0, 0.4, 1.0, 1.5}) {
    for (double h : {1e3, 1e6, 1e8}) {
      CAPTURE(gamma);
      CAPTURE(h);
      // At v_esc: the parabola (Barker; vertical: radial parabolic motion, t = sqrt(2/(9 GM)) (r^3/2 - r_m^3/2)).
      const ld rm = ej::moon.radius, gm = ej::moon.gm;
      const double barker =
          gamma == 0.0
              ? static_cast<double>(std::sqrt(2 / (9 * gm)) * (std::pow(rm + h, ld{1.5}) - std::pow(rm, ld{1.5})))
              : static_cast<double>(parabola_time_to_height(gamma, h));
      const auto at = ej::flight_time_to_height(ve, gamma, h, ej::Branch::ascending);
      REQUIRE(at);
      CHECK(*at == regolith::test::rel(barker, 1e-11));
      // +-1e-9 in v: the time moves by |d ln t / d ln v| 1e-9. On the radial parabola
      // dt/dE = -int dr / (2 GM / r)^(3/2), so d ln t / d ln v = -(3/5) r / r_m far out (-35 at
      // h = 1e8 m); tolerance twice 1e-9 (1 + 0.6 r / r_m).
      for (double dv : {-1e-9, 1e-9}) {
        const auto t = ej::flight_time_to_height(ve * (1 + dv), gamma, h, ej::Branch::ascending);
        REQUIRE(t);
        REQUIRE(std::isfinite(*t));
        CHECK(*t == regolith::test::rel(barker, 2e-9 * (1 + 0.6 * (ej::moon.radius + h) / ej::moon.radius)));
        CHECK((dv < 0 ? *t > *at : *t < *at));
      }
      // Above escape the orbit does not come back, and every function says so instead of a NaN.
      CHECK_FALSE(ej::surface_range(ve * (1 + 1e-9), gamma));
      CHECK_FALSE(ej::surface_flight_time(ve * (1 + 1e-9), gamma));
      CHECK_FALSE(ej::flight_time_to_height(ve * (1 + 1e-9), gamma, h, ej::Branch::descending));
      CHECK(std::isinf(ej::max_height(ve * (1 + 1e-9), gamma)));
      CHECK(std::isinf(ej::max_height(ve, gamma)));
    }
  }
}

TEST_CASE(
    "grazing launches (elevation -> 0): the flat-ground hop for slow launches, the full orbit above the circular "
    "speed") {
  const double rm = ej::moon.radius, gm = ej::moon.gm, ve = ej::moon.escape_speed();
  const double g = gm / (rm * rm);
  for (double elevation : {1e-2, 1e-5, 1e-8, 1e-12, 1e-15, 0.0}) {
    CAPTURE(elevation);
    const double zenith = pi / 2 - elevation;
    const double se = std::cos(zenith), ce = std::sin(zenith);  // the elevation the code sees
    for (double v : {0.1, 10.0}) {
      CAPTURE(v);
      // Flat ground, curved-Moon corrections O(v^2 / (g r_m)) = 3.6e-5 at 10 m/s (2 nu to first
      // order for a grazing hop, see test_flight_time): tolerance 3 nu + 4 ulp.
      const double nu = ej::escape_ratio(v);
      const auto range = ej::surface_range(v, zenith);
      const auto time = ej::surface_flight_time(v, zenith);
      REQUIRE(range);
      REQUIRE(time);
      CHECK(*range >= 0.0);
      CHECK(*time >= 0.0);
      CHECK(*range == regolith::test::rel(2 * v * v * se * ce / g, 3 * nu + 1e-15));
      CHECK(*time == regolith::test::rel(2 * v * se / g, 3 * nu + 1e-15));
      CHECK(ej::max_height(v, zenith) == regolith::test::rel(v * v * se * se / (2 * g), 3 * nu + 1e-15));
    }
    // Fast and grazing: below the circular speed the launch point is the apoapsis (the range
    // shrinks with the elevation), above it the periapsis (the flight tends to one period).
    for (double x : {0.6, 0.8, 1 - 1e-9}) {
      CAPTURE(x);
      const double v = x * ve;
      const auto range = ej::surface_range(v, zenith);
      const auto time = ej::surface_flight_time(v, zenith);
      REQUIRE(range);
      REQUIRE(time);
      REQUIRE(std::isfinite(*range));
      REQUIRE(std::isfinite(*time));
      const double a = ej::semi_major_axis_surface(v);
      const double period = 2 * pi * std::sqrt(a * a * a / gm);
      CHECK(*time <= period * (1 + 1e-15));
      // A horizontal launch above the circular speed comes back after one full orbit: D = 2 pi r_m
      // (atan2(+0-ish, negative) rounds to pi), as surface_flight_time gives one period.
      CHECK(*range <= 2 * pi * rm);
      if (elevation > 0 && elevation <= 1e-5) {
        const auto ref = ellipse(below_escape(v, ve), zenith);
        if (x < std::sqrt(0.5)) {
          // Apoapsis launch: D = 2 r_m delta with delta ~ 2 nu elevation / (2 nu - 1) -> 0, and
          // T ~ D / v, both linear in the elevation.
          CHECK(*range == regolith::test::rel(static_cast<double>(ref.range), 1e-9));
          CHECK(*time == regolith::test::rel(static_cast<double>(ref.time), 1e-9));
        } else {
          // Periapsis launch: the missing part of the orbit is O(elevation).
          CHECK(*time == regolith::test::rel(period, 20 * elevation + 1e-14));
          CHECK(*range == regolith::test::rel(2 * pi * rm, 20 * elevation + 1e-14));
        }
      }
    }
  }
}

TEST_CASE("vertical launches (zenith -> 0): radial Kepler motion, up to 1e-9 below escape") {
  const double rm = ej::moon.radius, gm = ej::moon.gm, ve = ej::moon.escape_speed();
  const double g = gm / (rm * rm);
  for (double zenith : {0.0, 1e-15, 1e-10, 1e-6}) {
    CAPTURE(zenith);
    for (double x : {1e-5, 0.01, 0.5, 0.97, 1 - 1e-6, 1 - 1e-9}) {
      CAPTURE(x);
      const double v = x * ve;
      const ld d = below_escape(v, ve);
      const double t_radial = static_cast<double>(2 * radial_time_to_apex(d, rm));
      const double h_radial = static_cast<double>(rm / (d * (2 - d)) - rm);
      const auto time = ej::surface_flight_time(v, zenith);
      const auto range = ej::surface_range(v, zenith);
      REQUIRE(time);
      REQUIRE(range);
      REQUIRE(std::isfinite(*time));
      REQUIRE(std::isfinite(*range));
      // A tilt gamma changes the time at O(gamma^2) (the time is even in gamma) times (1 - nu)^-1
      // at most (the near-radial ellipse's e departs from 1 by 2 nu (1 - nu) gamma^2).
      // The reference loses 1e-19 / nu relative (h = r_max - r_m, acos near 1): below x = 0.01 the
      // flat-ground hop checks the slow launch instead.
      if (x >= 0.01) {
        CHECK(*time == regolith::test::rel(t_radial, 1e-12 + zenith * zenith / ((1 - x) * (1 + x))));
        CHECK(ej::max_height(v, zenith) == regolith::test::rel(h_radial, 1e-12 + zenith * zenith));
      }
      // Ground distance 2 r_m atan2(2 nu sin cos, 1 - 2 nu sin^2) ~ 4 nu r_m gamma / (1 - 2 nu gamma^2).
      if (zenith == 0.0)
        CHECK(*range == 0.0);
      else
        CHECK(*range == regolith::test::rel(4 * x * x * rm * zenith, 1e-9));
      if (x == 1e-5) {
        CHECK(*time == regolith::test::rel(2 * v / g, 3 * ej::escape_ratio(v) + 1e-15));
        CHECK(ej::max_height(v, zenith) == regolith::test::rel(v * v / (2 * g), 3 * ej::escape_ratio(v) + 1e-15));
      }
    }
  }
}

TEST_CASE("launch_from near escape, vertical and grazing: finite, and energy conserved to round-off") {
  const double rm = ej::moon.radius, gm = ej::moon.gm;
  const ej::LandingSite site{{0.2, 1.0}, 0.5};
  // The state sits 100 m above the local frame's origin and (3, -2) m off it: its height above
  // the sphere and its distance from the centre follow from that point.
  const ld zl = 100.0, rl = std::sqrt(ld{13} + (ld{rm} + zl) * (ld{rm} + zl));
  const double r = static_cast<double>(rl), h = static_cast<double>(rl - rm);
  const double ve_local = std::sqrt(2 * gm / r);
  for (double x : {1 - 1e-9, 1.0, 1 + 1e-9}) {
    for (double elevation : {pi / 2, pi / 4, 1e-2, 1e-6}) {
      CAPTURE(x - 1);
      CAPTURE(elevation);
      const double v = x * ve_local;
      const ej::FlightState state{Vec3(3.0, -2.0, 100.0), v * Vec3(std::cos(elevation), 0.0, std::sin(elevation)), 7.0,
                                  1e-4};
      const auto l = ej::launch_from(state, site);
      // Near-horizontal at ~v_esc, the periapsis r cos^2(elevation) 2 x^2 / (1 + e) ~ r (1 -
      // elevation^2) lies above the surface when r elevation^2 < h: no surface launch leads here.
      if (r * elevation * elevation < h) {
        CHECK_FALSE(l);
        continue;
      }
      REQUIRE(l);
      REQUIRE(std::isfinite(l->speed));
      REQUIRE(std::isfinite(l->time));
      REQUIRE(std::isfinite(l->zenith));
      CHECK(l->branch == ej::Branch::ascending);
      // v_p^2 = v^2 + 2 GM h / (r_m r): at the local escape speed, exactly the surface escape speed.
      const double vp = std::sqrt(v * v + 2 * gm * h / (rm * r));
      CHECK(l->speed == regolith::test::rel(vp, 1e-14));
      CHECK(l->time < 7.0);
      CHECK(l->distance >= 0.0);
    }
  }
}
