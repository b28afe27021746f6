// Grain -> gas back-reaction on the molecules of one DSMC cell.
//
// Bajpai et al. 2024 eqs. 8-13 (heat-accommodation model of Kumar et al.), as
// corrected in docs/physics-notes.md B: each molecule's velocity becomes
//   u' = phi (u - U) + U + dU,  dU = J / (N F_N m)                         (eqs. 12-13)
// which adds the impulse J to the gas exactly (and with it the bulk kinetic energy
// 1/2 M ((U + dU)^2 - U^2), M = N F_N m). phi scales the thermal velocities so that the
// gas's thermal energy grows by exactly dE_th (eq. 8 with the weight F_N it omits):
//   phi^2 = 1 + dE_th / (F_N E_tr),
// with E_tr the thermal energy of the simulated molecules (eq. 9). Eq. 11's
// dE_th = D |V_r| dt is right only to O(dt): grain_gas_energy() gives the exact discrete
// value D|V_r|dt - 1/2 (D dt)^2 (1/m_p + 1/M_g) - Q dt, with which grain + gas conserve
// energy to round-off.
// If phi^2 <= 0 the cell cannot supply the energy: a numerical_error is thrown (the
// caller decides whether to sub-step or to clamp with `clamp_to_zero_thermal`).
#pragma once

#include <cmath>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::coupling {

struct CellExchangeResult {
  double phi;             ///< thermal-velocity scaling applied
  Vec3 bulk_velocity;     ///< U before [m/s]
  Vec3 bulk_shift;        ///< dU [m/s]
  double thermal_energy;  ///< E_tr before, simulated molecules [J]
};

/// Applies an impulse [N s] and a thermal-energy gain [J] (real, i.e. already multiplied
/// out, not per simulated molecule) to the molecules of one cell, all of mass `mass` [kg] and weight
/// `weight` (real molecules per simulated one). `velocities` is the cell's contiguous
/// block of columns. Throws numerical_error if the cell cannot give up the energy,
/// unless clamp_to_zero_thermal is set (then phi = 0: all thermal energy is removed).
template <class Block>
CellExchangeResult apply_cell_exchange(Block&& velocities, double mass, double weight, const Vec3& impulse,
                                       double thermal_energy, bool clamp_to_zero_thermal = false, long long step = 0,
                                       long long cell = 0) {
  require_positive("molecular mass [kg]", mass);
  require_positive("weight (real molecules per simulated one)", weight);
  require_finite_components("impulse [N s]", impulse);
  require_finite("thermal_energy [J]", thermal_energy);
  const Index n = velocities.cols();
  CellExchangeResult r{1.0, Vec3::Zero(), Vec3::Zero(), 0.0};
  if (n == 0) {
    if (impulse.squaredNorm() > 0.0 || thermal_energy != 0.0)
      fail_numerical("exchange with an empty gas cell", step, cell, thermal_energy);
    return r;
  }
  const Vec3 u_bulk = velocities.matrix().rowwise().mean();
  double e_tr = 0.0;
  for (Index i = 0; i < n; ++i) e_tr += 0.5 * mass * (velocities.col(i).matrix() - u_bulk).squaredNorm();
  const double m_total = static_cast<double>(n) * weight * mass;  // real gas mass in the cell
  const Vec3 du = impulse / m_total;
  double phi2 = e_tr > 0.0 ? 1.0 + thermal_energy / (weight * e_tr) : 0.0;
  if (!(phi2 >= 0.0) || (e_tr == 0.0 && thermal_energy > 0.0)) {
    if (!clamp_to_zero_thermal) fail_numerical("cell cannot supply the heat asked (phi^2 < 0)", step, cell, phi2);
    phi2 = 0.0;
  }
  const double phi = std::sqrt(phi2);
  for (Index i = 0; i < n; ++i) {
    const Vec3 c = velocities.col(i).matrix() - u_bulk;
    velocities.col(i) = (phi * c + u_bulk + du).array();
  }
  r.phi = phi;
  r.bulk_velocity = u_bulk;
  r.bulk_shift = du;
  r.thermal_energy = e_tr;
  return r;
}

/// Thermal energy [J] the gas must receive in one step so that grain + gas conserve energy
/// exactly: drag_impulse = D dt [N s] on the grain (along U - V_p), slip = |U - V_p| [m/s],
/// grain and gas masses [kg] (gas: real mass of the cell), heat = Q dt [J] to the grain.
constexpr double grain_gas_energy(double drag_impulse, double slip, double grain_mass, double gas_mass,
                                  double heat_to_grain) noexcept {
  return drag_impulse * slip - 0.5 * drag_impulse * drag_impulse * (1.0 / grain_mass + 1.0 / gas_mass) - heat_to_grain;
}

}  // namespace regolith::coupling
