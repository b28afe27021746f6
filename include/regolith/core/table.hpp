// Tabulated function of one variable on a uniform grid.
//
// Built once from a callable, evaluated in hot loops (for example the free-molecular sphere
// coefficients of Bajpai et al. 2024, Fig. 3, tabulated in speed ratio). Linear
// interpolation, or cubic through Boost.Math's cardinal cubic B-spline with end slopes
// taken from the callable by finite differences. max_error() reports how well the table
// represents the callable on a finer grid, so a user can choose the resolution.
#pragma once

#include <algorithm>
#include <boost/math/interpolators/cardinal_cubic_b_spline.hpp>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "regolith/core/errors.hpp"

namespace regolith {

enum class Interpolation { linear, cubic };

struct TableError {
  double max_abs;  ///< max |table(x) - f(x)| over the check grid
  double max_rel;  ///< max |table(x) - f(x)| / max(|f(x)|, tiny)
  double at_x;     ///< where the largest absolute error occurs
};

class Table1D {
 public:
  /// Tabulate f on n >= 2 (linear) or n >= 4 (cubic) points spanning [x_min, x_max].
  /// Evaluation outside the range clamps to the end values (documented choice: callers
  /// that need asymptotics evaluate them themselves beyond the table).
  template <class F>
  Table1D(F&& f, double x_min, double x_max, std::size_t n, Interpolation kind = Interpolation::cubic)
      : x0_(require_finite("x_min", x_min)), x1_(require_finite("x_max", x_max)), kind_(kind) {
    if (!(x_max > x_min)) detail::throw_invalid("x_max", x_max, "> x_min = " + detail::format_value(x_min));
    const std::size_t n_min = kind == Interpolation::cubic ? 4 : 2;
    if (n < n_min) detail::throw_invalid("n", static_cast<double>(n), ">= " + std::to_string(n_min));
    // Checked before the allocation: a size_t from a computation gone wrong would
    // otherwise surface as std::bad_alloc or std::length_error.
    if (n > max_points)
      detail::throw_invalid_integer("n", static_cast<long double>(n), "<= " + std::to_string(max_points));
    if (!std::isfinite(x_max - x_min)) detail::throw_invalid("x_max - x_min", x_max - x_min, "finite");
    h_ = (x1_ - x0_) / static_cast<double>(n - 1);
    inv_h_ = 1.0 / h_;
    y_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      y_[i] = f(x0_ + h_ * static_cast<double>(i));
      check_finite("tabulated value", y_[i], 0, static_cast<long long>(i));
    }
    if (kind_ == Interpolation::cubic) {
      const double eps = 1e-4 * h_;
      const double d0 = (f(x0_ + eps) - y_.front()) / eps;
      const double d1 = (y_.back() - f(x1_ - eps)) / eps;
      check_finite("end slope at x_min", d0, 0, 0);
      check_finite("end slope at x_max", d1, 0, static_cast<long long>(n - 1));
      spline_.emplace(y_.begin(), y_.end(), x0_, h_, d0, d1);
    }
  }

  /// Throws invalid_argument at x = NaN (a NaN has no place in the table; clamping it
  /// would be undefined and casting it to an index is undefined behaviour). +-inf clamp
  /// to the end values like any other x outside [x_min, x_max].
  [[nodiscard]] double operator()(double x) const {
    if (std::isnan(x)) [[unlikely]]
      detail::throw_invalid("x", x, "not NaN; outside [x_min, x_max] clamps to the end values");
    x = std::clamp(x, x0_, x1_);
    if (kind_ == Interpolation::cubic) return (*spline_)(x);
    const double t = (x - x0_) * inv_h_;
    auto i = static_cast<std::size_t>(t);
    if (i >= y_.size() - 1) i = y_.size() - 2;
    const double w = t - static_cast<double>(i);
    return y_[i] + w * (y_[i + 1] - y_[i]);
  }

  /// Largest deviation from f on a grid `refine` times finer than the table's.
  template <class F>
  [[nodiscard]] TableError max_error(F&& f, std::size_t refine = 10) const {
    TableError e{0.0, 0.0, x0_};
    const std::size_t m = (y_.size() - 1) * std::max<std::size_t>(refine, 1);
    for (std::size_t k = 0; k <= m; ++k) {
      const double x = x0_ + (x1_ - x0_) * static_cast<double>(k) / static_cast<double>(m);
      const double exact = f(x);
      const double err = std::abs((*this)(x)-exact);
      if (err > e.max_abs) {
        e.max_abs = err;
        e.at_x = x;
      }
      e.max_rel = std::max(e.max_rel, err / std::max(std::abs(exact), 1e-300));
    }
    return e;
  }

  /// Largest table accepted (2^27 points, 1 GiB of values).
  static constexpr std::size_t max_points = std::size_t{1} << 27;

  [[nodiscard]] double x_min() const noexcept { return x0_; }
  [[nodiscard]] double x_max() const noexcept { return x1_; }
  [[nodiscard]] double spacing() const noexcept { return h_; }
  [[nodiscard]] std::size_t size() const noexcept { return y_.size(); }
  [[nodiscard]] Interpolation interpolation() const noexcept { return kind_; }
  [[nodiscard]] const std::vector<double>& values() const noexcept { return y_; }

 private:
  double x0_, x1_, h_ = 0.0, inv_h_ = 0.0;
  Interpolation kind_;
  std::vector<double> y_;
  std::optional<boost::math::interpolators::cardinal_cubic_b_spline<double>> spline_;
};

}  // namespace regolith
