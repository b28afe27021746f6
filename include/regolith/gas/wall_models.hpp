// Gas-surface interaction models (WallModel concept): Specular, Diffuse, Maxwell, Cll.
//
// Maxwell (1879): a fraction alpha of molecules re-emitted diffusely with full thermal
// accommodation, the rest reflected specularly. Cercignani-Lampis (1971) kernel with the
// sampling algorithm of Lord (1991, Phys. Fluids A 3, 706): normal energy accommodation
// alpha_n and tangential energy accommodation alpha_t = sigma_t (2 - sigma_t) (sigma_t the
// tangential momentum accommodation). The reference (Bajpai et al. 2024, II A)
// uses CLL or Maxwell in its NFS solver and a fully diffuse 200 K ground (section II H).
//
// A model changes one molecule's velocity (and rotational energy) at a wall whose unit
// normal points into the gas. Internal modes: diffuse re-emission samples the rotational
// energy from the wall-temperature equilibrium (continuous, zeta_rot degrees of freedom)
// with the same accommodation as the translational part; vibration is left unchanged
// (frozen at walls: a stated simplification).
#pragma once

#include <cmath>
#include <concepts>
#include <numbers>

#include "regolith/core/constants.hpp"
#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"

namespace regolith::gas {

/// One molecule striking a wall: read and rewritten by a WallModel.
struct WallHit {
  Vec3 velocity;                      ///< [m/s] before (incident, v . normal < 0) and after (v . normal > 0)
  double rotational_energy = 0.0;     ///< [J]
  double mass;                        ///< [kg]
  double rotational_dof = 0.0;        ///< zeta_rot of the molecule's species
  Vec3 normal;                        ///< unit normal of the wall, pointing into the gas
  double wall_temperature;            ///< [K]
  Vec3 wall_velocity = Vec3::Zero();  ///< [m/s], tangential motion of the wall (Couette)
};

template <class W>
concept WallModel = requires(const W& w, WallHit& hit, Rng& rng) {
  { w.reflect(hit, rng) } -> std::same_as<void>;
};

namespace detail {
/// Rotational energy of zeta degrees of freedom in equilibrium at T: Gamma(zeta/2, kT).
inline double sample_rotational_energy(double zeta, double temperature, Rng& rng) {
  if (zeta <= 0.0) return 0.0;
  const double kt = constants::boltzmann * temperature;
  if (zeta == 2.0) return kt * rng.exponential();
  if (zeta == 3.0) {
    const double z = rng.normal();
    return kt * (rng.exponential() + 0.5 * z * z);
  }
  // General zeta: sum of exponentials for the integer part of zeta/2, plus a chi-square(1)/2 part.
  double e = 0.0;
  int k = static_cast<int>(zeta / 2.0);
  for (int i = 0; i < k; ++i) e += rng.exponential();
  if (zeta - 2.0 * k > 0.5) {
    const double z = rng.normal();
    e += 0.5 * z * z;
  }
  return kt * e;
}
inline void tangents(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  t1 = n.cross(helper).normalized();
  t2 = n.cross(t1);
}
inline void diffuse(WallHit& hit, Rng& rng) {
  hit.velocity = hit.wall_velocity + rng.flux_maxwellian(hit.wall_temperature, hit.mass, Vec3::Zero(), hit.normal);
  hit.rotational_energy = sample_rotational_energy(hit.rotational_dof, hit.wall_temperature, rng);
}
inline void specular(WallHit& hit) {
  const Vec3 rel = hit.velocity - hit.wall_velocity;
  hit.velocity = hit.wall_velocity + rel - 2.0 * rel.dot(hit.normal) * hit.normal;
}
}  // namespace detail

/// Mirror reflection: normal velocity reversed, tangential and internal energy kept.
struct Specular {
  void reflect(WallHit& hit, Rng& /*rng*/) const noexcept { detail::specular(hit); }
};

/// Diffuse re-emission with full thermal accommodation at the wall temperature.
struct Diffuse {
  void reflect(WallHit& hit, Rng& rng) const { detail::diffuse(hit, rng); }
};

/// Maxwell's model: diffuse with probability `accommodation`, specular otherwise.
struct Maxwell {
  double accommodation = 1.0;
  explicit Maxwell(double alpha = 1.0) : accommodation(require_in_range("accommodation", alpha, 0.0, 1.0)) {}
  void reflect(WallHit& hit, Rng& rng) const {
    if (rng.uniform() < accommodation)
      detail::diffuse(hit, rng);
    else
      detail::specular(hit);
  }
};

/// Cercignani-Lampis-Lord: separate normal and tangential energy accommodation. alpha = 1
/// for both is Diffuse, alpha = 0 for both is Specular (tests assert the distributions).
struct Cll {
  double normal_accommodation = 1.0;      ///< alpha_n in [0, 1]
  double tangential_accommodation = 1.0;  ///< alpha_t = sigma_t (2 - sigma_t) in [0, 1]
  Cll(double alpha_n, double alpha_t)
      : normal_accommodation(require_in_range("normal_accommodation", alpha_n, 0.0, 1.0)),
        tangential_accommodation(require_in_range("tangential_accommodation", alpha_t, 0.0, 1.0)) {}

  void reflect(WallHit& hit, Rng& rng) const {
    const double vw = std::sqrt(2.0 * constants::boltzmann * hit.wall_temperature / hit.mass);
    Vec3 t1, t2;
    detail::tangents(hit.normal, t1, t2);
    const Vec3 rel = hit.velocity - hit.wall_velocity;
    // Speed ratios in units of the wall's most probable speed.
    const double un = -rel.dot(hit.normal) / vw;  // incident, > 0 towards the wall
    const double ut1 = rel.dot(t1) / vw, ut2 = rel.dot(t2) / vw;
    // Normal: u_r^2 = r^2 + u_m^2 + 2 r u_m cos(theta), r^2 = -alpha_n ln U, u_m = sqrt(1-alpha_n) u_i.
    const double an = normal_accommodation;
    const double r = std::sqrt(-an * std::log(rng.uniform_pos()));
    const double theta = 2.0 * std::numbers::pi * rng.uniform();
    const double um = std::sqrt(1.0 - an) * std::abs(un);
    const double ur = std::sqrt(r * r + um * um + 2.0 * r * um * std::cos(theta));
    // Tangential: each component u' = sqrt(1-alpha_t) u + r cos(theta), r^2 = -alpha_t ln U.
    const double at = tangential_accommodation;
    const double keep = std::sqrt(1.0 - at);
    const double r1 = std::sqrt(-at * std::log(rng.uniform_pos()));
    const double th1 = 2.0 * std::numbers::pi * rng.uniform();
    const double v1 = keep * ut1 + r1 * std::cos(th1);
    const double v2 = keep * ut2 + r1 * std::sin(th1);
    hit.velocity = hit.wall_velocity + vw * (ur * hit.normal + v1 * t1 + v2 * t2);
    // Rotational energy: for zeta_rot = 2 Lord's CL kernel for a two-dimensional energy,
    // x' = r^2 + (1-alpha_n) x + 2 r sqrt((1-alpha_n) x) cos(phi), x = e/(k T_w), r^2 = -alpha_n ln U;
    // other zeta_rot: the mean-preserving mixture (1-alpha_n) e + alpha_n e_wall (approximate
    // between the exact limits alpha_n = 0 and 1).
    if (hit.rotational_dof > 0.0 && an > 0.0) {
      const double kt = constants::boltzmann * hit.wall_temperature;
      if (an >= 1.0) {
        hit.rotational_energy = detail::sample_rotational_energy(hit.rotational_dof, hit.wall_temperature, rng);
      } else if (hit.rotational_dof == 2.0) {
        const double x = hit.rotational_energy / kt;
        const double rr = -an * std::log(rng.uniform_pos());
        const double phi = 2.0 * std::numbers::pi * rng.uniform();
        hit.rotational_energy = kt * (rr + (1.0 - an) * x + 2.0 * std::sqrt(rr * (1.0 - an) * x) * std::cos(phi));
      } else {
        const double e_wall = detail::sample_rotational_energy(hit.rotational_dof, hit.wall_temperature, rng);
        hit.rotational_energy = (1.0 - an) * hit.rotational_energy + an * e_wall;
      }
    }
  }
};

static_assert(WallModel<Specular>);
static_assert(WallModel<Diffuse>);
static_assert(WallModel<Maxwell>);
static_assert(WallModel<Cll>);

}  // namespace regolith::gas
