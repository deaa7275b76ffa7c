// Arcs: a spline through each channel's extremes passes through them (exactly for the
// interpolating kinds, within a measured bound for the penalised one), lowers the mean joint
// speed of noisy data, keeps the Nao's limits and excluded channels on the defense take, and
// rejects bad settings.

#include <duet/data/defense.hpp>
#include <duet/filter/arcs.hpp>

#include <support/support.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

namespace arcs_test {
namespace {

using duet::Arcs;
using duet::Index;
using duet::Matrix;
using duet::PeakParams;
using duet::Recording;
using duet::SplineKind;
using duet::Vector;

// Two channels over 10 s at 20 frames per second: slow sums of sines plus N(0, σ²) noise.
Recording noisy_take(std::uint64_t seed, double sigma) {
  constexpr double pi = std::numbers::pi;
  Recording r;
  r.frame_period = 0.05;
  r.frames = sigma * support::normal(2, 200, seed);
  for (Index t = 0; t < 200; ++t) {
    const double s = 0.05 * static_cast<double>(t);
    r.frames(0, t) += 0.6 * std::sin(2 * pi * 0.25 * s) + 0.25 * std::sin(2 * pi * 0.7 * s);
    r.frames(1, t) += 0.4 * std::cos(2 * pi * 0.4 * s + 0.5);
  }
  return r;
}

// Mean over channels and frame pairs of |x(t+1) − x(t)| / frame_period.
double mean_speed(const Matrix& frames, double period) {
  const Index n = frames.cols() - 1;
  return (frames.rightCols(n) - frames.leftCols(n)).cwiseAbs().mean() / period;
}

bool row_bitwise_equal(const Matrix& a, const Matrix& b, Index row) {
  for (Index t = 0; t < a.cols(); ++t)
    if (std::bit_cast<std::uint64_t>(a(row, t)) != std::bit_cast<std::uint64_t>(b(row, t)))
      return false;
  return true;
}

TEST(ArcsTest, InterpolatingSplinesPassThroughEveryExtreme) {
  const Recording r = noisy_take(1, 0.02);
  const PeakParams peaks{.min_prominence = 0.1};  // 5σ: the noise makes no extremes
  for (const SplineKind kind : {SplineKind::Natural, SplineKind::NotAKnot, SplineKind::Akima,
                                SplineKind::CatmullRom, SplineKind::Clamped}) {
    const Recording out = Arcs({.spline = {.kind = kind}, .peaks = peaks}).apply(r);
    for (Index c = 0; c < 2; ++c) {
      const std::vector<duet::Peak> points = duet::find_peaks(r.frames.row(c).transpose(), peaks);
      ASSERT_GE(points.size(), 5u);
      // An interpolating spline evaluated at its own knot returns the knot's value up to the
      // rounding of its cubic (|value| < 1, a few operations: 1e-12).
      for (const duet::Peak& p : points)
        EXPECT_NEAR(out.frames(c, p.frame), p.value, 1e-12)
            << "kind " << static_cast<int>(kind) << ", channel " << c << ", frame " << p.frame;
    }
  }
}

TEST(ArcsTest, ThePenalisedSplinePassesNearEveryExtreme) {
  double worst = 0.0;
  for (const std::uint64_t seed : support::seeds) {
    const Recording r = noisy_take(seed, 0.02);
    const PeakParams peaks{.min_prominence = 0.1};
    const Recording out = Arcs({.peaks = peaks}).apply(r);
    for (Index c = 0; c < 2; ++c) {
      const std::vector<duet::Peak> points = duet::find_peaks(r.frames.row(c).transpose(), peaks);
      for (const duet::Peak& p : points) {
        worst = std::max(worst, std::abs(out.frames(c, p.frame) - p.value));
        if (p.kind == duet::PeakKind::Maximum || p.kind == duet::PeakKind::Minimum) {
          // The control values carry the noise (σ = 0.02): a smoother may move each by
          // about that much, and GCV here smooths the control points lightly (measured:
          // 0.021 rad at most over all control points and seeds, printed below). 2σ = 0.04
          // holds while a filter that flattened the arcs would miss the 0.4 to 0.85 rad
          // swings by far more.
          EXPECT_LT(std::abs(out.frames(c, p.frame) - p.value), 0.04)
              << "seed " << seed << ", channel " << c << ", frame " << p.frame;
        }
      }
    }
  }
  std::printf("penalised arcs: largest distance from a control point %.4f rad\n", worst);
}

TEST(ArcsTest, LowersTheMeanJointSpeedOfNoisyData) {
  for (const std::uint64_t seed : support::seeds) {
    const Recording r = noisy_take(seed, 0.02);
    const double before = mean_speed(r.frames, r.frame_period);
    const double clean = mean_speed(noisy_take(seed, 0.0).frames, r.frame_period);
    const double defaults = mean_speed(Arcs().apply(r).frames, r.frame_period);
    const double prominent =
        mean_speed(Arcs({.peaks = {.min_prominence = 0.1}}).apply(r).frames, r.frame_period);
    std::printf("seed %llu: mean |velocity| %.3f rad/s -> %.3f (defaults), %.3f "
                "(min_prominence 0.1); clean signal %.3f\n",
                static_cast<unsigned long long>(seed), before, defaults, prominent, clean);
    // Measured (printed above): the noisy takes move 0.84 to 0.87 rad/s, the clean signal
    // 0.74; the defaults (every noise wiggle a control point, smoothed by the penalised
    // spline) bring it to 0.73 to 0.74, arcs through the real extremes only (prominence
    // 5σ) to 0.78 to 0.80 (the noisy extremes overshoot the clean ones by about σ, which
    // the arcs keep: +5 % to +8 %). The bounds: below the noisy speed, and with prominence
    // within 11 % of the clean signal's speed, which a filter that left the noise in
    // (+13.5 % to +17 % here) or flattened the arcs would miss.
    EXPECT_LT(defaults, before) << "seed " << seed;
    EXPECT_LT(prominent, before) << "seed " << seed;
    EXPECT_LT(std::abs(prominent - clean), 0.11 * clean) << "seed " << seed;
  }
}

TEST(ArcsTest, DefenseResponderKeepsTheNaoLimitsAndExcludedChannels) {
  const Recording r = duet::defense().responder;
  duet::JointMap body = duet::nao_joint_map();
  body.exclude(duet::Role::RightShoulderPitch);
  body.exclude(duet::Role::LeftKneePitch);
  for (const SplineKind kind : {SplineKind::Penalized, SplineKind::NotAKnot, SplineKind::Akima}) {
    const Recording out = Arcs({.body = body, .spline = {.kind = kind}}).apply(r);
    EXPECT_EQ(body.limit_violations(out.frames), 0) << static_cast<int>(kind);
    for (const char* joint : {"RShoulderPitch", "LKneePitch"})
      EXPECT_TRUE(row_bitwise_equal(out.frames, r.frames, duet::nao_joint_index(joint)))
          << joint;
    EXPECT_FALSE(row_bitwise_equal(out.frames, r.frames, duet::nao_joint_index("LShoulderPitch")));
    EXPECT_EQ(out.channels, r.channels);
  }
  const double before = mean_speed(r.frames, r.frame_period);
  const double after = mean_speed(
      Arcs({.body = body, .peaks = {.min_prominence = 0.03}}).apply(r).frames, r.frame_period);
  std::printf("defense responder mean |velocity| %.4f -> %.4f rad/s (min_prominence 0.03)\n",
              before, after);
  EXPECT_LT(after, before);
}

TEST(ArcsTest, ChannelsWithoutTwoControlPointsStayAsTheyAre) {
  Recording r;
  r.frames.resize(2, 30);
  for (Index t = 0; t < 30; ++t) r.frames.col(t) << 0.01 * static_cast<double>(t), 0.3;
  // Without endpoints a monotonic or constant channel has no control point at all.
  const Recording out = Arcs({.peaks = {.endpoints = false}}).apply(r);
  EXPECT_EQ(out.frames, r.frames);
  Recording one;
  one.frames = Matrix::Constant(3, 1, 0.2);
  EXPECT_EQ(Arcs().apply(one).frames, one.frames);
}

TEST(ArcsTest, BadParamsAndRecordingsThrowNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(support::throws_with([nan] { Arcs({.spline = {.lambda = nan}}); },
                                   {"Arcs::Arcs", "Params::spline.lambda is nan"}));
  EXPECT_TRUE(support::throws_with([inf] { Arcs({.spline = {.lambda = inf}}); },
                                   {"Params::spline.lambda is inf"}));
  EXPECT_TRUE(support::throws_with([inf] { Arcs({.spline = {.start_slope = inf}}); },
                                   {"Params::spline.start_slope is inf"}));
  EXPECT_TRUE(support::throws_with([nan] { Arcs({.spline = {.end_slope = nan}}); },
                                   {"Params::spline.end_slope is nan"}));
  EXPECT_TRUE(support::throws_with(
      [] { Arcs({.spline = {.kind = static_cast<SplineKind>(17)}}); },
      {"Params::spline.kind is 17"}));
  EXPECT_TRUE(support::throws_with([] { Arcs({.peaks = {.min_prominence = -0.5}}); },
                                   {"Params::peaks.min_prominence is -0.5", ">= 0"}));
  Recording kinect;
  kinect.frames = Matrix::Zero(24, 10);
  EXPECT_TRUE(support::throws_with(
      [&] { (void)Arcs({.body = duet::nao_joint_map()}).apply(kinect); },
      {"Arcs::apply", "24 channels", "joint map has 26"}));
  Recording bad = noisy_take(1, 0.02);
  bad.frames(1, 9) = inf;
  EXPECT_TRUE(support::throws_with([&] { (void)Arcs().apply(bad); }, {"NaN or Inf in frame 9"}));
}

}  // namespace
}  // namespace arcs_test
