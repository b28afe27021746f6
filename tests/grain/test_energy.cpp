// Energy of a granular gas: conservation for elastic, frictionless grains (with its dt^2
// convergence under velocity Verlet), and Haff's cooling law for inelastic grains.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <regolith/grain.hpp>
#include <vector>

using namespace regolith;
using namespace regolith::grain;

namespace {
constexpr double radius = 0.5e-3;

// n^3 grains on a jittered lattice in a periodic cube of solid fraction phi, Gaussian
// velocities rescaled to granular temperature m sigma_v^2 exactly, zero total momentum.
template <class Sim>
void fill_gas(Sim& sim, int n_side, double box, double sigma_v, std::uint64_t seed) {
  const double a = box / n_side;
  std::vector<Vec3> v;
  for (int i = 0; i < n_side; ++i)
    for (int j = 0; j < n_side; ++j)
      for (int k = 0; k < n_side; ++k) {
        Rng rng(seed, 0, static_cast<std::uint32_t>((i * n_side + j) * n_side + k));
        const Vec3 jitter = (a - 2.2 * radius) * 0.5 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        sim.insert({.position = Vec3((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a) + jitter, .radius = radius});
        v.push_back(Vec3(rng.normal(), rng.normal(), rng.normal()));
      }
  Vec3 mean = Vec3::Zero();
  for (const auto& x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double s2 = 0.0;
  for (auto& x : v) x -= mean, s2 += x.squaredNorm();
  const double scale = sigma_v / std::sqrt(s2 / (3.0 * static_cast<double>(v.size())));
  for (std::size_t i = 0; i < v.size(); ++i) sim.grains().set_velocity(static_cast<Index>(i), scale * v[i]);
}

DemSettings gas_settings(double box, double dt) {
  DemSettings s;
  s.time_step = dt;
  s.domain = {Vec3::Zero(), Vec3::Constant(box), {true, true, true}};
  s.skin = 0.2 * radius;
  return s;
}

double box_for(int n, double phi) {
  return std::cbrt(n * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius / phi);
}
}  // namespace

TEST_CASE("Elastic frictionless grains conserve energy without drift, with a dt^2 error") {
  Material mat = Material::lunar_regolith();
  mat.restitution = 1.0;
  mat.friction = 0.0;
  const int n_side = 10;  // 1000 grains
  const double box = box_for(n_side * n_side * n_side, 0.05);
  const double m_eff = 0.5 * sphere_mass(2 * radius, mat.density);
  const double tc = std::numbers::pi * std::sqrt(m_eff / mat.normal_stiffness);

  // Energy error of a run over `steps` steps of tc / per_contact: max and RMS relative
  // deviation and the drift (least-squares slope times duration).
  struct Errors {
    double max, rms, drift;
    long long contacts;
  };
  auto run = [&](double per_contact, long long steps, int sample) {
    Dem<LinearSpringDashpot, VelocityVerlet> sim({mat}, gas_settings(box, tc / per_contact));
    fill_gas(sim, n_side, box, 0.05, 7);
    sim.step();
    const double e0 = sim.kinetic_energy() + sim.contact_energy();
    double mx = 0.0, ss = 0.0, st = 0.0, stt = 0.0, se = 0.0, ste = 0.0;
    long long count = 0, contacts = 0;
    for (long long s = 0; s < steps; s += sample) {
      sim.run(sample);
      const double rel = (sim.kinetic_energy() + sim.contact_energy() - e0) / e0;
      const double t = sim.time();
      mx = std::max(mx, std::abs(rel));
      ss += rel * rel, st += t, stt += t * t, se += rel, ste += t * rel;
      contacts += sim.contact_count();
      ++count;
    }
    const double c = static_cast<double>(count);
    const double slope = (c * ste - st * se) / (c * stt - st * st);
    return Errors{mx, std::sqrt(ss / c), slope * sim.time(), contacts};
  };

  // 1e5 steps at 50 steps per contact: about two collisions per grain.
  const auto long_run = run(50.0, 100000, 100);
  CHECK(long_run.contacts > 0);
  CHECK(long_run.max < 1e-4);
  CHECK(std::abs(long_run.drift) < 1e-4);

  // Step halved twice over the same 400 contact times: the largest energy excursion (the
  // in-contact error of velocity Verlet, (omega dt)^2/4 of the contact energy) falls as dt^2.
  // Fitted exponent of max error vs dt; the statistic is a maximum over a few hundred
  // collisions, so its exponent scatters by ~0.2 (measured 2.08).
  std::array<double, 3> worst{};
  const std::array<double, 3> per{25.0, 50.0, 100.0};
  for (std::size_t r = 0; r < 3; ++r) {
    const auto e = run(per[r], static_cast<long long>(400 * per[r]), static_cast<int>(per[r] / 5));
    worst[r] = e.max;
  }
  const double exponent = std::log2(worst[0] / worst[2]) / 2.0;
  MESSAGE("max energy error at tc/25, /50, /100: " << worst[0] << ", " << worst[1] << ", " << worst[2] << "; exponent "
                                                   << exponent);
  CHECK(exponent > 1.75);
  CHECK(exponent < 2.25);
}

TEST_CASE("An inelastic granular gas cools by Haff's law T0 / (1 + t/tau)^2") {
  // tau^-1 = (1 - e^2)(2/3) n sigma^2 g2(phi) sqrt(pi T0/m) (Haff 1983; Brilliantov & Poeschel
  // 2004), g2 from Carnahan-Starling; granular temperature T = m <v_x^2>.
  Material mat = Material::lunar_regolith();
  mat.restitution = 0.9;  // weakly inelastic: the homogeneous cooling state stays stable in this box
  mat.friction = 0.0;
  const int n_side = 10;
  const double phi = 0.1, sigma_v = 0.2;
  const double box = box_for(n_side * n_side * n_side, phi);
  const double m = sphere_mass(2 * radius, mat.density);
  const double tc = std::numbers::pi * std::sqrt(0.5 * m / mat.normal_stiffness);
  // Equilibrate the structure first (elastic grains, ~3 collision times): a lattice start
  // has no pairs at contact and would collide too rarely at first.
  Material elastic = mat;
  elastic.restitution = 1.0;
  Dem<LinearSpringDashpot, VelocityVerlet> warm({elastic}, gas_settings(box, tc / 50.0));
  fill_gas(warm, n_side, box, sigma_v, 11);
  while (warm.time() < 0.01) warm.step();
  Dem<LinearSpringDashpot, VelocityVerlet> sim({mat}, gas_settings(box, tc / 50.0));
  double s2w = 0.0;
  for (Index i = 0; i < warm.grains().size(); ++i) s2w += warm.grains().velocity(i).squaredNorm();
  const double rescale = sigma_v / std::sqrt(s2w / 3000.0);
  for (Index i = 0; i < warm.grains().size(); ++i)
    sim.insert(
        {.position = warm.grains().position(i), .velocity = rescale * warm.grains().velocity(i), .radius = radius});
  const double n = 1000.0 / (box * box * box), sigma = 2 * radius;
  const double g2 = (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3);
  const double inv_tau = (1.0 - mat.restitution * mat.restitution) * (2.0 / 3.0) * n * sigma * sigma * g2 *
                         std::sqrt(std::numbers::pi) * sigma_v;
  const double tau = 1.0 / inv_tau;
  auto temperature_ratio = [&] {
    double s2 = 0.0;
    for (Index i = 0; i < sim.grains().size(); ++i) s2 += sim.grains().velocity(i).squaredNorm();
    return s2 / (3.0 * 1000.0) / (sigma_v * sigma_v);
  };
  // fit sqrt(T0/T) - 1 = t / tau through the origin over t in (0, tau/2]
  double sxy = 0.0, sxx = 0.0;
  const int samples = 20;
  for (int k = 1; k <= samples; ++k) {
    while (sim.time() < 0.5 * k * tau / samples) sim.step();
    const double y = 1.0 / std::sqrt(temperature_ratio()) - 1.0;
    sxy += sim.time() * y, sxx += sim.time() * sim.time();
  }
  const double tau_fit = sxx / sxy;
  MESSAGE("Haff tau: theory " << tau << " s, fitted " << tau_fit << " s; T(tau/2)/T0 = " << temperature_ratio());
  // ~1e4 collisions sampled: statistical error ~1.5%; 5% allows 3 sigma plus the soft-sphere
  // and velocity-distribution (a2) corrections of order 1%.
  CHECK(tau_fit == regolith::test::rel(tau, 0.05));
  CHECK(temperature_ratio() == regolith::test::rel(1.0 / 2.25, 0.05));
}
