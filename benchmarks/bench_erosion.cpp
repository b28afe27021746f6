// Erosion per ground element and step: law evaluations per second per core (eqs. 23-26),
// and the injector's bookkeeping and release of grains (rings of a 10 m erosion zone).
#include <benchmark/benchmark.h>

#include <regolith/core/random.hpp>
#include <regolith/erosion.hpp>
#include <vector>

namespace {
using namespace regolith;
using namespace regolith::erosion;

std::vector<SurfaceLoad> loads(std::size_t n) {
  Rng rng(1, 0, 0);
  std::vector<SurfaceLoad> l(n);
  for (auto& x : l) x = {rng.uniform(0.0, 600.0), rng.uniform(0.0, 4000.0), rng.uniform(0.0, 3000.0)};
  return l;
}

template <class L>
void BM_Law(benchmark::State& state, const L& law) {
  const auto l = loads(4096);
  for (auto _ : state) {
    double sum = 0;
    for (const auto& x : l) sum += law.mass_flux(x);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(l.size()));
}
const PowerLaw<> linear{.coefficient = 1e-5, .exponent = 1.0, .threshold = ConstantThreshold{20.0}};
const PowerLaw<CoulombThreshold> power{
    .coefficient = 1e-5, .exponent = 1.5, .threshold = CoulombThreshold{.cohesion = 20.0, .repose_angle = 0.6}};
const Roberts<> roberts{.speed_fraction = 0.5, .threshold = CoulombThreshold{.cohesion = 20.0, .repose_angle = 0.6}};

// One erosion step of 100 rings out to 10 m at a flux releasing ~50 grains of 1 mm per step
// (the reference's 0.64 kg/s at 2e-5 s steps is ~9 such grains per step).
void BM_InjectorStep(benchmark::State& state) {
  Injector inj(GroundRings::uniform(0.0, 1.0, 10.0, 100), InjectorSettings{}, Monodisperse{1e-3});
  const std::vector<double> flux(100, 1.1e-3);
  long long grains = 0;
  for (auto _ : state) {
    const auto out = inj.erode(flux, 2e-4);
    grains += static_cast<long long>(out.size());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * 100);
  state.counters["grains/step"] = benchmark::Counter(static_cast<double>(grains) / state.iterations());
}
}  // namespace

BENCHMARK_CAPTURE(BM_Law, power_law_linear, linear);
BENCHMARK_CAPTURE(BM_Law, power_law_coulomb_beta_1_5, power);
BENCHMARK_CAPTURE(BM_Law, roberts, roberts);
BENCHMARK(BM_InjectorStep);
