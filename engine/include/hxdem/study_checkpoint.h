// Checkpointed studies: the complete state of a RunStudy between two chunks
// of time steps, as plain data, and the RunStudy that takes and resumes
// from such checkpoints.
//
// Restoring a checkpoint continues the run bitwise identically: the
// simulation state rebuilds its neighbour lists from the positions of the
// last build (Simulation::RestoreState), so the pair order and every force
// sum are those of the uninterrupted run, and the discharge recorder and
// the phase counters carry on from their saved values. A checkpoint may be
// taken after any chunk of steps, not only at a list rebuild.
//
// Serialising a checkpoint (to a file) is the caller's: the engine does no
// I/O (server/runner/checkpoint_file.h writes and reads them).
#pragma once

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "hxdem/discharge_recorder.h"
#include "hxdem/simulation.h"
#include "hxdem/study.h"
#include "hxdem/walls.h"

namespace hxdem {

struct StudyCheckpoint {
  // The phase the run was in: kFilling (the lattice fill is done, or a pour
  // is between two chunks of steps: its batches so far are the particles,
  // the next batch follows at the next multiple of its period in steps),
  // kSettling or kDischarging.
  Phase phase = Phase::kFilling;
  SimulationState sim;      // particles (tags included), list reference state, contacts, time, steps, RNG
  std::vector<Wall> walls;  // as the fill built them (their extent depends on the fill)
  double settle_time = 0.0;      // simulated time so far, a pour included [s]
  double fill_time = 0.0;        // simulated time when the pour ended and settling began (lattice: 0) [s]
  int64_t settle_steps = 0;      // steps when settling ended (kDischarging)
  int64_t settle_interval_steps = 0;  // steps into the current settle check interval
  double discharge_t0 = 0.0;     // simulation time when the discharge began [s]
  TracerLayer tracers;           // kDischarging: the tagged layer
  DischargeRecorder::State recorder;  // kDischarging: everything measured so far
  // Progress (not results): the largest fraction reported and the
  // discharge-end estimate's samples (DischargeEnd::samples()).
  double fraction = 0.0;
  std::vector<std::pair<double, int64_t>> end_samples;
  double wall_seconds = 0.0;  // wall time the study has run, over every attempt up to this point [s]
};

struct StudyCheckpointing {
  // Polled after the fill and after every chunk of steps (about every 10
  // steps) with the total step count; true: take a checkpoint now. Empty:
  // never.
  std::function<bool(int64_t step)> due;
  // Receives each checkpoint, on the study's thread (the run waits).
  std::function<void(const StudyCheckpoint&)> save;
  // Resume from this checkpoint instead of starting from the fill.
  // REQUIRES: taken by a run of the same StudyConfig (thread count aside:
  // results do not depend on it) and the same engine build; the caller
  // checks, e.g. by the case's hash and EngineVersion().
  const StudyCheckpoint* resume = nullptr;
};

// RunStudy (hxdem/study.h) with checkpoints. Errors as RunStudy, plus
// kInvalidArgument if `checkpoints.resume` does not fit the configuration
// (wall or particle counts).
Result<StudyResult> RunStudy(const StudyConfig& config, const ProgressObserver& observer,
                             const std::atomic<bool>* stop, const StudyCheckpointing& checkpoints);

}  // namespace hxdem
