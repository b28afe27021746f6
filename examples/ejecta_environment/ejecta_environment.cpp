// Secondary ejecta environment at a lunar south-pole asset (the numbers section 6 of
// DeStefano 2022 leaves empty).
//
// A vertical cylinder of 3 m radius and 4 m height stands on the surface at the south pole.
// Primary meteoroids follow the Gruen interplanetary flux (eq. 3.3) between 1e-12 and 1 kg with
// the SSP 30425 sporadic speeds moved to the Moon and isotropic arrival (eq. 3.1); they crater
// the regolith (Housen & Holsapple SFA constants, eqs. 5.1-5.6) within 4 m to 20 km of the asset,
// and their ejecta (Rival & Mandeville zenith and azimuth, O'Keefe & Ahrens sizes) fly Kepler arcs
// to the asset. One year, importance sampling; prints the flux on each face, the mean speed and
// the largest particle expected in the year, and writes CSV histograms and PNG plots.
//
// Usage: ejecta_environment [primaries] [primary-flux.csv reference-mass-kg]
//        ejecta_environment --accuracy-cost   (error vs run time with and without importance
//                                              sampling -> accuracy_cost.csv, docs/accuracy-cost.md)
//        ejecta_environment --help            (every argument with its unit, default and range)
//   The optional CSV (columns speed_km_s, zenith_deg, azimuth_deg, flux_m2_yr, e.g. a MEM run
//   converted to CSV) replaces the isotropic default.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <regolith/ejecta.hpp>
#include <regolith/io.hpp>
#include <string>

#include "../common/cli.hpp"

namespace ej = regolith::ejecta;

namespace {
ej::EnvironmentSettings settings(std::uint64_t primaries) {
  ej::EnvironmentSettings s;
  s.asset = {0.0, 4.0, 3.0};
  s.source_min_distance = 4.0;
  s.source_max_distance = 2.0e4;
  s.impactor_mass_min = 1e-12;
  s.impactor_mass_max = 1.0;
  s.diameter_min = 10e-6;
  s.diameter_max = 1e-2;
  s.duration = ej::seconds_per_year;
  s.primaries = primaries;
  s.ejecta_per_primary = 8;
  s.bins.speed_max = 200.0;
  s.seed = 20260613;
  return s;
}

void write_outputs(const ej::EnvironmentResult& r, const ej::EnvironmentSettings& s) {
  const double yr = ej::seconds_per_year;
  for (int q = 0; q < ej::quantity_count; ++q) {
    const std::string name = std::string("ejecta_") + ej::quantity_name(static_cast<ej::Quantity>(q)) + ".csv";
    std::vector<std::string> header{"lower", "upper"};
    for (int f = 0; f < ej::face_count; ++f) {
      header.push_back(std::string("flux_") + ej::face_name(static_cast<ej::Face>(f)) + "_m2_yr");
      header.push_back(std::string("error_") + ej::face_name(static_cast<ej::Face>(f)) + "_m2_yr");
    }
    regolith::io::CsvWriter csv(name, header);
    const auto& e = r.faces[0].histograms[q].edges;
    for (std::size_t b = 0; b + 1 < e.size(); ++b) {
      std::vector<double> row{e[b], e[b + 1]};
      for (int f = 0; f < ej::face_count; ++f) {
        row.push_back(r.faces[f].histograms[q].flux[b] * yr);
        row.push_back(r.faces[f].histograms[q].error[b] * yr);
      }
      csv.row(row);
    }
  }
  (void)s;
}

void plot() {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    std::printf("gnuplot not found: skipping the PNG plots (the CSV files are written)\n");
    return;
  }
  std::ofstream g("ejecta_environment.gp");
  g << "set terminal pngcairo size 900,600\nset datafile separator ','\nset logscale y\nset grid\n"
       "set ylabel 'flux per bin [1/(m^2 yr)]'\nset key top right\n";
  const char* q[] = {"speed_m_s", "zenith_rad", "azimuth_rad", "diameter_m", "source_distance_m"};
  const char* xl[] = {"arrival speed [m/s]", "zenith of arrival [rad] (> pi/2: from below the horizon)",
                      "azimuth of arrival [rad]", "fragment diameter [m]", "source crater distance [m]"};
  for (int i = 0; i < 5; ++i) {
    g << "set output 'ejecta_" << q[i] << ".png'\nset xlabel '" << xl[i] << "'\n";
    g << (i >= 3 ? "set logscale x\n" : "unset logscale x\n");
    g << "plot 'ejecta_" << q[i] << ".csv' every ::1 using (($1+$2)/2):($3>0?$3:1/0) with steps lw 2 title 'top', "
      << "'' every ::1 using (($1+$2)/2):($5>0?$5:1/0) with steps lw 2 title 'side, from above', "
      << "'' every ::1 using (($1+$2)/2):($7>0?$7:1/0) with steps lw 2 title 'side, from below'\n";
  }
  g.close();
  if (std::system("gnuplot ejecta_environment.gp") == 0)
    std::printf("wrote ejecta_*.png (gnuplot script ejecta_environment.gp)\n");
  else
    std::printf("gnuplot failed: see ejecta_environment.gp\n");
}

template <class Env>
int run(const Env& env, const ej::EnvironmentSettings& s, const char* primary_name) {
  const ej::LatLon south_pole{-std::numbers::pi / 2, 0.0};
  std::printf("Asset: cylinder r = %.1f m, h = %.1f m on the surface at latitude %.0f deg\n", s.asset.radius,
              s.asset.height, south_pole.latitude * 180 / std::numbers::pi);
  std::printf("Primaries: %s, %.0e-%.0e kg, craters %.0f m - %.0f km away; %llu primaries x %d ejecta\n", primary_name,
              s.impactor_mass_min, s.impactor_mass_max, s.source_min_distance, s.source_max_distance / 1e3,
              static_cast<unsigned long long>(s.primaries), s.ejecta_per_primary);
  const auto r = env.run(s);
  const double yr = ej::seconds_per_year;
  std::printf("\nEjecta fragments of %.0f um - %.0f mm striking the asset over one year:\n", s.diameter_min * 1e6,
              s.diameter_max * 1e3);
  std::printf("  %-16s %14s %14s %12s\n", "face", "flux [1/m^2/yr]", "1-sigma", "mean v [m/s]");
  for (int f = 0; f < ej::face_count; ++f) {
    const auto& ff = r.faces[f];
    std::printf("  %-16s %14.4g %14.3g %12.2f\n", ej::face_name(static_cast<ej::Face>(f)), ff.flux * yr, ff.error * yr,
                ff.mean_speed);
  }
  double num = 0, den = 0;
  for (int f = 0; f < ej::face_count; ++f) {
    const double w = r.faces[f].flux * ej::face_area(s.asset, static_cast<ej::Face>(f));
    num += w * r.faces[f].mean_speed;
    den += w;
  }
  std::printf("  whole asset: %.4g hits per year, mean arrival speed %.2f m/s\n", r.hits_per_second(s.asset) * yr,
              den > 0 ? num / den : 0.0);
  std::printf("  largest particle expected in the year: %.3g mm\n", r.largest_expected_diameter(s.asset) * 1e3);
  std::printf("  %llu hits from %llu ejecta samples in %.1f s (%.3g samples/s)\n",
              static_cast<unsigned long long>(r.hits), static_cast<unsigned long long>(r.ejecta_samples), r.seconds,
              r.ejecta_samples / r.seconds);
  write_outputs(r, s);
  std::printf("wrote ejecta_{speed_m_s,zenith_rad,azimuth_rad,diameter_m,source_distance_m}.csv\n");
  plot();
  return 0;
}
}  // namespace

// Relative 1-sigma error of the whole-asset hit rate vs wall time, both estimators.
int accuracy_cost() {
  const ej::EjectaEnvironment<> env;
  regolith::io::CsvWriter csv("accuracy_cost.csv", {"sampling", "primaries", "ejecta_samples", "seconds",
                                                    "hits_per_year", "relative_error", "figure_of_merit"});
  std::printf("%-12s %10s %10s %14s %10s %12s\n", "sampling", "primaries", "seconds", "hits/yr", "rel.error",
              "1/(err^2 t)");
  for (const auto sampling : {ej::Sampling::importance, ej::Sampling::brute_force}) {
    for (std::uint64_t n : {5000u, 20000u, 80000u, 320000u}) {
      auto s = settings(sampling == ej::Sampling::importance ? n : 8 * n);
      s.sampling = sampling;
      s.seed = 7 + n;
      const auto r = env.run(s);
      double var = 0;
      for (int f = 0; f < ej::face_count; ++f) {
        const double e = r.faces[f].error * ej::face_area(s.asset, static_cast<ej::Face>(f));
        var += e * e;
      }
      const double total = r.hits_per_second(s.asset);
      const double rel = total > 0 ? std::sqrt(var) / total : 1.0;
      const double fom = 1.0 / (rel * rel * r.seconds);
      const bool is = sampling == ej::Sampling::importance;
      std::printf("%-12s %10llu %10.2f %14.4g %10.3g %12.3g\n", is ? "importance" : "brute",
                  static_cast<unsigned long long>(s.primaries), r.seconds, total * ej::seconds_per_year, rel, fom);
      csv.row({is ? 1.0 : 0.0, double(s.primaries), double(r.ejecta_samples), r.seconds, total * ej::seconds_per_year,
               rel, fom});
    }
  }
  return 0;
}

int main(int argc, char** argv) {
  std::uint64_t primaries = 200000;
  std::string flux_csv;
  double reference_mass = 0.0;
  bool study = false;
  example::Cli cli("ejecta_environment",
                   "Secondary ejecta striking a 3 m x 4 m cylinder at the lunar south pole over one year (Gruen "
                   "flux, isotropic primaries unless a primary-flux CSV is given).");
  cli.option("primaries", primaries, "primary meteoroids sampled (x 8 ejecta each)").at_least(1);
  cli.path("flux-csv", flux_csv,
           "primary flux table replacing the isotropic default (columns speed_km_s, zenith_deg, azimuth_deg, "
           "flux_m2_yr; e.g. a MEM run)");
  cli.option("reference-mass", reference_mass, "the mass the table's flux is counted above", "kg")
      .positive()
      .default_text("none; needed with flux-csv");
  cli.flag("--accuracy-cost", study,
           "error vs run time with and without importance sampling -> accuracy_cost.csv (docs/accuracy-cost.md)");
  cli.footer("Writes ejecta_{speed_m_s,zenith_rad,azimuth_rad,diameter_m,source_distance_m}.csv and PNG plots.");
  cli.parse(argc, argv);
  if (flux_csv.empty() != !cli.given("reference-mass")) {
    std::fprintf(stderr, "regolith: ejecta_environment: a primary-flux CSV needs its reference mass [kg] after it\n");
    return 2;
  }
  try {
    if (study) return accuracy_cost();
    const auto s = settings(primaries);
    if (!flux_csv.empty()) {
      ej::EjectaEnvironment<ej::TabulatedPrimary> env{ej::TabulatedPrimary::from_csv(flux_csv, reference_mass)};
      return run(env, s, flux_csv.c_str());
    }
    const ej::EjectaEnvironment<> env;
    return run(env, s, "Gruen flux, SSP 30425 speeds at the Moon, isotropic");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ejecta_environment: %s\n", e.what());
    return 1;
  }
}
