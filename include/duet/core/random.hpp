#pragma once

/// @file
/// @brief Portable random draws: the same seed gives the same numbers with every standard library.

#include <duet/core/types.hpp>

#include <cmath>
#include <numbers>

namespace duet {

/// @brief A uniform draw from [0, 1) built from 53 random bits, identical on every platform.
/// @param rng the engine to draw from
/// @return a double in [0, 1)
inline double uniform01(Rng& rng) noexcept {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// @brief A standard normal draw by the Box–Muller transform.
///
/// Identical for the same seed on one libm; across platforms it may differ in the last bit,
/// because `log` and `cos` are not correctly rounded everywhere.
/// @param rng the engine to draw from
/// @return a draw from N(0, 1)
inline double standard_normal(Rng& rng) noexcept {
  const double u1 = 1.0 - uniform01(rng);  // in (0, 1]
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace duet
