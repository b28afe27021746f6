// Checkpoints: a run of 2N steps and a run of N steps, written, read into a new Dsmc and
// continued for N steps, agree bit for bit (molecules, cell index, NTC state, counters,
// time-averaged fields and surface fields). Format 3: a file of another
// configuration is refused naming the difference; truncated files, single-bit flips anywhere
// and re-sealed files with impossible counts or offsets are refused with invalid_argument,
// never a crash, a hang or bad_alloc; unwritable paths give the library's error.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <regolith/gas.hpp>
#include <sstream>
#include <string>
#include <string_view>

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
auto make_box(int cells_x = 6, double equilibrium_limit = 0.0, double molecules = 6000.0) {
  const Mixture mix{{species("N2"), 0.7}, {species("O2"), 0.3}};
  CartesianGrid3 grid(Vec3::Zero(), Vec3(3e-3, 2e-3, 2e-3), {cells_x, 4, 4});
  const double n = 1e21;
  return Dsmc(grid, mix, Vss(mix), LarsenBorgnakke(mix),
              DsmcSettings{2e-7, n * grid.bounds().volume() / molecules, 41, equilibrium_limit},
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
    CHECK(resumed.time() == first.time());  // the elapsed simulated time is restored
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

namespace {
std::vector<char> read_bytes(const std::filesystem::path& p) {
  std::ifstream is(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
}
// load_checkpoint's reading, from memory: the loops below try thousands of damaged files,
// and writing each to disk made the test wait on the disk.
template <class Sim>
void load_from_memory(Sim& sim, const std::vector<char>& b) {
  std::istringstream is(std::string(b.data(), b.size()), std::ios::binary);
  CheckpointAccess::load(sim, is, "(in memory)", b.size());
}
void write_bytes(const std::filesystem::path& p, const std::vector<char>& b) {
  std::ofstream os(p, std::ios::binary | std::ios::trunc);
  os.write(b.data(), static_cast<std::streamsize>(b.size()));
}
// Offset of a 4-byte section tag (checkpoint.hpp: FPRT, SETT, CELL, MOLS, SMPL, SURF).
std::size_t section(const std::vector<char>& b, const char* tag, std::size_t from = 0) {
  const std::string_view all(b.data(), b.size());
  const auto k = all.find(std::string_view(tag, 4), from);
  REQUIRE(k != std::string_view::npos);
  return k;
}
// A small box (600 molecules) run a few steps with a sampler (every section of the file
// is present), and a fresh Dsmc of the same configuration to read it into.
auto fresh_box(int cells_x = 6) { return make_box(cells_x, 0.0, 600.0); }
auto small_box() {
  auto sim = fresh_box();
  load_box(sim);
  sim.start_sampling(3);
  sim.run(4);
  return sim;
}
}  // namespace

TEST_CASE("A run whose time step changed inside open sampling windows continues bitwise, clock included") {
  // The step seams (dsmc.hpp): time() sums each step's dt and the samplers keep each step's
  // dt once a window mixes two. Both must come back from the file, or the resumed fields and
  // fluxes would be scaled by the wrong sampling time.
  const int before = 30, after = 23;
  auto run_first = [&](auto& sim) {
    sim.run(40);
    sim.start_sampling(25);
    sim.start_surface_sampling(25);
    sim.run(before);
    sim.set_time_step(0.5 * sim.settings().time_step);  // mid-batch: both windows mix two dt
    sim.run(7);
  };
  auto full = make_jet();
  run_first(full);
  full.run(after);

  auto first = make_jet();
  run_first(first);
  const auto path = temp_file("jet-dt");
  save_checkpoint(first, path);
  auto resumed = make_jet();
  resumed.set_time_step(first.settings().time_step);  // the time step is part of the configuration
  load_checkpoint(resumed, path);
  CHECK(resumed.time() == first.time());
  resumed.run(after);
  CHECK(resumed.time() == full.time());
  CHECK(resumed.sampler().sampled_time() == full.sampler().sampled_time());

  Snapshot a = snapshot(full), b = snapshot(resumed);
  add_surface(a, full);
  add_surface(b, resumed);
  check_identical(a, b);
  std::filesystem::remove(path);
}

TEST_CASE("The checkpoint checksum is XXH64 (seed 0): the published test vectors") {
  // xxHash's reference values for "", "a", "abc" and the 32-byte-stripe path.
  CHECK(gas::detail::Xxh64::of("", 0) == 0xEF46DB3751D8E999ull);
  CHECK(gas::detail::Xxh64::of("a", 1) == 0xD24EC4F1A98C6E5Bull);
  CHECK(gas::detail::Xxh64::of("abc", 3) == 0x44BC2CF5AD770999ull);
  // Streaming in pieces of any size equals one call.
  std::vector<unsigned char> data(1000);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<unsigned char>(i * 131 + 7);
  const std::uint64_t whole = gas::detail::Xxh64::of(data.data(), data.size());
  for (const std::size_t piece : {1u, 3u, 31u, 32u, 33u, 100u}) {
    gas::detail::Xxh64 h;
    for (std::size_t k = 0; k < data.size(); k += piece) h.update(data.data() + k, std::min(piece, data.size() - k));
    CHECK(h.digest() == whole);
  }
}

TEST_CASE("A checkpoint of another configuration is refused, naming what differs, and leaves the Dsmc unchanged") {
  auto sim = small_box();
  const auto path = temp_file("shape");
  save_checkpoint(sim, path);
  const auto refused = [&](auto& other, const char* expected) {
    CAPTURE(expected);
    CHECK_THROWS_WITH_AS(load_checkpoint(other, path), doctest::Contains(expected), invalid_argument);
    CHECK(other.store().size() == 0);  // left unchanged
    CHECK(other.step_count() == 0);
  };
  auto other_grid = fresh_box(5);
  refused(other_grid, "was made with grid cells 6x4x4, this Dsmc has 5x4x4");

  const Mixture three{{species("N2"), 0.5}, {species("O2"), 0.3}, {species("Ar"), 0.2}};
  const Mixture argon{{species("N2"), 0.7}, {species("Ar"), 0.3}};
  const Mixture richer{{species("N2"), 0.6}, {species("O2"), 0.4}};
  CartesianGrid3 grid(Vec3::Zero(), Vec3(3e-3, 2e-3, 2e-3), {6, 4, 4});
  const BoxBoundary walls(grid.bounds(), {Face::periodic, Face::specular, Face::periodic});
  const DsmcSettings s = sim.settings();
  Dsmc other_mix(grid, three, Vss(three), LarsenBorgnakke(three), s, walls);
  refused(other_mix, "species count 2, this Dsmc has 3");
  Dsmc other_species(grid, argon, Vss(argon), LarsenBorgnakke(argon), s, walls);
  refused(other_species, "species 1 name O2, this Dsmc has Ar");
  const Mixture two{{species("N2"), 0.7}, {species("O2"), 0.3}};
  Dsmc other_fraction(grid, richer, Vss(richer), LarsenBorgnakke(richer), s, walls);
  refused(other_fraction, "species 0 mole fraction 0.69999999999999996, this Dsmc has 0.59999999999999998");
  Dsmc other_model(grid, two, Vhs(two), LarsenBorgnakke(two), s, walls);
  refused(other_model, "collision model Vss, this Dsmc has Vhs");
  Dsmc frozen(grid, two, Vss(two), LarsenBorgnakke(two, /*vibration=*/false), s, walls);
  refused(frozen, "internal energy model vibrational modes 1, this Dsmc has 0");
  Dsmc other_faces(grid, two, Vss(two), LarsenBorgnakke(two), s,
                   BoxBoundary(grid.bounds(), {Face::periodic, Face::periodic, Face::periodic}));
  refused(other_faces, "boundary 0 y/r lower face specular");
  auto with = [&](auto change) {
    DsmcSettings t = s;
    change(t);
    return Dsmc(grid, two, Vss(two), LarsenBorgnakke(two), t, walls);
  };
  auto seed = with([](DsmcSettings& t) { t.seed = 42; });
  refused(seed, "seed 41, this Dsmc has 42");
  auto weight = with([](DsmcSettings& t) { t.weight *= 2; });
  refused(weight, "weight F_N");
  auto dt = with([](DsmcSettings& t) { t.time_step = 1e-7; });
  refused(dt, "time step [s] 1.9999999999999999e-07, this Dsmc has 9.9999999999999995e-08");
  auto limit = with([](DsmcSettings& t) { t.equilibrium_limit = 0.5; });
  refused(limit, "equilibrium limit 0, this Dsmc has 0.5");
  // A jet's checkpoint read into a box: the grid type comes first.
  auto jet = make_jet();
  jet.run(3);
  const auto jet_path = temp_file("jet_shape");
  save_checkpoint(jet, jet_path);
  auto box = make_box();
  CHECK_THROWS_WITH_AS(load_checkpoint(box, jet_path),
                       doctest::Contains("was made with grid type AxisymmetricGrid, this Dsmc has CartesianGrid3"),
                       invalid_argument);
  // The same configuration reads it (the fingerprint is not over-strict).
  auto same = fresh_box();
  CHECK_NOTHROW(load_checkpoint(same, path));
  CHECK(same.step_count() == 4);
  std::filesystem::remove(path);
  std::filesystem::remove(jet_path);
}

TEST_CASE("Files that are no checkpoint, older formats, missing files and unwritable paths give regolith errors") {
  auto sim = small_box();
  const auto junk = temp_file("junk");
  std::ofstream(junk) << "time,density\n0,1e20\n";
  auto fresh = fresh_box();
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, junk), doctest::Contains("not a regolith DSMC checkpoint"),
                       invalid_argument);
  write_bytes(junk, {});
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, junk), doctest::Contains("not a regolith DSMC checkpoint"),
                       invalid_argument);
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, temp_file("does_not_exist")), doctest::Contains("cannot open checkpoint"),
                       invalid_argument);
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, std::filesystem::temp_directory_path()),
                       doctest::Contains("not a regular file"), invalid_argument);
  // A format-2 file (the previous layout) is refused with the reason.
  const auto path = temp_file("old");
  save_checkpoint(sim, path);
  auto bytes = read_bytes(path);
  const std::uint32_t two = 2;
  std::memcpy(bytes.data() + 8, &two, 4);
  write_bytes(path, bytes);
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, path), doctest::Contains("format version 2"), invalid_argument);
  // Unwritable: a directory that does not exist, and a path that is a directory.
  const auto nowhere = std::filesystem::temp_directory_path() / "regolith_no_such_dir" / "x.ckpt";
  CHECK_THROWS_WITH_AS(save_checkpoint(sim, nowhere), doctest::Contains("No such file or directory"), invalid_argument);
  CHECK_THROWS_WITH_AS(save_checkpoint(sim, nowhere), doctest::Contains(nowhere.string().c_str()), invalid_argument);
  const auto dir = std::filesystem::temp_directory_path() / "regolith_ckpt_dir";
  std::filesystem::create_directories(dir);
  CHECK_THROWS_AS(save_checkpoint(sim, dir), invalid_argument);
  CHECK(!std::filesystem::exists(dir.string() + ".part"));  // no temporary left behind
  std::filesystem::remove(dir);
  CHECK(fresh.store().size() == 0);
  std::filesystem::remove(path);
  std::filesystem::remove(junk);
}

TEST_CASE("A truncated checkpoint is refused at every kind of offset, and the Dsmc is left unchanged") {
  auto sim = small_box();
  const auto path = temp_file("truncated");
  save_checkpoint(sim, path);
  const auto good = read_bytes(path);
  const std::size_t n = good.size();
  const std::size_t settings = section(good, "SETT"), cells = section(good, "CELL", settings),
                    molecules = section(good, "MOLS", cells), sampler = section(good, "SMPL", molecules);
  MESSAGE("checkpoint of ", sim.store().size(), " molecules: ", n, " bytes; SETT at ", settings, ", MOLS at ",
          molecules, ", SMPL at ", sampler);
  const auto cut = temp_file("cut");
  {
    auto intact = fresh_box();
    load_checkpoint(intact, path);  // the untouched file reads
    CHECK(intact.store().size() == sim.store().size());
  }
  for (const std::size_t keep : {std::size_t{0}, std::size_t{4}, std::size_t{8}, std::size_t{12}, std::size_t{16},
                                 std::size_t{30}, settings + 2, settings + 20, cells + 9, molecules + 6,
                                 (molecules + sampler) / 2, sampler + 1, n / 2, n - 25, n - 24, n - 9, n - 8, n - 1}) {
    CAPTURE(keep);
    write_bytes(cut, std::vector<char>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(keep)));
    auto fresh = fresh_box();
    CHECK_THROWS_AS(load_checkpoint(fresh, cut), invalid_argument);
    CHECK(fresh.store().size() == 0);
    CHECK(fresh.step_count() == 0);
  }
  // Bytes appended after the trailer are damage too.
  auto longer = good;
  longer.push_back('x');
  write_bytes(cut, longer);
  auto fresh = fresh_box();
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, cut), doctest::Contains("truncated or damaged"), invalid_argument);
  std::filesystem::remove(cut);
  std::filesystem::remove(path);
}

TEST_CASE("Every single bit flip in the header, the fingerprint, the settings and the state is refused") {
  // Includes the two reported crashes: the sign bit of the time step (hung forever) and a
  // cell-index offset (segfault).
  auto sim = small_box();
  const auto path = temp_file("flip");
  save_checkpoint(sim, path);
  const auto good = read_bytes(path);
  const std::size_t n = good.size();
  const std::size_t settings = section(good, "SETT"), cells = section(good, "CELL", settings),
                    molecules = section(good, "MOLS", cells);
  // Offsets: every byte of the header, the first 200 bytes of the fingerprint, every byte of
  // the settings and the cell section's first 64 bytes, 200 spread over the molecules and
  // samplers, and every byte of the trailer; at each one bit (cycling through the 8 positions),
  // all 8 in the header and the trailer.
  std::vector<std::size_t> offsets;
  for (std::size_t k = 0; k < 16; ++k) offsets.push_back(k);
  for (std::size_t k = 16; k < std::min<std::size_t>(settings, 216); ++k) offsets.push_back(k);
  for (std::size_t k = settings; k < cells + 64; ++k) offsets.push_back(k);
  for (std::size_t k = 0; k < 200; ++k) offsets.push_back(molecules + (n - 24 - molecules) * k / 200);
  for (std::size_t k = n - 24; k < n; ++k) offsets.push_back(k);
  const auto flipped = temp_file("flipped");
  int tried = 0, checksum_messages = 0;
  auto fresh = fresh_box();  // a refused load leaves it unchanged, so one serves every flip
  for (const std::size_t off : offsets) {
    const bool frame = off < 16 || off >= n - 24;
    for (int bit = 0; bit < 8; ++bit) {
      if (!frame && bit != static_cast<int>((3 * off) % 8)) continue;  // one bit, cycling through all 8
      auto bad = good;
      bad[off] = static_cast<char>(bad[off] ^ (1 << bit));
      CAPTURE(off);
      CAPTURE(bit);
      try {
        load_from_memory(fresh, bad);
        FAIL("a damaged checkpoint was accepted");
      } catch (const invalid_argument& e) {
        const std::string what = e.what();
        checksum_messages += what.find("checksum") != std::string::npos;
      }
      CHECK(fresh.store().size() == 0);
      CHECK(fresh.step_count() == 0);
      ++tried;
    }
  }
  MESSAGE(tried, " single-bit flips over ", offsets.size(), " offsets of a ", n, "-byte file: all refused, ",
          checksum_messages, " by the checksum");
  CHECK(tried > 1000);
  // The reported hang: the sign bit of a time step (the sampler's, the one binary time step
  // left in the file; the run's own is a fingerprint field) - refused by the checksum, and
  // by the range check when the file is re-sealed (next test).
  const std::size_t dt_sign = section(good, "SMPL", molecules) + 4 + 1 + 4 + 7;
  auto bad = good;
  bad[dt_sign] = static_cast<char>(bad[dt_sign] ^ 0x80);
  write_bytes(flipped, bad);
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, flipped), doctest::Contains("checksum"), invalid_argument);
  std::filesystem::remove(flipped);
  std::filesystem::remove(path);
}

TEST_CASE("A file consistent with its checksum but holding impossible offsets is refused before use") {
  // A file written by a buggy or hostile writer has a valid checksum: the checks of each
  // count and offset must still stop it. Re-seal a corrupted body with a fresh checksum.
  auto sim = small_box();
  const auto path = temp_file("sealed");
  save_checkpoint(sim, path);
  const auto good = read_bytes(path);
  const auto reseal = [&](std::vector<char> b) {
    const std::uint64_t sum = gas::detail::Xxh64::of(b.data(), b.size() - 8);
    std::memcpy(b.data() + b.size() - 8, &sum, 8);
    write_bytes(path, b);
  };
  const std::size_t cells = section(good, "CELL"), molecules = section(good, "MOLS", cells);
  const std::uint32_t nc = sim.cell_count();
  const auto n = static_cast<std::uint64_t>(sim.store().size());
  // Layout of CELL: tag, ntc (u64 count + nc x 16 bytes), collisions (u64 + nc x 4), start (u64 + (nc+1) x 4).
  const std::size_t ntc = cells + 4, coll = ntc + 8 + 16 * nc, start = coll + 8 + 4 * nc;
  const auto put = [](std::vector<char>& b, std::size_t at, auto value) {
    std::memcpy(b.data() + at, &value, sizeof value);
  };
  struct Case {
    const char* what;
    std::function<void(std::vector<char>&)> edit;
  };
  const std::vector<Case> cases{
      {"an NTC array of 2^40 entries", [&](auto& b) { put(b, ntc, std::uint64_t{1} << 40); }},
      {"a cell index offset beyond the molecules",
       [&](auto& b) { put(b, start + 8 + 4 * std::size_t{nc}, static_cast<std::uint32_t>(n + 1000)); }},
      {"a cell index offset out of order",
       [&](auto& b) { put(b, start + 8 + 4 * 17, static_cast<std::uint32_t>(n + 1000)); }},
      {"a negative sampler time step (its sign bit)",
       [&](auto& b) { b[section(good, "SMPL", molecules) + 4 + 1 + 4 + 7] ^= static_cast<char>(0x80); }},
      {"a cell index that decreases", [&](auto& b) { put(b, start + 8 + 4 * 40, std::uint32_t{0}); }},
      {"a negative (sigma g)_max", [&](auto& b) { put(b, ntc + 8, -1.0); }},
      {"a NaN mean count", [&](auto& b) { put(b, ntc + 16, std::numeric_limits<double>::quiet_NaN()); }},
      {"2^33 molecules", [&](auto& b) { put(b, molecules + 4, std::uint64_t{1} << 33); }},
      {"a molecule count one too high", [&](auto& b) { put(b, molecules + 4, n + 1); }},
      {"a cell key beyond the grid",
       [&](auto& b) { put(b, molecules + 4 + 8 + (8 + 24 * n) * 2 + 8 + 4 * 5, std::uint32_t{nc + 3}); }},
  };
  for (const auto& c : cases) {
    CAPTURE(c.what);
    auto b = good;
    c.edit(b);
    reseal(b);
    auto fresh = fresh_box();
    CHECK_THROWS_AS(load_checkpoint(fresh, path), invalid_argument);
    CHECK(fresh.store().size() == 0);
  }
  // A fingerprint field re-sealed with another value is a configuration difference.
  auto b = good;
  const auto at = std::string_view(b.data(), b.size()).find("6x4x4");
  REQUIRE(at != std::string_view::npos);
  b[at] = '7';
  reseal(b);
  auto fresh = fresh_box();
  CHECK_THROWS_WITH_AS(load_checkpoint(fresh, path), doctest::Contains("grid cells 7x4x4, this Dsmc has 6x4x4"),
                       invalid_argument);
  std::filesystem::remove(path);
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
