// Umbrella header of the layer layer: the continuum boundary layer on the ground under the
// plume. It is a layer of its own, between gas and erosion, because it consumes what the gas layer produces (an
// edge state u_e(r), p(r), T_e(r) of the outer flow and gas::Species transport) and produces
// what erosion and the grains consume (wall shear, wall heat flux, near-wall profiles of u, T,
// rho). The DSMC cannot resolve this layer at the ground's mean free path (docs/accuracy-cost.md,
// "The wall jet"); a continuum boundary layer under the outer flow can (docs/wall-layer.md).
// It is neither part of gas/ (no molecules, cells or sampling: a continuum solver with its
// own discretisation) nor of erosion/ (which takes loads from any source, this or the DSMC).
//   similarity.hpp      incompressible Falkner-Skan family (Blasius, Hiemenz, Homann)
//   wall_gas.hpp        the gas of the layer: VHS mu(T), Eucken Prandtl number, ideal gas
//   station.hpp         one station of the compressible layer: Newton on finite differences
//   boundary_layer.hpp  the compressible stagnation point, loads and profiles in physical y
//   march.hpp           the march along r under an edge state u_e(r), p(r), T_e(r)
#pragma once
#include "regolith/core.hpp"
#include "regolith/layer/boundary_layer.hpp"
#include "regolith/layer/march.hpp"
#include "regolith/layer/similarity.hpp"
#include "regolith/layer/station.hpp"
#include "regolith/layer/wall_gas.hpp"
