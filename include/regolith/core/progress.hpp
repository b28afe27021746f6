// Progress reporting for runs longer than a few seconds (docs/design.md, "Outputs").
//
// On a terminal: one line redrawn in place (fraction, rate, elapsed, ETA). Not a
// terminal (a log file, CI): a plain line at most every `plain_interval` seconds.
// Quiet (or REGOLITH_QUIET set in the environment): nothing.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace regolith {

class Progress {
 public:
  enum class Mode { automatic, terminal, plain, quiet };

  /// total: units of work (steps, samples); label: what is being done; unit: what a unit is.
  explicit Progress(double total, std::string label = "run", std::string unit = "steps", Mode mode = Mode::automatic,
                    std::FILE* out = stderr)
      : total_(total > 0 ? total : 1.0),
        label_(std::move(label)),
        unit_(std::move(unit)),
        out_(out),
        start_(clock::now()),
        last_(start_) {
    if (mode == Mode::automatic) {
      if (std::getenv("REGOLITH_QUIET") != nullptr)
        mode = Mode::quiet;
      else
        mode = isatty(fileno(out_)) ? Mode::terminal : Mode::plain;
    }
    mode_ = mode;
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress() { finish(); }

  /// Report that `done` units of the total are complete.
  void update(double done) {
    done_ = done;
    if (done_ >= total_) {
      finish();
      return;
    }
    if (mode_ == Mode::quiet || finished_) return;
    const auto now = clock::now();
    const double since = seconds(last_, now);
    const double min_gap = mode_ == Mode::terminal ? 0.2 : plain_interval;
    if (since < min_gap) return;
    last_ = now;
    draw(now, false);
  }

  /// Draw the final line (once).
  void finish() {
    if (finished_) return;
    finished_ = true;
    if (mode_ == Mode::quiet) return;
    draw(clock::now(), true);
  }

  [[nodiscard]] double elapsed_seconds() const { return seconds(start_, clock::now()); }
  [[nodiscard]] Mode mode() const noexcept { return mode_; }

  /// Seconds between plain-mode lines.
  double plain_interval = 10.0;

 private:
  using clock = std::chrono::steady_clock;
  static double seconds(clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }
  void draw(clock::time_point now, bool final_line) {
    const double t = seconds(start_, now);
    const double frac = std::clamp(done_ / total_, 0.0, 1.0);
    const double rate = t > 0 ? done_ / t : 0.0;
    const double eta = (frac > 0 && frac < 1) ? t * (1.0 - frac) / frac : 0.0;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: %5.1f%% | %.3g %s/s | %.1f s elapsed | ETA %.1f s", label_.c_str(),
                  100.0 * frac, rate, unit_.c_str(), t, eta);
    if (mode_ == Mode::terminal) {
      std::fprintf(out_, "\r%s\033[K%s", buf, final_line ? "\n" : "");
    } else {
      std::fprintf(out_, "%s\n", buf);
    }
    std::fflush(out_);
  }

  double total_;
  double done_ = 0.0;
  std::string label_, unit_;
  std::FILE* out_;
  Mode mode_ = Mode::plain;
  clock::time_point start_, last_;
  bool finished_ = false;
};

}  // namespace regolith
