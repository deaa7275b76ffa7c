// Model files for the trajectory and posture filters: every filter, chain and holder writes
// its settings and reads them back through its own constructor, so the loaded filter's
// output equals the original's bit for bit and it writes the same bytes.

#include <duet/data/defense.hpp>
#include <duet/model/serialization.hpp>

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <support/model_files.hpp>
#include <support/support.hpp>

namespace filter_serialization_test {
namespace {

using support::Bytes;
using support::rechecksum;
using support::round_trip;
using support::same_bits;

// Replaces the only occurrence of the double `from` in the bytes by `to` (the settings use
// values chosen to occur once) and repairs the checksum.
void patch_double(Bytes& bytes, double from, double to) {
  const auto a = std::bit_cast<std::uint64_t>(from);
  std::size_t found = 0, at = 0;
  for (std::size_t i = 0; i + 8 <= bytes.size(); ++i)
    if (support::get_u64(bytes, i) == a) ++found, at = i;
  ASSERT_EQ(found, 1U) << "the value " << from << " should occur once";
  support::put_u64(bytes, at, std::bit_cast<std::uint64_t>(to));
  rechecksum(bytes);
}

// The Nao's map with HeadYaw excluded: every filter must keep that channel bit for bit.
duet::JointMap body() {
  duet::JointMap m = duet::nao_joint_map();
  m.exclude(duet::Role::HeadYaw);
  return m;
}

// 80 frames (4 s) of the defense scenario's responder: the Nao's 26 named channels.
const duet::Recording& take() {
  static const duet::Recording r = duet::defense({.frames = 80}).responder;
  return r;
}

// A filter of the user's own, which no model file can hold.
struct Mine : duet::Pipeable {
  [[nodiscard]] duet::Recording apply(const duet::Recording& r) const { return r; }
  [[nodiscard]] duet::Matrix apply(const duet::Matrix& p) const { return p; }
};

// The filter and its holder both round-trip; outputs equal the original's bit for bit, and
// the filter changes the take (so equality is not trivially the input's).
template <class F>
void expect_trajectory_round_trip(const F& f) {
  SCOPED_TRACE(duet::detail::signature<F>());
  const F loaded = round_trip(f);
  const duet::Recording out = f.apply(take());
  EXPECT_TRUE(same_bits(loaded.apply(take()).frames, out.frames));
  EXPECT_FALSE(same_bits(out.frames, take().frames)) << "the filter should change the take";
  const duet::AnyTrajectoryFilter any = f;
  EXPECT_TRUE(same_bits(round_trip(any).apply(take()).frames, out.frames));
}

TEST(FilterSerializationTest, EveryTrajectoryFilterRoundTrips) {
  ASSERT_EQ(take().dimension(), 26);
  expect_trajectory_round_trip(duet::Denoise{{.body = body(), .lambda = 0.0123}});
  // λ = −∞ is a valid "choose by GCV", so it is written as a raw double and kept.
  const duet::Denoise gcv{{.body = body(), .lambda = -std::numeric_limits<double>::infinity()}};
  EXPECT_EQ(round_trip(gcv).params().lambda, -std::numeric_limits<double>::infinity());
  expect_trajectory_round_trip(duet::Arcs{
      {.body = body(),
       .spline = {.kind = duet::SplineKind::Clamped, .start_slope = 0.1, .end_slope = -0.2},
       .peaks = {.endpoints = true, .turning_points = false, .min_prominence = 0.01}}});
  expect_trajectory_round_trip(duet::Anticipation{
      {.body = body(), .search_seconds = 1.5, .amount = 0.4, .back_fraction = 0.25,
       .key_fraction = 0.8}});
  const duet::SecondaryAction secondary{
      {.body = body(),
       .source = duet::defense({.frames = 60, .seed = 3}).responder,
       .roles = {duet::Role::LeftShoulderPitch, duet::Role::LeftElbowRoll},
       .influence = 0.5, .start_seconds = 0.5, .blend_seconds = 0.4, .decay_seconds = 1.0}};
  expect_trajectory_round_trip(secondary);
  const duet::SecondaryAction secondary2 = round_trip(secondary);
  EXPECT_TRUE(same_bits(secondary2.params().source.frames, secondary.params().source.frames));
  EXPECT_EQ(secondary2.params().source.channels, secondary.params().source.channels);
  EXPECT_EQ(secondary2.channels(), secondary.channels());
  expect_trajectory_round_trip(duet::Sadness{
      {.body = body(), .head_pitch_offset = 0.2, .head_sway_amplitude = 0.05,
       .smoothing_lambda = 0.002, .max_knot_gap = 0.3, .seed = 5}});
  expect_trajectory_round_trip(duet::Happiness{
      {.body = body(), .head_pitch_weight = 0.5, .straighten = 0.7, .smooth = false}});
  duet::Anger::Params angry{.body = body(), .factor = 1.8, .max_gain = 5.0};
  angry.planted = {duet::Role::LeftHipPitch, duet::Role::RightHipPitch};
  expect_trajectory_round_trip(duet::Anger{angry});
  EXPECT_EQ(round_trip(duet::Anger{angry}).params().planted, angry.planted);
}

TEST(FilterSerializationTest, ChainsAndHoldersRoundTrip) {
  const auto chain = duet::Denoise{{.body = body(), .lambda = 0.01}} |
                     duet::Anticipation{{.body = body(), .amount = 0.5}} |
                     duet::Sadness{{.body = body(), .seed = 9}};
  using Chain = decltype(chain);
  EXPECT_EQ(duet::detail::signature<Chain>(), "TrajectoryChain<Denoise,Anticipation,Sadness>");
  const duet::Recording out = chain.apply(take());
  EXPECT_TRUE(same_bits(round_trip(chain).apply(take()).frames, out.frames));
  // Inside a holder the chain reads back as the registry's loaded chain: the same stages in
  // the same order, so the same output and the same bytes.
  const duet::AnyTrajectoryFilter any = chain;
  const duet::AnyTrajectoryFilter any2 = round_trip(any);
  EXPECT_TRUE(same_bits(any2.apply(take()).frames, out.frames));
  // A chain of holders (what a filter config file builds) nests, and so does a holder of it.
  const duet::AnyTrajectoryFilter nested = any2 | duet::AnyTrajectoryFilter(duet::Happiness{});
  EXPECT_TRUE(same_bits(round_trip(nested).apply(take()).frames, nested.apply(take()).frames));
  EXPECT_TRUE(round_trip(duet::AnyTrajectoryFilter{}).empty());

  duet::Vector centre(3);
  centre << 0.1, -0.2, 0.3;
  const duet::Exaggeration ex{{.factor = 1.7, .centre = centre}};
  const duet::Matrix points = support::trajectory(3, 30, 4);
  EXPECT_TRUE(same_bits(round_trip(ex).apply(points), ex.apply(points)));
  EXPECT_TRUE(same_bits(round_trip(ex).params().centre, centre));
  const auto posture = ex | duet::Exaggeration{{.factor = 0.6}};
  EXPECT_EQ(duet::detail::signature<decltype(posture)>(), "PostureChain<Exaggeration,Exaggeration>");
  EXPECT_TRUE(same_bits(round_trip(posture).apply(points), posture.apply(points)));
  const duet::AnyPostureFilter any_posture = posture;
  EXPECT_TRUE(same_bits(round_trip(any_posture).apply(points), posture.apply(points)));
  EXPECT_FALSE(same_bits(posture.apply(points), points));
  EXPECT_TRUE(round_trip(duet::AnyPostureFilter{}).empty());
}

TEST(FilterSerializationTest, BadSettingsAndUserFiltersAreRefused) {
  // back_fraction 1.5 is outside (0, 1): the constructor's message, as a FormatError.
  Bytes b = duet::to_bytes(duet::Anticipation{{.body = body(), .back_fraction = 0.2345}});
  patch_double(b, 0.2345, 1.5);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Anticipation>(b); },
      {"<memory>", "Params::back_fraction is 1.5"}));
  // The same through a holder, on Anger's factor (must be >= 1).
  b = duet::to_bytes(duet::AnyTrajectoryFilter{duet::Anger{{.body = body(), .factor = 1.2345}}});
  patch_double(b, 1.2345, 0.5);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::AnyTrajectoryFilter>(b); }, {"Params::factor is 0.5"}));
  // A posture holder: Exaggeration's factor must be > 0.
  b = duet::to_bytes(duet::AnyPostureFilter{duet::Exaggeration{{.factor = 2.345}}});
  patch_double(b, 2.345, -1.0);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::AnyPostureFilter>(b); }, {"Params::factor is -1"}));
  // An unknown tag: the payload starts after 24 header bytes, the 19-byte signature
  // "AnyTrajectoryFilter" and the 8-byte payload length (51); the tag's text follows its
  // 8-byte length.
  b = duet::to_bytes(duet::AnyTrajectoryFilter{duet::Denoise{}});
  b[51 + 8] = 'X';  // "Denoise" → "Xenoise"
  rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::AnyTrajectoryFilter>(b); },
      {"byte 51", "unknown trajectory filter \"Xenoise\"",
       "(expected Denoise, Arcs, Anticipation, SecondaryAction, Sadness, Happiness, Anger or "
       "TrajectoryChain)"}));
  // The same in a posture holder: 24 header bytes, "AnyPostureFilter" (16), the length (8).
  b = duet::to_bytes(duet::AnyPostureFilter{duet::Exaggeration{{.factor = 2.0}}});
  b[48 + 8] = 'X';  // "Exaggeration" → "Xxaggeration"
  rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::AnyPostureFilter>(b); },
      {"byte 48", "unknown posture filter \"Xxaggeration\"",
       "(expected Exaggeration or PostureChain)"}));
  // A chain's stage count beyond what the bytes left could hold: after the header (48 bytes,
  // as above), the tag "PostureChain" (8 + 12 bytes), the u32 count.
  b = duet::to_bytes(duet::AnyPostureFilter{duet::Exaggeration{} | duet::Exaggeration{}});
  b[48 + 20 + 3] = 0x7f;  // the count's high byte: 2 → 2 130 706 434
  rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::AnyPostureFilter>(b); },
      {"byte 68", "filter chain has 2130706434 stages but only"}));
  // Holders nested deeper than the reader allows (each holder of a chain is one level).
  duet::AnyPostureFilter deep = duet::Exaggeration{};
  for (int i = 0; i < duet::detail::Reader::max_depth; ++i)
    deep = duet::AnyPostureFilter{deep | duet::Exaggeration{}};
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::AnyPostureFilter>(duet::to_bytes(deep)); },
      {"filters nested deeper than 32 levels"}));
  // A user's filter, alone or inside a chain in a holder, cannot be written.
  const duet::AnyTrajectoryFilter mine = Mine{};
  EXPECT_TRUE(support::throws_with<duet::InvalidArgument>(
      [&] { (void)duet::to_bytes(mine); },
      {"AnyTrajectoryFilter: the filter held is ", "Mine", "cannot hold",
       "(expected Denoise, Arcs, Anticipation, SecondaryAction, Sadness, Happiness, Anger or a "
       "TrajectoryChain of them)"}));
  const duet::AnyTrajectoryFilter chained = duet::Denoise{} | Mine{};
  EXPECT_TRUE(support::throws_with<duet::InvalidArgument>(
      [&] { (void)duet::to_bytes(chained); }, {"AnyTrajectoryFilter", "Mine"}));
  const duet::AnyPostureFilter mine_posture = Mine{};
  EXPECT_TRUE(support::throws_with<duet::InvalidArgument>(
      [&] { (void)duet::to_bytes(mine_posture); },
      {"AnyPostureFilter: the filter held is ", "Mine", "cannot hold",
       "(expected Exaggeration or a PostureChain of them)"}));
}

}  // namespace
}  // namespace filter_serialization_test
