#pragma once

/// @file
/// @brief Barycentric reconstruction weights from the regularised local Gram system (LLE's).

#include <duet/core/types.hpp>

#include <algorithm>
#include <cmath>

namespace duet::detail {

/// Preallocated scratch for reconstruction_weights(); sized once for a dimension and k.
struct WeightScratch {
  Matrix delta;     ///< d×k: neighbour minus query
  Matrix factor;    ///< k×k: the Cholesky factor L of the regularised Gram matrix (lower part)
  Vector u, s;      ///< k-vectors
  Vector residual;  ///< d-vector

  WeightScratch() = default;
  /// Sizes every buffer for points of dimension `d` and `k` neighbours.
  WeightScratch(Index d, Index k) : delta(d, k), factor(k, k), u(k), s(k), residual(d) {}
};

/// Solves L·Lᵀ·x = b in place for the lower-triangular `factor` L (k×k).
inline void cholesky_solve(const Matrix& factor, Vector& x) noexcept {
  const Index k = factor.rows();
  const Scalar* l = factor.data();
  for (Index i = 0; i < k; ++i) {  // L·y = b
    Scalar v = x[i];
    for (Index j = 0; j < i; ++j) v -= l[i + j * k] * x[j];
    x[i] = v / l[i + i * k];
  }
  for (Index i = k - 1; i >= 0; --i) {  // Lᵀ·x = y
    Scalar v = x[i];
    for (Index j = i + 1; j < k; ++j) v -= l[j + i * k] * x[j];
    x[i] = v / l[i + i * k];
  }
}

/// Computes weights w (k values, summing to one) with Σ wⱼ·pⱼ ≈ q for the neighbours pⱼ,
/// the columns `indices[0..k)` of `points`.
///
/// The weights solve the regularised local Gram system of LLE: with Δ = [pⱼ − q] and
/// C = ΔᵀΔ, (C + r·I)·u = 1 and w = u / Σu, where r = `regularization`·trace(C) (or
/// `regularization` itself when the trace is zero), the choice of Roweis & Saul and of
/// scikit-learn. The regulariser keeps the system solvable when k exceeds the dimension or
/// the neighbours are degenerate, but it biases Σ wⱼ·pⱼ away from q by O(r). Each of the
/// `refinements` steps then solves the same factorised system for the correction δ (Σδ = 0)
/// that best cancels the remaining residual Δw under the same penalty (iterated Tikhonov
/// regularisation): where q lies in the neighbours' affine hull the residual shrinks by a
/// factor r/(σ² + r) per step in each direction of singular value σ, so the reconstruction
/// becomes exact, while directions the neighbourhood does not span (σ² ≲ r) stay regularised.
/// A query equal to neighbours (squared distance 0) gets equal weights on those neighbours.
///
/// The k×k system is small (k = 8 by default), so it is factorised by a plain Cholesky
/// decomposition (C + r·I is positive definite for r > 0) in loops that a compiler unrolls
/// well; Eigen's general decompositions cost several times more at this size.
///
/// @rtsafe
inline void reconstruction_weights(const Matrix& points, const Index* indices,
                                   const Scalar* squared, Index k, FrameIn query,
                                   Scalar regularization, int refinements, WeightScratch& w,
                                   Scalar* weights) noexcept {
  Eigen::Map<Vector> out(weights, k);
  Index exact = 0;
  while (exact < k && squared[exact] == 0.0) ++exact;
  if (exact > 0) {
    out.setZero();
    out.head(exact).setConstant(1.0 / static_cast<Scalar>(exact));
    return;
  }
  const Index d = points.rows();
  for (Index j = 0; j < k; ++j) w.delta.col(j) = points.col(indices[j]) - query;
  // Lower triangle of the Gram matrix C = ΔᵀΔ, and its trace.
  Scalar* l = w.factor.data();
  const Scalar* delta = w.delta.data();
  Scalar trace = 0.0;
  for (Index i = 0; i < k; ++i)
    for (Index j = 0; j <= i; ++j) {
      Scalar v = 0.0;
      for (Index c = 0; c < d; ++c) v += delta[c + i * d] * delta[c + j * d];
      l[i + j * k] = v;
      if (i == j) trace += v;
    }
  const Scalar r = trace > 0.0 ? regularization * trace : regularization;
  // In-place Cholesky factorisation of C + r·I.
  for (Index j = 0; j < k; ++j) {
    Scalar diagonal = l[j + j * k] + r;
    for (Index c = 0; c < j; ++c) diagonal -= l[j + c * k] * l[j + c * k];
    diagonal = std::sqrt(std::max(diagonal, r));  // r > 0 bounds it away from 0
    l[j + j * k] = diagonal;
    for (Index i = j + 1; i < k; ++i) {
      Scalar v = l[i + j * k];
      for (Index c = 0; c < j; ++c) v -= l[i + c * k] * l[j + c * k];
      l[i + j * k] = v / diagonal;
    }
  }
  w.u.setOnes();
  cholesky_solve(w.factor, w.u);
  const Scalar total = w.u.sum();
  out = w.u / total;
  for (int i = 0; i < refinements; ++i) {
    w.residual.noalias() = w.delta * out;
    if (!(w.residual.squaredNorm() > 0.0)) break;
    w.s.noalias() = w.delta.transpose() * w.residual;
    cholesky_solve(w.factor, w.s);
    const Scalar mu = w.s.sum() / total;
    out += mu * w.u - w.s;
  }
}

}  // namespace duet::detail
