// Neighbour search: the Verlet list holds exactly the pairs within R_i + R_j + skin
// (polydisperse, periodic), is rebuilt only after a grain moves more than half the skin,
// and contact histories survive rebuilds and cell sorts.
#include <doctest/doctest.h>

#include <cmath>
#include <regolith/grain.hpp>
#include <set>
#include <utility>

using namespace regolith;
using namespace regolith::grain;

TEST_CASE("The half Verlet list equals the brute-force set of pairs within R_i + R_j + skin") {
  Grains g;
  const Domain dom{Vec3::Zero(), Vec3(10e-3, 8e-3, 6e-3), {true, false, true}};
  for (std::uint32_t i = 0; i < 600; ++i) {
    Rng rng(3, 0, i);
    const Vec3 x(rng.uniform(0, 10e-3), rng.uniform(-1e-3, 9e-3), rng.uniform(0, 6e-3));  // some beyond the y range
    g.add({.position = x, .radius = rng.uniform(0.1e-3, 0.4e-3), .frozen = (i % 7 == 0)}, 2700.0);
  }
  const double skin = 0.05e-3;
  VerletList list;
  list.build(g, dom, skin);
  std::set<std::pair<Index, Index>> listed, brute;
  for (Index i = 0; i < g.size(); ++i)
    for (std::int32_t k = list.row_begin(i); k < list.row_end(i); ++k) {
      CHECK(list.partner(k) > i);
      listed.insert({i, list.partner(k)});
    }
  const MinimumImage image(dom);
  for (Index i = 0; i < g.size(); ++i)
    for (Index j = i + 1; j < g.size(); ++j) {
      if (g.frozen(i) && g.frozen(j)) continue;
      Vec3 d = g.position(i) - g.position(j);
      image.apply(d.data());
      const double cut = g.radius(i) + g.radius(j) + skin;
      if (d.squaredNorm() < cut * cut) brute.insert({i, j});
    }
  CHECK(brute.size() > 100);
  CHECK(listed == brute);
  // the transpose names every entry once, under its partner
  Index seen = 0;
  for (Index j = 0; j < g.size(); ++j)
    for (std::int32_t m = list.transpose_offsets()[j]; m < list.transpose_offsets()[j + 1]; ++m) {
      CHECK(list.partner(list.transpose_entries()[m]) == j);
      ++seen;
    }
  CHECK(seen == list.size());
}

TEST_CASE("The list is rebuilt only once some grain has moved more than half the skin") {
  DemSettings s;
  s.time_step = 1e-6;
  s.domain = {Vec3::Constant(-1e-2), Vec3::Constant(1e-2)};
  s.skin = 1e-4;
  Dem<> sim({Material::lunar_regolith()}, s);
  const double v = 1.0;  // m/s: 1e-6 m per step, half skin after 50 steps
  sim.insert({.position = Vec3(-3e-3, 0, 0), .velocity = Vec3(v, 0, 0), .radius = 0.5e-3});
  sim.insert({.position = Vec3(3e-3, 0, 0), .radius = 0.5e-3});
  sim.step();  // the first step builds the list
  CHECK(sim.rebuild_count() == 1);
  sim.run(48);  // moved 49e-6 m < skin / 2
  CHECK(sim.rebuild_count() == 1);
  sim.run(2);  // 51e-6 m > skin / 2
  CHECK(sim.rebuild_count() == 2);
}

namespace {
// 300 frictional, strongly damped grains in touching layers in a box, shaken and pushed
// into a corner by a strong tilted gravity: many sticking and sliding contacts.
template <class Sim>
void fill_box(Sim& sim) {
  for (std::uint32_t i = 0; i < 300; ++i) {
    Rng rng(5, 0, i);
    const int ix = static_cast<int>(i % 10), iy = static_cast<int>((i / 10) % 10), iz = static_cast<int>(i / 100);
    sim.insert({.position = Vec3(1.0e-3 * ix, 1.0e-3 * iy, 0.5e-3 + 1.0e-3 * iz) + 1e-6 * rng.isotropic(),
                .velocity = 0.05 * rng.isotropic(),
                .radius = rng.uniform(0.45e-3, 0.5e-3)});
  }
}
}  // namespace

TEST_CASE("Contact histories survive list rebuilds and cell sorts") {
  Material mat = Material::lunar_regolith();
  mat.friction = 0.5;
  mat.restitution = 0.3;
  auto make = [&](double skin, int sort_every) {
    DemSettings s;
    s.time_step = 2e-6;
    s.domain = {Vec3(-0.6e-3, -0.6e-3, 0), Vec3(10.5e-3, 10.5e-3, 8e-3)};
    s.skin = skin;
    s.sort_every = sort_every;
    Dem<LinearSpringDashpot, VelocityVerlet, Gravity> sim({mat}, s, {}, {}, Gravity{Vec3(8.0, 5.0, -40.0)});
    sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
    sim.add_wall(Wall::contact(Vec3(-0.6e-3, 0, 0), Vec3::UnitX()));
    sim.add_wall(Wall::contact(Vec3(10.5e-3, 0, 0), -Vec3::UnitX()));
    sim.add_wall(Wall::contact(Vec3(0, -0.6e-3, 0), Vec3::UnitY()));
    sim.add_wall(Wall::contact(Vec3(0, 10.5e-3, 0), -Vec3::UnitY()));
    fill_box(sim);
    return sim;
  };
  // Both runs sort the grains at their first build (so they start from the same cell
  // order, not from the fill order): steady then never again, busy at every rebuild.
  auto steady = make(2e-3, 1 << 30);  // wide skin, sorted once
  auto busy = make(2e-6, 1);          // rebuilt every step or two and re-sorted each time
  // The packing is chaotic: round-off from the changed summation order after a sort grows
  // ~100x per 500 steps once the pile is loaded (measured: 6e-18 m at 2000 steps, 1e-14 m
  // at 3000, 5e-10 m at 4000), so compare after 3000 steps. A history lost at rebuilds
  // moves grains by 4e-5 m by then (measured with the carry-over disabled).
  const int steps = 3000;
  steady.run(steps);
  busy.run(steps);
  CHECK(steady.rebuild_count() < steps / 100);
  CHECK(busy.rebuild_count() > steps / 5);
  // sticking contacts carry history at the end
  Index loaded = 0;
  steady.for_each_contact([&](Index, Index j, std::int32_t, const ContactState&, const auto&, const Vec3& h) {
    loaded += (j >= 0 && h.norm() > 1e-9);
  });
  MESSAGE("contacts " << steady.contact_count() << ", with history " << loaded);
  CHECK(loaded > 100);
  // same trajectories up to round-off (pairs flip orientation when sorted)
  double worst = 0.0;
  for (Index i = 0; i < steady.grains().size(); ++i) {
    const Index k = busy.grains().find(steady.grains().id(i));
    REQUIRE(k >= 0);
    worst = std::max(worst, (steady.grains().position(i) - busy.grains().position(k)).norm());
    const auto id = steady.grains().id(i);
    (void)id;
  }
  MESSAGE("largest position difference " << worst << " m after " << steps << " steps");
  CHECK(worst < 1e-12);  // a lost history would move grains by ~|xi| ~ 1e-7 m
  // and a pair's history is the same seen from either store
  steady.for_each_contact([&](Index i, Index j, std::int32_t, const ContactState&, const auto&, const Vec3& h) {
    if (j < 0) return;
    const Vec3 hb = busy.pair_history(steady.grains().id(i), steady.grains().id(j));
    CHECK((h - hb).norm() <= 1e-6 * h.norm() + 1e-15);
  });
}
