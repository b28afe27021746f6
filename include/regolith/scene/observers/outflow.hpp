// OutflowLedger: mass W m, momentum W m v and kinetic energy of the grains leaving through each
// outlet (grain::Departure), in totals and as rates over a half-open time window, written as CSV.
// Frames as in scene/grain_statistics.hpp: x is the height above the ground plane x = ground,
// r = hypot(y, z); a simulated grain is a parcel of W real grains; grains are followed by their
// persistent id, so sorting and removal between observations do no harm.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/grain/wall.hpp"
#include "regolith/io/binary_container.hpp"
#include "regolith/io/csv.hpp"
#include "regolith/scene/observers/observable.hpp"

namespace regolith::scene {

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

  /// Writes the records to a checkpoint (scene/checkpoint.hpp); read_state reads them back
  /// into a ledger of the same W, checking every outlet index.
  void write_state(io::ContainerWriter& w) const {
    w.pod(weight_);
    w.pod(static_cast<std::uint64_t>(records_.size()));
    for (const Record& r : records_) {
      const double v[6] = {r.time, r.kg, r.velocity[0], r.velocity[1], r.velocity[2], r.radial_speed};
      w.pod(r.wall);
      w.pod(v);
    }
  }
  void read_state(io::ContainerReader& r) {
    const auto w = r.pod<double>("the outflow ledger's W");
    if (w != weight_) r.fail_at("has an outflow ledger of W = " + io::ConfigFields::number(w));
    const auto n = r.pod<std::uint64_t>("the outflow record count");
    if (n > r.left() / 52) r.fail_at("claims " + std::to_string(n) + " outflow records");
    std::vector<Record> records(static_cast<std::size_t>(n));
    std::vector<int> outlets;
    for (Record& x : records) {
      x.wall = r.pod<int>("an outflow record");
      const auto v = r.pod<std::array<double, 6>>("an outflow record");
      if (x.wall < 0) r.fail_at("has an outflow record of outlet " + std::to_string(x.wall));
      x.time = v[0], x.kg = v[1], x.velocity = Vec3(v[2], v[3], v[4]), x.radial_speed = v[5];
      const auto at = std::lower_bound(outlets.begin(), outlets.end(), x.wall);
      if (at == outlets.end() || *at != x.wall) outlets.insert(at, x.wall);
    }
    records_.swap(records);
    outlets_.swap(outlets);
  }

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
