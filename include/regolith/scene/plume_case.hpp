// The plume-surface case as data (Bajpai et al. 2024, section III A: the nozzle exit
// state 1.03e-3 kg/m^3, 553 K, 2779 m/s, exit radius 0.81 m, 4 m above a 200 K ground;
// Table II's grain material; Table III's DEM step). One declaration of the frame, the ground,
// the nozzle exit, the domain and the resolution; the gas (grid, nozzle inflow, diffuse
// ground rings, vacuum top and side, dt, F_N, the radial-weight floor), the grains' Dem
// (domain, gravity, ground wall, outlets, step) and the scene's frame are all built from it,
// so that they cannot disagree.
//
// Frame: x is the height above the ground, the ground is the plane x = 0 (the grid's lower
// face), the nozzle exit faces down at x = hover, and r = hypot(y, z). The Dem lives in the
// same frame: gravity along -x, the ground a wall at x = 0, outlets at the top x = height and
// on the cylinder r = radius, where the gas leaves.
//
// The rules (docs/plume-surface.md and docs/accuracy-cost.md give their evidence):
//   dt   = min(2e-5 s, 2 h_min / (U + 3 c_mp)): two flights of the smallest cell at the exit
//          speed plus three most probable thermal speeds;
//   F_N  = N_dot dt / (N_step <w>_exit): ~N_step simulated molecules emitted per step, with
//          <w>_exit the mean relative weight over the exit disk (radial weighting; 1 without);
//   w_min = R_e / (2 R): the radial-weight floor of the uniform grid (the nozzle's inner
//          rings are not cloned into thousands of copies);
//   the DEM step: Table III's rule for the smallest grain, bounded by 0.95 of the contact
//          law's critical step (with contacts), or the gas step (drag only).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/ejecta/size_distribution.hpp"
#include "regolith/gas/axisymmetric.hpp"
#include "regolith/gas/collision.hpp"
#include "regolith/gas/dsmc.hpp"
#include "regolith/gas/graded_grid.hpp"
#include "regolith/gas/inflow.hpp"
#include "regolith/gas/internal.hpp"
#include "regolith/gas/open_boundaries.hpp"
#include "regolith/gas/species.hpp"
#include "regolith/grain/contact.hpp"
#include "regolith/grain/dem.hpp"
#include "regolith/grain/forces.hpp"
#include "regolith/grain/material.hpp"
#include "regolith/grain/timestep.hpp"
#include "regolith/grain/wall.hpp"
#include "regolith/scene/hand_off.hpp"

namespace regolith::scene {

/// The nozzle's exit plane: a uniform disk (the reference's mean exit state by default).
struct NozzleExit {
  double radius = 0.81;         ///< [m]
  double density = 1.03e-3;     ///< [kg/m^3]
  double temperature = 553.0;   ///< [K]
  double speed = 2779.0;        ///< axial, toward the ground [m/s]
  std::string species = "H2O";  ///< gas::species() name
  void validate() const {
    require_positive("NozzleExit::radius [m]", radius);
    require_positive("NozzleExit::density [kg/m^3]", density);
    require_positive("NozzleExit::temperature [K]", temperature);
    require_positive("NozzleExit::speed [m/s]", speed);
  }
  /// The reference's section III A exit state.
  [[nodiscard]] static NozzleExit reference() { return {}; }
};

/// Grain diameters by number: one size, or Carrier's distribution (ejecta/size_distribution.hpp)
/// truncated to the reference's 0.1-5 mm.
struct GrainSizes {
  bool carrier = false;
  double diameter = 1e-3;                                  ///< [m] the one size
  double smallest_carrier = 1e-4, largest_carrier = 5e-3;  ///< [m]
  ejecta::RegolithSizeDistribution carrier_psd = ejecta::RegolithSizeDistribution();
  double operator()(Rng& rng) const {
    return carrier ? carrier_psd.sample_by_number(rng, smallest_carrier, largest_carrier) : diameter;
  }
  /// The smallest diameter drawn [m] (it sets the DEM step).
  [[nodiscard]] double smallest() const noexcept { return carrier ? smallest_carrier : diameter; }
  /// A representative diameter [m]: the one size, or 1 mm.
  [[nodiscard]] double typical() const noexcept { return carrier ? 1e-3 : diameter; }
  /// Diameter bins of the deposition map [m]: around the one size, or decades of Carrier's range.
  [[nodiscard]] std::vector<double> bins() const {
    return carrier ? std::vector<double>{1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3}
                   : std::vector<double>{0.5 * diameter, 2.0 * diameter};
  }
};

/// The parcel weight W [real grains per simulated grain] that keeps about `simulated` grains
/// aloft when `mass_rate` [kg/s] of grains of `grain_mass` [kg] each stays `residence_time` [s]
/// in the domain; at least 1.
[[nodiscard]] inline double parcel_weight_for(double mass_rate, double residence_time, double simulated,
                                              double grain_mass) {
  require_positive("parcel_weight_for mass_rate [kg/s]", mass_rate);
  require_positive("parcel_weight_for residence_time [s]", residence_time);
  require_positive("parcel_weight_for simulated grains", simulated);
  require_positive("parcel_weight_for grain_mass [kg]", grain_mass);
  return std::max(1.0, std::round(mass_rate * residence_time / (grain_mass * simulated)));
}

/// The gas domain: the cylinder 0 <= x <= height, r <= radius [m].
struct PlumeDomain {
  double height = 5.0;   ///< [m] above the ground (the top is a vacuum outlet)
  double radius = 36.0;  ///< [m] (the side is a vacuum outlet)
};

/// Square cells of one size on a uniform, radially weighted grid.
struct UniformCells {
  double size = 0.1;  ///< [m]
};

/// Graded cells (gas/graded_grid.hpp, volume weighting): `fine` at the ground, the exit
/// plane, the axis and the nozzle lip, growing by `growth` per cell to `axial` and `radial`.
/// Each region's refinement can be switched off (its cells then grow to the coarse size).
struct GradedCells {
  double fine = 0.0125;       ///< [m]
  double axial = 0.1;         ///< the largest axial cell [m]
  double radial = 0.1;        ///< the largest radial cell [m]
  double growth = 1.1;        ///< size ratio of neighbouring cells
  bool refine_ground = true;  ///< fine cells at the ground (x = 0)
  bool refine_jet = true;     ///< fine cells at the exit plane, the axis and the lip radius
};

/// How the grains' Dem runs in the case's domain.
struct GrainDomain {
  double gravity = lunar::surface_gravity_dem;  ///< along -x [m/s^2]
  /// Table II's spring (k = 8000 kg/s^2) is soft: two 1 mm grains meeting at 13 m/s overlap by
  /// a quarter radius, at ~50 m/s by a whole one. Such overlaps are the reference's
  /// parameters; deeper ones stop the run with numerical_error (docs/plume-surface.md).
  double max_overlap_fraction = 1.0;
  /// A dilute fast spray: the skin from the grains' speeds, a list rebuild every ~50 steps.
  double rebuild_interval = 50.0;
  /// Bound Table III's step by 0.95 of the contact law's critical step (restitution 1 has no
  /// damping to absorb the integrator's energy gain at Table III's step).
  bool critical_step_bound = true;
  void validate() const {
    require_non_negative("GrainDomain::gravity [m/s^2]", gravity);
    require_in_range("GrainDomain::max_overlap_fraction", max_overlap_fraction, 1e-6, 1.0);
    require_non_negative("GrainDomain::rebuild_interval [steps]", rebuild_interval);
  }
};

namespace detail {
template <class Grid>
inline constexpr bool is_graded = std::is_same_v<Grid, gas::GradedAxisymmetricGrid>;
}  // namespace detail

/// The plume over flat ground: the gas and the grains' Dem built from one declaration.
struct PlumeCase {
  NozzleExit exit{};
  double hover = 4.0;                 ///< the exit plane's height above the ground [m]
  double ground_temperature = 200.0;  ///< the diffuse ground [K]
  PlumeDomain domain{};
  UniformCells uniform{};  ///< the cells of gas<gas::AxisymmetricGrid>()
  GradedCells graded{};    ///< the cells of gas<gas::GradedAxisymmetricGrid>()
  /// Ground rings (surface loads, erosion, the hand-off) of this width [m]; 0: the uniform
  /// cell (graded: its largest axial cell).
  double ring_width = 0.0;
  /// Molecule weights that follow the cell volumes: the uniform grid's w = max(r / R, w_min),
  /// the graded grid's volume weighting. Off: every cell weighs 1 (an axisymmetric gas then
  /// holds few molecules near the axis).
  bool radial_weighting = true;
  double molecules_per_step = 2500;  ///< simulated molecules emitted per step (sets F_N)
  double time_step = 0.0;            ///< [s]; 0: the automatic rule (header comment)
  double equilibrium_limit = 10.0;   ///< candidate pairs per molecule above which a cell is set to equilibrium
  std::uint64_t seed = 1;            ///< the DSMC's seed

  void validate() const {
    exit.validate();
    require_positive("PlumeCase::hover [m]", hover);
    require_positive("PlumeCase::ground_temperature [K]", ground_temperature);
    require_positive("PlumeDomain::height [m]", domain.height);
    require_positive("PlumeDomain::radius [m]", domain.radius);
    require_greater("PlumeDomain::height [m] (must exceed PlumeCase::hover, the exit plane)", domain.height, hover);
    require_greater("PlumeDomain::radius [m] (must exceed NozzleExit::radius)", domain.radius, exit.radius);
    require_positive("UniformCells::size [m]", uniform.size);
    require_positive("GradedCells::fine [m]", graded.fine);
    require_non_negative("PlumeCase::ring_width [m]", ring_width);
    require_positive("PlumeCase::molecules_per_step", molecules_per_step);
    require_non_negative("PlumeCase::time_step [s]", time_step);
    require_non_negative("PlumeCase::equilibrium_limit", equilibrium_limit);
  }

  [[nodiscard]] gas::Mixture mixture() const { return gas::Mixture(gas::species(exit.species)); }
  /// Where the ground lies in the frame (x = 0), for the hand-off and the statistics.
  [[nodiscard]] PlumeFrame frame() const noexcept { return PlumeFrame{0.0}; }

  /// The grid of cells (Grid: gas::AxisymmetricGrid or gas::GradedAxisymmetricGrid).
  template <class Grid = gas::AxisymmetricGrid>
  [[nodiscard]] Grid grid() const {
    validate();
    if constexpr (detail::is_graded<Grid>) {
      std::vector<double> axial_at, radial_at;
      if (graded.refine_ground) axial_at.push_back(0.0);
      if (graded.refine_jet) axial_at.push_back(hover), radial_at = {0.0, exit.radius};
      auto axial = gas::graded_edges(0.0, domain.height,
                                     {.fine_size = graded.fine,
                                      .coarse_size = graded.axial,
                                      .refine_at = std::move(axial_at),
                                      .growth = graded.growth});
      auto radial = gas::graded_edges(0.0, domain.radius,
                                      {.fine_size = graded.fine,
                                       .coarse_size = graded.radial,
                                       .refine_at = std::move(radial_at),
                                       .growth = graded.growth});
      return gas::GradedAxisymmetricGrid(std::move(axial), std::move(radial),
                                         radial_weighting ? gas::GradedAxisymmetricGrid::Weighting::volume
                                                          : gas::GradedAxisymmetricGrid::Weighting::none);
    } else {
      static_assert(std::is_same_v<Grid, gas::AxisymmetricGrid>, "PlumeCase::grid: a uniform or graded grid");
      const int nx = static_cast<int>(std::lround(domain.height / uniform.size));
      const int nr = static_cast<int>(std::lround(domain.radius / uniform.size));
      return gas::AxisymmetricGrid(0.0, domain.height, domain.radius, {nx, nr}, radial_weighting,
                                   0.5 * exit.radius / domain.radius);
    }
  }

  /// The smallest cell of the grid [m] (what dt must resolve).
  template <class Grid = gas::AxisymmetricGrid>
  [[nodiscard]] double smallest_cell() const noexcept {
    return detail::is_graded<Grid> ? graded.fine : uniform.size;
  }
  /// The gas step [s]: as given, or min(2e-5 s, two flights of the smallest cell).
  template <class Grid = gas::AxisymmetricGrid>
  [[nodiscard]] double gas_time_step() const {
    if (time_step > 0.0) return time_step;
    const double m = gas::species(exit.species).mass;
    const double c_mp = std::sqrt(2.0 * constants::boltzmann * exit.temperature / m);
    return std::min(2e-5, 2.0 * smallest_cell<Grid>() / (exit.speed + 3.0 * c_mp));
  }
  /// The number of ground rings.
  template <class Grid = gas::AxisymmetricGrid>
  [[nodiscard]] int ground_rings() const {
    const double w = ring_width > 0.0 ? ring_width : (detail::is_graded<Grid> ? graded.axial : uniform.size);
    return std::max(1, static_cast<int>(std::lround(domain.radius / w)));
  }
  /// The nozzle: a uniform disk at the exit plane, facing the ground.
  [[nodiscard]] gas::DiskInflow nozzle() const {
    const double m = gas::species(exit.species).mass;
    return gas::DiskInflow(Vec3(hover, 0, 0), -Vec3::UnitX(), exit.radius,
                           {gas::InflowState{exit.density / m, exit.temperature, Vec3(-exit.speed, 0, 0)}}, m);
  }
  /// F_N [real molecules per simulated one] for molecules_per_step emitted per step.
  template <class Grid>
  [[nodiscard]] double real_per_simulated(const Grid& grid, const gas::DiskInflow& inflow, double dt) const {
    if constexpr (detail::is_graded<Grid>) {
      return inflow.number_rate() * dt * grid.mean_inverse_weight(hover - 1e-9, exit.radius) / molecules_per_step;
    } else if (!radial_weighting) {
      return inflow.number_rate() * dt / molecules_per_step;
    } else {
      const double w_exit = std::max(2.0 / 3.0 * exit.radius / domain.radius, 0.5 * exit.radius / domain.radius);
      return inflow.number_rate() * dt / (molecules_per_step * w_exit);
    }
  }

  /// The stage-2 gas: VHS collisions (or Collisions, e.g. gas::Vss, built from the mixture),
  /// Larsen-Borgnakke internal energy, the diffuse ground in rings, vacuum at the top and the side.
  template <class Grid = gas::AxisymmetricGrid, class Collisions = gas::Vhs>
  [[nodiscard]] auto gas() const {
    const Grid g = grid<Grid>();
    const gas::Mixture mix = mixture();
    const gas::DiskInflow inflow = nozzle();
    const double dt = gas_time_step<Grid>();
    const double fn = real_per_simulated(g, inflow, dt);
    gas::Dsmc sim(g, mix, Collisions(mix), gas::LarsenBorgnakke(mix),
                  gas::DsmcSettings{dt, fn, seed, equilibrium_limit}, inflow,
                  gas::BoxWalls(g, gas::Diffuse{})
                      .wall(0, gas::Side::lower, ground_temperature, Vec3::Zero(), ground_rings<Grid>())
                      .vacuum(0, gas::Side::upper)
                      .vacuum(1, gas::Side::upper));
    sim.reset_sigma_g_max(exit.temperature);
    return sim;
  }

  /// The hand-off's settings in this frame: deposition from the domain's edge out to 10 km in
  /// 30 log-spaced annuli, binned by the given diameters [m], and the default asset (a 3 m
  /// radius, 4 m tall cylinder 100 m away).
  [[nodiscard]] HandOffSettings hand_off(std::vector<double> diameter_edges) const {
    HandOffSettings hs{.frame = frame()};
    hs.deposition = {.distance_min = domain.radius, .distance_max = 1e4, .distance_bins = 30};
    hs.deposition.diameter_edges = std::move(diameter_edges);
    hs.asset = AssetPlacement{};
    return hs;
  }

  /// The grains' Dem in the plume frame. `smallest_diameter` [m] sets the step (Table III's
  /// rule bounded by the contact law's critical step); without contacts (grain::NoContact)
  /// the step is the gas step and the ground an elastic wall, as the reference's drag-only
  /// grains.
  template <class Law = grain::LinearSpringDashpot, class Grid = gas::AxisymmetricGrid>
  [[nodiscard]] auto dem(const grain::Material& material, double smallest_diameter, Law law = {},
                         const GrainDomain& options = {}) const {
    validate();
    require_positive("PlumeCase::dem smallest_diameter [m]", smallest_diameter);
    options.validate();
    constexpr bool contacts = !std::is_same_v<Law, grain::NoContact>;
    grain::DemSettings ds;
    ds.time_step =
        contacts ? grain::plume_surface_time_step(smallest_diameter, material.density) : gas_time_step<Grid>();
    ds.domain.lo = Vec3(0.0, -domain.radius, -domain.radius);
    ds.domain.hi = Vec3(domain.height, domain.radius, domain.radius);
    ds.max_overlap_fraction = options.max_overlap_fraction;
    ds.rebuild_interval = options.rebuild_interval;
    grain::Dem<Law, grain::VelocityVerlet, grain::Gravity> d({material}, ds, law, grain::VelocityVerlet{},
                                                             grain::Gravity{Vec3(-options.gravity, 0, 0)});
    if constexpr (contacts) {
      if (options.critical_step_bound)
        d.set_time_step(std::min(ds.time_step, 0.95 * d.critical_step_for(0.5 * smallest_diameter, 0)));
      d.add_wall(grain::Wall::contact(Vec3::Zero(), Vec3::UnitX(), 0, "ground"));
    } else {
      d.add_wall(grain::Wall::elastic(Vec3::Zero(), Vec3::UnitX(), "ground"));
    }
    d.add_wall(grain::Wall::outlet(Vec3(domain.height, 0, 0), -Vec3::UnitX(), "top"));
    d.add_wall(grain::Wall::cylinder_outlet(Vec3::Zero(), Vec3::UnitX(), domain.radius, "side"));
    return d;
  }
};

}  // namespace regolith::scene
