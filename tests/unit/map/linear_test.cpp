#include <duet/map/linear.hpp>

#include <support/support.hpp>

#include <vector>

namespace linear_test {
namespace {

TEST(LinearTest, RecoversAnAffineMapExactly) {
  const duet::Matrix w = support::normal(3, 4, 31);
  const duet::Vector b = support::normal(3, 1, 32);
  std::vector<duet::Matrix> in = {support::normal(4, 50, 33), support::normal(4, 30, 34)};
  std::vector<duet::Matrix> out;
  for (const duet::Matrix& x : in) out.push_back((w * x).colwise() + b);
  duet::Linear linear;
  linear.fit(in, out);
  EXPECT_MATRIX_NEAR(linear.weights(), w, 0.0, 1e-10);
  EXPECT_MATRIX_NEAR(linear.bias(), b, 0.0, 1e-10);
  duet::Linear::State state = linear.initial_state();
  duet::Vector y(3);
  linear.step(state, in[1].col(3), y);
  EXPECT_MATRIX_NEAR(y, out[1].col(3), 0.0, 1e-10);
}

TEST(LinearTest, CollinearInputsGetTheMinimumNormSolution) {
  duet::Matrix x = support::normal(2, 40, 35);
  x.row(1) = x.row(0);  // perfectly collinear
  const duet::Matrix y = 2.0 * x.row(0);
  duet::Linear linear;
  const std::vector<duet::Matrix> in = {x}, out = {y};
  linear.fit(in, out);
  EXPECT_NEAR(linear.weights()(0, 0), 1.0, 1e-10);
  EXPECT_NEAR(linear.weights()(0, 1), 1.0, 1e-10);
}

TEST(LinearTest, RidgeShrinksTheWeightsButNotTheBias) {
  const duet::Matrix x = support::normal(1, 200, 36);
  const duet::Matrix y = (3.0 * x).array() + 5.0;
  const std::vector<duet::Matrix> in = {x}, out = {y};
  duet::Linear plain, ridge{{.ridge = 1.0}};
  plain.fit(in, out);
  ridge.fit(in, out);
  const double sxx = (x.array() - x.mean()).square().sum();
  // Closed form of the penalised slope: 3·Sxx / (Sxx + λ·T).
  EXPECT_NEAR(ridge.weights()(0, 0), 3.0 * sxx / (sxx + 200.0), 1e-10);
  EXPECT_NEAR(ridge.bias()[0], y.mean() - ridge.weights()(0, 0) * x.mean(), 1e-10);
  EXPECT_NEAR(plain.weights()(0, 0), 3.0, 1e-10);
}

TEST(LinearTest, RejectsBadInput) {
  EXPECT_TRUE(support::throws_with([] { duet::Linear{{.ridge = -1.0}}; }, {"Params::ridge is -1"}));
  const std::vector<duet::Matrix> a = {support::normal(2, 10, 1)};
  const std::vector<duet::Matrix> b = {support::normal(2, 9, 1)};
  EXPECT_TRUE(support::throws_with([&] { duet::Linear{}.fit(a, b); },
                                   {"Linear::fit", "10 input frames and 9 output frames"}));
  const std::vector<duet::Matrix> none;
  EXPECT_TRUE(support::throws_with([&] { duet::Linear{}.fit(none, none); }, {"no sequences"}));
}

// Two sequences per "person": a map y = W·x + noise whose noise makes small λ overfit when
// inputs are many and frames few; grouped cross-validation picks a λ whose held-out error is
// the grid's smallest, and the final fit equals a plain ridge fit with that λ.
TEST(LinearTest, GroupedCrossValidationPicksTheBestHeldOutRidge) {
  const duet::Matrix w = support::normal(2, 30, 41);
  std::vector<duet::Matrix> in, out;
  for (std::uint64_t s = 0; s < 4; ++s) {
    in.push_back(support::normal(30, 40, 50 + s));
    out.push_back(w * in.back() + 3.0 * support::normal(2, 40, 60 + s));
  }
  const std::vector<double> grid = {1e-6, 1e-3, 1e-1, 1.0, 10.0, 1e3};
  duet::Linear cv{{.ridge_grid = grid}};
  cv.fit(in, out);
  ASSERT_EQ(cv.validation_errors().size(), grid.size());
  // Recompute every fold by brute force: fit plain ridge on three sequences, score the fourth.
  std::vector<double> errors(grid.size(), 0.0);
  for (std::size_t held = 0; held < in.size(); ++held) {
    std::vector<duet::Matrix> xi, yi;
    for (std::size_t i = 0; i < in.size(); ++i)
      if (i != held) {
        xi.push_back(in[i]);
        yi.push_back(out[i]);
      }
    for (std::size_t g = 0; g < grid.size(); ++g) {
      duet::Linear ridge{{.ridge = grid[g]}};
      ridge.fit(xi, yi);
      errors[g] += ((ridge.weights() * in[held]).colwise() + ridge.bias() - out[held]).squaredNorm();
    }
  }
  for (std::size_t g = 0; g < grid.size(); ++g)
    EXPECT_NEAR(cv.validation_errors()[g], errors[g], 1e-8 * errors[g]);
  const auto best = std::min_element(errors.begin(), errors.end()) - errors.begin();
  EXPECT_EQ(cv.ridge(), grid[static_cast<std::size_t>(best)]);
  // 30 noisy inputs from 120 frames: neither extreme of the grid should win.
  EXPECT_GT(cv.ridge(), 1e-6);
  EXPECT_LT(cv.ridge(), 1e3);
  duet::Linear plain{{.ridge = cv.ridge()}};
  plain.fit(in, out);
  EXPECT_MATRIX_NEAR(cv.weights(), plain.weights(), 0.0, 1e-12);
  EXPECT_MATRIX_NEAR(cv.bias(), plain.bias(), 0.0, 1e-12);
}

TEST(LinearTest, RidgeGridNeedsPositiveValuesAndTwoSequences) {
  EXPECT_TRUE(support::throws_with([] { duet::Linear{{.ridge_grid = {1.0, 0.0}}}; },
                                   {"Params::ridge_grid[1] is 0", "expected a finite value > 0"}));
  const std::vector<duet::Matrix> one = {support::normal(2, 10, 1)};
  EXPECT_TRUE(support::throws_with([&] { duet::Linear{{.ridge_grid = {1.0}}}.fit(one, one); },
                                   {"at least 2 sequences"}));
}

}  // namespace
}  // namespace linear_test
