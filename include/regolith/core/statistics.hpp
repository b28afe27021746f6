// Batch-means statistics of time-correlated samples (Bird 1994, section 1.5; Flyvbjerg and
// Petersen 1989): a run is cut into batches long enough to be nearly independent, each
// batch gives one mean, and the standard error of the overall mean is the standard
// deviation of the batch means over sqrt(batches). Means and squared deviations are
// accumulated by Welford's update, which stays accurate when the scatter is a tiny
// fraction of the mean (a sum of squares minus b mean^2 would cancel).
// Weighted samples: the weighted mean, extremes and quantiles, the p-quantile being the inverse
// of the weighted empirical distribution function (the smallest x with F(x) >= p).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "regolith/core/errors.hpp"

namespace regolith {

/// Batch means of several quantities (one independent series each, e.g. every field of
/// every cell). add(q, value) enters one batch mean of quantity q; a series may skip
/// batches (a cell that held no molecule), so each quantity counts its own batches.
class BatchMeans {
 public:
  BatchMeans() = default;
  explicit BatchMeans(std::size_t quantities) : count_(quantities, 0), mean_(quantities, 0.0), m2_(quantities, 0.0) {}

  /// Enters one batch mean of quantity q.
  void add(std::size_t q, double batch_mean) noexcept {
    const double n = static_cast<double>(++count_[q]);
    const double delta = batch_mean - mean_[q];
    mean_[q] += delta / n;
    m2_[q] += delta * (batch_mean - mean_[q]);
  }
  /// Enters one batch mean of each of the quantities first, first + 1, ...
  void add(std::size_t first, std::span<const double> batch_means) noexcept {
    for (std::size_t k = 0; k < batch_means.size(); ++k) add(first + k, batch_means[k]);
  }

  [[nodiscard]] std::size_t size() const noexcept { return count_.size(); }
  /// Batches entered for quantity q.
  [[nodiscard]] long long batches(std::size_t q) const noexcept { return count_[q]; }
  /// Mean of the batch means (NaN before the first batch).
  [[nodiscard]] double mean(std::size_t q) const noexcept {
    return count_[q] > 0 ? mean_[q] : std::numeric_limits<double>::quiet_NaN();
  }
  /// Sample variance of the batch means (NaN with fewer than two batches).
  [[nodiscard]] double variance(std::size_t q) const noexcept {
    return count_[q] > 1 ? m2_[q] / static_cast<double>(count_[q] - 1) : std::numeric_limits<double>::quiet_NaN();
  }
  /// Standard error of the mean: sqrt(variance / batches) (NaN with fewer than two batches).
  [[nodiscard]] double standard_error(std::size_t q) const noexcept {
    return count_[q] > 1 ? std::sqrt(variance(q) / static_cast<double>(count_[q]))
                         : std::numeric_limits<double>::quiet_NaN();
  }
  void reset() noexcept {
    std::fill(count_.begin(), count_.end(), 0);
    std::fill(mean_.begin(), mean_.end(), 0.0);
    std::fill(m2_.begin(), m2_.end(), 0.0);
  }

  /// The raw accumulators (batches, running mean, sum of squared deviations per quantity):
  /// what a checkpoint writes and restore() reads back, so a continued run is bitwise the same.
  [[nodiscard]] const std::vector<long long>& raw_counts() const noexcept { return count_; }
  [[nodiscard]] const std::vector<double>& raw_means() const noexcept { return mean_; }
  [[nodiscard]] const std::vector<double>& raw_squared_deviations() const noexcept { return m2_; }
  void restore(std::vector<long long> counts, std::vector<double> means, std::vector<double> squared_deviations) {
    require(counts.size() == means.size() && means.size() == squared_deviations.size(),
            "BatchMeans::restore: the three accumulator arrays must have the same length");
    count_ = std::move(counts);
    mean_ = std::move(means);
    m2_ = std::move(squared_deviations);
  }

 private:
  std::vector<long long> count_;
  std::vector<double> mean_, m2_;
};

/// Summary of a weighted sample: total weight, weighted mean, extremes and quantiles (NaN for an
/// empty sample).
struct Distribution {
  double weight = 0.0;  ///< sum of the weights (real grains)
  double mean = std::numeric_limits<double>::quiet_NaN();
  double min = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
  double p05 = std::numeric_limits<double>::quiet_NaN();  ///< 5 % quantile
  double p50 = std::numeric_limits<double>::quiet_NaN();  ///< median
  double p95 = std::numeric_limits<double>::quiet_NaN();  ///< 95 % quantile
};

/// The p-quantile of a weighted sample (p in [0, 1]): the smallest value x whose weighted
/// empirical distribution function F(x) = sum(w_i, x_i <= x) / sum(w_i) reaches p (the inverse of
/// F; p = 0 gives the minimum, p = 1 the maximum). Weights must be > 0. NaN for an empty sample.
/// `sorted` pairs (value, weight) must be sorted by value.
[[nodiscard]] inline double weighted_quantile_sorted(std::span<const std::pair<double, double>> sorted, double p) {
  require_probability("quantile p", p);
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  double total = 0.0;
  for (const auto& [x, w] : sorted) total += w;
  const double target = p * total;
  double cumulative = 0.0;
  for (const auto& [x, w] : sorted) {
    cumulative += w;
    if (cumulative >= target) return x;
  }
  return sorted.back().first;  // round-off left the sum a hair below p total
}

/// Distribution of (value, weight) pairs; sorts them in place (by value, ties by weight).
[[nodiscard]] inline Distribution weighted_distribution(std::vector<std::pair<double, double>>& sample) {
  Distribution d;
  if (sample.empty()) return d;
  std::sort(sample.begin(), sample.end());
  double sw = 0.0, swx = 0.0;
  for (const auto& [x, w] : sample) sw += w, swx += w * x;
  d.weight = sw;
  d.mean = swx / sw;
  d.min = sample.front().first;
  d.max = sample.back().first;
  d.p05 = weighted_quantile_sorted(sample, 0.05);
  d.p50 = weighted_quantile_sorted(sample, 0.50);
  d.p95 = weighted_quantile_sorted(sample, 0.95);
  return d;
}

}  // namespace regolith
