// Graded (stretched rectilinear) axisymmetric DSMC grid: annular cells whose axial and
// radial widths vary, given as monotone edge vectors (Bird 1994, sections 12.2-12.3 for the
// axisymmetric cell and its radial weighting). Fine cells only at the axis, the nozzle
// lip and the ground cost less than refining the whole domain.
//
// Cell (i, j) is the annulus x_i <= x < x_{i+1}, r_j <= r < r_{j+1} (the grid's upper faces
// belong to the last cells), of volume V = pi (r_{j+1}^2 - r_j^2) (x_{i+1} - x_i), index
// i + nx j as on AxisymmetricGrid, so the move (axisymmetric_move), the walls, the views,
// the probes and the samplers see the same (x, r) geometry; only the edges differ.
//
// Cell weights (the relative weight w_c of a cell's molecules, F_N w_c real molecules each;
// clone / remove on a change of cell weight exactly as on AxisymmetricGrid, expected copies
// w1 / w2, Dsmc::move_open):
//   none    w = 1;
//   radial  w = max(r_c / r_max, w_min), Bird's radial weighting with r_c the ring's centre
//           radius (default floor: the first ring's);
//   volume  w = max(V_c / V_max, w_min): a uniform gas then gives every cell the same
//           expected molecule count n V_max / F_N, whatever its size (the cell-volume
//           weighting of SPARTA's `global weight cell volume`; default floor 0: no floor);
//   custom  any positive per-cell weights (e.g. V_c times an expected density, to even the
//           molecules of a non-uniform flow).
//
// graded_edges() builds one axis: a target size h(s) = min(coarse, h0 + k d(s)), k = g - 1,
// d the distance to the nearest refinement point: the size a geometric progression of
// ratio g reaches after covering d (m cells of h0 g^i cover h0 (g^m - 1) / (g - 1), so the
// size grows by g - 1 per unit length covered). The edges sit at equal steps (<= 1) of
// Phi(s) = int ds / h, N = ceil(Phi(upper)) cells; where h = h0 + k d, h = h0 e^(k Phi), so
// successive cells differ by the ratio e^(k Phi / N) <= e^k ~ g, and every cell is at most
// the target size at its far side. h0 = fine k / (e^k - 1) makes the cell at a refinement
// point at most fine wide.
//
// Lookups are O(1): per axis a table of bins no wider than the narrowest cell gives the cell
// at a bin's start, and at most a step or two along the edges finds the exact cell.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"
#include "regolith/gas/axisymmetric.hpp"
#include "regolith/gas/grid.hpp"

namespace regolith::gas {

/// How graded_edges refines one axis [m].
struct EdgeGrading {
  double fine_size = 0.0;         ///< cell size at each refinement location [m], > 0
  double coarse_size = 0.0;       ///< largest cell size anywhere [m], >= fine_size
  std::vector<double> refine_at;  ///< where cells are fine [m], each in [lower, upper]; empty: uniform coarse
  double growth = 1.1;            ///< size ratio of neighbouring cells away from them, in (1, 2]
};

namespace detail {
/// The cell of a coordinate on one axis of monotone edges, O(1) through a table of bins.
class EdgeLocator {
 public:
  EdgeLocator() = default;
  explicit EdgeLocator(const std::vector<double>& edges) : edges_(edges) {
    n_ = static_cast<int>(edges.size()) - 1;
    lo_ = edges.front();
    hi_ = edges.back();
    double narrowest = hi_ - lo_;
    for (int i = 0; i < n_; ++i) narrowest = std::min(narrowest, edges[std::size_t(i) + 1] - edges[std::size_t(i)]);
    // Bins no wider than the narrowest cell: a bin overlaps at most two cells. Capped so a
    // single tiny cell cannot blow the table up (the walk below stays exact, only longer).
    const double wanted = std::ceil((hi_ - lo_) / narrowest);
    bins_ = static_cast<int>(std::clamp(wanted, 1.0, static_cast<double>(1 << 18)));
    inv_bin_ = bins_ / (hi_ - lo_);
    start_.resize(static_cast<std::size_t>(bins_));
    for (int b = 0; b < bins_; ++b) {
      const double s = lo_ + b / inv_bin_;
      const auto it = std::upper_bound(edges.begin(), edges.end(), s);
      start_[std::size_t(b)] = std::clamp(static_cast<int>(it - edges.begin()) - 1, 0, n_ - 1);
    }
  }
  /// The cell holding s, clamped into [0, n) (s below the first edge or NaN: 0; above: n - 1).
  [[nodiscard]] int clamped(double s) const noexcept {
    double u = (s - lo_) * inv_bin_;
    u = u > 0.0 ? std::min(u, bins_ - 1.0) : 0.0;  // NaN -> 0
    int i = start_[static_cast<std::size_t>(u)];
    // Exact against the edges whatever the round-off of the bin: cell i is [e_i, e_{i+1}).
    while (i > 0 && s < edges_[std::size_t(i)]) --i;
    while (i + 1 < n_ && s >= edges_[std::size_t(i) + 1]) ++i;
    return i;
  }
  /// The cell holding s, or -1 outside [first edge, last edge] (NaN is outside).
  [[nodiscard]] int index(double s) const noexcept {
    if (!(s >= lo_ && s <= hi_)) return -1;
    return clamped(s);
  }

 private:
  std::vector<double> edges_;
  std::vector<int> start_;
  double lo_ = 0, hi_ = 1, inv_bin_ = 1;
  int n_ = 1, bins_ = 1;
};

inline void check_edges(const char* name, const std::vector<double>& edges) {
  require_count(std::string(name) + " count (cells + 1)", static_cast<long long>(edges.size()), 2, (1 << 20) + 1);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const std::string at = std::string(name) + "[" + std::to_string(k) + "] [m]";
    require_finite(at, edges[k]);
    if (k > 0) require_ordered(std::string(name) + "[" + std::to_string(k - 1) + "] [m]", edges[k - 1], at, edges[k]);
  }
}
}  // namespace detail

/// Monotone cell edges on [lower, upper] [m], fine (fine_size) at each grading.refine_at and
/// growing by the ratio grading.growth away from them up to grading.coarse_size (header
/// comment). First edge lower, last edge upper exactly.
[[nodiscard]] inline std::vector<double> graded_edges(double lower, double upper, const EdgeGrading& grading) {
  require_ordered("graded_edges lower [m]", lower, "graded_edges upper [m]", upper);
  require_positive("EdgeGrading::fine_size [m]", grading.fine_size);
  require_positive("EdgeGrading::coarse_size [m]", grading.coarse_size);
  require_ordered("EdgeGrading::fine_size [m]", grading.fine_size, "EdgeGrading::coarse_size [m]", grading.coarse_size,
                  true);
  require_in_left_open("EdgeGrading::growth (size ratio of neighbouring cells)", grading.growth, 1.0, 2.0);
  for (std::size_t k = 0; k < grading.refine_at.size(); ++k)
    require_in_range("EdgeGrading::refine_at[" + std::to_string(k) + "] [m]", grading.refine_at[k], lower, upper);
  const double length = upper - lower;
  // At least length / coarse_size cells: refuse an impossible count before sampling Phi.
  require_in_range("graded_edges cell count (length / coarse_size, at least)", length / grading.coarse_size, 0.0,
                   double(1 << 20));
  // The progression starts at f k / (e^k - 1), k = g - 1, so that the cell at a refinement
  // point, which spans one step of Phi over which h grows by e^k, is fine_size wide.
  const double k = grading.growth - 1.0, start = grading.fine_size * k / std::expm1(k);
  const auto size_at = [&](double s) {
    double h = grading.coarse_size;
    for (const double a : grading.refine_at) h = std::min(h, start + k * std::abs(s - a));
    return h;
  };
  // Phi(s) = int ds / h on a fine uniform sampling (trapezoids; h changes by (g - 1) ds / h
  // < 1e-3 relative per sample), inverted linearly between the samples.
  const double finest = grading.refine_at.empty() ? grading.coarse_size : grading.fine_size;
  const auto samples = static_cast<std::size_t>(std::clamp(std::ceil(2000.0 * length / finest), 1000.0, 4.0e6));
  std::vector<double> phi(samples + 1, 0.0);
  const double ds = length / static_cast<double>(samples);
  double previous = 1.0 / size_at(lower);
  for (std::size_t k = 1; k <= samples; ++k) {
    const double current = 1.0 / size_at(lower + ds * static_cast<double>(k));
    phi[k] = phi[k - 1] + 0.5 * ds * (previous + current);
    previous = current;
  }
  const double cells_real = phi.back();
  require_in_range("graded_edges cell count (length / cell sizes)", cells_real, 0.0, double(1 << 20));
  const auto cells = static_cast<std::size_t>(std::max(1.0, std::ceil(cells_real - 1e-9)));
  std::vector<double> edges(cells + 1);
  edges.front() = lower;
  edges.back() = upper;
  std::size_t q = 0;
  for (std::size_t j = 1; j < cells; ++j) {
    const double target = cells_real * static_cast<double>(j) / static_cast<double>(cells);
    while (q + 1 < samples && phi[q + 1] < target) ++q;
    const double t = (target - phi[q]) / (phi[q + 1] - phi[q]);
    edges[j] = lower + ds * (static_cast<double>(q) + std::clamp(t, 0.0, 1.0));
  }
  detail::check_edges("graded edges", edges);  // strictly increasing (the inversion of a monotone Phi)
  return edges;
}

/// Stretched rectilinear grid in (x, r): cells between monotone axial edges x_0 < ... < x_nx
/// and radial edges 0 = r_0 < ... < r_nr [m], with per-cell weights (header comment).
class GradedAxisymmetricGrid {
 public:
  static constexpr int dimension = 2;
  static constexpr bool axisymmetric = true;
  enum class Weighting : std::uint32_t { none = 0, radial = 1, volume = 2, custom = 3 };

  /// min_weight: the floor w_min of the radial / volume weights (0: the default floor).
  GradedAxisymmetricGrid(std::vector<double> axial_edges, std::vector<double> radial_edges,
                         Weighting weighting = Weighting::none, double min_weight = 0.0)
      : ax_(std::move(axial_edges)), re_(std::move(radial_edges)), weighting_(weighting) {
    require(weighting != Weighting::custom,
            "GradedAxisymmetricGrid: Weighting::custom takes the per-cell weights (the constructor with cell_weights)");
    require_count("GradedAxisymmetricGrid weighting", static_cast<long long>(weighting), 0, 2);
    require_non_negative("min_weight", min_weight);
    build();
    std::vector<double> w(cell_count(), 1.0);
    double v_max = 0;
    for (const double v : volumes_) v_max = std::max(v_max, v);
    if (weighting == Weighting::radial) {
      w_min_ = min_weight > 0.0 ? min_weight : 0.5 * (re_[0] + re_[1]) / r_max();
      for (std::uint32_t c = 0; c < cell_count(); ++c) w[c] = std::max(cell_radius(c) / r_max(), w_min_);
    } else if (weighting == Weighting::volume) {
      w_min_ = min_weight;
      for (std::uint32_t c = 0; c < cell_count(); ++c) w[c] = std::max(volumes_[c] / v_max, w_min_);
    }
    weights_ = std::move(w);
  }
  /// Custom weights: cell_weights[c] (positive, finite, one per cell in cell order) is w_c.
  GradedAxisymmetricGrid(std::vector<double> axial_edges, std::vector<double> radial_edges,
                         std::vector<double> cell_weights)
      : ax_(std::move(axial_edges)), re_(std::move(radial_edges)), weighting_(Weighting::custom) {
    build();
    require_count("GradedAxisymmetricGrid cell_weights size (one per cell)",
                  static_cast<long long>(cell_weights.size()), cell_count(), cell_count());
    for (std::size_t c = 0; c < cell_weights.size(); ++c)
      require_positive("GradedAxisymmetricGrid cell_weights[" + std::to_string(c) + "]", cell_weights[c]);
    weights_ = std::move(cell_weights);
    w_min_ = *std::min_element(weights_.begin(), weights_.end());
  }

  [[nodiscard]] std::uint32_t cell_count() const noexcept { return static_cast<std::uint32_t>(n_[0] * n_[1]); }
  [[nodiscard]] const std::array<int, 2>& cells() const noexcept { return n_; }
  /// The cell of a meridian-plane point (x, r), CLAMPED into the grid (the move loop's lookup).
  [[nodiscard]] std::uint32_t cell_of(double x, double r, double /*z*/) const noexcept {
    return static_cast<std::uint32_t>(x_locator_.clamped(x) + n_[0] * r_locator_.clamped(r));
  }
  /// Whether a 3D point lies in the closed cylinder x_0 <= x <= x_nx, hypot(y, z) <= r_max.
  [[nodiscard]] bool contains(const Vec3& p) const noexcept {
    const double r = std::hypot(p[1], p[2]);
    return p[0] >= ax_.front() && p[0] <= ax_.back() && r <= re_.back();
  }
  /// The cell holding a 3D point (r = hypot(y, z)), or nullopt outside the closed cylinder.
  [[nodiscard]] std::optional<std::uint32_t> find_cell(const Vec3& p) const noexcept {
    const int i = x_locator_.index(p[0]);
    const int j = r_locator_.index(std::hypot(p[1], p[2]));
    if (i < 0 || j < 0) return std::nullopt;
    return static_cast<std::uint32_t>(i + n_[0] * j);
  }
  [[nodiscard]] int axial_index(std::uint32_t c) const noexcept {
    return static_cast<int>(c % static_cast<std::uint32_t>(n_[0]));
  }
  [[nodiscard]] int radial_index(std::uint32_t c) const noexcept {
    return static_cast<int>(c / static_cast<std::uint32_t>(n_[0]));
  }
  /// Annulus volume pi (r1^2 - r0^2) (x1 - x0) [m^3].
  [[nodiscard]] double cell_volume(std::uint32_t c) const noexcept { return volumes_[c]; }
  /// Radius of the ring's centre (r0 + r1) / 2 [m].
  [[nodiscard]] double cell_radius(std::uint32_t c) const noexcept { return r_centres_[std::size_t(radial_index(c))]; }
  [[nodiscard]] double cell_axial(std::uint32_t c) const noexcept { return x_centres_[std::size_t(axial_index(c))]; }
  /// Relative weight w_c of the cell's molecules.
  [[nodiscard]] double weight_factor(std::uint32_t c) const noexcept { return weights_[c]; }
  /// Whether the weights vary (any weighting but none): the engine then binds a disk
  /// inflow's emission zones to them.
  [[nodiscard]] bool radial_weighting() const noexcept { return weighting_ != Weighting::none; }
  [[nodiscard]] Weighting weighting() const noexcept { return weighting_; }
  /// The floor w_min of the radial / volume weights (custom: the smallest weight).
  [[nodiscard]] double min_weight() const noexcept { return w_min_; }
  [[nodiscard]] const std::vector<double>& cell_weights() const noexcept { return weights_; }
  /// The area average of 1 / w over the disk r <= radius in the axial layer holding x: a
  /// disk inflow there emits rate dt <1/w> / F_N simulated molecules per step (choose F_N
  /// from the emission budget with it).
  [[nodiscard]] double mean_inverse_weight(double x, double radius) const {
    require_positive("mean_inverse_weight radius [m]", radius);
    const int i = x_locator_.clamped(x);
    double sum = 0;
    for (int j = 0; j < n_[1] && re_[std::size_t(j)] < radius; ++j) {
      const double r0 = re_[std::size_t(j)], r1 = std::min(radius, re_[std::size_t(j) + 1]);
      sum += (r1 * r1 - r0 * r0) / weights_[std::size_t(i + n_[0] * j)];
    }
    const double r_in = std::min(radius, r_max());
    return sum / (r_in * r_in);
  }
  /// A position uniform in the annulus volume: x uniform, r with pdf ~ r.
  [[nodiscard]] Vec3 sample_in_cell(std::uint32_t c, Rng& rng) const noexcept {
    const auto i = static_cast<std::size_t>(axial_index(c)), j = static_cast<std::size_t>(radial_index(c));
    const double r0 = re_[j], r1 = re_[j + 1];
    const double r = std::sqrt(r0 * r0 + (r1 * r1 - r0 * r0) * rng.uniform());
    return {ax_[i] + (ax_[i + 1] - ax_[i]) * rng.uniform(), r, 0.0};
  }
  /// The cell's (x, r) rectangle: lower = (x0, r0, 0), upper = (x1, r1, 0) (not a volume).
  [[nodiscard]] Box cell_box(std::uint32_t c) const noexcept {
    const auto i = static_cast<std::size_t>(axial_index(c)), j = static_cast<std::size_t>(radial_index(c));
    return {Vec3(ax_[i], re_[j], 0.0), Vec3(ax_[i + 1], re_[j + 1], 0.0)};
  }
  [[nodiscard]] Box bounds() const noexcept { return {Vec3(ax_.front(), 0.0, 0.0), Vec3(ax_.back(), re_.back(), 0.0)}; }
  [[nodiscard]] std::uint32_t neighbour_stride() const noexcept { return static_cast<std::uint32_t>(n_[0]); }
  [[nodiscard]] double x_min() const noexcept { return ax_.front(); }
  [[nodiscard]] double x_max() const noexcept { return ax_.back(); }
  [[nodiscard]] double r_max() const noexcept { return re_.back(); }
  [[nodiscard]] const std::vector<double>& axial_edges() const noexcept { return ax_; }
  [[nodiscard]] const std::vector<double>& radial_edges() const noexcept { return re_; }
  /// Cell centres along each axis [m] (the probes interpolate between them).
  [[nodiscard]] const std::vector<double>& axial_centres() const noexcept { return x_centres_; }
  [[nodiscard]] const std::vector<double>& radial_centres() const noexcept { return r_centres_; }

  /// As AxisymmetricGrid::weighting_copies: copies with expectation w_from / w_to.
  [[nodiscard]] static int weighting_copies(double w_from, double w_to, Rng& rng) noexcept {
    return AxisymmetricGrid::weighting_copies(w_from, w_to, rng);
  }

 private:
  void build() {
    detail::check_edges("axial_edges", ax_);
    detail::check_edges("radial_edges", re_);
    if (re_.front() != 0.0) regolith::detail::throw_invalid("radial_edges[0] [m] (the axis)", re_.front(), "0");
    n_ = {static_cast<int>(ax_.size()) - 1, static_cast<int>(re_.size()) - 1};
    checked_product("graded axisymmetric grid cell count", {n_[0], n_[1]}, std::numeric_limits<int>::max());
    x_locator_ = detail::EdgeLocator(ax_);
    r_locator_ = detail::EdgeLocator(re_);
    x_centres_.resize(std::size_t(n_[0]));
    r_centres_.resize(std::size_t(n_[1]));
    for (std::size_t i = 0; i < x_centres_.size(); ++i) x_centres_[i] = 0.5 * (ax_[i] + ax_[i + 1]);
    for (std::size_t j = 0; j < r_centres_.size(); ++j) r_centres_[j] = 0.5 * (re_[j] + re_[j + 1]);
    volumes_.resize(cell_count());
    for (std::uint32_t c = 0; c < cell_count(); ++c) {
      const Box b = cell_box(c);
      volumes_[c] = std::numbers::pi * (b.upper[1] * b.upper[1] - b.lower[1] * b.lower[1]) * (b.upper[0] - b.lower[0]);
    }
  }

  std::vector<double> ax_, re_;
  Weighting weighting_;
  std::array<int, 2> n_{1, 1};
  detail::EdgeLocator x_locator_, r_locator_;
  std::vector<double> x_centres_, r_centres_, volumes_, weights_;
  double w_min_ = 0.0;
};

static_assert(GasGrid<GradedAxisymmetricGrid>);

}  // namespace regolith::gas
