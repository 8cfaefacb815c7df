// LargeArray<T>: a std::vector whose big buffers are mapped from the kernel
// directly, for the fact store's tables and the rule engine's static indexes.
//
// Contract:
//  - Buffers under 2 MiB come from operator new, as in any vector.
//  - Buffers of 2 MiB and more are their own 2 MiB-aligned anonymous
//    mapping (mmap), rounded up to whole 2 MiB pages and marked for
//    transparent huge pages (MADV_HUGEPAGE, a hint the kernel may ignore):
//    tables of a few megabytes are probed at random, and with 4 KiB pages
//    nearly every probe would also miss the TLB.
//  - Deallocating such a buffer unmaps it, so its memory goes back to the
//    system at once. Through malloc (aligned_alloc) it came from the heap,
//    where a freed buffer below a live one stays resident: each doubling of
//    a growing table then left the old buffer in the peak RSS, by an amount
//    that depended on what the rest of the process had allocated before
//    (docs/benchmarks.md, "bytes per derived tuple").
//  - Throws std::bad_alloc when the system refuses the memory.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <vector>

namespace semloc::kb {

inline constexpr size_t kHugePage = size_t{2} << 20;

// A 2 MiB-aligned mapping of `bytes` rounded up to 2 MiB; FreeHugeAligned
// takes the same `bytes`.
inline void* MapHugeAligned(size_t bytes) {
  const size_t rounded = (bytes + kHugePage - 1) & ~(kHugePage - 1);
  // Map one huge page more and cut the unaligned head and tail off.
  const size_t span = rounded + kHugePage;
  void* raw = mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<uintptr_t>(raw);
  const uintptr_t aligned = (start + kHugePage - 1) & ~(uintptr_t{kHugePage} - 1);
  if (aligned > start) munmap(raw, aligned - start);
  const uintptr_t tail = aligned + rounded, end = start + span;
  if (end > tail) munmap(reinterpret_cast<void*>(tail), end - tail);
#ifdef MADV_HUGEPAGE
  madvise(reinterpret_cast<void*>(aligned), rounded, MADV_HUGEPAGE);
#endif
  return reinterpret_cast<void*>(aligned);
}

inline void FreeHugeAligned(void* p, size_t bytes) {
  munmap(p, (bytes + kHugePage - 1) & ~(kHugePage - 1));
}

template <typename T>
struct LargeArrayAllocator {
  using value_type = T;
  LargeArrayAllocator() = default;
  template <typename U>
  LargeArrayAllocator(const LargeArrayAllocator<U>&) {}  // NOLINT: allocators convert implicitly
  T* allocate(size_t n) {
    if (n > SIZE_MAX / sizeof(T)) throw std::bad_alloc();
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return std::allocator<T>().allocate(n);
    return static_cast<T*>(MapHugeAligned(bytes));
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kHugePage) {
      std::allocator<T>().deallocate(p, n);
    } else {
      FreeHugeAligned(p, n * sizeof(T));
    }
  }
  friend bool operator==(const LargeArrayAllocator&, const LargeArrayAllocator&) { return true; }
};

template <typename T>
using LargeArray = std::vector<T, LargeArrayAllocator<T>>;

}  // namespace semloc::kb
