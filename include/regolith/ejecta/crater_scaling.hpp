// Crater and ejecta scaling of Housen & Holsapple (2011): DeStefano 2022
// section 5, eqs. 5.1 (strength-regime radius), 5.2 (gravity-regime radius), 5.3-5.4 (ejecta
// speed and mass faster than that speed vs launch position x), 5.5 (maximum speed), 5.6 (total
// ejected mass), and Table 6 (material constants; the model's choice for regolith is SFA).
//
// Regime rule (the reference does not state one; docs/physics-notes.md D): R = min(R_strength,
// R_gravity), so the radius is continuous at the transition. n2 switches there from n2,S = 1 to
// n2,G, so the total ejected mass k rho (n2 R)^3 jumps by (n2,G)^3 across it. No ejecta when
// n1 a >= n2 R (the crater is smaller than the launch zone).
// U is the normal component of the impact speed (section 5.1, footnote 17).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string_view>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::ejecta {

/// One column of Table 6 (Housen & Holsapple 2011, Table 3) with the common nu, n1, n2,S.
struct ScalingMaterial {
  std::string_view name;
  double porosity;
  double mu, c1, k, h1;
  double h2;  ///< NaN when the material has no strength regime
  double n2_gravity;
  double p;
  double strength;  ///< Y [Pa]; 0: gravity regime only
  double nu = 0.4, n1 = 1.2, n2_strength = 1.0;
  [[nodiscard]] bool has_strength() const noexcept { return strength > 0.0 && !std::isnan(h2); }
};

namespace materials {
inline constexpr double none = std::numeric_limits<double>::quiet_NaN();
// Entries marked *1-*3 in Table 6 (H1 for rock, WCB, SFA, PS; n2,G for WCB, SFA, PS) are the
// reference's fill-ins, not Housen & Holsapple's values.
inline constexpr ScalingMaterial water{"water (C1)", 0.0, 0.55, 1.5, 0.2, 0.68, none, 1.5, 0.5, 0.0};
inline constexpr ScalingMaterial rock{"rock (C2)", 0.0, 0.55, 1.5, 0.3, 0.68, 1.2, 1.5, 0.5, 30e6};
inline constexpr ScalingMaterial weakly_cemented_basalt{
    "weakly cemented basalt (C3)", 0.20, 0.46, 0.18, 0.3, 0.5, 0.38, 1.3, 0.3, 0.45e6};
inline constexpr ScalingMaterial sand{"sand (C4, C5)", 0.35, 0.41, 0.55, 0.3, 0.59, none, 1.3, 0.3, 0.0};
inline constexpr ScalingMaterial glass_micro_spheres{
    "glass micro-spheres (C6)", 0.36, 0.45, 1.0, 0.5, 0.8, none, 1.3, 0.3, 0.0};
inline constexpr ScalingMaterial sand_fly_ash{"sand/fly ash (C7)", 0.45, 0.4, 0.55, 0.3, 0.59, 0.4, 1.2, 0.3, 4e3};
inline constexpr ScalingMaterial perlite_sand{"perlite/sand (C8)", 0.60, 0.35, 0.6, 0.32, 0.59, 0.81, 1.2, 0.2, 2e3};
/// The model's regolith: SFA (porosity 45%, close to the 46 +/- 2% of Table 1).
inline constexpr ScalingMaterial regolith = sand_fly_ash;
}  // namespace materials

enum class CraterRegime { strength, gravity };
/// How to combine the two regimes: the smaller radius (default), or force one of them.
enum class RegimeRule { minimum, strength_only, gravity_only };

/// Impactor and target for one impact (SI). Fill it by name, in this order (C++20 designated
/// initialisers), so that the four similar doubles cannot be swapped unseen:
///   ImpactConditions{.impactor_mass = 1e-6, .impactor_density = 1000, .normal_speed = 14e3,
///                    .target_density = 1500}
/// The first four have no default: leaving one out is a -Wmissing-field-initializers warning.
/// target_strength left empty takes the material's Y (ScalingMaterial::strength); set it for a
/// depth-dependent strength (eq. 2.11).
struct ImpactConditions {
  double impactor_mass;                            ///< m [kg]
  double impactor_density;                         ///< delta [kg/m^3]
  double normal_speed;                             ///< U [m/s]: normal component of the impact velocity
  double target_density;                           ///< rho [kg/m^3]
  std::optional<double> target_strength{};         ///< Y [Pa]; empty: the material's value
  double gravity = lunar::surface_gravity_quoted;  ///< g [m/s^2]
};

/// The target strength Y [Pa] of an impact: its own, or the material's when it has none.
[[nodiscard]] inline double target_strength(const ScalingMaterial& mat, const ImpactConditions& c) noexcept {
  return c.target_strength.value_or(mat.strength);
}

[[nodiscard]] inline double impactor_radius(double mass, double density) {
  return std::cbrt(3.0 * require_positive("impactor mass", mass) /
                   (4.0 * std::numbers::pi * require_positive("impactor density", density)));
}

/// Eq. 5.1: strength-regime crater radius [m].
[[nodiscard]] inline double crater_radius_strength(const ScalingMaterial& mat, const ImpactConditions& c) {
  require(mat.has_strength(), "crater_radius_strength: material has no strength regime (Y = 0 or no H2)");
  require_positive("impactor_mass", c.impactor_mass);
  require_positive("impactor_density", c.impactor_density);
  require_positive("target_density", c.target_density);
  require_positive("normal_speed", c.normal_speed);
  const double strength = require_positive("target_strength", target_strength(mat, c));
  const double ratio = c.target_density / c.impactor_density;
  const double pi3 = strength / (c.target_density * c.normal_speed * c.normal_speed);
  return std::cbrt(c.impactor_mass / c.target_density) * mat.h2 * std::pow(ratio, (1.0 - 3.0 * mat.nu) / 3.0) *
         std::pow(pi3, -0.5 * mat.mu);
}

/// Eq. 5.2: gravity-regime crater radius [m] (a = impactor radius).
[[nodiscard]] inline double crater_radius_gravity(const ScalingMaterial& mat, const ImpactConditions& c) {
  require_positive("target_density", c.target_density);
  require_positive("normal_speed", c.normal_speed);
  require_positive("gravity", c.gravity);
  const double a = impactor_radius(c.impactor_mass, c.impactor_density);
  const double ratio = c.target_density / c.impactor_density;
  const double pi2 = c.gravity * a / (c.normal_speed * c.normal_speed);
  return std::cbrt(c.impactor_mass / c.target_density) * mat.h1 *
         std::pow(ratio, (2.0 + mat.mu - 6.0 * mat.nu) / (3.0 * (2.0 + mat.mu))) *
         std::pow(pi2, -mat.mu / (2.0 + mat.mu));
}

/// A crater and its ejecta scaling (5.3-5.6).
class Crater {
 public:
  Crater(const ScalingMaterial& mat, const ImpactConditions& c, RegimeRule rule = RegimeRule::minimum)
      : mat_(mat), c_(c) {
    // The material's constants (Table 1 style, or a user's own set).
    require_fraction("ScalingMaterial::porosity", mat.porosity);
    require_in_open("ScalingMaterial::mu", mat.mu, 0.0, 1.0);
    require_positive("ScalingMaterial::c1", mat.c1);
    require_positive("ScalingMaterial::k", mat.k);
    require_positive("ScalingMaterial::h1", mat.h1);
    require_positive("ScalingMaterial::n1", mat.n1);
    require_positive("ScalingMaterial::n2_gravity", mat.n2_gravity);
    require_non_negative("ScalingMaterial::p", mat.p);
    require_non_negative("ScalingMaterial::nu", mat.nu);
    require_non_negative("ScalingMaterial::strength", mat.strength);
    c_.target_strength = ejecta::target_strength(mat, c);  // conditions() always states the Y used
    require_positive("impactor_mass", c.impactor_mass);
    require_positive("impactor_density", c.impactor_density);
    require_positive("normal_speed", c.normal_speed);
    require_positive("target_density", c.target_density);
    require_non_negative("target_strength", *c_.target_strength);
    a_ = ejecta::impactor_radius(c.impactor_mass, c.impactor_density);
    const double rg = crater_radius_gravity(mat, c);
    const bool strength_ok = mat.has_strength() && *c_.target_strength > 0.0;
    const double rs = strength_ok ? crater_radius_strength(mat, c_) : std::numeric_limits<double>::infinity();
    if (rule == RegimeRule::strength_only) require(strength_ok, "RegimeRule::strength_only needs a strength regime");
    if (rule == RegimeRule::gravity_only || (rule == RegimeRule::minimum && rg <= rs)) {
      radius_ = rg;
      regime_ = CraterRegime::gravity;
      n2_ = mat.n2_gravity;
    } else {
      radius_ = rs;
      regime_ = CraterRegime::strength;
      n2_ = mat.n2_strength;
    }
    ratio_ = c.target_density / c.impactor_density;
  }

  [[nodiscard]] double radius() const noexcept { return radius_; }
  [[nodiscard]] CraterRegime regime() const noexcept { return regime_; }
  [[nodiscard]] double impactor_radius() const noexcept { return a_; }
  [[nodiscard]] double n2() const noexcept { return n2_; }
  [[nodiscard]] const ScalingMaterial& material() const noexcept { return mat_; }
  [[nodiscard]] const ImpactConditions& conditions() const noexcept { return c_; }
  /// Launch positions span [n1 a, n2 R]; empty (no ejecta) if n1 a >= n2 R.
  [[nodiscard]] bool has_ejecta() const noexcept { return mat_.n1 * a_ < n2_ * radius_; }
  [[nodiscard]] double x_min() const noexcept { return mat_.n1 * a_; }
  [[nodiscard]] double x_max() const noexcept { return n2_ * radius_; }

  /// Eq. 5.3: ejecta speed [m/s] launched at distance x [m] from the crater centre.
  [[nodiscard]] double speed_at(double x) const noexcept {
    if (x >= x_max()) return 0.0;
    return c_.normal_speed * mat_.c1 * std::pow(x / a_ * std::pow(ratio_, mat_.nu), -1.0 / mat_.mu) *
           std::pow(1.0 - x / x_max(), mat_.p);
  }
  /// Eq. 5.4: ejected mass [kg] launched inside x (= mass faster than speed_at(x)).
  [[nodiscard]] double mass_inside(double x) const noexcept {
    const double u = x / a_, n1 = mat_.n1;
    return c_.impactor_mass * 3.0 * mat_.k / (4.0 * std::numbers::pi) * ratio_ * (u * u * u - n1 * n1 * n1);
  }
  /// Eq. 5.5: the largest ejecta speed [m/s], at x = n1 a (0 without ejecta).
  [[nodiscard]] double max_speed() const noexcept { return has_ejecta() ? speed_at(x_min()) : 0.0; }
  /// Eq. 5.6: total ejected mass [kg] (0 without ejecta).
  [[nodiscard]] double total_mass() const noexcept { return has_ejecta() ? mass_inside(x_max()) : 0.0; }
  /// Launch position [m] whose ejecta leave at speed v: inverse of 5.3 by Newton's method on
  /// ln v(x), safeguarded by bisection (ln v falls monotonically from x_min to x_max).
  /// x_max for v <= 0, x_min for v >= v_max.
  [[nodiscard]] double position_for_speed(double v) const {
    if (std::isnan(v)) [[unlikely]]
      regolith::detail::throw_invalid("ejecta speed v", v, "not NaN");
    if (v <= 0.0) return x_max();
    const double vmax = max_speed();
    if (v >= vmax) return x_min();
    const double target = std::log(v), lo0 = x_min(), hi0 = x_max();
    double lo = lo0, hi = hi0;
    // Start from the power-law core, clamped into the bracket.
    double x = std::clamp(lo0 * std::pow(v / vmax, -mat_.mu), lo0, 0.5 * (lo0 + hi0));
    for (int it = 0; it < 100; ++it) {
      const double g = std::log(speed_at(x)) - target;  // > 0 left of the root
      if (g > 0.0)
        lo = x;
      else
        hi = x;
      const double dg = -1.0 / (mat_.mu * x) - mat_.p / (hi0 - x);
      double xn = x - g / dg;
      if (!(xn > lo && xn < hi)) xn = 0.5 * (lo + hi);
      if (std::abs(xn - x) <= 1e-15 * x || hi - lo <= 1e-15 * hi) return xn;
      x = xn;
    }
    return x;
  }
  /// Mass [kg] ejected faster than v (5.3-5.4 combined).
  [[nodiscard]] double mass_faster_than(double v) const {
    if (!has_ejecta()) return 0.0;
    return mass_inside(position_for_speed(v));
  }
  /// The power-law core of 5.3-5.4 (docs/physics-notes.md D): M(>v)/m = (3k/4pi)(rho/delta)^(1-3nu) (v/(C1 U))^(-3 mu),
  /// the limit n1 a << x << n2 R.
  [[nodiscard]] double mass_faster_than_power_law(double v) const noexcept {
    return c_.impactor_mass * 3.0 * mat_.k / (4.0 * std::numbers::pi) * std::pow(ratio_, 1.0 - 3.0 * mat_.nu) *
           std::pow(v / (mat_.c1 * c_.normal_speed), -3.0 * mat_.mu);
  }

 private:
  ScalingMaterial mat_;
  ImpactConditions c_;
  double a_ = 0, radius_ = 0, n2_ = 1, ratio_ = 1;
  CraterRegime regime_ = CraterRegime::gravity;
};

}  // namespace regolith::ejecta
