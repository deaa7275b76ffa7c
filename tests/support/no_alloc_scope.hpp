#pragma once

// Test-only: counts every global operator new of the executable that includes
// counting_new.hpp, and forbids Eigen's own mallocs while a NoAllocScope lives.

#include <Eigen/Core>

#include <atomic>

namespace support {

/// Number of global operator new calls so far (defined in counting_new.hpp).
long heap_allocations() noexcept;

/// Counts the allocations made while it lives; Eigen asserts on any malloc meanwhile
/// (the executable defines EIGEN_RUNTIME_NO_MALLOC).
class NoAllocScope {
 public:
  NoAllocScope() : start_(heap_allocations()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoAllocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  NoAllocScope(const NoAllocScope&) = delete;
  NoAllocScope& operator=(const NoAllocScope&) = delete;
  [[nodiscard]] long allocations() const noexcept { return heap_allocations() - start_; }

 private:
  long start_;
};

}  // namespace support
