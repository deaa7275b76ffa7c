#include <duet/core/detail/reconstruction_weights.hpp>

#include <support/support.hpp>

#include <Eigen/Cholesky>

#include <numeric>

namespace reconstruction_weights_test {
namespace {

struct Case {
  duet::Matrix points;
  std::vector<duet::Index> ids;
  std::vector<double> squared;
};

Case neighbours(const duet::Matrix& points, const duet::Vector& q) {
  Case c{points, std::vector<duet::Index>(static_cast<std::size_t>(points.cols())), {}};
  std::iota(c.ids.begin(), c.ids.end(), 0);
  for (duet::Index i = 0; i < points.cols(); ++i) c.squared.push_back((points.col(i) - q).squaredNorm());
  return c;
}

duet::Vector weights_for(const duet::Matrix& points, const duet::Vector& q, int refinements,
                         double regularization = 1e-3) {
  const Case c = neighbours(points, q);
  const duet::Index k = points.cols();
  duet::detail::WeightScratch scratch(points.rows(), k);
  duet::Vector w(k);
  duet::detail::reconstruction_weights(c.points, c.ids.data(), c.squared.data(), k, q.data(),
                                       regularization, refinements, scratch, w.data());
  return w;
}

TEST(ReconstructionWeightsTest, SumToOne) {
  for (std::uint64_t seed : support::seeds) {
    const duet::Matrix p = support::normal(5, 8, seed);
    const duet::Vector q = support::normal(5, 1, seed + 1);
    for (int refinements : {0, 3}) EXPECT_NEAR(weights_for(p, q, refinements).sum(), 1.0, 1e-12);
  }
}

TEST(ReconstructionWeightsTest, WithoutRefinementMatchLleFormula) {
  // w ∝ (C + r·I)⁻¹·1 with r = 1e-3·trace(C): the formula of Roweis & Saul and scikit-learn.
  const duet::Matrix p = support::normal(3, 6, 4);
  const duet::Vector q = support::normal(3, 1, 5);
  const duet::Matrix delta = p.colwise() - q;
  duet::Matrix c = delta.transpose() * delta;
  c.diagonal().array() += 1e-3 * c.trace();
  duet::Vector expected = c.ldlt().solve(duet::Vector::Ones(6));
  expected /= expected.sum();
  EXPECT_MATRIX_NEAR(weights_for(p, q, 0), expected, 1e-10, 1e-12);
}

TEST(ReconstructionWeightsTest, RefinementReproducesPointsInTheAffineHull) {
  // More neighbours than dimensions + 1: the query is an exact affine combination.
  for (std::uint64_t seed : support::seeds) {
    const duet::Matrix p = support::normal(3, 8, seed);
    const duet::Vector q = p * duet::Vector::Constant(8, 0.125) + 0.1 * support::normal(3, 1, seed);
    const duet::Vector plain = weights_for(p, q, 0);
    const duet::Vector refined = weights_for(p, q, 3);
    EXPECT_GT((p * plain - q).norm(), 1e-6) << "the regulariser biases unrefined weights";
    EXPECT_LT((p * refined - q).norm(), 1e-9) << "seed " << seed;
  }
}

TEST(ReconstructionWeightsTest, ExactMatchGetsAllTheWeight) {
  duet::Matrix p = support::normal(2, 5, 8);
  const duet::Vector q = p.col(0);
  std::vector<duet::Index> ids = {0, 1, 2, 3, 4};
  std::vector<double> squared = {0.0, 1.0, 2.0, 3.0, 4.0};
  duet::detail::WeightScratch scratch(2, 5);
  duet::Vector w(5);
  duet::detail::reconstruction_weights(p, ids.data(), squared.data(), 5, q.data(), 1e-3, 3, scratch,
                                       w.data());
  EXPECT_EQ(w[0], 1.0);
  EXPECT_EQ(w.tail(4).squaredNorm(), 0.0);
}

}  // namespace
}  // namespace reconstruction_weights_test
