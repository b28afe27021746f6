// Neighbour build: a cell-list plus half Verlet list build (with transpose) over a random
// polydisperse packing at solid fraction ~0.3; grains per second, 1 and 2 threads.
#include <benchmark/benchmark.h>

#include <regolith/grain.hpp>

using namespace regolith;
using namespace regolith::grain;

namespace {
void BM_verlet_build(benchmark::State& state) {
  ScopedThreads guard(static_cast<int>(state.range(1)));
  const auto n = static_cast<std::uint32_t>(state.range(0));
  const double r = 0.5e-3, box = std::cbrt(n * 4.0 / 3.0 * 3.14159 * r * r * r / 0.3);
  Grains g;
  g.reserve(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    Rng rng(8, 0, k);
    g.add({.position = Vec3(rng.uniform(0, box), rng.uniform(0, box), rng.uniform(0, box)),
           .radius = rng.uniform(0.8, 1.0) * r},
          2700.0);
  }
  const Domain dom{Vec3::Zero(), Vec3::Constant(box), {true, true, true}};
  VerletList list;
  for (auto _ : state) {
    list.build(g, dom, 0.1 * r);
    benchmark::DoNotOptimize(list.size());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["entries_per_grain"] = static_cast<double>(list.size()) / n;
}
}  // namespace

BENCHMARK(BM_verlet_build)->Args({4096, 1})->Args({4096, 2})->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_verlet_build)
    ->Name("BM_verlet_build_Large")
    ->Args({262144, 1})
    ->Args({262144, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
