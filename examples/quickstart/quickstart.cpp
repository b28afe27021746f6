// Quickstart: the core and io layers in a minute. Samples Maxwellian molecules of water
// vapour at the plume's nozzle-exit temperature, checks their kinetic temperature,
// tabulates the Maxwell speed distribution, and writes a CSV histogram and a VTK
// point cloud you can open in ParaView, and a PNG plot of the histogram (gnuplot).
//
// Usage: quickstart   (no options; --help says so)
#include <cmath>
#include <cstdio>
#include <numbers>
#include <regolith/core.hpp>
#include <regolith/io.hpp>
#include <vector>

#include "../common/cli.hpp"

int main(int argc, char** argv) {
  example::Cli cli("quickstart",
                   "Samples 200 000 Maxwellian H2O molecules at the plume's exit state (553 K, 2779 m/s), checks "
                   "their kinetic temperature and writes quickstart_speeds.csv, quickstart_molecules.vtk and "
                   "quickstart_speeds.png. Exit 0 when the temperature is within 5 sigma of 553 K.");
  cli.parse(argc, argv);
  using namespace regolith;
  const double temperature = 553.0;     // K, mean nozzle-exit temperature (plume-surface reference)
  const double mass = 29.9e-27;         // kg, H2O
  const Vec3 drift(0.0, 0.0, -2779.0);  // m/s, axial exit velocity
  const int n = 200000;

  Array3X velocity(3, n), position(3, n);
  Progress progress(n, "sampling", "molecules");
  double c2 = 0;
  for (int i = 0; i < n; ++i) {
    Rng rng(2026, 0, static_cast<std::uint32_t>(i));  // one stream per molecule: order-free
    velocity.col(i) = rng.maxwellian(temperature, mass, drift);
    position.col(i) = Vec3(rng.uniform(-0.81, 0.81), rng.uniform(-0.81, 0.81), rng.uniform(0.0, 0.1));
    c2 += (velocity.col(i).matrix() - drift).squaredNorm();
    if (i % 1000 == 0) progress.update(i);
  }
  progress.update(n);
  progress.finish();
  const double t_kin = mass * c2 / n / (3 * constants::boltzmann);

  // Maxwell speed distribution (thermal speeds) tabulated, then compared with the sample.
  const double a = std::sqrt(constants::boltzmann * temperature / mass);
  auto maxwell_pdf = [a](double c) {
    return std::sqrt(2.0 / std::numbers::pi) * c * c / (a * a * a) * std::exp(-c * c / (2 * a * a));
  };
  const Table1D table(maxwell_pdf, 0.0, 6 * a, 64, Interpolation::cubic);
  const auto err = table.max_error(maxwell_pdf);

  const int bins = 60;
  const double width = 6 * a / bins;
  std::vector<double> hist(bins, 0.0);
  for (int i = 0; i < n; ++i) {
    const double c = (velocity.col(i).matrix() - drift).norm();
    if (c < 6 * a) hist[static_cast<int>(c / width)] += 1.0 / (n * width);
  }
  {  // closed (flushed) before gnuplot reads it
    io::CsvWriter csv("quickstart_speeds.csv", {"speed_m_s", "sampled_pdf_s_m", "maxwell_pdf_s_m"});
    for (int b = 0; b < bins; ++b) {
      const double c = (b + 0.5) * width;
      csv.row({c, hist[b], table(c)});
    }
  }
  const int shown = 2000;
  io::write_vtk_points("quickstart_molecules.vtk", position.leftCols(shown),
                       io::VtkFields{}.vector("velocity", velocity.leftCols(shown)), "quickstart molecules");

  const bool plotted = io::run_gnuplot("quickstart_speeds.gp",
                                       "set terminal pngcairo size 800,500\n"
                                       "set output 'quickstart_speeds.png'\n"
                                       "set datafile separator ','\n"
                                       "set key autotitle columnhead\n"
                                       "set xlabel 'thermal speed [m/s]'\nset ylabel 'pdf [s/m]'\n"
                                       "plot 'quickstart_speeds.csv' using 1:2 with points pt 7 title 'sampled', "
                                       "'' using 1:3 with lines lw 2 title 'Maxwell (table)'\n");

  std::printf("regolith %s quickstart\n", version_string);
  std::printf("  molecules sampled        : %d (H2O at %.0f K, drifting %.0f m/s)\n", n, temperature, -drift.z());
  std::printf("  kinetic temperature      : %.2f K (expected %.0f K, 1 sigma %.2f K)\n", t_kin, temperature,
              temperature * std::sqrt(2.0 / (3.0 * n)));
  std::printf("  Maxwell table (64 pts)   : max abs error %.2e s/m at %.0f m/s\n", err.max_abs, err.at_x);
  std::printf("  lunar escape speed       : %.2f m/s, surface gravity %.4f m/s^2\n", lunar::escape_speed(),
              lunar::surface_gravity());
  std::printf("  wrote quickstart_speeds.csv and quickstart_molecules.vtk (%d molecules)\n", shown);
  std::printf("  %s\n",
              plotted ? "wrote quickstart_speeds.png" : "gnuplot not found: quickstart_speeds.gp written, no PNG");
  return std::abs(t_kin / temperature - 1) < 5 * std::sqrt(2.0 / (3.0 * n)) ? 0 : 1;
}
