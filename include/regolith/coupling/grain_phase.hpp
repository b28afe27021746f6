// The grain phase on the gas grid (Bajpai et al. 2024, section II C, eq. 3: the
// interparticle spacing l/d = (pi / (6 alpha_d))^(1/3) from the volume fraction alpha_d, which
// must stay small for the isolated-sphere drag and heat to hold; section III, Fig. 25: the
// volume fraction over the domain). Batch-means standard errors as Bird 1994, section 1.5, and
// Flyvbjerg and Petersen 1989 (core/statistics.hpp), like the gas fields of gas::Sampler.
//
// GrainPhaseSampler accumulates, per gas cell of any gas::GasView, the grains of a grain store
// (grain::Grains, a Dem's grains()) over sample steps. Each simulated grain stands for W real
// grains (the parcel weight of the call; a DEM that simulates a wedge of angle theta of an
// axisymmetric domain passes W = 2 pi / theta times its real grains per simulated grain). A
// grain belongs to the cell holding its centre (the whole volume goes there: valid for grains
// much smaller than a cell) and is mapped with view.cell_of; a grain outside the gas domain
// (nullopt) is counted apart, never clamped into an edge cell. Per cell of volume V_c, over
// the S samples of the completed batches, with the sums over every sample s and every grain
// i in the cell (radius a_i, mass m_i, velocity v_i in the cell frame, temperature T_i):
//   grains per sample    N_sim = sum 1 / S                  (simulated: how well resolved)
//   number density       n     = sum W / (S V_c)           [1/m^3]
//   volume fraction      alpha = sum W (4/3) pi a_i^3 / (S V_c)
//   mass density         rho   = sum W m_i / (S V_c)       [kg/m^3]
//   mean velocity        U     = sum W m_i v_i / sum W m_i [m/s], cell frame: (x, y, z) on
//                                Cartesian grids, (axial, radial, azimuthal) on the
//                                axisymmetric grid (gas::to_cell_frame at the grain's centre)
//   mean temperature     T     = sum W m_i T_i / sum W m_i [K], mass-weighted: the temperature
//                                the cell's grains reach by exchanging heat among themselves
//                                when their specific heat is the same (the energy-conserving
//                                mean, the one a gas-grain energy balance needs), not the
//                                number mean, which a few fine grains would dominate.
// A cell that never held a grain has n = alpha = rho = 0 and U, T undefined (NaN).
//
// Standard errors. Samples taken every step are correlated (a grain stays in a cell for many
// steps), so the scatter of single samples underestimates the error of their mean. The S
// samples are cut into batches of B consecutive samples; each batch b gives one value q_b of
// each field (the formulas above over that batch alone) and the standard error of the mean is
//   SE(q) = sqrt( sum_b (q_b - qbar)^2 / (n_b (n_b - 1)) ),   qbar = sum_b q_b / n_b,
// over the n_b batches (every completed batch for N_sim, n, alpha, rho; the batches in which
// the cell held grain mass for U and T; NaN with n_b < 2). For N_sim, n, alpha and rho qbar is
// the mean above; for U and T the mean above is the mass-weighted ratio over the window and the
// SE is that of the batch ratios, its first-order equivalent. B must exceed the correlation
// time of the cell's occupation (of order the residence time, cell size / grain speed, in
// samples); shorter batches are correlated and give errors too small.
//
// Cost: O(grains) per sample plus O(cells) per batch (the batch close). Deterministic and
// independent of the thread count: the per-grain work (cell lookup, frame rotation, finiteness
// test) runs in parallel into per-grain slots, then the grains are summed into their cells
// serially in store order, the same order for any thread count. A non-finite grain position,
// velocity or temperature throws numerical_error (naming the grain) before anything is added.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/core/statistics.hpp"
#include "regolith/gas/axisymmetric.hpp"
#include "regolith/gas/gas_view.hpp"
#include "regolith/gas/grid.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/io/binary_container.hpp"
#include "regolith/io/csv.hpp"
#include "regolith/io/vtk.hpp"

namespace regolith::coupling {

/// Eq. 3 of the reference: the mean interparticle spacing over the grain diameter,
/// l/d = (pi / (6 alpha))^(1/3), of a phase of volume fraction alpha in (0, 1] (8.06 at 1e-3).
[[nodiscard]] inline double spacing_over_diameter(double volume_fraction) {
  require_in_left_open("volume_fraction", volume_fraction, 0.0, 1.0);
  return std::cbrt(std::numbers::pi / (6.0 * volume_fraction));
}

/// The grain-phase fields of one cell (GrainPhaseSampler::mean) or their standard errors
/// (GrainPhaseSampler::standard_error).
struct GrainPhaseFields {
  double grains = 0.0;           ///< simulated grains in the cell per sample
  double number_density = 0.0;   ///< real grains per volume [1/m^3]
  double volume_fraction = 0.0;  ///< grain volume over cell volume [-]
  double mass_density = 0.0;     ///< grain mass per volume [kg/m^3]
  Vec3 velocity = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());  ///< mass-weighted, cell frame [m/s]
  double temperature = std::numeric_limits<double>::quiet_NaN();             ///< mass-weighted [K]

  static constexpr int field_count = 8;
  [[nodiscard]] std::array<double, field_count> values() const noexcept {
    return {grains, number_density, volume_fraction, mass_density, velocity[0], velocity[1], velocity[2], temperature};
  }
};

/// Where each gas cell and each vector component goes in a VTK file's arrays, so that the
/// grain phase lands in the same entries as the gas fields the caller wrote.
struct CellLayout {
  std::vector<std::uint32_t> order;        ///< entry k of every array is gas cell order[k]; empty: cell k
  std::array<int, 3> components{0, 1, 2};  ///< written vector component k is cell-frame component components[k]
};

/// The layout of the gas examples' axisymmetric VTK files (examples/plume_impingement): the
/// radius along VTK x (fastest), the axis along VTK y, vectors written (radial, axial, azimuthal).
/// Any grid that numbers its (x, r) cells i + nx j (gas::AxisymmetricGrid,
/// gas::GradedAxisymmetricGrid).
template <class Grid>
requires Grid::axisymmetric [[nodiscard]] CellLayout meridian_plane_layout(const Grid& grid) {
  const int nx = grid.cells()[0], nr = grid.cells()[1];
  CellLayout l;
  l.order.reserve(static_cast<std::size_t>(nx) * static_cast<std::size_t>(nr));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < nr; ++j) l.order.push_back(static_cast<std::uint32_t>(i + nx * j));
  l.components = {1, 0, 2};
  return l;
}

/// Time-averaged grain-phase fields per gas cell with batch-means standard errors (header comment).
class GrainPhaseSampler {
 public:
  /// Cells of the given geometric volumes [m^3] (each > 0); batches of batch_samples samples.
  explicit GrainPhaseSampler(std::vector<double> cell_volumes, int batch_samples = 50)
      : volumes_(std::move(cell_volumes)), batch_samples_(batch_samples) {
    require_nonempty("cell_volumes", volumes_.size());
    require_count("batch_samples", batch_samples, 1, 1'000'000'000);
    require_count("cell count", static_cast<long long>(volumes_.size()), 1, std::numeric_limits<std::uint32_t>::max());
    for (std::size_t c = 0; c < volumes_.size(); ++c)
      require_positive("volume of cell " + std::to_string(c) + " [m^3]", volumes_[c]);
    batch_.assign(volumes_.size(), Sums{});
    total_.assign(volumes_.size(), Sums{});
    stats_ = BatchMeans(volumes_.size() * GrainPhaseFields::field_count);
  }
  /// Writes the accumulators to a checkpoint (scene/checkpoint.hpp); read_state reads a
  /// sampler back, every count checked.
  void write_state(io::ContainerWriter& w) const {
    static_assert(sizeof(Sums) == 8 * sizeof(double), "Sums gained a member: write it here");
    w.vec(volumes_);
    w.pod(batch_samples_);
    w.vec(batch_);
    w.vec(total_);
    w.vec(stats_.raw_counts());
    w.vec(stats_.raw_means());
    w.vec(stats_.raw_squared_deviations());
    w.pod(in_batch_);
    const long long counters[4] = {samples_, batches_, last_outside_, outside_total_};
    w.pod(counters);
    w.pod(outside_real_);
  }
  [[nodiscard]] static GrainPhaseSampler read_state(io::ContainerReader& r, std::size_t cells) {
    auto volumes = r.vec_of<double>(cells, "the grain-phase cell volumes");
    const auto batch_samples = r.pod<int>("the grain-phase batch size");
    if (batch_samples < 1) r.fail_at("has a grain-phase batch of " + std::to_string(batch_samples) + " samples");
    for (const double v : volumes)
      if (!(v > 0.0)) r.fail_at("has a grain-phase cell volume of " + io::ConfigFields::number(v));
    GrainPhaseSampler s(std::move(volumes), batch_samples);
    s.batch_ = r.vec_of<Sums>(cells, "the grain-phase batch sums");
    s.total_ = r.vec_of<Sums>(cells, "the grain-phase totals");
    const std::size_t q = cells * GrainPhaseFields::field_count;
    auto counts = r.vec_of<long long>(q, "the grain-phase batch means");
    auto means = r.vec_of<double>(q, "the grain-phase batch means");
    auto m2 = r.vec_of<double>(q, "the grain-phase batch means");
    for (const long long c : counts)
      if (c < 0) r.fail_at("has a negative grain-phase batch count");
    s.stats_.restore(std::move(counts), std::move(means), std::move(m2));
    s.in_batch_ = r.pod<int>("the grain-phase batch position");
    const auto counters = r.pod<std::array<long long, 4>>("the grain-phase counters");
    if (s.in_batch_ < 0 || s.in_batch_ > batch_samples || counters[0] < 0 || counters[1] < 0 || counters[2] < 0 ||
        counters[3] < 0)
      r.fail_at("has grain-phase counters out of range");
    s.samples_ = counters[0], s.batches_ = counters[1], s.last_outside_ = counters[2], s.outside_total_ = counters[3];
    s.outside_real_ = r.pod<double>("the grain-phase outside count");
    return s;
  }

  /// The cells of a gas view (their volumes read once, here).
  template <gas::GasView V>
  explicit GrainPhaseSampler(const V& view, int batch_samples = 50)
      : GrainPhaseSampler(volumes_of(view), batch_samples) {}

  /// One sample of the grains on the view's cells; each simulated grain stands for
  /// parcel_weight real grains (finite, > 0). The view must have this sampler's cell count.
  template <gas::GasView V>
  void sample(const V& view, const grain::Grains& grains, double parcel_weight = 1.0) {
    require_positive("parcel_weight", parcel_weight);
    require(view.cell_count() == cell_count(), "GrainPhaseSampler::sample: the gas view has " +
                                                   std::to_string(view.cell_count()) + " cells, the sampler " +
                                                   std::to_string(cell_count()));
    const Index n = grains.size();
    const auto un = static_cast<std::size_t>(n);
    if (cell_.size() < un) {
      cell_.resize(un);
      frame_velocity_.resize(3 * un);
    }
    // Pass 1, parallel: each grain's cell and cell-frame velocity into its own slot, and a
    // coarse histogram of the cells (blocks of 2^shift cells) to share pass 2. A non-finite
    // coordinate makes x * 0 a NaN, so `bad` stays exactly 0 for a finite store.
    const double* x = grains.x_data();
    const double* v = grains.v_data();
    std::uint32_t* cell = cell_.data();
    double* fv = frame_velocity_.data();
    long long outside = 0;
    double bad = 0.0;
    long long hist[histogram_blocks] = {};
    int shift = 0;
    while (((cell_count() - 1) >> shift) >= static_cast<std::uint32_t>(histogram_blocks)) ++shift;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) reduction(+ : outside, bad, hist[:histogram_blocks]) if (n > parallel_grains)
#endif
    for (Index i = 0; i < n; ++i) {
      const Vec3 p(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
      const Vec3 u(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
      bad += (p.sum() + u.sum() + grains.temperature(i)) * 0.0;
      const std::optional<std::uint32_t> c = view.cell_of(p);
      if (c) {
        cell[i] = *c;
        ++hist[*c >> shift];
        const Vec3 w = view.to_cell_frame(p, u);
        fv[3 * i] = w[0], fv[3 * i + 1] = w[1], fv[3 * i + 2] = w[2];
      } else {
        cell[i] = no_cell;
        ++outside;
      }
    }
    if (!(bad == 0.0)) fail_on_bad_grain(grains);
    // Pass 2: each cell's sums over its grains in store order. A thread owns a range of cells
    // (ranges cut at equal shares of the grains by the histogram) and scans every grain for
    // its own, so each cell gets the same additions in the same order for any thread count
    // and any cut: bitwise the serial result.
    const long long inside = static_cast<long long>(n) - outside;
#ifdef _OPENMP
    if (n > parallel_grains && max_threads() > 1) {
      std::vector<std::uint32_t> bounds;
#pragma omp parallel
      {
#pragma omp single
        bounds = owner_bounds(hist, shift, inside, omp_get_num_threads());
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        add_grains(grains, parcel_weight, bounds[t], bounds[t + 1]);
      }
    } else {
      add_grains(grains, parcel_weight, 0, cell_count());
    }
#else
    (void)inside;
    add_grains(grains, parcel_weight, 0, cell_count());
#endif
    last_outside_ = outside;
    outside_total_ += outside;
    outside_real_ += parcel_weight * static_cast<double>(outside);
    ++samples_;
    if (++in_batch_ == batch_samples_) close_batch();
  }
  /// The same with a Dem (anything whose grains() is a grain::Grains).
  template <gas::GasView V, class D>
  requires requires(const D& d) {
    { d.grains() } -> std::convertible_to<const grain::Grains&>;
  }
  void sample(const V& view, const D& dem, double parcel_weight = 1.0) {
    sample(view, static_cast<const grain::Grains&>(dem.grains()), parcel_weight);
  }

  [[nodiscard]] std::uint32_t cell_count() const noexcept { return static_cast<std::uint32_t>(volumes_.size()); }
  [[nodiscard]] double cell_volume(std::uint32_t c) const {
    return volumes_[require_index("cell", c, volumes_.size())];
  }
  [[nodiscard]] int batch_samples() const noexcept { return batch_samples_; }
  /// Samples taken (including those of the open batch).
  [[nodiscard]] long long samples() const noexcept { return samples_; }
  /// Samples in the completed batches (the means and errors cover these).
  [[nodiscard]] long long completed_samples() const noexcept { return batches_ * batch_samples_; }
  [[nodiscard]] long long completed_batches() const noexcept { return batches_; }

  /// Time-averaged fields of cell c over the completed batches (header comment).
  [[nodiscard]] GrainPhaseFields mean(std::uint32_t c) const {
    require_index("cell", c, volumes_.size());
    require(batches_ > 0, "GrainPhaseSampler: no completed sampling batch yet (batches of " +
                              std::to_string(batch_samples_) + " samples, " + std::to_string(samples_) + " taken)");
    return fields_of(total_[c], static_cast<double>(completed_samples()), volumes_[c]);
  }
  /// Batch-means standard error of each field of cell c (NaN where fewer than two batches count).
  [[nodiscard]] GrainPhaseFields standard_error(std::uint32_t c) const {
    require_index("cell", c, volumes_.size());
    const std::size_t q = static_cast<std::size_t>(c) * GrainPhaseFields::field_count;
    GrainPhaseFields e;
    e.grains = stats_.standard_error(q);
    e.number_density = stats_.standard_error(q + 1);
    e.volume_fraction = stats_.standard_error(q + 2);
    e.mass_density = stats_.standard_error(q + 3);
    e.velocity = Vec3(stats_.standard_error(q + 4), stats_.standard_error(q + 5), stats_.standard_error(q + 6));
    e.temperature = stats_.standard_error(q + 7);
    return e;
  }
  /// Batches in which cell c held grains (those that enter the errors of U and T).
  [[nodiscard]] long long occupied_batches(std::uint32_t c) const {
    require_index("cell", c, volumes_.size());
    return stats_.batches(static_cast<std::size_t>(c) * GrainPhaseFields::field_count + 7);
  }

  /// Simulated grains outside the gas domain in the last sample.
  [[nodiscard]] long long outside_last_sample() const noexcept { return last_outside_; }
  /// Simulated grains outside the gas domain summed over every sample taken.
  [[nodiscard]] long long outside_total() const noexcept { return outside_total_; }
  /// Real grains (W x simulated) outside the gas domain per sample, over every sample taken.
  [[nodiscard]] double outside_real_per_sample() const noexcept {
    return samples_ > 0 ? outside_real_ / static_cast<double>(samples_) : 0.0;
  }

  /// Discards every sample (a new window).
  void reset() { *this = GrainPhaseSampler(volumes_, batch_samples_); }

  /// Appends the grain-phase cell fields to VTK fields of the gas cells (same entries as the
  /// gas arrays through `layout`): grain_parcels (simulated grains per sample), grain_batches
  /// (batches with grains: the errors of U and T need >= 2), volume_fraction,
  /// grain_number_density, grain_mass_density, grain_velocity (vector), grain_temperature and
  /// each one's _err. VTK's reader stops at a NaN, so undefined values (U, T of an empty cell,
  /// errors from < 2 batches) are written as 0; grain_parcels and grain_batches mark them.
  /// Needs a completed batch (as mean()).
  void append_vtk_fields(io::VtkFields& fields, const CellLayout& layout = {}) const {
    const std::vector<std::uint32_t> order = order_of(layout);
    for (const int k : layout.components) require_count("CellLayout component", k, 0, 2);
    const auto m = static_cast<Index>(order.size());
    std::vector<double> parcels, batches, alpha, alpha_e, n, n_e, rho, rho_e, t, t_e;
    Array3X u(3, m), u_e(3, m);
    const auto defined = [](double x) { return std::isfinite(x) ? x : 0.0; };
    for (Index k = 0; k < m; ++k) {
      const std::uint32_t c = order[static_cast<std::size_t>(k)];
      const GrainPhaseFields f = mean(c), e = standard_error(c);
      parcels.push_back(f.grains);
      batches.push_back(static_cast<double>(occupied_batches(c)));
      alpha.push_back(f.volume_fraction), alpha_e.push_back(defined(e.volume_fraction));
      n.push_back(f.number_density), n_e.push_back(defined(e.number_density));
      rho.push_back(f.mass_density), rho_e.push_back(defined(e.mass_density));
      t.push_back(defined(f.temperature)), t_e.push_back(defined(e.temperature));
      for (int d = 0; d < 3; ++d) {
        const int from = layout.components[static_cast<std::size_t>(d)];
        u(d, k) = defined(f.velocity[from]);
        u_e(d, k) = defined(e.velocity[from]);
      }
    }
    fields.scalar("grain_parcels", std::move(parcels))
        .scalar("grain_batches", std::move(batches))
        .scalar("volume_fraction", std::move(alpha))
        .scalar("volume_fraction_err", std::move(alpha_e))
        .scalar("grain_number_density", std::move(n))
        .scalar("grain_number_density_err", std::move(n_e))
        .scalar("grain_mass_density", std::move(rho))
        .scalar("grain_mass_density_err", std::move(rho_e))
        .vector("grain_velocity", std::move(u))
        .vector("grain_velocity_err", std::move(u_e))
        .scalar("grain_temperature", std::move(t))
        .scalar("grain_temperature_err", std::move(t_e));
  }

  /// One row per cell: cell, the cell centre on `grid` (x_m, r_m on the axisymmetric grid;
  /// x_m, y_m[, z_m] on Cartesian grids), grain_parcels, grain_batches, then each field and
  /// its _err (velocity as grain_u_axial/_radial/_azimuthal or grain_u_x/_y/_z). Undefined
  /// values are written as nan (read_csv reads them back).
  template <gas::GasGrid G>
  void write_csv(const std::string& path, const G& grid) const {
    require(grid.cell_count() == cell_count(), "GrainPhaseSampler::write_csv: the grid has " +
                                                   std::to_string(grid.cell_count()) + " cells, the sampler " +
                                                   std::to_string(cell_count()));
    constexpr bool axisymmetric = gas::detail::is_axisymmetric_grid<G>();
    std::vector<std::string> centre;
    if constexpr (axisymmetric)
      centre = {"x_m", "r_m"};
    else if constexpr (G::dimension == 2)
      centre = {"x_m", "y_m"};
    else
      centre = {"x_m", "y_m", "z_m"};
    write_csv_rows(
        path, centre,
        axisymmetric ? std::array<const char*, 3>{"axial", "radial", "azimuthal"}
                     : std::array<const char*, 3>{"x", "y", "z"},
        [&](std::uint32_t c) {
          if constexpr (axisymmetric) {
            return std::vector<double>{grid.cell_axial(c), grid.cell_radius(c)};
          } else {
            const Vec3 p = grid.cell_center(c);
            return G::dimension == 2 ? std::vector<double>{p[0], p[1]} : std::vector<double>{p[0], p[1], p[2]};
          }
        });
  }
  /// The same without a grid: no centre columns, velocity as grain_u_0/_1/_2 (cell frame).
  void write_csv(const std::string& path) const {
    write_csv_rows(path, {}, {"0", "1", "2"}, [](std::uint32_t) { return std::vector<double>{}; });
  }

 private:
  // One cache line per cell (the serial pass touches one cell record per grain, in the
  // grains' order: a record straddling two lines cost a second miss).
  struct alignas(64) Sums {
    double grains = 0, real = 0, volume = 0, mass = 0;
    double momentum[3] = {0, 0, 0};
    double heat = 0;  // sum W m T
    void add(const Sums& o) noexcept {
      grains += o.grains, real += o.real, volume += o.volume, mass += o.mass, heat += o.heat;
      for (int d = 0; d < 3; ++d) momentum[d] += o.momentum[d];
    }
  };
  static constexpr std::uint32_t no_cell = std::numeric_limits<std::uint32_t>::max();
  static constexpr Index prefetch_distance = 16;
  static constexpr int histogram_blocks = 256;
  static constexpr Index parallel_grains = 8192;  // below it the threads cost more than the lookups

  template <class V>
  static std::vector<double> volumes_of(const V& view) {
    std::vector<double> v(view.cell_count());
    for (std::uint32_t c = 0; c < view.cell_count(); ++c) v[c] = static_cast<gas::CellState>(view.state(c)).volume;
    return v;
  }
  /// Adds the grains of cells [lo, hi) (pass-1 slots) to the open batch, in store order.
  void add_grains(const grain::Grains& grains, double w, std::uint32_t lo, std::uint32_t hi) noexcept {
    const Index n = grains.size();
    const std::uint32_t* cell = cell_.data();
    const double* fv = frame_velocity_.data();
    const double* radius = grains.radius_data();
    const double* mass = grains.mass_data();
    const std::uint32_t width = hi - lo;  // c - lo >= width (unsigned) for c outside [lo, hi) and no_cell
    constexpr double sphere = 4.0 / 3.0 * std::numbers::pi;
    for (Index i = 0; i < n; ++i) {
#if defined(__GNUC__)
      // The cells come in the grains' order, not the cells': fetch a record ahead.
      if (i + prefetch_distance < n && cell[i + prefetch_distance] - lo < width)
        __builtin_prefetch(&batch_[cell[i + prefetch_distance]], 1);
#endif
      const std::uint32_t c = cell[i];
      if (c - lo >= width) continue;
      Sums& s = batch_[c];
      const double a = radius[i];
      const double mw = w * mass[i];
      s.grains += 1.0;
      s.real += w;
      s.volume += w * sphere * a * a * a;
      s.mass += mw;
      s.momentum[0] += mw * fv[3 * i];
      s.momentum[1] += mw * fv[3 * i + 1];
      s.momentum[2] += mw * fv[3 * i + 2];
      s.heat += mw * grains.temperature(i);
    }
  }
  /// Cell ranges [b_t, b_t+1) of `threads` owners holding about equal shares of the grains
  /// (whole histogram blocks of 2^shift cells).
  std::vector<std::uint32_t> owner_bounds(const long long* hist, int shift, long long inside, int threads) const {
    std::vector<std::uint32_t> b(static_cast<std::size_t>(threads) + 1, cell_count());
    b[0] = 0;
    long long below = 0;  // grains in the blocks before `block`
    int t = 1;
    for (int block = 0; block < histogram_blocks && t < threads; ++block) {
      while (t < threads && below * threads >= inside * t) {
        b[static_cast<std::size_t>(t)] = std::min(cell_count(), static_cast<std::uint32_t>(block) << shift);
        ++t;
      }
      below += hist[block];
    }
    return b;
  }
  static GrainPhaseFields fields_of(const Sums& s, double samples, double volume) noexcept {
    GrainPhaseFields f;
    const double per = 1.0 / (samples * volume);
    f.grains = s.grains / samples;
    f.number_density = s.real * per;
    f.volume_fraction = s.volume * per;
    f.mass_density = s.mass * per;
    if (s.mass > 0.0) {
      f.velocity = Vec3(s.momentum[0], s.momentum[1], s.momentum[2]) / s.mass;
      f.temperature = s.heat / s.mass;
    }
    return f;
  }
  void close_batch() {
    const double b = static_cast<double>(batch_samples_);
    for (std::size_t c = 0; c < volumes_.size(); ++c) {
      const auto v = fields_of(batch_[c], b, volumes_[c]).values();
      const std::size_t q = c * GrainPhaseFields::field_count;
      // Densities: every batch (an empty batch is a zero, not a missing value); U and T only
      // where the batch held grain mass.
      const std::size_t defined = batch_[c].mass > 0.0 ? v.size() : 4;
      stats_.add(q, std::span<const double>(v.data(), defined));
      total_[c].add(batch_[c]);
      batch_[c] = Sums{};
    }
    in_batch_ = 0;
    ++batches_;
  }
  [[gnu::cold]] [[noreturn]] void fail_on_bad_grain(const grain::Grains& g) const {
    for (Index i = 0; i < g.size(); ++i) {
      const Vec3 p = g.position(i), u = g.velocity(i);
      const std::string id = "grain phase sample: grain id " + std::to_string(g.id(i));
      for (int d = 0; d < 3; ++d) {
        if (!std::isfinite(p[d]))
          fail_numerical(id + " has a non-finite position[" + std::to_string(d) + "]", samples_, i, p[d]);
        if (!std::isfinite(u[d]))
          fail_numerical(id + " has a non-finite velocity[" + std::to_string(d) + "]", samples_, i, u[d]);
      }
      if (!std::isfinite(g.temperature(i)))
        fail_numerical(id + " has a non-finite temperature", samples_, i, g.temperature(i));
    }
    // Finite values whose sum overflowed (|x| ~ 1e308): name the first grain that overflows.
    for (Index i = 0; i < g.size(); ++i) {
      const double s = g.position(i).sum() + g.velocity(i).sum() + g.temperature(i);
      if (!std::isfinite(s))
        fail_numerical("grain phase sample: grain id " + std::to_string(g.id(i)) +
                           " has a position, velocity and temperature beyond the double range",
                       samples_, i, s);
    }
    fail_numerical("grain phase sample: a non-finite grain value", samples_, -1,
                   std::numeric_limits<double>::quiet_NaN());  // not reached: one of the loops names it
  }
  std::vector<std::uint32_t> order_of(const CellLayout& layout) const {
    if (layout.order.empty()) {
      std::vector<std::uint32_t> o(volumes_.size());
      for (std::size_t c = 0; c < o.size(); ++c) o[c] = static_cast<std::uint32_t>(c);
      return o;
    }
    require(layout.order.size() == volumes_.size(), "CellLayout::order has " + std::to_string(layout.order.size()) +
                                                        " entries, the sampler " + std::to_string(volumes_.size()) +
                                                        " cells");
    for (const std::uint32_t c : layout.order) require_index("CellLayout::order entry", c, volumes_.size());
    return layout.order;
  }
  template <class Centre>
  void write_csv_rows(const std::string& path, const std::vector<std::string>& centre,
                      const std::array<const char*, 3>& axes, Centre&& centre_of) const {
    std::vector<std::string> header{"cell"};
    header.insert(header.end(), centre.begin(), centre.end());
    header.insert(header.end(),
                  {"grain_parcels", "grain_batches", "volume_fraction", "volume_fraction_err", "grain_number_density",
                   "grain_number_density_err", "grain_mass_density", "grain_mass_density_err"});
    for (const char* a : axes) {
      header.push_back(std::string("grain_u_") + a);
      header.push_back(std::string("grain_u_") + a + "_err");
    }
    header.insert(header.end(), {"grain_temperature", "grain_temperature_err"});
    io::CsvWriter csv(path, header);
    for (std::uint32_t c = 0; c < cell_count(); ++c) {
      const GrainPhaseFields f = mean(c), e = standard_error(c);
      std::vector<double> row{static_cast<double>(c)};
      const std::vector<double> p = centre_of(c);
      row.insert(row.end(), p.begin(), p.end());
      row.insert(row.end(), {f.grains, static_cast<double>(occupied_batches(c)), f.volume_fraction, e.volume_fraction,
                             f.number_density, e.number_density, f.mass_density, e.mass_density});
      for (int d = 0; d < 3; ++d) row.insert(row.end(), {f.velocity[d], e.velocity[d]});
      row.insert(row.end(), {f.temperature, e.temperature});
      csv.row(row);
    }
  }

  std::vector<double> volumes_;
  int batch_samples_;
  std::vector<Sums> batch_, total_;
  BatchMeans stats_;  // field k of cell c is quantity c * field_count + k (GrainPhaseFields::values order)
  std::vector<std::uint32_t> cell_;     // pass-1 slots: each grain's cell (no_cell outside)
  std::vector<double> frame_velocity_;  // pass-1 slots: each grain's cell-frame velocity
  int in_batch_ = 0;
  long long samples_ = 0, batches_ = 0;
  long long last_outside_ = 0, outside_total_ = 0;
  double outside_real_ = 0.0;
};

}  // namespace regolith::coupling
