#pragma once

/// @file
/// @brief Internal: the least-squares affine fit shared by duet::Linear (ridge 0) and
/// duet::LinearExpander.

#include <duet/core/detail/lazy.hpp>
#include <duet/core/types.hpp>

#include <Eigen/QR>

namespace duet::detail {

/// Fits `outputs ≈ map · inputs + offset` (one column per sample) by least squares, taking
/// the minimum-norm solution when the inputs are collinear (a complete orthogonal
/// decomposition of the design [inputsᵀ 1]). `map` becomes q×p and `offset` q values.
template <Lazy = void>
void affine_least_squares(FramesIn inputs, FramesIn outputs, Matrix& map, Vector& offset) {
  const Index p = inputs.rows();
  Matrix design(inputs.cols(), p + 1);
  design.leftCols(p) = inputs.transpose();
  design.col(p).setOnes();
  const Eigen::CompleteOrthogonalDecomposition<Matrix> solver(design);
  const Matrix solution = solver.solve(outputs.transpose());  // (p+1)×q
  map = solution.topRows(p).transpose();
  offset = solution.row(p).transpose();
}

}  // namespace duet::detail
