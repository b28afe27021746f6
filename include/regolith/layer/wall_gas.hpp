// The gas of the wall layer: a calorically perfect ideal gas with the VHS viscosity law
// mu = mu_ref (T / T_ref)^omega (Bird, "Molecular Gas Dynamics and the Direct Simulation of
// Gas Flows", 1994, eqs. 4.62 and 3.74), a constant Prandtl number (Eucken's
// Pr = 4 gamma / (9 gamma - 5) by default, e.g. White, "Viscous Fluid Flow", 3rd ed.,
// eq. 1-46 for the conductivity) and the VHS mean free path written through the viscosity,
// lambda = 2 (5 - 2 omega)(7 - 2 omega) / 15 * mu / (rho sqrt(2 pi R T)) (Bird eq. 4.76).
// gamma counts translation and rotation only: the vibrational modes of H2O and N2 are frozen
// at the layer's 200-2500 K on the time of a molecule's passage through it.
#pragma once

#include <cmath>
#include <numbers>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/gas/collision.hpp"
#include "regolith/gas/species.hpp"

namespace regolith::layer {

/// Eucken's Prandtl number of a gas of heat-capacity ratio gamma: 4 gamma / (9 gamma - 5).
[[nodiscard]] inline double eucken_prandtl(double gamma) {
  require_in_range("gamma", gamma, 1.0 + 1e-9, 5.0 / 3.0 + 1e-9, "(1, 5/3]");
  return 4.0 * gamma / (9.0 * gamma - 5.0);
}

/// Transport and state of the layer's gas, all SI.
struct WallGas {
  double mu_ref = 0.0;          ///< viscosity at t_ref [Pa s]
  double t_ref = 273.0;         ///< reference temperature of mu_ref [K]
  double omega = 0.75;          ///< viscosity index, mu ~ T^omega
  double prandtl = 0.72;        ///< Prandtl number mu c_p / k, constant through the layer
  double molecular_mass = 0.0;  ///< [kg]
  double gamma = 1.4;           ///< heat-capacity ratio c_p / c_v

  /// Throws invalid_argument naming the first bad field.
  void validate() const {
    require_positive("wall gas mu_ref [Pa s]", mu_ref);
    require_positive("wall gas t_ref [K]", t_ref);
    require_in_range("wall gas omega", omega, 0.0, 1.5);
    require_in_range("wall gas prandtl", prandtl, 0.1, 10.0);
    require_positive("wall gas molecular_mass [kg]", molecular_mass);
    require_in_range("wall gas gamma", gamma, 1.0 + 1e-9, 5.0 / 3.0 + 1e-9, "(1, 5/3]");
  }

  /// The built-in species' VHS viscosity and mass, gamma from translation and rotation
  /// (5 + zeta_rot) / (3 + zeta_rot), and Eucken's Prandtl number.
  [[nodiscard]] static WallGas from_species(const gas::Species& s) {
    s.validate();
    WallGas g;
    g.mu_ref = gas::vhs_viscosity(s, s.t_ref);
    g.t_ref = s.t_ref;
    g.omega = s.omega;
    g.molecular_mass = s.mass;
    g.gamma = (5.0 + s.rotational_dof) / (3.0 + s.rotational_dof);
    g.prandtl = eucken_prandtl(g.gamma);
    return g;
  }

  /// Specific gas constant k / m [J/(kg K)].
  [[nodiscard]] double gas_constant() const noexcept { return constants::boltzmann / molecular_mass; }
  /// Specific heat at constant pressure [J/(kg K)].
  [[nodiscard]] double cp() const noexcept { return gamma / (gamma - 1.0) * gas_constant(); }
  /// VHS viscosity [Pa s] at temperature [K].
  [[nodiscard]] double viscosity(double temperature) const {
    require_positive("temperature [K]", temperature);
    return mu_ref * std::pow(temperature / t_ref, omega);
  }
  /// Ideal-gas density [kg/m^3].
  [[nodiscard]] double density(double pressure, double temperature) const {
    require_positive("pressure [Pa]", pressure);
    require_positive("temperature [K]", temperature);
    return pressure / (gas_constant() * temperature);
  }
  /// VHS mean free path [m] at pressure [Pa] and temperature [K] (Bird eq. 4.76).
  [[nodiscard]] double mean_free_path(double pressure, double temperature) const {
    const double rho = density(pressure, temperature);
    return 2.0 * (5.0 - 2.0 * omega) * (7.0 - 2.0 * omega) / 15.0 * viscosity(temperature) /
           (rho * std::sqrt(2.0 * std::numbers::pi * gas_constant() * temperature));
  }
};

}  // namespace regolith::layer
