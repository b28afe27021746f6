// The gas as the grains see it: a read-only per-cell state (Bajpai et al. 2024,
// section II C: the drag and heat of a grain, eqs. 4 and 18-19, take the local number
// density, bulk velocity, translational temperature, molecular mass and internal degrees
// of freedom; section II E, eq. 10: the momentum and energy a grain gives back are shared
// among the cell's F_N w_c-weighted molecules). Bird 1994, sections 1.4-1.5 and 11.1, for
// the moments.
//
// GasView is a concept: cell_count(), state(c), cell_of(point) (3D point -> cell, nullopt
// outside, never clamped), to_cell_frame / from_cell_frame (vector maps between 3D and the
// cell's frame: the identity on Cartesian grids, the meridian frame (axial, radial,
// azimuthal) on the axisymmetric grid, axisymmetric.hpp). Models:
//   DsmcView      live, the instantaneous moments of each cell's molecules (the store is
//                 sorted by cell after a step);
//   DsmcMeanView  live, the sampler's time averages (Dsmc::start_sampling);
//   GasField      frozen, a snapshot of either kept with its grid and saved to a file
//                 (gas_field.hpp).
// Per cell (N simulated molecules of masses m_i, F_N w_c the real weight of each, V_c the
// geometric cell volume): n = N F_N w_c / V_c, rho = sum m_i F_N w_c / V_c, U = sum m_i v_i /
// sum m_i, T_tr = (sum m_i |v_i - U|^2) / (3 N k), mean mass rho / n, mole fractions N_s / N,
// zeta = zeta_rot + zeta_vib per molecule with zeta_rot the mean rotational dof and
// zeta_vib = 2 E_vib / (N k T_vib) (Bird eq. 5.45 summed over the modes).
// An empty cell has molecules = 0 and all densities, velocities, temperature, mean mass,
// fractions and zeta 0 (never NaN): read `molecules` (or empty()) to tell it apart.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/gas/axisymmetric.hpp"
#include "regolith/gas/grid.hpp"
#include "regolith/gas/sampling.hpp"
#include "regolith/gas/species.hpp"

namespace regolith::gas {

/// The gas state of one cell, read by the grains.
struct CellState {
  /// Most species a CellState carries (fractions held inline, no allocation per call);
  /// views and fields refuse larger mixtures at construction.
  static constexpr std::size_t max_species = 16;

  double number_density = 0.0;   ///< n [1/m^3]
  double mass_density = 0.0;     ///< rho [kg/m^3]
  Vec3 velocity = Vec3::Zero();  ///< bulk, mass-weighted U [m/s], in the cell's frame
  double temperature = 0.0;      ///< translational T_tr [K]
  double molecular_mass = 0.0;   ///< mean molecular mass rho / n [kg]
  double internal_dof = 0.0;     ///< zeta = zeta_rot + zeta_vib per molecule (cell average)
  double volume = 0.0;           ///< geometric cell volume V_c [m^3]
  double molecule_weight = 0.0;  ///< F_N w_c: real molecules per simulated molecule in this cell
  double molecules = 0.0;        ///< simulated molecules (instantaneous count or time average)
  std::uint32_t species_count = 0;
  std::array<double, max_species> mole_fraction{};  ///< first species_count entries used

  [[nodiscard]] std::span<const double> mole_fractions() const noexcept {
    return {mole_fraction.data(), species_count};
  }
  [[nodiscard]] bool empty() const noexcept { return !(molecules > 0.0); }
  /// Translational pressure n k T_tr [Pa].
  [[nodiscard]] double pressure() const noexcept { return number_density * constants::boltzmann * temperature; }
  /// Dynamic pressure rho |U|^2 / 2 [Pa].
  [[nodiscard]] double dynamic_pressure() const noexcept { return 0.5 * mass_density * velocity.squaredNorm(); }
};

/// What the grains ask of the gas.
template <class V>
concept GasView = requires(const V view, std::uint32_t c, const Vec3& p) {
  { view.cell_count() } -> std::convertible_to<std::uint32_t>;
  { view.state(c) } -> std::convertible_to<CellState>;  // range-checked
  { view.cell_of(p) } -> std::same_as<std::optional<std::uint32_t>>;
  { view.to_cell_frame(p, p) } -> std::convertible_to<Vec3>;    // (point, 3D vector) -> cell frame
  { view.from_cell_frame(p, p) } -> std::convertible_to<Vec3>;  // (point, cell-frame vector) -> 3D
};

// ---- grid geometry shared by the views ----

/// A grid that can place a 3D point (find_cell, contains).
template <class G>
concept LocatingGrid = GasGrid<G> && requires(const G g, const Vec3& p) {
  { g.find_cell(p) } -> std::same_as<std::optional<std::uint32_t>>;
  { g.contains(p) } -> std::same_as<bool>;
};

/// A vector at a 3D point in the grid's cell frame (meridian frame on an axisymmetric grid).
template <GasGrid G>
[[nodiscard]] Vec3 to_cell_frame(const G&, const Vec3& point, const Vec3& v) noexcept {
  if constexpr (detail::is_axisymmetric_grid<G>())
    return to_meridian_frame(point, v);
  else
    return v;
}
/// The inverse of to_cell_frame.
template <GasGrid G>
[[nodiscard]] Vec3 from_cell_frame(const G&, const Vec3& point, const Vec3& v) noexcept {
  if constexpr (detail::is_axisymmetric_grid<G>())
    return from_meridian_frame(point, v);
  else
    return v;
}

namespace detail {
inline void check_cell(std::uint32_t c, std::uint32_t n) {
  if (c >= n)
    throw invalid_argument("cell index c = " + std::to_string(c) + " outside the valid range [0, " + std::to_string(n) +
                           ")");
}
inline void check_species_capacity(std::size_t species) {
  if (species > CellState::max_species)
    throw invalid_argument(
        "a gas view holds at most CellState::max_species = " + std::to_string(CellState::max_species) +
        " species; the mixture has " + std::to_string(species));
}
/// zeta_vib of molecules whose harmonic modes (theta_k) are at T_vib: 2 sum (theta/T) / (e^(theta/T) - 1).
inline double vibrational_dof(std::span<const double> thetas, double t_vib) noexcept {
  if (!(t_vib > 0.0) || !std::isfinite(t_vib)) return 0.0;
  double z = 0.0;
  for (const double th : thetas) z += 2.0 * (th / t_vib) / std::expm1(th / t_vib);
  return z;
}
/// The state of a cell from its raw moments summed over `steps` steps.
inline CellState state_from_moments(const FieldModel& model, const CellMoments& m, double volume, double weight,
                                    double weight_factor, double steps) {
  CellState s;
  s.volume = volume;
  s.molecule_weight = weight * weight_factor;
  s.species_count = static_cast<std::uint32_t>(model.species_count());
  s.molecules = m.count / steps;
  if (!(m.count > 0)) return s;
  const CellFields f = model.fields(m, volume / weight_factor, weight, steps, 1.0);
  s.number_density = f.number_density;
  s.mass_density = f.mass_density;
  s.velocity = f.velocity;
  s.temperature = std::max(0.0, f.t_tr);  // one molecule: T_tr is 0 up to round-off
  s.molecular_mass = m.mass / m.count;
  const double zeta_v =
      std::isfinite(f.t_vib) && f.t_vib > 0 ? 2.0 * m.e_vib / (m.count * constants::boltzmann * f.t_vib) : 0.0;
  s.internal_dof = m.zeta_rot / m.count + zeta_v;
  for (std::size_t k = 0; k < model.species_count() && k < m.species_count.size(); ++k)
    s.mole_fraction[k] = m.species_count[k] / m.count;
  return s;
}
}  // namespace detail

/// Live view of a Dsmc: each cell's state from the instantaneous moments of its molecules
/// (valid after a step or a load, when the store is sorted by cell). Cell-frame velocities:
/// (axial, radial, azimuthal) on the axisymmetric grid. Keeps a reference: the Dsmc must
/// outlive the view.
template <class Sim>
class DsmcView {
 public:
  explicit DsmcView(const Sim& sim)
      : sim_(&sim), model_(sim.mixture().species(), sim.exchange().vibrational_modes() > 0) {
    detail::check_species_capacity(sim.mixture().size());
  }
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return sim_->cell_count(); }
  [[nodiscard]] CellState state(std::uint32_t c) const {
    detail::check_cell(c, cell_count());
    return detail::state_from_moments(model_, sim_->cell_moments(c), sim_->grid().cell_volume(c),
                                      sim_->settings().weight, sim_->weight_factor(c), 1.0);
  }
  [[nodiscard]] std::optional<std::uint32_t> cell_of(const Vec3& point) const noexcept {
    return sim_->grid().find_cell(point);
  }
  [[nodiscard]] Vec3 to_cell_frame(const Vec3& point, const Vec3& v) const noexcept {
    return gas::to_cell_frame(sim_->grid(), point, v);
  }
  [[nodiscard]] Vec3 from_cell_frame(const Vec3& point, const Vec3& v) const noexcept {
    return gas::from_cell_frame(sim_->grid(), point, v);
  }
  [[nodiscard]] const auto& grid() const noexcept { return sim_->grid(); }
  [[nodiscard]] const Sim& simulation() const noexcept { return *sim_; }

 private:
  const Sim* sim_;
  FieldModel model_;
};

/// Live view of a Dsmc's time averages (the sampler's means over its completed batches;
/// call Dsmc::start_sampling first). The Sampler exposes fields, not per-species sums, so
/// this view needs a single-species mixture (mole fraction 1; zeta_rot the species'
/// rotational dof when rotation is stored, zeta_vib from the mean T_vib); a mixture is
/// refused at construction. The mean molecule count is n V_c / (F_N w_c).
template <class Sim>
class DsmcMeanView {
 public:
  explicit DsmcMeanView(const Sim& sim) : sim_(&sim) {
    require(sim.mixture().size() == 1,
            "DsmcMeanView needs a single-species mixture (the Sampler keeps no per-species time averages); "
            "got " +
                std::to_string(sim.mixture().size()) + " species");
    (void)sim.sampler();  // throws if sampling was not started
    const Species& sp = sim.mixture()[0];
    zeta_rot_ = std::remove_cvref_t<decltype(sim.exchange())>::stores_rotation ? sp.rotational_dof : 0;
    if (sim.exchange().vibrational_modes() > 0) thetas_ = sp.vib_temperatures;
    mass_ = sp.mass;
  }
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return sim_->cell_count(); }
  [[nodiscard]] CellState state(std::uint32_t c) const {
    detail::check_cell(c, cell_count());
    CellState s;
    s.volume = sim_->grid().cell_volume(c);
    s.molecule_weight = sim_->settings().weight * sim_->weight_factor(c);
    s.species_count = 1;
    const CellFields f = sim_->sampler().mean(c);
    if (!(f.number_density > 0)) return s;
    s.number_density = f.number_density;
    s.mass_density = f.mass_density;
    s.velocity = f.velocity;
    s.temperature = std::max(0.0, f.t_tr);
    s.molecular_mass = mass_;
    s.internal_dof = zeta_rot_ + detail::vibrational_dof(thetas_, f.t_vib);
    s.molecules = f.number_density * s.volume / s.molecule_weight;
    s.mole_fraction[0] = 1.0;
    return s;
  }
  [[nodiscard]] std::optional<std::uint32_t> cell_of(const Vec3& point) const noexcept {
    return sim_->grid().find_cell(point);
  }
  [[nodiscard]] Vec3 to_cell_frame(const Vec3& point, const Vec3& v) const noexcept {
    return gas::to_cell_frame(sim_->grid(), point, v);
  }
  [[nodiscard]] Vec3 from_cell_frame(const Vec3& point, const Vec3& v) const noexcept {
    return gas::from_cell_frame(sim_->grid(), point, v);
  }
  [[nodiscard]] const auto& grid() const noexcept { return sim_->grid(); }

 private:
  const Sim* sim_;
  double zeta_rot_ = 0.0, mass_ = 0.0;
  std::vector<double> thetas_;
};

}  // namespace regolith::gas
