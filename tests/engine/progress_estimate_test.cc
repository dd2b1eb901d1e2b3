// DischargeEnd and StepRate (hxdem/progress_estimate.h): the discharge's
// predicted end from the tracers still inside, emptying exponentially over the
// recent window, capped by max_physical_time; and a sliding-window step rate.
#include "hxdem/progress_estimate.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hxdem {
namespace {

TEST(DischargeEndTest, BeforeAnyTracerLeavesOnlyTheTimeLimitIsKnown) {
  DischargeEnd end(4000.0);
  EXPECT_EQ(end.EndTime(), 4000.0);
  for (double t = 0; t <= 200; t += 10) end.Add(t, 0, 100);
  EXPECT_EQ(end.EndTime(), 4000.0);
  EXPECT_DOUBLE_EQ(end.Fraction(), 200.0 / 4000.0);
}

TEST(DischargeEndTest, AnExponentialTailPredictsTheLastTracer) {
  // n(t) = 1000 exp(-(t - 100) / 200) tracers inside from t = 100 s. At t = 500 s
  // the window's fit recovers tau = 200 s (within 0.5 %: the counts are whole
  // tracers), and the last of the n(500) = 135 inside leaves on average
  // tau * H(135) later: H(135) = ln 135 + 0.5772 + 1/270 = 5.486, so at
  // 500 + 1097 = 1597 s.
  DischargeEnd end(1e6);
  for (int t = 0; t <= 500; ++t) {
    const double inside = t < 100 ? 1000.0 : 1000.0 * std::exp(-(t - 100) / 200.0);
    end.Add(t, 1000 - static_cast<int64_t>(std::llround(inside)), 1000);
  }
  EXPECT_NEAR(end.EndTime(), 500.0 + 200.0 * 5.486, 0.005 * 1097 + 1.0);
  EXPECT_NEAR(end.Fraction(), 500.0 / end.EndTime(), 1e-12);
}

TEST(DischargeEndTest, ABurstThenATrickleDoesNotPromiseAnEarlyEnd) {
  // 90 of 110 tracers leave quickly (t in [100, 190)), then one every 20 s.
  // At t = 400 s, 100 are out, 10 inside. The window (t >= 300 s) saw 15 -> 10
  // inside: tau = 100 / ln 1.5 = 246.6 s, end = 400 + 246.6 H(10) = 400 + 246.6 *
  // 2.929 = 1122 s: later than the trickle's own 600 s (it errs late), never the
  // 430 s that the whole discharge's mean rate (100 / 300 s) would promise.
  DischargeEnd end(4000.0);
  for (int t = 0; t <= 400; ++t) {
    int64_t out = t < 100 ? 0 : t < 190 ? t - 100 : 90 + (t - 190) / 20;
    end.Add(t, out, 110);
  }
  EXPECT_NEAR(end.EndTime(), 400.0 + 100.0 / std::log(1.5) * (7381.0 / 2520.0), 1e-9);  // H(10) = 7381/2520
}

TEST(DischargeEndTest, TheTimeLimitCapsTheEstimateAndAllOutEndsIt) {
  DischargeEnd capped(300.0);
  for (int t = 100; t <= 200; ++t) capped.Add(t, (t - 100) / 10, 1000);  // 0.1/s: end at ~9900 s
  EXPECT_EQ(capped.EndTime(), 300.0);
  DischargeEnd done(4000.0);
  done.Add(10, 5, 10);
  done.Add(20, 10, 10);
  EXPECT_EQ(done.EndTime(), 20.0);
  EXPECT_EQ(done.Fraction(), 1.0);
}

TEST(StepRateTest, RateFollowsTheRecentWindow) {
  StepRate rate(10.0);
  EXPECT_EQ(rate.Rate(), 0.0);
  for (int s = 0; s <= 20; ++s) rate.Add(s, 1000 * s);  // 1000 steps/s
  EXPECT_NEAR(rate.Rate(), 1000.0, 1e-9);
  for (int s = 21; s <= 40; ++s) rate.Add(s, 20000 + 100 * (s - 20));  // slows to 100/s
  EXPECT_NEAR(rate.Rate(), 100.0, 1e-9);
}

}  // namespace
}  // namespace hxdem
