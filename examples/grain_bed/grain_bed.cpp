// A bed of lunar regolith grains (Table II of Bajpai et al. 2024) settles on the
// ground under lunar gravity; then the top layer is kicked up at 45 degrees, as eroded
// grains are, and the grains crossing an outlet plane 2 cm up are handed over (what the
// ejecta ballistics would receive). Writes grain_bed.vtk (ParaView) and
// grain_bed_departures.csv, and prints a summary.
//
// Usage: grain_bed   (no options; --help says so)
#include <cstdio>
#include <numbers>
#include <regolith/grain.hpp>
#include <regolith/io.hpp>

#include "../common/cli.hpp"

using namespace regolith;
using namespace regolith::grain;

int main(int argc, char** argv) {
  example::Cli cli("grain_bed",
                   "1600 lunar regolith grains (0.8-1.0 mm) settle for 0.04 s under lunar gravity; the top layer is "
                   "kicked at 1.5 m/s, 45 degrees, and the grains crossing an outlet 2 cm up are handed over. Writes "
                   "grain_bed.vtk and grain_bed_departures.csv.");
  cli.parse(argc, argv);
  const Material regolith_grain = Material::lunar_regolith();  // 2700 kg/m^3, k = 8000 N/m, e = 0.8, mu = 0.2
  DemSettings s;
  s.domain = {Vec3(0, 0, 0), Vec3(0.02, 0.02, 0.03), {true, true, false}};
  s.time_step = plume_surface_time_step(0.8e-3);  // the reference's rule for the smallest grain
  s.skin = 0.1e-3;
  Dem<LinearSpringDashpot, VelocityVerlet, Gravity> sim({regolith_grain}, s);
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ(), 0, "ground"));
  const int outlet = sim.add_wall(Wall::outlet(Vec3(0, 0, 0.02), -Vec3::UnitZ(), "outlet"));

  // 1600 grains of 0.8-1.0 mm diameter in touching layers
  std::uint32_t k = 0;
  for (int iz = 0; iz < 4; ++iz)
    for (int iy = 0; iy < 20; ++iy)
      for (int ix = 0; ix < 20; ++ix, ++k) {
        Rng rng(42, 0, k);
        sim.insert({.position = Vec3(1e-3 * (ix + 0.5), 1e-3 * (iy + 0.5), 0.5e-3 + 1.0e-3 * iz),
                    .velocity = 0.001 * rng.isotropic(),
                    .radius = rng.uniform(0.4e-3, 0.5e-3)});
      }
  std::printf("grain_bed: %ld grains, dt = %.3g s (critical %.3g s)\n", static_cast<long>(sim.grains().size()),
              sim.time_step(), sim.critical_time_step());

  const long settle = static_cast<long>(0.04 / s.time_step), fly = static_cast<long>(0.03 / s.time_step);
  Progress progress(static_cast<double>(settle + fly), "grain_bed", "steps");
  for (long n = 0; n < settle; ++n) {
    sim.step();
    if (n % 1000 == 0) progress.update(static_cast<double>(n));
  }
  const double ke_settled = sim.kinetic_energy();

  // kick the grains of the top layer: 1.5 m/s at 45 degrees
  double z_top = 0.0;
  for (Index i = 0; i < sim.grains().size(); ++i) z_top = std::max(z_top, sim.grains().position(i).z());
  int kicked = 0;
  for (Index i = 0; i < sim.grains().size(); ++i)
    if (sim.grains().position(i).z() > z_top - 0.8e-3) {
      sim.grains().set_velocity(i, 1.5 * Vec3(std::numbers::sqrt2 / 2, 0, std::numbers::sqrt2 / 2));
      ++kicked;
    }
  for (long n = 0; n < fly; ++n) {
    sim.step();
    if (n % 1000 == 0) progress.update(static_cast<double>(settle + n));
  }
  progress.finish();

  const auto& g = sim.grains();
  std::vector<double> radius(static_cast<std::size_t>(g.size())), temperature(radius.size());
  for (Index i = 0; i < g.size(); ++i) radius[static_cast<std::size_t>(i)] = g.radius(i);
  io::write_vtk_points("grain_bed.vtk", g.positions(),
                       io::VtkFields{}.scalar("radius", radius).vector("velocity", g.velocities()),
                       "regolith grain bed");
  io::CsvWriter csv("grain_bed_departures.csv",
                    {"id", "time_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "radius_m"});
  for (const auto& d : sim.departures())
    csv.row({static_cast<double>(d.id), d.time, d.position.x(), d.position.y(), d.position.z(), d.velocity.x(),
             d.velocity.y(), d.velocity.z(), d.radius});

  std::printf("settled after %.3f s: kinetic energy %.3g J, %ld touching pairs\n", 0.04, ke_settled,
              static_cast<long>(sim.contact_count()));
  std::printf("kicked %d top grains at 1.5 m/s, 45 deg; %lld crossed the outlet at z = 2 cm\n", kicked,
              sim.outlet_count(outlet));
  std::printf("wrote grain_bed.vtk and grain_bed_departures.csv\n");
  return 0;
}
