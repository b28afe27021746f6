// Writes the grain trajectories of scene::TrajectoryRecorder (meridian plane and 3D, polylines
// with per-line and per-point fields) and a manifest of what each file must hold, for
// tests/io/vtk_readback.py, which reads them with VTK's own legacy reader.
// Usage: grain_statistics_vtk_samples <directory>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regolith/grain/grains.hpp>
#include <regolith/scene/grain_statistics.hpp>
#include <string>
#include <vector>

using namespace regolith;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: grain_statistics_vtk_samples <directory>\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  // Five grains leaving the axis region at different speeds, sizes and azimuths; every other
  // id followed (0, 2, 4), a point every 2nd of 9 observations (5 points per line), id 2
  // removed after the 6th observation (3 points).
  grain::Grains g;
  for (int k = 0; k < 5; ++k) {
    const double phi = 1.1 * k, vr = 20.0 + 15.0 * k, vx = 2.0 + k;
    g.add({.position = Vec3(0.05, 0.5 * std::cos(phi), 0.5 * std::sin(phi)),
           .velocity = Vec3(vx, vr * std::cos(phi), vr * std::sin(phi)),
           .radius = 1e-4 * (1 + k),
           .temperature = 200.0 + 10.0 * k},
          3100.0);
  }
  scene::TrajectoryRecorder rec({.id_stride = 2, .every = 2});
  const double dt = 0.01;
  for (int obs = 0; obs < 9; ++obs) {
    rec.observe(g, obs * dt);
    for (Index i = 0; i < g.size(); ++i) {
      g.set_position(i, g.position(i) + dt * g.velocity(i));
      g.temperature(i) += 1.5;
    }
    if (obs == 5) {
      std::vector<Index> keep;
      for (Index i = 0; i < g.size(); ++i)
        if (g.id(i) != 2) keep.push_back(i);
      g.permute(keep);
    }
  }
  rec.write_vtk((dir / "trajectories_meridian.vtk").string(), (dir / "trajectories_3d.vtk").string());

  std::ofstream m(dir / "manifest.txt");
  m.precision(17);
  long points = 0, lines = 0;
  std::vector<double> id, diameter, time, speed, temperature;
  for (const auto& l : rec.lines()) {
    if (l.points.empty()) continue;
    ++lines;
    id.push_back(static_cast<double>(l.id));
    diameter.push_back(l.diameter);
    for (const auto& p : l.points) {
      ++points;
      time.push_back(p.time);
      speed.push_back(p.velocity.norm());
      temperature.push_back(p.temperature);
    }
  }
  auto array = [&](const char* name, const char* where, const std::vector<double>& v) {
    m << "array " << name << ' ' << where << " 1";
    for (const double x : v) m << ' ' << x;
    m << '\n';
  };
  for (const char* name : {"trajectories_meridian.vtk", "trajectories_3d.vtk"}) {
    m << "file " << name << ' ' << points << ' ' << lines << '\n';
    array("id", "cell", id);
    array("diameter_m", "cell", diameter);
    array("time_s", "point", time);
    array("speed_m_s", "point", speed);
    array("temperature_K", "point", temperature);
  }
  return (points == 13 && lines == 3) ? 0 : 1;  // 5 + 3 + 5 points
}
