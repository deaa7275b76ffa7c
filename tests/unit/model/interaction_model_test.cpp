#include <duet/data/arm_mirroring.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/pca.hpp>

#include <support/projection_free_pca.hpp>
#include <support/support.hpp>

#include <numbers>
#include <vector>

namespace interaction_model_test {
namespace {

using Model = duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, duet::KnnExpander>;

Model make_model(duet::Index window = 10) {
  return Model{duet::Pca{}, duet::Windowed<duet::Linear>{{.window = window}, duet::Linear{{.ridge = 1e-4}}},
               duet::KnnExpander{}};
}

constexpr double degree = std::numbers::pi / 180.0;
constexpr duet::Index user_arm = 11;       // r_shoulder_roll
constexpr duet::Index responder_arm = 5;   // l_shoulder_roll

TEST(InteractionModelTest, LearnsArmMirroringWithinTheNoiseFloor) {
  const duet::Demonstration demo = duet::arm_mirroring();
  Model model = make_model();
  model.learn(demo);
  EXPECT_TRUE(model.learned());
  const duet::Evaluation e = model.evaluate(demo);
  // What no mapper can predict from the user: the responder's own sensor noise
  // (0.5° per channel, about 0.5°·√d ≈ 0.015 rad over d = 3 components) and idle sway
  // (up to 1° per channel, ≈ 0.03 rad). A mean error below 0.05 rad ≈ 2.9° — under 7%
  // of the 45° (0.785 rad) the arm travels — is a mapping within that floor.
  EXPECT_LT(e.posture.mean, 0.05);
  EXPECT_LT(e.posture.max, 0.2);
  EXPECT_LE(e.posture.min, e.posture.mean);
  EXPECT_NEAR(e.posture.standard_deviation * e.posture.standard_deviation, e.posture.variance, 1e-15);
  EXPECT_EQ(e.posture_error.size(), 240);
  EXPECT_LT(e.joint_rms, 2.0 * degree);
  EXPECT_FALSE(e.joint_distance.has_value());  // joint angles, not xyz positions
  EXPECT_EQ(e.predicted.channels, demo.responder.channels);
}

class ReplaySpeedTest : public ::testing::TestWithParam<double> {};

TEST_P(ReplaySpeedTest, ResponderRaisesTheArmWhileTheUserDoesAndLowersItAfter) {
  const duet::Demonstration demo = duet::arm_mirroring();
  Model model = make_model();
  model.learn(demo);
  const double speed = GetParam();
  const duet::Recording user = duet::retime(demo.user, speed);
  const duet::Recording response = model.respond(user);
  ASSERT_EQ(response.size(), user.size());
  const double amplitude = 45.0 * degree;
  // When the user's arm is raised (above half the amplitude) and when it is down again
  // (below a tenth of it, sensor noise and sway aside).
  duet::Index raised = -1, lowered = -1;
  for (duet::Index t = 0; t < user.size(); ++t) {
    const double angle = user.frames(user_arm, t);
    if (angle > 0.5 * amplitude && raised < 0) raised = t;
    if (angle < 0.1 * amplitude && raised >= 0 && lowered < 0) lowered = t;
  }
  ASSERT_GT(raised, 0);
  ASSERT_GT(lowered, raised);
  const auto arm = [&](duet::Index t) { return response.frames(responder_arm, t); };
  // Before the user moves, the responder's arm is down.
  for (duet::Index t = 0; t < raised / 2; ++t) EXPECT_LT(arm(t), 0.2 * amplitude) << "frame " << t;
  // While the user's arm is up, the responder's rises to near the full amplitude.
  double peak = 0.0;
  for (duet::Index t = raised; t < lowered; ++t) peak = std::max(peak, arm(t));
  EXPECT_GT(peak, 0.8 * amplitude) << "speed " << speed;
  // A second after the user's arm is down (more than the lag), the responder's is down too.
  const duet::Index after = lowered + static_cast<duet::Index>(1.0 / user.frame_period);
  for (duet::Index t = std::min(after, user.size() - 1); t < user.size(); ++t)
    EXPECT_LT(arm(t), 0.2 * amplitude) << "speed " << speed << " frame " << t;
}

INSTANTIATE_TEST_SUITE_P(Speeds, ReplaySpeedTest, ::testing::Values(1.0, 0.3, 0.5, 2.0, 2.5));

TEST(InteractionModelTest, LearnsFromSeveralDemonstrations) {
  const std::vector<duet::Demonstration> demos = {duet::arm_mirroring({.seed = 1}),
                                                  duet::arm_mirroring({.speed = 1.5, .seed = 2}),
                                                  duet::arm_mirroring({.frames = 300, .speed = 0.8, .seed = 3})};
  Model model = make_model();
  model.learn(demos);
  // A take it never saw, by another seed (other noise, other sway).
  const duet::Evaluation unseen = model.evaluate(duet::arm_mirroring({.speed = 1.2, .seed = 99}));
  EXPECT_LT(unseen.posture.mean, 0.08);
}

TEST(InteractionModelTest, RespondIsDeterministic) {
  const duet::Demonstration demo = duet::arm_mirroring();
  Model a = make_model(), b = make_model();
  a.learn(demo);
  b.learn(demo);
  EXPECT_EQ(a.respond(demo.user).frames, b.respond(demo.user).frames);
  EXPECT_EQ(a.respond(demo.user).frames, a.respond(demo.user).frames);
}

TEST(InteractionModelTest, ReducersWithoutProjectionUseTheNeighborProjector) {
  const duet::Demonstration demo = duet::arm_mirroring();
  duet::InteractionModel<support::ProjectionFreePca, duet::Windowed<duet::Linear>, duet::KnnExpander, duet::Pca>
      model{support::ProjectionFreePca{}, duet::Windowed<duet::Linear>{{.window = 10}, duet::Linear{{.ridge = 1e-4}}},
            duet::KnnExpander{}, duet::Pca{}};
  model.learn(demo);
  const duet::Evaluation e = model.evaluate(demo);
  EXPECT_LT(e.posture.mean, 0.06);
  auto session = model.session();
  duet::Vector out(24);
  EXPECT_TRUE(session.step(demo.user.frames.col(100), out).ok());
}

TEST(InteractionModelTest, RejectsBadDemonstrationsByMessage) {
  Model model = make_model();
  EXPECT_TRUE(support::throws_with([&] { model.learn(duet::Demonstration{}); },
                                   {"InteractionModel::learn", "demonstration 0 user recording", "is empty"}));
  duet::Demonstration uneven = duet::arm_mirroring();
  uneven.responder = duet::retime(uneven.responder, 2.0);
  EXPECT_TRUE(support::throws_with([&] { model.learn(uneven); },
                                   {"240 user frames and 121 responder frames"}));
  duet::Demonstration narrow = duet::arm_mirroring({.seed = 2});
  narrow.user.frames.conservativeResize(20, Eigen::NoChange);
  narrow.user.channels.resize(20);
  const std::vector<duet::Demonstration> mixed = {duet::arm_mirroring(), narrow};
  EXPECT_TRUE(support::throws_with([&] { model.learn(mixed); },
                                   {"demonstration 1 user recording has 20 channels", "expected 24"}));
  duet::Demonstration nan = duet::arm_mirroring();
  nan.responder.frames(3, 17) = std::nan("");
  EXPECT_TRUE(support::throws_with([&] { model.learn(nan); },
                                   {"demonstration 0 responder recording holds NaN or Inf in frame 17"}));
  Model long_window = make_model(241);
  EXPECT_TRUE(support::throws_with([&] { long_window.learn(duet::arm_mirroring()); },
                                   {"Params::window is 241 frames but sequence 0 has only 240"}));
  EXPECT_FALSE(model.learned());  // nothing half-learned is kept
}

TEST(InteractionModelTest, RejectsRecordingsThatDoNotFit) {
  Model model = make_model();
  EXPECT_TRUE(support::throws_with([&] { (void)model.respond(duet::arm_mirroring().user); },
                                   {"has not learned"}));
  model.learn(duet::arm_mirroring());
  duet::Recording narrow = duet::arm_mirroring().user;
  narrow.frames.conservativeResize(23, Eigen::NoChange);
  narrow.channels.resize(23);
  EXPECT_TRUE(support::throws_with([&] { (void)model.respond(narrow); },
                                   {"user recording has 23 channels (expected 24)"}));
  duet::Demonstration short_responder = duet::arm_mirroring();
  short_responder.responder.frames.conservativeResize(Eigen::NoChange, 200);
  EXPECT_TRUE(support::throws_with([&] { (void)model.evaluate(short_responder); },
                                   {"InteractionModel::evaluate", "240 user frames and 200 responder frames"}));
}

TEST(InteractionModelTest, RespondHoldsTheLastOutputOverInvalidFrames) {
  Model model = make_model();
  model.learn(duet::arm_mirroring());
  duet::Recording user = duet::arm_mirroring({.seed = 8}).user;
  user.frames.col(120).setConstant(std::nan(""));
  const duet::Recording response = model.respond(user);
  EXPECT_EQ(response.frames.col(120), response.frames.col(119));
  EXPECT_TRUE(response.frames.allFinite());
}

}  // namespace
}  // namespace interaction_model_test
