// The radial wall flow under the plume: the compressible laminar boundary layer marched along
// r from the stagnation point (or from a local-similarity start) under a given edge state
// u_e(r), p(r), T_e(r) (White, "Viscous Fluid Flow", 3rd ed., sections 4-6 and 7-6 for the
// implicit finite-difference march; Lees 1956 for the variables of station.hpp).
//   xi(r) = integral of g dr, g = rho_e mu_e u_e r^(2j): integrated exactly for a power law
//          g ~ r^n on each interval, (g_i r_i - g_(i-1) r_(i-1)) / (n + 1);
//   beta  = 2 xi m / (g r), m = d ln u_e / d ln r;  beta_T = 2 xi (d ln T_e / d ln r) / (g r),
// with the log-derivatives by central differences in ln r. Both are exact for the power-law
// edges u_e ~ r^m (the Falkner-Skan and Mangler family), so those flows stay self-similar.
// The start: at r = 0 a stagnation point (u_e(0) = 0, u_e ~ r near it, beta = 1 / (j + 1));
// at r > 0 local similarity, xi = g r / (n + 1), as if the edge's local power law held upstream.
// Pressure enters through rho_e = p / (R T_e); the pressure gradient in the layer is the edge's
// momentum balance dp/dr = -rho_e u_e du_e/dr. Separation (F'(0) -> 0) ends the march; its
// radius is extrapolated with Goldstein's tau_w^2 linear in r.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/layer/boundary_layer.hpp"

namespace regolith::layer {

/// The outer flow at the layer's edge, one entry per ring, radii strictly increasing.
struct EdgeState {
  std::vector<double> radius;       ///< r [m] (x for the planar geometry), >= 0
  std::vector<double> velocity;     ///< u_e [m/s], > 0 except u_e(0) = 0 at r = 0
  std::vector<double> pressure;     ///< p [Pa]
  std::vector<double> temperature;  ///< static T_e [K]
};

struct MarchSettings {
  double wall_temperature = 200.0;             ///< T_w [K], the ground's
  Geometry geometry = Geometry::axisymmetric;  ///< radial wall flow (j = 1) or planar (j = 0)
  Numerics numerics{};
  double transition_re_theta = 200.0;  ///< laminar while Re_theta is below this
  double continuum_knudsen = 0.05;     ///< continuum while lambda_w / delta99 is below this
  bool keep_profiles = true;           ///< store u, T, rho against y per ring
  void validate() const {
    require_positive("wall_temperature [K]", wall_temperature);
    require_positive("transition_re_theta", transition_re_theta);
    require_positive("continuum_knudsen", continuum_knudsen);
    numerics.validate();
  }
};

/// One ring of the marched layer.
struct Ring {
  double radius = 0.0, edge_velocity = 0.0, pressure = 0.0, edge_temperature = 0.0;
  double xi = 0.0;        ///< Lees' xi [kg^2 m^(2j-1) / s^2 ...]: integral of rho_e mu_e u_e r^(2j) dr
  double beta = 0.0;      ///< pressure-gradient parameter 2 xi d ln u_e / d xi
  double beta_t = 0.0;    ///< edge-temperature parameter 2 xi d ln T_e / d xi
  double eps = 0.0;       ///< u_e^2 / (c_p T_e)
  WallLoads loads;        ///< tau_w [Pa], q_w [W/m^2], thicknesses [m], Knudsen number
  double re_theta = 0.0;  ///< rho_e u_e theta_m / mu_e
  bool laminar = true;    ///< re_theta < transition_re_theta
  bool continuum = true;  ///< knudsen < continuum_knudsen
  int iterations = 0;     ///< Newton iterations of the station
  Profile profile;        ///< empty unless keep_profiles
};

struct WallLayer {
  std::vector<Ring> rings;  ///< the attached rings, in the order of the edge's radii
  bool separated = false;
  double separation_radius = std::numeric_limits<double>::quiet_NaN();  ///< [m], NaN if attached throughout
};

namespace detail {

// "edge <what>[i] <unit>", built with a stream out of line: g++ 12 raises a false
// -Wrestrict on inlined std::string concatenation (GCC bug 105329; core/errors.hpp).
[[gnu::noinline]] inline std::string edge_name(const char* what, std::size_t i, const char* unit) {
  std::ostringstream os;
  os << "edge " << what << '[' << i << "] " << unit;
  return os.str();
}

inline void validate_edge(const EdgeState& e) {
  const std::size_t n = e.radius.size();
  const auto count = static_cast<long long>(n);
  require_count("edge radius count", count, 2, 10000000);
  require_count("edge velocity count (one per radius)", static_cast<long long>(e.velocity.size()), count, count);
  require_count("edge pressure count (one per radius)", static_cast<long long>(e.pressure.size()), count, count);
  require_count("edge temperature count (one per radius)", static_cast<long long>(e.temperature.size()), count, count);
  for (std::size_t i = 0; i < n; ++i) {
    require_non_negative(edge_name("radius", i, "[m]"), e.radius[i]);
    if (i > 0)
      require_ordered(edge_name("radius", i - 1, "[m]"), e.radius[i - 1], edge_name("radius", i, "[m]"), e.radius[i]);
    if (e.radius[i] == 0.0) {
      require_in_range(edge_name("velocity", i, "at r = 0 [m/s] (a stagnation point)"), e.velocity[i], 0.0, 0.0);
    } else {
      require_positive(edge_name("velocity", i, "[m/s]"), e.velocity[i]);
    }
    require_positive(edge_name("pressure", i, "[Pa]"), e.pressure[i]);
    require_positive(edge_name("temperature", i, "[K]"), e.temperature[i]);
  }
}

// d ln v / d ln r at ring i (r_i > 0, v > 0 where r > 0): three-point central in ln r where
// both neighbours have r > 0, two-point at the ends; `alone` for a ring whose only neighbour
// is r = 0 (1 for u_e ~ r out of a stagnation point, 0 for T_e).
inline double log_slope(const std::vector<double>& r, const std::vector<double>& v, std::size_t i, double alone = 0.0) {
  const std::size_t n = r.size();
  const bool has_left = i > 0 && r[i - 1] > 0.0, has_right = i + 1 < n;
  const double x0 = std::log(r[i]), y0 = std::log(v[i]);
  if (has_left && has_right) {
    const double hm = x0 - std::log(r[i - 1]), hp = std::log(r[i + 1]) - x0;
    const double ym = std::log(v[i - 1]), yp = std::log(v[i + 1]);
    return (hm * hm * yp - hp * hp * ym + (hp * hp - hm * hm) * y0) / (hm * hp * (hm + hp));
  }
  if (has_right) return (std::log(v[i + 1]) - y0) / (std::log(r[i + 1]) - x0);
  if (has_left) return (y0 - std::log(v[i - 1])) / (x0 - std::log(r[i - 1]));
  return alone;
}

}  // namespace detail

/// Marches the layer along the edge's radii. Throws invalid_argument for bad input and
/// numerical_error when a station does not converge before the layer approaches separation.
[[nodiscard]] inline WallLayer march(const WallGas& gas, const EdgeState& edge, const MarchSettings& set = {}) {
  gas.validate();
  detail::validate_edge(edge);
  set.validate();
  const std::size_t n = edge.radius.size();
  const int jg = geometry_index(set.geometry);
  const auto eta = set.numerics.grid();
  const std::size_t m = eta.size();
  const auto& r = edge.radius;
  std::vector<double> rho(n), mu(n), g(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    rho[i] = gas.density(edge.pressure[i], edge.temperature[i]);
    mu[i] = gas.viscosity(edge.temperature[i]);
    g[i] = rho[i] * mu[i] * edge.velocity[i] * std::pow(r[i], 2 * jg);
  }
  // xi by exact power-law integration per interval.
  std::vector<double> xi(n, 0.0);
  if (r[0] > 0.0) {
    const double ng = detail::log_slope(r, g, 0);
    if (!(ng > -1.0))
      fail("edge at the first radius: rho_e mu_e u_e r^(2j) falls faster than 1/r (log slope " +
           regolith::detail::format_value(ng) + ", need > -1) and has no local-similarity start");
    xi[0] = g[0] * r[0] / (ng + 1.0);
  }
  for (std::size_t i = 1; i < n; ++i) {
    double inc = 0.0;
    if (r[i - 1] == 0.0) {
      inc = g[i] * r[i] / (2.0 * jg + 2.0);  // stagnation point: g ~ r^(2j+1)
    } else {
      const double lr = std::log(r[i] / r[i - 1]);
      const double ng = std::log(g[i] / g[i - 1]) / lr;
      inc = std::abs(ng + 1.0) < 1e-9 ? g[i - 1] * r[i - 1] * lr : (g[i] * r[i] - g[i - 1] * r[i - 1]) / (ng + 1.0);
    }
    xi[i] = xi[i - 1] + inc;
  }

  WallLayer out;
  out.rings.reserve(n);
  StationState x, x1, x2;  // current, one back, two back
  double max_shear = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Ring ring;
    ring.radius = r[i];
    ring.edge_velocity = edge.velocity[i];
    ring.pressure = edge.pressure[i];
    ring.edge_temperature = edge.temperature[i];
    ring.xi = xi[i];
    ring.eps = edge.velocity[i] * edge.velocity[i] / (gas.cp() * edge.temperature[i]);
    if (r[i] == 0.0) {
      ring.beta = 1.0 / (jg + 1.0);
    } else {
      ring.beta = 2.0 * xi[i] * detail::log_slope(r, edge.velocity, i, 1.0) / (g[i] * r[i]);
      ring.beta_t = 2.0 * xi[i] * detail::log_slope(r, edge.temperature, i) / (g[i] * r[i]);
    }
    StationCoefficients c;
    c.beta = ring.beta;
    c.beta_t = ring.beta_t;
    c.eps = ring.eps;
    c.omega = gas.omega;
    c.prandtl = gas.prandtl;
    c.theta_wall = set.wall_temperature / edge.temperature[i];
    if (i == 0) {
      x = initial_state(eta, c.theta_wall);
    } else {
      // BDF1 on the first step, BDF2 after it: 2 xi phi_xi = a0 phi + h_phi.
      const double h1 = xi[i] - xi[i - 1];
      double c0 = 1.0 / h1, c1 = -1.0 / h1, c2 = 0.0;
      if (i >= 2) {
        const double h2 = xi[i - 1] - xi[i - 2];
        c0 = (2.0 * h1 + h2) / (h1 * (h1 + h2));
        c1 = -(h1 + h2) / (h1 * h2);
        c2 = h1 / (h2 * (h1 + h2));
      }
      const double s = 2.0 * xi[i];
      c.a0 = s * c0;
      c.h_f.resize(m);
      c.h_F.resize(m);
      c.h_theta.resize(m);
      for (std::size_t k = 0; k < m; ++k) {
        c.h_f[k] = s * (c1 * x1.f[k] + (i >= 2 ? c2 * x2.f[k] : 0.0));
        c.h_F[k] = s * (c1 * x1.F[k] + (i >= 2 ? c2 * x2.F[k] : 0.0));
        c.h_theta[k] = s * (c1 * x1.theta[k] + (i >= 2 ? c2 * x2.theta[k] : 0.0));
      }
      x = x1;
    }
    bool failed = false;
    try {
      ring.iterations = solve_station(eta, c, x, set.numerics);
    } catch (const numerical_error&) {
      if (i == 0 || out.rings.back().loads.shear_parameter > 0.1 * max_shear) throw;
      failed = true;  // Newton fails at the Goldstein singularity: the layer separates here
    }
    const double fw = failed ? -1.0 : integrals(eta, x).shear;
    if (fw <= 0.0 && i == 0) fail_numerical("wall layer separated at its start (wall shear parameter F'(0))", 0, 0, fw);
    if (fw <= 0.0) {
      out.separated = true;
      const Ring& a = out.rings.back();
      double rs = r[i];
      if (out.rings.size() >= 2) {
        const Ring& b = out.rings[out.rings.size() - 2];
        const double ta = a.loads.shear * a.loads.shear, tb = b.loads.shear * b.loads.shear;
        if (tb > ta) rs = std::clamp(a.radius + ta * (a.radius - b.radius) / (tb - ta), a.radius, r[i]);
      }
      out.separation_radius = rs;
      break;
    }
    // L = sqrt(2 xi) / (rho_e u_e r^j); at the stagnation point its limit with A = u_e(r_1) / r_1.
    double length = 0.0, u_scale = edge.velocity[i];
    if (r[i] == 0.0) {
      const double a = edge.velocity[1] / r[1];
      length = std::sqrt(mu[i] / ((jg + 1.0) * rho[i] * a));
    } else {
      length = std::sqrt(2.0 * xi[i]) / (rho[i] * edge.velocity[i] * std::pow(r[i], jg));
    }
    Profile profile;
    detail::physical(eta, x, gas, length, u_scale, rho[i], edge.temperature[i], set.wall_temperature, edge.pressure[i],
                     ring.loads, profile);
    if (set.keep_profiles) ring.profile = std::move(profile);
    ring.re_theta = rho[i] * edge.velocity[i] * ring.loads.momentum_thickness / mu[i];
    ring.laminar = ring.re_theta < set.transition_re_theta;
    ring.continuum = ring.loads.knudsen < set.continuum_knudsen;
    max_shear = std::max(max_shear, ring.loads.shear_parameter);
    out.rings.push_back(std::move(ring));
    x2 = std::move(x1);
    x1 = x;
  }
  return out;
}

}  // namespace regolith::layer
