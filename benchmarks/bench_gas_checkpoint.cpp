// Checkpoint write and read of a closed N2 box with rotation (checkpoint.hpp): bytes per
// second through the file system's page cache, and molecules per second.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <regolith/gas.hpp>

using namespace regolith;
using namespace regolith::gas;

namespace {
auto make_box(double molecules) {
  const Mixture mix{{species("N2"), 1.0}};
  CartesianGrid3 grid(Vec3::Zero(), Vec3(4e-3, 4e-3, 4e-3), {16, 16, 16});
  const double n = 1e21;
  return Dsmc(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{2e-7, n * grid.bounds().volume() / molecules, 3},
              BoxBoundary::all(grid, Face::periodic));
}
void BM_gas_checkpoint_write_read(benchmark::State& state) {
  const double molecules = static_cast<double>(state.range(0));
  auto sim = make_box(molecules);
  sim.load(GasState{.number_density = 1e21, .temperature = 300.0});
  sim.start_sampling(10);
  sim.run(3);
  auto target = make_box(molecules);
  const auto path = std::filesystem::temp_directory_path() / "regolith_bench_checkpoint.ckpt";
  for (auto _ : state) {
    save_checkpoint(sim, path);
    load_checkpoint(target, path);
    benchmark::DoNotOptimize(target.store().size());
  }
  const auto bytes = static_cast<std::int64_t>(std::filesystem::file_size(path));
  state.SetBytesProcessed(2 * state.iterations() * bytes);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sim.store().size()));
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
  std::filesystem::remove(path);
}
}  // namespace

BENCHMARK(BM_gas_checkpoint_write_read)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_gas_checkpoint_write_read)
    ->Name("BM_gas_checkpoint_write_read_Large")
    ->Arg(2000000)
    ->Unit(benchmark::kMillisecond);
