// Boundaries under radial weighting: wall hits count with their molecule's weight, a disk
// emits each radial cell's share at that cell's weight; and a symmetry plane halves a
// symmetric flow.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <regolith/gas.hpp>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::rel;

namespace {
const double kb = constants::boltzmann;
}  // namespace

TEST_CASE(
    "Diffuse walls of a closed radially weighted cylinder in equilibrium feel the pressure nkT, no shear and no "
    "heat flux") {
  ScopedThreads serial(1);  // physics, not threading (16000 molecules: oversubscribed cores stall 2 threads)
  const Mixture mix{{species("Ar"), 1.0}};
  const double n = 1e20, t = 300.0;
  AxisymmetricGrid grid(0.0, 1.0, 1.0, {4, 8}, /*radial_weighting=*/true);
  Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{2e-4, n * std::numbers::pi / 8000.0, 6},
           BoxWalls(grid, Diffuse{})
               .wall(0, Side::lower, t, Vec3::Zero(), 4)
               .wall(0, Side::upper, t, Vec3::Zero(), 4)
               .wall(1, Side::upper, t, Vec3::Zero(), 4));
  sim.load(GasState{.number_density = n, .temperature = t});
  sim.start_sampling(20);
  sim.start_surface_sampling(20);
  sim.run(800);
  // Clone/removal noise makes the content random-walk, so the pressure is compared with
  // the density sampled over the same steps (domain mean, volume weighted; its batch error
  // is a fraction of the elements').
  double content = 0, content_var = 0;
  for (std::uint32_t c = 0; c < grid.cell_count(); ++c) {
    content += sim.sampler().mean(c).number_density * grid.cell_volume(c);
    content_var += std::pow(sim.sampler().standard_error(c).number_density * grid.cell_volume(c), 2);
  }
  const double n_mean = content / std::numbers::pi, n_error = std::sqrt(content_var) / std::numbers::pi;
  CHECK(n_mean == rel(n, 0.1));  // the random walk stays small
  const auto& ss = sim.surface_sampler();
  REQUIRE(ss.size() == 12);
  double chi2 = 0;
  for (std::uint32_t k = 0; k < ss.size(); ++k) {
    const SurfaceFields f = ss.fields(k);
    const double p = n_mean * kb * t, p_error = std::hypot(f.pressure_error, n_error * kb * t);
    CAPTURE(k);
    CAPTURE(f.pressure / p);
    // An unweighted count of hits would be off by the weight (1/16 .. 15/16 on these
    // elements); batch errors are 1-3 %, 4 sigma bands.
    CHECK(f.pressure_error < 0.03 * p);
    CHECK(std::abs(f.pressure - p) < 4 * p_error);
    CHECK(std::abs(f.shear_stress) < 4 * f.shear_stress_error);
    CHECK(std::abs(f.heat_flux) < 4 * f.heat_flux_error);
    chi2 += std::pow((f.pressure - p) / p_error, 2);
  }
  MESSAGE("weighted cylinder: n / n_loaded = ", n_mean / n, ", pressure chi2 over 12 elements = ", chi2);
  CHECK(chi2 < 32.9);  // chi-square, 12 dof, p = 0.001
}

TEST_CASE("A disk on a radially weighted grid emits at each cell's weight and keeps the real flux") {
  ScopedThreads serial(1);
  const Mixture mix{{species("Ar"), 1.0}};
  const double m = mix[0].mass, n0 = 1e18, t0 = 300.0, radius = 0.1;
  const double u0 = std::sqrt(2 * kb * t0 / m);
  AxisymmetricGrid grid(0.0, 1.0, 0.5, {20, 10}, /*radial_weighting=*/true);  // disk spans rings 0 and 1
  DiskInflow disk(Vec3::Zero(), Vec3::UnitX(), radius, {InflowState{n0, t0, Vec3(u0, 0, 0)}}, m);
  const double f_n = n0 * 2e-6, dt = 2.5e-5;
  Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{dt, f_n, 3}, disk,
           BoxWalls(grid, Specular{}).vacuum(0, Side::lower).vacuum(0, Side::upper).vacuum(1, Side::upper));
  const int steps = 200;
  sim.run(steps);
  const double real_rate = disk.number_rate();
  // Real molecules emitted: F_N sum w. The count of each of the two segments is random only
  // through its rounding, sigma <= sqrt(steps sum w^2 / 4) (w = 0.05 and 0.15).
  const double w0 = grid.weight_factor(0), w1 = grid.weight_factor(static_cast<std::uint32_t>(grid.cells()[0]));
  const double sigma = std::sqrt(steps * (w0 * w0 + w1 * w1) / 4.0);
  const double expected = real_rate * steps * dt / f_n;
  CAPTURE(sim.inflow().weight / expected);
  CHECK(std::abs(sim.inflow().weight - expected) < 5 * sigma);
  // Emitted counts: ring 0 (a quarter of the area) at w0 = 0.05, ring 1 at w1 = 0.15, so
  // A/4/w0 + 3A/4/w1 = 10 A molecules instead of A / w_min = 20 A at the smallest weight.
  const double at_min_weight = expected / w0;
  const double zoned = expected * (0.25 / w0 + 0.75 / w1);
  CHECK(static_cast<double>(sim.inflow().molecules) == rel(zoned, 0.01));  // sigma 0.1 %
  CHECK(static_cast<double>(sim.inflow().molecules) < 0.55 * at_min_weight);
  // Balance in counts still exact.
  CHECK(static_cast<long long>(sim.inflow().molecules + sim.weighting_clones()) -
            static_cast<long long>(sim.total_outflow().molecules + sim.weighting_removals()) ==
        static_cast<long long>(sim.store().size()));
  MESSAGE("zoned disk: emitted ", sim.inflow().molecules, " (", at_min_weight, " at w_min), real emitted / exact ",
          sim.inflow().weight / expected, ", removals ", sim.weighting_removals(), ", clones ", sim.weighting_clones());
}

namespace {
// Two equal beams of argon meeting head on in a slab (inflow at both ends, s = 0.5 inward,
// vacuum faces, VHS collisions, Kn ~ 0.25): the full slab [-L, L], or its half [0, L] with a
// symmetry plane at x = 0. Returns density and T_x per cell with batch errors, mirrored so
// that entry i is the cell at distance (i + 1/2) dx from the plane.
struct Profile {
  std::vector<double> n, n_err, tx, tx_err;
};
Profile counterflow(bool half) {
  const Mixture mix{{species("Ar"), 1.0}};
  const double m = mix[0].mass, n0 = 1e20, t0 = 300.0, len = 0.05;
  const double vmp = std::sqrt(2 * kb * t0 / m);
  const int cells = 10;
  const InflowState beam_right{n0, t0, Vec3(0.5 * vmp, 0, 0)}, beam_left{n0, t0, Vec3(-0.5 * vmp, 0, 0)};
  CartesianGrid3 grid(Vec3(half ? 0.0 : -len, 0, 0), Vec3(len, 0.01, 0.01), {half ? cells : 2 * cells, 1, 1});
  const DsmcSettings settings{0.2 * (len / cells) / vmp, 1.25e11, half ? 31u : 32u};
  const BoxBoundary periodic(grid.bounds(), {Face::open, Face::periodic, Face::periodic});
  Profile p;
  const auto collect = [&](auto& sim) {
    sim.reset_sigma_g_max(t0);
    sim.run(300);
    sim.start_sampling(50);
    sim.run(1000);
    const int offset = half ? 0 : cells;
    for (int i = 0; i < cells; ++i) {
      double n = 0, ne = 0, tx = 0, te = 0;
      const std::vector<int> mirror = half ? std::vector<int>{i} : std::vector<int>{offset + i, offset - 1 - i};
      for (const int c : mirror) {
        const auto f = sim.sampler().mean(static_cast<std::uint32_t>(c));
        const auto e = sim.sampler().standard_error(static_cast<std::uint32_t>(c));
        n += f.number_density / mirror.size();
        ne += e.number_density * e.number_density / (mirror.size() * mirror.size());
        tx += f.t_axis[0] / mirror.size();
        te += e.t_axis[0] * e.t_axis[0] / (mirror.size() * mirror.size());
      }
      p.n.push_back(n);
      p.n_err.push_back(std::sqrt(ne));
      p.tx.push_back(tx);
      p.tx_err.push_back(std::sqrt(te));
    }
  };
  if (half) {
    Dsmc sim(grid, mix, Vhs(mix), NoInternal{}, settings, face_inflow(grid, 0, Side::upper, beam_left, m),
             BoxWalls(grid, Specular{}).symmetry(0, Side::lower).vacuum(0, Side::upper), periodic);
    collect(sim);
  } else {
    Dsmc sim(grid, mix, Vhs(mix), NoInternal{}, settings, face_inflow(grid, 0, Side::lower, beam_right, m),
             face_inflow(grid, 0, Side::upper, beam_left, m),
             BoxWalls(grid, Specular{}).vacuum(0, Side::lower).vacuum(0, Side::upper), periodic);
    collect(sim);
  }
  return p;
}
}  // namespace

TEST_CASE("A half domain with a symmetry plane gives the fields of the full symmetric domain") {
  ScopedThreads serial(1);
  const Profile half = counterflow(true), full = counterflow(false);
  double chi2 = 0;
  for (std::size_t i = 0; i < half.n.size(); ++i) {
    CAPTURE(i);
    CAPTURE(half.n[i] / full.n[i]);
    CAPTURE(half.tx[i] / full.tx[i]);
    const double en = std::hypot(half.n_err[i], full.n_err[i]), et = std::hypot(half.tx_err[i], full.tx_err[i]);
    CHECK(en < 0.02 * full.n[i]);
    CHECK(std::abs(half.n[i] - full.n[i]) < 4 * en);
    CHECK(std::abs(half.tx[i] - full.tx[i]) < 4 * et);
    chi2 += std::pow((half.n[i] - full.n[i]) / en, 2) + std::pow((half.tx[i] - full.tx[i]) / et, 2);
  }
  // The flow is not trivial: without collisions the two beams would fill the slab
  // uniformly; collisions pile the gas up towards the plane (measured +10 %, errors ~1.5 %),
  // and T_x there (counter-drift plus heating) is far from the beams' 300 K.
  CHECK(full.n[0] > 1.05 * full.n[9]);
  CHECK(full.tx[0] > 350.0);
  MESSAGE("symmetry plane: chi2 over 20 values = ", chi2, "; T_x at the plane ", full.tx[0], " K, n(plane)/n(end) ",
          full.n[0] / full.n[9]);
  CHECK(chi2 < 45.3);  // chi-square, 20 dof, p = 0.001
}
