// DSMC relaxation in a box: water vapour (the plume gas) starts with all its energy in
// translation, far out of equilibrium, and relaxes by Larsen-Borgnakke collisions. The
// program writes the temperatures against time to gas_relaxation.csv, the final cell
// fields to gas_relaxation.vtk (ParaView), a PNG plot if gnuplot is installed, and a
// summary with the sampled collision rate against Bird's closed form.
//
// Usage: gas_relaxation   (no options; --help says so)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <regolith/gas.hpp>
#include <regolith/io.hpp>

#include "../common/cli.hpp"

int main(int argc, char** argv) {
  example::Cli cli("gas_relaxation",
                   "DSMC relaxation of water vapour in a periodic 4 mm box (1e21 m^-3, 1500 K, internal energy 0) by "
                   "Larsen-Borgnakke collisions; writes gas_relaxation.csv, gas_relaxation.vtk and "
                   "gas_relaxation.png and compares the sampled collision rate with Bird's eq. 4.64.");
  cli.parse(argc, argv);
  using namespace regolith;
  using namespace regolith::gas;
  const Mixture gas(species("H2O"));   // derived VHS set (docs/physics-notes.md C)
  const double n = 1e21, t0 = 1500.0;  // m^-3, K
  CartesianGrid3 grid(Vec3::Zero(), Vec3(4e-3, 4e-3, 4e-3), {10, 10, 10});
  const double weight = n * grid.bounds().volume() / 50000.0;  // 50 molecules per cell
  const double nu = vhs_collision_frequency(gas[0], n, t0);
  Dsmc sim(grid, gas, Vhs(gas), LarsenBorgnakke(gas), DsmcSettings{0.2 / nu, weight, 2026},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(
      GasState{.number_density = n, .temperature = t0, .rotational_temperature = 0.0, .vibrational_temperature = 0.0});

  io::CsvWriter csv("gas_relaxation.csv", {"time_s", "collisions_per_molecule", "t_tr", "t_rot", "t_vib", "t"});
  const int steps = 1000;
  Progress progress(steps, "relaxing", "steps");
  double collisions = 0;
  for (int s = 0; s <= steps; ++s) {
    if (s % 10 == 0) {
      const CellFields f = sim.domain_fields();
      csv.row({sim.time(), collisions, f.t_tr, f.t_rot, std::isfinite(f.t_vib) ? f.t_vib : 0.0, f.temperature});
    }
    if (s == steps - 500) sim.start_sampling(50);
    if (s == steps) break;
    sim.step();
    collisions += 2.0 * static_cast<double>(sim.last_collisions()) / static_cast<double>(sim.store().size());
    progress.update(s + 1);
  }
  progress.finish();

  // Time-averaged cell fields of the last 500 steps.
  const Sampler& sampler = sim.sampler();
  std::vector<double> density, t_tr, t_rot, rate;
  double rate_mean = 0, t_mean = 0, n_mean = 0;
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) {
    const CellFields f = sampler.mean(c);
    density.push_back(f.number_density);
    t_tr.push_back(f.t_tr);
    t_rot.push_back(f.t_rot);
    rate.push_back(f.collision_rate);
    rate_mean += f.collision_rate / sim.cell_count();
    t_mean += f.t_tr / sim.cell_count();
    n_mean += f.number_density / sim.cell_count();
  }
  io::write_vtk_uniform_cells("gas_relaxation.vtk", {10, 10, 10}, Vec3::Zero(), grid.spacing(),
                              io::VtkFields{}
                                  .scalar("number_density", density)
                                  .scalar("t_tr", t_tr)
                                  .scalar("t_rot", t_rot)
                                  .scalar("collision_rate", rate));
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    const int rc = std::system(
        "gnuplot -e \"set terminal pngcairo size 800,500 noenhanced; set output 'gas_relaxation.png'; set datafile "
        "separator ',';"
        " set key autotitle columnhead; set xlabel 'collisions per molecule'; set ylabel 'temperature [K]';"
        " plot 'gas_relaxation.csv' using 2:3 with lines, '' using 2:4 with lines, '' using 2:5 with lines,"
        " '' using 2:6 with lines\" 2>/dev/null");
    if (rc == 0) std::printf("wrote gas_relaxation.png\n");
  }
  const CellFields f = sim.domain_fields();
  std::printf("H2O box, %lld molecules, %.1f collisions per molecule\n", static_cast<long long>(sim.store().size()),
              collisions);
  std::printf("final T_tr = %.1f K, T_rot = %.1f K, T_vib = %.1f K, T = %.1f K (start: T_tr = %.0f K, internal 0)\n",
              f.t_tr, f.t_rot, f.t_vib, f.temperature, t0);
  std::printf("sampled collision rate %.4e /(m^3 s), Bird 4.64 at the sampled n, T: %.4e (ratio %.4f)\n", rate_mean,
              vhs_collision_rate_per_volume(gas[0], n_mean, t_mean),
              rate_mean / vhs_collision_rate_per_volume(gas[0], n_mean, t_mean));
  std::printf("wrote gas_relaxation.csv, gas_relaxation.vtk\n");
}
