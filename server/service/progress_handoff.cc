#include "server/service/progress_handoff.h"

namespace hxdem::server {

ProgressHandOff::~ProgressHandOff() {
  for (auto& slot : phase_start_) delete slot.exchange(nullptr);
  delete progress_.exchange(nullptr);
  delete checkpoint_.exchange(nullptr);
}

void ProgressHandOff::Bump() {
  offers_.fetch_add(1, std::memory_order_release);
  offers_.notify_one();
}

void ProgressHandOff::Offer(const v1::Progress& progress) {
  // The copies are made before the exchanges: the slots only ever swap pointers.
  const int phase = progress.phase();
  if (phase != last_phase_ && phase >= 0 && phase < kPhases) {
    delete phase_start_[phase].exchange(new v1::Progress(progress), std::memory_order_acq_rel);
  }
  last_phase_ = phase;
  delete progress_.exchange(new v1::Progress(progress), std::memory_order_acq_rel);
  Bump();
}

void ProgressHandOff::OfferCheckpoint(const std::string& path) {
  const uint32_t recorded = checkpoints_recorded_.load(std::memory_order_acquire);
  delete checkpoint_.exchange(new std::string(path), std::memory_order_acq_rel);
  Bump();
  // Sleeps until CheckpointRecorded() moves the count past `recorded`.
  while (checkpoints_recorded_.load(std::memory_order_acquire) == recorded) {
    checkpoints_recorded_.wait(recorded, std::memory_order_acquire);
  }
}

void ProgressHandOff::Close() {
  closed_.store(true, std::memory_order_release);
  Bump();
}

ProgressHandOff::Taken ProgressHandOff::Wait() {
  for (;;) {
    const uint32_t seen = offers_.load(std::memory_order_acquire);
    // closed_ first: everything offered before Close() is in the slots by
    // the time closed_ reads true, so this take is the last one.
    const bool closed = closed_.load(std::memory_order_acquire);
    Taken taken;
    // The phase starts before the newest: each was offered before it.
    for (auto& slot : phase_start_) {
      if (v1::Progress* p = slot.exchange(nullptr, std::memory_order_acq_rel)) taken.phase_starts.emplace_back(p);
    }
    taken.progress.reset(progress_.exchange(nullptr, std::memory_order_acq_rel));
    taken.checkpoint.reset(checkpoint_.exchange(nullptr, std::memory_order_acq_rel));
    taken.closed = closed;
    if (!taken.phase_starts.empty() || taken.progress || taken.checkpoint || taken.closed) return taken;
    offers_.wait(seen, std::memory_order_acquire);  // returns at once if an offer came since `seen`
  }
}

void ProgressHandOff::CheckpointRecorded() {
  checkpoints_recorded_.fetch_add(1, std::memory_order_release);
  checkpoints_recorded_.notify_all();
}

}  // namespace hxdem::server
