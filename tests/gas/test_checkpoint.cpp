// Checkpoints: a run of 2N steps and a run of N steps, written, read into a new Dsmc and
// continued for N steps, agree bit for bit (molecules, cell index, NTC state, counters,
// time-averaged fields and surface fields); a file of another run's shape is refused.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <regolith/gas.hpp>
#include <string>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;

namespace {
// Everything a continued run must reproduce, as raw bytes.
struct Snapshot {
  std::vector<double> x, v, e_rot, fields, surface;
  std::vector<std::uint32_t> cells, start, vib_and_species;
  std::vector<double> ntc;
  std::vector<std::uint64_t> counters;
  std::vector<double> flows;
  long long step = 0;
};
template <class Sim>
Snapshot snapshot(const Sim& sim) {
  Snapshot s;
  const auto& st = sim.store();
  const auto n = static_cast<std::size_t>(st.size());
  s.x.assign(st.positions().data(), st.positions().data() + 3 * n);
  s.v.assign(st.velocities().data(), st.velocities().data() + 3 * n);
  s.cells.assign(st.cells(), st.cells() + n);
  for (Index i = 0; i < st.size(); ++i) {
    s.e_rot.push_back(st.rotational_energy_of(i));
    s.vib_and_species.push_back(static_cast<std::uint32_t>(st.species(i)));
    if (const std::uint16_t* lv = st.vibrational_levels(i))
      for (int k = 0; k < st.vibrational_modes(); ++k) s.vib_and_species.push_back(lv[k]);
  }
  s.start = sim.cell_index().start;
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) {
    s.ntc.push_back(sim.ntc_cell(c).sigma_g_max);
    s.ntc.push_back(sim.ntc_cell(c).mean_count);
    for (const double f : sim.sampler().mean(c).values()) s.fields.push_back(f);
    for (const double f : sim.sampler().standard_error(c).values()) s.fields.push_back(f);
  }
  s.counters = {sim.total_collisions(),   sim.last_collisions(),  sim.weighting_clones(),
                sim.weighting_removals(), sim.inflow().molecules, sim.total_outflow().molecules};
  s.flows = {sim.inflow().mass,        sim.inflow().energy,        sim.inflow().weight,
             sim.total_outflow().mass, sim.total_outflow().energy, sim.total_outflow().weight};
  s.step = sim.step_count();
  return s;
}
template <class Sim>
void add_surface(Snapshot& s, const Sim& sim) {
  const auto& ss = sim.surface_sampler();
  for (std::uint32_t k = 0; k < ss.size(); ++k) {
    const SurfaceFields f = ss.fields(k);
    s.surface.insert(s.surface.end(), {f.number_flux, f.number_flux_error, f.pressure, f.pressure_error, f.shear_stress,
                                       f.shear_stress_error, f.heat_flux, f.heat_flux_error});
  }
}
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
void check_identical(const Snapshot& a, const Snapshot& b) {
  CHECK(a.step == b.step);
  CHECK(a.x.size() > 1000);
  CHECK(same_bits(a.x, b.x));
  CHECK(same_bits(a.v, b.v));
  CHECK(same_bits(a.cells, b.cells));
  CHECK(same_bits(a.start, b.start));
  CHECK(same_bits(a.e_rot, b.e_rot));
  CHECK(same_bits(a.vib_and_species, b.vib_and_species));
  CHECK(same_bits(a.ntc, b.ntc));
  CHECK(same_bits(a.fields, b.fields));
  CHECK(same_bits(a.surface, b.surface));
  CHECK(same_bits(a.counters, b.counters));
  CHECK(same_bits(a.flows, b.flows));
}
std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("regolith_test_" + name + ".ckpt");
}

// A closed periodic box of a reacting-free N2/O2 mixture with rotation and vibration.
auto make_box(int cells_x = 6, double equilibrium_limit = 0.0) {
  const Mixture mix{{species("N2"), 0.7}, {species("O2"), 0.3}};
  CartesianGrid3 grid(Vec3::Zero(), Vec3(3e-3, 2e-3, 2e-3), {cells_x, 4, 4});
  const double n = 1e21;
  return Dsmc(grid, mix, Vss(mix), LarsenBorgnakke(mix),
              DsmcSettings{2e-7, n * grid.bounds().volume() / 6000.0, 41, equilibrium_limit},
              BoxBoundary(grid.bounds(), {Face::periodic, Face::specular, Face::periodic}));
}
void load_box(auto& sim) {
  sim.load(GasState{.number_density = 1e21,
                    .temperature = 2500.0,
                    .drift = Vec3(200, 0, 0),
                    .rotational_temperature = 300.0,
                    .vibrational_temperature = 300.0});
}

// An open axisymmetric jet: disk inflow, vacuum faces, a diffuse plate with surface
// elements, VHS collisions and radial weighting.
auto make_jet(double weight = 1e14) {
  const Mixture mix{{species("N2"), 1.0}};
  const double m = mix[0].mass, n0 = 1e20, t0 = 300;
  const double u0 = 1.5 * std::sqrt(2 * constants::boltzmann * t0 / m);
  AxisymmetricGrid grid(0.0, 0.4, 0.2, {16, 8}, /*radial_weighting=*/true);
  DiskInflow disk(Vec3::Zero(), Vec3::UnitX(), 0.05, {InflowState{n0, t0, Vec3(u0, 0, 0)}}, m);
  return Dsmc(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{4e-6, weight, 19}, disk,
              BoxWalls(grid, Diffuse{})
                  .vacuum(0, Side::lower)
                  .wall(0, Side::upper, 250.0, Vec3::Zero(), 4)
                  .vacuum(1, Side::upper));
}
}  // namespace

TEST_CASE("A checkpointed closed-box run continues bitwise identically to the uninterrupted run") {
  // Collided cells, and cells set to equilibrium (DsmcSettings::equilibrium_limit).
  for (const double limit : {0.0, 0.05}) {
    CAPTURE(limit);
    const int half = 37;  // not a multiple of the batch length: the open batch is restored too
    auto full = make_box(6, limit);
    load_box(full);
    full.start_sampling(10);
    full.run(2 * half);

    auto first = make_box(6, limit);
    load_box(first);
    first.start_sampling(10);
    first.run(half);
    const auto path = temp_file("box");
    save_checkpoint(first, path);

    auto resumed = make_box(6, limit);  // fresh: no molecules, no sampler
    load_checkpoint(resumed, path);
    CHECK(resumed.step_count() == half);
    CHECK(resumed.store().size() == first.store().size());
    resumed.run(half);
    const Snapshot a = snapshot(full), b = snapshot(resumed);
    if (limit == 0.0)
      CHECK(full.total_collisions() > 20000);  // the collisions, rotation and vibration took part
    else
      CHECK(full.last_equilibrium_cells() > 50);  // most of the 96 cells were set to equilibrium
    CHECK(full.last_equilibrium_cells() == resumed.last_equilibrium_cells());
    check_identical(a, b);
    std::filesystem::remove(path);
  }
}

TEST_CASE(
    "A checkpointed open axisymmetric jet (inflow, vacuum faces, radial weighting, surface sampling) continues "
    "bitwise identically") {
  const int half = 60;
  auto full = make_jet();
  full.run(40);
  full.start_sampling(25);
  full.start_surface_sampling(25);
  full.run(2 * half);

  auto first = make_jet();
  first.run(40);
  first.start_sampling(25);
  first.start_surface_sampling(25);
  first.run(half);
  const auto path = temp_file("jet");
  save_checkpoint(first, path);
  auto resumed = make_jet();
  load_checkpoint(resumed, path);
  resumed.run(half);

  Snapshot a = snapshot(full), b = snapshot(resumed);
  add_surface(a, full);
  add_surface(b, resumed);
  MESSAGE("jet: ", full.store().size(), " molecules, ", full.weighting_clones(), " clones, ", full.total_collisions(),
          " collisions");
  CHECK(full.weighting_clones() > 100);
  CHECK(full.total_outflow().molecules > 300);
  CHECK(full.total_collisions() > 1000);
  CHECK(full.surface_sampler().fields(0).number_flux > 0);
  check_identical(a, b);
  std::filesystem::remove(path);
}

TEST_CASE("Loading a checkpoint of another run's shape, or a file that is no checkpoint, throws invalid_argument") {
  auto sim = make_box();
  load_box(sim);
  sim.run(2);
  const auto path = temp_file("shape");
  save_checkpoint(sim, path);

  auto other_grid = make_box(5);
  CHECK_THROWS_WITH_AS(load_checkpoint(other_grid, path), doctest::Contains("grid cell count"), invalid_argument);
  CHECK(other_grid.store().size() == 0);  // left unchanged

  const Mixture three{{species("N2"), 0.5}, {species("O2"), 0.3}, {species("Ar"), 0.2}};
  CartesianGrid3 grid(Vec3::Zero(), Vec3(3e-3, 2e-3, 2e-3), {6, 4, 4});
  Dsmc other_mix(grid, three, Vss(three), LarsenBorgnakke(three), DsmcSettings{2e-7, 1e9, 41},
                 BoxBoundary(grid.bounds(), {Face::periodic, Face::specular, Face::periodic}));
  CHECK_THROWS_WITH_AS(load_checkpoint(other_mix, path), doctest::Contains("species count"), invalid_argument);

  const auto junk = temp_file("junk");
  std::ofstream(junk) << "time,density\n0,1e20\n";
  auto fresh = make_box();
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, junk), doctest::Contains("not a regolith DSMC checkpoint"),
                       invalid_argument);
  // A truncated checkpoint is refused, not half read.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, path), doctest::Contains("truncated"), invalid_argument);
  CHECK(fresh.store().size() == 0);
  CHECK_THROWS_AS(load_checkpoint(fresh, temp_file("does_not_exist")), invalid_argument);
  std::filesystem::remove(path);
  std::filesystem::remove(junk);
}

TEST_CASE(
    "A radially weighted open flow (zoned disk emission, weighted surface sampling) is bitwise identical with 1 and 2 "
    "OpenMP threads") {
  // 3.3x the molecules of the checkpoint jet: above the threshold where the move runs in parallel.
  const auto run = [](int threads) {
    ScopedThreads guard(threads);
    auto sim = make_jet(3e13);
    sim.run(40);
    sim.start_sampling(5);
    sim.start_surface_sampling(5);
    sim.run(15);
    Snapshot s = snapshot(sim);
    add_surface(s, sim);
    return s;
  };
  const Snapshot one = run(1), two = run(2);
  MESSAGE("thread test: ", one.x.size() / 3, " molecules");
  CHECK(one.x.size() > 3 * static_cast<std::size_t>(parallel_threshold));
  check_identical(one, two);
}
