// Table evaluation cost: ns per call, linear and cubic, at random points.
#include <benchmark/benchmark.h>

#include <cmath>
#include <regolith/core/random.hpp>
#include <regolith/core/table.hpp>
#include <vector>

namespace {
void BM_Table(benchmark::State& state, regolith::Interpolation kind) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const regolith::Table1D t([](double x) { return std::erf(x) / (1 + x); }, 0.0, 10.0, n, kind);
  regolith::Rng rng(3, 0, 0);
  std::vector<double> xs(4096);
  for (auto& x : xs) x = rng.uniform(0.0, 10.0);
  for (auto _ : state) {
    double s = 0;
    for (double x : xs) s += t(x);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(xs.size()));
}
}  // namespace

BENCHMARK_CAPTURE(BM_Table, linear, regolith::Interpolation::linear)->Arg(64)->Arg(1024)->Arg(65536);
BENCHMARK_CAPTURE(BM_Table, cubic, regolith::Interpolation::cubic)->Arg(64)->Arg(1024)->Arg(65536);
