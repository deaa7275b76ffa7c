#include <duet/map/detail/optimizers.hpp>

#include <Eigen/QR>

#include <support/support.hpp>

#include <cmath>
#include <vector>

namespace optimizers_test {
namespace {

using duet::Index;
using duet::Matrix;
using duet::Vector;

// The extended Rosenbrock function Σ 100·(x₂ᵢ₊₁ − x₂ᵢ²)² + (1 − x₂ᵢ)², minimum 0 at all ones.
double rosenbrock(const Vector& x, Vector& g) {
  double f = 0.0;
  g.setZero();
  for (Index i = 0; i + 1 < x.size(); i += 2) {
    const double a = x[i + 1] - x[i] * x[i], b = 1.0 - x[i];
    f += 100.0 * a * a + b * b;
    g[i] += -400.0 * a * x[i] - 2.0 * b;
    g[i + 1] += 200.0 * a;
  }
  return f;
}

// f = ½(x − c)ᵀA(x − c) + offset with a fixed SPD A of condition number 100 (eigenvalues
// 1 … 100).
struct Quadratic {
  Matrix a;
  Vector c;
  double offset;
  explicit Quadratic(Index n, double offset_ = 0.0) : offset(offset_) {
    const Matrix q = Eigen::HouseholderQR<Matrix>(support::normal(n, n, 11)).householderQ();
    Vector eig = Vector::LinSpaced(n, 1.0, 100.0);
    a = q * eig.asDiagonal() * q.transpose();
    c = support::normal(n, 1, 12);
  }
  double operator()(const Vector& x, Vector& g) const {
    const Vector r = x - c;
    g.noalias() = a * r;
    return 0.5 * r.dot(g) + offset;
  }
};

TEST(LbfgsTest, MinimisesTheRosenbrockFunctionFromTheClassicStart) {
  Vector x(2);
  x << -1.2, 1.0;
  const auto result = duet::detail::lbfgs_minimize(
      rosenbrock, x, 200, {.relative_tolerance = 0.0, .gradient_tolerance = 1e-10});
  EXPECT_TRUE(result.converged);
  // At ‖∇f‖∞ ≤ 1e-10 the Hessian (smallest eigenvalue ≈ 0.4 at the minimum) bounds the
  // distance to the minimum by about 2.5e-10; 1e-8 leaves room for rounding.
  EXPECT_MATRIX_NEAR(x, Vector::Ones(2), 0.0, 1e-8);
  EXPECT_LT(result.value, 1e-16);
  // Measured: 38 iterations, 47 evaluations (N&W report a few dozen for BFGS-type methods).
  EXPECT_LT(result.iterations, 100);
}

TEST(LbfgsTest, MinimisesTheExtendedRosenbrockFunctionIn20Dimensions) {
  Vector x(20);
  for (Index i = 0; i < 20; i += 2) x.segment(i, 2) << -1.2, 1.0;
  const auto result = duet::detail::lbfgs_minimize(
      rosenbrock, x, 500, {.relative_tolerance = 0.0, .gradient_tolerance = 1e-10});
  EXPECT_TRUE(result.converged);
  EXPECT_MATRIX_NEAR(x, Vector::Ones(20), 0.0, 1e-8);  // as in 2-d: ‖∇f‖∞ ≤ 1e-10
}

TEST(LbfgsTest, EveryStepSatisfiesTheStrongWolfeConditions) {
  Vector x(2);
  x << -1.2, 1.0;
  const duet::detail::LbfgsParams params{.relative_tolerance = 0.0, .gradient_tolerance = 1e-10};
  duet::detail::Lbfgs solver(2, params);
  solver.start(rosenbrock, x);
  Vector g1(2);
  for (int i = 0; i < 100; ++i) {
    const Vector x0 = x, g0 = solver.gradient();
    const double f0 = solver.value();
    const auto status = solver.iterate(rosenbrock, x);
    if (status == duet::detail::LbfgsStatus::Stalled) break;
    const Vector s = x - x0;
    const double f1 = rosenbrock(x, g1);
    EXPECT_EQ(f1, solver.value());
    // Armijo: f₁ ≤ f₀ + c₁·∇f₀ᵀs; curvature: |∇f₁ᵀs| ≤ c₂·|∇f₀ᵀs| (s = α·d).
    EXPECT_LE(f1, f0 + params.c1 * g0.dot(s)) << "iteration " << i;
    EXPECT_LE(std::abs(g1.dot(s)), params.c2 * std::abs(g0.dot(s))) << "iteration " << i;
    if (status == duet::detail::LbfgsStatus::Converged) break;
  }
  EXPECT_MATRIX_NEAR(x, Vector::Ones(2), 0.0, 1e-8);
}

TEST(LbfgsTest, SolvesAnIllConditionedQuadratic) {
  const Quadratic f(30);
  Vector x = Vector::Zero(30);
  const auto result = duet::detail::lbfgs_minimize(
      f, x, 500, {.relative_tolerance = 0.0, .gradient_tolerance = 1e-12});
  EXPECT_TRUE(result.converged);
  // ‖x − c‖ ≤ ‖∇f‖ / λ_min = ‖∇f‖ with λ_min = 1, and ‖∇f‖ ≤ √30·1e-12.
  EXPECT_MATRIX_NEAR(x, f.c, 0.0, 1e-10);
  // Measured: 81 iterations (87 evaluations); L-BFGS on a quadratic behaves roughly like
  // conjugate gradients, about √κ·ln(2/ε)/2 ≈ 140 iterations at κ = 100, ε = 1e-12.
  EXPECT_LT(result.iterations, 150);
}

TEST(LbfgsTest, StopsOnTheRelativeTolerance) {
  // The relative test needs a non-zero minimum: offset 1.
  const Quadratic f(30, 1.0);
  std::vector<duet::detail::MinimizeResult> results;
  for (double tolerance : {1e-3, 1e-6, 1e-12}) {
    Vector x = Vector::Zero(30);
    results.push_back(duet::detail::lbfgs_minimize(f, x, 500, {.relative_tolerance = tolerance}));
    EXPECT_TRUE(results.back().converged);
  }
  // Measured: 21, 28 and 48 iterations; f − 1 = 3.0e-3, 1.5e-7 and 1.5e-13.
  EXPECT_LT(results[0].iterations, results[1].iterations);
  EXPECT_LT(results[1].iterations, results[2].iterations);
  EXPECT_LT(results[2].value - 1.0, 1e-11);
  EXPECT_GT(results[0].value - 1.0, results[1].value - 1.0);
}

TEST(AdamTest, FirstStepIsTheBiasCorrectedRule) {
  Vector x(3), g(3);
  x << 1.0, -2.0, 0.5;
  g << 0.3, -4.0, 1e-3;
  duet::detail::Adam adam(3, {.learning_rate = 0.01});
  const Vector x0 = x;
  adam.update(x, g);
  // t = 1: m = 0.1·g, v = 0.001·g², lr₁ = 0.01·√0.001/0.1, step = lr₁·m/(√v + 1e-8).
  const double rate = 0.01 * std::sqrt(0.001) / 0.1;
  for (Index i = 0; i < 3; ++i)
    EXPECT_NEAR(x[i], x0[i] - rate * 0.1 * g[i] / (std::sqrt(0.001) * std::abs(g[i]) + 1e-8),
                1e-15);
  EXPECT_EQ(adam.steps(), 1);
}

TEST(AdamTest, MinimisesAConvexQuadratic) {
  const Quadratic f(10);
  Vector x = Vector::Zero(10);
  const auto result = duet::detail::adam_minimize(f, x, 20000, {.learning_rate = 0.01});
  // With a constant step size Adam does not settle exactly: each coordinate moves by up to
  // about the learning rate per step, so it circles the minimum within a fraction of it.
  // Measured ‖x − c‖∞: 4.8e-2 after 1 000 steps, 2.5e-5 after 5 000, 6.2e-4 after 20 000,
  // 4.3e-4 after 50 000. Bound: half the learning rate; the start is 1.4 away (‖c‖∞).
  EXPECT_MATRIX_NEAR(x, f.c, 0.0, 5e-3);
  EXPECT_LT(result.value, 1e-3);  // measured 6.3e-5, from 1.2e2 at the start
}

TEST(AdamTest, MinimisesTheRosenbrockFunction) {
  Vector x(2);
  x << -1.2, 1.0;
  const auto result = duet::detail::adam_minimize(rosenbrock, x, 20000, {.learning_rate = 0.01});
  // Measured ‖x − 1‖∞: 1.1 after 1 000 steps, 4.4e-5 after 5 000, 5.7e-7 after 20 000,
  // 2.0e-5 after 50 000 (the constant step size again). Bound 1e-3, from 2.2 at the start.
  EXPECT_MATRIX_NEAR(x, Vector::Ones(2), 0.0, 1e-3);
  EXPECT_LT(result.value, 1e-6);  // measured 8.0e-14
}

TEST(OptimizersTest, RejectBadSettings) {
  EXPECT_TRUE(support::throws_with([] { duet::detail::Adam(3, {.learning_rate = 0.0}); },
                                   {"AdamParams::learning_rate is 0"}));
  EXPECT_TRUE(support::throws_with([] { duet::detail::Adam(3, {.beta1 = 1.0}); },
                                   {"AdamParams::beta1 is 1", "[0, 1)"}));
  EXPECT_TRUE(support::throws_with([] { duet::detail::Lbfgs(3, {.memory = 0}); },
                                   {"LbfgsParams::memory is 0"}));
  EXPECT_TRUE(support::throws_with([] { duet::detail::Lbfgs(3, {.c1 = 0.95}); },
                                   {"c1 is 0.95", "0 < c1 < c2 < 1"}));
  EXPECT_TRUE(support::throws_with([] { duet::detail::Lbfgs(0); }, {"n is 0"}));
}

}  // namespace
}  // namespace optimizers_test
