// DSMC collision kernel: accepted collisions per second for 10, 20 and 50 molecules per
// cell, VHS argon (elastic) and VHS nitrogen with Larsen-Borgnakke (rotation + quantum
// vibration). Each iteration runs the NTC collisions of every cell once (no move, no sort).
#include <benchmark/benchmark.h>

#include <regolith/gas.hpp>

using namespace regolith;
using namespace regolith::gas;

namespace {
template <class Exchange>
void collide_kernel(benchmark::State& state, const Species& s, bool internal) {
  const int per_cell = static_cast<int>(state.range(0));
  const int cells = 20;  // 8000 cells
  const double h = 1e-5, n = 7.07043e22;
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(cells * h), {cells, cells, cells});
  const double weight = n * h * h * h / per_cell;
  const double nu = vhs_collision_frequency(s, n, 273.15);
  const Mixture mix(s);
  auto exchange = [&] {
    if constexpr (std::is_same_v<Exchange, NoInternal>)
      return NoInternal{};
    else
      return LarsenBorgnakke(mix);
  }();
  (void)internal;
  Dsmc sim(grid, mix, Vhs(mix), exchange, DsmcSettings{0.2 / nu, weight, 1}, BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n, .temperature = 273.15});
  std::uint64_t collisions = 0;
  for (auto _ : state) {
    sim.collide();
    collisions += sim.last_collisions();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(collisions));
  state.counters["molecules"] = static_cast<double>(sim.store().size());
  state.counters["ns_per_collision"] = benchmark::Counter(static_cast<double>(collisions) * 1e-9,
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_gas_collide_vhs_argon(benchmark::State& state) { collide_kernel<NoInternal>(state, species("Ar"), false); }
void BM_gas_collide_vhs_lb_nitrogen(benchmark::State& state) {
  collide_kernel<LarsenBorgnakke>(state, species("N2"), true);
}
}  // namespace

BENCHMARK(BM_gas_collide_vhs_argon)->Arg(10)->Arg(20)->Arg(50)->UseRealTime();
BENCHMARK(BM_gas_collide_vhs_lb_nitrogen)->Arg(10)->Arg(20)->Arg(50)->UseRealTime();
