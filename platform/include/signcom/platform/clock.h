#pragma once
// The one time base of the project: CLOCK_MONOTONIC in nanoseconds. Socket receipt, frame sampling,
// swap and page-flip events, GPIO edges and V4L2 buffers are all expressed on it.

#include <cstdint>

namespace signcom::platform {

std::int64_t monotonic_ns();

}  // namespace signcom::platform
