// Time integrators for eqs. (1)-(2) of Bajpai et al. 2024 (velocity Verlet, as
// the reference uses, and symplectic Euler). A grain::Integrator splits a step into a
// part before the force evaluation and a part after it, each per grain, so that the
// simulation fuses them with its own per-grain loops (see docs/concepts/Integrator.md).
#pragma once

#include <concepts>

#include "regolith/core/eigen.hpp"

namespace regolith::grain {

/// Raw per-grain columns an integrator updates (3 doubles per grain, column-major).
struct Kinematics {
  double* x;
  double* v;
  double* w;
  const double* f;
  const double* t;
  const double* inv_mass;
  const double* inv_inertia;
};

template <class I>
concept Integrator = std::copy_constructible<I> && requires(const I& integ, const Kinematics& k, Index i, double dt) {
  { integ.before_force(k, i, dt) }
  noexcept;
  { integ.after_force(k, i, dt) }
  noexcept;
  { I::order } -> std::convertible_to<int>;
};

/// Velocity Verlet (kick-drift-kick): v += a dt/2, x += v dt | forces | v += a dt/2.
/// Velocity-dependent (damping, friction) forces see the half-step velocity, as in LAMMPS
/// and LIGGGHTS; the stability limit of docs/physics-notes.md E refers to this form.
struct VelocityVerlet {
  static constexpr int order = 2;
  void before_force(const Kinematics& k, Index i, double dt) const noexcept {
    const double hm = 0.5 * dt * k.inv_mass[i], hi = 0.5 * dt * k.inv_inertia[i];
    for (int d = 0; d < 3; ++d) {
      k.v[3 * i + d] += hm * k.f[3 * i + d];
      k.x[3 * i + d] += dt * k.v[3 * i + d];
      k.w[3 * i + d] += hi * k.t[3 * i + d];
    }
  }
  void after_force(const Kinematics& k, Index i, double dt) const noexcept {
    const double hm = 0.5 * dt * k.inv_mass[i], hi = 0.5 * dt * k.inv_inertia[i];
    for (int d = 0; d < 3; ++d) {
      k.v[3 * i + d] += hm * k.f[3 * i + d];
      k.w[3 * i + d] += hi * k.t[3 * i + d];
    }
  }
};

/// Symplectic Euler (drift then kick): x += v dt | forces at (x_{n+1}, v_n) | v += a dt.
/// First order; one force evaluation per step like Verlet.
struct SymplecticEuler {
  static constexpr int order = 1;
  void before_force(const Kinematics& k, Index i, double dt) const noexcept {
    for (int d = 0; d < 3; ++d) k.x[3 * i + d] += dt * k.v[3 * i + d];
  }
  void after_force(const Kinematics& k, Index i, double dt) const noexcept {
    const double m = dt * k.inv_mass[i], r = dt * k.inv_inertia[i];
    for (int d = 0; d < 3; ++d) {
      k.v[3 * i + d] += m * k.f[3 * i + d];
      k.w[3 * i + d] += r * k.t[3 * i + d];
    }
  }
};

static_assert(Integrator<VelocityVerlet>);
static_assert(Integrator<SymplecticEuler>);

}  // namespace regolith::grain
