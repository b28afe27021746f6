// One coupled DSMC-DEM step (coupling/coupler.hpp) at a stage-4-like scale
// (Bajpai et al. 2024 section II F, stage 4): an axisymmetric, radially weighted
// plume-like grid (x = axis 0-5 m, r <= 4 m, 50 x 40 = 2000 cells, 10 cm cells) holding
// ~1e5 simulated water-vapour molecules (VHS + Larsen-Borgnakke, a 300 K gas drifting at
// 1000 m/s along the axis, diffuse walls) and 1e4 grains of 50-100 um diameter in a layer
// above the ground (x = 0.05-0.5 m, r <= 3 m), dilute, in free flight (NoContact: in the
// stage-4 spray contacts are rare; bench_grain_spray times the contact search). The gas
// step is 2e-5 s (the plume's), the grain step bound 5e-6 s: 4 DEM sub-steps per step.
// Variants, each one coupled step per iteration:
//   bare        gas.step() + dem.run(4), no coupler
//   Uncoupled   the coupler with nothing exchanged (must equal bare within noise)
//   OneWay      drag only / drag + heat
//   TwoWay      drag only / drag + heat, closed forms; drag + heat with TabulatedSphere
// Counters: ms per step split into the grain phase (DEM + kicks), the exchange and the gas
// step (CPU time of the thread: run with OMP_NUM_THREADS=1 for per-core rates); grain
// kicks per CPU second of the grain phase.
#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>
#include <numbers>
#include <regolith/coupling.hpp>
#include <regolith/gas.hpp>
#include <regolith/grain.hpp>

using namespace regolith;

namespace {
constexpr double dt_gas = 2e-5;

auto make_gas() {
  using namespace regolith::gas;
  const Mixture mix(species("H2O"));
  AxisymmetricGrid grid(0.0, 5.0, 4.0, {50, 40}, /*radial_weighting=*/true);
  // F_N for ~1e5 simulated molecules (measured count in the counters).
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{dt_gas, 5e17, 2026}, BoxWalls(grid, Diffuse{}));
  sim.load(GasState{.number_density = 1e20, .temperature = 300.0, .drift = Vec3(1000.0, 0.0, 0.0)});
  return sim;
}

using SprayDem = grain::Dem<grain::NoContact, grain::VelocityVerlet>;

SprayDem make_grains(int count, int sub_steps) {
  grain::DemSettings s;
  s.time_step = dt_gas / sub_steps;
  s.domain.lo = Vec3(0.0, -4.0, -4.0);
  s.domain.hi = Vec3(5.0, 4.0, 4.0);
  SprayDem dem({grain::Material::lunar_regolith()}, s);
  for (int i = 0; i < count; ++i) {
    Rng rng(7, 0, static_cast<std::uint32_t>(i));
    grain::GrainInit g;
    const double r = 3.0 * std::sqrt(rng.uniform()), phi = 2.0 * std::numbers::pi * rng.uniform();
    g.position = Vec3(0.05 + 0.45 * rng.uniform(), r * std::cos(phi), r * std::sin(phi));
    g.velocity = Vec3(rng.uniform() * 20.0, rng.uniform() - 0.5, rng.uniform() - 0.5);
    g.radius = 25e-6 * (1.0 + rng.uniform());
    dem.insert(g);
  }
  return dem;
}

// The phases are timed in CPU time of the calling thread (all the work with
// OMP_NUM_THREADS=1): on a busy machine the wall clock counts other processes' work too.
struct Clock {
  using time_point = double;
  static double now() noexcept {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
};
double seconds(double a, double b) { return b - a; }

void bare(benchmark::State& state) {
  auto gas_owner = make_gas();
  auto dem_owner = make_grains(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  auto* gas = &gas_owner;
  auto* dem = &dem_owner;
  double t_grain = 0, t_gas = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    dem->run(state.range(1));
    const auto t1 = Clock::now();
    gas->step();
    const auto t2 = Clock::now();
    t_grain += seconds(t0, t1), t_gas += seconds(t1, t2);
  }
  const auto it = static_cast<double>(state.iterations());
  state.counters["molecules"] = static_cast<double>(gas->store().size());
  state.counters["grains"] = static_cast<double>(dem->grains().size());
  state.counters["ms_grains"] = 1e3 * t_grain / it;
  state.counters["ms_exchange"] = 0.0;
  state.counters["ms_gas"] = 1e3 * t_gas / it;
  state.counters["ms_total"] = 1e3 * (t_grain + t_gas) / it;
}

template <class Scheme>
void coupled(benchmark::State& state) {
  auto gas_owner = make_gas();
  auto dem_owner = make_grains(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  auto* gas = &gas_owner;
  auto* dem = &dem_owner;
  Scheme scheme{};
  scheme.settings.kick_every = static_cast<int>(state.range(2));
  coupling::Coupler c(*gas, *dem, scheme);
  double t_grain = 0, t_exchange = 0, t_gas = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    c.advance_grains();
    const auto t1 = Clock::now();
    c.exchange();
    const auto t2 = Clock::now();
    c.advance_gas();
    const auto t3 = Clock::now();
    t_grain += seconds(t0, t1), t_exchange += seconds(t1, t2), t_gas += seconds(t2, t3);
  }
  const auto it = static_cast<double>(state.iterations());
  state.counters["molecules"] = static_cast<double>(gas->store().size());
  state.counters["grains"] = static_cast<double>(dem->grains().size());
  state.counters["ms_grains"] = 1e3 * t_grain / it;
  state.counters["ms_exchange"] = 1e3 * t_exchange / it;
  state.counters["ms_gas"] = 1e3 * t_gas / it;
  state.counters["ms_total"] = 1e3 * (t_grain + t_exchange + t_gas) / it;
  state.counters["kicks_per_s"] = static_cast<double>(c.ledger().kicks) / t_grain;
  state.counters["outside"] = static_cast<double>(c.ledger().outside);
  state.counters["pending_cells"] = c.ledger().pending_cells;
}

using coupling::NoHeat;
using coupling::TabulatedSphere;
using coupling::WithHeat;
}  // namespace

// Small smoke versions for CI (1000 grains), then the timed stage-4-like case (1e4 grains).
// Args: grains, DEM sub-steps per gas step, kick_every (1: a kick before every sub-step).
#define REGOLITH_COUPLING_BENCH(fn, name)       \
  BENCHMARK(fn)                                 \
      ->Name("BM_coupling_step_" name)          \
      ->Args({1000, 4, 1})                      \
      ->Unit(benchmark::kMillisecond)           \
      ->Iterations(2)                           \
      ->UseRealTime();                          \
  BENCHMARK(fn)                                 \
      ->Name("BM_coupling_step_" name "_Large") \
      ->Args({10000, 4, 1})                     \
      ->Unit(benchmark::kMillisecond)           \
      ->Iterations(20)                          \
      ->UseRealTime()

REGOLITH_COUPLING_BENCH(bare, "bare");
REGOLITH_COUPLING_BENCH(coupled<coupling::Uncoupled>, "Uncoupled");
REGOLITH_COUPLING_BENCH((coupled<coupling::OneWay<NoHeat>>), "OneWay");
REGOLITH_COUPLING_BENCH((coupled<coupling::OneWay<WithHeat>>), "OneWay_heat");
REGOLITH_COUPLING_BENCH((coupled<coupling::TwoWay<NoHeat>>), "TwoWay");
REGOLITH_COUPLING_BENCH((coupled<coupling::TwoWay<WithHeat>>), "TwoWay_heat");
REGOLITH_COUPLING_BENCH((coupled<coupling::TwoWay<WithHeat, TabulatedSphere>>), "TwoWay_heat_table");

// Table III's step for 100 um grains (6.68e-8 s) in the 2e-5 s gas step: k = 300 sub-steps,
// kicked before every sub-step or once per gas step (kick_every = 0, the reference's eq. 6).
BENCHMARK(bare)
    ->Name("BM_coupling_step_bare_k300_Large")
    ->Args({10000, 300, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(4)
    ->UseRealTime();
BENCHMARK(coupled<coupling::TwoWay<WithHeat, TabulatedSphere>>)
    ->Name("BM_coupling_step_TwoWay_heat_table_k300_Large")
    ->Args({10000, 300, 1})
    ->Args({10000, 300, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(4)
    ->UseRealTime();
