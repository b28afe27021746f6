// Errors and input checks (docs/design.md, "Errors and stability").
//
// invalid_argument: bad input, thrown at construction or API entry with the parameter's
// name, its value and the valid range. numerical_error: a run went unstable (NaN, an
// impossible state), thrown with the step, the index and the values.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace regolith {

class invalid_argument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class numerical_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
inline std::string format_value(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}
// Interval text built with a stream: g++ 12 raises a false -Wrestrict on
// `"[" + std::string` (GCC bug 105329), and warnings are errors here.
inline std::string interval(char open, double lo, double hi, char close) {
  std::ostringstream os;
  os.precision(17);
  os << open << lo << ", " << hi << close;
  return os.str();
}
inline std::string bound(const char* relation, double b) {
  std::ostringstream os;
  os.precision(17);
  os << relation << ' ' << b;
  return os.str();
}
// The failure paths are cold and never inlined: they keep hot callers small, and g++ 12
// raises false -Wrestrict warnings on string building inlined into optimised callers.
[[noreturn]] [[gnu::cold]] [[gnu::noinline]] inline void throw_invalid(std::string_view name, double value,
                                                                       std::string_view range) {
  std::string msg;
  msg.append("regolith: invalid ").append(name).append(" = ").append(format_value(value));
  msg.append(" (valid range: ").append(range).append(")");
  throw invalid_argument(msg);
}
[[noreturn]] [[gnu::cold]] [[gnu::noinline]] inline void throw_outside(std::string_view name, double value, char open,
                                                                       double lo, double hi, char close) {
  throw_invalid(name, value, interval(open, lo, hi, close));
}
[[noreturn]] [[gnu::cold]] [[gnu::noinline]] inline void throw_not_above(std::string_view name, double value,
                                                                         double b) {
  throw_invalid(name, value, bound(">", b));
}
// Integer values (counts, sizes, indices) are printed exactly, not through a double.
[[noreturn]] [[gnu::cold]] [[gnu::noinline]] inline void throw_invalid_integer(std::string_view name, long double value,
                                                                               std::string_view range) {
  std::ostringstream os;
  os.precision(21);
  os << value;
  std::string msg;
  msg.append("regolith: invalid ").append(name).append(" = ").append(os.str());
  msg.append(" (valid range: ").append(range).append(")");
  throw invalid_argument(msg);
}
[[noreturn]] [[gnu::cold]] [[gnu::noinline]] inline void throw_unordered(std::string_view lo_name, double lo,
                                                                         std::string_view hi_name, double hi,
                                                                         bool allow_equal) {
  std::string range;
  range.append(allow_equal ? ">= " : "> ").append(lo_name).append(" = ").append(format_value(lo));
  throw_invalid(hi_name, hi, range);
}
}  // namespace detail

/// Throws invalid_argument with "regolith: " and the message: for checks no helper below
/// fits (a combination of parameters, a malformed file). The message should still name
/// the parameter (or file), the value and what was expected.
[[noreturn]] [[gnu::cold]] [[gnu::noinline]] inline void fail(std::string_view message) {
  throw invalid_argument(std::string("regolith: ").append(message));
}

/// Throws invalid_argument unless value is finite and > 0.
inline double require_positive(std::string_view name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) detail::throw_invalid(name, value, "> 0, finite");
  return value;
}

/// Throws invalid_argument unless value is finite and >= 0.
inline double require_non_negative(std::string_view name, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) detail::throw_invalid(name, value, ">= 0, finite");
  return value;
}

/// Throws invalid_argument unless value is finite.
inline double require_finite(std::string_view name, double value) {
  if (!std::isfinite(value)) detail::throw_invalid(name, value, "finite");
  return value;
}

/// Throws invalid_argument unless lo <= value <= hi (closed interval).
inline double require_in_range(std::string_view name, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    detail::throw_outside(name, value, '[', lo, hi, ']');
  }
  return value;
}

/// As above, with the range shown as `range_text` (e.g. "[0, pi/2]" for angles).
inline double require_in_range(std::string_view name, double value, double lo, double hi, std::string_view range_text) {
  if (!(value >= lo && value <= hi)) detail::throw_invalid(name, value, range_text);
  return value;
}

/// Throws invalid_argument unless lo <= value < hi (half-open interval).
inline double require_in_half_open(std::string_view name, double value, double lo, double hi) {
  if (!(value >= lo && value < hi)) {
    detail::throw_outside(name, value, '[', lo, hi, ')');
  }
  return value;
}

/// Throws invalid_argument unless value > bound (strict lower bound).
inline double require_greater(std::string_view name, double value, double bound) {
  if (!(value > bound) || !std::isfinite(value)) detail::throw_not_above(name, value, bound);
  return value;
}

/// Throws invalid_argument unless lo < value < hi (open interval).
inline double require_in_open(std::string_view name, double value, double lo, double hi) {
  if (!(value > lo && value < hi)) detail::throw_outside(name, value, '(', lo, hi, ')');
  return value;
}

/// Throws invalid_argument unless lo < value <= hi (open below, closed above), e.g. a
/// restitution coefficient in (0, 1].
inline double require_in_left_open(std::string_view name, double value, double lo, double hi) {
  if (!(value > lo && value <= hi)) detail::throw_outside(name, value, '(', lo, hi, ']');
  return value;
}

/// Throws invalid_argument unless 0 <= value <= 1 (a probability, an accommodation
/// coefficient, a mole fraction).
inline double require_probability(std::string_view name, double value) {
  if (!(value >= 0.0 && value <= 1.0)) detail::throw_outside(name, value, '[', 0.0, 1.0, ']');
  return value;
}

/// Throws invalid_argument unless 0 <= value < 1 (a fraction that must leave something:
/// porosity, a damping ratio below critical).
inline double require_fraction(std::string_view name, double value) {
  if (!(value >= 0.0 && value < 1.0)) detail::throw_outside(name, value, '[', 0.0, 1.0, ')');
  return value;
}

/// Throws invalid_argument unless both ends are finite and lo < hi (lo <= hi with
/// allow_equal): a window [lo, hi] given the right way round. The message names hi and
/// the bound lo it must exceed.
inline void require_ordered(std::string_view lo_name, double lo, std::string_view hi_name, double hi,
                            bool allow_equal = false) {
  if (!std::isfinite(lo)) detail::throw_invalid(lo_name, lo, "finite");
  if (!std::isfinite(hi)) detail::throw_invalid(hi_name, hi, "finite");
  if (allow_equal ? !(hi >= lo) : !(hi > lo)) detail::throw_unordered(lo_name, lo, hi_name, hi, allow_equal);
}

/// Throws invalid_argument unless lo <= value <= hi for an integer quantity (a count, a
/// number of bins or cells); the value is printed exactly.
inline long long require_count(std::string_view name, long long value, long long lo, long long hi) {
  if (value < lo || value > hi) {
    detail::throw_invalid_integer(name, static_cast<long double>(value),
                                  "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return value;
}

/// Throws invalid_argument unless 0 <= index < size.
inline std::size_t require_index(std::string_view name, std::size_t index, std::size_t size) {
  if (index >= size)
    detail::throw_invalid_integer(name, static_cast<long double>(index), "[0, " + std::to_string(size) + ")");
  return index;
}

/// Throws invalid_argument when a list the caller must fill is empty.
inline void require_nonempty(std::string_view name, std::size_t size) {
  if (size == 0) detail::throw_invalid_integer(std::string(name).append(" size"), 0.0L, ">= 1 element");
}

/// Product of extents (cells per axis, rows x columns) in 64-bit arithmetic, checked
/// against limit before anything is allocated: throws invalid_argument naming the product
/// when it exceeds limit (or overflows 64 bits), so a size never wraps around an int.
inline std::uint64_t checked_product(std::string_view name, std::initializer_list<long long> extents,
                                     std::uint64_t limit) {
  std::uint64_t p = 1;
  long double exact = 1.0L;
  for (const long long e : extents) {
    if (e < 0) detail::throw_invalid_integer(name, static_cast<long double>(e), "every extent >= 0");
    exact *= static_cast<long double>(e);
    const auto u = static_cast<std::uint64_t>(e);
    if (u != 0 && p > std::numeric_limits<std::uint64_t>::max() / u) {
      detail::throw_invalid_integer(name, exact, "<= " + std::to_string(limit));
    }
    p *= u;
  }
  if (p > limit) detail::throw_invalid_integer(name, static_cast<long double>(p), "<= " + std::to_string(limit));
  return p;
}

/// Throws invalid_argument unless every component of v (an Eigen vector, a std::array)
/// is finite; the message names the component, e.g. "drift[2]".
template <class V>
const V& require_finite_components(std::string_view name, const V& v) {
  for (long long i = 0; i < static_cast<long long>(v.size()); ++i) {
    const double x = static_cast<double>(v[i]);
    if (!std::isfinite(x)) {
      detail::throw_invalid(std::string(name).append("[").append(std::to_string(i)).append("]"), x, "finite");
    }
  }
  return v;
}

/// Throws invalid_argument with a custom message when condition is false.
inline void require(bool condition, std::string_view message) {
  if (!condition) throw invalid_argument(std::string("regolith: ").append(message));
}

/// Throws numerical_error naming what went wrong, where (step, index) and the value.
[[noreturn]] inline void fail_numerical(std::string_view what, long long step, long long index, double value) {
  std::string msg;
  msg.append("regolith: numerical error: ").append(what);
  msg.append(" at step ").append(std::to_string(step));
  msg.append(", index ").append(std::to_string(index));
  msg.append(", value ").append(detail::format_value(value));
  throw numerical_error(msg);
}

/// Throws numerical_error if value is not finite.
inline void check_finite(std::string_view what, double value, long long step, long long index) {
  if (!std::isfinite(value)) fail_numerical(what, step, index, value);
}

}  // namespace regolith
