// Pass B of a Dem step (dem.hpp; plume-surface-dsmc-dem.txt section II B, eqs. 1-2): the force
// evaluation in fixed blocks of grains (block_size(n), whatever the thread count), tile by tile:
// external forces and wall contacts, then the block's screened and compacted list entries
// through the contact law (pair_kernel.hpp), reactions into j directly within a block and into
// j's slot of the cross-block transpose otherwise; the pairs of grains inserted since the list
// build in their fixed order after the blocks; the overlap guard. Every sum is taken in an order
// fixed by the grain order alone, so results are bitwise identical for any thread count.
// The definitions are declared inline, as they were when written inside the class.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/parallel.hpp"
#include "regolith/grain/blocks.hpp"
#include "regolith/grain/dem.hpp"
#include "regolith/grain/pair_kernel.hpp"

namespace regolith::grain {

// One block of pass B (see compute_forces): external forces and wall contacts grain by
// grain, then the block's pairs (pair_kernel.hpp); returns its first overlap fault.
template <ContactLaw Law, Integrator Integ, ExternalForce... Forces>
template <bool Commit, ImageMode Mode, bool Account>
inline OverlapFault Dem<Law, Integ, Forces...>::force_block(Index blk, Tile& tile) {
  const Index n = grains_.size();
  const double dt = Commit ? settings_.time_step : 0.0;
  const double* const x = grains_.x_data();
  const double* const v = grains_.v_data();
  const double* const w = grains_.w_data();
  const double* const rad = grains_.radius_data();
  const double* const im = grains_.inv_mass_data();
  const int* const mat = grains_.material_data();
  double* const f = grains_.f_data();
  double* const tq = grains_.t_data();
  const std::size_t nm = materials_.size();
  const double frac = settings_.max_overlap_fraction;
  [[maybe_unused]] double* const dis = Account ? columns_.get(*account_).data() : nullptr;
  [[maybe_unused]] const bool has_contact_walls = walls_.contact_walls() != 0;
  OverlapFault fault;
  const Index block_grains = contacts_.block_grains();
  const Index bb = blk * block_grains, be = std::min(n, bb + block_grains);
  // external forces and walls
  for (Index i = bb; i < be; ++i) {
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    std::apply([&](const auto&... fs) { (fs.add_force(grains_, i, fi), ...); }, forces_);
    if constexpr (Law::enabled) {
      // no contact walls: no per-grain call and no vectors built (the call is not inlined)
      if (has_contact_walls) {
        const Vec3 xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
        const Vec3 vi(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        const Vec3 wi(w[3 * i], w[3 * i + 1], w[3 * i + 2]);
        double lost = 0.0;
        walls_.template contacts<Commit, Account>(law_, i, xi, vi, wi, rad[i], im[i], static_cast<std::size_t>(mat[i]),
                                                  nm, dt, frac, fi, ti, fault, lost);
        if constexpr (Account) dis[i] += lost;
      }
    }
    for (int d = 0; d < 3; ++d) f[3 * i + d] = fi[d], tq[3 * i + d] = ti[d];
  }
  if constexpr (Law::enabled)
    Kernel::template pair_block<Commit, Mode, Account>(law_, Kernel::view(contacts_, grains_, pair_params_.data(), nm),
                                                       tile, bb, be, contacts_.listed(), dt, frac, f, tq, fault, dis,
                                                       cross_dis_.data());
  return fault;
}

// The pairs with grains inserted since the list build (ContactList::Pending), in their
// fixed order after the blocks: the law through its scalar form, forces and reactions
// straight into f and tq. only >= 0: just the pairs of that (new) grain.
template <ContactLaw Law, Integrator Integ, ExternalForce... Forces>
template <bool Commit, bool Account>
inline void Dem<Law, Integ, Forces...>::pending_forces(OverlapFault& fault, Index only) {
  if constexpr (Law::enabled) {
    const double dt = Commit ? settings_.time_step : 0.0;
    const double frac = settings_.max_overlap_fraction;
    const std::size_t nm = materials_.size();
    const MinimumImage image = contacts_.list().image();
    const double* x = grains_.x_data();
    double* f = grains_.f_data();
    double* tq = grains_.t_data();
    [[maybe_unused]] double* const dis = Account ? columns_.get(*account_).data() : nullptr;
    for (auto& p : contacts_.pending()) {
      if (only >= 0 && p.j != only) continue;
      const Index i = p.i, j = p.j;
      const Params& par = pair_params_[static_cast<std::size_t>(grains_.material(i)) * nm +
                                       static_cast<std::size_t>(grains_.material(j))];
      double d[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
      image.apply(d);
      const double ri = grains_.radius(i), rj = grains_.radius(j), r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      if (r2 >= (ri + rj) * (ri + rj)) {
        if constexpr (Commit) {
          if constexpr (Account) {
            const double half = 0.5 * energy_at_end(law_, par, p.history);
            dis[i] += half, dis[j] += half;
          }
          p.history = ContactList<Law>::zero_history(), p.active = false;
        }
        continue;
      }
      const double r = std::sqrt(r2);
      ContactState c;
      c.normal = Vec3(d[0], d[1], d[2]) / r;
      c.overlap = ri + rj - r;
      const double rmin = std::min(ri, rj);
      if (c.overlap > frac * rmin && fault.i < 0) fault = {i, j, c.overlap / rmin};
      c.relative_velocity = grains_.velocity(i) - grains_.velocity(j) -
                            (ri * grains_.angular_velocity(i) + rj * grains_.angular_velocity(j)).cross(c.normal);
      c.effective_mass = 1.0 / (grains_.inverse_mass(i) + grains_.inverse_mass(j));
      c.effective_radius = ri * rj / (ri + rj);
      History h = p.history;
      ContactForce cf;
      if constexpr (Account) {
        LaneContact<double> l = detail::to_lane(c, p.history);
        law_.force_lanes(par, l, dt);
        const double half = 0.5 * contact_dissipation(law_, par, l, p.history[0], p.history[1], p.history[2], dt);
        dis[i] += half, dis[j] += half;
        cf = detail::from_lane(l, h);
      } else {
        cf = law_.force(par, c, h, dt);
      }
      if constexpr (Commit) p.history = h, p.active = true;
      const Vec3 q = c.normal.cross(cf.tangential);
      for (int k = 0; k < 3; ++k) {
        f[3 * i + k] += cf.force[k], tq[3 * i + k] -= ri * q[k];
        f[3 * j + k] -= cf.force[k], tq[3 * j + k] -= rj * q[k];
      }
    }
  }
}

// A grain just listed as pending while the forces are valid: its external, wall and pair
// forces as the set-up evaluation takes them (dt = 0, histories kept), the pairs'
// reactions added to the partners' stored forces.
template <ContactLaw Law, Integrator Integ, ExternalForce... Forces>
inline void Dem<Law, Integ, Forces...>::new_grain_forces(Index i) {
  Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
  std::apply([&](const auto&... fs) { (fs.add_force(grains_, i, fi), ...); }, forces_);
  OverlapFault fault;
  if constexpr (Law::enabled) {
    double lost = 0.0;
    walls_.template contacts<false>(law_, i, grains_.position(i), grains_.velocity(i), grains_.angular_velocity(i),
                                    grains_.radius(i), grains_.inverse_mass(i),
                                    static_cast<std::size_t>(grains_.material(i)), materials_.size(), 0.0,
                                    settings_.max_overlap_fraction, fi, ti, fault, lost);
  }
  for (int d = 0; d < 3; ++d) grains_.f_data()[3 * i + d] = fi[d], grains_.t_data()[3 * i + d] = ti[d];
  pending_forces<false, false>(fault, i);
  throw_fault(fault);
}

template <ContactLaw Law, Integrator Integ, ExternalForce... Forces>
inline void Dem<Law, Integ, Forces...>::throw_fault(const OverlapFault& fault) const {
  if (fault.i < 0) return;
  const double frac = settings_.max_overlap_fraction;
  std::string msg =
      "regolith: numerical error: overlap beyond max_overlap_fraction = " + regolith::detail::format_value(frac) +
      " at step " + std::to_string(step_) + ": grain " + std::to_string(fault.i) + " (id " +
      std::to_string(grains_.id(fault.i)) + ") and ";
  if (fault.j >= 0)
    msg += "grain " + std::to_string(fault.j) + " (id " + std::to_string(grains_.id(fault.j)) + ")";
  else
    msg += "wall " + std::to_string(-1 - fault.j) +
           (walls().at(static_cast<std::size_t>(-1 - fault.j)).name.empty()
                ? ""
                : " '" + walls()[static_cast<std::size_t>(-1 - fault.j)].name + "'");
  msg += ", overlap / radius = " + regolith::detail::format_value(fault.ratio);
  throw numerical_error(msg);
}

// Pass B. Commit = false evaluates forces without advancing histories (set-up). With
// the dissipation account on, a second instantiation of the blocks books it; off, the
// kernels are compiled without it.
template <ContactLaw Law, Integrator Integ, ExternalForce... Forces>
template <bool Commit>
inline void Dem<Law, Integ, Forces...>::compute_forces() {
  if constexpr (Commit && AccountableLaw<Law>) {
    if (account_on_) {
      forces_pass<Commit, true>();
      return;
    }
  }
  forces_pass<Commit, false>();
}

// Grains are processed in fixed blocks of block_size(n) (independent of the thread
// count), each block by one thread in a fixed order, tile by tile: external forces and
// walls for the block's grains, then each tile's touching entries (screened and
// compacted), the contact kernel over them, and the sums. A pair whose partner j lies
// in the same block adds its reaction to j directly; a pair reaching into a later block
// stores it in its slot of the cross-block transpose, which pass C gathers. Every sum
// is therefore taken in an order fixed by the grain order alone.
template <ContactLaw Law, Integrator Integ, ExternalForce... Forces>
template <bool Commit, bool Account>
inline void Dem<Law, Integ, Forces...>::forces_pass() {
  const Index n = grains_.size();
  const Index block_grains = contacts_.block_grains();
  const Index blocks = (n + block_grains - 1) / block_grains;
  std::vector<OverlapFault> faults(static_cast<std::size_t>(blocks) + 1);
  const int nt = max_threads();
  if (tiles_.size() < static_cast<std::size_t>(nt)) tiles_.resize(static_cast<std::size_t>(nt));
  if constexpr (Account) {
    if (cross_dis_.size() != contacts_.cross_count()) cross_dis_.assign(contacts_.cross_count(), 0.0);
  }
  auto block = [&](Index blk, int t) {
    Tile& tile = tiles_[static_cast<std::size_t>(t)];
    OverlapFault& fault = faults[static_cast<std::size_t>(blk)];
    // the set-up evaluation (Commit = false, once per run) takes the minimum image, valid
    // for every geometry, so that it compiles one form of the block instead of three
    if constexpr (!Commit) {
      fault = force_block<Commit, ImageMode::dynamic, false>(blk, tile);
      return;
    }
    switch (contacts_.image_mode()) {
      case ImageMode::none:
        fault = force_block<Commit, ImageMode::none, Account>(blk, tile);
        break;
      case ImageMode::fixed:
        fault = force_block<Commit, ImageMode::fixed, Account>(blk, tile);
        break;
      case ImageMode::dynamic:
        fault = force_block<Commit, ImageMode::dynamic, Account>(blk, tile);
        break;
    }
  };
  // the blocks whose grains this thread integrates in passes A and C
  detail::block_chunks(n, block_grains, [&](Index b, Index e, int t) {
    for (Index blk = b / block_grains; blk < (e + block_grains - 1) / block_grains; ++blk) block(blk, t);
  });
  if (!contacts_.pending().empty()) pending_forces<Commit, Account>(faults.back());
  if constexpr (Account) {
    // the partners' halves from cross-block entries, in entry order; slots back to zero
    double* const dis = columns_.get(*account_).data();
    const std::int32_t* toff = contacts_.cross_offsets();
    for (Index j = 0; j < contacts_.listed(); ++j)
      for (std::int32_t m = toff[j]; m < toff[j + 1]; ++m) {
        dis[j] += cross_dis_[static_cast<std::size_t>(m)];
        cross_dis_[static_cast<std::size_t>(m)] = 0.0;
      }
  }
  for (const auto& fault : faults) throw_fault(fault);
}

}  // namespace regolith::grain
