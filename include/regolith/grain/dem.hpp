// The DEM simulation (Bajpai et al. 2024 section II B, Fig. 2(b)): the
// orchestration of neighbour search, contact forces (eqs. 1-2), external forces,
// integration, walls and outlets; the time-step guard and insertion.
//
// Dem<ContactLaw, Integrator, Forces...> is a template over policies: a law for every
// grain-grain and grain-wall contact, an integrator, and any number of external forces
// (Gravity, FieldForce for the coupling). The state is split by owner:
//   contact_list.hpp  ContactList<Law>: the Verlet list, per-entry history, images, cross slots
//   pair_kernel.hpp   PairKernel<Law>: the stateless screen and contact kernels of pass B
//   wall_set.hpp      WallSet<Law>: walls, wall histories, outlet counts, departures
//   blocks.hpp        the fixed block partition and its thread ranges
//   diagnostics.hpp   energies, contact counts, the contact visitor (free functions)
//   dem_forces.hpp    pass B below: Dem's force evaluation members, defined after the class
// A step is three fused per-grain passes:
//   A  integrator.before_force, elastic walls, outlets, displacement since the list build
//   B  in fixed blocks of grains (block_size(n), whatever the thread count; thread t takes a
//      contiguous run of blocks, the grains it also integrates in A and C), tile by tile:
//      external forces and wall contacts; the half-list entries of the tile screened
//      and the touching ones compacted; the contact law over them lanes::width at a time
//      (lanes.hpp); the sums on i, and on j when j is in the same block, else into j's
//      slot of the cross-block transpose
//   C  gather of the cross-block reactions in fixed order, then integrator.after_force
//      and the grain heating
// so every sum is taken in an order fixed by the grain order alone: results are bitwise
// identical for any thread count. Within run(n), pass C of a step and pass A of the next
// are one sweep (bitwise the same as single steps). The screen of pass B is AVX2 when the
// compiler targets it (same IEEE operations as the scalar one), and takes each list
// entry's periodic image as fixed at the list build. Grains are sorted by cell (row order) at list builds
// (every sort_every-th): partners then lie a row or a layer of cells ahead, in streams a
// hardware prefetcher follows (a Morton order kept 80% of the pairs inside a block but
// scattered the rest, and was 30% slower at 256k grains).
// Contact history lives per list entry and per (wall, grain) and is carried across list
// rebuilds, sorts, insertion and removal.
#pragma once

#include <algorithm>
#include <array>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/grain/blocks.hpp"
#include "regolith/grain/columns.hpp"
#include "regolith/grain/contact.hpp"
#include "regolith/grain/contact_list.hpp"
#include "regolith/grain/diagnostics.hpp"
#include "regolith/grain/dissipation.hpp"
#include "regolith/grain/forces.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/grain/integrator.hpp"
#include "regolith/grain/lanes.hpp"
#include "regolith/grain/material.hpp"
#include "regolith/grain/neighbor.hpp"
#include "regolith/grain/pair_kernel.hpp"
#include "regolith/grain/wall.hpp"
#include "regolith/grain/wall_set.hpp"

namespace regolith::grain {

struct DemSettings {
  double time_step = 1e-6;             ///< s; must not exceed the contact law's critical step (critical_time_step())
  Domain domain;                       ///< cell-grid box, periodic axes
  double skin = 0.0;                   ///< Verlet skin [m]; 0: 0.2 R_max at the first build
  double max_overlap_fraction = 0.25;  ///< overlap / min(R_i, R_j) beyond which a run fails
  int sort_every = 20;                 ///< sort grains by cell every n-th list rebuild (0: never)
  NeighborSearch neighbor_search = NeighborSearch::automatic;  ///< cell binning (sparse for dilute sprays)
  double rebuild_interval = 0.0;  ///< steps; > 0 (and skin = 0): skin from the speeds, speed_skin()
};

template <ContactLaw Law = LinearSpringDashpot, Integrator Integ = VelocityVerlet, ExternalForce... Forces>
class Dem {
 public:
  using LawType = Law;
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
    require_non_negative("DemSettings::rebuild_interval [steps]", settings_.rebuild_interval);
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
  /// makes the time step unstable, and the grain is not inserted. With a valid list the
  /// grain is listed against the last build (docs/grain.md, "Grains added mid-run"): no
  /// rebuild, and valid forces stay valid (the new grain's own are evaluated at once, their
  /// reactions added to its partners). Otherwise the next step rebuilds the list.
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
    sync();
    const Index i = grains_.add(g, materials_[mi].density);
    const Index pending = contacts_.tracked() - contacts_.listed();
    if (pending >= std::max<Index>(64, contacts_.listed() / 8) || !contacts_.insert_pending(grains_, i)) {
      sync();
      return i;
    }
    if (!g.frozen) min_mass_[mi] = std::min(min_mass_[mi], m), min_radius_[mi] = std::min(min_radius_[mi], g.radius);
    walls_.track(i + 1);
    columns_.resize(i + 1);
    if (forces_valid_) new_grain_forces(i);
    return i;
  }

  /// Adds a wall; returns its index (Departure::wall for outlets).
  int add_wall(const Wall& w) {
    const int index = walls_.add(w, materials_, law_, grains_.size());
    if (w.kind == WallKind::contact) check_time_step(settings_.time_step, min_mass_, min_radius_);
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
  [[nodiscard]] double critical_time_step() const { return critical_step_of(min_mass_, min_radius_); }

  /// Largest stable step once a (not frozen) grain of this radius [m] and material were
  /// inserted: what insert() checks, asked beforehand (e.g. to choose the smallest eroded
  /// size the step allows).
  [[nodiscard]] double critical_step_for(double radius, int material = 0) const {
    require_positive("grain radius [m]", radius);
    require(material >= 0 && static_cast<std::size_t>(material) < materials_.size(),
            "material must index the simulation's materials");
    const auto mi = static_cast<std::size_t>(material);
    auto mm = min_mass_;
    auto rr = min_radius_;
    mm[mi] = std::min(mm[mi], materials_[mi].density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
    rr[mi] = std::min(rr[mi], radius);
    return critical_step_of(mm, rr);
  }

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

  void step() { run(1); }

  /// Runs `steps` steps. Within a run, pass C of one step and pass A of the next are one
  /// sweep over the grains (both are per-grain and touch the same columns); the state
  /// between two calls is the same as after single steps.
  void run(long long steps) {
    if (steps <= 0) return;
    sync();
    if (!forces_valid_) {
      if (contacts_.dirty()) rebuild();
      compute_forces<false>();
      gather<false, false>();
      forces_valid_ = true;
    }
    HalfStep half = first_half();
    for (long long s = 0; s < steps; ++s) {
      finish_first_half(half);
      compute_forces<true>();
      if (s + 1 < steps)
        half = gather<true, true>();
      else
        gather<true, false>();
      ++step_;
      time_ += settings_.time_step;
    }
  }

  // ---- state and diagnostics -------------------------------------------------------------

  [[nodiscard]] const Grains& grains() const noexcept { return grains_; }
  /// Mutable store for setting positions and velocities between steps. Grains appended
  /// here are picked up at the next step (remove grains only through remove_if); moved
  /// grains are caught by the skin check. Call invalidate() after changing positions or
  /// velocities wholesale so that the next step re-evaluates forces first.
  [[nodiscard]] Grains& grains() noexcept { return grains_; }
  /// Forces a force evaluation (at dt = 0, histories kept) before the next step: after
  /// moving grains or changing what the forces depend on, other than by kick().
  void invalidate_forces() noexcept { forces_valid_ = false; }
  /// Forces a list rebuild before the next step's forces (e.g. after moving grains far).
  void invalidate_list() noexcept { contacts_.mark_dirty(); }
  /// Both.
  void invalidate() noexcept {
    invalidate_forces();
    invalidate_list();
  }

  /// Operator-split impulse [N s] and heat [J] per grain, applied between runs (eqs. 6-7
  /// of the coupling, over one gas step): v_i += J_i / m_i, T_i += Q_i / (m_i c_p). Frozen
  /// grains take neither. Either span may be empty (none); else one entry per grain. No
  /// list rebuild, and the stored forces stay valid: they depend on positions (unchanged)
  /// and, through the dashpots and friction, on velocities that velocity Verlet takes
  /// half a step late in every step anyway (the next half kick uses F(x_n, v_{n-1/2}) as
  /// it would without the kick), so the kicked run is the same Verlet scheme and each
  /// grain's momentum changes by exactly J_i (to round-off). Throws numerical_error if a
  /// temperature would not stay positive and finite (nothing is applied then).
  void kick(std::span<const Vec3> impulse, std::span<const double> heat = {}) {
    sync();
    const Index n = grains_.size();
    auto sized = [&](const char* name, std::size_t size) {
      if (size != 0 && size != static_cast<std::size_t>(n))
        regolith::detail::throw_invalid(name, static_cast<double>(size),
                                        "0 or the number of grains, " + std::to_string(n));
    };
    sized("Dem::kick impulse.size()", impulse.size());
    sized("Dem::kick heat.size()", heat.size());
    const double* im = grains_.inv_mass_data();
    if (!heat.empty())
      for (Index i = 0; i < n; ++i) {
        if (im[i] == 0.0) continue;
        const double t = grains_.temperature(i) + heat[static_cast<std::size_t>(i)] * im[i] / specific_heat(i);
        if (!(t > 0.0) || !std::isfinite(t)) fail_numerical("temperature after Dem::kick heat [K]", step_, i, t);
      }
    double* v = grains_.v_data();
    for (Index i = 0; i < n; ++i) {
      if (im[i] == 0.0) continue;
      if (!impulse.empty())
        for (int d = 0; d < 3; ++d) v[3 * i + d] += impulse[static_cast<std::size_t>(i)][d] * im[i];
      if (!heat.empty()) grains_.temperature(i) += heat[static_cast<std::size_t>(i)] * im[i] / specific_heat(i);
    }
  }
  /// The same for one grain: impulse J [N s], heat Q [J].
  void apply_impulse(Index i, const Vec3& impulse, double heat = 0.0) {
    require(i >= 0 && i < grains_.size(), "Dem::apply_impulse: grain index must be in [0, n)");
    const double im = grains_.inverse_mass(i);
    if (im == 0.0) return;
    const double t = grains_.temperature(i) + heat * im / specific_heat(i);
    if (!(t > 0.0) || !std::isfinite(t)) fail_numerical("temperature after Dem::apply_impulse [K]", step_, i, t);
    grains_.set_velocity(i, grains_.velocity(i) + impulse * im);
    grains_.temperature(i) = t;
  }

  // ---- per-grain columns ------------------------------------------------------------------

  /// Adds a named column of T per grain that follows every reorder (cell sorts, departures,
  /// removal); grains inserted later get fill. E.g. a gas-cell index or an id-keyed cache:
  ///   auto h = sim.add_column<double>("cell");  sim.column(h)[i] = ...;
  template <class T>
  ColumnHandle<T> add_column(std::string name, T fill = T{}) {
    sync();
    return columns_.template add<T>(std::move(name), grains_.size(), fill);
  }
  /// The column's values, one per grain in the store's order (valid until the next step,
  /// insert or removal).
  template <class T>
  [[nodiscard]] std::span<T> column(ColumnHandle<T> h) {
    return columns_.get(h);
  }
  template <class T>
  [[nodiscard]] std::span<const T> column(ColumnHandle<T> h) const {
    return columns_.get(h);
  }
  [[nodiscard]] const GrainColumns& columns() const noexcept { return columns_; }
  /// Index of the grain with persistent id, or -1 (O(1), kept through every reorder).
  [[nodiscard]] Index index_of(std::uint64_t id) const noexcept { return grains_.find(id); }

  // ---- dissipation account ----------------------------------------------------------------

  /// Switches the account of energy dissipated in contacts on or off (dissipation.hpp):
  /// per grain, half of each grain-grain contact's loss to each partner and all of a wall
  /// contact's to the grain. Off (the default), pass B runs the kernels compiled without
  /// it. Needs a law with contact_dissipation (LSD, Hertz-Mindlin).
  void set_dissipation_account(bool on) {
    if constexpr (!AccountableLaw<Law>) {
      if (on) throw invalid_argument("regolith: the dissipation account needs a contact law with contact_dissipation");
    } else {
      if (on && !account_) account_ = add_column<double>("dissipated energy [J]", 0.0);
      account_on_ = on;
    }
  }
  [[nodiscard]] bool dissipation_account() const noexcept { return account_on_; }
  /// Energy dissipated per grain since the last reset [J] (empty if the account was never on).
  [[nodiscard]] std::span<const double> dissipated_energy() const {
    return account_ ? columns_.get(*account_) : std::span<const double>();
  }
  /// Sum over the grains [J] (grains that left keep theirs out of it).
  [[nodiscard]] double total_dissipated() const {
    double e = 0.0;
    for (const double d : dissipated_energy()) e += d;
    return e;
  }
  void reset_dissipation() {
    if (account_)
      for (double& d : columns_.get(*account_)) d = 0.0;
  }
  [[nodiscard]] const std::vector<Wall>& walls() const noexcept { return walls_.walls(); }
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
  [[nodiscard]] const VerletList& neighbor_list() const noexcept { return contacts_.list(); }
  [[nodiscard]] long long rebuild_count() const noexcept { return rebuilds_; }

  /// Grains that left through outlets, in order of departure.
  [[nodiscard]] const std::vector<Departure>& departures() const noexcept { return walls_.departures(); }
  /// Hands the departures over (to the ejecta ballistics) and clears them; counts remain.
  std::vector<Departure> take_departures() { return walls_.take_departures(); }
  [[nodiscard]] long long outlet_count(int wall) const { return walls_.outlet_count(wall); }

  /// Translational plus rotational kinetic energy [J] (frozen grains excluded).
  [[nodiscard]] double kinetic_energy() const { return grain::kinetic_energy(*this); }
  /// Elastic energy stored in the contacts (pair and wall) [J].
  [[nodiscard]] double contact_energy() const { return grain::contact_energy(*this); }
  /// Number of touching pairs (grain-wall contacts excluded).
  [[nodiscard]] Index contact_count() const { return grain::contact_count(*this); }
  /// Calls f(i, j, entry, state, params, history) for every touching pair (j >= 0), then
  /// for every grain-wall contact (j = -1 - wall index); see diagnostics.hpp.
  template <class F>
  void for_each_contact(F&& f) const {
    grain::for_each_contact(*this, std::forward<F>(f));
  }

  /// Tangential history of the pair with persistent ids (a, b) as seen from a (zero if
  /// they do not touch), for tests of history persistence.
  [[nodiscard]] History pair_history(std::uint64_t id_a, std::uint64_t id_b) const {
    const Index a = grains_.find(id_a), b = grains_.find(id_b);
    if (a < 0 || b < 0 || contacts_.tracked() != grains_.size() ||
        (contacts_.dirty() && contacts_.listed() != grains_.size()))
      return ContactList<Law>::zero_history();
    return contacts_.history_of(a, b);
  }

  /// Bytes of simulation state per grain (store, list, histories, cross-block reactions).
  [[nodiscard]] double bytes_per_grain() const { return grain::bytes_per_grain(*this); }

  // The parts, read-only (for diagnostics and tools).
  [[nodiscard]] const ContactList<Law>& contact_list() const noexcept { return contacts_; }
  [[nodiscard]] const WallSet<Law>& wall_set() const noexcept { return walls_; }
  /// Contact parameters per material pair (a, b) at [a * materials().size() + b].
  [[nodiscard]] const Params* pair_parameters() const noexcept { return pair_params_.data(); }

 private:
  friend struct CheckpointAccess;
  using Kernel = PairKernel<Law>;
  using Tile = typename Kernel::Tile;

  [[nodiscard]] double specific_heat(Index i) const {
    return materials_[static_cast<std::size_t>(grains_.material(i))].specific_heat;
  }

  // The Verlet skin: the set value, or 0.2 R_max of the grains present. The one place that
  // chooses it (a dilute spray sizes it from the grains' speeds instead, see neighbor.hpp).
  [[nodiscard]] double skin() const {
    if (settings_.skin > 0.0) return settings_.skin;
    const double r_max = max_radius();
    const double s = r_max > 0.0 ? 0.2 * r_max : 1.0;
    return settings_.rebuild_interval > 0.0
               ? speed_skin(max_speed(grains_), settings_.time_step, settings_.rebuild_interval, s)
               : s;
  }

  [[nodiscard]] double max_radius() const {
    const double* r = grains_.radius_data();
    return grains_.size() > 0 ? *std::max_element(r, r + grains_.size()) : 0.0;
  }

  [[nodiscard]] double critical_step_of(const std::vector<double>& mm, const std::vector<double>& rr) const {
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
        for (std::size_t cw = 0; cw < walls_.contact_walls(); ++cw)
          dt = std::min(dt, law_.critical_step(walls_.params(cw, a, nm), mm[a], rr[a]));
      }
    }
    return dt;
  }

  void check_time_step(double dt, const std::vector<double>& mm, const std::vector<double>& rr) const {
    const double limit = critical_step_of(mm, rr);
    if (dt > limit)
      regolith::detail::throw_invalid("DEM time step [s]", dt,
                                      "(0, " + regolith::detail::format_value(limit) +
                                          "], the contact law's critical step (stable, and no energy gain in a normal "
                                          "impact) for the lightest grains");
  }

  // Brings the bookkeeping up to date with grains appended directly to the store.
  void sync() {
    const Index n = grains_.size();
    const Index tracked = contacts_.tracked();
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
    contacts_.track(n);
    walls_.track(n);
    columns_.resize(n);
    contacts_.mark_dirty();
    forces_valid_ = false;
  }
  [[nodiscard]] Kinematics kinematics() noexcept {
    return {grains_.x_data(), grains_.v_data(),        grains_.w_data(),          grains_.f_data(),
            grains_.t_data(), grains_.inv_mass_data(), grains_.inv_inertia_data()};
  }

  // What pass A found, per thread (padded to a cache line): the largest squared
  // displacement since the list build, the first non-finite position, outlet departures.
  struct HalfStep {
    std::vector<double> worst;
    std::vector<Index> bad;
    std::vector<std::vector<std::pair<Index, int>>> leaving;
    explicit HalfStep(int nt)
        : worst(static_cast<std::size_t>(nt) * 8, 0.0),
          bad(static_cast<std::size_t>(nt) * 8, -1),
          leaving(static_cast<std::size_t>(nt)) {}
  };

  // Pass A for one grain: first integrator half, elastic walls and outlets, checks.
  struct FirstHalf {
    Kinematics kin;
    const double* xb;  // positions at the list build
    const double* xp;  // insertion points of the grains inserted since (pending)
    Index listed;      // grains [0, listed) in the list, the rest pending
    double dt;
    bool walls, check_disp;
  };
  [[nodiscard]] FirstHalf first_half_setup() noexcept {
    return {kinematics(),
            contacts_.list().build_positions(),
            contacts_.pending_positions(),
            contacts_.listed(),
            settings_.time_step,
            !walls_.empty(),
            Law::enabled && !contacts_.dirty() && contacts_.tracked() == grains_.size()};
  }
  // Pass A over grains [b, e), one concern per loop (the integrator half, walls, checks)
  // so that every loop keeps its pointers in registers.
  void advance(const FirstHalf& setup, Index b, Index e, double& worst, Index& nan_at,
               std::vector<std::pair<Index, int>>& leaving) {
    const FirstHalf a = setup;
    const Kinematics kin = a.kin;
    for (Index i = b; i < e; ++i) integrator_.before_force(kin, i, a.dt);
    if (a.walls)
      for (Index i = b; i < e; ++i) walls_.boundary(grains_, i, leaving);
    const double* const x = kin.x;
    double sum = 0.0;  // non-finite if any coordinate is
    for (Index i = b; i < e; ++i) sum += x[3 * i] + x[3 * i + 1] + x[3 * i + 2];
    if (!std::isfinite(sum) && nan_at < 0)
      for (Index i = b; i < e && nan_at < 0; ++i)
        if (!std::isfinite(x[3 * i] + x[3 * i + 1] + x[3 * i + 2])) nan_at = i;
    if (a.check_disp) {
      const double* const xb = a.xb;
      double w = worst;
      for (Index i = b, el = std::min(e, a.listed); i < el; ++i) {
        const double s = (x[3 * i] - xb[3 * i]) * (x[3 * i] - xb[3 * i]) +
                         (x[3 * i + 1] - xb[3 * i + 1]) * (x[3 * i + 1] - xb[3 * i + 1]) +
                         (x[3 * i + 2] - xb[3 * i + 2]) * (x[3 * i + 2] - xb[3 * i + 2]);
        w = std::max(w, s);
      }
      // pending grains: displacement since their insertion
      for (Index i = std::max(b, a.listed); i < e; ++i) {
        const double* const p = a.xp + 3 * (i - a.listed);
        double s = 0.0;
        for (int d = 0; d < 3; ++d) s += (x[3 * i + d] - p[d]) * (x[3 * i + d] - p[d]);
        w = std::max(w, s);
      }
      worst = w;
    }
  }
  static constexpr Index sweep_grains = 128;  // grains per sub-sweep of the fused passes

  HalfStep first_half() {
    HalfStep h(max_threads());
    const FirstHalf a = first_half_setup();
    detail::block_chunks(grains_.size(), contacts_.block_grains(), [&](Index b, Index e, int t) {
      const auto slot = static_cast<std::size_t>(t) * 8;
      double w = 0.0;
      Index nan_at = -1;
      for (Index i = b; i < e; i += sweep_grains)
        advance(a, i, std::min(e, i + sweep_grains), w, nan_at, h.leaving[static_cast<std::size_t>(t)]);
      h.worst[slot] = w, h.bad[slot] = nan_at;
    });
    return h;
  }

  // After pass A: fail on a non-finite position, remove departed grains, rebuild the list
  // if some grain moved more than half the skin.
  void finish_first_half(const HalfStep& h) {
    const Kinematics kin = kinematics();
    for (std::size_t t = 0; t < h.leaving.size(); ++t) {
      const Index i = h.bad[t * 8];
      if (i >= 0)
        fail_numerical("non-finite grain position (x + y + z)", step_, i,
                       kin.x[3 * i] + kin.x[3 * i + 1] + kin.x[3 * i + 2]);
    }
    double moved = 0.0;
    bool any_left = false;
    for (std::size_t t = 0; t < h.leaving.size(); ++t) {
      moved = std::max(moved, h.worst[t * 8]);
      any_left = any_left || !h.leaving[t].empty();
    }
    if (any_left) {
      // complete a departing grain's step with the forces at its start (exact for a uniform
      // field such as gravity), so that position, velocity and time belong to one instant
      const auto complete = [&](Index i) { integrator_.after_force(kinematics(), i, settings_.time_step); };
      reorder(walls_.depart(h.leaving, grains_, time_ + settings_.time_step, complete));
    }
    if constexpr (Law::enabled) {
      const double half_skin = 0.5 * contacts_.skin();  // the skin of the last build
      if (contacts_.dirty() || moved > half_skin * half_skin) rebuild();
    } else {
      // No contact list is ever rebuilt without contacts, so its wrap would never run.
      wrap_periodic();
    }
  }

  // New grain k is old grain new_to_old[k]: the one place where every per-grain array
  // follows a permutation (the store, the list's build indices, the wall histories, the
  // Reorderable forces, the registered columns).
  void reorder(const std::vector<Index>& new_to_old) {
    const std::span<const Index> order(new_to_old);
    grains_.permute(order);
    contacts_.reorder(order);
    walls_.reorder(order);
    std::apply([&](auto&... fs) { (reorder_force(fs, order), ...); }, forces_);
    columns_.permute(order);
  }
  template <class F>
  static void reorder_force(F& f, std::span<const Index> new_to_old) {
    if constexpr (Reorderable<F>) f.reorder(new_to_old);
  }

  // Positions back into the box along periodic axes.
  void wrap_periodic() noexcept {
    const Domain& dom = settings_.domain;
    if (!dom.any_periodic()) return;
    const Index n = grains_.size();
    double* x = grains_.x_data();
    for (Index i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d)
        if (dom.periodic[static_cast<std::size_t>(d)]) {
          const double len = dom.hi[d] - dom.lo[d];
          x[3 * i + d] -= len * std::floor((x[3 * i + d] - dom.lo[d]) / len);
        }
  }

  void rebuild() {
    const Index n = grains_.size();
    const Domain& dom = settings_.domain;
    wrap_periodic();
    if constexpr (!Law::enabled) {
      contacts_.rebuild(grains_, dom, 1.0, 0.0);
    } else {
      const double s = skin();
      if (settings_.sort_every > 0 && rebuilds_ % settings_.sort_every == 0 && n > 1) {
        CellGrid grid;
        grid.build(grains_, dom, 2.0 * max_radius() + s, settings_.neighbor_search);
        reorder(std::vector<Index>(grid.members().begin(), grid.members().end()));
      }
      contacts_.rebuild(grains_, dom, s, max_radius(), settings_.neighbor_search);
    }
    ++rebuilds_;
  }

  // Pass B, the force evaluation (dem_forces.hpp): a block of grains, the pairs of grains
  // inserted since the list build, a new grain's forces, the overlap fault, the whole pass.
  template <bool Commit, ImageMode Mode, bool Account>
  OverlapFault force_block(Index blk, Tile& tile);
  template <bool Commit, bool Account>
  void pending_forces(OverlapFault& fault, Index only = -1);
  void new_grain_forces(Index i);
  void throw_fault(const OverlapFault& fault) const;
  template <bool Commit>
  void compute_forces();
  template <bool Commit, bool Account>
  void forces_pass();

  // Pass C: reactions gathered per grain in entry order, then the second half step; with
  // Advance, also pass A of the next step for the same grain (one sweep instead of two).
  template <bool Integrate, bool Advance>
  HalfStep gather() {
    static_assert(Integrate || !Advance);
    const Index n = grains_.size();
    double* f = grains_.f_data();
    double* tq = grains_.t_data();
    [[maybe_unused]] const std::int32_t* toff = contacts_.cross_offsets();
    [[maybe_unused]] const Index listed = contacts_.listed();
    const Kinematics kin = kinematics();
    const double dt = settings_.time_step;
    constexpr bool heats = (HeatSource<Forces> || ...);
    [[maybe_unused]] double* temp = grains_.temperature_data();
    HalfStep h(Advance ? max_threads() : 0);
    [[maybe_unused]] const FirstHalf a = first_half_setup();
    detail::block_chunks(n, contacts_.block_grains(), [&](Index b, Index e, int t) {
      [[maybe_unused]] double w = 0.0;
      [[maybe_unused]] Index nan_at = -1;
      for (Index j0 = b; j0 < e; j0 += sweep_grains) {
        const Index j1 = std::min(e, j0 + sweep_grains);
        if constexpr (Law::enabled) {
          // reactions of pairs from earlier blocks; inactive entries hold zero reactions
          const Reaction* const reac = contacts_.reactions();
          for (Index j = j0, jl = std::min(j1, listed); j < jl; ++j) {
            double fj[3] = {f[3 * j], f[3 * j + 1], f[3 * j + 2]}, tj[3] = {tq[3 * j], tq[3 * j + 1], tq[3 * j + 2]};
            for (std::int32_t m = toff[j]; m < toff[j + 1]; ++m)
              for (int d = 0; d < 3; ++d) fj[d] += reac[m].force[d], tj[d] += reac[m].torque[d];
            for (int d = 0; d < 3; ++d) f[3 * j + d] = fj[d], tq[3 * j + d] = tj[d];
          }
        }
        if constexpr (Integrate) {
          for (Index j = j0; j < j1; ++j) integrator_.after_force(kin, j, dt);
          if constexpr (heats) {
            for (Index j = j0; j < j1; ++j) {
              if (kin.inv_mass[j] == 0.0) continue;
              double q = 0.0;
              std::apply([&](const auto&... fs) { ((q += heat_of(fs, j)), ...); }, forces_);
              temp[j] +=
                  dt * q * kin.inv_mass[j] / materials_[static_cast<std::size_t>(grains_.material(j))].specific_heat;
            }
          }
        }
        if constexpr (Advance) advance(a, j0, j1, w, nan_at, h.leaving[static_cast<std::size_t>(t)]);
      }
      if constexpr (Advance)
        h.worst[static_cast<std::size_t>(t) * 8] = w, h.bad[static_cast<std::size_t>(t) * 8] = nan_at;
    });
    return h;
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
  std::vector<Params> pair_params_;  // material pair (a, b) at [a * nm + b]
  std::vector<double> min_mass_, min_radius_;
  WallSet<Law> walls_;
  ContactList<Law> contacts_;
  std::vector<Tile> tiles_;
  GrainColumns columns_;                         // registered per-grain columns (user, coupling, account)
  std::optional<ColumnHandle<double>> account_;  // the dissipation account's column
  std::vector<double> cross_dis_;                // partners' halves per cross-block entry (account on)
  bool account_on_ = false;
  bool forces_valid_ = false;
  long long step_ = 0, rebuilds_ = 0;
  double time_ = 0.0;
};

}  // namespace regolith::grain

#include "regolith/grain/dem_forces.hpp"  // pass B, the force evaluation: defined after the class
