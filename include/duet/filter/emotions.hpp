#pragma once

/// @file
/// @brief The emotion filters of thesis 5.2, after Wallbott: duet::Happiness, duet::Sadness and
/// duet::Anger, trajectory filters that change a recorded behaviour's posture and motion through
/// the skeleton's roles; plus the two measures they are judged by, mean_absolute_velocity() and
/// role_trajectory().

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/random.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/filter.hpp>
#include <duet/filter/peaks.hpp>
#include <duet/filter/spline.hpp>
#include <duet/robot/joint_map.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <string_view>
#include <vector>

namespace duet {

/// @brief The mean absolute joint velocity of some channels of a recording: the mean, over the
/// channels and the T − 1 pairs of consecutive frames, of |x(t+1) − x(t)| / frame_period.
/// @param recording the recording (any channels, finite frames)
/// @param channels the rows to average over; empty = every channel
/// @return the mean speed in channel units per second; 0 for a recording of fewer than two
/// frames
/// @throws duet::InvalidArgument if a channel is not a row of the recording or the frame period
/// is not positive
/// @par Complexity
/// O(T·c) for T frames and c channels.
/// @ingroup filters
inline double mean_absolute_velocity(const Recording& recording,
                                     std::span<const Index> channels = {}) {
  constexpr const char* where = "mean_absolute_velocity";
  detail::require(std::isfinite(recording.frame_period) && recording.frame_period > 0.0, where,
                  "recording has frame period ", recording.frame_period,
                  " s (expected a positive number)");
  const Matrix& x = recording.frames;
  if (x.cols() < 2 || x.rows() == 0) return 0.0;
  double sum = 0.0;
  const auto add = [&](Index c) {
    for (Index t = 1; t < x.cols(); ++t) sum += std::abs(x(c, t) - x(c, t - 1));
  };
  if (channels.empty()) {
    for (Index c = 0; c < x.rows(); ++c) add(c);
  } else {
    for (const Index c : channels) {
      detail::require(c >= 0 && c < x.rows(), where, "channel ", c,
                      " does not exist (expected 0 to ", x.rows() - 1, ")");
      add(c);
    }
  }
  const Index count = channels.empty() ? x.rows() : static_cast<Index>(channels.size());
  return sum / (static_cast<double>(count) * static_cast<double>(x.cols() - 1) *
                recording.frame_period);
}

/// @brief A role's value on every frame: the mean, over the channels bound to the role, of
/// sign × channel value (duet::RoleBinding), so that a positive change means the movement the
/// role names (duet::Role::HeadPitch: looking further down).
/// @param recording frames of the body's channels
/// @param body the skeleton
/// @param role the role
/// @return T values, one per frame
/// @throws duet::InvalidArgument if the body does not bind the role or the recording has
/// another channel count
/// @par Complexity
/// O(T·b) for T frames and b bindings of the role.
/// @ingroup filters
inline Vector role_trajectory(const Recording& recording, const JointMap& body, Role role) {
  constexpr const char* where = "role_trajectory";
  const std::vector<RoleBinding> bound = body.find(role);
  detail::require(!bound.empty(), where, "role ", role_name(role),
                  " is not bound by the joint map (expected a role of this skeleton)");
  detail::require(recording.dimension() == body.size(), where, "recording has ",
                  recording.dimension(), " channels but the joint map has ", body.size(),
                  " (expected the map of this skeleton)");
  Vector value = Vector::Zero(recording.size());
  for (const RoleBinding& b : bound) value += b.sign * recording.frames.row(b.channel).transpose();
  return value / static_cast<double>(bound.size());
}

namespace detail {

/// Whether filters must leave `channel` alone (an empty body excludes nothing).
inline bool emotion_excluded(const JointMap& body, Index channel) noexcept {
  return body.size() != 0 && body.excluded(channel);
}

/// One flag per channel of `body` (none for an empty body): bound to at least one of `roles`.
inline std::vector<bool> channels_of_roles(const JointMap& body, std::span<const Role> roles) {
  std::vector<bool> mask(static_cast<std::size_t>(body.size()), false);
  for (const RoleBinding& b : body.bindings())
    if (std::find(roles.begin(), roles.end(), b.role) != roles.end())
      mask[static_cast<std::size_t>(b.channel)] = true;
  return mask;
}

/// Applies `change` to the role's value on every frame of every channel bound to `role`
/// (skipping excluded channels and those `skip` flags): value = sign × x, x = sign × change(value).
/// A role the body does not bind changes nothing.
template <class Change>
void change_role(Matrix& frames, const JointMap& body, Role role, Change change,
                 const std::vector<bool>* skip = nullptr) {
  for (const RoleBinding& b : body.bindings()) {
    if (b.role != role || emotion_excluded(body, b.channel)) continue;
    if (skip != nullptr && (*skip)[static_cast<std::size_t>(b.channel)]) continue;
    for (Index t = 0; t < frames.cols(); ++t)
      frames(b.channel, t) = b.sign * change(b.sign * frames(b.channel, t), t);
  }
}

/// Adds `offset` to the role's value on every frame (sign × offset on each bound channel).
inline void add_to_role(Matrix& frames, const JointMap& body, Role role, double offset,
                        const std::vector<bool>* skip = nullptr) {
  change_role(frames, body, role, [offset](double v, Index) { return v + offset; }, skip);
}

/// The fewest control points a channel needs to be smoothed through its peaks (thesis A.2:
/// "when there are more than 3 peaks create a spline").
inline constexpr std::size_t min_peak_knots = 4;

/// The control points of one channel: the frames find_peaks() returns (ends, extremes, turning
/// points), plus, in every gap between two of them longer than `max_gap` frames, evenly spaced
/// frames no more than `max_gap` apart (`max_gap` ≤ 0: none).
inline std::vector<Index> peak_knots(const Eigen::Ref<const Vector>& channel,
                                     double min_prominence, double max_gap) {
  PeakParams pp;
  pp.endpoints = true;
  pp.turning_points = true;
  pp.min_prominence = min_prominence;
  const std::vector<Peak> peaks = find_peaks(channel, pp);
  std::vector<Index> knots;
  knots.reserve(peaks.size());
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    if (i > 0 && max_gap > 0.0) {
      const Index from = peaks[i - 1].frame, gap = peaks[i].frame - from;
      const auto pieces = static_cast<Index>(std::ceil(static_cast<double>(gap) / max_gap));
      for (Index k = 1; k < pieces; ++k) {
        const Index frame = from + static_cast<Index>(std::lround(
                                       static_cast<double>(gap * k) / static_cast<double>(pieces)));
        if (frame > knots.back() && frame < peaks[i].frame) knots.push_back(frame);
      }
    }
    if (knots.empty() || peaks[i].frame > knots.back()) knots.push_back(peaks[i].frame);
  }
  return knots;
}

/// Smooths one channel through its control points (peak_knots(); thesis 5.1.5, A.2): the
/// penalised regression spline (duet::SmoothingSpline, penalty `lambda`, abscissae in seconds)
/// fitted to the channel's values there, evaluated at every frame. A channel with fewer than
/// min_peak_knots control points is left unchanged.
inline void smooth_through_peaks(Eigen::Ref<Vector> channel, double period,
                                 double min_prominence, double max_gap_seconds, double lambda) {
  const std::vector<Index> knots = peak_knots(channel, min_prominence, max_gap_seconds / period);
  if (knots.size() < min_peak_knots) return;
  std::vector<double> x(knots.size()), y(knots.size());
  for (std::size_t i = 0; i < knots.size(); ++i) {
    x[i] = static_cast<double>(knots[i]) * period;
    y[i] = channel[knots[i]];
  }
  const SmoothingSpline spline(x, y, lambda);
  for (Index t = 0; t < channel.size(); ++t) channel[t] = spline(static_cast<double>(t) * period);
}

/// Smooths one channel with the penalised regression spline fitted to all its frames.
inline void smooth_all_frames(Eigen::Ref<Vector> channel, double period, double lambda) {
  if (channel.size() < 2) return;
  std::vector<double> x(static_cast<std::size_t>(channel.size()));
  std::vector<double> y(x.size());
  for (Index t = 0; t < channel.size(); ++t) {
    x[static_cast<std::size_t>(t)] = static_cast<double>(t) * period;
    y[static_cast<std::size_t>(t)] = channel[t];
  }
  const SmoothingSpline spline(x, y, lambda);
  for (Index t = 0; t < channel.size(); ++t) channel[t] = spline(x[static_cast<std::size_t>(t)]);
}

/// Runs smooth_through_peaks() on every channel the body does not exclude.
inline void smooth_every_channel(Recording& r, const JointMap& body, double min_prominence,
                                 double max_gap_seconds, double lambda) {
  Vector row(r.size());
  for (Index c = 0; c < r.dimension(); ++c) {
    if (emotion_excluded(body, c)) continue;
    row = r.frames.row(c).transpose();
    smooth_through_peaks(row, r.frame_period, min_prominence, max_gap_seconds, lambda);
    r.frames.row(c) = row.transpose();
  }
}

/// Throws unless `value` is finite (and, with `non_negative`, ≥ 0).
inline void require_emotion_number(double value, bool non_negative, const char* where,
                                   const char* field, const char* unit) {
  require(std::isfinite(value) && (!non_negative || value >= 0.0), where, "Params::", field,
          " is ", value, " (expected a finite ", unit, non_negative ? " >= 0)" : ")");
}

/// Throws unless a penalised spline's λ is finite and ≥ 0, or negative for a GCV choice.
inline void require_lambda(double value, const char* where, const char* field) {
  require(!std::isnan(value) && std::isfinite(value), where, "Params::", field, " is ", value,
          " (expected a finite penalty >= 0, or negative to choose it by GCV)");
}

}  // namespace detail

/// @brief Sadness after Wallbott (thesis 5.2.2, A.2): a lowered gaze, slow head movement, the
/// back bowed forward, the arms hanging lower, and every joint's motion slowed and smoothed.
///
/// In this order, on every channel the body does not exclude:
/// 1. **Movement speed.** With `Params::smooth`, every channel is replaced by a penalised
///    regression spline (duet::SmoothingSpline, penalty `Params::smoothing_lambda`, abscissae
///    in seconds) through its control points: its first and last frame, its extremes, and
///    between two consecutive extremes the frame of steepest slope (duet::find_peaks with
///    `Params::min_prominence`; thesis A.2), plus, wherever two of them are more than
///    `Params::max_knot_gap` seconds apart, evenly spaced frames that close the gap. Motion
///    that swings less than `min_prominence` (sensor noise, small idle sway) is smoothed away
///    and the penalty rounds the fastest swings, so the motion is slower and lethargic while
///    the behaviour stays the same. (The gap knots matter: a natural cubic through the peaks
///    alone swings far past a long rest before a fast strike, measured up to 2.5 rad on the
///    defense take; with knots at most 0.25 s apart it leaves the channel's recorded range by
///    at most 0.04 rad.) A channel with fewer than four control points (thesis A.2: "more than
///    3 peaks") stays as it is.
/// 2. **Gaze.** On every channel of duet::Role::HeadPitch the role value v (+ = looking down)
///    becomes min(v + `head_pitch_offset`, max(v, `max_head_pitch`)): the head goes down by the
///    offset but not past `max_head_pitch`, and a head already further down stays where it is
///    (the bound never raises the gaze). A.2 adds 0.5 and bounds at 0.25, which pins the head
///    at the bound; the defaults (0.3, bounded at 0.45, below the Nao's 0.51 limit) keep the
///    head's own nod: 0.3 standing, down to the bound 0.45 in the defender's cover.
/// 3. **Head movement.** duet::Role::HeadYaw gets a slow random sway s(t) = A · Σₖ aₖ sin(2π t /
///    Pₖ + φₖ) / Σₖ aₖ of three sinusoids, A = `head_sway_amplitude`, with periods Pₖ uniform in
///    [`head_sway_min_period`, `head_sway_max_period`] seconds, phases φₖ uniform in [0, 2π)
///    and weights aₖ uniform in [0.5, 1], all drawn from `seed` (duet::Rng, uniform01()); so
///    |s| ≤ A and the same seed gives the same bits.
/// 4. **Spine.** duet::Role::TorsoPitch + `torso_pitch_offset` (bowed forward). On the Nao,
///    which has no spine, the role is both hip pitches (nao_joint_map()): the torso bends
///    forward over the legs, as the thesis's filter does (A.2: both hip pitches + 0.25).
/// 5. **Arms.** duet::Role::LeftShoulderPitch and duet::Role::RightShoulderPitch
///    − `shoulder_pitch_offset` (the arms hang lower; A.2: both shoulder pitches + 0.25 on the
///    Nao, whose shoulder pitch grows downwards).
///
/// Finally excluded channels are restored bit for bit and every other channel is clamped into
/// its position limits (so the result never leaves them). A role the skeleton does not bind is
/// skipped: both presets bind all the roles used here (the Kinect-style skeleton's TorsoPitch
/// is its spine pitch).
///
/// @par Complexity
/// apply: O(D·T·log T) for D channels and T frames (a smoothing spline through at most T
/// control points per channel, O(p) to fit and O(log p) per evaluated frame); O(T·D) without
/// smoothing.
/// @ingroup filters
class Sadness : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults (the thesis's offsets, A.2).
  struct Params {
    JointMap body = nao_joint_map();  ///< the skeleton: roles, limits, exclusions
    double head_pitch_offset = 0.3;   ///< added to HeadPitch (looks down), rad, ≥ 0 (A.2: 0.5)
    double max_head_pitch = 0.45;     ///< HeadPitch value the offset stops at, rad (finite)
    double head_sway_amplitude = 0.08;  ///< peak of the HeadYaw sway, rad, ≥ 0 (0 = none)
    double head_sway_min_period = 2.0;  ///< shortest sway period, s, > 0
    double head_sway_max_period = 6.0;  ///< longest sway period, s, ≥ head_sway_min_period
    double torso_pitch_offset = 0.25;   ///< added to TorsoPitch (bows forward), rad, ≥ 0 (A.2)
    double shoulder_pitch_offset = 0.25;  ///< taken from the shoulder pitches, rad, ≥ 0 (A.2)
    bool smooth = true;                 ///< smooth every channel through its peaks
    double smoothing_lambda = 0.001;    ///< the spline's penalty, s³, ≥ 0 (0 interpolates; < 0: GCV)
    double min_prominence = 0.05;       ///< swings smaller than this are not control points, ≥ 0
    double max_knot_gap = 0.25;          ///< control points at most this far apart, s (0 = only peaks)
    std::uint64_t seed = 1;             ///< seed of the head sway
  };

  /// @brief The defaults, on the Nao.
  Sadness() : Sadness(Params{}) {}

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Sadness(const Params& params) : params_(params) {
    constexpr const char* where = "Sadness::Sadness";
    detail::require_emotion_number(params.head_pitch_offset, true, where, "head_pitch_offset",
                                   "angle");
    detail::require_emotion_number(params.max_head_pitch, false, where, "max_head_pitch",
                                   "angle");
    detail::require_emotion_number(params.head_sway_amplitude, true, where,
                                   "head_sway_amplitude", "angle");
    detail::require(std::isfinite(params.head_sway_min_period) &&
                        params.head_sway_min_period > 0.0,
                    where, "Params::head_sway_min_period is ", params.head_sway_min_period,
                    " (expected a finite number of seconds > 0)");
    detail::require(std::isfinite(params.head_sway_max_period) &&
                        params.head_sway_max_period >= params.head_sway_min_period,
                    where, "Params::head_sway_max_period is ", params.head_sway_max_period,
                    " (expected a finite number of seconds >= head_sway_min_period, ",
                    params.head_sway_min_period, ")");
    detail::require_emotion_number(params.torso_pitch_offset, true, where, "torso_pitch_offset",
                                   "angle");
    detail::require_emotion_number(params.shoulder_pitch_offset, true, where,
                                   "shoulder_pitch_offset", "angle");
    detail::require_lambda(params.smoothing_lambda, where, "smoothing_lambda");
    detail::require_emotion_number(params.min_prominence, true, where, "min_prominence",
                                   "amount");
    detail::require_emotion_number(params.max_knot_gap, true, where, "max_knot_gap",
                                   "number of seconds");
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @brief The head sway added to HeadYaw, on every frame.
  /// @param frames the frame count T
  /// @param frame_period seconds between frames, > 0
  /// @return T values s(t · frame_period), each within ± head_sway_amplitude
  [[nodiscard]] Vector head_sway(Index frames, double frame_period) const {
    constexpr int components = 3;
    Rng rng(params_.seed);
    double period[components], phase[components], weight[components];
    for (int k = 0; k < components; ++k) {
      const double u = uniform01(rng);
      period[k] = params_.head_sway_min_period +
                  u * (params_.head_sway_max_period - params_.head_sway_min_period);
      phase[k] = 2.0 * std::numbers::pi * uniform01(rng);
      weight[k] = 0.5 + 0.5 * uniform01(rng);
    }
    const double total = weight[0] + weight[1] + weight[2];
    Vector s(frames);
    for (Index t = 0; t < frames; ++t) {
      const double seconds = static_cast<double>(t) * frame_period;
      double sum = 0.0;
      for (int k = 0; k < components; ++k)
        sum += weight[k] * std::sin(2.0 * std::numbers::pi * seconds / period[k] + phase[k]);
      s[t] = params_.head_sway_amplitude * sum / total;
    }
    return s;
  }

  /// @brief Makes a recording sad.
  /// @param recording the body's channels (names too, if both name them), finite
  /// @return the sad recording, within the body's limits
  /// @throws duet::InvalidArgument if the recording is malformed or does not fit the body
  [[nodiscard]] Recording apply(const Recording& recording) const {
    const JointMap& body = params_.body;
    detail::require_body(recording, body, "Sadness::apply");
    Recording out = recording;
    if (params_.smooth)
      detail::smooth_every_channel(out, body, params_.min_prominence, params_.max_knot_gap,
                                   params_.smoothing_lambda);
    const double offset = params_.head_pitch_offset, bound = params_.max_head_pitch;
    detail::change_role(out.frames, body, Role::HeadPitch, [offset, bound](double v, Index) {
      return std::min(v + offset, std::max(v, bound));
    });
    if (params_.head_sway_amplitude > 0.0) {
      const Vector sway = head_sway(out.size(), out.frame_period);
      detail::change_role(out.frames, body, Role::HeadYaw,
                          [&sway](double v, Index t) { return v + sway[t]; });
    }
    detail::add_to_role(out.frames, body, Role::TorsoPitch, params_.torso_pitch_offset);
    detail::add_to_role(out.frames, body, Role::LeftShoulderPitch, -params_.shoulder_pitch_offset);
    detail::add_to_role(out.frames, body, Role::RightShoulderPitch,
                        -params_.shoulder_pitch_offset);
    detail::finish_joint_filter(recording, out, body);
    return out;
  }

 /// @cond internal
  static constexpr std::string_view serial_name = "Sadness";  // @ref page_model_files
  // The settings; reading rebuilds the filter through its constructor.
  template <class Archive>
  void serialize(Archive& ar) {
    Params& p = params_;
    ar(p.body, p.head_pitch_offset, p.max_head_pitch, p.head_sway_amplitude,
       p.head_sway_min_period, p.head_sway_max_period, p.torso_pitch_offset,
       p.shoulder_pitch_offset, p.smooth, p.smoothing_lambda, p.min_prominence, p.max_knot_gap,
       p.seed);
    if constexpr (Archive::loading) ar.validate([&] { *this = Sadness(params_); });
  }
  /// @endcond

 private:
  Params params_;
};

static_assert(TrajectoryFilter<Sadness>);

/// @brief Happiness after Wallbott (thesis 5.2.1): the head upright with its motion flattened,
/// the back straight, the arms a little wider, and smooth, curved motion.
///
/// In this order, on every channel the body does not exclude:
/// 1. **Curved motion.** With `Params::smooth`, every channel goes through its extremes and
///    turning points as in duet::Sadness step 1, with its own `smoothing_lambda` (default 0:
///    an interpolating spline, which keeps the swings and rounds the path between them, the
///    arcs of 5.1.5) and `min_prominence`.
/// 2. **Neck.** Every channel of duet::head_roles (HeadYaw, HeadPitch) is replaced by the
///    penalised regression spline through all its frames with the large penalty `head_lambda`
///    (thesis 5.2.1: "a penalized regression spline is used to flatten recorded neck angles").
/// 3. **Gaze.** On every channel of duet::Role::HeadPitch the role value v becomes
///    clamp(v + `head_pitch_weight` · (`head_pitch_target` − v), target − `head_pitch_range`,
///    target + `head_pitch_range`): the head is drawn towards the upright target and never
///    leaves the band around it (within the channel's limits).
/// 4. **Back.** Every channel of duet::Role::TorsoPitch and duet::Role::TorsoRoll that is not
///    also bound to a leg role (duet::leg_roles) is scaled by 1 − `straighten` (towards 0,
///    upright). On the Kinect-style skeleton these are the spine's pitch and roll. On the Nao
///    TorsoPitch is bound only to the hip pitches, which are legs: they are left alone, so a
///    defender's crouch survives (a hip is no spine, and straightening it would stand the robot
///    up), and the Nao has no TorsoRoll; the step changes nothing there.
/// 5. **Arms.** duet::Role::LeftShoulderRoll and duet::Role::RightShoulderRoll
///    + `shoulder_roll_offset` (outwards, "the arms resting wide open on the side").
///
/// Finally excluded channels are restored bit for bit and every other channel is clamped into
/// its position limits. A role the skeleton does not bind is skipped.
///
/// @par Complexity
/// apply: O(D·T·log T) for the peak splines (as duet::Sadness) plus, per head channel, the
/// smoothing spline through all T frames: O(T) to fit, O(log T) per frame.
/// @ingroup filters
class Happiness : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    JointMap body = nao_joint_map();  ///< the skeleton: roles, limits, exclusions
    double head_lambda = 10.0;        ///< penalty of the head channels' spline, ≥ 0 (< 0: GCV)
    double head_pitch_target = -0.1;  ///< the upright HeadPitch value, rad (slightly up)
    double head_pitch_weight = 0.75;  ///< how far towards the target, [0, 1]
    double head_pitch_range = 0.1;    ///< HeadPitch stays within target ± this, rad, ≥ 0
    double straighten = 1.0;          ///< fraction of the spine's pitch and roll removed, [0, 1]
    double shoulder_roll_offset = 0.1;  ///< added to the shoulder rolls (outwards), rad, ≥ 0
    bool smooth = true;               ///< smooth every channel through its peaks
    double smoothing_lambda = 0.0;    ///< that spline's penalty, s³, ≥ 0 (0 interpolates; < 0: GCV)
    double min_prominence = 0.05;     ///< swings smaller than this are not control points, ≥ 0
    double max_knot_gap = 0.25;        ///< control points at most this far apart, s (0 = only peaks)
  };

  /// @brief The defaults, on the Nao.
  Happiness() : Happiness(Params{}) {}

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Happiness(const Params& params) : params_(params) {
    constexpr const char* where = "Happiness::Happiness";
    detail::require_lambda(params.head_lambda, where, "head_lambda");
    detail::require_emotion_number(params.head_pitch_target, false, where, "head_pitch_target",
                                   "angle");
    detail::require(params.head_pitch_weight >= 0.0 && params.head_pitch_weight <= 1.0, where,
                    "Params::head_pitch_weight is ", params.head_pitch_weight,
                    " (expected 0 to 1)");
    detail::require_emotion_number(params.head_pitch_range, true, where, "head_pitch_range",
                                   "angle");
    detail::require(params.straighten >= 0.0 && params.straighten <= 1.0, where,
                    "Params::straighten is ", params.straighten, " (expected 0 to 1)");
    detail::require_emotion_number(params.shoulder_roll_offset, true, where,
                                   "shoulder_roll_offset", "angle");
    detail::require_lambda(params.smoothing_lambda, where, "smoothing_lambda");
    detail::require_emotion_number(params.min_prominence, true, where, "min_prominence",
                                   "amount");
    detail::require_emotion_number(params.max_knot_gap, true, where, "max_knot_gap",
                                   "number of seconds");
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @brief Makes a recording happy.
  /// @param recording the body's channels (names too, if both name them), finite
  /// @return the happy recording, within the body's limits
  /// @throws duet::InvalidArgument if the recording is malformed or does not fit the body
  [[nodiscard]] Recording apply(const Recording& recording) const {
    const JointMap& body = params_.body;
    detail::require_body(recording, body, "Happiness::apply");
    Recording out = recording;
    if (params_.smooth)
      detail::smooth_every_channel(out, body, params_.min_prominence, params_.max_knot_gap,
                                   params_.smoothing_lambda);
    const std::vector<bool> head = detail::channels_of_roles(body, head_roles);
    Vector row(out.size());
    for (Index c = 0; c < out.dimension(); ++c) {
      const auto i = static_cast<std::size_t>(c);  // an empty body has no head
      if (i >= head.size() || !head[i] || detail::emotion_excluded(body, c)) continue;
      row = out.frames.row(c).transpose();
      detail::smooth_all_frames(row, out.frame_period, params_.head_lambda);
      out.frames.row(c) = row.transpose();
    }
    const double target = params_.head_pitch_target, weight = params_.head_pitch_weight,
                 range = params_.head_pitch_range;
    detail::change_role(out.frames, body, Role::HeadPitch, [=](double v, Index) {
      return std::clamp(v + weight * (target - v), target - range, target + range);
    });
    const std::vector<bool> legs = detail::channels_of_roles(body, leg_roles);
    const double keep = 1.0 - params_.straighten;
    for (const Role spine : {Role::TorsoPitch, Role::TorsoRoll})
      detail::change_role(out.frames, body, spine, [keep](double v, Index) { return keep * v; },
                          &legs);
    detail::add_to_role(out.frames, body, Role::LeftShoulderRoll, params_.shoulder_roll_offset);
    detail::add_to_role(out.frames, body, Role::RightShoulderRoll, params_.shoulder_roll_offset);
    detail::finish_joint_filter(recording, out, body);
    return out;
  }

 /// @cond internal
  static constexpr std::string_view serial_name = "Happiness";  // @ref page_model_files
  // The settings; reading rebuilds the filter through its constructor.
  template <class Archive>
  void serialize(Archive& ar) {
    Params& p = params_;
    ar(p.body, p.head_lambda, p.head_pitch_target, p.head_pitch_weight, p.head_pitch_range,
       p.straighten, p.shoulder_roll_offset, p.smooth, p.smoothing_lambda, p.min_prominence,
       p.max_knot_gap);
    if constexpr (Archive::loading) ar.validate([&] { *this = Happiness(params_); });
  }
  /// @endcond

 private:
  Params params_;
};

static_assert(TrajectoryFilter<Happiness>);

/// @brief Anger after Wallbott (thesis 5.2.3): hectic, trembling motion, the feet planted, the
/// head held up and the chest expanded.
///
/// First the posture, on channels neither excluded nor planted: on duet::Role::HeadPitch the
/// role value v becomes max(v − `head_raise`, min(v, `head_pitch_bound`)), the head goes up by
/// `head_raise` but not above `head_pitch_bound`, and a head already higher stays; the
/// shoulder rolls (duet::Role::LeftShoulderRoll, duet::Role::RightShoulderRoll) get
/// + `shoulder_roll_offset` (outwards: the chest expands).
///
/// Then the motion. "Joint angle changes between time steps are increased": every channel c
/// that is neither excluded nor planted becomes
///
///     y = clamp(p + (g − 1) · (p − m), lower, upper),
///
/// where p is the channel after the posture step, m its zero-phase trend (an exponential
/// smoother with time constant `trend_seconds`, run forwards, then backwards over the forward
/// pass), clamp the channel's position limits, and the gain g ∈ [1, `max_gain`] is found by
/// bisection so that the channel's mean absolute velocity is `factor` times the recorded one:
/// mean|Δy| = factor · mean|Δx|. So every such channel moves exactly `factor` times as fast on
/// average (to the bisection's 1e-12 relative precision) unless even `max_gain` cannot get
/// there within the limits, in which case it takes `max_gain`. What is amplified is the motion
/// faster than the trend: trembling and the sharp starts and stops of strikes (each start
/// dips back a little first and each stop overshoots, then returns). The posture cannot drift:
/// y − p = (g − 1)(p − m) is bounded by (g − 1) times the channel's largest departure from its
/// trend, and returns to 0 whenever the channel rests. A channel that does not move (mean|Δx| =
/// 0), and every channel at `factor` 1, is left as the posture step made it. Near a limit the
/// clamp can cap the speed: measured on the defense take at factor 2, the Nao's elbow rolls
/// (bent to −1.42 of a −1.54 limit in the cover) reach only 1.84 and 1.73 times their speed,
/// with g = `max_gain`; at factor 1.5 every channel reaches it.
///
/// Channels bound to a role in `planted` (by default duet::leg_roles: hips, knees and ankles,
/// so both feet stay planted on the ground as the thesis's filter keeps them) are returned
/// exactly as recorded (clamped into their limits like every channel, which changes nothing
/// in a recording that respects them). On the Nao, TorsoPitch is the hip pitches and so is
/// planted too. Excluded channels are restored bit for bit. A role the skeleton does not bind
/// is skipped.
///
/// @par Complexity
/// apply: O(T·D·k) for T frames, D channels and k ≤ 200 bisection steps.
/// @ingroup filters
class Anger : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    JointMap body = nao_joint_map();  ///< the skeleton: roles, limits, exclusions
    double factor = 1.5;              ///< mean absolute velocity multiplier, ≥ 1
    double trend_seconds = 0.25;      ///< time constant of the trend, s, > 0
    double max_gain = 6.0;            ///< largest gain g on the motion faster than the trend, ≥ factor
    /// roles whose channels stay as recorded (the feet planted); default duet::leg_roles
    std::vector<Role> planted = std::vector<Role>(leg_roles.begin(), leg_roles.end());
    double head_raise = 0.1;          ///< taken from HeadPitch (head up), rad, ≥ 0 (0 = off)
    double head_pitch_bound = -0.2;   ///< HeadPitch value the raise stops at, rad (finite)
    double shoulder_roll_offset = 0.1;  ///< added to the shoulder rolls (chest out), rad, ≥ 0
  };

  /// @brief The defaults, on the Nao.
  Anger() : Anger(Params{}) {}

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Anger(const Params& params) : params_(params) {
    constexpr const char* where = "Anger::Anger";
    detail::require(std::isfinite(params.factor) && params.factor >= 1.0, where,
                    "Params::factor is ", params.factor, " (expected a finite factor >= 1)");
    detail::require(std::isfinite(params.trend_seconds) && params.trend_seconds > 0.0, where,
                    "Params::trend_seconds is ", params.trend_seconds,
                    " (expected a finite number of seconds > 0)");
    detail::require(std::isfinite(params.max_gain) && params.max_gain >= params.factor, where,
                    "Params::max_gain is ", params.max_gain, " (expected a finite gain >= factor, ",
                    params.factor, ")");
    detail::require_emotion_number(params.head_raise, true, where, "head_raise", "angle");
    detail::require_emotion_number(params.head_pitch_bound, false, where, "head_pitch_bound",
                                   "angle");
    detail::require_emotion_number(params.shoulder_roll_offset, true, where,
                                   "shoulder_roll_offset", "angle");
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @brief Makes a recording angry.
  /// @param recording the body's channels (names too, if both name them), finite
  /// @return the angry recording, within the body's limits, planted channels as recorded
  /// @throws duet::InvalidArgument if the recording is malformed or does not fit the body
  [[nodiscard]] Recording apply(const Recording& recording) const {
    const JointMap& body = params_.body;
    detail::require_body(recording, body, "Anger::apply");
    const std::vector<bool> planted = planted_channels(recording.dimension());
    Recording out = recording;
    const double raise = params_.head_raise, bound = params_.head_pitch_bound;
    detail::change_role(
        out.frames, body, Role::HeadPitch,
        [raise, bound](double v, Index) { return std::max(v - raise, std::min(v, bound)); },
        &planted);
    detail::add_to_role(out.frames, body, Role::LeftShoulderRoll, params_.shoulder_roll_offset,
                        &planted);
    detail::add_to_role(out.frames, body, Role::RightShoulderRoll, params_.shoulder_roll_offset,
                        &planted);
    const double alpha = 1.0 - std::exp(-recording.frame_period / params_.trend_seconds);
    const Index frames = out.size();
    Vector p(frames), h(frames), y(frames);
    for (Index c = 0; c < out.dimension(); ++c) {
      if (planted[static_cast<std::size_t>(c)] || detail::emotion_excluded(body, c)) continue;
      if (frames < 2 || params_.factor == 1.0) continue;
      double recorded = 0.0;
      for (Index t = 1; t < frames; ++t)
        recorded += std::abs(recording.frames(c, t) - recording.frames(c, t - 1));
      if (!(recorded > 0.0)) continue;
      p = out.frames.row(c).transpose();
      // Zero-phase trend: forwards, then backwards over the forward pass.
      h[0] = p[0];
      for (Index t = 1; t < frames; ++t) h[t] = h[t - 1] + alpha * (p[t] - h[t - 1]);
      for (Index t = frames - 2; t >= 0; --t) h[t] = h[t + 1] + alpha * (h[t] - h[t + 1]);
      for (Index t = 0; t < frames; ++t) h[t] = p[t] - h[t];
      const ChannelLimit limit =
          body.size() != 0 ? body.limit(c) : ChannelLimit{};
      const double g = gain(p, h, limit, params_.factor * recorded);
      for (Index t = 0; t < frames; ++t)
        y[t] = std::clamp(p[t] + (g - 1.0) * h[t], limit.lower, limit.upper);
      out.frames.row(c) = y.transpose();
    }
    for (Index c = 0; c < out.dimension(); ++c)
      if (planted[static_cast<std::size_t>(c)]) out.frames.row(c) = recording.frames.row(c);
    detail::finish_joint_filter(recording, out, body);
    return out;
  }

  /// @cond internal
  static constexpr std::string_view serial_name = "Anger";  // @ref page_model_files
  // The settings; reading rebuilds the filter through its constructor.
  template <class Archive>
  void serialize(Archive& ar) {
    Params& p = params_;
    ar(p.body, p.factor, p.trend_seconds, p.max_gain);
    detail::archive_roles(ar, p.planted);
    ar(p.head_raise, p.head_pitch_bound, p.shoulder_roll_offset);
    if constexpr (Archive::loading) ar.validate([&] { *this = Anger(params_); });
  }
  /// @endcond

  /// @brief The planted channels: those bound to a role in `Params::planted`.
  /// @param channels the channel count (used when the body is empty, which plants nothing)
  /// @return one flag per channel
  [[nodiscard]] std::vector<bool> planted_channels(Index channels) const {
    if (params_.body.size() == 0) return std::vector<bool>(static_cast<std::size_t>(channels), false);
    return detail::channels_of_roles(params_.body, params_.planted);
  }

 private:
  // Sum of |Δ clamp(p + k·h)| over the frames.
  static double travel(const Vector& p, const Vector& h, double k, const ChannelLimit& l) {
    double sum = 0.0;
    double previous = std::clamp(p[0] + k * h[0], l.lower, l.upper);
    for (Index t = 1; t < p.size(); ++t) {
      const double v = std::clamp(p[t] + k * h[t], l.lower, l.upper);
      sum += std::abs(v - previous);
      previous = v;
    }
    return sum;
  }

  // The gain g in [1, max_gain] whose travel is `target` (bisection: travel is continuous in g).
  double gain(const Vector& p, const Vector& h, const ChannelLimit& l, double target) const {
    double lo = 1.0, hi = params_.max_gain;
    if (travel(p, h, lo - 1.0, l) >= target) return lo;
    if (travel(p, h, hi - 1.0, l) <= target) return hi;
    for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      (travel(p, h, mid - 1.0, l) < target ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

  Params params_;
};

static_assert(TrajectoryFilter<Anger>);

}  // namespace duet
