// DEM time-step criteria (docs/physics-notes.md E; Bajpai et al. 2024 section II B: "a
// fraction of the time period of an undamped spring-mass system", and Table III).
//
// Table III of the reference lists, for 2700 kg/m^3 grains and k = 8000 kg/s^2, steps
// that grow as d^{3/2}. Dividing each by sqrt(m/k) gives 0.1589 +- 0.0003 for five of the
// six diameters, i.e. 1/(2 pi): the reference used dt = T0 / (2 pi)^2 = T0/39.5 with
// T0 = 2 pi sqrt(m/k) the undamped period of one grain on the spring (equivalently
// dt = 1/(2 pi omega0), or t_c / (2 pi^2) ~ t_c / 19.7 for the undamped grain-wall contact
// time t_c = T0/2). The 5 mm entry (2.5e-5 s) is 5.9% above this rule (2.36e-5 s): a
// misprint or a different rounding; tests/grain/test_timestep.cpp states it.
//
// The critical step: a time step reported as critical must be safe, not only stable. Velocity Verlet
// for a spring of frequency omega0 = sqrt(k/m) is stable for omega0 dt < 2 (damped:
// (2/omega0)(sqrt(1 + zeta^2) - zeta)), but a stable step is not a safe one for an impact.
// Inside a linear contact the scheme conserves Q = v^2 + omega0^2 (1 - (omega0 dt)^2/4) delta^2
// (undamped), not the energy. The contact starts and ends inside a step: if the last step
// before contact ends at overlap s in (0, v dt], Q = v_in^2 - omega0^2 s (v_in dt - s) (a
// loss); if the last step in contact ends at overlap s' in (0, v_out dt], the grain leaves
// with v_out^2 = Q + omega0^2 s' (v_out dt - s') (a gain). The phases are those of the
// impact, so the worst rebound energy is the in-contact one times up to 1 + (omega0 dt)^2/4.
// A dashpot that returns e^2 of the energy then never lets the impact gain energy when
// e^2 (1 + (omega0 dt)^2 / 4) <= 1, i.e. omega0 dt <= 2 sqrt(1 - e^2) / e. At larger steps the
// dashpot acting on the half-step velocity changes the discrete restitution itself: the
// worst rebound over entry phases, computed for e = 0.05 ... 0.999 (docs/grain.md), first
// exceeds 1 at omega0 dt = 0.88 (e = 0.05), 1.22 (0.5), 1.02 (0.8), 0.80 (0.9), 0.64 (0.95),
// 0.29 (0.99), 0.099 (0.999); at the stability limit it reaches 1.6 - 3.0. The reported
// step is omega0 dt = C(e) = max(0.14, 0.75 min(1, 2 sqrt(1 - e^2)/e)) (verlet_impact_limit,
// contact.hpp), at most the stability limit. For e >= 0.9957 the floor 0.14 (22 steps per
// contact) applies: there no step is free of the onset gain, which stays below
// sqrt(1 + 0.14^2/4) - 1 = 0.25 % of the rebound speed. Hertz-Mindlin uses the same C(e) with
// omega0^2 = S_n(delta_max)/m* at max_impact_speed; its force rises as delta^{3/2} from
// zero, so its onset error is smaller (worst rebound first exceeds 1 at omega0 dt = 1.15 -
// 1.58 for e <= 0.9, 0.67 at 0.99, 0.27 at 0.999). tests/grain/test_critical_step.cpp checks
// both laws across k = 1e2 - 1e10 N/m, e = 0.1 - 1, speeds and entry phases.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "regolith/core/errors.hpp"
#include "regolith/grain/contact.hpp"

namespace regolith::grain {

/// Mass of a sphere of diameter d [m] and density rho [kg/m^3].
[[nodiscard]] inline double sphere_mass(double diameter, double density) {
  require_positive("diameter [m]", diameter);
  require_positive("density [kg/m^3]", density);
  return density * std::numbers::pi / 6.0 * diameter * diameter * diameter;
}

/// Undamped period T0 = 2 pi sqrt(m/k) of a mass on a linear spring [s].
[[nodiscard]] inline double undamped_period(double stiffness, double mass) {
  require_positive("stiffness [N/m]", stiffness);
  require_positive("mass [kg]", mass);
  return 2.0 * std::numbers::pi * std::sqrt(mass / stiffness);
}

/// Linear spring-dashpot contact duration pi / (omega0 sqrt(1 - zeta^2)) (ends at delta = 0).
[[nodiscard]] inline double lsd_contact_time(double stiffness, double effective_mass, double zeta) {
  require_in_half_open("damping ratio zeta", zeta, 0.0, 1.0);
  return 0.5 * undamped_period(stiffness, effective_mass) / std::sqrt(1.0 - zeta * zeta);
}

/// Restitution of a linear spring-dashpot contact, e = exp(-pi zeta / sqrt(1 - zeta^2)).
[[nodiscard]] inline double lsd_restitution(double zeta) {
  require_in_half_open("damping ratio zeta", zeta, 0.0, 1.0);
  return std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
}

/// Critical velocity-Verlet step of a linear spring-dashpot contact of stiffness k between
/// grains of effective mass m* with restitution e: the largest step that is stable and at
/// which a normal impact never gains energy (see the header comment).
[[nodiscard]] inline double lsd_critical_time_step(double stiffness, double effective_mass, double restitution) {
  require_positive("stiffness [N/m]", stiffness);
  require_positive("effective mass [kg]", effective_mass);
  require_in_range("restitution", restitution, 1e-6, 1.0);
  return std::min(verlet_stability_limit(stiffness, effective_mass, damping_ratio_from_restitution(restitution)),
                  verlet_impact_limit(stiffness, effective_mass, restitution));
}

/// Hertz contact duration of an elastic impact at normal speed v:
/// t_c = 2.868 (m*^2 / (R* E*^2 v))^{1/5} (docs/physics-notes.md E). The constant is
/// 2 (delta_max/v) int_0^1 dx / sqrt(1 - x^{5/2}) = (4/5) sqrt(pi) Gamma(2/5)/Gamma(9/10) (15/16)^{2/5}.
[[nodiscard]] inline double hertz_contact_time(double effective_mass, double effective_radius, double effective_youngs,
                                               double speed) {
  require_positive("effective mass [kg]", effective_mass);
  require_positive("effective radius [m]", effective_radius);
  require_positive("effective Young's modulus [Pa]", effective_youngs);
  require_positive("impact speed [m/s]", speed);
  const double c = 0.8 * std::sqrt(std::numbers::pi) * std::tgamma(0.4) / std::tgamma(0.9) * std::pow(15.0 / 16.0, 0.4);
  return c *
         std::pow(effective_mass * effective_mass / (effective_radius * effective_youngs * effective_youngs * speed),
                  0.2);
}

/// Hertz maximum overlap (15 m* v^2 / (16 E* sqrt(R*)))^{2/5}.
[[nodiscard]] inline double hertz_max_overlap(double effective_mass, double effective_radius, double effective_youngs,
                                              double speed) {
  require_positive("effective mass [kg]", effective_mass);
  require_positive("effective radius [m]", effective_radius);
  require_positive("effective Young's modulus [Pa]", effective_youngs);
  require_non_negative("impact speed [m/s]", speed);
  return std::pow(15.0 * effective_mass * speed * speed / (16.0 * effective_youngs * std::sqrt(effective_radius)), 0.4);
}

/// The step rule behind the reference's Table III: dt = T0 / (2 pi)^2 with T0 the undamped
/// period of one grain (diameter d, density rho) on the spring k. See the header comment.
[[nodiscard]] inline double plume_surface_time_step(double diameter, double density = 2700.0,
                                                    double stiffness = 8000.0) {
  const double t0 = undamped_period(stiffness, sphere_mass(diameter, density));
  return t0 / (4.0 * std::numbers::pi * std::numbers::pi);
}

}  // namespace regolith::grain
