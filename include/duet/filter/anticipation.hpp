#pragma once

/// @file
/// @brief duet::Anticipation: a behaviour that first draws back against its coming movement,
/// then swings into it (thesis 5.1.3, fig. 5.2).

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/filter.hpp>
#include <duet/robot/joint_map.hpp>

#include <algorithm>
#include <cmath>
#include <string_view>

namespace duet {

/// @brief Adds anticipation to the start of a behaviour: it first moves back, against the
/// direction of its first movement, and then swings into that movement.
///
/// The algorithm, on the channels the body does not exclude (all channels with an empty body):
///
/// 1. **Key posture.** Over the search window, the frames t with t·frame_period ≤
///    `search_seconds`, let d(t) = ‖x(t) − x(0)‖ be the joint-space (Euclidean) distance from
///    the start pose and D its largest value in the window. The key frame k is the first frame
///    of the window with d(k) ≥ `key_fraction` · D: the moment the first movement has (nearly)
///    arrived. With `key_fraction` = 1 it is the farthest pose; the default 0.9 picks the
///    arrival rather than a frame somewhere in the noise of a held pose that follows.
/// 2. **Direction and back pose.** The movement direction is v = x(k) − x(0). The new start
///    pose is b = x(0) − `amount` · v, clamped into the body's limits: the start pose followed
///    back along the movement's direction, reversed.
/// 3. **The new beginning.** Frames 0 … k−1 are replaced, per channel, by a C¹ curve of two
///    cubic Hermite pieces through three knots: (0, x(0)) with slope 0, (t_b, b) with slope 0,
///    and (t_k, x(k)) with the recording's own slope there, where t_k = k·frame_period and
///    t_b = `back_fraction` · t_k. The first piece is a smooth step from the start pose back to
///    b (every channel moves exactly against v, so the first motion opposes the original
///    direction); the second accelerates from rest at b to the key posture and joins the
///    recording at frame k with the same value (exactly) and slope. The recorded slope at k is
///    the central difference (x(k+1) − x(k−1)) / (2·frame_period), or the backward difference
///    at the last frame. (The thesis fits a penalised regression spline from the new start pose
///    to the key posture; the Hermite pieces keep the start pose, the turn at b and the slope at
///    the join exactly, which a smoothing fit does not.) If the recorded slope at k is steep
///    compared with (x(k) − b)/(t_k − t_b), the second piece first moves a little further back
///    than b before it rises.
///
/// Frames k, k+1, … are bit for bit as they were, and so is frame 0. Nothing changes when the
/// window holds no movement (D = 0) or the key frame is below 2 (no room for a swing). The
/// result is clamped into the body's limits, and excluded channels stay untouched.
///
/// @par Complexity
/// apply: O(T·D) for T frames of D channels.
/// @ingroup filters
class Anticipation : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    JointMap body{};              ///< the skeleton: limits and exclusions; empty = any recording
    double search_seconds = 2.0;  ///< how far from the start to look for the key posture, > 0
    double amount = 0.3;          ///< how far back to draw, as a fraction of the movement, ≥ 0
    double back_fraction = 0.3;   ///< when the back pose is reached, as a fraction of t_k, (0, 1)
    double key_fraction = 0.9;    ///< the key frame: first d ≥ key_fraction · max d, (0, 1]
  };

  /// @brief The default filter.
  Anticipation() = default;

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Anticipation(const Params& params) : params_(params) {
    constexpr const char* where = "Anticipation::Anticipation";
    detail::require(std::isfinite(params.search_seconds) && params.search_seconds > 0.0, where,
                    "Params::search_seconds is ", params.search_seconds,
                    " (expected a finite number of seconds > 0)");
    detail::require(std::isfinite(params.amount) && params.amount >= 0.0, where,
                    "Params::amount is ", params.amount, " (expected a finite value >= 0)");
    detail::require(params.back_fraction > 0.0 && params.back_fraction < 1.0, where,
                    "Params::back_fraction is ", params.back_fraction,
                    " (expected a value strictly between 0 and 1)");
    detail::require(params.key_fraction > 0.0 && params.key_fraction <= 1.0, where,
                    "Params::key_fraction is ", params.key_fraction,
                    " (expected a value above 0 and at most 1)");
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @brief The key frame k that apply() would use (step 1 above).
  /// @param recording the recording (checked as apply() checks it)
  /// @return k, or 0 if the search window holds no movement
  /// @throws duet::InvalidArgument for a malformed recording or one that does not fit the body
  [[nodiscard]] Index key_frame(const Recording& recording) const {
    detail::require_body(recording, params_.body, "Anticipation::key_frame");
    return find_key(recording);
  }

  /// @cond internal
  static constexpr std::string_view serial_name = "Anticipation";  // @ref page_model_files
  // The settings; reading rebuilds the filter through its constructor.
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.body, params_.search_seconds, params_.amount, params_.back_fraction,
       params_.key_fraction);
    if constexpr (Archive::loading) ar.validate([&] { *this = Anticipation(params_); });
  }
  /// @endcond

  /// @brief Replaces the start of the recording, up to the key frame, by the anticipating swing.
  /// @param recording the recording: the body's channels (names too, if both name them)
  /// @return the recording with anticipation added
  /// @throws duet::InvalidArgument for a malformed recording or one that does not fit the body
  [[nodiscard]] Recording apply(const Recording& recording) const {
    detail::require_body(recording, params_.body, "Anticipation::apply");
    Recording out = recording;
    const Index k = find_key(recording);
    if (k >= 2) {
      const Matrix& x = recording.frames;
      const double period = recording.frame_period;
      const double t_k = static_cast<double>(k) * period;
      const double t_b = params_.back_fraction * t_k;
      const Index last = recording.size() - 1;
      for (Index c = 0; c < x.rows(); ++c) {
        if (skipped(c)) continue;
        const double start = x(c, 0);
        const double key = x(c, k);
        double back = start - params_.amount * (key - start);
        if (params_.body.size() > 0) {
          const ChannelLimit& l = params_.body.limit(c);
          back = std::clamp(back, l.lower, l.upper);
          // A start outside the limits must not make the clamp cross over to its other side.
          if ((back - start) * (key - start) > 0.0) back = start;
        }
        const double slope = k < last ? (x(c, k + 1) - x(c, k - 1)) / (2.0 * period)
                                      : (x(c, k) - x(c, k - 1)) / period;
        for (Index t = 1; t < k; ++t) {
          const double time = static_cast<double>(t) * period;
          if (time <= t_b) {
            const double u = time / t_b;
            out.frames(c, t) = start + (back - start) * (u * u * (3.0 - 2.0 * u));
          } else {
            const double h = t_k - t_b;
            const double u = (time - t_b) / h;
            const double rise = u * u * (3.0 - 2.0 * u);   // h01: from b to the key
            const double arrive = u * u * (u - 1.0);        // h11: the slope at the key
            out.frames(c, t) = back + (key - back) * rise + h * slope * arrive;
          }
        }
      }
    }
    detail::finish_joint_filter(recording, out, params_.body);
    return out;
  }

 private:
  bool skipped(Index channel) const noexcept {
    return params_.body.size() > 0 && params_.body.excluded(channel);
  }

  // Step 1 on a checked recording.
  Index find_key(const Recording& r) const {
    const double window = params_.search_seconds / r.frame_period;
    const Index frames = std::min<Index>(
        r.size(), static_cast<Index>(std::floor(window * (1.0 + 1e-12))) + 1);
    Vector distance = Vector::Zero(frames);
    for (Index t = 1; t < frames; ++t) {
      double sum = 0.0;
      for (Index c = 0; c < r.dimension(); ++c) {
        if (skipped(c)) continue;
        const double step = r.frames(c, t) - r.frames(c, 0);
        sum += step * step;
      }
      distance[t] = std::sqrt(sum);
    }
    const double largest = distance.maxCoeff();
    if (!(largest > 0.0)) return 0;
    for (Index t = 1; t < frames; ++t)
      if (distance[t] >= params_.key_fraction * largest) return t;
    return 0;  // unreachable: the largest distance itself qualifies
  }

  Params params_{};
};

static_assert(TrajectoryFilter<Anticipation>);

}  // namespace duet
