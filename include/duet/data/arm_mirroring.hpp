#pragma once

/// @file
/// @brief The thesis's arm-mirroring demonstration (4.2), synthesised.

#include <duet/core/error.hpp>
#include <duet/core/random.hpp>
#include <duet/core/recording.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace duet {

/// @brief The 24 joint-angle channels of duet's Kinect-style skeleton, in radians.
/// @return the channel names, in frame order
/// @ingroup data
inline std::vector<std::string> kinect_angle_channels() {
  return {"head_pitch",       "head_yaw",        "spine_pitch",      "spine_roll",
          "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw",   "l_elbow_roll",
          "l_elbow_yaw",      "l_wrist_yaw",     "r_shoulder_pitch", "r_shoulder_roll",
          "r_shoulder_yaw",   "r_elbow_roll",    "r_elbow_yaw",      "r_wrist_yaw",
          "l_hip_pitch",      "l_hip_roll",      "l_knee_pitch",     "l_ankle_pitch",
          "r_hip_pitch",      "r_hip_roll",      "r_knee_pitch",     "r_ankle_pitch"};
}

/// @brief Settings of arm_mirroring(); all fields have valid defaults (the thesis's take).
/// @ingroup data
struct ArmMirroringParams {
  Index frames = 240;            ///< frame count; 0 = just long enough for the motion at `speed`
  double frame_period = 0.05;    ///< seconds per frame
  double speed = 1.0;            ///< motion speed factor, > 0 (2 = twice as fast)
  double amplitude_degrees = 45; ///< how far the user raises the arm, in (0, 180]
  double lag = 0.35;             ///< the responder's reaction lag in seconds at speed 1, ≥ 0
  double noise_degrees = 0.5;    ///< standard deviation of the sensor noise on every channel, ≥ 0
  double sway_degrees = 1.0;     ///< amplitude of slow idle sway on every channel, ≥ 0
  std::uint64_t seed = 7;        ///< seed of the generator
};

namespace detail {
/// Smooth 0 → 1 → 0 profile of the raise: rest, raise, hold, lower, rest (seconds at speed 1).
inline double raise_profile(double seconds) noexcept {
  constexpr double start = 1.5, raised = 4.5, hold = 6.0, lowered = 9.0;
  auto ease = [](double x) { return 0.5 - 0.5 * std::cos(std::numbers::pi * x); };
  if (seconds <= start || seconds >= lowered) return 0.0;
  if (seconds < raised) return ease((seconds - start) / (raised - start));
  if (seconds <= hold) return 1.0;
  return ease((lowered - seconds) / (lowered - hold));
}
/// Seconds (at speed 1) the whole arm-mirroring motion takes, with a rest at the end.
inline constexpr double arm_mirroring_length = 12.0;
}  // namespace detail

/// @brief Synthesises the thesis's arm-mirroring demonstration (4.2, 7.1).
///
/// The user (person A) stands still, raises the right arm sideways to about
/// `amplitude_degrees` and lowers it again; the responder (person B) mirrors it with the
/// left arm after a human reaction lag. Both bend the elbow a little as the arm rises. Every
/// channel of both people carries slow idle sway and Gaussian sensor noise, drawn from
/// `seed`. Channels are the 24 joint angles of kinect_angle_channels(), in radians; at the
/// defaults the take has 240 frames at 50 ms, as in the thesis.
/// @param params the scenario's settings
/// @return the demonstration
/// @throws duet::InvalidArgument for bad params
/// @ingroup data
inline Demonstration arm_mirroring(const ArmMirroringParams& params = {}) {
  constexpr const char* where = "arm_mirroring";
  detail::require(params.frames >= 0, where, "ArmMirroringParams::frames is ", params.frames,
                  " (expected 0 for automatic, or a positive count)");
  detail::require(std::isfinite(params.frame_period) && params.frame_period > 0.0, where,
                  "ArmMirroringParams::frame_period is ", params.frame_period,
                  " (expected seconds > 0)");
  detail::require(std::isfinite(params.speed) && params.speed > 0.0, where,
                  "ArmMirroringParams::speed is ", params.speed, " (expected a factor > 0)");
  detail::require(params.amplitude_degrees > 0.0 && params.amplitude_degrees <= 180.0, where,
                  "ArmMirroringParams::amplitude_degrees is ", params.amplitude_degrees,
                  " (expected (0, 180])");
  detail::require(std::isfinite(params.lag) && params.lag >= 0.0, where,
                  "ArmMirroringParams::lag is ", params.lag, " (expected seconds >= 0)");
  detail::require(std::isfinite(params.noise_degrees) && params.noise_degrees >= 0.0, where,
                  "ArmMirroringParams::noise_degrees is ", params.noise_degrees,
                  " (expected >= 0)");
  detail::require(std::isfinite(params.sway_degrees) && params.sway_degrees >= 0.0, where,
                  "ArmMirroringParams::sway_degrees is ", params.sway_degrees,
                  " (expected >= 0)");
  const Index frames =
      params.frames > 0
          ? params.frames
          : static_cast<Index>(std::ceil(detail::arm_mirroring_length / params.speed /
                                         params.frame_period));
  const std::vector<std::string> channels = kinect_angle_channels();
  const Index dims = static_cast<Index>(channels.size());
  constexpr double degree = std::numbers::pi / 180.0;
  Rng rng(params.seed);

  // Idle sway: a slow sinusoid per channel and person, random frequency and phase.
  struct Sway {
    double frequency, phase;
  };
  std::array<std::vector<Sway>, 2> sway;
  for (auto& person : sway)
    for (Index c = 0; c < dims; ++c)
      person.push_back({0.1 + 0.2 * uniform01(rng), 2.0 * std::numbers::pi * uniform01(rng)});

  Demonstration demo;
  for (Recording* r : {&demo.user, &demo.responder}) {
    r->frames = Matrix::Zero(dims, frames);
    r->frame_period = params.frame_period;
    r->channels = channels;
  }
  constexpr Index l_shoulder_roll = 5, l_elbow_roll = 7, r_shoulder_roll = 11, r_elbow_roll = 13;
  const double amplitude = params.amplitude_degrees * degree;
  for (Index t = 0; t < frames; ++t) {
    const double seconds = static_cast<double>(t) * params.frame_period * params.speed;
    const double a = detail::raise_profile(seconds);
    const double b = detail::raise_profile(seconds - params.lag);
    demo.user.frames(r_shoulder_roll, t) = amplitude * a;
    demo.user.frames(r_elbow_roll, t) = 0.25 * amplitude * a;
    demo.responder.frames(l_shoulder_roll, t) = amplitude * b;
    demo.responder.frames(l_elbow_roll, t) = 0.25 * amplitude * b;
    const double clock = static_cast<double>(t) * params.frame_period;
    for (std::size_t p = 0; p < 2; ++p) {
      Recording& r = p == 0 ? demo.user : demo.responder;
      for (Index c = 0; c < dims; ++c) {
        const Sway& s = sway[p][static_cast<std::size_t>(c)];
        r.frames(c, t) += params.sway_degrees * degree *
                          std::sin(2.0 * std::numbers::pi * s.frequency * clock + s.phase);
      }
    }
  }
  for (Recording* r : {&demo.user, &demo.responder})
    for (Index i = 0; i < r->frames.size(); ++i)
      r->frames.data()[i] += params.noise_degrees * degree * standard_normal(rng);
  return demo;
}

}  // namespace duet
