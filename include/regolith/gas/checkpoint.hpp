// Checkpoints of a DSMC run: a run written to a file and read back continues with bitwise the
// same results, and a damaged, truncated or mismatched file is refused, never silently loaded.
// The random numbers of a Dsmc run are keyed by (seed, step, cell / molecule / source),
// never drawn from a running generator, so the run's whole state is data: the molecules in
// store order, the cell index, the NTC state of each cell ((sigma g)_max and the running mean
// population), the step and load counters, the elapsed simulated time, the boundary flow and
// radial-weighting counters, and the sampler and surface-sampler accumulators when they are
// active. Written and read back into a Dsmc built with the same configuration, the continued
// run is bitwise the run that never stopped.
//
// File format 3 (host byte order, checked by a marker):
//   header   "RGLTDSMC", format version (u32), byte-order marker (u32)            16 bytes
//   "FPRT"   the configuration fingerprint: named text fields (grid type, cells, bounds,
//            cell volumes and weights, every species parameter and mole fraction, the
//            collision model and its pair table, the internal-energy model, each boundary's
//            type and parameters - a position boundary is probed face by face - the surface
//            elements, and the settings dt, F_N, seed, equilibrium limit)
//   "SETT"   step, elapsed simulated time [s], load calls, counters and boundary flows
//   "CELL"   NTC state, per-cell collisions, cell index; "MOLS" the molecules;
//   "SMPL", "SURF" the sampler accumulators (a flag, then the state if active)
//   trailer  bytes before the trailer (u64), "ENDDSMC!", XXH64 checksum (u64) of every
//            byte before it                                                       24 bytes
// Reading never trusts the file before it has been checked: the header, then the trailer
// against the file size (a truncated file fails here), then the checksum over the whole file
// (any bit flip fails here: a damaged file passes the 64-bit hash with probability ~2^-64), then the fingerprint field
// by field against this Dsmc (a different configuration is named: "was made with grid cells 6x4x4, this Dsmc has
// 5x4x4"), then each section with every count checked against the configuration and the bytes left before it allocates,
// and every offset (cell index, cell keys, species indices, sampler counters) checked before use. All failures throw
// regolith::invalid_argument naming the file and what is wrong, and leave the simulation unchanged. Format 2 files
// (no checksum, no fingerprint) are refused with a message saying so. XXH64 (Collet's xxHash, 64-bit;
// written here from the published algorithm, checked against its published test vectors) hashes 5.3 GB/s, 14x Boost's
// table-driven CRC-64 at 376 MB/s (bench_gas_checkpoint.cpp, docs/gas.md).
#pragma once

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/core/statistics.hpp"
#include "regolith/gas/boundary.hpp"
#include "regolith/gas/collision.hpp"
#include "regolith/gas/dsmc.hpp"
#include "regolith/gas/graded_grid.hpp"
#include "regolith/gas/grid.hpp"
#include "regolith/gas/inflow.hpp"
#include "regolith/gas/internal.hpp"
#include "regolith/gas/open_boundaries.hpp"
#include "regolith/gas/sampling.hpp"
#include "regolith/gas/surface_sampling.hpp"
#include "regolith/gas/wall_models.hpp"

namespace regolith::gas {

/// 3: checksum, configuration fingerprint, elapsed time; 2: cell stress and heat-flux moments.
inline constexpr std::uint32_t checkpoint_format_version = 3;

namespace detail {
inline constexpr char checkpoint_magic[8] = {'R', 'G', 'L', 'T', 'D', 'S', 'M', 'C'};
inline constexpr char checkpoint_end[8] = {'E', 'N', 'D', 'D', 'S', 'M', 'C', '!'};
inline constexpr std::uint32_t byte_order_marker = 0x01020304u;
inline constexpr std::uint64_t checkpoint_header_bytes = 16;   // magic, version, byte order
inline constexpr std::uint64_t checkpoint_trailer_bytes = 24;  // length, end marker, checksum

/// XXH64 (Y. Collet, xxHash specification, seed 0), streaming: four 64-bit lanes over
/// 32-byte stripes, then the tail and the avalanche. Test vectors in test_checkpoint.cpp.
class Xxh64 {
 public:
  void update(const void* data, std::size_t n) noexcept {
    if (n == 0) return;  // data may be null then (memcpy must not see it)
    auto p = static_cast<const unsigned char*>(data);
    total_ += n;
    if (pending_ > 0) {
      const std::size_t k = std::min(n, std::size_t{32} - pending_);
      std::memcpy(buffer_ + pending_, p, k);
      pending_ += k;
      p += k;
      n -= k;
      if (pending_ < 32) return;
      stripe(buffer_);
      pending_ = 0;
    }
    for (; n >= 32; p += 32, n -= 32) stripe(p);
    if (n > 0) std::memcpy(buffer_, p, n);
    pending_ = n;
  }
  [[nodiscard]] std::uint64_t digest() const noexcept {
    std::uint64_t h;
    if (total_ >= 32) {
      h = rotl(v_[0], 1) + rotl(v_[1], 7) + rotl(v_[2], 12) + rotl(v_[3], 18);
      for (const std::uint64_t v : v_) h = (h ^ round(0, v)) * p1 + p4;
    } else {
      h = p5;
    }
    h += total_;
    const unsigned char* p = buffer_;
    std::size_t n = pending_;
    for (; n >= 8; p += 8, n -= 8) h = rotl(h ^ round(0, load64(p)), 27) * p1 + p4;
    if (n >= 4) {
      h = rotl(h ^ (load32(p) * p1), 23) * p2 + p3;
      p += 4;
      n -= 4;
    }
    for (; n > 0; ++p, --n) h = rotl(h ^ (*p * p5), 11) * p1;
    h ^= h >> 33;
    h *= p2;
    h ^= h >> 29;
    h *= p3;
    h ^= h >> 32;
    return h;
  }
  static std::uint64_t of(const void* data, std::size_t n) noexcept {
    Xxh64 x;
    x.update(data, n);
    return x.digest();
  }

 private:
  static constexpr std::uint64_t p1 = 0x9E3779B185EBCA87ull, p2 = 0xC2B2AE3D27D4EB4Full, p3 = 0x165667B19E3779F9ull,
                                 p4 = 0x85EBCA77C2B2AE63ull, p5 = 0x27D4EB2F165667C5ull;
  static std::uint64_t rotl(std::uint64_t x, int r) noexcept { return (x << r) | (x >> (64 - r)); }
  static std::uint64_t round(std::uint64_t acc, std::uint64_t in) noexcept { return rotl(acc + in * p2, 31) * p1; }
  static std::uint64_t load64(const unsigned char* p) noexcept {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    return v;
  }
  static std::uint64_t load32(const unsigned char* p) noexcept {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
  }
  void stripe(const unsigned char* p) noexcept {
    for (int i = 0; i < 4; ++i) v_[i] = round(v_[i], load64(p + 8 * i));
  }
  std::uint64_t v_[4] = {p1 + p2, p2, 0, 0 - p1};
  unsigned char buffer_[32] = {};
  std::size_t pending_ = 0;
  std::uint64_t total_ = 0;
};

// ---- the configuration fingerprint ----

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

// ---- writing and reading ----

class CheckpointWriter {
 public:
  explicit CheckpointWriter(std::ostream& os) : os_(os) {}
  void raw(const void* p, std::size_t n) {
    if (n == 0) return;
    os_.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
    hash_.update(p, n);
    bytes_ += n;
  }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    raw(&v, sizeof(T));
  }
  template <class T>
  void array(const T* data, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<std::uint64_t>(n));
    if (n > 0) raw(data, n * sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    array(v.data(), v.size());
  }
  void text(const std::string& s) { array(s.data(), s.size()); }
  void tag(const char (&t)[5]) { raw(t, 4); }
  /// The trailer: the bytes before it, the end marker, then the checksum of everything before.
  void finish() {
    pod(bytes_);
    raw(checkpoint_end, sizeof checkpoint_end);
    const std::uint64_t sum = hash_.digest();
    os_.write(reinterpret_cast<const char*>(&sum), sizeof sum);
  }

 private:
  std::ostream& os_;
  Xxh64 hash_;
  std::uint64_t bytes_ = 0;
};

/// Reads the body of a checked file: every read is bounded by the bytes left before the
/// trailer, and every array's length is compared with the length the configuration or an
/// already checked count implies before anything is allocated.
class CheckpointReader {
 public:
  CheckpointReader(std::istream& is, std::string path, std::uint64_t offset, std::uint64_t limit)
      : is_(is), path_(std::move(path)), offset_(offset), limit_(limit) {}
  template <class T>
  T pod(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    read(reinterpret_cast<char*>(&v), sizeof(T), what);
    return v;
  }
  /// An array whose length must be `expected`.
  template <class T>
  std::vector<T> vec_of(std::uint64_t expected, const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (n != expected)
      fail_at(std::string(what) + " has " + std::to_string(n) + " entries, this run expects " +
              std::to_string(expected));
    return body<T>(n, what);
  }
  /// An array whose length must be one of two values.
  template <class T>
  std::vector<T> vec_of_either(std::uint64_t a, std::uint64_t b, const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (n != a && n != b)
      fail_at(std::string(what) + " has " + std::to_string(n) + " entries, this run expects " + std::to_string(a) +
              " or " + std::to_string(b));
    return body<T>(n, what);
  }
  /// A text of at most max_bytes.
  std::string text(std::uint64_t max_bytes, const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (n > max_bytes) fail_at(std::string(what) + " of " + std::to_string(n) + " bytes is longer than any field");
    check_room(n, 1, what);
    std::string s(static_cast<std::size_t>(n), '\0');
    read(s.data(), s.size(), what);
    return s;
  }
  void tag(const char (&t)[5]) {
    char got[4];
    read(got, 4, "a section tag");
    if (std::memcmp(got, t, 4) != 0)
      fail_at(std::string("expected section ") + t + ", found bytes that are not its tag");
  }
  [[nodiscard]] std::uint64_t offset() const noexcept { return offset_; }
  [[nodiscard]] std::uint64_t left() const noexcept { return limit_ - offset_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw invalid_argument("regolith: checkpoint " + path_ + ": " + what);
  }
  [[noreturn]] void fail_at(const std::string& what) const {
    fail(what + " (at byte " + std::to_string(offset_) + ")");
  }

 private:
  void check_room(std::uint64_t n, std::uint64_t size, const char* what) const {
    if (n > left() / size)
      fail_at(std::string(what) + " needs " + std::to_string(n) + " x " + std::to_string(size) + " bytes, " +
              std::to_string(left()) + " are left before the trailer");
  }
  template <class T>
  std::vector<T> body(std::uint64_t n, const char* what) {
    check_room(n, sizeof(T), what);
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n > 0) read(reinterpret_cast<char*>(v.data()), static_cast<std::size_t>(n) * sizeof(T), what);
    return v;
  }
  void read(char* p, std::size_t n, const char* what) {
    if (n > left())
      fail_at(std::string("the file ends inside ") + what + " (" + std::to_string(left()) +
              " bytes left before the trailer, " + std::to_string(n) + " needed)");
    is_.read(p, static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(is_.gcount()) != n) fail_at(std::string("reading ") + what + " failed");
    offset_ += n;
  }
  std::istream& is_;
  std::string path_;
  std::uint64_t offset_, limit_;
};

// Every member of CellMoments, in a fixed order. A member added to CellMoments must be
// added here too (the static_assert below stops the build until it is).
static_assert(sizeof(CellMoments) == 18 * sizeof(double) + sizeof(std::vector<double>),
              "CellMoments gained a member: write and read it in checkpoint.hpp (write_moments, read_moments)");
inline void write_moments(CheckpointWriter& w, const CellMoments& m) {
  const std::array<double, 18> v{m.count,          m.mass,           m.momentum[0],   m.momentum[1], m.momentum[2],
                                 m.mv2[0],         m.mv2[1],         m.mv2[2],        m.e_rot,       m.zeta_rot,
                                 m.e_vib,          m.collisions,     m.mv_cross[0],   m.mv_cross[1], m.mv_cross[2],
                                 m.energy_flux[0], m.energy_flux[1], m.energy_flux[2]};
  w.pod(v);
  w.vec(m.species_count);
}
inline CellMoments read_moments(CheckpointReader& r, std::size_t species) {
  const auto v = r.pod<std::array<double, 18>>("cell moments");
  CellMoments m;
  m.count = v[0];
  m.mass = v[1];
  for (int d = 0; d < 3; ++d) {
    m.momentum[d] = v[static_cast<std::size_t>(2 + d)];
    m.mv2[d] = v[static_cast<std::size_t>(5 + d)];
  }
  m.e_rot = v[8];
  m.zeta_rot = v[9];
  m.e_vib = v[10];
  m.collisions = v[11];
  for (int d = 0; d < 3; ++d) {
    m.mv_cross[d] = v[static_cast<std::size_t>(12 + d)];
    m.energy_flux[d] = v[static_cast<std::size_t>(15 + d)];
  }
  m.species_count = r.vec_of_either<double>(0, species, "the species counts of cell moments");
  return m;
}
inline void write_batch_means(CheckpointWriter& w, const BatchMeans& b) {
  w.vec(b.raw_counts());
  w.vec(b.raw_means());
  w.vec(b.raw_squared_deviations());
}
inline void read_batch_means(CheckpointReader& r, BatchMeans& b) {
  const std::size_t n = b.size();
  auto counts = r.vec_of<long long>(n, "a batch-means accumulator");
  for (const long long c : counts)
    if (c < 0) r.fail_at("a batch-means accumulator has a negative batch count");
  auto means = r.vec_of<double>(n, "a batch-means accumulator");
  auto m2 = r.vec_of<double>(n, "a batch-means accumulator");
  b.restore(std::move(counts), std::move(means), std::move(m2));
}

// Reads `n` bytes of a stream into the hash, in chunks.
inline bool hash_stream(std::istream& is, std::uint64_t n, Xxh64& h) {
  std::vector<char> chunk(std::size_t{1} << 20);
  while (n > 0) {
    const auto k = static_cast<std::size_t>(std::min<std::uint64_t>(n, chunk.size()));
    is.read(chunk.data(), static_cast<std::streamsize>(k));
    if (static_cast<std::size_t>(is.gcount()) != k) return false;
    h.update(chunk.data(), k);
    n -= k;
  }
  return true;
}

inline std::string hex64(std::uint64_t v) {
  char text[19];
  std::snprintf(text, sizeof text, "0x%016llx", static_cast<unsigned long long>(v));
  return text;
}
}  // namespace detail

/// Reads and restores the private state of Dsmc, Sampler and SurfaceSampler (they befriend it).
struct CheckpointAccess {
  /// The configuration a checkpoint must be read back into, as named fields.
  template <class Sim>
  static detail::Fingerprint fingerprint(const Sim& sim) {
    using Grid = std::decay_t<decltype(sim.grid_)>;
    detail::Fingerprint f;
    const Grid& g = sim.grid_;
    f.add("grid type", detail::policy_name<Grid>());
    if constexpr (requires { g.cells(); }) {
      std::string cells;
      for (const int n : g.cells()) cells += (cells.empty() ? "" : "x") + std::to_string(n);
      f.add("grid cells", cells);
    }
    f.add("grid cell count", static_cast<long long>(sim.ncells_));
    f.add("grid lower bound [m]", Vec3(g.bounds().lower));
    f.add("grid upper bound [m]", Vec3(g.bounds().upper));
    if constexpr (requires { g.radial_weighting(); })
      f.add("grid radial weighting", g.radial_weighting() ? "on" : "off");
    std::vector<double> volumes(2 * std::size_t{sim.ncells_});
    for (std::uint32_t c = 0; c < sim.ncells_; ++c) {
      volumes[2 * c] = g.cell_volume(c);
      volumes[2 * c + 1] = sim.weight_factor(c);
    }
    f.add_digest("grid cell volumes and weight factors", volumes);
    if constexpr (requires { g.axial_edges(); }) {  // a graded grid: its edges
      f.add_digest("grid axial edges [m]", g.axial_edges());
      f.add_digest("grid radial edges [m]", g.radial_edges());
    }

    const auto ns = sim.mixture_.size();
    f.add("species count", static_cast<long long>(ns));
    for (std::size_t s = 0; s < ns; ++s) {
      const Species& sp = sim.mixture_[s];
      const std::string p = "species " + std::to_string(s) + " ";
      f.add(p + "name", sp.name);
      f.add(p + "molecular mass [kg]", sp.mass);
      f.add(p + "diameter [m]", sp.diameter);
      f.add(p + "omega", sp.omega);
      f.add(p + "t_ref [K]", sp.t_ref);
      f.add(p + "vss diameter [m]", sp.vss_diameter);
      f.add(p + "vss alpha", sp.vss_alpha);
      f.add(p + "rotational dof", static_cast<long long>(sp.rotational_dof));
      f.add(p + "z_rot", sp.z_rot);
      std::string vib;
      for (const double t : sp.vib_temperatures) vib += (vib.empty() ? "" : ", ") + detail::Fingerprint::number(t);
      f.add(p + "vibrational temperatures [K]", "(" + vib + ")");
      f.add(p + "z_vib", sp.z_vib);
      f.add(p + "mole fraction", sim.mixture_.mole_fraction(s));
    }

    using Model = std::decay_t<decltype(sim.model_)>;
    f.add("collision model", detail::policy_name<Model>());
    std::vector<double> pairs;
    for (int p = 0; p < sim.model_.species_count(); ++p)
      for (int q = 0; q < sim.model_.species_count(); ++q) {
        const CollisionPair& c = sim.model_.pair(p, q);
        pairs.insert(pairs.end(), {c.mass_p, c.mass_q, c.reduced_mass, c.diameter, c.omega, c.t_ref, c.alpha,
                                   c.sigma_g_coefficient});
      }
    f.add_digest("collision pair table", pairs);

    using Exchange = std::decay_t<decltype(sim.exchange_)>;
    f.add("internal energy model", detail::policy_name<Exchange>());
    f.add("internal energy model vibrational modes", static_cast<long long>(sim.exchange_.vibrational_modes()));
    if constexpr (Exchange::stores_rotation)
      for (std::size_t s = 0; s < ns; ++s)
        f.add("internal energy model rotational dof of species " + std::to_string(s),
              static_cast<long long>(sim.exchange_.rotational_dof(static_cast<int>(s))));
    if constexpr (requires { sim.exchange_.vibrational_quanta(0); })
      for (std::size_t s = 0; s < ns; ++s) {
        const auto q = sim.exchange_.vibrational_quanta(static_cast<int>(s));
        f.add_digest("internal energy model vibrational quanta of species " + std::to_string(s),
                     std::vector<double>(q.begin(), q.end()));
      }
    const StoreLayout& layout = sim.store_.layout();
    f.add("store layout (rotation, vibrational modes, species array)",
          std::to_string(int(layout.rotational)) + ", " + std::to_string(layout.vibrational_modes) + ", " +
              std::to_string(int(layout.multi_species)));

    f.add("boundary count", static_cast<long long>(std::tuple_size_v<decltype(sim.bounds_)>));
    std::size_t k = 0;
    std::vector<double> elements;
    std::apply(
        [&](const auto&... b) {
          (
              [&] {
                using B = std::decay_t<decltype(b)>;
                const std::string p = "boundary " + std::to_string(k++) + " ";
                f.add(p + "type", detail::policy_name<B>());
                detail::describe_boundary(f, p, b, g.bounds());
                if constexpr (requires { b.surface_elements(); })
                  for (const auto& e : b.surface_elements())
                    elements.insert(elements.end(), {e.area, e.normal[0], e.normal[1], e.normal[2], e.tangent[0],
                                                     e.tangent[1], e.tangent[2]});
              }(),
              ...);
        },
        sim.bounds_);
    f.add_digest("surface elements (area, normal, tangent)", elements);
    std::string sources;
    for (const int s : sim.source_species_) sources += (sources.empty() ? "" : ", ") + std::to_string(s);
    f.add("source species", "(" + sources + ")");

    f.add("time step [s]", sim.settings_.time_step);
    f.add("weight F_N", sim.settings_.weight);
    f.add("seed", std::to_string(sim.settings_.seed));
    f.add("equilibrium limit", sim.settings_.equilibrium_limit);
    return f;
  }

  template <class Sim>
  static void save(const Sim& sim, std::ostream& os) {
    detail::CheckpointWriter w(os);
    w.raw(detail::checkpoint_magic, sizeof detail::checkpoint_magic);
    w.pod(checkpoint_format_version);
    w.pod(detail::byte_order_marker);

    w.tag("FPRT");
    const detail::Fingerprint f = fingerprint(sim);
    w.pod(static_cast<std::uint64_t>(f.fields().size()));
    for (const auto& [name, value] : f.fields()) {
      w.text(name);
      w.text(value);
    }

    w.tag("SETT");
    w.pod(static_cast<std::int64_t>(sim.step_));
    w.pod(sim.time());
    w.pod(sim.load_calls_);
    w.pod(sim.last_equilibrium_cells_);
    w.pod(sim.last_collisions_);
    w.pod(sim.total_collisions_);
    w.pod(sim.clones_);
    w.pod(sim.removals_);
    w.pod(sim.inflow_);
    w.pod(sim.outflow_);

    w.tag("CELL");
    w.vec(sim.ntc_);
    w.vec(sim.collisions_);
    w.vec(sim.index_.start);

    w.tag("MOLS");
    const ParticleStore& st = sim.store_;
    const StoreLayout& layout = st.layout();
    const auto n = static_cast<std::uint64_t>(st.size());
    w.pod(n);
    w.array(st.positions().data(), 3 * n);
    w.array(st.velocities().data(), 3 * n);
    w.array(st.cells(), n);
    if (layout.rotational) {
      std::vector<double> e(static_cast<std::size_t>(n));
      for (std::size_t i = 0; i < e.size(); ++i) e[i] = st.rotational_energy_of(static_cast<Index>(i));
      w.vec(e);
    }
    if (layout.vibrational_modes > 0)
      w.array(n > 0 ? st.vibrational_levels(0) : nullptr, n * static_cast<std::uint64_t>(layout.vibrational_modes));
    if (layout.multi_species) {
      std::vector<std::uint8_t> sp(static_cast<std::size_t>(n));
      for (std::size_t i = 0; i < sp.size(); ++i) sp[i] = static_cast<std::uint8_t>(st.species(static_cast<Index>(i)));
      w.vec(sp);
    }

    w.tag("SMPL");
    w.pod(static_cast<std::uint8_t>(sim.sampler_.has_value()));
    if (sim.sampler_) {
      const Sampler& s = *sim.sampler_;
      w.pod(static_cast<std::int32_t>(s.batch_steps_));
      w.pod(sampler_dt(s, sim.settings_.time_step));
      w.pod(static_cast<std::int32_t>(s.steps_in_batch_));
      w.pod(static_cast<std::int64_t>(s.steps_total_));
      w.pod(static_cast<std::int64_t>(s.batches_done_));
      write_sampled_time(w, s.total_time_);
      write_sampled_time(w, s.batch_time_);
      for (const auto& m : s.total_) detail::write_moments(w, m);
      for (const auto& m : s.batch_) detail::write_moments(w, m);
      detail::write_batch_means(w, s.stats_);
    }
    w.tag("SURF");
    w.pod(static_cast<std::uint8_t>(sim.surface_.has_value()));
    if (sim.surface_) {
      const SurfaceSampler& s = *sim.surface_;
      w.pod(static_cast<std::int32_t>(s.batch_steps_));
      w.pod(sampler_dt(s, sim.settings_.time_step));
      w.pod(static_cast<std::uint64_t>(s.elements_.size()));
      w.pod(static_cast<std::int32_t>(s.steps_in_batch_));
      w.pod(static_cast<std::int64_t>(s.batches_));
      w.pod(s.batch_time_);
      w.pod(static_cast<std::uint8_t>(s.batch_mixed_dt_));
      w.vec(s.batch_);
      detail::write_batch_means(w, s.stats_);
    }
    w.finish();
  }

  template <class Sim>
  static void load(Sim& sim, std::istream& is, const std::string& path, std::uint64_t file_bytes) {
    const auto fail = [&](const std::string& what) -> void {
      throw invalid_argument("regolith: checkpoint " + path + ": " + what);
    };
    // 1. Header and trailer, against the file's size.
    constexpr std::uint64_t frame = detail::checkpoint_header_bytes + detail::checkpoint_trailer_bytes;
    char head[16];
    is.read(head, 16);
    if (is.gcount() < 8 || std::memcmp(head, detail::checkpoint_magic, 8) != 0)
      fail("is not a regolith DSMC checkpoint (wrong magic bytes)");
    if (is.gcount() < 16 || file_bytes < frame)
      fail("is truncated (" + std::to_string(file_bytes) + " bytes; a checkpoint has at least " +
           std::to_string(frame) + ")");
    std::uint32_t version, order;
    std::memcpy(&version, head + 8, 4);
    std::memcpy(&order, head + 12, 4);
    if (order != detail::byte_order_marker) {
      if (order == 0x04030201u) fail("was written on a machine of the other byte order");
      fail("is damaged (the byte-order marker is " + detail::hex64(order) + ")");
    }
    if (version == 2)
      fail(
          "has format version 2 (no checksum and no configuration fingerprint, so it cannot be verified); this build "
          "reads only version 3 - re-create the checkpoint, or continue the run with the build that wrote it");
    if (version != checkpoint_format_version)
      fail("has format version " + std::to_string(version) + ", this build reads version " +
           std::to_string(checkpoint_format_version));
    char tail[24];
    is.seekg(static_cast<std::streamoff>(file_bytes - detail::checkpoint_trailer_bytes));
    is.read(tail, 24);
    if (is.gcount() != 24) fail("could not read its last 24 bytes");
    std::uint64_t body_bytes, stored_sum;
    std::memcpy(&body_bytes, tail, 8);
    std::memcpy(&stored_sum, tail + 16, 8);
    if (std::memcmp(tail + 8, detail::checkpoint_end, 8) != 0)
      fail("is truncated or damaged (no end marker in its last bytes; " + std::to_string(file_bytes) + " bytes)");
    if (body_bytes != file_bytes - detail::checkpoint_trailer_bytes)
      fail("is truncated or damaged (its trailer counts " + std::to_string(body_bytes) +
           " bytes before it, the file has " + std::to_string(file_bytes - detail::checkpoint_trailer_bytes) + ")");
    // 2. The checksum over every byte before it.
    is.seekg(0);
    detail::Xxh64 h;
    if (!detail::hash_stream(is, file_bytes - 8, h)) fail("could not be read through");
    if (h.digest() != stored_sum)
      fail("is damaged (checksum " + detail::hex64(h.digest()) + " over " + std::to_string(file_bytes - 8) +
           " bytes, the file records " + detail::hex64(stored_sum) + ")");

    // 3. The configuration, field by field.
    is.clear();
    is.seekg(static_cast<std::streamoff>(detail::checkpoint_header_bytes));
    detail::CheckpointReader r(is, path, detail::checkpoint_header_bytes, body_bytes);
    r.tag("FPRT");
    const detail::Fingerprint mine = fingerprint(sim);
    const auto nfields = r.pod<std::uint64_t>("the fingerprint field count");
    if (nfields > r.left() / 16) r.fail_at("the fingerprint claims more fields than the file can hold");
    std::vector<std::pair<std::string, std::string>> theirs;
    for (std::uint64_t i = 0; i < nfields; ++i) {
      std::string name = r.text(4096, "a fingerprint field name");
      std::string value = r.text(1 << 16, "a fingerprint field value");
      theirs.emplace_back(std::move(name), std::move(value));
    }
    compare_fingerprints(mine, theirs, path);

    // 4. The state, each count and offset checked before use.
    const std::uint32_t nc = sim.ncells_;
    const auto ns = static_cast<std::uint32_t>(sim.mixture_.size());
    r.tag("SETT");
    const auto step = r.pod<std::int64_t>("the step count");
    if (step < 0) r.fail_at("has a negative step count " + std::to_string(step));
    const auto elapsed = r.pod<double>("the elapsed time");
    if (!(elapsed >= 0.0) || !std::isfinite(elapsed))
      r.fail_at("has an elapsed simulated time of " + detail::Fingerprint::number(elapsed) + " s");
    const auto load_calls = r.pod<std::uint64_t>("the load count");
    const auto last_equilibrium_cells = r.pod<std::uint64_t>("the equilibrium cell count");
    if (last_equilibrium_cells > nc) r.fail_at("has more equilibrium cells than the grid has cells");
    const auto last_collisions = r.pod<std::uint64_t>("the collision counters");
    const auto total_collisions = r.pod<std::uint64_t>("the collision counters");
    const auto clones = r.pod<std::uint64_t>("the weighting counters");
    const auto removals = r.pod<std::uint64_t>("the weighting counters");
    const auto inflow = r.pod<BoundaryFlow>("the inflow totals");
    const auto outflow = r.pod<decltype(sim.outflow_)>("the outflow totals");

    r.tag("CELL");
    auto ntc = r.template vec_of<NtcCell>(nc, "the NTC cell state");
    for (const NtcCell& c : ntc)
      if (!(c.sigma_g_max >= 0.0) || !std::isfinite(c.sigma_g_max) || !(c.mean_count >= 0.0) ||
          !std::isfinite(c.mean_count))
        r.fail_at("has an NTC cell with (sigma g)_max = " + detail::Fingerprint::number(c.sigma_g_max) +
                  ", mean count = " + detail::Fingerprint::number(c.mean_count));
    auto collisions = r.template vec_of<std::uint32_t>(nc, "the per-cell collision counts");
    auto start = r.template vec_of_either<std::uint32_t>(0, std::uint64_t{nc} + 1, "the cell index");

    r.tag("MOLS");
    const auto n = r.pod<std::uint64_t>("the molecule count");
    if (n > std::numeric_limits<std::uint32_t>::max() - 1)
      r.fail_at("holds " + std::to_string(n) + " molecules, more than a store can index");
    if (n > r.left() / 52) r.fail_at("claims " + std::to_string(n) + " molecules, more than the file can hold");
    if (!start.empty()) {
      if (start[0] != 0) r.fail_at("has a cell index that does not start at 0");
      for (std::uint32_t c = 0; c < nc; ++c)
        if (start[c + 1] < start[c]) r.fail_at("has a cell index that decreases at cell " + std::to_string(c));
      if (start[nc] > n)
        r.fail_at("has a cell index reaching molecule " + std::to_string(start[nc]) + " of " + std::to_string(n));
    }
    const StoreLayout layout = sim.store_.layout();
    auto x = r.template vec_of<double>(3 * n, "the positions");
    auto v = r.template vec_of<double>(3 * n, "the velocities");
    auto cells = r.template vec_of<std::uint32_t>(n, "the cell keys");
    for (const std::uint32_t c : cells)
      if (c >= nc && c != removed_cell)
        r.fail_at("has a molecule in cell " + std::to_string(c) + " of " + std::to_string(nc));
    std::vector<double> e_rot;
    std::vector<std::uint16_t> vib;
    std::vector<std::uint8_t> species;
    if (layout.rotational) e_rot = r.template vec_of<double>(n, "the rotational energies");
    if (layout.vibrational_modes > 0)
      vib = r.template vec_of<std::uint16_t>(n * static_cast<std::uint64_t>(layout.vibrational_modes),
                                             "the vibrational levels");
    if (layout.multi_species) species = r.template vec_of<std::uint8_t>(n, "the species indices");
    for (const std::uint8_t s : species)
      if (s >= ns) r.fail_at("names species " + std::to_string(s) + " of a mixture of " + std::to_string(ns));

    r.tag("SMPL");
    std::optional<Sampler> sampler;
    double sampler_time_step = 0;
    if (flag(r, "the sampler flag")) {
      const auto batch_steps = r.pod<std::int32_t>("the sampler batch length");
      if (batch_steps < 1 || batch_steps > 1000000000)
        r.fail_at("has a sampler with batch_steps " + std::to_string(batch_steps));
      sampler_time_step = time_step_of(r, "the sampler time step");
      std::vector<double> volumes(nc);
      for (std::uint32_t c = 0; c < nc; ++c) volumes[c] = sim.effective_volume(c);
      sampler.emplace(sim.fields_, std::move(volumes), sim.settings_.weight, sampler_time_step, batch_steps);
      sampler->steps_in_batch_ = r.pod<std::int32_t>("the sampler counters");
      if (sampler->steps_in_batch_ < 0 || sampler->steps_in_batch_ >= batch_steps)
        r.fail_at("has a sampler " + std::to_string(sampler->steps_in_batch_) + " steps into a batch of " +
                  std::to_string(batch_steps));
      sampler->steps_total_ = r.pod<std::int64_t>("the sampler counters");
      sampler->batches_done_ = r.pod<std::int64_t>("the sampler counters");
      if (sampler->steps_total_ < 0 || sampler->batches_done_ < 0 ||
          sampler->batches_done_ > std::numeric_limits<std::int64_t>::max() / batch_steps ||
          sampler->steps_total_ != sampler->batches_done_ * batch_steps)
        r.fail_at("has sampler counters that do not fit its batches");
      sampler->total_time_ = read_sampled_time(r, "the sampler's total time");
      sampler->batch_time_ = read_sampled_time(r, "the sampler's batch time");
      if (2 * std::uint64_t{nc} > r.left() / (18 * sizeof(double) + 8))
        r.fail_at("the file ends before the sampler's cell moments");
      for (auto& m : sampler->total_) m = detail::read_moments(r, ns);
      for (auto& m : sampler->batch_) m = detail::read_moments(r, ns);
      detail::read_batch_means(r, sampler->stats_);
    }
    r.tag("SURF");
    bool surface = false;
    std::int32_t surface_batch_steps = 0, surface_steps_in_batch = 0;
    std::int64_t surface_batches = 0;
    double surface_time_step = 0, surface_batch_time = 0;
    bool surface_mixed_dt = false;
    std::vector<double> surface_batch;
    BatchMeans surface_stats;
    if (flag(r, "the surface sampler flag")) {
      surface = true;
      surface_batch_steps = r.pod<std::int32_t>("the surface sampler batch length");
      if (surface_batch_steps < 1) r.fail_at("has a surface sampler with batch_steps < 1");
      surface_time_step = time_step_of(r, "the surface sampler time step");
      const auto elements = r.pod<std::uint64_t>("the surface element count");
      std::uint64_t mine_elements = 0;
      std::apply(
          [&](const auto&... bd) {
            (
                [&] {
                  if constexpr (requires { bd.surface_elements(); }) mine_elements += bd.surface_elements().size();
                }(),
                ...);
          },
          sim.bounds_);
      if (elements != mine_elements)
        r.fail_at("has " + std::to_string(elements) + " surface elements, this run's walls have " +
                  std::to_string(mine_elements));
      surface_steps_in_batch = r.pod<std::int32_t>("the surface sampler counters");
      if (surface_steps_in_batch < 0 || surface_steps_in_batch >= surface_batch_steps)
        r.fail_at("has a surface sampler " + std::to_string(surface_steps_in_batch) + " steps into a batch of " +
                  std::to_string(surface_batch_steps));
      surface_batches = r.pod<std::int64_t>("the surface sampler counters");
      if (surface_batches < 0) r.fail_at("has a negative surface batch count");
      surface_batch_time = r.pod<double>("the surface batch time");
      if (!(surface_batch_time >= 0.0) || !std::isfinite(surface_batch_time))
        r.fail_at("has a surface batch time of " + detail::Fingerprint::number(surface_batch_time) + " s");
      surface_mixed_dt = flag(r, "the surface mixed-step flag");
      surface_batch = r.template vec_of<double>(4 * elements, "the surface batch sums");
      surface_stats = BatchMeans(static_cast<std::size_t>(4 * elements));
      detail::read_batch_means(r, surface_stats);
    }
    if (r.left() != 0) r.fail_at("has " + std::to_string(r.left()) + " unread bytes before the trailer");

    // 5. Commit (nothing above changed the simulation).
    if (surface) {
      sim.start_surface_sampling(surface_batch_steps);
      SurfaceSampler& s = *sim.surface_;
      set_sampler_dt(s, surface_time_step);
      s.steps_in_batch_ = surface_steps_in_batch;
      s.batches_ = surface_batches;
      s.batch_time_ = surface_batch_time;
      s.batch_mixed_dt_ = surface_mixed_dt;
      s.batch_ = std::move(surface_batch);
      s.stats_ = std::move(surface_stats);
    } else {
      sim.surface_.reset();
    }
    sim.sampler_ = std::move(sampler);
    sim.last_equilibrium_cells_ = last_equilibrium_cells;
    sim.step_ = step;
    sim.time_ = elapsed;  // the accumulated clock: time() = time_ + (step_ - clock_step_) dt
    sim.clock_step_ = step;
    sim.load_calls_ = load_calls;
    sim.last_collisions_ = last_collisions;
    sim.total_collisions_ = total_collisions;
    sim.clones_ = clones;
    sim.removals_ = removals;
    sim.inflow_ = inflow;
    sim.outflow_ = outflow;
    sim.ntc_ = std::move(ntc);
    sim.collisions_ = std::move(collisions);
    sim.index_.start = std::move(start);
    ParticleStore& st = sim.store_;
    st.resize(static_cast<Index>(n));
    if (n > 0) {
      std::memcpy(st.positions().data(), x.data(), x.size() * sizeof(double));
      std::memcpy(st.velocities().data(), v.data(), v.size() * sizeof(double));
      std::memcpy(st.cells(), cells.data(), cells.size() * sizeof(std::uint32_t));
      if (layout.rotational) std::memcpy(st.rotational_energy(0), e_rot.data(), e_rot.size() * sizeof(double));
      if (layout.vibrational_modes > 0)
        std::memcpy(st.vibrational_levels(0), vib.data(), vib.size() * sizeof(std::uint16_t));
      if (layout.multi_species) std::memcpy(st.species_data(), species.data(), species.size());
    }
    sim.n_old_ = st.size();
    sim.fractions_.clear();
    sim.emitted_weights_.clear();
  }

 private:
  // A sampling window's clock (sampling.hpp, SampledTime): its common dt, the sum once mixed.
  static void write_sampled_time(detail::CheckpointWriter& w, const SampledTime& t) {
    w.pod(t.dt);
    w.pod(t.sum);
    w.pod(static_cast<std::uint8_t>(t.mixed));
  }
  static SampledTime read_sampled_time(detail::CheckpointReader& r, const char* what) {
    SampledTime t;
    t.dt = r.pod<double>(what);
    t.sum = r.pod<double>(what);
    t.mixed = flag(r, what);
    if (!(t.dt >= 0.0) || !std::isfinite(t.dt) || !(t.sum >= 0.0) || !std::isfinite(t.sum))
      r.fail_at(std::string("has ") + what + " with dt " + detail::Fingerprint::number(t.dt) + " s and sum " +
                detail::Fingerprint::number(t.sum) + " s");
    return t;
  }
  // The samplers' time step (the run's, unless a sampler keeps its own).
  template <class S>
  static double sampler_dt(const S& s, double fallback) {
    if constexpr (requires { s.dt_ + 0.0; })
      return s.dt_;
    else
      return fallback;
  }
  template <class S>
  static void set_sampler_dt(S& s, double dt) {
    if constexpr (requires { s.dt_ = dt; }) s.dt_ = dt;
  }
  static bool flag(detail::CheckpointReader& r, const char* what) {
    const auto f = r.pod<std::uint8_t>(what);
    if (f > 1) r.fail_at(std::string(what) + " is " + std::to_string(f) + ", not 0 or 1");
    return f == 1;
  }
  static double time_step_of(detail::CheckpointReader& r, const char* what) {
    const auto dt = r.pod<double>(what);
    if (!(dt > 0.0) || !std::isfinite(dt)) r.fail_at(std::string(what) + " is " + detail::Fingerprint::number(dt));
    return dt;
  }
  static void compare_fingerprints(const detail::Fingerprint& mine,
                                   const std::vector<std::pair<std::string, std::string>>& theirs,
                                   const std::string& path) {
    std::vector<std::string> differences;
    for (const auto& [name, value] : mine.fields()) {
      const auto it = std::find_if(theirs.begin(), theirs.end(), [&](const auto& t) { return t.first == name; });
      if (it == theirs.end())
        differences.push_back("no " + name + " (this Dsmc has " + value + ")");
      else if (it->second != value)
        differences.push_back(name + " " + it->second + ", this Dsmc has " + value);
    }
    for (const auto& [name, value] : theirs) {
      const bool known =
          std::any_of(mine.fields().begin(), mine.fields().end(), [&](const auto& m) { return m.first == name; });
      if (!known) differences.push_back(name + " " + value + ", which this Dsmc does not have");
    }
    if (differences.empty()) return;
    std::string msg = "regolith: checkpoint " + path + " was made with " + differences[0];
    for (std::size_t i = 1; i < std::min<std::size_t>(differences.size(), 4); ++i)
      msg += "; and with " + differences[i];
    if (differences.size() > 4) msg += "; and " + std::to_string(differences.size() - 4) + " more differences";
    throw invalid_argument(msg);
  }
};

/// Writes the full state of a Dsmc run to a binary file, through a temporary file in the
/// same directory renamed into place: an interrupted write never leaves a truncated
/// checkpoint under path. A path that cannot be written throws invalid_argument naming the
/// file and the operating system's reason.
template <class Sim>
void save_checkpoint(const Sim& sim, const std::filesystem::path& path) {
  const std::filesystem::path tmp = path.string() + ".part";
  const auto fail = [&](const std::string& what, int err) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw invalid_argument("regolith: cannot write checkpoint " + path.string() + ": " + what +
                           (err != 0 ? std::string(": ") + std::strerror(err) : std::string()));
  };
  {
    errno = 0;
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) fail("cannot create " + tmp.string(), errno);
    CheckpointAccess::save(sim, os);
    errno = 0;
    os.flush();
    if (!os) fail("writing " + tmp.string() + " failed", errno);
    os.close();
    if (!os) fail("closing " + tmp.string() + " failed", errno);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail("cannot rename " + tmp.string() + " to it: " + ec.message(), 0);
}

/// Reads a checkpoint into a Dsmc constructed with the same configuration: grid, mixture,
/// collision and internal models, boundary policies and settings (time step - call
/// set_time_step first if the run changed it -, F_N, seed, equilibrium limit). Continuing it
/// gives bitwise the molecules and fields of the uninterrupted run. Throws invalid_argument
/// naming the file and the problem for a missing or unreadable file, a file that is not a
/// checkpoint, an older format, a truncated or damaged file (checksum), or one made by
/// another configuration (naming the fields that differ); the simulation is left unchanged then.
template <class Sim>
void load_checkpoint(Sim& sim, const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw invalid_argument("regolith: cannot open checkpoint " + path.string() + ": " +
                           (ec ? ec.message() : std::string("not a regular file")));
  const std::uint64_t bytes = std::filesystem::file_size(path, ec);
  if (ec) throw invalid_argument("regolith: cannot open checkpoint " + path.string() + ": " + ec.message());
  errno = 0;
  std::ifstream is(path, std::ios::binary);
  if (!is)
    throw invalid_argument("regolith: cannot open checkpoint " + path.string() +
                           (errno != 0 ? std::string(": ") + std::strerror(errno) : std::string()));
  CheckpointAccess::load(sim, is, path.string(), bytes);
}

}  // namespace regolith::gas
