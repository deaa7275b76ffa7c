#include <duet/robot/nao.hpp>

#include <support/reference_data.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace nao_test {
namespace {

// The joints in the order of the CSV (and of NAOqi's "Body" chain in the URDF).
const std::vector<std::string> csv_order = {
    "HeadYaw",        "HeadPitch",     "LHipYawPitch", "LHipRoll",    "LHipPitch",  "LKneePitch",
    "LAnklePitch",    "LAnkleRoll",    "RHipYawPitch", "RHipRoll",    "RHipPitch",  "RKneePitch",
    "RAnklePitch",    "RAnkleRoll",    "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll",
    "LWristYaw",      "LHand",         "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll",
    "RWristYaw",      "RHand"};

TEST(NaoTest, TableHas26JointsWithOrderedLimitsAndUniqueNames) {
  static_assert(duet::nao_joints.size() == 26);
  std::set<std::string_view> names;
  for (std::size_t i = 0; i < duet::nao_joints.size(); ++i) {
    const duet::JointLimit& j = duet::nao_joints[i];
    EXPECT_LT(j.lower, j.upper) << j.name;
    EXPECT_GT(j.max_velocity, 0.0) << j.name;
    EXPECT_TRUE(names.insert(j.name).second) << "duplicate " << j.name;
    EXPECT_EQ(j.name, csv_order[i]) << "row " << i;
  }
  EXPECT_EQ(duet::nao_joint_channels(), csv_order);
}

TEST(NaoTest, IndexByNameAndConventions) {
  static_assert(duet::nao_joint_index("HeadYaw") == 0);
  static_assert(duet::nao_joint_index("RHand") == 25);
  static_assert(duet::nao_joint_index("LShoulderPitch") == 14);
  static_assert(duet::nao_joint_index("Nose") == -1);
  EXPECT_EQ(duet::nao_joint_index("lshoulderpitch"), -1);  // names are case-sensitive
  for (std::size_t i = 0; i < csv_order.size(); ++i)
    EXPECT_EQ(duet::nao_joint_index(csv_order[i]), static_cast<duet::Index>(i));
  // Left and right arm limits are mirrored (README of the data); the elbows bend with
  // opposite signs, which the scenarios rely on.
  const auto limit = [](const char* name) { return duet::nao_joints[static_cast<std::size_t>(duet::nao_joint_index(name))]; };
  EXPECT_EQ(limit("LShoulderRoll").lower, -limit("RShoulderRoll").upper);
  EXPECT_EQ(limit("LElbowRoll").upper, -limit("RElbowRoll").lower);
  EXPECT_LT(limit("LElbowRoll").upper, 0.0);
  EXPECT_GT(limit("RElbowRoll").lower, 0.0);
  // RHipYawPitch mimics LHipYawPitch: the same limits.
  EXPECT_EQ(limit("LHipYawPitch").lower, limit("RHipYawPitch").lower);
  EXPECT_EQ(limit("LHipYawPitch").upper, limit("RHipYawPitch").upper);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

TEST(NaoDataTest, CompiledNumbersEqualTheCsv) {
  const std::filesystem::path csv = support::reference_data("nao/joint_limits.csv");
  DUET_REQUIRE_REFERENCE_DATA(csv);
  std::ifstream in(csv);
  ASSERT_TRUE(in) << csv;
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const std::vector<std::string> header = split(line);
  const auto column = [&](const char* name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name << " in " << csv;
    return std::size_t{0};
  };
  const std::size_t joint = column("joint"), lower = column("lower"), upper = column("upper"),
                    velocity = column("max_velocity_rad_per_s");
  std::size_t row = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line);
    ASSERT_GT(f.size(), velocity) << line;
    ASSERT_LT(row, duet::nao_joints.size()) << "more rows than joints: " << line;
    const duet::JointLimit& j = duet::nao_joints[row];
    EXPECT_EQ(j.name, f[joint]) << "row " << row;
    // strtod of the CSV's text and the compiler's reading of the same literal give the same
    // double, so the comparison is exact.
    EXPECT_EQ(j.lower, std::strtod(f[lower].c_str(), nullptr)) << j.name;
    EXPECT_EQ(j.upper, std::strtod(f[upper].c_str(), nullptr)) << j.name;
    EXPECT_EQ(j.max_velocity, std::strtod(f[velocity].c_str(), nullptr)) << j.name;
    ++row;
  }
  EXPECT_EQ(row, duet::nao_joints.size());
}

}  // namespace
}  // namespace nao_test
