// Inflow of a drifting Maxwellian gas through a surface: fluxes and emission.
//
// Number and energy flux through a plane of a gas (n, T, drift U) with s = U . n_in / sqrt(2kT/m)
// (Bird 1994, eqs. 4.22 and 4.24 in our notation; derived by integrating c_n f over c_n > 0):
//   Gamma = n sqrt(kT/(2 pi m)) [e^{-s^2} + sqrt(pi) s (1 + erf s)]          (= n c_mean/4 at s = 0)
//   E = 1/2 m { n/(2 sqrt(pi) beta^3) [(s^2+1) e^{-s^2} + sqrt(pi) s (s^2 + 3/2)(1 + erf s)]
//               + Gamma (|U_t|^2 + 2kT/m) },  beta = sqrt(m/(2kT))      (= 2kT Gamma at U = 0).
// Emission: each step a surface emits Gamma A dt / F_N simulated molecules (the fraction by
// a random draw), with velocities from the flux-weighted distribution (Rng::flux_maxwellian)
// - the distribution of molecules that cross, not of molecules at rest in the volume - and
// start times spread uniformly over the step. The nozzle exit of the plume stage is a disk
// with a uniform state or a radial profile (n, U, T versus radius).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"

namespace regolith::gas {

/// Number flux [1/(m^2 s)] through a plane, molecules crossing along `inward`.
inline double inflow_number_flux(double number_density, double temperature, double mass, const Vec3& drift,
                                 const Vec3& inward) {
  require_non_negative("number_density", number_density);
  require_positive("temperature", temperature);
  require_positive("mass", mass);
  const double vmp = std::sqrt(2.0 * constants::boltzmann * temperature / mass);
  const double s = drift.dot(inward) / vmp;
  return number_density * vmp / (2.0 * std::sqrt(std::numbers::pi)) *
         (std::exp(-s * s) + std::sqrt(std::numbers::pi) * s * (1.0 + std::erf(s)));
}

/// Translational energy flux [W/m^2] carried through the plane by the crossing molecules.
inline double inflow_energy_flux(double number_density, double temperature, double mass, const Vec3& drift,
                                 const Vec3& inward) {
  const double gamma = inflow_number_flux(number_density, temperature, mass, drift, inward);
  const double vmp = std::sqrt(2.0 * constants::boltzmann * temperature / mass);  // 1/beta
  const double s = drift.dot(inward) / vmp;
  const double sp = std::sqrt(std::numbers::pi);
  const double normal_part = number_density * vmp * vmp * vmp / (2.0 * sp) *
                             ((s * s + 1.0) * std::exp(-s * s) + sp * s * (s * s + 1.5) * (1.0 + std::erf(s)));
  const Vec3 drift_t = drift - drift.dot(inward) * inward;
  return 0.5 * mass * (normal_part + gamma * (drift_t.squaredNorm() + 2.0 * constants::boltzmann * temperature / mass));
}

/// Gas state of an inflow (uniform, or one ring of a radial profile).
struct InflowState {
  double number_density;  ///< [1/m^3]
  double temperature;     ///< [K]
  Vec3 velocity;          ///< drift [m/s]
};

/// A molecule emitted this step: where it crosses, its velocity, and the fraction of the
/// step it has left to move (uniform in (0, 1]).
struct Emitted {
  Vec3 position;
  Vec3 velocity;
  double remaining_fraction;
};

/// A disk-shaped inflow (a nozzle exit): centre, unit normal into the domain, radius, and
/// the exit state as a function of radius (a single entry = uniform). Radial profiles are
/// piecewise constant on equal-width rings r_i = (i + 1/2) R / N.
class DiskInflow {
 public:
  DiskInflow(const Vec3& centre, const Vec3& inward_normal, double radius, std::vector<InflowState> rings, double mass)
      : centre_(centre),
        normal_(inward_normal.normalized()),
        radius_(require_positive("radius", radius)),
        rings_(std::move(rings)),
        mass_(require_positive("mass", mass)) {
    require(!rings_.empty(), "DiskInflow needs at least one radial state");
    require(std::abs(inward_normal.norm() - 1.0) < 1e-9, "DiskInflow inward_normal must be a unit vector");
    const Vec3 helper = std::abs(normal_.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    t1_ = normal_.cross(helper).normalized();
    t2_ = normal_.cross(t1_);
    const double dr = radius_ / static_cast<double>(rings_.size());
    rate_.reserve(rings_.size());
    for (std::size_t i = 0; i < rings_.size(); ++i) {
      const auto& st = rings_[i];
      require_positive("ring temperature", st.temperature);
      const double r0 = dr * static_cast<double>(i), r1 = r0 + dr;
      const double area = std::numbers::pi * (r1 * r1 - r0 * r0);
      rate_.push_back(inflow_number_flux(st.number_density, st.temperature, mass_, st.velocity, normal_) * area);
    }
  }

  /// Real molecules per second entering through the disk.
  [[nodiscard]] double number_rate() const noexcept {
    double s = 0.0;
    for (double r : rate_) s += r;
    return s;
  }

  /// Emits this step's simulated molecules (weight F_N) over time step dt, calling
  /// add(const Emitted&) for each. Returns how many were emitted. The random stream
  /// decides the count's fractional part and every position and velocity.
  template <class Add>
  std::size_t emit(double dt, double weight, Rng& rng, Add&& add) const {
    std::size_t count = 0;
    const double dr = radius_ / static_cast<double>(rings_.size());
    for (std::size_t i = 0; i < rings_.size(); ++i) {
      const double expected = rate_[i] * dt / weight;
      auto n = static_cast<std::size_t>(expected);
      if (rng.uniform() < expected - static_cast<double>(n)) ++n;
      const double r0 = dr * static_cast<double>(i), r1 = r0 + dr;
      const auto& st = rings_[i];
      for (std::size_t k = 0; k < n; ++k) {
        // Uniform in area within the ring.
        const double r = std::sqrt(r0 * r0 + (r1 * r1 - r0 * r0) * rng.uniform());
        const double phi = 2.0 * std::numbers::pi * rng.uniform();
        Emitted e;
        e.position = centre_ + r * (std::cos(phi) * t1_ + std::sin(phi) * t2_);
        e.velocity = rng.flux_maxwellian(st.temperature, mass_, st.velocity, normal_);
        e.remaining_fraction = rng.uniform_pos();
        add(e);
      }
      count += n;
    }
    return count;
  }

  /// The exit state at a point of the disk (the ring holding its distance from the centre).
  [[nodiscard]] const InflowState& state_at(const Vec3& position) const noexcept {
    const Vec3 d = position - centre_;
    const double r = (d - d.dot(normal_) * normal_).norm();
    const auto i = static_cast<std::size_t>(r / radius_ * static_cast<double>(rings_.size()));
    return rings_[std::min(i, rings_.size() - 1)];
  }
  [[nodiscard]] double mass() const noexcept { return mass_; }
  [[nodiscard]] const Vec3& centre() const noexcept { return centre_; }
  [[nodiscard]] const Vec3& normal() const noexcept { return normal_; }
  [[nodiscard]] double radius() const noexcept { return radius_; }
  [[nodiscard]] const std::vector<InflowState>& rings() const noexcept { return rings_; }

 private:
  Vec3 centre_, normal_, t1_, t2_;
  double radius_;
  std::vector<InflowState> rings_;
  double mass_;
  std::vector<double> rate_;
};

}  // namespace regolith::gas
