// A surface asset hit by ejecta: DeStefano 2022 sections 4.4 (hit logic) and
// 4.5 (azimuthal field of view), for a vertical cylinder of radius a_s whose base is at height
// h_sb above the surface and whose top is at h_st = h_sb + l_s (eqs. 4.78-4.79).
//
// Geometry. A crater at ground distance D from the asset's axis launches a particle on a ground
// track that leaves the crater at azimuth offset db from the direction to the asset. On the
// sphere the track passes the axis at cross-track angle x with sin x = sin(D/r_m) sin(db) and
// reaches the closest point after the along-track angle t, tan t = tan(D/r_m) cos(db); it enters
// the asset's footprint (a circle of angular radius a_s/r_m) at t - c and leaves it at t + c,
// cos(a_s/r_m) = cos x cos c. The field of view (4.5) is |db| < asin(sin(a_s/r_m)/sin(D/r_m)).
//
// Hit logic (4.4, corrected as docs/physics-notes.md D says: radii compared with radii, the rising test
// from the apex distance rather than 4.59, rising = arrives from below the local horizon):
//   h_in = height over the footprint entry;
//   h_sb <= h_in <= h_st          -> side, at the entry (rising or falling there);
//   h_in > h_st, falls below h_st inside the footprint -> top (descending crossing of h_st);
//   h_in < h_sb, rising, above h_sb before the exit    -> bottom (ascending crossing of h_sb);
//   otherwise                      -> miss (passes over, lands short, or passes under).
// The trajectory height along the track is concave, so these cases are exhaustive.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "regolith/core/errors.hpp"
#include "regolith/ejecta/ballistics.hpp"

namespace regolith::ejecta {

/// A vertical cylinder: base height above the surface, length and radius [m].
struct CylinderAsset {
  double base_height = 0.0;  ///< h_sb
  double height = 4.0;       ///< l_s
  double radius = 3.0;       ///< a_s
  void validate() const {
    require_non_negative("asset base_height", base_height);
    require_positive("asset height", height);
    require_positive("asset radius", radius);
  }
  [[nodiscard]] double top_height() const noexcept { return base_height + height; }
  [[nodiscard]] double top_area() const noexcept { return std::numbers::pi * radius * radius; }
  [[nodiscard]] double side_area() const noexcept { return 2.0 * std::numbers::pi * radius * height; }
};

/// Faces of the cylinder; the side is split by where the particle comes from.
enum class Face : int { top = 0, side_from_above = 1, side_from_below = 2, bottom = 3 };
inline constexpr int face_count = 4;
[[nodiscard]] inline const char* face_name(Face f) noexcept {
  switch (f) {
    case Face::top:
      return "top";
    case Face::side_from_above:
      return "side_from_above";
    case Face::side_from_below:
      return "side_from_below";
    case Face::bottom:
      return "bottom";
  }
  return "?";
}
/// Area [m^2] a face's flux is normalised by (both side faces use the full side area).
[[nodiscard]] inline double face_area(const CylinderAsset& a, Face f) noexcept {
  return (f == Face::top || f == Face::bottom) ? a.top_area() : a.side_area();
}

/// Eq. 4.5: half-width [rad] of the azimuthal field of view of the asset from a crater at
/// ground distance D [m] from its axis (tangent lines on the sphere).
[[nodiscard]] inline double azimuthal_half_fov(const CylinderAsset& asset, double distance, const Body& b = moon) {
  asset.validate();
  b.validate();
  require_greater("crater distance from the asset axis", distance, asset.radius);
  const double s = std::sin(asset.radius / b.radius) / std::sin(distance / b.radius);
  return std::asin(std::min(1.0, s));
}

/// Where a ground track meets the footprint: entry and exit ground distances from the crater [m].
struct FootprintChord {
  double entry, exit;
};
/// Empty when the track misses the footprint (|db| outside the field of view).
[[nodiscard]] inline std::optional<FootprintChord> footprint_chord(const CylinderAsset& asset, double distance,
                                                                   double azimuth_offset, const Body& b = moon) {
  asset.validate();
  b.validate();
  require_non_negative("crater distance from the asset axis", distance);
  require_finite("azimuth_offset", azimuth_offset);
  const double psi = distance / b.radius, alpha = asset.radius / b.radius;
  const double sx = std::sin(psi) * std::sin(azimuth_offset);
  const double x = std::asin(std::clamp(sx, -1.0, 1.0));
  if (std::abs(x) >= alpha) return std::nullopt;
  const double t = std::atan2(std::sin(psi) * std::cos(azimuth_offset), std::cos(psi));
  if (t <= 0.0) return std::nullopt;  // heading away from the asset
  // 1 - cos c = 2 sin((alpha + x)/2) sin((alpha - x)/2) / cos x, without cancellation.
  const double one_minus =
      2.0 * std::sin(0.5 * (alpha + std::abs(x))) * std::sin(0.5 * (alpha - std::abs(x))) / std::cos(x);
  const double c = 2.0 * std::asin(std::sqrt(0.5 * one_minus));
  return FootprintChord{b.radius * (t - c), b.radius * (t + c)};
}

/// A particle's impact on the asset.
struct AssetHit {
  Face face;
  double distance;  ///< ground distance from the crater to the impact point [m]
  double height;    ///< height of the impact point above the surface [m]
  double speed;     ///< [m/s]
  double zenith;    ///< zenith of the reversed velocity [rad]; > pi/2 from below the horizon
};

/// Eq. 4.4's hit logic (corrected) for a particle launched at speed v [m/s] and zenith gamma
/// [rad] from a crater at ground distance D [m] from the asset axis, on a track turned by
/// azimuth_offset [rad] from the direction to the asset. Empty on a miss.
[[nodiscard]] inline std::optional<AssetHit> hit_asset(const CylinderAsset& asset, double distance,
                                                       double azimuth_offset, double v, double gamma,
                                                       const Body& b = moon) {
  require_finite("launch speed v", v);
  require_finite("launch zenith gamma", gamma);
  const auto chord = footprint_chord(asset, distance, azimuth_offset, b);
  if (!chord || chord->entry <= 0.0 || v <= 0.0 || gamma <= 0.0) return std::nullopt;
  const double hb = asset.base_height, ht = asset.top_height();
  const auto h_of = [&](double d) {
    const auto h = height_at_distance(d, v, gamma, b);
    return h ? *h : std::numeric_limits<double>::infinity();  // never gets there: passes above
  };
  const double h_in = h_of(chord->entry);
  const double apex = apex_distance(v, gamma, b);
  const bool rising_at_entry = chord->entry < apex;
  if (h_in >= hb && h_in <= ht) {
    const auto vs = speed_at_height(v, h_in, b);
    if (!vs) return std::nullopt;
    // 4.56 times cos(gamma): c F = (h/r_m) sin(gamma) / tan(delta) - R cos(gamma).
    const double delta = 0.5 * chord->entry / b.radius;
    const double ratio = (b.radius + h_in) / b.radius;
    const double cf = (h_in / b.radius) * std::sin(gamma) / std::tan(delta) - ratio * std::cos(gamma);
    const double zen = std::atan2(std::sin(gamma), -cf);
    return AssetHit{rising_at_entry ? Face::side_from_below : Face::side_from_above, chord->entry, h_in, *vs, zen};
  }
  if (h_in > ht) {
    if (rising_at_entry && !(apex < chord->exit)) return std::nullopt;  // still climbing over it
    const auto c = crossing(v, gamma, ht, Branch::descending, b);
    if (!c || c->distance < chord->entry || c->distance > chord->exit) return std::nullopt;
    return AssetHit{Face::top, c->distance, ht, c->speed, c->zenith};
  }
  // h_in < hb: only a rising particle under an elevated asset can still hit (the bottom).
  if (hb <= 0.0 || !rising_at_entry || h_in < 0.0) return std::nullopt;
  const auto c = crossing(v, gamma, hb, Branch::ascending, b);
  if (!c || c->distance < chord->entry || c->distance > chord->exit) return std::nullopt;
  return AssetHit{Face::bottom, c->distance, hb, c->speed, c->zenith};
}

/// Launch speeds [m/s] that can put a particle of zenith gamma into the asset's volume along a
/// track with the given footprint chord: [v_lo, v_hi] (v_hi may be +inf). The height over a fixed
/// ground point grows with speed (4.77), so a hit needs some point of the chord with
/// h_sb <= h <= h_st, i.e. v_lo = min over the chord of v(point at h_sb) (the minimum of 4.62 in
/// distance sits where the apex is at h_sb, tan(delta) = (1 - r_m/r_s) tan(gamma), or at an end)
/// and v_hi = max over the chord ends of v(point at h_st). Empty when no speed can hit.
struct SpeedWindow {
  double lo, hi;
};
[[nodiscard]] inline std::optional<SpeedWindow> hitting_speed_window(const CylinderAsset& asset,
                                                                     const FootprintChord& chord, double gamma,
                                                                     const Body& b = moon) {
  asset.validate();
  b.validate();
  require_ordered("chord.entry", chord.entry, "chord.exit", chord.exit, true);
  require_finite("launch zenith gamma", gamma);
  if (chord.entry <= 0.0 || gamma <= 0.0) return std::nullopt;
  const double hb = asset.base_height, ht = asset.top_height();
  constexpr double inf = std::numeric_limits<double>::infinity();
  // Lower end: speeds to reach h_sb anywhere over the chord.
  double lo = inf;
  auto consider_lo = [&](double d) {
    const auto v = speed_for_point(d, gamma, hb, b);
    if (v) lo = std::min(lo, *v);
  };
  consider_lo(chord.entry);
  consider_lo(chord.exit);
  if (hb > 0.0) {
    const double delta_star = std::atan((hb / (b.radius + hb)) * std::tan(gamma));
    const double d_star = 2.0 * b.radius * delta_star;
    if (d_star > chord.entry && d_star < chord.exit) consider_lo(d_star);
  }
  if (!std::isfinite(lo)) return std::nullopt;
  // Upper end: the slowest particle that is above h_st over the whole chord is the bound.
  double hi = 0.0;
  for (double d : {chord.entry, chord.exit}) {
    const auto v = speed_for_point(d, gamma, ht, b);
    hi = v ? std::max(hi, *v) : inf;  // (d, h_st) above the launch ray: every speed passes below it
    if (!std::isfinite(hi)) break;
  }
  if (!(hi > lo)) return std::nullopt;
  return SpeedWindow{lo, hi};
}

}  // namespace regolith::ejecta
