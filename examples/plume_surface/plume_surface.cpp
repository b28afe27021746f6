// The landing dust spray end to end (Bajpai et al. 2024, sections II F-H and III): a water-vapour
// plume 4 m above a 200 K ground (stage 2), the ground eroded by eq. 26 calibrated to eq. 27, 1 mm
// grains in the frozen gas (stage 3), the gas updated by them (stage 4), the grains again (stage 5),
// departing grains flown to the ground and an asset 100 m away. scene::PlumeCase declares the
// frame, ground, nozzle and cells once. Minutes on 2 cores (--quick: seconds); --help lists every
// option; docs/plume-surface.md the outputs. Exit 0, 1 if the mass ledger does not close, 2 on bad
// arguments, 3 on failure.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <regolith/regolith.hpp>
#include <string>
#include <type_traits>

#include "../common/cli.hpp"

using namespace regolith;

namespace {

struct Options {
  double diameter = 1e-3, scale = 1.0, weight = 0.0, gas_budget = 1.0, grain_budget = 1.0;
  grain::Material mat = grain::Material::lunar_regolith();
  bool carrier = false, two_way = true, contacts = true, heat = true, rotation = true, quick = false, graded = false;
  std::uint64_t seed = 2026;
  std::string out = "plume_surface", save_plume, resume_plume, save_file, resume;
  int save_after = 0;
  scene::PlumeCase plume{.seed = 2026};
};

Options parse(int argc, char** argv) {
  Options o;
  example::Cli cli("plume_surface", "The landing dust spray end to end: plume, erosion, grains, two-way coupling.");
  cli.option("--diameter", o.diameter, "grain diameter", "m").range(1e-4, 5e-3);
  cli.choice("--distribution", o.carrier, {{"carrier", true}, {"single", false}}, "Carrier's 0.1-5 mm sizes, or one");
  cli.choice("--coupling", o.two_way, {{"two-way", true}, {"one-way", false}}, "gas-grain coupling");
  cli.on_off("--contacts", o.contacts, "grain-grain and grain-ground contacts (Table II)");
  cli.on_off("--heat", o.heat, "gas-grain heat exchange");
  cli.on_off("--rotation", o.rotation, "grains rotate (off: the reference's assumption 4)");
  cli.option("--restitution", o.mat.restitution, "coefficient of restitution").left_open(0.0, 1.0);
  cli.option("--grain-density", o.mat.density, "grain material density", "kg/m^3").range(500.0, 8000.0);
  cli.option("--scale", o.scale, "refinement: cells / s, molecules x s^2, W / s^3").range(0.25, 8.0);
  cli.option("--weight", o.weight, "parcel weight W, real grains per simulated grain").default_text("from d");
  cli.option("--seed", o.seed, "random seed");
  cli.option("--hover", o.plume.hover, "nozzle exit height above the ground", "m").range(0.5, 20.0);
  cli.option("--species", o.plume.exit.species, "exit gas (a name of the species table: H2O, N2, ...)");
  cli.option("--exit-radius", o.plume.exit.radius, "nozzle exit radius", "m").range(0.05, 3.0);
  cli.option("--exit-density", o.plume.exit.density, "exit gas density", "kg/m^3").positive();
  cli.option("--exit-temperature", o.plume.exit.temperature, "exit gas temperature", "K").positive();
  cli.option("--exit-speed", o.plume.exit.speed, "exit gas speed toward the ground", "m/s").positive();
  cli.option("--ground-temperature", o.plume.ground_temperature, "ground temperature", "K").positive();
  cli.choice("--grid", o.graded, {{"uniform", false}, {"graded", true}}, "gas grid");
  cli.option("--fine", o.plume.graded.fine, "graded: the finest cell", "m").range(1e-3, 0.5);
  cli.option("--coarse", o.plume.graded.radial, "graded: the largest radial cell", "m").range(1e-3, 2.0);
  cli.option("--growth", o.plume.graded.growth, "graded: size ratio of neighbouring cells").left_open(1.0, 2.0);
  cli.option("--gas-budget", o.gas_budget, "gas stages' transient budget, x the default (2 or 4)").range(0.1, 100.0);
  cli.option("--grain-budget", o.grain_budget, "grain stages' transient budget, x the default (3 or 5)")
      .range(0.1, 100.0);
  cli.flag("--quick", o.quick, "a small plume and short stages (seconds)");
  cli.path("--out", o.out, "prefix of the output files");
  cli.path("--save-plume", o.save_plume, "write the gas after stage 2 to this checkpoint");
  cli.path("--resume-plume", o.resume_plume, "read stage 2 from this checkpoint instead of running it");
  cli.option("--save-after", o.save_after, "write the whole scene to --save-file after this stage").range(2, 5);
  cli.path("--save-file", o.save_file, "the scene checkpoint --save-after writes");
  cli.path("--resume", o.resume, "read a scene checkpoint and run only the stages after it");
  cli.parse(argc, argv);
  // Two graded instantiations (contacts and heat on) instead of eight: the compile time.
  if (o.graded && !(o.contacts && o.heat))
    throw invalid_argument("plume_surface: --grid graded runs with --contacts on and --heat on only");
  o.plume.seed = o.seed;
  o.plume.domain = {.height = o.plume.hover + 1.0, .radius = o.quick ? 16.0 : 36.0};
  o.plume.uniform.size = o.quick ? 0.25 : 0.1 / o.scale;
  o.plume.graded.axial = 0.1 / o.scale;
  o.plume.molecules_per_step = o.quick ? 150 : (o.graded ? 625 : 2500) * o.scale * o.scale;
  return o;
}

template <class Grid, bool Contacts, bool TwoWay, bool Heat>
int run(const Options& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const scene::PlumeCase& pc = o.plume;
  const grain::Material& mat = o.mat;
  using Law = std::conditional_t<Contacts, grain::LinearSpringDashpot, grain::NoContact>;
  using HeatT = std::conditional_t<Heat, coupling::WithHeat, coupling::NoHeat>;
  using Scheme = std::conditional_t<TwoWay, coupling::TwoWay<HeatT>, coupling::OneWay<HeatT>>;
  // W: ~1500 simulated grains aloft at 0.64 kg/s over a ~1 s stay (--quick: W / 5 for its short stages).
  const scene::GrainSizes sizes{.carrier = o.carrier, .diameter = o.diameter};
  const double w = o.weight > 0
                       ? o.weight
                       : scene::parcel_weight_for(0.64 * (o.quick ? 0.2 : 1.0), 1.0, 1500.0 * std::pow(o.scale, 3),
                                                  grain::sphere_mass(sizes.typical(), mat.density));
  const scene::Erosion<erosion::PowerLaw<>, scene::GrainSizes> ero{
      .law = {.coefficient = 1.0},
      .sizes = sizes,
      .injector = {.grain_density = mat.density, .rotation = o.rotation, .seed = o.seed},
      .erosion_radius = std::min(10.0, pc.domain.radius),
      .calibrate_at_height = pc.hover};
  Scheme scheme;
  scheme.settings.kick_every = 0;  // one kick per gas step (eqs. 6-7 with the DSMC step)
  scene::PlumeSurface sc(pc.gas<Grid>(), pc.dem<Law, Grid>(mat, sizes.smallest()), scheme, ero,
                         scene::BallisticHandOff(pc.hand_off(sizes.bins())),
                         scene::SceneSettings{.parcel_weight = w, .frame = pc.frame()});
  const auto& grid = sc.gas().grid();
  std::printf(
      "plume_surface: %s plume, %s grid %d x %d cells, dt = %.1e s, F_N = %.3e; W = %.0f, contacts %s "
      "(e = %.2f), %s, heat %s, rotation %s, grain step %.3e s\n",
      pc.exit.species.c_str(), o.graded ? "graded" : "uniform", grid.cells()[0], grid.cells()[1],
      sc.gas().settings().time_step, sc.gas().settings().weight, w, Contacts ? "on" : "off", mat.restitution,
      TwoWay ? "two-way" : "one-way", Heat ? "on" : "off", o.rotation ? "on" : "off", sc.dem().time_step());
  const std::vector<double> radii = pc.domain.radius > 35.0 ? std::vector<double>{15.0, 35.0} : std::vector{15.0};
  auto watch = scene::SprayWatch::for_scene(sc, radii);
  sc.set_observer(std::ref(watch));

  const long long k = o.graded ? std::lround(0.0125 / pc.graded.fine * 4.0) : 1;  // gas steps per 2e-5 s
  if (!o.resume.empty()) sc.resume(o.resume);
  if (!o.resume_plume.empty()) sc.resume_plume(o.resume_plume);
  auto stages = o.quick ? scene::Stages::quick() : scene::Stages::plume_surface(o.scale, k);
  stages.scale_budgets(o.gas_budget, o.grain_budget);
  sc.run(stages, [&](const auto& r) {
    scene::print_stage_report(stdout, r, w);
    if (r.stage == 2 && !r.resumed && !o.save_plume.empty()) sc.save_plume(o.save_plume);
    if (r.stage == o.save_after && !r.resumed && !o.save_file.empty()) sc.save(o.save_file);
  });
  const double peak_ur15 =
      scene::write_plume_surface_outputs(sc, watch, o.out, o.graded ? pc.graded.axial : pc.uniform.size, pc.hover);
  const bool closes = scene::print_spray_summary(stdout, sc, watch, pc.hover, peak_ur15);
  std::printf("  wall time              %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return closes ? 0 : 1;
}

// Each effect is a type: the combination picks the instantiation (absent effects cost nothing).
template <class Grid>
int dispatch(const Options& o) {
  auto pick = [](bool b, auto f) { return b ? f(std::true_type{}) : f(std::false_type{}); };
  if constexpr (std::is_same_v<Grid, gas::GradedAxisymmetricGrid>)
    return pick(o.two_way, [&](auto t) { return run<Grid, true, decltype(t)::value, true>(o); });
  else
    return pick(o.contacts, [&](auto c) {
      return pick(o.two_way, [&](auto t) {
        return pick(o.heat,
                    [&](auto h) { return run<Grid, decltype(c)::value, decltype(t)::value, decltype(h)::value>(o); });
      });
    });
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  return o.graded ? dispatch<gas::GradedAxisymmetricGrid>(o) : dispatch<gas::AxisymmetricGrid>(o);
} catch (const regolith::invalid_argument& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
} catch (const std::exception& e) {
  std::fprintf(stderr, "plume_surface failed: %s\n", e.what());
  return 3;
}
