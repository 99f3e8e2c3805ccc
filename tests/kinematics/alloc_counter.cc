// glibc lets the executable interpose malloc & co.; the originals are reachable as __libc_*.
#include "kinematics/alloc_counter.h"

#include <cstddef>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define BIGRASP_NO_MALLOC_COUNTER 1
#endif

#ifndef BIGRASP_NO_MALLOC_COUNTER
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
}

namespace {
thread_local bool g_counting = false;
thread_local size_t g_count = 0;
inline void Note() {
  if (g_counting) ++g_count;
}
}  // namespace

extern "C" {
void* malloc(size_t size) {
  Note();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  Note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  Note();
  return __libc_realloc(p, size);
}
}

#else
namespace {
thread_local bool g_counting = false;
thread_local size_t g_count = 0;
}  // namespace
#endif

namespace bigrasp::testing {
bool AllocationCountingAvailable() {
#ifdef BIGRASP_NO_MALLOC_COUNTER
  return false;
#else
  return true;
#endif
}
size_t AllocationCount() { return g_count; }
void StartCountingAllocations() {
  g_count = 0;
  g_counting = true;
}
void StopCountingAllocations() { g_counting = false; }
}  // namespace bigrasp::testing
