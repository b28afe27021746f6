// DEM checkpoints (grain/checkpoint.hpp): a run stopped, saved and read back into a freshly
// built Dem continues bitwise as the run that never stopped; damaged files and files of
// another configuration are refused.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <regolith/grain.hpp>
#include <regolith/grain/checkpoint.hpp>
#include <string>
#include <tuple>
#include <vector>

using namespace regolith;
using namespace regolith::grain;

namespace {

using Chute = Dem<LinearSpringDashpot, VelocityVerlet, Gravity, FieldForce>;
const double tilt = 26.0 * std::numbers::pi / 180.0;

// A tilted chute periodic along the flow (LAMMPS bench/in.chute in small): a frozen rough base,
// a lattice of flowing grains between two contact side walls, an outlet plane above them, so
// that the state holds tangential springs, wall springs, departures and a field force.
Chute build(double friction = 0.5) {
  Material mat;
  mat.density = 1.0;
  mat.normal_stiffness = 2e5;
  mat.tangential_stiffness = 2.0 / 7.0 * 2e5;
  mat.friction = friction;
  mat.restitution = 0.9;
  DemSettings s;
  s.time_step = 1e-4;
  s.domain = {Vec3::Zero(), Vec3(8.0, 4.0, 20.0), {true, false, false}};
  s.skin = 0.1;
  s.max_overlap_fraction = 0.5;
  s.sort_every = 3;  // sorts inside the test's window
  Chute sim(std::vector<Material>{mat}, s, LinearSpringDashpot{.gamma_n = 50.0, .gamma_t = 0.0}, VelocityVerlet{},
            Gravity{100.0 * Vec3(std::sin(tilt), 0.0, -std::cos(tilt))}, FieldForce{});
  sim.add_wall(Wall::contact(Vec3(0.0, 0.0, 0.0), Vec3(0.0, 1.0, 0.0), 0, "left"));
  sim.add_wall(Wall::contact(Vec3(0.0, 4.0, 0.0), Vec3(0.0, -1.0, 0.0), 0, "right"));
  sim.add_wall(Wall::outlet(Vec3(0.0, 0.0, 6.5), Vec3(0.0, 0.0, -1.0), "top"));
  return sim;
}

void populate(Chute& sim) {
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 8; ++i) {
      Rng rng(1, 0, static_cast<std::uint32_t>(j * 8 + i));
      sim.insert({.position = Vec3(i + 0.5, j + 0.5, 0.5 + 0.4 * rng.uniform()), .radius = 0.5, .frozen = true});
    }
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 8; ++i) {
        Rng rng(2, 0, static_cast<std::uint32_t>((k * 4 + j) * 8 + i));
        // layers 0.941 apart: neighbours along z touch (barely) from the start
        sim.insert({.position = Vec3(i + 0.5, j + 0.5, 1.9 + 0.941 * k),
                    .velocity = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, 0.0),
                    .radius = 0.47 + 0.001 * rng.uniform()});
      }
  auto tag = sim.add_column<std::int32_t>("tag", -1);
  for (Index i = 0; i < sim.grains().size(); ++i)
    sim.column(tag)[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(3 * i);
  sim.force<FieldForce>().resize(sim.grains().size());
  sim.force<FieldForce>().force.row(1).setConstant(0.01);
  sim.set_dissipation_account(true);
}

// Every grain by id: position, velocity, angular velocity, temperature, tag; the touching
// pairs by ids with their tangential springs.
using State = std::map<std::uint64_t, std::vector<double>>;
State state_of(const Chute& sim) {
  State s;
  const Grains& g = sim.grains();
  const auto tag = sim.columns().find<std::int32_t>("tag");
  for (Index i = 0; i < g.size(); ++i) {
    std::vector<double> v;
    for (const Vec3& q : {g.position(i), g.velocity(i), g.angular_velocity(i)}) v.insert(v.end(), {q[0], q[1], q[2]});
    v.push_back(g.temperature(i));
    v.push_back(static_cast<double>(sim.column(tag)[static_cast<std::size_t>(i)]));
    v.push_back(sim.dissipated_energy()[static_cast<std::size_t>(i)]);
    s[g.id(i)] = v;
  }
  sim.for_each_contact([&](Index i, Index j, std::int32_t, const ContactState&, const auto&, const auto& h) {
    const std::uint64_t key = j >= 0 ? (1ULL << 40) + (g.id(i) << 20) + g.id(j) : (1ULL << 60) + g.id(i);
    s[key] = {h[0], h[1], h[2]};
  });
  return s;
}

std::vector<char> read_bytes(const std::filesystem::path& p) {
  std::ifstream is(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("A DEM checkpoint continues a chute bitwise, with springs, pending pairs and departures") {
  const auto dir = std::filesystem::temp_directory_path();
  const auto path = dir / ("regolith_test_grain_checkpoint_" + std::to_string(__LINE__) + ".dem");
  Chute a = build();
  populate(a);
  a.run(4000);  // settled into contact, flowing down the slope
  // grains inserted just before the save are pending pairs of the list (within the skin of the
  // top layer, not touching); thrown upwards, they leave through the top outlet after the save
  for (int k = 0; k < 3; ++k) {
    const Vec3 at(1.0 + 2.5 * k, 2.0, 0.0);
    double z = 0.0;  // 0.04 above the highest grain around (the skin is 0.1)
    const Grains& g = a.grains();
    for (Index j = 0; j < g.size(); ++j) {
      const double dx = g.position(j)[0] - at[0], dy = g.position(j)[1] - at[1], reach = g.radius(j) + 0.34;
      if (dx * dx + dy * dy < reach * reach)
        z = std::max(z, g.position(j)[2] + std::sqrt(reach * reach - dx * dx - dy * dy));
    }
    a.insert({.position = Vec3(at[0], at[1], z), .velocity = Vec3(0.0, 0.0, 25.0), .radius = 0.3});
  }
  REQUIRE(a.contact_list().pending().size() > 0);
  a.force<FieldForce>().resize(a.grains().size());
  a.run(3);
  REQUIRE(a.contact_count() > 20);
  save_checkpoint(a, path);
  const long long steps_before = a.step_count();
  a.run(5000);
  CHECK(a.outlet_count(2) == 3);

  Chute b = build();
  (void)b.add_column<std::int32_t>("tag", -1);
  b.set_dissipation_account(true);
  load_checkpoint(b, path);
  CHECK(b.step_count() == steps_before);
  b.run(5000);

  CHECK(b.step_count() == a.step_count());
  CHECK(b.time() == a.time());
  CHECK(b.rebuild_count() == a.rebuild_count());
  CHECK(a.rebuild_count() > 3);  // the window holds list rebuilds and sorts
  CHECK(b.outlet_count(2) == a.outlet_count(2));
  CHECK(b.departures().size() == a.departures().size());
  for (std::size_t k = 0; k < a.departures().size() && k < b.departures().size(); ++k) {
    CHECK(b.departures()[k].id == a.departures()[k].id);
    CHECK(b.departures()[k].position == a.departures()[k].position);
  }
  const State sa = state_of(a), sb = state_of(b);
  CHECK(sa.size() == sb.size());
  long long differing = 0;
  for (const auto& [id, v] : sa) {
    const auto it = sb.find(id);
    if (it == sb.end() || it->second != v) ++differing;  // bitwise: operator== on doubles
  }
  CHECK(differing == 0);
}

TEST_CASE("A damaged DEM checkpoint is refused by its checksum, another configuration by name") {
  const auto dir = std::filesystem::temp_directory_path();
  const auto path = dir / ("regolith_test_grain_checkpoint_" + std::to_string(__LINE__) + ".dem");
  Chute a = build();
  populate(a);
  a.run(50);
  save_checkpoint(a, path);
  const std::vector<char> good = read_bytes(path);
  REQUIRE(good.size() > 1000);
  for (const std::size_t at : {std::size_t{20}, std::size_t{300}, good.size() / 2, good.size() - 40}) {
    std::vector<char> bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    const auto damaged = dir / "regolith_test_grain_checkpoint_damaged.dem";
    {
      std::ofstream os(damaged, std::ios::binary);
      os.write(bad.data(), static_cast<std::streamsize>(bad.size()));
    }
    Chute b = build();
    (void)b.add_column<std::int32_t>("tag", -1);
    b.set_dissipation_account(true);
    CAPTURE(at);
    CHECK_THROWS_WITH_AS(load_checkpoint(b, damaged), doctest::Contains("is damaged (checksum"), invalid_argument);
    CHECK(b.grains().size() == 0);  // unchanged
  }
  {  // truncated
    const auto cut = dir / "regolith_test_grain_checkpoint_cut.dem";
    std::ofstream os(cut, std::ios::binary);
    os.write(good.data(), static_cast<std::streamsize>(good.size() - 100));
    os.close();
    Chute b = build();
    CHECK_THROWS_WITH_AS(load_checkpoint(b, cut), doctest::Contains("truncated"), invalid_argument);
  }
  {  // another friction coefficient: the material is named
    Chute b = build(0.3);
    (void)b.add_column<std::int32_t>("tag", -1);
    b.set_dissipation_account(true);
    CHECK_THROWS_WITH_AS(load_checkpoint(b, path), doctest::Contains("was made with material 0"), invalid_argument);
  }
  {  // a Dem without the registered column
    Chute b = build();
    CHECK_THROWS_WITH_AS(load_checkpoint(b, path), doctest::Contains("column count 2, this Dem has 0"),
                         invalid_argument);
  }
}

TEST_CASE("A DEM checkpoint without contacts (NoContact) continues bitwise") {
  const auto path = std::filesystem::temp_directory_path() / "regolith_test_grain_checkpoint_nocontact.dem";
  DemSettings s;
  s.time_step = 1e-3;
  s.domain = {Vec3(-1.0, -1.0, 0.0), Vec3(1.0, 1.0, 4.0), {false, false, false}};
  auto make = [&] {
    Dem<NoContact, VelocityVerlet, Gravity> d({Material{}}, s, NoContact{}, VelocityVerlet{}, Gravity{});
    d.add_wall(Wall::elastic(Vec3::Zero(), Vec3::UnitZ(), "ground"));
    d.add_wall(Wall::outlet(Vec3(0.0, 0.0, 3.0), -Vec3::UnitZ(), "top"));
    return d;
  };
  auto a = make();
  for (std::uint32_t k = 0; k < 50; ++k) {
    Rng rng(3, 0, k);
    a.insert({.position = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, 0.1 + 2.0 * rng.uniform()),
              .velocity = Vec3(0.0, 0.0, 4.0 * rng.uniform() - 1.0),
              .radius = 1e-3});
  }
  a.run(300);
  save_checkpoint(a, path);
  a.run(700);
  auto b = make();
  load_checkpoint(b, path);
  b.run(700);
  std::filesystem::remove(path);
  CHECK(a.outlet_count(1) > 0);
  CHECK(b.outlet_count(1) == a.outlet_count(1));
  REQUIRE(b.grains().size() == a.grains().size());
  for (Index i = 0; i < a.grains().size(); ++i) {
    CHECK(b.grains().id(i) == a.grains().id(i));
    CHECK(b.grains().position(i) == a.grains().position(i));
    CHECK(b.grains().velocity(i) == a.grains().velocity(i));
  }
}
