// Writes one legacy VTK file of each kind io/vtk.hpp writes, and a manifest of what each
// must hold (point and cell counts, every array with all its values), for vtk_readback.py,
// which reads them with VTK's own reader. Usage: vtk_samples <directory>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regolith/io/vtk.hpp>
#include <regolith/io/vtk_xml.hpp>
#include <string>
#include <tuple>
#include <vector>

using namespace regolith;

namespace {
struct Manifest {
  std::ofstream out;
  explicit Manifest(const std::string& path) : out(path) { out.precision(17); }
  /// `tolerance`: the relative error allowed in every value (Float32 files: ~6e-8).
  void file(const std::string& name, long points, long cells, double tolerance = 1e-9) {
    out << "file " << name << ' ' << points << ' ' << cells << ' ' << tolerance << '\n';
  }
  void arrays(const char* where, const io::VtkFields& f) {
    for (const auto& [name, v] : f.scalars) {
      out << "array " << name << ' ' << where << " 1";
      for (double x : v) out << ' ' << x;
      out << '\n';
    }
    for (const auto& [name, v] : f.vectors) {
      out << "array " << name << ' ' << where << " 3";
      for (Index i = 0; i < v.cols(); ++i) out << ' ' << v(0, i) << ' ' << v(1, i) << ' ' << v(2, i);
      out << '\n';
    }
  }
};
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: vtk_samples <directory>\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  Manifest m((dir / "manifest.txt").string());

  {  // Cartesian cell fields (a 3D DSMC or grain grid): STRUCTURED_POINTS, x fastest
    const int nx = 4, ny = 3, nz = 2, n = nx * ny * nz;
    std::vector<double> density(n), temperature(n);
    Array3X velocity(3, n);
    for (int i = 0; i < n; ++i) {
      density[i] = 1e20 * (1 + i) / 7.0;
      temperature[i] = 300.0 + 12.5 * i;
      velocity.col(i) << 10.0 * i, -0.5 * i, std::sin(i);
    }
    const auto f =
        io::VtkFields{}.scalar("number_density", density).scalar("t_tr", temperature).vector("velocity", velocity);
    io::write_vtk_uniform_cells((dir / "cartesian_cells.vtk").string(), {nx, ny, nz}, Vec3(-1, 0, 0.5),
                                Vec3(0.1, 0.2, 0.3), f, "regolith test: Cartesian cells");
    m.file("cartesian_cells.vtk", (nx + 1) * (ny + 1) * (nz + 1), n);
    m.arrays("cell", f);
  }
  {  // Axisymmetric cell fields as the gas examples write them (r along x, axial along y, one
     // layer in z): RECTILINEAR_GRID with radially growing rings, empty cells written as 0
     // and marked by a molecule count of 0.
    const int nr = 5, nx = 3, n = nr * nx;
    std::vector<double> vr(nr + 1), vx(nx + 1), vz{0.0, 0.1};
    for (int j = 0; j <= nr; ++j) vr[j] = 0.5 * j * j;
    for (int i = 0; i <= nx; ++i) vx[i] = 0.25 * i;
    std::vector<double> molecules(n), density(n), t_tr(n);
    Array3X velocity(3, n);
    for (int k = 0; k < n; ++k) {
      const bool empty = k % 4 == 3;
      molecules[k] = empty ? 0.0 : 3.5 + k;
      density[k] = empty ? 0.0 : 1e18 * std::exp(-0.3 * k);
      t_tr[k] = empty ? 0.0 : 150.0 + k;
      velocity.col(k) = empty ? Vec3::Zero() : Vec3(20.0 * k, -2779.0 + k, 0.0);
    }
    const auto f = io::VtkFields{}
                       .scalar("molecules", molecules)
                       .scalar("number_density", density)
                       .vector("velocity", velocity)
                       .scalar("t_tr", t_tr);
    io::write_vtk_rectilinear_cells((dir / "axisymmetric_cells.vtk").string(), vr, vx, vz, f,
                                    "regolith test: axisymmetric cells");
    m.file("axisymmetric_cells.vtk", (nr + 1) * (nx + 1) * 2, n);
    m.arrays("cell", f);
  }
  {  // A particle cloud (grains, molecules): POLYDATA vertices with point data
    const int n = 7;
    Array3X p(3, n), v(3, n);
    std::vector<double> radius(n);
    for (int i = 0; i < n; ++i) {
      p.col(i) << 0.1 * i, std::cos(i), -0.2 * i;
      v.col(i) << i, 2.0 * i, -1e-3 * i;
      radius[i] = 1e-4 * (1 + i);
    }
    const auto f = io::VtkFields{}.scalar("radius", radius).vector("velocity", v);
    io::write_vtk_points((dir / "points.vtk").string(), p, f, "regolith test: points");
    m.file("points.vtk", n, n);
    m.arrays("point", f);
  }
  {  // Polylines (trajectories): POLYDATA lines, no attributes
    io::write_vtk_polylines((dir / "polylines.vtk").string(),
                            {{Vec3(0, 0, 0), Vec3(1, 0, 0)}, {Vec3(0, 1, 0), Vec3(0, 2, 0), Vec3(0, 3, 1)}},
                            "regolith test: polylines");
    m.file("polylines.vtk", 5, 2);
  }
  {  // Polylines as XML PolyData with appended raw binary arrays, in both precisions: the points'
     // coordinates (as a "points" array), one value per line and per point
    const std::vector<std::vector<Vec3>> lines{{Vec3(0.1, 0, -2), Vec3(1, 1e-3, 0)},
                                               {Vec3(0, 1, 0), Vec3(0, 2, 0), Vec3(std::numbers::pi, 3, 1e5)}};
    const auto per_line = io::VtkFields{}.scalar("id", {7, 11}).scalar("diameter_m", {1e-3, 2.5e-4});
    Array3X v(3, 5);
    for (int i = 0; i < 5; ++i) v.col(i) << 1.5 * i, -2.0 * i, 1.0 / (i + 1);
    const auto per_point = io::VtkFields{}.scalar("time_s", {0, 1e-3, 0, 2e-3, 4e-3}).vector("velocity", v);
    std::vector<double> xyz;
    for (const auto& l : lines)
      for (const auto& p : l) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
    Array3X points = Eigen::Map<const Array3X>(xyz.data(), 3, 5);
    const auto with_points = io::VtkFields(per_point).vector("points", points);
    for (const auto& [name, precision, tolerance] :
         {std::tuple{"polylines_double.vtp", io::Precision::double_, 1e-15},
          std::tuple{"polylines_single.vtp", io::Precision::single, 1.2e-7}}) {
      io::write_vtp_polylines((dir / name).string(), lines, per_line, per_point, precision);
      m.file(name, 5, 2, tolerance);
      m.arrays("cell", per_line);
      m.arrays("point", with_points);
    }
  }
  return 0;
}
