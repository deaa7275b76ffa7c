#pragma once

// Test-only: replaces every global operator new and delete of the executable with counting
// ones and defines support::heap_allocations() (declared in no_alloc_scope.hpp), and adds the
// counter's own self-check, the test CountingNew.TheCounterCounts, to the executable. Include
// it in exactly one translation unit of an executable (tests/realtime/*: one file each), built
// with EIGEN_RUNTIME_NO_MALLOC and linked with GoogleTest.

#include <support/no_alloc_scope.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace support::detail {
inline std::atomic<long> allocations{0};
}  // namespace support::detail

long support::heap_allocations() noexcept { return detail::allocations.load(); }

// GCC pairs the replaced operator delete's free() with the replaced operator new it cannot
// see through and warns of a mismatch that is not there: both sides use malloc and free.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t size) {
  support::detail::allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  support::detail::allocations.fetch_add(1);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return ::operator new(size, tag);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

// The counter itself: one explicit operator new inside a scope counts as exactly one (a
// counter stuck at 0 would let every zero-allocation check pass).
TEST(CountingNew, TheCounterCounts) {
  support::NoAllocScope scope;
  Eigen::internal::set_is_malloc_allowed(true);  // only operator new is under test here
  void* p = ::operator new(sizeof(int));         // an explicit call cannot be elided
  ::operator delete(p);
  EXPECT_EQ(scope.allocations(), 1);
}
