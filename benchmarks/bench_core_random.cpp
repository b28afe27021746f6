// Random numbers per second per core for each distribution the engines draw from.
#include <benchmark/benchmark.h>

#include <regolith/core/random.hpp>

namespace {
using regolith::Rng;
constexpr int batch = 4096;

void BM_Rng_bits64(benchmark::State& state) {
  Rng rng(1, 0, 0);
  for (auto _ : state)
    for (int i = 0; i < batch; ++i) benchmark::DoNotOptimize(rng());
  state.SetItemsProcessed(state.iterations() * batch);
}
void BM_Rng_uniform(benchmark::State& state) {
  Rng rng(1, 0, 0);
  for (auto _ : state)
    for (int i = 0; i < batch; ++i) benchmark::DoNotOptimize(rng.uniform());
  state.SetItemsProcessed(state.iterations() * batch);
}
void BM_Rng_normal(benchmark::State& state) {
  Rng rng(1, 0, 0);
  for (auto _ : state)
    for (int i = 0; i < batch; ++i) benchmark::DoNotOptimize(rng.normal());
  state.SetItemsProcessed(state.iterations() * batch);
}
void BM_Rng_exponential(benchmark::State& state) {
  Rng rng(1, 0, 0);
  for (auto _ : state)
    for (int i = 0; i < batch; ++i) benchmark::DoNotOptimize(rng.exponential());
  state.SetItemsProcessed(state.iterations() * batch);
}
void BM_Rng_isotropic(benchmark::State& state) {
  Rng rng(1, 0, 0);
  for (auto _ : state)
    for (int i = 0; i < batch; ++i) benchmark::DoNotOptimize(rng.isotropic());
  state.SetItemsProcessed(state.iterations() * batch);
}
void BM_Rng_maxwellian(benchmark::State& state) {
  Rng rng(1, 0, 0);
  const regolith::Vec3 drift(0, 0, 100);
  for (auto _ : state)
    for (int i = 0; i < batch; ++i) benchmark::DoNotOptimize(rng.maxwellian(300.0, 6.63e-26, drift));
  state.SetItemsProcessed(state.iterations() * batch);
}
void BM_Rng_flux_maxwellian(benchmark::State& state) {
  Rng rng(1, 0, 0);
  // drift speed ratio s = state.range(0) / 10 along the inward normal
  const double mass = 6.63e-26, T = 300.0;
  const double vmp = std::sqrt(2 * regolith::constants::boltzmann * T / mass);
  const regolith::Vec3 n = regolith::Vec3::UnitZ();
  const regolith::Vec3 drift = n * (vmp * static_cast<double>(state.range(0)) / 10.0);
  for (auto _ : state)
    for (int i = 0; i < batch; ++i) benchmark::DoNotOptimize(rng.flux_maxwellian(T, mass, drift, n));
  state.SetItemsProcessed(state.iterations() * batch);
}
// A fresh generator per item: the cost of keying a stream (per cell or particle).
void BM_Rng_new_stream_uniform(benchmark::State& state) {
  std::uint32_t k = 0;
  for (auto _ : state)
    for (int i = 0; i < batch; ++i) {
      Rng rng(1, 7, k++);
      benchmark::DoNotOptimize(rng.uniform());
    }
  state.SetItemsProcessed(state.iterations() * batch);
}
}  // namespace

BENCHMARK(BM_Rng_bits64);
BENCHMARK(BM_Rng_uniform);
BENCHMARK(BM_Rng_normal);
BENCHMARK(BM_Rng_exponential);
BENCHMARK(BM_Rng_isotropic);
BENCHMARK(BM_Rng_maxwellian);
BENCHMARK(BM_Rng_flux_maxwellian)->Arg(-10)->Arg(0)->Arg(10)->Arg(50);
BENCHMARK(BM_Rng_new_stream_uniform);
