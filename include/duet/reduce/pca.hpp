#pragma once

/// @file
/// @brief duet::Pca: principal component analysis, the thesis's posture space.

#include <duet/core/concepts.hpp>
#include <duet/core/detail/archive.hpp>
#include <duet/core/detail/lazy.hpp>
#include <duet/core/detail/signs.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>

namespace duet {

/// @defgroup reducers Reducers
/// @brief Learned low-dimensional posture spaces (duet::Reducer).

/// @brief Principal component analysis with a fixed or variance-chosen dimension.
///
/// `fit` centres the frames (and, with `Params::standardize`, divides each channel by its
/// standard deviation), takes the eigenvectors of their covariance in order of decreasing
/// variance, and keeps either `Params::dimension` of them or, when that is 0, the smallest
/// number whose cumulative explained-variance ratio reaches `Params::variance` (0.97 by
/// default, thesis 4.3). `project` maps a frame to its coordinates on the components,
/// `reconstruct` maps coordinates back.
///
/// @par Sign convention
/// Eigenvectors are defined up to sign. Each component is flipped so that its entry of
/// largest magnitude is positive (the first such entry, when several tie), so the same data
/// always gives the same components.
///
/// @par Standardisation
/// A channel with zero standard deviation is left unscaled (scale 1): it carries no variance
/// and contributes nothing to any component. Scales use the population standard deviation
/// (divide by T).
///
/// @par Complexity
/// fit: O(T·D² + D³). project and reconstruct: O(D·d), no allocation.
///
/// @par References
/// Pearson, "On lines and planes of closest fit to systems of points in space",
/// Philosophical Magazine 2, 1901; Jolliffe, "Principal Component Analysis", Springer, 2002.
/// @ingroup reducers
class Pca {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Index dimension = 0;      ///< components to keep; 0 chooses by `variance`
    double variance = 0.97;   ///< cumulative explained-variance ratio to reach, in (0, 1]
    bool standardize = false; ///< divide each channel by its standard deviation first
  };

  Pca() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Pca(const Params& params) : params_(params) {
    detail::require(params.dimension >= 0, "Pca::Pca", "Params::dimension is ",
                    params.dimension, " (expected 0 for automatic, or a positive count)");
    detail::require(params.variance > 0.0 && params.variance <= 1.0, "Pca::Pca",
                    "Params::variance is ", params.variance, " (expected a ratio in (0, 1])");
  }

  /// @brief Learns the components from frames.
  /// @param frames D×T training frames, one per column
  /// @throws duet::InvalidArgument if the frames are empty, not finite, or fewer channels
  ///         than Params::dimension
  template <detail::Lazy = void>
  void fit(FramesIn frames) {
    detail::require_frames(frames, "Pca::fit", "frames");
    const Index channels = frames.rows();
    detail::require(params_.dimension <= channels, "Pca::fit", "Params::dimension is ",
                    params_.dimension, " but the frames have ", channels,
                    " channels (expected at most ", channels, ")");
    const double count = static_cast<double>(frames.cols());
    Vector mean = frames.rowwise().mean();
    Matrix centred = frames.colwise() - mean;
    Vector scale = Vector::Ones(channels);
    if (params_.standardize) {
      for (Index c = 0; c < channels; ++c) {
        const double sd = std::sqrt(centred.row(c).squaredNorm() / count);
        if (sd > 0.0) scale[c] = sd;
      }
      centred = scale.cwiseInverse().asDiagonal() * centred;
    }
    Matrix covariance = (centred * centred.transpose()) / count;
    Eigen::SelfAdjointEigenSolver<Matrix> eigen(covariance);
    detail::require<NumericalError>(eigen.info() == Eigen::Success, "Pca::fit",
                                    "the covariance eigen-solver did not converge");
    // Eigen sorts eigenvalues ascending; reverse into descending order.
    const Vector values = eigen.eigenvalues().reverse().cwiseMax(0.0);
    const Matrix vectors = eigen.eigenvectors().rowwise().reverse();
    const double total = values.sum();
    Vector ratios = total > 0.0 ? Vector(values / total) : Vector(Vector::Zero(channels));
    Index kept = params_.dimension;
    if (kept == 0) {
      kept = 1;
      double cumulative = ratios[0];
      // A tolerance of a few ulps lets data that reaches the threshold exactly pick it.
      while (kept < channels && cumulative < params_.variance - 1e-12) cumulative += ratios[kept++];
    }
    Matrix components = vectors.leftCols(kept);
    for (Index j = 0; j < kept; ++j) detail::fix_sign(components.col(j));
    // Commit only after everything succeeded.
    embedding_ = components.transpose() * centred;
    mean_ = std::move(mean);
    scale_ = std::move(scale);
    components_ = std::move(components);
    variances_ = values;
    ratios_ = std::move(ratios);
    to_low_ = scale_.cwiseInverse().asDiagonal() * components_;
    offset_ = to_low_.transpose() * mean_;
    to_high_ = scale_.asDiagonal() * components_;
  }

  /// @brief Writes the coordinates of a frame on the components: Cᵀ·((x − μ) / s).
  /// @param x the frame (input_dimension() values)
  /// @param y the coordinates to write (dimension() values)
  /// @rtsafe
  void project(FrameIn x, FrameOut y) const noexcept {
    y.noalias() = to_low_.transpose() * x;
    y -= offset_;
  }

  /// @brief Writes the frame for coordinates: μ + s ⊙ (C·y).
  /// @param y the coordinates (dimension() values)
  /// @param x the frame to write (input_dimension() values)
  /// @rtsafe
  void reconstruct(FrameIn y, FrameOut x) const noexcept {
    x.noalias() = to_high_ * y;
    x += mean_;
  }

  /// @return the d×T coordinates of the training frames.
  [[nodiscard]] const Matrix& embedding() const noexcept { return embedding_; }
  /// @return the number of components kept, d (0 before fit).
  [[nodiscard]] Index dimension() const noexcept { return components_.cols(); }
  /// @return the number of channels, D (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return components_.rows(); }
  /// @return the channel means μ (D values).
  [[nodiscard]] const Vector& mean() const noexcept { return mean_; }
  /// @return the channel scales s (D values; all ones without standardisation).
  [[nodiscard]] const Vector& scale() const noexcept { return scale_; }
  /// @return the kept components, one unit column each (D×d), in decreasing variance.
  [[nodiscard]] const Matrix& components() const noexcept { return components_; }
  /// @return the variance along every component (D values, decreasing), of the
  ///         standardised data when Params::standardize is set.
  [[nodiscard]] const Vector& variances() const noexcept { return variances_; }
  /// @return every component's share of the total variance (D values, decreasing, sum 1;
  ///         all zero when the frames do not vary).
  [[nodiscard]] const Vector& explained_variance_ratios() const noexcept { return ratios_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "Pca";  // model files (@ref page_model_files)
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.dimension, params_.variance, params_.standardize);
    ar.validate([&] { Pca check(params_); });
    ar(embedding_, components_, to_low_, to_high_, mean_, scale_, variances_, ratios_, offset_);
    const Index d = components_.cols(), n = components_.rows();
    ar.check(to_low_.rows() == n && to_low_.cols() == d && to_high_.rows() == n &&
                 to_high_.cols() == d && mean_.size() == n && scale_.size() == n &&
                 variances_.size() == n && ratios_.size() == n && offset_.size() == d &&
                 embedding_.rows() == d && (d == 0 || embedding_.cols() > 0),
             "Pca sizes disagree (expected ", n, " channels and ", d, " components throughout)");
  }
  /// @endcond

 private:
  Params params_{};
  Matrix embedding_, components_, to_low_, to_high_;
  Vector mean_, scale_, variances_, ratios_, offset_;
};

static_assert(OutOfSampleReducer<Pca>);

}  // namespace duet
