// The staged plume-surface scene at smoke scale (scene/plume_surface.hpp;
// Bajpai et al. 2024 section II F), shared by tests/scene/test_plume_surface.cpp and
// benchmarks/bench_scene_stages.cpp: a small H2O plume (the reference's exit state, 1.03e-3
// kg/m^3, 553 K, 2779 m/s, from a 0.4 m disk 1.6 m above a 200 K diffuse ground ringed per
// cell; a 2 m x 3 m radially weighted axisymmetric grid), 0.5 mm grains (Table II material,
// lunar gravity, Table III's step) between the ground and the top and side outlets, and a
// power-law erosion (eq. 26) calibrated to eq. 27 at 4 m over r <= 2 m. The callers choose
// the resolution (cell, molecules per step, seeds) and the grains' contact law.
#pragma once

#include <algorithm>
#include <cstdint>
#include <regolith/erosion.hpp>
#include <regolith/gas.hpp>
#include <regolith/grain.hpp>
#include <regolith/scene.hpp>
#include <type_traits>

namespace regolith::test::smoke {

inline constexpr double top = 2.0, radius = 3.0, exit_height = 1.6, exit_radius = 0.4;  // [m]
inline constexpr double diameter = 0.5e-3;                                              // grains [m]

/// The plume alone: cells of `cell` [m], ~`emitted` simulated molecules emitted per step (at the
/// nozzle's mean radial weight), dt = 2e-5 s, equilibrium limit 10, the DSMC seed.
inline auto make_gas(double cell, double emitted, std::uint64_t seed) {
  const scene::PlumeCase plume{.exit = {.radius = exit_radius},
                               .hover = exit_height,
                               .domain = {.height = top, .radius = radius},
                               .uniform = {.size = cell},
                               .ring_width = cell,
                               .molecules_per_step = emitted,
                               .time_step = 2e-5,
                               .seed = seed};
  return plume.gas();
}

/// The Dem's settings: Table III's step for the grain diameter, the box around the domain.
inline grain::DemSettings dem_settings() {
  grain::DemSettings s;
  s.time_step = grain::plume_surface_time_step(diameter);  // Table III's rule
  s.domain.lo = Vec3(0.0, -radius, -radius);
  s.domain.hi = Vec3(top, radius, radius);
  return s;
}

/// The grains' Dem in the plume frame (gravity along -x): the ground a contact wall (an
/// elastic one without contacts), outlets at the top and at r = radius.
template <class Law = grain::LinearSpringDashpot>
auto make_dem(const grain::DemSettings& s = dem_settings()) {
  grain::Dem<Law, grain::VelocityVerlet, grain::Gravity> dem({grain::Material::lunar_regolith()}, s, Law{},
                                                             grain::VelocityVerlet{},
                                                             grain::Gravity{Vec3(-lunar::surface_gravity_dem, 0, 0)});
  if constexpr (std::is_same_v<Law, grain::NoContact>)
    dem.add_wall(grain::Wall::elastic(Vec3::Zero(), Vec3::UnitX(), "ground"));
  else
    dem.add_wall(grain::Wall::contact(Vec3::Zero(), Vec3::UnitX(), 0, "ground"));
  dem.add_wall(grain::Wall::outlet(Vec3(top, 0, 0), -Vec3::UnitX(), "top"));
  dem.add_wall(grain::Wall::cylinder_outlet(Vec3::Zero(), Vec3::UnitX(), radius, "side"));
  return dem;
}

/// The erosion: a power law (coefficient replaced by the eq. 27 calibration at 4 m), one
/// diameter, parcels of `weight` real grains, the injector's seed, r <= 2 m erodes.
inline scene::Erosion<erosion::PowerLaw<>> erosion_setup(double weight, std::uint64_t injector_seed) {
  scene::Erosion<erosion::PowerLaw<>> e;
  e.law.coefficient = 1.0;  // replaced by the calibration
  e.sizes = erosion::Monodisperse{diameter};
  e.injector.parcel_weight = weight;
  e.injector.seed = injector_seed;
  e.erosion_radius = 2.0;
  e.calibrate_at_height = 4.0;
  return e;
}

}  // namespace regolith::test::smoke
