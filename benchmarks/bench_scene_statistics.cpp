// The grain diagnostics of scene/grain_statistics.hpp, one observation of 1e5 grains per call
// (items = grains observed): a spray like the reference's (0-50 m from the axis, 0-4 m high,
// 20-450 m/s log-uniform, 2-15 degrees above the horizontal, 0.1-5 mm) advanced by one DEM step
// (1e-5 s) between calls outside the timing. RadialCrossings at the reference's 15 m and 35 m,
// HeightProfile with a 50-annulus envelope, TrajectoryRecorder following 100 grains.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <regolith/core/random.hpp>
#include <regolith/grain/grains.hpp>
#include <regolith/scene/grain_statistics.hpp>
#include <vector>

namespace {
using namespace regolith;
constexpr double dt = 1e-5;

grain::Grains spray(Index n) {
  Rng rng(7, 0, 0);
  grain::Grains g;
  g.reserve(n);
  for (Index i = 0; i < n; ++i) {
    const double phi = 2.0 * std::numbers::pi * rng.uniform(), r = rng.uniform(0.5, 50.0);
    const double speed = std::exp(rng.uniform(std::log(20.0), std::log(450.0)));
    const double elev = rng.uniform(2.0, 15.0) * std::numbers::pi / 180.0;
    const double d = std::exp(rng.uniform(std::log(1e-4), std::log(5e-3)));
    g.add({.position = Vec3(rng.uniform(0.0, 4.0), r * std::cos(phi), r * std::sin(phi)),
           .velocity = speed * Vec3(std::sin(elev), std::cos(elev) * std::cos(phi), std::cos(elev) * std::sin(phi)),
           .radius = 0.5 * d},
          3100.0);
  }
  return g;
}
void advance(grain::Grains& g) {
  double* x = g.x_data();
  const double* v = g.v_data();
  for (Index k = 0; k < 3 * g.size(); ++k) x[k] += dt * v[k];
}

template <class Observer>
void observe(benchmark::State& state, Observer& o) {
  auto g = spray(state.range(0));
  double t = 0.0;
  o.observe(g, t);
  for (auto _ : state) {
    state.PauseTiming();
    advance(g);
    t += dt;
    state.ResumeTiming();
    o.observe(g, t);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_RadialCrossings(benchmark::State& state) {
  scene::RadialCrossings o({.radii = {15.0, 35.0}, .weight = 10.0});
  observe(state, o);
  state.counters["crossings_15m"] = static_cast<double>(o.records(0).size());
}
void BM_HeightProfile(benchmark::State& state) {
  std::vector<double> edges;
  for (int b = 0; b <= 50; ++b) edges.push_back(1.0 * b);
  scene::HeightProfile o({.radial_edges = edges});
  observe(state, o);
  benchmark::DoNotOptimize(o.max_height());
}
void BM_TrajectoryRecorder(benchmark::State& state) {
  scene::TrajectoryRecorder o({.max_lines = 100, .id_stride = 1000});
  observe(state, o);
  state.counters["points"] = static_cast<double>(o.points());
}
}  // namespace

BENCHMARK(BM_RadialCrossings)->Arg(100000)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_HeightProfile)->Arg(100000)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_TrajectoryRecorder)->Arg(100000)->Unit(benchmark::kMicrosecond)->UseRealTime();
