#pragma once

/// @file
/// @brief duet::Isomap: isometric feature mapping (geodesic distances + classical MDS), exact
/// over all points or with landmark points.

#include <duet/core/detail/archive.hpp>
#include <duet/core/detail/lazy.hpp>
#include <duet/core/concepts.hpp>
#include <duet/core/detail/parallel.hpp>
#include <duet/core/detail/signs.hpp>
#include <duet/core/error.hpp>
#include <duet/core/progress.hpp>
#include <duet/core/random.hpp>
#include <duet/core/types.hpp>
#include <duet/reduce/detail/neighborhood.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Spectra/SymEigsSolver.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace duet {
namespace detail {

/// An undirected weighted graph in compressed sparse row form, its vertices renumbered in
/// breadth-first order so that neighbours sit close in memory: the edges of (renumbered)
/// vertex i are targets/weights[offsets[i] .. offsets[i + 1]), each edge stored at both
/// ends; `original[i]` is the frame of vertex i and `renumbered` the inverse map.
struct AdjacencyGraph {
  std::vector<Index> offsets;
  std::vector<std::int32_t> targets;
  std::vector<Scalar> weights;
  std::vector<Index> original, renumbered;
  [[nodiscard]] Index size() const noexcept { return static_cast<Index>(offsets.size()) - 1; }
};

/// The k-nearest-neighbour graph made undirected: i and j are joined when either lists the
/// other, with their Euclidean distance as the weight (as scikit-learn's Isomap).
inline AdjacencyGraph undirected_graph(const NeighborGraph& knn) {
  const Index n = knn.size(), k = knn.k();
  require(n < std::numeric_limits<std::int32_t>::max(), "Isomap::fit", "there are ", n,
          " frames (expected fewer than 2³¹ − 1)");
  const auto at = [](Index i) { return static_cast<std::size_t>(i); };
  struct Edge {
    Index target;
    Scalar weight;
  };
  // Both directions of every k-NN edge, then one edge per pair in each sorted list.
  std::vector<Index> start(at(n + 1), 0);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < k; ++j) {
      ++start[at(i + 1)];
      ++start[at(knn.indices(j, i) + 1)];
    }
  for (Index i = 0; i < n; ++i) start[at(i + 1)] += start[at(i)];
  std::vector<Edge> all(at(start[at(n)]));
  std::vector<Index> cursor(start.begin(), start.end() - 1);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < k; ++j) {
      const Index t = knn.indices(j, i);
      const Scalar w = knn.distances(j, i);
      all[at(cursor[at(i)]++)] = {t, w};
      all[at(cursor[at(t)]++)] = {i, w};
    }
  std::vector<Index> end(at(n));
  for (Index i = 0; i < n; ++i) {
    const auto first = all.begin() + static_cast<std::ptrdiff_t>(start[at(i)]);
    const auto last = all.begin() + static_cast<std::ptrdiff_t>(start[at(i + 1)]);
    std::sort(first, last, [](const Edge& a, const Edge& b) {
      return a.target < b.target || (a.target == b.target && a.weight < b.weight);
    });
    // Keep the shorter of a duplicated pair, should the two directions differ.
    auto out = first;
    for (auto e = first; e != last; ++e)
      if (e == first || e->target != (out - 1)->target) *out++ = *e;
    end[at(i)] = start[at(i)] + (out - first);
  }
  // Breadth-first renumbering from a pseudo-peripheral frame (the last one a breadth-first
  // pass from frame 0 reaches), then from any frame not yet reached. Neighbours then sit
  // close in memory, and the shortest paths of exact Isomap, which stop once every vertex
  // numbered above the source is settled, stop early more often.
  AdjacencyGraph graph;
  graph.original.reserve(at(n));
  graph.renumbered.assign(at(n), -1);
  const auto reach = [&](Index root) {  // numbers root's component, in breadth-first order
    std::size_t head = graph.original.size();
    graph.renumbered[at(root)] = static_cast<Index>(head);
    graph.original.push_back(root);
    for (; head < graph.original.size(); ++head) {
      const Index u = graph.original[head];
      for (Index e = start[at(u)]; e < end[at(u)]; ++e) {
        const Index v = all[at(e)].target;
        if (graph.renumbered[at(v)] >= 0) continue;
        graph.renumbered[at(v)] = static_cast<Index>(graph.original.size());
        graph.original.push_back(v);
      }
    }
  };
  reach(0);
  const Index peripheral = graph.original.back();
  graph.original.clear();
  graph.renumbered.assign(at(n), -1);
  reach(peripheral);
  for (Index root = 0; root < n; ++root)
    if (graph.renumbered[at(root)] < 0) reach(root);
  graph.offsets.assign(at(n + 1), 0);
  graph.targets.reserve(all.size());
  graph.weights.reserve(all.size());
  std::vector<std::pair<Index, Scalar>> list;
  for (Index i = 0; i < n; ++i) {
    const Index u = graph.original[at(i)];
    list.clear();
    for (Index e = start[at(u)]; e < end[at(u)]; ++e)
      list.emplace_back(graph.renumbered[at(all[at(e)].target)], all[at(e)].weight);
    std::sort(list.begin(), list.end());
    for (const auto& [v, w] : list) {
      graph.targets.push_back(static_cast<std::int32_t>(v));
      graph.weights.push_back(w);
    }
    graph.offsets[at(i + 1)] = static_cast<Index>(graph.targets.size());
  }
  return graph;
}

/// Single-source shortest paths by Dijkstra's algorithm with an indexed binary heap
/// (decrease-key in place); one workspace per thread, reused across sources.
class ShortestPaths {
 public:
  explicit ShortestPaths(Index n)
      : heap_(static_cast<std::size_t>(n + 1), Entry{infinity, 0}),
        position_(static_cast<std::size_t>(n), -1), dist_(static_cast<std::size_t>(n)) {}

  /// Shortest-path lengths from frame `source` in frame order, squared, into out[0 .. n).
  /// With `upper`, only the entries of frames numbered above the source in the graph are
  /// final (see run).
  void squared_from(const AdjacencyGraph& graph, Index source, bool upper, Scalar* out) {
    run(graph, graph.renumbered[static_cast<std::size_t>(source)], upper, dist_.data());
    const Index n = graph.size();
    for (Index i = 0; i < n; ++i) {
      const Scalar d = dist_[static_cast<std::size_t>(i)];
      out[graph.original[static_cast<std::size_t>(i)]] = d * d;
    }
  }

  /// Writes into dist[0 .. n) the length of the shortest path from vertex `source` to every
  /// vertex, both in the graph's numbering (infinity where unreachable). With `upper` it
  /// stops once every vertex numbered above the source is settled: only those entries are
  /// then final (an undirected graph's other half comes from the other sources). The
  /// result depends only on the graph, the source and `upper`.
  void run(const AdjacencyGraph& graph, Index source, bool upper, Scalar* dist) {
    const Index n = graph.size();
    std::fill(dist, dist + n, infinity);
    dist[source] = 0.0;
    Index remaining = upper ? n - 1 - source : n;
    if (remaining == 0) return;
    size_ = 0;
    push(source, 0.0);
    const Index* offsets = graph.offsets.data();
    const std::int32_t* targets = graph.targets.data();
    const Scalar* weights = graph.weights.data();
    while (size_ > 0) {
      const Entry top = heap_[0];
      position_[static_cast<std::size_t>(top.vertex)] = -1;
      const Entry last = heap_[static_cast<std::size_t>(--size_)];
      heap_[static_cast<std::size_t>(size_)].key = infinity;  // keep the sentinel
      if (size_ > 0) sift_down(last);
      if (upper && top.vertex > source && --remaining == 0) {
        clear();
        return;
      }
      const Scalar base = top.key;
      for (Index e = offsets[top.vertex]; e < offsets[top.vertex + 1]; ++e) {
        const Index v = targets[e];
        const Scalar candidate = base + weights[e];
        if (candidate < dist[v]) {
          // A settled vertex never improves (weights are non-negative), so v is either in
          // the heap or not yet seen.
          dist[v] = candidate;
          const Index p = position_[static_cast<std::size_t>(v)];
          if (p < 0)
            push(v, candidate);
          else
            sift_up(p, {candidate, v});
        }
      }
    }
  }

 private:
  struct Entry {
    Scalar key;
    Index vertex;
  };
  static constexpr Scalar infinity = std::numeric_limits<Scalar>::infinity();

  void place(Index p, const Entry& e) {
    heap_[static_cast<std::size_t>(p)] = e;
    position_[static_cast<std::size_t>(e.vertex)] = p;
  }
  void push(Index v, Scalar key) { sift_up(size_++, {key, v}); }
  void clear() {
    for (Index p = 0; p < size_; ++p) {
      position_[static_cast<std::size_t>(heap_[static_cast<std::size_t>(p)].vertex)] = -1;
      heap_[static_cast<std::size_t>(p)].key = infinity;
    }
    size_ = 0;
  }
  void sift_up(Index p, const Entry& e) {
    while (p > 0) {
      const Index parent = (p - 1) / 2;
      if (!(e.key < heap_[static_cast<std::size_t>(parent)].key)) break;
      place(p, heap_[static_cast<std::size_t>(parent)]);
      p = parent;
    }
    place(p, e);
  }
  // Moves `e` down from the root of a heap of size_ entries. Every slot from size_ on holds
  // an infinite key, so the right child can be compared without a bounds check and the
  // smaller child chosen without a branch (18% faster Dijkstra than the branchy form).
  void sift_down(const Entry& e) {
    Index p = 0;
    for (;;) {
      Index child = 2 * p + 1;
      if (child >= size_) break;
      child += heap_[static_cast<std::size_t>(child + 1)].key <
                       heap_[static_cast<std::size_t>(child)].key
                   ? 1
                   : 0;
      if (!(heap_[static_cast<std::size_t>(child)].key < e.key)) break;
      place(p, heap_[static_cast<std::size_t>(child)]);
      p = child;
    }
    place(p, e);
  }

  std::vector<Entry> heap_;       // size_ entries, then infinite-key sentinels
  std::vector<Index> position_;  // place in heap_, or -1 when not in it
  std::vector<Scalar> dist_;
  Index size_ = 0;
};

/// Squared geodesic distances from each of `sources` (frames) to every frame: column s of
/// the n×|sources| column-major block at `out` gets the squared shortest-path lengths from
/// sources[s]; with `upper` only the rows of frames numbered above the source in the graph
/// are final (symmetrize_by_order completes them). Sources run in batches, each dealt out
/// round-robin over `workers` threads (sources whose paths stop early then spread evenly);
/// progress is reported after each batch on the calling thread (cancellation throws
/// duet::Cancelled). Every column is computed by one thread alone, so the result does not
/// depend on the thread count.
inline void squared_geodesics(const AdjacencyGraph& graph, const std::vector<Index>& sources,
                              bool upper, Scalar* out, Index workers,
                              const ProgressCallback& progress, const char* where) {
  const Index n = graph.size();
  const auto total = static_cast<Index>(sources.size());
  workers = worker_count(workers, total);
  std::vector<ShortestPaths> spaces(static_cast<std::size_t>(workers), ShortestPaths(n));
  // Without a callback one batch avoids needless joins; with one, about 100 reports.
  const Index batch = progress ? std::max(workers, (total + 99) / 100) : total;
  for (Index first = 0; first < total; first += batch) {
    const Index last = std::min(total, first + batch);
    const Index share = std::min(workers, last - first);
    parallel_for(share, share, [&](Index begin, Index end, Index) {
      for (Index w = begin; w < end; ++w) {
        ShortestPaths& space = spaces[static_cast<std::size_t>(w)];
        for (Index s = first + w; s < last; s += share)
          space.squared_from(graph, sources[static_cast<std::size_t>(s)], upper, out + s * n);
      }
    });
    report(progress, {"shortest paths", last, total, 0.0}, where);
  }
}

/// Makes a square matrix exactly symmetric, each mirrored pair (i, j) taking the entry in
/// the column of the one that comes first by `pick(i, j)` (true: column j).
template <class Pick>
void symmetrize(Matrix& m, Pick pick) {
  const Index n = m.rows();
  constexpr Index block = 64;  // transpose by tiles, to stay in cache
  for (Index jb = 0; jb < n; jb += block)
    for (Index ib = jb; ib < n; ib += block) {
      const Index je = std::min(n, jb + block), ie = std::min(n, ib + block);
      for (Index j = jb; j < je; ++j)
        for (Index i = std::max(ib, j + 1); i < ie; ++i) {
          const Scalar v = pick(i, j) ? m(i, j) : m(j, i);
          m(i, j) = v;
          m(j, i) = v;
        }
    }
}

/// Completes the output of squared_geodesics with `upper` over all frames: the entry for
/// frames i and j is final in the column of whichever the graph numbers first.
inline void symmetrize_by_order(Matrix& m, const AdjacencyGraph& graph) {
  const Index* number = graph.renumbered.data();
  symmetrize(m, [number](Index i, Index j) { return number[i] > number[j]; });
}

/// Makes a square matrix exactly symmetric by keeping the smaller of each mirrored pair
/// (shortest paths summed from the two ends can differ in the last bit).
inline void symmetrize_min(Matrix& m) {
  symmetrize(m, [&m](Index i, Index j) { return m(i, j) < m(j, i); });
}

/// The operator x ↦ −½·J·S·J·x of classical MDS, J = I − 11ᵀ/n, over a symmetric matrix S
/// of squared distances, for Spectra. The product runs over `workers` threads in fixed
/// blocks of columns, so its result does not depend on the thread count.
class CentredSquaredDistances {
 public:
  using Scalar = duet::Scalar;  ///< required by Spectra

  CentredSquaredDistances(const Matrix& squared, Index workers)
      : s_(squared), workers_(workers) {}

  [[nodiscard]] Index rows() const { return s_.rows(); }
  [[nodiscard]] Index cols() const { return s_.cols(); }

  void perform_op(const Scalar* x_in, Scalar* y_out) const {
    const Index n = s_.rows();
    const Eigen::Map<const Vector> x(x_in, n);
    const Vector centred = x.array() - x.mean();
    Vector product(n);
    constexpr Index block = 16;
    const Index blocks = (n + block - 1) / block;
    parallel_for(blocks, worker_count(workers_, blocks), [&](Index begin, Index end, Index) {
      for (Index b = begin; b < end; ++b) {
        const Index c = b * block, width = std::min(block, n - c);
        // S is symmetric: rows c..c+width of S·u are columns c..c+width dotted with u.
        product.segment(c, width).noalias() = s_.middleCols(c, width).transpose() * centred;
      }
    });
    Eigen::Map<Vector> y(y_out, n);
    y = -0.5 * (product.array() - product.mean());
  }

 private:
  const Matrix& s_;
  Index workers_;
};

/// The `count` largest eigenpairs of −½·J·S·J for a symmetric matrix S of squared distances
/// (classical MDS): eigenvalues in decreasing order, unit eigenvectors as columns. Dense
/// for small matrices, Spectra's Lanczos solver otherwise.
template <Lazy = void>
std::pair<Vector, Matrix> mds_eigenpairs(const Matrix& squared, Index count, Index workers,
                                         const char* where) {
  const Index n = squared.rows();
  const Index ncv = std::min(n, std::max<Index>(2 * count + 1, 20));
  if (n <= 200 || ncv >= n) {
    const Vector mean = squared.rowwise().mean();
    const Scalar grand = mean.mean();
    Matrix b(n, n);
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i) b(i, j) = -0.5 * (squared(i, j) - (mean[i] + mean[j]) + grand);
    Eigen::SelfAdjointEigenSolver<Matrix> eigen(b);
    require<NumericalError>(eigen.info() == Eigen::Success, where,
                            "the dense MDS eigen-solver did not converge");
    return {eigen.eigenvalues().tail(count).reverse(),
            eigen.eigenvectors().rightCols(count).rowwise().reverse()};
  }
  // Below ~2 000 columns a product takes about a millisecond, and threads started and
  // joined for every product cost more than they save.
  CentredSquaredDistances op(squared, n >= 2000 ? workers : 1);
  Spectra::SymEigsSolver<CentredSquaredDistances> eigs(op, count, ncv);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-10);
  require<NumericalError>(eigs.info() == Spectra::CompInfo::Successful, where,
                          "the Lanczos MDS eigen-solver did not converge for the ", count,
                          " largest eigenpairs of a ", n, "×", n, " matrix");
  return {eigs.eigenvalues(), eigs.eigenvectors()};
}

/// `count` landmarks by MaxMin (farthest-point) selection in the input space: the first is
/// drawn uniformly with `seed`, each next one is the frame farthest (Euclidean) from all
/// chosen so far, the lowest index among equals.
inline std::vector<Index> maxmin_landmarks(FramesIn frames, Index count, std::uint64_t seed) {
  const Index n = frames.cols();
  Rng rng(seed);
  Index next = std::min(n - 1, static_cast<Index>(uniform01(rng) * static_cast<double>(n)));
  std::vector<Scalar> nearest(static_cast<std::size_t>(n),
                              std::numeric_limits<Scalar>::infinity());
  std::vector<Index> chosen;
  chosen.reserve(static_cast<std::size_t>(count));
  for (Index l = 0; l < count; ++l) {
    chosen.push_back(next);
    Index farthest = 0;
    Scalar best = -1.0;
    for (Index i = 0; i < n; ++i) {
      auto& d = nearest[static_cast<std::size_t>(i)];
      d = std::min(d, (frames.col(i) - frames.col(next)).squaredNorm());
      if (d > best) {
        best = d;
        farthest = i;
      }
    }
    next = farthest;
  }
  return chosen;
}

/// Count, means and centred co-moments of paired values, mergeable in a fixed order
/// (Chan, Golub & LeVeque's pairwise update).
struct PairMoments {
  double count = 0.0, mean_x = 0.0, mean_y = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0;

  /// The moments of x[0..n), y[0..n), by two passes.
  static PairMoments of(const Scalar* x, const Scalar* y, Index n) {
    PairMoments m;
    if (n == 0) return m;
    for (Index i = 0; i < n; ++i) {
      m.mean_x += x[i];
      m.mean_y += y[i];
    }
    m.count = static_cast<double>(n);
    m.mean_x /= m.count;
    m.mean_y /= m.count;
    for (Index i = 0; i < n; ++i) {
      const double dx = x[i] - m.mean_x, dy = y[i] - m.mean_y;
      m.sxx += dx * dx;
      m.syy += dy * dy;
      m.sxy += dx * dy;
    }
    return m;
  }

  void merge(const PairMoments& o) {
    if (o.count == 0.0) return;
    const double total = count + o.count;
    const double dx = o.mean_x - mean_x, dy = o.mean_y - mean_y;
    const double f = count * o.count / total;
    sxx += o.sxx + dx * dx * f;
    syy += o.syy + dy * dy * f;
    sxy += o.sxy + dx * dy * f;
    mean_x += dx * o.count / total;
    mean_y += dy * o.count / total;
    count = total;
  }

  /// 1 − ρ², ρ the Pearson correlation; 1 when either side is constant.
  [[nodiscard]] double residual_variance() const {
    if (!(sxx > 0.0) || !(syy > 0.0)) return 1.0;
    const double r = std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
    return 1.0 - r * r;
  }
};

/// Euclidean distance between columns a and b of the d×N embedding (raw column pointers).
inline Scalar column_distance(const Scalar* a, const Scalar* b, Index d) noexcept {
  Scalar s = 0.0;
  for (Index r = 0; r < d; ++r) s += (a[r] - b[r]) * (a[r] - b[r]);
  return std::sqrt(s);
}

/// Residual variance 1 − ρ² between geodesic distances (square roots of the entries of the
/// symmetric N×N `squared`) and embedding distances over all pairs i < j. Columns are
/// paired (j with N − j) for balance; per-column moments merge in column order, so the
/// result does not depend on the thread count.
inline double residual_variance_all_pairs(const Matrix& squared, const Matrix& y,
                                          Index workers) {
  const Index n = squared.cols(), d = y.rows();
  std::vector<PairMoments> columns(static_cast<std::size_t>(n));
  const Index items = n / 2;
  parallel_for(items, worker_count(workers, items), [&](Index begin, Index end, Index) {
    std::vector<Scalar> g(static_cast<std::size_t>(n)), e(static_cast<std::size_t>(n));
    const auto one = [&](Index j) {
      const Scalar* s = squared.data() + j * n;
      const Scalar* yj = y.data() + j * d;
      for (Index i = 0; i < j; ++i) {
        g[static_cast<std::size_t>(i)] = std::sqrt(s[i]);
        e[static_cast<std::size_t>(i)] = column_distance(y.data() + i * d, yj, d);
      }
      columns[static_cast<std::size_t>(j)] = PairMoments::of(g.data(), e.data(), j);
    };
    for (Index t = begin; t < end; ++t) {
      one(1 + t);
      if (n - 1 - t != 1 + t) one(n - 1 - t);
    }
  });
  PairMoments total;
  for (const PairMoments& m : columns) total.merge(m);
  return total.residual_variance();
}

/// Residual variance over all (landmark, point) pairs with point ≠ landmark: `squared` is
/// N×n, column a the squared geodesic distances from landmark a.
inline double residual_variance_landmarks(const Matrix& squared, const std::vector<Index>& marks,
                                          const Matrix& y, Index workers) {
  const Index n = squared.rows(), count = squared.cols(), d = y.rows();
  std::vector<PairMoments> columns(static_cast<std::size_t>(count));
  parallel_for(count, worker_count(workers, count), [&](Index begin, Index end, Index) {
    std::vector<Scalar> g(static_cast<std::size_t>(n)), e(static_cast<std::size_t>(n));
    for (Index a = begin; a < end; ++a) {
      const Index mark = marks[static_cast<std::size_t>(a)];
      const Scalar* s = squared.data() + a * n;
      const Scalar* ym = y.data() + mark * d;
      Index used = 0;
      for (Index i = 0; i < n; ++i) {
        if (i == mark) continue;
        g[static_cast<std::size_t>(used)] = std::sqrt(s[i]);
        e[static_cast<std::size_t>(used)] = column_distance(y.data() + i * d, ym, d);
        ++used;
      }
      columns[static_cast<std::size_t>(a)] = PairMoments::of(g.data(), e.data(), used);
    }
  });
  PairMoments total;
  for (const PairMoments& m : columns) total.merge(m);
  return total.residual_variance();
}

}  // namespace detail

/// @brief Isometric feature mapping: an embedding whose Euclidean distances follow the
/// geodesic distances along the manifold the frames lie on (thesis 3.2.3).
///
/// `fit` builds the k-nearest-neighbour graph of the frames, made undirected (i and j are
/// joined when either lists the other, the edge weighted by their Euclidean distance, as
/// scikit-learn does), takes shortest-path lengths in it as geodesic distances (Dijkstra
/// from every source, in parallel; as the graph is undirected, each search stops once the
/// frames after its source in a breadth-first numbering are settled, which saves about a
/// quarter of the work), and embeds them by classical multidimensional scaling:
/// the top `dimension` eigenpairs (λₖ, vₖ) of B = −½·J·D²·J, J = I − 11ᵀ/N, give the
/// coordinates √λₖ·vₖ (negative eigenvalues count as 0). Like scikit-learn's Isomap,
/// whose kernel-PCA form is the same computation.
///
/// @par Landmark variant
/// With `Params::landmarks` = n > 0, shortest paths run only from n landmarks chosen by
/// MaxMin (farthest-point) selection in the input space, starting from a frame drawn with
/// `Params::seed`. Classical MDS on the n×n landmark distances embeds the landmarks
/// (L = [√λₖ·vₖᵀ]), and every frame i is placed by distance-based triangulation,
/// yᵢ = −½·L#·(δᵢ − δ̄) with L# the rows vₖᵀ/√λₖ, δᵢ the squared geodesic distances from
/// frame i to the landmarks and δ̄ the mean of the landmarks' columns. The result is
/// centred and rotated onto its principal axes (de Silva & Tenenbaum's final PCA step), so
/// row 0 carries the most variance. Time O(n·N·log N) for the paths and memory O(n·N),
/// never N×N. Landmarks = N reproduces the exact embedding (up to rotation and rounding).
///
/// @par Residual variance
/// `residual_variance()` is 1 − ρ², ρ the Pearson correlation between geodesic distances
/// and the embedding's Euclidean distances (Tenenbaum et al.'s criterion): over all pairs
/// i < j for exact Isomap, over all (landmark, frame) pairs with frame ≠ landmark for the
/// landmark variant. It is accumulated column by column without storing the pairs.
///
/// @par Sign convention
/// Eigenvectors are defined up to sign. Each embedding coordinate (row of `embedding()`) is
/// flipped so that its entry of largest magnitude is positive (the first such entry, when
/// several tie), so the same data always gives the same embedding.
///
/// @par Determinism
/// No randomness except the landmark start, drawn from `Params::seed`. Every shortest-path
/// source, matrix-vector block and residual column is computed by one thread alone and
/// combined in a fixed order, so the same input gives a bit-identical embedding for every
/// `Params::threads`.
///
/// @par Complexity
/// Graph O(N·log N·k) (kd-tree); paths O(S·N·k·log N) for S = N sources (exact) or n
/// (landmarks); MDS: O(N²) per Lanczos step (exact, N > 200) or O(n²) plus O(n·N·d) for
/// the triangulation; memory O(N²) exact, O(n·N) with landmarks.
///
/// @par References
/// Tenenbaum, de Silva & Langford, "A global geometric framework for nonlinear
/// dimensionality reduction", Science 290, 2000. de Silva & Tenenbaum, "Global versus local
/// methods in nonlinear dimensionality reduction", NIPS 15, 2003, and "Sparse
/// multidimensional scaling using landmark points", Stanford technical report, 2004.
/// @ingroup reducers
class Isomap {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Index k = 10;             ///< neighbours per frame in the graph, 1 ≤ k < N
    Index dimension = 2;      ///< embedding dimension d, 1 ≤ d ≤ D
    Index landmarks = 0;      ///< 0 for exact Isomap, else the landmark count n, d + 1 ≤ n ≤ N
    std::uint64_t seed = 1;   ///< seed of the first landmark (MaxMin picks the rest)
    Index threads = 0;        ///< worker threads; 0 for one per hardware thread
    ProgressCallback progress{};  ///< told about the shortest paths; returning false cancels
  };

  Isomap() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Isomap(const Params& params) : params_(params) {
    detail::require(params.k >= 1, "Isomap::Isomap", "Params::k is ", params.k,
                    " (expected at least 1)");
    detail::require(params.dimension >= 1, "Isomap::Isomap", "Params::dimension is ",
                    params.dimension, " (expected at least 1)");
    detail::require(params.landmarks == 0 || params.landmarks >= params.dimension + 1,
                    "Isomap::Isomap", "Params::landmarks is ", params.landmarks,
                    " (expected 0 for exact Isomap, or at least Params::dimension + 1 = ",
                    params.dimension + 1, ")");
    detail::require(params.threads >= 0, "Isomap::Isomap", "Params::threads is ",
                    params.threads, " (expected 0 for all hardware threads, or a positive count)");
  }

  /// @brief Learns the embedding of the frames.
  /// @param frames D×N training frames, one per column
  /// @throws duet::InvalidArgument if the frames are empty or not finite, D < dimension,
  ///         N < dimension + 2, k ≥ N, landmarks > N, two frames are identical, or the
  ///         neighbourhood graph is disconnected
  /// @throws duet::NumericalError if an eigen-solver fails, or the landmarks span fewer
  ///         than `dimension` dimensions
  /// @throws duet::Cancelled if the progress callback returns false
  /// @post On any exception the object is unchanged.
  /// @par Complexity
  /// See the class description.
  template <detail::Lazy = void>
  void fit(FramesIn frames) {
    constexpr const char* where = "Isomap::fit";
    detail::require_manifold_input(frames, params_.k, params_.dimension, where);
    const Index n = frames.cols();
    detail::require(params_.landmarks <= n, where, "Params::landmarks is ", params_.landmarks,
                    " but there are ", n, " frames (expected at most ", n, ")");
    const Index workers = detail::worker_count(params_.threads, n);
    const detail::NeighborGraph knn = detail::neighbor_graph(frames, params_.k, where, workers);
    std::vector<Index> labels;
    const Index components = detail::connected_components(knn, labels);
    detail::require(components == 1, where, "the neighbourhood graph has ", components,
                    " components with Params::k = ", params_.k,
                    " (expected one connected graph; increase k)");
    const detail::AdjacencyGraph graph = detail::undirected_graph(knn);
    Fitted fitted = params_.landmarks == 0 ? fit_exact(graph, workers)
                                           : fit_landmarks(frames, graph, workers);
    for (Index r = 0; r < fitted.embedding.rows(); ++r) detail::fix_sign(fitted.embedding.row(r));
    // Commit only after everything succeeded.
    embedding_ = std::move(fitted.embedding);
    eigenvalues_ = std::move(fitted.eigenvalues);
    landmark_indices_ = std::move(fitted.landmarks);
    residual_variance_ = fitted.residual_variance;
    input_dimension_ = frames.rows();
  }

  /// @return the d×N coordinates of the training frames.
  [[nodiscard]] const Matrix& embedding() const noexcept { return embedding_; }
  /// @return the embedding dimension d (0 before fit).
  [[nodiscard]] Index dimension() const noexcept { return embedding_.rows(); }
  /// @return the number of channels D (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return input_dimension_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }
  /// @return the d largest eigenvalues of the MDS matrix B, decreasing: of the N×N matrix
  ///         for exact Isomap, of the n×n landmark matrix for the landmark variant.
  [[nodiscard]] const Vector& eigenvalues() const noexcept { return eigenvalues_; }
  /// @return 1 − ρ² of geodesic against embedding distances (see the class description);
  ///         0 is a perfect fit (0 before fit).
  [[nodiscard]] double residual_variance() const noexcept { return residual_variance_; }
  /// @return the landmarks' frame indices in the order MaxMin chose them (empty for exact
  ///         Isomap and before fit).
  [[nodiscard]] const std::vector<Index>& landmarks() const noexcept {
    return landmark_indices_;
  }

  /// @cond internal
  static constexpr std::string_view serial_name = "Isomap";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.k, params_.dimension, params_.landmarks, params_.seed, params_.threads);
    ar.validate([&] { Isomap check(params_); });
    ar(embedding_, eigenvalues_, landmark_indices_, detail::AnyDouble{residual_variance_},
       input_dimension_);
    const Index d = embedding_.rows();
    ar.check((d == 0 || d == params_.dimension) && eigenvalues_.size() == d &&
                 input_dimension_ >= 0 && (d == 0) == (input_dimension_ == 0),
             "Isomap sizes disagree (a ", d, "-row embedding, ", eigenvalues_.size(),
             " eigenvalues, ", input_dimension_, " channels, Params::dimension ",
             params_.dimension, ")");
    for (const Index i : landmark_indices_)
      ar.check(i >= 0 && i < embedding_.cols(), "Isomap landmark ", i,
               " is not a frame (expected 0 to ", embedding_.cols() - 1, ")");
  }
  /// @endcond

 private:
  struct Fitted {
    Matrix embedding;
    Vector eigenvalues;
    std::vector<Index> landmarks;
    double residual_variance = 0.0;
  };

  template <detail::Lazy = void>
  Fitted fit_exact(const detail::AdjacencyGraph& graph, Index workers) const {
    constexpr const char* where = "Isomap::fit";
    const Index n = graph.size(), d = params_.dimension;
    std::vector<Index> sources(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) sources[static_cast<std::size_t>(i)] = i;
    Matrix squared(n, n);
    detail::squared_geodesics(graph, sources, true, squared.data(), workers, params_.progress,
                              where);
    detail::symmetrize_by_order(squared, graph);
    auto [values, vectors] = detail::mds_eigenpairs(squared, d, workers, where);
    Fitted out;
    out.embedding = vectors.transpose();
    for (Index r = 0; r < d; ++r) out.embedding.row(r) *= std::sqrt(std::max(values[r], 0.0));
    out.eigenvalues = std::move(values);
    out.residual_variance = detail::residual_variance_all_pairs(squared, out.embedding, workers);
    return out;
  }

  template <detail::Lazy = void>
  Fitted fit_landmarks(FramesIn frames, const detail::AdjacencyGraph& graph,
                       Index workers) const {
    constexpr const char* where = "Isomap::fit";
    const Index n = graph.size(), count = params_.landmarks, d = params_.dimension;
    Fitted out;
    out.landmarks = detail::maxmin_landmarks(frames, count, params_.seed);
    Matrix squared(n, count);  // column a: squared geodesic distances from landmark a
    detail::squared_geodesics(graph, out.landmarks, false, squared.data(), workers,
                              params_.progress, where);
    Matrix between(count, count);
    for (Index b = 0; b < count; ++b)
      for (Index a = 0; a < count; ++a)
        between(a, b) = squared(out.landmarks[static_cast<std::size_t>(a)], b);
    detail::symmetrize_min(between);
    auto [values, vectors] = detail::mds_eigenpairs(between, d, workers, where);
    detail::require<NumericalError>(
        values[d - 1] > 1e-12 * std::max(values[0], 0.0) && values[d - 1] > 0.0, where,
        "the ", count, " landmarks span fewer than Params::dimension = ", d,
        " dimensions (MDS eigenvalue ", d, " is ", values[d - 1],
        "; expected more than 1e-12 times eigenvalue 1, ", values[0],
        "; use more landmarks)");
    // L# rows vₖᵀ/√λₖ; yᵢ = −½·L#·(δᵢ − δ̄).
    Matrix pseudo(count, d);  // L#ᵀ
    for (Index r = 0; r < d; ++r) pseudo.col(r) = vectors.col(r) / std::sqrt(values[r]);
    const Vector mean = between.rowwise().mean();
    const Vector offset = pseudo.transpose() * mean;
    Matrix placed(n, d);
    // One matrix-vector product per coordinate: a matrix product would pack a copy of
    // blocks of the n×N distances (measured: +50% peak memory at N = 20 000).
    for (Index r = 0; r < d; ++r) placed.col(r).noalias() = squared * pseudo.col(r);
    Matrix y = -0.5 * (placed.transpose().colwise() - offset);
    // Centre and rotate onto the principal axes of all frames.
    const Vector centre = y.rowwise().mean();
    y.colwise() -= centre;
    const Matrix scatter = y * y.transpose();
    Eigen::SelfAdjointEigenSolver<Matrix> axes(scatter);
    detail::require<NumericalError>(axes.info() == Eigen::Success, where,
                                    "the principal-axes eigen-solver did not converge");
    const Matrix rotation = axes.eigenvectors().rowwise().reverse();
    out.embedding.noalias() = rotation.transpose() * y;
    out.eigenvalues = std::move(values);
    out.residual_variance =
        detail::residual_variance_landmarks(squared, out.landmarks, out.embedding, workers);
    return out;
  }

  Params params_{};
  Matrix embedding_;
  Vector eigenvalues_;
  std::vector<Index> landmark_indices_;
  double residual_variance_ = 0.0;
  Index input_dimension_ = 0;
};

static_assert(Reducer<Isomap>);

}  // namespace duet
