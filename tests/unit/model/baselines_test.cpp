#include <duet/expand/knn_expander.hpp>
#include <duet/map/linear.hpp>
#include <duet/model/baselines.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/pca.hpp>

#include <support/support.hpp>

#include <vector>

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
