#include "hxdem/discharge_recorder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "hxdem/common/bed_formulas.h"
#include "engine/src/study_internal.h"

namespace hxdem {
namespace {

FieldAccumulator MakeField(const StudyConfig& c) {
  const double fz1 = c.field_z1 > c.field_z0 ? c.field_z1 : c.height;
  const int fnx = std::max(1, static_cast<int>(std::lround(c.width / c.field_dx)));
  const int fnz = std::max(1, static_cast<int>(std::lround((fz1 - c.field_z0) / c.field_dz)));
  return FieldAccumulator(fnx, fnz, 0.0, c.field_z0, c.width / fnx, (fz1 - c.field_z0) / fnz, c.depth);
}

std::vector<double> FluxPlanes(const StudyConfig& c) {
  std::vector<double> planes = c.flux_planes_z;
  if (planes.empty()) planes = {0.0, 0.25 * c.height, 0.5 * c.height, 0.75 * c.height};
  return planes;
}

// Solid fraction of the slab z in [z0, z1] across the bed's width and depth
// (spheres cut by its faces count with their part inside).
double SlabSolidFraction(const ParticleStore& p, const StudyConfig& c, double z0, double z1) {
  if (!(z1 > z0)) return std::numeric_limits<double>::quiet_NaN();
  const Rect slab{0.0, c.width, z0, z1};
  double v = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.x[i][2] + p.radius[i] <= z0 || p.x[i][2] - p.radius[i] >= z1) continue;
    v += SphereRectVolume(p.x[i], p.radius[i], slab);
  }
  return v / (c.width * (z1 - z0) * c.depth);
}

std::vector<double> PatternTimes(const StudyConfig& c, double t_ref_physical) {
  std::vector<double> patterns = c.pattern_times_physical;
  if (patterns.empty()) {
    for (double f : {0.0, 0.25, 0.5, 0.75, 1.0}) patterns.push_back(f * t_ref_physical);
  }
  std::sort(patterns.begin(), patterns.end());
  return patterns;
}

std::vector<double> AutomaticBins(const StudyConfig& c) {
  const double d = internal::MaxDiameter(c);
  const int n = std::max(1, static_cast<int>(std::floor(c.width / std::max(2.0 * d, c.width / 30.0))));
  std::vector<double> e;
  for (int k = 0; k <= n; ++k) e.push_back(c.width * k / n);
  return e;
}

}  // namespace

DischargeRecorder::DischargeRecorder(const StudyConfig& c, TracerLayer layer, const ParticleStore& p,
                                     const std::vector<int32_t>& index_of, double t_ref_physical, int threads)
    : c_(c),
      layer_(std::move(layer)),
      k_(c.time_scale),
      d_(internal::MaxDiameter(c)),
      sample_dt_(c.sample_interval_physical / c.time_scale),
      avg_t0_(c.average_start_fraction * t_ref_physical),
      avg_t1_(c.average_end_fraction * t_ref_physical),
      pattern_times_(PatternTimes(c, t_ref_physical)),
      field_(MakeField(c)),
      regions_(c.regions, c.depth, c.width, c.tubes),
      voids_(c.voidage_areas, c.depth, c.width, c.tubes),
      flux_(FluxPlanes(c)),
      window_(FluxPlanes(c)) {
  field_.set_threads(threads);
  regions_.set_threads(threads);
  voids_.set_threads(threads);
  const int64_t n = static_cast<int64_t>(p.size());
  s_.exit_time.assign(layer_.ids.size(), std::numeric_limits<double>::quiet_NaN());
  s_.z_prev.resize(n);
  z_now_.resize(n);
  volume_.resize(n);
  for (int64_t id = 0; id < n; ++id) {
    const int32_t i = index_of[id];
    s_.z_prev[id] = p.x[i][2];
    volume_[id] = bed::SphereVolumeOfRadius(p.radius[i]);
  }
  s_.trajectories.resize(layer_.tracked.size());
  for (size_t k = 0; k < layer_.tracked.size(); ++k) s_.trajectories[k].id = layer_.tracked[k];
}

void DischargeRecorder::RecordPattern(const ParticleStore& p, const std::vector<int32_t>& index_of) {
  PatternSnapshot snap;
  snap.physical_time = s_.physical;
  for (int64_t id : layer_.ids) {
    snap.ids.push_back(id);
    snap.positions.push_back(p.x[index_of[id]]);
  }
  const int64_t n = static_cast<int64_t>(p.size());
  snap.bed_positions.reserve(n);
  snap.bed_velocities.reserve(n);
  for (int64_t id = 0; id < n; ++id) {
    snap.bed_positions.push_back(p.x[index_of[id]]);
    snap.bed_velocities.push_back(p.v[index_of[id]] / k_);
  }
  s_.patterns.push_back(std::move(snap));
}

void DischargeRecorder::Observe(ParticleStore& p, const std::vector<int32_t>& index_of, double t,
                                double baffle_z) {
  const double K = k_;
  const double physical = t * K;
  s_.physical = physical;
  // Tracers crossing the outlet z = 0, time interpolated between observations.
  for (size_t k = 0; k < layer_.ids.size(); ++k) {
    if (!std::isnan(s_.exit_time[k])) continue;
    const int32_t i = index_of[layer_.ids[k]];
    const double z = p.x[i][2], zp = s_.z_prev[layer_.ids[k]];
    if (z < 0.0) {
      const double f = zp > z ? zp / (zp - z) : 1.0;
      s_.exit_time[k] = (s_.t_prev + f * (t - s_.t_prev)) * K;
      p.tags[i] |= kTagLeft;
      ++s_.tracers_out;
    }
  }
  const int64_t n = static_cast<int64_t>(p.size());
  for (int64_t id = 0; id < n; ++id) z_now_[id] = p.x[index_of[id]][2];
  const bool sample_due = t >= s_.next_sample;
  if (sample_due) {
    // The exchanger is full while the bed surface lies above the inlet +
    // margin; from the first sample where it does not, nothing is averaged.
    const double surface = BedSurfaceHeight(p, c_.width, 2.0 * d_);
    s_.surface_time.push_back(physical);
    s_.surface_z.push_back(surface);
    if (std::isnan(s_.emptied_at) && !(surface >= c_.height + c_.surface_margin)) s_.emptied_at = physical;
  }
  const bool averaging = physical >= avg_t0_ && physical <= avg_t1_ && std::isnan(s_.emptied_at);
  if (averaging) {
    flux_.Crossings(s_.z_prev, z_now_, volume_);
    s_.flux_time += (t - s_.t_prev) * K;
  } else if (s_.flux_time > 0 && std::isnan(s_.discharged_solid_fraction)) {
    // The first observation after the window (it never reopens): the solids
    // that crossed the outlet while the flux was counted have moved on with
    // the baffle since the last counted observation, `since` ago.
    const double since = (t - s_.t_prev) * K;
    s_.discharged_solid_fraction = DischargedSolidFraction(p, since, baffle_z);
  }
  window_.Crossings(s_.z_prev, z_now_, volume_);
  s_.z_prev.swap(z_now_);
  s_.t_prev = t;
  while (s_.next_pattern < pattern_times_.size() && physical >= pattern_times_[s_.next_pattern]) {
    RecordPattern(p, index_of);
    ++s_.next_pattern;
  }
  if (sample_due) {
    s_.next_sample += sample_dt_;
    for (Trajectory& tr : s_.trajectories) {
      tr.physical_time.push_back(physical);
      tr.positions.push_back(p.x[index_of[tr.id]]);
    }
    if (averaging) {
      field_.Sample(p, 1.0 / K);
      regions_.Sample(p, 1.0 / K);
      voids_.Sample(p, 1.0 / K);
    }
    const double window_physical = (t - s_.t_window) * K;
    if (window_physical > 0) {
      // The baffle flux of this sample window: the solids that crossed the
      // outlet in it lie in the slab the baffle drew below the outlet.
      const double v_b = c_.baffle_speed;
      const double phi = SlabSolidFraction(p, c_, std::max(baffle_z, -v_b * window_physical), 0.0);
      FluxSeries& fs = s_.flux_series;
      fs.time.push_back(physical);
      for (double vol : window_.volume()) fs.measured.push_back(vol / window_physical);
      fs.expected.push_back(v_b * c_.width * c_.depth * phi);
    }
    window_.Reset();
    s_.t_window = t;
  }
}

double DischargeRecorder::DischargedSolidFraction(const ParticleStore& p, double since, double baffle_z) const {
  // Below the outlet the bed rides on the baffle as a plug (side walls
  // without end), so what crossed z = 0 during the counted flux_time, up to
  // `since` ago, lies between v_b since and v_b (since + flux_time) below it.
  const double v_b = c_.baffle_speed;
  return SlabSolidFraction(p, c_, std::max(baffle_z, -v_b * (since + s_.flux_time)), -v_b * since);
}

void DischargeRecorder::Finish(const ParticleStore& p, const std::vector<int32_t>& index_of) {
  // The discharge stopped inside the window: its solids end at the outlet.
  if (s_.flux_time > 0 && std::isnan(s_.discharged_solid_fraction)) {
    s_.discharged_solid_fraction = DischargedSolidFraction(p, 0.0, -std::numeric_limits<double>::infinity());
  }
  if (s_.next_pattern < pattern_times_.size() || s_.patterns.empty() ||
      s_.patterns.back().physical_time < s_.physical) {
    RecordPattern(p, index_of);
  }
}

void DischargeRecorder::Summarise(StudyResult* out) const {
  const StudyConfig& c = c_;
  out->tracers_total = tracers_total();
  out->tracers_out = s_.tracers_out;
  double sum = 0.0;
  for (double e : s_.exit_time) sum += std::isnan(e) ? 0.0 : e;
  out->mean_residence_time =
      s_.tracers_out > 0 ? sum / s_.tracers_out : std::numeric_limits<double>::quiet_NaN();
  for (size_t k = 0; k < layer_.ids.size(); ++k) {
    out->tracers.push_back(
        {layer_.ids[k], layer_.x0[k], s_.exit_time[k], s_.exit_time[k] / out->mean_residence_time});
  }
  const bool bins_given = c.rt_bin_edges.size() >= 2;
  // Tracers still inside are counted per bin and, in mean_censored_at_stop,
  // at the stop time (a lower bound of their RT).
  out->rt_profile = RtProfile(out->tracers, bins_given ? c.rt_bin_edges : AutomaticBins(c),
                              bins_given ? c.rt_bin_labels : std::vector<std::string>{},
                              s_.physical / out->mean_residence_time);
  out->field = field_.Finish(c.slow_cell_threshold);
  out->window = Window();
  out->regions = regions_.Velocities(out->window.error_batches);
  out->voidages = voids_.Voidages(out->window.error_batches);
  // The baffle flux v_b W D phi, phi the solid fraction of the solids that
  // left during the window (DischargedSolidFraction): the same solids the
  // measured flux counted, so a plug below the outlet balances exactly and a
  // plane inside the exchanger differs by the hold-up change above it. NaN
  // without a window.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double expected = c.baffle_speed * c.width * c.depth * s_.discharged_solid_fraction;
  for (size_t k = 0; k < flux_.planes().size(); ++k) {
    FluxCheck fc;
    fc.z = flux_.planes()[k];
    fc.measured = s_.flux_time > 0 ? flux_.volume()[k] / s_.flux_time : nan;
    fc.expected = expected;
    fc.relative_error = expected > 0 ? fc.measured / expected - 1.0 : nan;
    out->flux.push_back(fc);
  }
  out->flux_series = s_.flux_series;
  out->patterns = s_.patterns;
  out->trajectories = s_.trajectories;
}

AveragingWindow DischargeRecorder::Window() const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  AveragingWindow w;
  w.requested_start = avg_t0_;
  w.requested_end = avg_t1_;
  w.inlet_z = c_.height;
  w.margin = c_.surface_margin;
  w.surface_below_at = s_.emptied_at;
  w.surface_at_end = nan;
  for (size_t k = 0; k < s_.surface_time.size(); ++k) {
    if (s_.surface_time[k] == s_.emptied_at) w.surface_at_end = s_.surface_z[k];
  }
  const bool by_surface = !std::isnan(s_.emptied_at) && s_.emptied_at < std::min(avg_t1_, s_.physical);
  const bool by_stop = !by_surface && s_.physical < avg_t1_;
  w.end = by_surface ? s_.emptied_at : std::min(avg_t1_, s_.physical);
  w.start = std::min(avg_t0_, w.end);
  w.shortened = by_surface || by_stop;
  w.samples = field_.samples();
  w.correlation_time = d_ / c_.baffle_speed;
  w.error_batches = ErrorBatches(w.samples, w.end - w.start, w.correlation_time);
  w.surface_time = s_.surface_time;
  w.surface_z = s_.surface_z;
  char buf[400];
  const double level = w.inlet_z + w.margin;
  if (by_surface && s_.emptied_at <= avg_t0_) {
    std::snprintf(buf, sizeof buf,
                  "averaging window empty: the bed surface lay below inlet + margin (%.3f m) at %.1f s, before "
                  "the requested start %.1f s; no field, region, voidage or flux average was taken",
                  level, w.end, w.requested_start);
  } else if (by_surface) {
    std::snprintf(buf, sizeof buf,
                  "averaging window shortened to [%.1f, %.1f] s: the bed surface fell below inlet + margin "
                  "(%.3f m) at %.1f s (requested [%.1f, %.1f] s)",
                  w.start, w.end, level, w.end, w.requested_start, w.requested_end);
  } else if (by_stop) {
    std::snprintf(buf, sizeof buf,
                  "averaging window shortened to [%.1f, %.1f] s: the discharge ended at %.1f s (requested "
                  "[%.1f, %.1f] s)%s",
                  w.start, w.end, w.end, w.requested_start, w.requested_end,
                  w.samples == 0 ? "; no field, region, voidage or flux average was taken" : "");
  } else {
    std::snprintf(buf, sizeof buf,
                  "averaging window [%.1f, %.1f] s as requested; the bed surface stayed above inlet + margin "
                  "(%.3f m)",
                  w.start, w.end, level);
  }
  w.note = buf;
  return w;
}

DischargeRecorder::State DischargeRecorder::state() const {
  State s = s_;
  s.field = field_.sums();
  s.regions = regions_.sums();
  s.voidages = voids_.sums();
  s.flux_volume = flux_.volume();
  s.window_volume = window_.volume();
  return s;
}

void DischargeRecorder::set_state(State s) {
  field_.set_sums(std::move(s.field));
  regions_.set_sums(std::move(s.regions));
  voids_.set_sums(std::move(s.voidages));
  flux_.set_volume(std::move(s.flux_volume));
  window_.set_volume(std::move(s.window_volume));
  s_ = std::move(s);
}

}  // namespace hxdem
