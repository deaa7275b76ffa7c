// The emotion filters (thesis 5.2): each one's defining property measured on the defense take
// (duet::defense(), default seed 7) — the responder, a Nao in nao_joint_map()'s 26 channels,
// and the user, a Kinect-style skeleton in kinect_joint_map()'s 24 — plus closed forms of
// the posture steps, exclusions, determinism and errors.
//
// Standalone:
//   g++ -std=c++20 -O2 -Iinclude -Itests -isystem /usr/include/eigen3
//       tests/unit/filter/emotions_test.cpp -lgtest_main -lgtest -pthread

#include <duet/data/defense.hpp>
#include <duet/filter/emotions.hpp>

#include <support/support.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace emotions_test {
namespace {

using duet::Anger;
using duet::Happiness;
using duet::Index;
using duet::JointMap;
using duet::Matrix;
using duet::Recording;
using duet::Role;
using duet::Sadness;
using duet::Vector;

// One skeleton under test: a recording of it and its map.
struct Skeleton {
  const char* name;
  Recording recording;
  JointMap body;
};

// The defense take's two people: the Nao defender and the Kinect-style attacker.
std::vector<Skeleton> skeletons() {
  const duet::Demonstration demo = duet::defense();
  return {{"nao", demo.responder, duet::nao_joint_map()},
          {"kinect", demo.user, duet::kinect_joint_map()}};
}

double mean(const Vector& v) { return v.mean(); }
double spread(const Vector& v) { return std::sqrt((v.array() - v.mean()).square().mean()); }

// The channels a mask flags (or, with `flagged` false, does not flag).
std::vector<Index> where(const std::vector<bool>& mask, bool flagged = true) {
  std::vector<Index> out;
  for (std::size_t c = 0; c < mask.size(); ++c)
    if (mask[c] == flagged) out.push_back(static_cast<Index>(c));
  return out;
}

// Whether two rows are equal bit for bit (== on doubles; the data has no NaN).
bool same_row(const Matrix& a, const Matrix& b, Index row) {
  return (a.row(row).array() == b.row(row).array()).all();
}

// ------------------------------------------------------------------------------- Sadness

TEST(SadnessTest, LowersTheGazeSlowsTheMotionAndStaysWithinTheLimits) {
  for (const Skeleton& s : skeletons()) {
    SCOPED_TRACE(s.name);
    Sadness::Params p;
    p.body = s.body;
    const Recording sad = Sadness(p).apply(s.recording);
    ASSERT_EQ(sad.frames.rows(), s.recording.frames.rows());
    ASSERT_EQ(sad.frames.cols(), s.recording.frames.cols());
    const double gaze_before = mean(duet::role_trajectory(s.recording, s.body, Role::HeadPitch));
    const double gaze_after = mean(duet::role_trajectory(sad, s.body, Role::HeadPitch));
    const double speed_before = duet::mean_absolute_velocity(s.recording);
    const double speed_after = duet::mean_absolute_velocity(sad);
    std::printf("[ measured ] %s sadness: mean head pitch %.4f -> %.4f rad, mean |velocity| "
                "%.4f -> %.4f rad/s (ratio %.3f)\n",
                s.name, gaze_before, gaze_after, speed_before, speed_after,
                speed_after / speed_before);
    // Looks further down: each frame's head pitch v becomes min(v + 0.3, max(v, 0.45)), so it
    // gains 0.3 where v ≤ 0.15 and less in the cover and the crouch (v up to 0.39 on the Nao).
    // Measured mean gain 0.26 Nao (the defender's chin is down in the cover), 0.30 Kinect.
    // 0.15 leaves room for the smoothing's own change of the head channel (0.01 on average)
    // and fails if the gaze step is missing or halved.
    EXPECT_GT(gaze_after, gaze_before + 0.15);
    // Slower: the spline through the extremes removes the sensor noise and the idle sway,
    // which make up much of the recorded speed, and its penalty rounds the fastest strikes
    // (measured ratio 0.51 Nao, 0.34 Kinect); 0.8 leaves a wide margin for the head sway,
    // which is in the measurement too.
    EXPECT_LT(speed_after, 0.8 * speed_before);
    EXPECT_EQ(s.body.limit_violations(sad.frames), 0);
  }
}

TEST(SadnessTest, SmoothingChangesTheMotionOnlySlightly) {
  // With every posture offset and the sway off, only the spline remains. Thesis 5.2.2: "the
  // final movement is only changed slightly but the execution appears smoother". Measured mean
  // |change| 0.012 rad Nao, 0.011 Kinect (about the sensor noise it removes, 0.5° = 0.0087
  // rad, plus the rounded peaks of the fastest strikes, up to 0.29 rad Nao and 0.46 Kinect
  // at single frames); 0.03 rad (1.7°) bounds the mean with margin.
  for (const Skeleton& s : skeletons()) {
    SCOPED_TRACE(s.name);
    Sadness::Params p;
    p.body = s.body;
    p.head_pitch_offset = 0.0;
    p.head_sway_amplitude = 0.0;
    p.torso_pitch_offset = 0.0;
    p.shoulder_pitch_offset = 0.0;
    const Recording smooth = Sadness(p).apply(s.recording);
    const double change = (smooth.frames - s.recording.frames).cwiseAbs().mean();
    std::printf("[ measured ] %s sadness smoothing alone: mean |change| %.4f rad, speed ratio "
                "%.3f\n",
                s.name, change,
                duet::mean_absolute_velocity(smooth) / duet::mean_absolute_velocity(s.recording));
    EXPECT_LT(change, 0.03);
    EXPECT_LT(duet::mean_absolute_velocity(smooth), duet::mean_absolute_velocity(s.recording));
  }
}

TEST(SadnessTest, TheSplineInterpolatesTheControlPointsAtLambdaZero) {
  // λ = 0 is the natural cubic spline through the control points, so the smoothed channel
  // equals the recorded one there (to rounding of a few ulps of the 1-rad values).
  const Skeleton nao = skeletons()[0];
  const Index channel = duet::nao_joint_index("LShoulderPitch");
  const Vector x = nao.recording.frames.row(channel).transpose();
  const std::vector<Index> knots = duet::detail::peak_knots(x, 0.05, 0.25 / 0.05);
  ASSERT_GE(knots.size(), duet::detail::min_peak_knots);
  // The ends, and no gap longer than 0.25 s (5 frames).
  EXPECT_EQ(knots.front(), 0);
  EXPECT_EQ(knots.back(), x.size() - 1);
  for (std::size_t i = 1; i < knots.size(); ++i) {
    EXPECT_GT(knots[i], knots[i - 1]);
    EXPECT_LE(knots[i] - knots[i - 1], 5);
  }
  Vector y = x;
  duet::detail::smooth_through_peaks(y, 0.05, 0.05, 0.25, 0.0);
  for (const Index k : knots) EXPECT_NEAR(y[k], x[k], 1e-12) << "knot " << k;
}

TEST(SadnessTest, PostureStepsFollowTheirFormulas) {
  // Without smoothing and sway: HeadPitch v -> min(v + 0.3, max(v, 0.45)); TorsoPitch +0.25
  // (the Nao's hip pitches, sign -1: -0.25 each); shoulder pitch roles -0.25 (the Nao's
  // shoulder pitch channels, sign -1: +0.25). Then the limits. Every other channel unchanged.
  const Skeleton nao = skeletons()[0];
  Sadness::Params p;
  p.smooth = false;
  p.head_sway_amplitude = 0.0;
  const Recording sad = Sadness(p).apply(nao.recording);
  const Matrix& x = nao.recording.frames;
  const auto limit = [&](Index c, double v) {
    return std::clamp(v, nao.body.limit(c).lower, nao.body.limit(c).upper);
  };
  const Index head = duet::nao_joint_index("HeadPitch");
  const Index lhip = duet::nao_joint_index("LHipPitch"), rhip = duet::nao_joint_index("RHipPitch");
  const Index lsh = duet::nao_joint_index("LShoulderPitch"),
              rsh = duet::nao_joint_index("RShoulderPitch");
  for (Index t = 0; t < x.cols(); ++t) {
    const double v = x(head, t);
    EXPECT_EQ(sad.frames(head, t), limit(head, std::min(v + 0.3, std::max(v, 0.45)))) << t;
    EXPECT_EQ(sad.frames(lhip, t), limit(lhip, -(-x(lhip, t) + 0.25))) << t;
    EXPECT_EQ(sad.frames(rhip, t), limit(rhip, -(-x(rhip, t) + 0.25))) << t;
    EXPECT_EQ(sad.frames(lsh, t), limit(lsh, -(-x(lsh, t) - 0.25))) << t;
    EXPECT_EQ(sad.frames(rsh, t), limit(rsh, -(-x(rsh, t) - 0.25))) << t;
  }
  for (Index c = 0; c < x.rows(); ++c) {
    if (c == head || c == lhip || c == rhip || c == lsh || c == rsh) continue;
    EXPECT_TRUE(same_row(sad.frames, x, c)) << nao.body.channels()[static_cast<std::size_t>(c)];
  }
  // A head already further down than the bound stays where it is: the bound never raises it.
  Recording low = nao.recording;
  low.frames.row(head).setConstant(0.5);
  EXPECT_TRUE((Sadness(p).apply(low).frames.row(head).array() == 0.5).all());
}

TEST(SadnessTest, HeadSwayIsSlowBoundedAndSeeded) {
  Sadness::Params p;
  p.head_sway_amplitude = 0.08;
  p.head_sway_min_period = 2.0;
  p.head_sway_max_period = 6.0;
  p.seed = 11;
  const Vector s = Sadness(p).head_sway(400, 0.05);
  // |s| ≤ A: a weighted mean of sines times A.
  EXPECT_LE(s.cwiseAbs().maxCoeff(), 0.08);
  // It moves: measured peak 0.079 for seed 11 (0.044 to 0.079 for seeds 1, 2, 3, 11, 12,
  // 17, 2024 over 20 s; the three sines rarely cancel for long).
  EXPECT_GT(s.cwiseAbs().maxCoeff(), 0.02);
  // Slow: |s'| ≤ A·2π / min period = 0.251 rad/s, so a frame step is at most 0.0126 rad.
  for (Index t = 1; t < s.size(); ++t)
    EXPECT_LE(std::abs(s[t] - s[t - 1]), 0.08 * 2.0 * M_PI / 2.0 * 0.05 + 1e-15) << t;
  // The same seed gives the same bits; another seed another sway.
  EXPECT_TRUE((Sadness(p).head_sway(400, 0.05).array() == s.array()).all());
  Sadness::Params q = p;
  q.seed = 12;
  EXPECT_FALSE((Sadness(q).head_sway(400, 0.05).array() == s.array()).all());
  // In the filter the sway lands on the HeadYaw channel only (smoothing off to see it).
  const Skeleton nao = skeletons()[0];
  p.smooth = false;
  const Recording sad = Sadness(p).apply(nao.recording);
  const Index yaw = duet::nao_joint_index("HeadYaw");
  const Vector added = sad.frames.row(yaw).transpose() - nao.recording.frames.row(yaw).transpose();
  EXPECT_MATRIX_NEAR(added, Sadness(p).head_sway(nao.recording.size(), 0.05), 0.0, 1e-15);
}

TEST(SadnessTest, TheSameSeedGivesTheSameBits) {
  for (const Skeleton& s : skeletons()) {
    SCOPED_TRACE(s.name);
    Sadness::Params p;
    p.body = s.body;
    p.seed = 2024;
    const Recording a = Sadness(p).apply(s.recording);
    const Recording b = Sadness(p).apply(s.recording);
    EXPECT_TRUE((a.frames.array() == b.frames.array()).all());
    p.seed = 2025;
    EXPECT_FALSE((Sadness(p).apply(s.recording).frames.array() == a.frames.array()).all());
  }
}

// --------------------------------------------------------------------------------- Anger

TEST(AngerTest, RaisesMeanVelocityByItsFactorWhileTheFeetStayPlanted) {
  for (const Skeleton& s : skeletons()) {
    for (const double factor : {1.5, 2.0}) {
      SCOPED_TRACE(std::string(s.name) + " factor " + std::to_string(factor));
      Anger::Params p;
      p.body = s.body;
      p.factor = factor;
      const Anger anger(p);
      const Recording angry = anger.apply(s.recording);
      const std::vector<bool> planted = anger.planted_channels(s.recording.dimension());
      const std::vector<Index> moving = where(planted, false), feet = where(planted, true);
      ASSERT_FALSE(feet.empty());
      const double before = duet::mean_absolute_velocity(s.recording, moving);
      const double after = duet::mean_absolute_velocity(angry, moving);
      std::printf("[ measured ] %s anger x%.1f: unplanted mean |velocity| %.4f -> %.4f rad/s, "
                  "ratio %.12f\n",
                  s.name, factor, before, after, after / before);
      // Each channel's gain is bisected until the channel's travel is factor times the
      // recorded one; the bisection stops at 1e-12 relative in g, and travel changes with g at
      // a rate of the same order as travel itself, so the ratio is exact to ~1e-11 (measured
      // error below 1e-12). 1e-9 allows for summation order. A channel whose clamp into its
      // limits caps the speed falls short instead: it must then touch a limit and still be
      // faster than recorded. At factor 1.5 no channel falls short (measured ratio 1.5 to
      // 12 digits on both skeletons); at factor 2 the Nao's elbow rolls do (measured 1.836
      // and 1.726, aggregate 1.946), so there the aggregate bound is 3 % below the factor.
      Index short_channels = 0;
      for (const Index c : moving) {
        const std::vector<Index> one{c};
        const double ratio = duet::mean_absolute_velocity(angry, one) /
                             duet::mean_absolute_velocity(s.recording, one);
        const std::string& name = s.body.channels()[static_cast<std::size_t>(c)];
        if (std::abs(ratio - factor) <= 1e-9 * factor) continue;
        ++short_channels;
        const duet::ChannelLimit& l = s.body.limit(c);
        EXPECT_TRUE(angry.frames.row(c).minCoeff() == l.lower ||
                    angry.frames.row(c).maxCoeff() == l.upper)
            << name << " ratio " << ratio << " without touching a limit";
        EXPECT_GT(ratio, 1.0) << name;
        EXPECT_LT(ratio, factor) << name;
      }
      if (factor == 1.5) {
        EXPECT_EQ(short_channels, 0);
        EXPECT_NEAR(after / before, factor, 1e-9 * factor);
      } else {
        EXPECT_LE(short_channels, 2);
        EXPECT_GT(after / before, 0.97 * factor);
        EXPECT_LE(after / before, factor * (1 + 1e-9));
      }
      for (const Index c : feet)
        EXPECT_TRUE(same_row(angry.frames, s.recording.frames, c))
            << s.body.channels()[static_cast<std::size_t>(c)];
      EXPECT_EQ(s.body.limit_violations(angry.frames), 0);
    }
  }
}

TEST(AngerTest, DoesNotDriftFromTheRecordedPosture) {
  // y − p = (g − 1)(p − m): the amplified part is the departure from a 0.25-s trend, so it
  // has no lasting offset. Over the whole take the mean deviation per channel is small
  // (measured at most 0.0010 rad Nao, 0.0001 Kinect; 0.02 rad bounds it), and in the last
  // second, when both people rest (the take ends with 1.5 s of rest), the deviation is only
  // the amplified noise: g − 1 ≈ 0.5 times noise of σ = 0.0087 rad departing from its trend,
  // at most about 0.5 · 4σ ≈ 0.017 rad over a second of 26 channels plus the decaying tail of
  // the last movement (measured at most 0.025 rad Nao, 0.015 Kinect); 0.05 rad bounds both.
  // While moving, the strikes' starts and stops overshoot by up to 0.33 rad Nao, 0.47 Kinect.
  for (const Skeleton& s : skeletons()) {
    SCOPED_TRACE(s.name);
    Anger::Params p;
    p.body = s.body;
    p.head_raise = 0.0;
    p.shoulder_roll_offset = 0.0;  // no posture step: p = x
    const Recording angry = Anger(p).apply(s.recording);
    const Matrix d = angry.frames - s.recording.frames;
    const Index last_second = static_cast<Index>(std::lround(1.0 / s.recording.frame_period));
    const double drift = d.rowwise().mean().cwiseAbs().maxCoeff();
    const double rest = d.rightCols(last_second).cwiseAbs().maxCoeff();
    std::printf("[ measured ] %s anger: largest mean offset %.4f rad, largest deviation in the "
                "last second %.4f rad, largest deviation %.4f rad\n",
                s.name, drift, rest, d.cwiseAbs().maxCoeff());
    EXPECT_LT(drift, 0.02);
    EXPECT_LT(rest, 0.05);
  }
}

TEST(AngerTest, HoldsTheHeadUpAndOpensTheChest) {
  // With factor 1 the gain is 1 and only the posture step acts: HeadPitch v ->
  // max(v − 0.1, min(v, −0.2)), shoulder rolls +0.1 (the Nao's right roll has sign −1).
  const Skeleton nao = skeletons()[0];
  Anger::Params p;
  p.factor = 1.0;
  const Recording angry = Anger(p).apply(nao.recording);
  const Matrix& x = nao.recording.frames;
  const Index head = duet::nao_joint_index("HeadPitch");
  const Index lroll = duet::nao_joint_index("LShoulderRoll"),
              rroll = duet::nao_joint_index("RShoulderRoll");
  for (Index t = 0; t < x.cols(); ++t) {
    const double v = x(head, t);
    EXPECT_DOUBLE_EQ(angry.frames(head, t), std::max(v - 0.1, std::min(v, -0.2))) << t;
    EXPECT_DOUBLE_EQ(angry.frames(lroll, t), x(lroll, t) + 0.1) << t;
    EXPECT_DOUBLE_EQ(angry.frames(rroll, t), x(rroll, t) - 0.1) << t;
  }
  EXPECT_LT(mean(duet::role_trajectory(angry, nao.body, Role::HeadPitch)),
            mean(duet::role_trajectory(nao.recording, nao.body, Role::HeadPitch)) - 0.09);
}

TEST(AngerTest, PlantedRolesAreConfigurable) {
  // Planting the arms instead of the legs: the arms stay, the legs now move 1.5 times faster.
  const Skeleton kinect = skeletons()[1];
  Anger::Params p;
  p.body = kinect.body;
  p.planted = {Role::LeftShoulderPitch, Role::RightShoulderPitch};
  const Recording angry = Anger(p).apply(kinect.recording);
  const Index lsh = kinect.body.channel_index("l_shoulder_pitch");
  const Index knee = kinect.body.channel_index("l_knee_pitch");
  EXPECT_TRUE(same_row(angry.frames, kinect.recording.frames, lsh));
  const std::vector<Index> one{knee};
  EXPECT_NEAR(duet::mean_absolute_velocity(angry, one) /
                  duet::mean_absolute_velocity(kinect.recording, one),
              1.5, 1.5e-9);
}

// ----------------------------------------------------------------------------- Happiness

TEST(HappinessTest, HoldsTheHeadUprightAndFlattensItsMotion) {
  for (const Skeleton& s : skeletons()) {
    SCOPED_TRACE(s.name);
    Happiness::Params p;
    p.body = s.body;
    const Recording happy = Happiness(p).apply(s.recording);
    const Vector before = duet::role_trajectory(s.recording, s.body, Role::HeadPitch);
    const Vector after = duet::role_trajectory(happy, s.body, Role::HeadPitch);
    const std::vector<Index> head =
        where(duet::detail::channels_of_roles(s.body, duet::head_roles));
    const double speed_before = duet::mean_absolute_velocity(s.recording, head);
    const double speed_after = duet::mean_absolute_velocity(happy, head);
    std::printf("[ measured ] %s happiness: head pitch mean %.4f -> %.4f, spread %.4f -> %.4f "
                "rad; head mean |velocity| %.4f -> %.4f rad/s\n",
                s.name, mean(before), mean(after), spread(before), spread(after), speed_before,
                speed_after);
    // Upright: every frame within target ± range = [−0.2, 0.0] (the gaze step's clamp; both
    // skeletons' limits contain the band).
    EXPECT_GE(after.minCoeff(), -0.2);
    EXPECT_LE(after.maxCoeff(), 0.0);
    // The mean is drawn towards the target: |mean − target| shrinks (measured mean 0.094 ->
    // −0.051 Nao, 0.006 -> −0.074 Kinect, for the target −0.1).
    EXPECT_LT(std::abs(mean(after) + 0.1), std::abs(mean(before) + 0.1));
    // Steadier: spread at most half the recorded one (the weight 0.75 alone quarters it;
    // measured 0.130 -> 0.018 Nao, 0.019 -> 0.0025 Kinect).
    EXPECT_LT(spread(after), 0.5 * spread(before));
    // Flattened: the λ = 10 spline through all frames removes nearly all head motion (measured
    // head speed 0.236 -> 0.0094 rad/s Nao, 0.203 -> 0.0048 Kinect, ratios 0.04 and 0.02);
    // 0.25 is a wide bound that still fails if the neck is not flattened (the weight 0.75
    // alone would leave a ratio of 0.25 on the pitch and 1 on the yaw).
    EXPECT_LT(speed_after, 0.25 * speed_before);
    EXPECT_EQ(s.body.limit_violations(happy.frames), 0);
  }
}

TEST(HappinessTest, StraightensTheSpineButNotTheLegsAndOpensTheArms) {
  const std::vector<Skeleton> all = skeletons();
  for (const Skeleton& s : all) {
    SCOPED_TRACE(s.name);
    Happiness::Params straight;
    straight.body = s.body;
    Happiness::Params bent = straight;
    bent.straighten = 0.0;
    bent.shoulder_roll_offset = 0.0;
    const Recording a = Happiness(straight).apply(s.recording);
    const Recording b = Happiness(bent).apply(s.recording);
    // Arms wider: the shoulder roll roles gain exactly the offset (to rounding), as the limits
    // are far: the recorded rolls stay within ±0.34 rad, their outward limits are 1.33 rad
    // and more (Nao) and π (Kinect).
    for (const Role r : {Role::LeftShoulderRoll, Role::RightShoulderRoll})
      EXPECT_MATRIX_NEAR(duet::role_trajectory(a, s.body, r),
                         (duet::role_trajectory(b, s.body, r).array() + 0.1).matrix(), 0.0,
                         1e-12);
    const std::vector<bool> legs = duet::detail::channels_of_roles(s.body, duet::leg_roles);
    for (const duet::RoleBinding& bound : s.body.find(Role::TorsoPitch)) {
      if (legs[static_cast<std::size_t>(bound.channel)]) {
        // The Nao: TorsoPitch is the hip pitches, legs: untouched, so the crouch survives.
        EXPECT_TRUE(same_row(a.frames, b.frames, bound.channel));
      } else {
        // The Kinect spine: scaled by 1 − straighten = 0.
        EXPECT_EQ(a.frames.row(bound.channel).cwiseAbs().maxCoeff(), 0.0);
      }
    }
  }
  // The Nao defender still crouches: hip pitch reaches −0.85 ± 10 % (the crouched pose of
  // data/defense.hpp; measured −0.852), and so does the happy take (measured −0.852: the
  // interpolating spline passes through the extreme). −0.75 fails if the hips are straightened.
  const Recording happy = Happiness().apply(all[0].recording);
  EXPECT_LT(happy.frames.row(duet::nao_joint_index("LHipPitch")).minCoeff(), -0.75);
}

// --------------------------------------------------------------------------- all three

TEST(EmotionsTest, ExcludedChannelsAreUnchangedBitForBit) {
  for (const Skeleton& s : skeletons()) {
    SCOPED_TRACE(s.name);
    JointMap body = s.body;
    body.exclude(Role::HeadPitch);
    body.exclude(Role::HeadYaw);
    body.exclude(Role::LeftShoulderRoll);
    body.exclude(Role::RightShoulderPitch);
    body.exclude(Role::LeftElbowRoll);
    std::vector<Index> excluded;
    for (Index c = 0; c < body.size(); ++c)
      if (body.excluded(c)) excluded.push_back(c);
    ASSERT_EQ(excluded.size(), 5u);
    Sadness::Params sp;
    sp.body = body;
    Happiness::Params hp;
    hp.body = body;
    Anger::Params ap;
    ap.body = body;
    const Recording outs[] = {Sadness(sp).apply(s.recording), Happiness(hp).apply(s.recording),
                              Anger(ap).apply(s.recording)};
    for (const Recording& out : outs) {
      for (const Index c : excluded) EXPECT_TRUE(same_row(out.frames, s.recording.frames, c));
      // and the filter did change the rest
      EXPECT_GT((out.frames - s.recording.frames).cwiseAbs().maxCoeff(), 0.01);
    }
  }
}

TEST(EmotionsTest, ARoleTheSkeletonLacksIsSkipped) {
  // A Nao map without a HeadPitch binding: sadness without smoothing leaves the head's pitch.
  const Skeleton nao = skeletons()[0];
  Sadness::Params p;
  p.body.unbind(Role::HeadPitch);
  p.smooth = false;
  const Recording sad = Sadness(p).apply(nao.recording);
  EXPECT_TRUE(same_row(sad.frames, nao.recording.frames, duet::nao_joint_index("HeadPitch")));
  EXPECT_FALSE(same_row(sad.frames, nao.recording.frames, duet::nao_joint_index("LHipPitch")));
}

TEST(EmotionsTest, AnEmptyBodyFitsAnyRecording) {
  // An empty duet::JointMap has no roles, limits or exclusions: only the motion steps act.
  // Anger then amplifies every channel (none planted) by exactly its factor; sadness only
  // smooths, which slows a random walk with noise on top.
  Recording r;
  r.frames = support::trajectory(5, 300, 3) + 0.01 * support::normal(5, 300, 4);
  r.frame_period = 0.04;
  Anger::Params a;
  a.body = JointMap{};
  a.factor = 1.7;
  const Recording angry = Anger(a).apply(r);
  EXPECT_NEAR(duet::mean_absolute_velocity(angry) / duet::mean_absolute_velocity(r), 1.7,
              1.7e-9);
  Sadness::Params sp;
  sp.body = JointMap{};
  EXPECT_LT(duet::mean_absolute_velocity(Sadness(sp).apply(r)), duet::mean_absolute_velocity(r));
  // Takes too short for a spline or a velocity pass through the motion steps unchanged.
  for (const Index frames : {Index{1}, Index{2}}) {
    Recording tiny = r;
    tiny.frames = r.frames.leftCols(frames);
    Happiness::Params hp;
    hp.body = JointMap{};
    EXPECT_TRUE((Sadness(sp).apply(tiny).frames.array() == tiny.frames.array()).all());
    EXPECT_TRUE((Happiness(hp).apply(tiny).frames.array() == tiny.frames.array()).all() ||
                frames == 2);  // two frames: the head spline is the line through both
    EXPECT_EQ(Anger(a).apply(tiny).frames.cols(), frames);
  }
}

TEST(EmotionsTest, FiltersAreDeterministicAndCompose) {
  const Skeleton nao = skeletons()[0];
  const auto chain = Sadness() | Anger() | Happiness();
  static_assert(duet::TrajectoryFilter<std::remove_const_t<decltype(chain)>>);
  const Recording a = chain.apply(nao.recording);
  const Recording b = Happiness().apply(Anger().apply(Sadness().apply(nao.recording)));
  EXPECT_TRUE((a.frames.array() == b.frames.array()).all());
  EXPECT_TRUE((chain.apply(nao.recording).frames.array() == a.frames.array()).all());
  EXPECT_EQ(nao.body.limit_violations(a.frames), 0);
  EXPECT_EQ(a.frame_period, nao.recording.frame_period);
  EXPECT_EQ(a.channels, nao.recording.channels);
}

TEST(EmotionsTest, BadParamsThrowNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto sad = [](auto change) {
    return [change] {
      Sadness::Params p;
      change(p);
      Sadness{p};
    };
  };
  EXPECT_TRUE(support::throws_with(sad([](Sadness::Params& p) { p.head_pitch_offset = -0.1; }),
                                   {"Sadness::Sadness", "Params::head_pitch_offset", "-0.1"}));
  EXPECT_TRUE(support::throws_with(sad([nan](Sadness::Params& p) { p.max_head_pitch = nan; }),
                                   {"Params::max_head_pitch", "nan"}));
  EXPECT_TRUE(support::throws_with(sad([](Sadness::Params& p) { p.head_sway_min_period = 0; }),
                                   {"Params::head_sway_min_period is 0"}));
  EXPECT_TRUE(support::throws_with(sad([](Sadness::Params& p) { p.head_sway_max_period = 1; }),
                                   {"Params::head_sway_max_period is 1", ">= head_sway_min_period"}));
  EXPECT_TRUE(support::throws_with(sad([](Sadness::Params& p) { p.torso_pitch_offset = -1; }),
                                   {"Params::torso_pitch_offset is -1"}));
  EXPECT_TRUE(support::throws_with(sad([](Sadness::Params& p) { p.shoulder_pitch_offset = -1; }),
                                   {"Params::shoulder_pitch_offset is -1"}));
  EXPECT_TRUE(support::throws_with(sad([nan](Sadness::Params& p) { p.smoothing_lambda = nan; }),
                                   {"Params::smoothing_lambda is nan"}));
  EXPECT_TRUE(support::throws_with(sad([](Sadness::Params& p) { p.min_prominence = -0.01; }),
                                   {"Params::min_prominence is -0.01"}));
  EXPECT_TRUE(support::throws_with(sad([](Sadness::Params& p) { p.max_knot_gap = -1; }),
                                   {"Params::max_knot_gap is -1"}));
  const auto happy = [](auto change) {
    return [change] {
      Happiness::Params p;
      change(p);
      Happiness{p};
    };
  };
  EXPECT_TRUE(support::throws_with(happy([](Happiness::Params& p) { p.head_pitch_weight = 1.5; }),
                                   {"Happiness::Happiness", "Params::head_pitch_weight is 1.5"}));
  EXPECT_TRUE(support::throws_with(happy([](Happiness::Params& p) { p.head_pitch_range = -1; }),
                                   {"Params::head_pitch_range is -1"}));
  EXPECT_TRUE(support::throws_with(happy([](Happiness::Params& p) { p.straighten = -0.5; }),
                                   {"Params::straighten is -0.5"}));
  EXPECT_TRUE(support::throws_with(
      happy([](Happiness::Params& p) { p.head_lambda = std::numeric_limits<double>::infinity(); }),
      {"Params::head_lambda is inf"}));
  EXPECT_TRUE(support::throws_with(happy([](Happiness::Params& p) { p.shoulder_roll_offset = -2; }),
                                   {"Params::shoulder_roll_offset is -2"}));
  const auto angry = [](auto change) {
    return [change] {
      Anger::Params p;
      change(p);
      Anger{p};
    };
  };
  EXPECT_TRUE(support::throws_with(angry([](Anger::Params& p) { p.factor = 0.5; }),
                                   {"Anger::Anger", "Params::factor is 0.5", ">= 1"}));
  EXPECT_TRUE(support::throws_with(angry([](Anger::Params& p) { p.trend_seconds = 0; }),
                                   {"Params::trend_seconds is 0"}));
  EXPECT_TRUE(support::throws_with(angry([](Anger::Params& p) { p.max_gain = 1.2; }),
                                   {"Params::max_gain is 1.2", ">= factor"}));
  EXPECT_TRUE(support::throws_with(angry([](Anger::Params& p) { p.head_raise = -0.1; }),
                                   {"Params::head_raise is -0.1"}));
  EXPECT_TRUE(support::throws_with(angry([nan](Anger::Params& p) { p.head_pitch_bound = nan; }),
                                   {"Params::head_pitch_bound is nan"}));
}

TEST(EmotionsTest, ARecordingThatDoesNotFitTheBodyThrows) {
  const std::vector<Skeleton> all = skeletons();
  const Recording& kinect = all[1].recording;  // 24 channels against the Nao's 26
  EXPECT_TRUE(support::throws_with([&] { (void)Sadness().apply(kinect); },
                                   {"Sadness::apply", "24 channels", "26"}));
  EXPECT_TRUE(support::throws_with([&] { (void)Happiness().apply(kinect); },
                                   {"Happiness::apply", "24 channels", "26"}));
  EXPECT_TRUE(support::throws_with([&] { (void)Anger().apply(kinect); },
                                   {"Anger::apply", "24 channels", "26"}));
  Recording renamed = all[0].recording;
  renamed.channels[3] = "Tail";
  EXPECT_TRUE(support::throws_with([&] { (void)Anger().apply(renamed); },
                                   {"Anger::apply", "channel 3", "\"Tail\""}));
  Recording broken = all[0].recording;
  broken.frames(5, 17) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(support::throws_with([&] { (void)Sadness().apply(broken); },
                                   {"Sadness::apply", "NaN or Inf in frame 17"}));
  Recording empty;
  EXPECT_TRUE(support::throws_with([&] { (void)Happiness().apply(empty); },
                                   {"Happiness::apply", "empty"}));
}

TEST(EmotionsTest, MeasuresHaveClosedForms) {
  Recording r;
  r.frame_period = 0.5;
  r.frames.resize(2, 3);
  r.frames << 0.0, 1.0, 3.0,  //
      2.0, 2.0, 1.0;
  // channel 0: |1| + |2| = 3, channel 1: 0 + 1 = 1; 2 pairs each, 0.5 s apart.
  EXPECT_DOUBLE_EQ(duet::mean_absolute_velocity(r), (3.0 + 1.0) / (2 * 2 * 0.5));
  const std::vector<Index> first{0};
  EXPECT_DOUBLE_EQ(duet::mean_absolute_velocity(r, first), 3.0 / (2 * 0.5));
  const std::vector<Index> bad{2};
  EXPECT_TRUE(support::throws_with([&] { (void)duet::mean_absolute_velocity(r, bad); },
                                   {"mean_absolute_velocity", "channel 2"}));
  JointMap body({"a", "b"});
  body.bind(Role::HeadPitch, 0, 1.0);
  body.bind(Role::HeadPitch, 1, -1.0);
  EXPECT_MATRIX_NEAR(duet::role_trajectory(r, body, Role::HeadPitch),
                     (Vector(3) << -1.0, -0.5, 1.0).finished(), 0.0, 0.0);
  EXPECT_TRUE(support::throws_with([&] { (void)duet::role_trajectory(r, body, Role::HeadYaw); },
                                   {"role_trajectory", "head_yaw"}));
}

}  // namespace
}  // namespace emotions_test
