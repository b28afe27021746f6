// Grain materials (Bajpai et al. 2024, section II B and Table II).
//
// A material carries what the contact laws need: the linear spring-dashpot stiffnesses,
// restitution and friction of Table II (k = 8000 kg/s^2 normal and tangential, e = 0.8,
// mu = 0.2, 2700 kg/m^3), the elastic constants a Hertz-Mindlin contact needs instead, and
// the specific heat the coupling layer integrates temperature with. Pairs of different
// materials combine through pair_properties() (stated mixing rules).
#pragma once

#include <cmath>
#include <numbers>

#include "regolith/core/errors.hpp"

namespace regolith::grain {

struct Material {
  double density = 2700.0;               ///< kg/m^3 (Table II)
  double normal_stiffness = 8000.0;      ///< k_n [N/m = kg/s^2] (Table II, linear spring-dashpot)
  double tangential_stiffness = 8000.0;  ///< k_t [N/m] (Table II uses k_t = k_n)
  double restitution = 0.8;              ///< normal coefficient of restitution e in (0, 1]
  double friction = 0.2;                 ///< Coulomb sliding friction coefficient mu >= 0
  double youngs_modulus = 7.0e10;        ///< E [Pa] for Hertz (plagioclase/basalt grains, ~70 GPa)
  double poisson_ratio = 0.25;           ///< nu for Hertz-Mindlin
  double specific_heat = 840.0;          ///< c_p [J/(kg K)], typical regolith (docs/physics-notes.md B)

  /// The lunar regolith grain of the reference's Table II.
  [[nodiscard]] static Material lunar_regolith() noexcept { return Material{}; }

  /// Throws invalid_argument naming the first bad field.
  void validate() const {
    require_positive("Material::density [kg/m^3]", density);
    require_positive("Material::normal_stiffness [N/m]", normal_stiffness);
    require_non_negative("Material::tangential_stiffness [N/m]", tangential_stiffness);
    require_in_range("Material::restitution", restitution, 1e-6, 1.0);
    require_non_negative("Material::friction", friction);
    require_positive("Material::youngs_modulus [Pa]", youngs_modulus);
    require_in_range("Material::poisson_ratio", poisson_ratio, -0.999, 0.5);
    require_positive("Material::specific_heat [J/(kg K)]", specific_heat);
  }
};

/// Properties of a contact between two materials. Mixing rules (stated, since the
/// reference has one material): stiffnesses combine as the harmonic mean (two equal
/// springs give the material's own k, as Table II's particle-particle and particle-wall
/// values do), restitution and friction as arithmetic means, elastic moduli by Hertz's
/// rules 1/E* = sum (1-nu^2)/E and 1/G* = sum 2(2-nu)(1+nu)/E.
struct PairProperties {
  double normal_stiffness;      ///< N/m
  double tangential_stiffness;  ///< N/m
  double restitution;
  double friction;
  double effective_youngs;  ///< E* [Pa]
  double effective_shear;   ///< G* [Pa]
};

[[nodiscard]] inline PairProperties pair_properties(const Material& a, const Material& b) {
  a.validate();
  b.validate();
  auto harmonic = [](double x, double y) { return (x + y) > 0.0 ? 2.0 * x * y / (x + y) : 0.0; };
  const double inv_e = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                       (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus;
  const double inv_g = 2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
                       2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus;
  return {harmonic(a.normal_stiffness, b.normal_stiffness),
          harmonic(a.tangential_stiffness, b.tangential_stiffness),
          0.5 * (a.restitution + b.restitution),
          0.5 * (a.friction + b.friction),
          1.0 / inv_e,
          1.0 / inv_g};
}

/// Damping ratio zeta of a linear spring-dashpot from its restitution (contact ending at
/// overlap 0): zeta = -ln e / sqrt(pi^2 + ln^2 e) (docs/physics-notes.md E). e must lie in (0, 1]:
/// e > 1 would give a negative damping ratio (a contact that gains energy), e = 0 a NaN.
[[nodiscard]] inline double damping_ratio_from_restitution(double restitution) {
  require_in_left_open("restitution", restitution, 0.0, 1.0);
  const double l = std::log(restitution);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

}  // namespace regolith::grain
