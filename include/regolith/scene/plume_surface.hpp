// The staged plume-surface scene (Bajpai et al. 2024 section II F, "stages 2-5", and
// section III; Fig. 5's flowchart):
//   stage 2  the plume alone (DSMC) until the molecule count of the erosion zone and the
//            ground populations are steady, then time-averaged: the gas field and the
//            surface loads (eq. 28: the dynamic pressure 10 cm above the ground, or the
//            sampled wall shear);
//   stage 3  grains in the FROZEN stage-2 field (coupling::FieldCoupler, one-way): every
//            interval the erosion law (eqs. 23-26, calibrated to eq. 27 if asked) lifts
//            mass off each ground ring and the injector releases it as grains at rest and
//            200 K (section III C); grains collide (the Dem's contact law, or none) and
//            leave through the domain's outlets, where the hand-off takes them; until the
//            grain count and the grains' kinetic energy are steady ("the number of eroded
//            particles equals the number of particles exiting the domain, and the total
//            kinetic energy ... remains constant"), then averaged;
//   stage 4  the gas again, from where stage 2 ended, with the grains' back-reaction
//            (coupling::Coupler, TwoWay: eqs. 8-13 per cell, exact); grains keep moving and
//            eroding; until the gas is steady again, then averaged: the updated gas field;
//   stage 5  grains again in the frozen stage-4 field, the erosion now driven by its loads.
// A OneWay (or Uncoupled) scheme has no stage 4: the scene skips it and stage 5 reruns
// the grains in the stage-2 field. Absent effects are absent types: erosion::NoErosion,
// grain::NoContact in the Dem, coupling::NoHeat, NoHandOff.
//
// Frames: the plume frame of gas/axisymmetric.hpp and scene/hand_off.hpp (x = height above
// the ground, the ground plane x = ground, the nozzle above it, gas flowing toward -x). The
// grains' Dem must live in the same frame (gravity along -x; the ground a contact or
// elastic wall at x = ground; outlets where the gas leaves: the top plane and the cylinder
// r = r_max).
//
// Bookkeeping (exact, checked by mass_ledger()): eroded = held by the injector + released;
// released = in the domain + departed, in simulated grains (integers) and in kg (to
// round-off). Stage reports carry the numbers a user needs to judge convergence.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/core/progress.hpp"
#include "regolith/core/stage.hpp"
#include "regolith/coupling/coupler.hpp"
#include "regolith/coupling/grain_phase.hpp"
#include "regolith/coupling/schemes.hpp"
#include "regolith/erosion/apollo.hpp"
#include "regolith/erosion/injector.hpp"
#include "regolith/erosion/laws.hpp"
#include "regolith/erosion/surface_loads.hpp"
#include "regolith/gas/checkpoint.hpp"
#include "regolith/gas/gas_field.hpp"
#include "regolith/gas/steady_state.hpp"
#include "regolith/scene/grain_statistics.hpp"
#include "regolith/scene/hand_off.hpp"
#include "regolith/scene/stages.hpp"

namespace regolith::scene {

struct SceneCheckpointAccess;  // scene/checkpoint.hpp

/// The absent hand-off: departing grains are counted (mass ledger) and dropped.
struct NoHandOff {};

/// An output for PlumeSurface::add_output that calls `write(scene)` once, after stage `stage`
/// (2-5; a stage absent from the run, such as stage 4 without TwoWay, still reports and so
/// still triggers it).
template <class Write>
[[nodiscard]] auto at_stage(int stage, Write write) {
  require_count("at_stage stage", stage, 2, 5);
  return [stage, write = std::move(write)](const auto& scene, const StageReport& r) {
    if (r.stage == stage) write(scene);
  };
}

/// What the scene owns for all its parts: the parcel weight W and the frame.
struct SceneSettings {
  double parcel_weight = 1.0;  ///< W: real grains per simulated grain (coupling, injector, ledger, statistics)
  PlumeFrame frame{};          ///< the ground plane x = frame.ground
};

namespace detail {
template <class S>
struct frozen_scheme {
  using type = S;
};
template <class H, class Sp>
struct frozen_scheme<coupling::TwoWay<H, Sp>> {
  using type = coupling::OneWay<H, Sp>;
};
/// The one-way scheme a frozen field can take: TwoWay<H, S> -> OneWay<H, S>, others as they are.
template <class S>
typename frozen_scheme<S>::type frozen_of(const S& s) {
  typename frozen_scheme<S>::type f;
  if constexpr (requires { s.sphere; }) f.sphere = s.sphere;
  f.settings = s.settings;
  f.settings.return_dissipation = false;
  return f;
}
}  // namespace detail

/// The staged scene: a Dsmc on an axisymmetric grid (stage 2 and 4), a Dem in the same frame,
/// a coupling scheme, an erosion set-up and a hand-off, owned by value.
template <class Gas, class D, coupling::CouplingScheme Scheme, erosion::Law L,
          erosion::DiameterSampler S = erosion::Monodisperse, class HandOff = NoHandOff>
class PlumeSurface {
 public:
  using gas_type = Gas;
  using dem_type = D;
  using scheme_type = Scheme;
  static constexpr bool two_way = Scheme::acts_on_gas;
  static constexpr bool erodes = !std::is_same_v<L, erosion::NoErosion>;
  static constexpr bool hands_off = !std::is_same_v<HandOff, NoHandOff>;

  /// Called after every grain interval (stages 3-5) and gas step (stage 4) with the stage number.
  using Observer = std::function<void(const PlumeSurface&, int stage)>;

  /// The scene as the single owner of the parcel weight W: `settings.parcel_weight` is written
  /// into the coupling scheme and the injector (their own W is ignored), so that a grain
  /// stands for the same real grains in the gas, the erosion and the mass ledger.
  PlumeSurface(Gas gas, D dem, Scheme scheme, Erosion<L, S> erosion, HandOff hand_off, const SceneSettings& settings)
      : PlumeSurface(std::move(gas), std::move(dem), with_weight(std::move(scheme), settings),
                     with_weight(std::move(erosion), settings), std::move(hand_off), settings.frame) {}

  PlumeSurface(Gas gas, D dem, Scheme scheme, Erosion<L, S> erosion, HandOff hand_off = {}, PlumeFrame frame = {})
      : gas_(std::move(gas)),
        dem_(std::move(dem)),
        scheme_(std::move(scheme)),
        erosion_(std::move(erosion)),
        hand_off_(std::move(hand_off)),
        ground_(frame) {
    scheme_.settings.validate();
    erosion_.validate();
    require_finite("PlumeFrame::ground [m]", ground_.ground);
    const double w = scheme_.settings.parcel_weight;
    if (w != erosion_.injector.parcel_weight)
      throw invalid_argument(
          "PlumeSurface: the coupling's parcel weight W = " + regolith::detail::format_value(w) +
          " and the injector's W = " + regolith::detail::format_value(erosion_.injector.parcel_weight) +
          " differ; a grain must stand for the same real grains in the gas and in the mass ledger");
    const auto& mats = dem_.materials();
    const auto mi = static_cast<std::size_t>(erosion_.injector.material);
    if (mi >= mats.size())
      throw invalid_argument("PlumeSurface: InjectorSettings::material = " + std::to_string(mi) + " but the Dem has " +
                             std::to_string(mats.size()) + " materials");
    if (std::abs(mats[mi].density - erosion_.injector.grain_density) > 1e-12 * mats[mi].density)
      throw invalid_argument("PlumeSurface: InjectorSettings::grain_density = " +
                             regolith::detail::format_value(erosion_.injector.grain_density) +
                             " kg/m^3 differs from the Dem material's " +
                             regolith::detail::format_value(mats[mi].density) + " kg/m^3");
    if (dem_.grains().size() != 0)
      throw invalid_argument("PlumeSurface: the Dem holds " + std::to_string(dem_.grains().size()) +
                             " grains; the scene's grains all come from the erosion (start with an empty Dem)");
    grain_step_ = dem_.time_step();
    outflow_.emplace(w);
  }

  // ---- the stages ----

  /// Stages 2-5 with their settings (stage 4 only with a TwoWay scheme). The stages already
  /// done (stages_done(): run before, or read back by resume / resume_plume) are skipped.
  /// After each stage, done now or before, `after_stage(report)` is called (stage 4's report
  /// says "absent" without TwoWay; a stage read back has report.resumed): the place to print
  /// it, or to save the scene (save) before the next stage starts.
  template <class AfterStage>
  requires std::invocable<AfterStage&, const StageReport&>
  void run(const Stages& stages, AfterStage&& after_stage) {
    auto after = [&](const StageReport& r) {
      after_stage(r);
      for (const Output& o : outputs_) o(*this, r);
    };
    if (done_ < 2) run_plume(stages.plume);
    after(reports_[0]);
    after(done_ < 3 ? run_grains(stages.grains) : reports_[1]);
    after(done_ < 4 ? run_two_way(stages.two_way) : reports_[2]);
    after(done_ < 5 ? run_grains_again(stages.grains_again) : reports_[3]);
  }

  /// A declared output, as a SPARTA or LAMMPS deck attaches a dump or stats command to a run:
  /// run() calls it with the scene and the stage's report after every stage (after its
  /// after_stage callback), in the order the outputs were added. scene::at_stage(k, write)
  /// makes one that writes once, after stage k.
  using Output = std::function<void(const PlumeSurface&, const StageReport&)>;
  void add_output(Output o) { outputs_.push_back(std::move(o)); }
  void run(const Stages& stages = Stages::reference()) {
    run(stages, [](const StageReport&) {});
  }

  /// Stage 2: the plume alone to a steady near field, then sampled; the gas field, the loads
  /// and the erosion law (calibrated) follow from it.
  const StageReport& run_plume(const GasStageSettings& s = {}) {
    s.validate();
    require(done_ == 0, "PlumeSurface::run_plume: stage 2 has already run (or was resumed)");
    StageReport& r = reports_[0];
    r = StageReport{};
    r.stage = 2;
    gas_stage(s, r, [](PlumeSurface& self) { self.gas_.step(); });
    done_ = 2;
    plume_field_ = gas::GasField::from_sampler(gas_);
    after_gas_field(*plume_field_, r, /*calibrate=*/true);
    return r;
  }

  /// Stage 3: grains in the frozen stage-2 field until steady, then averaged.
  const StageReport& run_grains(const GrainStageSettings& s = {}) {
    require(done_ >= 2, "PlumeSurface::run_grains: stage 2 (run_plume or resume_plume) must come first");
    return grain_stage(3, *plume_field_, s);
  }

  /// Stage 4 (TwoWay): the gas from where stage 2 ended, with the grains' back-reaction,
  /// to a new steady state; its time averages become the field of stage 5 and its loads
  /// drive the erosion from then on. Absent (ran = false) without a TwoWay scheme.
  const StageReport& run_two_way(const GasStageSettings& s = {}) {
    StageReport& r = reports_[2];
    r = StageReport{};
    r.stage = 4;
    if constexpr (!two_way) {
      (void)s;
      if (done_ >= 3) done_ = std::max(done_, 4);
      return r;
    } else {
      s.validate();
      require(done_ >= 3, "PlumeSurface::run_two_way: stage 3 must come first");
      coupling::Coupler coupler(gas_, dem_, scheme_);
      coupler.set_grain_step_bound(grain_step_);
      gas_stage(s, r, [&](PlumeSurface& self) {
        self.erode_and_release(self.gas_.settings().time_step);
        coupler.step();
        self.collect_departures();
        if (self.observer_) self.observer_(self, 4);
      });
      r.coupling = coupler.ledger();
      grain_step_ = coupler.grain_step_bound();
      two_way_field_ = gas::GasField::from_sampler(gas_);
      after_gas_field(*two_way_field_, r, /*calibrate=*/false);
      done_ = std::max(done_, 4);
      return r;
    }
  }

  /// Stage 5: grains again in the frozen field of stage 4 (stage 2's without TwoWay).
  const StageReport& run_grains_again(const GrainStageSettings& s = {}) {
    require(done_ >= 3, "PlumeSurface::run_grains_again: stage 3 must come first");
    if constexpr (two_way)
      require(two_way_field_.has_value(), "PlumeSurface::run_grains_again: stage 4 must come first (TwoWay)");
    return grain_stage(5, two_way_field_ ? *two_way_field_ : *plume_field_, s);
  }

  // ---- save and resume stage 2 (the costly one) ----

  /// Writes the gas after stage 2 (molecules, RNG streams, samplers: gas/checkpoint.hpp).
  void save_plume(const std::filesystem::path& path) const {
    require(done_ == 2, "PlumeSurface::save_plume: call it after stage 2, before stage 3 (save: after any stage)");
    gas::save_checkpoint(gas_, path);
  }
  /// Reads a checkpoint written by save_plume into this scene's gas (same set-up, checked by
  /// the checkpoint's fingerprint) in place of run_plume: the field, the loads and the
  /// calibration are rebuilt from the restored sampler, bitwise as after run_plume.
  const StageReport& resume_plume(const std::filesystem::path& path) {
    require(done_ == 0, "PlumeSurface::resume_plume: stage 2 has already run");
    gas::load_checkpoint(gas_, path);
    StageReport& r = reports_[0];
    r = StageReport{};
    r.stage = 2;
    r.resumed = true;
    r.steps = gas_.step_count();
    r.simulated_time = gas_.time();
    r.molecules = static_cast<double>(gas_.store().size());
    done_ = 2;
    plume_field_ = gas::GasField::from_sampler(gas_);
    after_gas_field(*plume_field_, r, /*calibrate=*/true);
    return r;
  }

  // ---- save and resume after any stage (scene/checkpoint.hpp) ----

  /// Writes the whole scene after stage 2, 3, 4 or 5 to one file: the gas (gas/checkpoint.hpp),
  /// the Dem (grain/checkpoint.hpp), the injector, the stage fields, loads and fluxes, the
  /// calibrated law, the reports, history, departures and ledgers (docs/plume-surface.md,
  /// "Save and resume"). Observers are the caller's and are not saved.
  void save(const std::filesystem::path& path) const;
  /// Reads a file written by save into this scene, built the same way and not run yet (every
  /// part's configuration is checked and a difference named): run() then continues with the
  /// stages after the saved one, bitwise as the run that never stopped. Returns the report of
  /// the last stage saved. Throws invalid_argument naming the file and the problem; the
  /// scene is unchanged then.
  const StageReport& resume(const std::filesystem::path& path);
  /// The last stage done: 0 before stage 2, then 2, 3, 4 (also when absent), 5.
  [[nodiscard]] int stages_done() const noexcept { return done_; }

  // ---- state ----

  void set_observer(Observer o) { observer_ = std::move(o); }
  /// Reports of stages 2, 3, 4, 5 (report(k) for stage k).
  [[nodiscard]] const StageReport& report(int stage) const {
    require_count("stage", stage, 2, 5);
    return reports_[static_cast<std::size_t>(stage - 2)];
  }
  [[nodiscard]] const Gas& gas() const noexcept { return gas_; }
  [[nodiscard]] const D& dem() const noexcept { return dem_; }
  [[nodiscard]] D& dem() noexcept { return dem_; }
  [[nodiscard]] const Scheme& scheme() const noexcept { return scheme_; }
  [[nodiscard]] const Erosion<L, S>& erosion() const noexcept { return erosion_; }
  [[nodiscard]] const HandOff& hand_off() const noexcept { return hand_off_; }
  [[nodiscard]] double parcel_weight() const noexcept { return scheme_.settings.parcel_weight; }
  /// The stage-2 time-averaged field (after run_plume / resume_plume).
  [[nodiscard]] const gas::GasField& plume_field() const {
    require(plume_field_.has_value(), "PlumeSurface: no stage-2 field yet");
    return *plume_field_;
  }
  /// The stage-4 field (TwoWay, after run_two_way).
  [[nodiscard]] const gas::GasField& two_way_field() const {
    require(two_way_field_.has_value(), "PlumeSurface: no stage-4 field (TwoWay only, after run_two_way)");
    return *two_way_field_;
  }
  /// The field the grains saw last (stage 4's once it exists, else stage 2's).
  [[nodiscard]] const gas::GasField& current_field() const { return two_way_field_ ? *two_way_field_ : plume_field(); }
  /// The ground rings (from the gas's ground surface elements) and the erosion injector.
  [[nodiscard]] const erosion::Injector<S>& injector() const {
    require(injector_.has_value(), "PlumeSurface: no injector before stage 2");
    return *injector_;
  }
  /// The loads per ground ring of the last gas field (stage 2, then stage 4) and the erosion
  /// flux [kg/(m^2 s)] they give (0 beyond the erosion radius).
  [[nodiscard]] std::span<const erosion::SurfaceLoad> loads() const noexcept { return loads_; }
  [[nodiscard]] std::span<const double> erosion_flux() const noexcept { return flux_; }
  /// Stage 2's loads and flux (kept for the one- vs two-way comparison).
  [[nodiscard]] std::span<const erosion::SurfaceLoad> plume_loads() const noexcept { return plume_loads_; }
  [[nodiscard]] std::span<const double> plume_erosion_flux() const noexcept { return plume_flux_; }
  /// The erosion law in use (with the calibrated coefficient).
  [[nodiscard]] const L& law() const noexcept { return erosion_.law; }
  /// The grain phase averaged over the sampling window of stage 3 or 5 (on the gas grid).
  [[nodiscard]] const coupling::GrainPhaseSampler& grain_phase(int stage) const {
    require(stage == 3 || stage == 5, "grain_phase: stage must be 3 or 5");
    const auto& p = stage == 3 ? phase3_ : phase5_;
    require(p.has_value(), "grain_phase: stage " + std::to_string(stage) + " has not sampled yet");
    return *p;
  }
  [[nodiscard]] MassLedger mass_ledger() const {
    MassLedger m;
    const double w = parcel_weight();
    if (injector_) {
      m.eroded = injector_->total_eroded();
      m.held = injector_->total_held();
      m.released = injector_->total_released();
      for (const long long k : injector_->released_grains()) m.released_grains += k;
    }
    const auto& g = dem_.grains();
    for (Index i = 0; i < g.size(); ++i) m.in_domain += w * g.mass(i);
    m.in_domain_grains = g.size();
    m.departed = departed_mass_;
    m.departed_grains = departed_grains_;
    return m;
  }
  /// Real momentum carried out through the outlets [N s] (plume frame).
  [[nodiscard]] const Vec3& departed_momentum() const noexcept { return departed_momentum_; }
  /// Real kinetic energy of the grains in the domain [J].
  [[nodiscard]] double grain_kinetic_energy() const { return parcel_weight() * dem_.kinetic_energy(); }
  /// Mass, momentum and energy carried out per outlet (grain_statistics.hpp).
  [[nodiscard]] const OutflowLedger& outflow() const noexcept { return *outflow_; }
  /// Every departure so far (plume frame), in order.
  [[nodiscard]] const std::vector<DepartingGrain>& departures() const noexcept { return departures_; }
  /// The convergence history: a row every history_every() steps (gas stages) or intervals
  /// (grain stages), from each stage's start.
  [[nodiscard]] const std::vector<HistoryRow>& history() const noexcept { return history_; }
  [[nodiscard]] long long history_every() const noexcept { return history_every_; }
  void set_history_every(long long n) { history_every_ = require_count("history_every", n, 1, 1LL << 40); }
  /// Which stage last ran (0 before stage 2).
  [[nodiscard]] int stage() const noexcept { return stage_; }
  /// Where the ground lies (x = ground).
  [[nodiscard]] const PlumeFrame& frame() const noexcept { return ground_; }

 private:
  friend struct SceneCheckpointAccess;
  static Scheme with_weight(Scheme scheme, const SceneSettings& s) {
    require_positive("SceneSettings::parcel_weight (real grains per simulated grain)", s.parcel_weight);
    scheme.settings.parcel_weight = s.parcel_weight;
    return scheme;
  }
  static Erosion<L, S> with_weight(Erosion<L, S> erosion, const SceneSettings& s) {
    erosion.injector.parcel_weight = s.parcel_weight;
    return erosion;
  }

  // A DSMC run to a steady near field, then sampled (stages 2 and 4); `step` advances one
  // gas step (stage 2: the gas alone; stage 4: the coupled step).
  template <class StepF>
  void gas_stage(const GasStageSettings& s, StageReport& r, StepF&& step) {
    const auto t0 = std::chrono::steady_clock::now();
    const double time0 = gas_.time();
    const auto& grid = gas_.grid();
    // The populations of the ground cells at r = 2, 5 and 10 m (inside the grid) and the
    // molecules within the near-field radius.
    std::vector<std::uint32_t> probes;
    for (const double rr : {2.0, 5.0, 10.0}) {
      const auto c = grid.find_cell(Vec3(ground_.ground + 1e-6, rr, 0.0));
      if (c) probes.push_back(*c);
    }
    gas::SteadyStateDetector detector(1 + probes.size(), s.steady);
    std::vector<double> q(1 + probes.size());
    auto near_field = [&] {
      gas::near_field_quantities(gas_, s.near_field_radius, probes, q);
      return std::span<const double>(q);
    };
    // The transient samples nothing: stage 4 would otherwise keep accumulating into stage 2's
    // samplers (the field and loads of stage 2 are already copied out) only for start_sampling
    // to discard the sums. Sampling neither draws random numbers nor moves molecules, so the
    // trajectories are unchanged.
    gas_.stop_sampling();
    gas_.stop_surface_sampling();
    Progress progress(static_cast<double>(s.max_steps + s.sample_steps), "stage " + std::to_string(r.stage), "steps");
    struct Run {
      PlumeSurface& sc;
      const GasStageSettings& s;
      const StageReport& r;
      StepF& step;
      gas::SteadyStateDetector& detector;
      decltype(near_field)& probe;
      Progress& progress;
      long long max_transient_units() const { return s.max_steps; }
      long long sample_units() const { return s.sample_steps; }
      void advance() { step(sc); }
      void watch(long long k) {
        detector.add(probe());
        if (k % sc.history_every_ == 0) sc.record(r.stage, sc.gas_.time());
        progress.update(static_cast<double>(k + 1));
      }
      bool steady() const { return detector.steady(); }
      void start_sampling() {
        sc.gas_.start_sampling(s.batch_steps);
        sc.gas_.start_surface_sampling(s.batch_steps);
      }
      void sample(long long k, long long j) {
        if ((k + j) % sc.history_every_ == 0) sc.record(r.stage, sc.gas_.time());
        progress.update(static_cast<double>(s.max_steps + j + 1));
      }
    } run{*this, s, r, step, detector, near_field, progress};
    const StageRun done = run_stage(run);
    r.steady = done.steady;
    r.transient_steps = done.transient_units;
    progress.finish();
    r.ran = true;
    r.steps = done.units;
    r.simulated_time = gas_.time() - time0;
    r.molecules = static_cast<double>(gas_.store().size());
    r.grains = dem_.grains().size();
    r.grain_kinetic_energy = grain_kinetic_energy();
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stage_ = r.stage;
  }

  void record(int stage, double time) {
    history_.push_back({stage, time, static_cast<double>(gas_.store().size()),
                        parcel_weight() * static_cast<double>(dem_.grains().size()), grain_kinetic_energy(),
                        departed_mass_});
  }

  // The ground rings, the loads of a gas field, the erosion law's calibration (stage 2) and
  // the flux per ring.
  void after_gas_field(const gas::GasField& field, StageReport& r, bool calibrate) {
    const gas::SurfaceSampler& ss = gas_.surface_sampler();
    std::vector<gas::SurfaceSampler::Element> elements;
    std::vector<std::uint32_t> ids;
    for (std::uint32_t e = 0; e < ss.size(); ++e) {
      const auto& el = ss.element(e);
      if (std::abs(std::abs(el.normal[0]) - 1.0) < 1e-12 && el.centre[0] == ground_.ground) {
        elements.push_back(el);
        ids.push_back(e);
      }
    }
    if (elements.empty())
      throw invalid_argument("PlumeSurface: the gas has no sampled ring elements on the ground plane x = " +
                             regolith::detail::format_value(ground_.ground) +
                             " m (BoxWalls::wall(0, Side::lower, T, U, rings))");
    // Rings sorted by radius, and the element of each.
    std::vector<std::size_t> order(elements.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return elements[a].extent.lower[1] < elements[b].extent.lower[1]; });
    std::vector<gas::SurfaceSampler::Element> sorted;
    std::vector<std::uint32_t> sorted_ids;
    for (const std::size_t i : order) {
      sorted.push_back(elements[i]);
      sorted_ids.push_back(ids[i]);
    }
    erosion::GroundRings rings = erosion::rings_from_elements(sorted);
    std::vector<erosion::SurfaceLoad> loads = erosion::loads_above(gas_.grid(), field, sorted, erosion_.load_height);
    if (erosion_.wall_shear) loads = erosion::with_wall_shear(std::move(loads), ss, sorted_ids);
    // Only the erosion zone erodes: rings whose outer radius is within erosion_radius.
    std::vector<double> areas(rings.rings());
    for (std::size_t i = 0; i < rings.rings(); ++i)
      areas[i] = rings.edges[i + 1] <= erosion_.erosion_radius * (1.0 + 1e-12) ? rings.area(i) : 0.0;
    if constexpr (erodes && requires(L l) { l.coefficient; }) {
      if (calibrate && erosion_.calibrate_at_height)
        erosion_.law =
            erosion::calibrate_coefficient(erosion_.law, areas, loads, erosion_.apollo(*erosion_.calibrate_at_height));
    }
    (void)calibrate;
    flux_.assign(rings.rings(), 0.0);
    for (std::size_t i = 0; i < rings.rings(); ++i)
      if (areas[i] > 0.0) flux_[i] = erosion_.law.mass_flux(loads[i]);
    r.erosion_rate = erosion::total_rate(erosion_.law, areas, loads);
    if constexpr (requires(L l) { l.coefficient; }) r.erosion_coefficient = erosion_.law.coefficient;
    loads_ = std::move(loads);
    if (!injector_) {
      injector_.emplace(std::move(rings), erosion_.injector, erosion_.sizes);
      plume_loads_ = loads_;
      plume_flux_ = flux_;
    }
  }

  // Releases this interval's eroded grains into the Dem.
  void erode_and_release(double dt) {
    if constexpr (erodes) {
      for (const erosion::ErodedGrain& g : injector_->erode(flux_, dt)) dem_.insert(g.init);
    } else {
      (void)dt;
    }
  }

  // Departures of the last advance: counted, kept, handed off.
  void collect_departures() {
    std::vector<grain::Departure> gone = dem_.take_departures();
    if (gone.empty()) return;
    outflow_->add(std::span<const grain::Departure>(gone));
    const double w = parcel_weight();
    const std::size_t first = departures_.size();
    for (const grain::Departure& d : gone) {
      departed_mass_ += w * d.mass;
      departed_momentum_ += w * d.mass * d.velocity;
      ++departed_grains_;
      DepartingGrain g;
      g.id = d.id;
      g.position = d.position;
      g.velocity = d.velocity;
      g.time = d.time;
      g.diameter = 2.0 * d.radius;
      g.mass = d.mass;
      g.weight = w;
      departures_.push_back(g);
    }
    if constexpr (hands_off)
      hand_off_.add(std::span<const DepartingGrain>(departures_.data() + first, departures_.size() - first));
  }

  // Stages 3 and 5: grains in a frozen field.
  const StageReport& grain_stage(int stage, const gas::GasField& field, const GrainStageSettings& s) {
    s.validate();
    StageReport& r = reports_[static_cast<std::size_t>(stage - 2)];
    r = StageReport{};
    r.stage = stage;
    const auto t0 = std::chrono::steady_clock::now();
    const double dt = s.interval > 0.0 ? s.interval : gas_.settings().time_step;
    const auto frozen = detail::frozen_of(scheme_);
    coupling::FieldCoupler coupler(field, dem_, frozen);
    coupler.set_grain_step_bound(grain_step_);
    auto& phase = stage == 3 ? phase3_ : phase5_;
    phase.emplace(field, s.batch_samples);
    gas::SteadyStateDetector detector(2, s.steady);
    const double w = parcel_weight();
    const auto max_intervals = static_cast<long long>(std::ceil(s.max_time / dt * (1.0 - 1e-12)));
    const auto min_intervals = static_cast<long long>(std::ceil(s.min_time / dt * (1.0 - 1e-12)));
    const auto sample_intervals = std::max<long long>(1, std::llround(s.sample_time / dt));
    Progress progress(static_cast<double>(max_intervals + sample_intervals), "stage " + std::to_string(stage),
                      "intervals");
    auto interval = [&] {
      erode_and_release(dt);
      coupler.advance(dt);
      collect_departures();
      if (observer_) observer_(*this, stage);
    };
    ReleaseBalance balance(std::max<long long>(1, std::llround(s.balance_window / dt)), s.balance_tolerance,
                           s.steady.k_sigma);
    auto tally = [&] {
      long long released_grains = 0;
      if (injector_)
        for (const long long n : injector_->released_grains()) released_grains += n;
      balance.add(injector_ ? injector_->total_released() : 0.0, departed_mass_, released_grains, departed_grains_);
    };
    tally();
    struct Run {
      PlumeSurface& sc;
      int stage;
      const gas::GasField& field;
      const GrainStageSettings& s;
      long long max_intervals, min_intervals, sample_intervals;
      double w;
      decltype(interval)& one_interval;
      decltype(tally)& count;
      gas::SteadyStateDetector& detector;
      ReleaseBalance& balance;
      std::optional<coupling::GrainPhaseSampler>& phase;
      Progress& progress;
      bool is_steady = false;
      long long max_transient_units() const { return max_intervals; }
      long long sample_units() const { return sample_intervals; }
      void advance() { one_interval(); }
      void watch(long long k) {
        count();
        if (k + 1 >= min_intervals) {
          const double counts[2] = {w * static_cast<double>(sc.dem_.grains().size()), sc.grain_kinetic_energy()};
          detector.add(counts);
        }
        is_steady = balance.balanced() && detector.steady();
        if (k % sc.history_every_ == 0) sc.record(stage, sc.dem_.time());
        progress.update(static_cast<double>(k + 1));
      }
      bool steady() const { return is_steady; }
      void start_sampling() {}
      void sample(long long k, long long j) {
        if ((j + 1) % s.sample_every == 0) phase->sample(field, sc.dem_, w);
        if ((k + j) % sc.history_every_ == 0) sc.record(stage, sc.dem_.time());
        progress.update(static_cast<double>(max_intervals + j + 1));
      }
    } run{*this, stage,    field, s,        max_intervals, min_intervals, sample_intervals,
          w,     interval, tally, detector, balance,       phase,         progress};
    const StageRun done = run_stage(run);
    r.steady = done.steady;
    // The release and departure rates over the last balance window of the transient.
    if (balance.full()) {
      r.release_rate = balance.released() / balance.duration(dt);
      r.departure_rate = balance.departed() / balance.duration(dt);
    }
    r.transient_steps = done.transient_units;
    progress.finish();
    r.ran = true;
    r.steps = done.units;
    r.simulated_time = static_cast<double>(r.steps) * dt;
    r.grains = dem_.grains().size();
    r.grain_kinetic_energy = grain_kinetic_energy();
    r.coupling = coupler.ledger();
    r.erosion_rate = reports_[0].erosion_rate;
    if (two_way_field_) r.erosion_rate = reports_[2].erosion_rate;
    if constexpr (requires(L l) { l.coefficient; }) r.erosion_coefficient = erosion_.law.coefficient;
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    grain_step_ = coupler.grain_step_bound();
    done_ = std::max(done_, stage);
    stage_ = stage;
    return r;
  }

  Gas gas_;
  D dem_;
  Scheme scheme_;
  Erosion<L, S> erosion_;
  HandOff hand_off_;
  PlumeFrame ground_;
  double grain_step_ = 0.0;
  int done_ = 0;  // the last stage done, in the order 2, 3, 4 (absent or not), 5 (0: none)
  int stage_ = 0;
  std::optional<gas::GasField> plume_field_, two_way_field_;
  std::optional<erosion::Injector<S>> injector_;
  std::vector<erosion::SurfaceLoad> loads_, plume_loads_;
  std::vector<double> flux_, plume_flux_;
  std::optional<coupling::GrainPhaseSampler> phase3_, phase5_;
  std::vector<DepartingGrain> departures_;
  double departed_mass_ = 0.0;
  Vec3 departed_momentum_ = Vec3::Zero();
  long long departed_grains_ = 0;
  std::optional<OutflowLedger> outflow_;
  std::vector<HistoryRow> history_;
  long long history_every_ = 50;
  std::array<StageReport, 4> reports_{};
  Observer observer_;
  std::vector<Output> outputs_;
};

}  // namespace regolith::scene

#include "regolith/scene/checkpoint.hpp"  // save and resume: defined after the class
