// find_peaks: closed forms (sin over three periods), hysteresis against noise, plateaus,
// constant, monotonic and very short channels, the zig-zag's invariants on random
// trajectories, and bad input.

#include <duet/filter/peaks.hpp>

#include <support/support.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

namespace peaks_test {
namespace {

using duet::Index;
using duet::Peak;
using duet::PeakKind;
using duet::PeakParams;
using duet::Vector;

Vector channel(std::initializer_list<double> values) {
  Vector v(static_cast<Index>(values.size()));
  Index i = 0;
  for (const double x : values) v[i++] = x;
  return v;
}

// sin(2π·t/period) at frames 0 … frames − 1.
Vector sine(Index frames, Index period) {
  Vector v(frames);
  for (Index t = 0; t < frames; ++t)
    v[t] = std::sin(2.0 * std::numbers::pi * static_cast<double>(t) / static_cast<double>(period));
  return v;
}

struct Expected {
  Index frame;
  PeakKind kind;
};

void expect_peaks(const std::vector<Peak>& got, const Vector& c, const std::vector<Expected>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].frame, want[i].frame) << "point " << i;
    EXPECT_EQ(got[i].kind, want[i].kind) << "point " << i;
    EXPECT_EQ(got[i].value, c[got[i].frame]) << "point " << i;
  }
}

TEST(PeaksTest, SineOverThreePeriods) {
  // 73 frames, period 24: maxima at 6, 30, 54, minima at 18, 42, 66, the interior zero
  // crossings (the steepest frames) at 12, 24, 36, 48, 60.
  const Vector c = sine(73, 24);
  using enum PeakKind;
  expect_peaks(duet::find_peaks(c), c,
               {{0, Start}, {6, Maximum}, {12, TurningPoint}, {18, Minimum}, {24, TurningPoint},
                {30, Maximum}, {36, TurningPoint}, {42, Minimum}, {48, TurningPoint},
                {54, Maximum}, {60, TurningPoint}, {66, Minimum}, {72, End}});
  expect_peaks(duet::find_peaks(c, {.endpoints = false, .turning_points = false}), c,
               {{6, Maximum}, {18, Minimum}, {30, Maximum}, {42, Minimum}, {54, Maximum},
                {66, Minimum}});
  // The amplitude is 1: each swing between extremes is 2, but after the last minimum the
  // channel only rises by 1 to the end. A hysteresis of 0.9 keeps all six extremes, 1.9 drops
  // the last minimum (not left by 1.9 before the end), 2.1 leaves none.
  const PeakParams only_extremes{.endpoints = false, .turning_points = false};
  for (const auto& [p, count] : {std::pair{0.9, 6u}, std::pair{1.9, 5u}}) {
    PeakParams params = only_extremes;
    params.min_prominence = p;
    EXPECT_EQ(duet::find_peaks(c, params).size(), count) << "prominence " << p;
  }
  EXPECT_TRUE(duet::find_peaks(c, {.endpoints = false, .min_prominence = 2.1}).empty());
}

TEST(PeaksTest, ProminenceRemovesTheExtremesOfNoise) {
  // sin over 3 periods of 80 frames plus Gaussian noise σ = 0.05.
  const Index frames = 241, period = 80;
  const Vector noise = support::normal(frames, 1, 7).col(0);
  const Vector c = sine(frames, period) + 0.05 * noise;
  const PeakParams only_extremes{.endpoints = false, .turning_points = false};
  // Without hysteresis, the noise makes dozens of spurious extremes (measured 106).
  const auto raw = duet::find_peaks(c, only_extremes);
  EXPECT_GT(raw.size(), 30u);
  // A hysteresis of 0.5 is 10σ, far above any noise swing, and a quarter of the signal's.
  PeakParams hysteresis = only_extremes;
  hysteresis.min_prominence = 0.5;
  const auto clean = duet::find_peaks(c, hysteresis);
  ASSERT_EQ(clean.size(), 6u);
  for (std::size_t i = 0; i < clean.size(); ++i) {
    const Index truth = period / 4 + static_cast<Index>(i) * period / 2;  // 20, 60, 100, …
    EXPECT_EQ(clean[i].kind, i % 2 == 0 ? PeakKind::Maximum : PeakKind::Minimum);
    // Near a crest sin falls by δ²/2 at δ radians; two noise draws differ by at most ~6σ =
    // 0.3 here, so the noisy extreme lies within δ = √0.6 ≈ 0.77 rad ≈ 9.9 frames
    // (measured: at most 4 frames off, 24 for 20).
    EXPECT_LE(std::abs(clean[i].frame - truth), 10) << "extreme " << i;
  }
}

TEST(PeaksTest, HysteresisCountsAnExtremeLeftByAtLeastTheProminence) {
  const Vector c = channel({0.0, 5.0, 4.5, 6.0, 0.0});
  const PeakParams base{.endpoints = false, .turning_points = false};
  PeakParams p = base;
  p.min_prominence = 1.0;  // the dip 5 → 4.5 is too small: only the 6 counts
  expect_peaks(duet::find_peaks(c, p), c, {{3, PeakKind::Maximum}});
  p.min_prominence = 0.5;  // exactly the prominence: "at least" keeps it
  expect_peaks(duet::find_peaks(c, p), c,
               {{1, PeakKind::Maximum}, {2, PeakKind::Minimum}, {3, PeakKind::Maximum}});
}

TEST(PeaksTest, PlateausCountOnceAtTheirMiddle) {
  //                      0    1    2    3    4    5    6    7    8    9    10
  const Vector c = channel({0.0, 1.0, 2.0, 2.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0, 3.0});
  // The maximum plateau 2..4 has middle 3; the minimum plateau 6..9 the earlier middle, 7.
  // Between them the central differences at 4, 5, 6 are 1, 2, 1: the turning point is 5.
  expect_peaks(duet::find_peaks(c), c,
               {{0, PeakKind::Start}, {3, PeakKind::Maximum}, {5, PeakKind::TurningPoint},
                {7, PeakKind::Minimum}, {10, PeakKind::End}});
  // A plateau at the start is the Start, not an extreme.
  const Vector d = channel({1.0, 1.0, 1.0, 0.0, 2.0});
  expect_peaks(duet::find_peaks(d), d,
               {{0, PeakKind::Start}, {3, PeakKind::Minimum}, {4, PeakKind::End}});
}

TEST(PeaksTest, TurningPointTiesTakeTheMiddle) {
  // A triangle: the ramp 2..8 between the maximum at 2 and the minimum at 8 has equal
  // central differences at 3..7: the middle, 5.
  const Vector c = channel({0.0, 1.0, 2.0, 1.0, 0.0, -1.0, -2.0, -3.0, -4.0, -3.0});
  expect_peaks(duet::find_peaks(c), c,
               {{0, PeakKind::Start}, {2, PeakKind::Maximum}, {5, PeakKind::TurningPoint},
                {8, PeakKind::Minimum}, {9, PeakKind::End}});
}

TEST(PeaksTest, ConstantMonotonicAndShortChannelsHaveOnlyTheirEnds) {
  const Vector constant = Vector::Constant(10, 2.5);
  for (const double p : {0.0, 1.0})
    expect_peaks(duet::find_peaks(constant, {.min_prominence = p}), constant,
                 {{0, PeakKind::Start}, {9, PeakKind::End}});
  const Vector ramp = Vector::LinSpaced(20, -1.0, 3.0);
  expect_peaks(duet::find_peaks(ramp), ramp, {{0, PeakKind::Start}, {19, PeakKind::End}});
  const Vector one = channel({4.0});
  expect_peaks(duet::find_peaks(one), one, {{0, PeakKind::Start}});
  EXPECT_TRUE(duet::find_peaks(one, {.endpoints = false}).empty());
  const Vector two = channel({4.0, -1.0});
  expect_peaks(duet::find_peaks(two), two, {{0, PeakKind::Start}, {1, PeakKind::End}});
  const Vector three = channel({0.0, 1.0, 0.0});
  expect_peaks(duet::find_peaks(three), three,
               {{0, PeakKind::Start}, {1, PeakKind::Maximum}, {2, PeakKind::End}});
}

TEST(PeaksTest, ExtremesOfRandomTrajectoriesFormAZigZag) {
  for (const std::uint64_t seed : support::seeds) {
    const Vector c = support::trajectory(1, 500, seed).row(0).transpose();
    for (const double p : {0.0, 0.3}) {
      const auto points = duet::find_peaks(c, {.min_prominence = p});
      ASSERT_GE(points.size(), 2u);
      EXPECT_EQ(points.front().kind, PeakKind::Start);
      EXPECT_EQ(points.back().kind, PeakKind::End);
      std::vector<Peak> extremes;
      for (std::size_t i = 0; i < points.size(); ++i) {
        if (i > 0) {
          EXPECT_GT(points[i].frame, points[i - 1].frame) << "seed " << seed;
        }
        EXPECT_EQ(points[i].value, c[points[i].frame]);
        if (points[i].kind == PeakKind::Maximum || points[i].kind == PeakKind::Minimum)
          extremes.push_back(points[i]);
      }
      for (std::size_t i = 1; i < extremes.size(); ++i) {
        // Kinds alternate, each swing is at least the prominence, and each extreme is the
        // extreme of the channel between its two neighbours.
        EXPECT_NE(extremes[i].kind, extremes[i - 1].kind) << "seed " << seed;
        EXPECT_GE(std::abs(extremes[i].value - extremes[i - 1].value), p) << "seed " << seed;
        const Index from = extremes[i - 1].frame, to = extremes[i].frame;
        for (Index t = from; t <= to; ++t) {
          if (extremes[i].kind == PeakKind::Maximum) {
            EXPECT_LE(c[t], extremes[i].value);
            EXPECT_GE(c[t], extremes[i - 1].value);
          } else {
            EXPECT_GE(c[t], extremes[i].value);
            EXPECT_LE(c[t], extremes[i - 1].value);
          }
        }
      }
      // One turning point between every two consecutive extremes (they are never adjacent
      // frames here, as the trajectory's steps are random).
      std::size_t turning = 0;
      for (const Peak& q : points) turning += q.kind == PeakKind::TurningPoint ? 1u : 0u;
      std::size_t gaps = 0;
      for (std::size_t i = 1; i < extremes.size(); ++i)
        gaps += extremes[i].frame - extremes[i - 1].frame > 1 ? 1u : 0u;
      EXPECT_EQ(turning, gaps) << "seed " << seed;
    }
  }
}

TEST(PeaksTest, BadInputIsRejected) {
  EXPECT_TRUE(support::throws_with([] { duet::find_peaks(Vector()); },
                                   {"find_peaks", "channel is empty"}));
  Vector c = Vector::Zero(5);
  c[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(support::throws_with([&] { duet::find_peaks(c); },
                                   {"find_peaks", "channel[3] is nan", "finite"}));
  EXPECT_TRUE(support::throws_with(
      [] { duet::find_peaks(Vector::Zero(3), {.min_prominence = -0.1}); },
      {"find_peaks", "PeakParams::min_prominence is -0.1", ">= 0"}));
}

}  // namespace
}  // namespace peaks_test
