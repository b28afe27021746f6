// Free-molecular drag and heat transfer of a sphere in a drifting Maxwellian gas.
//
// Bajpai et al. 2024 eqs. 4-5 and 18-22, as corrected in docs/physics-notes.md A:
//  - drag coefficient (eq. 18 is garbled; Schaaf & Chambre form with diffuse re-emission),
//  - modified Stanton number St' per unit of the whole sphere area 4 pi a^2 (eq. 20),
//  - recovery factor r' (eq. 22 has a wrong denominator term; "ierf" is ierfc),
//  - recovery temperature T_r (eq. 21),
//  - heat to the grain (eq. 19 is wrong: area 4 pi a^2, factor (gamma+1)/gamma, times alpha).
// Conventions: S = |U - V_p| / sqrt(2kT/m) with U the gas bulk velocity and V_p the grain
// velocity; C_D refers to pi a^2; zeta = internal degrees of freedom of the gas,
// gamma = (5 + zeta)/(3 + zeta); alpha = thermal accommodation (1: fully diffuse).
//
// Conditioning: C_D and r' contain terms that cancel as S -> 0; below the thresholds
// stated at each function a Taylor series (derived symbolically, checked against
// 40-digit arithmetic) is used. C_D itself diverges as 1/S, so forces use the finite
// "reduced" coefficient S*C_D, and heat uses S*St'.
#pragma once

#include <cmath>
#include <concepts>
#include <limits>
#include <numbers>

#include "regolith/core/constants.hpp"
#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/table.hpp"

namespace regolith::coupling {

namespace detail {
inline constexpr double sqrt_pi = 1.7724538509055160273;  // sqrt(pi)
[[noreturn]] [[gnu::cold]] [[gnu::noinline]] inline void throw_negative_speed_ratio(double s) {
  regolith::detail::throw_invalid("speed_ratio", s, ">= 0, finite");
}

// sqrt(pi) S C_D without the re-emission term, S < 0.4 (terms to S^16; truncation < 1e-17
// at 0.4; the closed form cancels as 1/S^2 below: 2e-13 relative at S = 0.02, 9e-15 at 0.1,
// 6e-16 above 0.4, measured against long-double evaluations).
constexpr double drag_series(double s) noexcept {
  const double x = s * s;
  return 16.0 / 3.0 +
         x * (16.0 / 15.0 +
              x * (-8.0 / 105.0 +
                   x * (8.0 / 945.0 +
                        x * (-2.0 / 2079.0 +
                             x * (2.0 / 19305.0 + x * (-1.0 / 96525.0 + x * (1.0 / 1044225.0 - x / 12209400.0)))))));
}
// 4 sqrt(pi) S St', S < 0.1.
constexpr double stanton_series(double s) noexcept {
  const double x = s * s;
  return 1.0 +
         x * (1.0 / 3.0 +
              x * (-1.0 / 30.0 +
                   x * (1.0 / 210.0 +
                        x * (-1.0 / 1512.0 +
                             x * (1.0 / 11880.0 + x * (-1.0 / 102960.0 + x * (1.0 / 982800.0 - x / 10281600.0)))))));
}
// r'(S), S < 0.1 (terms to S^12; truncation < 2e-16 there, where the closed form, which
// cancels as 1/S^2, is good to 9e-15 and falls to 2e-13 at S = 0.02).
constexpr double recovery_series(double s) noexcept {
  const double x = s * s;
  return 8.0 / 3.0 +
         x * (-16.0 / 45.0 +
              x * (32.0 / 189.0 + x * (-1088.0 / 14175.0 + x * (640.0 / 18711.0 + x * (-9688832.0 / 638512875.0 +
                                                                                       x * (368128.0 / 54729675.0))))));
}
}  // namespace detail

/// Molecular speed ratio S = |relative velocity| / sqrt(2 k T / m).
inline double speed_ratio(double relative_speed, double temperature, double molecular_mass) {
  require_non_negative("relative_speed", relative_speed);
  require_positive("temperature", temperature);
  require_positive("molecular_mass", molecular_mass);
  return relative_speed / std::sqrt(2.0 * constants::boltzmann * temperature / molecular_mass);
}

/// S * C_D: finite for all S >= 0 (C_D diverges as 1/S). wall_to_gas_temperature = T_w/T;
/// accommodation alpha scales the re-emission term (a specularly reflecting sphere has the
/// same drag as a diffuse one without re-emission). Series below S = 0.4.
/// The speed ratio is a magnitude: S < 0, NaN or inf throw invalid_argument (no extension
/// by symmetry; docs/design.md lists "speed ratio < 0" among the invalid inputs).
inline double reduced_drag_coefficient(double s, double wall_to_gas_temperature = 1.0, double accommodation = 1.0) {
  require_non_negative("speed_ratio", s);
  require_non_negative("wall_to_gas_temperature", wall_to_gas_temperature);
  require_probability("accommodation", accommodation);
  const double wall = accommodation * (2.0 * detail::sqrt_pi / 3.0) * std::sqrt(wall_to_gas_temperature);
  if (s < 0.4) return detail::drag_series(s) / detail::sqrt_pi + wall;
  // Beyond S = 1e50 s^4 would overflow (inf/inf); the asymptote 2S + 2/S is exact there.
  if (s > 1e50) return 2.0 * s + 2.0 / s + wall;
  const double s2 = s * s;
  const double body = std::exp(-s2) * (2.0 * s2 + 1.0) / (detail::sqrt_pi * s2) +
                      (4.0 * s2 * s2 + 4.0 * s2 - 1.0) / (2.0 * s2 * s) * std::erf(s);
  return body + wall;
}

/// Drag coefficient C_D (reference area pi a^2), S > 0. Check value C_D(1, 1) = 4.753749922.
inline double drag_coefficient(double s, double wall_to_gas_temperature = 1.0, double accommodation = 1.0) {
  require_positive("speed_ratio", s);
  return reduced_drag_coefficient(s, wall_to_gas_temperature, accommodation) / s;
}

/// S * St': finite for all S >= 0 (1/(4 sqrt(pi)) at S = 0). The closed form has no
/// cancellation; the series only avoids 0/0 at S -> 0.
inline double reduced_stanton_number(double s) {
  require_non_negative("speed_ratio", s);
  if (s < 0.1) return detail::stanton_series(s) / (4.0 * detail::sqrt_pi);
  if (s > 1e50) return 0.125 * s + 0.0625 / s;  // s^2 would overflow; the asymptote is exact there
  return (s * std::exp(-s * s) / detail::sqrt_pi + std::erf(s) * (s * s + 0.5)) / (8.0 * s);
}

/// Modified Stanton number St' per unit of the whole sphere area 4 pi a^2 (eq. 20), S > 0.
/// Check value St'(1) = 0.1839506173; large S: 1/8 + 1/(16 S^2).
inline double stanton_number(double s) {
  require_positive("speed_ratio", s);
  return reduced_stanton_number(s) / s;
}

/// Integrated complementary error function ierfc(S) = int_S^inf erfc = e^{-S^2}/sqrt(pi) - S erfc(S).
inline double ierfc(double s) noexcept { return std::exp(-s * s) / detail::sqrt_pi - s * std::erfc(s); }

/// Thermal recovery factor r'(S) (eq. 22 corrected): 8/3 at S = 0, 2 + 1/S^2 at large S.
/// Series below S = 0.1 (the closed form loses ~1/S^2 rounding errors there).
inline double recovery_factor(double s) {
  require_non_negative("speed_ratio", s);
  if (s < 0.1) return detail::recovery_series(s);
  if (s > 1e50) return 2.0 + 1.0 / (s * s);  // s^2 would overflow (inf/inf); the asymptote is exact there
  const double s2 = s * s;
  const double a = 1.0 + ierfc(s) / s;
  const double e = std::erf(s);
  return ((2.0 * s2 + 1.0) * a + (2.0 * s2 - 1.0) / (2.0 * s2) * e) / (s2 * a + 0.5 * e);
}

/// Ratio of specific heats gamma = (5 + zeta)/(3 + zeta) for zeta >= 0 internal degrees of
/// freedom (finite). zeta = -3 would divide by zero and zeta < -3 give gamma < 1; a negative
/// count of degrees of freedom is no gas at all, so any zeta < 0 is refused by name. A
/// constant expression for valid zeta; a refused one is a compile error there.
constexpr double heat_capacity_ratio(double internal_dof) {
  if (!(internal_dof >= 0.0 && internal_dof <= std::numeric_limits<double>::max()))
    regolith::detail::throw_invalid("internal_dof", internal_dof, ">= 0, finite");
  return (5.0 + internal_dof) / (3.0 + internal_dof);
}

/// Recovery (adiabatic-wall) temperature T_r = T [1 + r' (gamma-1)/(gamma+1) S^2] (eq. 21) [K].
inline double recovery_temperature(double gas_temperature, double s, double internal_dof) {
  require_positive("gas_temperature", gas_temperature);
  require_non_negative("internal_dof", internal_dof);
  const double g = heat_capacity_ratio(internal_dof);
  return gas_temperature * (1.0 + recovery_factor(s) * (g - 1.0) / (g + 1.0) * s * s);
}

// ---------------------------------------------------------------------------------------
// Sphere coefficient policies: closed form or look-up table (the reference tabulates).

/// A source of the three dimensionless sphere functions the exchange needs.
template <class C>
concept SphereCoefficients = requires(const C& c, double s) {
  { c.reduced_drag_body(s) } -> std::convertible_to<double>;  // S C_D without the re-emission term
  { c.reduced_stanton(s) } -> std::convertible_to<double>;    // S St'
  { c.recovery_factor(s) } -> std::convertible_to<double>;    // r'
};

/// The closed forms above, evaluated each call.
struct FreeMolecularSphere {
  [[nodiscard]] double reduced_drag_body(double s) const { return reduced_drag_coefficient(s, 0.0, 0.0); }
  [[nodiscard]] double reduced_stanton(double s) const { return reduced_stanton_number(s); }
  [[nodiscard]] double recovery_factor(double s) const { return coupling::recovery_factor(s); }
};

/// Look-up tables of the closed forms on [0, max_speed_ratio] (the reference's approach,
/// Fig. 3); beyond the table the closed forms are evaluated (they are cheap and exact there).
class TabulatedSphere {
 public:
  explicit TabulatedSphere(double max_speed_ratio = 20.0, std::size_t points = 2001,
                           Interpolation kind = Interpolation::linear)
      : s_max_(require_positive("max_speed_ratio", max_speed_ratio)),
        drag_([](double s) { return reduced_drag_coefficient(s, 0.0, 0.0); }, 0.0, s_max_, points, kind),
        stanton_([](double s) { return reduced_stanton_number(s); }, 0.0, s_max_, points, kind),
        recovery_([](double s) { return coupling::recovery_factor(s); }, 0.0, s_max_, points, kind) {}

  // S < 0 or NaN throw (the tables would clamp them to S = 0 silently).
  [[nodiscard]] double reduced_drag_body(double s) const {
    return s <= s_max_ ? drag_(check(s)) : reduced_drag_coefficient(s, 0.0, 0.0);
  }
  [[nodiscard]] double reduced_stanton(double s) const {
    return s <= s_max_ ? stanton_(check(s)) : reduced_stanton_number(s);
  }
  [[nodiscard]] double recovery_factor(double s) const {
    return s <= s_max_ ? recovery_(check(s)) : coupling::recovery_factor(s);
  }
  [[nodiscard]] const Table1D& drag_table() const noexcept { return drag_; }
  [[nodiscard]] const Table1D& stanton_table() const noexcept { return stanton_; }
  [[nodiscard]] const Table1D& recovery_table() const noexcept { return recovery_; }

 private:
  static double check(double s) {
    if (!(s >= 0.0)) [[unlikely]]
      detail::throw_negative_speed_ratio(s);
    return s;
  }
  double s_max_;
  Table1D drag_, stanton_, recovery_;
};

static_assert(SphereCoefficients<FreeMolecularSphere>);
static_assert(SphereCoefficients<TabulatedSphere>);

// ---------------------------------------------------------------------------------------
// Force and heat on one grain.

/// The gas a sphere sees: the local state of a DSMC cell (sampled, or read through a
/// gas::GasView). Named LocalGas so it is not confused with gas::GasState, the state a
/// region is loaded with.
struct LocalGas {
  double number_density;  ///< [1/m^3]
  double temperature;     ///< translational temperature [K]
  double molecular_mass;  ///< [kg]
  Vec3 velocity;          ///< bulk velocity U [m/s]
  double internal_dof;    ///< zeta: internal degrees of freedom excited (2 for N2 rotation, 3 for H2O)
};

/// Grain as the gas sees it.
struct SphereState {
  double radius;       ///< [m]
  Vec3 velocity;       ///< [m/s]
  double temperature;  ///< surface temperature T_w [K]
};

struct SphereExchange {
  Vec3 force;                       ///< drag on the grain [N], along U - V_p (eq. 4 with eq. 18)
  double heat_rate;                 ///< convective heat to the grain [W] (eq. 19 corrected)
  double speed_ratio;               ///< S
  double drag_coefficient_times_s;  ///< S C_D
};

/// Drag and heat on a sphere in free-molecular flow, finite for all S >= 0:
///   D = pi a^2 p S (S C_D),   p = n k T                        (= 1/2 rho |U_r|^2 pi a^2 C_D),
///   Q = alpha rho sqrt(2kT/m) c_p ((gamma+1)/gamma) 4 pi a^2 (S St') (T_r - T_w).
/// At S = 0 the drag is Epstein's and the heat is the free-molecular conduction limit.
namespace detail {
// Names the first bad field. Cold: runs only when check_exchange's quick test fails (it
// returns normally for a positive temperature below the smallest normal double, which the
// quick test refuses and require_positive accepts).
[[gnu::cold]] [[gnu::noinline]] inline void report_exchange(const LocalGas& gas, const SphereState& grain,
                                                            double accommodation) {
  require_non_negative("gas.number_density [m^-3]", gas.number_density);
  require_positive("gas.temperature [K]", gas.temperature);
  require_positive("gas.molecular_mass [kg]", gas.molecular_mass);
  require_non_negative("gas.internal_dof", gas.internal_dof);
  require_finite_components("gas.velocity [m/s]", gas.velocity);
  require_positive("grain.radius [m]", grain.radius);
  require_non_negative("grain.temperature [K]", grain.temperature);
  require_finite_components("grain.velocity [m/s]", grain.velocity);
  require_probability("accommodation", accommodation);
}
// The exchange is evaluated per grain and step, so its checks are one branch over
// independent branch-free comparisons (each false for NaN, the upper ones false for inf);
// the message is built only on failure.
inline void check_exchange(const LocalGas& gas, const SphereState& grain, double accommodation) {
  constexpr double big = std::numeric_limits<double>::max();
  const auto in = [](double x, double lo, double hi) { return (x >= lo) & (x <= hi); };
  const bool ok = in(gas.number_density, 0.0, big) & in(gas.temperature, 0x1p-1022, big) &
                  in(gas.molecular_mass, 0x1p-1074, big) & in(gas.internal_dof, 0.0, big) &
                  in(grain.radius, 0x1p-1074, big) & in(grain.temperature, 0.0, big) & in(accommodation, 0.0, 1.0) &
                  in(gas.velocity.x(), -big, big) & in(gas.velocity.y(), -big, big) & in(gas.velocity.z(), -big, big) &
                  in(grain.velocity.x(), -big, big) & in(grain.velocity.y(), -big, big) &
                  in(grain.velocity.z(), -big, big);
  if (!ok) [[unlikely]]
    report_exchange(gas, grain, accommodation);
}
}  // namespace detail

template <SphereCoefficients C>
[[nodiscard]] SphereExchange sphere_exchange(const C& coefficients, const LocalGas& gas, const SphereState& grain,
                                             double accommodation = 1.0) {
  const double k = constants::boltzmann;
  const double vmp = std::sqrt(2.0 * k * gas.temperature / gas.molecular_mass);
  const Vec3 relative = gas.velocity - grain.velocity;  // gas relative to the grain
  const double speed = relative.norm();
  const double s = speed / vmp;
  const double pressure = gas.number_density * k * gas.temperature;
  const double area = constants::pi * grain.radius * grain.radius;
  const double wall = accommodation * (2.0 * detail::sqrt_pi / 3.0) * std::sqrt(grain.temperature / gas.temperature);
  // Once per call, before the coefficients are evaluated: a gas at 0 K or a negative radius
  // would give NaN or a force of the wrong sign without a word. (After the plain arithmetic
  // above, which cannot fail: that order measured a little faster in bench_coupling_sphere.)
  detail::check_exchange(gas, grain, accommodation);
  const double scd = coefficients.reduced_drag_body(s) + wall;
  SphereExchange out;
  out.speed_ratio = s;
  out.drag_coefficient_times_s = scd;
  // pi a^2 p S (S C_D) along the unit relative vector = pi a^2 p (S C_D) relative / vmp.
  out.force = (area * pressure * scd / vmp) * relative;
  const double zeta = gas.internal_dof;
  const double gamma = heat_capacity_ratio(zeta);
  const double cp = 0.5 * (5.0 + zeta) * k / gas.molecular_mass;
  const double rho = gas.number_density * gas.molecular_mass;
  const double t_rec =
      gas.temperature * (1.0 + coefficients.recovery_factor(s) * (gamma - 1.0) / (gamma + 1.0) * s * s);
  out.heat_rate = accommodation * rho * vmp * cp * ((gamma + 1.0) / gamma) * 4.0 * area *
                  coefficients.reduced_stanton(s) * (t_rec - grain.temperature);
  return out;
}

/// Heat to the grain from the form of docs/physics-notes.md A that is finite at S = 0 (an
/// independent route to the same number, used to check sphere_exchange):
///   Q = pi a^2 alpha p sqrt(RT/2) {[2S^2 + 1 + (4+zeta)(1 - T_w/T)] G(S) - erf(S)/S},
///   G(S) = erf(S)(S^2 + 1/2)/S + e^{-S^2}/sqrt(pi).
inline double sphere_heat_rate_direct(const LocalGas& gas, const SphereState& grain, double accommodation = 1.0) {
  detail::check_exchange(gas, grain, accommodation);
  const double k = constants::boltzmann;
  const double r_gas = k / gas.molecular_mass;
  const double vmp = std::sqrt(2.0 * r_gas * gas.temperature);
  const double s = (gas.velocity - grain.velocity).norm() / vmp;
  const double erf_over_s = s < 1e-8 ? 2.0 / detail::sqrt_pi * (1.0 - s * s / 3.0) : std::erf(s) / s;
  const double g = erf_over_s * (s * s + 0.5) + std::exp(-s * s) / detail::sqrt_pi;
  const double p = gas.number_density * k * gas.temperature;
  return constants::pi * grain.radius * grain.radius * accommodation * p * std::sqrt(r_gas * gas.temperature / 2.0) *
         ((2.0 * s * s + 1.0 + (4.0 + gas.internal_dof) * (1.0 - grain.temperature / gas.temperature)) * g -
          erf_over_s);
}

}  // namespace regolith::coupling
