// ProgressHandOff: a running job's reports, from its engine thread to its
// worker thread, without the engine thread ever taking a lock.
//
// The engine thread of a job runs at a lower CPU priority than the server's
// other threads (JobManagerOptions::job_nice), so it may be kept off a core
// for a long time on a loaded machine. Whatever lock it held meanwhile would
// stall every thread waiting for it: the job channel's (GetJob, the watchers'
// fan-out) or the store's (every Submit). So it holds none. It only swaps its
// latest Progress into a slot (an atomic pointer exchange, the previous
// unread one dropped; the first report of each phase is kept in a slot of its
// own, so a phase shorter than the worker's wake-up still reaches the
// watchers) and bumps a counter the worker thread waits on (a futex); the worker, at the server's priority, fans the report out to the
// watchers and saves it to the store. A checkpoint is handed over the same
// way, and the engine thread then waits (sleeping, holding nothing) until
// the worker has recorded it, so a checkpoint on disk is in the store before
// the run goes on, as when the engine thread wrote it itself.
//
// One producer (the engine thread) and one consumer (the worker). Close()
// is the producer's last call; Wait() returns `closed` only after everything
// offered before it has been returned.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hxdem/v1/service.pb.h"

namespace hxdem::server {

class ProgressHandOff {
 public:
  ProgressHandOff() = default;
  ~ProgressHandOff();
  ProgressHandOff(const ProgressHandOff&) = delete;
  ProgressHandOff& operator=(const ProgressHandOff&) = delete;

  // ---- producer (the engine thread); lock-free.
  // Replaces the report the consumer has not taken yet, if any.
  void Offer(const v1::Progress& progress);
  // Hands over a checkpoint path and returns once the consumer has called
  // CheckpointRecorded() for it.
  void OfferCheckpoint(const std::string& path);
  // Nothing more will be offered.
  void Close();

  // ---- consumer (the worker thread).
  struct Taken {
    // The first report of each phase entered since the last take, in phase
    // order (publish these first), then the newest report, if one came.
    std::vector<std::unique_ptr<v1::Progress>> phase_starts;
    std::unique_ptr<v1::Progress> progress;
    std::unique_ptr<std::string> checkpoint;  // a checkpoint to record, if one came
    bool closed = false;  // the producer is done, and this is the last of it
  };
  // Blocks until something was offered or the producer closed, then takes it.
  Taken Wait();
  // The checkpoint Wait() returned is recorded: OfferCheckpoint returns.
  void CheckpointRecorded();

 private:
  void Bump();

  std::atomic<v1::Progress*> progress_{nullptr};
  // The first report of a phase, by v1::Phase number (producer: exchange in;
  // consumer: exchange out). Out-of-range phases are not kept here.
  static constexpr int kPhases = 8;
  std::array<std::atomic<v1::Progress*>, kPhases> phase_start_{};
  int last_phase_ = -1;  // the phase of the last Offer (producer only)
  std::atomic<std::string*> checkpoint_{nullptr};
  std::atomic<bool> closed_{false};
  // Bumped after every offer: Wait() sleeps on it (std::atomic::wait, a
  // futex on Linux; notify takes no lock).
  std::atomic<uint32_t> offers_{0};
  std::atomic<uint32_t> checkpoints_recorded_{0};
};

}  // namespace hxdem::server
