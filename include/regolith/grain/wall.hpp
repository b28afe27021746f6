// Plane walls for the grain phase (Bajpai et al. 2024 section II G: "complete
// elastic rebound when a particle collides with any surface other than outlet surfaces";
// grains leaving through outlets end their trajectory there).
//
// Three kinds: a contact wall feels the simulation's contact law (m* = m_i, R* = R_i, its
// own material and a tangential history per grain); an elastic wall mirrors a grain that
// crosses it (position and velocity, angular velocity unchanged: the reference's ideal
// rebound); an outlet removes grains whose centre crosses it and records what left, for
// the ejecta ballistics (position, velocity, radius, time).
//
// An outlet is a plane or a cylinder: the side r = r_max of the axisymmetric gas domain
// about its axis (Wall::cylinder_outlet), so that grains leave the DEM where they leave the
// DSMC grid.
#pragma once

#include <cstdint>
#include <string>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::grain {

enum class WallKind { contact, elastic, outlet };

struct Wall {
  Vec3 point;   ///< a point of the plane [m]
  Vec3 normal;  ///< unit normal pointing into the domain
  WallKind kind = WallKind::contact;
  int material = 0;  ///< material index for contact walls
  std::string name;
  double radius = 0.0;  ///< > 0: a cylinder outlet of this radius about the axis through point along normal

  /// Outlet on the cylinder |x - axis| = radius about the axis through axis_point along
  /// axis_direction: grains inside (distance from the axis < radius) are in the domain,
  /// grains whose centre reaches the radius depart.
  [[nodiscard]] static Wall cylinder_outlet(const Vec3& axis_point, const Vec3& axis_direction, double radius,
                                            std::string name = {}) {
    require_positive("cylinder outlet radius [m]", radius);
    require_finite("cylinder outlet radius [m]", radius);
    Wall w = make(axis_point, axis_direction, WallKind::outlet, 0, std::move(name));
    w.radius = radius;
    return w;
  }

  [[nodiscard]] static Wall contact(const Vec3& point, const Vec3& normal, int material = 0, std::string name = {}) {
    return make(point, normal, WallKind::contact, material, std::move(name));
  }
  [[nodiscard]] static Wall elastic(const Vec3& point, const Vec3& normal, std::string name = {}) {
    return make(point, normal, WallKind::elastic, 0, std::move(name));
  }
  [[nodiscard]] static Wall outlet(const Vec3& point, const Vec3& normal, std::string name = {}) {
    return make(point, normal, WallKind::outlet, 0, std::move(name));
  }

  /// Signed distance of a point from the plane, or from the cylinder (positive inside).
  [[nodiscard]] double distance(const Vec3& x) const noexcept {
    if (radius > 0.0) {
      const Vec3 rel = x - point;
      return radius - (rel - rel.dot(normal) * normal).norm();
    }
    return (x - point).dot(normal);
  }
  /// True for a cylinder outlet.
  [[nodiscard]] bool cylinder() const noexcept { return radius > 0.0; }

 private:
  static Wall make(const Vec3& point, const Vec3& normal, WallKind kind, int material, std::string name) {
    const double len = normal.norm();
    require_positive("wall normal length", len);
    for (int d = 0; d < 3; ++d) require_finite("wall point", point[d]);
    require(material >= 0, "wall material index must be >= 0");
    return Wall{point, normal / len, kind, material, std::move(name), 0.0};
  }
};

/// A grain that left through an outlet: what the ejecta layer needs to continue its flight,
/// all at one instant: the end of the step in which its centre crossed the outlet.
struct Departure {
  std::uint64_t id;
  int wall;     ///< index of the outlet among the simulation's walls
  double time;  ///< s, simulation time of position and velocity
  Vec3 position, velocity, angular_velocity;
  double radius, mass, temperature;
};

}  // namespace regolith::grain
