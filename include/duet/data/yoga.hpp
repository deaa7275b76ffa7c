#pragma once

/// @file
/// @brief The thesis's yoga lesson (7.2), synthesised: a trainee follows a teacher robot that
/// waits for each key pose.

#include <duet/core/error.hpp>
#include <duet/core/random.hpp>
#include <duet/core/recording.hpp>
#include <duet/data/arm_mirroring.hpp>
#include <duet/data/detail/scenario.hpp>
#include <duet/robot/nao.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace duet {

/// @brief Settings of yoga(); all fields have valid defaults (a take of about 22 s).
/// @ingroup data
struct YogaParams {
  Index frames = 500;          ///< frame count; 0 = just long enough for the lesson at `speed`
  double frame_period = 0.05;  ///< seconds per frame
  double speed = 1.0;          ///< motion speed factor, > 0 (2 = twice as fast)
  double lag = 0.5;            ///< the trainee's mean reaction lag in seconds at speed 1, [0, 5]
  double hold = 4.0;           ///< seconds (at speed 1) both hold pose 2, [0, 60]
  double noise_degrees = 0.5;  ///< standard deviation of the sensor noise on every channel, [0, 45]
  double sway_degrees = 1.0;   ///< amplitude of slow idle sway on every channel, [0, 45]
  std::uint64_t seed = 7;      ///< seed of the generator: timing, amplitudes, sway and noise
};

namespace detail {

/// The trainee's key poses (Kinect-style angles): 0 relaxing, arms slightly forward;
/// 1 right knee pulled up, arms right-angled; 2 right leg stretched forward, arms raised
/// overhead on top of each other. Pose 3 is pose 0 again.
inline std::array<Vector, 3> yoga_trainee_poses() {
  namespace k = kinect_rows;
  return {kinect_pose({{k::l_shoulder_pitch, 0.35}, {k::r_shoulder_pitch, 0.35},
                       {k::l_elbow_roll, 0.15}, {k::r_elbow_roll, 0.15}, {k::head_pitch, 0.05}}),
          kinect_pose({{k::l_shoulder_pitch, 0.1}, {k::r_shoulder_pitch, 0.1},
                       {k::l_shoulder_roll, 1.45}, {k::r_shoulder_roll, 1.45},
                       {k::l_elbow_roll, 1.5}, {k::r_elbow_roll, 1.5},
                       {k::r_hip_pitch, 1.35}, {k::r_knee_pitch, 1.6}, {k::r_ankle_pitch, -0.2},
                       {k::l_knee_pitch, 0.1}, {k::spine_pitch, 0.05}}),
          kinect_pose({{k::l_shoulder_pitch, 2.8}, {k::r_shoulder_pitch, 2.8},
                       {k::l_shoulder_roll, 0.1}, {k::r_shoulder_roll, 0.1},
                       {k::l_elbow_roll, 0.25}, {k::r_elbow_roll, 0.25},
                       {k::r_hip_pitch, 1.25}, {k::r_knee_pitch, 0.1}, {k::r_ankle_pitch, 0.2},
                       {k::l_knee_pitch, 0.1}, {k::spine_pitch, -0.05}, {k::head_pitch, -0.2}})};
}

/// The teacher's key poses in Nao joint angles, in the same order.
inline std::array<Vector, 3> yoga_teacher_poses() {
  const Vector stand = nao_standing_pose();
  return {nao_pose(stand, {{"LShoulderPitch", 1.2}, {"RShoulderPitch", 1.2},
                           {"LElbowRoll", -0.35}, {"RElbowRoll", 0.35}, {"HeadPitch", 0.05}}),
          nao_pose(stand, {{"LShoulderPitch", 0.1}, {"RShoulderPitch", 0.1},
                           {"LShoulderRoll", 1.15}, {"RShoulderRoll", -1.15},
                           {"LElbowYaw", -1.5}, {"RElbowYaw", 1.5},
                           {"LElbowRoll", -1.3}, {"RElbowRoll", 1.3},
                           {"RHipPitch", -1.3}, {"RKneePitch", 1.6}, {"RAnklePitch", -0.25},
                           {"LKneePitch", 0.25}}),
          nao_pose(stand, {{"LShoulderPitch", -1.45}, {"RShoulderPitch", -1.45},
                           {"LShoulderRoll", 0.05}, {"RShoulderRoll", -0.05},
                           {"LElbowRoll", -0.25}, {"RElbowRoll", 0.25},
                           {"RHipPitch", -1.2}, {"RKneePitch", 0.05}, {"RAnklePitch", 0.15},
                           {"LKneePitch", 0.25}, {"HeadPitch", -0.25}})};
}

/// Seconds (at speed 1) the trainee rests before reacting, the teacher's acknowledgement
/// pause once the trainee has a pose, and the rest after the last pose.
inline constexpr double yoga_start = 1.0, yoga_pause = 0.3, yoga_end_rest = 2.0;

}  // namespace detail

/// @brief Synthesises the thesis's yoga lesson (7.2): a trainee follows a teacher who waits
/// for every key pose.
///
/// The user (person A) is the trainee, in the 24 Kinect-style joint angles of
/// kinect_angle_channels(); the responder (person B) is the teacher, a Nao robot, in the 26
/// joint angles of nao_joint_channels(), always within duet::nao_joints' limits (sway and
/// noise included: the frames are clamped last). The teacher shows four key poses: (0) a
/// relaxing pose with both arms slightly forward, (1) the right knee pulled up with both arms
/// right-angled, (2) the bent knee stretched out to the front with both arms raised on top
/// of each other, held `hold` seconds, and (3) pose 0 again. The teacher starts in pose 0 and
/// the trainee upright with arms hanging. Each time the trainee has reached pose k the
/// teacher waits a short pause (0.3 s; `hold` for pose 2) and moves on to pose k+1 over about
/// 2.5 s; the trainee starts after a reaction lag (`lag` ± 20 %) and takes a little longer
/// (its own 2.2–4.3 s). So the teacher's next move is triggered by the trainee reaching each
/// pose, as in the thesis. The seed draws the trainee's lags and durations, the teacher's
/// durations, how fully each pose is shown (trainee ± 10 %, teacher ± 5 %), then the sway and
/// the noise; the timing does not depend on `noise_degrees` or `sway_degrees`, so a clean take
/// (both 0) with the same seed has the same timing. Timing is in seconds at speed 1 and
/// scales by 1/`speed`; sway runs on the wall clock. See @ref page_scenarios for the poses.
/// @param params the lesson's settings
/// @return the demonstration, `frames` frames long (at the defaults 500 frames, 25 s)
/// @throws duet::InvalidArgument for bad params, naming the field
/// @par Complexity
/// O(T·D) for T frames of D channels.
/// @ingroup data
inline Demonstration yoga(const YogaParams& params = {}) {
  constexpr const char* where = "yoga";
  const detail::ScenarioCommon common{"YogaParams",     params.frames,        params.frame_period,
                                      params.speed,     params.lag,           params.noise_degrees,
                                      params.sway_degrees};
  detail::require_scenario(common, where);
  detail::require(std::isfinite(params.hold) && params.hold >= 0.0 && params.hold <= 60.0, where,
                  "YogaParams::hold is ", params.hold, " (expected seconds in [0, 60])");
  Rng rng(params.seed);

  const std::array<Vector, 3> trainee_key = detail::yoga_trainee_poses();
  const std::array<Vector, 3> teacher_key = detail::yoga_teacher_poses();
  const Vector upright = Vector::Zero(detail::kinect_rows::angle_count);
  const Vector stand = detail::nao_standing_pose();
  // How fully each of the four poses is shown this take.
  std::array<Vector, 4> trainee, teacher;
  for (std::size_t k = 0; k < 4; ++k)
    trainee[k] =
        detail::scaled_pose(upright, trainee_key[k % 3], detail::uniform_in(rng, 0.9, 1.1));
  for (std::size_t k = 0; k < 4; ++k)
    teacher[k] =
        detail::scaled_pose(stand, teacher_key[k % 3], detail::uniform_in(rng, 0.95, 1.05));

  // Every draw is its own statement: the order of draws must not depend on the compiler's
  // order of evaluating function arguments.
  detail::PoseTrack user{upright, {}}, responder{teacher[0], {}};
  const auto reaction = [&] { return params.lag * detail::uniform_in(rng, 0.8, 1.2); };
  const double first_lag = reaction();
  const double first_move = detail::uniform_in(rng, 1.5, 2.5);
  double reached = user.move(detail::yoga_start + first_lag, first_move, trainee[0]);
  for (std::size_t k = 0; k < 3; ++k) {
    const double depart = reached + (k == 2 ? params.hold : detail::yoga_pause);
    const double move = detail::uniform_in(rng, 2.2, 2.8);
    responder.move(depart, move, teacher[k + 1]);
    const double lag = reaction();
    const double slower = detail::uniform_in(rng, 0.0, 1.5);
    reached = user.move(depart + lag, move + slower, trainee[k + 1]);
  }
  const Index frames = detail::scenario_frames(common, reached + detail::yoga_end_rest);
  return detail::render_scenario(common, frames, user, responder, rng);
}

}  // namespace duet
