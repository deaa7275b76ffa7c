#pragma once

// Test-only helpers: matrix comparison, error-message matching, seeded data.

#include <duet/core/error.hpp>
#include <duet/core/random.hpp>
#include <duet/core/types.hpp>

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace support {

/// Passes when a and b have the same shape and |a − b| ≤ abs + rel·|b| everywhere.
inline ::testing::AssertionResult matrix_near(const duet::Matrix& a, const duet::Matrix& b,
                                              double rel, double abs) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "shapes differ: " << a.rows() << "×" << a.cols()
                                         << " vs " << b.rows() << "×" << b.cols();
  for (duet::Index j = 0; j < a.cols(); ++j)
    for (duet::Index i = 0; i < a.rows(); ++i) {
      const double bound = abs + rel * std::abs(b(i, j));
      if (!(std::abs(a(i, j) - b(i, j)) <= bound))
        return ::testing::AssertionFailure()
               << "entry (" << i << ", " << j << "): " << a(i, j) << " vs " << b(i, j)
               << " differs by " << std::abs(a(i, j) - b(i, j)) << " > " << bound;
    }
  return ::testing::AssertionSuccess();
}

/// Passes when `f` throws E (or a subclass) whose message contains every fragment.
template <class E = duet::InvalidArgument>
::testing::AssertionResult throws_with(const std::function<void()>& f,
                                       std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const E& e) {
    const std::string what = e.what();
    for (const std::string& fragment : fragments)
      if (what.find(fragment) == std::string::npos)
        return ::testing::AssertionFailure()
               << "message \"" << what << "\" lacks \"" << fragment << "\"";
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another type: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

/// A d×n matrix of standard normal draws from `seed`.
inline duet::Matrix normal(duet::Index d, duet::Index n, std::uint64_t seed) {
  duet::Rng rng(seed);
  duet::Matrix m(d, n);
  for (duet::Index i = 0; i < m.size(); ++i) m.data()[i] = duet::standard_normal(rng);
  return m;
}

/// A smooth d×n random trajectory: a leaky random walk, as a tracked body moves.
inline duet::Matrix trajectory(duet::Index d, duet::Index n, std::uint64_t seed,
                               double step = 0.05) {
  duet::Rng rng(seed);
  duet::Matrix m(d, n);
  duet::Vector x = duet::Vector::Zero(d), v = duet::Vector::Zero(d);
  for (duet::Index t = 0; t < n; ++t) {
    for (duet::Index i = 0; i < d; ++i) v[i] = 0.95 * v[i] + step * duet::standard_normal(rng);
    x = 0.995 * x + v;
    m.col(t) = x;
  }
  return m;
}

/// Seeds every randomised test runs with, printed on failure.
inline constexpr std::uint64_t seeds[] = {1, 2, 3, 17, 2024};

}  // namespace support

#define EXPECT_MATRIX_NEAR(a, b, rel, abs) EXPECT_TRUE(::support::matrix_near((a), (b), (rel), (abs)))
