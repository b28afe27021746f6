// RadialCrossings (Bajpai et al. 2024, section III C-E): grains crossing the cylinders
// r = R about the plume axis (the vertical extraction lines 15 m and 35 m from the nozzle
// centreline of sections III C and E, an axisymmetric line being a cylinder): speed, radial and
// vertical speed, the angle of movement atan(V_v / V_H) of Fig. 14(b) as atan2(v_x, v_r)
// (conclusion (1): 2-15 degrees at 15 m), temperature and size of each crossing, and the mass
// flux W m / T and momentum flux W m v / T through each cylinder. Crossing statistics are
// FLUX-weighted (a grain counts once per crossing), while the reference's line profiles are
// field averages over the grains present (density-weighted). Written as CSV (records,
// histograms, summaries) and plotted with gnuplot.
// Frames as in scene/grain_statistics.hpp: x is the height above the ground plane x = ground,
// r = hypot(y, z); a simulated grain is a parcel of W real grains; grains are followed by their
// persistent id, so sorting and removal between observations do no harm.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/statistics.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/io/csv.hpp"
#include "regolith/io/plot.hpp"
#include "regolith/scene/observers/observable.hpp"

namespace regolith::scene {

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
  /// PNG of write_histograms_csv's file: speed and angle distributions, one curve per cylinder,
  /// each axis spanning the bins that hold grains (one empty bin either side).
  /// Returns false (the script left next to the PNG) when gnuplot is absent or fails.
  bool plot_histograms(const std::string& histograms_csv, const std::string& png) const {
    const io::CsvTable t = io::read_csv(histograms_csv);
    const std::size_t quantity = t.column("quantity"), lo = t.column("bin_lo"), hi = t.column("bin_hi"),
                      fraction = t.column("real_fraction");
    std::string s =
        "set terminal pngcairo size 1200,500 noenhanced\nset datafile separator ','\nset output '" + png +
        "'\nset multiplot layout 1,2\nset ylabel 'fraction of real grains crossing outward'\nset key top right\n";
    for (int qi = 0; qi < 2; ++qi) {
      double first = std::numeric_limits<double>::infinity(), last = -first, width = 0.0;
      for (const auto& r : t.rows)
        if (r[quantity] == qi) {
          width = r[hi] - r[lo];
          if (r[fraction] > 0.0) first = std::min(first, r[lo]), last = std::max(last, r[hi]);
        }
      if (first < last)
        s +=
            "set xrange [" + detail::gnuplot_number(first - width) + ":" + detail::gnuplot_number(last + width) + "]\n";
      else
        s += "set xrange [*:*]\n";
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
  // second thread on a loaded machine).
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

}  // namespace regolith::scene
