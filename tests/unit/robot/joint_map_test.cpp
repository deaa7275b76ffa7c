#include <duet/data/arm_mirroring.hpp>
#include <duet/robot/joint_map.hpp>
#include <duet/robot/nao.hpp>

#include <support/support.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <set>
#include <string>

namespace joint_map_test {
namespace {

// The role value of a frame: the mean of sign × channel over the role's bindings.
double role_value(const duet::JointMap& map, duet::Role role, const duet::Vector& frame) {
  double sum = 0.0;
  const auto bindings = map.find(role);
  for (const duet::RoleBinding& b : bindings) sum += b.sign * frame[b.channel];
  return sum / static_cast<double>(bindings.size());
}

TEST(JointMapTest, RoleNamesRoundTripAndAreUnique) {
  std::set<std::string_view> names;
  for (std::size_t i = 0; i < duet::role_count; ++i) {
    const auto role = static_cast<duet::Role>(i);
    EXPECT_EQ(duet::role_from_name(duet::role_name(role)), role);
    EXPECT_TRUE(names.insert(duet::role_name(role)).second) << duet::role_name(role);
  }
  EXPECT_FALSE(duet::role_from_name("neck").has_value());
  static_assert(duet::role_from_name("head_pitch") == duet::Role::HeadPitch);
}

TEST(JointMapTest, NaoPresetHasTheTableLimitsAndBindsEveryRoleButThree) {
  const duet::JointMap nao = duet::nao_joint_map();
  ASSERT_EQ(nao.size(), 26);
  EXPECT_EQ(nao.channels(), duet::nao_joint_channels());
  for (std::size_t i = 0; i < duet::nao_joints.size(); ++i) {
    const duet::ChannelLimit& l = nao.limit(static_cast<duet::Index>(i));
    EXPECT_EQ(l.lower, duet::nao_joints[i].lower);
    EXPECT_EQ(l.upper, duet::nao_joints[i].upper);
    EXPECT_EQ(l.max_velocity, duet::nao_joints[i].max_velocity);
    EXPECT_FALSE(nao.excluded(static_cast<duet::Index>(i)));
  }
  // The Nao has no torso roll and no shoulder yaw (its elbow yaw turns the forearm).
  for (std::size_t i = 0; i < duet::role_count; ++i) {
    const auto role = static_cast<duet::Role>(i);
    const bool unbound = role == duet::Role::TorsoRoll || role == duet::Role::LeftShoulderYaw ||
                         role == duet::Role::RightShoulderYaw;
    EXPECT_EQ(nao.has(role), !unbound) << duet::role_name(role);
  }
  // No spine: torso pitch is both hip pitches, mirrored (thigh forward = hip pitch negative).
  const auto torso = nao.find(duet::Role::TorsoPitch);
  ASSERT_EQ(torso.size(), 2U);
  EXPECT_EQ(torso[0].channel, duet::nao_joint_index("LHipPitch"));
  EXPECT_EQ(torso[1].channel, duet::nao_joint_index("RHipPitch"));
  EXPECT_EQ(torso[0].sign, -1.0);
  EXPECT_EQ(torso[1].sign, -1.0);
}

TEST(JointMapTest, NaoSignsFollowAldebaransConventions) {
  // Aldebaran: shoulder pitch is -π/2 with the arm straight up and +π/2 hanging; so raising
  // an arm forward from hanging (1.45) to horizontal (0) raises the role by 1.45.
  const duet::JointMap nao = duet::nao_joint_map();
  duet::Vector hanging = duet::Vector::Zero(26), forward = duet::Vector::Zero(26);
  hanging[duet::nao_joint_index("LShoulderPitch")] = 1.45;
  hanging[duet::nao_joint_index("RShoulderPitch")] = 1.45;
  EXPECT_DOUBLE_EQ(role_value(nao, duet::Role::LeftShoulderPitch, forward) -
                       role_value(nao, duet::Role::LeftShoulderPitch, hanging),
                   1.45);
  // Arms outwards: LShoulderRoll positive, RShoulderRoll negative; both roles positive.
  duet::Vector wide = duet::Vector::Zero(26);
  wide[duet::nao_joint_index("LShoulderRoll")] = 0.5;
  wide[duet::nao_joint_index("RShoulderRoll")] = -0.5;
  EXPECT_DOUBLE_EQ(role_value(nao, duet::Role::LeftShoulderRoll, wide), 0.5);
  EXPECT_DOUBLE_EQ(role_value(nao, duet::Role::RightShoulderRoll, wide), 0.5);
  // Bent elbows: LElbowRoll negative, RElbowRoll positive; both roles positive.
  duet::Vector bent = duet::Vector::Zero(26);
  bent[duet::nao_joint_index("LElbowRoll")] = -1.0;
  bent[duet::nao_joint_index("RElbowRoll")] = 1.0;
  EXPECT_DOUBLE_EQ(role_value(nao, duet::Role::LeftElbowRoll, bent), 1.0);
  EXPECT_DOUBLE_EQ(role_value(nao, duet::Role::RightElbowRoll, bent), 1.0);
  // A crouch: hips flexed (negative), knees bent, shins forward (ankle pitch negative).
  duet::Vector crouch = duet::Vector::Zero(26);
  for (const char* s : {"L", "R"}) {
    crouch[duet::nao_joint_index(std::string(s) + "HipPitch")] = -0.85;
    crouch[duet::nao_joint_index(std::string(s) + "KneePitch")] = 1.75;
    crouch[duet::nao_joint_index(std::string(s) + "AnklePitch")] = -0.95;
  }
  EXPECT_DOUBLE_EQ(role_value(nao, duet::Role::LeftHipPitch, crouch), 0.85);
  EXPECT_DOUBLE_EQ(role_value(nao, duet::Role::RightKneePitch, crouch), 1.75);
  EXPECT_DOUBLE_EQ(role_value(nao, duet::Role::LeftAnklePitch, crouch), 0.95);
  EXPECT_DOUBLE_EQ(role_value(nao, duet::Role::TorsoPitch, crouch), 0.85);
}

TEST(JointMapTest, KinectPresetMatchesTheSyntheticChannels) {
  const duet::JointMap kinect = duet::kinect_joint_map();
  EXPECT_EQ(kinect.channels(), duet::kinect_angle_channels());
  for (const duet::RoleBinding& b : kinect.bindings()) EXPECT_EQ(b.sign, 1.0);
  EXPECT_EQ(kinect.bindings().size(), 24U);  // one role per channel
  EXPECT_EQ(kinect.find(duet::Role::TorsoPitch).at(0).channel, kinect.channel_index("spine_pitch"));
  EXPECT_FALSE(kinect.has(duet::Role::LeftHand));
  EXPECT_FALSE(kinect.has(duet::Role::LeftAnkleRoll));
  const double pi = 3.14159265358979323846;
  EXPECT_EQ(kinect.limit(0).lower, -pi);
  EXPECT_EQ(kinect.limit(0).upper, pi);
  EXPECT_EQ(kinect.limit(0).max_velocity, std::numeric_limits<double>::infinity());
}

TEST(JointMapTest, ClampsAndCountsViolations) {
  duet::JointMap map({"a", "b"});
  map.set_limit(0, {-1.0, 1.0});
  duet::Matrix frames(2, 3);
  frames << -2.0, 0.5, 3.0,  //
      100.0, -100.0, 0.0;    // b is unbounded
  EXPECT_EQ(map.limit_violations(frames), 2);
  duet::Vector frame = frames.col(2);
  map.clamp(frame);
  EXPECT_EQ(frame[0], 1.0);
  EXPECT_EQ(frame[1], 0.0);
}

TEST(JointMapTest, ExcludesChannelsAndRoles) {
  duet::JointMap nao = duet::nao_joint_map();
  nao.exclude(duet::Role::TorsoPitch);
  EXPECT_TRUE(nao.excluded(duet::nao_joint_index("LHipPitch")));
  EXPECT_TRUE(nao.excluded(duet::nao_joint_index("RHipPitch")));
  EXPECT_FALSE(nao.excluded(duet::nao_joint_index("HeadPitch")));
  nao.exclude(duet::nao_joint_index("LHipPitch"), false);
  EXPECT_FALSE(nao.excluded(duet::nao_joint_index("LHipPitch")));
}

TEST(JointMapTest, RebindsRoles) {
  duet::JointMap map({"neck", "waist"});
  EXPECT_FALSE(map.has(duet::Role::HeadPitch));
  map.bind(duet::Role::HeadPitch, 0, -1.0);
  EXPECT_EQ(map.find(duet::Role::HeadPitch).at(0).sign, -1.0);
  map.unbind(duet::Role::HeadPitch);
  EXPECT_FALSE(map.has(duet::Role::HeadPitch));
}

TEST(JointMapTest, RejectsBadInputNamingIt) {
  EXPECT_TRUE(support::throws_with([] { duet::JointMap({"a", "a"}); }, {"\"a\"", "unique"}));
  EXPECT_TRUE(support::throws_with([] { duet::JointMap({"a", ""}); }, {"channel 1", "empty"}));
  duet::JointMap map({"a", "b"});
  EXPECT_TRUE(support::throws_with([&] { map.set_limit(1, {1.0, -1.0}); },
                                   {"\"b\"", "lower limit 1", "upper limit -1"}));
  EXPECT_TRUE(support::throws_with([&] { map.set_limit(0, {0.0, 1.0, 0.0}); },
                                   {"max_velocity 0"}));
  EXPECT_TRUE(support::throws_with(
      [&] { map.set_limit(0, {std::numeric_limits<double>::quiet_NaN(), 1.0}); }, {"\"a\""}));
  EXPECT_TRUE(support::throws_with([&] { map.set_limit(2, {}); }, {"channel 2", "0 to 1"}));
  EXPECT_TRUE(support::throws_with([&] { map.bind(duet::Role::HeadYaw, 0, 2.0); },
                                   {"head_yaw", "sign 2"}));
  map.bind(duet::Role::HeadYaw, 0);
  EXPECT_TRUE(support::throws_with([&] { map.bind(duet::Role::HeadYaw, 0); },
                                   {"head_yaw", "already bound", "\"a\""}));
  EXPECT_TRUE(support::throws_with([&] { map.exclude(-1); }, {"channel -1"}));
}

}  // namespace
}  // namespace joint_map_test
