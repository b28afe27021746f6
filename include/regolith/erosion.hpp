// Umbrella header of the erosion layer: viscous erosion laws and thresholds (eqs. 23-26, 28),
// the Apollo total-rate fit and its calibration (eq. 27), and the injector of eroded grains
// (Bajpai et al. 2024 section II E).
#pragma once
#include "regolith/core.hpp"
#include "regolith/erosion/apollo.hpp"
#include "regolith/erosion/injector.hpp"
#include "regolith/erosion/laws.hpp"
#include "regolith/erosion/surface_loads.hpp"
