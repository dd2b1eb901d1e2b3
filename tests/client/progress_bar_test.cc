#include "client/progress_bar.h"

#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace hxdem::cli {
namespace {

ProgressSnapshot Snap(const std::string& phase, double f, double eta = -1, int64_t out = 0, int64_t total = 0) {
  ProgressSnapshot p;
  p.phase = phase;
  p.fraction = f;
  p.eta_seconds = eta;
  p.tracers_out = out;
  p.tracers_total = total;
  return p;
}

TEST(FormatDurationTest, Ranges) {
  EXPECT_EQ(FormatDuration(-1), "--");
  EXPECT_EQ(FormatDuration(0), "0s");
  EXPECT_EQ(FormatDuration(59.4), "59s");
  EXPECT_EQ(FormatDuration(187), "3m07s");
  EXPECT_EQ(FormatDuration(7500), "2h05m");
  EXPECT_EQ(FormatDuration(1.0 / 0.0), "--");
}

TEST(FormatProgressLineTest, DischargeShowsPhysicalTimeAndK) {
  ProgressSnapshot p = Snap("discharging", 0.42, 187, 120, 480);
  p.physical_time = 450.4;
  p.time_scale = 300;
  EXPECT_EQ(FormatProgressLine(p, 0), "discharging  42.0%  ETA 3m07s  phys 450 s (K=300)  tracers in 360 of 480");
  p.physical_time = 0;  // before the discharge: no physical time yet
  EXPECT_EQ(FormatProgressLine(p, 0).find("phys"), std::string::npos);
}

// A job of several replicas names the running one first; a plain run (0 or
// 1 replicas) shows nothing of it.
TEST(FormatProgressLineTest, ReplicasShowWhichOneRuns) {
  ProgressSnapshot p = Snap("settling", 0.5, 60);
  p.replica = 2;
  p.replicas = 3;
  EXPECT_EQ(FormatProgressLine(p, 0), "replica 2/3 settling     50.0%  ETA 1m00s");
  p.replicas = 1;
  EXPECT_EQ(FormatProgressLine(p, 0), "settling     50.0%  ETA 1m00s");
}

TEST(FormatProgressLineTest, PlainAndBar) {
  EXPECT_EQ(FormatProgressLine(Snap("discharging", 0.42, 187, 120, 480), 0),
            "discharging  42.0%  ETA 3m07s  tracers in 360 of 480");
  EXPECT_EQ(FormatProgressLine(Snap("filling", 0.5), 10), "filling     [#####.....]  50.0%  ETA --");
  // Out-of-range fractions are clamped, never overflow the bar.
  EXPECT_EQ(FormatProgressLine(Snap("done", 1.7), 4), "done        [####] 100.0%  ETA --");
  EXPECT_EQ(FormatProgressLine(Snap("queued", -0.2), 4), "queued      [....]   0.0%  ETA --");
}

TEST(ProgressBarTest, PlainModeRateLimitsButShowsEveryPhase) {
  std::ostringstream out;
  ProgressBar bar(out, /*terminal=*/false, /*min_line_interval_s=*/2.0);
  bar.Update(Snap("filling", 0.00), 0.0);      // first: printed
  bar.Update(Snap("filling", 0.01), 0.5);      // too soon
  bar.Update(Snap("filling", 0.02), 1.9);      // too soon
  bar.Update(Snap("filling", 0.03), 2.0);      // 2 s later: printed
  bar.Update(Snap("settling", 0.04), 2.1);     // phase change: printed at once
  bar.Update(Snap("settling", 0.05), 3.0);     // too soon
  bar.Finish("job j-1 SUCCEEDED");
  EXPECT_EQ(out.str(),
            "filling       0.0%  ETA --\n"
            "filling       3.0%  ETA --\n"
            "settling      4.0%  ETA --\n"
            "job j-1 SUCCEEDED\n");
  EXPECT_EQ(out.str().find('\r'), std::string::npos);
}

TEST(ProgressBarTest, TerminalModeRedrawsInPlace) {
  std::ostringstream out;
  ProgressBar bar(out, /*terminal=*/true);
  bar.Update(Snap("discharging", 0.5, 10, 1, 20), 0.0);
  bar.Update(Snap("writing", 0.99), 0.1);  // shorter line: padded over the old one
  bar.Finish("done");
  const std::string s = out.str();
  ASSERT_EQ(s[0], '\r');
  const size_t second = s.find('\r', 1);
  ASSERT_NE(second, std::string::npos);
  const size_t first_len = second - 1;
  const size_t newline = s.find('\n', second);
  EXPECT_EQ(newline - second - 1, first_len) << "the second draw must cover the first";
  EXPECT_EQ(s.substr(newline), "\ndone\n");
}

}  // namespace
}  // namespace hxdem::cli
