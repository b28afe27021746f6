// Field probes: the value of a per-cell field (time averages from the Sampler, or a
// GasField column) at a point, and at a height above a surface element's centre - what an
// erosion model reads (Bajpai et al. 2024, section II H and Figs. 10-12: the
// surface pressure and shear per element, and the dynamic pressure rho U^2 / 2 a little
// above the ground).
//
// Interpolation is multilinear between cell centres (bilinear on the 2D grids, trilinear
// on CartesianGrid3): along each axis with centres c_i, a coordinate s with
// c_i <= s < c_{i+1} gets (1 - t) f_i + t f_{i+1}, t = (s - c_i) / (c_{i+1} - c_i). A point
// exactly on a centre line takes that line's values alone (weight 0 terms are not formed,
// so an empty neighbour's NaN does not leak in). Near the edges: inside the half cell
// between the last centre and a face of the grid, and between the axis and the first
// ring's centre (r < dr / 2), the value is constant along that axis (the nearest centre's;
// for a scalar on the axisymmetric grid, even in r, this is first-order accurate; a
// radial velocity component, odd in r, is not forced to 0 on the axis). A point outside
// the grid (grid.contains false) gives nullopt.
//
// On a GradedAxisymmetricGrid the centres are those of its graded axes (found by binary
// search), the same rules otherwise.
//
// Points are 3D points; on the axisymmetric grid r = hypot(y, z), so a meridian-plane point
// (x, r, 0), such as a surface element's centre, is a 3D point too.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/gas/axisymmetric.hpp"
#include "regolith/gas/gas_view.hpp"
#include "regolith/gas/graded_grid.hpp"
#include "regolith/gas/grid.hpp"
#include "regolith/gas/sampling.hpp"
#include "regolith/gas/surface_sampling.hpp"

namespace regolith::gas {

namespace detail {
/// Bracket of s between the centres lo + (i + 1/2) h of n cells: (i, t) with the value
/// (1 - t) f_i + t f_{i+1}; t = 0 (and i at the end) outside the first / last centre.
struct Bracket {
  int i = 0;
  double t = 0.0;
};
[[nodiscard]] inline Bracket bracket(double s, double lo, double h, int n) noexcept {
  auto centre = [&](int i) { return lo + (i + 0.5) * h; };
  if (n == 1 || s <= centre(0)) return {0, 0.0};
  if (s >= centre(n - 1)) return {n - 1, 0.0};
  int i = std::clamp(static_cast<int>(std::floor((s - lo) / h - 0.5)), 0, n - 2);
  if (s < centre(i) && i > 0) --i;  // round-off in the floor
  if (s >= centre(i + 1) && i < n - 2) ++i;
  return {i, (s - centre(i)) / (centre(i + 1) - centre(i))};
}
/// Bracket of s between the cell centres of a graded axis (binary search; as bracket above).
[[nodiscard]] inline Bracket bracket_centres(double s, const std::vector<double>& centres) noexcept {
  const int n = static_cast<int>(centres.size());
  if (n == 1 || s <= centres.front()) return {0, 0.0};
  if (s >= centres.back()) return {n - 1, 0.0};
  const int i =
      std::clamp(static_cast<int>(std::upper_bound(centres.begin(), centres.end(), s) - centres.begin()) - 1, 0, n - 2);
  const auto k = static_cast<std::size_t>(i);
  return {i, (s - centres[k]) / (centres[k + 1] - centres[k])};
}
/// Axis layout of a grid: per probed axis the coordinate, lower bound, spacing and cells,
/// and the index stride; on a graded grid the cell centres of each axis instead of lo, h.
struct ProbeAxes {
  int count = 0;
  std::array<double, 3> s{}, lo{}, h{};
  std::array<int, 3> n{}, stride{};
  std::array<const std::vector<double>*, 3> centres{};
};
inline ProbeAxes probe_axes(const CartesianGrid3& g, const Vec3& p) noexcept {
  ProbeAxes a;
  a.count = 3;
  const Box b = g.bounds();
  for (int d = 0; d < 3; ++d) {
    const auto k = static_cast<std::size_t>(d);
    a.s[k] = p[d], a.lo[k] = b.lower[d], a.h[k] = g.spacing()[d], a.n[k] = g.cells()[k];
  }
  a.stride = {1, a.n[0], a.n[0] * a.n[1]};
  return a;
}
inline ProbeAxes probe_axes(const CartesianGrid2& g, const Vec3& p) noexcept {
  ProbeAxes a;
  a.count = 2;
  const Box b = g.bounds();
  for (int d = 0; d < 2; ++d) {
    const auto k = static_cast<std::size_t>(d);
    a.s[k] = p[d], a.lo[k] = b.lower[d], a.h[k] = g.spacing()[d], a.n[k] = g.cells()[k];
  }
  a.stride = {1, a.n[0], 0};
  return a;
}
inline ProbeAxes probe_axes(const AxisymmetricGrid& g, const Vec3& p) noexcept {
  ProbeAxes a;
  a.count = 2;
  a.s = {p[0], std::hypot(p[1], p[2]), 0.0};
  a.lo = {g.x_min(), 0.0, 0.0};
  a.h = {g.axial_spacing(), g.radial_spacing(), 0.0};
  a.n = {g.cells()[0], g.cells()[1], 1};
  a.stride = {1, a.n[0], 0};
  return a;
}
inline ProbeAxes probe_axes(const GradedAxisymmetricGrid& g, const Vec3& p) noexcept {
  ProbeAxes a;
  a.count = 2;
  a.s = {p[0], std::hypot(p[1], p[2]), 0.0};
  a.n = {g.cells()[0], g.cells()[1], 1};
  a.stride = {1, a.n[0], 0};
  a.centres = {&g.axial_centres(), &g.radial_centres(), nullptr};
  return a;
}
/// Multilinear value along axes [0, axis) at a base index, the higher axes fixed.
inline double lerp_axes(std::span<const double> f, const ProbeAxes& a, const std::array<Bracket, 3>& br, int axis,
                        std::size_t base) noexcept {
  if (axis < 0) return f[base];
  const auto k = static_cast<std::size_t>(axis);
  const std::size_t at = base + static_cast<std::size_t>(br[k].i * a.stride[k]);
  const double f0 = lerp_axes(f, a, br, axis - 1, at);
  if (br[k].t == 0.0) return f0;
  const double f1 = lerp_axes(f, a, br, axis - 1, at + static_cast<std::size_t>(a.stride[k]));
  return (1 - br[k].t) * f0 + br[k].t * f1;
}
}  // namespace detail

/// A per-cell field (one value per cell, in cell order) at a 3D point, interpolated between
/// cell centres; nullopt outside the grid. See the header comment for the edges and the axis.
template <LocatingGrid G>
[[nodiscard]] std::optional<double> probe(const G& grid, std::span<const double> field, const Vec3& point) {
  require(field.size() == grid.cell_count(), "probe: the field must hold one value per cell (" +
                                                 std::to_string(grid.cell_count()) + "), got " +
                                                 std::to_string(field.size()));
  if (!grid.contains(point)) return std::nullopt;
  const detail::ProbeAxes a = detail::probe_axes(grid, point);
  std::array<detail::Bracket, 3> br{};
  for (int d = 0; d < a.count; ++d) {
    const auto k = static_cast<std::size_t>(d);
    br[k] = a.centres[k] ? detail::bracket_centres(a.s[k], *a.centres[k])
                         : detail::bracket(a.s[k], a.lo[k], a.h[k], a.n[k]);
  }
  return detail::lerp_axes(field, a, br, a.count - 1, 0);
}

/// The point `height` [m] above a surface element's centre, along its normal into the gas.
[[nodiscard]] inline Vec3 point_above(const SurfaceSampler::Element& element, double height) noexcept {
  return element.centre + height * element.normal;
}

/// A per-cell field at `height` [m] above a surface element's centre (along its normal);
/// nullopt if that point is outside the grid.
template <LocatingGrid G>
[[nodiscard]] std::optional<double> probe_above(const G& grid, std::span<const double> field,
                                                const SurfaceSampler::Element& element, double height) {
  require_finite("probe height above the element [m]", height);
  return probe(grid, field, point_above(element, height));
}

/// One time-averaged field of every cell from a sampler (e.g. &CellFields::dynamic_pressure),
/// with empty cells (NaN) replaced by `empty` so a probe next to them stays finite.
[[nodiscard]] inline std::vector<double> sampled_field(const Sampler& sampler, double CellFields::*member,
                                                       double empty = 0.0) {
  std::vector<double> out(sampler.cell_count());
  for (std::size_t c = 0; c < out.size(); ++c) {
    const double v = sampler.mean(c).*member;
    out[c] = std::isfinite(v) ? v : empty;
  }
  return out;
}

}  // namespace regolith::gas
