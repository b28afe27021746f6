// Counter-based random numbers (docs/design.md, "Data": reproducible for any thread count).
//
// Philox4x32-10 (Salmon, Moraes, Dror & Shaw, "Parallel random numbers: as easy as 1, 2,
// 3", SC11): a keyed bijection of a 128-bit counter. A generator is identified by
// (seed, stream, substream) - for example (run seed, step, cell) - and walks its own
// 32-bit block counter, so two generators with different keys never share numbers and
// the numbers a cell gets do not depend on which thread handles it.
//
// Rng satisfies std::uniform_random_bit_generator, so std:: and Boost.Random
// distributions accept it. Its own samplers cover what the engines call in hot loops.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include <boost/random/normal_distribution.hpp>

#include "regolith/core/constants.hpp"
#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"

namespace regolith {

/// One Philox4x32-10 block: the bijection counter -> random 128 bits under key.
[[nodiscard]] constexpr std::array<std::uint32_t, 4> philox4x32_10(std::array<std::uint32_t, 4> ctr,
                                                                   std::array<std::uint32_t, 2> key) noexcept {
  constexpr std::uint32_t m0 = 0xD2511F53u, m1 = 0xCD9E8D57u;
  constexpr std::uint32_t w0 = 0x9E3779B9u, w1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    const std::uint64_t p0 = std::uint64_t{m0} * ctr[0];
    const std::uint64_t p1 = std::uint64_t{m1} * ctr[2];
    const auto hi0 = static_cast<std::uint32_t>(p0 >> 32), lo0 = static_cast<std::uint32_t>(p0);
    const auto hi1 = static_cast<std::uint32_t>(p1 >> 32), lo1 = static_cast<std::uint32_t>(p1);
    ctr = {hi1 ^ ctr[1] ^ key[0], lo1, hi0 ^ ctr[3] ^ key[1], lo0};
    key[0] += w0;
    key[1] += w1;
  }
  return ctr;
}

class Rng {
 public:
  using result_type = std::uint64_t;

  /// seed: the run; stream: e.g. the step; substream: e.g. the cell or particle index.
  constexpr Rng(std::uint64_t seed, std::uint64_t stream, std::uint32_t substream = 0) noexcept
      : key_{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)},
        stream_lo_(static_cast<std::uint32_t>(stream)),
        stream_hi_(static_cast<std::uint32_t>(stream >> 32)),
        substream_(substream) {}

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<result_type>::max(); }

  /// Next 64 random bits.
  constexpr result_type operator()() noexcept {
    if (next_ == 2) refill();
    return buffer_[next_++];
  }

  /// Skip n 64-bit outputs.
  constexpr void discard(std::uint64_t n) noexcept {
    while (n-- > 0) (void)(*this)();
  }

  /// Uniform on [0, 1) with 53 random bits.
  double uniform() noexcept { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }
  /// Uniform on (0, 1]: safe to take the logarithm of.
  double uniform_pos() noexcept { return static_cast<double>(((*this)() >> 11) + 1) * 0x1.0p-53; }
  /// Uniform on [a, b).
  double uniform(double a, double b) noexcept { return a + (b - a) * uniform(); }
  /// Uniform integer in [0, n), n > 0 (Lemire's multiply-shift, bias below 2^-32 for n < 2^32).
  std::uint64_t below(std::uint64_t n) noexcept {
    __extension__ using u128 = unsigned __int128;
    const u128 p = static_cast<u128>((*this)()) * n;
    return static_cast<std::uint64_t>(p >> 64);
  }

  /// Standard normal: Boost.Random's ziggurat (Marsaglia & Tsang 2000), about 2.5x faster
  /// than Box-Muller; it matters where equilibrium sampling draws six normals per molecule.
  double normal() noexcept { return boost::random::normal_distribution<double>{}(*this); }

  /// Exponential with unit mean.
  double exponential() noexcept { return -std::log(uniform_pos()); }

  /// Unit vector uniform on the sphere.
  Vec3 isotropic() noexcept {
    const double cos_theta = 2.0 * uniform() - 1.0;
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const double phi = 2.0 * std::numbers::pi * uniform();
    return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
  }

  /// Velocity [m/s] of a molecule of mass [kg] from a Maxwellian at temperature [K]
  /// drifting with drift [m/s]: each component normal with sigma = sqrt(kT/m).
  /// Throws invalid_argument for T < 0 (T = 0 gives the drift) or m <= 0: one predictable
  /// branch per call beside three normal deviates, so it stays in the per-molecule path.
  Vec3 maxwellian(double temperature, double mass, const Vec3& drift = Vec3::Zero()) {
    if (!(temperature >= 0.0) || !(mass > 0.0) || !std::isfinite(temperature) || !std::isfinite(mass)) [[unlikely]]
      bad_gas(temperature, mass, false);
    const double sigma = std::sqrt(constants::boltzmann * temperature / mass);
    return drift + sigma * Vec3{normal(), normal(), normal()};
  }

  /// Normal speed ratio u = v_n / sqrt(2kT/m) of a molecule crossing a plane, from the
  /// flux-weighted drifting Maxwellian f(u) ~ u exp(-(u - s)^2), u > 0, with s the drift
  /// speed ratio along the crossing direction (any sign). Exact rejection sampling:
  /// s >= 0 uses the envelope (|z| + s) exp(-z^2), z = u - s (acceptance >= 1/2);
  /// -1/sqrt(2) <= s < 0 uses the Rayleigh tail z exp(-z^2), z > -s, accepted with
  /// (z + s) / z; its acceptance 1 - a sqrt(pi) erfcx(a), a = -s, falls as 1/(2 a^2), so
  /// s < -1/sqrt(2) instead writes f(u) ~ u exp(-2 a u) exp(-u^2) and draws u from the
  /// Gamma(2, rate 2a) factor, accepted with exp(-u^2): acceptance 2 a^2 times the tail's,
  /// the two equal at a = 1/sqrt(2), so every s < 0 accepts at least 34 % of draws and
  /// u ~ 1/a stays free of the cancellation z + s would suffer (the tail loop never
  /// accepted for s < -1e8). The samplers here are unchecked per-molecule primitives
  /// (callers validate T, m and the drift once, at construction); a non-finite s, on which
  /// the loops would never accept, returns NaN instead of hanging.
  double flux_normal_speed_ratio(double s) noexcept {
    if (s == 0.0) return std::sqrt(-std::log(uniform_pos()));  // gas at rest: Rayleigh, exact
    if (!(std::abs(s) <= std::numeric_limits<double>::max())) [[unlikely]]
      return std::numeric_limits<double>::quiet_NaN();
    if (s > 0.0) {
      const double p_rayleigh = 1.0 / (1.0 + std::sqrt(std::numbers::pi) * s);
      for (;;) {
        double z;
        if (uniform() < p_rayleigh) {
          z = std::sqrt(-std::log(uniform_pos()));
          if (uniform() < 0.5) z = -z;
        } else {
          z = normal() * std::numbers::sqrt2 * 0.5;
        }
        if (z <= -s) continue;
        if (uniform() * (std::abs(z) + s) < z + s) return z + s;
      }
    }
    if (s < -std::numbers::sqrt2 * 0.5) {
      const double half_rate_inv = 0.5 / -s;  // 1 / (2a), without overflowing 2a
      for (;;) {
        const double u = (std::log(uniform_pos()) + std::log(uniform_pos())) * -half_rate_inv;
        if (uniform() < std::exp(-u * u)) return u;
      }
    }
    for (;;) {
      const double z = std::sqrt(s * s - std::log(uniform_pos()));
      if (uniform() * z < z + s) return z + s;
    }
  }

  /// Velocity [m/s] of a molecule crossing a surface with unit normal `inward` (pointing
  /// into the domain it enters) from a Maxwellian gas at temperature [K] drifting with
  /// drift [m/s]: flux-weighted in the normal component (v . inward > 0), Maxwellian in
  /// the tangential ones. This is the inflow-boundary distribution, not the volume one.
  /// Throws invalid_argument for T <= 0 or m <= 0 (the drift speed ratio would be 0/0).
  Vec3 flux_maxwellian(double temperature, double mass, const Vec3& drift, const Vec3& inward) {
    if (!(temperature > 0.0) || !(mass > 0.0) || !std::isfinite(temperature) || !std::isfinite(mass)) [[unlikely]]
      bad_gas(temperature, mass, true);
    const double beta_inv = std::sqrt(2.0 * constants::boltzmann * temperature / mass);  // most probable speed
    const double sigma = beta_inv * std::numbers::sqrt2 * 0.5;
    const double s = drift.dot(inward) / beta_inv;
    const double vn = flux_normal_speed_ratio(s) * beta_inv;
    // Orthonormal tangents of `inward`.
    const Vec3 helper = std::abs(inward.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 t1 = inward.cross(helper).normalized();
    const Vec3 t2 = inward.cross(t1);
    const Vec3 drift_t = drift - drift.dot(inward) * inward;
    return vn * inward + drift_t + sigma * (normal() * t1 + normal() * t2);
  }

 private:
  [[gnu::cold]] [[gnu::noinline]] [[noreturn]] static void bad_gas(double temperature, double mass, bool flux) {
    if (flux)
      require_positive("temperature [K]", temperature);
    else
      require_non_negative("temperature [K]", temperature);
    require_positive("molecular mass [kg]", mass);
    fail("regolith: invalid Maxwellian (temperature " + std::to_string(temperature) + " K, mass " +
         std::to_string(mass) + " kg)");
  }
  constexpr void refill() noexcept {
    const auto out = philox4x32_10({block_, substream_, stream_lo_, stream_hi_}, key_);
    ++block_;
    buffer_[0] = (std::uint64_t{out[1]} << 32) | out[0];
    buffer_[1] = (std::uint64_t{out[3]} << 32) | out[2];
    next_ = 0;
  }

  std::array<std::uint32_t, 2> key_;
  std::uint32_t stream_lo_, stream_hi_, substream_;
  std::uint32_t block_ = 0;
  std::array<result_type, 2> buffer_{};
  unsigned next_ = 2;
};

}  // namespace regolith
