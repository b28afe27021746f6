// Face inflow and steady-state detection. A collisionless slab fed through one face and
// open at both ends fills as the exact transit-time solution; the detector declares steady
// only once the fill deficit is within the noise, a stationary series at once, a drifting
// series never.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <regolith/gas.hpp>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::rel;

namespace {
const double kb = constants::boltzmann;
}  // namespace

TEST_CASE("A face inflow emits the drifting-Maxwellian number and energy fluxes through its rectangle") {
  const double m = species("Ar").mass, n = 1e19, t = 400.0;
  const double vmp = std::sqrt(2 * kb * t / m);
  const Vec3 drift(300.0, -100.0, 0.5 * vmp);  // s = 0.5 along the inward normal +z, tangential drift
  const Box rect{Vec3(0.1, -0.2, 0.0), Vec3(0.3, 0.1, 0.0)};
  const FaceInflow face(rect, Vec3::UnitZ(), {n, t, drift}, m);
  const double area = 0.2 * 0.3;
  const double gamma = inflow_number_flux(n, t, m, drift, Vec3::UnitZ());
  const double energy_flux = inflow_energy_flux(n, t, m, drift, Vec3::UnitZ());
  CHECK(face.number_rate() == rel(gamma * area, 1e-13));
  const double dt = 1e-6, weight = gamma * area * dt / 2000.4;  // ~2000.4 molecules a step
  const int steps = 100;
  std::size_t count = 0;
  double e = 0, e2 = 0, x = 0, y = 0;
  bool inside = true;
  for (int s = 0; s < steps; ++s) {
    Rng rng(3, static_cast<std::uint64_t>(s), 0);
    count += face.emit(dt, weight, rng, [&](const Emitted& em) {
      const double en = 0.5 * m * em.velocity.squaredNorm();
      e += en;
      e2 += en * en;
      x += em.position.x();
      y += em.position.y();
      inside = inside && em.position.z() == 0.0 && em.velocity.z() > 0 && em.position.x() >= 0.1 &&
               em.position.x() <= 0.3 && em.position.y() >= -0.2 && em.position.y() <= 0.1;
    });
  }
  CHECK(inside);
  const double nd = static_cast<double>(count);
  // The count is random only through the rounding of 2000.4 per step: sigma <= sqrt(steps / 4) = 5.
  CHECK(std::abs(nd - steps * 2000.4) < 5 * std::sqrt(steps * 0.25));
  // Energy per emitted molecule vs E / Gamma: sigma from the sample scatter (~0.2 %), 4 sigma.
  const double mean_e = e / nd, sd_e = std::sqrt(e2 / nd - mean_e * mean_e);
  CAPTURE(mean_e / (energy_flux / gamma));
  CHECK(std::abs(mean_e - energy_flux / gamma) < 4 * sd_e / std::sqrt(nd));
  // Uniform in area: the mean position is the rectangle's centre (sigma = side / sqrt(12 N)).
  CHECK(std::abs(x / nd - 0.2) < 4 * 0.2 / std::sqrt(12 * nd));
  CHECK(std::abs(y / nd + 0.05) < 4 * 0.3 / std::sqrt(12 * nd));
}

namespace {
// Mean number of molecules of the flux-weighted distribution (at rest, temperature T) that
// entered through x = 0 during [0, t] and are still inside x < L: each molecule stays L / v_x,
// and p(v_x) = v_x / sigma^2 exp(-v_x^2 / 2 sigma^2), so with a = L / (sqrt 2 sigma t)
//   N(t) = Gamma A [t (1 - exp(-a^2)) + (L / sigma) sqrt(pi / 2) erfc(a)].
double slab_content(double rate, double length, double sigma, double t) {
  const double a = length / (std::numbers::sqrt2 * sigma * t);
  return rate * (t * (1.0 - std::exp(-a * a)) + length / sigma * std::sqrt(std::numbers::pi / 2) * std::erfc(a));
}
}  // namespace

TEST_CASE(
    "A slab filled through a face inflow follows the exact transit-time solution, and steady state is declared "
    "only after the fill deficit has fallen within the noise") {
  const Mixture mix{{species("Ar"), 1.0}};
  const double m = mix[0].mass, n0 = 1e18, t0 = 300.0, len = 0.5;
  CartesianGrid3 grid(Vec3::Zero(), Vec3(len, 0.1, 0.1), {10, 1, 1});
  const double sigma = std::sqrt(kb * t0 / m), t_l = len / sigma;  // transit time at v_x = sigma
  const double dt = 0.05 * t_l;
  const double rate_real = inflow_number_flux(n0, t0, m, Vec3::Zero(), Vec3::UnitX()) * 0.01;
  // Steady content n0 / 2 in the slab (only v_x > 0): 10000 simulated molecules.
  const double weight = 0.5 * n0 * grid.bounds().volume() / 10000.0;
  Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{dt, weight, 7},
           face_inflow(grid, 0, Side::lower, {n0, t0, Vec3::Zero()}, m),
           BoxWalls(grid, Specular{}).vacuum(0, Side::lower).vacuum(0, Side::upper),
           BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
  const double rate = rate_real / weight;
  const double n_inf = slab_content(rate, len, sigma, 1e12);
  CHECK(n_inf == rel(10000.0, 1e-6));  // n_inf = n0 / 2: the closed form's own limit
  SteadyStateDetector detector(2, {.batch_steps = 20, .window_batches = 10, .k_sigma = 3.0});
  const long long max_steps = 3000;
  for (long long s = 1; s <= max_steps && !detector.steady(); ++s) {
    sim.step();
    const double content = static_cast<double>(sim.store().size());
    detector.add(std::vector<double>{content, sim.totals().kinetic_energy});
    for (const long long probe : {20LL, 60LL, 200LL}) {
      if (s != probe) continue;
      // One sample: Poisson thinning of a sub-Poisson arrival count, so sd <= sqrt(N); 4 sigma.
      const double expected = slab_content(rate, len, sigma, static_cast<double>(s) * dt);
      CAPTURE(s);
      CAPTURE(content / expected);
      CHECK(std::abs(content - expected) < 4 * std::sqrt(expected));
    }
  }
  // Inflow balance in counts, and every emitted molecule was counted in.
  CHECK(sim.inflow().molecules == sim.store().size() + sim.total_outflow().molecules);
  CHECK(sim.outflow(face_id(0, Side::lower)).molecules == 0);  // nothing flies back at rest walls
  REQUIRE(detector.steady());
  const double t_steady = static_cast<double>(detector.steady_at_step()) * dt;
  const double deficit = 1.0 - slab_content(rate, len, sigma, t_steady) / n_inf;
  MESSAGE("steady after ", detector.steady_at_step(), " steps = ", t_steady / t_l, " transit times; deficit ",
          deficit * 100, " %");
  // The window of 400 steps needs the whole transient behind it to pass: the deficit at the
  // declaration is below 3 % (3 sigma of the content, sqrt(10000) = 1 %), and the
  // declaration came after the deficit fell below 3 % (t > 13.3 t_L).
  CHECK(deficit < 0.03);
  CHECK(deficit > 0.0);
  CHECK(t_steady > 13.3 * t_l);
}

TEST_CASE("The steady-state detector passes a stationary noisy series at once and never passes a slow drift") {
  const SteadyStateSettings settings{.batch_steps = 20, .window_batches = 10, .k_sigma = 3.0};
  Rng rng(5, 0);
  SteadyStateDetector stationary(3, settings), drifting(1, settings);
  for (int s = 0; s < 4000; ++s) {
    const double a = rng.normal(), b = rng.normal(), c = rng.normal();
    stationary.add(std::vector<double>{1e3 + 30 * a, 5.0 + 0.1 * b, -2.0 + c});
    // Drift of 0.1 step-noise sd per batch, 2 sd over the window: 11.5 slope errors (batch-
    // mean sd 1/sqrt(20), slope error sqrt(12 / (20^3 - 20)) of it per batch), so a pass by
    // chance (an 8.5-sigma fluctuation) is out of reach in the 180 tests of the run.
    drifting.add(std::vector<double>{0.005 * s + rng.normal()});
  }
  // The first full window (400 steps) passes unless a 3-sigma event: it did for this seed.
  CHECK(stationary.steady());
  CHECK(stationary.steady_at_step() <= 800);
  CHECK_FALSE(drifting.steady());
  CHECK(std::abs(drifting.slope(0) - 0.005) < 4 * drifting.slope_error(0));  // the fitted trend is the drift
  CHECK_THROWS_AS(SteadyStateDetector(0), invalid_argument);
  CHECK_THROWS_AS(stationary.add(std::vector<double>{1.0}), invalid_argument);
}

TEST_CASE("relative_drift: a drift far above the noise but below the stated fraction of the mean is steady") {
  // A level of 1e5, step noise sd 10, rising by 4e-2 per step; one window of 20 batches of 20
  // steps. Batch means have sd 10 / sqrt(20) = 2.24; the slope's standard error is
  // 2.24 / sqrt(20 (20^2 - 1) / 12) = 0.087 per batch against a slope of 0.8 per batch: 9.2
  // sigma, so the noise test alone fails it by 6 sigma. The line's change across the window is
  // 0.8 x 19 = 15.2 (1.5e-4 of the mean), with a standard error of 0.087 x 19 = 1.65; allowing
  // 1.5x or 0.5x of it puts each verdict 7.6 = 4.6 sigma from the threshold.
  const double level = 1e5, rate = 4e-2, change = rate * 20 * 19;
  auto run = [&](double relative_drift) {
    Rng rng(11, 0);
    SteadyStateDetector d(1,
                          {.batch_steps = 20, .window_batches = 10, .k_sigma = 3.0, .relative_drift = relative_drift});
    for (int s = 0; s < 400; ++s) d.add(std::vector<double>{level + rate * s + 10.0 * rng.normal()});
    return d;
  };
  const auto strict = run(0.0);
  CHECK_FALSE(strict.steady());
  CHECK(std::abs(strict.slope(0) - rate) < 4 * strict.slope_error(0));
  // Allowed 1.5x the change: steady; allowed 0.5x: not.
  CHECK(run(1.5 * change / level).steady());
  CHECK_FALSE(run(0.5 * change / level).steady());
  CHECK_THROWS_AS(SteadyStateDetector(1, {.relative_drift = -0.1}), invalid_argument);
  CHECK_THROWS_AS(SteadyStateDetector(1, {.relative_drift = 2.0}), invalid_argument);
}

TEST_CASE("run_to_steady_state starts sampling once steady and reports clearly when max_steps runs out") {
  const Mixture mix{{species("Ar"), 1.0}};
  const double m = mix[0].mass, n0 = 1e18, t0 = 300.0;
  CartesianGrid3 grid(Vec3::Zero(), Vec3(0.5, 0.1, 0.1), {10, 1, 1});
  const double dt = 0.05 * 0.5 / std::sqrt(kb * t0 / m);
  auto make = [&] {
    return Dsmc(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{dt, 0.5 * n0 * 5e-3 / 5000.0, 8},
                face_inflow(grid, 0, Side::lower, {n0, t0, Vec3::Zero()}, m),
                BoxWalls(grid, Specular{}).vacuum(0, Side::lower).vacuum(0, Side::upper),
                BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
  };
  auto short_run = make();
  const SteadyStateRun no = run_to_steady_state(short_run, 300);
  CHECK_FALSE(no.steady);
  CHECK(no.steps == 300);
  CHECK_THROWS_AS((void)short_run.sampler(), invalid_argument);  // not started
  auto sim = make();
  const SteadyStateRun yes = run_to_steady_state(sim, 4000, {}, {0, 9}, 25);
  CHECK(yes.steady);
  CHECK(yes.steps < 4000);
  sim.run(500);
  // Sampled after the transient. The exact density of the slab at x, t is
  // n(x, t) = Gamma / sigma sqrt(pi / 2) erfc(x / (sqrt 2 sigma t)) (molecules at x left the
  // face at t - x / v_x >= 0); averaged over the far cell and the 500 sampled steps it is
  // still ~1.5 % below n0 / 2 there. Sampling error ~0.3 %; 4 sigma.
  const double sigma = std::sqrt(kb * t0 / m);
  const double gamma = inflow_number_flux(n0, t0, m, Vec3::Zero(), Vec3::UnitX());
  double exact = 0;
  for (long long j = yes.steps + 1; j <= yes.steps + 500; ++j)
    for (int k = 0; k < 10; ++k) {
      const double x = 0.45 + 0.005 * (k + 0.5), t = static_cast<double>(j) * dt;
      exact += gamma / sigma * std::sqrt(std::numbers::pi / 2) * std::erfc(x / (std::numbers::sqrt2 * sigma * t));
    }
  exact /= 5000.0;
  const CellFields f = sim.sampler().mean(9), e = sim.sampler().standard_error(9);
  MESSAGE("run_to_steady_state: steady after ", yes.steps, " steps; far cell n / exact = ", f.number_density / exact,
          " (exact / (n0/2) = ", exact / (0.5 * n0), ", error ", e.number_density / exact, ")");
  CHECK(e.number_density < 0.005 * exact);
  CHECK(std::abs(f.number_density - exact) < 4 * e.number_density);
}

TEST_CASE("near_field_quantities: the weighted count within a radius of the axis and probe-cell populations") {
  // A collisionless argon jet from a disk at x = 0.8 m into a radially weighted axisymmetric
  // grid (weights r / R, so the weighted count differs from the plain one); after 20 steps
  // the quantities are counted by hand from the store: molecules sit at (x, r, 0).
  const Mixture mix{{species("Ar"), 1.0}};
  const double m = mix[0].mass;
  const AxisymmetricGrid grid(0.0, 1.0, 1.0, {5, 5}, true);
  const DiskInflow jet(Vec3(0.8, 0, 0), -Vec3::UnitX(), 0.6, {InflowState{1e18, 300.0, Vec3(-400.0, 0, 0)}}, m);
  const double dt = 2e-5;
  Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{dt, jet.number_rate() * dt / 150.0, 5}, jet,
           BoxWalls(grid, Specular{}).vacuum(0, Side::lower).vacuum(0, Side::upper).vacuum(1, Side::upper));
  sim.run(20);
  const double radius = 0.35;
  const std::vector<std::uint32_t> probes{grid.cell_of(0.5, 0.1, 0), grid.cell_of(0.5, 0.5, 0),
                                          grid.cell_of(0.5, 0.1, 0)};  // listed twice: both slots
  double inside = 0, inside_plain = 0;
  std::vector<double> population(sim.cell_count(), 0.0);
  const auto& st = sim.store();
  bool meridian = true;
  for (Index i = 0; i < st.size(); ++i) {
    const std::uint32_t c = st.cell(i);
    if (c >= sim.cell_count()) continue;
    meridian = meridian && st.position(i)[2] == 0.0;
    population[c] += 1.0;
    if (st.position(i)[1] < radius) {
      inside += grid.weight_factor(c);
      inside_plain += 1.0;
    }
  }
  REQUIRE(meridian);
  REQUIRE(inside_plain > 100);
  REQUIRE(inside < 0.9 * inside_plain);  // the weights matter
  const std::vector<double> q = near_field_quantities(sim, radius, probes);
  REQUIRE(q.size() == 4);
  CHECK(q[0] == inside);  // the same sum in the same order: exact
  for (std::size_t k = 0; k < probes.size(); ++k) CHECK(q[1 + k] == population[probes[k]]);
  CHECK(q[1] > 0);
  CHECK(q[1] == q[3]);
  std::vector<double> buffer(4, -1.0);
  near_field_quantities(sim, radius, probes, buffer);
  CHECK(buffer == q);
  CHECK_THROWS_AS(near_field_quantities(sim, 0.0, probes, buffer), invalid_argument);
  const std::vector<std::uint32_t> outside{sim.cell_count()};
  CHECK_THROWS_AS((void)near_field_quantities(sim, radius, outside), invalid_argument);
  std::vector<double> short_buffer(2);
  CHECK_THROWS_AS(near_field_quantities(sim, radius, probes, short_buffer), invalid_argument);
}
