// Uniform Cartesian DSMC grids, 3D and 2D planar (Bajpai et al. 2024, section II A:
// the cell is the collision partner domain and the sampling volume). A grid is a policy
// satisfying GasGrid; the 2D axisymmetric grid (axisymmetric.hpp) is another.
//
// Two ways from a point to a cell: cell_of(x, y, z) clamps into the grid (the move loop's
// lookup for molecules that the boundaries have already kept inside; round-off just past a
// face lands in the edge cell), and find_cell(point) answers "no cell" for a point outside
// the closed box, for callers (grains, probes) whose points may lie anywhere. Cells are
// half-open [lo, hi) along each axis except that the grid's upper faces belong to the last
// cells, so every point of the closed box has exactly one cell.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::gas {

/// Axis-aligned box [lower, upper] [m].
struct Box {
  Vec3 lower = Vec3::Zero();
  Vec3 upper = Vec3::Zero();
  [[nodiscard]] double volume() const noexcept { return (upper - lower).cwiseMax(0.0).prod(); }
  [[nodiscard]] Box intersection(const Box& o) const noexcept {
    return {lower.cwiseMax(o.lower), upper.cwiseMin(o.upper)};
  }
};

/// What the stepper asks of a grid.
template <class G>
concept GasGrid = requires(const G g, double x, double y, double z, std::uint32_t c) {
  { G::dimension } -> std::convertible_to<int>;
  { g.cell_count() } -> std::convertible_to<std::uint32_t>;
  { g.cell_of(x, y, z) } -> std::same_as<std::uint32_t>;  // clamped into the grid (the move loop)
  { g.cell_volume(c) } -> std::convertible_to<double>;    // [m^3]
  { g.cell_box(c) } -> std::convertible_to<Box>;          // for loading molecules
  { g.bounds() } -> std::convertible_to<Box>;
};

namespace detail {
/// Whether G is an axisymmetric grid (declares axisymmetric = true).
template <class G>
constexpr bool is_axisymmetric_grid() {
  if constexpr (requires { G::axisymmetric; })
    return G::axisymmetric;
  else
    return false;
}
/// Index of a coordinate along one uniform axis of n cells from lo with 1/h = inv_h, or -1
/// outside [lo, hi] (NaN is outside); hi itself belongs to the last cell.
[[nodiscard]] inline int axis_index(double s, double lo, double hi, double inv_h, int n) noexcept {
  if (!(s >= lo && s <= hi)) return -1;
  return std::min(static_cast<int>((s - lo) * inv_h), n - 1);
}
inline void check_grid(const Vec3& lower, const Vec3& upper, const std::array<int, 3>& n, int dim) {
  for (int d = 0; d < dim; ++d) {
    require_finite("grid lower bound", lower[d]);
    require_finite("grid upper bound", upper[d]);
    require_greater("grid upper bound (must exceed the lower bound " + std::to_string(lower[d]) + ")", upper[d],
                    lower[d]);
    require_in_range("grid cells along an axis", n[static_cast<std::size_t>(d)], 1, 1 << 20);
  }
  // 64-bit product, limited to what the int products of cell_count()/cell_of() hold.
  checked_product("grid cell count", {n[0], n[1], n[2]}, std::numeric_limits<int>::max());
}
}  // namespace detail

/// Uniform Cartesian grid in 3D: nx * ny * nz cells, x fastest.
class CartesianGrid3 {
 public:
  static constexpr int dimension = 3;
  CartesianGrid3(const Vec3& lower, const Vec3& upper, std::array<int, 3> cells)
      : lower_(lower), upper_(upper), n_(cells) {
    detail::check_grid(lower, upper, cells, 3);
    for (int d = 0; d < 3; ++d) {
      h_[d] = (upper[d] - lower[d]) / n_[static_cast<std::size_t>(d)];
      inv_h_[d] = 1.0 / h_[d];
    }
  }
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return static_cast<std::uint32_t>(n_[0] * n_[1] * n_[2]); }
  [[nodiscard]] const std::array<int, 3>& cells() const noexcept { return n_; }
  [[nodiscard]] Vec3 spacing() const noexcept { return h_; }
  [[nodiscard]] Box bounds() const noexcept { return {lower_, upper_}; }
  /// The cell of (x, y, z), CLAMPED into the grid: a point outside lands in the nearest
  /// edge cell. For the move loop only (molecules the boundaries keep inside); use
  /// find_cell for points that may lie outside.
  [[nodiscard]] std::uint32_t cell_of(double x, double y, double z) const noexcept {
    const int i = clamp_index((x - lower_[0]) * inv_h_[0], n_[0]);
    const int j = clamp_index((y - lower_[1]) * inv_h_[1], n_[1]);
    const int k = clamp_index((z - lower_[2]) * inv_h_[2], n_[2]);
    return static_cast<std::uint32_t>(i + n_[0] * (j + n_[1] * k));
  }
  /// Whether the point lies in the closed box [lower, upper] (a NaN coordinate: no).
  [[nodiscard]] bool contains(const Vec3& p) const noexcept {
    for (int d = 0; d < 3; ++d)
      if (!(p[d] >= lower_[d] && p[d] <= upper_[d])) return false;
    return true;
  }
  /// The cell holding the point, or nullopt outside the closed box (never clamped).
  [[nodiscard]] std::optional<std::uint32_t> find_cell(const Vec3& p) const noexcept {
    int idx[3];
    for (int d = 0; d < 3; ++d) {
      idx[d] = detail::axis_index(p[d], lower_[d], upper_[d], inv_h_[d], n_[static_cast<std::size_t>(d)]);
      if (idx[d] < 0) return std::nullopt;
    }
    return static_cast<std::uint32_t>(idx[0] + n_[0] * (idx[1] + n_[1] * idx[2]));
  }
  [[nodiscard]] double cell_volume(std::uint32_t) const noexcept { return h_[0] * h_[1] * h_[2]; }
  /// Largest index distance between face neighbours (guides the sort's blocking).
  [[nodiscard]] std::uint32_t neighbour_stride() const noexcept { return static_cast<std::uint32_t>(n_[0] * n_[1]); }
  [[nodiscard]] std::array<int, 3> ijk(std::uint32_t c) const noexcept {
    const int i = static_cast<int>(c % static_cast<std::uint32_t>(n_[0]));
    const auto r = c / static_cast<std::uint32_t>(n_[0]);
    return {i, static_cast<int>(r % static_cast<std::uint32_t>(n_[1])),
            static_cast<int>(r / static_cast<std::uint32_t>(n_[1]))};
  }
  [[nodiscard]] Box cell_box(std::uint32_t c) const noexcept {
    const auto [i, j, k] = ijk(c);
    const Vec3 lo = lower_ + Vec3(i * h_[0], j * h_[1], k * h_[2]);
    return {lo, lo + h_};
  }
  [[nodiscard]] Vec3 cell_center(std::uint32_t c) const noexcept {
    const Box b = cell_box(c);
    return 0.5 * (b.lower + b.upper);
  }

 private:
  static int clamp_index(double s, int n) noexcept {
    // Truncation is floor for s >= 0; s < 0 (only round-off after the boundaries) -> 0.
    const int i = static_cast<int>(std::max(s, 0.0));
    return std::min(i, n - 1);
  }
  Vec3 lower_, upper_, h_, inv_h_;
  std::array<int, 3> n_;
};

/// Uniform Cartesian grid in the (x, y) plane; the flow is uniform in z and a cell has
/// the given depth [m] in z (volume dx * dy * depth). Molecules keep three velocity
/// components, but their z position is not advanced.
class CartesianGrid2 {
 public:
  static constexpr int dimension = 2;
  CartesianGrid2(const Vec2& lower, const Vec2& upper, std::array<int, 2> cells, double depth = 1.0)
      : lower_(lower), upper_(upper), n_(cells), depth_(depth) {
    detail::check_grid(Vec3(lower[0], lower[1], 0), Vec3(upper[0], upper[1], depth), {cells[0], cells[1], 1}, 2);
    require_positive("depth of a 2D planar grid [m]", depth);
    for (int d = 0; d < 2; ++d) {
      h_[d] = (upper[d] - lower[d]) / n_[static_cast<std::size_t>(d)];
      inv_h_[d] = 1.0 / h_[d];
    }
  }
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return static_cast<std::uint32_t>(n_[0] * n_[1]); }
  [[nodiscard]] const std::array<int, 2>& cells() const noexcept { return n_; }
  [[nodiscard]] Box bounds() const noexcept {
    return {Vec3(lower_[0], lower_[1], 0.0), Vec3(upper_[0], upper_[1], depth_)};
  }
  /// The cell of (x, y), CLAMPED into the grid (the move loop's lookup; see find_cell).
  [[nodiscard]] std::uint32_t cell_of(double x, double y, double) const noexcept {
    const int i = std::min(static_cast<int>(std::max((x - lower_[0]) * inv_h_[0], 0.0)), n_[0] - 1);
    const int j = std::min(static_cast<int>(std::max((y - lower_[1]) * inv_h_[1], 0.0)), n_[1] - 1);
    return static_cast<std::uint32_t>(i + n_[0] * j);
  }
  /// Whether (x, y) lies in the closed rectangle. z is not checked: the flow is uniform
  /// in z (the depth only sets the cell volumes), so any z sees the (x, y) cell's gas.
  [[nodiscard]] bool contains(const Vec3& p) const noexcept {
    return p[0] >= lower_[0] && p[0] <= upper_[0] && p[1] >= lower_[1] && p[1] <= upper_[1] && std::isfinite(p[2]);
  }
  /// The cell holding (x, y), or nullopt outside the closed rectangle (z as in contains).
  [[nodiscard]] std::optional<std::uint32_t> find_cell(const Vec3& p) const noexcept {
    if (!std::isfinite(p[2])) return std::nullopt;
    const int i = detail::axis_index(p[0], lower_[0], upper_[0], inv_h_[0], n_[0]);
    const int j = detail::axis_index(p[1], lower_[1], upper_[1], inv_h_[1], n_[1]);
    if (i < 0 || j < 0) return std::nullopt;
    return static_cast<std::uint32_t>(i + n_[0] * j);
  }
  [[nodiscard]] double depth() const noexcept { return depth_; }
  [[nodiscard]] Vec2 spacing() const noexcept { return h_; }
  [[nodiscard]] Vec3 cell_center(std::uint32_t c) const noexcept {
    const Box b = cell_box(c);
    return 0.5 * (b.lower + b.upper);
  }
  [[nodiscard]] double cell_volume(std::uint32_t) const noexcept { return h_[0] * h_[1] * depth_; }
  [[nodiscard]] std::uint32_t neighbour_stride() const noexcept { return static_cast<std::uint32_t>(n_[0]); }
  [[nodiscard]] Box cell_box(std::uint32_t c) const noexcept {
    const int i = static_cast<int>(c % static_cast<std::uint32_t>(n_[0]));
    const int j = static_cast<int>(c / static_cast<std::uint32_t>(n_[0]));
    const Vec3 lo(lower_[0] + i * h_[0], lower_[1] + j * h_[1], 0.0);
    return {lo, lo + Vec3(h_[0], h_[1], depth_)};
  }

 private:
  Vec2 lower_, upper_, h_, inv_h_;
  std::array<int, 2> n_;
  double depth_;
};

static_assert(GasGrid<CartesianGrid3>);
static_assert(GasGrid<CartesianGrid2>);

/// A gas state to load into a region: composition is the simulation's mixture.
struct GasState {
  double number_density = 0.0;                                   ///< [m^-3]
  double temperature = 0.0;                                      ///< translational temperature [K]
  Vec3 drift = Vec3::Zero();                                     ///< bulk velocity [m/s]
  std::optional<double> rotational_temperature = std::nullopt;   ///< [K]; default: temperature
  std::optional<double> vibrational_temperature = std::nullopt;  ///< [K]; default: temperature
  std::optional<Vec3> axis_temperatures = std::nullopt;          ///< per-axis translational [K] (anisotropic start)

  void validate() const {
    require_positive("number density [m^-3]", number_density);
    require_positive("temperature [K]", temperature);
    for (int d = 0; d < 3; ++d) require_finite("drift velocity [m/s]", drift[d]);
    if (rotational_temperature) require_non_negative("rotational temperature [K]", *rotational_temperature);
    if (vibrational_temperature) require_non_negative("vibrational temperature [K]", *vibrational_temperature);
    if (axis_temperatures)
      for (int d = 0; d < 3; ++d) require_positive("axis temperature [K]", (*axis_temperatures)[d]);
  }
  [[nodiscard]] double t_rot() const noexcept { return rotational_temperature.value_or(temperature); }
  [[nodiscard]] double t_vib() const noexcept { return vibrational_temperature.value_or(temperature); }
  [[nodiscard]] Vec3 t_axes() const noexcept { return axis_temperatures.value_or(Vec3::Constant(temperature)); }
};

}  // namespace regolith::gas
