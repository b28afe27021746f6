// Diagnostics of a DEM simulation (energies of Bajpai et al. 2024 eqs. (1)-(2) and
// the contact laws of contact.hpp; no new physics): kinetic and elastic contact energy,
// the touching pairs, a visitor over every contact, and the memory per grain. Free
// functions over any Dem (read through its public accessors), so that they need no access
// to its internals and dem.hpp only forwards to them.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "regolith/core/eigen.hpp"
#include "regolith/grain/contact.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/grain/wall.hpp"

namespace regolith::grain {

/// Translational plus rotational kinetic energy [J] (frozen grains excluded).
template <class Sim>
[[nodiscard]] double kinetic_energy(const Sim& sim) {
  const Grains& g = sim.grains();
  double e = 0.0;
  for (Index i = 0; i < g.size(); ++i) {
    if (g.frozen(i)) continue;
    e += 0.5 * g.mass(i) * g.velocity(i).squaredNorm() + 0.5 * g.inertia(i) * g.angular_velocity(i).squaredNorm();
  }
  return e;
}

/// Contact state of pair (i, j) (minimum image); false if they do not touch.
template <class Sim>
bool pair_state(const Sim& sim, Index i, Index j, ContactState& c) {
  const Grains& g = sim.grains();
  const double* x = g.x_data();
  double d[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
  sim.contact_list().list().image().apply(d);
  const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const double ri = g.radius(i), rj = g.radius(j);
  if (r2 >= (ri + rj) * (ri + rj)) return false;
  const double r = std::sqrt(r2);
  c.normal = Vec3(d[0], d[1], d[2]) / r;
  c.overlap = ri + rj - r;
  c.relative_velocity =
      g.velocity(i) - g.velocity(j) - (ri * g.angular_velocity(i) + rj * g.angular_velocity(j)).cross(c.normal);
  c.effective_mass = 1.0 / (g.inverse_mass(i) + g.inverse_mass(j));
  c.effective_radius = ri * rj / (ri + rj);
  return true;
}

/// Calls f(i, j, entry, state, params, history) for every touching pair (j >= 0; entry -1
/// for a pair with a grain inserted since the last list build), then for every grain-wall
/// contact (j = -1 - wall index, entry -1).
template <class Sim, class F>
void for_each_contact(const Sim& sim, F&& f) {
  using Law = typename Sim::LawType;
  if constexpr (Law::enabled) {
    const Grains& g = sim.grains();
    const auto& cl = sim.contact_list();
    const auto& list = cl.list();
    // stale indices after a reorder that no rebuild has followed yet, or untracked grains
    if (cl.tracked() != g.size() || (cl.dirty() && cl.listed() != g.size())) return;
    const std::size_t nm = sim.materials().size();
    const auto* params = sim.pair_parameters();
    const auto* hist = cl.history();
    auto param = [&](Index i, Index j) -> const auto& {
      return params[static_cast<std::size_t>(g.material(i)) * nm + static_cast<std::size_t>(g.material(j))];
    };
    for (Index i = 0; i < list.grains(); ++i) {
      for (std::int32_t k = list.row_begin(i); k < list.row_end(i); ++k) {
        const Index j = list.partner(k);
        ContactState c;
        if (!pair_state(sim, i, j, c)) continue;
        f(i, j, k, c, param(i, j), hist[static_cast<std::size_t>(k)]);
      }
    }
    for (const auto& p : cl.pending()) {
      ContactState c;
      if (!pair_state(sim, p.i, p.j, c)) continue;
      f(Index{p.i}, Index{p.j}, std::int32_t{-1}, c, param(p.i, p.j), p.history);
    }
    const auto& walls = sim.wall_set();
    for (std::size_t cw = 0; cw < walls.contact_walls(); ++cw) {
      const int wi = walls.contact_wall(cw);
      const Wall& w = walls.walls()[static_cast<std::size_t>(wi)];
      for (Index i = 0; i < g.size(); ++i) {
        const double delta = g.radius(i) - w.distance(g.position(i));
        if (delta <= 0.0 || g.frozen(i)) continue;
        ContactState c{w.normal, delta, g.velocity(i) - g.radius(i) * g.angular_velocity(i).cross(w.normal), g.mass(i),
                       g.radius(i)};
        f(i, -1 - wi, -1, c, walls.params(cw, static_cast<std::size_t>(g.material(i)), nm), walls.history(cw, i));
      }
    }
  }
}

/// Elastic energy stored in the contacts (pair and wall) [J].
template <class Sim>
[[nodiscard]] double contact_energy(const Sim& sim) {
  double e = 0.0;
  for_each_contact(sim, [&](Index, Index, std::int32_t, const ContactState& c, const auto& p, const auto& h) {
    e += sim.law().energy(p, c, h);
  });
  return e;
}

/// Number of touching pairs (grain-wall contacts excluded).
template <class Sim>
[[nodiscard]] Index contact_count(const Sim& sim) {
  Index n = 0;
  for_each_contact(sim,
                   [&](Index, Index j, std::int32_t, const ContactState&, const auto&, const auto&) { n += (j >= 0); });
  return n;
}

/// Bytes of simulation state per grain (store, list, histories, cross-block reactions).
template <class Sim>
[[nodiscard]] double bytes_per_grain(const Sim& sim) {
  const double n = std::max<double>(1.0, static_cast<double>(sim.grains().size()));
  return static_cast<double>(Grains::bytes_per_grain()) + sim.contact_list().bytes() / n +
         sim.wall_set().bytes_per_grain() + sizeof(Index);
}

}  // namespace regolith::grain
