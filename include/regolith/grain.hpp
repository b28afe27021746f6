// Umbrella header of the grain (DEM) layer.
#pragma once
#include "regolith/core.hpp"
#include "regolith/grain/contact.hpp"
#include "regolith/grain/dem.hpp"
#include "regolith/grain/dem_forces.hpp"
#include "regolith/grain/forces.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/grain/integrator.hpp"
#include "regolith/grain/lanes.hpp"
#include "regolith/grain/material.hpp"
#include "regolith/grain/neighbor.hpp"
#include "regolith/grain/timestep.hpp"
#include "regolith/grain/wall.hpp"
