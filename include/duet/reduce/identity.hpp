#pragma once

/// @file
/// @brief duet::Identity: the reducer that keeps every channel.

#include <duet/core/concepts.hpp>
#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>

#include <string_view>

namespace duet {

/// @brief The reducer that keeps the frames as they are: the posture space is the joint
/// space itself.
///
/// Use it when a mapper works on the joints directly, e.g. duet::PhaseMapper with partial
/// observation, whose mask names joint channels (Session::step with a mask needs it), or
/// to compare a reducer against no reduction. Pair it with duet::LinearExpander, which then
/// learns the identity map.
///
/// @par Complexity
/// fit: O(D·T) (it copies the frames); project: O(D), no allocation.
/// @ingroup reducers
class Identity {
 public:
  /// @brief Keeps the training frames as the embedding.
  /// @param frames D×T frames
  /// @throws duet::InvalidArgument for no frames or non-finite values
  void fit(FramesIn frames) {
    detail::require_frames(frames, "Identity::fit", "frames");
    embedding_ = frames;
  }
  /// @brief Copies a frame.
  /// @param x a D-frame
  /// @param y the D-vector to write
  /// @rtsafe
  void project(FrameIn x, FrameOut y) const noexcept { y = x; }
  /// @return the training frames, D×T.
  [[nodiscard]] const Matrix& embedding() const noexcept { return embedding_; }
  /// @return D (0 before fit).
  [[nodiscard]] Index dimension() const noexcept { return embedding_.rows(); }
  /// @return D (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return embedding_.rows(); }

  /// @cond internal
  static constexpr std::string_view serial_name = "Identity";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(embedding_);
  }
  /// @endcond

 private:
  Matrix embedding_;
};

static_assert(OutOfSampleReducer<Identity>);

}  // namespace duet
