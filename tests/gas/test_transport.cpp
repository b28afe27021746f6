// Transport coefficients of the DSMC gas: plane Couette flow gives the VHS
// (Chapman-Enskog) viscosity and plane Fourier flow the VHS conductivity, in the
// near-continuum regime (Kn = 0.05), each within 3 %.
//
// Both flows are quasi-1D: diffuse walls normal to x, one cell across y and z (periodic
// there), argon VHS. The flux is the wall's (surface sampling: the momentum or energy the
// gas gives the walls is exactly what crosses any plane in a steady 1D flow); the gradient
// is fitted over the central 60 % (> 4 lambda from the walls, outside the Knudsen layers,
// so velocity slip and temperature jump do not enter). mu and k vary as T^omega with the
// viscous heating or the imposed temperature difference, so the fits use the variables in
// which the Navier-Stokes-Fourier profiles are exactly linear:
//   Couette: u against s = int (T_bar / T)^omega dx      -> tau = mu(T_bar) du/ds
//   Fourier: Theta = T_bar/(1+omega) [(T/T_bar)^(1+omega) - 1] against x -> q = -k(T_bar) dTheta/dx
// with T_bar the mean temperature of the fit region. Errors come from independent blocks
// (restarted sampling); see docs/gas-boundaries.md for the sigma budget, the autocorrelation
// check and the dx / dt convergence of the longer runs.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <regolith/gas.hpp>
#include <string>
#include <vector>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::covariance_of_means;
using regolith::test::mean;
using regolith::test::rel;

namespace {
const double kb = constants::boltzmann;

// Bird 1994 eq. 4.62 (first Chapman-Enskog approximation for VHS molecules), written out
// here from the species data so that it does not come from the code under test.
double chapman_enskog_viscosity(const Species& s, double t) {
  const double w = s.omega;
  return 15.0 * std::sqrt(std::numbers::pi * s.mass * kb * s.t_ref) /
         (2.0 * std::numbers::pi * (5.0 - 2.0 * w) * (7.0 - 2.0 * w) * s.diameter * s.diameter) *
         std::pow(t / s.t_ref, w);
}
// Eucken's relation for a monatomic gas (first approximation): k = (15/4) (k_B/m) mu.
double chapman_enskog_conductivity(const Species& s, double t) {
  return 15.0 / 4.0 * kb / s.mass * chapman_enskog_viscosity(s, t);
}

double least_squares_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double mx = mean(x), my = mean(y);
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxy / sxx;
}

struct SlabCase {
  bool couette = true;          // false: heat conduction
  double knudsen = 0.05;        // lambda(n0, T0) / L
  double wall_speed = 150.0;    // Couette: walls at -U (x = 0) and +U (x = L) along y [m/s]
  double t_lower = 273.0;       // [K]
  double t_upper = 273.0;       // [K]
  double cells_per_lambda = 4;  // dx = lambda / 4
  double dt_per_tau = 0.2;      // dt = 0.2 / nu(n0, T0)
  double molecules = 12000;
  int blocks = 30, block_steps = 700, settle_steps = 1500;
  std::uint64_t seed = 21;
  double fit_fraction = 0.6;
};

struct SlabResult {
  double ratio = 0, sigma = 0;            // coefficient (wall flux / fitted gradient) over Chapman-Enskog, its sd
  double bulk_ratio = 0, bulk_sigma = 0;  // the same with the time-centred bulk flux
  double wall_minus_bulk = 0, wall_minus_bulk_sigma = 0;  // relative to the wall flux
  double t_fit = 0;                                       // mean temperature of the fit region [K]
  double t_max = 0, t_min = 0;                            // over the whole slab [K]
  double lag1 = 0;                                        // lag-1 correlation of the block ratios
  double dx_per_lambda = 0, dt_per_tau = 0;               // at the fit region's state
};

// The estimate r = mean(flux) / mean(gradient) and its standard deviation from the block
// scatter (first-order propagation with the flux-gradient covariance).
std::pair<double, double> ratio_of_means(const std::vector<double>& flux, const std::vector<double>& grad) {
  const double f = mean(flux), g = mean(grad);
  const double var = covariance_of_means(flux, flux) / (f * f) + covariance_of_means(grad, grad) / (g * g) -
                     2.0 * covariance_of_means(flux, grad) / (f * g);
  return {f / g, f / g * std::sqrt(std::max(var, 0.0))};
}

SlabResult run_slab(const SlabCase& c) {
  const Mixture mix{{species("Ar"), 1.0}};
  const Species& ar = mix[0];
  const double w = ar.omega, m = ar.mass;
  const double n0 = 1e20, t0 = 0.5 * (c.t_lower + c.t_upper);
  const double lambda = vhs_mean_free_path(ar, n0, t0), nu = vhs_collision_frequency(ar, n0, t0);
  const double len = lambda / c.knudsen, side = 1.0;  // the periodic y, z extent does not enter
  const int nx = static_cast<int>(std::lround(len / lambda * c.cells_per_lambda));
  CartesianGrid3 grid(Vec3::Zero(), Vec3(len, side, side), {nx, 1, 1});
  const double u = c.couette ? c.wall_speed : 0.0;
  const double dt = c.dt_per_tau / nu;
  Dsmc sim(grid, mix, Vhs(mix), NoInternal{}, DsmcSettings{dt, n0 * len * side * side / c.molecules, c.seed},
           BoxWalls(grid, Diffuse{})
               .wall(0, Side::lower, c.t_lower, Vec3(0, -u, 0))
               .wall(0, Side::upper, c.t_upper, Vec3(0, u, 0)),
           BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
  // Start near the steady profile (slab by slab, constant pressure) so that a short settling suffices.
  const double h = len / nx;
  for (int i = 0; i < nx; ++i) {
    const double f = (i + 0.5) / nx - 0.5;
    const double t = t0 + 0.9 * f * (c.t_upper - c.t_lower);
    sim.load(GasState{.number_density = n0 * t0 / t, .temperature = t, .drift = Vec3(0, 1.8 * u * f, 0)},
             Box{Vec3(i * h, 0, 0), Vec3((i + 1) * h, side, side)});
  }
  sim.reset_sigma_g_max(std::max(c.t_lower, c.t_upper) + 40.0);
  sim.run(c.settle_steps);

  std::vector<double> wall, bulk, grad, t_fit, p_fit;
  SlabResult r;
  r.t_min = 1e9;
  for (int b = 0; b < c.blocks; ++b) {
    sim.start_sampling(c.block_steps);
    sim.start_surface_sampling(c.block_steps);
    sim.run(c.block_steps);
    const Sampler& s = sim.sampler();
    std::vector<double> x, y, t;
    double flux = 0, pressure = 0;
    for (int i = 0; i < nx; ++i) {
      const CellFields f = s.mean(static_cast<std::size_t>(i));
      if (b == c.blocks - 1) {
        r.t_max = std::max(r.t_max, f.t_tr);
        r.t_min = std::min(r.t_min, f.t_tr);
      }
      const double xc = (i + 0.5) * h;
      if (std::abs(xc / len - 0.5) >= 0.5 * c.fit_fraction) continue;
      x.push_back(xc);
      t.push_back(f.t_tr);
      y.push_back(c.couette ? f.velocity[1] : f.t_tr);
      // Momentum flux -p_xy (y momentum towards -x) or heat flux -q_x (towards -x).
      flux += c.couette ? -f.shear_stress[0] : -f.heat_flux[0];
      pressure += f.pressure;
    }
    flux /= static_cast<double>(x.size());
    pressure /= static_cast<double>(x.size());
    const double tm = mean(t);
    std::vector<double> xs(x.size()), ys(y.size());
    double acc = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      if (c.couette) {
        if (k > 0) acc += (x[k] - x[k - 1]) * 0.5 * (std::pow(tm / t[k], w) + std::pow(tm / t[k - 1], w));
        xs[k] = acc;
        ys[k] = y[k];
      } else {
        xs[k] = x[k];
        ys[k] = tm / (1.0 + w) * (std::pow(t[k] / tm, 1.0 + w) - 1.0);
      }
    }
    const double g = least_squares_slope(xs, ys);
    // Sampled moments are those just after the collisions of a step; over the following
    // free flight the streaming builds the flux up again at the rate p du/dx (stress) or
    // (5/2)(k_B/m) p dT/dx (heat flux), so the flux through a plane over the step is the
    // sampled one plus half a step of that build-up.
    const double build_up = c.couette ? pressure * g : 2.5 * kb / m * pressure * g;
    bulk.push_back(flux + 0.5 * dt * build_up);
    grad.push_back(g);
    t_fit.push_back(tm);
    p_fit.push_back(pressure);
    const SurfaceSampler& ss = sim.surface_sampler();
    wall.push_back(c.couette ? 0.5 * (ss.fields(0).shear_stress - ss.fields(1).shear_stress)
                             : 0.5 * (ss.fields(0).heat_flux - ss.fields(1).heat_flux));
  }
  r.t_fit = mean(t_fit);
  const double reference = c.couette ? chapman_enskog_viscosity(ar, r.t_fit) : chapman_enskog_conductivity(ar, r.t_fit);
  const auto [rw, sw] = ratio_of_means(wall, grad);
  const auto [rb, sb] = ratio_of_means(bulk, grad);
  r.ratio = rw / reference;
  r.sigma = sw / reference;
  r.bulk_ratio = rb / reference;
  r.bulk_sigma = sb / reference;
  std::vector<double> diff(wall.size()), block_ratio(wall.size());
  for (std::size_t k = 0; k < wall.size(); ++k) {
    diff[k] = (wall[k] - bulk[k]) / mean(wall);
    block_ratio[k] = wall[k] / grad[k];
  }
  r.wall_minus_bulk = mean(diff);
  r.wall_minus_bulk_sigma = std::sqrt(covariance_of_means(diff, diff));
  const double mr = mean(block_ratio);
  double c0 = 0, c1 = 0;
  for (std::size_t k = 0; k < block_ratio.size(); ++k) {
    c0 += (block_ratio[k] - mr) * (block_ratio[k] - mr);
    if (k > 0) c1 += (block_ratio[k] - mr) * (block_ratio[k - 1] - mr);
  }
  r.lag1 = c1 / c0;
  const double n_fit = mean(p_fit) / (kb * r.t_fit);
  r.dx_per_lambda = h / vhs_mean_free_path(ar, n_fit, r.t_fit);
  r.dt_per_tau = dt * vhs_collision_frequency(ar, n_fit, r.t_fit);
  return r;
}

void report(const std::string& what, const SlabResult& r) {
  MESSAGE(what << ": ratio " << r.ratio << " +- " << r.sigma << " (bulk " << r.bulk_ratio << " +- " << r.bulk_sigma
               << "), T_fit " << r.t_fit << " K, T " << r.t_min << "-" << r.t_max << " K, dx/lambda " << r.dx_per_lambda
               << ", dt nu " << r.dt_per_tau << ", lag-1 " << r.lag1);
}
}  // namespace

TEST_CASE(
    "Sampled shear stresses and heat flux are the peculiar-velocity moments sum m c_i c_j / V and "
    "sum (m c^2 / 2 + e_rot) c / V") {
  const Mixture mix(species("N2"));
  CartesianGrid3 grid(Vec3::Zero(), Vec3(1e-3, 1e-3, 1e-3), {2, 1, 1});
  const double n = 1e21, t = 300.0, weight = n * 1e-9 / 4000.0;
  Dsmc sim(grid, mix, Vhs(mix), LarsenBorgnakke(mix), DsmcSettings{1e-8, weight, 3},
           BoxBoundary::all(grid, Face::periodic));
  sim.load(GasState{.number_density = n, .temperature = t, .drift = Vec3(300, -200, 100)});
  // Shear and skew the distribution so that every moment is non-zero.
  ParticleStore& st = sim.store();
  const double m = mix[0].mass, vth = std::sqrt(kb * t / m);
  for (Index i = 0; i < st.size(); ++i) {
    double* v = st.velocity(i);
    const double cx = v[0] - 300.0;
    v[1] += 0.3 * cx;
    v[2] += 0.2 * (v[1] + 200.0) + 0.1 * cx;
    v[0] += 0.2 * (cx * cx / vth - vth);
    *st.rotational_energy(i) *= 1.0 + 0.5 * std::tanh(cx / vth);
  }
  for (std::uint32_t c = 0; c < sim.cell_count(); ++c) {
    const Index b = sim.cell_index().begin(c), e = sim.cell_index().end(c);
    Vec3 mom = Vec3::Zero();
    double mass = 0;
    for (Index i = b; i < e; ++i) {
      mom += m * st.velocity_vec(i);
      mass += m;
    }
    const Vec3 u = mom / mass;
    double pxy = 0, pxz = 0, pyz = 0;
    Vec3 q = Vec3::Zero();
    for (Index i = b; i < e; ++i) {
      const Vec3 cv = st.velocity_vec(i) - u;
      pxy += m * cv[0] * cv[1];
      pxz += m * cv[0] * cv[2];
      pyz += m * cv[1] * cv[2];
      q += (0.5 * m * cv.squaredNorm() + st.rotational_energy_of(i)) * cv;
    }
    const double scale = weight / grid.cell_volume(c);
    const CellFields f = sim.cell_fields(c);
    CHECK(f.shear_stress[0] == rel(pxy * scale, 1e-9));
    CHECK(f.shear_stress[1] == rel(pxz * scale, 1e-9));
    CHECK(f.shear_stress[2] == rel(pyz * scale, 1e-9));
    for (int d = 0; d < 3; ++d) CHECK(f.heat_flux[d] == rel(q[d] * scale, 1e-8));
  }
}

TEST_CASE("The wall shear from surface sampling is the momentum the gas gains from two moving walls") {
  // Both walls move at +200 m/s along y: the gas is dragged along, and its y momentum
  // grows by exactly the impulse the walls give (minus what the sampler books as shear).
  const Mixture mix{{species("Ar"), 1.0}};
  const double n = 1e20, t = 273.0;
  const double lambda = vhs_mean_free_path(mix[0], n, t), nu = vhs_collision_frequency(mix[0], n, t);
  const double len = 10 * lambda;
  CartesianGrid3 grid(Vec3::Zero(), Vec3(len, 1, 1), {20, 1, 1});
  Dsmc sim(grid, mix, Vhs(mix), NoInternal{}, DsmcSettings{0.2 / nu, n * len / 8000, 3},
           BoxWalls(grid, Diffuse{}).wall(0, Side::lower, t, Vec3(0, 200, 0)).wall(0, Side::upper, t, Vec3(0, 200, 0)),
           BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
  sim.load(GasState{.number_density = n, .temperature = t});
  const double p0 = sim.totals().momentum[1];
  sim.start_surface_sampling(100);
  sim.run(100);
  const double gained = sim.totals().momentum[1] - p0;
  const SurfaceSampler& ss = sim.surface_sampler();
  const double booked = -(ss.fields(0).shear_stress + ss.fields(1).shear_stress) * 1.0 /*area*/ * 100 *
                        sim.settings().time_step / sim.settings().weight;
  CHECK(gained > 0.0);
  CHECK(booked == rel(gained, 1e-9));
}

TEST_CASE("The VHS viscosity formula of the code is Bird's eq. 4.62 and his tabulated argon value") {
  const Species& ar = species("Ar");
  CHECK(vhs_viscosity(ar, 273.0) == rel(chapman_enskog_viscosity(ar, 273.0), 1e-12));
  CHECK(vhs_viscosity(ar, 400.0) == rel(chapman_enskog_viscosity(ar, 400.0), 1e-12));
  CHECK(chapman_enskog_viscosity(ar, 273.0) == rel(2.117e-5, 0.002));  // Bird 1994, Table A1
}

TEST_CASE("Plane Couette flow of argon at Kn = 0.05 gives the VHS Chapman-Enskog viscosity within 3 %") {
  ScopedThreads threads(2);
  SlabCase c;  // walls at 273 K moving at -150 and +150 m/s, L = 20 lambda, dx = lambda/4, dt = 0.2/nu
  const SlabResult r = run_slab(c);
  report("Couette", r);
  // Statistical sigma from 30 blocks of 700 steps (140 collision times, twice the 350
  // steps after which the block ratios of the long runs are already nearly uncorrelated):
  // measured 0.6-0.8 %, so 3 % is more than 3.5 sigma.
  REQUIRE(r.sigma < 0.01);
  CHECK(std::abs(r.lag1) < 0.4);
  CHECK(r.ratio == rel(1.0, 0.03));
  // The time-centred bulk stress (the new p_xy moment) carries the same momentum flux.
  CHECK(std::abs(r.wall_minus_bulk) < 4.0 * r.wall_minus_bulk_sigma);
  CHECK(r.bulk_ratio == rel(1.0, 0.03));
  // Viscous heating stays moderate: the gas is at most ~20 K above the walls.
  CHECK(r.t_max < 273.0 + 25.0);
}

TEST_CASE(
    "Heat conduction in argon between plates at 200 K and 400 K (Kn = 0.05) gives the VHS conductivity "
    "within 3 %") {
  ScopedThreads threads(2);
  SlabCase c;
  c.couette = false;
  c.t_lower = 200.0;
  c.t_upper = 400.0;
  const SlabResult r = run_slab(c);
  report("Fourier", r);
  REQUIRE(r.sigma < 0.01);
  CHECK(std::abs(r.lag1) < 0.4);
  CHECK(r.ratio == rel(1.0, 0.03));
  CHECK(std::abs(r.wall_minus_bulk) < 4.0 * r.wall_minus_bulk_sigma);
  CHECK(r.bulk_ratio == rel(1.0, 0.03));
}

// The longer runs behind the numbers in docs/gas-boundaries.md (about 20 minutes on two
// cores; skipped by default, run with: test_gas -tc="Longer runs*" --no-skip).
TEST_CASE(
    "Longer runs: mu and k stay within 3 % of Chapman-Enskog for dx <= lambda/2 and dt <= 0.2/nu, and "
    "rise with (dx/lambda)^2 as Alexander, Garcia and Alder predict" *
    doctest::skip()) {
  ScopedThreads threads(2);
  struct Variant {
    double cells_per_lambda, dt_per_tau;
  };
  for (const bool couette : {true, false}) {
    SlabResult coarse, reference;
    for (const Variant v : {Variant{4, 0.2}, Variant{8, 0.2}, Variant{4, 0.1}, Variant{2, 0.2}, Variant{1, 0.2}}) {
      SlabCase c;
      c.couette = couette;
      if (!couette) c.t_lower = 200.0, c.t_upper = 400.0;
      c.cells_per_lambda = v.cells_per_lambda;
      c.dt_per_tau = v.dt_per_tau;
      c.blocks = 100;
      c.block_steps = static_cast<int>(std::lround(700 * 0.2 / v.dt_per_tau));
      c.seed = 31;
      const SlabResult r = run_slab(c);
      report(std::string(couette ? "Couette" : "Fourier") + " dx = lambda/" + std::to_string(v.cells_per_lambda) +
                 ", dt nu = " + std::to_string(v.dt_per_tau),
             r);
      if (v.cells_per_lambda >= 2) CHECK(r.ratio == rel(1.0, 0.03));
      if (v.cells_per_lambda == 4 && v.dt_per_tau == 0.2) reference = r;
      if (v.cells_per_lambda == 1) coarse = r;
    }
    // Collision partners up to a cell apart add transport growing as (dx/lambda)^2:
    // Alexander, Garcia & Alder (1998) give 4/(15 pi) for mu and 32/(225 pi) for k of hard
    // spheres; the transfer scales with nu while the coefficient scales with mu/p, so for
    // VHS multiply by (nu mu/p)_HS / (nu mu/p)_VHS = 1.25 (5-2w)(7-2w)/30.
    const double w = species("Ar").omega;
    const double scale = 1.25 * (5.0 - 2.0 * w) * (7.0 - 2.0 * w) / 30.0;
    const double slope = (couette ? 4.0 / (15.0 * std::numbers::pi) : 32.0 / (225.0 * std::numbers::pi)) * scale;
    const double predicted =
        slope * (coarse.dx_per_lambda * coarse.dx_per_lambda - reference.dx_per_lambda * reference.dx_per_lambda);
    const double rise = coarse.ratio - reference.ratio;
    MESSAGE("rise from dx = lambda/4 to lambda: " << rise << ", predicted " << predicted);
    CHECK(std::abs(rise - predicted) < 4.0 * std::hypot(coarse.sigma, reference.sigma));
  }
  // Heat conduction with the smaller temperature difference of 250 K / 350 K (twice the noise).
  SlabCase c;
  c.couette = false;
  c.t_lower = 250.0;
  c.t_upper = 350.0;
  c.blocks = 200;
  c.seed = 32;
  const SlabResult r = run_slab(c);
  report("Fourier 250/350 K", r);
  CHECK(r.ratio == rel(1.0, 0.03));
}
