// Molecular species and mixtures for DSMC (Bajpai et al. 2024, section II A:
// VHS molecules, Larsen-Borgnakke internal modes, multispecies gas).
//
// The built-in table is Bird, "Molecular Gas Dynamics and the Direct Simulation of Gas
// Flows" (Oxford, 1994), Appendix A: Table A1 (mass, VHS diameter d_ref and viscosity
// index omega at T_ref = 273 K; VSS diameter and scattering exponent alpha) and Table A2
// / A3 (rotational degrees of freedom, characteristic vibrational temperatures). Z_rot = 5
// is common practice (docs/physics-notes.md C); Z_vib = 50 is a typical constant. H2O has no
// Appendix A entry: its set is "derived" (docs/physics-notes.md C), see species_table().
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::gas {

/// One molecular species. All values SI.
struct Species {
  std::string name;
  double mass = 0.0;                     ///< molecular mass [kg]
  double diameter = 0.0;                 ///< VHS reference diameter d_ref at t_ref [m]
  double omega = 0.5;                    ///< viscosity-temperature index (mu ~ T^omega)
  double t_ref = 273.0;                  ///< reference temperature of d_ref [K]
  double vss_diameter = 0.0;             ///< VSS reference diameter [m] (0: use the VHS one)
  double vss_alpha = 1.0;                ///< VSS scattering exponent (1: isotropic, VHS)
  int rotational_dof = 0;                ///< zeta_rot: 0 atoms, 2 linear, 3 non-linear molecules
  double z_rot = 5.0;                    ///< rotational collision number (DSMC probability 1/Z_rot)
  std::vector<double> vib_temperatures;  ///< characteristic vibrational temperatures [K], degenerate modes repeated
  double z_vib = 50.0;                   ///< vibrational collision number (DSMC probability 1/Z_vib)
  bool derived = false;                  ///< true when not from Bird's table (see the comment of the entry)

  [[nodiscard]] double vss_d() const noexcept { return vss_diameter > 0.0 ? vss_diameter : diameter; }
  [[nodiscard]] int vibrational_modes() const noexcept { return static_cast<int>(vib_temperatures.size()); }

  /// Throws invalid_argument naming the first bad field.
  void validate() const {
    const std::string p = "species '" + name + "' ";
    require_positive(p + "mass [kg]", mass);
    require_positive(p + "diameter [m]", diameter);
    require_in_range(p + "omega", omega, 0.5, 1.5);
    require_positive(p + "t_ref [K]", t_ref);
    require_non_negative(p + "vss_diameter [m]", vss_diameter);
    require_in_range(p + "vss_alpha", vss_alpha, 1.0, 2.5);
    require_in_range(p + "rotational_dof", rotational_dof, 0, 3);
    require_greater(p + "z_rot", z_rot, 1.0);
    require_greater(p + "z_vib", z_vib, 1.0);
    for (const double t : vib_temperatures) require_positive(p + "vibrational temperature [K]", t);
  }
};

namespace detail {
inline Species make_species(std::string name, double mass_1e27, double d_vhs_1e10, double omega, double d_vss_1e10,
                            double alpha, int rot_dof, std::vector<double> theta_v, bool derived = false) {
  Species s;
  s.name = std::move(name);
  s.mass = mass_1e27 * 1e-27;
  s.diameter = d_vhs_1e10 * 1e-10;
  s.omega = omega;
  s.t_ref = 273.0;
  s.vss_diameter = d_vss_1e10 * 1e-10;
  s.vss_alpha = alpha;
  s.rotational_dof = rot_dof;
  s.vib_temperatures = std::move(theta_v);
  s.derived = derived;
  return s;
}
}  // namespace detail

/// The built-in table (Bird 1994, Appendix A, T_ref = 273 K), masses in the table's
/// 1e-27 kg and diameters in 1e-10 m, converted here.
inline const std::vector<Species>& species_table() {
  using detail::make_species;
  static const std::vector<Species> table = {
      //            name   m/1e-27  d_VHS  omega d_VSS alpha rot  theta_v [K]
      make_species("He", 6.65, 2.33, 0.66, 2.30, 1.26, 0, {}),
      make_species("Ne", 33.5, 2.77, 0.66, 2.72, 1.31, 0, {}),
      make_species("Ar", 66.3, 4.17, 0.81, 4.11, 1.40, 0, {}),
      make_species("Kr", 139.1, 4.76, 0.80, 4.70, 1.32, 0, {}),
      make_species("Xe", 218.0, 5.74, 0.85, 5.65, 1.44, 0, {}),
      make_species("H2", 3.34, 2.92, 0.67, 2.88, 1.35, 2, {6159.0}),
      make_species("N2", 46.5, 4.17, 0.74, 4.11, 1.36, 2, {3371.0}),
      make_species("O2", 53.12, 4.07, 0.77, 4.01, 1.40, 2, {2256.0}),
      make_species("CO", 46.5, 4.19, 0.73, 4.12, 1.49, 2, {3103.0}),
      make_species("NO", 49.88, 4.20, 0.79, 4.15, 1.42, 2, {2719.0}),
      // CO2: the bending mode (945 K) is doubly degenerate, hence listed twice.
      make_species("CO2", 73.1, 5.62, 0.93, 5.54, 1.61, 2, {945.0, 945.0, 1903.0, 3329.0}),
      make_species("CH4", 26.63, 4.83, 0.84, 4.78, 1.60, 3, {1957.0, 1957.0, 2207.0, 2207.0, 2207.0, 4196.0}),
      // H2O: derived, not in Bird's table (docs/physics-notes.md C). d_ref from mu_ref ~ 0.90e-5 Pa s
      // at 273 K with omega = 1 via Bird's VHS viscosity; alpha = 1 (VHS); non-linear, so
      // zeta_rot = 3; theta_v from the fundamentals 1595, 3657, 3756 cm^-1 (x hc/k).
      make_species("H2O", 29.9, 5.78, 1.00, 5.78, 1.00, 3, {2294.0, 5262.0, 5404.0}, true),
  };
  return table;
}

/// Look up a species of the built-in table by name ("N2", "H2O", ...).
inline Species species(std::string_view name) {
  for (const auto& s : species_table())
    if (s.name == name) return s;
  std::string known;
  for (const auto& s : species_table()) known.append(known.empty() ? "" : ", ").append(s.name);
  throw invalid_argument("regolith: unknown species '" + std::string(name) + "' (known: " + known + ")");
}

/// A gas mixture: species and their mole fractions (normalised to sum 1).
class Mixture {
 public:
  Mixture() = default;
  /// A single species.
  Mixture(Species s) : species_{std::move(s)}, fractions_{1.0} { validate(); }  // NOLINT(implicit)
  Mixture(std::initializer_list<std::pair<Species, double>> parts) {
    for (const auto& [s, x] : parts) add(s, x);
    validate();  // the whole list: not empty, fractions summing to more than zero
  }
  /// Adds a species with a (not yet normalised) mole fraction >= 0. A zero fraction is legal
  /// (a species listed but absent); only the finished list must sum to more than zero, so
  /// the sum is checked by validate(), not here: {N2: 0, O2: 1} passes through a first
  /// species whose partial sum is zero.
  Mixture& add(Species s, double mole_fraction) {
    require_non_negative("mole fraction of " + s.name, mole_fraction);
    s.validate();
    for (const auto& t : species_) require(t.name != s.name, "species '" + s.name + "' appears twice in a mixture");
    species_.push_back(std::move(s));
    fractions_.push_back(mole_fraction);
    return *this;
  }
  /// Throws invalid_argument unless the mixture has a species and its fractions sum to more
  /// than zero (the list constructors call it; an engine calls it for a mixture built by add()).
  void validate() const {
    require(!species_.empty(), "a mixture needs at least one species");
    require(total() > 0.0, "the mole fractions of a mixture sum to zero (at least one must be > 0)");
    for (const auto& s : species_) s.validate();
  }

  [[nodiscard]] std::span<const Species> species() const noexcept { return species_; }
  [[nodiscard]] const Species& operator[](std::size_t i) const { return species_[i]; }
  [[nodiscard]] std::size_t size() const noexcept { return species_.size(); }
  /// Normalised mole fraction of species i.
  [[nodiscard]] double mole_fraction(std::size_t i) const {
    return fractions_[require_index("species index", i, fractions_.size())] / total();
  }
  [[nodiscard]] int max_vibrational_modes() const noexcept {
    int m = 0;
    for (const auto& s : species_) m = std::max(m, s.vibrational_modes());
    return m;
  }
  [[nodiscard]] bool has_internal_modes() const noexcept {
    for (const auto& s : species_)
      if (s.rotational_dof > 0 || s.vibrational_modes() > 0) return true;
    return false;
  }
  /// Mole-fraction-weighted molecular mass [kg].
  [[nodiscard]] double mean_mass() const noexcept {
    double m = 0.0;
    for (std::size_t i = 0; i < size(); ++i) m += mole_fraction(i) * species_[i].mass;
    return m;
  }

 private:
  double total() const noexcept {
    double t = 0.0;
    for (const double x : fractions_) t += x;
    return t;
  }
  std::vector<Species> species_;
  std::vector<double> fractions_;
};

}  // namespace regolith::gas
