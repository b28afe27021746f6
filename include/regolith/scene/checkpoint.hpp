// Save and resume of the staged plume-surface scene (scene/plume_surface.hpp) after any stage:
// PlumeSurface::save and PlumeSurface::resume, defined here after the class. A scene stopped
// after stage k, saved, and read back into a scene built the same way continues with stage
// k + 1 bitwise as the scene that never stopped: every random number of the parts is keyed
// by counters (DSMC: seed, step, cell; injector: seed, ring, release count), so the state is
// data. One io/binary_container.hpp container holds
//   header   "RGLTSCNE", format version (u32), byte-order marker (u32)              16 bytes
//   "FPRT"   the scene's configuration (parcel weight, ground, erosion and injector settings,
//            the policy types) as named fields
//   "STAG"   the last stage done, the last stage run, the grains' step bound, history_every
//   "RPRT"   the four stage reports (with their coupling ledgers)
//   "GAS "   the gas checkpoint's bytes (gas/checkpoint.hpp, its own checksum and fingerprint)
//   "DEM "   the Dem checkpoint's bytes (grain/checkpoint.hpp, likewise)
//   "FLDS"   the stage-2 and stage-4 gas fields (gas/gas_field.hpp files' bytes, if present)
//   "EROS"   the calibrated law coefficient, the loads and erosion fluxes per ring (current and
//            stage 2's)
//   "INJE"   the injector: its rings and accumulators (held, eroded, released mass, next
//            diameter, release counts per ring)
//   "PHAS"   the grain-phase samplers of stages 3 and 5 (if sampled)
//   "DEPT"   every departure, the departed mass, momentum and count
//   "OUTF"   the outflow ledger's records;  "HIST" the history rows
//   trailer  bytes before it (u64), "ENDSCNE!", XXH64 of every byte before it        24 bytes
// The hand-off (BallisticHandOff) is rebuilt by following the saved departures again in
// order: its sums are accumulated grain by grain in departure order, so they are the same bits
// as the ones accumulated during the run. Observers (e.g. SprayWatch, TrajectoryRecorder) are
// the caller's and are not in the file: an observer that accumulates over stages sees only
// the stages run after the resume.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "regolith/gas/checkpoint.hpp"
#include "regolith/grain/checkpoint.hpp"
#include "regolith/io/binary_container.hpp"
#include "regolith/scene/plume_surface.hpp"

namespace regolith::scene {

inline constexpr io::ContainerFormat scene_checkpoint_format{
    "scene checkpoint", {'R', 'G', 'L', 'T', 'S', 'C', 'N', 'E'}, 1, {'E', 'N', 'D', 'S', 'C', 'N', 'E', '!'}};

/// Writes and reads the private state of a PlumeSurface (it befriends this).
struct SceneCheckpointAccess {
  template <class Sc>
  static io::ConfigFields fingerprint(const Sc& sc) {
    using grain::detail::checkpoint_type_name;
    io::ConfigFields f;
    f.add("gas", checkpoint_type_name<typename Sc::gas_type>());
    f.add("dem", checkpoint_type_name<typename Sc::dem_type>());
    f.add("coupling scheme", checkpoint_type_name<typename Sc::scheme_type>());
    f.add("erosion law", checkpoint_type_name<std::decay_t<decltype(sc.erosion_.law)>>());
    f.add("diameter sampler", checkpoint_type_name<std::decay_t<decltype(sc.erosion_.sizes)>>());
    f.add("hand-off", checkpoint_type_name<std::decay_t<decltype(sc.hand_off_)>>());
    f.add("parcel weight W", sc.parcel_weight());
    f.add("ground [m]", sc.ground_.ground);
    const auto& e = sc.erosion_;
    f.add("erosion load height [m]", e.load_height);
    f.add("erosion wall shear", e.wall_shear ? "on" : "off");
    f.add("erosion radius [m]", e.erosion_radius);
    f.add("erosion calibration height [m]",
          e.calibrate_at_height ? io::ConfigFields::number(*e.calibrate_at_height) : "none");
    const auto& i = e.injector;
    f.add("injector grain density [kg/m^3]", i.grain_density);
    f.add("injector temperature [K]", i.temperature);
    f.add("injector material", static_cast<long long>(i.material));
    f.add("injector rotation", i.rotation ? "on" : "off");
    f.add("injector seed", std::to_string(i.seed));
    return f;
  }

  template <class Sc>
  static void save(const Sc& sc, const std::filesystem::path& path) {
    require(sc.done_ >= 2, "PlumeSurface::save: nothing to save before stage 2 has run");
    // the parts' own files first, as bytes
    std::ostringstream gas_bytes, dem_bytes;
    gas::CheckpointAccess::save(sc.gas_, gas_bytes);
    grain::write_checkpoint(sc.dem_, dem_bytes);
    const std::string plume = field_bytes(sc.plume_field_, path), two_way = field_bytes(sc.two_way_field_, path);
    io::write_file_atomically(path, "scene checkpoint", [&](std::ostream& os) {
      io::ContainerWriter w(os);
      scene_checkpoint_format.write_header(w);
      w.tag("FPRT");
      fingerprint(sc).write(w);
      w.tag("STAG");
      w.pod(static_cast<std::int32_t>(sc.done_));
      w.pod(static_cast<std::int32_t>(sc.stage_));
      w.pod(sc.grain_step_);
      w.pod(sc.history_every_);
      w.tag("RPRT");
      for (const StageReport& r : sc.reports_) write_report(w, r);
      w.tag("GAS ");
      w.text(gas_bytes.str());
      w.tag("DEM ");
      w.text(dem_bytes.str());
      w.tag("FLDS");
      w.text(plume);
      w.text(two_way);
      w.tag("EROS");
      double coefficient = std::numeric_limits<double>::quiet_NaN();
      if constexpr (requires { sc.erosion_.law.coefficient; }) coefficient = sc.erosion_.law.coefficient;
      w.pod(coefficient);
      for (const auto* loads : {&sc.loads_, &sc.plume_loads_}) {
        w.pod(static_cast<std::uint64_t>(loads->size()));
        for (const erosion::SurfaceLoad& l : *loads) {
          const double v[3] = {l.shear, l.static_pressure, l.gas_speed};
          w.pod(v);
        }
      }
      w.vec(sc.flux_);
      w.vec(sc.plume_flux_);
      w.tag("INJE");
      w.pod(static_cast<std::uint8_t>(sc.injector_.has_value()));
      if (sc.injector_) {
        const erosion::GroundRings& g = sc.injector_->rings();
        w.pod(g.ground);
        w.pod(g.gas_side);
        w.vec(g.edges);
        const auto s = sc.injector_->state();
        for (const auto* v : {&s.held, &s.eroded, &s.released_mass, &s.next_diameter}) w.vec(*v);
        w.vec(s.released);
      }
      w.tag("PHAS");
      for (const auto* p : {&sc.phase3_, &sc.phase5_}) {
        w.pod(static_cast<std::uint64_t>(p->has_value() ? (*p)->cell_count() : 0));
        if (p->has_value()) (*p)->write_state(w);
      }
      w.tag("DEPT");
      w.pod(static_cast<std::uint64_t>(sc.departures_.size()));
      for (const DepartingGrain& d : sc.departures_) {
        const double v[10] = {d.position[0], d.position[1], d.position[2], d.velocity[0], d.velocity[1],
                              d.velocity[2], d.time,        d.diameter,    d.mass,        d.weight};
        w.pod(d.id);
        w.pod(v);
      }
      w.pod(sc.departed_mass_);
      grain::detail::write_vec3(w, sc.departed_momentum_);
      w.pod(sc.departed_grains_);
      w.tag("OUTF");
      sc.outflow_->write_state(w);
      w.tag("HIST");
      w.pod(static_cast<std::uint64_t>(sc.history_.size()));
      for (const HistoryRow& h : sc.history_) {
        const double v[5] = {h.time, h.molecules, h.grains, h.grain_kinetic_energy, h.departed};
        w.pod(static_cast<std::int32_t>(h.stage));
        w.pod(v);
      }
      w.finish(scene_checkpoint_format.end_marker);
    });
  }

  template <class Sc>
  static const StageReport& resume(Sc& sc, const std::filesystem::path& path) {
    require(sc.done_ == 0, "PlumeSurface::resume: the scene has run already; resume into a new scene");
    std::ifstream is;
    const std::uint64_t bytes = io::open_for_reading(is, path, "scene checkpoint");
    const std::string label = "scene checkpoint " + path.string();
    io::ContainerReader r = scene_checkpoint_format.open(is, label, bytes);
    r.tag("FPRT");
    fingerprint(sc).check(r, label, "scene");

    r.tag("STAG");
    const int done = r.pod<std::int32_t>("the last stage done");
    const int stage = r.pod<std::int32_t>("the last stage run");
    if (done < 2 || done > 5 || stage < 0 || stage > done) r.fail_at("has stages done " + std::to_string(done));
    const double grain_step = r.pod<double>("the grain step bound");
    const long long history_every = r.pod<long long>("history_every");
    if (!(grain_step > 0.0) || history_every < 1) r.fail_at("has a grain step bound or history_every out of range");
    r.tag("RPRT");
    std::array<StageReport, 4> reports;
    for (StageReport& x : reports) x = read_report(r);
    r.tag("GAS ");
    const std::string gas_bytes = r.text(r.left(), "the gas checkpoint");
    r.tag("DEM ");
    const std::string dem_bytes = r.text(r.left(), "the Dem checkpoint");
    r.tag("FLDS");
    const std::string plume_bytes = r.text(r.left(), "the stage-2 field");
    const std::string two_way_bytes = r.text(r.left(), "the stage-4 field");
    r.tag("EROS");
    const double coefficient = r.pod<double>("the law coefficient");
    std::vector<erosion::SurfaceLoad> loads[2];
    for (auto& l : loads) {
      const auto n = r.pod<std::uint64_t>("the loads");
      if (n > r.left() / 24) r.fail_at("claims " + std::to_string(n) + " loads");
      l.resize(n);
      for (erosion::SurfaceLoad& x : l) {
        const auto v = r.pod<std::array<double, 3>>("a load");
        x = {v[0], v[1], v[2]};
      }
    }
    auto flux = r.vec_of<double>(loads[0].size(), "the erosion flux");
    auto plume_flux = r.vec_of<double>(loads[1].size(), "the stage-2 erosion flux");
    r.tag("INJE");
    std::optional<erosion::Injector<std::decay_t<decltype(sc.erosion_.sizes)>>> injector;
    if (read_flag(r, "the injector flag")) {
      erosion::GroundRings g;
      g.ground = r.pod<double>("the ground rings");
      g.gas_side = r.pod<double>("the ground rings");
      const auto edges = r.pod<std::uint64_t>("the ring edges");
      if (edges < 2 || edges > r.left() / 8) r.fail_at("has " + std::to_string(edges) + " ring edges");
      g.edges.resize(edges);
      for (double& x : g.edges) x = r.pod<double>("a ring edge");
      const std::size_t n = edges - 1;
      typename erosion::Injector<std::decay_t<decltype(sc.erosion_.sizes)>>::State s;
      for (auto* v : {&s.held, &s.eroded, &s.released_mass, &s.next_diameter})
        *v = r.vec_of<double>(n, "an injector accumulator");
      s.released = r.vec_of<long long>(n, "the injector's release counts");
      try {
        injector.emplace(std::move(g), sc.erosion_.injector, sc.erosion_.sizes);
        injector->restore(std::move(s));
      } catch (const invalid_argument& e) {
        r.fail_at(std::string("has an injector that cannot be restored: ") + e.what());
      }
      if (loads[0].size() != n || flux.size() != n) r.fail_at("has loads of another ring count");
    }
    r.tag("PHAS");
    std::optional<coupling::GrainPhaseSampler> phases[2];
    for (auto& p : phases) {
      const auto cells = r.pod<std::uint64_t>("the grain-phase cell count");
      if (cells > r.left() / 8) r.fail_at("claims " + std::to_string(cells) + " grain-phase cells");
      if (cells > 0) p.emplace(coupling::GrainPhaseSampler::read_state(r, cells));
    }
    r.tag("DEPT");
    const auto nd = r.pod<std::uint64_t>("the departure count");
    if (nd > r.left() / 88) r.fail_at("claims " + std::to_string(nd) + " departures");
    std::vector<DepartingGrain> departures(nd);
    for (DepartingGrain& d : departures) {
      d.id = r.pod<std::uint64_t>("a departure");
      const auto v = r.pod<std::array<double, 10>>("a departure");
      d.position = Vec3(v[0], v[1], v[2]);
      d.velocity = Vec3(v[3], v[4], v[5]);
      d.time = v[6], d.diameter = v[7], d.mass = v[8], d.weight = v[9];
    }
    const double departed_mass = r.pod<double>("the departed mass");
    const Vec3 departed_momentum = grain::detail::read_vec3(r, "the departed momentum");
    const long long departed_grains = r.pod<long long>("the departed grain count");
    if (departed_grains != static_cast<long long>(nd)) r.fail_at("counts departures that it does not hold");
    r.tag("OUTF");
    OutflowLedger outflow(sc.parcel_weight());
    outflow.read_state(r);
    r.tag("HIST");
    const auto nh = r.pod<std::uint64_t>("the history row count");
    if (nh > r.left() / 44) r.fail_at("claims " + std::to_string(nh) + " history rows");
    std::vector<HistoryRow> history(nh);
    for (HistoryRow& h : history) {
      h.stage = r.pod<std::int32_t>("a history row");
      const auto v = r.pod<std::array<double, 5>>("a history row");
      h.time = v[0], h.molecules = v[1], h.grains = v[2], h.grain_kinetic_energy = v[3], h.departed = v[4];
    }
    if (r.left() != 0) r.fail_at("has " + std::to_string(r.left()) + " unread bytes before the trailer");

    // The parts, each checked by its own format; the gas last (it is left unchanged when it
    // fails), so that nothing of the scene changes unless everything reads.
    auto dem = sc.dem_;
    {
      std::istringstream in(dem_bytes);
      grain::read_checkpoint(dem, in, label + " (its Dem)", dem_bytes.size());
    }
    std::optional<gas::GasField> plume = read_field(plume_bytes, path), two_way = read_field(two_way_bytes, path);
    if (!plume) r.fail("has no stage-2 gas field");
    {
      std::istringstream in(gas_bytes);
      gas::CheckpointAccess::load(sc.gas_, in, label + " (its gas)", gas_bytes.size());
    }

    sc.dem_ = std::move(dem);
    sc.done_ = done;
    sc.stage_ = stage;
    sc.grain_step_ = grain_step;
    sc.history_every_ = history_every;
    for (std::size_t k = 0; k < 4; ++k)
      if (static_cast<int>(k) + 2 <= done) reports[k].resumed = true;
    sc.reports_ = reports;
    sc.plume_field_ = std::move(plume);
    sc.two_way_field_ = std::move(two_way);
    if constexpr (requires { sc.erosion_.law.coefficient; }) sc.erosion_.law.coefficient = coefficient;
    sc.loads_ = std::move(loads[0]);
    sc.plume_loads_ = std::move(loads[1]);
    sc.flux_ = std::move(flux);
    sc.plume_flux_ = std::move(plume_flux);
    sc.injector_ = std::move(injector);
    sc.phase3_ = std::move(phases[0]);
    sc.phase5_ = std::move(phases[1]);
    sc.departures_ = std::move(departures);
    sc.departed_mass_ = departed_mass;
    sc.departed_momentum_ = departed_momentum;
    sc.departed_grains_ = departed_grains;
    sc.outflow_ = std::move(outflow);
    sc.history_ = std::move(history);
    if constexpr (Sc::hands_off) sc.hand_off_.add(std::span<const DepartingGrain>(sc.departures_));
    return sc.reports_[static_cast<std::size_t>(std::min(done, 5) - 2)];
  }

 private:
  static bool read_flag(io::ContainerReader& r, const char* what) {
    const auto f = r.pod<std::uint8_t>(what);
    if (f > 1) r.fail_at(std::string(what) + " is not 0 or 1");
    return f == 1;
  }
  // A gas field as the bytes of its own file format (written through a temporary file).
  static std::string field_bytes(const std::optional<gas::GasField>& f, const std::filesystem::path& near) {
    if (!f) return {};
    const std::filesystem::path tmp = near.string() + ".field.part";
    f->save(tmp);
    std::ifstream is(tmp, std::ios::binary);
    std::string s{std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
    is.close();
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return s;
  }
  static std::optional<gas::GasField> read_field(const std::string& bytes, const std::filesystem::path& from) {
    if (bytes.empty()) return std::nullopt;
    // a name no other reading in this process uses (the counter) nor another process likely
    // uses at the same time (the file's path, the field's own checksum in its last bytes)
    static std::atomic<std::uint64_t> readings{0};
    const std::filesystem::path tmp = std::filesystem::temp_directory_path() /
                                      ("regolith-field-" +
                                       std::to_string(std::hash<std::string>{}(
                                           from.string() + bytes.substr(bytes.size() > 8 ? bytes.size() - 8 : 0))) +
                                       "-" + std::to_string(readings++) + ".part");
    {
      std::ofstream os(tmp, std::ios::binary);
      os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      if (!os) throw invalid_argument("regolith: scene checkpoint " + from.string() + ": cannot write " + tmp.string());
    }
    std::optional<gas::GasField> f;
    try {
      f.emplace(gas::GasField::load(tmp));
    } catch (...) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw;
    }
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return f;
  }
  static void write_ledger(io::ContainerWriter& w, const coupling::CouplingLedger& c) {
    static_assert(sizeof(coupling::CouplingLedger) == 176,
                  "CouplingLedger gained a member: write and read it in scene/checkpoint.hpp");
    grain::detail::write_vec3(w, c.impulse_to_grains);
    grain::detail::write_vec3(w, c.impulse_to_gas);
    grain::detail::write_vec3(w, c.pending_impulse);
    const double v[7] = {c.work_on_grains, c.heat_to_grains, c.dissipation_to_gas, c.dissipation_lost, c.energy_to_gas,
                         c.pending_energy, c.min_phi};
    w.pod(v);
    const std::uint64_t u[3] = {c.kicks, c.outside, c.in_empty_cells};
    w.pod(u);
    w.pod(c.pending_cells);
    w.pod(static_cast<std::int32_t>(c.sub_steps));
    w.pod(c.steps);
  }
  static coupling::CouplingLedger read_ledger(io::ContainerReader& r) {
    coupling::CouplingLedger c;
    c.impulse_to_grains = grain::detail::read_vec3(r, "a coupling ledger");
    c.impulse_to_gas = grain::detail::read_vec3(r, "a coupling ledger");
    c.pending_impulse = grain::detail::read_vec3(r, "a coupling ledger");
    const auto v = r.pod<std::array<double, 7>>("a coupling ledger");
    c.work_on_grains = v[0], c.heat_to_grains = v[1], c.dissipation_to_gas = v[2], c.dissipation_lost = v[3];
    c.energy_to_gas = v[4], c.pending_energy = v[5], c.min_phi = v[6];
    const auto u = r.pod<std::array<std::uint64_t, 3>>("a coupling ledger");
    c.kicks = u[0], c.outside = u[1], c.in_empty_cells = u[2];
    c.pending_cells = r.pod<std::uint32_t>("a coupling ledger");
    c.sub_steps = r.pod<std::int32_t>("a coupling ledger");
    c.steps = r.pod<long long>("a coupling ledger");
    return c;
  }
  static void write_report(io::ContainerWriter& w, const StageReport& r) {
    w.pod(static_cast<std::int32_t>(r.stage));
    const std::uint8_t flags[3] = {r.ran, r.steady, r.resumed};
    w.pod(flags);
    const long long n[3] = {r.steps, r.transient_steps, r.grains};
    w.pod(n);
    const double v[8] = {r.simulated_time, r.wall_seconds,        r.molecules,    r.grain_kinetic_energy,
                         r.erosion_rate,   r.erosion_coefficient, r.release_rate, r.departure_rate};
    w.pod(v);
    write_ledger(w, r.coupling);
  }
  static StageReport read_report(io::ContainerReader& in) {
    StageReport r;
    r.stage = in.pod<std::int32_t>("a stage report");
    const auto flags = in.pod<std::array<std::uint8_t, 3>>("a stage report");
    r.ran = flags[0] != 0, r.steady = flags[1] != 0, r.resumed = flags[2] != 0;
    const auto n = in.pod<std::array<long long, 3>>("a stage report");
    r.steps = n[0], r.transient_steps = n[1], r.grains = n[2];
    const auto v = in.pod<std::array<double, 8>>("a stage report");
    r.simulated_time = v[0], r.wall_seconds = v[1], r.molecules = v[2], r.grain_kinetic_energy = v[3];
    r.erosion_rate = v[4], r.erosion_coefficient = v[5], r.release_rate = v[6], r.departure_rate = v[7];
    r.coupling = read_ledger(in);
    return r;
  }
};

template <class Gas, class D, coupling::CouplingScheme Scheme, erosion::Law L, erosion::DiameterSampler S,
          class HandOff>
void PlumeSurface<Gas, D, Scheme, L, S, HandOff>::save(const std::filesystem::path& path) const {
  SceneCheckpointAccess::save(*this, path);
}

template <class Gas, class D, coupling::CouplingScheme Scheme, erosion::Law L, erosion::DiameterSampler S,
          class HandOff>
const StageReport& PlumeSurface<Gas, D, Scheme, L, S, HandOff>::resume(const std::filesystem::path& path) {
  return SceneCheckpointAccess::resume(*this, path);
}

}  // namespace regolith::scene
