// The staged plume-surface scene gives the same bits with 1 and 2 threads: its random numbers
// are keyed by (seed, step, cell / molecule / grain id), its sums run in fixed orders, and
// every per-thread accumulator is merged in store order. The smoke scene of
// tests/support/smoke_plume_surface.hpp, run through stages 2-5 with two-way coupling and
// heat, with enough molecules and grains that the gas, the contact and the coupling loops take
// their parallel paths. Without OpenMP both runs would be the one serial run: skipped then.
#include <doctest/doctest.h>

#include <cstring>
#include <regolith/coupling.hpp>
#include <regolith/erosion.hpp>
#include <regolith/gas.hpp>
#include <regolith/grain.hpp>
#include <regolith/scene.hpp>
#include <vector>

#include "smoke_plume_surface.hpp"

using namespace regolith;

namespace {

#ifdef _OPENMP
constexpr bool have_openmp = true;
#else
constexpr bool have_openmp = false;
#endif

// 20 cm cells, ~500 molecules emitted a step (a few 1e4 in the domain, above the gas loops'
// parallel threshold), parcels of 10 real grains (thousands of grains by stage 5).
constexpr double cell = 0.2, emitted = 500.0, weight = 10.0;

struct Outcome {
  std::vector<double> plume_field, final_field;  // every column of every cell
  std::vector<double> grains;                    // position, velocity, temperature of each grain
  std::vector<double> ledger, flux;
  long long molecules = 0, grain_count = 0;
};

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void append_field(std::vector<double>& out, const gas::GasField& f) {
  for (std::uint32_t k = 0; k < f.column_count(); ++k) {
    const auto col = f.column(k);
    out.insert(out.end(), col.begin(), col.end());
  }
}

Outcome run(int threads) {
  ScopedThreads guard(threads);
  auto scheme = coupling::TwoWay<coupling::WithHeat>{};
  scheme.settings.parcel_weight = weight;
  scene::PlumeSurface sc(test::smoke::make_gas(cell, emitted, 7), test::smoke::make_dem(), scheme,
                         test::smoke::erosion_setup(weight, 11));
  scene::Stages s;
  s.plume = {.max_steps = 60, .sample_steps = 40, .batch_steps = 20};
  s.grains = {.max_time = 2e-3, .sample_time = 1e-3, .sample_every = 5};
  s.two_way = {.max_steps = 20, .sample_steps = 20, .batch_steps = 10};
  s.grains_again = {.max_time = 1e-3, .sample_time = 1e-3, .sample_every = 5};
  sc.run(s);
  Outcome o;
  append_field(o.plume_field, sc.plume_field());
  append_field(o.final_field, sc.two_way_field());
  const auto& g = sc.dem().grains();
  for (Index i = 0; i < g.size(); ++i) {
    const Vec3 x = g.position(i), v = g.velocity(i);
    o.grains.insert(o.grains.end(), {x[0], x[1], x[2], v[0], v[1], v[2], g.temperature(i)});
  }
  const scene::MassLedger m = sc.mass_ledger();
  o.ledger = {m.eroded,
              m.held,
              m.released,
              m.in_domain,
              m.departed,
              static_cast<double>(m.released_grains),
              static_cast<double>(m.in_domain_grains),
              static_cast<double>(m.departed_grains)};
  o.flux.assign(sc.erosion_flux().begin(), sc.erosion_flux().end());
  o.molecules = static_cast<long long>(sc.gas().store().size());
  o.grain_count = static_cast<long long>(g.size());
  return o;
}

}  // namespace

TEST_CASE("the plume-surface scene gives bitwise the same fields, grains, ledger and flux with 1 and 2 threads" *
          doctest::skip(!have_openmp)) {
  const Outcome one = run(1), two = run(2);
  MESSAGE(one.molecules, " molecules, ", one.grain_count, " grains at the end");
  // The parallel paths ran: the gas above its threshold, the grains above the contact and
  // coupling loops' (docs/performance-*.md).
  CHECK(one.molecules > gas::parallel_threshold);
  CHECK(one.grain_count > coupling::detail::parallel_grains);
  CHECK(one.plume_field.size() > 0);
  CHECK(same_bits(one.plume_field, two.plume_field));
  CHECK(same_bits(one.final_field, two.final_field));
  CHECK(one.grain_count == two.grain_count);
  CHECK(same_bits(one.grains, two.grains));
  CHECK(same_bits(one.ledger, two.ledger));
  CHECK(one.ledger[0] > 0.0);  // something eroded
  CHECK(same_bits(one.flux, two.flux));
}
