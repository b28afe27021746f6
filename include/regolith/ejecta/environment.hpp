// The secondary ejecta environment at a surface asset: the numerical results that
// DeStefano 2022 section 6 leaves empty.
//
// Estimator. The expected number of ejecta particles that strike a face of the asset over a
// duration T is an integral over primary impacts in the surrounding annulus (area A, primary
// flux per mass from a PrimarySource), their craters (section 5), the ejected mass by speed
// (5.3-5.4), zenith and azimuth (section 4.1) and fragment size (section 4.2), of the hit
// indicator of section 4.4 along the Kepler arc of section 4.3. It is estimated by Monte Carlo:
//   * one primary per sample, drawn at a ground distance D (log-uniform or by area), bearing
//     theta_C (uniform), mass m (log-uniform or by flux); weight = flux * A * T * p_target/p_proposal;
//   * N_e ejecta per primary. Brute force: azimuth, zenith and speed from their distributions.
//     Importance sampling (section 4.4's suggestion, made unbiased): the azimuth offset uniform
//     over the asset's field of view (4.5) with weight G(beta) * 2 beta_max; the zenith from its
//     distribution; the speed from the scaling-law distribution restricted to the window of
//     speeds that can enter the asset's volume (hitting_speed_window, exact), with weight
//     P(window). Every ejecta that could hit lies inside the proposal, so the estimate is
//     unbiased; most proposals hit.
//   * each hit carries number weight (mass weight) * (fragments per kg in the size range) and is
//     binned by face and by speed, incoming zenith and azimuth, diameter and source distance.
// Errors: the per-primary contributions are independent, so the variance of a bin is
// estimated from the sum of their squares.
//
// Frame: asset-centred. Bearings are measured at the asset from a fixed reference direction
// (north, or the 0-degree meridian at a pole); the surrounding region is treated as locally
// flat for bearings only (azimuths of arrival and of the primary flux), which is exact to
// O((D/r_m)^2); distances and trajectories use the sphere.
//
// Parallelism: OpenMP over fixed chunks of primaries, each primary drawing from
// Rng(seed, primary index), chunks reduced in order: identical results for any thread count.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <mutex>
#include <numbers>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/core/progress.hpp"
#include "regolith/core/random.hpp"
#include "regolith/ejecta/asset.hpp"
#include "regolith/ejecta/ballistics.hpp"
#include "regolith/ejecta/crater_scaling.hpp"
#include "regolith/ejecta/ejecta_distributions.hpp"
#include "regolith/ejecta/primary_flux.hpp"
#include "regolith/ejecta/regolith_properties.hpp"

namespace regolith::ejecta {

enum class Sampling { importance, brute_force };
enum class DistanceSampling { log_uniform, area };
enum class MassSampling { log_uniform, flux };

/// How the target regolith under each crater is described.
struct TargetModel {
  ScalingMaterial material = materials::regolith;
  RegimeRule regime = RegimeRule::minimum;
  /// Density from the paraboloid crater average 2.9 at the crater's depth (iterated, footnote 2)
  /// instead of the constant `density`.
  bool depth_dependent_density = true;
  /// Strength from 2.11 (exact average of 2.10) at the crater's depth instead of the material's Y.
  bool depth_dependent_strength = false;
  double density = 1600.0;   ///< [kg/m^3] when not depth dependent
  double depth_ratio = 5.0;  ///< K, crater diameter-to-depth (4.23)
};

/// Histogram axes for the binned fluxes.
struct EnvironmentBins {
  int speed = 25;
  double speed_max = 2500.0;  ///< [m/s]; faster arrivals go to the last bin
  int zenith = 18;            ///< over [0, pi]
  int azimuth = 24;           ///< over [0, 2 pi)
  int diameter = 20;          ///< log-spaced over the diameter range
  int distance = 20;          ///< log-spaced over the source annulus
};

struct EnvironmentSettings {
  CylinderAsset asset{};
  double source_min_distance = 10.0;   ///< ground distance of the nearest craters from the axis [m]
  double source_max_distance = 1.0e4;  ///< farthest [m]
  double impactor_mass_min = 1e-12;    ///< [kg]
  double impactor_mass_max = 1e-3;     ///< [kg]
  double diameter_min = 10e-6;         ///< ejecta fragments counted: diameter range [m]
  double diameter_max = 1e-2;
  double duration = seconds_per_year;  ///< [s]
  std::uint64_t primaries = 100000;
  int ejecta_per_primary = 8;
  Sampling sampling = Sampling::importance;
  DistanceSampling distance_sampling = DistanceSampling::log_uniform;
  MassSampling mass_sampling = MassSampling::log_uniform;
  TargetModel target{};
  EnvironmentBins bins{};
  std::uint64_t seed = 1;
  Body body{};

  void validate() const {
    asset.validate();
    require_greater("source_min_distance (must exceed the asset radius)", source_min_distance, asset.radius);
    require_greater("source_max_distance", source_max_distance, source_min_distance);
    if (!(source_max_distance < 0.25 * std::numbers::pi * body.radius))
      regolith::detail::throw_invalid("source_max_distance", source_max_distance, "< pi r_m / 4");
    require_positive("impactor_mass_min", impactor_mass_min);
    require_greater("impactor_mass_max", impactor_mass_max, impactor_mass_min);
    require_positive("diameter_min", diameter_min);
    require_greater("diameter_max", diameter_max, diameter_min);
    require_positive("duration", duration);
    require(primaries > 0, "primaries must be > 0");
    require(ejecta_per_primary > 0, "ejecta_per_primary must be > 0");
    require(bins.speed > 0 && bins.zenith > 0 && bins.azimuth > 0 && bins.diameter > 0 && bins.distance > 0,
            "every histogram needs at least one bin");
    // Histograms are allocated per chunk of primaries: sizes checked before allocating.
    require_count("bins.speed", bins.speed, 1, 1 << 16);
    require_count("bins.zenith", bins.zenith, 1, 1 << 16);
    require_count("bins.azimuth", bins.azimuth, 1, 1 << 16);
    require_count("bins.diameter", bins.diameter, 1, 1 << 16);
    require_count("bins.distance", bins.distance, 1, 1 << 16);
    require_count("ejecta_per_primary", ejecta_per_primary, 1, 1 << 20);
    require_positive("bins.speed_max", bins.speed_max);
    require_positive("target.density", target.density);
    require_positive("target.depth_ratio", target.depth_ratio);
  }
};

/// One histogram of flux [1/(m^2 s)] per bin with its one-sigma statistical error.
struct BinnedFlux {
  std::vector<double> edges;  ///< bin edges (size = bins + 1), SI units of the binned quantity
  std::vector<double> flux;
  std::vector<double> error;
};

enum class Quantity : int { speed = 0, zenith = 1, azimuth = 2, diameter = 3, distance = 4 };
inline constexpr int quantity_count = 5;
[[nodiscard]] inline const char* quantity_name(Quantity q) noexcept {
  constexpr const char* names[] = {"speed_m_s", "zenith_rad", "azimuth_rad", "diameter_m", "source_distance_m"};
  return names[static_cast<int>(q)];
}

struct FaceFlux {
  double flux = 0.0, error = 0.0;  ///< particles per m^2 of the face per second
  double mean_speed = 0.0;         ///< flux-weighted mean arrival speed [m/s]
  std::array<BinnedFlux, quantity_count> histograms;
};

struct EnvironmentResult {
  std::array<FaceFlux, face_count> faces;
  std::uint64_t primaries = 0, ejecta_samples = 0, hits = 0;
  double seconds = 0.0;  ///< wall time of the run
  double duration = 0.0;
  [[nodiscard]] const FaceFlux& face(Face f) const { return faces[static_cast<std::size_t>(f)]; }
  /// Particles striking the whole asset per second (faces times their areas).
  [[nodiscard]] double hits_per_second(const CylinderAsset& a) const {
    double s = 0;
    for (int f = 0; f < face_count; ++f) s += faces[f].flux * face_area(a, static_cast<Face>(f));
    return s;
  }
  /// Largest diameter [m] d such that at least one particle >= d is expected to hit the asset over
  /// the run's duration (from the size histograms, log-interpolated); 0 if fewer than one hit.
  [[nodiscard]] double largest_expected_diameter(const CylinderAsset& a) const {
    a.validate();
    const auto& e = faces[0].histograms[static_cast<int>(Quantity::diameter)].edges;
    require(e.size() >= 2, "largest_expected_diameter: the result holds no diameter histogram (not from a run)");
    const std::size_t n = e.size() - 1;
    std::vector<double> count(n, 0.0);
    for (int f = 0; f < face_count; ++f)
      for (std::size_t i = 0; i < n; ++i)
        count[i] += faces[f].histograms[static_cast<int>(Quantity::diameter)].flux[i] *
                    face_area(a, static_cast<Face>(f)) * duration;
    double above = 0.0;
    for (std::size_t i = n; i-- > 0;) {
      if (above + count[i] >= 1.0) {
        const double frac = (1.0 - above) / count[i];  // portion of bin i needed, from its top
        return e[i + 1] * std::pow(e[i] / e[i + 1], frac);
      }
      above += count[i];
    }
    return 0.0;
  }
};

template <PrimarySource Primary = IsotropicPrimary,
          ZenithDistribution Zenith = TruncatedGaussianZenith<RivalMandevillePeak>,
          AzimuthDistribution Azimuth = RivalMandevilleVariantAzimuth, SizeModel Sizes = OKeefeAhrensSizes>
class EjectaEnvironment {
 public:
  Primary primary{};
  Zenith zenith{};
  Azimuth azimuth{};
  Sizes sizes{};

  [[nodiscard]] EnvironmentResult run(const EnvironmentSettings& s) const {
    s.validate();
    const auto t0 = std::chrono::steady_clock::now();
    const Layout lay(s);
    const std::uint64_t n = s.primaries;
    const std::uint64_t chunk = std::max<std::uint64_t>(64, (n + 511) / 512);
    const std::uint64_t n_chunks = (n + chunk - 1) / chunk;
    std::vector<std::vector<double>> sums(n_chunks), sums2(n_chunks);
    std::vector<std::uint64_t> hits(n_chunks, 0), samples(n_chunks, 0);
    const Common common = make_common(s);
    std::atomic<std::uint64_t> done{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    Progress progress(static_cast<double>(n_chunks), "ejecta environment", "chunks");
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1)
#endif
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(n_chunks); ++k) {
      try {
        std::vector<double> sum(lay.size, 0.0), sum2(lay.size, 0.0), contrib(lay.size, 0.0);
        std::vector<int> touched;
        touched.reserve(64);
        const std::uint64_t first = static_cast<std::uint64_t>(k) * chunk, last = std::min(n, first + chunk);
        for (std::uint64_t i = first; i < last; ++i) {
          samples[k] += one_primary(s, lay, common, i, contrib, touched, hits[k]);
          for (int idx : touched) {
            sum[idx] += contrib[idx];
            sum2[idx] += contrib[idx] * contrib[idx];
            contrib[idx] = 0.0;
          }
          touched.clear();
        }
        sums[k] = std::move(sum);
        sums2[k] = std::move(sum2);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
      const auto d = ++done;
      if (thread_index() == 0) progress.update(static_cast<double>(d));
    }
    progress.update(static_cast<double>(n_chunks));
    progress.finish();
    if (error) std::rethrow_exception(error);
    // Ordered reduction: independent of the thread count.
    std::vector<double> total(lay.size, 0.0), total2(lay.size, 0.0);
    EnvironmentResult r;
    for (std::uint64_t k = 0; k < n_chunks; ++k) {
      for (std::size_t j = 0; j < lay.size; ++j) {
        total[j] += sums[k][j];
        total2[j] += sums2[k][j];
      }
      r.hits += hits[k];
      r.ejecta_samples += samples[k];
    }
    r.primaries = n;
    r.duration = s.duration;
    const double nd = static_cast<double>(n);
    auto sigma = [&](std::size_t j) { return std::sqrt(std::max(0.0, total2[j] - total[j] * total[j] / nd)); };
    for (int f = 0; f < face_count; ++f) {
      auto& ff = r.faces[f];
      const double norm = 1.0 / (face_area(s.asset, static_cast<Face>(f)) * s.duration);
      const std::size_t base = lay.face_base(f);
      ff.flux = total[base] * norm;
      ff.error = sigma(base) * norm;
      ff.mean_speed = total[base] > 0 ? total[base + 1] / total[base] : 0.0;
      for (int q = 0; q < quantity_count; ++q) {
        auto& h = ff.histograms[q];
        h.edges = lay.edges[q];
        const int nb = lay.bins[q];
        h.flux.resize(nb);
        h.error.resize(nb);
        for (int b = 0; b < nb; ++b) {
          const std::size_t j = base + lay.offset[q] + b;
          h.flux[b] = total[j] * norm;
          h.error[b] = sigma(j) * norm;
        }
      }
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

 private:
  // Accumulator layout per face: [total weight, sum of weight * speed, histogram bins...].
  struct Layout {
    std::array<int, quantity_count> bins{}, offset{};
    std::array<std::vector<double>, quantity_count> edges;
    std::array<bool, quantity_count> log{};
    std::size_t per_face = 0, size = 0;
    explicit Layout(const EnvironmentSettings& s) {
      const auto& b = s.bins;
      bins = {b.speed, b.zenith, b.azimuth, b.diameter, b.distance};
      const std::array<double, quantity_count> lo{0.0, 0.0, 0.0, s.diameter_min, s.source_min_distance};
      const std::array<double, quantity_count> hi{b.speed_max, std::numbers::pi, 2.0 * std::numbers::pi, s.diameter_max,
                                                  s.source_max_distance};
      log = {false, false, false, true, true};
      int off = 2;
      for (int q = 0; q < quantity_count; ++q) {
        offset[q] = off;
        off += bins[q];
        edges[q].resize(bins[q] + 1);
        for (int i = 0; i <= bins[q]; ++i) {
          const double t = static_cast<double>(i) / bins[q];
          edges[q][i] = log[q] ? lo[q] * std::pow(hi[q] / lo[q], t) : lo[q] + (hi[q] - lo[q]) * t;
        }
      }
      per_face = static_cast<std::size_t>(off);
      size = per_face * face_count;
    }
    [[nodiscard]] std::size_t face_base(int f) const noexcept { return per_face * static_cast<std::size_t>(f); }
    [[nodiscard]] int bin(int q, double x) const noexcept {
      const auto& e = edges[q];
      double t =
          log[q] ? std::log(x / e.front()) / std::log(e.back() / e.front()) : (x - e.front()) / (e.back() - e.front());
      return std::clamp(static_cast<int>(t * bins[q]), 0, bins[q] - 1);
    }
  };

  struct Common {
    double area = 0;        ///< of the source annulus [m^2]
    double flux_total = 0;  ///< primary flux in the mass range [1/(m^2 s)]
    double log_d = 0, log_m = 0;
    double hav_lo = 0, hav_hi = 0;  ///< 1 - cos(psi) at the annulus edges
  };

  [[nodiscard]] Common make_common(const EnvironmentSettings& s) const {
    Common c;
    const double r = s.body.radius;
    auto one_minus_cos = [&](double d) {
      const double h = std::sin(0.5 * d / r);
      return 2.0 * h * h;
    };
    c.hav_lo = one_minus_cos(s.source_min_distance);
    c.hav_hi = one_minus_cos(s.source_max_distance);
    c.area = 2.0 * std::numbers::pi * r * r * (c.hav_hi - c.hav_lo);
    c.flux_total = primary.flux(s.impactor_mass_min, s.impactor_mass_max);
    require_positive("primary flux in the impactor mass range", c.flux_total);
    c.log_d = std::log(s.source_max_distance / s.source_min_distance);
    c.log_m = std::log(s.impactor_mass_max / s.impactor_mass_min);
    return c;
  }

  // Processes primary i; returns the number of ejecta samples drawn.
  std::uint64_t one_primary(const EnvironmentSettings& s, const Layout& lay, const Common& c, std::uint64_t i,
                            std::vector<double>& contrib, std::vector<int>& touched, std::uint64_t& hit_count) const {
    Rng rng(s.seed, i);
    const double r = s.body.radius;
    // Source position.
    double D, w_pos = 1.0;
    if (s.distance_sampling == DistanceSampling::log_uniform) {
      D = s.source_min_distance * std::exp(c.log_d * rng.uniform());
      const double p_area = 2.0 * std::numbers::pi * r * std::sin(D / r) / c.area;
      w_pos = p_area * D * c.log_d;
    } else {
      const double u = c.hav_lo + (c.hav_hi - c.hav_lo) * rng.uniform();
      D = 2.0 * r * std::asin(std::sqrt(0.5 * u));
    }
    const double bearing_crater = 2.0 * std::numbers::pi * rng.uniform();  // of the crater seen from the asset
    // Impactor mass.
    double m, w_mass = 1.0;
    if (s.mass_sampling == MassSampling::log_uniform) {
      m = s.impactor_mass_min * std::exp(c.log_m * rng.uniform());
      w_mass = primary.flux_density(m) * m * c.log_m / c.flux_total;
    } else {
      m = mass_by_flux(s, c, rng.uniform());
    }
    const double w_primary = c.flux_total * c.area * s.duration * w_pos * w_mass / static_cast<double>(s.primaries);
    const PrimaryImpact imp = primary.sample_kinematics(rng, m);
    const double U = imp.speed * std::cos(imp.zenith);
    if (!(U > 1.0)) return 0;  // grazing to within a degree of the horizon: no cratering model
    const auto crater = make_crater(s, imp, U);
    if (!crater.has_ejecta()) return 0;
    const double v_rim = EjectaSpeedDistribution::rim_speed(crater, s.target.depth_ratio);
    if (!(v_rim < crater.max_speed())) return 0;
    const EjectaSpeedDistribution speeds(crater, v_rim);
    const FragmentSource src{crater.total_mass(), v_rim, crater.material().mu};
    const double w_crater = w_primary * speeds.ejected_mass() / s.ejecta_per_primary;
    const double to_asset = bearing_crater + std::numbers::pi;  // launch bearing that points at the axis
    const double beta_max = s.sampling == Sampling::importance ? azimuthal_half_fov(s.asset, D, s.body) : 0.0;
    for (int j = 0; j < s.ejecta_per_primary; ++j) {
      double offset, rel, w = w_crater, v;
      if (s.sampling == Sampling::importance) {
        offset = beta_max * (2.0 * rng.uniform() - 1.0);
        rel = detail::wrap_pi(to_asset + offset - imp.azimuth);
        w *= azimuth.pdf(rel, imp.zenith) * 2.0 * beta_max;
        const double gamma = zenith.sample(rng, EjectionGeometry{imp.zenith, rel});
        const auto chord = footprint_chord(s.asset, D, offset, s.body);
        if (!chord) continue;
        const auto window = hitting_speed_window(s.asset, *chord, gamma, s.body);
        if (!window) continue;
        const auto part = speeds.window(window->lo, window->hi);
        if (!(part.fraction > 0.0)) continue;
        w *= part.fraction;
        v = speeds.sample_in(rng, part);
        record(s, lay, rng, src, D, bearing_crater, offset, v, gamma, w, contrib, touched, hit_count);
      } else {
        rel = azimuth.sample(rng, imp.zenith);
        offset = detail::wrap_pi(imp.azimuth + rel - to_asset);
        const double gamma = zenith.sample(rng, EjectionGeometry{imp.zenith, rel});
        v = speeds.sample(rng);
        record(s, lay, rng, src, D, bearing_crater, offset, v, gamma, w, contrib, touched, hit_count);
      }
    }
    return static_cast<std::uint64_t>(s.ejecta_per_primary);
  }

  void record(const EnvironmentSettings& s, const Layout& lay, Rng& rng, const FragmentSource& src, double D,
              double bearing_crater, double offset, double v, double gamma, double w, std::vector<double>& contrib,
              std::vector<int>& touched, std::uint64_t& hit_count) const {
    const auto hit = hit_asset(s.asset, D, offset, v, gamma, s.body);
    if (!hit) return;
    const double per_kg = sizes.number_per_kg(v, src, s.diameter_min, s.diameter_max);
    if (!(per_kg > 0.0)) return;
    const double d = sizes.sample_diameter(rng, v, src, s.diameter_min, s.diameter_max);
    const double weight = w * per_kg;
    ++hit_count;
    const std::size_t base = lay.face_base(static_cast<int>(hit->face));
    auto add = [&](std::size_t idx, double x) {
      if (contrib[idx] == 0.0) touched.push_back(static_cast<int>(idx));
      contrib[idx] += x;
    };
    add(base, weight);
    add(base + 1, weight * hit->speed);
    double az = std::fmod(bearing_crater + offset, 2.0 * std::numbers::pi);
    if (az < 0) az += 2.0 * std::numbers::pi;
    const std::array<double, quantity_count> x{hit->speed, hit->zenith, az, d, D};
    for (int q = 0; q < quantity_count; ++q) add(base + lay.offset[q] + lay.bin(q, x[q]), weight);
  }

  [[nodiscard]] Crater make_crater(const EnvironmentSettings& s, const PrimaryImpact& imp, double U) const {
    const auto& t = s.target;
    const double g = s.body.gm / (s.body.radius * s.body.radius);
    ImpactConditions cond{.impactor_mass = imp.mass,
                          .impactor_density = imp.density,
                          .normal_speed = U,
                          .target_density = t.density,
                          .target_strength = t.material.strength,
                          .gravity = g};
    if (!t.depth_dependent_density && !t.depth_dependent_strength) return Crater(t.material, cond, t.regime);
    // Footnote 2: the density (and strength) sampled by the crater depend on its depth.
    for (int it = 0; it < 4; ++it) {
      const Crater c(t.material, cond, t.regime);
      const double depth = 2.0 * c.radius() / t.depth_ratio;
      if (t.depth_dependent_density) cond.target_density = bulk_density_paraboloid_average(depth);
      if (t.depth_dependent_strength) cond.target_strength = shear_strength_paraboloid_average(depth);
    }
    return Crater(t.material, cond, t.regime);
  }

  [[nodiscard]] double mass_by_flux(const EnvironmentSettings& s, const Common& c, double u) const {
    // Invert flux(m_lo, m) = u * flux_total by bisection in log m.
    double lo = std::log(s.impactor_mass_min), hi = std::log(s.impactor_mass_max);
    const double target = u * c.flux_total;
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      (primary.flux(s.impactor_mass_min, std::exp(mid)) < target ? lo : hi) = mid;
    }
    return std::exp(0.5 * (lo + hi));
  }
};

}  // namespace regolith::ejecta
