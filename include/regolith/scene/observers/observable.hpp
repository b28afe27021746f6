// What the grain observers of the plume-surface scene (scene/observers/) share: the
// GrainObservable concept (anything with grains() and time(), so every grain::Dem, any contact
// law) and the checks of their half-open time windows [start, end) and strictly increasing
// observation times (a crossing is interpolated between two observations).
#pragma once

#include <concepts>
#include <string>
#include <string_view>

#include "regolith/core/errors.hpp"
#include "regolith/grain/grains.hpp"

namespace regolith::scene {

/// Anything with grains() (a grain::Grains) and time() [s]: every grain::Dem.
template <class D>
concept GrainObservable = requires(const D& d) {
  { d.grains() } -> std::convertible_to<const grain::Grains&>;
  { d.time() } -> std::convertible_to<double>;
};

namespace detail {
// Time windows are half-open, [start, end): consecutive windows count each event once.
inline void check_window(double start, double end) {
  require_ordered("window start [s]", start, "window end [s]", end);
}
inline bool in_window(double t, double start, double end) noexcept { return t >= start && t < end; }
// Strictly increasing observation times: a crossing is interpolated between two of them.
inline void check_next_time(std::string_view who, long long observations, double last, double time) {
  require_finite(std::string(who).append(" observation time [s]"), time);
  if (observations > 0)
    require_ordered(std::string(who).append(" previous observation time [s]"), last,
                    std::string(who).append(" observation time [s]"), time);
}
inline std::string gnuplot_number(double v) { return regolith::detail::format_value(v); }
}  // namespace detail

}  // namespace regolith::scene
