// The particle store, the sort by cell, the grids, the species table and bad input.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <regolith/gas.hpp>
#include <string>
#include <vector>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::relative_error;

TEST_CASE("Bird's Appendix A viscosities follow from the table's VHS diameters") {
  // Bird (1994) Table A1 lists mu_ref at 273 K; recomputing it from d_ref, omega and m
  // with the VHS viscosity checks the transcription of all three (Table A1 rounds d to 3 digits).
  CHECK(relative_error(vhs_viscosity(species("N2"), 273.0), 1.656e-5) < 0.005);
  CHECK(relative_error(vhs_viscosity(species("Ar"), 273.0), 2.117e-5) < 0.005);
  CHECK(relative_error(vhs_viscosity(species("He"), 273.0), 1.865e-5) < 0.005);
  CHECK(relative_error(vhs_viscosity(species("O2"), 273.0), 1.919e-5) < 0.005);
  CHECK(relative_error(vhs_viscosity(species("CO2"), 273.0), 1.380e-5) < 0.005);
  // H2O is derived (docs/physics-notes.md C): mu_ref ~ 0.90e-5 Pa s.
  CHECK(species("H2O").derived);
  CHECK(relative_error(vhs_viscosity(species("H2O"), 273.0), 0.90e-5) < 0.02);
  for (const char* name : {"He", "Ar", "N2", "O2", "H2", "H2O", "CO2", "CO", "NO"})
    CHECK_NOTHROW(species(name).validate());
}

TEST_CASE("Swap-erase removal leaves no holes and the cell sort makes each cell contiguous") {
  ParticleStore s(1e10, StoreLayout{true, 2, true});
  Rng rng(5, 0);
  const std::uint32_t ncells = 1000;
  for (int i = 0; i < 20000; ++i) {
    Molecule m;
    m.cell = static_cast<std::uint32_t>(rng.below(ncells));
    m.x[0] = m.cell;  // tag: position encodes the cell, velocity the identity
    m.v[0] = i;
    m.e_rot = 2.0 * i;
    m.species = static_cast<std::uint8_t>(i % 3);
    m.vib = {static_cast<std::uint16_t>(i % 7), static_cast<std::uint16_t>(i % 11)};
    s.insert(m);
  }
  s.remove(0);
  CHECK(s.size() == 19999);
  CHECK(s.velocity(0)[0] == 19999.0);  // the last molecule took the hole
  // Mark every tenth for removal.
  for (Index i = 0; i < s.size(); i += 10) s.cells()[i] = removed_cell;
  const Index kept = s.size() - (s.size() + 9) / 10;
  CellIndex index;
  sort_by_cell(s, ncells, index);
  CHECK(s.size() == kept);
  CHECK(index.start[ncells] == static_cast<std::uint32_t>(kept));
  std::vector<int> seen(20000, 0);
  for (std::uint32_t c = 0; c < ncells; ++c)
    for (auto i = index.begin(c); i < index.end(c); ++i) {
      REQUIRE(s.cell(i) == c);
      REQUIRE(s.position(i)[0] == c);
      const auto id = static_cast<int>(s.velocity(i)[0]);
      REQUIRE(s.rotational_energy_of(i) == 2.0 * id);  // fields travelled together
      REQUIRE(s.species(i) == id % 3);
      REQUIRE(s.vibrational_levels(i)[1] == id % 11);
      ++seen[static_cast<std::size_t>(id)];
    }
  CHECK(*std::max_element(seen.begin(), seen.end()) == 1);
  // The argon box layout: position, velocity, cell only.
  CHECK(ParticleStore(1.0).bytes_per_molecule() == 52.0);
}

TEST_CASE("Grids locate points in the right cell and give cell volumes") {
  CartesianGrid3 g(Vec3(-1, 0, 0), Vec3(1, 1, 2), {4, 2, 8});
  CHECK(g.cell_count() == 64);
  CHECK(g.cell_of(-0.99, 0.01, 0.01) == 0);
  CHECK(g.cell_of(0.99, 0.99, 1.99) == 63);
  CHECK(g.cell_of(1.0, 1.0, 2.0) == 63);  // the upper faces belong to the last cells
  CHECK(g.cell_of(-0.4, 0.6, 0.3) == 1 + 4 * (1 + 2 * 1));
  CHECK(relative_error(g.cell_volume(5), 0.5 * 0.5 * 0.25) < 1e-15);
  const Box b = g.cell_box(g.cell_of(-0.4, 0.6, 0.3));
  CHECK(b.lower.isApprox(Vec3(-0.5, 0.5, 0.25)));
  CartesianGrid2 p(Vec2(0, 0), Vec2(1, 2), {10, 20}, 0.5);
  CHECK(p.cell_count() == 200);
  CHECK(p.cell_of(0.55, 1.05, 123.0) == 5 + 10 * 10);
  CHECK(relative_error(p.cell_volume(0), 0.1 * 0.1 * 0.5) < 1e-15);
}

TEST_CASE("Bad input throws invalid_argument with a message naming the parameter") {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const regolith::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  CHECK(message([] { (void)species("Unobtainium"); }).find("unknown species 'Unobtainium'") != std::string::npos);
  CHECK(message([] { ParticleStore s(0.0); }).find("weight") != std::string::npos);
  CHECK(message([] { CartesianGrid3 g(Vec3::Zero(), Vec3::Ones(), {0, 1, 1}); }).find("cells") != std::string::npos);
  CHECK(message([] {
          CartesianGrid3 g(Vec3::Zero(), Vec3(1, 0, 1), {1, 1, 1});
        }).find("upper bound") != std::string::npos);
  const Species ar = species("Ar");
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(1e-3), {2, 2, 2});
  auto make = [&](double dt, double w) {
    return Dsmc(grid, Mixture(ar), Vhs(Mixture(ar)), NoInternal{}, DsmcSettings{dt, w, 1},
                BoxBoundary::all(grid, Face::periodic));
  };
  CHECK(message([&] { (void)make(1e-7, 0.0); }).find("weight") != std::string::npos);
  CHECK(message([&] { (void)make(-1e-7, 1e10); }).find("time step") != std::string::npos);
  auto sim = make(1e-7, 1e10);
  CHECK(message([&] { sim.load(GasState{.number_density = 1e20, .temperature = -5.0}); }).find("temperature") !=
        std::string::npos);
  CHECK(message([&] { sim.load(GasState{.number_density = -1e20, .temperature = 300.0}); }).find("number density") !=
        std::string::npos);
  CHECK(message([&] {
          sim.load(GasState{.number_density = 1e20, .temperature = 300.0, .rotational_temperature = -1.0});
        }).find("rotational temperature") != std::string::npos);
  Species bad = ar;
  bad.mass = -1;
  CHECK(message([&] { Mixture m(bad); }).find("mass") != std::string::npos);
  CHECK(message([&] { Mixture m{{ar, 0.0}}; }).find("sum to zero") != std::string::npos);
  Species fast = species("N2");
  fast.z_rot = 1.5;  // 2/Z_rot > 1: cannot be one event of a collision
  CHECK(message([&] { LarsenBorgnakke lb{Mixture(fast)}; }).find("relaxation probabilities") != std::string::npos);
}

TEST_CASE("population_share splits contiguous groups by molecule count, covering every group once") {
  // Independent check: the shares must tile [0, groups) in order, and each share's
  // molecule count may miss the even split total/nt by less than one group's population
  // at each of its two cuts.
  auto check_split = [](const std::vector<std::uint32_t>& start, int nt) {
    const auto groups = static_cast<std::uint32_t>(start.size() - 1);
    const double ideal = static_cast<double>(start.back() - start.front()) / nt;
    std::uint32_t largest = 0;
    for (std::uint32_t g = 0; g < groups; ++g) largest = std::max(largest, start[g + 1] - start[g]);
    std::uint32_t expect_first = 0;
    for (int t = 0; t < nt; ++t) {
      const auto [first, last] = population_share(start.data(), groups, t, nt);
      REQUIRE(first == expect_first);
      REQUIRE(first <= last);
      const double count = start[last] - start[first];
      CHECK(std::abs(count - ideal) <= 2.0 * largest);
      expect_first = last;
    }
    CHECK(expect_first == groups);
  };
  std::vector<std::uint32_t> uniform(101);
  for (std::size_t g = 0; g < uniform.size(); ++g) uniform[g] = static_cast<std::uint32_t>(10 * g);
  for (int nt : {1, 2, 3, 7}) check_split(uniform, nt);
  // A dense core and a thin halo, with empty groups (the stage-2 plume's shape).
  std::vector<std::uint32_t> skewed{0, 0, 5000, 5001, 5001, 5001, 5003, 9000, 9000, 9010};
  for (int nt : {1, 2, 4}) check_split(skewed, nt);
  // Worked by hand: 9010 molecules; a thread starts at the first group beginning at or
  // after its even share (4505 for 2 threads; 2252, 4505, 6757 for 4).
  using Share = std::pair<std::uint32_t, std::uint32_t>;
  CHECK(population_share(skewed.data(), 9, 0, 2) == Share{0, 2});
  CHECK(population_share(skewed.data(), 9, 1, 2) == Share{2, 9});
  CHECK(population_share(skewed.data(), 9, 0, 4) == Share{0, 2});
  CHECK(population_share(skewed.data(), 9, 1, 4) == Share{2, 2});
  CHECK(population_share(skewed.data(), 9, 2, 4) == Share{2, 7});
  CHECK(population_share(skewed.data(), 9, 3, 4) == Share{7, 9});
  // Two threads, uniform groups: an exact half.
  const auto [f0, l0] = population_share(uniform.data(), 100, 0, 2);
  CHECK(f0 == 0);
  CHECK(l0 == 50);
}
