#pragma once
// Allocations made by the calling thread through global operator new since it started
// (alloc_counter.cpp replaces operator new in the test binary).

#include <cstddef>

namespace signcom::test {
std::size_t thread_allocations();
}  // namespace signcom::test
