// Umbrella header of the scene layer: the staged plume-surface scene (stages 2-5,
// erosion, the coupled grains), the grain statistics it is observed with (crossings,
// trajectories, heights, outflow) and the ballistic hand-off of departing grains to the
// ground and to a surface asset.
#pragma once
#include "regolith/core.hpp"
#include "regolith/scene/checkpoint.hpp"
#include "regolith/scene/grain_statistics.hpp"
#include "regolith/scene/hand_off.hpp"
#include "regolith/scene/outputs.hpp"
#include "regolith/scene/plume_case.hpp"
#include "regolith/scene/plume_surface.hpp"
#include "regolith/scene/stages.hpp"
