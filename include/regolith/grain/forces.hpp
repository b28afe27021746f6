// External forces on grains (the F^ext of eq. (1), Bajpai et al. 2024): lunar
// gravity (1.62 m/s^2, section II G), and a per-grain field (force and heat rate) that the
// coupling layer fills each step with the gas drag and heating of eqs. (16)-(19).
// Policies satisfy grain::ExternalForce (docs/concepts/ExternalForce.md).
#pragma once

#include <concepts>
#include <span>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/eigen.hpp"
#include "regolith/grain/grains.hpp"

namespace regolith::grain {

template <class F>
concept ExternalForce = std::copy_constructible<F> && requires(const F& f, const Grains& g, Index i, Vec3& force) {
  { f.add_force(g, i, force) }
  noexcept;
};

/// Optional: a force that also heats grains (power [W] into grain i).
template <class F>
concept HeatSource = requires(const F& f, const Grains& g, Index i) {
  { f.heat_rate(g, i) }
  noexcept->std::convertible_to<double>;
};

/// Optional: a force holding per-grain data follows the store when it is sorted or
/// compacted (new grain k was old grain new_to_old[k]).
template <class F>
concept Reorderable = requires(F& f, std::span<const Index> new_to_old) {
  f.reorder(new_to_old);
};

/// Uniform gravity m g.
struct Gravity {
  Vec3 acceleration = Vec3(0.0, 0.0, -lunar::surface_gravity_dem);  ///< m/s^2
  void add_force(const Grains& g, Index i, Vec3& force) const noexcept { force += g.mass(i) * acceleration; }
  /// Potential energy -m g.x of grain i (for energy checks).
  [[nodiscard]] double potential(const Grains& g, Index i) const noexcept {
    return -g.mass(i) * acceleration.dot(g.position(i));
  }
};

/// Per-grain force [N] and heat rate [W] set from outside (the coupling hook). Grains
/// without an entry (inserted after the arrays were sized) get none.
struct FieldForce {
  Array3X force;             ///< one column per grain
  std::vector<double> heat;  ///< W per grain (may be empty: no heating)

  void resize(Index n) {
    require_count("FieldForce grains", n, 0, Index{1} << 36);
    force.setZero(3, n);
    heat.assign(static_cast<std::size_t>(n), 0.0);
  }
  void add_force(const Grains&, Index i, Vec3& f) const noexcept {
    if (i < force.cols()) f += force.col(i).matrix();
  }
  [[nodiscard]] double heat_rate(const Grains&, Index i) const noexcept {
    return static_cast<std::size_t>(i) < heat.size() ? heat[static_cast<std::size_t>(i)] : 0.0;
  }
  void reorder(std::span<const Index> new_to_old) {
    Array3X f = Array3X::Zero(3, static_cast<Index>(new_to_old.size()));
    std::vector<double> h(new_to_old.size(), 0.0);
    for (std::size_t k = 0; k < new_to_old.size(); ++k) {
      const Index o = new_to_old[k];
      if (o >= 0 && o < force.cols()) f.col(static_cast<Index>(k)) = force.col(o);
      if (o >= 0 && static_cast<std::size_t>(o) < heat.size()) h[k] = heat[static_cast<std::size_t>(o)];
    }
    force.swap(f);
    heat.swap(h);
  }
};

static_assert(ExternalForce<Gravity> && ExternalForce<FieldForce> && HeatSource<FieldForce> && Reorderable<FieldForce>);

}  // namespace regolith::grain
