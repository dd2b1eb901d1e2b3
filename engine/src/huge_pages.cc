#include "engine/src/huge_pages.h"

#include <cstdint>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#ifndef MADV_COLLAPSE
#define MADV_COLLAPSE 25  // Linux 6.1 (uapi/asm-generic/mman-common.h); older kernels answer EINVAL
#endif
#endif

namespace hxdem::internal {

namespace {

constexpr uintptr_t RoundUp(uintptr_t x) { return (x + kHugePageBytes - 1) & ~uintptr_t(kHugePageBytes - 1); }
constexpr uintptr_t RoundDown(uintptr_t x) { return x & ~uintptr_t(kHugePageBytes - 1); }

}  // namespace

#if defined(__linux__)

// An anonymous private mapping (memory, no file) one huge page longer than
// needed, trimmed to the 2 MB-aligned part, advised before anything touches
// it. Its pages are zero; the vector's value-initialisation writes them.
void* AllocateHugePageStorage(size_t bytes) {
  const size_t len = RoundUp(bytes);
  void* raw = mmap(nullptr, len + kHugePageBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const uintptr_t begin = reinterpret_cast<uintptr_t>(raw);
  const uintptr_t aligned = RoundUp(begin);
  if (aligned > begin) munmap(raw, aligned - begin);
  const uintptr_t end = begin + len + kHugePageBytes;
  if (end > aligned + len) munmap(reinterpret_cast<void*>(aligned + len), end - (aligned + len));
  void* p = reinterpret_cast<void*>(aligned);
  madvise(p, len, MADV_HUGEPAGE);  // fails (and is harmless) where THP is off or absent
  return p;
}

void FreeHugePageStorage(void* p, size_t bytes) noexcept { munmap(p, RoundUp(bytes)); }

void AdviseHugePages(void* p, size_t bytes) noexcept {
  if (p == nullptr || bytes < kHugePageMinBytes) return;
  const uintptr_t begin = RoundUp(reinterpret_cast<uintptr_t>(p));
  const uintptr_t end = RoundDown(reinterpret_cast<uintptr_t>(p) + bytes);
  if (end <= begin) return;
  void* const q = reinterpret_cast<void*>(begin);
  if (madvise(q, end - begin, MADV_HUGEPAGE) != 0) return;
  madvise(q, end - begin, MADV_COLLAPSE);  // ranges already huge are left as they are
}

#else

void* AllocateHugePageStorage(size_t bytes) { return ::operator new(bytes, std::align_val_t(kHugePageBytes)); }

void FreeHugePageStorage(void* p, size_t /*bytes*/) noexcept { ::operator delete(p, std::align_val_t(kHugePageBytes)); }

void AdviseHugePages(void* /*p*/, size_t /*bytes*/) noexcept {}

#endif

void AdviseHugePages(ParticleStore& p) noexcept {
  AdviseHugePages(p.x);
  AdviseHugePages(p.v);
  AdviseHugePages(p.w);
  AdviseHugePages(p.f);
  AdviseHugePages(p.t);
  AdviseHugePages(p.radius);
  AdviseHugePages(p.inv_mass);
  AdviseHugePages(p.inv_inertia);
  AdviseHugePages(p.id);
  AdviseHugePages(p.material);
  AdviseHugePages(p.tags);
}

}  // namespace hxdem::internal
