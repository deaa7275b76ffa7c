// Anticipation: the key posture of a known movement, the swing back against it, frames after
// the key bit for bit unchanged, the slope at the join, limits and exclusions on the defense
// take, and the errors.

#include <duet/data/defense.hpp>
#include <duet/filter/anticipation.hpp>

#include <support/support.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace anticipation_test {
namespace {

using duet::Anticipation;
using duet::Index;
using duet::Matrix;
using duet::Recording;
using duet::Vector;

double smooth_step(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

// Three channels, 5 s: at rest until 0.5 s, a smooth step of 0.5 s to `target`, held, and a
// second movement from 3 s on; 20 frames per second, or `fine` times as many.
Recording known_movement(Index fine = 1) {
  Recording r;
  const Index n = 100 * fine;
  const double per = 10.0 * static_cast<double>(fine);  // frames per 0.5 s
  r.frame_period = 0.05 / static_cast<double>(fine);
  r.frames.resize(3, n);
  const Vector start = Vector::Constant(3, 0.1);
  const Vector target = (Vector(3) << 0.9, -0.5, 0.3).finished();
  const Vector later = (Vector(3) << -0.4, 0.2, 0.8).finished();
  for (Index t = 0; t < n; ++t) {
    const double first = smooth_step((static_cast<double>(t) - per) / per);
    const double second = smooth_step((static_cast<double>(t) - 6.0 * per) / per);
    r.frames.col(t) = start + first * (target - start) + second * (later - target);
  }
  return r;
}

bool bitwise_equal(const Matrix& a, const Matrix& b, Index from_col, Index cols) {
  for (Index t = from_col; t < from_col + cols; ++t)
    for (Index c = 0; c < a.rows(); ++c)
      if (std::bit_cast<std::uint64_t>(a(c, t)) != std::bit_cast<std::uint64_t>(b(c, t)))
        return false;
  return true;
}

TEST(AnticipationTest, FindsTheKeyPostureOfAKnownMovement) {
  // d(t) = |S((t − 10)/10)|·|target − start| within the 2 s window (frames 0..40), so D is
  // the full distance and the key is the first frame with S(u) >= 0.9: S(0.8) = 0.896 < 0.9
  // and S(0.9) = 0.972, so u = 0.9, frame 19.
  EXPECT_EQ(Anticipation().key_frame(known_movement()), 19);
  // key_fraction 1: the first frame at the full distance, u = 1, frame 20.
  EXPECT_EQ(Anticipation({.key_fraction = 1.0}).key_frame(known_movement()), 20);
  // A window of 0.7 s (frames 0..14) ends mid-movement: D = d(14) = S(0.4) = 0.352 of the
  // distance; 0.9·0.352 = 0.317 is first reached at u = 0.4 too (S(0.3) = 0.216), frame 14.
  EXPECT_EQ(Anticipation({.search_seconds = 0.7}).key_frame(known_movement()), 14);
}

TEST(AnticipationTest, SwingsBackThenJoinsTheRecordingAtTheKey) {
  const Recording r = known_movement();
  // back_fraction 6/19 puts the back pose on frame 6 (t_b = 6/19 · 19 · 0.05 s = 0.3 s).
  const Anticipation filter({.amount = 0.3, .back_fraction = 6.0 / 19.0});
  const Recording out = filter.apply(r);
  const Index k = 19;
  ASSERT_EQ(filter.key_frame(r), k);
  const Vector start = r.frames.col(0);
  const Vector v = r.frames.col(k) - start;

  // Only frames 1..k−1 change; frame 0, the key frame and everything after are bit for bit.
  EXPECT_TRUE(bitwise_equal(out.frames, r.frames, 0, 1));
  EXPECT_TRUE(bitwise_equal(out.frames, r.frames, k, r.size() - k));
  EXPECT_GT((out.frames.col(1) - r.frames.col(1)).norm(), 1e-3);

  // The first motion is against the original direction, and so is every frame up to the back
  // pose: out(t) − start = −amount·S(t/t_b)·v exactly, so the dot product is −amount·S·|v|².
  for (Index t = 1; t <= 6; ++t) {
    const double expected = -0.3 * smooth_step(static_cast<double>(t) / 6.0) * v.squaredNorm();
    EXPECT_NEAR((out.frames.col(t) - start).dot(v), expected, 1e-12) << "frame " << t;
    EXPECT_LT((out.frames.col(t) - out.frames.col(t - 1)).dot(v), 0.0) << "frame " << t;
  }
  // The back pose, frame 6, is start − amount·v (nothing is clamped: no body, no limits).
  EXPECT_MATRIX_NEAR(Matrix(out.frames.col(6)), Matrix(start - 0.3 * v), 0.0, 1e-12);
  // After it the movement goes forward to the key: every step has a positive dot product.
  for (Index t = 7; t <= k; ++t)
    EXPECT_GT((out.frames.col(t) - out.frames.col(t - 1)).dot(v), 0.0) << "frame " << t;
}

TEST(AnticipationTest, JoinsTheRecordingWithItsSlope) {
  // 200 frames per second, so that one frame's difference quotients approach the slopes: the
  // key is the first frame with S(u) >= 0.9, u = 0.81 (S(0.80) = 0.896), frame 100 + 81.
  const Recording r = known_movement(10);
  const Anticipation filter;
  const Index k = 181;
  ASSERT_EQ(filter.key_frame(r), k);
  const Recording out = filter.apply(r);
  const Vector start = r.frames.col(0);
  const Vector v = r.frames.col(k) - start;
  EXPECT_TRUE(bitwise_equal(out.frames, r.frames, k, r.size() - k));
  const double dt = r.frame_period;
  const double h = (1.0 - 0.3) * static_cast<double>(k) * dt;  // t_k − t_b
  // The slope at the join: per channel the last piece is a cubic p with p(t_k) = x(k) and
  // p'(t_k) = m, the recording's central difference. Its backward difference over one frame
  // is m − dt/2·p''(t_k) + dt²/6·p''' (exact for a cubic), with p'' = (−6Δ + 4hm)/h² and
  // p''' = (−12Δ + 6hm)/h³ in seconds (Δ = x(k) − b, h = t_k − t_b): that bound (plus
  // rounding) is what the slopes may differ by. A curve that ignored the slope (m = 0 at the
  // join, say) would miss by about |m| itself: S'(0.81)·0.8 rad / 0.5 s ≈ 1.48 rad/s on
  // channel 0, which the last check shows is over 4 times the bound.
  for (Index c = 0; c < 3; ++c) {
    const double m = (r.frames(c, k + 1) - r.frames(c, k - 1)) / (2 * dt);
    const double delta = r.frames(c, k) - (start[c] - 0.3 * v[c]);
    const double p2 = (-6 * delta + 4 * h * m) / (h * h);
    const double p3 = (-12 * delta + 6 * h * m) / (h * h * h);
    const double bound = dt / 2 * std::abs(p2) + dt * dt / 6 * std::abs(p3) + 1e-9;
    const double backward = (out.frames(c, k) - out.frames(c, k - 1)) / dt;
    EXPECT_NEAR(backward, m, bound) << "channel " << c;
    EXPECT_GT(std::abs(m), 4 * bound) << "channel " << c << ": the check could not fail";
  }
}

TEST(AnticipationTest, AmountScalesTheSwingAndZeroHasNone) {
  const Recording r = known_movement();
  const Vector v = r.frames.col(19) - r.frames.col(0);
  for (const double amount : {0.0, 0.1, 0.5}) {
    const Recording out = Anticipation({.amount = amount, .back_fraction = 6.0 / 19.0}).apply(r);
    // The back pose (frame 6) lies amount·|v| behind the start.
    EXPECT_NEAR((out.frames.col(6) - r.frames.col(0)).norm(), amount * v.norm(), 1e-12);
  }
}

TEST(AnticipationTest, WithoutMovementNothingChanges) {
  Recording still;
  still.frames = Matrix::Constant(4, 50, 0.25);
  EXPECT_EQ(Anticipation().key_frame(still), 0);
  EXPECT_TRUE(bitwise_equal(Anticipation().apply(still).frames, still.frames, 0, 50));
  // A movement that arrives on frame 1 leaves no room for a swing: unchanged.
  Recording jump = still;
  jump.frames.rightCols(49).array() += 1.0;
  EXPECT_EQ(Anticipation().key_frame(jump), 1);
  EXPECT_TRUE(bitwise_equal(Anticipation().apply(jump).frames, jump.frames, 0, 50));
}

TEST(AnticipationTest, DefenseResponderStaysWithinTheNaoLimits) {
  const Recording r = duet::defense().responder;
  const duet::JointMap body = duet::nao_joint_map();
  ASSERT_EQ(body.limit_violations(r.frames), 0);
  for (const double seconds : {2.0, 3.0}) {
    for (const double amount : {0.3, 1.0}) {
      const Anticipation filter({.body = body, .search_seconds = seconds, .amount = amount});
      const Index k = filter.key_frame(r);
      // The cover starts near 1.9 s: the 2 s window ends on its first frames (k = 40), the
      // 3 s window sees it arrive (k = 45). Both leave room for a swing.
      ASSERT_GE(k, 2);
      ASSERT_LE(static_cast<double>(k) * r.frame_period, seconds + 1e-9);
      const Recording out = filter.apply(r);
      EXPECT_EQ(body.limit_violations(out.frames), 0) << seconds << " s, amount " << amount;
      EXPECT_TRUE(bitwise_equal(out.frames, r.frames, k, r.size() - k));
      const Vector v = r.frames.col(k) - r.frames.col(0);
      EXPECT_LT((out.frames.col(1) - out.frames.col(0)).dot(v), 0.0);
      EXPECT_EQ(out.channels, r.channels);
      EXPECT_EQ(out.frame_period, r.frame_period);
    }
  }
}

TEST(AnticipationTest, ExcludedChannelsStayBitForBit) {
  const Recording r = duet::defense().responder;
  duet::JointMap body = duet::nao_joint_map();
  body.exclude(duet::Role::LeftShoulderPitch);  // moves in the cover
  body.exclude(duet::nao_joint_index("HeadPitch"));
  const Anticipation filter({.body = body, .search_seconds = 3.0});
  const Recording out = filter.apply(r);
  const Index k = filter.key_frame(r);
  for (const char* joint : {"LShoulderPitch", "HeadPitch"}) {
    const Index c = duet::nao_joint_index(joint);
    EXPECT_TRUE(bitwise_equal(Matrix(out.frames.row(c)), Matrix(r.frames.row(c)), 0, r.size()))
        << joint;
  }
  // The other arm did take the swing.
  const Index right = duet::nao_joint_index("RShoulderPitch");
  EXPECT_GT((out.frames.row(right).head(k) - r.frames.row(right).head(k)).cwiseAbs().maxCoeff(),
            0.05);
}

TEST(AnticipationTest, BadParamsAndRecordingsThrowNamingTheField) {
  using P = Anticipation::Params;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(support::throws_with([] { Anticipation(P{.search_seconds = 0.0}); },
                                   {"Anticipation", "Params::search_seconds is 0", "> 0"}));
  EXPECT_TRUE(support::throws_with([nan] { Anticipation(P{.search_seconds = nan}); },
                                   {"Params::search_seconds"}));
  EXPECT_TRUE(support::throws_with([] { Anticipation(P{.amount = -0.1}); },
                                   {"Params::amount is -0.1", ">= 0"}));
  EXPECT_TRUE(support::throws_with([] { Anticipation(P{.back_fraction = 0.0}); },
                                   {"Params::back_fraction is 0", "between 0 and 1"}));
  EXPECT_TRUE(support::throws_with([] { Anticipation(P{.back_fraction = 1.0}); },
                                   {"Params::back_fraction is 1"}));
  EXPECT_TRUE(support::throws_with([] { Anticipation(P{.key_fraction = 0.0}); },
                                   {"Params::key_fraction is 0"}));
  EXPECT_TRUE(support::throws_with([] { Anticipation(P{.key_fraction = 1.5}); },
                                   {"Params::key_fraction is 1.5"}));

  const Anticipation nao({.body = duet::nao_joint_map()});
  Recording kinect;
  kinect.frames = Matrix::Zero(24, 10);
  EXPECT_TRUE(support::throws_with([&] { (void)nao.apply(kinect); },
                                   {"Anticipation::apply", "24 channels", "joint map has 26"}));
  EXPECT_TRUE(support::throws_with([&] { (void)nao.key_frame(kinect); },
                                   {"Anticipation::key_frame", "24 channels"}));
  Recording bad = known_movement();
  bad.frames(1, 7) = nan;
  EXPECT_TRUE(support::throws_with([&] { (void)Anticipation().apply(bad); },
                                   {"NaN or Inf in frame 7"}));
  Recording empty;
  EXPECT_TRUE(support::throws_with([&] { (void)Anticipation().apply(empty); }, {"empty"}));
}

}  // namespace
}  // namespace anticipation_test
