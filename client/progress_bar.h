// ProgressBar: renders a job's progress for `hxdem watch`.
//
// Two modes, chosen by the caller from isatty(stdout):
//  - terminal: one line redrawn in place with '\r' (padded so a shorter line
//    fully covers a longer one), as often as updates arrive;
//  - plain (pipes, logs, CI): complete lines, at most one every
//    `min_line_interval_s` seconds of wall time, plus one at every phase change,
//    so a log of a long run stays short but shows every phase.
// The clock is passed in (`now_s`, any monotonic origin) so tests are exact.
// Not thread-safe; one watcher owns it.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

namespace hxdem::cli {

// What the bar shows; the watch command fills it from the proto.
struct ProgressSnapshot {
  std::string phase;         // e.g. "discharging"
  double fraction = 0.0;     // of the whole job, 0..1
  double eta_seconds = -1;   // wall time left; < 0 unknown
  int64_t tracers_out = 0;   // tracer particles that have left the outlet
  int64_t tracers_total = 0; // 0: not known yet (before discharge)
  double physical_time = 0;  // discharge time so far, simulated x K [s]
  double time_scale = 0;     // K; 0: not known (then no physical time is shown)
  int replica = 0;           // of a job of replicas > 1: the one running, 1..replicas
  int replicas = 0;          // 0 or 1: a plain run (nothing shown)
};

// "42s", "3m07s", "2h05m"; "--" for unknown (< 0 or not finite).
std::string FormatDuration(double seconds);

// The text of one progress line, without '\r' or '\n'. `bar_width` 0 omits
// the bar (plain mode).
std::string FormatProgressLine(const ProgressSnapshot& p, int bar_width);

class ProgressBar {
 public:
  ProgressBar(std::ostream& out, bool terminal, double min_line_interval_s = 2.0);

  // Shows `p` (terminal) or prints it if due (plain).
  void Update(const ProgressSnapshot& p, double now_s);

  // Ends the bar: in terminal mode moves past the redrawn line, then prints
  // `message` (if not empty) on its own line.
  void Finish(const std::string& message);

 private:
  std::ostream& out_;
  const bool terminal_;
  const double min_interval_s_;
  std::string last_phase_;
  double last_print_s_ = 0;
  bool printed_any_ = false;
  size_t last_width_ = 0;  // terminal: length of the line on screen
};

}  // namespace hxdem::cli
