// Sampled fields of a gas in equilibrium against the state it was loaded with.
#include <doctest/doctest.h>

#include <cmath>
#include <regolith/gas.hpp>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::relative_error;

TEST_CASE(
    "Time-averaged fields of a drifting equilibrium gas recover its density, velocity, temperatures and pressure") {
  ScopedThreads serial(1);
  const Mixture mix(species("N2"));
  const double n = 1e21, t = 400.0;
  const Vec3 u(300.0, -100.0, 50.0);
  CartesianGrid3 grid(Vec3::Zero(), Vec3(2e-3, 2e-3, 2e-3), {4, 4, 4});
  const double weight = n * grid.bounds().volume() / 12800.0;  // 200 per cell
  const double nu = vhs_collision_frequency(mix[0], n, t);
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix, false), DsmcSettings{0.2 / nu, weight, 4},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n, .temperature = t, .drift = u});
  const GasTotals loaded = sim.totals();
  sim.start_sampling(20);
  sim.run(400);  // 20 batches
  const Sampler& s = sim.sampler();
  CHECK(s.completed_batches() == 20);
  // Cell 0 alone: the loaded gas's own totals give the exact whole-box expectation, and
  // cells differ from it by sampling noise only: compare within 4 standard errors.
  const double kb = constants::boltzmann;
  const double m = mix[0].mass;
  const Vec3 u_loaded = loaded.momentum / loaded.mass;
  const double t_loaded =
      2.0 * (loaded.kinetic_energy - 0.5 * loaded.mass * u_loaded.squaredNorm()) / (3.0 * loaded.molecules * kb);
  int outside = 0;
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) {
    const CellFields f = s.mean(c), e = s.standard_error(c);
    REQUIRE(e.t_tr > 0.0);
    if (std::abs(f.t_tr - t_loaded) > 4 * e.t_tr) ++outside;
    if (std::abs(f.velocity[0] - u_loaded[0]) > 4 * e.velocity[0]) ++outside;
    CHECK(relative_error(f.pressure, f.number_density * kb * f.t_tr) < 1e-12);
    CHECK(relative_error(f.dynamic_pressure, 0.5 * f.mass_density * f.velocity.squaredNorm()) < 1e-12);
    CHECK(relative_error(f.mass_density, f.number_density * m) < 1e-12);
  }
  CHECK(outside <= 1);  // 128 comparisons at 4 sigma: expected < 0.01
  // Whole-box averages: density exactly conserved, temperatures near equilibrium.
  double n_sum = 0, t_sum = 0, rot_sum = 0, rate_sum = 0;
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) {
    n_sum += s.mean(c).number_density;
    t_sum += s.mean(c).t_tr;
    rot_sum += s.mean(c).t_rot;
    rate_sum += s.mean(c).collision_rate;
  }
  const double cells = sim.cell_count();
  CHECK(relative_error(n_sum / cells, loaded.molecules * weight / grid.bounds().volume()) < 1e-12);
  // 2.6e6 molecule samples: T sigma ~ 0.1%, correlated over ~5 steps -> ~0.2%.
  CHECK(relative_error(t_sum / cells, t_loaded) < 0.01);
  CHECK(relative_error(rot_sum / cells, t_loaded) < 0.01);
  // Collision rate per volume against Bird (4.64) at the sampled state (2.7e5 collisions: 0.2%).
  CHECK(relative_error(rate_sum / cells, vhs_collision_rate_per_volume(mix[0], n_sum / cells, t_sum / cells)) < 0.01);
}
