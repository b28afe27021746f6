// Writes gas cell fields with the grain phase appended (GrainPhaseSampler::append_vtk_fields)
// on a Cartesian grid and on an axisymmetric grid in the plume example's layout, and a
// manifest of every array, for tests/io/vtk_readback.py, which reads them with VTK's own
// legacy reader. Usage: grain_phase_vtk_samples <directory>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <regolith/core/random.hpp>
#include <regolith/coupling/grain_phase.hpp>
#include <string>
#include <vector>

using namespace regolith;

namespace {
struct Manifest {
  std::ofstream out;
  explicit Manifest(const std::string& path) : out(path) { out.precision(17); }
  void file(const std::string& name, long points, long cells) {
    out << "file " << name << ' ' << points << ' ' << cells << '\n';
  }
  void arrays(const io::VtkFields& f) {
    for (const auto& [name, v] : f.scalars) {
      out << "array " << name << " cell 1";
      for (double x : v) out << ' ' << x;
      out << '\n';
    }
    for (const auto& [name, v] : f.vectors) {
      out << "array " << name << " cell 3";
      for (Index i = 0; i < v.cols(); ++i) out << ' ' << v(0, i) << ' ' << v(1, i) << ' ' << v(2, i);
      out << '\n';
    }
  }
};

template <class G>
struct GridView {
  G grid;
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return grid.cell_count(); }
  [[nodiscard]] gas::CellState state(std::uint32_t c) const {
    gas::CellState s;
    s.volume = grid.cell_volume(c);
    return s;
  }
  [[nodiscard]] std::optional<std::uint32_t> cell_of(const Vec3& p) const noexcept { return grid.find_cell(p); }
  [[nodiscard]] Vec3 to_cell_frame(const Vec3& p, const Vec3& v) const noexcept {
    return gas::to_cell_frame(grid, p, v);
  }
  [[nodiscard]] Vec3 from_cell_frame(const Vec3& p, const Vec3& v) const noexcept {
    return gas::from_cell_frame(grid, p, v);
  }
};

/// A drifting cloud of 400 grains sampled 8 times in batches of 2 (some cells stay empty).
template <class V>
coupling::GrainPhaseSampler sampled(const V& view, const Vec3& lower, const Vec3& upper) {
  grain::Grains g;
  Rng rng(7, 0);
  for (int i = 0; i < 400; ++i) {
    grain::GrainInit init;
    init.position =
        Vec3(rng.uniform(lower[0], upper[0]), rng.uniform(lower[1], upper[1]), rng.uniform(lower[2], upper[2]));
    init.velocity = Vec3(rng.normal(), rng.normal(), rng.normal());
    init.radius = 1e-4 * (1 + rng.uniform());
    init.temperature = 200 + 100 * rng.uniform();
    g.add(init, 3100.0);
  }
  coupling::GrainPhaseSampler s(view, 2);
  for (int k = 0; k < 8; ++k) {
    for (Index i = 0; i < g.size(); ++i) g.set_position(i, g.position(i) + 0.01 * g.velocity(i));
    s.sample(view, g, 4.0);
  }
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: grain_phase_vtk_samples <directory>\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  Manifest m((dir / "manifest.txt").string());

  {  // Cartesian gas cells (STRUCTURED_POINTS, x fastest) with the grain phase in the view's order
    const int nx = 4, ny = 3, nz = 2;
    const GridView<gas::CartesianGrid3> view{gas::CartesianGrid3(Vec3::Zero(), Vec3(0.4, 0.3, 0.2), {nx, ny, nz})};
    const auto s = sampled(view, Vec3::Zero(), Vec3(0.3, 0.3, 0.2));
    std::vector<double> density;
    for (int c = 0; c < nx * ny * nz; ++c) density.push_back(1e20 * (1 + c));
    io::VtkFields f;
    f.scalar("number_density", density);
    s.append_vtk_fields(f);
    io::write_vtk_uniform_cells((dir / "gas_grain_cartesian.vtk").string(), {nx, ny, nz}, Vec3::Zero(),
                                Vec3::Constant(0.1), f, "regolith test: gas and grain phase, Cartesian");
    m.file("gas_grain_cartesian.vtk", (nx + 1) * (ny + 1) * (nz + 1), nx * ny * nz);
    m.arrays(f);
  }
  {  // Axisymmetric gas cells as the plume example writes them: r along x, the axis along y
    const int nx = 3, nr = 4;
    const gas::AxisymmetricGrid grid(0.0, 0.6, 0.4, {nx, nr});
    const GridView<gas::AxisymmetricGrid> view{grid};
    const auto s = sampled(view, Vec3(0.0, -0.3, -0.3), Vec3(0.4, 0.3, 0.3));
    std::vector<double> vr(nr + 1), vx(nx + 1), vz{0.0, 0.1}, molecules;
    for (int j = 0; j <= nr; ++j) vr[j] = 0.1 * j;
    for (int i = 0; i <= nx; ++i) vx[i] = 0.2 * i;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nr; ++j) molecules.push_back(10.0 * (i + nx * j));
    io::VtkFields f;
    f.scalar("molecules", molecules);
    s.append_vtk_fields(f, coupling::meridian_plane_layout(grid));
    io::write_vtk_rectilinear_cells((dir / "gas_grain_axisymmetric.vtk").string(), vr, vx, vz, f,
                                    "regolith test: gas and grain phase, axisymmetric");
    m.file("gas_grain_axisymmetric.vtk", (nr + 1) * (nx + 1) * 2, nx * nr);
    m.arrays(f);
  }
  return 0;
}
