#pragma once

/// @file
/// @brief duet::LinearExpander: from a low-dimensional point back to a frame by one affine map.

#include <duet/core/detail/archive.hpp>
#include <duet/core/detail/lazy.hpp>
#include <duet/core/concepts.hpp>
#include <duet/core/detail/affine_least_squares.hpp>
#include <duet/core/recording.hpp>

#include <utility>

namespace duet {

/// @brief Expands a low-dimensional point by the affine map x = A·y + b that best
/// reproduces the training frames from their points (least squares).
///
/// Over a duet::Pca embedding this is exactly PCA's own inverse, x = V·y + μ, because the
/// frames' residuals are orthogonal to the retained components; over a nonlinear embedding
/// it is the best global linear reading of it. Unlike duet::KnnExpander it extrapolates:
/// a point outside the training set maps to a frame outside the training frames, which
/// helps when new people's postures differ from the demonstrators' and hurts when the
/// posture space is curved.
///
/// @par Complexity
/// fit: O(N·d²) for N points. expand: O(d·D), no allocation.
/// @ingroup expanders
class LinearExpander {
 public:
  /// @brief No per-stream state.
  struct State {};

  /// @brief Fits A and b by least squares (minimum-norm for collinear points).
  /// @param low d×N low-dimensional training points
  /// @param high D×N frames, column j belonging to point j
  /// @throws duet::InvalidArgument for empty, non-finite or mismatched input
  template <detail::Lazy = void>
  void fit(FramesIn low, FramesIn high) {
    constexpr const char* where = "LinearExpander::fit";
    detail::require_frames(low, where, "low-dimensional points");
    detail::require_frames(high, where, "frames");
    detail::require(low.cols() == high.cols(), where, low.cols(), " points and ", high.cols(),
                    " frames (expected as many of each)");
    Matrix map;
    Vector offset;
    detail::affine_least_squares(low, high, map, offset);
    map_ = std::move(map);
    offset_ = std::move(offset);
  }

  /// @return an empty state.
  [[nodiscard]] State initial_state() const noexcept { return {}; }
  /// @brief Nothing to reset.
  /// @rtsafe
  void reset(State&) const noexcept {}

  /// @brief Writes x = A·y + b.
  /// @param y the low-dimensional point (input_dimension() values)
  /// @param x the frame to write (output_dimension() values)
  /// @rtsafe
  void expand(State&, FrameIn y, FrameOut x) const noexcept {
    x.noalias() = map_ * y;
    x += offset_;
  }

  /// @return the low-dimensional input size d (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return map_.cols(); }
  /// @return the frame size D (0 before fit).
  [[nodiscard]] Index output_dimension() const noexcept { return map_.rows(); }
  /// @return the fitted map A (D×d).
  [[nodiscard]] const Matrix& map() const noexcept { return map_; }
  /// @return the fitted offset b (D values).
  [[nodiscard]] const Vector& offset() const noexcept { return offset_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "LinearExpander";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(map_, offset_);
    ar.check(offset_.size() == map_.rows(), "LinearExpander has ", map_.rows(),
             " output rows but ", offset_.size(), " offsets (expected as many)");
  }
  /// @endcond

 private:
  Matrix map_;
  Vector offset_;
};

static_assert(Expander<LinearExpander>);

}  // namespace duet
