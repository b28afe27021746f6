// Ballistic (Kepler) flight of ejecta over a spherical Moon: DeStefano 2022
// section 4.3, eqs. 4.26-4.34 (orbit elements), 4.40-4.50 (crater and asset on the surface)
// and 4.52-4.77 (asset at a height above the surface), with the corrections of
// docs/physics-notes.md section D; and the time of flight, which the reference does not give, from
// Kepler's equation in universal variables (Curtis, Orbital Mechanics for Engineering Students,
// sect. 3.7; Battin 1999, ch. 4), see "Time of flight" below.
//
// Conventions. nu = v^2 / v_esc^2 with v_esc the surface escape speed; R = r_s / r_m;
// psi = D / r_m the central angle of the ground distance D, delta = psi / 2. gamma_p is the
// launch zenith angle (0 = straight up). The final zenith gamma_s is that of the *reversed*
// velocity at the target ("where it comes from"), so a particle still rising when it reaches
// the target has gamma_s > pi/2 (branch ascending, F > 0).
//
// Numerics. Every form below is written without the cancellations of the printed ones:
//   * 1 - nu is formed as (v_esc - v)(v_esc + v) / v_esc^2 (near-escape launches);
//   * 4.41: nu = sin(delta) / (2 sin(gamma) cos(gamma - delta));
//   * 4.62: 1/nu = sin(gamma) [2 sin(delta) cos(gamma - delta) - sin(gamma) h/r_s] / sin^2(delta)
//     (the bracket K = 1 - (h/r_s)/(2 sin^2 delta) of docs/physics-notes.md D);
//   * 4.77: r_s/r_m = nu s^2 / (sin^2 delta - nu s sin(2 delta - gamma)), and the height
//     h = r_s - r_m from its exact difference form;
//   * 4.66/4.67: the ground distance to a target radius is the root of the quadratic
//     A t^2 - 2 B t + C = 0 in t = tan(delta) (A = 1 - nu s^2 (1 + 1/R), B = nu s c,
//     C = nu s^2 h/r_s), which is eq. 4.66 cleared of F; the ascending root is
//     delta = atan2(C, q), the descending one atan2(q, A), q = B + sqrt(B^2 - A C). This fixes
//     the quadrant of 4.66 (delta in [0, pi), ranges beyond pi r_m included);
//   * 4.44/4.68: the two zenith roots from Vieta's product, so neither loses digits.
// Functions that can fail (no orbit reaches the target, the orbit escapes) return
// std::optional: an empty result means "no such trajectory", never a NaN.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::ejecta {

/// A spherical, non-rotating gravitating body (default: the Moon of the reference).
struct Body {
  double radius = lunar::radius;  ///< r_m [m]
  double gm = lunar::gm;          ///< G M [m^3/s^2]
  [[nodiscard]] double escape_speed() const noexcept { return std::sqrt(2.0 * gm / radius); }
  /// Throws invalid_argument unless radius and gm are finite and > 0 (a body of radius 0
  /// has an infinite escape speed and NaN central angles).
  void validate() const {
    require_positive("Body::radius [m]", radius);
    require_positive("Body::gm [m^3/s^2]", gm);
  }
};
inline constexpr Body moon{};

/// Which crossing of a target radius: on the way up (F > 0) or on the way down (F < 0).
enum class Branch { ascending, descending };

// ---------------------------------------------------------------------------------------
// Speed ratios
// ---------------------------------------------------------------------------------------

/// nu = v^2 / v_esc^2 at the surface.
[[nodiscard]] inline double escape_ratio(double v, const Body& b = moon) noexcept {
  const double ve = b.escape_speed();
  return (v / ve) * (v / ve);
}
/// 1 - nu, formed without cancellation near escape: (v_esc - v)(v_esc + v) / v_esc^2.
[[nodiscard]] inline double one_minus_escape_ratio(double v, const Body& b = moon) noexcept {
  const double ve = b.escape_speed();
  return (ve - v) * (ve + v) / (ve * ve);
}

// ---------------------------------------------------------------------------------------
// Orbit elements (4.26-4.34)
// ---------------------------------------------------------------------------------------

/// Semi-major axis a = 1 / (2/r - v^2/GM) [m] (4.26, 4.29). +inf for a parabolic orbit,
/// negative for a hyperbolic one (the usual convention).
[[nodiscard]] inline double semi_major_axis(double r, double v, const Body& b = moon) {
  b.validate();
  require_positive("r", r);
  require_non_negative("v", v);
  const double ve_r = std::sqrt(2.0 * b.gm / r);  // local escape speed
  const double one_minus = (ve_r - v) * (ve_r + v) / (ve_r * ve_r);
  if (one_minus == 0.0) return std::numeric_limits<double>::infinity();
  return 0.5 * r / one_minus;
}
/// Eccentricity (4.27, 4.30) as the sum of squares (r v^2/GM - 1)^2 sin^2(gamma) + cos^2(gamma).
[[nodiscard]] inline double eccentricity(double r, double v, double zenith, const Body& b = moon) {
  b.validate();
  require_positive("r", r);
  require_non_negative("v", v);
  require_in_range("zenith", zenith, 0.0, std::numbers::pi, "[0, pi]");
  const double k = r * v * v / b.gm - 1.0;
  const double s = std::sin(zenith), c = std::cos(zenith);
  return std::sqrt(k * k * s * s + c * c);
}
/// 4.31: a at the surface [m].
[[nodiscard]] inline double semi_major_axis_surface(double v, const Body& b = moon) {
  return semi_major_axis(b.radius, v, b);
}
/// 4.32: e at the surface.
[[nodiscard]] inline double eccentricity_surface(double v, double zenith, const Body& b = moon) {
  return eccentricity(b.radius, v, zenith, b);
}
/// 4.33: orbit radius at true anomaly beta [m] (a(1 - e^2) is the semi-latus rectum p).
[[nodiscard]] inline double orbit_radius(double semi_latus_rectum, double e, double true_anomaly) noexcept {
  return semi_latus_rectum / (1.0 + e * std::cos(true_anomaly));
}
/// 4.34: local zenith angle of the velocity at true anomaly beta, in [0, pi].
[[nodiscard]] inline double orbit_zenith(double e, double true_anomaly) noexcept {
  return std::atan2(1.0 + e * std::cos(true_anomaly), e * std::sin(true_anomaly));
}
/// Surface escape speed (4.28) [m/s].
[[nodiscard]] inline double escape_speed(const Body& b = moon) noexcept { return b.escape_speed(); }

namespace detail {
inline void check_launch(double v, double zenith) {
  require_non_negative("launch speed v", v);
  require_in_range("launch zenith", zenith, 0.0, std::numbers::pi / 2, "[0, pi/2]");
}
inline void check_distance(double distance, const Body& b) {
  b.validate();
  require_positive("ground distance D", distance);
  if (!(distance < 2.0 * std::numbers::pi * b.radius))
    regolith::detail::throw_invalid("ground distance D", distance, "(0, 2 pi r_m)");
}
inline void check_height(double height) { require_non_negative("target height h", height); }
}  // namespace detail

// ---------------------------------------------------------------------------------------
// Crater on the surface to a target on the surface (4.40-4.50)
// ---------------------------------------------------------------------------------------

/// 4.40: ground distance D [m] travelled before landing, D/(2 r_m) in [0, pi] from atan2 (pi only
/// where it rounds there: a horizontal launch above the circular speed, back after one orbit).
/// Empty when the orbit does not return (v >= v_esc).
[[nodiscard]] inline std::optional<double> surface_range(double v, double zenith, const Body& b = moon) {
  b.validate();
  detail::check_launch(v, zenith);
  if (one_minus_escape_ratio(v, b) <= 0.0) return std::nullopt;
  const double nu = escape_ratio(v, b);
  const double s = std::sin(zenith), c = std::cos(zenith);
  const double delta = std::atan2(2.0 * nu * s * c, 1.0 - 2.0 * nu * s * s);
  return 2.0 * b.radius * delta;
}

/// 4.41: launch speed [m/s] that lands at ground distance D for launch zenith gamma, written as
/// nu = sin(delta) / (2 sin(gamma) cos(gamma - delta)). Empty when no bound orbit does it.
[[nodiscard]] inline std::optional<double> surface_speed_for_range(double distance, double zenith,
                                                                   const Body& b = moon) {
  detail::check_distance(distance, b);
  require_in_range("launch zenith", zenith, 0.0, std::numbers::pi / 2, "[0, pi/2]");
  const double delta = 0.5 * distance / b.radius;
  const double den = 2.0 * std::sin(zenith) * std::cos(zenith - delta);
  if (!(den > 0.0)) return std::nullopt;
  const double nu = std::sin(delta) / den;
  if (!(nu < 1.0)) return std::nullopt;
  return b.escape_speed() * std::sqrt(nu);
}

/// The two launch zenith angles of 4.44: `steep` (+ root, gamma <= gamma_opt) and `flat`
/// (- root, gamma >= gamma_opt). A root below the horizon (gamma > pi/2) is empty.
struct ZenithPair {
  std::optional<double> steep;
  std::optional<double> flat;
};

namespace detail {
// Roots of t^2 - 2 nu cot(delta) t + P/sin^2(delta) = 0 in t = cot(gamma), with
// P = sin^2(delta) (1 - 2 nu K); both from Vieta so that neither loses digits.
inline ZenithPair zenith_roots(double nu, double delta, double p_term) {
  const double sd = std::sin(delta), cd = std::cos(delta);
  const double disc = nu * nu * cd * cd - p_term;
  ZenithPair out;
  if (disc < 0.0) return out;
  const double root = std::sqrt(disc);
  const double q = nu * cd + std::copysign(root, cd);  // |q| = |nu cd| + root
  // t1 = q / sd, t2 = p_term / (sd q): cot(gamma) for both.
  auto to_zenith = [](double num, double den) -> std::optional<double> {
    // cot(gamma) = num / den with den > 0 assumed handled by caller: gamma = atan2(den, num).
    const double g = std::atan2(den, num);
    if (g < 0.0 || g > std::numbers::pi / 2) return std::nullopt;
    return g;
  };
  if (q == 0.0) {  // delta = pi/2 and disc = 0: the double root cot(gamma) = 0
    out.steep = std::numbers::pi / 2;
    return out;
  }
  // gamma from cot = q/sd: atan2(sd, q) if q>0 else gamma > pi/2 (rejected).
  const std::optional<double> g1 = q > 0.0 ? to_zenith(q, sd) : std::nullopt;
  // cot = p_term / (sd q): write as atan2(sd q, p_term) with sign of (sd q) made positive.
  std::optional<double> g2;
  if (q > 0.0)
    g2 = to_zenith(p_term, sd * q);
  else
    g2 = to_zenith(-p_term, -sd * q);
  // Order: steep = smaller zenith.
  if (g1 && g2) {
    out.steep = std::min(*g1, *g2);
    out.flat = std::max(*g1, *g2);
  } else if (g1) {
    out.steep = g1;
  } else if (g2) {
    out.steep = g2;
  }
  return out;
}
}  // namespace detail

/// 4.44: launch zenith angles that land at ground distance D [m] with speed v [m/s].
/// For D > pi r_m the (-) root lies below the horizon and is rejected (docs/physics-notes.md D).
[[nodiscard]] inline ZenithPair surface_zenith_for_range(double distance, double v, const Body& b = moon) {
  detail::check_distance(distance, b);
  require_non_negative("launch speed v", v);
  if (one_minus_escape_ratio(v, b) <= 0.0 || v == 0.0) return {};
  const double nu = escape_ratio(v, b);
  const double delta = 0.5 * distance / b.radius;
  const double sd = std::sin(delta);
  return detail::zenith_roots(nu, delta, sd * sd * (1.0 - 2.0 * nu));
}

/// 4.45: infimum of the launch zenith that reaches D (approached as v -> v_esc, never attained).
[[nodiscard]] inline double surface_min_zenith(double distance, const Body& b = moon) {
  detail::check_distance(distance, b);
  return 0.25 * distance / b.radius;
}

/// 4.46: largest ground distance [m] reachable with speed v (direct path). For nu >= 1/2 every
/// distance up to 2 pi r_m is reachable (returned as 2 pi r_m); empty for v >= v_esc.
[[nodiscard]] inline std::optional<double> surface_max_range(double v, const Body& b = moon) {
  b.validate();
  require_non_negative("launch speed v", v);
  if (one_minus_escape_ratio(v, b) <= 0.0) return std::nullopt;
  const double nu = escape_ratio(v, b);
  if (nu >= 0.5) return 2.0 * std::numbers::pi * b.radius;
  return 2.0 * b.radius * std::atan2(nu, std::sqrt(1.0 - 2.0 * nu));
}

/// 4.47: smallest launch speed [m/s] that reaches D, as nu_min = sin(delta) / (1 + sin(delta))
/// (= tan(delta) tan(pi/4 - delta/2)); for D > pi r_m the infimum nu = 1/2.
[[nodiscard]] inline double surface_min_speed(double distance, const Body& b = moon) {
  detail::check_distance(distance, b);
  const double delta = 0.5 * distance / b.radius;
  const double nu = delta <= std::numbers::pi / 2 ? std::sin(delta) / (1.0 + std::sin(delta)) : 0.5;
  return b.escape_speed() * std::sqrt(nu);
}

/// 4.48: launch zenith of the minimum-speed trajectory to D: pi/4 + D/(4 r_m), pi/2 beyond pi r_m.
[[nodiscard]] inline double surface_optimal_zenith(double distance, const Body& b = moon) {
  detail::check_distance(distance, b);
  const double delta = 0.5 * distance / b.radius;
  return delta <= std::numbers::pi / 2 ? std::numbers::pi / 4 + 0.5 * delta : std::numbers::pi / 2;
}

/// 4.49-4.50: at a surface target the orbit's symmetry gives v_s = v_p, gamma_s = gamma_p.
struct Arrival {
  double speed;   ///< [m/s]
  double zenith;  ///< zenith of the reversed velocity [rad]; > pi/2 when still rising
};
[[nodiscard]] inline Arrival surface_arrival(double v, double zenith) {
  detail::check_launch(v, zenith);
  return {v, zenith};
}

// ---------------------------------------------------------------------------------------
// Crater on the surface to a target at height h above it (4.52-4.77)
// ---------------------------------------------------------------------------------------

namespace detail {
struct GeneralTerms {
  double nu, s, c, ratio /* R = r_s/r_m */, h_over_rs, r_minus_1;
};
inline GeneralTerms general_terms(double v, double zenith, double height, const Body& b) {
  b.validate();
  check_launch(v, zenith);
  check_height(height);
  const double rs = b.radius + height;
  return {escape_ratio(v, b), std::sin(zenith), std::cos(zenith), rs / b.radius, height / rs, height / b.radius};
}
// c F of 4.54-4.55 from the terms (see cos_zenith_times_f); `unbound` = v >= v_esc.
inline std::optional<double> signed_cf(const GeneralTerms& t, Branch branch, bool unbound) {
  if (t.nu == 0.0) return std::nullopt;
  const double g2 = t.c * t.c + t.r_minus_1 * (t.ratio + 1.0 - t.ratio / t.nu);
  if (g2 < 0.0) return std::nullopt;
  if (branch == Branch::descending && unbound) return std::nullopt;
  const double g = std::sqrt(g2);
  return branch == Branch::ascending ? g : -g;
}
}  // namespace detail

/// 4.52: e cos(beta_s) at the target radius.
[[nodiscard]] inline double e_cos_true_anomaly_at(double v, double zenith, double height, const Body& b = moon) {
  const auto t = detail::general_terms(v, zenith, height, b);
  return 2.0 * t.nu * t.s * t.s / t.ratio - 1.0;
}

/// 4.54 with the sign rule 4.55 (corrected: ascending, F > 0, arrives from below the local
/// horizon). Returns c F = +/- sqrt(cos^2 gamma + (R - 1)(R + 1 - R/nu)), which stays finite
/// for a horizontal launch; empty when the orbit never reaches the target radius.
[[nodiscard]] inline std::optional<double> cos_zenith_times_f(double v, double zenith, double height, Branch branch,
                                                              const Body& b = moon) {
  const auto t = detail::general_terms(v, zenith, height, b);
  return detail::signed_cf(t, branch, one_minus_escape_ratio(v, b) <= 0.0);
}

/// 4.54: F itself (divides by cos(gamma): use cos_zenith_times_f for a horizontal launch).
[[nodiscard]] inline std::optional<double> f_factor(double v, double zenith, double height, Branch branch,
                                                    const Body& b = moon) {
  const auto g = cos_zenith_times_f(v, zenith, height, branch, b);
  if (!g) return std::nullopt;
  return *g / std::cos(zenith);
}

/// 4.53: e sin(beta_s) at the target radius for the given branch.
[[nodiscard]] inline std::optional<double> e_sin_true_anomaly_at(double v, double zenith, double height, Branch branch,
                                                                 const Body& b = moon) {
  const auto g = cos_zenith_times_f(v, zenith, height, branch, b);
  if (!g) return std::nullopt;
  const auto t = detail::general_terms(v, zenith, height, b);
  return 2.0 * t.nu * t.s * (*g) / t.ratio;
}

/// 4.56: F from the geometry of a point (D, r_s) on the trajectory: (R - 1) tan(gamma)/tan(delta) - R.
[[nodiscard]] inline double f_factor_at(double distance, double zenith, double height, const Body& b = moon) {
  require_in_range("launch zenith", zenith, 0.0, std::numbers::pi / 2, "[0, pi/2]");
  detail::check_distance(distance, b);
  detail::check_height(height);
  const double delta = 0.5 * distance / b.radius;
  const double ratio = (b.radius + height) / b.radius;
  return (height / b.radius) * std::tan(zenith) / std::tan(delta) - ratio;
}

/// 4.57: apoapsis radius r_max [m] (1 + e) / (2 (1 - nu)) r_m; +inf for v >= v_esc.
[[nodiscard]] inline double max_radius(double v, double zenith, const Body& b = moon) {
  b.validate();
  detail::check_launch(v, zenith);
  const double om = one_minus_escape_ratio(v, b);
  if (om <= 0.0) return std::numeric_limits<double>::infinity();
  const double nu = escape_ratio(v, b);
  const double s = std::sin(zenith), c = std::cos(zenith);
  const double k = 2.0 * nu - 1.0;
  const double e = std::sqrt(k * k * s * s + c * c);
  return b.radius * (1.0 + e) / (2.0 * om);
}

/// Apex height above the surface [m], r_max - r_m without cancellation:
/// h_max / r_m = 2 nu cos^2(gamma) / (e + 1 - 2 nu) for nu <= 1/2, (e + 2 nu - 1) / (2 (1 - nu))
/// above (both sums of non-negative terms). +inf for v >= v_esc.
[[nodiscard]] inline double max_height(double v, double zenith, const Body& b = moon) {
  b.validate();
  detail::check_launch(v, zenith);
  const double om = one_minus_escape_ratio(v, b);
  if (om <= 0.0) return std::numeric_limits<double>::infinity();
  const double nu = escape_ratio(v, b);
  const double s = std::sin(zenith), c = std::cos(zenith);
  const double vc = std::sqrt(b.gm / b.radius);
  const double k = ((v - vc) / vc) * ((v + vc) / vc);  // 2 nu - 1, without cancellation near v_c
  const double e = std::sqrt(k * k * s * s + c * c);
  if (k <= 0.0) return b.radius * 2.0 * nu * c * c / (e - k);
  return b.radius * (e + k) / (2.0 * om);
}

/// 4.58: smallest launch speed [m/s] whose apex reaches height h at launch zenith gamma ("keep
/// out" speed): nu = R (R - 1) / (R^2 - sin^2 gamma), with R = 1 + eta, eta = h / r_m, and the
/// denominator written as eta (2 + eta) + cos^2 gamma (no cancellation for a grazing launch to a
/// low height). nu = eta (1 + eta) / (eta (2 + eta) + cos^2 gamma) is 0 at h = 0 for every zenith,
/// the grazing limit pi/2 included (the printed form is 0/0 there): 0 m/s reaches height 0.
[[nodiscard]] inline double min_speed_to_height(double zenith, double height, const Body& b = moon) {
  require_in_range("launch zenith", zenith, 0.0, std::numbers::pi / 2, "[0, pi/2]");
  detail::check_height(height);
  if (height == 0.0) return 0.0;
  const double eta = height / b.radius;
  const double c = std::cos(zenith);
  const double nu = eta * (1.0 + eta) / (eta * (2.0 + eta) + c * c);
  return b.escape_speed() * std::sqrt(nu);
}

/// 4.59: launch zenith whose apex lies at height h for speed v: cos^2 = (R - 1)(R/nu - R - 1).
/// Empty when no launch angle puts the apex there.
[[nodiscard]] inline std::optional<double> apex_zenith_for_speed(double v, double height, const Body& b = moon) {
  b.validate();
  require_positive("launch speed v", v);
  detail::check_height(height);
  const double nu = escape_ratio(v, b);
  const double ratio = (b.radius + height) / b.radius;
  const double c2 = (height / b.radius) * (ratio / nu - ratio - 1.0);
  if (c2 < 0.0 || c2 > 1.0) return std::nullopt;
  return std::acos(std::sqrt(c2));
}

/// 4.60: launch zenith whose apex lies over ground distance D at height h, in the quadrant-safe
/// form gamma_ap = atan2(R sin(delta), (R - 1) cos(delta)) (docs/physics-notes.md D). A trajectory through
/// (D, h) with gamma_p > gamma_ap is still rising there.
[[nodiscard]] inline double apex_zenith_for_distance(double distance, double height, const Body& b = moon) {
  detail::check_distance(distance, b);
  detail::check_height(height);
  const double delta = 0.5 * distance / b.radius;
  const double ratio = (b.radius + height) / b.radius;
  return std::atan2(ratio * std::sin(delta), (height / b.radius) * std::cos(delta));
}

/// 4.62: launch speed [m/s] through the point (D, h) at launch zenith gamma, with the
/// cancellation-free bracket; empty when no orbit does it. May exceed v_esc (an elevated target
/// can be hit on the way up by an escaping particle).
[[nodiscard]] inline std::optional<double> speed_for_point(double distance, double zenith, double height,
                                                           const Body& b = moon) {
  detail::check_distance(distance, b);
  require_in_range("launch zenith", zenith, 0.0, std::numbers::pi / 2, "[0, pi/2]");
  detail::check_height(height);
  const double delta = 0.5 * distance / b.radius;
  const double sd = std::sin(delta), s = std::sin(zenith);
  const double eta = height / (b.radius + height);
  const double inv_nu = s * (2.0 * sd * std::cos(zenith - delta) - s * eta) / (sd * sd);
  if (!(inv_nu > 0.0)) return std::nullopt;
  return b.escape_speed() / std::sqrt(inv_nu);
}

/// Ground distance [m] at which the trajectory crosses height h on the given branch (4.66,
/// solved as a quadratic in tan(delta), see the header note). Empty when the orbit never reaches
/// that height (a vertical launch above its apex included), for the descending branch of an
/// unbound orbit, and for v = 0: the same verdict as cos_zenith_times_f and crossing().
/// The discriminant is B^2 - A C = (nu s cF / R)^2 exactly, so q = nu s (c + |cF| / R) carries
/// no cancellation and the verdict is the sign of (cF)^2, not of a rounded difference. A vertical
/// launch (s = 0) gives 0 on both branches; a horizontal one at h = 0 gives 0 (ascending) and
/// 0 or 2 pi r_m (descending, nu below or above 1/2).
[[nodiscard]] inline std::optional<double> distance_to_height(double v, double zenith, double height, Branch branch,
                                                              const Body& b = moon) {
  const auto t = detail::general_terms(v, zenith, height, b);
  const auto g = detail::signed_cf(t, branch, one_minus_escape_ratio(v, b) <= 0.0);
  if (!g) return std::nullopt;
  const double A = 1.0 - t.nu * t.s * t.s * (1.0 + 1.0 / t.ratio);
  // atan2 is invariant under a positive common factor: nu s is divided out of q and C.
  const double q = t.c + std::abs(*g) / t.ratio;
  const double delta = branch == Branch::ascending ? std::atan2(t.s * t.h_over_rs, q) : std::atan2(t.nu * t.s * q, A);
  return 2.0 * b.radius * delta;
}

/// 4.77: radius r_s [m] of the trajectory over ground distance D (empty once the orbit has
/// turned asymptotic, i.e. never gets that far).
[[nodiscard]] inline std::optional<double> radius_at_distance(double distance, double v, double zenith,
                                                              const Body& b = moon) {
  detail::check_distance(distance, b);
  detail::check_launch(v, zenith);
  const double delta = 0.5 * distance / b.radius;
  const double nu = escape_ratio(v, b);
  const double s = std::sin(zenith), sd = std::sin(delta);
  const double den = sd * sd - nu * s * std::sin(2.0 * delta - zenith);
  if (!(den > 0.0)) return std::nullopt;
  return b.radius * nu * s * s / den;
}

/// Height above the surface [m] of the trajectory over ground distance D, from the exact
/// difference of 4.77: h/r_m = sin(delta) [2 nu s cos(delta - gamma) - sin(delta)] / den. Negative
/// after landing (the conic continued inside the Moon); empty where the orbit never reaches D.
[[nodiscard]] inline std::optional<double> height_at_distance(double distance, double v, double zenith,
                                                              const Body& b = moon) {
  detail::check_distance(distance, b);
  detail::check_launch(v, zenith);
  const double delta = 0.5 * distance / b.radius;
  const double nu = escape_ratio(v, b);
  const double s = std::sin(zenith), sd = std::sin(delta);
  const double den = sd * sd - nu * s * std::sin(2.0 * delta - zenith);
  if (!(den > 0.0)) return std::nullopt;
  return b.radius * sd * (2.0 * nu * s * std::cos(delta - zenith) - sd) / den;
}

/// 4.68: launch zenith angles through the point (D, h) at speed v (bracket K cancellation-free).
[[nodiscard]] inline ZenithPair zenith_for_point(double distance, double v, double height, const Body& b = moon) {
  detail::check_distance(distance, b);
  require_non_negative("launch speed v", v);
  detail::check_height(height);
  if (v == 0.0) return {};
  const double nu = escape_ratio(v, b);
  const double delta = 0.5 * distance / b.radius;
  const double sd = std::sin(delta);
  const double eta = height / (b.radius + height);
  return detail::zenith_roots(nu, delta, sd * sd * (1.0 - 2.0 * nu) + nu * eta);
}

/// 4.69: infimum of the launch zenith through (D, h) (as v -> v_esc, never attained):
/// tan = sin(delta) / (cos(delta) + sqrt(r_m / r_s)).
[[nodiscard]] inline double min_zenith_for_point(double distance, double height, const Body& b = moon) {
  detail::check_distance(distance, b);
  detail::check_height(height);
  const double delta = 0.5 * distance / b.radius;
  return std::atan2(std::sin(delta), std::cos(delta) + std::sqrt(b.radius / (b.radius + height)));
}

/// 4.71: largest ground distance [m] at which speed v can reach height h (direct path). Returns
/// 2 pi r_m when every distance can be reached, empty when height h is out of reach.
[[nodiscard]] inline std::optional<double> max_distance_to_height(double v, double height, const Body& b = moon) {
  b.validate();
  require_non_negative("launch speed v", v);
  detail::check_height(height);
  const double nu = escape_ratio(v, b);
  const double eta = height / (b.radius + height);
  const double num = nu * (nu - eta);            // nu [1 - R(1 - nu)] / R
  const double den = 1.0 - 2.0 * nu + nu * eta;  // [R(1 - nu) - nu] / R
  if (num < 0.0) return std::nullopt;
  if (den <= 0.0) return 2.0 * std::numbers::pi * b.radius;
  return 2.0 * b.radius * std::atan(std::sqrt(num / den));
}

/// 4.72-4.73: smallest launch speed [m/s] through (D, h), the positive root of
/// cos^2(delta) nu^2 + (2 sin^2 delta - h/r_s) nu - sin^2 delta = 0 in its stable form
/// (equal to 4.72-4.73; reduces to 4.47 at h = 0).
[[nodiscard]] inline double min_speed_for_point(double distance, double height, const Body& b = moon) {
  detail::check_distance(distance, b);
  detail::check_height(height);
  const double delta = 0.5 * distance / b.radius;
  const double sd = std::sin(delta), cd = std::cos(delta);
  const double eta = height / (b.radius + height);
  if (cd < 0.0) {
    // Beyond pi r_m the double root lies below the horizon: the infimum is the grazing launch
    // (gamma -> pi/2), nu = sin^2(delta) / (2 sin^2(delta) - h/r_s) (1/2 at h = 0, as 4.47 says).
    // With h/r_s >= 2 sin^2(delta) even the grazing launch never reaches the height there
    // (1/nu <= 0 for every zenith in 4.62): no direct trajectory, a domain error, not NaN.
    if (!(2.0 * sd * sd > eta)) {
      const double h_max = b.radius * 2.0 * sd * sd / (1.0 - 2.0 * sd * sd);
      regolith::detail::throw_invalid("target height h", height,
                                      "< " + regolith::detail::format_value(h_max) +
                                          " m: the largest height a direct trajectory reaches at D = " +
                                          regolith::detail::format_value(distance) + " m");
    }
    return b.escape_speed() * std::sqrt(sd * sd / (2.0 * sd * sd - eta));
  }
  const double bq = 2.0 * sd * sd - eta;
  const double root = std::sqrt(bq * bq + 4.0 * sd * sd * cd * cd);
  double nu;
  if (bq >= 0.0)
    nu = 2.0 * sd * sd / (bq + root);
  else
    nu = (root - bq) / (2.0 * cd * cd);
  return b.escape_speed() * std::sqrt(nu);
}

/// 4.74: launch zenith of the minimum-speed trajectory through (D, h): cot(gamma) = nu_min cot(delta).
[[nodiscard]] inline double optimal_zenith_for_point(double distance, double height, const Body& b = moon) {
  const double vmin = min_speed_for_point(distance, height, b);
  const double nu = escape_ratio(vmin, b);
  const double delta = 0.5 * distance / b.radius;
  if (std::cos(delta) < 0.0) return std::numbers::pi / 2;  // grazing infimum beyond pi r_m
  return std::atan2(std::sin(delta), nu * std::cos(delta));
}

/// 4.75: speed [m/s] at height h: v_s^2 = v_p^2 - v_esc^2 h / r_s. Empty if h is out of reach.
[[nodiscard]] inline std::optional<double> speed_at_height(double v, double height, const Body& b = moon) {
  b.validate();
  require_non_negative("launch speed v", v);
  detail::check_height(height);
  const double ve = b.escape_speed();
  const double v2 = v * v - ve * ve * height / (b.radius + height);
  if (v2 < 0.0) return std::nullopt;
  return std::sqrt(v2);
}

/// 4.76: zenith of the reversed velocity at height h on the given branch:
/// gamma_s = atan2(sin(gamma_p), -cos(gamma_p) F) (> pi/2 while rising).
[[nodiscard]] inline std::optional<double> zenith_at_height(double v, double zenith, double height, Branch branch,
                                                            const Body& b = moon) {
  const auto g = cos_zenith_times_f(v, zenith, height, branch, b);
  if (!g) return std::nullopt;
  return std::atan2(std::sin(zenith), -*g);
}

/// Everything known about the trajectory where it crosses height h on one branch.
struct Crossing {
  double distance;  ///< ground distance from the crater [m]
  double speed;     ///< [m/s]
  double zenith;    ///< zenith of the reversed velocity [rad]
};
[[nodiscard]] inline std::optional<Crossing> crossing(double v, double zenith, double height, Branch branch,
                                                      const Body& b = moon) {
  const auto d = distance_to_height(v, zenith, height, branch, b);
  if (!d) return std::nullopt;
  const auto vs = speed_at_height(v, height, b);
  const auto gs = zenith_at_height(v, zenith, height, branch, b);
  if (!vs || !gs) return std::nullopt;
  return Crossing{*d, *vs, *gs};
}

/// Apex ground distance [m] (half the surface range for a bound orbit; +inf when unbound).
[[nodiscard]] inline double apex_distance(double v, double zenith, const Body& b = moon) {
  b.validate();
  detail::check_launch(v, zenith);
  if (one_minus_escape_ratio(v, b) <= 0.0) return std::numeric_limits<double>::infinity();
  const double nu = escape_ratio(v, b);
  const double s = std::sin(zenith), c = std::cos(zenith);
  return b.radius * std::atan2(2.0 * nu * s * c, 1.0 - 2.0 * nu * s * s);
}

// ---------------------------------------------------------------------------------------
// Time of flight (Kepler's equation; the reference gives none)
// ---------------------------------------------------------------------------------------
//
// Inside, r_m = 1 and GM = 1: speeds in sqrt(GM/r_m) (u = v / v_c, v_c = v_esc / sqrt 2 the
// circular speed at the surface) and times in sqrt(r_m^3/GM) (1624 s for the Moon). With
// alpha = 1/a = 2 - u^2, X = e cos E = 1 - alpha r and sigma = r v_r, the launch has X0 = u^2 - 1,
// sigma0 = u cos(gamma), and the crossing of r1 = 1 + eta has sigma1 = u cF (cF of 4.54: r1 v_r1 =
// v_p cF exactly). The universal anomaly chi between the two points (chi =
// Delta E / sqrt(alpha) on an ellipse, Delta H / sqrt(-alpha) on a hyperbola, sigma1 - sigma0 on the
// parabola) comes from the cross and dot products of the two (X, sqrt(alpha) sigma) vectors, whose
// cross product K = X0 sigma1 - sigma0 X1 = u eta [X0 (cF^2 - c^2) / (eta (c + cF)) + c alpha] is
// formed with its factor eta taken out; then
//   t = sigma0 chi^2 C(z) + X0 chi^3 S(z) + chi,   z = alpha chi^2,
// with the Stumpff functions C, S (series for |z| < 1). Every term is finite through v -> v_esc
// (alpha -> 0), e -> 1 (vertical launch) and chi -> 0 (short hops, low targets), and the terms
// never cancel by more than a factor 2 on a sub-circular orbit.
// Surface to surface: T = 2 (phi0 / alpha^(3/2) + sigma0 / alpha), phi0 = atan2(sqrt(alpha) sigma0,
// -X0) = pi - E0, the Kepler form with the apoapsis in the middle (two positive terms); the
// descending crossing of a height takes T minus the ascending one (the orbit's mirror symmetry).

namespace detail {
struct Stumpff {
  double c, s;  ///< C(z) = (1 - cos sqrt z) / z, S(z) = (sqrt z - sin sqrt z) / z^(3/2)
};
inline Stumpff stumpff(double z) noexcept {
  if (std::abs(z) < 1.0) {
    // C = sum (-z)^k / (2k+2)!, S = sum (-z)^k / (2k+3)!: 12 terms reach 1/26! ~ 2.5e-27.
    double c = 0.0, s = 0.0, tc = 0.5, ts = 1.0 / 6.0;
    for (int k = 0; k < 12; ++k) {
      c += tc;
      s += ts;
      tc *= -z / ((2.0 * k + 3.0) * (2.0 * k + 4.0));
      ts *= -z / ((2.0 * k + 4.0) * (2.0 * k + 5.0));
    }
    return {c, s};
  }
  if (z > 0.0) {
    const double x = std::sqrt(z), sh = std::sin(0.5 * x);
    return {2.0 * sh * sh / z, (x - std::sin(x)) / (z * x)};
  }
  const double x = std::sqrt(-z), sh = std::sinh(0.5 * x);
  return {-2.0 * sh * sh / z, (std::sinh(x) - x) / (-z * x)};
}

struct KeplerLaunch {
  double u, c, s, alpha, x0, time_unit;
};
inline KeplerLaunch kepler_launch(double v, double zenith, const Body& b) {
  const double vc = std::sqrt(b.gm / b.radius);
  return {v / vc,
          std::cos(zenith),
          std::sin(zenith),
          2.0 * one_minus_escape_ratio(v, b),
          -((vc - v) / vc) * ((vc + v) / vc),  // u^2 - 1 without cancellation near v_c
          b.radius / vc};
}

// Time [units] from launch to the ascending crossing of r = 1 + eta (cf = cF >= 0 there).
inline double ascending_time_nd(const KeplerLaunch& k, const GeneralTerms& t, double cf) {
  const double eta = t.r_minus_1;
  const double sigma0 = k.u * k.c, sigma1 = k.u * cf;
  // (cF^2 - c^2) / eta = R + 1 - R/nu (4.54); c + cF = 0 only for a grazing launch at eta = 0.
  const double sum = k.c + cf;
  const double cf_minus_c_over_eta = sum > 0.0 ? (t.ratio + 1.0 - t.ratio / t.nu) / sum : 0.0;
  const double cross = k.u * eta * (k.x0 * cf_minus_c_over_eta + k.c * k.alpha);  // K
  const double x1 = k.x0 - k.alpha * eta;
  double chi;
  if (k.alpha > 0.0) {
    const double w = std::sqrt(k.alpha);
    const double dot = k.x0 * x1 + k.alpha * sigma0 * sigma1;  // e^2 cos(Delta E)
    chi = std::max(0.0, std::atan2(w * cross, dot)) / w;
  } else {
    const double e2 = k.x0 * k.x0 * k.s * k.s + k.c * k.c;  // (4.30) e^2 >= 1 here
    const double w = std::sqrt(-k.alpha);
    chi = w > 0.0 ? std::asinh(std::max(0.0, w * cross / e2)) / w : std::max(0.0, cross / e2);
  }
  const Stumpff st = stumpff(k.alpha * chi * chi);
  return sigma0 * chi * chi * st.c + k.x0 * chi * chi * chi * st.s + chi;
}

// Surface-to-surface time [units] of a bound orbit.
inline double surface_time_nd(const KeplerLaunch& k) {
  const double w = std::sqrt(k.alpha);
  const double sigma0 = k.u * k.c;
  const double phi0 = std::atan2(w * sigma0, -k.x0);
  return 2.0 * (phi0 / (k.alpha * w) + sigma0 / k.alpha);
}
}  // namespace detail

/// Time of flight [s] from the launch to the landing on the surface, on the orbit of
/// surface_range (a horizontal launch: 0 below the circular speed, one period above it). Empty when
/// the orbit does not return (v >= v_esc). Short hops: T -> 2 v cos(gamma) / g.
[[nodiscard]] inline std::optional<double> surface_flight_time(double v, double zenith, const Body& b = moon) {
  detail::check_launch(v, zenith);
  const auto k = detail::kepler_launch(v, zenith, b);
  if (!(k.alpha > 0.0)) return std::nullopt;
  return k.time_unit * detail::surface_time_nd(k);
}

/// Time [s] from the launch to the apex (half the surface flight time). Empty when unbound.
[[nodiscard]] inline std::optional<double> apex_time(double v, double zenith, const Body& b = moon) {
  const auto t = surface_flight_time(v, zenith, b);
  if (!t) return std::nullopt;
  return 0.5 * *t;
}

/// Time [s] from the launch to the crossing of height h on the given branch. Empty exactly when
/// distance_to_height and crossing() are: the height is never reached (a vertical launch above its
/// apex included), v = 0, or the descending branch of an unbound orbit. Hyperbolic and parabolic
/// launches are handled on the ascending branch. 0 on the ascending branch at h = 0.
[[nodiscard]] inline std::optional<double> flight_time_to_height(double v, double zenith, double height, Branch branch,
                                                                 const Body& b = moon) {
  const auto t = detail::general_terms(v, zenith, height, b);
  const auto k = detail::kepler_launch(v, zenith, b);
  const auto cf = detail::signed_cf(t, branch, !(k.alpha > 0.0));
  if (!cf) return std::nullopt;
  const double up = detail::ascending_time_nd(k, t, std::abs(*cf));
  if (branch == Branch::ascending) return k.time_unit * up;
  return k.time_unit * std::max(0.0, detail::surface_time_nd(k) - up);
}

}  // namespace regolith::ejecta
