// Neighbour search for the DEM (Bajpai et al. 2024 Fig. 2(b), step 1): cell-linked
// lists and a half Verlet list with a skin (Verlet 1967), rebuilt only when some grain has
// moved more than half the skin since the last build, so no pair can come into contact
// unseen. Radii may differ: pair (i, j) is listed when |x_i - x_j| < R_i + R_j + skin, with
// cells at least 2 R_max + skin wide.
//
// Two binnings. The dense grid covers the whole Domain and is coarsened to at most
// max(64, 2N) cells; in a dilute spray over a plume-sized box that makes cells of ~0.5 m
// holding dozens of grains, so most pair tests are of grains far apart. The sparse grid keeps cells at
// the true 2 R_max + skin and stores only the occupied ones: grains sorted by a 64-bit cell
// key (21 bits per axis, z-major like the dense index), the neighbour cells of each
// occupied cell found once per build in an open-addressing hash of the keys. Where the
// dense grid needs no coarsening both give the same cells and the same member order, and
// NeighborSearch::automatic keeps the dense one there (dense beds bitwise unchanged).
// The list itself does not depend on the binning: rows hold every j > i within the
// cut-off, sorted.
//
// The list is a half list in CSR form, row i holding partners j > i in increasing order,
// plus its transpose (for each j, the entries that name it), so that a pair force is
// computed once and its reaction gathered per grain in a fixed order: race-free and
// bitwise identical for any thread count.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/grain/grains.hpp"

namespace regolith::grain {

namespace detail {
inline constexpr Index parallel_min_grains = 2048;

/// Runs body(begin, end, thread) over contiguous static chunks of [0, n): in parallel for
/// large n, serially (no OpenMP overhead) for small n.
template <class Body>
void parallel_chunks(Index n, Body&& body) {
#ifdef _OPENMP
  if (n >= parallel_min_grains && omp_get_max_threads() > 1) {
#pragma omp parallel
    {
      const Index t = omp_get_thread_num(), nt = omp_get_num_threads();
      body(n * t / nt, n * (t + 1) / nt, static_cast<int>(t));
    }
    return;
  }
#endif
  body(Index{0}, n, 0);
}
}  // namespace detail

/// The simulation box: lo..hi [m], periodic or not per axis. Non-periodic axes only bound
/// the cell grid (grains beyond it are binned into the edge cells, still found).
struct Domain {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Ones();
  std::array<bool, 3> periodic{false, false, false};

  void validate() const {
    for (int d = 0; d < 3; ++d) require_greater("domain extent hi - lo [m]", hi[d] - lo[d], 0.0);
  }
  [[nodiscard]] Vec3 length() const { return hi - lo; }
  [[nodiscard]] bool any_periodic() const { return periodic[0] || periodic[1] || periodic[2]; }
};

/// Minimum-image separation x_i - x_j on periodic axes.
struct MinimumImage {
  std::array<double, 3> length{0, 0, 0}, inv_length{0, 0, 0};
  std::array<bool, 3> periodic{false, false, false};
  bool any = false;

  MinimumImage() = default;
  explicit MinimumImage(const Domain& dom) : periodic(dom.periodic), any(dom.any_periodic()) {
    for (int d = 0; d < 3; ++d) length[d] = dom.hi[d] - dom.lo[d], inv_length[d] = 1.0 / length[d];
  }
  /// Valid for |dx| < 1.5 L: positions are wrapped at each list build and move less than
  /// the skin between builds. (Branches, not nearbyint: that is a libm call without SSE4.1.)
  void apply(double* dx) const noexcept {
    if (!any) return;
    for (int d = 0; d < 3; ++d) {
      if (!periodic[d]) continue;
      if (dx[d] > 0.5 * length[d])
        dx[d] -= length[d];
      else if (dx[d] < -0.5 * length[d])
        dx[d] += length[d];
    }
  }
};

/// How the cell grid bins the grains (DemSettings::neighbor_search).
enum class NeighborSearch {
  automatic,  ///< dense while cells 2 R_max + skin wide over the Domain number at most max(64, 2N), else sparse
  dense,      ///< every cell of the Domain, coarsened to at most max(64, 2N) cells
  sparse,     ///< only the occupied cells, 2 R_max + skin wide, looked up by a hash of their key
};

/// Largest speed |v| of the grains [m/s] (for the skin policy).
[[nodiscard]] inline double max_speed(const Grains& g) {
  const double* v = g.v_data();
  double s = 0.0;
  for (Index i = 0; i < g.size(); ++i)
    s = std::max(s, v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]);
  return std::sqrt(s);
}

/// Verlet skin [m] sized from the grains' speeds. The list is rebuilt when some grain has
/// moved more than half the skin, so a grain at v_max moving in a straight line keeps the
/// list valid for skin / (2 v_max dt) steps: skin = 2 K v_max dt for a target interval of K
/// steps, never below `floor` (which keeps slow or resting beds at their usual skin).
/// Accelerated grains only shorten the interval: the displacement check stays the safety.
[[nodiscard]] inline double speed_skin(double v_max, double dt, double rebuild_interval, double floor) {
  return std::max(floor, 2.0 * rebuild_interval * v_max * dt);
}

struct CheckpointAccess;  // grain/checkpoint.hpp

/// Uniform cell grid with sorted members: dense (every cell of the Domain, counting sort) or
/// sparse (occupied cells only, sorted by key; see NeighborSearch).
class CellGrid {
 public:
  void build(const Grains& g, const Domain& dom, double min_cell_size,
             NeighborSearch search = NeighborSearch::automatic) {
    require_positive("cell size [m]", min_cell_size);
    for (int d = 0; d < 3; ++d) {
      const double len = dom.hi[d] - dom.lo[d];
      n_[d] = static_cast<int>(std::clamp(std::floor(len / min_cell_size), 1.0, 1e6));
      periodic_[d] = dom.periodic[d];
      if (periodic_[d] && n_[d] < 3)
        regolith::detail::throw_invalid("periodic box length [m]", len, ">= 3 (2 R_max + skin) on each periodic axis");
    }
    // A box much larger than the grains' extent: coarsen (cells only get bigger) so that
    // there are at most ~2 cells per grain.
    const double limit = std::max(64.0, 2.0 * static_cast<double>(g.size()));
    sparse_ = search == NeighborSearch::sparse ||
              (search == NeighborSearch::automatic && static_cast<double>(n_[0]) * n_[1] * n_[2] > limit);
    while (!sparse_ && static_cast<double>(n_[0]) * n_[1] * n_[2] > limit) {
      int& widest = n_[static_cast<std::size_t>(std::max_element(n_.begin(), n_.end()) - n_.begin())];
      widest = std::max(3, widest / 2);
      if (n_[0] <= 3 && n_[1] <= 3 && n_[2] <= 3) break;
    }
    for (int d = 0; d < 3; ++d) {
      size_[d] = (dom.hi[d] - dom.lo[d]) / n_[d];
      lo_[d] = dom.lo[d];
    }
    if (sparse_) {
      build_sparse(g);
      return;
    }
    const Index n = g.size();
    cell_.resize(static_cast<std::size_t>(n));
    const double* x = g.x_data();
    for (Index i = 0; i < n; ++i) cell_[static_cast<std::size_t>(i)] = cell_of(x + 3 * i);
    const std::size_t nc = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
    start_.assign(nc + 1, 0);
    for (auto c : cell_) ++start_[static_cast<std::size_t>(c) + 1];
    for (std::size_t c = 0; c < nc; ++c) start_[c + 1] += start_[c];
    members_.resize(static_cast<std::size_t>(n));
    std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
    for (Index i = 0; i < n; ++i)
      members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_[static_cast<std::size_t>(i)])]++)] =
          static_cast<std::int32_t>(i);
  }

  /// Dense cell index of a point (dense grids only).
  [[nodiscard]] std::int32_t cell_of(const double* x) const noexcept {
    std::array<int, 3> c{};
    for (int d = 0; d < 3; ++d) {
      int k = static_cast<int>(std::floor((x[d] - lo_[d]) / size_[d]));
      if (periodic_[d]) {
        k %= n_[d];
        if (k < 0) k += n_[d];
      } else {
        k = std::clamp(k, 0, n_[d] - 1);
      }
      c[d] = k;
    }
    return static_cast<std::int32_t>((c[2] * n_[1] + c[1]) * n_[0] + c[0]);
  }
  /// Cell of grain i at the last build.
  [[nodiscard]] std::int32_t cell(Index i) const { return cell_[static_cast<std::size_t>(i)]; }
  /// Grains in cell order (a cell's members contiguous).
  [[nodiscard]] const std::vector<std::int32_t>& members() const { return members_; }

  /// The distinct cells adjacent to (and including) cell c, in a fixed order.
  int neighbours(std::int32_t c, std::array<std::int32_t, 27>& out) const {
    if (sparse_) {
      const auto b = static_cast<std::size_t>(27 * c);
      const int count = nb_count_[static_cast<std::size_t>(c)];
      std::copy(nb_.begin() + static_cast<std::ptrdiff_t>(b), nb_.begin() + static_cast<std::ptrdiff_t>(b) + count,
                out.begin());
      return count;
    }
    const int cx = c % n_[0], cy = (c / n_[0]) % n_[1], cz = c / (n_[0] * n_[1]);
    int count = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          std::array<int, 3> k{cx + dx, cy + dy, cz + dz};
          bool ok = true;
          for (int d = 0; d < 3; ++d) {
            if (k[d] < 0 || k[d] >= n_[d]) {
              if (!periodic_[d]) ok = false;
              k[d] = (k[d] + n_[d]) % n_[d];
            }
          }
          if (ok)
            out[static_cast<std::size_t>(count++)] = static_cast<std::int32_t>((k[2] * n_[1] + k[1]) * n_[0] + k[0]);
        }
    // distinct by construction: periodic axes have >= 3 cells, others skip the outside
    return count;
  }
  /// The cells of the last build that can hold a grain within one cell width of point x
  /// (the 27 around x's cell: all of them on a dense grid, the occupied ones on a sparse
  /// one, where x's own cell need not be occupied); the query for a grain inserted after
  /// the build.
  int neighbours_of_point(const double* x, std::array<std::int32_t, 27>& out) const {
    if (sparse_) return occupied_around(key_of(x), out.data());
    return neighbours(cell_of(x), out);
  }
  [[nodiscard]] std::int32_t begin(std::int32_t c) const { return start_[static_cast<std::size_t>(c)]; }
  [[nodiscard]] std::int32_t end(std::int32_t c) const { return start_[static_cast<std::size_t>(c) + 1]; }
  /// True when the last build binned sparsely.
  [[nodiscard]] bool sparse() const noexcept { return sparse_; }
  /// Cells of the last build: all of the dense grid, or the occupied ones.
  [[nodiscard]] Index cell_count() const noexcept { return static_cast<Index>(start_.size()) - 1; }
  /// Cell edge lengths [m] of the last build.
  [[nodiscard]] const std::array<double, 3>& cell_size() const noexcept { return size_; }

 private:
  // 21 bits per axis: cell coordinates in [-2^20, 2^20) on non-periodic axes (grains beyond
  // that, > 10^6 cells from the Domain, share the edge cells, which keeps adjacency: the
  // clamp is monotone), [0, n) on periodic ones (n <= 10^6).
  static constexpr std::int64_t key_bias = std::int64_t{1} << 20;
  static constexpr std::uint64_t key_mask = (std::uint64_t{1} << 21) - 1;

  [[nodiscard]] std::uint64_t key_of(const double* x) const noexcept {
    std::uint64_t key = 0;
    for (int d = 2; d >= 0; --d) {
      const auto ud = static_cast<std::size_t>(d);
      double f = std::floor((x[d] - lo_[ud]) / size_[ud]);
      f = f >= -static_cast<double>(key_bias) ? std::min(f, static_cast<double>(key_bias - 1))
                                              : -static_cast<double>(key_bias);  // also NaN
      auto k = static_cast<std::int64_t>(f);
      if (periodic_[ud]) {
        k %= n_[ud];
        if (k < 0) k += n_[ud];
      }
      key = (key << 21) | static_cast<std::uint64_t>(k + key_bias);
    }
    return key;
  }
  [[nodiscard]] static std::size_t hash(std::uint64_t key, int bits) noexcept {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - bits));
  }
  [[nodiscard]] std::int32_t lookup(std::uint64_t key) const noexcept {
    const std::size_t mask = table_.size() - 1;
    for (std::size_t h = hash(key, table_bits_);; h = (h + 1) & mask) {
      const std::int32_t c = table_[h];
      if (c < 0 || cell_keys_[static_cast<std::size_t>(c)] == key) return c;
    }
  }

  // Occupied cells in key order (z, then y, then x: the dense grid's order where it is not
  // coarsened), members of a cell in grain order; each cell's occupied neighbours listed
  // once, so that the two passes of the list build only copy them.
  void build_sparse(const Grains& g) {
    const Index n = g.size();
    const double* x = g.x_data();
    std::vector<std::pair<std::uint64_t, std::int32_t>> keyed(static_cast<std::size_t>(n));
    detail::parallel_chunks(n, [&](Index b, Index e, int) {
      for (Index i = b; i < e; ++i)
        keyed[static_cast<std::size_t>(i)] = {key_of(x + 3 * i), static_cast<std::int32_t>(i)};
    });
    std::sort(keyed.begin(), keyed.end());
    cell_.resize(static_cast<std::size_t>(n));
    members_.resize(static_cast<std::size_t>(n));
    cell_keys_.clear();
    start_.clear();
    for (std::size_t m = 0; m < keyed.size(); ++m) {
      if (m == 0 || keyed[m].first != keyed[m - 1].first) {
        cell_keys_.push_back(keyed[m].first);
        start_.push_back(static_cast<std::int32_t>(m));
      }
      members_[m] = keyed[m].second;
      cell_[static_cast<std::size_t>(keyed[m].second)] = static_cast<std::int32_t>(cell_keys_.size()) - 1;
    }
    start_.push_back(static_cast<std::int32_t>(n));
    const std::size_t nc = cell_keys_.size();
    table_bits_ = 4;
    while ((std::size_t{1} << table_bits_) < 2 * nc) ++table_bits_;  // load factor <= 1/2
    table_.assign(std::size_t{1} << table_bits_, -1);
    const std::size_t mask = table_.size() - 1;
    for (std::size_t c = 0; c < nc; ++c) {
      std::size_t h = hash(cell_keys_[c], table_bits_);
      while (table_[h] >= 0) h = (h + 1) & mask;
      table_[h] = static_cast<std::int32_t>(c);
    }
    nb_.resize(27 * nc);
    nb_count_.resize(nc);
    detail::parallel_chunks(static_cast<Index>(nc), [&](Index b, Index e, int) {
      for (Index c = b; c < e; ++c) {
        const int count = occupied_around(cell_keys_[static_cast<std::size_t>(c)], nb_.data() + 27 * c);
        nb_count_[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(count);
      }
    });
  }

  // The occupied cells among the 27 around the cell of key `key` (occupied or not), in the
  // fixed (z, y, x) offset order; writes them to out and returns their count.
  int occupied_around(std::uint64_t key, std::int32_t* out) const noexcept {
    std::array<std::int64_t, 3> k{};
    for (int d = 0; d < 3; ++d)
      k[static_cast<std::size_t>(d)] = static_cast<std::int64_t>((key >> (21 * d)) & key_mask) - key_bias;
    int count = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::array<int, 3> step{dx, dy, dz};
          std::uint64_t nkey = 0;
          bool ok = true;
          for (int d = 2; d >= 0; --d) {
            const auto ud = static_cast<std::size_t>(d);
            std::int64_t q = k[ud] + step[ud];
            if (periodic_[ud])
              q = (q + n_[ud]) % n_[ud];  // distinct: periodic axes have >= 3 cells
            else if (q < -key_bias || q >= key_bias)
              ok = false;
            nkey = (nkey << 21) | static_cast<std::uint64_t>(q + key_bias);
          }
          if (!ok) continue;
          const std::int32_t slot = lookup(nkey);
          if (slot >= 0) out[count++] = slot;
        }
    return count;
  }

  friend struct CheckpointAccess;
  std::array<int, 3> n_{1, 1, 1};
  std::array<double, 3> size_{1, 1, 1}, lo_{0, 0, 0};
  std::array<bool, 3> periodic_{false, false, false};
  std::vector<std::int32_t> cell_, start_, members_;
  bool sparse_ = false;
  std::vector<std::uint64_t> cell_keys_;  // sparse: key of each occupied cell, increasing
  std::vector<std::int32_t> table_;       // sparse: open-addressing hash key -> cell (-1 empty)
  int table_bits_ = 4;
  std::vector<std::int32_t> nb_;  // sparse: 27 slots per cell, the first nb_count_ used
  std::vector<std::uint8_t> nb_count_;
};

/// Half Verlet list with transpose. Pairs of two frozen grains are never listed.
class VerletList {
 public:
  /// Builds the list for the current positions with the given skin [m].
  void build(const Grains& g, const Domain& dom, double skin, NeighborSearch search = NeighborSearch::automatic) {
    require_positive("Verlet skin [m]", skin);
    const Index n = g.size();
    skin_ = skin;
    image_ = MinimumImage(dom);
    double r_max = 0.0;
    for (Index i = 0; i < n; ++i) r_max = std::max(r_max, g.radius(i));
    offsets_.assign(static_cast<std::size_t>(n) + 1, 0);
    partners_.clear();
    x_build_ = g.positions();
    if (n == 0) {
      t_offsets_.assign(1, 0);
      t_entries_.clear();
      t_slot_.clear();
      return;
    }
    cells_.build(g, dom, 2.0 * r_max + skin, search);
    const double* x = g.x_data();
    const double* r = g.radius_data();
    const double* im = g.inv_mass_data();
    std::vector<std::int32_t> count(static_cast<std::size_t>(n), 0);
    // Two passes (count, fill) over the same deterministic visiting order.
    auto visit = [&](Index i, auto&& emit) {
      std::array<std::int32_t, 27> nb{};
      const int nn = cells_.neighbours(cells_.cell(i), nb);
      for (int c = 0; c < nn; ++c) {
        for (std::int32_t m = cells_.begin(nb[static_cast<std::size_t>(c)]);
             m < cells_.end(nb[static_cast<std::size_t>(c)]); ++m) {
          const std::int32_t j = cells_.members()[static_cast<std::size_t>(m)];
          if (j <= i) continue;
          if (im[i] == 0.0 && im[j] == 0.0) continue;
          double d[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
          image_.apply(d);
          const double cut = r[i] + r[j] + skin;
          if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut) emit(j);
        }
      }
    };
    detail::parallel_chunks(n, [&](Index b, Index e, int) {
      for (Index i = b; i < e; ++i) {
        std::int32_t c = 0;
        visit(i, [&](std::int32_t) { ++c; });
        count[static_cast<std::size_t>(i)] = c;
      }
    });
    for (Index i = 0; i < n; ++i)
      offsets_[static_cast<std::size_t>(i) + 1] =
          offsets_[static_cast<std::size_t>(i)] + count[static_cast<std::size_t>(i)];
    partners_.resize(static_cast<std::size_t>(offsets_.back()));
    detail::parallel_chunks(n, [&](Index b, Index e, int) {
      for (Index i = b; i < e; ++i) {
        std::int32_t* row = partners_.data() + offsets_[static_cast<std::size_t>(i)];
        std::int32_t k = 0;
        visit(i, [&](std::int32_t j) { row[k++] = j; });
        std::sort(row, row + k);
      }
    });
    // transpose: entries naming j as partner, in increasing entry order
    t_offsets_.assign(static_cast<std::size_t>(n) + 1, 0);
    for (auto j : partners_) ++t_offsets_[static_cast<std::size_t>(j) + 1];
    for (Index i = 0; i < n; ++i)
      t_offsets_[static_cast<std::size_t>(i) + 1] += t_offsets_[static_cast<std::size_t>(i)];
    t_entries_.resize(partners_.size());
    t_slot_.resize(partners_.size());
    std::vector<std::int32_t> fill(t_offsets_.begin(), t_offsets_.end() - 1);
    for (std::size_t k = 0; k < partners_.size(); ++k) {
      const std::int32_t m = fill[static_cast<std::size_t>(partners_[k])]++;
      t_entries_[static_cast<std::size_t>(m)] = static_cast<std::int32_t>(k);
      t_slot_[k] = m;
    }
  }

  /// True when some grain moved more than half the skin since the build (or the store
  /// changed size). Throws numerical_error on a non-finite position.
  [[nodiscard]] bool needs_rebuild(const Grains& g, long long step = 0) const {
    if (g.size() != x_build_.cols()) return true;
    const double limit = 0.25 * skin_ * skin_;
    double worst = 0.0;
    const Index n = g.size();
    const double* x = g.x_data();
    const double* xb = x_build_.data();
    Index bad = -1;
    for (Index i = 0; i < n; ++i) {
      double s = 0.0;
      for (int d = 0; d < 3; ++d) s += (x[3 * i + d] - xb[3 * i + d]) * (x[3 * i + d] - xb[3 * i + d]);
      if (!(s <= 1e300)) {
        bad = i;
        break;
      }
      worst = std::max(worst, s);
    }
    if (bad >= 0) fail_numerical("non-finite grain position", step, bad, x[3 * bad]);
    return worst > limit;
  }

  [[nodiscard]] Index size() const noexcept { return static_cast<Index>(partners_.size()); }
  [[nodiscard]] Index grains() const noexcept { return static_cast<Index>(offsets_.size()) - 1; }
  [[nodiscard]] double skin() const noexcept { return skin_; }
  [[nodiscard]] std::int32_t row_begin(Index i) const { return offsets_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] std::int32_t row_end(Index i) const { return offsets_[static_cast<std::size_t>(i) + 1]; }
  [[nodiscard]] std::int32_t partner(std::int32_t k) const { return partners_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] const std::int32_t* partners() const noexcept { return partners_.data(); }
  [[nodiscard]] const std::int32_t* offsets() const noexcept { return offsets_.data(); }
  [[nodiscard]] const std::int32_t* transpose_offsets() const noexcept { return t_offsets_.data(); }
  [[nodiscard]] const std::int32_t* transpose_entries() const noexcept { return t_entries_.data(); }
  /// Position of entry k in the transposed order (so reactions can be stored where the
  /// gather reads them sequentially).
  [[nodiscard]] const std::int32_t* transpose_slots() const noexcept { return t_slot_.data(); }
  [[nodiscard]] const CellGrid& cells() const noexcept { return cells_; }
  [[nodiscard]] const double* build_positions() const noexcept { return x_build_.data(); }
  [[nodiscard]] const MinimumImage& image() const noexcept { return image_; }

  /// Entry of pair (i, j), i < j, or -1 (binary search in row i).
  [[nodiscard]] std::int32_t find(Index i, Index j) const {
    if (i < 0 || i >= grains()) return -1;
    const auto* b = partners_.data() + offsets_[static_cast<std::size_t>(i)];
    const auto* e = partners_.data() + offsets_[static_cast<std::size_t>(i) + 1];
    const auto* it = std::lower_bound(b, e, static_cast<std::int32_t>(j));
    return (it != e && *it == j) ? static_cast<std::int32_t>(it - partners_.data()) : -1;
  }

  [[nodiscard]] std::size_t bytes() const noexcept {
    return (offsets_.size() + partners_.size() + t_offsets_.size() + t_entries_.size() + t_slot_.size()) *
               sizeof(std::int32_t) +
           static_cast<std::size_t>(x_build_.size()) * sizeof(double);
  }

 private:
  friend struct CheckpointAccess;
  double skin_ = 0.0;
  MinimumImage image_;
  CellGrid cells_;
  std::vector<std::int32_t> offsets_, partners_, t_offsets_, t_entries_, t_slot_;
  Array3X x_build_;
};

}  // namespace regolith::grain
