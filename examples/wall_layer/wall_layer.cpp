// The continuum wall layer alone (docs/wall-layer.md) for a user's edge flow: the compressible
// laminar boundary layer marched along r from a stagnation point, with its wall loads,
// thicknesses, transition and continuum flags per ring, and profiles u, T, rho against height.
//
// Usage:
//   wall_layer --edge stagnation --strain A --pressure P --edge-temperature Te
//              --wall-temperature Tw --radius R [--rings 101]
//     (u_e = A r out to R, p and the static T_e uniform: the flow near a stagnation point)
//   wall_layer --edge FILE.csv          (columns r_m, u_e_m_s, p_pa, t_e_k; r increasing,
//                                        u_e = 0 at a first radius of 0)
// Gas: --species H2O|N2|... (the built-in table), or any of --mu-ref MU [Pa s] --t-ref T [K]
// --omega W --prandtl PR --molar-mass M [kg/mol] --gamma G, which override the species'.
// Other: --points (eta nodes, 201), --transition-re-theta (200), --continuum-knudsen (0.05),
// --planar, --out PREFIX (wall_layer).
// Writes PREFIX.csv (one row per ring: r_m, tau_w_pa, q_w_w_m2, delta99_m, knudsen, then
// delta_star_m, theta_m, re_theta, laminar, continuum, u_e_m_s, p_pa, t_e_k),
// PREFIX_profiles.csv (r_m, y_m, u_m_s, t_k, rho_kg_m3 at five radii) and PREFIX.png.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <regolith/gas.hpp>
#include <regolith/io.hpp>
#include <regolith/layer.hpp>
#include <string>
#include <vector>

using namespace regolith;

int main(int argc, char** argv) {
  CLI::App app{"the continuum wall layer under an edge flow (docs/wall-layer.md)"};
  std::string edge_kind = "stagnation", species = "H2O", out = "wall_layer";
  double strain = 5000.0, pressure = 4000.0, edge_temperature = 2000.0, wall_temperature = 200.0, radius = 1.0;
  int rings = 101, points = 201;
  double transition = 200.0, knudsen = 0.05;
  bool planar = false;
  app.add_option("--edge", edge_kind, "'stagnation' or a CSV file with columns r_m, u_e_m_s, p_pa, t_e_k");
  app.add_option("--strain", strain, "stagnation edge: du_e/dr [1/s]");
  app.add_option("--pressure", pressure, "stagnation edge: pressure [Pa]");
  app.add_option("--edge-temperature", edge_temperature, "stagnation edge: static temperature [K]");
  app.add_option("--wall-temperature", wall_temperature, "ground temperature [K]");
  app.add_option("--radius", radius, "stagnation edge: outer radius [m]");
  app.add_option("--rings", rings, "stagnation edge: rings from r = 0 to the radius");
  app.add_option("--species", species, "gas from the built-in table (H2O, N2, ...)");
  double mu_ref = 0, t_ref = 0, omega = 0, prandtl = 0, molar_mass = 0, gamma = 0;
  auto* o_mu = app.add_option("--mu-ref", mu_ref, "viscosity at --t-ref [Pa s]");
  auto* o_tr = app.add_option("--t-ref", t_ref, "reference temperature of --mu-ref [K]");
  auto* o_om = app.add_option("--omega", omega, "viscosity index (mu ~ T^omega)");
  auto* o_pr = app.add_option("--prandtl", prandtl, "Prandtl number (default: Eucken's)");
  auto* o_mm = app.add_option("--molar-mass", molar_mass, "molar mass [kg/mol]");
  auto* o_ga = app.add_option("--gamma", gamma, "heat-capacity ratio");
  app.add_option("--points", points, "eta grid nodes");
  app.add_option("--transition-re-theta", transition, "laminar below this momentum-thickness Reynolds number");
  app.add_option("--continuum-knudsen", knudsen, "continuum below this lambda_w / delta99");
  app.add_flag("--planar", planar, "planar instead of axisymmetric (radial) wall flow");
  app.add_option("--out", out, "output prefix");
  CLI11_PARSE(app, argc, argv);

  try {
    layer::WallGas gas = layer::WallGas::from_species(gas::species(species));
    if (*o_mu) gas.mu_ref = mu_ref;
    if (*o_tr) gas.t_ref = t_ref;
    if (*o_om) gas.omega = omega;
    if (*o_mm) gas.molecular_mass = molar_mass / constants::avogadro;
    if (*o_ga) {
      gas.gamma = gamma;
      if (!*o_pr) gas.prandtl = layer::eucken_prandtl(gamma);
    }
    if (*o_pr) gas.prandtl = prandtl;
    gas.validate();

    layer::EdgeState edge;
    if (edge_kind == "stagnation") {
      require_positive("--strain [1/s]", strain);
      require_positive("--radius [m]", radius);
      require_count("--rings", rings, 3, 1000000);
      for (int i = 0; i < rings; ++i) {
        const double r = radius * i / (rings - 1.0);
        edge.radius.push_back(r);
        edge.velocity.push_back(strain * r);
        edge.pressure.push_back(pressure);
        edge.temperature.push_back(edge_temperature);
      }
    } else {
      const io::CsvTable t = io::read_csv(edge_kind);
      const std::size_t cr = t.column("r_m"), cu = t.column("u_e_m_s"), cp = t.column("p_pa"), ct = t.column("t_e_k");
      for (const auto& row : t.rows) {
        edge.radius.push_back(row[cr]);
        edge.velocity.push_back(row[cu]);
        edge.pressure.push_back(row[cp]);
        edge.temperature.push_back(row[ct]);
      }
    }
    layer::MarchSettings set;
    set.wall_temperature = wall_temperature;
    set.geometry = planar ? layer::Geometry::planar : layer::Geometry::axisymmetric;
    set.numerics.points = points;
    set.transition_re_theta = transition;
    set.continuum_knudsen = knudsen;
    const layer::WallLayer L = layer::march(gas, edge, set);

    {
      io::CsvWriter csv(out + ".csv", {"r_m", "tau_w_pa", "q_w_w_m2", "delta99_m", "knudsen", "delta_star_m", "theta_m",
                                       "re_theta", "laminar", "continuum", "u_e_m_s", "p_pa", "t_e_k"});
      for (const auto& r : L.rings)
        csv.row({r.radius, r.loads.shear, r.loads.heat_flux, r.loads.delta99, r.loads.knudsen,
                 r.loads.displacement_thickness, r.loads.momentum_thickness, r.re_theta, r.laminar ? 1.0 : 0.0,
                 r.continuum ? 1.0 : 0.0, r.edge_velocity, r.pressure, r.edge_temperature});
    }
    // Profiles at five rings spread over the attached layer (block per ring for gnuplot).
    std::vector<std::size_t> picks;
    for (int k = 1; k <= 5; ++k) picks.push_back(std::min(L.rings.size() - 1, k * (L.rings.size() - 1) / 5));
    {
      io::CsvWriter csv(out + "_profiles.csv", {"r_m", "y_m", "u_m_s", "t_k", "rho_kg_m3"});
      for (const std::size_t i : picks) {
        const auto& p = L.rings[i].profile;
        for (std::size_t j = 0; j < p.height.size(); ++j)
          csv.row({L.rings[i].radius, p.height[j], p.velocity[j], p.temperature[j], p.density[j]});
      }
    }
    std::size_t laminar = 0, continuum = 0;
    double peak_tau = 0, peak_tau_r = 0;
    for (const auto& r : L.rings) {
      laminar += r.laminar;
      continuum += r.continuum;
      if (r.loads.shear > peak_tau) {
        peak_tau = r.loads.shear;
        peak_tau_r = r.radius;
      }
    }
    std::printf("gas: mu_ref %.4g Pa s at %.0f K, omega %.3f, Pr %.4f, gamma %.4f, m %.4g kg\n", gas.mu_ref, gas.t_ref,
                gas.omega, gas.prandtl, gas.gamma, gas.molecular_mass);
    std::printf(
        "rings %zu (of %zu): laminar %zu, continuum %zu; peak tau_w %.4g Pa at r = %.3f m; q_w at the first ring (r = "
        "%.3g m): %.4g W/m^2\n",
        L.rings.size(), edge.radius.size(), laminar, continuum, peak_tau, peak_tau_r, L.rings.front().radius,
        L.rings.front().loads.heat_flux);
    if (L.separated) std::printf("the layer separates at r = %.4f m\n", L.separation_radius);

    // Profiles are selected by their ring's radius (written with 17 digits, so equal here).
    std::string u_plot, t_plot;
    for (const std::size_t i : picks) {
      char sel[160];
      std::snprintf(sel, sizeof sel, "(abs($1 - %.17g) <= 1e-12 * (1 + %.17g) ? $2 : 1/0)", L.rings[i].radius,
                    L.rings[i].radius);
      char title[64];
      std::snprintf(title, sizeof title, "r = %.3g m", L.rings[i].radius);
      const std::string sep = u_plot.empty() ? "plot " : ", ";
      u_plot += sep + "'" + out + "_profiles.csv' using 3:" + sel + " with lines lw 2 title '" + title + "'";
      t_plot += sep + "'" + out + "_profiles.csv' using 4:" + sel + " with lines lw 2 title '" + title + "'";
    }
    const std::string script =
        "set terminal pngcairo size 1500,500 noenhanced\nset datafile separator ','\nset output '" + out +
        ".png'\nset multiplot layout 1,3\nset xlabel 'r [m]'\nset ylabel 'tau_w [Pa]'\nset y2label 'q_w [W/m^2]'\n"
        "set ytics nomirror\nset y2tics\nplot '" +
        out +
        ".csv' using 1:2 every ::1 with lines lw 2 title 'tau_w', '' "
        "using 1:3 every ::1 axes x1y2 with lines lw 2 title 'q_w'\nunset y2label\nunset y2tics\nset ytics mirror\n"
        "set xlabel 'u [m/s]'\nset ylabel 'height y [m]'\n" +
        u_plot + "\nset xlabel 'T [K]'\n" + t_plot + "\nunset multiplot\n";
    if (!io::run_gnuplot(out + ".gp", script)) std::printf("gnuplot not run; the script is %s.gp\n", out.c_str());
    std::printf("wrote %s.csv, %s_profiles.csv, %s.png\n", out.c_str(), out.c_str(), out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
