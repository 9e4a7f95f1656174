#pragma once
// Counts every heap allocation of the process: allocation_counter.cpp interposes the C allocator, which
// Eigen and libstdc++'s operator new both call. Only this test binary links it (tests/allocation/).

namespace mapg_test {

/// Allocations (malloc, calloc, realloc) since the process started.
[[nodiscard]] long allocations() noexcept;

}  // namespace mapg_test
