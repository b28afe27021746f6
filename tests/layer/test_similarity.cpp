// The incompressible similarity solutions against their published wall curvatures f''(0)
// (White, "Viscous Fluid Flow", 3rd ed., Tables 4-1 and 4-3; Homann's value from the same
// family as tabulated in White section 3-8.2, 1.311938 in f''' + 2 f f'' + 1 - f'^2 = 0).
#include <doctest/doctest.h>

#include "regolith_test.hpp"

#include <cmath>
#include <regolith/layer.hpp>

using namespace regolith::layer;

TEST_CASE("Blasius f''(0) = 0.332057 (f''' + f f''/2 = 0), 0.469600 in f''' + f f'' = 0") {
  const auto b = blasius();
  CHECK(std::abs(b.wall_curvature - 0.332057) < 1e-5);
  // The other normalisation: eta' = eta / sqrt(2), f = sqrt(2) F, so F''(0) = 2^(3/2) f''(0) / 2.
  const auto b1 = falkner_skan(1.0, 0.0, 12.0);
  CHECK(std::abs(b1.wall_curvature - 0.469600) < 1e-5);
  CHECK(std::abs(b1.wall_curvature - std::sqrt(2.0) * b.wall_curvature) < 1e-8);
  // Blasius' displacement and momentum thicknesses: 1.7208 and 0.6641 sqrt(nu x / u_e).
  CHECK(std::abs(b.displacement - 1.7208) < 1e-4);
  CHECK(std::abs(b.momentum - 0.6641) < 1e-4);
  // Momentum integral at zero pressure gradient: d theta/dx = tau_w / (rho u_e^2), i.e.
  // theta_eta / 2 = f''(0) in these variables.
  CHECK(std::abs(b.momentum / 2.0 - b.wall_curvature) < 2e-5);
  // delta99 = 4.91 sqrt(nu x / u_e).
  CHECK(std::abs(b.eta99 - 4.91) < 0.01);
}

TEST_CASE("Hiemenz planar stagnation f''(0) = 1.232588; Homann axisymmetric f''(0) = 1.311938") {
  const auto h = hiemenz();
  CHECK(std::abs(h.wall_curvature - 1.232588) < 1e-5);
  CHECK(std::abs(h.displacement - 0.647900) < 1e-4);  // White eq. 3-119: delta* = 0.6479 sqrt(nu/A)
  const auto m = homann();
  CHECK(std::abs(m.wall_curvature - 1.311938) < 1e-5);
  CHECK(std::abs(m.displacement - 0.5689) < 2e-4);  // White section 3-8.2: 0.5689 sqrt(nu/A)
  // The wedge flow of beta = 0.5 (White Table 4-3): f''(0) = 0.927680 in f''' + f f'' + beta (1 - f'^2) = 0.
  CHECK(std::abs(falkner_skan(1.0, 0.5).wall_curvature - 0.927680) < 1e-5);
}

TEST_CASE("the shooting is insensitive to the outer boundary once it is far") {
  CHECK(std::abs(homann(8.0).wall_curvature - homann(16.0).wall_curvature) < 1e-8);
  CHECK(std::abs(blasius(12.0).wall_curvature - blasius(20.0).wall_curvature) < 1e-8);
}
