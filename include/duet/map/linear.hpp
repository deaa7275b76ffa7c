#pragma once

/// @file
/// @brief duet::Linear: least-squares linear regression with bias, optionally ridge.

#include <duet/core/detail/archive.hpp>
#include <duet/core/detail/lazy.hpp>
#include <duet/core/concepts.hpp>
#include <duet/core/detail/affine_least_squares.hpp>
#include <duet/map/detail/sequences.hpp>

#include <Eigen/Cholesky>

#include <cmath>
#include <span>
#include <utility>
#include <vector>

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
/// With a `ridge_grid`, λ is chosen by grouped cross-validation: each sequence (one
/// demonstration, or one person's recording) is held out in turn, the map is fitted on the
/// others for every λ in the grid, and the λ with the smallest total squared error on the
/// held-out frames wins (ties: the larger λ); the final fit uses all sequences. Holding out
/// whole sequences, not frames, matters: neighbouring frames of one take are nearly equal, so
/// frame-level folds reward memorising a take. Needs at least two sequences.
///
/// @par Complexity
/// fit: O(T·p²) for T frames of p inputs, plus O(S·G·p³) for S sequences and G grid values
/// when cross-validating. step: O(p·q), no allocation.
/// @ingroup mappers
class Linear {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    double ridge = 0.0;              ///< ridge penalty λ per frame, ≥ 0 (unused with a grid)
    std::vector<double> ridge_grid{};  ///< candidate λ > 0 for grouped cross-validation; empty = off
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
    for (std::size_t i = 0; i < params.ridge_grid.size(); ++i)
      detail::require(std::isfinite(params.ridge_grid[i]) && params.ridge_grid[i] > 0.0,
                      "Linear::Linear", "Params::ridge_grid[", i, "] is ", params.ridge_grid[i],
                      " (expected a finite value > 0)");
  }

  /// @brief Fits W and b on all frames of all sequences (choosing λ first, with a grid).
  /// @param inputs p×Tᵢ input sequences
  /// @param outputs q×Tᵢ output sequences, matching the inputs frame for frame
  /// @throws duet::InvalidArgument for empty, mismatched or non-finite sequences, or a grid
  ///         with fewer than two sequences
  template <detail::Lazy = void>
  void fit(std::span<const Matrix> inputs, std::span<const Matrix> outputs) {
    detail::require_sequences(inputs, outputs, "Linear::fit");
    double ridge = params_.ridge;
    std::vector<double> errors;
    if (!params_.ridge_grid.empty()) {
      detail::require(inputs.size() >= 2, "Linear::fit", "Params::ridge_grid needs at least 2 ",
                      "sequences to hold out in turn (got ", inputs.size(), ")");
      errors = cross_validate(inputs, outputs);
      std::size_t best = 0;
      for (std::size_t g = 1; g < errors.size(); ++g)
        if (errors[g] < errors[best] ||
            (errors[g] == errors[best] && params_.ridge_grid[g] > params_.ridge_grid[best]))
          best = g;
      ridge = params_.ridge_grid[best];
    }
    const Matrix x = detail::concatenate(inputs);
    const Matrix y = detail::concatenate(outputs);
    Matrix weights;
    Vector bias;
    if (ridge == 0.0) {
      detail::affine_least_squares(x, y, weights, bias);
    } else {
      // Centred first, so that Σxxᵀ − n·x̄x̄ᵀ does not cancel when the means are large.
      const Vector x_mean = x.rowwise().mean();
      const Vector y_mean = y.rowwise().mean();
      solve_ridge(moments(x.colwise() - x_mean, y.colwise() - y_mean), ridge, weights, bias);
      bias += y_mean - weights * x_mean;
    }
    weights_ = std::move(weights);
    bias_ = std::move(bias);
    ridge_ = ridge;
    validation_errors_ = std::move(errors);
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
  /// @return the λ of the last fit: Params::ridge, or the grid's winner.
  [[nodiscard]] double ridge() const noexcept { return ridge_; }
  /// @return the held-out total squared error of every grid value in the last fit, in the
  ///         grid's order (empty without a grid).
  [[nodiscard]] const std::vector<double>& validation_errors() const noexcept {
    return validation_errors_;
  }

  /// @cond internal
  static constexpr std::string_view serial_name = "Linear";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.ridge, params_.ridge_grid);
    ar.validate([&] { Linear check(params_); });
    ar(weights_, bias_, detail::AnyDouble{ridge_}, validation_errors_);
    ar.check(bias_.size() == weights_.rows(), "Linear has ", weights_.rows(),
             " weight rows but ", bias_.size(), " biases (expected as many)");
  }
  /// @endcond

 private:
  // Sums over frames: count, Σx, Σy, Σxxᵀ, Σxyᵀ. Sequences' moments add and subtract.
  struct Moments {
    double n = 0.0;
    Vector sx, sy;
    Matrix sxx, sxy;
  };

  template <detail::Lazy = void>
  static Moments moments(const Matrix& x, const Matrix& y) {  // x: p×n, y: q×n
    Moments m{static_cast<double>(x.cols()), x.rowwise().sum(), y.rowwise().sum(),
              Matrix::Zero(x.rows(), x.rows()), Matrix()};
    m.sxx.selfadjointView<Eigen::Lower>().rankUpdate(x);
    m.sxx.triangularView<Eigen::StrictlyUpper>() = m.sxx.transpose();
    m.sxy.noalias() = x * y.transpose();
    return m;
  }

  // Minimises Σ‖y − W·x − b‖² + λ·n·‖W‖² from the moments.
  template <detail::Lazy = void>
  static void solve_ridge(const Moments& m, double ridge, Matrix& weights, Vector& bias) {
    const Vector x_mean = m.sx / m.n, y_mean = m.sy / m.n;
    Matrix normal = m.sxx - m.n * x_mean * x_mean.transpose();
    normal.diagonal().array() += ridge * m.n;
    Eigen::LDLT<Matrix> solver(normal);
    detail::require<NumericalError>(solver.info() == Eigen::Success, "Linear::fit",
                                    "the ridge normal equations could not be factorised");
    const Matrix cross = m.sxy - m.n * x_mean * y_mean.transpose();
    weights = solver.solve(cross).transpose();
    bias = y_mean - weights * x_mean;
  }

  // Total held-out squared error of every grid value, holding out one sequence at a time.
  template <detail::Lazy = void>
  std::vector<double> cross_validate(std::span<const Matrix> inputs,
                                     std::span<const Matrix> outputs) const {
    // Every sequence shifted by the overall means, so the moments do not cancel.
    const Vector x_shift = detail::concatenate(inputs).rowwise().mean();
    const Vector y_shift = detail::concatenate(outputs).rowwise().mean();
    std::vector<Matrix> xs, ys;
    std::vector<Moments> each;
    Moments all{0.0, Vector::Zero(inputs[0].rows()), Vector::Zero(outputs[0].rows()),
                Matrix::Zero(inputs[0].rows(), inputs[0].rows()),
                Matrix::Zero(inputs[0].rows(), outputs[0].rows())};
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      xs.push_back(inputs[i].colwise() - x_shift);
      ys.push_back(outputs[i].colwise() - y_shift);
      each.push_back(moments(xs.back(), ys.back()));
      all.n += each.back().n;
      all.sx += each.back().sx;
      all.sy += each.back().sy;
      all.sxx += each.back().sxx;
      all.sxy += each.back().sxy;
    }
    std::vector<double> errors(params_.ridge_grid.size(), 0.0);
    Matrix weights;
    Vector bias;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const Moments rest{all.n - each[i].n, all.sx - each[i].sx, all.sy - each[i].sy,
                         all.sxx - each[i].sxx, all.sxy - each[i].sxy};
      for (std::size_t g = 0; g < errors.size(); ++g) {
        solve_ridge(rest, params_.ridge_grid[g], weights, bias);
        errors[g] += ((weights * xs[i]).colwise() + bias - ys[i]).squaredNorm();
      }
    }
    return errors;
  }

  Params params_{};
  Matrix weights_;
  Vector bias_;
  double ridge_ = 0.0;
  std::vector<double> validation_errors_;
};

static_assert(Mapper<Linear>);

}  // namespace duet
