// Bird's no-time-counter (NTC) collision selection and the binary collision
// (Bajpai et al. 2024, section II A; Bird 1994, section 11.1 and eq. 11.5;
// docs/physics-notes.md C).
//
// A cell of volume V_c holding N simulated molecules of weight F_N is offered
//   N_pairs = N (N - 1) F_N (sigma g)_max dt / (2 V_c)
// candidate pairs per step, each accepted with probability sigma g / (sigma g)_max: the
// pair count of Kac's master equation for the N molecules (as SPARTA and dsmcFoam select).
// For the Poisson populations of a gas of many cells E[N(N-1)] = Nbar^2, so the expected
// collision count is the real gas's n^2 <sigma g> V_c dt / (2 F_N) with no memory of past
// steps. Bird's N * Nbar with a running mean Nbar was high by ~0.056/Nbar (+0.56% at 10 per
// cell): the mean follows N, which is correlated over the steps a molecule stays in a cell.
// A population that never fluctuates (one closed cell) collides at (N-1)/N of that rate.
// The fractional part of N_pairs is rounded stochastically (floor(N_pairs + U)), which is
// unbiased and keeps no per-cell remainder. Cells with N < 2 offer no pairs.
// (sigma g)_max adapts: a candidate above it raises it before the acceptance test.
// NtcCell::mean_count (the running mean of N) is kept for the equilibrium limit.
#pragma once

#include <cmath>
#include <concepts>
#include <cstdint>

#include "regolith/core/random.hpp"
#include "regolith/gas/collision.hpp"
#include "regolith/gas/internal.hpp"
#include "regolith/gas/particles.hpp"

namespace regolith::gas {

/// Elastic/inelastic binary collision of molecules with velocities v1, v2 [m/s] (updated in
/// place). Conserves momentum and total energy to round-off: the centre-of-mass velocity is
/// kept, the relative speed follows the translational energy the internal exchange leaves.
template <CollisionModel Model, InternalExchange Exchange>
inline void binary_collision(const Model& model, const Exchange& exchange, Rng& rng, double* v1, double* v2,
                             InternalState a, InternalState b) noexcept {
  const CollisionPair& c = model.pair(a.species, b.species);
  const double m1 = c.mass_p, m2 = c.mass_q, inv_m = 1.0 / (m1 + m2);
  const Vec3 u1(v1[0], v1[1], v1[2]), u2(v2[0], v2[1], v2[2]);
  const Vec3 cm = (m1 * u1 + m2 * u2) * inv_m;
  const Vec3 g = u1 - u2;
  const double g2 = g.squaredNorm();
  double g_new = std::sqrt(g2);
  if constexpr (!std::same_as<Exchange, NoInternal>) {
    double e_tr = 0.5 * c.reduced_mass * g2;
    exchange.exchange(rng, c, e_tr, a, b);
    g_new = std::sqrt(2.0 * e_tr / c.reduced_mass);
  }
  const Vec3 dir = model.scatter(rng, a.species, b.species, g2 > 0.0 ? Vec3(g / std::sqrt(g2)) : Vec3(Vec3::UnitX()));
  const Vec3 gp = g_new * dir;
  const Vec3 w1 = cm + (m2 * inv_m) * gp, w2 = cm - (m1 * inv_m) * gp;
  for (int d = 0; d < 3; ++d) {
    v1[d] = w1[d];
    v2[d] = w2[d];
  }
}

/// Per-cell state of the NTC scheme.
struct NtcCell {
  double sigma_g_max = 0.0;  ///< [m^3/s]
  double mean_count = 0.0;   ///< running mean of N (Nbar; the equilibrium limit reads it)
};

/// Weight of the newest population in the running mean Nbar (a ~64-step memory).
inline constexpr double ntc_mean_count_relaxation = 1.0 / 64.0;

/// NTC collisions among molecules [begin, end) of one cell; returns the accepted count.
template <CollisionModel Model, InternalExchange Exchange>
inline std::uint32_t collide_cell(const Model& model, const Exchange& exchange, ParticleStore& store, Index begin,
                                  Index end, double cell_volume, double time_step, NtcCell& cell, Rng& rng) noexcept {
  const Index n = end - begin;
  cell.mean_count += ntc_mean_count_relaxation * (static_cast<double>(n) - cell.mean_count);
  if (n < 2) return 0;
  const double expected = 0.5 * static_cast<double>(n) * static_cast<double>(n - 1) * store.weight() *
                          cell.sigma_g_max * time_step / cell_volume;
  const auto pairs = static_cast<std::uint64_t>(expected + rng.uniform());
  std::uint32_t accepted = 0;
  const auto un = static_cast<std::uint64_t>(n);
  for (std::uint64_t k = 0; k < pairs; ++k) {
    const Index i = begin + static_cast<Index>(rng.below(un));
    Index j = begin + static_cast<Index>(rng.below(un - 1));
    if (j >= i) ++j;
    double* v1 = store.velocity(i);
    double* v2 = store.velocity(j);
    const int p = store.species(i), q = store.species(j);
    const double gx = v1[0] - v2[0], gy = v1[1] - v2[1], gz = v1[2] - v2[2];
    const double sg = model.sigma_g(p, q, gx * gx + gy * gy + gz * gz);
    if (sg > cell.sigma_g_max) cell.sigma_g_max = sg;
    if (rng.uniform() * cell.sigma_g_max >= sg) continue;
    binary_collision(model, exchange, rng, v1, v2,
                     InternalState{p, store.rotational_energy(i), store.vibrational_levels(i)},
                     InternalState{q, store.rotational_energy(j), store.vibrational_levels(j)});
    ++accepted;
  }
  return accepted;
}

}  // namespace regolith::gas
