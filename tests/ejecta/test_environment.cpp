// The secondary environment at an asset (section 6): importance sampling agrees with the
// brute-force estimator, errors fall as 1/sqrt(N), results do not depend on the thread count,
// and bad settings throw with the parameter's name.
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <regolith/core/parallel.hpp>
#include <regolith/ejecta/environment.hpp>
#include <string>
#include <vector>

namespace ej = regolith::ejecta;

namespace {
// A small configuration both estimators can run: the 3 m x 4 m asset on the surface, craters
// 4-60 m away from impactors of 1e-9 to 1e-5 kg, fragments of 0.1 um to 1 cm.
ej::EnvironmentSettings small(std::uint64_t n, ej::Sampling sampling, std::uint64_t seed = 1) {
  ej::EnvironmentSettings s;
  s.asset = {0.0, 4.0, 3.0};
  s.source_min_distance = 4.0;
  s.source_max_distance = 60.0;
  s.impactor_mass_min = 1e-9;
  s.impactor_mass_max = 1e-5;
  s.diameter_min = 1e-7;
  s.diameter_max = 1e-2;
  s.primaries = n;
  s.ejecta_per_primary = 8;
  s.sampling = sampling;
  s.seed = seed;
  return s;
}
double hits_per_second(const ej::EnvironmentResult& r, const ej::CylinderAsset& a) { return r.hits_per_second(a); }
double hits_error(const ej::EnvironmentResult& r, const ej::CylinderAsset& a) {
  // Faces are correlated only through shared primaries; adding variances is an upper-bound-free
  // approximation good enough for a 4-sigma comparison.
  double v = 0;
  for (int f = 0; f < ej::face_count; ++f) {
    const double e = r.faces[f].error * ej::face_area(a, static_cast<ej::Face>(f));
    v += e * e;
  }
  return std::sqrt(v);
}
}  // namespace

TEST_CASE("importance-sampled environment agrees with the brute-force estimator within 4 sigma") {
  const ej::EjectaEnvironment<> env;
  const auto si = small(8000, ej::Sampling::importance, 3);
  const auto sb = small(100000, ej::Sampling::brute_force, 4);
  const auto ri = env.run(si);
  const auto rb = env.run(sb);
  for (int f = 0; f < 3; ++f) {  // the bottom face of a grounded asset sees nothing
    const double a = ri.faces[f].flux, b = rb.faces[f].flux;
    const double sig = std::hypot(ri.faces[f].error, rb.faces[f].error);
    MESSAGE(std::string(ej::face_name(static_cast<ej::Face>(f)))
            << ": IS " << a << " +- " << ri.faces[f].error << ", brute " << b << " +- " << rb.faces[f].error
            << " per m^2 s");
    CHECK(sig > 0);
    CHECK(std::abs(a - b) < 4 * sig);
  }
  CHECK(ri.faces[3].flux == 0.0);
  CHECK(rb.faces[3].flux == 0.0);
  const double ti = hits_per_second(ri, si.asset), tb = hits_per_second(rb, sb.asset);
  CHECK(std::abs(ti - tb) < 4 * std::hypot(hits_error(ri, si.asset), hits_error(rb, sb.asset)));
  // Importance sampling hits far more often per sample and needs far fewer samples.
  CHECK(double(ri.hits) / ri.ejecta_samples > 20.0 * double(rb.hits) / rb.ejecta_samples);
  // Histograms add up to the face totals.
  for (int q = 0; q < ej::quantity_count; ++q) {
    double sum = 0;
    for (double x : ri.faces[1].histograms[q].flux) sum += x;
    CHECK(sum == regolith::test::rel(ri.faces[1].flux, 1e-12));
  }
}

TEST_CASE("the estimator's error falls as 1/sqrt(N) and matches the spread of independent runs") {
  const ej::EjectaEnvironment<> env;
  std::vector<double> scaled;
  for (std::uint64_t n : {1000u, 4000u, 16000u}) {
    const auto s = small(n, ej::Sampling::importance, 10 + n);
    const auto r = env.run(s);
    scaled.push_back(hits_error(r, s.asset) / hits_per_second(r, s.asset) * std::sqrt(double(n)));
  }
  MESSAGE("relative error * sqrt(N): " << scaled[0] << ", " << scaled[1] << ", " << scaled[2]);
  // sigma * sqrt(N) is constant for a 1/sqrt(N) estimator; its own estimate scatters by ~10-20%
  // at these N for this weight distribution, so 35% bounds the three values.
  CHECK(scaled[1] == regolith::test::rel(scaled[0], 0.35));
  CHECK(scaled[2] == regolith::test::rel(scaled[1], 0.35));
  // Spread of 12 independent replicas at N = 1500 vs the reported sigma (std of a std from 12
  // samples: ~21% one-sigma; the check allows 2.5 of those).
  std::vector<double> totals;
  double reported = 0;
  for (int k = 0; k < 12; ++k) {
    const auto s = small(1500, ej::Sampling::importance, 100 + k);
    const auto r = env.run(s);
    totals.push_back(hits_per_second(r, s.asset));
    reported += hits_error(r, s.asset) / 12;
  }
  double mean = 0, var = 0;
  for (double t : totals) mean += t / totals.size();
  for (double t : totals) var += (t - mean) * (t - mean) / (totals.size() - 1);
  MESSAGE("replica spread " << std::sqrt(var) << ", mean reported sigma " << reported);
  CHECK(std::sqrt(var) == regolith::test::rel(reported, 0.55));
}

TEST_CASE("the environment is identical for 1 and 2 threads") {
  const ej::EjectaEnvironment<> env;
  const auto s = small(3000, ej::Sampling::importance, 7);
  ej::EnvironmentResult r1, r2;
  {
    regolith::ScopedThreads t(1);
    r1 = env.run(s);
  }
  {
    regolith::ScopedThreads t(2);
    r2 = env.run(s);
  }
  CHECK(r1.hits == r2.hits);
  for (int f = 0; f < ej::face_count; ++f) {
    CHECK(r1.faces[f].flux == r2.faces[f].flux);  // bitwise
    CHECK(r1.faces[f].error == r2.faces[f].error);
    for (int q = 0; q < ej::quantity_count; ++q)
      CHECK(r1.faces[f].histograms[q].flux == r2.faces[f].histograms[q].flux);
  }
}

TEST_CASE("other unbiased proposals (by area, by flux) give the same environment") {
  const ej::EjectaEnvironment<> env;
  auto s1 = small(6000, ej::Sampling::importance, 21);
  auto s2 = s1;
  s2.seed = 22;
  s2.distance_sampling = ej::DistanceSampling::area;
  s2.mass_sampling = ej::MassSampling::flux;
  s2.primaries = 15000;
  const auto r1 = env.run(s1), r2 = env.run(s2);
  const double a = hits_per_second(r1, s1.asset), b = hits_per_second(r2, s2.asset);
  MESSAGE("log-uniform proposals " << a << ", natural proposals " << b);
  CHECK(std::abs(a - b) < 4 * std::hypot(hits_error(r1, s1.asset), hits_error(r2, s2.asset)));
}

TEST_CASE("bad environment settings throw with the parameter's name and range") {
  const ej::EjectaEnvironment<> env;
  auto s = small(10, ej::Sampling::importance);
  s.source_min_distance = 2.0;  // inside the 3 m asset
  CHECK_THROWS_WITH_AS((void)env.run(s), doctest::Contains("source_min_distance"), regolith::invalid_argument);
  s = small(10, ej::Sampling::importance);
  s.source_max_distance = 3.0;
  CHECK_THROWS_WITH_AS((void)env.run(s), doctest::Contains("source_max_distance"), regolith::invalid_argument);
  s = small(10, ej::Sampling::importance);
  s.impactor_mass_max = 1e-12;
  CHECK_THROWS_WITH_AS((void)env.run(s), doctest::Contains("impactor_mass_max"), regolith::invalid_argument);
  s = small(10, ej::Sampling::importance);
  s.asset.radius = -1;
  CHECK_THROWS_WITH_AS((void)env.run(s), doctest::Contains("asset radius"), regolith::invalid_argument);
  s = small(10, ej::Sampling::importance);
  s.primaries = 0;
  CHECK_THROWS_WITH_AS((void)env.run(s), doctest::Contains("primaries"), regolith::invalid_argument);
}
