#pragma once

/// @file
/// @brief Barycentric reconstruction weights from the regularised local Gram system (LLE's).

#include <duet/core/types.hpp>

#include <algorithm>
#include <cmath>

namespace duet::detail {

/// Preallocated scratch for reconstruction_weights(); sized once for a dimension and k.
struct WeightScratch {
  Matrix delta;   ///< d×k: neighbour minus query
  Matrix factor;  ///< k×k lower triangle: first C = ΔᵀΔ, then in place the Cholesky factor
                  ///< L of C + r·I with 1/Lⱼⱼ on the diagonal
  Vector u, s;    ///< k-vectors

  WeightScratch() = default;
  /// Sizes every buffer for points of dimension `d` and `k` neighbours.
  WeightScratch(Index d, Index k) : delta(d, k), factor(k, k), u(k), s(k) {}
};

/// Solves L·Lᵀ·x = b in place for the lower-triangular k×k factor L (column-major) whose
/// diagonal holds the reciprocals 1/Lⱼⱼ, so the solve multiplies instead of divides.
///
/// Both substitutions run column by column: once xⱼ is known, its contribution is removed
/// from every later entry at once. The updates are independent of each other, so the chain
/// of dependent operations is one multiply-subtract per column rather than a dot product
/// per row, which matters for latency at this size.
inline void cholesky_solve(const Scalar* l, Index k, Scalar* x) noexcept {
  for (Index j = 0; j < k; ++j) {  // L·y = b
    const Scalar* column = l + j * k;
    const Scalar xj = x[j] * column[j];
    x[j] = xj;
    for (Index i = j + 1; i < k; ++i) x[i] -= column[i] * xj;
  }
  for (Index j = k - 1; j >= 0; --j) {  // Lᵀ·x = y: column j of L is row j of Lᵀ
    const Scalar* column = l + j * k;
    Scalar v = x[j];
    for (Index i = j + 1; i < k; ++i) v -= column[i] * x[i];
    x[j] = v * column[j];
  }
}

/// Fills `w.delta` with the neighbours minus the query and the lower triangle of `w.factor`
/// with C = ΔᵀΔ; returns trace(C). `Dim` > 0 fixes the point dimension so its loops unroll.
template <int Dim>
Scalar local_gram(const Matrix& points, const Index* indices, Index k, const Scalar* query,
                  WeightScratch& w) noexcept {
  const Index d = Dim > 0 ? Index{Dim} : points.rows();
  const Scalar* p = points.data();
  Scalar* delta = w.delta.data();
  for (Index j = 0; j < k; ++j) {
    const Scalar* column = p + indices[j] * d;
    for (Index c = 0; c < d; ++c) delta[c + j * d] = column[c] - query[c];
  }
  Scalar* g = w.factor.data();
  Scalar trace = 0.0;
  for (Index j = 0; j < k; ++j) {
    const Scalar* dj = delta + j * d;
    for (Index i = j; i < k; ++i) {
      const Scalar* di = delta + i * d;
      Scalar v = 0.0;
      for (Index c = 0; c < d; ++c) v += di[c] * dj[c];
      g[i + j * k] = v;
    }
    trace += g[j + j * k];
  }
  return trace;
}

/// Solves the regularised Gram system whose matrix C local_gram() left in the lower triangle
/// of `w.factor` (trace `trace`) for the weights, with `refinements` iterated-Tikhonov steps;
/// see reconstruction_weights(). The refinements need only the factor, not C itself.
inline void gram_weights(Index k, Scalar trace, Scalar regularization, int refinements,
                         WeightScratch& w, Scalar* weights) noexcept {
  const Scalar r = trace > 0.0 ? regularization * trace : regularization;
  // Cholesky factorisation of C + r·I in place, keeping the reciprocal of each diagonal
  // entry. Right-looking: each column, once scaled, updates the trailing lower triangle by
  // independent multiply-subtracts.
  Scalar* l = w.factor.data();
  for (Index j = 0; j < k; ++j) l[j + j * k] += r;
  for (Index j = 0; j < k; ++j) {
    Scalar* column = l + j * k;
    const Scalar inverse = 1.0 / std::sqrt(std::max(column[j], r));  // r > 0 keeps it finite
    column[j] = inverse;
    for (Index i = j + 1; i < k; ++i) column[i] *= inverse;
    for (Index m = j + 1; m < k; ++m) {
      const Scalar lm = column[m];
      Scalar* target = l + m * k;
      for (Index i = m; i < k; ++i) target[i] -= column[i] * lm;
    }
  }
  Scalar* u = w.u.data();
  for (Index j = 0; j < k; ++j) u[j] = 1.0;
  cholesky_solve(l, k, u);
  Scalar total = 0.0;
  for (Index j = 0; j < k; ++j) total += u[j];
  const Scalar scale = 1.0 / total;
  for (Index j = 0; j < k; ++j) weights[j] = u[j] * scale;
  // A refinement solves (C + r·I)·s = Δᵀ(Δw) = C·w, that is s = w − r·(C + r·I)⁻¹·w: one
  // solve with the factor already at hand, then δ = (Σs / Σu)·u − s keeps Σw = 1.
  Scalar* t = w.s.data();
  for (int step = 0; step < refinements; ++step) {
    for (Index j = 0; j < k; ++j) t[j] = weights[j];
    cholesky_solve(l, k, t);
    Scalar sum = 0.0;
    for (Index j = 0; j < k; ++j) {
      t[j] = weights[j] - r * t[j];  // now s
      sum += t[j];
    }
    const Scalar mu = sum * scale;
    Scalar change = 0.0;
    for (Index j = 0; j < k; ++j) {
      const Scalar delta_j = mu * u[j] - t[j];
      weights[j] += delta_j;
      change = std::max(change, std::abs(delta_j));
    }
    if (!(change > 1e-15)) break;  // converged to rounding (weights are O(1))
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
/// Refinement stops early once a step changes no weight by more than 1e-15. A query equal to
/// neighbours (squared distance 0) gets equal weights on those neighbours.
///
/// Refinement makes reconstructions of clean manifolds exact, but on noisy trajectory data
/// it also lets the weights chase a query's off-manifold part through the noise directions
/// of the neighbourhood (see duet::KnnExpander::Params), so callers choose it explicitly.
///
/// The system is small (k = 8 by default), so it is solved by a plain Cholesky
/// decomposition (C + r·I is positive definite for r > 0) in loops over raw storage; `Dim`
/// > 0 fixes the point dimension at compile time so the loops over it unroll. Eigen's
/// general decompositions cost several times more at this size.
///
/// @tparam Dim the point dimension, or 0 to read it from `points`
/// @rtsafe
template <int Dim = 0>
void reconstruction_weights(const Matrix& points, const Index* indices, const Scalar* squared,
                            Index k, const Scalar* query, Scalar regularization,
                            int refinements, WeightScratch& w, Scalar* weights) noexcept {
  Index exact = 0;
  while (exact < k && squared[exact] == 0.0) ++exact;
  if (exact > 0) {
    for (Index j = 0; j < k; ++j) weights[j] = j < exact ? 1.0 / static_cast<Scalar>(exact) : 0.0;
    return;
  }
  const Scalar trace = local_gram<Dim>(points, indices, k, query, w);
  gram_weights(k, trace, regularization, refinements, w, weights);
}

}  // namespace duet::detail
