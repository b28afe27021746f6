// The smallest realistic two-way plume-surface scene (docs/scene-assembly.md shows this file and
// a test checks that the two agree): the reference's nozzle 4 m above a 200 K ground on 25 cm
// cells, eroded by eq. 26 calibrated to eq. 27, 1 mm grains with Table II's contacts, two-way
// coupling with heat, and the hand-off to the ground. Runs in seconds; writes minimal_* files.
#include <functional>
#include <regolith/regolith.hpp>

using namespace regolith;

int main() {
  const scene::PlumeCase plume{
      .domain = {.height = 5.0, .radius = 16.0}, .uniform = {.size = 0.25}, .molecules_per_step = 150};
  scene::Erosion<erosion::PowerLaw<>> erosion{.sizes = {1e-3}, .calibrate_at_height = plume.hover};
  scene::PlumeSurface sc(plume.gas(), plume.dem(grain::Material::lunar_regolith(), 1e-3),
                         coupling::TwoWay<coupling::WithHeat>{}, erosion,
                         scene::BallisticHandOff(plume.hand_off({5e-4, 2e-3})), {.parcel_weight = 60.0});
  auto watch = scene::SprayWatch::for_scene(sc, {15.0});
  sc.set_observer(std::ref(watch));
  sc.add_output(scene::at_stage(5, [&](const auto& s) {
    scene::write_plume_surface_outputs(s, watch, "minimal", plume.uniform.size, plume.hover);
  }));
  sc.run(scene::Stages::quick(), [&](const auto& r) { scene::print_stage_report(stdout, r, sc.parcel_weight()); });
  return scene::print_spray_summary(stdout, sc, watch, plume.hover, 0.0) ? 0 : 1;
}
