// Boundaries of the DSMC box (plume-surface-dsmc-dem.txt, section II A; Bird 1994,
// section 11.2): periodic and specular faces. A boundary is a policy satisfying Boundary;
// the stepper applies each one to every molecule right after its move (fused with the
// move so the particle arrays are streamed once). Inflow, outflow and wall models of the
// next issue are further policies of the same concept.
#pragma once

#include <array>
#include <cmath>
#include <concepts>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/gas/grid.hpp"

namespace regolith::gas {

/// What the move asks of a boundary: fix up position x[3] and velocity v[3] [SI] of a moved
/// molecule; return false when the molecule leaves the domain (it is removed at the sort).
template <class B>
concept Boundary = requires(const B b, double* x, double* v) {
  { b.after_move(x, v) } -> std::same_as<bool>;
};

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

static_assert(Boundary<BoxBoundary>);

}  // namespace regolith::gas
