// The per-cell source: many grains in one cell, mixtures and per-cell weights conserve
// momentum and energy of gas + grains (+ what stays pending) to round-off; the cells that
// cannot take a source keep it, and the gas never gets a negative or NaN thermal energy.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <regolith/core/random.hpp>
#include <regolith/coupling/cell_source.hpp>
#include <regolith/gas.hpp>
#include <tuple>
#include <vector>

using namespace regolith;
using namespace regolith::coupling;
using regolith::test::rel;

namespace {
constexpr double m_n2 = 4.652e-26, m_ar = 6.63e-26, weight = 1e9;

struct Cell {
  Array3X v;
  std::vector<double> mass;
};
// A two-species cell (every third molecule argon) drifting at 2000 m/s, 1000 K.
Cell gas_cell(int n, std::uint64_t seed) {
  Rng rng(seed, 0, 0);
  Cell c{Array3X(3, n), std::vector<double>(static_cast<std::size_t>(n))};
  for (int i = 0; i < n; ++i) {
    c.mass[static_cast<std::size_t>(i)] = i % 3 == 0 ? m_ar : m_n2;
    c.v.col(i) = rng.maxwellian(1000.0, c.mass[static_cast<std::size_t>(i)], Vec3(2000, 0, 0)).array();
  }
  return c;
}
Vec3 momentum(const Cell& c) {
  Vec3 p = Vec3::Zero();
  for (Index i = 0; i < c.v.cols(); ++i) p += weight * c.mass[static_cast<std::size_t>(i)] * c.v.col(i).matrix();
  return p;
}
double energy(const Cell& c) {
  double e = 0;
  for (Index i = 0; i < c.v.cols(); ++i)
    e += weight * 0.5 * c.mass[static_cast<std::size_t>(i)] * c.v.col(i).matrix().squaredNorm();
  return e;
}
struct Grain {
  double mass, parcel;
  Vec3 v;
  double internal = 0;  // heat received [J], real grains of the parcel
};
double grain_momentum_x(const std::vector<Grain>& g, int axis) {
  double p = 0;
  for (const auto& x : g) p += x.parcel * x.mass * x.v[axis];
  return p;
}
double grain_energy(const std::vector<Grain>& g) {
  double e = 0;
  for (const auto& x : g) e += x.parcel * 0.5 * x.mass * x.v.squaredNorm() + x.internal;
  return e;
}
// Drag-like kicks: each grain gets J along (U - v) and heat Q, recorded into the source.
void kick_all(std::vector<Grain>& grains, const Vec3& u, double j, double q, CellSource& s) {
  for (auto& g : grains) {
    const Vec3 J = j * (u - g.v).normalized();
    s.add_kick(J, g.v, g.mass, q, g.parcel);
    g.v += J / g.mass;
    g.internal += g.parcel * q;
  }
}
}  // namespace

TEST_CASE("many grains in one cell of a gas mixture: momentum and energy exact to round-off") {
  auto cell = gas_cell(300, 11);
  const auto mass_of = [&](Index k) { return cell.mass[static_cast<std::size_t>(k)]; };
  // Five parcels of unequal weights and masses, kicked over four sub-steps, with a loading
  // (sum J ~ 1e-13 N s against a gas of 300 x 1e9 x ~5e-26 kg = 1.6e-14 kg) where the
  // cross terms J_i.J_k / M that a per-grain formula drops are ~1e-4 of the total energy.
  std::vector<Grain> grains{{9.95e-16, 1.0, Vec3(500, 500, 0)},
                            {2.0e-15, 3.0, Vec3(-200, 100, 50)},
                            {9.95e-16, 0.5, Vec3(800, -300, 0)},
                            {5.0e-16, 2.0, Vec3(0, 0, 0)},
                            {1.2e-15, 1.0, Vec3(1500, 20, -40)}};
  const Vec3 p0 = momentum(cell);
  const double e0 = energy(cell) + grain_energy(grains);
  const Vec3 pg0(grain_momentum_x(grains, 0), grain_momentum_x(grains, 1), grain_momentum_x(grains, 2));
  CellSource s;
  const Vec3 u = momentum(cell) / (weight * [&] {
                   double m = 0;
                   for (double x : cell.mass) m += x;
                   return m;
                 }());
  for (int sub = 0; sub < 4; ++sub) kick_all(grains, u, 2.5e-14, 1e-12, s);
  const auto r = apply_cell_source(cell.v, mass_of, weight, s);
  CHECK(s.empty());
  CHECK_FALSE(r.pending);
  const Vec3 pg1(grain_momentum_x(grains, 0), grain_momentum_x(grains, 1), grain_momentum_x(grains, 2));
  const double scale = p0.norm() + pg0.norm();
  CHECK((momentum(cell) + pg1 - p0 - pg0).norm() < 1e-14 * scale);
  CHECK(energy(cell) + grain_energy(grains) == rel(e0, 2e-15));
  // The per-grain formula of cell_exchange.hpp would be off by the cross terms: check they
  // are far above round-off here, so the assertion above has teeth.
  const double m_gas = weight * [&] {
    double m = 0;
    for (double x : cell.mass) m += x;
    return m;
  }();
  Vec3 sum_j = Vec3::Zero();
  for (const auto& g : grains) sum_j += g.parcel * g.mass * g.v;
  sum_j -= pg0;  // total grain momentum gain = -P
  CHECK(0.5 * sum_j.squaredNorm() / m_gas > 1e-6 * e0);
}

TEST_CASE("the thermal scaling keeps the distribution's shape around the mass-weighted bulk velocity") {
  auto cell = gas_cell(60, 12);
  const Cell before = cell;
  const auto mass_of = [&](Index k) { return cell.mass[static_cast<std::size_t>(k)]; };
  CellSource s;
  s.impulse = Vec3(3e-18, -1e-18, 0);
  s.grain_energy = -4e-12;  // the grains lost energy: the gas warms
  const auto r = apply_cell_source(cell.v, mass_of, weight, s);
  // U is mass weighted: a number mean would be wrong for the mixture.
  double m_sim = 0;
  Vec3 p = Vec3::Zero();
  for (Index i = 0; i < 60; ++i) {
    m_sim += before.mass[static_cast<std::size_t>(i)];
    p += before.mass[static_cast<std::size_t>(i)] * before.v.col(i).matrix();
  }
  CHECK((r.bulk_velocity - p / m_sim).norm() < 1e-12 * r.bulk_velocity.norm());
  CHECK(r.phi > 1.0);
  for (Index i = 0; i < 60; ++i) {
    const Vec3 expect = r.phi * (before.v.col(i).matrix() - r.bulk_velocity) + r.bulk_velocity + r.bulk_shift;
    CHECK((cell.v.col(i).matrix() - expect).norm() < 1e-11 * expect.norm());
  }
  CHECK(r.bulk_shift.x() == rel(3e-18 / (weight * m_sim), 1e-14));
}

TEST_CASE("a cell that cannot take the source keeps the rest pending, conserving, never below zero") {
  const auto mass_of_n2 = [](Index) { return m_n2; };
  SUBCASE("no molecules: the whole source waits") {
    Array3X v(3, 0);
    CellSource s;
    s.impulse = Vec3(1e-20, 0, 0);
    s.grain_energy = 1e-15;
    const auto r = apply_cell_source(v, mass_of_n2, weight, s);
    CHECK(r.pending);
    CHECK(s.impulse.x() == 1e-20);
    CHECK(s.grain_energy == 1e-15);
  }
  SUBCASE("one molecule: the impulse is applied, the thermal part waits as pure energy") {
    Array3X v(3, 1);
    v.col(0) = Eigen::Array3d(100, 0, 0);
    CellSource s;
    const Vec3 j(2e-18, 0, 0);
    s.impulse = j;
    s.grain_energy = -3e-17;
    const double e0 = 0.5 * weight * m_n2 * 1e4;
    const auto r = apply_cell_source(v, mass_of_n2, weight, s);
    CHECK(r.pending);
    CHECK(s.impulse.norm() == 0.0);
    CHECK(v(0, 0) == rel(100 + 2e-18 / (weight * m_n2), 1e-15));
    // gas energy + the energy still owed (-E_g pending) = gas energy before + the 3e-17 J the grains gave
    CHECK(0.5 * weight * m_n2 * v.matrix().col(0).squaredNorm() + (-s.grain_energy) == rel(e0 + 3e-17, 1e-13));
  }
  SUBCASE("more heat asked than the cell has: phi^2 held at its floor, the rest pending") {
    auto cell = gas_cell(40, 13);
    const auto mass_of = [&](Index k) { return cell.mass[static_cast<std::size_t>(k)]; };
    const double e_before = energy(cell);
    CellSource s;
    s.grain_energy = 10.0 * e_before;  // grains heated far beyond the cell's thermal energy
    const auto r = apply_cell_source(cell.v, mass_of, weight, s, ExchangeLimits{.min_phi_squared = 0.25});
    CHECK(r.pending);
    CHECK(r.phi == rel(0.5, 1e-15));
    CHECK(std::isfinite(s.grain_energy));
    // conserving: gas now + owed = gas before - asked
    CHECK(energy(cell) - (s.grain_energy) == rel(e_before - 10.0 * e_before, 1e-13));
    CHECK(r.thermal_energy > 0);
  }
}

TEST_CASE("apply_cell_sources on a live weighted axisymmetric mixture: axial momentum and energy exact") {
  // Two species on a radially weighted axisymmetric grid: per-cell F_N w_c from the engine.
  using namespace regolith::gas;
  const Mixture mix{{species("N2"), 0.7}, {species("Ar"), 0.3}};
  AxisymmetricGrid grid(0.0, 0.2, 0.1, {4, 5}, /*radial_weighting=*/true);
  Dsmc gas(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{1e-7, 1e14, 5}, BoxWalls(grid, Specular{}));
  gas.load(GasState{.number_density = 1e20, .temperature = 800, .drift = Vec3(300, 0, 0)});
  const auto real_totals = [&] {
    double px = 0, e = 0, scale = 0;
    for (std::uint32_t c = 0; c < gas.cell_count(); ++c) {
      const double w = gas.settings().weight * gas.weight_factor(c);
      for (Index i = gas.cell_index().begin(c); i < gas.cell_index().end(c); ++i) {
        const double m = mix[static_cast<std::size_t>(gas.store().species(i))].mass;
        const Vec3 v = gas.store().velocity_vec(i);
        px += w * m * v[0];
        scale += w * m * v.norm();
        e += w * 0.5 * m * v.squaredNorm();
      }
    }
    return std::tuple{px, e, scale};
  };
  std::vector<CellSource> sources(gas.cell_count());
  // Several grains in most cells: kicks in each cell's meridian frame (axial, radial, azimuthal).
  Rng rng(3, 0, 0);
  double grain_px = 0, grain_e = 0;
  for (std::uint32_t c = 0; c < gas.cell_count(); ++c) {
    for (int g = 0; g < 3; ++g) {
      const double mp = 1e-15 * (1 + g), w = 0.5 + g;
      const Vec3 vp(rng.uniform() * 400, rng.uniform() * 100, 0);
      const Vec3 j = 1e-10 * Vec3(1.0, -0.3 * g, 0.1);
      sources[c].add_kick(j, vp, mp, 2e-9, w);
      grain_px += w * j[0];
      grain_e += w * (j.dot(vp) + 0.5 * j.squaredNorm() / mp + 2e-9);
    }
  }
  const auto [px0, e0, p_scale] = real_totals();
  const auto t = apply_cell_sources(gas, std::span<CellSource>(sources));
  const auto [px1, e1, unused] = real_totals();
  (void)unused;
  CHECK(t.pending_cells == 0u);
  // Round-off: sums over ~6000 molecules, relative to sum w m |v| and to the energy.
  CHECK(std::abs(px1 + grain_px - px0) < 1e-14 * p_scale);
  CHECK(e1 + grain_e == rel(e0, 1e-14));
  CHECK(std::abs(t.energy - (e1 - e0)) < 1e-14 * e0);
  CHECK(std::abs(t.impulse.x() - (px1 - px0)) < 1e-14 * p_scale);
  CHECK(std::abs(grain_px) > 1e-6 * p_scale);  // the exchange is far above round-off
  SUBCASE("the sources must match the grid") {
    std::vector<CellSource> wrong(3);
    CHECK_THROWS_AS(apply_cell_sources(gas, std::span<CellSource>(wrong)), invalid_argument);
  }
}
