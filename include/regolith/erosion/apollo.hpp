// The Apollo total erosion rate against hover height, and the calibration of an erosion
// law to it.
//
// Bajpai et al. 2024 eq. 27 (from Lane & Metzger, Acta Geophys. 63, 568 (2015)),
// printed as M' = 2.2 e^(-309 h) kg/s. With h in metres that is 2.2 e^(-1236) kg/s at the
// reference's 4 m hover: a misprint. We read h in kilometres, i.e. M' = 2.2 e^(-0.309 h)
// with h in metres: 2.2 kg/s at touchdown, 0.64 kg/s at 4 m (docs/erosion.md, docs/physics-notes.md F).
// Both constants are parameters. The reference chose its K so that eq. 26 integrated over
// the ground gives eq. 27 at the hover height; calibrate_coefficient() does the same.
#pragma once

#include <cmath>
#include <span>
#include <string>

#include "regolith/core/errors.hpp"
#include "regolith/erosion/laws.hpp"

namespace regolith::erosion {

/// Eq. 27: the total erosion rate [kg/s] at hover height h [m], M' = rate_at_touchdown e^(-decay h).
struct ApolloErosionRate {
  double rate_at_touchdown = 2.2;  ///< M'(0) [kg/s]
  double decay = 0.309;            ///< [1/m] (eq. 27's 309 per km, our reading)
  void validate() const {
    require_positive("ApolloErosionRate::rate_at_touchdown [kg/s]", rate_at_touchdown);
    require_non_negative("ApolloErosionRate::decay [1/m]", decay);
  }
  [[nodiscard]] double operator()(double hover_height) const {
    validate();
    require_non_negative("hover_height [m]", hover_height);
    return rate_at_touchdown * std::exp(-decay * hover_height);
  }
};

/// The total erosion rate [kg/s] of `law` over surface elements of the given areas [m^2]
/// under the given loads.
template <Law L>
[[nodiscard]] double total_rate(const L& law, std::span<const double> areas, std::span<const SurfaceLoad> loads) {
  if (areas.size() != loads.size())
    throw invalid_argument("total_rate: areas.size() = " + std::to_string(areas.size()) +
                           " must equal loads.size() = " + std::to_string(loads.size()));
  law.validate();
  double m = 0.0;
  for (std::size_t i = 0; i < areas.size(); ++i)
    m += require_non_negative("area [m^2]", areas[i]) * law.mass_flux(loads[i]);
  return m;
}

/// The law with its coefficient chosen so that its total rate over the elements equals
/// `target_rate` [kg/s] (eq. 26 calibrated to eq. 27, as the reference did). The laws with a
/// coefficient (PowerLaw, Viscous) are linear in it, so K = target / rate(K = 1) exactly.
template <Law L>
requires requires(const L l) {
  { l.coefficient } -> std::convertible_to<double>;
}
[[nodiscard]] L calibrate_coefficient(const L& law, std::span<const double> areas, std::span<const SurfaceLoad> loads,
                                      double target_rate) {
  require_positive("target_rate [kg/s]", target_rate);
  L unit = law;
  unit.coefficient = 1.0;
  const double per_unit = total_rate(unit, areas, loads);
  if (!(per_unit > 0.0))
    throw invalid_argument("calibrate_coefficient: no surface element is loaded above the erosion threshold (rate = " +
                           regolith::detail::format_value(per_unit) +
                           " kg/s per unit coefficient), so no coefficient gives " +
                           regolith::detail::format_value(target_rate) + " kg/s");
  L out = law;
  out.coefficient = target_rate / per_unit;
  return out;
}

}  // namespace regolith::erosion
