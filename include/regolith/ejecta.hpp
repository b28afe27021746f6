// Umbrella header of the ejecta layer: lunar meteoroid ejecta (DeStefano 2022).
#pragma once
#include "regolith/core.hpp"
#include "regolith/ejecta/asset.hpp"
#include "regolith/ejecta/ballistics.hpp"
#include "regolith/ejecta/crater_scaling.hpp"
#include "regolith/ejecta/ejecta_distributions.hpp"
#include "regolith/ejecta/environment.hpp"
#include "regolith/ejecta/launch.hpp"
#include "regolith/ejecta/primary_flux.hpp"
#include "regolith/ejecta/regolith_properties.hpp"
#include "regolith/ejecta/selenography.hpp"
#include "regolith/ejecta/size_distribution.hpp"
