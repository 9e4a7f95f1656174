// The allocation counter of tests/allocation: glibc lets an executable interpose malloc, calloc and realloc and
// forward to its own entry points. Eigen allocates with std::malloc and libstdc++'s operator new calls malloc,
// so counting the C allocator counts both. A binary of its own, because a sanitizer's runtime interposes the
// same functions (and an allocator's counters prove nothing under it).

#include "allocation_counter.hpp"

#include <atomic>
#include <cstddef>

namespace {
std::atomic<long> count{0};
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t size) {
  count.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t items, std::size_t size) {
  count.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(items, size);
}
void* realloc(void* pointer, std::size_t size) {
  count.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(pointer, size);
}
}

long mapg_test::allocations() noexcept { return count.load(std::memory_order_relaxed); }
