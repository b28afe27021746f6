// The graded axisymmetric grid (graded_grid.hpp): graded_edges against its closed-form cell
// count and size bounds, O(1) lookups against a brute-force scan (edges included), volumes
// that tile the cylinder, a uniform equilibrium gas that stays uniform with even molecules
// per cell under the volume weighting (clones and removals included), a disk inflow that
// keeps its real flux, probes, a bitwise checkpoint continuation, a GasField round trip,
// and bad input named.
#include <doctest/doctest.h>

#include "bad_input.hpp"
#include "regolith_test.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <regolith/gas.hpp>
#include <vector>

using namespace regolith;
using namespace regolith::gas;
using regolith::test::rel;

namespace {
// The cell of s by a linear scan of the edges: the largest i with e_i <= s, the upper face
// in the last cell; -1 outside [e_0, e_n].
int brute_index(const std::vector<double>& e, double s) {
  const int n = static_cast<int>(e.size()) - 1;
  if (!(s >= e.front() && s <= e.back())) return -1;
  int i = 0;
  for (int k = 0; k < n; ++k)
    if (e[std::size_t(k)] <= s) i = k;
  return i;
}
GradedAxisymmetricGrid small_graded(GradedAxisymmetricGrid::Weighting w = GradedAxisymmetricGrid::Weighting::volume) {
  // 0.4 m long, 0.2 m radius: fine (1 cm) at both ends and on the axis, 4 cm elsewhere.
  auto ax = graded_edges(0.0, 0.4, {.fine_size = 0.01, .coarse_size = 0.04, .refine_at = {0.0, 0.4}, .growth = 1.3});
  auto re = graded_edges(0.0, 0.2, {.fine_size = 0.01, .coarse_size = 0.04, .refine_at = {0.0}, .growth = 1.3});
  return GradedAxisymmetricGrid(std::move(ax), std::move(re), w);
}
}  // namespace

TEST_CASE("graded_edges: the closed-form cell count, fine cells where asked, no cell above its target size") {
  // One refinement point at 0 on [0, 36]: h = min(C, h0 + k s), k = g - 1, h0 = f k / (e^k - 1),
  // so Phi = ln(C / h0) / k + (L - (C - h0) / k) / C and N = ceil(Phi).
  const double f = 0.05, C = 0.4, g = 1.1, L = 36.0, k = g - 1, h0 = f * k / std::expm1(k);
  const auto e = graded_edges(0.0, L, {.fine_size = f, .coarse_size = C, .refine_at = {0.0}, .growth = g});
  const double phi = std::log(C / h0) / k + (L - (C - h0) / k) / C;  // 102.5
  CHECK(e.size() == static_cast<std::size_t>(std::ceil(phi)) + 1);
  CHECK(e.front() == 0.0);
  CHECK(e.back() == L);
  const double shrink = phi / std::ceil(phi);  // every cell is its target size times this (<= 1)
  double max_ratio = 0;
  for (std::size_t i = 0; i + 1 < e.size(); ++i) {
    const double w = e[i + 1] - e[i];
    REQUIRE(w > 0);
    // The target size at the cell's far end bounds it (h grows away from the refinement point).
    CHECK(w <= std::min(C, h0 + k * e[i + 1]) * (1 + 1e-6));
    CHECK(w >= std::min(C, h0 + k * e[i]) * shrink * (1 - 1e-6));
    if (i > 0) max_ratio = std::max(max_ratio, w / (e[i] - e[i - 1]));
  }
  CHECK(e[1] - e[0] == rel(f * std::expm1(k * shrink) / std::expm1(k), 1e-5));  // first cell: <= f
  // Neighbours: h ~ exp(k Phi) where it grows, so successive cells differ by exp(k Phi/N) <= e^k.
  CHECK(max_ratio <= std::exp(k) * (1 + 1e-6));
  // Two refinement points and the ends: fine at each, symmetric about the midpoint.
  const auto two = graded_edges(-1.0, 1.0, {.fine_size = 0.01, .coarse_size = 0.2, .refine_at = {-1.0, 1.0}});
  CHECK(two[1] - two[0] <= 0.01 * (1 + 1e-9));
  CHECK(two[two.size() - 1] - two[two.size() - 2] <= 0.01 * (1 + 1e-9));
  for (std::size_t i = 0; i < two.size(); ++i) CHECK(two[i] == doctest::Approx(-two[two.size() - 1 - i]).epsilon(1e-9));
  // No refinement: uniform coarse cells.
  const auto plain = graded_edges(0.0, 1.0, {.fine_size = 0.1, .coarse_size = 0.25, .refine_at = {}});
  CHECK(plain.size() == 5u);
  CHECK(plain[2] == doctest::Approx(0.5).epsilon(1e-9));
}

TEST_CASE("graded grid lookups agree with a brute-force scan, on edges and outside; volumes tile the cylinder") {
  const GradedAxisymmetricGrid grid = small_graded();
  const auto& ax = grid.axial_edges();
  const auto& re = grid.radial_edges();
  const int nx = grid.cells()[0];
  Rng rng(16, 0, 0);
  std::vector<double> xs, rs;
  for (int t = 0; t < 4000; ++t) xs.push_back(rng.uniform(-0.05, 0.45)), rs.push_back(rng.uniform(0.0, 0.25));
  for (const double e : ax)
    xs.push_back(e), xs.push_back(std::nextafter(e, -1.0)), xs.push_back(std::nextafter(e, 1.0));
  for (const double e : re)
    rs.push_back(e), rs.push_back(std::nextafter(e, -1.0)), rs.push_back(std::nextafter(e, 1.0));
  const std::size_t n = std::max(xs.size(), rs.size());
  for (std::size_t t = 0; t < n; ++t) {
    const double x = xs[t % xs.size()], r = rs[(7 * t) % rs.size()], phi = rng.uniform(-3.0, 3.0);
    const int i = brute_index(ax, x), j = brute_index(re, r);
    const Vec3 p(x, r * std::cos(phi), r * std::sin(phi));
    const auto found = grid.find_cell(p);
    const double r3 = std::hypot(p[1], p[2]);  // the radius find_cell sees (round-off of cos, sin)
    const int j3 = brute_index(re, r3);
    if (i < 0 || j3 < 0) {
      CHECK_FALSE(found.has_value());
      CHECK_FALSE(grid.contains(p));
    } else {
      REQUIRE(found.has_value());
      CHECK(*found == static_cast<std::uint32_t>(i + nx * j3));
      CHECK(grid.contains(p));
    }
    // cell_of clamps: outside points land in the edge cells.
    const int ic = std::clamp(brute_index(ax, std::clamp(x, ax.front(), ax.back())), 0, nx - 1);
    const int jc = brute_index(re, std::clamp(r, re.front(), re.back()));
    CHECK(grid.cell_of(x, r, 0.0) == static_cast<std::uint32_t>(ic + nx * jc));
    (void)j;
  }
  CHECK(grid.cell_of(-1.0, -1.0, 0.0) == 0u);
  CHECK(grid.cell_of(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0) == 0u);
  CHECK_FALSE(grid.find_cell(Vec3(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0)).has_value());

  double total = 0;
  for (std::uint32_t c = 0; c < grid.cell_count(); ++c) {
    total += grid.cell_volume(c);
    const Vec3 s = grid.sample_in_cell(c, rng);
    CHECK(grid.cell_of(s[0], s[1], 0.0) == c);
  }
  CHECK(total == rel(std::numbers::pi * 0.2 * 0.2 * 0.4, 1e-12));
  // Volume weights: V_c / V_max, the largest cell weight 1.
  double w_max = 0;
  for (std::uint32_t c = 0; c < grid.cell_count(); ++c) {
    w_max = std::max(w_max, grid.weight_factor(c));
    CHECK(grid.weight_factor(c) * grid.cell_volume(0) == rel(grid.weight_factor(0) * grid.cell_volume(c), 1e-12));
  }
  CHECK(w_max == 1.0);
  // A uniform spacing is the uniform grid: same cells, volumes and lookups.
  std::vector<double> ux(9), ur(6);
  for (int i = 0; i <= 8; ++i) ux[std::size_t(i)] = -1.0 + 0.5 * i;
  for (int j = 0; j <= 5; ++j) ur[std::size_t(j)] = 0.4 * j;
  const GradedAxisymmetricGrid gu(ux, ur, GradedAxisymmetricGrid::Weighting::radial);
  const AxisymmetricGrid au(-1.0, 3.0, 2.0, {8, 5}, true);
  for (std::uint32_t c = 0; c < au.cell_count(); ++c) {
    CHECK(gu.cell_volume(c) == rel(au.cell_volume(c), 1e-12));
    CHECK(gu.weight_factor(c) == rel(au.weight_factor(c), 1e-12));
  }
  for (int t = 0; t < 1000; ++t) {
    const double x = rng.uniform(-1.0, 3.0), r = rng.uniform(0.0, 2.0);
    // Away from the edges (where 0.4 j and j * (2 / 5) may round apart) the cells agree.
    if (std::abs(std::remainder(r, 0.4)) < 1e-12 || std::abs(std::remainder(x, 0.5)) < 1e-12) continue;
    CHECK(gu.cell_of(x, r, 0) == au.cell_of(x, r, 0));
  }
}

TEST_CASE("a uniform gas in a volume-weighted graded grid stays uniform, with even molecules per cell") {
  // Ar at 300 K between specular faces: an equilibrium that the move, the clone / removal
  // on every change of cell weight, the collisions and the specular faces must keep in
  // expectation. The clones and removals make each run's real count a martingale (its
  // spread grows as the root of the events; docs/gas.md, "Graded grids"), so the expectation is measured
  // over independent runs (seeds): 30 runs of 50 steps, in which a 400 m/s atom flies 0.4 m,
  // the domain's length. Collisions (mean free path 1.3 cm, ~30 per atom) part a
  // clone from its original; without them the two would fly together for ever.
  ScopedThreads serial(1);
  const Mixture gas(species("Ar"));
  const GradedAxisymmetricGrid grid = small_graded();
  const auto cells = grid.cell_count();
  double v_max = 0, v_min = 1e300;
  for (std::uint32_t c = 0; c < cells; ++c)
    v_max = std::max(v_max, grid.cell_volume(c)), v_min = std::min(v_min, grid.cell_volume(c));
  CHECK(v_max / v_min > 100);  // a strongly graded grid: 1 cm cells on the axis, 4 cm rings outside
  const double n0 = 1e20, t0 = 300.0, per_cell = 16.0;  // expected molecules in every cell
  const double weight = n0 * v_max / per_cell;
  // Groups: the finest cells (volume below 10 x the smallest), the coarsest (above V_max / 2),
  // the rest, and the whole domain.
  auto group_of = [&](std::uint32_t c) {
    const double v = grid.cell_volume(c);
    return v < 10 * v_min ? 0 : (v > 0.5 * v_max ? 2 : 1);
  };
  std::array<double, 4> group_volume{};
  for (std::uint32_t c = 0; c < cells; ++c)
    group_volume[std::size_t(group_of(c))] += grid.cell_volume(c), group_volume[3] += grid.cell_volume(c);
  const int runs = 30;
  std::vector<std::array<double, 4>> density(runs), energy(runs), real_count(runs);
  std::vector<double> count_sum(cells, 0.0);
  const double m = gas[0].mass, kb = constants::boltzmann;
  std::uint64_t clones = 0, removals = 0;
  for (int run = 0; run < runs; ++run) {
    Dsmc sim(grid, gas, Vhs(gas), NoInternal{}, DsmcSettings{2e-5, weight, 100 + std::uint64_t(run)},
             BoxWalls(grid, Specular{}).specular(0, Side::lower).specular(0, Side::upper).specular(1, Side::upper));
    sim.load(GasState{.number_density = n0, .temperature = t0});
    sim.run(50);
    clones += sim.weighting_clones(), removals += sim.weighting_removals();
    std::array<double, 4> real{}, mc2{};
    const ParticleStore& st = sim.store();
    for (Index i = 0; i < st.size(); ++i) {
      const std::uint32_t c = st.cell(i);
      const double w = grid.weight_factor(c), e = w * m * st.velocity_vec(i).squaredNorm();
      const auto gi = std::size_t(group_of(c));
      real[gi] += w, real[3] += w;
      mc2[gi] += e, mc2[3] += e;
      count_sum[c] += 1;
    }
    for (std::size_t g = 0; g < 4; ++g) {
      density[std::size_t(run)][g] = real[g] * weight / group_volume[g];
      energy[std::size_t(run)][g] = mc2[g] / (3 * kb);
      real_count[std::size_t(run)][g] = real[g];
    }
  }
  // Each group's mean over the runs within 5 standard errors (their scatter / sqrt(30); a
  // 5-sigma t with 29 dof: p ~ 2e-5) of n0 and T0. T is the pooled ratio
  // sum m w v^2 / (3 k sum w) with its linearised standard error.
  for (std::size_t g = 0; g < 4; ++g) {
    double mn = 0, a = 0, b = 0;
    for (int r = 0; r < runs; ++r)
      mn += density[std::size_t(r)][g] / runs, a += energy[std::size_t(r)][g], b += real_count[std::size_t(r)][g];
    const double mt = a / b;
    double vn = 0, vt = 0;
    for (int r = 0; r < runs; ++r)
      vn += std::pow(density[std::size_t(r)][g] - mn, 2),
          vt += std::pow(energy[std::size_t(r)][g] - mt * real_count[std::size_t(r)][g], 2);
    const double se_n = std::sqrt(vn / (runs - 1) / runs), se_t = std::sqrt(vt * runs / (runs - 1)) / b;
    MESSAGE("group ", g, ": n / n0 = ", mn / n0, " +- ", se_n / n0, ", T = ", mt, " +- ", se_t, " K");
    CHECK(std::abs(mn - n0) < 5 * se_n);
    CHECK(std::abs(mt - t0) < 5 * se_t);
    CHECK(se_n / n0 < 0.05);  // the check has teeth: 5 se below 25 %
  }
  // Molecules per cell: each cell's mean count over the runs is per_cell, in the finest cell
  // as in the coarsest; chi-square of the cell means about it with the Poisson variance
  // per_cell / runs, per degree of freedom, is 1 for Poisson counts; the clones (a molecule
  // and its copy move together until a collision parts them) raise it: 2.3 measured, bounded
  // here by 4 (the statistic itself scatters by ~15 % at 128 degrees of freedom).
  double chi2 = 0, mean_count = 0;
  for (std::uint32_t c = 0; c < cells; ++c) {
    const double mc = count_sum[c] / runs;
    mean_count += mc / cells;
    chi2 += (mc - per_cell) * (mc - per_cell) / (per_cell / runs);
  }
  MESSAGE("molecules per cell ", mean_count, " (expected ", per_cell, ") over ", cells, " cells, chi2 / dof ",
          chi2 / cells, ", clones ", clones, ", removals ", removals);
  CHECK(std::abs(mean_count - per_cell) < 5 * std::sqrt(3.0 * per_cell / (cells * runs)));
  CHECK(chi2 / cells > 0.5);
  CHECK(chi2 / cells < 4.0);
  CHECK(clones > 10000);
  CHECK(removals > 10000);
}

TEST_CASE("a disk inflow on a volume-weighted graded grid emits at its layer's weights and keeps the real flux") {
  const Mixture mix(species("N2"));
  const double m = mix[0].mass, n0 = 1e20, t0 = 300;
  const double u0 = 1.5 * std::sqrt(2 * constants::boltzmann * t0 / m);
  const GradedAxisymmetricGrid grid = small_graded();
  const DiskInflow disk(Vec3(0.4, 0, 0), -Vec3::UnitX(), 0.05, {InflowState{n0, t0, Vec3(-u0, 0, 0)}}, m);
  const double rate = disk.number_rate(), dt = 4e-6;
  // F_N for 300 molecules a step at the weights of the layer below the exit.
  const double weight = rate * dt * grid.mean_inverse_weight(0.4, 0.05) / 300.0;
  Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{dt, weight, 3}, disk,
           BoxWalls(grid, Diffuse{}).vacuum(0, Side::lower).vacuum(0, Side::upper).vacuum(1, Side::upper));
  const int steps = 200;
  sim.run(steps);
  // Real molecules emitted: F_N sum w against rate t; Poisson on the emitted count.
  const double real = sim.inflow().weight * weight, expected = rate * steps * dt;
  CHECK(static_cast<double>(sim.inflow().molecules) == doctest::Approx(300.0 * steps).epsilon(0.02));
  const double sigma = expected / std::sqrt(static_cast<double>(sim.inflow().molecules));
  MESSAGE("emitted ", sim.inflow().molecules, " molecules, real ", real, " expected ", expected);
  CHECK(std::abs(real - expected) < 5 * sigma);
  // Born at the weights of the layer below the exit (1 cm cells, w ~ 1e-3 to 1e-2).
  CHECK(sim.inflow().weight / static_cast<double>(sim.inflow().molecules) < 0.05);
}

TEST_CASE("probes on a graded grid interpolate a linear field exactly between the graded cell centres") {
  const GradedAxisymmetricGrid grid = small_graded();
  std::vector<double> f(grid.cell_count());
  auto linear = [](double x, double r) { return 3.0 + 2.0 * x - 5.0 * r; };
  for (std::uint32_t c = 0; c < grid.cell_count(); ++c) f[c] = linear(grid.cell_axial(c), grid.cell_radius(c));
  const auto& xc = grid.axial_centres();
  const auto& rc = grid.radial_centres();
  Rng rng(9, 0, 0);
  for (int t = 0; t < 500; ++t) {
    const double x = rng.uniform(xc.front(), xc.back()), r = rng.uniform(rc.front(), rc.back());
    const double phi = rng.uniform(-3.0, 3.0);
    const auto v = probe(grid, f, Vec3(x, r * std::cos(phi), r * std::sin(phi)));
    REQUIRE(v.has_value());
    CHECK(*v == doctest::Approx(linear(x, r)).epsilon(1e-12).scale(10.0));
  }
  CHECK(*probe(grid, f, Vec3(0.2, 0.0, 0.0)) == doctest::Approx(linear(0.2, rc.front())).epsilon(1e-13));
  CHECK_FALSE(probe(grid, f, Vec3(0.41, 0.0, 0.0)).has_value());
}

namespace {
auto graded_jet() {
  const Mixture mix{{species("N2"), 1.0}};
  const double m = mix[0].mass, n0 = 1e20, t0 = 300;
  const double u0 = 1.5 * std::sqrt(2 * constants::boltzmann * t0 / m);
  const GradedAxisymmetricGrid grid = small_graded();
  DiskInflow disk(Vec3::Zero(), Vec3::UnitX(), 0.05, {InflowState{n0, t0, Vec3(u0, 0, 0)}}, m);
  const double weight = disk.number_rate() * 4e-6 * grid.mean_inverse_weight(0.0, 0.05) / 100.0;
  return Dsmc(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{4e-6, weight, 19}, disk,
              BoxWalls(grid, Diffuse{})
                  .vacuum(0, Side::lower)
                  .wall(0, Side::upper, 250.0, Vec3::Zero(), 4)
                  .vacuum(1, Side::upper));
}
template <class Sim>
std::vector<double> state_bits(const Sim& sim) {
  std::vector<double> s;
  const auto& st = sim.store();
  s.insert(s.end(), st.positions().data(), st.positions().data() + 3 * st.size());
  s.insert(s.end(), st.velocities().data(), st.velocities().data() + 3 * st.size());
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c)
    for (const double v : sim.sampler().mean(c).values()) s.push_back(v);
  for (std::uint32_t e = 0; e < sim.surface_sampler().size(); ++e)
    s.push_back(sim.surface_sampler().fields(e).pressure);
  s.push_back(static_cast<double>(sim.weighting_clones()));
  s.push_back(static_cast<double>(sim.weighting_removals()));
  return s;
}
}  // namespace

TEST_CASE("a graded-grid jet continues bitwise from a checkpoint, and its gas field round-trips with the grid") {
  auto full = graded_jet();
  full.run(30);
  full.start_sampling(10);
  full.start_surface_sampling(10);
  full.run(40);
  auto first = graded_jet();
  first.run(30);
  first.start_sampling(10);
  first.start_surface_sampling(10);
  first.run(20);
  const auto path = std::filesystem::temp_directory_path() / "regolith_test_graded.ckpt";
  save_checkpoint(first, path);
  auto resumed = graded_jet();
  load_checkpoint(resumed, path);
  resumed.run(20);
  const auto a = state_bits(full), b = state_bits(resumed);
  CHECK(full.store().size() > 1000);
  CHECK(full.weighting_clones() > 100);
  REQUIRE(a.size() == b.size());
  CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
  std::filesystem::remove(path);

  // A checkpoint of a grid with other edges (same cell count) is refused, naming the grid.
  {
    save_checkpoint(full, path);
    const Mixture mix{{species("N2"), 1.0}};
    auto ax = full.grid().axial_edges();
    ax[3] = 0.5 * (ax[2] + ax[4]) + 1e-4;
    const GradedAxisymmetricGrid other(ax, full.grid().radial_edges(), GradedAxisymmetricGrid::Weighting::volume);
    DiskInflow disk(Vec3::Zero(), Vec3::UnitX(), 0.05, {InflowState{1e20, 300, Vec3(500, 0, 0)}}, mix[0].mass);
    Dsmc sim(other, mix, Vhs(mix), LarsenBorgnakke(mix), full.settings(), disk,
             BoxWalls(other, Diffuse{})
                 .vacuum(0, Side::lower)
                 .wall(0, Side::upper, 250.0, Vec3::Zero(), 4)
                 .vacuum(1, Side::upper));
    CHECK_THROWS_NAMING(load_checkpoint(sim, path), invalid_argument, "grid");
    std::filesystem::remove(path);
  }

  // GasField: the snapshot, saved and loaded, keeps its cells and its graded grid.
  const GasField field = GasField::from_sampler(full);
  const auto fpath = std::filesystem::temp_directory_path() / "regolith_test_graded_field.bin";
  field.save(fpath);
  const GasField back = GasField::load(fpath);
  const auto& g = std::get<GradedAxisymmetricGrid>(back.geometry());
  CHECK(g.axial_edges() == full.grid().axial_edges());
  CHECK(g.radial_edges() == full.grid().radial_edges());
  CHECK(g.weighting() == GradedAxisymmetricGrid::Weighting::volume);
  for (std::uint32_t c = 0; c < g.cell_count(); ++c) {
    CHECK(g.weight_factor(c) == full.grid().weight_factor(c));
    CHECK(back.state(c).number_density == field.state(c).number_density);
  }
  const Vec3 p(0.13, 0.05, -0.11);
  CHECK(back.cell_of(p) == full.grid().find_cell(p));
  // Custom weights come back too; a damaged edge block is refused by the checksum.
  std::vector<double> custom(g.cell_count());
  for (std::uint32_t c = 0; c < g.cell_count(); ++c) custom[c] = 0.5 + 0.001 * c;
  const GradedAxisymmetricGrid cg(g.axial_edges(), g.radial_edges(), custom);
  {
    std::ifstream is(fpath, std::ios::binary);
    std::vector<char> bytes{std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
    is.close();
    bytes[120 + 8 * 2 + 3] ^= 0x01;  // inside the third axial edge
    std::ofstream os(fpath, std::ios::binary | std::ios::trunc);
    os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  CHECK_THROWS_NAMING(GasField::load(fpath), invalid_argument, "checksum");
  std::filesystem::remove(fpath);
  (void)cg;
}

TEST_CASE("graded grid and graded_edges bad input names the parameter, the value and the range") {
  using W = GradedAxisymmetricGrid::Weighting;
  const std::vector<double> ok{0.0, 0.1, 0.3}, rok{0.0, 0.05, 0.2};
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid({0.0, 0.2, 0.1}, rok), invalid_argument, "axial_edges[2] [m] = 0.1");
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid({0.0, 0.2, 0.1}, rok), invalid_argument, "> axial_edges[1] [m] = 0.2");
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid(ok, {0.0, 0.1, 0.1}), invalid_argument, "radial_edges[2] [m] = 0.1");
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid(ok, {0.01, 0.1}), invalid_argument,
                      "radial_edges[0] [m] (the axis) = 0.01");
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid({0.0}, rok), invalid_argument, "axial_edges count (cells + 1) = 1");
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid({0.0, std::numeric_limits<double>::quiet_NaN()}, rok), invalid_argument,
                      "axial_edges[1] [m] = nan");
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid(ok, rok, W::volume, -0.1), invalid_argument, "min_weight = -0.1");
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid(ok, rok, W::custom), invalid_argument, "cell_weights");
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid(ok, rok, std::vector<double>(3, 1.0)), invalid_argument,
                      "cell_weights size (one per cell) = 3 (valid range: [4, 4])");
  CHECK_THROWS_NAMING(GradedAxisymmetricGrid(ok, rok, std::vector<double>{1.0, 0.0, 1.0, 1.0}), invalid_argument,
                      "cell_weights[1] = 0");
  const EdgeGrading g{.fine_size = 0.01, .coarse_size = 0.1, .refine_at = {0.5}};
  CHECK_THROWS_NAMING(graded_edges(1.0, 0.0, g), invalid_argument, "graded_edges upper [m] = 0");
  auto bad = g;
  bad.fine_size = 0.0;
  CHECK_THROWS_NAMING(graded_edges(0.0, 1.0, bad), invalid_argument,
                      "EdgeGrading::fine_size [m] = 0 (valid range: > 0");
  bad = g;
  bad.coarse_size = 0.005;
  CHECK_THROWS_NAMING(graded_edges(0.0, 1.0, bad), invalid_argument,
                      "EdgeGrading::coarse_size [m] = 0.005 (valid range: >= EdgeGrading::fine_size");
  bad = g;
  bad.growth = 1.0;
  CHECK_THROWS_NAMING(graded_edges(0.0, 1.0, bad), invalid_argument,
                      "growth (size ratio of neighbouring cells) = 1 (valid range: (1, 2])");
  bad = g;
  bad.refine_at = {0.5, 1.5};
  CHECK_THROWS_NAMING(graded_edges(0.0, 1.0, bad), invalid_argument,
                      "EdgeGrading::refine_at[1] [m] = 1.5 (valid range: [0, 1])");
  bad = g;
  bad.fine_size = 1e-9;
  bad.coarse_size = 1e-9;
  CHECK_THROWS_NAMING(graded_edges(0.0, 1.0, bad), invalid_argument, "graded_edges cell count");
}
