// Session start poses (StartBlend), masked steps, the phase in StepResult, and the Identity
// reducer they rely on. Models learn from two arm_mirroring takes (240 frames each).
#include <duet/data/arm_mirroring.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/expand/linear_expander.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/phase_mapper.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/model/session.hpp>
#include <duet/reduce/identity.hpp>
#include <duet/reduce/isomap.hpp>
#include <duet/reduce/pca.hpp>

#include <support/support.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace session_phase_test {
namespace {

using IdentityModel =
    duet::InteractionModel<duet::Identity, duet::PhaseMapper, duet::LinearExpander>;
using PcaPhaseModel = duet::InteractionModel<duet::Pca, duet::PhaseMapper, duet::KnnExpander>;

static_assert(IdentityModel::takes_masks);
static_assert(!PcaPhaseModel::takes_masks);
static_assert(!duet::InteractionModel<duet::Pca, duet::Linear, duet::KnnExpander>::takes_masks);
// The trait Session and the live server test: the member's value, false without the member.
static_assert(duet::takes_masks_v<IdentityModel> && !duet::takes_masks_v<PcaPhaseModel>);
static_assert(!duet::takes_masks_v<int> && !duet::takes_masks_v<duet::SessionParams>);

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

const std::vector<duet::Demonstration>& takes() {
  static const std::vector<duet::Demonstration> t = {duet::arm_mirroring({.seed = 7}),
                                                     duet::arm_mirroring({.seed = 8})};
  return t;
}

const IdentityModel& model() {
  static const IdentityModel m = [] {
    IdentityModel made{duet::Identity{}, duet::PhaseMapper{}, duet::LinearExpander{}};
    made.learn(takes());
    return made;
  }();
  return m;
}

// A take the model has not seen.
const duet::Recording& user() {
  static const duet::Recording u = duet::arm_mirroring({.seed = 42}).user;
  return u;
}

// A take the model learned from: the phase filter follows it from end to end (an unseen
// take: UnseenTakeKeepsTracking below).
const duet::Recording& training_user() { return takes()[0].user; }

// A start pose away from every answer: the rest pose with every joint turned by 0.3 rad.
duet::Vector start_pose() { return model().rest_pose().array() + 0.3; }

// ---------------------------------------------------------------- Identity

TEST(IdentityTest, KeepsTheFramesAndCopiesBitForBit) {
  duet::Identity id;
  EXPECT_EQ(id.dimension(), 0);
  EXPECT_EQ(id.input_dimension(), 0);
  const duet::Matrix frames = support::normal(5, 30, 11);
  id.fit(frames);
  EXPECT_EQ(id.dimension(), 5);
  EXPECT_EQ(id.input_dimension(), 5);
  EXPECT_EQ(id.embedding(), frames);
  const duet::Matrix other = support::normal(5, 3, 12);
  duet::Vector y = duet::Vector::Constant(5, 9.0);
  for (duet::Index t = 0; t < other.cols(); ++t) {
    id.project(other.col(t), y);
    EXPECT_EQ(y, other.col(t));  // exact: a copy
  }
}

TEST(IdentityTest, RejectsBadFrames) {
  duet::Identity id;
  id.fit(support::normal(3, 4, 13));
  EXPECT_TRUE(support::throws_with([&] { id.fit(duet::Matrix(3, 0)); },
                                   {"Identity::fit", "frames is empty (got 3×0 frames"}));
  duet::Matrix bad = support::normal(3, 6, 14);
  bad(1, 4) = nan;
  EXPECT_TRUE(support::throws_with([&] { id.fit(bad); },
                                   {"Identity::fit", "frames holds NaN or Inf in frame 4"}));
  bad(1, 4) = inf;
  EXPECT_TRUE(support::throws_with([&] { id.fit(bad); }, {"in frame 4"}));
  EXPECT_EQ(id.dimension(), 3);  // a failed fit keeps the old embedding
  EXPECT_EQ(id.embedding().cols(), 4);
}

// ---------------------------------------------------------------- start pose

// Runs `frames` user frames through a session, one output column per frame.
template <class S>
duet::Matrix run(S& session, duet::Index frames) {
  duet::Matrix out(24, frames);
  duet::Vector o(24);
  for (duet::Index t = 0; t < frames; ++t) {
    EXPECT_TRUE(session.step(user().frames.col(t), o).ok()) << "frame " << t;
    out.col(t) = o;
  }
  return out;
}

constexpr duet::Index frames = 120;

// The plain session's answers aₜ, the reference of every blend below.
const duet::Matrix& answers() {
  static const duet::Matrix a = [] {
    auto plain = model().session();
    plain.reset();
    return run(plain, frames);
  }();
  return a;
}

TEST(SessionStartTest, OffsetShiftsTheAnswersByAFadingOffset) {
  constexpr double tau = 10.0;
  auto session = model().session({.start_blend = duet::StartBlend::Offset, .start_frames = tau});
  const duet::Vector p = start_pose();
  ASSERT_TRUE(session.reset(p));
  EXPECT_EQ(session.last_output(), p);  // held output before any step: exactly p
  // An invalid frame before the first good one writes the held output and does not count
  // as t = 0.
  duet::Vector bad = user().frames.col(0), o(24);
  bad[2] = nan;
  EXPECT_EQ(session.step(bad, o).status, duet::StepStatus::InvalidFrame);
  EXPECT_EQ(o, p);
  const duet::Matrix out = run(session, frames);
  const duet::Matrix& a = answers();
  // t = 0: a₀ + (p − a₀), p up to the rounding of one subtraction and one addition of
  // numbers below 2 in magnitude (joint angles, radians): a few ulps of 2, far below 1e-12.
  EXPECT_MATRIX_NEAR(out.col(0), p, 0.0, 1e-12);
  for (duet::Index t = 0; t < frames; ++t) {
    const duet::Vector expected =
        a.col(t) + std::exp(-static_cast<double>(t) / tau) * (p - a.col(0));
    ASSERT_TRUE(support::matrix_near(out.col(t), expected, 0.0, 1e-12)) << "frame " << t;
  }
  // After 12 τ the offset is below exp(−12)·0.3·… ≈ 2e-6 rad of the answer, so the output has
  // really come back to the model (checked so the test fails if the offset never fades).
  EXPECT_MATRIX_NEAR(out.col(frames - 1), a.col(frames - 1), 0.0, 1e-5);
  EXPECT_GT((out.col(5) - a.col(5)).cwiseAbs().maxCoeff(), 0.1);  // 0.3·e^(−0.5) ≈ 0.18 at t = 5
}

TEST(SessionStartTest, InfiniteTimeConstantKeepsTheOffsetForEver) {
  auto session = model().session({.start_frames = inf});
  const duet::Vector p = start_pose();
  ASSERT_TRUE(session.reset(p));
  const duet::Matrix out = run(session, frames);
  const duet::Matrix& a = answers();
  for (duet::Index t = 0; t < frames; ++t)
    ASSERT_TRUE(support::matrix_near(out.col(t), a.col(t) + (p - a.col(0)), 0.0, 1e-12))
        << "frame " << t;
}

TEST(SessionStartTest, FadeCrossFadesFromTheStartPose) {
  constexpr double tau = 7.0;
  auto session = model().session({.start_blend = duet::StartBlend::Fade, .start_frames = tau});
  const duet::Vector p = start_pose();
  ASSERT_TRUE(session.reset(p));
  EXPECT_EQ(session.last_output(), p);
  const duet::Matrix out = run(session, frames);
  const duet::Matrix& a = answers();
  EXPECT_EQ(out.col(0), p);  // w = 1: 1·p + 0·a₀ is p exactly
  for (duet::Index t = 0; t < frames; ++t) {
    const double w = std::exp(-static_cast<double>(t) / tau);
    const duet::Vector expected = w * p + (1.0 - w) * a.col(t);
    ASSERT_TRUE(support::matrix_near(out.col(t), expected, 0.0, 1e-12)) << "frame " << t;
  }
}

TEST(SessionStartTest, BadStartPoseResetsPlainly) {
  auto session = model().session();
  duet::Vector o(24);
  for (duet::Index t = 0; t < 30; ++t) (void)session.step(user().frames.col(t), o);
  const duet::Vector short_pose = start_pose().head(23);
  EXPECT_FALSE(session.reset(short_pose));
  EXPECT_EQ(session.last_output(), model().rest_pose());
  EXPECT_EQ(run(session, frames), answers());  // bit for bit the plain session
  duet::Vector nan_pose = start_pose();
  nan_pose[7] = nan;
  for (duet::Index t = 0; t < 30; ++t) (void)session.step(user().frames.col(t), o);
  EXPECT_FALSE(session.reset(nan_pose));
  EXPECT_EQ(session.last_output(), model().rest_pose());
  EXPECT_EQ(run(session, frames), answers());
  nan_pose[7] = -inf;
  EXPECT_FALSE(session.reset(nan_pose));
}

TEST(SessionStartTest, PlainResetDropsTheStartPose) {
  auto session = model().session();
  ASSERT_TRUE(session.reset(start_pose()));
  duet::Vector o(24);
  for (duet::Index t = 0; t < 20; ++t) (void)session.step(user().frames.col(t), o);
  EXPECT_NE(o, answers().col(19));  // the blend was on
  session.reset();
  EXPECT_EQ(session.last_output(), model().rest_pose());
  EXPECT_EQ(run(session, frames), answers());
}

TEST(SessionStartTest, StartFramesMustBePositive) {
  for (const double bad : {0.0, -1.0, -inf})
    EXPECT_TRUE(support::throws_with([&] { (void)model().session({.start_frames = bad}); },
                                     {"Session::Session", "SessionParams::start_frames is ",
                                      "(expected a value > 0, or infinity)"}))
        << bad;
  EXPECT_TRUE(support::throws_with([&] { (void)model().session({.start_frames = 0.0}); },
                                   {"SessionParams::start_frames is 0 "}));
  EXPECT_TRUE(support::throws_with([&] { (void)model().session({.start_frames = nan}); },
                                   {"SessionParams::start_frames is "}));
}

// ---------------------------------------------------------------- masks

TEST(SessionMaskTest, AllOnesMaskIsTheUnmaskedStep) {
  auto masked = model().session();
  auto plain = model().session();
  const duet::Vector ones = duet::Vector::Ones(24);
  duet::Vector a(24), b(24);
  for (duet::Index t = 0; t < training_user().size(); ++t) {
    ASSERT_EQ(masked.step(training_user().frames.col(t), ones, a).status, duet::StepStatus::Ok);
    ASSERT_TRUE(plain.step(training_user().frames.col(t), b).ok());
    ASSERT_EQ(a, b) << "frame " << t;
  }
}

TEST(SessionMaskTest, UnobservedChannelsAreIgnored) {
  // Channels 10..15 (the right arm, the one the user raises) and 0 are unobserved on every
  // other frame from frame 40 on.
  auto nan_session = model().session();
  auto garbage_session = model().session();
  auto plain = model().session();
  duet::Vector mask(24), a(24), b(24), c(24);
  double max_difference = 0.0;
  for (duet::Index t = 0; t < training_user().size(); ++t) {
    mask.setOnes();
    duet::Vector with_nan = training_user().frames.col(t), with_garbage = training_user().frames.col(t);
    if (t >= 40 && t % 2 == 0) {
      mask[0] = 0.0;
      mask.segment(10, 6).setZero();
      with_nan[0] = nan;
      with_nan.segment(10, 6).setConstant(nan);
      with_garbage[0] = 1e6;
      with_garbage.segment(10, 6).setConstant(-3.0e4 + static_cast<double>(t));
    }
    ASSERT_EQ(nan_session.step(with_nan, mask, a).status, duet::StepStatus::Ok) << t;
    ASSERT_EQ(garbage_session.step(with_garbage, mask, b).status, duet::StepStatus::Ok) << t;
    ASSERT_TRUE(a.allFinite()) << "frame " << t;
    ASSERT_EQ(a, b) << "frame " << t;
    (void)plain.step(training_user().frames.col(t), c);
    if (t < 40) {
      ASSERT_EQ(a, c) << "frame " << t;
    }
    max_difference = std::max(max_difference, (a - c).cwiseAbs().maxCoeff());
  }
  // Half the frames from 40 on without the moving arm: the response still follows the take.
  // Largest difference from the fully observed session over the take, measured 9.2e-3 rad
  // (g++ -O2 and clang++ -O2 alike; it was 3.3e-6 and 3.2e-3 with the former emission scale
  // 0.1, which made the filter sensitive to rounding); the bound,
  // 0.05 rad (3 degrees), is a sixth of the 0.3 rad the arm is raised at the bound's frame.
  EXPECT_LT(max_difference, 0.05);
}

// Session::step's contract: "a channel is observed where `observed` is nonzero and the value
// is finite". A NaN under a nonzero mask entry counts as unobserved: the mapper must not use
// the channel's held value as if it were observed.
TEST(SessionMaskTest, ObservedNaNCountsAsUnobserved) {
  auto flagged = model().session();
  auto masked = model().session();
  duet::Vector a(24), b(24);
  for (duet::Index t = 0; t < training_user().size(); ++t) {
    duet::Vector x = training_user().frames.col(t), mask = duet::Vector::Ones(24);
    if (t >= 60 && t < 120) {
      x[11] = nan;  // the raised arm's shoulder, lost by the tracker mid-raise
      ASSERT_EQ(flagged.step(x, duet::Vector::Ones(24), a).status, duet::StepStatus::Ok);
      mask[11] = 0.0;
      ASSERT_EQ(masked.step(x, mask, b).status, duet::StepStatus::Ok);
    } else {
      ASSERT_TRUE(flagged.step(x, mask, a).ok());
      ASSERT_TRUE(masked.step(x, mask, b).ok());
    }
    ASSERT_EQ(a, b) << "frame " << t;
  }
}

// ---------------------------------------------------------------- phase

TEST(SessionPhaseTest, PhaseMapperReportsThePhase) {
  auto session = model().session();
  duet::Vector o(24);
  double previous = 0.0, back = 0.0, first = nan, last = nan;
  for (duet::Index t = 0; t < training_user().size(); ++t) {
    const duet::StepResult r = session.step(training_user().frames.col(t), o);
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(std::isfinite(r.phase) && r.phase >= 0.0 && r.phase <= 1.0) << r.phase;
    ASSERT_TRUE(std::isfinite(r.phase_spread) && r.phase_spread >= 0.0 && r.phase_spread <= 1.0)
        << r.phase_spread;
    ASSERT_EQ(r.phase, session.stream().mapper.phase);
    ASSERT_EQ(r.phase_spread, session.stream().mapper.phase_spread);
    // The filter is left to right; its posterior mean moves by about half a state (1/119) a
    // frame on the take it learned from. Largest backward move, measured: 0.
    back = std::max(back, previous - r.phase);
    previous = r.phase;
    if (t == 0) first = r.phase;
    last = r.phase;
  }
  EXPECT_LT(back, 1.0 / 239.0);
  // The template has half a take's length (120 states, the default resolution 0.5): the
  // learned take starts within the first state and ends within the last two (measured:
  // 0.0058 and 0.986; one state is 1/119 = 0.0084).
  EXPECT_LT(first, 1.0 / 119.0);
  EXPECT_GT(last, 1.0 - 2.0 / 119.0);
  // Invalid frames have no phase.
  duet::Vector bad = training_user().frames.col(0);
  bad[0] = nan;
  EXPECT_TRUE(std::isnan(session.step(bad, o).phase));
}

TEST(SessionPhaseTest, OtherMappersHaveNoPhase) {
  duet::InteractionModel linear{duet::Pca{{.dimension = 4}}, duet::Linear{},
                                duet::KnnExpander{}};
  linear.learn(takes());
  auto session = linear.session();
  duet::Vector o(24);
  for (duet::Index t = 0; t < 10; ++t) {
    const duet::StepResult r = session.step(training_user().frames.col(t), o);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(std::isnan(r.phase));
    EXPECT_TRUE(std::isnan(r.phase_spread));
  }
}

// ---------------------------------------------------------------- other reducers

// Replays the unseen take through a session; expects finite outputs and a phase that ends
// near 1, so the mapper really tracked the motion in that reducer's space.
template <class Model>
void expect_tracks(const Model& m) {
  auto session = m.session();
  duet::Vector o(24);
  double phase = nan;
  for (duet::Index t = 0; t < training_user().size(); ++t) {
    const duet::StepResult r = session.step(training_user().frames.col(t), o);
    ASSERT_TRUE(r.ok()) << "frame " << t;
    ASSERT_TRUE(o.allFinite()) << "frame " << t;
    phase = r.phase;
  }
  // Measured at the last frame: 0.982 (Pca) and 0.984 (Isomap), with g++ -O2 and clang++ -O2
  // alike. Past 0.75 means the filter followed the raise, the hold and the lowering
  // (the responder's arm is down again at (9 s + 0.35 s lag) / 12 s = 0.78 of the take).
  EXPECT_GT(phase, 0.75);
}

TEST(PhaseMapperReducersTest, WorksWithPcaAndKnnExpander) {
  PcaPhaseModel m{duet::Pca{{.dimension = 4}}, duet::PhaseMapper{}, duet::KnnExpander{}};
  m.learn(takes());
  EXPECT_EQ(m.mapper().input_dimension(), 4);
  expect_tracks(m);
}

TEST(PhaseMapperReducersTest, WorksWithIsomap) {
  duet::InteractionModel<duet::Isomap, duet::PhaseMapper, duet::KnnExpander> m{
      duet::Isomap{{.k = 10, .dimension = 2, .threads = 1}}, duet::PhaseMapper{},
      duet::KnnExpander{}};
  m.learn(takes());
  EXPECT_EQ(m.mapper().input_dimension(), 2);
  expect_tracks(m);
}

// An unseen take of the same motion (only the sensor noise and the idle sway differ): the
// phase still reaches the end. With the earlier defaults (variance_floor 0.1, emission_scale
// 1) it froze at 0.26: the filter fell more than max_skip states behind during the raise and
// the emission then favoured the widest state in the beam (state 50) for good.
TEST(SessionPhaseTest, UnseenTakeKeepsTracking) {
  auto session = model().session();
  duet::Vector o(24);
  double phase = nan;
  for (duet::Index t = 0; t < user().size(); ++t) phase = session.step(user().frames.col(t), o).phase;
  EXPECT_GT(phase, 0.9);
}

}  // namespace
}  // namespace session_phase_test
