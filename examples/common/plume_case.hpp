// The stage-2 plume of examples/plume_impingement as a function, for the gas dials of
// examples/accuracy_cost: water vapour from the reference's mean exit state
// (Bajpai et al. 2024, section III A: 1.03e-3 kg/m^3, 553 K, 2779 m/s axial, exit
// radius 0.81 m) 4 m above a flat diffuse ground at 200 K, axisymmetric DSMC (Bird 1994,
// sections 12.2-12.3) with Larsen-Borgnakke internal energy, vacuum at the top and the outer
// cylinder. The set-up (F_N from the emission per step, the time step from two flights of the
// smallest cell, the radial-weight floor, the steady-state watch of r < 10 m and of the
// surface cells at r = 2, 5 and 10 m) is plume_impingement's; what a Setting turns are the
// dials: cell size (uniform or graded_grid.hpp), molecules emitted per step (F_N), time step,
// equilibrium limit, radial weighting, VHS or VSS.
//
// Quantities (PlumeResult): the shock on the axis (the steepest drop of the axial velocity
// between cell centres, as plume_impingement prints it, and two sub-cell measures: the
// heights where |u_x| has fallen to 95 % and to 50 % of its largest value below the exit,
// interpolated linearly, with the error sigma_u / |du/dx| from the batch-means errors of
// u_x); the peak surface pressure and shear stress on ground rings one smallest cell wide,
// with their radii; the dynamic pressure 10 cm above the ground at r = 1, 5 and 10 m
// (probe.hpp's bilinear interpolation of the time averages; its error the same interpolation
// of the cells' batch-means errors, an upper bound for correlated cells); the step at which
// the SteadyStateDetector declared the near field steady; the wall time. And the profile of the
// dynamic pressure above the ground at r = 1 m (q_profile at profile_heights, the same
// interpolation): the wall jet's thickness, which the ground cells set (docs/accuracy-cost.md).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <regolith/gas.hpp>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace plume_case {

using regolith::Index;
using regolith::Vec3;

inline constexpr double exit_radius = 0.81, exit_height = 4.0;  // reference III A [m]
inline constexpr double exit_density = 1.03e-3, exit_temperature = 553.0, exit_speed = 2779.0;
inline constexpr double surface_temperature = 200.0;

/// One run of the plume. Defaults: plume_impingement's case on a domain of radius 12 m (the
/// erosion zone r <= 10 m and a margin; the wall jet leaves it supersonically).
struct Setting {
  double cell = 0.1;  ///< uniform: the square cell's side; graded: the largest axial cell [m]
  bool graded = false;
  double fine = 0.05, coarse = 0.1, growth = 1.1;  ///< graded grid (plume_impingement's --fine etc.)
  double radius = 12.0, top = 5.0;                 ///< domain [m]
  double emitted = 2500;                           ///< simulated molecules emitted per step (sets F_N)
  double time_step = 0.0;                          ///< [s]; 0: min(2e-5, two flights of the smallest cell)
  double limit = 10.0;                             ///< equilibrium limit (0: pure NTC)
  bool radial_weighting = true;                    ///< uniform grid: w = max(r / R, w_min); graded: volume
  bool vss = false;                                ///< VSS instead of VHS collisions
  bool refine_ground = true;                       ///< graded: fine cells at the ground (x = 0)
  bool refine_jet = true;                          ///< graded: fine cells at the exit plane, the axis and the lip
  double transient_time = 0.03;                    ///< the most the transient may take [s] (1500 steps of 2e-5 s)
  double sample_time = 0.006;                      ///< time averaged once steady [s] (300 steps of 2e-5 s)
  std::uint64_t seed = 2026;
};

/// A value and its 1-sigma statistical error.
struct Estimate {
  double value = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();
};

inline constexpr std::array<double, 3> q10_radii{1.0, 5.0, 10.0};
/// Heights of the wall-jet profile at r = 1 m [m].
inline constexpr std::array<double, 14> profile_heights{0.005, 0.01, 0.02, 0.03, 0.05, 0.075, 0.1,
                                                        0.15,  0.2,  0.25, 0.3,  0.4,  0.5,   0.6};

struct PlumeResult {
  Estimate standoff_steepest, standoff_95, standoff_50;    ///< shock height above the ground [m]
  Estimate peak_pressure, peak_shear;                      ///< [Pa]
  double peak_pressure_r = 0, peak_shear_r = 0;            ///< ring centres [m]
  std::array<Estimate, 3> q10;                             ///< dynamic pressure 10 cm up at r = 1, 5, 10 m [Pa]
  std::array<Estimate, profile_heights.size()> q_profile;  ///< dynamic pressure at r = 1 m, profile_heights [Pa]
  bool steady = false;
  long long steady_step = -1;  ///< steps until the detector passed (-1: the transient ran out)
  long long steps = 0;         ///< all steps run
  double dt = 0, weight = 0, molecules = 0, particle_steps = 0, wall = 0;
  int cells = 0;
  long long equilibrium_cells = 0;  ///< in the last step
};

/// plume_impingement's automatic time step for a smallest cell [m]: two flights of a molecule
/// at the exit speed plus three most probable thermal speeds, at most 2e-5 s.
inline double automatic_time_step(double smallest_cell) {
  const double m = regolith::gas::species("H2O").mass, kb = regolith::constants::boltzmann;
  return std::min(2e-5, 2.0 * smallest_cell / (exit_speed + 3 * std::sqrt(2 * kb * exit_temperature / m)));
}

namespace detail {

template <class Grid, class Collisions>
PlumeResult run(const Setting& s, const Grid& grid) {
  using namespace regolith;
  using namespace regolith::gas;
  constexpr bool graded = std::is_same_v<Grid, GradedAxisymmetricGrid>;
  const Mixture gas(species("H2O"));
  const double m = gas[0].mass;
  const double n_exit = exit_density / m;
  const int nx = grid.cells()[0];
  const double smallest = s.graded ? s.fine : s.cell;
  const int rings = static_cast<int>(std::lround(s.radius / smallest));

  const DiskInflow nozzle(Vec3(exit_height, 0, 0), -Vec3::UnitX(), exit_radius,
                          {InflowState{n_exit, exit_temperature, Vec3(-exit_speed, 0, 0)}}, m);
  const double dt = s.time_step > 0 ? s.time_step : automatic_time_step(smallest);
  double weight;
  if constexpr (graded)
    weight = nozzle.number_rate() * dt * grid.mean_inverse_weight(exit_height - 1e-9, exit_radius) / s.emitted;
  else if (s.radial_weighting)
    weight = nozzle.number_rate() * dt /
             (s.emitted * std::max(2.0 / 3.0 * exit_radius / s.radius, 0.5 * exit_radius / s.radius));
  else
    weight = nozzle.number_rate() * dt / s.emitted;

  Dsmc sim(grid, gas, Collisions(gas), LarsenBorgnakke(gas), DsmcSettings{dt, weight, s.seed, s.limit}, nozzle,
           BoxWalls(grid, Diffuse{})
               .wall(0, Side::lower, surface_temperature, Vec3::Zero(), rings)
               .vacuum(0, Side::upper)
               .vacuum(1, Side::upper));
  sim.reset_sigma_g_max(exit_temperature);

  // Steps per batch scale with 2e-5 s / dt so that the detector and the sampler average over
  // the same flow time at every time step (20 and 50 steps at 2e-5 s, as plume_impingement).
  const double per_2e5 = 2e-5 / dt;
  const int detector_batch = std::max(1, static_cast<int>(std::lround(20 * per_2e5)));
  const int sample_batch = std::max(1, static_cast<int>(std::lround(50 * per_2e5)));
  const auto max_transient = static_cast<long long>(std::lround(s.transient_time / dt));
  const auto sample_steps =
      std::max<long long>(2 * sample_batch, sample_batch * std::lround(s.sample_time / dt / sample_batch));

  std::vector<std::uint32_t> probes;
  for (double r : {2.0, 5.0, 10.0})
    if (r < s.radius) probes.push_back(grid.cell_of(1e-6, r, 0.0));
  std::vector<double> watched(1 + probes.size());
  auto near_field = [&] {
    near_field_quantities(sim, 10.0, probes, watched);
    return std::span<const double>(watched);
  };
  SteadyStateDetector detector(1 + probes.size(),
                               SteadyStateSettings{.batch_steps = detector_batch, .window_batches = 10});
  PlumeResult out;
  const auto t0 = std::chrono::steady_clock::now();
  long long sampling_from = -1;
  for (long long k = 0; sampling_from < 0 || k < sampling_from + sample_steps; ++k) {
    if (sampling_from < 0 && (detector.steady() || k == max_transient)) {
      sampling_from = k;
      sim.start_sampling(sample_batch);
      sim.start_surface_sampling(sample_batch);
    }
    out.particle_steps += static_cast<double>(sim.store().size());
    sim.step();
    if (sampling_from < 0) detector.add(near_field());
  }
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.steady = detector.steady();
  out.steady_step = detector.steady() ? detector.steady_at_step() : -1;
  out.steps = sim.step_count();
  out.dt = dt;
  out.weight = weight;
  out.molecules = static_cast<double>(sim.store().size());
  out.cells = static_cast<int>(sim.cell_count());
  out.equilibrium_cells = static_cast<long long>(sim.last_equilibrium_cells());

  // Surface loads: the largest ring value, its batch-means error and the ring's centre.
  const SurfaceSampler& surface = sim.surface_sampler();
  for (std::uint32_t e = 0; e < surface.size(); ++e) {
    const SurfaceFields f = surface.fields(e);
    const double r = surface.element(e).centre[1];
    if (!(f.pressure <= out.peak_pressure.value))
      out.peak_pressure = {f.pressure, f.pressure_error}, out.peak_pressure_r = r;
    if (!(std::abs(f.shear_stress) <= out.peak_shear.value))
      out.peak_shear = {std::abs(f.shear_stress), f.shear_stress_error}, out.peak_shear_r = r;
  }

  // Dynamic pressure 10 cm above the ground, and its error by the same interpolation.
  const Sampler& sampler = sim.sampler();
  std::vector<double> q(sim.cell_count()), q_err(sim.cell_count()), u(nx), u_err(nx), x(nx);
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) {
    const CellFields mean = sampler.mean(c), err = sampler.standard_error(c);
    q[c] = std::isfinite(mean.dynamic_pressure) ? mean.dynamic_pressure : 0.0;
    q_err[c] = std::isfinite(err.dynamic_pressure) ? err.dynamic_pressure : 0.0;
  }
  for (std::size_t k = 0; k < q10_radii.size(); ++k)
    if (q10_radii[k] < s.radius) {
      const Vec3 p(0.1, q10_radii[k], 0.0);
      out.q10[k] = {probe(sim.grid(), q, p).value(), probe(sim.grid(), q_err, p).value()};
    }
  for (std::size_t k = 0; k < profile_heights.size(); ++k) {
    const Vec3 p(profile_heights[k], 1.0, 0.0);
    out.q_profile[k] = {probe(sim.grid(), q, p).value(), probe(sim.grid(), q_err, p).value()};
  }

  // The shock on the axis (the first ring of cells).
  for (int i = 0; i < nx; ++i) {
    const auto c = static_cast<std::uint32_t>(i);  // j = 0
    const CellFields mean = sampler.mean(c), err = sampler.standard_error(c);
    u[i] = std::isfinite(mean.velocity[0]) ? std::abs(mean.velocity[0]) : 0.0;
    u_err[i] = std::isfinite(err.velocity[0]) ? err.velocity[0] : 0.0;
    x[i] = grid.cell_axial(c);
  }
  double steepest = 0;
  int top = 0;  // the fastest axis cell below the exit
  for (int i = 1; i < nx && x[i] < exit_height; ++i) {
    const double du = (u[i] - u[i - 1]) / (x[i] - x[i - 1]);
    if (du > steepest) steepest = du, out.standoff_steepest = {0.5 * (x[i] + x[i - 1]), 0.5 * (x[i] - x[i - 1])};
    if (u[i] > u[top]) top = i;
  }
  // Downward from the fastest cell, the first crossing of a fraction of its speed.
  auto crossing = [&](double fraction) {
    const double level = fraction * u[top];
    for (int i = top; i > 0; --i)
      if (u[i - 1] < level) {
        const double t = (level - u[i]) / (u[i - 1] - u[i]);
        const double slope = (u[i] - u[i - 1]) / (x[i] - x[i - 1]);
        const double sigma_u = std::hypot((1 - t) * u_err[i], t * u_err[i - 1]);
        return Estimate{x[i] + t * (x[i - 1] - x[i]), sigma_u / slope};
      }
    return Estimate{};
  };
  out.standoff_95 = crossing(0.95);
  out.standoff_50 = crossing(0.5);
  return out;
}
}  // namespace detail

/// Runs one setting on the grid it names (uniform AxisymmetricGrid with or without radial
/// weighting, or a GradedAxisymmetricGrid with volume weighting).
inline PlumeResult run(const Setting& s) {
  using namespace regolith;
  using namespace regolith::gas;
  regolith::require(exit_height < s.top, "plume_case: the top must be above the 4 m exit plane");
  auto with = [&](const auto& grid) {
    return s.vss ? detail::run<std::decay_t<decltype(grid)>, Vss>(s, grid)
                 : detail::run<std::decay_t<decltype(grid)>, Vhs>(s, grid);
  };
  if (!s.graded) {
    const int nx = static_cast<int>(std::lround(s.top / s.cell)), nr = static_cast<int>(std::lround(s.radius / s.cell));
    return with(AxisymmetricGrid(0.0, s.top, s.radius, {nx, nr}, s.radial_weighting, 0.5 * exit_radius / s.radius));
  }
  std::vector<double> axial_at, radial_at;
  if (s.refine_ground) axial_at.push_back(0.0);
  if (s.refine_jet) axial_at.push_back(exit_height), radial_at = {0.0, exit_radius};
  auto axial =
      graded_edges(0.0, s.top, {.fine_size = s.fine, .coarse_size = s.cell, .refine_at = axial_at, .growth = s.growth});
  auto radial = graded_edges(
      0.0, s.radius, {.fine_size = s.fine, .coarse_size = s.coarse, .refine_at = radial_at, .growth = s.growth});
  return with(GradedAxisymmetricGrid(
      std::move(axial), std::move(radial),
      s.radial_weighting ? GradedAxisymmetricGrid::Weighting::volume : GradedAxisymmetricGrid::Weighting::none));
}

}  // namespace plume_case
