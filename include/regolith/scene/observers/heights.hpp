// HeightProfile (Bajpai et al. 2024, section III C, Fig. 16: 2 m without grain-grain
// contacts against > 4 m with them): the maximum height grains reach, overall, as a quantile of
// per-grain maxima, and as an envelope against r, written as CSV.
// Frames as in scene/grain_statistics.hpp: x is the height above the ground plane x = ground,
// r = hypot(y, z); a simulated grain is a parcel of W real grains; grains are followed by their
// persistent id, so sorting and removal between observations do no harm.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/statistics.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/io/csv.hpp"
#include "regolith/scene/observers/observable.hpp"

namespace regolith::scene {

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

}  // namespace regolith::scene
