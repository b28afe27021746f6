// The DSMC stepper (Bajpai et al. 2024, section II A and Fig. 2(a); Bird 1994,
// chapter 11): each step moves the molecules (applying the boundaries to each molecule
// as it moves), sorts them by cell, collides them cell by cell (NTC, ntc.hpp) and samples.
//
// Dsmc<Grid, CollisionModel, InternalExchange, Boundary...> is assembled from policies; the
// arguments are deduced from the constructor:
//   Dsmc sim(grid, mixture, Vhs(mixture), LarsenBorgnakke(mixture), {dt, F_N, seed},
//            BoxBoundary::all(grid, Face::periodic));
// Random numbers are keyed by (seed, step, cell) in collisions, (seed, step, molecule) at
// walls and in radial weighting, (seed, step, source) in inflows, and wall hits and exits
// are merged in molecule order, so any thread count gives bitwise the same molecules and fields.
//
// Open flows (DSMC gas II): sources (DiskInflow) emit at the start of a step and their
// molecules fly a random fraction of the step; molecule boundaries (BoxWalls) see every
// molecule after its flight; on an AxisymmetricGrid (or a GradedAxisymmetricGrid,
// graded_grid.hpp) the flight is axisymmetric_move and,
// with radial weighting, a molecule whose cell weight changes from w1 to w2 is cloned or
// removed (expected copies w1/w2; clones are appended in molecule order). Cell volumes seen
// by collisions and sampling are V_c / w_c, so F_N w_c is the weight of a cell's molecules.
// A disk on the axis emits each radial cell's share at that cell's weight (other sources at
// the smallest weight, thinned on arrival); wall hits and exits carry the weight the
// molecule flew with. Each open effect is compiled in only when a policy asks for it.
// The open-flow members (emission and the open move) are defined in dsmc_open_flow.hpp.
// The whole state can be written and read back (checkpoint.hpp, through CheckpointAccess).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <numbers>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/memory.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/core/random.hpp"
#include "regolith/gas/axisymmetric.hpp"
#include "regolith/gas/boundary.hpp"
#include "regolith/gas/collision.hpp"
#include "regolith/gas/equilibrium_limit.hpp"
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
  /// Candidate NTC pairs per molecule in one step above which a cell is set to its
  /// equilibrium instead of collided (equilibrium_limit.hpp); 0 (the default): never.
  double equilibrium_limit = 0.0;
};

/// How Dsmc::load draws the molecules of a gas state.
struct LoadOptions {
  /// Shift and scale each cell's new molecules so that their mass-averaged velocity is the
  /// state's drift and their translational temperature per axis is the state's (sampling.hpp
  /// definitions) exactly, not only on average. Cells that receive fewer than 2 molecules are
  /// left as drawn (one molecule has no temperature). Internal energies are not changed.
  bool exact_moments = false;
};

/// Simulated molecules (not multiplied by F_N) with their mass and energy that crossed a
/// boundary, and the sum of their relative weights (F_N * weight real molecules; equal to
/// molecules without radial weighting).
struct BoundaryFlow {
  std::uint64_t molecules = 0;
  double mass = 0.0;    ///< [kg]
  double energy = 0.0;  ///< translational + rotational [J]
  double weight = 0.0;  ///< sum of the relative weights w
  void add(double m, double e, double w = 1.0) noexcept {
    ++molecules;
    mass += m;
    energy += e;
    weight += w;
  }
};

struct CheckpointAccess;  // checkpoint.hpp: reads and restores the run state

/// The default hook of Dsmc::step: nothing runs between the collisions and the sampling.
struct NoStepHook {
  template <class Sim>
  constexpr void operator()(Sim&, double) const noexcept {}
};

namespace detail {
template <class G>
constexpr bool is_axisymmetric() {
  if constexpr (requires { G::axisymmetric; })
    return G::axisymmetric;
  else
    return false;
}
}  // namespace detail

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
  friend struct CheckpointAccess;
  static constexpr bool axisymmetric_ = detail::is_axisymmetric<Grid>();
  static constexpr bool has_sources_ = (Source<Bounds> || ...);
  static constexpr bool has_molecule_bounds_ = (MoleculeBoundary<Bounds> || ...);
  static constexpr bool weighted_ = requires(const Grid g, std::uint32_t c) { g.weight_factor(c); };
  static constexpr bool open_ = has_sources_ || has_molecule_bounds_ || weighted_;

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
    mixture_.validate();  // one built by add() has not been checked as a whole
    require_positive("time step [s]", settings.time_step);
    require(grid_.cell_count() > 0, "the grid has no cells");
    require(model_.species_count() == static_cast<int>(mixture_.size()),
            "the collision model was built for a different number of species than the mixture");
    require(mixture_.size() <= 255, "at most 255 species");
    require_non_negative("equilibrium_limit (candidate pairs per molecule per step)", settings.equilibrium_limit);
    for (const Species& sp : mixture_.species()) masses_.push_back(sp.mass);
    if constexpr (Exchange::stores_rotation)
      for (int s = 0; s < static_cast<int>(mixture_.size()); ++s)
        rotational_dof_.push_back(exchange_.rotational_dof(s));
    ncells_ = grid_.cell_count();
    ntc_.assign(ncells_, NtcCell{});
    collisions_.assign(ncells_, 0);
    events_.resize(static_cast<std::size_t>(std::max(1, max_threads())));
    if constexpr (weighted_) {
      emit_weight_ = 1.0;
      for (std::uint32_t c = 0; c < ncells_; ++c) emit_weight_ = std::min(emit_weight_, grid_.weight_factor(c));
    }
    if constexpr (has_sources_) {
      double t_source = 0;
      std::apply(
          [&](auto&... b) {
            (
                [&] {
                  if constexpr (Source<std::decay_t<decltype(b)>>) {
                    source_species_.push_back(species_of_mass(b.mass()));
                    source_weight_.push_back(bind_weight_zones(b) ? 1.0 : emit_weight_);
                    if constexpr (requires { b.rings(); })
                      for (const auto& st : b.rings()) t_source = std::max(t_source, st.temperature);
                    else if constexpr (requires { b.state().temperature; })
                      t_source = std::max(t_source, b.state().temperature);
                  }
                }(),
                ...);
          },
          bounds_);
      // A flow filled only by its sources must offer collision candidates from the start:
      // (sigma g)_max of the hottest source (NTC raises it where the flow needs more).
      if (t_source > 0) reset_sigma_g_max(t_source);
    }
    sort();
  }

  // ---- set-up ----
  /// Loads molecules of a gas state into the whole grid.
  void load(const GasState& state, const LoadOptions& options = {}) { load(state, grid_.bounds(), options); }
  /// Loads molecules of a gas state into the part of the grid inside region.
  void load(const GasState& state, const Box& region, const LoadOptions& options = {}) {
    state.validate();
    const double kb = constants::boltzmann;
    const Vec3 t_axes = state.t_axes();
    const double t_max = t_axes.maxCoeff();
    const auto ns = mixture_.size();
    std::vector<double> cumulative(ns);
    double acc = 0;
    for (std::size_t s = 0; s < ns; ++s) cumulative[s] = (acc += mixture_.mole_fraction(s));
    const double sg_max = initial_sigma_g_max(t_max);
    // The volume of each cell inside the region, and the molecules they will hold: a fill the
    // store cannot index or the machine cannot hold is refused before anything is created
    // (each cell rounds its expected count up by at most one molecule).
    std::vector<double> volumes(ncells_, 0.0);
    double molecules = static_cast<double>(store_.size());
    for (std::uint32_t c = 0; c < ncells_; ++c) {
      const Box box = grid_.cell_box(c).intersection(region);
      if constexpr (axisymmetric_) {
        // (x, r) rectangle of an annulus: volume pi (r1^2 - r0^2) dx.
        const double dx = box.upper[0] - box.lower[0];
        volumes[c] = dx > 0 && box.upper[1] > box.lower[1]
                         ? std::numbers::pi * (box.upper[1] * box.upper[1] - box.lower[1] * box.lower[1]) * dx
                         : 0.0;
      } else {
        volumes[c] = box.volume();
      }
      if (volumes[c] > 0)
        molecules += std::ceil(state.number_density * volumes[c] / (settings_.weight * weight_factor(c)));
    }
    require_store_fits("Dsmc::load (number density x volume / (F_N x cell weight))", molecules, "molecules",
                       store_.bytes_per_molecule(), static_cast<double>(max_store_molecules),
                       "its cell offsets are 32-bit");
    store_.reserve(static_cast<Index>(molecules));
    const std::uint64_t stream = (std::uint64_t{1} << 62) + load_calls_++;
    for (std::uint32_t c = 0; c < ncells_; ++c) {
      const Box box = grid_.cell_box(c).intersection(region);
      const double vol = volumes[c];
      if (!(vol > 0)) continue;
      Rng rng(settings_.seed, stream, c);
      const double expected = state.number_density * vol / (settings_.weight * weight_factor(c));
      const bool whole_cell = vol >= grid_.cell_volume(c) * (1.0 - 1e-12);
      const auto count = static_cast<std::uint64_t>(expected + rng.uniform());
      ntc_[c].mean_count += expected;
      ntc_[c].sigma_g_max = std::max(ntc_[c].sigma_g_max, sg_max);
      const Index first = store_.size();
      for (std::uint64_t k = 0; k < count; ++k) {
        Molecule m;
        const double u = rng.uniform();
        std::size_t s = 0;
        while (s + 1 < ns && u >= cumulative[s]) ++s;
        const Species& sp = mixture_[s];
        m.species = static_cast<std::uint8_t>(s);
        m.cell = c;
        if constexpr (axisymmetric_) {
          if (whole_cell) {
            const Vec3 p = grid_.sample_in_cell(c, rng);
            for (int d = 0; d < 3; ++d) m.x[d] = p[d];
          } else {  // part of the annulus: x uniform, r with pdf ~ r
            const double r0 = box.lower[1], r1 = box.upper[1];
            m.x[0] = box.lower[0] + (box.upper[0] - box.lower[0]) * rng.uniform();
            m.x[1] = std::sqrt(r0 * r0 + (r1 * r1 - r0 * r0) * rng.uniform());
            m.x[2] = 0.0;
          }
          for (int d = 0; d < 3; ++d) m.v[d] = state.drift[d] + std::sqrt(kb * t_axes[d] / sp.mass) * rng.normal();
        } else {
          (void)whole_cell;
          for (int d = 0; d < 3; ++d) {
            m.x[d] = box.lower[d] + (box.upper[d] - box.lower[d]) * rng.uniform();
            m.v[d] = state.drift[d] + std::sqrt(kb * t_axes[d] / sp.mass) * rng.normal();
          }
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
      if (options.exact_moments) set_exact_moments(first, store_.size(), state.drift, t_axes);
    }
    sort();
  }

  /// Sets (sigma g)_max of every cell for a gas at temperature [K] (load() does this).
  void reset_sigma_g_max(double temperature) {
    const double sg = initial_sigma_g_max(require_positive("temperature [K]", temperature));
    for (auto& c : ntc_) c.sigma_g_max = sg;
  }

  // ---- stepping ----
  /// One step: emit -> move -> sort -> collide -> hook -> sample -> end of step (docs/gas.md,
  /// "The step"). The hook is called as after_collisions(*this, dt) once the collisions are
  /// done: the store is sorted by cell and cell_index() is valid, step_count() and time()
  /// are still those of the step's start (the molecules are at time() + dt), and the hook may
  /// change molecules' velocities and internal energies in place (e.g. rescale one cell's);
  /// it must not add, remove or move molecules. Sampling then sees what the hook left.
  template <class Hook>
  requires std::invocable<Hook&, Dsmc&, double>
  void step(Hook&& after_collisions) {
    const double dt = settings_.time_step;  // the step's dt, even if the hook changes it
    if constexpr (has_sources_) emit();
    move();
    sort();  // every step: cell ranges are valid after it, collisions or not (drops the molecules that left)
    collide();
    after_collisions(*this, dt);
    if (sampler_) sampler_->accumulate(store_, index_, collisions_.data(), dt);
    if (surface_) surface_->end_step(dt);
    time_ += dt;
    ++step_;
    clock_step_ = step_;
  }
  void step() { step(NoStepHook{}); }
  void run(long long steps) { run(steps, NoStepHook{}); }
  /// steps steps with the same hook after each step's collisions (see step(hook)).
  template <class Hook>
  requires std::invocable<Hook&, Dsmc&, double>
  void run(long long steps, Hook&& after_collisions) {
    for (long long s = 0; s < steps; ++s) step(after_collisions);
  }

  /// Sorts the molecules by cell (phase 2 of a step; drops molecules the boundaries removed).
  void sort() { sort_by_cell(store_, ncells_, index_, neighbour_stride()); }
  /// Changes the time step [s] (e.g. long mixing steps before timed ones).
  void set_time_step(double time_step) { settings_.time_step = require_positive("time step [s]", time_step); }

  /// The move with the boundaries applied to each molecule (phase 1 of a step).
  void move() {
    if constexpr (open_)
      move_open();
    else
      move_closed();
  }

 private:
  // The move of a closed box: position boundaries only, fused with the flight.
  void move_closed() {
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
#pragma omp parallel for schedule(static) reduction(max : bad) if (n > parallel_threshold)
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

 public:
  /// NTC collisions in every cell (phase 3 of a step); needs a sorted store.
  void collide() {
    if constexpr (!collides_v<Model>) return;
    std::uint64_t total = 0, equilibrium = 0;
    const bool limited = settings_.equilibrium_limit > 0.0;
    auto collide_cells = [&](std::uint32_t c0, std::uint32_t c1, std::uint64_t& total_out, std::uint64_t& eq_out) {
      for (std::uint32_t c = c0; c < c1; ++c) {
        Rng rng(settings_.seed, step_, c);
        if (limited && index_.count(c) >= 3) {
          NtcCell& cell = ntc_[c];
          if (candidate_pairs_per_molecule(std::max<double>(cell.mean_count, index_.count(c)), settings_.weight,
                                           cell.sigma_g_max, settings_.time_step,
                                           effective_volume(c)) > settings_.equilibrium_limit) {
            cell.mean_count += ntc_mean_count_relaxation * (index_.count(c) - cell.mean_count);
            relax_to_equilibrium(store_, index_.begin(c), index_.end(c), masses_, rotational_dof_, rng);
            collisions_[c] = 0;
            ++eq_out;
            continue;
          }
        }
        collisions_[c] = collide_cell(model_, exchange_, store_, index_.begin(c), index_.end(c), effective_volume(c),
                                      settings_.time_step, ntc_[c], rng);
        total_out += collisions_[c];
      }
    };
    // Each thread takes the cells of its slice of the store (population_share), the slice
    // it moved: a random stream per cell makes the result independent of the split.
#ifdef _OPENMP
    if (static_cast<long long>(store_.size()) > parallel_threshold && max_threads() > 1) {
#pragma omp parallel reduction(+ : total, equilibrium)
      {
        const auto [c0, c1] =
            population_share(index_.start.data(), ncells_, omp_get_thread_num(), omp_get_num_threads());
        collide_cells(c0, c1, total, equilibrium);
      }
    } else
#endif
    {
      collide_cells(0, ncells_, total, equilibrium);
    }
    last_collisions_ = total;
    total_collisions_ += total;
    last_equilibrium_cells_ = equilibrium;
  }

  // ---- sampling ----
  /// Starts (or restarts) time averaging; fields are averaged over completed batches.
  void start_sampling(int batch_steps = 50) {
    std::vector<double> volumes(ncells_);
    for (std::uint32_t c = 0; c < ncells_; ++c) volumes[c] = effective_volume(c);
    sampler_.emplace(fields_, std::move(volumes), settings_.weight, settings_.time_step, batch_steps);
  }
  void stop_sampling() { sampler_.reset(); }
  [[nodiscard]] const Sampler& sampler() const {
    require(sampler_.has_value(), "sampling was not started (call start_sampling)");
    return *sampler_;
  }
  /// Instantaneous moments and fields of one cell (collisions of the last step).
  [[nodiscard]] CellMoments cell_moments(std::uint32_t c) const {
    require_index("cell", c, collisions_.size());
    CellMoments m = fields_.moments(store_, index_.begin(c), index_.end(c));
    m.collisions = collisions_[c];
    return m;
  }
  [[nodiscard]] CellFields cell_fields(std::uint32_t c) const {
    return fields_.fields(cell_moments(c), effective_volume(c), settings_.weight, 1.0, settings_.time_step);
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

  // ---- surface sampling and boundary statistics ----
  /// Starts (or restarts) sampling the surface elements of the walls (BoxWalls::surface_elements).
  void start_surface_sampling(int batch_steps = 50) {
    std::vector<SurfaceSampler::Element> all;
    element_offsets_.clear();
    std::apply(
        [&](const auto&... b) {
          (
              [&] {
                element_offsets_.push_back(static_cast<std::uint32_t>(all.size()));
                if constexpr (requires { b.surface_elements(); }) {
                  auto e = b.surface_elements();
                  all.insert(all.end(), e.begin(), e.end());
                }
              }(),
              ...);
        },
        bounds_);
    surface_.emplace(std::move(all), settings_.weight, settings_.time_step, batch_steps);
  }
  void stop_surface_sampling() { surface_.reset(); }
  [[nodiscard]] const SurfaceSampler& surface_sampler() const {
    require(surface_.has_value(), "surface sampling was not started (call start_surface_sampling)");
    return *surface_;
  }
  /// What the sources emitted since the start (simulated molecules, mass, energy).
  [[nodiscard]] const BoundaryFlow& inflow() const noexcept { return inflow_; }
  /// What left through face id 2 axis + side (face_id()) since the start.
  [[nodiscard]] const BoundaryFlow& outflow(int face) const {
    return outflow_[require_index("outflow face id", static_cast<std::size_t>(face), outflow_.size())];
  }
  [[nodiscard]] BoundaryFlow total_outflow() const noexcept {
    BoundaryFlow t;
    for (const auto& f : outflow_) {
      t.molecules += f.molecules;
      t.mass += f.mass;
      t.energy += f.energy;
      t.weight += f.weight;
    }
    return t;
  }
  /// Molecules created / removed by radial weighting since the start.
  [[nodiscard]] std::uint64_t weighting_clones() const noexcept { return clones_; }
  [[nodiscard]] std::uint64_t weighting_removals() const noexcept { return removals_; }
  /// The weight factor w_c of cell c's molecules (F_N w_c real molecules each; 1 unweighted).
  [[nodiscard]] double weight_factor(std::uint32_t c) const noexcept {
    if constexpr (weighted_)
      return grid_.weight_factor(c);
    else
      return 1.0;
  }
  /// V_c / w_c: the volume collisions and sampling divide by [m^3].
  [[nodiscard]] double effective_volume(std::uint32_t c) const noexcept {
    return grid_.cell_volume(c) / weight_factor(c);
  }

  // ---- access ----
  [[nodiscard]] const Grid& grid() const noexcept { return grid_; }
  [[nodiscard]] const Mixture& mixture() const noexcept { return mixture_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  [[nodiscard]] const Exchange& exchange() const noexcept { return exchange_; }
  [[nodiscard]] const DsmcSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] ParticleStore& store() noexcept { return store_; }
  [[nodiscard]] const ParticleStore& store() const noexcept { return store_; }
  /// Cell c's molecules are [cell_index().begin(c), cell_index().end(c)) after every step (and
  /// at the step hook, after load and at construction); changing a molecule's position or
  /// the store's size by hand invalidates the ranges until the next step or sort().
  [[nodiscard]] const CellIndex& cell_index() const noexcept { return index_; }
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return ncells_; }
  [[nodiscard]] const NtcCell& ntc_cell(std::uint32_t c) const noexcept { return ntc_[c]; }
  [[nodiscard]] long long step_count() const noexcept { return step_; }
  /// The simulated time [s]: the sum of the dt of the steps taken (right across set_time_step).
  [[nodiscard]] double time() const noexcept {
    return time_ + static_cast<double>(step_ - clock_step_) * settings_.time_step;
  }
  [[nodiscard]] std::uint64_t last_collisions() const noexcept { return last_collisions_; }
  [[nodiscard]] std::uint64_t total_collisions() const noexcept { return total_collisions_; }
  /// Cells set to equilibrium in the last collision phase (DsmcSettings::equilibrium_limit).
  [[nodiscard]] std::uint64_t last_equilibrium_cells() const noexcept { return last_equilibrium_cells_; }
  [[nodiscard]] const std::vector<std::uint32_t>& cell_collisions() const noexcept { return collisions_; }
  /// Memory per molecule: the store's arrays plus the per-cell arrays shared out [bytes].
  [[nodiscard]] double bytes_per_molecule() const noexcept {
    const double per_cell = sizeof(NtcCell) + sizeof(std::uint32_t) * 3;  // ntc, collisions, start, next
    return store_.bytes_per_molecule() +
           (store_.size() > 0 ? per_cell * ncells_ / static_cast<double>(store_.size()) : 0.0);
  }

 private:
  bool radially_weighted() const noexcept {
    if constexpr (requires { grid_.radial_weighting(); })
      return grid_.radial_weighting();
    else
      return false;
  }
  // The open-flow part (dsmc_open_flow.hpp): emission of the sources at their zone weights and
  // the open-flow move with the molecule boundaries and radial weighting.
  template <class S>
  bool bind_weight_zones(S& source) const;
  // Molecules [begin, end): mass-averaged velocity := drift, and per axis
  // sum m (v_k - U_k)^2 / (N k) := t_axes[k] (shift, then scale the peculiar velocities).
  void set_exact_moments(Index begin, Index end, const Vec3& drift, const Vec3& t_axes) {
    if (end - begin < 2) return;
    double mass = 0;
    Vec3 momentum = Vec3::Zero();
    for (Index i = begin; i < end; ++i) {
      const double m = masses_[static_cast<std::size_t>(store_.species(i))];
      mass += m;
      momentum += m * store_.velocity_vec(i);
    }
    const Vec3 u = momentum / mass;
    Vec3 mc2 = Vec3::Zero();
    for (Index i = begin; i < end; ++i) {
      const double m = masses_[static_cast<std::size_t>(store_.species(i))];
      mc2 += m * (store_.velocity_vec(i) - u).cwiseAbs2();
    }
    const double nk = static_cast<double>(end - begin) * constants::boltzmann;
    Vec3 scale;
    for (int d = 0; d < 3; ++d) scale[d] = mc2[d] > 0 ? std::sqrt(nk * t_axes[d] / mc2[d]) : 1.0;
    for (Index i = begin; i < end; ++i) {
      double* v = store_.velocity(i);
      for (int d = 0; d < 3; ++d) v[d] = drift[d] + scale[d] * (v[d] - u[d]);
    }
  }
  int species_of_mass(double mass) const {
    for (std::size_t s = 0; s < mixture_.size(); ++s)
      if (std::abs(mixture_[s].mass / mass - 1.0) < 1e-9) return static_cast<int>(s);
    require(false, "an inflow's molecular mass matches no species of the mixture");
    return 0;
  }

  void emit();
  void move_open();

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
  std::optional<SurfaceSampler> surface_;
  std::vector<BoundaryEvents> events_;
  std::vector<double> fractions_;
  std::vector<int> source_species_;
  std::vector<double> source_weight_;    // relative weight each source emits at (1 when zoned)
  std::vector<double> emitted_weights_;  // relative weight of each molecule emitted this step
  std::vector<std::uint32_t> element_offsets_;
  Index n_old_ = 0;
  double emit_weight_ = 1.0;
  BoundaryFlow inflow_;
  std::array<BoundaryFlow, 6> outflow_{};
  std::uint64_t clones_ = 0, removals_ = 0;
  long long step_ = 0;
  // The clock: time_ is the sum of the dt of steps [0, clock_step_) (Dem accumulates the same
  // way). A restore that sets step_ but not the clock (a checkpoint without it) continues
  // from step_ x dt: time() adds the steps since clock_step_ at the current dt.
  double time_ = 0.0;
  long long clock_step_ = 0;
  std::uint64_t load_calls_ = 0, last_collisions_ = 0, total_collisions_ = 0, last_equilibrium_cells_ = 0;
  std::vector<double> masses_;       // per species [kg] (equilibrium limit)
  std::vector<int> rotational_dof_;  // per species (equilibrium limit; empty without rotation)
};

}  // namespace regolith::gas

#include "regolith/gas/dsmc_open_flow.hpp"  // the open-flow members: defined after the class
