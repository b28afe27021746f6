// Umbrella header of the scene layer: the plume-surface scene's stages (issue 15); so far the
// ballistic hand-off of departing grains to the ground and to a surface asset, and the grain
// diagnostics (crossings of the extraction cylinders, trajectories, heights, outflow).
#pragma once
#include "regolith/core.hpp"
#include "regolith/scene/grain_statistics.hpp"
#include "regolith/scene/hand_off.hpp"
