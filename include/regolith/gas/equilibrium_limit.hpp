// The equilibrium limit of a collision-dominated cell (Pullin 1980, J. Comput. Phys. 34:231,
// "equilibrium particle simulation method"; Bird 1994, section 11.1 on the collision count).
//
// Where a cell's mean collision time is far below the time step (the dense core of a rocket
// plume: ~3e7 collisions per molecule per second at the reference's nozzle exit), NTC would
// spend hundreds of collisions per molecule per step only to reach the state those
// collisions tend to: the cell's equilibrium at its own mass, momentum and energy. This
// header samples that state directly. The thermal velocities sqrt(m) c and the rotational
// energies (zeta integer: e_rot = 1/2 sum of zeta squared normals) of all N molecules form one
// isotropic Gaussian vector; removing its mass-weighted mean and scaling it onto the cell's
// thermal energy samples the microcanonical equilibrium exactly, so mass, momentum and
// energy are conserved to round-off, translation and rotation share the energy by
// equipartition, and the velocities are Maxwellian for large N. Vibrational levels (slow,
// Z_vib ~ 50) are left unchanged. A cell so treated is inviscid at the scale of the cell:
// the limit makes an under-resolved run affordable, not a resolved one (see docs/plume.md).
#pragma once

#include <cmath>
#include <cstdint>
#include <span>

#include "regolith/core/eigen.hpp"
#include "regolith/core/random.hpp"
#include "regolith/gas/particles.hpp"

namespace regolith::gas {

/// Expected NTC candidate pairs per molecule of a cell in one step (the ntc.hpp formula over N;
/// Dsmc passes max(Nbar, N) so that a freshly filled cell is recognised at once).
[[nodiscard]] inline double candidate_pairs_per_molecule(double mean_count, double weight, double sigma_g_max,
                                                         double time_step, double cell_volume) noexcept {
  return 0.5 * mean_count * weight * sigma_g_max * time_step / cell_volume;
}

/// Replaces molecules [begin, end) of one cell by a sample of the cell's equilibrium with the
/// same mass, momentum and translational + rotational energy. mass[s] and rotational_dof[s]
/// per species (rotational_dof empty or all 0: translation only). Cells of fewer than 3
/// molecules are left alone (2 molecules only have the elastic collision to go through).
inline void relax_to_equilibrium(ParticleStore& store, Index begin, Index end, std::span<const double> mass,
                                 std::span<const int> rotational_dof, Rng& rng) noexcept {
  if (end - begin < 3) return;
  const bool rot = store.has_rotation() && !rotational_dof.empty();
  double total_mass = 0.0, energy = 0.0;
  Vec3 momentum = Vec3::Zero();
  for (Index i = begin; i < end; ++i) {
    const double m = mass[static_cast<std::size_t>(store.species(i))];
    const double* v = store.velocity(i);
    const Vec3 u(v[0], v[1], v[2]);
    total_mass += m;
    momentum += m * u;
    energy += 0.5 * m * u.squaredNorm();
    if (rot) energy += *store.rotational_energy(i);
  }
  const Vec3 drift = momentum / total_mass;
  const double thermal = energy - 0.5 * total_mass * drift.squaredNorm();
  if (!(thermal > 0.0)) return;
  // Draw at unit kT, then remove the mass-weighted mean of the thermal velocities.
  Vec3 mean = Vec3::Zero();
  for (Index i = begin; i < end; ++i) {
    const double m = mass[static_cast<std::size_t>(store.species(i))];
    const double sd = 1.0 / std::sqrt(m);
    double* v = store.velocity(i);
    for (int d = 0; d < 3; ++d) v[d] = sd * rng.normal();
    mean += m * Vec3(v[0], v[1], v[2]);
    if (rot) {
      const int dof = rotational_dof[static_cast<std::size_t>(store.species(i))];
      double e = 0.0;
      for (int k = 0; k < dof; ++k) {
        const double z = rng.normal();
        e += 0.5 * z * z;
      }
      *store.rotational_energy(i) = e;
    }
  }
  mean /= total_mass;
  double drawn = 0.0;
  for (Index i = begin; i < end; ++i) {
    const double m = mass[static_cast<std::size_t>(store.species(i))];
    double* v = store.velocity(i);
    for (int d = 0; d < 3; ++d) v[d] -= mean[d];
    drawn += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (rot) drawn += *store.rotational_energy(i);
  }
  if (!(drawn > 0.0)) return;
  const double energy_scale = thermal / drawn, speed_scale = std::sqrt(energy_scale);
  for (Index i = begin; i < end; ++i) {
    double* v = store.velocity(i);
    for (int d = 0; d < 3; ++d) v[d] = drift[d] + speed_scale * v[d];
    if (rot) *store.rotational_energy(i) *= energy_scale;
  }
}

}  // namespace regolith::gas
