// Selenographic geometry on a spherical Moon: DeStefano 2022 section 4.6,
// eqs. 4.80-4.91 (haversine distance, initial and final bearing, destination point), and
// section 4.7, eqs. 4.92-4.94 (rotation speed, Coriolis parameter, Rossby number).
// Latitudes phi and longitudes lambda in radians; bearings from north, clockwise, in [0, 2 pi).
// Corrections (docs/physics-notes.md D): f = 2 Omega = 5.3233e-6 rad/s (printed 5.328e-6, "f = 2T").
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::ejecta {

struct LatLon {
  double latitude;   ///< phi [rad], in [-pi/2, pi/2]
  double longitude;  ///< lambda [rad]
};

namespace detail {
inline double wrap_2pi(double a) noexcept {
  a = std::fmod(a, 2.0 * std::numbers::pi);
  return a < 0.0 ? a + 2.0 * std::numbers::pi : a;
}
inline void check_point(const LatLon& p) {
  require_in_range("latitude", p.latitude, -std::numbers::pi / 2, std::numbers::pi / 2, "[-pi/2, pi/2]");
  require_finite("longitude", p.longitude);
}
}  // namespace detail

/// Eq. 4.81: the haversine a = sin^2(dphi/2) + cos(phi1) cos(phi2) sin^2(dlambda/2).
[[nodiscard]] inline double haversine(const LatLon& p1, const LatLon& p2) {
  detail::check_point(p1);
  detail::check_point(p2);
  const double sp = std::sin(0.5 * (p1.latitude - p2.latitude));
  const double sl = std::sin(0.5 * (p1.longitude - p2.longitude));
  return sp * sp + std::cos(p1.latitude) * std::cos(p2.latitude) * sl * sl;
}

/// Eqs. 4.80, 4.82-4.83: short great-circle distance [m], 2 r atan2(sqrt a, sqrt(1 - a)).
[[nodiscard]] inline double great_circle_distance(const LatLon& p1, const LatLon& p2, double radius = lunar::radius) {
  require_positive("radius", radius);
  const double a = haversine(p1, p2);
  return 2.0 * radius * std::atan2(std::sqrt(a), std::sqrt(std::max(0.0, 1.0 - a)));
}
/// Eq. 4.87: the long way round [m].
[[nodiscard]] inline double great_circle_distance_long(const LatLon& p1, const LatLon& p2,
                                                       double radius = lunar::radius) {
  return 2.0 * std::numbers::pi * radius - great_circle_distance(p1, p2, radius);
}

/// Eq. 4.88: initial bearing from p1 towards p2 (short path) [rad].
[[nodiscard]] inline double initial_bearing(const LatLon& p1, const LatLon& p2) {
  detail::check_point(p1);
  detail::check_point(p2);
  const double dl = p2.longitude - p1.longitude;
  const double y = std::sin(dl) * std::cos(p2.latitude);
  const double x =
      std::cos(p1.latitude) * std::sin(p2.latitude) - std::sin(p1.latitude) * std::cos(p2.latitude) * std::cos(dl);
  return detail::wrap_2pi(std::atan2(y, x));
}
/// Eq. 4.89: final bearing on arrival at p2 (short path) [rad].
[[nodiscard]] inline double final_bearing(const LatLon& p1, const LatLon& p2) {
  return detail::wrap_2pi(initial_bearing(p2, p1) + std::numbers::pi);
}
/// Long path: the bearings turn by pi (text after 4.89).
[[nodiscard]] inline double initial_bearing_long(const LatLon& p1, const LatLon& p2) {
  return detail::wrap_2pi(initial_bearing(p1, p2) + std::numbers::pi);
}

/// Eqs. 4.90-4.91: destination after ground distance D [m] on initial bearing theta [rad].
[[nodiscard]] inline LatLon destination(const LatLon& p1, double distance, double bearing,
                                        double radius = lunar::radius) {
  detail::check_point(p1);
  require_non_negative("distance", distance);
  require_finite("bearing", bearing);
  require_positive("radius", radius);
  const double d = distance / radius;
  const double sp1 = std::sin(p1.latitude), cp1 = std::cos(p1.latitude);
  const double sp2 = sp1 * std::cos(d) + cp1 * std::sin(d) * std::cos(bearing);
  const double phi2 = std::asin(std::clamp(sp2, -1.0, 1.0));
  const double lam2 = p1.longitude + std::atan2(std::sin(bearing) * std::sin(d) * cp1, std::cos(d) - sp1 * sp2);
  return {phi2, lam2};
}

/// Eq. 4.92: equatorial rotation speed 2 pi r / T [m/s] (4.62 m/s with r = 1737.1 km, T = 27.322 d).
[[nodiscard]] inline double rotation_speed(double radius = lunar::radius_rotation_estimate,
                                           double period = lunar::sidereal_period) {
  return 2.0 * std::numbers::pi * require_positive("radius", radius) / require_positive("period", period);
}
/// Coriolis parameter f = 2 Omega = 4 pi / T [rad/s] (5.3233e-6 for the Moon).
[[nodiscard]] inline double coriolis_parameter(double period = lunar::sidereal_period) {
  return 4.0 * std::numbers::pi / require_positive("period", period);
}
/// Eq. 4.93: Rossby number v / (f L).
[[nodiscard]] inline double rossby_number(double speed, double length, double f = coriolis_parameter()) {
  return require_positive("speed", speed) / (require_positive("f", f) * require_positive("length", length));
}
/// Eq. 4.94: Rossby number of a 45-degree hop with L = v^2 / A, Ro = A / (f v); A = v^2 / L from the
/// reference's example (v = 70 m/s, L = 3 km: A = 1.633 m/s^2).
[[nodiscard]] inline double rossby_number_hop(double speed, double accel = 70.0 * 70.0 / 3000.0,
                                              double f = coriolis_parameter()) {
  return require_positive("accel", accel) / (require_positive("f", f) * require_positive("speed", speed));
}

}  // namespace regolith::ejecta
