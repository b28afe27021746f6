// Coupling schemes of a coupled DSMC-DEM step, as policies (Bajpai et al. 2024
// section II C: eqs. 4-7 act on the grains, eqs. 8-13 on the gas; section II F: one-way in
// stage 3, two-way in stage 4).
//   Uncoupled  grains and gas advance side by side, nothing is exchanged;
//   OneWay     the gas acts on the grains (drag, and heat with WithHeat); the gas is untouched;
//   TwoWay     and the grains' back-reaction goes into the gas, per cell, exactly
//              (cell_source.hpp).
// Heat transfer is a type (WithHeat / NoHeat) and the sphere coefficients
// (FreeMolecularSphere / TabulatedSphere) a member: an absent effect compiles out of the
// step (if constexpr) and keeps no state. NoHeat still conserves energy: the drag's work
// on the grains (their kinetic-energy change, skin friction included) comes out of the
// gas's thermal energy.
#pragma once

#include <cmath>
#include <type_traits>

#include "regolith/core/errors.hpp"
#include "regolith/coupling/cell_source.hpp"
#include "regolith/coupling/free_molecular.hpp"

namespace regolith::coupling {

/// Heat transfer gas -> grain (eq. 5 / 19 corrected) on.
struct WithHeat {
  static constexpr bool enabled = true;
};
/// Heat transfer off: only the drag acts.
struct NoHeat {
  static constexpr bool enabled = false;
};

/// Settings every scheme carries.
struct CouplingSettings {
  /// W: real grains each simulated grain stands for (> 0; may be < 1, e.g. the 0D case's
  /// single grain that stands for 1e-5 of a real one in its box). The gas sees W times the
  /// impulse and heat of one grain.
  double parcel_weight = 1.0;
  double accommodation = 1.0;  ///< thermal accommodation alpha of the grain surface, [0, 1]
  ExchangeLimits limits{};     ///< how far one exchange may cool a cell
  /// DEM sub-steps per DSMC step; 0: automatic, k = ceil(dt_gas / dt_dem), dt_dem the
  /// grain step set in the Dem when the coupler is built (the upper bound).
  int sub_steps = 0;
  /// DEM sub-steps per kick from the gas: 1 kicks before every sub-step; n > 1 before every
  /// n-th, with J = F n dt_sub; 0: one kick per gas step, J = F dt_gas (the reference's
  /// eqs. 6-7 with the DSMC step). Fewer kicks cost less where Table III's grain step makes
  /// k large (k ~ 300 for 100 um grains in a 2e-5 s gas step); the exchange stays exact,
  /// the drag integration is coarser (first order in the kick interval).
  int kick_every = 1;
  /// Eq. 10's Q_gr-gr: the energy grain-grain and grain-wall contacts dissipate goes into
  /// the gas cell of the grain (TwoWay only; needs Dem::set_dissipation_account(true); the
  /// coupler then resets the account after each sub-step).
  bool return_dissipation = false;

  void validate() const {
    if (!(parcel_weight > 0.0) || !std::isfinite(parcel_weight))
      regolith::detail::throw_invalid("CouplingSettings::parcel_weight (real grains per simulated grain)",
                                      parcel_weight, "> 0, finite");
    require_probability("CouplingSettings::accommodation", accommodation);
    limits.validate();
    require_count("CouplingSettings::sub_steps (0: automatic)", sub_steps, 0, 1 << 20);
    require_count("CouplingSettings::kick_every (0: once per gas step)", kick_every, 0, 1 << 20);
  }
};

/// Nothing is exchanged; the DEM is still sub-cycled inside the gas step.
struct Uncoupled {
  static constexpr bool acts_on_grains = false;
  static constexpr bool acts_on_gas = false;
  static constexpr bool heat = false;
  CouplingSettings settings{};
};

/// The gas acts on the grains; the gas is left bitwise as it would be without grains.
template <class Heat = WithHeat, SphereCoefficients Sphere = FreeMolecularSphere>
struct OneWay {
  static constexpr bool acts_on_grains = true;
  static constexpr bool acts_on_gas = false;
  static constexpr bool heat = Heat::enabled;
  Sphere sphere{};
  CouplingSettings settings{};
};

/// The gas acts on the grains and takes their back-reaction, per cell, conserving momentum
/// and energy of gas + grains (+ what a cell could not take yet, pending) to round-off.
template <class Heat = WithHeat, SphereCoefficients Sphere = FreeMolecularSphere>
struct TwoWay {
  static constexpr bool acts_on_grains = true;
  static constexpr bool acts_on_gas = true;
  static constexpr bool heat = Heat::enabled;
  Sphere sphere{};
  CouplingSettings settings{};
};

/// What a coupled step accepts as a scheme.
template <class S>
concept CouplingScheme = requires(const S s) {
  { S::acts_on_grains } -> std::convertible_to<bool>;
  { S::acts_on_gas } -> std::convertible_to<bool>;
  { S::heat } -> std::convertible_to<bool>;
  { s.settings } -> std::convertible_to<CouplingSettings>;
};

static_assert(CouplingScheme<Uncoupled>);
static_assert(CouplingScheme<OneWay<>>);
static_assert(CouplingScheme<TwoWay<NoHeat, TabulatedSphere>>);

}  // namespace regolith::coupling
