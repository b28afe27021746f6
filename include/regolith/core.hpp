// Umbrella header of the core layer.
#pragma once
#include "regolith/core/constants.hpp"
#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/hash.hpp"
#include "regolith/core/memory.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/core/progress.hpp"
#include "regolith/core/random.hpp"
#include "regolith/core/stage.hpp"
#include "regolith/core/statistics.hpp"
#include "regolith/core/table.hpp"
#include "regolith/version.hpp"
