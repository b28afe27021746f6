// scene/grain_statistics.hpp against independent values: grains on straight lines crossing the
// cylinders r = R at times solved by hand (radial lines: r0 + v t = R; off-axis lines: the chord
// y = +-sqrt(R^2 - z^2)), the angle atan2(v_x, v_r) of the chosen velocities, fluxes and weighted
// means against hand sums, a Dem under lunar gravity against the projectile's closed form, the
// trajectory files read back, maximum heights of prescribed paths, the outflow ledger's sums, and
// bad input.
#include <doctest/doctest.h>

#include "bad_input.hpp"
#include "regolith_test.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <regolith/core/parallel.hpp>
#include <regolith/core/random.hpp>
#include <regolith/grain/dem.hpp>
#include <regolith/io/csv.hpp>
#include <regolith/io/vtk.hpp>
#include <regolith/scene/grain_statistics.hpp>
#include <string>
#include <vector>

namespace sc = regolith::scene;
namespace gr = regolith::grain;
using regolith::Index;
using regolith::Vec3;
using regolith::test::rel;

namespace {
constexpr double pi = std::numbers::pi;
constexpr double density = 3100.0;  // kg/m^3

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("regolith_test_" + name);
  std::filesystem::create_directories(dir);
  return dir.string();
}
Index add(gr::Grains& g, Vec3 x, Vec3 v, double radius = 0.5e-3, double temperature = 200.0) {
  return g.add({.position = x, .velocity = v, .radius = radius, .temperature = temperature}, density);
}
// Uniform motion over dt: x += v dt (the synthetic grains move on straight lines).
void advance(gr::Grains& g, double dt) {
  for (Index i = 0; i < g.size(); ++i) g.set_position(i, g.position(i) + dt * g.velocity(i));
}
// A point at height h, distance r from the axis, azimuth phi; a velocity (v_x, v_r) there.
Vec3 at(double h, double r, double phi) { return Vec3(h, r * std::cos(phi), r * std::sin(phi)); }
Vec3 moving(double vx, double vr, double phi) { return Vec3(vx, vr * std::cos(phi), vr * std::sin(phi)); }
const sc::CrossingRecord* find(const std::vector<sc::CrossingRecord>& r, std::uint64_t id, bool outward) {
  for (const auto& c : r)
    if (c.id == id && c.outward == outward) return &c;
  return nullptr;
}
}  // namespace

TEST_CASE("Crossings of r = R are found where the straight path meets the cylinder, with the exact time and angle") {
  sc::RadialCrossings rc({.radii = {15.0, 35.0}, .weight = 2.0});
  gr::Grains g;
  const double phi = 0.7, dt = 0.02;
  // id 0: radial line r = 12 + 100 t, height 1 + 10 t: crosses 15 m at t = 0.03, between the
  // observations at 0.02 and 0.04; v = (10, 100 cos phi, 100 sin phi): angle atan2(10, 100).
  add(g, at(1.0, 12.0, phi), moving(10.0, 100.0, phi), 0.5e-3, 250.0);
  // id 1: the chord y = -30 + 400 t at z = 5, height 2: inside the 15 m cylinder for
  // |y| < sqrt(200): in at t = (30 - sqrt 200)/400, out at (30 + sqrt 200)/400.
  add(g, Vec3(2.0, -30.0, 5.0), Vec3(0.0, 400.0, 0.0), 1e-3);
  // id 2: inward from 20 m to 10 m (r = 20 - 100 t): an inward crossing at t = 0.05 only.
  add(g, at(0.5, 20.0, -1.0), moving(0.0, -100.0, -1.0), 0.3e-3);
  rc.observe(g, 0.0);
  for (int k = 1; k <= 3; ++k) {
    advance(g, dt);
    if (k == 1) add(g, at(1.0, 20.0, 2.0), moving(0.0, 50.0, 2.0));  // id 3 appears outside 15 m
    rc.observe(g, k * dt);
  }
  // id 4 is inserted on R and first observed at 15.2 m: outside, no crossing either.
  add(g, at(1.0, 15.0, 0.3), moving(0.0, 10.0, 0.3));
  for (int k = 4; k <= 8; ++k) {
    advance(g, dt);
    rc.observe(g, k * dt);
  }
  const auto& r15 = rc.records(0);
  const auto* a = find(r15, 0, true);
  REQUIRE(a != nullptr);
  CHECK(a->time == rel(0.03, 1e-14));
  CHECK(a->height == rel(1.3, 1e-14));
  CHECK(a->radial_speed == rel(100.0, 1e-14));
  CHECK(a->vertical_speed == rel(10.0, 1e-14));
  CHECK(a->speed == rel(std::hypot(10.0, 100.0), 1e-14));
  CHECK(a->angle == rel(std::atan2(10.0, 100.0) * 180.0 / pi, 1e-14));  // 5.71 degrees
  CHECK(a->azimuth == rel(phi, 1e-14));
  CHECK(a->temperature == 250.0);
  CHECK(a->diameter == 1e-3);
  CHECK(a->mass == rel(density * 4.0 / 3.0 * pi * 0.125e-9, 1e-15));
  CHECK(a->weight == 2.0);
  const double chord = std::sqrt(200.0);
  const auto* b_in = find(r15, 1, false);
  const auto* b_out = find(r15, 1, true);
  REQUIRE(b_in != nullptr);
  REQUIRE(b_out != nullptr);
  CHECK(b_in->time == rel((30.0 - chord) / 400.0, 1e-13));
  CHECK(b_out->time == rel((30.0 + chord) / 400.0, 1e-13));
  CHECK(b_out->radial_speed == rel(400.0 * chord / 15.0, 1e-13));  // v . (y, z)/r at y = sqrt 200
  CHECK(b_in->radial_speed == rel(-400.0 * chord / 15.0, 1e-13));
  CHECK(b_out->angle == 0.0);
  CHECK(b_out->height == 2.0);
  const auto* c_in = find(r15, 2, false);
  REQUIRE(c_in != nullptr);
  CHECK(c_in->time == rel(0.05, 1e-14));
  CHECK(find(r15, 2, true) == nullptr);  // inward is not outward
  CHECK(std::abs(c_in->angle) == rel(180.0, 1e-14));
  for (const auto& c : r15) CHECK((c.id != 3 && c.id != 4));  // appeared outside, or on R
  CHECK(r15.size() == 4);                                     // 0 out, 1 in and out, 2 in
  // id 0 reaches 35 m at t = 0.23 > 0.16: nothing there yet.
  CHECK(rc.records(1).empty());

  const auto s = rc.summary(0, 0.0, 0.16);
  CHECK(s.outward == 2);
  CHECK(s.inward == 2);
  CHECK(s.outward_real == 4.0);
  const double m0 = g.mass(g.find(0)), m1 = g.mass(g.find(1)), m2 = g.mass(g.find(2));
  CHECK(s.outward_mass == rel(2.0 * m0 + 2.0 * m1, 1e-15));
  CHECK(s.net_mass_flux == rel((2.0 * m0 - 2.0 * m2) / 0.16, 1e-14));  // id 1 went in and out
}

TEST_CASE("Fluxes, counts and W-weighted distributions at a cylinder equal the hand sums") {
  const double W = 7.5, R = 15.0, dt = 0.01;
  sc::RadialCrossings rc({.radii = {R}, .weight = W, .speed_bins = 10, .speed_max = 500.0, .angle_bins = 18});
  gr::Grains g;
  // Six radial grains crossing at different times, sizes, speeds and angles; one crosses after
  // the window ends and is left out.
  struct Spec {
    double r0, vr, vx, radius;
  };
  const std::vector<Spec> specs{{14.5, 100.0, 10.0, 0.5e-3}, {14.0, 150.0, -5.0, 1e-3},  {13.0, 250.0, 30.0, 0.2e-3},
                                {14.9, 40.0, 2.0, 2e-3},     {12.0, 80.0, 20.0, 0.8e-3}, {10.0, 60.0, 0.0, 1e-3}};
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const double phi = 0.9 * static_cast<double>(k);
    add(g, at(1.0, specs[k].r0, phi), moving(specs[k].vx, specs[k].vr, phi), specs[k].radius);
  }
  rc.observe(g, 0.0);
  for (int k = 1; k <= 10; ++k) advance(g, dt), rc.observe(g, k * dt);
  const double window = 0.05;  // grain 5 crosses at 5/60 s = 0.083: outside
  double kg = 0.0, pr = 0.0, px = 0.0, sw = 0.0, swv = 0.0, swa = 0.0, vmax = 0.0;
  std::uint64_t n = 0;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const double t = (R - specs[k].r0) / specs[k].vr;
    if (t >= window) continue;
    ++n;
    const double m = g.mass(static_cast<Index>(k));  // no reorder: index = id
    kg += W * m, pr += W * m * specs[k].vr, px += W * m * specs[k].vx;
    const double v = std::hypot(specs[k].vx, specs[k].vr);
    sw += W, swv += W * v, swa += W * std::atan2(specs[k].vx, specs[k].vr) * 180.0 / pi;
    vmax = std::max(vmax, v);
  }
  REQUIRE(n == 5);
  const auto s = rc.summary(0, 0.0, window);
  CHECK(s.outward == n);
  CHECK(s.inward == 0);
  CHECK(s.outward_real == W * 5);
  CHECK(s.mass_flux == rel(kg / window, 1e-14));
  CHECK(s.radial_momentum_flux == rel(pr / window, 1e-13));
  CHECK(s.vertical_momentum_flux == rel(px / window, 1e-13));
  CHECK(s.net_radial_momentum_flux == rel(pr / window, 1e-13));
  CHECK(s.speed.weight == W * 5);
  CHECK(s.speed.mean == rel(swv / sw, 1e-13));
  CHECK(s.speed.max == rel(vmax, 1e-14));
  CHECK(s.angle.mean == rel(swa / sw, 1e-13));
  // speeds sorted: 40.05, 82.46, 100.5, 150.1, 251.8: the median (F reaches 1/2 at the 3rd of 5)
  CHECK(s.speed.p50 == rel(std::hypot(10.0, 100.0), 1e-14));
  CHECK(s.speed.p05 == rel(std::hypot(2.0, 40.0), 1e-14));
  CHECK(s.speed.p95 == rel(std::hypot(30.0, 250.0), 1e-14));
  CHECK(rc.quantile(0, sc::CrossingQuantity::speed, 0.4, 0.0, window) == rel(std::hypot(20.0, 80.0), 1e-14));
  // the whole record: all six
  CHECK(rc.summary(0).outward == 6);
  // by size: diameters in [1, 2) mm are grains 0 (1 mm, 100.5 m/s) and 4 (1.6 mm, 82.5 m/s)
  const auto mid = rc.summary(0, 0.0, window, {1e-3, 2e-3});
  CHECK(mid.outward == 2);
  CHECK(mid.mass_flux == rel(W * (g.mass(0) + g.mass(4)) / window, 1e-14));
  CHECK(mid.speed.max == rel(std::hypot(10.0, 100.0), 1e-14));
  CHECK(rc.quantile(0, sc::CrossingQuantity::speed, 0.0, 0.0, window, {1e-3, 2e-3}) ==
        rel(std::hypot(20.0, 80.0), 1e-14));
  CHECK(rc.histogram(0, sc::CrossingQuantity::speed, 0.0, window, {1e-3, 2e-3})[2] == W);
  // histogram: 50 m/s bins; 40 -> bin 0, 82.5 -> 1, 100.5 -> 2, 150.1 -> 3, 251.8 -> 5
  double outside = -1.0;
  const auto h = rc.histogram(0, sc::CrossingQuantity::speed, 0.0, window, {}, &outside);
  const std::vector<double> expected{W, W, W, W, 0, W, 0, 0, 0, 0};
  CHECK(h == expected);
  CHECK(outside == 0.0);

  const auto dir = scratch("grain_statistics_crossings");
  rc.write_histograms_csv(dir + "/histograms.csv", 0.0, window);
  rc.write_summary_csv(dir + "/summary.csv", 0.0, window);
  rc.write_summary_csv(dir + "/summary_by_size.csv", 0.0, window, {0.0, 1e-3, 1e-2});
  rc.write_records_csv(dir + "/records.csv");
  const auto t = regolith::io::read_csv(dir + "/histograms.csv");
  CHECK(t.rows.size() == 10 + 18);
  double total = 0.0;
  for (const auto& row : t.rows) total += row[t.column("real_fraction")];
  CHECK(total == rel(2.0, 1e-14));  // speed and angle fractions each sum to 1
  const auto sum = regolith::io::read_csv(dir + "/summary.csv");
  CHECK(sum.rows.at(0)[sum.column("mass_flux_kg_s")] == s.mass_flux);
  CHECK(regolith::io::read_csv(dir + "/records.csv").rows.size() == 6);
  const auto by_size = regolith::io::read_csv(dir + "/summary_by_size.csv");
  REQUIRE(by_size.rows.size() == 2);
  CHECK(by_size.rows[0][by_size.column("outward")] == 1.0);  // 0.4 mm
  CHECK(by_size.rows[1][by_size.column("outward")] == 4.0);
  if (rc.plot_histograms(dir + "/histograms.csv", dir + "/histograms.png"))
    CHECK(std::filesystem::file_size(dir + "/histograms.png") > 1000);
}

TEST_CASE("A weighted quantile inverts the weighted distribution function") {
  std::vector<std::pair<double, double>> v{{3.0, 1.0}, {1.0, 2.0}, {2.0, 3.0}};
  const auto d = sc::weighted_distribution(v);  // sorted: (1, 2) (2, 3) (3, 1); F = 2/6, 5/6, 1
  CHECK(d.weight == 6.0);
  CHECK(d.mean == rel(11.0 / 6.0, 1e-15));
  CHECK(d.min == 1.0);
  CHECK(d.max == 3.0);
  CHECK(d.p05 == 1.0);
  CHECK(d.p50 == 2.0);
  CHECK(d.p95 == 3.0);
  CHECK(sc::weighted_quantile_sorted(v, 1.0 / 3.0) == 1.0);  // F(1) = 1/3 reaches it
  CHECK(sc::weighted_quantile_sorted(v, 0.34) == 2.0);
  CHECK(sc::weighted_quantile_sorted(v, 0.0) == 1.0);
  CHECK(sc::weighted_quantile_sorted(v, 1.0) == 3.0);
  std::vector<std::pair<double, double>> empty;
  CHECK(std::isnan(sc::weighted_distribution(empty).mean));
}

TEST_CASE("A Dem under lunar gravity crosses 15 m when the projectile's closed form says") {
  // NoContact: uniform motion in (y, z), so r = r0 + v_r t exactly and the crossing time is
  // (R - r0) / v_r to round-off; gravity along -x: v_x = v_x0 - g t exactly (velocity Verlet is
  // exact for a constant force, and v_x is linear in t between steps), the height
  // x0 + v_x0 t - g t^2/2 within the chord's sag g dt^2 / 8 of the linear interpolation.
  const double g0 = regolith::lunar::surface_gravity_dem, dt = 1e-3, R = 15.0;
  gr::DemSettings ds;
  ds.time_step = dt;
  ds.domain = {Vec3(-50, -50, -50), Vec3(50, 50, 50)};
  gr::Dem<gr::NoContact, gr::VelocityVerlet, gr::Gravity> dem({gr::Material::lunar_regolith()}, ds, {}, {},
                                                              gr::Gravity{Vec3(-g0, 0.0, 0.0)});
  struct Launch {
    double h0, r0, phi, vx, vr;
  };
  const std::vector<Launch> launches{
      {0.5, 10.0, 0.0, 3.0, 100.0}, {1.0, 12.0, 2.5, 8.0, 55.0}, {0.2, 9.0, -1.2, 20.0, 130.0}};
  for (const auto& l : launches)
    dem.insert({.position = at(l.h0, l.r0, l.phi), .velocity = moving(l.vx, l.vr, l.phi), .radius = 0.5e-3});
  sc::RadialCrossings rc({.radii = {R}});
  sc::HeightProfile hp;
  rc.observe(dem);
  hp.observe(dem);
  for (int s = 0; s < 120; ++s) {
    dem.step();
    rc.observe(dem);
    hp.observe(dem);
  }
  REQUIRE(rc.records(0).size() == launches.size());
  double top = 0.0;
  for (std::size_t k = 0; k < launches.size(); ++k) {
    const auto& l = launches[k];
    const auto* c = find(rc.records(0), k, true);
    REQUIRE(c != nullptr);
    const double t = (R - l.r0) / l.vr;
    CHECK(c->time == rel(t, 1e-12));
    CHECK(std::abs(c->height - (l.h0 + l.vx * t - 0.5 * g0 * t * t)) <= 0.125 * g0 * dt * dt + 1e-12);
    CHECK(c->vertical_speed == rel(l.vx - g0 * t, 1e-11));
    CHECK(c->radial_speed == rel(l.vr, 1e-12));
    CHECK(c->angle == rel(std::atan2(l.vx - g0 * t, l.vr) * 180.0 / pi, 1e-11));
    // still rising at the end of the run (the apex comes at v_x0 / g >= 1.8 s): the highest
    // point is the last one
    const double t_end = dem.time();
    top = std::max(top, l.h0 + l.vx * t_end - 0.5 * g0 * t_end * t_end);
    CHECK(hp.max_height_of(k) == rel(l.h0 + l.vx * t_end - 0.5 * g0 * t_end * t_end, 1e-12));
  }
  CHECK(hp.max_height() == rel(top, 1e-12));
}

TEST_CASE("Counts and records do not depend on the thread count") {
  auto run = [](int threads) {
    regolith::ScopedThreads scoped(threads);
    regolith::Rng rng(11, 0, 0);
    gr::Grains g;
    for (int i = 0; i < 20000; ++i) {
      const double phi = 2.0 * pi * rng.uniform(), r = rng.uniform(0.0, 40.0);
      add(g, at(rng.uniform(0.0, 4.0), r, phi),
          Vec3(rng.uniform(-5.0, 5.0), rng.uniform(-300.0, 300.0), rng.uniform(-300.0, 300.0)));
    }
    sc::RadialCrossings rc;
    rc.observe(g, 0.0);
    for (int k = 1; k <= 10; ++k) advance(g, 1e-3), rc.observe(g, 1e-3 * k);
    return rc;
  };
  const auto a = run(1), b = run(2);
  for (std::size_t k = 0; k < a.radii(); ++k) {
    REQUIRE(a.records(k).size() == b.records(k).size());
    CHECK(a.records(k).size() > 100);
    for (std::size_t i = 0; i < a.records(k).size(); ++i) {
      CHECK(a.records(k)[i].id == b.records(k)[i].id);
      CHECK(a.records(k)[i].time == b.records(k)[i].time);
      CHECK(a.records(k)[i].speed == b.records(k)[i].speed);
    }
  }
}

TEST_CASE("Grains reordered or removed between observations keep their crossings by id") {
  sc::RadialCrossings rc({.radii = {15.0}});
  gr::Grains g;
  add(g, at(1.0, 14.0, 0.0), moving(0.0, 100.0, 0.0));  // id 0: crosses at t = 0.01
  add(g, at(1.0, 14.5, 1.0), moving(0.0, 100.0, 1.0));  // id 1: removed before it crosses
  add(g, at(1.0, 13.0, 2.0), moving(0.0, 100.0, 2.0));  // id 2: crosses at t = 0.02
  rc.observe(g, 0.0);
  advance(g, 0.004);
  const std::vector<Index> order{2, 0};  // reverse and drop id 1
  g.permute(order);
  rc.observe(g, 0.004);
  for (int k = 2; k <= 6; ++k) advance(g, 0.004), rc.observe(g, 0.004 * k);
  const auto& r = rc.records(0);
  REQUIRE(r.size() == 2);
  CHECK(find(r, 0, true)->time == rel(0.01, 1e-13));
  CHECK(find(r, 2, true)->time == rel(0.02, 1e-13));
}

TEST_CASE("Trajectories of chosen grains are recorded every n-th observation and read back as polylines") {
  gr::Grains g;
  for (int i = 0; i < 6; ++i) add(g, at(0.1 * i, 1.0 + i, 0.5 * i), moving(1.0, 10.0, 0.5 * i), 1e-4 * (1 + i));
  sc::TrajectoryRecorder tr({.max_lines = 2, .id_stride = 2, .every = 3});
  for (int k = 0; k < 10; ++k) {
    if (k == 5) add(g, at(0.0, 2.0, 0.0), Vec3::Zero());  // id 6: on the stride, but 2 lines are full
    tr.observe(g, 0.1 * k);
    advance(g, 0.1);
  }
  // observations 0, 3, 6, 9 recorded; ids 0 and 2 chosen
  REQUIRE(tr.lines().size() == 2);
  CHECK(tr.lines()[0].id == 0);
  CHECK(tr.lines()[1].id == 2);
  CHECK(tr.lines()[0].points.size() == 4);
  CHECK(tr.points() == 8);
  const auto& p = tr.lines()[1].points[2];  // id 2 at t = 0.6: r = 3 + 10 t, height 0.2 + t
  CHECK(p.time == rel(0.6, 1e-15));
  CHECK(std::hypot(p.position.y(), p.position.z()) == rel(9.0, 1e-14));
  CHECK(tr.lines()[1].diameter == rel(6e-4, 1e-15));

  const auto dir = scratch("grain_statistics_trajectories");
  tr.write_vtk(dir + "/meridian.vtk", dir + "/full.vtk");
  tr.write_csv(dir + "/trajectories.csv");
  const auto m = regolith::io::read_vtk(dir + "/meridian.vtk");
  CHECK(m.point_count == 8);
  CHECK(m.cell_count == 2);
  CHECK(m.scalars.at("id") == std::vector<double>{0.0, 2.0});
  CHECK(m.scalars.at("diameter_m")[1] == rel(6e-4, 1e-9));
  CHECK(m.scalars.at("time_s").size() == 8);
  CHECK(m.points[3 * 6 + 0] == rel(9.0, 1e-9));  // line 2's third point: (r, height, 0)
  CHECK(m.points[3 * 6 + 1] == rel(0.8, 1e-9));
  CHECK(m.points[3 * 6 + 2] == 0.0);
  const auto f = regolith::io::read_vtk(dir + "/full.vtk");
  CHECK(f.point_count == 8);
  CHECK(f.points[3 * 6 + 0] == rel(0.8, 1e-9));
  CHECK(regolith::io::read_csv(dir + "/trajectories.csv").rows.size() == 8);

  // explicit ids; a removed grain ends its line, an id not inserted yet waits
  sc::TrajectoryRecorder by_id({.ids = {4, 1, 99}});
  by_id.observe(g, 10.0);
  const std::vector<Index> keep{0, 1, 2, 3, 5, 6};  // drops id 4
  g.permute(keep);
  by_id.observe(g, 11.0);
  CHECK(by_id.lines()[0].points.size() == 1);
  CHECK(by_id.lines()[0].ended);
  CHECK(by_id.lines()[1].points.size() == 2);
  CHECK(by_id.lines()[2].points.empty());
  CHECK(!by_id.lines()[2].ended);

  // a line stops at max_points
  sc::TrajectoryRecorder capped({.ids = {0}, .max_points = 3});
  for (int k = 0; k < 5; ++k) capped.observe(g, 20.0 + k);
  CHECK(capped.lines()[0].points.size() == 3);
  CHECK(capped.lines()[0].truncated);
}

TEST_CASE("The maximum height is the largest over grains and observations; its quantile that of per-grain maxima") {
  // 100 lofted grains, grain k rising to 0.1 (k + 1) m at observation k + 1 then falling, and
  // 50 grains resting in the bed at 1 mm; lofted_height 5 mm leaves the bed out.
  gr::Grains g;
  for (int k = 0; k < 150; ++k) add(g, at(1e-3, 1.0 + 0.2 * k, 0.0), Vec3::Zero());
  sc::HeightProfile hp({.lofted_height = 5e-3, .radial_edges = {0.0, 10.0, 20.0, 40.0}});
  for (int obs = 0; obs <= 101; ++obs) {
    for (int k = 0; k < 100; ++k) {
      const double h = obs <= k + 1 ? 0.1 * obs : 0.1 * (k + 1) - 0.05 * (obs - k - 1);
      g.set_position(k, at(std::max(h, 1e-3), 1.0 + 0.2 * k, 0.0));
    }
    hp.observe(g, obs);
  }
  CHECK(hp.max_height() == rel(10.0, 1e-14));
  CHECK(hp.max_height_id() == 99);
  CHECK(hp.max_height_time() == 100.0);
  CHECK(hp.grains_seen() == 150);
  CHECK(hp.grains_lofted() == 100);
  CHECK(hp.max_height_of(41) == rel(4.2, 1e-14));
  CHECK(hp.max_height_of(120) == 1e-3);
  CHECK(std::isnan(hp.max_height_of(1000)));
  // per-grain maxima 0.1, ..., 10: F reaches 0.99 at the 99th, 9.9 m
  CHECK(hp.quantile(0.99) == rel(9.9, 1e-14));
  CHECK(hp.quantile(0.5) == rel(5.0, 1e-14));
  // envelope: r = 1 + 0.2 k; [0, 10) holds k <= 44 (max 4.5 m), [10, 20) k 45..94 (9.5 m),
  // [20, 40) k 95..99 (10 m) and the bed
  REQUIRE(hp.envelope().size() == 3);
  CHECK(hp.envelope()[0] == rel(4.5, 1e-14));
  CHECK(hp.envelope()[1] == rel(9.5, 1e-14));
  CHECK(hp.envelope()[2] == rel(10.0, 1e-14));
  const auto dir = scratch("grain_statistics_heights");
  hp.write_envelope_csv(dir + "/envelope.csv");
  CHECK(regolith::io::read_csv(dir + "/envelope.csv").rows.size() == 3);
}

TEST_CASE("The outflow ledger sums W m, W m v and kinetic energy per outlet and over a window") {
  const double W = 4.0;
  sc::OutflowLedger L(W);
  auto dep = [](int wall, double t, Vec3 x, Vec3 v, double m) {
    return gr::Departure{1, wall, t, x, v, Vec3::Zero(), 1e-3, m, 200.0};
  };
  const std::vector<gr::Departure> d{
      dep(2, 0.5, Vec3(1, 50, 0), Vec3(1, 100, 0), 1e-6), dep(2, 1.5, Vec3(1, 0, -50), Vec3(2, 3, -80), 2e-6),
      dep(0, 1.0, Vec3(0, 3, 4), Vec3(-5, 0, 0), 3e-6), dep(2, 2.5, Vec3(1, 0, 50), Vec3(0, 0, 60), 4e-6)};
  L.add(d);
  CHECK(L.outlets() == std::vector<int>{0, 2});
  const auto t2 = L.totals(2);
  CHECK(t2.simulated == 3);
  CHECK(t2.real == 3 * W);
  CHECK(t2.mass == rel(W * (1e-6 + 2e-6 + 4e-6), 1e-15));
  CHECK(t2.momentum.y() == rel(W * (1e-6 * 100 + 2e-6 * 3), 1e-15));
  CHECK(t2.radial_momentum == rel(W * (1e-6 * 100 + 2e-6 * 80 + 4e-6 * 60), 1e-15));
  CHECK(t2.kinetic_energy == rel(0.5 * W * (1e-6 * (1 + 1e4) + 2e-6 * (4 + 9 + 6400) + 4e-6 * 3600), 1e-15));
  const auto all = L.totals();
  CHECK(all.simulated == 4);
  CHECK(all.mass == rel(W * 1e-5, 1e-15));
  CHECK(L.totals(0).radial_momentum == 0.0);  // v_x only
  const auto r = L.rates(2, 0.0, 2.0);        // the first two of outlet 2
  CHECK(r.simulated == 2);
  CHECK(r.mass_flux == rel(W * 3e-6 / 2.0, 1e-15));
  CHECK(r.momentum_flux.z() == rel(W * 2e-6 * -80.0 / 2.0, 1e-15));
  CHECK(r.real_rate == 2 * W / 2.0);
  const auto dir = scratch("grain_statistics_outflow");
  L.write_csv(dir + "/outflow.csv", 0.0, 2.0);
  const auto csv = regolith::io::read_csv(dir + "/outflow.csv");
  CHECK(csv.rows.size() == 3);
  CHECK(csv.rows[2][csv.column("mass_kg")] == all.mass);
}

TEST_CASE("Grain statistics refuse bad input, naming the parameter") {
  using regolith::invalid_argument;
  CHECK_THROWS_NAMING(sc::RadialCrossings({.radii = {}}), invalid_argument, "CrossingSettings::radii");
  CHECK_THROWS_NAMING(sc::RadialCrossings({.radii = {15.0, -1.0}}), invalid_argument, "radii[1]");
  CHECK_THROWS_NAMING(sc::RadialCrossings({.radii = {15.0, 15.0}}), invalid_argument, "repeats");
  CHECK_THROWS_NAMING(sc::RadialCrossings({.weight = 0.0}), invalid_argument, "weight W");
  CHECK_THROWS_NAMING(sc::RadialCrossings({.angle_min = 10.0, .angle_max = 0.0}), invalid_argument, "angle_max");
  sc::RadialCrossings rc;
  gr::Grains g;
  rc.observe(g, 1.0);
  CHECK_THROWS_NAMING(rc.observe(g, 1.0), invalid_argument, "observation time");
  CHECK_THROWS_NAMING(rc.observe(g, std::nan("")), invalid_argument, "observation time");
  CHECK_THROWS_NAMING(rc.summary(0, 2.0, 1.0), invalid_argument, "window end");
  CHECK_THROWS_NAMING(rc.summary(3, 0.0, 1.0), invalid_argument, "crossing radius index");
  CHECK_THROWS_NAMING(rc.quantile(0, sc::CrossingQuantity::speed, 1.5, 0.0, 1.0), invalid_argument, "quantile p");
  CHECK_THROWS_NAMING(rc.summary(0), invalid_argument, "at least 2 observations");
  CHECK_THROWS_NAMING(rc.summary(0, 0.0, 1.0, {2e-3, 1e-3}), invalid_argument, "DiameterRange::max");
  CHECK_THROWS_NAMING(rc.summary(0, 0.0, 1.0, {-1.0}), invalid_argument, "DiameterRange::min");
  CHECK_THROWS_NAMING(rc.write_summary_csv("/nonexistent/x.csv", 0.0, 1.0, {1e-3}), invalid_argument, "diameter_edges");
  CHECK_THROWS_NAMING(sc::TrajectoryRecorder({.every = 0}), invalid_argument, "TrajectorySettings::every");
  CHECK_THROWS_NAMING(sc::TrajectoryRecorder({.max_lines = 0}), invalid_argument, "max_lines");
  CHECK_THROWS_NAMING(sc::TrajectoryRecorder({.max_points = 1}), invalid_argument, "max_points");
  CHECK_THROWS_NAMING(sc::TrajectoryRecorder({.ids = {3, 3}}), invalid_argument, "twice");
  CHECK_THROWS_NAMING(sc::HeightProfile({.radial_edges = {0.0, 5.0, 5.0}}), invalid_argument, "radial_edges[2]");
  CHECK_THROWS_NAMING(sc::HeightProfile({.lofted_height = -1.0}), invalid_argument, "lofted_height");
  CHECK_THROWS_NAMING(sc::OutflowLedger(-2.0), invalid_argument, "OutflowLedger weight W");
  sc::OutflowLedger L;
  const gr::Departure bad{0, -1, 0.0, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), 1e-3, 1e-6, 200.0};
  CHECK_THROWS_NAMING(L.add(bad), invalid_argument, "Departure::wall");
  const gr::Departure massless{0, 0, 0.0, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), 1e-3, 0.0, 200.0};
  CHECK_THROWS_NAMING(L.add(massless), invalid_argument, "Departure::mass");
  CHECK(L.departures() == 0);
  CHECK_THROWS_NAMING(L.rates(0, 1.0, 1.0), invalid_argument, "window end");
  CHECK_THROWS_NAMING(L.totals(-3), invalid_argument, "outlet index");
}
