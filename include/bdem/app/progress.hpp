#pragma once
// Progress of a long run on stderr: percent done, simulated time, steps per second and the
// estimated time left, redrawn at most once a second on one line. Silent when stderr is not a
// terminal (logs and CI stay clean) or when the program was asked to be quiet.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <unistd.h>

namespace bdem::app {

class Progress {
 public:
  /// @param total_steps steps the run is expected to take (> 0), for percent and time left (an
  ///                    estimate is fine: beyond it the line shows 99.9 % and no time left)
  /// @param quiet       true silences it (e.g. --quiet)
  Progress(long long total_steps, bool quiet)
      : total_(total_steps > 0 ? total_steps : 1), enabled_(!quiet && isatty(STDERR_FILENO) == 1),
        start_(clock::now()), last_(start_) {}

  /// Reports step `step` (of total_steps) at simulated time t (s); cheap when not due.
  void update(long long step, double t) {
    if (!enabled_ || (step & 255) != 0) return;
    const auto now = clock::now();
    if (now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? double(step) / elapsed : 0.0;
    // a run that takes longer than expected shows 99.9 % and no time left rather than nonsense
    const double left = rate > 0 && step < total_ ? double(total_ - step) / rate : 0.0;
    const double pct = std::min(99.9, 100.0 * double(step) / double(total_));
    std::fprintf(stderr, "\r[%5.1f%%] t = %.4g s, %.3g steps/s, about %02d:%02d:%02d left   ",
                 pct, t, rate, int(left / 3600), int(left / 60) % 60, int(left) % 60);
    std::fflush(stderr);
    drawn_ = true;
  }

  /// Ends the progress line.
  void finish() {
    if (enabled_ && drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }
  ~Progress() { finish(); }

 private:
  using clock = std::chrono::steady_clock;
  long long total_;
  bool enabled_;
  bool drawn_ = false;
  clock::time_point start_, last_;
};

}  // namespace bdem::app
