// DSMC move and sort: molecule moves per second (argon, specular box, 10 per cell), and
// the streaming bound of a move (x += v dt over the same arrays, no boundaries, no cells).
#include <benchmark/benchmark.h>

#include <regolith/gas.hpp>

using namespace regolith;
using namespace regolith::gas;

namespace {
// SPARTA's bench argon: VSS d = 4.11e-10 m, omega = 0.81, T_ref = 273.15 K, alpha = 1.4.
Species sparta_argon() {
  Species ar = species("Ar");
  ar.mass = 6.63e-26;
  ar.vss_diameter = 4.11e-10;
  ar.diameter = 4.11e-10;
  ar.omega = 0.81;
  ar.t_ref = 273.15;
  ar.vss_alpha = 1.4;
  return ar;
}
auto argon_box(std::array<int, 3> cells) {
  const double h = 1e-5;
  CartesianGrid3 grid(Vec3::Zero(), Vec3(cells[0] * h, cells[1] * h, cells[2] * h), cells);
  const Mixture mix(sparta_argon());
  Dsmc sim(grid, mix, Vss(mix), NoInternal{}, DsmcSettings{7e-9, 7.07043e6, 12345},
           BoxBoundary::all(grid, Face::specular));
  sim.load(GasState{.number_density = 7.07043e22, .temperature = 273.15});
  return sim;
}
std::array<int, 3> cells_of(benchmark::State& state) {
  return {static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), static_cast<int>(state.range(2))};
}

void BM_gas_move(benchmark::State& state) {
  auto sim = argon_box(cells_of(state));
  for (auto _ : state) sim.move();
  state.SetItemsProcessed(state.iterations() * sim.store().size());
}
void BM_gas_move_sort(benchmark::State& state) {
  auto sim = argon_box(cells_of(state));
  for (auto _ : state) {
    sim.move();
    sim.sort();
  }
  state.SetItemsProcessed(state.iterations() * sim.store().size());
}
// The memory-bandwidth reference: stream positions and velocities once (48 B read, 24 B written).
void BM_gas_streaming_bound(benchmark::State& state) {
  const Index n = state.range(0);
  Array3X x = Array3X::Random(3, n), v = Array3X::Random(3, n);
  const double dt = 1e-9;
  for (auto _ : state) {
    double* px = x.data();
    const double* pv = v.data();
    const long long m = 3 * n;
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
    for (long long i = 0; i < m; ++i) px[i] += pv[i] * dt;
    benchmark::DoNotOptimize(px);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}
}  // namespace

BENCHMARK(BM_gas_move)->Args({20, 20, 10})->UseRealTime();
BENCHMARK(BM_gas_move_sort)->Args({20, 20, 10})->UseRealTime();
BENCHMARK(BM_gas_move)->Name("BM_gas_move_Large")->Args({40, 50, 50})->Args({100, 100, 50})->UseRealTime();
BENCHMARK(BM_gas_move_sort)->Name("BM_gas_move_sort_Large")->Args({40, 50, 50})->Args({100, 100, 50})->UseRealTime();
BENCHMARK(BM_gas_streaming_bound)->Arg(20000)->UseRealTime();
BENCHMARK(BM_gas_streaming_bound)->Name("BM_gas_streaming_bound_Large")->Arg(1000000)->Arg(5000000)->UseRealTime();
