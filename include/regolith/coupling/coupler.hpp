// The coupled DSMC-DEM step (Bajpai et al. 2024 sections II C and II F, Fig. 5):
// eqs. 4-7 kick the grains with the drag and heat of a sphere in free-molecular flow
// (eqs. 18-22 as corrected in docs/physics-notes.md A), eqs. 8-13 give the gas the grains'
// back-reaction per cell (cell_source.hpp, exact for many grains, mixtures, weights), and
// eq. 10's grain-grain dissipation optionally goes to the gas too.
//
// One coupled step (Coupler::step) of a live Dsmc and a Dem:
//   1. advance_grains: the DEM is sub-cycled, k = ceil(dt_gas / dt_dem) steps of
//      dt_gas / k (dt_dem: the grain step the Dem had when the coupler was built, the
//      stability bound of Table III's rule; or CouplingSettings::sub_steps). Before each
//      sub-step (or every kick_every-th) every grain reads the gas state of the cell that contains it through a
//      GasView (instantaneous moments by default, DsmcView: the reference updates the
//      properties every time step, section II D), gets J = F dt_sub and Q dt_sub from
//      sphere_exchange and is kicked with Dem::kick (operator split, exact momentum); the
//      kick is recorded into that cell's CellSource (cell frame, parcel weight W). A grain
//      outside the gas (cell_of -> nullopt) or in a cell without gas feels nothing and is
//      counted. The gas does not change during the sub-steps, so each cell's state is
//      read once per coupled step.
//   2. exchange (TwoWay): apply_cell_sources; what a cell could not take stays pending in
//      the coupler and is offered again at the next exchange.
//   3. the gas steps (Dsmc::step), which leaves the store sorted for the next step's view.
// Forces are computed per grain in parallel (OpenMP) into per-grain arrays and summed into
// the cells serially in grain order: bitwise identical results for any thread count.
//
// FieldCoupler: grains in a frozen gas (stage 3: any GasView, e.g. a GasField), advanced by
// a time span with a kick before every DEM step; one-way only (a TwoWay scheme does not
// compile: a frozen field cannot take a back-reaction).
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/coupling/cell_source.hpp"
#include "regolith/coupling/free_molecular.hpp"
#include "regolith/coupling/schemes.hpp"
#include "regolith/gas/gas_view.hpp"

namespace regolith::coupling {

/// Running account of a coupler (real quantities: parcel weights included).
struct CouplingLedger {
  Vec3 impulse_to_grains = Vec3::Zero();  ///< sum W J, 3D frame [N s]
  double work_on_grains = 0.0;            ///< sum W (J.v + |J|^2 / 2m): their kinetic-energy gain [J]
  double heat_to_grains = 0.0;            ///< sum W Q [J]
  double dissipation_to_gas = 0.0;        ///< eq. 10: contact dissipation booked into cells [J]
  double dissipation_lost = 0.0;          ///< contact dissipation of grains outside the gas [J]
  Vec3 impulse_to_gas = Vec3::Zero();     ///< applied by the exchanges, cell frames summed [N s]
  double energy_to_gas = 0.0;             ///< applied by the exchanges, bulk + thermal [J]
  Vec3 pending_impulse = Vec3::Zero();    ///< still owed to the gas after the last exchange [N s]
  double pending_energy = 0.0;            ///< still owed to the gas after the last exchange [J]
  std::uint32_t pending_cells = 0;        ///< cells that kept part of their source at the last exchange
  double min_phi = 1.0;                   ///< smallest thermal scaling of the last exchange
  std::uint64_t kicks = 0;                ///< grain kicks from the gas (grains x sub-steps in a gas cell)
  std::uint64_t outside = 0;              ///< grain sub-steps outside the gas (no force)
  std::uint64_t in_empty_cells = 0;       ///< grain sub-steps in a cell without gas (no molecules, T = 0)
  long long steps = 0;                    ///< coupled steps (Coupler) or advances (FieldCoupler)
  int sub_steps = 0;                      ///< DEM steps of the last coupled step
};

namespace detail {

/// Per-grain and per-cell scratch of the grain kick, kept between steps (no allocation
/// in a steady run).
struct KickWorkspace {
  std::vector<std::int64_t> cell;  // gas cell per grain; -1 outside, -2 frozen grain
  std::vector<Vec3> impulse, impulse_cell, velocity_cell;
  std::vector<double> heat, work;    // Q and J.v + |J|^2/2m per grain [J]
  std::vector<std::uint8_t> in_gas;  // the grain was kicked
  std::vector<LocalGas> gas;         // per cell, valid where stamp == epoch
  std::vector<std::uint8_t> usable;
  std::vector<std::uint64_t> stamp;
  std::vector<std::uint32_t> todo;
  std::uint64_t epoch = 0;
};

// Below these the loops run serially: a parallel region costs more than the work (on a
// 2-core machine with oversubscribed cores, milliseconds; the grain engine's threshold is the same).
inline constexpr std::int64_t parallel_grains = 2048;
inline constexpr std::int64_t parallel_cells = 512;

// The frame maps of a view at one grain: on a live view of an axisymmetric grid the azimuth
// is computed once per grain and reused by the three rotations (gas::rotate_into_meridian,
// as gas::to_meridian_frame does; the azimuth from sqrt instead of hypot, so the same up to
// round-off); otherwise the view's own maps.
template <class View>
constexpr bool meridian_view() {
  if constexpr (requires(const View& v) { v.grid(); })
    return gas::detail::is_axisymmetric_grid<std::remove_cvref_t<decltype(std::declval<const View&>().grid())>>();
  else
    return false;
}
template <class View, bool Meridian = meridian_view<View>()>
struct GrainFrame {
  const View& view;
  const Vec3& point;
  [[nodiscard]] Vec3 to(const Vec3& v) const { return view.to_cell_frame(point, v); }
  [[nodiscard]] Vec3 from(const Vec3& v) const { return view.from_cell_frame(point, v); }
};
template <class View>
struct GrainFrame<View, true> {
  gas::Azimuth a;
  // r = sqrt(y^2 + z^2), not std::hypot (its correct rounding cost ~20 ns a call, a fifth
  // of a kick); grain positions are far from overflow. On the axis: the identity (1, 0).
  GrainFrame(const View&, const Vec3& point) {
    const double r = std::sqrt(point[1] * point[1] + point[2] * point[2]);
    if (r > 0.0) a = {point[1] / r, point[2] / r};
  }
  [[nodiscard]] Vec3 to(const Vec3& v) const {
    double vy = v[1], vz = v[2];
    gas::rotate_into_meridian(a.cos, a.sin, vy, vz);
    return {v[0], vy, vz};
  }
  [[nodiscard]] Vec3 from(const Vec3& v) const {
    double vy = v[1], vz = v[2];
    gas::rotate_into_meridian(a.cos, -a.sin, vy, vz);
    return {v[0], vy, vz};
  }
};

template <class Scheme, gas::GasView View, class D>
void kick_grains(const Scheme& scheme, const View& view, D& dem, double dt, std::span<CellSource> sources,
                 CouplingLedger& ledger, KickWorkspace& ws) {
  const auto& grains = std::as_const(dem).grains();
  const std::int64_t n = grains.size();
  const auto un = static_cast<std::size_t>(n);
  ws.cell.resize(un);
  ws.impulse.resize(un);
  ws.heat.resize(un);
  ws.work.resize(un);
  ws.in_gas.resize(un);
  if constexpr (Scheme::acts_on_gas) {
    ws.impulse_cell.resize(un);
    ws.velocity_cell.resize(un);
  }
  const std::uint32_t nc = view.cell_count();
  if (ws.stamp.size() != nc) {
    ws.stamp.assign(nc, 0);
    ws.gas.assign(nc, LocalGas{});
    ws.usable.assign(nc, 0);
  }
  const double* x = grains.x_data();
  const double* v = grains.v_data();
  const double* im = grains.inv_mass_data();
  // Cells of the grains, and the list of cells newly holding a grain (serial: a lookup is
  // a few ns, less than a parallel region costs, far less on oversubscribed cores).
  ws.todo.clear();
  for (std::int64_t i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (im[i] == 0.0) {
      ws.cell[ui] = -2;
      continue;
    }
    const auto c = view.cell_of(Vec3(x[3 * i], x[3 * i + 1], x[3 * i + 2]));
    if (!c) {
      ws.cell[ui] = -1;
      continue;
    }
    ws.cell[ui] = static_cast<std::int64_t>(*c);
    if (ws.stamp[*c] != ws.epoch) {
      ws.stamp[*c] = ws.epoch;
      ws.todo.push_back(*c);
    }
  }
  const auto ntodo = static_cast<std::int64_t>(ws.todo.size());
  std::int64_t bad_cell = ntodo;  // a view that throws (e.g. no sampling batch yet): rethrown below
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 16) reduction(min : bad_cell) if (ntodo > parallel_cells)
#endif
  for (std::int64_t t = 0; t < ntodo; ++t) {
    const std::uint32_t c = ws.todo[static_cast<std::size_t>(t)];
    try {
      const gas::CellState s = view.state(c);
      ws.usable[c] = !s.empty() && s.number_density > 0.0 && s.temperature > 0.0 && s.molecular_mass > 0.0;
      ws.gas[c] = LocalGas{s.number_density, s.temperature, s.molecular_mass, s.velocity, s.internal_dof};
    } catch (...) {
      bad_cell = std::min(bad_cell, t);
    }
  }
  if (bad_cell < ntodo) {
    for (std::int64_t t = 0; t < ntodo; ++t) ws.stamp[ws.todo[static_cast<std::size_t>(t)]] = 0;  // not read
    (void)view.state(ws.todo[static_cast<std::size_t>(bad_cell)]);  // throws its error, serially
  }
  // Force and heat per grain (independent; a bad input is rethrown below, outside the region).
  const double alpha = scheme.settings.accommodation;
  const double* radius = grains.radius_data();
  const double* mass = grains.mass_data();
  const auto exchange_of = [&](std::int64_t i, const auto& frame, const Vec3& vi) {
    LocalGas g = ws.gas[static_cast<std::size_t>(ws.cell[static_cast<std::size_t>(i)])];
    g.velocity = frame.from(g.velocity);
    return sphere_exchange(scheme.sphere, g, SphereState{radius[i], vi, grains.temperature(static_cast<Index>(i))},
                           alpha);
  };
  std::uint64_t kicks = 0, outside = 0, empty = 0;
  std::int64_t bad = n;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) reduction(+ : kicks, outside, empty) reduction(min : bad) if (n > parallel_grains)
#endif
  for (std::int64_t i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const std::int64_t c = ws.cell[ui];
    ws.impulse[ui] = Vec3::Zero();
    ws.heat[ui] = 0.0;
    ws.work[ui] = 0.0;
    ws.in_gas[ui] = 0;
    if (c == -2) continue;
    if (c < 0) {
      ++outside;
      continue;
    }
    if (!ws.usable[static_cast<std::size_t>(c)]) {
      ++empty;
      continue;
    }
    const Vec3 xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    const Vec3 vi(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    const GrainFrame<View> frame{view, xi};
    try {
      const SphereExchange ex = exchange_of(i, frame, vi);
      const Vec3 j = ex.force * dt;
      ws.impulse[ui] = j;
      ws.work[ui] = j.dot(vi) + 0.5 * j.squaredNorm() / mass[i];
      if constexpr (Scheme::heat) ws.heat[ui] = ex.heat_rate * dt;
      if constexpr (Scheme::acts_on_gas) {
        ws.impulse_cell[ui] = frame.to(j);
        ws.velocity_cell[ui] = frame.to(vi);
      }
      ws.in_gas[ui] = 1;
      ++kicks;
    } catch (...) {
      bad = std::min(bad, i);
    }
  }
  if (bad < n) {  // throws the first bad grain's error, serially
    const Vec3 xb(x[3 * bad], x[3 * bad + 1], x[3 * bad + 2]), vb(v[3 * bad], v[3 * bad + 1], v[3 * bad + 2]);
    (void)exchange_of(bad, GrainFrame<View>{view, xb}, vb);
  }
  if constexpr (Scheme::heat)
    dem.kick(ws.impulse, ws.heat);
  else
    dem.kick(ws.impulse);
  // Serial, in grain order: the ledger and the cells' sources.
  const double w = scheme.settings.parcel_weight;
  for (std::size_t i = 0; i < un; ++i) {
    if (!ws.in_gas[i]) continue;
    ledger.impulse_to_grains += w * ws.impulse[i];
    ledger.work_on_grains += w * ws.work[i];
    ledger.heat_to_grains += w * ws.heat[i];
    if constexpr (Scheme::acts_on_gas)
      sources[static_cast<std::size_t>(ws.cell[i])].add_kick(ws.impulse_cell[i], ws.velocity_cell[i], mass[i],
                                                             ws.heat[i], w);
  }
  (void)sources;
  ledger.kicks += kicks;
  ledger.outside += outside;
  ledger.in_empty_cells += empty;
}

/// Eq. 10: the energy the contacts dissipated in the last DEM step goes into the gas cell of
/// each grain (grain_energy -= W dE: the grains lost it); the account is then reset.
template <gas::GasView View, class D>
void return_dissipation(const View& view, D& dem, double w, std::span<CellSource> sources, CouplingLedger& ledger) {
  const auto dissipated = std::as_const(dem).dissipated_energy();
  const auto& grains = std::as_const(dem).grains();
  for (std::size_t i = 0; i < dissipated.size(); ++i) {
    const double d = dissipated[i];
    if (d == 0.0) continue;
    const auto c = view.cell_of(grains.position(static_cast<Index>(i)));
    if (c) {
      sources[*c].grain_energy -= w * d;
      ledger.dissipation_to_gas += w * d;
    } else {
      ledger.dissipation_lost += w * d;
    }
  }
  dem.reset_dissipation();
}

inline int kick_interval(int kick_every, int sub_steps) noexcept {
  return kick_every > 0 ? std::min(kick_every, sub_steps) : sub_steps;
}

inline int sub_steps_for(double span, double bound, int fixed) {
  if (fixed > 0) return fixed;
  const double r = span / bound;
  // A ratio that is an integer up to round-off (2e-6 / 5e-7 = 4.000000000000001) takes that integer.
  const double k = std::ceil(r * (1.0 - 1e-12));
  if (!(k <= static_cast<double>(1 << 20)))
    throw invalid_argument("coupled step: dt_gas / dt_dem = " + std::to_string(r) +
                           " needs more than 2^20 DEM sub-steps per gas step");
  return std::max(1, static_cast<int>(k));
}

}  // namespace detail

/// A live Dsmc and a Dem coupled by a scheme. Keeps references: both must outlive it. The
/// grains read the gas through View (DsmcView: instantaneous cell moments; DsmcMeanView:
/// the sampler's time averages).
template <class Gas, class D, CouplingScheme Scheme, gas::GasView View = gas::DsmcView<Gas>>
class Coupler {
 public:
  using scheme_type = Scheme;
  using view_type = View;

  /// The Dem's current time step is taken as the grain step bound (Table III's rule).
  Coupler(Gas& gas, D& dem, Scheme scheme)
      : gas_(&gas), dem_(&dem), scheme_(std::move(scheme)), view_(gas), dt_bound_(dem.time_step()) {
    scheme_.settings.validate();
    if (scheme_.settings.return_dissipation) {
      require(Scheme::acts_on_gas,
              "CouplingSettings::return_dissipation needs a TwoWay scheme (the dissipated energy goes into the gas)");
      require(dem.dissipation_account(),
              "CouplingSettings::return_dissipation needs the Dem's dissipation account "
              "(Dem::set_dissipation_account(true))");
    }
    if constexpr (Scheme::acts_on_gas) sources_.assign(gas.cell_count(), CellSource{});
  }

  /// One coupled step: advance_grains(), exchange(), advance_gas().
  void step() {
    advance_grains();
    exchange();
    advance_gas();
    ++ledger_.steps;
  }
  void run(long long steps) {
    for (long long s = 0; s < steps; ++s) step();
  }
  /// steps coupled steps, observer(*this) after each (it may read or adjust the state).
  template <class Observer>
  requires std::invocable<Observer&, Coupler&>
  void run(long long steps, Observer&& observer) {
    for (long long s = 0; s < steps; ++s) {
      step();
      observer(*this);
    }
  }

  // ---- the phases of a step (step() calls them in this order) ----

  /// The DEM sub-cycled over one gas step, the grains kicked by the gas before each
  /// sub-step and the kicks recorded into the cells' sources (TwoWay).
  void advance_grains() {
    const int k = sub_steps();
    const double dt = gas_->settings().time_step / k;
    if (dem_->time_step() != dt) dem_->set_time_step(dt);
    ledger_.sub_steps = k;
    if constexpr (!Scheme::acts_on_grains) {
      dem_->run(k);
    } else {
      ++work_.epoch;  // the gas is unchanged during the sub-steps: each cell is read once
      const int every = detail::kick_interval(scheme_.settings.kick_every, k);
      for (int s = 0; s < k; s += every) {
        const int span = std::min(every, k - s);
        detail::kick_grains(scheme_, view_, *dem_, dt * span, std::span<CellSource>(sources_), ledger_, work_);
        dem_->run(span);
        if constexpr (Scheme::acts_on_gas)
          if (scheme_.settings.return_dissipation)
            detail::return_dissipation(view_, *dem_, scheme_.settings.parcel_weight, std::span<CellSource>(sources_),
                                       ledger_);
      }
    }
  }
  /// TwoWay: the accumulated sources (and what was pending) into the gas, per cell; the
  /// rest stays pending. The others: nothing (empty totals).
  ExchangeTotals exchange() {
    if constexpr (!Scheme::acts_on_gas) {
      return {};
    } else {
      const ExchangeTotals t = apply_cell_sources(*gas_, std::span<CellSource>(sources_), scheme_.settings.limits);
      ledger_.impulse_to_gas += t.impulse;
      ledger_.energy_to_gas += t.energy;
      ledger_.pending_impulse = t.pending_impulse;
      ledger_.pending_energy = t.pending_energy;
      ledger_.pending_cells = t.pending_cells;
      ledger_.min_phi = t.min_phi;
      return t;
    }
  }
  /// One gas step (the store is sorted after it, as the next step's view needs).
  void advance_gas() { gas_->step(); }

  // ---- state ----

  /// DEM steps per gas step: CouplingSettings::sub_steps, or ceil(dt_gas / dt_dem bound).
  [[nodiscard]] int sub_steps() const {
    return detail::sub_steps_for(gas_->settings().time_step, dt_bound_, scheme_.settings.sub_steps);
  }
  /// The grain step bound [s] (the Dem's step at construction).
  [[nodiscard]] double grain_step_bound() const noexcept { return dt_bound_; }
  /// Changes the bound (e.g. after inserting smaller grains); checked against the Dem's
  /// critical step at the next sub-step.
  void set_grain_step_bound(double dt) { dt_bound_ = require_positive("grain time step bound [s]", dt); }
  [[nodiscard]] const CouplingLedger& ledger() const noexcept { return ledger_; }
  /// Per cell, what is still owed to the gas (TwoWay; after exchange() only pending
  /// remainders, between advance_grains() and exchange() also this step's kicks).
  [[nodiscard]] std::span<const CellSource> sources() const noexcept { return sources_; }
  /// Sum of sources(): what the gas is owed [N s, cell frames summed] and [J].
  [[nodiscard]] CellSource owed() const noexcept {
    CellSource t;
    for (const auto& s : sources_) t += s;
    return t;
  }
  [[nodiscard]] const Scheme& scheme() const noexcept { return scheme_; }
  [[nodiscard]] Scheme& scheme() noexcept { return scheme_; }
  [[nodiscard]] const View& view() const noexcept { return view_; }
  [[nodiscard]] Gas& gas() noexcept { return *gas_; }
  [[nodiscard]] D& dem() noexcept { return *dem_; }
  [[nodiscard]] const Gas& gas() const noexcept { return *gas_; }
  [[nodiscard]] const D& dem() const noexcept { return *dem_; }
  /// The gas's simulated time [s].
  [[nodiscard]] double time() const noexcept { return gas_->time(); }

 private:
  Gas* gas_;
  D* dem_;
  Scheme scheme_;
  View view_;
  double dt_bound_;
  std::vector<CellSource> sources_;  // TwoWay: one per cell, pending carried over
  CouplingLedger ledger_;
  detail::KickWorkspace work_;
};

template <class Gas, class D, CouplingScheme Scheme>
Coupler(Gas&, D&, Scheme) -> Coupler<Gas, D, Scheme>;

/// Grains in a frozen gas (any GasView: a GasField, a uniform stream): no gas update.
/// One-way only. Keeps references: the view and the Dem must outlive it.
template <gas::GasView View, class D, CouplingScheme Scheme>
class FieldCoupler {
  static_assert(!Scheme::acts_on_gas,
                "a frozen gas field cannot take the grains' back-reaction: use OneWay (or Coupler with a live Dsmc)");

 public:
  /// The Dem's current time step is the grain step bound.
  FieldCoupler(const View& field, D& dem, Scheme scheme)
      : view_(&field), dem_(&dem), scheme_(std::move(scheme)), dt_bound_(dem.time_step()) {
    scheme_.settings.validate();
    require(!scheme_.settings.return_dissipation,
            "CouplingSettings::return_dissipation needs a live gas (TwoWay Coupler), not a frozen field");
  }
  /// Advances the grains by time_span [s]: k = ceil(time_span / dt_bound) DEM steps of
  /// time_span / k (or CouplingSettings::sub_steps), each preceded by the gas's kick.
  void advance(double time_span) {
    if (!(time_span > 0.0) || !std::isfinite(time_span))
      regolith::detail::throw_invalid("FieldCoupler::advance time_span [s]", time_span, "> 0, finite");
    const int k = detail::sub_steps_for(time_span, dt_bound_, scheme_.settings.sub_steps);
    const double dt = time_span / k;
    if (dem_->time_step() != dt) dem_->set_time_step(dt);
    ledger_.sub_steps = k;
    if constexpr (!Scheme::acts_on_grains) {
      dem_->run(k);
    } else {
      ++work_.epoch;  // a frozen view may be changed by its owner between advances
      const int every = detail::kick_interval(scheme_.settings.kick_every, k);
      for (int s = 0; s < k; s += every) {
        const int span = std::min(every, k - s);
        detail::kick_grains(scheme_, *view_, *dem_, dt * span, std::span<CellSource>(), ledger_, work_);
        dem_->run(span);
      }
    }
    ++ledger_.steps;
  }
  /// n advances of time_span each, observer(*this) after each.
  template <class Observer>
  requires std::invocable<Observer&, FieldCoupler&>
  void run(long long n, double time_span, Observer&& observer) {
    for (long long s = 0; s < n; ++s) {
      advance(time_span);
      observer(*this);
    }
  }
  [[nodiscard]] const CouplingLedger& ledger() const noexcept { return ledger_; }
  [[nodiscard]] double grain_step_bound() const noexcept { return dt_bound_; }
  void set_grain_step_bound(double dt) { dt_bound_ = require_positive("grain time step bound [s]", dt); }
  [[nodiscard]] const Scheme& scheme() const noexcept { return scheme_; }
  [[nodiscard]] const View& view() const noexcept { return *view_; }
  [[nodiscard]] D& dem() noexcept { return *dem_; }
  [[nodiscard]] const D& dem() const noexcept { return *dem_; }

 private:
  const View* view_;
  D* dem_;
  Scheme scheme_;
  double dt_bound_;
  CouplingLedger ledger_;
  detail::KickWorkspace work_;
};

}  // namespace regolith::coupling
