// The stage-2 plume of examples/plume_impingement as a function, for the gas dials of
// examples/accuracy_cost: water vapour from the reference's mean exit state
// (Bajpai et al. 2024, section III A: 1.03e-3 kg/m^3, 553 K, 2779 m/s axial, exit
// radius 0.81 m) 4 m above a flat diffuse ground at 200 K, axisymmetric DSMC (Bird 1994,
// sections 12.2-12.3) with Larsen-Borgnakke internal energy, vacuum at the top and the outer
// cylinder. The set-up (the grid, the nozzle, the ground rings, F_N from the emission per step,
// the time step from two flights of the smallest cell, the radial-weight floor) is
// scene::PlumeCase's (include/regolith/scene/plume_case.hpp); the run (the steady-state watch
// of r < 10 m and of the surface cells at r = 2, 5 and 10 m, then time averaging) is GasStage,
// driven by regolith::run_stage, which plume_impingement runs too. What a Setting turns are
// the dials: cell size (uniform or graded_grid.hpp), molecules emitted per step (F_N), time
// step, equilibrium limit, radial weighting, VHS or VSS.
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
#include <functional>
#include <limits>
#include <regolith/core/stage.hpp>
#include <regolith/gas.hpp>
#include <regolith/scene/plume_case.hpp>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace plume_case {

using regolith::Index;
using regolith::Vec3;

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

/// The nozzle exit, the ground and the rules of scene::PlumeCase (the reference's).
inline const regolith::scene::PlumeCase reference_case{};

/// The automatic time step for a smallest cell [m] (scene::PlumeCase::gas_time_step): two
/// flights of a molecule at the exit speed plus three most probable thermal speeds, at most 2e-5 s.
inline double automatic_time_step(double smallest_cell) {
  return regolith::scene::PlumeCase{.uniform = {.size = smallest_cell}}.gas_time_step();
}

/// The case a setting declares: the reference's nozzle and ground, the setting's domain,
/// cells, emission, step, equilibrium limit, weighting and refinement; ground rings one
/// smallest cell wide.
inline regolith::scene::PlumeCase case_of(const Setting& s) {
  return {.domain = {.height = s.top, .radius = s.radius},
          .uniform = {.size = s.cell},
          .graded = {.fine = s.fine,
                     .axial = s.cell,
                     .radial = s.coarse,
                     .growth = s.growth,
                     .refine_ground = s.refine_ground,
                     .refine_jet = s.refine_jet},
          .ring_width = s.graded ? s.fine : s.cell,
          .radial_weighting = s.radial_weighting,
          .molecules_per_step = s.emitted,
          .time_step = s.time_step,
          .equilibrium_limit = s.limit,
          .seed = s.seed};
}

/// Steps per batch of the detector and of the sampler at a time step dt [s]: 20 and 50 steps
/// of 2e-5 s (0.4 ms and 1 ms of flow at any dt; shorter batches at a smaller dt would let the
/// detector pass on a 2 ms window).
struct Batches {
  int detector = 20, sampler = 50;
};
inline Batches batches_at(double dt) {
  const double per_2e5 = 2e-5 / dt;
  return {std::max(1, static_cast<int>(std::lround(20 * per_2e5))),
          std::max(1, static_cast<int>(std::lround(50 * per_2e5)))};
}

/// The ground cells the detector watches: those at r = 2, 5 and 10 m inside the domain.
template <class Grid>
std::vector<std::uint32_t> ground_probes(const Grid& grid, double radius) {
  std::vector<std::uint32_t> probes;
  for (double r : {2.0, 5.0, 10.0})
    if (r < radius) probes.push_back(grid.cell_of(1e-6, r, 0.0));
  return probes;
}

/// The plume's gas run as a regolith::Stage (core/stage.hpp): a unit is one DSMC step; the
/// transient lasts until the SteadyStateDetector passes on the molecules within r < 10 m (the
/// erosion zone, Table II) and the populations of the probe cells, or max_steps; then the
/// cells and the ground rings are sampled for sample_steps steps. The far field keeps filling
/// for ~100 ms with slow molecules re-emitted by the 200 K ground, long after the loads inside
/// 10 m have settled, so the near field is what is watched. after_step(s), if given, follows
/// step s (0-based over the whole run).
template <class Sim>
class GasStage {
 public:
  GasStage(Sim& sim, std::vector<std::uint32_t> probes, long long max_steps, long long sample_steps,
           std::function<void(long long)> after_step = {})
      : sim_(sim),
        probes_(std::move(probes)),
        watched_(1 + probes_.size()),
        batches_(batches_at(sim.settings().time_step)),
        detector_(1 + probes_.size(),
                  regolith::gas::SteadyStateSettings{.batch_steps = batches_.detector, .window_batches = 10}),
        max_steps_(max_steps),
        sample_steps_(sample_steps),
        after_step_(std::move(after_step)) {}

  [[nodiscard]] long long max_transient_units() const { return max_steps_; }
  [[nodiscard]] long long sample_units() const { return sample_steps_; }
  void advance() {
    particle_steps_ += static_cast<double>(sim_.store().size());
    sim_.step();
  }
  void watch(long long k) {
    detector_.add(near_field());
    if (after_step_) after_step_(k);
  }
  [[nodiscard]] bool steady() const { return detector_.steady(); }
  void start_sampling() {
    sim_.start_sampling(batches_.sampler);
    sim_.start_surface_sampling(batches_.sampler);
  }
  void sample(long long k, long long j) {
    if (after_step_) after_step_(k + j);
  }

  /// The watched quantities now (gas/steady_state.hpp's near_field_quantities).
  std::span<const double> near_field() {
    regolith::gas::near_field_quantities(sim_, 10.0, probes_, watched_);
    return watched_;
  }
  [[nodiscard]] const regolith::gas::SteadyStateDetector& detector() const noexcept { return detector_; }
  [[nodiscard]] std::size_t watched_count() const noexcept { return watched_.size(); }
  /// Sum over the steps run of the molecules stepped.
  [[nodiscard]] double particle_steps() const noexcept { return particle_steps_; }

 private:
  Sim& sim_;
  std::vector<std::uint32_t> probes_;
  std::vector<double> watched_;
  Batches batches_;
  regolith::gas::SteadyStateDetector detector_;
  long long max_steps_, sample_steps_;
  std::function<void(long long)> after_step_;
  double particle_steps_ = 0;
};

namespace detail {

template <class Grid, class Collisions>
PlumeResult run(const Setting& s) {
  using namespace regolith;
  using namespace regolith::gas;
  const scene::PlumeCase plume = case_of(s);
  auto sim = plume.gas<Grid, Collisions>();
  const Grid& grid = sim.grid();
  const double dt = sim.settings().time_step, weight = sim.settings().weight;
  const double exit_height = plume.hover;
  const int nx = grid.cells()[0];

  // The transient and the sampling span flow times (transient_time, sample_time): whole
  // sampler batches, at least two.
  const int sample_batch = batches_at(dt).sampler;
  const auto max_transient = static_cast<long long>(std::lround(s.transient_time / dt));
  const auto sample_steps =
      std::max<long long>(2 * sample_batch, sample_batch * std::lround(s.sample_time / dt / sample_batch));
  GasStage stage(sim, ground_probes(grid, s.radius), max_transient, sample_steps);
  PlumeResult out;
  const auto t0 = std::chrono::steady_clock::now();
  run_stage(stage);
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.particle_steps = stage.particle_steps();
  const SteadyStateDetector& detector = stage.detector();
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
/// weighting, or a GradedAxisymmetricGrid with or without volume weighting), VHS or VSS.
inline PlumeResult run(const Setting& s) {
  using namespace regolith::gas;
  if (s.graded)
    return s.vss ? detail::run<GradedAxisymmetricGrid, Vss>(s) : detail::run<GradedAxisymmetricGrid, Vhs>(s);
  return s.vss ? detail::run<AxisymmetricGrid, Vss>(s) : detail::run<AxisymmetricGrid, Vhs>(s);
}

}  // namespace plume_case
