// Counter-based RNG: known-answer vectors, moments and chi-square at fixed seeds.
// Tolerances are stated in units of the expected statistical sigma.
#include <doctest/doctest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/random/normal_distribution.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <regolith/core/random.hpp>
#include <vector>

using regolith::Rng;

namespace {
// p-value of a chi-square statistic with `dof` degrees of freedom.
double chi_square_p(double chi2, double dof) {
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(dof), chi2));
}
}  // namespace

TEST_CASE("Philox4x32-10 reproduces the Random123 known-answer vectors") {
  using A4 = std::array<std::uint32_t, 4>;
  CHECK(regolith::philox4x32_10({0, 0, 0, 0}, {0, 0}) == A4{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u});
  CHECK(regolith::philox4x32_10({0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu}, {0xffffffffu, 0xffffffffu}) ==
        A4{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu});
  CHECK(regolith::philox4x32_10({0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u}, {0xa4093822u, 0x299f31d0u}) ==
        A4{0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u});
}

TEST_CASE("The same keys give the same numbers; discard skips exactly") {
  Rng a(7, 3, 11), b(7, 3, 11);
  for (int i = 0; i < 100; ++i) CHECK(a() == b());
  Rng c(7, 3, 11), d(7, 3, 11);
  for (int i = 0; i < 37; ++i) (void)c();
  d.discard(37);
  CHECK(c() == d());
  Rng e(7, 3, 12);
  Rng f(7, 3, 11);
  CHECK(e() != f());
}

TEST_CASE("Rng satisfies UniformRandomBitGenerator and drives std and Boost distributions") {
  static_assert(std::uniform_random_bit_generator<Rng>);
  Rng rng(1, 0, 0);
  std::normal_distribution<double> stdn(0.0, 1.0);
  boost::random::normal_distribution<double> bn(0.0, 1.0);
  double s1 = 0, s2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    s1 += stdn(rng);
    s2 += bn(rng);
  }
  // mean of n standard normals has sigma 1/sqrt(n) = 0.00316: allow 5 sigma.
  CHECK(std::abs(s1 / n) < 5.0 / std::sqrt(n));
  CHECK(std::abs(s2 / n) < 5.0 / std::sqrt(n));
}

TEST_CASE("Uniform deviates: moments and a chi-square test over 100 bins") {
  Rng rng(2024, 1, 0);
  const int n = 1000000, bins = 100;
  std::vector<double> count(bins, 0.0);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
    sum2 += u * u;
    count[static_cast<int>(u * bins)] += 1.0;
  }
  // sigma of the mean: sqrt(1/12/n) = 2.9e-4; of the second moment: sqrt(4/45/n) = 3.0e-4.
  CHECK(std::abs(sum / n - 0.5) < 5 * std::sqrt(1.0 / 12 / n));
  CHECK(std::abs(sum2 / n - 1.0 / 3) < 5 * std::sqrt(4.0 / 45 / n));
  double chi2 = 0;
  for (double c : count) chi2 += (c - n / bins) * (c - n / bins) / (n / bins);
  CHECK(chi_square_p(chi2, bins - 1) > 1e-3);
}

TEST_CASE("Normal deviates: moments and a chi-square test against the Gaussian CDF") {
  Rng rng(99, 2, 5);
  const int n = 1000000;
  const int bins = 40;
  const double lo = -4, hi = 4, w = (hi - lo) / bins;
  std::vector<double> count(bins, 0.0);
  double m1 = 0, m2 = 0, m4 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.normal();
    m1 += z;
    m2 += z * z;
    m4 += z * z * z * z;
    if (z >= lo && z < hi) count[static_cast<int>((z - lo) / w)] += 1.0;
  }
  m1 /= n;
  m2 /= n;
  m4 /= n;
  // sigma: mean 1/sqrt(n); variance sqrt(2/n); fourth moment sqrt(96/n).
  CHECK(std::abs(m1) < 5 / std::sqrt(n));
  CHECK(std::abs(m2 - 1) < 5 * std::sqrt(2.0 / n));
  CHECK(std::abs(m4 - 3) < 5 * std::sqrt(96.0 / n));
  double chi2 = 0;
  for (int b = 0; b < bins; ++b) {
    const double a = lo + b * w, c = a + w;
    const double p = 0.5 * (std::erf(c / std::numbers::sqrt2) - std::erf(a / std::numbers::sqrt2));
    const double e = n * p;
    chi2 += (count[b] - e) * (count[b] - e) / e;
  }
  CHECK(chi_square_p(chi2, bins - 1) > 1e-3);
}

TEST_CASE("Exponential deviates have unit mean and variance") {
  Rng rng(5, 5, 5);
  const int n = 500000;
  double m1 = 0, m2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.exponential();
    m1 += x;
    m2 += x * x;
  }
  m1 /= n;
  m2 /= n;
  // sigma of the mean 1/sqrt(n); of the second moment sqrt(20/n) (E x^4 - (E x^2)^2 = 24 - 4).
  CHECK(std::abs(m1 - 1) < 5 / std::sqrt(n));
  CHECK(std::abs(m2 - 2) < 5 * std::sqrt(20.0 / n));
}

TEST_CASE("Isotropic unit vectors are unit length with zero mean and covariance I/3") {
  Rng rng(8, 0, 1);
  const int n = 300000;
  regolith::Vec3 mean = regolith::Vec3::Zero();
  double zz = 0;
  for (int i = 0; i < n; ++i) {
    const auto v = rng.isotropic();
    REQUIRE(std::abs(v.norm() - 1.0) < 1e-12);
    mean += v;
    zz += v.z() * v.z();
  }
  mean /= n;
  // component sigma sqrt(1/3/n); <z^2> sigma sqrt((1/5 - 1/9)/n).
  CHECK(mean.norm() < 5 * std::sqrt(3.0 / 3.0 / n));
  CHECK(std::abs(zz / n - 1.0 / 3) < 5 * std::sqrt((0.2 - 1.0 / 9) / n));
}

TEST_CASE("Maxwellian velocities have the kinetic temperature and drift asked for") {
  Rng rng(3, 1, 4);
  const double T = 300, m = 4.65e-26;
  const regolith::Vec3 drift(100, -50, 10);
  const int n = 400000;
  regolith::Vec3 mean = regolith::Vec3::Zero();
  double c2 = 0;
  for (int i = 0; i < n; ++i) {
    const auto v = rng.maxwellian(T, m, drift);
    mean += v;
    c2 += (v - drift).squaredNorm();
  }
  mean /= n;
  const double sigma = std::sqrt(regolith::constants::boltzmann * T / m);
  CHECK((mean - drift).norm() < 5 * sigma * std::sqrt(3.0 / n));
  const double T_kin = m * c2 / n / (3 * regolith::constants::boltzmann);
  // relative sigma of the temperature from 3n squared normals: sqrt(2/(3n)).
  CHECK(std::abs(T_kin / T - 1) < 5 * std::sqrt(2.0 / (3 * n)));
}

TEST_CASE("Flux-weighted Maxwellian: normal component follows u exp(-(u-s)^2) for any drift") {
  // Moments of f(u) ~ u exp(-(u-s)^2), u > 0 (closed forms via erf) and a chi-square of the
  // normal speed ratio against the exact CDF, for drifts into, along and against the normal.
  for (double s : {-1.5, -0.3, 0.0, 0.7, 3.0}) {
    CAPTURE(s);
    Rng rng(11, static_cast<std::uint64_t>(100 * (s + 5)), 0);
    const double sp = std::sqrt(std::numbers::pi);
    const double es = std::exp(-s * s), erfc_ms = std::erfc(-s);
    // I_k = int_0^inf u^k exp(-(u-s)^2) du.
    const double I0 = 0.5 * sp * erfc_ms;
    const double I1 = 0.5 * es + s * I0;
    const double I2 = 0.5 * s * es + (s * s + 0.5) * I0;
    const double I3 = 0.5 * (s * s + 1) * es + (s * s * s + 1.5 * s) * I0;
    const double mean = I2 / I1, second = I3 / I1, var = second - mean * mean;
    auto cdf = [&](double u) {  // int_0^u x exp(-(x-s)^2) dx / I1
      const double part = 0.5 * (es - std::exp(-(u - s) * (u - s))) + s * 0.5 * sp * (std::erf(u - s) + std::erf(s));
      return part / I1;
    };
    const int n = 200000, bins = 30;
    std::vector<double> count(bins, 0.0);
    const double hi = std::max(s, 0.0) + 4.0, w = hi / bins;
    double m1 = 0;
    for (int i = 0; i < n; ++i) {
      const double u = rng.flux_normal_speed_ratio(s);
      REQUIRE(u > 0.0);
      m1 += u;
      if (u < hi) count[static_cast<int>(u / w)] += 1;
    }
    m1 /= n;
    CHECK(std::abs(m1 - mean) < 5 * std::sqrt(var / n));
    double chi2 = 0;
    for (int b = 0; b < bins; ++b) {
      const double e = n * (cdf((b + 1) * w) - cdf(b * w));
      if (e > 5) chi2 += (count[b] - e) * (count[b] - e) / e;
    }
    CHECK(chi_square_p(chi2, bins - 1) > 1e-3);
  }
}

TEST_CASE("Flux-weighted Maxwellian against a strong drift: exact, and bounded cost down to s = -DBL_MAX") {
  // f(u) ~ u exp(-(u-s)^2) = exp(-a^2) u exp(-2au - u^2), a = -s > 0. In v = a u the
  // density tends to the Gamma(2, rate 2) law 4 v exp(-2v) as a grows (the exp(-u^2) factor
  // departs from 1 by O(1/a^2), below 1e-6 for a >= 1e3). A plain rejection loop accepts with
  // probability ~ 1/(2a^2) and would never return for s < -1e8; each case here must finish.
  // Chi-square over v in [0, 5] (20 bins, expected counts > 5) against the exact CDF
  // (a <= 5, the erf closed form) or the Gamma limit (a >= 1e3), and the mean of v
  // against its exact value to 5 sigma (sigma = sd(v) / sqrt(n), sd(v) = 1/2 in the limit).
  const double sp = std::sqrt(std::numbers::pi);
  for (double s :
       {-0.70, -0.71, -0.8, -3.0, -5.0, -1e3, -1e8, -1e9, -1e154, -1e300, -std::numeric_limits<double>::max()}) {
    CAPTURE(s);
    const double a = -s;
    const bool limit = a >= 1e3;
    double mean_v, var_v;
    std::function<double(double)> cdf_v;
    if (limit) {
      mean_v = 1.0, var_v = 0.5;
      cdf_v = [](double v) { return 1.0 - std::exp(-2.0 * v) * (1.0 + 2.0 * v); };
    } else {
      const double es = std::exp(-s * s), erfc_ms = std::erfc(-s);
      const double I0 = 0.5 * sp * erfc_ms, I1 = 0.5 * es + s * I0, I2 = 0.5 * s * es + (s * s + 0.5) * I0;
      const double I3 = 0.5 * (s * s + 1) * es + (s * s * s + 1.5 * s) * I0;
      mean_v = a * I2 / I1, var_v = a * a * (I3 / I1 - (I2 / I1) * (I2 / I1));
      cdf_v = [=](double v) {
        const double u = v / a;
        // erf(u + a) - erf(a) as a difference of erfc: no cancellation of two values near 1.
        const double part = 0.5 * (es - std::exp(-(u - s) * (u - s))) + s * 0.5 * sp * (erfc_ms - std::erfc(u - s));
        return part / I1;
      };
    }
    Rng rng(23, static_cast<std::uint64_t>(1000 + std::log10(a) * 10), 1);
    const int n = 100000, bins = 20;
    const double hi = 5.0, w = hi / bins;
    std::vector<double> count(bins, 0.0);
    double m1 = 0;
    for (int i = 0; i < n; ++i) {
      const double u = rng.flux_normal_speed_ratio(s);
      REQUIRE(std::isfinite(u));
      REQUIRE(u >= 0.0);
      const double v = u * a;  // u ~ 1/a is a subnormal for a near DBL_MAX: v stays O(1) to ~1e-16 relative
      m1 += v;
      if (v < hi) count[static_cast<int>(v / w)] += 1;
    }
    m1 /= n;
    if (a < 1e300) CHECK(std::abs(m1 - mean_v) < 5 * std::sqrt(var_v / n));
    double chi2 = 0;
    int used = 0;
    for (int b = 0; b < bins; ++b) {
      const double e = n * (cdf_v((b + 1) * w) - cdf_v(b * w));
      if (e > 5) chi2 += (count[b] - e) * (count[b] - e) / e, ++used;
    }
    if (a < 1e300) CHECK(chi_square_p(chi2, used - 1) > 1e-3);
  }
}

TEST_CASE("Distinct streams are uncorrelated") {
  // Correlation coefficient of paired uniforms from neighbouring streams and substreams:
  // sigma 1/sqrt(n); allow 5 sigma.
  const int n = 200000;
  for (auto [s2, sub2] : {std::pair<std::uint64_t, std::uint32_t>{1, 0}, {0, 1}, {1ull << 32, 0}}) {
    Rng a(42, 0, 0), b(42, s2, sub2);
    double sab = 0, sa = 0, sb = 0, saa = 0, sbb = 0;
    for (int i = 0; i < n; ++i) {
      const double x = a.uniform(), y = b.uniform();
      sab += x * y;
      sa += x;
      sb += y;
      saa += x * x;
      sbb += y * y;
    }
    const double cov = sab / n - sa / n * sb / n;
    const double r = cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
    CHECK(std::abs(r) < 5 / std::sqrt(n));
  }
}
