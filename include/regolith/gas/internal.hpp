// Internal-energy exchange in DSMC collisions (Bajpai et al. 2024, section II A:
// "quantum and continuous Larsen-Borgnakke models"; Bird 1994, sections 5.3-5.5;
// Bird 2009/2013 quantum vibration; Haas et al., Phys. Fluids 6, 2191 (1994)).
//
// LarsenBorgnakke: rotation continuous, vibration quantum (harmonic levels, one per mode).
// Energy redistribution of a relaxing mode of molecule a with the relative translational
// energy E_t of the pair, zeta_t/2 = 5/2 - omega_pq (the VHS collision-weighted dof):
//   rotation:  E_c = E_t + E_rot,a;  E_rot,a' = x E_c,  x ~ Beta(zeta_rot/2, zeta_t/2)
//   vibration: E_c = E_t + i kTheta; i' uniform in 0..floor(E_c/kTheta), accepted with
//              (1 - i' kTheta/E_c)^(zeta_t/2 - 1)
// Both satisfy detailed balance, so the equilibrium is Boltzmann in each mode.
//
// Selection: prohibiting double relaxation. Each collision relaxes at most one mode of one
// molecule; the events (rot of a, rot of b, each vib mode of a and of b) have the
// probabilities 1/Z_rot and 1/Z_vib of the molecule's species, so each molecule's mode still
// relaxes with probability 1/Z per collision, but no event sees energies another event of
// the same collision has changed. Then the rotational (Jeans) relaxation obeys exactly
//   dT_rot/dt = nu/Z_rot * zeta_t/(zeta_t + zeta_rot) * (T_tr - T_rot),
// i.e. the continuum collision number is Z_rot (zeta_t + zeta_rot)/zeta_t (Lumpkin et al.
// 1991, Haas et al. 1994). Bird's serial scheme instead relaxes the second molecule with
// the energy the first left, which multiplies the rate by (1 - zeta_rot/(2 Z (zeta_t +
// zeta_rot))) - 3.6% for N2 at Z = 5 - and makes the result depend on the pair order.
#pragma once

#include <cmath>
#include <concepts>
#include <cstdint>
#include <span>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"
#include "regolith/gas/collision.hpp"
#include "regolith/gas/particles.hpp"
#include "regolith/gas/species.hpp"

namespace regolith::gas {

/// Views of one molecule's internal state; null pointers when the store holds none.
struct InternalState {
  int species = 0;
  double* e_rot = nullptr;       ///< [J]
  std::uint16_t* vib = nullptr;  ///< quantum level per mode
};

/// What a collision asks of an internal-energy model.
template <class X>
concept InternalExchange = requires(const X x, Rng& rng, const CollisionPair& c, double& e_tr, InternalState a) {
  { X::stores_rotation } -> std::convertible_to<bool>;
  { x.vibrational_modes() } -> std::convertible_to<int>;
  // Redistributes the pair's relative translational energy e_tr [J] with a's and b's modes.
  { x.exchange(rng, c, e_tr, a, a) } -> std::same_as<void>;
};

/// No internal modes: an elastic gas (monatomic, or internal modes frozen). Stores nothing.
struct NoInternal {
  static constexpr bool stores_rotation = false;
  [[nodiscard]] static constexpr int vibrational_modes() noexcept { return 0; }
  void exchange(Rng&, const CollisionPair&, double&, InternalState, InternalState) const noexcept {}
};

namespace detail {
/// Beta(a, b) for a in {1, 3/2, ...} >= 1 and b >= 1 (Bird's acceptance-rejection, 5.37).
inline double beta_variate(Rng& rng, double a, double b) noexcept {
  if (a == 1.0) return 1.0 - std::pow(rng.uniform_pos(), 1.0 / b);
  if (b == 1.0) return std::pow(rng.uniform_pos(), 1.0 / a);
  const double s = a + b - 2.0;
  for (;;) {
    const double x = rng.uniform();
    const double p = std::pow(s * x / (a - 1.0), a - 1.0) * std::pow(s * (1.0 - x) / (b - 1.0), b - 1.0);
    if (rng.uniform() < p) return x;
  }
}
}  // namespace detail

/// Larsen-Borgnakke exchange: continuous rotation, quantum vibration, prohibiting double
/// relaxation (see the header comment). vibration = false freezes vibration.
class LarsenBorgnakke {
 public:
  static constexpr bool stores_rotation = true;

  explicit LarsenBorgnakke(std::span<const Species> species, bool vibration = true) {
    require(!species.empty(), "LarsenBorgnakke needs at least one species");
    for (const auto& s : species) {
      s.validate();
      SpeciesModes m;
      m.zeta_rot = s.rotational_dof;
      m.p_rot = s.rotational_dof > 0 ? 1.0 / s.z_rot : 0.0;
      if (vibration) {
        for (const double t : s.vib_temperatures) m.vib_quantum.push_back(constants::boltzmann * t);
        m.p_vib = 1.0 / s.z_vib;
      }
      require(m.vib_quantum.size() <= static_cast<std::size_t>(max_vibrational_modes),
              "species '" + s.name + "' has more vibrational modes than a molecule can store");
      modes_ = std::max(modes_, static_cast<int>(m.vib_quantum.size()));
      const double p_total = m.p_rot + m.p_vib * static_cast<double>(m.vib_quantum.size());
      max_event_probability_ = std::max(max_event_probability_, p_total);
      species_.push_back(std::move(m));
    }
    // Two molecules' events must fit in one collision.
    require_in_range("sum of relaxation probabilities of a collision (2/Z_rot + 2 modes/Z_vib)",
                     2.0 * max_event_probability_, 0.0, 1.0);
  }
  explicit LarsenBorgnakke(const Mixture& m, bool vibration = true) : LarsenBorgnakke(m.species(), vibration) {}

  [[nodiscard]] int vibrational_modes() const noexcept { return modes_; }
  [[nodiscard]] int rotational_dof(int species) const noexcept {
    return species_[static_cast<std::size_t>(species)].zeta_rot;
  }
  /// Vibrational quanta k*Theta [J] of a species' modes.
  [[nodiscard]] std::span<const double> vibrational_quanta(int species) const noexcept {
    return species_[static_cast<std::size_t>(species)].vib_quantum;
  }

  void exchange(Rng& rng, const CollisionPair& c, double& e_tr, InternalState a, InternalState b) const noexcept {
    const double zeta_t_half = 2.5 - c.omega;
    double u = rng.uniform();
    for (InternalState* m : {&a, &b}) {
      const SpeciesModes& s = species_[static_cast<std::size_t>(m->species)];
      if (u < s.p_rot) {
        const double e_c = e_tr + *m->e_rot;
        *m->e_rot = e_c * detail::beta_variate(rng, 0.5 * s.zeta_rot, zeta_t_half);
        e_tr = e_c - *m->e_rot;
        return;
      }
      u -= s.p_rot;
      for (std::size_t k = 0; k < s.vib_quantum.size(); ++k) {
        if (u < s.p_vib) {
          relax_vibration(rng, s.vib_quantum[k], zeta_t_half, e_tr, m->vib[k]);
          return;
        }
        u -= s.p_vib;
      }
    }
  }

 private:
  struct SpeciesModes {
    int zeta_rot = 0;
    double p_rot = 0.0, p_vib = 0.0;
    std::vector<double> vib_quantum;  // k Theta_v per mode [J]
  };
  static void relax_vibration(Rng& rng, double quantum, double zeta_t_half, double& e_tr,
                              std::uint16_t& level) noexcept {
    const double e_c = e_tr + level * quantum;
    const double top = std::floor(e_c / quantum);
    const auto i_max = static_cast<std::uint64_t>(std::min(top, 65535.0));  // levels are stored in 16 bits
    const double exponent = zeta_t_half - 1.0;
    for (;;) {
      const auto i = rng.below(i_max + 1);
      const double e_v = static_cast<double>(i) * quantum;
      const double rest = i == 0 ? 1.0 : std::max(0.0, 1.0 - e_v / e_c);
      if (rng.uniform() < std::pow(rest, exponent)) {
        level = static_cast<std::uint16_t>(i);
        e_tr = e_c - e_v;
        return;
      }
    }
  }
  std::vector<SpeciesModes> species_;
  int modes_ = 0;
  double max_event_probability_ = 0.0;
};

static_assert(InternalExchange<NoInternal>);
static_assert(InternalExchange<LarsenBorgnakke>);

}  // namespace regolith::gas
