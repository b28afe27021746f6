// The zero-dimensional verification of the two-way gas-grain coupling
// (Bajpai et al. 2024, section II D, Fig. 4; docs/physics-notes.md B): one 1 um grain in a
// periodic 10 um box of N2, gas at 2000 m/s and 1000 K, grain at (500, 500) m/s and 200 K,
// relaxing towards a common velocity and temperature through the free-molecular drag and
// heat of eqs. 18-22 (as corrected in docs/physics-notes.md A). The gas is a live DSMC (10 000
// simulated molecules, NTC collisions, Larsen-Borgnakke rotation, vibration frozen), the
// grain a live DEM grain, coupled by coupling::Coupler (TwoWay with heat): each step kicks the
// grain with the drag and heat of the cell's instantaneous moments and gives the gas the
// exact back-reaction (coupling/cell_source.hpp, reference eqs. 8-13). The histories are compared with the two-phase
// ODEs (eqs. 14-17) integrated by Boost.Odeint (coupling/two_phase_relaxation.hpp).
//
// Writes gas_grain_relaxation.csv (DSMC and ODE columns), gas_grain_relaxation.png (gnuplot)
// and prints the largest deviation of each quantity as a percentage of its total change.
// Exit code 0 when every quantity stays within 2 % of its change at every output time, 1
// when not (the ctest entry runs --quick), 2 on bad arguments, 3 if the run fails.
//
//   gas_grain_relaxation            the reference parameters (1e7 steps of 2e-9 s: ~1 h CPU)
//   gas_grain_relaxation --quick    500 molecules, dt 1e-7 s, to 20 ms (seconds)
//   options: --molecules N --dt s --end s --every s --seed n --out prefix --sub-steps n
//            --kick-every n --table (--help lists each with its unit, default and range)
//
// The gas temperature compared with the ODE is the overall one, (3 T_tr + zeta T_rot)/(3 +
// zeta): the ODE's energy equation carries c_v = (3 + zeta)/2 k/m with zeta = 2, and the
// collisions conserve translational + rotational energy exactly, so this temperature
// changes only by the exchange with the grain. The translational temperature (what the
// grain's drag and heat read) fluctuates about it by sqrt(4/(15 N)) relatively; it is
// written too (gas_T_tr, gas_T_rot) and its measured scatter printed.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <regolith/coupling.hpp>
#include <regolith/gas.hpp>
#include <regolith/grain.hpp>
#include <regolith/io.hpp>
#include <span>
#include <string>
#include <vector>

#include "../common/cli.hpp"

namespace {

using namespace regolith;

struct Options {
  long long molecules = 10000;
  double dt = 2e-9;     // s
  double end = 20e-3;   // s
  double every = 1e-4;  // s between output rows
  std::uint64_t seed = 2026;
  std::string out = "gas_grain_relaxation";
  bool quick = false;
  int sub_steps = 1;   // DEM steps per gas step (the accuracy-cost dial)
  int kick_every = 1;  // kick before every n-th sub-step; 0: once per gas step
  bool table = false;  // TabulatedSphere instead of the closed forms
};

Options parse(int argc, char** argv) {
  Options o;
  example::Cli cli("gas_grain_relaxation",
                   "The 0D two-way gas-grain coupling check (reference section II D): one 1 um grain relaxing with a "
                   "periodic DSMC box of N2, against the two-phase ODEs.");
  cli.flag("--quick", o.quick, "500 molecules, dt 1e-7 s (seconds; a --molecules or --dt given wins)");
  cli.option("--molecules", o.molecules, "simulated gas molecules")
      .range(2, 1e8)
      .default_text("10000; 500 with --quick");
  cli.option("--dt", o.dt, "time step", "s").positive().default_text("2e-9; 1e-7 with --quick");
  cli.option("--end", o.end, "end time", "s").positive();
  cli.option("--every", o.every, "time between output rows", "s").positive();
  cli.option("--seed", o.seed, "random seed");
  cli.path("--out", o.out, "prefix of the output files (<out>.csv, <out>.png)");
  cli.option("--sub-steps", o.sub_steps, "DEM steps per gas step").range(1, 1 << 20);
  cli.option("--kick-every", o.kick_every, "kick before every n-th sub-step (0: once per gas step)").range(0, 1 << 20);
  cli.flag("--table", o.table, "tabulated sphere coefficients (TabulatedSphere) instead of the closed forms");
  cli.footer(
      "Exit 0 when every quantity stays within 2 % of its total change at every output time, 1 when not, 2 on bad "
      "arguments, 3 if the run fails.");
  cli.parse(argc, argv);
  if (o.quick) {
    if (!cli.given("--molecules")) o.molecules = 500;
    if (!cli.given("--dt")) o.dt = 1e-7;
  }
  return o;
}

struct Row {
  double time, grain_vx, grain_vy, grain_t, gas_ux, gas_uy, gas_t, gas_t_tr, gas_t_rot;
};

template <class Sphere>
int run(const Options& opt) {
  using namespace regolith::gas;
  namespace cp = regolith::coupling;
  const double kb = constants::boltzmann;
  // One cell of at most 1e4 molecules leaves nothing to share among threads (the gas sort
  // would still open a parallel region every step): one thread is faster, much faster on a
  // machine with oversubscribed cores, where woken threads wait for a core. Results do not depend on it.
  const ScopedThreads one_thread(1);

  // ---- the case (reference section II D) ----
  const Species n2 = species("N2");  // Bird's table: 46.5e-27 kg, d_ref 4.17e-10 m, omega 0.74
  const double length = 10e-6, volume = length * length * length;    // periodic box [m], [m^3]
  const double n_gas = 8e21, n_grain = 1e10;                         // [1/m^3]
  const double t_gas = 1000.0, t_grain = 200.0;                      // [K]
  const Vec3 u_gas(2000.0, 0.0, 0.0), v_grain(500.0, 500.0, 0.0);    // [m/s]
  const double radius = 0.5e-6, grain_mass = 9.95e-16, c_p = 840.0;  // [m], [kg], [J/(kg K)]
  const double zeta = n2.rotational_dof;                             // rotation excited, vibration frozen
  const double parcel = n_grain * volume;  // real grains the one simulated grain stands for (1e-5)

  // ---- gas: one periodic cell (the box is 1/20 of the mean free path, 0.22 mm, across) ----
  const Mixture gas(n2);
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(length), {1, 1, 1});
  const double weight = n_gas * volume / static_cast<double>(opt.molecules);
  Dsmc sim(grid, gas, Vhs(gas), LarsenBorgnakke(gas, /*vibration=*/false), DsmcSettings{opt.dt, weight, opt.seed},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n_gas, .temperature = t_gas, .drift = u_gas}, LoadOptions{.exact_moments = true});
  {  // exact start for rotation too: scale the sampled rotational energies to T_rot = t_gas
    auto& st = sim.store();
    double e_rot = 0;
    for (Index i = 0; i < st.size(); ++i) e_rot += st.rotational_energy_of(i);
    const double scale = 0.5 * zeta * static_cast<double>(st.size()) * kb * t_gas / e_rot;
    for (Index i = 0; i < st.size(); ++i) *st.rotational_energy(i) *= scale;
  }
  const double molecules = static_cast<double>(sim.store().size());

  // ---- grain: one DEM grain, no contacts, in the same periodic box ----
  grain::Material material;
  material.density = grain_mass / (4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
  material.specific_heat = c_p;
  grain::DemSettings dem_settings;
  dem_settings.time_step = opt.dt;
  dem_settings.domain = grain::Domain{Vec3::Zero(), Vec3::Constant(length), {true, true, true}};
  grain::Dem<grain::NoContact> dem({material}, dem_settings);
  dem.insert(grain::GrainInit{
      .position = Vec3::Constant(0.5 * length), .velocity = v_grain, .radius = radius, .temperature = t_grain});
  // ---- the coupled step (coupling/coupler.hpp): the grain reads the cell's instantaneous
  // moments (DsmcView), is kicked with the drag and heat for dt (one DEM sub-step: NoContact
  // sets no stability bound below dt), the kick goes into the cell's CellSource (parcel
  // weight W) and the gas takes its exact back-reaction; then the gas steps ----
  const double m_p = dem.grains().mass(0);
  cp::Coupler coupled(
      sim, dem,
      cp::TwoWay<cp::WithHeat, Sphere>{
          .settings = {.parcel_weight = parcel, .sub_steps = opt.sub_steps, .kick_every = opt.kick_every}});
  const DsmcView view(sim);
  // Momentum and energy of gas + grain parcel (real quantities): the exchange conserves them
  // to round-off, the collisions too.
  auto totals = [&]() {
    const GasTotals g = sim.totals();
    const Vec3 vp = dem.grains().velocity(0);
    const Vec3 p = weight * g.momentum + parcel * m_p * vp;
    const double e = weight * (g.kinetic_energy + g.rotational_energy) +
                     parcel * m_p * (0.5 * vp.squaredNorm() + c_p * dem.grains().temperature(0));
    return std::pair{p, e};
  };
  const auto [p_start, e_start] = totals();

  auto sample = [&]() {
    const CellMoments m = sim.cell_moments(0);
    const CellState s = view.state(0);
    const double t_rot = 2.0 * m.e_rot / (zeta * m.count * kb);
    return Row{sim.time(),
               dem.grains().velocity(0).x(),
               dem.grains().velocity(0).y(),
               dem.grains().temperature(0),
               s.velocity.x(),
               s.velocity.y(),
               (3.0 * s.temperature + zeta * t_rot) / (3.0 + zeta),
               s.temperature,
               t_rot};
  };

  // ---- the ODE reference at the output times (cheap: computed first, so that the CSV
  // can be written row by row as the long run goes) ----
  const auto steps_per_row = std::max<long long>(1, std::llround(opt.every / opt.dt));
  const long long rows = std::max<long long>(1, std::llround(opt.end / (opt.dt * static_cast<double>(steps_per_row))));
  const long long steps = rows * steps_per_row;
  const cp::TwoPhaseCell cell{.gas_number_density = n_gas,
                              .molecular_mass = n2.mass,
                              .internal_dof = zeta,
                              .grain_number_density = n_grain,
                              .grain_radius = radius,
                              .grain_mass = grain_mass,
                              .grain_specific_heat = c_p};
  const cp::TwoPhaseState start{.time = 0.0,
                                .gas_velocity = u_gas,
                                .gas_temperature = t_gas,
                                .grain_velocity = v_grain,
                                .grain_temperature = t_grain};
  std::vector<double> times;
  for (long long r = 1; r <= rows; ++r) times.push_back(static_cast<double>(r * steps_per_row) * opt.dt);
  std::vector<cp::TwoPhaseState> ode = cp::relax_two_phase(cell, start, times);
  ode.insert(ode.begin(), start);

  // ---- run, each row written (and flushed) as it is reached ----
  const std::string csv_path = opt.out + ".csv";
  std::FILE* csv = std::fopen(csv_path.c_str(), "w");
  if (csv == nullptr) throw invalid_argument("cannot open '" + csv_path + "' for writing");
  std::fprintf(csv,
               "time,grain_vx,grain_vy,grain_T,gas_ux,gas_uy,gas_T,ode_grain_vx,ode_grain_vy,ode_grain_T,ode_gas_ux,"
               "ode_gas_uy,ode_gas_T,gas_T_tr,gas_T_rot\n");
  std::vector<Row> dsmc;
  dsmc.reserve(static_cast<std::size_t>(rows + 1));
  auto record = [&]() {
    dsmc.push_back(sample());
    const Row& d = dsmc.back();
    const cp::TwoPhaseState& o = ode[dsmc.size() - 1];
    std::fprintf(csv, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                 d.time, d.grain_vx, d.grain_vy, d.grain_t, d.gas_ux, d.gas_uy, d.gas_t, o.grain_velocity.x(),
                 o.grain_velocity.y(), o.grain_temperature, o.gas_velocity.x(), o.gas_velocity.y(), o.gas_temperature,
                 d.gas_t_tr, d.gas_t_rot);
    std::fflush(csv);
  };
  record();
  std::printf(
      "gas_grain_relaxation: N2 %.0f molecules (F_N = %.4g), one grain (W = %.3g), dt = %.3g s, %lld steps to %.3g "
      "s%s\n",
      molecules, weight, parcel, opt.dt, steps, static_cast<double>(steps) * opt.dt, opt.quick ? " (--quick)" : "");
  std::fflush(stdout);
  Progress progress(static_cast<double>(steps), "gas_grain_relaxation", "steps");
  for (long long r = 0; r < rows; ++r) {
    coupled.run(steps_per_row);
    record();
    progress.update(static_cast<double>((r + 1) * steps_per_row));
  }
  progress.finish();
  const double run_seconds = progress.elapsed_seconds();
  const auto [p_end, e_end] = totals();
  std::fclose(csv);

  // ---- the comparison: largest |DSMC - ODE| over the output times, as % of the ODE's
  // total change of the quantity over the run ----
  struct Quantity {
    const char* name;
    double (*dsmc)(const Row&);
    double (*ode)(const cp::TwoPhaseState&);
  };
  const Quantity qs[] = {
      {"grain_vx", [](const Row& r) { return r.grain_vx; },
       [](const cp::TwoPhaseState& s) { return s.grain_velocity.x(); }},
      {"grain_vy", [](const Row& r) { return r.grain_vy; },
       [](const cp::TwoPhaseState& s) { return s.grain_velocity.y(); }},
      {"grain_T", [](const Row& r) { return r.grain_t; },
       [](const cp::TwoPhaseState& s) { return s.grain_temperature; }},
      {"gas_ux", [](const Row& r) { return r.gas_ux; }, [](const cp::TwoPhaseState& s) { return s.gas_velocity.x(); }},
      {"gas_uy", [](const Row& r) { return r.gas_uy; }, [](const cp::TwoPhaseState& s) { return s.gas_velocity.y(); }},
      {"gas_T", [](const Row& r) { return r.gas_t; }, [](const cp::TwoPhaseState& s) { return s.gas_temperature; }},
  };
  constexpr double limit = 2.0;  // % of each quantity's total change (docs/coupling.md, "Criterion")
  bool pass = true;
  std::array<double, 6> changes{};
  std::printf("%-9s %12s %12s %12s %10s %9s\n", "quantity", "start", "end (ODE)", "change", "max |dev|", "% change");
  for (std::size_t k = 0; k < 6; ++k) {
    const Quantity& q = qs[k];
    const double change = changes[k] = std::abs(q.ode(ode.back()) - q.ode(ode.front()));
    double worst = 0;
    for (std::size_t i = 0; i < dsmc.size(); ++i) worst = std::max(worst, std::abs(q.dsmc(dsmc[i]) - q.ode(ode[i])));
    const double pct = 100.0 * worst / change;
    pass = pass && pct <= limit;
    std::printf("%-9s %12.4f %12.4f %12.4f %10.4f %8.3f%%%s\n", q.name, q.ode(ode.front()), q.ode(ode.back()), change,
                worst, pct, pct <= limit ? "" : "  > 2 %");
  }
  // Scatter of the translational temperature about the overall one (independent samples:
  // rows are many collision times apart), against sqrt(4/(15 N)) T of an equilibrium gas.
  double s2 = 0;
  for (std::size_t i = 1; i < dsmc.size(); ++i) s2 += std::pow(dsmc[i].gas_t_tr - dsmc[i].gas_t, 2);
  const double sigma_tr = std::sqrt(s2 / static_cast<double>(dsmc.size() - 1));
  const double sigma_theory = std::sqrt(4.0 / (15.0 * molecules)) * dsmc.back().gas_t;
  std::printf("T_tr - T (tr + rot): rms %.3f K over %zu rows (equilibrium sqrt(4/(15 N)) T = %.3f K)\n", sigma_tr,
              dsmc.size() - 1, sigma_theory);
  const auto& ledger = coupled.ledger();
  std::printf(
      "conservation (gas + grain parcel): momentum drift %.2e of |P|, energy drift %.2e of E; %llu kicks, %llu "
      "outside the gas\n",
      (p_end - p_start).norm() / p_start.norm(), std::abs(e_end - e_start) / e_start,
      static_cast<unsigned long long>(ledger.kicks), static_cast<unsigned long long>(ledger.outside));
  pass = pass && ledger.outside == 0;
  std::printf("run time %.1f s (%.2f us per coupled step, %lld steps)\n", run_seconds,
              1e6 * run_seconds / static_cast<double>(steps), steps);

  // ---- plot: the histories, and every deviation as % of its change ----
  const std::string png = opt.out + ".png";
  const std::string f = "'" + csv_path + "'", t = "($1*1e3)";
  auto col = [&](int c) { return "using " + t + ":" + std::to_string(c); };
  const std::string dsmc_style = " with points pt 7 ps 0.5", ode_style = " with lines lw 2";
  std::string dev = "plot ";
  for (std::size_t k = 0; k < 6; ++k) {
    char e[160];
    std::snprintf(e, sizeof e, "using %s:(100*($%zu-$%zu)/%.17g) with lines title '%s'%s", t.c_str(), k + 2, k + 8,
                  changes[k], qs[k].name, k < 5 ? ", '' " : "\n");
    dev += (k == 0 ? f + " " : std::string()) + e;
  }
  const bool plotted = io::run_gnuplot(
      opt.out + ".gp",
      "set terminal pngcairo size 1500,850 noenhanced\nset output '" + png +
          "'\nset datafile separator ','\nset key autotitle columnhead\nset multiplot layout 2,3 title "
          "'0D gas-grain relaxation (reference II D): DSMC-DEM (points), ODE (lines)'\nset xlabel 'time [ms]'\n"
          "set ylabel 'm/s'\nset title 'grain velocity'\nplot " +
          f + " " + col(2) + dsmc_style + " title 'vx', '' " + col(3) + dsmc_style + " title 'vy', '' " + col(8) +
          ode_style + " title 'ODE vx', '' " + col(9) + ode_style + " title 'ODE vy'\n" +
          "set ylabel 'K'\nset title 'grain temperature'\nplot " + f + " " + col(4) + dsmc_style + " title 'T', '' " +
          col(10) + ode_style + " title 'ODE T'\n" +
          "set ylabel '% of the total change'\nset title 'DSMC-DEM minus ODE (limit 2 %)'\nset yrange [-2:2]\n" + dev +
          "set autoscale y\n" + "set ylabel 'm/s'\nset title 'gas velocity x'\nplot " + f + " " + col(5) + dsmc_style +
          " title 'ux', '' " + col(11) + ode_style + " title 'ODE ux'\n" + "set title 'gas velocity y'\nplot " + f +
          " " + col(6) + dsmc_style + " title 'uy', '' " + col(12) + ode_style + " title 'ODE uy'\n" +
          "set ylabel 'K'\nset title 'gas temperature'\nplot " + f + " " + col(14) +
          " with points pt 7 ps 0.3 lc rgb 'gray' title 'T_tr (noisy)', '' " + col(7) + dsmc_style +
          " title 'T (tr + rot)', '' " + col(13) + ode_style + " title 'ODE T'\nunset multiplot\n");
  std::printf("wrote %s%s\n", csv_path.c_str(), plotted ? (", " + png).c_str() : " (gnuplot not found: no PNG)");
  std::printf("%s: every quantity within %.0f %% of its total change at every output time\n", pass ? "PASS" : "FAIL",
              limit);
  return pass ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);  // exits 2 on a bad argument
  try {
    return opt.table ? run<coupling::TabulatedSphere>(opt) : run<coupling::FreeMolecularSphere>(opt);
  } catch (const std::exception& e) {  // e.g. a regolith::numerical_error of the run
    std::fprintf(stderr, "%s\n", e.what());
    return 3;
  }
}
