#include <duet/core/detail/kd_tree.hpp>
#include <duet/core/detail/neighbor_cache.hpp>

#include <support/support.hpp>

#include <algorithm>
#include <numeric>
#include <vector>

namespace kd_tree_test {
namespace {

// Brute-force oracle: squared distances of the k nearest, ascending.
std::vector<double> oracle(const duet::Matrix& points, const duet::Vector& q, duet::Index k) {
  std::vector<double> d(static_cast<std::size_t>(points.cols()));
  for (duet::Index i = 0; i < points.cols(); ++i)
    d[static_cast<std::size_t>(i)] = (points.col(i) - q).squaredNorm();
  std::sort(d.begin(), d.end());
  d.resize(static_cast<std::size_t>(k));
  return d;
}

class KnnIndexTest : public ::testing::TestWithParam<int> {};

TEST_P(KnnIndexTest, MatchesBruteForceInEveryDimension) {
  const duet::Index dim = GetParam();
  for (std::uint64_t seed : support::seeds) {
    const duet::Matrix points = support::normal(dim, 500, seed);
    const duet::detail::KnnIndex index(points);
    EXPECT_EQ(index.uses_tree(), dim <= duet::detail::max_tree_dimension);
    const duet::Matrix queries = support::normal(dim, 20, seed + 100);
    for (duet::Index q = 0; q < queries.cols(); ++q) {
      constexpr duet::Index k = 7;
      duet::Index ids[k];
      double squared[k];
      index.search(queries.col(q).data(), k, ids, squared);
      const std::vector<double> expected = oracle(points, queries.col(q), k);
      for (duet::Index j = 0; j < k; ++j) {
        EXPECT_DOUBLE_EQ(squared[j], expected[static_cast<std::size_t>(j)])
            << "seed " << seed << " query " << q << " rank " << j;
        EXPECT_DOUBLE_EQ(squared[j], (points.col(ids[j]) - queries.col(q)).squaredNorm());
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Dimensions, KnnIndexTest, ::testing::Values(1, 2, 3, 6, 16, 17, 24));

TEST(NeighborCacheTest, WarmStartedSearchIsExactAlongATrajectory) {
  for (std::uint64_t seed : support::seeds) {
    const duet::Matrix points = support::trajectory(6, 3000, seed);
    const duet::detail::KnnIndex index(points);
    duet::detail::NeighborCache cache(6, 8, 32);
    // Replay a noisy copy of the trajectory: queries move a little each frame.
    const duet::Matrix queries = points + 0.01 * support::normal(6, 3000, seed + 1);
    for (duet::Index t = 0; t < queries.cols(); ++t) {
      duet::detail::search_near(index, queries.col(t).data(), 8, cache);
      const std::vector<double> expected = oracle(points, queries.col(t), 8);
      for (duet::Index j = 0; j < 8; ++j)
        ASSERT_DOUBLE_EQ(cache.best_squared[j], expected[static_cast<std::size_t>(j)])
            << "seed " << seed << " frame " << t << " rank " << j;
    }
    // The point of the cache: most frames are answered without the tree.
    EXPECT_LT(cache.refreshes, queries.cols() / 2) << "seed " << seed;
  }
}

TEST(NeighborCacheTest, JumpsFallBackToTheTree) {
  const duet::Matrix points = support::normal(3, 400, 5);
  const duet::detail::KnnIndex index(points);
  duet::detail::NeighborCache cache(3, 4, 16);
  const duet::Matrix queries = 3.0 * support::normal(3, 200, 6);  // far apart
  for (duet::Index t = 0; t < queries.cols(); ++t) {
    duet::detail::search_near(index, queries.col(t).data(), 4, cache);
    const std::vector<double> expected = oracle(points, queries.col(t), 4);
    for (duet::Index j = 0; j < 4; ++j)
      ASSERT_DOUBLE_EQ(cache.best_squared[j], expected[static_cast<std::size_t>(j)]);
  }
  EXPECT_GT(cache.refreshes, 100);
}

TEST(NeighborCacheTest, SmallSetsAreCachedWhole) {
  const duet::Matrix points = support::normal(2, 10, 9);
  const duet::detail::KnnIndex index(points);
  duet::detail::NeighborCache cache(2, 3, 32);
  const duet::Matrix queries = 5.0 * support::normal(2, 50, 10);
  for (duet::Index t = 0; t < queries.cols(); ++t) {
    duet::detail::search_near(index, queries.col(t).data(), 3, cache);
    const std::vector<double> expected = oracle(points, queries.col(t), 3);
    for (duet::Index j = 0; j < 3; ++j)
      ASSERT_DOUBLE_EQ(cache.best_squared[j], expected[static_cast<std::size_t>(j)]);
  }
  EXPECT_EQ(cache.refreshes, 1);
}

}  // namespace
}  // namespace kd_tree_test
