// Umbrella header of the coupling layer: free-molecular sphere drag and heat, the per-cell
// exchange, the coupling schemes and the coupled DSMC-DEM step, and the zero-dimensional
// two-phase relaxation reference.
#pragma once
#include "regolith/core.hpp"
#include "regolith/coupling/cell_exchange.hpp"
#include "regolith/coupling/cell_source.hpp"
#include "regolith/coupling/coupler.hpp"
#include "regolith/coupling/free_molecular.hpp"
#include "regolith/coupling/grain_phase.hpp"
#include "regolith/coupling/schemes.hpp"
#include "regolith/coupling/two_phase_relaxation.hpp"
