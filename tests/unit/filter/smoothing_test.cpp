// MovingMean and OneEuro: the moving mean equals the direct mean bit for bit; the 1€ filter at
// beta = 0 is the first-order low-pass with alpha = 1 / (1 + rate/(2π·min_cutoff)) (its step
// response in closed form), passes a constant unchanged, and settles on a ramp at the lag its
// equations give in closed form, which beta > 0 makes smaller. Chains made with `|` equal the
// stages run one after another, AnyFrameFilter copies clone state, nothing allocates live,
// and bad settings are named.
//
// Standalone:
//   g++ -std=c++20 -O2 -DEIGEN_RUNTIME_NO_MALLOC -Iinclude -Itests -isystem /usr/include/eigen3
//       tests/unit/filter/smoothing_test.cpp -lgtest_main -lgtest -pthread

#include <duet/filter/joint_limits.hpp>
#include <duet/filter/smoothing.hpp>

#include <support/support.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

namespace smoothing_test {
namespace {

using duet::Index;
using duet::Matrix;
using duet::MovingMean;
using duet::OneEuro;
using duet::Recording;
using duet::Vector;

Recording recording(const Matrix& frames) {
  Recording r;
  r.frames = frames;
  r.frame_period = 0.05;
  return r;
}

bool same_bits(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

TEST(MovingMeanTest, EqualsTheDirectMeanBitForBit) {
  for (const std::uint64_t seed : support::seeds) {
    const Recording in = recording(support::normal(5, 200, seed));
    for (const Index window : {1, 2, 5, 16, 300}) {
      const Recording out = duet::filter_trajectory(MovingMean{{.window = window}}, in);
      Matrix direct(5, 200);
      for (Index t = 0; t < 200; ++t) {
        const Index first = std::max<Index>(0, t - window + 1);
        for (Index c = 0; c < 5; ++c) {
          double sum = 0.0;
          for (Index s = first; s <= t; ++s) sum += in.frames(c, s);
          direct(c, t) = sum / static_cast<double>(t - first + 1);
        }
      }
      EXPECT_TRUE(same_bits(out.frames, direct)) << "seed " << seed << " window " << window;
    }
  }
}

TEST(MovingMeanTest, WindowOneIsTheIdentityAndResetForgets) {
  const Matrix frames = support::normal(3, 50, 4);
  EXPECT_TRUE(same_bits(duet::filter_trajectory(MovingMean{{.window = 1}}, recording(frames)).frames,
                        frames));
  MovingMean mean{{.window = 4}};
  mean.prepare(3);
  Vector x = frames.col(0);
  for (Index t = 0; t < 10; ++t) {
    x = frames.col(t);
    mean.apply(x);
  }
  mean.reset();
  x = frames.col(20);
  mean.apply(x);
  EXPECT_EQ(x, Vector(frames.col(20)));  // the first frame after reset is its own mean
}

// The 1€ filter's smoothing factor at a cutoff, as Casiez et al. define it.
double alpha(double rate, double cutoff) {
  return 1.0 / (1.0 + rate / (2.0 * std::numbers::pi * cutoff));
}

TEST(OneEuroTest, BetaZeroIsTheFirstOrderLowPass) {
  for (const double rate : {20.0, 30.0, 120.0})
    for (const double cutoff : {0.5, 1.0, 4.0}) {
      const OneEuro filter{{.rate_hz = rate, .min_cutoff_hz = cutoff, .beta = 0.0}};
      const double a = alpha(rate, cutoff);
      EXPECT_EQ(filter.alpha(cutoff), a);
      // Step response: x = 0 then 1 from frame 1 on gives y_t = 1 − (1 − α)^t. Each step
      // rounds once or twice (≤ 2.2e-16 each on values ≤ 1), so 200 steps stay within 1e-13.
      Matrix step = Matrix::Ones(2, 200);
      step.col(0).setZero();
      step.row(1) *= -3.0;
      const Recording out = duet::filter_trajectory(filter, recording(step));
      for (Index t = 0; t < 200; ++t) {
        const double expected = 1.0 - std::pow(1.0 - a, static_cast<double>(t));
        EXPECT_NEAR(out.frames(0, t), expected, 1e-13) << "rate " << rate << " cutoff " << cutoff;
        EXPECT_NEAR(out.frames(1, t), -3.0 * expected, 3e-13);
      }
      // Any signal: the recursion y_t = y_{t−1} + α·(x_t − y_{t−1}), y_0 = x_0, in the same
      // operations as the filter, so bit for bit.
      const Matrix noisy = support::normal(4, 300, 11);
      const Recording smoothed = duet::filter_trajectory(filter, recording(noisy));
      Matrix expected = noisy;
      for (Index t = 1; t < 300; ++t)
        for (Index c = 0; c < 4; ++c)
          expected(c, t) = expected(c, t - 1) + a * (noisy(c, t) - expected(c, t - 1));
      EXPECT_TRUE(same_bits(smoothed.frames, expected)) << "rate " << rate << " cutoff " << cutoff;
    }
}

TEST(OneEuroTest, AConstantPassesUnchanged) {
  Matrix constant(3, 100);
  constant.row(0).setConstant(0.3);
  constant.row(1).setConstant(-1.7);
  constant.row(2).setConstant(12345.678);
  for (const double beta : {0.0, 0.5, 10.0}) {
    const Recording out = duet::filter_trajectory(OneEuro{{.beta = beta}}, recording(constant));
    EXPECT_TRUE(same_bits(out.frames, constant)) << "beta " << beta;
  }
}

// The steady lag e = x − x̂ of the filter on a ramp of speed v: the low-pass lags by
// v/(2π·f), and the speed estimate (x − x̂_prev)·r settles at v + e·r, so
// f = fmin + beta·(v + e·r) and 2π·beta·r·e² + 2π·(fmin + beta·v)·e − v = 0.
double ramp_lag(double rate, double fmin, double beta, double v) {
  if (beta == 0.0) return v / (2.0 * std::numbers::pi * fmin);
  const double a = 2.0 * std::numbers::pi * beta * rate;
  const double b = 2.0 * std::numbers::pi * (fmin + beta * v);
  return (-b + std::sqrt(b * b + 4.0 * a * v)) / (2.0 * a);
}

TEST(OneEuroTest, OnARampBetaLagsLessAsItsClosedFormSays) {
  const double rate = 20.0, fmin = 1.0, v = 0.8;  // 0.8 rad/s, a brisk arm movement
  Matrix ramp(1, 2000);
  for (Index t = 0; t < 2000; ++t) ramp(0, t) = v * static_cast<double>(t) / rate;
  double previous_lag = std::numeric_limits<double>::infinity();
  for (const double beta : {0.0, 0.05, 0.5, 5.0}) {
    const Recording out = duet::filter_trajectory(
        OneEuro{{.rate_hz = rate, .min_cutoff_hz = fmin, .beta = beta}}, recording(ramp));
    const double lag = ramp(0, 1999) - out.frames(0, 1999);
    // The error shrinks by at least (1 − α(1 Hz)) ≈ 0.76 per frame, so after 2000 frames only
    // the rounding of values up to 80 is left (ulp 1.4e-14, times a few): 1e-11 covers it.
    EXPECT_NEAR(lag, ramp_lag(rate, fmin, beta, v), 1e-11) << "beta " << beta;
    EXPECT_LT(lag, previous_lag) << "beta " << beta;
    previous_lag = lag;
  }
  // beta = 0: 0.8/(2π) = 0.1273 rad behind; beta = 5 cuts it to ramp_lag(20, 1, 5, 0.8).
  EXPECT_NEAR(ramp_lag(rate, fmin, 0.0, v), 0.12732395447351627, 1e-15);
  EXPECT_LT(ramp_lag(rate, fmin, 5.0, v), 0.02);
}

TEST(OneEuroTest, ResetStartsAfresh) {
  OneEuro filter{{.beta = 0.1}};
  filter.prepare(2);
  const Matrix frames = support::normal(2, 30, 5);
  Vector x(2);
  for (Index t = 0; t < 30; ++t) {
    x = frames.col(t);
    filter.apply(x);
  }
  filter.reset();
  x = frames.col(3);
  filter.apply(x);
  EXPECT_EQ(x, Vector(frames.col(3)));
}

TEST(FrameChainTest, PipedStagesEqualTheStagesInTurn) {
  const MovingMean mean{{.window = 3}};
  const OneEuro euro{{.rate_hz = 20.0, .min_cutoff_hz = 2.0, .beta = 0.3}};
  const duet::JointLimits limits{{.frame_period = 0.05}};
  auto chain = mean | euro | limits;
  static_assert(std::is_same_v<decltype(chain), duet::FilterChain<MovingMean, OneEuro, duet::JointLimits>>);
  static_assert(duet::FrameFilter<decltype(chain)>);
  Recording walk = recording(support::trajectory(26, 400, 2, 0.3));
  walk.channels = duet::nao_joint_map().channels();
  const Recording piped = duet::filter_trajectory(chain, walk);
  const Recording in_turn = duet::filter_trajectory(
      limits, duet::filter_trajectory(euro, duet::filter_trajectory(mean, walk)));
  EXPECT_TRUE(same_bits(piped.frames, in_turn.frames));
  EXPECT_FALSE(same_bits(piped.frames, walk.frames));
  EXPECT_EQ(duet::nao_joint_map().limit_violations(piped.frames), 0);
  // Held behind AnyFrameFilter, the chain does the same.
  const duet::AnyFrameFilter any = chain;
  EXPECT_TRUE(same_bits(duet::filter_trajectory(any, walk).frames, in_turn.frames));
}

TEST(FrameChainTest, CopiesOfAnyFrameFilterCloneTheState) {
  duet::AnyFrameFilter original = MovingMean{{.window = 4}} | OneEuro{{.beta = 0.2}};
  original.prepare(3);
  const Matrix frames = support::normal(3, 40, 8);
  Vector x(3);
  for (Index t = 0; t < 20; ++t) {
    x = frames.col(t);
    original.apply(x);
  }
  duet::AnyFrameFilter copy = original;  // state after 20 frames
  duet::AnyFrameFilter fresh = MovingMean{{.window = 4}} | OneEuro{{.beta = 0.2}};
  fresh.prepare(3);
  Vector a(3), b(3), f(3);
  for (Index t = 20; t < 25; ++t) {
    a = frames.col(t);
    b = frames.col(t);
    f = frames.col(t);
    original.apply(a);
    copy.apply(b);
    fresh.apply(f);
    EXPECT_EQ(a, b) << "frame " << t;  // the copy carries the history
    EXPECT_NE(a, f) << "frame " << t;  // which a fresh filter lacks
  }
  // They are independent: one more frame into the original only, then the same frame to both.
  a = frames.col(30);
  original.apply(a);
  a = frames.col(31);
  b = frames.col(31);
  original.apply(a);
  copy.apply(b);
  EXPECT_NE(a, b);
}

TEST(SmoothingTest, ApplyAllocatesNothing) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
  auto chain = MovingMean{{.window = 16}} | OneEuro{{.beta = 0.5}};
  chain.prepare(24);
  duet::AnyFrameFilter any = chain;
  any.prepare(24);
  Matrix frames = support::normal(24, 500, 3);
  Eigen::internal::set_is_malloc_allowed(false);
  for (Index t = 0; t < frames.cols(); ++t) {
    chain.apply(frames.col(t));
    any.apply(frames.col(t));
  }
  chain.reset();
  any.reset();
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(frames.allFinite());
#else
  GTEST_SKIP() << "needs EIGEN_RUNTIME_NO_MALLOC";
#endif
}

TEST(SmoothingTest, BadSettingsAreNamed) {
  EXPECT_TRUE(support::throws_with([] { MovingMean m{{.window = 0}}; },
                                   {"MovingMean::MovingMean", "Params::window is 0 (expected at least 1)"}));
  EXPECT_TRUE(support::throws_with([] { MovingMean{}.prepare(0); },
                                   {"MovingMean::prepare", "frame size is 0"}));
  EXPECT_TRUE(support::throws_with([] { OneEuro f{{.rate_hz = 0.0}}; },
                                   {"OneEuro::OneEuro", "Params::rate_hz is 0 (expected a finite value > 0)"}));
  EXPECT_TRUE(support::throws_with([] { OneEuro f{{.min_cutoff_hz = -1.0}}; },
                                   {"Params::min_cutoff_hz is -1"}));
  EXPECT_TRUE(support::throws_with([] { OneEuro f{{.beta = -0.1}}; },
                                   {"Params::beta is -0.1 (expected a finite value >= 0)"}));
  EXPECT_TRUE(support::throws_with(
      [] { OneEuro f{{.derivative_cutoff_hz = std::numeric_limits<double>::quiet_NaN()}}; },
      {"Params::derivative_cutoff_hz is nan"}));
  EXPECT_TRUE(support::throws_with([] { OneEuro{}.prepare(-1); },
                                   {"OneEuro::prepare", "frame size is -1"}));
}

}  // namespace
}  // namespace smoothing_test
