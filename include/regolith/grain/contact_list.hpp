// The grain-grain contact list of the DEM (Bajpai et al. 2024 Fig. 2(b), step 1,
// and the tangential history of eq. (2)): the half Verlet list (neighbor.hpp) with what
// pass B keeps per list entry: the tangential spring history and the touching flag, the
// effective mass, the periodic image fixed at the build, the cross-block reaction slot,
// and the row (grain i) of each entry.
//
// ContactList<Law> owns that state and the code that builds it. Histories are carried
// across rebuilds and sorts through listed_index (each grain's index at the last build),
// so that a rebuild finds a surviving pair's history in the old list. Grains inserted
// since the build (Dem::insert) are listed in a small side list of pending pairs, found
// against the reference positions (the build's, or the insertion point) with the same
// cut R_i + R_j + skin; see docs/grain.md, "Grains added mid-run".
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/grain/blocks.hpp"
#include "regolith/grain/contact.hpp"
#include "regolith/grain/grains.hpp"
#include "regolith/grain/neighbor.hpp"

namespace regolith::grain {

/// How pass B finds a pair's periodic image: no periodic axis; a shift per list entry
/// fixed at the build (a listed pair cannot change image before the next build when every
/// periodic length exceeds 4 (R_max + skin)); or the minimum image every step.
enum class ImageMode { none, fixed, dynamic };

/// Reaction on the partner j of a cross-block list entry (gathered in pass C).
struct Reaction {
  Vec3 force, torque;
};

template <ContactLaw Law>
class ContactList {
 public:
  using History = typename Law::History;

  /// A pair with a grain inserted since the last build (indices are those of the store
  /// between reorders; every reorder forces a rebuild).
  struct Pending {
    std::int32_t i, j;  // i < j
    History history;
    bool active;
  };

  static History zero_history() {
    if constexpr (std::is_same_v<History, Vec3>)
      return Vec3::Zero();
    else
      return History{};
  }

  // ---- bookkeeping -----------------------------------------------------------------------

  /// Grains appended to the store: not listed yet (-1), so a rebuild gives them no history.
  void track(Index n) { listed_index_.resize(static_cast<std::size_t>(n), -1); }
  [[nodiscard]] Index tracked() const noexcept { return static_cast<Index>(listed_index_.size()); }
  /// The store was permuted (new grain k is old grain new_to_old[k]): the list is stale.
  void reorder(std::span<const Index> new_to_old) {
    std::vector<Index> listed(new_to_old.size());
    for (std::size_t k = 0; k < new_to_old.size(); ++k)
      listed[k] = listed_index_[static_cast<std::size_t>(new_to_old[k])];
    listed_index_.swap(listed);
    dirty_ = true;
  }
  void mark_dirty() noexcept { dirty_ = true; }
  [[nodiscard]] bool dirty() const noexcept { return dirty_; }
  /// The skin of the last build [m] (0 before the first): the budget the rebuild check spends.
  [[nodiscard]] double skin() const noexcept { return list_.skin(); }
  /// The list covers grains [0, listed()); grains beyond are pending (or not tracked).
  [[nodiscard]] Index listed() const noexcept { return list_.grains(); }

  /// Builds the list for the current (wrapped) positions, carrying each surviving pair's
  /// history and touching flag over from the old list and the pending pairs.
  void rebuild(const Grains& grains, const Domain& dom, double skin, double r_max,
               NeighborSearch search = NeighborSearch::automatic) {
    const Index n = grains.size();
    block_grains_ = detail::block_size(n);
    r_max_ = r_max;
    if constexpr (!Law::enabled) {
      listed_index_.assign(static_cast<std::size_t>(n), 0);
      for (Index i = 0; i < n; ++i) listed_index_[static_cast<std::size_t>(i)] = i;
      dirty_ = false;
      return;
    } else {
      VerletList fresh;
      fresh.build(grains, dom, skin, search);
      const Index entries = fresh.size();
      std::vector<History> hist(static_cast<std::size_t>(entries));
      std::vector<std::uint8_t> active(static_cast<std::size_t>(entries), 0);
      const bool old_valid = list_.grains() > 0 || list_.size() > 0;
      const Index old_listed = list_.grains();
      std::sort(pending_.begin(), pending_.end(),
                [](const Pending& a, const Pending& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
      detail::parallel_chunks(n, [&](Index b, Index e, int) {
        for (Index a = b; a < e; ++a) {
          for (std::int32_t k = fresh.row_begin(a); k < fresh.row_end(a); ++k) {
            const Index c = fresh.partner(k);
            const Index la = listed_index_[static_cast<std::size_t>(a)],
                        lc = listed_index_[static_cast<std::size_t>(c)];
            History h = zero_history();
            std::uint8_t act = 0;
            if (old_valid && la >= 0 && lc >= 0) {
              const Index lo = std::min(la, lc), hi = std::max(la, lc);
              if (hi < old_listed) {
                const std::int32_t ko = list_.find(lo, hi);
                if (ko >= 0) {
                  h = la < lc ? history_[static_cast<std::size_t>(ko)]
                              : History(-history_[static_cast<std::size_t>(ko)]);
                  act = active_[static_cast<std::size_t>(ko)];
                }
              } else if (const Pending* p = find_pending(lo, hi)) {
                h = la < lc ? p->history : History(-p->history);
                act = p->active;
              }
            }
            hist[static_cast<std::size_t>(k)] = h;
            active[static_cast<std::size_t>(k)] = act;
          }
        }
      });
      list_ = std::move(fresh);
      history_.swap(hist);
      active_.swap(active);
      pending_.clear();
      pending_ref_.clear();
      build_cross(grains);
      build_images(grains, skin, r_max);
      for (Index i = 0; i < n; ++i) listed_index_[static_cast<std::size_t>(i)] = i;
      dirty_ = false;
    }
  }

  // ---- grains inserted between builds ---------------------------------------------------

  /// Lists grain i (just appended, i = tracked()) against the reference positions of the
  /// others: the build positions of listed grains (through the build's cells) and the
  /// insertion points of earlier pending grains. Returns false (nothing changed) when the
  /// grain cannot be listed so: no valid list, or a radius above the build's R_max (the
  /// cells would be too small); the caller then rebuilds.
  bool insert_pending(const Grains& grains, Index i) {
    if constexpr (!Law::enabled) {
      return false;
    } else {
      if (dirty_ || list_.grains() == 0 || i != tracked() || grains.radius(i) > r_max_) return false;
      const double skin = list_.skin();
      const double* x = grains.x_data();
      const double* r = grains.radius_data();
      const double* im = grains.inv_mass_data();
      const double* xb = list_.build_positions();
      const MinimumImage& image = list_.image();
      const Index nl = list_.grains();
      auto near = [&](const double* xj, Index j) {
        if (im[i] == 0.0 && im[j] == 0.0) return false;
        double d[3] = {x[3 * i] - xj[0], x[3 * i + 1] - xj[1], x[3 * i + 2] - xj[2]};
        image.apply(d);
        const double cut = r[i] + r[j] + skin;
        return d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut;
      };
      std::vector<std::int32_t> found;
      const CellGrid& cells = list_.cells();
      std::array<std::int32_t, 27> nb{};
      const int nn = cells.neighbours_of_point(x + 3 * i, nb);
      for (int c = 0; c < nn; ++c)
        for (std::int32_t m = cells.begin(nb[static_cast<std::size_t>(c)]);
             m < cells.end(nb[static_cast<std::size_t>(c)]); ++m) {
          const std::int32_t j = cells.members()[static_cast<std::size_t>(m)];
          if (near(xb + 3 * j, j)) found.push_back(j);
        }
      for (Index p = nl; p < i; ++p)
        if (near(pending_ref_.data() + 3 * (p - nl), p)) found.push_back(static_cast<std::int32_t>(p));
      std::sort(found.begin(), found.end());
      for (const std::int32_t j : found) pending_.push_back({j, static_cast<std::int32_t>(i), zero_history(), false});
      for (int d = 0; d < 3; ++d) pending_ref_.push_back(x[3 * i + d]);
      listed_index_.push_back(i);
      return true;
    }
  }
  [[nodiscard]] const std::vector<Pending>& pending() const noexcept { return pending_; }
  [[nodiscard]] std::vector<Pending>& pending() noexcept { return pending_; }
  /// Insertion points of the pending grains [listed(), tracked()), 3 doubles each.
  [[nodiscard]] const double* pending_positions() const noexcept { return pending_ref_.data(); }

  // ---- queries ---------------------------------------------------------------------------

  /// Tangential history of the pair (a, b) of grain indices as seen from a (zero if they
  /// are not a touching listed pair).
  [[nodiscard]] History history_of(Index a, Index b) const {
    if constexpr (Law::enabled) {
      const Index lo = std::min(a, b), hi = std::max(a, b);
      if (lo < 0) return zero_history();
      History h = zero_history();
      if (hi < list_.grains()) {
        const std::int32_t k = list_.find(lo, hi);
        if (k < 0) return zero_history();
        h = history_[static_cast<std::size_t>(k)];
      } else {
        bool hit = false;
        for (const Pending& p : pending_)
          if (p.i == lo && p.j == hi) h = p.history, hit = true;
        if (!hit) return zero_history();
      }
      return a < b ? h : History(-h);
    } else {
      return {};
    }
  }

  [[nodiscard]] const VerletList& list() const noexcept { return list_; }
  [[nodiscard]] Index block_grains() const noexcept { return block_grains_; }
  [[nodiscard]] ImageMode image_mode() const noexcept { return image_mode_; }
  [[nodiscard]] const History* history() const noexcept { return history_.data(); }
  [[nodiscard]] History* history() noexcept { return history_.data(); }
  [[nodiscard]] std::uint8_t* active() noexcept { return active_.data(); }
  [[nodiscard]] const std::int32_t* owner() const noexcept { return owner_.data(); }
  [[nodiscard]] const std::int32_t* cross_slot() const noexcept { return cross_slot_.data(); }
  [[nodiscard]] const std::int32_t* cross_offsets() const noexcept { return cross_offsets_.data(); }
  [[nodiscard]] std::size_t cross_count() const noexcept { return reactions_.size(); }
  [[nodiscard]] Reaction* reactions() noexcept { return reactions_.data(); }
  [[nodiscard]] const Reaction* reactions() const noexcept { return reactions_.data(); }
  [[nodiscard]] const double* entry_mass() const noexcept { return entry_mass_.data(); }
  [[nodiscard]] const std::uint8_t* image_code() const noexcept { return image_code_.data(); }
  [[nodiscard]] const double* image_shift() const noexcept { return image_shift_.data(); }

  /// Bytes per list entry beyond the list itself (history, effective mass, owner, cross
  /// slot, flag and image code), and of the cross-block reactions in all.
  [[nodiscard]] double bytes() const {
    const double entries = static_cast<double>(list_.size());
    return static_cast<double>(list_.bytes()) +
           entries * (sizeof(History) + sizeof(double) + 2 * sizeof(std::int32_t) + 2.0) +
           static_cast<double>(reactions_.size() * sizeof(Reaction) + cross_offsets_.size() * sizeof(std::int32_t));
  }

 private:
  friend struct CheckpointAccess;
  [[nodiscard]] const Pending* find_pending(Index lo, Index hi) const {
    const auto it = std::lower_bound(pending_.begin(), pending_.end(), std::pair<Index, Index>(lo, hi),
                                     [](const Pending& p, const std::pair<Index, Index>& key) {
                                       return p.i != key.first ? p.i < key.first : p.j < key.second;
                                     });
    return it != pending_.end() && it->i == lo && it->j == hi ? &*it : nullptr;
  }

  // The cross-block transpose: for each grain j, the entries (i, j) with i in an earlier
  // block, in increasing entry order; cross_slot_[k] is entry k's place in it (or -1).
  void build_cross(const Grains& grains) {
    const Index n = list_.grains();
    const std::int32_t* toff = list_.transpose_offsets();
    const std::int32_t* tent = list_.transpose_entries();
    const std::int32_t* offsets = list_.offsets();
    std::vector<std::int32_t>& owner = owner_;
    owner.resize(static_cast<std::size_t>(list_.size()));
    for (Index i = 0; i < n; ++i)
      for (std::int32_t k = offsets[i]; k < offsets[i + 1]; ++k)
        owner[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(i);
    cross_slot_.assign(owner.size(), -1);
    cross_offsets_.assign(static_cast<std::size_t>(n) + 1, 0);
    std::int32_t count = 0;
    const Index block_grains = block_grains_;
    for (Index j = 0; j < n; ++j) {
      for (std::int32_t m = toff[j]; m < toff[j + 1]; ++m) {
        const std::int32_t k = tent[m];
        if (owner[static_cast<std::size_t>(k)] / block_grains != j / block_grains)
          cross_slot_[static_cast<std::size_t>(k)] = count++;
      }
      cross_offsets_[static_cast<std::size_t>(j) + 1] = count;
    }
    reactions_.assign(static_cast<std::size_t>(count), Reaction{Vec3::Zero(), Vec3::Zero()});
    // effective masses per entry (masses are fixed per grain; pairs of two frozen grains are
    // never listed): one gather instead of two and no division per contact in pass B
    const double* im = grains.inv_mass_data();
    const std::int32_t* partners = list_.partners();
    entry_mass_.resize(owner.size());
    for (std::size_t k = 0; k < owner.size(); ++k) entry_mass_[k] = 1.0 / (im[owner[k]] + im[partners[k]]);
  }

  // The periodic image of every list entry, fixed at the build (see ImageMode): positions
  // are wrapped only at builds, so x_i - x_j plus the entry's shift is the minimum image
  // until the next build, as long as no listed pair can get near half a box length.
  void build_images(const Grains& grains, double skin, double r_max) {
    const MinimumImage& image = list_.image();
    image_code_.clear();
    if (!image.any) {
      image_mode_ = ImageMode::none;
      return;
    }
    image_mode_ = ImageMode::fixed;
    for (int d = 0; d < 3; ++d)
      if (image.periodic[static_cast<std::size_t>(d)] &&
          image.length[static_cast<std::size_t>(d)] <= 4.0 * (r_max + skin))
        image_mode_ = ImageMode::dynamic;
    if (image_mode_ == ImageMode::dynamic) return;
    // code = sum over axes of (1 + s_d) 4^d, s_d in {-1, 0, 1} the multiple of L_d added
    // (two bits per axis, so that the vector screen decodes it with shifts and masks)
    for (int c = 0; c < 64; ++c)
      for (int d = 0; d < 3; ++d)
        image_shift_[static_cast<std::size_t>(4 * c + d)] =
            (((c >> (2 * d)) & 3) - 1) * image.length[static_cast<std::size_t>(d)];
    const double* x = grains.x_data();
    const std::int32_t* partners = list_.partners();
    image_code_.resize(static_cast<std::size_t>(list_.size()));
    for (std::size_t k = 0; k < image_code_.size(); ++k) {
      const std::int32_t i = owner_[k], j = partners[k];
      int c = 0;
      for (int d = 0; d < 3; ++d) {
        const auto ud = static_cast<std::size_t>(d);
        const double dx = x[3 * i + d] - x[3 * j + d], half = 0.5 * image.length[ud];
        const int s = !image.periodic[ud] ? 0 : dx > half ? -1 : dx < -half ? 1 : 0;
        c |= (s + 1) << (2 * d);
      }
      image_code_[k] = static_cast<std::uint8_t>(c);
    }
  }

  VerletList list_;
  std::vector<History> history_;
  std::vector<std::uint8_t> active_;
  std::vector<Reaction> reactions_;  // per cross-block entry, by partner
  std::vector<std::int32_t> cross_slot_, cross_offsets_;
  std::vector<std::int32_t> owner_;       // row (grain i) of each list entry
  std::vector<double> entry_mass_;        // effective mass 1 / (1/m_i + 1/m_j) of each list entry
  std::vector<std::uint8_t> image_code_;  // periodic shift of each list entry (ImageMode::fixed)
  std::array<double, 64 * 4> image_shift_{};
  ImageMode image_mode_ = ImageMode::none;
  std::vector<Index> listed_index_;  // each grain's index at the last build (-1: not listed)
  std::vector<Pending> pending_;     // pairs with grains inserted since the build
  std::vector<double> pending_ref_;  // insertion points of the pending grains
  Index block_grains_ = 1024;
  double r_max_ = 0.0;  // largest radius at the build (sets the cells)
  bool dirty_ = true;
};

}  // namespace regolith::grain
