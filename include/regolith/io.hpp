// Umbrella header of the io layer.
#pragma once
#include "regolith/core.hpp"
#include "regolith/io/csv.hpp"
#include "regolith/io/plot.hpp"
#include "regolith/io/vtk.hpp"
#include "regolith/io/vtk_xml.hpp"
