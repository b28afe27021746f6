// The equilibrium limit of collision-dominated cells (equilibrium_limit.hpp): exact
// conservation, the equipartition temperature and Maxwell/Boltzmann distributions after one
// relaxation, and its use inside Dsmc.
#include <doctest/doctest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <cmath>
#include <regolith/gas.hpp>
#include <vector>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::rel;
using regolith::test::relative_error;

namespace {
constexpr double kb = constants::boltzmann;

// One cell of an anisotropic, drifting N2 + Ar mixture with cold rotation.
ParticleStore make_cell(std::size_t n, Rng& rng, double m_n2, double m_ar) {
  ParticleStore s(1.0, StoreLayout{true, 0, true});
  for (std::size_t i = 0; i < n; ++i) {
    Molecule mol;
    const bool n2 = i % 3 != 0;
    const double m = n2 ? m_n2 : m_ar;
    mol.species = n2 ? 0 : 1;
    mol.v[0] = 300.0 + std::sqrt(kb * 600.0 / m) * rng.normal();
    mol.v[1] = std::sqrt(kb * 200.0 / m) * rng.normal();
    mol.v[2] = -50.0 + std::sqrt(kb * 200.0 / m) * rng.normal();
    mol.e_rot = n2 ? kb * 100.0 * rng.exponential() : 0.0;
    mol.cell = 0;
    s.insert(mol);
  }
  return s;
}

struct Totals {
  double mass = 0, energy = 0, scale = 0;
  Vec3 momentum = Vec3::Zero();
};
Totals totals(ParticleStore& s, const std::vector<double>& mass) {
  Totals t;
  for (Index i = 0; i < static_cast<Index>(s.size()); ++i) {
    const double m = mass[static_cast<std::size_t>(s.species(i))];
    const double* v = s.velocity(i);
    const Vec3 u(v[0], v[1], v[2]);
    t.mass += m;
    t.momentum += m * u;
    t.scale += m * u.norm();
    t.energy += 0.5 * m * u.squaredNorm() + *s.rotational_energy(i);
  }
  return t;
}
double chi_square_p(double chi2, double dof) {
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(dof), chi2));
}
}  // namespace

TEST_CASE("the equilibrium limit conserves mass, momentum and energy to round-off") {
  const double m_n2 = species("N2").mass, m_ar = species("Ar").mass;
  const std::vector<double> mass{m_n2, m_ar};
  const std::vector<int> dof{2, 0};
  for (std::size_t n : {3u, 7u, 40u, 1000u}) {
    Rng rng(5, n);
    ParticleStore s = make_cell(n, rng, m_n2, m_ar);
    const Totals before = totals(s, mass);
    relax_to_equilibrium(s, 0, static_cast<Index>(n), mass, dof, rng);
    const Totals after = totals(s, mass);
    CHECK(after.mass == before.mass);
    CHECK((after.momentum - before.momentum).norm() < 1e-12 * before.scale);
    CHECK(std::abs(after.energy - before.energy) < 1e-12 * before.energy);
  }
}

TEST_CASE("after one equilibrium relaxation the cell is Maxwellian at the equipartition temperature") {
  // Thermal energy per molecule: N2 (2/3 of them) 3/2 k (600+200+200)/3 + k 100, Ar 3/2 k 333.3;
  // shared over 3 + 2 (2/3) = 13/3 degrees of freedom: T_eq = 2 E / (13/3 k).
  const double m_n2 = species("N2").mass, m_ar = species("Ar").mass;
  const std::vector<double> mass{m_n2, m_ar};
  const std::vector<int> dof{2, 0};
  const std::size_t n = 30000;
  Rng rng(9, 1);
  ParticleStore s = make_cell(n, rng, m_n2, m_ar);
  relax_to_equilibrium(s, 0, static_cast<Index>(n), mass, dof, rng);
  // The energy actually drawn in make_cell (not its expectation) sets T_eq.
  const Totals t = totals(s, mass);
  const Vec3 drift = t.momentum / t.mass;
  const double thermal = t.energy - 0.5 * t.mass * drift.squaredNorm();
  const double n_rot = 2.0 * (static_cast<double>(n) - static_cast<double>((n + 2) / 3));
  const double t_eq = 2.0 * thermal / (kb * (3.0 * static_cast<double>(n) + n_rot));
  CHECK(t_eq == rel(2.0 * (1.5 * 333.333 + 100.0 * 2.0 / 3.0) / (13.0 / 3.0), 0.02));

  // Per axis temperatures of N2: each is chi-square with N_N2 dof, sigma sqrt(2/N_N2) = 1 %;
  // rotation: mean of exponentials, sigma 1/sqrt(N_N2) = 0.7 %. 4 sigma.
  Vec3 mc2 = Vec3::Zero();
  double rot = 0;
  std::vector<double> u;  // standardised x velocities of N2
  for (Index i = 0; i < static_cast<Index>(n); ++i) {
    if (s.species(i) != 0) continue;
    const double* v = s.velocity(i);
    for (int d = 0; d < 3; ++d) mc2[d] += m_n2 * (v[d] - drift[d]) * (v[d] - drift[d]);
    rot += *s.rotational_energy(i);
    u.push_back((v[0] - drift[0]) / std::sqrt(kb * t_eq / m_n2));
  }
  const double n_n2 = static_cast<double>(u.size());
  for (int d = 0; d < 3; ++d) CHECK(mc2[d] / (n_n2 * kb) == rel(t_eq, 4 * std::sqrt(2.0 / n_n2)));
  CHECK(rot / (n_n2 * kb) == rel(t_eq, 4 / std::sqrt(n_n2)));

  // Chi-square of the standardised velocities against N(0, 1) in 20 equiprobable bins.
  const int bins = 20;
  std::vector<double> count(bins, 0.0);
  for (double x : u) {
    const double p = 0.5 * std::erfc(-x / std::sqrt(2.0));
    ++count[static_cast<std::size_t>(std::min(bins - 1, static_cast<int>(p * bins)))];
  }
  double chi2 = 0;
  const double expected = n_n2 / bins;
  for (double c : count) chi2 += (c - expected) * (c - expected) / expected;
  CHECK(chi_square_p(chi2, bins - 1) > 1e-3);
}

TEST_CASE("Dsmc with an equilibrium limit relaxes a dense anisotropic cell in one step, any thread count") {
  const Mixture mix{{species("N2"), 1.0}};
  CartesianGrid3 grid(Vec3::Zero(), Vec3(1e-4, 1e-4, 1e-4), {2, 2, 2});
  auto run = [&](double limit, int threads) {
    ScopedThreads guard(threads);
    Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{1e-6, 1e6, 3, limit},
             BoxBoundary::all(grid, Face::periodic));
    // n = 2.4e22: a few candidate pairs per molecule in a 1 us step (limit 1); 3000 molecules per cell.
    sim.load(GasState{.number_density = 2.4e22,
                      .temperature = 300.0,
                      .rotational_temperature = 100.0,
                      .vibrational_temperature = std::nullopt,
                      .axis_temperatures = Vec3(600.0, 150.0, 150.0)});
    sim.step();
    return sim;
  };
  const auto limited = run(1.0, 1);
  CHECK(limited.last_equilibrium_cells() == 8);
  const CellFields f = limited.domain_fields();
  // Energy per molecule 3/2 k 300 + k 100 over 5/2 k: T_eq = 220 K; 24000 molecules:
  // per-axis sigma ~ 0.9 %, rotation ~ 0.9 %; 4 sigma.
  for (int d = 0; d < 3; ++d) CHECK(f.t_axis[d] == rel(220.0, 0.036));
  CHECK(f.t_rot == rel(220.0, 0.036));

  const auto one = run(1.0, 1), two = run(1.0, 2);
  bool same = one.store().size() == two.store().size();
  for (Index i = 0; same && i < static_cast<Index>(one.store().size()); ++i)
    for (int d = 0; d < 3; ++d) same = same && one.store().velocity(i)[d] == two.store().velocity(i)[d];
  CHECK(same);
}

TEST_CASE("a negative equilibrium limit is refused") {
  const Mixture mix{{species("Ar"), 1.0}};
  CartesianGrid3 grid(Vec3::Zero(), Vec3(1, 1, 1), {1, 1, 1});
  CHECK_THROWS_AS(
      Dsmc(grid, mix, Vhs(mix), NoInternal{}, DsmcSettings{1e-6, 1e9, 3, -1.0}, BoxBoundary::all(grid, Face::periodic)),
      regolith::invalid_argument);
}
