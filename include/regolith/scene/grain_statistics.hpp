// Grain-side diagnostics of the plume-surface scene (Bajpai et al. 2024 section III C-E,
// with the spray statistics the paper reports), as observers of any grain::Grains store (so any Dem contact law):
//   * RadialCrossings: grains crossing the cylinders r = R about the plume axis (the vertical
//     extraction lines 15 m and 35 m from the nozzle centreline of sections III C and E, an
//     axisymmetric line being a cylinder): speed, radial and vertical speed, the angle of
//     movement atan(V_v / V_H) of Fig. 14(b) as atan2(v_x, v_r) (conclusion (1): 2-15 degrees at
//     15 m), temperature and size of each crossing, and the mass flux W m / T and momentum flux
//     W m v / T through each cylinder. Crossing statistics are FLUX-weighted (a grain counts once
//     per crossing), while the reference's line profiles are field averages over the grains
//     present (density-weighted): fast grains weigh more here, by their share of the flux;
//   * TrajectoryRecorder: the paths of chosen grains (Fig. 13) as VTK polylines in the meridian
//     plane (r, height) and in 3D;
//   * HeightProfile: the maximum height grains reach (section III C, Fig. 16: 2 m without
//     grain-grain contacts against > 4 m with them), overall, as a quantile of per-grain maxima,
//     and as an envelope against r;
//   * OutflowLedger: mass, momentum and kinetic energy of the grains leaving through each outlet
//     (grain::Departure), in totals and as rates over a time window.
// Frames: gas/axisymmetric.hpp's and scene/hand_off.hpp's: x is the plume axis measured as HEIGHT
// above the ground (the ground plane is x = ground, the gas flows toward -x), (y, z) span the
// ground plane, r = hypot(y, z), the radial velocity v_r = (y v_y + z v_z) / r and the vertical
// one v_x. A simulated grain is a parcel of W real grains (W, the weight, is a scene-wide
// constant): counts are given as simulated grains and as real grains (sum of W), masses and
// fluxes in real kg (W m), distributions weighted by W.
// Grains are followed by their persistent id (grains.hpp: 0, 1, 2, ... in insertion order, never
// reused), so sorting and removal between observations do no harm; like Grains' own id map, the
// observers keep a few bytes per id ever inserted.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/grain/wall.hpp"
#include "regolith/io/csv.hpp"
#include "regolith/io/plot.hpp"
#include "regolith/io/vtk.hpp"

namespace regolith::scene {

/// Anything with grains() (a grain::Grains) and time() [s]: every grain::Dem.
template <class D>
concept GrainObservable = requires(const D& d) {
  { d.grains() } -> std::convertible_to<const grain::Grains&>;
  { d.time() } -> std::convertible_to<double>;
};

// ---------------------------------------------------------------------------------------
// Weighted distributions
// ---------------------------------------------------------------------------------------

/// Summary of a weighted sample: total weight, weighted mean, extremes and quantiles (NaN for an
/// empty sample).
struct Distribution {
  double weight = 0.0;  ///< sum of the weights (real grains)
  double mean = std::numeric_limits<double>::quiet_NaN();
  double min = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
  double p05 = std::numeric_limits<double>::quiet_NaN();  ///< 5 % quantile
  double p50 = std::numeric_limits<double>::quiet_NaN();  ///< median
  double p95 = std::numeric_limits<double>::quiet_NaN();  ///< 95 % quantile
};

/// The p-quantile of a weighted sample (p in [0, 1]): the smallest value x whose weighted
/// empirical distribution function F(x) = sum(w_i, x_i <= x) / sum(w_i) reaches p (the inverse of
/// F; p = 0 gives the minimum, p = 1 the maximum). Weights must be > 0. NaN for an empty sample.
/// `sorted` pairs (value, weight) must be sorted by value.
[[nodiscard]] inline double weighted_quantile_sorted(std::span<const std::pair<double, double>> sorted, double p) {
  require_probability("quantile p", p);
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  double total = 0.0;
  for (const auto& [x, w] : sorted) total += w;
  const double target = p * total;
  double cumulative = 0.0;
  for (const auto& [x, w] : sorted) {
    cumulative += w;
    if (cumulative >= target) return x;
  }
  return sorted.back().first;  // round-off left the sum a hair below p total
}

/// Distribution of (value, weight) pairs; sorts them in place (by value, ties by weight).
[[nodiscard]] inline Distribution weighted_distribution(std::vector<std::pair<double, double>>& sample) {
  Distribution d;
  if (sample.empty()) return d;
  std::sort(sample.begin(), sample.end());
  double sw = 0.0, swx = 0.0;
  for (const auto& [x, w] : sample) sw += w, swx += w * x;
  d.weight = sw;
  d.mean = swx / sw;
  d.min = sample.front().first;
  d.max = sample.back().first;
  d.p05 = weighted_quantile_sorted(sample, 0.05);
  d.p50 = weighted_quantile_sorted(sample, 0.50);
  d.p95 = weighted_quantile_sorted(sample, 0.95);
  return d;
}

namespace detail {
// Time windows are half-open, [start, end): consecutive windows count each event once.
inline void check_window(double start, double end) {
  require_ordered("window start [s]", start, "window end [s]", end);
}
inline bool in_window(double t, double start, double end) noexcept { return t >= start && t < end; }
// Strictly increasing observation times: a crossing is interpolated between two of them.
inline void check_next_time(std::string_view who, long long observations, double last, double time) {
  require_finite(std::string(who).append(" observation time [s]"), time);
  if (observations > 0)
    require_ordered(std::string(who).append(" previous observation time [s]"), last,
                    std::string(who).append(" observation time [s]"), time);
}
inline std::string gnuplot_number(double v) { return regolith::detail::format_value(v); }
}  // namespace detail

// ---------------------------------------------------------------------------------------
// RadialCrossings
// ---------------------------------------------------------------------------------------

/// One crossing of a cylinder r = R, at the interpolated crossing point.
struct CrossingRecord {
  std::uint64_t id = 0;         ///< the grain's persistent id
  bool outward = true;          ///< false: an inward crossing (from r >= R to r < R)
  double time = 0.0;            ///< [s]
  double height = 0.0;          ///< above the ground, x - ground [m]
  double azimuth = 0.0;         ///< atan2(z, y) of the crossing point [rad]
  double speed = 0.0;           ///< |v| [m/s]
  double radial_speed = 0.0;    ///< v_r [m/s]
  double vertical_speed = 0.0;  ///< v_x [m/s]
  double angle = 0.0;           ///< atan2(v_x, v_r) [degrees]: the reference's angle of movement
  double temperature = 0.0;     ///< [K]
  double diameter = 0.0;        ///< [m]
  double mass = 0.0;            ///< of one real grain [kg]
  double weight = 1.0;          ///< W, real grains per simulated grain
};

/// Per-crossing quantities a distribution or histogram can be taken of.
enum class CrossingQuantity : int { speed, radial_speed, vertical_speed, angle, height, temperature, diameter };
[[nodiscard]] inline double value_of(const CrossingRecord& c, CrossingQuantity q) noexcept {
  switch (q) {
    case CrossingQuantity::speed:
      return c.speed;
    case CrossingQuantity::radial_speed:
      return c.radial_speed;
    case CrossingQuantity::vertical_speed:
      return c.vertical_speed;
    case CrossingQuantity::angle:
      return c.angle;
    case CrossingQuantity::height:
      return c.height;
    case CrossingQuantity::temperature:
      return c.temperature;
    case CrossingQuantity::diameter:
      return c.diameter;
  }
  return 0.0;
}

struct CrossingSettings {
  std::vector<double> radii{15.0, 35.0};  ///< cylinders r = R [m], > 0, distinct (the reference's lines)
  double weight = 1.0;                    ///< W, real grains per simulated grain, > 0
  double ground = 0.0;                    ///< the ground plane x = ground [m]
  int speed_bins = 60;                    ///< histogram of |v| over [0, speed_max)
  double speed_max = 600.0;               ///< [m/s]
  int angle_bins = 90;                    ///< histogram of the angle over [angle_min, angle_max)
  double angle_min = -90.0;               ///< [degrees]
  double angle_max = 90.0;                ///< [degrees]
  void validate() const {
    require_nonempty("CrossingSettings::radii", radii.size());
    for (std::size_t k = 0; k < radii.size(); ++k) {
      require_positive("CrossingSettings::radii[" + std::to_string(k) + "] [m]", radii[k]);
      for (std::size_t j = 0; j < k; ++j)
        require(radii[j] != radii[k], "CrossingSettings::radii[" + std::to_string(k) +
                                          "] = " + regolith::detail::format_value(radii[k]) + " m repeats radii[" +
                                          std::to_string(j) + "]");
    }
    require_positive("CrossingSettings::weight W", weight);
    require_finite("CrossingSettings::ground [m]", ground);
    require_count("CrossingSettings::speed_bins", speed_bins, 1, 1 << 20);
    require_positive("CrossingSettings::speed_max [m/s]", speed_max);
    require_count("CrossingSettings::angle_bins", angle_bins, 1, 1 << 20);
    require_ordered("CrossingSettings::angle_min [degrees]", angle_min, "CrossingSettings::angle_max [degrees]",
                    angle_max);
  }
};

/// Grains of diameter in [min, max) [m]; the default takes every size. Polydisperse runs compare
/// speeds and angles per size (the reference: ~450 m/s at 15 m for 100 um, ~130 m/s for 1 mm).
struct DiameterRange {
  double min = 0.0;                                      ///< [m], >= 0
  double max = std::numeric_limits<double>::infinity();  ///< [m], > min (may be infinite)
  [[nodiscard]] bool contains(double d) const noexcept { return d >= min && d < max; }
  void validate() const {
    require_non_negative("DiameterRange::min [m]", min);
    if (!(max > min))
      fail("DiameterRange::max [m] = " + regolith::detail::format_value(max) +
           " must exceed DiameterRange::min = " + regolith::detail::format_value(min));
  }
};

/// What crossed one cylinder in a time window [start, end).
struct CrossingSummary {
  double radius = 0.0;                  ///< R [m]
  DiameterRange sizes;                  ///< the grain sizes summed
  double window_start = 0.0;            ///< [s]
  double window_end = 0.0;              ///< [s]
  std::uint64_t outward = 0;            ///< outward crossings (simulated grains)
  std::uint64_t inward = 0;             ///< inward crossings (simulated grains)
  double outward_real = 0.0;            ///< real grains out, sum of W
  double inward_real = 0.0;             ///< real grains in
  double outward_mass = 0.0;            ///< real kg out, sum of W m
  double inward_mass = 0.0;             ///< real kg in
  double mass_flux = 0.0;               ///< outward, sum of W m / T [kg/s]
  double net_mass_flux = 0.0;           ///< (out - in) / T [kg/s]
  double radial_momentum_flux = 0.0;    ///< outward crossings' sum of W m v_r / T [N]
  double vertical_momentum_flux = 0.0;  ///< outward crossings' sum of W m v_x / T [N]
  /// Net radial momentum carried outward, (sum_out W m v_r - sum_in W m v_r) / T [N]: an inward
  /// grain (v_r < 0) removes its momentum from outside, so it adds |v_r| W m (the flux of the
  /// momentum tensor rho v_r v_r through the cylinder).
  double net_radial_momentum_flux = 0.0;
  Distribution speed, angle, height, temperature;  ///< of the outward crossings, weighted by W
};

/// Detects each grain's crossings of the cylinders r = R between successive observations. A
/// grain crosses outward when its previous r < R and its current r >= R (inward the other way);
/// the crossing point is where the straight segment between the two observed positions meets
/// the cylinder (the root of |q0 + s (q1 - q0)|^2 = R^2 in s, q = (y, z)), and time, height and
/// velocity are linear in s between the observations: exact for a grain in uniform motion, and
/// for constant forces along the axis (gravity) the time and v_x stay exact while the height is
/// off by at most g dt^2 / 8. A grain seen for the first time (inserted, or present only from
/// this observation on) has no crossing yet; a grain gone (departed) ends its record. A grain
/// that crosses and re-crosses within one interval is not seen: observe every step, or often
/// enough that a grain moves much less than the distance between cylinders. A grain wrapped
/// across a periodic side of the Dem's domain jumps, and the segment is not its path: use
/// domains open in (y, z), as the plume scene's is.
/// The scan over grains is one OpenMP loop (each grain writes its own slots); the records are
/// then made in grain order by one thread: the same records for any thread count.
class RadialCrossings {
 public:
  explicit RadialCrossings(CrossingSettings settings = {}) : s_(std::move(settings)) {
    s_.validate();
    records_.resize(s_.radii.size());
  }

  [[nodiscard]] const CrossingSettings& settings() const noexcept { return s_; }
  [[nodiscard]] std::size_t radii() const noexcept { return s_.radii.size(); }
  [[nodiscard]] double radius(std::size_t k) const {
    require_index("crossing radius index", k, s_.radii.size());
    return s_.radii[k];
  }
  [[nodiscard]] long long observations() const noexcept { return observations_; }
  /// Times of the first and the latest observation [s] (NaN before the first).
  [[nodiscard]] double first_observation_time() const noexcept { return first_time_; }
  [[nodiscard]] double last_observation_time() const noexcept { return last_time_; }
  /// Every crossing of cylinder k (outward and inward) in the order found.
  [[nodiscard]] const std::vector<CrossingRecord>& records(std::size_t k) const {
    require_index("crossing radius index", k, s_.radii.size());
    return records_[k];
  }

  /// Observes the grains at `time` [s] (strictly after the previous observation).
  void observe(const grain::Grains& g, double time) {
    detail::check_next_time("RadialCrossings", observations_, last_time_, time);
    const Index n = g.size();
    const std::size_t K = s_.radii.size();
    ++stamp_;
    std::uint64_t max_id = 0;
    for (Index i = 0; i < n; ++i) max_id = std::max(max_id, g.id(i));
    if (n > 0 && slot_.size() <= max_id) slot_.resize(max_id + 1, Slot{});
    old_slot_.resize(static_cast<std::size_t>(n));
    r2_.resize(static_cast<std::size_t>(n));
    flags_.assign(static_cast<std::size_t>(n) * K, 0);
    const double* x = g.x_data();
    const double* radii = s_.radii.data();
    const std::uint32_t previous = stamp_ - 1, current = stamp_;
    const int kk = static_cast<int>(K);
    std::int8_t* fl = flags_.data();
#ifdef _OPENMP
#pragma omp parallel for schedule(static) if (n >= parallel_threshold)
#endif
    for (Index i = 0; i < n; ++i) {
      const auto is = static_cast<std::size_t>(i);
      Slot& slot = slot_[static_cast<std::size_t>(g.id(i))];
      const double y = x[3 * i + 1], z = x[3 * i + 2];
      const double r2 = y * y + z * z;
      r2_[is] = r2;
      const std::int64_t j = slot.stamp == previous && previous > 0 ? slot.index : -1;
      old_slot_[is] = j;
      slot = Slot{static_cast<std::int64_t>(i), current};
      if (j < 0) continue;
      const double r2_old = prev_r2_[static_cast<std::size_t>(j)];
      for (int k = 0; k < kk; ++k) {
        const double R2 = radii[k] * radii[k];
        // inside before minus inside now: +1 outward, -1 inward, 0 neither (no branch)
        fl[is * K + static_cast<std::size_t>(k)] = static_cast<std::int8_t>(int{r2_old < R2} - int{r2 < R2});
      }
    }
    // The records, in grain order, by one thread (crossings are few: the flags are skipped 8 at
    // a time).
    const double* v = g.v_data();
    const std::size_t nf = flags_.size();
    for (std::size_t f = 0; f < nf;) {
      if (f + 8 <= nf) {
        std::uint64_t word;
        std::memcpy(&word, fl + f, 8);
        if (word == 0) {
          f += 8;
          continue;
        }
      }
      const std::int8_t flag = fl[f];
      if (flag != 0) {
        const std::size_t is = f / K, k = f % K;
        const auto i = static_cast<Index>(is);
        const auto j = static_cast<std::size_t>(old_slot_[is]);
        records_[k].push_back(interpolate(flag > 0, s_.radii[k], &prev_x_[3 * j], &prev_v_[3 * j], last_time_,
                                          &x[3 * i], &v[3 * i], time, g, i));
      }
      ++f;
    }
    prev_x_.assign(x, x + 3 * n);
    prev_v_.assign(v, v + 3 * n);
    prev_r2_.swap(r2_);
    if (observations_ == 0) first_time_ = time;
    last_time_ = time;
    ++observations_;
  }
  /// Observes a Dem (or anything GrainObservable) at its current time.
  template <GrainObservable D>
  void observe(const D& dem) {
    observe(dem.grains(), dem.time());
  }

  /// Counts, fluxes and distributions of cylinder k over the window [start, end) [s], of the
  /// grains with diameters in `sizes`.
  [[nodiscard]] CrossingSummary summary(std::size_t k, double start, double end, DiameterRange sizes = {}) const {
    require_index("crossing radius index", k, s_.radii.size());
    detail::check_window(start, end);
    sizes.validate();
    CrossingSummary c;
    c.radius = s_.radii[k];
    c.sizes = sizes;
    c.window_start = start;
    c.window_end = end;
    double out_pr = 0.0, out_px = 0.0, in_pr = 0.0;
    std::vector<std::pair<double, double>> speed, angle, height, temperature;
    for (const auto& r : records_[k]) {
      if (!detail::in_window(r.time, start, end) || !sizes.contains(r.diameter)) continue;
      const double kg = r.weight * r.mass;
      if (r.outward) {
        ++c.outward;
        c.outward_real += r.weight;
        c.outward_mass += kg;
        out_pr += kg * r.radial_speed;
        out_px += kg * r.vertical_speed;
        speed.emplace_back(r.speed, r.weight);
        angle.emplace_back(r.angle, r.weight);
        height.emplace_back(r.height, r.weight);
        temperature.emplace_back(r.temperature, r.weight);
      } else {
        ++c.inward;
        c.inward_real += r.weight;
        c.inward_mass += kg;
        in_pr += kg * r.radial_speed;
      }
    }
    const double T = end - start;
    c.mass_flux = c.outward_mass / T;
    c.net_mass_flux = (c.outward_mass - c.inward_mass) / T;
    c.radial_momentum_flux = out_pr / T;
    c.vertical_momentum_flux = out_px / T;
    c.net_radial_momentum_flux = (out_pr - in_pr) / T;
    c.speed = weighted_distribution(speed);
    c.angle = weighted_distribution(angle);
    c.height = weighted_distribution(height);
    c.temperature = weighted_distribution(temperature);
    return c;
  }
  /// Over every crossing recorded so far (the window from the first observation to just after the last).
  [[nodiscard]] CrossingSummary summary(std::size_t k) const {
    require(observations_ >= 2, "RadialCrossings::summary without a window needs at least 2 observations");
    return summary(k, first_time_, std::nextafter(last_time_, std::numeric_limits<double>::infinity()));
  }

  /// The weighted p-quantile (p in [0, 1]) of a quantity over the outward crossings of cylinder k
  /// in [start, end) by grains of diameters in `sizes` (weighted_quantile_sorted's definition).
  [[nodiscard]] double quantile(std::size_t k, CrossingQuantity q, double p, double start, double end,
                                DiameterRange sizes = {}) const {
    require_index("crossing radius index", k, s_.radii.size());
    require_probability("quantile p", p);
    detail::check_window(start, end);
    sizes.validate();
    std::vector<std::pair<double, double>> sample;
    for (const auto& r : records_[k])
      if (r.outward && detail::in_window(r.time, start, end) && sizes.contains(r.diameter))
        sample.emplace_back(value_of(r, q), r.weight);
    std::sort(sample.begin(), sample.end());
    return weighted_quantile_sorted(sample, p);
  }

  /// Histogram bin edges of |v| [m/s] or of the angle [degrees] (q = speed or angle).
  [[nodiscard]] std::vector<double> histogram_edges(CrossingQuantity q) const {
    const bool sp = q == CrossingQuantity::speed;
    require(sp || q == CrossingQuantity::angle, "RadialCrossings histograms are of speed or angle");
    const int nb = sp ? s_.speed_bins : s_.angle_bins;
    const double lo = sp ? 0.0 : s_.angle_min, hi = sp ? s_.speed_max : s_.angle_max;
    std::vector<double> e(static_cast<std::size_t>(nb) + 1);
    for (int b = 0; b <= nb; ++b) e[static_cast<std::size_t>(b)] = b == nb ? hi : lo + (hi - lo) * b / nb;
    return e;
  }
  /// Real grains (sum of W) of the outward crossings of cylinder k in [start, end) by grains of
  /// diameters in `sizes`, per bin of histogram_edges(q); those outside the edges are in
  /// `outside`, the real kg per bin in `mass` (when given).
  [[nodiscard]] std::vector<double> histogram(std::size_t k, CrossingQuantity q, double start, double end,
                                              DiameterRange sizes = {}, double* outside = nullptr,
                                              std::vector<double>* mass = nullptr) const {
    require_index("crossing radius index", k, s_.radii.size());
    detail::check_window(start, end);
    sizes.validate();
    const auto e = histogram_edges(q);
    const std::size_t nb = e.size() - 1;
    std::vector<double> h(nb, 0.0);
    if (mass) mass->assign(nb, 0.0);
    double out = 0.0;
    for (const auto& r : records_[k]) {
      if (!r.outward || !detail::in_window(r.time, start, end) || !sizes.contains(r.diameter)) continue;
      const double x = value_of(r, q);
      if (!(x >= e.front()) || !(x < e.back())) {
        out += r.weight;
        continue;
      }
      auto b = static_cast<std::size_t>((x - e.front()) / (e.back() - e.front()) * static_cast<double>(nb));
      b = std::min(b, nb - 1);
      while (b > 0 && x < e[b]) --b;  // the division can put x a hair across an edge
      while (b + 1 < nb && x >= e[b + 1]) ++b;
      h[b] += r.weight;
      if (mass) (*mass)[b] += r.weight * r.mass;
    }
    if (outside) *outside = out;
    return h;
  }

  /// Every crossing record of every cylinder: radius_m, outward (1/0), and the record's fields.
  void write_records_csv(const std::string& path) const {
    io::CsvWriter csv(
        path, {"radius_m", "outward", "id", "time_s", "height_m", "azimuth_rad", "speed_m_s", "radial_speed_m_s",
               "vertical_speed_m_s", "angle_deg", "temperature_K", "diameter_m", "mass_kg", "weight"});
    for (std::size_t k = 0; k < s_.radii.size(); ++k)
      for (const auto& r : records_[k])
        csv.row({s_.radii[k], r.outward ? 1.0 : 0.0, static_cast<double>(r.id), r.time, r.height, r.azimuth, r.speed,
                 r.radial_speed, r.vertical_speed, r.angle, r.temperature, r.diameter, r.mass, r.weight});
  }
  /// One row per cylinder and diameter bin: summary(k, start, end, bin). `diameter_edges` [m]
  /// (>= 2, increasing) make the bins [e_i, e_i+1); empty: one bin of every size, [0, inf).
  void write_summary_csv(const std::string& path, double start, double end,
                         const std::vector<double>& diameter_edges = {}) const {
    detail::check_window(start, end);
    require(diameter_edges.empty() || diameter_edges.size() >= 2,
            "RadialCrossings::write_summary_csv diameter_edges needs >= 2 edges (one bin) or none");
    std::vector<DiameterRange> bins;
    if (diameter_edges.empty()) bins.push_back({});
    for (std::size_t i = 0; i + 1 < diameter_edges.size(); ++i) {
      bins.push_back({diameter_edges[i], diameter_edges[i + 1]});
      bins.back().validate();
    }
    io::CsvWriter csv(path, {"radius_m",
                             "diameter_lo_m",
                             "diameter_hi_m",
                             "window_start_s",
                             "window_end_s",
                             "outward",
                             "inward",
                             "outward_real",
                             "inward_real",
                             "outward_mass_kg",
                             "inward_mass_kg",
                             "mass_flux_kg_s",
                             "net_mass_flux_kg_s",
                             "radial_momentum_flux_N",
                             "vertical_momentum_flux_N",
                             "net_radial_momentum_flux_N",
                             "speed_mean_m_s",
                             "speed_min_m_s",
                             "speed_max_m_s",
                             "speed_p05_m_s",
                             "speed_p50_m_s",
                             "speed_p95_m_s",
                             "angle_mean_deg",
                             "angle_min_deg",
                             "angle_max_deg",
                             "angle_p05_deg",
                             "angle_p50_deg",
                             "angle_p95_deg",
                             "height_mean_m",
                             "height_max_m",
                             "temperature_mean_K",
                             "temperature_max_K"});
    for (std::size_t k = 0; k < s_.radii.size(); ++k)
      for (const auto& bin : bins) {
        const auto c = summary(k, start, end, bin);
        csv.row({c.radius,
                 c.sizes.min,
                 c.sizes.max,
                 c.window_start,
                 c.window_end,
                 static_cast<double>(c.outward),
                 static_cast<double>(c.inward),
                 c.outward_real,
                 c.inward_real,
                 c.outward_mass,
                 c.inward_mass,
                 c.mass_flux,
                 c.net_mass_flux,
                 c.radial_momentum_flux,
                 c.vertical_momentum_flux,
                 c.net_radial_momentum_flux,
                 c.speed.mean,
                 c.speed.min,
                 c.speed.max,
                 c.speed.p05,
                 c.speed.p50,
                 c.speed.p95,
                 c.angle.mean,
                 c.angle.min,
                 c.angle.max,
                 c.angle.p05,
                 c.angle.p50,
                 c.angle.p95,
                 c.height.mean,
                 c.height.max,
                 c.temperature.mean,
                 c.temperature.max});
      }
  }
  /// Histograms of speed (quantity 0) and angle (quantity 1) of the outward crossings in
  /// [start, end), one row per (cylinder, quantity, bin): edges, real grains, their fraction of
  /// the cylinder's outward real grains (those outside the edges included), real kg, real grains per s.
  void write_histograms_csv(const std::string& path, double start, double end) const {
    detail::check_window(start, end);
    io::CsvWriter csv(path, {"radius_m", "quantity", "bin_lo", "bin_hi", "bin_mid", "real_grains", "real_fraction",
                             "mass_kg", "real_grains_per_s"});
    for (std::size_t k = 0; k < s_.radii.size(); ++k) {
      const auto c = summary(k, start, end);
      for (int qi = 0; qi < 2; ++qi) {
        const auto q = qi == 0 ? CrossingQuantity::speed : CrossingQuantity::angle;
        const auto e = histogram_edges(q);
        std::vector<double> kg;
        const auto h = histogram(k, q, start, end, {}, nullptr, &kg);
        for (std::size_t b = 0; b < h.size(); ++b)
          csv.row({s_.radii[k], double(qi), e[b], e[b + 1], 0.5 * (e[b] + e[b + 1]), h[b],
                   c.outward_real > 0.0 ? h[b] / c.outward_real : 0.0, kg[b], h[b] / (end - start)});
      }
    }
  }
  /// PNG of write_histograms_csv's file: speed and angle distributions, one curve per cylinder.
  /// Returns false (the script left next to the PNG) when gnuplot is absent or fails.
  bool plot_histograms(const std::string& histograms_csv, const std::string& png) const {
    std::string s =
        "set terminal pngcairo size 1200,500 noenhanced\nset datafile separator ','\nset output '" + png +
        "'\nset multiplot layout 1,2\nset ylabel 'fraction of real grains crossing outward'\nset key top right\n";
    for (int qi = 0; qi < 2; ++qi) {
      s += qi == 0 ? "set xlabel 'grain speed |v| [m/s]'\nset title 'speed at the cylinders r = R'\nplot "
                   : "set xlabel 'angle of movement atan2(v_x, v_r) [degrees]'\nset title 'trajectory angle'\nplot ";
      for (std::size_t k = 0; k < s_.radii.size(); ++k) {
        const std::string R = detail::gnuplot_number(s_.radii[k]);
        s += (k ? ", '" : "'") + histograms_csv + "' every ::1 using (($1==" + R + " && $2==" + std::to_string(qi) +
             ")?$5:1/0):7 with histeps lw 2 title 'r = " + R + " m'";
      }
      s += "\n";
    }
    s += "unset multiplot\n";
    return io::run_gnuplot(png + ".gp", s);
  }

 private:
  // Below this many grains a parallel region costs more than the scan (and can wait long for a
  // second thread when the cores are oversubscribed).
  static constexpr Index parallel_threshold = 8192;

  struct Slot {
    std::int64_t index = -1;  ///< index in the observation stamped
    std::uint32_t stamp = 0;  ///< observation number (from 1) of index; 0: never seen
  };

  [[nodiscard]] CrossingRecord interpolate(bool outward, double R, const double* x0, const double* v0, double t0,
                                           const double* x1, const double* v1, double t1, const grain::Grains& g,
                                           Index i) const {
    // |q0 + s dq|^2 = R^2: a s^2 + b s + c = 0 with c < 0 (inside at s = 0) outward, c >= 0
    // inward; either way a > 0 (the segment moves in (y, z)) and the discriminant is >= 0.
    const double qy = x0[1], qz = x0[2], dy = x1[1] - x0[1], dz = x1[2] - x0[2];
    const double a = dy * dy + dz * dz, b = 2.0 * (qy * dy + qz * dz), c = qy * qy + qz * qz - R * R;
    const double root = std::sqrt(std::max(0.0, b * b - 4.0 * a * c));
    double s;
    if (outward)  // the positive root; the forms without cancellation
      s = b >= 0.0 ? 2.0 * c / (-b - root) : (-b + root) / (2.0 * a);
    else  // the first root on the way in (b < 0 there)
      s = b < 0.0 ? 2.0 * c / (-b + root) : 0.0;
    s = std::clamp(s, 0.0, 1.0);
    CrossingRecord r;
    r.id = g.id(i);
    r.outward = outward;
    r.time = t0 + s * (t1 - t0);
    const Vec3 p(x0[0] + s * (x1[0] - x0[0]), qy + s * dy, qz + s * dz);
    const Vec3 v(v0[0] + s * (v1[0] - v0[0]), v0[1] + s * (v1[1] - v0[1]), v0[2] + s * (v1[2] - v0[2]));
    r.height = p.x() - s_.ground;
    r.azimuth = std::atan2(p.z(), p.y());
    const double rho = std::hypot(p.y(), p.z());
    r.radial_speed = (p.y() * v.y() + p.z() * v.z()) / rho;
    r.vertical_speed = v.x();
    r.speed = v.norm();
    r.angle = std::atan2(r.vertical_speed, r.radial_speed) * (180.0 / std::numbers::pi);
    r.temperature = g.temperature(i);
    r.diameter = 2.0 * g.radius(i);
    r.mass = g.mass(i);
    r.weight = s_.weight;
    return r;
  }

  CrossingSettings s_;
  std::vector<std::vector<CrossingRecord>> records_;
  std::vector<Slot> slot_;  // by id
  std::vector<double> prev_x_, prev_v_, prev_r2_, r2_;
  std::vector<std::int64_t> old_slot_;
  std::vector<std::int8_t> flags_;
  std::uint32_t stamp_ = 0;
  long long observations_ = 0;
  double last_time_ = std::numeric_limits<double>::quiet_NaN();
  double first_time_ = std::numeric_limits<double>::quiet_NaN();
};

// ---------------------------------------------------------------------------------------
// TrajectoryRecorder
// ---------------------------------------------------------------------------------------

struct TrajectorySettings {
  /// Explicit ids to follow; when empty, the first max_lines ids (in id order) that are
  /// multiples of id_stride are chosen as they appear.
  std::vector<std::uint64_t> ids{};
  long long max_lines = 100;  ///< lines chosen by stride, in [1, 2^24]
  long long id_stride = 1;    ///< follow ids 0, k, 2k, ... (k >= 1)
  long long every = 1;        ///< record a point every n-th observation (n >= 1)
  /// Points kept per line (>= 2; a point is 64 bytes): a line that reaches it stops recording
  /// and is marked truncated, so a long run cannot exhaust memory.
  long long max_points = 100000;
  double ground = 0.0;  ///< the ground plane x = ground [m]
  void validate() const {
    require_count("TrajectorySettings::max_lines", max_lines, 1, 1 << 24);
    require_count("TrajectorySettings::id_stride", id_stride, 1, 1LL << 40);
    require_count("TrajectorySettings::every", every, 1, 1LL << 40);
    require_count("TrajectorySettings::max_points", max_points, 2, 1LL << 32);
    require_finite("TrajectorySettings::ground [m]", ground);
  }
};

/// One recorded point of a trajectory.
struct TrajectoryPoint {
  double time = 0.0;             ///< [s]
  Vec3 position = Vec3::Zero();  ///< plume frame [m]
  Vec3 velocity = Vec3::Zero();  ///< [m/s]
  double temperature = 0.0;      ///< [K]
};

/// The recorded path of one grain.
struct Trajectory {
  std::uint64_t id = 0;
  double diameter = 0.0;   ///< [m]
  double mass = 0.0;       ///< one real grain [kg]
  bool ended = false;      ///< the grain has left the store (departed or removed)
  bool truncated = false;  ///< max_points reached: later points were not recorded
  std::vector<TrajectoryPoint> points;
};

/// Records the positions of up to max_lines chosen grains every `every`-th observation, and
/// writes them as VTK polylines in the meridian plane (r, height, 0) and in 3D, and as CSV.
/// Choosing by stride costs one pass over the ids new since the last recorded observation; the
/// chosen grains are then found by id in O(1) each.
class TrajectoryRecorder {
 public:
  explicit TrajectoryRecorder(TrajectorySettings settings = {}) : s_(std::move(settings)) {
    s_.validate();
    for (const auto id : s_.ids) {
      require(line_of_.find(id) == line_of_.end(), "TrajectorySettings::ids holds id " + std::to_string(id) + " twice");
      line_of_.emplace(id, lines_.size());
      lines_.push_back(Trajectory{id, 0.0, 0.0, false, false, {}});
    }
  }

  [[nodiscard]] const TrajectorySettings& settings() const noexcept { return s_; }
  /// The followed grains (explicit ids: all of them, some perhaps with no point yet).
  [[nodiscard]] const std::vector<Trajectory>& lines() const noexcept { return lines_; }
  [[nodiscard]] long long observations() const noexcept { return observations_; }

  void observe(const grain::Grains& g, double time) {
    detail::check_next_time("TrajectoryRecorder", observations_, last_time_, time);
    const bool record = observations_ % s_.every == 0;
    ++observations_;
    last_time_ = time;
    if (!record) return;
    if (s_.ids.empty() && static_cast<long long>(lines_.size()) < s_.max_lines) choose(g);
    for (auto& l : lines_) {
      if (l.ended || l.truncated) continue;
      const Index i = g.find(l.id);
      if (i < 0) {
        l.ended = !l.points.empty();  // an explicit id not inserted yet keeps waiting
        continue;
      }
      if (l.points.empty()) l.diameter = 2.0 * g.radius(i), l.mass = g.mass(i);
      l.points.push_back(TrajectoryPoint{time, g.position(i), g.velocity(i), g.temperature(i)});
      l.truncated = static_cast<long long>(l.points.size()) >= s_.max_points;
    }
  }
  template <GrainObservable D>
  void observe(const D& dem) {
    observe(dem.grains(), dem.time());
  }

  /// Total recorded points over all lines.
  [[nodiscard]] std::size_t points() const noexcept {
    std::size_t n = 0;
    for (const auto& l : lines_) n += l.points.size();
    return n;
  }

  /// VTK polylines of the lines with at least one point: in the meridian plane (r, height, 0) to
  /// `meridian_path`, and, when `path_3d` is not empty, in the plume frame (x, y, z) there. Per
  /// line (CELL_DATA): id, diameter_m; per point (POINT_DATA): time_s, speed_m_s, temperature_K.
  void write_vtk(const std::string& meridian_path, const std::string& path_3d = "") const {
    std::vector<std::vector<Vec3>> meridian, full;
    std::vector<double> id, diameter, time, speed, temperature;
    for (const auto& l : lines_) {
      if (l.points.empty()) continue;
      id.push_back(static_cast<double>(l.id));
      diameter.push_back(l.diameter);
      auto& m = meridian.emplace_back();
      auto& f = full.emplace_back();
      for (const auto& p : l.points) {
        m.emplace_back(std::hypot(p.position.y(), p.position.z()), p.position.x() - s_.ground, 0.0);
        f.push_back(p.position);
        time.push_back(p.time);
        speed.push_back(p.velocity.norm());
        temperature.push_back(p.temperature);
      }
    }
    const auto per_line = io::VtkFields{}.scalar("id", id).scalar("diameter_m", diameter);
    const auto per_point =
        io::VtkFields{}.scalar("time_s", time).scalar("speed_m_s", speed).scalar("temperature_K", temperature);
    io::write_vtk_polylines(meridian_path, meridian, per_line, per_point,
                            "regolith grain trajectories, meridian plane (r, height)");
    if (!path_3d.empty())
      io::write_vtk_polylines(path_3d, full, per_line, per_point, "regolith grain trajectories, plume frame (x up)");
  }
  /// One row per recorded point: id, diameter, time, x, y, z, r, height, v_r, v_x, speed, temperature.
  void write_csv(const std::string& path) const {
    io::CsvWriter csv(path, {"id", "diameter_m", "time_s", "x_m", "y_m", "z_m", "r_m", "height_m", "radial_speed_m_s",
                             "vertical_speed_m_s", "speed_m_s", "temperature_K"});
    for (const auto& l : lines_)
      for (const auto& p : l.points) {
        const double r = std::hypot(p.position.y(), p.position.z());
        const double vr = r > 0.0 ? (p.position.y() * p.velocity.y() + p.position.z() * p.velocity.z()) / r : 0.0;
        csv.row({static_cast<double>(l.id), l.diameter, p.time, p.position.x(), p.position.y(), p.position.z(), r,
                 p.position.x() - s_.ground, vr, p.velocity.x(), p.velocity.norm(), p.temperature});
      }
  }

 private:
  // The ids >= next_id_ are new since the last recorded observation (ids only grow); of those
  // on the stride, the smallest are chosen, so the choice follows id order, not store order.
  void choose(const grain::Grains& g) {
    std::vector<std::uint64_t> fresh;
    std::uint64_t top = next_id_;
    const auto k = static_cast<std::uint64_t>(s_.id_stride);
    for (Index i = 0; i < g.size(); ++i) {
      const std::uint64_t id = g.id(i);
      if (id < next_id_) continue;
      top = std::max(top, id + 1);
      if (id % k == 0) fresh.push_back(id);
    }
    next_id_ = top;
    std::sort(fresh.begin(), fresh.end());
    for (const auto id : fresh) {
      if (static_cast<long long>(lines_.size()) >= s_.max_lines) break;
      line_of_.emplace(id, lines_.size());
      lines_.push_back(Trajectory{id, 0.0, 0.0, false, false, {}});
    }
  }

  TrajectorySettings s_;
  std::vector<Trajectory> lines_;
  std::map<std::uint64_t, std::size_t> line_of_;
  std::uint64_t next_id_ = 0;
  long long observations_ = 0;
  double last_time_ = std::numeric_limits<double>::quiet_NaN();
};

// ---------------------------------------------------------------------------------------
// HeightProfile
// ---------------------------------------------------------------------------------------

struct HeightSettings {
  double ground = 0.0;  ///< the ground plane x = ground [m]
  /// A grain counts as lofted once its height exceeds this [m] (>= 0): the quantiles are of the
  /// lofted grains' maxima, so that grains resting in the bed do not swamp them.
  double lofted_height = 0.0;
  /// Edges in r [m] (strictly increasing, >= 2 edges, or empty: no envelope) of the envelope,
  /// the largest height seen in each annulus.
  std::vector<double> radial_edges{};
  void validate() const {
    require_finite("HeightSettings::ground [m]", ground);
    require_non_negative("HeightSettings::lofted_height [m]", lofted_height);
    require(radial_edges.empty() || radial_edges.size() >= 2,
            "HeightSettings::radial_edges needs >= 2 edges (one annulus) or none");
    if (!radial_edges.empty()) require_non_negative("HeightSettings::radial_edges[0] [m]", radial_edges[0]);
    for (std::size_t i = 1; i < radial_edges.size(); ++i)
      require_ordered("HeightSettings::radial_edges[" + std::to_string(i - 1) + "] [m]", radial_edges[i - 1],
                      "HeightSettings::radial_edges[" + std::to_string(i) + "] [m]", radial_edges[i]);
  }
};

/// The maximum height above the ground reached by grains over the observations: the overall
/// maximum (and which grain, when), per-grain maxima and their quantiles, and the envelope
/// against r. Heights are of the grain centres, x - ground. A serial pass per observation
/// (a compare and a store per grain).
class HeightProfile {
 public:
  explicit HeightProfile(HeightSettings settings = {}) : s_(std::move(settings)) {
    s_.validate();
    if (!s_.radial_edges.empty()) envelope_.assign(s_.radial_edges.size() - 1, nan());
  }

  [[nodiscard]] const HeightSettings& settings() const noexcept { return s_; }
  [[nodiscard]] long long observations() const noexcept { return observations_; }

  void observe(const grain::Grains& g, double time) {
    detail::check_next_time("HeightProfile", observations_, last_time_, time);
    const Index n = g.size();
    const double* x = g.x_data();
    std::uint64_t max_id = 0;
    for (Index i = 0; i < n; ++i) max_id = std::max(max_id, g.id(i));
    if (n > 0 && by_id_.size() <= max_id) by_id_.resize(max_id + 1, nan());
    const auto& e = s_.radial_edges;
    const std::size_t nb = envelope_.size();
    const double inv_step = nb > 0 ? static_cast<double>(nb) / (e.back() - e.front()) : 0.0;
    for (Index i = 0; i < n; ++i) {
      const double h = x[3 * i] - s_.ground;
      double& m = by_id_[static_cast<std::size_t>(g.id(i))];
      if (!(m >= h)) m = h;  // NaN (first sight) or a new maximum
      if (!(max_ >= h)) max_ = h, max_id_ = g.id(i), max_time_ = time;
      if (!envelope_.empty()) {
        // sqrt, not hypot (several times slower): |y|, |z| << 1e150 in any plume domain
        const double r = std::sqrt(x[3 * i + 1] * x[3 * i + 1] + x[3 * i + 2] * x[3 * i + 2]);
        if (r >= e.front() && r < e.back()) {
          // the annulus as if the edges were uniform, checked against the edges themselves
          // (a binary search only when they are not: its branches cost more than the rest)
          auto b = std::min(nb - 1, static_cast<std::size_t>((r - e.front()) * inv_step));
          if (r < e[b] || r >= e[b + 1])
            b = static_cast<std::size_t>(std::upper_bound(e.begin(), e.end(), r) - e.begin()) - 1;
          if (!(envelope_[b] >= h)) envelope_[b] = h;
        }
      }
    }
    last_time_ = time;
    ++observations_;
  }
  template <GrainObservable D>
  void observe(const D& dem) {
    observe(dem.grains(), dem.time());
  }

  /// The largest height of any grain at any observation [m] (NaN before a grain was seen).
  [[nodiscard]] double max_height() const noexcept { return max_; }
  /// Which grain reached it, and when [s].
  [[nodiscard]] std::uint64_t max_height_id() const noexcept { return max_id_; }
  [[nodiscard]] double max_height_time() const noexcept { return max_time_; }
  /// The largest height grain `id` reached while observed [m] (NaN if never seen).
  [[nodiscard]] double max_height_of(std::uint64_t id) const noexcept {
    return id < by_id_.size() ? by_id_[static_cast<std::size_t>(id)] : nan();
  }
  /// Grains ever seen, and those lofted (max height > lofted_height).
  [[nodiscard]] std::uint64_t grains_seen() const noexcept { return count(-std::numeric_limits<double>::infinity()); }
  [[nodiscard]] std::uint64_t grains_lofted() const noexcept { return count(s_.lofted_height); }
  /// The p-quantile (p in [0, 1]) of the per-grain maximum heights of the lofted grains, each
  /// grain counted once (weighted_quantile_sorted with equal weights; W is one constant); NaN
  /// when none is lofted. quantile(0.99) is the reference-style "maximum height" robust to a
  /// single outlier.
  [[nodiscard]] double quantile(double p) const {
    require_probability("HeightProfile quantile p", p);
    std::vector<std::pair<double, double>> v;
    for (const double m : by_id_)
      if (m > s_.lofted_height) v.emplace_back(m, 1.0);
    std::sort(v.begin(), v.end());
    return weighted_quantile_sorted(v, p);
  }
  /// The largest height seen in annulus b of radial_edges [m] (NaN where no grain was).
  [[nodiscard]] const std::vector<double>& envelope() const noexcept { return envelope_; }

  /// The envelope: r_lo_m, r_hi_m, max_height_m (annuli with no grain are left out).
  void write_envelope_csv(const std::string& path) const {
    io::CsvWriter csv(path, {"r_lo_m", "r_hi_m", "max_height_m"});
    for (std::size_t b = 0; b < envelope_.size(); ++b)
      if (envelope_[b] == envelope_[b]) csv.row({s_.radial_edges[b], s_.radial_edges[b + 1], envelope_[b]});
  }

 private:
  static double nan() noexcept { return std::numeric_limits<double>::quiet_NaN(); }
  [[nodiscard]] std::uint64_t count(double above) const noexcept {
    std::uint64_t c = 0;
    for (const double m : by_id_) c += m > above ? 1 : 0;
    return c;
  }

  HeightSettings s_;
  std::vector<double> by_id_;  // per-grain maximum, NaN: never seen
  std::vector<double> envelope_;
  double max_ = nan(), max_time_ = nan();
  std::uint64_t max_id_ = 0;
  long long observations_ = 0;
  double last_time_ = nan();
};

// ---------------------------------------------------------------------------------------
// OutflowLedger
// ---------------------------------------------------------------------------------------

/// Sums over grains that left (one outlet or all): real mass W m, momentum W m v, kinetic energy.
struct OutflowTotals {
  std::uint64_t simulated = 0;
  double real = 0.0;             ///< real grains, sum of W
  double mass = 0.0;             ///< [kg], sum of W m
  Vec3 momentum = Vec3::Zero();  ///< sum of W m v [kg m/s], plume frame
  double radial_momentum = 0.0;  ///< sum of W m v_r [kg m/s] (v_r at the departure point; 0 on the axis)
  double kinetic_energy = 0.0;   ///< sum of W m |v|^2 / 2 [J]
};

/// The same divided by a window's length T [s].
struct OutflowRates {
  double window_start = 0.0, window_end = 0.0;  ///< [s]
  std::uint64_t simulated = 0;                  ///< departures in the window
  double real_rate = 0.0;                       ///< real grains per s
  double mass_flux = 0.0;                       ///< [kg/s]
  Vec3 momentum_flux = Vec3::Zero();            ///< [N]
  double radial_momentum_flux = 0.0;            ///< [N]
  double power = 0.0;                           ///< kinetic energy flux [W]
};

/// Mass and momentum of the grains leaving the DEM domain through its outlets, from the Dem's
/// departures (grain::Departure, its `wall` index names the outlet), each a parcel of W real
/// grains. Keeps one compact record per departure, so any window can be asked for later.
class OutflowLedger {
 public:
  explicit OutflowLedger(double weight = 1.0) : weight_(weight) { require_positive("OutflowLedger weight W", weight); }

  [[nodiscard]] double weight() const noexcept { return weight_; }

  /// Adds departures (e.g. dem.departures() after a run, or take_departures()); all are checked
  /// first, and none is added when one is bad.
  void add(std::span<const grain::Departure> departures) {
    for (const auto& d : departures) {
      require(d.wall >= 0, "Departure::wall must be >= 0, found " + std::to_string(d.wall));
      require_finite("Departure::time [s]", d.time);
      require_finite_components("Departure::position [m]", d.position);
      require_finite_components("Departure::velocity [m/s]", d.velocity);
      require_positive("Departure::mass [kg]", d.mass);
    }
    for (const auto& d : departures) {
      const double rho = std::hypot(d.position.y(), d.position.z());
      const double vr = rho > 0.0 ? (d.position.y() * d.velocity.y() + d.position.z() * d.velocity.z()) / rho : 0.0;
      records_.push_back(Record{d.wall, d.time, weight_ * d.mass, d.velocity, vr});
      const auto at = std::lower_bound(outlets_.begin(), outlets_.end(), d.wall);
      if (at == outlets_.end() || *at != d.wall) outlets_.insert(at, d.wall);
    }
  }
  void add(const grain::Departure& d) { add(std::span<const grain::Departure>(&d, 1)); }

  /// The outlets seen so far (wall indices, increasing).
  [[nodiscard]] const std::vector<int>& outlets() const noexcept { return outlets_; }
  [[nodiscard]] std::size_t departures() const noexcept { return records_.size(); }

  /// Totals through outlet `wall`, or through all outlets with wall = -1.
  [[nodiscard]] OutflowTotals totals(int wall = -1) const {
    return sum(wall, -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  }
  /// Rates over departures with time in [start, end) [s] through `wall` (-1: all outlets).
  [[nodiscard]] OutflowRates rates(int wall, double start, double end) const {
    detail::check_window(start, end);
    const auto t = sum(wall, start, end);
    const double T = end - start;
    OutflowRates r;
    r.window_start = start;
    r.window_end = end;
    r.simulated = t.simulated;
    r.real_rate = t.real / T;
    r.mass_flux = t.mass / T;
    r.momentum_flux = t.momentum / T;
    r.radial_momentum_flux = t.radial_momentum / T;
    r.power = t.kinetic_energy / T;
    return r;
  }

  /// One row per outlet seen and one for all (wall = -1): totals and the rates over [start, end).
  void write_csv(const std::string& path, double start, double end) const {
    detail::check_window(start, end);
    io::CsvWriter csv(path, {"wall", "departures", "real_grains", "mass_kg", "momentum_x_kg_m_s", "momentum_y_kg_m_s",
                             "momentum_z_kg_m_s", "radial_momentum_kg_m_s", "kinetic_energy_J", "window_start_s",
                             "window_end_s", "window_departures", "mass_flux_kg_s", "momentum_flux_x_N",
                             "momentum_flux_y_N", "momentum_flux_z_N", "radial_momentum_flux_N", "power_W"});
    std::vector<int> walls = outlets_;
    walls.push_back(-1);
    for (const int w : walls) {
      const auto t = totals(w);
      const auto r = rates(w, start, end);
      csv.row({double(w), double(t.simulated), t.real, t.mass, t.momentum.x(), t.momentum.y(), t.momentum.z(),
               t.radial_momentum, t.kinetic_energy, start, end, double(r.simulated), r.mass_flux, r.momentum_flux.x(),
               r.momentum_flux.y(), r.momentum_flux.z(), r.radial_momentum_flux, r.power});
    }
  }

 private:
  struct Record {
    int wall;
    double time, kg;  // kg: W m
    Vec3 velocity;
    double radial_speed;
  };
  [[nodiscard]] OutflowTotals sum(int wall, double start, double end) const {
    require(wall >= -1,
            "OutflowLedger outlet index must be a wall index >= 0 or -1 (all), found " + std::to_string(wall));
    OutflowTotals t;
    for (const auto& r : records_) {
      if ((wall >= 0 && r.wall != wall) || !(r.time >= start && r.time < end)) continue;
      ++t.simulated;
      t.real += weight_;
      t.mass += r.kg;
      t.momentum += r.kg * r.velocity;
      t.radial_momentum += r.kg * r.radial_speed;
      t.kinetic_energy += 0.5 * r.kg * r.velocity.squaredNorm();
    }
    return t;
  }

  double weight_;
  std::vector<Record> records_;
  std::vector<int> outlets_;
};

}  // namespace regolith::scene
