// The landing dust spray end to end (Bajpai et al. 2024 sections II F-H and III,
// stages 2-5): a water-vapour plume from the reference's nozzle exit state (1.03e-3 kg/m^3,
// 553 K, 2779 m/s, 0.81 m exit radius) 4 m above a 200 K diffuse ground (stage 2); the
// ground eroded by Metzger's power law (eq. 26, beta = 1) driven by the dynamic pressure
// 10 cm above it (eq. 28) and calibrated to the Apollo rate (eq. 27, h in km: 0.64 kg/s at
// 4 m); the eroded grains (1 mm, Table II contacts, lunar gravity) carried and heated by the
// frozen gas (stage 3), the gas updated by them (stage 4, two-way) and the grains again in
// the updated gas (stage 5); grains that leave the 36 m domain fly on to where they land
// (deposition map) and to a 3 m x 4 m cylinder 100 m away (scene::BallisticHandOff).
//
// The default is the reference's case made small enough to run in minutes on 2 cores:
// 10 cm cells (the reference resolves the mean free path), 2500 molecules emitted per step,
// parcels of W real grains so that ~1-2 thousand grains fly at once. --scale s refines it
// toward the reference: cells / s, molecules x s^2, W / s^3 (cost ~ s^3 or more).
//
// Usage: plume_surface [--diameter 1e-3 | --distribution carrier] [--coupling two-way|one-way]
//                      [--contacts on|off] [--restitution 0.8] [--heat on|off] [--rotation on|off] [--scale 1]
//                      [--weight W] [--seed 2026] [--out plume_surface] [--quick]
//                      [--save-plume FILE | --resume-plume FILE]
//                      [--grid uniform|graded] [--fine 0.0125] [--coarse 0.1] [--growth 1.1]
// --grid graded: the gas on a GradedAxisymmetricGrid (fine cells at the ground, the exit plane,
// the axis and the lip; docs/accuracy-cost.md, "Gas dials", measures what it changes), with
// contacts and heat on (other flags are refused); either coupling.
// --rotation off: grains never rotate, as the reference assumes (its section II I, assumption 4);
// a grain sliding on the ground then slows at mu g instead of rolling on at 5/7 of its speed.
// --quick: a small plume and short stages (seconds; the test suite runs it).
// Writes <out>_stage3.vtk (stage-2 gas, stage-3 grains) and <out>_stage5.vtk (the last gas
// field, stage-5 grains) in the meridian plane,
// <out>_trajectories.vtk (grain paths as polylines), <out>_erosion.csv, <out>_lines_*.csv
// (the reference's extraction lines, gas and grains), <out>_crossings.csv (every grain
// crossing r = 15 and 35 m: speed, angle, temperature; histograms per stage),
// <out>_outflow.csv, <out>_deposition*.csv and
// <out>_asset*.csv (hand-off), and PNG plots (gnuplot). Exit 0, or 1 if the mass ledger
// does not close, 2 on bad arguments, 3 if the run fails.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numbers>
#include <regolith/coupling.hpp>
#include <regolith/ejecta/size_distribution.hpp>
#include <regolith/erosion.hpp>
#include <regolith/gas.hpp>
#include <regolith/grain.hpp>
#include <regolith/io.hpp>
#include <regolith/scene.hpp>
#include <string>
#include <unordered_map>
#include <vector>

using namespace regolith;

namespace {

struct Options {
  double diameter = 1e-3;  // [m]
  bool carrier = false;    // the Carrier size distribution (0.1-5 mm) instead of one diameter
  bool two_way = true, contacts = true, heat = true, quick = false, rotation = true;
  double restitution = 0.8, scale = 1.0, weight = 0.0;  // weight 0: chosen from the diameter
  std::uint64_t seed = 2026;
  std::string out = "plume_surface", save_plume, resume_plume;
  bool graded = false;                               // --grid graded (gas/graded_grid.hpp)
  double fine = 0.0125, coarse = 0.1, growth = 1.1;  // its sizes [m] and growth ratio
};

bool on_off(const std::string& k, const std::string& v) {
  if (v == "on") return true;
  if (v == "off") return false;
  throw invalid_argument("plume_surface: " + k + " '" + v + "' is neither 'on' nor 'off'");
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--quick") {
      o.quick = true;
      continue;
    }
    if (i + 1 >= argc) throw invalid_argument("plume_surface: option " + k + " needs a value");
    const std::string v = argv[++i];
    if (k == "--diameter")
      o.diameter = require_in_range("--diameter [m]", std::atof(v.c_str()), 1e-4, 5e-3);
    else if (k == "--distribution") {
      if (v != "carrier") throw invalid_argument("plume_surface: --distribution '" + v + "' is not 'carrier'");
      o.carrier = true;
    } else if (k == "--coupling") {
      if (v != "one-way" && v != "two-way")
        throw invalid_argument("plume_surface: --coupling '" + v + "' is neither 'one-way' nor 'two-way'");
      o.two_way = v == "two-way";
    } else if (k == "--contacts")
      o.contacts = on_off(k, v);
    else if (k == "--heat")
      o.heat = on_off(k, v);
    else if (k == "--rotation")
      o.rotation = on_off(k, v);
    else if (k == "--restitution")
      o.restitution = require_in_left_open("--restitution", std::atof(v.c_str()), 0.0, 1.0);
    else if (k == "--scale")
      o.scale = require_in_range("--scale", std::atof(v.c_str()), 0.25, 8.0);
    else if (k == "--weight")
      o.weight = require_positive("--weight", std::atof(v.c_str()));
    else if (k == "--seed")
      o.seed = static_cast<std::uint64_t>(std::atoll(v.c_str()));
    else if (k == "--out")
      o.out = v;
    else if (k == "--save-plume")
      o.save_plume = v;
    else if (k == "--resume-plume")
      o.resume_plume = v;
    else if (k == "--grid") {
      if (v != "uniform" && v != "graded")
        throw invalid_argument("plume_surface: --grid '" + v + "' is neither 'uniform' nor 'graded'");
      o.graded = v == "graded";
    } else if (k == "--fine")
      o.fine = require_in_range("--fine [m]", std::atof(v.c_str()), 1e-3, 0.5);
    else if (k == "--coarse")
      o.coarse = require_in_range("--coarse [m]", std::atof(v.c_str()), 1e-3, 2.0);
    else if (k == "--growth")
      o.growth = require_in_range("--growth", std::atof(v.c_str()), 1.0, 2.0);
    else
      throw invalid_argument("plume_surface: unknown option '" + k + "'");
  }
  // The graded grid runs with contacts and heat on, one- or two-way (two instantiations instead
  // of eight: the example's compile time); the other effect studies use the uniform grid.
  if (o.graded) {
    const std::string only =
        " with --grid graded: the graded grid supports contacts on and heat on only (either coupling); use --grid "
        "uniform for the others";
    if (!o.contacts) throw invalid_argument("plume_surface: --contacts off" + only);
    if (!o.heat) throw invalid_argument("plume_surface: --heat off" + only);
  }
  return o;
}

constexpr double exit_radius = 0.81, exit_height = 4.0, hover = 4.0;  // reference III A [m]
constexpr double grain_density = 2700.0;                              // Table II [kg/m^3]

// Diameters by number: one size, or Carrier's distribution truncated to the reference's
// 0.1-5 mm (ejecta/size_distribution.hpp).
struct Sizes {
  bool carrier = false;
  double diameter = 1e-3;
  ejecta::RegolithSizeDistribution carrier_psd = ejecta::RegolithSizeDistribution();
  double operator()(Rng& rng) const { return carrier ? carrier_psd.sample_by_number(rng, 1e-4, 5e-3) : diameter; }
};

// The scene's geometry and resolution from the options.
struct Case {
  double cell, radius, top, emitted;
  scene::GasStageSettings plume, two_way;
  scene::GrainStageSettings grains, again;
};

Case make_case(const Options& o) {
  Case c{};
  if (o.quick) {
    c.cell = 0.25, c.radius = 16.0, c.top = 5.0, c.emitted = 150;
    c.plume = {.max_steps = 250, .sample_steps = 100, .batch_steps = 25};
    c.two_way = {.max_steps = 60, .sample_steps = 60, .batch_steps = 20};
    c.grains = {.max_time = 0.02, .sample_time = 0.01, .sample_every = 10};
    c.again = {.max_time = 0.01, .sample_time = 0.01, .sample_every = 10};
    return c;
  }
  c.cell = 0.1 / o.scale, c.radius = 36.0, c.top = 5.0, c.emitted = 2500 * o.scale * o.scale;
  c.plume = {.max_steps = static_cast<long long>(1500 * o.scale), .sample_steps = 300, .batch_steps = 50};
  c.two_way = {.max_steps = 400, .sample_steps = 300, .batch_steps = 50};
  // Grains need their residence time in the domain before a steady count means anything: most
  // skim the ground at 15-30 m/s, so the first leave r = 36 m after ~0.7 s and the departure rate
  // is still 28 % below the release rate after 2.2 s (docs/plume-surface.md, "Steady state").
  // Steady: release and departure balance to 10 % over 0.5 s (scene::GrainStageSettings).
  c.grains = {.max_time = 5.0, .sample_time = 0.2, .min_time = 2.0, .sample_every = 25};
  c.again = {.max_time = 1.0, .sample_time = 0.2, .min_time = 0.0, .sample_every = 25};
  if (o.graded) {
    // docs/accuracy-cost.md ("Gas dials"): fine cells at the ground, the exit plane, the axis and
    // the lip; 625 molecules per step suffice there; the step follows the finest cell, so the
    // stages take more steps for the same flow time (batches of ~0.4 ms of flow).
    c.emitted = 625 * o.scale * o.scale;
    const auto k = static_cast<long long>(std::lround(0.0125 / o.fine * 4.0));  // steps per 2e-5 s
    c.plume = {.max_steps = 1500 * k,
               .sample_steps = 300 * k,
               .batch_steps = 50,
               .steady = {.batch_steps = static_cast<int>(20 * k), .window_batches = 10, .k_sigma = 3.0}};
    c.two_way = {.max_steps = 400 * k,
                 .sample_steps = 300 * k,
                 .batch_steps = 50,
                 .steady = {.batch_steps = static_cast<int>(20 * k), .window_batches = 10, .k_sigma = 3.0}};
    c.grains.interval = c.again.interval = 2e-5;  // the frozen stages keep the uniform run's interval
  }
  return c;
}

// The grain statistics the observer gathers (scene/grain_statistics.hpp): crossings of the
// reference's lines r = 15 and 35 m, per-grain maximum heights, sampled trajectories, and the
// span of grain time each stage covered (the crossing summaries are per stage).
struct Watch {
  scene::RadialCrossings crossings;
  scene::HeightProfile heights;
  scene::TrajectoryRecorder paths;
  std::array<double, 6> start{}, end{};  // grain time [s] at the first and last observation of stage k
  std::array<bool, 6> seen{};
  template <class Scene>
  void operator()(const Scene& sc, int stage) {
    crossings.observe(sc.dem());
    heights.observe(sc.dem());
    paths.observe(sc.dem());
    const auto k = static_cast<std::size_t>(stage);
    if (!seen[k]) start[k] = sc.dem().time(), seen[k] = true;
    end[k] = sc.dem().time();
  }
};

template <class Grid, bool Contacts, bool TwoWay, bool Heat>
int run(const Options& o, const Case& cs, const Grid& grid);

// Each effect is a type: the combination picks the instantiation (absent effects cost nothing).
template <class Grid>
int dispatch(const Options& o, const Case& cs, const Grid& grid) {
  const int key = (o.contacts ? 4 : 0) + (o.two_way ? 2 : 0) + (o.heat ? 1 : 0);
  switch (key) {
    case 7:
      return run<Grid, true, true, true>(o, cs, grid);
    case 6:
      return run<Grid, true, true, false>(o, cs, grid);
    case 5:
      return run<Grid, true, false, true>(o, cs, grid);
    case 4:
      return run<Grid, true, false, false>(o, cs, grid);
    case 3:
      return run<Grid, false, true, true>(o, cs, grid);
    case 2:
      return run<Grid, false, true, false>(o, cs, grid);
    case 1:
      return run<Grid, false, false, true>(o, cs, grid);
    default:
      return run<Grid, false, false, false>(o, cs, grid);
  }
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  const Case cs = make_case(o);
  if (!o.graded) {
    const int nx = static_cast<int>(std::lround(cs.top / cs.cell)),
              nr = static_cast<int>(std::lround(cs.radius / cs.cell));
    return dispatch(o, cs,
                    gas::AxisymmetricGrid(0.0, cs.top, cs.radius, {nx, nr}, true, 0.5 * exit_radius / cs.radius));
  }
  // As examples/plume_impingement --grid graded: volume weighting, fine at the ground, the exit
  // plane, the axis and the lip radius, growing to --cell axially and --coarse radially.
  auto axial = gas::graded_edges(
      0.0, cs.top, {.fine_size = o.fine, .coarse_size = cs.cell, .refine_at = {0.0, exit_height}, .growth = o.growth});
  auto radial = gas::graded_edges(
      0.0, cs.radius,
      {.fine_size = o.fine, .coarse_size = o.coarse, .refine_at = {0.0, exit_radius}, .growth = o.growth});
  gas::GradedAxisymmetricGrid grid(std::move(axial), std::move(radial), gas::GradedAxisymmetricGrid::Weighting::volume);
  if (o.two_way) return run<gas::GradedAxisymmetricGrid, true, true, true>(o, cs, grid);
  return run<gas::GradedAxisymmetricGrid, false, true, true>(o, cs, grid);
} catch (const regolith::invalid_argument& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
} catch (const std::exception& e) {
  std::fprintf(stderr, "plume_surface failed: %s\n", e.what());
  return 3;
}

namespace {

template <class Grid, bool Contacts, bool TwoWay, bool Heat>
int run(const Options& o, const Case& cs, const Grid& grid) {
  constexpr bool graded = std::is_same_v<Grid, gas::GradedAxisymmetricGrid>;
  const auto t0 = std::chrono::steady_clock::now();
  // ---- gas: stage 2's plume (as examples/plume_impingement) ----
  const gas::Mixture h2o(gas::species("H2O"));
  const double m = h2o[0].mass;
  const int nx = grid.cells()[0], nr = grid.cells()[1];
  const int rings = static_cast<int>(std::lround(cs.radius / cs.cell));  // ground rings of --cell width
  std::vector<double> x_edges(nx + 1), r_edges(nr + 1);
  if constexpr (graded) {
    x_edges = grid.axial_edges(), r_edges = grid.radial_edges();
  } else {
    for (int j = 0; j <= nr; ++j) r_edges[j] = j * cs.cell;
    for (int i = 0; i <= nx; ++i) x_edges[i] = i * cs.cell;
  }
  std::vector<double> xs(nx), rs(nr);
  for (int i = 0; i < nx; ++i) xs[i] = 0.5 * (x_edges[i] + x_edges[i + 1]);
  for (int j = 0; j < nr; ++j) rs[j] = 0.5 * (r_edges[j] + r_edges[j + 1]);
  const gas::DiskInflow nozzle(Vec3(exit_height, 0, 0), -Vec3::UnitX(), exit_radius,
                               {gas::InflowState{1.03e-3 / m, 553.0, Vec3(-2779.0, 0, 0)}}, m);
  const double smallest = graded ? o.fine : cs.cell;
  const double dt = std::min(2e-5, 2.0 * smallest / (2779.0 + 3 * std::sqrt(2 * constants::boltzmann * 553.0 / m)));
  double fn;
  if constexpr (graded) {
    fn = nozzle.number_rate() * dt * grid.mean_inverse_weight(exit_height - 1e-9, exit_radius) / cs.emitted;
  } else {
    const double w_nozzle = std::max(2.0 / 3.0 * exit_radius / cs.radius, 0.5 * exit_radius / cs.radius);
    fn = nozzle.number_rate() * dt / (cs.emitted * w_nozzle);
  }
  gas::Dsmc gas(grid, h2o, gas::Vhs(h2o), gas::LarsenBorgnakke(h2o), gas::DsmcSettings{dt, fn, o.seed, 10.0}, nozzle,
                gas::BoxWalls(grid, gas::Diffuse{})
                    .wall(0, gas::Side::lower, 200.0, Vec3::Zero(), rings)
                    .vacuum(0, gas::Side::upper)
                    .vacuum(1, gas::Side::upper));
  gas.reset_sigma_g_max(553.0);

  // ---- grains: Table II contacts (or none), lunar gravity along -x, outlets where the gas leaves ----
  grain::Material mat = grain::Material::lunar_regolith();
  mat.restitution = o.restitution;
  const double d_min = o.carrier ? 1e-4 : o.diameter;
  grain::DemSettings ds;
  // Table III's rule for the smallest grain (contacts), else the gas step (drag only).
  ds.time_step = Contacts ? grain::plume_surface_time_step(d_min, grain_density) : dt;
  ds.domain.lo = Vec3(0.0, -cs.radius, -cs.radius);
  ds.domain.hi = Vec3(cs.top, cs.radius, cs.radius);
  // Table II's spring (k = 8000 kg/s^2) is soft: two 1 mm grains meeting at 13 m/s overlap by a
  // quarter radius, at ~50 m/s by a whole one. Such overlaps are allowed (the reference's
  // parameters); deeper ones stop the run with numerical_error (docs/plume-surface.md).
  ds.max_overlap_fraction = 1.0;
  ds.rebuild_interval = 50;  // a dilute fast spray: skin from the speeds, a list rebuild every ~50 steps
  using Law = std::conditional_t<Contacts, grain::LinearSpringDashpot, grain::NoContact>;
  grain::Dem<Law, grain::VelocityVerlet, grain::Gravity> dem({mat}, ds, Law{}, grain::VelocityVerlet{},
                                                             grain::Gravity{Vec3(-lunar::surface_gravity_dem, 0, 0)});
  // Table III's step can exceed the contact law's critical one (e = 1 has no damping to absorb
  // the integrator's energy gain): the smaller of the two bounds the sub-steps.
  if constexpr (Contacts) dem.set_time_step(std::min(ds.time_step, 0.95 * dem.critical_step_for(0.5 * d_min, 0)));
  // The ground: Table II's particle-wall contact, or without contacts the reference's elastic rebound.
  if constexpr (Contacts)
    dem.add_wall(grain::Wall::contact(Vec3::Zero(), Vec3::UnitX(), 0, "ground"));
  else
    dem.add_wall(grain::Wall::elastic(Vec3::Zero(), Vec3::UnitX(), "ground"));
  dem.add_wall(grain::Wall::outlet(Vec3(cs.top, 0, 0), -Vec3::UnitX(), "top"));
  dem.add_wall(grain::Wall::cylinder_outlet(Vec3::Zero(), Vec3::UnitX(), cs.radius, "side"));

  // Parcel weight: ~1500 simulated grains aloft at 0.64 kg/s over a ~1 s stay (1 mm grains skim the
  // ground at ~40 m/s across the 36 m domain).
  const double d_ref = o.carrier ? 1e-3 : o.diameter;
  const double m_ref = grain_density * std::numbers::pi / 6.0 * d_ref * d_ref * d_ref;
  const double weight = o.weight > 0
                            ? o.weight
                            : std::max(1.0, std::round(0.64 * 1.0 / (m_ref * 1500.0 * o.scale * o.scale * o.scale) *
                                                       (o.quick ? 0.2 : 1.0)));
  using HeatT = std::conditional_t<Heat, coupling::WithHeat, coupling::NoHeat>;
  using Scheme = std::conditional_t<TwoWay, coupling::TwoWay<HeatT>, coupling::OneWay<HeatT>>;
  Scheme scheme;
  scheme.settings.parcel_weight = weight;
  scheme.settings.kick_every = 0;  // one kick per gas step (eqs. 6-7 with the DSMC step)

  scene::Erosion<erosion::PowerLaw<>, Sizes> ero;
  ero.law.coefficient = 1.0;  // calibrated after stage 2
  ero.sizes = Sizes{o.carrier, o.diameter, ejecta::RegolithSizeDistribution()};
  ero.injector.grain_density = grain_density;
  ero.injector.parcel_weight = weight;
  ero.injector.seed = o.seed;
  ero.injector.rotation = o.rotation;
  ero.erosion_radius = std::min(10.0, cs.radius);
  ero.calibrate_at_height = hover;

  scene::HandOffSettings hs;
  hs.deposition.distance_min = cs.radius;
  hs.deposition.distance_max = 1e4;
  hs.deposition.distance_bins = 30;
  hs.deposition.diameter_edges = o.carrier ? std::vector<double>{1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3}
                                           : std::vector<double>{0.5 * o.diameter, 2.0 * o.diameter};
  hs.asset = scene::AssetPlacement{};  // a 3 m radius, 4 m tall cylinder 100 m away
  scene::PlumeSurface sc(std::move(gas), std::move(dem), scheme, ero, scene::BallisticHandOff(hs));

  std::printf(
      "plume_surface: H2O plume, %s grid %d x %d cells of %.4f to %.3f m (radius %.0f m), dt = %.1e s, "
      "F_N = %.3e\n",
      graded ? "graded" : "uniform", nx, nr, smallest, graded ? std::max(cs.cell, o.coarse) : cs.cell, cs.radius, dt,
      fn);
  std::printf(
      "grains: %s, parcels of W = %.0f, contacts %s (e = %.2f), %s coupling, heat %s, rotation %s, grain step %.3e s\n",
      o.carrier ? "Carrier distribution 0.1-5 mm" : (std::to_string(o.diameter * 1e3) + " mm").c_str(), weight,
      Contacts ? "on" : "off", o.restitution, TwoWay ? "two-way" : "one-way", Heat ? "on" : "off",
      o.rotation ? "on" : "off", sc.dem().time_step());

  Watch watch{
      scene::RadialCrossings(
          {.radii = cs.radius > 35.0 ? std::vector<double>{15.0, 35.0} : std::vector<double>{15.0}, .weight = weight}),
      scene::HeightProfile({.lofted_height = 0.01}),
      scene::TrajectoryRecorder({.max_lines = 200, .id_stride = 25, .every = 10})};
  sc.set_observer([&watch](const auto& s, int stage) { watch(s, stage); });

  // ---- the stages ----
  if (!o.resume_plume.empty()) {
    sc.resume_plume(o.resume_plume);
    std::printf("stage 2 resumed from %s\n", o.resume_plume.c_str());
  } else {
    sc.run_plume(cs.plume);
    if (!o.save_plume.empty()) sc.save_plume(o.save_plume);
  }
  const auto print = [&](int k) {
    const auto& r = sc.report(k);
    if (r.resumed) {
      std::printf("stage %d: resumed from a checkpoint at step %lld (%.1f ms simulated), %.0f molecules\n", k, r.steps,
                  1e3 * r.simulated_time, r.molecules);
      return;
    }
    if (!r.ran) {
      std::printf("stage %d: absent (one-way coupling)\n", k);
      return;
    }
    if (k == 2 || k == 4)
      std::printf(
          "stage %d: %s after %lld of %lld steps, %.1f ms simulated, %.1f s wall; %.0f molecules, %lld grains\n", k,
          r.steady ? "steady" : "NOT steady (max steps reached)", r.transient_steps, r.steps, 1e3 * r.simulated_time,
          r.wall_seconds, r.molecules, r.grains);
    else
      std::printf(
          "stage %d: %s after %lld of %lld intervals, %.1f ms simulated, %.1f s wall; %lld grains (%.3g real), "
          "grain kinetic energy %.3g J; released %.3f kg/s, departed %.3f kg/s over the last balance window\n",
          k, r.steady ? "steady" : "NOT steady (max time reached)", r.transient_steps, r.steps, 1e3 * r.simulated_time,
          r.wall_seconds, r.grains, weight * static_cast<double>(r.grains), r.grain_kinetic_energy, r.release_rate,
          r.departure_rate);
  };
  print(2);
  std::printf("erosion: power law K = %.4e s/m calibrated to eq. 27 at %.0f m (%.4f kg/s over r < %.0f m)\n",
              sc.report(2).erosion_coefficient, hover, sc.report(2).erosion_rate, ero.erosion_radius);
  sc.run_grains(cs.grains);
  print(3);
  if constexpr (TwoWay) {
    sc.run_two_way(cs.two_way);
    print(4);
  } else {
    print(4);
  }
  sc.run_grains_again(cs.again);
  print(5);

  // ---- outputs ----
  const std::string out = o.out;
  // VTK in the meridian plane: r along x, the height along y (components radial, vertical, azimuthal).
  coupling::CellLayout layout;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < nr; ++j) layout.order.push_back(static_cast<std::uint32_t>(i + nx * j));
  layout.components = {1, 0, 2};
  auto write_fields = [&](const std::string& path, const gas::GasField& field, int grain_stage) {
    std::vector<double> nd, t;
    Array3X u(3, static_cast<Index>(layout.order.size()));
    Index k = 0;
    for (const std::uint32_t c : layout.order) {
      const gas::CellState s = field.state(c);
      const auto fin = [](double v) { return std::isfinite(v) ? v : 0.0; };
      nd.push_back(fin(s.number_density));
      t.push_back(fin(s.temperature));
      u.col(k++) = Vec3(fin(s.velocity[1]), fin(s.velocity[0]), fin(s.velocity[2]));  // (radial, vertical, azimuthal)
    }
    io::VtkFields f;
    f.scalar("gas_number_density", nd).vector("gas_velocity", u).scalar("gas_temperature", t);
    sc.grain_phase(grain_stage).append_vtk_fields(f, layout);
    io::write_vtk_rectilinear_cells(path, r_edges, x_edges, {0.0, cs.cell}, f,
                                    "regolith plume_surface: r along x, height along y");
  };
  write_fields(out + "_stage3.vtk", sc.plume_field(), 3);
  write_fields(out + "_stage5.vtk", sc.current_field(), 5);
  if (!watch.paths.lines().empty()) watch.paths.write_vtk(out + "_trajectories.vtk", out + "_trajectories_3d.vtk");
  watch.crossings.write_records_csv(out + "_crossings.csv");
  for (const int k : {3, 5})
    if (watch.seen[k]) {
      const std::string h = out + "_crossings_stage" + std::to_string(k) + "_histograms.csv";
      watch.crossings.write_histograms_csv(h, watch.start[k], watch.end[k]);
      watch.crossings.plot_histograms(h, out + "_crossings_stage" + std::to_string(k) + ".png");
    }
  sc.outflow().write_csv(out + "_outflow.csv", 0.0, sc.dem().time());
  {
    io::CsvWriter csv(out + "_history.csv",
                      {"stage", "time_s", "molecules", "real_grains", "grain_kinetic_energy_j", "departed_kg"});
    for (const auto& h : sc.history())
      csv.row({static_cast<double>(h.stage), h.time, h.molecules, h.grains, h.grain_kinetic_energy, h.departed});
  }
  // Erosion profile (stage 2 and the last field's), and what each ring lost.
  {
    const auto& rings = sc.injector().rings();
    io::CsvWriter csv(out + "_erosion.csv",
                      {"r_inner_m", "r_outer_m", "dynamic_pressure_10cm_stage2_pa", "flux_stage2_kg_m2_s",
                       "dynamic_pressure_10cm_last_pa", "flux_last_kg_m2_s", "eroded_kg_m2"});
    for (std::size_t i = 0; i < rings.rings(); ++i)
      csv.row({rings.edges[i], rings.edges[i + 1], sc.plume_loads()[i].shear, sc.plume_erosion_flux()[i],
               sc.loads()[i].shear, sc.erosion_flux()[i], sc.injector().eroded_mass()[i] / rings.area(i)});
  }
  // The reference's extraction lines (r = 15, 35 m; 1.5 and 3.5 m below the exit), gas and grains of stage 5.
  const auto& phase = sc.grain_phase(5);
  const auto& field = sc.current_field();
  const std::vector<std::string> cols{"position_m",     "gas_number_density", "gas_u_radial",
                                      "gas_u_vertical", "gas_temperature",    "grain_volume_fraction",
                                      "grain_u_radial", "grain_u_vertical",   "grain_temperature"};
  auto line_row = [&](double pos, std::uint32_t c) {
    const gas::CellState s = field.state(c);
    const coupling::GrainPhaseFields g = phase.mean(c);
    const auto fin = [](double v) { return std::isfinite(v) ? v : 0.0; };
    return std::vector<double>{pos,
                               s.number_density,
                               fin(s.velocity[1]),
                               fin(s.velocity[0]),
                               fin(s.temperature),
                               g.volume_fraction,
                               fin(g.velocity[1]),
                               fin(g.velocity[0]),
                               fin(g.temperature)};
  };
  double peak_grain_ur15 = 0;
  for (const double rr : {15.0, 35.0}) {
    if (rr >= cs.radius) continue;
    io::CsvWriter csv(out + "_lines_r" + std::to_string(static_cast<int>(rr)) + ".csv", cols);
    for (int i = 0; i < nx; ++i) {
      const std::uint32_t c = grid.cell_of(xs[i], rr, 0.0);
      csv.row(line_row(exit_height - xs[i], c));
      const auto g = phase.mean(c);
      if (rr == 15.0 && g.grains > 0 && std::isfinite(g.velocity[1]))
        peak_grain_ur15 = std::max(peak_grain_ur15, g.velocity[1]);
    }
  }
  for (const double depth : {1.5, 3.5}) {
    char name[64];
    std::snprintf(name, sizeof name, "_lines_depth%.1f.csv", depth);
    io::CsvWriter csv(out + name, cols);
    for (int j = 0; j < nr; ++j) csv.row(line_row(rs[j], grid.cell_of(exit_height - depth, rs[j], 0.0)));
  }
  const auto& ho = sc.hand_off();
  ho.deposition().write_csv(out + "_deposition.csv");
  ho.deposition().write_profile_csv(out + "_deposition_profile.csv");
  const double departed_kg = sc.mass_ledger().departed;
  const double run_time = sc.report(5).simulated_time + sc.report(3).simulated_time;
  if (departed_kg > 0.0) {  // the asset's files are per kg departed
    ho.spray().write_summary_csv(out + "_asset.csv", departed_kg / run_time, departed_kg);
    ho.spray().write_histograms_csv(out + "_asset_histograms.csv", departed_kg / run_time, departed_kg);
  }
  ho.deposition().plot_profile(out + "_deposition_profile.csv", out + "_deposition.png");
  io::run_gnuplot(
      out + "_plots.gp",
      "set terminal pngcairo size 900,600 noenhanced\nset datafile separator ','\n"
      "set output '" +
          out +
          "_erosion.png'\nset title 'erosion flux (eq. 26 calibrated to eq. 27)'\n"
          "set xlabel 'r [m]'\nset ylabel 'kg/(m^2 s)'\nset xrange [0:12]\n"
          "plot '" +
          out +
          "_erosion.csv' every ::1 using (($1+$2)/2):4 with steps title 'stage 2 gas', "
          "'' every ::1 using (($1+$2)/2):6 with steps title 'last gas field'\n"
          "set xrange [*:*]\nset output '" +
          out +
          "_history.png'\nset title 'convergence: real grains in the domain (stages 3-5)'\n"
          "set xlabel 'grain time [s]'\nset ylabel 'real grains'\nset y2label 'kinetic energy [J]'\n"
          "set y2tics\nplot '" +
          out +
          "_history.csv' every ::1 using ($1!=2&&$1!=4?$2:1/0):4 with lines title 'grains', "
          "'' every ::1 using ($1!=2&&$1!=4?$2:1/0):5 axes x1y2 with lines title 'kinetic energy'\n"
          "unset y2tics\nunset y2label\nset output '" +
          out +
          "_speed_r15.png'\n"
          "set title 'grains crossing r = 15 m'\nset xlabel 'radial speed [m/s]'\nset ylabel 'angle [deg]'\n"
          "plot '" +
          out +
          "_crossings.csv' every ::1 using ($1==15&&$2==1?$8:1/0):10 with points pt 7 ps 0.4 "
          "title 'outward crossings, all stages'\n"
          "set output '" +
          out +
          "_line_r15.png'\nset title 'grains at r = 15 m (stage 5)'\n"
          "set xlabel 'depth below the exit [m]'\nset ylabel 'm/s'\n"
          "plot '" +
          out +
          "_lines_r15.csv' every ::1 using 1:7 with lines title 'grain radial velocity', "
          "'' every ::1 using 1:3 with lines title 'gas radial velocity / 10' \n");

  // ---- summary ----
  auto at15 = [&](int k) {
    return watch.seen[static_cast<std::size_t>(k)]
               ? watch.crossings.summary(0, watch.start[static_cast<std::size_t>(k)],
                                         watch.end[static_cast<std::size_t>(k)] + 1e-12)
               : scene::CrossingSummary{};
  };
  const scene::CrossingSummary s3 = at15(3), s5 = at15(5);
  auto p95_radial = [&](int k) {
    const auto kk = static_cast<std::size_t>(k);
    if (!watch.seen[kk]) return 0.0;
    const double q = watch.crossings.quantile(0, scene::CrossingQuantity::radial_speed, 0.95, watch.start[kk],
                                              watch.end[kk] + 1e-12);
    return std::isfinite(q) ? q : 0.0;
  };
  const double r3 = p95_radial(3), r5 = p95_radial(5);
  const scene::MassLedger ml = sc.mass_ledger();
  const auto& hl = ho.ledger();
  std::printf("\nsummary\n");
  std::printf(
      "  erosion rate           %.4f kg/s (eq. 27 at %.0f m); eroded %.4f kg, %lld grains released (%.3g real)\n",
      sc.report(2).erosion_rate, hover, ml.eroded, ml.released_grains, weight * ml.released_grains);
  std::printf("  mass ledger            released %.6g kg = in domain %.6g + departed %.6g (imbalance %.1e kg)\n",
              ml.released, ml.in_domain, ml.departed, ml.imbalance());
  auto line = [](const char* label, const scene::CrossingSummary& c) {
    std::printf(
        "  %s %llu crossings (%.3g kg/s), speed mean %.1f p95 %.1f max %.1f m/s, angle p05..p95 %.1f..%.1f "
        "deg, T mean %.0f max %.0f K\n",
        label, static_cast<unsigned long long>(c.outward), c.mass_flux, c.speed.mean, c.speed.p95, c.speed.max,
        c.angle.p05, c.angle.p95, c.temperature.mean, c.temperature.max);
  };
  line("grains at r = 15 m     stage 3:", s3);
  line("                       stage 5:", s5);
  std::printf(
      "  %s radial speed p95 at 15 m, stage 3 -> 5: %.1f -> %.1f m/s (%+.1f %%; compare --coupling one-way for "
      "the two-way effect alone); peak of the grain "
      "radial-velocity profile at 15 m (stage 5) %.1f m/s\n",
      TwoWay ? "stage 5 in stage-4 gas" : "one-way: same gas    ", r3, r5, r3 > 0 ? 100.0 * (r5 / r3 - 1.0) : 0.0,
      peak_grain_ur15);
  std::printf("  maximum height         %.2f m (99th percentile of lofted grains' maxima %.2f m)\n",
              watch.heights.max_height(), watch.heights.grains_lofted() > 0 ? watch.heights.quantile(0.99) : 0.0);
  std::printf("  departed the domain    %lld grains, %.4g kg; landed %.4g kg, escaped %.4g kg\n", ml.departed_grains,
              ml.departed, hl.landed.mass, hl.escaped.mass);
  std::printf("  spray at the asset     %.4g kg, %.4g real grains (cylinder r 3 m, 4 m tall, 100 m away)\n",
              ho.spray().total_mass(), ho.spray().total_grains());
  std::printf("  wall time              %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  // Bookkeeping must close (exit 1 otherwise).
  const bool ok = ml.released_grains == ml.in_domain_grains + ml.departed_grains &&
                  std::abs(ml.imbalance()) <= 1e-9 * std::max(ml.released, 1e-300);
  return ok ? 0 : 1;
}

}  // namespace
