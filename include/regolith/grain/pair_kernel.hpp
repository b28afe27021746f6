// Pass B's grain-grain pair kernel of the DEM (Bajpai et al. 2024 eqs. (1)-(2)
// with the contact laws of contact.hpp): stateless code over views of a ContactList, the
// grain columns, the law and its parameter table.
//
// Per block of grains, tile by tile of tile_entries consecutive list entries: the screen
// (scalar, or AVX2 four entries at a time with the same IEEE operations) writes every
// entry's separation at the next free slot of the tile and keeps it only if the pair
// touches (no branch on touching); contacts that ended lose their history; the contact law
// runs over the touching entries lanes::width at a time (lanes.hpp), or through force()
// per contact for a law without lanes; then the sums in entry order, on i, and on j when j
// is in the same block, else into j's slot of the cross-block transpose (gathered in pass
// C). Every sum is so taken in an order fixed by the grain order alone: bitwise the same
// for any thread count.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "regolith/core/eigen.hpp"
#include "regolith/grain/contact.hpp"
#include "regolith/grain/contact_list.hpp"
#include "regolith/grain/dissipation.hpp"
#include "regolith/grain/lanes.hpp"
#include "regolith/grain/neighbor.hpp"

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace regolith::grain {

/// The first overlap beyond max_overlap_fraction found in a block: grains i and j (j < 0:
/// wall -1 - j) and overlap / min radius.
struct OverlapFault {
  Index i = -1, j = -1;
  double ratio = 0.0;
};

template <ContactLaw Law>
struct PairKernel {
  using History = typename Law::History;
  using Params = typename Law::Params;

  /// What the kernel reads and writes: grain columns, the list's per-entry state, the
  /// parameter table (nm x nm, by material pair).
  struct View {
    const double *x, *v, *w, *rad;
    const int* mat;
    const std::int32_t *owner, *partners, *offsets, *cross;
    std::uint8_t* active;
    History* hist;
    Reaction* reac;
    const double* entry_mass;
    const std::uint8_t* image_code;
    const double* image_shift;
    MinimumImage image;
    const Params* pair_params;
    std::size_t nm;
  };

  [[nodiscard]] static View view(ContactList<Law>& list, const Grains& g, const Params* pair_params, std::size_t nm) {
    return {g.x_data(),
            g.v_data(),
            g.w_data(),
            g.radius_data(),
            g.material_data(),
            list.owner(),
            list.list().partners(),
            list.list().offsets(),
            list.cross_slot(),
            list.active(),
            list.history(),
            list.reactions(),
            list.entry_mass(),
            list.image_code(),
            list.image_shift(),
            list.list().image(),
            pair_params,
            nm};
  }

  // Scratch of one thread for one tile: up to tile_entries consecutive list entries of a
  // block, the touching ones compacted (so the contact loop has no branch on touching),
  // and their results. Fixed arrays, so that the hot loops address all of them from one
  // register.
  static constexpr std::size_t tile_entries = 256;
  struct alignas(64) Tile {
    static constexpr std::size_t cap = tile_entries + lanes::width;  // room to pad the last pack
    std::int32_t i[cap], j[cap], k[cap];
    double dx[cap], dy[cap], dz[cap], r2[cap];
    // kernel results, SoA: force, n x F_t, history
    double fx[cap], fy[cap], fz[cap], qx[cap], qy[cap], qz[cap], hx[cap], hy[cap], hz[cap];
    std::uint8_t touching[tile_entries];                      // per entry of the tile, in entry order
    std::array<History, LaneContactLaw<Law> ? 1 : cap> hist;  // updated histories (laws without lanes)
    // energy dissipated per contact this step (account on); last, so that the fields the
    // kernels always use keep their offsets
    double dis[cap];
  };
  // The first overlap beyond max_overlap_fraction among lanes [0, valid) of a pack.
  template <class T>
  static void check_overlap(const T& overlap, const T& ri, const T& rj, double frac, const std::int32_t* I,
                            const std::int32_t* J, std::size_t valid, OverlapFault& fault) noexcept {
    const T limit = frac * lanes::select(rj < ri, rj, ri);
    if (!lanes::any(overlap > limit)) [[likely]]
      return;
    for (std::size_t l = 0; l < std::min(valid, lanes::width_of<T>) && fault.i < 0; ++l) {
      const double ov = lanes::get_lane(overlap, l), rmin = std::min(lanes::get_lane(ri, l), lanes::get_lane(rj, l));
      if (ov > frac * rmin) fault = {I[l], J[l], ov / rmin};
    }
  }

  // Pass B's contact kernel over the tile's m touching entries, width_of<T> at a time
  // (the last pack padded with copies of contact 0, whose results are discarded).
  template <class T, bool Account = false>
  static void lane_contacts(const Law& law, const View& view, Tile& tile, std::size_t m, const Params& shared,
                            double dt, double frac, OverlapFault& fault) {
    constexpr std::size_t W = lanes::width_of<T>;
    const std::size_t nm = view.nm;
    const double* v = view.v;
    const double* w = view.w;
    const double* rad = view.rad;
    const int* mat = view.mat;
    const double* hist = reinterpret_cast<const double*>(view.hist);
    const double* entry_mass = view.entry_mass;
    const std::size_t padded = (m + W - 1) / W * W;
    for (std::size_t c = m; c < padded; ++c) {
      tile.i[c] = tile.i[0], tile.j[c] = tile.j[0], tile.k[c] = tile.k[0];
      tile.dx[c] = tile.dx[0], tile.dy[c] = tile.dy[0], tile.dz[c] = tile.dz[0], tile.r2[c] = tile.r2[0];
    }
    const Params p_shared = shared;
    for (std::size_t c0 = 0; c0 < padded; c0 += W) {
      const std::int32_t* I = tile.i + c0;
      const std::int32_t* J = tile.j + c0;
      const std::int32_t* K = tile.k + c0;
      auto gather = [&](const double* a, const std::int32_t* idx, int stride, int off) {
        T r{};
        for (std::size_t l = 0; l < W; ++l) lanes::set_lane(r, l, a[stride * idx[l] + off]);
        return r;
      };
      const T r2 = lanes::load<T>(tile.r2 + c0);
      const T r = lanes::sqrt(r2);
      const T inv_r = 1.0 / r;
      LaneContact<T> lc;
      lc.nx = lanes::load<T>(tile.dx + c0) * inv_r;
      lc.ny = lanes::load<T>(tile.dy + c0) * inv_r;
      lc.nz = lanes::load<T>(tile.dz + c0) * inv_r;
      const T ri = gather(rad, I, 1, 0), rj = gather(rad, J, 1, 0);
      const T rs = ri + rj;
      lc.overlap = rs - r;
      check_overlap(lc.overlap, ri, rj, frac, I, J, m - c0, fault);
      const T sx = ri * gather(w, I, 3, 0) + rj * gather(w, J, 3, 0);
      const T sy = ri * gather(w, I, 3, 1) + rj * gather(w, J, 3, 1);
      const T sz = ri * gather(w, I, 3, 2) + rj * gather(w, J, 3, 2);
      lc.vx = (gather(v, I, 3, 0) - gather(v, J, 3, 0)) - (sy * lc.nz - sz * lc.ny);
      lc.vy = (gather(v, I, 3, 1) - gather(v, J, 3, 1)) - (sz * lc.nx - sx * lc.nz);
      lc.vz = (gather(v, I, 3, 2) - gather(v, J, 3, 2)) - (sx * lc.ny - sy * lc.nx);
      lc.m_eff = gather(entry_mass, K, 1, 0);
      lc.r_eff = ri * rj / rs;
      lc.hx = gather(hist, K, 3, 0), lc.hy = gather(hist, K, 3, 1), lc.hz = gather(hist, K, 3, 2);
      [[maybe_unused]] const T h0x = lc.hx, h0y = lc.hy, h0z = lc.hz;
      if constexpr (W == 1) {
        const Params& p =
            view.pair_params[static_cast<std::size_t>(mat[I[0]]) * nm + static_cast<std::size_t>(mat[J[0]])];
        law.force_lanes(p, lc, dt);
        if constexpr (Account) lanes::store(tile.dis + c0, contact_dissipation(law, p, lc, h0x, h0y, h0z, dt));
      } else {
        law.force_lanes(p_shared, lc, dt);
        if constexpr (Account) lanes::store(tile.dis + c0, contact_dissipation(law, p_shared, lc, h0x, h0y, h0z, dt));
      }
      lanes::store(tile.fx + c0, lc.fx), lanes::store(tile.fy + c0, lc.fy);
      lanes::store(tile.fz + c0, lc.fz);
      lanes::store(tile.qx + c0, lc.ny * lc.ftz - lc.nz * lc.fty);
      lanes::store(tile.qy + c0, lc.nz * lc.ftx - lc.nx * lc.ftz);
      lanes::store(tile.qz + c0, lc.nx * lc.fty - lc.ny * lc.ftx);
      lanes::store(tile.hx + c0, lc.hx), lanes::store(tile.hy + c0, lc.hy);
      lanes::store(tile.hz + c0, lc.hz);
    }
  }

  // The same for a law without lanes: law.force() per contact.
  static void generic_contacts(const Law& law, const View& view, Tile& tile, std::size_t m, double dt, double frac,
                               OverlapFault& fault) {
    const std::size_t nm = view.nm;
    const double* v = view.v;
    const double* w = view.w;
    const double* rad = view.rad;
    const int* mat = view.mat;
    for (std::size_t c = 0; c < m; ++c) {
      const std::int32_t i = tile.i[c], j = tile.j[c], k = tile.k[c];
      const double ri = rad[i], rj = rad[j], rs = ri + rj;
      const double r = std::sqrt(tile.r2[c]);
      const double inv_r = 1.0 / r;
      ContactState cs;
      cs.normal = Vec3(tile.dx[c] * inv_r, tile.dy[c] * inv_r, tile.dz[c] * inv_r);
      cs.overlap = rs - r;
      check_overlap(cs.overlap, ri, rj, frac, tile.i + c, tile.j + c, 1, fault);
      const Vec3 wsum =
          ri * Vec3(w[3 * i], w[3 * i + 1], w[3 * i + 2]) + rj * Vec3(w[3 * j], w[3 * j + 1], w[3 * j + 2]);
      cs.relative_velocity = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]) - Vec3(v[3 * j], v[3 * j + 1], v[3 * j + 2]) -
                             wsum.cross(cs.normal);
      cs.effective_mass = view.entry_mass[k];
      cs.effective_radius = ri * rj / rs;
      History h = view.hist[k];
      const ContactForce cf = law.force(
          view.pair_params[static_cast<std::size_t>(mat[i]) * nm + static_cast<std::size_t>(mat[j])], cs, h, dt);
      const Vec3 q = cs.normal.cross(cf.tangential);
      tile.fx[c] = cf.force[0], tile.fy[c] = cf.force[1], tile.fz[c] = cf.force[2];
      tile.qx[c] = q[0], tile.qy[c] = q[1], tile.qz[c] = q[2];
      tile.hist[c] = h;
    }
  }

  // Pass B's screening of list entries [k0, k1): every entry's separation is written at
  // the next free slot of the tile and the slot kept only if the pair touches (no branch
  // on touching); tile.touching records the outcome per entry. Returns the count kept.
  template <ImageMode Mode>
  static std::size_t screen(const View& view, Tile& tile, std::int32_t k0, std::int32_t k1) {
    const double* const x = view.x;
    const double* const rad = view.rad;
    const std::int32_t* const owner = view.owner;
    const std::int32_t* const partners = view.partners;
    [[maybe_unused]] const std::uint8_t* const code = view.image_code;
    [[maybe_unused]] const double* const shift = view.image_shift;
    [[maybe_unused]] const MinimumImage image = view.image;
    std::size_t m = 0;
    std::int32_t k = k0;
#if defined(__AVX2__)
    if constexpr (Mode != ImageMode::dynamic) m = screen_avx2<Mode>(view, tile, k, k1);
#endif
    for (; k < k1; ++k) {
      const std::int32_t i = owner[k], j = partners[k];
      double d[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
      if constexpr (Mode == ImageMode::fixed) {
        const double* s = shift + 4 * code[k];
        d[0] += s[0], d[1] += s[1], d[2] += s[2];
      } else if constexpr (Mode == ImageMode::dynamic) {
        image.apply(d);
      }
      const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      const double rs = rad[i] + rad[j];
      const bool touching = r2 < rs * rs;
      tile.i[m] = i, tile.j[m] = j, tile.k[m] = k;
      tile.dx[m] = d[0], tile.dy[m] = d[1], tile.dz[m] = d[2], tile.r2[m] = r2;
      tile.touching[k - k0] = touching;
      m += touching;
    }
    return m;
  }

#if defined(__AVX2__)
  // The screen four entries at a time: the coordinates and radii gathered, the touching
  // entries packed to the front with a permutation chosen by the comparison mask. The same
  // IEEE operations as the scalar loop (no FMA: -ffp-contract=off), so the same results.
  // Advances k past the entries done; returns the count kept.
  template <ImageMode Mode>
  static std::size_t screen_avx2(const View& view, Tile& tile, std::int32_t& k, std::int32_t k1) {
    // for each 4-bit mask: the lanes set, in order, as 32-bit pairs (doubles) and singles
    struct Pack {
      alignas(32) std::int32_t pairs[16][8];
      alignas(16) std::int32_t singles[16][4];
      std::uint32_t bytes[16];  // one byte per lane: touching or not
    };
    static constexpr Pack pack = [] {
      Pack p{};
      for (int mask = 0; mask < 16; ++mask) {
        int n = 0;
        p.bytes[mask] = 0;
        for (int l = 0; l < 4; ++l) {
          if (mask >> l & 1) {
            p.pairs[mask][2 * n] = 2 * l, p.pairs[mask][2 * n + 1] = 2 * l + 1;
            p.singles[mask][n] = l;
            ++n;
          }
          p.bytes[mask] |= static_cast<std::uint32_t>(mask >> l & 1) << (8 * l);
        }
      }
      return p;
    }();
    const double* const x = view.x;
    const double* const rad = view.rad;
    const std::int32_t* const owner = view.owner;
    const std::int32_t* const partners = view.partners;
    [[maybe_unused]] const std::uint8_t* const code = view.image_code;
    const MinimumImage image = view.image;
    const __m256d lx = _mm256_set1_pd(image.length[0]), ly = _mm256_set1_pd(image.length[1]),
                  lz = _mm256_set1_pd(image.length[2]);
    const __m128i three = _mm_set1_epi32(3), one = _mm_set1_epi32(1), lane = _mm_setr_epi32(0, 1, 2, 3);
    const std::int32_t k0 = k;
    std::size_t m = 0;
    // lanes filled by scalar loads (on the Zen 5 development machine 8% faster per step
    // than vgatherdpd, which also made the kernel slower)
    auto gather = [](const double* base, const std::int32_t* idx, int stride) {
      return _mm256_setr_pd(base[stride * idx[0]], base[stride * idx[1]], base[stride * idx[2]], base[stride * idx[3]]);
    };
    auto permute = [](__m256d a, __m256i p) {
      return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(a), p));
    };
    for (; k + 4 <= k1; k += 4) {
      const __m128i iv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(owner + k));
      const __m128i jv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(partners + k));
      const std::int32_t *const I = owner + k, *const J = partners + k;
      __m256d dx = _mm256_sub_pd(gather(x, I, 3), gather(x, J, 3));
      __m256d dy = _mm256_sub_pd(gather(x + 1, I, 3), gather(x + 1, J, 3));
      __m256d dz = _mm256_sub_pd(gather(x + 2, I, 3), gather(x + 2, J, 3));
      if constexpr (Mode == ImageMode::fixed) {
        std::int32_t c4;
        std::memcpy(&c4, code + k, 4);
        const __m128i c = _mm_cvtepu8_epi32(_mm_cvtsi32_si128(c4));
        auto shift = [&](int bits, __m256d len) {
          const __m128i s = _mm_sub_epi32(_mm_and_si128(_mm_srli_epi32(c, bits), three), one);
          return _mm256_mul_pd(_mm256_cvtepi32_pd(s), len);
        };
        dx = _mm256_add_pd(dx, shift(0, lx));
        dy = _mm256_add_pd(dy, shift(2, ly));
        dz = _mm256_add_pd(dz, shift(4, lz));
      }
      const __m256d r2 =
          _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
      const __m256d rs = _mm256_add_pd(gather(rad, I, 1), gather(rad, J, 1));
      const int mask = _mm256_movemask_pd(_mm256_cmp_pd(r2, _mm256_mul_pd(rs, rs), _CMP_LT_OQ));
      std::memcpy(tile.touching + (k - k0), &pack.bytes[mask], 4);
      const __m256i p = _mm256_load_si256(reinterpret_cast<const __m256i*>(pack.pairs[mask]));
      _mm256_storeu_pd(tile.dx + m, permute(dx, p));
      _mm256_storeu_pd(tile.dy + m, permute(dy, p));
      _mm256_storeu_pd(tile.dz + m, permute(dz, p));
      _mm256_storeu_pd(tile.r2 + m, permute(r2, p));
      const __m256i q = _mm256_castsi128_si256(_mm_load_si128(reinterpret_cast<const __m128i*>(pack.singles[mask])));
      auto store_ints = [&](std::int32_t* out, __m128i v) {
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + m),
                         _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castsi128_si256(v), q)));
      };
      store_ints(tile.i, iv);
      store_ints(tile.j, jv);
      store_ints(tile.k, _mm_add_epi32(_mm_set1_epi32(k), lane));
      m += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
    }
    return m;
  }
#endif

  // The pair part of one block of pass B, grains [bb, be) (the list's entries of rows
  // [bb, min(be, listed))): screen, endings, kernel, sums into f and tq. Everything the
  // loops touch is a local here: the stores through the scratch and the uint8_t flags
  // (which may alias anything) would otherwise force reloads of every pointer.
  //
  // Account (with Commit): each contact's dissipation this step goes half to i and half to
  // j (dis[j] in this block, else j's cross slot in cross_dis, which the caller gathers),
  // and so does the tangential spring energy of a contact that ends.
  template <bool Commit, ImageMode Mode, bool Account = false>
  static void pair_block(const Law& law, const View& view, Tile& tile, Index bb, Index be, Index listed, double dt,
                         double frac, double* const f, double* const tq, OverlapFault& fault,
                         [[maybe_unused]] double* const dis = nullptr,
                         [[maybe_unused]] double* const cross_dis = nullptr) {
    static_assert(!Account || (Commit && AccountableLaw<Law>));
    const double* const rad = view.rad;
    const std::size_t nm = view.nm;
    const std::int32_t* const offsets = view.offsets;
    const std::int32_t* const cross = view.cross;
    std::uint8_t* const active = view.active;
    History* const hist = view.hist;
    Reaction* const reac = view.reac;
    const std::int32_t kb = offsets[std::min(bb, listed)], ke = offsets[std::min(be, listed)];
    for (std::int32_t k0 = kb; k0 < ke; k0 += static_cast<std::int32_t>(tile_entries)) {
      const std::int32_t k1 = std::min(ke, k0 + static_cast<std::int32_t>(tile_entries));
      const std::size_t m = screen<Mode>(view, tile, k0, k1);
      // contacts that ended since the last step (rare) lose their history and reaction
      auto end_contact = [&](std::int32_t k) {
        if constexpr (Account) {
          const std::int32_t i = view.owner[k], j = view.partners[k];
          const double half =
              0.5 *
              energy_at_end(
                  law,
                  view.pair_params[static_cast<std::size_t>(view.mat[i]) * nm + static_cast<std::size_t>(view.mat[j])],
                  hist[k]);
          dis[i] += half;
          if (j < be)
            dis[j] += half;
          else
            cross_dis[cross[k]] += half;
        }
        if constexpr (Commit) hist[k] = ContactList<Law>::zero_history();
        if (cross[k] >= 0) reac[cross[k]] = {Vec3::Zero(), Vec3::Zero()};
      };
      std::int32_t k = k0;
      for (; k + 8 <= k1; k += 8) {  // eight flags at a time: endings are rare
        std::uint64_t was, now;
        std::memcpy(&was, active + k, 8);
        std::memcpy(&now, tile.touching + (k - k0), 8);
        std::memcpy(active + k, &now, 8);
        const std::uint64_t ended = was & ~now;  // flags are 0 or 1: byte l is 1 if entry k + l ended
        if (ended != 0) {
          std::uint8_t e[8];
          std::memcpy(e, &ended, 8);
          for (std::int32_t l = 0; l < 8; ++l)
            if (e[l] != 0) end_contact(k + l);
        }
      }
      for (; k < k1; ++k) {
        if (active[k] > tile.touching[k - k0]) end_contact(k);
        active[k] = tile.touching[k - k0];
      }
      if (m == 0) continue;
      if constexpr (LaneContactLaw<Law>) {
        if (nm == 1)
          lane_contacts<lanes::Lanes, Account>(law, view, tile, m, view.pair_params[0], dt, frac, fault);
        else
          lane_contacts<double, Account>(law, view, tile, m, view.pair_params[0], dt, frac, fault);
      } else {
        generic_contacts(law, view, tile, m, dt, frac, fault);
      }
      // histories, sums in entry order: on i, and on j in this block or its cross slot
      for (std::size_t c = 0; c < m; ++c) {
        const std::int32_t i = tile.i[c], j = tile.j[c], k = tile.k[c];
        const double ri = rad[i], rj = rad[j];
        if constexpr (Commit) {
          if constexpr (LaneContactLaw<Law>)
            hist[k] = Vec3(tile.hx[c], tile.hy[c], tile.hz[c]);
          else
            hist[k] = tile.hist[c];
        }
        const double F[3] = {tile.fx[c], tile.fy[c], tile.fz[c]};
        const double q[3] = {tile.qx[c], tile.qy[c], tile.qz[c]};
        for (int d = 0; d < 3; ++d) f[3 * i + d] += F[d], tq[3 * i + d] -= ri * q[d];
        if (j < be) {
          for (int d = 0; d < 3; ++d) f[3 * j + d] -= F[d], tq[3 * j + d] -= rj * q[d];
        } else {
          Reaction& re = reac[cross[k]];
          for (int d = 0; d < 3; ++d) re.force[d] = -F[d], re.torque[d] = -rj * q[d];
        }
        if constexpr (Account) {
          const double half = 0.5 * tile.dis[c];
          dis[i] += half;
          if (j < be)
            dis[j] += half;
          else
            cross_dis[cross[k]] += half;
        }
      }
    }
  }
};

}  // namespace regolith::grain
