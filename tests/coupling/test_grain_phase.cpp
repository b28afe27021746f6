// The grain phase on the gas grid (coupling/grain_phase.hpp): exact fields of known
// placements, a uniform random cloud within its binomial sigma, a ring of grains on the
// axisymmetric grid in the meridian frame, batch-means errors against the analytic variance
// of iid and of correlated (AR(1)) samples, the CSV and VTK outputs read back, bad input, and
// 1 vs 2 threads bitwise.
#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <optional>
#include <regolith/core/parallel.hpp>
#include <regolith/core/random.hpp>
#include <regolith/coupling/grain_phase.hpp>
#include <regolith/gas/gas_field.hpp>
#include <string>
#include <vector>

#include "bad_input.hpp"
#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::coupling;
using regolith::test::rel;

namespace {
/// The least GasView: geometric volumes and the grid's point -> cell and frame maps.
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
static_assert(gas::GasView<GridView<gas::CartesianGrid3>>);
static_assert(gas::GasView<GridView<gas::AxisymmetricGrid>>);

constexpr double solid_density = 3100.0;  // lunar regolith grains [kg/m^3]
constexpr double sphere = 4.0 / 3.0 * std::numbers::pi;

grain::GrainInit grain_at(const Vec3& x, const Vec3& v, double radius, double temperature) {
  grain::GrainInit g;
  g.position = x;
  g.velocity = v;
  g.radius = radius;
  g.temperature = temperature;
  return g;
}
bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool same_fields(const GrainPhaseFields& a, const GrainPhaseFields& b) {
  const auto x = a.values(), y = b.values();
  for (std::size_t k = 0; k < x.size(); ++k)
    if (!same_bits(x[k], y[k])) return false;
  return true;
}
std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("regolith_test_grain_phase_" + name);
}
}  // namespace

TEST_CASE("known placements give the hand-computed counts, volume fractions, densities and means") {
  // Two cells of 0.1 m cubed (V_c = 1e-3 m^3); W = 3 real grains per simulated grain.
  const GridView<gas::CartesianGrid3> view{gas::CartesianGrid3(Vec3::Zero(), Vec3(0.2, 0.1, 0.1), {2, 1, 1})};
  grain::Grains g;
  g.add(grain_at(Vec3(0.05, 0.05, 0.05), Vec3(1, 2, 0), 1e-3, 200.0), solid_density);    // A, cell 0
  g.add(grain_at(Vec3(0.02, 0.08, 0.01), Vec3(-3, 0, 4), 2e-3, 300.0), solid_density);   // B, cell 0 (8 m_A)
  g.add(grain_at(Vec3(0.15, 0.05, 0.05), Vec3(0, 0, 7), 0.5e-3, 250.0), solid_density);  // C, cell 1
  g.add(grain_at(Vec3(0.25, 0.05, 0.05), Vec3(1, 1, 1), 1e-3, 200.0), solid_density);    // outside (x > 0.2)
  g.add(grain_at(Vec3(0.10, -0.01, 0.05), Vec3(1, 1, 1), 1e-3, 200.0), solid_density);   // outside (y < 0)
  const double w = 3.0;
  GrainPhaseSampler s(view, 5);
  for (int k = 0; k < 10; ++k) s.sample(view, g, w);
  REQUIRE(s.completed_batches() == 2);

  // Cell 0: 2 grains of radii 1 and 2 mm: n = 3 * 2 / 1e-3; alpha = 3 (4/3) pi (1 + 8) 1e-9 / 1e-3
  // = 36 pi 1e-6; rho = 3100 alpha; U = (v_A + 8 v_B) / 9 = (-23, 2, 32) / 9; T = (200 + 8 300) / 9.
  const GrainPhaseFields c0 = s.mean(0);
  CHECK(c0.grains == 2.0);
  CHECK(c0.number_density == rel(6000.0, 1e-14));
  CHECK(c0.volume_fraction == rel(36.0 * std::numbers::pi * 1e-6, 1e-14));
  CHECK(c0.mass_density == rel(3100.0 * 36.0 * std::numbers::pi * 1e-6, 1e-14));
  CHECK(c0.velocity[0] == rel(-23.0 / 9.0, 1e-14));
  CHECK(c0.velocity[1] == rel(2.0 / 9.0, 1e-14));
  CHECK(c0.velocity[2] == rel(32.0 / 9.0, 1e-14));
  CHECK(c0.temperature == rel(2600.0 / 9.0, 1e-14));
  // Cell 1: one grain of 0.5 mm: alpha = 3 (4/3) pi 0.125e-9 / 1e-3 = 0.5 pi 1e-6.
  const GrainPhaseFields c1 = s.mean(1);
  CHECK(c1.grains == 1.0);
  CHECK(c1.number_density == rel(3000.0, 1e-14));
  CHECK(c1.volume_fraction == rel(0.5 * std::numbers::pi * 1e-6, 1e-14));
  CHECK(c1.velocity == Vec3(0, 0, 7));
  CHECK(c1.temperature == 250.0);
  // The same placement every sample: the batch means agree exactly, so every error is 0.
  for (const double e : s.standard_error(0).values()) CHECK(e == 0.0);
  CHECK(s.occupied_batches(1) == 2);
  // Grains outside are counted apart, not clamped into the edge cells.
  CHECK(s.outside_last_sample() == 2);
  CHECK(s.outside_total() == 20);
  CHECK(s.outside_real_per_sample() == 6.0);

  // The Dem overload (anything with grains()) samples the same store.
  struct OwnsGrains {
    grain::Grains store;
    [[nodiscard]] const grain::Grains& grains() const noexcept { return store; }
  };
  const OwnsGrains dem{g};
  GrainPhaseSampler via_dem(view, 5);
  for (int k = 0; k < 5; ++k) via_dem.sample(view, dem, w);
  CHECK(same_fields(via_dem.mean(0), c0));

  // Eq. 3 of the reference: alpha = 0.1 % gives l/d = (pi / 0.006)^(1/3) = 8.06 (its text).
  CHECK(spacing_over_diameter(1e-3) == rel(std::cbrt(std::numbers::pi / 0.006), 1e-15));
  CHECK(std::round(100.0 * spacing_over_diameter(1e-3)) == 806.0);
}

TEST_CASE("an empty cell has zero densities and undefined velocity and temperature; an open batch is not averaged") {
  const GridView<gas::CartesianGrid3> view{gas::CartesianGrid3(Vec3::Zero(), Vec3(0.2, 0.1, 0.1), {2, 1, 1})};
  grain::Grains g;
  g.add(grain_at(Vec3(0.05, 0.05, 0.05), Vec3(1, 2, 0), 1e-3, 200.0), solid_density);
  GrainPhaseSampler s(view, 4);
  for (int k = 0; k < 6; ++k) s.sample(view, g);
  CHECK(s.samples() == 6);
  CHECK(s.completed_samples() == 4);
  const GrainPhaseFields e = s.mean(1);
  CHECK(e.grains == 0.0);
  CHECK(e.number_density == 0.0);
  CHECK(e.volume_fraction == 0.0);
  CHECK(std::isnan(e.velocity[0]));
  CHECK(std::isnan(e.temperature));
  CHECK(s.occupied_batches(1) == 0);
  // One batch: no error yet (NaN), and reset() starts a new window.
  CHECK(std::isnan(s.standard_error(0).number_density));
  s.reset();
  CHECK(s.samples() == 0);
  CHECK(s.completed_batches() == 0);
}

TEST_CASE("a uniform random cloud in a Cartesian box gives the volume fraction within its binomial sigma") {
  // 1000 grains of 1 mm placed uniformly afresh in each of 4000 samples over 4 x 4 x 4 cells
  // (p = 1/64 per cell, V_c = 1/64 m^3), W = 2. Per sample a cell's count is binomial(N, p),
  // so its mean over S samples has sigma = sqrt(N p (1 - p) / S) and
  //   alpha_0 = W v_g N p / V_c,   sigma_alpha = W v_g sqrt(N p (1 - p) / S) / V_c.
  const GridView<gas::CartesianGrid3> view{gas::CartesianGrid3(Vec3::Zero(), Vec3::Ones(), {4, 4, 4})};
  const int n = 1000, samples = 4000, batch = 20;
  const double w = 2.0, a = 1e-3, p = 1.0 / 64.0, v_c = 1.0 / 64.0, v_g = sphere * a * a * a;
  grain::Grains g;
  for (int i = 0; i < n; ++i) g.add(grain_at(Vec3::Constant(0.5), Vec3::Zero(), a, 200.0), solid_density);
  GrainPhaseSampler s(view, batch);
  for (int k = 0; k < samples; ++k) {
    Rng rng(11, static_cast<std::uint64_t>(k));
    for (Index i = 0; i < n; ++i) g.set_position(i, Vec3(rng.uniform(), rng.uniform(), rng.uniform()));
    s.sample(view, g, w);
  }
  const double alpha0 = w * v_g * n * p / v_c;
  const double sigma_sample = w * v_g * std::sqrt(n * p * (1 - p)) / v_c;  // one sample
  const double sigma = sigma_sample / std::sqrt(static_cast<double>(samples));
  double chi2 = 0.0, total_volume = 0.0, se2_ratio = 0.0;
  for (std::uint32_t c = 0; c < view.cell_count(); ++c) {
    const double alpha = s.mean(c).volume_fraction;
    const double z = (alpha - alpha0) / sigma;
    CHECK(std::abs(z) < 4.5);  // 64 cells: P(any |z| > 4.5) ~ 4e-4
    chi2 += z * z;
    total_volume += alpha * v_c;
    const double se = s.standard_error(c).volume_fraction;
    se2_ratio += se * se / (sigma * sigma) / view.cell_count();
  }
  // sum z^2 = chi^2(63) / (1 - p) for multinomial counts: mean 64, sd sqrt(126) / (1 - p) = 11.4.
  CHECK(std::abs(chi2 - 64.0) < 4.0 * 11.4);
  // Every grain is inside: the cells hold all of W N v_g, to round-off.
  CHECK(total_volume == rel(w * n * v_g, 1e-12));
  // The batch error of iid samples is sigma / sqrt(S): SE^2 / sigma^2 has mean 1 and, with 200
  // batches per cell, relative sd sqrt(2 / 199) = 0.100 per cell, 0.0125 pooled over 64 cells.
  CHECK(std::abs(se2_ratio - 1.0) < 4.0 * 0.0125);
  // The number density follows the same counts: n = alpha / v_g.
  CHECK(s.mean(5).number_density == rel(s.mean(5).volume_fraction / v_g, 1e-12));
}

TEST_CASE(
    "a ring of grains on the axisymmetric grid: radial and azimuthal velocity in the cell frame, annulus density") {
  // x in [0, 1] (4 cells of 0.25), r in [0, 1] (5 rings of 0.2). The ring x = 0.6, R = 0.5 lies
  // in cell (i = 2, j = 2), an annulus of volume pi (0.6^2 - 0.4^2) 0.25 = 0.05 pi m^3. The view
  // is a frozen GasField of that grid, a GasView the coupled solver reads.
  const gas::AxisymmetricGrid grid(0.0, 1.0, 1.0, {4, 5});
  const gas::GasField field = gas::GasField::snapshot(GridView<gas::AxisymmetricGrid>{grid}, grid);
  const int n = 360;
  const double w = 1e3, radius = 0.5, axial = -1.5, outward = 3.0, swirl = 2.0;
  const std::uint32_t cell = 2 + 4 * 2;
  SUBCASE("moving radially outward") {
    grain::Grains g;
    for (int k = 0; k < n; ++k) {
      const double phi = 2.0 * std::numbers::pi * (k + 0.5) / n;
      const Vec3 e_r(0.0, std::cos(phi), std::sin(phi));
      g.add(grain_at(Vec3(0.6, 0.0, 0.0) + radius * e_r, Vec3(axial, 0, 0) + outward * e_r, 1e-4, 220.0),
            solid_density);
    }
    GrainPhaseSampler s(field, 1);
    for (int k = 0; k < 3; ++k) s.sample(field, g, w);
    const GrainPhaseFields f = s.mean(cell);
    CHECK(f.grains == n);
    CHECK(f.number_density == rel(w * n / (0.05 * std::numbers::pi), 1e-13));
    CHECK(f.volume_fraction == rel(w * n * sphere * 1e-12 / (0.05 * std::numbers::pi), 1e-13));
    CHECK(f.velocity[0] == rel(axial, 1e-14));
    CHECK(f.velocity[1] == rel(outward, 1e-14));
    CHECK(std::abs(f.velocity[2]) < 1e-14 * outward);
    CHECK(f.temperature == rel(220.0, 1e-14));
    // Only that annulus holds grains; the 3D Cartesian mean velocity of the ring would be (axial, 0, 0).
    for (std::uint32_t c = 0; c < grid.cell_count(); ++c)
      if (c != cell) CHECK(s.mean(c).grains == 0.0);
  }
  SUBCASE("swirling about the axis") {
    grain::Grains g;
    for (int k = 0; k < n; ++k) {
      const double phi = 2.0 * std::numbers::pi * (k + 0.5) / n;
      const Vec3 e_r(0.0, std::cos(phi), std::sin(phi)), e_phi(0.0, -std::sin(phi), std::cos(phi));
      g.add(grain_at(Vec3(0.6, 0.0, 0.0) + radius * e_r, swirl * e_phi, 1e-4, 220.0), solid_density);
    }
    GrainPhaseSampler s(field, 1);
    s.sample(field, g, w);
    const GrainPhaseFields f = s.mean(cell);
    CHECK(std::abs(f.velocity[0]) < 1e-14);
    CHECK(std::abs(f.velocity[1]) < 1e-14 * swirl);
    CHECK(f.velocity[2] == rel(swirl, 1e-14));
  }
}

TEST_CASE("batch-means errors of correlated samples match the analytic variance of the mean; naive ones do not") {
  // One grain per cell at its centre, 64 cells; each grain's temperature is a stationary AR(1)
  // series T_k = T0 + y_k, y_k = rho y_(k-1) + sqrt(1 - rho^2) s xi_k (s = 10 K, rho = 0.8:
  // integrated correlation time (1 + rho) / (1 - rho) = 9 samples), independent between cells.
  // For a stationary series the variance of a mean over L samples is
  //   V(L) = s^2 / L^2 [L + 2 sum_(k=1)^(L-1) (L - k) rho^k],
  // and the batch-means estimator (n_b batches of B) has E[SE^2] = (V(B) - V(S)) / (n_b - 1),
  // S = n_b B, 2.2 % below the true V(S) at B = 200 (the batch-length bias, ~ 2 rho / ((1 - rho^2) B)).
  const GridView<gas::CartesianGrid3> view{gas::CartesianGrid3(Vec3::Zero(), Vec3::Ones(), {4, 4, 4})};
  const int batches = 100, batch = 200, samples = batches * batch;
  const double rho = 0.8, s_t = 10.0, t0 = 300.0;
  grain::Grains g;
  for (std::uint32_t c = 0; c < view.cell_count(); ++c) {
    const Vec3 centre = view.grid.cell_center(c);
    g.add(grain_at(centre, Vec3::Zero(), 1e-3, t0), solid_density);
  }
  std::vector<double> y(view.cell_count());
  Rng init(5, 0);
  for (double& yc : y) yc = s_t * init.normal();
  GrainPhaseSampler s(view, batch);
  for (int k = 0; k < samples; ++k) {
    Rng rng(5, 1 + static_cast<std::uint64_t>(k));
    for (Index i = 0; i < g.size(); ++i) {
      auto& yi = y[static_cast<std::size_t>(i)];
      yi = rho * yi + std::sqrt(1 - rho * rho) * s_t * rng.normal();
      g.temperature(i) = t0 + yi;
    }
    s.sample(view, g);
  }
  const auto variance_of_mean = [&](int l) {
    double sum = l;
    double rk = 1.0;
    for (int k = 1; k < l; ++k) sum += 2.0 * (l - k) * (rk *= rho);
    return s_t * s_t * sum / (static_cast<double>(l) * l);
  };
  const double v_s = variance_of_mean(samples);
  const double expected_se2 = (variance_of_mean(batch) - v_s) / (batches - 1);
  CHECK(expected_se2 < v_s);
  CHECK(expected_se2 / v_s > 0.97);
  double ratio = 0.0, z_sum = 0.0;
  for (std::uint32_t c = 0; c < view.cell_count(); ++c) {
    const double se = s.standard_error(c).temperature;
    ratio += se * se / expected_se2 / view.cell_count();
    z_sum += (s.mean(c).temperature - t0) / std::sqrt(v_s);
  }
  // Per cell SE^2 has relative sd sqrt(2 / 99) = 0.142; pooled over 64 cells 0.0178: 4 sigma.
  CHECK(std::abs(ratio - 1.0) < 4.0 * 0.0178);
  // The naive error s / sqrt(S) would be (1 - rho) / (1 + rho) = 1/9 of the variance: far outside.
  CHECK(s_t * s_t / samples < 0.2 * expected_se2);
  // And the means scatter about T0 by sqrt(V(S)): the sum of 64 unit normals has sd 8.
  CHECK(std::abs(z_sum) < 4.0 * 8.0);
}

TEST_CASE("grain-phase fields go into the gas CSV and VTK: read back as written, in the gas cells' layout") {
  const gas::AxisymmetricGrid grid(0.0, 2.0, 1.0, {4, 3});  // cells 0.5 x 0.333
  const GridView<gas::AxisymmetricGrid> view{grid};
  grain::Grains g;
  Rng rng(21, 0);
  for (int i = 0; i < 300; ++i) {
    const double phi = 2 * std::numbers::pi * rng.uniform(), r = 1.1 * std::sqrt(rng.uniform());
    g.add(
        grain_at(Vec3(rng.uniform(0.0, 1.2), r * std::cos(phi), r * std::sin(phi)),
                 Vec3(rng.normal(), rng.normal(), rng.normal()), 1e-4 * (1 + rng.uniform()), 200 + 50 * rng.uniform()),
        solid_density);
  }
  GrainPhaseSampler s(view, 2);
  for (int k = 0; k < 6; ++k) {
    for (Index i = 0; i < g.size(); ++i) g.set_position(i, g.position(i) + 0.01 * g.velocity(i));
    s.sample(view, g, 5.0);
  }
  // The cells of x > 1.5 stay empty (drift < 0.06 |v|), so NaN means and errors are exercised.
  REQUIRE(std::isnan(s.mean(3).temperature));

  SUBCASE("CSV per cell") {
    const auto path = temp_file("cells.csv").string();
    s.write_csv(path, grid);
    const io::CsvTable t = io::read_csv(path);
    REQUIRE(t.rows.size() == grid.cell_count());
    for (std::uint32_t c = 0; c < grid.cell_count(); ++c) {
      const auto& row = t.rows[c];
      const GrainPhaseFields f = s.mean(c), e = s.standard_error(c);
      const auto same = [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; };
      CHECK(row[t.column("cell")] == c);
      CHECK(row[t.column("x_m")] == grid.cell_axial(c));
      CHECK(row[t.column("r_m")] == grid.cell_radius(c));
      CHECK(same(row[t.column("volume_fraction")], f.volume_fraction));
      CHECK(same(row[t.column("volume_fraction_err")], e.volume_fraction));
      CHECK(same(row[t.column("grain_number_density")], f.number_density));
      CHECK(same(row[t.column("grain_mass_density_err")], e.mass_density));
      CHECK(same(row[t.column("grain_u_radial")], f.velocity[1]));
      CHECK(same(row[t.column("grain_u_azimuthal_err")], e.velocity[2]));
      CHECK(same(row[t.column("grain_temperature")], f.temperature));
      CHECK(same(row[t.column("grain_temperature_err")], e.temperature));
      CHECK(row[t.column("grain_batches")] == s.occupied_batches(c));
    }
    std::filesystem::remove(path);
  }
  SUBCASE("VTK with the gas fields, the plume example's layout") {
    // A gas field written as the plume example does (r along x, entry j + nr i), then the grain phase.
    const int nx = 4, nr = 3;
    std::vector<double> vx(nr + 1), vy(nx + 1), vz{0.0, 0.5}, gas_density;
    for (int j = 0; j <= nr; ++j) vx[j] = j / 3.0;
    for (int i = 0; i <= nx; ++i) vy[i] = 0.5 * i;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nr; ++j) gas_density.push_back(1e20 * (1 + i + nx * j));  // marks the cell i + nx j
    io::VtkFields fields;
    fields.scalar("number_density", gas_density);
    const CellLayout layout = meridian_plane_layout(grid);
    s.append_vtk_fields(fields, layout);
    const auto path = temp_file("cells.vtk").string();
    io::write_vtk_rectilinear_cells(path, vx, vy, vz, fields, "grain phase test");
    const io::VtkData d = io::read_vtk(path);
    REQUIRE(d.cell_count == nx * nr);
    for (const char* name : {"grain_parcels", "grain_batches", "volume_fraction", "volume_fraction_err",
                             "grain_number_density", "grain_number_density_err", "grain_mass_density",
                             "grain_mass_density_err", "grain_temperature", "grain_temperature_err"})
      CHECK_MESSAGE(d.scalars.count(name) == 1, name);
    REQUIRE(d.vectors.count("grain_velocity") == 1);
    REQUIRE(d.vectors.count("grain_velocity_err") == 1);
    const auto close = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::abs(b); };
    for (std::size_t k = 0; k < layout.order.size(); ++k) {
      const std::uint32_t c = layout.order[k];
      CHECK(d.scalars.at("number_density")[k] == 1e20 * (1 + c));  // the gas entry k is cell c too
      const GrainPhaseFields f = s.mean(c), e = s.standard_error(c);
      CHECK(close(d.scalars.at("volume_fraction")[k], f.volume_fraction));
      CHECK(close(d.scalars.at("grain_parcels")[k], f.grains));
      const auto& u = d.vectors.at("grain_velocity");
      const auto& ue = d.vectors.at("grain_velocity_err");
      if (f.grains > 0) {
        CHECK(close(u[3 * k], f.velocity[1]));  // VTK x: radial
        CHECK(close(u[3 * k + 1], f.velocity[0]));
        CHECK(close(d.scalars.at("grain_temperature")[k], f.temperature));
      } else {  // undefined: written as 0, marked by grain_parcels = 0
        CHECK(u[3 * k] == 0.0);
        CHECK(d.scalars.at("grain_temperature")[k] == 0.0);
      }
      CHECK(close(ue[3 * k + 2], std::isfinite(e.velocity[2]) ? e.velocity[2] : 0.0));
    }
    std::filesystem::remove(path);
  }
}

TEST_CASE("the per-cell CSV names the centre columns and velocity components of each grid kind") {
  grain::Grains g;
  g.add(grain_at(Vec3(0.3, 0.2, 0.1), Vec3(1, 2, 3), 1e-3, 200.0), solid_density);
  const auto path = temp_file("kinds.csv").string();
  {
    const GridView<gas::CartesianGrid3> view{gas::CartesianGrid3(Vec3::Zero(), Vec3(0.4, 0.4, 0.4), {2, 2, 2})};
    GrainPhaseSampler s(view, 1);
    s.sample(view, g);
    s.write_csv(path, view.grid);
    const io::CsvTable t = io::read_csv(path);
    REQUIRE(t.rows.size() == 8u);
    const auto& row = t.rows[1];  // the grain's cell: i = 1, j = 1, k = 0 is cell 3; row 1 is empty
    CHECK(row[t.column("x_m")] == view.grid.cell_center(1)[0]);
    CHECK(row[t.column("z_m")] == view.grid.cell_center(1)[2]);
    CHECK(t.rows[3][t.column("grain_u_z")] == 3.0);
    CHECK(std::isnan(row[t.column("grain_u_x")]));
    s.write_csv(path);  // no grid: cell index, cell-frame components 0, 1, 2
    const io::CsvTable bare = io::read_csv(path);
    CHECK(bare.header[1] == "grain_parcels");
    CHECK(bare.rows[3][bare.column("grain_u_1")] == 2.0);
  }
  {
    const GridView<gas::CartesianGrid2> view{gas::CartesianGrid2(Vec2::Zero(), Vec2(0.4, 0.4), {2, 2}, 0.5)};
    GrainPhaseSampler s(view, 1);
    s.sample(view, g);
    s.write_csv(path, view.grid);
    const io::CsvTable t = io::read_csv(path);
    CHECK(t.header[2] == "y_m");
    CHECK(t.header[3] == "grain_parcels");
    // The planar cell (0.2 x 0.2 x depth 0.5 = 0.02 m^3) holds the grain: n = 1 / 0.02.
    CHECK(t.rows[3][t.column("grain_number_density")] == rel(50.0, 1e-14));
  }
  std::filesystem::remove(path);
}

TEST_CASE("grain phase: bad input names the parameter, a broken grain names the grain, nothing is half-added") {
  const GridView<gas::CartesianGrid3> view{gas::CartesianGrid3(Vec3::Zero(), Vec3::Ones(), {2, 2, 2})};
  grain::Grains g;
  g.add(grain_at(Vec3::Constant(0.3), Vec3(1, 0, 0), 1e-3, 200.0), solid_density);
  g.add(grain_at(Vec3::Constant(0.7), Vec3(0, 1, 0), 1e-3, 200.0), solid_density);
  GrainPhaseSampler s(view, 1);
  for (const double w : {0.0, -1.0, std::nan(""), HUGE_VAL})
    CHECK_THROWS_NAMING(s.sample(view, g, w), regolith::invalid_argument, "parcel_weight");
  CHECK_THROWS_NAMING(GrainPhaseSampler(view, 0), regolith::invalid_argument, "batch_samples");
  CHECK_THROWS_NAMING(GrainPhaseSampler(std::vector<double>{1.0, 0.0}), regolith::invalid_argument, "volume of cell 1");
  CHECK_THROWS_NAMING(GrainPhaseSampler(std::vector<double>{}), regolith::invalid_argument, "cell_volumes");
  const GridView<gas::CartesianGrid3> other{gas::CartesianGrid3(Vec3::Zero(), Vec3::Ones(), {3, 2, 2})};
  CHECK_THROWS_NAMING(s.sample(other, g), regolith::invalid_argument, "12 cells");
  CHECK_THROWS_NAMING(s.mean(0), regolith::invalid_argument, "no completed sampling batch");
  s.sample(view, g);
  CHECK_THROWS_NAMING(s.mean(8), regolith::invalid_argument, "cell");
  CHECK_THROWS_NAMING(spacing_over_diameter(0.0), regolith::invalid_argument, "volume_fraction");
  CellLayout short_layout;
  short_layout.order = {0, 1};
  io::VtkFields f;
  CHECK_THROWS_NAMING(s.append_vtk_fields(f, short_layout), regolith::invalid_argument, "CellLayout::order");
  CellLayout bad_axis;
  bad_axis.components = {0, 1, 3};
  CHECK_THROWS_NAMING(s.append_vtk_fields(f, bad_axis), regolith::invalid_argument, "CellLayout component");

  // A NaN in the store (an unstable coupling upstream) is a numerical error naming the grain;
  // the sample is refused whole.
  const GrainPhaseFields before = s.mean(0);
  g.set_velocity(1, Vec3(0, std::nan(""), 0));
  CHECK_THROWS_NAMING(s.sample(view, g), regolith::numerical_error, "grain id 1 has a non-finite velocity[1]");
  g.set_velocity(1, Vec3(0, 1, 0));
  g.temperature(0) = HUGE_VAL;
  CHECK_THROWS_NAMING(s.sample(view, g), regolith::numerical_error, "grain id 0 has a non-finite temperature");
  g.temperature(0) = 200.0;
  g.set_position(1, Vec3(std::nan(""), 0.5, 0.5));
  CHECK_THROWS_NAMING(s.sample(view, g), regolith::numerical_error, "grain id 1 has a non-finite position[0]");
  CHECK(s.samples() == 1);
  CHECK(s.outside_total() == 0);  // the NaN grain was not counted as outside either
  CHECK(same_fields(s.mean(0), before));
}

TEST_CASE("grain phase sampling is bitwise the same on 1, 2 and 3 threads") {
  // 20 000 grains (above the parallel threshold) in and around a plume-like axisymmetric grid,
  // drifting between 12 samples in batches of 4; W varies per sample.
  const gas::AxisymmetricGrid grid(0.0, 5.0, 6.0, {50, 60}, true);
  const GridView<gas::AxisymmetricGrid> view{grid};
  grain::Grains g;
  Rng rng(99, 0);
  for (int i = 0; i < 20000; ++i) {
    const double phi = 2 * std::numbers::pi * rng.uniform(), r = 6.3 * std::sqrt(rng.uniform());
    g.add(grain_at(Vec3(rng.uniform(-0.1, 5.2), r * std::cos(phi), r * std::sin(phi)),
                   Vec3(rng.normal(), 5 * rng.normal(), rng.normal()), 5e-5 * (1 + rng.uniform()),
                   150 + 100 * rng.uniform()),
          solid_density);
  }
  const auto run = [&](int threads) {
    ScopedThreads t(threads);
    grain::Grains moving = g;
    GrainPhaseSampler s(view, 4);
    for (int k = 0; k < 12; ++k) {
      for (Index i = 0; i < moving.size(); ++i) moving.set_position(i, moving.position(i) + 1e-3 * moving.velocity(i));
      s.sample(view, moving, 1.0 + 0.1 * k);
    }
    return s;
  };
  const GrainPhaseSampler one = run(1), two = run(2), three = run(3);  // 3: uneven cuts of the cells
  REQUIRE(one.outside_total() > 0);
  CHECK(one.outside_total() == two.outside_total());
  CHECK(same_bits(one.outside_real_per_sample(), two.outside_real_per_sample()));
  int differing = 0;
  for (std::uint32_t c = 0; c < grid.cell_count(); ++c)
    if (!same_fields(one.mean(c), two.mean(c)) || !same_fields(one.standard_error(c), two.standard_error(c)) ||
        !same_fields(one.mean(c), three.mean(c)) || !same_fields(one.standard_error(c), three.standard_error(c)))
      ++differing;
  CHECK(differing == 0);
}
