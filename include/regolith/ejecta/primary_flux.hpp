// Primary meteoroid environment: DeStefano 2022 section 3, eqs. 3.1 (isotropic
// impact-angle law), 3.2 with the fitted constants of Figs. 11-12 (meteoroid bulk densities),
// 3.3 (Gruen et al. 1985 interplanetary flux), 3.4-3.5 (NEO flux and largest impactor).
//
// The reference's own speeds come from MEM runs that this library cannot reproduce. The default
// isotropic environment therefore uses a published sporadic speed distribution:
//   NASA SSP 30425 Rev. B (1994) / Anderson & Smith, NASA TM-4527 (1994), the Kessler/Taylor
//   distribution at 100 km above Earth (11.1 <= v < 16.3 km/s: 0.112; 16.3 <= v < 55:
//   3.328e5 v^-5.34; 55 <= v <= 72.2: 1.695e-4; per km/s),
// moved to the Moon by energy conservation (v_inf^2 = v_E^2 - v_esc,E^2 with v_esc,E = 11.1 km/s,
// v_M^2 = v_inf^2 + v_esc,M^2) and re-weighted by the ratio of gravitational focusing factors
// (1 + v_esc^2 / v_inf^2) of Moon and Earth, as ECSS-E-ST-10-04C annex C does for other altitudes.
//
// A user's tabulated environment (speed x impact zenith x azimuth x flux, e.g. MEM output written
// as CSV) replaces the default through TabulatedPrimary; both satisfy PrimarySource.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <numbers>
#include <string>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"
#include "regolith/io/csv.hpp"

namespace regolith::ejecta {

inline constexpr double seconds_per_year = 365.25 * 86400.0;

/// Eq. 3.3: Gruen et al. (1985) cumulative flux [1/(m^2 s)] of meteoroids of mass >= m [kg]
/// (the law is written for m in grams; converted here).
[[nodiscard]] inline double grun_flux(double mass) {
  const double m = 1e3 * require_positive("meteoroid mass", mass);
  const double t1 = std::pow(2.2e3 * std::pow(m, 0.306) + 15.0, -4.38);
  const double t2 = 1.3e-9 * std::pow(m + 1e11 * m * m + 1e27 * m * m * m * m, -0.36);
  const double t3 = 1.3e-16 * std::pow(m + 1e6 * m * m, -0.85);
  return t1 + t2 + t3;
}
/// -d(grun_flux)/dm [1/(m^2 s kg)]: the differential mass distribution, analytic.
[[nodiscard]] inline double grun_flux_density(double mass) {
  const double m = 1e3 * require_positive("meteoroid mass", mass);
  const double a = 2.2e3 * std::pow(m, 0.306) + 15.0;
  const double d1 = -4.38 * std::pow(a, -5.38) * 2.2e3 * 0.306 * std::pow(m, -0.694);
  const double b = m + 1e11 * m * m + 1e27 * m * m * m * m;
  const double d2 = 1.3e-9 * -0.36 * std::pow(b, -1.36) * (1.0 + 2e11 * m + 4e27 * m * m * m);
  const double c = m + 1e6 * m * m;
  const double d3 = 1.3e-16 * -0.85 * std::pow(c, -1.85) * (1.0 + 2e6 * m);
  return -(d1 + d2 + d3) * 1e3;  // per gram -> per kg
}

/// Eq. 3.4: NEO cumulative flux [1/(m^2 s)] of impactors of mass >= m [kg] at the lunar surface
/// (Moorhead 2020): 2.89e-11 m^-0.9 per m^2 per year.
[[nodiscard]] inline double neo_flux(double mass) {
  return 2.89e-11 * std::pow(require_positive("NEO mass", mass), -0.9) / seconds_per_year;
}

/// Eq. 3.5: the NEO mass [kg] expected `chance` times (e.g. 0.05) over the whole Moon in `years`,
/// m = (2.89e-11 * 4 pi r_m^2 * Y / n)^(1/0.9). (As printed it gives 8.60e5 kg, not 2.4e5 kg.)
[[nodiscard]] inline double largest_neo_mass(double chance, double years, double moon_radius = lunar::radius) {
  require_in_range("chance", chance, 1e-300, 1.0, "(0, 1]");
  require_positive("years", years);
  require_positive("moon_radius [m]", moon_radius);
  const double area = 4.0 * std::numbers::pi * moon_radius * moon_radius;
  return std::pow(2.89e-11 * area * years / chance, 1.0 / 0.9);
}

/// Eq. 3.1: probability density of the impact zenith alpha for an isotropic flux onto a plane,
/// dP = 2 sin(alpha) cos(alpha) d alpha on [0, pi/2].
[[nodiscard]] inline double isotropic_impact_zenith_pdf(double alpha) {
  require_in_range("impact zenith", alpha, 0.0, std::numbers::pi / 2, "[0, pi/2]");
  return std::sin(2.0 * alpha);
}
/// Sample of eq. 3.1: sin^2(alpha) is uniform.
[[nodiscard]] inline double sample_isotropic_impact_zenith(Rng& rng) { return std::asin(std::sqrt(rng.uniform())); }

/// Eq. 3.2: one log-normal meteoroid bulk-density population, F(delta) = A/(sigma sqrt(2 pi) delta)
/// exp(-(ln delta - mu)^2 / (2 sigma^2)), delta in kg/m^3 (the fits of Figs. 11-12 use log10 of
/// kg/m^3 on the axis). A is the population's weight.
struct DensityPopulation {
  double weight, sigma, mu_ln;
  [[nodiscard]] double pdf(double density) const {
    const double z = (std::log(require_positive("density", density)) - mu_ln) / sigma;
    return weight * std::exp(-0.5 * z * z) / (sigma * std::sqrt(2.0 * std::numbers::pi) * density);
  }
  [[nodiscard]] double median() const noexcept { return std::exp(mu_ln); }
};
/// Fig. 11: low-density (apex + toroidal) population.
inline constexpr DensityPopulation low_density_population{53.839135327051, 0.294917539134767, 6.7346464600191};
/// Fig. 12: high-density (helion + antihelion) population.
inline constexpr DensityPopulation high_density_population{39.742506482046, 0.221066131940955, 8.26026111215463};

/// Mixture of the two populations: fraction of meteoroids in the low-density one.
[[nodiscard]] inline double low_density_fraction() noexcept {
  return low_density_population.weight / (low_density_population.weight + high_density_population.weight);
}
/// A meteoroid bulk density [kg/m^3] drawn from the two-population mixture.
[[nodiscard]] inline double sample_meteoroid_density(Rng& rng) {
  const auto& p = rng.uniform() < low_density_fraction() ? low_density_population : high_density_population;
  return std::exp(p.mu_ln + p.sigma * rng.normal());
}

// ---------------------------------------------------------------------------------------
// Sporadic speed distribution at the Moon
// ---------------------------------------------------------------------------------------

/// SSP 30425 / TM-4527 speed distribution at 100 km above Earth [per km/s], v in km/s.
[[nodiscard]] inline double ssp30425_speed_pdf_earth(double v_kms) noexcept {
  if (v_kms < 11.1 || v_kms > 72.2) return 0.0;
  if (v_kms < 16.3) return 0.112;
  if (v_kms < 55.0) return 3.328e5 * std::pow(v_kms, -5.34);
  return 1.695e-4;
}

/// Sporadic meteoroid impact-speed distribution at the lunar surface (see the header note),
/// tabulated on a fine grid; sampled by inverting the piecewise-linear CDF.
class SporadicSpeedDistribution {
 public:
  static constexpr double earth_escape_100km = 11.1e3;  // m/s, the SSP 30425 lower cut-off

  explicit SporadicSpeedDistribution(double moon_escape_speed = 2375.94, std::size_t n = 4000)
      : ve_m_(require_positive("moon_escape_speed", moon_escape_speed)) {
    require_count("SporadicSpeedDistribution grid points n",
                  static_cast<long long>(std::min<std::size_t>(n, std::size_t{1} << 62)), 100, 1 << 24);
    const double ve_e = earth_escape_100km;
    v_lo_ = ve_m_;
    v_hi_ = std::sqrt(72.2e3 * 72.2e3 - ve_e * ve_e + ve_m_ * ve_m_);
    v_.resize(n);
    pdf_.resize(n);
    cdf_.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      v_[i] = v_lo_ + (v_hi_ - v_lo_) * static_cast<double>(i) / static_cast<double>(n - 1);
      pdf_[i] = raw_pdf(v_[i]);
    }
    for (std::size_t i = 1; i < n; ++i) cdf_[i] = cdf_[i - 1] + 0.5 * (pdf_[i] + pdf_[i - 1]) * (v_[i] - v_[i - 1]);
    const double total = cdf_.back();
    for (std::size_t i = 0; i < n; ++i) {
      pdf_[i] /= total;
      cdf_[i] /= total;
    }
  }

  /// Probability density [s/m] at lunar impact speed v [m/s] (interpolated on the grid).
  [[nodiscard]] double pdf(double v) const noexcept {
    if (v <= v_lo_ || v >= v_hi_) return 0.0;
    const double t = (v - v_lo_) / (v_hi_ - v_lo_) * static_cast<double>(v_.size() - 1);
    const auto i = std::min(static_cast<std::size_t>(t), v_.size() - 2);
    const double w = t - static_cast<double>(i);
    return pdf_[i] + w * (pdf_[i + 1] - pdf_[i]);
  }
  /// Mean impact speed [m/s].
  [[nodiscard]] double mean() const noexcept {
    double m = 0;
    for (std::size_t i = 1; i < v_.size(); ++i)
      m += 0.5 * (v_[i] * pdf_[i] + v_[i - 1] * pdf_[i - 1]) * (v_[i] - v_[i - 1]);
    return m;
  }
  [[nodiscard]] double min_speed() const noexcept { return v_lo_; }
  [[nodiscard]] double max_speed() const noexcept { return v_hi_; }
  /// Speed [m/s] drawn from the distribution (exact inverse of the piecewise-linear pdf's CDF).
  [[nodiscard]] double sample(Rng& rng) const {
    const double u = rng.uniform();
    const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
    const auto i = static_cast<std::size_t>(
        std::clamp<std::ptrdiff_t>(it - cdf_.begin() - 1, 0, static_cast<std::ptrdiff_t>(v_.size()) - 2));
    const double h = v_[i + 1] - v_[i], f0 = pdf_[i], f1 = pdf_[i + 1];
    const double r = u - cdf_[i];
    // Solve f0 t + (f1 - f0) t^2 / (2 h) = r for t in [0, h].
    const double a = 0.5 * (f1 - f0) / h;
    double t;
    if (std::abs(a) * h < 1e-12 * std::max(f0, 1e-300))
      t = f0 > 0 ? r / f0 : 0.0;
    else
      t = 2.0 * r / (f0 + std::sqrt(std::max(0.0, f0 * f0 + 4.0 * a * r)));
    return std::clamp(v_[i] + t, v_[i], v_[i + 1]);
  }

 private:
  [[nodiscard]] double raw_pdf(double v_m) const noexcept {
    const double ve_e = earth_escape_100km;
    const double vinf2 = v_m * v_m - ve_m_ * ve_m_;
    if (vinf2 <= 0.0) return 0.0;
    const double v_e = std::sqrt(vinf2 + ve_e * ve_e);
    const double focus_ratio = (vinf2 + ve_m_ * ve_m_) / (vinf2 + ve_e * ve_e);  // G_M / G_E
    // n_M(v_M) dv_M = n_E(v_E) dv_E G_M/G_E, with v_E dv_E = v_M dv_M.
    return ssp30425_speed_pdf_earth(1e-3 * v_e) * (v_m / v_e) * focus_ratio;
  }
  double ve_m_, v_lo_ = 0, v_hi_ = 0;
  std::vector<double> v_, pdf_, cdf_;
};

// ---------------------------------------------------------------------------------------
// Primary sources
// ---------------------------------------------------------------------------------------

/// One primary impact: mass [kg], speed [m/s], zenith of arrival [rad], azimuth of the
/// direction of travel [rad] (downstream direction of the ejecta), density [kg/m^3].
struct PrimaryImpact {
  double mass, speed, zenith, azimuth, density;
};

/// A primary environment: the flux of impactors per unit surface area with masses in
/// [m_lo, m_hi], and a sampler of speed, angle and density (mass is chosen by the caller).
template <class P>
concept PrimarySource = requires(const P& p, Rng& rng, double m) {
  { p.flux(m, m) } -> std::convertible_to<double>;                 // [1/(m^2 s)] with m_lo <= mass < m_hi
  { p.sample_kinematics(rng, m) } -> std::same_as<PrimaryImpact>;  // speed, angles, density for mass m
};

/// The default environment: Gruen mass law, SSP 30425 speeds moved to the Moon, isotropic
/// arrival (3.1) with a uniform azimuth, two-population densities (3.2).
class IsotropicPrimary {
 public:
  explicit IsotropicPrimary(double moon_escape_speed = 2375.94) : speeds_(moon_escape_speed) {}
  /// Reversed windows throw (they would give a negative flux); m_lo == m_hi gives 0.
  [[nodiscard]] double flux(double m_lo, double m_hi) const {
    require_ordered("m_lo [kg]", m_lo, "m_hi [kg]", m_hi, true);
    return grun_flux(m_lo) - grun_flux(m_hi);
  }
  [[nodiscard]] double flux_density(double m) const { return grun_flux_density(m); }
  [[nodiscard]] PrimaryImpact sample_kinematics(Rng& rng, double mass) const {
    const double v = speeds_.sample(rng);
    const double zen = sample_isotropic_impact_zenith(rng);
    const double az = 2.0 * std::numbers::pi * rng.uniform();
    return {mass, v, zen, az, sample_meteoroid_density(rng)};
  }
  [[nodiscard]] const SporadicSpeedDistribution& speeds() const noexcept { return speeds_; }

 private:
  SporadicSpeedDistribution speeds_;
};

/// A user's tabulated primary environment: rows of (speed, impact zenith, azimuth, flux), the
/// flux per row being the flux [1/(m^2 s)] of meteoroids heavier than `reference_mass` in that
/// (speed, zenith, azimuth) cell. The mass dependence follows the Gruen law's shape:
/// flux(m_lo..m_hi) = total * (g(m_lo) - g(m_hi)) / g(reference_mass).
///
/// CSV columns (header names fix the units; converted to SI on reading):
///   speed_m_s | speed_km_s,  zenith_rad | zenith_deg,  azimuth_rad | azimuth_deg,
///   flux_m2_s | flux_m2_yr.
class TabulatedPrimary {
 public:
  struct Row {
    double speed, zenith, azimuth, flux;
  };
  TabulatedPrimary(std::vector<Row> rows, double reference_mass) : rows_(std::move(rows)), m_ref_(reference_mass) {
    require_positive("reference_mass", m_ref_);
    require(!rows_.empty(), "TabulatedPrimary needs at least one row");
    cumulative_.reserve(rows_.size());
    double c = 0;
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      const auto& r = rows_[i];
      require_positive("tabulated speed", r.speed);
      require_in_range("tabulated impact zenith", r.zenith, 0.0, std::numbers::pi / 2, "[0, pi/2]");
      require_finite("tabulated azimuth", r.azimuth);
      require_non_negative("tabulated flux", r.flux);
      c += r.flux;
      cumulative_.push_back(c);
    }
    require_positive("total tabulated flux", c);
    total_ = c;
  }

  /// Reads the CSV described above.
  static TabulatedPrimary from_csv(const std::string& path, double reference_mass) {
    const auto t = io::read_csv(path);
    auto find = [&](const std::string& a, const std::string& b, double& scale_b) -> std::pair<std::size_t, double> {
      for (std::size_t i = 0; i < t.header.size(); ++i) {
        if (t.header[i] == a) return {i, 1.0};
        if (t.header[i] == b) return {i, scale_b};
      }
      throw invalid_argument("regolith: primary-flux CSV '" + path + "' needs a column '" + a + "' or '" + b + "'");
    };
    double km = 1e3, deg = std::numbers::pi / 180.0, per_year = 1.0 / seconds_per_year;
    const auto [iv, sv] = find("speed_m_s", "speed_km_s", km);
    const auto [iz, sz] = find("zenith_rad", "zenith_deg", deg);
    const auto [ia, sa] = find("azimuth_rad", "azimuth_deg", deg);
    const auto [iflux, sf] = find("flux_m2_s", "flux_m2_yr", per_year);
    std::vector<Row> rows;
    for (const auto& r : t.rows) {
      require(r.size() == t.header.size(), "primary-flux CSV '" + path + "' has a row of the wrong length");
      rows.push_back({r[iv] * sv, r[iz] * sz, r[ia] * sa, r[iflux] * sf});
    }
    return TabulatedPrimary(std::move(rows), reference_mass);
  }

  [[nodiscard]] double flux(double m_lo, double m_hi) const {
    require_ordered("m_lo [kg]", m_lo, "m_hi [kg]", m_hi, true);
    return total_ * (grun_flux(m_lo) - grun_flux(m_hi)) / grun_flux(m_ref_);
  }
  [[nodiscard]] double flux_density(double m) const { return total_ * grun_flux_density(m) / grun_flux(m_ref_); }
  [[nodiscard]] PrimaryImpact sample_kinematics(Rng& rng, double mass) const {
    const double u = rng.uniform() * total_;
    auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
    if (it == cumulative_.end()) --it;
    const auto& r = rows_[static_cast<std::size_t>(it - cumulative_.begin())];
    return {mass, r.speed, r.zenith, r.azimuth, sample_meteoroid_density(rng)};
  }
  [[nodiscard]] double total_flux() const noexcept { return total_; }
  [[nodiscard]] const std::vector<Row>& rows() const noexcept { return rows_; }

 private:
  std::vector<Row> rows_;
  std::vector<double> cumulative_;
  double m_ref_, total_ = 0;
};

static_assert(PrimarySource<IsotropicPrimary>);
static_assert(PrimarySource<TabulatedPrimary>);

}  // namespace regolith::ejecta
