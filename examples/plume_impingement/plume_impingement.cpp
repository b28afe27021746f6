// Stage 2 of the plume-surface model (Bajpai et al. 2024, sections II H and III B,
// Figs. 6 and 9-12): water vapour leaves a nozzle exit of 1.62 m diameter at the reference's
// mean exit state (1.03e-3 kg/m^3, 553 K, 2779 m/s, axial), 4 m above a flat diffuse surface
// at 200 K, and expands into vacuum; axisymmetric DSMC with radial weighting.
//
// Coordinates: x is the height above the surface (the axis of the grid), r the distance from
// the nozzle centreline. The default grid is a GradedAxisymmetricGrid (graded_grid.hpp) with
// volume weighting: --fine cells (1.25 cm) at the ground (x = 0), the exit plane and lip
// (x = 4 m), the axis and the lip radius (0.81 m), growing by --growth per cell up to --cell
// axially and --coarse radially. docs/accuracy-cost.md ("Gas dials") measured it against
// uniform cells: 4x cheaper than the 10 cm uniform grid and every surface load closer to the
// finest run; cells still far above the mean free path of the dense core are set to
// equilibrium instead of collided (DsmcSettings::equilibrium_limit). --grid uniform is the
// square-cell grid with radial weighting (10 cm: the earlier default).
//
// Usage: plume_impingement [--grid graded|uniform] [--fine 0.0125] [--coarse 0.1] [--growth 1.1]
//                          [--cell 0.1] [--radius 36] [--top 5] [--steps S] [--sample N]
//                          [--emitted E] [--limit 10] [--seed 2026] [--out plume]
// S, N and E default to 6000, 1200 and 625 on the graded grid (30 ms and 6 ms of flow at its
// 5.1e-6 s step) and to 1500, 300 and 2500 on the uniform one (the same flow times at 2e-5 s).
// --help lists every option with its unit, default and range; a bad one exits 2, a failed run 3.
// Writes <out>_fields.vtk, <out>_fields.csv, <out>_surface.csv, <out>_line_r15.csv,
// <out>_line_r35.csv, <out>_line_depth1.5.csv, <out>_line_depth3.5.csv and PNG plots.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <regolith/core/stage.hpp>
#include <regolith/gas.hpp>
#include <regolith/io.hpp>
#include <regolith/scene/plume_case.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "../common/cli.hpp"
#include "../common/plume_case.hpp"

using namespace regolith;
using namespace regolith::gas;

namespace {
struct Options {
  double cell = 0.1, radius = 36.0, top = 5.0, limit = 10.0;
  int steps = -1, sample = -1;  // -1: the grid's default (below)
  double emitted = -1;          // simulated molecules emitted per step (sets F_N); -1: the grid's default
  std::uint64_t seed = 2026;
  std::string out = "plume";
  bool graded = true;                                // --grid graded (default) or uniform
  double fine = 0.0125, coarse = 0.1, growth = 1.1;  // the graded grid's sizes [m] and growth ratio
};

Options parse(int argc, char** argv) {
  const double exit_height = scene::PlumeCase{}.hover;  // the reference's exit plane [m]
  Options o;
  example::Cli cli("plume_impingement",
                   "Stage 2 of the plume-surface model: the H2O plume from the reference's nozzle exit state 4 m "
                   "above a diffuse 200 K surface, axisymmetric DSMC, steady-state detection then time averaging.");
  cli.choice("--grid", o.graded, {{"graded", true}, {"uniform", false}},
             "graded cells (fine at the ground, the exit, the axis and the lip) or uniform square cells with radial "
             "weighting");
  cli.option("--fine", o.fine, "graded: the finest cell", "m").positive();
  cli.option("--coarse", o.coarse, "graded: the largest radial cell", "m").positive();
  cli.option("--growth", o.growth, "graded: size ratio of neighbouring cells").range(1.0, 2.0);
  cli.option("--cell", o.cell, "uniform: the cell's side; graded: the largest axial cell", "m").positive();
  cli.option("--radius", o.radius, "domain radius", "m").positive();
  cli.option("--top", o.top, "domain top above the ground", "m").above(exit_height);
  cli.option("--steps", o.steps, "most steps of the transient (sampling starts once the near field is steady)")
      .range(1, 1 << 30)
      .default_text("6000 graded, 1500 uniform");
  cli.option("--sample", o.sample, "steps time-averaged once steady")
      .range(1, 1 << 30)
      .default_text("1200 graded, 300 uniform");
  cli.option("--emitted", o.emitted, "simulated molecules emitted per step (sets F_N)")
      .positive()
      .default_text("625 graded, 2500 uniform");
  cli.option("--limit", o.limit,
             "equilibrium limit: candidate pairs per molecule per step above which a cell is set "
             "to equilibrium (0: pure NTC)")
      .non_negative();
  cli.option("--seed", o.seed, "random seed");
  cli.path("--out", o.out, "prefix of the output files");
  cli.footer(
      "Writes <out>_fields.vtk, <out>_fields.csv, <out>_surface.csv, <out>_history.csv, <out>_line_*.csv and PNG "
      "plots.");
  cli.parse(argc, argv);
  // The same 30 ms of transient and 6 ms of sampling on either grid; 625 molecules per step is
  // the graded grid's knee (docs/accuracy-cost.md), 2500 the uniform 10 cm grid's.
  if (o.steps < 0) o.steps = o.graded ? 6000 : 1500;
  if (o.sample < 0) o.sample = o.graded ? 1200 : 300;
  if (o.emitted < 0) o.emitted = o.graded ? 625 : 2500;
  return o;
}

template <class Grid>
int run(const Options& opt, const scene::PlumeCase& plume);

}  // namespace

int main(int argc, char** argv) try {
  const Options opt = parse(argc, argv);  // exits 2 on a bad argument
  // The reference's nozzle exit and 200 K ground, dt and F_N by scene::PlumeCase's rules, on
  // the options' domain and cells, with ground rings of --cell width on either grid (the
  // surface loads are compared ring by ring).
  //  - uniform: radial weighting w = max(r / R, w_min); the floor at half the nozzle radius
  //    keeps the molecules emitted near the axis from being removed at once on entering outer
  //    rings.
  //  - graded: fine at the ground, the exit plane (the lip), the axis and the lip radius; the
  //    axial cells grow to --cell (the core between exit and ground keeps the uniform run's
  //    axial resolution), the radial ones to --coarse in the rarefied far field. Volume
  //    weighting: a uniform gas would put the same number of molecules in every cell.
  const scene::PlumeCase plume{
      .domain = {.height = opt.top, .radius = opt.radius},
      .uniform = {.size = opt.cell},
      .graded = {.fine = opt.fine, .axial = opt.cell, .radial = opt.coarse, .growth = opt.growth},
      .ring_width = opt.cell,
      .molecules_per_step = opt.emitted,
      .equilibrium_limit = opt.limit,
      .seed = opt.seed};
  return opt.graded ? run<GradedAxisymmetricGrid>(opt, plume) : run<AxisymmetricGrid>(opt, plume);
} catch (const std::exception& e) {
  std::fprintf(stderr, "plume_impingement failed: %s\n", e.what());
  return 3;
}

namespace {
template <class Grid>
int run(const Options& opt, const scene::PlumeCase& plume) {
  constexpr bool graded = std::is_same_v<Grid, GradedAxisymmetricGrid>;
  // VHS collisions, Larsen-Borgnakke internal energy, the diffuse ground, vacuum top and side;
  // dt = min(2e-5 s, two flights of the smallest cell), F_N for --emitted molecules per step
  // at the nozzle's mean weight (scene/plume_case.hpp).
  auto sim = plume.gas<Grid>();
  const Grid& grid = sim.grid();
  const Mixture& gas = sim.mixture();  // derived VHS set (docs/physics-notes.md C)
  const double m = gas[0].mass, kb = constants::boltzmann;
  const double exit_density = plume.exit.density, exit_temperature = plume.exit.temperature,
               exit_speed = plume.exit.speed, exit_height = plume.hover;
  const double n_exit = exit_density / m;
  const double dt = sim.settings().time_step, weight = sim.settings().weight;
  const int nx = grid.cells()[0], nr = grid.cells()[1];

  std::printf("H2O plume: exit n = %.3e m^-3 (%.2e kg/m^3), %.0f K, %.0f m/s, Mach %.2f; exit mean free path %.2e m\n",
              n_exit, exit_density, exit_temperature, exit_speed,
              exit_speed / std::sqrt(4.0 / 3.0 * kb * exit_temperature / m),
              vhs_mean_free_path(gas[0], n_exit, exit_temperature));
  if constexpr (graded)
    std::printf(
        "graded grid %d x %d cells of %.3f to %.3f m axially, %.3f to %.3f m radially (growth %.2f; height %.1f m,"
        " radius %.1f m), volume weighting, dt = %.2e s, F_N = %.3e\n",
        nx, nr, opt.fine, opt.cell, opt.fine, opt.coarse, opt.growth, opt.top, opt.radius, dt, weight);
  else
    std::printf("grid %d x %d cells of %.3f m (height %.1f m, radius %.1f m), dt = %.2e s, F_N = %.3e\n", nx, nr,
                opt.cell, opt.top, opt.radius, dt, weight);

  // Transient until the near field is steady, then --sample steps of time averaging
  // (--steps is the most the transient may take): plume_case::GasStage (the molecules within
  // the erosion zone r < 10 m and the surface cells at r = 2, 5 and 10 m, batches of 0.4 ms
  // and 1 ms of flow), driven by run_stage. The history gets a row every 10 steps.
  const auto t0 = std::chrono::steady_clock::now();
  Progress progress(opt.steps + opt.sample, "plume", "steps");
  io::CsvWriter history(opt.out + "_history.csv", {"time_s", "molecules", "equilibrium_cells", "collisions"});
  plume_case::GasStage stage(sim, plume_case::ground_probes(grid, opt.radius), opt.steps, opt.sample, [&](long long s) {
    if (s % 10 == 0)
      history.row({sim.time(), static_cast<double>(sim.store().size()),
                   static_cast<double>(sim.last_equilibrium_cells()), static_cast<double>(sim.last_collisions())});
    progress.update(std::min<long long>(s + 1, opt.steps + opt.sample));
  });
  const StageRun stage_run = run_stage(stage);
  progress.finish();
  const SteadyStateDetector& detector = stage.detector();
  const long long sampling_from = stage_run.transient_units;
  const double particle_steps = stage.particle_steps();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // ---- cell fields (time averages) ----
  const Sampler& sampler = sim.sampler();
  std::vector<CellFields> f(sim.cell_count());
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) f[c] = sampler.mean(c);
  auto at = [&](int i, int j) -> const CellFields& { return f[static_cast<std::size_t>(i + nx * j)]; };
  std::vector<double> xs(nx), rs(nr), x_edges(nx + 1), r_edges(nr + 1);
  if constexpr (graded) {
    xs = grid.axial_centres(), rs = grid.radial_centres();
    x_edges = grid.axial_edges(), r_edges = grid.radial_edges();
  } else {
    for (int i = 0; i < nx; ++i) xs[i] = (i + 0.5) * opt.cell;
    for (int j = 0; j < nr; ++j) rs[j] = (j + 0.5) * opt.cell;
    for (int j = 0; j <= nr; ++j) r_edges[j] = j * opt.cell;
    for (int i = 0; i <= nx; ++i) x_edges[i] = i * opt.cell;
  }
  // The larger side of a cell (the uniform grid's --cell).
  auto cell_size = [&](int i, int j) {
    return graded ? std::max(x_edges[i + 1] - x_edges[i], r_edges[j + 1] - r_edges[j]) : opt.cell;
  };

  // VTK with r along x and the height along y (ParaView shows the meridian plane upright).
  int gas_cells = 0, coarse_cells = 0;
  double worst_ratio = 0;
  {
    const std::vector<double>& vx = r_edges;
    const std::vector<double>& vy = x_edges;
    const std::vector<double> vz{0.0, opt.cell};
    // Cells no molecule visited have no velocity or temperature: VTK gets 0 there (its reader
    // stops at a NaN) and the molecule count (simulated molecules per step) marks them.
    std::vector<double> rho, nd, t_tr, t_all, q, knudsen, molecules;
    Array3X u(3, static_cast<Index>(nx) * nr);
    const auto defined = [](double v) { return std::isfinite(v) ? v : 0.0; };
    Index k = 0;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nr; ++j, ++k) {
        const CellFields& c = at(i, j);
        const auto cell = static_cast<std::uint32_t>(i + nx * j);
        molecules.push_back(c.number_density * sim.effective_volume(cell) / weight);
        nd.push_back(c.number_density);
        rho.push_back(c.mass_density);
        t_tr.push_back(defined(c.t_tr));
        t_all.push_back(defined(c.temperature));
        q.push_back(defined(c.dynamic_pressure));
        const double lambda = c.number_density > 0 && c.t_tr > 0 ? vhs_mean_free_path(gas[0], c.number_density, c.t_tr)
                                                                 : std::numeric_limits<double>::infinity();
        const double h = cell_size(i, j);
        knudsen.push_back(h / lambda);
        // A cell that held under one molecule per step on average has no temperature worth the
        // name (one molecule's spread is zero): it does not count toward the resolution figure.
        if (c.number_density > 0 && molecules.back() >= 1.0) {
          ++gas_cells;
          if (h > lambda) ++coarse_cells;
          worst_ratio = std::max(worst_ratio, h / lambda);
        }
        // (radial, vertical, azimuthal)
        u.col(k) = Vec3(defined(c.velocity[1]), defined(c.velocity[0]), defined(c.velocity[2]));
      }
    io::write_vtk_rectilinear_cells(opt.out + "_fields.vtk", vx, vy, vz,
                                    io::VtkFields{}
                                        .scalar("molecules", molecules)
                                        .scalar("number_density", nd)
                                        .scalar("mass_density", rho)
                                        .vector("velocity", u)
                                        .scalar("t_tr", t_tr)
                                        .scalar("t_overall", t_all)
                                        .scalar("dynamic_pressure", q)
                                        .scalar("cell_over_mean_free_path", knudsen),
                                    "regolith plume_impingement: r along x, height along y");
    io::CsvWriter csv(opt.out + "_fields.csv", {"r_m", "height_m", "number_density", "mass_density", "u_radial",
                                                "u_vertical", "t_tr", "t_overall", "dynamic_pressure"});
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nr; ++j) {
        const CellFields& c = at(i, j);
        csv.row({rs[j], xs[i], c.number_density, c.mass_density, c.velocity[1], c.velocity[0], c.t_tr, c.temperature,
                 c.dynamic_pressure});
      }
  }

  // ---- surface profiles: wall sampling, and the dynamic pressure 10 cm above the surface ----
  // Each ground ring (surface element) knows its centre; the probe interpolates the
  // time-averaged dynamic pressure between cell centres at 10 cm above it (probe.hpp).
  const SurfaceSampler& surface = sim.surface_sampler();
  double peak_q10 = 0, peak_q10_r = 0, peak_p = 0;
  SurfaceFields at_peak_p{}, at_peak_shear{};
  double peak_p_r = 0, peak_shear_r = 0;
  std::vector<double> dynamic_pressure(f.size()), dynamic_pressure_err(f.size());
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) {
    const double err = sampler.standard_error(c).dynamic_pressure;
    dynamic_pressure_err[c] = std::isfinite(err) ? err : 0.0;
  }
  {
    for (std::size_t c = 0; c < f.size(); ++c) dynamic_pressure[c] = f[c].dynamic_pressure;
    io::CsvWriter csv(opt.out + "_surface.csv", {"r_m", "pressure_pa", "pressure_err", "shear_pa", "shear_err",
                                                 "heat_flux_w_m2", "heat_flux_err", "dynamic_pressure_10cm_pa"});
    for (std::uint32_t e = 0; e < surface.size(); ++e) {
      const SurfaceFields s = surface.fields(e);
      const double r = surface.element(e).centre[1];
      const double q10 = probe_above(sim.grid(), dynamic_pressure, surface.element(e), 0.1).value();
      if (q10 > peak_q10) peak_q10 = q10, peak_q10_r = r;
      if (s.pressure > peak_p) peak_p = s.pressure, at_peak_p = s, peak_p_r = r;
      if (std::abs(s.shear_stress) > std::abs(at_peak_shear.shear_stress)) at_peak_shear = s, peak_shear_r = r;
      csv.row(
          {r, s.pressure, s.pressure_error, s.shear_stress, s.shear_stress_error, s.heat_flux, s.heat_flux_error, q10});
    }
  }

  // ---- the reference's extraction lines (Figs. 17, 20-23): r = 15, 35 m; 1.5, 3.5 m below the exit ----
  const std::vector<std::string> line_columns{"position_m", "number_density", "mass_density", "u_radial",
                                              "u_vertical", "t_tr",           "t_overall",    "dynamic_pressure"};
  auto row_of = [](double pos, const CellFields& c) {
    return std::vector<double>{pos,           c.number_density, c.mass_density, c.velocity[1],
                               c.velocity[0], c.t_tr,           c.temperature,  c.dynamic_pressure};
  };
  std::vector<std::string> written;
  for (double radius : {15.0, 35.0}) {
    if (radius >= opt.radius) continue;
    const int j = graded ? grid.radial_index(grid.cell_of(0.0, radius, 0.0))
                         : std::min(nr - 1, static_cast<int>(radius / opt.cell));
    const std::string path = opt.out + "_line_r" + std::to_string(static_cast<int>(radius)) + ".csv";
    io::CsvWriter csv(path, line_columns);
    for (int i = 0; i < nx; ++i) csv.row(row_of(exit_height - xs[i], at(i, j)));  // depth below the exit
    written.push_back(path);
  }
  for (double depth : {1.5, 3.5}) {
    const int i = graded ? grid.axial_index(grid.cell_of(exit_height - depth, 0.0, 0.0))
                         : std::min(nx - 1, static_cast<int>((exit_height - depth) / opt.cell));
    char name[64];
    std::snprintf(name, sizeof name, "_line_depth%.1f.csv", depth);
    io::CsvWriter csv(opt.out + name, line_columns);
    for (int j = 0; j < nr; ++j) csv.row(row_of(rs[j], at(i, j)));
    written.push_back(opt.out + name);
  }

  // ---- shock stand-off on the axis: the largest drop of the axial velocity between cells ----
  double standoff = 0, steepest = 0, peak_q35 = 0, peak_q35_r = 0;
  for (int i = 1; i < nx; ++i) {
    if (xs[i] > exit_height) break;
    // The steepest gradient (on the uniform grid the largest drop between neighbours).
    const double du = (std::abs(at(i, 0).velocity[0]) - std::abs(at(i - 1, 0).velocity[0])) / (xs[i] - xs[i - 1]);
    if (du > steepest) steepest = du, standoff = 0.5 * (xs[i] + xs[i - 1]);
  }
  {
    const int i = graded ? grid.axial_index(grid.cell_of(exit_height - 3.5, 0.0, 0.0))
                         : std::min(nx - 1, static_cast<int>((exit_height - 3.5) / opt.cell));
    for (int j = 0; j < nr; ++j)
      if (at(i, j).dynamic_pressure > peak_q35) peak_q35 = at(i, j).dynamic_pressure, peak_q35_r = rs[j];
  }

  // ---- plots ----
  const std::string o = opt.out;
  const bool plotted = io::run_gnuplot(
      o + "_plots.gp",
      "set terminal pngcairo size 1200,500 noenhanced\nset datafile separator ','\n"
      "set xlabel 'distance from the centreline r [m]'\nset ylabel 'height above the surface [m]'\n"
      "set view map\nset size ratio -1\nset xrange [0:12]\n"
      "set output '" +
          o +
          "_density.png'\nset logscale cb\nset title 'number density [1/m^3]'\n"
          "plot '" +
          o +
          "_fields.csv' every ::1 using 1:2:($3>0?$3:1/0) with image notitle\nunset logscale cb\n"
          "set output '" +
          o +
          "_velocity.png'\nset title 'vertical velocity [m/s]'\n"
          "plot '" +
          o +
          "_fields.csv' every ::1 using 1:2:6 with image notitle\n"
          "set output '" +
          o +
          "_temperature.png'\nset title 'translational temperature [K]'\n"
          "plot '" +
          o +
          "_fields.csv' every ::1 using 1:2:7 with image notitle\n"
          "set output '" +
          o +
          "_dynamic_pressure.png'\nset title 'dynamic pressure [Pa]'\n"
          "plot '" +
          o +
          "_fields.csv' every ::1 using 1:2:9 with image notitle\n"
          "set size noratio\nset xrange [*:*]\nset terminal pngcairo size 900,600 noenhanced\n"
          "set output '" +
          o +
          "_surface.png'\nset title 'surface loads'\nset ylabel 'Pa'\nset logscale y\n"
          "set key top right\nset xlabel 'r [m]'\n"
          "plot '" +
          o +
          "_surface.csv' every ::1 using 1:2 with lines title 'pressure', '' every ::1 using 1:(abs($4)) "
          "with lines title '|shear stress|', '' every ::1 using 1:8 with lines title 'dynamic pressure 10 cm above'\n"
          "unset logscale y\n"
          "set output '" +
          o +
          "_depth3.5.png'\nset title 'dynamic pressure 3.5 m below the exit (Fig. 12 inset 1)'\n"
          "set ylabel 'Pa'\nplot '" +
          o + "_line_depth3.5.csv' every ::1 using 1:8 with lines notitle\n");

  std::printf(
      "%lld steps (%.1f ms of flow; %s after %lld steps, then sampled over %d), %.2f s wall, %.3e "
      "particle-steps/s\n",
      sim.step_count(), 1e3 * sim.time(),
      detector.steady() ? "near field (r < 10 m) steady" : "NOT steady (--steps ran out)", sampling_from, opt.sample,
      wall, particle_steps / wall);
  if (!detector.steady()) {
    for (std::size_t q = 0; q < stage.watched_count(); ++q) {
      if (detector.slope_error(q) > 0.0)
        std::printf("  drift of watched quantity %zu over the last window: %.2e per step, %.1f standard errors\n", q,
                    detector.slope(q) / std::max(1e-300, std::abs(stage.near_field()[q])),
                    detector.slope(q) / detector.slope_error(q));
      else  // a transient shorter than one detector window, or a quantity that never changed
        std::printf("  watched quantity %zu: no drift measured over the transient\n", q);
    }
  }
  std::printf("molecules at the end: %zu; equilibrium-limited cells in the last step: %llu of %u\n", sim.store().size(),
              static_cast<unsigned long long>(sim.last_equilibrium_cells()), sim.cell_count());
  std::printf(
      "resolution: %d of %d cells holding >= 1 molecule per step are larger than the local mean free path (worst: %.0f "
      "times)\n",
      coarse_cells, gas_cells, worst_ratio);
  std::printf(
      "shock on the axis (steepest drop of the axial velocity): %.2f m above the surface, %.2f m below the exit"
      " (reference Fig. 9: bow shock from 2.7 m below the exit)\n",
      standoff, exit_height - standoff);
  std::printf("peak surface pressure %.1f Pa; dynamic pressure 10 cm above the surface peaks at r = %.2f m (%.1f Pa)\n",
              peak_p, peak_q10_r, peak_q10);
  std::printf("dynamic pressure 3.5 m below the exit peaks at r = %.2f m (%.1f Pa)\n", peak_q35_r, peak_q35);

  // ---- where this run is not converged ----
  // In time: the detector's verdict above. In samples: the batch-means errors of the loads. In
  // cells: docs/accuracy-cost.md ("Gas dials") found that the loads near the ground keep moving as
  // the ground cells shrink: cells far wider than the mean free path act as a numerical
  // viscosity that thickens the wall jet's inner layer, and 10 cm up sits near the jet's peak.
  // (A cell in equilibrium hands each molecule that leaves it the cell's mean velocity: the
  // shear across a face is rho c_bar / 4 times the velocity jump, a viscosity rho c_bar h / 4,
  // against the gas's ~rho c_bar lambda / 2.)
  // So the table gives, at each radius, the first cell's height against the local mean free
  // path, and the wall jet (the first maximum of q above the ground: its height, and the number
  // of cells below it). A load read where the ground cell is wider than lambda is not
  // grid-converged, whatever its error bar.
  std::printf("convergence (docs/accuracy-cost.md, \"Gas dials\"):\n");
  std::printf("  peak surface pressure %.0f +- %.0f Pa at r = %.2f m; peak shear %.0f +- %.0f Pa at r = %.2f m\n",
              peak_p, at_peak_p.pressure_error, peak_p_r, std::abs(at_peak_shear.shear_stress),
              at_peak_shear.shear_stress_error, peak_shear_r);
  std::printf("  %5s %13s %11s %11s %12s %11s  %s\n", "r [m]", "q 10 cm [Pa]", "ground cell", "cell/lambda",
              "jet peak at", "cells below", "status");
  const double first_cell = x_edges[1] - x_edges[0];
  int not_converged = 0;
  for (double r : {1.0, 2.0, 5.0, 10.0}) {
    if (r >= opt.radius) continue;
    const int j =
        graded ? grid.radial_index(grid.cell_of(0.0, r, 0.0)) : std::min(nr - 1, static_cast<int>(r / opt.cell));
    const Vec3 p(0.1, r, 0.0);
    const double q10 = probe(sim.grid(), dynamic_pressure, p).value_or(0.0);
    const double q10_err = probe(sim.grid(), dynamic_pressure_err, p).value_or(0.0);
    const CellFields& c0 = at(0, j);
    const double lambda = c0.number_density > 0 && c0.t_tr > 0 ? vhs_mean_free_path(gas[0], c0.number_density, c0.t_tr)
                                                               : std::numeric_limits<double>::infinity();
    // The wall jet's peak: climb from the ground, keeping the largest q, until q has fallen
    // below half of it (past the peak) or 1 m is reached.
    int peak = 0;
    auto q_at = [&](int i) { return std::isfinite(at(i, j).dynamic_pressure) ? at(i, j).dynamic_pressure : 0.0; };
    for (int i = 0; i < nx && xs[i] < 1.0; ++i) {
      if (q_at(i) > q_at(peak)) peak = i;
      if (q_at(i) < 0.5 * q_at(peak)) break;
    }
    std::string status;
    const auto flag = [&](const char* what) { status += (status.empty() ? "" : ", ") + std::string(what); };
    if (first_cell > lambda) flag("ground cell > lambda");
    if (q10_err > 0.05 * q10) flag("noisy (sigma > 5 %)");
    if (!detector.steady()) flag("not steady");
    if (!status.empty()) ++not_converged;
    std::printf("  %5.1f %7.1f+-%-5.1f %9.4f m %11.0f %10.3f m %11d  %s\n", r, q10, q10_err, first_cell,
                first_cell / lambda, xs[peak], peak, status.empty() ? "converged" : status.c_str());
  }
  if (not_converged > 0)
    std::printf(
        "  not converged at %d of these radii. A collision-dominated cell h wide passes momentum between its "
        "neighbours like a gas ~h / (2 lambda) times as viscous: the loads near the ground still move as the ground "
        "cells shrink (docs/accuracy-cost.md, \"The wall jet\")\n",
        not_converged);
  std::printf("wrote %s_fields.vtk, %s_fields.csv, %s_surface.csv, %s_history.csv", o.c_str(), o.c_str(), o.c_str(),
              o.c_str());
  for (const auto& w : written) std::printf(", %s", w.c_str());
  std::printf("%s\n", plotted ? ", and PNG plots" : " (gnuplot not found: no PNG)");
  return 0;
}
}  // namespace
