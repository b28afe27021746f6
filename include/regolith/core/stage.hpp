// Run to a steady state, then sample: the one driver behind every stage of a staged run
// (the plume-surface scene's gas and grain stages, gas::run_to_steady_state, the plume
// examples). A stage is advanced one unit (a gas step, a grain interval) at a time while its
// convergence test has not passed and its transient budget lasts; then it starts sampling and
// is advanced a fixed number of units more. The test is judged after each transient unit, so
// a stage that is steady from the start (an empty budget) samples at once.
//
// The stage decides what a unit is, what "steady" means (gas/steady_state.hpp's slope test,
// the grains' release-departure balance, ...) and what it records; the driver only owns the
// order, so that every stage counts its units the same way.
#pragma once

#include <concepts>

namespace regolith {

/// What the driver needs of a stage. `watch(k)` follows transient unit k (0-based; feed the
/// convergence test there), `sample(k, j)` follows sampling unit j after k transient units.
template <class S>
concept Stage = requires(S& s, const S& cs, long long k) {
  { cs.max_transient_units() } -> std::convertible_to<long long>;
  { cs.sample_units() } -> std::convertible_to<long long>;
  s.advance();
  s.watch(k);
  { cs.steady() } -> std::convertible_to<bool>;
  s.start_sampling();
  s.sample(k, k);
};

/// How a driven stage went.
struct StageRun {
  bool steady = false;            ///< the test passed within the transient budget
  long long transient_units = 0;  ///< units run before sampling
  long long units = 0;            ///< transient + sampling units
};

/// Advances `stage` until steady (at most max_transient_units()), then samples it for
/// sample_units() units.
template <Stage S>
StageRun run_stage(S& stage) {
  StageRun r;
  const long long budget = stage.max_transient_units();
  long long k = 0;
  for (; k < budget && !stage.steady(); ++k) {
    stage.advance();
    stage.watch(k);
  }
  r.steady = stage.steady();
  r.transient_units = k;
  stage.start_sampling();
  const long long samples = stage.sample_units();
  for (long long j = 0; j < samples; ++j) {
    stage.advance();
    stage.sample(k, j);
  }
  r.units = k + samples;
  return r;
}

}  // namespace regolith
