// The grain phase on the gas grid (coupling/grain_phase.hpp): GrainPhaseSampler::sample in
// grains per second on the stage-2 plume grid (examples/plume_impingement's default: 5 m high,
// 36 m radius, 10 cm cells, 50 x 360 = 18 000 annuli), the grains an eroded near field would
// hold: 90 % within 1 m of the ground and 10 m of the axis, 10 % sprayed over the domain, 1 %
// beyond it (counted outside). Batches of 50 samples, so the batch close (O(cells)) is in the
// rate amortised. Two views: a frozen GasField (stage 3) and the bare grid's lookup (what a
// live DsmcView costs). Run with OMP_NUM_THREADS=1 and 2.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <regolith/core/random.hpp>
#include <regolith/coupling/grain_phase.hpp>
#include <regolith/gas/gas_field.hpp>

using namespace regolith;

namespace {
struct GridView {
  gas::AxisymmetricGrid grid;
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return grid.cell_count(); }
  [[nodiscard]] gas::CellState state(std::uint32_t c) const {
    gas::CellState s;
    s.volume = grid.cell_volume(c);
    return s;
  }
  [[nodiscard]] std::optional<std::uint32_t> cell_of(const Vec3& p) const noexcept { return grid.find_cell(p); }
  [[nodiscard]] Vec3 to_cell_frame(const Vec3& p, const Vec3& v) const noexcept {
    return gas::to_cell_frame(grid, p, v);
  }
  [[nodiscard]] Vec3 from_cell_frame(const Vec3& p, const Vec3& v) const noexcept {
    return gas::from_cell_frame(grid, p, v);
  }
};

grain::Grains near_field(Index n) {
  grain::Grains g;
  g.reserve(n);
  Rng rng(2026, 0);
  for (Index i = 0; i < n; ++i) {
    const double u = rng.uniform();
    const double top = u < 0.9 ? 1.0 : 5.0, r_max = u < 0.9 ? 10.0 : (u < 0.99 ? 36.0 : 40.0);
    const double r = r_max * std::sqrt(rng.uniform()), phi = 2 * std::numbers::pi * rng.uniform();
    grain::GrainInit init;
    init.position = Vec3(top * rng.uniform(), r * std::cos(phi), r * std::sin(phi));
    init.velocity = Vec3(20 * rng.uniform(), 100 * rng.normal(), 100 * rng.normal());
    init.radius = 50e-6 * (1 + rng.uniform());
    init.temperature = 200 + 50 * rng.uniform();
    g.add(init, 3100.0);
  }
  return g;
}

template <class V>
void run(benchmark::State& state, const V& view) {
  const grain::Grains grains = near_field(state.range(0));
  coupling::GrainPhaseSampler s(view, 50);
  for (auto _ : state) {
    s.sample(view, grains, 1e3);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * grains.size());
  state.counters["cells"] = view.cell_count();
  state.counters["outside_fraction"] =
      static_cast<double>(s.outside_total()) / (static_cast<double>(s.samples()) * static_cast<double>(grains.size()));
}

const gas::AxisymmetricGrid plume_grid(0.0, 5.0, 36.0, {50, 360}, true, 0.5 * 0.81 / 36.0);

void BM_grain_phase_sample_grid_view(benchmark::State& state) { run(state, GridView{plume_grid}); }
void BM_grain_phase_sample_gas_field(benchmark::State& state) {
  run(state, gas::GasField::snapshot(GridView{plume_grid}, plume_grid));
}
}  // namespace

BENCHMARK(BM_grain_phase_sample_grid_view)->Arg(10000)->Arg(100000)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_grain_phase_sample_gas_field)->Arg(100000)->UseRealTime()->Unit(benchmark::kMicrosecond);
