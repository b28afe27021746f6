// Everything regolith offers. Layers also have their own umbrella headers
// (regolith/core.hpp, regolith/io.hpp, regolith/gas.hpp, regolith/grain.hpp,
// regolith/coupling.hpp, regolith/layer.hpp, regolith/erosion.hpp, regolith/ejecta.hpp, regolith/scene.hpp).
#pragma once
#include "regolith/core.hpp"
#include "regolith/coupling.hpp"
#include "regolith/ejecta.hpp"
#include "regolith/erosion.hpp"
#include "regolith/gas.hpp"
#include "regolith/grain.hpp"
#include "regolith/io.hpp"
#include "regolith/layer.hpp"
#include "regolith/scene.hpp"
