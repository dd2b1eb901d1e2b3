// Huge pages for the engine's big arrays (internal).
//
// A 312,000-sphere bed holds ~180 MB of particle and list arrays that every
// step streams through; on 4 KB pages that is ~45,000 pages, far more than
// the TLB covers, and each miss is a page walk. With 2 MB pages it is ~90.
// Linux gives an anonymous mapping transparent huge pages where the mapping
// is advised MADV_HUGEPAGE (THP mode "madvise", the common default) and a
// 2 MB-aligned 2 MB range of it is first touched; nothing is asked of the
// user (before this, only GLIBC_TUNABLES=glibc.malloc.hugetlb=1 did it:
// bench/README.md, "Transparent huge pages").
//
// Two ways in:
//  - HugeVector<T> (HugePageAllocator): the engine's own vectors. Storage of
//    at least kHugePageMinBytes is a 2 MB-aligned anonymous mapping advised
//    before the vector first touches it, so its pages are huge from the first
//    fault; smaller storage comes from operator new as with std::allocator.
//  - AdviseHugePages(std::vector<T>&): public std::vector storage (the
//    ParticleStore arrays, which callers fill themselves) is already touched
//    when the engine gets it: its 2 MB-aligned interior is advised and
//    collapsed into huge pages in place (MADV_COLLAPSE, Linux 6.1+; on older
//    kernels the advice alone lets khugepaged do it later).
// Pages change no value: results are bitwise the same with or without them.
// Elsewhere than Linux both are plain allocations and no-ops.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#include "hxdem/particles.h"

namespace hxdem::internal {

inline constexpr size_t kHugePageBytes = size_t{2} << 20;
// Below this an array gets ordinary pages: a 2 MB page for a small array
// would waste most of it, and the TLB holds a few MB of 4 KB pages anyway.
inline constexpr size_t kHugePageMinBytes = size_t{4} << 20;

// `bytes` (>= kHugePageMinBytes) of 2 MB-aligned storage, advised for huge
// pages and not yet touched. Throws std::bad_alloc when out of memory.
void* AllocateHugePageStorage(size_t bytes);
// Frees storage from AllocateHugePageStorage(bytes), the same `bytes`.
void FreeHugePageStorage(void* p, size_t bytes) noexcept;
// Advises the whole 2 MB pages inside [p, p + bytes) for huge pages and
// collapses them now; does nothing below kHugePageMinBytes. Best effort: a
// kernel without transparent huge pages leaves the pages as they were.
void AdviseHugePages(void* p, size_t bytes) noexcept;

template <typename T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT: rebinding, as std::allocator
  T* allocate(size_t n) {
    if (n > std::numeric_limits<size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
    if (n * sizeof(T) >= kHugePageMinBytes) return static_cast<T*>(AllocateHugePageStorage(n * sizeof(T)));
    return std::allocator<T>().allocate(n);
  }
  void deallocate(T* p, size_t n) noexcept {
    if (n * sizeof(T) >= kHugePageMinBytes) {
      FreeHugePageStorage(p, n * sizeof(T));
    } else {
      std::allocator<T>().deallocate(p, n);
    }
  }
  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;  // stateless: any instance frees what another allocated
  }
};

template <typename T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

template <typename T>
void AdviseHugePages(std::vector<T>& v) noexcept {
  AdviseHugePages(v.data(), v.capacity() * sizeof(T));
}

// Each array of `p`, after the engine takes it over (Prepare, RestoreState)
// or re-sorts it (ParticleStore::Permute allocates the arrays anew).
void AdviseHugePages(ParticleStore& p) noexcept;

}  // namespace hxdem::internal
