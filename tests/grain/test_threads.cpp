// Same seed, same results for any thread count: the pair forces are computed once per
// half-list entry and their reactions gathered per grain in a fixed order.
#include <doctest/doctest.h>

#include <regolith/grain.hpp>

using namespace regolith;
using namespace regolith::grain;

namespace {
Grains run(int threads) {
  ScopedThreads guard(threads);
  Material mat = Material::lunar_regolith();
  mat.friction = 0.4;
  DemSettings s;
  s.time_step = 2e-6;
  s.domain = {Vec3::Zero(), Vec3(20e-3, 20e-3, 30e-3), {true, true, false}};
  s.skin = 0.1e-3;
  s.sort_every = 3;
  Dem<LinearSpringDashpot, VelocityVerlet, Gravity> sim({mat}, s, {}, {}, Gravity{Vec3(0.5, 0, -9.0)});
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  sim.add_wall(Wall::elastic(Vec3(0, 0, 30e-3), -Vec3::UnitZ()));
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
