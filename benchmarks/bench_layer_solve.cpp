// The wall layer's cost: one compressible stagnation-point solve (the similarity start of
// every march) and the march along r per ring, for the plume's H2O wall jet (a 2000 K edge
// accelerating to 1.5 km/s over a 200 K ground), at the default 201 eta nodes and at 101/401.
#include <benchmark/benchmark.h>

#include <cmath>
#include <regolith/gas.hpp>
#include <regolith/layer.hpp>

namespace {
using namespace regolith;
using namespace regolith::layer;

void BM_StagnationSolve(benchmark::State& state) {
  const WallGas gas = WallGas::from_species(gas::species("H2O"));
  const StagnationEdge edge{
      .strain_rate = 5000.0, .pressure = 4000.0, .edge_temperature = 2000.0, .wall_temperature = 200.0};
  Numerics num;
  num.points = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const auto s = solve_stagnation(gas, edge, num);
    benchmark::DoNotOptimize(s.loads.heat_flux);
  }
  state.SetItemsProcessed(state.iterations());  // solves per second
}
BENCHMARK(BM_StagnationSolve)->Arg(101)->Arg(201)->Arg(401)->Unit(benchmark::kMicrosecond);

// Rings per second of the march: 100 rings to r = 2 m, profiles kept.
void BM_MarchPerRing(benchmark::State& state) {
  const WallGas gas = WallGas::from_species(gas::species("H2O"));
  EdgeState e;
  const int rings = 100;
  for (int i = 0; i < rings; ++i) {
    const double r = 2.0 * i / (rings - 1.0);
    e.radius.push_back(r);
    e.velocity.push_back(1500.0 * std::tanh(r / 0.3));
    e.pressure.push_back(4000.0 / (1.0 + r * r));
    e.temperature.push_back(2000.0 - 350.0 * r);
  }
  MarchSettings set;
  set.numerics.points = static_cast<int>(state.range(0));
  long long newton = 0;
  for (auto _ : state) {
    const auto layer = march(gas, e, set);
    for (const auto& r : layer.rings) newton += r.iterations;
    benchmark::DoNotOptimize(layer.rings.back().loads.shear);
  }
  state.SetItemsProcessed(state.iterations() * rings);  // rings per second
  state.counters["newton/ring"] = benchmark::Counter(static_cast<double>(newton) / (state.iterations() * rings));
}
BENCHMARK(BM_MarchPerRing)->Arg(101)->Arg(201)->Arg(401)->Unit(benchmark::kMillisecond);
}  // namespace
