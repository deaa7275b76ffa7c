#pragma once

/// @file
/// @brief Building blocks of the synthetic demonstration scenarios: key-pose tracks, common
/// parameter checks, sway and noise, and the Nao's joint limits.

#include <duet/core/error.hpp>
#include <duet/core/random.hpp>
#include <duet/core/recording.hpp>
#include <duet/data/arm_mirroring.hpp>
#include <duet/robot/nao.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace duet::detail {

inline constexpr double scenario_degree = std::numbers::pi / 180.0;

/// Smooth 0 → 1 ease with zero velocity at both ends.
inline double scenario_ease(double x) noexcept {
  return 0.5 - 0.5 * std::cos(std::numbers::pi * std::clamp(x, 0.0, 1.0));
}

/// A uniform draw from [lo, hi).
inline double uniform_in(Rng& rng, double lo, double hi) noexcept {
  return lo + (hi - lo) * uniform01(rng);
}

/// One person's motion as a chain of moves between key poses: the pose is held until a
/// move starts, eases to the move's target over its duration, and is held again.
/// Moves are in chronological order and do not overlap. Times are seconds at speed 1.
struct PoseTrack {
  struct Move {
    double start;     ///< when the move begins
    double duration;  ///< how long it takes, > 0
    Vector target;    ///< the pose it ends in
  };
  Vector initial;
  std::vector<Move> moves;

  /// Appends a move; returns the time it ends.
  double move(double start, double duration, Vector target) {
    moves.push_back({start, duration, std::move(target)});
    return start + duration;
  }
  /// The time the last move ends (0 without moves).
  [[nodiscard]] double end() const noexcept {
    return moves.empty() ? 0.0 : moves.back().start + moves.back().duration;
  }
  /// Writes the pose at `seconds` into `out`.
  void sample(double seconds, Eigen::Ref<Vector> out) const {
    out = initial;
    for (const Move& m : moves) {
      if (seconds >= m.start + m.duration) {
        out = m.target;
      } else {
        if (seconds > m.start) {
          const double a = scenario_ease((seconds - m.start) / m.duration);
          for (Index c = 0; c < out.size(); ++c) out[c] += a * (m.target[c] - out[c]);
        }
        return;
      }
    }
  }
};

/// `reference + scale·(pose − reference)`: a key pose shown a little more or less fully.
inline Vector scaled_pose(const Vector& reference, const Vector& pose, double scale) {
  Vector out(pose.size());
  for (Index c = 0; c < pose.size(); ++c) out[c] = reference[c] + scale * (pose[c] - reference[c]);
  return out;
}

/// The settings every scenario shares, with the name of its Params struct for messages.
struct ScenarioCommon {
  const char* params_name;
  Index frames;
  double frame_period;
  double speed;
  double lag;
  double noise_degrees;
  double sway_degrees;
};

/// Checks the shared settings like arm_mirroring() does.
inline void require_scenario(const ScenarioCommon& p, const char* where) {
  const std::string n = p.params_name;
  require(p.frames >= 0, where, n, "::frames is ", p.frames,
          " (expected 0 for automatic, or a positive count)");
  require(std::isfinite(p.frame_period) && p.frame_period > 0.0, where, n,
          "::frame_period is ", p.frame_period, " (expected seconds > 0)");
  require(std::isfinite(p.speed) && p.speed > 0.0, where, n, "::speed is ", p.speed,
          " (expected a factor > 0)");
  require(std::isfinite(p.lag) && p.lag >= 0.0 && p.lag <= 5.0, where, n, "::lag is ", p.lag,
          " (expected seconds in [0, 5])");
  require(std::isfinite(p.noise_degrees) && p.noise_degrees >= 0.0 && p.noise_degrees <= 45.0,
          where, n, "::noise_degrees is ", p.noise_degrees, " (expected [0, 45])");
  require(std::isfinite(p.sway_degrees) && p.sway_degrees >= 0.0 && p.sway_degrees <= 45.0,
          where, n, "::sway_degrees is ", p.sway_degrees, " (expected [0, 45])");
}

/// The frame count: `frames` if positive, else the motion's length at `speed` (at least one).
inline Index scenario_frames(const ScenarioCommon& p, double motion_seconds) {
  if (p.frames > 0) return p.frames;
  return std::max<Index>(1, static_cast<Index>(std::ceil(motion_seconds / p.speed /
                                                          p.frame_period)));
}

/// Samples both tracks into `demo`, adds idle sway and sensor noise like arm_mirroring(), and
/// clamps the responder's Nao frames to the joint limits (RHipYawPitch copies LHipYawPitch,
/// one motor on the robot). Draws from `rng` after the caller's timing draws, so the timing
/// does not depend on the noise or sway amplitudes.
inline Demonstration render_scenario(const ScenarioCommon& p, Index frames,
                                     const PoseTrack& user, const PoseTrack& responder,
                                     Rng& rng) {
  Demonstration demo;
  demo.user.channels = kinect_angle_channels();
  demo.responder.channels = nao_joint_channels();
  const std::array<const PoseTrack*, 2> tracks{&user, &responder};
  const std::array<Recording*, 2> people{&demo.user, &demo.responder};

  // Idle sway: a slow sinusoid per channel and person, random frequency and phase.
  struct Sway {
    double frequency, phase;
  };
  std::array<std::vector<Sway>, 2> sway;
  for (std::size_t q = 0; q < 2; ++q) {
    const Index dims = static_cast<Index>(people[q]->channels.size());
    for (Index c = 0; c < dims; ++c)
      sway[q].push_back({0.1 + 0.2 * uniform01(rng), 2.0 * std::numbers::pi * uniform01(rng)});
  }
  for (std::size_t q = 0; q < 2; ++q) {
    Recording& r = *people[q];
    const Index dims = static_cast<Index>(r.channels.size());
    r.frame_period = p.frame_period;
    r.frames.resize(dims, frames);
    for (Index t = 0; t < frames; ++t) {
      const double clock = static_cast<double>(t) * p.frame_period;
      tracks[q]->sample(clock * p.speed, r.frames.col(t));
      for (Index c = 0; c < dims; ++c) {
        const Sway& s = sway[q][static_cast<std::size_t>(c)];
        r.frames(c, t) += p.sway_degrees * scenario_degree *
                          std::sin(2.0 * std::numbers::pi * s.frequency * clock + s.phase);
      }
    }
  }
  for (Recording* r : people)
    for (Index i = 0; i < r->frames.size(); ++i)
      r->frames.data()[i] += p.noise_degrees * scenario_degree * standard_normal(rng);

  constexpr Index l_hip_yaw_pitch = nao_joint_index("LHipYawPitch");
  constexpr Index r_hip_yaw_pitch = nao_joint_index("RHipYawPitch");
  static_assert(l_hip_yaw_pitch >= 0 && r_hip_yaw_pitch >= 0);
  Matrix& b = demo.responder.frames;
  b.row(r_hip_yaw_pitch) = b.row(l_hip_yaw_pitch);
  for (Index c = 0; c < b.rows(); ++c) {
    const JointLimit& j = nao_joints[static_cast<std::size_t>(c)];
    for (Index t = 0; t < b.cols(); ++t) b(c, t) = std::clamp(b(c, t), j.lower, j.upper);
  }
  return demo;
}

/// Rows of the Kinect-style angle channels (see kinect_angle_channels()).
namespace kinect_rows {
enum Angle : Index {
  head_pitch, head_yaw, spine_pitch, spine_roll,
  l_shoulder_pitch, l_shoulder_roll, l_shoulder_yaw, l_elbow_roll, l_elbow_yaw, l_wrist_yaw,
  r_shoulder_pitch, r_shoulder_roll, r_shoulder_yaw, r_elbow_roll, r_elbow_yaw, r_wrist_yaw,
  l_hip_pitch, l_hip_roll, l_knee_pitch, l_ankle_pitch,
  r_hip_pitch, r_hip_roll, r_knee_pitch, r_ankle_pitch,
  angle_count
};
}  // namespace kinect_rows

/// A Kinect-style pose: all 24 angles zero (upright, arms hanging) except the given ones.
inline Vector kinect_pose(
    std::initializer_list<std::pair<kinect_rows::Angle, double>> angles) {
  Vector pose = Vector::Zero(kinect_rows::angle_count);
  for (const auto& [channel, value] : angles) pose[channel] = value;
  return pose;
}

/// The row of a Nao joint; throws for a name that is not one (a bug in a scenario).
inline Index nao_row(std::string_view name) {
  const Index row = nao_joint_index(name);
  require(row >= 0, "nao_row", "no Nao joint is named \"", name, "\"");
  return row;
}

/// The Nao's relaxed standing pose: arms hanging, elbows a little bent, knees soft.
inline Vector nao_standing_pose() {
  Vector pose = Vector::Zero(static_cast<Index>(nao_joints.size()));
  const auto set = [&](const char* name, double value) { pose[nao_row(name)] = value; };
  set("LShoulderPitch", 1.45);
  set("RShoulderPitch", 1.45);
  set("LShoulderRoll", 0.12);
  set("RShoulderRoll", -0.12);
  set("LElbowYaw", -1.2);
  set("RElbowYaw", 1.2);
  set("LElbowRoll", -0.2);
  set("RElbowRoll", 0.2);
  set("LHand", 0.3);
  set("RHand", 0.3);
  for (const char* side : {"L", "R"}) {
    const std::string s = side;
    pose[nao_row(s + "HipPitch")] = -0.1;
    pose[nao_row(s + "KneePitch")] = 0.2;
    pose[nao_row(s + "AnklePitch")] = -0.1;
  }
  return pose;
}

/// `base` with the named Nao joints set to the given values.
inline Vector nao_pose(const Vector& base,
                       std::initializer_list<std::pair<const char*, double>> angles) {
  Vector pose = base;
  for (const auto& [name, value] : angles) pose[nao_row(name)] = value;
  return pose;
}

}  // namespace duet::detail
