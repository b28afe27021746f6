// Contact laws (Bajpai et al. 2024 section II B: linear spring-dashpot with
// Coulomb friction; docs/physics-notes.md E for the closed forms). A law is a small value type
// (hoomd-style evaluator) satisfying grain::ContactLaw: the pair loop in dem.hpp is
// written once and calls law.force() for every overlapping pair and grain-wall contact.
//
// Conventions: the normal n points from j to i (from the wall into the grain), the
// overlap delta = R_i + R_j - |x_i - x_j| > 0, the relative velocity is that of i's
// surface relative to j's at the contact point, v_rel = v_i - v_j - (R_i w_i + R_j w_j) x n.
// The returned force acts on i; j receives its negative, and both feel the torque
// -R (n x F_t). The tangential history xi is the elastic tangential displacement: it is
// turned into the current tangent plane (magnitude kept) each step, grows by v_t dt, and
// is cut back to the Coulomb limit |F_t| <= mu |F_n| when the contact slides (Cundall &
// Strack 1979). The normal force may become tensile at the end of a damped contact: the
// contact ends at delta = 0, which is what the closed forms of docs/physics-notes.md E assume.
// Friction needs compression: the Coulomb limit is mu max(F_n, 0) (LAMMPS' gran/hooke
// takes mu |F_n|, which lets the dashpot's tension at the end of a contact add friction).
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <numbers>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/grain/lanes.hpp"
#include "regolith/grain/material.hpp"

#if defined(__GNUC__)
#define REGOLITH_GRAIN_INLINE [[gnu::always_inline]] inline
#else
#define REGOLITH_GRAIN_INLINE inline
#endif

namespace regolith::grain {

/// Geometry and kinematics of one contact.
struct ContactState {
  Vec3 normal;              ///< unit normal from j to i
  double overlap;           ///< delta > 0 [m]
  Vec3 relative_velocity;   ///< contact-point velocity of i relative to j [m/s]
  double effective_mass;    ///< m* = m_i m_j / (m_i + m_j) (wall or frozen partner: m_i) [kg]
  double effective_radius;  ///< R* = R_i R_j / (R_i + R_j) (wall: R_i) [m]
};

/// Force on grain i and its tangential part (the torque is -R n x tangential).
struct ContactForce {
  Vec3 force;
  Vec3 tangential;
};

/// One contact per lane, T = double or lanes::Lanes (the batched kernel of dem.hpp): the
/// state of ContactState component-wise, the tangential history (read and updated), and
/// the force on i with its tangential part. Laws write their formulas once, over T.
template <class T>
struct LaneContact {
  T nx, ny, nz;     ///< unit normal from j to i
  T overlap;        ///< [m]
  T vx, vy, vz;     ///< contact-point velocity of i relative to j [m/s]
  T m_eff, r_eff;   ///< [kg], [m]
  T hx, hy, hz;     ///< tangential history [m]: stored value in, updated value out
  T fx, fy, fz;     ///< force on i [N]
  T ftx, fty, ftz;  ///< its tangential part [N]
};

/// Stability limit of velocity Verlet for a damped oscillator of stiffness k, mass m and
/// damping ratio zeta: dt < (2/omega0)(sqrt(1 + zeta^2) - zeta) (docs/physics-notes.md E). Needs
/// k > 0 and m > 0 (omega0 finite and non-zero) and zeta >= 0: a negative ratio is a dashpot
/// that feeds the oscillation, unstable at any step, and the formula would give a longer one.
[[nodiscard]] inline double verlet_stability_limit(double stiffness, double mass, double zeta) {
  require_positive("stiffness [N/m]", stiffness);
  require_positive("mass [kg]", mass);
  require_non_negative("damping ratio zeta", zeta);
  const double omega0 = std::sqrt(stiffness / mass);
  return 2.0 / omega0 * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

/// omega0 dt of verlet_impact_limit for restitution e: C(e) = max(0.14, 0.75 min(1, 2 sqrt(1 - e^2) / e)).
/// 2 sqrt(1 - e^2)/e is where the worst contact-onset gain of velocity Verlet, a factor
/// 1 + (omega0 dt)^2/4 on the rebound energy, equals the dashpot's loss 1/e^2; 0.75 keeps a
/// margin below the worst rebound measured over entry phases (docs/grain.md, "The critical
/// time step"); 0.14 floors it for e -> 1, where no step is free of the onset gain.
[[nodiscard]] inline double verlet_impact_step_factor(double restitution) {
  require_probability("restitution", restitution);
  constexpr double safety = 0.75, floor = 0.14;
  const double e = std::clamp(restitution, 1e-12, 1.0);
  return std::max(floor, safety * std::min(1.0, 2.0 * std::sqrt(1.0 - e * e) / e));
}

/// Largest velocity-Verlet step at which a normal impact on a spring of stiffness k and
/// mass m with restitution e does not rebound faster than it came in: dt = C(e) / omega0
/// (above), at most the stability limit of the damped oscillator.
[[nodiscard]] inline double verlet_impact_limit(double stiffness, double mass, double restitution) {
  require_positive("stiffness [N/m]", stiffness);
  require_positive("mass [kg]", mass);
  return verlet_impact_step_factor(restitution) / std::sqrt(stiffness / mass);
}

namespace detail {
// Restitution of the linear spring-dashpot with damping ratio zeta (0 when overdamped).
inline double restitution_of_damping_ratio(double zeta) noexcept {
  return zeta < 1.0 ? std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta)) : 0.0;
}
}  // namespace detail

namespace detail {
// Branch-free over lanes: both sides of each choice are computed and one is selected (the
// unused side may be NaN, e.g. 0/0, and is discarded). Sums are grouped as Eigen groups
// its 3-vector reductions, (a0 b0 + a1 b1) + a2 b2, so that these forms reproduce the
// Eigen formulation bit for bit.
template <class T>
REGOLITH_GRAIN_INLINE T dot3(T ax, T ay, T az, T bx, T by, T bz) noexcept {
  return (ax * bx + ay * by) + az * bz;
}

// Turns the stored tangential displacement into the current tangent plane, keeping its
// length (the contact frame rotates with the pair), then adds this step's slip.
template <class T>
REGOLITH_GRAIN_INLINE void update_tangential_history(LaneContact<T>& c, T vtx, T vty, T vtz, double dt) noexcept {
  using lanes::select;
  using lanes::sqrt;
  const T xn = dot3(c.hx, c.hy, c.hz, c.nx, c.ny, c.nz);
  const T before = dot3(c.hx, c.hy, c.hz, c.hx, c.hy, c.hz);
  T yx = c.hx - xn * c.nx, yy = c.hy - xn * c.ny, yz = c.hz - xn * c.nz;
  const T after = dot3(yx, yy, yz, yx, yy, yz);
  const T scale = sqrt(before / after);
  const auto grow = after > 0.0;
  yx = select(grow, yx * scale, yx), yy = select(grow, yy * scale, yy), yz = select(grow, yz * scale, yz);
  const auto turn = xn != 0.0;
  c.hx = select(turn, yx, c.hx) + vtx * dt;
  c.hy = select(turn, yy, c.hy) + vty * dt;
  c.hz = select(turn, yz, c.hz) + vtz * dt;
}

// Coulomb cut-off: if the trial force exceeds mu |F_n| the contact slides at the limit and
// the spring is shortened to match (so that unloading starts from the sliding force).
template <class T, class M>
REGOLITH_GRAIN_INLINE void coulomb_limit(LaneContact<T>& c, T vtx, T vty, T vtz, T limit, T inv_kt, M kt_positive,
                                         T ct) noexcept {
  using lanes::select;
  using lanes::sqrt;
  const T f2 = dot3(c.ftx, c.fty, c.ftz, c.ftx, c.fty, c.ftz);
  const auto slide = f2 > limit * limit;
  if (!lanes::any(slide)) return;  // all lanes stick: nothing to select
  const T s = limit / sqrt(f2);
  c.ftx = select(slide, c.ftx * s, c.ftx), c.fty = select(slide, c.fty * s, c.fty);
  c.ftz = select(slide, c.ftz * s, c.ftz);
  const auto reset = slide & kt_positive;
  c.hx = select(reset, -(c.ftx + ct * vtx) * inv_kt, c.hx);
  c.hy = select(reset, -(c.fty + ct * vty) * inv_kt, c.hy);
  c.hz = select(reset, -(c.ftz + ct * vtz) * inv_kt, c.hz);
}

// ContactState and history into one scalar lane, and the result back.
REGOLITH_GRAIN_INLINE LaneContact<double> to_lane(const ContactState& s, const Vec3& xi) noexcept {
  LaneContact<double> c{};
  c.nx = s.normal[0], c.ny = s.normal[1], c.nz = s.normal[2], c.overlap = s.overlap;
  c.vx = s.relative_velocity[0], c.vy = s.relative_velocity[1], c.vz = s.relative_velocity[2];
  c.m_eff = s.effective_mass, c.r_eff = s.effective_radius;
  c.hx = xi[0], c.hy = xi[1], c.hz = xi[2];
  return c;
}
REGOLITH_GRAIN_INLINE ContactForce from_lane(const LaneContact<double>& c, Vec3& xi) noexcept {
  xi = Vec3(c.hx, c.hy, c.hz);
  return {Vec3(c.fx, c.fy, c.fz), Vec3(c.ftx, c.fty, c.ftz)};
}
}  // namespace detail

// clang-format off
/// A contact law: parameters per material pair, force and stored energy per contact, and
/// the stability limit the time-step check uses. See docs/concepts/ContactLaw.md.
template <class L>
concept ContactLaw = std::copy_constructible<L> &&
  requires(const L& law, const typename L::Params& p, const PairProperties& pp, const ContactState& c,
           typename L::History& h, double x) {
    typename L::Params;
    typename L::History;
    { L::enabled } -> std::convertible_to<bool>;
    { law.params(pp) } -> std::same_as<typename L::Params>;
    { law.force(p, c, h, x) } noexcept -> std::same_as<ContactForce>;
    { law.energy(p, c, h) } -> std::convertible_to<double>;
    { law.critical_step(p, x, x) } -> std::convertible_to<double>;
  };

/// Optional, for speed: the law's formulas over lanes (T = double and lanes::Lanes), one
/// contact per lane with shared parameters. dem.hpp then runs grain-grain contacts
/// lanes::width at a time; force() must equal force_lanes<double>.
template <class L>
concept LaneContactLaw = ContactLaw<L> && std::same_as<typename L::History, Vec3> && requires(const L& law, const typename L::Params& p,
                                                   LaneContact<double>& c, LaneContact<lanes::Lanes>& cl, double dt) {
  { law.force_lanes(p, c, dt) } noexcept;
  { law.force_lanes(p, cl, dt) } noexcept;
};
// clang-format on

/// No contacts at all (a dilute spray): the simulation builds no neighbour list and stores
/// no history.
struct NoContact {
  struct Params {};
  struct History {};
  static constexpr bool enabled = false;
  [[nodiscard]] Params params(const PairProperties&) const noexcept { return {}; }
  [[nodiscard]] ContactForce force(const Params&, const ContactState&, History&, double) const noexcept {
    return {Vec3::Zero(), Vec3::Zero()};
  }
  [[nodiscard]] double energy(const Params&, const ContactState&, const History&) const noexcept { return 0.0; }
  [[nodiscard]] double critical_step(const Params&, double, double) const noexcept {
    return std::numeric_limits<double>::infinity();
  }
};

/// Linear spring-dashpot with tangential history and Coulomb friction (the reference's LSD
/// model). Normal damping c_n = 2 zeta sqrt(k_n m*) with zeta from the restitution e, so
/// that every pair rebounds with e whatever its masses; or, when gamma_n >= 0 is given,
/// LAMMPS' gran/hooke convention c_n = m* gamma_n. Tangential damping c_t = m* gamma_t.
struct LinearSpringDashpot {
  double gamma_n = -1.0;  ///< [1/s]; < 0: damping from the restitution coefficient
  double gamma_t = 0.0;   ///< [1/s] tangential damping rate (LAMMPS gamma_t, 0 = none)

  struct Params {
    double kn, kt;     ///< N/m
    double damp_sqrt;  ///< c_n = damp_sqrt sqrt(m*) + damp_mass m*
    double damp_mass;  ///< 1/s
    double damp_t;     ///< c_t = damp_t m*
    double mu;
    double zeta;    ///< damping ratio from e (for the stability limit)
    double inv_kt;  ///< 1 / kt (0 if kt = 0): the Coulomb reset multiplies, the divider is busy
  };
  using History = Vec3;
  static constexpr bool enabled = true;

  /// Throws invalid_argument for a negative or non-finite gamma_t (a dashpot that pushes a
  /// sliding contact along) and a non-finite gamma_n (< 0 selects the restitution's damping).
  [[nodiscard]] Params params(const PairProperties& pp) const {
    require_finite("LinearSpringDashpot::gamma_n [1/s]", gamma_n);
    require_non_negative("LinearSpringDashpot::gamma_t [1/s]", gamma_t);
    const double zeta = damping_ratio_from_restitution(pp.restitution);
    const double inv_kt = pp.tangential_stiffness > 0.0 ? 1.0 / pp.tangential_stiffness : 0.0;
    if (gamma_n >= 0.0)
      return {pp.normal_stiffness, pp.tangential_stiffness, 0.0, gamma_n, gamma_t, pp.friction, -1.0, inv_kt};
    return {pp.normal_stiffness,
            pp.tangential_stiffness,
            2.0 * zeta * std::sqrt(pp.normal_stiffness),
            0.0,
            gamma_t,
            pp.friction,
            zeta,
            inv_kt};
  }

  [[nodiscard]] REGOLITH_GRAIN_INLINE ContactForce force(const Params& p, const ContactState& c, History& xi,
                                                         double dt) const noexcept {
    LaneContact<double> l = detail::to_lane(c, xi);
    force_lanes(p, l, dt);
    return detail::from_lane(l, xi);
  }

  template <class T>
  REGOLITH_GRAIN_INLINE void force_lanes(const Params& p, LaneContact<T>& c, double dt) const noexcept {
    using lanes::select;
    using lanes::sqrt;
    const T vn = detail::dot3(c.vx, c.vy, c.vz, c.nx, c.ny, c.nz);
    const T cn = p.damp_mass * c.m_eff + (p.damp_sqrt != 0.0 ? p.damp_sqrt * sqrt(c.m_eff) : T{});
    const T fn = p.kn * c.overlap - cn * vn;  // delta_dot = -v_n
    const T vtx = c.vx - vn * c.nx, vty = c.vy - vn * c.ny, vtz = c.vz - vn * c.nz;
    detail::update_tangential_history(c, vtx, vty, vtz, dt);
    const T ct = p.damp_t * c.m_eff;
    c.ftx = -p.kt * c.hx - ct * vtx, c.fty = -p.kt * c.hy - ct * vty, c.ftz = -p.kt * c.hz - ct * vtz;
    const T limit = p.mu * select(fn < 0.0, T{}, fn);
    detail::coulomb_limit(c, vtx, vty, vtz, limit, T{} + p.inv_kt, T{} + p.kt > 0.0, ct);
    c.fx = fn * c.nx + c.ftx, c.fy = fn * c.ny + c.fty, c.fz = fn * c.nz + c.ftz;
  }

  [[nodiscard]] double energy(const Params& p, const ContactState& c, const History& xi) const noexcept {
    return 0.5 * p.kn * c.overlap * c.overlap + 0.5 * p.kt * xi.squaredNorm();
  }

  /// Smallest of the normal limits (stability of the damped oscillator, and no energy gain
  /// in a normal impact: verlet_impact_limit) and the tangential stability limit. With rotation the tangential
  /// spring acts on the reduced mass (2/7) m* for any two solid spheres, so k_t = (2/7) k_n
  /// gives the normal frequency and Table II's k_t = k_n a sqrt(7/2) higher one.
  [[nodiscard]] double critical_step(const Params& p, double m_eff, double /*r_eff*/) const {
    const double zeta = p.zeta >= 0.0 ? p.zeta : 0.5 * p.damp_mass * m_eff / std::sqrt(p.kn * m_eff);
    double dt = std::min(verlet_stability_limit(p.kn, m_eff, zeta),
                         verlet_impact_limit(p.kn, m_eff, detail::restitution_of_damping_ratio(zeta)));
    if (p.kt > 0.0) {
      const double mt = 2.0 / 7.0 * m_eff;
      const double zeta_t = 0.5 * p.damp_t * m_eff / std::sqrt(p.kt * mt);
      dt = std::min(dt, verlet_stability_limit(p.kt, mt, zeta_t));
    }
    return dt;
  }
};

/// Hertz-Mindlin (no-slip Mindlin tangential stiffness) with the damping of Tsuji et al.
/// (1992) as written in LIGGGHTS: S_n = 2 E* sqrt(R* delta), S_t = 8 G* sqrt(R* delta),
/// F_n = (4/3) E* sqrt(R*) delta^{3/2} + 2 sqrt(5/6) beta sqrt(S_n m*) delta_dot,
/// F_t = -S_t xi - 2 sqrt(5/6) beta sqrt(S_t m*) v_t, beta = -ln e / sqrt(pi^2 + ln^2 e).
/// The stiffness grows with overlap, so the stability limit needs an impact speed:
/// max_impact_speed sets the overlap (Hertz delta_max) at which the tangent stiffness is taken;
/// it must be finite and > 0: omega0 grows as v^{1/5}, so v = 0 would bound no step at all.
struct HertzMindlin {
  double max_impact_speed = 1.0;  ///< m/s, for critical_step only (> 0, finite)

  struct Params {
    double e_star, g_star, mu, beta;
  };
  using History = Vec3;
  static constexpr bool enabled = true;

  /// Throws invalid_argument unless max_impact_speed is finite and > 0.
  [[nodiscard]] Params params(const PairProperties& pp) const {
    require_positive("HertzMindlin::max_impact_speed [m/s]", max_impact_speed);
    return {pp.effective_youngs, pp.effective_shear, pp.friction, damping_ratio_from_restitution(pp.restitution)};
  }

  [[nodiscard]] REGOLITH_GRAIN_INLINE ContactForce force(const Params& p, const ContactState& c, History& xi,
                                                         double dt) const noexcept {
    LaneContact<double> l = detail::to_lane(c, xi);
    force_lanes(p, l, dt);
    return detail::from_lane(l, xi);
  }

  template <class T>
  REGOLITH_GRAIN_INLINE void force_lanes(const Params& p, LaneContact<T>& c, double dt) const noexcept {
    using lanes::select;
    using lanes::sqrt;
    constexpr double k_damp = 1.8257418583505538;  // 2 sqrt(5/6)
    const T root = sqrt(c.r_eff * c.overlap);
    const T sn = 2.0 * p.e_star * root, st = 8.0 * p.g_star * root;
    const T vn = detail::dot3(c.vx, c.vy, c.vz, c.nx, c.ny, c.nz);
    const T fn = 2.0 / 3.0 * sn * c.overlap - k_damp * p.beta * sqrt(sn * c.m_eff) * vn;
    const T vtx = c.vx - vn * c.nx, vty = c.vy - vn * c.ny, vtz = c.vz - vn * c.nz;
    detail::update_tangential_history(c, vtx, vty, vtz, dt);
    const T ct = k_damp * p.beta * sqrt(st * c.m_eff);
    c.ftx = -st * c.hx - ct * vtx, c.fty = -st * c.hy - ct * vty, c.ftz = -st * c.hz - ct * vtz;
    const T limit = p.mu * select(fn < 0.0, T{}, fn);
    detail::coulomb_limit(c, vtx, vty, vtz, limit, 1.0 / st, st > 0.0, ct);
    c.fx = fn * c.nx + c.ftx, c.fy = fn * c.ny + c.fty, c.fz = fn * c.nz + c.ftz;
  }

  [[nodiscard]] double energy(const Params& p, const ContactState& c, const History& xi) const noexcept {
    const double root = std::sqrt(c.effective_radius * c.overlap);
    return 8.0 / 15.0 * p.e_star * root * c.overlap * c.overlap + 4.0 * p.g_star * root * xi.squaredNorm();
  }

  /// Tangent stiffnesses at the Hertz maximum overlap of an impact at max_impact_speed: the
  /// stability limits and the no-energy-gain limit of a normal impact (verlet_impact_limit)
  /// with omega0^2 = S_n(delta_max) / m*. Impacts slower than max_impact_speed see a softer
  /// contact and are safe at this step; faster ones are not covered.
  [[nodiscard]] double critical_step(const Params& p, double m_eff, double r_eff) const {
    const double v = require_positive("HertzMindlin::max_impact_speed [m/s]", max_impact_speed);
    require_positive("effective mass [kg]", m_eff);
    require_positive("effective radius [m]", r_eff);
    const double delta = std::pow(15.0 * m_eff * v * v / (16.0 * p.e_star * std::sqrt(r_eff)), 0.4);
    const double root = std::sqrt(r_eff * delta);
    const double sn = 2.0 * p.e_star * root, st = 8.0 * p.g_star * root;
    constexpr double k_damp = 1.8257418583505538;
    const double zeta_n = 0.5 * k_damp * p.beta;  // c_n / (2 sqrt(S_n m*))
    const double mt = 2.0 / 7.0 * m_eff;
    const double zeta_t = 0.5 * k_damp * p.beta * std::sqrt(m_eff / mt);
    // Tsuji's beta is the LSD damping ratio of e, so e follows from it as for the LSD law.
    const double e = detail::restitution_of_damping_ratio(p.beta);
    return std::min({verlet_stability_limit(sn, m_eff, zeta_n), verlet_impact_limit(sn, m_eff, e),
                     verlet_stability_limit(st, mt, zeta_t)});
  }
};

static_assert(ContactLaw<NoContact>);
static_assert(ContactLaw<LinearSpringDashpot>);
static_assert(ContactLaw<HertzMindlin>);
static_assert(LaneContactLaw<LinearSpringDashpot> && LaneContactLaw<HertzMindlin>);

}  // namespace regolith::grain
