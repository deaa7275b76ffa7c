// Automatic choice of k (thesis 8.2) on a noisy swiss roll, where the default k already
// short-circuits the roll's layers.

#include <duet/data/manifolds.hpp>
#include <duet/reduce/isomap.hpp>
#include <duet/reduce/lle.hpp>
#include <duet/reduce/neighborhood_choice.hpp>

#include <support/support.hpp>

#include <cmath>
#include <vector>

namespace neighborhood_choice_test {
namespace {

using duet::Index;

const std::vector<Index> candidates = {4, 5, 6, 8, 10, 12, 16, 24, 32, 48};

// Noise 0.5 on a roll whose layers lie 2π apart: large neighbourhoods bridge the layers.
duet::ManifoldSample noisy_roll() { return duet::swiss_roll({.points = 800, .noise = 0.5, .seed = 3}); }

template <class R>
double unrolled(const R& reducer, const duet::ManifoldSample& roll) {
  return std::abs(duet::spearman(reducer.embedding().row(0).transpose(),
                                 roll.coordinates.row(0).transpose()));
}

TEST(ChooseK, IsomapPicksANeighbourhoodThatUnrollsTheNoisyRoll) {
  const duet::ManifoldSample roll = noisy_roll();
  const duet::NeighborhoodChoice choice =
      duet::choose_k<duet::Isomap>(roll.points, {.dimension = 2}, candidates);
  ASSERT_EQ(choice.scores.size(), candidates.size());
  EXPECT_EQ(choice.candidates, candidates);
  duet::Isomap chosen{{.k = choice.k, .dimension = 2}};
  chosen.fit(roll.points);
  duet::Isomap usual{{.k = 10, .dimension = 2}};
  usual.fit(roll.points);
  // Measured: k = 5 is chosen (ρ = 0.999); the default k = 10 short-circuits (ρ = 0.64).
  EXPECT_GT(unrolled(chosen, roll), 0.99);
  EXPECT_LT(unrolled(usual, roll), 0.9);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (std::isnan(choice.scores[i])) {
      EXPECT_FALSE(choice.failures[i].empty());  // a disconnected graph, named
      continue;
    }
    EXPECT_LE(choice.scores[i], choice.score + 1e-3);
  }
}

TEST(ChooseK, LlePicksBetterThanItsDefault) {
  const duet::ManifoldSample roll = noisy_roll();
  const duet::NeighborhoodChoice choice =
      duet::choose_k<duet::Lle>(roll.points, {.dimension = 2}, candidates);
  duet::Lle chosen{{.k = choice.k, .dimension = 2}};
  chosen.fit(roll.points);
  duet::Lle usual{{.k = 12, .dimension = 2}};
  usual.fit(roll.points);
  // Measured: k = 8 is chosen (ρ = 0.80, k = 6 would give 0.95); k = 12 gives 0.10.
  EXPECT_GT(unrolled(chosen, roll), 0.75);
  EXPECT_GT(unrolled(chosen, roll), unrolled(usual, roll) + 0.5);
}

TEST(ChooseK, RecordsFailedCandidatesAndThrowsWhenNoneFits) {
  duet::Matrix clusters(1, 40);
  for (Index i = 0; i < 40; ++i)
    clusters(0, i) = static_cast<double>(i % 20) + (i < 20 ? 0.0 : 1000.0);
  const std::vector<Index> small = {1, 2, 25};
  // k = 1 and 2 leave the two clusters apart (k = 1 splits them further); k = 25 reaches
  // across.
  const duet::NeighborhoodChoice choice =
      duet::choose_k<duet::Isomap>(clusters, {.dimension = 1}, small, {.neighbors = 5});
  EXPECT_EQ(choice.k, 25);
  EXPECT_TRUE(std::isnan(choice.scores[0]));
  EXPECT_TRUE(std::isnan(choice.scores[1]));
  EXPECT_NE(choice.failures[1].find("2 components with Params::k = 2"), std::string::npos)
      << choice.failures[1];
  EXPECT_TRUE(choice.failures[2].empty());
  const std::vector<Index> hopeless = {1, 2};
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::choose_k<duet::Isomap>(clusters, {.dimension = 1}, hopeless, {.neighbors = 5}); },
      {"choose_k", "no candidate k could be fitted", "k = 1:", "k = 2:"}));
}

TEST(ChooseK, RejectsBadSettings) {
  const duet::Matrix points = support::normal(3, 30, 2);
  const std::vector<Index> none;
  const std::vector<Index> some = {5};
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::choose_k<duet::Isomap>(points, {}, none); }, {"choose_k", "no candidate"}));
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::choose_k<duet::Isomap>(points, {}, some, {.neighbors = 15}); },
      {"neighbors is 15", "30 frames"}));
  EXPECT_TRUE(support::throws_with(
      [&] { (void)duet::choose_k<duet::Isomap>(points, {}, some, {.tolerance = -1.0}); },
      {"tolerance is -1"}));
}

}  // namespace
}  // namespace neighborhood_choice_test
