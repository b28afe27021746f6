// Bad input to coupling/: every case asserts regolith::invalid_argument (or numerical_error
// for a state the gas cannot supply) and that the message names the parameter.
#include <doctest/doctest.h>

#include "bad_input.hpp"

#include <cmath>
#include <limits>
#include <regolith/coupling/cell_exchange.hpp>
#include <regolith/coupling/free_molecular.hpp>
#include <regolith/coupling/two_phase_relaxation.hpp>
#include <vector>

using namespace regolith;
using namespace regolith::coupling;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// N2 at 300 K, 1e20 m^-3, 500 m/s along x; a 100 um grain at 200 K at rest.
LocalGas gas() { return {1e20, 300.0, 4.652e-26, Vec3(500, 0, 0), 2.0}; }
SphereState grain() { return {50e-6, Vec3::Zero(), 200.0}; }
TwoPhaseCell cell() { return {8e21, 4.652e-26, 2.0, 1e10, 0.5e-6, 9.95e-16, 840.0}; }
TwoPhaseState initial() { return {0.0, Vec3(2000, 0, 0), 1000.0, Vec3(500, 500, 0), 200.0}; }
}  // namespace

TEST_CASE("speed-ratio functions refuse S < 0, NaN and inf: the speed ratio is a magnitude (no extension)") {
  CHECK_THROWS_NAMING(recovery_factor(-0.5), invalid_argument, "speed_ratio = -0.5 (valid range: >= 0, finite)");
  CHECK_THROWS_NAMING(recovery_factor(kNaN), invalid_argument, "speed_ratio = nan");
  CHECK_THROWS_NAMING(recovery_factor(kInf), invalid_argument, "speed_ratio = inf");
  CHECK_THROWS_NAMING(reduced_drag_coefficient(-1.0), invalid_argument, "speed_ratio");
  CHECK_THROWS_NAMING(reduced_drag_coefficient(1.0, -1.0), invalid_argument, "wall_to_gas_temperature");
  CHECK_THROWS_NAMING(reduced_drag_coefficient(1.0, 1.0, 1.5), invalid_argument, "accommodation = 1.5");
  CHECK_THROWS_NAMING(reduced_stanton_number(-2.0), invalid_argument, "speed_ratio");
  CHECK_THROWS_NAMING(drag_coefficient(0.0), invalid_argument, "speed_ratio");
  CHECK_THROWS_NAMING(stanton_number(-1.0), invalid_argument, "speed_ratio");
  CHECK_THROWS_NAMING(speed_ratio(-1.0, 300.0, 4.6e-26), invalid_argument, "relative_speed");
  CHECK_THROWS_NAMING(speed_ratio(1.0, 0.0, 4.6e-26), invalid_argument, "temperature");
  CHECK_THROWS_NAMING(recovery_temperature(0.0, 1.0, 2.0), invalid_argument, "gas_temperature");
  CHECK_THROWS_NAMING(recovery_temperature(300.0, -1.0, 2.0), invalid_argument, "speed_ratio");
  CHECK_THROWS_NAMING(recovery_temperature(300.0, 1.0, -2.0), invalid_argument, "internal_dof");
  // The series branch and the closed form still agree at the switch (unchanged values).
  CHECK(recovery_factor(0.0) == doctest::Approx(8.0 / 3.0).epsilon(1e-15));
}

TEST_CASE("tabulated coefficients refuse S < 0 and NaN instead of clamping to S = 0") {
  const TabulatedSphere t(5.0, 201);
  CHECK_THROWS_NAMING(t.reduced_drag_body(-0.1), invalid_argument, "speed_ratio = -0.1");
  CHECK_THROWS_NAMING(t.reduced_stanton(kNaN), invalid_argument, "speed_ratio = nan");
  CHECK_THROWS_NAMING(t.recovery_factor(-1.0), invalid_argument, "speed_ratio");
  CHECK_THROWS_NAMING(TabulatedSphere(0.0), invalid_argument, "max_speed_ratio");
  CHECK_THROWS_NAMING(TabulatedSphere(5.0, 1), invalid_argument, "n");
}

TEST_CASE("sphere_exchange refuses a negative radius or density, a gas at 0 K and non-finite velocities") {
  const FreeMolecularSphere c;
  auto g = gas();
  auto p = grain();
  CHECK_NOTHROW(sphere_exchange(c, g, p));
  p.radius = -1e-6;
  CHECK_THROWS_NAMING(sphere_exchange(c, g, p), invalid_argument, "grain.radius [m] = -1e-6");
  p = grain();
  p.temperature = -1.0;
  CHECK_THROWS_NAMING(sphere_exchange(c, g, p), invalid_argument, "grain.temperature");
  p = grain();
  p.velocity = Vec3(0, kNaN, 0);
  CHECK_THROWS_NAMING(sphere_exchange(c, g, p), invalid_argument, "grain.velocity [m/s][1] = nan");
  p = grain();
  g.number_density = -1e20;
  CHECK_THROWS_NAMING(sphere_exchange(c, g, p), invalid_argument, "gas.number_density");
  g = gas();
  g.temperature = 0.0;
  CHECK_THROWS_NAMING(sphere_exchange(c, g, p), invalid_argument, "gas.temperature [K] = 0");
  g = gas();
  g.molecular_mass = 0.0;
  CHECK_THROWS_NAMING(sphere_exchange(c, g, p), invalid_argument, "gas.molecular_mass");
  g = gas();
  g.internal_dof = -1.0;
  CHECK_THROWS_NAMING(sphere_exchange(c, g, p), invalid_argument, "gas.internal_dof");
  g = gas();
  g.velocity = Vec3(kInf, 0, 0);
  CHECK_THROWS_NAMING(sphere_exchange(c, g, p), invalid_argument, "gas.velocity [m/s][0] = inf");
  g = gas();
  CHECK_THROWS_NAMING(sphere_exchange(c, g, p, 1.2), invalid_argument, "accommodation = 1.2");
  g.temperature = -5.0;
  CHECK_THROWS_NAMING(sphere_heat_rate_direct(g, p), invalid_argument, "gas.temperature");
  g = gas();
  p.radius = -1.0;
  CHECK_THROWS_NAMING(sphere_heat_rate_direct(g, p), invalid_argument, "grain.radius");
}

TEST_CASE("apply_cell_exchange refuses a zero weight or mass and non-finite exchanges") {
  Array3X v(3, 4);
  v << 1, -1, 2, -2, 0, 1, -1, 0, 3, 0, 0, -3;
  CHECK_THROWS_NAMING(apply_cell_exchange(v, 4.6e-26, 0.0, Vec3::Zero(), 0.0), invalid_argument, "weight");
  CHECK_THROWS_NAMING(apply_cell_exchange(v, 0.0, 1e10, Vec3::Zero(), 0.0), invalid_argument, "molecular mass");
  CHECK_THROWS_NAMING(apply_cell_exchange(v, 4.6e-26, 1e10, Vec3(kNaN, 0, 0), 0.0), invalid_argument,
                      "impulse [N s][0] = nan");
  CHECK_THROWS_NAMING(apply_cell_exchange(v, 4.6e-26, 1e10, Vec3::Zero(), kInf), invalid_argument, "thermal_energy");
  // A heat demand beyond the cell's thermal energy is a numerical breakdown, not bad input.
  CHECK_THROWS_NAMING(apply_cell_exchange(v, 4.6e-26, 1.0, Vec3::Zero(), -1.0), numerical_error, "phi^2 < 0");
  Array3X empty(3, 0);
  CHECK_THROWS_NAMING(apply_cell_exchange(empty, 4.6e-26, 1.0, Vec3(1e-20, 0, 0), 0.0), numerical_error,
                      "empty gas cell");
}

TEST_CASE("relax_two_phase refuses bad cells, states and output times") {
  auto c = cell();
  c.grain_radius = -1e-6;
  CHECK_THROWS_NAMING(relax_two_phase(c, initial(), {1e-3}), invalid_argument, "grain_radius");
  c = cell();
  c.gas_number_density = 0.0;
  CHECK_THROWS_NAMING(relax_two_phase(c, initial(), {1e-3}), invalid_argument, "gas_number_density");
  c = cell();
  c.accommodation = 2.0;
  CHECK_THROWS_NAMING(relax_two_phase(c, initial(), {1e-3}), invalid_argument, "accommodation");
  auto s = initial();
  s.gas_temperature = 0.0;
  CHECK_THROWS_NAMING(relax_two_phase(cell(), s, {1e-3}), invalid_argument, "initial.gas_temperature");
  s = initial();
  s.grain_velocity = Vec3(0, 0, kNaN);
  CHECK_THROWS_NAMING(relax_two_phase(cell(), s, {1e-3}), invalid_argument, "initial.grain_velocity [m/s][2]");
  CHECK_THROWS_NAMING(relax_two_phase(cell(), initial(), {2e-3, 1e-3}), invalid_argument, "output_times must increase");
  CHECK_THROWS_NAMING(relax_two_phase(cell(), initial(), {-1e-3, 1e-3}), invalid_argument,
                      "output_times[0] [s] = -0.001 (valid range: >= initial.time = 0)");
  CHECK_THROWS_NAMING(relax_two_phase(cell(), initial(), {kNaN}), invalid_argument, "output_times");
  CHECK_THROWS_NAMING(relax_two_phase(cell(), initial(), {1e-3}, 0.0), invalid_argument, "tolerance");
}

TEST_CASE("absurdly large speed ratios give the exact asymptotes, not inf/inf = NaN") {
  // Beyond S = 1e50 the closed forms overflow s^4; their limits 2S + 2/S, S/8 + 1/(16 S) and
  // 2 + 1/S^2 are exact to double precision there.
  CHECK(reduced_drag_coefficient(1e200, 0.0, 0.0) == doctest::Approx(2e200).epsilon(1e-15));
  CHECK(reduced_stanton_number(1e200) == doctest::Approx(0.125e200).epsilon(1e-15));
  CHECK(recovery_factor(1e200) == 2.0);
  // Continuity across the switch: the closed form at 1e49 and the asymptote agree.
  CHECK(reduced_drag_coefficient(1e49, 0.0, 0.0) / 1e49 == doctest::Approx(2.0).epsilon(1e-15));
  CHECK(recovery_factor(1e49) == doctest::Approx(2.0).epsilon(1e-15));
}

TEST_CASE("heat_capacity_ratio refuses negative and non-finite internal degrees of freedom") {
  // gamma = (5 + zeta)/(3 + zeta): zeta = -3 would divide by zero, -4 give gamma = -1.
  CHECK_THROWS_NAMING(heat_capacity_ratio(-3.0), invalid_argument, "internal_dof = -3");
  CHECK_THROWS_NAMING(heat_capacity_ratio(-0.5), invalid_argument, "internal_dof = -0.5");
  CHECK_THROWS_NAMING(heat_capacity_ratio(kNaN), invalid_argument, "internal_dof = nan");
  CHECK_THROWS_NAMING(heat_capacity_ratio(kInf), invalid_argument, "internal_dof = inf");
  // Still a constant expression for valid input: monatomic 5/3, diatomic with rotation 7/5.
  static_assert(heat_capacity_ratio(2.0) == 7.0 / 5.0);
  CHECK(heat_capacity_ratio(0.0) == 5.0 / 3.0);
  CHECK_THROWS_NAMING(recovery_temperature(300.0, 1.0, -3.0), invalid_argument, "internal_dof = -3");
}
