// Gas-surface models: exact limits (specular, CLL at zero accommodation), the moments of
// diffuse re-emission at the wall temperature, CLL's accommodation coefficients, and CLL
// at full accommodation having the diffuse distributions (chi-square).
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <numbers>
#include <regolith/gas/wall_models.hpp>
#include <vector>

using namespace regolith;
using namespace regolith::gas;

namespace {
constexpr double kB = constants::boltzmann;
constexpr double m_n2 = 4.652e-26;

WallHit incident(const Vec3& v, double tw = 300.0, double e_rot = 0.0) {
  WallHit h;
  h.velocity = v;
  h.rotational_energy = e_rot;
  h.mass = m_n2;
  h.rotational_dof = 2.0;
  h.normal = Vec3(0, 0, 1);
  h.wall_temperature = tw;
  return h;
}

double chi2_p(double chi2, double dof) {
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(dof), chi2));
}
}  // namespace

TEST_CASE("specular reflection reverses the normal velocity and keeps everything else") {
  auto h = incident(Vec3(120, -40, -300), 300, 1e-21);
  Rng rng(1, 0, 0);
  Specular{}.reflect(h, rng);
  CHECK(h.velocity.x() == 120);
  CHECK(h.velocity.y() == -40);
  CHECK(h.velocity.z() == 300);
  CHECK(h.rotational_energy == 1e-21);
}

TEST_CASE("CLL with zero accommodation is exactly specular; Maxwell with zero is specular") {
  Rng rng(2, 0, 0);
  for (int i = 0; i < 100; ++i) {
    const Vec3 v(rng.normal() * 300, rng.normal() * 300, -std::abs(rng.normal()) * 300 - 1);
    auto a = incident(v, 300, 2e-21), b = a, c = a;
    Cll(0.0, 0.0).reflect(a, rng);
    Specular{}.reflect(b, rng);
    Maxwell(0.0).reflect(c, rng);
    CHECK((a.velocity - b.velocity).norm() < 1e-9 * v.norm());
    CHECK(a.rotational_energy == b.rotational_energy);
    CHECK(c.velocity == b.velocity);
  }
}

TEST_CASE("diffuse re-emission has the flux-weighted half-Maxwellian moments at the wall temperature") {
  // <v_n> = sqrt(pi k T_w / (2m)), <v_n^2> = 2kT_w/m, tangential mean = wall velocity, variance kT_w/m,
  // <e_rot> = k T_w (zeta = 2). Incident molecules are all identical: the output must not depend on them.
  const double tw = 250.0;
  const int n = 200000;
  Rng rng(3, 0, 0);
  double vn = 0, vn2 = 0, vt = 0, vt2 = 0, er = 0;
  for (int i = 0; i < n; ++i) {
    auto h = incident(Vec3(500, 0, -800), tw, 0.0);
    h.wall_velocity = Vec3(30, 0, 0);
    Diffuse{}.reflect(h, rng);
    REQUIRE(h.velocity.z() > 0);
    vn += h.velocity.z();
    vn2 += h.velocity.z() * h.velocity.z();
    vt += h.velocity.x() - 30;
    vt2 += (h.velocity.x() - 30) * (h.velocity.x() - 30);
    er += h.rotational_energy;
  }
  const double a2 = kB * tw / m_n2;  // sigma^2 of one component
  const double mean_vn = std::sqrt(std::numbers::pi * a2 / 2);
  const double var_vn = 2 * a2 - mean_vn * mean_vn;
  CHECK(std::abs(vn / n - mean_vn) < 5 * std::sqrt(var_vn / n));
  CHECK(std::abs(vn2 / n - 2 * a2) <
        5 * std::sqrt((8 * a2 * a2 - 4 * a2 * a2) / n));  // var(v_n^2) = <v^4> - <v^2>^2 = 8a^4 - 4a^4
  CHECK(std::abs(vt / n) < 5 * std::sqrt(a2 / n));
  CHECK(std::abs(vt2 / n - a2) < 5 * std::sqrt(2 * a2 * a2 / n));
  CHECK(std::abs(er / n - kB * tw) < 5 * kB * tw / std::sqrt(n));  // exponential: sigma = mean
}

TEST_CASE("CLL accommodation coefficients: normal energy alpha_n, tangential momentum 1 - sqrt(1 - alpha_t)") {
  // For a monoenergetic beam in wall speed-ratio units, <u_r^2> = alpha_n + (1 - alpha_n) u_i^2, and each
  // tangential component has mean sqrt(1 - alpha_t) u_t and variance alpha_t / 2 (Lord 1991).
  const double tw = 300, vw = std::sqrt(2 * kB * tw / m_n2);
  const double ui = 1.7, ut = 0.9;
  const int n = 200000;
  for (auto [an, at] : {std::pair{0.3, 0.6}, {0.8, 0.2}}) {
    CAPTURE(an);
    Rng rng(4, static_cast<std::uint64_t>(an * 10), 0);
    double ur2 = 0, ur4 = 0, t = 0, t2 = 0, x = 0;
    const double x_in = 3.0;  // incident rotational energy / (k T_w)
    for (int i = 0; i < n; ++i) {
      auto h = incident(Vec3(ut * vw, 0, -ui * vw), tw, x_in * kB * tw);
      Cll(an, at).reflect(h, rng);
      const double u = h.velocity.z() / vw, v = h.velocity.x() / vw;
      ur2 += u * u;
      ur4 += u * u * u * u;
      t += v;
      t2 += v * v;
      x += h.rotational_energy / (kB * tw);
    }
    const double mean_ur2 = ur2 / n, sd_ur2 = std::sqrt((ur4 / n - mean_ur2 * mean_ur2) / n);
    CHECK(std::abs(mean_ur2 - (an + (1 - an) * ui * ui)) < 5 * sd_ur2);
    const double mean_t = t / n, var_t = t2 / n - mean_t * mean_t;
    CHECK(std::abs(mean_t - std::sqrt(1 - at) * ut) < 5 * std::sqrt(at / 2 / n));
    CHECK(var_t == regolith::test::rel(at / 2, 5 * std::sqrt(2.0 / n)));
    // Rotational (zeta = 2, Lord's kernel): <x'> = alpha_n + (1 - alpha_n) x.
    CHECK(std::abs(x / n - (an + (1 - an) * x_in)) < 5 * std::sqrt((2 * an * (1 - an) * x_in + an * an) / n) + 1e-3);
  }
}

TEST_CASE("CLL with full accommodation has the diffuse distributions (chi-square against the exact CDFs)") {
  // Normal speed ratio u: flux-weighted, CDF 1 - exp(-u^2); tangential: normal with variance 1/2.
  const double tw = 300, vw = std::sqrt(2 * kB * tw / m_n2);
  const int n = 100000, bins = 20;
  for (int model = 0; model < 2; ++model) {
    CAPTURE(model);
    Rng rng(5, static_cast<std::uint64_t>(model), 0);
    std::vector<double> cn(bins, 0), ct(bins, 0);
    for (int i = 0; i < n; ++i) {
      auto h = incident(Vec3(0.4 * vw, 0, -1.3 * vw), tw);
      if (model == 0)
        Cll(1.0, 1.0).reflect(h, rng);
      else
        Diffuse{}.reflect(h, rng);
      const double u = h.velocity.z() / vw;
      const double p = 1 - std::exp(-u * u);  // probability-integral transform: uniform if right
      cn[std::min(bins - 1, static_cast<int>(p * bins))] += 1;
      const double t = h.velocity.x() / vw;
      const double q = 0.5 * (1 + std::erf(t));  // CDF of N(0, 1/2)
      ct[std::min(bins - 1, static_cast<int>(q * bins))] += 1;
    }
    double xn = 0, xt = 0;
    const double e = static_cast<double>(n) / bins;
    for (int b = 0; b < bins; ++b) {
      xn += (cn[b] - e) * (cn[b] - e) / e;
      xt += (ct[b] - e) * (ct[b] - e) / e;
    }
    CHECK(chi2_p(xn, bins - 1) > 1e-3);
    CHECK(chi2_p(xt, bins - 1) > 1e-3);
  }
}

TEST_CASE("wall models reject accommodation outside [0, 1]") {
  CHECK_THROWS_AS(Maxwell(1.5), invalid_argument);
  CHECK_THROWS_AS(Cll(-0.1, 0.5), invalid_argument);
  CHECK_THROWS_AS(Cll(0.5, 2.0), invalid_argument);
}
