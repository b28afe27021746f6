// Closed-form ballistics (ejecta model section 4.3): evaluations per second of the surface range
// (4.40), its inverse (4.41, 4.44) and the general target-height forms (4.62, 4.66, 4.77).
#include <benchmark/benchmark.h>

#include <regolith/core/random.hpp>
#include <regolith/ejecta/ballistics.hpp>
#include <vector>

namespace ej = regolith::ejecta;

namespace {
struct Cases {
  std::vector<double> v, g, d, h;
  explicit Cases(std::size_t n) {
    regolith::Rng rng(1, 0);
    const double ve = ej::moon.escape_speed();
    for (std::size_t i = 0; i < n; ++i) {
      v.push_back(rng.uniform(1.0, 0.99 * ve));
      g.push_back(rng.uniform(0.01, 1.56));
      d.push_back(std::exp(rng.uniform(0.0, 14.0)));
      h.push_back(rng.uniform(0.0, 10.0));
    }
  }
};
const Cases& cases() {
  static const Cases c(4096);
  return c;
}

void BM_surface_range(benchmark::State& state) {
  const auto& c = cases();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ej::surface_range(c.v[i], c.g[i]));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_surface_range);

void BM_surface_speed_for_range(benchmark::State& state) {
  const auto& c = cases();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ej::surface_speed_for_range(c.d[i], c.g[i]));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_surface_speed_for_range);

void BM_surface_zenith_for_range(benchmark::State& state) {
  const auto& c = cases();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ej::surface_zenith_for_range(c.d[i], c.v[i]));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_surface_zenith_for_range);

void BM_speed_for_point(benchmark::State& state) {
  const auto& c = cases();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ej::speed_for_point(c.d[i], c.g[i], c.h[i]));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_speed_for_point);

void BM_crossing_general(benchmark::State& state) {
  const auto& c = cases();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ej::crossing(c.v[i], c.g[i], c.h[i], ej::Branch::descending));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_crossing_general);

void BM_height_at_distance(benchmark::State& state) {
  const auto& c = cases();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ej::height_at_distance(c.d[i], c.v[i], c.g[i]));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_height_at_distance);
}  // namespace
