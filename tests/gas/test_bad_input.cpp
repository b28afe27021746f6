// Bad input to gas/ value types and closed forms (species, mixtures, collision models and
// rates, inflow fluxes and sources, grids, wall models, free-molecular flows): each case
// asserts regolith::invalid_argument and that the message names the parameter.
#include <doctest/doctest.h>

#include "bad_input.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <regolith/core/memory.hpp>
#include <regolith/gas/axisymmetric.hpp>
#include <regolith/gas/checkpoint.hpp>
#include <regolith/gas/collision.hpp>
#include <regolith/gas/dsmc.hpp>
#include <regolith/gas/free_molecular_flows.hpp>
#include <regolith/gas/grid.hpp>
#include <regolith/gas/inflow.hpp>
#include <regolith/gas/open_boundaries.hpp>
#include <regolith/gas/particles.hpp>
#include <regolith/gas/species.hpp>
#include <regolith/gas/wall_models.hpp>
#include <string_view>
#include <utility>
#include <vector>

using namespace regolith;
using namespace regolith::gas;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double m_n2 = 46.5e-27;
}  // namespace

TEST_CASE("species and mixtures: an empty list, a negative or NaN fraction and bad fields are refused") {
  CHECK_THROWS_NAMING(Mixture({}), invalid_argument, "at least one species");
  CHECK_THROWS_NAMING(Mixture({{species("N2"), -0.2}}), invalid_argument, "mole fraction of N2 = -0.2");
  CHECK_THROWS_NAMING(Mixture({{species("N2"), kNaN}}), invalid_argument, "mole fraction of N2 = nan");
  CHECK_THROWS_NAMING(Mixture({{species("N2"), 0.0}}), invalid_argument, "sum to zero");
  CHECK_THROWS_NAMING(Mixture({{species("N2"), 0.5}, {species("N2"), 0.5}}), invalid_argument, "appears twice");
  CHECK_THROWS_NAMING(species("N3"), invalid_argument, "unknown species 'N3'");
  Species s = species("Ar");
  s.mass = 0.0;
  CHECK_THROWS_NAMING(Mixture(s), invalid_argument, "species 'Ar' mass [kg] = 0");
  s = species("Ar");
  s.omega = 2.0;
  CHECK_THROWS_NAMING(s.validate(), invalid_argument, "species 'Ar' omega = 2");
  s = species("Ar");
  s.z_rot = 0.5;
  CHECK_THROWS_NAMING(s.validate(), invalid_argument, "z_rot");
  s = species("CO2");
  s.vib_temperatures[1] = -945.0;
  CHECK_THROWS_NAMING(s.validate(), invalid_argument, "vibrational temperature");
  const Mixture air({{species("N2"), 0.8}, {species("O2"), 0.2}});
  CHECK_THROWS_NAMING(air.mole_fraction(2), invalid_argument, "species index = 2 (valid range: [0, 2))");
}

TEST_CASE("collision models and VHS closed forms refuse T <= 0, negative densities and empty species lists") {
  const std::vector<Species> none;
  CHECK_THROWS_NAMING(Vhs(std::span<const Species>(none)), invalid_argument, "at least one species");
  const Species n2 = species("N2");
  CHECK_THROWS_NAMING(vhs_collision_frequency(n2, 1e20, -10.0), invalid_argument, "temperature [K] = -10");
  CHECK_THROWS_NAMING(vhs_collision_frequency(n2, 1e20, 0.0), invalid_argument, "temperature");
  CHECK_THROWS_NAMING(vhs_collision_frequency(n2, -1e20, 300.0), invalid_argument, "number_density");
  CHECK_THROWS_NAMING(vhs_collision_frequency(n2, kNaN, 300.0), invalid_argument, "number_density [m^-3] = nan");
  CHECK_THROWS_NAMING(vhs_collision_rate_per_volume(n2, 1e20, kInf), invalid_argument, "temperature");
  CHECK_THROWS_NAMING(vhs_viscosity(n2, 0.0), invalid_argument, "temperature");
  CHECK_THROWS_NAMING(vhs_mean_free_path(n2, 0.0, 300.0), invalid_argument, "number_density [m^-3] = 0");
  Species bad = n2;
  bad.diameter = -1e-10;
  CHECK_THROWS_NAMING(vhs_viscosity(bad, 300.0), invalid_argument, "diameter");
  const Vhs vhs{Mixture(n2)};
  CHECK_THROWS_NAMING(vhs_pair_collision_rate(vhs.pair(0, 0), true, 1e20, 1e20, -1.0), invalid_argument, "temperature");
  CHECK_THROWS_NAMING(vhs_pair_collision_rate(vhs.pair(0, 0), true, -1e20, 1e20, 300.0), invalid_argument, "n_p");
  CHECK_THROWS_NAMING(vhs_pair_collision_rate(CollisionPair{}, true, 1e20, 1e20, 300.0), invalid_argument,
                      "reduced_mass");
}

TEST_CASE("inflow fluxes refuse T <= 0, mass 0, a non-finite drift and a non-unit normal") {
  const Vec3 ez = Vec3::UnitZ();
  CHECK_THROWS_NAMING(inflow_number_flux(1e20, 0.0, m_n2, Vec3::Zero(), ez), invalid_argument, "temperature = 0");
  CHECK_THROWS_NAMING(inflow_number_flux(1e20, -300.0, m_n2, Vec3::Zero(), ez), invalid_argument, "temperature");
  CHECK_THROWS_NAMING(inflow_number_flux(1e20, 300.0, 0.0, Vec3::Zero(), ez), invalid_argument, "mass = 0");
  CHECK_THROWS_NAMING(inflow_number_flux(-1.0, 300.0, m_n2, Vec3::Zero(), ez), invalid_argument, "number_density");
  CHECK_THROWS_NAMING(inflow_number_flux(1e20, 300.0, m_n2, Vec3(0, 0, kNaN), ez), invalid_argument,
                      "drift [m/s][2] = nan");
  CHECK_THROWS_NAMING(inflow_number_flux(1e20, 300.0, m_n2, Vec3::Zero(), Vec3(0, 0, 2)), invalid_argument,
                      "|inward| = 2");
  CHECK_THROWS_NAMING(inflow_energy_flux(1e20, 300.0, m_n2, Vec3(kInf, 0, 0), ez), invalid_argument, "drift");
}

TEST_CASE("inflow sources refuse bad geometry, states and emission arguments") {
  const Vec3 ez = Vec3::UnitZ();
  const std::vector<InflowState> one{{1e20, 300.0, Vec3(0, 0, 500)}};
  CHECK_THROWS_NAMING(DiskInflow(Vec3::Zero(), ez, -0.1, one, m_n2), invalid_argument, "radius = -0.1");
  CHECK_THROWS_NAMING(DiskInflow(Vec3::Zero(), ez, 0.1, one, m_n2, 0.2), invalid_argument, "inner_radius [m] = 0.2");
  CHECK_THROWS_NAMING(DiskInflow(Vec3(kNaN, 0, 0), ez, 0.1, one, m_n2), invalid_argument,
                      "DiskInflow centre [m][0] = nan");
  CHECK_THROWS_NAMING(DiskInflow(Vec3::Zero(), ez, 0.1, {}, m_n2), invalid_argument, "at least one radial state");
  CHECK_THROWS_NAMING(DiskInflow(Vec3::Zero(), ez, 0.1, {{1e20, 0.0, Vec3::Zero()}}, m_n2), invalid_argument,
                      "ring temperature");
  CHECK_THROWS_NAMING(DiskInflow(Vec3::Zero(), ez, 0.1, {{-1e20, 300.0, Vec3::Zero()}}, m_n2), invalid_argument,
                      "number_density");
  CHECK_THROWS_NAMING(DiskInflow(Vec3::Zero(), ez, 0.1, one, 0.0), invalid_argument, "mass");
  DiskInflow disk(Vec3::Zero(), ez, 0.1, one, m_n2);
  Rng rng(1, 1);
  const auto sink = [](const Emitted&) {};
  CHECK_THROWS_NAMING(disk.emit(0.0, 1e10, rng, sink), invalid_argument, "dt [s] = 0");
  CHECK_THROWS_NAMING(disk.emit(1e-6, 0.0, rng, sink), invalid_argument, "weight = 0");
  CHECK_THROWS_NAMING(disk.set_radial_weights({0.0, 0.05}, {-1.0}), invalid_argument, "radial zone weight");
  CHECK_THROWS_NAMING(disk.set_radial_weights({-0.1, 0.05}, {1.0}), invalid_argument, "radial weight zone edge");
  const Box face{Vec3(0, 0, 0), Vec3(1, 1, 0)};
  const InflowState st{1e20, 300.0, Vec3::Zero()};
  CHECK_THROWS_NAMING(FaceInflow(Box{Vec3(0, 0, 0), Vec3(kNaN, 1, 0)}, ez, st, m_n2), invalid_argument, "upper corner");
  CHECK_THROWS_NAMING(FaceInflow(face, Vec3(0, 0.6, 0.8), st, m_n2), invalid_argument, "coordinate axis");
  CHECK_THROWS_NAMING(FaceInflow(face, ez, {1e20, -1.0, Vec3::Zero()}, m_n2), invalid_argument, "inflow temperature");
  const FaceInflow fi(face, ez, st, m_n2);
  CHECK_THROWS_NAMING(fi.emit(-1e-6, 1e10, rng, sink), invalid_argument, "dt");
}

TEST_CASE("grids count cells in 64 bits: 70000 x 70000 is refused by name, not wrapped to 605032704") {
  CHECK_THROWS_NAMING(AxisymmetricGrid(0.0, 1.0, 1.0, {70000, 70000}), invalid_argument,
                      "axisymmetric grid cell count = 4900000000");
  CHECK_THROWS_NAMING(AxisymmetricGrid(0.0, 1.0, 1.0, {0, 10}), invalid_argument, "cells along x = 0");
  CHECK_THROWS_NAMING(AxisymmetricGrid(0.0, 1.0, 1.0, {10, -3}), invalid_argument, "cells along r = -3");
  CHECK_THROWS_NAMING(AxisymmetricGrid(0.0, 1.0, -1.0, {10, 10}), invalid_argument, "r_max");
  CHECK_THROWS_NAMING(AxisymmetricGrid(1.0, 1.0, 1.0, {10, 10}), invalid_argument, "x1");
  CHECK_THROWS_NAMING(AxisymmetricGrid(kNaN, 1.0, 1.0, {10, 10}), invalid_argument, "x0");
  CHECK_THROWS_NAMING(AxisymmetricGrid(0.0, 1.0, 1.0, {10, 10}, true, -0.5), invalid_argument, "min_weight");
  // 2^20 x 2^11 = 2^31 cells: inside a uint32 cell count but past the int products of cell_of().
  CHECK_THROWS_NAMING(CartesianGrid3(Vec3::Zero(), Vec3::Ones(), {1 << 20, 1 << 11, 1}), invalid_argument,
                      "grid cell count = 2147483648");
  CHECK_THROWS_NAMING(CartesianGrid3(Vec3::Zero(), Vec3::Ones(), {2000, 2000, 2000}), invalid_argument,
                      "grid cell count = 8000000000");
  CHECK_THROWS_NAMING(CartesianGrid3(Vec3::Zero(), Vec3(1, kInf, 1), {2, 2, 2}), invalid_argument, "upper bound");
  CHECK_THROWS_NAMING(CartesianGrid2(Vec2::Zero(), Vec2::Ones(), {4, 4}, 0.0), invalid_argument, "depth");
  const AxisymmetricGrid ok(0.0, 1.0, 1.0, {30000, 30000});
  CHECK(ok.cell_count() == 900000000u);
}

TEST_CASE("gas states, wall models and free-molecular closed forms refuse non-physical values") {
  GasState gs;
  gs.number_density = 1e20;
  gs.temperature = 0.0;
  CHECK_THROWS_NAMING(gs.validate(), invalid_argument, "temperature [K] = 0");
  gs.temperature = 300.0;
  gs.drift = Vec3(0, kNaN, 0);
  CHECK_THROWS_NAMING(gs.validate(), invalid_argument, "drift velocity");
  CHECK_THROWS_NAMING(Maxwell(1.5), invalid_argument, "accommodation = 1.5");
  CHECK_THROWS_NAMING(Cll(-0.1, 1.0), invalid_argument, "normal_accommodation");
  CHECK_THROWS_NAMING(Cll(1.0, kNaN), invalid_argument, "tangential_accommodation");
  CHECK_THROWS_NAMING(free_molecular_plates(1e20, 0.0, 300.0, m_n2), invalid_argument, "t1");
  CHECK_THROWS_NAMING(free_molecular_plates(1e20, 300.0, 300.0, m_n2, -1.0), invalid_argument, "internal_dof");
  CHECK_THROWS_NAMING(free_jet_centreline_density(1e20, 300.0, 500.0, 0.1, 0.0, m_n2), invalid_argument, "z");
  CHECK_THROWS_NAMING(free_jet_centreline_density(1e20, 300.0, -1.0, 0.1, 1.0, m_n2), invalid_argument, "u0");
}

TEST_CASE("the particle store refuses negative or absurd counts before allocating") {
  CHECK_THROWS_NAMING(ParticleStore(0.0), invalid_argument, "weight F_N");
  ParticleStore store(1e10);
  // through a volatile: with the constant folded in, GCC 12 (-O3, no -march) warns that the
  // unreachable allocation after the throw would overflow (-Wstringop-overflow)
  volatile Index minus_three = -3;
  CHECK_THROWS_NAMING(store.resize(minus_three), invalid_argument, "molecule count = -3");
  CHECK_THROWS_NAMING(store.reserve(Index{1} << 60), invalid_argument, "molecules to reserve = 1152921504606846976");
  CHECK(store.size() == 0);
}

TEST_CASE("a gas near 0 K drifting away from the surface sends exactly nothing through it, not NaN") {
  // s = -1e5 / sqrt(2 k T / m) ~ -1e155 at T = 1e-300 K: s^2 = inf, and the closed form would
  // give 0 * inf. Below s = -28 both terms are exactly 0 in double anyway.
  CHECK(inflow_number_flux(1e20, 1e-300, m_n2, Vec3(0, 0, -1e5), Vec3::UnitZ()) == 0.0);
  CHECK(inflow_energy_flux(1e20, 1e-300, m_n2, Vec3(0, 0, -1e5), Vec3::UnitZ()) == 0.0);
  // At s = -5 the flux is small but not zero (no early cut-off in the physical range).
  const double vmp = std::sqrt(2.0 * 1.380649e-23 * 300.0 / m_n2);
  CHECK(inflow_number_flux(1e20, 300.0, m_n2, Vec3(0, 0, -5.0 * vmp), Vec3::UnitZ()) > 0.0);
}

TEST_CASE("per-cell, per-face and per-element queries of a Dsmc name the index and its range (no std::out_of_range)") {
  const Mixture mix{{species("N2"), 1.0}};
  CartesianGrid3 grid({0, 0, 0}, {1e-3, 1e-3, 1e-3}, {2, 2, 2});
  Dsmc sim(grid, mix, Vhs(mix), NoInternal{}, DsmcSettings{1e-7, 1e9, 1},
           BoxWalls(grid, Diffuse{}).wall(0, Side::lower, 300.0).vacuum(0, Side::upper));
  sim.load(GasState{.number_density = 1e20, .temperature = 300});
  sim.start_surface_sampling(5);
  sim.run(2);
  CHECK_THROWS_NAMING(static_cast<void>(sim.cell_moments(8)), regolith::invalid_argument, "cell");
  CHECK_THROWS_NAMING(static_cast<void>(sim.outflow(99)), regolith::invalid_argument, "outflow face id");
  const auto elements = sim.surface_sampler().size();
  CHECK_THROWS_NAMING(static_cast<void>(sim.surface_sampler().element(static_cast<std::uint32_t>(elements))),
                      regolith::invalid_argument, "surface element");
  const auto walls = BoxWalls(grid, Diffuse{});
  CHECK_THROWS_NAMING(static_cast<void>(walls.face(3, Side::lower)), regolith::invalid_argument, "face axis");
}

TEST_CASE("a zero mole fraction is legal in any position of a mixture whose fractions sum to more than zero") {
  const Mixture zero_first({{species("N2"), 0.0}, {species("O2"), 1.0}});
  CHECK(zero_first.mole_fraction(0) == 0.0);
  CHECK(zero_first.mole_fraction(1) == 1.0);
  CHECK(zero_first.mean_mass() == species("O2").mass);
  const Mixture zero_last({{species("O2"), 1.0}, {species("N2"), 0.0}});
  CHECK(zero_last.mean_mass() == zero_first.mean_mass());
  Mixture built;  // built one species at a time: the sum is checked once the list is used
  built.add(species("N2"), 0.0).add(species("O2"), 0.5);
  CHECK(built.mole_fraction(1) == 1.0);
  // Negative and non-finite fractions are still refused by name, wherever they stand.
  CHECK_THROWS_NAMING(Mixture({{species("N2"), 0.0}, {species("O2"), -1.0}}), invalid_argument,
                      "mole fraction of O2 = -1");
  CHECK_THROWS_NAMING(Mixture({{species("N2"), 0.0}, {species("O2"), kInf}}), invalid_argument,
                      "mole fraction of O2 = inf");
  CHECK_THROWS_NAMING(Mixture({{species("N2"), 0.0}, {species("O2"), 0.0}}), invalid_argument, "sum to zero");
  // A gas of the zero-first mixture loads only O2: the N2 share of every cell is exactly 0.
  CartesianGrid3 grid({0, 0, 0}, {1e-3, 1e-3, 1e-3}, {2, 2, 2});
  Dsmc sim(grid, zero_first, Vhs(zero_first), NoInternal{}, DsmcSettings{1e-7, 1e6, 1},
           BoxBoundary(grid.bounds(), {Face::specular, Face::specular, Face::specular}));
  sim.load(GasState{.number_density = 1e20, .temperature = 300});
  REQUIRE(sim.store().size() > 50000);
  Index o2 = 0;
  for (Index i = 0; i < sim.store().size(); ++i) o2 += sim.store().species(i) == 1;
  CHECK(o2 == sim.store().size());
  // A mixture whose fractions are all zero is refused by the engine that would use it.
  Mixture none;
  none.add(species("N2"), 0.0);
  CHECK_THROWS_NAMING(Dsmc(grid, none, Vhs(none), NoInternal{}, DsmcSettings{1e-7, 1e9, 1},
                           BoxBoundary(grid.bounds(), {Face::specular, Face::specular, Face::specular})),
                      invalid_argument, "sum to zero");
}

TEST_CASE("Dsmc::load refuses a fill the store cannot hold, naming the molecules and bytes, before allocating") {
  const Mixture mix{{species("N2"), 1.0}};
  CartesianGrid3 grid({0, 0, 0}, {1, 1, 1}, {4, 4, 4});
  Dsmc sim(grid, mix, Vhs(mix), NoInternal{}, DsmcSettings{1e-7, 1e10, 1},
           BoxBoundary(grid.bounds(), {Face::specular, Face::specular, Face::specular}));
  // 1e21 m^-3 in 1 m^3 at F_N = 1e10: 1e11 molecules of 52 bytes (positions, velocities and
  // cell keys of a single species without internal modes), 5.2e12 bytes.
  CHECK(sim.store().bytes_per_molecule() == 52.0);
  CHECK_THROWS_NAMING(sim.load(GasState{.number_density = 1e21, .temperature = 300}), invalid_argument,
                      "100000000000 molecules");
  CHECK_THROWS_NAMING(sim.load(GasState{.number_density = 1e21, .temperature = 300}), invalid_argument,
                      "5200000000000 bytes");
  CHECK(sim.store().size() == 0);
  // 4e9 molecules fit the 32-bit cell offsets (at most 4294967295) but need 2.08e11 bytes:
  // refused by the memory limit on any machine with less than twice that installed.
  const double needed = 4e9 * 52.0;
  if (needed > 0.5 * static_cast<double>(physical_memory_bytes())) {
    CHECK_THROWS_NAMING(sim.load(GasState{.number_density = 4e19, .temperature = 300}), invalid_argument,
                        "half the physical memory");
  }
  CHECK(sim.store().size() == 0);
  // Partial fills add up: a second load is checked with the molecules already held.
  sim.load(GasState{.number_density = 1e14, .temperature = 300});
  CHECK(sim.store().size() == doctest::Approx(1e4).epsilon(0.05));
  // A source is checked each step before it emits: 1e25 m^-3 at 300 K through 1 m^2 is
  // n vmp / (2 sqrt pi) = 1.2e27 molecules per second, 1.2e12 simulated in a 1e-5 s step.
  Dsmc open(
      grid, mix, Vhs(mix), NoInternal{}, DsmcSettings{1e-5, 1e10, 1},
      FaceInflow(Box{Vec3(0, 0, 0), Vec3(0, 1, 1)}, Vec3::UnitX(), InflowState{1e25, 300, Vec3::Zero()}, mix[0].mass),
      BoxWalls(grid, Diffuse{}).vacuum(0, Side::lower));
  CHECK_THROWS_NAMING(open.run(1), invalid_argument, "a source's emission this step");
  CHECK(open.store().size() == 0);
}

TEST_CASE("a checkpoint with a flipped bit in its header, counts or a velocity's exponent gives the file error") {
  const Mixture mix{{species("N2"), 0.7}, {species("O2"), 0.3}};
  CartesianGrid3 grid({0, 0, 0}, {3e-3, 2e-3, 2e-3}, {3, 2, 2});
  const auto make = [&] {
    return Dsmc(grid, mix, Vss(mix), LarsenBorgnakke(mix), DsmcSettings{2e-7, 1e21 * grid.bounds().volume() / 300, 41},
                BoxBoundary(grid.bounds(), {Face::periodic, Face::specular, Face::periodic}));
  };
  auto sim = make();
  sim.load(GasState{.number_density = 1e21, .temperature = 2500.0});
  sim.start_sampling(2);
  sim.run(3);
  const auto path = std::filesystem::temp_directory_path() / "regolith_bad_input_flip.ckpt";
  const auto flipped = std::filesystem::temp_directory_path() / "regolith_bad_input_flipped.ckpt";
  save_checkpoint(sim, path);
  std::vector<char> good;
  {
    std::ifstream is(path, std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
  }
  const std::string_view all(good.data(), good.size());
  const std::size_t mols = all.find("MOLS");
  REQUIRE(mols != std::string_view::npos);
  std::uint64_t n = 0;
  std::memcpy(&n, good.data() + mols + 4, 8);
  REQUIRE(n == sim.store().size());
  // MOLS, the count, the positions (length, 3n doubles), the velocities' length, then the velocities.
  const std::size_t velocities = mols + 4 + 8 + 8 + 24 * n + 8;
  std::vector<std::pair<std::size_t, int>> flips;                                       // (byte, bit)
  for (std::size_t k = 0; k < 16; ++k) flips.emplace_back(k, static_cast<int>(k % 8));  // header
  for (int bit = 0; bit < 8; ++bit) flips.emplace_back(mols + 4, bit);                  // the molecule count
  flips.emplace_back(mols + 4 + 5, 3);
  flips.emplace_back(mols + 12, 1);             // the positions' length
  flips.emplace_back(all.find("CELL") + 4, 0);  // the NTC cell count
  for (const std::size_t m : {std::size_t{0}, std::size_t{1}, n / 2, n - 1})
    for (const int bit : {4, 5, 6, 7}) flips.emplace_back(velocities + 8 * 3 * m + 6, bit);  // exponent, low bits
  for (const std::size_t m : {std::size_t{0}, n / 3, n - 1})
    for (const int bit : {0, 3, 6}) flips.emplace_back(velocities + 8 * 3 * m + 7, bit);  // exponent, high bits
  for (const auto& [at, bit] : flips) {
    CAPTURE(at);
    CAPTURE(bit);
    auto bad = good;
    bad[at] = static_cast<char>(bad[at] ^ (1 << bit));
    {
      std::ofstream os(flipped, std::ios::binary | std::ios::trunc);
      os.write(bad.data(), static_cast<std::streamsize>(bad.size()));
    }
    auto fresh = make();
    CHECK_THROWS_NAMING(load_checkpoint(fresh, flipped), invalid_argument, "checkpoint");
    CHECK(fresh.store().size() == 0);
  }
  std::filesystem::remove(path);
  std::filesystem::remove(flipped);
}
