// Counts heap allocations (malloc / calloc / realloc, which also serve operator new and Eigen) in
// this test binary, so tests can prove that hot functions do not allocate.
#pragma once

#include <cstddef>

namespace bigrasp::testing {

/// False in sanitizer builds (ASan / TSan own malloc; the counter is compiled out there).
bool AllocationCountingAvailable();
/// Number of allocations made by this thread while counting was enabled.
size_t AllocationCount();
void StartCountingAllocations();
void StopCountingAllocations();

}  // namespace bigrasp::testing
