// The stages of the plume-surface scene (scene/plume_surface.hpp; Bajpai et al. 2024
// section II F) and what each effect costs: a small H2O plume (exit radius 0.4 m, 1.6 m above
// the ground, 10 cm cells, 3 m radius, ~4e4 simulated molecules), 0.5 mm grains eroded at the
// eq. 27 rate in parcels of W = 250 (~300-600 grains aloft), Table II contacts, lunar gravity.
// Set-up per variant: stage 2 and a short stage 3 (the grains aloft). Timed, per iteration:
//   Stage2GasStep        one plume DSMC step (no grains), for scale;
//   Stage3Interval       20 grain intervals in the frozen field (erosion, FieldCoupler: kicks +
//                        DEM sub-steps at Table III's step, departures) with contacts on/off,
//                        heat on/off, W = 250 or 62.5 (4x the grains: what parcels save);
//   Stage4Step           5 two-way coupled steps (erosion, kicks, DEM, the exact exchange, the
//                        gas step) and the new field; against Stage2GasStep it is the price of
//                        the live two-way coupling.
// Counters: intervals or steps per second and grain-steps per second (CPU time of the calling
// thread; run with OMP_NUM_THREADS=1 for per-core rates). docs/performance.md quotes them.
#include <benchmark/benchmark.h>

#include <cmath>
#include <regolith/coupling.hpp>
#include <regolith/erosion.hpp>
#include <regolith/gas.hpp>
#include <regolith/grain.hpp>
#include <regolith/scene.hpp>

#include "smoke_plume_surface.hpp"

using namespace regolith;

namespace {

// 10 cm cells, 400 molecules per step, DSMC seed 3; the Dem rebuilds its neighbour lists every
// 10 steps and allows overlaps up to max_overlap_fraction = 1.
auto make_gas() { return test::smoke::make_gas(0.1, 400.0, 3); }

template <class Law>
auto make_dem() {
  grain::DemSettings s = test::smoke::dem_settings();
  s.max_overlap_fraction = 1.0;
  s.rebuild_interval = 10;
  return test::smoke::make_dem<Law>(s);
}

template <bool Contacts, bool TwoWay, bool Heat>
auto make_scene(double weight) {
  using Law = std::conditional_t<Contacts, grain::LinearSpringDashpot, grain::NoContact>;
  using H = std::conditional_t<Heat, coupling::WithHeat, coupling::NoHeat>;
  std::conditional_t<TwoWay, coupling::TwoWay<H>, coupling::OneWay<H>> scheme;
  scheme.settings.parcel_weight = weight;
  scheme.settings.kick_every = 0;
  auto sc = scene::PlumeSurface(make_gas(), make_dem<Law>(), scheme,
                                test::smoke::erosion_setup(weight, erosion::InjectorSettings{}.seed));
  sc.run_plume({.max_steps = 150, .sample_steps = 60, .batch_steps = 20});
  sc.run_grains({.max_time = 0.01, .sample_time = 1e-3, .sample_every = 5, .batch_samples = 5});
  return sc;
}

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void Stage2GasStep(benchmark::State& state) {
  auto gas = make_gas();
  for (int i = 0; i < 150; ++i) gas.step();
  double molecules = 0;
  for (auto _ : state) {
    gas.step();
    molecules += static_cast<double>(gas.store().size());
  }
  state.counters["molecules"] = molecules / static_cast<double>(state.iterations());
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

template <bool Contacts, bool Heat>
void Stage3Interval(benchmark::State& state) {
  const double weight = 250.0 / static_cast<double>(state.range(0));
  auto sc = make_scene<Contacts, false, Heat>(weight);
  const scene::GrainStageSettings s{.max_time = 20 * 2e-5, .sample_time = 2e-5, .sample_every = 1, .batch_samples = 1};
  double grain_steps = 0, cpu = 0, grains = 0;
  long long intervals = 0;
  for (auto _ : state) {
    const double c0 = cpu_seconds();
    const long long steps0 = sc.dem().step_count();
    const auto& r = sc.run_grains_again(s);
    cpu += cpu_seconds() - c0;
    grains += static_cast<double>(sc.dem().grains().size());
    grain_steps += static_cast<double>(sc.dem().step_count() - steps0) * static_cast<double>(sc.dem().grains().size());
    intervals += r.steps;
  }
  state.counters["grains"] = grains / static_cast<double>(state.iterations());
  state.counters["intervals_per_cpu_s"] = static_cast<double>(intervals) / cpu;
  state.counters["grain_steps_per_cpu_s"] = grain_steps / cpu;
}

template <bool Contacts, bool Heat>
void Stage4Step(benchmark::State& state) {
  auto sc = make_scene<Contacts, true, Heat>(250.0);
  const scene::GasStageSettings s{.max_steps = 0, .sample_steps = 5, .batch_steps = 5};
  double cpu = 0, molecules = 0;
  long long steps = 0;
  for (auto _ : state) {
    const double c0 = cpu_seconds();
    const auto& r = sc.run_two_way(s);
    cpu += cpu_seconds() - c0;
    steps += r.steps;
    molecules += r.molecules;
  }
  state.counters["grains"] = static_cast<double>(sc.dem().grains().size());
  state.counters["molecules"] = molecules / static_cast<double>(state.iterations());
  state.counters["steps_per_cpu_s"] = static_cast<double>(steps) / cpu;
}

}  // namespace

BENCHMARK(Stage2GasStep)->Unit(benchmark::kMillisecond);
// range(0): 1 -> W = 250, 4 -> W = 62.5 (4x the grains). "Large": not in CI's smoke run (set-up ~seconds).
BENCHMARK(Stage3Interval<true, true>)
    ->Name("Stage3Interval/contacts/heat")
    ->Arg(1)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(Stage3Interval<true, false>)
    ->Name("Large/Stage3Interval/contacts/no_heat")
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(Stage3Interval<false, true>)
    ->Name("Large/Stage3Interval/no_contacts/heat")
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(Stage4Step<true, true>)->Name("Large/Stage4Step/contacts/heat")->Unit(benchmark::kMillisecond);
BENCHMARK(Stage4Step<true, false>)->Name("Large/Stage4Step/contacts/no_heat")->Unit(benchmark::kMillisecond);
