#include <duet/map/linear.hpp>

#include <support/support.hpp>

#include <vector>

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

}  // namespace
