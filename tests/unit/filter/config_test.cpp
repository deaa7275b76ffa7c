#include <duet/data/defense.hpp>
#include <duet/filter/config.hpp>

#include <support/support.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace config_test {
namespace {

// Runs `text` through the loader and expects a duet::FormatError containing every fragment.
::testing::AssertionResult rejects(const std::string& text,
                                   std::initializer_list<std::string> fragments) {
  return support::throws_with<duet::FormatError>(
      [&] { (void)duet::parse_filter_config(text, "test.toml"); }, fragments);
}

TEST(FilterConfigTest, AnEmptyFileIsTheNaoWithNoFilters) {
  const duet::FilterConfig c = duet::parse_filter_config("");
  EXPECT_EQ(c.body.channels(), duet::nao_joint_channels());
  EXPECT_TRUE(c.trajectory.empty());
  EXPECT_TRUE(c.posture.empty());
  EXPECT_TRUE(c.frame.empty());
}

TEST(FilterConfigTest, ReadsPresetLimitsRolesAndExclusions) {
  const duet::FilterConfig c = duet::parse_filter_config(R"(
[body]
preset = "nao"
exclude = ["HeadYaw", "left_hand"]

[body.limits.HeadPitch]
lower = -0.5
upper = 0.25
max_velocity = 2

[body.roles]
torso_pitch = "-LHipPitch"
)");
  const duet::Index head_pitch = duet::nao_joint_index("HeadPitch");
  EXPECT_EQ(c.body.limit(head_pitch).lower, -0.5);
  EXPECT_EQ(c.body.limit(head_pitch).upper, 0.25);
  EXPECT_EQ(c.body.limit(head_pitch).max_velocity, 2.0);
  // Limits not given keep the preset's.
  EXPECT_EQ(c.body.limit(0).upper, duet::nao_joints[0].upper);
  EXPECT_TRUE(c.body.excluded(duet::nao_joint_index("HeadYaw")));
  EXPECT_TRUE(c.body.excluded(duet::nao_joint_index("LHand")));
  EXPECT_FALSE(c.body.excluded(head_pitch));
  const auto torso = c.body.find(duet::Role::TorsoPitch);
  ASSERT_EQ(torso.size(), 1U);
  EXPECT_EQ(torso[0].channel, duet::nao_joint_index("LHipPitch"));
  EXPECT_EQ(torso[0].sign, -1.0);
}

TEST(FilterConfigTest, ReadsAKinectPresetAndOwnChannels) {
  EXPECT_EQ(duet::parse_filter_config("[body]\npreset = \"kinect\"\n").body.size(), 24);
  const duet::FilterConfig c = duet::parse_filter_config(R"(
[body]
channels = ["neck", "waist"]
[body.roles]
head_pitch = "neck"
torso_pitch = ["waist"]
[body.limits.neck]
lower = -1
upper = 1
)");
  EXPECT_EQ(c.body.size(), 2);
  EXPECT_EQ(c.body.find(duet::Role::HeadPitch).at(0).channel, 0);
  EXPECT_EQ(c.body.limit(0).upper, 1.0);
  EXPECT_TRUE(std::isinf(c.body.limit(1).upper));
}

TEST(FilterConfigTest, BuildsTheFrameAndPostureChainsInFileOrder) {
  duet::FilterConfig c = duet::parse_filter_config(R"(
[body]
channels = ["a"]
[body.limits.a]
lower = -1
upper = 1

[[frame]]
type = "moving_mean"
window = 2
[[frame]]
type = "joint_limits"

[[posture]]
type = "exaggeration"
factor = 2
)");
  c.frame.prepare(1);
  duet::Vector x(1);
  x[0] = 4.0;
  c.frame.apply(x);  // mean of {4} = 4, clamped to 1
  EXPECT_EQ(x[0], 1.0);
  x[0] = -2.0;
  c.frame.apply(x);  // mean of {4, -2} = 1, inside
  EXPECT_EQ(x[0], 1.0);
  duet::Matrix p(1, 2);
  p << 0.0, 2.0;  // mean 1: distances 1 doubled
  const duet::Matrix q = c.posture.apply(p);
  EXPECT_EQ(q(0, 0), -1.0);
  EXPECT_EQ(q(0, 1), 3.0);
}

TEST(FilterConfigTest, BuildsTheTrajectoryChainAsTheSameFiltersInCode) {
  const duet::FilterConfig c = duet::parse_filter_config(R"(
[body]
exclude = ["HeadYaw"]

[[trajectory]]
type = "sadness"
head_pitch_offset = 0.2
seed = 3

[[trajectory]]
type = "arcs"
spline = "akima"
min_prominence = 0.02

[[trajectory]]
type = "anger"
factor = 1.25
planted = ["left_knee_pitch", "right_knee_pitch"]
)");
  duet::JointMap body = duet::nao_joint_map();
  body.exclude(duet::nao_joint_index("HeadYaw"));
  const auto in_code =
      duet::Sadness{{.body = body, .head_pitch_offset = 0.2, .seed = 3}} |
      duet::Arcs{{.body = body,
                  .spline = {.kind = duet::SplineKind::Akima},
                  .peaks = {.min_prominence = 0.02}}} |
      duet::Anger{{.body = body,
                   .factor = 1.25,
                   .planted = {duet::Role::LeftKneePitch, duet::Role::RightKneePitch}}};
  const duet::Recording take = duet::defense({.seed = 2}).responder;
  EXPECT_EQ(c.trajectory.apply(take).frames, in_code.apply(take).frames);  // bit for bit
  EXPECT_NE(c.trajectory.apply(take).frames, take.frames);
}

TEST(FilterConfigTest, BadFilesNameTheKeyAndLine) {
  EXPECT_TRUE(rejects("[[trajectory]]\ntype = \"sadness\"\nhead_pitch_offst = 0.2\n",
                      {"line 3", "trajectory[0].head_pitch_offst", "not a setting"}));
  EXPECT_TRUE(rejects("[[trajectory]]\ntype = \"anger\"\nplanted = [\"left_foot\"]\n",
                      {"line 3", "trajectory[0].planted", "unknown role \"left_foot\""}));
  EXPECT_TRUE(rejects("[[trajectory]]\ntype = \"arcs\"\nspline = \"bezier\"\n",
                      {"line 3", "trajectory[0].spline", "\"bezier\""}));
  EXPECT_TRUE(rejects("[[trajectory]]\ntype = \"sadness\"\nsmooth = 1\n",
                      {"line 3", "trajectory[0].smooth", "true or false"}));
  EXPECT_TRUE(rejects("[[trajectory]]\ntype = \"sadness\"\nsmoothing_lambda = nan\n",
                      {"line 3", "trajectory[0].smoothing_lambda", "is nan"}));
  // Settings valid one by one but not together: the filter's own check, with the table's line.
  EXPECT_TRUE(rejects(
      "\n[[trajectory]]\ntype = \"sadness\"\nhead_sway_min_period = 9\nhead_sway_max_period = 3\n",
      {"line 2", "trajectory[0]", "not a valid sadness filter", "head_sway"}));
  EXPECT_TRUE(rejects("[body]\npreset = \"nao\"\n[body.roles]\nneck_tilt = \"HeadPitch\"\n",
                      {"test.toml line 4", "body.roles.neck_tilt", "not a role"}));
  EXPECT_TRUE(rejects("[body]\nexclude = [\"HeadYaw\", \"elbow\"]\n",
                      {"line 2", "body.exclude", "\"elbow\""}));
  EXPECT_TRUE(rejects("[body.limits.HeadPitch]\nlower = 0.5\nupper = 0.1\n",
                      {"line 1", "body.limits.HeadPitch", "lower limit 0.5", "upper limit 0.1"}));
  EXPECT_TRUE(rejects("[body.limits.HeadPitch]\nlower = \"low\"\n",
                      {"line 2", "body.limits.HeadPitch.lower", "string", "expected a number"}));
  EXPECT_TRUE(rejects("[body.limits.Tail]\nlower = 0\n", {"body.limits.Tail", "unknown channel"}));
  EXPECT_TRUE(rejects("[body]\npreset = \"robot\"\n", {"line 2", "body.preset", "\"robot\""}));
  EXPECT_TRUE(rejects("[body]\npresets = \"nao\"\n", {"line 2", "body.presets", "not a setting"}));
  EXPECT_TRUE(rejects("[[frame]]\ntype = \"moving_mean\"\nwindow = 0\n",
                      {"line 3", "frame[0].window", "at least 1"}));
  EXPECT_TRUE(rejects("[[frame]]\ntype = \"moving_mean\"\nwindow = 2.5\n",
                      {"line 3", "frame[0].window", "expected an integer"}));
  EXPECT_TRUE(rejects("[[frame]]\ntype = \"blur\"\n", {"line 2", "frame[0].type", "\"blur\""}));
  EXPECT_TRUE(rejects("[[frame]]\nwindow = 3\n", {"line 1", "frame[0]", "no \"type\""}));
  EXPECT_TRUE(rejects("[[posture]]\ntype = \"exaggeration\"\nfactor = -1\n",
                      {"line 3", "posture[0].factor", "> 0"}));
  EXPECT_TRUE(rejects("frame = 3\n", {"line 1", "frame", "integer"}));
  EXPECT_TRUE(rejects("[body\n", {"test.toml line 1"}));  // a syntax error
}

TEST(FilterConfigTest, ReadsAFileAndReportsAMissingOne) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "duet_config_test.toml";
  {
    std::ofstream out(path);
    out << "[body]\npreset = \"kinect\"\nexclude = [\"head_yaw\"]\n";
  }
  const duet::FilterConfig c = duet::read_filter_config(path);
  EXPECT_TRUE(c.body.excluded(c.body.channel_index("head_yaw")));
  std::filesystem::remove(path);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::read_filter_config(path); }, {"cannot open", "duet_config_test.toml"}));
}

}  // namespace
}  // namespace config_test
