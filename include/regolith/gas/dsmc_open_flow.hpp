// The open-flow members of Dsmc (dsmc.hpp; DSMC gas II, Bird 1994 sections 12.4 and 15.1): the
// sources emit at the start of a step, each radial cell's share of a disk on the axis at that
// cell's weight, and their molecules fly a random fraction of the step; the open move applies
// the molecule boundaries (wall hits, exits) with an event log per thread and clones or removes
// a molecule whose cell weight changes from w1 to w2 (expected copies w1/w2), the logs merged
// in molecule order so that any thread count gives bitwise the same molecules and sums.
// The definitions are declared inline, as they were when written inside the class.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/core/random.hpp"
#include "regolith/gas/axisymmetric.hpp"
#include "regolith/gas/boundary.hpp"
#include "regolith/gas/dsmc.hpp"
#include "regolith/gas/particles.hpp"

namespace regolith::gas {

// A disk centred on the axis of a radially weighted axisymmetric grid, facing along it,
// emits each radial cell's share at that cell's weight (no emission wasted on thinning).
template <GasGrid Grid, CollisionModel Model, InternalExchange Exchange, Boundary... Bounds>
template <class S>
inline bool Dsmc<Grid, Model, Exchange, Bounds...>::bind_weight_zones(S& source) const {
  if constexpr (axisymmetric_ && weighted_ && requires { source.set_radial_weights({}, {}); }) {
    if (!radially_weighted()) return true;  // all weights 1
    const Vec3 c = source.centre(), nrm = source.normal();
    if (std::hypot(c[1], c[2]) > 1e-12 * std::max(1.0, source.radius()) || std::abs(std::abs(nrm[0]) - 1.0) > 1e-12)
      return false;
    const int nx = grid_.cells()[0], nr = grid_.cells()[1];
    std::vector<double> edges(static_cast<std::size_t>(nr) + 1), weights(static_cast<std::size_t>(nr));
    if constexpr (requires { grid_.radial_edges(); }) {
      // Graded grid: its radial edges, and the weights of the axial layer the disk emits
      // into (the cell just inside its plane along the normal; weights may vary axially).
      edges = grid_.radial_edges();
      const auto& ax = grid_.axial_edges();
      const double inside = c[0] + nrm[0] * 1e-9 * (ax.back() - ax.front());
      const int i = grid_.axial_index(grid_.cell_of(inside, 0.0, 0.0));
      for (int j = 0; j < nr; ++j)
        weights[static_cast<std::size_t>(j)] = grid_.weight_factor(static_cast<std::uint32_t>(i + j * nx));
    } else {
      for (int j = 0; j <= nr; ++j) edges[static_cast<std::size_t>(j)] = j * grid_.radial_spacing();
      for (int j = 0; j < nr; ++j)
        weights[static_cast<std::size_t>(j)] = grid_.weight_factor(static_cast<std::uint32_t>(j * nx));
    }
    source.set_radial_weights(edges, weights);
    return true;
  } else {
    (void)source;
    return !weighted_ || !radially_weighted();
  }
}

// Sources emit at the start of the step; their molecules are appended and fly a fraction of it.
template <GasGrid Grid, CollisionModel Model, InternalExchange Exchange, Boundary... Bounds>
inline void Dsmc<Grid, Model, Exchange, Bounds...>::emit() {
  n_old_ = store_.size();
  fractions_.clear();
  emitted_weights_.clear();
  std::size_t k = 0, src = 0;
  std::apply(
      [&](const auto&... b) {
        (
            [&] {
              if constexpr (Source<std::decay_t<decltype(b)>>) {
                const int s = source_species_[src];
                const double base = source_weight_[src];
                const Species& sp = mixture_[static_cast<std::size_t>(s)];
                if constexpr (requires { b.number_rate(); }) {
                  // At most rate dt / (F_N w_min) this step: a source's zones take the grid's
                  // weights (or weight 1 at emit_weight_), never below the smallest cell weight
                  // w_min. Refused before the source creates any.
                  const double step_molecules =
                      std::ceil(b.number_rate() * settings_.time_step / (settings_.weight * emit_weight_));
                  require_store_fits("a source's emission this step (number rate x dt / (F_N x weight))",
                                     static_cast<double>(store_.size()) + step_molecules, "molecules",
                                     store_.bytes_per_molecule(), static_cast<double>(max_store_molecules),
                                     "its cell offsets are 32-bit");
                }
                Rng rng(settings_.seed, (std::uint64_t{1} << 60) + static_cast<std::uint64_t>(step_), k);
                b.emit(settings_.time_step, settings_.weight * base, rng, [&](const Emitted& e) {
                  Molecule m;
                  for (int d = 0; d < 3; ++d) {
                    m.x[d] = e.position[d];
                    m.v[d] = e.velocity[d];
                  }
                  if constexpr (axisymmetric_) rotate_to_meridian(m.x, m.v);
                  m.species = static_cast<std::uint8_t>(s);
                  m.cell = grid_.cell_of(m.x[0], m.x[1], m.x[2]);
                  if (store_.has_rotation() && sp.rotational_dof > 0) {
                    double t = 0;
                    if constexpr (requires { b.state_at(e.position); }) t = b.state_at(e.position).temperature;
                    m.e_rot = constants::boltzmann * t * gamma_variate(rng, sp.rotational_dof);
                  }
                  inflow_.add(sp.mass, 0.5 * sp.mass * e.velocity.squaredNorm() + m.e_rot, base * e.weight);
                  store_.insert(m);
                  fractions_.push_back(e.remaining_fraction);
                  if constexpr (weighted_) emitted_weights_.push_back(base * e.weight);
                });
                ++src;
              }
              ++k;
            }(),
            ...);
      },
      bounds_);
}

// The move of an open flow: per-molecule flight time, molecule boundaries with an event
// log per thread, radial weighting; events merged in molecule order afterwards.
template <GasGrid Grid, CollisionModel Model, InternalExchange Exchange, Boundary... Bounds>
inline void Dsmc<Grid, Model, Exchange, Bounds...>::move_open() {
  const double dt = settings_.time_step;
  const auto n = static_cast<long long>(store_.size());
  const long long n_old = has_sources_ ? static_cast<long long>(n_old_) : n;
  double* x = store_.positions().data();
  double* v = store_.velocities().data();
  std::uint32_t* cell = store_.cells();
  events_.resize(std::max<std::size_t>(events_.size(), static_cast<std::size_t>(std::max(1, max_threads()))));
  for (auto& e : events_) e.clear();
  long long bad = -1;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) reduction(max : bad) if (n > parallel_threshold)
#endif
  for (long long i = 0; i < n; ++i) {
    double* xi = x + 3 * i;
    double* vi = v + 3 * i;
    const double t_fly = i < n_old ? dt : dt * fractions_[static_cast<std::size_t>(i - n_old)];
    const std::uint32_t old_cell = cell[i];
    if constexpr (axisymmetric_) {
      axisymmetric_move(xi, vi, t_fly);
    } else {
      xi[0] += vi[0] * t_fly;
      xi[1] += vi[1] * t_fly;
      if constexpr (Grid::dimension == 3) xi[2] += vi[2] * t_fly;
    }
    if (!std::isfinite(xi[0] + xi[1] + xi[2])) bad = std::max(bad, i);
    const int s = store_.species(i);
    const Species& sp = mixture_[static_cast<std::size_t>(s)];
    // The weight the molecule flew with: its cell's, or the one it was emitted at.
    double w_from = 1.0;
    if constexpr (weighted_)
      w_from = i < n_old ? grid_.weight_factor(old_cell) : emitted_weights_[static_cast<std::size_t>(i - n_old)];
    MoveContext ctx{xi,
                    vi,
                    store_.rotational_energy(i),
                    sp.mass,
                    static_cast<double>(sp.rotational_dof),
                    t_fly,
                    static_cast<std::uint64_t>(i),
                    settings_.seed,
                    step_,
                    axisymmetric_,
                    &events_[static_cast<std::size_t>(thread_index())]};
    ctx.weight = w_from;
    std::size_t k = 0;
    const bool keep = std::apply(
        [&](const auto&... b) {
          return ([&] {
            using B = std::decay_t<decltype(b)>;
            bool ok = true;
            if constexpr (MoleculeBoundary<B>) {
              ctx.element_offset = k < element_offsets_.size() ? element_offsets_[k] : 0;
              ok = b.apply(ctx);
            } else if constexpr (PositionBoundary<B>) {
              ok = b.after_move(xi, vi);
            }
            ++k;
            return ok;
          }() && ...);
        },
        bounds_);
    if (!keep) {
      cell[i] = removed_cell;
      continue;
    }
    const std::uint32_t c = grid_.cell_of(xi[0], xi[1], xi[2]);
    cell[i] = c;
    if constexpr (weighted_) {
      const double w_to = grid_.weight_factor(c);
      if (w_from != w_to) {
        const int copies = Grid::weighting_copies(w_from, w_to, ctx.rng());
        if (copies == 0) {
          cell[i] = removed_cell;
          ++ctx.events->weighting_removals;
        } else if (copies > 1) {
          ctx.events->clones.emplace_back(static_cast<std::uint64_t>(i), copies - 1);
        }
      }
    } else {
      (void)old_cell;
    }
  }
  if (bad >= 0) fail_numerical("non-finite molecule position after the move", step_, bad, x[3 * bad]);
  // Merge the thread logs in molecule order: the sums below do not depend on the thread count.
  std::vector<ExitEvent> exits;
  std::vector<std::pair<std::uint64_t, int>> clones;
  for (auto& e : events_) {
    exits.insert(exits.end(), e.exits.begin(), e.exits.end());
    clones.insert(clones.end(), e.clones.begin(), e.clones.end());
    removals_ += e.weighting_removals;
  }
  const auto by_molecule = [](const auto& a, const auto& b) { return a.molecule < b.molecule; };
  std::stable_sort(exits.begin(), exits.end(), by_molecule);
  for (const auto& e : exits) outflow_.at(static_cast<std::size_t>(e.face)).add(e.mass, e.energy, e.weight);
  if (surface_) {
    std::vector<HitLog> logs;
    logs.reserve(events_.size());
    for (auto& e : events_) logs.push_back(std::move(e.hits));
    surface_->record(HitLog::merge(logs));
    for (std::size_t t = 0; t < events_.size(); ++t) events_[t].hits = std::move(logs[t]);
  }
  std::sort(clones.begin(), clones.end());
  for (const auto& [i, extra] : clones) {
    const Molecule m = store_.load(static_cast<Index>(i));
    for (int k = 0; k < extra; ++k) store_.insert(m);
    clones_ += static_cast<std::uint64_t>(extra);
  }
  fractions_.clear();
  emitted_weights_.clear();
  n_old_ = store_.size();
}

}  // namespace regolith::gas
