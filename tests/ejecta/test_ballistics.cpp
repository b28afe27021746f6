// Ballistics (ejecta model section 4.3) against an independent numerical integration of the
// Kepler problem with Boost.Odeint, plus inverse-pair and limit checks.
//
// The reference integration: planar two-body motion in units r_m = 1, GM = 1, written for the
// displacement xi from the launch point (so short hops keep their relative precision), with a
// Sundman time transform dt/ds = r^{3/2} (so near-escape orbits cost a few hundred steps),
// dopri5 with dense output at 1e-14 tolerances, and the crossing of the target radius located
// by a TOMS 748 root-find on the dense output.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <array>
#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <numbers>
#include <regolith/core/random.hpp>
#include <regolith/ejecta/ballistics.hpp>
#include <string>

namespace ej = regolith::ejecta;
namespace ode = boost::numeric::odeint;
using State = std::array<double, 4>;  // xi_x, xi_y, v_x, v_y (r_m = 1, GM = 1)

namespace {
constexpr double pi = std::numbers::pi;

struct OdeCrossing {
  bool found = false;
  double psi = 0, speed = 0, zenith = 0;
};

// r - 1 without cancellation for the displacement xi from (1, 0).
double radius_minus_one(const State& x) {
  const double r2m1 = 2.0 * x[0] + x[0] * x[0] + x[1] * x[1];
  return r2m1 / (std::sqrt((1.0 + x[0]) * (1.0 + x[0]) + x[1] * x[1]) + 1.0);
}

// Integrate from launch (speed v_nd in units sqrt(GM/r_m), zenith gamma) to the first crossing
// of r = 1 + h_nd on the requested branch; gives up at apex for an unreachable target.
OdeCrossing integrate_to_height(double v_nd, double gamma, double h_nd, ej::Branch branch) {
  auto rhs = [](const State& x, State& dxds, double) {
    const double X = 1.0 + x[0], Y = x[1];
    const double r = std::sqrt(X * X + Y * Y);
    const double r32 = r * std::sqrt(r);  // dt/ds
    const double inv_r3 = 1.0 / (r * r * r);
    dxds[0] = x[2] * r32;
    dxds[1] = x[3] * r32;
    dxds[2] = -X * inv_r3 * r32;
    dxds[3] = -Y * inv_r3 * r32;
  };
  State x{0.0, 0.0, v_nd * std::cos(gamma), v_nd * std::sin(gamma)};
  auto stepper = ode::make_dense_output(1e-24, 1e-14, ode::runge_kutta_dopri5<State>());
  // Initial step: a small fraction of the time scale of the hop.
  // (flight time of a flat-Moon hop is 2 v cos(gamma) / g, with g = 1 in these units).
  const double t_hop = 2.0 * v_nd * std::cos(gamma) + 2.0 * std::sqrt(2.0 * h_nd);
  const double ds0 = std::min(1e-3, 1e-2 * std::max(t_hop, 1e-14));
  stepper.initialize(x, 0.0, ds0);
  auto g = [&](const State& s) { return radius_minus_one(s) - h_nd; };
  auto radial = [](const State& s) { return (1.0 + s[0]) * s[2] + s[1] * s[3]; };
  const bool want_up = branch == ej::Branch::ascending;
  State tmp;
  auto g_at = [&](double s) {
    stepper.calc_state(s, tmp);
    return g(tmp);
  };
  auto locate = [&](double a, double b, double ga, double gb) {
    boost::uintmax_t it = 200;
    auto [lo, hi] =
        boost::math::tools::toms748_solve(g_at, a, b, ga, gb, boost::math::tools::eps_tolerance<double>(52), it);
    stepper.calc_state(0.5 * (lo + hi), tmp);
    OdeCrossing out;
    out.found = true;
    double psi = std::atan2(tmp[1], 1.0 + tmp[0]);
    if (psi < 0.0) psi += 2.0 * pi;
    out.psi = psi;
    out.speed = std::hypot(tmp[2], tmp[3]);
    const double X = 1.0 + tmp[0], Y = tmp[1];
    const double r = std::hypot(X, Y);
    const double vr = (X * tmp[2] + Y * tmp[3]) / r;
    const double vt = std::abs(X * tmp[3] - Y * tmp[2]) / r;
    out.zenith = std::atan2(vt, -vr);  // reversed velocity
    return out;
  };
  State prev = x;
  for (int step = 0; step < 200000; ++step) {
    stepper.do_step(rhs);
    const State cur = stepper.current_state();
    const double s0 = stepper.previous_time(), s1 = stepper.current_time();
    const double g0 = g(prev), g1 = g(cur);
    // Split the step at the apex, if it contains one, so each piece is monotonic in r.
    double s_ap = s1, g_ap = g1;
    const bool has_apex = radial(prev) > 0.0 && radial(cur) <= 0.0;
    if (has_apex) {
      auto fr = [&](double s) {
        stepper.calc_state(s, tmp);
        return radial(tmp);
      };
      boost::uintmax_t it = 200;
      auto [lo, hi] = boost::math::tools::toms748_solve(fr, s0, s1, radial(prev), radial(cur),
                                                        boost::math::tools::eps_tolerance<double>(52), it);
      s_ap = 0.5 * (lo + hi);
      g_ap = g_at(s_ap);
    }
    if (want_up) {
      if (g0 < 0.0 && g_ap >= 0.0) return locate(s0, s_ap, g0, g_ap);
      if (has_apex) return {};  // past the apex without reaching the target: unreachable
    } else {
      if (has_apex) {
        if (g_ap > 0.0 && g1 <= 0.0) return locate(s_ap, s1, g_ap, g1);
      } else if (radial(cur) < 0.0 && g0 > 0.0 && g1 <= 0.0) {
        return locate(s0, s1, g0, g1);
      }
      if (radial(cur) < 0.0 && g1 < 0.0) return {};  // falling below the target: it was out of reach
    }
    prev = cur;
  }
  return {};
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }
}  // namespace

TEST_CASE("ballistic closed forms match an integrated Kepler orbit for 10,000 random launches") {
  const double ve = ej::moon.escape_speed();
  const double vnd_per_ms = 1.0 / std::sqrt(ej::moon.gm / ej::moon.radius);  // sqrt(GM/r_m) units
  regolith::Rng rng(20260613, 6);
  int compared = 0, unreachable_agreed = 0, near_escape = 0, grazing = 0, vertical = 0, short_hops = 0;
  double worst_d = 0, worst_v = 0, worst_g = 0;
  for (int i = 0; i < 10000; ++i) {
    // Speed: mostly sub-escape, some within 1e-9 of escape, some hyperbolic.
    double ratio;  // v / v_esc
    const int kind = static_cast<int>(rng.below(10));
    if (kind == 0) {
      ratio = 1.0 - 1e-9 * rng.uniform_pos();
      ++near_escape;
    } else if (kind == 1) {
      ratio = 1.0 + 0.5 * rng.uniform_pos();
    } else if (kind == 2) {
      ratio = 1e-3 * rng.uniform_pos();  // very short hops (metres)
      ++short_hops;
    } else {
      ratio = rng.uniform_pos() * 0.999;
    }
    // Zenith: some grazing, some near-vertical.
    double gamma;
    const int gk = static_cast<int>(rng.below(10));
    if (gk == 0) {
      gamma = pi / 2 - 1e-6 * rng.uniform_pos();
      ++grazing;
    } else if (gk == 1) {
      gamma = 1e-5 * rng.uniform_pos();
      ++vertical;
    } else {
      gamma = rng.uniform(0.01, pi / 2 - 0.01);
    }
    // A grazing orbit with nu > 1/2 circles the Moon and lands at the grazing angle again: its
    // landing point moves by (integration error) / cos(gamma) ~ 1e-14 / 1e-6, below what any
    // integrator resolves. Grazing launches are therefore tested on sub-circular hops.
    if (gk == 0) ratio = std::min(ratio, 0.7 * rng.uniform_pos());
    const double v = ratio * ve;
    // Target height: zero, or a fraction of the reachable height (beyond it for some cases).
    double h = 0.0;
    const double hmax_cf = ej::max_height(v, gamma);
    const double hmax = std::isfinite(hmax_cf) ? hmax_cf : 1e7;
    const int hk = static_cast<int>(rng.below(4));
    // (Capped at ~60 r_m: beyond that the integrator's own angular momentum, X v_y - Y v_x with
    // X, Y ~ r, loses digits as 1e-16 r / r_m and the reference, not the closed form, is wrong.)
    if (hk == 1) h = std::min(hmax * rng.uniform(0.0, 0.999), 1e8);
    if (hk == 2) h = hmax * rng.uniform(1.001, 2.0);                  // out of reach for bound orbits
    if (hk == 3) h = std::min(hmax * 0.5, 10.0 * rng.uniform_pos());  // an asset's height
    const double v_nd = v * vnd_per_ms;
    const double h_nd = h / ej::moon.radius;

    for (auto branch : {ej::Branch::ascending, ej::Branch::descending}) {
      if (branch == ej::Branch::ascending && h == 0.0) continue;  // the launch point itself
      const auto cf = ej::crossing(v, gamma, h, branch);
      if (branch == ej::Branch::descending && ratio >= 1.0) {
        CHECK_FALSE(cf);  // an unbound orbit never comes down (its energy v^2/2 - GM/r > 0)
        continue;
      }
      const auto num = integrate_to_height(v_nd, gamma, h_nd, branch);
      if (!cf) {
        // The closed form says no such crossing: the orbit must not produce one.
        CHECK_FALSE(num.found);
        if (!num.found) ++unreachable_agreed;
        continue;
      }
      if (!num.found) {
        MESSAGE("no ODE crossing: v/ve=" << ratio << " gamma=" << gamma << " h=" << h << " branch="
                                         << (branch == ej::Branch::ascending ? std::string("up") : std::string("down"))
                                         << " D=" << cf->distance);
      }
      REQUIRE(num.found);
      const double d_cf = cf->distance / ej::moon.radius;
      // The crossing point is ill-conditioned near the apex (dD/dh -> infinity): scale the
      // tolerance by the conditioning 1/|c F| there; elsewhere 1e-8 relative.
      const double cf_g = std::abs(*ej::cos_zenith_times_f(v, gamma, h, branch));
      const double kappa = std::max(1.0, 1e-3 / std::max(cf_g, 1e-12));
      CHECK(rel(d_cf, num.psi) < 1e-8 * kappa);
      // Near the apex of a near-vertical launch v_s << v_p and v_s^2 = v_p^2 - 2 g h cancels: the
      // integrator's energy error (~1e-14 v_p^2) then moves v_s by 1e-14 (v_p / v_s)^2.
      const double kappa_v = std::max(1.0, 1e-6 * (v / cf->speed) * (v / cf->speed));
      if (rel(cf->speed * vnd_per_ms, num.speed) >= 1e-8 * kappa_v)
        MESSAGE("speed: v/ve=" << ratio << " gamma=" << gamma << " h=" << h << " vs=" << cf->speed);
      CHECK(rel(cf->speed * vnd_per_ms, num.speed) < 1e-8 * kappa_v);
      if (!(std::abs(cf->zenith - num.zenith) < 1e-8 * std::max(1.0, cf->zenith) * kappa))
        MESSAGE("zenith: v/ve=" << ratio << " gamma=" << gamma << " h=" << h << " D=" << cf->distance
                                << " cF=" << cf_g);
      CHECK(std::abs(cf->zenith - num.zenith) < 1e-8 * std::max(1.0, cf->zenith) * kappa);
      worst_d = std::max(worst_d, rel(d_cf, num.psi) / kappa);
      worst_v = std::max(worst_v, rel(cf->speed * vnd_per_ms, num.speed) / kappa_v);
      worst_g = std::max(worst_g, std::abs(cf->zenith - num.zenith) / kappa);
      ++compared;
    }
  }
  MESSAGE("compared " << compared << " crossings; worst rel. range " << worst_d << ", speed " << worst_v << ", zenith "
                      << worst_g << " rad; unreachable agreed " << unreachable_agreed << "; near-escape " << near_escape
                      << ", grazing " << grazing << ", vertical " << vertical << ", short hops " << short_hops);
  CHECK(compared > 10000);
}

TEST_CASE("surface range 4.40 equals the general form at zero height and the height formula vanishes there") {
  const double ve = ej::moon.escape_speed();
  regolith::Rng rng(7, 1);
  for (int i = 0; i < 2000; ++i) {
    const double v = rng.uniform(1.0, 0.999 * ve);
    const double g = rng.uniform(0.001, pi / 2 - 0.001);
    const double d0 = *ej::surface_range(v, g);
    const double d1 = *ej::distance_to_height(v, g, 0.0, ej::Branch::descending);
    CHECK(rel(d1, d0) < 1e-13);
    // 4.62 at h = 0 is 4.41; 4.68 at h = 0 is 4.44; 4.72 at h = 0 is 4.47; 4.74 is 4.48.
    if (d0 > 1.0 && d0 < 2 * pi * ej::moon.radius) {
      const double vs = *ej::surface_speed_for_range(d0, g);
      const double vg = *ej::speed_for_point(d0, g, 0.0);
      CHECK(rel(vg, vs) < 1e-13);
      CHECK(rel(ej::min_speed_for_point(d0, 0.0), ej::surface_min_speed(d0)) < 1e-13);
      if (d0 < pi * ej::moon.radius)
        CHECK(std::abs(ej::optimal_zenith_for_point(d0, 0.0) - ej::surface_optimal_zenith(d0)) < 1e-12);
      const auto zs = ej::surface_zenith_for_range(d0, v);
      const auto zg = ej::zenith_for_point(d0, v, 0.0);
      REQUIRE(zs.steep);
      REQUIRE(zg.steep);
      CHECK(std::abs(*zs.steep - *zg.steep) < 1e-13);
      const double h = *ej::height_at_distance(d0, v, g);
      CHECK(std::abs(h) < 1e-9 * d0);  // lands exactly at D
    }
  }
}

TEST_CASE("inverse pairs are consistent: speed for a range, then the range for that speed") {
  const double ve = ej::moon.escape_speed();
  regolith::Rng rng(8, 1);
  double worst = 0;
  for (int i = 0; i < 5000; ++i) {
    const double D = std::exp(rng.uniform(std::log(1.0), std::log(5e6)));  // 1 m to 5000 km
    const double g = rng.uniform(0.01, pi / 2 - 0.01);
    const auto v = ej::surface_speed_for_range(D, g);
    if (!v) continue;
    const double back = *ej::surface_range(*v, g);
    CHECK(rel(back, D) < 1e-12);
    // Launch zenith for (D, v): one of the two roots is g; they bracket the optimum.
    const auto z = ej::surface_zenith_for_range(D, *v);
    REQUIRE(z.steep);
    const double gopt = ej::surface_optimal_zenith(D);
    // Conditioning: near the optimum the two roots merge (d gamma / d nu infinite): tolerance
    // scales with 1 / |gamma - gamma_opt|.
    const double kappa = std::max(1.0, 1e-6 / std::max(std::abs(g - gopt), 1e-12));
    const double err = z.flat ? std::min(std::abs(*z.steep - g), std::abs(*z.flat - g)) : std::abs(*z.steep - g);
    CHECK(err < 1e-9 * kappa);
    worst = std::max(worst, err / kappa);
    if (z.flat) {
      CHECK(*z.steep <= gopt + 1e-12);
      CHECK(*z.flat >= gopt - 1e-12);
    }
    // The minimum speed is below every speed that reaches D, attained at gamma_opt.
    CHECK(ej::surface_min_speed(D) <= *v * (1 + 1e-12));
    if (D < pi * ej::moon.radius) {
      const double vmin = *ej::surface_speed_for_range(D, gopt);
      CHECK(rel(vmin, ej::surface_min_speed(D)) < 1e-12);
    }
    (void)ve;
  }
  MESSAGE("worst zenith round-trip error " << worst << " rad");
}

TEST_CASE("general inverse forms: speed and zenith through a point above the surface round-trip") {
  regolith::Rng rng(9, 1);
  int n = 0;
  for (int i = 0; i < 5000; ++i) {
    const double D = std::exp(rng.uniform(std::log(2.0), std::log(2e6)));
    const double h = std::exp(rng.uniform(std::log(0.1), std::log(1e5)));
    const double g = rng.uniform(0.01, pi / 2 - 0.01);
    const auto v = ej::speed_for_point(D, g, h);
    if (!v) continue;
    const auto hh = ej::height_at_distance(D, *v, g);
    REQUIRE(hh);
    // Condition number of h(D) -> v: up to ~1e6 for short low hops (docs/physics-notes.md D).
    CHECK(std::abs(*hh - h) < 1e-9 * (h + D));
    const auto z = ej::zenith_for_point(D, *v, h);
    REQUIRE(z.steep);
    const double err = z.flat ? std::min(std::abs(*z.steep - g), std::abs(*z.flat - g)) : std::abs(*z.steep - g);
    const double gopt = ej::optimal_zenith_for_point(D, h);
    const double kappa = std::max(1.0, 1e-6 / std::max(std::abs(g - gopt), 1e-12));
    CHECK(err < 1e-8 * kappa);
    CHECK(*v >= ej::min_speed_for_point(D, h) * (1 - 1e-12));
    // 4.69 is the infimum over bound orbits; an escaping particle can pass the point lower.
    if (*v < ej::moon.escape_speed()) CHECK(g >= ej::min_zenith_for_point(D, h) - 1e-12);
    ++n;
  }
  CHECK(n > 3000);
}

TEST_CASE("printed 4.72-4.74 agree with the stable minimum-speed forms") {
  // 4.72-4.73 and 4.74 evaluated literally (moderate ranges, where they are well-conditioned).
  const double rm = ej::moon.radius, ve = ej::moon.escape_speed();
  for (double D : {5e3, 5e4, 3e5, 1e6}) {
    for (double h : {10.0, 1e3, 2e4}) {
      const double delta = D / (2 * rm);
      const double k = 1 - rm / (rm + h);
      const double G =
          k + 2 * std::sin(delta) * (std::sqrt(1 - k * (1 - k / (4 * std::sin(delta) * std::sin(delta)))) - 1);
      const double nu = std::tan(delta) * std::tan(pi / 4 - delta / 2) + G / (2 * std::cos(delta) * std::cos(delta));
      CHECK(rel(ej::min_speed_for_point(D, h), ve * std::sqrt(nu)) < 1e-9);
      const double cot_opt = std::tan(pi / 4 - delta / 2) + G / std::sin(2 * delta);
      CHECK(std::abs(ej::optimal_zenith_for_point(D, h) - std::atan2(1.0, cot_opt)) < 1e-9);
    }
  }
}

TEST_CASE("apex relations: 4.57, 4.58, 4.59 and 4.60 describe the same apex") {
  const double ve = ej::moon.escape_speed();
  for (double ratio : {0.05, 0.3, 0.7, 0.95}) {
    for (double g : {0.2, 0.7, 1.2}) {
      const double v = ratio * ve;
      const double h = ej::max_height(v, g);
      CHECK(rel(h + ej::moon.radius, ej::max_radius(v, g)) < 1e-13);
      CHECK(rel(ej::min_speed_to_height(g, h), v) < 1e-10);
      const auto gap = ej::apex_zenith_for_speed(v, h);
      REQUIRE(gap);
      CHECK(std::abs(*gap - g) < 1e-6);  // acos near an extremum: ~sqrt(eps) conditioning
      const double dap = ej::apex_distance(v, g);
      CHECK(std::abs(ej::apex_zenith_for_distance(dap, h) - g) < 1e-10);
      // F = 0 at the apex (4.56).
      CHECK(std::abs(ej::f_factor_at(dap, g, h)) < 1e-8);
    }
  }
}

TEST_CASE("escape and bad inputs are reported, not returned as NaN") {
  const double ve = ej::moon.escape_speed();
  CHECK_FALSE(ej::surface_range(ve, 0.5));
  CHECK_FALSE(ej::surface_range(1.2 * ve, 0.5));
  CHECK_FALSE(ej::distance_to_height(1.2 * ve, 0.5, 100.0, ej::Branch::descending));
  CHECK(ej::distance_to_height(1.2 * ve, 0.5, 100.0, ej::Branch::ascending));
  CHECK(std::isinf(ej::max_radius(ve, 0.3)));
  CHECK_FALSE(ej::surface_speed_for_range(10.0, 0.0));  // straight up never lands 10 m away
  CHECK_THROWS_AS((void)ej::surface_range(-1.0, 0.5), regolith::invalid_argument);
  CHECK_THROWS_AS((void)ej::surface_range(100.0, 2.0), regolith::invalid_argument);
  CHECK_THROWS_AS((void)ej::surface_speed_for_range(0.0, 0.5), regolith::invalid_argument);
  CHECK_THROWS_AS((void)ej::speed_for_point(100.0, 0.5, -1.0), regolith::invalid_argument);
  CHECK(ej::escape_speed() == regolith::test::rel(2375.94, 2e-6));  // printed 2.376 km/s
}

TEST_CASE("orbit elements 4.26-4.34 put the launch point on the conic with the launch zenith") {
  const double ve = ej::moon.escape_speed();
  regolith::Rng rng(10, 1);
  for (int i = 0; i < 2000; ++i) {
    const double v = rng.uniform(0.01, 0.999) * ve, g = rng.uniform(0.01, pi / 2 - 0.01);
    const double a = ej::semi_major_axis_surface(v), e = ej::eccentricity_surface(v, g);
    const double nu = ej::escape_ratio(v);
    // 4.38-4.39: the launch true anomaly.
    const double beta_p = std::atan2(2 * nu * std::sin(g) * std::cos(g), 2 * nu * std::sin(g) * std::sin(g) - 1);
    const double p = a * (1 - e * e);
    CHECK(ej::orbit_radius(p, e, beta_p) == regolith::test::rel(ej::moon.radius, 1e-10));
    CHECK(ej::orbit_zenith(e, beta_p) == regolith::test::rel(g, 1e-9));
    CHECK(a * (1 + e) == regolith::test::rel(ej::max_radius(v, g), 1e-10));
    // Vis-viva at the apoapsis: v_a r_a = v r_m sin(gamma) (angular momentum).
    const double ra = a * (1 + e);
    const double va = std::sqrt(ej::moon.gm * (2 / ra - 1 / a));
    CHECK(va * ra == regolith::test::rel(v * ej::moon.radius * std::sin(g), 1e-8));
  }
  CHECK(std::isinf(ej::semi_major_axis_surface(ve)));
  CHECK(ej::semi_major_axis_surface(1.5 * ve) < 0.0);
  CHECK(ej::eccentricity_surface(std::sqrt(0.5) * ve, pi / 2) == doctest::Approx(0.0).epsilon(1e-12));  // circular
}
