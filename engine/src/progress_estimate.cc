#include "hxdem/progress_estimate.h"

#include <algorithm>
#include <cmath>

namespace hxdem {

void DischargeEnd::Add(double t, int64_t out, int64_t total) {
  total_ = total;
  if (!samples_.empty() && t <= samples_.back().first) {
    samples_.back().second = out;
    return;
  }
  samples_.emplace_back(t, out);
  // Keep the last quarter of the discharge so far (and at least two samples).
  const double window_start = 0.75 * t;
  while (samples_.size() > 2 && samples_[1].first <= window_start) samples_.pop_front();
}

namespace {

// H(n) = 1 + 1/2 + ... + 1/n; the asymptotic series beyond a few dozen terms
// (error below 1e-9 for n > 40).
double Harmonic(int64_t n) {
  if (n <= 40) {
    double h = 0.0;
    for (int64_t k = 1; k <= n; ++k) h += 1.0 / static_cast<double>(k);
    return h;
  }
  const double x = static_cast<double>(n);
  return std::log(x) + 0.57721566490153286 + 1.0 / (2.0 * x) - 1.0 / (12.0 * x * x);
}

}  // namespace

double DischargeEnd::EndTime() const {
  if (samples_.empty()) return max_t_;
  const auto& [t, out] = samples_.back();
  if (out >= total_) return std::min(t, max_t_);
  const auto& [t0, out0] = samples_.front();
  if (out <= out0 || t <= t0) return max_t_;  // nobody leaving: only the limit is known
  // Tracers inside at the window's start and now; 0 < in < in0.
  const double in0 = static_cast<double>(total_ - out0);
  const int64_t in = total_ - out;
  const double tau = (t - t0) / std::log(in0 / static_cast<double>(in));
  const double end = t + tau * Harmonic(in);
  return std::clamp(end, t, max_t_);
}

double DischargeEnd::Fraction() const {
  if (samples_.empty()) return 0.0;
  const double end = EndTime();
  return end > 0 ? std::clamp(samples_.back().first / end, 0.0, 1.0) : 0.0;
}

void StepRate::Add(double wall_seconds, int64_t step) {
  samples_.emplace_back(wall_seconds, step);
  while (samples_.size() > 2 && samples_[1].first <= wall_seconds - window_) samples_.pop_front();
}

double StepRate::Rate() const {
  if (samples_.size() < 2) return 0.0;
  const double dt = samples_.back().first - samples_.front().first;
  if (dt <= 0) return 0.0;
  return static_cast<double>(samples_.back().second - samples_.front().second) / dt;
}

}  // namespace hxdem
