// The stage-2 case (examples/plume_impingement; Bajpai et al. 2024 II H): water
// vapour from a 1.62 m nozzle exit (1.03e-3 kg/m^3, 553 K, 2779 m/s) 4 m above a diffuse
// 200 K ground, axisymmetric, VHS + Larsen-Borgnakke collisions with the equilibrium limit
// in the dense core, 10 cm cells, dt = 2e-5 s. The set-up runs the flow to a filled state
// (400 steps, 8 ms: the wall jet has crossed the 12 m domain) and times the following
// steps: particle-steps per second, with and without radial weighting (its cost: clone and
// removal work, and the population it moves toward the axis). The graded variant runs the
// same flow on the example's --grid graded (GradedAxisymmetricGrid: 5 cm cells at the
// ground, the exit plane, the axis and the lip, growing by 1.1 to 10 cm axially and 40 cm
// radially, volume weighting, F_N for the same 2500 emissions per step): its O(1) lookups
// on edge tables and per-cell weights in the move. Run with OMP_NUM_THREADS=1/2.
#include <benchmark/benchmark.h>

#include <regolith/gas.hpp>

using namespace regolith;
using namespace regolith::gas;

namespace {
void stage2(benchmark::State& state) {
  const double radius = static_cast<double>(state.range(0));
  const bool weighting = state.range(1) != 0;
  const int warmup = static_cast<int>(state.range(2));
  const Mixture mix(species("H2O"));
  const double m = mix[0].mass, exit_radius = 0.81, cell = 0.1, dt = 2e-5;
  const int nr = static_cast<int>(radius / cell);
  AxisymmetricGrid grid(0.0, 5.0, radius, {50, nr}, weighting, 0.5 * exit_radius / radius);
  const DiskInflow disk(Vec3(4.0, 0, 0), -Vec3::UnitX(), exit_radius,
                        {InflowState{1.03e-3 / m, 553.0, Vec3(-2779.0, 0, 0)}}, m);
  // The example's F_N: 2500 emissions per step at the nozzle's mean weight; unweighted runs
  // use w = 1 everywhere, so F_N is scaled to hold a comparable population.
  const double w_nozzle = weighting ? 2.0 / 3.0 * exit_radius / radius : 1.0;
  const double weight = disk.number_rate() * dt / (2500.0 * w_nozzle) * (weighting ? 1.0 : 2.7);
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{dt, weight, 2026, 10.0}, disk,
           BoxWalls(grid, Diffuse{}).wall(0, Side::lower, 200.0).vacuum(0, Side::upper).vacuum(1, Side::upper));
  sim.reset_sigma_g_max(553.0);
  sim.run(warmup);
  double moved = 0, collisions = 0, equilibrium = 0;
  for (auto _ : state) {
    moved += static_cast<double>(sim.store().size());
    sim.step();
    collisions += static_cast<double>(sim.last_collisions());
    equilibrium += static_cast<double>(sim.last_equilibrium_cells());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(moved));
  const auto it = static_cast<double>(state.iterations());
  state.counters["molecules"] = static_cast<double>(sim.store().size());
  state.counters["collisions_per_step"] = collisions / it;
  state.counters["equilibrium_cells"] = equilibrium / it;
  state.counters["clones_per_step"] = static_cast<double>(sim.weighting_clones()) / (warmup + it);
}

void stage2_graded(benchmark::State& state) {
  const double radius = static_cast<double>(state.range(0));
  const int warmup = static_cast<int>(state.range(1));
  const Mixture mix(species("H2O"));
  const double m = mix[0].mass, exit_radius = 0.81, dt = 2e-5;
  GradedAxisymmetricGrid grid(
      graded_edges(0.0, 5.0, {.fine_size = 0.05, .coarse_size = 0.1, .refine_at = {0.0, 4.0}, .growth = 1.1}),
      graded_edges(0.0, radius,
                   {.fine_size = 0.05, .coarse_size = 0.4, .refine_at = {0.0, exit_radius}, .growth = 1.1}),
      GradedAxisymmetricGrid::Weighting::volume);
  const DiskInflow disk(Vec3(4.0, 0, 0), -Vec3::UnitX(), exit_radius,
                        {InflowState{1.03e-3 / m, 553.0, Vec3(-2779.0, 0, 0)}}, m);
  const double weight = disk.number_rate() * dt * grid.mean_inverse_weight(4.0 - 1e-9, exit_radius) / 2500.0;
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{dt, weight, 2026, 10.0}, disk,
           BoxWalls(grid, Diffuse{}).wall(0, Side::lower, 200.0).vacuum(0, Side::upper).vacuum(1, Side::upper));
  sim.reset_sigma_g_max(553.0);
  sim.run(warmup);
  double moved = 0, collisions = 0, equilibrium = 0;
  for (auto _ : state) {
    moved += static_cast<double>(sim.store().size());
    sim.step();
    collisions += static_cast<double>(sim.last_collisions());
    equilibrium += static_cast<double>(sim.last_equilibrium_cells());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(moved));
  const auto it = static_cast<double>(state.iterations());
  state.counters["cells"] = static_cast<double>(grid.cell_count());
  state.counters["molecules"] = static_cast<double>(sim.store().size());
  state.counters["collisions_per_step"] = collisions / it;
  state.counters["equilibrium_cells"] = equilibrium / it;
  state.counters["clones_per_step"] = static_cast<double>(sim.weighting_clones()) / (warmup + it);
}
}  // namespace

// Small smoke version for CI, then the timed case (radius 12 m, filled domain).
BENCHMARK(stage2)->Name("BM_gas_plume_stage2_step")->Args({4, 1, 40})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(stage2)
    ->Name("BM_gas_plume_stage2_step_Large")
    ->Args({12, 1, 400})
    ->Args({12, 0, 400})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(50)
    ->UseRealTime();
BENCHMARK(stage2_graded)
    ->Name("BM_gas_plume_stage2_graded_step")
    ->Args({4, 40})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(stage2_graded)
    ->Name("BM_gas_plume_stage2_graded_step_Large")
    ->Args({12, 400})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(50)
    ->UseRealTime();
