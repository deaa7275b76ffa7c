#pragma once

/// @file
/// @brief duet::Arcs: every joint's curve redrawn as a spline through its extremes (thesis
/// 5.1.5, fig. 5.5).

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/filter.hpp>
#include <duet/filter/peaks.hpp>
#include <duet/filter/spline.hpp>
#include <duet/robot/joint_map.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

namespace duet {

/// @brief Redraws each joint's movement as arcs: a spline through the channel's extremes
/// (and turning points and ends), evaluated at every frame.
///
/// Per channel that is not excluded: find_peaks() with `Params::peaks` gives the control
/// points (frame, value), in frame order: by default both ends, every maximum and minimum,
/// and between two consecutive extremes the frame of steepest slope; `min_prominence` drops
/// extremes smaller than that (noise). make_spline() with `Params::spline` fits the spline
/// through them over time in seconds (knot i at frameᵢ·frame_period), and the channel becomes
/// the spline's value at every frame time. The default is the thesis's choice, a penalised
/// regression spline (SplineKind::Penalized) with λ by GCV, which passes near the control
/// points; an interpolating kind (Natural, NotAKnot, Akima, …) passes through them exactly.
/// The settings apply to every channel alike (SplineKind::Clamped: the same end slopes, in
/// units per second, on every channel).
/// Beyond the first and last control point (when `endpoints` is off) the spline extrapolates
/// with its end cubic.
///
/// A channel with fewer than two control points (a recording of one frame, or no extremes
/// with `endpoints` off) is left as it is. Excluded channels stay untouched and every other
/// channel is clamped into the body's limits.
///
/// @par Complexity
/// apply: O(T·D) for T frames of D channels (O(P·log P) more per channel of P control points
/// for the penalised spline's GCV), plus O(T·log P) per channel to evaluate.
/// @ingroup filters
class Arcs : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    JointMap body{};        ///< the skeleton: limits and exclusions; empty = any recording
    SplineParams spline{};  ///< the spline through the control points (default: penalised)
    PeakParams peaks{};     ///< which control points find_peaks() returns
  };

  /// @brief The default filter: a penalised spline (λ by GCV) through every extreme, turning
  /// point and end.
  Arcs() = default;

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Arcs(const Params& params) : params_(params) {
    constexpr const char* where = "Arcs::Arcs";
    const SplineParams& s = params.spline;
    detail::require(s.kind == SplineKind::Natural || s.kind == SplineKind::Clamped ||
                        s.kind == SplineKind::NotAKnot || s.kind == SplineKind::Akima ||
                        s.kind == SplineKind::CatmullRom || s.kind == SplineKind::Penalized,
                    where, "Params::spline.kind is ", static_cast<int>(s.kind),
                    " (expected a duet::SplineKind)");
    detail::require(std::isfinite(s.start_slope), where, "Params::spline.start_slope is ",
                    s.start_slope, " (expected a finite value)");
    detail::require(std::isfinite(s.end_slope), where, "Params::spline.end_slope is ",
                    s.end_slope, " (expected a finite value)");
    detail::require(!std::isnan(s.lambda) && s.lambda != std::numeric_limits<double>::infinity(),
                    where, "Params::spline.lambda is ", s.lambda,
                    " (expected a finite value >= 0, or negative to choose it by GCV)");
    detail::require(std::isfinite(params.peaks.min_prominence) &&
                        params.peaks.min_prominence >= 0.0,
                    where, "Params::peaks.min_prominence is ", params.peaks.min_prominence,
                    " (expected a finite value >= 0)");
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @brief Replaces every channel that is not excluded by its spline through its extremes.
  /// @param recording the recording: the body's channels (names too, if both name them)
  /// @return the recording drawn in arcs
  /// @throws duet::InvalidArgument for a malformed recording or one that does not fit the body
  [[nodiscard]] Recording apply(const Recording& recording) const {
    detail::require_body(recording, params_.body, "Arcs::apply");
    Recording out = recording;
    std::vector<double> x, y;
    for (Index c = 0; c < recording.dimension(); ++c) {
      if (params_.body.size() > 0 && params_.body.excluded(c)) continue;
      const Vector channel = recording.frames.row(c).transpose();
      const std::vector<Peak> peaks = find_peaks(channel, params_.peaks);
      if (peaks.size() < 2) continue;
      x.clear();
      y.clear();
      for (const Peak& p : peaks) {
        x.push_back(static_cast<double>(p.frame) * recording.frame_period);
        y.push_back(p.value);
      }
      const Spline spline = make_spline(x, y, params_.spline);
      for (Index t = 0; t < recording.size(); ++t)
        out.frames(c, t) = spline(static_cast<double>(t) * recording.frame_period);
    }
    detail::finish_joint_filter(recording, out, params_.body);
    return out;
  }

 /// @cond internal
  static constexpr std::string_view serial_name = "Arcs";  // @ref page_model_files
  // The settings; reading rebuilds the filter through its constructor (λ may be −∞: GCV).
  template <class Archive>
  void serialize(Archive& ar) {
    SplineParams& s = params_.spline;
    ar(params_.body, detail::enumeration(s.kind, static_cast<std::int32_t>(SplineKind::Penalized) + 1),
       s.start_slope, s.end_slope, detail::AnyDouble{s.lambda}, params_.peaks.endpoints,
       params_.peaks.turning_points, params_.peaks.min_prominence);
    if constexpr (Archive::loading) ar.validate([&] { *this = Arcs(params_); });
  }
  /// @endcond

 private:
  Params params_{};
};

static_assert(TrajectoryFilter<Arcs>);

}  // namespace duet
