// Energy dissipated in one contact over one step, for the optional dissipation account of
// the DEM (the grain-grain heat Q_gr-gr of Bajpai et al. 2024 eq. (10), which the
// coupling returns to the gas). Per contact and step:
//   D = dt (c_n v_n^2 + c_t |v_t|^2) + k_t |xi| |xi_trial - xi|,
// the power of the normal and tangential dashpots (-F_damp . v_rel, at the velocity the
// law saw) plus the Coulomb slip work: the spring force at the limit, k_t |xi|, times the
// slip the cut takes out of the spring (xi_trial: the stored history turned into the
// tangent plane plus v_t dt; xi: the history after the cut; equal when the contact
// sticks, so no slip work). For Hertz-Mindlin k_t is the tangent stiffness S_t at the
// current overlap. (The elastic energy the cut removes, k_t (|xi_trial|^2 - |xi|^2) / 2,
// is not the slip work: it books k_t |v_t dt|^2 / 2 per step of a frictionless sliding
// contact, a first-order error that measured 140% of the loss in a granular gas at
// 8 steps per contact.)
//
// When a contact ends, the elastic energy left in its tangential spring is dropped with
// the history: energy_at_end gives it (booked as dissipated too).
#pragma once

#include "regolith/grain/contact.hpp"
#include "regolith/grain/lanes.hpp"

namespace regolith::grain {

namespace detail {
// |xi| |xi_trial - xi| for the contact's stored history (h0) and the state in c (after
// the law): the slip length the Coulomb cut took out of the spring, times the spring length.
template <class T>
REGOLITH_GRAIN_INLINE T slip_product(const LaneContact<T>& c, T h0x, T h0y, T h0z, T vtx, T vty, T vtz,
                                     double dt) noexcept {
  using lanes::sqrt;
  LaneContact<T> t = c;
  t.hx = h0x, t.hy = h0y, t.hz = h0z;
  update_tangential_history(t, vtx, vty, vtz, dt);
  const T sx = t.hx - c.hx, sy = t.hy - c.hy, sz = t.hz - c.hz;
  return sqrt(dot3(c.hx, c.hy, c.hz, c.hx, c.hy, c.hz) * dot3(sx, sy, sz, sx, sy, sz));
}
}  // namespace detail

/// LSD: c_n = damp_mass m* + damp_sqrt sqrt(m*), c_t = damp_t m*.
template <class T>
REGOLITH_GRAIN_INLINE T contact_dissipation(const LinearSpringDashpot&, const LinearSpringDashpot::Params& p,
                                            const LaneContact<T>& c, T h0x, T h0y, T h0z, double dt) noexcept {
  using lanes::sqrt;
  const T vn = detail::dot3(c.vx, c.vy, c.vz, c.nx, c.ny, c.nz);
  const T vtx = c.vx - vn * c.nx, vty = c.vy - vn * c.ny, vtz = c.vz - vn * c.nz;
  const T cn = p.damp_mass * c.m_eff + (p.damp_sqrt != 0.0 ? p.damp_sqrt * sqrt(c.m_eff) : T{});
  const T ct = p.damp_t * c.m_eff;
  const T slip = detail::slip_product(c, h0x, h0y, h0z, vtx, vty, vtz, dt);
  return dt * (cn * vn * vn + ct * detail::dot3(vtx, vty, vtz, vtx, vty, vtz)) + p.kt * slip;
}

/// Hertz-Mindlin: c_n = 2 sqrt(5/6) beta sqrt(S_n m*), c_t = 2 sqrt(5/6) beta sqrt(S_t m*).
template <class T>
REGOLITH_GRAIN_INLINE T contact_dissipation(const HertzMindlin&, const HertzMindlin::Params& p, const LaneContact<T>& c,
                                            T h0x, T h0y, T h0z, double dt) noexcept {
  using lanes::sqrt;
  constexpr double k_damp = 1.8257418583505538;  // 2 sqrt(5/6)
  const T root = sqrt(c.r_eff * c.overlap);
  const T sn = 2.0 * p.e_star * root, st = 8.0 * p.g_star * root;
  const T vn = detail::dot3(c.vx, c.vy, c.vz, c.nx, c.ny, c.nz);
  const T vtx = c.vx - vn * c.nx, vty = c.vy - vn * c.ny, vtz = c.vz - vn * c.nz;
  const T cn = k_damp * p.beta * sqrt(sn * c.m_eff), ct = k_damp * p.beta * sqrt(st * c.m_eff);
  const T slip = detail::slip_product(c, h0x, h0y, h0z, vtx, vty, vtz, dt);
  return dt * (cn * vn * vn + ct * detail::dot3(vtx, vty, vtz, vtx, vty, vtz)) + st * slip;
}

/// A law whose contacts the account can book (the lane form is what it reads).
template <class L>
concept AccountableLaw = LaneContactLaw<L> &&
    requires(const L& law, const typename L::Params& p, const LaneContact<double>& c, double h, double dt) {
  { contact_dissipation(law, p, c, h, h, h, dt) } -> std::convertible_to<double>;
};

/// Elastic energy of the tangential spring h of a contact that has just ended (its
/// overlap is zero, so only the tangential part can remain: LSD 1/2 k_t |xi|^2; Hertz 0).
template <ContactLaw Law>
[[nodiscard]] double energy_at_end(const Law& law, const typename Law::Params& p, const typename Law::History& h) {
  const ContactState c{Vec3::UnitZ(), 0.0, Vec3::Zero(), 1.0, 1.0};
  return law.energy(p, c, h);
}

}  // namespace regolith::grain
