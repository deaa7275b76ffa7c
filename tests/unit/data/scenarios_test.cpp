#include <duet/data/defense.hpp>
#include <duet/data/yoga.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/pca.hpp>
#include <duet/robot/nao.hpp>

#include <support/support.hpp>

#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace scenarios_test {
namespace {

constexpr double degree = std::numbers::pi / 180.0;

// Rows used below, found by name so a reordering of the channel lists fails loudly.
duet::Index kinect_row(const std::string& name) {
  const std::vector<std::string> channels = duet::kinect_angle_channels();
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return static_cast<duet::Index>(i);
  ADD_FAILURE() << "no Kinect channel " << name;
  return 0;
}
duet::Index nao_row(const char* name) {
  const duet::Index row = duet::nao_joint_index(name);
  EXPECT_GE(row, 0) << name;
  return row;
}

// Every entry of a Nao recording lies within the joint limits of duet::nao_joints, exactly.
::testing::AssertionResult within_nao_limits(const duet::Recording& r) {
  if (r.dimension() != 26) return ::testing::AssertionFailure() << r.dimension() << " channels";
  for (duet::Index c = 0; c < 26; ++c) {
    const duet::JointLimit& j = duet::nao_joints[static_cast<std::size_t>(c)];
    for (duet::Index t = 0; t < r.size(); ++t)
      if (!(r.frames(c, t) >= j.lower && r.frames(c, t) <= j.upper))
        return ::testing::AssertionFailure() << j.name << " is " << r.frames(c, t) << " in frame "
                                             << t << ", outside [" << j.lower << ", " << j.upper << "]";
  }
  return ::testing::AssertionSuccess();
}

// In a clean take (no sway, no noise) a person is exactly still between moves. A motion is a
// maximal run of frames that differ from the frame before: it starts at `depart` (the first
// frame off the old pose) and ends at `arrive` (the first frame exactly at the new pose).
struct Motion {
  duet::Index depart, arrive;
};
std::vector<Motion> motions(const duet::Matrix& clean) {
  std::vector<Motion> out;
  for (duet::Index t = 1; t < clean.cols(); ++t) {
    const bool moving = clean.col(t) != clean.col(t - 1);
    const bool was_moving = t > 1 && clean.col(t - 1) != clean.col(t - 2);
    if (moving && !was_moving) out.push_back({t, t});
    if (moving) out.back().arrive = t;
  }
  return out;
}

// The first frame at or after `from` where `row` of `m` crosses `level` upwards (`up`) or
// downwards; -1 if none.
duet::Index crossing(const duet::Matrix& m, duet::Index row, double level, bool up, duet::Index from = 0) {
  for (duet::Index t = std::max<duet::Index>(from, 1); t < m.cols(); ++t)
    if (up ? (m(row, t - 1) <= level && m(row, t) > level) : (m(row, t - 1) >= level && m(row, t) < level))
      return t;
  return -1;
}

// ---------------------------------------------------------------------------------------------
// Shapes, channels, determinism

TEST(ScenariosTest, ShapesChannelsAndFramePeriod) {
  const duet::Demonstration yoga = duet::yoga();
  EXPECT_EQ(yoga.user.size(), 500);
  EXPECT_EQ(yoga.responder.size(), 500);
  EXPECT_EQ(yoga.user.frame_period, 0.05);
  EXPECT_EQ(yoga.responder.frame_period, 0.05);
  EXPECT_EQ(yoga.user.channels, duet::kinect_angle_channels());
  EXPECT_EQ(yoga.responder.channels, duet::nao_joint_channels());
  const duet::Demonstration defense = duet::defense();
  EXPECT_EQ(defense.user.size(), 320);
  EXPECT_EQ(defense.responder.size(), 320);
  EXPECT_EQ(defense.user.dimension(), 24);
  EXPECT_EQ(defense.responder.dimension(), 26);
  EXPECT_EQ(defense.responder.channels[14], "LShoulderPitch");
  const duet::Demonstration slow = duet::defense({.frame_period = 0.1});
  EXPECT_EQ(slow.user.frame_period, 0.1);
  EXPECT_EQ(slow.user.size(), 320);
}

TEST(ScenariosTest, AutomaticLengthCoversTheMotionAtEverySpeed) {
  for (const std::uint64_t seed : support::seeds) {
    for (const double speed : {0.5, 1.0, 2.0}) {
      const duet::Demonstration yoga = duet::yoga({.frames = 0, .speed = speed, .seed = seed});
      const duet::Demonstration defense = duet::defense({.frames = 0, .speed = speed, .seed = seed});
      // From the timing in yoga.hpp: the lesson ends 2 s after the trainee is back in pose 3,
      // at the earliest 1 + 0.4 + 1.5 (to pose 0) + 2·(0.3 + 0.4 + 2.2) + (4 + 0.4 + 2.2) + 2
      // = 17.3 s, at the latest 1 + 0.6 + 2.5 + 2·(0.3 + 0.6 + 4.3) + (4 + 0.6 + 4.3) + 2
      // = 25.4 s (speed 1). The defense ends 1.5 s after the defender stands again: kick at
      // 9.5 ± 0.25 s, then lag (0.28–0.42) + crouch 0.6 + hold 1.2 + rise 1.0 + rest 1.5,
      // 13.83–14.47 s. Both scale by 1/speed, rounded up to whole frames.
      const double yoga_seconds = yoga.user.duration() * speed;
      const double defense_seconds = defense.user.duration() * speed;
      const double frame = 0.05 * speed + 1e-9;  // one frame, in seconds at speed 1
      EXPECT_GE(yoga_seconds, 17.3) << seed << " " << speed;
      EXPECT_LE(yoga_seconds, 25.4 + frame) << seed << " " << speed;
      EXPECT_GE(defense_seconds, 13.83) << seed << " " << speed;
      EXPECT_LE(defense_seconds, 14.47 + frame) << seed << " " << speed;
      // The motion has ended: the clean last two frames of each person are the same pose.
      const duet::Demonstration clean =
          duet::yoga({.frames = 0, .speed = speed, .noise_degrees = 0, .sway_degrees = 0, .seed = seed});
      EXPECT_EQ(clean.user.size(), yoga.user.size());
      const duet::Index last = clean.user.size() - 1;
      EXPECT_EQ(clean.user.frames.col(last), clean.user.frames.col(last - 1));
      EXPECT_EQ(clean.responder.frames.col(last), clean.responder.frames.col(last - 1));
    }
  }
}

TEST(ScenariosTest, SameSeedSameNumbersOtherSeedOtherTake) {
  for (const std::uint64_t seed : support::seeds) {
    EXPECT_EQ(duet::yoga({.seed = seed}).user.frames, duet::yoga({.seed = seed}).user.frames);
    EXPECT_EQ(duet::yoga({.seed = seed}).responder.frames, duet::yoga({.seed = seed}).responder.frames);
    EXPECT_EQ(duet::defense({.seed = seed}).user.frames, duet::defense({.seed = seed}).user.frames);
    EXPECT_EQ(duet::defense({.seed = seed}).responder.frames,
              duet::defense({.seed = seed}).responder.frames);
  }
  // Another seed: other noise, and other timing and amplitudes (visible without noise).
  EXPECT_NE(duet::yoga({.seed = 1}).user.frames, duet::yoga({.seed = 2}).user.frames);
  EXPECT_NE(duet::defense({.seed = 1}).responder.frames, duet::defense({.seed = 2}).responder.frames);
  const auto clean_yoga = [](std::uint64_t seed) {
    return duet::yoga({.frames = 0, .noise_degrees = 0, .sway_degrees = 0, .seed = seed});
  };
  const auto clean_defense = [](std::uint64_t seed) {
    return duet::defense({.frames = 0, .noise_degrees = 0, .sway_degrees = 0, .seed = seed});
  };
  EXPECT_NE(clean_yoga(1).user.size(), clean_yoga(2).user.size());  // another lesson length
  EXPECT_NE(motions(clean_defense(1).user.frames)[0].depart, motions(clean_defense(2).user.frames)[0].depart);
  // The largest joint angle of a take moves a little with the seed (amplitudes ± 10 %).
  EXPECT_NE(clean_yoga(1).user.frames.maxCoeff(), clean_yoga(2).user.frames.maxCoeff());
}

TEST(ScenariosTest, PrintsAFingerprintToCompareAcrossCompilers) {
  // The same seed must give the same numbers with every compiler (the draws are sequenced
  // statements, never unsequenced function arguments). This prints sums that a gcc and a
  // clang build of this test must print identically; the test itself checks only finiteness.
  const duet::Demonstration yoga = duet::yoga({.seed = 1});
  const duet::Demonstration defense = duet::defense({.seed = 1});
  std::printf("[ fingerprint ] yoga %a %a defense %a %a\n", yoga.user.frames.sum(),
              yoga.responder.frames.sum(), defense.user.frames.sum(), defense.responder.frames.sum());
  EXPECT_TRUE(yoga.user.frames.allFinite() && yoga.responder.frames.allFinite());
  EXPECT_TRUE(defense.user.frames.allFinite() && defense.responder.frames.allFinite());
}

TEST(ScenariosTest, NoiseAndSwayDoNotMoveTheTiming) {
  // Timing and amplitudes are drawn before sway and noise, so a clean take has the same
  // motion: the noisy take differs from it by sway (≤ 1°) plus noise (σ = 0.5°), and by the
  // clamping at the limits, which only moves values towards the clean ones (inside the limits).
  // 1° + 6σ = 4° bounds 24·500 Gaussian draws (P(|z| > 6) ≈ 2e-9 each).
  const duet::Demonstration noisy = duet::yoga({.seed = 3});
  const duet::Demonstration clean = duet::yoga({.noise_degrees = 0, .sway_degrees = 0, .seed = 3});
  EXPECT_LT((noisy.user.frames - clean.user.frames).cwiseAbs().maxCoeff(), 4.0 * degree);
  EXPECT_LT((noisy.responder.frames - clean.responder.frames).cwiseAbs().maxCoeff(), 4.0 * degree);
  const duet::Demonstration noisy_d = duet::defense({.seed = 3});
  const duet::Demonstration clean_d = duet::defense({.noise_degrees = 0, .sway_degrees = 0, .seed = 3});
  EXPECT_LT((noisy_d.user.frames - clean_d.user.frames).cwiseAbs().maxCoeff(), 4.0 * degree);
  EXPECT_LT((noisy_d.responder.frames - clean_d.responder.frames).cwiseAbs().maxCoeff(), 4.0 * degree);
  // ... and the noise is there: the RMS difference of the user's frames is about
  // sqrt(0.5² + 1²/2) = 0.87° (noise variance plus the mean square of a 1° sinusoid).
  const double rms = (noisy.user.frames - clean.user.frames).norm() /
                     std::sqrt(static_cast<double>(noisy.user.frames.size()));
  EXPECT_NEAR(rms / degree, 0.87, 0.25);  // slow sway over 25 s: its mean square varies by phase
}

TEST(ScenariosTest, RejectsBadParametersByName) {
  EXPECT_TRUE(support::throws_with([] { (void)duet::yoga({.frames = -1}); },
                                   {"yoga", "YogaParams::frames is -1", "expected 0 for automatic"}));
  EXPECT_TRUE(support::throws_with([] { (void)duet::yoga({.speed = 0.0}); },
                                   {"YogaParams::speed is 0", "expected a factor > 0"}));
  EXPECT_TRUE(support::throws_with([] { (void)duet::yoga({.hold = -2.0}); },
                                   {"YogaParams::hold is -2", "expected seconds in [0, 60]"}));
  EXPECT_TRUE(support::throws_with([] { (void)duet::yoga({.lag = std::nan("")}); },
                                   {"YogaParams::lag is nan"}));
  EXPECT_TRUE(support::throws_with([] { (void)duet::defense({.frame_period = 0.0}); },
                                   {"defense", "DefenseParams::frame_period is 0", "expected seconds > 0"}));
  EXPECT_TRUE(support::throws_with([] { (void)duet::defense({.noise_degrees = -1.0}); },
                                   {"DefenseParams::noise_degrees is -1", "expected [0, 45]"}));
  EXPECT_TRUE(support::throws_with([] { (void)duet::defense({.sway_degrees = 90.0}); },
                                   {"DefenseParams::sway_degrees is 90"}));
  EXPECT_TRUE(support::throws_with([] { (void)duet::defense({.lag = 6.0}); },
                                   {"DefenseParams::lag is 6", "expected seconds in [0, 5]"}));
}

// ---------------------------------------------------------------------------------------------
// The Nao's joint limits

TEST(ScenariosTest, ResponderStaysWithinTheNaoLimits) {
  for (const std::uint64_t seed : support::seeds) {
    EXPECT_TRUE(within_nao_limits(duet::yoga({.seed = seed}).responder)) << "yoga seed " << seed;
    EXPECT_TRUE(within_nao_limits(duet::defense({.seed = seed}).responder)) << "defense seed " << seed;
  }
  // Heavy noise pushes many values past the limits; clamping puts them exactly on them.
  const duet::Demonstration rough = duet::defense({.noise_degrees = 20.0, .seed = 5});
  EXPECT_TRUE(within_nao_limits(rough.responder));
  const duet::Index elbow = nao_row("LElbowRoll");  // [−1.54462, −0.0349066]; rests at −0.2
  EXPECT_EQ(rough.responder.frames.row(elbow).maxCoeff(), -0.0349066);
  const duet::Index hand = nao_row("RHand");  // [0, 1]; rests at 0.3 (0.35 rad noise σ)
  EXPECT_EQ(rough.responder.frames.row(hand).minCoeff(), 0.0);
  // RHipYawPitch is one motor with LHipYawPitch.
  EXPECT_EQ(rough.responder.frames.row(nao_row("RHipYawPitch")), rough.responder.frames.row(nao_row("LHipYawPitch")));
}

// ---------------------------------------------------------------------------------------------
// Yoga semantics

TEST(YogaTest, KeyPosesAreRecognisable) {
  const duet::Demonstration clean = duet::yoga({.noise_degrees = 0, .sway_degrees = 0, .seed = 4});
  const std::vector<Motion> teacher = motions(clean.responder.frames);
  const std::vector<Motion> trainee = motions(clean.user.frames);
  ASSERT_EQ(teacher.size(), 3u);  // pose 0 → 1 → 2 → 3
  ASSERT_EQ(trainee.size(), 4u);  // upright → pose 0 → 1 → 2 → 3
  const auto b = [&](const char* joint, duet::Index t) { return clean.responder.frames(nao_row(joint), t); };
  const auto a = [&](const char* channel, duet::Index t) { return clean.user.frames(kinect_row(channel), t); };
  // The values below are the key poses of yoga.hpp, shown 90–110 % (trainee) or 95–105 %
  // (teacher) as fully; the bounds sit between the poses. Pose 0: arms slightly forward.
  const duet::Index p0 = teacher[0].depart - 1, p1 = teacher[1].depart - 1, p2 = teacher[2].depart - 1;
  EXPECT_GT(b("LShoulderPitch", p0), 1.1);  // 1.2 (1.45 hangs down, 0 is forward)
  EXPECT_LT(b("LShoulderPitch", p0), 1.3);
  EXPECT_NEAR(a("r_shoulder_pitch", p0), 0.35, 0.04);
  EXPECT_LT(std::abs(b("RHipPitch", p0) + 0.1), 0.01);  // standing on both legs
  // Pose 1: right knee pulled up, arms right-angled (out to the side, elbows bent 75–90°).
  EXPECT_LT(b("RHipPitch", p1), -1.1);   // −1.3
  EXPECT_GT(b("RKneePitch", p1), 1.4);   // 1.6
  EXPECT_GT(b("LShoulderRoll", p1), 1.0);
  EXPECT_LT(b("RShoulderRoll", p1), -1.0);
  EXPECT_LT(b("LElbowRoll", p1), -1.1);
  EXPECT_GT(b("RElbowRoll", p1), 1.1);
  EXPECT_GT(a("r_hip_pitch", p1), 1.2);
  EXPECT_GT(a("r_knee_pitch", p1), 1.4);
  EXPECT_GT(a("l_shoulder_roll", p1), 1.3);
  EXPECT_GT(a("r_elbow_roll", p1), 1.3);
  // Pose 2: the leg stretched out to the front, arms raised overhead.
  EXPECT_LT(b("RHipPitch", p2), -1.0);   // −1.2
  EXPECT_LT(b("RKneePitch", p2), 0.2);   // 0.05
  EXPECT_LT(b("LShoulderPitch", p2), -1.2);  // −1.45: up
  EXPECT_LT(b("RShoulderPitch", p2), -1.2);
  EXPECT_GT(a("l_shoulder_pitch", p2), 2.5);  // 2.8 rad ≈ 160° forward-up
  EXPECT_GT(a("r_hip_pitch", p2), 1.1);
  EXPECT_LT(a("r_knee_pitch", p2), 0.2);
  // Pose 3 is pose 0 again (shown anew, so within the 5 % and 10 % spreads).
  const duet::Index last = clean.user.size() - 1;
  EXPECT_NEAR(b("LShoulderPitch", last), b("LShoulderPitch", p0), 0.1 * 0.25 + 1e-12);
  EXPECT_NEAR(a("r_shoulder_pitch", last), a("r_shoulder_pitch", p0), 0.2 * 0.35 + 1e-12);
}

TEST(YogaTest, TeacherWaitsForTheTraineeAtEveryPose) {
  for (const std::uint64_t seed : support::seeds) {
    SCOPED_TRACE(seed);
    const duet::YogaParams params{.seed = seed};
    const duet::Demonstration noisy = duet::yoga(params);
    duet::YogaParams quiet = params;
    quiet.noise_degrees = 0.0;
    quiet.sway_degrees = 0.0;
    const duet::Demonstration clean = duet::yoga(quiet);
    const std::vector<Motion> teacher = motions(clean.responder.frames);
    const std::vector<Motion> trainee = motions(clean.user.frames);
    ASSERT_EQ(teacher.size(), 3u);
    ASSERT_EQ(trainee.size(), 4u);
    const double period = params.frame_period;
    for (std::size_t k = 0; k < 3; ++k) {
      // Trainee motion k ends in pose k; the teacher leaves pose k only after that, by the
      // pause (0.3 s) or, for pose 2, by the hold (4 s); sampling moves each end by < 1 frame.
      const double wait = static_cast<double>(teacher[k].depart - trainee[k].arrive) * period;
      EXPECT_GT(wait, 0.0) << "pose " << k;
      EXPECT_NEAR(wait, k == 2 ? params.hold : 0.3, period + 1e-9) << "pose " << k;
      // Measured on the noisy take: from the trainee's arrival until the teacher moves, every
      // channel of the trainee is within 4° (1° sway + 6σ noise) of its pose k.
      const duet::Vector pose = clean.user.frames.col(trainee[k].arrive);
      for (duet::Index t = trainee[k].arrive; t < teacher[k].depart; ++t)
        EXPECT_LT((noisy.user.frames.col(t) - pose).cwiseAbs().maxCoeff(), 4.0 * degree) << "frame " << t;
      // The trainee follows the teacher's move after a reaction lag of 0.4–0.6 s (0.5 s ± 20 %).
      const double reaction = static_cast<double>(trainee[k + 1].depart - teacher[k].depart) * period;
      EXPECT_GE(reaction, 0.8 * params.lag - period);
      EXPECT_LE(reaction, 1.2 * params.lag + period);
      // ... and arrives after the teacher (it takes at least as long, starting later).
      EXPECT_GT(trainee[k + 1].arrive, teacher[k].arrive);
    }
  }
}

TEST(YogaTest, AFasterLessonIsTheSameLessonInLessTime) {
  const auto clean = [](double speed) {
    return duet::yoga({.frames = 0, .speed = speed, .noise_degrees = 0, .sway_degrees = 0, .seed = 2});
  };
  const duet::Demonstration normal = clean(1.0), fast = clean(2.0);
  EXPECT_NEAR(static_cast<double>(fast.user.size()), static_cast<double>(normal.user.size()) / 2.0, 1.0);
  const std::vector<Motion> a = motions(normal.responder.frames), b = motions(fast.responder.frames);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)  // each departure at half the frame, ± 1 frame
    EXPECT_NEAR(static_cast<double>(b[k].depart), static_cast<double>(a[k].depart) / 2.0, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Defense semantics

TEST(DefenseTest, ArmsRiseOneLagAfterEachPunchAndTheDefenderCrouchesAfterTheKick) {
  for (const std::uint64_t seed : support::seeds) {
    SCOPED_TRACE(seed);
    const duet::DefenseParams params{.seed = seed};
    const duet::Demonstration demo = duet::defense(params);
    const duet::Matrix& a = demo.user.frames;
    const duet::Matrix& b = demo.responder.frames;
    const double period = params.frame_period;
    // Half-way levels: the punching shoulder goes 0.5 → 1.5 rad (± 10 %), the kicking hip
    // 0.1 → 1.2 rad (chambered), the defender's shoulders 1.45 → 0.1 rad and knees 0.2 → 1.75.
    const duet::Index right = crossing(a, kinect_row("r_shoulder_pitch"), 1.0, true);
    const duet::Index left = crossing(a, kinect_row("l_shoulder_pitch"), 1.0, true);
    const duet::Index kick = crossing(a, kinect_row("r_hip_pitch"), 0.65, true);
    ASSERT_GT(right, 0);
    ASSERT_GT(left, right);
    ASSERT_GT(kick, left);
    const duet::Index l_arm = nao_row("LShoulderPitch"), r_arm = nao_row("RShoulderPitch");
    const duet::Index knee = nao_row("LKneePitch");
    for (const duet::Index punch : {right, left}) {
      // The cover rises as fast as the fist goes out (0.35 s), starting one lag (0.35 s ± 20 %)
      // after the punch starts: the half-way points are one lag apart. Allowed: ± 20 % of the
      // lag, one frame of sampling, and ± 0.02 s because the amplitude spread moves each
      // half-way crossing by 0.165–0.187 s (fist) and 0.170–0.181 s (cover) into the rise.
      for (const duet::Index arm : {l_arm, r_arm}) {
        const duet::Index raised = crossing(b, arm, 0.775, false, punch - 2);
        ASSERT_GT(raised, 0);
        const double delay = static_cast<double>(raised - punch) * period;
        EXPECT_NEAR(delay, params.lag, 0.2 * params.lag + period + 0.02) << "punch at " << punch;
      }
      // The fist reaches full extension (its peak) before the arms are up.
      duet::Index peak = punch;
      const duet::Index row = punch == right ? kinect_row("r_shoulder_pitch") : kinect_row("l_shoulder_pitch");
      for (duet::Index t = punch; t < punch + 10; ++t)
        if (a(row, t) > a(row, peak)) peak = t;
      EXPECT_LT(peak, crossing(b, l_arm, 0.3, false, punch));
    }
    // No crouch before the kick: the knees stay below 0.6 rad (cover 0.35, ± 5 %, sway, noise).
    EXPECT_LT(b.row(knee).head(kick).maxCoeff(), 0.6);
    // The crouch follows the kick: the knee's half-way point (0.28–0.32 s into the 0.6 s
    // crouch, by the ± 10 % depth) comes one lag after the kick starts; the hip passes 0.65 rad
    // 0.14–0.16 s into the 0.3 s chamber. Expected delay lag + 0.12–0.18 s, so lag + 0.15 s
    // within ± 20 % of the lag, a frame, and 0.03 s.
    const duet::Index crouch = crossing(b, knee, 0.975, true, kick - 2);
    ASSERT_GT(crouch, kick);
    const double delay = static_cast<double>(crouch - kick) * period;
    EXPECT_NEAR(delay, params.lag + 0.15, 0.2 * params.lag + period + 0.03);
    // At the bottom of the crouch the arms are up too, and the defender stands again later.
    duet::Index deepest = crouch;
    for (duet::Index t = crouch; t < crouch + 40; ++t)
      if (b(knee, t) > b(knee, deepest)) deepest = t;
    EXPECT_GT(b(knee, deepest), 1.5);
    EXPECT_LT(b(l_arm, deepest), 0.4);
    EXPECT_LT(b(knee, b.cols() - 1), 0.3);
    EXPECT_GT(b(l_arm, b.cols() - 1), 1.3);
  }
}

// ---------------------------------------------------------------------------------------------
// Learnability, for the lead's comparison with the thesis's tables 7.2 and 7.3

template <class Mapper>
duet::Evaluation learn_and_evaluate(const duet::Demonstration& train, const duet::Demonstration& test,
                                    Mapper mapper) {
  duet::InteractionModel<duet::Pca, Mapper, duet::KnnExpander> model{duet::Pca{{.dimension = 3}}, std::move(mapper),
                                                                     duet::KnnExpander{}};
  model.learn(train);
  return model.evaluate(test);
}

void report_learnability(const char* scenario, const duet::Demonstration& train, const duet::Demonstration& test) {
  const duet::Evaluation linear = learn_and_evaluate(train, test, duet::Linear{{.ridge = 1e-4}});
  const duet::Evaluation windowed = learn_and_evaluate(
      train, test, duet::Windowed<duet::Linear>{{.window = 10}, duet::Linear{{.ridge = 1e-4}}});
  // The trivial answer: always the mean responder posture (the origin of its PCA space).
  const double still = windowed.recorded_points.colwise().norm().mean();
  std::printf("[ %s ] seed 1 -> seed 2, Pca(3): Linear mean %.4f max %.4f sd %.4f | "
              "Windowed<Linear>(10) mean %.4f max %.4f sd %.4f | mean posture %.4f\n",
              scenario, linear.posture.mean, linear.posture.max, linear.posture.standard_deviation,
              windowed.posture.mean, windowed.posture.max, windowed.posture.standard_deviation, still);
  EXPECT_TRUE(std::isfinite(linear.posture.mean));
  EXPECT_TRUE(std::isfinite(windowed.posture.mean));
  EXPECT_LT(windowed.posture.mean, still) << scenario;
}

TEST(ScenarioLearnabilityTest, YogaLinearAndWindowedLinear) {
  report_learnability("yoga", duet::yoga({.seed = 1}), duet::yoga({.seed = 2}));
}

TEST(ScenarioLearnabilityTest, DefenseLinearAndWindowedLinear) {
  report_learnability("defense", duet::defense({.seed = 1}), duet::defense({.seed = 2}));
}

}  // namespace
}  // namespace scenarios_test
