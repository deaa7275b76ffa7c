#pragma once

/// @file
/// @brief Synthetic manifolds with known coordinates: swiss roll, S-curve, fishbowl
/// (thesis figure 3.1).

#include <duet/core/error.hpp>
#include <duet/core/random.hpp>
#include <duet/core/types.hpp>

#include <cmath>
#include <numbers>

namespace duet {

/// @defgroup data Synthetic data
/// @brief Seeded test manifolds and demonstration scenarios.

/// @brief Points on a 2-D manifold in 3-D, with their true 2-D coordinates.
/// @ingroup data
struct ManifoldSample {
  Matrix points;       ///< 3×N points
  Matrix coordinates;  ///< 2×N true intrinsic coordinates
};

/// @brief Settings of the manifold generators; all fields have valid defaults.
/// @ingroup data
struct ManifoldParams {
  Index points = 1000;      ///< number of points N ≥ 1
  double noise = 0.0;       ///< standard deviation of Gaussian noise added to every coordinate
  std::uint64_t seed = 1;   ///< seed of the generator
};

namespace detail {
inline void require_manifold(const ManifoldParams& p, const char* where) {
  require(p.points >= 1, where, "ManifoldParams::points is ", p.points, " (expected >= 1)");
  require(std::isfinite(p.noise) && p.noise >= 0.0, where, "ManifoldParams::noise is ", p.noise,
          " (expected a finite value >= 0)");
}
inline void add_noise(Matrix& points, double noise, Rng& rng) {
  if (noise == 0.0) return;
  for (Index i = 0; i < points.size(); ++i) points.data()[i] += noise * standard_normal(rng);
}
}  // namespace detail

/// @brief The swiss roll as scikit-learn draws it: t = 1.5π(1 + 2u), height h = 21v,
/// point (t·cos t, h, t·sin t); coordinates (t, h).
/// @param params size, noise and seed
/// @return the points and their true coordinates
/// @throws duet::InvalidArgument for bad params
/// @ingroup data
inline ManifoldSample swiss_roll(const ManifoldParams& params = {}) {
  detail::require_manifold(params, "swiss_roll");
  Rng rng(params.seed);
  ManifoldSample s{Matrix(3, params.points), Matrix(2, params.points)};
  for (Index i = 0; i < params.points; ++i) {
    const double t = 1.5 * std::numbers::pi * (1.0 + 2.0 * uniform01(rng));
    const double h = 21.0 * uniform01(rng);
    s.points.col(i) << t * std::cos(t), h, t * std::sin(t);
    s.coordinates.col(i) << t, h;
  }
  detail::add_noise(s.points, params.noise, rng);
  return s;
}

/// @brief The S-curve as scikit-learn draws it: t = 3π(u − 0.5), height h = 2v,
/// point (sin t, h, sign(t)(cos t − 1)); coordinates (t, h).
/// @param params size, noise and seed
/// @return the points and their true coordinates
/// @throws duet::InvalidArgument for bad params
/// @ingroup data
inline ManifoldSample s_curve(const ManifoldParams& params = {}) {
  detail::require_manifold(params, "s_curve");
  Rng rng(params.seed);
  ManifoldSample s{Matrix(3, params.points), Matrix(2, params.points)};
  for (Index i = 0; i < params.points; ++i) {
    const double t = 3.0 * std::numbers::pi * (uniform01(rng) - 0.5);
    const double h = 2.0 * uniform01(rng);
    const double sign = t < 0.0 ? -1.0 : 1.0;
    s.points.col(i) << std::sin(t), h, sign * (std::cos(t) - 1.0);
    s.coordinates.col(i) << t, h;
  }
  detail::add_noise(s.points, params.noise, rng);
  return s;
}

/// @brief A fishbowl: the unit sphere without a cap around its top, sampled uniformly by
/// area below the height z = 0.8. Coordinates are the polar angle θ (from the bottom, so
/// the geodesic distance to the bottom pole) and the azimuth φ.
/// @param params size, noise and seed
/// @return the points and their true coordinates (θ, φ)
/// @throws duet::InvalidArgument for bad params
/// @ingroup data
inline ManifoldSample fishbowl(const ManifoldParams& params = {}) {
  detail::require_manifold(params, "fishbowl");
  Rng rng(params.seed);
  ManifoldSample s{Matrix(3, params.points), Matrix(2, params.points)};
  constexpr double top = 0.8;
  for (Index i = 0; i < params.points; ++i) {
    const double z = -1.0 + (1.0 + top) * uniform01(rng);  // uniform in z = uniform by area
    const double phi = 2.0 * std::numbers::pi * uniform01(rng);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    s.points.col(i) << r * std::cos(phi), r * std::sin(phi), z;
    s.coordinates.col(i) << std::acos(-z), phi;
  }
  detail::add_noise(s.points, params.noise, rng);
  return s;
}

}  // namespace duet
