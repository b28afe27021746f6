// The coupled DSMC-DEM step (coupling/coupler.hpp): conservation of gas + grains (+ pending)
// in a periodic box and across each exchange on a radially weighted axisymmetric grid; the
// schemes' promises (OneWay leaves the gas bitwise alone, Uncoupled the grains; any thread
// count gives the same bits); a grain in a uniform free-molecular gas relaxes on Epstein's
// time scale and to the recovery temperature; bad input is named.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <cstring>
#include <numbers>
#include <optional>
#include <regolith/core/parallel.hpp>
#include <regolith/core/random.hpp>
#include <regolith/coupling.hpp>
#include <regolith/gas.hpp>
#include <regolith/grain.hpp>
#include <string>
#include <vector>

using namespace regolith;
using regolith::test::rel;

namespace {

#ifdef REGOLITH_SANITIZED
constexpr long long long_run = 1000;  // the sanitizer build checks the same code on a shorter run
#else
constexpr long long long_run = 10000;
#endif

// ---- a periodic Cartesian box: N2 (rotation on) at 1000 K and 1000 grains at 200 K ----
constexpr double box = 1e-4;                   // [m], about one mean free path at 1e22 m^-3
constexpr double n_gas = 1e22;                 // [1/m^3]
constexpr double f_n = 1e22 * 1e-12 / 2000.0;  // ~2000 simulated molecules
constexpr double dt_gas = 2e-8;                // [s], ~ 1/8 of the mean collision time

auto make_box_gas(std::uint64_t seed) {
  using namespace regolith::gas;
  const Mixture mix{{species("N2"), 1.0}};
  CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(box), {4, 4, 4});
  // Rotation excited, vibration frozen (docs/physics-notes.md B): the gas energy is translational + rotational.
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix, false), DsmcSettings{dt_gas, f_n, seed},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n_gas, .temperature = 1000.0, .drift = Vec3(300.0, 0.0, 0.0)});
  return sim;
}

using BoxDem = grain::Dem<grain::NoContact, grain::VelocityVerlet>;

BoxDem make_box_grains(int count, double dt, std::uint64_t seed) {
  grain::DemSettings s;
  s.time_step = dt;
  s.domain.lo = Vec3::Zero();
  s.domain.hi = Vec3::Constant(box);
  s.domain.periodic = {true, true, true};
  BoxDem dem({grain::Material::lunar_regolith()}, s);
  Rng rng(seed, 0, 0);
  for (int i = 0; i < count; ++i) {
    grain::GrainInit g;
    g.position = Vec3(rng.uniform(), rng.uniform(), rng.uniform()) * box;
    g.velocity = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * 200.0;
    g.radius = 0.5e-6 * (1.0 + rng.uniform());
    g.temperature = 200.0 + 100.0 * rng.uniform();
    dem.insert(g);
  }
  return dem;
}

struct Totals {
  Vec3 momentum = Vec3::Zero();
  double energy = 0.0, momentum_scale = 0.0;
};
// Real totals of the gas (F_N w_c per molecule; translational + rotational).
template <class Sim>
Totals gas_totals(const Sim& sim) {
  Totals t;
  const auto& store = sim.store();
  const auto& idx = sim.cell_index();
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) {
    const double w = sim.settings().weight * sim.weight_factor(c);
    for (Index i = idx.begin(c); i < idx.end(c); ++i) {
      const double m = sim.mixture()[static_cast<std::size_t>(store.species(i))].mass;
      const Vec3 v = store.velocity_vec(i);
      t.momentum += w * m * v;
      t.momentum_scale += w * m * v.norm();
      t.energy += w * (0.5 * m * v.squaredNorm() + store.rotational_energy_of(i));
    }
  }
  return t;
}
// Real totals of the grains: W (m v, 1/2 m v^2 + m c_p T).
template <class D>
Totals grain_totals(const D& dem, double w) {
  Totals t;
  const auto& g = dem.grains();
  for (Index i = 0; i < g.size(); ++i) {
    const double m = g.mass(i);
    const double cp = dem.materials()[static_cast<std::size_t>(g.material(i))].specific_heat;
    t.momentum += w * m * g.velocity(i);
    t.momentum_scale += w * m * g.velocity(i).norm();
    t.energy += w * (0.5 * m * g.velocity(i).squaredNorm() + m * cp * g.temperature(i));
  }
  return t;
}

template <class Sim>
bool same_gas(const Sim& a, const Sim& b) {
  const auto& sa = a.store();
  const auto& sb = b.store();
  if (sa.size() != sb.size()) return false;
  const auto bytes = static_cast<std::size_t>(3 * sa.size()) * sizeof(double);
  return std::memcmp(sa.velocities().data(), sb.velocities().data(), bytes) == 0 &&
         std::memcmp(sa.positions().data(), sb.positions().data(), bytes) == 0;
}
template <class D>
bool same_grains(const D& a, const D& b) {
  const auto& ga = a.grains();
  const auto& gb = b.grains();
  if (ga.size() != gb.size()) return false;
  const auto bytes = static_cast<std::size_t>(3 * ga.size()) * sizeof(double);
  if (std::memcmp(ga.v_data(), gb.v_data(), bytes) != 0 || std::memcmp(ga.x_data(), gb.x_data(), bytes) != 0)
    return false;
  for (Index i = 0; i < ga.size(); ++i)
    if (ga.temperature(i) != gb.temperature(i)) return false;
  return true;
}

constexpr double parcel = 1e-4;  // real grains per simulated grain: grains' mass ~ 0.4 of the gas's

}  // namespace

TEST_CASE("what a user writes to couple a Dsmc and a Dem (docs/coupling.md)") {
  using namespace regolith;
  // -- the lines of docs/coupling.md --
  const gas::Mixture n2{{gas::species("N2"), 1.0}};
  const gas::CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(1e-4), {4, 4, 4});
  gas::Dsmc gas(grid, n2, gas::Vhs(n2), gas::LarsenBorgnakke(n2, false), gas::DsmcSettings{2e-8, 5e6, 1},
                gas::BoxBoundary::all(grid, gas::Face::periodic));
  gas.load({.number_density = 1e22, .temperature = 1000.0, .drift = Vec3(300.0, 0.0, 0.0)});
  grain::Dem<grain::NoContact> dem({grain::Material::lunar_regolith()},
                                   {.time_step = 1e-8, .domain = {Vec3::Zero(), Vec3::Constant(1e-4)}});
  dem.insert({.position = Vec3::Constant(5e-5), .velocity = Vec3(0.0, 50.0, 0.0), .radius = 1e-6});
  coupling::Coupler coupled(gas, dem, coupling::TwoWay<coupling::WithHeat>{.settings = {.parcel_weight = 1e-4}});
  coupled.run(20, [](auto& c) { (void)c.ledger().kicks; });  // 20 gas steps of 2 DEM sub-steps
  // -- end --
  CHECK(coupled.ledger().steps == 20);
  CHECK(coupled.ledger().sub_steps == 2);
  CHECK(coupled.ledger().kicks == 40u);
  CHECK(dem.time() == rel(20 * 2e-8, 1e-12));
  CHECK(gas.time() == rel(20 * 2e-8, 1e-12));
  CHECK(dem.grains().velocity(0).x() > 0.0);  // dragged along the gas drift
}

TEST_CASE("periodic box, TwoWay with heat: momentum and energy of gas + grains + pending conserved to round-off") {
  // 2000 N2 molecules (rotation excited) in 64 cells and 1000 grains (~16 per cell) of
  // 0.5-1 um, parcel weight 1e-4: the grains' mass is ~0.4 of the gas's, so the exchange
  // moves ~1 % of the energy over the run (checked below, so the assertions have teeth).
  auto gas = make_box_gas(7);
  auto dem = make_box_grains(1000, dt_gas, 8);
  coupling::Coupler coupled(gas, dem, coupling::TwoWay<coupling::WithHeat>{.settings = {.parcel_weight = parcel}});
  const Totals g0 = gas_totals(gas), p0 = grain_totals(dem, parcel);
  const Vec3 mom0 = g0.momentum + p0.momentum;
  const double e0 = g0.energy + p0.energy;
  coupled.run(long_run);
  const Totals g1 = gas_totals(gas), p1 = grain_totals(dem, parcel);
  const coupling::CellSource owed = coupled.owed();  // pending (usually empty)
  const Vec3 mom1 = g1.momentum + p1.momentum + owed.impulse;
  const double e1 = g1.energy + p1.energy - owed.grain_energy;
  const double scale = g0.momentum_scale + p0.momentum_scale;
  const double drift_p = (mom1 - mom0).norm() / scale, drift_e = std::abs(e1 / e0 - 1.0);
  MESSAGE("1e4 coupled steps: momentum drift " << drift_p << " of sum m|v|, energy drift " << drift_e);
  // Measured (Release, 1e4 steps): momentum 3.8e-15, energy 5.9e-15 relative. Bound: 1e-12.
  CHECK(drift_p < 1e-12);
  CHECK(drift_e < 1e-12);
  // Teeth: the grains took a noticeable share of momentum and energy.
  CHECK((p1.momentum - p0.momentum).norm() > 1e-4 * scale);
  CHECK(std::abs(p1.energy - p0.energy) > 1e-4 * e0);
  CHECK(coupled.ledger().kicks == 1000u * static_cast<std::uint64_t>(long_run));
  CHECK(coupled.ledger().outside == 0u);
  CHECK(coupled.ledger().min_phi > 0.99);
}

namespace {
// ---- a radially weighted axisymmetric cylinder: N2 + Ar, 1000 grains of 50 um ----
auto make_cylinder_gas() {
  using namespace regolith::gas;
  const Mixture mix{{species("N2"), 0.7}, {species("Ar"), 0.3}};
  AxisymmetricGrid grid(0.0, 0.2, 0.1, {4, 5}, /*radial_weighting=*/true);
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix, false), DsmcSettings{1e-6, 1e14, 5}, BoxWalls(grid, Specular{}));
  sim.load(GasState{.number_density = 1e20, .temperature = 800.0, .drift = Vec3(300.0, 0.0, 0.0)});
  return sim;
}
BoxDem make_cylinder_grains(int count, double dt) {
  grain::DemSettings s;
  s.time_step = dt;
  s.domain.lo = Vec3(0.0, -0.1, -0.1);
  s.domain.hi = Vec3(0.2, 0.1, 0.1);
  BoxDem dem({grain::Material::lunar_regolith()}, s);
  Rng rng(9, 0, 0);
  for (int i = 0; i < count; ++i) {
    grain::GrainInit g;
    const double r = 0.095 * std::sqrt(rng.uniform()), phi = 2.0 * std::numbers::pi * rng.uniform();
    g.position = Vec3(0.01 + 0.18 * rng.uniform(), r * std::cos(phi), r * std::sin(phi));
    g.velocity = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * 40.0;
    g.radius = 50e-6;
    dem.insert(g);
  }
  return dem;
}
}  // namespace

TEST_CASE(
    "weighted axisymmetric mixture: each exchange conserves axial momentum and energy of gas + grains + pending") {
  // Radial weighting clones and removes molecules in the gas step, which conserves neither
  // momentum nor energy by itself; so what is asserted is the exchange. Per coupled step:
  //   [gas real axial momentum after exchange() - before advance_grains()]
  // + [grains' W m v_x after advance_grains() - before]
  // + [pending axial impulse after exchange() - before advance_grains()] = 0,
  // and the same for the energy (gas translational + rotational, F_N w_c weighted; grains
  // W (m v^2/2 + m c_p T); pending energy owed to the gas), to round-off relative to the
  // gas's sum F_N w_c m |v| and to the total energy (the grains' m c_p T is 14 times the gas
  // energy here, and its sum's round-off is the largest term), at every one of 303 steps of
  // 3 DEM sub-steps.
  auto gas = make_cylinder_gas();
  auto dem = make_cylinder_grains(1000, 1e-6 / 3.0);
  coupling::Coupler coupled(gas, dem, coupling::TwoWay<coupling::WithHeat>{});
  double worst_p = 0.0, worst_e = 0.0, moved_p = 0.0, moved_e = 0.0;
  const int steps = static_cast<int>(long_run / 33);  // 303 (30 under the sanitizers)
  for (int step = 0; step < steps; ++step) {
    const Totals g0 = gas_totals(gas), p0 = grain_totals(dem, 1.0);
    const coupling::CellSource o0 = coupled.owed();
    coupled.advance_grains();
    const Totals p1 = grain_totals(dem, 1.0);
    coupled.exchange();
    const Totals g1 = gas_totals(gas);
    const coupling::CellSource o2 = coupled.owed();
    const double rp =
        (g1.momentum.x() - g0.momentum.x()) + (p1.momentum.x() - p0.momentum.x()) + (o2.impulse.x() - o0.impulse.x());
    const double re = (g1.energy - g0.energy) + (p1.energy - p0.energy) - (o2.grain_energy - o0.grain_energy);
    worst_p = std::max(worst_p, std::abs(rp) / g0.momentum_scale);
    worst_e = std::max(worst_e, std::abs(re) / (g0.energy + p0.energy));
    moved_p += std::abs(p1.momentum.x() - p0.momentum.x()) / g0.momentum_scale / steps;
    moved_e += std::abs(p1.energy - p0.energy) / g0.energy / steps;
    coupled.advance_gas();
  }
  MESSAGE("axisymmetric exchange, worst of " << steps << " steps: axial momentum " << worst_p << ", energy " << worst_e
                                             << "; exchanged per step " << moved_p << ", " << moved_e);
  // Measured: 4.1e-15 and 3.4e-15 at the worst step. Bound 1e-14.
  CHECK(worst_p < 1e-14);
  CHECK(worst_e < 1e-14);
  CHECK(moved_p > 1e-8);  // the exchange per step (measured 4.5e-7, 7.1e-7) is far above the residual
  CHECK(moved_e > 1e-8);
  CHECK(coupled.ledger().sub_steps == 3);
  CHECK(coupled.ledger().kicks > 0u);
}

TEST_CASE("one kick per gas step (kick_every = 0, the reference's eq. 6) is as exact, with fewer kicks") {
  auto gas = make_box_gas(17);
  auto dem = make_box_grains(500, dt_gas / 4.0, 18);
  coupling::Coupler coupled(
      gas, dem, coupling::TwoWay<coupling::WithHeat>{.settings = {.parcel_weight = parcel, .kick_every = 0}});
  const Totals g0 = gas_totals(gas), p0 = grain_totals(dem, parcel);
  coupled.run(200);
  const Totals g1 = gas_totals(gas), p1 = grain_totals(dem, parcel);
  const coupling::CellSource owed = coupled.owed();
  const double scale = g0.momentum_scale + p0.momentum_scale;
  CHECK((g1.momentum + p1.momentum + owed.impulse - g0.momentum - p0.momentum).norm() < 1e-13 * scale);
  CHECK(std::abs((g1.energy + p1.energy - owed.grain_energy) / (g0.energy + p0.energy) - 1.0) < 1e-13);
  CHECK((p1.momentum - p0.momentum).norm() > 1e-6 * scale);  // the grains did take momentum
  CHECK(coupled.ledger().sub_steps == 4);
  CHECK(coupled.ledger().kicks == 500u * 200u);  // one per grain and gas step, not four
  CHECK(dem.step_count() == 800);
}

TEST_CASE("OneWay leaves the gas bitwise as a run without grains; Uncoupled leaves the grains as a bare Dem run") {
  SUBCASE("OneWay") {
    auto bare = make_box_gas(3);
    auto gas = make_box_gas(3);
    auto dem = make_box_grains(300, dt_gas / 2.0, 4);
    const Vec3 v0 = dem.grains().velocity(0);
    coupling::Coupler coupled(gas, dem, coupling::OneWay<coupling::WithHeat>{.settings = {.parcel_weight = 1e3}});
    coupled.run(50);
    bare.run(50);
    CHECK(same_gas(bare, gas));
    CHECK(coupled.exchange().energy == 0.0);
    CHECK((dem.grains().velocity(0) - v0).norm() > 1e-6);  // the gas did act on the grains
  }
  SUBCASE("Uncoupled") {
    auto gas = make_box_gas(3);
    auto dem = make_box_grains(300, dt_gas / 2.0, 4);
    auto bare = make_box_grains(300, dt_gas / 2.0, 4);
    coupling::Coupler coupled(gas, dem, coupling::Uncoupled{});
    coupled.run(50);
    bare.run(100);
    CHECK(same_grains(bare, dem));
    CHECK(coupled.ledger().kicks == 0u);
  }
}

TEST_CASE("the grains may read the gas's time averages (DsmcMeanView) instead of its instantaneous moments") {
  auto gas = make_box_gas(5);
  auto dem = make_box_grains(100, dt_gas, 6);
  gas.start_sampling(2);
  using Gas = decltype(gas);
  coupling::Coupler<Gas, BoxDem, coupling::TwoWay<>, gas::DsmcMeanView<Gas>> coupled(
      gas, dem, coupling::TwoWay<>{.settings = {.parcel_weight = parcel}});
  // Before the first completed batch the view has no state: its error comes through.
  CHECK_THROWS_AS(coupled.step(), invalid_argument);
  gas.run(2);
  coupled.run(4);
  CHECK(coupled.ledger().kicks + coupled.ledger().outside + coupled.ledger().in_empty_cells == 400u);
  CHECK(coupled.ledger().kicks > 300u);
}

TEST_CASE("TwoWay with heat: 1 and 2 threads give bitwise the same gas and grains") {
  // Above the parallel thresholds: 3000 grains (> 2048), ~20000 molecules (> 16384).
  const auto run = [](int threads) {
    ScopedThreads scope(threads);
    using namespace regolith::gas;
    const Mixture mix{{species("N2"), 1.0}};
    CartesianGrid3 grid(Vec3::Zero(), Vec3::Constant(box), {8, 8, 8});
    auto gas = Dsmc(grid, mix, Vhs(mix), LarsenBorgnakke(mix, false), DsmcSettings{dt_gas, 1e22 * 1e-12 / 20000.0, 11},
                    BoxBoundary::all(grid, Face::periodic));
    gas.load(GasState{.number_density = n_gas, .temperature = 1000.0, .drift = Vec3(300.0, 0.0, 0.0)});
    auto dem = make_box_grains(3000, dt_gas / 2.0, 12);
    coupling::Coupler coupled(gas, dem, coupling::TwoWay<coupling::WithHeat>{.settings = {.parcel_weight = parcel}});
    coupled.run(5);
    return std::pair{
        std::vector<double>(gas.store().velocities().data(), gas.store().velocities().data() + 3 * gas.store().size()),
        std::vector<double>(dem.grains().v_data(), dem.grains().v_data() + 3 * dem.grains().size())};
  };
  const auto one = run(1), two = run(2);
  CHECK(one.first.size() > 16384 * 3);
  CHECK(one.first == two.first);
  CHECK(one.second == two.second);
}

namespace {
// A uniform gas filling all space: one cell, Cartesian frame.
struct UniformGas {
  gas::CellState s;
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return 1; }
  [[nodiscard]] gas::CellState state(std::uint32_t) const { return s; }
  [[nodiscard]] std::optional<std::uint32_t> cell_of(const Vec3& p) const noexcept {
    return std::isfinite(p.sum()) ? std::optional<std::uint32_t>(0) : std::nullopt;
  }
  [[nodiscard]] Vec3 to_cell_frame(const Vec3&, const Vec3& v) const noexcept { return v; }
  [[nodiscard]] Vec3 from_cell_frame(const Vec3&, const Vec3& v) const noexcept { return v; }
};
static_assert(gas::GasView<UniformGas>);

constexpr double k_b = 1.380649e-23;
const double m_n2 = gas::species("N2").mass;

UniformGas uniform_n2(double n, double t, const Vec3& u) {
  UniformGas g;
  g.s.number_density = n;
  g.s.mass_density = n * m_n2;
  g.s.velocity = u;
  g.s.temperature = t;
  g.s.molecular_mass = m_n2;
  g.s.internal_dof = 2.0;
  g.s.volume = 1.0;
  g.s.molecule_weight = 1.0;
  g.s.molecules = 1e4;
  g.s.species_count = 1;
  g.s.mole_fraction[0] = 1.0;
  return g;
}
BoxDem one_grain(double radius, const Vec3& v, double t, double specific_heat, double dt) {
  grain::Material mat = grain::Material::lunar_regolith();
  mat.specific_heat = specific_heat;
  grain::DemSettings s;
  s.time_step = dt;
  s.domain.lo = Vec3::Constant(-1.0);
  s.domain.hi = Vec3::Constant(1.0);
  BoxDem dem({mat}, s);
  grain::GrainInit g;
  g.radius = radius;
  g.velocity = v;
  g.temperature = t;
  dem.insert(g);
  return dem;
}
}  // namespace

TEST_CASE("a grain in a uniform free-molecular gas relaxes on Epstein's time scale and to the recovery temperature") {
  // Independent closed forms (kinetic theory, not the code under test): at small slip the
  // drag of a diffusely re-emitting sphere is Epstein's,
  //   F = (4 pi / 3) a^2 n m c_bar (1 + (pi/8) sqrt(T_p/T)) (U - v),  c_bar = sqrt(8kT / (pi m)),
  // so tau_v = m_p / [(4 pi/3) a^2 n m c_bar (1 + pi/8 sqrt(T_p/T))]; at zero slip the
  // molecules striking the sphere (flux n c_bar / 4 per area) bring (2 + zeta/2) k T each and
  // leave with (2 + zeta/2) k T_p, so Q = pi a^2 alpha n c_bar k (4 + zeta)/2 (T - T_p) and
  // tau_T = m_p c_p / [pi a^2 n c_bar k (4 + zeta)/2]. The kick of each DEM step is explicit:
  // (1 - dt/tau)^N = e^{-N dt/tau (1 + dt/(2 tau) + ...)}, so with dt = tau/2000 the measured
  // e-folding time is tau (1 - 2.5e-4); the tolerance 1e-3 covers it and the O(S^2) = 6e-6 slip
  // dependence of the drag.
  const double n = 1e20, t_gas = 300.0, a = 5e-6;
  const double c_bar = std::sqrt(8.0 * k_b * t_gas / (std::numbers::pi * m_n2));
  const double m_p = 2700.0 * 4.0 / 3.0 * std::numbers::pi * a * a * a;
  SUBCASE("velocity: e-folding time tau_v") {
    const Vec3 u(0.6, -0.8, 0.0);  // |slip| = 1 m/s, S = 2.4e-3
    const double tau = m_p / (4.0 * std::numbers::pi / 3.0 * a * a * n * m_n2 * c_bar * (1.0 + std::numbers::pi / 8.0));
    const auto field = uniform_n2(n, t_gas, u);
    auto dem = one_grain(a, Vec3::Zero(), t_gas, 840.0, tau / 2000.0);
    coupling::FieldCoupler grains(field, dem, coupling::OneWay<coupling::WithHeat>{});
    grains.advance(tau);
    const double slip = (u - dem.grains().velocity(0)).norm();
    const double tau_measured = -tau / std::log(slip / 1.0);
    MESSAGE("tau_v closed form " << tau << " s, measured " << tau_measured);
    CHECK(tau_measured == rel(tau, 1e-3));
    CHECK(grains.ledger().sub_steps == 2000);
    CHECK(grains.ledger().kicks == 2000u);
    // the direction: along U - v, no transverse component
    CHECK(std::abs(dem.grains().velocity(0).z()) == 0.0);
    CHECK(dem.grains().velocity(0).normalized().dot(u.normalized()) == rel(1.0, 1e-12));
  }
  SUBCASE("temperature at zero slip: e-folding time tau_T") {
    const double zeta = 2.0, cp = 840.0;
    const double tau = m_p * cp / (std::numbers::pi * a * a * n * c_bar * k_b * (4.0 + zeta) / 2.0);
    const auto field = uniform_n2(n, t_gas, Vec3::Zero());
    auto dem = one_grain(a, Vec3::Zero(), 200.0, cp, tau / 2000.0);
    coupling::FieldCoupler grains(field, dem, coupling::OneWay<coupling::WithHeat>{});
    grains.advance(tau);
    const double tau_measured = -tau / std::log((t_gas - dem.grains().temperature(0)) / (t_gas - 200.0));
    MESSAGE("tau_T closed form " << tau << " s, measured " << tau_measured);
    CHECK(tau_measured == rel(tau, 1e-3));
  }
  SUBCASE("NoHeat: the temperature stays") {
    const auto field = uniform_n2(n, t_gas, Vec3::Zero());
    auto dem = one_grain(a, Vec3::Zero(), 200.0, 840.0, 1e-3);
    coupling::FieldCoupler grains(field, dem, coupling::OneWay<coupling::NoHeat>{});
    grains.advance(1.0);
    CHECK(dem.grains().temperature(0) == 200.0);
  }
  SUBCASE("recovery temperature at finite slip") {
    // S ~ 1: with c_p = 0.1 J/(kg K) the grain's thermal time (~1e-3 s) is ~3000 times
    // shorter than its velocity relaxation, so it sits at T_r(S) of its current slip; the lag
    // tau_T dT_r/dt is ~1e-4 of T_r - T. Asserted: within 1e-3 of T_r - T.
    const Vec3 u(400.0, 0.0, 0.0);
    const double cp = 0.1;
    const double tau_t = m_p * cp / (std::numbers::pi * a * a * n * c_bar * k_b * 3.0);
    const auto field = uniform_n2(n, t_gas, u);
    auto dem = one_grain(a, Vec3::Zero(), t_gas, cp, tau_t / 50.0);
    coupling::FieldCoupler grains(field, dem, coupling::OneWay<coupling::WithHeat, coupling::TabulatedSphere>{});
    grains.advance(30.0 * tau_t);
    const double s = (u - dem.grains().velocity(0)).norm() / std::sqrt(2.0 * k_b * t_gas / m_n2);
    const double t_r = coupling::recovery_temperature(t_gas, s, 2.0);
    MESSAGE("S = " << s << ", T_r = " << t_r << " K, grain " << dem.grains().temperature(0) << " K");
    CHECK(s > 0.9);
    CHECK(t_r - t_gas > 50.0);
    CHECK(std::abs(dem.grains().temperature(0) - t_r) < 1e-3 * (t_r - t_gas));
  }
}

TEST_CASE("bad input to the coupler is named") {
  auto gas = make_box_gas(1);
  auto dem = make_box_grains(10, dt_gas, 2);
  const auto message_of = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const invalid_argument& e) {
      return e.what();
    }
    return "no invalid_argument";
  };
  using TW = coupling::TwoWay<coupling::WithHeat>;
  const auto make = [&](coupling::CouplingSettings s) {
    return [&gas, &dem, s] { coupling::Coupler c(gas, dem, TW{.settings = s}); };
  };
  CHECK(message_of(make({.parcel_weight = 0.0})).find("parcel_weight") != std::string::npos);
  CHECK(message_of(make({.parcel_weight = -1.0})).find("parcel_weight") != std::string::npos);
  CHECK(message_of(make({.parcel_weight = std::nan("")})).find("parcel_weight") != std::string::npos);
  CHECK(message_of(make({.accommodation = 1.5})).find("accommodation") != std::string::npos);
  CHECK(message_of(make({.sub_steps = -1})).find("sub_steps") != std::string::npos);
  CHECK(message_of(make({.limits = {.min_phi_squared = 1.0}})).find("min_phi_squared") != std::string::npos);
  CHECK(message_of(make({.return_dissipation = true})).find("dissipation account") != std::string::npos);
  CHECK(message_of([&] {
          coupling::Coupler c(gas, dem, coupling::OneWay<>{.settings = {.return_dissipation = true}});
        }).find("TwoWay") != std::string::npos);
  SUBCASE("a bad grain state found in the parallel force loop is rethrown, naming it") {
    dem.grains().temperature(3) = std::nan("");
    coupling::Coupler c(gas, dem, TW{});
    CHECK(message_of([&] { c.step(); }).find("grain.temperature") != std::string::npos);
  }
  SUBCASE("sources of the wrong size") {
    std::vector<coupling::CellSource> wrong(3);
    CHECK(message_of([&] {
            coupling::apply_cell_sources(gas, std::span<coupling::CellSource>(wrong));
          }).find("cell count") != std::string::npos);
  }
  SUBCASE("a frozen field's time span") {
    const auto field = uniform_n2(1e20, 300.0, Vec3::Zero());
    coupling::FieldCoupler f(field, dem, coupling::OneWay<>{});
    CHECK(message_of([&] { f.advance(0.0); }).find("time_span") != std::string::npos);
    CHECK(message_of([&] { f.advance(std::nan("")); }).find("time_span") != std::string::npos);
  }
  SUBCASE("grains outside the gas feel nothing and are counted") {
    dem.grains().set_position(0, Vec3(2.0 * box, 0.0, 0.0));
    coupling::Coupler c(gas, dem, TW{});
    c.step();
    CHECK(c.ledger().outside == 1u);
    CHECK(c.ledger().kicks == 9u);
  }
}

TEST_CASE("eq. 10: the energy two colliding grains dissipate goes into the gas (return_dissipation)") {
  // Two 10 um grains (LSD, e = 0.8, mu = 0.2) collide off-centre at 2 m/s inside the periodic
  // N2 box. Total energy = gas (translational + rotational) + W (kinetic incl. rotation +
  // elastic contact energy + m c_p T) + pending. Without returning the dissipation it falls
  // by W x the collision's loss; with it, it is conserved to the accuracy of the Dem's
  // account. Asserted: the residual is below 1e-2 of the loss (measured 2.8e-3).
  const auto run = [](bool give_back) {
    auto gas = make_box_gas(21);
    grain::DemSettings s;
    s.time_step = 2e-9;
    s.domain.lo = Vec3::Zero();
    s.domain.hi = Vec3::Constant(box);
    s.domain.periodic = {true, true, true};
    grain::Dem<grain::LinearSpringDashpot> dem({grain::Material::lunar_regolith()}, s);
    dem.insert({.position = Vec3(39.0e-6, 50e-6, 50e-6), .velocity = Vec3(1.0, 0, 0), .radius = 10e-6});
    dem.insert({.position = Vec3(61.0e-6, 54e-6, 50e-6), .velocity = Vec3(-1.0, 0, 0), .radius = 10e-6});
    dem.set_dissipation_account(true);
    const double w = 1e-2;
    coupling::Coupler coupled(
        gas, dem,
        coupling::TwoWay<coupling::WithHeat>{.settings = {.parcel_weight = w, .return_dissipation = give_back}});
    const auto total = [&] {
      const auto& g = dem.grains();
      double internal = 0.0;
      for (Index i = 0; i < g.size(); ++i) internal += g.mass(i) * 840.0 * g.temperature(i);
      return gas_totals(gas).energy + w * (dem.kinetic_energy() + dem.contact_energy() + internal) -
             coupled.owed().grain_energy;
    };
    const double ke0 = dem.kinetic_energy(), e0 = total();
    coupled.run(100);  // 2 us: contact at ~0.5 us, separated by ~0.7 us
    CHECK(dem.contact_count() == 0);
    const double loss = ke0 - dem.kinetic_energy();  // the collision's loss (drag's work is ~1e-5 of it)
    return std::tuple{(total() - e0) / (w * loss), coupled.ledger().dissipation_to_gas / (w * loss), loss / ke0};
  };
  const auto [kept, booked, loss_fraction] = run(true);
  const auto [lost, unbooked, unused] = run(false);
  (void)unused;
  MESSAGE("collision lost " << loss_fraction << " of its kinetic energy; energy residual / (W loss): returned " << kept
                            << " (booked " << booked << "), not returned " << lost);
  CHECK(loss_fraction > 0.1);  // e = 0.8 and friction: a real loss
  CHECK(std::abs(kept) < 1e-2);
  CHECK(lost == doctest::Approx(-1.0).epsilon(1e-2));
  CHECK(unbooked == 0.0);
}
