// Lunar regolith properties: DeStefano 2022 section 2.1-2.3, Table 1
// (porosity), eqs. 2.1-2.4 (bulk density and its depth average), 2.7 and 2.9 (volume averages
// over an ellipsoidal and a paraboloidal crater), 2.10-2.11 (shear strength and its paraboloid
// average), and the particle densities the DSNE recommends.
//
// The fits are in the reference's units (depth in cm, density in g/cm^3, strength in kPa);
// every function here takes SI (depth in m) and returns SI (kg/m^3, Pa).
#pragma once

#include <array>
#include <boost/math/quadrature/gauss.hpp>
#include <cmath>

#include "regolith/core/errors.hpp"

namespace regolith::ejecta {

/// Particle (grain) densities [kg/m^3] (section 2.2).
namespace particle_density {
inline constexpr double dsne_average = 3100.0;  ///< DSNE value for the whole Moon
inline constexpr double highlands = 2750.0;     ///< +/- 100
inline constexpr double mare = 3350.0;          ///< +/- 100
}  // namespace particle_density

/// One row of Table 1: average porosity over a depth range.
struct PorosityRange {
  double depth_top;     ///< [m]
  double depth_bottom;  ///< [m]
  double porosity;      ///< fraction of void volume
  double uncertainty;   ///< one-sigma, same units as porosity
};
/// Table 1 (DSNE Table 3.4.2.3.4-1 / Lunar Sourcebook Table 9.5).
inline constexpr std::array<PorosityRange, 4> porosity_table{
    {{0.0, 0.15, 0.52, 0.02}, {0.0, 0.30, 0.49, 0.02}, {0.30, 0.60, 0.44, 0.02}, {0.0, 0.60, 0.46, 0.02}}};

/// Eq. 2.1: bulk density from particle density and porosity.
[[nodiscard]] inline double bulk_density_from_porosity(double particle_density, double porosity) {
  require_positive("particle_density", particle_density);
  require_in_range("porosity", porosity, 0.0, 1.0 - 1e-16, "[0, 1)");
  return particle_density * (1.0 - porosity);
}

namespace detail {
inline constexpr double rho_inf_gcc = 1.92, fit_a_cm = 12.2, fit_b_cm = 18.0;
inline double check_depth(double depth) { return require_non_negative("depth", depth); }
// Volume average of f(z') over a crater of depth z whose cross-section area falls off with
// depth as w(z'/z), by 30-point Gauss-Legendre (used below 1 cm, where the closed forms cancel).
template <class F, class W>
double crater_average(F f, W w, double z) {
  boost::math::quadrature::gauss<double, 30> q;
  const double num = q.integrate([&](double t) { return f(t * z) * w(t); }, 0.0, 1.0);
  const double den = q.integrate(w, 0.0, 1.0);
  return num / den;
}
}  // namespace detail

/// Eq. 2.2: bulk density [kg/m^3] at depth [m]: 1.92 (z + 12.2) / (z + 18) g/cm^3, z in cm.
[[nodiscard]] inline double bulk_density(double depth) {
  const double z = 100.0 * detail::check_depth(depth);
  return 1000.0 * detail::rho_inf_gcc * (z + detail::fit_a_cm) / (z + detail::fit_b_cm);
}

/// Eq. 2.4: average of 2.2 over depths 0..z [kg/m^3], 1.92 [1 - 5.8 ln(1 + z/18) / z].
[[nodiscard]] inline double bulk_density_depth_average(double depth) {
  const double z = 100.0 * detail::check_depth(depth);
  if (z == 0.0) return bulk_density(0.0);
  const double d = detail::fit_b_cm - detail::fit_a_cm;  // 5.8
  return 1000.0 * detail::rho_inf_gcc * (1.0 - d * std::log1p(z / detail::fit_b_cm) / z);
}

/// Eq. 2.7: average of 2.2 over a half-ellipsoidal crater of depth z [kg/m^3]. The closed form
/// cancels to ~(18 cm / z)^3 eps, so below z = 1 cm the integral is done by quadrature.
[[nodiscard]] inline double bulk_density_ellipsoid_average(double depth) {
  const double z = 100.0 * detail::check_depth(depth);
  if (z < 1.0) {
    if (z == 0.0) return bulk_density(0.0);
    return detail::crater_average([](double zp) { return bulk_density(zp / 100.0); },
                                  [](double t) { return 1.0 - t * t; }, z);
  }
  const double a = detail::fit_a_cm, b = detail::fit_b_cm;
  const double bracket = z * (6 * a * b - 6 * b * b - 3 * a * z + 3 * b * z + 4 * z * z) +
                         6 * (a - b) * (b * b - z * z) * std::log(b / (z + b));
  return 1000.0 * detail::rho_inf_gcc / (4.0 * z * z * z) * bracket;
}

/// Eq. 2.9: average of 2.2 over a paraboloidal crater of depth z [kg/m^3] (the shape the
/// model uses for the ejected mass). Quadrature below z = 1 cm, as for 2.7.
[[nodiscard]] inline double bulk_density_paraboloid_average(double depth) {
  const double z = 100.0 * detail::check_depth(depth);
  if (z < 1.0) {
    if (z == 0.0) return bulk_density(0.0);
    return detail::crater_average([](double zp) { return bulk_density(zp / 100.0); }, [](double t) { return 1.0 - t; },
                                  z);
  }
  const double a = detail::fit_a_cm, b = detail::fit_b_cm;
  const double bracket = b - a + 0.5 * z - (a - b) * (b + z) * std::log(b / (z + b)) / z;
  return 1000.0 * detail::rho_inf_gcc / (0.5 * z) * bracket;
}

/// Eq. 2.10: average shear strength [Pa] at depth [m] (piecewise linear fit to Fig. 3).
[[nodiscard]] inline double shear_strength(double depth) {
  const double z = 100.0 * detail::check_depth(depth);
  double kpa;
  if (z < 50.0)
    kpa = z / 45.55 + 1.288;
  else if (z < 250.0)
    kpa = z / 40.21 + 1.144;
  else
    kpa = z / 46.06 + 1.942;
  return 1000.0 * kpa;
}

/// Eq. 2.11 as printed [Pa]. Its 1/z and 1/z^2 coefficients are rounded (7.163 and 118.33 where
/// the exact average of 2.10 gives 7.111 and 117.04): within 3e-4 of the exact average.
[[nodiscard]] inline double shear_strength_paraboloid_average_printed(double depth) {
  const double z = 100.0 * detail::check_depth(depth);
  double kpa;
  if (z < 50.0)
    kpa = z / 136.65 + 1.288;
  else if (z < 250.0)
    kpa = z / 120.63 + 1.144 + 7.163 / z - 118.33 / (z * z);
  else
    kpa = z / 138.18 + 1.942 - 194.81 / z + 16902.0 / (z * z);
  return 1000.0 * kpa;
}

/// Shear strength of eq. 2.10 averaged over a paraboloidal crater of depth z [Pa]: the exact
/// integral of the piecewise-linear fit with weight (1 - z'/z), which is what eq. 2.11 prints
/// with rounded coefficients.
[[nodiscard]] inline double shear_strength_paraboloid_average(double depth) {
  const double z = 100.0 * detail::check_depth(depth);
  if (z == 0.0) return shear_strength(0.0);
  struct Piece {
    double top, bottom, inv_slope, offset;
  };
  constexpr std::array<Piece, 3> pieces{
      {{0.0, 50.0, 45.55, 1.288}, {50.0, 250.0, 40.21, 1.144}, {250.0, 1e300, 46.06, 1.942}}};
  // Antiderivative of (x/A + B)(1 - x/z).
  auto prim = [z](const Piece& p, double x) {
    return x * x / (2 * p.inv_slope) + p.offset * x - x * x * x / (3 * p.inv_slope * z) - p.offset * x * x / (2 * z);
  };
  double sum = 0.0;
  for (const auto& p : pieces) {
    const double hi = std::min(p.bottom, z);
    if (hi <= p.top) break;
    sum += prim(p, hi) - prim(p, p.top);
  }
  return 1000.0 * sum / (0.5 * z);
}

}  // namespace regolith::ejecta
