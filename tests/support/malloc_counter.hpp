// SPDX-License-Identifier: MIT
// Counting replacements of malloc/calloc/realloc for the no-allocation tests. Eigen and
// operator new both end in malloc, so every heap allocation passes here. Include this in
// exactly ONE translation unit of a test program that is its own binary: it defines the C
// allocator symbols for the whole program.
#pragma once

#include <atomic>
#include <cstddef>

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
}

namespace curio::testing {

inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_allocations{0};

inline void count_allocation() {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
}

/// Counts allocations made while alive (on any thread, so keep the window tight).
class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations = 0;
    g_counting = true;
  }
  ~AllocationCounter() { g_counting = false; }
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  long count() const { return g_allocations.load(); }
};

}  // namespace curio::testing

extern "C" {
void* malloc(size_t size) {
  curio::testing::count_allocation();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  curio::testing::count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  curio::testing::count_allocation();
  return __libc_realloc(p, size);
}
}
