// Same seed, same results for any thread count: the pair forces are computed once per
// half-list entry and their reactions gathered per grain in a fixed order. Dem::run fuses
// the last pass of a step with the first of the next: it must give the state of single
// steps bit for bit. Pairs across a periodic boundary see the same force as inside.
#include <doctest/doctest.h>

#include <regolith/grain.hpp>

using namespace regolith;
using namespace regolith::grain;

namespace {
using Pile = Dem<LinearSpringDashpot, VelocityVerlet, Gravity>;

Pile make_pile(bool with_outlet) {
  Material mat = Material::lunar_regolith();
  mat.friction = 0.4;
  DemSettings s;
  s.time_step = 2e-6;
  s.domain = {Vec3::Zero(), Vec3(20e-3, 20e-3, 30e-3), {true, true, false}};
  s.skin = 0.1e-3;
  s.sort_every = 3;
  Pile sim({mat}, s, {}, {}, Gravity{Vec3(0.5, 0, -9.0)});
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  sim.add_wall(Wall::elastic(Vec3(0, 0, 30e-3), -Vec3::UnitZ()));
  // grains thrown above 8.3 mm by the burst leave (the top layer starts at 8.46 mm)
  if (with_outlet) sim.add_wall(Wall::outlet(Vec3(0, 0, 8.3e-3), -Vec3::UnitZ(), "top"));
  // 3600 polydisperse grains (above the parallel threshold) in layers with overlaps up to
  // 2% of R, so that they burst into a dense, colliding and sliding pile
  std::uint32_t k = 0;
  for (int iz = 0; iz < 9; ++iz)
    for (int iy = 0; iy < 20; ++iy)
      for (int ix = 0; ix < 20; ++ix, ++k) {
        Rng rng(2024, 0, k);
        sim.insert({.position = Vec3(0.995e-3 * (ix + 0.5), 0.995e-3 * (iy + 0.5), 0.5e-3 + 0.995e-3 * iz),
                    .velocity = 0.05 * rng.isotropic(),
                    .radius = rng.uniform(0.49e-3, 0.5e-3)});
      }
  return sim;
}

Grains run(int threads) {
  ScopedThreads guard(threads);
  Pile sim = make_pile(false);
  sim.run(600);
  MESSAGE("contacts at the end: " << sim.contact_count());
  CHECK(sim.contact_count() > 200);
  return sim.grains();
}
}  // namespace

TEST_CASE("A frictional packing gives bitwise identical states with 1 and 2 threads") {
  const Grains a = run(1);
  const Grains b = run(2);
  REQUIRE(a.size() == b.size());
  CHECK((a.positions() == b.positions()).all());
  CHECK((a.velocities() == b.velocities()).all());
  CHECK((a.angular_velocities() == b.angular_velocities()).all());
  CHECK((a.forces() == b.forces()).all());
}

TEST_CASE("Dem::run(n) gives bitwise the state of n single steps, departures included") {
  Pile fused = make_pile(true), single = make_pile(true);
  fused.run(400);
  for (int s = 0; s < 400; ++s) single.step();
  const Grains &a = fused.grains(), &b = single.grains();
  REQUIRE(a.size() == b.size());
  CHECK(fused.outlet_count(2) > 0);
  CHECK(fused.outlet_count(2) == single.outlet_count(2));
  CHECK(fused.rebuild_count() == single.rebuild_count());
  CHECK((a.positions() == b.positions()).all());
  CHECK((a.velocities() == b.velocities()).all());
  CHECK((a.angular_velocities() == b.angular_velocities()).all());
  REQUIRE(fused.departures().size() == single.departures().size());
  for (std::size_t k = 0; k < fused.departures().size(); ++k) {
    CHECK(fused.departures()[k].id == single.departures()[k].id);
    CHECK(fused.departures()[k].time == single.departures()[k].time);
  }
}

namespace {
// An oblique frictional collision of two drifting grains, centred at x0 in a box periodic
// in x; returns the velocity of grain 0 relative to grain 1 after it.
Vec3 drifting_collision(double x0, double box, double skin) {
  DemSettings s;
  s.time_step = 1e-6;
  s.domain = {Vec3(0, -5e-3, -5e-3), Vec3(box, 5e-3, 5e-3), {true, false, false}};
  s.skin = skin;
  s.sort_every = 0;
  Dem<LinearSpringDashpot, VelocityVerlet> sim({Material::lunar_regolith()}, s);
  const double r = 0.5e-3;
  sim.insert({.position = Vec3(x0 - 0.52e-3, -0.2e-3, 0), .velocity = Vec3(1.5, 0, 0.1), .radius = r});
  sim.insert({.position = Vec3(x0 + 0.52e-3, 0.2e-3, 0), .velocity = Vec3(0.5, 0, -0.1), .radius = r});
  sim.run(1000);
  return sim.grains().velocity(0) - sim.grains().velocity(1);
}
}  // namespace

TEST_CASE("A pair across the periodic boundary collides as the same pair inside the box") {
  // Centred at x = 0 the pair straddles the boundary throughout its contact (steps ~110 to
  // ~140). A 20 mm box with a 0.2 mm skin takes the per-entry image fixed at the list
  // build; a 6.9 mm box with a 1.25 mm skin (<= 4 (R + skin) = 7 mm) the minimum image
  // every step.
  const std::pair<double, double> cases[] = {{20e-3, 0.2e-3}, {6.9e-3, 1.25e-3}};
  for (const auto& [box, skin] : cases) {
    CAPTURE(box);
    const Vec3 inside = drifting_collision(0.5 * box, box, skin);
    const Vec3 across = drifting_collision(0.0, box, skin);
    // it collided: grain 0 approached at +1 m/s in x and now recedes
    CHECK(inside.x() < -0.3);
    // the same arithmetic up to rounding of the absolute positions (1e-15 of 1 mm)
    for (int d = 0; d < 3; ++d) CHECK(across[d] == doctest::Approx(inside[d]).epsilon(1e-9));
  }
}
