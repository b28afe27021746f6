// Viscous erosion laws: the mass flux of soil a gas load lifts off the ground.
//
// Bajpai et al. 2024 section II E, as read in docs/physics-notes.md F:
//   eq. 23  m' = alpha' (tau - tau_cs)            (alpha' in s/m)
//   eq. 24  m' = 2 (tau - tau_c) / (a u)          (Roberts; a u the speed a grain reaches,
//                                                 0 < a <= 1 of the gas speed u)
//   eq. 25  tau_c = c + P tan(phi)                (cohesion c, static surface pressure P,
//                                                 angle of repose phi)
//   eq. 26  m' = K (tau - tau_c)^beta             (Metzger's power law; beta = 1 is Roberts' form)
//   eq. 28  P_d = rho V^2 / 2, taken 10 cm above the ground, stands in for tau.
// Every law is zero at and below its threshold (never negative) and m' is in kg/(m^2 s).
// The load a law reads is a SurfaceLoad: the applied shear (or its stand-in), the static
// pressure at the surface (for eq. 25) and the gas speed (for eq. 24).
#pragma once

#include <cmath>
#include <concepts>

#include "regolith/core/errors.hpp"

namespace regolith::erosion {

/// The gas load on one surface element.
struct SurfaceLoad {
  double shear = 0.0;            ///< applied shear tau [Pa] (or the dynamic pressure standing in for it)
  double static_pressure = 0.0;  ///< P at the surface [Pa] (eq. 25)
  double gas_speed = 0.0;        ///< u, the gas speed over the surface [m/s] (eq. 24)
};

// ---- thresholds ----

/// A fixed threshold shear tau_cs [Pa] (eq. 23's cohesive strength).
struct ConstantThreshold {
  double shear = 0.0;  ///< [Pa]
  void validate() const { require_non_negative("ConstantThreshold::shear [Pa]", shear); }
  [[nodiscard]] constexpr double operator()(const SurfaceLoad&) const noexcept { return shear; }
};

/// Eq. 25: tau_c = c + P tan(phi).
struct CoulombThreshold {
  double cohesion = 0.0;      ///< c [Pa]
  double repose_angle = 0.0;  ///< phi [rad], in [0, pi/2)
  void validate() const {
    require_non_negative("CoulombThreshold::cohesion [Pa]", cohesion);
    require_in_half_open("CoulombThreshold::repose_angle [rad]", repose_angle, 0.0, 0.5 * 3.14159265358979323846);
  }
  [[nodiscard]] double operator()(const SurfaceLoad& load) const noexcept {
    return cohesion + load.static_pressure * std::tan(repose_angle);
  }
};

template <class T>
concept Threshold = requires(const T t, const SurfaceLoad& l) {
  { t(l) } -> std::convertible_to<double>;
  t.validate();
};

// ---- laws ----

/// What a surface element needs of an erosion law (docs/design.md: erosion::Law).
template <class L>
concept Law = requires(const L law, const SurfaceLoad& l) {
  { law.mass_flux(l) } -> std::convertible_to<double>;  // [kg/(m^2 s)], >= 0
  law.validate();
};

namespace detail {
inline void check_load(const SurfaceLoad& l) {
  require_finite("SurfaceLoad::shear [Pa]", l.shear);
  require_non_negative("SurfaceLoad::static_pressure [Pa]", l.static_pressure);
  require_non_negative("SurfaceLoad::gas_speed [m/s]", l.gas_speed);
}
}  // namespace detail

/// Eq. 23: m' = alpha' (tau - tau_cs) above the threshold.
template <Threshold T = ConstantThreshold>
struct Viscous {
  double coefficient = 0.0;  ///< alpha' [s/m]
  T threshold{};
  void validate() const {
    require_non_negative("Viscous::coefficient [s/m]", coefficient);
    threshold.validate();
  }
  [[nodiscard]] double mass_flux(const SurfaceLoad& load) const {
    detail::check_load(load);
    const double excess = load.shear - threshold(load);
    return excess > 0.0 ? coefficient * excess : 0.0;
  }
};

/// Eq. 24 with the threshold of eq. 25: m' = 2 (tau - tau_c) / (a u). Zero where the gas
/// does not move (u = 0: no grain speed to carry the mass flux away).
template <Threshold T = CoulombThreshold>
struct Roberts {
  double speed_fraction = 1.0;  ///< a, in (0, 1]
  T threshold{};
  void validate() const {
    require_in_left_open("Roberts::speed_fraction", speed_fraction, 0.0, 1.0);
    threshold.validate();
  }
  [[nodiscard]] double mass_flux(const SurfaceLoad& load) const {
    detail::check_load(load);
    const double excess = load.shear - threshold(load);
    if (!(excess > 0.0) || !(load.gas_speed > 0.0)) return 0.0;
    return 2.0 * excess / (speed_fraction * load.gas_speed);
  }
};

/// Eq. 26: m' = K (tau - tau_c)^beta above the threshold. K's units are
/// kg m^-2 s^-1 Pa^-beta (s/m for beta = 1).
template <Threshold T = ConstantThreshold>
struct PowerLaw {
  double coefficient = 0.0;  ///< K
  double exponent = 1.0;     ///< beta > 0
  T threshold{};
  void validate() const {
    require_non_negative("PowerLaw::coefficient", coefficient);
    require_positive("PowerLaw::exponent", exponent);
    threshold.validate();
  }
  [[nodiscard]] double mass_flux(const SurfaceLoad& load) const {
    detail::check_load(load);
    const double excess = load.shear - threshold(load);
    if (!(excess > 0.0)) return 0.0;
    return coefficient * (exponent == 1.0 ? excess : std::pow(excess, exponent));
  }
  /// The same law with another K (the knob calibrate_coefficient turns).
  [[nodiscard]] PowerLaw with_coefficient(double k) const {
    PowerLaw p = *this;
    p.coefficient = k;
    return p;
  }
};

/// No erosion: the scene's absent effect.
struct NoErosion {
  void validate() const noexcept {}
  [[nodiscard]] constexpr double mass_flux(const SurfaceLoad&) const noexcept { return 0.0; }
};

static_assert(Law<Viscous<>> && Law<Roberts<>> && Law<PowerLaw<>> && Law<NoErosion>);

/// Eq. 28: the dynamic pressure rho V^2 / 2 [Pa] of gas of density rho [kg/m^3] at speed V [m/s].
[[nodiscard]] inline double dynamic_pressure(double density, double speed) {
  require_non_negative("density [kg/m^3]", density);
  require_finite("speed [m/s]", speed);
  return 0.5 * density * speed * speed;
}

}  // namespace regolith::erosion
