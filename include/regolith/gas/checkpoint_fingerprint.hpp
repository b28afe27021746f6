// The configuration fingerprint of a DSMC checkpoint (gas/checkpoint.hpp): named text fields
// that describe what a checkpoint must be read back into - the grid, every species parameter,
// the collision and internal-energy models, each boundary's type and parameters, the settings.
// Numbers are printed with 17 significant digits, so two fields are equal exactly when the
// values are bitwise equal; long tables enter as a count and their XXH64 (core/hash.hpp).
// Policies are named by the library's own names (the same from every compiler), other types
// as the compiler spells them; a position boundary is described by what it does to a molecule
// that has crossed each face of the grid's box, read from the policy itself.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/hash.hpp"
#include "regolith/gas/boundary.hpp"
#include "regolith/gas/collision.hpp"
#include "regolith/gas/graded_grid.hpp"
#include "regolith/gas/grid.hpp"
#include "regolith/gas/inflow.hpp"
#include "regolith/gas/internal.hpp"
#include "regolith/gas/open_boundaries.hpp"
#include "regolith/gas/wall_models.hpp"

namespace regolith::gas::detail {

using regolith::Xxh64;

/// Named text fields of a run's configuration; numbers printed with 17 digits, so two
/// fields are equal exactly when the values are bitwise equal.
class Fingerprint {
 public:
  void add(std::string name, std::string value) { fields_.emplace_back(std::move(name), std::move(value)); }
  void add(std::string name, double v) { add(std::move(name), number(v)); }
  void add(std::string name, long long v) { add(std::move(name), std::to_string(v)); }
  void add(std::string name, const Vec3& v) {
    add(std::move(name), "(" + number(v[0]) + ", " + number(v[1]) + ", " + number(v[2]) + ")");
  }
  void add_digest(std::string name, const std::vector<double>& values) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx",
                  static_cast<unsigned long long>(Xxh64::of(values.data(), values.size() * sizeof(double))));
    add(std::move(name), std::to_string(values.size()) + " values, xxh64 " + text);
  }
  [[nodiscard]] const std::vector<std::pair<std::string, std::string>>& fields() const noexcept { return fields_; }
  std::vector<std::pair<std::string, std::string>>& fields() noexcept { return fields_; }
  static std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
  }

 private:
  std::vector<std::pair<std::string, std::string>> fields_;
};

// The name a policy type is known by in the fingerprint: the library's own policies by
// their names (the same from every compiler), other types as the compiler spells them.
template <class T>
std::string compiler_type_name() {
  const std::string_view f = __PRETTY_FUNCTION__;  // "... [with T = Name; ...]" or "... [T = Name]"
  const auto b = f.find("T = ");
  if (b == std::string_view::npos) return std::string(f);
  const auto e = f.find_first_of(";]", b + 4);
  return std::string(f.substr(b + 4, e - b - 4));
}
template <class W>
std::string wall_model_name() {
  if constexpr (std::is_same_v<W, Specular>)
    return "Specular";
  else if constexpr (std::is_same_v<W, Diffuse>)
    return "Diffuse";
  else if constexpr (std::is_same_v<W, Maxwell>)
    return "Maxwell";
  else if constexpr (std::is_same_v<W, Cll>)
    return "Cll";
  else
    return compiler_type_name<W>();
}
template <class T>
std::string policy_name() {
  if constexpr (std::is_same_v<T, CartesianGrid3>)
    return "CartesianGrid3";
  else if constexpr (std::is_same_v<T, CartesianGrid2>)
    return "CartesianGrid2";
  else if constexpr (std::is_same_v<T, AxisymmetricGrid>)
    return "AxisymmetricGrid";
  else if constexpr (std::is_same_v<T, GradedAxisymmetricGrid>)
    return "GradedAxisymmetricGrid";
  else if constexpr (std::is_same_v<T, HardSphere>)
    return "HardSphere";
  else if constexpr (std::is_same_v<T, Vhs>)
    return "Vhs";
  else if constexpr (std::is_same_v<T, Vss>)
    return "Vss";
  else if constexpr (std::is_same_v<T, NoCollisions>)
    return "NoCollisions";
  else if constexpr (std::is_same_v<T, NoInternal>)
    return "NoInternal";
  else if constexpr (std::is_same_v<T, LarsenBorgnakke>)
    return "LarsenBorgnakke";
  else if constexpr (std::is_same_v<T, BoxBoundary>)
    return "BoxBoundary";
  else if constexpr (std::is_same_v<T, DiskInflow>)
    return "DiskInflow";
  else if constexpr (std::is_same_v<T, FaceInflow>)
    return "FaceInflow";
  else if constexpr (requires(const T& t) {
                       t.face(0, Side::lower).kind;
                       t.model();
                     })
    return "BoxWalls<" + wall_model_name<std::decay_t<decltype(std::declval<const T&>().model())>>() + ">";
  else
    return compiler_type_name<T>();
}

inline const char* face_name(int axis, int side) {
  static constexpr const char* names[6] = {"x lower", "x upper", "y/r lower", "y/r upper", "z lower", "z upper"};
  return names[2 * axis + side];
}

// What a position boundary does to a molecule that has crossed each face of the grid's box
// by a quarter of its width: read from the policy itself, so any PositionBoundary is covered.
template <class B>
void probe_position_boundary(Fingerprint& f, const std::string& prefix, const B& b, const Box& box) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      double x[3], v[3];
      for (int d = 0; d < 3; ++d) {
        const double len = box.upper[d] > box.lower[d] ? box.upper[d] - box.lower[d] : 1.0;
        x[d] = box.lower[d] + 0.375 * len;
        v[d] = 0.125;
      }
      const double len = box.upper[axis] > box.lower[axis] ? box.upper[axis] - box.lower[axis] : 1.0;
      x[axis] = side == 0 ? box.lower[axis] - 0.25 * len : box.upper[axis] + 0.25 * len;
      v[axis] = side == 0 ? -1.0 : 1.0;
      const double x0 = x[axis];
      const bool keep = b.after_move(x, v);
      std::string what;
      if (!keep)
        what = "removes";
      else if (x[axis] == x0 && v[axis] == (side == 0 ? -1.0 : 1.0))
        what = "open";
      else if (v[axis] == (side == 0 ? 1.0 : -1.0))
        what = "specular";
      else if (v[axis] == (side == 0 ? -1.0 : 1.0))
        what = "periodic";
      else
        what = "other";
      what += " (x, v) -> (" + Fingerprint::number(x[0]) + ", " + Fingerprint::number(x[1]) + ", " +
              Fingerprint::number(x[2]) + "; " + Fingerprint::number(v[0]) + ", " + Fingerprint::number(v[1]) + ", " +
              Fingerprint::number(v[2]) + ")";
      f.add(prefix + face_name(axis, side) + " face", what);
    }
}

template <class B>
void describe_boundary(Fingerprint& f, const std::string& prefix, const B& b, const Box& box) {
  if constexpr (PositionBoundary<B>) probe_position_boundary(f, prefix, b, box);
  if constexpr (requires {
                  b.face(0, Side::lower).kind;
                  b.model();
                }) {
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        const auto& s = b.face(axis, side == 0 ? Side::lower : Side::upper);
        static constexpr const char* kinds[4] = {"open", "vacuum", "specular", "wall"};
        const auto k = static_cast<int>(s.kind);
        std::string text = k >= 0 && k < 4 ? kinds[k] : "kind " + std::to_string(k);
        if (k == 3)
          text += " at " + Fingerprint::number(s.temperature) + " K moving (" +
                  Fingerprint::number(s.wall_velocity[0]) + ", " + Fingerprint::number(s.wall_velocity[1]) + ", " +
                  Fingerprint::number(s.wall_velocity[2]) + ") m/s, " + std::to_string(s.bins) +
                  " elements along axis " + std::to_string(s.bin_axis);
        f.add(prefix + face_name(axis, side) + " face", text);
      }
    const auto& m = b.model();
    if constexpr (requires { m.accommodation; }) f.add(prefix + "wall accommodation", double(m.accommodation));
    if constexpr (requires { m.normal_accommodation; })
      f.add(prefix + "wall normal accommodation", double(m.normal_accommodation));
    if constexpr (requires { m.tangential_accommodation; })
      f.add(prefix + "wall tangential accommodation", double(m.tangential_accommodation));
  }
  if constexpr (requires { b.mass(); }) f.add(prefix + "molecular mass [kg]", double(b.mass()));
  if constexpr (requires { b.rings(); }) {
    f.add(prefix + "centre [m]", Vec3(b.centre()));
    f.add(prefix + "normal", Vec3(b.normal()));
    f.add(prefix + "radius [m]", double(b.radius()));
    f.add(prefix + "inner radius [m]", double(b.inner_radius()));
    std::vector<double> rings;
    for (const auto& r : b.rings())
      rings.insert(rings.end(), {r.number_density, r.temperature, r.velocity[0], r.velocity[1], r.velocity[2]});
    f.add_digest(prefix + "ring states (n, T, u)", rings);
  } else if constexpr (requires {
                         b.state();
                         b.rectangle();
                       }) {
    f.add(prefix + "rectangle lower [m]", Vec3(b.rectangle().lower));
    f.add(prefix + "rectangle upper [m]", Vec3(b.rectangle().upper));
    f.add(prefix + "normal", Vec3(b.normal()));
    f.add(prefix + "number density [1/m^3]", double(b.state().number_density));
    f.add(prefix + "temperature [K]", double(b.state().temperature));
    f.add(prefix + "velocity [m/s]", Vec3(b.state().velocity));
  } else if constexpr (requires { b.number_rate(); }) {
    f.add(prefix + "number rate [1/s]", double(b.number_rate()));
  }
}

}  // namespace regolith::gas::detail
