// Save and resume of the staged scene after any stage (scene/checkpoint.hpp): the smoke scene
// (tests/support/smoke_plume_surface.hpp) with a TwoWay scheme and the ballistic hand-off, run
// once without stopping, and for k = 2, 3, 4 stopped after stage k, saved, and resumed by a NEW
// scene built the same way that runs the remaining stages: the final states are bitwise equal
// (grains, mass ledger, the last gas field, erosion fluxes, history, hand-off ledger). A scene
// that is not resumable (damaged file, other configuration) is refused and left unchanged.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regolith/coupling.hpp>
#include <regolith/erosion.hpp>
#include <regolith/gas.hpp>
#include <regolith/grain.hpp>
#include <regolith/scene.hpp>
#include <span>
#include <string>
#include <vector>

#include "regolith_test.hpp"
#include "smoke_plume_surface.hpp"

using namespace regolith;

namespace {

constexpr double cell = 0.2, weight = 500.0;

template <class Scheme = coupling::TwoWay<coupling::WithHeat>>
auto make_scene(std::uint64_t injector_seed = 11) {
  Scheme scheme;
  scheme.settings.parcel_weight = weight;
  return scene::PlumeSurface(test::smoke::make_gas(cell, 150.0, 7), test::smoke::make_dem(), scheme,
                             test::smoke::erosion_setup(weight, injector_seed),
                             scene::BallisticHandOff{scene::HandOffSettings{}});
}

scene::Stages short_stages() {
  scene::Stages s;
  s.plume = {.max_steps = 60, .sample_steps = 30, .batch_steps = 15};
  s.grains = {.max_time = 3e-3, .sample_time = 1e-3, .sample_every = 5};
  s.two_way = {.max_steps = 20, .sample_steps = 20, .batch_steps = 10};
  s.grains_again = {.max_time = 2e-3, .sample_time = 1e-3, .sample_every = 5};
  return s;
}

// The final state as numbers, compared with operator== (bitwise for doubles other than NaN
// and signed zeros, which these are not).
template <class Scene>
std::vector<double> final_state(const Scene& sc) {
  std::vector<double> v;
  const auto& g = sc.dem().grains();
  for (Index i = 0; i < g.size(); ++i) {
    v.push_back(static_cast<double>(g.id(i)));
    for (const Vec3& q : {g.position(i), g.velocity(i), g.angular_velocity(i)}) v.insert(v.end(), {q[0], q[1], q[2]});
    v.push_back(g.temperature(i));
  }
  const scene::MassLedger m = sc.mass_ledger();
  v.insert(v.end(), {m.eroded, m.held, m.released, m.in_domain, m.departed, double(m.released_grains),
                     double(m.in_domain_grains), double(m.departed_grains)});
  const gas::GasField& f = sc.current_field();
  for (std::uint32_t k = 0; k < f.column_count(); ++k)
    for (const double x : f.column(k)) v.push_back(x);
  for (const double x : sc.erosion_flux()) v.push_back(x);
  for (const auto& h : sc.history())
    v.insert(v.end(), {double(h.stage), h.time, h.molecules, h.grains, h.grain_kinetic_energy, h.departed});
  const scene::Ledger& l = sc.hand_off().ledger();
  for (const scene::Tally& t : {l.departed, l.landed, l.deposited, l.asset, l.escaped})
    v.insert(v.end(), {double(t.simulated), t.real, t.mass});
  v.push_back(static_cast<double>(sc.gas().store().size()));
  v.push_back(sc.gas().time());
  for (int stage = 2; stage <= 5; ++stage) {
    const scene::StageReport& r = sc.report(stage);
    v.insert(v.end(), {double(r.steps), double(r.grains), r.simulated_time, r.grain_kinetic_energy, r.erosion_rate});
  }
  return v;
}

}  // namespace

TEST_CASE("PlumeSurface: stopped after stage 2, 3 or 4, saved and resumed by a new scene, ends bitwise the same") {
  const scene::Stages stages = short_stages();
  auto whole = make_scene();
  whole.run(stages);
  REQUIRE(whole.stages_done() == 5);
  REQUIRE(whole.mass_ledger().released_grains > 20);  // grains are in play from stage 3 on
  const std::vector<double> want = final_state(whole);
  MESSAGE("uninterrupted run: " << whole.mass_ledger().released_grains << " grains released, "
                                << whole.departures().size() << " departed, " << whole.history().size()
                                << " history rows");

  for (const int k : {2, 3, 4}) {
    CAPTURE(k);
    const auto path =
        std::filesystem::temp_directory_path() / ("regolith_test_scene_checkpoint_" + std::to_string(k) + ".bin");
    {
      auto first = make_scene();
      first.run_plume(stages.plume);
      if (k >= 3) first.run_grains(stages.grains);
      if (k >= 4) first.run_two_way(stages.two_way);
      REQUIRE(first.stages_done() == k);
      first.save(path);
    }
    auto second = make_scene();
    CHECK(second.resume(path).stage == k);
    CHECK(second.stages_done() == k);
    std::vector<int> reported, resumed;
    second.run(stages, [&](const scene::StageReport& r) {
      reported.push_back(r.stage);
      if (r.resumed) resumed.push_back(r.stage);
    });
    CHECK(reported == std::vector<int>{2, 3, 4, 5});
    CHECK(static_cast<int>(resumed.size()) == k - 1);  // stages 2..k were read back
    const std::vector<double> got = final_state(second);
    REQUIRE(got.size() == want.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < got.size(); ++i) differing += std::memcmp(&got[i], &want[i], sizeof(double)) != 0;
    CHECK(differing == 0);
    CHECK(second.departures().size() == whole.departures().size());
    std::filesystem::remove(path);
  }
}

TEST_CASE("PlumeSurface with OneWay (no stage 4): saved after stage 3 or the absent stage 4, resumed, ends the same") {
  const scene::Stages stages = short_stages();
  using OneWay = coupling::OneWay<coupling::WithHeat>;
  auto whole = make_scene<OneWay>();
  whole.run(stages);
  CHECK_FALSE(whole.report(4).ran);
  const std::vector<double> want = final_state(whole);
  for (const int k : {3, 4}) {
    CAPTURE(k);
    const auto path = std::filesystem::temp_directory_path() /
                      ("regolith_test_scene_checkpoint_oneway_" + std::to_string(k) + ".bin");
    {
      auto first = make_scene<OneWay>();
      first.run_plume(stages.plume);
      first.run_grains(stages.grains);
      if (k == 4) first.run_two_way(stages.two_way);  // absent: only the stage counter moves
      REQUIRE(first.stages_done() == k);
      first.save(path);
    }
    auto second = make_scene<OneWay>();
    second.resume(path);
    second.run(stages);
    CHECK(second.stages_done() == 5);
    const std::vector<double> got = final_state(second);
    REQUIRE(got.size() == want.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < got.size(); ++i) differing += std::memcmp(&got[i], &want[i], sizeof(double)) != 0;
    CHECK(differing == 0);
    std::filesystem::remove(path);
  }
}

TEST_CASE("PlumeSurface::resume refuses a damaged file and another set-up, and leaves the scene unchanged") {
  const scene::Stages stages = short_stages();
  const auto path = std::filesystem::temp_directory_path() / "regolith_test_scene_checkpoint_bad.bin";
  {
    auto first = make_scene();
    first.run_plume(stages.plume);
    CHECK_THROWS_WITH_AS(first.resume(path), doctest::Contains("has run already"), invalid_argument);
    first.save(path);
  }
  std::vector<char> bytes;
  {
    std::ifstream is(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
  }
  REQUIRE(bytes.size() > 10000);
  for (const std::size_t at : {std::size_t{40}, bytes.size() / 3, bytes.size() / 2, bytes.size() - 30}) {
    CAPTURE(at);
    std::vector<char> bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x01);
    const auto damaged = std::filesystem::temp_directory_path() / "regolith_test_scene_checkpoint_damaged.bin";
    {
      std::ofstream os(damaged, std::ios::binary);
      os.write(bad.data(), static_cast<std::streamsize>(bad.size()));
    }
    auto sc = make_scene();
    CHECK_THROWS_WITH_AS(sc.resume(damaged), doctest::Contains("is damaged (checksum"), invalid_argument);
    CHECK(sc.stages_done() == 0);
    CHECK(sc.gas().store().size() == 0);
    std::filesystem::remove(damaged);
  }
  auto other = make_scene<>(12);  // another injector seed
  CHECK_THROWS_WITH_AS(other.resume(path), doctest::Contains("injector seed 11, this scene has 12"), invalid_argument);
  CHECK(other.stages_done() == 0);
  std::filesystem::remove(path);
}

TEST_CASE("The hand-off rebuilt from the departures in one call holds the bits of the one fed during the run") {
  // what resume relies on: BallisticHandOff::add accumulates grain by grain in input order, so
  // the batches the run happened to hand over do not change any sum
  scene::HandOffSettings s;
  s.asset = scene::AssetPlacement{};
  scene::BallisticHandOff during{s}, rebuilt{s};
  std::vector<scene::DepartingGrain> all;
  for (std::uint32_t k = 0; k < 600; ++k) {
    Rng rng(5, 0, k);
    scene::DepartingGrain g;
    g.id = k;
    g.position = Vec3(2.0 * rng.uniform(), 3.0 * (rng.uniform() - 0.5), 3.0 * (rng.uniform() - 0.5));
    g.velocity = Vec3(60.0 * rng.uniform(), 400.0 * (rng.uniform() - 0.5), 400.0 * (rng.uniform() - 0.5));
    g.time = 1e-3 * k;
    g.diameter = 1e-4 * (1.0 + 9.0 * rng.uniform());
    g.mass = 2700.0 * std::numbers::pi / 6.0 * g.diameter * g.diameter * g.diameter;
    g.weight = 500.0;
    all.push_back(g);
  }
  for (std::size_t b = 0; b < all.size();) {  // batches of 1, 2, 3, ... grains, as intervals hand them over
    const std::size_t n = std::min(all.size() - b, 1 + b % 7);
    during.add(std::span<const scene::DepartingGrain>(all.data() + b, n));
    b += n;
  }
  rebuilt.add(std::span<const scene::DepartingGrain>(all));
  const auto tally = [](const scene::Ledger& l) {
    std::vector<double> v;
    for (const scene::Tally& t : {l.departed, l.landed, l.deposited, l.asset, l.escaped})
      v.insert(v.end(), {double(t.simulated), t.real, t.mass});
    for (const scene::Tally& t : l.by_fate) v.insert(v.end(), {double(t.simulated), t.real, t.mass});
    return v;
  };
  CHECK(during.ledger().landed.simulated > 100);  // most land, some do not: both paths are exercised
  CHECK(during.ledger().departed.simulated == 600);
  CHECK(tally(during.ledger()) == tally(rebuilt.ledger()));
  const scene::DepositionMap& a = during.deposition();
  const scene::DepositionMap& b = rebuilt.deposition();
  std::size_t differing = 0;
  for (int sector = 0; sector < a.bins().sectors; ++sector)
    for (int size = 0; size < a.size_bins(); ++size)
      for (int ring = 0; ring < a.bins().distance_bins; ++ring)
        differing += a.mass(sector, size, ring) != b.mass(sector, size, ring) ||
                     a.grains(sector, size, ring) != b.grains(sector, size, ring);
  CHECK(differing == 0);
}
