#include <duet/data/arm_mirroring.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/pca.hpp>

#include <support/support.hpp>

#include <limits>

namespace session_test {
namespace {

using Model = duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, duet::KnnExpander>;

const Model& model() {
  static const Model m = [] {
    Model made{duet::Pca{}, duet::Windowed<duet::Linear>{{.window = 5}}, duet::KnnExpander{}};
    made.learn(duet::arm_mirroring());
    return made;
  }();
  return m;
}

const duet::Recording& user() {
  static const duet::Recording u = duet::arm_mirroring({.seed = 42}).user;
  return u;
}

TEST(SessionTest, ReplaysLikeRespond) {
  auto session = model().session();
  const duet::Recording expected = model().respond(user());
  duet::Vector out(24);
  for (duet::Index t = 0; t < user().size(); ++t) {
    ASSERT_EQ(session.step(user().frames.col(t), out).status, duet::StepStatus::Ok);
    ASSERT_EQ(out, expected.frames.col(t)) << "frame " << t;
  }
}

TEST(SessionTest, InvalidFramesKeepTheLastGoodOutput) {
  auto session = model().session();
  duet::Vector out(24), good(24);
  // Before any good frame the output is the responder's rest pose.
  duet::Vector bad = user().frames.col(0);
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(session.step(bad, out).status, duet::StepStatus::InvalidFrame);
  EXPECT_EQ(out, model().rest_pose());
  for (duet::Index t = 0; t < 50; ++t) ASSERT_TRUE(session.step(user().frames.col(t), good).ok());
  bad = user().frames.col(50);
  bad[0] = std::numeric_limits<double>::infinity();
  const duet::StepResult result = session.step(bad, out);
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.status, duet::StepStatus::InvalidFrame);
  EXPECT_EQ(out, good);
  // The invalid frame did not enter the window: the stream continues as if it never came.
  auto clean = model().session();
  duet::Vector expected(24);
  for (duet::Index t = 0; t < 51; ++t) (void)clean.step(user().frames.col(t), expected);
  ASSERT_TRUE(session.step(user().frames.col(50), out).ok());
  EXPECT_EQ(out, expected);
}

TEST(SessionTest, WrongSizesAreReportedAndCheckedStepThrows) {
  auto session = model().session();
  duet::Vector out = duet::Vector::Constant(24, 7.0);
  const duet::Vector short_frame = user().frames.col(0).head(23);
  EXPECT_EQ(session.step(short_frame, out).status, duet::StepStatus::WrongSize);
  EXPECT_EQ(out, duet::Vector::Constant(24, 7.0));  // untouched
  duet::Vector short_out(20);
  EXPECT_EQ(session.step(user().frames.col(0), short_out).status, duet::StepStatus::WrongSize);
  EXPECT_TRUE(support::throws_with([&] { (void)session.checked_step(short_frame, out); },
                                   {"Session::step", "user frame has 23 values (expected 24)"}));
  EXPECT_TRUE(support::throws_with([&] { (void)session.checked_step(user().frames.col(0), short_out); },
                                   {"responder frame has 20 values (expected 24)"}));
  EXPECT_TRUE(session.checked_step(user().frames.col(0), out).ok());
}

TEST(SessionTest, ResetStartsAFreshInteraction) {
  auto session = model().session();
  duet::Vector first(24), again(24);
  for (duet::Index t = 0; t < 100; ++t) (void)session.step(user().frames.col(t), first);
  session.reset();
  EXPECT_EQ(session.last_output(), model().rest_pose());
  auto fresh = model().session();
  for (duet::Index t = 100; t < 140; ++t) {
    (void)session.step(user().frames.col(t), again);
    (void)fresh.step(user().frames.col(t), first);
    ASSERT_EQ(again, first) << "frame " << t;
  }
}

TEST(SessionTest, SmoothingIsAMovingMeanOverTheLastFrames) {
  constexpr duet::Index n = 16;
  auto smoothed = model().session({.smoothing = n});
  auto plain = model().session();
  duet::Vector a(24), b(24);
  for (duet::Index t = 0; t < user().size(); ++t) {
    const duet::Index from = std::max<duet::Index>(0, t - n + 1);
    const duet::Vector mean = user().frames.middleCols(from, t - from + 1).rowwise().mean();
    ASSERT_TRUE(smoothed.step(user().frames.col(t), a).ok());
    ASSERT_TRUE(plain.step(mean, b).ok());
    ASSERT_TRUE(support::matrix_near(a, b, 1e-9, 1e-12)) << "frame " << t;
  }
  EXPECT_TRUE(support::throws_with([] { (void)model().session({.smoothing = 0}); },
                                   {"SessionParams::smoothing is 0"}));
}

TEST(SessionTest, SessionsOnOneModelAreIndependent) {
  auto s1 = model().session();
  auto s2 = model().session();
  duet::Vector a(24), b(24);
  for (duet::Index t = 0; t < 80; ++t) {
    (void)s1.step(user().frames.col(t), a);
    (void)s2.step(user().frames.col(user().size() - 1 - t), b);
  }
  auto s3 = model().session();
  duet::Vector c(24);
  for (duet::Index t = 0; t < 80; ++t) (void)s3.step(user().frames.col(t), c);
  EXPECT_EQ(a, c);
}

TEST(SessionTest, NeedsALearnedModel) {
  const Model unlearned;
  EXPECT_TRUE(support::throws_with([&] { (void)unlearned.session(); }, {"has not learned"}));
}

}  // namespace
}  // namespace session_test
