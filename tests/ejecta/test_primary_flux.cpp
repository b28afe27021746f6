// Primary environment (section 3): the Gruen law, the density populations, the NEO law, the
// isotropic angle law and the sporadic speed distribution, and the tabulated-environment reader.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <regolith/ejecta/primary_flux.hpp>
#include <vector>

namespace ej = regolith::ejecta;
using boost::math::quadrature::gauss_kronrod;

namespace {
double chi_square_p(double chi2, double dof) {
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(dof), chi2));
}
}  // namespace

TEST_CASE("Gruen flux: ~1.5 impacts of >= 1 ug per m^2 per year and its derivative is analytic") {
  // g(1e-6 g) = 4.73e-8 m^-2 s^-1 (Gruen et al. 1985, Fig. 13 normalises to this mass).
  CHECK(ej::grun_flux(1e-9) * ej::seconds_per_year == regolith::test::rel(1.50, 0.02));
  CHECK(ej::grun_flux(1e-12) > ej::grun_flux(1e-9));
  for (double m : {1e-15, 1e-12, 1e-9, 1e-6, 1e-3, 1.0}) {
    const double h = 1e-6 * m;
    const double fd = -(ej::grun_flux(m + h) - ej::grun_flux(m - h)) / (2 * h);
    CHECK(ej::grun_flux_density(m) == regolith::test::rel(fd, 1e-6));
  }
}

TEST_CASE("NEO flux follows eq. 3.4: 2.89e-11 per m^2 per year above 1 kg") {
  CHECK(ej::neo_flux(1.0) * ej::seconds_per_year == regolith::test::rel(2.89e-11, 1e-12));
  CHECK(ej::neo_flux(10.0) / ej::neo_flux(1.0) == regolith::test::rel(std::pow(10.0, -0.9), 1e-12));
}

TEST_CASE("meteoroid density populations: weights 53.8 and 39.7, medians 841 and 3866 kg/m^3") {
  CHECK(ej::low_density_population.median() == regolith::test::rel(841., 1e-3));
  CHECK(ej::high_density_population.median() == regolith::test::rel(3866., 1e-3));
  const double w = gauss_kronrod<double, 61>::integrate([](double d) { return ej::low_density_population.pdf(d); }, 1.0,
                                                        1e5, 15, 1e-12);
  CHECK(w == regolith::test::rel(ej::low_density_population.weight, 1e-8));
  // Sampling: the fraction in the low population (sigma = sqrt(p(1-p)/N) = 0.0016 at N = 1e5).
  regolith::Rng rng(5, 0);
  int low = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) low += ej::sample_meteoroid_density(rng) < 2000.0;
  CHECK(std::abs(low / double(n) - ej::low_density_fraction()) < 5 * 0.0016);
}

TEST_CASE("the isotropic impact-angle law 3.1 integrates to 1 and peaks at 45 degrees") {
  const double total = gauss_kronrod<double, 31>::integrate([](double a) { return ej::isotropic_impact_zenith_pdf(a); },
                                                            0.0, std::numbers::pi / 2);
  CHECK(total == regolith::test::rel(1.0, 1e-13));
  regolith::Rng rng(11, 0);
  const int bins = 18, n = 90000;
  std::vector<int> h(bins, 0);
  for (int i = 0; i < n; ++i)
    h[std::min(bins - 1, int(ej::sample_isotropic_impact_zenith(rng) / (std::numbers::pi / 2) * bins))]++;
  double chi2 = 0;
  for (int b = 0; b < bins; ++b) {
    const double a0 = b * std::numbers::pi / 2 / bins, a1 = (b + 1) * std::numbers::pi / 2 / bins;
    const double p = std::sin(a1) * std::sin(a1) - std::sin(a0) * std::sin(a0);
    chi2 += (h[b] - n * p) * (h[b] - n * p) / (n * p);
  }
  CHECK(chi_square_p(chi2, bins - 1) > 1e-3);
}

TEST_CASE("sporadic speeds at the Moon: normalised on 2.38-72.2 km/s, mean 14.9 km/s, sampler matches") {
  const ej::SporadicSpeedDistribution s;
  // The SSP 30425 Earth distribution itself is normalised to 1.005 (published coefficients).
  const double earth = gauss_kronrod<double, 61>::integrate([](double v) { return ej::ssp30425_speed_pdf_earth(v); },
                                                            11.1, 72.2, 15, 1e-10);
  CHECK(earth == regolith::test::rel(1.0, 0.01));
  const double total =
      gauss_kronrod<double, 61>::integrate([&](double v) { return s.pdf(v); }, s.min_speed(), s.max_speed(), 15, 1e-10);
  CHECK(total == regolith::test::rel(1.0, 1e-4));
  CHECK(s.min_speed() == regolith::test::rel(2375.94, 1e-5));
  // Mean speed by an independent route: integrate over the Earth speed v_E, mapping each to
  // v_M = sqrt(v_E^2 - 11.1^2 + 2.376^2) with the focusing ratio G_M/G_E as weight.
  auto weight = [](double ve) {
    const double vinf2 = ve * ve - 11.1 * 11.1;
    return ej::ssp30425_speed_pdf_earth(ve) * (vinf2 + 2.37594 * 2.37594) / (vinf2 + 11.1 * 11.1);
  };
  auto vm = [](double ve) { return 1e3 * std::sqrt(ve * ve - 11.1 * 11.1 + 2.37594 * 2.37594); };
  double num = 0, den = 0;
  for (auto [a, b] : {std::pair{11.1, 16.3}, std::pair{16.3, 55.0}, std::pair{55.0, 72.2}}) {
    num += gauss_kronrod<double, 61>::integrate([&](double v) { return weight(v) * vm(v); }, a, b, 15, 1e-12);
    den += gauss_kronrod<double, 61>::integrate(weight, a, b, 15, 1e-12);
  }
  MESSAGE("mean lunar impact speed " << s.mean() << " m/s (independent: " << num / den << ")");
  CHECK(s.mean() == regolith::test::rel(num / den, 1e-4));  // grid of 4000 points: O(h^2) ~ 1e-6
  regolith::Rng rng(12, 0);
  const int bins = 40, n = 200000;
  std::vector<int> h(bins, 0);
  const double lo = s.min_speed(), hi = 40e3;
  int above = 0;
  for (int i = 0; i < n; ++i) {
    const double v = s.sample(rng);
    if (v >= hi) {
      ++above;
      continue;
    }
    h[int((v - lo) / (hi - lo) * bins)]++;
  }
  double chi2 = 0;
  for (int b = 0; b < bins; ++b) {
    const double p = gauss_kronrod<double, 31>::integrate([&](double v) { return s.pdf(v); }, lo + b * (hi - lo) / bins,
                                                          lo + (b + 1) * (hi - lo) / bins, 10, 1e-10);
    chi2 += (h[b] - n * p) * (h[b] - n * p) / (n * p);
  }
  CHECK(chi_square_p(chi2, bins - 1) > 1e-3);
}

TEST_CASE("a tabulated primary environment read from CSV reproduces its flux and samples its rows") {
  const std::string path = "test_primary_env.csv";
  {
    std::ofstream f(path);
    f << "# MEM-like table\nspeed_km_s,zenith_deg,azimuth_deg,flux_m2_yr\n";
    f << "20,30,0,3\n15,60,90,1\n";
  }
  const auto t = ej::TabulatedPrimary::from_csv(path, 1e-9);
  CHECK(t.total_flux() * ej::seconds_per_year == regolith::test::rel(4.0, 1e-12));
  CHECK(t.flux(1e-9, 1e3) ==
        regolith::test::rel(t.total_flux() * (1 - ej::grun_flux(1e3) / ej::grun_flux(1e-9)), 1e-12));
  regolith::Rng rng(13, 0);
  int first = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const auto p = t.sample_kinematics(rng, 1e-6);
    first += p.speed == 20e3;
    if (p.speed != 20e3) CHECK(p.zenith == regolith::test::rel(std::numbers::pi / 3, 1e-12));
  }
  CHECK(std::abs(first / double(n) - 0.75) < 5 * std::sqrt(0.75 * 0.25 / n));  // 5 sigma
  {
    std::ofstream f(path);
    f << "speed_km_s,zenith_deg,flux_m2_yr\n20,30,3\n";
  }
  CHECK_THROWS_WITH_AS(ej::TabulatedPrimary::from_csv(path, 1e-9), doctest::Contains("azimuth_rad"),
                       regolith::invalid_argument);
  {
    std::ofstream f(path);
    f << "speed_km_s,zenith_deg,azimuth_deg,flux_m2_yr\n20,95,0,3\n";
  }
  CHECK_THROWS_WITH_AS(ej::TabulatedPrimary::from_csv(path, 1e-9), doctest::Contains("zenith"),
                       regolith::invalid_argument);
  std::remove(path.c_str());
}
