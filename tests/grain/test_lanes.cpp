// The batched contact kernel (contact.hpp force_lanes over lanes::Lanes) is the scalar law
// applied lane by lane: a contact gets the same force and history in whatever lane it
// lands, so results cannot depend on how contacts are packed (or on the thread count).
#include <doctest/doctest.h>

#include <array>
#include <regolith/grain.hpp>
#include <vector>

using namespace regolith;
using namespace regolith::grain;

namespace {
// Random contacts covering the branches of the law: fresh contacts (zero history), sticking
// and sliding ones, a history along the normal (nothing left after the turn), tension at
// the end of a damped contact (no friction limit).
std::vector<std::pair<ContactState, Vec3>> contacts(double overlap_scale, double velocity_scale, double history_scale) {
  std::vector<std::pair<ContactState, Vec3>> out;
  for (std::uint32_t k = 0; k < 64; ++k) {
    Rng rng(31, 0, k);
    ContactState c{rng.isotropic(), overlap_scale * rng.uniform_pos(), velocity_scale * rng.isotropic(),
                   1e-6 * rng.uniform(0.5, 2.0), 2.5e-4 * rng.uniform(0.5, 1.0)};
    Vec3 h = history_scale * rng.uniform() * rng.isotropic();
    if (k % 8 == 0) h = Vec3::Zero();
    if (k % 8 == 1) h = history_scale * c.normal;
    if (k % 8 == 2) c.relative_velocity = 50.0 * velocity_scale * c.normal;  // fast separation: tension
    out.emplace_back(c, h);
  }
  return out;
}

template <class Law>
void check_lanes_equal_scalar(const Law& law, double overlap_scale, double velocity_scale, double history_scale) {
  Material mat = Material::lunar_regolith();
  mat.friction = 0.3;
  const auto p = law.params(pair_properties(mat, mat));
  const auto all = contacts(overlap_scale, velocity_scale, history_scale);
  constexpr std::size_t W = lanes::width;
  int sliding = 0;
  for (std::size_t a = 0; a < all.size(); ++a) {
    // the scalar law
    Vec3 h_ref = all[a].second;
    const ContactForce ref = law.force(p, all[a].first, h_ref, 1e-6);
    const double fn = ref.force.dot(all[a].first.normal);
    sliding += (fn > 0.0 && std::abs(ref.tangential.norm() - mat.friction * fn) < 1e-9 * std::abs(fn));
    // contact a in every lane, the other lanes holding other contacts
    for (std::size_t slot = 0; slot < W; ++slot) {
      LaneContact<lanes::Lanes> lc{};
      for (std::size_t l = 0; l < W; ++l) {
        const auto& [c, h] = all[l == slot ? a : (a + 7 * l + 1) % all.size()];
        const LaneContact<double> one = grain::detail::to_lane(c, h);
        auto put = [&](lanes::Lanes& dst, double v) { lanes::set_lane(dst, l, v); };
        put(lc.nx, one.nx), put(lc.ny, one.ny), put(lc.nz, one.nz), put(lc.overlap, one.overlap);
        put(lc.vx, one.vx), put(lc.vy, one.vy), put(lc.vz, one.vz), put(lc.m_eff, one.m_eff);
        put(lc.r_eff, one.r_eff), put(lc.hx, one.hx), put(lc.hy, one.hy), put(lc.hz, one.hz);
      }
      law.force_lanes(p, lc, 1e-6);
      const std::array<double, 9> got{
          lanes::get_lane(lc.fx, slot),  lanes::get_lane(lc.fy, slot),  lanes::get_lane(lc.fz, slot),
          lanes::get_lane(lc.ftx, slot), lanes::get_lane(lc.fty, slot), lanes::get_lane(lc.ftz, slot),
          lanes::get_lane(lc.hx, slot),  lanes::get_lane(lc.hy, slot),  lanes::get_lane(lc.hz, slot)};
      const std::array<double, 9> want{ref.force[0],      ref.force[1],      ref.force[2],
                                       ref.tangential[0], ref.tangential[1], ref.tangential[2],
                                       h_ref[0],          h_ref[1],          h_ref[2]};
      CHECK(got == want);  // bitwise
    }
  }
  MESSAGE(sliding << " of " << all.size() << " contacts slide");
  CHECK(sliding > 4);  // both Coulomb branches are exercised
  CHECK(sliding < 60);
}

// The linear spring-dashpot without its lane form: Dem falls back to law.force() per contact.
struct PlainLsd {
  LinearSpringDashpot law;
  using Params = LinearSpringDashpot::Params;
  using History = Vec3;
  static constexpr bool enabled = true;
  [[nodiscard]] Params params(const PairProperties& pp) const { return law.params(pp); }
  [[nodiscard]] ContactForce force(const Params& p, const ContactState& c, History& h, double dt) const noexcept {
    return law.force(p, c, h, dt);
  }
  [[nodiscard]] double energy(const Params& p, const ContactState& c, const History& h) const noexcept {
    return law.energy(p, c, h);
  }
  [[nodiscard]] double critical_step(const Params& p, double m, double r) const noexcept {
    return law.critical_step(p, m, r);
  }
};
static_assert(ContactLaw<PlainLsd> && !LaneContactLaw<PlainLsd>);

template <class Law = LinearSpringDashpot>
Grains pile(bool two_materials) {
  Material mat = Material::lunar_regolith();
  mat.friction = 0.4;
  DemSettings s;
  s.time_step = 2e-6;
  s.domain = {Vec3::Zero(), Vec3(7.92e-3, 7.92e-3, 12e-3), {true, true, false}};
  s.skin = 0.1e-3;
  std::vector<Material> mats{mat};
  if (two_materials) mats.push_back(mat);  // identical properties, another index
  Dem<Law, VelocityVerlet, Gravity> sim(mats, s, {}, {}, Gravity{Vec3(0.5, 0, -9.0)});
  sim.add_wall(Wall::contact(Vec3::Zero(), Vec3::UnitZ()));
  std::uint32_t k = 0;
  for (int iz = 0; iz < 6; ++iz)
    for (int iy = 0; iy < 8; ++iy)
      for (int ix = 0; ix < 8; ++ix, ++k) {
        Rng rng(7, 0, k);
        sim.insert({.position = Vec3(0.99e-3 * (ix + 0.5), 0.99e-3 * (iy + 0.5), 0.5e-3 + 0.99e-3 * iz),
                    .velocity = 0.05 * rng.isotropic(),
                    .radius = rng.uniform(0.49e-3, 0.5e-3),
                    .material = two_materials ? static_cast<int>(k % 2) : 0});
      }
  sim.run(400);
  MESSAGE("contacts " << sim.contact_count());
  CHECK(sim.contact_count() > 100);
  return sim.grains();
}
}  // namespace

TEST_CASE("The lane kernel gives each contact exactly the scalar law's force and history, in any lane") {
  SUBCASE("linear spring-dashpot, damping from restitution") {
    check_lanes_equal_scalar(LinearSpringDashpot{}, 1e-6, 0.05, 2e-7);
  }
  SUBCASE("linear spring-dashpot, LAMMPS damping and tangential damping") {
    check_lanes_equal_scalar(LinearSpringDashpot{.gamma_n = 5e4, .gamma_t = 2e4}, 1e-6, 0.05, 2e-7);
  }
  SUBCASE("Hertz-Mindlin") { check_lanes_equal_scalar(HertzMindlin{}, 1e-6, 0.05, 2e-8); }
}

TEST_CASE("Two identical materials give the same packing as one (per-contact path vs lanes)") {
  // With several materials the kernel runs one contact at a time (lanes share parameters);
  // that path must perform exactly the operations of the lanes.
  const Grains one = pile(false);
  const Grains two = pile(true);
  REQUIRE(one.size() == two.size());
  const double worst = (one.positions() - two.positions()).abs().maxCoeff();
  MESSAGE("largest position difference " << worst << " m");
  CHECK(worst == 0.0);  // the same IEEE operations in the same order
}

TEST_CASE("A law without lanes goes through force() per contact and gives the same packing") {
  const Grains lanes_path = pile(false);
  const Grains generic_path = pile<PlainLsd>(false);
  REQUIRE(lanes_path.size() == generic_path.size());
  const double worst = (lanes_path.positions() - generic_path.positions()).abs().maxCoeff();
  MESSAGE("largest position difference " << worst << " m");
  CHECK(worst == 0.0);  // the same IEEE operations in the same order
}
