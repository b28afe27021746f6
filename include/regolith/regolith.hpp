// Everything regolith offers. Layers also have their own umbrella headers
// (regolith/core.hpp, regolith/io.hpp, regolith/gas.hpp, ...).
#pragma once
#include "regolith/core.hpp"
#include "regolith/io.hpp"
#if __has_include("regolith/gas.hpp")
#include "regolith/gas.hpp"
#endif
#if __has_include("regolith/grain.hpp")
#include "regolith/grain.hpp"
#endif
#if __has_include("regolith/coupling.hpp")
#include "regolith/coupling.hpp"
#endif
#if __has_include("regolith/erosion.hpp")
#include "regolith/erosion.hpp"
#endif
#if __has_include("regolith/ejecta.hpp")
#include "regolith/ejecta.hpp"
#endif
#if __has_include("regolith/scene.hpp")
#include "regolith/scene.hpp"
#endif
