// Relaxation to equilibrium: translational anisotropy of Maxwell molecules (exact rate
// p/mu), rotational relaxation with Larsen-Borgnakke against an independently integrated
// Jeans equation, and Boltzmann distributions of the internal modes at equilibrium.
//
// Physics tests run on one thread (the thread-count invariance has its own test): on a
// 2-core machine with oversubscribed cores every OpenMP barrier can wait a whole scheduler time slice.
#include <doctest/doctest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <numbers>
#include <regolith/gas.hpp>

#include <vector>
#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::relative_error;

namespace {
double chi_square_p(double chi2, double dof) {
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(dof), chi2));
}
// Bird (4.64) with (3.74)/(4.62): the closed forms, written out here independently of the library.
double nu_vhs(const Species& s, double n, double t) {
  return 4.0 * s.diameter * s.diameter * n * std::sqrt(std::numbers::pi * constants::boltzmann * s.t_ref / s.mass) *
         std::pow(t / s.t_ref, 1.0 - s.omega);
}
double mu_vhs(const Species& s, double t) {
  return 15.0 * std::sqrt(s.mass * constants::boltzmann * s.t_ref / std::numbers::pi) /
         (2.0 * (5.0 - 2.0 * s.omega) * (7.0 - 2.0 * s.omega) * s.diameter * s.diameter) *
         std::pow(t / s.t_ref, s.omega);
}
// Least-squares slope of y(x).
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}
}  // namespace

TEST_CASE("Anisotropy of Maxwell molecules (VHS omega = 1) decays as exp(-t p / mu) within 3%") {
  ScopedThreads serial(1);
  Species maxwell = species("Ar");
  maxwell.name = "Ar-Maxwell";
  maxwell.omega = 1.0;
  const double n = 1e21, t = 300.0;
  const double tau = mu_vhs(maxwell, t) / (n * constants::boltzmann * t);  // mu / p
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(4e-3), {10, 10, 10});
  const double weight = n * grid.bounds().volume() / 200000.0;
  Dsmc sim(grid, Mixture(maxwell), Vhs(Mixture(maxwell)), NoInternal{}, DsmcSettings{tau / 25.0, weight, 21},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n, .temperature = t, .axis_temperatures = Vec3(750.0, 75.0, 75.0)});
  // 200000 molecules: each T_k has sigma T sqrt(2/N) = 0.95 K at 300 K; the anisotropy
  // T_x - (T_y + T_z)/2 falls from 675 K to 150 K over 1.5 tau; the fitted slope of its
  // logarithm over 39 points has a statistical sigma ~0.5% (the noise is correlated in
  // time, so take the end-point error, 0.8% / 1.5), so 3% is > 5 sigma.
  std::vector<double> ts, logs;
  for (int k = 0; k <= 38; ++k) {
    const CellFields f = sim.domain_fields();
    ts.push_back(sim.time());
    logs.push_back(std::log(f.t_axis[0] - 0.5 * (f.t_axis[1] + f.t_axis[2])));
    sim.step();
  }
  const double tau_measured = -1.0 / slope(ts, logs);
  CAPTURE(tau_measured);
  CAPTURE(tau);
  CHECK(relative_error(tau_measured, tau) < 0.03);
  // The temperature itself is conserved by elastic collisions.
  CHECK(relative_error(sim.domain_fields().t_tr, 300.0) < 0.01);
}

TEST_CASE(
    "Larsen-Borgnakke rotational relaxation follows the Jeans equation with Z_rot (zeta_t+zeta_r)/zeta_t within 5%") {
  ScopedThreads serial(1);
  const Species n2 = species("N2");  // Z_rot = 5, omega = 0.74, zeta_rot = 2
  const Mixture mix(n2);
  const double n = 1e21, t0 = 600.0, r0 = 100.0;
  const std::uint64_t seed = 9;
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(4e-3), {10, 10, 10});
  const double weight = n * grid.bounds().volume() / 100000.0;
  const double nu0 = nu_vhs(n2, n, t0);
  const double dt = 0.1 / nu0;
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix, /*vibration=*/false), DsmcSettings{dt, weight, seed},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n, .temperature = t0, .rotational_temperature = r0});
  CAPTURE(seed);
  const CellFields f0 = sim.domain_fields();

  // Reference: dR/dt = nu(T)/Z_rot * zeta_t/(zeta_t + zeta_r) * (T - R), with
  // T = T0 + (zeta_r/3)(R0 - R) (energy), zeta_t = 5 - 2 omega, integrated by odeint from
  // the loaded gas's own temperatures.
  const double zeta_t = 5.0 - 2.0 * n2.omega, zeta_r = 2.0;
  const double tt0 = f0.t_tr, rr0 = f0.t_rot;
  auto t_of = [&](double r) { return tt0 + (zeta_r / 3.0) * (rr0 - r); };
  auto rhs = [&](const std::vector<double>& y, std::vector<double>& dy, double) {
    const double tt = t_of(y[0]);
    dy[0] = nu_vhs(n2, n, tt) / n2.z_rot * zeta_t / (zeta_t + zeta_r) * (tt - y[0]);
  };
  // Time for T - R to fall to 1/e of its start: ODE vs simulation.
  const double target = std::exp(-1.0) * (tt0 - rr0);
  std::vector<double> y{rr0};
  double t_ode = 0;
  {
    using namespace boost::numeric::odeint;
    auto stepper = make_dense_output(1e-10, 1e-10, runge_kutta_dopri5<std::vector<double>>());
    stepper.initialize(y, 0.0, dt);
    while (t_of(stepper.current_state()[0]) - stepper.current_state()[0] > target) stepper.do_step(rhs);
    // Bisect inside the last step with dense output.
    double lo = stepper.previous_time(), hi = stepper.current_time();
    std::vector<double> yy(1);
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      stepper.calc_state(mid, yy);
      (t_of(yy[0]) - yy[0] > target ? lo : hi) = mid;
    }
    t_ode = 0.5 * (lo + hi);
  }
  // 100000 molecules: T - R carries sigma ~ 1.5 K against a slope of ~(T0-R0)/(e tau),
  // i.e. ~0.4% of the crossing time, so 5% is > 10 sigma.
  double prev_gap = tt0 - rr0, prev_t = 0;
  double t_sim = -1;
  for (int k = 0; k < 400 && t_sim < 0; ++k) {
    sim.step();
    const CellFields f = sim.domain_fields();
    const double gap = f.t_tr - f.t_rot;
    if (gap <= target) t_sim = prev_t + (sim.time() - prev_t) * (prev_gap - target) / (prev_gap - gap);
    prev_gap = gap;
    prev_t = sim.time();
  }
  REQUIRE(t_sim > 0);
  CAPTURE(t_ode * nu0);
  CAPTURE(t_sim);
  CAPTURE(t_ode);
  // (Taking Z_rot = 5 as the Jeans number instead would predict a 36% shorter time.)
  CHECK(relative_error(t_sim, t_ode) < 0.05);
}

TEST_CASE("At equilibrium rotational energies and discrete vibrational levels follow Boltzmann distributions") {
  ScopedThreads serial(1);
  Species n2 = species("N2");
  n2.z_vib = 5.0;  // fast vibrational relaxation so the test equilibrates in ~100 collisions
  const Mixture mix(n2);
  const double n = 1e21;
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(4e-3), {8, 8, 8});
  const double weight = n * grid.bounds().volume() / 40000.0;
  const double nu = nu_vhs(n2, n, 2000.0);
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{0.5 / nu, weight, 99},
           BoxBoundary::all(grid, Face::periodic));
  // All energy starts translational: the internal modes are filled only by LB collisions.
  sim.load(GasState{
      .number_density = n, .temperature = 4000.0, .rotational_temperature = 0.0, .vibrational_temperature = 0.0});
  sim.run(300);  // ~150 collisions per molecule
  const CellFields f = sim.domain_fields();
  const double t = f.t_tr;
  CAPTURE(t);
  // T_rot from 40000 molecules: sigma 0.5%; T_vib from ~5000 excited ones: sigma ~1.3%.
  CHECK(relative_error(f.t_rot, t) < 0.025);
  CHECK(relative_error(f.t_vib, t) < 0.05);
  const auto& st = sim.store();
  const double kb = constants::boltzmann;
  {  // rotational energy: exponential with mean kT (zeta_rot = 2), 20 equal-probability bins
    std::vector<double> counts(20, 0.0);
    for (Index i = 0; i < st.size(); ++i) {
      const double cdf = -std::expm1(-st.rotational_energy_of(i) / (kb * t));
      counts[std::min<std::size_t>(19, static_cast<std::size_t>(cdf * 20))] += 1;
    }
    const double expected = static_cast<double>(st.size()) / 20.0;
    double chi2 = 0;
    for (const double c : counts) chi2 += (c - expected) * (c - expected) / expected;
    CAPTURE(chi2);
    CHECK(chi_square_p(chi2, 19) > 1e-3);
  }
  {  // vibrational levels: geometric with ratio exp(-Theta_v/T)
    const double r = std::exp(-n2.vib_temperatures[0] / t);
    std::vector<double> counts(4, 0.0), probs(4, 0.0);
    for (Index i = 0; i < st.size(); ++i) counts[std::min<std::size_t>(3, st.vibrational_levels(i)[0])] += 1;
    for (int l = 0; l < 3; ++l) probs[static_cast<std::size_t>(l)] = (1 - r) * std::pow(r, l);
    probs[3] = std::pow(r, 3);
    double chi2 = 0;
    for (std::size_t l = 0; l < 4; ++l) {
      const double e = probs[l] * static_cast<double>(st.size());
      chi2 += (counts[l] - e) * (counts[l] - e) / e;
    }
    CAPTURE(chi2);
    CHECK(counts[1] > 1000);
    CHECK(chi_square_p(chi2, 3) > 1e-3);
  }
}
