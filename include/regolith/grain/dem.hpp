// The DEM simulation (plume-surface-dsmc-dem.txt section II B, Fig. 2(b)): neighbour
// search, contact forces (eqs. 1-2), external forces, integration, walls and outlets.
//
// Dem<ContactLaw, Integrator, Forces...> is a template over policies: a law for every
// grain-grain and grain-wall contact, an integrator, and any number of external forces
// (Gravity, FieldForce for the coupling). A step is three fused per-grain passes:
//   A  integrator.before_force, elastic walls, outlets, displacement since the list build
//   B  external forces, wall contacts, and the pair forces of grain i's half-list row
//      (the reaction on j is stored per list entry)
//   C  gather of the stored reactions in fixed order (transpose of the list), then
//      integrator.after_force and the grain heating
// so every sum is done by one thread in a fixed order: results are bitwise identical for
// any thread count. Contact history lives per list entry and per (wall, grain) and is
// carried across list rebuilds, cell sorts, insertion and removal.
#pragma once

#include <algorithm>
#include <array>
#include <concepts>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/grain/contact.hpp"
#include "regolith/grain/forces.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/grain/integrator.hpp"
#include "regolith/grain/material.hpp"
#include "regolith/grain/neighbor.hpp"
#include "regolith/grain/wall.hpp"

namespace regolith::grain {

struct DemSettings {
  double time_step = 1e-6;             ///< s; must not exceed the contact law's stability limit
  Domain domain;                       ///< cell-grid box, periodic axes
  double skin = 0.0;                   ///< Verlet skin [m]; 0: 0.2 R_max at the first build
  double max_overlap_fraction = 0.25;  ///< overlap / min(R_i, R_j) beyond which a run fails
  int sort_every = 20;                 ///< sort grains by cell every n-th list rebuild (0: never)
};

template <ContactLaw Law = LinearSpringDashpot, Integrator Integ = VelocityVerlet, ExternalForce... Forces>
class Dem {
 public:
  using History = typename Law::History;
  using Params = typename Law::Params;

  /// Materials (indexed by GrainInit::material and Wall::material), settings, and the policies.
  Dem(std::vector<Material> materials, DemSettings settings, Law law, Integ integrator, Forces... forces)
      : materials_(std::move(materials)),
        settings_(settings),
        law_(law),
        integrator_(integrator),
        forces_(std::move(forces)...) {
    require(!materials_.empty(), "Dem needs at least one material");
    for (const auto& m : materials_) m.validate();
    settings_.domain.validate();
    require_non_negative("DemSettings::skin [m]", settings_.skin);
    require_in_range("DemSettings::max_overlap_fraction", settings_.max_overlap_fraction, 1e-6, 1.0);
    require(settings_.sort_every >= 0, "DemSettings::sort_every must be >= 0");
    const std::size_t nm = materials_.size();
    pair_params_.reserve(nm * nm);
    for (std::size_t a = 0; a < nm; ++a)
      for (std::size_t b = 0; b < nm; ++b)
        pair_params_.push_back(law_.params(pair_properties(materials_[a], materials_[b])));
    min_mass_.assign(nm, std::numeric_limits<double>::infinity());
    min_radius_.assign(nm, std::numeric_limits<double>::infinity());
    set_time_step(settings_.time_step);
  }

  /// Default-constructed policies (or a configured law).
  Dem(std::vector<Material> materials, DemSettings settings,
      Law law = {}) requires(std::default_initializable<Forces>&&...)
      : Dem(std::move(materials), settings, law, Integ{}, Forces{}...) {}

  // ---- set-up -------------------------------------------------------------------------

  /// Inserts a grain (erosion injects through here). Throws invalid_argument if its mass
  /// makes the time step unstable, and the grain is not inserted.
  Index insert(const GrainInit& g) {
    require(g.material >= 0 && static_cast<std::size_t>(g.material) < materials_.size(),
            "GrainInit::material must index the simulation's materials");
    const auto mi = static_cast<std::size_t>(g.material);
    const double m = materials_[mi].density * 4.0 / 3.0 * std::numbers::pi * g.radius * g.radius * g.radius;
    if (!g.frozen && (m < min_mass_[mi] || g.radius < min_radius_[mi])) {
      auto mm = min_mass_;
      auto rr = min_radius_;
      mm[mi] = std::min(mm[mi], m), rr[mi] = std::min(rr[mi], g.radius);
      check_time_step(settings_.time_step, mm, rr);
    }
    const Index i = grains_.add(g, materials_[mi].density);
    sync();
    return i;
  }

  /// Adds a wall; returns its index (Departure::wall for outlets).
  int add_wall(const Wall& w) {
    if (w.kind == WallKind::contact)
      require(static_cast<std::size_t>(w.material) < materials_.size(), "wall material must index the materials");
    walls_.push_back(w);
    const int index = static_cast<int>(walls_.size()) - 1;
    if (w.kind == WallKind::contact) {
      contact_walls_.push_back(index);
      for (const auto& m : materials_)
        wall_params_.push_back(law_.params(pair_properties(m, materials_[static_cast<std::size_t>(w.material)])));
      wall_history_.emplace_back(static_cast<std::size_t>(grains_.size()), zero_history());
      check_time_step(settings_.time_step, min_mass_, min_radius_);
    }
    outlet_counts_.push_back(0);
    forces_valid_ = false;
    return index;
  }

  /// Throws invalid_argument if dt exceeds the critical step of the current grains.
  void set_time_step(double dt) {
    require_positive("time step [s]", dt);
    check_time_step(dt, min_mass_, min_radius_);
    settings_.time_step = dt;
  }

  /// Largest stable step for the grains inserted so far (infinity without grains).
  [[nodiscard]] double critical_time_step() const { return critical_step_for(min_mass_, min_radius_); }

  /// Removes the grains for which pred(grains, i) is true, keeping contact histories of the rest.
  template <class Pred>
  Index remove_if(Pred&& pred) {
    sync();
    std::vector<Index> keep;
    keep.reserve(static_cast<std::size_t>(grains_.size()));
    for (Index i = 0; i < grains_.size(); ++i)
      if (!pred(std::as_const(grains_), i)) keep.push_back(i);
    const Index removed = grains_.size() - static_cast<Index>(keep.size());
    if (removed > 0) reorder(keep);
    return removed;
  }

  // ---- running -------------------------------------------------------------------------

  void step() {
    sync();
    const double dt = settings_.time_step;
    if (!forces_valid_) {
      if (list_dirty_) rebuild();
      compute_forces<false>();
      gather<false>();
      forces_valid_ = true;
    }
    // Pass A
    const Kinematics kin = kinematics();
    const Index n = grains_.size();
    const int nt = max_threads();
    std::vector<double> worst(static_cast<std::size_t>(nt) * 8, 0.0);
    std::vector<Index> bad(static_cast<std::size_t>(nt) * 8, -1);
    std::vector<std::vector<std::pair<Index, int>>> leaving(static_cast<std::size_t>(nt));
    const bool have_walls = !walls_.empty();
    const double* xb = list_.build_positions();
    const bool check_disp = !list_dirty_ && list_.grains() == n;
    detail::parallel_chunks(n, [&](Index b, Index e, int t) {
      double w = 0.0;
      Index nan_at = -1;
      for (Index i = b; i < e; ++i) {
        integrator_.before_force(kin, i, dt);
        if (have_walls) boundary(i, leaving[static_cast<std::size_t>(t)]);
        const double* xi = kin.x + 3 * i;
        if (!std::isfinite(xi[0] + xi[1] + xi[2]) && nan_at < 0) nan_at = i;
        if (check_disp) {
          const double s = (xi[0] - xb[3 * i]) * (xi[0] - xb[3 * i]) +
                           (xi[1] - xb[3 * i + 1]) * (xi[1] - xb[3 * i + 1]) +
                           (xi[2] - xb[3 * i + 2]) * (xi[2] - xb[3 * i + 2]);
          w = std::max(w, s);
        }
      }
      worst[static_cast<std::size_t>(t) * 8] = w;
      bad[static_cast<std::size_t>(t) * 8] = nan_at;
    });
    for (int t = 0; t < nt; ++t) {
      const Index i = bad[static_cast<std::size_t>(t) * 8];
      if (i >= 0)
        fail_numerical("non-finite grain position (x + y + z)", step_, i,
                       kin.x[3 * i] + kin.x[3 * i + 1] + kin.x[3 * i + 2]);
    }
    double moved = 0.0;
    for (int t = 0; t < nt; ++t) moved = std::max(moved, worst[static_cast<std::size_t>(t) * 8]);
    bool any_left = false;
    for (const auto& l : leaving) any_left = any_left || !l.empty();
    if (any_left) depart(leaving);
    if constexpr (Law::enabled) {
      const double half_skin = 0.5 * skin();
      if (list_dirty_ || moved > half_skin * half_skin) rebuild();
    }
    compute_forces<true>();
    gather<true>();
    ++step_;
    time_ += dt;
  }

  void run(long long steps) {
    for (long long s = 0; s < steps; ++s) step();
  }

  // ---- state and diagnostics -------------------------------------------------------------

  [[nodiscard]] const Grains& grains() const noexcept { return grains_; }
  /// Mutable store for setting positions and velocities between steps. Grains appended
  /// here are picked up at the next step (remove grains only through remove_if); moved
  /// grains are caught by the skin check. Call invalidate() after changing positions or
  /// velocities wholesale so that the next step re-evaluates forces first.
  [[nodiscard]] Grains& grains() noexcept { return grains_; }
  /// Forces a list rebuild and a force evaluation before the next step.
  void invalidate() noexcept {
    forces_valid_ = false;
    list_dirty_ = true;
  }
  [[nodiscard]] const std::vector<Wall>& walls() const noexcept { return walls_; }
  [[nodiscard]] const std::vector<Material>& materials() const noexcept { return materials_; }
  [[nodiscard]] const DemSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] double time() const noexcept { return time_; }
  [[nodiscard]] long long step_count() const noexcept { return step_; }
  [[nodiscard]] double time_step() const noexcept { return settings_.time_step; }
  [[nodiscard]] const Law& law() const noexcept { return law_; }
  template <std::size_t I>
  [[nodiscard]] auto& force() noexcept {
    return std::get<I>(forces_);
  }
  template <class F>
  [[nodiscard]] F& force() noexcept {
    return std::get<F>(forces_);
  }
  [[nodiscard]] const VerletList& neighbor_list() const noexcept { return list_; }
  [[nodiscard]] long long rebuild_count() const noexcept { return rebuilds_; }

  /// Grains that left through outlets, in order of departure.
  [[nodiscard]] const std::vector<Departure>& departures() const noexcept { return departures_; }
  /// Hands the departures over (to the ejecta ballistics) and clears them; counts remain.
  std::vector<Departure> take_departures() { return std::exchange(departures_, {}); }
  [[nodiscard]] long long outlet_count(int wall) const { return outlet_counts_.at(static_cast<std::size_t>(wall)); }

  /// Translational plus rotational kinetic energy [J] (frozen grains excluded).
  [[nodiscard]] double kinetic_energy() const {
    double e = 0.0;
    for (Index i = 0; i < grains_.size(); ++i) {
      if (grains_.frozen(i)) continue;
      e += 0.5 * grains_.mass(i) * grains_.velocity(i).squaredNorm() +
           0.5 * grains_.inertia(i) * grains_.angular_velocity(i).squaredNorm();
    }
    return e;
  }

  /// Elastic energy stored in the contacts (pair and wall) [J].
  [[nodiscard]] double contact_energy() const {
    double e = 0.0;
    if constexpr (Law::enabled) {
      for_each_contact([&](Index, Index, std::int32_t, const ContactState& c, const Params& p, const History& h) {
        e += law_.energy(p, c, h);
      });
    }
    return e;
  }

  /// Number of touching pairs (grain-wall contacts excluded).
  [[nodiscard]] Index contact_count() const {
    Index c = 0;
    if constexpr (Law::enabled)
      for_each_contact(
          [&](Index, Index j, std::int32_t, const ContactState&, const Params&, const History&) { c += (j >= 0); });
    return c;
  }

  /// Calls f(i, j, entry, state, params, history) for every touching pair (j >= 0), then
  /// for every grain-wall contact (j = -1 - wall index).
  template <class F>
  void for_each_contact(F&& f) const {
    if constexpr (Law::enabled) {
      if (list_.grains() != grains_.size()) return;
      const std::size_t nm = materials_.size();
      for (Index i = 0; i < grains_.size(); ++i) {
        for (std::int32_t k = list_.row_begin(i); k < list_.row_end(i); ++k) {
          const Index j = list_.partner(k);
          ContactState c;
          if (!pair_state(i, j, c)) continue;
          f(i, j, k, c,
            pair_params_[static_cast<std::size_t>(grains_.material(i)) * nm +
                         static_cast<std::size_t>(grains_.material(j))],
            history_[static_cast<std::size_t>(k)]);
        }
      }
      for (std::size_t cw = 0; cw < contact_walls_.size(); ++cw) {
        const Wall& w = walls_[static_cast<std::size_t>(contact_walls_[cw])];
        for (Index i = 0; i < grains_.size(); ++i) {
          const double delta = grains_.radius(i) - w.distance(grains_.position(i));
          if (delta <= 0.0 || grains_.frozen(i)) continue;
          ContactState c{w.normal, delta, contact_velocity_wall(i, w.normal), grains_.mass(i), grains_.radius(i)};
          f(i, -1 - contact_walls_[cw], -1, c, wall_params_[cw * nm + static_cast<std::size_t>(grains_.material(i))],
            wall_history_[cw][static_cast<std::size_t>(i)]);
        }
      }
    }
  }

  /// Tangential history of the pair with persistent ids (a, b) as seen from a (zero if
  /// they do not touch), for tests of history persistence.
  [[nodiscard]] History pair_history(std::uint64_t id_a, std::uint64_t id_b) const {
    if constexpr (Law::enabled) {
      const Index a = grains_.find(id_a), b = grains_.find(id_b);
      if (a < 0 || b < 0 || list_.grains() != grains_.size()) return zero_history();
      const std::int32_t k = list_.find(std::min(a, b), std::max(a, b));
      if (k < 0) return zero_history();
      const History h = history_[static_cast<std::size_t>(k)];
      return a < b ? h : History(-h);
    } else {
      return {};
    }
  }

  /// Bytes of simulation state per grain (store, list, histories, per-entry reactions).
  [[nodiscard]] double bytes_per_grain() const {
    const double n = std::max<double>(1.0, static_cast<double>(grains_.size()));
    const double entries = static_cast<double>(list_.size());
    return static_cast<double>(Grains::bytes_per_grain()) +
           (static_cast<double>(list_.bytes()) + entries * (sizeof(History) + sizeof(Reaction) + 1.0)) / n +
           static_cast<double>(contact_walls_.size()) * sizeof(History) + sizeof(Index);
  }

 private:
  struct Reaction {
    Vec3 force, torque;
  };

  static History zero_history() {
    if constexpr (std::is_same_v<History, Vec3>)
      return Vec3::Zero();
    else
      return History{};
  }

  [[nodiscard]] double skin() const {
    if (settings_.skin > 0.0) return settings_.skin;
    double r_max = 0.0;
    for (Index i = 0; i < grains_.size(); ++i) r_max = std::max(r_max, grains_.radius(i));
    return r_max > 0.0 ? 0.2 * r_max : 1.0;
  }

  [[nodiscard]] double critical_step_for(const std::vector<double>& mm, const std::vector<double>& rr) const {
    double dt = std::numeric_limits<double>::infinity();
    if constexpr (Law::enabled) {
      const std::size_t nm = materials_.size();
      for (std::size_t a = 0; a < nm; ++a) {
        if (!std::isfinite(mm[a])) continue;
        for (std::size_t b = 0; b < nm; ++b) {
          if (!std::isfinite(mm[b])) continue;
          const double m = mm[a] * mm[b] / (mm[a] + mm[b]), r = rr[a] * rr[b] / (rr[a] + rr[b]);
          dt = std::min(dt, law_.critical_step(pair_params_[a * nm + b], m, r));
        }
        for (std::size_t cw = 0; cw < contact_walls_.size(); ++cw)
          dt = std::min(dt, law_.critical_step(wall_params_[cw * nm + a], mm[a], rr[a]));
      }
    }
    return dt;
  }

  void check_time_step(double dt, const std::vector<double>& mm, const std::vector<double>& rr) const {
    const double limit = critical_step_for(mm, rr);
    if (dt > limit)
      regolith::detail::throw_invalid("DEM time step [s]", dt,
                                      "(0, " + regolith::detail::format_value(limit) +
                                          "], the contact law's stability limit for the lightest grains");
  }

  // Brings the bookkeeping up to date with grains appended directly to the store.
  void sync() {
    const Index n = grains_.size();
    const Index tracked = static_cast<Index>(listed_index_.size());
    if (n < tracked)
      throw invalid_argument("regolith: grains were removed from the store directly; use Dem::remove_if");
    if (n == tracked) return;
    auto mm = min_mass_;
    auto rr = min_radius_;
    for (Index i = tracked; i < n; ++i) {
      if (grains_.frozen(i)) continue;
      const auto a = static_cast<std::size_t>(grains_.material(i));
      require(a < materials_.size(), "grain material must index the simulation's materials");
      mm[a] = std::min(mm[a], grains_.mass(i)), rr[a] = std::min(rr[a], grains_.radius(i));
    }
    check_time_step(settings_.time_step, mm, rr);
    min_mass_ = std::move(mm), min_radius_ = std::move(rr);
    listed_index_.resize(static_cast<std::size_t>(n), -1);
    for (auto& h : wall_history_) h.resize(static_cast<std::size_t>(n), zero_history());
    list_dirty_ = true;
    forces_valid_ = false;
  }

  [[nodiscard]] Kinematics kinematics() noexcept {
    return {grains_.x_data(), grains_.v_data(),        grains_.w_data(),          grains_.f_data(),
            grains_.t_data(), grains_.inv_mass_data(), grains_.inv_inertia_data()};
  }

  // Elastic walls mirror, outlets mark (pass A).
  void boundary(Index i, std::vector<std::pair<Index, int>>& leaving) {
    double* x = grains_.x_data() + 3 * i;
    double* v = grains_.v_data() + 3 * i;
    const double r = grains_.radius_data()[i];
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const Wall& wall = walls_[w];
      if (wall.kind == WallKind::contact) continue;
      const Vec3& nrm = wall.normal;
      const double dist =
          (x[0] - wall.point[0]) * nrm[0] + (x[1] - wall.point[1]) * nrm[1] + (x[2] - wall.point[2]) * nrm[2];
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

  void depart(const std::vector<std::vector<std::pair<Index, int>>>& leaving) {
    std::vector<char> gone(static_cast<std::size_t>(grains_.size()), 0);
    for (const auto& l : leaving)
      for (const auto& [i, w] : l) {
        if (gone[static_cast<std::size_t>(i)]) continue;
        gone[static_cast<std::size_t>(i)] = 1;
        departures_.push_back({grains_.id(i), w, time_ + settings_.time_step, grains_.position(i), grains_.velocity(i),
                               grains_.angular_velocity(i), grains_.radius(i), grains_.mass(i),
                               grains_.temperature(i)});
        ++outlet_counts_[static_cast<std::size_t>(w)];
      }
    std::vector<Index> keep;
    for (Index i = 0; i < grains_.size(); ++i)
      if (!gone[static_cast<std::size_t>(i)]) keep.push_back(i);
    reorder(keep);
  }

  // New grain k is old grain new_to_old[k]; every per-grain array follows.
  void reorder(const std::vector<Index>& new_to_old) {
    grains_.permute(new_to_old);
    std::vector<Index> listed(new_to_old.size());
    for (std::size_t k = 0; k < new_to_old.size(); ++k)
      listed[k] = listed_index_[static_cast<std::size_t>(new_to_old[k])];
    listed_index_.swap(listed);
    for (auto& h : wall_history_) {
      std::vector<History> nh(new_to_old.size());
      for (std::size_t k = 0; k < new_to_old.size(); ++k) nh[k] = h[static_cast<std::size_t>(new_to_old[k])];
      h.swap(nh);
    }
    std::apply([&](auto&... fs) { (reorder_force(fs, new_to_old), ...); }, forces_);
    list_dirty_ = true;
  }
  template <class F>
  static void reorder_force(F& f, const std::vector<Index>& new_to_old) {
    if constexpr (Reorderable<F>) f.reorder(std::span<const Index>(new_to_old));
  }

  void rebuild() {
    const Index n = grains_.size();
    // wrap periodic axes
    const Domain& dom = settings_.domain;
    if (dom.any_periodic()) {
      double* x = grains_.x_data();
      for (Index i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d)
          if (dom.periodic[static_cast<std::size_t>(d)]) {
            const double len = dom.hi[d] - dom.lo[d];
            x[3 * i + d] -= len * std::floor((x[3 * i + d] - dom.lo[d]) / len);
          }
    }
    if constexpr (!Law::enabled) {
      listed_index_.assign(static_cast<std::size_t>(n), 0);
      for (Index i = 0; i < n; ++i) listed_index_[static_cast<std::size_t>(i)] = i;
      list_dirty_ = false;
      ++rebuilds_;
      return;
    } else {
      const double s = skin();
      if (settings_.sort_every > 0 && rebuilds_ % settings_.sort_every == 0 && n > 1) {
        double r_max = 0.0;
        for (Index i = 0; i < n; ++i) r_max = std::max(r_max, grains_.radius(i));
        CellGrid grid;
        grid.build(grains_, dom, 2.0 * r_max + s);
        std::vector<Index> order(grid.members().begin(), grid.members().end());
        reorder(order);
      }
      VerletList fresh;
      fresh.build(grains_, dom, s);
      const Index entries = fresh.size();
      std::vector<History> hist(static_cast<std::size_t>(entries));
      std::vector<std::uint8_t> active(static_cast<std::size_t>(entries), 0);
      const bool old_valid = list_.grains() > 0 || list_.size() > 0;
      detail::parallel_chunks(n, [&](Index b, Index e, int) {
        for (Index a = b; a < e; ++a) {
          for (std::int32_t k = fresh.row_begin(a); k < fresh.row_end(a); ++k) {
            const Index c = fresh.partner(k);
            const Index la = listed_index_[static_cast<std::size_t>(a)],
                        lc = listed_index_[static_cast<std::size_t>(c)];
            History h = zero_history();
            std::uint8_t act = 0;
            if (old_valid && la >= 0 && lc >= 0) {
              const std::int32_t ko = list_.find(std::min(la, lc), std::max(la, lc));
              if (ko >= 0) {
                h = la < lc ? history_[static_cast<std::size_t>(ko)] : History(-history_[static_cast<std::size_t>(ko)]);
                act = active_[static_cast<std::size_t>(ko)];
              }
            }
            hist[static_cast<std::size_t>(k)] = h;
            active[static_cast<std::size_t>(k)] = act;
          }
        }
      });
      list_ = std::move(fresh);
      history_.swap(hist);
      active_.swap(active);
      reactions_.assign(static_cast<std::size_t>(entries), Reaction{Vec3::Zero(), Vec3::Zero()});
      for (Index i = 0; i < n; ++i) listed_index_[static_cast<std::size_t>(i)] = i;
      list_dirty_ = false;
      ++rebuilds_;
    }
  }

  [[nodiscard]] Vec3 contact_velocity_wall(Index i, const Vec3& n) const {
    return grains_.velocity(i) - grains_.radius(i) * grains_.angular_velocity(i).cross(n);
  }

  // Contact state of listed pair (i, j); false if they do not touch.
  bool pair_state(Index i, Index j, ContactState& c) const {
    const double* x = grains_.x_data();
    double d[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
    list_.image().apply(d);
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double ri = grains_.radius(i), rj = grains_.radius(j);
    if (r2 >= (ri + rj) * (ri + rj)) return false;
    const double r = std::sqrt(r2);
    c.normal = Vec3(d[0], d[1], d[2]) / r;
    c.overlap = ri + rj - r;
    c.relative_velocity = grains_.velocity(i) - grains_.velocity(j) -
                          (ri * grains_.angular_velocity(i) + rj * grains_.angular_velocity(j)).cross(c.normal);
    c.effective_mass = 1.0 / (grains_.inverse_mass(i) + grains_.inverse_mass(j));
    c.effective_radius = ri * rj / (ri + rj);
    return true;
  }

  struct OverlapFault {
    Index i = -1, j = -1;
    double ratio = 0.0;
  };

  // Pass B. Commit = false evaluates forces without advancing histories (set-up).
  template <bool Commit>
  void compute_forces() {
    const Index n = grains_.size();
    const double dt = Commit ? settings_.time_step : 0.0;
    const double* x = grains_.x_data();
    const double* v = grains_.v_data();
    const double* w = grains_.w_data();
    const double* rad = grains_.radius_data();
    const double* im = grains_.inv_mass_data();
    const int* mat = grains_.material_data();
    double* f = grains_.f_data();
    double* tq = grains_.t_data();
    const std::size_t nm = materials_.size();
    const double frac = settings_.max_overlap_fraction;
    const int nt = max_threads();
    std::vector<OverlapFault> faults(static_cast<std::size_t>(nt));
    [[maybe_unused]] const std::int32_t* offsets = list_.offsets();
    [[maybe_unused]] const std::int32_t* partners = list_.partners();
    [[maybe_unused]] const MinimumImage image = list_.image();
    [[maybe_unused]] const std::int32_t* slots = list_.transpose_slots();
    detail::parallel_chunks(n, [&](Index b, Index e, int t) {
      OverlapFault fault;
      for (Index i = b; i < e; ++i) {
        Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
        std::apply([&](const auto&... fs) { (fs.add_force(grains_, i, fi), ...); }, forces_);
        if constexpr (Law::enabled) {
          const Vec3 xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
          const Vec3 vi(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
          const Vec3 wi(w[3 * i], w[3 * i + 1], w[3 * i + 2]);
          const double ri = rad[i];
          for (std::size_t cw = 0; cw < contact_walls_.size(); ++cw) {
            const Wall& wall = walls_[static_cast<std::size_t>(contact_walls_[cw])];
            History& h = wall_history_[cw][static_cast<std::size_t>(i)];
            const double delta = ri - (xi - wall.point).dot(wall.normal);
            if (delta <= 0.0 || im[i] == 0.0) {
              if constexpr (Commit) h = zero_history();
              continue;
            }
            if (delta > frac * ri && fault.i < 0) fault = {i, -1 - contact_walls_[cw], delta / ri};
            const ContactState c{wall.normal, delta, vi - ri * wi.cross(wall.normal), 1.0 / im[i], ri};
            History trial = h;
            const ContactForce cf = law_.force(wall_params_[cw * nm + static_cast<std::size_t>(mat[i])], c, trial, dt);
            if constexpr (Commit) h = trial;
            fi += cf.force;
            ti -= ri * wall.normal.cross(cf.tangential);
          }
          const Params* row_params = pair_params_.data() + static_cast<std::size_t>(mat[i]) * nm;
          for (std::int32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
            const std::int32_t j = partners[k];
            double d[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
            image.apply(d);
            const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            const double rj = rad[j], rs = ri + rj;
            std::uint8_t& act = active_[static_cast<std::size_t>(k)];
            if (r2 >= rs * rs) {
              if (act) {  // contact ended: clear its history and its reaction once
                act = 0;
                if constexpr (Commit) history_[static_cast<std::size_t>(k)] = zero_history();
                reactions_[static_cast<std::size_t>(slots[k])] = {Vec3::Zero(), Vec3::Zero()};
              }
              continue;
            }
            act = 1;
            const double r = std::sqrt(r2);
            const double inv_r = 1.0 / r;
            ContactState c;
            c.normal = Vec3(d[0] * inv_r, d[1] * inv_r, d[2] * inv_r);
            c.overlap = rs - r;
            if (c.overlap > frac * std::min(ri, rj) && fault.i < 0) fault = {i, j, c.overlap / std::min(ri, rj)};
            const Vec3 wsum = ri * wi + rj * Vec3(w[3 * j], w[3 * j + 1], w[3 * j + 2]);
            c.relative_velocity = vi - Vec3(v[3 * j], v[3 * j + 1], v[3 * j + 2]) - wsum.cross(c.normal);
            c.effective_mass = 1.0 / (im[i] + im[j]);
            c.effective_radius = ri * rj / rs;
            History& h = history_[static_cast<std::size_t>(k)];
            History trial = h;
            const ContactForce cf = law_.force(row_params[mat[j]], c, trial, dt);
            if constexpr (Commit) h = trial;
            const Vec3 nxt = c.normal.cross(cf.tangential);
            fi += cf.force;
            ti -= ri * nxt;
            Reaction& re = reactions_[static_cast<std::size_t>(slots[k])];
            re.force = -cf.force;
            re.torque = -rj * nxt;
          }
        }
        for (int d = 0; d < 3; ++d) f[3 * i + d] = fi[d], tq[3 * i + d] = ti[d];
      }
      faults[static_cast<std::size_t>(t)] = fault;
    });
    for (const auto& fault : faults) {
      if (fault.i < 0) continue;
      std::string msg =
          "regolith: numerical error: overlap beyond max_overlap_fraction = " + regolith::detail::format_value(frac) +
          " at step " + std::to_string(step_) + ": grain " + std::to_string(fault.i) + " (id " +
          std::to_string(grains_.id(fault.i)) + ") and ";
      if (fault.j >= 0)
        msg += "grain " + std::to_string(fault.j) + " (id " + std::to_string(grains_.id(fault.j)) + ")";
      else
        msg += "wall " + std::to_string(-1 - fault.j) +
               (walls_[static_cast<std::size_t>(-1 - fault.j)].name.empty()
                    ? ""
                    : " '" + walls_[static_cast<std::size_t>(-1 - fault.j)].name + "'");
      msg += ", overlap / radius = " + regolith::detail::format_value(fault.ratio);
      throw numerical_error(msg);
    }
  }

  // Pass C: reactions gathered per grain in entry order, then the second half step.
  template <bool Integrate>
  void gather() {
    const Index n = grains_.size();
    double* f = grains_.f_data();
    double* tq = grains_.t_data();
    [[maybe_unused]] const std::int32_t* toff = list_.transpose_offsets();
    const Kinematics kin = kinematics();
    const double dt = settings_.time_step;
    constexpr bool heats = (HeatSource<Forces> || ...);
    [[maybe_unused]] double* temp = grains_.temperature_data();
    detail::parallel_chunks(n, [&](Index b, Index e, int) {
      for (Index j = b; j < e; ++j) {
        if constexpr (Law::enabled) {
          Vec3 fj(f[3 * j], f[3 * j + 1], f[3 * j + 2]), tj(tq[3 * j], tq[3 * j + 1], tq[3 * j + 2]);
          // inactive entries hold zero reactions: sum without branching
          for (std::int32_t m = toff[j]; m < toff[j + 1]; ++m) {
            const Reaction& re = reactions_[static_cast<std::size_t>(m)];  // stored in transposed order
            fj += re.force;
            tj += re.torque;
          }
          for (int d = 0; d < 3; ++d) f[3 * j + d] = fj[d], tq[3 * j + d] = tj[d];
        }
        if constexpr (Integrate) {
          integrator_.after_force(kin, j, dt);
          if constexpr (heats) {
            if (kin.inv_mass[j] != 0.0) {
              double q = 0.0;
              std::apply([&](const auto&... fs) { ((q += heat_of(fs, j)), ...); }, forces_);
              temp[j] +=
                  dt * q * kin.inv_mass[j] / materials_[static_cast<std::size_t>(grains_.material(j))].specific_heat;
            }
          }
        }
      }
    });
  }
  template <class F>
  double heat_of(const F& f, Index j) const noexcept {
    if constexpr (HeatSource<F>)
      return f.heat_rate(grains_, j);
    else
      return 0.0;
  }

  std::vector<Material> materials_;
  DemSettings settings_;
  Law law_;
  Integ integrator_;
  std::tuple<Forces...> forces_;
  Grains grains_;
  std::vector<Params> pair_params_, wall_params_;
  std::vector<double> min_mass_, min_radius_;
  std::vector<Wall> walls_;
  std::vector<int> contact_walls_;
  std::vector<std::vector<History>> wall_history_;
  std::vector<long long> outlet_counts_;
  std::vector<Departure> departures_;
  VerletList list_;
  std::vector<History> history_;
  std::vector<std::uint8_t> active_;
  std::vector<Reaction> reactions_;
  std::vector<Index> listed_index_;
  bool list_dirty_ = true, forces_valid_ = false;
  long long step_ = 0, rebuilds_ = 0;
  double time_ = 0.0;
};

}  // namespace regolith::grain
