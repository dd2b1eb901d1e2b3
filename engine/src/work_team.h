// Synchronisation for the step loop on a shared machine (internal).
//
// Design note. The step runs inside one OpenMP parallel region per Step()
// call (see simulation.cc), with two synchronisation points per step. Two
// things decide whether two threads beat one on a machine whose cores are
// also taken by other processes:
//  1. Waiting must not burn the core. OpenMP's barrier spins (libgomp: up to
//     GOMP_SPINCOUNT iterations) before it sleeps; a spinning thread takes the
//     time slice the thread it waits for needs. TeamBarrier spins only briefly
//     (kSpin pause instructions, a few microseconds: the normal imbalance of a
//     phase on an idle machine) and then sleeps in the kernel (std::atomic
//     wait: a futex on Linux) until the last thread wakes it.
//  2. Work must follow the running threads. If another process preempts one
//     thread for a time slice (milliseconds, longer than a whole step), a
//     static half-and-half split makes the other thread wait for it. Phases
//     are split into blocks; each thread takes its own contiguous share first
//     (cache locality, as a static schedule) and then steals the blocks other
//     threads have not started. A preempted thread delays the phase by at most
//     one block.
// Neither changes results: every block computes the same values whichever
// thread runs it, and every sum over blocks is done in a fixed order (or is a
// max), so results stay bitwise identical for any thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace hxdem::internal {

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Barrier for a fixed team of `threads`. Wait(last) runs `last()` on the
// thread that arrives last, before any thread leaves: the serial section of
// a synchronisation point (reductions, moving walls, deciding a rebuild).
// REQUIRES: every team member calls Wait the same number of times.
class TeamBarrier {
 public:
  explicit TeamBarrier(int threads) : threads_(threads) {}
  // REQUIRES: no thread is waiting.
  void SetThreads(int threads) { threads_ = threads; }

  template <typename F>
  void Wait(F&& last) {
    const uint32_t gen = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == threads_ - 1) {
      last();
      arrived_.store(0, std::memory_order_relaxed);
      generation_.store(gen + 1, std::memory_order_release);
      generation_.notify_all();
      return;
    }
    for (int i = 0; i < kSpin; ++i) {
      if (generation_.load(std::memory_order_acquire) != gen) return;
      CpuRelax();
    }
    while (generation_.load(std::memory_order_acquire) == gen) generation_.wait(gen, std::memory_order_acquire);
  }
  void Wait() {
    Wait([] {});
  }

 private:
  // ~2,000 pause instructions: a few microseconds on current x86 cores.
  static constexpr int kSpin = 2000;
  int threads_;
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<uint32_t> generation_{0};
};

// Blocks [0, blocks) of one phase, shared by a team: thread t owns the
// contiguous share [blocks * t / T, blocks * (t + 1) / T), takes its blocks in
// order, then steals the untaken blocks of the others. Reset() between phases
// (inside a barrier's serial section).
class BlockQueue {
 public:
  explicit BlockQueue(int threads) : slots_(new Slot[std::max(1, threads)]), threads_(std::max(1, threads)) {}

  void Reset(int64_t blocks) {
    for (int t = 0; t < threads_; ++t) {
      slots_[t].next.store(blocks * t / threads_, std::memory_order_relaxed);
      slots_[t].end = blocks * (t + 1) / threads_;
    }
  }

  // Calls body(block) for each block this thread gets.
  template <typename F>
  void Run(int thread, F&& body) {
    for (int k = 0; k < threads_; ++k) {
      Slot& s = slots_[(thread + k) % threads_];
      for (;;) {
        const int64_t b = s.next.fetch_add(1, std::memory_order_relaxed);
        if (b >= s.end) break;
        body(b);
      }
    }
  }

 private:
  struct alignas(64) Slot {
    std::atomic<int64_t> next{0};
    int64_t end = 0;
  };
  std::unique_ptr<Slot[]> slots_;
  const int threads_;
};

}  // namespace hxdem::internal
