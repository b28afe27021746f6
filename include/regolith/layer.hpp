// Umbrella header of the layer layer: the continuum boundary layer on the ground under the
// plume. It sits between gas and erosion because it consumes what the gas layer produces (an
// edge state u_e(r), p(r), T_e(r) of the outer flow and gas::Species transport) and produces
// what erosion and the grains consume (wall shear, wall heat flux, near-wall profiles of u, T,
// rho). The DSMC cannot resolve this layer at the ground's mean free path (docs/accuracy-cost.md,
// "The wall jet"); a continuum boundary layer under the outer flow can (docs/wall-layer.md).
//   similarity.hpp   incompressible Falkner-Skan family (Blasius, Hiemenz, Homann)
//   wall_gas.hpp     the gas of the layer: VHS mu(T), Eucken Prandtl number, ideal gas
//   boundary_layer.hpp  compressible stagnation-point solution and the march along r
#pragma once
#include "regolith/core.hpp"
#include "regolith/layer/boundary_layer.hpp"
#include "regolith/layer/march.hpp"
#include "regolith/layer/similarity.hpp"
#include "regolith/layer/station.hpp"
#include "regolith/layer/wall_gas.hpp"
