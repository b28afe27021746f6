// What accuracy costs in time: each dial of a simulation turned from coarse to
// fine, its error measured against the finest setting run (stated per dial) or a closed form,
// and its wall time at 1 and 2 OpenMP threads. One function per dial family, so that the gas
// and coupling families can be added as further sections:
//   accuracy_cost [--quick] [--only grain|gas|coupling|all] [--out DIR] [--one-thread] [--dial NAME]
//   (--help lists every option with its default and choices)
// --dial (gas only): cells, graded, fn, graded_lean, graded_finest (only when named),
// graded_core, graded_where, graded_dt, seed, dt, limit, weighting, vss, threads or all.
// --quick runs smaller problems (a minute or two; the test suite runs it); the full run is what
// docs/accuracy-cost.md quotes. Writes accuracy_cost_<family>_<dial>.csv and .png (gnuplot,
// when present) into DIR.
//
// Grain family (DEM, grain/):
//  - time step as a fraction f of the critical step (Dem::critical_time_step, timestep.hpp);
//  - contact law: linear spring-dashpot vs Hertz-Mindlin (contact.hpp);
//  - neighbour skin (DemSettings::skin, the Verlet list's margin).
// Quantities: the coefficient of restitution of a normal sphere-wall impact (averaged over 16
// entry phases: the step's phase at first touch changes the discrete rebound) against the LSD
// closed form e = exp(-pi zeta / sqrt(1 - zeta^2)), which the law sets to the material's e, and
// for Hertz-Mindlin against its own finest step (Tsuji's damping sets e only approximately);
// and the mean down-slope velocity of a chute flow (LAMMPS bench/in.chute in reduced units, as
// benchmarks/bench_grain_chute.cpp builds it, smaller), against the finest step.
//
// Gas family (DSMC, gas/): the stage-2 plume of examples/plume_impingement
// (examples/common/plume_case.hpp) on r <= 12 m, one dial turned from the base (10 cm uniform
// cells, 2500 molecules emitted per step, dt = 2e-5 s, equilibrium limit 10, radial
// weighting, VHS) per run: uniform cell size and molecules per step (F_N); then, from a lean
// base of 625 molecules per step, a graded grid (fine size, largest cell, where it is fine,
// its time step), the time step at fixed F_N, the equilibrium limit, radial weighting, VHS vs
// VSS and a second seed. Quantities:
// the shock on the axis, the peak surface pressure and shear stress, the dynamic pressure
// 10 cm above the ground at r = 1, 5 and 10 m, the time to steady state; errors against the
// finest setting of the dial (the uniform 5 cm run for the graded grid), with their 1-sigma
// from the batch means. Runs are cached in DIR/accuracy_cost_gas_runs.txt (deterministic).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <regolith/core/parallel.hpp>
#include <regolith/grain.hpp>
#include <regolith/io/csv.hpp>
#include <regolith/io/plot.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <sys/resource.h>
#include "../common/cli.hpp"
#include "../common/plume_case.hpp"

using namespace regolith;
using namespace regolith::grain;

namespace {

struct Options {
  bool quick = false;
  bool one_thread = false;  // --one-thread: skip the 2-thread timing runs (the cache fills them later)
  std::string only = "all";
  std::string out = ".";
  std::string gas_dial = "all";  // --dial: one gas dial only
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Runs f at 1 and at 2 threads; returns the result of the 1-thread run (the engines give
// bitwise identical results for any thread count) and both wall times. --quick skips the
// 2-thread run (wall2 = NaN) to halve the test suite's cost.
bool time_two_threads = true;
template <class F>
auto timed(F&& f, double& wall1, double& wall2) {
  auto t0 = std::chrono::steady_clock::now();
  decltype(f()) result;
  {
    ScopedThreads one(1);
    result = f();
  }
  wall1 = seconds_since(t0);
  wall2 = std::numeric_limits<double>::quiet_NaN();
  if (!time_two_threads) return result;
  t0 = std::chrono::steady_clock::now();
  {
    ScopedThreads two(2);
    (void)f();
  }
  wall2 = seconds_since(t0);
  return result;
}

std::string path(const Options& o, const std::string& name) { return o.out + "/" + name; }

// Log-log error vs wall time plot of one dial (columns: wall_1thread_s and the error columns).
void plot_dial(const Options& o, const std::string& stem, const std::string& title,
               const std::vector<std::pair<int, std::string>>& error_columns, int wall_column,
               const std::string& xlabel = "wall time, 1 thread [s]") {
  std::string script = "set terminal pngcairo size 800,520\nset output '" + path(o, stem + ".png") +
                       "'\nset datafile separator ','\nset logscale xy\nset key top right\nset grid\n"
                       "set xlabel '" +
                       xlabel + "'\nset ylabel 'relative error'\nset title '" + title + "'\nplot ";
  for (std::size_t i = 0; i < error_columns.size(); ++i)
    script += std::string(i ? ", " : "") + "'" + path(o, stem + ".csv") + "' using " + std::to_string(wall_column) +
              ":($" + std::to_string(error_columns[i].first) + " > 0 ? $" + std::to_string(error_columns[i].first) +
              " : 1/0) with linespoints pt 7 title '" + error_columns[i].second + "'";
  script += "\n";
  (void)io::run_gnuplot(path(o, stem + ".gp"), script);
}

// ---- grain: normal impact --------------------------------------------------------------

// Mean and worst restitution of a sphere (radius 0.5 mm, lunar regolith) hitting a wall at
// 0.1 m/s (LSD) or 1 m/s (Hertz-Mindlin), over 16 entry phases, at time step dt = f dt_crit.
struct Restitution {
  double mean, worst_dev;  // worst |e - e_ref| / e_ref over the phases
};
template <class Law>
std::vector<double> impact_restitutions(Law law, double fraction, double e_set, double v_in) {
  Material mat = Material::lunar_regolith();
  mat.restitution = e_set;
  mat.friction = 0.0;
  const double radius = 0.5e-3;
  std::vector<double> es;
  for (int phase = 0; phase < 16; ++phase) {
    DemSettings s;
    s.domain = {Vec3(-1e-2, -1e-2, -1e-2), Vec3(1e-2, 1e-2, 1e-2)};
    s.skin = 1e-4;
    s.time_step = 1e-12;  // replaced below once the grain fixes the critical step
    Dem<Law, VelocityVerlet> sim({mat}, s, law);
    sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
    sim.insert({.position = Vec3(0, 0, 2 * radius), .velocity = Vec3(0, 0, -v_in), .radius = radius});
    const double dt = fraction * sim.critical_time_step();
    sim.set_time_step(dt);
    // Start a fraction of a step's travel higher for each phase.
    auto& g = sim.grains();
    g.set_position(0, Vec3(0, 0, radius + 1e-7 + v_in * dt * phase / 16.0));
    sim.invalidate();
    bool touched = false;
    for (long long k = 0; k < 10000000; ++k) {
      sim.step();
      const double gap = sim.grains().position(0).z() - radius;
      if (gap < 0) touched = true;
      if (touched && gap > 0) break;
    }
    const double e = sim.grains().velocity(0).z() / v_in;
    es.push_back(e);
  }
  return es;
}
// Mean over the phases, and the worst phase's relative deviation from e_ref (the closed form,
// or the finest step's mean).
Restitution summarize(const std::vector<double>& es, double e_ref) {
  Restitution r{0.0, 0.0};
  for (double e : es) r.mean += e / static_cast<double>(es.size());
  for (double e : es) r.worst_dev = std::max(r.worst_dev, std::abs(e / e_ref - 1));
  return r;
}

// ---- grain: chute ----------------------------------------------------------------------

// LAMMPS in.chute in reduced units (d = 1, rho = 1, g = 1 tilted 26 deg, k_n = 2e5,
// k_t = 2/7 k_n, mu = 0.5), restitution 0.9 from the material, on a frozen rough base, periodic
// in x and y; a body-centred lattice block released under vertical gravity for t = 0.1, then
// tilted. Quantity: the mean x velocity of the flowing grains averaged over the last quarter of
// the tilted time t_flow.
struct ChuteResult {
  double mean_flow;
  double steps;
};
template <class Law>
ChuteResult chute_flow(Law law, const Material& mat, double fraction, double skin, bool quick, double nudge = 0.0) {
  using Chute = Dem<Law, VelocityVerlet, Gravity>;
  // Lattice cells ax = lx / cells_x, ay = ly / cells_y with ax^2 + ay^2 <= 3, so that the
  // vertical spacing az >= 1 and only the 8 body-centred neighbours touch.
  // The periodic lengths must hold 3 (2 R_max + skin): the skin dial stops at 0.6 d.
  // Quick: benchmarks/bench_grain_chute.cpp's CI size with 1200 flowing grains; full: the same
  // base pattern over twice the length, 2400 flowing grains.
  const double lx = quick ? 10.0 : 20.0, ly = 5.0;
  const int base_nx = quick ? 10 : 20, base_ny = 6, cells_x = quick ? 9 : 18, cells_y = 4;
  const Index flowing = quick ? 1200 : 2400;
  const double t_settle = 0.1, t_flow = quick ? 1.5 : 3.0;
  DemSettings s;
  s.domain = {Vec3::Zero(), Vec3(lx, ly, 40.0), {true, true, false}};
  s.skin = skin;
  s.max_overlap_fraction = 0.5;
  s.time_step = 1e-6;  // replaced below once the grains fix the critical step
  const double tilt = 26.0 * std::numbers::pi / 180.0;
  Chute sim({mat}, s, law, VelocityVerlet{}, Gravity{Vec3(0.0, 0.0, -1.0)});
  const double r = 0.5;
  for (int j = 0; j < base_ny; ++j)
    for (int i = 0; i < base_nx; ++i) {
      Rng rng(1, 0, static_cast<std::uint32_t>(j * base_nx + i));
      sim.insert({.position = Vec3((i + 0.5) * lx / base_nx, (j + 0.5) * ly / base_ny, 0.5 + 0.4 * rng.uniform()),
                  .radius = r,
                  .frozen = true});
    }
  const double ax = lx / cells_x, ay = ly / cells_y;
  const double az = 2.0 * std::sqrt(1.0 - 0.25 * ax * ax - 0.25 * ay * ay);
  Index placed = 0;
  for (int k = 0; placed < flowing; ++k)
    for (int j = 0; j < cells_y && placed < flowing; ++j)
      for (int i = 0; i < cells_x && placed < flowing; ++i)
        for (int b = 0; b < 2 && placed < flowing; ++b, ++placed)
          sim.insert({.position = Vec3((i + 0.5 * b) * ax, (j + 0.5 * b) * ay, 1.9 + (k + 0.5 * b) * az), .radius = r});
  // nudge: displaces the first flowing grain by that many diameters, to measure how far two
  // runs that differ by round-off drift apart (the flow is chaotic).
  if (nudge != 0.0) {
    const Index first_flowing = static_cast<Index>(base_nx) * base_ny;
    sim.grains().set_position(first_flowing, sim.grains().position(first_flowing) + Vec3(nudge, 0.0, 0.0));
    sim.invalidate();
  }
  const double dt = fraction * sim.critical_time_step();
  sim.set_time_step(dt);
  const auto settle_steps = static_cast<long long>(std::ceil(t_settle / dt));
  const auto flow_steps = static_cast<long long>(std::ceil(t_flow / dt));
  sim.run(settle_steps);
  sim.template force<Gravity>().acceleration = Vec3(std::sin(tilt), 0.0, -std::cos(tilt));
  const long long samples = 8, first = flow_steps - flow_steps / 4;
  sim.run(first);
  double flow = 0.0;
  const long long chunk = (flow_steps - first) / samples;
  for (long long k = 0; k < samples; ++k) {
    sim.run(chunk);
    double vx = 0.0;
    Index n = 0;
    for (Index i = 0; i < sim.grains().size(); ++i)
      if (!sim.grains().frozen(i)) vx += sim.grains().velocity(i).x(), ++n;
    flow += vx / static_cast<double>(n);
  }
  return {flow / samples, static_cast<double>(settle_steps + flow_steps)};
}

Material chute_material() {
  Material mat;
  mat.density = 1.0;
  mat.normal_stiffness = 2e5;
  mat.tangential_stiffness = 2.0 / 7.0 * 2e5;
  mat.friction = 0.5;
  mat.restitution = 0.9;
  // Hertz-Mindlin: E such that the Hertz force at the LSD chute's typical static overlap
  // delta = m g / k_n equals k_n delta: (4/3) E* sqrt(R*) delta^(3/2) = k_n delta with R* = 1/4.
  const double m = std::numbers::pi / 6.0, delta = m / 2e5, nu = 0.25;
  const double e_star = 1.5 * 2e5 / (std::sqrt(0.25) * std::sqrt(delta));
  mat.youngs_modulus = 2.0 * (1.0 - nu * nu) * e_star;
  mat.poisson_ratio = nu;
  return mat;
}

// The chute's flow is chaotic: two runs that differ by round-off drift apart by several per
// cent within t_flow. Each setting is therefore an ensemble of `members` runs whose first grain is
// displaced by k 1e-12 d (k = 0, 1, ...); the result is the ensemble mean with its standard error.
// Wall times are those of member 0, at 1 and 2 threads (the other members run at 1 thread).
struct ChuteEnsemble {
  double mean, sem, steps, wall1, wall2;
};
template <class Law>
ChuteEnsemble chute_ensemble(Law law, const Material& mat, double fraction, double skin, bool quick, int members) {
  ChuteEnsemble out{0, 0, 0, 0, 0};
  std::vector<double> flows;
  for (int k = 0; k < members; ++k) {
    ChuteResult r;
    if (k == 0) {
      r = timed([&] { return chute_flow(law, mat, fraction, skin, quick); }, out.wall1, out.wall2);
    } else {
      ScopedThreads one(1);
      r = chute_flow(law, mat, fraction, skin, quick, 1e-12 * k);
    }
    flows.push_back(r.mean_flow);
    out.steps = r.steps;
  }
  for (double f : flows) out.mean += f / members;
  double var = 0.0;
  for (double f : flows) var += (f - out.mean) * (f - out.mean) / std::max(1, members - 1);
  out.sem = std::sqrt(var / members);
  return out;
}

// ---- grain family -----------------------------------------------------------------------

// Checks a family's run failed (main returns 1 when any did).
std::vector<std::string> failures;

void grain_dials(const Options& o) {
  const double e_set = 0.8;
  const Material chute_mat = chute_material();
  const HertzMindlin hm_impact{.max_impact_speed = 2.0};
  const HertzMindlin hm_chute{.max_impact_speed = 2.0};
  std::printf("== grain dials%s ==\n", o.quick ? " (quick)" : "");

  const int members = o.quick ? 2 : 4;
  auto err = [](double x, double ref) { return std::abs(x / ref - 1); };
  // Standard error of x / ref - 1 from both ensembles' standard errors.
  auto err_sigma = [](const ChuteEnsemble& x, const ChuteEnsemble& ref) {
    return std::abs(x.mean / ref.mean) * std::hypot(x.sem / x.mean, ref.sem / ref.mean);
  };

  // Dial 1: time step as a fraction of the critical step. Reference: the LSD closed form for
  // the restitution, the finest fraction for Hertz-Mindlin's restitution and for the chute.
  {
    std::vector<double> fractions =
        o.quick ? std::vector<double>{0.95, 0.5, 0.25, 0.1} : std::vector<double>{0.95, 0.5, 0.25, 0.1, 0.05};
    const double finest = fractions.back();
    struct Row {
      double f;
      std::vector<double> lsd, hm;
      ChuteEnsemble chute;
    };
    std::vector<Row> rows;
    for (double f : fractions) {
      Row row{f, impact_restitutions(LinearSpringDashpot{}, f, e_set, 0.1),
              impact_restitutions(hm_impact, f, e_set, 1.0),
              chute_ensemble(LinearSpringDashpot{}, chute_mat, f, 0.1, o.quick, members)};
      rows.push_back(row);
      std::printf("  dt = %.2f dt_crit: chute <v_x> %.5f +- %.5f  %.0f steps %.2f s (1 thr) %.2f s (2 thr)\n", f,
                  row.chute.mean, row.chute.sem, row.chute.steps, row.chute.wall1, row.chute.wall2);
    }
    const Row& ref = rows.back();
    const double e_hm_ref = summarize(ref.hm, 1.0).mean;
    {  // closed (flushed) before gnuplot reads it
      io::CsvWriter csv(
          path(o, "accuracy_cost_grain_timestep.csv"),
          {"fraction_of_critical", "e_lsd_mean", "err_e_lsd_mean_vs_closed_form",
           "err_e_lsd_worst_phase_vs_closed_form", "e_hm_mean", "err_e_hm_worst_phase_vs_finest", "chute_mean_vx",
           "chute_sem", "err_chute_vs_finest", "err_chute_sigma", "steps", "wall_1thread_s", "wall_2threads_s"});
      for (const Row& r : rows) {
        const auto lsd = summarize(r.lsd, e_set), hm = summarize(r.hm, e_hm_ref);
        csv.row({r.f, lsd.mean, err(lsd.mean, e_set), lsd.worst_dev, hm.mean, hm.worst_dev, r.chute.mean, r.chute.sem,
                 err(r.chute.mean, ref.chute.mean), err_sigma(r.chute, ref.chute), r.chute.steps, r.chute.wall1,
                 r.chute.wall2});
        std::printf(
            "  dt = %.2f dt_crit: e_LSD %.5f (worst phase %.1e off %.2f) e_HM %.5f (worst phase %.1e off "
            "finest) chute error %.1e +- %.1e\n",
            r.f, lsd.mean, lsd.worst_dev, e_set, hm.mean, hm.worst_dev, err(r.chute.mean, ref.chute.mean),
            err_sigma(r.chute, ref.chute));
      }
      // What the run must show (the test suite runs --quick): the phase-averaged LSD restitution
      // stays within 0.5 % of the closed form at every step (measured <= 0.21 %), and the worst
      // phase falls to within 1 % of it at the finest step (measured 0.6 % at 0.1 dt_crit).
      for (const Row& r : rows)
        if (err(summarize(r.lsd, e_set).mean, e_set) > 5e-3)
          failures.push_back("LSD mean restitution at f = " + std::to_string(r.f));
      if (summarize(ref.lsd, e_set).worst_dev > 1e-2)
        failures.push_back("LSD worst-phase restitution at the finest step");
      std::printf(
          "  (reference: e_LSD closed form %.3f; e_HM and chute at dt = %.2f dt_crit; chute: %d-member ensembles)\n",
          e_set, finest, members);
    }
    plot_dial(o, "accuracy_cost_grain_timestep", "grain: time step as a fraction of the critical step",
              {{4, "LSD restitution, worst phase vs closed form"},
               {6, "HM restitution, worst phase vs finest"},
               {9, "chute flow vs finest (ensemble mean)"}},
              12);
  }

  // Dial 2: contact law, each at 0.25 of its own critical step. Restitution: each against the
  // set value (the LSD closed form is exact; Hertz-Mindlin's damping maps e approximately).
  // Chute: the LSD flow against Hertz-Mindlin's (the law with the physical force-overlap curve
  // taken as the reference); the cost is each law's wall time for the same simulated time.
  {
    const double f = 0.25;
    struct Row {
      double law;
      Restitution e;
      ChuteEnsemble chute;
    };
    std::vector<Row> rows;
    rows.push_back({0, summarize(impact_restitutions(LinearSpringDashpot{}, f, e_set, 0.1), e_set),
                    chute_ensemble(LinearSpringDashpot{}, chute_mat, f, 0.1, o.quick, members)});
    rows.push_back({1, summarize(impact_restitutions(hm_impact, f, e_set, 1.0), e_set),
                    chute_ensemble(hm_chute, chute_mat, f, 0.1, o.quick, members)});
    const ChuteEnsemble& hm = rows[1].chute;
    {  // closed (flushed) before gnuplot reads it
      io::CsvWriter csv(
          path(o, "accuracy_cost_grain_law.csv"),
          {"law_0lsd_1hm", "e_mean", "err_e_mean_vs_set", "err_e_worst_phase_vs_set", "chute_mean_vx", "chute_sem",
           "err_chute_vs_hm", "err_chute_sigma", "steps", "wall_1thread_s", "wall_2threads_s"});
      for (const Row& r : rows) {
        csv.row({r.law, r.e.mean, err(r.e.mean, e_set), r.e.worst_dev, r.chute.mean, r.chute.sem,
                 err(r.chute.mean, hm.mean), err_sigma(r.chute, hm), r.chute.steps, r.chute.wall1, r.chute.wall2});
        std::printf(
            "  law %s at 0.25 dt_crit: e %.5f (set %.2f, worst phase %.1e off) chute <v_x> %.5f +- %.5f (%.1e off HM) "
            "%.0f steps %.2f s (1 thr) %.2f s (2 thr)\n",
            r.law == 0 ? "LSD" : "HM ", r.e.mean, e_set, r.e.worst_dev, r.chute.mean, r.chute.sem,
            err(r.chute.mean, hm.mean), r.chute.steps, r.chute.wall1, r.chute.wall2);
      }
    }
    plot_dial(o, "accuracy_cost_grain_law", "grain: LSD (first point) vs Hertz-Mindlin (second)",
              {{3, "restitution (mean) vs set value"}, {4, "restitution (worst phase) vs set value"}}, 10);
  }

  // Dial 3: neighbour skin (grain diameters). The list is exact for any skin (it is rebuilt when
  // a grain has moved half the skin), so the flow may differ only through the order of
  // summation, which the chaos amplifies; reference: the largest skin. What the skin buys is time.
  {
    std::vector<double> skins =
        o.quick ? std::vector<double>{0.02, 0.1, 0.3} : std::vector<double>{0.01, 0.03, 0.1, 0.3, 0.6};
    std::vector<ChuteEnsemble> rows;
    for (double sk : skins) {
      rows.push_back(chute_ensemble(LinearSpringDashpot{}, chute_mat, 0.25, sk, o.quick, members));
      std::printf("  skin %.2f d: chute <v_x> %.5f +- %.5f %.2f s (1 thr) %.2f s (2 thr)\n", sk, rows.back().mean,
                  rows.back().sem, rows.back().wall1, rows.back().wall2);
    }
    const ChuteEnsemble& ref = rows.back();
    {  // closed (flushed) before gnuplot reads it
      io::CsvWriter csv(path(o, "accuracy_cost_grain_skin.csv"),
                        {"skin_diameters", "chute_mean_vx", "chute_sem", "err_chute_vs_largest_skin", "err_chute_sigma",
                         "wall_1thread_s", "wall_2threads_s"});
      for (std::size_t i = 0; i < rows.size(); ++i)
        csv.row({skins[i], rows[i].mean, rows[i].sem, err(rows[i].mean, ref.mean), err_sigma(rows[i], ref),
                 rows[i].wall1, rows[i].wall2});
    }
    plot_dial(o, "accuracy_cost_grain_skin", "grain: neighbour skin", {{4, "chute flow vs largest skin"}}, 6);
  }
}

// ---- gas family: the stage-2 plume ------------------------------------------------------

// Every plume run is deterministic for its setting (fixed seed, bitwise identical at any
// thread count), so its result is kept in DIR/accuracy_cost_gas_runs.txt under a key naming
// the setting and reused by later invocations (`--only gas --dial X` one dial at a time
// shares the base run and the references). Wall and CPU times are those of the run that made it.
// --quick (the test suite) neither reads nor writes the cache: every run is run.
struct GasRun {
  plume_case::PlumeResult r;
  double wall1 = 0, cpu1 = 0, wall2 = std::numeric_limits<double>::quiet_NaN();
};

std::string gas_key(const plume_case::Setting& s) {
  char b[512];
  std::snprintf(b, sizeof b,
                "cell=%g graded=%d fine=%g coarse=%g growth=%g R=%g top=%g emitted=%g dt=%g limit=%g "
                "weighting=%d vss=%d transient=%g sample=%g seed=%llu",
                s.cell, s.graded ? 1 : 0, s.fine, s.coarse, s.growth, s.radius, s.top, s.emitted, s.time_step, s.limit,
                s.radial_weighting ? 1 : 0, s.vss ? 1 : 0, s.transient_time, s.sample_time,
                static_cast<unsigned long long>(s.seed));
  // Later settings only when not at their default (the keys of earlier runs stay valid).
  std::string key = b;
  if (!s.refine_ground) key += " ground=0";
  if (!s.refine_jet) key += " jet=0";
  return key;
}

std::vector<double> gas_flatten(const GasRun& g) {
  const auto& r = g.r;
  std::vector<double> v{r.standoff_steepest.value, r.standoff_steepest.error, r.standoff_95.value,
                        r.standoff_95.error,       r.standoff_50.value,       r.standoff_50.error,
                        r.peak_pressure.value,     r.peak_pressure.error,     r.peak_pressure_r,
                        r.peak_shear.value,        r.peak_shear.error,        r.peak_shear_r};
  for (const auto& q : r.q10) v.insert(v.end(), {q.value, q.error});
  for (const auto& q : r.q_profile) v.insert(v.end(), {q.value, q.error});
  v.insert(v.end(), {r.steady ? 1.0 : 0.0, static_cast<double>(r.steady_step), static_cast<double>(r.steps), r.dt,
                     r.weight, r.molecules, r.particle_steps, r.wall, static_cast<double>(r.cells),
                     static_cast<double>(r.equilibrium_cells), g.wall1, g.cpu1, g.wall2});
  return v;
}

GasRun gas_unflatten(const std::vector<double>& v) {
  GasRun g;
  auto& r = g.r;
  std::size_t k = 0;
  auto est = [&] {
    plume_case::Estimate e{v[k], v[k + 1]};
    k += 2;
    return e;
  };
  r.standoff_steepest = est();
  r.standoff_95 = est();
  r.standoff_50 = est();
  r.peak_pressure = est();
  r.peak_pressure_r = v[k++];
  r.peak_shear = est();
  r.peak_shear_r = v[k++];
  for (auto& q : r.q10) q = est();
  for (auto& q : r.q_profile) q = est();
  r.steady = v[k++] != 0.0;
  r.steady_step = static_cast<long long>(v[k++]);
  r.steps = static_cast<long long>(v[k++]);
  r.dt = v[k++];
  r.weight = v[k++];
  r.molecules = v[k++];
  r.particle_steps = v[k++];
  r.wall = v[k++];
  r.cells = static_cast<int>(v[k++]);
  r.equilibrium_cells = static_cast<long long>(v[k++]);
  g.wall1 = v[k++];
  g.cpu1 = v[k++];
  g.wall2 = v[k++];
  return g;
}

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The run of a setting: from the cache, or run at 1 thread (and once more at 2 threads when
// two_threads, for the wall time only) and cached.
GasRun gas_run(const Options& o, const plume_case::Setting& s, bool two_threads = false) {
  const std::string cache = path(o, "accuracy_cost_gas_runs.txt"), key = gas_key(s);
  static std::map<std::string, GasRun> memory;  // this process's runs (--quick shares them too)
  if (const auto it = memory.find(key); it != memory.end() && (!two_threads || std::isfinite(it->second.wall2)))
    return it->second;
  std::optional<GasRun> cached;  // found without the 2-thread time
  if (!o.quick) {
    std::ifstream in(cache);
    std::string line;
    GasRun found;
    bool hit = false;
    while (std::getline(in, line)) {
      const auto bar = line.find('|');
      if (bar == std::string::npos || line.substr(0, bar) != key) continue;
      std::vector<double> v;
      std::istringstream values(line.substr(bar + 1));
      for (std::string cell; std::getline(values, cell, ',');) v.push_back(std::strtod(cell.c_str(), nullptr));
      if (v.size() != gas_flatten(GasRun{}).size()) continue;
      found = gas_unflatten(v), hit = true;  // the last entry of the key wins
    }
    if (hit && (!two_threads || std::isfinite(found.wall2))) {
      std::printf("  [cached] %s\n", key.c_str());
      memory[key] = found;
      return found;
    }
    if (hit) cached = found;
  }
  std::printf("  running %s%s\n", key.c_str(), cached ? " (at 2 threads)" : "");
  GasRun g;
  if (cached) {
    g = *cached;
  } else {
    ScopedThreads one(1);
    const double c0 = process_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    g.r = plume_case::run(s);
    g.wall1 = seconds_since(t0);
    g.cpu1 = process_cpu_seconds() - c0;
  }
  if (two_threads) {
    ScopedThreads two(2);
    const auto t0 = std::chrono::steady_clock::now();
    const plume_case::PlumeResult again = plume_case::run(s);
    g.wall2 = seconds_since(t0);
    if (again.peak_pressure.value != g.r.peak_pressure.value || again.molecules != g.r.molecules)
      failures.push_back("plume run differs between 1 and 2 threads: " + key);
  }
  memory[key] = g;
  if (o.quick) return g;
  std::ofstream out(cache, std::ios::app);
  out << key << '|';
  const auto v = gas_flatten(g);
  for (std::size_t k = 0; k < v.size(); ++k) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v[k]);
    out << (k ? "," : "") << b;
  }
  out << '\n';
  return g;
}

std::string g_str(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// The stagnation (Pitot) pressure of the unexpanded exit state behind a normal shock
// (Rayleigh's formula, gamma = 4/3 for H2O with three rotational degrees of freedom): an
// upper bound of the surface pressure, the expansion only lowers it (7.5 kPa).
double exit_pitot_pressure() {
  const scene::NozzleExit& nozzle = plume_case::reference_case.exit;
  const double gamma = 4.0 / 3.0, m = regolith::gas::species(nozzle.species).mass, kb = constants::boltzmann;
  const double n = nozzle.density / m, t = nozzle.temperature;
  const double mach2 = nozzle.speed * nozzle.speed / (gamma * kb * t / m);
  const double p1 = n * kb * t;
  return p1 * std::pow((gamma + 1) * (gamma + 1) * mach2 / (4 * gamma * mach2 - 2 * (gamma - 1)), gamma / (gamma - 1)) *
         (1 - gamma + 2 * gamma * mach2) / (gamma + 1);
}

// One dial: its settings (one varied from the base), the value printed for each, and the
// reference (index into the settings, or a separate run). Writes accuracy_cost_gas_<dial>.csv
// with each quantity, its 1-sigma error, its relative error against the reference and that
// error's 1-sigma, and the wall and CPU times; and a PNG of the errors vs the 1-thread CPU time.
struct GasSetting {
  double dial_value;
  plume_case::Setting s;
};

void gas_dial(const Options& o, const std::string& name, const std::string& title,
              const std::vector<GasSetting>& settings, const plume_case::Setting& reference,
              const std::string& reference_name, int two_thread_index = -1) {
  std::printf("-- gas dial %s (reference: %s) --\n", name.c_str(), reference_name.c_str());
  std::vector<GasRun> runs;
  // Every setting, the reference included, is timed at 2 threads too unless --quick or
  // --one-thread (two_thread_index: the one setting the threads dial times regardless).
  const bool all_two = time_two_threads && !o.one_thread;
  for (std::size_t i = 0; i < settings.size(); ++i)
    runs.push_back(gas_run(o, settings[i].s, all_two || (static_cast<int>(i) == two_thread_index && time_two_threads)));
  const GasRun ref = gas_run(o, reference, all_two);
  const double pitot = exit_pitot_pressure();
  struct Quantity {
    std::string name;
    std::function<plume_case::Estimate(const plume_case::PlumeResult&)> get;
  };
  const std::vector<Quantity> quantities = {
      {"standoff_steepest_m", [](const auto& r) { return r.standoff_steepest; }},
      {"standoff_95_m", [](const auto& r) { return r.standoff_95; }},
      {"standoff_50_m", [](const auto& r) { return r.standoff_50; }},
      {"peak_pressure_pa", [](const auto& r) { return r.peak_pressure; }},
      {"peak_shear_pa", [](const auto& r) { return r.peak_shear; }},
      {"q10cm_r1_pa", [](const auto& r) { return r.q10[0]; }},
      {"q10cm_r5_pa", [](const auto& r) { return r.q10[1]; }},
      {"q10cm_r10_pa", [](const auto& r) { return r.q10[2]; }},
  };
  std::vector<std::string> header{"dial_value"};
  for (const auto& q : quantities)
    header.insert(header.end(), {q.name, q.name + "_sigma", "err_" + q.name, "err_" + q.name + "_sigma"});
  header.insert(header.end(),
                {"peak_pressure_r_m", "peak_shear_r_m", "steady_after_ms", "steps", "dt_s", "cells", "molecules_end",
                 "equilibrium_cells_end", "wall_1thread_s", "cpu_1thread_s", "wall_2threads_s"});
  {  // closed (flushed) before gnuplot reads it
    io::CsvWriter csv(path(o, "accuracy_cost_gas_" + name + ".csv"), header);
    auto write = [&](double dial, const GasRun& g) {
      std::vector<double> row{dial};
      for (const auto& q : quantities) {
        const auto x = q.get(g.r), x_ref = q.get(ref.r);
        const double e = std::abs(x.value / x_ref.value - 1);
        const double e_sigma =
            std::abs(x.value / x_ref.value) * std::hypot(x.error / x.value, x_ref.error / x_ref.value);
        row.insert(row.end(), {x.value, x.error, e, e_sigma});
      }
      const double steady_ms = g.r.steady ? 1e3 * g.r.dt * static_cast<double>(g.r.steady_step) : -1.0;
      row.insert(row.end(), {g.r.peak_pressure_r, g.r.peak_shear_r, steady_ms, static_cast<double>(g.r.steps), g.r.dt,
                             static_cast<double>(g.r.cells), g.r.molecules, static_cast<double>(g.r.equilibrium_cells),
                             g.wall1, g.cpu1, g.wall2});
      csv.row(row);
      std::printf(
          "  %-10g shock %.3f/%.3f(%.3f)/%.3f(%.3f) m  p %.0f+-%.0f Pa (r %.2f)  shear %.0f+-%.0f Pa (r %.2f)  "
          "q10 %.1f+-%.1f / %.2f+-%.2f / %.3f+-%.3f Pa  steady %s  %lld steps  %.0f molecules  wall %.1f s cpu %.1f s"
          " (2 thr %.1f s)\n",
          dial, g.r.standoff_steepest.value, g.r.standoff_95.value, g.r.standoff_95.error, g.r.standoff_50.value,
          g.r.standoff_50.error, g.r.peak_pressure.value, g.r.peak_pressure.error, g.r.peak_pressure_r,
          g.r.peak_shear.value, g.r.peak_shear.error, g.r.peak_shear_r, g.r.q10[0].value, g.r.q10[0].error,
          g.r.q10[1].value, g.r.q10[1].error, g.r.q10[2].value, g.r.q10[2].error,
          g.r.steady ? (std::to_string(steady_ms) + " ms").c_str() : "no", g.r.steps, g.r.molecules, g.wall1, g.cpu1,
          g.wall2);
      // What every run must show: finite loads, and a surface pressure below the Pitot
      // pressure of the unexpanded exit state (10 % margin for the noise and the rarefied wall).
      if (!(g.r.peak_pressure.value > 0 && g.r.peak_pressure.value < 1.1 * pitot))
        failures.push_back("gas " + name + ": peak surface pressure " + std::to_string(g.r.peak_pressure.value) +
                           " Pa outside (0, 1.1 x Pitot " + std::to_string(pitot) + " Pa)");
      if (!std::isfinite(g.r.peak_shear.value) || !std::isfinite(g.r.q10[0].value) ||
          !std::isfinite(g.r.standoff_steepest.value))
        failures.push_back("gas " + name + ": a load or the stand-off is not finite");
    };
    for (std::size_t i = 0; i < settings.size(); ++i) write(settings[i].dial_value, runs[i]);
    std::printf("  reference (%s):\n", reference_name.c_str());
    write(std::numeric_limits<double>::quiet_NaN(), ref);
  }
  // The wall jet at r = 1 m: q against the height for every setting and the reference.
  {
    std::vector<std::string> head{"height_m"};
    for (std::size_t i = 0; i <= settings.size(); ++i) {
      const std::string tag = i < settings.size() ? g_str(settings[i].dial_value) : std::string("reference");
      head.insert(head.end(), {"q_pa_" + tag, "q_sigma_pa_" + tag});
    }
    io::CsvWriter csv(path(o, "accuracy_cost_gas_" + name + "_profile_r1.csv"), head);
    for (std::size_t k = 0; k < plume_case::profile_heights.size(); ++k) {
      std::vector<double> row{plume_case::profile_heights[k]};
      for (std::size_t i = 0; i <= settings.size(); ++i) {
        const auto& e = (i < settings.size() ? runs[i] : ref).r.q_profile[k];
        row.insert(row.end(), {e.value, e.error});
      }
      csv.row(row);
    }
  }
  {
    const std::string stem = "accuracy_cost_gas_" + name + "_profile_r1";
    std::string script = "set terminal pngcairo size 800,520\nset output '" + path(o, stem + ".png") +
                         "'\nset datafile separator ','\nset key top right\nset grid\nset xlabel 'height above "
                         "the ground [m]'\nset ylabel 'dynamic pressure at r = 1 m [Pa]'\nset title 'gas: " +
                         title + ": the wall jet at r = 1 m'\nplot ";
    for (std::size_t i = 0; i <= settings.size(); ++i) {
      const std::string tag = i < settings.size() ? g_str(settings[i].dial_value) : reference_name;
      script += std::string(i ? ", " : "") + "'" + path(o, stem + ".csv") + "' using 1:" + std::to_string(2 + 2 * i) +
                " with linespoints pt 7 title '" + tag + "'";
    }
    script += "\n";
    (void)io::run_gnuplot(path(o, stem + ".gp"), script);
  }
  // Columns: dial 1, then 4 per quantity (value, sigma, err, err sigma): err of quantity k at 4 + 4 k.
  const int cpu_column = 1 + 4 * static_cast<int>(quantities.size()) + 10;
  plot_dial(o, "accuracy_cost_gas_" + name, "gas: " + title + " (error vs " + reference_name + ")",
            {{4 + 4 * 2, "shock (50 % axial speed)"},
             {4 + 4 * 3, "peak surface pressure"},
             {4 + 4 * 4, "peak shear stress"},
             {4 + 4 * 5, "q 10 cm up, r = 1 m"},
             {4 + 4 * 6, "q 10 cm up, r = 5 m"},
             {4 + 4 * 7, "q 10 cm up, r = 10 m"}},
            cpu_column, "CPU time, 1 thread [s]");
}

void gas_dials(const Options& o) {
  std::printf("== gas dials%s: the stage-2 plume ==\n", o.quick ? " (quick)" : "");
  // Base: plume_impingement's default case on r <= 12 m; quick: 25 cm cells, r <= 6 m, 400
  // molecules per step, 6 ms of transient at most, 2 ms sampled (a few seconds a run).
  plume_case::Setting base;
  if (o.quick) {
    base.cell = 0.25, base.radius = 6.0, base.emitted = 400, base.transient_time = 0.006, base.sample_time = 0.002;
    base.fine = 0.125, base.coarse = 0.25;
  }
  auto with = [&](auto change) {
    plume_case::Setting s = base;
    change(s);
    return s;
  };
  const double h = base.cell;
  const auto wants = [&](const char* dial) { return o.gas_dial == "all" || o.gas_dial == dial; };
  // Cell size (uniform): reference the finest.
  const plume_case::Setting finest = with([&](auto& s) { s.cell = 0.5 * h, s.emitted = 4 * base.emitted; });
  if (wants("cells"))
    gas_dial(o, "cells", "uniform cell size",
             {{2 * h, with([&](auto& s) { s.cell = 2 * h, s.emitted = base.emitted / 4; })}, {h, base}}, finest,
             "uniform " + g_str(0.5 * h) + " m");
  // Graded (5, 2.5 and 1.25 cm at the ground, exit, axis and lip, growing to 10 cm) against
  // the finest uniform run.
  if (wants("graded")) {
    std::vector<GasSetting> g{{0.5 * h, with([&](auto& s) { s.graded = true, s.fine = 0.5 * h, s.coarse = h; })}};
    if (!o.quick)
      for (double f : {0.25, 0.125})
        g.push_back({f * h, with([&](auto& s) { s.graded = true, s.fine = f * h, s.coarse = h; })});
    gas_dial(o, "graded", "graded grid (fine size; coarse = base cell)", g, finest, "uniform " + g_str(0.5 * h) + " m");
  }
  // Molecules per step (F_N): reference the most.
  if (wants("fn")) {
    std::vector<GasSetting> g;
    for (double f : {0.25, 0.5, 1.0})
      g.push_back({f * base.emitted, with([&](auto& s) { s.emitted = f * base.emitted; })});
    gas_dial(o, "fn", "molecules emitted per step (F_N)", g, with([&](auto& s) { s.emitted = 2 * base.emitted; }),
             g_str(2 * base.emitted) + " per step");
  }
  // The dials below turn from a lean base: a quarter of the molecules (625 per step), which
  // the F_N dial shows changes no quantity beyond ~1-2 % at 10 cm cells, for a seventh of the
  // CPU time (quick: the base itself).
  const plume_case::Setting lean = o.quick ? base : with([&](auto& s) { s.emitted = base.emitted / 4; });
  auto from_lean = [&](auto change) {
    plume_case::Setting s = lean;
    change(s);
    return s;
  };
  // Graded at the lean emission, down to 1.25 cm fine cells: reference the finest
  // (graded_finest: 1.25 against 0.625 cm, when affordable).
  if (wants("graded_lean") && !o.quick) {
    auto at = [&](double fine) { return from_lean([&](auto& s) { s.graded = true, s.fine = fine, s.coarse = h; }); };
    gas_dial(o, "graded_lean", "graded grid at 625 molecules per step (fine size)",
             {{0.5 * h, at(0.5 * h)}, {0.25 * h, at(0.25 * h)}}, at(0.125 * h), "graded 1.25 cm");
  }
  // Below 1.25 cm (run on its own, --dial graded_finest: the reference alone costs ~an hour of
  // one core): 1.25, 0.625 and 0.3125 cm against 0.156 cm, dt halving with each.
  if (o.gas_dial == "graded_finest") {
    auto at = [&](double fine) { return from_lean([&](auto& s) { s.graded = true, s.fine = fine, s.coarse = h; }); };
    gas_dial(o, "graded_finest", "graded grid at 625 molecules per step (fine size)",
             {{0.125 * h, at(0.125 * h)}, {0.0625 * h, at(0.0625 * h)}, {0.03125 * h, at(0.03125 * h)}},
             at(0.015625 * h), "graded 0.156 cm");
  }
  // Was the shock's rise on the two finest grids their cells or their dt? The 0.625 cm grid at
  // the 0.156 cm grid's automatic dt (4x smaller), F_N fixed (run on its own, --dial
  // graded_finest_dt: ~10 min of one core).
  if (o.gas_dial == "graded_finest_dt") {
    auto at = [&](double fine, double dt_factor) {
      return from_lean([&](auto& s) {
        s.graded = true, s.fine = fine, s.coarse = h, s.emitted = dt_factor * lean.emitted;
        if (dt_factor != 1.0) s.time_step = dt_factor * plume_case::automatic_time_step(fine);
      });
    };
    gas_dial(o, "graded_finest_dt", "graded 0.625 cm grid: its own dt against a 4x smaller one (F_N fixed)",
             {{plume_case::automatic_time_step(0.0625 * h), at(0.0625 * h, 1.0)}}, at(0.0625 * h, 0.25), "dt / 4");
  }
  // The coarse size of the graded 1.25 cm grid (10 cm, and 5 cm: the jet core between the lip
  // and the axis, where the expansion fan crosses, at half the size).
  if (wants("graded_core") && !o.quick) {
    auto at = [&](double coarse) {
      return from_lean([&](auto& s) { s.graded = true, s.fine = 0.125 * h, s.cell = coarse, s.coarse = coarse; });
    };
    gas_dial(o, "graded_core", "graded 1.25 cm grid: largest cell", {{h, at(h)}}, at(0.5 * h), "coarse 5 cm");
  }
  // Where the graded 1.25 cm grid's fine cells matter: at the ground only, or at the exit
  // plane, the axis and the lip only (the other region at the coarse size), against both.
  if (wants("graded_where") && !o.quick) {
    auto at = [&](bool ground, bool jet) {
      return from_lean([&](auto& s) {
        s.graded = true, s.fine = 0.125 * h, s.coarse = h, s.refine_ground = ground, s.refine_jet = jet;
      });
    };
    gas_dial(o, "graded_where", "graded 1.25 cm: fine at the ground only (1) / the jet only (2)",
             {{1, at(true, false)}, {2, at(false, true)}}, at(true, true), "fine at both");
  }
  // A second seed of the graded 1.25 cm lean run: the run-to-run scatter against the errors.
  if (wants("seed") && !o.quick)
    gas_dial(o, "seed", "graded 1.25 cm, seed 2027 vs 2026",
             {{2027, from_lean([&](auto& s) { s.graded = true, s.fine = 0.125 * h, s.coarse = h, s.seed = 2027; })}},
             from_lean([&](auto& s) { s.graded = true, s.fine = 0.125 * h, s.coarse = h; }), "seed 2026");
  // The time step on the graded grid of 5 cm fine cells, at fixed F_N: separates what the
  // graded sequence's finer cells buy from what their smaller automatic dt buys.
  if (wants("graded_dt") && !o.quick) {
    auto at = [&](double f) {
      return from_lean([&](auto& s) {
        s.graded = true, s.fine = 0.5 * h, s.coarse = h, s.time_step = f * 2e-5, s.emitted = f * lean.emitted;
      });
    };
    gas_dial(o, "graded_dt", "time step on the graded 5 cm grid at fixed F_N",
             {{2e-5, from_lean([&](auto& s) { s.graded = true, s.fine = 0.5 * h, s.coarse = h; })}, {1e-5, at(0.5)}},
             at(0.25), "dt = 5e-6 s");
  }
  // Time step at a fixed F_N (the emission per step scales with dt): reference the smallest
  // (quick: 1e-5 s).
  if (wants("dt")) {
    const double dt0 = 2e-5;
    auto at = [&](double f) {
      return from_lean([&](auto& s) { s.time_step = f * dt0, s.emitted = f * lean.emitted; });
    };
    std::vector<GasSetting> g{{dt0, lean}};
    if (!o.quick)
      for (double f : {0.5, 0.25}) g.push_back({f * dt0, at(f)});
    gas_dial(o, "dt", "time step at fixed F_N", g, at(o.quick ? 0.5 : 0.125),
             o.quick ? "dt = 1e-5 s" : "dt = 2.5e-6 s");
  }
  // Equilibrium limit: reference the largest run (100: 9x the CPU of 10; pure NTC is out of
  // reach, docs/accuracy-cost.md).
  if (wants("limit")) {
    std::vector<GasSetting> g{{3, from_lean([&](auto& s) { s.limit = 3; })}, {10, lean}};
    if (!o.quick) g.push_back({30, from_lean([&](auto& s) { s.limit = 30; })});
    gas_dial(o, "limit", "equilibrium limit (candidate pairs per molecule per step)", g,
             from_lean([&](auto& s) { s.limit = o.quick ? 30 : 100; }), o.quick ? "limit 30" : "limit 100");
  }
  // Radial weighting on/off (off fills the far field with molecules).
  if (wants("weighting"))
    gas_dial(o, "weighting", "radial weighting off (0) / on (1)",
             {{0, from_lean([&](auto& s) { s.radial_weighting = false; })}}, lean, "radial weighting on");
  // VHS vs VSS: H2O's set has alpha = 1 (species.hpp), so VSS is VHS with other random draws.
  if (wants("vss"))
    gas_dial(o, "vss", "VSS (alpha = 1 for H2O) vs VHS", {{1, from_lean([](auto& s) { s.vss = true; })}}, lean, "VHS");
  // The lean base at 1 and 2 threads.
  if (wants("threads") && time_two_threads) gas_dial(o, "threads", "1 vs 2 threads", {{1, lean}}, lean, "itself", 0);
}

// Not written yet: the coupling family (closed forms vs tables, sub-cycles, frozen vs live
// gas, parcel weight) adds its own function here and a line in main. The ejecta study is
// `ejecta_environment --accuracy-cost`.
}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they come (the runs are long)
  Options o;
  example::Cli cli("accuracy_cost",
                   "What accuracy costs in time: each dial of the grain (DEM) and gas (DSMC plume) simulations turned "
                   "from coarse to fine, its error against the finest setting or a closed form, and its wall time "
                   "at 1 and 2 threads (docs/accuracy-cost.md).");
  cli.flag("--quick", o.quick, "smaller problems, no cache, no 2-thread timings (a minute or two; the test suite)");
  cli.choice("--only", o.only, {"grain", "gas", "coupling", "all"}, "the dial family to run");
  cli.path("--out", o.out, "directory of the CSV and PNG files and of the gas runs' cache");
  cli.flag("--one-thread", o.one_thread, "skip the 2-thread timing runs (a later run fills them into the cache)");
  cli.choice("--dial", o.gas_dial,
             {"cells", "graded", "fn", "graded_lean", "graded_finest", "graded_finest_dt", "graded_core",
              "graded_where", "graded_dt", "seed", "dt", "limit", "weighting", "vss", "threads", "all"},
             "one gas dial only (graded_finest and graded_finest_dt run only when named)");
  cli.footer("Exit 0, 1 when a check of the run fails, 2 on bad arguments.");
  cli.parse(argc, argv);
  std::filesystem::create_directories(o.out);
  time_two_threads = !o.quick;
  const std::vector<std::pair<std::string, std::function<void(const Options&)>>> families = {
      {"grain", grain_dials},
      {"gas", gas_dials},
      {"coupling",
       [](const Options&) {
         std::printf(
             "== coupling dials: measured by examples/gas_grain_relaxation and benchmarks/bench_scene_stages "
             "(docs/accuracy-cost.md, \"Coupling dials\" and \"Scene\") ==\n");
       }},
  };
  bool ran = false;
  for (const auto& [name, run] : families)
    if (o.only == "all" || o.only == name) run(o), ran = true;
  if (!ran) {
    std::fprintf(stderr, "accuracy_cost: unknown family '%s' (grain, gas, coupling, all)\n", o.only.c_str());
    return 2;
  }
  for (const auto& f : failures) std::fprintf(stderr, "accuracy_cost: check failed: %s\n", f.c_str());
  return failures.empty() ? 0 : 1;
}
