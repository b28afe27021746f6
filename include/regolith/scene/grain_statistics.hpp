// Grain-side diagnostics of the plume-surface scene (Bajpai et al. 2024, section III C-E),
// as observers of any grain::Grains store (so any Dem contact law):
//   * RadialCrossings: grains crossing the cylinders r = R about the plume axis (the vertical
//     extraction lines 15 m and 35 m from the nozzle centreline of sections III C and E, an
//     axisymmetric line being a cylinder): speed, radial and vertical speed, the angle of
//     movement atan(V_v / V_H) of Fig. 14(b) as atan2(v_x, v_r) (conclusion (1): 2-15 degrees at
//     15 m), temperature and size of each crossing, and the mass flux W m / T and momentum flux
//     W m v / T through each cylinder. Crossing statistics are FLUX-weighted (a grain counts once
//     per crossing), while the reference's line profiles are field averages over the grains
//     present (density-weighted): fast grains weigh more here, by their share of the flux;
//   * TrajectoryRecorder: the paths of chosen grains (Fig. 13) as VTK polylines in the meridian
//     plane (r, height) and in 3D;
//   * HeightProfile: the maximum height grains reach (section III C, Fig. 16: 2 m without
//     grain-grain contacts against > 4 m with them), overall, as a quantile of per-grain maxima,
//     and as an envelope against r;
//   * OutflowLedger: mass, momentum and kinetic energy of the grains leaving through each outlet
//     (grain::Departure), in totals and as rates over a time window.
// Frames: gas/axisymmetric.hpp's and scene/hand_off.hpp's: x is the plume axis measured as HEIGHT
// above the ground (the ground plane is x = ground, the gas flows toward -x), (y, z) span the
// ground plane, r = hypot(y, z), the radial velocity v_r = (y v_y + z v_z) / r and the vertical
// one v_x. A simulated grain is a parcel of W real grains (W, the weight, is a scene-wide
// constant): counts are given as simulated grains and as real grains (sum of W), masses and
// fluxes in real kg (W m), distributions weighted by W.
// Grains are followed by their persistent id (grains.hpp: 0, 1, 2, ... in insertion order, never
// reused), so sorting and removal between observations do no harm; like Grains' own id map, the
// One header per observer (scene/observers/), each with its writers; the weighted distributions
// are core/statistics.hpp's (Distribution, weighted_quantile_sorted, weighted_distribution, also
// reachable as scene::...).
#pragma once

#include "regolith/core/statistics.hpp"
#include "regolith/scene/observers/crossings.hpp"
#include "regolith/scene/observers/heights.hpp"
#include "regolith/scene/observers/observable.hpp"
#include "regolith/scene/observers/outflow.hpp"
#include "regolith/scene/observers/trajectories.hpp"

namespace regolith::scene {
using regolith::Distribution;
using regolith::weighted_distribution;
using regolith::weighted_quantile_sorted;
}  // namespace regolith::scene
