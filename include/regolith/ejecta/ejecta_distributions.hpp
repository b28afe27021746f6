// Ejecta angle, speed and size distributions: DeStefano 2022 section 4.1
// (zenith: constant peak, Gault & Wedekind peaks 4.1-4.2, Rival & Mandeville truncated Gaussian
// 4.3-4.7, raised cosine 4.8; azimuth: 4.9, 4.11 and its raised-cosine variant), section 4.1.1
// (speed distribution implied by the Housen & Holsapple scaling law, section 5, with its cut-offs)
// and section 4.2.2 (speed-dependent sizes of O'Keefe & Ahrens 1985, eqs. 4.20-4.25).
//
// Angles: the ejecta zenith alpha (= launch zenith gamma_p) from the local vertical; the ejecta
// azimuth is measured relative to the downstream direction of the impactor (beta - beta_i, with
// beta_i the impact azimuth + pi as in 4.9), in (-pi, pi].
// Correction (docs/physics-notes.md D): the cubics 4.1-4.2 are refitted by least squares to Table 4 (the
// printed upstream cubic coefficient -4.2e-4 misses the table by 20 degrees at 75 degrees).
#pragma once

#include <algorithm>
#include <array>
#include <boost/math/special_functions/erf.hpp>
#include <cmath>
#include <concepts>
#include <numbers>

#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"
#include "regolith/ejecta/crater_scaling.hpp"
#include "regolith/ejecta/size_distribution.hpp"

namespace regolith::ejecta {

namespace detail {
inline constexpr double deg = std::numbers::pi / 180.0;
inline constexpr double half_pi = std::numbers::pi / 2;
inline double wrap_pi(double a) noexcept {  // to (-pi, pi]
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}
}  // namespace detail

/// Impact zenith alpha_i [rad] and the ejecta azimuth relative to downstream [rad].
struct EjectionGeometry {
  double impact_zenith;
  double relative_azimuth = 0.0;
};

// ---------------------------------------------------------------------------------------
// Zenith peaks
// ---------------------------------------------------------------------------------------

/// Constant peak alpha_max = alpha_0 (pi/4 by default).
struct ConstantPeak {
  double alpha0 = std::numbers::pi / 4;
  [[nodiscard]] double operator()(const EjectionGeometry&) const noexcept { return alpha0; }
};

/// Table 4 (Gault & Wedekind 1978, Fig. 18): impact zenith, upstream and downstream cone angle [deg].
inline constexpr std::array<std::array<double, 3>, 6> gault_wedekind_table4{
    {{0, 20, 20}, {15, 24, 35}, {30, 35, 45}, {45, 28, 40}, {60, 13, 54}, {75, -35, 66}}};

/// Least-squares cubics through Table 4 (degrees in, degrees out), coefficients c3, c2, c1, c0.
/// Downstream is eq. 4.1 with c3 = 3.21e-4 (printed 3e-4); upstream is 4.2 with c3 = -4.66e-4
/// (printed -4.2e-4) and c0 = 19.72 (printed 20).
inline constexpr std::array<double, 4> gault_wedekind_downstream{3.20988e-4, -0.0360317, 1.52063, 20.0};
inline constexpr std::array<double, 4> gault_wedekind_upstream{-4.66392e-4, 0.0235802, 0.129012, 19.7222};
inline constexpr std::array<double, 4> gault_wedekind_downstream_printed{3e-4, -0.036, 1.5206, 20.0};
inline constexpr std::array<double, 4> gault_wedekind_upstream_printed{-4.2e-4, 0.0236, 0.129, 20.0};

[[nodiscard]] inline double cubic_deg(const std::array<double, 4>& c, double x_deg) noexcept {
  return ((c[0] * x_deg + c[1]) * x_deg + c[2]) * x_deg + c[3];
}

/// Gault & Wedekind peak: downstream cubic for every azimuth (azimuth_dependent = false), or
/// blended between downstream (relative azimuth 0) and upstream (pi) as
/// alpha = (down + up)/2 + (down - up)/2 cos(beta - beta_i) (our interpolation; the reference
/// gives only the two ends). The upstream peak goes negative beyond ~66 degrees (Table 4's -35):
/// a truncated shape over [0, pi/2] then piles the ejecta near the vertical.
struct GaultWedekindPeak {
  bool azimuth_dependent = true;
  [[nodiscard]] double operator()(const EjectionGeometry& g) const noexcept {
    const double x = g.impact_zenith / detail::deg;
    const double down = cubic_deg(gault_wedekind_downstream, x);
    if (!azimuth_dependent) return down * detail::deg;
    const double up = cubic_deg(gault_wedekind_upstream, x);
    return (0.5 * (down + up) + 0.5 * (down - up) * std::cos(g.relative_azimuth)) * detail::deg;
  }
};

/// Rival & Mandeville peak (4.4-4.6): linear from 30 deg at normal impact to 80 deg at 60 deg.
struct RivalMandevillePeak {
  double alpha_max0 = std::numbers::pi / 6, alpha_max60 = 4.0 * std::numbers::pi / 9;
  [[nodiscard]] double operator()(const EjectionGeometry& g) const noexcept {
    if (g.impact_zenith > std::numbers::pi / 3) return alpha_max60;
    return (alpha_max60 - alpha_max0) / (std::numbers::pi / 3) * g.impact_zenith + alpha_max0;
  }
};

template <class P>
concept ZenithPeak = requires(const P& p, const EjectionGeometry& g) {
  { p(g) } -> std::convertible_to<double>;
};

// ---------------------------------------------------------------------------------------
// Zenith distributions
// ---------------------------------------------------------------------------------------

/// A distribution of the ejecta zenith on [0, pi/2] given the ejection geometry.
template <class Z>
concept ZenithDistribution = requires(const Z& z, Rng& rng, const EjectionGeometry& g, double alpha) {
  { z.pdf(alpha, g) } -> std::convertible_to<double>;
  { z.sample(rng, g) } -> std::convertible_to<double>;
};

/// Eq. 4.3 normalised over [0, pi/2] (its error-function normalisation), sigma = 3 deg (4.7).
template <ZenithPeak Peak = RivalMandevillePeak>
struct TruncatedGaussianZenith {
  Peak peak{};
  double sigma = std::numbers::pi / 60;
  [[nodiscard]] double pdf(double alpha, const EjectionGeometry& g) const {
    require_positive("TruncatedGaussianZenith::sigma [rad]", sigma);
    require_finite("alpha", alpha);
    if (alpha < 0.0 || alpha > detail::half_pi) return 0.0;
    const double m = peak(g);
    const double z = (alpha - m) / sigma;
    return std::exp(-0.5 * z * z) / (sigma * std::sqrt(2.0 * std::numbers::pi) * mass(m));
  }
  [[nodiscard]] double sample(Rng& rng, const EjectionGeometry& g) const {
    require_positive("TruncatedGaussianZenith::sigma [rad]", sigma);
    const double m = require_finite("zenith peak [rad]", peak(g));
    const double s2 = std::numbers::sqrt2 * sigma;
    const double a = std::erf((0.0 - m) / s2), b = std::erf((detail::half_pi - m) / s2);
    const double u = a + (b - a) * rng.uniform();
    const double x = m + s2 * boost::math::erf_inv(std::clamp(u, -1.0 + 1e-16, 1.0 - 1e-16));
    return std::clamp(x, 0.0, detail::half_pi);
  }

 private:
  [[nodiscard]] double mass(double m) const {
    const double s2 = std::numbers::sqrt2 * sigma;
    return 0.5 * (std::erf((detail::half_pi - m) / s2) - std::erf(-m / s2));
  }
};

/// Eq. 4.8: raised cosine of spread s about the peak, clipped to [0, pi/2] and renormalised (the
/// reference assumes the support fits; with a clipped support the normalisation is analytic).
template <ZenithPeak Peak = ConstantPeak>
struct RaisedCosineZenith {
  Peak peak{};
  double spread = std::numbers::pi / 12;
  [[nodiscard]] double pdf(double alpha, const EjectionGeometry& g) const {
    require_positive("RaisedCosineZenith::spread [rad]", spread);
    require_finite("alpha", alpha);
    if (alpha < 0.0 || alpha > detail::half_pi) return 0.0;
    const double m = peak(g);
    if (std::abs(alpha - m) > spread) return 0.0;
    return (1.0 + std::cos((alpha - m) / spread * std::numbers::pi)) / (2.0 * spread) / mass(m);
  }
  [[nodiscard]] double sample(Rng& rng, const EjectionGeometry& g) const {
    require_positive("RaisedCosineZenith::spread [rad]", spread);
    const double m = require_finite("zenith peak [rad]", peak(g));
    const double lo = std::max(0.0, m - spread), hi = std::min(detail::half_pi, m + spread);
    require(hi > lo, "RaisedCosineZenith: the peak lies more than one spread outside [0, pi/2]");
    for (;;) {
      const double x = rng.uniform(lo, hi);
      if (2.0 * rng.uniform() < 1.0 + std::cos((x - m) / spread * std::numbers::pi)) return x;
    }
  }

 private:
  [[nodiscard]] double mass(double m) const {
    const double lo = std::max(0.0, m - spread), hi = std::min(detail::half_pi, m + spread);
    if (hi <= lo) return 1.0;
    auto prim = [&](double x) {
      return (x + spread / std::numbers::pi * std::sin((x - m) / spread * std::numbers::pi)) / (2.0 * spread);
    };
    return prim(hi) - prim(lo);
  }
};

/// Ejecta zenith uniform on [0, pi/2] (no preferred angle: the least informative choice).
struct UniformZenith {
  [[nodiscard]] double pdf(double alpha, const EjectionGeometry&) const noexcept {
    return (alpha >= 0.0 && alpha <= detail::half_pi) ? 1.0 / detail::half_pi : 0.0;
  }
  [[nodiscard]] double sample(Rng& rng, const EjectionGeometry&) const noexcept {
    return detail::half_pi * rng.uniform();
  }
};

// ---------------------------------------------------------------------------------------
// Azimuth distributions (relative to downstream, on (-pi, pi])
// ---------------------------------------------------------------------------------------

template <class A>
concept AzimuthDistribution = requires(const A& a, Rng& rng, double impact_zenith, double rel) {
  { a.pdf(rel, impact_zenith) } -> std::convertible_to<double>;
  { a.sample(rng, impact_zenith) } -> std::convertible_to<double>;
};

namespace detail {
// (1 + k cos x) / (2 pi), 0 <= k <= 1, by rejection (acceptance >= 1/2).
inline double sample_cosine_lobe(Rng& rng, double k) {
  for (;;) {
    const double x = std::numbers::pi * (2.0 * rng.uniform() - 1.0);
    if (rng.uniform() * (1.0 + k) < 1.0 + k * std::cos(x)) return x;
  }
}
inline void check_impact_zenith(double impact_zenith) {
  require_in_range("impact_zenith", impact_zenith, 0.0, std::numbers::pi / 2, "[0, pi/2]");
}
inline double rm_lobe(double impact_zenith) {  // 3 alpha_i / (2 pi - 3 alpha_i), 1 at 60 deg
  return 3.0 * impact_zenith / (2.0 * std::numbers::pi - 3.0 * impact_zenith);
}
}  // namespace detail

/// Symmetric (normal-incidence) azimuths.
struct UniformAzimuth {
  [[nodiscard]] double pdf(double, double) const noexcept { return 1.0 / (2.0 * std::numbers::pi); }
  [[nodiscard]] double sample(Rng& rng, double) const noexcept {
    return std::numbers::pi * (2.0 * rng.uniform() - 1.0);
  }
};

/// Eq. 4.9 (Rival & Mandeville 1999): cosine lobe up to 60 deg, Gaussian of sigma' = 5 deg
/// (4.10) beyond, normalised on (-pi, pi].
struct RivalMandevilleAzimuth {
  double sigma = std::numbers::pi / 36;
  [[nodiscard]] double pdf(double rel, double impact_zenith) const {
    require_positive("RivalMandevilleAzimuth::sigma [rad]", sigma);
    detail::check_impact_zenith(impact_zenith);
    require_finite("relative azimuth", rel);
    rel = detail::wrap_pi(rel);
    if (impact_zenith <= std::numbers::pi / 3)
      return (1.0 + detail::rm_lobe(impact_zenith) * std::cos(rel)) / (2.0 * std::numbers::pi);
    const double z = rel / sigma;
    return std::exp(-0.5 * z * z) /
           (sigma * std::sqrt(2.0 * std::numbers::pi) * std::erf(std::numbers::pi / (std::numbers::sqrt2 * sigma)));
  }
  [[nodiscard]] double sample(Rng& rng, double impact_zenith) const {
    require_positive("RivalMandevilleAzimuth::sigma [rad]", sigma);
    detail::check_impact_zenith(impact_zenith);
    if (impact_zenith <= std::numbers::pi / 3) return detail::sample_cosine_lobe(rng, detail::rm_lobe(impact_zenith));
    for (;;) {
      const double x = sigma * rng.normal();
      if (std::abs(x) <= std::numbers::pi) return x;
    }
  }
};

/// Eq. 4.11: the periodic variant, (1 + cos) / (2 pi) beyond 60 deg.
struct RivalMandevilleVariantAzimuth {
  [[nodiscard]] double pdf(double rel, double impact_zenith) const {
    detail::check_impact_zenith(impact_zenith);
    require_finite("relative azimuth", rel);
    const double k = impact_zenith <= std::numbers::pi / 3 ? detail::rm_lobe(impact_zenith) : 1.0;
    return (1.0 + k * std::cos(rel)) / (2.0 * std::numbers::pi);
  }
  [[nodiscard]] double sample(Rng& rng, double impact_zenith) const {
    detail::check_impact_zenith(impact_zenith);
    const double k = impact_zenith <= std::numbers::pi / 3 ? detail::rm_lobe(impact_zenith) : 1.0;
    return detail::sample_cosine_lobe(rng, k);
  }
};

/// 4.11 with its oblique branch replaced by a raised cosine of spread s = 3 sigma' = 15 deg.
struct RaisedCosineAzimuth {
  double spread = 3.0 * std::numbers::pi / 36;
  [[nodiscard]] double pdf(double rel, double impact_zenith) const {
    require_positive("RaisedCosineAzimuth::spread [rad]", spread);
    detail::check_impact_zenith(impact_zenith);
    require_finite("relative azimuth", rel);
    rel = detail::wrap_pi(rel);
    if (impact_zenith <= std::numbers::pi / 3)
      return (1.0 + detail::rm_lobe(impact_zenith) * std::cos(rel)) / (2.0 * std::numbers::pi);
    if (std::abs(rel) > spread) return 0.0;
    return (1.0 + std::cos(rel / spread * std::numbers::pi)) / (2.0 * spread);
  }
  [[nodiscard]] double sample(Rng& rng, double impact_zenith) const {
    require_positive("RaisedCosineAzimuth::spread [rad]", spread);
    detail::check_impact_zenith(impact_zenith);
    if (impact_zenith <= std::numbers::pi / 3) return detail::sample_cosine_lobe(rng, detail::rm_lobe(impact_zenith));
    for (;;) {
      const double x = spread * (2.0 * rng.uniform() - 1.0);
      if (2.0 * rng.uniform() < 1.0 + std::cos(x / spread * std::numbers::pi)) return x;
    }
  }
};

// ---------------------------------------------------------------------------------------
// Speed distribution of the ejected mass (section 4.1.1 with section 5)
// ---------------------------------------------------------------------------------------

/// Distribution of ejecta speed by mass implied by eqs. 5.3-5.4, with cut-offs: at the top the
/// largest speed (5.5), at the bottom v_lower (by default the speed 4.23 needed to climb from
/// the crater floor over the rim, 2 sqrt(g R / K); slower material stays in the crater).
class EjectaSpeedDistribution {
 public:
  EjectaSpeedDistribution(const Crater& crater, double v_lower) : crater_(crater) {
    require_non_negative("v_lower", v_lower);
    require(crater.has_ejecta(), "EjectaSpeedDistribution: the crater ejects nothing (n1 a >= n2 R)");
    x_cut_ = crater.position_for_speed(v_lower);
    v_lower_ = crater.speed_at(x_cut_);
    mass_ = crater.mass_inside(x_cut_);
  }
  /// Default lower cut-off: eq. 4.23 with diameter-to-depth ratio K.
  static double rim_speed(const Crater& crater, double depth_ratio = 5.0) {
    return 2.0 *
           std::sqrt(crater.conditions().gravity * crater.radius() / require_positive("depth_ratio", depth_ratio));
  }

  [[nodiscard]] double min_speed() const noexcept { return v_lower_; }
  [[nodiscard]] double max_speed() const noexcept { return crater_.max_speed(); }
  /// Mass [kg] ejected between the cut-offs.
  [[nodiscard]] double ejected_mass() const noexcept { return mass_; }
  /// Fraction of that mass faster than v.
  [[nodiscard]] double fraction_faster(double v) const {
    if (std::isnan(v)) [[unlikely]]
      regolith::detail::throw_invalid("ejecta speed v", v, "not NaN");
    if (v <= v_lower_) return 1.0;
    if (v >= max_speed()) return 0.0;
    return crater_.mass_inside(crater_.position_for_speed(v)) / mass_;
  }
  /// Mass fraction with speeds in [v1, v2].
  [[nodiscard]] double fraction_between(double v1, double v2) const {
    return v2 <= v1 ? 0.0 : fraction_faster(v1) - fraction_faster(v2);
  }
  /// Mass-weighted probability density [s/m] at speed v.
  [[nodiscard]] double pdf(double v) const {
    if (std::isnan(v)) [[unlikely]]
      regolith::detail::throw_invalid("ejecta speed v", v, "not NaN");
    if (v <= v_lower_ || v >= max_speed()) return 0.0;
    const double x = crater_.position_for_speed(v);
    const auto& c = crater_.conditions();
    const auto& m = crater_.material();
    const double a = crater_.impactor_radius();
    const double dm_dx = c.impactor_mass * 3.0 * m.k / (4.0 * std::numbers::pi) *
                         (c.target_density / c.impactor_density) * 3.0 * x * x / (a * a * a);
    const double dlnv_dx = -1.0 / (m.mu * x) - m.p / (crater_.x_max() - x);
    return dm_dx / (v * std::abs(dlnv_dx)) / mass_;
  }
  /// A speed drawn by mass (launch position x with (x/a)^3 uniform: exact, no root-finding).
  [[nodiscard]] double sample(Rng& rng) const noexcept { return sample_position(rng, crater_.x_min(), x_cut_).second; }
  /// The part of the distribution with speeds in [v1, v2]: its mass fraction and the launch
  /// positions that bound it (one inversion of 5.3 per end, shared by fraction and sampling).
  struct Window {
    double fraction, x_fast, x_slow;
  };
  [[nodiscard]] Window window(double v1, double v2) const {
    if (v2 <= v1 || v2 <= v_lower_ || v1 >= max_speed()) return {0.0, crater_.x_min(), crater_.x_min()};
    const double xa = v2 >= max_speed() ? crater_.x_min() : crater_.position_for_speed(v2);
    const double xb = v1 <= v_lower_ ? x_cut_ : crater_.position_for_speed(v1);
    return {(crater_.mass_inside(xb) - crater_.mass_inside(xa)) / mass_, xa, xb};
  }
  /// A speed drawn by mass inside a window (needs w.fraction > 0).
  [[nodiscard]] double sample_in(Rng& rng, const Window& w) const noexcept {
    return sample_position(rng, w.x_fast, w.x_slow).second;
  }
  /// A speed drawn by mass restricted to [v1, v2] (needs fraction_between(v1, v2) > 0).
  [[nodiscard]] double sample_between(Rng& rng, double v1, double v2) const {
    require_ordered("v1", v1, "v2", v2);
    const double xa = v2 >= max_speed() ? crater_.x_min() : crater_.position_for_speed(v2);
    const double xb = v1 <= v_lower_ ? x_cut_ : crater_.position_for_speed(v1);
    return std::clamp(sample_position(rng, xa, xb).second, std::max(v1, v_lower_), std::min(v2, max_speed()));
  }
  [[nodiscard]] const Crater& crater() const noexcept { return crater_; }

 private:
  [[nodiscard]] std::pair<double, double> sample_position(Rng& rng, double xa, double xb) const noexcept {
    const double a3 = xa * xa * xa, b3 = xb * xb * xb;
    const double x = std::cbrt(a3 + (b3 - a3) * rng.uniform());
    return {x, crater_.speed_at(x)};
  }
  Crater crater_;
  double x_cut_ = 0, v_lower_ = 0, mass_ = 0;
};

// ---------------------------------------------------------------------------------------
// Sizes of the ejecta (section 4.2)
// ---------------------------------------------------------------------------------------

/// What a size model needs to know about the crater that launched a fragment.
struct FragmentSource {
  double ejected_mass;  ///< M_tot [kg]
  double min_speed;     ///< v_min of 4.23 [m/s]
  double mu;            ///< scaling exponent of the target (Table 6)
};

template <class S>
concept SizeModel = requires(const S& s, Rng& rng, double v, const FragmentSource& src, double d) {
  { s.number_per_kg(v, src, d, d) } -> std::convertible_to<double>;         // fragments per kg with d in [d_lo, d_hi]
  { s.sample_diameter(rng, v, src, d, d) } -> std::convertible_to<double>;  // one such fragment's diameter [m]
};

/// O'Keefe & Ahrens (1985), eqs. 4.20-4.25: mass fraction of fragments lighter than m among those
/// launched at speed v is (m / m_bv)^(alpha/3) with m_bv = m_b (v / v_min)^(-9 mu / alpha) (4.21-4.22)
/// and m_b = 0.2 M_tot^0.8 (4.24, in kg as printed) or 0.01 M_tot (4.25, Koschny & Gruen 2001).
struct OKeefeAhrensSizes {
  double alpha = 0.5;                 ///< size index (Table 5: O'Keefe & Ahrens 0.42-0.53)
  double particle_density = 3100.0;   ///< [kg/m^3]
  bool koschny_grun_largest = false;  ///< use 4.25 instead of 4.24

  [[nodiscard]] double largest_fragment(const FragmentSource& s) const noexcept {
    return koschny_grun_largest ? 0.01 * s.ejected_mass : 0.2 * std::pow(s.ejected_mass, 0.8);
  }
  /// Eq. 4.21: largest fragment [kg] at speed v.
  [[nodiscard]] double largest_fragment_at(double v, const FragmentSource& s) const noexcept {
    const double mb = largest_fragment(s);
    if (v <= s.min_speed) return mb;
    return mb * std::pow(v / s.min_speed, -9.0 * s.mu / alpha);
  }
  /// Eq. 4.20: mass fraction in fragments lighter than m at speed v.
  [[nodiscard]] double mass_fraction_below(double m, double v, const FragmentSource& s) const noexcept {
    return std::min(1.0, std::pow(m / largest_fragment_at(v, s), alpha / 3.0));
  }
  [[nodiscard]] double number_per_kg(double v, const FragmentSource& s, double d_lo, double d_hi) const {
    check(v, s, d_lo, d_hi);
    const auto [m1, m2, mbv] = window(v, s, d_lo, d_hi);
    if (m2 <= m1) return 0.0;
    const double q = alpha / 3.0 - 1.0;  // < 0
    return (alpha / 3.0) / (-q) * (std::pow(m1, q) - std::pow(m2, q)) / std::pow(mbv, alpha / 3.0);
  }
  [[nodiscard]] double sample_diameter(Rng& rng, double v, const FragmentSource& s, double d_lo, double d_hi) const {
    check(v, s, d_lo, d_hi);
    const auto [m1, m2, mbv] = window(v, s, d_lo, d_hi);
    (void)mbv;
    const double q = alpha / 3.0 - 1.0;
    const double a = std::pow(m1, q), b = std::pow(m2, q);
    const double m = std::pow(a + (b - a) * rng.uniform(), 1.0 / q);
    return std::clamp(std::cbrt(6.0 * m / (std::numbers::pi * particle_density)), d_lo, d_hi);
  }

 private:
  void check(double v, const FragmentSource& s, double d_lo, double d_hi) const {
    require_in_open("OKeefeAhrensSizes::alpha", alpha, 0.0, 3.0);
    require_positive("OKeefeAhrensSizes::particle_density [kg/m^3]", particle_density);
    require_positive("FragmentSource::ejected_mass [kg]", s.ejected_mass);
    require_positive("FragmentSource::min_speed [m/s]", s.min_speed);
    require_positive("FragmentSource::mu", s.mu);
    require_non_negative("ejecta speed v [m/s]", v);
    require_positive("d_lo [m]", d_lo);
    require_ordered("d_lo [m]", d_lo, "d_hi [m]", d_hi, true);
  }
  [[nodiscard]] std::array<double, 3> window(double v, const FragmentSource& s, double d_lo,
                                             double d_hi) const noexcept {
    const double mbv = largest_fragment_at(v, s);
    const double k = std::numbers::pi / 6.0 * particle_density;
    return {k * d_lo * d_lo * d_lo, std::min(k * d_hi * d_hi * d_hi, mbv), mbv};
  }
};

/// Ejecta with the unmodified regolith size distribution (section 2.4), independent of speed.
struct RegolithSizes {
  RegolithSizeDistribution distribution{};
  [[nodiscard]] double number_per_kg(double, const FragmentSource&, double d_lo, double d_hi) const {
    return distribution.number_between_per_kg(d_lo, d_hi);
  }
  [[nodiscard]] double sample_diameter(Rng& rng, double, const FragmentSource&, double d_lo, double d_hi) const {
    return distribution.sample_by_number(rng, d_lo, d_hi);
  }
};

static_assert(ZenithDistribution<TruncatedGaussianZenith<>>);
static_assert(ZenithDistribution<RaisedCosineZenith<>>);
static_assert(AzimuthDistribution<RivalMandevilleAzimuth>);
static_assert(SizeModel<OKeefeAhrensSizes>);
static_assert(SizeModel<RegolithSizes>);

}  // namespace regolith::ejecta
