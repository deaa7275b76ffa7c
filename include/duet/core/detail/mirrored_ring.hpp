#pragma once

/// @file
/// @brief A ring buffer of frames whose last W frames are always one contiguous block.

#include <duet/core/types.hpp>

namespace duet::detail {

/// Keeps the last `window` frames of dimension d in a d×2W matrix, writing each frame at
/// columns p and p + W, so that the window, oldest frame first, is always the contiguous
/// block of columns p + 1 … p + W: no shifting, no copies.
class MirroredRing {
 public:
  MirroredRing() = default;
  /// Sizes the ring for frames of `dimension` values and a window of `window` frames.
  MirroredRing(Index dimension, Index window)
      : frames_(Matrix::Zero(dimension, 2 * window)), window_(window) {}

  /// Empties the ring; the next push fills the whole window with its frame.
  void clear() noexcept { filled_ = false; }

  /// Appends a frame, dropping the oldest; the first frame after clear() fills the window.
  /// @rtsafe
  void push(FrameIn frame) noexcept {
    if (!filled_) {
      frames_.colwise() = frame;
      newest_ = window_ - 1;
      filled_ = true;
      return;
    }
    newest_ = newest_ + 1 == window_ ? 0 : newest_ + 1;
    frames_.col(newest_) = frame;
    frames_.col(newest_ + window_) = frame;
  }

  /// @return the window as one vector of d·W values, oldest frame first.
  [[nodiscard]] Eigen::Map<const Vector> window() const noexcept {
    const Index d = frames_.rows();
    return {frames_.data() + (newest_ + 1) * d, d * window_};
  }

  /// @return whether a frame was pushed since the last clear().
  [[nodiscard]] bool filled() const noexcept { return filled_; }

 private:
  Matrix frames_;
  Index window_ = 1;
  Index newest_ = 0;
  bool filled_ = false;
};

}  // namespace duet::detail
