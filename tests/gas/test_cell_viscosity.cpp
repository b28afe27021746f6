// The viscosity of a collision-dominated cell (why the plume's near-ground loads do
// not converge). Where a cell is set to its equilibrium every step (equilibrium_limit.hpp),
// each molecule starts its flight with the cell's mean velocity plus a thermal one. Momentum
// then crosses a face only by the molecules that fly over it, each carrying its home cell's
// mean velocity, and the gas's own viscosity (a property of collisions at the scale of lambda)
// no longer enters. For a linear profile u_j = u' x_j of cell means (cells h wide) and flights
// s = |v_x| dt, the y momentum a molecule carries over a face, per unit u', is
//   I(s) = h^2 K^2 / 2 + r h (K + 1/2),   s = K h + r, 0 <= r < h
// (the sum, over the cells the flight crosses, of their centres' distances from the face).
// Averaging over the Maxwellian of v_x gives the cell viscosity
//   mu_cell = (rho / dt) <I(|v_x| dt)>,
// which for short flights (|v_x| dt < h) is rho c_bar h / 4: h / (2 lambda) times the gas's
// mu ~ rho c_bar lambda / 2. The test runs plane Couette flow in cells 2000 mean free paths
// wide and compares the measured shear / gradient with this formula, integrated here
// numerically (Boost's Gauss-Kronrod over the pieces between multiples of h / dt), not with
// anything in the code under test.
#include <doctest/doctest.h>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <numbers>
#include <regolith/gas.hpp>
#include <vector>

#include "regolith_test.hpp"

using namespace regolith;
using namespace regolith::gas;
using regolith::test::covariance_of_means;
using regolith::test::mean;

namespace {
const double kb = constants::boltzmann;

// mu_cell for cells of width h, time step dt, gas of density rho and 1D thermal variance
// sigma2 = k T / m: (rho / dt) * 2 int_0^inf phi(v) I(v dt) dv.
double cell_viscosity(double rho, double sigma2, double h, double dt) {
  const double sigma = std::sqrt(sigma2);
  auto integrand = [&](double v) {
    const double s = v * dt, k = std::floor(s / h), r = s - k * h;
    const double phi = std::exp(-0.5 * v * v / sigma2) / std::sqrt(2.0 * std::numbers::pi * sigma2);
    return phi * (0.5 * h * h * k * k + r * h * (k + 0.5));
  };
  double sum = 0.0;
  const double piece = h / dt, top = 12.0 * sigma;  // I(s) has a kink at every multiple of h
  for (double a = 0.0; a < top; a += piece)
    sum += boost::math::quadrature::gauss_kronrod<double, 31>::integrate(integrand, a, std::min(a + piece, top));
  return rho / dt * 2.0 * sum;
}

struct CellCouette {
  double measured = 0, sigma = 0;  // wall shear / bulk gradient [Pa s] and its 1-sigma
  double predicted = 0;            // mu_cell at the bulk's state [Pa s]
  double short_flights = 0;        // rho c_bar h / 4 there: the short-flight limit alone [Pa s]
  double gas = 0;                  // the gas's own VHS viscosity there [Pa s]
  double t_min = 1e9, t_max = 0;
  std::uint32_t equilibrium_cells = 0;
};

// Argon between diffuse walls at 273 K moving at -+100 m/s along y, 12 cells of
// 2000 lambda, flights c_bar dt = flight * h.
CellCouette run(double flight, std::uint64_t seed) {
  const Mixture mix{{species("Ar"), 1.0}};
  const Species& ar = mix[0];
  const double n0 = 1e20, t0 = 273.0, u_wall = 100.0, m = ar.mass;
  const double lambda = vhs_mean_free_path(ar, n0, t0);
  const int nx = 12;
  const double h = 2000.0 * lambda, len = nx * h;
  const double c_bar = std::sqrt(8.0 * kb * t0 / (std::numbers::pi * m));
  const double dt = flight * h / c_bar;
  CartesianGrid3 grid(Vec3::Zero(), Vec3(len, 1.0, 1.0), {nx, 1, 1});
  Dsmc sim(grid, mix, Vhs(mix), NoInternal{}, DsmcSettings{dt, n0 * len / 7200.0, seed, 10.0},
           BoxWalls(grid, Diffuse{})
               .wall(0, Side::lower, t0, Vec3(0, -u_wall, 0))
               .wall(0, Side::upper, t0, Vec3(0, u_wall, 0)),
           BoxBoundary(grid.bounds(), {Face::open, Face::periodic, Face::periodic}));
  // Start on a linear profile with about the wall slip of the steady one (half a cell's
  // momentum exchange at each wall), so that a short settling suffices.
  for (int i = 0; i < nx; ++i) {
    const double f = (i + 0.5) / nx - 0.5;
    sim.load(GasState{.number_density = n0, .temperature = t0, .drift = Vec3(0, 2.0 * u_wall * f * nx / (nx + 1.0), 0)},
             Box{Vec3(i * h, 0, 0), Vec3((i + 1) * h, 1, 1)});
  }
  sim.reset_sigma_g_max(t0 + 40.0);
  // The profile relaxes on the diffusion time L^2 / (mu_cell / rho) ~ 4 nx^2 / flight steps.
  const int settle = static_cast<int>(4.0 * nx * nx / flight);
  sim.run(settle);
  CellCouette out;
  out.equilibrium_cells = static_cast<std::uint32_t>(sim.last_equilibrium_cells());
  std::vector<double> wall, grad, rho, sigma2;
  const int blocks = 24, block_steps = settle / 4;
  for (int b = 0; b < blocks; ++b) {
    sim.start_sampling(block_steps);
    sim.start_surface_sampling(block_steps);
    sim.run(block_steps);
    // The gradient of the cell means over the central cells (3 or more cells from a wall:
    // the longest flights that matter cross two cells).
    std::vector<double> x, u;
    double r = 0, s2 = 0;
    for (int i = 0; i < nx; ++i) {
      const CellFields f = sim.sampler().mean(static_cast<std::size_t>(i));
      if (i < 3 || i >= nx - 3) continue;
      out.t_min = std::min(out.t_min, f.t_tr), out.t_max = std::max(out.t_max, f.t_tr);
      x.push_back((i + 0.5) * h);
      u.push_back(f.velocity[1]);
      r += f.mass_density, s2 += kb * f.t_tr / m;
    }
    const double mx = mean(x), mu = mean(u);
    double sxy = 0, sxx = 0;
    for (std::size_t k = 0; k < x.size(); ++k) sxy += (x[k] - mx) * (u[k] - mu), sxx += (x[k] - mx) * (x[k] - mx);
    grad.push_back(sxy / sxx);
    rho.push_back(r / static_cast<double>(x.size()));
    sigma2.push_back(s2 / static_cast<double>(x.size()));
    const SurfaceSampler& ss = sim.surface_sampler();
    wall.push_back(0.5 * (ss.fields(0).shear_stress - ss.fields(1).shear_stress));
  }
  // mu = mean(shear) / mean(gradient), its sigma by first-order propagation of the block scatter.
  const double f = mean(wall), g = mean(grad);
  const double var = covariance_of_means(wall, wall) / (f * f) + covariance_of_means(grad, grad) / (g * g) -
                     2.0 * covariance_of_means(wall, grad) / (f * g);
  out.measured = std::abs(f / g);
  out.sigma = out.measured * std::sqrt(std::max(var, 0.0));
  out.predicted = cell_viscosity(mean(rho), mean(sigma2), h, dt);
  out.short_flights = mean(rho) * std::sqrt(8.0 * mean(sigma2) / std::numbers::pi) * h / 4.0;
  out.gas = vhs_viscosity(ar, mean(sigma2) * m / kb);
  return out;
}
}  // namespace

TEST_CASE("The quadrature of the cell viscosity has the short-flight limit rho c_bar h / 4") {
  // With every flight shorter than a cell (|v_x| dt << h) only the first piece of I(s) counts.
  const double rho = 1e-3, sigma2 = 5e4, h = 1.0, dt = 1e-7;
  const double c_bar = std::sqrt(8.0 * sigma2 / std::numbers::pi);
  CHECK(cell_viscosity(rho, sigma2, h, dt) == regolith::test::rel(rho * c_bar * h / 4.0, 1e-9));
}

TEST_CASE(
    "Plane Couette flow in equilibrium-limited cells 2000 lambda wide has the cell viscosity, not the gas's "
    "(short and cell-crossing flights)") {
  ScopedThreads threads(2);
  for (const double flight : {0.25, 1.0}) {
    const CellCouette r = run(flight, 16);
    MESSAGE("c_bar dt / h = " << flight << ": mu " << r.measured << " +- " << r.sigma << " Pa s, predicted "
                              << r.predicted << " (short flights alone: " << r.short_flights << "), "
                              << r.measured / r.gas << " times the gas's, bulk T " << r.t_min << "-" << r.t_max
                              << " K, equilibrium cells " << r.equilibrium_cells);
    CHECK(r.equilibrium_cells == 12u);  // every cell was set to its equilibrium, none collided
    // 3 sigma of the block scatter, plus 1 % for what the formula leaves out: the viscous
    // heating (the bulk's T varies by ~5 %, and mu_cell ~ T^-1/2 at uniform pressure, which the
    // mean state averages to second order) and the microcanonical rather than Maxwellian
    // thermal velocities of a 600-molecule cell.
    CHECK(std::abs(r.measured / r.predicted - 1.0) < 3.0 * r.sigma / r.predicted + 0.01);
    // The cell viscosity is ~h / (2 lambda) = 1000 times the gas's.
    CHECK(r.measured / r.gas > 500.0);
    // Flights of a cell's width: the molecules that cross two faces carry measurably more
    // momentum than the short-flight formula allows (it is rejected at > 5 sigma).
    if (flight >= 1.0) CHECK(std::abs(r.measured / r.short_flights - 1.0) > 5.0 * r.sigma / r.measured);
  }
}
