// Conservation laws: every binary collision, and a closed periodic box over a long run.
#include <doctest/doctest.h>

#include <cmath>
#include <regolith/gas.hpp>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::relative_error;

namespace {
Mixture air_like_mixture() {
  return Mixture{
      {species("N2"), 0.3}, {species("O2"), 0.2}, {species("CO2"), 0.2}, {species("H2O"), 0.2}, {species("Ar"), 0.1}};
}
}  // namespace

TEST_CASE("Every collision of a mixture with internal modes conserves momentum and energy to 1e-12") {
  const Mixture mix = air_like_mixture();
  const Vss model(mix);
  // Z small so that most collisions exchange internal energy (2/Z_rot + 2*4/Z_vib <= 1).
  std::vector<Species> fast(mix.species().begin(), mix.species().end());
  for (auto& s : fast) {
    s.z_rot = 4.0;
    s.z_vib = 20.0;
  }
  const LarsenBorgnakke lb(fast);
  Rng rng(11, 0);
  const double kb = constants::boltzmann;
  double worst_p = 0, worst_e = 0;
  long long exchanged = 0;
  for (int k = 0; k < 1000000; ++k) {
    const int p = static_cast<int>(rng.below(mix.size())), q = static_cast<int>(rng.below(mix.size()));
    const Species &a = mix[static_cast<std::size_t>(p)], &b = mix[static_cast<std::size_t>(q)];
    const double t = rng.uniform(100.0, 5000.0);
    Vec3 v1 = rng.maxwellian(t, a.mass, Vec3(300, -50, 20)), v2 = rng.maxwellian(t, b.mass);
    double er1 = a.rotational_dof ? kb * t * rng.exponential() : 0.0;
    double er2 = b.rotational_dof ? kb * t * rng.exponential() : 0.0;
    std::array<std::uint16_t, max_vibrational_modes> l1{}, l2{};
    for (std::size_t j = 0; j < a.vib_temperatures.size(); ++j) l1[j] = static_cast<std::uint16_t>(rng.below(4));
    for (std::size_t j = 0; j < b.vib_temperatures.size(); ++j) l2[j] = static_cast<std::uint16_t>(rng.below(4));
    auto energy = [&](const Vec3& w1, const Vec3& w2) {
      double e = 0.5 * a.mass * w1.squaredNorm() + 0.5 * b.mass * w2.squaredNorm() + er1 + er2;
      for (std::size_t j = 0; j < a.vib_temperatures.size(); ++j) e += l1[j] * kb * a.vib_temperatures[j];
      for (std::size_t j = 0; j < b.vib_temperatures.size(); ++j) e += l2[j] * kb * b.vib_temperatures[j];
      return e;
    };
    const double e0 = energy(v1, v2);
    const double ei0 = er1 + er2;
    const Vec3 p0 = a.mass * v1 + b.mass * v2;
    const double p_scale = a.mass * v1.norm() + b.mass * v2.norm();
    binary_collision(model, lb, rng, v1.data(), v2.data(), InternalState{p, &er1, l1.data()},
                     InternalState{q, &er2, l2.data()});
    const double e1 = energy(v1, v2);
    if (er1 + er2 != ei0) ++exchanged;
    worst_p = std::max(worst_p, (a.mass * v1 + b.mass * v2 - p0).norm() / p_scale);
    worst_e = std::max(worst_e, std::abs(e1 - e0) / e0);
    REQUIRE(er1 >= 0.0);
    REQUIRE(er2 >= 0.0);
  }
  CHECK(worst_p < 1e-12);
  CHECK(worst_e < 1e-12);
  CHECK(exchanged > 200000);  // the internal modes really took part
}

TEST_CASE("Mass, momentum and energy of a closed periodic box stay constant through a long run") {
  ScopedThreads serial(1);  // physics, not threading (see test_threads.cpp)
  const Mixture mix = air_like_mixture();
  CartesianGrid3 grid(Vec3::Zero(), Vec3(4e-3, 4e-3, 4e-3), {8, 8, 8});
  const double n = 2e21, t = 800.0;
  const double weight = n * grid.bounds().volume() / 20000.0;
  const Species& n2 = mix[0];
  const double nu = vhs_collision_frequency(n2, n, t);
  Dsmc sim(grid, mix, Vss(mix), LarsenBorgnakke(mix), DsmcSettings{0.3 / nu, weight, 5},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n,
                    .temperature = t,
                    .drift = Vec3(150, -40, 10),
                    .rotational_temperature = 300,
                    .vibrational_temperature = 2000});
  const GasTotals t0 = sim.totals();
  sim.run(400);  // ~1.2e6 collisions
  const GasTotals t1 = sim.totals();
  CHECK(sim.total_collisions() > 1000000);
  CHECK(t1.molecules == t0.molecules);
  CHECK(relative_error(t1.mass, t0.mass) < 1e-14);
  CHECK((t1.momentum - t0.momentum).norm() / t0.momentum_scale < 1e-12);
  CHECK(std::abs(t1.energy() - t0.energy()) / t0.energy() < 1e-12);
  // The exchange did happen: rotation and vibration moved towards the translational mode.
  CHECK(t1.rotational_energy > 1.5 * t0.rotational_energy);
}

TEST_CASE("Specular walls conserve energy and molecules; they reverse only the normal velocity") {
  const Species ar = species("Ar");
  CartesianGrid3 grid(Vec3::Zero(), Vec3(1e-3, 2e-3, 3e-3), {2, 3, 4});
  Dsmc sim(grid, Mixture(ar), Vss(Mixture(ar)), NoInternal{}, DsmcSettings{2e-6, 1e10, 3},
           BoxBoundary::all(grid, Face::specular));
  sim.load(GasState{.number_density = 1e20, .temperature = 300});
  const GasTotals t0 = sim.totals();
  sim.run(200);  // molecules cross the box many times (c ~ 400 m/s, 0.4 mm a step... )
  const GasTotals t1 = sim.totals();
  CHECK(t1.molecules == t0.molecules);
  CHECK(std::abs(t1.energy() - t0.energy()) / t0.energy() < 1e-12);
  for (Index i = 0; i < sim.store().size(); ++i) {
    const Vec3 x = sim.store().position_vec(i);
    REQUIRE((x.array() >= 0.0).all());
    REQUIRE((x.array() <= grid.bounds().upper.array()).all());
  }
  BoxBoundary b = BoxBoundary::all(grid, Face::specular);
  double x[3] = {-0.2e-3, 2.5e-3, 1e-3}, v[3] = {-10, 20, 30};
  CHECK(b.after_move(x, v));
  CHECK(relative_error(x[0], 0.2e-3) < 1e-12);
  CHECK(relative_error(x[1], 1.5e-3) < 1e-12);
  CHECK(v[0] == 10);
  CHECK(v[1] == -20);
  CHECK(v[2] == 30);
  BoxBoundary pb = BoxBoundary::all(grid, Face::periodic);
  double y[3] = {-0.2e-3, 2.5e-3, 7e-3}, w[3] = {-10, 20, 30};
  CHECK(pb.after_move(y, w));
  CHECK(relative_error(y[0], 0.8e-3) < 1e-12);
  CHECK(relative_error(y[1], 0.5e-3) < 1e-12);
  CHECK(relative_error(y[2], 1e-3) < 1e-12);
  CHECK(w[0] == -10);
}
