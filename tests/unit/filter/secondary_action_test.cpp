// SecondaryAction: the measured influence (x' − x)/(s − x) is weight(t) at every frame, the
// weight rises and decays as configured, unchosen and excluded channels are bit for bit
// unchanged, a short source ends the action, another frame period is interpolated, the Nao's
// limits hold, and bad settings throw naming the field.

#include <duet/data/defense.hpp>
#include <duet/filter/secondary_action.hpp>

#include <support/support.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace secondary_action_test {
namespace {

using duet::Index;
using duet::Matrix;
using duet::Recording;
using duet::Role;
using duet::SecondaryAction;

bool row_bitwise_equal(const Matrix& a, const Matrix& b, Index row) {
  for (Index t = 0; t < a.cols(); ++t)
    if (std::bit_cast<std::uint64_t>(a(row, t)) != std::bit_cast<std::uint64_t>(b(row, t)))
      return false;
  return true;
}

// The primary behaviour: the defense take's responder. The secondary action: a knee raise,
// the thesis's example (fig. 5.6) — another take's responder with the right hip and knee
// bent by up to 1 rad (within the Nao's limits: hip pitch −1.53..0.48 rad, knee −0.09..2.11).
Recording knee_raise() {
  Recording s = duet::defense({.seed = 8}).responder;
  const Index hip = duet::nao_joint_index("RHipPitch"), knee = duet::nao_joint_index("RKneePitch");
  for (Index t = 0; t < s.size(); ++t) {
    const double lift = std::sin(3.14159265358979 * static_cast<double>(t) / 80.0);
    s.frames(hip, t) = -0.4 - 0.6 * lift * lift;
    s.frames(knee, t) = 0.3 + 1.0 * lift * lift;
  }
  return s;
}

SecondaryAction::Params knee_params() {
  return {.source = knee_raise(),
          .roles = {Role::RightHipPitch, Role::RightKneePitch},
          .influence = 0.2,
          .start_seconds = 1.0,
          .blend_seconds = 0.5,
          .decay_seconds = 3.0};
}

TEST(SecondaryActionTest, MeasuredInfluenceIsTheWeightAtEveryFrame) {
  const Recording x = duet::defense().responder;
  const SecondaryAction filter(knee_params());
  const Recording out = filter.apply(x);
  const Recording& s = filter.params().source;
  ASSERT_EQ(filter.channels(),
            (std::vector<Index>{duet::nao_joint_index("RHipPitch"),
                                duet::nao_joint_index("RKneePitch")}));
  Index measured = 0;
  double largest = 0.0;
  for (const Index c : filter.channels())
    for (Index t = 0; t < x.size(); ++t) {
      const double w = filter.weight(static_cast<double>(t) * x.frame_period);
      largest = std::max(largest, w);
      const double gap = s.frames(c, t) - x.frames(c, t);
      if (w == 0.0) {
        EXPECT_EQ(out.frames(c, t), x.frames(c, t)) << "channel " << c << ", frame " << t;
        continue;
      }
      // Where the recordings nearly agree the ratio is rounding over a tiny gap; elsewhere
      // x' = x + w·gap is computed once, so the ratio is w up to a few roundings of x' − x
      // (|x| < 2.2, so about 1e-15 absolute) divided by |gap| ≥ 1e-3.
      if (std::abs(gap) < 1e-3) continue;
      EXPECT_NEAR((out.frames(c, t) - x.frames(c, t)) / gap, w, 1e-11)
          << "channel " << c << ", frame " << t;
      ++measured;
    }
  // w > 0 on frames 21..89 (1.05 s to 4.45 s): 69 frames on 2 channels, 138 ratios, all of
  // them with a gap of at least 1e-3 here (measured: 138).
  EXPECT_GE(measured, 130);
  EXPECT_DOUBLE_EQ(largest, 0.2);  // the frame at 1.5 s sits on the peak
}

TEST(SecondaryActionTest, WeightRisesAndDecaysAsConfigured) {
  const SecondaryAction filter(knee_params());  // start 1 s, blend 0.5 s, decay 3 s, peak 0.2
  EXPECT_EQ(filter.weight(0.0), 0.0);
  EXPECT_EQ(filter.weight(0.999), 0.0);
  EXPECT_EQ(filter.weight(1.0), 0.0);
  // The smooth step S(u) = 3u² − 2u³: S(1/2) = 1/2, S(1/4) = 5/32, S(3/4) = 27/32.
  EXPECT_DOUBLE_EQ(filter.weight(1.125), 0.2 * 5.0 / 32.0);
  EXPECT_DOUBLE_EQ(filter.weight(1.25), 0.1);
  EXPECT_DOUBLE_EQ(filter.weight(1.5), 0.2);
  EXPECT_DOUBLE_EQ(filter.weight(1.5 + 0.75), 0.2 * (1.0 - 5.0 / 32.0));
  EXPECT_DOUBLE_EQ(filter.weight(3.0), 0.1);
  EXPECT_NEAR(filter.weight(1.5 + 2.25), 0.2 * (1.0 - 27.0 / 32.0), 1e-15);
  EXPECT_EQ(filter.weight(4.5), 0.0);
  EXPECT_EQ(filter.weight(10.0), 0.0);
  // Rising, then falling, over a fine grid; flat (slope 0) at both ends of both phases:
  // S(u) ≈ 3u² near 0, so 1 ms into a 0.5 s rise w is 0.2·3·(0.002)² = 2.4e-6.
  double previous = 0.0;
  for (int i = 0; i <= 360; ++i) {  // 1 s to 4.6 s in steps of 10 ms
    const double t = 1.0 + 0.01 * i, w = filter.weight(t);
    if (i <= 50)
      EXPECT_GE(w, previous) << t;
    else
      EXPECT_LE(w, previous) << t;
    previous = w;
  }
  EXPECT_NEAR(filter.weight(1.001), 2.4e-6, 1e-8);
  EXPECT_NEAR(filter.weight(1.499), 0.2 - 2.4e-6, 1e-8);
  EXPECT_NEAR(filter.weight(4.499), 0.2 * 3.0 * (0.001 / 3.0) * (0.001 / 3.0), 1e-10);
  // Zero durations make the edges steps.
  SecondaryAction::Params steps = knee_params();
  steps.blend_seconds = 0.0;
  steps.decay_seconds = 0.0;
  const SecondaryAction step(steps);
  EXPECT_EQ(step.weight(0.99), 0.0);
  EXPECT_EQ(step.weight(1.0), 0.2);
  EXPECT_EQ(step.weight(1.01), 0.0);
}

TEST(SecondaryActionTest, OtherChannelsAndExcludedOnesAreUnchanged) {
  const Recording x = duet::defense().responder;
  SecondaryAction::Params p = knee_params();
  p.roles.push_back(Role::HeadPitch);
  p.body.exclude(Role::HeadPitch);
  const SecondaryAction filter(p);
  const Recording out = filter.apply(x);
  const Index knee = duet::nao_joint_index("RKneePitch");
  for (Index c = 0; c < x.dimension(); ++c)
    if (c != knee && c != duet::nao_joint_index("RHipPitch")) {
      EXPECT_TRUE(row_bitwise_equal(out.frames, x.frames, c))
          << x.channels[static_cast<std::size_t>(c)];
    }
  EXPECT_FALSE(row_bitwise_equal(out.frames, x.frames, knee));
  EXPECT_EQ(p.body.limit_violations(out.frames), 0);
  EXPECT_EQ(out.channels, x.channels);
}

TEST(SecondaryActionTest, AShortSourceEndsTheAction) {
  const Recording x = duet::defense().responder;
  SecondaryAction::Params p = knee_params();
  p.source.frames = p.source.frames.leftCols(50).eval();  // 0 .. 2.45 s
  const SecondaryAction filter(p);
  // At the source's last frame the weight is still 0.2·(1 − S(0.95 s / 3 s)) ≈ 0.15.
  const double u = 0.95 / 3.0;
  EXPECT_NEAR(filter.weight(2.45), 0.2 * (1.0 - u * u * (3.0 - 2.0 * u)), 1e-12);
  EXPECT_EQ(filter.weight(2.5), 0.0);
  const Recording out = filter.apply(x);
  const Index knee = duet::nao_joint_index("RKneePitch");
  EXPECT_NE(out.frames(knee, 49), x.frames(knee, 49));
  for (Index t = 50; t < x.size(); ++t) EXPECT_EQ(out.frames(knee, t), x.frames(knee, t)) << t;
}

TEST(SecondaryActionTest, ASourceOnAnotherClockIsInterpolated) {
  // A source at 10 frames per second whose knee is a straight line in time: linear
  // interpolation between its frames is exact, so x' = x + w·(a + b·t − x) at 20 fps.
  const Recording x = duet::defense().responder;
  SecondaryAction::Params p = knee_params();
  p.source.frame_period = 0.1;
  p.source.frames = p.source.frames.leftCols(100).eval();  // 9.9 s
  const Index knee = duet::nao_joint_index("RKneePitch");
  for (Index t = 0; t < 100; ++t) p.source.frames(knee, t) = 0.2 + 0.1 * (0.1 * static_cast<double>(t));
  const SecondaryAction filter(p);
  const Recording out = filter.apply(x);
  for (Index t = 0; t < x.size(); ++t) {
    const double seconds = 0.05 * static_cast<double>(t);
    const double w = filter.weight(seconds);
    const double expected = x.frames(knee, t) + w * (0.2 + 0.1 * seconds - x.frames(knee, t));
    EXPECT_NEAR(out.frames(knee, t), expected, 1e-14) << t;
  }
}

TEST(SecondaryActionTest, DefaultChangesNothing) {
  const Recording x = duet::defense().responder;
  const Recording out = SecondaryAction().apply(x);
  EXPECT_EQ(out.frames, x.frames);
  EXPECT_EQ(SecondaryAction().weight(1.0), 0.0);
}

TEST(SecondaryActionTest, BadParamsAndRecordingsThrowNamingTheField) {
  using P = SecondaryAction::Params;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(support::throws_with([] { SecondaryAction(P{.influence = 1.5}); },
                                   {"SecondaryAction", "Params::influence is 1.5", "0 to 1"}));
  EXPECT_TRUE(support::throws_with([nan] { SecondaryAction(P{.influence = nan}); },
                                   {"Params::influence is nan"}));
  EXPECT_TRUE(support::throws_with([] { SecondaryAction(P{.start_seconds = -1.0}); },
                                   {"Params::start_seconds is -1", ">= 0"}));
  EXPECT_TRUE(support::throws_with([nan] { SecondaryAction(P{.blend_seconds = nan}); },
                                   {"Params::blend_seconds is nan"}));
  EXPECT_TRUE(support::throws_with(
      [] { SecondaryAction(P{.decay_seconds = std::numeric_limits<double>::infinity()}); },
      {"Params::decay_seconds is inf"}));
  // With roles: the source must be there and fit the body; the roles must be bound.
  EXPECT_TRUE(support::throws_with([] { SecondaryAction(P{.roles = {Role::HeadPitch}}); },
                                   {"Params::source is empty"}));
  EXPECT_TRUE(support::throws_with(
      [] {
        SecondaryAction(P{.body = duet::kinect_joint_map(), .source = knee_raise(),
                          .roles = {Role::LeftKneePitch, Role::LeftHand}});
      },
      {"Params::roles[1] is left_hand", "does not bind"}));
  EXPECT_TRUE(support::throws_with(
      [] {
        SecondaryAction(P{.body = duet::kinect_joint_map(), .source = knee_raise(),
                          .roles = {Role::LeftKneePitch}});
      },
      {"Params::source has 26 channels but Params::body has 24"}));
  Recording renamed = knee_raise();
  renamed.channels[3] = "Neck";
  EXPECT_TRUE(support::throws_with(
      [&] { SecondaryAction(P{.source = renamed, .roles = {Role::HeadPitch}}); },
      {"Params::source's channel 3 is \"Neck\""}));
  Recording broken = knee_raise();
  broken.frames(0, 5) = nan;
  EXPECT_TRUE(support::throws_with(
      [&] { SecondaryAction(P{.source = broken, .roles = {Role::HeadPitch}}); },
      {"Params::source holds NaN or Inf in frame 5"}));
  // The primary recording must fit the body (and with it the source).
  Recording kinect;
  kinect.frames = Matrix::Zero(24, 10);
  EXPECT_TRUE(support::throws_with([&] { (void)SecondaryAction(knee_params()).apply(kinect); },
                                   {"SecondaryAction::apply", "24 channels", "joint map has 26"}));
}

}  // namespace
}  // namespace secondary_action_test
