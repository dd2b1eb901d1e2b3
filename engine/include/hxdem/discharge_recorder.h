// The discharge recorder: everything the study measures while the baffle
// moves, in one place. It owns the tracers' exit times, the solids flux
// through the planes, the time-averaged fields and areas, the tracer-layer
// snapshots and the tracked trajectories, and turns them into the result
// tables at the end (Summarise). Snapshots hold every particle (bulk and
// tracers); the flux is also kept per sample window over the whole discharge.
//
// Its whole state is plain data (State: vectors and numbers, no pointers),
// read with state() and put back with set_state(), so that a checkpoint can
// save a discharge half-way and resume it with bitwise the same results.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "hxdem/analysis.h"
#include "hxdem/particles.h"
#include "hxdem/study.h"

namespace hxdem {

// The tracer layer picked at the start of discharge (TagTracers).
struct TracerLayer {
  std::vector<int64_t> ids;      // tracer particle ids, ascending
  std::vector<double> x0;        // their x at the start of discharge [m]
  std::vector<int64_t> tracked;  // ids whose trajectories are recorded
};

class DischargeRecorder {
 public:
  // Everything recorded so far, plain data. Per-particle vectors are by id.
  struct State {
    std::vector<double> exit_time;  // per tracer, physical [s]; NaN until it leaves
    int64_t tracers_out = 0;
    std::vector<double> z_prev;        // per particle, z at the previous observation [m]
    double t_prev = 0.0;               // simulated time since discharge began, previous observation [s]
    double physical = 0.0;             // physical time of the last observation [s]
    double next_sample = 0.0;          // simulated time of the next field / trajectory sample [s]
    double flux_time = 0.0;            // physical time the flux was counted over [s]
    size_t next_pattern = 0;           // index into the pattern times
    // Solid fraction of the solids that left through the outlet while the
    // flux was counted, taken when the window closed; NaN until then.
    double discharged_solid_fraction = std::numeric_limits<double>::quiet_NaN();
    std::vector<PatternSnapshot> patterns;
    std::vector<Trajectory> trajectories;
    FieldAccumulator::Sums field;
    AreaAccumulator::Sums regions, voidages;
    std::vector<double> flux_volume;  // per plane [m^3]
    FluxSeries flux_series;           // the flux in every sample window so far
    double t_window = 0.0;            // simulated time the current window began [s]
    std::vector<double> window_volume;  // per plane, crossed in the current window [m^3]
    // The bed surface at every field sample (physical time [s], height [m]),
    // and the physical time of the first sample at which it lay below the
    // inlet + margin (NaN while the exchanger is full): the averaging window
    // ends there.
    std::vector<double> surface_time, surface_z;
    double emptied_at = std::numeric_limits<double>::quiet_NaN();
  };

  // `p` is the settled bed with `index_of[id]` its index; `layer` the tracers.
  // `t_ref_physical` is the reference discharge time H / v_b [s] that the
  // averaging window and the default pattern times are fractions of.
  DischargeRecorder(const StudyConfig& c, TracerLayer layer, const ParticleStore& p,
                    const std::vector<int32_t>& index_of, double t_ref_physical, int threads);

  // One observation, `t` simulated seconds after discharge began (called
  // every few steps): tracers crossing z = 0 get their exit time
  // (interpolated between observations) and kTagLeft; flux is counted inside
  // the averaging window; pattern snapshots fall due; every sample interval
  // the trajectories grow and, inside the window, the fields and areas are
  // sampled. The averaging window ends at the first sample at which the bed
  // surface lies below the inlet + surface_margin (AveragingWindow).
  // `baffle_z` is the baffle's height now [m].
  void Observe(ParticleStore& p, const std::vector<int32_t>& index_of, double t, double baffle_z);

  // After the last observation: the final snapshot if one is still due.
  void Finish(const ParticleStore& p, const std::vector<int32_t>& index_of);

  // Fills the recorded tables of `out`: tracer counts and residence times, RT
  // profile, field, regions, voidages, flux checks, patterns, trajectories.
  void Summarise(StudyResult* out) const;

  int64_t tracers_total() const { return static_cast<int64_t>(layer_.ids.size()); }
  int64_t tracers_out() const { return s_.tracers_out; }
  double physical_time() const { return s_.physical; }
  const TracerLayer& layer() const { return layer_; }

  State state() const;
  // REQUIRES: `s` came from state() of a recorder built with the same config,
  // tracer layer and bed.
  void set_state(State s);

 private:
  void RecordPattern(const ParticleStore& p, const std::vector<int32_t>& index_of);
  AveragingWindow Window() const;  // the window used so far, and why it ends where it does
  // Solid fraction of the slab that holds the solids that crossed the outlet
  // during the counted flux time, the last of them `since` [s physical] ago
  // (above the baffle at `baffle_z`).
  double DischargedSolidFraction(const ParticleStore& p, double since, double baffle_z) const;

  const StudyConfig& c_;
  const TracerLayer layer_;
  const double k_;                     // time scale K
  const double d_;                     // largest diameter [m]
  const double sample_dt_;             // simulated [s]
  const double avg_t0_, avg_t1_;       // averaging window, physical [s]
  std::vector<double> pattern_times_;  // physical [s], sorted
  std::vector<double> volume_;         // per particle (by id) [m^3]
  std::vector<double> z_now_;          // scratch, by id
  FieldAccumulator field_;
  AreaAccumulator regions_, voids_;
  FluxCounter flux_;
  FluxCounter window_;  // crossings since the last sample, for the flux over time
  State s_;  // field, regions, voidages and flux_volume live in the accumulators
};

}  // namespace hxdem
