// The grains' back-reaction on one gas cell, exact for any number of grains, for gas
// mixtures and for per-cell molecule weights.
//
// Bajpai et al. 2024 eqs. 8-13 (Kumar et al.'s scaling, as corrected in
// docs/physics-notes.md B), re-derived per cell so that many grains in one cell stay exact
// (docs/coupling.md has the derivation):
//   A kick J_i (real N s, per real grain) to a parcel of W_i real grains of mass m_i at
//   velocity v_i raises the grains' kinetic energy by exactly W_i (J_i.v_i + |J_i|^2/(2 m_i));
//   heat Q_i (J per real grain) raises their internal energy by W_i Q_i. A CellSource sums,
//   over every kick of every grain in the cell during a DSMC step (DEM sub-steps included),
//     P   = -sum W_i J_i                     (impulse the gas receives),
//     E_g =  sum W_i (J_i.v_i + |J_i|^2/(2 m_i) + Q_i)   (energy the grains gained).
//   The gas then takes P as one bulk shift dU = P / M (M = F_N w_c sum_k m_k, the cell's
//   real gas mass, mixtures included) of its mass-weighted bulk velocity U, which changes
//   its bulk kinetic energy by U.P + |P|^2/(2M), and a scaling phi of its thermal
//   velocities c_k = v_k - U, which changes its thermal energy by (phi^2 - 1) F_N w_c E_tr,
//   E_tr = sum_k m_k |c_k|^2 / 2. Energy conservation fixes
//     dE_th = -E_g - U.P - |P|^2/(2M),   phi^2 = 1 + dE_th / (F_N w_c E_tr).
//   Both moments are then exact to round-off, whatever the number of grains (the sum of
//   per-grain energy formulas, grain_gas_energy(), misses the cross terms J_i.J_k / M).
//   J.v is frame invariant, so kicks may be recorded in the cell's frame (on the
//   axisymmetric grid the meridian frame: axial momentum and energy are exact globally;
//   radial and azimuthal momentum exactly per cell, in that cell's frame).
//
// Cells that cannot take all of it (the treatment, docs/coupling.md):
//   - no molecules: nothing is applied; the whole source stays pending (carried to the
//     next exchange);
//   - one molecule, or no thermal energy: the impulse is applied, the thermal part stays
//     pending as a pure energy source;
//   - heat asked beyond what the cell can give: phi^2 is held at min_phi_squared (by
//     default the cell gives up at most 3/4 of its translational thermal energy in one
//     exchange) and the rest stays pending.
// A pending source is exactly what remains, so gas + grains + pending is conserved to
// round-off, the thermal energy never goes negative and nothing becomes NaN.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/gas/particles.hpp"

namespace regolith::coupling {

/// What the grains of one gas cell took from its gas since the last exchange (real
/// quantities, parcel weights included).
struct CellSource {
  Vec3 impulse = Vec3::Zero();  ///< P: received by the gas [N s], in the cell's frame
  double grain_energy = 0.0;    ///< E_g: gained by the grains, kinetic + heat [J]

  /// Records one kick of a parcel of `parcel_weight` real grains, each of mass `grain_mass`
  /// [kg] at velocity `grain_velocity` [m/s] just before the kick, receiving `grain_impulse`
  /// [N s] and `heat` [J] each. Impulse and velocity in the same frame (the cell's).
  void add_kick(const Vec3& grain_impulse, const Vec3& grain_velocity, double grain_mass, double heat,
                double parcel_weight = 1.0) noexcept {
    impulse -= parcel_weight * grain_impulse;
    grain_energy +=
        parcel_weight * (grain_impulse.dot(grain_velocity) + 0.5 * grain_impulse.squaredNorm() / grain_mass + heat);
  }
  CellSource& operator+=(const CellSource& o) noexcept {
    impulse += o.impulse;
    grain_energy += o.grain_energy;
    return *this;
  }
  [[nodiscard]] bool empty() const noexcept { return impulse.squaredNorm() == 0.0 && grain_energy == 0.0; }
};

/// How far one exchange may cool a cell.
struct ExchangeLimits {
  /// Smallest phi^2 one exchange applies, in [0, 1): 0.25 lets a cell give up at most 3/4 of
  /// its translational thermal energy at once; the rest waits for the next exchange.
  double min_phi_squared = 0.25;
  void validate() const { require_in_half_open("ExchangeLimits::min_phi_squared", min_phi_squared, 0.0, 1.0); }
};

/// What one cell's exchange did (real quantities).
struct CellExchange {
  double phi = 1.0;                   ///< thermal-velocity scaling applied
  Vec3 bulk_velocity = Vec3::Zero();  ///< U before [m/s], mass weighted
  Vec3 bulk_shift = Vec3::Zero();     ///< dU [m/s]
  double thermal_energy = 0.0;        ///< F_N w_c E_tr before [J]
  double thermal_gain = 0.0;          ///< applied dE_th [J]
  bool pending = false;               ///< part of the source was left for the next exchange
};

/// Applies `source` to one cell's molecules: `velocities` is the cell's block of columns
/// (3 x N), `mass_of(k)` the mass [kg] of its k-th molecule, `weight` = F_N w_c, the real
/// molecules per simulated one in this cell. On return `source` holds what could not be
/// applied (zero when all of it was). `step`/`cell` only label errors.
template <class Block, class MassOf>
CellExchange apply_cell_source(Block&& velocities, MassOf&& mass_of, double weight, CellSource& source,
                               const ExchangeLimits& limits = {}, long long step = -1, long long cell = -1) {
  CellExchange r;
  if (source.empty()) return r;
  const Index n = velocities.cols();
  if (n == 0) {
    r.pending = true;
    return r;
  }
  Vec3 p = Vec3::Zero();
  double m_sim = 0.0;
  for (Index k = 0; k < n; ++k) {
    const double m = mass_of(k);
    m_sim += m;
    p += m * velocities.col(k).matrix();
  }
  const Vec3 u = p / m_sim;
  double e_tr = 0.0;
  for (Index k = 0; k < n; ++k) e_tr += 0.5 * mass_of(k) * (velocities.col(k).matrix() - u).squaredNorm();
  const double m_real = weight * m_sim;
  const double e_th = weight * e_tr;
  const Vec3 du = source.impulse / m_real;
  double de_th = -source.grain_energy - u.dot(source.impulse) - 0.5 * source.impulse.squaredNorm() / m_real;
  double phi2 = 1.0;
  double carried = 0.0;  // thermal energy left pending [J]
  if (!(e_th > 0.0)) {
    carried = de_th;  // one molecule (or all at U): no thermal velocities to scale
    de_th = 0.0;
  } else {
    phi2 = 1.0 + de_th / e_th;
    if (phi2 < limits.min_phi_squared) {
      phi2 = limits.min_phi_squared;
      const double applied = (phi2 - 1.0) * e_th;
      carried = de_th - applied;
      de_th = applied;
    }
  }
  const double phi = std::sqrt(phi2);
  if (!std::isfinite(phi) || !std::isfinite(du.squaredNorm())) fail_numerical("cell exchange phi", step, cell, phi2);
  for (Index k = 0; k < n; ++k) {
    const Vec3 c = velocities.col(k).matrix() - u;
    velocities.col(k) = (phi * c + u + du).array();
  }
  r.phi = phi;
  r.bulk_velocity = u;
  r.bulk_shift = du;
  r.thermal_energy = e_th;
  r.thermal_gain = de_th;
  // What remains is a pure energy source: with P = 0 the next exchange asks dE_th = -E_g.
  source.impulse.setZero();
  source.grain_energy = -carried;
  r.pending = carried != 0.0;
  return r;
}

/// Totals of one exchange over all cells (real quantities; vectors summed in the cells'
/// frames, so on the axisymmetric grid only the axial component is a global momentum).
struct ExchangeTotals {
  Vec3 impulse = Vec3::Zero();  ///< given to the gas [N s]
  double energy = 0.0;          ///< gained by the gas, bulk + thermal [J] (= -E_g applied)
  std::uint32_t pending_cells = 0;
  double pending_energy = 0.0;  ///< energy still owed to the gas [J] (sum of -E_g left)
  Vec3 pending_impulse = Vec3::Zero();
  double min_phi = 1.0;
};

/// Applies every cell's source to a live DSMC's molecules (any grid, any mixture, per-cell
/// weights F_N w_c from the engine). The store must be sorted by cell (it is after a step,
/// at the step hook and after a load). Cells run in parallel; each touches only its own
/// molecules, so the result does not depend on the thread count. `sources` has one entry
/// per cell and keeps what stayed pending.
template <class Sim>
ExchangeTotals apply_cell_sources(Sim& gas, std::span<CellSource> sources, const ExchangeLimits& limits = {}) {
  limits.validate();
  const std::uint32_t nc = gas.cell_count();
  if (sources.size() != nc)
    throw invalid_argument("apply_cell_sources: sources.size() = " + std::to_string(sources.size()) +
                           " must equal the gas cell count " + std::to_string(nc));
  auto& store = gas.store();
  const auto& index = gas.cell_index();
  const auto& mixture = gas.mixture();
  const double f_n = gas.settings().weight;
  const long long step = gas.step_count();
  std::vector<CellExchange> done(nc);
  std::vector<double> energy_in(nc, 0.0);
  std::vector<Vec3> impulse_in(nc, Vec3::Zero());
  const std::int64_t cells = nc;
  // In parallel only for a store the gas engine would split too (a region costs more than
  // a few thousand molecules' exchange).
#ifdef _OPENMP
  const bool parallel = static_cast<long long>(store.size()) > gas::parallel_threshold;
#pragma omp parallel for schedule(dynamic, 64) if (parallel)
#endif
  for (std::int64_t ci = 0; ci < cells; ++ci) {
    const auto c = static_cast<std::uint32_t>(ci);
    CellSource& s = sources[c];
    if (s.empty()) continue;
    const Index begin = index.begin(c), count = index.count(c);
    const double before = -s.grain_energy;
    const Vec3 asked = s.impulse;
    auto block = store.velocities().middleCols(begin, count);
    const auto mass_of = [&](Index k) { return mixture[static_cast<std::size_t>(store.species(begin + k))].mass; };
    done[c] = apply_cell_source(block, mass_of, f_n * gas.weight_factor(c), s, limits, step, ci);
    energy_in[c] = before - (-s.grain_energy);
    impulse_in[c] = asked - s.impulse;
  }
  ExchangeTotals t;
  for (std::uint32_t c = 0; c < nc; ++c) {
    t.energy += energy_in[c];
    t.impulse += impulse_in[c];
    if (done[c].pending) {
      ++t.pending_cells;
      t.pending_energy += -sources[c].grain_energy;
      t.pending_impulse += sources[c].impulse;
    }
    t.min_phi = std::min(t.min_phi, done[c].phi);
  }
  return t;
}

}  // namespace regolith::coupling
