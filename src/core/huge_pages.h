// Transparent huge pages for large buffers that are written or looked up at random: the kernel
// (THP in "madvise" mode, Debian's default) backs advised memory with 2 MiB pages, which saves most
// TLB misses and, on virtual machines where a page fault is expensive, most of the faults of the
// first touch. Advice only: without THP nothing changes.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bigrasp {

/// Advises huge pages for the whole 2 MiB pages inside [data, data + bytes) (buffers of 8 MiB or
/// more). Call before the memory is first written.
inline void AdviseHugePages(const void* data, size_t bytes) {
  if (bytes < (size_t{8} << 20)) return;
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
}

/// An empty vector with capacity for n elements, advised for huge pages before first use.
template <typename T>
std::vector<T> HugePageVector(size_t n) {
  std::vector<T> v;
  v.reserve(n);
  AdviseHugePages(v.data(), n * sizeof(T));
  return v;
}

}  // namespace bigrasp
