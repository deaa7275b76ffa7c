#pragma once

/// @file
/// @brief The k-nearest-neighbour graph shared by the nonlinear reducers, and the input checks
/// they have in common.

#include <duet/core/detail/kd_tree.hpp>
#include <duet/core/detail/parallel.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>

#include <cmath>
#include <vector>

namespace duet::detail {

/// Index matrix type: one column of neighbour indices per point.
using IndexMatrix = Eigen::Matrix<Index, Eigen::Dynamic, Eigen::Dynamic>;

/// The k nearest neighbours of every point of a set, itself excluded.
struct NeighborGraph {
  IndexMatrix indices;  ///< k×N: column i holds the neighbours of point i, nearest first
  Matrix distances;     ///< k×N: the matching Euclidean (not squared) distances
  [[nodiscard]] Index k() const noexcept { return indices.rows(); }
  [[nodiscard]] Index size() const noexcept { return indices.cols(); }
};

/// Throws duet::InvalidArgument naming `where` unless `frames` (D×N, one point per column)
/// suit a neighbourhood-based reducer with `k` neighbours and target `dimension`: non-empty
/// and finite, 1 ≤ dimension ≤ D, N ≥ dimension + 2 (fewer points cannot span a
/// d-dimensional embedding beside the constant one), and 1 ≤ k ≤ N − 1.
inline void require_manifold_input(FramesIn frames, Index k, Index dimension,
                                   const char* where) {
  require_frames(frames, where, "frames");
  const Index n = frames.cols();
  require(dimension >= 1 && dimension <= frames.rows(), where, "Params::dimension is ",
          dimension, " (expected 1 to ", frames.rows(), ", the frames' channel count)");
  require(n >= dimension + 2, where, "only ", n, " frames for a ", dimension,
          "-dimensional embedding (expected at least ", dimension + 2, ")");
  require(k >= 1 && k < n, where, "Params::k is ", k, " but there are ", n,
          " frames (expected 1 ≤ k ≤ ", n - 1, ")");
}

/// Builds the k-nearest-neighbour graph of the columns of `frames` with `workers` threads.
/// Exact (kd-tree up to 16 channels, a scan above). Throws duet::InvalidArgument naming
/// `where` and both frames if two frames are identical: their neighbourhoods are degenerate
/// (zero distances make reconstruction weights and geodesics ill-defined).
/// Call require_manifold_input first.
inline NeighborGraph neighbor_graph(FramesIn frames, Index k, const char* where,
                                    Index workers = 1) {
  const Index n = frames.cols();
  const KnnIndex index{Matrix(frames)};
  NeighborGraph graph{IndexMatrix(k, n), Matrix(k, n)};
  std::vector<Index> duplicate(static_cast<std::size_t>(workers), -1);
  std::vector<Index> duplicate_of(static_cast<std::size_t>(workers), -1);
  parallel_for(n, workers, [&](Index begin, Index end, Index w) {
    std::vector<Index> idx(static_cast<std::size_t>(k + 1));
    std::vector<Scalar> sq(static_cast<std::size_t>(k + 1));
    for (Index i = begin; i < end; ++i) {
      index.search(index.points().col(i).data(), k + 1, idx.data(), sq.data());
      // Drop the point itself; with ties it need not come first.
      Index out = 0;
      for (Index j = 0; j <= k && out < k; ++j) {
        const auto s = static_cast<std::size_t>(j);
        if (idx[s] == i) continue;
        if (sq[s] <= 0.0 && duplicate[static_cast<std::size_t>(w)] < 0) {
          duplicate[static_cast<std::size_t>(w)] = i;
          duplicate_of[static_cast<std::size_t>(w)] = idx[s];
        }
        graph.indices(out, i) = idx[s];
        graph.distances(out, i) = std::sqrt(sq[s]);
        ++out;
      }
    }
  });
  for (std::size_t w = 0; w < duplicate.size(); ++w) {
    const Index a = std::min(duplicate[w], duplicate_of[w]);
    const Index b = std::max(duplicate[w], duplicate_of[w]);
    require(duplicate[w] < 0, where, "frames ", a, " and ", b,
            " are identical (duplicate points have no well-defined neighbourhood; remove "
            "duplicates first)");
  }
  return graph;
}

/// Labels the connected components of the graph taken as undirected (j is linked to i when
/// either lists the other). Writes one label per point into `labels` (0-based, in order of
/// each component's first point) and returns the number of components.
inline Index connected_components(const NeighborGraph& graph, std::vector<Index>& labels) {
  const Index n = graph.size();
  // Union-find with path halving: each edge joins its two ends.
  std::vector<Index> parent(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = i;
  auto find = [&](Index i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      auto& p = parent[static_cast<std::size_t>(i)];
      p = parent[static_cast<std::size_t>(p)];
      i = p;
    }
    return i;
  };
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < graph.k(); ++j) {
      const Index a = find(i), b = find(graph.indices(j, i));
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  labels.assign(static_cast<std::size_t>(n), -1);
  std::vector<Index> label_of_root(static_cast<std::size_t>(n), -1);
  Index count = 0;
  for (Index i = 0; i < n; ++i) {
    auto& l = label_of_root[static_cast<std::size_t>(find(i))];
    if (l < 0) l = count++;
    labels[static_cast<std::size_t>(i)] = l;
  }
  return count;
}

}  // namespace duet::detail
