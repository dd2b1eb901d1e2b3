// Progress of a running study on a terminal, for hxdem-run.
//
// On a TTY: one status line redrawn in place with '\r' (phase, bar, percent,
// simulated / physical time, tracers out of total, particle-steps/s, ETA),
// at most every `redraw_interval_s`. Elsewhere (a log file, CI): a plain line
// every `plain_interval_s` and on every phase change, so logs stay readable.
//
// Not thread-safe: call from one thread (RunJob calls the observer on the
// thread that runs the study).
#pragma once

#include <cstdio>
#include <string>

#include "hxdem/study.h"

namespace hxdem::server {

// "1h02m", "3m05s", "42s"; "--" when unknown (negative).
std::string FormatDuration(double seconds);

// The status line for `p`, at most `width` characters (0: no limit). K
// (p.time_scale) is shown so physical times read right.
std::string FormatProgressLine(const Progress& p, int width);

class TerminalProgress {
 public:
  // `out` is not owned and must outlive this object.
  TerminalProgress(std::FILE* out, bool is_tty) : out_(out), tty_(is_tty) {}

  // Shows `p` if enough time has passed since the last line (or the phase
  // changed). `now_s` is a monotonic clock reading [s].
  void Update(const Progress& p, double now_s);
  // Ends the redrawn line so later output starts on a fresh line.
  void Finish();

  double redraw_interval_s = 0.2;
  double plain_interval_s = 5.0;

 private:
  std::FILE* out_;
  bool tty_;
  bool shown_ = false;
  bool line_open_ = false;  // a '\r' line is on screen without '\n'
  Phase last_phase_ = Phase::kQueued;
  double last_time_s_ = 0.0;
};

// Columns of the terminal behind `out`, or 80 when it cannot be asked.
int TerminalWidth(std::FILE* out);

}  // namespace hxdem::server
