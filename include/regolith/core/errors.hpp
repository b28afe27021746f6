// Errors and input checks (DESIGN.md, "Errors and stability").
//
// invalid_argument: bad input, thrown at construction or API entry with the parameter's
// name, its value and the valid range. numerical_error: a run went unstable (NaN, an
// impossible state), thrown with the step, the index and the values.
#pragma once

#include <cmath>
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
}  // namespace detail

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
