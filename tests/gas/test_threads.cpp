// Counter-based random streams keyed by (seed, step, cell): 1 and 2 threads give the same bits.
#include <doctest/doctest.h>

#include <cstring>
#include <regolith/gas.hpp>

using namespace regolith;
using namespace regolith::gas;

namespace {
struct Snapshot {
  std::vector<double> x, v, e_rot, fields;
  std::uint64_t collisions;
};
Snapshot run(int threads) {
  ScopedThreads guard(threads);
  const Mixture mix{{species("N2"), 0.8}, {species("O2"), 0.2}};
  CartesianGrid3 grid(Vec3::Zero(), Vec3(4e-3, 4e-3, 2e-3), {16, 16, 8});
  const double n = 1e21;
  Dsmc sim(grid, mix, Vss(mix), LarsenBorgnakke(mix), DsmcSettings{2e-7, n * grid.bounds().volume() / 40000.0, 77},
           BoxBoundary(grid.bounds(), {Face::periodic, Face::specular, Face::periodic}));
  sim.load(
      GasState{.number_density = n, .temperature = 500.0, .drift = Vec3(100, 0, 0), .rotational_temperature = 200.0});
  sim.start_sampling(5);
  sim.run(20);
  Snapshot s;
  const auto& st = sim.store();
  s.x.assign(st.positions().data(), st.positions().data() + 3 * st.size());
  s.v.assign(st.velocities().data(), st.velocities().data() + 3 * st.size());
  for (Index i = 0; i < st.size(); ++i) s.e_rot.push_back(st.rotational_energy_of(i));
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c)
    for (const double f : sim.sampler().mean(c).values()) s.fields.push_back(f);
  s.collisions = sim.total_collisions();
  return s;
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
}  // namespace

TEST_CASE("The same seed gives bitwise identical molecules and fields with 1 and 2 OpenMP threads") {
  const Snapshot one = run(1), two = run(2);
  CHECK(one.collisions > 10000);
  CHECK(one.collisions == two.collisions);
  CHECK(same_bits(one.x, two.x));
  CHECK(same_bits(one.v, two.v));
  CHECK(same_bits(one.e_rot, two.e_rot));
  CHECK(same_bits(one.fields, two.fields));
}
