// The walls of a DEM simulation (Bajpai et al. 2024 section II G: elastic rebound
// from every surface but the outlets; contact walls feel the contact law of eqs. (1)-(2)
// with m* = m_i, R* = R_i) and what they keep: the tangential history per (contact wall,
// grain), the outlet counts and the departures handed to the ejecta ballistics.
//
// WallSet<Law> owns that state. Pass A mirrors grains at elastic walls and marks those
// that crossed an outlet (boundary); pass B adds the contact-wall forces grain by grain
// (contacts); depart removes the marked grains' records and returns the survivors.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/grain/contact.hpp"
#include "regolith/grain/contact_list.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/grain/material.hpp"
#include "regolith/grain/pair_kernel.hpp"
#include "regolith/grain/wall.hpp"

namespace regolith::grain {

template <ContactLaw Law>
class WallSet {
 public:
  using History = typename Law::History;
  using Params = typename Law::Params;

  /// Adds a wall for grains of the given materials; n grains are in the store.
  int add(const Wall& w, const std::vector<Material>& materials, const Law& law, Index n) {
    if (w.kind == WallKind::contact)
      require(static_cast<std::size_t>(w.material) < materials.size(), "wall material must index the materials");
    walls_.push_back(w);
    const int index = static_cast<int>(walls_.size()) - 1;
    if (w.kind == WallKind::contact) {
      contact_walls_.push_back(index);
      for (const auto& m : materials)
        wall_params_.push_back(law.params(pair_properties(m, materials[static_cast<std::size_t>(w.material)])));
      wall_history_.emplace_back(static_cast<std::size_t>(n), ContactList<Law>::zero_history());
    }
    outlet_counts_.push_back(0);
    return index;
  }

  [[nodiscard]] bool empty() const noexcept { return walls_.empty(); }
  [[nodiscard]] const std::vector<Wall>& walls() const noexcept { return walls_; }
  [[nodiscard]] std::size_t contact_walls() const noexcept { return contact_walls_.size(); }
  /// Index among walls() of the cw-th contact wall.
  [[nodiscard]] int contact_wall(std::size_t cw) const { return contact_walls_[cw]; }
  [[nodiscard]] const Params& params(std::size_t cw, std::size_t material, std::size_t nm) const {
    return wall_params_[cw * nm + material];
  }
  [[nodiscard]] const History& history(std::size_t cw, Index i) const {
    return wall_history_[cw][static_cast<std::size_t>(i)];
  }

  /// Grains appended to the store start without wall history.
  void track(Index n) {
    for (auto& h : wall_history_) h.resize(static_cast<std::size_t>(n), ContactList<Law>::zero_history());
  }
  void reorder(std::span<const Index> new_to_old) {
    for (auto& h : wall_history_) {
      std::vector<History> nh(new_to_old.size());
      for (std::size_t k = 0; k < new_to_old.size(); ++k) nh[k] = h[static_cast<std::size_t>(new_to_old[k])];
      h.swap(nh);
    }
  }

  // Pass A for grain i: elastic walls mirror, outlets mark.
  void boundary(Grains& grains, Index i, std::vector<std::pair<Index, int>>& leaving) const {
    double* x = grains.x_data() + 3 * i;
    double* v = grains.v_data() + 3 * i;
    const double r = grains.radius_data()[i];
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const Wall& wall = walls_[w];
      if (wall.kind == WallKind::contact) continue;
      const Vec3& nrm = wall.normal;
      const double dist = wall.radius > 0.0 ? wall.distance(Vec3(x[0], x[1], x[2]))  // a cylinder outlet
                                            : (x[0] - wall.point[0]) * nrm[0] + (x[1] - wall.point[1]) * nrm[1] +
                                                  (x[2] - wall.point[2]) * nrm[2];
      if (wall.kind == WallKind::outlet) {
        if (dist < 0.0) {
          leaving.emplace_back(i, static_cast<int>(w));
          return;
        }
      } else if (dist < r) {
        const double vn = v[0] * nrm[0] + v[1] * nrm[1] + v[2] * nrm[2];
        for (int d = 0; d < 3; ++d) x[d] += 2.0 * (r - dist) * nrm[d];
        if (vn < 0.0)
          for (int d = 0; d < 3; ++d) v[d] -= 2.0 * vn * nrm[d];
      }
    }
  }

  // Pass B for grain i: the contact walls' forces and torques added to fi, ti. Commit =
  // false evaluates without advancing histories (set-up). Account: the energy dissipated
  // in these contacts this step (dissipation.hpp) is added to dissipated, all of it to
  // the grain.
  template <bool Commit, bool Account = false>
  void contacts(const Law& law, Index i, const Vec3& xi, const Vec3& vi, const Vec3& wi, double ri, double im,
                std::size_t mat, std::size_t nm, double dt, double frac, Vec3& fi, Vec3& ti, OverlapFault& fault,
                [[maybe_unused]] double& dissipated) {
    for (std::size_t cw = 0; cw < contact_walls_.size(); ++cw) {
      const Wall& wall = walls_[static_cast<std::size_t>(contact_walls_[cw])];
      History& h = wall_history_[cw][static_cast<std::size_t>(i)];
      const double delta = ri - (xi - wall.point).dot(wall.normal);
      if (delta <= 0.0 || im == 0.0) {
        if constexpr (Account) dissipated += energy_at_end(law, wall_params_[cw * nm + mat], h);
        if constexpr (Commit) h = ContactList<Law>::zero_history();
        continue;
      }
      if (delta > frac * ri && fault.i < 0) fault = {i, -1 - contact_walls_[cw], delta / ri};
      const ContactState c{wall.normal, delta, vi - ri * wi.cross(wall.normal), 1.0 / im, ri};
      History trial = h;
      ContactForce cf;
      if constexpr (Account) {
        // law.force() is this lane form at T = double: the same force, and the lane state
        // the account reads
        const Params& p = wall_params_[cw * nm + mat];
        LaneContact<double> l = detail::to_lane(c, h);
        law.force_lanes(p, l, dt);
        dissipated += contact_dissipation(law, p, l, h[0], h[1], h[2], dt);
        cf = detail::from_lane(l, trial);
      } else {
        cf = law.force(wall_params_[cw * nm + mat], c, trial, dt);
      }
      if constexpr (Commit) h = trial;
      fi += cf.force;
      ti -= ri * wall.normal.cross(cf.tangential);
    }
  }

  /// Records the marked grains' departures at time t (each once, in order) and returns the
  /// indices of the grains that stay. complete(i) runs first for each departing grain (the
  /// Dem finishes its step there, so position, velocity and t belong to one instant).
  template <class Complete>
  std::vector<Index> depart(const std::vector<std::vector<std::pair<Index, int>>>& leaving, const Grains& grains,
                            double t, Complete&& complete) {
    std::vector<char> gone(static_cast<std::size_t>(grains.size()), 0);
    for (const auto& l : leaving)
      for (const auto& [i, w] : l) {
        if (gone[static_cast<std::size_t>(i)]) continue;
        gone[static_cast<std::size_t>(i)] = 1;
        complete(i);
        departures_.push_back({grains.id(i), w, t, grains.position(i), grains.velocity(i), grains.angular_velocity(i),
                               grains.radius(i), grains.mass(i), grains.temperature(i)});
        ++outlet_counts_[static_cast<std::size_t>(w)];
      }
    std::vector<Index> keep;
    for (Index i = 0; i < grains.size(); ++i)
      if (!gone[static_cast<std::size_t>(i)]) keep.push_back(i);
    return keep;
  }

  [[nodiscard]] const std::vector<Departure>& departures() const noexcept { return departures_; }
  std::vector<Departure> take_departures() { return std::exchange(departures_, {}); }
  [[nodiscard]] long long outlet_count(int wall) const {
    return outlet_counts_[require_index("wall", static_cast<std::size_t>(wall), outlet_counts_.size())];
  }

  [[nodiscard]] double bytes_per_grain() const noexcept {
    return static_cast<double>(contact_walls_.size()) * sizeof(History);
  }

 private:
  friend struct CheckpointAccess;
  std::vector<Wall> walls_;
  std::vector<int> contact_walls_;
  std::vector<Params> wall_params_;  // contact wall cw, grain material a: [cw * nm + a]
  std::vector<std::vector<History>> wall_history_;
  std::vector<long long> outlet_counts_;
  std::vector<Departure> departures_;
};

}  // namespace regolith::grain
