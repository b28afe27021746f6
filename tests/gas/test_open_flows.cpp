// DSMC gas II wired into the engine: vacuum outflow, diffuse/CLL walls with surface
// sampling, disk inflow, the axisymmetric grid with radial weighting. Each test compares
// with a closed form that does not come from the code under test.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <regolith/gas.hpp>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::rel;
using regolith::test::relative_error;

namespace {
const double kb = constants::boltzmann;

// Two diffuse plates (x = 0 at t1, x = L at t2), periodic in y and z, collisionless.
struct PlatesResult {
  double heat_flux, heat_flux_error;  // from plate 1 to plate 2 [W/m^2]
  double n_from_1, n_from_2;          // [1/m^3]
  std::vector<double> x, v;
};
template <class W>
PlatesResult run_plates(W model, int threads = 1, int sample_steps = 400, int settle_steps = 150) {
  ScopedThreads guard(threads);
  const Mixture mix{{species("Ar"), 1.0}};
  const double n = 1e19, t1 = 300.0, t2 = 600.0;
  CartesianGrid3 grid(Vec3::Zero(), Vec3(1.0, 0.1, 0.1), {10, 1, 1});
  const double molecules = 50000;
  Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{2e-4, n * grid.bounds().volume() / molecules, 5},
           BoxWalls(grid, model).wall(0, Side::lower, t1).wall(0, Side::upper, t2),
           BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
  sim.load(GasState{.number_density = n, .temperature = std::sqrt(t1 * t2)});
  sim.run(settle_steps);  // 150: ~ 30 transit times L / c_mean
  sim.start_surface_sampling(20);
  double up = 0, down = 0;
  for (int s = 0; s < sample_steps; ++s) {
    sim.step();
    for (Index i = 0; i < sim.store().size(); ++i) (sim.store().velocity(i)[0] > 0 ? up : down) += 1;
  }
  const auto& ss = sim.surface_sampler();
  const SurfaceFields f1 = ss.fields(0), f2 = ss.fields(1);
  PlatesResult r;
  r.heat_flux = 0.5 * (f2.heat_flux - f1.heat_flux);  // into plate 2, out of plate 1
  r.heat_flux_error = 0.5 * std::hypot(f1.heat_flux_error, f2.heat_flux_error);
  const double scale = sim.settings().weight / (grid.bounds().volume() * sample_steps);
  r.n_from_1 = up * scale;
  r.n_from_2 = down * scale;
  const auto& st = sim.store();
  r.x.assign(st.positions().data(), st.positions().data() + 3 * st.size());
  r.v.assign(st.velocities().data(), st.velocities().data() + 3 * st.size());
  return r;
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Free jet from a disk (radius R at x = 0, exit state n0, T0, axial U0) into vacuum.
struct JetSetup {
  double n0 = 1e18, t0 = 300.0, radius = 0.1, s = 1.0;
  double u0(double m) const { return s * std::sqrt(2.0 * kb * t0 / m); }
};
auto make_jet(bool weighting, double weight_scale, std::uint64_t seed = 11) {
  const Mixture mix{{species("Ar"), 1.0}};
  const JetSetup j;
  const double m = mix[0].mass;
  AxisymmetricGrid grid(0.0, 1.0, 0.5, {20, 10}, weighting);
  DiskInflow disk(Vec3::Zero(), Vec3::UnitX(), j.radius, {InflowState{j.n0, j.t0, Vec3(j.u0(m), 0, 0)}}, m);
  return Dsmc(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{2.5e-5, j.n0 * weight_scale, seed}, disk,
              BoxWalls(grid, Specular{}).vacuum(0, Side::lower).vacuum(0, Side::upper).vacuum(1, Side::upper));
}
}  // namespace

TEST_CASE("Effusion: the number flux through a vacuum face is n c_mean / 4 and carries 2kT per molecule") {
  const Mixture mix{{species("Ar"), 1.0}};
  const double n = 1e19, t = 300.0, m = mix[0].mass, len = 1.0;
  CartesianGrid3 grid(Vec3::Zero(), Vec3(len, 0.2, 0.2), {1, 1, 1});
  const double molecules = 8e5;
  const double vmp = std::sqrt(2 * kb * t / m), dt = 0.05 * len / vmp;
  Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{dt, n * grid.bounds().volume() / molecules, 3},
           BoxWalls(grid, Specular{}).vacuum(0, Side::lower).vacuum(0, Side::upper),
           BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
  sim.load(GasState{.number_density = n, .temperature = t});
  const double n_loaded = static_cast<double>(sim.store().size()) * sim.settings().weight / grid.bounds().volume();
  // Ten steps: v_mp T = L/2, so (but for a 1e-7 tail beyond 4 v_mp) every exit comes
  // straight from the initial uniform Maxwellian: exits = 2 (n c_mean/4) A T exactly.
  sim.run(10);
  const BoundaryFlow out = sim.total_outflow();
  const double c_mean = std::sqrt(8 * kb * t / (std::numbers::pi * m));
  const double area = 0.2 * 0.2, time = 10 * dt;
  const double expected = 2 * n_loaded * c_mean / 4 * area * time / sim.settings().weight;
  // ~2.2e5 exits: sigma = 0.21 % (Poisson); 1 % is 4.7 sigma.
  CHECK(out.molecules > 200000);
  CHECK(relative_error(static_cast<double>(out.molecules), expected) < 0.01);
  // Energy per exit: Gamma(2, kT) -> sd sqrt(2) kT, sigma of the mean 0.15 %.
  CHECK(out.energy / out.molecules == rel(2 * kb * t, 0.01));
  CHECK(sim.outflow(face_id(0, Side::lower)).molecules + sim.outflow(face_id(0, Side::upper)).molecules ==
        out.molecules);
  // Content balance in counts.
  CHECK(static_cast<double>(sim.store().size()) + out.molecules ==
        n_loaded * grid.bounds().volume() / sim.settings().weight);
}

TEST_CASE("Free-molecular flow between diffuse plates at 300 K and 600 K: analytic heat flux and density split") {
  const auto r = run_plates(Diffuse{});
  const double m = species("Ar").mass;
  const double n = r.n_from_1 + r.n_from_2;
  const PlatesSolution exact = free_molecular_plates(n, 300.0, 600.0, m);
  // Heat flux: sigma ~ 0.3 % from batch means; 2 % tolerance.
  CHECK(r.heat_flux_error < 0.005 * std::abs(exact.heat_flux));
  CHECK(r.heat_flux == rel(exact.heat_flux, 0.02));
  // Split n_a sqrt(T1) = n_b sqrt(T2): sigma ~ 0.3 % (correlated samples of 50000 molecules).
  CHECK(r.n_from_1 == rel(exact.density_from_plate1, 0.02));
  CHECK(r.n_from_2 == rel(exact.density_from_plate2, 0.02));
}

TEST_CASE("CLL walls in the engine: full accommodation reproduces Diffuse, zero accommodation is Specular") {
  const auto cll = run_plates(Cll(1.0, 1.0));
  const auto diffuse = run_plates(Diffuse{});
  const double m = species("Ar").mass;
  const PlatesSolution exact = free_molecular_plates(cll.n_from_1 + cll.n_from_2, 300.0, 600.0, m);
  CHECK(cll.heat_flux == rel(exact.heat_flux, 0.02));
  // Independent streams: the difference is within 4 combined standard errors.
  CHECK(std::abs(cll.heat_flux - diffuse.heat_flux) < 4 * std::hypot(cll.heat_flux_error, diffuse.heat_flux_error));
  const auto c0 = run_plates(Cll(0.0, 0.0), 1, 50), sp = run_plates(Specular{}, 1, 50);
  REQUIRE(c0.v.size() == sp.v.size());
  double worst = 0;
  for (std::size_t i = 0; i < sp.v.size(); ++i)
    worst = std::max({worst, std::abs(c0.v[i] - sp.v[i]) / 500.0, std::abs(c0.x[i] - sp.x[i])});
  CHECK(worst < 1e-9);  // round-off of the CLL arithmetic only
}

TEST_CASE("Walls and surface sampling give bitwise identical results with 1 and 2 OpenMP threads") {
  const auto one = run_plates(Maxwell(0.7), 1, 20, 20), two = run_plates(Maxwell(0.7), 2, 20, 20);
  CHECK(same_bits(one.x, two.x));
  CHECK(same_bits(one.v, two.v));
  CHECK(std::memcmp(&one.heat_flux, &two.heat_flux, sizeof(double)) == 0);
}

TEST_CASE(
    "A uniform gas at rest in a closed axisymmetric cylinder stays uniform in radius, with and without radial "
    "weighting") {
  for (const bool weighting : {false, true}) {
    CAPTURE(weighting);
    const Mixture mix{{species("Ar"), 1.0}};
    const double n = 1e20, t = 300.0;
    AxisymmetricGrid grid(0.0, 1.0, 1.0, {4, 10}, weighting);
    double volume = 0;
    for (std::uint32_t c = 0; c < grid.cell_count(); ++c) volume += grid.cell_volume(c);
    CHECK(volume == rel(std::numbers::pi, 1e-12));
    Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{2e-4, n * volume / 8000.0, 21},
             BoxWalls(grid, Specular{}).specular(0, Side::lower).specular(0, Side::upper).specular(1, Side::upper));
    sim.load(GasState{.number_density = n, .temperature = t});
    const double loaded = static_cast<double>(sim.store().size());
    sim.run(20);
    sim.start_sampling(20);
    sim.run(400);
    // Ring averages over the 4 axial cells against the volume-weighted domain mean (radial
    // weighting conserves the content only in expectation, so the level random-walks; the
    // shape must stay flat). A collisionless gas keeps each molecule's |v_perp| and r v_theta,
    // so the Poisson noise of the load (n^2 / N_ring) never averages out: the ring variance is
    // that plus the batch-mean variance. Each ring within 4 sigma, and a chi-square.
    std::vector<double> ring(10), ring_var(10), ring_count(10);
    double total = 0;
    for (int j = 0; j < 10; ++j) {
      for (int i = 0; i < 4; ++i) {
        const auto c = static_cast<std::uint32_t>(i + 4 * j);
        ring[j] += sim.sampler().mean(c).number_density / 4;
        ring_var[j] += std::pow(sim.sampler().standard_error(c).number_density / 4, 2);
        ring_count[j] += n * grid.cell_volume(c) / (sim.settings().weight * grid.weight_factor(c));
        total += sim.sampler().mean(c).number_density * grid.cell_volume(c);
      }
    }
    const double level = total / volume;
    for (int j = 0; j < 10; ++j) ring_var[j] += level * level / ring_count[j];
    double chi2 = 0;
    for (int j = 0; j < 10; ++j) {
      CAPTURE(j);
      CHECK(std::abs(ring[j] - level) < 4 * std::sqrt(ring_var[j]));
      chi2 += (ring[j] - level) * (ring[j] - level) / ring_var[j];
    }
    CHECK(chi2 < 27.9);  // chi-square, 9 dof, p = 0.001
    if (!weighting) CHECK(level == rel(loaded * sim.settings().weight / volume, 1e-12));  // closed: exact
    MESSAGE("radial weighting ", weighting, ": domain level / loaded n = ", level / n, ", chi2 = ", chi2);
  }
}

TEST_CASE(
    "A free jet from a disk into vacuum: centreline density matches the free-molecular solution and falls as 1/z^2") {
  // Statistics sized so that the batch standard error at z = 9R is ~1.3 % (the estimate of
  // it from 18 batches scatters by ~17 %, so the 1.7 % bound below holds with margin).
  auto sim = make_jet(true, 2e-6);
  const JetSetup j;
  const double m = sim.mixture()[0].mass;
  sim.run(300);  // 3 transit times of the domain at U0
  sim.start_sampling(50);
  // Molecules born at a disk ring's own weight are cloned as they fly onto the axis, and
  // correlated clones need more steps than thinned independent ones.
  sim.run(900);
  const auto& grid = sim.grid();
  std::vector<double> ratio, exact_ratio;
  for (const double z : {0.5, 0.7, 0.9}) {
    const std::uint32_t c = grid.cell_of(z, 0.0, 0.0);
    const double exact = free_jet_centreline_density(j.n0, j.t0, j.u0(m), j.radius, grid.cell_axial(c), m);
    const double measured = sim.sampler().mean(c).number_density;
    const double error = sim.sampler().standard_error(c).number_density;
    CAPTURE(z);
    CAPTURE(measured / exact);
    CAPTURE(error / exact);
    CHECK(error < 0.017 * exact);  // so 5 % is at least 3 sigma (cells r < 0.05 m: off-axis bias < 1 %)
    CHECK(measured == rel(exact, 0.05));
    ratio.push_back(measured * grid.cell_axial(c) * grid.cell_axial(c));
    exact_ratio.push_back(exact * grid.cell_axial(c) * grid.cell_axial(c));
  }
  // n z^2 approaches its far-field constant: the measured change from z = 5R to 9R follows
  // the exact solution within 5 % (sigma ~ 2 %), and the exact one is within 8 % of 1/z^2 there.
  CHECK(ratio[2] / ratio[0] == rel(exact_ratio[2] / exact_ratio[0], 0.05));
  CHECK(exact_ratio[2] / exact_ratio[0] == rel(1.0, 0.08));
}

TEST_CASE("Flux balance: emitted = left + content change, exactly in counts (with and without radial weighting)") {
  for (const bool weighting : {false, true}) {
    CAPTURE(weighting);
    auto sim = make_jet(weighting, weighting ? 2e-5 : 2e-6);
    sim.run(150);
    const auto in = sim.inflow();
    const auto out = sim.total_outflow();
    CHECK(in.molecules > 10000);
    CHECK(out.molecules > 1000);
    const auto content = static_cast<long long>(sim.store().size());
    CHECK(static_cast<long long>(in.molecules + sim.weighting_clones()) -
              static_cast<long long>(out.molecules + sim.weighting_removals()) ==
          content);
    if (!weighting) {
      // Collisionless flight conserves each molecule's energy: energy balance to round-off.
      const GasTotals tot = sim.totals();
      CHECK(relative_error(in.energy - out.energy, tot.kinetic_energy) < 1e-11);
      CHECK(relative_error(in.mass - out.mass, tot.mass) < 1e-11);
      CHECK(sim.weighting_clones() == 0);
    }
  }
}

TEST_CASE(
    "Diffuse walls at the gas temperature feel the pressure nkT and no shear or net heat flux (Cartesian and "
    "axisymmetric)") {
  const Mixture mix{{species("Ar"), 1.0}};
  const double n = 1e20, t = 300.0, p = n * kb * t;
  const auto check_elements = [&](const auto& sim, double n_true) {
    const auto& ss = sim.surface_sampler();
    const double p_true = n_true * kb * t;
    for (std::uint32_t k = 0; k < ss.size(); ++k) {
      const SurfaceFields f = ss.fields(k);
      CAPTURE(k);
      CAPTURE(f.pressure / p_true);
      // Batch-mean errors ~1 %; 4 sigma bands. Shear and heat flux scaled by p c_mean.
      CHECK(f.pressure_error < 0.02 * p_true);
      CHECK(std::abs(f.pressure - p_true) < 4 * f.pressure_error);
      CHECK(std::abs(f.shear_stress) < 4 * f.shear_stress_error + 1e-300);
      CHECK(std::abs(f.heat_flux) < 4 * f.heat_flux_error + 1e-300);
    }
  };
  SUBCASE("box: diffuse plates in x, periodic y and z") {
    CartesianGrid3 grid(Vec3::Zero(), Vec3(1.0, 0.5, 0.5), {10, 1, 1});
    Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{2e-4, n * grid.bounds().volume() / 8000.0, 4},
             BoxWalls(grid, Diffuse{}).wall(0, Side::lower, t, Vec3::Zero(), 3).wall(0, Side::upper, t),
             BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
    sim.load(GasState{.number_density = n, .temperature = t});
    const double n_true = static_cast<double>(sim.store().size()) * sim.settings().weight / grid.bounds().volume();
    CHECK(n_true == rel(n, 0.01));
    // Batches of 50 steps (4 wall-to-wall transits at c_mean) so that batch means are nearly
    // independent; shorter batches underestimate the error of this collisionless gas.
    sim.start_surface_sampling(50);
    sim.run(1500);
    CHECK(sim.surface_sampler().size() == 4);
    check_elements(sim, n_true);
  }
  SUBCASE("closed cylinder: diffuse end plates (4 rings each) and a diffuse mantle (4 bands)") {
    AxisymmetricGrid grid(0.0, 1.0, 1.0, {4, 8});
    Dsmc sim(grid, mix, NoCollisions(mix), NoInternal{}, DsmcSettings{2e-4, n * std::numbers::pi / 8000.0, 6},
             BoxWalls(grid, Diffuse{})
                 .wall(0, Side::lower, t, Vec3::Zero(), 4)
                 .wall(0, Side::upper, t, Vec3::Zero(), 4)
                 .wall(1, Side::upper, t, Vec3::Zero(), 4));
    sim.load(GasState{.number_density = n, .temperature = t});
    const double n_true = static_cast<double>(sim.store().size()) * sim.settings().weight / std::numbers::pi;
    sim.start_surface_sampling(50);
    sim.run(1500);
    CHECK(sim.surface_sampler().size() == 12);
    check_elements(sim, n_true);
    CHECK(sim.total_outflow().molecules == 0);
  }
  (void)p;
}
