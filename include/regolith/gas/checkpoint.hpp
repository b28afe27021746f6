// Checkpoints of a DSMC run (issue 4: "a checkpoint that can be written and read to
// continue a run with identical results"). The random numbers of a Dsmc run are keyed by
// (seed, step, cell / molecule / source), never drawn from a running generator, so the
// run's whole state is data: the molecules in store order, the cell index, the NTC state of
// each cell ((sigma g)_max and the running mean population), the step and load counters,
// the boundary flow and radial-weighting counters, and the sampler and surface-sampler
// accumulators when they are active. Written and read back into a Dsmc built with the same
// policies, the continued run is bitwise the run that never stopped.
//
// Binary layout (host byte order, checked by a marker): magic "RGLTDSMC", format version,
// byte-order marker, then the identity of the run - cell count, species count and masses,
// store layout (rotation, vibrational modes, species array), molecule count, boundary and
// source counts, F_N, grid bounds - then the state, and an end marker. A file that is not a
// checkpoint, or was written by a run of a different shape, is refused with
// regolith::invalid_argument naming what differs. Boundary policies are stateless values
// (their parameters come from the constructor), so they are not written.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/core/statistics.hpp"
#include "regolith/gas/dsmc.hpp"
#include "regolith/gas/sampling.hpp"
#include "regolith/gas/surface_sampling.hpp"

namespace regolith::gas {

inline constexpr std::uint32_t checkpoint_format_version = 2;  // 2: cell stress and heat-flux moments

namespace detail {
inline constexpr char checkpoint_magic[8] = {'R', 'G', 'L', 'T', 'D', 'S', 'M', 'C'};
inline constexpr char checkpoint_end[8] = {'E', 'N', 'D', 'D', 'S', 'M', 'C', '!'};
inline constexpr std::uint32_t byte_order_marker = 0x01020304u;

class CheckpointWriter {
 public:
  explicit CheckpointWriter(std::ostream& os) : os_(os) {}
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    os_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void array(const T* data, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<std::uint64_t>(n));
    if (n > 0) os_.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n * sizeof(T)));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    array(v.data(), v.size());
  }

 private:
  std::ostream& os_;
};

class CheckpointReader {
 public:
  CheckpointReader(std::istream& is, std::string path) : is_(is), path_(std::move(path)) {}
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    read(reinterpret_cast<char*>(&v), sizeof(T));
    return v;
  }
  template <class T>
  std::vector<T> vec(std::uint64_t max_size) {
    const auto n = pod<std::uint64_t>();
    if (n > max_size)
      fail("an array of " + std::to_string(n) + " entries, more than the " + std::to_string(max_size) +
           " this run can hold");
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n > 0) read(reinterpret_cast<char*>(v.data()), static_cast<std::size_t>(n) * sizeof(T));
    return v;
  }
  template <class T>
  std::vector<T> vec_of(std::uint64_t size, const char* what) {
    auto v = vec<T>(size);
    if (v.size() != size)
      fail(std::string(what) + " has " + std::to_string(v.size()) + " entries, expected " + std::to_string(size));
    return v;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw invalid_argument("regolith: checkpoint " + path_ + ": " + what);
  }
  /// Checks that the file's value of a run parameter equals this run's.
  template <class T>
  void expect(const char* name, const T& in_file, const T& in_run) const {
    if (in_file == in_run) return;
    std::ostringstream os;
    os.precision(17);
    os << "was written by a run with " << name << " = " << +in_file << ", this run has " << +in_run;
    fail(os.str());
  }

 private:
  void read(char* p, std::size_t n) {
    is_.read(p, static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(is_.gcount()) != n) fail("truncated (the file ends inside the state)");
  }
  std::istream& is_;
  std::string path_;
};

// Every member of CellMoments, in a fixed order. A member added to CellMoments must be
// added here too (the static_assert below stops the build until it is).
static_assert(sizeof(CellMoments) == 18 * sizeof(double) + sizeof(std::vector<double>),
              "CellMoments gained a member: write and read it in checkpoint.hpp (write_moments, read_moments)");
inline void write_moments(CheckpointWriter& w, const CellMoments& m) {
  const std::array<double, 18> v{m.count,         m.mass,           m.momentum[0],    m.momentum[1], m.momentum[2],
                                 m.mv2[0],        m.mv2[1],         m.mv2[2],         m.e_rot,       m.zeta_rot,
                                 m.e_vib,         m.collisions,     m.mv_cross[0],    m.mv_cross[1], m.mv_cross[2],
                                 m.energy_flux[0], m.energy_flux[1], m.energy_flux[2]};
  w.pod(v);
  w.vec(m.species_count);
}
inline CellMoments read_moments(CheckpointReader& r, std::size_t species) {
  const auto v = r.pod<std::array<double, 18>>();
  CellMoments m;
  m.count = v[0];
  m.mass = v[1];
  for (int d = 0; d < 3; ++d) {
    m.momentum[d] = v[static_cast<std::size_t>(2 + d)];
    m.mv2[d] = v[static_cast<std::size_t>(5 + d)];
  }
  m.e_rot = v[8];
  m.zeta_rot = v[9];
  m.e_vib = v[10];
  m.collisions = v[11];
  for (int d = 0; d < 3; ++d) {
    m.mv_cross[d] = v[static_cast<std::size_t>(12 + d)];
    m.energy_flux[d] = v[static_cast<std::size_t>(15 + d)];
  }
  m.species_count = r.vec<double>(species);
  return m;
}
inline void write_batch_means(CheckpointWriter& w, const BatchMeans& b) {
  w.vec(b.raw_counts());
  w.vec(b.raw_means());
  w.vec(b.raw_squared_deviations());
}
inline void read_batch_means(CheckpointReader& r, BatchMeans& b) {
  const std::size_t n = b.size();
  auto counts = r.vec_of<long long>(n, "a batch-means accumulator");
  auto means = r.vec_of<double>(n, "a batch-means accumulator");
  auto m2 = r.vec_of<double>(n, "a batch-means accumulator");
  b.restore(std::move(counts), std::move(means), std::move(m2));
}
}  // namespace detail

/// Reads and restores the private state of Dsmc, Sampler and SurfaceSampler (they befriend it).
struct CheckpointAccess {
  template <class Sim>
  static void save(const Sim& sim, std::ostream& os) {
    detail::CheckpointWriter w(os);
    os.write(detail::checkpoint_magic, sizeof detail::checkpoint_magic);
    w.pod(checkpoint_format_version);
    w.pod(detail::byte_order_marker);
    // Identity of the run.
    w.pod(sim.ncells_);
    const auto ns = static_cast<std::uint32_t>(sim.mixture_.size());
    w.pod(ns);
    for (std::uint32_t s = 0; s < ns; ++s) w.pod(sim.mixture_[s].mass);
    const StoreLayout& layout = sim.store_.layout();
    w.pod(static_cast<std::uint8_t>(layout.rotational));
    w.pod(static_cast<std::int32_t>(layout.vibrational_modes));
    w.pod(static_cast<std::uint8_t>(layout.multi_species));
    const auto n = static_cast<std::uint64_t>(sim.store_.size());
    w.pod(n);
    w.pod(static_cast<std::uint32_t>(std::tuple_size_v<decltype(sim.bounds_)>));
    w.pod(static_cast<std::uint32_t>(sim.source_species_.size()));
    w.pod(sim.settings_.weight);
    const Box b = sim.grid_.bounds();
    for (int d = 0; d < 3; ++d) w.pod(b.lower[d]);
    for (int d = 0; d < 3; ++d) w.pod(b.upper[d]);
    // State.
    w.pod(sim.settings_.time_step);
    w.pod(sim.settings_.seed);
    w.pod(sim.settings_.equilibrium_limit);
    w.pod(sim.last_equilibrium_cells_);
    w.pod(static_cast<std::int64_t>(sim.step_));
    w.pod(sim.load_calls_);
    w.pod(sim.last_collisions_);
    w.pod(sim.total_collisions_);
    w.pod(sim.clones_);
    w.pod(sim.removals_);
    w.pod(sim.inflow_);
    w.pod(sim.outflow_);
    w.vec(sim.ntc_);
    w.vec(sim.collisions_);
    w.vec(sim.index_.start);
    const ParticleStore& st = sim.store_;
    w.array(st.positions().data(), 3 * n);
    w.array(st.velocities().data(), 3 * n);
    w.array(st.cells(), n);
    if (layout.rotational) {
      std::vector<double> e(static_cast<std::size_t>(n));
      for (std::size_t i = 0; i < e.size(); ++i) e[i] = st.rotational_energy_of(static_cast<Index>(i));
      w.vec(e);
    }
    if (layout.vibrational_modes > 0)
      w.array(n > 0 ? st.vibrational_levels(0) : nullptr, n * static_cast<std::uint64_t>(layout.vibrational_modes));
    if (layout.multi_species) {
      std::vector<std::uint8_t> sp(static_cast<std::size_t>(n));
      for (std::size_t i = 0; i < sp.size(); ++i) sp[i] = static_cast<std::uint8_t>(st.species(static_cast<Index>(i)));
      w.vec(sp);
    }
    // Samplers.
    w.pod(static_cast<std::uint8_t>(sim.sampler_.has_value()));
    if (sim.sampler_) {
      const Sampler& s = *sim.sampler_;
      w.pod(static_cast<std::int32_t>(s.batch_steps_));
      w.pod(static_cast<std::int32_t>(s.steps_in_batch_));
      w.pod(static_cast<std::int64_t>(s.steps_total_));
      w.pod(static_cast<std::int64_t>(s.batches_done_));
      for (const auto& m : s.total_) detail::write_moments(w, m);
      for (const auto& m : s.batch_) detail::write_moments(w, m);
      detail::write_batch_means(w, s.stats_);
    }
    w.pod(static_cast<std::uint8_t>(sim.surface_.has_value()));
    if (sim.surface_) {
      const SurfaceSampler& s = *sim.surface_;
      w.pod(static_cast<std::int32_t>(s.batch_steps_));
      w.pod(static_cast<std::uint64_t>(s.elements_.size()));
      w.pod(static_cast<std::int32_t>(s.steps_in_batch_));
      w.pod(static_cast<std::int64_t>(s.batches_));
      w.vec(s.batch_);
      detail::write_batch_means(w, s.stats_);
    }
    os.write(detail::checkpoint_end, sizeof detail::checkpoint_end);
  }

  template <class Sim>
  static void load(Sim& sim, std::istream& is, const std::string& path) {
    detail::CheckpointReader r(is, path);
    const auto magic = r.pod<std::array<char, 8>>();
    if (std::memcmp(magic.data(), detail::checkpoint_magic, 8) != 0)
      r.fail("is not a regolith DSMC checkpoint (wrong magic bytes)");
    const auto version = r.pod<std::uint32_t>();
    if (version != checkpoint_format_version)
      r.fail("has format version " + std::to_string(version) + ", this build reads version " +
             std::to_string(checkpoint_format_version));
    if (r.pod<std::uint32_t>() != detail::byte_order_marker) r.fail("was written on a machine of the other byte order");
    r.expect("grid cell count", r.pod<std::uint32_t>(), sim.ncells_);
    const auto ns = static_cast<std::uint32_t>(sim.mixture_.size());
    r.expect("species count", r.pod<std::uint32_t>(), ns);
    for (std::uint32_t s = 0; s < ns; ++s)
      r.expect("species molecular mass [kg]", r.pod<double>(), sim.mixture_[s].mass);
    const StoreLayout layout = sim.store_.layout();
    r.expect("rotational energy stored (0/1)", r.pod<std::uint8_t>(), static_cast<std::uint8_t>(layout.rotational));
    r.expect("vibrational modes stored", r.pod<std::int32_t>(), static_cast<std::int32_t>(layout.vibrational_modes));
    r.expect("species array stored (0/1)", r.pod<std::uint8_t>(), static_cast<std::uint8_t>(layout.multi_species));
    const auto n = r.pod<std::uint64_t>();
    if (n > std::numeric_limits<std::uint32_t>::max()) r.fail("holds more molecules than a store can index");
    r.expect("boundary policy count", r.pod<std::uint32_t>(),
             static_cast<std::uint32_t>(std::tuple_size_v<decltype(sim.bounds_)>));
    r.expect("source count", r.pod<std::uint32_t>(), static_cast<std::uint32_t>(sim.source_species_.size()));
    r.expect("weight F_N", r.pod<double>(), sim.settings_.weight);
    const Box b = sim.grid_.bounds();
    for (int d = 0; d < 3; ++d) r.expect("grid lower bound [m]", r.pod<double>(), b.lower[d]);
    for (int d = 0; d < 3; ++d) r.expect("grid upper bound [m]", r.pod<double>(), b.upper[d]);

    // Read the whole state before changing the simulation.
    const auto time_step = r.pod<double>();
    const auto seed = r.pod<std::uint64_t>();
    const auto equilibrium_limit = r.pod<double>();
    const auto last_equilibrium_cells = r.pod<std::uint64_t>();
    const auto step = r.pod<std::int64_t>();
    const auto load_calls = r.pod<std::uint64_t>();
    const auto last_collisions = r.pod<std::uint64_t>();
    const auto total_collisions = r.pod<std::uint64_t>();
    const auto clones = r.pod<std::uint64_t>();
    const auto removals = r.pod<std::uint64_t>();
    const auto inflow = r.pod<BoundaryFlow>();
    const auto outflow = r.pod<decltype(sim.outflow_)>();
    auto ntc = r.vec_of<NtcCell>(sim.ncells_, "the NTC cell state");
    auto collisions = r.vec_of<std::uint32_t>(sim.ncells_, "the per-cell collision counts");
    auto start = r.vec<std::uint32_t>(std::uint64_t{sim.ncells_} + 1);
    if (!start.empty() && start.size() != sim.ncells_ + 1) r.fail("has a cell index of the wrong length");
    auto x = r.vec_of<double>(3 * n, "the positions");
    auto v = r.vec_of<double>(3 * n, "the velocities");
    auto cells = r.vec_of<std::uint32_t>(n, "the cell keys");
    std::vector<double> e_rot;
    std::vector<std::uint16_t> vib;
    std::vector<std::uint8_t> species;
    if (layout.rotational) e_rot = r.vec_of<double>(n, "the rotational energies");
    if (layout.vibrational_modes > 0)
      vib = r.vec_of<std::uint16_t>(n * static_cast<std::uint64_t>(layout.vibrational_modes), "the vibrational levels");
    if (layout.multi_species) species = r.vec_of<std::uint8_t>(n, "the species indices");
    for (const std::uint8_t s : species)
      if (s >= ns) r.fail("names a species index beyond the mixture");

    std::optional<Sampler> sampler;
    if (r.pod<std::uint8_t>()) {
      const auto batch_steps = r.pod<std::int32_t>();
      if (batch_steps < 1) r.fail("has a sampler with batch_steps < 1");
      std::vector<double> volumes(sim.ncells_);
      for (std::uint32_t c = 0; c < sim.ncells_; ++c) volumes[c] = sim.effective_volume(c);
      sampler.emplace(sim.fields_, std::move(volumes), sim.settings_.weight, time_step, batch_steps);
      sampler->steps_in_batch_ = r.pod<std::int32_t>();
      sampler->steps_total_ = r.pod<std::int64_t>();
      sampler->batches_done_ = r.pod<std::int64_t>();
      for (auto& m : sampler->total_) m = detail::read_moments(r, ns);
      for (auto& m : sampler->batch_) m = detail::read_moments(r, ns);
      detail::read_batch_means(r, sampler->stats_);
    }
    bool surface = false;
    std::int32_t surface_batch_steps = 0, surface_steps_in_batch = 0;
    std::int64_t surface_batches = 0;
    std::vector<double> surface_batch;
    BatchMeans surface_stats;
    if (r.pod<std::uint8_t>()) {
      surface = true;
      surface_batch_steps = r.pod<std::int32_t>();
      if (surface_batch_steps < 1) r.fail("has a surface sampler with batch_steps < 1");
      const auto elements = r.pod<std::uint64_t>();
      surface_steps_in_batch = r.pod<std::int32_t>();
      surface_batches = r.pod<std::int64_t>();
      surface_batch = r.vec_of<double>(4 * elements, "the surface batch sums");
      surface_stats = BatchMeans(static_cast<std::size_t>(4 * elements));
      detail::read_batch_means(r, surface_stats);
    }
    const auto end = r.pod<std::array<char, 8>>();
    if (std::memcmp(end.data(), detail::checkpoint_end, 8) != 0) r.fail("is damaged (no end marker after the state)");
    if (surface) {
      std::size_t elements = 0;
      std::apply(
          [&](const auto&... bd) {
            (
                [&] {
                  if constexpr (requires { bd.surface_elements(); }) elements += bd.surface_elements().size();
                }(),
                ...);
          },
          sim.bounds_);
      if (4 * elements != surface_batch.size())
        r.fail("has " + std::to_string(surface_batch.size() / 4) + " surface elements, this run's walls have " +
               std::to_string(elements));
    }

    // Commit.
    if (surface) {
      sim.start_surface_sampling(surface_batch_steps);
      SurfaceSampler& s = *sim.surface_;
      s.dt_ = time_step;
      s.steps_in_batch_ = surface_steps_in_batch;
      s.batches_ = surface_batches;
      s.batch_ = std::move(surface_batch);
      s.stats_ = std::move(surface_stats);
    } else {
      sim.surface_.reset();
    }
    sim.sampler_ = std::move(sampler);
    sim.settings_.time_step = time_step;
    sim.settings_.seed = seed;
    sim.settings_.equilibrium_limit = equilibrium_limit;
    sim.last_equilibrium_cells_ = last_equilibrium_cells;
    sim.step_ = step;
    sim.load_calls_ = load_calls;
    sim.last_collisions_ = last_collisions;
    sim.total_collisions_ = total_collisions;
    sim.clones_ = clones;
    sim.removals_ = removals;
    sim.inflow_ = inflow;
    sim.outflow_ = outflow;
    sim.ntc_ = std::move(ntc);
    sim.collisions_ = std::move(collisions);
    sim.index_.start = std::move(start);
    ParticleStore& st = sim.store_;
    const auto ni = static_cast<Index>(n);
    st.resize(ni);
    if (n > 0) {
      std::memcpy(st.positions().data(), x.data(), x.size() * sizeof(double));
      std::memcpy(st.velocities().data(), v.data(), v.size() * sizeof(double));
      std::memcpy(st.cells(), cells.data(), cells.size() * sizeof(std::uint32_t));
      if (layout.rotational) std::memcpy(st.rotational_energy(0), e_rot.data(), e_rot.size() * sizeof(double));
      if (layout.vibrational_modes > 0)
        std::memcpy(st.vibrational_levels(0), vib.data(), vib.size() * sizeof(std::uint16_t));
      if (layout.multi_species) std::memcpy(st.species_data(), species.data(), species.size());
    }
    sim.n_old_ = st.size();
    sim.fractions_.clear();
    sim.emitted_weights_.clear();
  }
};

/// Writes the full state of a Dsmc run to a binary file (through a temporary file renamed
/// into place, so an interrupted write never leaves a truncated checkpoint under path).
template <class Sim>
void save_checkpoint(const Sim& sim, const std::filesystem::path& path) {
  const std::filesystem::path tmp = path.string() + ".part";
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) throw std::runtime_error("regolith: cannot open checkpoint file " + tmp.string() + " for writing");
    CheckpointAccess::save(sim, os);
    os.flush();
    if (!os) throw std::runtime_error("regolith: writing checkpoint file " + tmp.string() + " failed");
  }
  std::filesystem::rename(tmp, path);
}

/// Reads a checkpoint into a Dsmc constructed with the same grid, mixture, policies and
/// F_N (the time step, seed, equilibrium limit and counters come from the file); continuing it gives bitwise
/// the molecules and fields of the uninterrupted run. Throws invalid_argument for a file
/// that is not a checkpoint or belongs to a run of another shape; the simulation is left
/// unchanged then.
template <class Sim>
void load_checkpoint(Sim& sim, const std::filesystem::path& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw invalid_argument("regolith: cannot open checkpoint file " + path.string());
  CheckpointAccess::load(sim, is, path.string());
}

}  // namespace regolith::gas
