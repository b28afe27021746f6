// The stages of the plume-surface scene as data (Bajpai et al. 2024, section II F and J):
// the settings of the gas stages (2 and 4: a DSMC run to a steady near field, then time
// averages) and of the grain stages (3 and 5: grains in a frozen field until release and
// departure balance, then averages), the erosion set-up, the grains' steady-state test
// (ReleaseBalance), the mass ledger, and what each stage reports.
#pragma once

#include <cmath>
#include <deque>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/coupling/coupler.hpp"
#include "regolith/erosion/apollo.hpp"
#include "regolith/erosion/injector.hpp"
#include "regolith/erosion/laws.hpp"
#include "regolith/gas/steady_state.hpp"

namespace regolith::scene {

/// Stages 2 and 4: a DSMC run to a steady state, then time averages.
struct GasStageSettings {
  long long max_steps = 1500;    ///< transient steps at most (then sampled even if not steady)
  long long sample_steps = 300;  ///< time-averaging steps
  int batch_steps = 50;          ///< the samplers' batch length (standard errors)
  gas::SteadyStateSettings steady{.batch_steps = 20, .window_batches = 10, .k_sigma = 3.0};
  double near_field_radius = 10.0;  ///< [m] the molecules within it are watched (Table II's erosion zone)
  void validate() const {
    require_count("GasStageSettings::max_steps", max_steps, 0, 1LL << 40);
    require_count("GasStageSettings::sample_steps", sample_steps, 1, 1LL << 40);
    require_count("GasStageSettings::batch_steps", batch_steps, 1, 1 << 30);
    require_positive("GasStageSettings::near_field_radius [m]", near_field_radius);
  }
};

/// Stages 3 and 5: grains to a steady state in a frozen gas, then averages.
///
/// Steady (the reference's test, its section II J): the mass released and the mass that left
/// the domain over the last `balance_window` agree to `balance_tolerance` of the released
/// mass plus `steady.k_sigma` Poisson standard errors of the two grain counts, and the real
/// grain count and kinetic energy pass the SteadyStateDetector (fed only after `min_time`).
/// The rate balance is what makes the count steady: the count is the time integral of
/// release minus departure, a random walk whose batch means the detector's slope test alone
/// cannot judge.
struct GrainStageSettings {
  double interval = 0.0;           ///< [s] between erosion releases, hand-offs and observations; 0: the gas step
  double max_time = 0.5;           ///< [s] transient at most (then sampled even if not steady)
  double sample_time = 0.1;        ///< [s] averaging window
  double min_time = 0.0;           ///< [s] transient at least (grains need a domain crossing before steady)
  int sample_every = 10;           ///< intervals between grain-phase samples
  int batch_samples = 10;          ///< grain-phase samples per batch (its standard errors)
  double balance_window = 0.5;     ///< [s] over which release and departure are compared
  double balance_tolerance = 0.1;  ///< |released - departed| allowed, as a fraction of released
  gas::SteadyStateSettings steady{.batch_steps = 100, .window_batches = 10, .k_sigma = 3.0};
  void validate() const {
    require_non_negative("GrainStageSettings::interval [s]", interval);
    require_positive("GrainStageSettings::max_time [s]", max_time);
    require_positive("GrainStageSettings::sample_time [s]", sample_time);
    require_non_negative("GrainStageSettings::min_time [s]", min_time);
    require_count("GrainStageSettings::sample_every", sample_every, 1, 1 << 30);
    require_count("GrainStageSettings::batch_samples", batch_samples, 1, 1 << 30);
    require_positive("GrainStageSettings::balance_window [s]", balance_window);
    require_in_range("GrainStageSettings::balance_tolerance", balance_tolerance, 0.0, 1.0);
  }
};

/// The stages as data (Stages::reference(): the defaults above).
struct Stages {
  GasStageSettings plume{};                                         ///< stage 2
  GrainStageSettings grains{};                                      ///< stage 3
  GasStageSettings two_way{.max_steps = 600, .sample_steps = 300};  ///< stage 4 (TwoWay only)
  GrainStageSettings grains_again{};                                ///< stage 5
  [[nodiscard]] static Stages reference() { return {}; }

  /// The plume-surface example's stages at refinement `scale` (cells / scale): the gas
  /// stages' transient budgets grow with the cell count along the jet; the grain stages run
  /// until the grains have crossed the domain (most skim the ground at 15-30 m/s, so the
  /// first leave r = 36 m after ~0.7 s and the departure rate is still 28 % below the release
  /// rate after 2.2 s: docs/plume-surface.md, "Steady state"). `steps_per_2e5` scales the gas
  /// stages to a smaller step (the graded grid's), so that they cover the same flow time.
  [[nodiscard]] static Stages plume_surface(double scale = 1.0, long long steps_per_2e5 = 1) {
    require_in_range("Stages::plume_surface scale", scale, 0.25, 8.0);
    require_count("Stages::plume_surface steps_per_2e5", steps_per_2e5, 1, 1 << 20);
    const long long k = steps_per_2e5;
    const int detector_batch = static_cast<int>(20 * k);
    // The near field is steady when its molecules and ground populations change by at most
    // 0.5 % across the detector's 8 ms window, or by no more than their noise: the loads are
    // then sampled with a drift bias below their ~1-2 % statistical errors.
    const double drift = 0.005;
    Stages st;
    st.plume = {
        .max_steps = static_cast<long long>(1500 * scale) * k,
        .sample_steps = 300 * k,
        .batch_steps = 50,
        .steady = {.batch_steps = detector_batch, .window_batches = 10, .k_sigma = 3.0, .relative_drift = drift}};
    st.two_way = {
        .max_steps = 800 * k,
        .sample_steps = 300 * k,
        .batch_steps = 50,
        .steady = {.batch_steps = detector_batch, .window_batches = 10, .k_sigma = 3.0, .relative_drift = drift}};
    st.grains = {.max_time = 5.0, .sample_time = 0.2, .min_time = 2.0, .sample_every = 25};
    st.grains_again = {.max_time = 1.0, .sample_time = 0.2, .min_time = 0.0, .sample_every = 25};
    if (k > 1) st.grains.interval = st.grains_again.interval = 2e-5;  // the frozen stages keep the uniform interval
    return st;
  }
  /// Multiplies the gas stages' transient step budgets by `gas` and the grain stages' transient
  /// time budgets by `grains` (what to raise when a stage reports it is not steady).
  void scale_budgets(double gas_factor, double grain_factor) {
    require_in_range("Stages::scale_budgets gas_factor", gas_factor, 1e-3, 1e6);
    require_in_range("Stages::scale_budgets grain_factor", grain_factor, 1e-3, 1e6);
    for (GasStageSettings* g : {&plume, &two_way})
      g->max_steps = static_cast<long long>(std::llround(static_cast<double>(g->max_steps) * gas_factor));
    for (GrainStageSettings* g : {&grains, &grains_again}) g->max_time *= grain_factor;
  }
  /// Short stages for a small plume (seconds; the test suite runs them).
  [[nodiscard]] static Stages quick() {
    Stages st;
    st.plume = {.max_steps = 250, .sample_steps = 100, .batch_steps = 25};
    st.two_way = {.max_steps = 60, .sample_steps = 60, .batch_steps = 20};
    st.grains = {.max_time = 0.02, .sample_time = 0.01, .sample_every = 10};
    st.grains_again = {.max_time = 0.01, .sample_time = 0.01, .sample_every = 10};
    return st;
  }
};

/// How the ground erodes: the law (eqs. 23-26), the loads it reads, the sizes and the release.
template <erosion::Law L, erosion::DiameterSampler S = erosion::Monodisperse>
struct Erosion {
  L law{};
  S sizes{};
  erosion::InjectorSettings injector{};  ///< grain density, parcel weight W, 200 K, material, seed
  double load_height = 0.10;             ///< [m] eq. 28's probe height above the ground
  bool wall_shear = false;               ///< the sampled wall shear |tau| instead of eq. 28's stand-in
  double erosion_radius = 10.0;          ///< [m] rings beyond it do not erode (Table II's erosion zone)
  /// Eq. 27 at this hover height [m]: the law's coefficient is chosen after stage 2 so that
  /// the integrated rate equals the Apollo fit (PowerLaw / Viscous); unset: the law as given.
  std::optional<double> calibrate_at_height{};
  erosion::ApolloErosionRate apollo{};
  void validate() const {
    law.validate();
    injector.validate();
    require_non_negative("Erosion::load_height [m]", load_height);
    require_positive("Erosion::erosion_radius [m]", erosion_radius);
    if (calibrate_at_height) require_non_negative("Erosion::calibrate_at_height [m]", *calibrate_at_height);
    apollo.validate();
  }
};

/// Real-mass bookkeeping of the grains (kg and simulated grains; W real grains each).
/// The reference's steady-state test for the grain stages (its section II J): as much mass
/// leaves the domain as erosion releases. Fed the cumulative released and departed mass (real
/// kg) and simulated grain counts once per interval; over the last `window` intervals the two
/// masses must agree to `tolerance` of the released mass plus `k_sigma` Poisson standard
/// errors (the grain counts of both streams, at their mean parcel mass).
class ReleaseBalance {
 public:
  ReleaseBalance(long long window, double tolerance, double k_sigma)
      : window_(window), tolerance_(tolerance), k_sigma_(k_sigma) {
    require_count("ReleaseBalance::window [intervals]", window, 1, 1LL << 40);
    require_in_range("ReleaseBalance::tolerance", tolerance, 0.0, 1.0);
    require_non_negative("ReleaseBalance::k_sigma", k_sigma);
  }
  void add(double released, double departed, long long released_grains, long long departed_grains) {
    tallies_.push_back({released, departed, released_grains, departed_grains});
    if (static_cast<long long>(tallies_.size()) > window_ + 1) tallies_.pop_front();
  }
  /// A whole window has been fed.
  [[nodiscard]] bool full() const noexcept { return static_cast<long long>(tallies_.size()) == window_ + 1; }
  /// Real mass released / departed over the window [kg].
  [[nodiscard]] double released() const noexcept {
    return full() ? tallies_.back().released - tallies_.front().released : 0.0;
  }
  [[nodiscard]] double departed() const noexcept {
    return full() ? tallies_.back().departed - tallies_.front().departed : 0.0;
  }
  /// Simulated grains released plus departed over the window.
  [[nodiscard]] long long grains() const noexcept {
    if (!full()) return 0;
    const Tally &a = tallies_.front(), &b = tallies_.back();
    return (b.released_grains - a.released_grains) + (b.departed_grains - a.departed_grains);
  }
  /// The window's length for intervals of dt [s].
  [[nodiscard]] double duration(double dt) const noexcept { return static_cast<double>(window_) * dt; }
  [[nodiscard]] bool balanced() const noexcept {
    if (!full()) return false;
    const double r = released(), d = departed();
    const auto n = static_cast<double>(grains());
    const double parcel = n > 0 ? (r + d) / n : 0.0;
    return std::abs(r - d) <= tolerance_ * r + k_sigma_ * parcel * std::sqrt(n);
  }

 private:
  struct Tally {
    double released, departed;
    long long released_grains, departed_grains;
  };
  long long window_;
  double tolerance_, k_sigma_;
  std::deque<Tally> tallies_;
};

struct MassLedger {
  double eroded = 0.0;                                                       ///< lifted off the ground by the law [kg]
  double held = 0.0;                                                         ///< eroded, not yet a whole grain [kg]
  double released = 0.0;                                                     ///< released as grains [kg]
  double in_domain = 0.0;                                                    ///< in the Dem now [kg]
  double departed = 0.0;                                                     ///< left through the outlets [kg]
  long long released_grains = 0, in_domain_grains = 0, departed_grains = 0;  ///< simulated grains
  /// released - in_domain - departed [kg]; 0 to round-off.
  [[nodiscard]] double imbalance() const noexcept { return released - in_domain - departed; }
};

/// What a stage did.
struct StageReport {
  int stage = 0;
  bool ran = false;      ///< false: absent (stage 4 without TwoWay) or stage 2 read by resume_plume
  bool steady = false;   ///< the convergence test passed before max_steps / max_time
  bool resumed = false;  ///< read back from a checkpoint (resume_plume: stage 2; resume: every stage saved)
  long long steps = 0;   ///< gas steps (2, 4) or grain intervals (3, 5), transient + sampling
  long long transient_steps = 0;
  double simulated_time = 0.0;  ///< [s] of the stage
  double wall_seconds = 0.0;
  double molecules = 0.0;             ///< simulated molecules at the end (2, 4)
  long long grains = 0;               ///< simulated grains in the domain at the end
  double grain_kinetic_energy = 0.0;  ///< real [J] at the end
  double erosion_rate = 0.0;          ///< the law's total rate over the rings under the stage's loads [kg/s]
  double erosion_coefficient = std::numeric_limits<double>::quiet_NaN();  ///< the law's K (if it has one)
  coupling::CouplingLedger coupling{};                                    ///< the stage's coupler (3, 4, 5)
  /// Stages 3 and 5: real mass released and departed per second over the last balance window
  /// of the transient [kg/s] (equal within the tolerance when steady).
  double release_rate = 0.0, departure_rate = 0.0;
};

/// One row of the scene's convergence history (every `history_every` steps or intervals).
struct HistoryRow {
  int stage = 0;
  double time = 0.0;                  ///< [s] of the clock of the stage's engine (gas in 2 and 4, grains in 3 and 5)
  double molecules = 0.0;             ///< simulated molecules
  double grains = 0.0;                ///< real grains in the domain (W each)
  double grain_kinetic_energy = 0.0;  ///< real [J]
  double departed = 0.0;              ///< real kg departed so far
};

}  // namespace regolith::scene
