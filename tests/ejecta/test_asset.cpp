// Asset hit logic (section 4.4, corrected) and field of view (4.5) against an independent
// marching of the trajectory through the cylinder: the track is followed in small ground steps,
// each point placed on the sphere by the spherical law of cosines (not the chord formulas of
// the code) and its height taken from eq. 4.77 (tested against Odeint in test_ballistics).
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <numbers>
#include <optional>
#include <regolith/core/random.hpp>
#include <regolith/ejecta/asset.hpp>

namespace ej = regolith::ejecta;
constexpr double pi = std::numbers::pi;

namespace {
struct Marched {
  std::optional<ej::Face> face;
  double distance = 0;
  double step = 0;
};
// Marches from s_begin (before the footprint: the height is concave along the track, so a particle
// below ground there stays below) to s_end in n steps.
Marched march(const ej::CylinderAsset& a, double D, double offset, double v, double gamma, double s_begin, double s_end,
              int n) {
  const double rm = ej::moon.radius;
  const double psi = D / rm;
  auto axis_distance = [&](double s) {  // great-circle distance from the asset axis [m]
    const double c = std::cos(psi) * std::cos(s / rm) + std::sin(psi) * std::sin(s / rm) * std::cos(offset);
    return rm * std::acos(std::clamp(c, -1.0, 1.0));
  };
  auto height = [&](double s) {
    const auto h = ej::height_at_distance(s, v, gamma);
    return h ? *h : 1e300;
  };
  Marched out;
  out.step = (s_end - s_begin) / n;
  double prev_r = axis_distance(s_begin), prev_h = height(s_begin);
  for (int i = 1; i <= n; ++i) {
    const double s = s_begin + out.step * i;
    const double r = axis_distance(s), h = height(s);
    if (h < 0.0 && prev_h < 0.0) return out;  // landed
    const bool inside = r <= a.radius && h >= a.base_height && h <= a.top_height();
    if (inside) {
      out.distance = s;
      if (prev_r > a.radius)
        out.face = h > prev_h ? ej::Face::side_from_below : ej::Face::side_from_above;
      else if (prev_h > a.top_height())
        out.face = ej::Face::top;
      else
        out.face = ej::Face::bottom;
      return out;
    }
    prev_r = r;
    prev_h = h;
  }
  return out;
}
}  // namespace

TEST_CASE("the field of view 4.5 bounds the tracks that cross the footprint") {
  const ej::CylinderAsset a{0.0, 4.0, 3.0};
  for (double D : {4.0, 30.0, 3e3, 3e5}) {
    const double bmax = ej::azimuthal_half_fov(a, D);
    CHECK(ej::footprint_chord(a, D, 0.999999 * bmax));
    CHECK_FALSE(ej::footprint_chord(a, D, 1.000001 * bmax));
    // Flat limit asin(a/D).
    if (D < 1e4) CHECK(bmax == regolith::test::rel(std::asin(3.0 / D), 1e-6));
    const auto c = *ej::footprint_chord(a, D, 0.0);
    CHECK(c.entry == regolith::test::rel(D - 3.0, 1e-9));
    CHECK(c.exit == regolith::test::rel(D + 3.0, 1e-9));
  }
  CHECK_THROWS_AS((void)ej::azimuthal_half_fov(a, 2.0), regolith::invalid_argument);
}

TEST_CASE("hit faces, points and speeds agree with marching the trajectory through the cylinder") {
  regolith::Rng rng(31, 0);
  int agreed = 0, hits = 0, misses = 0, ambiguous = 0;
  int per_face[4] = {0, 0, 0, 0};
  for (int i = 0; i < 4000; ++i) {
    const ej::CylinderAsset a{rng.uniform() < 0.5 ? 0.0 : 2.0, 4.0, 3.0};
    const double D = std::exp(rng.uniform(std::log(5.0), std::log(300.0)));
    const double offset = 1.2 * ej::azimuthal_half_fov(a, D) * (2 * rng.uniform() - 1);
    const double gamma = rng.uniform(0.05, 1.5);
    const auto chord = ej::footprint_chord(a, D, offset);
    double v;
    if (chord) {
      const auto w = ej::hitting_speed_window(a, *chord, gamma);
      v = w ? std::min(w->lo * rng.uniform(0.9, 1.5), std::isfinite(w->hi) ? w->hi * 1.1 : 1e9)
            : rng.uniform(1.0, 60.0);
    } else {
      v = rng.uniform(1.0, 60.0);
    }
    const auto hit = ej::hit_asset(a, D, offset, v, gamma);
    const auto m = march(a, D, offset, v, gamma, D - 3.3, D + 3.5, 3000);
    // Near an edge the marching's resolution decides: skip cases within 3 steps of a face edge.
    if (hit && m.face && hit->face != *m.face) {
      const bool near_edge = std::abs(hit->height - a.top_height()) < 1e-2 ||
                             std::abs(hit->height - a.base_height) < 1e-2 ||
                             std::abs(hit->distance - m.distance) < 3 * m.step;
      if (near_edge) {
        ++ambiguous;
        continue;
      }
    }
    CHECK(hit.has_value() == m.face.has_value());
    if (hit && m.face) {
      CHECK(hit->face == *m.face);
      CHECK(std::abs(hit->distance - m.distance) < 2 * m.step);
      CHECK(hit->speed == regolith::test::rel(*ej::speed_at_height(v, hit->height), 1e-12));
      ++hits;
      ++per_face[static_cast<int>(hit->face)];
    } else {
      ++misses;
    }
    ++agreed;
  }
  MESSAGE("hits " << hits << " (top " << per_face[0] << ", side from above " << per_face[1] << ", from below "
                  << per_face[2] << ", bottom " << per_face[3] << "), misses " << misses << ", edge cases "
                  << ambiguous);
  CHECK(per_face[0] > 50);
  CHECK(per_face[1] > 50);
  CHECK(per_face[2] > 50);
  CHECK(per_face[3] > 20);
  CHECK(ambiguous < 30);
}

TEST_CASE("no speed outside the hitting window reaches the asset") {
  regolith::Rng rng(32, 0);
  int checked = 0;
  for (int i = 0; i < 3000; ++i) {
    const ej::CylinderAsset a{rng.uniform() < 0.5 ? 0.0 : 1.0, 4.0, 3.0};
    const double D = std::exp(rng.uniform(std::log(5.0), std::log(1e4)));
    const double offset = ej::azimuthal_half_fov(a, D) * (2 * rng.uniform() - 1);
    const double gamma = rng.uniform(0.02, 1.55);
    const auto chord = ej::footprint_chord(a, D, offset);
    REQUIRE(chord);
    const auto w = ej::hitting_speed_window(a, *chord, gamma);
    if (!w) continue;
    CHECK_FALSE(ej::hit_asset(a, D, offset, w->lo * (1 - 1e-6), gamma));
    if (std::isfinite(w->hi)) CHECK_FALSE(ej::hit_asset(a, D, offset, w->hi * (1 + 1e-6), gamma));
    ++checked;
  }
  CHECK(checked > 2500);
}
