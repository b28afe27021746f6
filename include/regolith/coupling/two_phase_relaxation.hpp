// Zero-dimensional relaxation of a gas and its grains towards a common velocity and
// temperature: Bajpai et al. 2024 eqs. 14-17 (section II D), closed with the
// free-molecular drag and heat of eqs. 18-22 (as corrected in docs/physics-notes.md A and B).
//
// Per unit volume, with F the drag on the grains (along U - V_p) and Q the heat to them:
//   rho_g dU/dt = -n_p F,                 rho_p dV_p/dt = n_p F,
//   rho_g c_v dT_g/dt = -n_p Q + n_p F . (U - V_p),   rho_p c_p dT_p/dt = n_p Q.
// Total momentum rho_g U + rho_p V_p and total energy rho_g (c_v T_g + U^2/2) +
// rho_p (c_p T_p + V_p^2/2) are exact invariants, so an accurate integration of these ODEs
// is the reference a coupled DSMC-DEM run is verified against.
#pragma once

#include <array>
#include <boost/numeric/odeint.hpp>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/coupling/free_molecular.hpp"

namespace regolith::coupling {

/// The single-cell two-phase problem: a uniform gas and a uniform cloud of equal spheres.
/// Seven similar doubles: fill them by name (designated initialisers, in this order),
///   TwoPhaseCell{.gas_number_density = 8e21, .molecular_mass = 4.652e-26, .internal_dof = 2,
///                .grain_number_density = 1e10, .grain_radius = 0.5e-6, .grain_mass = 9.95e-16,
///                .grain_specific_heat = 840};
/// the fields without a default are required (-Wmissing-field-initializers names a missing one).
struct TwoPhaseCell {
  double gas_number_density;    ///< [1/m^3]
  double molecular_mass;        ///< [kg]
  double internal_dof;          ///< zeta (2 for N2 with rotation excited, vibration frozen)
  double grain_number_density;  ///< [1/m^3]
  double grain_radius;          ///< [m]
  double grain_mass;            ///< [kg]
  double grain_specific_heat;   ///< [J/(kg K)]
  double accommodation = 1.0;   ///< alpha

  void validate() const {
    require_positive("gas_number_density", gas_number_density);
    require_positive("molecular_mass", molecular_mass);
    require_non_negative("internal_dof", internal_dof);
    require_positive("grain_number_density", grain_number_density);
    require_positive("grain_radius", grain_radius);
    require_positive("grain_mass", grain_mass);
    require_positive("grain_specific_heat", grain_specific_heat);
    require_in_range("accommodation", accommodation, 0.0, 1.0);
  }
  [[nodiscard]] double gas_density() const noexcept { return gas_number_density * molecular_mass; }
  [[nodiscard]] double grain_density() const noexcept { return grain_number_density * grain_mass; }
  /// Gas specific heat at constant volume [J/(kg K)]: (3 + zeta)/2 k/m.
  [[nodiscard]] double gas_cv() const noexcept {
    return 0.5 * (3.0 + internal_dof) * constants::boltzmann / molecular_mass;
  }
};

struct TwoPhaseState {
  double time = 0.0;         ///< [s]
  Vec3 gas_velocity;         ///< U [m/s]
  double gas_temperature;    ///< [K]
  Vec3 grain_velocity;       ///< V_p [m/s]
  double grain_temperature;  ///< [K]

  /// Momentum per unit volume [kg/(m^2 s)].
  [[nodiscard]] Vec3 momentum(const TwoPhaseCell& c) const {
    return c.gas_density() * gas_velocity + c.grain_density() * grain_velocity;
  }
  /// Total energy per unit volume [J/m^3].
  [[nodiscard]] double energy(const TwoPhaseCell& c) const {
    return c.gas_density() * (c.gas_cv() * gas_temperature + 0.5 * gas_velocity.squaredNorm()) +
           c.grain_density() * (c.grain_specific_heat * grain_temperature + 0.5 * grain_velocity.squaredNorm());
  }
};

/// Integrates the two-phase ODEs with Boost.Odeint's Dormand-Prince 5(4) stepper under
/// relative and absolute tolerance `tolerance`, returning the state at each output time.
template <SphereCoefficients C = FreeMolecularSphere>
std::vector<TwoPhaseState> relax_two_phase(const TwoPhaseCell& cell, const TwoPhaseState& initial,
                                           const std::vector<double>& output_times, double tolerance = 1e-12,
                                           const C& coefficients = C{}) {
  cell.validate();
  require_positive("initial.gas_temperature", initial.gas_temperature);
  require_positive("initial.grain_temperature", initial.grain_temperature);
  require_in_range("tolerance", tolerance, 1e-15, 1e-2);
  require_finite("initial.time [s]", initial.time);
  require_finite_components("initial.gas_velocity [m/s]", initial.gas_velocity);
  require_finite_components("initial.grain_velocity [m/s]", initial.grain_velocity);
  for (std::size_t i = 0; i < output_times.size(); ++i) require_finite("output_times[i] [s]", output_times[i]);
  if (!output_times.empty() && !(output_times.front() >= initial.time))
    regolith::detail::throw_invalid("output_times[0] [s]", output_times.front(),
                                    ">= initial.time = " + regolith::detail::format_value(initial.time));
  for (std::size_t i = 1; i < output_times.size(); ++i)
    require(output_times[i] > output_times[i - 1], "output_times must increase");

  using state_type = std::array<double, 8>;  // U(3), T_g, V_p(3), T_p
  const double rho_g = cell.gas_density(), rho_p = cell.grain_density(), np = cell.grain_number_density;
  const double cv = cell.gas_cv(), cp = cell.grain_specific_heat;
  auto rhs = [&](const state_type& y, state_type& dy, double t) {
    // A state the integrator reaches with T <= 0 is a breakdown, not bad input.
    if (!(y[3] > 0.0))
      fail_numerical("two-phase gas temperature <= 0 (time in ns as the step)", static_cast<long long>(t * 1e9), 0,
                     y[3]);
    if (!(y[7] >= 0.0))
      fail_numerical("two-phase grain temperature < 0 (time in ns as the step)", static_cast<long long>(t * 1e9), 1,
                     y[7]);
    const LocalGas gas{cell.gas_number_density, y[3], cell.molecular_mass, Vec3(y[0], y[1], y[2]), cell.internal_dof};
    const SphereState grain{cell.grain_radius, Vec3(y[4], y[5], y[6]), y[7]};
    const auto ex = sphere_exchange(coefficients, gas, grain, cell.accommodation);
    const Vec3 slip = gas.velocity - grain.velocity;
    for (int d = 0; d < 3; ++d) {
      dy[d] = -np * ex.force[d] / rho_g;
      dy[4 + d] = np * ex.force[d] / rho_p;
    }
    dy[3] = np * (-ex.heat_rate + ex.force.dot(slip)) / (rho_g * cv);
    dy[7] = np * ex.heat_rate / (rho_p * cp);
  };
  state_type y{initial.gas_velocity.x(),   initial.gas_velocity.y(),   initial.gas_velocity.z(),
               initial.gas_temperature,    initial.grain_velocity.x(), initial.grain_velocity.y(),
               initial.grain_velocity.z(), initial.grain_temperature};
  std::vector<TwoPhaseState> out;
  out.reserve(output_times.size());
  auto observer = [&](const state_type& s, double t) {
    check_finite("two-phase gas temperature", s[3], static_cast<long long>(out.size()), 0);
    out.push_back({t, Vec3(s[0], s[1], s[2]), s[3], Vec3(s[4], s[5], s[6]), s[7]});
  };
  if (output_times.empty()) return out;
  namespace odeint = boost::numeric::odeint;
  auto stepper = odeint::make_dense_output(tolerance, tolerance, odeint::runge_kutta_dopri5<state_type>());
  std::vector<double> times;
  times.reserve(output_times.size() + 1);
  if (output_times.front() > initial.time) times.push_back(initial.time);
  times.insert(times.end(), output_times.begin(), output_times.end());
  const double first_dt = (times.size() > 1 ? times[1] - times[0] : 1e-9) * 1e-3;
  try {
    odeint::integrate_times(stepper, rhs, y, times.begin(), times.end(), first_dt, observer);
  } catch (const odeint::odeint_error& e) {
    // Odeint's own failures (step size underflow, no progress) are a breakdown of the run:
    // reported as the library's numerical_error, not as a std::runtime_error of Boost.
    throw numerical_error(std::string("regolith: numerical error: two-phase integration failed after ") +
                          std::to_string(out.size()) + " outputs: " + e.what());
  }
  if (output_times.front() > initial.time) out.erase(out.begin());
  return out;
}

}  // namespace regolith::coupling
