#pragma once

/// @file
/// @brief duet::JointMap: which channel of a frame is which body part, its limits, and which
/// channels filters must leave alone; presets for the Nao and the Kinect-style skeleton.

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/types.hpp>
#include <duet/robot/nao.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace duet {

/// @brief A semantic body part that filters address, independent of any skeleton.
///
/// Each role has a direction: a positive change of the role means the movement named here.
/// A duet::JointMap binds a role to one or more channels, each with a sign, so that on any
/// skeleton "+0.1 on HeadPitch" means "look 0.1 rad further down".
/// @ingroup robot
enum class Role {
  HeadYaw,             ///< + turns the head to the person's left
  HeadPitch,           ///< + looks down
  TorsoPitch,          ///< + bends the upper body forward
  TorsoRoll,           ///< + leans the upper body to the person's left
  LeftShoulderPitch,   ///< + raises the left arm forward
  RightShoulderPitch,  ///< + raises the right arm forward
  LeftShoulderRoll,    ///< + moves the left arm outwards
  RightShoulderRoll,   ///< + moves the right arm outwards
  LeftShoulderYaw,     ///< + turns the left upper arm (skeletons that have it)
  RightShoulderYaw,    ///< + turns the right upper arm (skeletons that have it)
  LeftElbowYaw,        ///< + turns the left forearm (the Nao's elbow yaw)
  RightElbowYaw,       ///< + turns the right forearm (the Nao's elbow yaw)
  LeftElbowRoll,       ///< + bends the left elbow
  RightElbowRoll,      ///< + bends the right elbow
  LeftWristYaw,        ///< + turns the left wrist
  RightWristYaw,       ///< + turns the right wrist
  LeftHand,            ///< + opens the left hand
  RightHand,           ///< + opens the right hand
  LeftHipYawPitch,     ///< the Nao's coupled hip yaw-pitch, left
  RightHipYawPitch,    ///< the Nao's coupled hip yaw-pitch, right
  LeftHipPitch,        ///< + brings the left thigh forward (hip flexion)
  RightHipPitch,       ///< + brings the right thigh forward (hip flexion)
  LeftHipRoll,         ///< + moves the left leg outwards
  RightHipRoll,        ///< + moves the right leg outwards
  LeftKneePitch,       ///< + bends the left knee
  RightKneePitch,      ///< + bends the right knee
  LeftAnklePitch,      ///< + tilts the left shin forward over the foot
  RightAnklePitch,     ///< + tilts the right shin forward over the foot
  LeftAnkleRoll,       ///< + rolls the left foot outwards
  RightAnkleRoll,      ///< + rolls the right foot outwards
};

/// @brief The number of duet::Role values.
/// @ingroup robot
inline constexpr std::size_t role_count = static_cast<std::size_t>(Role::RightAnkleRoll) + 1;

/// @brief The configuration-file names of the roles, in the order of duet::Role.
/// @ingroup robot
inline constexpr std::array<std::string_view, role_count> role_names{
    "head_yaw",           "head_pitch",          "torso_pitch",        "torso_roll",
    "left_shoulder_pitch", "right_shoulder_pitch", "left_shoulder_roll", "right_shoulder_roll",
    "left_shoulder_yaw",  "right_shoulder_yaw",  "left_elbow_yaw",     "right_elbow_yaw",
    "left_elbow_roll",    "right_elbow_roll",    "left_wrist_yaw",     "right_wrist_yaw",
    "left_hand",          "right_hand",          "left_hip_yaw_pitch", "right_hip_yaw_pitch",
    "left_hip_pitch",     "right_hip_pitch",     "left_hip_roll",      "right_hip_roll",
    "left_knee_pitch",    "right_knee_pitch",    "left_ankle_pitch",   "right_ankle_pitch",
    "left_ankle_roll",    "right_ankle_roll"};

/// @brief The name of a role, e.g. "head_pitch".
/// @param role the role
/// @return its configuration-file name
/// @ingroup robot
constexpr std::string_view role_name(Role role) noexcept {
  return role_names[static_cast<std::size_t>(role)];
}

/// @brief The role with a name, e.g. "head_pitch".
/// @param name the configuration-file name (case-sensitive)
/// @return the role, or nothing if no role has that name
/// @ingroup robot
constexpr std::optional<Role> role_from_name(std::string_view name) noexcept {
  for (std::size_t i = 0; i < role_count; ++i)
    if (role_names[i] == name) return static_cast<Role>(i);
  return std::nullopt;
}

/// @brief The legs' roles, hip to ankle on both sides: what duet::Anger keeps planted.
/// @ingroup robot
inline constexpr std::array<Role, 12> leg_roles{
    Role::LeftHipYawPitch, Role::RightHipYawPitch, Role::LeftHipPitch,   Role::RightHipPitch,
    Role::LeftHipRoll,     Role::RightHipRoll,     Role::LeftKneePitch,  Role::RightKneePitch,
    Role::LeftAnklePitch,  Role::RightAnklePitch,  Role::LeftAnkleRoll,  Role::RightAnkleRoll};

/// @brief The feet's roles (the ankles).
/// @ingroup robot
inline constexpr std::array<Role, 4> foot_roles{Role::LeftAnklePitch, Role::RightAnklePitch,
                                                Role::LeftAnkleRoll, Role::RightAnkleRoll};

/// @brief The head's roles.
/// @ingroup robot
inline constexpr std::array<Role, 2> head_roles{Role::HeadYaw, Role::HeadPitch};

/// @brief One channel's limits. Unbounded by default.
/// @ingroup robot
struct ChannelLimit {
  double lower = -std::numeric_limits<double>::infinity();  ///< lowest value
  double upper = std::numeric_limits<double>::infinity();   ///< highest value
  double max_velocity = std::numeric_limits<double>::infinity();  ///< per second, > 0
};

/// @brief A role bound to a channel: role value = `sign` × channel value.
/// @ingroup robot
struct RoleBinding {
  Role role;          ///< the role
  Index channel = 0;  ///< the channel's row in a frame
  double sign = 1.0;  ///< +1 or -1: the channel's direction against the role's
};

/// @brief A skeleton as filters see it: channel names, per-channel limits, the roles the
/// channels play, and the channels every filter must leave exactly as they are.
///
/// Filters address body parts only through roles (duet::Role), so one filter works on any
/// skeleton whose map binds the roles it needs. A role may be bound to several channels
/// (the Nao has no spine: its duet::Role::TorsoPitch is both hip pitches) or to none (the
/// filter then skips that part and says so in its documentation).
///
/// Presets: nao_joint_map() (the Nao's 26 joints and URDF limits) and kinect_joint_map() (the
/// 24 Kinect-style angles of the synthetic data).
/// @ingroup robot
class JointMap {
 public:
  /// @brief An empty map (no channels).
  JointMap() = default;

  /// @brief A map over named channels, unbounded, with no roles and no exclusions.
  /// @param channels one name per channel (unique, non-empty)
  /// @throws duet::InvalidArgument for an empty or repeated name
  explicit JointMap(std::vector<std::string> channels)
      : channels_(std::move(channels)),
        limits_(channels_.size()),
        excluded_(channels_.size(), false) {
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      detail::require(!channels_[i].empty(), "JointMap::JointMap", "channel ", i,
                      " has an empty name (expected a name)");
      for (std::size_t j = 0; j < i; ++j)
        detail::require(channels_[i] != channels_[j], "JointMap::JointMap", "channel name \"",
                        channels_[i], "\" is used by channels ", j, " and ", i,
                        " (expected unique names)");
    }
  }

  /// @return the number of channels.
  [[nodiscard]] Index size() const noexcept { return static_cast<Index>(channels_.size()); }
  /// @return the channel names.
  [[nodiscard]] const std::vector<std::string>& channels() const noexcept { return channels_; }

  /// @brief The row of a channel, found by name.
  /// @param name the channel's name
  /// @return its row, or -1 if no channel has that name
  [[nodiscard]] Index channel_index(std::string_view name) const noexcept {
    for (std::size_t i = 0; i < channels_.size(); ++i)
      if (channels_[i] == name) return static_cast<Index>(i);
    return -1;
  }

  /// @brief A channel's limits.
  /// @param channel the row (0 ≤ channel < size())
  /// @return its limits
  [[nodiscard]] const ChannelLimit& limit(Index channel) const noexcept {
    return limits_[static_cast<std::size_t>(channel)];
  }

  /// @brief Sets a channel's limits.
  /// @param channel the row
  /// @param limit the limits: lower ≤ upper, no NaN, max_velocity > 0
  /// @throws duet::InvalidArgument naming the channel and the bad value
  void set_limit(Index channel, const ChannelLimit& limit) {
    require_channel(channel, "JointMap::set_limit");
    const std::string& name = channels_[static_cast<std::size_t>(channel)];
    detail::require(!std::isnan(limit.lower) && !std::isnan(limit.upper) &&
                        limit.lower <= limit.upper,
                    "JointMap::set_limit", "channel \"", name, "\" has lower limit ",
                    limit.lower, " above upper limit ", limit.upper,
                    " (expected lower <= upper)");
    detail::require(limit.max_velocity > 0.0, "JointMap::set_limit", "channel \"", name,
                    "\" has max_velocity ", limit.max_velocity, " (expected > 0)");
    limits_[static_cast<std::size_t>(channel)] = limit;
  }

  /// @brief Binds a role to a channel, in addition to the role's other channels.
  /// @param role the role
  /// @param channel the row
  /// @param sign +1 if the channel moves as the role does, -1 if against it
  /// @throws duet::InvalidArgument for a bad channel or sign, or a repeated binding
  void bind(Role role, Index channel, double sign = 1.0) {
    require_channel(channel, "JointMap::bind");
    detail::require(sign == 1.0 || sign == -1.0, "JointMap::bind", "role ", role_name(role),
                    " has sign ", sign, " (expected +1 or -1)");
    for (const RoleBinding& b : bindings_)
      detail::require(b.role != role || b.channel != channel, "JointMap::bind", "role ",
                      role_name(role), " is already bound to channel \"",
                      channels_[static_cast<std::size_t>(channel)], "\"");
    bindings_.push_back({role, channel, sign});
  }

  /// @brief Removes every binding of a role.
  /// @param role the role
  void unbind(Role role) noexcept {
    std::erase_if(bindings_, [role](const RoleBinding& b) { return b.role == role; });
  }

  /// @return every binding, in the order they were made.
  [[nodiscard]] const std::vector<RoleBinding>& bindings() const noexcept { return bindings_; }

  /// @brief The bindings of one role.
  /// @param role the role
  /// @return its bindings (empty if the skeleton does not have the role)
  [[nodiscard]] std::vector<RoleBinding> find(Role role) const {
    std::vector<RoleBinding> found;
    for (const RoleBinding& b : bindings_)
      if (b.role == role) found.push_back(b);
    return found;
  }

  /// @param role the role
  /// @return whether at least one channel plays `role`.
  [[nodiscard]] bool has(Role role) const noexcept {
    return std::any_of(bindings_.begin(), bindings_.end(),
                       [role](const RoleBinding& b) { return b.role == role; });
  }

  /// @brief Marks a channel as excluded: every filter leaves it bit for bit as it was.
  /// @param channel the row
  /// @param excluded whether to exclude it
  /// @throws duet::InvalidArgument for a bad channel
  void exclude(Index channel, bool excluded = true) {
    require_channel(channel, "JointMap::exclude");
    excluded_[static_cast<std::size_t>(channel)] = excluded;
  }

  /// @brief Excludes every channel of a role.
  /// @param role the role
  void exclude(Role role) {
    for (const RoleBinding& b : bindings_)
      if (b.role == role) exclude(b.channel);
  }

  /// @param channel the row (0 ≤ channel < size())
  /// @return whether filters must leave `channel` untouched.
  [[nodiscard]] bool excluded(Index channel) const noexcept {
    return excluded_[static_cast<std::size_t>(channel)];
  }

  /// @brief Clamps a frame's channels into their position limits.
  /// @param frame a frame of size() values, changed in place
  /// @rtsafe
  void clamp(FrameOut frame) const noexcept {
    for (Index c = 0; c < frame.size(); ++c) {
      const ChannelLimit& l = limits_[static_cast<std::size_t>(c)];
      frame[c] = std::clamp(frame[c], l.lower, l.upper);
    }
  }

  /// @brief Counts the values outside their channel's position limits.
  /// @param frames D×T frames of size() channels
  /// @return the number of (channel, frame) values below `lower` or above `upper`
  [[nodiscard]] Index limit_violations(FramesIn frames) const noexcept {
    Index count = 0;
    for (Index t = 0; t < frames.cols(); ++t)
      for (Index c = 0; c < frames.rows(); ++c) {
        const ChannelLimit& l = limits_[static_cast<std::size_t>(c)];
        if (frames(c, t) < l.lower || frames(c, t) > l.upper) ++count;
      }
    return count;
  }

  /// @cond internal
  static constexpr std::string_view serial_name = "JointMap";  // @ref page_model_files
  // Reading rebuilds the map through its own checks (names, limits, bindings).
  template <class Archive>
  void serialize(Archive& ar) {
    std::vector<std::string> names = channels_;
    ar(names);
    JointMap map;
    if constexpr (Archive::loading) ar.validate([&] { map = JointMap(std::move(names)); });
    const Index n = Archive::loading ? map.size() : size();
    for (Index c = 0; c < n; ++c) {
      ChannelLimit l = Archive::loading ? ChannelLimit{} : limits_[static_cast<std::size_t>(c)];
      ar(detail::AnyDouble{l.lower}, detail::AnyDouble{l.upper},
         detail::AnyDouble{l.max_velocity});
      if constexpr (Archive::loading) ar.validate([&] { map.set_limit(c, l); });
    }
    std::uint64_t count = bindings_.size();
    ar(count);
    if constexpr (Archive::loading)
      ar.check(count <= ar.remaining() / 20, "JointMap has ", count,
               " role bindings but the file holds at most ", ar.remaining() / 20);
    for (std::uint64_t i = 0; i < count; ++i) {
      RoleBinding b = Archive::loading ? RoleBinding{} : bindings_[static_cast<std::size_t>(i)];
      ar(detail::enumeration(b.role, static_cast<std::int32_t>(role_count)), b.channel, b.sign);
      if constexpr (Archive::loading) ar.validate([&] { map.bind(b.role, b.channel, b.sign); });
    }
    std::vector<bool> excluded = excluded_;
    ar(excluded);
    if constexpr (Archive::loading) {
      ar.check(static_cast<Index>(excluded.size()) == n, "JointMap has ", excluded.size(),
               " exclusion flags for ", n, " channels (expected one per channel)");
      for (Index c = 0; c < n; ++c) map.exclude(c, excluded[static_cast<std::size_t>(c)]);
      *this = std::move(map);
    }
  }
  /// @endcond

 private:
  void require_channel(Index channel, const char* where) const {
    detail::require(channel >= 0 && channel < size(), where, "channel ", channel,
                    " does not exist (expected 0 to ", size() - 1, ")");
  }

  std::vector<std::string> channels_;
  std::vector<ChannelLimit> limits_;
  std::vector<RoleBinding> bindings_;
  std::vector<bool> excluded_;
};

/// @brief The Nao's 26 joints (duet::nao_joints' order, names and URDF limits, velocities
/// included) with their roles.
///
/// Signs follow Aldebaran's conventions (see duet::nao_joints): the arms' pitch is negative
/// when raised, so LeftShoulderPitch and RightShoulderPitch bind with sign -1; the right
/// arm's and leg's rolls and the left elbow's roll are mirrored (-1); hip pitch is negative
/// when the thigh comes forward (-1) and ankle pitch negative when the shin tilts forward (-1).
/// The Nao has no spine: TorsoPitch binds both hip pitches with sign -1 (bending at the hips
/// brings the torso forward over fixed legs, as the thesis's sadness filter does, A.2).
/// TorsoRoll and the shoulder yaws are unbound.
/// @return the map
/// @ingroup robot
inline JointMap nao_joint_map() {
  JointMap map(nao_joint_channels());
  for (std::size_t i = 0; i < nao_joints.size(); ++i)
    map.set_limit(static_cast<Index>(i), {nao_joints[i].lower, nao_joints[i].upper,
                                          nao_joints[i].max_velocity});
  const auto bind = [&map](Role role, std::string_view joint, double sign) {
    map.bind(role, nao_joint_index(joint), sign);
  };
  bind(Role::HeadYaw, "HeadYaw", 1);
  bind(Role::HeadPitch, "HeadPitch", 1);
  bind(Role::TorsoPitch, "LHipPitch", -1);
  bind(Role::TorsoPitch, "RHipPitch", -1);
  bind(Role::LeftShoulderPitch, "LShoulderPitch", -1);
  bind(Role::RightShoulderPitch, "RShoulderPitch", -1);
  bind(Role::LeftShoulderRoll, "LShoulderRoll", 1);
  bind(Role::RightShoulderRoll, "RShoulderRoll", -1);
  bind(Role::LeftElbowYaw, "LElbowYaw", 1);
  bind(Role::RightElbowYaw, "RElbowYaw", 1);
  bind(Role::LeftElbowRoll, "LElbowRoll", -1);
  bind(Role::RightElbowRoll, "RElbowRoll", 1);
  bind(Role::LeftWristYaw, "LWristYaw", 1);
  bind(Role::RightWristYaw, "RWristYaw", 1);
  bind(Role::LeftHand, "LHand", 1);
  bind(Role::RightHand, "RHand", 1);
  bind(Role::LeftHipYawPitch, "LHipYawPitch", 1);
  bind(Role::RightHipYawPitch, "RHipYawPitch", 1);
  bind(Role::LeftHipPitch, "LHipPitch", -1);
  bind(Role::RightHipPitch, "RHipPitch", -1);
  bind(Role::LeftHipRoll, "LHipRoll", 1);
  bind(Role::RightHipRoll, "RHipRoll", -1);
  bind(Role::LeftKneePitch, "LKneePitch", 1);
  bind(Role::RightKneePitch, "RKneePitch", 1);
  bind(Role::LeftAnklePitch, "LAnklePitch", -1);
  bind(Role::RightAnklePitch, "RAnklePitch", -1);
  bind(Role::LeftAnkleRoll, "LAnkleRoll", 1);
  bind(Role::RightAnkleRoll, "RAnkleRoll", -1);
  return map;
}

/// @brief The 24 Kinect-style angles of the synthetic data (kinect_angle_channels() in
/// data/arm_mirroring.hpp, same order) with their roles.
///
/// The synthetic skeleton follows the roles' directions, so every sign is +1: zero is upright
/// with the arms hanging, shoulder pitch is positive forward and up, elbow roll positive when
/// bent, hip pitch positive when the thigh comes forward. Limits are a human's broad range,
/// ±π on every channel, with no velocity limit. The hands, ankle rolls and the Nao's hip
/// yaw-pitch are unbound.
/// @return the map
/// @ingroup robot
inline JointMap kinect_joint_map() {
  JointMap map({"head_pitch",       "head_yaw",        "spine_pitch",      "spine_roll",
                "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw",   "l_elbow_roll",
                "l_elbow_yaw",      "l_wrist_yaw",     "r_shoulder_pitch", "r_shoulder_roll",
                "r_shoulder_yaw",   "r_elbow_roll",    "r_elbow_yaw",      "r_wrist_yaw",
                "l_hip_pitch",      "l_hip_roll",      "l_knee_pitch",     "l_ankle_pitch",
                "r_hip_pitch",      "r_hip_roll",      "r_knee_pitch",     "r_ankle_pitch"});
  constexpr double pi = 3.14159265358979323846;
  for (Index c = 0; c < map.size(); ++c) map.set_limit(c, {-pi, pi});
  const std::pair<Role, std::string_view> roles[] = {
      {Role::HeadPitch, "head_pitch"},
      {Role::HeadYaw, "head_yaw"},
      {Role::TorsoPitch, "spine_pitch"},
      {Role::TorsoRoll, "spine_roll"},
      {Role::LeftShoulderPitch, "l_shoulder_pitch"},
      {Role::LeftShoulderRoll, "l_shoulder_roll"},
      {Role::LeftShoulderYaw, "l_shoulder_yaw"},
      {Role::LeftElbowRoll, "l_elbow_roll"},
      {Role::LeftElbowYaw, "l_elbow_yaw"},
      {Role::LeftWristYaw, "l_wrist_yaw"},
      {Role::RightShoulderPitch, "r_shoulder_pitch"},
      {Role::RightShoulderRoll, "r_shoulder_roll"},
      {Role::RightShoulderYaw, "r_shoulder_yaw"},
      {Role::RightElbowRoll, "r_elbow_roll"},
      {Role::RightElbowYaw, "r_elbow_yaw"},
      {Role::RightWristYaw, "r_wrist_yaw"},
      {Role::LeftHipPitch, "l_hip_pitch"},
      {Role::LeftHipRoll, "l_hip_roll"},
      {Role::LeftKneePitch, "l_knee_pitch"},
      {Role::LeftAnklePitch, "l_ankle_pitch"},
      {Role::RightHipPitch, "r_hip_pitch"},
      {Role::RightHipRoll, "r_hip_roll"},
      {Role::RightKneePitch, "r_knee_pitch"},
      {Role::RightAnklePitch, "r_ankle_pitch"}};
  for (const auto& [role, channel] : roles) map.bind(role, map.channel_index(channel), 1);
  return map;
}

}  // namespace duet
