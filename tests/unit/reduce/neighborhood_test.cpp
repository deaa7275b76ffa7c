// The shared neighbour graph, input checks and fork-join loop behind the nonlinear reducers.

#include <duet/reduce/detail/neighborhood.hpp>

#include "support/support.hpp"

#include <atomic>
#include <stdexcept>
#include <vector>

namespace neighborhood_test {
namespace {

using duet::Index;
using duet::Matrix;

TEST(NeighborGraph, ListsTheNearestOthersInAscendingDistance) {
  Matrix line(1, 6);
  line << 0.0, 1.0, 3.0, 6.0, 10.0, 15.0;
  for (Index workers : {Index{1}, Index{2}, Index{4}}) {
    const auto graph = duet::detail::neighbor_graph(line, 2, "test", workers);
    ASSERT_EQ(graph.k(), 2);
    ASSERT_EQ(graph.size(), 6);
    EXPECT_EQ(graph.indices(0, 0), 1);
    EXPECT_EQ(graph.indices(1, 0), 2);
    EXPECT_EQ(graph.indices(0, 3), 2);  // 3 away, against 4 to point 4
    EXPECT_EQ(graph.indices(1, 3), 4);
    EXPECT_DOUBLE_EQ(graph.distances(1, 3), 4.0);
    EXPECT_EQ(graph.indices(0, 5), 4);
    EXPECT_DOUBLE_EQ(graph.distances(1, 5), 9.0);
  }
}

TEST(NeighborGraph, RejectsDuplicateFramesNamingBoth) {
  Matrix points = support::normal(3, 30, 4);
  points.col(17) = points.col(4);
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::detail::neighbor_graph(points, 5, "Lle::fit", 2); },
      {"Lle::fit", "frames 4 and 17 are identical"}));
}

TEST(NeighborGraph, CountsConnectedComponentsOfTheUndirectedGraph) {
  Matrix points(1, 7);
  points << 0.0, 1.0, 2.0, 100.0, 101.0, 102.0, 500.0;
  const auto graph = duet::detail::neighbor_graph(points, 1, "test");
  std::vector<Index> labels;
  // k = 1: {0,1,2} link through 1, {3,4,5} through 4, and 6 links to 5.
  EXPECT_EQ(duet::detail::connected_components(graph, labels), 2);
  EXPECT_EQ(labels, (std::vector<Index>{0, 0, 0, 1, 1, 1, 1}));
}

TEST(ManifoldInput, NamesEachProblem) {
  const Matrix points = support::normal(3, 10, 5);
  Matrix nan = points;
  nan(1, 6) = std::nan("");
  using duet::detail::require_manifold_input;
  EXPECT_TRUE(support::throws_with([&] { require_manifold_input(points, 10, 2, "Isomap::fit"); },
                                   {"Isomap::fit", "Params::k is 10", "1 ≤ k ≤ 9"}));
  EXPECT_TRUE(support::throws_with([&] { require_manifold_input(points, 0, 2, "f"); },
                                   {"Params::k is 0"}));
  EXPECT_TRUE(support::throws_with([&] { require_manifold_input(points, 3, 4, "f"); },
                                   {"Params::dimension is 4", "1 to 3"}));
  EXPECT_TRUE(support::throws_with(
      [&] { require_manifold_input(points.leftCols(3), 2, 2, "f"); },
      {"only 3 frames for a 2-dimensional embedding", "at least 4"}));
  EXPECT_TRUE(support::throws_with([&] { require_manifold_input(nan, 3, 2, "f"); },
                                   {"NaN or Inf in frame 6"}));
  EXPECT_NO_THROW(require_manifold_input(points, 9, 3, "f"));
}

TEST(ParallelFor, CoversTheRangeOnceAndRethrowsAfterJoining) {
  std::vector<std::atomic<int>> hits(101);
  duet::detail::parallel_for(101, 3, [&](Index begin, Index end, Index) {
    for (Index i = begin; i < end; ++i) ++hits[static_cast<std::size_t>(i)];
  });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
  std::atomic<int> finished{0};
  EXPECT_THROW(duet::detail::parallel_for(10, 2,
                                          [&](Index begin, Index, Index) {
                                            if (begin == 0) throw std::logic_error("first");
                                            ++finished;
                                          }),
               std::logic_error);
  EXPECT_EQ(finished.load(), 1);
  EXPECT_EQ(duet::detail::worker_count(3, 2), 2);
  EXPECT_GE(duet::detail::worker_count(0, 100), 1);
}

}  // namespace
}  // namespace neighborhood_test
