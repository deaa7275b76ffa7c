#pragma once

/// @file
/// @brief duet::Lle: locally linear embedding (Roweis & Saul 2000).

#include <duet/core/detail/archive.hpp>
#include <duet/core/detail/lazy.hpp>
#include <duet/core/concepts.hpp>
#include <duet/core/detail/parallel.hpp>
#include <duet/core/detail/signs.hpp>
#include <duet/core/detail/reconstruction_weights.hpp>
#include <duet/core/error.hpp>
#include <duet/core/types.hpp>
#include <duet/reduce/detail/neighborhood.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Spectra/SymEigsSolver.h>
#include <Spectra/Util/SimpleRandom.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace duet {
namespace detail {

/// The sparse matrix type of LLE's cost matrix (compressed columns, int indices).
using LleSparse = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>;

/// Writes the reconstruction weights of every point from its neighbours into column i of
/// `weights` (k×N): the regularised local Gram system of reconstruction_weights() with no
/// refinement, on `workers` threads (each point is independent, so the result does not
/// depend on the split). `Dim` > 0 fixes the point dimension so the Gram loops unroll.
/// Returns the first point whose weights are not finite, or -1.
template <int Dim>
Index lle_weights_with(const Matrix& points, const IndexMatrix& neighbors,
                       Scalar regularization, Index workers, Matrix& weights) {
  const Index n = points.cols(), k = neighbors.rows();
  std::vector<Index> bad(static_cast<std::size_t>(std::max<Index>(workers, 1)), -1);
  parallel_for(n, workers, [&](Index begin, Index end, Index w) {
    WeightScratch scratch(points.rows(), k);
    for (Index i = begin; i < end; ++i) {
      const Scalar trace =
          local_gram<Dim>(points, neighbors.col(i).data(), k, points.col(i).data(), scratch);
      Scalar* out = weights.col(i).data();
      gram_weights(k, trace, regularization, 0, scratch, out);
      auto& first = bad[static_cast<std::size_t>(w)];
      if (first < 0 && !Eigen::Map<const Vector>(out, k).allFinite()) first = i;
    }
  });
  for (Index b : bad)
    if (b >= 0) return b;
  return -1;
}

/// lle_weights_with() with the dimension fixed at compile time for 2 and 3 channels.
inline Index lle_weights(const Matrix& points, const IndexMatrix& neighbors,
                         Scalar regularization, Index workers, Matrix& weights) {
  switch (points.rows()) {
    case 2: return lle_weights_with<2>(points, neighbors, regularization, workers, weights);
    case 3: return lle_weights_with<3>(points, neighbors, regularization, workers, weights);
    default: return lle_weights_with<0>(points, neighbors, regularization, workers, weights);
  }
}

/// The lower triangle (diagonal included) of LLE's cost matrix M = (I − W)ᵀ(I − W), where
/// row i of W holds the weights of point i on its neighbours, as a compressed sparse matrix.
///
/// Row r of A = I − W has the entries 1 at r and −wⱼ at its neighbours, so
/// M(i, c) = Σ_r A(r, i)·A(r, c) over the rows r that touch column c: point c itself and
/// the points that list c as a neighbour. Each column is accumulated in a dense scatter
/// array (Gustavson's algorithm): a first pass counts every column's entries, a second
/// writes them in place, both with columns split over `workers` threads. Every entry sums
/// its terms in ascending r whatever the split, so the result does not depend on it.
inline LleSparse lle_cost_matrix(const IndexMatrix& neighbors, const Matrix& weights,
                                 Index workers) {
  const Index n = neighbors.cols(), k = neighbors.rows();
  const auto at = [](Index i) { return static_cast<std::size_t>(i); };
  // Entry f of row r of A is A(r, r) = 1 for f = 0 and A(r, neighbour f − 1) = −w otherwise;
  // it is known by its flat position r·(k + 1) + f.
  const Index width = k + 1;
  require(n <= std::numeric_limits<int>::max() / width, "Lle::fit", n,
          " frames with Params::k = ", k, " exceed the sparse index range (expected at most ",
          std::numeric_limits<int>::max() / width, " frames)");
  // The columns of A: for column c, the flat positions of its entries in ascending row r.
  std::vector<int> start(at(n + 1), 0);
  for (Index r = 0; r < n; ++r) {
    ++start[at(r + 1)];
    for (Index j = 0; j < k; ++j) ++start[at(neighbors(j, r) + 1)];
  }
  for (Index c = 0; c < n; ++c) start[at(c + 1)] += start[at(c)];
  std::vector<int> entries(at(start[at(n)]));
  {
    std::vector<int> cursor(start.begin(), start.end() - 1);
    for (Index r = 0; r < n; ++r) {
      const int base = static_cast<int>(r * width);
      entries[at(cursor[at(r)]++)] = base;
      for (Index j = 0; j < k; ++j)
        entries[at(cursor[at(neighbors(j, r))]++)] = base + static_cast<int>(j) + 1;
    }
  }
  // Column c of M's lower triangle: the rows i ≥ c of the rows r of A that touch column c.
  // The inner loops are branch-free: a row index seen for the first time in this column is
  // appended unconditionally and kept only if it is ≥ c; sums for rows above c are
  // scribbled on but never read (no later column reads a row above it).
  LleSparse m(n, n);
  int* outer = m.outerIndexPtr();
  outer[0] = 0;
  const Index used = std::max<Index>(1, std::min(workers, n));
  parallel_for(n, used, [&](Index begin, Index end, Index) {  // count
    std::vector<int> seen(at(n), -1);
    for (Index c = begin; c < end; ++c) {
      const int column = static_cast<int>(c);
      int count = 0;
      const auto visit = [&](Index i) {
        count += static_cast<int>((seen[at(i)] != column) & (i >= c));
        seen[at(i)] = column;
      };
      for (int e = start[at(c)]; e < start[at(c + 1)]; ++e) {
        const Index r = static_cast<Index>(entries[at(e)]) / width;
        const Index* row = neighbors.col(r).data();
        visit(r);
        for (Index j = 0; j < k; ++j) visit(row[j]);
      }
      outer[c + 1] = count;
    }
  });
  Index total = 0;
  for (Index c = 0; c < n; ++c) {
    total += outer[c + 1];
    require(total <= std::numeric_limits<int>::max(), "Lle::fit",
            "the cost matrix of ", n, " frames with Params::k = ", k,
            " has more than 2³¹ entries (expected fewer frames or a smaller k)");
    outer[c + 1] = static_cast<int>(total);
  }
  m.resizeNonZeros(outer[n]);
  int* inner = m.innerIndexPtr();
  Scalar* values = m.valuePtr();
  parallel_for(n, used, [&](Index begin, Index end, Index) {  // fill
    std::vector<Scalar> sum(at(n), 0.0);
    std::vector<int> seen(at(n), -1);
    std::vector<int> found;
    for (Index c = begin; c < end; ++c) {
      const int column = static_cast<int>(c);
      found.resize(at((start[at(c + 1)] - start[at(c)]) * width));
      int count = 0;
      const auto visit = [&](Index i, Scalar v) {
        const bool fresh = seen[at(i)] != column;
        seen[at(i)] = column;
        sum[at(i)] = (fresh ? 0.0 : sum[at(i)]) + v;
        found[at(count)] = static_cast<int>(i);
        count += static_cast<int>(fresh & (i >= c));
      };
      for (int e = start[at(c)]; e < start[at(c + 1)]; ++e) {
        const Index r = static_cast<Index>(entries[at(e)]) / width;
        const Index f = static_cast<Index>(entries[at(e)]) % width;
        const Index* row = neighbors.col(r).data();
        const Scalar* w = weights.col(r).data();
        const Scalar a = f == 0 ? 1.0 : -w[f - 1];  // A(r, c)
        visit(r, a);
        for (Index j = 0; j < k; ++j) visit(row[j], -a * w[j]);
      }
      std::sort(found.begin(), found.begin() + count);
      int* out = inner + outer[c];
      Scalar* out_value = values + outer[c];
      for (int e = 0; e < count; ++e) {
        out[e] = found[at(e)];
        out_value[e] = sum[at(found[at(e)])];
      }
    }
  });
  return m;
}

/// The bottom eigenpairs of a symmetric matrix restricted to the complement of the constant
/// vector, as LLE needs them: eigenvectors as unit columns in ascending eigenvalue order.
struct LleSpectrum {
  Matrix vectors;  ///< N×d, unit columns orthogonal to the constant vector
  Index iterations = 0;  ///< Lanczos restarts (sparse solver), 0 for the dense solver
};

/// Dense path: the full eigen-decomposition of M + g·11ᵀ/N, where g bounds M's spectrum
/// (largest absolute row sum), so the constant vector — M's null vector — moves to the top
/// and the bottom `d` eigenpairs are those of M on the complement. O(N³).
template <Lazy = void>
LleSpectrum lle_dense_spectrum(const LleSparse& lower, Index d, const char* where) {
  const Index n = lower.rows();
  Matrix m = Matrix::Zero(n, n);
  Vector row_sums = Vector::Zero(n);
  for (Index c = 0; c < n; ++c)
    for (LleSparse::InnerIterator it(lower, c); it; ++it) {
      m(it.index(), c) = it.value();
      row_sums[it.index()] += std::abs(it.value());
      if (it.index() != c) row_sums[c] += std::abs(it.value());
    }
  const Scalar lift = 2.0 * row_sums.maxCoeff() / static_cast<Scalar>(n);
  for (Index c = 0; c < n; ++c) m.col(c).tail(n - c).array() += lift;
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(m);  // reads the lower triangle
  require<NumericalError>(eigen.info() == Eigen::Success, where,
                          "the dense eigen-solver did not converge (N = ", n, ")");
  return {eigen.eigenvectors().leftCols(d), 0};
}

/// A fill-reducing elimination order of the symmetric matrix whose lower triangle is
/// `lower` (diagonal present): approximate minimum degree (Amestoy, Davis & Duff), as
/// Eigen's AMDOrdering computes it. Returns order[p] = the original index eliminated p-th.
///
/// Eigen's own route to it (SimplicialLDLT with AMDOrdering) copies the matrix four times;
/// here only the pattern is built, once, with the elbow room the ordering works in, and its
/// values are never touched. Fresh memory is expensive (every new page faults), so this
/// matters as much as the arithmetic.
template <Lazy = void>
std::vector<int> lle_fill_reducing_order(const LleSparse& lower) {
  const Index n = lower.rows();
  const int* outer = lower.outerIndexPtr();
  const int* inner = lower.innerIndexPtr();
  const auto at = [](Index i) { return static_cast<std::size_t>(i); };
  // Full pattern, column j: the rows c < j whose lower column holds j, then j's own rows.
  std::vector<int> above(at(n), 0);
  for (Index c = 0; c < n; ++c)
    for (int e = outer[c] + 1; e < outer[c + 1]; ++e) ++above[at(inner[e])];  // skip diagonal
  const Index entries = 2 * static_cast<Index>(outer[n]) - n;
  LleSparse full(n, n);
  full.reserve(entries + entries / 5 + 2 * n);  // the room minimum_degree_ordering asks for
  full.resizeNonZeros(entries);
  int* fo = full.outerIndexPtr();
  int* fi = full.innerIndexPtr();
  fo[0] = 0;
  for (Index j = 0; j < n; ++j) fo[j + 1] = fo[j] + above[at(j)] + (outer[j + 1] - outer[j]);
  std::vector<int> cursor(fo, fo + n);
  for (Index c = 0; c < n; ++c)
    for (int e = outer[c] + 1; e < outer[c + 1]; ++e)
      fi[cursor[at(inner[e])]++] = static_cast<int>(c);
  for (Index c = 0; c < n; ++c)
    std::copy(inner + outer[c], inner + outer[c + 1], fi + cursor[at(c)]);
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order;
  Eigen::internal::minimum_degree_ordering(full, order);
  return {order.indices().data(), order.indices().data() + n};
}

/// The upper triangle of P·M·Pᵀ, with new index position[i] for original index i, from the
/// lower triangle of M; columns sorted.
inline LleSparse lle_permuted_upper(const LleSparse& lower, const std::vector<int>& position) {
  const Index n = lower.rows();
  const int* outer = lower.outerIndexPtr();
  const int* inner = lower.innerIndexPtr();
  const Scalar* value = lower.valuePtr();
  const auto at = [](Index i) { return static_cast<std::size_t>(i); };
  LleSparse upper(n, n);
  int* uo = upper.outerIndexPtr();
  std::fill(uo, uo + n + 1, 0);
  for (Index c = 0; c < n; ++c)
    for (int e = outer[c]; e < outer[c + 1]; ++e)
      ++uo[std::max(position[at(c)], position[at(inner[e])]) + 1];
  for (Index q = 0; q < n; ++q) uo[q + 1] += uo[q];
  upper.resizeNonZeros(uo[n]);
  int* ui = upper.innerIndexPtr();
  Scalar* uv = upper.valuePtr();
  std::vector<int> cursor(uo, uo + n);
  for (Index c = 0; c < n; ++c)
    for (int e = outer[c]; e < outer[c + 1]; ++e) {
      const int pc = position[at(c)], pi = position[at(inner[e])];
      const int slot = cursor[at(std::max(pc, pi))]++;
      ui[slot] = std::min(pc, pi);
      uv[slot] = value[e];
    }
  // Insertion sort of each (short) column by row.
  for (Index q = 0; q < n; ++q)
    for (int e = uo[q] + 1; e < uo[q + 1]; ++e) {
      const int row = ui[e];
      const Scalar v = uv[e];
      int f = e;
      for (; f > uo[q] && ui[f - 1] > row; --f) {
        ui[f] = ui[f - 1];
        uv[f] = uv[f - 1];
      }
      ui[f] = row;
      uv[f] = v;
    }
  return upper;
}

/// The LDLᵀ factorisation of an upper triangle that is already in elimination order.
///
/// Eigen's analyzePattern() sends such input through its ordering step anyway (it tests
/// for NaturalOrdering<Eigen::Index>, which an int-indexed matrix cannot use), copying the
/// matrix twice for an identity permutation; analyze() skips that step. factorize() reads
/// the input in place.
class LleFactor
    : public Eigen::SimplicialLDLT<LleSparse, Eigen::Upper, Eigen::NaturalOrdering<int>> {
 public:
  /// The symbolic factorisation (elimination tree, column counts) of `upper`.
  template <Lazy = void>
  void analyze(const LleSparse& upper) { analyzePattern_preordered(upper, true); }
};

/// y = P·(M + s·I)⁻¹·P·x with P = I − 11ᵀ/N, for Spectra: the shift-inverted cost matrix on
/// the complement of its null vector, whose largest eigenvalues 1/(λ + s) belong to the
/// smallest non-trivial eigenvalues λ of M. (Works in any symmetric ordering of M: P
/// commutes with permutations.)
class LleShiftInverse {
 public:
  using Scalar = duet::Scalar;  ///< required by Spectra
  /// Keeps a reference to the factorisation of M + s·I (which must outlive the operator).
  explicit LleShiftInverse(const LleFactor& factor) : factor_(&factor) {}
  [[nodiscard]] Index rows() const { return factor_->rows(); }
  [[nodiscard]] Index cols() const { return factor_->cols(); }
  /// Writes y = P·(M + s·I)⁻¹·P·x (N values each).
  template <Lazy = void>
  void perform_op(const Scalar* x, Scalar* y) const {
    const Eigen::Map<const Vector> in(x, rows());
    Eigen::Map<Vector> out(y, rows());
    out = in.array() - in.mean();
    factor_->matrixL().solveInPlace(out);
    out = factor_->vectorD().asDiagonal().inverse() * out;
    factor_->matrixU().solveInPlace(out);
    out.array() -= out.mean();
  }

 private:
  const LleFactor* factor_;
};

/// Sparse path: Lanczos (Spectra) on the shift-inverted, deflated cost matrix, with a sparse
/// LDLᵀ factorisation of M + s·I in approximate minimum degree order. The shift s is 10⁻¹²
/// times M's mean diagonal entry; if the factorisation meets a pivot that is not positive,
/// s grows a hundredfold, up to 10⁻⁴ of the mean diagonal.
/// `lower` is consumed: it is released as soon as its permuted copy exists, so that the
/// factor can reuse its memory.
template <Lazy = void>
LleSpectrum lle_sparse_spectrum(LleSparse lower, Index d, Scalar tolerance,
                                Index max_iterations, Index ncv_wanted, const char* where) {
  const Index n = lower.rows();
  const auto at = [](Index i) { return static_cast<std::size_t>(i); };
  const std::vector<int> order = lle_fill_reducing_order(lower);
  std::vector<int> position(at(n));
  for (Index p = 0; p < n; ++p) position[at(order[at(p)])] = static_cast<int>(p);
  LleFactor factor;
  Scalar mean_diagonal = 0.0;
  {
    const LleSparse upper = lle_permuted_upper(lower, position);
    LleSparse().swap(lower);
    for (Index q = 0; q < n; ++q)  // the diagonal entry ends each sorted upper column
      mean_diagonal += upper.valuePtr()[upper.outerIndexPtr()[q + 1] - 1];
    mean_diagonal /= static_cast<Scalar>(n);
    factor.analyze(upper);
    Scalar shift = 1e-12 * mean_diagonal;
    for (;;) {
      factor.setShift(shift);
      factor.factorize(upper);
      if (factor.info() == Eigen::Success && (factor.vectorD().array() > 0.0).all()) break;
      shift *= 100.0;
      require<NumericalError>(shift <= 1e-4 * mean_diagonal, where,
                              "the sparse factorisation of the cost matrix failed (N = ", n,
                              "; try Params::solver = Lle::Solver::Dense)");
    }
  }
  LleShiftInverse op(factor);
  const Index ncv = std::min(std::max(ncv_wanted, d + 1), n - 1);
  Spectra::SymEigsSolver<LleShiftInverse> eigs(op, d, ncv);
  // Spectra's own fixed-seed start vector, made orthogonal to the constant vector so the
  // Ritz vectors are too.
  Spectra::SimpleRandom<Scalar> random(0);
  Vector start = random.random_vec(n);
  start.array() -= start.mean();
  eigs.init(start.data());
  eigs.compute(Spectra::SortRule::LargestAlge, max_iterations, tolerance);
  require<NumericalError>(eigs.info() == Spectra::CompInfo::Successful, where,
                          "the Lanczos eigen-solver did not converge in ",
                          max_iterations, " restarts to Params::tolerance = ", tolerance,
                          " (expected convergence; raise Params::max_iterations or "
                          "Params::tolerance)");
  // Spectra sorts the shift-inverted values descending, i.e. λ ascending; undo the order.
  const Matrix permuted = eigs.eigenvectors();
  Matrix vectors(n, d);
  for (Index p = 0; p < n; ++p) vectors.row(order[at(p)]) = permuted.row(p);
  return {std::move(vectors), eigs.num_iterations()};
}

}  // namespace detail

/// @brief Locally linear embedding: reconstructs every frame from its nearest neighbours
/// and finds the low-dimensional points that the same weights reconstruct best.
///
/// `fit` (thesis 3.2.2) takes the `k` nearest neighbours of every frame (Euclidean, the
/// frame itself excluded), solves for each frame the weights wᵢⱼ, summing to one, that
/// reconstruct it best from its neighbours, and then finds the d-dimensional points yᵢ that
/// minimise Σᵢ |yᵢ − Σⱼ wᵢⱼ·yⱼ|² under unit-norm, mutually orthogonal, centred coordinate
/// rows: the eigenvectors of M = (I − W)ᵀ(I − W) for its `dimension` smallest eigenvalues
/// after the zero one of the constant vector, which is discarded.
///
/// @par Regulariser
/// With Δ the neighbours minus the frame and C = ΔᵀΔ the local Gram matrix, the weights
/// solve (C + r·trace(C)·I)·u = 1 and w = u / Σu, with r = Params::regularization (r itself
/// when trace(C) = 0). Like scikit-learn, the regulariser is always applied, not only when
/// k exceeds the frame dimension D (where C is singular and it is needed): the results match
/// scikit-learn's `LocallyLinearEmbedding(method="standard")` with the same `reg`, and the
/// bias it adds when k ≤ D is of relative size r.
///
/// @par Scaling and sign convention
/// As scikit-learn: each row of embedding() is a unit-norm eigenvector (N entries, mean
/// zero), with no further scaling, so the coordinates are of size about 1/√N. Each row is
/// flipped so that its entry of largest magnitude is positive (the first such entry, when
/// several tie), so the same data always gives the same embedding. Rows are in ascending
/// eigenvalue order.
///
/// @par Eigen-solver
/// Solver::Dense decomposes M completely (O(N³)); Solver::Sparse runs Spectra's Lanczos
/// method on (M + s·I)⁻¹ restricted to the complement of the constant vector, with a sparse
/// LDLᵀ factorisation of M + s·I in approximate minimum degree order and a tiny shift
/// s = 10⁻¹²·mean(diag M) (M is singular; the restriction keeps the solve's growth in the
/// null direction out of the result), a Lanczos basis of max(2d + 1, 10) vectors and a
/// fixed start vector. Solver::Automatic (the default) takes the dense solver up to
/// Lle::dense_limit frames and the sparse one above (measured faster from N = 50 up).
///
/// @par Complexity
/// Neighbours O(N log N·D) with a kd-tree (D ≤ 16), weights O(N·k²·(D + k)), cost matrix
/// O(N·k²); the sparse eigen-solver costs a sparse factorisation (for points on a 2-D
/// manifold about O(N^1.5)) plus about a dozen solves, the dense one O(N³) time and O(N²)
/// memory. Neighbours, weights and the cost matrix run on Params::threads threads.
///
/// @par Determinism
/// No randomness: the same frames and Params give bit-identical results, whatever the
/// thread count.
///
/// @par Out-of-sample frames
/// Lle embeds its training frames only; duet::NeighborProjector maps new frames.
///
/// @par References
/// Roweis & Saul, "Nonlinear dimensionality reduction by locally linear embedding",
/// Science 290, 2000; Saul & Roweis, "Think globally, fit locally: unsupervised learning of
/// low dimensional manifolds", JMLR 4, 2003.
/// @ingroup reducers
class Lle {
 public:
  /// @brief How the bottom eigenvectors of the cost matrix are computed.
  enum class Solver {
    Automatic,  ///< Dense up to Lle::dense_limit frames, Sparse above
    Dense,      ///< full dense eigen-decomposition, O(N³) time, O(N²) memory
    Sparse,     ///< shift-inverted Lanczos with a sparse factorisation
  };

  /// @brief Largest frame count for which Solver::Automatic takes the dense solver.
  static constexpr Index dense_limit = 64;

  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Index k = 12;                     ///< neighbours per frame, > dimension and < N
    Index dimension = 2;              ///< embedding dimension d, 1 … D
    double regularization = 1e-3;     ///< r: C + r·trace(C)·I, ≥ 0 (0 only when k ≤ D)
    Solver solver = Solver::Automatic;  ///< eigen-solver
    double tolerance = 1e-10;         ///< sparse solver: relative accuracy of the eigenvalues
    Index max_iterations = 1000;      ///< sparse solver: Lanczos restarts before giving up
    Index threads = 0;                ///< worker threads; 0 means one per hardware thread
  };

  Lle() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Lle(const Params& params) : params_(params) {
    constexpr const char* where = "Lle::Lle";
    detail::require(params.k >= 1, where, "Params::k is ", params.k,
                    " (expected a positive neighbour count)");
    detail::require(params.dimension >= 1, where, "Params::dimension is ", params.dimension,
                    " (expected a positive embedding dimension)");
    detail::require(params.k > params.dimension, where, "Params::k is ", params.k,
                    " but Params::dimension is ", params.dimension,
                    " (expected k > dimension: a d-dimensional patch needs more than d "
                    "neighbours)");
    detail::require(std::isfinite(params.regularization) && params.regularization >= 0.0,
                    where, "Params::regularization is ", params.regularization,
                    " (expected a finite value ≥ 0)");
    detail::require(params.solver == Solver::Automatic || params.solver == Solver::Dense ||
                        params.solver == Solver::Sparse,
                    where, "Params::solver is ", static_cast<int>(params.solver),
                    " (expected Automatic, Dense or Sparse)");
    detail::require(params.tolerance > 0.0 && params.tolerance < 1.0, where,
                    "Params::tolerance is ", params.tolerance, " (expected a value in (0, 1))");
    detail::require(params.max_iterations >= 1, where, "Params::max_iterations is ",
                    params.max_iterations, " (expected at least 1)");
    detail::require(params.threads >= 0, where, "Params::threads is ", params.threads,
                    " (expected 0 for all hardware threads, or a positive count)");
  }

  /// @brief Learns the embedding of frames.
  /// @param frames D×N training frames, one per column
  /// @throws duet::InvalidArgument if the frames are empty or not finite, if
  ///         Params::dimension exceeds D, if N < dimension + 2, if k ≥ N, if two frames
  ///         are identical, if the neighbourhood graph is not connected, or if a frame's
  ///         weights are not finite (Params::regularization = 0 with k > D)
  /// @throws duet::NumericalError if the eigen-solver fails
  /// @post embedding() is d×N, eigenvalues() has d entries; on a throw nothing changes.
  template <detail::Lazy = void>
  void fit(FramesIn frames);

  /// @return the d×N coordinates of the training frames: unit-norm, centred, mutually
  ///         orthogonal rows in ascending eigenvalue order (empty before fit).
  [[nodiscard]] const Matrix& embedding() const noexcept { return embedding_; }
  /// @return the embedding dimension d (0 before fit).
  [[nodiscard]] Index dimension() const noexcept { return embedding_.rows(); }
  /// @return the number of channels D of the training frames (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return input_dimension_; }
  /// @return the d kept eigenvalues of M = (I − W)ᵀ(I − W), ascending: eigenvalue j is the
  ///         reconstruction cost Σᵢ |yᵢ − Σⱼ wᵢⱼ·yⱼ|² of embedding row j (empty before fit).
  [[nodiscard]] const Vector& eigenvalues() const noexcept { return eigenvalues_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "Lle";  // model files (@ref page_model_files)
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.k, params_.dimension, params_.regularization,
       detail::enumeration(params_.solver, 3), params_.tolerance, params_.max_iterations,
       params_.threads);
    ar.validate([&] { Lle check(params_); });
    ar(embedding_, eigenvalues_, input_dimension_);
    const Index d = embedding_.rows();
    ar.check((d == 0 || d == params_.dimension) && eigenvalues_.size() == d &&
                 input_dimension_ >= 0 && (d == 0) == (input_dimension_ == 0),
             "Lle sizes disagree (a ", d, "-row embedding, ", eigenvalues_.size(),
             " eigenvalues, ", input_dimension_, " channels, Params::dimension ",
             params_.dimension, ")");
  }
  /// @endcond

 private:
  Params params_{};
  Matrix embedding_;
  Vector eigenvalues_;
  Index input_dimension_ = 0;
};

template <detail::Lazy L>
void Lle::fit(FramesIn frames) {
  constexpr const char* where = "Lle::fit";
  detail::require_manifold_input(frames, params_.k, params_.dimension, where);
  const Index n = frames.cols(), k = params_.k, d = params_.dimension;
  // Thread start-up costs about as much as a few hundred points' work.
  const Index workers = detail::worker_count(params_.threads, n / 256);
  detail::NeighborGraph graph = detail::neighbor_graph(frames, k, where, workers);
  graph.distances = Matrix();  // not needed; release it early
  std::vector<Index> labels;
  const Index components = detail::connected_components(graph, labels);
  detail::require(components == 1, where, "the neighbourhood graph has ", components,
                  " components with Params::k = ", k,
                  " (expected one connected graph; increase k)");

  Matrix weights(k, n);
  const Index bad = detail::lle_weights(Matrix(frames), graph.indices, params_.regularization,
                                        workers, weights);
  detail::require(bad < 0, where, "the reconstruction weights of frame ", bad,
                  " are not finite with Params::regularization = ", params_.regularization,
                  " (its local Gram matrix is singular; expected a positive regularization "
                  "when k > D or neighbours are degenerate)");
  detail::LleSparse cost = detail::lle_cost_matrix(graph.indices, weights, workers);

  const bool dense = params_.solver == Solver::Dense ||
                     (params_.solver == Solver::Automatic && n <= dense_limit);
  detail::LleSpectrum spectrum =
      dense ? detail::lle_dense_spectrum(cost, d, where)
            : detail::lle_sparse_spectrum(std::move(cost), d, params_.tolerance,
                                          params_.max_iterations,
                                          std::max<Index>(2 * d + 1, 10), where);

  Matrix embedding = spectrum.vectors.transpose();
  Vector eigenvalues(d);
  Vector residual(n);
  for (Index r = 0; r < d; ++r) {
    auto row = embedding.row(r);
    // Remove the rounding-level constant part and renormalise, then fix the sign.
    row.array() -= row.mean();
    row /= row.norm();
    detail::fix_sign(row);
    // The eigenvalue as the reconstruction cost |(I − W)·y|² of the row.
    for (Index i = 0; i < n; ++i) {
      Scalar v = row[i];
      for (Index j = 0; j < k; ++j) v -= weights(j, i) * row[graph.indices(j, i)];
      residual[i] = v;
    }
    eigenvalues[r] = residual.squaredNorm();
  }
  // Commit only after everything succeeded.
  embedding_ = std::move(embedding);
  eigenvalues_ = std::move(eigenvalues);
  input_dimension_ = frames.rows();
}

static_assert(Reducer<Lle>);

}  // namespace duet
