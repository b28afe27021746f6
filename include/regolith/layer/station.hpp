// One station of the compressible laminar boundary layer in Lees-Dorodnitsyn variables
// (Lees, "Laminar heat transfer over blunt-nosed bodies at hypersonic flight speeds", Jet
// Propulsion 26, 1956; White, "Viscous Fluid Flow", 3rd ed., section 7-5):
//   xi  = integral of rho_e mu_e u_e r^(2j) dx,   eta = u_e r^j / sqrt(2 xi) * integral of rho dy,
//   u = u_e F(xi, eta),  f' = F,  T = T_e theta,  rho_e / rho = theta (p uniform across),
//   C = rho mu / (rho_e mu_e) = theta^(omega - 1) (mu ~ T^omega), eps = u_e^2 / (c_p T_e),
//   beta = 2 xi d ln u_e / d xi,  beta_T = 2 xi d ln T_e / d xi,
// momentum  (C F')' + f F' + beta (theta - F^2)                       = 2 xi (F F_xi - F' f_xi)
// energy    (C theta' / Pr)' + f theta' - beta_T F theta
//             - beta eps theta F + eps C F'^2                           = 2 xi (F theta_xi - theta' f_xi)
// with j = 0 planar and 1 axisymmetric, f(0) = F(0) = 0, theta(0) = T_w / T_e, F = theta = 1 at
// eta_max. The energy equation is that of the static enthalpy with the pressure work
// u dp/dx = -rho_e u_e u_e' u (the edge's momentum balance) and the dissipation mu u_y^2.
// At a similarity station (the stagnation point, u_e ~ r^m) the right-hand sides vanish.
//
// Discretisation: second-order central differences on a stretched eta grid (conservative
// form for the diffusion terms), the trapezoidal rule for f' = F, and in xi the backward
// difference of the first step, BDF2 after it: fully implicit, as a parabolic march needs.
// Newton's method on all three unknowns at once; the Jacobian is exact (Eigen's forward-mode
// AutoDiff over each node's 3x3 stencil) and block tridiagonal, solved by block elimination.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <unsupported/Eigen/AutoDiff>

#include "regolith/core/errors.hpp"

namespace regolith::layer {

/// Resolution and convergence of the transformed-normal grid.
struct Numerics {
  int points = 201;          ///< grid nodes in eta, wall and edge included
  double eta_max = 8.0;      ///< outer edge of the grid in Lees-Dorodnitsyn eta
  double stretch = 2.0;      ///< eta_j = eta_max (e^(s j/N) - 1) / (e^s - 1); 0 for uniform
  double tolerance = 1e-10;  ///< Newton stops when the largest update is below this
  int max_iterations = 40;   ///< Newton iterations before a station counts as failed
  void validate() const {
    require_count("numerics points", points, 21, 100000);
    require_in_range("numerics eta_max", eta_max, 3.0, 40.0);
    require_in_range("numerics stretch", stretch, 0.0, 8.0);
    require_in_range("numerics tolerance", tolerance, 1e-14, 1e-3);
    require_count("numerics max_iterations", max_iterations, 1, 1000);
  }
  [[nodiscard]] std::vector<double> grid() const {
    validate();
    std::vector<double> eta(static_cast<std::size_t>(points));
    const double n = points - 1;
    for (int j = 0; j < points; ++j) {
      const double t = j / n;
      eta[static_cast<std::size_t>(j)] =
          stretch < 1e-9 ? eta_max * t : eta_max * std::expm1(stretch * t) / std::expm1(stretch);
    }
    return eta;
  }
};

/// The transformed profile at a station: f, F = u/u_e and theta = T/T_e on the eta grid.
struct StationState {
  std::vector<double> f, F, theta;
};

/// Coefficients of one station's equations. a0 and the history vectors hold the xi
/// derivative: 2 xi phi_xi = a0 phi + h_phi (all zero at a similarity station).
struct StationCoefficients {
  double beta = 0.0;                      ///< 2 xi d ln u_e / d xi
  double beta_t = 0.0;                    ///< 2 xi d ln T_e / d xi
  double eps = 0.0;                       ///< u_e^2 / (c_p T_e)
  double omega = 1.0;                     ///< viscosity index
  double prandtl = 0.72;                  ///< Prandtl number
  double theta_wall = 1.0;                ///< T_w / T_e
  double a0 = 0.0;                        ///< 2 xi times the BDF coefficient of the current station
  std::vector<double> h_f, h_F, h_theta;  ///< 2 xi times the BDF history terms (empty: zero)

  /// Throws invalid_argument naming the first bad coefficient (nodes: the eta grid's size).
  void validate(std::size_t nodes) const {
    require_finite("station beta", beta);
    require_finite("station beta_t", beta_t);
    require_non_negative("station eps", eps);
    require_in_range("station omega", omega, 0.0, 1.5);
    require_in_range("station prandtl", prandtl, 0.1, 10.0);
    require_positive("station theta_wall", theta_wall);
    require_non_negative("station a0", a0);
    for (const auto* h : {&h_f, &h_F, &h_theta}) {
      if (!h->empty())
        require_count("station history size (0 or the grid's)", static_cast<long long>(h->size()),
                      static_cast<long long>(nodes), static_cast<long long>(nodes));
      for (const double v : *h) require_finite("station history term", v);
    }
  }
};

/// Throws invalid_argument unless eta starts at 0, increases strictly and has >= 3 nodes.
inline void validate_grid(const std::vector<double>& eta) {
  require_count("eta grid size", static_cast<long long>(eta.size()), 3, 10000000);
  require_in_range("eta[0]", eta[0], 0.0, 0.0);
  for (std::size_t j = 1; j < eta.size(); ++j) require_ordered("eta[j-1]", eta[j - 1], "eta[j]", eta[j]);
}

/// Throws invalid_argument unless the state has one value per grid node and theta > 0.
inline void validate_state(const std::vector<double>& eta, const StationState& x) {
  const auto n = static_cast<long long>(eta.size());
  require_count("state f size", static_cast<long long>(x.f.size()), n, n);
  require_count("state F size", static_cast<long long>(x.F.size()), n, n);
  require_count("state theta size", static_cast<long long>(x.theta.size()), n, n);
  for (std::size_t j = 0; j < x.f.size(); ++j) {
    require_finite("state f", x.f[j]);
    require_finite("state F", x.F[j]);
    require_positive("state theta", x.theta[j]);
  }
}

namespace detail {

template <class T>
T chapman_rubesin(const T& theta, double omega) {
  using std::pow;
  return pow(theta, omega - 1.0);
}

// The three equations at interior node j over its stencil z = (f, F, theta) at j-1, j, j+1.
template <class T>
void interior_residual(const T* z, double hm, double hp, const StationCoefficients& c, double hf, double hF, double ht,
                       T* out) {
  const T &fm = z[0], &Fm = z[1], &tm = z[2], &f0 = z[3], &F0 = z[4], &t0 = z[5], &Fp_ = z[7], &tp = z[8];
  out[0] = f0 - fm - (F0 + Fm) * (0.5 * hm);
  const T cm = chapman_rubesin(tm, c.omega), c0 = chapman_rubesin(t0, c.omega), cp = chapman_rubesin(tp, c.omega);
  const T c_lo = 0.5 * (cm + c0), c_hi = 0.5 * (c0 + cp);
  const double w = 2.0 / (hm + hp), den = hm * hp * (hm + hp);
  const T dF = (hm * hm * Fp_ - hp * hp * Fm + (hp * hp - hm * hm) * F0) / den;
  const T dt = (hm * hm * tp - hp * hp * tm + (hp * hp - hm * hm) * t0) / den;
  const T diff_F = (c_hi * (Fp_ - F0) / hp - c_lo * (F0 - Fm) / hm) * w;
  const T diff_t = (c_hi * (tp - t0) / hp - c_lo * (t0 - tm) / hm) * (w / c.prandtl);
  const T f_xi = c.a0 * f0 + hf;  // 2 xi f_xi
  out[1] = diff_F + f0 * dF + c.beta * (t0 - F0 * F0) - (F0 * (c.a0 * F0 + hF) - dF * f_xi);
  out[2] = diff_t + f0 * dt - c.beta_t * F0 * t0 - c.beta * c.eps * t0 * F0 + c.eps * c0 * dF * dF -
           (F0 * (c.a0 * t0 + ht) - dt * f_xi);
}

inline double at(const std::vector<double>& v, std::size_t j) { return v.empty() ? 0.0 : v[j]; }

}  // namespace detail

/// Solves one station by Newton's method from the initial guess in x (overwritten with the
/// solution). Returns the iterations used; throws numerical_error when Newton does not
/// converge, or the profile leaves theta > 0.
inline int solve_station(const std::vector<double>& eta, const StationCoefficients& c, StationState& x,
                         const Numerics& num) {
  validate_grid(eta);
  c.validate(eta.size());
  validate_state(eta, x);
  num.validate();
  using Derivatives = Eigen::Matrix<double, 9, 1>;
  using AD = Eigen::AutoDiffScalar<Derivatives>;
  using Block = Eigen::Matrix3d;
  const std::size_t n = eta.size();
  std::vector<Block> A(n), B(n), C(n);
  std::vector<Eigen::Vector3d> d(n);
  std::vector<Eigen::PartialPivLU<Block>> lu(n);
  for (int it = 1; it <= num.max_iterations; ++it) {
    // Boundary rows: f(0) = 0, F(0) = 0, theta(0) = theta_w; at eta_max F = theta = 1.
    A[0].setZero();
    B[0].setIdentity();
    C[0].setZero();
    d[0] = -Eigen::Vector3d(x.f[0], x.F[0], x.theta[0] - c.theta_wall);
    for (std::size_t j = 1; j + 1 < n; ++j) {
      AD z[9];
      const double vals[9] = {x.f[j - 1], x.F[j - 1], x.theta[j - 1], x.f[j],        x.F[j],
                              x.theta[j], x.f[j + 1], x.F[j + 1],     x.theta[j + 1]};
      for (int k = 0; k < 9; ++k) z[k] = AD(vals[k], 9, k);
      AD r[3];
      detail::interior_residual(z, eta[j] - eta[j - 1], eta[j + 1] - eta[j], c, detail::at(c.h_f, j),
                                detail::at(c.h_F, j), detail::at(c.h_theta, j), r);
      for (int row = 0; row < 3; ++row) {
        const auto& g = r[row].derivatives();
        A[j].row(row) = g.segment<3>(0).transpose();
        B[j].row(row) = g.segment<3>(3).transpose();
        C[j].row(row) = g.segment<3>(6).transpose();
        d[j][row] = -r[row].value();
      }
    }
    const std::size_t e = n - 1;
    const double he = eta[e] - eta[e - 1];
    A[e] << -1.0, -0.5 * he, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
    B[e] << 1.0, -0.5 * he, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0;
    C[e].setZero();
    d[e] = -Eigen::Vector3d(x.f[e] - x.f[e - 1] - 0.5 * he * (x.F[e] + x.F[e - 1]), x.F[e] - 1.0, x.theta[e] - 1.0);
    // Block elimination (block Thomas algorithm), then back substitution.
    lu[0].compute(B[0]);
    for (std::size_t j = 1; j < n; ++j) {
      const Block m = A[j] * lu[j - 1].inverse();
      B[j] -= m * C[j - 1];
      d[j] -= m * d[j - 1];
      lu[j].compute(B[j]);
    }
    std::vector<Eigen::Vector3d> dx(n);
    dx[e] = lu[e].solve(d[e]);
    for (std::size_t j = e; j-- > 0;) dx[j] = lu[j].solve(d[j] - C[j] * dx[j + 1]);
    // Damping keeps theta positive: at most 80 % of the way to zero in one step.
    double lambda = 1.0, largest = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      if (!dx[j].allFinite())
        fail_numerical("wall-layer Newton update is not finite", it, static_cast<long long>(j), 0.0);
      if (dx[j][2] < 0.0) lambda = std::min(lambda, -0.8 * x.theta[j] / dx[j][2]);
      largest = std::max(largest, dx[j].cwiseAbs().maxCoeff());
    }
    for (std::size_t j = 0; j < n; ++j) {
      x.f[j] += lambda * dx[j][0];
      x.F[j] += lambda * dx[j][1];
      x.theta[j] += lambda * dx[j][2];
    }
    if (lambda == 1.0 && largest < num.tolerance) return it;
  }
  fail_numerical("wall-layer Newton iteration did not converge (iterations, node 0, tolerance)", num.max_iterations, 0,
                 num.tolerance);
}

/// A starting profile: F = 1 - exp(-eta) (1 + eta), theta between the wall and the edge like F.
[[nodiscard]] inline StationState initial_state(const std::vector<double>& eta, double theta_wall) {
  validate_grid(eta);
  require_positive("theta_wall", theta_wall);
  StationState x;
  const std::size_t n = eta.size();
  x.f.assign(n, 0.0);
  x.F.assign(n, 0.0);
  x.theta.assign(n, 1.0);
  for (std::size_t j = 0; j < n; ++j) {
    x.F[j] = 1.0 - std::exp(-eta[j]) * (1.0 + eta[j]);
    x.theta[j] = theta_wall + (1.0 - theta_wall) * x.F[j];
    if (j > 0) x.f[j] = x.f[j - 1] + 0.5 * (eta[j] - eta[j - 1]) * (x.F[j] + x.F[j - 1]);
  }
  return x;
}

/// Wall gradients and thickness integrals of a solved station (in eta).
struct StationIntegrals {
  double shear = 0.0;         ///< F'(0)
  double heat = 0.0;          ///< theta'(0)
  double displacement = 0.0;  ///< integral of (theta - F) d eta: delta* / L
  double momentum = 0.0;      ///< integral of F (1 - F) d eta: theta_m / L
};

[[nodiscard]] inline StationIntegrals integrals(const std::vector<double>& eta, const StationState& x) {
  validate_grid(eta);
  validate_state(eta, x);
  // Second-order one-sided wall derivatives on the first three nodes.
  const double h0 = eta[1] - eta[0], h1 = eta[2] - eta[1];
  auto wall = [&](const std::vector<double>& v) {
    return -(2.0 * h0 + h1) / (h0 * (h0 + h1)) * v[0] + (h0 + h1) / (h0 * h1) * v[1] - h0 / (h1 * (h0 + h1)) * v[2];
  };
  StationIntegrals s;
  s.shear = wall(x.F);
  s.heat = wall(x.theta);
  for (std::size_t j = 1; j < eta.size(); ++j) {
    const double h = eta[j] - eta[j - 1];
    s.displacement += 0.5 * h * ((x.theta[j] - x.F[j]) + (x.theta[j - 1] - x.F[j - 1]));
    s.momentum += 0.5 * h * (x.F[j] * (1.0 - x.F[j]) + x.F[j - 1] * (1.0 - x.F[j - 1]));
  }
  return s;
}

}  // namespace regolith::layer
