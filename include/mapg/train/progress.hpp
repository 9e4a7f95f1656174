#pragma once
// The training progress display, off unless asked for: one line redrawn in place on a terminal, a plain line
// every few seconds otherwise (a log file, CI). `{.stream = stderr}` turns it on.

#include "mapg/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

#if __has_include(<unistd.h>)
#include <unistd.h>
#define MAPG_DETAIL_HAS_ISATTY 1
#endif

namespace mapg {

/// How the progress display draws: decided from the stream (a terminal redraws one line, anything else
/// gets plain lines), or forced either way.
enum class ProgressStyle { automatic, terminal, plain };

/// Options of the progress display, part of `TrainConfig::progress`. A library prints nothing unless asked, so
/// the default draws nothing; `{.stream = stderr}` draws on stderr (stdout stays free for results).
struct ProgressOptions {
  bool quiet = false;                             ///< true: draw nothing even with a stream (a program's --quiet)
  std::FILE* stream = nullptr;                    ///< where to draw (not owned); nullptr: nowhere (the default)
  ProgressStyle style = ProgressStyle::automatic;  ///< automatic: `terminal` iff `isatty(fileno(stream))`
  double redraw_seconds = 0.2;                    ///< terminal: least time between redraws (> 0)
  double plain_every_seconds = 10.0;              ///< plain: time between lines (> 0)

  /// True if these options draw anything: a stream is set and `quiet` is not.
  [[nodiscard]] bool enabled() const noexcept { return stream != nullptr && !quiet; }
};

/// Throws mapg::Error naming the field (prefixed by `where`, e.g. "TrainConfig.progress") and its value.
/// The intervals are checked whether or not the display is on, so that turning it on never makes a
/// valid configuration invalid.
inline void validate(const ProgressOptions& options, const std::string& where = "ProgressOptions") {
  require(std::isfinite(options.redraw_seconds) && options.redraw_seconds > 0.0, where + ".redraw_seconds",
          "must be finite and > 0", options.redraw_seconds);
  require(std::isfinite(options.plain_every_seconds) && options.plain_every_seconds > 0.0,
          where + ".plain_every_seconds", "must be finite and > 0", options.plain_every_seconds);
}

namespace detail {

/// "m:ss" or "h:mm:ss"; "--:--" when unknown (no rate yet).
inline std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "--:--";
  const auto total = static_cast<long long>(std::llround(seconds));
  const long long hours = total / 3600;
  const long long minutes = (total / 60) % 60;
  const long long secs = total % 60;
  char buffer[48];
  if (hours > 0) {
    std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", hours, minutes, secs);
  } else {
    std::snprintf(buffer, sizeof buffer, "%lld:%02lld", minutes, secs);
  }
  return buffer;
}

inline bool is_terminal(std::FILE* stream) {
#ifdef MAPG_DETAIL_HAS_ISATTY
  return stream != nullptr && ::isatty(::fileno(stream)) == 1;
#else
  (void)stream;
  return false;
#endif
}

}  // namespace detail

/// Draws the progress of a run of `total_steps` environment steps: steps done, a bar, percent, steps/s,
/// ETA and the mean return of the last episodes. `mapg::train` owns one; call `update` often and `finish` once.
///
/// Time is passed in (seconds since the run started), so the display holds no clock and is testable.
/// While running, steps/s and the ETA use the rate since the previous line (smoothed on a terminal), since
/// updates make steps slower once the warm-up is over; the final line gives the run's average.
/// Write errors on the stream are ignored: the display is not a record.
class Progress {
public:
  static constexpr int bar_width = 20;  ///< the widest bar drawn (narrower when the line would not fit)

  Progress(std::int64_t total_steps, const ProgressOptions& options)
      : options_(options), total_(std::max<std::int64_t>(total_steps, 1)) {
    validate(options_);
    quiet_ = !options_.enabled();
    if (!quiet_) {
      terminal_ = options_.style == ProgressStyle::terminal ||
                  (options_.style == ProgressStyle::automatic && detail::is_terminal(options_.stream));
      // A terminal line appears at once; a plain log gets its first line after one interval.
      next_draw_ = terminal_ ? 0.0 : options_.plain_every_seconds;
    }
    // The bar's width is fixed for the run, so the line does not jump as the numbers change: what is left
    // of 79 columns (never wrapping an 80-column terminal) after the step counts and ~48 columns of numbers.
    const auto digits = static_cast<int>(std::to_string(total_).size());
    bar_columns_ = std::min(bar_width, 79 - (2 * digits + 1) - 4 - 48);
    if (bar_columns_ < 5) bar_columns_ = 0;
  }

  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Ends a half-drawn terminal line, so a message printed after an exception starts on its own line.
  ~Progress() {
    if (!quiet_ && terminal_ && drawn_ && !finished_) {
      std::fputc('\n', options_.stream);
      std::fflush(options_.stream);
    }
  }

  /// True if this display draws nothing (no stream, or `quiet`).
  [[nodiscard]] bool quiet() const noexcept { return quiet_; }
  [[nodiscard]] bool terminal() const noexcept { return terminal_; }

  /// Reports `steps` done after `elapsed` seconds; `recent_return` is the mean return of the last
  /// episodes (NaN before the first one ends). Draws only when the redraw interval has passed.
  void update(std::int64_t steps, double recent_return, double elapsed) {
    if (quiet_ || finished_) return;
    if (elapsed < next_draw_) return;
    next_draw_ = elapsed + (terminal_ ? options_.redraw_seconds : options_.plain_every_seconds);
    if (elapsed > last_time_) {
      const double recent = static_cast<double>(steps - last_steps_) / (elapsed - last_time_);
      // A terminal redraws five times a second: smooth over about a second. A plain line stands alone.
      rate_ = (!std::isfinite(rate_) || !terminal_) ? recent : 0.75 * rate_ + 0.25 * recent;
      last_steps_ = steps;
      last_time_ = elapsed;
    }
    draw(line(steps, recent_return, elapsed, false, rate_), false);
  }

  /// Draws the final state and ends the line (terminal) or prints the closing line (plain). Idempotent.
  void finish(std::int64_t steps, double recent_return, double elapsed) {
    if (quiet_ || finished_) return;
    draw(line(steps, recent_return, elapsed, true), true);
    finished_ = true;
  }

  /// The text drawn for a state, without `\r` or newline (public for tests and custom displays).
  /// `rate` is the steps/s to show and to compute the ETA from; NaN means the average steps / elapsed.
  [[nodiscard]] std::string line(std::int64_t steps, double recent_return, double elapsed, bool final,
                                 double rate = std::numeric_limits<double>::quiet_NaN()) const {
    const double fraction = std::clamp(static_cast<double>(steps) / static_cast<double>(total_), 0.0, 1.0);
    if (!std::isfinite(rate)) rate = elapsed > 0.0 ? static_cast<double>(steps) / elapsed : 0.0;
    const double eta = rate > 0.0 ? static_cast<double>(total_ - std::min(steps, total_)) / rate
                                  : std::numeric_limits<double>::quiet_NaN();
    char ret[32] = "-";
    if (std::isfinite(recent_return)) std::snprintf(ret, sizeof ret, "%.1f", recent_return);
    const std::string time =
        final ? detail::format_duration(elapsed) + " total" : "ETA " + detail::format_duration(eta);
    char buffer[256];
    if (terminal_) {
      const int digits = static_cast<int>(std::to_string(total_).size());
      std::string bar;
      if (bar_columns_ > 0) {
        bar.assign(static_cast<std::size_t>(bar_columns_), '-');
        const auto filled = static_cast<std::size_t>(std::floor(fraction * bar_columns_));
        std::fill_n(bar.begin(), filled, '#');
        bar = " [" + bar + "]";
      }
      std::snprintf(buffer, sizeof buffer, "%*lld/%lld%s %5.1f%% %.0f steps/s %s return(10) %s", digits,
                    static_cast<long long>(steps), static_cast<long long>(total_), bar.c_str(), 100.0 * fraction,
                    rate, time.c_str(), ret);
    } else {
      std::snprintf(buffer, sizeof buffer,
                    "progress: step %lld/%lld (%.1f%%), %.0f steps/s, %s, mean return of the last 10 episodes %s",
                    static_cast<long long>(steps), static_cast<long long>(total_), 100.0 * fraction, rate,
                    time.c_str(), ret);
    }
    return buffer;
  }

private:
  void draw(std::string text, bool final) {
    if (terminal_) {
      // Pad over the previous, possibly longer, line instead of relying on terminal escape codes.
      const std::size_t length = text.size();
      if (length < last_length_) text.append(last_length_ - length, ' ');
      last_length_ = length;
      text.insert(text.begin(), '\r');
      if (final) text.push_back('\n');
    } else {
      text.push_back('\n');
    }
    std::fputs(text.c_str(), options_.stream);
    std::fflush(options_.stream);
    drawn_ = true;
  }

  ProgressOptions options_;
  bool quiet_ = true;
  std::int64_t total_;
  int bar_columns_ = bar_width;
  bool terminal_ = false;
  bool drawn_ = false;
  bool finished_ = false;
  double next_draw_ = 0.0;
  std::int64_t last_steps_ = 0;
  double last_time_ = 0.0;
  double rate_ = std::numeric_limits<double>::quiet_NaN();
  std::size_t last_length_ = 0;
};

}  // namespace mapg
