#pragma once

/// @file
/// @brief Exact k-nearest-neighbour search over a fixed point set; the only file that
/// includes nanoflann.

#include <duet/core/detail/nearest_list.hpp>
#include <duet/core/error.hpp>
#include <duet/core/types.hpp>

#include <nanoflann.hpp>

#include <cstddef>
#include <limits>
#include <memory>
#include <utility>

namespace duet::detail {

/// Highest point dimension searched with a fixed-dimension kd-tree; above it the search is
/// an exact brute-force scan. nanoflann allocates once per query when its dimension is
/// dynamic, so dimensions above this bound do not use it.
inline constexpr int max_tree_dimension = 16;

/// An immutable, exact k-nearest-neighbour index over the columns of a d×N matrix.
///
/// Dimensions 1..16 use a nanoflann kd-tree whose dimension is a template argument, which
/// searches without allocating; higher dimensions use an allocation-free brute-force scan
/// (O(N·d) per query). The index owns its points and is neither copyable nor movable (the
/// tree refers to them), so components share it through `std::shared_ptr<const KnnIndex>`.
class KnnIndex {
 public:
  /// Builds the index over the columns of `points` (d×N, N ≥ 1, d ≥ 1).
  explicit KnnIndex(Matrix points) : points_(std::move(points)) {
    require(points_.rows() > 0 && points_.cols() > 0, "KnnIndex", "no points (got ",
            points_.rows(), "×", points_.cols(), ")");
    backend_ = make_backend(static_cast<int>(points_.rows()));
  }
  KnnIndex(const KnnIndex&) = delete;
  KnnIndex& operator=(const KnnIndex&) = delete;
  ~KnnIndex() = default;

  /// @return the point dimension d.
  [[nodiscard]] Index dimension() const noexcept { return points_.rows(); }
  /// @return the number of points N.
  [[nodiscard]] Index size() const noexcept { return points_.cols(); }
  /// @return the indexed points, one per column.
  [[nodiscard]] const Matrix& points() const noexcept { return points_; }
  /// @return true if queries go through a kd-tree, false for the brute-force scan.
  [[nodiscard]] bool uses_tree() const noexcept { return points_.rows() <= max_tree_dimension; }

  /// Writes the `k` nearest points to `query` (d values) in ascending distance: their column
  /// indices into `indices` and squared distances into `squared`. Requires 1 ≤ k ≤ N.
  void search(const Scalar* query, Index k, Index* indices, Scalar* squared) const noexcept {
    backend_->search(query, k, indices, squared);
  }

 private:
  struct Backend {
    Backend() = default;
    Backend(const Backend&) = delete;
    Backend& operator=(const Backend&) = delete;
    virtual ~Backend() = default;
    virtual void search(const Scalar* query, Index k, Index* indices,
                        Scalar* squared) const noexcept = 0;
  };

  // nanoflann's dataset adaptor over the columns of a matrix.
  struct Columns {
    const Matrix* points;
    [[nodiscard]] std::size_t kdtree_get_point_count() const {
      return static_cast<std::size_t>(points->cols());
    }
    [[nodiscard]] Scalar kdtree_get_pt(std::size_t i, std::size_t dim) const {
      return (*points)(static_cast<Index>(dim), static_cast<Index>(i));
    }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };

  template <int Dim>
  struct Tree final : Backend {
    using Metric = nanoflann::L2_Simple_Adaptor<Scalar, Columns>;
    using Type = nanoflann::KDTreeSingleIndexAdaptor<Metric, Columns, Dim, Index>;
    Columns columns;
    Type tree;
    explicit Tree(const Matrix& points)
        : columns{&points}, tree(Dim, columns, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
    void search(const Scalar* query, Index k, Index* indices,
                Scalar* squared) const noexcept override {
      nanoflann::KNNResultSet<Scalar, Index, std::size_t> result(static_cast<std::size_t>(k));
      result.init(indices, squared);
      // findNeighbors only throws when the index was never built; ours is built on creation.
      tree.findNeighbors(result, query, nanoflann::SearchParams());
      // A NaN query, or one so far out that every squared distance overflows, finds nothing:
      // fill the rest with valid indices at infinite distance rather than leave them unset
      // (k never exceeds the point count here).
      for (auto i = static_cast<Index>(result.size()); i < k; ++i) {
        indices[i] = i;
        squared[i] = std::numeric_limits<Scalar>::infinity();
      }
    }
  };

  struct Scan final : Backend {
    const Matrix* points;
    explicit Scan(const Matrix& p) : points(&p) {}
    void search(const Scalar* query, Index k, Index* indices,
                Scalar* squared) const noexcept override {
      const Index d = points->rows();
      const Eigen::Map<const Vector> q(query, d);
      Index count = 0;
      for (Index i = 0; i < points->cols(); ++i)
        count = insert_nearest(i, (points->col(i) - q).squaredNorm(), k, count, indices, squared);
    }
  };

  template <int... Dims>
  std::unique_ptr<Backend> make_tree(int dim, std::integer_sequence<int, Dims...>) const {
    std::unique_ptr<Backend> made;
    ((dim == Dims + 1 ? (made = std::make_unique<Tree<Dims + 1>>(points_), 0) : 0), ...);
    return made;
  }

  std::unique_ptr<Backend> make_backend(int dim) const {
    if (dim <= max_tree_dimension)
      return make_tree(dim, std::make_integer_sequence<int, max_tree_dimension>{});
    return std::make_unique<Scan>(points_);
  }

  Matrix points_;
  std::unique_ptr<Backend> backend_;
};

}  // namespace duet::detail
