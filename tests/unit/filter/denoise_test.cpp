// Denoise: a smoothing spline per channel brings a noisy sum of sines closer to the clean
// signal, keeps straight lines, interpolates at λ = 0, smooths more as λ grows, keeps
// excluded channels and the Nao's limits on the defense take, and rejects bad input.

#include <duet/data/defense.hpp>
#include <duet/filter/denoise.hpp>

#include <support/support.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

namespace denoise_test {
namespace {

using duet::Denoise;
using duet::Index;
using duet::Matrix;
using duet::Recording;

// Two channels of a sum of sines over 15 s at 20 frames per second (300 frames), in radians.
Matrix clean_signal() {
  constexpr double pi = std::numbers::pi;
  Matrix m(2, 300);
  for (Index t = 0; t < 300; ++t) {
    const double s = 0.05 * static_cast<double>(t);
    m(0, t) = 0.5 * std::sin(2 * pi * 0.3 * s) + 0.2 * std::sin(2 * pi * 0.8 * s + 1.0);
    m(1, t) = 0.3 * std::cos(2 * pi * 0.5 * s) - 0.1 * std::sin(2 * pi * 1.1 * s);
  }
  return m;
}

Recording recording_of(const Matrix& frames) {
  Recording r;
  r.frames = frames;
  r.frame_period = 0.05;
  return r;
}

double rms(const Matrix& a) { return std::sqrt(a.squaredNorm() / static_cast<double>(a.size())); }

// Mean over channels and frame pairs of |x(t+1) − x(t)| / frame_period.
double mean_speed(const Recording& r) {
  const Index n = r.size() - 1;
  return (r.frames.rightCols(n) - r.frames.leftCols(n)).cwiseAbs().mean() / r.frame_period;
}

bool rows_bitwise_equal(const Matrix& a, const Matrix& b, Index row) {
  for (Index t = 0; t < a.cols(); ++t)
    if (std::bit_cast<std::uint64_t>(a(row, t)) != std::bit_cast<std::uint64_t>(b(row, t)))
      return false;
  return true;
}

TEST(DenoiseTest, BringsANoisySumOfSinesCloserToTheCleanSignal) {
  const Matrix clean = clean_signal();
  for (const std::uint64_t seed : support::seeds) {
    const Matrix noise = 0.05 * support::normal(2, 300, seed);  // σ = 0.05 rad ≈ 2.9°
    std::vector<double> lambdas;
    const Recording out = Denoise().apply(recording_of(clean + noise), &lambdas);
    const double before = rms(noise);
    const double after = rms(out.frames - clean);
    std::printf("seed %llu: RMS error %.4f -> %.4f (factor %.2f), lambda %.3g, %.3g\n",
                static_cast<unsigned long long>(seed), before, after, before / after,
                lambdas[0], lambdas[1]);
    // Measured over the five seeds: factors 2.34 to 2.58. GCV keeps about 56 of the 300
    // degrees of freedom here (SmoothingSpline::effective_dof, seed 1), so the noise left is
    // about √(56/300) of it, a factor √(300/56) ≈ 2.3, plus a little from the bias. Peer
    // check, seed 1, channel 0: scipy 1.10.1 make_smoothing_spline(x, y) (λ by GCV) leaves an
    // RMS error of 0.020068 where ours leaves 0.020068 (the fits differ by 4.5e-6 at most).
    // 2 leaves room for other seeds without letting a filter that does nothing (factor 1) or
    // merely averages neighbours (a 3-frame mean: √3 ≈ 1.7 on the noise) pass.
    EXPECT_GT(before / after, 2.0) << "seed " << seed;
    for (const double l : lambdas) EXPECT_GT(l, 0.0);
  }
}

TEST(DenoiseTest, ChoosesLambdaPerChannel) {
  // Channel 0 noisy, channel 1 clean: GCV gives the clean channel a much smaller penalty
  // and leaves it nearly as it was.
  Matrix frames = clean_signal();
  frames.row(0) += 0.1 * support::normal(1, 300, 5);
  std::vector<double> lambdas;
  const Recording out = Denoise().apply(recording_of(frames), &lambdas);
  std::printf("lambda noisy %.3g, clean %.3g; clean channel moved by at most %.2g\n",
              lambdas[0], lambdas[1],
              (out.frames.row(1) - frames.row(1)).cwiseAbs().maxCoeff());
  EXPECT_GT(lambdas[0], 100.0 * lambdas[1]);
  // The clean channel is a smooth signal sampled at 20 Hz without noise, so GCV barely
  // smooths it (λ ≈ 1e-9): it moves by 1.7e-7 rad at most (measured). The bound, 1e-3, is
  // 1 % of channel 0's noise σ, which a λ as large as channel 0's would not meet.
  EXPECT_LT((out.frames.row(1) - frames.row(1)).cwiseAbs().maxCoeff(), 1e-3);
  const Recording same = Denoise({.lambda = lambdas[0]}).apply(recording_of(frames));
  EXPECT_GT((same.frames.row(1) - frames.row(1)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(DenoiseTest, KeepsAStraightLine) {
  Matrix line(3, 80);
  for (Index t = 0; t < 80; ++t) {
    const double s = 0.05 * static_cast<double>(t);
    line.col(t) << 0.2 + 0.3 * s, -1.0 - 0.05 * s, 0.7;
  }
  for (const double lambda : {-1.0, 0.0, 1.0, 1e6}) {
    const Recording out = Denoise({.lambda = lambda}).apply(recording_of(line));
    // A line has zero roughness and fits itself: only rounding in the banded solve remains
    // (values of order 1, a few hundred operations: 1e-12 is ample, 1e-9 certain).
    EXPECT_MATRIX_NEAR(out.frames, line, 0.0, 1e-9) << "lambda " << lambda;
  }
}

TEST(DenoiseTest, LambdaZeroInterpolatesAndLargerLambdaSmoothsMore) {
  const Matrix noisy = clean_signal() + 0.05 * support::normal(2, 300, 11);
  // λ = 0 is the interpolating natural spline: the frames come back up to rounding.
  EXPECT_MATRIX_NEAR(Denoise({.lambda = 0.0}).apply(recording_of(noisy)).frames, noisy, 0.0,
                     1e-10);
  // Roughness (sum of squared second differences) falls as λ grows.
  double previous = std::numeric_limits<double>::infinity();
  for (const double lambda : {1e-6, 1e-4, 1e-2, 1.0}) {
    const Matrix f = Denoise({.lambda = lambda}).apply(recording_of(noisy)).frames;
    const Matrix second = f.rightCols(298) - 2 * f.middleCols(1, 298) + f.leftCols(298);
    EXPECT_LT(second.squaredNorm(), previous) << "lambda " << lambda;
    previous = second.squaredNorm();
  }
}

TEST(DenoiseTest, DefenseResponderKeepsTheNaoLimitsAndExcludedChannels) {
  const Recording r = duet::defense().responder;
  duet::JointMap body = duet::nao_joint_map();
  body.exclude(duet::Role::HeadPitch);
  body.exclude(duet::Role::LeftShoulderPitch);
  const Recording out = Denoise({.body = body}).apply(r);
  EXPECT_EQ(body.limit_violations(out.frames), 0);
  for (const char* joint : {"HeadPitch", "LShoulderPitch"})
    EXPECT_TRUE(rows_bitwise_equal(out.frames, r.frames, duet::nao_joint_index(joint))) << joint;
  EXPECT_FALSE(rows_bitwise_equal(out.frames, r.frames, duet::nao_joint_index("RShoulderPitch")));
  // The take has 0.5° of sensor noise on every channel: smoothing it lowers the mean joint
  // speed (measured: printed below). Without the noise the speed is what it was.
  const double before = mean_speed(r), after = mean_speed(out);
  const Recording quiet = duet::defense({.noise_degrees = 0.0}).responder;
  std::printf("defense responder mean |velocity|: %.4f -> %.4f rad/s (no noise: %.4f)\n",
              before, after, mean_speed(quiet));
  EXPECT_LT(after, before);
  EXPECT_EQ(out.channels, r.channels);
}

TEST(DenoiseTest, OneFrameComesBackAsItIs) {
  Recording one = recording_of(Matrix::Constant(3, 1, 0.4));
  EXPECT_EQ(Denoise().apply(one).frames, one.frames);
}

TEST(DenoiseTest, BadParamsAndRecordingsThrowNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(support::throws_with([nan] { Denoise({.lambda = nan}); },
                                   {"Denoise::Denoise", "Params::lambda is nan"}));
  EXPECT_TRUE(support::throws_with([inf] { Denoise({.lambda = inf}); },
                                   {"Params::lambda is inf", "finite"}));
  Recording kinect;
  kinect.frames = Matrix::Zero(24, 10);
  EXPECT_TRUE(support::throws_with(
      [&] { (void)Denoise({.body = duet::nao_joint_map()}).apply(kinect); },
      {"Denoise::apply", "24 channels", "joint map has 26"}));
  Recording bad = recording_of(clean_signal());
  bad.frames(0, 3) = nan;
  EXPECT_TRUE(support::throws_with([&] { (void)Denoise().apply(bad); },
                                   {"NaN or Inf in frame 3"}));
}

}  // namespace
}  // namespace denoise_test
