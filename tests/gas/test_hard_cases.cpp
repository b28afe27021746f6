// Hard cases of the DSMC: a time step of one and of three mean collision times, and
// cells holding one or two molecules. NTC must stay unbiased there (its candidate count is linear
// in dt and in N(N-1), with no cap, so a pair may collide several times in one step) and every
// collision must conserve momentum and energy, so that: nothing turns NaN; mass, momentum and
// energy of a closed periodic box stay constant to round-off; the collision rate is Bird's
// closed form (4.64) times (1 - 1/N_total) (the multinomial E[sum N_c (N_c - 1)] = N (N - 1) / C
// of a closed box); an elastic collision keeps the pair's relative speed; internal modes reach
// equipartition with the translational temperature.
#include <doctest/doctest.h>

#include <cmath>
#include <regolith/gas.hpp>
#include <vector>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::relative_error;

namespace {
// Mean of per-step values and the sigma of that mean from 20 batch means (the counts of
// neighbouring steps are correlated: a molecule stays in its cell about a step).
struct BatchStat {
  double mean, sigma;
};
BatchStat batch_mean(const std::vector<double>& x) {
  const std::size_t batches = 20, per = x.size() / batches;
  std::vector<double> means(batches, 0.0);
  double mean = 0.0;
  for (std::size_t b = 0; b < batches; ++b) {
    for (std::size_t i = 0; i < per; ++i) means[b] += x[b * per + i];
    means[b] /= static_cast<double>(per);
    mean += means[b] / batches;
  }
  double var = 0.0;
  for (double m : means) var += (m - mean) * (m - mean) / (batches - 1);
  return {mean, std::sqrt(var / batches)};
}
}  // namespace

TEST_CASE("DSMC at nu dt = 1 and 3 with 1.5 molecules per cell: conserved to round-off, collision rate unbiased") {
  ScopedThreads serial(1);  // physics, not threading (test_threads.cpp covers that)
  const Species ar = species("Ar");
  const double n = 1e21, t = 300.0, h = 2e-3;  // cells of ~1.5 mean free paths
  const int cells = 16;
  const double l = h * cells, per_cell = 1.5;
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(l), {cells, cells, cells});
  const double weight = n * h * h * h / per_cell;
  const double nu = vhs_collision_frequency(ar, n, t);
  for (double nu_dt : {1.0, 3.0}) {
    CAPTURE(nu_dt);
    Dsmc sim(grid, Mixture(ar), Vhs(Mixture(ar)), NoInternal{}, DsmcSettings{nu_dt / nu, weight, 5},
             BoxBoundary::all(grid, Face::periodic));
    sim.load(GasState{.number_density = n, .temperature = t, .drift = Vec3(80, -30, 10)});
    const GasTotals t0 = sim.totals();
    const CellFields f = sim.domain_fields();  // the loaded gas's own n and T (conserved below)
    sim.run(20);                               // (sigma g)_max settles
    std::vector<double> per_step;
    for (int k = 0; k < 400; ++k) {
      const auto before = sim.total_collisions();
      sim.step();
      per_step.push_back(static_cast<double>(sim.total_collisions() - before));
    }
    const GasTotals t1 = sim.totals();
    CHECK(t1.molecules == t0.molecules);
    CHECK(relative_error(t1.mass, t0.mass) < 1e-14);
    CHECK((t1.momentum - t0.momentum).norm() / t0.momentum_scale < 1e-12);
    CHECK(std::abs(t1.energy() - t0.energy()) / t0.energy() < 1e-12);
    for (Index i = 0; i < sim.store().size(); ++i) {
      REQUIRE(sim.store().position_vec(i).allFinite());
      REQUIRE(sim.store().velocity_vec(i).allFinite());
    }
    // Expected collisions a step: (1/2) N nu dt (1 - 1/N) at the loaded temperature.
    const double molecules = t0.molecules;
    const double expected = 0.5 * molecules * vhs_collision_frequency(ar, f.number_density, f.t_tr) *
                            sim.settings().time_step * (1.0 - 1.0 / molecules);
    const auto s = batch_mean(per_step);
    CAPTURE(s.mean / expected);
    CAPTURE(s.sigma / expected);
    CHECK(s.sigma / expected < 0.005);  // the resolution the check below is built on
    CHECK(std::abs(s.mean - expected) < 5.0 * s.sigma);
  }
}

TEST_CASE(
    "A cell of exactly two molecules at nu dt = 10: every collision keeps the relative speed, the pair's "
    "momentum and energy; one molecule alone never collides") {
  ScopedThreads serial(1);
  const Species ar = species("Ar");
  const double n = 1e21, t = 300.0, h = 1e-3;
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(h), {1, 1, 1});
  const double weight = n * h * h * h / 2.0;
  const double nu = vhs_collision_frequency(ar, n, t);
  Dsmc sim(grid, Mixture(ar), Vhs(Mixture(ar)), NoInternal{}, DsmcSettings{10.0 / nu, weight, 9},
           BoxBoundary::all(grid, Face::periodic));
  Rng rng(4, 0);
  sim.store().insert(Vec3(0.2e-3, 0.3e-3, 0.4e-3), rng.maxwellian(t, ar.mass));
  sim.store().insert(Vec3(0.7e-3, 0.6e-3, 0.5e-3), rng.maxwellian(t, ar.mass));
  sim.reset_sigma_g_max(t);
  const Vec3 p0 = sim.store().velocity_vec(0) + sim.store().velocity_vec(1);
  const double g0 = (sim.store().velocity_vec(0) - sim.store().velocity_vec(1)).norm();
  const double e0 = sim.store().velocity_vec(0).squaredNorm() + sim.store().velocity_vec(1).squaredNorm();
  double worst_g = 0, worst_p = 0, worst_e = 0;
  for (int k = 0; k < 5000; ++k) {
    sim.step();
    const Vec3 v0 = sim.store().velocity_vec(0), v1 = sim.store().velocity_vec(1);
    REQUIRE(v0.allFinite());
    REQUIRE(v1.allFinite());
    worst_g = std::max(worst_g, std::abs((v0 - v1).norm() / g0 - 1));
    worst_p = std::max(worst_p, (v0 + v1 - p0).norm() / std::sqrt(e0));
    worst_e = std::max(worst_e, std::abs((v0.squaredNorm() + v1.squaredNorm()) / e0 - 1));
  }
  CHECK(sim.total_collisions() > 5000);  // several a step: nu dt = 10 for a pair
  CHECK(worst_g < 1e-12);
  CHECK(worst_p < 1e-12);
  CHECK(worst_e < 1e-12);

  Dsmc alone(grid, Mixture(ar), Vhs(Mixture(ar)), NoInternal{}, DsmcSettings{10.0 / nu, weight, 9},
             BoxBoundary::all(grid, Face::periodic));
  const Vec3 v = rng.maxwellian(t, ar.mass);
  alone.store().insert(Vec3(0.5e-3, 0.5e-3, 0.5e-3), v);
  alone.reset_sigma_g_max(t);
  alone.run(1000);
  CHECK(alone.total_collisions() == 0);
  CHECK(alone.store().velocity_vec(0) == v);
}

TEST_CASE(
    "N2 with rotation at nu dt = 1 and 1.5 molecules per cell: energy conserved, rotation reaches equipartition") {
  ScopedThreads serial(1);
  const Species n2 = species("N2");
  const double n = 1e21, h = 2e-3;
  const int cells = 16;
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(h * cells), {cells, cells, cells});
  const double weight = n * h * h * h / 1.5;
  const double nu = vhs_collision_frequency(n2, n, 500.0);
  Dsmc sim(grid, Mixture(n2), Vhs(Mixture(n2)), LarsenBorgnakke(Mixture(n2)), DsmcSettings{1.0 / nu, weight, 13},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n, .temperature = 800.0, .rotational_temperature = 100.0});
  const GasTotals t0 = sim.totals();
  sim.run(200);  // ~200 collisions per molecule, Z_rot ~ 5: relaxed
  std::vector<double> ratio;
  for (int k = 0; k < 400; ++k) {
    sim.step();
    const CellFields f = sim.domain_fields();
    REQUIRE(std::isfinite(f.t_tr));
    REQUIRE(std::isfinite(f.t_rot));
    ratio.push_back(f.t_rot / f.t_tr);
  }
  const GasTotals t1 = sim.totals();
  CHECK(std::abs(t1.energy() - t0.energy()) / t0.energy() < 1e-12);
  CHECK((t1.momentum - t0.momentum).norm() / t0.momentum_scale < 1e-12);
  // Equilibrium: T_rot = T_tr (whatever the vibration took). Per sample, T_rot of 6144
  // molecules with 2 dof scatters by sqrt(1/6144) = 1.3 %; the mean over 400 steps has the
  // batch sigma below. 5 sigma, plus 1e-3 for the discrete rotational-energy sampling of LB.
  const auto s = batch_mean(ratio);
  CAPTURE(s.mean);
  CAPTURE(s.sigma);
  CHECK(s.sigma < 0.003);
  CHECK(std::abs(s.mean - 1.0) < 5.0 * s.sigma + 1e-3);
}
