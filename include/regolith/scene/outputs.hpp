// The plume-surface scene's files: the gas and grain fields in the meridian plane (VTK), the
// erosion profile and the convergence history (CSV), the reference's extraction lines
// (Bajpai et al. 2024, Figs. 15-18: the vertical lines r = 15 and 35 m and the
// horizontal lines 1.5 and 3.5 m below the exit, gas and grains), and PNG plots of them with
// axes fitted to the data and one y axis per unit.
//
// Non-finite values (cells no molecule or grain visited) are written as 0 in the VTK files
// and the lines, so that every reader takes them; the CSVs of the erosion and the history
// hold only finite values.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/coupling/grain_phase.hpp"
#include "regolith/gas/gas_field.hpp"
#include "regolith/io/csv.hpp"
#include "regolith/io/plot.hpp"
#include "regolith/io/vtk.hpp"
#include "regolith/io/vtk_xml.hpp"
#include "regolith/scene/grain_statistics.hpp"
#include "regolith/scene/plume_surface.hpp"

namespace regolith::scene {

namespace detail {
inline double finite_or_zero(double v) noexcept { return std::isfinite(v) ? v : 0.0; }
/// Cell centres from cell edges.
inline std::vector<double> centres(const std::vector<double>& edges) {
  std::vector<double> c(edges.size() - 1);
  for (std::size_t i = 0; i < c.size(); ++i) c[i] = 0.5 * (edges[i] + edges[i + 1]);
  return c;
}
}  // namespace detail

/// The gas field and (if given) a grain phase in the meridian plane: r along VTK x, the height
/// along y, one cell `thickness` [m] along z; vectors as (radial, vertical, azimuthal).
template <class Grid>
requires Grid::axisymmetric void write_meridian_vtk(
    const std::string& path, const Grid& grid, const gas::GasField& field, const coupling::GrainPhaseSampler* phase,
    double thickness, const std::string& title = "regolith plume_surface: r along x, height along y") {
  require_positive("write_meridian_vtk thickness [m]", thickness);
  const coupling::CellLayout layout = coupling::meridian_plane_layout(grid);
  std::vector<double> nd, t;
  nd.reserve(layout.order.size());
  t.reserve(layout.order.size());
  Array3X u(3, static_cast<Index>(layout.order.size()));
  Index k = 0;
  for (const std::uint32_t c : layout.order) {
    const gas::CellState s = field.state(c);
    nd.push_back(detail::finite_or_zero(s.number_density));
    t.push_back(detail::finite_or_zero(s.temperature));
    u.col(k++) = Vec3(detail::finite_or_zero(s.velocity[1]), detail::finite_or_zero(s.velocity[0]),
                      detail::finite_or_zero(s.velocity[2]));
  }
  io::VtkFields f;
  f.scalar("gas_number_density", nd).vector("gas_velocity", u).scalar("gas_temperature", t);
  if (phase != nullptr) phase->append_vtk_fields(f, layout);
  const auto r_edges = grid.radial_edges();
  const auto x_edges = grid.axial_edges();
  io::write_vtk_rectilinear_cells(path, std::vector<double>(r_edges.begin(), r_edges.end()),
                                  std::vector<double>(x_edges.begin(), x_edges.end()), {0.0, thickness}, f, title);
}

/// The erosion profile per ground ring: eq. 28's dynamic pressure (or the wall shear) and
/// the flux under stage 2's gas and under the last field, and the mass each ring lost.
template <class Scene>
void write_erosion_csv(const std::string& path, const Scene& sc) {
  const auto& rings = sc.injector().rings();
  io::CsvWriter csv(path, {"r_inner_m", "r_outer_m", "dynamic_pressure_10cm_stage2_pa", "flux_stage2_kg_m2_s",
                           "dynamic_pressure_10cm_last_pa", "flux_last_kg_m2_s", "eroded_kg_m2"});
  for (std::size_t i = 0; i < rings.rings(); ++i)
    csv.row({rings.edges[i], rings.edges[i + 1], sc.plume_loads()[i].shear, sc.plume_erosion_flux()[i],
             sc.loads()[i].shear, sc.erosion_flux()[i], sc.injector().eroded_mass()[i] / rings.area(i)});
}

/// The scene's convergence history, a row every history_every() steps or intervals.
template <class Scene>
void write_history_csv(const std::string& path, const Scene& sc) {
  io::CsvWriter csv(path, {"stage", "time_s", "molecules", "real_grains", "grain_kinetic_energy_j", "departed_kg"});
  for (const auto& h : sc.history())
    csv.row({static_cast<double>(h.stage), h.time, h.molecules, h.grains, h.grain_kinetic_energy, h.departed});
}

/// The columns of an extraction line.
inline const std::vector<std::string>& line_columns() {
  static const std::vector<std::string> cols{"position_m",     "gas_number_density", "gas_u_radial",
                                             "gas_u_vertical", "gas_temperature",    "grain_volume_fraction",
                                             "grain_u_radial", "grain_u_vertical",   "grain_temperature"};
  return cols;
}

/// One extraction line through the cell centres of the gas grid: vertical at radius `radius`
/// (position = depth below the exit plane at `exit_height`), or horizontal at `depth` below
/// the exit (position = r). Rows as line_columns().
struct ExtractionLine {
  enum class Kind { vertical, horizontal };
  Kind kind = Kind::vertical;
  double at = 15.0;  ///< the radius of a vertical line, the depth below the exit of a horizontal one [m]
  std::vector<std::vector<double>> rows;

  template <class Grid>
  static ExtractionLine sample(Kind kind, double at, double exit_height, const Grid& grid, const gas::GasField& field,
                               const coupling::GrainPhaseSampler& phase) {
    require_finite("ExtractionLine position [m]", at);
    ExtractionLine line{kind, at, {}};
    auto row = [&](double pos, std::uint32_t c) {
      const gas::CellState s = field.state(c);
      const coupling::GrainPhaseFields g = phase.mean(c);
      using detail::finite_or_zero;
      line.rows.push_back({pos, s.number_density, finite_or_zero(s.velocity[1]), finite_or_zero(s.velocity[0]),
                           finite_or_zero(s.temperature), g.volume_fraction, finite_or_zero(g.velocity[1]),
                           finite_or_zero(g.velocity[0]), finite_or_zero(g.temperature)});
    };
    const auto xe = grid.axial_edges();
    const auto re = grid.radial_edges();
    if (kind == Kind::vertical) {
      for (const double x : detail::centres(std::vector<double>(xe.begin(), xe.end())))
        row(exit_height - x, grid.cell_of(x, at, 0.0));
    } else {
      for (const double r : detail::centres(std::vector<double>(re.begin(), re.end())))
        row(r, grid.cell_of(exit_height - at, r, 0.0));
    }
    return line;
  }
  void write_csv(const std::string& path) const {
    io::CsvWriter csv(path, line_columns());
    for (const auto& r : rows) csv.row(r);
  }
  /// The largest grain radial velocity on the line where grains were seen [m/s] (0: none).
  [[nodiscard]] double peak_grain_radial_velocity() const noexcept {
    double peak = 0.0;
    for (const auto& r : rows)
      if (r[5] > 0.0) peak = std::max(peak, r[6]);
    return peak;
  }
};

namespace detail {
/// [lo, hi] of column `col` (0-based) over rows, padded by 5 % (a flat column by +-1).
inline std::pair<double, double> fitted_range(const std::vector<std::vector<double>>& rows, std::size_t col) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& r : rows)
    if (std::isfinite(r[col])) lo = std::min(lo, r[col]), hi = std::max(hi, r[col]);
  if (!(lo <= hi)) return {0.0, 1.0};
  if (hi - lo <= 0.0) return {lo - 1.0, hi + 1.0};
  const double pad = 0.05 * (hi - lo);
  return {lo - pad, hi + pad};
}
inline std::string range_text(std::pair<double, double> r) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.6g:%.6g]", r.first, r.second);
  return buf;
}
}  // namespace detail

/// A PNG of a vertical extraction line: the grains' and the gas's radial velocity against the
/// depth below the exit, each on its own y axis (their speeds differ by ~30x), the axes fitted
/// to the data. False when gnuplot is absent (the script is left beside the CSV).
inline bool plot_vertical_line(const ExtractionLine& line, const std::string& csv, const std::string& png) {
  const auto grain = detail::fitted_range(line.rows, 6), gas_u = detail::fitted_range(line.rows, 2);
  char title[128];
  std::snprintf(title, sizeof title, "radial velocity on the line r = %g m", line.at);
  const std::string s = "set terminal pngcairo size 900,600 noenhanced\nset datafile separator ','\nset output '" +
                        png + "'\nset title '" + title +
                        "'\nset xlabel 'depth below the nozzle exit [m]'\n"
                        "set ylabel 'grain radial velocity [m/s]'\nset y2label 'gas radial velocity [m/s]'\n"
                        "set ytics nomirror\nset y2tics\nset yrange " +
                        detail::range_text(grain) + "\nset y2range " + detail::range_text(gas_u) +
                        "\nset key bottom left\nplot '" + csv +
                        "' every ::1 using 1:($6>0?$7:1/0) with linespoints lw 2 pt 7 ps 0.6 "
                        "title 'grains, where they fly (left axis)', "
                        "'' every ::1 using 1:3 axes x1y2 with lines lw 2 title 'gas (right axis)'\n";
  return io::run_gnuplot(png + ".gp", s);
}

/// PNGs of the erosion profile (flux against r under stage 2's and the last gas field, r up
/// to the outermost eroding ring) and of the grain stages' convergence history.
template <class Scene>
bool plot_erosion_and_history(const Scene& sc, const std::string& erosion_csv, const std::string& history_csv,
                              const std::string& prefix) {
  const auto& rings = sc.injector().rings();
  double r_max = 0.0;
  for (std::size_t i = 0; i < rings.rings(); ++i)
    if (sc.plume_erosion_flux()[i] > 0.0 || sc.erosion_flux()[i] > 0.0) r_max = rings.edges[i + 1];
  if (!(r_max > 0.0)) r_max = rings.edges.back();
  char xr[64];
  std::snprintf(xr, sizeof xr, "[0:%.6g]", r_max);
  const std::string s =
      "set terminal pngcairo size 900,600 noenhanced\nset datafile separator ','\n"
      "set output '" +
      prefix +
      "_erosion.png'\nset title 'erosion mass flux per ground ring'\n"
      "set xlabel 'r [m]'\nset ylabel 'mass flux [kg/(m^2 s)]'\nset xrange " +
      xr + "\nplot '" + erosion_csv +
      "' every ::1 using (($1+$2)/2):4 with steps lw 2 title 'under the stage-2 gas', "
      "'' every ::1 using (($1+$2)/2):6 with steps lw 2 title 'under the last gas field'\n"
      "set xrange [*:*]\nset output '" +
      prefix +
      "_history.png'\nset title 'convergence of the grain stages'\n"
      "set xlabel 'grain time [s]'\nset ylabel 'real grains in the domain'\nset y2label 'grain kinetic energy [J]'\n"
      "set ytics nomirror\nset y2tics\nset key top left\nplot '" +
      history_csv +
      "' every ::1 using ($1!=2&&$1!=4?$2:1/0):4 with lines lw 2 title 'grains (left axis)', "
      "'' every ::1 using ($1!=2&&$1!=4?$2:1/0):5 axes x1y2 with lines lw 2 title 'kinetic energy (right axis)'\n";
  return io::run_gnuplot(prefix + "_plots.gp", s);
}

/// The grain statistics of a plume-surface run, observed after every grain interval (attach
/// with `sc.set_observer(std::ref(watch))`): crossings of the reference's cylinders r = R,
/// each grain's largest height, sampled trajectories, and the span of grain time each stage
/// covered, so that summaries are per stage.
struct SprayWatch {
  RadialCrossings crossings;
  HeightProfile heights;
  TrajectoryRecorder paths;
  std::array<double, 6> start{}, end{};  ///< grain time [s] at the first and last observation of stage k
  std::array<bool, 6> seen{};

  /// The statistics of a scene's spray: crossings of the cylinders `radii` [m] counted with
  /// the scene's W, heights and trajectories above the scene's ground.
  template <class Scene>
  [[nodiscard]] static SprayWatch for_scene(const Scene& sc, std::vector<double> radii,
                                            TrajectorySettings paths = {.max_lines = 200, .id_stride = 25, .every = 50},
                                            double lofted_height = 0.01) {
    paths.ground = sc.frame().ground;
    return SprayWatch{RadialCrossings({.radii = std::move(radii),
                                       .weight = sc.parcel_weight(),
                                       .ground = sc.frame().ground,
                                       .speed_bins = 600,    // 1 m/s
                                       .angle_bins = 720}),  // 0.25 degrees
                      HeightProfile({.ground = sc.frame().ground, .lofted_height = lofted_height}),
                      TrajectoryRecorder(std::move(paths))};
  }

  template <class Scene>
  void operator()(const Scene& sc, int stage) {
    crossings.observe(sc.dem());
    heights.observe(sc.dem());
    paths.observe(sc.dem());
    const auto k = static_cast<std::size_t>(require_count("SprayWatch stage", stage, 0, 5));
    if (!seen[k]) start[k] = sc.dem().time(), seen[k] = true;
    end[k] = sc.dem().time();
  }
  [[nodiscard]] bool saw(int stage) const { return seen.at(static_cast<std::size_t>(stage)); }
  /// Outward crossings of cylinder `radius_index` during `stage` (empty if the stage ran no grains).
  [[nodiscard]] CrossingSummary summary(int stage, std::size_t radius_index = 0) const {
    if (!saw(stage)) return {};
    const auto k = static_cast<std::size_t>(stage);
    return crossings.summary(radius_index, start[k], end[k] + 1e-12);
  }
  /// A quantile of a crossing quantity during `stage` (0 when there is none).
  [[nodiscard]] double quantile(int stage, CrossingQuantity q, double p, std::size_t radius_index = 0) const {
    if (!saw(stage)) return 0.0;
    const auto k = static_cast<std::size_t>(stage);
    const double v = crossings.quantile(radius_index, q, p, start[k], end[k] + 1e-12);
    return std::isfinite(v) ? v : 0.0;
  }
  /// The crossings CSV, per-stage histograms (CSV and PNG) and the trajectories.
  void write(const std::string& prefix) const {
    if (!paths.lines().empty()) paths.write_vtp(prefix + "_trajectories.vtp", prefix + "_trajectories_3d.vtp");
    crossings.write_records_csv(prefix + "_crossings.csv");
    for (const int k : {3, 5})
      if (saw(k)) {
        const std::string h = prefix + "_crossings_stage" + std::to_string(k) + "_histograms.csv";
        crossings.write_histograms_csv(h, start[static_cast<std::size_t>(k)], end[static_cast<std::size_t>(k)]);
        crossings.plot_histograms(h, prefix + "_crossings_stage" + std::to_string(k) + ".png");
      }
  }
};

/// Prints what a stage did (one line).
inline void print_stage_report(std::FILE* out, const StageReport& r, double parcel_weight) {
  const int k = r.stage;
  if (r.resumed) {
    std::fprintf(out, "stage %d: resumed from a checkpoint at step %lld (%.1f ms simulated), %.0f molecules\n", k,
                 r.steps, 1e3 * r.simulated_time, r.molecules);
    if (std::isfinite(r.erosion_coefficient))
      std::fprintf(out, "erosion: the law's coefficient K = %.4e, %.4f kg/s over the eroding rings\n",
                   r.erosion_coefficient, r.erosion_rate);
    return;
  }
  if (!r.ran) {
    std::fprintf(out, "stage %d: absent (one-way coupling)\n", k);
    return;
  }
  if (k == 2 || k == 4) {
    std::fprintf(out,
                 "stage %d: %s after %lld of %lld steps, %.1f ms simulated, %.1f s wall; %.0f molecules, %lld grains\n",
                 k, r.steady ? "steady" : "NOT steady (max steps reached)", r.transient_steps, r.steps,
                 1e3 * r.simulated_time, r.wall_seconds, r.molecules, r.grains);
    if (k == 2 && std::isfinite(r.erosion_coefficient))
      std::fprintf(out, "erosion: the law's coefficient K = %.4e, %.4f kg/s over the eroding rings\n",
                   r.erosion_coefficient, r.erosion_rate);
    return;
  }
  std::fprintf(out,
               "stage %d: %s after %lld of %lld intervals, %.1f ms simulated, %.1f s wall; %lld grains (%.3g real), "
               "grain kinetic energy %.3g J; released %.3f kg/s, departed %.3f kg/s over the last balance window\n",
               k, r.steady ? "steady" : "NOT steady (max time reached)", r.transient_steps, r.steps,
               1e3 * r.simulated_time, r.wall_seconds, r.grains, parcel_weight * static_cast<double>(r.grains),
               r.grain_kinetic_energy, r.release_rate, r.departure_rate);
}

/// Prints the run's summary: the erosion rate, the mass ledger, the crossings of the first
/// cylinder per grain stage, heights, departures and the asset's spray. True when the mass
/// ledger closes (released = in the domain + departed, in grains and to round-off in kg).
template <class Scene>
bool print_spray_summary(std::FILE* out, const Scene& sc, const SprayWatch& watch, double hover,
                         double peak_grain_radial_velocity) {
  const MassLedger ml = sc.mass_ledger();
  const double w = sc.parcel_weight();
  const double radius = watch.crossings.settings().radii.front();
  std::fprintf(out, "\nsummary\n");
  std::fprintf(
      out, "  erosion rate           %.4f kg/s (eq. 27 at %.0f m); eroded %.4f kg, %lld grains released (%.3g real)\n",
      sc.report(2).erosion_rate, hover, ml.eroded, ml.released_grains, w * static_cast<double>(ml.released_grains));
  std::fprintf(out, "  mass ledger            released %.6g kg = in domain %.6g + departed %.6g (imbalance %.1e kg)\n",
               ml.released, ml.in_domain, ml.departed, ml.imbalance());
  for (const int k : {3, 5}) {
    const CrossingSummary c = watch.summary(k);
    std::fprintf(out,
                 "  grains at r = %-4g m stage %d: %llu crossings (%.3g kg/s), speed mean %.1f p95 %.1f max %.1f m/s, "
                 "angle p05..p95 %.1f..%.1f deg, T mean %.0f max %.0f K\n",
                 radius, k, static_cast<unsigned long long>(c.outward), c.mass_flux, c.speed.mean, c.speed.p95,
                 c.speed.max, c.angle.p05, c.angle.p95, c.temperature.mean, c.temperature.max);
  }
  const double r3 = watch.quantile(3, CrossingQuantity::radial_speed, 0.95),
               r5 = watch.quantile(5, CrossingQuantity::radial_speed, 0.95);
  std::fprintf(
      out,
      "  %s radial speed p95 at %g m, stage 3 -> 5: %.1f -> %.1f m/s (%+.1f %%; compare --coupling one-way for "
      "the two-way effect alone); peak of the grain radial-velocity profile at %g m (stage 5) %.1f m/s\n",
      Scene::two_way ? "stage 5 in stage-4 gas" : "one-way: same gas    ", radius, r3, r5,
      r3 > 0 ? 100.0 * (r5 / r3 - 1.0) : 0.0, radius, peak_grain_radial_velocity);
  std::fprintf(out, "  maximum height         %.2f m (99th percentile of lofted grains' maxima %.2f m)\n",
               watch.heights.max_height(), watch.heights.grains_lofted() > 0 ? watch.heights.quantile(0.99) : 0.0);
  if constexpr (Scene::hands_off) {
    const auto& ho = sc.hand_off();
    const auto& hl = ho.ledger();
    std::fprintf(out, "  departed the domain    %lld grains, %.4g kg; landed %.4g kg, escaped %.4g kg\n",
                 ml.departed_grains, ml.departed, hl.landed.mass, hl.escaped.mass);
    std::fprintf(out, "  spray at the asset     %.4g kg, %.4g real grains\n", ho.spray().total_mass(),
                 ho.spray().total_grains());
  }
  for (const int k : {2, 3, 4, 5})
    if (sc.report(k).ran && !sc.report(k).steady)
      std::fprintf(out, "  stage %d was NOT steady within its transient budget: raise it (Stages::scale_budgets)\n", k);
  return ml.released_grains == ml.in_domain_grains + ml.departed_grains &&
         std::abs(ml.imbalance()) <= 1e-9 * std::max(ml.released, 1e-300);
}

/// Every file of a finished plume-surface run under `prefix` (the example's outputs, listed in
/// docs/plume-surface.md): the stage-3 and stage-5 fields with their grain phases in the
/// meridian plane (cells `thickness` [m] deep), the spray statistics, the outflow, the history,
/// the erosion profile, the extraction lines (vertical at each crossing radius inside the
/// domain, horizontal 1.5 and 3.5 m below the exit at `hover` [m]), the deposition and the
/// asset's spray (when grains departed), and the plots. Returns the peak grain radial velocity
/// on the first vertical line (stage 5) [m/s].
template <class Scene>
double write_plume_surface_outputs(const Scene& sc, const SprayWatch& watch, const std::string& prefix,
                                   double thickness, double hover) {
  const auto& grid = sc.gas().grid();
  write_meridian_vtk(prefix + "_stage3.vtk", grid, sc.plume_field(), &sc.grain_phase(3), thickness);
  write_meridian_vtk(prefix + "_stage5.vtk", grid, sc.current_field(), &sc.grain_phase(5), thickness);
  watch.write(prefix);
  sc.outflow().write_csv(prefix + "_outflow.csv", 0.0, sc.dem().time());
  write_history_csv(prefix + "_history.csv", sc);
  write_erosion_csv(prefix + "_erosion.csv", sc);
  double peak = 0.0;
  bool first = true;
  for (const double r : watch.crossings.settings().radii) {
    const auto line =
        ExtractionLine::sample(ExtractionLine::Kind::vertical, r, hover, grid, sc.current_field(), sc.grain_phase(5));
    const std::string name = std::to_string(static_cast<int>(std::lround(r)));
    line.write_csv(prefix + "_lines_r" + name + ".csv");
    plot_vertical_line(line, prefix + "_lines_r" + name + ".csv", prefix + "_line_r" + name + ".png");
    if (first) peak = line.peak_grain_radial_velocity(), first = false;
  }
  for (const char* depth : {"1.5", "3.5"})
    ExtractionLine::sample(ExtractionLine::Kind::horizontal, std::stod(depth), hover, grid, sc.current_field(),
                           sc.grain_phase(5))
        .write_csv(prefix + "_lines_depth" + depth + ".csv");
  if constexpr (Scene::hands_off) {
    const auto& ho = sc.hand_off();
    ho.deposition().write_csv(prefix + "_deposition.csv");
    ho.deposition().write_profile_csv(prefix + "_deposition_profile.csv");
    ho.deposition().plot_profile(prefix + "_deposition_profile.csv", prefix + "_deposition.png");
    const double departed = sc.mass_ledger().departed;
    const double grain_time = sc.report(3).simulated_time + sc.report(5).simulated_time;
    if (departed > 0.0) {  // the asset's files are per kg departed
      ho.spray().write_summary_csv(prefix + "_asset.csv", departed / grain_time, departed);
      ho.spray().write_histograms_csv(prefix + "_asset_histograms.csv", departed / grain_time, departed);
    }
  }
  plot_erosion_and_history(sc, prefix + "_erosion.csv", prefix + "_history.csv", prefix);
  return peak;
}

}  // namespace regolith::scene
