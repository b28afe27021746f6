// Checkpoints of a DEM run (grain/dem.hpp): written and read back into a Dem built the same way
// (materials, contact law, integrator, external forces, settings, walls, registered columns),
// the continued run is bitwise the run that never stopped. Velocity Verlet carries the forces
// of the last evaluation into the next half kick, and every sum of pass B follows the Verlet
// list's entry order, so the state is more than the grains: it is
//   the grains in store order with every column (position, velocity, angular velocity, force,
//   torque, radius, mass, inverse mass and inertia, temperature, material, persistent id) and
//   the id counter; the registered per-grain columns; the external forces' per-grain state
//   (FieldForce); the wall histories, outlet counts and pending departures; the contact list
//   as it stands (the Verlet list with its build positions and cells, the tangential history
//   and touching flag of every entry, the pairs of grains inserted since the build, the
//   cross-block reactions), so the next rebuild happens at the same step, sorts the same way
//   and carries the same histories; the time, step and rebuild counters and the time step.
// A Dem draws no random numbers. The file is an io/binary_container.hpp container:
//   header   "RGLTDEMC", format version (u32), byte-order marker (u32)              16 bytes
//   "FPRT"   the configuration as named fields (law, integrator, forces, materials, pair
//            parameters, settings, walls, gravity, columns)
//   "CLCK"   time step [s], step, rebuilds, time [s], forces-valid flag, dissipation account
//   "GRNS"   the grains;  "COLS" the registered columns;  "FRCS" external force state
//   "WALL"   wall histories, outlet counts, departures;  "LIST" the contact list
//   trailer  bytes before it (u64), "ENDDEMC!", XXH64 of every byte before it       24 bytes
// Reading checks the header, the trailer against the file size, the checksum over the whole
// file, then the fingerprint field by field (a difference is named), then every count and
// index before use; any failure throws regolith::invalid_argument naming the file and leaves
// the Dem unchanged.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/grain/dem.hpp"
#include "regolith/io/binary_container.hpp"

namespace regolith::grain {

inline constexpr io::ContainerFormat dem_checkpoint_format{
    "DEM checkpoint", {'R', 'G', 'L', 'T', 'D', 'E', 'M', 'C'}, 1, {'E', 'N', 'D', 'D', 'E', 'M', 'C', '!'}};

namespace detail {
// The name of a policy type as the compiler spells it (the same within one build).
template <class T>
std::string checkpoint_type_name() {
  const std::string_view f = __PRETTY_FUNCTION__;
  const auto b = f.find("T = ");
  if (b == std::string_view::npos) return std::string(f);
  const auto e = f.find_first_of(";]", b + 4);
  return std::string(f.substr(b + 4, e - b - 4));
}
inline std::string checkpoint_vec3(const Vec3& v) {
  return "(" + io::ConfigFields::number(v[0]) + ", " + io::ConfigFields::number(v[1]) + ", " +
         io::ConfigFields::number(v[2]) + ")";
}
inline void write_vec3(io::ContainerWriter& w, const Vec3& v) {
  const double a[3] = {v[0], v[1], v[2]};
  w.pod(a);
}
inline Vec3 read_vec3(io::ContainerReader& r, const char* what) {
  const auto a = r.pod<std::array<double, 3>>(what);
  return Vec3(a[0], a[1], a[2]);
}
}  // namespace detail

/// Writes and reads the private state of a Dem and its parts (they befriend it).
struct CheckpointAccess {
  template <class DemT>
  static io::ConfigFields fingerprint(const DemT& dem) {
    using Law = typename DemT::LawType;
    io::ConfigFields f;
    f.add("contact law", detail::checkpoint_type_name<Law>());
    f.add("integrator", detail::checkpoint_type_name<std::decay_t<decltype(dem.integrator_)>>());
    if constexpr (!std::is_empty_v<Law>) f.add_digest("contact law parameters", &dem.law_, sizeof(Law), 1);
    f.add("material count", static_cast<long long>(dem.materials_.size()));
    for (std::size_t m = 0; m < dem.materials_.size(); ++m) {
      const Material& a = dem.materials_[m];
      const double v[8] = {a.density,  a.normal_stiffness, a.tangential_stiffness, a.restitution,
                           a.friction, a.youngs_modulus,   a.poisson_ratio,        a.specific_heat};
      std::string s;
      for (const double x : v) s += (s.empty() ? "" : ", ") + io::ConfigFields::number(x);
      f.add("material " + std::to_string(m), "(" + s + ")");
    }
    using Params = typename DemT::Params;
    if constexpr (!std::is_empty_v<Params>)
      f.add_digest("pair parameters", dem.pair_params_.data(), dem.pair_params_.size() * sizeof(Params),
                   dem.pair_params_.size());
    const DemSettings& s = dem.settings_;
    f.add("domain lower corner [m]", detail::checkpoint_vec3(s.domain.lo));
    f.add("domain upper corner [m]", detail::checkpoint_vec3(s.domain.hi));
    f.add("domain periodic axes", std::to_string(int(s.domain.periodic[0])) +
                                      std::to_string(int(s.domain.periodic[1])) +
                                      std::to_string(int(s.domain.periodic[2])));
    f.add("skin [m]", s.skin);
    f.add("max overlap fraction", s.max_overlap_fraction);
    f.add("sort every", static_cast<long long>(s.sort_every));
    f.add("neighbour search", static_cast<long long>(s.neighbor_search));
    f.add("rebuild interval [steps]", s.rebuild_interval);
    const auto& walls = dem.walls_.walls_;
    f.add("wall count", static_cast<long long>(walls.size()));
    for (std::size_t k = 0; k < walls.size(); ++k) {
      const Wall& w = walls[k];
      f.add("wall " + std::to_string(k), "'" + w.name + "' kind " + std::to_string(int(w.kind)) + " material " +
                                             std::to_string(w.material) + " point " + detail::checkpoint_vec3(w.point) +
                                             " normal " + detail::checkpoint_vec3(w.normal) + " radius " +
                                             io::ConfigFields::number(w.radius));
    }
    std::size_t k = 0;
    std::apply(
        [&](const auto&... fs) {
          (
              [&] {
                using F = std::decay_t<decltype(fs)>;
                const std::string p = "external force " + std::to_string(k++);
                f.add(p, detail::checkpoint_type_name<F>());
                if constexpr (std::is_same_v<F, Gravity>)
                  f.add(p + " acceleration [m/s^2]", detail::checkpoint_vec3(fs.acceleration));
              }(),
              ...);
        },
        dem.forces_);
    const auto& cols = dem.columns_.cols_;
    f.add("column count", static_cast<long long>(cols.size()));
    for (std::size_t c = 0; c < cols.size(); ++c)
      f.add("column " + std::to_string(c),
            "'" + cols[c]->name + "' of " + std::to_string(cols[c]->element_bytes()) + " bytes");
    return f;
  }

  template <class DemT>
  static void save(const DemT& dem, std::ostream& os) {
    using Law = typename DemT::LawType;
    io::ContainerWriter w(os);
    dem_checkpoint_format.write_header(w);
    w.tag("FPRT");
    fingerprint(dem).write(w);

    w.tag("CLCK");
    w.pod(dem.settings_.time_step);
    w.pod(dem.step_);
    w.pod(dem.rebuilds_);
    w.pod(dem.time_);
    w.pod(static_cast<std::uint8_t>(dem.forces_valid_));
    w.pod(static_cast<std::uint8_t>(dem.account_on_));
    w.pod(static_cast<std::int64_t>(dem.account_ ? static_cast<std::int64_t>(dem.account_->index) : -1));
    w.vec(dem.min_mass_);
    w.vec(dem.min_radius_);

    w.tag("GRNS");
    const Grains& g = dem.grains_;
    const auto n = static_cast<std::size_t>(g.n_);
    w.pod(static_cast<std::uint64_t>(n));
    w.pod(g.next_id_);
    for (const Array3X* a : {&g.x_, &g.v_, &g.w_, &g.f_, &g.t_}) w.array(a->data(), 3 * n);
    for (const auto* a : {&g.radius_, &g.mass_, &g.inv_mass_, &g.inv_inertia_, &g.temperature_}) w.vec(*a);
    w.vec(g.material_);
    w.vec(g.id_);

    w.tag("COLS");
    for (const auto& c : dem.columns_.cols_) {
      const void* p = c->bytes();
      if (p == nullptr && c->count() > 0)
        throw invalid_argument("regolith: DEM checkpoint: the grain column '" + c->name +
                               "' holds a type that is not trivially copyable");
      w.pod(static_cast<std::uint64_t>(c->count() * c->element_bytes()));  // bytes
      w.raw(p, c->count() * c->element_bytes());
    }

    w.tag("FRCS");
    std::apply([&](const auto&... fs) { (save_force(w, fs), ...); }, dem.forces_);

    w.tag("WALL");
    const auto& ws = dem.walls_;
    w.pod(static_cast<std::uint64_t>(ws.wall_history_.size()));
    for (const auto& h : ws.wall_history_) save_histories(w, h);
    w.vec(ws.outlet_counts_);
    w.pod(static_cast<std::uint64_t>(ws.departures_.size()));
    for (const Departure& d : ws.departures_) {
      w.pod(d.id);
      w.pod(d.wall);
      w.pod(d.time);
      detail::write_vec3(w, d.position);
      detail::write_vec3(w, d.velocity);
      detail::write_vec3(w, d.angular_velocity);
      w.pod(d.radius);
      w.pod(d.mass);
      w.pod(d.temperature);
    }

    w.tag("LIST");
    const auto& c = dem.contacts_;
    w.vec(c.listed_index_);
    w.pod(static_cast<std::int64_t>(c.block_grains_));
    w.pod(c.r_max_);
    w.pod(static_cast<std::uint8_t>(c.dirty_));
    if constexpr (Law::enabled) {
      const VerletList& l = c.list_;
      w.pod(l.skin_);
      for (const auto* a : {&l.offsets_, &l.partners_, &l.t_offsets_, &l.t_entries_, &l.t_slot_}) w.vec(*a);
      w.pod(static_cast<std::uint64_t>(l.x_build_.cols()));
      w.array(l.x_build_.data(), static_cast<std::size_t>(l.x_build_.size()));
      const CellGrid& cg = l.cells_;
      w.pod(cg.n_);
      w.pod(cg.size_);
      w.pod(cg.lo_);
      w.pod(cg.periodic_);
      for (const auto* a : {&cg.cell_, &cg.start_, &cg.members_, &cg.table_, &cg.nb_}) w.vec(*a);
      w.pod(static_cast<std::uint8_t>(cg.sparse_));
      w.vec(cg.cell_keys_);
      w.pod(cg.table_bits_);
      w.vec(cg.nb_count_);
      save_histories(w, c.history_);
      w.vec(c.active_);
      w.pod(static_cast<std::uint64_t>(c.reactions_.size()));
      for (const Reaction& r : c.reactions_) {
        detail::write_vec3(w, r.force);
        detail::write_vec3(w, r.torque);
      }
      for (const auto* a : {&c.cross_slot_, &c.cross_offsets_, &c.owner_}) w.vec(*a);
      w.vec(c.entry_mass_);
      w.vec(c.image_code_);
      w.pod(c.image_shift_);
      w.pod(static_cast<std::int32_t>(c.image_mode_));
      w.pod(static_cast<std::uint64_t>(c.pending_.size()));
      for (const auto& p : c.pending_) {
        w.pod(p.i);
        w.pod(p.j);
        save_history(w, p.history);
        w.pod(static_cast<std::uint8_t>(p.active));
      }
      w.vec(c.pending_ref_);
    }
    w.finish(dem_checkpoint_format.end_marker);
  }

  template <class DemT>
  static void load(DemT& dem, std::istream& is, const std::string& label, std::uint64_t file_bytes) {
    using Law = typename DemT::LawType;
    io::ContainerReader r = dem_checkpoint_format.open(is, label, file_bytes);
    r.tag("FPRT");
    fingerprint(dem).check(r, label, "Dem");

    r.tag("CLCK");
    const auto dt = r.pod<double>("the time step");
    if (!(dt > 0.0) || !std::isfinite(dt)) r.fail_at("has a time step of " + io::ConfigFields::number(dt) + " s");
    const auto step = r.pod<long long>("the step count");
    const auto rebuilds = r.pod<long long>("the rebuild count");
    const auto time = r.pod<double>("the time");
    if (step < 0 || rebuilds < 0 || !std::isfinite(time)) r.fail_at("has negative counters or a non-finite time");
    const bool forces_valid = flag(r, "the forces-valid flag");
    const bool account_on = flag(r, "the dissipation-account flag");
    const auto account = r.pod<std::int64_t>("the dissipation column");
    const std::size_t nm = dem.materials_.size();
    auto min_mass = r.vec_of<double>(nm, "the lightest grain per material");
    auto min_radius = r.vec_of<double>(nm, "the smallest grain per material");
    if (account < -1 || account >= static_cast<std::int64_t>(dem.columns_.cols_.size()))
      r.fail_at("names dissipation column " + std::to_string(account));

    r.tag("GRNS");
    const auto n = r.pod<std::uint64_t>("the grain count");
    if (n > (std::uint64_t{1} << 36) || n > r.left() / Grains::bytes_per_grain())
      r.fail_at("claims " + std::to_string(n) + " grains, more than the file can hold");
    Grains g;
    g.n_ = static_cast<Index>(n);
    g.next_id_ = r.pod<std::uint64_t>("the id counter");
    for (Array3X* a : {&g.x_, &g.v_, &g.w_, &g.f_, &g.t_}) {
      const auto v = r.vec_of<double>(3 * n, "a grain vector column");
      a->resize(3, static_cast<Index>(n));
      if (n > 0) std::memcpy(a->data(), v.data(), v.size() * sizeof(double));
    }
    for (auto* a : {&g.radius_, &g.mass_, &g.inv_mass_, &g.inv_inertia_, &g.temperature_})
      *a = r.vec_of<double>(n, "a grain column");
    g.material_ = r.vec_of<int>(n, "the grain materials");
    g.id_ = r.vec_of<std::uint64_t>(n, "the grain ids");
    if (g.next_id_ > (std::uint64_t{1} << 40)) r.fail_at("has an id counter of " + std::to_string(g.next_id_));
    g.index_of_id_.assign(static_cast<std::size_t>(g.next_id_), -1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t id = g.id_[i];
      if (id >= g.next_id_ || g.index_of_id_[id] >= 0)
        r.fail_at("has a repeated or unassigned grain id " + std::to_string(id));
      g.index_of_id_[id] = static_cast<Index>(i);
      if (g.material_[i] < 0 || static_cast<std::size_t>(g.material_[i]) >= nm)
        r.fail_at("has a grain of material " + std::to_string(g.material_[i]));
    }

    r.tag("COLS");
    std::vector<std::vector<char>> columns;
    for (const auto& c : dem.columns_.cols_) {
      if (c->bytes() == nullptr && c->count() > 0) r.fail("the grain column '" + c->name + "' cannot be restored");
      columns.push_back(r.vec_of<char>(n * c->element_bytes(), "a registered column"));
    }

    r.tag("FRCS");
    std::vector<std::vector<double>> forces;
    std::apply([&](auto&... fs) { (load_force(r, fs, n, forces), ...); }, dem.forces_);

    r.tag("WALL");
    auto& ws = dem.walls_;
    const auto nw = r.pod<std::uint64_t>("the contact wall count");
    if (nw != ws.wall_history_.size()) r.fail_at("has " + std::to_string(nw) + " contact walls");
    std::vector<std::vector<typename DemT::History>> wall_history(nw);
    for (auto& h : wall_history) h = load_histories<typename DemT::History>(r, n, n, "wall histories");
    auto outlet_counts = r.vec_of<long long>(ws.outlet_counts_.size(), "the outlet counts");
    const auto nd = r.pod<std::uint64_t>("the departure count");
    if (nd > r.left() / 116) r.fail_at("claims " + std::to_string(nd) + " departures");
    std::vector<Departure> departures(nd);
    for (Departure& d : departures) {
      d.id = r.pod<std::uint64_t>("a departure");
      d.wall = r.pod<int>("a departure");
      d.time = r.pod<double>("a departure");
      d.position = detail::read_vec3(r, "a departure");
      d.velocity = detail::read_vec3(r, "a departure");
      d.angular_velocity = detail::read_vec3(r, "a departure");
      d.radius = r.pod<double>("a departure");
      d.mass = r.pod<double>("a departure");
      d.temperature = r.pod<double>("a departure");
    }

    r.tag("LIST");
    using List = std::decay_t<decltype(dem.contacts_)>;
    List c;
    c.listed_index_ = read_indices<Index>(r, n, static_cast<std::int64_t>(n), "the listed indices");
    c.block_grains_ = static_cast<Index>(r.pod<std::int64_t>("the block size"));
    if (c.block_grains_ < 1) r.fail_at("has a block size of " + std::to_string(c.block_grains_));
    c.r_max_ = r.pod<double>("the largest radius at the build");
    c.dirty_ = flag(r, "the dirty flag");
    if constexpr (Law::enabled) {
      VerletList& l = c.list_;
      l.skin_ = r.pod<double>("the skin");
      const auto off = read_counted<std::int32_t>(r, "the list offsets");
      const std::int64_t nl = off.empty() ? -1 : static_cast<std::int64_t>(off.size()) - 1;
      if (nl > static_cast<std::int64_t>(n)) r.fail_at("lists more grains than the store holds");
      if (!off.empty() && off[0] != 0) r.fail_at("has list offsets that do not start at 0");
      for (std::size_t i = 1; i < off.size(); ++i)
        if (off[i] < off[i - 1]) r.fail_at("has decreasing list offsets");
      const std::size_t entries = off.empty() ? 0 : static_cast<std::size_t>(off.back());
      l.offsets_ = off;
      const std::int64_t rows = std::max<std::int64_t>(nl, 0);
      l.partners_ = read_indices<std::int32_t>(r, entries, rows, "the list partners", false);
      l.t_offsets_ = read_counted<std::int32_t>(r, "the transpose offsets");
      l.t_entries_ = read_indices<std::int32_t>(r, entries, static_cast<std::int64_t>(entries), "the transpose", false);
      l.t_slot_ =
          read_indices<std::int32_t>(r, entries, static_cast<std::int64_t>(entries), "the transpose slots", false);
      if (l.t_offsets_.size() != static_cast<std::size_t>(rows) + 1 && !(nl < 0 && l.t_offsets_.empty()))
        r.fail_at("has a transpose of the wrong size");
      for (std::size_t i = 1; i < l.t_offsets_.size(); ++i)
        if (l.t_offsets_[i] < l.t_offsets_[i - 1] || l.t_offsets_[i] > static_cast<std::int32_t>(entries))
          r.fail_at("has transpose offsets out of order");
      const auto xb = r.pod<std::uint64_t>("the build position count");
      if (xb != static_cast<std::uint64_t>(rows)) r.fail_at("has build positions of another list");
      const auto xv = r.vec_of<double>(3 * xb, "the build positions");
      l.x_build_.resize(3, static_cast<Index>(xb));
      if (xb > 0) std::memcpy(l.x_build_.data(), xv.data(), xv.size() * sizeof(double));
      if (nl >= 0) l.image_ = MinimumImage(dem.settings_.domain);
      CellGrid& cg = l.cells_;
      cg.n_ = r.pod<std::array<int, 3>>("the cell grid");
      cg.size_ = r.pod<std::array<double, 3>>("the cell grid");
      cg.lo_ = r.pod<std::array<double, 3>>("the cell grid");
      cg.periodic_ = r.pod<std::array<bool, 3>>("the cell grid");
      for (int d = 0; d < 3; ++d)
        if (cg.n_[static_cast<std::size_t>(d)] < 1 || cg.n_[static_cast<std::size_t>(d)] > 1000000)
          r.fail_at("has a cell grid of " + std::to_string(cg.n_[static_cast<std::size_t>(d)]) + " cells on an axis");
      const std::int64_t cells = std::int64_t{cg.n_[0]} * cg.n_[1] * cg.n_[2];
      cg.cell_ = read_counted<std::int32_t>(r, "the grain cells");
      cg.start_ = read_counted<std::int32_t>(r, "the cell starts");
      cg.members_ = read_indices<std::int32_t>(r, static_cast<std::size_t>(rows), rows, "the cell members", true, true);
      cg.table_ = read_counted<std::int32_t>(r, "the cell table");
      cg.nb_ = read_counted<std::int32_t>(r, "the cell neighbours");
      cg.sparse_ = flag(r, "the sparse flag");
      cg.cell_keys_ = read_counted<std::uint64_t>(r, "the cell keys");
      cg.table_bits_ = r.pod<int>("the cell table size");
      cg.nb_count_ = read_counted<std::uint8_t>(r, "the neighbour counts");
      const std::int64_t ncell = cg.sparse_ ? static_cast<std::int64_t>(cg.cell_keys_.size()) : cells;
      if (!cg.members_.empty() || !cg.cell_.empty()) {
        if (cg.cell_.size() != cg.members_.size() || cg.start_.size() != static_cast<std::size_t>(ncell) + 1)
          r.fail_at("has a cell grid of inconsistent sizes");
        for (const std::int32_t k : cg.cell_)
          if (k < 0 || k >= ncell) r.fail_at("has a grain in cell " + std::to_string(k));
        for (std::size_t i = 1; i < cg.start_.size(); ++i)
          if (cg.start_[i] < cg.start_[i - 1] || cg.start_[i] > static_cast<std::int32_t>(rows))
            r.fail_at("has cell starts out of order");
      }
      if (cg.sparse_ &&
          (cg.table_bits_ < 1 || cg.table_bits_ > 40 || cg.table_.size() != (std::size_t{1} << cg.table_bits_) ||
           cg.nb_.size() != 27 * cg.cell_keys_.size() || cg.nb_count_.size() != cg.cell_keys_.size()))
        r.fail_at("has a sparse cell grid of inconsistent sizes");
      if (cg.sparse_) {
        for (const std::int32_t k : cg.table_)
          if (k < -1 || k >= ncell) r.fail_at("has a cell table entry " + std::to_string(k));
        for (std::size_t cell = 0; cell < cg.nb_count_.size(); ++cell) {
          if (cg.nb_count_[cell] > 27) r.fail_at("has a cell with more than 27 neighbours");
          for (std::size_t m = 0; m < cg.nb_count_[cell]; ++m)
            if (cg.nb_[27 * cell + m] < 0 || cg.nb_[27 * cell + m] >= ncell)
              r.fail_at("has a neighbour cell out of range");
        }
      }
      c.history_ = load_histories<typename DemT::History>(r, entries, entries, "the contact histories");
      c.active_ = r.vec_of<std::uint8_t>(entries, "the touching flags");
      const auto nr = r.pod<std::uint64_t>("the cross-block reaction count");
      if (nr > entries) r.fail_at("has more cross-block reactions than list entries");
      c.reactions_.resize(nr);
      for (Reaction& x : c.reactions_) {
        x.force = detail::read_vec3(r, "a reaction");
        x.torque = detail::read_vec3(r, "a reaction");
      }
      c.cross_slot_ = read_indices<std::int32_t>(r, entries, static_cast<std::int64_t>(nr), "the cross slots");
      c.cross_offsets_ = read_counted<std::int32_t>(r, "the cross offsets");
      if (c.cross_offsets_.size() != (nl < 0 ? 0 : static_cast<std::size_t>(rows) + 1))
        r.fail_at("has cross offsets of another list");
      for (std::size_t i = 1; i < c.cross_offsets_.size(); ++i)
        if (c.cross_offsets_[i] < c.cross_offsets_[i - 1] || c.cross_offsets_[i] > static_cast<std::int32_t>(nr))
          r.fail_at("has cross offsets out of order");
      c.owner_ = read_indices<std::int32_t>(r, entries, rows, "the entry rows", false);
      c.entry_mass_ = r.vec_of<double>(entries, "the effective masses");
      c.image_code_ = r.vec_of_either<std::uint8_t>(0, entries, "the image codes");
      for (const std::uint8_t k : c.image_code_)
        if (k >= 64) r.fail_at("has an image code " + std::to_string(int(k)));
      c.image_shift_ = r.pod<decltype(c.image_shift_)>("the image shifts");
      const auto mode = r.pod<std::int32_t>("the image mode");
      if (mode < 0 || mode > 2) r.fail_at("has image mode " + std::to_string(mode));
      c.image_mode_ = static_cast<ImageMode>(mode);
      if (c.image_mode_ == ImageMode::fixed && c.image_code_.size() != entries)
        r.fail_at("has fixed images without an image code per entry");
      const auto np = r.pod<std::uint64_t>("the pending pair count");
      if (np > r.left() / 8) r.fail_at("claims " + std::to_string(np) + " pending pairs");
      c.pending_.resize(np);
      for (auto& p : c.pending_) {
        p.i = r.pod<std::int32_t>("a pending pair");
        p.j = r.pod<std::int32_t>("a pending pair");
        if (p.i < 0 || p.j <= p.i || static_cast<std::uint64_t>(p.j) >= n) r.fail_at("has a pending pair out of range");
        p.history = load_history<typename DemT::History>(r);
        p.active = flag(r, "a pending flag");
      }
      c.pending_ref_ = read_counted<double>(r, "the insertion points");
      if (c.pending_ref_.size() % 3 != 0 || c.pending_ref_.size() > 3 * n)
        r.fail_at("has insertion points of another store");
    }
    if (r.left() != 0) r.fail_at("has " + std::to_string(r.left()) + " unread bytes before the trailer");

    // everything read and checked: commit
    dem.settings_.time_step = dt;
    dem.step_ = step;
    dem.rebuilds_ = rebuilds;
    dem.time_ = time;
    dem.forces_valid_ = forces_valid;
    dem.account_on_ = account_on;
    if (account >= 0)
      dem.account_ = ColumnHandle<double>{static_cast<std::size_t>(account)};
    else
      dem.account_.reset();
    dem.min_mass_ = std::move(min_mass);
    dem.min_radius_ = std::move(min_radius);
    dem.grains_ = std::move(g);
    for (std::size_t k = 0; k < columns.size(); ++k) {
      auto& col = *dem.columns_.cols_[k];
      col.resize(static_cast<std::size_t>(n));
      if (n > 0) std::memcpy(col.bytes(), columns[k].data(), columns[k].size());
    }
    std::size_t fk = 0;
    std::apply([&](auto&... fs) { (commit_force(fs, forces, fk), ...); }, dem.forces_);
    ws.wall_history_ = std::move(wall_history);
    ws.outlet_counts_ = std::move(outlet_counts);
    ws.departures_ = std::move(departures);
    dem.contacts_ = std::move(c);
    dem.cross_dis_.clear();
  }

 private:
  static bool flag(io::ContainerReader& r, const char* what) {
    const auto f = r.pod<std::uint8_t>(what);
    if (f > 1) r.fail_at(std::string(what) + " is " + std::to_string(int(f)) + ", not 0 or 1");
    return f == 1;
  }
  template <class T>
  static std::vector<T> read_counted(io::ContainerReader& r, const char* what) {
    const auto n = r.pod<std::uint64_t>(what);
    if (n > r.left() / sizeof(T)) r.fail_at(std::string(what) + " claims more entries than the file holds");
    std::vector<T> v(static_cast<std::size_t>(n));
    for (auto& x : v) x = r.pod<T>(what);
    return v;
  }
  // `count` indices, each in [0, bound) (or [-1, bound) when minus_one), optionally distinct.
  template <class T>
  static std::vector<T> read_indices(io::ContainerReader& r, std::size_t count, std::int64_t bound, const char* what,
                                     bool minus_one = true, bool distinct = false) {
    auto v = r.vec_of<T>(count, what);
    std::vector<char> seen(distinct ? static_cast<std::size_t>(std::max<std::int64_t>(bound, 0)) : 0, 0);
    for (const T k : v) {
      const auto x = static_cast<std::int64_t>(k);
      if (x >= bound || x < (minus_one ? -1 : 0)) r.fail_at(std::string(what) + " has an index " + std::to_string(x));
      if (distinct && x >= 0) {
        if (seen[static_cast<std::size_t>(x)]) r.fail_at(std::string(what) + " repeats index " + std::to_string(x));
        seen[static_cast<std::size_t>(x)] = 1;
      }
    }
    return v;
  }
  template <class H>
  static void save_history(io::ContainerWriter& w, const H& h) {
    if constexpr (std::is_same_v<H, Vec3>)
      detail::write_vec3(w, h);
    else if constexpr (!std::is_empty_v<H>) {
      static_assert(std::is_trivially_copyable_v<H>, "a contact history must be a Vec3 or trivially copyable");
      w.pod(h);
    }
  }
  template <class H>
  static H load_history(io::ContainerReader& r) {
    if constexpr (std::is_same_v<H, Vec3>)
      return detail::read_vec3(r, "a contact history");
    else if constexpr (!std::is_empty_v<H>)
      return r.pod<H>("a contact history");
    else
      return H{};
  }
  template <class H>
  static void save_histories(io::ContainerWriter& w, const std::vector<H>& h) {
    w.pod(static_cast<std::uint64_t>(h.size()));
    for (const H& x : h) save_history(w, x);
  }
  template <class H>
  static std::vector<H> load_histories(io::ContainerReader& r, std::size_t a, std::size_t b, const char* what) {
    const auto n = r.pod<std::uint64_t>(what);
    if ((n != a && n != b) || (!std::is_empty_v<H> && n > r.left() / sizeof(double)))
      r.fail_at(std::string(what) + " has " + std::to_string(n) + " entries, this run expects " + std::to_string(a));
    std::vector<H> v(static_cast<std::size_t>(n));
    for (H& x : v) x = load_history<H>(r);
    return v;
  }
  // External forces: FieldForce's per-grain force and heat; stateless or constant forces
  // (Gravity: its acceleration is in the fingerprint) hold nothing.
  template <class F>
  static void save_force(io::ContainerWriter& w, const F& f) {
    if constexpr (std::is_same_v<F, FieldForce>) {
      w.pod(static_cast<std::uint64_t>(f.force.cols()));
      w.array(f.force.data(), static_cast<std::size_t>(f.force.size()));
      w.vec(f.heat);
    } else {
      static_assert(std::is_same_v<F, Gravity> || std::is_empty_v<F>,
                    "an external force with state needs its members in grain/checkpoint.hpp (save_force, load_force)");
    }
  }
  template <class F>
  static void load_force(io::ContainerReader& r, const F&, std::uint64_t n, std::vector<std::vector<double>>& out) {
    if constexpr (std::is_same_v<F, FieldForce>) {
      const auto cols = r.pod<std::uint64_t>("the field force's grain count");
      if (cols > n) r.fail_at("has a field force for " + std::to_string(cols) + " grains");
      out.push_back(r.vec_of<double>(3 * cols, "the field force"));
      out.push_back(read_counted<double>(r, "the field heat"));
      if (out.back().size() > n) r.fail_at("has a field heat for more grains than the store holds");
    }
  }
  template <class F>
  static void commit_force(F& f, std::vector<std::vector<double>>& in, std::size_t& k) {
    if constexpr (std::is_same_v<F, FieldForce>) {
      const auto& v = in[k++];
      f.force.resize(3, static_cast<Index>(v.size() / 3));
      if (!v.empty()) std::memcpy(f.force.data(), v.data(), v.size() * sizeof(double));
      f.heat = std::move(in[k++]);
    }
  }
};

/// Writes the state of a Dem to a stream (the bytes of save_checkpoint's file).
template <class DemT>
void write_checkpoint(const DemT& dem, std::ostream& os) {
  CheckpointAccess::save(dem, os);
}
/// Reads a stream written by write_checkpoint (`bytes` long; `label` names it in messages).
template <class DemT>
void read_checkpoint(DemT& dem, std::istream& is, const std::string& label, std::uint64_t bytes) {
  CheckpointAccess::load(dem, is, label, bytes);
}

/// Writes the full state of a Dem to a file, through a temporary file renamed into place.
template <class DemT>
void save_checkpoint(const DemT& dem, const std::filesystem::path& path) {
  io::write_file_atomically(path, "DEM checkpoint", [&](std::ostream& os) { CheckpointAccess::save(dem, os); });
}

/// Reads a checkpoint into a Dem built the same way (materials, law, integrator, forces,
/// settings other than the time step, walls, registered columns): continuing it is bitwise
/// the run that never stopped. Throws invalid_argument naming the file and the problem (a
/// missing or damaged file, another format, another configuration naming what differs); the
/// Dem is unchanged then.
template <class DemT>
void load_checkpoint(DemT& dem, const std::filesystem::path& path) {
  std::ifstream is;
  const std::uint64_t bytes = io::open_for_reading(is, path, "DEM checkpoint");
  CheckpointAccess::load(dem, is, "DEM checkpoint " + path.string(), bytes);
}

}  // namespace regolith::grain
