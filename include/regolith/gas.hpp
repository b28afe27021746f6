// Umbrella header of the gas (DSMC) layer.
#pragma once
#include "regolith/core.hpp"
#include "regolith/gas/boundary.hpp"
#include "regolith/gas/collision.hpp"
#include "regolith/gas/dsmc.hpp"
#include "regolith/gas/grid.hpp"
#include "regolith/gas/internal.hpp"
#include "regolith/gas/ntc.hpp"
#include "regolith/gas/particles.hpp"
#include "regolith/gas/sampling.hpp"
#include "regolith/gas/species.hpp"
