#pragma once

/// @file
/// @brief duet::Denoise: the noise filtering every recorded behaviour gets before it is used
/// (thesis 5.1.1): a smoothing spline over time on every channel.

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/filter.hpp>
#include <duet/filter/spline.hpp>
#include <duet/robot/joint_map.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <string_view>
#include <vector>

namespace duet {

/// @brief Removes sensor noise from a recording: every channel is replaced by its natural
/// cubic smoothing spline over time (duet::SmoothingSpline, the penalised regression spline).
///
/// Per channel c, with frame times tᵢ = i·frame_period in seconds, the filtered channel is the
/// f that minimises Σᵢ (x_c(tᵢ) − f(tᵢ))² + λ·∫ f''(t)² dt, evaluated at the frame times. By
/// default λ is chosen per channel by generalised cross-validation (each joint gets the
/// smoothing its own noise and motion call for); a given `Params::lambda` ≥ 0 applies to every
/// channel (λ = 0 returns the recording up to rounding; larger is smoother; λ is in
/// rad²·s³ for angles in radians, since the penalty integrates over seconds). A straight line
/// (and any constant) is kept, since its roughness is 0 and it fits itself exactly.
///
/// Recordings of one frame are returned as they are. Excluded channels (duet::JointMap::exclude)
/// stay untouched and every other channel is clamped into the body's limits.
///
/// @par Complexity
/// apply: O(T·D) with a given λ; O(T·log T·D) with GCV (about 100 fits per channel).
/// @ingroup filters
class Denoise : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    JointMap body{};       ///< the skeleton: limits and exclusions; empty = any recording
    double lambda = -1.0;  ///< the penalty λ ≥ 0 for every channel; negative: GCV per channel
  };

  /// @brief The default filter: λ by GCV per channel, any recording.
  Denoise() = default;

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Denoise(const Params& params) : params_(params) {
    detail::require(!std::isnan(params.lambda) &&
                        params.lambda != std::numeric_limits<double>::infinity(),
                    "Denoise::Denoise", "Params::lambda is ", params.lambda,
                    " (expected a finite value >= 0, or negative to choose it by GCV)");
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @brief Smooths every channel that is not excluded.
  /// @param recording the recording: the body's channels (names too, if both name them)
  /// @return the smoothed recording
  /// @throws duet::InvalidArgument for a malformed recording or one that does not fit the body
  [[nodiscard]] Recording apply(const Recording& recording) const {
    return apply(recording, nullptr);
  }

  /// @brief Smooths every channel that is not excluded and reports the penalties used.
  /// @param recording the recording: the body's channels (names too, if both name them)
  /// @param lambdas if not null, receives one λ per channel: the one used (the GCV choice by
  ///        default), NaN for channels left alone (excluded, or a one-frame recording)
  /// @return the smoothed recording
  /// @throws duet::InvalidArgument for a malformed recording or one that does not fit the body
  Recording apply(const Recording& recording, std::vector<double>* lambdas) const {
    detail::require_body(recording, params_.body, "Denoise::apply");
    Recording out = recording;
    const Index frames = recording.size();
    if (lambdas)
      lambdas->assign(static_cast<std::size_t>(recording.dimension()),
                      std::numeric_limits<double>::quiet_NaN());
    if (frames >= 2) {
      std::vector<double> times(static_cast<std::size_t>(frames));
      for (Index t = 0; t < frames; ++t)
        times[static_cast<std::size_t>(t)] = static_cast<double>(t) * recording.frame_period;
      std::vector<double> values(static_cast<std::size_t>(frames));
      for (Index c = 0; c < recording.dimension(); ++c) {
        if (params_.body.size() > 0 && params_.body.excluded(c)) continue;
        for (Index t = 0; t < frames; ++t)
          values[static_cast<std::size_t>(t)] = recording.frames(c, t);
        const SmoothingSpline spline(times, values, params_.lambda);
        for (Index t = 0; t < frames; ++t)
          out.frames(c, t) = spline(times[static_cast<std::size_t>(t)]);
        if (lambdas) (*lambdas)[static_cast<std::size_t>(c)] = spline.lambda();
      }
    }
    detail::finish_joint_filter(recording, out, params_.body);
    return out;
  }

 /// @cond internal
  static constexpr std::string_view serial_name = "Denoise";  // @ref page_model_files
  // The settings; reading rebuilds the filter through its constructor (λ may be −∞: GCV).
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.body, detail::AnyDouble{params_.lambda});
    if constexpr (Archive::loading) ar.validate([&] { *this = Denoise(params_); });
  }
  /// @endcond

 private:
  Params params_{};
};

static_assert(TrajectoryFilter<Denoise>);

}  // namespace duet
