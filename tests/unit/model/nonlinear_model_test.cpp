// Interaction models whose user side is a nonlinear reducer without an out-of-sample map:
// new user frames reach its posture space through NeighborProjector (thesis 4.5).

#include <duet/data/arm_mirroring.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/isomap.hpp>
#include <duet/reduce/lle.hpp>
#include <duet/reduce/manifold_sculpting.hpp>
#include <duet/reduce/pca.hpp>

#include <support/support.hpp>

#include <string>

namespace nonlinear_model_test {
namespace {

static_assert(duet::Reducer<duet::Isomap> && !duet::OutOfSampleReducer<duet::Isomap>);
static_assert(duet::Reducer<duet::Lle> && !duet::OutOfSampleReducer<duet::Lle>);
static_assert(duet::Reducer<duet::ManifoldSculpting> &&
              !duet::OutOfSampleReducer<duet::ManifoldSculpting>);

template <class UserReducer>
using Model =
    duet::InteractionModel<UserReducer, duet::Windowed<duet::Linear>, duet::KnnExpander, duet::Pca>;

template <class UserReducer>
Model<UserReducer> make_model(UserReducer user) {
  return Model<UserReducer>{std::move(user),
                            duet::Windowed<duet::Linear>{{.window = 10}, duet::Linear{{.ridge = 1e-4}}},
                            duet::KnnExpander{}, duet::Pca{}};
}

// The error of a responder that holds its mean posture: the mean distance of the unseen
// responder's posture points from the centre of the learned posture space.
double mean_pose_error(const duet::Demonstration& demo, const duet::Demonstration& unseen) {
  duet::Pca pca;
  pca.fit(demo.responder.frames);
  duet::Vector y(pca.dimension());
  double sum = 0.0;
  for (duet::Index t = 0; t < unseen.responder.size(); ++t) {
    pca.project(unseen.responder.frames.col(t), y);
    sum += y.norm();  // the training embedding is centred
  }
  return sum / static_cast<double>(unseen.responder.size());
}

// Learns arm mirroring, answers an unseen performance of it (another seed, 1.2× faster)
// offline and live, and checks both answers agree and follow the arm: a mean posture error
// below `bound` rad and below `share` of the mean-pose responder's.
template <class UserReducer>
void learns_and_runs_live(UserReducer user, double bound, double share) {
  const duet::Demonstration demo = duet::arm_mirroring();
  Model<UserReducer> model = make_model(std::move(user));
  model.learn(demo);
  ASSERT_TRUE(model.learned());
  const duet::Demonstration unseen = duet::arm_mirroring({.speed = 1.2, .seed = 42});
  const duet::Evaluation e = model.evaluate(unseen);
  // The linear PCA model of the same data reaches about 0.02 rad (interaction_model_test);
  // the bound leaves room for the projector's interpolation on a curved posture space.
  EXPECT_LT(e.posture.mean, bound);
  const double baseline = mean_pose_error(demo, unseen);
  EXPECT_LT(e.posture.mean, share * baseline) << "mean-pose error " << baseline;
  ::testing::Test::RecordProperty("posture_mean", std::to_string(e.posture.mean));

  auto session = model.session();
  duet::Vector out(unseen.responder.dimension());
  double worst = 0.0;
  for (duet::Index t = 0; t < unseen.user.size(); ++t) {
    ASSERT_TRUE(session.step(unseen.user.frames.col(t), out).ok());
    worst = std::max(worst, (out - e.predicted.frames.col(t)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9);  // the live session answers exactly as respond() did
}

TEST(NonlinearModel, IsomapUserSideLearnsAndRunsLive) {
  learns_and_runs_live(duet::Isomap{{.k = 10, .dimension = 2}}, 0.05, 0.2);
}

TEST(NonlinearModel, LandmarkIsomapUserSideLearnsAndRunsLive) {
  learns_and_runs_live(duet::Isomap{{.k = 10, .dimension = 2, .landmarks = 60}}, 0.05, 0.2);
}

TEST(NonlinearModel, LleUserSideLearnsAndRunsLive) {
  learns_and_runs_live(duet::Lle{{.k = 12, .dimension = 2}}, 0.05, 0.2);
}

TEST(NonlinearModel, ManifoldSculptingUserSideLearnsAndRunsLive) {
  // Measured 0.066 rad against 0.31 for the mean pose: the user's arm traces one path up
  // and down, a curve that a 2-D sculpting bends; Isomap and LLE lay it flatter (0.038).
  learns_and_runs_live(duet::ManifoldSculpting{{.k = 14, .dimension = 2}}, 0.1, 0.35);
}

}  // namespace
}  // namespace nonlinear_model_test
