// Boundaries of the DSMC box (Bajpai et al. 2024, section II A; Bird 1994,
// section 11.2): periodic and specular faces. A boundary is a policy satisfying Boundary;
// the stepper applies each one to every molecule right after its move (fused with the
// move so the particle arrays are streamed once). Three kinds of boundary policy:
//   - a position boundary, after_move(x, v) -> bool (periodic and specular faces here);
//   - a molecule boundary, apply(MoveContext&) -> bool, which also sees the molecule's
//     mass, internal energy, flight time and a random stream keyed by (seed, step,
//     molecule), and records wall hits and exits into the thread's event log
//     (open_boundaries.hpp: walls with a WallModel, vacuum outflow);
//   - a source, emit(dt, weight, rng, add), that adds molecules each step (DiskInflow).
#pragma once

#include <array>
#include <cmath>
#include <concepts>

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"
#include "regolith/gas/grid.hpp"
#include "regolith/gas/inflow.hpp"
#include "regolith/gas/surface_sampling.hpp"

namespace regolith::gas {

/// A molecule that left the domain through a boundary face (for mass and energy balances).
struct ExitEvent {
  std::uint64_t molecule;  ///< index in the store: orders the events deterministically
  int face;                ///< face id of the boundary (2 axis + side)
  double mass;             ///< [kg]
  double energy;           ///< translational + rotational [J]
  double weight = 1.0;     ///< relative weight w of the molecule (radial weighting)
};

/// What one thread records during a move; merged in molecule order after it.
struct BoundaryEvents {
  HitLog hits;
  std::vector<ExitEvent> exits;
  std::vector<std::pair<std::uint64_t, int>> clones;  ///< (molecule, extra copies) of radial weighting
  std::uint64_t weighting_removals = 0;
  void clear() noexcept {
    hits.clear();
    exits.clear();
    clones.clear();
    weighting_removals = 0;
  }
};

/// One moved molecule as a molecule boundary sees it. x and v are the store's arrays
/// (in the (x, r) plane for an axisymmetric grid, where the flight was a straight 3D line
/// rotated back into the plane).
struct MoveContext {
  double* x;
  double* v;
  double* rotational_energy;  ///< nullptr when the store holds none
  double mass;                ///< [kg]
  double rotational_dof;      ///< zeta_rot of the species
  double flight_time;         ///< time the molecule flew this step [s]
  std::uint64_t molecule;     ///< store index (before the sort)
  std::uint64_t seed;
  long long step;
  bool axisymmetric;
  BoundaryEvents* events;
  std::uint32_t element_offset = 0;  ///< first surface element of the boundary being applied
  double weight = 1.0;               ///< relative weight w the molecule flew with (radial weighting)
  std::optional<Rng> rng_{};
  /// The molecule's random stream this step, keyed by (seed, step, molecule): thread-count independent.
  Rng& rng() {
    if (!rng_) rng_.emplace(seed, (std::uint64_t{1} << 61) + static_cast<std::uint64_t>(step), molecule);
    return *rng_;
  }
  [[nodiscard]] double internal_energy() const noexcept { return rotational_energy ? *rotational_energy : 0.0; }
  [[nodiscard]] double energy() const noexcept {
    return 0.5 * mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + internal_energy();
  }
};

/// Fixes up position x[3] and velocity v[3] [SI] of a moved molecule; false when it left.
template <class B>
concept PositionBoundary = requires(const B b, double* x, double* v) {
  { b.after_move(x, v) } -> std::same_as<bool>;
};
/// Sees the whole molecule (mass, internal energy, flight time, random stream, event log).
template <class B>
concept MoleculeBoundary = requires(const B b, MoveContext& m) {
  { b.apply(m) } -> std::same_as<bool>;
};
/// Emits molecules each step: calls add(const Emitted&) for each; returns the count.
template <class B>
concept Source = requires(const B b, double dt, double weight, Rng& rng, void (*add)(const Emitted&)) {
  { b.emit(dt, weight, rng, add) } -> std::convertible_to<std::size_t>;
};
/// What the stepper accepts as a boundary policy: any of the three.
template <class B>
concept Boundary = PositionBoundary<B> || MoleculeBoundary<B> || Source<B>;

/// Kind of a pair of opposite faces of the box.
enum class Face { periodic, specular, open };

/// The faces of an axis-aligned box: per axis, periodic (wrap around), specular (mirror
/// reflection, any number of times for long moves) or open (not handled here).
class BoxBoundary {
 public:
  BoxBoundary(const Box& box, std::array<Face, 3> faces) : box_(box), faces_(faces) {
    for (int d = 0; d < 3; ++d)
      if (faces[static_cast<std::size_t>(d)] != Face::open)
        require_greater("box upper bound [m]", box.upper[d], box.lower[d]);
  }
  /// All faces of one kind; a 2D planar grid leaves z open.
  template <GasGrid G>
  static BoxBoundary all(const G& grid, Face kind) {
    return BoxBoundary(grid.bounds(), {kind, kind, G::dimension == 3 ? kind : Face::open});
  }
  [[nodiscard]] bool after_move(double* x, double* v) const noexcept {
    for (int d = 0; d < 3; ++d) {
      const double lo = box_.lower[d], hi = box_.upper[d];
      switch (faces_[static_cast<std::size_t>(d)]) {
        case Face::periodic:
          if (x[d] < lo || x[d] >= hi) {
            const double len = hi - lo;
            x[d] -= len * std::floor((x[d] - lo) / len);
            if (x[d] >= hi) x[d] = lo;  // round-off of the wrap
          }
          break;
        case Face::specular:
          while (x[d] < lo || x[d] > hi) {
            x[d] = x[d] < lo ? 2.0 * lo - x[d] : 2.0 * hi - x[d];
            v[d] = -v[d];
          }
          break;
        case Face::open:
          break;
      }
    }
    return true;
  }
  [[nodiscard]] const Box& box() const noexcept { return box_; }

 private:
  Box box_;
  std::array<Face, 3> faces_;
};

static_assert(PositionBoundary<BoxBoundary>);
static_assert(Source<DiskInflow>);
static_assert(Source<FaceInflow>);

}  // namespace regolith::gas
