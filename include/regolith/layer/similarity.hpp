// Incompressible similarity solutions of the laminar boundary layer: the Falkner-Skan
// family f''' + a f f'' + b (1 - f'^2) = 0, f(0) = f'(0) = 0, f'(inf) = 1 (White, "Viscous
// Fluid Flow", 3rd ed. 2006, sections 4-3.3 and 4-3.4, eqs. 4-71 and 4-72):
//   Blasius (flat plate, zero pressure gradient):   a = 1/2, b = 0   (f''(0) = 0.332057)
//   Hiemenz (planar stagnation point, beta = 1):     a = 1,   b = 1   (f''(0) = 1.232588)
//   Homann (axisymmetric stagnation point):          a = 2,   b = 1   (f''(0) = 1.311938)
//   Falkner-Skan wedge flow of angle beta pi/2:      a = 1,   b = beta
// solved by shooting on s = f''(0): a Dormand-Prince 5(4) integration (Boost.Odeint, error
// controlled to 1e-12) from the wall to eta_max, and TOMS 748 (Boost.Math) on the residual
// f'(eta_max) - 1. Above the layer f' - 1 decays like a Gaussian in eta, so eta_max of
// 8-15 puts the truncation below 1e-9.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <boost/math/tools/toms748_solve.hpp>
#include <boost/numeric/odeint.hpp>

#include "regolith/core/errors.hpp"

namespace regolith::layer {

/// A solved similarity profile on the integration grid: eta, f, f' = u/u_e, f''.
struct SimilarityProfile {
  double a = 0.0;               ///< coefficient of f f''
  double b = 0.0;               ///< coefficient of (1 - f'^2), the pressure gradient
  double wall_curvature = 0.0;  ///< f''(0), the wall shear in similarity variables
  /// Integral of (1 - f') to eta_max: the displacement thickness in eta (the outer
  /// streamfunction is f = eta - displacement).
  double displacement = 0.0;
  double momentum = 0.0;  ///< integral of f' (1 - f'): the momentum thickness in eta
  double eta99 = 0.0;     ///< eta where f' first reaches 0.99
  std::vector<double> eta, f, fp, fpp;
};

namespace detail {

using SimilarityState = std::array<double, 3>;  // f, f', f''

// f'(eta_max) - 1 for a trial wall curvature s, integrated with error-controlled
// Dormand-Prince. A trial far from the root makes f' run away (upward for s too large,
// downward through 0 for s too small when b > 0); the integration stops there and returns
// the runaway's sign, which is all the bracketing root finder needs.
inline double similarity_residual(double a, double b, double s, double eta_max, std::vector<double>* eta_out = nullptr,
                                  std::vector<SimilarityState>* states_out = nullptr) {
  namespace odeint = boost::numeric::odeint;
  SimilarityState x{0.0, 0.0, s};
  auto rhs = [a, b](const SimilarityState& y, SimilarityState& dy, double /*eta*/) {
    dy[0] = y[1];
    dy[1] = y[2];
    dy[2] = -a * y[0] * y[2] - b * (1.0 - y[1] * y[1]);
  };
  auto stepper = odeint::make_dense_output(1e-13, 1e-13, odeint::runge_kutta_dopri5<SimilarityState>());
  const double d_eta = 0.01;
  const auto steps = static_cast<std::int64_t>(std::ceil(eta_max / d_eta));
  stepper.initialize(x, 0.0, d_eta);
  if (eta_out) {
    eta_out->assign(1, 0.0);
    states_out->assign(1, x);
  }
  for (std::int64_t k = 1; k <= steps; ++k) {
    const double eta = std::min(eta_max, static_cast<double>(k) * d_eta);
    while (stepper.current_time() < eta) stepper.do_step(rhs);
    stepper.calc_state(eta, x);
    if (!std::isfinite(x[1]) || x[1] > 3.0 || x[1] < -1.0) return x[1] > 1.0 ? 1.0 : -1.0;
    if (eta_out) {
      eta_out->push_back(eta);
      states_out->push_back(x);
    }
  }
  return x[1] - 1.0;
}

}  // namespace detail

/// Solves f''' + a f f'' + b (1 - f'^2) = 0 with f(0) = f'(0) = 0, f'(eta_max) = 1 by
/// shooting on f''(0). a > 0; b in [0, 2] (attached, favourable or zero pressure
/// gradient: the root is then unique in the bracket searched); eta_max in [4, 40].
inline SimilarityProfile falkner_skan(double a, double b, double eta_max = 12.0) {
  require_in_range("similarity coefficient a", a, 1e-3, 10.0);
  require_in_range("similarity coefficient b (pressure gradient)", b, 0.0, 2.0);
  require_in_range("eta_max", eta_max, 4.0, 40.0);
  auto residual = [&](double s) { return detail::similarity_residual(a, b, s, eta_max); };
  // Bracket: the residual rises with s. Expand the bracket geometrically until it changes sign.
  double lo = 0.05, hi = 0.5;
  double r_lo = residual(lo), r_hi = residual(hi);
  for (int k = 0; k < 40 && r_lo > 0.0; ++k) {
    hi = lo;
    r_hi = r_lo;
    lo *= 0.5;
    r_lo = residual(lo);
  }
  for (int k = 0; k < 40 && r_hi < 0.0; ++k) {
    lo = hi;
    r_lo = r_hi;
    hi *= 2.0;
    r_hi = residual(hi);
  }
  if (!(r_lo <= 0.0 && r_hi >= 0.0)) fail_numerical("similarity shooting found no bracket for f''(0)", 0, 0, hi);
  std::uintmax_t iterations = 200;
  const auto root = boost::math::tools::toms748_solve(residual, lo, hi, r_lo, r_hi,
                                                      boost::math::tools::eps_tolerance<double>(48), iterations);
  if (iterations >= 200) fail_numerical("similarity shooting did not converge on f''(0)", 0, 0, root.first);
  SimilarityProfile p;
  p.a = a;
  p.b = b;
  p.wall_curvature = 0.5 * (root.first + root.second);
  std::vector<detail::SimilarityState> states;
  detail::similarity_residual(a, b, p.wall_curvature, eta_max, &p.eta, &states);
  if (p.eta.size() < 2 || p.eta.back() < eta_max)
    fail_numerical("similarity profile left its bounds at the root", 0, 0, p.wall_curvature);
  p.f.resize(states.size());
  p.fp.resize(states.size());
  p.fpp.resize(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    p.f[i] = states[i][0];
    p.fp[i] = states[i][1];
    p.fpp[i] = states[i][2];
  }
  // Integrals by the trapezoidal rule on the 0.01 grid (error ~1e-6 of the integral).
  for (std::size_t i = 1; i < p.eta.size(); ++i) {
    const double h = p.eta[i] - p.eta[i - 1];
    p.displacement += 0.5 * h * ((1.0 - p.fp[i]) + (1.0 - p.fp[i - 1]));
    p.momentum += 0.5 * h * (p.fp[i] * (1.0 - p.fp[i]) + p.fp[i - 1] * (1.0 - p.fp[i - 1]));
    if (p.eta99 == 0.0 && p.fp[i] >= 0.99) {
      const double t = (0.99 - p.fp[i - 1]) / (p.fp[i] - p.fp[i - 1]);
      p.eta99 = p.eta[i - 1] + t * h;
    }
  }
  return p;
}

/// Blasius, f''' + f f''/2 = 0 (eta = y sqrt(u_e / (nu x))): f''(0) = 0.332057.
inline SimilarityProfile blasius(double eta_max = 15.0) { return falkner_skan(0.5, 0.0, eta_max); }
/// Hiemenz planar stagnation flow u_e = A x, f''' + f f'' + 1 - f'^2 = 0 (eta = y sqrt(A / nu)).
inline SimilarityProfile hiemenz(double eta_max = 10.0) { return falkner_skan(1.0, 1.0, eta_max); }
/// Homann axisymmetric stagnation flow u_e = A r, f''' + 2 f f'' + 1 - f'^2 = 0
/// (eta = y sqrt(A / nu), radial velocity A r f').
inline SimilarityProfile homann(double eta_max = 10.0) { return falkner_skan(2.0, 1.0, eta_max); }

}  // namespace regolith::layer
