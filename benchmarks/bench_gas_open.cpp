// Open flows: whole collisionless DSMC steps of a scaled stage-2 plume (water vapour from a
// 1.62 m nozzle exit, 1.03e-3 kg/m^3, 553 K, 2779 m/s, 4 m above a diffuse 200 K ground;
// Bajpai et al. 2024 II H) on an axisymmetric grid, with and without radial
// weighting, and a Cartesian box between diffuse plates against the same box with specular
// faces (the cost of the wall machinery). Rates are particle-steps per second.
#include <benchmark/benchmark.h>

#include <regolith/gas.hpp>

using namespace regolith;
using namespace regolith::gas;

namespace {
void plume(benchmark::State& state) {
  const bool weighting = state.range(1) != 0;
  const double molecules = static_cast<double>(state.range(0));
  const Mixture mix(species("H2O"));
  const double m = mix[0].mass, rho = 1.03e-3, u = 2779.0, radius = 0.81;
  AxisymmetricGrid grid(0.0, 6.0, 12.0, {60, 120}, weighting);
  DiskInflow disk(Vec3(4.0, 0, 0), -Vec3::UnitX(), radius, {InflowState{rho / m, 553.0, Vec3(-u, 0, 0)}}, m);
  const double dt = 2e-5;
  // Roughly `molecules` in the domain at steady state (residence ~ 150 steps).
  // Radial weighting puts ~7x more molecules near the axis for the same F_N: scale F_N so
  // both variants hold about the same number and the rates compare the per-molecule cost.
  const double weight = disk.number_rate() * dt * 150.0 / molecules * (weighting ? 6.8 : 1.0) * 4.0;
  Dsmc sim(grid, mix, NoCollisions(mix), LarsenBorgnakke(mix), DsmcSettings{dt, weight, 7}, disk,
           BoxWalls(grid, Diffuse{}).wall(0, Side::lower, 200.0).vacuum(0, Side::upper).vacuum(1, Side::upper));
  sim.run(200);
  double moved = 0;
  for (auto _ : state) {
    moved += static_cast<double>(sim.store().size());
    sim.step();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(moved));
  state.counters["molecules"] = static_cast<double>(sim.store().size());
}

template <class W>
void plates(benchmark::State& state, bool walls) {
  const Mixture mix(species("Ar"));
  CartesianGrid3 grid(Vec3::Zero(), Vec3(1.0, 0.1, 0.1), {20, 4, 4});
  const double n = 1e19, molecules = static_cast<double>(state.range(0));
  const double dt = 2e-4, weight = n * grid.bounds().volume() / molecules;
  const auto run = [&](auto& sim) {
    sim.load(GasState{.number_density = n, .temperature = 400.0});
    for (auto _ : state) sim.step();
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sim.store().size()));
  };
  if (walls) {
    Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{dt, weight, 3},
             BoxWalls(grid, W{}).wall(0, Side::lower, 300.0).wall(0, Side::upper, 600.0),
             BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
    run(sim);
  } else {
    Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{dt, weight, 3},
             BoxBoundary(grid.bounds(), {Face::specular, Face::periodic, Face::periodic}));
    run(sim);
  }
}
void BM_gas_open_plates_diffuse(benchmark::State& s) { plates<Diffuse>(s, true); }
void BM_gas_open_plates_specular_box(benchmark::State& s) { plates<Specular>(s, false); }
}  // namespace

BENCHMARK(plume)->Name("BM_gas_open_plume")->Args({20000, 0})->Args({20000, 1})->UseRealTime();
BENCHMARK(plume)->Name("BM_gas_open_plume_Large")->Args({1000000, 0})->Args({1000000, 1})->UseRealTime();
BENCHMARK(BM_gas_open_plates_diffuse)->Arg(20000)->UseRealTime();
BENCHMARK(BM_gas_open_plates_specular_box)->Arg(20000)->UseRealTime();
BENCHMARK(BM_gas_open_plates_diffuse)->Name("BM_gas_open_plates_diffuse_Large")->Arg(1000000)->UseRealTime();
BENCHMARK(BM_gas_open_plates_specular_box)->Name("BM_gas_open_plates_specular_box_Large")->Arg(1000000)->UseRealTime();
