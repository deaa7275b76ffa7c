// Exaggeration: every point's distance from the centre is multiplied by the factor and its
// direction kept; the mean is the default centre and stays put; chains compose the factors;
// bad settings and points are named.
//
// Standalone:
//   g++ -std=c++20 -O2 -Iinclude -Itests -isystem /usr/include/eigen3
//       tests/unit/filter/exaggeration_test.cpp -lgtest_main -lgtest -pthread

#include <duet/filter/exaggeration.hpp>

#include <support/support.hpp>

#include <cmath>
#include <limits>
#include <type_traits>

namespace exaggeration_test {
namespace {

using duet::Exaggeration;
using duet::Index;
using duet::Matrix;
using duet::Vector;

// Points spread about an offset, as a posture-space trajectory is.
Matrix points(std::uint64_t seed) {
  Matrix p = support::trajectory(3, 150, seed, 0.1);
  p.row(0).array() += 2.0;
  p.row(2).array() -= 1.0;
  return p;
}

TEST(ExaggerationTest, ScalesEveryDistanceFromTheCentreByTheFactor) {
  for (const std::uint64_t seed : support::seeds) {
    const Matrix p = points(seed);
    const Vector mean = p.rowwise().mean();
    const Vector fixed = Vector::Constant(3, 0.25);
    for (const double factor : {0.5, 1.5, 3.0}) {
      for (const bool use_mean : {true, false}) {
        const Vector centre = use_mean ? mean : fixed;
        const Matrix q = use_mean ? Exaggeration{{.factor = factor}}.apply(p)
                                  : Exaggeration{{.factor = factor, .centre = fixed}}.apply(p);
        ASSERT_EQ(q.rows(), 3);
        ASSERT_EQ(q.cols(), 150);
        for (Index t = 0; t < p.cols(); ++t) {
          const Vector before = p.col(t) - centre, after = q.col(t) - centre;
          // Two roundings per coordinate on values of order 10 (ulp 1.8e-15) against
          // distances of order 0.1-10: 1e-12 relative, 1e-13 absolute.
          EXPECT_NEAR(after.norm(), factor * before.norm(), 1e-12 * before.norm() + 1e-13)
              << "seed " << seed << " factor " << factor << " frame " << t;
          EXPECT_MATRIX_NEAR(after, factor * before, 1e-12, 1e-13);
        }
        if (use_mean) {
          // The mean is the fixed point: c + f·(mean − c) = c.
          EXPECT_MATRIX_NEAR(Vector(q.rowwise().mean()), mean, 0.0, 1e-13);
        }
      }
    }
  }
}

TEST(ExaggerationTest, ChainsMultiplyTheFactors) {
  const Matrix p = points(17);
  auto chain = Exaggeration{{.factor = 2.0}} | Exaggeration{{.factor = 1.5}};
  static_assert(std::is_same_v<decltype(chain), duet::PostureChain<Exaggeration, Exaggeration>>);
  // Both stages centre on the mean, which the first leaves in place: a factor of 3 overall.
  EXPECT_MATRIX_NEAR(chain.apply(p), Exaggeration{{.factor = 3.0}}.apply(p), 0.0, 1e-12);
  const duet::AnyPostureFilter any = chain;
  EXPECT_MATRIX_NEAR(any.apply(p), chain.apply(p), 0.0, 0.0);
  // The empty holder is the identity.
  EXPECT_MATRIX_NEAR(duet::AnyPostureFilter{}.apply(p), p, 0.0, 0.0);
}

TEST(ExaggerationTest, OnePointAboutItselfStaysPut) {
  Matrix one(2, 1);
  one << 0.3, -0.7;
  EXPECT_MATRIX_NEAR(Exaggeration{{.factor = 5.0}}.apply(one), one, 0.0, 0.0);
}

TEST(ExaggerationTest, BadSettingsAndPointsAreNamed) {
  EXPECT_TRUE(support::throws_with([] { Exaggeration e{{.factor = 0.0}}; },
                                   {"Exaggeration::Exaggeration", "Params::factor is 0",
                                    "expected a finite value > 0"}));
  EXPECT_TRUE(support::throws_with([] { Exaggeration e{{.factor = -2.0}}; },
                                   {"Params::factor is -2"}));
  EXPECT_TRUE(support::throws_with(
      [] { Exaggeration e{{.factor = std::numeric_limits<double>::infinity()}}; },
      {"Params::factor is inf"}));
  EXPECT_TRUE(support::throws_with(
      [] {
        Exaggeration e{{.centre = Vector::Constant(2, std::numeric_limits<double>::quiet_NaN())}};
      },
      {"Params::centre holds NaN or Inf"}));
  EXPECT_TRUE(support::throws_with(
      [] { (void)Exaggeration{{.centre = Vector::Zero(2)}}.apply(Matrix::Zero(3, 4)); },
      {"Exaggeration::apply", "Params::centre has 2 values but the points have 3 dimensions"}));
  EXPECT_TRUE(support::throws_with([] { (void)Exaggeration{}.apply(Matrix(3, 0)); },
                                   {"Exaggeration::apply", "points is empty"}));
  EXPECT_TRUE(support::throws_with(
      [] {
        Matrix p = Matrix::Zero(2, 5);
        p(1, 3) = std::numeric_limits<double>::quiet_NaN();
        (void)Exaggeration{}.apply(p);
      },
      {"points holds NaN or Inf in frame 3"}));
}

}  // namespace
}  // namespace exaggeration_test
