#pragma once

/// @file
/// @brief duet::Linear: least-squares linear regression with bias, optionally ridge.

#include <duet/core/concepts.hpp>
#include <duet/map/detail/sequences.hpp>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <cmath>
#include <span>

namespace duet {

/// @defgroup mappers Mappers
/// @brief From the user's low-dimensional trajectory to the responder's (duet::Mapper).

/// @brief Linear regression y = W·x + b fitted by least squares (thesis 4.4.1).
///
/// With `Params::ridge` = 0 the fit is ordinary least squares, solved by a complete
/// orthogonal decomposition of the design matrix [xᵀ 1], which also gives the minimum-norm
/// solution when inputs are collinear (as the frames of a sliding window often nearly are).
/// With `ridge` = λ > 0 it minimises Σ‖y − W·x − b‖² + λ·T·‖W‖² on centred data, so λ is a
/// penalty per frame and does not depend on the number of frames; the bias is not penalised.
/// The mapper has no memory: each output depends on the current input only (wrap it in
/// duet::Windowed to give it a history).
///
/// @par Complexity
/// fit: O(T·p²) for T frames of p inputs. step: O(p·q), no allocation.
/// @ingroup mappers
class Linear {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    double ridge = 0.0;  ///< ridge penalty λ per frame, ≥ 0
  };
  /// @brief A linear map has no per-stream state.
  struct State {};

  Linear() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Linear(const Params& params) : params_(params) {
    detail::require(std::isfinite(params.ridge) && params.ridge >= 0.0, "Linear::Linear",
                    "Params::ridge is ", params.ridge, " (expected a finite value >= 0)");
  }

  /// @brief Fits W and b on all frames of all sequences.
  /// @param inputs p×Tᵢ input sequences
  /// @param outputs q×Tᵢ output sequences, matching the inputs frame for frame
  /// @throws duet::InvalidArgument for empty, mismatched or non-finite sequences
  void fit(std::span<const Matrix> inputs, std::span<const Matrix> outputs) {
    detail::require_sequences(inputs, outputs, "Linear::fit");
    const Matrix x = detail::concatenate(inputs);
    const Matrix y = detail::concatenate(outputs);
    const Index p = x.rows();
    Matrix weights;
    Vector bias;
    if (params_.ridge == 0.0) {
      Matrix design(x.cols(), p + 1);
      design.leftCols(p) = x.transpose();
      design.col(p).setOnes();
      Eigen::CompleteOrthogonalDecomposition<Matrix> solver(design);
      const Matrix solution = solver.solve(y.transpose());  // (p+1)×q
      weights = solution.topRows(p).transpose();
      bias = solution.row(p).transpose();
    } else {
      const Vector x_mean = x.rowwise().mean();
      const Vector y_mean = y.rowwise().mean();
      const Matrix xc = x.colwise() - x_mean;
      const Matrix yc = y.colwise() - y_mean;
      Matrix normal = xc * xc.transpose();
      normal.diagonal().array() += params_.ridge * static_cast<double>(x.cols());
      Eigen::LDLT<Matrix> solver(normal);
      detail::require<NumericalError>(solver.info() == Eigen::Success, "Linear::fit",
                                      "the ridge normal equations could not be factorised");
      weights = solver.solve(xc * yc.transpose()).transpose();
      bias = y_mean - weights * x_mean;
    }
    weights_ = std::move(weights);
    bias_ = std::move(bias);
  }

  /// @return an empty state.
  [[nodiscard]] State initial_state() const noexcept { return {}; }
  /// @brief Nothing to reset.
  /// @rtsafe
  void reset(State&) const noexcept {}

  /// @brief Writes y = W·x + b.
  /// @param x the input (input_dimension() values)
  /// @param y the output to write (output_dimension() values)
  /// @rtsafe
  void step(State&, FrameIn x, FrameOut y) const noexcept {
    y.noalias() = weights_ * x;
    y += bias_;
  }

  /// @return the input size p (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return weights_.cols(); }
  /// @return the output size q (0 before fit).
  [[nodiscard]] Index output_dimension() const noexcept { return weights_.rows(); }
  /// @return the fitted weights W (q×p).
  [[nodiscard]] const Matrix& weights() const noexcept { return weights_; }
  /// @return the fitted bias b (q values).
  [[nodiscard]] const Vector& bias() const noexcept { return bias_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

 private:
  Params params_{};
  Matrix weights_;
  Vector bias_;
};

static_assert(Mapper<Linear>);

}  // namespace duet
