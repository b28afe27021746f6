// A whole DEM step on LAMMPS' bench/in.chute problem: equal spheres (d = 1, rho = 1,
// reduced units) flowing down a frozen rough base, box periodic in x and y, gravity 1
// tilted 26 degrees, Hookean contacts k_n = 2e5, k_t = 2/7 k_n, c_n = m* gamma_n with
// gamma_n = 50, no tangential damping, mu = 0.5, tangential history, dt = 1e-4, skin 0.1.
//
// LAMMPS reads its 32,000-grain state from a data file we do not have. We build an
// equivalent one: 912 frozen base grains on a 38 x 24 grid with random heights (a rough
// base), and 31,088 flowing grains on a body-centred lattice stretched to fit the periodic
// box with nearest neighbours at exactly one diameter (8 touching neighbours, the next
// shell beyond the 1.1 cut-off), settled for 1000 steps under vertical gravity so that the
// contacts carry load, then timed with gravity tilted 26 degrees, when the packing starts
// to slide over the base. The 256,000-grain case replicates the box 4 x 2 in x and y.
// How this differs from LAMMPS' data file: ours is a loaded lattice block just released,
// not a developed flow, so it has more touching pairs (reported as contacts_per_grain);
// the list entries per grain (3.8) match LAMMPS' 3.6 neighbours per atom.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <regolith/grain.hpp>

using namespace regolith;
using namespace regolith::grain;

namespace {
using Chute = Dem<LinearSpringDashpot, VelocityVerlet, Gravity>;

struct ChuteSpec {
  double lx, ly;
  int base_nx, base_ny;  // frozen base grid
  int cells_x, cells_y;  // lattice cells (2 grains each)
  Index flowing;
};

std::unique_ptr<Chute> make_chute(const ChuteSpec& spec) {
  Material mat;
  mat.density = 1.0;
  mat.normal_stiffness = 2e5;
  mat.tangential_stiffness = 2.0 / 7.0 * 2e5;
  mat.friction = 0.5;
  mat.restitution = 0.9;  // unused: gamma_n sets the damping
  DemSettings s;
  s.time_step = 1e-4;
  s.domain = {Vec3::Zero(), Vec3(spec.lx, spec.ly, 37.3), {true, true, false}};
  s.skin = 0.1;
  s.max_overlap_fraction = 0.5;
  const double tilt = 26.0 * std::numbers::pi / 180.0;
  auto sim =
      std::make_unique<Chute>(std::vector<Material>{mat}, s, LinearSpringDashpot{.gamma_n = 50.0, .gamma_t = 0.0},
                              VelocityVerlet{}, Gravity{Vec3(std::sin(tilt), 0.0, -std::cos(tilt))});
  const double r = 0.5;
  for (int j = 0; j < spec.base_ny; ++j)
    for (int i = 0; i < spec.base_nx; ++i) {
      // the 32k base pattern (38 x 24) repeats, so the 256k case is an exact replica
      Rng rng(1, 0, static_cast<std::uint32_t>((j % 24) * 38 + i % 38));
      sim->insert({.position = Vec3((i + 0.5) * spec.lx / spec.base_nx, (j + 0.5) * spec.ly / spec.base_ny,
                                    0.5 + 0.4 * rng.uniform()),
                   .radius = r,
                   .frozen = true});
    }
  const double ax = spec.lx / spec.cells_x, ay = spec.ly / spec.cells_y;
  const double az = 2.0 * std::sqrt(1.0 - 0.25 * ax * ax - 0.25 * ay * ay);  // |(ax, ay, az)/2| = 1
  Index placed = 0;
  for (int k = 0; placed < spec.flowing; ++k)
    for (int j = 0; j < spec.cells_y && placed < spec.flowing; ++j)
      for (int i = 0; i < spec.cells_x && placed < spec.flowing; ++i)
        for (int b = 0; b < 2 && placed < spec.flowing; ++b, ++placed)
          sim->insert(
              {.position = Vec3((i + 0.5 * b) * ax, (j + 0.5 * b) * ay, 1.9 + (k + 0.5 * b) * az), .radius = r});
  // settle under vertical gravity (every lattice contact takes load), then tilt the chute
  sim->force<Gravity>().acceleration = Vec3(0.0, 0.0, -1.0);
  sim->run(1000);
  sim->force<Gravity>().acceleration = Vec3(std::sin(tilt), 0.0, -std::cos(tilt));
  return sim;
}

const ChuteSpec small{10.0, 5.0, 10, 6, 9, 4, 1940};                // ~2,000 grains, CI smoke size
const ChuteSpec lammps{40.0, 20.0, 38, 24, 35, 17, 31088};          // 32,000 grains
const ChuteSpec replicated{160.0, 40.0, 152, 48, 140, 34, 248704};  // 256,000 grains

// Built once per size and copied into each benchmark run.
const Chute& warmed(const ChuteSpec& spec) {
  static std::map<const ChuteSpec*, std::unique_ptr<Chute>> cache;
  auto& slot = cache[&spec];
  if (!slot) slot = make_chute(spec);
  return *slot;
}

// One iteration is `steps` steps in one Dem::run call (as LAMMPS' "run 300"), so that pass
// C of a step and pass A of the next are fused as in any run; step_time is the wall time
// per step.
void run_chute(benchmark::State& state, const ChuteSpec& spec, long long steps) {
  ScopedThreads guard(static_cast<int>(state.range(0)));
  Chute sim = warmed(spec);
  const Index n = sim.grains().size();
  for (auto _ : state) {
    sim.run(steps);
    benchmark::DoNotOptimize(sim.grains().f_data());
  }
  state.SetItemsProcessed(state.iterations() * steps * n);
  state.counters["step_time"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["grains"] = static_cast<double>(n);
  state.counters["threads"] = static_cast<double>(state.range(0));
  state.counters["list_entries_per_grain"] = static_cast<double>(sim.neighbor_list().size()) / static_cast<double>(n);
  state.counters["contacts_per_grain"] = static_cast<double>(sim.contact_count()) / static_cast<double>(n);
  state.counters["bytes_per_grain"] = sim.bytes_per_grain();
  state.counters["steps_per_rebuild"] =
      static_cast<double>(sim.step_count()) / static_cast<double>(std::max<long long>(1, sim.rebuild_count()));
}

void BM_chute_2k(benchmark::State& state) { run_chute(state, small, 10); }
void BM_chute_32k_Large(benchmark::State& state) { run_chute(state, lammps, 300); }
void BM_chute_256k_Large(benchmark::State& state) { run_chute(state, replicated, 300); }
}  // namespace

BENCHMARK(BM_chute_2k)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);
// 300 steps after the same warm-up, so that both sizes are timed in the same state of the
// (still developing) flow.
BENCHMARK(BM_chute_32k_Large)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_chute_256k_Large)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(1);
