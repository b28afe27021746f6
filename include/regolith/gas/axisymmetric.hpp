// 2D axisymmetric DSMC geometry (Bird 1994, sections 12.2-12.3; the plume stage of
// Bajpai et al. 2024, II H, is simulated on an axisymmetric plane).
//
// Coordinates: x is the axial coordinate, y the radius r >= 0; molecules keep three
// velocity components (axial, radial, azimuthal). A move is a straight 3D flight from
// (x, r, 0) followed by a rotation about the axis back into the (x, r) plane, which
// rotates the velocity with it: exact, so radius and angular momentum r v_theta follow the
// 3D straight line.
// Cells are annuli of volume pi (r1^2 - r0^2) dx. Radial weighting (Bird 12.3): the weight
// of a molecule is F_N w(r) with w = max(r_c / r_ref, w_min) at the cell centre, so cells
// far from the axis are not crowded and cells near it are not starved; a molecule moving
// from a cell of weight w1 into one of weight w2 is cloned (w1 > w2) or removed (w1 < w2)
// with probability |w1/w2 - 1| (fractional part), which keeps the expected number of real
// molecules unchanged.
//
// The meridian frame of a 3D point (x, y, z) with r = hypot(y, z) and azimuth phi
// (cos phi = y / r, sin phi = z / r) has the unit vectors e_x, e_r = (0, cos, sin) and
// e_phi = (0, -sin, cos), right-handed (e_x x e_r = e_phi). Vector components map as
//   (v_x, v_r, v_phi) = (v_x, cos v_y + sin v_z, -sin v_y + cos v_z)   (to_meridian_frame)
//   (v_x, v_y, v_z)   = (v_x, cos v_r - sin v_phi, sin v_r + cos v_phi) (from_meridian_frame).
// On the axis (r = 0) the azimuth is undefined; the convention is phi = 0 (cos 1, sin 0):
// the frame is the identity there, as the move and the walls have always treated it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"
#include "regolith/gas/grid.hpp"

namespace regolith::gas {

/// Rotates the (y, z) components of a vector by the azimuth (cos c, sin s) into the
/// (radial, azimuthal) components, in place. The one copy of the meridian rotation: the
/// move, the walls and the frame maps all call it.
inline void rotate_into_meridian(double c, double s, double& vy, double& vz) noexcept {
  const double vr = c * vy + s * vz;
  const double vt = -s * vy + c * vz;
  vy = vr;
  vz = vt;
}

/// (cos phi, sin phi) of the azimuth of (y, z) about the x axis; (1, 0) on the axis.
struct Azimuth {
  double cos = 1.0, sin = 0.0;
};
[[nodiscard]] inline Azimuth azimuth_of(double y, double z) noexcept {
  const double r = std::hypot(y, z);
  if (r > 0.0) return {y / r, z / r};
  return {};
}

/// A 3D vector at a 3D point expressed in the point's meridian frame: (axial, radial,
/// azimuthal). Only the vector is rotated; the point gives the azimuth.
[[nodiscard]] inline Vec3 to_meridian_frame(const Vec3& point, const Vec3& v) noexcept {
  const Azimuth a = azimuth_of(point[1], point[2]);
  double vy = v[1], vz = v[2];
  rotate_into_meridian(a.cos, a.sin, vy, vz);
  return {v[0], vy, vz};
}
/// A vector given in the meridian frame (axial, radial, azimuthal) of a 3D point, in 3D
/// Cartesian components (the inverse of to_meridian_frame).
[[nodiscard]] inline Vec3 from_meridian_frame(const Vec3& point, const Vec3& v) noexcept {
  const Azimuth a = azimuth_of(point[1], point[2]);
  double vy = v[1], vz = v[2];
  rotate_into_meridian(a.cos, -a.sin, vy, vz);  // the rotation by -phi
  return {v[0], vy, vz};
}
/// The meridian-plane coordinates (x, r, 0) of a 3D point.
[[nodiscard]] inline Vec3 to_meridian_point(const Vec3& point) noexcept {
  return {point[0], std::hypot(point[1], point[2]), 0.0};
}

/// Straight flight for time dt from (x[0], x[1] = r, 0) with velocity v (axial, radial,
/// azimuthal), then rotation back into the (x, r) plane. x[2] stays 0.
inline void axisymmetric_move(double* x, double* v, double dt) noexcept {
  x[0] += v[0] * dt;
  const double y = x[1] + v[1] * dt;
  const double z = v[2] * dt;
  const double r = std::sqrt(y * y + z * z);
  if (r > 0.0) rotate_into_meridian(y / r, z / r, v[1], v[2]);  // by the azimuth travelled
  x[1] = r;
  x[2] = 0.0;
}

/// Rotates a 3D point (x, y, z) and its velocity about the x axis into the (x, r) plane.
inline void rotate_to_meridian(double* x, double* v) noexcept {
  const double r = std::hypot(x[1], x[2]);
  if (r > 0.0) rotate_into_meridian(x[1] / r, x[2] / r, v[1], v[2]);
  x[1] = r;
  x[2] = 0.0;
}

/// Uniform grid in (x, r): nx axial by nr radial cells on [x0, x1] x [0, r_max].
class AxisymmetricGrid {
 public:
  static constexpr int dimension = 2;
  static constexpr bool axisymmetric = true;

  /// radial_weighting: use w(r) = max(r_c / r_ref, w_min) with r_ref = r_max (1 = no weighting).
  AxisymmetricGrid(double x0, double x1, double r_max, std::array<int, 2> cells, bool radial_weighting = false,
                   double min_weight = 0.0)
      : x0_(require_finite("x0", x0)),
        x1_(x1),
        r_max_(require_positive("r_max", r_max)),
        n_(cells),
        weighting_(radial_weighting) {
    require_greater("x1 (must exceed x0)", x1, x0);
    require_count("axisymmetric grid cells along x", cells[0], 1, 1 << 20);
    require_count("axisymmetric grid cells along r", cells[1], 1, 1 << 20);
    // 64-bit product, limited to what the int products of cell_count()/cell_of() hold.
    checked_product("axisymmetric grid cell count", {cells[0], cells[1]}, std::numeric_limits<int>::max());
    require_non_negative("min_weight", min_weight);
    hx_ = (x1 - x0) / cells[0];
    hr_ = r_max / cells[1];
    inv_hx_ = 1.0 / hx_;
    inv_hr_ = 1.0 / hr_;
    // Default floor: the weight of the first ring, so no cell has weight below it.
    w_min_ = min_weight > 0.0 ? min_weight : 0.5 / cells[1];
  }

  [[nodiscard]] std::uint32_t cell_count() const noexcept { return static_cast<std::uint32_t>(n_[0] * n_[1]); }
  [[nodiscard]] const std::array<int, 2>& cells() const noexcept { return n_; }
  /// The cell of a meridian-plane point (x, r), CLAMPED into the grid: the move loop's
  /// lookup (molecules are already in the (x, r) plane); see find_cell for 3D points.
  [[nodiscard]] std::uint32_t cell_of(double x, double r, double /*z*/) const noexcept {
    const int i = std::min(static_cast<int>(std::max((x - x0_) * inv_hx_, 0.0)), n_[0] - 1);
    const int j = std::min(static_cast<int>(std::max(r * inv_hr_, 0.0)), n_[1] - 1);
    return static_cast<std::uint32_t>(i + n_[0] * j);
  }
  /// Whether a 3D point lies in the closed cylinder x0 <= x <= x1, hypot(y, z) <= r_max
  /// (x is the axis; a NaN coordinate: no).
  [[nodiscard]] bool contains(const Vec3& p) const noexcept {
    const double r = std::hypot(p[1], p[2]);
    return p[0] >= x0_ && p[0] <= x1_ && r <= r_max_;
  }
  /// The cell (annulus) holding a 3D point, r = hypot(y, z), or nullopt outside the closed
  /// cylinder (never clamped). Points on the axis are in the first ring.
  [[nodiscard]] std::optional<std::uint32_t> find_cell(const Vec3& p) const noexcept {
    const int i = detail::axis_index(p[0], x0_, x1_, inv_hx_, n_[0]);
    const int j = detail::axis_index(std::hypot(p[1], p[2]), 0.0, r_max_, inv_hr_, n_[1]);
    if (i < 0 || j < 0) return std::nullopt;
    return static_cast<std::uint32_t>(i + n_[0] * j);
  }
  [[nodiscard]] int axial_index(std::uint32_t c) const noexcept {
    return static_cast<int>(c % static_cast<std::uint32_t>(n_[0]));
  }
  [[nodiscard]] int radial_index(std::uint32_t c) const noexcept {
    return static_cast<int>(c / static_cast<std::uint32_t>(n_[0]));
  }
  /// Annulus volume pi (r1^2 - r0^2) dx [m^3].
  [[nodiscard]] double cell_volume(std::uint32_t c) const noexcept {
    const int j = radial_index(c);
    const double r0 = j * hr_, r1 = r0 + hr_;
    return std::numbers::pi * (r1 * r1 - r0 * r0) * hx_;
  }
  /// Radius of the cell centre [m].
  [[nodiscard]] double cell_radius(std::uint32_t c) const noexcept { return (radial_index(c) + 0.5) * hr_; }
  [[nodiscard]] double cell_axial(std::uint32_t c) const noexcept { return x0_ + (axial_index(c) + 0.5) * hx_; }
  /// Relative weight w of the cell's molecules (1 without radial weighting).
  [[nodiscard]] double weight_factor(std::uint32_t c) const noexcept {
    return weighting_ ? std::max(cell_radius(c) / r_max_, w_min_) : 1.0;
  }
  [[nodiscard]] bool radial_weighting() const noexcept { return weighting_; }
  /// The floor w_min of the radial weight (as constructed, or the default 0.5 / nr).
  [[nodiscard]] double min_weight() const noexcept { return w_min_; }
  /// A position uniform in the annulus volume: x uniform, r with pdf ~ r.
  [[nodiscard]] Vec3 sample_in_cell(std::uint32_t c, Rng& rng) const noexcept {
    const int i = axial_index(c), j = radial_index(c);
    const double r0 = j * hr_, r1 = r0 + hr_;
    const double r = std::sqrt(r0 * r0 + (r1 * r1 - r0 * r0) * rng.uniform());
    return {x0_ + (i + rng.uniform()) * hx_, r, 0.0};
  }
  /// The cell's (x, r) rectangle: lower = (x0, r0, 0), upper = (x1, r1, 0) (not a volume).
  [[nodiscard]] Box cell_box(std::uint32_t c) const noexcept {
    const double xa = x0_ + axial_index(c) * hx_, ra = radial_index(c) * hr_;
    return {Vec3(xa, ra, 0.0), Vec3(xa + hx_, ra + hr_, 0.0)};
  }
  /// The (x, r) rectangle of the grid (z extent zero).
  [[nodiscard]] Box bounds() const noexcept { return {Vec3(x0_, 0.0, 0.0), Vec3(x1_, r_max_, 0.0)}; }
  [[nodiscard]] std::uint32_t neighbour_stride() const noexcept { return static_cast<std::uint32_t>(n_[0]); }
  [[nodiscard]] double x_min() const noexcept { return x0_; }
  [[nodiscard]] double x_max() const noexcept { return x1_; }
  [[nodiscard]] double r_max() const noexcept { return r_max_; }
  [[nodiscard]] double axial_spacing() const noexcept { return hx_; }
  /// The cell edges along x (nx + 1 of them) and r (nr + 1) [m], as GradedAxisymmetricGrid
  /// gives them, so that writers take either grid.
  [[nodiscard]] std::vector<double> axial_edges() const {
    std::vector<double> e(static_cast<std::size_t>(n_[0]) + 1);
    for (std::size_t i = 0; i < e.size(); ++i) e[i] = x0_ + static_cast<double>(i) * hx_;
    return e;
  }
  [[nodiscard]] std::vector<double> radial_edges() const {
    std::vector<double> e(static_cast<std::size_t>(n_[1]) + 1);
    for (std::size_t j = 0; j < e.size(); ++j) e[j] = static_cast<double>(j) * hr_;
    return e;
  }
  [[nodiscard]] double radial_spacing() const noexcept { return hr_; }

  /// Copies to make of a molecule that moved from a cell of weight w_from into one of
  /// weight w_to (0: remove it; 1: keep; 2+: keep and clone), drawn so the expectation is
  /// w_from / w_to.
  [[nodiscard]] static int weighting_copies(double w_from, double w_to, Rng& rng) noexcept {
    const double ratio = w_from / w_to;
    const auto whole = static_cast<int>(ratio);
    return whole + (rng.uniform() < ratio - whole ? 1 : 0);
  }

 private:
  double x0_, x1_, r_max_;
  std::array<int, 2> n_;
  bool weighting_;
  double hx_ = 0, hr_ = 0, inv_hx_ = 0, inv_hr_ = 0, w_min_ = 0;
};

static_assert(GasGrid<AxisymmetricGrid>);

}  // namespace regolith::gas
