#pragma once

/// @file
/// @brief Recordings of one person and demonstrations of two.

#include <duet/core/error.hpp>
#include <duet/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

namespace duet {

/// @brief How a recording's channels group into joints.
enum class ChannelLayout {
  Scalars,     ///< every channel is its own quantity (joint angles)
  XyzTriples,  ///< channels come in (x, y, z) triples, one triple per joint (positions)
};

/// @brief One person's motion: frames (one column per frame), their period and channel names.
///
/// A frame is a column of `frames`, so `frames.col(t)` binds to duet::FrameIn without a copy.
/// `channels` is either empty (unnamed) or names every row.
struct Recording {
  Matrix frames;                          ///< D×T, one column per frame
  double frame_period = 0.05;             ///< seconds between frames
  std::vector<std::string> channels;      ///< one name per row of `frames`, or empty
  ChannelLayout layout = ChannelLayout::Scalars;  ///< how channels group into joints

  /// @return the number of channels, D.
  [[nodiscard]] Index dimension() const noexcept { return frames.rows(); }
  /// @return the number of frames, T.
  [[nodiscard]] Index size() const noexcept { return frames.cols(); }
  /// @return the duration in seconds, T times the frame period.
  [[nodiscard]] double duration() const noexcept {
    return static_cast<double>(frames.cols()) * frame_period;
  }
};

/// @brief A synchronised recording of both people: the user (observed) and the responder.
struct Demonstration {
  Recording user;       ///< the person the live system observes
  Recording responder;  ///< the person the model learns to be
};

namespace detail {

/// Returns the index of the first column holding a NaN or an infinity, or -1.
inline Index first_non_finite_column(FramesIn frames) noexcept {
  for (Index t = 0; t < frames.cols(); ++t)
    if (!frames.col(t).allFinite()) return t;
  return -1;
}

/// Throws InvalidArgument naming `what` unless `frames` is non-empty and finite.
inline void require_frames(FramesIn frames, const char* where, const char* what) {
  require(frames.cols() > 0 && frames.rows() > 0, where, what, " is empty (got ", frames.rows(),
          "×", frames.cols(), " frames; expected at least one channel and one frame)");
  const Index bad = first_non_finite_column(frames);
  require(bad < 0, where, what, " holds NaN or Inf in frame ", bad,
          " (expected finite values)");
}

/// Throws InvalidArgument unless the recording is well-formed.
inline void require_recording(const Recording& r, const char* where, const char* what) {
  require_frames(r.frames, where, what);
  require(r.channels.empty() || static_cast<Index>(r.channels.size()) == r.dimension(), where,
          what, " names ", r.channels.size(), " channels (expected ", r.dimension(),
          ", one per row, or none)");
  require(std::isfinite(r.frame_period) && r.frame_period > 0.0, where, what,
          " has frame period ", r.frame_period, " s (expected a positive number)");
  require(r.layout != ChannelLayout::XyzTriples || r.dimension() % 3 == 0, where, what,
          " is laid out in xyz triples but has ", r.dimension(),
          " channels (expected a multiple of 3)");
}

/// The frames resampled to `count` (≥ 1) frames by linear interpolation between the T ≥ 1
/// source frames: frame t sits at (T − 1)·t/(count − 1), evaluated in that order, so the
/// first and last frames are kept; count 1 gives the first frame.
inline Matrix interpolate_frames(FramesIn frames, Index count) {
  const Index source = frames.cols();
  const double span = static_cast<double>(source - 1);
  Matrix out(frames.rows(), count);
  for (Index t = 0; t < count; ++t) {
    const double position =
        count == 1 ? 0.0 : span * static_cast<double>(t) / static_cast<double>(count - 1);
    const Index left = std::min<Index>(static_cast<Index>(position), source - 1);
    const Index right = std::min<Index>(left + 1, source - 1);
    const double fraction = position - static_cast<double>(left);
    out.col(t) = (1.0 - fraction) * frames.col(left) + fraction * frames.col(right);
  }
  return out;
}

}  // namespace detail

/// @brief Checks demonstrations before learning and throws on the first problem found.
///
/// Every demonstration must have a well-formed, finite user and responder recording with the
/// same frame count, and all demonstrations must agree on the user's and on the responder's
/// channel count.
/// @param demos the demonstrations to check
/// @param where the operation named at the start of the message
/// @throws duet::InvalidArgument naming the demonstration and the problem
inline void validate(std::span<const Demonstration> demos,
                     const char* where = "InteractionModel::learn") {
  detail::require(!demos.empty(), where, "no demonstrations (expected at least one)");
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const Demonstration& d = demos[i];
    const std::string user = detail::message("demonstration ", i, " user recording");
    const std::string responder = detail::message("demonstration ", i, " responder recording");
    detail::require_recording(d.user, where, user.c_str());
    detail::require_recording(d.responder, where, responder.c_str());
    detail::require(d.user.size() == d.responder.size(), where, "demonstration ", i,
                    " has ", d.user.size(), " user frames and ", d.responder.size(),
                    " responder frames (expected the same frame count)");
    detail::require(d.user.dimension() == demos[0].user.dimension(), where, "demonstration ",
                    i, " user recording has ", d.user.dimension(),
                    " channels (expected ", demos[0].user.dimension(),
                    " like demonstration 0)");
    detail::require(d.responder.dimension() == demos[0].responder.dimension(), where,
                    "demonstration ", i, " responder recording has ", d.responder.dimension(),
                    " channels (expected ", demos[0].responder.dimension(),
                    " like demonstration 0)");
  }
}

/// @brief Replays a recording at another speed by linear interpolation between its frames.
///
/// The result keeps the frame period and covers the same motion: at `speed` 2 it has about
/// half the frames, at 0.5 about twice as many. The first and last frames are kept exactly.
/// @param recording the recording to retime
/// @param speed playback speed factor, > 0 (1 returns a copy)
/// @return the retimed recording
/// @throws duet::InvalidArgument if `speed` is not positive and finite or the recording is empty
inline Recording retime(const Recording& recording, double speed) {
  constexpr const char* where = "retime";
  detail::require(std::isfinite(speed) && speed > 0.0, where, "speed is ", speed,
                  " (expected a positive factor)");
  detail::require(recording.size() > 0, where, "recording is empty (expected frames)");
  const double span = static_cast<double>(recording.size() - 1);
  const Index frames = std::max<Index>(1, static_cast<Index>(std::lround(span / speed)) + 1);
  Recording out = recording;
  out.frames = detail::interpolate_frames(recording.frames, frames);
  return out;
}

}  // namespace duet
