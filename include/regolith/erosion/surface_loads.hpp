// The gas loads an erosion law reads, per ground element, from the gas.
//
// Bajpai et al. 2024 section II E, eq. 28: the reference takes the dynamic pressure
// rho V^2 / 2 at 10 cm above the ground (above its macroscopic roughness) as the applied
// shear tau; eq. 25 needs the static pressure P at the surface and eq. 24 the gas speed u.
// loads_above() reads all three from any gas view (the sampler means of a live Dsmc, or a
// frozen GasField) at `height` along each element's normal, interpolated between cell
// centres (gas/probe.hpp); with_wall_shear() puts the sampled wall shear |tau| itself in
// place of the stand-in. GroundRings::from_elements turns the ground's surface elements
// (rings on an axisymmetric grid) into the injector's rings.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "regolith/core/constants.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/erosion/injector.hpp"
#include "regolith/erosion/laws.hpp"
#include "regolith/gas/gas_view.hpp"
#include "regolith/gas/probe.hpp"
#include "regolith/gas/surface_sampling.hpp"

namespace regolith::erosion {

/// The loads `height` [m] above each element's centre, along its normal into the gas:
/// shear = rho |U|^2 / 2 (eq. 28), static_pressure = n k T_tr, gas_speed = |U|. Empty cells
/// count as vacuum; an element whose probe point is outside the grid gets a zero load.
template <gas::LocatingGrid G, gas::GasView V>
[[nodiscard]] std::vector<SurfaceLoad> loads_above(const G& grid, const V& view,
                                                   std::span<const gas::SurfaceSampler::Element> elements,
                                                   double height = 0.10) {
  require_non_negative("height above the ground [m]", height);
  if (grid.cell_count() != view.cell_count())
    throw invalid_argument("loads_above: the grid has " + std::to_string(grid.cell_count()) +
                           " cells and the gas view " + std::to_string(view.cell_count()));
  const std::uint32_t nc = view.cell_count();
  std::vector<double> dynamic(nc), pressure(nc), speed(nc);
  for (std::uint32_t c = 0; c < nc; ++c) {
    const gas::CellState s = view.state(c);
    dynamic[c] = s.dynamic_pressure();
    pressure[c] = s.pressure();
    speed[c] = s.velocity.norm();
  }
  std::vector<SurfaceLoad> out(elements.size());
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const auto q = gas::probe_above(grid, std::span<const double>(dynamic), elements[i], height);
    if (!q) continue;
    out[i].shear = *q;
    out[i].static_pressure = *gas::probe_above(grid, std::span<const double>(pressure), elements[i], height);
    out[i].gas_speed = *gas::probe_above(grid, std::span<const double>(speed), elements[i], height);
  }
  return out;
}

/// The same loads with the shear replaced by the sampled wall shear |tau| of each element
/// (`element_ids[i]` is the sampler's index of loads[i]'s element).
[[nodiscard]] inline std::vector<SurfaceLoad> with_wall_shear(std::vector<SurfaceLoad> loads,
                                                              const gas::SurfaceSampler& sampler,
                                                              std::span<const std::uint32_t> element_ids) {
  if (element_ids.size() != loads.size())
    throw invalid_argument("with_wall_shear: element_ids.size() = " + std::to_string(element_ids.size()) +
                           " must equal loads.size() = " + std::to_string(loads.size()));
  for (std::size_t i = 0; i < loads.size(); ++i) {
    const gas::SurfaceFields f = sampler.fields(element_ids[i]);
    loads[i].shear = std::isfinite(f.shear_stress) ? std::abs(f.shear_stress) : 0.0;
  }
  return loads;
}

/// The injector's rings from flat ring elements of one ground plane (an axisymmetric grid's
/// end face, BoxWalls::surface_elements): consecutive rings, sorted by radius. Throws if
/// they are not rings of one plane normal to the axis, or leave gaps.
[[nodiscard]] inline GroundRings rings_from_elements(std::span<const gas::SurfaceSampler::Element> elements) {
  if (elements.empty()) throw invalid_argument("rings_from_elements: no elements");
  GroundRings g;
  g.ground = elements[0].centre[0];
  g.gas_side = elements[0].normal[0] > 0 ? 1.0 : -1.0;
  std::vector<std::pair<double, double>> spans;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const auto& e = elements[i];
    if (std::abs(std::abs(e.normal[0]) - 1.0) > 1e-12 || e.centre[0] != g.ground ||
        (e.normal[0] > 0 ? 1.0 : -1.0) != g.gas_side)
      throw invalid_argument("rings_from_elements: element " + std::to_string(i) +
                             " is not a ring of the ground plane x = " + regolith::detail::format_value(g.ground));
    spans.emplace_back(e.extent.lower[1], e.extent.upper[1]);
  }
  std::sort(spans.begin(), spans.end());
  g.edges.push_back(spans[0].first);
  for (std::size_t i = 0; i < spans.size(); ++i) {
    if (i > 0 && std::abs(spans[i].first - g.edges.back()) > 1e-12 * std::max(1.0, spans[i].first))
      throw invalid_argument("rings_from_elements: a gap or overlap between rings at r = " +
                             regolith::detail::format_value(spans[i].first) + " m");
    g.edges.push_back(spans[i].second);
  }
  g.validate();
  return g;
}

}  // namespace regolith::erosion
