// The staged plume-surface scene at smoke scale (scene/plume_surface.hpp): a small H2O plume
// (0.4 m exit radius 1.6 m above a 200 K diffuse ground, 20 cm cells), 0.5 mm grains eroded
// by a power law calibrated to eq. 27, Table II contacts, lunar gravity. Checks invariants
// against values that do not come from the scene: eq. 27's rate (0.6392 kg/s at 4 m), exact
// mass and grain counts, the coupling's momentum and energy balance, the absence of stage 4
// with OneWay, a bitwise resume of stage 2.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <regolith/coupling.hpp>
#include <regolith/erosion.hpp>
#include <regolith/gas.hpp>
#include <regolith/grain.hpp>
#include <regolith/scene.hpp>
#include <string>
#include <vector>

#include "regolith_test.hpp"
#include "smoke_plume_surface.hpp"

using namespace regolith;

namespace {

constexpr double cell = 0.2, weight = 500.0;  // 20 cm cells, parcels of 500 real grains
using test::smoke::diameter;

auto make_gas(std::uint64_t seed = 7) { return test::smoke::make_gas(cell, 150.0, seed); }
auto make_dem() { return test::smoke::make_dem(); }

using Law = erosion::PowerLaw<>;

scene::Erosion<Law> erosion_setup() { return test::smoke::erosion_setup(weight, 11); }

template <class Scheme>
auto make_scene(Scheme scheme) {
  scheme.settings.parcel_weight = weight;
  return scene::PlumeSurface(make_gas(), make_dem(), scheme, erosion_setup());
}

scene::Stages smoke_stages() {
  scene::Stages s;
  s.plume = {.max_steps = 100, .sample_steps = 40, .batch_steps = 20};
  s.grains = {.max_time = 4e-3, .sample_time = 2e-3, .sample_every = 5};
  s.two_way = {.max_steps = 30, .sample_steps = 40, .batch_steps = 20};
  s.grains_again = {.max_time = 2e-3, .sample_time = 2e-3, .sample_every = 5};
  return s;
}

template <class Scene>
void check_grains_finite(const Scene& sc) {
  const auto& g = sc.dem().grains();
  for (Index i = 0; i < g.size(); ++i) {
    REQUIRE(g.position(i).allFinite());
    REQUIRE(g.velocity(i).allFinite());
    REQUIRE(std::isfinite(g.temperature(i)));
  }
}

template <class Scene>
void check_mass_ledger(const Scene& sc) {
  const scene::MassLedger m = sc.mass_ledger();
  CHECK(m.released_grains > 0);
  CHECK(m.released_grains == m.in_domain_grains + m.departed_grains);  // integers: exact
  CHECK(std::abs(m.imbalance()) <= 1e-12 * m.released);
  CHECK(std::abs(m.eroded - m.held - m.released) <= 1e-12 * m.eroded);
  // W real grains of rho pi d^3 / 6 per simulated grain.
  const double parcel = weight * 2700.0 * std::numbers::pi / 6.0 * diameter * diameter * diameter;
  CHECK(m.released == doctest::Approx(parcel * static_cast<double>(m.released_grains)).epsilon(1e-12));
  CHECK(m.held < parcel * static_cast<double>(sc.injector().rings().rings()));
  // The outflow ledger saw every departure the mass ledger counts.
  const scene::OutflowTotals out = sc.outflow().totals();
  CHECK(out.simulated == static_cast<std::uint64_t>(m.departed_grains));
  CHECK(out.mass == doctest::Approx(m.departed).epsilon(1e-12));
}

}  // namespace

TEST_CASE("PlumeSurface smoke: TwoWay stages 2-5 keep mass, momentum and energy books and stay finite") {
  auto sc = make_scene(coupling::TwoWay<coupling::WithHeat>{});
  const scene::Stages stages = smoke_stages();
  const auto& r2 = sc.run_plume(stages.plume);
  CHECK(r2.ran);
  CHECK(r2.molecules > 1000);
  // Eq. 27 read with h in km: 2.2 e^(-0.309 * 4) kg/s = 0.6392 kg/s (independent number).
  CHECK(r2.erosion_rate == doctest::Approx(2.2 * std::exp(-0.309 * 4.0)).epsilon(1e-12));
  CHECK(r2.erosion_rate == doctest::Approx(0.6392).epsilon(1e-4));
  CHECK(r2.erosion_coefficient > 0.0);
  // Rings beyond the erosion radius do not erode.
  const auto& rings = sc.injector().rings();
  for (std::size_t i = 0; i < rings.rings(); ++i)
    if (rings.edges[i + 1] > 2.0 + 1e-9) CHECK(sc.erosion_flux()[i] == 0.0);

  const auto& r3 = sc.run_grains(stages.grains);
  CHECK(r3.ran);
  // 4 ms of grains cannot balance release against departure over a 0.5 s window.
  CHECK_FALSE(r3.steady);
  CHECK(r3.transient_steps == 200);  // the whole max_time, at the 2e-5 s gas step
  check_grains_finite(sc);
  check_mass_ledger(sc);
  // Everything eroded in stage 3 came at eq. 27's rate over the stage's time.
  CHECK(sc.mass_ledger().eroded == doctest::Approx(r2.erosion_rate * r3.simulated_time).epsilon(1e-9));
  // Grains are blown away from the axis and heated by the wall jet.
  {
    const auto& g = sc.dem().grains();
    REQUIRE(g.size() > 20);
    double vr = 0, t = 0, ke0 = 0;
    for (Index i = 0; i < g.size(); ++i) {
      const Vec3 x = g.position(i), v = g.velocity(i);
      const double r = std::hypot(x[1], x[2]);
      vr += (x[1] * v[1] + x[2] * v[2]) / r;
      t += g.temperature(i);
      ke0 += 0.5 * g.mass(i) * v.squaredNorm();
    }
    vr /= static_cast<double>(g.size());
    t /= static_cast<double>(g.size());
    CHECK(vr > 1.0);   // [m/s] outward on average (they start at rest)
    CHECK(t > 200.0);  // released at 200 K, in gas at several hundred K
    CHECK(ke0 > 0.0);
    for (const auto& d : sc.departures()) CHECK(d.position.norm() > 0.0);
  }
  CHECK(r3.coupling.kicks > 0u);

  const std::uint64_t steps_before = static_cast<std::uint64_t>(sc.gas().step_count());
  const auto& r4 = sc.run_two_way(stages.two_way);
  CHECK(r4.ran);
  CHECK(static_cast<std::uint64_t>(sc.gas().step_count()) == steps_before + static_cast<std::uint64_t>(r4.steps));
  // The gas's axial momentum loss is the grains' gain (the axial component is frame-free):
  // grains + applied to the gas + still owed = 0, and the same for energy.
  const auto& l = r4.coupling;
  const double scale = l.impulse_to_grains.norm();
  REQUIRE(scale > 0.0);
  CHECK(std::abs(l.impulse_to_grains[0] + l.impulse_to_gas[0] + l.pending_impulse[0]) <= 1e-12 * scale);
  const double e_grains = l.work_on_grains + l.heat_to_grains;
  CHECK(std::abs(e_grains + l.energy_to_gas + l.pending_energy) <= 1e-12 * std::abs(e_grains));
  check_mass_ledger(sc);

  const auto& r5 = sc.run_grains_again(stages.grains_again);
  CHECK(r5.ran);
  for (int k = 2; k <= 5; ++k)
    MESSAGE("stage " << k << ": " << sc.report(k).steps << " steps, " << sc.report(k).wall_seconds << " s, "
                     << sc.report(k).grains << " grains, " << sc.report(k).molecules << " molecules");
  CHECK(&sc.current_field() == &sc.two_way_field());
  check_grains_finite(sc);
  check_mass_ledger(sc);
  // The grain phase on the gas grid is finite where grains were sampled.
  const auto& phase = sc.grain_phase(5);
  double grains_seen = 0;
  for (std::uint32_t c = 0; c < phase.cell_count(); ++c) {
    const auto f = phase.mean(c);
    grains_seen += f.grains;
    if (f.grains > 0) {
      CHECK(std::isfinite(f.volume_fraction));
      CHECK(std::isfinite(f.temperature));
    }
  }
  CHECK(grains_seen > 0);
}

TEST_CASE("PlumeSurface smoke: OneWay has no stage 4; the gas does not step after stage 2") {
  auto sc = make_scene(coupling::OneWay<coupling::NoHeat>{});
  scene::Stages stages = smoke_stages();
  stages.grains.max_time = 2e-3;
  sc.run(stages);
  CHECK_FALSE(sc.report(4).ran);
  CHECK(sc.report(4).coupling.steps == 0);
  CHECK(sc.gas().step_count() == sc.report(2).steps);
  CHECK(&sc.current_field() == &sc.plume_field());
  CHECK(sc.report(5).ran);
  check_mass_ledger(sc);
  // NoHeat: grains keep their release temperature.
  const auto& g = sc.dem().grains();
  for (Index i = 0; i < g.size(); ++i) CHECK(g.temperature(i) == 200.0);
}

TEST_CASE("PlumeSurface outputs: called after every stage in order, after after_stage; at_stage fires once") {
  auto sc = make_scene(coupling::OneWay<coupling::NoHeat>{});
  scene::Stages stages = smoke_stages();
  stages.grains.max_time = 2e-3;
  std::vector<std::string> calls;
  long long grains_at_3 = -1;
  sc.add_output([&](const auto&, const scene::StageReport& r) { calls.push_back("out" + std::to_string(r.stage)); });
  sc.add_output(scene::at_stage(3, [&](const auto& s) { grains_at_3 = s.dem().grains().size(); }));
  sc.run(stages, [&](const scene::StageReport& r) { calls.push_back("after" + std::to_string(r.stage)); });
  // Stage 4 is absent for OneWay, and still reports.
  CHECK(calls == std::vector<std::string>{"after2", "out2", "after3", "out3", "after4", "out4", "after5", "out5"});
  CHECK(grains_at_3 == sc.report(3).grains);  // the scene as stage 3 left it
  CHECK_THROWS_AS(static_cast<void>(scene::at_stage(6, [](const auto&) {})), invalid_argument);
}

TEST_CASE("PlumeSurface: stage 2 saved and resumed gives the same field and the same grains, bitwise") {
  const auto path = std::filesystem::temp_directory_path() / "regolith_test_plume_surface_stage2.bin";
  scene::Stages stages = smoke_stages();
  stages.plume.max_steps = 60;
  stages.plume.sample_steps = 40;
  stages.grains.max_time = 1e-3;
  stages.grains.sample_time = 1e-3;
  auto a = make_scene(coupling::OneWay<coupling::WithHeat>{});
  a.run_plume(stages.plume);
  a.save_plume(path);
  auto b = make_scene(coupling::OneWay<coupling::WithHeat>{});
  CHECK(b.resume_plume(path).resumed);
  std::filesystem::remove(path);
  const auto& fa = a.plume_field();
  const auto& fb = b.plume_field();
  for (std::uint32_t k = 0; k < fa.column_count(); ++k) {
    const auto ca = fa.column(k), cb = fb.column(k);
    for (std::size_t c = 0; c < ca.size(); ++c) REQUIRE(std::memcmp(&ca[c], &cb[c], sizeof(double)) == 0);
  }
  CHECK(a.report(2).erosion_coefficient == b.report(2).erosion_coefficient);
  a.run_grains(stages.grains);
  b.run_grains(stages.grains);
  REQUIRE(a.dem().grains().size() == b.dem().grains().size());
  for (Index i = 0; i < a.dem().grains().size(); ++i) {
    CHECK(a.dem().grains().position(i) == b.dem().grains().position(i));
    CHECK(a.dem().grains().velocity(i) == b.dem().grains().velocity(i));
  }
}

TEST_CASE("PlumeSurface: bad set-ups are refused with the parameter named") {
  auto scheme = coupling::OneWay<>{};
  scheme.settings.parcel_weight = 2.0 * weight;  // differs from the injector's
  CHECK_THROWS_WITH_AS(scene::PlumeSurface(make_gas(), make_dem(), scheme, erosion_setup()),
                       doctest::Contains("parcel weight"), invalid_argument);
  auto e = erosion_setup();
  e.injector.grain_density = 3000.0;
  CHECK_THROWS_WITH_AS(
      scene::PlumeSurface(make_gas(), make_dem(), coupling::OneWay<>{.settings = {.parcel_weight = weight}}, e),
      doctest::Contains("grain_density"), invalid_argument);
  auto sc = make_scene(coupling::OneWay<>{});
  CHECK_THROWS_WITH_AS(sc.run_grains(), doctest::Contains("stage 2"), invalid_argument);
  scene::GrainStageSettings bad;
  bad.max_time = -1.0;
  CHECK_THROWS_WITH_AS(bad.validate(), doctest::Contains("max_time"), invalid_argument);
}

TEST_CASE("ReleaseBalance: steady when as much mass leaves as erosion releases, to the tolerance and Poisson noise") {
  // Bernoulli streams of 2 kg parcels over a 2000-interval window: ~1000 released. Equal rates:
  // the difference has sd sqrt(2 * 2000 * 0.25) = 32 parcels against an allowance of
  // 0.1 * 1000 + 3 sqrt(2000) = 234 (7 sd: no false failure). Departure at 0.3 (a 40 % deficit):
  // a difference of 400 +- 29 against 100 + 3 sqrt(1600) = 220 (6 sd: no false pass).
  auto feed = [](double p_departure) {
    scene::ReleaseBalance b(2000, 0.1, 3.0);
    Rng rng(3, 1);
    double released = 0.0, departed = 0.0;
    long long nr = 0, nd = 0;
    b.add(released, departed, nr, nd);
    for (int k = 0; k < 5000; ++k) {
      if (rng.uniform() < 0.5) released += 2.0, ++nr;
      if (rng.uniform() < p_departure) departed += 2.0, ++nd;
      b.add(released, departed, nr, nd);
      if (k + 1 < 2000) REQUIRE_FALSE(b.full());  // no verdict before a whole window
    }
    return b;
  };
  const scene::ReleaseBalance equal = feed(0.5), deficit = feed(0.3);
  CHECK(equal.full());
  CHECK(equal.balanced());
  CHECK(equal.released() == doctest::Approx(2.0 * 1000).epsilon(0.1));  // 2 kg x ~1000 (sd 22)
  CHECK(equal.duration(1e-3) == doctest::Approx(2.0));
  CHECK_FALSE(deficit.balanced());
  CHECK(deficit.departed() < 0.75 * deficit.released());
  CHECK_THROWS_WITH_AS(scene::ReleaseBalance(0, 0.1, 3.0), doctest::Contains("window"), invalid_argument);
  CHECK_THROWS_WITH_AS(scene::ReleaseBalance(10, 1.5, 3.0), doctest::Contains("tolerance"), invalid_argument);
}
