#include <duet/expand/knn_expander.hpp>
#include <duet/map/linear.hpp>
#include <duet/model/baselines.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/pca.hpp>

#include <support/support.hpp>

#include <vector>

namespace baselines_test {
namespace {

TEST(BaselinesTest, MeanJointDistanceAveragesEuclideanJointErrors) {
  duet::Matrix a = duet::Matrix::Zero(6, 3), b = duet::Matrix::Zero(6, 3);
  b(0, 0) = 3.0;
  b(1, 0) = 4.0;   // joint 0, frame 0: 5
  b(5, 1) = 2.0;   // joint 1, frame 1: 2
  b(3, 2) = 1.0;   // joint 1, frame 2: 1
  EXPECT_DOUBLE_EQ(duet::mean_joint_distance(a, b), (5.0 + 2.0 + 1.0) / 6.0);
  EXPECT_DOUBLE_EQ(duet::mean_joint_distance(a, b, 1), (2.0 + 1.0) / 4.0);
  EXPECT_TRUE(support::throws_with([&] { (void)duet::mean_joint_distance(a, b, 3); },
                                   {"from is 3"}));
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::mean_joint_distance(a.topRows(4), b.topRows(4)); }, {"multiple of 3"}));
}

TEST(BaselinesTest, MeanPoseAndNearestPose) {
  duet::Demonstration one, two;
  one.user.frames = (duet::Matrix(1, 3) << 0.0, 1.0, 2.0).finished();
  one.responder.frames = (duet::Matrix(2, 3) << 10, 11, 12, 0, 0, 0).finished();
  two.user.frames = (duet::Matrix(1, 1) << 5.0).finished();
  two.responder.frames = (duet::Matrix(2, 1) << 20, 4).finished();
  const std::vector<duet::Demonstration> demos = {one, two};
  EXPECT_MATRIX_NEAR(duet::mean_responder_pose(demos), (duet::Vector(2) << 13.25, 1.0).finished(),
                     0.0, 1e-12);
  duet::NearestPoseResponse nearest;
  nearest.fit(demos);
  const duet::Matrix answer = nearest.respond((duet::Matrix(1, 3) << 0.9, 4.0, -7.0).finished());
  EXPECT_MATRIX_NEAR(answer, (duet::Matrix(2, 3) << 11, 20, 10, 0, 4, 0).finished(), 0.0, 0.0);
  EXPECT_TRUE(support::throws_with([&] { (void)nearest.respond(duet::Matrix::Zero(2, 1)); },
                                   {"2 channels (expected 1)"}));
  // k = 2: the mean of the two nearest frames' responders (0.9 → frames 1.0 and 0.0; 4.0 →
  // 5.0 and 2.0; −7 → 0.0 and 1.0).
  duet::NearestPoseResponse two_nearest{{.k = 2}};
  two_nearest.fit(demos);
  EXPECT_MATRIX_NEAR(two_nearest.respond((duet::Matrix(1, 3) << 0.9, 4.0, -7.0).finished()),
                     (duet::Matrix(2, 3) << 10.5, 16, 10.5, 0, 2, 0).finished(), 0.0, 1e-12);
  // k = 4 is every training frame: the mean pose, for any query.
  duet::NearestPoseResponse all{{.k = 4}};
  all.fit(demos);
  EXPECT_MATRIX_NEAR(all.respond((duet::Matrix(1, 2) << -3.0, 30.0).finished()),
                     duet::mean_responder_pose(demos).replicate(1, 2), 0.0, 1e-12);
  // 17 user channels: the index scans instead of using its kd-tree; the same answers. Frame
  // f of the training take is f·(1, …, 1); the query 2.2·(1, …, 1) is nearest frames 2 and 3.
  duet::Demonstration wide;
  wide.user.frames = duet::Vector::Ones(17) * duet::Vector::LinSpaced(6, 0.0, 5.0).transpose();
  wide.responder.frames = (duet::Matrix(1, 6) << 0, 10, 20, 30, 40, 50).finished();
  duet::NearestPoseResponse wide_nearest{{.k = 2}};
  wide_nearest.fit(std::vector<duet::Demonstration>{wide});
  EXPECT_MATRIX_NEAR(wide_nearest.respond(duet::Vector::Constant(17, 2.2)),
                     (duet::Matrix(1, 1) << 25.0).finished(), 0.0, 1e-12);
  EXPECT_TRUE(support::throws_with([] { (void)duet::NearestPoseResponse{{.k = 0}}; },
                                   {"NearestPoseResponse", "Params::k is 0"}));
  duet::NearestPoseResponse too_many{{.k = 5}};
  EXPECT_TRUE(support::throws_with([&] { too_many.fit(demos); },
                                   {"4 frames but Params::k is 5"}));
}

// The oracle expands the recorded responder points: with all components kept and k = 1 the
// expander returns the training frames themselves.
TEST(BaselinesTest, OracleOfALosslessModelIsTheRecording) {
  duet::Demonstration demo;
  demo.user.frames = support::trajectory(3, 60, 1);
  demo.responder.frames = support::trajectory(3, 60, 2);
  duet::InteractionModel model{duet::Pca{{.dimension = 3}}, duet::Linear{},
                               duet::KnnExpander{{.k = 1}}};
  model.learn(demo);
  const duet::Evaluation e = model.evaluate(demo);
  EXPECT_MATRIX_NEAR(duet::oracle_response(model, e), demo.responder.frames, 0.0, 1e-9);
}

}  // namespace
}  // namespace baselines_test
