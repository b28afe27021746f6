// Hand-off of a particle leaving a near-field simulation (a DEM grain crossing an outlet, at a
// height h above the ground and at a point relative to the landing site) to the ballistics of
// ballistics.hpp and asset.hpp, which take a *surface* launch (so a grain handed over above the
// ground needs its equivalent launch). That launch follows from conservation about the Moon's centre
// (non-rotating, spherical Body):
//   energy            v_p^2 = v^2 + 2 GM h / (r_m r)                    (4.75 read backwards)
//   angular momentum  r_m v_p sin(gamma_p) = |r x v|, so the radial speed at the surface is
//                     v_r,p^2 = v_r^2 - L^2 h (r + r_m) / (r^2 r_m^2) + 2 GM h / (r_m r)
//                     (a difference form, no cancellation at small h);
// the ground point lies behind the particle in its orbit plane by the central angle
// distance_to_height / r_m of that launch (4.66), and the launch time is the particle's time minus
// flight_time_to_height. Bearings and points use selenography.hpp's conventions.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/ejecta/ballistics.hpp"
#include "regolith/ejecta/selenography.hpp"

namespace regolith::ejecta {

/// A particle in flight, in the landing site's local frame: origin on the surface at the site,
/// z along the local vertical (up), x along LandingSite::x_bearing, y 90 degrees to the left of x
/// (for the default x = east, y = north). A grain::Departure maps onto it field by field
/// (position, velocity, time, diameter = 2 radius); ejecta/ takes it as a plain struct so that it
/// does not depend on grain/.
struct FlightState {
  Vec3 position;    ///< [m], relative to the site
  Vec3 velocity;    ///< [m/s]
  double time;      ///< [s]
  double diameter;  ///< [m], carried over
};

/// Where the local frame sits on the Moon: a point of the sphere r = r_m.
struct LandingSite {
  LatLon location{0.0, 0.0};                ///< selenographic latitude, longitude [rad]
  double x_bearing = std::numbers::pi / 2;  ///< bearing of the local +x axis, clockwise from north [rad]
};

/// The surface launch that puts a particle on the same Kepler orbit as a FlightState.
struct SurfaceLaunch {
  double speed;         ///< v_p [m/s] at the surface
  double zenith;        ///< gamma_p [rad], in [0, pi/2]
  double azimuth;       ///< bearing of the launch's horizontal direction at the ground point [rad]
                        ///< (clockwise from north, [0, 2 pi)); 0 for a vertical launch
  LatLon ground_point;  ///< where the equivalent launch leaves the surface
  double time;          ///< when it leaves [s]: the state's time minus the flight time
  double height;        ///< the state's height above the sphere [m]
  double distance;      ///< ground distance from the ground point to below the state [m]
  Branch branch;        ///< where the state is on its orbit: ascending (rising) or descending
  double diameter;      ///< [m], from the state
};

/// The equivalent surface launch of a particle in flight (see the header comment). Empty when no
/// launch from the surface leads to this state: its orbit never meets the surface behind it
/// (periapsis above r_m), it is falling on an unbound orbit (it came from infinity), or it is at
/// rest on the surface. A state below the sphere (h < 0) is invalid input.
[[nodiscard]] inline std::optional<SurfaceLaunch> launch_from(const FlightState& state, const LandingSite& site,
                                                              const Body& b = moon) {
  for (int i = 0; i < 3; ++i) {
    require_finite("flight state position", state.position[i]);
    require_finite("flight state velocity", state.velocity[i]);
  }
  require_finite("flight state time", state.time);
  require_non_negative("flight state diameter", state.diameter);
  require_in_range("site latitude", site.location.latitude, -std::numbers::pi / 2, std::numbers::pi / 2,
                   "[-pi/2, pi/2]");
  require_finite("site longitude", site.location.longitude);
  require_finite("site x_bearing", site.x_bearing);

  const double rm = b.radius;
  // Local frame with the Moon's centre at (0, 0, -r_m): P from the centre.
  const Vec3 p = state.position, v = state.velocity;
  const Vec3 P(p.x(), p.y(), rm + p.z());
  const double r = P.norm();
  const double h = (2.0 * rm * p.z() + p.squaredNorm()) / (r + rm);  // r - r_m without cancellation
  if (h < 0.0) regolith::detail::throw_invalid("flight state height above the sphere", h, ">= 0 (above the surface)");
  const double sigma = P.dot(v);  // r v_r
  const Vec3 Lvec = P.cross(v);
  const double L = Lvec.norm();
  const double lift = 2.0 * b.gm * h / (rm * r);  // v_p^2 - v^2
  const double vp = std::sqrt(v.squaredNorm() + lift);
  const double vr = sigma / r;
  const double vrp2 = vr * vr - (L * L) * h * (r + rm) / (r * r * rm * rm) + lift;
  if (vrp2 < 0.0 || vp == 0.0) return std::nullopt;  // periapsis above the surface, or at rest
  const double zenith = std::atan2(L / rm, std::sqrt(vrp2));
  const Branch branch = sigma >= 0.0 ? Branch::ascending : Branch::descending;
  const bool bound = one_minus_escape_ratio(vp, b) > 0.0;
  if (branch == Branch::descending && !bound) return std::nullopt;

  auto d = distance_to_height(vp, zenith, h, branch, b);
  auto t = flight_time_to_height(vp, zenith, h, branch, b);
  if (!d || !t) {
    // A state at the apex, where the rounding of h can put the target a hair above the orbit's
    // reach (cF^2 < 0 by an ulp): the crossing is the apex itself.
    if (!bound) return std::nullopt;
    d = apex_distance(vp, zenith, b);
    t = apex_time(vp, zenith, b);
  }
  const double psi = *d / rm;

  // The orbit plane: P-hat and the horizontal direction of motion t-hat = n-hat x P-hat; the
  // ground point and the launch direction lie at the central angle -psi along the great circle.
  const Vec3 up = P / r;
  Vec3 ground = up, dir = Vec3::Zero();
  if (L > 0.0) {
    const Vec3 along = (Lvec / L).cross(up);
    ground = std::cos(psi) * up - std::sin(psi) * along;
    dir = std::sin(psi) * up + std::cos(psi) * along;
  }
  // Local axes in the Moon-fixed frame (z to the north pole, x to latitude 0, longitude 0).
  const double sp = std::sin(site.location.latitude), cp = std::cos(site.location.latitude);
  const double sl = std::sin(site.location.longitude), cl = std::cos(site.location.longitude);
  const Vec3 site_up(cp * cl, cp * sl, sp), site_east(-sl, cl, 0.0), site_north(-sp * cl, -sp * sl, cp);
  const double sb = std::sin(site.x_bearing), cb = std::cos(site.x_bearing);
  const Vec3 ex = cb * site_north + sb * site_east, ey = sb * site_north - cb * site_east;
  auto to_moon = [&](const Vec3& a) { return Vec3(a.x() * ex + a.y() * ey + a.z() * site_up); };
  const Vec3 g = to_moon(ground), dg = to_moon(dir);
  const double lat = std::atan2(g.z(), std::hypot(g.x(), g.y()));
  const double lon = std::atan2(g.y(), g.x());
  double azimuth = 0.0;
  if (L > 0.0) {
    const double sgp = std::sin(lat), cgp = std::cos(lat), sgl = std::sin(lon), cgl = std::cos(lon);
    const Vec3 east(-sgl, cgl, 0.0), north(-sgp * cgl, -sgp * sgl, cgp);
    azimuth = detail::wrap_2pi(std::atan2(dg.dot(east), dg.dot(north)));
  }
  // Keep the longitude on the site's branch (no jump of 2 pi across the antimeridian).
  const double dlon = std::remainder(lon - site.location.longitude, 2.0 * std::numbers::pi);
  return SurfaceLaunch{vp, zenith, azimuth,       LatLon{lat, site.location.longitude + dlon}, state.time - *t, h,
                       *d, branch, state.diameter};
}

}  // namespace regolith::ejecta
