// scene/hand_off.hpp against independent values: the flat-ground projectile (range v^2 sin 2theta /
// g, fall time sqrt(2h/g)) with the curvature correction derived from eq. 4.40, escape, the
// deposition map against annulus areas, the asset's hit fraction against its angular width and
// against brute-force rotation of the grain about the axis, exact mass bookkeeping, bad input.
#include <doctest/doctest.h>

#include "bad_input.hpp"
#include "regolith_test.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <regolith/core/parallel.hpp>
#include <regolith/core/random.hpp>
#include <regolith/io/csv.hpp>
#include <regolith/scene/hand_off.hpp>
#include <string>
#include <vector>

namespace sc = regolith::scene;
namespace ej = regolith::ejecta;
using regolith::Vec3;
using regolith::test::rel;

namespace {
constexpr double pi = std::numbers::pi;
const double rm = regolith::lunar::radius;
const double g_moon = regolith::lunar::gm / (rm * rm);  // 1.6247 m/s^2 (the brief's 1.62 rounded)

sc::DepartingGrain grain(Vec3 position, Vec3 velocity, double diameter = 1e-3, double weight = 1.0,
                         std::uint64_t id = 0) {
  sc::DepartingGrain g;
  g.id = id;
  g.position = position;
  g.velocity = velocity;
  g.diameter = diameter;
  g.mass = 2600.0 * pi / 6.0 * diameter * diameter * diameter;
  g.weight = weight;
  return g;
}
std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("regolith_test_" + name);
  std::filesystem::create_directories(dir);
  return dir.string();
}
// A grain rotated about the plume axis (x) by phi.
sc::DepartingGrain rotated(sc::DepartingGrain g, double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  g.position = Vec3(g.position.x(), c * g.position.y() - s * g.position.z(), s * g.position.y() + c * g.position.z());
  g.velocity = Vec3(g.velocity.x(), c * g.velocity.y() - s * g.velocity.z(), s * g.velocity.y() + c * g.velocity.z());
  return g;
}
}  // namespace

TEST_CASE("hand-off: a ground launch lands at the flat-ground range with eq. 4.40's curvature correction") {
  sc::BallisticHandOff h{sc::HandOffSettings{}};
  // Plume frame: x up. Launch from the axis at elevation theta along +y (bearing east by default).
  for (const double v : {2.0, 10.0, 40.0}) {
    for (const double theta : {0.2, pi / 4, 1.2}) {
      const auto o = h.follow(grain(Vec3::Zero(), Vec3(v * std::sin(theta), v * std::cos(theta), 0.0)));
      REQUIRE(o.fate == sc::Fate::landed);
      const double flat = v * v * std::sin(2.0 * theta) / g_moon;
      // 4.40: D = 2 r_m atan(2 nu s c / (1 - 2 nu s^2)), nu = v^2 / (2 g r_m), s = cos(theta) (zenith
      // sine): D / D_flat = 1 + eps + O(eps^2) with eps = 2 nu s^2 = v^2 cos^2(theta) / (g r_m).
      const double eps = v * v * std::cos(theta) * std::cos(theta) / (g_moon * rm);
      INFO("v = " << v << " theta = " << theta);
      CHECK(o.landing->distance / flat - 1.0 == rel(eps, 1e-3));
      CHECK(std::abs(o.landing->distance / flat - 1.0 - eps) < 10.0 * eps * eps + 1e-12);
      // Flight time 2 v sin(theta) / g times 1 + eps_T: to first order gravity weakens with height,
      // g (1 - 2 z / r_m), which lengthens the flight by (2/3) v_z^2 / (g r_m) (the mean height of the
      // arc is 2/3 of the apex), and the horizontal motion over the curved ground adds the centrifugal
      // v_h^2 / r_m, i.e. v_h^2 / (g r_m): eps_T = (v^2 / (g r_m)) (cos^2 theta + (2/3) sin^2 theta).
      const double t_flat = 2.0 * v * std::sin(theta) / g_moon, nu = v * v / (g_moon * rm);
      const double eps_t = nu * (std::cos(theta) * std::cos(theta) + 2.0 / 3.0 * std::sin(theta) * std::sin(theta));
      CHECK(std::abs(o.landing->time / t_flat - 1.0 - eps_t) < 10.0 * nu * nu + 1e-11);
      CHECK(o.landing->speed == rel(v, 1e-12));                // energy: lands at v
      CHECK(o.landing->zenith == rel(pi / 2 - theta, 1e-12));  // mirror symmetry
      CHECK(o.landing->bearing == rel(pi / 2, 1e-12));         // +y = east
    }
  }
}

TEST_CASE("hand-off: a horizontal departure at height h falls in sqrt(2h/g) over v sqrt(2h/g)") {
  sc::HandOffSettings s;
  s.frame.ground = -0.5;  // the ground plane at x = -0.5 m: heights are x + 0.5
  sc::BallisticHandOff h{s};
  for (const double height : {0.5, 2.0, 8.0}) {
    for (const double v : {1.0, 5.0, 30.0}) {
      const double r0 = 25.0, t0 = 3.0;
      auto g = grain(Vec3(height - 0.5, 0.0, r0), Vec3(0.0, 0.0, v));  // at r0 along +z, moving outward
      g.time = t0;
      const auto o = h.follow(g);
      REQUIRE(o.fate == sc::Fate::landed);
      const double t_fall = std::sqrt(2.0 * height / g_moon);
      // First-order corrections (as in the ground launch): from z'' = -g + (2g/r_m) z + v^2/r_m,
      // dz(T) = int (T - t) [(2g/r_m) z + v^2/r_m] dt = (5/6)(h/r_m) g T^2 + v^2 T^2 / (2 r_m), so
      // eps_T = (5/6) h/r_m + v^2/(2 g r_m); the ground distance r_m int L/r^2 dt with L = (r_m + h) v
      // and the mean height 2h/3 adds h/r_m - (4/3) h/r_m: eps_D = h/(2 r_m) + v^2/(2 g r_m).
      const double eps_t = 5.0 / 6.0 * height / rm + v * v / (2.0 * g_moon * rm);
      const double eps_d = 0.5 * height / rm + v * v / (2.0 * g_moon * rm);
      const double eps = height / rm + v * v / (g_moon * rm);
      INFO("h = " << height << " v = " << v);
      // Residual O(eps^2), plus ~1e-8 from the ejecta layer's closed forms at the apex (a horizontal
      // state is at its orbit's apex, where the height's root in distance is double: sqrt(ulp)).
      CHECK(std::abs((o.landing->time - t0) / t_fall - 1.0 - eps_t) <= 10.0 * eps * eps + 1e-7);
      CHECK(std::abs((o.landing->distance - r0) / (v * t_fall) - 1.0 - eps_d) <= 10.0 * eps * eps + 1e-7);
      // +z is 90 degrees left of +y (east): north.
      CHECK(std::abs(std::remainder(o.landing->bearing, 2.0 * pi)) < 1e-12);
      // Impact speed from energy: v^2 + 2 g h (to the same order).
      CHECK(o.landing->speed == rel(std::sqrt(v * v + 2.0 * g_moon * height), 10.0 * eps));
    }
  }
}

TEST_CASE("hand-off: at or above the escape speed a grain escapes, below it lands") {
  sc::BallisticHandOff h{sc::HandOffSettings{}};
  const double height = 3.0;
  const double v_esc_local = std::sqrt(2.0 * regolith::lunar::gm / (rm + height));  // at the grain
  for (const double zen : {0.0, 0.7, pi / 2}) {
    const Vec3 dir(std::cos(zen), std::sin(zen), 0.0);
    CHECK(h.follow(grain(Vec3(height, 40.0, 0.0), 1.001 * v_esc_local * dir)).fate == sc::Fate::escaped);
    CHECK(h.follow(grain(Vec3(height, 40.0, 0.0), (1.0 + 1e-9) * v_esc_local * dir)).fate == sc::Fate::escaped);
  }
  // Just below escape on a 45-degree launch: it comes back, far away but on the sphere.
  const auto o = h.follow(grain(Vec3(height, 40.0, 0.0), 0.999 * v_esc_local * Vec3(1, 1, 0).normalized()));
  REQUIRE(o.fate == sc::Fate::landed);
  CHECK(o.landing->distance > 0.0);
  CHECK(o.landing->distance < pi * rm);
  CHECK(std::isfinite(o.landing->time));
  // Horizontal just below escape: the grain is at its orbit's periapsis, 3 m up; it never lands.
  CHECK(h.follow(grain(Vec3(height, 40.0, 0.0), Vec3(0.0, 0.999 * v_esc_local, 0.0))).fate == sc::Fate::orbiting);
  // Falling faster than escape: not a grain from this ground; counted, never NaN.
  CHECK(h.follow(grain(Vec3(height, 40.0, 0.0), Vec3(-3000.0, 0, 0))).fate == sc::Fate::unbound_descending);
  // Below the ground plane, and at rest on it.
  CHECK(h.follow(grain(Vec3(-1e-3, 40.0, 0.0), Vec3(1, 1, 0))).fate == sc::Fate::below_surface);
  CHECK(h.follow(grain(Vec3(0.0, 40.0, 0.0), Vec3::Zero())).fate == sc::Fate::at_rest);
  // Horizontal at 1.5 x the circular speed at 100 km: periapsis there, never lands.
  const double r = rm + 1e5, vc = std::sqrt(regolith::lunar::gm / r);
  CHECK(h.follow(grain(Vec3(1e5, 0.0, 0.0), Vec3(0.0, 1.2 * vc, 0.0))).fate == sc::Fate::orbiting);
}

TEST_CASE("hand-off: a ring of known ranges lands in its annuli with mass / annulus area") {
  sc::HandOffSettings s;
  s.deposition.distance_min = 1.0;
  s.deposition.distance_max = 1e4;
  s.deposition.distance_bins = 40;  // 10 per decade: edges 10^(k/10)
  s.deposition.diameter_edges = {1e-4, 1e-3, 1e-2};
  s.deposition.sectors = 4;
  sc::BallisticHandOff h{s};
  // Targets at the geometric centres of annuli 5, 17, 29 (3.5, 55, 880 m): launched at 45 degrees
  // from the axis with v = sqrt(R g) (flat ground; the curvature correction, < 3e-4, moves them far
  // less than the +-12 % to the annulus edges). Bearings 10 + 90 k degrees put one in each sector.
  const int rings[] = {5, 17, 29};
  std::vector<sc::DepartingGrain> grains;
  std::uint64_t id = 0;
  for (const int ring : rings) {
    const double target = std::pow(10.0, (ring + 0.5) / 10.0), v = std::sqrt(target * g_moon);
    for (int k = 0; k < 4; ++k) {
      const double bearing = (10.0 + 90.0 * k) * pi / 180.0;
      const double theta = pi / 2 - bearing;  // site angle from +y (east), counter-clockwise
      const double d = ring == 17 ? 5e-3 : 5e-4;
      grains.push_back(
          grain(Vec3::Zero(), v / std::sqrt(2.0) * Vec3(1.0, std::cos(theta), std::sin(theta)), d, 3.0 + k, id++));
    }
  }
  grains.push_back(grain(Vec3::Zero(), Vec3(0.1, 0.1, 0.0), 5e-4, 1.0, id++));  // lands inside 1 m
  grains.push_back(grain(Vec3::Zero(), Vec3(0.1, 0.1, 0.0), 2e-2, 1.0, id++));  // outside the diameters
  h.add(grains);
  const auto& map = h.deposition();
  double landed = 0.0;
  for (std::size_t i = 0; i + 2 < grains.size(); ++i) {
    const auto& g = grains[i];
    const int ring = rings[i / 4], sector = static_cast<int>(i % 4), size = g.diameter > 1e-3 ? 1 : 0;
    const double kg = g.mass * g.weight;
    landed += kg;
    CHECK(map.mass(sector, size, ring) == rel(kg, 1e-15));
    CHECK(map.grains(sector, size, ring) == rel(g.weight, 1e-15));
    // Area of a quarter annulus: on the sphere 2 pi r_m^2 (cos(r0/r_m) - cos(r1/r_m)) / 4, which is the
    // flat pi (r1^2 - r0^2) / 4 to relative (r1/r_m)^2 / 12 < 1e-7 here.
    const double r0 = std::pow(10.0, ring / 10.0), r1 = std::pow(10.0, (ring + 1) / 10.0);
    // (the cosine difference written as 2 [sin^2(r1/2r_m) - sin^2(r0/2r_m)], which keeps its digits)
    const double s0 = std::sin(0.5 * r0 / rm), s1 = std::sin(0.5 * r1 / rm);
    const double sphere = 2.0 * pi * rm * rm * 2.0 * (s1 * s1 - s0 * s0) / 4.0;
    const double flat = pi * (r1 * r1 - r0 * r0) / 4.0;
    CHECK(map.area(ring) == rel(flat, 1e-7));
    CHECK(map.area(ring) == rel(sphere, 1e-12));
    CHECK(map.areal_mass(sector, size, ring) == rel(kg / flat, 1e-7));
  }
  const double outside = grains[grains.size() - 2].mass + grains.back().mass;
  CHECK(map.outside_mass() == rel(outside, 1e-15));
  CHECK(map.total_mass() == rel(landed + outside, 1e-14));
  CHECK(map.total_mass() == rel(h.ledger().deposited.mass, 1e-14));
  double in_bins = 0.0;
  for (int s4 = 0; s4 < 4; ++s4)
    for (int d = 0; d < 2; ++d)
      for (int r = 0; r < 40; ++r) in_bins += map.mass(s4, d, r);
  CHECK(in_bins == rel(landed, 1e-14));

  // CSV round trip: the mass column sums to the binned mass; the profile's total column is the
  // azimuthal average (kg / full annulus).
  const std::string dir = scratch("hand_off_map");
  map.write_csv(dir + "/deposition.csv");
  map.write_profile_csv(dir + "/profile.csv");
  const auto t = regolith::io::read_csv(dir + "/deposition.csv");
  double csv_mass = 0.0;
  for (const auto& row : t.rows) csv_mass += row[t.column("mass_kg")];
  CHECK(csv_mass == rel(landed, 1e-14));
  // The PNG through gnuplot where it is installed (the script is written either way).
  const bool plotted = map.plot_profile(dir + "/profile.csv", dir + "/profile.png");
  CHECK(std::filesystem::exists(dir + "/profile.png.gp"));
  if (plotted) CHECK(std::filesystem::file_size(dir + "/profile.png") > 0);
  const auto p = regolith::io::read_csv(dir + "/profile.csv");
  REQUIRE(p.rows.size() == 40);
  double ring17 = 0.0;
  for (int k = 0; k < 4; ++k) ring17 += grains[4 + k].mass * grains[4 + k].weight;
  CHECK(p.rows[17][p.column("kg_per_m2_total")] == rel(ring17 / (4.0 * map.area(17)), 1e-14));
}

TEST_CASE("hand-off: the asset's hit fraction is its angular width / 2 pi for a stream at its bearing") {
  // The 3 m radius, 4 m tall cylinder 100 m away at bearing 40 degrees. A low trajectory from the axis
  // (45-degree-free: tan(theta) = 0.06, range 150 m) is 1.9-2.1 m high over the footprint, so every
  // track through the footprint strikes the side, falling: the hit set of bearings is the field of
  // view of eq. 4.5, 2 asin(sin(a/r_m) / sin(D/r_m)) wide.
  sc::AssetPlacement a;
  a.distance = 100.0;
  a.bearing = 40.0 * pi / 180.0;
  const double fov = std::asin(std::sin(a.cylinder.radius / rm) / std::sin(a.distance / rm));
  const double theta = std::atan(0.06), range = 150.0, v = std::sqrt(range * g_moon / std::sin(2.0 * theta));
  const auto from_axis = grain(Vec3::Zero(), v * Vec3(std::sin(theta), std::cos(theta), 0.0));
  // The same orbit handed over 30 m out (flat-ground state; the orbit differs by O(1e-5), immaterial).
  const double x = 30.0;
  const auto from_30m = grain(Vec3(x * std::tan(theta) * (1.0 - x / range), x, 0.0),
                              Vec3(v * std::sin(theta) - g_moon * x / (v * std::cos(theta)), v * std::cos(theta), 0.0));

  SUBCASE("a stream of grains at uniform bearings, each flying at its own (as_given)") {
    a.bearings = sc::AssetBearings::as_given;
    sc::HandOffSettings s;
    s.asset = a;
    sc::BallisticHandOff h{s};
    const int n = 36000;  // a bearing grid: the count is exact to +-1 grain per edge of the hit set
    std::vector<sc::DepartingGrain> stream;
    for (int i = 0; i < n; ++i) stream.push_back(rotated(from_30m, 2.0 * pi * (i + 0.5) / n));
    h.add(stream);
    const double hit = h.ledger().asset.real / n;
    CHECK(std::abs(hit - 2.0 * fov / (2.0 * pi)) <= 2.0 / n);
    CHECK(h.spray().grains(ej::Face::side_from_above) == rel(h.ledger().asset.real, 1e-15));
  }
  SUBCASE("one grain weighted by the fraction of bearings that hit (axisymmetric)") {
    sc::HandOffSettings s;
    s.asset = a;
    sc::BallisticHandOff h{s};
    for (const auto& g : {from_axis, from_30m, rotated(from_30m, 2.0)}) {
      const auto o = h.follow(g);
      REQUIRE(!o.hits.empty());
      // The window is the hit set itself for a radial track: the midpoint rule is exact here, to
      // the rounding of the window's ends.
      CHECK(o.asset_fraction == rel(fov / pi, 1e-9));
      // The strike's speed from energy at its height (4.75, flat: v^2 - 2 g h), from above.
      for (const auto& hit : o.hits) {
        CHECK(hit.face == ej::Face::side_from_above);
        CHECK(hit.impact_angle > 0.0);
        CHECK(hit.speed < v);
        CHECK(hit.speed > std::sqrt(v * v - 2.0 * g_moon * 2.2));
      }
    }
  }
}

TEST_CASE("hand-off: the bearing-window weighting agrees with brute-force rotation of the grain") {
  // Off-radial departures (an azimuthal velocity component): the track sweeps bearings, the window
  // is wider than the hit set, and the midpoint rule errs by at most one sample's share per edge
  // of the hit set (2 shares per contiguous set). The reference: the grain rotated to 20000
  // bearings of a grid, each flown at its own bearing (exact to +-1/20000 per edge).
  sc::AssetPlacement a;
  a.bearing = 0.7;
  a.bearing_samples = 32;
  sc::HandOffSettings s;
  s.asset = a;
  sc::BallisticHandOff h{s};
  a.bearings = sc::AssetBearings::as_given;
  sc::HandOffSettings s1;
  s1.asset = a;
  sc::BallisticHandOff brute{s1};
  struct Case {
    Vec3 p, v;
  };
  const Case cases[] = {{Vec3(1.47, 44.79, -8.08), Vec3(2.97, 24.65, 2.37)},    // the top
                        {Vec3(1.28, 48.97, 1.34), Vec3(2.65, 31.98, 5.89)},     // the side, rising
                        {Vec3(0.41, 33.48, 2.34), Vec3(3.41, 16.17, 6.57)},     // the side, falling
                        {Vec3(0.99, 31.07, -6.16), Vec3(5.20, 10.96, -5.15)}};  // steep, the top
  int hitting_cases = 0;
  for (const auto& c : cases) {
    const auto g = grain(c.p, c.v);
    const auto o = h.follow(g);
    REQUIRE(o.fate == sc::Fate::landed);
    const int n = 20000;
    double hits = 0.0;
    for (int i = 0; i < n; ++i) hits += brute.follow(rotated(g, 2.0 * pi * (i + 0.5) / n)).asset_fraction;
    const double share = o.hits.empty() ? 0.0 : o.hits.front().fraction;
    INFO("landing " << o.landing->distance << " m, fraction " << o.asset_fraction << ", brute " << hits / n);
    CHECK(std::abs(o.asset_fraction - hits / n) <= 2.0 * share + 4.0 / n);
    if (hits > 0.0) ++hitting_cases;
  }
  CHECK(hitting_cases == 4);
}

TEST_CASE("hand-off: bookkeeping is exact: departed = deposited + asset + escaped + not landed") {
  sc::HandOffSettings s;
  s.deposition.distance_min = 5.0;
  s.deposition.distance_max = 2e3;
  s.deposition.distance_bins = 20;
  s.deposition.diameter_edges = {1e-4, 5e-4, 2e-3};
  s.asset = sc::AssetPlacement{};
  s.asset->bearing_samples = 16;
  regolith::Rng rng(20261218, 15);
  std::vector<sc::DepartingGrain> grains;
  const double v_esc = std::sqrt(2.0 * regolith::lunar::gm / rm);
  for (std::uint64_t i = 0; i < 3000; ++i) {
    const double r = 20.0 + 20.0 * rng.uniform(), phi = 2.0 * pi * rng.uniform();
    const double speed = 5.0 + 120.0 * rng.uniform(), elev = 0.02 + 0.5 * rng.uniform();
    const Vec3 p(2.0 * rng.uniform(), r * std::cos(phi), r * std::sin(phi));
    Vec3 v(speed * std::sin(elev), speed * std::cos(elev) * std::cos(phi), speed * std::cos(elev) * std::sin(phi));
    if (i % 100 == 7) v = 1.1 * v_esc * v.normalized();                          // escapes
    if (i % 500 == 11) v = Vec3(-3000.0, 0.0, 0.0);                              // unbound, descending
    const double d = std::exp(std::log(1e-4) + std::log(40.0) * rng.uniform());  // some outside the bins
    grains.push_back(grain(p, v, d, 1.0 + 99.0 * rng.uniform(), i));
  }
  sc::BallisticHandOff h{s};
  h.add(grains);
  const auto& L = h.ledger();
  double kg = 0.0, real = 0.0;
  for (const auto& g : grains) kg += g.mass * g.weight, real += g.weight;
  CHECK(L.departed.simulated == grains.size());
  CHECK(L.departed.mass == rel(kg, 1e-14));
  CHECK(L.departed.simulated == L.landed.simulated + L.escaped.simulated + L.not_landed().simulated);
  CHECK(L.escaped.simulated == 30);
  CHECK(L.by_fate[static_cast<int>(sc::Fate::unbound_descending)].simulated == 6);
  CHECK(L.asset.mass > 0.0);
  const double sum = L.deposited.mass + L.asset.mass + L.escaped.mass + L.not_landed().mass;
  CHECK(sum == rel(L.departed.mass, 1e-14));
  CHECK(L.deposited.real + L.asset.real + L.escaped.real + L.not_landed().real == rel(L.departed.real, 1e-14));
  CHECK(L.landed.mass == rel(L.deposited.mass + L.asset.mass, 1e-14));
  CHECK(h.deposition().total_mass() == rel(L.deposited.mass, 1e-13));
  CHECK(h.spray().total_mass() == rel(L.asset.mass, 1e-13));
  CHECK(h.spray().largest_diameter() > 0.0);

  // Outputs: per-face summary and histograms, their kg summing to the asset's mass.
  const std::string dir = scratch("hand_off_spray");
  h.spray().write_summary_csv(dir + "/spray.csv", 0.64, L.departed.mass);
  h.spray().write_histograms_csv(dir + "/spray_hist.csv", 0.64, L.departed.mass);
  const auto t = regolith::io::read_csv(dir + "/spray.csv");
  double m = 0.0, flux_sum = 0.0;
  for (const auto& row : t.rows) {
    m += row[t.column("mass_kg")];
    flux_sum += row[t.column("mass_flux_kg_m2_s")] * row[t.column("area_m2")];
  }
  CHECK(m == rel(L.asset.mass, 1e-13));
  CHECK(flux_sum == rel(0.64 * L.asset.mass / L.departed.mass, 1e-13));
  const auto hist = regolith::io::read_csv(dir + "/spray_hist.csv");
  double speed_kg = 0.0, angle_kg = 0.0;
  for (const auto& row : hist.rows) (row[0] == 0.0 ? speed_kg : angle_kg) += row[hist.column("mass_kg")];
  CHECK(speed_kg == rel(L.asset.mass, 1e-13));
  CHECK(angle_kg == rel(L.asset.mass, 1e-13));

  // The same bits for 1 and 2 threads (accumulation in input order).
  sc::BallisticHandOff h1{s}, h2{s};
  {
    regolith::ScopedThreads one(1);
    h1.add(grains);
  }
  {
    regolith::ScopedThreads two(2);
    h2.add(grains);
  }
  CHECK(h1.ledger().deposited.mass == h2.ledger().deposited.mass);
  CHECK(h1.ledger().asset.mass == h2.ledger().asset.mass);
  CHECK(h1.deposition().total_mass() == h2.deposition().total_mass());
  CHECK(h1.spray().total_grains() == h2.spray().total_grains());
}

TEST_CASE("hand-off: bad input is named") {
  sc::BallisticHandOff h{sc::HandOffSettings{}};
  const auto ok = grain(Vec3(1, 20, 0), Vec3(1, 5, 0));
  auto g = ok;
  g.diameter = -1e-3;
  CHECK_THROWS_NAMING(h.follow(g), regolith::invalid_argument, "diameter");
  g = ok;
  g.weight = 0.0;
  CHECK_THROWS_NAMING(h.follow(g), regolith::invalid_argument, "weight W");
  g = ok;
  g.mass = -1.0;
  CHECK_THROWS_NAMING(h.follow(g), regolith::invalid_argument, "mass");
  g = ok;
  g.velocity.y() = std::nan("");
  CHECK_THROWS_NAMING(h.follow(g), regolith::invalid_argument, "velocity");
  auto gp = ok;
  gp.position.x() = std::numeric_limits<double>::infinity();
  CHECK_THROWS_NAMING(h.follow(gp), regolith::invalid_argument, "position");
  gp = ok;
  gp.time = std::nan("");
  CHECK_THROWS_NAMING(h.follow(gp), regolith::invalid_argument, "time");
  std::vector<sc::DepartingGrain> batch{ok, g};
  CHECK_THROWS_NAMING(h.add(batch), regolith::invalid_argument, "velocity");
  CHECK(h.ledger().departed.simulated == 0);  // validated before anything is added

  sc::HandOffSettings s;
  s.deposition.diameter_edges = {1e-3, 1e-4};
  CHECK_THROWS_NAMING(sc::BallisticHandOff{s}, regolith::invalid_argument, "diameter_edges[1]");
  s = {};
  s.deposition.distance_min = 100.0;
  s.deposition.distance_max = 10.0;
  CHECK_THROWS_NAMING(sc::BallisticHandOff{s}, regolith::invalid_argument, "distance_max");
  s = {};
  s.deposition.distance_bins = 0;
  CHECK_THROWS_NAMING(sc::BallisticHandOff{s}, regolith::invalid_argument, "distance_bins");
  s = {};
  s.asset = sc::AssetPlacement{};
  s.asset->distance = 2.0;  // inside its own radius of 3 m
  CHECK_THROWS_NAMING(sc::BallisticHandOff{s}, regolith::invalid_argument, "asset distance");
  s.asset->distance = 100.0;
  s.asset->bearing_samples = 0;
  CHECK_THROWS_NAMING(sc::BallisticHandOff{s}, regolith::invalid_argument, "bearing_samples");
  CHECK_THROWS_NAMING(h.spray(), regolith::invalid_argument, "no asset");
}
