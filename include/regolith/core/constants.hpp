// Physical and lunar constants in SI units.
//
// Physical constants: CODATA 2018 (exact SI-2019 values for k_B and N_A).
// Lunar constants: as the ejecta model states them (DeStefano 2022,
// eqs. 4.26-4.28 for G, M and r_m; eq. 4.92 for the sidereal period; section 5 for g).
#pragma once

#include <cmath>
#include <numbers>

namespace regolith {

namespace constants {
/// Boltzmann constant [J/K], CODATA 2018 (exact).
inline constexpr double boltzmann = 1.380649e-23;
/// Avogadro constant [1/mol], CODATA 2018 (exact).
inline constexpr double avogadro = 6.02214076e23;
/// Atomic mass unit [kg], CODATA 2018.
inline constexpr double atomic_mass_unit = 1.66053906660e-27;
/// Molar gas constant [J/(mol K)] = k_B N_A.
inline constexpr double gas_constant = boltzmann * avogadro;
/// Stefan-Boltzmann constant [W/(m^2 K^4)], CODATA 2018 (exact to the digits given).
inline constexpr double stefan_boltzmann = 5.670374419e-8;
inline constexpr double pi = std::numbers::pi;
}  // namespace constants

namespace lunar {
/// Gravitational constant [m^3/(kg s^2)] as the ejecta model uses it (text after eq. 4.27).
inline constexpr double gravitational_constant = 6.67408e-11;
/// Mass of the Moon [kg] (text after eq. 4.27).
inline constexpr double mass = 7.34767e22;
/// Mean radius of the Moon [m] used in the ballistics (text after eq. 4.28).
inline constexpr double radius = 1.7374e6;
/// Radius used in the rotation-speed estimate of eq. 4.92 [m] (1737.1 km as printed).
inline constexpr double radius_rotation_estimate = 1.7371e6;
/// G M [m^3/s^2].
inline constexpr double gm = gravitational_constant * mass;
/// Sidereal rotation period [s]: 27.322 days (eq. 4.92).
inline constexpr double sidereal_period = 27.322 * 86400.0;
/// Surface gravity quoted by the reference (section 5, g = GM/r_m^2 = 1.625 m/s^2).
inline constexpr double surface_gravity_quoted = 1.625;
/// Rounded value the plume-surface reference uses for DEM gravity [m/s^2] (Table II).
inline constexpr double surface_gravity_dem = 1.62;

/// Surface gravity from G M / r_m^2 [m/s^2] (1.6246 m/s^2 with the constants above).
inline double surface_gravity() noexcept { return gm / (radius * radius); }
/// Escape speed sqrt(2 G M / r_m) [m/s] (eq. 4.28; 2375.94 m/s).
inline double escape_speed() noexcept { return std::sqrt(2.0 * gm / radius); }
/// Angular rotation rate 2 pi / T [rad/s].
inline constexpr double rotation_rate = 2.0 * constants::pi / sidereal_period;
/// Coriolis parameter f = 2 Omega [rad/s] (docs/physics-notes.md D: 5.3233e-6, not the printed 5.328e-6).
inline constexpr double coriolis_parameter = 2.0 * rotation_rate;
/// Equatorial rotation speed 2 pi r / T [m/s] (eq. 4.92, 4.62 m/s).
inline constexpr double equatorial_rotation_speed = 2.0 * constants::pi * radius_rotation_estimate / sidereal_period;
}  // namespace lunar

}  // namespace regolith
