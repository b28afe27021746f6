// Secondary-environment Monte Carlo: ejecta samples per second (set OMP_NUM_THREADS=1 or 2),
// importance sampling and brute force, on the example's configuration at a small size.
#include <benchmark/benchmark.h>

#include <regolith/ejecta/environment.hpp>

namespace ej = regolith::ejecta;

namespace {
ej::EnvironmentSettings config(std::uint64_t primaries, ej::Sampling sampling) {
  ej::EnvironmentSettings s;
  s.asset = {0.0, 4.0, 3.0};
  s.source_min_distance = 4.0;
  s.source_max_distance = 2.0e4;
  s.impactor_mass_min = 1e-12;
  s.impactor_mass_max = 1.0;
  s.primaries = primaries;
  s.ejecta_per_primary = 8;
  s.sampling = sampling;
  return s;
}

void BM_environment(benchmark::State& state, ej::Sampling sampling) {
  const ej::EjectaEnvironment<> env;
  const auto s = config(static_cast<std::uint64_t>(state.range(0)), sampling);
  std::uint64_t samples = 0;
  for (auto _ : state) {
    const auto r = env.run(s);
    samples += r.ejecta_samples;
    benchmark::DoNotOptimize(r.faces[0].flux);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(samples));
}
void BM_environment_importance(benchmark::State& state) { BM_environment(state, ej::Sampling::importance); }
void BM_environment_brute_force(benchmark::State& state) { BM_environment(state, ej::Sampling::brute_force); }
BENCHMARK(BM_environment_importance)->Arg(2000)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_environment_brute_force)->Arg(2000)->UseRealTime()->Unit(benchmark::kMillisecond);
// ~0.5-2 s per iteration: CI smoke runs skip these.
BENCHMARK(BM_environment_importance)
    ->Name("BM_environment_importance_Large")
    ->Arg(100000)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_environment_brute_force)
    ->Name("BM_environment_brute_force_Large")
    ->Arg(100000)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
}  // namespace
