// Closed-form collisionless (free-molecular) flows used to verify DSMC boundaries:
//  - two infinite parallel diffuse plates at T1 and T2 (density split, number and heat flux),
//  - the centreline density of a free jet from a disk emitting a drifting Maxwellian
//    (a nozzle exit into vacuum), by Liouville's theorem: f is constant along straight
//    trajectories, so n(P) = int over the disk's solid angle of int_0^inf f_exit(c e) c^2 dc.
// Derivations are in docs/gas-boundaries.md.
#pragma once

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <numbers>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::gas {

/// Free-molecular gas between two diffuse plates (full accommodation) at temperatures
/// t1 and t2 [K] holding mean number density n [1/m^3] of molecules of mass m [kg] with
/// internal_dof internal degrees of freedom (accommodated at the walls too).
struct PlatesSolution {
  double density_from_plate1;  ///< [1/m^3] molecules moving away from plate 1
  double density_from_plate2;  ///< [1/m^3]
  double number_flux;          ///< one-way flux [1/(m^2 s)], equal both ways
  double heat_flux;            ///< net energy flux from plate 1 to plate 2 [W/m^2]
};

inline PlatesSolution free_molecular_plates(double n, double t1, double t2, double m, double internal_dof = 0.0) {
  require_positive("number_density", n);
  require_positive("t1", t1);
  require_positive("t2", t2);
  require_positive("mass", m);
  require_non_negative("internal_dof", internal_dof);
  const double r1 = std::sqrt(t1), r2 = std::sqrt(t2);
  PlatesSolution s;
  // Zero net flux: n_a sqrt(T1) = n_b sqrt(T2).
  s.density_from_plate1 = n * r2 / (r1 + r2);
  s.density_from_plate2 = n * r1 / (r1 + r2);
  s.number_flux = n * std::sqrt(2.0 * constants::boltzmann / (std::numbers::pi * m)) * r1 * r2 / (r1 + r2);
  // Each diffusely emitted molecule carries 2kT of translational and (zeta/2) kT of internal energy.
  s.heat_flux = s.number_flux * (2.0 + 0.5 * internal_dof) * constants::boltzmann * (t1 - t2);
  return s;
}

/// Number density [1/m^3] on the axis of a disk of radius [m] emitting, into vacuum, the
/// molecules of a drifting Maxwellian (exit density n0 [1/m^3], temperature t0 [K], axial
/// drift u0 >= 0 [m/s] towards the point), at distance z > 0 [m] from the disk:
///   n(z) = (2 n0 / sqrt(pi)) int_0^theta_max exp(-s^2 sin^2 t) I2(s cos t) sin t dt,
///   I2(a) = a e^{-a^2}/2 + (a^2 + 1/2)(sqrt(pi)/2)(1 + erf a),  s = u0 sqrt(m/(2kT0)),
/// theta_max = atan(R/z). Limits: n0 (1 - cos theta_max)/2 at s = 0; n0 I2(s) R^2 / (sqrt(pi) z^2)
/// far away. Gauss-Kronrod quadrature (Boost.Math).
inline double free_jet_centreline_density(double n0, double t0, double u0, double radius, double z, double m) {
  require_positive("n0", n0);
  require_positive("t0", t0);
  require_non_negative("u0", u0);
  require_positive("radius", radius);
  require_positive("z", z);
  require_positive("mass", m);
  const double s = u0 * std::sqrt(m / (2.0 * constants::boltzmann * t0));
  const double sp = std::sqrt(std::numbers::pi);
  auto i2 = [sp](double a) { return 0.5 * a * std::exp(-a * a) + (a * a + 0.5) * 0.5 * sp * std::erfc(-a); };
  auto integrand = [&](double t) {
    const double st = std::sin(t);
    return std::exp(-s * s * st * st) * i2(s * std::cos(t)) * st;
  };
  const double theta_max = std::atan2(radius, z);
  const double integral =
      boost::math::quadrature::gauss_kronrod<double, 31>::integrate(integrand, 0.0, theta_max, 15, 1e-13);
  return 2.0 * n0 / sp * integral;
}

}  // namespace regolith::gas
