// Gas-surface interactions: reflections per second per core for each wall model, and
// emission from the nozzle-exit disk of the plume stage.
#include <benchmark/benchmark.h>

#include <regolith/gas/inflow.hpp>
#include <regolith/gas/wall_models.hpp>

namespace {
using namespace regolith;
using namespace regolith::gas;

template <class W>
void BM_WallReflect(benchmark::State& state, W wall) {
  Rng rng(1, 0, 0);
  WallHit hit;
  hit.mass = 29.9e-27;
  hit.rotational_dof = 3.0;
  hit.normal = Vec3::UnitZ();
  hit.wall_temperature = 200.0;
  const int batch = 4096;
  for (auto _ : state) {
    for (int i = 0; i < batch; ++i) {
      hit.velocity = Vec3(300.0, -100.0, -2000.0);
      hit.rotational_energy = 1e-20;
      wall.reflect(hit, rng);
      benchmark::DoNotOptimize(hit.velocity);
    }
  }
  state.SetItemsProcessed(state.iterations() * batch);
}

void BM_DiskInflowEmit(benchmark::State& state) {
  const double m = 29.9e-27, n = 1.03e-3 / m;
  DiskInflow disk(Vec3(0, 0, 4), Vec3(0, 0, -1), 0.81, {{n, 553.0, Vec3(0, 0, -2779)}}, m);
  const double dt = 1e-6, weight = disk.number_rate() * dt / 10000.0;
  Rng rng(2, 0, 0);
  std::size_t total = 0;
  for (auto _ : state) {
    total += disk.emit(dt, weight, rng, [](const Emitted& e) { benchmark::DoNotOptimize(e.velocity); });
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(total));
}
}  // namespace

BENCHMARK_CAPTURE(BM_WallReflect, specular, Specular{});
BENCHMARK_CAPTURE(BM_WallReflect, diffuse, Diffuse{});
BENCHMARK_CAPTURE(BM_WallReflect, maxwell_0_5, Maxwell(0.5));
BENCHMARK_CAPTURE(BM_WallReflect, cll_0_5_0_5, Cll(0.5, 0.5));
BENCHMARK(BM_DiskInflowEmit);
