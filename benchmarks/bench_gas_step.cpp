// Whole DSMC steps on SPARTA's bench problems (bench/in.collide and bench/in.free): VSS
// argon at 273.15 K, n = 7.07043e22 m^-3, F_N = 7.07043e6, cubic 10 um cells, 10 per cell,
// specular box; 30 unsorting steps at 7e-8 s, then timed steps at 7e-9 s. 1 M molecules on
// 40 x 50 x 50 cells and 5 M on 100 x 100 x 50; a 20 k box (20 x 20 x 10) for the CI smoke
// run. Plus a 1 M N2 box with Larsen-Borgnakke. Rates are particle-steps per second.
#include <benchmark/benchmark.h>

#include <regolith/gas.hpp>

using namespace regolith;
using namespace regolith::gas;

namespace {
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
template <class Model>
void argon_box(benchmark::State& state) {
  const std::array<int, 3> cells{static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                 static_cast<int>(state.range(2))};
  const double h = 1e-5;
  CartesianGrid3 grid(Vec3::Zero(), Vec3(cells[0] * h, cells[1] * h, cells[2] * h), cells);
  const Mixture mix(sparta_argon());
  Dsmc sim(grid, mix, Model(mix), NoInternal{}, DsmcSettings{7e-8, 7.07043e6, 12345},
           BoxBoundary::all(grid, Face::specular));
  sim.load(GasState{.number_density = 7.07043e22, .temperature = 273.15});
  // SPARTA's 30 unsorting steps: long moves that scatter the molecules over the box.
  for (int k = 0; k < 30; ++k) {
    sim.move();
    sim.sort();
  }
  sim.set_time_step(7e-9);
  std::uint64_t collisions = 0;
  for (auto _ : state) {
    sim.step();  // the collisionless box (NoCollisions) only moves: it has nothing to sort for
    collisions += sim.last_collisions();
  }
  state.SetItemsProcessed(state.iterations() * sim.store().size());
  state.counters["molecules"] = static_cast<double>(sim.store().size());
  state.counters["collisions_per_step"] = static_cast<double>(collisions) / static_cast<double>(state.iterations());
  state.counters["bytes_per_molecule"] = sim.bytes_per_molecule();
}
void BM_gas_step_collide_argon(benchmark::State& state) { argon_box<Vss>(state); }
void BM_gas_step_free_argon(benchmark::State& state) { argon_box<NoCollisions>(state); }

void BM_gas_step_nitrogen_lb(benchmark::State& state) {
  const int c = static_cast<int>(state.range(0));
  const double h = 1e-5, n = 7.07043e22;
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(c * h), {c, c, c});
  const Mixture mix(species("N2"));
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{7e-9, n * h * h * h / 10.0, 7},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n, .temperature = 300.0});
  std::uint64_t collisions = 0;
  for (auto _ : state) {
    sim.step();
    collisions += sim.last_collisions();
  }
  state.SetItemsProcessed(state.iterations() * sim.store().size());
  state.counters["molecules"] = static_cast<double>(sim.store().size());
  state.counters["collisions_per_step"] = static_cast<double>(collisions) / static_cast<double>(state.iterations());
  state.counters["bytes_per_molecule"] = sim.bytes_per_molecule();
}
}  // namespace

BENCHMARK(BM_gas_step_collide_argon)->Args({20, 20, 10})->UseRealTime();
BENCHMARK(BM_gas_step_free_argon)->Args({20, 20, 10})->UseRealTime();
BENCHMARK(BM_gas_step_collide_argon)
    ->Name("BM_gas_step_collide_argon_Large")
    ->Args({40, 50, 50})
    ->Args({100, 100, 50})
    ->UseRealTime();
BENCHMARK(BM_gas_step_free_argon)
    ->Name("BM_gas_step_free_argon_Large")
    ->Args({40, 50, 50})
    ->Args({100, 100, 50})
    ->UseRealTime();
BENCHMARK(BM_gas_step_nitrogen_lb)->Arg(12)->UseRealTime();
BENCHMARK(BM_gas_step_nitrogen_lb)->Name("BM_gas_step_nitrogen_lb_Large")->Arg(46)->UseRealTime();
