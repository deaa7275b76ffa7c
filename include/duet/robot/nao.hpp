#pragma once

/// @file
/// @brief The 26 joints of the Nao humanoid (H25, V5) with their URDF position and velocity
/// limits.

#include <duet/core/types.hpp>

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace duet {

/// @defgroup robot Robots
/// @brief Joint tables and presets of the robots duet drives.

/// @brief One revolute joint of a robot: its name and box limits.
///
/// Limits are per joint, as in a URDF; joints whose range depends on another joint's angle
/// (the Nao's head pitch against head yaw, its ankles) have further limits that are not here.
/// @ingroup robot
struct JointLimit {
  std::string_view name;  ///< NAOqi/URDF joint name, e.g. "LShoulderPitch"
  double lower;           ///< lower position limit (radians; LHand/RHand: fraction open, 0..1)
  double upper;           ///< upper position limit (same unit as `lower`)
  double max_velocity;    ///< velocity limit (radians per second; hands: fraction per second)
};

/// @brief The Nao's 26 revolute joints in NAOqi/URDF order (head, left leg, right leg, left
/// arm, right arm), with their position and velocity limits.
///
/// Source: `nao_description/urdf/naoV50_generated_urdf/nao.urdf` of the BSD-licensed
/// repository `ros-naoqi/nao_robot`, commit `67476469a1371b00b17538eb6ea336367ece7d44`
/// (2018-10-31), as transcribed in `joint_limits.csv` of duet's reference data (folder `nao`);
/// the V4.0 URDF of that commit has the same limits. The numbers are the URDF's own, digit for
/// digit. Conventions (Aldebaran's documentation): at the zero pose the arms point forward,
/// horizontal; `*ShoulderPitch` is positive when the arm goes down and negative when it is
/// raised up; `LShoulderRoll` positive and `RShoulderRoll` negative move the arms outwards;
/// `LElbowRoll` is negative and `RElbowRoll` positive when the elbow bends; `*HipPitch` is
/// negative when the thigh comes forward, `*KneePitch` positive when the knee bends, and
/// `*AnklePitch` negative when the shin tilts forward over the foot (as in a crouch).
/// `HeadPitch` is positive when the head looks down. `LHand`/`RHand` are the hands' opening,
/// 0 = closed, 1 = open, not angles. `RHipYawPitch` mimics `LHipYawPitch`: on the robot they
/// are one motor.
/// @ingroup robot
inline constexpr std::array<JointLimit, 26> nao_joints{{
    {"HeadYaw", -2.08567, 2.08567, 8.26797},
    {"HeadPitch", -0.671952, 0.514872, 7.19407},
    {"LHipYawPitch", -1.14529, 0.740718, 4.16174},
    {"LHipRoll", -0.379435, 0.79046, 4.16174},
    {"LHipPitch", -1.53589, 0.48398, 6.40239},
    {"LKneePitch", -0.0923279, 2.11255, 6.40239},
    {"LAnklePitch", -1.18944, 0.922581, 6.40239},
    {"LAnkleRoll", -0.397761, 0.768992, 4.16174},
    {"RHipYawPitch", -1.14529, 0.740718, 4.16174},
    {"RHipRoll", -0.79046, 0.379435, 4.16174},
    {"RHipPitch", -1.53589, 0.48398, 6.40239},
    {"RKneePitch", -0.0923279, 2.11255, 6.40239},
    {"RAnklePitch", -1.1863, 0.932006, 6.40239},
    {"RAnkleRoll", -0.768992, 0.397761, 4.16174},
    {"LShoulderPitch", -2.08567, 2.08567, 8.26797},
    {"LShoulderRoll", -0.314159, 1.32645, 7.19407},
    {"LElbowYaw", -2.08567, 2.08567, 8.26797},
    {"LElbowRoll", -1.54462, -0.0349066, 7.19407},
    {"LWristYaw", -1.82387, 1.82387, 24.6229},
    {"LHand", 0.0, 1.0, 8.33},
    {"RShoulderPitch", -2.08567, 2.08567, 8.26797},
    {"RShoulderRoll", -1.32645, 0.314159, 7.19407},
    {"RElbowYaw", -2.08567, 2.08567, 8.26797},
    {"RElbowRoll", 0.0349066, 1.54462, 7.19407},
    {"RWristYaw", -1.82387, 1.82387, 24.6229},
    {"RHand", 0.0, 1.0, 8.33},
}};

/// @brief The position of a joint in duet::nao_joints, found by name.
///
/// Usable in constant expressions, so a misspelt name in a `constexpr` index is a compile
/// error: `constexpr Index knee = nao_joint_index("RKneePitch");`.
/// @param name the NAOqi joint name, e.g. "RKneePitch" (case-sensitive)
/// @return its row in a Nao frame (0–25), or -1 if no joint has that name
/// @par Complexity
/// O(26) comparisons.
/// @ingroup robot
constexpr Index nao_joint_index(std::string_view name) noexcept {
  for (std::size_t i = 0; i < nao_joints.size(); ++i)
    if (nao_joints[i].name == name) return static_cast<Index>(i);
  return -1;
}

/// @brief The names of the Nao's 26 joints, in the order of duet::nao_joints, as channel names
/// of a duet::Recording of Nao joint angles.
/// @return the 26 names
/// @ingroup robot
inline std::vector<std::string> nao_joint_channels() {
  std::vector<std::string> names;
  names.reserve(nao_joints.size());
  for (const JointLimit& joint : nao_joints) names.emplace_back(joint.name);
  return names;
}

}  // namespace duet
