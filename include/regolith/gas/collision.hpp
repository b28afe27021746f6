// Binary collision models for DSMC: hard sphere, variable hard sphere (VHS) and variable
// soft sphere (VSS) (Bajpai et al. 2024, section II A; Bird 1994, sections 2.6,
// 4.3-4.4 and eqs. 4.63-4.65, 4.76-4.79; docs/physics-notes.md C).
//
// VHS/VSS total cross-section of a pair (p, q) with reduced mass m_r:
//   sigma(g) = pi d_pq^2 [2 k T_ref / (m_r g^2)]^(omega_pq - 1/2) / Gamma(5/2 - omega_pq),
// so sigma*g = A_pq (g^2)^(1 - omega_pq): one pow per candidate pair. Unlike pairs use
// Bird's combination rules d_pq = (d_p + d_q)/2, omega_pq = (omega_p + omega_q)/2,
// alpha_pq = (alpha_p + alpha_q)/2, T_ref,pq = (T_ref,p + T_ref,q)/2.
// Scattering: VHS isotropic in the centre-of-mass frame; VSS cos(chi) = 2 U^(1/alpha) - 1.
#pragma once

#include <cmath>
#include <concepts>
#include <numbers>
#include <span>
#include <type_traits>
#include <vector>

#include <boost/math/special_functions/gamma.hpp>

#include "regolith/core/constants.hpp"
#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"
#include "regolith/gas/species.hpp"

namespace regolith::gas {

/// Constants of one species pair, computed once.
struct CollisionPair {
  double mass_p = 0, mass_q = 0;   ///< [kg]
  double reduced_mass = 0;         ///< m_p m_q / (m_p + m_q) [kg]
  double diameter = 0;             ///< combined reference diameter [m]
  double omega = 0.5;              ///< combined viscosity index (sets the LB translational dof 5 - 2 omega)
  double t_ref = 273.0;            ///< [K]
  double alpha = 1.0;              ///< VSS exponent
  double sigma_g_coefficient = 0;  ///< A_pq in sigma*g = A_pq (g^2)^(1-omega) [SI]
};

/// What the collision loop asks of a collision model.
template <class M>
concept CollisionModel = requires(const M m, int p, int q, double g2, Rng& rng, const Vec3& g_unit) {
  { m.species_count() } -> std::convertible_to<int>;
  { m.pair(p, q) } -> std::convertible_to<const CollisionPair&>;
  { m.sigma_g(p, q, g2) } -> std::convertible_to<double>;         // sigma * g [m^3/s] at g^2 [m^2/s^2]
  { m.scatter(rng, p, q, g_unit) } -> std::convertible_to<Vec3>;  // post-collision unit relative velocity
};

namespace detail {
enum class CrossSection { hard_sphere, vhs, vss };

inline std::vector<CollisionPair> make_pairs(std::span<const Species> species, CrossSection kind) {
  require(!species.empty(), "a collision model needs at least one species");
  const auto n = species.size();
  std::vector<CollisionPair> pairs(n * n);
  for (std::size_t p = 0; p < n; ++p) {
    species[p].validate();
    for (std::size_t q = 0; q < n; ++q) {
      const Species &a = species[p], &b = species[q];
      CollisionPair c;
      c.mass_p = a.mass;
      c.mass_q = b.mass;
      c.reduced_mass = a.mass * b.mass / (a.mass + b.mass);
      c.t_ref = 0.5 * (a.t_ref + b.t_ref);
      if (kind == CrossSection::hard_sphere) {
        c.diameter = 0.5 * (a.diameter + b.diameter);
        c.omega = 0.5;
        c.sigma_g_coefficient = std::numbers::pi * c.diameter * c.diameter;
      } else {
        c.diameter = kind == CrossSection::vss ? 0.5 * (a.vss_d() + b.vss_d()) : 0.5 * (a.diameter + b.diameter);
        c.omega = 0.5 * (a.omega + b.omega);
        c.alpha = kind == CrossSection::vss ? 0.5 * (a.vss_alpha + b.vss_alpha) : 1.0;
        c.sigma_g_coefficient = std::numbers::pi * c.diameter * c.diameter *
                                std::pow(2.0 * constants::boltzmann * c.t_ref / c.reduced_mass, c.omega - 0.5) /
                                boost::math::tgamma(2.5 - c.omega);
      }
      pairs[p * n + q] = c;
    }
  }
  return pairs;
}

/// Unit vector at angle chi (cos_chi given) from the unit vector u, azimuth uniform.
inline Vec3 deflect(Rng& rng, const Vec3& u, double cos_chi) noexcept {
  const double sin_chi = std::sqrt(std::max(0.0, 1.0 - cos_chi * cos_chi));
  const double eps = 2.0 * std::numbers::pi * rng.uniform();
  // Orthonormal pair perpendicular to u, built from the axis least aligned with it.
  const Vec3 a = std::abs(u.x()) < 0.6 ? Vec3::UnitX() : (std::abs(u.y()) < 0.6 ? Vec3::UnitY() : Vec3::UnitZ());
  const Vec3 e1 = u.cross(a).normalized();
  const Vec3 e2 = u.cross(e1);
  return cos_chi * u + sin_chi * (std::cos(eps) * e1 + std::sin(eps) * e2);
}
}  // namespace detail

/// Models share the pair table; they differ in sigma*g and scattering.
class PairTable {
 public:
  [[nodiscard]] int species_count() const noexcept { return n_; }
  [[nodiscard]] const CollisionPair& pair(int p, int q) const noexcept {
    return pairs_[static_cast<std::size_t>(p * n_ + q)];
  }

 protected:
  PairTable(std::span<const Species> species, detail::CrossSection kind)
      : pairs_(detail::make_pairs(species, kind)), n_(static_cast<int>(species.size())) {}
  std::vector<CollisionPair> pairs_;
  int n_;
};

/// Hard spheres of the species' VHS reference diameters: sigma = pi d_pq^2.
class HardSphere : public PairTable {
 public:
  explicit HardSphere(std::span<const Species> species) : PairTable(species, detail::CrossSection::hard_sphere) {}
  explicit HardSphere(const Mixture& m) : HardSphere(m.species()) {}
  [[nodiscard]] double sigma_g(int p, int q, double g2) const noexcept {
    return pair(p, q).sigma_g_coefficient * std::sqrt(g2);
  }
  [[nodiscard]] Vec3 scatter(Rng& rng, int, int, const Vec3&) const noexcept { return rng.isotropic(); }
};

/// Variable hard sphere (Bird 1981): VHS diameters, isotropic scattering.
class Vhs : public PairTable {
 public:
  explicit Vhs(std::span<const Species> species) : PairTable(species, detail::CrossSection::vhs) {}
  explicit Vhs(const Mixture& m) : Vhs(m.species()) {}
  [[nodiscard]] double sigma_g(int p, int q, double g2) const noexcept {
    const CollisionPair& c = pair(p, q);
    return c.sigma_g_coefficient * std::pow(g2, 1.0 - c.omega);
  }
  [[nodiscard]] Vec3 scatter(Rng& rng, int, int, const Vec3&) const noexcept { return rng.isotropic(); }
};

/// Variable soft sphere (Koura & Matsumoto 1991): VSS diameters, cos chi = 2 U^(1/alpha) - 1.
class Vss : public PairTable {
 public:
  explicit Vss(std::span<const Species> species) : PairTable(species, detail::CrossSection::vss) {}
  explicit Vss(const Mixture& m) : Vss(m.species()) {}
  [[nodiscard]] double sigma_g(int p, int q, double g2) const noexcept {
    const CollisionPair& c = pair(p, q);
    return c.sigma_g_coefficient * std::pow(g2, 1.0 - c.omega);
  }
  [[nodiscard]] Vec3 scatter(Rng& rng, int p, int q, const Vec3& g_unit) const noexcept {
    const double cos_chi = 2.0 * std::pow(rng.uniform(), 1.0 / pair(p, q).alpha) - 1.0;
    return detail::deflect(rng, g_unit, cos_chi);
  }
};

/// No collisions: a free-molecular (collisionless) gas. The stepper then neither collides
/// nor sorts (it sorts only when sampling needs the cell ranges).
class NoCollisions : public PairTable {
 public:
  explicit NoCollisions(std::span<const Species> species) : PairTable(species, detail::CrossSection::hard_sphere) {}
  explicit NoCollisions(const Mixture& m) : NoCollisions(m.species()) {}
  [[nodiscard]] static constexpr double sigma_g(int, int, double) noexcept { return 0.0; }
  [[nodiscard]] static Vec3 scatter(Rng&, int, int, const Vec3& g_unit) noexcept { return g_unit; }
};

/// Whether a collision model collides at all (false only for NoCollisions).
template <class M>
inline constexpr bool collides_v = !std::is_same_v<M, NoCollisions>;

static_assert(CollisionModel<NoCollisions>);
static_assert(CollisionModel<HardSphere>);
static_assert(CollisionModel<Vhs>);
static_assert(CollisionModel<Vss>);

// ---- closed forms of VHS kinetic theory (Bird 1994; docs/physics-notes.md C) ----

/// Equilibrium collision frequency per molecule of a simple VHS gas (Bird 4.64) [1/s].
[[nodiscard]] inline double vhs_collision_frequency(const Species& s, double number_density, double temperature) {
  s.validate();
  require_non_negative("number_density [m^-3]", number_density);
  require_positive("temperature [K]", temperature);
  return 4.0 * s.diameter * s.diameter * number_density *
         std::sqrt(std::numbers::pi * constants::boltzmann * s.t_ref / s.mass) *
         std::pow(temperature / s.t_ref, 1.0 - s.omega);
}
/// Equilibrium collisions per unit volume and time of a simple VHS gas, n nu / 2 [1/(m^3 s)].
[[nodiscard]] inline double vhs_collision_rate_per_volume(const Species& s, double number_density, double temperature) {
  return 0.5 * number_density * vhs_collision_frequency(s, number_density, temperature);
}
/// Collisions per unit volume and time between species p and q in equilibrium (Bird 4.76,
/// counting each p-q collision once; p == q gives n nu / 2).
[[nodiscard]] inline double vhs_pair_collision_rate(const CollisionPair& c, bool same_species, double n_p, double n_q,
                                                    double temperature) {
  require_positive("pair reduced_mass [kg]", c.reduced_mass);
  require_positive("pair diameter [m]", c.diameter);
  require_positive("pair t_ref [K]", c.t_ref);
  require_non_negative("n_p [m^-3]", n_p);
  require_non_negative("n_q [m^-3]", n_q);
  require_positive("temperature [K]", temperature);
  const double nu_pq = 2.0 * std::sqrt(std::numbers::pi) * c.diameter * c.diameter * n_q *
                       std::pow(temperature / c.t_ref, 1.0 - c.omega) *
                       std::sqrt(2.0 * constants::boltzmann * c.t_ref / c.reduced_mass);
  return (same_species ? 0.5 : 1.0) * n_p * nu_pq;
}
/// VHS viscosity (Bird 4.62 with 3.74) [Pa s].
[[nodiscard]] inline double vhs_viscosity(const Species& s, double temperature) {
  s.validate();
  require_positive("temperature [K]", temperature);
  return 15.0 * std::sqrt(s.mass * constants::boltzmann * s.t_ref / std::numbers::pi) /
         (2.0 * (5.0 - 2.0 * s.omega) * (7.0 - 2.0 * s.omega) * s.diameter * s.diameter) *
         std::pow(temperature / s.t_ref, s.omega);
}
/// Equilibrium mean free path c_bar / nu (Bird 4.65) [m].
[[nodiscard]] inline double vhs_mean_free_path(const Species& s, double number_density, double temperature) {
  require_positive("number_density [m^-3]", number_density);  // n = 0: no collisions, no finite path
  const double c_bar = std::sqrt(8.0 * constants::boltzmann * temperature / (std::numbers::pi * s.mass));
  return c_bar / vhs_collision_frequency(s, number_density, temperature);
}

}  // namespace regolith::gas
