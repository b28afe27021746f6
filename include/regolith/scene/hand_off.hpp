// Ballistic hand-off of grains leaving the near-field (DSMC-DEM) domain of a landing plume:
// where they land (a deposition map), which escape, and the spray they throw at a surface asset.
// Beyond Bajpai et al. 2024, which stops at its domain's edge; the flight uses the ejecta layer's closed forms of
// DeStefano 2022 section 4.3 over a spherical, non-rotating Moon:
//   * ejecta/launch.hpp launch_from: a grain in flight -> its equivalent surface launch (speed v_p,
//     zenith gamma_p, ground point, azimuth, launch time) by energy and angular momentum (4.75);
//   * ejecta/ballistics.hpp surface_range (4.40, D = 2 r_m atan2(2 nu s c, 1 - 2 nu s^2)) and
//     surface_flight_time (Kepler's equation): the landing point lies at the range D from the
//     ground point along the launch's great circle and lands at speed v_p and zenith gamma_p
//     (the orbit's mirror symmetry);
//   * ejecta/asset.hpp hit_asset (sect. 4.4 hit logic with docs/physics-notes.md D corrections) for the
//     asset, with the asset's bearing sampled over the window where its footprint can meet the
//     grain's ground track (see BallisticHandOff below).
// Frames. The plume frame is gas/axisymmetric.hpp's and examples/plume_impingement's: x is the
// plume axis measured as HEIGHT above the ground (the ground plane is x = PlumeFrame::ground, the
// nozzle exit sits on the axis above it, e.g. x = 4 m, and the gas flows toward -x), (y, z) span
// the ground plane, r = hypot(y, z). The flat ground is laid onto the sphere r = r_m preserving the
// ground distance r from the axis, the height x - ground and the velocity's components relative to
// the local vertical (to_surface, the one documented map). The ejecta layer's site frame at the
// lander axis has z up, x along the plume's +y and y along the plume's +z (a cyclic permutation of
// (x, y, z)_plume: right-handed); the plume's +y points along the compass bearing
// HandOffSettings::y_bearing (default east, pi/2) and +z 90 degrees to its left, so an azimuth phi
// from +y toward +z has the bearing y_bearing - phi. Bearings are clockwise from north in [0, 2 pi);
// great-circle distances from the lander axis on the sphere r = r_m.
// Bookkeeping (exact): departed = deposited + on the asset + escaped + not landed, in simulated
// grains, in real grains (W each) and in kg (to round-off: a grain's mass is split m f to the asset
// and m (1 - f) to the ground, f the fraction of bearings that hit).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/ejecta/asset.hpp"
#include "regolith/ejecta/ballistics.hpp"
#include "regolith/ejecta/launch.hpp"
#include "regolith/io/csv.hpp"
#include "regolith/io/plot.hpp"

namespace regolith::scene {

/// A grain leaving the near-field domain, as plain data (a grain::Departure maps onto it:
/// diameter = 2 radius; the mass is one REAL grain's; the weight W is how many real grains the
/// simulated one stands for).
struct DepartingGrain {
  std::uint64_t id = 0;
  Vec3 position = Vec3::Zero();  ///< [m], plume frame (x = height above the ground)
  Vec3 velocity = Vec3::Zero();  ///< [m/s], plume frame
  double time = 0.0;             ///< [s] of position and velocity
  double diameter = 0.0;         ///< [m], > 0
  double mass = 0.0;             ///< of one real grain [kg], > 0
  double weight = 1.0;           ///< W, real grains per simulated grain, > 0
};

/// Where the ground plane lies in the plume frame (x = ground).
struct PlumeFrame {
  double ground = 0.0;  ///< [m]
};

namespace detail {
// require_count out of line: inlined into the settings' validate(), GCC 12 reports a false
// -Wrestrict in its message's string concatenation.
[[gnu::noinline]] inline void check_count(std::string_view name, long long value, long long lo, long long hi) {
  require_count(name, value, lo, hi);
}
}  // namespace detail

/// A departing grain seen from the sphere: the plume frame's flat ground is laid onto the sphere
/// r = r_m preserving ground distance from the axis and height above the ground, and velocity
/// components relative to the local vertical (the DEM domain's tens of metres bend by (r/r_m)^2 ~
/// 1e-9, nothing; but a grain on the flat ground must be ON the sphere, not r^2 / 2 r_m above it as
/// the tangent plane would put it).
struct SurfacePoint {
  double distance;  ///< ground distance of the footprint from the axis, hypot(y, z) [m]
  double azimuth;   ///< of the footprint, from the plume's +y toward +z (counter-clockwise seen from above) [rad]
  double height;    ///< above the ground, x - ground [m]
  Vec3 velocity;    ///< at the footprint: (radial away from the axis, azimuthal toward +azimuth, up) [m/s]
};

/// The one map from the plume frame (header comment) to the surface: footprint at ground distance
/// hypot(y, z) along azimuth atan2(z, y) (0 on the axis, gas::azimuth_of's convention), height
/// x - ground, velocity as (v_r, v_phi, v_x), the meridian components of gas/axisymmetric.hpp with the
/// axial one last. The compass bearing of an azimuth is y_bearing - azimuth.
[[nodiscard]] inline SurfacePoint to_surface(const Vec3& position, const Vec3& velocity,
                                             const PlumeFrame& frame = {}) noexcept {
  const double rho = std::hypot(position.y(), position.z());
  const double c = rho > 0.0 ? position.y() / rho : 1.0, s = rho > 0.0 ? position.z() / rho : 0.0;
  return {rho, std::atan2(s, c), position.x() - frame.ground,
          Vec3(c * velocity.y() + s * velocity.z(), -s * velocity.y() + c * velocity.z(), velocity.x())};
}

/// Throws invalid_argument naming the field unless the grain is a finite, physical one.
inline void validate(const DepartingGrain& g) {
  for (int i = 0; i < 3; ++i) {
    require_finite("departing grain position", g.position[i]);
    require_finite("departing grain velocity", g.velocity[i]);
  }
  require_finite("departing grain time", g.time);
  require_positive("departing grain diameter [m]", g.diameter);
  require_finite("departing grain diameter [m]", g.diameter);
  require_positive("departing grain mass [kg]", g.mass);
  require_finite("departing grain mass [kg]", g.mass);
  require_positive("departing grain weight W", g.weight);
  require_finite("departing grain weight W", g.weight);
}

/// What becomes of a grain.
enum class Fate : int {
  landed = 0,              ///< lands on the ground (possibly after a share hits the asset)
  escaped = 1,             ///< at or above the local escape speed, moving up or sideways
  below_surface = 2,       ///< handed over below the ground plane (not a departing grain)
  at_rest = 3,             ///< on the ground and at rest: no flight
  orbiting = 4,            ///< periapsis above the surface: never lands
  unbound_descending = 5,  ///< falling faster than escape speed: not a grain from this ground
};
inline constexpr int fate_count = 6;
[[nodiscard]] inline const char* fate_name(Fate f) noexcept {
  constexpr const char* names[] = {"landed", "escaped", "below_surface", "at_rest", "orbiting", "unbound_descending"};
  return names[static_cast<int>(f)];
}

/// The landing on the ground.
struct Landing {
  double distance;  ///< ground distance from the lander axis [m]
  double bearing;   ///< of the landing point seen from the axis, clockwise from north [rad]
  double time;      ///< [s]
  double speed;     ///< impact speed [m/s] (= v_p)
  double zenith;    ///< zenith of the reversed impact velocity [rad] (= gamma_p): 0 straight down
};

/// One sampled strike on the asset.
struct SprayHit {
  ejecta::Face face;
  double speed;         ///< [m/s]
  double impact_angle;  ///< of the incoming velocity below the local horizontal [rad]:
                        ///< > 0 falling onto the asset, < 0 rising into it
  double fraction;      ///< share of the grain's bearings this sample stands for
};

/// A grain's fate; landing is set for Fate::landed, and only then can a share hit the asset.
struct Outcome {
  Fate fate = Fate::landed;
  std::optional<Landing> landing;
  double asset_fraction = 0.0;  ///< share of the grain (its mass and its W) that hits the asset
  std::vector<SprayHit> hits;   ///< the sampled strikes; their fractions sum to asset_fraction
};

// ---------------------------------------------------------------------------------------
// Bookkeeping
// ---------------------------------------------------------------------------------------

/// Simulated grains, real grains (sum of W, or of W f for a share) and kg.
struct Tally {
  std::uint64_t simulated = 0;
  double real = 0.0;  ///< real grains
  double mass = 0.0;  ///< [kg]
};

/// departed = deposited + asset + escaped + sum(not_landed); landed = deposited + asset (real grains,
/// kg); departed.simulated = landed.simulated + escaped.simulated + sum(not_landed.simulated).
struct Ledger {
  Tally departed, landed, deposited, asset, escaped;
  std::array<Tally, fate_count> by_fate{};  ///< every fate, landed included
  [[nodiscard]] Tally not_landed() const noexcept {
    Tally t;
    for (int f = 2; f < fate_count; ++f) {
      t.simulated += by_fate[f].simulated;
      t.real += by_fate[f].real;
      t.mass += by_fate[f].mass;
    }
    return t;
  }
};

// ---------------------------------------------------------------------------------------
// Deposition map
// ---------------------------------------------------------------------------------------

/// Bins of the deposition map: log-spaced annuli in ground distance from the axis, diameter bins
/// by their edges, and bearing sectors (1 = azimuthal average, the axisymmetric plume's case).
struct DepositionBins {
  double distance_min = 1.0;                       ///< [m], inner edge of the first annulus
  double distance_max = 1.0e4;                     ///< [m], outer edge of the last
  int distance_bins = 40;                          ///< log-spaced
  std::vector<double> diameter_edges{1e-6, 1e-2};  ///< [m], strictly increasing, >= 2 edges
  int sectors = 1;                                 ///< equal bearing sectors from north, clockwise
  void validate() const {
    require_positive("deposition distance_min [m]", distance_min);
    require_ordered("deposition distance_min [m]", distance_min, "deposition distance_max [m]", distance_max);
    detail::check_count("deposition distance_bins", distance_bins, 1, 1 << 16);
    detail::check_count("deposition sectors", sectors, 1, 1 << 12);
    require(diameter_edges.size() >= 2, "deposition diameter_edges needs at least 2 edges (one bin)");
    detail::check_count("deposition diameter bins", static_cast<long long>(diameter_edges.size()) - 1, 1, 1 << 12);
    require_non_negative("deposition diameter_edges[0] [m]", diameter_edges[0]);
    for (std::size_t i = 1; i < diameter_edges.size(); ++i)
      require_ordered("deposition diameter_edges[" + std::to_string(i - 1) + "]", diameter_edges[i - 1],
                      "deposition diameter_edges[" + std::to_string(i) + "]", diameter_edges[i]);
  }
};

/// Mass [kg] and real grains landed per (sector, diameter bin, annulus), with the mass outside
/// the binned ranges kept, so total_mass() is every landed kg.
class DepositionMap {
 public:
  explicit DepositionMap(DepositionBins bins, const ejecta::Body& body = ejecta::moon)
      : bins_(std::move(bins)), body_(body) {
    bins_.validate();
    body_.validate();
    require(bins_.distance_max < std::numbers::pi * body_.radius,
            "deposition distance_max must be below half the body's circumference (pi r_m)");
    const std::size_t n = static_cast<std::size_t>(bins_.sectors) * size_bins() * bins_.distance_bins;
    mass_.assign(n, 0.0);
    grains_.assign(n, 0.0);
    log_min_ = std::log(bins_.distance_min);
    log_step_ = (std::log(bins_.distance_max) - log_min_) / bins_.distance_bins;
  }

  [[nodiscard]] const DepositionBins& bins() const noexcept { return bins_; }
  [[nodiscard]] int size_bins() const noexcept { return static_cast<int>(bins_.diameter_edges.size()) - 1; }
  /// Edge i in [0, distance_bins] [m] (log-spaced; the ends are the given ones exactly).
  [[nodiscard]] double distance_edge(int i) const {
    detail::check_count("distance edge index", i, 0, bins_.distance_bins);
    return edge(i);
  }
  /// Ground area [m^2] of annulus `ring` in one sector, on the sphere:
  /// 2 pi r_m^2 (cos(r0/r_m) - cos(r1/r_m)) / sectors = 4 pi r_m^2 sin((r1-r0)/2r_m) sin((r1+r0)/2r_m) / sectors.
  [[nodiscard]] double area(int ring) const {
    const double r0 = distance_edge(ring), r1 = distance_edge(ring + 1), rm = body_.radius;
    return 4.0 * std::numbers::pi * rm * rm * std::sin(0.5 * (r1 - r0) / rm) * std::sin(0.5 * (r1 + r0) / rm) /
           bins_.sectors;
  }
  [[nodiscard]] double mass(int sector, int size, int ring) const { return mass_[index(sector, size, ring)]; }
  [[nodiscard]] double grains(int sector, int size, int ring) const { return grains_[index(sector, size, ring)]; }
  /// [kg/m^2]
  [[nodiscard]] double areal_mass(int sector, int size, int ring) const {
    return mass(sector, size, ring) / area(ring);
  }
  [[nodiscard]] double outside_mass() const noexcept { return outside_mass_; }  ///< outside the bins [kg]
  [[nodiscard]] double outside_grains() const noexcept { return outside_grains_; }
  /// Every kg added: in bins (summed in bin order) plus outside.
  [[nodiscard]] double total_mass() const noexcept {
    double s = outside_mass_;
    for (const double m : mass_) s += m;
    return s;
  }

  /// Adds a landing of real grains `real` of total mass `kg` at ground distance [m] and bearing [rad].
  void add(double distance, double bearing, double diameter, double kg, double real) {
    const auto& e = bins_.diameter_edges;
    const int size = static_cast<int>(std::upper_bound(e.begin(), e.end(), diameter) - e.begin()) - 1;
    if (!(distance >= bins_.distance_min) || !(distance < bins_.distance_max) || size < 0 || size >= size_bins()) {
      outside_mass_ += kg;
      outside_grains_ += real;
      return;
    }
    int ring = static_cast<int>((std::log(distance) - log_min_) / log_step_);
    ring = std::clamp(ring, 0, bins_.distance_bins - 1);
    // The log can put a point a hair across an edge: compare with the edges themselves.
    while (ring > 0 && distance < edge(ring)) --ring;
    while (ring + 1 < bins_.distance_bins && distance >= edge(ring + 1)) ++ring;
    const double b = ejecta::detail::wrap_2pi(bearing);
    const int sector = std::min(bins_.sectors - 1, static_cast<int>(b / (2.0 * std::numbers::pi) * bins_.sectors));
    const std::size_t k = slot(sector, size, ring);  // in range by construction
    mass_[k] += kg;
    grains_[k] += real;
  }

  /// One row per (sector, diameter bin, annulus): the edges, the area and kg, grains, kg/m^2,
  /// grains/m^2.
  void write_csv(const std::string& path) const {
    io::CsvWriter csv(path,
                      {"sector", "bearing_lo_rad", "bearing_hi_rad", "diameter_lo_m", "diameter_hi_m", "distance_lo_m",
                       "distance_hi_m", "area_m2", "mass_kg", "grains", "kg_per_m2", "grains_per_m2"});
    const double w = 2.0 * std::numbers::pi / bins_.sectors;
    for (int s = 0; s < bins_.sectors; ++s)
      for (int d = 0; d < size_bins(); ++d)
        for (int r = 0; r < bins_.distance_bins; ++r)
          csv.row({double(s), s * w, (s + 1) * w, bins_.diameter_edges[d], bins_.diameter_edges[d + 1],
                   distance_edge(r), distance_edge(r + 1), area(r), mass(s, d, r), grains(s, d, r),
                   mass(s, d, r) / area(r), grains(s, d, r) / area(r)});
  }
  /// The azimuthal average: kg/m^2 against the annulus' geometric-mean distance, one column per
  /// diameter bin ("kg_per_m2_d<i>") and the total.
  void write_profile_csv(const std::string& path) const {
    std::vector<std::string> header{"distance_lo_m", "distance_hi_m", "distance_mid_m", "annulus_area_m2"};
    for (int d = 0; d < size_bins(); ++d) header.push_back("kg_per_m2_d" + std::to_string(d));
    header.push_back("kg_per_m2_total");
    io::CsvWriter csv(path, header);
    for (int r = 0; r < bins_.distance_bins; ++r) {
      const double full = area(r) * bins_.sectors;
      std::vector<double> row{distance_edge(r), distance_edge(r + 1),
                              std::sqrt(distance_edge(r) * distance_edge(r + 1)), full};
      double total = 0.0;
      for (int d = 0; d < size_bins(); ++d) {
        double m = 0.0;
        for (int s = 0; s < bins_.sectors; ++s) m += mass(s, d, r);
        row.push_back(m / full);
        total += m;
      }
      row.push_back(total / full);
      csv.row(row);
    }
  }
  /// PNG of the profile CSV (log-log, one curve per diameter bin); false when gnuplot is absent.
  bool plot_profile(const std::string& profile_csv, const std::string& png) const {
    std::string s =
        "set terminal pngcairo size 900,600 noenhanced\nset datafile separator ','\nset logscale xy\n"
        "set xlabel 'ground distance from the lander axis [m]'\nset ylabel 'deposited mass per area [kg/m^2]'\n"
        "set title 'deposition of the spray (azimuthal average)'\nset key outside right\nset output '" +
        png + "'\nplot ";
    for (int d = 0; d <= size_bins(); ++d) {
      const std::string label = d < size_bins() ? "d " + regolith::detail::format_value(bins_.diameter_edges[d]) + "-" +
                                                      regolith::detail::format_value(bins_.diameter_edges[d + 1]) + " m"
                                                : std::string("all sizes");
      s += (d ? ", '" : "'") + profile_csv + "' every ::1 using 3:($" + std::to_string(5 + d) + ">0?$" +
           std::to_string(5 + d) + ":1/0) with linespoints title '" + label + "'";
    }
    s += "\n";
    return io::run_gnuplot(png + ".gp", s);
  }

 private:
  [[nodiscard]] std::size_t index(int sector, int size, int ring) const {
    detail::check_count("deposition sector", sector, 0, bins_.sectors - 1);
    detail::check_count("deposition diameter bin", size, 0, size_bins() - 1);
    detail::check_count("deposition annulus", ring, 0, bins_.distance_bins - 1);
    return slot(sector, size, ring);
  }
  [[nodiscard]] std::size_t slot(int sector, int size, int ring) const noexcept {
    return (static_cast<std::size_t>(sector) * size_bins() + size) * bins_.distance_bins + ring;
  }
  [[nodiscard]] double edge(int i) const noexcept {
    if (i == 0) return bins_.distance_min;
    if (i == bins_.distance_bins) return bins_.distance_max;
    return std::exp(log_min_ + i * log_step_);
  }
  DepositionBins bins_;
  ejecta::Body body_;
  std::vector<double> mass_, grains_;
  double outside_mass_ = 0.0, outside_grains_ = 0.0;
  double log_min_ = 0.0, log_step_ = 1.0;
};

// ---------------------------------------------------------------------------------------
// The asset
// ---------------------------------------------------------------------------------------

/// How a grain's bearing is treated at the asset.
enum class AssetBearings {
  /// The source is axisymmetric, so a grain stands for all its rotations about the axis (uniform
  /// bearing): it hits with the fraction f of bearings whose rotated track strikes the asset, and
  /// f of its mass goes to the asset, 1 - f to the ground (at the grain's own bearing).
  axisymmetric,
  /// The grain flies at its own bearing only: it hits (f = 1) or not (f = 0).
  as_given,
};

/// A vertical cylinder (ejecta::CylinderAsset: base height, length l_s, radius a_s) whose axis
/// stands at a ground distance and bearing from the lander axis, and the histograms of its spray.
struct AssetPlacement {
  ejecta::CylinderAsset cylinder{};  ///< default: radius 3 m, 4 m tall, on the ground
  double distance = 100.0;           ///< lander axis to asset axis [m]
  double bearing = 0.0;              ///< of the asset from the lander, clockwise from north [rad]
  AssetBearings bearings = AssetBearings::axisymmetric;
  int bearing_samples = 32;   ///< midpoint samples per bearing window (axisymmetric mode)
  double speed_max = 1000.0;  ///< [m/s], top of the speed histogram (faster strikes are counted above it)
  int speed_bins = 50;
  int angle_bins = 36;  ///< over impact angles [-pi/2, pi/2]
  void validate(const ejecta::Body& b) const {
    cylinder.validate();
    require_finite("asset bearing", bearing);
    require_greater("asset distance from the lander axis [m]", distance, cylinder.radius);
    require(distance + cylinder.radius < 0.5 * std::numbers::pi * b.radius,
            "asset distance + radius must be below a quarter of the body's circumference");
    detail::check_count("asset bearing_samples", bearing_samples, 1, 1 << 16);
    require_positive("asset speed_max [m/s]", speed_max);
    detail::check_count("asset speed_bins", speed_bins, 1, 1 << 16);
    detail::check_count("asset angle_bins", angle_bins, 1, 1 << 16);
  }
};

/// Spray at the asset: kg and real grains per face, speed and impact-angle histograms per face
/// (real grains and kg per bin), the largest grain that hits.
class AssetSpray {
 public:
  explicit AssetSpray(AssetPlacement p) : p_(std::move(p)) {
    const std::size_t ns = static_cast<std::size_t>(p_.speed_bins) + 1, na = static_cast<std::size_t>(p_.angle_bins);
    for (int f = 0; f < ejecta::face_count; ++f) {
      speed_grains_[f].assign(ns, 0.0);
      speed_mass_[f].assign(ns, 0.0);
      angle_grains_[f].assign(na, 0.0);
      angle_mass_[f].assign(na, 0.0);
    }
  }
  [[nodiscard]] const AssetPlacement& placement() const noexcept { return p_; }

  void add(const SprayHit& h, double real_grain_mass, double weight, double diameter) {
    const int f = static_cast<int>(h.face);
    const double real = weight * h.fraction, kg = real_grain_mass * real;
    mass_[f] += kg;
    grains_[f] += real;
    speed_sum_[f] += real * h.speed;
    const int si = static_cast<int>(std::min<double>(p_.speed_bins, h.speed / p_.speed_max * p_.speed_bins));
    speed_grains_[f][si] += real;
    speed_mass_[f][si] += kg;
    const double u = (h.impact_angle + 0.5 * std::numbers::pi) / std::numbers::pi;
    const int ai = std::clamp(static_cast<int>(u * p_.angle_bins), 0, p_.angle_bins - 1);
    angle_grains_[f][ai] += real;
    angle_mass_[f][ai] += kg;
    if (diameter > largest_diameter_) {
      largest_diameter_ = diameter;
      largest_mass_ = real_grain_mass;
    }
  }

  [[nodiscard]] double mass(ejecta::Face f) const noexcept { return mass_[static_cast<int>(f)]; }
  [[nodiscard]] double grains(ejecta::Face f) const noexcept { return grains_[static_cast<int>(f)]; }
  [[nodiscard]] double total_mass() const noexcept { return mass_[0] + mass_[1] + mass_[2] + mass_[3]; }
  [[nodiscard]] double total_grains() const noexcept { return grains_[0] + grains_[1] + grains_[2] + grains_[3]; }
  /// Largest diameter [m] and one grain's mass [kg] among the grains that hit (0 if none).
  [[nodiscard]] double largest_diameter() const noexcept { return largest_diameter_; }
  [[nodiscard]] double largest_grain_mass() const noexcept { return largest_mass_; }
  /// Histogram counts: speed bin i in [0, speed_bins] (the last is "above speed_max"), angle bin.
  [[nodiscard]] double speed_grains(ejecta::Face f, int i) const { return speed_grains_[static_cast<int>(f)].at(i); }
  [[nodiscard]] double angle_grains(ejecta::Face f, int i) const { return angle_grains_[static_cast<int>(f)].at(i); }

  /// Per face: area, kg, real grains, and given the mass release rate [kg/s] that the departed
  /// mass `departed_kg` stands for, mass flux [kg/(m^2 s)] = rate (kg_face / departed_kg) / area and
  /// number flux [1/(m^2 s)]; the mean speed and the largest diameter. Face index as ejecta::Face.
  void write_summary_csv(const std::string& path, double release_rate, double departed_kg) const {
    require_non_negative("release rate [kg/s]", release_rate);
    require_positive("departed mass [kg]", departed_kg);
    io::CsvWriter csv(path, {"face", "area_m2", "mass_kg", "grains", "mass_flux_kg_m2_s", "number_flux_m2_s",
                             "mean_speed_m_s", "largest_diameter_m", "largest_grain_mass_kg"});
    const double scale = release_rate / departed_kg;  // 1/s
    for (int f = 0; f < ejecta::face_count; ++f) {
      const double a = ejecta::face_area(p_.cylinder, static_cast<ejecta::Face>(f));
      csv.row({double(f), a, mass_[f], grains_[f], scale * mass_[f] / a, scale * grains_[f] / a,
               grains_[f] > 0.0 ? speed_sum_[f] / grains_[f] : 0.0, largest_diameter_, largest_mass_});
    }
  }
  /// Histograms: quantity 0 = speed [m/s] (last row: above speed_max, hi = inf), 1 = impact angle
  /// [rad]; per face, per bin: real grains, kg, number and mass flux at the release rate.
  void write_histograms_csv(const std::string& path, double release_rate, double departed_kg) const {
    require_non_negative("release rate [kg/s]", release_rate);
    require_positive("departed mass [kg]", departed_kg);
    io::CsvWriter csv(path,
                      {"quantity", "face", "lo", "hi", "grains", "mass_kg", "number_flux_m2_s", "mass_flux_kg_m2_s"});
    const double scale = release_rate / departed_kg;
    for (int f = 0; f < ejecta::face_count; ++f) {
      const double a = ejecta::face_area(p_.cylinder, static_cast<ejecta::Face>(f));
      for (int i = 0; i <= p_.speed_bins; ++i) {
        const double lo = p_.speed_max * i / p_.speed_bins;
        const double hi =
            i < p_.speed_bins ? p_.speed_max * (i + 1) / p_.speed_bins : std::numeric_limits<double>::infinity();
        csv.row({0.0, double(f), lo, hi, speed_grains_[f][i], speed_mass_[f][i], scale * speed_grains_[f][i] / a,
                 scale * speed_mass_[f][i] / a});
      }
      for (int i = 0; i < p_.angle_bins; ++i) {
        const double lo = -0.5 * std::numbers::pi + std::numbers::pi * i / p_.angle_bins;
        csv.row({1.0, double(f), lo, lo + std::numbers::pi / p_.angle_bins, angle_grains_[f][i], angle_mass_[f][i],
                 scale * angle_grains_[f][i] / a, scale * angle_mass_[f][i] / a});
      }
    }
  }

 private:
  AssetPlacement p_;
  std::array<double, ejecta::face_count> mass_{}, grains_{}, speed_sum_{};
  std::array<std::vector<double>, ejecta::face_count> speed_grains_, speed_mass_, angle_grains_, angle_mass_;
  double largest_diameter_ = 0.0, largest_mass_ = 0.0;
};

// ---------------------------------------------------------------------------------------
// The hand-off
// ---------------------------------------------------------------------------------------

struct HandOffSettings {
  ejecta::Body body = ejecta::moon;
  PlumeFrame frame{};
  double y_bearing = 0.5 * std::numbers::pi;  ///< compass bearing of the plume's +y axis [rad]
  DepositionBins deposition{};
  std::optional<AssetPlacement> asset{};
  void validate() const {
    body.validate();
    require_finite("plume frame ground [m]", frame.ground);
    require_finite("y_bearing", y_bearing);
    deposition.validate();
    if (asset) asset->validate(body);
  }
};

/// Follows departing grains on Kepler orbits to the ground and the asset (header comment).
///
/// The asset with an axisymmetric source (AssetBearings::axisymmetric): rotating the grain about
/// the lander axis by phi is the same as rotating the asset by -phi (the sphere is symmetric about
/// the site's vertical), so the grain's hit fraction is the measure of asset bearings beta whose
/// asset it strikes, over 2 pi. A strike needs the ground track to cross the asset's footprint (a
/// cap of angular radius alpha = a_s / r_m) after the departure point and before the landing;
/// every track point P in a footprint centred at Q(beta) has |d(P) - D_a/r_m| <= alpha (d the
/// angular distance from the axis) and its bearing within asin(sin alpha / sin(D_a/r_m)) of beta
/// (eq. 4.5's field of view). The track's distance from the axis obeys, with p the cross-track
/// angle of the axis and u the along-track angle from the closest point,
///   sin^2(d/2) = sin^2(p/2) + cos(p) sin^2(u/2)      (cos d = cos p cos u, cancellation-free),
/// so the arcs of the track inside the ring D_a +- a_s are closed-form; their bearings widened by
/// the field of view are windows that hold every hitting beta. Each window is sampled at
/// bearing_samples midpoints, each evaluated with ejecta::hit_asset from the grain's equivalent
/// launch (distance and azimuth offset to the rotated asset), and each strike stands for a
/// fraction width / (2 pi n). The midpoint rule on the indicator of hitting bearings errs by at most
/// one sample per edge of the hit set: |df| <= 2 width / (2 pi n) per contiguous hit set, and is
/// deterministic (no random numbers: results do not depend on threads or order).
/// Strikes before the departure point (the asset inside the simulated domain) are not counted.
class BallisticHandOff {
 public:
  explicit BallisticHandOff(HandOffSettings s) : s_(std::move(s)), map_((s_.validate(), s_.deposition), s_.body) {
    if (s_.asset) spray_.emplace(*s_.asset);
  }

  [[nodiscard]] const HandOffSettings& settings() const noexcept { return s_; }
  [[nodiscard]] const Ledger& ledger() const noexcept { return ledger_; }
  [[nodiscard]] const DepositionMap& deposition() const noexcept { return map_; }
  /// The asset's spray; throws invalid_argument when no asset was placed.
  [[nodiscard]] const AssetSpray& spray() const {
    require(spray_.has_value(), "no asset placed (HandOffSettings::asset is empty)");
    return *spray_;
  }

  /// The fate of one grain (validated); pure, accumulates nothing.
  [[nodiscard]] Outcome follow(const DepartingGrain& g) const {
    validate(g);
    return follow_valid(g);
  }

  /// Validates every grain, follows them (OpenMP over grains) and accumulates in input order, so
  /// the sums are the same bits for any thread count. Returns the outcomes.
  std::vector<Outcome> add(std::span<const DepartingGrain> grains) {
    for (const auto& g : grains) validate(g);
    std::vector<Outcome> out(grains.size());
    const long long n = static_cast<long long>(grains.size());
    std::exception_ptr error;
    std::mutex error_mutex;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 256)
#endif
    for (long long i = 0; i < n; ++i) {
      try {
        out[i] = follow_valid(grains[i]);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);  // nothing accumulated
    for (long long i = 0; i < n; ++i) accumulate(grains[i], out[i]);
    return out;
  }

 private:
  struct Flight {
    ejecta::SurfaceLaunch launch;
    Vec3 ground, heading;  // unit vectors in the site frame (site = +z): ground point, launch direction
    double range;          // [m] from the ground point to the landing
  };

  [[nodiscard]] Outcome follow_valid(const DepartingGrain& g) const {
    Outcome o;
    const ejecta::Body& b = s_.body;
    const double rm = b.radius;
    const SurfacePoint sp = to_surface(g.position, g.velocity, s_.frame);
    const double h = sp.height, v2 = sp.velocity.squaredNorm();
    if (h < 0.0) return fate(o, Fate::below_surface);
    if (v2 == 0.0 && h == 0.0) return fate(o, Fate::at_rest);
    const double r = rm + h;
    // Unbound: v >= the local escape speed sqrt(2 GM / r) (the same test as v_p >= v_esc).
    if (v2 * r >= 2.0 * b.gm) return fate(o, sp.velocity.z() >= 0.0 ? Fate::escaped : Fate::unbound_descending);
    // The equivalent launch in the footprint's own frame (x radial, y azimuthal, z up), so the height
    // launch_from sees is h itself. Its site sits at latitude 0, longitude 0 with x east: the
    // Moon-fixed frame is (up, east, north) = (X, Y, Z) and the footprint frame (Y, Z, X).
    const ejecta::FlightState state{Vec3(0.0, 0.0, h), sp.velocity, g.time, g.diameter};
    const auto launch = ejecta::launch_from(state, ejecta::LandingSite{{0.0, 0.0}, 0.5 * std::numbers::pi}, b);
    if (!launch) return fate(o, Fate::orbiting);  // bound, not at rest: the periapsis is above the surface
    const auto range = ejecta::surface_range(launch->speed, launch->zenith, b);
    const auto flight = ejecta::surface_flight_time(launch->speed, launch->zenith, b);
    if (!range || !flight) return fate(o, Fate::escaped);  // v_p rounded onto v_esc
    const double lat = launch->ground_point.latitude, lon = launch->ground_point.longitude;
    const double sla = std::sin(lat), cla = std::cos(lat), slo = std::sin(lon), clo = std::cos(lon);
    const Vec3 ground_f(cla * slo, sla, cla * clo);  // (Y, Z, X) of (cla clo, cla slo, sla)
    const Vec3 east(clo, 0.0, -slo), north(-sla * slo, cla, -sla * clo);
    const Vec3 heading_f = std::sin(launch->azimuth) * east + std::cos(launch->azimuth) * north;
    // Footprint frame -> site frame (site = +z, +x = plume +y): the footprint lies at the central
    // angle psi = distance / r_m along the azimuth.
    const double psi = sp.distance / rm, ca = std::cos(sp.azimuth), sa = std::sin(sp.azimuth);
    const Vec3 e_rho(ca, sa, 0.0), e_phi(-sa, ca, 0.0), up(0.0, 0.0, 1.0);
    const Vec3 f_up = std::sin(psi) * e_rho + std::cos(psi) * up, f_out = std::cos(psi) * e_rho - std::sin(psi) * up;
    auto to_site = [&](const Vec3& q) { return Vec3(q.x() * f_out + q.y() * e_phi + q.z() * f_up); };
    const Vec3 ground = to_site(ground_f), heading = to_site(heading_f);
    const double phi_land = *range / rm;
    const Vec3 land = std::cos(phi_land) * ground + std::sin(phi_land) * heading;
    const double rho = std::hypot(land.x(), land.y());
    Landing L{rm * std::atan2(rho, land.z()), bearing_of(land), launch->time + *flight, launch->speed, launch->zenith};
    if (!std::isfinite(L.distance) || !std::isfinite(L.bearing) || !std::isfinite(L.time))
      throw numerical_error("regolith: hand-off of grain " + std::to_string(g.id) +
                            " gave a non-finite landing (distance " + regolith::detail::format_value(L.distance) +
                            " m, time " + regolith::detail::format_value(L.time) + " s)");
    o.fate = Fate::landed;
    o.landing = L;
    if (s_.asset) strike(o, Flight{*launch, ground, heading, *range});
    return o;
  }

  static Outcome& fate(Outcome& o, Fate f) {
    o.fate = f;
    return o;
  }
  // Compass bearing of a site-frame point seen from the axis (0 on the axis itself).
  [[nodiscard]] double bearing_of(const Vec3& q) const {
    const double theta = (q.x() == 0.0 && q.y() == 0.0) ? 0.0 : std::atan2(q.y(), q.x());
    return ejecta::detail::wrap_2pi(s_.y_bearing - theta);
  }

  // The strike, if any, on the asset rotated to site-frame angle theta (from +x, counter-clockwise).
  [[nodiscard]] std::optional<SprayHit> strike_at(const Flight& f, double theta) const {
    const AssetPlacement& a = *s_.asset;
    const double rm = s_.body.radius, da = a.distance / rm;
    const Vec3 q(std::sin(da) * std::cos(theta), std::sin(da) * std::sin(theta), std::cos(da));
    const double c = f.ground.dot(q);
    const double D = rm * std::atan2(f.ground.cross(q).norm(), c);
    const Vec3 toward = q - c * f.ground;
    const double offset = std::atan2(f.ground.dot(f.heading.cross(toward)), f.heading.dot(toward));
    const auto hit = ejecta::hit_asset(a.cylinder, D, offset, f.launch.speed, f.launch.zenith, s_.body);
    if (!hit || hit->distance < f.launch.distance) return std::nullopt;
    return SprayHit{hit->face, hit->speed, 0.5 * std::numbers::pi - hit->zenith, 0.0};
  }

  void strike(Outcome& o, const Flight& f) const {
    const AssetPlacement& a = *s_.asset;
    constexpr double two_pi = 2.0 * std::numbers::pi;
    if (a.bearings == AssetBearings::as_given) {
      if (auto h = strike_at(f, s_.y_bearing - a.bearing)) {
        h->fraction = 1.0;
        o.hits.push_back(*h);
        o.asset_fraction = 1.0;
      }
      return;
    }
    const double rm = s_.body.radius;
    const double alpha = a.cylinder.radius / rm, da = a.distance / rm;
    const double fov = std::asin(std::min(1.0, std::sin(alpha) / std::sin(da)));
    // Track: P(sigma) = cos(sigma) ground + sin(sigma) heading; the axis is +z.
    const Vec3 pole = f.ground.cross(f.heading);
    const double p = std::asin(std::min(1.0, std::abs(pole.z())));
    const double sigma0 = std::atan2(f.heading.z(), f.ground.z());
    if (!(std::cos(p) > 0.0)) return;  // the axis is the track's pole: the track stays 90 degrees away
    // sin^2(u/2) where the track is at distance d from the axis; < 0 when it never gets that close.
    auto half_u = [&](double d) { return std::sin(0.5 * (d - p)) * std::sin(0.5 * (d + p)) / std::cos(p); };
    const double d_in = std::max(0.0, da - alpha), d_out = da + alpha;
    const double s_out = half_u(d_out);
    if (!(s_out >= 0.0)) return;
    const double u_out = 2.0 * std::asin(std::min(1.0, std::sqrt(s_out)));
    const double s_in = half_u(d_in);
    const double u_in = s_in > 0.0 ? 2.0 * std::asin(std::min(1.0, std::sqrt(s_in))) : 0.0;
    const double lo = f.launch.distance / rm, hi = f.range / rm;  // after the departure, before the landing
    struct Window {
      double start, end;
    };
    std::vector<Window> windows;
    auto theta_of = [&](double sigma) {
      const Vec3 q = std::cos(sigma) * f.ground + std::sin(sigma) * f.heading;
      return std::atan2(q.y(), q.x());
    };
    for (int k = -1; k <= 1; ++k) {
      const double c0 = sigma0 + k * two_pi;
      const std::array<std::array<double, 2>, 2> arcs{{{c0 - u_out, c0 - u_in}, {c0 + u_in, c0 + u_out}}};
      for (const auto& arc : arcs) {
        const double s0 = std::max(arc[0], lo), s1 = std::min(arc[1], hi);
        if (!(s1 >= s0)) continue;
        const double t0 = theta_of(s0);
        const double dt = std::remainder(theta_of(s1) - t0, two_pi);  // monotonic along the arc
        const double start = std::min(t0, t0 + dt) - fov, end = std::max(t0, t0 + dt) + fov;
        windows.push_back({ejecta::detail::wrap_2pi(start), ejecta::detail::wrap_2pi(start) + (end - start)});
      }
    }
    if (windows.empty()) return;
    // Merge overlapping windows on the circle, so no bearing is sampled twice.
    std::sort(windows.begin(), windows.end(), [](const Window& x, const Window& y) { return x.start < y.start; });
    std::vector<Window> merged{windows.front()};
    for (std::size_t i = 1; i < windows.size(); ++i) {
      if (windows[i].start <= merged.back().end)
        merged.back().end = std::max(merged.back().end, windows[i].end);
      else
        merged.push_back(windows[i]);
    }
    if (merged.size() > 1 && merged.back().end - two_pi >= merged.front().start) {
      merged.front().end = std::max(merged.front().end, merged.back().end - two_pi);
      merged.front().start = merged.back().start - two_pi;
      merged.pop_back();
    }
    bool full = false;
    for (const auto& w : merged) full = full || w.end - w.start >= two_pi;
    if (full) merged = {Window{0.0, two_pi}};
    const int n = a.bearing_samples;
    for (const auto& w : merged) {
      const double width = w.end - w.start, share = width / (two_pi * n);
      for (int j = 0; j < n; ++j) {
        if (auto h = strike_at(f, w.start + (j + 0.5) * width / n)) {
          h->fraction = share;
          o.hits.push_back(*h);
          o.asset_fraction += share;
        }
      }
    }
  }

  void accumulate(const DepartingGrain& g, const Outcome& o) {
    const double kg = g.mass * g.weight;
    auto add = [](Tally& t, std::uint64_t n, double real, double mass) {
      t.simulated += n;
      t.real += real;
      t.mass += mass;
    };
    add(ledger_.departed, 1, g.weight, kg);
    add(ledger_.by_fate[static_cast<int>(o.fate)], 1, g.weight, kg);
    switch (o.fate) {
      case Fate::landed: {
        add(ledger_.landed, 1, g.weight, kg);
        const double f = o.asset_fraction;
        add(ledger_.asset, 0, g.weight * f, kg * f);
        // The ground takes the rest, computed as the difference so that the sum is exact.
        const double kg_ground = kg - kg * f, real_ground = g.weight - g.weight * f;
        add(ledger_.deposited, 0, real_ground, kg_ground);
        map_.add(o.landing->distance, o.landing->bearing, g.diameter, kg_ground, real_ground);
        if (spray_)
          for (const auto& h : o.hits) spray_->add(h, g.mass, g.weight, g.diameter);
        break;
      }
      case Fate::escaped:
        add(ledger_.escaped, 1, g.weight, kg);
        break;
      default:
        break;
    }
  }

  HandOffSettings s_;
  DepositionMap map_;
  std::optional<AssetSpray> spray_;
  Ledger ledger_;
};

}  // namespace regolith::scene
