// The compressible laminar boundary layer on the ground: the stagnation-point similarity
// solution (Fay & Riddell, "Theory of stagnation point heat transfer in dissociated air",
// J. Aeronaut. Sci. 25, 1958, eqs. 21-22 without dissociation; Lees 1956) and the march along
// r of the radial wall flow it starts (White, "Viscous Fluid Flow", 3rd ed., sections 7-5 and
// 7-6), in the variables of station.hpp. Physical quantities from the transformed ones, with
// L = sqrt(2 xi) / (rho_e u_e r^j) (Dorodnitsyn-Howarth: dy = L theta d eta):
//   y = L * integral of theta d eta,   tau_w = C_w mu_e u_e F'(0) / L,
//   q_w = C_w mu_e c_p T_e theta'(0) / (Pr L)  (positive into the wall),
//   delta* = L * integral of (theta - F),   theta_m = L * integral of F (1 - F).
// At the stagnation point u_e = A r: L = sqrt(mu_e / ((j + 1) rho_e A)), beta = 1 / (j + 1).
// Transition: the momentum-thickness Reynolds number Re_theta = rho_e u_e theta_m / mu_e
// against a stated threshold (default 200: the Blasius layer's linear-instability onset,
// Re_delta* = 520, White section 5-4.2, over its shape factor 2.59). Continuum: the Knudsen
// number lambda_w / delta99 against a stated threshold (default 0.05).
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/layer/station.hpp"
#include "regolith/layer/wall_gas.hpp"

namespace regolith::layer {

enum class Geometry { planar, axisymmetric };

[[nodiscard]] inline int geometry_index(Geometry g) noexcept { return g == Geometry::axisymmetric ? 1 : 0; }

/// Profiles against the physical height above the wall.
struct Profile {
  std::vector<double> eta;          ///< Lees-Dorodnitsyn eta
  std::vector<double> height;       ///< y [m]
  std::vector<double> velocity;     ///< u [m/s] (at the stagnation point: u / (A r) [-])
  std::vector<double> temperature;  ///< T [K]
  std::vector<double> density;      ///< rho [kg/m^3]
};

/// The wall loads and thicknesses of one station.
struct WallLoads {
  double shear = 0.0;                   ///< tau_w [Pa] (stagnation: tau_w / r [Pa/m])
  double heat_flux = 0.0;               ///< q_w [W/m^2], positive into the wall
  double delta99 = 0.0;                 ///< height where u reaches 0.99 u_e [m]
  double displacement_thickness = 0.0;  ///< delta* [m]
  double momentum_thickness = 0.0;      ///< theta_m [m]
  double shear_parameter = 0.0;         ///< F'(0)
  double heat_parameter = 0.0;          ///< theta'(0)
  double chapman_rubesin_wall = 1.0;    ///< C_w = (T_w / T_e)^(omega - 1)
  double knudsen = 0.0;                 ///< lambda_w / delta99
};

/// The edge of the layer at a stagnation point: u_e = A r, p and T_e uniform.
struct StagnationEdge {
  double strain_rate = 0.0;         ///< A = du_e/dr [1/s]
  double pressure = 0.0;            ///< [Pa]
  double edge_temperature = 0.0;    ///< static T_e [K]
  double wall_temperature = 200.0;  ///< T_w [K]
  Geometry geometry = Geometry::axisymmetric;
  void validate() const {
    require_positive("strain_rate [1/s]", strain_rate);
    require_positive("pressure [Pa]", pressure);
    require_positive("edge_temperature [K]", edge_temperature);
    require_positive("wall_temperature [K]", wall_temperature);
  }
};

struct StagnationSolution {
  WallLoads loads;  ///< shear is tau_w / r [Pa/m]; the other loads are finite at r = 0
  Profile profile;
  StationState state;
  int iterations = 0;
};

namespace detail {

// Converts a solved station with length scale L to loads and profiles.
inline void physical(const std::vector<double>& eta, const StationState& x, const WallGas& gas, double length,
                     double u_scale, double rho_e, double t_e, double t_w, double pressure, WallLoads& w, Profile& p) {
  const StationIntegrals s = integrals(eta, x);
  const double mu_e = gas.viscosity(t_e);
  w.shear_parameter = s.shear;
  w.heat_parameter = s.heat;
  w.chapman_rubesin_wall = std::pow(t_w / t_e, gas.omega - 1.0);
  w.shear = w.chapman_rubesin_wall * mu_e * u_scale * s.shear / length;
  w.heat_flux = w.chapman_rubesin_wall * mu_e * gas.cp() * t_e * s.heat / (gas.prandtl * length);
  w.displacement_thickness = length * s.displacement;
  w.momentum_thickness = length * s.momentum;
  const std::size_t n = eta.size();
  p.eta = eta;
  p.height.assign(n, 0.0);
  p.velocity.resize(n);
  p.temperature.resize(n);
  p.density.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    if (j > 0) p.height[j] = p.height[j - 1] + 0.5 * length * (eta[j] - eta[j - 1]) * (x.theta[j] + x.theta[j - 1]);
    p.velocity[j] = u_scale * x.F[j];
    p.temperature[j] = t_e * x.theta[j];
    p.density[j] = rho_e / x.theta[j];
  }
  // delta99: the highest crossing of F = 0.99 (an overshoot above 1 does not count as the edge).
  w.delta99 = p.height.back();
  for (std::size_t j = n - 1; j-- > 0;) {
    if (x.F[j] < 0.99) {
      const double t = (0.99 - x.F[j]) / (x.F[j + 1] - x.F[j]);
      w.delta99 = p.height[j] + t * (p.height[j + 1] - p.height[j]);
      break;
    }
  }
  w.knudsen = gas.mean_free_path(pressure, t_w) / w.delta99;
}

}  // namespace detail

/// The compressible stagnation-point layer. Throws invalid_argument for bad input and
/// numerical_error when Newton does not converge.
[[nodiscard]] inline StagnationSolution solve_stagnation(const WallGas& gas, const StagnationEdge& edge,
                                                         const Numerics& num = {}) {
  gas.validate();
  edge.validate();
  num.validate();
  const auto eta = num.grid();
  const int j = geometry_index(edge.geometry);
  StationCoefficients c;
  c.beta = 1.0 / (j + 1.0);
  c.omega = gas.omega;
  c.prandtl = gas.prandtl;
  c.theta_wall = edge.wall_temperature / edge.edge_temperature;
  StagnationSolution s;
  s.state = initial_state(eta, c.theta_wall);
  s.iterations = solve_station(eta, c, s.state, num);
  const double rho_e = gas.density(edge.pressure, edge.edge_temperature);
  const double length = std::sqrt(gas.viscosity(edge.edge_temperature) / ((j + 1.0) * rho_e * edge.strain_rate));
  detail::physical(eta, s.state, gas, length, 1.0, rho_e, edge.edge_temperature, edge.wall_temperature, edge.pressure,
                   s.loads, s.profile);
  s.loads.shear *= edge.strain_rate;  // u_e = A r: tau_w / r = C_w mu_e A F'(0) / L
  return s;
}

}  // namespace regolith::layer
