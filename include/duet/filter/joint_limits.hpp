#pragma once

/// @file
/// @brief duet::JointLimits: the safety stage that keeps every frame inside a robot's position
/// limits and, optionally, its velocity limits.

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/filter.hpp>
#include <duet/robot/joint_map.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace duet {

/// @brief Clamps every channel of a frame into its position limits, after limiting how far it
/// may move from the previous output (a frame filter, thesis 5.2: "the resulting angle values
/// have to remain within the physical constraints of the robot").
///
/// For each channel c with limits [lower, upper] and velocity limit v (duet::ChannelLimit), a
/// frame x becomes
///
///     y = clamp(x, y_prev − s, y_prev + s), s = velocity_scale · v · frame_period
///     y = clamp(y, lower, upper)
///
/// where y_prev is the previous output. The velocity step is skipped when `frame_period` is 0
/// (position limits only), on a channel whose v is infinite, and on the first frame after
/// reset(), which has no previous output. Because y_prev is itself within [lower, upper], the
/// final clamp never undoes the velocity bound: every output is within its position limits
/// and within s of the previous output.
///
/// @par The safety rule
/// JointLimits clamps **every** channel, excluded ones too (duet::JointMap::exclude). An
/// exclusion protects a channel from the shaping filters (emotions, animation principles),
/// never from the robot's limits; put JointLimits last in a chain so nothing runs after it.
///
/// A frame that is already within its limits and moves less than s per frame passes bit for
/// bit. NaN values stay NaN (duet::Session never passes one).
///
/// @par Complexity
/// apply: O(D) for D channels; no allocation.
/// @ingroup filters
class JointLimits : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults (the Nao, position limits only).
  struct Params {
    JointMap body = nao_joint_map();  ///< the skeleton whose limits apply (at least one channel)
    double frame_period = 0.0;  ///< seconds between frames, ≥ 0; 0 = no velocity limit
    double velocity_scale = 1.0;  ///< fraction of each channel's max_velocity allowed, > 0
  };

  /// @brief The Nao's position limits.
  JointLimits() : JointLimits(Params{}) {}

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit JointLimits(Params params) : params_(std::move(params)) {
    constexpr const char* where = "JointLimits::JointLimits";
    detail::require(params_.body.size() > 0, where,
                    "Params::body has 0 channels (expected the robot's joint map, e.g. "
                    "nao_joint_map())");
    detail::require(std::isfinite(params_.frame_period) && params_.frame_period >= 0.0, where,
                    "Params::frame_period is ", params_.frame_period,
                    " s (expected a finite value >= 0; 0 = no velocity limit)");
    detail::require(std::isfinite(params_.velocity_scale) && params_.velocity_scale > 0.0,
                    where, "Params::velocity_scale is ", params_.velocity_scale,
                    " (expected a finite value > 0)");
    const Index d = params_.body.size();
    step_ = Vector::Constant(d, std::numeric_limits<double>::infinity());
    lower_ = Vector(d);
    upper_ = Vector(d);
    for (Index c = 0; c < d; ++c) {
      const ChannelLimit& l = params_.body.limit(c);
      lower_[c] = l.lower;
      upper_[c] = l.upper;
      if (params_.frame_period > 0.0 && std::isfinite(l.max_velocity))
        step_[c] = params_.velocity_scale * l.max_velocity * params_.frame_period;
    }
    previous_ = Vector::Zero(d);
  }

  /// @brief Checks the frame size and starts a new take.
  /// @param dim the frame size
  /// @throws duet::InvalidArgument unless `dim` is the body's channel count
  void prepare(Index dim) {
    detail::require(dim == params_.body.size(), "JointLimits::prepare", "frames have ", dim,
                    " channels but Params::body has ", params_.body.size(),
                    " (expected the joint map of the skeleton being filtered)");
    reset();
  }

  /// @brief Starts a new take: the next frame has no previous output, so only the position
  /// limits apply to it. @rtsafe
  void reset() noexcept { has_previous_ = false; }

  /// @brief Limits one frame in place.
  /// @param x a frame of the body's channel count
  /// @pre prepare(x.size()) has succeeded
  /// @rtsafe
  void apply(FrameOut x) noexcept {
    const Index d = lower_.size();
    for (Index c = 0; c < d; ++c) {
      double y = x[c];
      if (has_previous_) y = std::clamp(y, previous_[c] - step_[c], previous_[c] + step_[c]);
      y = std::clamp(y, lower_[c], upper_[c]);
      x[c] = y;
      previous_[c] = y;
    }
    has_previous_ = true;
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @return each channel's largest change per frame (infinite where there is none).
  [[nodiscard]] const Vector& max_step() const noexcept { return step_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "JointLimits";  // @ref page_model_files
  // The settings only; reading rebuilds the filter (its state starts fresh).
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.body, params_.frame_period, params_.velocity_scale);
    if constexpr (Archive::loading) ar.validate([&] { *this = JointLimits(std::move(params_)); });
  }
  /// @endcond

 private:
  Params params_;
  Vector lower_, upper_, step_, previous_;
  bool has_previous_ = false;
};

static_assert(FrameFilter<JointLimits>);

}  // namespace duet
