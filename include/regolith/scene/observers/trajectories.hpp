// TrajectoryRecorder (Bajpai et al. 2024, section III C, Fig. 13): the paths of chosen
// grains, written as VTK polylines in the meridian plane (r, height) and in 3D, and as CSV.
// Frames as in scene/grain_statistics.hpp: x is the height above the ground plane x = ground,
// r = hypot(y, z); a simulated grain is a parcel of W real grains; grains are followed by their
// persistent id, so sorting and removal between observations do no harm.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/io/csv.hpp"
#include "regolith/io/vtk.hpp"
#include "regolith/io/vtk_xml.hpp"
#include "regolith/scene/observers/observable.hpp"

namespace regolith::scene {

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

  /// The lines with at least one point as polylines: in the meridian plane (r, height, 0) and
  /// in the plume frame (x, y, z); per line: id, diameter_m; per point: time_s, speed_m_s,
  /// temperature_K.
  struct Polylines {
    std::vector<std::vector<Vec3>> meridian, full;
    io::VtkFields per_line, per_point;
  };
  [[nodiscard]] Polylines polylines() const {
    Polylines out;
    std::vector<double> id, diameter, time, speed, temperature;
    for (const auto& l : lines_) {
      if (l.points.empty()) continue;
      id.push_back(static_cast<double>(l.id));
      diameter.push_back(l.diameter);
      auto& m = out.meridian.emplace_back();
      auto& f = out.full.emplace_back();
      for (const auto& p : l.points) {
        m.emplace_back(std::hypot(p.position.y(), p.position.z()), p.position.x() - s_.ground, 0.0);
        f.push_back(p.position);
        time.push_back(p.time);
        speed.push_back(p.velocity.norm());
        temperature.push_back(p.temperature);
      }
    }
    out.per_line.scalar("id", std::move(id)).scalar("diameter_m", std::move(diameter));
    out.per_point.scalar("time_s", std::move(time))
        .scalar("speed_m_s", std::move(speed))
        .scalar("temperature_K", std::move(temperature));
    return out;
  }
  /// polylines() as legacy VTK: the meridian plane to `meridian_path`, and, when `path_3d` is not
  /// empty, the plume frame there.
  void write_vtk(const std::string& meridian_path, const std::string& path_3d = "") const {
    const Polylines p = polylines();
    io::write_vtk_polylines(meridian_path, p.meridian, p.per_line, p.per_point,
                            "regolith grain trajectories, meridian plane (r, height)");
    if (!path_3d.empty())
      io::write_vtk_polylines(path_3d, p.full, p.per_line, p.per_point,
                              "regolith grain trajectories, plume frame (x up)");
  }
  /// polylines() as VTK XML PolyData with binary Float32 arrays (io/vtk_xml.hpp): a tenth of the
  /// legacy file's size for the paths of a whole run.
  void write_vtp(const std::string& meridian_path, const std::string& path_3d = "") const {
    const Polylines p = polylines();
    io::write_vtp_polylines(meridian_path, p.meridian, p.per_line, p.per_point);
    if (!path_3d.empty()) io::write_vtp_polylines(path_3d, p.full, p.per_line, p.per_point);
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

}  // namespace regolith::scene
