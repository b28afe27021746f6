// Checkpoints of a DSMC run: a checkpoint can be written and read back to continue a run with
// identical results, and a checkpoint cannot be silently wrong. Written and read back into a Dsmc
// built with the same configuration, the continued run is bitwise the run that never stopped.
// The parts:
//   core/hash.hpp                   XXH64, the checksum
//   io/binary_container.hpp         tagged sections, the trailer, bounded reads, atomic rename
//   gas/checkpoint_fingerprint.hpp  the configuration as named fields
//   gas/checkpoint_access.hpp       the file format and the state of each section
//   gas/checkpoint.hpp              save_checkpoint and load_checkpoint (this file)
// Reading never trusts the file before it has been checked: the header, then the trailer
// against the file size (a truncated file fails here), then the checksum over the whole file
// (any bit flip fails here: a damaged file passes the 64-bit hash with probability ~2^-64), then
// the fingerprint field by field against this Dsmc (a different configuration is named: "was made
// with grid cells 6x4x4, this Dsmc has 5x4x4"), then each section with every count checked
// against the configuration and the bytes left before it allocates, and every offset (cell index,
// cell keys, species indices, sampler counters) checked before use. All failures throw
// regolith::invalid_argument naming the file and what is wrong, and leave the simulation
// unchanged. Format 2 files (no checksum, no fingerprint) are refused with a message saying so.
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <system_error>

#include "regolith/core/errors.hpp"
#include "regolith/gas/checkpoint_access.hpp"
#include "regolith/gas/checkpoint_fingerprint.hpp"
#include "regolith/io/binary_container.hpp"

namespace regolith::gas {

/// Writes the full state of a Dsmc run to a binary file, through a temporary file in the
/// same directory renamed into place: an interrupted write never leaves a truncated
/// checkpoint under path. A path that cannot be written throws invalid_argument naming the
/// file and the operating system's reason.
template <class Sim>
void save_checkpoint(const Sim& sim, const std::filesystem::path& path) {
  io::write_file_atomically(path, "checkpoint", [&](std::ostream& os) { CheckpointAccess::save(sim, os); });
}

/// Reads a checkpoint into a Dsmc constructed with the same configuration: grid, mixture,
/// collision and internal models, boundary policies and settings (time step - call
/// set_time_step first if the run changed it -, F_N, seed, equilibrium limit). Continuing it
/// gives bitwise the molecules and fields of the uninterrupted run. Throws invalid_argument
/// naming the file and the problem for a missing or unreadable file, a file that is not a
/// checkpoint, an older format, a truncated or damaged file (checksum), or one made by
/// another configuration (naming the fields that differ); the simulation is left unchanged then.
template <class Sim>
void load_checkpoint(Sim& sim, const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw invalid_argument("regolith: cannot open checkpoint " + path.string() + ": " +
                           (ec ? ec.message() : std::string("not a regular file")));
  const std::uint64_t bytes = std::filesystem::file_size(path, ec);
  if (ec) throw invalid_argument("regolith: cannot open checkpoint " + path.string() + ": " + ec.message());
  errno = 0;
  std::ifstream is(path, std::ios::binary);
  if (!is)
    throw invalid_argument("regolith: cannot open checkpoint " + path.string() +
                           (errno != 0 ? std::string(": ") + std::strerror(errno) : std::string()));
  CheckpointAccess::load(sim, is, path.string(), bytes);
}

}  // namespace regolith::gas
