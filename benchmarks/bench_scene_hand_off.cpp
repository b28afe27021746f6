// The ballistic hand-off of departing grains (scene/hand_off.hpp): grains handed off per second,
// from a spray like the reference's (Bajpai et al. 2024: grains leave a 50 m domain at
// 20-450 m/s, 2-15 degrees above the horizontal), without and with the 3 m x 4 m asset 100 m away
// (axisymmetric weighting, 32 bearing samples per window). The "Large" runs hand off 1e5 grains.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <regolith/core/random.hpp>
#include <regolith/scene/hand_off.hpp>
#include <vector>

namespace {
using namespace regolith;

std::vector<scene::DepartingGrain> spray(std::size_t n) {
  Rng rng(7, 0, 0);
  std::vector<scene::DepartingGrain> g(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = 2.0 * std::numbers::pi * rng.uniform(), r = rng.uniform(20.0, 50.0);
    const double speed = std::exp(rng.uniform(std::log(20.0), std::log(450.0)));
    const double elev = rng.uniform(2.0, 15.0) * std::numbers::pi / 180.0;
    const double d = std::exp(rng.uniform(std::log(1e-4), std::log(5e-3)));
    g[i].id = i;
    g[i].position = Vec3(rng.uniform(0.0, 4.0), r * std::cos(phi), r * std::sin(phi));
    g[i].velocity = speed * Vec3(std::sin(elev), std::cos(elev) * std::cos(phi), std::cos(elev) * std::sin(phi));
    g[i].diameter = d;
    g[i].mass = 3100.0 * std::numbers::pi / 6.0 * d * d * d;
    g[i].weight = 10.0;
  }
  return g;
}

void hand_off(benchmark::State& state, bool asset) {
  const auto grains = spray(static_cast<std::size_t>(state.range(0)));
  scene::HandOffSettings s;
  s.deposition.distance_min = 1.0;
  s.deposition.distance_max = 1e5;
  s.deposition.distance_bins = 50;
  s.deposition.diameter_edges = {1e-4, 3e-4, 1e-3, 3e-3, 1e-2};
  if (asset) s.asset = scene::AssetPlacement{};
  double hit = 0.0;
  for (auto _ : state) {
    scene::BallisticHandOff h{s};
    h.add(grains);
    hit = h.ledger().asset.mass / h.ledger().departed.mass;
    benchmark::DoNotOptimize(hit);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["asset_mass_fraction"] = hit;
}
void BM_HandOff(benchmark::State& state) { hand_off(state, false); }
void BM_HandOffAsset(benchmark::State& state) { hand_off(state, true); }
void BM_HandOffLarge(benchmark::State& state) { hand_off(state, false); }
void BM_HandOffAssetLarge(benchmark::State& state) { hand_off(state, true); }
}  // namespace

BENCHMARK(BM_HandOff)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HandOffAsset)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HandOffLarge)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HandOffAssetLarge)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
