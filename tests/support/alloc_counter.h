#pragma once
// Allocation counting for tests that prove "no allocation per frame". The counts are kept by a
// replacement of every global operator new in tests/support/alloc_counter.cpp; only a test program
// that lists that file among its SOURCES gets the replacement (and may call these functions).

#include <cstddef>

namespace signcom::test {

// Allocations made by the calling thread through global operator new since the thread started.
std::size_t thread_allocations();

// Allocations made by all threads of the program through global operator new since it started.
std::size_t total_allocations();

// Records both counts when constructed; the accessors return how many allocations were made since
// then (by the constructing thread, or by the whole program). Use it on one thread only.
class AllocationScope {
 public:
  AllocationScope() : thread_start_(thread_allocations()), total_start_(total_allocations()) {}

  // Allocations made by the calling thread since construction (call it on the constructing thread).
  std::size_t thread_count() const { return thread_allocations() - thread_start_; }
  // Allocations made by every thread since construction.
  std::size_t total_count() const { return total_allocations() - total_start_; }

 private:
  std::size_t thread_start_;
  std::size_t total_start_;
};

}  // namespace signcom::test
