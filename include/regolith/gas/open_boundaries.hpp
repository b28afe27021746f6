// Flat, grid-aligned walls and vacuum outflow faces of the DSMC domain (Bird 1994,
// sections 11.2 and 12.2; Bajpai et al. 2024, II A and II H: a diffuse 200 K ground
// and vacuum elsewhere). A molecule boundary (MoveContext): after the molecule's straight
// flight it finds the earliest face crossed, backs the molecule up to the impact point,
// applies the face (vacuum: removed and counted; specular: mirrored; wall: the WallModel
// re-emits it, the hit is logged for surface sampling) and flies it for the rest of its
// flight time, repeating until no face is crossed.
//
// On an axisymmetric grid the faces are the two axial planes x = x0, x1 and the outer
// cylinder r = r_max (each vacuum, specular or a wall; the axis is not a face). The flight
// in the rotated (x, r) frame is the 3D straight line, so the back-up and the re-flight
// are exact 3D lines followed by a rotation back into the (x, r) plane; the cylinder is
// crossed (the interior is convex) exactly when the flight ends beyond r_max, at the
// smaller root of |(r - v_r tau, -v_theta tau)| = r_max. Walls on arbitrary surfaces are
// future work.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/gas/axisymmetric.hpp"
#include "regolith/gas/boundary.hpp"
#include "regolith/gas/grid.hpp"
#include "regolith/gas/surface_sampling.hpp"
#include "regolith/gas/wall_models.hpp"

namespace regolith::gas {

enum class Side { lower = 0, upper = 1 };

namespace detail {
template <class G>
constexpr bool grid_is_axisymmetric() {
  if constexpr (requires { G::axisymmetric; })
    return G::axisymmetric;
  else
    return false;
}
}  // namespace detail

/// Face id used in exit statistics: 2 axis + side (x lower 0, x upper 1, y/r lower 2, ...).
[[nodiscard]] constexpr int face_id(int axis, Side side) noexcept { return 2 * axis + static_cast<int>(side); }

/// The faces of the grid's box, each open (not handled), vacuum, specular or a wall of
/// model W at a temperature, optionally moving tangentially and split into surface
/// elements along one tangential axis (the radius on an axisymmetric grid).
template <WallModel W>
class BoxWalls {
 public:
  enum class Kind { open, vacuum, specular, wall };
  struct FaceSpec {
    Kind kind = Kind::open;
    double temperature = 0.0;
    Vec3 wall_velocity = Vec3::Zero();
    int bins = 0, bin_axis = -1;
    std::uint32_t first_element = 0;
  };

  template <GasGrid G>
  BoxWalls(const G& grid, W model) : box_(grid.bounds()), model_(std::move(model)) {
    if constexpr (requires { G::axisymmetric; }) axisymmetric_ = G::axisymmetric;
    planar_ = G::dimension == 2 && !axisymmetric_;
  }

  BoxWalls& vacuum(int axis, Side side) { return set(axis, side, FaceSpec{Kind::vacuum}); }
  BoxWalls& specular(int axis, Side side) { return set(axis, side, FaceSpec{Kind::specular}); }
  /// A symmetry plane: the flow's mirror image beyond it is what would cross back, so a
  /// molecule crossing it is replaced by its mirror image - specular reflection (Bird 1994,
  /// section 11.2). Unlike a wall it records no surface hits and no exits.
  BoxWalls& symmetry(int axis, Side side) { return specular(axis, side); }
  /// A wall at temperature [K] moving with wall_velocity [m/s] (tangential), sampled on
  /// `bins` elements of equal width along bin_axis (axisymmetric: equal radial width).
  BoxWalls& wall(int axis, Side side, double temperature, const Vec3& wall_velocity = Vec3::Zero(), int bins = 1,
                 int bin_axis = -1) {
    require_positive("wall temperature [K]", temperature);
    require_in_range("surface bins", bins, 1, 1 << 20);
    if (bin_axis < 0) bin_axis = axisymmetric_ ? 1 - axis : (axis + 1) % (planar_ ? 2 : 3);
    require(bin_axis != axis && bin_axis >= 0 && bin_axis < 3, "bin_axis must be a tangential axis of the wall");
    require(std::abs(wall_velocity[axis]) == 0.0, "wall velocity must be tangential");
    FaceSpec f{Kind::wall, temperature, wall_velocity, bins, bin_axis, 0};
    return set(axis, side, f);
  }

  /// The surface elements of all walls, in face order (the ids hits are logged with).
  [[nodiscard]] std::vector<SurfaceSampler::Element> surface_elements() const {
    std::vector<SurfaceSampler::Element> out;
    for (int a = 0; a < 3; ++a)
      for (int sd = 0; sd < 2; ++sd) {
        const FaceSpec& f = faces_[static_cast<std::size_t>(2 * a + sd)];
        if (f.kind != Kind::wall) continue;
        Vec3 normal = Vec3::Zero(), tangent = Vec3::Zero();
        normal[a] = sd == 0 ? 1.0 : -1.0;
        tangent[f.bin_axis] = 1.0;
        const double lo = box_.lower[f.bin_axis], width = (box_.upper[f.bin_axis] - lo) / f.bins;
        const int other = 3 - a - f.bin_axis;
        for (int b = 0; b < f.bins; ++b) {
          // Centre and extent in grid coordinates ((x, r, 0) on an axisymmetric grid, where
          // lo = 0 along r, so a ring's centre radius is bitwise the grid's cell_radius).
          Box extent;
          extent.lower[a] = extent.upper[a] = sd == 0 ? box_.lower[a] : box_.upper[a];
          extent.lower[f.bin_axis] = lo + b * width;
          extent.upper[f.bin_axis] = lo + (b + 1) * width;
          extent.lower[other] = box_.lower[other];
          extent.upper[other] = box_.upper[other];
          Vec3 centre = 0.5 * (extent.lower + extent.upper);
          centre[f.bin_axis] = lo + (b + 0.5) * width;
          double area;
          if (axisymmetric_ && a == 0) {
            const double r0 = b * width, r1 = r0 + width;
            area = std::numbers::pi * (r1 * r1 - r0 * r0);
          } else if (axisymmetric_) {
            area = 2.0 * std::numbers::pi * box_.upper[1] * width;
          } else {
            area = width * (box_.upper[other] - box_.lower[other]);
          }
          out.push_back({area, normal, tangent, centre, extent});
        }
      }
    return out;
  }
  [[nodiscard]] std::size_t element_count() const noexcept { return elements_; }

  [[nodiscard]] bool apply(MoveContext& m) const {
    double* x = m.x;
    double* v = m.v;
    double t_left = m.flight_time;
    const int axes = axisymmetric_ || planar_ ? 2 : 3;
    for (int iter = 0; iter < 1000; ++iter) {
      int best = -1;
      double best_t = 0.0;
      for (int a = 0; a < axes; ++a)
        for (int sd = 0; sd < 2; ++sd) {
          const FaceSpec& f = faces_[static_cast<std::size_t>(2 * a + sd)];
          if (f.kind == Kind::open) continue;
          if (axisymmetric_ && a == 1) {
            if (sd == 0 || x[1] <= box_.upper[1]) continue;
            const double big_r = box_.upper[1], r = x[1], g2 = v[1] * v[1] + v[2] * v[2];
            const double disc = std::max(0.0, r * r * v[1] * v[1] - g2 * (r * r - big_r * big_r));
            const double tb = std::min((r * r - big_r * big_r) / (r * v[1] + std::sqrt(disc)), t_left);
            if (tb > best_t || best < 0) {
              best = 3;
              best_t = tb;
            }
            continue;
          }
          const double plane = sd == 0 ? box_.lower[a] : box_.upper[a];
          const bool crossed = sd == 0 ? (x[a] < plane && v[a] < 0.0) : (x[a] > plane && v[a] > 0.0);
          if (!crossed) continue;
          const double tb = std::min((x[a] - plane) / v[a], t_left);  // time since the crossing
          if (tb > best_t || best < 0) {
            best = 2 * a + sd;
            best_t = tb;
          }
        }
      if (best < 0) break;
      const FaceSpec& f = faces_[static_cast<std::size_t>(best)];
      const int a = best / 2;
      if (f.kind == Kind::vacuum) return leave(m, best);
      // Back up to the impact point (a 3D line; z stays for a planar grid).
      double p[3] = {x[0] - v[0] * best_t, x[1] - v[1] * best_t, planar_ ? x[2] : x[2] - v[2] * best_t};
      if (axisymmetric_ && a == 1) {
        rotate_to_meridian(p, v);  // impact frame: the normal is -r
        p[1] = box_.upper[1];
      } else {
        p[a] = best % 2 == 0 ? box_.lower[a] : box_.upper[a];
      }
      if (f.kind == Kind::specular) {
        v[a] = -v[a];
      } else {
        WallHit hit{Vec3(v[0], v[1], v[2]), m.internal_energy(), m.mass,         m.rotational_dof,
                    Vec3::Zero(),           f.temperature,       f.wall_velocity};
        hit.normal[a] = best % 2 == 0 ? 1.0 : -1.0;
        const Vec3 v_in = hit.velocity;
        const double e_in = hit.rotational_energy;
        model_.reflect(hit, m.rng());
        for (int d = 0; d < 3; ++d) v[d] = hit.velocity[d];
        if (m.rotational_energy) *m.rotational_energy = hit.rotational_energy;
        log_hit(m, f, p, v_in, hit.velocity, e_in, hit.rotational_energy);
      }
      for (int d = 0; d < (planar_ ? 2 : 3); ++d) x[d] = p[d] + v[d] * best_t;
      if (axisymmetric_) rotate_to_meridian(x, v);
      t_left = best_t;
    }
    return true;
  }

  [[nodiscard]] const FaceSpec& face(int axis, Side side) const {
    require_index("face axis", static_cast<std::size_t>(axis), 3);
    return faces_[static_cast<std::size_t>(face_id(axis, side))];
  }
  [[nodiscard]] const W& model() const noexcept { return model_; }

 private:
  BoxWalls& set(int axis, Side side, FaceSpec f) {
    require_in_range("face axis", axis, 0, axisymmetric_ || planar_ ? 1 : 2);
    require(!(axisymmetric_ && axis == 1 && side == Side::lower), "axisymmetric grids: the axis is not a face");
    faces_[static_cast<std::size_t>(face_id(axis, side))] = f;
    // Renumber the surface elements in face order.
    elements_ = 0;
    for (auto& g : faces_)
      if (g.kind == Kind::wall) {
        g.first_element = static_cast<std::uint32_t>(elements_);
        elements_ += static_cast<std::size_t>(g.bins);
      }
    return *this;
  }
  bool leave(MoveContext& m, int face) const {
    m.events->exits.push_back({m.molecule, face, m.mass, m.energy(), m.weight});
    return false;
  }
  void log_hit(MoveContext& m, const FaceSpec& f, const double* p, Vec3 v_in, Vec3 v_out, double e_in,
               double e_out) const {
    double coord;
    if (axisymmetric_) {
      // Express the velocities in the meridian frame of the impact point (radial, azimuthal).
      const double r = std::hypot(p[1], p[2]);
      if (r > 0.0) {
        const double c = p[1] / r, s = p[2] / r;
        rotate_into_meridian(c, s, v_in[1], v_in[2]);
        rotate_into_meridian(c, s, v_out[1], v_out[2]);
      }
      coord = f.bin_axis == 1 ? r : p[0];
    } else {
      coord = p[f.bin_axis];
    }
    const double lo = box_.lower[f.bin_axis], extent = box_.upper[f.bin_axis] - lo, width = extent / f.bins;
    // An impact point beyond the box along the bin axis crossed a face another policy
    // handles after this one: a periodic face (BoxBoundary), so the hit belongs to its image.
    if (!axisymmetric_ && (coord < lo || coord >= lo + extent))
      coord = lo + extent * (((coord - lo) / extent) - std::floor((coord - lo) / extent));
    const int b = std::clamp(static_cast<int>((coord - lo) / width), 0, f.bins - 1);
    m.events->hits.add({m.molecule, m.element_offset + f.first_element + static_cast<std::uint32_t>(b), m.mass, v_in,
                        v_out, e_in, e_out, m.weight});
  }

  Box box_;
  W model_;
  bool axisymmetric_ = false, planar_ = false;
  std::array<FaceSpec, 6> faces_{};
  std::size_t elements_ = 0;
};

static_assert(MoleculeBoundary<BoxWalls<Diffuse>>);

/// A uniform inflow through a whole face of a Cartesian grid's box (3D, or 2D planar with
/// its depth), into the domain. Pair it with a vacuum (or open) face of BoxWalls on the
/// same face so that molecules flying back out leave there.
template <GasGrid G>
[[nodiscard]] FaceInflow face_inflow(const G& grid, int axis, Side side, const InflowState& state, double mass) {
  static_assert(!detail::grid_is_axisymmetric<G>(),
                "on an axisymmetric grid an end face is a DiskInflow (inner_radius for a ring band)");
  require_in_range("face axis", axis, 0, G::dimension - 1);
  Box rect = grid.bounds();
  const double plane = side == Side::lower ? rect.lower[axis] : rect.upper[axis];
  rect.lower[axis] = rect.upper[axis] = plane;
  Vec3 normal = Vec3::Zero();
  normal[axis] = side == Side::lower ? 1.0 : -1.0;
  return FaceInflow(rect, normal, state, mass);
}

}  // namespace regolith::gas
