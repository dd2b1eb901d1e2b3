// Honest progress for a study: when the discharge will end and how fast the
// run goes, both from what has been measured recently rather than from a
// fixed guess of the discharge's length.
//
// The discharge ends when every tracer has left or at max_physical_time,
// whichever comes first (RunStudy's stop criterion), so its end is set by the
// slowest tracer, one held on a tube top or in a wall layer. DischargeEnd
// predicts it from the tracers still inside, modelled as a reservoir that
// empties exponentially: n(t) = n0 exp(-(t - t0) / tau), tau fitted to the
// sliding window (the last quarter of the discharge so far), and the last of
// n such tracers leaves, on average, tau * H(n) later (H the harmonic number,
// the expected maximum of n exponential waiting times). Before any tracer has
// left, and while none leaves, only the time limit is known, and that is the
// estimate.
//
// Why not the window's linear exit rate (what this did before): the bulk of
// the tracers leaves in a burst and the rest trickles out for a long time
// after, so a rate measured over the burst promises the end within seconds
// long after the burst is over. Replayed on the exit times of two finished
// runs (validation/progress_replay.py, 15 Dec 2026): the paper case at K = 100
// ran to its limit of 3,000 s with one tracer left; from t = 1,356 to 1,512 s
// the linear rate predicted the end at 1,402-1,564 s (its bar sat at the cap
// with an ETA of about 20 s for the last 11 of 23 minutes), this model
// 2,080-2,278 s and then the limit. cases/quick.json (every tracer out at
// 2,240 s, limit 2,500 s): from t = 1,070 to 1,270 s linear 1,238-1,336 s,
// this model 1,761-2,053 s, then the limit. A steady exit rate (plug flow) is
// over-estimated instead: this estimate errs late, not early.
//
// StepRate is time steps per wall second over a sliding window, so an ETA
// follows a machine that got busier or a phase that got cheaper.
#pragma once

#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

namespace hxdem {

class DischargeEnd {
 public:
  explicit DischargeEnd(double max_physical_time) : max_t_(max_physical_time) {}

  // One observation: `out` of `total` tracers have left at physical time t [s].
  void Add(double t, int64_t out, int64_t total);

  // The predicted physical time of the end [s], in [latest t, max_physical_time].
  double EndTime() const;

  // Fraction of the discharge done, t / EndTime(), in [0, 1].
  double Fraction() const;

  // The samples of the window, oldest first (for a checkpoint), and their
  // restoration with the tracer count: the estimate then goes on as before.
  std::vector<std::pair<double, int64_t>> samples() const { return {samples_.begin(), samples_.end()}; }
  void Restore(const std::vector<std::pair<double, int64_t>>& samples, int64_t total) {
    samples_.assign(samples.begin(), samples.end());
    total_ = total;
  }

 private:
  double max_t_;
  int64_t total_ = 0;
  std::deque<std::pair<double, int64_t>> samples_;  // (t, out), oldest first
};

class StepRate {
 public:
  explicit StepRate(double window_seconds = 30.0) : window_(window_seconds) {}

  void Add(double wall_seconds, int64_t step);
  // Steps per wall second over the window; 0 until two samples span time.
  double Rate() const;

 private:
  double window_;
  std::deque<std::pair<double, int64_t>> samples_;
};

}  // namespace hxdem
