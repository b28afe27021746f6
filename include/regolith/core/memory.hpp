// Memory budget of particle stores (docs/design.md, "Errors and stability": a request the machine
// cannot hold is bad input, refused by name before anything is allocated, not a bad_alloc
// seconds into the fill or a run pushed into swap).
//
// The limit is half the physical memory: a store that grows by reallocation holds its old
// and its new arrays at once, and the run's grid, samplers and scratch need the rest. Below
// it the request is the caller's call (the system may still be short of free memory); above
// it no run on this machine could complete.
#pragma once

#include <cstdint>
#include <limits>
#include <sstream>
#include <string_view>

#include "regolith/core/errors.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace regolith {

/// Installed physical memory [bytes]; the largest std::uint64_t where the system does not
/// say (no limit is applied then).
/// Asked once per program (a system call; the checks below run every DSMC step).
inline std::uint64_t physical_memory_bytes() noexcept {
  static const std::uint64_t bytes = [] {
#if defined(_SC_PHYS_PAGES) && defined(_SC_PAGE_SIZE)
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && page > 0) return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
#endif
    return std::numeric_limits<std::uint64_t>::max();
  }();
  return bytes;
}

/// Throws invalid_argument unless `count` items (`unit`: "molecules", "grains") of
/// `bytes_each` fit both `max_count` (a limit of the store's indexing, named by `count_limit`)
/// and half the physical memory. The message names the request (`what`), the count, the
/// bytes and both limits.
inline void require_store_fits(std::string_view what, double count, std::string_view unit, double bytes_each,
                               double max_count, std::string_view count_limit) {
  const double memory_limit = 0.5 * static_cast<double>(physical_memory_bytes());
  const double bytes = count * bytes_each;
  if (count <= max_count && bytes <= memory_limit) return;
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(0);
  os << "regolith: " << what << " would create " << count << ' ' << unit << " needing " << bytes << " bytes ("
     << bytes_each << " bytes each); the store holds at most " << max_count << ' ' << unit << " (" << count_limit
     << ") and " << memory_limit << " bytes (half the physical memory)";
  throw invalid_argument(os.str());
}

}  // namespace regolith
