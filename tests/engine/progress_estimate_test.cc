// DischargeEnd and StepRate (hxdem/progress_estimate.h): the discharge's
// predicted end from the tracers' recent exit rate, capped by
// max_physical_time, and a sliding-window step rate.
#include "hxdem/progress_estimate.h"

#include <gtest/gtest.h>

namespace hxdem {
namespace {

TEST(DischargeEndTest, BeforeAnyTracerLeavesOnlyTheTimeLimitIsKnown) {
  DischargeEnd end(4000.0);
  EXPECT_EQ(end.EndTime(), 4000.0);
  for (double t = 0; t <= 200; t += 10) end.Add(t, 0, 100);
  EXPECT_EQ(end.EndTime(), 4000.0);
  EXPECT_DOUBLE_EQ(end.Fraction(), 200.0 / 4000.0);
}

TEST(DischargeEndTest, ASteadyExitRateExtrapolatesToTheLastTracer) {
  // One tracer a second from t = 100 s: the 100th leaves at t = 200 s.
  DischargeEnd end(4000.0);
  for (int t = 0; t <= 150; ++t) end.Add(t, t < 100 ? 0 : t - 100, 100);
  EXPECT_NEAR(end.EndTime(), 200.0, 1e-9);
  EXPECT_NEAR(end.Fraction(), 150.0 / 200.0, 1e-9);
}

TEST(DischargeEndTest, ASlowingTailPushesTheEndBackFromTheRecentRateOnly) {
  // 90 of 110 tracers leave quickly (t in [100, 190)), then one every 20 s.
  // At t = 400 s, 100 are out. A rate over the whole discharge (100 / 300 s)
  // would promise the end at t = 430 s; the last quarter's (0.05/s) gives
  // t = 400 + 10 / 0.05 = 600 s.
  DischargeEnd end(4000.0);
  for (int t = 0; t <= 400; ++t) {
    int64_t out = t < 100 ? 0 : t < 190 ? t - 100 : 90 + (t - 190) / 20;
    end.Add(t, out, 110);
  }
  EXPECT_NEAR(end.EndTime(), 600.0, 25.0);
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
