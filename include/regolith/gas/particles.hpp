// Structure-of-arrays store of simulated molecules and its sort by cell
// (Bajpai et al. 2024, section II A: each simulated molecule stands for F_N real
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
#include "regolith/core/parallel.hpp"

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
/// work (and far more on oversubscribed cores, where a descheduled thread stalls the barrier).
inline constexpr long long parallel_threshold = 16384;

/// Thread t's share [first, last) of a range of groups (cells, sort blocks) whose molecules
/// are contiguous, group g holding [start[g], start[g + 1]): the groups whose molecules
/// begin in [total t / nt, total (t + 1) / nt), so that thread t works on the same slice of
/// the store as in the static split of the move. Keeping a molecule on one core from move
/// to sort to collision matters more than load balance on the 2-core reference machine: a
/// line written by one core and read by the other costs a transfer (docs/performance-gas.md).
inline std::pair<std::uint32_t, std::uint32_t> population_share(const std::uint32_t* start, std::uint32_t groups, int t,
                                                                int nt) noexcept {
  const std::uint64_t total = start[groups] - start[0];
  auto cut = [&](int k) -> std::uint32_t {
    if (k >= nt) return groups;
    const auto at =
        static_cast<std::uint32_t>(start[0] + total * static_cast<std::uint64_t>(k) / static_cast<std::uint64_t>(nt));
    return static_cast<std::uint32_t>(std::lower_bound(start, start + groups, at) - start);
  };
  return {t == 0 ? 0u : cut(t), cut(t + 1)};
}

/// Most molecules a store may hold: the cell index of a sorted store keeps 32-bit offsets
/// (CellIndex::start), so a larger store could not be sorted by cell.
inline constexpr Index max_store_molecules = std::numeric_limits<std::uint32_t>::max();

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
  /// Species indices (nullptr for a single-species store).
  [[nodiscard]] std::uint8_t* species_data() noexcept { return layout_.multi_species ? species_.data() : nullptr; }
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
    // A count from a computation gone wrong (a negative difference, a cast of a huge double)
    // is refused by name before Eigen or std::vector turn it into bad_alloc or length_error.
    require_count("molecules to reserve", n, 0, max_store_molecules);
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
    // Doubling stops at the limit; one more past it is refused by reserve().
    if (size_ == capacity_)
      reserve(capacity_ < max_store_molecules ? std::min(max_store_molecules, std::max<Index>(16, 2 * capacity_))
                                              : capacity_ + 1);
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
    require_count("molecule count", n, 0, max_store_molecules);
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
/// Per-thread scratch of the block sort: one block's molecules (a few thousand).
struct SortScratch {
  std::vector<double> x, v, e_rot;
  std::vector<std::uint32_t> cell, next;
  std::vector<std::uint16_t> vib;
  std::vector<std::uint8_t> species;
};

struct CellIndex {
  std::vector<std::uint32_t> start;  ///< ncells + 1 offsets
  std::vector<SortScratch> scratch;  ///< one per thread
  std::vector<Molecule> moving;      ///< molecules that change block in a sort
  /// per chunk of positions: (position, home block) of the molecules that change block
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> misplaced;
  [[nodiscard]] std::uint32_t begin(std::uint32_t c) const noexcept { return start[c]; }
  [[nodiscard]] std::uint32_t end(std::uint32_t c) const noexcept { return start[c + 1]; }
  [[nodiscard]] std::uint32_t count(std::uint32_t c) const noexcept { return start[c + 1] - start[c]; }
};

namespace detail {
// Moves every molecule into the bucket range that its key names: positions
// [bucket_start[b], bucket_start[b+1]) must end up holding exactly the molecules of bucket b.
// After a DSMC move only the few molecules that crossed a bucket edge are misplaced, and a
// misplaced molecule's position is a "hole" of the bucket it sits in. Pairing, per bucket,
// the k-th incoming molecule (by position) with the k-th hole gives a permutation of the
// misplaced set alone, which is applied as a gather into scratch and a scatter back:
// independent copies (no chains of dependent cache misses), parallel in both phases, and the
// pairing depends only on positions, so the result is the same for any thread count.
template <class BucketOf>
void exchange_misplaced(ParticleStore& s, const std::uint32_t* bucket_start, std::uint32_t n_buckets,
                        BucketOf bucket_of, std::vector<Molecule>& moving,
                        std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>>& found) {
  const std::uint32_t* key = s.cells();
  const auto n = static_cast<std::uint32_t>(s.size());
  const int chunks = n > parallel_threshold ? std::max(1, max_threads()) : 1;
  // Misplaced positions of each chunk of positions, ascending: (position, home bucket).
  found.resize(static_cast<std::size_t>(chunks));  // kept between sorts: no regrowth each step
#ifdef _OPENMP
#pragma omp parallel for schedule(static, 1) num_threads(chunks) if (chunks > 1)
#endif
  for (int t = 0; t < chunks; ++t) {
    const auto lo = static_cast<std::uint32_t>(static_cast<std::uint64_t>(n) * t / chunks);
    const auto hi = static_cast<std::uint32_t>(static_cast<std::uint64_t>(n) * (t + 1) / chunks);
    auto& out = found[static_cast<std::size_t>(t)];
    out.clear();
    // The bucket whose range holds lo (ranges are ascending; empty ones are skipped).
    auto home =
        static_cast<std::uint32_t>(std::upper_bound(bucket_start, bucket_start + n_buckets + 1, lo) - bucket_start) - 1;
    // Branch-free test: every position is written to a small buffer and the count
    // advanced by the comparison (8% are misplaced: a branch would mispredict), bucket by
    // bucket, the buffer flushed when full.
    constexpr std::uint32_t buffer_size = 1024;
    std::array<std::pair<std::uint32_t, std::uint32_t>, buffer_size> buffer;
    std::uint32_t i = lo;
    while (i < hi) {
      while (i >= bucket_start[home + 1]) ++home;
      const std::uint32_t end = std::min(hi, bucket_start[home + 1]);
      while (i < end) {
        const std::uint32_t stop = std::min(end, i + buffer_size);
        std::uint32_t m = 0;
        for (; i < stop; ++i) {
          buffer[m] = {i, home};
          m += static_cast<std::uint32_t>(bucket_of(key[i]) != home);
        }
        out.insert(out.end(), buffer.begin(), buffer.begin() + m);
      }
    }
  }
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  if (total == 0) return;
  // Pairing as a parallel counting sort by bucket: chunk t counts its incoming molecules
  // and holes per bucket, the offsets run bucket by bucket and, inside a bucket, chunk by
  // chunk, and each chunk scatters its own entries. Chunks hold ascending positions, so
  // every bucket's lists come out in ascending position whatever the number of chunks.
  const std::size_t nb1 = std::size_t{n_buckets} + 1, nch = static_cast<std::size_t>(chunks);
  std::vector<std::uint32_t> in_at(nb1 * nch, 0), hole_at(nb1 * nch, 0);  // [bucket][chunk]
  std::vector<std::uint32_t> source(total), target(total);
#ifdef _OPENMP
#pragma omp parallel num_threads(chunks) if (chunks > 1 && total > 4096)
#endif
  {
#ifdef _OPENMP
#pragma omp for schedule(static, 1)
#endif
    for (int t = 0; t < chunks; ++t)
      for (const auto& [i, h] : found[static_cast<std::size_t>(t)]) {
        ++in_at[bucket_of(key[i]) * nch + static_cast<std::size_t>(t)];
        ++hole_at[h * nch + static_cast<std::size_t>(t)];
      }
#ifdef _OPENMP
#pragma omp single
#endif
    {
      std::uint32_t a = 0, b = 0;
      for (std::size_t k = 0; k < nb1 * nch; ++k) {
        const std::uint32_t ca = in_at[k], cb = hole_at[k];
        in_at[k] = a;
        hole_at[k] = b;
        a += ca;
        b += cb;
      }
    }
#ifdef _OPENMP
#pragma omp for schedule(static, 1)
#endif
    for (int t = 0; t < chunks; ++t)
      for (const auto& [i, h] : found[static_cast<std::size_t>(t)]) {
        source[in_at[bucket_of(key[i]) * nch + static_cast<std::size_t>(t)]++] = i;
        target[hole_at[h * nch + static_cast<std::size_t>(t)]++] = i;
      }
  }
  moving.resize(total);
  const auto m = static_cast<long long>(total);
#ifdef _OPENMP
#pragma omp parallel if (m > 4096)
#endif
  {
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (long long j = 0; j < m; ++j) moving[static_cast<std::size_t>(j)] = s.load(source[static_cast<std::size_t>(j)]);
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (long long j = 0; j < m; ++j) s.store(target[static_cast<std::size_t>(j)], moving[static_cast<std::size_t>(j)]);
  }
}
}  // namespace detail

namespace detail {
// Stable counting sort of molecules [first, first + m), all with cells in [c0, c0 + ncb),
// through a scratch copy: writes are independent (no dependent-miss chains), and a block
// fits in the L2 cache.
inline void sort_block(ParticleStore& s, std::uint32_t first, std::uint32_t m, std::uint32_t c0, std::uint32_t ncb,
                       std::uint32_t* cell_start, SortScratch& w) {
  const std::uint32_t* key = s.cells() + first;
  // The block's own histogram: its keys are in cache, and blocks write disjoint offsets.
  w.next.assign(ncb, 0);
  for (std::uint32_t i = 0; i < m; ++i) ++w.next[key[i] - c0];
  std::uint32_t offset = 0;
  for (std::uint32_t c = 0; c < ncb; ++c) {
    const std::uint32_t count = w.next[c];
    cell_start[c] = first + offset;
    w.next[c] = offset;
    offset += count;
  }
  if (m == 0) return;
  const std::size_t mm = m;
  w.x.resize(3 * mm);
  w.v.resize(3 * mm);
  w.cell.resize(mm);
  double* x = s.position(first);
  double* v = s.velocity(first);
  const bool rot = s.has_rotation(), multi = s.multi_species();
  const int modes = s.vibrational_modes();
  if (rot) w.e_rot.resize(mm);
  if (multi) w.species.resize(mm);
  if (modes > 0) w.vib.resize(mm * static_cast<std::size_t>(modes));
  double* er = rot ? s.rotational_energy(first) : nullptr;
  std::uint8_t* sp = multi ? s.species_data() + first : nullptr;
  std::uint16_t* vb = modes > 0 ? s.vibrational_levels(first) : nullptr;
  for (std::uint32_t i = 0; i < m; ++i) {
    const std::uint32_t d = w.next[key[i] - c0]++;
    std::memcpy(&w.x[3 * d], x + 3 * i, 3 * sizeof(double));
    std::memcpy(&w.v[3 * d], v + 3 * i, 3 * sizeof(double));
    w.cell[d] = key[i];
    if (rot) w.e_rot[d] = er[i];
    if (multi) w.species[d] = sp[i];
    for (int k = 0; k < modes; ++k) w.vib[d * modes + k] = vb[i * modes + k];
  }
  std::memcpy(x, w.x.data(), 3 * mm * sizeof(double));
  std::memcpy(v, w.v.data(), 3 * mm * sizeof(double));
  std::memcpy(s.cells() + first, w.cell.data(), mm * sizeof(std::uint32_t));
  if (rot) std::memcpy(er, w.e_rot.data(), mm * sizeof(double));
  if (multi) std::memcpy(sp, w.species.data(), mm);
  if (modes > 0) std::memcpy(vb, w.vib.data(), mm * static_cast<std::size_t>(modes) * sizeof(std::uint16_t));
}
}  // namespace detail

/// Counting sort of the store by cell key, in place apart from one block of scratch per
/// thread and the molecules that change block. Molecules whose cell is removed_cell (or >=
/// ncells) are dropped. Two levels: the molecules that crossed a block edge are exchanged into
/// blocks of 2^b cells (>= 4000 molecules and >= one neighbour stride: after a DSMC move only
/// a few percent are misplaced; exchange_misplaced, parallel), then each block is
/// counting-sorted through its scratch, blocks in parallel. Blocks depend only on the
/// cell count and the mean population, so the result never depends on the thread count.
/// neighbour_stride: the largest index distance between neighbouring cells of the grid
/// (nx * ny for a 3D grid numbered x fastest); blocks span at least one such stride so
/// that a molecule crosses a block edge only by a move across one of its faces.
inline void sort_by_cell(ParticleStore& s, std::uint32_t ncells, CellIndex& index, std::uint32_t neighbour_stride = 1) {
  require(ncells > 0, "sort_by_cell needs at least one cell");
  const auto n = static_cast<std::uint32_t>(s.size());
  const std::uint32_t* key = s.cells();
  auto& start = index.start;
  start.resize(ncells + 1);

  const std::uint32_t per_cell = std::max<std::uint32_t>(1, n / ncells);
  const std::uint32_t cells_per_block =
      std::min(std::bit_ceil(ncells),
               std::max(std::bit_ceil(neighbour_stride), std::bit_floor(std::max<std::uint32_t>(1, 4096 / per_cell))));
  const auto shift = static_cast<unsigned>(std::countr_zero(cells_per_block));
  const std::uint32_t n_blocks = ((ncells - 1) >> shift) + 1;
  auto block_of = [=](std::uint32_t k) { return k >= ncells ? n_blocks : k >> shift; };
  // Histogram of blocks (bucket n_blocks collects removed molecules): integer sums of
  // per-thread counts, so the same for any thread count.
  std::vector<std::uint32_t> block_start(n_blocks + 2, 0);
#ifdef _OPENMP
#pragma omp parallel if (n > parallel_threshold)
#endif
  {
    // Four interleaved counters per block: consecutive molecules mostly share a block, and
    // one counter would chain every increment through a store and a reload.
    const std::size_t nb1 = std::size_t{n_blocks} + 1;
    std::vector<std::uint32_t> local(4 * nb1, 0);
    const auto nn = static_cast<long long>(n);
#ifdef _OPENMP
#pragma omp for schedule(static) nowait
#endif
    for (long long i = 0; i < nn; ++i) ++local[static_cast<std::size_t>(i & 3) * nb1 + block_of(key[i])];
#ifdef _OPENMP
#pragma omp critical(regolith_gas_sort_histogram)
#endif
    for (std::uint32_t b = 0; b <= n_blocks; ++b)
      block_start[b + 1] += local[b] + local[nb1 + b] + local[2 * nb1 + b] + local[3 * nb1 + b];
  }
  for (std::uint32_t b = 0; b <= n_blocks; ++b) block_start[b + 1] += block_start[b];
  detail::exchange_misplaced(s, block_start.data(), n_blocks + 1, block_of, index.moving, index.misplaced);

  index.scratch.resize(static_cast<std::size_t>(max_threads()));
  const auto nb = static_cast<long long>(n_blocks);
  auto sort_blocks = [&](std::uint32_t b0, std::uint32_t b1, SortScratch& w) {
    for (std::uint32_t b = b0; b < b1; ++b) {
      const std::uint32_t c0 = b << shift, c1 = std::min(ncells, (b + 1) << shift);
      detail::sort_block(s, block_start[b], block_start[b + 1] - block_start[b], c0, c1 - c0, start.data() + c0, w);
    }
  };
#ifdef _OPENMP
  if (n > parallel_threshold && max_threads() > 1) {
#pragma omp parallel
    {
      const auto [b0, b1] = population_share(block_start.data(), static_cast<std::uint32_t>(nb), omp_get_thread_num(),
                                             omp_get_num_threads());
      sort_blocks(b0, b1, index.scratch[static_cast<std::size_t>(omp_get_thread_num())]);
    }
  } else
#endif
  {
    sort_blocks(0, static_cast<std::uint32_t>(nb), index.scratch[0]);
  }
  start[ncells] = block_start[n_blocks];
  s.resize(block_start[n_blocks]);  // drop removed molecules
}

}  // namespace regolith::gas
