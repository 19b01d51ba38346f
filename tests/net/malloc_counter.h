// Counts heap allocations (malloc, calloc, realloc, the aligned variants and so operator new) made
// while counting is on, by any thread. Link malloc_counter.cc into a test or benchmark binary: it
// replaces glibc's allocator entry points with counting wrappers around glibc's own.
#pragma once

#include <cstdint>

namespace mimic::testing {

void StartCountingAllocations();
// Allocations since StartCountingAllocations(); stops counting.
uint64_t StopCountingAllocations();

}  // namespace mimic::testing
