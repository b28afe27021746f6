// Steady-state detection before time averaging (the molecule count and chosen
// fields must stop drifting within their noise; Bird 1994, section 11.1: unsteady start, then
// sampling once the flow is steady).
//
// SteadyStateDetector is fed once per step with a few scalars (the molecule count, the
// kinetic energy, densities of chosen cells). It averages them over batches of
// batch_steps steps and, over the last 2 W batch means (the window), fits a straight line
// by least squares. The flow is declared steady when, for every quantity, the fitted slope
// is within k standard errors of zero, the error coming from the scatter of the batch means
// about the line: |b| <= k s / sqrt(S_xx), s^2 = sum r_i^2 / (2W - 2). A transient moves the
// batch means along a trend larger than their scatter, so it fails the test; a stationary
// series passes it with probability 1 - P(|t| > k) per quantity (0.997 at k = 3 for
// Gaussian means). Batches must be longer than the correlation time of the quantity
// (batch means nearly independent), or the scatter underestimates the noise and the test
// is too strict - it then declares steady late, never early. With relative_drift > 0 a
// quantity also passes when the line's change across the window is at most that fraction of
// its mean: steady to a stated accuracy, for samples so large that their noise resolves drifts
// far below it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <span>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/stage.hpp"

namespace regolith::gas {

struct SteadyStateSettings {
  int batch_steps = 20;     ///< steps averaged into one batch mean
  int window_batches = 10;  ///< W: the test fits the last 2 W batch means
  double k_sigma = 3.0;     ///< slope allowed, in standard errors
  /// A quantity whose fitted line changes by at most this fraction of its mean across the
  /// window is steady even when the change stands out of its noise (0: only the noise test).
  /// Large samples resolve drifts far below what their time averages are used for (a ground
  /// layer filling by 0.1 % per window with 4e5 molecules); this states the accuracy asked for.
  double relative_drift = 0.0;
};

class SteadyStateDetector {
 public:
  explicit SteadyStateDetector(std::size_t quantities, SteadyStateSettings settings = {})
      : settings_(settings), batch_(quantities, 0.0), slope_(quantities, 0.0), slope_error_(quantities, 0.0) {
    require(quantities > 0, "SteadyStateDetector needs at least one quantity");
    require_in_range("batch_steps", settings.batch_steps, 1, 1e9);
    require_in_range("window_batches", settings.window_batches, 2, 1e6);
    require_positive("k_sigma", settings.k_sigma);
    require_in_range("relative_drift", settings.relative_drift, 0.0, 1.0);
  }

  /// Feeds one step's values (one per quantity); returns steady().
  bool add(std::span<const double> values) {
    require(values.size() == batch_.size(), "SteadyStateDetector::add: one value per quantity");
    for (std::size_t q = 0; q < values.size(); ++q) batch_[q] += values[q];
    ++steps_;
    if (++in_batch_ == settings_.batch_steps) close_batch();
    return steady_;
  }

  /// Whether the last window passed the slope test (stays true once passed).
  [[nodiscard]] bool steady() const noexcept { return steady_; }
  /// Steps fed until the test first passed (-1 while not steady).
  [[nodiscard]] long long steady_at_step() const noexcept { return steady_at_; }
  [[nodiscard]] long long steps() const noexcept { return steps_; }
  /// Slope of quantity q over the last window [per step] and its standard error (0 before a full window).
  [[nodiscard]] double slope(std::size_t q) const noexcept { return slope_[q]; }
  [[nodiscard]] double slope_error(std::size_t q) const noexcept { return slope_error_[q]; }
  /// Batch means of the current window, oldest first (batch_means()[b][q]).
  [[nodiscard]] const std::deque<std::vector<double>>& batch_means() const noexcept { return means_; }
  [[nodiscard]] const SteadyStateSettings& settings() const noexcept { return settings_; }

 private:
  void close_batch() {
    std::vector<double> m(batch_.size());
    for (std::size_t q = 0; q < m.size(); ++q) {
      m[q] = batch_[q] / settings_.batch_steps;
      batch_[q] = 0.0;
    }
    in_batch_ = 0;
    means_.push_back(std::move(m));
    const auto n = static_cast<std::size_t>(2 * settings_.window_batches);
    if (means_.size() > n) means_.pop_front();
    if (means_.size() < n || steady_) return;
    // Least-squares line through (b, mean_b), b = 0 .. n-1, centred on the window.
    const double nd = static_cast<double>(n), xbar = 0.5 * (nd - 1.0);
    const double sxx = nd * (nd * nd - 1.0) / 12.0;
    bool all = true;
    for (std::size_t q = 0; q < batch_.size(); ++q) {
      double ybar = 0;
      for (const auto& b : means_) ybar += b[q];
      ybar /= nd;
      double sxy = 0;
      for (std::size_t b = 0; b < n; ++b) sxy += (static_cast<double>(b) - xbar) * (means_[b][q] - ybar);
      const double slope = sxy / sxx;
      double rss = 0;
      for (std::size_t b = 0; b < n; ++b) {
        const double r = means_[b][q] - ybar - slope * (static_cast<double>(b) - xbar);
        rss += r * r;
      }
      const double se = std::sqrt(rss / (nd - 2.0) / sxx);
      slope_[q] = slope / settings_.batch_steps;
      slope_error_[q] = se / settings_.batch_steps;
      const bool within_noise = std::abs(slope) <= settings_.k_sigma * se;
      const bool within_drift = std::abs(slope) * (nd - 1.0) <= settings_.relative_drift * std::abs(ybar);
      if (!std::isfinite(slope) || !(within_noise || within_drift)) all = false;
    }
    if (all) {
      steady_ = true;
      steady_at_ = steps_;
    }
  }

  SteadyStateSettings settings_;
  std::vector<double> batch_;
  std::deque<std::vector<double>> means_;
  std::vector<double> slope_, slope_error_;
  int in_batch_ = 0;
  long long steps_ = 0, steady_at_ = -1;
  bool steady_ = false;
};

/// What run_to_steady_state did.
struct SteadyStateRun {
  bool steady = false;                                   ///< false: max_steps ran out first (sampling was not started)
  long long steps = 0;                                   ///< steps run by this call
  std::vector<double> final_slopes, final_slope_errors;  ///< per quantity [per step], last window
};

/// The quantities run_to_steady_state watches each step: the real molecule count
/// sum_i w_i (w the relative weight of the molecule's cell), the translational kinetic
/// energy sum_i w_i m v^2 / 2 [J / F_N], and the molecule count of each probe cell.
template <class Sim>
std::vector<double> steady_state_probes(const Sim& sim, const std::vector<std::uint32_t>& probe_cells) {
  const auto& st = sim.store();
  const auto& mix = sim.mixture();
  std::vector<int> slot(sim.cell_count(), -1);
  for (std::size_t k = 0; k < probe_cells.size(); ++k)
    slot[require_index("probe cell", probe_cells[k], slot.size())] = static_cast<int>(k);
  std::vector<double> out(2 + probe_cells.size(), 0.0);
  for (Index i = 0; i < st.size(); ++i) {
    const std::uint32_t c = st.cell(i);
    if (c >= sim.cell_count()) continue;  // removed, not yet dropped by a sort
    const double w = sim.weight_factor(c);
    const double* v = st.velocity(i);
    out[0] += w;
    out[1] += 0.5 * w * mix[static_cast<std::size_t>(st.species(i))].mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (slot[c] >= 0) out[2 + static_cast<std::size_t>(slot[c])] += 1.0;
  }
  return out;
}

/// The near-field quantities a plume's steady-state detector watches (the staged scene's
/// stages 2 and 4, examples/plume_impingement, examples/common/plume_case.hpp): out[0] the
/// real molecule count sum_i w_i (w the relative weight of the molecule's cell) of the
/// molecules within `radius` [m] of the x axis, sqrt(y^2 + z^2) < radius (axisymmetric
/// molecules sit at (x, r, 0), so this is r < radius exactly); out[1 + k] the simulated
/// (unweighted) molecule count of probe_cells[k] (a cell listed twice fills both slots).
/// The far field may keep filling long after these have settled (slow molecules re-emitted
/// by a cold ground), so a plume watches its near field rather than the whole count.
/// Removed molecules not yet dropped by a sort are skipped. Writes out, which must hold
/// 1 + probe_cells.size() values (a caller's buffer: no allocation per step).
template <class Sim>
void near_field_quantities(const Sim& sim, double radius, std::span<const std::uint32_t> probe_cells,
                           std::span<double> out) {
  require_positive("near_field_quantities: radius [m]", radius);
  for (const std::uint32_t c : probe_cells) require_index("near_field_quantities: probe cell", c, sim.cell_count());
  require(out.size() == 1 + probe_cells.size(), "near_field_quantities: out must hold 1 + probe_cells.size() values");
  std::fill(out.begin(), out.end(), 0.0);
  const auto& st = sim.store();
  for (Index i = 0; i < static_cast<Index>(st.size()); ++i) {
    const std::uint32_t c = st.cell(i);
    if (c >= sim.cell_count()) continue;  // removed, not yet dropped by a sort
    const double* p = st.position(i);
    if (std::sqrt(p[1] * p[1] + p[2] * p[2]) < radius) out[0] += sim.weight_factor(c);
    for (std::size_t k = 0; k < probe_cells.size(); ++k)
      if (c == probe_cells[k]) out[1 + k] += 1.0;
  }
}

/// near_field_quantities into a new vector of 1 + probe_cells.size() values.
template <class Sim>
[[nodiscard]] std::vector<double> near_field_quantities(const Sim& sim, double radius,
                                                        std::span<const std::uint32_t> probe_cells) {
  std::vector<double> out(1 + probe_cells.size());
  near_field_quantities(sim, radius, probe_cells, std::span<double>(out));
  return out;
}

/// Steps sim until the molecule count, kinetic energy and the probe cells' counts are steady
/// (SteadyStateDetector), at most max_steps steps; then, if steady, starts cell sampling
/// with sample_batch_steps (and surface sampling too when surface_sampling is set). Check
/// the returned flag: when max_steps ran out the flow was not steady and nothing is sampled.
/// The steps are driven by run_stage (core/stage.hpp) as a stage without sampling units.
template <class Sim>
[[nodiscard]] SteadyStateRun run_to_steady_state(Sim& sim, long long max_steps, SteadyStateSettings settings = {},
                                                 const std::vector<std::uint32_t>& probe_cells = {},
                                                 int sample_batch_steps = 50, bool surface_sampling = false) {
  require_in_range("max_steps", static_cast<double>(max_steps), 1, 1e15);
  SteadyStateDetector detector(2 + probe_cells.size(), settings);
  // A stage of run_stage with no sampling units: the transient is its whole run, and sampling
  // starts (for the caller's steps that follow) only when the detector passed.
  struct Transient {
    Sim& sim;
    SteadyStateDetector& detector;
    const std::vector<std::uint32_t>& probe_cells;
    long long max_steps;
    int sample_batch_steps;
    bool surface_sampling;
    long long max_transient_units() const { return max_steps; }
    long long sample_units() const { return 0; }
    void advance() { sim.step(); }
    void watch(long long) { detector.add(steady_state_probes(sim, probe_cells)); }
    bool steady() const { return detector.steady(); }
    void start_sampling() {
      if (!detector.steady()) return;
      sim.start_sampling(sample_batch_steps);
      if (surface_sampling) sim.start_surface_sampling(sample_batch_steps);
    }
    void sample(long long, long long) {}
  } stage{sim, detector, probe_cells, max_steps, sample_batch_steps, surface_sampling};
  const StageRun run = run_stage(stage);
  SteadyStateRun r;
  r.steady = run.steady;
  r.steps = run.transient_units;
  for (std::size_t q = 0; q < 2 + probe_cells.size(); ++q) {
    r.final_slopes.push_back(detector.slope(q));
    r.final_slope_errors.push_back(detector.slope_error(q));
  }
  return r;
}

}  // namespace regolith::gas
