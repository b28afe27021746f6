// Regolith particle-size distributions: DeStefano 2022 section 2.4, eqs.
// 2.12-2.17 (mass-weighted log-normal of Carrier 2003 and its number-weighted form), 2.18-2.27
// (fit and statistics) and Table 3 (digitised data); section 4.2, eqs. 4.12-4.19 and Table 5
// (power-law descriptions of Koschny & Gruen 2001).
//
// The reference writes the log-normal for the diameter x in mm (mu = -2.649, sigma = 1.786);
// this header keeps mu and sigma in those units and takes and returns diameters in metres.
// Corrections (docs/physics-notes.md D): the statistics 2.20-2.27 are printed 10x too small, and the
// prefactor of eq. 2.17 is 1/2, not 1/(sigma sqrt(2 pi)).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <cmath>
#include <numbers>
#include <span>

#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"

namespace regolith::ejecta {

/// Table 3: digitised Carrier (2003) average curve: diameter [mm], cumulative percent by mass.
inline constexpr std::array<std::array<double, 2>, 40> carrier_2003_table{{
    {0.003380248352585, 5.17682028091534}, {0.003794441295246, 6.09401642297017}, {0.00451292465605, 7.2776812909626},
    {0.0053674729594, 8.4354410787182},    {0.006383732464611, 9.71063723021409}, {0.007592176031253, 11.2086170717467},
    {0.009029116435596, 12.9190185712213}, {0.010737989052827, 14.65100763756},   {0.012769865152208, 16.6247774527757},
    {0.015185144104918, 19.116648872728},  {0.018057261192048, 21.6025237463292}, {0.02136872870221, 24.2948870610798},
    {0.025044648784976, 27.0334149904509}, {0.029494364580794, 29.8741284657866}, {0.033098954040892, 32.8807708128992},
    {0.037145453042138, 35.6150479687852}, {0.042499223173782, 38.2089250804786}, {0.048155933590968, 41.1181012805662},
    {0.054042887826956, 43.8970091889745}, {0.060942690951498, 46.6685810695819}, {0.068720899309714, 49.7075873197331},
    {0.077869796000019, 52.4248808897808}, {0.087812953450079, 55.0874612212659}, {0.098550426314892, 57.6779504306929},
    {0.112206724061769, 60.6265864834011}, {0.127759476997186, 63.3415731364729}, {0.145465039759366, 66.2037864789212},
    {0.168035843630453, 69.131911259623},  {0.19411176280305, 71.9484525505802},  {0.222083419318477, 74.7285290349147},
    {0.259044020108005, 77.2129935126797}, {0.30803890584547, 79.7150699642405},  {0.366294873918129, 82.3305792671413},
    {0.435590409221425, 84.5720349114709}, {0.518029785192508, 86.3256115446736}, {0.616085725364177, 87.9108051563369},
    {0.732705596850257, 89.4631856663669}, {0.871382022892136, 91.1718601604924}, {1.03629488039837, 92.9535006306183},
    {1.23245384670266, 94.5235829454768},
}};

/// Mean, median and mode of a log-normal [m].
struct SizeStatistics {
  double mean, median, mode;
};

/// Mass-weighted log-normal size distribution of the regolith (eqs. 2.12-2.13), with its
/// number-weighted companion (2.15-2.17, 2.23-2.27).
class RegolithSizeDistribution {
 public:
  static constexpr double mu_carrier = -2.649, sigma_carrier = 1.786;  // eqs. 2.18-2.19 (x in mm)

  explicit RegolithSizeDistribution(double mu_ln_mm = mu_carrier, double sigma_ln_mm = sigma_carrier,
                                    double particle_density = 3100.0)
      : mu_(require_finite("mu", mu_ln_mm)),
        sigma_(require_positive("sigma", sigma_ln_mm)),
        rho_p_(require_positive("particle_density", particle_density)) {}

  [[nodiscard]] double mu() const noexcept { return mu_; }
  [[nodiscard]] double sigma() const noexcept { return sigma_; }
  [[nodiscard]] double particle_density() const noexcept { return rho_p_; }
  /// mu* = mu - 3 sigma^2 of the number-weighted distribution (2.23).
  [[nodiscard]] double mu_number() const noexcept { return mu_ - 3.0 * sigma_ * sigma_; }

  /// Eq. 2.12: mass fraction in grains larger than diameter d [m].
  [[nodiscard]] double mass_fraction_above(double d) const {
    return 0.5 * std::erfc((log_mm(d) - mu_) / (std::numbers::sqrt2 * sigma_));
  }
  /// Mass fraction finer than d (the "percent passing" of Table 3, as a fraction).
  [[nodiscard]] double mass_fraction_below(double d) const { return 1.0 - mass_fraction_above(d); }
  /// Eq. 2.13: mass-weighted PDF per metre of diameter.
  [[nodiscard]] double mass_pdf(double d) const {
    const double z = (log_mm(d) - mu_) / sigma_;
    return std::exp(-0.5 * z * z) / (sigma_ * std::sqrt(2 * std::numbers::pi) * d);
  }
  /// Eq. 2.15: number of grains per kg of regolith per metre of diameter.
  [[nodiscard]] double number_pdf_per_kg(double d) const {
    return mass_pdf(d) / (std::numbers::pi / 6.0 * rho_p_ * d * d * d);
  }
  /// Eq. 2.17 with its corrected prefactor 1/2: grains larger than d per kg of regolith,
  /// (6 / (pi rho x_0^3)) exp(-3 mu + 9 sigma^2 / 2) (1/2) erfc((ln x - mu + 3 sigma^2)/(sqrt 2 sigma)),
  /// x_0 = 1 mm.
  [[nodiscard]] double number_above_per_kg(double d) const {
    return number_per_kg_total() * 0.5 * std::erfc((log_mm(d) - mu_number()) / (std::numbers::sqrt2 * sigma_));
  }
  /// Grains per kg with diameters in [d_lo, d_hi] (difference of erfc without cancellation).
  [[nodiscard]] double number_between_per_kg(double d_lo, double d_hi) const {
    require_ordered("d_lo [m]", d_lo, "d_hi [m]", d_hi, true);
    const double a = (log_mm(d_lo) - mu_number()) / (std::numbers::sqrt2 * sigma_);
    const double b = (log_mm(d_hi) - mu_number()) / (std::numbers::sqrt2 * sigma_);
    const double frac = (a > 0.0) ? 0.5 * (std::erfc(a) - std::erfc(b)) : 0.5 * (std::erfc(-b) - std::erfc(-a));
    return number_per_kg_total() * frac;
  }
  /// All grains per kg (the integral of 2.15 over every size).
  [[nodiscard]] double number_per_kg_total() const noexcept {
    const double x0 = 1e-3;  // 1 mm in m: the unit the fit uses
    return 6.0 / (std::numbers::pi * rho_p_ * x0 * x0 * x0) * std::exp(-3.0 * mu_ + 4.5 * sigma_ * sigma_);
  }
  /// Eqs. 2.20-2.22 (mass-weighted) [m].
  [[nodiscard]] SizeStatistics mass_weighted_statistics() const noexcept { return stats(mu_); }
  /// Eqs. 2.25-2.27 (number-weighted) [m].
  [[nodiscard]] SizeStatistics number_weighted_statistics() const noexcept { return stats(mu_number()); }

  /// A diameter [m] drawn by mass (a grain chosen by picking a random kilogram's worth).
  [[nodiscard]] double sample_by_mass(Rng& rng) const { return 1e-3 * std::exp(mu_ + sigma_ * rng.normal()); }
  /// A diameter [m] drawn by number, restricted to [d_lo, d_hi] (inverse CDF).
  [[nodiscard]] double sample_by_number(Rng& rng, double d_lo, double d_hi) const {
    require_ordered("d_lo [m]", d_lo, "d_hi [m]", d_hi, true);
    const boost::math::normal n(mu_number(), sigma_);
    const double lo = log_mm(d_lo), hi = log_mm(d_hi);
    // Work in the upper tail when the window sits there, so the CDF keeps its digits.
    const double q_lo = boost::math::cdf(boost::math::complement(n, lo));
    const double q_hi = boost::math::cdf(boost::math::complement(n, hi));
    // A window so far in the tail that it holds no probability in double precision would
    // reach Boost's quantile at 0 (an overflow_error): refused here with our own error.
    if (!(q_lo > 0.0))
      regolith::detail::throw_invalid("d_lo [m]", d_lo, "a diameter with a non-zero number fraction above it");
    const double q = q_hi + (q_lo - q_hi) * rng.uniform_pos();
    const double x = boost::math::quantile(boost::math::complement(n, std::min(q, 1.0)));
    return std::clamp(1e-3 * std::exp(x), d_lo, d_hi);
  }

 private:
  [[nodiscard]] static double log_mm(double d) { return std::log(1e3 * require_positive("diameter", d)); }
  [[nodiscard]] SizeStatistics stats(double m) const noexcept {
    const double s2 = sigma_ * sigma_;
    return {1e-3 * std::exp(m + 0.5 * s2), 1e-3 * std::exp(m), 1e-3 * std::exp(m - s2)};
  }
  double mu_, sigma_, rho_p_;
};

/// Diameter [m] of a sphere of mass [kg] and density [kg/m^3] (inverse of eq. 2.14).
[[nodiscard]] inline double sphere_diameter(double mass, double density) {
  require_positive("mass", mass);
  require_positive("density", density);
  return std::cbrt(6.0 * mass / (std::numbers::pi * density));
}
/// Eq. 2.14: mass [kg] of a sphere of diameter d [m].
[[nodiscard]] inline double sphere_mass(double diameter, double density) {
  require_non_negative("diameter", diameter);
  require_positive("density", density);
  return std::numbers::pi / 6.0 * density * diameter * diameter * diameter;
}

/// Least-squares fit of the log-normal mass CDF to (diameter [mm], cumulative mass percent) data,
/// as the reference does with Table 3: Gauss-Newton on the CDF residuals, started from the probit
/// regression. Returns {mu, sigma} (ln of mm).
struct LogNormalFit {
  double mu, sigma, rms_percent;
};
[[nodiscard]] inline LogNormalFit fit_log_normal_mass_cdf(std::span<const std::array<double, 2>> data) {
  require(data.size() >= 3, "fit_log_normal_mass_cdf needs at least 3 points");
  for (const auto& p : data) {
    require_positive("fit_log_normal_mass_cdf diameter", p[0]);
    // 0 and 100 percent have infinite normal quantiles (Boost would throw overflow_error).
    require_in_open("fit_log_normal_mass_cdf percent finer", p[1], 0.0, 100.0);
  }
  const boost::math::normal unit;
  // Probit start: Phi^-1(P) = (ln x - mu) / sigma is linear in ln x.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(data.size());
  for (const auto& p : data) {
    const double x = std::log(p[0]), y = boost::math::quantile(unit, p[1] / 100.0);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double icpt = (sy - slope * sx) / n;
  double sigma = 1.0 / slope, mu = -icpt / slope;
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix2d jtj = Eigen::Matrix2d::Zero();
    Eigen::Vector2d jtr = Eigen::Vector2d::Zero();
    for (const auto& p : data) {
      const double z = (std::log(p[0]) - mu) / sigma;
      const double r = 100.0 * boost::math::cdf(unit, z) - p[1];
      const double dens = 100.0 * boost::math::pdf(unit, z);
      const Eigen::Vector2d j(-dens / sigma, -dens * z / sigma);
      jtj += j * j.transpose();
      jtr += j * r;
    }
    const Eigen::Vector2d step = jtj.ldlt().solve(-jtr);
    mu += step[0];
    sigma += step[1];
    if (step.norm() < 1e-14) break;
  }
  double ss = 0;
  for (const auto& p : data) {
    const double r = 100.0 * boost::math::cdf(unit, (std::log(p[0]) - mu) / sigma) - p[1];
    ss += r * r;
  }
  return {mu, sigma, std::sqrt(ss / n)};
}

// ---------------------------------------------------------------------------------------
// Power-law descriptions (4.12-4.19, Table 5)
// ---------------------------------------------------------------------------------------

/// Indices of the four power-law descriptions of Koschny & Gruen (2001):
/// m_cum(<=d) ~ d^alpha (4.12), N_cum(>=m) ~ m^-beta (4.13), N_cum(>=d) ~ d^gamma (4.14),
/// m_cum(<=m) ~ m^delta (4.15), linked by 4.16-4.19.
struct PowerLawIndices {
  double alpha, beta, gamma, delta;
  [[nodiscard]] static constexpr PowerLawIndices from_alpha(double a) noexcept {
    return {a, 1.0 - a / 3.0, a - 3.0, a / 3.0};  // 4.17, 4.18, 4.19
  }
  [[nodiscard]] static constexpr PowerLawIndices from_beta(double b) noexcept { return from_alpha(3.0 * (1.0 - b)); }
  [[nodiscard]] static constexpr PowerLawIndices from_gamma(double g) noexcept { return from_alpha(g + 3.0); }
};

/// Table 5 rows with a single originally quoted index (bold in the reference).
namespace table5 {
inline constexpr PowerLawIndices granite = PowerLawIndices::from_alpha(0.44);
inline constexpr PowerLawIndices gabbro = PowerLawIndices::from_alpha(1.41);
inline constexpr PowerLawIndices alumina = PowerLawIndices::from_alpha(1.08);
inline constexpr PowerLawIndices water_ice = PowerLawIndices::from_alpha(1.3);
inline constexpr PowerLawIndices porous_ice_silicate = PowerLawIndices::from_alpha(1.8);
inline constexpr PowerLawIndices compact_ice_silicate = PowerLawIndices::from_alpha(1.4);
inline constexpr PowerLawIndices basalt_cour_palais_1969 = PowerLawIndices::from_beta(1.2);
inline constexpr PowerLawIndices apollo_carrier_2003 = PowerLawIndices::from_gamma(-3.55);
}  // namespace table5

}  // namespace regolith::ejecta
