// The seams of a DSMC step (docs/gas.md, "The step"): the hook after the collisions, cell
// ranges valid after every step, the clock across set_time_step, samplers that divide by the
// dt of each step, and loading a gas with exact moments.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <regolith/gas.hpp>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::rel;
using regolith::test::relative_error;

namespace {
const double kb = constants::boltzmann;

// Every molecule of cell c's range lies in cell c (by its key and by its position).
template <class Sim>
bool ranges_valid(const Sim& sim) {
  const ParticleStore& st = sim.store();
  const CellIndex& idx = sim.cell_index();
  if (idx.start.size() != sim.cell_count() + 1 || idx.start.back() != st.size()) return false;
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c)
    for (Index i = idx.begin(c); i < idx.end(c); ++i) {
      const double* x = st.position(i);
      if (st.cell(i) != c || sim.grid().cell_of(x[0], x[1], x[2]) != c) return false;
    }
  return true;
}
}  // namespace

TEST_CASE("Cell ranges are valid after every step of a collisionless closed box that does not sample") {
  // Before the step seams this gas skipped the sort: the ranges went stale after one step.
  const Mixture mix(species("Ar"));
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(1e-2), {4, 4, 4});
  Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{2e-6, 1e9, 3},
           BoxBoundary(grid.bounds(), {Face::periodic, Face::specular, Face::periodic}));
  sim.load(GasState{.number_density = 1e20, .temperature = 300.0});
  REQUIRE(sim.store().size() > 50000);  // ~1e5: above the parallel threshold
  for (int s = 0; s < 5; ++s) {
    sim.step();  // ~5 cell widths of flight at c_mean over the 5 steps: molecules change cells
    CAPTURE(s);
    CHECK(ranges_valid(sim));
  }
}

TEST_CASE("The step hook runs after the collisions and before the sampling, with valid cell ranges") {
  const Mixture mix(species("N2"));
  const double n = 1e21, t = 300.0, h = 1e-3;
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(4 * h), {4, 4, 4});
  const double nu = vhs_collision_frequency(mix[0], n, t);
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{0.2 / nu, n * h * h * h / 20.0, 5},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n, .temperature = t});
  sim.start_sampling(5);
  int calls = 0;
  bool valid = true, counted = true;
  long long step_at_hook = -1;
  double dt_at_hook = 0;
  const std::uint32_t frozen = 0;  // the hook removes this cell's thermal motion
  auto hook = [&](auto& s, double dt) {
    ++calls;
    valid = valid && ranges_valid(s);
    // The collisions of this step are in: the per-cell counts sum to the step's total.
    std::uint64_t sum = 0;
    for (const auto k : s.cell_collisions()) sum += k;
    counted = counted && sum == s.last_collisions() && sum > 0;
    step_at_hook = s.step_count();
    dt_at_hook = dt;
    ParticleStore& st = s.store();
    for (Index i = s.cell_index().begin(frozen); i < s.cell_index().end(frozen); ++i)
      for (int d = 0; d < 3; ++d) st.velocity(i)[d] = 0.0;
  };
  sim.run(10, hook);
  CHECK(calls == 10);
  CHECK(valid);
  CHECK(counted);
  CHECK(step_at_hook == 9);  // the hook sees the step in progress (step_count and time of its start)
  CHECK(dt_at_hook == sim.settings().time_step);
  // The sampler saw what the hook left: cell 0 at rest, exactly zero temperature; the others hot.
  const CellFields f0 = sim.sampler().mean(frozen);
  CHECK(f0.t_tr == 0.0);
  CHECK(f0.velocity.norm() == 0.0);
  CHECK(sim.sampler().mean(1).t_tr > 0.5 * t);
  // The default hook changes nothing: step() and step(no-op) give the same molecules.
  Dsmc a = sim, b = sim;
  a.run(3);
  b.run(3, [](auto&, double) {});
  REQUIRE(a.store().size() == b.store().size());
  bool same = true;
  for (Index i = 0; i < a.store().size(); ++i)
    same = same && a.store().velocity_vec(i) == b.store().velocity_vec(i) &&
           a.store().position(i)[0] == b.store().position(i)[0];
  CHECK(same);
}

TEST_CASE("The clock is the sum of the steps' dt across set_time_step") {
  const Mixture mix(species("Ar"));
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(1e-3), {2, 2, 2});
  const double dt1 = 3e-7, dt2 = 1.1e-7;
  Dsmc sim(grid, mix, Vhs(mix), NoInternal{}, DsmcSettings{dt1, 1e9, 2}, BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = 1e20, .temperature = 300.0});
  const int k = 7, m = 13;
  sim.run(k);
  CHECK(sim.time() == rel(k * dt1, 1e-14));
  sim.set_time_step(dt2);
  CHECK(sim.time() == rel(k * dt1, 1e-14));  // changing dt does not move the clock
  sim.run(m);
  CHECK(sim.step_count() == k + m);
  CHECK(sim.time() == rel(k * dt1 + m * dt2, 1e-14));        // not (k + m) dt2: each step adds its own dt
  sim.step([](auto& s, double) { s.set_time_step(2e-7); });  // a hook changing dt: this step keeps its dt
  CHECK(sim.time() == rel(k * dt1 + (m + 1) * dt2, 1e-14));
  sim.run(3);
  CHECK(sim.time() == rel(k * dt1 + (m + 1) * dt2 + 3 * 2e-7, 1e-14));
}

TEST_CASE("Surface fluxes and collision rates stay right when the time step is halved during sampling") {
  ScopedThreads serial(1);  // physics, not threading
  // Diffuse plates at x = 0 and x = L at the gas's temperature, periodic in y and z: an
  // equilibrium gas, so each plate sees p = n k T and the effusion number flux
  // n sqrt(k T / (2 pi m)). The step is halved in the middle of a batch (725 of 50-step
  // batches); with the dt of start_sampling the later batches read half the flux (mean 0.66).
  const Mixture mix(species("Ar"));
  const double n = 1e20, t = 300.0, dt = 2e-4;
  CartesianGrid3 grid(Vec3::Zero(), Vec3(1.0, 0.5, 0.5), {10, 1, 1});
  Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{dt, n * grid.bounds().volume() / 8000.0, 4},
           BoxWalls(grid, Diffuse{}).wall(0, Side::lower, t).wall(0, Side::upper, t),
           BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
  sim.load(GasState{.number_density = n, .temperature = t});
  const double n_true = static_cast<double>(sim.store().size()) * sim.settings().weight / grid.bounds().volume();
  sim.start_surface_sampling(50);
  sim.run(725);
  sim.set_time_step(0.5 * dt);
  sim.run(1525);  // 45 batches, 14.5 at dt and 30.5 at dt / 2
  const double p_true = n_true * kb * t;
  const double flux_true = n_true * std::sqrt(kb * t / (2 * std::numbers::pi * mix[0].mass));
  for (std::uint32_t e = 0; e < 2; ++e) {
    const SurfaceFields f = sim.surface_sampler().fields(e);
    CAPTURE(e);
    CAPTURE(f.pressure / p_true);
    CAPTURE(f.number_flux / flux_true);
    // Batch-mean errors ~1 % (checked); 4 sigma bands.
    CHECK(f.pressure_error < 0.02 * p_true);
    CHECK(std::abs(f.pressure - p_true) < 4 * f.pressure_error);
    CHECK(f.number_flux_error < 0.02 * flux_true);
    CHECK(std::abs(f.number_flux - flux_true) < 4 * f.number_flux_error);
  }

  // Cell sampler: the collision rate per volume of a VHS box, sampled across a halving of dt
  // (in the middle of a batch) against Bird's closed form (4.64) at the loaded n and T.
  const Species ar = species("Ar");
  const double nc = 1e21, h = 1e-3;
  CartesianGrid3 box(Vec3::Zero(), Vec3::Constant(10 * h), {10, 10, 10});
  const double nu = vhs_collision_frequency(ar, nc, t);
  Dsmc gas(box, Mixture(ar), Vhs(Mixture(ar)), NoInternal{}, DsmcSettings{0.2 / nu, nc * h * h * h / 20.0, 9},
           BoxBoundary::all(box, Face::periodic));
  gas.load(GasState{.number_density = nc, .temperature = t});
  const CellFields loaded = gas.domain_fields();
  gas.start_sampling(10);
  gas.run(25);
  gas.set_time_step(0.1 / nu);
  gas.run(35);  // 6 batches: 2.5 at 0.2 / nu, 3.5 at 0.1 / nu
  double rate = 0, collisions = 0;
  for (std::uint32_t c = 0; c < gas.cell_count(); ++c) rate += gas.sampler().mean(c).collision_rate / gas.cell_count();
  collisions = static_cast<double>(gas.total_collisions());
  const double expected = 4.0 * ar.diameter * ar.diameter * loaded.number_density *
                          std::sqrt(std::numbers::pi * kb * ar.t_ref / ar.mass) *
                          std::pow(loaded.t_tr / ar.t_ref, 1.0 - ar.omega) * 0.5 * loaded.number_density;
  CHECK(gas.sampler().sampled_time() == rel(25 * 0.2 / nu + 35 * 0.1 / nu, 1e-13));
  // Poisson counts: sigma = 1/sqrt(collisions) = 0.4 % (~6e4 collisions); 4 sigma.
  CAPTURE(rate / expected);
  CHECK(1.0 / std::sqrt(collisions) < 0.005);
  CHECK(relative_error(rate, expected) < 4.0 / std::sqrt(collisions));
}

TEST_CASE("Loading with exact moments sets each cell's mean velocity and axis temperatures exactly") {
  const Mixture mix{{species("N2"), 0.7}, {species("He"), 0.3}};  // a mixture: mass-averaged velocity
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(1e-2), {3, 3, 3});
  const Vec3 drift(120.0, -40.0, 7.5), t_axes(250.0, 400.0, 310.0);
  const GasState state{.number_density = 1e20, .temperature = 300.0, .drift = drift, .axis_temperatures = t_axes};
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{1e-6, 1e20 * 1e-6 / 27.0 / 12.0, 8},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(state, LoadOptions{.exact_moments = true});
  int cells = 0;
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) {
    if (sim.cell_index().count(c) < 2) continue;
    ++cells;
    const CellFields f = sim.cell_fields(c);
    CAPTURE(c);
    for (int d = 0; d < 3; ++d) {
      CHECK(std::abs(f.velocity[d] - drift[d]) < 1e-11 * 1000.0);  // round-off of ~1 km/s speeds
      CHECK(f.t_axis[d] == rel(t_axes[d], 1e-12));
    }
  }
  CHECK(cells == 27);
  // Drawn without the option the moments scatter by ~1/sqrt(N) (N ~ 12 per cell).
  Dsmc plain(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{1e-6, 1e20 * 1e-6 / 27.0 / 12.0, 8},
             BoxBoundary::all(grid, Face::periodic));
  plain.load(state);
  double worst = 0;
  for (std::uint32_t c = 0; c < plain.cell_count(); ++c)
    if (plain.cell_index().count(c) >= 2) worst = std::max(worst, relative_error(plain.cell_fields(c).t_tr, 320.0));
  CHECK(worst > 0.05);
  // The same molecules otherwise: only velocities change, positions and internal energies are kept.
  REQUIRE(plain.store().size() == sim.store().size());
  CHECK(plain.store().position(5)[1] == sim.store().position(5)[1]);
  CHECK(plain.store().rotational_energy_of(5) == sim.store().rotational_energy_of(5));
}

TEST_CASE("The translational temperature of one-molecule samples is 0, never a round-off negative") {
  // T_k = (sum m v_k^2 - (sum m v_k)^2 / sum m) / (N k) cancels exactly for one molecule;
  // round-off made it -1e-13 K in plume cells, which VTK writers and logs then carried.
  const Mixture mix(species("H2O"));
  const FieldModel model(mix.species(), false);
  ParticleStore store(1.0, StoreLayout{false, 0, false});
  Rng rng(4, 0);
  for (int k = 0; k < 2000; ++k)
    store.insert(Vec3::Zero(), Vec3(2000 * rng.normal(), -2779 + 300 * rng.normal(), 50 * rng.normal()));
  double lowest = 1.0, highest = -1.0;
  for (Index i = 0; i < store.size(); ++i) {
    const CellFields f = model.fields(model.moments(store, i, i + 1), 1.0, 1.0, 1.0, 1.0);
    lowest = std::min({lowest, f.t_axis[0], f.t_axis[1], f.t_axis[2], f.t_tr});
    highest = std::max(highest, f.t_tr);
  }
  CHECK(lowest == 0.0);
  CHECK(highest < 1e-6);  // round-off of m v^2 / k ~ 1e6 K scale: ~1e-10 K
}
