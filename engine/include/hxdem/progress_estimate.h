// Honest progress for a study: when the discharge will end and how fast the
// run goes, both from what has been measured recently rather than from a
// fixed guess of the discharge's length.
//
// The discharge ends when every tracer has left or at max_physical_time,
// whichever comes first (RunStudy's stop criterion). DischargeEnd predicts
// the first from the tracers' exit rate over a sliding window (the last
// quarter of the discharge so far): the tail of a residence-time
// distribution is slow, so a rate over the whole run would promise too
// early an end. Before any tracer has left, and while none leaves, only the
// time limit is known, and that is the estimate.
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
