// Lanes: a pack of doubles for the batched contact kernel of dem.hpp (no physics here).
//
// The contact formulas of contact.hpp are written once as templates over a number type T
// and instantiated with T = double (walls, single contacts) and T = Lanes (grain-grain
// contacts, lanes::width at a time). Lanes is a GNU vector of doubles: 4 (an AVX register)
// when AVX is enabled, otherwise 2 (an SSE2 register, the x86-64 baseline), so the kernel
// vectorises without -march flags and without relying on
// the auto-vectoriser (which cannot vectorise std::sqrt under -fmath-errno). Every lane
// performs the same IEEE operations as the scalar code, so results do not depend on which
// lane a contact lands in. Without GNU vectors, Lanes is plain double (width 1).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstring>

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#endif

namespace regolith::grain::lanes {

#if defined(__GNUC__)
#define REGOLITH_GRAIN_LANES 1
#if defined(__AVX__)
inline constexpr std::size_t width = 4;
typedef double Lanes __attribute__((vector_size(32)));
#else
inline constexpr std::size_t width = 2;
typedef double Lanes __attribute__((vector_size(16)));
#endif

using Mask = decltype(Lanes{} < Lanes{});  // lane-wise comparison result

[[gnu::always_inline]] inline Lanes sqrt(Lanes a) noexcept {
#if defined(__AVX__)
  return reinterpret_cast<Lanes>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(a)));
#elif defined(__SSE2__)
  return reinterpret_cast<Lanes>(_mm_sqrt_pd(reinterpret_cast<__m128d>(a)));
#else
  Lanes r;
  for (std::size_t l = 0; l < width; ++l) r[l] = std::sqrt(a[l]);
  return r;
#endif
}
[[gnu::always_inline]] inline Lanes select(Mask m, Lanes a, Lanes b) noexcept { return m ? a : b; }
/// True if the mask is set in any lane.
[[gnu::always_inline]] inline bool any(Mask m) noexcept {
#if defined(__AVX__)
  return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) != 0;  // the lanes' sign bits
#elif defined(__SSE2__)
  return _mm_movemask_pd(reinterpret_cast<__m128d>(m)) != 0;
#else
  long long r = 0;
  for (std::size_t l = 0; l < width; ++l) r |= m[l];
  return r != 0;
#endif
}
#else
inline constexpr std::size_t width = 1;
using Lanes = double;
using Mask = bool;
#endif

// The scalar forms, so that the templated formulas read the same for both.
inline double sqrt(double a) noexcept { return std::sqrt(a); }
inline double select(bool m, double a, double b) noexcept { return m ? a : b; }
inline bool any(bool m) noexcept { return m; }

/// Number of lanes of T (1 for double).
template <class T>
inline constexpr std::size_t width_of = sizeof(T) / sizeof(double);

/// Loads and stores width_of<T> consecutive doubles; lane access.
template <class T>
inline T load(const double* p) noexcept {
  T r;
  std::memcpy(&r, p, sizeof(T));
  return r;
}
template <class T>
inline void store(double* p, const T& a) noexcept {
  std::memcpy(p, &a, sizeof(T));
}
inline void set_lane(double& a, std::size_t, double value) noexcept { a = value; }
inline double get_lane(double a, std::size_t) noexcept { return a; }
#if defined(REGOLITH_GRAIN_LANES)
inline void set_lane(Lanes& a, std::size_t l, double value) noexcept { a[l] = value; }
inline double get_lane(const Lanes& a, std::size_t l) noexcept { return a[l]; }
#endif

}  // namespace regolith::grain::lanes
