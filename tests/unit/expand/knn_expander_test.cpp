#include <duet/expand/knn_expander.hpp>
#include <duet/expand/neighbor_projector.hpp>

#include <support/support.hpp>

namespace knn_expander_test {
namespace {

TEST(KnnExpanderTest, ExactOnTrainingPoints) {
  const duet::Matrix low = support::normal(3, 200, 21);
  const duet::Matrix high = support::normal(12, 200, 22);  // unrelated: no smoothness helps
  duet::KnnExpander expander;
  expander.fit(low, high);
  auto state = expander.initial_state();
  duet::Vector x(12);
  for (duet::Index t = 0; t < low.cols(); ++t) {
    expander.expand(state, low.col(t), x);
    ASSERT_EQ(x, high.col(t)) << "training point " << t;
  }
}

TEST(KnnExpanderTest, ReconstructsALinearManifold) {
  // high = A·low + b: the expansion of any point inside the data is A·y + b. Exactness
  // needs the refinements that remove the regulariser's bias (off by default, see below).
  for (std::uint64_t seed : support::seeds) {
    const duet::Matrix low = support::normal(2, 500, seed);
    const duet::Matrix a = support::normal(9, 2, seed + 1);
    const duet::Vector b = support::normal(9, 1, seed + 2);
    const duet::Matrix high = (a * low).colwise() + b;
    duet::KnnExpander expander{{.refinements = 5}};
    expander.fit(low, high);
    auto state = expander.initial_state();
    const duet::Matrix queries = 0.8 * support::normal(2, 100, seed + 3);
    duet::Vector x(9);
    for (duet::Index q = 0; q < queries.cols(); ++q) {
      expander.expand(state, queries.col(q), x);
      const duet::Vector expected = a * queries.col(q) + b;
      ASSERT_TRUE(support::matrix_near(x, expected, 0.0, 1e-9)) << "seed " << seed << " query " << q;
    }
  }
}

TEST(KnnExpanderTest, WithoutRefinementTheRegulariserShows) {
  const duet::Matrix low = support::normal(2, 500, 3);
  const duet::Matrix high = 2.0 * low;
  duet::KnnExpander expander;  // refinements = 0 by default
  expander.fit(low, high);
  auto state = expander.initial_state();
  const duet::Vector q = (duet::Vector(2) << 0.3, -0.2).finished();
  duet::Vector x(2);
  expander.expand(state, q, x);
  EXPECT_GT((x - 2.0 * q).norm(), 1e-7);
  EXPECT_LT((x - 2.0 * q).norm(), 1e-2);
}

// Why refinement is off by default: a posture trajectory is a noisy curve, and a live query
// lies off it. The expansion should be the posture of the nearby curve, not an extrapolation
// through the neighbourhood's noise directions.
TEST(KnnExpanderTest, DefaultStaysCloseToANoisyCurveForQueriesOffIt) {
  const duet::Index n = 2000, d = 6;
  duet::Matrix clean(d, n);
  for (duet::Index t = 0; t < n; ++t)
    for (duet::Index c = 0; c < d; ++c)
      clean(c, t) = std::sin(0.007 * static_cast<double>(t * (c + 1)) + static_cast<double>(c));
  const duet::Matrix low = clean + 0.002 * support::normal(d, n, 3);  // sensor noise
  const duet::Matrix mix = support::normal(12, d, 4);
  const duet::Matrix high = mix * clean;
  const auto worst_error = [&](int refinements) {
    duet::KnnExpander expander{{.refinements = refinements}};
    expander.fit(low, high);
    auto state = expander.initial_state();
    duet::Vector x(12);
    double worst = 0.0;
    for (duet::Index t = 5; t < n - 5; t += 7) {
      const duet::Vector on_curve = 0.5 * (clean.col(t) + clean.col(t + 1));
      const duet::Vector query =
          on_curve + 0.02 * support::normal(d, 1, 100 + static_cast<std::uint64_t>(t));
      expander.expand(state, query, x);
      worst = std::max(worst, (x - mix * on_curve).norm());
    }
    return worst;
  };
  const double plain = worst_error(0), refined = worst_error(5);
  EXPECT_LT(plain, 0.3) << "refined " << refined;
  EXPECT_GT(refined, 1.5 * plain) << "plain " << plain;
}

TEST(KnnExpanderTest, CacheDoesNotChangeAnswers) {
  const duet::Matrix low = support::trajectory(4, 2000, 5);
  const duet::Matrix high = support::normal(6, 2000, 6);
  duet::KnnExpander cached, uncached{{.cache = 0}};
  cached.fit(low, high);
  uncached.fit(low, high);
  auto a = cached.initial_state();
  auto b = uncached.initial_state();
  const duet::Matrix queries = low + 0.01 * support::normal(4, 2000, 7);
  duet::Vector xa(6), xb(6);
  for (duet::Index t = 0; t < queries.cols(); ++t) {
    cached.expand(a, queries.col(t), xa);
    uncached.expand(b, queries.col(t), xb);
    ASSERT_TRUE(support::matrix_near(xa, xb, 1e-12, 1e-12)) << "frame " << t;
  }
  EXPECT_LT(a.cache.refreshes, 1000);
  EXPECT_EQ(b.cache.refreshes, 2000);
}

TEST(KnnExpanderTest, CopiesShareTheLearnedIndex) {
  const duet::Matrix low = support::normal(2, 50, 8);
  duet::KnnExpander expander{{.k = 4}};
  expander.fit(low, low);
  const duet::KnnExpander copy = expander;
  auto s1 = expander.initial_state();
  auto s2 = copy.initial_state();
  duet::Vector x1(2), x2(2);
  const duet::Vector q = (duet::Vector(2) << 0.1, 0.2).finished();
  expander.expand(s1, q, x1);
  copy.expand(s2, q, x2);
  EXPECT_EQ(x1, x2);
  EXPECT_EQ(copy.size(), 50);
}

TEST(KnnExpanderTest, RejectsBadInput) {
  EXPECT_TRUE(support::throws_with(
      [] {
        duet::KnnExpander e{{.k = 11}};
        e.fit(support::normal(2, 10, 1), support::normal(3, 10, 2));
      },
      {"KnnExpander::fit", "Params::k is 11 but there are only 10 training points"}));
  EXPECT_TRUE(support::throws_with([] { duet::KnnExpander{{.k = 0}}; },
                                   {"KnnExpander", "Params::k is 0"}));
  EXPECT_TRUE(support::throws_with([] { duet::KnnExpander{{.regularization = -1.0}}; },
                                   {"Params::regularization"}));
  EXPECT_TRUE(support::throws_with(
      [] { duet::KnnExpander{}.fit(support::normal(2, 10, 1), support::normal(3, 9, 2)); },
      {"10 points and frames 9"}));
  duet::Matrix nan = support::normal(2, 10, 1);
  nan(0, 0) = std::nan("");
  EXPECT_TRUE(support::throws_with(
      [&] { duet::KnnExpander{}.fit(nan, support::normal(3, 10, 2)); }, {"NaN or Inf"}));
}

TEST(NeighborProjectorTest, ProjectsTrainingFramesOntoTheirEmbedding) {
  const duet::Matrix frames = support::normal(20, 300, 9);  // wide: the brute-force path
  const duet::Matrix embedding = support::normal(2, 300, 10);
  duet::NeighborProjector projector;
  projector.fit(frames, embedding);
  auto state = projector.initial_state();
  duet::Vector y(2);
  for (duet::Index t = 0; t < 300; t += 7) {
    projector.project(state, frames.col(t), y);
    ASSERT_EQ(y, embedding.col(t));
  }
  EXPECT_EQ(projector.input_dimension(), 20);
  EXPECT_EQ(projector.dimension(), 2);
}

TEST(NeighborProjectorTest, ProjectsAFlatManifoldLinearly) {
  // Frames on a 2-D plane in 5-D, embedding = the plane's coordinates.
  const duet::Matrix coordinates = support::normal(2, 800, 11);
  const duet::Matrix basis = support::normal(5, 2, 12);
  const duet::Matrix frames = basis * coordinates;
  duet::NeighborProjector projector{{.refinements = 3}};
  projector.fit(frames, coordinates);
  auto state = projector.initial_state();
  duet::Vector y(2);
  const duet::Vector c = (duet::Vector(2) << 0.2, -0.4).finished();
  projector.project(state, basis * c, y);
  EXPECT_MATRIX_NEAR(y, c, 0.0, 1e-6);
}

}  // namespace
}  // namespace knn_expander_test
