// Structure-of-arrays store of simulated molecules and its sort by cell
// (plume-surface-dsmc-dem.txt, section II A: each simulated molecule stands for F_N real
// ones; collisions are between members of one cell, so a cell's members are kept
// contiguous - the coupling layer also reads and rescales them as one range).
//
// Absent effects store nothing: no rotational or vibrational arrays unless the internal
// exchange asks for them, no species array for a single-species gas. A molecule of the
// argon box costs 52 bytes: position and velocity (48) and its cell index (4).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::gas {

/// Which optional per-molecule arrays a store holds.
struct StoreLayout {
  bool rotational = false;     ///< rotational energy [J] per molecule
  int vibrational_modes = 0;   ///< quantum levels per molecule (max over species)
  bool multi_species = false;  ///< species index per molecule
};

/// Cell key that marks a molecule for removal at the next sort.
inline constexpr std::uint32_t removed_cell = std::numeric_limits<std::uint32_t>::max();

/// Below this many molecules the loops stay serial: a parallel region costs more than the
/// work (and far more on a loaded machine, where a descheduled thread stalls the barrier).
inline constexpr long long parallel_threshold = 16384;

/// Most vibrational modes a molecule may carry (CH4 has 6 with degeneracy counted).
inline constexpr int max_vibrational_modes = 8;

/// One molecule by value: used for insertion and by the in-place sort.
struct Molecule {
  double x[3] = {0, 0, 0};
  double v[3] = {0, 0, 0};
  std::uint32_t cell = 0;
  double e_rot = 0.0;
  std::uint8_t species = 0;
  std::array<std::uint16_t, max_vibrational_modes> vib{};
};

class ParticleStore {
 public:
  /// weight: real molecules per simulated molecule (F_N > 0).
  explicit ParticleStore(double weight, StoreLayout layout = {}) : weight_(weight), layout_(layout) {
    require_positive("weight F_N (real molecules per simulated molecule)", weight);
    require_in_range("vibrational_modes", layout.vibrational_modes, 0, max_vibrational_modes);
  }

  [[nodiscard]] Index size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] double weight() const noexcept { return weight_; }
  [[nodiscard]] const StoreLayout& layout() const noexcept { return layout_; }
  [[nodiscard]] bool has_rotation() const noexcept { return layout_.rotational; }
  [[nodiscard]] int vibrational_modes() const noexcept { return layout_.vibrational_modes; }
  [[nodiscard]] bool multi_species() const noexcept { return layout_.multi_species; }

  // Columns [0, size()) are molecules; the arrays may hold spare capacity beyond.
  [[nodiscard]] double* position(Index i) noexcept { return x_.data() + 3 * i; }
  [[nodiscard]] const double* position(Index i) const noexcept { return x_.data() + 3 * i; }
  [[nodiscard]] double* velocity(Index i) noexcept { return v_.data() + 3 * i; }
  [[nodiscard]] const double* velocity(Index i) const noexcept { return v_.data() + 3 * i; }
  [[nodiscard]] Vec3 position_vec(Index i) const noexcept {
    return Vec3(position(i)[0], position(i)[1], position(i)[2]);
  }
  [[nodiscard]] Vec3 velocity_vec(Index i) const noexcept {
    return Vec3(velocity(i)[0], velocity(i)[1], velocity(i)[2]);
  }
  /// Whole arrays (3 x capacity): use leftCols(size()).
  [[nodiscard]] Array3X& positions() noexcept { return x_; }
  [[nodiscard]] Array3X& velocities() noexcept { return v_; }
  [[nodiscard]] const Array3X& positions() const noexcept { return x_; }
  [[nodiscard]] const Array3X& velocities() const noexcept { return v_; }

  [[nodiscard]] std::uint32_t cell(Index i) const noexcept { return cell_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] std::uint32_t* cells() noexcept { return cell_.data(); }
  [[nodiscard]] const std::uint32_t* cells() const noexcept { return cell_.data(); }
  [[nodiscard]] int species(Index i) const noexcept {
    return layout_.multi_species ? species_[static_cast<std::size_t>(i)] : 0;
  }
  void set_species(Index i, int s) noexcept {
    if (layout_.multi_species) species_[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(s);
  }
  /// Rotational energy [J]; nullptr when the store holds none.
  [[nodiscard]] double* rotational_energy(Index i) noexcept { return layout_.rotational ? e_rot_.data() + i : nullptr; }
  [[nodiscard]] double rotational_energy_of(Index i) const noexcept {
    return layout_.rotational ? e_rot_[static_cast<std::size_t>(i)] : 0.0;
  }
  /// Vibrational levels of molecule i (vibrational_modes() entries); nullptr when none.
  [[nodiscard]] std::uint16_t* vibrational_levels(Index i) noexcept {
    return layout_.vibrational_modes > 0 ? vib_.data() + i * layout_.vibrational_modes : nullptr;
  }
  [[nodiscard]] const std::uint16_t* vibrational_levels(Index i) const noexcept {
    return layout_.vibrational_modes > 0 ? vib_.data() + i * layout_.vibrational_modes : nullptr;
  }

  void reserve(Index n) {
    if (n <= capacity_) return;
    capacity_ = n;
    x_.conservativeResize(3, n);
    v_.conservativeResize(3, n);
    cell_.resize(static_cast<std::size_t>(n));
    if (layout_.rotational) e_rot_.resize(static_cast<std::size_t>(n));
    if (layout_.vibrational_modes > 0) vib_.resize(static_cast<std::size_t>(n * layout_.vibrational_modes));
    if (layout_.multi_species) species_.resize(static_cast<std::size_t>(n));
  }

  /// Appends a molecule; returns its index.
  Index insert(const Molecule& m) {
    if (size_ == capacity_) reserve(std::max<Index>(16, 2 * capacity_));
    const Index i = size_++;
    store(i, m);
    return i;
  }
  Index insert(const Vec3& x, const Vec3& v, int species_index = 0, std::uint32_t cell_index = 0) {
    Molecule m;
    for (int d = 0; d < 3; ++d) {
      m.x[d] = x[d];
      m.v[d] = v[d];
    }
    m.species = static_cast<std::uint8_t>(species_index);
    m.cell = cell_index;
    return insert(m);
  }
  /// Grows or shrinks to n molecules (new ones uninitialised).
  void resize(Index n) {
    reserve(n);
    size_ = n;
  }
  /// Removes molecule i without leaving a hole: the last molecule takes its place.
  void remove(Index i) noexcept {
    const Index last = size_ - 1;
    if (i != last) store(i, load(last));
    --size_;
  }
  void clear() noexcept { size_ = 0; }

  [[nodiscard]] Molecule load(Index i) const noexcept {
    Molecule m;
    std::memcpy(m.x, position(i), sizeof m.x);
    std::memcpy(m.v, velocity(i), sizeof m.v);
    m.cell = cell_[static_cast<std::size_t>(i)];
    if (layout_.rotational) m.e_rot = e_rot_[static_cast<std::size_t>(i)];
    if (layout_.multi_species) m.species = species_[static_cast<std::size_t>(i)];
    for (int k = 0; k < layout_.vibrational_modes; ++k) m.vib[static_cast<std::size_t>(k)] = vibrational_levels(i)[k];
    return m;
  }
  void store(Index i, const Molecule& m) noexcept {
    std::memcpy(position(i), m.x, sizeof m.x);
    std::memcpy(velocity(i), m.v, sizeof m.v);
    cell_[static_cast<std::size_t>(i)] = m.cell;
    if (layout_.rotational) e_rot_[static_cast<std::size_t>(i)] = m.e_rot;
    if (layout_.multi_species) species_[static_cast<std::size_t>(i)] = m.species;
    for (int k = 0; k < layout_.vibrational_modes; ++k) vibrational_levels(i)[k] = m.vib[static_cast<std::size_t>(k)];
  }
  /// Writes m at i and returns the molecule that was there (one step of a cycle).
  Molecule exchange(Index i, const Molecule& m) noexcept {
    Molecule old = load(i);
    store(i, m);
    return old;
  }

  /// Bytes held per molecule by the arrays this layout needs.
  [[nodiscard]] double bytes_per_molecule() const noexcept {
    double b = 6 * sizeof(double) + sizeof(std::uint32_t);
    if (layout_.rotational) b += sizeof(double);
    if (layout_.multi_species) b += 1;
    b += layout_.vibrational_modes * sizeof(std::uint16_t);
    return b;
  }

 private:
  double weight_;
  StoreLayout layout_;
  Index size_ = 0, capacity_ = 0;
  Array3X x_, v_;
  std::vector<std::uint32_t> cell_;
  std::vector<double> e_rot_;
  std::vector<std::uint16_t> vib_;
  std::vector<std::uint8_t> species_;
};

/// Offsets of each cell's members after sort_by_cell: cell c holds [start[c], start[c+1]).
struct CellIndex {
  std::vector<std::uint32_t> start;  ///< ncells + 1 offsets
  std::vector<std::uint32_t> next;   ///< scratch of the sort (one per cell)
  [[nodiscard]] std::uint32_t begin(std::uint32_t c) const noexcept { return start[c]; }
  [[nodiscard]] std::uint32_t end(std::uint32_t c) const noexcept { return start[c + 1]; }
  [[nodiscard]] std::uint32_t count(std::uint32_t c) const noexcept { return start[c + 1] - start[c]; }
};

namespace detail {
// In-place American-flag pass: permutes [first, last) of the store so that molecules whose
// bucket(cell) is b lie in [bucket_start[b], bucket_start[b+1]). `next` is scratch with one
// entry per bucket. Cycle-leader: each misplaced molecule is written once.
template <class BucketOf>
void american_flag_pass(ParticleStore& s, const std::uint32_t* bucket_start, std::uint32_t* next,
                        std::uint32_t n_buckets, BucketOf bucket_of) {
  const std::uint32_t* key = s.cells();
  for (std::uint32_t b = 0; b < n_buckets; ++b) next[b] = bucket_start[b];
  for (std::uint32_t b = 0; b < n_buckets; ++b) {
    const std::uint32_t end = bucket_start[b + 1];
    for (std::uint32_t i = next[b]; i < end; i = ++next[b]) {
      std::uint32_t k = bucket_of(key[i]);
      if (k == b) continue;
      Molecule held = s.load(i);
      do {
        std::uint32_t& nk = next[k];
        while (bucket_of(key[nk]) == k) ++nk;  // skip molecules already in place
        held = s.exchange(nk, held);
        ++nk;
        k = bucket_of(held.cell);
      } while (k != b);
      s.store(i, held);
    }
  }
}
}  // namespace detail

/// Counting sort of the store by cell key, in place, with no per-molecule scratch.
/// Molecules whose cell is removed_cell (or >= ncells) are dropped. The result depends only
/// on the input order, never on the thread count: the first level partitions into a fixed
/// set of cell blocks (serial), the second sorts each block (blocks in parallel).
inline void sort_by_cell(ParticleStore& s, std::uint32_t ncells, CellIndex& index) {
  require(ncells > 0, "sort_by_cell needs at least one cell");
  const auto n = static_cast<std::uint32_t>(s.size());
  const std::uint32_t* key = s.cells();
  auto& start = index.start;
  start.assign(ncells + 2, 0);
  index.next.resize(ncells + 1);
  // Histogram (bucket ncells collects removed molecules).
  for (std::uint32_t i = 0; i < n; ++i) ++start[std::min(key[i], ncells) + 1];
  for (std::uint32_t c = 0; c <= ncells; ++c) start[c + 1] += start[c];

  // Blocks of 2^shift cells, at most ~256 of them (a fixed function of ncells).
  const unsigned shift = ncells > 256 ? static_cast<unsigned>(std::bit_width((ncells - 1) / 256)) : 0u;
  const std::uint32_t n_blocks = ((ncells - 1) >> shift) + 1;
  std::vector<std::uint32_t> block_start(n_blocks + 2), block_next(n_blocks + 1);
  for (std::uint32_t b = 0; b < n_blocks; ++b) block_start[b] = start[b << shift];
  block_start[n_blocks] = start[ncells];
  block_start[n_blocks + 1] = n;
  detail::american_flag_pass(s, block_start.data(), block_next.data(), n_blocks + 1,
                             [=](std::uint32_t k) { return k >= ncells ? n_blocks : k >> shift; });

  const auto nb = static_cast<long long>(n_blocks);
#pragma omp parallel for schedule(dynamic, 1) if (n > parallel_threshold)
  for (long long bl = 0; bl < nb; ++bl) {
    const auto b = static_cast<std::uint32_t>(bl);
    const std::uint32_t c0 = b << shift, c1 = std::min(ncells, (b + 1) << shift);
    detail::american_flag_pass(s, start.data() + c0, index.next.data() + c0, c1 - c0,
                               [=](std::uint32_t k) { return k - c0; });
  }
  s.resize(start[ncells]);  // drop removed molecules
  start.resize(ncells + 1);
}

}  // namespace regolith::gas
