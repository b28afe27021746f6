// OpenMP guards (docs/design.md, "Parallelism"): the library builds and runs without OpenMP.
#pragma once

#include "regolith/core/errors.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace regolith {

/// Threads an OpenMP parallel region would use now (1 without OpenMP).
inline int max_threads() noexcept {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Index of the calling thread inside a parallel region (0 without OpenMP).
inline int thread_index() noexcept {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/// Sets the thread count for the scope's lifetime and restores it after (tests that
/// compare 1 and 2 threads). A no-op without OpenMP.
class ScopedThreads {
 public:
  /// n in [1, 65536]: omp_set_num_threads leaves n <= 0 to the implementation.
  explicit ScopedThreads(int n) : previous_(max_threads()) {
    require_count("threads", n, 1, 1 << 16);
#ifdef _OPENMP
    omp_set_num_threads(n);
#else
    (void)n;
#endif
  }
  ~ScopedThreads() {
#ifdef _OPENMP
    omp_set_num_threads(previous_);
#endif
  }
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

 private:
  int previous_;
};

}  // namespace regolith
