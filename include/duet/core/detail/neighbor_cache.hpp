#pragma once

/// @file
/// @brief Exact k-nearest-neighbour search warm-started from the previous query.

#include <duet/core/detail/kd_tree.hpp>

#include <cmath>
#include <limits>

namespace duet::detail {

/// Per-stream state of search_near(): a cached ball of candidates around an anchor query,
/// and the last result.
struct NeighborCache {
  Vector anchor;               ///< the query the candidates were found for
  Scalar radius = 0.0;         ///< every point outside the cache is at least this far from the anchor
  Index cached = 0;            ///< number of valid candidates (0 = empty)
  Eigen::VectorX<Index> ids;   ///< candidate indices, nearest to the anchor first
  Vector ids_squared;          ///< scratch: squared distances from a refresh
  Eigen::VectorX<Index> best;  ///< the k nearest of the last query, ascending
  Vector best_squared;         ///< their squared distances
  long refreshes = 0;          ///< number of tree searches so far (for tests and benchmarks)

  NeighborCache() = default;
  /// Sizes the cache for points of dimension `d`, `k` neighbours and `capacity` candidates.
  NeighborCache(Index d, Index k, Index capacity)
      : anchor(d), ids(capacity), ids_squared(capacity), best(k), best_squared(k) {}
  /// Forgets the anchor, so the next search goes to the tree.
  void clear() noexcept { cached = 0; }
};

/// Finds the `k` nearest indexed points to `query`, exactly, into `cache.best`.
///
/// Queries along a trajectory move little from one frame to the next. The cache holds the
/// C = `cache.ids.size()` nearest points to an earlier query a (the anchor); every other
/// point lies at least ρ from a. For a new query q with δ = |q − a|, any point outside the
/// cache is at least ρ − δ from q, so if the k-th nearest cached point is nearer than that,
/// the cached answer is the exact answer. Otherwise the tree is searched for the C nearest
/// to q, which becomes the new anchor. The result equals the tree's, up to the order of
/// points at exactly equal distance.
/// @tparam Dim the point dimension, or 0 to read it from the index
/// @rtsafe
template <int Dim = 0>
void search_near(const KnnIndex& index, const Scalar* query, Index k,
                 NeighborCache& cache) noexcept {
  const Index d = Dim > 0 ? Index{Dim} : index.dimension();
  const Scalar* points = index.points().data();
  const auto squared_distance = [&](const Scalar* a) noexcept {
    Scalar sum = 0.0;
    for (Index c = 0; c < d; ++c) sum += (a[c] - query[c]) * (a[c] - query[c]);
    return sum;
  };
  if (cache.cached > 0) {
    const Scalar shift = std::sqrt(squared_distance(cache.anchor.data()));
    Index count = 0;
    for (Index c = 0; c < cache.cached; ++c) {
      const Index i = cache.ids[c];
      count = insert_nearest(i, squared_distance(points + i * d), k, count, cache.best.data(),
                             cache.best_squared.data());
    }
    // A relative margin guards the bound against rounding in the square roots.
    if (std::sqrt(cache.best_squared[k - 1]) + shift < cache.radius * (1.0 - 1e-12)) return;
  }
  const Index capacity = std::min<Index>(cache.ids.size(), index.size());
  index.search(query, capacity, cache.ids.data(), cache.ids_squared.data());
  cache.anchor = Eigen::Map<const Vector>(query, d);
  cache.cached = capacity;
  cache.radius = capacity < index.size() ? std::sqrt(cache.ids_squared[capacity - 1])
                                         : std::numeric_limits<Scalar>::infinity();
  cache.best = cache.ids.head(k);
  cache.best_squared = cache.ids_squared.head(k);
  ++cache.refreshes;
}

}  // namespace duet::detail
