#pragma once

/// @file
/// @brief The thesis's self-defense demonstration (7.3), synthesised: two punches and a kick,
/// answered by a Nao that raises its arms and crouches.

#include <duet/core/error.hpp>
#include <duet/core/random.hpp>
#include <duet/core/recording.hpp>
#include <duet/data/arm_mirroring.hpp>
#include <duet/data/detail/scenario.hpp>
#include <duet/robot/nao.hpp>

#include <cmath>
#include <cstdint>

namespace duet {

/// @brief Settings of defense(); all fields have valid defaults (a take of 16 s).
/// @ingroup data
struct DefenseParams {
  Index frames = 320;          ///< frame count; 0 = just long enough for the motion at `speed`
  double frame_period = 0.05;  ///< seconds per frame
  double speed = 1.0;          ///< motion speed factor, > 0 (2 = twice as fast)
  double lag = 0.35;           ///< the defender's mean reaction lag in seconds at speed 1, [0, 5]
  double noise_degrees = 0.5;  ///< standard deviation of the sensor noise on every channel, [0, 45]
  double sway_degrees = 1.0;   ///< amplitude of slow idle sway on every channel, [0, 45]
  std::uint64_t seed = 7;      ///< seed of the generator: timing, amplitudes, sway and noise
};

namespace detail {

/// Seconds (at speed 1) of the attack's phases.
struct DefenseTiming {
  static constexpr double first_punch = 1.5;   ///< mean start of the first punch
  static constexpr double interval = 4.0;      ///< mean time between attack starts
  static constexpr double jitter = 0.25;       ///< each start moves by up to ± this
  static constexpr double extend = 0.35;       ///< guard → full extension of a punch
  static constexpr double punch_hold = 0.15;   ///< the fist stays out
  static constexpr double retract = 0.5;       ///< back to guard
  static constexpr double chamber = 0.3;       ///< guard → knee up, kick chambered
  static constexpr double kick = 0.3;          ///< chambered → leg extended
  static constexpr double kick_hold = 0.2;     ///< the leg stays out
  static constexpr double recoil = 0.3;        ///< extended → chambered
  static constexpr double down = 0.4;          ///< chambered → guard
  static constexpr double cover_hold = 1.0;    ///< the defender keeps the arms up
  static constexpr double uncover = 0.8;       ///< arms down again
  static constexpr double crouch = 0.6;        ///< standing → crouched with arms up
  static constexpr double crouch_hold = 1.2;   ///< the defender stays down
  static constexpr double rise = 1.0;          ///< back to standing
  static constexpr double end_rest = 1.5;      ///< after the defender stands again
};

}  // namespace detail

/// @brief Synthesises the thesis's self-defense demonstration (7.3): the user attacks, the
/// responder defends.
///
/// The user (person A) is the attacker, in the 24 Kinect-style joint angles of
/// kinect_angle_channels(), standing in a guard (fists up, knees soft). It punches with the
/// right arm (shoulder pitch forward, elbow extended, torso leaning in), then with the left,
/// then kicks with the right leg (hip pitch up with the knee chambered, then extended, then
/// chambered again), about 4 s apart. The responder (person B) is the defender, a Nao robot in
/// the 26 joint angles of nao_joint_channels(), always within duet::nao_joints' limits (sway
/// and noise included: the frames are clamped last). It starts upright with the arms hanging
/// and answers each punch after a reaction lag (`lag` ± 20 %) by raising both arms into a
/// cover (shoulder pitch up to about horizontal, elbows bent, chin down) for about 1.4 s; it
/// answers the kick by crouching (hips, knees and ankles bend) with the arms up, then stands
/// again. The cover rises as fast as the punch extends, so it is complete one lag after the
/// fist is fully out. The seed draws each attack's start (± 0.25 s), the lags, how far each
/// punch, kick, cover and crouch goes (± 10 %, cover ± 5 %), then sway and noise; the timing
/// does not depend on `noise_degrees` or `sway_degrees`. Timing is in seconds at speed 1 and
/// scales by 1/`speed`; sway runs on the wall clock. See @ref page_scenarios for the poses.
/// @param params the scenario's settings
/// @return the demonstration, `frames` frames long (at the defaults 320 frames, 16 s)
/// @throws duet::InvalidArgument for bad params, naming the field
/// @par Complexity
/// O(T·D) for T frames of D channels.
/// @ingroup data
inline Demonstration defense(const DefenseParams& params = {}) {
  constexpr const char* where = "defense";
  const detail::ScenarioCommon common{"DefenseParams",  params.frames,        params.frame_period,
                                      params.speed,     params.lag,           params.noise_degrees,
                                      params.sway_degrees};
  detail::require_scenario(common, where);
  using T = detail::DefenseTiming;
  namespace k = detail::kinect_rows;
  Rng rng(params.seed);

  // The attacker's poses, in Kinect-style angles.
  const Vector guard = detail::kinect_pose(
      {{k::l_shoulder_pitch, 0.5}, {k::r_shoulder_pitch, 0.5}, {k::l_shoulder_roll, 0.15},
       {k::r_shoulder_roll, 0.15}, {k::l_elbow_roll, 1.9}, {k::r_elbow_roll, 1.9},
       {k::spine_pitch, 0.05}, {k::l_hip_pitch, 0.1}, {k::r_hip_pitch, 0.1},
       {k::l_knee_pitch, 0.15}, {k::r_knee_pitch, 0.15}, {k::l_ankle_pitch, 0.05},
       {k::r_ankle_pitch, 0.05}});
  const auto from_guard = [&](std::initializer_list<std::pair<k::Angle, double>> angles) {
    Vector pose = guard;
    for (const auto& [channel, value] : angles) pose[channel] = value;
    return pose;
  };
  const Vector right_punch = from_guard({{k::r_shoulder_pitch, 1.5}, {k::r_shoulder_roll, 0.05},
                                         {k::r_elbow_roll, 0.1}, {k::spine_pitch, 0.15},
                                         {k::spine_roll, -0.08}, {k::head_pitch, 0.05}});
  const Vector left_punch = from_guard({{k::l_shoulder_pitch, 1.5}, {k::l_shoulder_roll, 0.05},
                                        {k::l_elbow_roll, 0.1}, {k::spine_pitch, 0.15},
                                        {k::spine_roll, 0.08}, {k::head_pitch, 0.05}});
  const Vector chambered = from_guard({{k::r_hip_pitch, 1.2}, {k::r_knee_pitch, 1.6},
                                       {k::l_knee_pitch, 0.25}, {k::spine_pitch, -0.1}});
  const Vector kicked = from_guard({{k::r_hip_pitch, 1.35}, {k::r_knee_pitch, 0.2},
                                    {k::r_ankle_pitch, -0.3}, {k::l_knee_pitch, 0.25},
                                    {k::spine_pitch, -0.2}, {k::l_shoulder_roll, 0.3},
                                    {k::r_shoulder_roll, 0.3}});
  // The defender's poses, in Nao joint angles.
  const Vector stand = detail::nao_standing_pose();
  const Vector cover = detail::nao_pose(
      stand, {{"LShoulderPitch", 0.1}, {"RShoulderPitch", 0.1}, {"LShoulderRoll", 0.05},
              {"RShoulderRoll", -0.05}, {"LElbowYaw", -1.5}, {"RElbowYaw", 1.5},
              {"LElbowRoll", -1.35}, {"RElbowRoll", 1.35}, {"HeadPitch", 0.25},
              {"LHipPitch", -0.18}, {"RHipPitch", -0.18}, {"LKneePitch", 0.35},
              {"RKneePitch", 0.35}, {"LAnklePitch", -0.17}, {"RAnklePitch", -0.17}});
  const Vector crouched = detail::nao_pose(
      cover, {{"LHipPitch", -0.85}, {"RHipPitch", -0.85}, {"LKneePitch", 1.75},
              {"RKneePitch", 1.75}, {"LAnklePitch", -0.95}, {"RAnklePitch", -0.95},
              {"HeadPitch", 0.35}});

  detail::PoseTrack user{guard, {}}, responder{stand, {}};
  const auto start = [&](int attack) {
    return T::first_punch + T::interval * attack + detail::uniform_in(rng, -T::jitter, T::jitter);
  };
  const auto reaction = [&] { return params.lag * detail::uniform_in(rng, 0.8, 1.2); };
  const auto scaled = [&](const Vector& reference, const Vector& pose, double spread) {
    return detail::scaled_pose(reference, pose,
                               detail::uniform_in(rng, 1.0 - spread, 1.0 + spread));
  };
  // Every draw is its own statement: the order of draws must not depend on the compiler's
  // order of evaluating function arguments.
  for (int attack = 0; attack < 2; ++attack) {
    const double begin = start(attack);
    const Vector punch = scaled(guard, attack == 0 ? right_punch : left_punch, 0.1);
    const double lag = reaction();
    const Vector arms_up = scaled(stand, cover, 0.05);
    const double out = user.move(begin, T::extend, punch);
    user.move(out + T::punch_hold, T::retract, guard);
    const double raised = responder.move(begin + lag, T::extend, arms_up);
    responder.move(raised + T::cover_hold, T::uncover, stand);
  }
  const double begin = start(2);
  const Vector chamber = scaled(guard, chambered, 0.1);
  const Vector kick = scaled(guard, kicked, 0.1);
  const double lag = reaction();
  const Vector down_pose = scaled(stand, crouched, 0.1);
  double t = user.move(begin, T::chamber, chamber);
  t = user.move(t, T::kick, kick);
  t = user.move(t + T::kick_hold, T::recoil, chamber);
  user.move(t, T::down, guard);
  const double down = responder.move(begin + lag, T::crouch, down_pose);
  const double up = responder.move(down + T::crouch_hold, T::rise, stand);
  const Index frames = detail::scenario_frames(common, up + T::end_rest);
  return detail::render_scenario(common, frames, user, responder, rng);
}

}  // namespace duet
