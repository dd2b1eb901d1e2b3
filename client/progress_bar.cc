#include "client/progress_bar.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hxdem::cli {
namespace {

constexpr int kTerminalBarWidth = 30;

}  // namespace

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const long long s = std::llround(seconds);
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%llds", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s % 3600) / 60);
  }
  return buf;
}

std::string FormatProgressLine(const ProgressSnapshot& p, int bar_width) {
  const double f = std::clamp(std::isfinite(p.fraction) ? p.fraction : 0.0, 0.0, 1.0);
  // "replica 2/3 " first in a job of several replicas: the fraction and
  // ETA that follow are the whole job's, the rest the running replica's.
  std::string line =
      p.replicas > 1 ? "replica " + std::to_string(p.replica) + "/" + std::to_string(p.replicas) + " " : "";
  // Pad the phase so the bar does not jump when the phase name changes;
  // "discharging" is the longest.
  std::string phase = p.phase.empty() ? "?" : p.phase;
  if (phase.size() < 11) phase.resize(11, ' ');
  line += phase + ' ';
  if (bar_width > 0) {
    const int filled = static_cast<int>(std::floor(f * bar_width + 1e-9));
    line += '[';
    line.append(filled, '#');
    line.append(bar_width - filled, '.');
    line += "] ";
  }
  char pct[16];
  std::snprintf(pct, sizeof pct, "%5.1f%%", 100.0 * f);
  line += pct;
  line += "  ETA " + FormatDuration(p.eta_seconds);
  if (p.time_scale > 0 && p.physical_time > 0) {
    char phys[64];
    std::snprintf(phys, sizeof phys, "  phys %.0f s (K=%g)", p.physical_time, p.time_scale);
    line += phys;
  }
  if (p.tracers_total > 0) {
    // The discharge ends when the last tracer is out: how many are still in
    // says more than how many have left.
    line += "  tracers in " + std::to_string(p.tracers_total - p.tracers_out) + " of " +
            std::to_string(p.tracers_total);
  }
  return line;
}

ProgressBar::ProgressBar(std::ostream& out, bool terminal, double min_line_interval_s)
    : out_(out), terminal_(terminal), min_interval_s_(min_line_interval_s) {}

void ProgressBar::Update(const ProgressSnapshot& p, double now_s) {
  const bool phase_changed = !printed_any_ || p.phase != last_phase_;
  if (terminal_) {
    const std::string line = FormatProgressLine(p, kTerminalBarWidth);
    out_ << '\r' << line;
    if (line.size() < last_width_) out_ << std::string(last_width_ - line.size(), ' ');
    out_.flush();
    last_width_ = line.size();
  } else {
    if (!phase_changed && now_s - last_print_s_ < min_interval_s_) return;
    out_ << FormatProgressLine(p, 0) << '\n';
    out_.flush();
    last_print_s_ = now_s;
  }
  printed_any_ = true;
  last_phase_ = p.phase;
}

void ProgressBar::Finish(const std::string& message) {
  if (terminal_ && last_width_ > 0) out_ << '\n';
  last_width_ = 0;
  if (!message.empty()) out_ << message << '\n';
  out_.flush();
}

}  // namespace hxdem::cli
