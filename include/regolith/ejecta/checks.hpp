// Range checks for the ejecta layer with fixed range texts. (core's require_in_range builds its
// message with a chain of std::string operator+, which GCC 12 flags with a false -Wrestrict
// positive once it is inlined into the layer's hot callers; these keep the message cold.)
#pragma once

#include <string_view>

#include "regolith/core/errors.hpp"

namespace regolith::ejecta::detail {

/// Throws invalid_argument unless lo <= value <= hi; `range` is the text shown for [lo, hi].
inline double require_within(std::string_view name, double value, double lo, double hi, std::string_view range) {
  if (!(value >= lo && value <= hi)) regolith::detail::throw_invalid(name, value, range);
  return value;
}

}  // namespace regolith::ejecta::detail
