// The live steps of a loaded model are checked to allocate nothing (EIGEN_RUNTIME_NO_MALLOC,
// which the test build defines).
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include <duet/data/arm_mirroring.hpp>
#include <duet/expand/knn_expander.hpp>
#include <duet/expand/linear_expander.hpp>
#include <duet/filter/joint_limits.hpp>
#include <duet/filter/smoothing.hpp>
#include <duet/map/esn.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/mlp.hpp>
#include <duet/map/windowed.hpp>
#include <duet/model/interaction_model.hpp>
#include <duet/model/serialization.hpp>
#include <duet/reduce/isomap.hpp>
#include <duet/reduce/lle.hpp>
#include <duet/reduce/manifold_sculpting.hpp>
#include <duet/reduce/pca.hpp>

#include <support/model_files.hpp>
#include <support/support.hpp>

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

namespace serialization_test {
namespace {

using support::Bytes;
using support::find_u64;
using support::put_u64;
using support::rechecksum;
using support::round_trip;
using support::same_bits;

// Runs a mapper over frames from a fresh state.
template <class M>
duet::Matrix run(const M& m, const duet::Matrix& x) {
  typename M::State s = m.initial_state();
  duet::Matrix y(m.output_dimension(), x.cols());
  for (duet::Index t = 0; t < x.cols(); ++t) m.step(s, x.col(t), y.col(t));
  return y;
}

template <class M>
void expect_mapper_round_trip(M m) {
  const std::vector<duet::Matrix> in = {support::trajectory(3, 80, 11), support::trajectory(3, 60, 12)};
  const std::vector<duet::Matrix> out = {support::trajectory(2, 80, 13), support::trajectory(2, 60, 14)};
  m.fit(in, out);
  const M loaded = round_trip(m);
  const duet::Matrix probe = support::trajectory(3, 50, 15);
  EXPECT_TRUE(same_bits(run(loaded, probe), run(m, probe))) << duet::detail::signature<M>();
}

duet::Linear small_linear() {
  const std::vector<duet::Matrix> in = {support::normal(2, 20, 21)};
  const std::vector<duet::Matrix> out = {support::normal(2, 20, 22)};
  duet::Linear linear;
  linear.fit(in, out);
  return linear;
}

TEST(SerializationTest, ReducersRoundTripBitForBit) {
  const duet::Matrix frames = support::trajectory(5, 70, 3);
  duet::Pca pca{{.dimension = 2}};
  pca.fit(frames);
  const duet::Pca pca2 = round_trip(pca);
  duet::Vector a(2), b(2);
  pca.project(frames.col(7), a);
  pca2.project(frames.col(7), b);
  EXPECT_TRUE(same_bits(a, b));
  duet::Lle lle{{.k = 8, .dimension = 2}};
  lle.fit(frames);
  EXPECT_TRUE(same_bits(round_trip(lle).embedding(), lle.embedding()));
  duet::Isomap iso{{.k = 8, .dimension = 2, .landmarks = 20}};
  iso.fit(frames);
  const duet::Isomap iso2 = round_trip(iso);
  EXPECT_TRUE(same_bits(iso2.embedding(), iso.embedding()));
  EXPECT_EQ(iso2.landmarks(), iso.landmarks());
  duet::ManifoldSculpting ms{{.k = 8, .dimension = 2, .max_iterations = 20}};
  ms.fit(frames);
  const duet::ManifoldSculpting ms2 = round_trip(ms);
  EXPECT_TRUE(same_bits(ms2.embedding(), ms.embedding()));
  EXPECT_EQ(ms2.report().iterations, ms.report().iterations);
  // An unfitted reducer round-trips too (its settings only).
  EXPECT_EQ(round_trip(duet::Lle{{.k = 5, .dimension = 3}}).params().k, 5);
}

TEST(SerializationTest, MappersRoundTripBitForBit) {
  expect_mapper_round_trip(duet::Linear{{.ridge = 1e-3}});
  expect_mapper_round_trip(duet::Windowed<duet::Linear>{{.window = 4}});
  expect_mapper_round_trip(duet::Mlp{{.hidden = {5}, .max_epochs = 30}});
  expect_mapper_round_trip(
      duet::Windowed<duet::Esn>{{.window = 2}, duet::Esn{{.reservoir = 30, .washout = 5, .search = {.candidates = 0}}}});
}

TEST(SerializationTest, ExpandersRoundTripBitForBit) {
  const duet::Matrix low = support::trajectory(2, 90, 5), high = support::trajectory(6, 90, 6);
  const duet::Matrix probe = support::trajectory(2, 30, 7);
  duet::KnnExpander knn{{.k = 5, .refinements = 2}};
  knn.fit(low, high);
  duet::LinearExpander lin;
  lin.fit(low, high);
  const auto expand_all = [&](const auto& e) {
    auto s = e.initial_state();
    duet::Matrix x(6, probe.cols());
    for (duet::Index t = 0; t < probe.cols(); ++t) e.expand(s, probe.col(t), x.col(t));
    return x;
  };
  EXPECT_TRUE(same_bits(expand_all(round_trip(knn)), expand_all(knn)));
  EXPECT_TRUE(same_bits(expand_all(round_trip(lin)), expand_all(lin)));
  duet::NeighborProjector projector{{.k = 4}};
  projector.fit(high, low);
  const duet::NeighborProjector p2 = round_trip(projector);
  auto s1 = projector.initial_state(), s2 = p2.initial_state();
  duet::Vector y1(2), y2(2);
  for (duet::Index t = 0; t < 20; ++t) {
    projector.project(s1, high.col(t), y1);
    p2.project(s2, high.col(t), y2);
    ASSERT_TRUE(same_bits(y1, y2)) << "frame " << t;
  }
}

using PcaModel = duet::InteractionModel<duet::Pca, duet::Windowed<duet::Linear>, duet::KnnExpander>;
using IsomapModel = duet::InteractionModel<duet::Isomap, duet::Mlp, duet::LinearExpander, duet::Pca>;

TEST(SerializationTest, ModelWithOutputFilterChainAnswersAsTheSavedOne) {
  const duet::Demonstration demo = duet::arm_mirroring({.frames = 120});
  // A joint map with a limit, a role binding and an exclusion, so every part of it is written.
  duet::JointMap body(duet::kinect_angle_channels());
  body.set_limit(5, {-0.2, 0.6, 2.0});
  body.bind(duet::Role::LeftShoulderRoll, 5, -1.0);
  body.exclude(0);
  PcaModel model{duet::Pca{}, duet::Windowed<duet::Linear>{{.window = 5}}, duet::KnnExpander{}};
  model.learn(demo, {.output = duet::MovingMean{{.window = 3}} |
                               duet::OneEuro{{.beta = 0.5}} |
                               duet::JointLimits{{.body = body, .frame_period = 0.05}}});
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "duet_serialization_test.duet";
  duet::save(model, path);
  const PcaModel loaded = duet::load<PcaModel>(path);
  std::filesystem::remove(path);
  EXPECT_EQ(duet::to_bytes(loaded), duet::to_bytes(model));
  const duet::Recording a = model.respond(demo.user), b = loaded.respond(demo.user);
  EXPECT_TRUE(same_bits(a.frames, b.frames));
  EXPECT_EQ(a.channels, b.channels);
  // The chain changes the output (else the test above would not see it): unfiltered, the
  // responder's channel 5 reaches 0.803 rad on this take (measured), above the 0.6 limit.
  EXPECT_LE(b.frames.row(5).maxCoeff(), 0.6);
  // Live, the loaded model (whose output chain is now the library's loaded chain) steps as
  // the original does, without allocating.
  auto live = model.session(), live2 = loaded.session();
  duet::Vector y1(24), y2(24);
  for (duet::Index t = 0; t < demo.user.size(); ++t) {
    live.step(demo.user.frames.col(t), y1);
    Eigen::internal::set_is_malloc_allowed(false);
    live2.step(demo.user.frames.col(t), y2);
    Eigen::internal::set_is_malloc_allowed(true);
    ASSERT_TRUE(same_bits(y1, y2)) << "frame " << t;
  }
}

TEST(SerializationTest, NeighbourProjectedModelRoundTripsLive) {
  const duet::Demonstration demo = duet::arm_mirroring({.frames = 100});
  IsomapModel model{duet::Isomap{{.k = 8, .dimension = 2}}, duet::Mlp{{.max_epochs = 40}},
                    duet::LinearExpander{}, duet::Pca{{.dimension = 2}}};
  model.learn(demo);
  const IsomapModel loaded = round_trip(model);
  auto s1 = model.session(), s2 = loaded.session();
  duet::Vector y1(model.responder_dimension()), y2(model.responder_dimension());
  for (duet::Index t = 0; t < demo.user.size(); ++t) {
    s1.step(demo.user.frames.col(t), y1);
    s2.step(demo.user.frames.col(t), y2);
    ASSERT_TRUE(same_bits(y1, y2)) << "frame " << t;
  }
  // A file of one composition is refused as another, naming both signatures.
  const Bytes bytes = duet::to_bytes(model);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PcaModel>(bytes, "model.duet"); },
      {"model.duet: byte 24", "InteractionModel<Isomap,Mlp,LinearExpander,Pca>",
       "expected InteractionModel<Pca,Windowed<Linear>,KnnExpander,Pca>"}));
}

TEST(SerializationTest, EveryTruncationIsAFormatError) {
  const Bytes bytes = duet::to_bytes(small_linear());
  // 8 magic + 4 version + 4 flags + 8 + 6 signature + 8 length + payload + 8 checksum; the
  // payload is ridge (8) + grid (8) + 2×2 weights (16 + 32) + 2 biases (16 + 16) + λ (8) +
  // errors (8) = 112 bytes.
  ASSERT_EQ(bytes.size(), 38U + 112U + 8U);
  for (std::size_t n = 0; n < bytes.size(); ++n)
    ASSERT_THROW((void)duet::from_bytes<duet::Linear>(std::span(bytes).first(n)), duet::FormatError)
        << "prefix of " << n << " bytes";
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Linear>(std::span(bytes).first(100)); },
      {"<memory>: byte 30", "payload length 112", "truncated"}));
}

TEST(SerializationTest, HeaderProblemsAreFormatErrors) {
  const Bytes good = duet::to_bytes(small_linear());
  Bytes b = good;
  b[0] = 'X';
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Linear>(b); }, {"byte 0", "magic number"}));
  b = good;
  b[8] = 2;
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Linear>(b); }, {"byte 8", "format version 2 (expected 3)"}));
  b = good;
  put_u64(b, 30, std::uint64_t{1} << 60);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Linear>(b); }, {"byte 30", "payload length 1152921504606846976"}));
  b = good;
  b[60] ^= 1;  // a bit of the weights
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Linear>(b); }, {"checksum mismatch", "byte 150"}));
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Pca>(good); }, {"holds a Linear (expected Pca)"}));
  EXPECT_TRUE(support::throws_with<duet::Error>(
      [] { (void)duet::load<duet::Linear>("/nonexistent/dir/model.duet"); },
      {"cannot open \"/nonexistent/dir/model.duet\""}));
}

TEST(SerializationTest, PayloadProblemsAreFormatErrorsBeforeAllocating) {
  const duet::Linear linear = small_linear();
  const Bytes good = duet::to_bytes(linear);
  const std::size_t w00 = find_u64(good, std::bit_cast<std::uint64_t>(linear.weights()(0, 0)));
  ASSERT_NE(w00, std::string::npos);
  // NaN where a number is required, with a valid checksum so the NaN check itself fires.
  Bytes b = good;
  put_u64(b, w00, std::bit_cast<std::uint64_t>(std::numeric_limits<double>::quiet_NaN()));
  rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Linear>(b, "m.duet"); },
      {"m.duet: byte " + std::to_string(w00), "matrix entry (0, 0)", "expected a finite number"}));
  // 2^60 rows: 2^63 bytes would be needed, far beyond any memory; refused before resizing.
  b = good;
  put_u64(b, w00 - 16, std::uint64_t{1} << 60);
  rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Linear>(b); },
      {"byte " + std::to_string(w00 - 16), "1152921504606846976×2 matrix needs more than"}));
  // Sizes that disagree: 1 bias for 2 weight rows.
  b = good;
  const std::size_t bias_rows = w00 + 32;  // after the 2×2 weights
  put_u64(b, bias_rows, 1);
  rechecksum(b);
  EXPECT_THROW((void)duet::from_bytes<duet::Linear>(b), duet::FormatError);
  // A settings field the constructor rejects: ridge −1 (the first payload field, byte 38);
  // the settings are checked once read, after the 8-byte ridge and the 8-byte empty grid.
  b = good;
  put_u64(b, 38, std::bit_cast<std::uint64_t>(-1.0));
  rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Linear>(b); }, {"byte 54", "Params::ridge is -1"}));
}

struct Halve : duet::Pipeable {  // a user's frame filter, unknown to model files
  void prepare(duet::Index) {}
  void reset() noexcept {}
  void apply(duet::FrameOut x) noexcept { x *= 0.5; }
};

TEST(SerializationTest, FiltersRoundTripAndUnknownOnesAreRefused) {
  using Chain = duet::FilterChain<duet::MovingMean, duet::OneEuro>;
  const Chain chain = duet::MovingMean{{.window = 4}} | duet::OneEuro{{.rate_hz = 30}};
  const Chain loaded = round_trip(chain);
  EXPECT_EQ(std::get<0>(loaded.stages()).params().window, 4);
  EXPECT_EQ(std::get<1>(loaded.stages()).params().rate_hz, 30.0);
  EXPECT_EQ(duet::detail::signature<Chain>(), "FilterChain<MovingMean,OneEuro>");
  // Inside an AnyFrameFilter the chain reads back as the library's loaded chain; it filters
  // a trajectory exactly as the original does and writes the same bytes.
  const duet::AnyFrameFilter any = chain;
  const duet::AnyFrameFilter any2 = round_trip(any);
  duet::Recording r;
  r.frames = support::trajectory(3, 40, 9);
  EXPECT_TRUE(same_bits(duet::filter_trajectory(any2, r).frames, duet::filter_trajectory(chain, r).frames));
  const duet::AnyFrameFilter user = duet::MovingMean{} | Halve{};
  EXPECT_TRUE(support::throws_with<duet::InvalidArgument>(
      [&] { (void)duet::to_bytes(user); }, {"AnyFrameFilter", "Halve", "cannot hold"}));
  // An unknown tag is refused with its offset: the payload, whose first field is the tag,
  // starts after 24 header bytes, the 14-byte signature "AnyFrameFilter" and the 8-byte
  // payload length (24 + 14 + 8 = 46); the tag's characters follow its 8-byte length.
  Bytes b = duet::to_bytes(duet::AnyFrameFilter{duet::OneEuro{}});
  b[46 + 8] = 'X';  // "OneEuro" → "XneEuro"
  rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::AnyFrameFilter>(b); },
      {"byte 46", "unknown frame filter \"XneEuro\"",
       "(expected JointLimits, MovingMean, OneEuro or FilterChain)"}));
}

// An empty Vector is 0×1: its fixed column count is not a size to bound by the bytes left, so
// it reads back even as the last field (it was refused before, found by the filter tests).
TEST(SerializationTest, AnEmptyVectorReadsBackAsTheLastField) {
  std::vector<std::uint8_t> bytes;
  duet::detail::Writer writer(bytes);
  const duet::Vector empty(0);
  writer(empty);
  ASSERT_EQ(bytes.size(), 16u);  // row and column counts, no entries
  duet::detail::Reader reader(bytes, "<memory>");
  duet::Vector back = duet::Vector::Ones(3);
  reader(back);
  EXPECT_EQ(back.size(), 0);
  // A dynamic-size empty matrix still has its other size bounded: 0 × 2^40 in 16 bytes fails.
  std::vector<std::uint8_t> huge;
  duet::detail::Writer huge_writer(huge);
  huge_writer(std::uint64_t{0}, std::uint64_t{1} << 40);
  duet::detail::Reader bad(huge, "<memory>");
  duet::Matrix m;
  EXPECT_TRUE(support::throws_with<duet::FormatError>([&] { bad(m); }, {"size beyond"}));
}

}  // namespace
}  // namespace serialization_test
