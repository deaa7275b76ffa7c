#pragma once

/// @file
/// @brief find_peaks(): the extremes, turning points and ends of one channel, the control
/// points of the thesis's arcs and emotion filters (5.1.5, A.2). See @ref page_splines.

#include <duet/core/error.hpp>
#include <duet/core/types.hpp>

#include <cmath>
#include <cstddef>
#include <vector>

namespace duet {

/// @brief What a duet::Peak marks.
/// @ingroup filters
enum class PeakKind {
  Start,         ///< the first frame
  End,           ///< the last frame
  Maximum,       ///< a local maximum
  Minimum,       ///< a local minimum
  TurningPoint,  ///< the steepest frame between two consecutive extremes
};

/// @brief One control point of a channel.
/// @ingroup filters
struct Peak {
  Index frame;    ///< where, 0-based
  double value;   ///< the channel's value at that frame
  PeakKind kind;  ///< what it is
};

/// @brief Settings for find_peaks(); all fields have valid defaults.
/// @ingroup filters
struct PeakParams {
  bool endpoints = true;        ///< include the first and last frame (Start, End)
  bool turning_points = true;   ///< include, between two consecutive extremes, the frame of steepest slope
  double min_prominence = 0.0;  ///< an extreme counts only if the channel moves at least this far away from it
                                ///< before the next opposite extreme (zig-zag with hysteresis); >= 0
};

/// @brief The extremes (and optionally the turning points and the ends) of one channel, in
/// frame order.
///
/// Runs of equal neighbouring values (plateaus) count as one point, at their middle frame
/// (the earlier of the two middle frames for an even length). The extremes come from a
/// zig-zag with hysteresis p = `min_prominence`: walking forward, the highest point since the
/// last minimum becomes a Maximum once the channel has fallen at least p (and strictly)
/// below it, and the lowest point since the last maximum becomes a Minimum once the channel
/// has risen at least p (and strictly) above it. Extremes therefore alternate; with p = 0
/// they are exactly the strict local extremes of the plateau-merged channel. The first
/// plateau (the Start) and the last (the End) are never extremes, nor is a candidate the
/// channel does not leave by p before the end. A turning point is the frame strictly between
/// two consecutive extremes with the largest central difference |c[i+1] − c[i−1]| (ties:
/// the tied frame nearest the middle of the first and last tied frames). A constant or
/// monotonic channel has only its endpoints; a 1-frame channel has only its Start.
///
/// @param channel the channel, one value per frame, finite, at least 1 frame
/// @param params what to include and the hysteresis
/// @return the points, frames strictly increasing
/// @throws duet::InvalidArgument for an empty channel, a non-finite value (naming the frame)
///         or a negative or non-finite `min_prominence`
/// @par Complexity
/// O(T) for T frames.
/// @ingroup filters
inline std::vector<Peak> find_peaks(const Eigen::Ref<const Vector>& channel,
                                    const PeakParams& params = {}) {
  const Index frames = channel.size();
  detail::require(frames >= 1, "find_peaks", "channel is empty (expected at least 1 frame)");
  for (Index t = 0; t < frames; ++t)
    detail::require(std::isfinite(channel[t]), "find_peaks", "channel[", t, "] is ", channel[t],
                    " (expected a finite value)");
  const double p = params.min_prominence;
  detail::require(std::isfinite(p) && p >= 0.0, "find_peaks", "PeakParams::min_prominence is ",
                  p, " (expected a finite value >= 0)");

  // Plateau-merged runs: value and middle frame.
  std::vector<Index> run_frame;
  std::vector<double> run_value;
  for (Index first = 0; first < frames;) {
    Index last = first;
    while (last + 1 < frames && channel[last + 1] == channel[first]) ++last;
    run_frame.push_back(first + (last - first) / 2);
    run_value.push_back(channel[first]);
    first = last + 1;
  }
  const std::size_t runs = run_value.size();

  // Zig-zag over the runs. direction: 0 unknown, +1 rising (tracking a maximum), −1 falling.
  std::vector<std::size_t> extremes;  // run indices
  std::vector<PeakKind> kinds;
  int direction = 0;
  std::size_t hi = 0, lo = 0;  // the runs of the running maximum and minimum
  for (std::size_t r = 1; r < runs; ++r) {
    const double v = run_value[r];
    if (v > run_value[hi]) hi = r;
    if (v < run_value[lo]) lo = r;
    if (direction >= 0 && v < run_value[hi] && v <= run_value[hi] - p) {
      if (hi != 0) {
        extremes.push_back(hi);
        kinds.push_back(PeakKind::Maximum);
      }
      direction = -1;
      lo = r;
    } else if (direction <= 0 && v > run_value[lo] && v >= run_value[lo] + p) {
      if (lo != 0) {
        extremes.push_back(lo);
        kinds.push_back(PeakKind::Minimum);
      }
      direction = 1;
      hi = r;
    }
  }

  std::vector<Peak> out;
  if (params.endpoints) out.push_back({0, channel[0], PeakKind::Start});
  for (std::size_t e = 0; e < extremes.size(); ++e) {
    const Index frame = run_frame[extremes[e]];
    if (params.turning_points && e > 0) {
      const Index from = run_frame[extremes[e - 1]] + 1;  // strictly between the two
      Index best = -1, first_tie = -1, last_tie = -1;
      double steepest = -1.0;
      for (Index t = from; t < frame; ++t) {
        const double slope = std::abs(channel[t + 1] - channel[t - 1]);
        if (slope > steepest) {
          steepest = slope;
          first_tie = last_tie = t;
        } else if (slope == steepest) {
          last_tie = t;
        }
      }
      if (first_tie >= 0) {
        // Of the tied frames, the one nearest the middle of the first and last.
        const double middle = 0.5 * static_cast<double>(first_tie + last_tie);
        for (Index t = first_tie; t <= last_tie; ++t)
          if (std::abs(channel[t + 1] - channel[t - 1]) == steepest &&
              (best < 0 || std::abs(static_cast<double>(t) - middle) <
                               std::abs(static_cast<double>(best) - middle)))
            best = t;
        out.push_back({best, channel[best], PeakKind::TurningPoint});
      }
    }
    out.push_back({frame, channel[frame], kinds[e]});
  }
  if (params.endpoints && frames > 1) out.push_back({frames - 1, channel[frames - 1], PeakKind::End});
  return out;
}

}  // namespace duet
