#include "terminal_progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace hxdem::server {
namespace {

// Engine phases as the user reads them (PhaseName is the engine's spelling
// for logs and the wire; these are padded for a steady column).
const char* PhaseLabel(Phase p) {
  switch (p) {
    case Phase::kQueued: return "queued     ";
    case Phase::kFilling: return "filling    ";
    case Phase::kSettling: return "settling   ";
    case Phase::kDischarging: return "discharging";
    case Phase::kAnalysing: return "analysing  ";
    case Phase::kWriting: return "writing    ";
    case Phase::kDone: return "done       ";
  }
  return "?          ";
}

}  // namespace

std::string FormatDuration(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) return "--";
  const long long s = std::llround(seconds);
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s % 3600) / 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%llds", s);
  }
  return buf;
}

std::string FormatProgressLine(const Progress& p, int width) {
  const double fraction = std::clamp(p.fraction, 0.0, 1.0);
  constexpr int kBar = 20;
  const int filled = static_cast<int>(fraction * kBar + 0.5);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(kBar - filled), '.');
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%s [%s] %5.1f%%  sim %.3g s  phys %.0f s (K=%g)  tracers %lld/%lld  "
                "%.2e p-steps/s  ETA %s",
                PhaseLabel(p.phase), bar.c_str(), fraction * 100.0, p.sim_time, p.physical_time,
                p.time_scale, static_cast<long long>(p.tracers_out),
                static_cast<long long>(p.tracers_total), p.particle_steps_per_second,
                FormatDuration(p.eta_seconds).c_str());
  std::string line = buf;
  if (width > 0 && line.size() > static_cast<size_t>(width)) line.resize(width);
  return line;
}

void TerminalProgress::Update(const Progress& p, double now_s) {
  const bool phase_changed = !shown_ || p.phase != last_phase_;
  const double interval = tty_ ? redraw_interval_s : plain_interval_s;
  if (!phase_changed && now_s - last_time_s_ < interval) return;
  shown_ = true;
  last_phase_ = p.phase;
  last_time_s_ = now_s;
  if (tty_) {
    // Leave one column free: writing the last column wraps on some terminals.
    const std::string line = FormatProgressLine(p, TerminalWidth(out_) - 1);
    std::fprintf(out_, "\r%s\x1b[K", line.c_str());  // ESC[K: clear the rest of the row
    line_open_ = true;
  } else {
    std::fprintf(out_, "%s\n", FormatProgressLine(p, 0).c_str());
  }
  std::fflush(out_);
}

void TerminalProgress::Finish() {
  if (line_open_) std::fputc('\n', out_);
  line_open_ = false;
  std::fflush(out_);
}

int TerminalWidth(std::FILE* out) {
  winsize ws{};
  if (ioctl(fileno(out), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  return 80;
}

}  // namespace hxdem::server
