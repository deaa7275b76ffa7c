// JointLimits: random walks far outside the Nao's limits never leave them, the velocity bound
// holds to the last bit of rounding and is reached, a slow in-limit signal passes bit for
// bit, excluded channels are clamped too, the first frame after reset has no velocity limit,
// the live path allocates nothing, and bad settings are named.
//
// Standalone:
//   g++ -std=c++20 -O2 -DEIGEN_RUNTIME_NO_MALLOC -Iinclude -Itests -isystem /usr/include/eigen3
//       tests/unit/filter/joint_limits_test.cpp -lgtest_main -lgtest -pthread

#include <duet/filter/joint_limits.hpp>

#include <support/support.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace joint_limits_test {
namespace {

using duet::Index;
using duet::JointLimits;
using duet::Matrix;
using duet::Recording;
using duet::Vector;

// A recording of the Nao's 26 channels, 20 frames per second.
Recording nao_recording(const Matrix& frames) {
  Recording r;
  r.frames = frames;
  r.frame_period = 0.05;
  r.channels = duet::nao_joint_map().channels();
  return r;
}

// A random walk whose values reach several radians: support::trajectory with a step of 0.3
// drifts to |x| of order 1-10 within a few hundred frames, far outside every Nao limit
// (the widest is HeadYaw's ±2.09 rad).
Recording wild_walk(std::uint64_t seed) {
  return nao_recording(support::trajectory(26, 2000, seed, 0.3));
}

TEST(JointLimitsTest, RandomWalksFarOutsideTheLimitsNeverLeaveThem) {
  const duet::JointMap nao = duet::nao_joint_map();
  for (const std::uint64_t seed : support::seeds) {
    const Recording walk = wild_walk(seed);
    // The input really is outside: thousands of the 52 000 values violate a limit.
    ASSERT_GT(nao.limit_violations(walk.frames), 1000) << "seed " << seed;
    for (const double period : {0.0, 0.05}) {
      const Recording out = duet::filter_trajectory(JointLimits{{.frame_period = period}}, walk);
      EXPECT_EQ(nao.limit_violations(out.frames), 0) << "seed " << seed << " period " << period;
      EXPECT_EQ(out.size(), walk.size());
      EXPECT_EQ(out.channels, walk.channels);
    }
  }
}

TEST(JointLimitsTest, ExcludedChannelsAreClampedToo) {
  // Exclusions keep the shaping filters off a channel, never the robot's limits.
  duet::JointMap body = duet::nao_joint_map();
  body.exclude(duet::Role::HeadPitch);
  body.exclude(duet::Role::LeftKneePitch);
  const Index head = duet::nao_joint_index("HeadPitch");
  const Index knee = duet::nao_joint_index("LKneePitch");
  const Recording walk = wild_walk(3);
  ASSERT_GT(walk.frames.row(head).maxCoeff(), body.limit(head).upper);
  ASSERT_LT(walk.frames.row(head).minCoeff(), body.limit(head).lower);
  const Recording out = duet::filter_trajectory(JointLimits{{.body = body}}, walk);
  EXPECT_EQ(body.limit_violations(out.frames), 0);
  EXPECT_EQ(out.frames.row(head).maxCoeff(), body.limit(head).upper);
  EXPECT_EQ(out.frames.row(head).minCoeff(), body.limit(head).lower);
  EXPECT_EQ(out.frames.row(knee).maxCoeff(), body.limit(knee).upper);
}

TEST(JointLimitsTest, TheVelocityBoundHoldsAndIsReached) {
  const duet::JointMap nao = duet::nao_joint_map();
  const double period = 0.05, scale = 0.5;
  const JointLimits filter{{.frame_period = period, .velocity_scale = scale}};
  for (const std::uint64_t seed : support::seeds) {
    const Recording walk = wild_walk(seed);
    const Recording out = duet::filter_trajectory(filter, walk);
    EXPECT_EQ(nao.limit_violations(out.frames), 0);
    // The first frame has no previous output: only the position limits apply.
    Vector first = walk.frames.col(0);
    nao.clamp(first);
    EXPECT_EQ(Vector(out.frames.col(0)), first);
    double largest_ratio = 0.0;
    for (Index c = 0; c < 26; ++c) {
      const double step = scale * nao.limit(c).max_velocity * period;
      EXPECT_EQ(filter.max_step()[c], step);
      for (Index t = 1; t < out.size(); ++t) {
        const double moved = std::abs(out.frames(c, t) - out.frames(c, t - 1));
        // A saturated y_t is y_{t−1} ± s rounded once (half an ulp of values up to 2.2:
        // 2.2e-16), and the difference is rounded once more (half an ulp of ≤ 0.42: 2.8e-17);
        // 4.5e-16 is twice their sum.
        EXPECT_LE(moved, step + 4.5e-16) << "channel " << c << " frame " << t;
        largest_ratio = std::max(largest_ratio, moved / step);
      }
    }
    // The walk moves up to ~1 rad per frame, far faster than any step (0.10-0.21 rad), so the
    // bound is active: some frame moves by the whole step (to rounding).
    EXPECT_NEAR(largest_ratio, 1.0, 1e-12) << "seed " << seed;
  }
}

TEST(JointLimitsTest, ASlowSignalInsideTheLimitsPassesBitForBit) {
  const duet::JointMap nao = duet::nao_joint_map();
  // Each channel: a sine about the middle of its range at 0.2 Hz with an amplitude of 40% of
  // the range, so it stays inside, and its speed 2π·0.2·amplitude is at most 51% of half the
  // channel's velocity limit (HeadYaw, the shoulder pitches and elbow yaws: 2.10 rad/s against
  // 4.13; computed from nao_joints).
  Matrix frames(26, 400);
  for (Index c = 0; c < 26; ++c) {
    const duet::ChannelLimit& l = nao.limit(c);
    const double middle = 0.5 * (l.lower + l.upper), amplitude = 0.4 * (l.upper - l.lower);
    for (Index t = 0; t < 400; ++t)
      frames(c, t) = middle + amplitude * std::sin(2.0 * std::numbers::pi * 0.2 * 0.05 *
                                                       static_cast<double>(t) +
                                                   static_cast<double>(c));
  }
  const Recording in = nao_recording(frames);
  for (const double period : {0.0, 0.05}) {
    const Recording out =
        duet::filter_trajectory(JointLimits{{.frame_period = period, .velocity_scale = 0.5}}, in);
    EXPECT_TRUE((out.frames.array() == in.frames.array()).all()) << "period " << period;
  }
}

TEST(JointLimitsTest, ResetDropsTheVelocityMemory) {
  JointLimits filter{{.frame_period = 0.05}};
  filter.prepare(26);
  const duet::JointMap nao = duet::nao_joint_map();
  const Index yaw = duet::nao_joint_index("HeadYaw");
  Vector x = Vector::Zero(26);
  filter.apply(x);
  Vector jump = Vector::Zero(26);
  jump[yaw] = 2.0;
  Vector y = jump;
  filter.apply(y);
  // HeadYaw may move 8.26797 rad/s · 0.05 s = 0.4133985 rad per frame.
  EXPECT_DOUBLE_EQ(y[yaw], 8.26797 * 0.05);
  filter.reset();
  y = jump;
  filter.apply(y);
  EXPECT_EQ(y[yaw], 2.0);  // inside ±2.08567, and no previous output after reset
  EXPECT_EQ(nao.limit_violations(y), 0);
}

TEST(JointLimitsTest, ChannelsWithoutAVelocityLimitOnlyClamp) {
  // The Kinect preset has ±π limits and no velocity limit: a jump of 3 rad passes.
  JointLimits filter{{.body = duet::kinect_joint_map(), .frame_period = 0.05}};
  filter.prepare(24);
  Vector x = Vector::Zero(24);
  filter.apply(x);
  x[0] = 3.0;
  x[1] = 4.0;
  filter.apply(x);
  EXPECT_EQ(x[0], 3.0);
  EXPECT_EQ(x[1], std::numbers::pi);
}

TEST(JointLimitsTest, ApplyAllocatesNothing) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
  JointLimits filter{{.frame_period = 0.05}};
  filter.prepare(26);
  const Recording walk = wild_walk(1);
  Matrix frames = walk.frames;
  Eigen::internal::set_is_malloc_allowed(false);
  for (Index t = 0; t < frames.cols(); ++t) filter.apply(frames.col(t));
  filter.reset();
  filter.apply(frames.col(0));
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(duet::nao_joint_map().limit_violations(frames), 0);
#else
  GTEST_SKIP() << "needs EIGEN_RUNTIME_NO_MALLOC";
#endif
}

TEST(JointLimitsTest, BadSettingsAreNamed) {
  EXPECT_TRUE(support::throws_with([] { JointLimits f{{.velocity_scale = 0.0}}; },
                                   {"JointLimits::JointLimits", "Params::velocity_scale is 0",
                                    "expected a finite value > 0"}));
  EXPECT_TRUE(support::throws_with(
      [] { JointLimits f{{.velocity_scale = std::numeric_limits<double>::infinity()}}; },
      {"Params::velocity_scale is inf"}));
  EXPECT_TRUE(support::throws_with([] { JointLimits f{{.frame_period = -0.05}}; },
                                   {"Params::frame_period is -0.05", "expected a finite value >= 0"}));
  EXPECT_TRUE(support::throws_with(
      [] { JointLimits f{{.frame_period = std::numeric_limits<double>::quiet_NaN()}}; },
      {"Params::frame_period is nan"}));
  EXPECT_TRUE(support::throws_with([] { JointLimits f{{.body = duet::JointMap{}}}; },
                                   {"Params::body has 0 channels"}));
  EXPECT_TRUE(support::throws_with([] { JointLimits{}.prepare(24); },
                                   {"JointLimits::prepare", "frames have 24 channels",
                                    "Params::body has 26"}));
  EXPECT_TRUE(support::throws_with(
      [] { (void)duet::filter_trajectory(JointLimits{}, nao_recording(Matrix::Zero(24, 3))); },
      {"frames have 24 channels"}));
}

}  // namespace
}  // namespace joint_limits_test
