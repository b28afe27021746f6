// The DSMC stepper (plume-surface-dsmc-dem.txt, section II A and Fig. 2(a); Bird 1994,
// chapter 11): each step moves the molecules (applying the boundaries to each molecule
// as it moves), sorts them by cell, collides them cell by cell (NTC, ntc.hpp) and samples.
//
// Dsmc<Grid, CollisionModel, InternalExchange, Boundary...> is assembled from policies; the
// arguments are deduced from the constructor:
//   Dsmc sim(grid, mixture, Vhs(mixture), LarsenBorgnakke(mixture), {dt, F_N, seed},
//            BoxBoundary::all(grid, Face::periodic));
// Random numbers are keyed by (seed, step, cell), so any thread count gives bitwise the
// same molecules and fields.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/core/random.hpp"
#include "regolith/gas/boundary.hpp"
#include "regolith/gas/collision.hpp"
#include "regolith/gas/grid.hpp"
#include "regolith/gas/internal.hpp"
#include "regolith/gas/ntc.hpp"
#include "regolith/gas/particles.hpp"
#include "regolith/gas/sampling.hpp"
#include "regolith/gas/species.hpp"

namespace regolith::gas {

/// Run parameters of a DSMC simulation.
struct DsmcSettings {
  double time_step = 0.0;  ///< [s]
  double weight = 0.0;     ///< F_N: real molecules per simulated molecule
  std::uint64_t seed = 1;
};

/// Sums over all simulated molecules (not multiplied by F_N).
struct GasTotals {
  double molecules = 0, mass = 0;  ///< [-], [kg]
  Vec3 momentum = Vec3::Zero();    ///< [kg m/s]
  double momentum_scale = 0;       ///< sum m |v|: the scale of momentum round-off [kg m/s]
  double kinetic_energy = 0, rotational_energy = 0, vibrational_energy = 0;  ///< [J]
  [[nodiscard]] double energy() const noexcept { return kinetic_energy + rotational_energy + vibrational_energy; }
};

template <GasGrid Grid, CollisionModel Model, InternalExchange Exchange, Boundary... Bounds>
class Dsmc {
 public:
  Dsmc(Grid grid, Mixture mixture, Model model, Exchange exchange, DsmcSettings settings, Bounds... bounds)
      : grid_(std::move(grid)),
        mixture_(std::move(mixture)),
        model_(std::move(model)),
        exchange_(std::move(exchange)),
        settings_(settings),
        bounds_(std::move(bounds)...),
        store_(check_weight(settings.weight),
               StoreLayout{Exchange::stores_rotation, exchange_.vibrational_modes(), mixture_.size() > 1}),
        fields_(mixture_.species(), exchange_.vibrational_modes() > 0) {
    require_positive("time step [s]", settings.time_step);
    require(grid_.cell_count() > 0, "the grid has no cells");
    require(model_.species_count() == static_cast<int>(mixture_.size()),
            "the collision model was built for a different number of species than the mixture");
    require(mixture_.size() <= 255, "at most 255 species");
    ncells_ = grid_.cell_count();
    ntc_.assign(ncells_, NtcCell{});
    collisions_.assign(ncells_, 0);
    sort();
  }

  // ---- set-up ----
  /// Loads molecules of a gas state into the whole grid.
  void load(const GasState& state) { load(state, grid_.bounds()); }
  /// Loads molecules of a gas state into the part of the grid inside region.
  void load(const GasState& state, const Box& region) {
    state.validate();
    const double kb = constants::boltzmann;
    const Vec3 t_axes = state.t_axes();
    const double t_max = t_axes.maxCoeff();
    const auto ns = mixture_.size();
    std::vector<double> cumulative(ns);
    double acc = 0;
    for (std::size_t s = 0; s < ns; ++s) cumulative[s] = (acc += mixture_.mole_fraction(s));
    const double sg_max = initial_sigma_g_max(t_max);
    const std::uint64_t stream = (std::uint64_t{1} << 62) + load_calls_++;
    for (std::uint32_t c = 0; c < ncells_; ++c) {
      const Box box = grid_.cell_box(c).intersection(region);
      const double vol = box.volume();
      if (!(vol > 0)) continue;
      Rng rng(settings_.seed, stream, c);
      const double expected = state.number_density * vol / settings_.weight;
      const auto count = static_cast<std::uint64_t>(expected + rng.uniform());
      ntc_[c].mean_count += expected;
      ntc_[c].sigma_g_max = std::max(ntc_[c].sigma_g_max, sg_max);
      for (std::uint64_t k = 0; k < count; ++k) {
        Molecule m;
        const double u = rng.uniform();
        std::size_t s = 0;
        while (s + 1 < ns && u >= cumulative[s]) ++s;
        const Species& sp = mixture_[s];
        m.species = static_cast<std::uint8_t>(s);
        m.cell = c;
        for (int d = 0; d < 3; ++d) {
          m.x[d] = box.lower[d] + (box.upper[d] - box.lower[d]) * rng.uniform();
          m.v[d] = state.drift[d] + std::sqrt(kb * t_axes[d] / sp.mass) * rng.normal();
        }
        if (store_.has_rotation() && sp.rotational_dof > 0)
          m.e_rot = kb * state.t_rot() * gamma_variate(rng, sp.rotational_dof);
        if (store_.vibrational_modes() > 0 && state.t_vib() > 0) {
          for (std::size_t j = 0; j < sp.vib_temperatures.size(); ++j) {
            const double level = std::floor(rng.exponential() * state.t_vib() / sp.vib_temperatures[j]);
            m.vib[j] = static_cast<std::uint16_t>(std::min(level, 65535.0));
          }
        }
        store_.insert(m);
      }
    }
    sort();
  }

  /// Sets (sigma g)_max of every cell for a gas at temperature [K] (load() does this).
  void reset_sigma_g_max(double temperature) {
    const double sg = initial_sigma_g_max(require_positive("temperature [K]", temperature));
    for (auto& c : ntc_) c.sigma_g_max = sg;
  }

  // ---- stepping ----
  void step() {
    move();
    if constexpr (collides_v<Model>) {
      sort();
      collide();
    } else if (sampler_) {
      sort();  // a collisionless gas needs the cell ranges only to sample
    }
    if (sampler_) sampler_->accumulate(store_, index_, collisions_.data());
    ++step_;
  }
  void run(long long steps) {
    for (long long s = 0; s < steps; ++s) step();
  }

  /// Sorts the molecules by cell (phase 2 of a step; drops molecules the boundaries removed).
  void sort() { sort_by_cell(store_, ncells_, index_, neighbour_stride()); }
  /// Changes the time step [s] (e.g. long mixing steps before timed ones).
  void set_time_step(double time_step) { settings_.time_step = require_positive("time step [s]", time_step); }

  /// The move with the boundaries applied to each molecule (phase 1 of a step).
  void move() {
    const double dt = settings_.time_step;
    const auto n = static_cast<long long>(store_.size());
    double* x = store_.positions().data();
    double* v = store_.velocities().data();
    std::uint32_t* cell = store_.cells();
    // Local copies: the stores through x, v and cell cannot alias them, so the grid and
    // boundary constants stay in registers.
    const Grid grid = grid_;
    const std::tuple<Bounds...> bounds = bounds_;
    long long bad = -1;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 4096) reduction(max : bad) if (n > parallel_threshold)
#endif
    for (long long i = 0; i < n; ++i) {
      double* xi = x + 3 * i;
      double* vi = v + 3 * i;
      xi[0] += vi[0] * dt;
      xi[1] += vi[1] * dt;
      if constexpr (Grid::dimension == 3) xi[2] += vi[2] * dt;
      if (!std::isfinite(xi[0] + xi[1] + xi[2])) bad = std::max(bad, i);
      const bool keep = std::apply([&](const auto&... b) { return (b.after_move(xi, vi) && ...); }, bounds);
      cell[i] = keep ? grid.cell_of(xi[0], xi[1], xi[2]) : removed_cell;
    }
    if (bad >= 0) fail_numerical("non-finite molecule position after the move", step_, bad, x[3 * bad]);
  }
  /// NTC collisions in every cell (phase 3 of a step); needs a sorted store.
  void collide() {
    if constexpr (!collides_v<Model>) return;
    const auto nc = static_cast<long long>(ncells_);
    std::uint64_t total = 0;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : total) if (store_.size() > parallel_threshold)
#endif
    for (long long cl = 0; cl < nc; ++cl) {
      const auto c = static_cast<std::uint32_t>(cl);
      Rng rng(settings_.seed, step_, c);
      collisions_[c] = collide_cell(model_, exchange_, store_, index_.begin(c), index_.end(c), grid_.cell_volume(c),
                                    settings_.time_step, ntc_[c], rng);
      total += collisions_[c];
    }
    last_collisions_ = total;
    total_collisions_ += total;
  }

  // ---- sampling ----
  /// Starts (or restarts) time averaging; fields are averaged over completed batches.
  void start_sampling(int batch_steps = 50) {
    std::vector<double> volumes(ncells_);
    for (std::uint32_t c = 0; c < ncells_; ++c) volumes[c] = grid_.cell_volume(c);
    sampler_.emplace(fields_, std::move(volumes), settings_.weight, settings_.time_step, batch_steps);
  }
  void stop_sampling() { sampler_.reset(); }
  [[nodiscard]] const Sampler& sampler() const {
    require(sampler_.has_value(), "sampling was not started (call start_sampling)");
    return *sampler_;
  }
  /// Instantaneous moments and fields of one cell (collisions of the last step).
  [[nodiscard]] CellMoments cell_moments(std::uint32_t c) const {
    CellMoments m = fields_.moments(store_, index_.begin(c), index_.end(c));
    m.collisions = collisions_[c];
    return m;
  }
  [[nodiscard]] CellFields cell_fields(std::uint32_t c) const {
    return fields_.fields(cell_moments(c), grid_.cell_volume(c), settings_.weight, 1.0, settings_.time_step);
  }
  /// Instantaneous fields of the whole domain as one cell.
  [[nodiscard]] CellFields domain_fields() const {
    CellMoments m = fields_.moments(store_, 0, store_.size());
    m.collisions = static_cast<double>(last_collisions_);
    return fields_.fields(m, volume_of_domain(), settings_.weight, 1.0, settings_.time_step);
  }
  [[nodiscard]] GasTotals totals() const {
    GasTotals t;
    for (Index i = 0; i < store_.size(); ++i) {
      const int s = store_.species(i);
      const double m = mixture_[static_cast<std::size_t>(s)].mass;
      const Vec3 v = store_.velocity_vec(i);
      t.molecules += 1;
      t.mass += m;
      t.momentum += m * v;
      t.momentum_scale += m * v.norm();
      t.kinetic_energy += 0.5 * m * v.squaredNorm();
      t.rotational_energy += store_.rotational_energy_of(i);
      if (const std::uint16_t* lv = store_.vibrational_levels(i)) {
        const auto& th = mixture_[static_cast<std::size_t>(s)].vib_temperatures;
        for (std::size_t k = 0; k < th.size(); ++k) t.vibrational_energy += lv[k] * constants::boltzmann * th[k];
      }
    }
    return t;
  }

  // ---- access ----
  [[nodiscard]] const Grid& grid() const noexcept { return grid_; }
  [[nodiscard]] const Mixture& mixture() const noexcept { return mixture_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  [[nodiscard]] const Exchange& exchange() const noexcept { return exchange_; }
  [[nodiscard]] const DsmcSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] ParticleStore& store() noexcept { return store_; }
  [[nodiscard]] const ParticleStore& store() const noexcept { return store_; }
  /// Cell c's molecules are [cell_index().begin(c), cell_index().end(c)) after a step.
  [[nodiscard]] const CellIndex& cell_index() const noexcept { return index_; }
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return ncells_; }
  [[nodiscard]] const NtcCell& ntc_cell(std::uint32_t c) const noexcept { return ntc_[c]; }
  [[nodiscard]] long long step_count() const noexcept { return step_; }
  [[nodiscard]] double time() const noexcept { return static_cast<double>(step_) * settings_.time_step; }
  [[nodiscard]] std::uint64_t last_collisions() const noexcept { return last_collisions_; }
  [[nodiscard]] std::uint64_t total_collisions() const noexcept { return total_collisions_; }
  [[nodiscard]] const std::vector<std::uint32_t>& cell_collisions() const noexcept { return collisions_; }
  /// Memory per molecule: the store's arrays plus the per-cell arrays shared out [bytes].
  [[nodiscard]] double bytes_per_molecule() const noexcept {
    const double per_cell = sizeof(NtcCell) + sizeof(std::uint32_t) * 3;  // ntc, collisions, start, next
    return store_.bytes_per_molecule() +
           (store_.size() > 0 ? per_cell * ncells_ / static_cast<double>(store_.size()) : 0.0);
  }

 private:
  std::uint32_t neighbour_stride() const noexcept {
    if constexpr (requires { grid_.neighbour_stride(); })
      return grid_.neighbour_stride();
    else
      return 1;
  }
  static double check_weight(double w) {
    return require_positive("weight F_N (real molecules per simulated molecule)", w);
  }
  double volume_of_domain() const {
    double v = 0;
    for (std::uint32_t c = 0; c < ncells_; ++c) v += grid_.cell_volume(c);
    return v;
  }
  // sigma*g at three times the mean relative speed of the lightest pair: rarely exceeded.
  double initial_sigma_g_max(double temperature) const {
    double sg = 0;
    for (int p = 0; p < model_.species_count(); ++p)
      for (int q = 0; q < model_.species_count(); ++q) {
        const double g = 3.0 * std::sqrt(8.0 * constants::boltzmann * temperature /
                                         (std::numbers::pi * model_.pair(p, q).reduced_mass));
        sg = std::max(sg, model_.sigma_g(p, q, g * g));
      }
    return sg;
  }
  // Gamma(dof/2) variate for dof in {1, 2, 3}: the equilibrium E_rot / kT.
  static double gamma_variate(Rng& rng, int dof) {
    double e = 0;
    for (int k = 0; k < dof / 2; ++k) e += rng.exponential();
    if (dof % 2 == 1) {
      const double z = rng.normal();
      e += 0.5 * z * z;
    }
    return e;
  }

  Grid grid_;
  Mixture mixture_;
  Model model_;
  Exchange exchange_;
  DsmcSettings settings_;
  std::tuple<Bounds...> bounds_;
  ParticleStore store_;
  FieldModel fields_;
  std::uint32_t ncells_ = 0;
  CellIndex index_;
  std::vector<NtcCell> ntc_;
  std::vector<std::uint32_t> collisions_;
  std::optional<Sampler> sampler_;
  long long step_ = 0;
  std::uint64_t load_calls_ = 0, last_collisions_ = 0, total_collisions_ = 0;
};

}  // namespace regolith::gas
