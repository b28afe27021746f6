// The seams the two-way coupling uses: the operator-split kick, per-grain
// columns that follow reorders, persistent ids, grains inserted mid-run, the dissipation
// account, and the stable step asked for a size not yet inserted.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <algorithm>
#include <cmath>
#include <regolith/grain.hpp>
#include <set>
#include <utility>
#include <vector>

using namespace regolith;
using namespace regolith::grain;

namespace {
using Plain = Dem<LinearSpringDashpot, VelocityVerlet>;
using Fielded = Dem<LinearSpringDashpot, VelocityVerlet, FieldForce>;

Vec3 momentum(const Grains& g) {
  Vec3 p = Vec3::Zero();
  for (Index i = 0; i < g.size(); ++i) p += g.mass(i) * g.velocity(i);
  return p;
}

// A dilute periodic gas of n^3 polydisperse grains with random velocities and spins.
template <class Sim>
void fill_gas(Sim& sim, int n, double box, double radius, double speed, std::uint64_t seed) {
  std::uint32_t k = 0;
  for (int ix = 0; ix < n; ++ix)
    for (int iy = 0; iy < n; ++iy)
      for (int iz = 0; iz < n; ++iz, ++k) {
        Rng rng(seed, 0, k);
        sim.insert({.position = Vec3((ix + 0.5) * box / n, (iy + 0.5) * box / n, (iz + 0.5) * box / n),
                    .velocity = speed * rng.isotropic(),
                    .radius = radius * (0.9 + 0.2 * rng.uniform()),
                    .angular_velocity = 0.4 * speed / radius * rng.isotropic()});
      }
}

DemSettings gas_settings(double box) {
  DemSettings s;
  s.domain = {Vec3::Zero(), Vec3::Constant(box), {true, true, true}};
  s.skin = 0.1e-3;
  s.time_step = 1e-7;
  return s;
}

// Touching pairs (i < j) by brute force, minimum image.
std::set<std::pair<Index, Index>> touching_pairs(const Grains& g, const Domain& dom) {
  std::set<std::pair<Index, Index>> out;
  const MinimumImage image(dom);
  for (Index i = 0; i < g.size(); ++i)
    for (Index j = i + 1; j < g.size(); ++j) {
      if (g.frozen(i) && g.frozen(j)) continue;
      double d[3] = {g.position(i)[0] - g.position(j)[0], g.position(i)[1] - g.position(j)[1],
                     g.position(i)[2] - g.position(j)[2]};
      image.apply(d);
      const double rs = g.radius(i) + g.radius(j);
      if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rs * rs) out.insert({i, j});
    }
  return out;
}
}  // namespace

TEST_CASE("Dem::kick gives each grain exactly the impulse and heat; FieldForce lags half a step") {
  Material mat = Material::lunar_regolith();
  const double r = 0.5e-3, dt = 1e-6;
  const int k = 4;  // DEM steps per gas step

  SUBCASE("isolated grains: the kick is exact, the field force delivers (k - 1/2 + (n-1)/(2n)) / k") {
    DemSettings s;
    s.time_step = dt;
    s.domain = {Vec3::Constant(-0.1), Vec3::Constant(0.1)};
    s.skin = 1e-4;
    Fielded sim({mat}, s);
    sim.insert({.position = Vec3(-0.05, 0, 0), .radius = r});  // kicked
    sim.insert({.position = Vec3(0.05, 0, 0), .radius = r});   // pushed by FieldForce
    auto& field = sim.force<FieldForce>();
    field.resize(2);
    const double m = sim.grains().mass(0), cp = mat.specific_heat;
    Vec3 p_field_prev = Vec3::Zero();
    for (int n = 1; n <= 3; ++n) {
      // the gas gives up J_n = n * 1e-14 N s over the gas step k dt, as an impulse or a force
      const Vec3 J(n * 1e-14, -0.5e-14, 0.0);
      const double Q = n * 1e-9;  // J
      const double T0 = sim.grains().temperature(0);
      const Vec3 v0 = sim.grains().velocity(0);
      std::vector<Vec3> impulse = {J, Vec3::Zero()};
      std::vector<double> heat = {Q, 0.0};
      sim.kick(impulse, heat);
      field.force.col(1) = (J / (k * dt)).array();
      sim.run(k);
      // exact: v changes by J/m (to the round-off of v + J/m), T by Q/(m c_p)
      CHECK(((sim.grains().velocity(0) - v0) * m - J).norm() <= 1e-14 * J.norm());
      // (to the round-off of T0 + dT: ulp(200 K) = 2.8e-14 K)
      CHECK(std::abs(sim.grains().temperature(0) - T0 - Q / (m * cp)) <= 1e-13);
      const Vec3 p_field = m * sim.grains().velocity(1);
      const double delivered = (p_field - p_field_prev)[0] / J[0];
      p_field_prev = p_field;
      // FieldForce: the first half kick of run n uses the force stored at the end of run
      // n - 1 (F_{n-1}), so the grain gets F_n (k - 1/2) dt + F_{n-1} dt / 2 (runs 1, 2, 3:
      // 1.0, 0.9375, 0.9583 of it); the first run evaluates its forces first
      const double expected = n == 1 ? 1.0 : (n * (k - 0.5) + 0.5 * (n - 1)) / (n * k);
      CHECK(delivered == regolith::test::rel(expected, 1e-9));
    }
  }

  SUBCASE("a colliding gas: total momentum changes by the sum of the impulses over run(k) cycles") {
    const double box = 3.5e-3;  // 0.1 mm gaps: collisions within a few cycles
    Plain sim({mat}, gas_settings(box));
    fill_gas(sim, 5, box, 0.3e-3, 0.5, 11);
    sim.set_time_step(sim.critical_time_step() / 10.0);
    const Index n = sim.grains().size();
    Vec3 total_j = Vec3::Zero();
    const Vec3 p0 = momentum(sim.grains());
    const long long rebuilds0 = sim.rebuild_count();
    sim.set_dissipation_account(true);  // evidence of collisions
    for (int cycle = 0; cycle < 20; ++cycle) {
      std::vector<Vec3> impulse(static_cast<std::size_t>(n));
      for (Index i = 0; i < n; ++i) {
        Rng rng(5, static_cast<std::uint64_t>(cycle), static_cast<std::uint32_t>(i));
        impulse[static_cast<std::size_t>(i)] = 1e-12 * rng.isotropic();
        total_j += impulse[static_cast<std::size_t>(i)];
      }
      sim.kick(impulse);
      sim.run(50);
    }
    CHECK(sim.total_dissipated() > 0.0);
    // pair forces cancel to round-off: the bar is 1e-9 of the impulses' scale (1e-12 N s per
    // grain), far below one grain's impulse and far above the double round-off of the sums
    CHECK((momentum(sim.grains()) - p0 - total_j).norm() <= 1e-9 * 1e-12 * std::sqrt(static_cast<double>(n)));
    // a kick neither rebuilds the list nor re-evaluates forces: the next step is the
    // fused Verlet step (rebuilds come from the skin budget only)
    MESSAGE("skin rebuilds during the kicked run: " << sim.rebuild_count() - rebuilds0);
    const long long before = sim.rebuild_count();
    sim.kick(std::vector<Vec3>(static_cast<std::size_t>(n), Vec3(1e-12, 0, 0)));
    sim.run(1);
    CHECK(sim.rebuild_count() == before);
  }

  SUBCASE("bad spans and temperatures are refused") {
    DemSettings s;
    s.time_step = dt;
    s.domain = {Vec3::Constant(-0.1), Vec3::Constant(0.1)};
    Plain sim({mat}, s);
    sim.insert({.radius = r});
    std::vector<Vec3> two(2, Vec3::Zero());
    CHECK_THROWS_AS(sim.kick(two), regolith::invalid_argument);
    std::vector<double> cool = {-1.0};  // J: far more than the grain's heat content
    CHECK_THROWS_AS(sim.kick({}, cool), regolith::numerical_error);
    CHECK(sim.grains().temperature(0) == 200.0);
  }
}

TEST_CASE("A registered column follows its grains through cell sorts and departures; ids map in O(1)") {
  Material mat = Material::lunar_regolith();
  DemSettings s;
  s.time_step = 2e-6;
  s.domain = {Vec3::Zero(), Vec3(10e-3, 10e-3, 30e-3), {true, true, false}};
  s.skin = 0.05e-3;
  s.sort_every = 1;  // sort at every rebuild
  Dem<LinearSpringDashpot, VelocityVerlet, Gravity> sim({mat}, s, {}, {}, Gravity{Vec3(0.3, 0.2, -9.0)});
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  sim.add_wall(Wall::outlet(Vec3(0, 0, 3.3e-3), -Vec3::UnitZ(), "top"));  // the top layer (3.47 mm) leaves
  std::uint32_t k = 0;
  for (int iz = 0; iz < 4; ++iz)
    for (int iy = 0; iy < 10; ++iy)
      for (int ix = 0; ix < 10; ++ix, ++k) {
        Rng rng(3, 0, k);
        sim.insert({.position = Vec3(0.99e-3 * (ix + 0.5), 0.99e-3 * (iy + 0.5), 0.5e-3 + 0.99e-3 * iz),
                    .velocity = 0.05 * rng.isotropic(),
                    .radius = rng.uniform(0.49e-3, 0.5e-3)});
      }
  const auto cell = sim.add_column<double>("cell", -1.0);
  const auto tag = sim.add_column<std::uint64_t>("tag");
  for (Index i = 0; i < sim.grains().size(); ++i) {
    sim.column(cell)[static_cast<std::size_t>(i)] = 1.5 * static_cast<double>(sim.grains().id(i));
    sim.column(tag)[static_cast<std::size_t>(i)] = 1000 + sim.grains().id(i);
  }
  CHECK_THROWS_AS(sim.add_column<double>("cell"), regolith::invalid_argument);
  CHECK(sim.columns().find<double>("cell").index == cell.index);
  const long long r0 = sim.rebuild_count();
  sim.run(1500);
  const Grains& g = sim.grains();
  MESSAGE("rebuilds (each with a sort): " << sim.rebuild_count() - r0 << ", left: " << sim.outlet_count(1));
  CHECK(sim.rebuild_count() - r0 >= 3);
  CHECK(sim.outlet_count(1) > 0);
  REQUIRE(sim.column(cell).size() == static_cast<std::size_t>(g.size()));
  bool reordered = false;
  for (Index i = 0; i < g.size(); ++i) {
    const std::uint64_t id = g.id(i);
    reordered = reordered || id != static_cast<std::uint64_t>(i);
    CHECK(sim.column(cell)[static_cast<std::size_t>(i)] == 1.5 * static_cast<double>(id));
    CHECK(sim.column(tag)[static_cast<std::size_t>(i)] == 1000 + id);
    CHECK(sim.index_of(id) == i);
  }
  CHECK(reordered);
  for (const Departure& d : sim.departures()) CHECK(sim.index_of(d.id) == -1);
  CHECK(sim.index_of(123456) == -1);
  // a grain inserted later takes the fill value
  const Index late = sim.insert({.position = Vec3(5e-3, 5e-3, 3.5e-3), .radius = 0.4e-3});
  CHECK(sim.column(cell)[static_cast<std::size_t>(late)] == -1.0);
  CHECK(sim.index_of(sim.grains().id(late)) == late);
}

TEST_CASE("Grains inserted mid-run are listed without a rebuild and collide as grains present from the start") {
  Material mat = Material::lunar_regolith();
  mat.restitution = 0.6;
  mat.friction = 0.3;
  const double box = 8e-3, r = 0.3e-3;
  DemSettings s = gas_settings(box);
  s.sort_every = 0;

  SUBCASE("every touching pair of a gas with inserted grains is seen, through the skin rebuilds") {
    Plain sim({mat}, s);
    fill_gas(sim, 5, box, r, 0.5, 21);
    sim.run(20);
    const long long r0 = sim.rebuild_count();
    // 40 grains inserted between runs, each 0.15 R from a grain (not touching, it overlaps none)
    const MinimumImage image(s.domain);
    for (int q = 0, tries = 0; q < 40; ++tries) {
      Rng rng(9, 1, static_cast<std::uint32_t>(tries));
      const Index near = static_cast<Index>(rng.uniform() * 100.0);
      const Vec3 at = sim.grains().position(near) + 1.95 * r * rng.isotropic();
      bool clear = true;
      for (Index j = 0; j < sim.grains().size() && clear; ++j) {
        double d[3] = {at[0] - sim.grains().position(j)[0], at[1] - sim.grains().position(j)[1],
                       at[2] - sim.grains().position(j)[2]};
        image.apply(d);
        const double rs = 0.8 * r + sim.grains().radius(j);
        clear = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > rs * rs;
      }
      if (!clear) continue;
      sim.insert({.position = at, .velocity = 0.5 * rng.isotropic(), .radius = 0.8 * r});
      if (q % 10 == 9) sim.run(5);
      ++q;
    }
    CHECK(sim.rebuild_count() == r0);  // no rebuild came from the inserts
    std::size_t checked = 0, pending_seen = 0;
    for (int round = 0; round < 40; ++round) {  // 2400 steps: grains move ~0.12 mm, beyond half the skin
      std::set<std::pair<Index, Index>> seen;
      sim.for_each_contact([&](Index i, Index j, std::int32_t entry, const ContactState&, const auto&, const auto&) {
        if (j >= 0) seen.insert({std::min(i, j), std::max(i, j)});
        pending_seen += (j >= 0 && entry < 0);
      });
      for (const auto& pr : touching_pairs(sim.grains(), s.domain)) {
        CHECK(seen.count(pr) == 1);
        ++checked;
      }
      sim.run(60);
    }
    MESSAGE("touching pairs checked: " << checked << ", pending pairs seen: " << pending_seen
                                       << ", rebuilds: " << sim.rebuild_count() - r0);
    CHECK(pending_seen > 0);
    CHECK(sim.rebuild_count() > r0);  // the skin budget rebuilt the list in the end
  }

  SUBCASE("a head-on impact with an inserted grain conserves momentum and rebounds with e") {
    // three free grains far apart; the third, inserted mid-run, hits the first head on
    Plain sim({mat}, s);
    sim.insert({.position = Vec3(2e-3, 4e-3, 4e-3), .radius = r});
    sim.insert({.position = Vec3(6e-3, 6e-3, 6e-3), .radius = r});
    sim.set_time_step(sim.critical_time_step() / 100.0);
    sim.run(10);
    const long long r0 = sim.rebuild_count();
    const double u = 0.2;
    const Index c =
        sim.insert({.position = Vec3(2e-3 + 2.0 * r + 0.01e-3, 4e-3, 4e-3), .velocity = Vec3(-u, 0, 0), .radius = r});
    CHECK(sim.contact_list().pending().size() == 1);
    const Vec3 p0 = momentum(sim.grains());
    sim.run(static_cast<long long>(0.01e-3 / u / sim.time_step()) + 10);  // the approach
    // the contact, however many steps of this dt it lasts, until the pair separates
    auto gap = [&] { return (sim.grains().position(c) - sim.grains().position(0)).norm() - 2.0 * r; };
    for (int k = 0; k < 10000 && gap() < 0.0; ++k) sim.run(10);
    REQUIRE(gap() > 0.0);
    CHECK(sim.rebuild_count() == r0);
    CHECK((momentum(sim.grains()) - p0).norm() <= 1e-12 * p0.norm());
    // equal masses: the relative velocity reverses with e (within 0.5% at dt = dt_crit/100,
    // the tolerance of the normal impact tests)
    const double rel = sim.grains().velocity(c)[0] - sim.grains().velocity(0)[0];
    CHECK(rel == regolith::test::rel(mat.restitution * u, 5e-3));
  }
}

TEST_CASE("The dissipation account equals the energy lost in a closed granular gas, to first order in dt") {
  Material mat = Material::lunar_regolith();
  mat.restitution = 0.7;
  mat.friction = 0.3;
  const double box = 8e-3, r = 0.25e-3;
  // the dashpots see the half-step velocity (velocity Verlet takes F(x_{n+1}, v_{n+1/2})),
  // so the booked c v^2 dt differs from the damping work the integrator does by O(dt):
  // first order. Measured (this set-up, 0.02 s, ~60 collisions per grain): relative
  // mismatch 3.3%, 1.3%, 0.56% at dt = 0.2, 0.1, 0.05 dt_crit (8 to 32 steps per contact)
  double mismatch[3];
  for (int level = 0; level < 3; ++level) {
    DemSettings s = gas_settings(box);
    Plain sim({mat}, s);
    fill_gas(sim, 6, box, r, 0.5, 7);
    sim.set_time_step(sim.critical_time_step() * 0.2 / (1 << level));
    sim.set_dissipation_account(true);
    const double e0 = sim.kinetic_energy() + sim.contact_energy();
    sim.run(static_cast<long long>(0.02 / sim.time_step()));
    const double lost = e0 - sim.kinetic_energy() - sim.contact_energy();
    CHECK(lost > 0.3 * e0);
    // every grain booked some, none negative
    for (const double d : sim.dissipated_energy()) CHECK(d >= 0.0);
    mismatch[level] = std::abs(sim.total_dissipated() - lost) / lost;
    MESSAGE("dt = " << sim.time_step() << " s: lost " << lost << " J, account " << sim.total_dissipated()
                    << " J, relative mismatch " << mismatch[level]);
  }
  CHECK(mismatch[0] < 0.05);
  CHECK(mismatch[2] < 0.01);
  // first order: halving dt halves the mismatch (measured 2.6 and 2.4; chaos makes the
  // trajectories differ between levels, so the bar is wide)
  CHECK(mismatch[0] / mismatch[1] == doctest::Approx(2.0).epsilon(0.5));
  CHECK(mismatch[1] / mismatch[2] == doctest::Approx(2.0).epsilon(0.5));
}

TEST_CASE("The dissipation account of one normal impact is 1/2 m* v^2 (1 - e^2), and resets") {
  for (const double e : {0.5, 0.8}) {
    Material mat = Material::lunar_regolith();
    mat.restitution = e;
    mat.friction = 0.0;
    DemSettings s;
    s.domain = {Vec3::Zero(), Vec3::Constant(8e-3)};
    s.time_step = 1e-7;
    const double r = 0.25e-3, v = 0.5;
    Plain sim({mat}, s);
    sim.insert({.position = Vec3(4e-3 - 1.01 * r, 4e-3, 4e-3), .velocity = Vec3(v, 0, 0), .radius = r});
    sim.insert({.position = Vec3(4e-3 + 1.01 * r, 4e-3, 4e-3), .velocity = Vec3(-v, 0, 0), .radius = r});
    sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));  // far away: a wall contact that never happens
    sim.set_time_step(sim.critical_time_step() / 100.0);
    sim.set_dissipation_account(true);
    const double e0 = sim.kinetic_energy();
    sim.run(static_cast<long long>(1e-4 / sim.time_step()));
    REQUIRE(sim.contact_count() == 0);
    const double m_eff = 0.5 * sim.grains().mass(0);
    const double closed = 0.5 * m_eff * (2 * v) * (2 * v) * (1.0 - e * e);
    // the closed form holds to the 0.5% of the impact tests; the account matches the
    // kinetic energy the integrator lost to O(dt) (0.3% at dt_crit/100)
    CHECK(sim.total_dissipated() == regolith::test::rel(closed, 5e-3));
    CHECK(sim.total_dissipated() == regolith::test::rel(e0 - sim.kinetic_energy(), 3e-3));
    // half to each partner
    CHECK(sim.dissipated_energy()[0] == regolith::test::rel(sim.dissipated_energy()[1], 1e-12));
    sim.reset_dissipation();
    CHECK(sim.total_dissipated() == 0.0);
  }
  // a law without the account's formulas is refused
  Dem<NoContact, VelocityVerlet> none({Material::lunar_regolith()}, DemSettings{});
  CHECK_THROWS_AS(none.set_dissipation_account(true), regolith::invalid_argument);
}

TEST_CASE("A sphere dropped on a contact wall books the wall contact's loss to the grain") {
  Material mat = Material::lunar_regolith();
  mat.restitution = 0.6;
  mat.friction = 0.0;
  DemSettings s;
  s.domain = {Vec3::Constant(-0.01), Vec3::Constant(0.01)};
  s.time_step = 1e-7;
  const double r = 0.5e-3, v = 0.3;
  Plain sim({mat}, s);
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  sim.insert({.position = Vec3(0, 0, 1.01 * r), .velocity = Vec3(0, 0, -v), .radius = r});
  sim.set_time_step(sim.critical_time_step() / 100.0);
  sim.set_dissipation_account(true);
  sim.run(static_cast<long long>(1e-4 / sim.time_step()));
  REQUIRE(sim.grains().velocity(0).z() > 0.0);
  const double m = sim.grains().mass(0);
  CHECK(sim.total_dissipated() == regolith::test::rel(0.5 * m * v * v * (1.0 - 0.36), 5e-3));
}

TEST_CASE("critical_step_for gives the stable step of a size before it is inserted") {
  Material mat = Material::lunar_regolith();
  DemSettings s;
  s.domain = {Vec3::Constant(-0.1), Vec3::Constant(0.1)};
  s.time_step = 1e-7;
  Plain sim({mat}, s);
  sim.insert({.radius = 1e-3});
  const double asked = sim.critical_step_for(0.2e-3);
  CHECK(asked < sim.critical_time_step());
  CHECK(sim.critical_step_for(2e-3) == sim.critical_time_step());  // a heavier grain does not limit it
  sim.insert({.position = Vec3(0.05, 0, 0), .radius = 0.2e-3});
  CHECK(sim.critical_time_step() == asked);
  CHECK_THROWS_AS((void)sim.critical_step_for(-1.0), regolith::invalid_argument);
}

TEST_CASE("grains without contacts wrap on periodic axes every step (no list build would do it)") {
  // A grain crossing a 10 um periodic box at 500 m/s moves 1 um per 2 ns step: after n steps
  // it sits at (x0 + v n dt) mod L, as a free particle on a torus, not outside the box.
  DemSettings s;
  s.time_step = 2e-9;
  s.domain = Domain{.lo = Vec3::Zero(), .hi = Vec3::Constant(10e-6), .periodic = {true, true, false}};
  Dem<NoContact, VelocityVerlet> dem({Material::lunar_regolith()}, s);
  dem.insert(GrainInit{.position = Vec3(5e-6, 5e-6, 5e-6), .velocity = Vec3(500.3, 300.7, 0), .radius = 0.5e-6});
  for (int k = 1; k <= 37; ++k) {
    dem.run(1);
    const Vec3 x = dem.grains().position(0);
    const double tx = 5e-6 + 500.3 * 2e-9 * k, ty = 5e-6 + 300.7 * 2e-9 * k;
    CHECK(x[0] == doctest::Approx(tx - 10e-6 * std::floor(tx / 10e-6)).epsilon(1e-9));
    CHECK(x[1] == doctest::Approx(ty - 10e-6 * std::floor(ty / 10e-6)).epsilon(1e-9));
    CHECK(x[2] == 5e-6);  // not periodic: untouched
  }
}
