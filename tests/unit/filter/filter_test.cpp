#include <duet/filter/filter.hpp>
#include <duet/robot/joint_map.hpp>

#include <support/support.hpp>

#include <gtest/gtest.h>

#include <tuple>
#include <type_traits>

namespace filter_test {
namespace {

// A frame filter with state: adds the number of frames seen since the last reset.
struct Counter : duet::Pipeable {
  duet::Index seen = 0;
  duet::Index dim = -1;
  void prepare(duet::Index d) { dim = d; }
  void reset() noexcept { seen = 0; }
  void apply(duet::FrameOut x) noexcept { x.array() += static_cast<double>(++seen); }
};
// Doubles every value.
struct Twice : duet::Pipeable {
  void prepare(duet::Index) {}
  void reset() noexcept {}
  void apply(duet::FrameOut x) noexcept { x *= 2.0; }
};
// A trajectory filter: adds `offset` to channel 0.
struct Offset : duet::Pipeable {
  double offset = 1.0;
  [[nodiscard]] duet::Recording apply(const duet::Recording& r) const {
    duet::Recording out = r;
    out.frames.row(0).array() += offset;
    return out;
  }
};
// A posture filter: scales the points.
struct Scale : duet::Pipeable {
  double factor = 2.0;
  [[nodiscard]] duet::Matrix apply(const duet::Matrix& p) const { return factor * p; }
};
// Not a frame filter: apply may throw.
struct Loud : duet::Pipeable {
  void prepare(duet::Index) {}
  void reset() noexcept {}
  void apply(duet::FrameOut) {}
};

static_assert(duet::FrameFilter<Counter> && duet::FrameFilter<Twice>);
static_assert(!duet::FrameFilter<Loud>, "apply must be noexcept");
static_assert(duet::TrajectoryFilter<Offset> && !duet::FrameFilter<Offset>);
static_assert(duet::PostureFilter<Scale> && !duet::TrajectoryFilter<Scale>);
static_assert(duet::FrameFilter<duet::AnyFrameFilter>);
static_assert(duet::TrajectoryFilter<duet::AnyTrajectoryFilter>);
static_assert(duet::PostureFilter<duet::AnyPostureFilter>);

template <class A, class B>
concept Pipes = requires(A a, B b) { a | b; };
static_assert(Pipes<Counter, Twice> && Pipes<Offset, Offset> && Pipes<Scale, Scale>);
static_assert(!Pipes<Counter, Offset>, "a frame filter and a trajectory filter do not compose");
static_assert(!Pipes<Offset, Scale>);

duet::Recording ramp(duet::Index channels, duet::Index frames) {
  duet::Recording r;
  r.frames.resize(channels, frames);
  for (duet::Index t = 0; t < frames; ++t)
    for (duet::Index c = 0; c < channels; ++c)
      r.frames(c, t) = static_cast<double>(c) + 0.1 * static_cast<double>(t);
  return r;
}

TEST(FilterTest, FrameChainsFlattenAndRunInOrder) {
  auto chain = Counter{} | Twice{} | Counter{};
  static_assert(std::is_same_v<decltype(chain), duet::FilterChain<Counter, Twice, Counter>>);
  static_assert(duet::FrameFilter<decltype(chain)>);
  chain.prepare(2);
  EXPECT_EQ(std::get<0>(chain.stages()).dim, 2);
  duet::Vector x = duet::Vector::Zero(2);
  chain.apply(x);  // (0 + 1) * 2 + 1
  EXPECT_EQ(x[0], 3.0);
  chain.apply(x);  // (3 + 2) * 2 + 2
  EXPECT_EQ(x[1], 12.0);
  chain.reset();
  x.setZero();
  chain.apply(x);
  EXPECT_EQ(x[0], 3.0);
}

TEST(FilterTest, TrajectoryAndPostureChainsRunInOrder) {
  const auto chain = Offset{{}, 1.0} | Offset{{}, 2.5};
  static_assert(std::is_same_v<std::remove_const_t<decltype(chain)>,
                               duet::TrajectoryChain<Offset, Offset>>);
  const duet::Recording r = ramp(2, 4);
  const duet::Recording out = chain.apply(r);
  EXPECT_EQ(out.frames(0, 3), r.frames(0, 3) + 3.5);
  EXPECT_EQ(out.frames(1, 3), r.frames(1, 3));
  const auto posture = Scale{{}, 2.0} | Scale{{}, 3.0};
  EXPECT_EQ(posture.apply(duet::Matrix::Ones(2, 2)), 6.0 * duet::Matrix::Ones(2, 2));
}

TEST(FilterTest, AnyFrameFilterClonesItsStateAndEmptyIsTheIdentity) {
  duet::AnyFrameFilter a = Counter{};
  a.prepare(1);
  duet::Vector x = duet::Vector::Zero(1);
  a.apply(x);  // seen = 1
  duet::AnyFrameFilter b = a;  // copies seen = 1
  x.setZero();
  b.apply(x);
  EXPECT_EQ(x[0], 2.0);
  x.setZero();
  a.apply(x);  // a's own count is untouched by b
  EXPECT_EQ(x[0], 2.0);
  duet::AnyFrameFilter identity;
  EXPECT_TRUE(identity.empty());
  x.setConstant(5.0);
  identity.apply(x);
  EXPECT_EQ(x[0], 5.0);
  // Any holders compose too.
  duet::AnyFrameFilter both = duet::AnyFrameFilter(Twice{}) | duet::AnyFrameFilter(Twice{});
  both.prepare(1);
  both.apply(x);
  EXPECT_EQ(x[0], 20.0);
}

TEST(FilterTest, AnyTrajectoryAndPostureFiltersHoldOrPassThrough) {
  const duet::Recording r = ramp(2, 3);
  EXPECT_EQ(duet::AnyTrajectoryFilter{}.apply(r).frames, r.frames);
  EXPECT_EQ(duet::AnyTrajectoryFilter(Offset{{}, 1.0}).apply(r).frames(0, 0), 1.0);
  EXPECT_EQ(duet::AnyPostureFilter{}.apply(r.frames), r.frames);
  EXPECT_EQ(duet::AnyPostureFilter(Scale{}).apply(r.frames), 2.0 * r.frames);
}

TEST(FilterTest, FilterTrajectoryRunsAFreshCopyOverEveryFrame) {
  Counter counter;
  counter.seen = 100;  // the caller's state is neither used nor changed
  const duet::Recording out = duet::filter_trajectory(counter, ramp(1, 3));
  EXPECT_EQ(out.frames(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(out.frames(0, 2), 0.2 + 3.0);
  EXPECT_EQ(counter.seen, 100);
}

TEST(FilterTest, FinishRestoresExcludedChannelsAndClampsTheRest) {
  duet::JointMap body({"a", "b", "c"});
  body.set_limit(0, {-1.0, 1.0});
  body.set_limit(1, {-1.0, 1.0});
  body.exclude(1);
  duet::Recording original = ramp(3, 2);
  original.frames(1, 1) = 5.0;  // outside, but excluded: stays
  duet::Recording filtered = original;
  filtered.frames.array() += 10.0;
  duet::detail::finish_joint_filter(original, filtered, body);
  EXPECT_EQ(filtered.frames(0, 0), 1.0);                 // clamped
  EXPECT_EQ(filtered.frames.row(1), original.frames.row(1));  // bit for bit
  EXPECT_EQ(filtered.frames(2, 1), original.frames(2, 1) + 10.0);  // unbounded
  // An empty body changes nothing.
  duet::Recording free = original;
  free.frames.array() += 10.0;
  const duet::Matrix before = free.frames;
  duet::detail::finish_joint_filter(original, free, duet::JointMap{});
  EXPECT_EQ(free.frames, before);
}

TEST(FilterTest, RequireBodyNamesTheMismatch) {
  const duet::JointMap body({"a", "b"});
  duet::Recording r = ramp(3, 2);
  EXPECT_TRUE(support::throws_with([&] { duet::detail::require_body(r, body, "F::apply"); },
                                   {"F::apply", "3 channels", "has 2"}));
  r = ramp(2, 2);
  r.channels = {"a", "x"};
  EXPECT_TRUE(support::throws_with([&] { duet::detail::require_body(r, body, "F::apply"); },
                                   {"channel 1", "\"x\"", "\"b\""}));
  r.channels = {"a", "b"};
  EXPECT_NO_THROW(duet::detail::require_body(r, body, "F::apply"));
  EXPECT_NO_THROW(duet::detail::require_body(ramp(7, 2), duet::JointMap{}, "F::apply"));
}

}  // namespace
}  // namespace filter_test
