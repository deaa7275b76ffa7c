#pragma once

/// @file
/// @brief duet::SecondaryAction: chosen joints of another recording blended into a behaviour
/// with an influence that rises smoothly and then decays to nothing (thesis 5.1.6).

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/filter.hpp>
#include <duet/robot/joint_map.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace duet {

/// @brief Adds a secondary action: chosen channels of another recording (the *source*) are
/// blended into the primary recording with an influence that rises smoothly, then decays.
///
/// On every channel bound to one of `Params::roles` (through `Params::body`),
///
///     x'(t) = x(t) + w(t) · (s(t) − x(t)),
///
/// where x is the primary recording, s the source and w = weight(). Every other channel is
/// left bit for bit as it was. The weight is
///
///     w(t) = influence · rise(t) · decay(t),
///     rise(t)  = S((t − start_seconds) / blend_seconds),
///     decay(t) = 1 − S((t − start_seconds − blend_seconds) / decay_seconds),
///
/// with the smooth step S(u) = 3u² − 2u³ on [0, 1] (0 below, 1 above): w is 0 until
/// `start_seconds`, rises to `influence` over `blend_seconds` with zero slope at both ends,
/// then falls back to 0 over `decay_seconds`, again with zero slope at both ends, and stays 0.
/// With both durations > 0 the blend is C¹ (continuous, with a continuous slope), the cubic
/// blend the thesis combines both behaviours with; a duration of 0 makes that edge a step. The
/// thesis's relation of one to five is `influence` = 0.2 (the default).
///
/// Both recordings run on one clock from their first frame: frame t of the primary, at
/// t·frame_period seconds, meets the source at the same number of seconds, linearly
/// interpolated between the source's frames (the source may have another frame period). A
/// source that ends early ends the action at its last frame: w is 0 after it, a step if the
/// influence has not decayed by then (choose start + blend + decay within the source's length
/// to avoid it). Channels excluded in the body (duet::JointMap::exclude) stay untouched, and
/// the result is clamped into the body's position limits (a blend of two values inside the
/// limits is inside them already, since 0 ≤ w ≤ 1).
///
/// @par Complexity
/// apply: O(T·c) for T frames and c chosen channels, plus O(T·D) for the limits.
/// @ingroup filters
class SecondaryAction : public Pipeable {
 public:
  /// @brief Settings; the defaults are valid and choose no channel (the filter then changes
  /// nothing).
  struct Params {
    JointMap body = nao_joint_map();  ///< the skeleton: binds the roles, limits, exclusions
    Recording source{};               ///< the secondary action; body's channel count (if roles)
    std::vector<Role> roles{};        ///< the roles whose channels take the action; none = off
    double influence = 0.2;           ///< the peak of w, [0, 1]; 0.2 is the thesis's 1:5
    double start_seconds = 0.0;       ///< when the rise begins, ≥ 0
    double blend_seconds = 0.5;       ///< how long w takes to rise to `influence`, ≥ 0
    double decay_seconds = 3.0;       ///< how long w then takes to fall back to 0, ≥ 0
  };

  /// @brief The default filter: no roles, so it changes nothing.
  SecondaryAction() = default;

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field: a number out of range, a role the
  ///         body does not bind, or (with roles) an empty or malformed source, or a source
  ///         whose channels differ from the body's in count or names
  explicit SecondaryAction(const Params& params) : params_(params) {
    constexpr const char* where = "SecondaryAction::SecondaryAction";
    const auto require_seconds = [](double value, const char* field) {
      detail::require(std::isfinite(value) && value >= 0.0, "SecondaryAction::SecondaryAction",
                      "Params::", field, " is ", value,
                      " (expected a finite number of seconds >= 0)");
    };
    detail::require(std::isfinite(params.influence) && params.influence >= 0.0 &&
                        params.influence <= 1.0,
                    where, "Params::influence is ", params.influence, " (expected 0 to 1)");
    require_seconds(params.start_seconds, "start_seconds");
    require_seconds(params.blend_seconds, "blend_seconds");
    require_seconds(params.decay_seconds, "decay_seconds");
    if (params.roles.empty()) return;
    for (std::size_t i = 0; i < params.roles.size(); ++i) {
      const std::vector<RoleBinding> bound = params.body.find(params.roles[i]);
      detail::require(!bound.empty(), where, "Params::roles[", i, "] is ",
                      role_name(params.roles[i]),
                      ", which Params::body does not bind (expected a role of this skeleton)");
      for (const RoleBinding& b : bound) channels_.push_back(b.channel);
    }
    std::sort(channels_.begin(), channels_.end());
    channels_.erase(std::unique(channels_.begin(), channels_.end()), channels_.end());
    const Recording& s = params.source;
    detail::require_recording(s, where, "Params::source");
    detail::require(s.dimension() == params.body.size(), where, "Params::source has ",
                    s.dimension(), " channels but Params::body has ", params.body.size(),
                    " (expected a recording of the same skeleton)");
    if (!s.channels.empty())
      for (Index c = 0; c < s.dimension(); ++c)
        detail::require(s.channels[static_cast<std::size_t>(c)] ==
                            params.body.channels()[static_cast<std::size_t>(c)],
                        where, "Params::source's channel ", c, " is \"",
                        s.channels[static_cast<std::size_t>(c)], "\" but Params::body's is \"",
                        params.body.channels()[static_cast<std::size_t>(c)],
                        "\" (expected the same order)");
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @return the channels that take the action: every channel bound to a chosen role, in
  /// increasing order, each once (empty without roles).
  [[nodiscard]] const std::vector<Index>& channels() const noexcept { return channels_; }

  /// @brief The blend weight w at a time: influence · rise · decay, 0 before `start_seconds`,
  /// after the decay, and after the source's last frame (so always 0 without a source).
  /// @param seconds the time since the first frame
  /// @return w, in [0, influence]
  /// @rtsafe
  [[nodiscard]] double weight(double seconds) const noexcept {
    const Params& p = params_;
    if (!(seconds >= p.start_seconds) || seconds > source_end()) return 0.0;
    const double risen = seconds - p.start_seconds;
    const double rise = p.blend_seconds > 0.0 ? smooth_step(risen / p.blend_seconds)
                                              : 1.0;
    const double decaying = risen - p.blend_seconds;
    double decay = 1.0;
    if (decaying > 0.0)
      decay = p.decay_seconds > 0.0 ? 1.0 - smooth_step(decaying / p.decay_seconds) : 0.0;
    return p.influence * rise * decay;
  }

  /// @brief Blends the source's chosen channels into `recording`.
  /// @param recording the primary recording: the body's channels (names too, if both name
  ///        them); with roles, as many channels as the source
  /// @return the recording with the secondary action added
  /// @throws duet::InvalidArgument for a malformed recording or one that does not fit the body
  ///         or the source
  [[nodiscard]] Recording apply(const Recording& recording) const {
    constexpr const char* where = "SecondaryAction::apply";
    detail::require_body(recording, params_.body, where);
    Recording out = recording;
    if (!channels_.empty()) {
      const Recording& s = params_.source;
      detail::require(recording.dimension() == s.dimension(), where, "recording has ",
                      recording.dimension(), " channels but Params::source has ", s.dimension(),
                      " (expected the same skeleton)");
      const Index last = s.size() - 1;
      const bool same_clock = s.frame_period == recording.frame_period;
      for (Index t = 0; t < out.size(); ++t) {
        const double seconds = static_cast<double>(t) * recording.frame_period;
        const double w = weight(seconds);
        if (w == 0.0) continue;
        Index left = t;
        double fraction = 0.0;
        if (!same_clock) {
          const double position =
              std::min(seconds / s.frame_period, static_cast<double>(last));
          left = std::min<Index>(static_cast<Index>(position), last);
          fraction = position - static_cast<double>(left);
        }
        left = std::min(left, last);
        const Index right = std::min<Index>(left + 1, last);
        for (const Index c : channels_) {
          const double source = fraction == 0.0 ? s.frames(c, left)
                                                : s.frames(c, left) +
                                                      fraction * (s.frames(c, right) -
                                                                  s.frames(c, left));
          const double x = recording.frames(c, t);
          out.frames(c, t) = x + w * (source - x);
        }
      }
    }
    detail::finish_joint_filter(recording, out, params_.body);
    return out;
  }

 /// @cond internal
  static constexpr std::string_view serial_name = "SecondaryAction";  // @ref page_model_files
  // The settings, the source recording whole (frames, period, channel names, layout);
  // reading rebuilds the filter through its constructor.
  template <class Archive>
  void serialize(Archive& ar) {
    Recording& s = params_.source;
    ar(params_.body, s.frames, s.frame_period, s.channels,
       detail::enumeration(s.layout, static_cast<std::int32_t>(ChannelLayout::XyzTriples) + 1));
    detail::archive_roles(ar, params_.roles);
    ar(params_.influence, params_.start_seconds, params_.blend_seconds, params_.decay_seconds);
    if constexpr (Archive::loading) ar.validate([&] { *this = SecondaryAction(params_); });
  }
  /// @endcond

 private:
  static double smooth_step(double u) noexcept {
    if (u <= 0.0) return 0.0;
    if (u >= 1.0) return 1.0;
    return u * u * (3.0 - 2.0 * u);
  }

  /// The source's last frame, in seconds (with a rounding margin, so that a primary frame on
  /// the same clock is not cut off by t·period / period > t); negative for no source.
  double source_end() const noexcept {
    const Recording& s = params_.source;
    if (s.size() == 0) return -1.0;
    return static_cast<double>(s.size() - 1) * s.frame_period * (1.0 + 1e-12);
  }

  Params params_{};
  std::vector<Index> channels_;
};

static_assert(TrajectoryFilter<SecondaryAction>);

}  // namespace duet
