// A whole DEM step in the reference's dilute spray (Bajpai et al. 2024 sections II H
// and III, Tables II-III): grains of 0.1-5 mm diameter (log-uniform), 2700 kg/m^3, LSD with
// k_n = k_t = 8000 N/m, e = 0.8, mu = 0.2, lunar gravity, flying outward from the erosion
// zone in a sheet at 2-15 degrees above the ground at 1-500 m/s (450 (d / 0.1 mm)^-0.56 m/s
// at most, the reference's 450 m/s at 100 um and 50 m/s at 5 mm, times a log-uniform
// factor in [0.01, 1.1]). The region is the gas domain of the reference: r <= 36 m about
// the nozzle axis, 0 <= z <= 5 m, so the Domain box is 72 x 72 x 5 m with an elastic
// ground, an outlet at the top and a cylinder outlet at r = 36 m. The time step is Table
// III's for the 100 um grains (6.68e-8 s). The local volume fraction stays below 1e-3
// (reported: the largest over 1 m^3 bins).
//
// The sparse cell grid (NeighborSearch::automatic picks it here) and the speed skin
// (rebuild_interval = 50 steps; the second Arg scans it) against the dense grid with the 0.2 R_max skin
// (BM_spray_dense_*). Compare grain_steps_per_core
// with bench_grain_chute's 32k figure run back to back (docs/performance-grain.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>
#include <map>
#include <memory>
#include <numbers>
#include <regolith/grain.hpp>
#include <unordered_map>
#include <vector>

using namespace regolith;
using namespace regolith::grain;

namespace {
using Spray = Dem<LinearSpringDashpot, VelocityVerlet, Gravity>;

struct SpraySpec {
  Index grains;
  NeighborSearch search;
  double rebuild_interval;  // 0: the default 0.2 R_max skin
};

std::unique_ptr<Spray> make_spray(const SpraySpec& spec) {
  Material mat;
  mat.density = 2700.0;
  mat.normal_stiffness = mat.tangential_stiffness = 8000.0;
  mat.friction = 0.2;
  mat.restitution = 0.8;
  DemSettings s;
  s.time_step = 1e-9;  // set to Table III's once the grains are in
  s.domain = {Vec3(-36, -36, 0), Vec3(36, 36, 5), {false, false, false}};
  s.max_overlap_fraction = 1.0;  // k = 8000 N/m cannot hold a head-on 500 m/s impact; none occurs here
  s.neighbor_search = spec.search;
  s.rebuild_interval = spec.rebuild_interval;
  auto sim = std::make_unique<Spray>(std::vector<Material>{mat}, s, LinearSpringDashpot{}, VelocityVerlet{},
                                     Gravity{Vec3(0, 0, -1.62)});
  sim->add_wall(Wall::elastic(Vec3::Zero(), Vec3::UnitZ(), "ground"));
  sim->add_wall(Wall::outlet(Vec3(0, 0, 5), -Vec3::UnitZ(), "top"));
  sim->add_wall(Wall::cylinder_outlet(Vec3::Zero(), Vec3::UnitZ(), 36.0, "r_max"));
  std::vector<GrainInit> init;
  for (Index k = 0; k < spec.grains; ++k) {
    Rng rng(17, 0, static_cast<std::uint32_t>(k));
    const double d = std::exp(rng.uniform(std::log(0.1e-3), std::log(5e-3)));
    const double r = 2.0 + 33.0 * std::pow(rng.uniform(), 2.0);  // denser near the erosion zone
    const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const double theta = rng.uniform(2.0, 15.0) * std::numbers::pi / 180.0;
    const double z = 0.5 * d + (r - 1.5) * std::tan(theta) * rng.uniform(0.2, 1.0);
    const double speed = std::clamp(
        450.0 * std::pow(d / 0.1e-3, -0.56) * std::exp(rng.uniform(std::log(0.01), std::log(1.1))), 1.0, 500.0);
    const Vec3 radial(std::cos(phi), std::sin(phi), 0.0);
    init.push_back({.position = Vec3(r * radial.x(), r * radial.y(), std::min(z, 4.9)),
                    .velocity = speed * (std::cos(theta) * radial + std::sin(theta) * Vec3::UnitZ()),
                    .radius = 0.5 * d});
  }
  // drop the later grain of each overlapping pair of the random placement
  Grains placed;
  for (const auto& g : init) placed.add(g, mat.density);
  VerletList list;
  list.build(placed, s.domain, 1e-9, NeighborSearch::sparse);
  std::vector<char> drop(init.size(), 0);
  for (Index i = 0; i < placed.size(); ++i)
    for (std::int32_t k = list.row_begin(i); k < list.row_end(i); ++k) {
      const Index j = list.partner(k);
      if ((placed.position(i) - placed.position(j)).norm() < placed.radius(i) + placed.radius(j)) drop[j] = 1;
    }
  for (std::size_t k = 0; k < init.size(); ++k)
    if (!drop[k]) sim->insert(init[k]);
  sim->set_time_step(std::min(6.68e-8, sim->critical_time_step()));
  sim->run(10);
  return sim;
}

double max_volume_fraction(const Grains& g) {
  std::unordered_map<long long, double> bins;  // 1 m^3 bins
  for (Index i = 0; i < g.size(); ++i) {
    const Vec3 x = g.position(i);
    const long long key = (static_cast<long long>(std::floor(x.x())) + 100) * 40000 +
                          (static_cast<long long>(std::floor(x.y())) + 100) * 200 +
                          (static_cast<long long>(std::floor(x.z())) + 100);
    bins[key] += 4.0 / 3.0 * std::numbers::pi * std::pow(g.radius(i), 3);
  }
  double worst = 0.0;
  for (const auto& [key, v] : bins) worst = std::max(worst, v);
  return worst;
}

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

const Spray& warmed(const SpraySpec& spec) {
  static std::map<std::tuple<Index, int, double>, std::unique_ptr<Spray>> cache;
  auto& slot = cache[{spec.grains, static_cast<int>(spec.search), spec.rebuild_interval}];
  if (!slot) slot = make_spray(spec);
  return *slot;
}

// Args: threads, and the rebuild interval K of the speed skin (when the spec has one).
void run_spray(benchmark::State& state, SpraySpec spec, long long steps) {
  const int threads = static_cast<int>(state.range(0));
  if (spec.rebuild_interval > 0.0 && state.range(1) > 0) spec.rebuild_interval = static_cast<double>(state.range(1));
  ScopedThreads guard(threads);
  Spray sim = warmed(spec);
  const Index n = sim.grains().size();
  const long long rebuilds0 = sim.rebuild_count(), steps0 = sim.step_count();
  const double cpu0 = cpu_seconds();
  for (auto _ : state) {
    sim.run(steps);
    benchmark::DoNotOptimize(sim.grains().f_data());
  }
  const double cpu = cpu_seconds() - cpu0;
  const double grain_steps = static_cast<double>(state.iterations() * steps) * static_cast<double>(n);
  state.SetItemsProcessed(static_cast<std::int64_t>(grain_steps));
  state.counters["step_time"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["grain_steps_per_core"] = benchmark::Counter(grain_steps / threads, benchmark::Counter::kIsRate);
  // per CPU second of the process (all threads): the per-core cost even when other processes share the cores
  state.counters["grain_steps_per_cpu_s"] = grain_steps / cpu;
  state.counters["grains"] = static_cast<double>(n);
  state.counters["threads"] = static_cast<double>(threads);
  state.counters["rebuilds_per_step"] = static_cast<double>(sim.rebuild_count() - rebuilds0) /
                                        static_cast<double>(std::max<long long>(1, sim.step_count() - steps0));
  state.counters["skin_mm"] = 1e3 * sim.neighbor_list().skin();
  state.counters["sparse"] = sim.neighbor_list().cells().sparse() ? 1.0 : 0.0;
  state.counters["cells"] = static_cast<double>(sim.neighbor_list().cells().cell_count());
  state.counters["list_entries_per_grain"] = static_cast<double>(sim.neighbor_list().size()) / static_cast<double>(n);
  state.counters["contacts"] = static_cast<double>(sim.contact_count());
  state.counters["departed"] = static_cast<double>(sim.outlet_count(1) + sim.outlet_count(2));
  state.counters["max_volume_fraction"] = max_volume_fraction(sim.grains());
}

const SpraySpec smoke{5000, NeighborSearch::automatic, 50.0};
const SpraySpec spray50k{50000, NeighborSearch::automatic, 50.0};
const SpraySpec dense50k{50000, NeighborSearch::dense, 0.0};  // the dense grid and the default skin

void BM_spray_5k(benchmark::State& state) { run_spray(state, smoke, 20); }
void BM_spray_50k_Large(benchmark::State& state) { run_spray(state, spray50k, 100); }
void BM_spray_dense_50k_Large(benchmark::State& state) { run_spray(state, dense50k, 30); }
}  // namespace

BENCHMARK(BM_spray_5k)->Args({1, 0})->Args({2, 0})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_spray_50k_Large)->ArgsProduct({{1, 2}, {0, 10, 25, 100}})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_spray_dense_50k_Large)->Args({1, 0})->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);
