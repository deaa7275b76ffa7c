// Filters in the model (duet::ModelFilters, SessionParams::input) on the synthetic defense
// take (a Nao defender of 26 joints): a responder trajectory filter changes what is learned
// (an offset moves the rest pose and every response by the offset), the output frame filter
// bounds every response (tight limits), the posture filter spreads the responder's points
// from the centre by its factor, Session::reset resets the filters' state, an input moving
// mean equals the session's own smoothing, and filters that change the data's shape throw
// and leave the model as it was.
//
// Standalone:
//   g++ -std=c++20 -O2 -Iinclude -Itests -isystem /usr/include/eigen3
//       tests/unit/model/filtered_model_test.cpp -lgtest_main -lgtest -pthread

#include <duet/data/defense.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/expand/linear_expander.hpp>
#include <duet/filter/exaggeration.hpp>
#include <duet/filter/joint_limits.hpp>
#include <duet/filter/smoothing.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/reduce/pca.hpp>

#include <support/support.hpp>

#include <cmath>
#include <limits>

namespace filtered_model_test {
namespace {

using duet::Index;
using duet::Matrix;
using duet::ModelFilters;
using duet::Recording;
using duet::Vector;

using KnnModel = duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, duet::KnnExpander>;
using LinearModel =
    duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, duet::LinearExpander>;

template <class Expander>
duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, Expander> make() {
  return {duet::Pca{{.dimension = 4}},
          duet::Windowed<duet::Linear>{{.window = 5}, duet::Linear{{.ridge = 1e-4}}}, Expander{}};
}

const duet::Demonstration& take() {
  static const duet::Demonstration d = duet::defense();
  return d;
}

// An unseen attack (another seed) to answer.
const Recording& user() {
  static const Recording u = duet::defense({.seed = 21}).user;
  return u;
}

// A trajectory filter written here: adds a fixed offset to every frame.
struct Offset : duet::Pipeable {
  Vector offset;
  [[nodiscard]] Recording apply(const Recording& r) const {
    Recording out = r;
    out.frames.colwise() += offset;
    return out;
  }
};
static_assert(duet::TrajectoryFilter<Offset>);

// Trajectory filters that break the contract.
struct DropLastFrame {
  [[nodiscard]] Recording apply(const Recording& r) const {
    Recording out = r;
    out.frames.conservativeResize(Eigen::NoChange, r.size() - 1);
    return out;
  }
};
struct DropChannel {
  [[nodiscard]] Recording apply(const Recording& r) const {
    Recording out = r;
    out.frames = r.frames.topRows(r.dimension() - 1);
    out.channels.clear();
    return out;
  }
};
struct PoisonFrame {
  [[nodiscard]] Recording apply(const Recording& r) const {
    Recording out = r;
    out.frames(3, 7) = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
};
// A posture filter that breaks it.
struct DropPoint {
  [[nodiscard]] Matrix apply(const Matrix& p) const { return p.leftCols(p.cols() - 1); }
};

Vector offset() {
  Vector o(26);
  for (Index c = 0; c < 26; ++c) {
    const double size = (c % 2 == 0 ? 0.05 : 0.03) + 0.001 * static_cast<double>(c);
    o[c] = c % 2 == 0 ? size : -size;  // 0.031 to 0.074 rad, alternating in sign
  }
  return o;
}

TEST(FilteredModelTest, AResponderFilterChangesWhatIsLearned) {
  KnnModel plain = make<duet::KnnExpander>();
  plain.learn(take());
  KnnModel shifted = make<duet::KnnExpander>();
  const Vector o = offset();
  // Two stages of half the offset each, composed with `|`.
  shifted.learn(take(), ModelFilters{.responder = Offset{{}, 0.5 * o} | Offset{{}, 0.5 * o}});
  // The rest pose is the filtered first frame: (x + o/2) + o/2, within two roundings.
  EXPECT_MATRIX_NEAR(shifted.rest_pose(), Vector(plain.rest_pose() + o), 0.0, 1e-15);
  // PCA centres the frames, so the embedding and the mapper are the same up to rounding; the
  // expander's weights sum to one, so every response moves by exactly the offset. Rounding
  // in the centred frames (ulp of values ≤ 2.1: 4.4e-16) reaches the weights through the
  // regularised Gram solve; 1e-9 rad leaves room for that and catches any real change.
  const Recording a = plain.respond(user());
  const Recording b = shifted.respond(user());
  ASSERT_EQ(a.size(), b.size());
  Matrix expected = a.frames;
  expected.colwise() += o;
  EXPECT_MATRIX_NEAR(b.frames, expected, 0.0, 1e-9);
  // And the filter did change the responses (by 0.031-0.074 rad per channel).
  EXPECT_GT((b.frames - a.frames).cwiseAbs().minCoeff(), 0.03);
}

// Limits 0.05 rad either side of the responder's mean pose: far tighter than the defense's
// cover and crouch, which move the arms and legs by about a radian.
duet::JointMap tight_limits() {
  duet::JointMap body = duet::nao_joint_map();
  const Vector mean = take().responder.frames.rowwise().mean();
  for (Index c = 0; c < body.size(); ++c) {
    duet::ChannelLimit l = body.limit(c);
    l.lower = mean[c] - 0.05;
    l.upper = mean[c] + 0.05;
    body.set_limit(c, l);
  }
  return body;
}

TEST(FilteredModelTest, TheOutputFilterBoundsEveryResponse) {
  const duet::JointMap body = tight_limits();
  KnnModel plain = make<duet::KnnExpander>();
  plain.learn(take());
  KnnModel bounded = make<duet::KnnExpander>();
  bounded.learn(take(), ModelFilters{.output = duet::JointLimits{{.body = body}}});
  EXPECT_FALSE(bounded.output_filter().empty());
  EXPECT_TRUE(plain.output_filter().empty());
  const Recording free = plain.respond(user());
  const Recording limited = bounded.respond(user());
  // Without the filter thousands of the 8 320 values are outside the tight limits.
  EXPECT_GT(body.limit_violations(free.frames), 1000);
  EXPECT_EQ(body.limit_violations(limited.frames), 0);
  // Position limits only: each response is the unfiltered one, clamped.
  Matrix clamped = free.frames;
  for (Index t = 0; t < clamped.cols(); ++t) body.clamp(clamped.col(t));
  EXPECT_TRUE((limited.frames.array() == clamped.array()).all());

  // Before any good frame the held output is the rest pose, bounded too.
  auto session = bounded.session();
  Vector nan_frame = user().frames.col(0);
  nan_frame[0] = std::numeric_limits<double>::quiet_NaN();
  Vector out(26);
  EXPECT_EQ(session.step(nan_frame, out).status, duet::StepStatus::InvalidFrame);
  EXPECT_EQ(body.limit_violations(out), 0);
  EXPECT_GT(body.limit_violations(plain.rest_pose()), 0);

  // With a velocity limit: at 10% of the Nao's speeds, no channel moves more than
  // 0.1·max_velocity·0.05 s per frame (to rounding: half an ulp of values ≤ 2.1, 2.2e-16).
  KnnModel slow = make<duet::KnnExpander>();
  const duet::JointLimits limits{{.frame_period = 0.05, .velocity_scale = 0.1}};
  slow.learn(take(), ModelFilters{.output = limits});
  const Recording gentle = slow.respond(user());
  for (Index c = 0; c < 26; ++c)
    for (Index t = 1; t < gentle.size(); ++t)
      EXPECT_LE(std::abs(gentle.frames(c, t) - gentle.frames(c, t - 1)),
                limits.max_step()[c] + 4.5e-16);
  // The unfiltered defense moves faster than that somewhere (the cover rises in ~0.35 s).
  double fastest = 0.0;
  for (Index c = 0; c < 26; ++c)
    for (Index t = 1; t < free.size(); ++t)
      fastest = std::max(fastest, std::abs(free.frames(c, t) - free.frames(c, t - 1)) /
                                      limits.max_step()[c]);
  EXPECT_GT(fastest, 1.5);
}

TEST(FilteredModelTest, ThePostureFilterSpreadsTheResponderPointsByItsFactor) {
  const double factor = 1.5;
  LinearModel plain = make<duet::LinearExpander>();
  plain.learn(take());
  LinearModel wide = make<duet::LinearExpander>();
  wide.learn(take(), ModelFilters{.posture = duet::Exaggeration{{.factor = factor}}});
  // The embedding and the expander are the unfiltered ones.
  EXPECT_MATRIX_NEAR(wide.responder_reducer().embedding(), plain.responder_reducer().embedding(),
                     0.0, 0.0);
  EXPECT_MATRIX_NEAR(wide.expander().map(), plain.expander().map(), 0.0, 0.0);
  // The ridge regression is linear in its targets, so learning c + f·(p − c) predicts
  // c + f·(prediction − c), c the embedding's mean (0 for PCA, to rounding).
  const duet::Evaluation a = plain.evaluate(take());
  const duet::Evaluation b = wide.evaluate(take());
  const Vector c = plain.responder_reducer().embedding().rowwise().mean();
  double spread_a = 0.0, spread_b = 0.0;
  for (Index t = 0; t < a.predicted_points.cols(); ++t) {
    spread_a += (a.predicted_points.col(t) - c).norm();
    spread_b += (b.predicted_points.col(t) - c).norm();
    // Points of norm ≤ ~3 through a least-squares fit: 1e-9 leaves room for its rounding.
    EXPECT_MATRIX_NEAR(Vector(b.predicted_points.col(t) - c),
                       Vector(factor * (a.predicted_points.col(t) - c)), 0.0, 1e-9);
  }
  EXPECT_NEAR(spread_b / spread_a, factor, 1e-9);
  // The linear expander extrapolates: the responses move away from the mean pose by the
  // factor too (x = A·p + b with b the mean pose, as PCA's inverse).
  const Vector mean = take().responder.frames.rowwise().mean();
  double joint_a = 0.0, joint_b = 0.0;
  for (Index t = 0; t < a.predicted.size(); ++t) {
    joint_a += (a.predicted.frames.col(t) - mean).norm();
    joint_b += (b.predicted.frames.col(t) - mean).norm();
  }
  EXPECT_NEAR(joint_b / joint_a, factor, 1e-6);

  // With the kd-tree expander the points spread by the factor as well; the responses spread
  // less (the reconstruction weights extrapolate only partly) but still more than without.
  KnnModel knn_plain = make<duet::KnnExpander>();
  knn_plain.learn(take());
  KnnModel knn_wide = make<duet::KnnExpander>();
  knn_wide.learn(take(), ModelFilters{.posture = duet::Exaggeration{{.factor = factor}}});
  const duet::Evaluation ka = knn_plain.evaluate(take());
  const duet::Evaluation kb = knn_wide.evaluate(take());
  double knn_a = 0.0, knn_b = 0.0;
  for (Index t = 0; t < ka.predicted.size(); ++t) {
    knn_a += (ka.predicted.frames.col(t) - mean).norm();
    knn_b += (kb.predicted.frames.col(t) - mean).norm();
  }
  RecordProperty("knn_joint_spread_ratio", std::to_string(knn_b / knn_a));
  EXPECT_GT(knn_b / knn_a, 1.05);
}

TEST(FilteredModelTest, SessionResetResetsTheFilters) {
  KnnModel model = make<duet::KnnExpander>();
  model.learn(take(), ModelFilters{.output = duet::OneEuro{{.min_cutoff_hz = 0.5}}});
  const duet::SessionParams params{.input = duet::OneEuro{{.min_cutoff_hz = 2.0, .beta = 0.1}}};
  auto session = model.session(params);
  const Index n = 100;
  Matrix first(26, n), second(26, n), continued(26, n), fresh(26, n);
  for (Index t = 0; t < n; ++t) ASSERT_TRUE(session.step(user().frames.col(t), first.col(t)).ok());
  // Without a reset the filters carry on from where they were: the same frames give other
  // responses.
  for (Index t = 0; t < n; ++t) (void)session.step(user().frames.col(t), continued.col(t));
  EXPECT_FALSE((continued.array() == first.array()).all());
  session.reset();
  for (Index t = 0; t < n; ++t) (void)session.step(user().frames.col(t), second.col(t));
  EXPECT_TRUE((second.array() == first.array()).all());
  auto other = model.session(params);
  for (Index t = 0; t < n; ++t) (void)other.step(user().frames.col(t), fresh.col(t));
  EXPECT_TRUE((fresh.array() == first.array()).all());
  // The output filter smooths: the filtered responses move less per frame than unfiltered.
  KnnModel raw = make<duet::KnnExpander>();
  raw.learn(take());
  const Recording unfiltered = raw.respond(user(), duet::SessionParams{.input = params.input});
  const auto speed = [](const Matrix& m) {
    return (m.rightCols(m.cols() - 1) - m.leftCols(m.cols() - 1)).cwiseAbs().mean();
  };
  EXPECT_LT(speed(first), speed(unfiltered.frames.leftCols(n)));
}

TEST(FilteredModelTest, AnInputMovingMeanEqualsTheSessionsSmoothing) {
  LinearModel model = make<duet::LinearExpander>();
  model.learn(take());
  const Recording a = model.respond(user(), {.smoothing = 4});
  const Recording b = model.respond(user(), {.input = duet::MovingMean{{.window = 4}}});
  // Both average the same 4 frames, in another order of summation: rounding only.
  EXPECT_MATRIX_NEAR(b.frames, a.frames, 0.0, 1e-12);
  const Recording c = model.respond(user());
  EXPECT_GT((c.frames - a.frames).cwiseAbs().maxCoeff(), 1e-3);  // and smoothing matters
}

TEST(FilteredModelTest, FiltersThatChangeTheShapeThrowAndLeaveTheModelAsItWas) {
  KnnModel model = make<duet::KnnExpander>();
  EXPECT_TRUE(support::throws_with([&] { model.learn(take(), {.responder = DropLastFrame{}}); },
                                   {"InteractionModel::learn", "the responder filter",
                                    "26×320 responder frames into 26×319",
                                    "expected the same channel and frame counts"}));
  EXPECT_TRUE(support::throws_with([&] { model.learn(take(), {.responder = DropChannel{}}); },
                                   {"26×320 responder frames into 25×320"}));
  EXPECT_TRUE(support::throws_with([&] { model.learn(take(), {.responder = PoisonFrame{}}); },
                                   {"after the responder filter", "holds NaN or Inf in frame 7"}));
  EXPECT_TRUE(support::throws_with([&] { model.learn(take(), {.posture = DropPoint{}}); },
                                   {"the posture filter turned the 4×320 responder embedding "
                                    "into 4×319 points"}));
  EXPECT_TRUE(support::throws_with(
      [&] { model.learn(take(), {.output = duet::JointLimits{{.body = duet::kinect_joint_map()}}}); },
      {"JointLimits::prepare", "frames have 26 channels but Params::body has 24"}));
  EXPECT_FALSE(model.learned());
  // A learned model keeps what it had.
  const duet::JointLimits limits{{.body = tight_limits()}};
  model.learn(take(), {.output = limits});
  const Vector rest = model.rest_pose();
  EXPECT_THROW(model.learn(take(), {.responder = DropLastFrame{}, .output = duet::OneEuro{}}),
               duet::InvalidArgument);
  EXPECT_TRUE(model.learned());
  EXPECT_EQ(model.rest_pose(), rest);
  EXPECT_EQ(tight_limits().limit_violations(model.respond(user()).frames), 0);
}

}  // namespace
}  // namespace filtered_model_test
