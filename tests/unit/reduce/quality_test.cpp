// Embedding-quality measures against scipy / scikit-learn values on fixed data.

#include <duet/reduce/quality.hpp>

#include "support/support.hpp"

#include <cmath>

namespace quality_test {
namespace {

using duet::Index;
using duet::Matrix;
using duet::Vector;

// The reference values below come from Debian's python3-scipy and python3-sklearn 1.2.1:
//   python3 -c "import numpy as np, scipy.stats as st
//   from sklearn.manifold import trustworthiness
//   a=np.array([1,2,3,4,5,6.]); b=np.array([2,1,4,3,6,6.])
//   print(st.pearsonr(a,b)[0], st.spearmanr(a,b)[0])
//   i=np.arange(80); X=np.stack([np.cos(0.7*i), np.sin(1.3*i), 0.01*i],1)
//   print(trustworthiness(X,X[:,:2],n_neighbors=5), trustworthiness(X,X[:,[0]],n_neighbors=7))"
// → 0.8798335881615014 0.8696565534786727 / 0.9828125 0.7488612836438924

Vector series(std::initializer_list<double> values) {
  Vector v(static_cast<Index>(values.size()));
  Index i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

Matrix lissajous() {
  Matrix x(3, 80);
  for (Index i = 0; i < 80; ++i) {
    const double t = static_cast<double>(i);
    x.col(i) << std::cos(0.7 * t), std::sin(1.3 * t), 0.01 * t;
  }
  return x;
}

TEST(Quality, PearsonAndSpearmanMatchScipy) {
  const Vector a = series({1, 2, 3, 4, 5, 6}), b = series({2, 1, 4, 3, 6, 6});
  EXPECT_NEAR(duet::pearson(a, b), 0.8798335881615014, 1e-14);
  EXPECT_NEAR(duet::spearman(a, b), 0.8696565534786727, 1e-14);  // a tie at rank 5.5
}

TEST(Quality, SpearmanIsOneForAnyMonotoneMapAndSignFollowsDirection) {
  const Vector t = Vector::LinSpaced(50, -2.0, 3.0);
  const Vector cubed = t.array().cube();
  const Vector falling = (-t.array()).exp();
  EXPECT_DOUBLE_EQ(duet::spearman(t, cubed), 1.0);
  EXPECT_DOUBLE_EQ(duet::spearman(t, falling), -1.0);
  EXPECT_LT(duet::pearson(t, cubed), 0.95);  // linear correlation sees the bend
}

TEST(Quality, ConstantSeriesHasNoCorrelation) {
  const Vector t = Vector::LinSpaced(5, 0.0, 1.0), flat = Vector::Constant(5, 2.0);
  EXPECT_EQ(duet::pearson(t, flat), 0.0);
  EXPECT_EQ(duet::spearman(flat, t), 0.0);
}

TEST(Quality, CorrelationRejectsBadSeries) {
  const Vector three = Vector::Ones(3), two = Vector::Ones(2), one = Vector::Ones(1);
  Vector nan = Vector::Ones(3);
  nan[1] = std::nan("");
  EXPECT_TRUE(support::throws_with([&] { (void)duet::pearson(three, two); },
                                   {"pearson", "3 and 2 values"}));
  EXPECT_TRUE(support::throws_with([&] { (void)duet::spearman(one, one); },
                                   {"spearman", "at least 2"}));
  EXPECT_TRUE(support::throws_with([&] { (void)duet::spearman(three, nan); }, {"NaN"}));
}

TEST(Quality, TrustworthinessMatchesScikitLearn) {
  const Matrix x = lissajous();
  EXPECT_NEAR(duet::trustworthiness(x, x.topRows(2), 5), 0.9828125, 1e-12);
  EXPECT_NEAR(duet::trustworthiness(x, x.topRows(1), 7), 0.7488612836438924, 1e-12);
  EXPECT_NEAR(duet::trustworthiness(x, x.topRows(1), 7, 1),
              duet::trustworthiness(x, x.topRows(1), 7, 2), 1e-15);
}

TEST(Quality, TrustworthinessIsOneForAnIsometry) {
  const Matrix x = support::normal(4, 60, 3);
  Matrix rotated = x;
  rotated.row(0).swap(rotated.row(2));
  rotated *= 3.0;
  EXPECT_DOUBLE_EQ(duet::trustworthiness(x, rotated, 6), 1.0);
}

TEST(Quality, TrustworthinessRejectsBadInput) {
  const Matrix x = lissajous();
  EXPECT_TRUE(support::throws_with([&] { (void)duet::trustworthiness(x, x.leftCols(10), 5); },
                                   {"trustworthiness", "10 points", "80 frames"}));
  EXPECT_TRUE(support::throws_with([&] { (void)duet::trustworthiness(x, x, 40); },
                                   {"neighbors is 40"}));
  EXPECT_TRUE(support::throws_with([&] { (void)duet::trustworthiness(x, x, 0); },
                                   {"neighbors is 0"}));
}

}  // namespace
}  // namespace quality_test
