// TerminalProgress (server/runner/terminal_progress.h): hxdem-run's progress
// line, in plain (log) and TTY (redrawn) modes.
#include "terminal_progress.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace hxdem::server {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Progress MakeProgress() {
  Progress p;
  p.phase = Phase::kDischarging;
  p.fraction = 0.42;
  p.sim_time = 1.5;
  p.physical_time = 450;
  p.tracers_out = 12;
  p.tracers_total = 300;
  p.particle_steps_per_second = 3.1e6;
  p.eta_seconds = 185;
  p.time_scale = 300;
  return p;
}

TEST(TerminalProgressTest, LineShowsPhasePercentTimesTracersRateAndEta) {
  const std::string line = FormatProgressLine(MakeProgress(), 0);
  EXPECT_NE(line.find("discharging"), std::string::npos) << line;
  EXPECT_NE(line.find("42.0%"), std::string::npos) << line;
  EXPECT_NE(line.find("sim 1.5 s"), std::string::npos) << line;
  EXPECT_NE(line.find("phys 450 s (K=300)"), std::string::npos) << line;
  EXPECT_NE(line.find("tracers 12/300"), std::string::npos) << line;
  EXPECT_NE(line.find("3.10e+06 p-steps/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 3m05s"), std::string::npos) << line;
  EXPECT_NE(line.find("[########............]"), std::string::npos) << line;
  EXPECT_EQ(FormatProgressLine(MakeProgress(), 30).size(), 30u);
}

TEST(TerminalProgressTest, DurationFormats) {
  EXPECT_EQ(FormatDuration(-1), "--");
  EXPECT_EQ(FormatDuration(kNaN), "--");
  EXPECT_EQ(FormatDuration(42.4), "42s");
  EXPECT_EQ(FormatDuration(3720), "1h02m");
}

std::string Captured(const std::function<void(TerminalProgress&)>& drive, bool tty) {
  char* buf = nullptr;
  size_t size = 0;
  std::FILE* f = open_memstream(&buf, &size);
  {
    TerminalProgress t(f, tty);
    drive(t);
  }
  std::fclose(f);
  std::string out(buf, size);
  std::free(buf);
  return out;
}

TEST(TerminalProgressTest, PlainModePrintsLinesOnPhaseChangeAndEveryInterval) {
  const std::string out = Captured(
      [](TerminalProgress& t) {
        Progress p = MakeProgress();
        t.Update(p, 0.0);   // first: shown
        t.Update(p, 1.0);   // too soon: skipped
        t.Update(p, 6.0);   // interval passed: shown
        p.phase = Phase::kAnalysing;
        t.Update(p, 6.1);   // phase change: shown
        t.Finish();
      },
      /*tty=*/false);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 3) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos) << out;
  EXPECT_NE(out.find("analysing"), std::string::npos) << out;
}

TEST(TerminalProgressTest, TtyModeRedrawsOneLineAndEndsIt) {
  const std::string out = Captured(
      [](TerminalProgress& t) {
        t.Update(MakeProgress(), 0.0);
        t.Update(MakeProgress(), 0.5);
        t.Finish();
      },
      /*tty=*/true);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\r'), 2) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_EQ(out.back(), '\n');
}

}  // namespace
}  // namespace hxdem::server
