// The contact kernel alone: law.force() over a batch of precomputed contact states with
// their histories, for each contact law (contacts per second per core), and a whole step
// of a dilute gas with and without contacts (the saving of an absent effect, NoContact).
#include <benchmark/benchmark.h>

#include <regolith/grain.hpp>
#include <vector>

using namespace regolith;
using namespace regolith::grain;

namespace {
std::vector<ContactState> states(std::size_t n) {
  std::vector<ContactState> out;
  out.reserve(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    Rng rng(9, 0, k);
    out.push_back({rng.isotropic(), 1e-6 * rng.uniform_pos(), 0.1 * rng.isotropic(), 7e-7, 2.5e-4});
  }
  return out;
}

template <class Law>
void BM_contact_kernel(benchmark::State& state) {
  const Law law{};
  const auto params = law.params(pair_properties(Material::lunar_regolith(), Material::lunar_regolith()));
  const auto batch = states(4096);
  std::vector<typename Law::History> history(batch.size());
  for (auto& h : history) h = Vec3::Zero();
  for (auto _ : state) {
    Vec3 sum = Vec3::Zero();
    for (std::size_t k = 0; k < batch.size(); ++k) sum += law.force(params, batch[k], history[k], 1e-7).force;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(batch.size()));
}

template <class Law>
void BM_gas_step(benchmark::State& state) {
  Material mat = Material::lunar_regolith();
  DemSettings s;
  s.time_step = 2e-7;
  s.domain = {Vec3::Zero(), Vec3::Constant(0.03), {true, true, true}};
  s.skin = 1e-4;
  Dem<Law, VelocityVerlet> sim({mat}, s);
  for (std::uint32_t k = 0; k < 4096; ++k) {
    Rng rng(4, 0, k);
    const Vec3 cell(k % 16, (k / 16) % 16, k / 256);
    sim.insert(
        {.position = (cell.array() + 0.5).matrix() * (0.03 / 16), .velocity = 0.1 * rng.isotropic(), .radius = 0.5e-3});
  }
  sim.step();
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * sim.grains().size());
}
}  // namespace

BENCHMARK(BM_contact_kernel<LinearSpringDashpot>);
BENCHMARK(BM_contact_kernel<HertzMindlin>);
BENCHMARK(BM_gas_step<LinearSpringDashpot>)->UseRealTime();
BENCHMARK(BM_gas_step<NoContact>)->UseRealTime();
