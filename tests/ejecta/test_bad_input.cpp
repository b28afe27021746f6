// Bad input to ejecta/: assets, size and mass windows, angular distributions, crater
// scaling, ballistics and selenography. Each case asserts regolith::invalid_argument and
// that the message names the parameter.
#include <doctest/doctest.h>

#include "bad_input.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <regolith/ejecta.hpp>
#include <vector>

using regolith::invalid_argument;
namespace ej = regolith::ejecta;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double pi = std::numbers::pi;
ej::ImpactConditions impact() {
  ej::ImpactConditions c{};
  c.impactor_mass = 1e-6;
  c.impactor_density = 3000.0;
  c.normal_speed = 15e3;
  c.target_density = 1600.0;
  c.target_strength = 4e3;
  return c;
}
}  // namespace

TEST_CASE("assets: a negative radius or height, a NaN distance and a reversed chord are refused") {
  ej::CylinderAsset a;
  a.radius = -3.0;
  CHECK_THROWS_NAMING(ej::azimuthal_half_fov(a, 100.0), invalid_argument, "asset radius = -3");
  CHECK_THROWS_NAMING(ej::footprint_chord(a, 100.0, 0.0), invalid_argument, "asset radius");
  CHECK_THROWS_NAMING(ej::hit_asset(a, 100.0, 0.0, 100.0, 0.7), invalid_argument, "asset radius");
  a = ej::CylinderAsset{};
  a.height = 0.0;
  CHECK_THROWS_NAMING(ej::footprint_chord(a, 100.0, 0.0), invalid_argument, "asset height");
  a = ej::CylinderAsset{};
  a.base_height = -1.0;
  CHECK_THROWS_NAMING(ej::hit_asset(a, 100.0, 0.0, 100.0, 0.7), invalid_argument, "asset base_height");
  a = ej::CylinderAsset{};
  CHECK_THROWS_NAMING(ej::footprint_chord(a, kNaN, 0.0), invalid_argument, "crater distance");
  CHECK_THROWS_NAMING(ej::footprint_chord(a, 100.0, kInf), invalid_argument, "azimuth_offset");
  CHECK_THROWS_NAMING(ej::hit_asset(a, 100.0, 0.0, kNaN, 0.7), invalid_argument, "launch speed v = nan");
  CHECK_THROWS_NAMING(ej::hitting_speed_window(a, ej::FootprintChord{100.0, 90.0}, 0.7), invalid_argument,
                      "chord.exit = 90");
  CHECK_THROWS_NAMING(ej::azimuthal_half_fov(a, 2.0), invalid_argument, "crater distance from the asset axis");
}

TEST_CASE("environment settings: reversed size and mass windows and oversized histograms are refused") {
  ej::EnvironmentSettings s;
  s.diameter_min = 1e-3;
  s.diameter_max = 1e-4;
  CHECK_THROWS_NAMING(s.validate(), invalid_argument, "diameter_max");
  s = ej::EnvironmentSettings{};
  s.impactor_mass_min = 1e-3;
  s.impactor_mass_max = 1e-6;
  CHECK_THROWS_NAMING(s.validate(), invalid_argument, "impactor_mass_max");
  s = ej::EnvironmentSettings{};
  s.asset.radius = -1.0;
  CHECK_THROWS_NAMING(s.validate(), invalid_argument, "asset radius");
  s = ej::EnvironmentSettings{};
  s.bins.speed = 2000000000;
  CHECK_THROWS_NAMING(s.validate(), invalid_argument, "bins.speed = 2000000000 (valid range: [1, 65536])");
  s = ej::EnvironmentSettings{};
  s.ejecta_per_primary = 1 << 30;
  CHECK_THROWS_NAMING(s.validate(), invalid_argument, "ejecta_per_primary");
  s = ej::EnvironmentSettings{};
  s.source_max_distance = 1e7;
  CHECK_THROWS_NAMING(s.validate(), invalid_argument, "source_max_distance");
  const ej::EnvironmentResult empty{};
  CHECK_THROWS_NAMING((void)empty.largest_expected_diameter(ej::CylinderAsset{}), invalid_argument,
                      "largest_expected_diameter");
}

TEST_CASE("size distributions: reversed windows, empty tails and bad percentages are refused") {
  const ej::RegolithSizeDistribution d;
  regolith::Rng rng(3, 4);
  CHECK_THROWS_NAMING(d.number_between_per_kg(1e-3, 1e-4), invalid_argument, "d_hi [m] = 1e-4");
  CHECK_THROWS_NAMING(d.sample_by_number(rng, 1e-3, 1e-4), invalid_argument, "d_hi");
  CHECK_THROWS_NAMING(d.sample_by_number(rng, 1e25, 1e26), invalid_argument,
                      "d_lo [m] = 1e25");  // 43 sigma: no fraction
  CHECK_THROWS_NAMING(d.mass_fraction_above(0.0), invalid_argument, "diameter");
  CHECK_THROWS_NAMING(ej::RegolithSizeDistribution(0.0, 0.0), invalid_argument, "sigma");
  const ej::OKeefeAhrensSizes oa;
  const ej::FragmentSource src{1.0, 10.0, 0.41};
  CHECK_THROWS_NAMING(oa.number_per_kg(100.0, src, 1e-3, 1e-4), invalid_argument, "d_hi [m]");
  CHECK_THROWS_NAMING(oa.number_per_kg(100.0, src, 0.0, 1e-4), invalid_argument, "d_lo [m] = 0");
  CHECK_THROWS_NAMING(oa.sample_diameter(rng, 100.0, src, 1e-3, 1e-4), invalid_argument, "d_hi");
  CHECK_THROWS_NAMING(oa.number_per_kg(100.0, ej::FragmentSource{1.0, 0.0, 0.41}, 1e-5, 1e-4), invalid_argument,
                      "FragmentSource::min_speed");
  CHECK_THROWS_NAMING(oa.number_per_kg(kNaN, src, 1e-5, 1e-4), invalid_argument, "ejecta speed v");
  const ej::RegolithSizes rs;
  CHECK_THROWS_NAMING(rs.number_per_kg(100.0, src, 1e-3, 1e-4), invalid_argument, "d_hi");
  const std::vector<std::array<double, 2>> pct{{0.01, 10.0}, {0.1, 50.0}, {1.0, 100.0}};
  CHECK_THROWS_NAMING(ej::fit_log_normal_mass_cdf(pct), invalid_argument, "percent finer = 100");
  const std::vector<std::array<double, 2>> neg{{-0.01, 10.0}, {0.1, 50.0}, {1.0, 90.0}};
  CHECK_THROWS_NAMING(ej::fit_log_normal_mass_cdf(neg), invalid_argument, "diameter");
  CHECK_THROWS_NAMING(ej::sphere_mass(-1e-3, 3100.0), invalid_argument, "diameter");
  CHECK_THROWS_NAMING(ej::sphere_diameter(0.0, 3100.0), invalid_argument, "mass");
}

TEST_CASE("primary flux: reversed mass windows (a negative flux) and bad grids are refused") {
  const ej::IsotropicPrimary iso;
  CHECK_THROWS_NAMING(iso.flux(1e-3, 1e-6), invalid_argument, "m_hi [kg] = 1e-6");
  CHECK(iso.flux(1e-6, 1e-6) == 0.0);
  CHECK(iso.flux(1e-9, 1e-6) > 0.0);
  const ej::TabulatedPrimary tab({{20e3, 0.5, 0.0, 1e-4}}, 1e-6);
  CHECK_THROWS_NAMING(tab.flux(1e-3, 1e-6), invalid_argument, "m_hi");
  CHECK_THROWS_NAMING(ej::TabulatedPrimary({{20e3, 2.0, 0.0, 1e-4}}, 1e-6), invalid_argument,
                      "tabulated impact zenith");
  CHECK_THROWS_NAMING(ej::grun_flux(0.0), invalid_argument, "meteoroid mass");
  CHECK_THROWS_NAMING(ej::neo_flux(-1.0), invalid_argument, "NEO mass");
  CHECK_THROWS_NAMING(ej::largest_neo_mass(0.0, 10.0), invalid_argument, "chance");
  CHECK_THROWS_NAMING(ej::largest_neo_mass(0.5, 10.0, 0.0), invalid_argument, "moon_radius");
  CHECK_THROWS_NAMING(ej::SporadicSpeedDistribution(2375.94, std::size_t{1} << 40), invalid_argument,
                      "grid points n = 1099511627776");
  CHECK_THROWS_NAMING(ej::SporadicSpeedDistribution(-1.0), invalid_argument, "moon_escape_speed");
  CHECK_THROWS_NAMING(ej::isotropic_impact_zenith_pdf(2.0), invalid_argument, "impact zenith");
}

TEST_CASE("angular distributions: a zero width or an impact zenith outside [0, pi/2] is refused") {
  regolith::Rng rng(5, 6);
  const ej::EjectionGeometry g{0.5};
  ej::TruncatedGaussianZenith<> tz;
  tz.sigma = 0.0;
  CHECK_THROWS_NAMING((void)tz.pdf(0.7, g), invalid_argument, "TruncatedGaussianZenith::sigma [rad] = 0");
  CHECK_THROWS_NAMING((void)tz.sample(rng, g), invalid_argument, "TruncatedGaussianZenith::sigma");
  tz.sigma = 0.05;
  CHECK_THROWS_NAMING((void)tz.pdf(kNaN, g), invalid_argument, "alpha = nan");
  ej::RaisedCosineZenith<> rz;
  rz.spread = -0.1;
  CHECK_THROWS_NAMING((void)rz.pdf(0.7, g), invalid_argument, "RaisedCosineZenith::spread");
  CHECK_THROWS_NAMING((void)rz.sample(rng, g), invalid_argument, "RaisedCosineZenith::spread");
  ej::RivalMandevilleAzimuth ra;
  ra.sigma = 0.0;
  CHECK_THROWS_NAMING((void)ra.pdf(0.1, 1.2), invalid_argument, "RivalMandevilleAzimuth::sigma");
  ra.sigma = 0.1;
  CHECK_THROWS_NAMING((void)ra.sample(rng, 2.0), invalid_argument, "impact_zenith = 2");
  CHECK_THROWS_NAMING((void)ej::RivalMandevilleVariantAzimuth{}.pdf(0.1, kNaN), invalid_argument, "impact_zenith");
  CHECK_THROWS_NAMING((void)ej::RaisedCosineAzimuth{}.pdf(kInf, 0.5), invalid_argument, "relative azimuth");
  ej::RaisedCosineAzimuth rca;
  rca.spread = 0.0;
  CHECK_THROWS_NAMING((void)rca.sample(rng, 1.2), invalid_argument, "RaisedCosineAzimuth::spread");
}

TEST_CASE("crater scaling: bad impact conditions and material constants are refused") {
  auto c = impact();
  c.target_density = -1.0;
  CHECK_THROWS_NAMING(ej::crater_radius_strength(ej::materials::rock, c), invalid_argument, "target_density");
  CHECK_THROWS_NAMING(ej::crater_radius_gravity(ej::materials::regolith, c), invalid_argument, "target_density");
  c = impact();
  c.impactor_mass = 0.0;
  CHECK_THROWS_NAMING(ej::crater_radius_strength(ej::materials::rock, c), invalid_argument, "impactor_mass");
  c = impact();
  c.gravity = 0.0;
  CHECK_THROWS_NAMING(ej::Crater(ej::materials::regolith, c), invalid_argument, "gravity");
  ej::ScalingMaterial m = ej::materials::regolith;
  m.mu = 0.0;
  CHECK_THROWS_NAMING(ej::Crater(m, impact()), invalid_argument, "ScalingMaterial::mu = 0");
  m = ej::materials::regolith;
  m.porosity = 1.0;
  CHECK_THROWS_NAMING(ej::Crater(m, impact()), invalid_argument, "ScalingMaterial::porosity");
  const ej::Crater crater(ej::materials::regolith, impact());
  CHECK_THROWS_NAMING(ej::EjectaSpeedDistribution(crater, -1.0), invalid_argument, "v_lower");
  const ej::EjectaSpeedDistribution speeds(crater, 10.0);
  regolith::Rng rng(7, 8);
  CHECK_THROWS_NAMING(speeds.sample_between(rng, 500.0, 100.0), invalid_argument, "v2 = 100");
  CHECK_THROWS_NAMING(ej::EjectaSpeedDistribution::rim_speed(crater, 0.0), invalid_argument, "depth_ratio");
}

TEST_CASE("ballistics: a body of radius 0 and a point no direct trajectory reaches are refused, not NaN") {
  ej::Body flat;
  flat.radius = 0.0;
  CHECK_THROWS_NAMING(ej::surface_range(100.0, 0.5, flat), invalid_argument, "Body::radius [m] = 0");
  CHECK_THROWS_NAMING(ej::surface_max_range(100.0, flat), invalid_argument, "Body::radius");
  CHECK_THROWS_NAMING(ej::min_speed_for_point(100.0, 0.0, flat), invalid_argument, "Body::radius");
  CHECK_THROWS_NAMING(ej::max_height(100.0, 0.5, flat), invalid_argument, "Body::radius");
  CHECK_THROWS_NAMING(ej::apex_distance(100.0, 0.5, flat), invalid_argument, "Body::radius");
  ej::Body massless;
  massless.gm = -1.0;
  CHECK_THROWS_NAMING(ej::semi_major_axis(1.7e6, 100.0, massless), invalid_argument, "Body::gm");
  CHECK_THROWS_NAMING(ej::height_at_distance(1000.0, 100.0, 0.5, massless), invalid_argument, "Body::gm");
  // D = 1.9 pi r_m, h = 100 km: h/r_s = 0.054 exceeds 2 sin^2(0.95 pi) = 0.049, so even the
  // grazing launch passes below 100 km there (1/nu <= 0 for every zenith in eq. 4.62).
  const double r = ej::moon.radius;
  CHECK_THROWS_NAMING(ej::min_speed_for_point(1.9 * pi * r, 100e3), invalid_argument, "target height h = 1e5");
  CHECK_THROWS_NAMING(ej::optimal_zenith_for_point(1.9 * pi * r, 100e3), invalid_argument, "target height h");
  // Just below the limit h_max = r 2 s^2 / (1 - 2 s^2) the value is finite and above escape/sqrt(2).
  const double s2 = std::pow(std::sin(0.95 * pi), 2);
  const double v = ej::min_speed_for_point(1.9 * pi * r, 0.99 * r * 2 * s2 / (1 - 2 * s2));
  CHECK(std::isfinite(v));
  CHECK(v > ej::moon.escape_speed() / std::sqrt(2.0));
  CHECK_THROWS_NAMING(ej::min_speed_for_point(-1.0, 0.0), invalid_argument, "ground distance D");
  CHECK_THROWS_NAMING(ej::min_speed_for_point(7.0 * r, 0.0), invalid_argument, "ground distance D");
  CHECK_THROWS_NAMING(ej::speed_at_height(100.0, -5.0), invalid_argument, "target height h");
  CHECK_THROWS_NAMING(ej::surface_range(-1.0, 0.5), invalid_argument, "launch speed v");
  CHECK_THROWS_NAMING(ej::surface_range(100.0, 2.0), invalid_argument, "launch zenith");
}

TEST_CASE("selenography and regolith properties: radius 0, latitudes beyond the poles, porosity 1") {
  const ej::LatLon p{0.1, 0.2}, q{0.3, -0.4};
  CHECK_THROWS_NAMING(ej::destination(p, 1000.0, 0.5, 0.0), invalid_argument, "radius = 0");
  CHECK_THROWS_NAMING(ej::destination(p, 1000.0, kNaN), invalid_argument, "bearing");
  CHECK_THROWS_NAMING(ej::destination(p, -1.0, 0.5), invalid_argument, "distance");
  CHECK_THROWS_NAMING(ej::great_circle_distance(p, q, -1.0), invalid_argument, "radius");
  CHECK_THROWS_NAMING(ej::haversine(ej::LatLon{2.0, 0.0}, q), invalid_argument, "latitude = 2");
  CHECK_THROWS_NAMING(ej::initial_bearing(p, ej::LatLon{0.0, kInf}), invalid_argument, "longitude");
  CHECK_THROWS_NAMING(ej::rossby_number(0.0, 1.0), invalid_argument, "speed");
  CHECK_THROWS_NAMING(ej::bulk_density(-0.1), invalid_argument, "depth = -0.1");
  CHECK_THROWS_NAMING(ej::shear_strength(kNaN), invalid_argument, "depth");
  CHECK_THROWS_NAMING(ej::bulk_density_from_porosity(3100.0, 1.0), invalid_argument, "porosity = 1");
}

TEST_CASE("ballistics and crater speeds refuse NaN and out-of-range angles") {
  CHECK_THROWS_NAMING(ej::f_factor_at(1000.0, kNaN, 10.0), invalid_argument, "launch zenith = nan");
  CHECK_THROWS_NAMING(ej::f_factor_at(1000.0, 2.0, 10.0), invalid_argument, "launch zenith = 2");
  const ej::Crater crater(ej::materials::regolith, impact());
  CHECK_THROWS_NAMING((void)crater.position_for_speed(kNaN), invalid_argument, "ejecta speed v = nan");
  CHECK_THROWS_NAMING((void)crater.mass_faster_than(kNaN), invalid_argument, "ejecta speed v");
  const ej::EjectaSpeedDistribution speeds(crater, 10.0);
  CHECK_THROWS_NAMING((void)speeds.fraction_faster(kNaN), invalid_argument, "ejecta speed v");
  CHECK_THROWS_NAMING((void)speeds.pdf(kNaN), invalid_argument, "ejecta speed v");
  CHECK_THROWS_NAMING((void)speeds.fraction_between(kNaN, 100.0), invalid_argument, "ejecta speed v");
}
