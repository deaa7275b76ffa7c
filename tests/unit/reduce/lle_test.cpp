#include <duet/reduce/lle.hpp>

#include <duet/data/manifolds.hpp>
#include <duet/reduce/quality.hpp>

#include <support/support.hpp>

#include <Eigen/QR>

#include <cmath>
#include <limits>

namespace lle_test {
namespace {

using duet::Index;
using duet::Lle;
using duet::Matrix;
using duet::Vector;

// Uniform random points on the rectangle [0, 1] × [0, 2] (unequal sides, so the two
// coordinate eigenvalues differ), placed in `dim` dimensions by an orthonormal basis and
// an offset.
struct Plane {
  Matrix frames;       // dim×n
  Matrix coordinates;  // 2×n
};

Plane plane(Index dim, Index n, std::uint64_t seed) {
  duet::Rng rng(seed);
  Matrix uv(2, n);
  for (Index i = 0; i < n; ++i) uv.col(i) << duet::uniform01(rng), 2.0 * duet::uniform01(rng);
  Eigen::HouseholderQR<Matrix> qr(support::normal(dim, 2, seed + 1));
  const Matrix basis = qr.householderQ() * Matrix::Identity(dim, 2);
  const Vector offset = support::normal(dim, 1, seed + 2);
  return {(basis * uv).colwise() + offset, uv};
}

// Relative residual of the least-squares affine map from the embedding to the true
// coordinates: |fit − truth| / |truth − mean| per coordinate, the larger of the two.
double affine_residual(const Matrix& embedding, const Matrix& truth) {
  const Index n = embedding.cols();
  Matrix design(n, embedding.rows() + 1);
  design << embedding.transpose(), Vector::Ones(n);
  const Matrix coefficients = design.colPivHouseholderQr().solve(truth.transpose());
  const Matrix residual = design * coefficients - truth.transpose();
  double worst = 0.0;
  for (Index c = 0; c < truth.rows(); ++c) {
    const double spread = (truth.row(c).array() - truth.row(c).mean()).matrix().norm();
    worst = std::max(worst, residual.col(c).norm() / spread);
  }
  return worst;
}

double spearman_row(const Matrix& a, Index ra, const Matrix& b, Index rb) {
  return duet::spearman(a.row(ra).transpose(), b.row(rb).transpose());
}

bool bit_identical(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

TEST(Lle, DefaultParamsAreValid) {
  const Lle lle;
  EXPECT_EQ(lle.params().k, 12);
  EXPECT_EQ(lle.params().dimension, 2);
  EXPECT_EQ(lle.params().regularization, 1e-3);
  EXPECT_EQ(lle.params().solver, Lle::Solver::Automatic);
  EXPECT_NO_THROW(Lle{Lle::Params{}});
  EXPECT_EQ(lle.dimension(), 0);
  EXPECT_EQ(lle.input_dimension(), 0);
  EXPECT_EQ(lle.embedding().size(), 0);
}

// On a plane every frame lies in the affine hull of its neighbours, so the true coordinates
// (centred) are reconstructed exactly by any weights with zero reconstruction error: they
// are null vectors of M beside the constant one, and LLE returns them up to an affine map.
// The regulariser r·trace(C) biases each frame's reconstruction by a relative O(r), so the
// affine fit leaves a residual proportional to r: measured 5·10⁻⁵ for r = 10⁻⁶ and 4·10⁻²
// for r = 10⁻³ (the default) on these 300 points. The bound 10⁻³ for r = 10⁻⁶ leaves a
// 20-fold margin and still fails for any embedding that is not affine in the coordinates.
TEST(Lle, RecoversANoiselessPlaneUpToAnAffineMap) {
  for (Index dim : {3, 5}) {
    const Plane p = plane(dim, 300, 11);
    Lle lle{{.k = 10, .dimension = 2, .regularization = 1e-6}};
    lle.fit(p.frames);
    ASSERT_EQ(lle.embedding().rows(), 2);
    ASSERT_EQ(lle.embedding().cols(), 300);
    EXPECT_EQ(lle.input_dimension(), dim);
    EXPECT_LT(affine_residual(lle.embedding(), p.coordinates), 1e-3) << "dimension " << dim;
  }
  // The residual comes from the regulariser: a thousand times more of it costs accuracy.
  const Plane p = plane(5, 300, 11);
  Lle strict{{.k = 10, .regularization = 1e-6}}, loose{{.k = 10, .regularization = 1e-3}};
  strict.fit(p.frames);
  loose.fit(p.frames);
  EXPECT_GT(affine_residual(loose.embedding(), p.coordinates),
            10.0 * affine_residual(strict.embedding(), p.coordinates));
}

// scikit-learn 1.2.1 reaches |ρ| = 0.99954 on these very points (dumped and fitted with
// LocallyLinearEmbedding(n_neighbors=12, n_components=2)); duet gets the same value.
TEST(Lle, UnrollsTheSwissRoll) {
  const duet::ManifoldSample roll = duet::swiss_roll({.points = 1000, .seed = 42});
  Lle lle{{.k = 12, .dimension = 2}};
  lle.fit(roll.points);
  const double rho = std::abs(spearman_row(lle.embedding(), 0, roll.coordinates, 0));
  EXPECT_GT(rho, 0.999);
}

// Reference values from scikit-learn 1.2.1 on the same 100 points (written out with 17
// digits): the eigenvalues of its M = (I − W)ᵀ(I − W) and LocallyLinearEmbedding(
// n_neighbors=10, n_components=2, eigen_solver="dense"), signs fixed by duet's convention.
TEST(Lle, MatchesScikitLearnOnASmallSCurve) {
  const duet::ManifoldSample curve = duet::s_curve({.points = 100, .seed = 5});
  const double eigenvalues[] = {1.336702192698e-06, 3.128794380222e-06};
  const double rows[2][3] = {{-2.888863729212e-03, -3.739116560158e-03, 1.907483618808e-01},
                             {-1.505235319987e-01, 1.272924091756e-01, -3.499639850299e-02}};
  for (Lle::Solver solver : {Lle::Solver::Dense, Lle::Solver::Sparse}) {
    Lle lle{{.k = 10, .dimension = 2, .solver = solver}};
    lle.fit(curve.points);
    for (Index r = 0; r < 2; ++r) {
      EXPECT_NEAR(lle.eigenvalues()[r], eigenvalues[r], 1e-6 * eigenvalues[r]);
      for (Index i = 0; i < 3; ++i) EXPECT_NEAR(lle.embedding()(r, i), rows[r][i], 1e-7);
    }
  }
}

TEST(Lle, EmbeddingRowsAreCentredOrthonormalAndSignFixed) {
  const duet::ManifoldSample roll = duet::swiss_roll({.points = 400, .seed = 3});
  Lle lle{{.k = 10, .dimension = 3}};
  lle.fit(roll.points);
  const Matrix& y = lle.embedding();
  EXPECT_MATRIX_NEAR(Matrix(y * y.transpose()), Matrix::Identity(3, 3), 0.0, 1e-9);
  EXPECT_LT(y.rowwise().sum().cwiseAbs().maxCoeff(), 1e-9);
  for (Index r = 0; r < 3; ++r) {
    Index largest = 0;
    y.row(r).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(y(r, largest), 0.0) << "row " << r;
  }
  EXPECT_GT(lle.eigenvalues()[0], 0.0);
  EXPECT_LE(lle.eigenvalues()[0], lle.eigenvalues()[1]);
  EXPECT_LE(lle.eigenvalues()[1], lle.eigenvalues()[2]);
}

TEST(Lle, DenseAndSparseSolversAgree) {
  const duet::ManifoldSample roll = duet::swiss_roll({.points = 300, .seed = 7});
  Lle dense{{.k = 10, .dimension = 2, .solver = Lle::Solver::Dense}};
  Lle sparse{{.k = 10, .dimension = 2, .solver = Lle::Solver::Sparse}};
  dense.fit(roll.points);
  sparse.fit(roll.points);
  EXPECT_MATRIX_NEAR(sparse.eigenvalues(), dense.eigenvalues(), 1e-8, 0.0);
  for (Index r = 0; r < 2; ++r) {
    // Both fix signs by the same convention; compare up to sign all the same, so that a
    // near-tie for the largest entry cannot fail the test.
    const double sign = dense.embedding().row(r).dot(sparse.embedding().row(r)) < 0 ? -1 : 1;
    EXPECT_MATRIX_NEAR(Matrix(sign * sparse.embedding().row(r)), Matrix(dense.embedding().row(r)),
                       0.0, 1e-8);
  }
}

TEST(Lle, FitIsBitIdenticalAcrossRunsAndThreadCounts) {
  const duet::ManifoldSample roll = duet::swiss_roll({.points = 1000, .seed = 9});
  Lle one{{.k = 12, .threads = 1}}, again{{.k = 12, .threads = 1}}, two{{.k = 12, .threads = 2}};
  one.fit(roll.points);
  again.fit(roll.points);
  two.fit(roll.points);
  EXPECT_TRUE(bit_identical(one.embedding(), again.embedding()));
  EXPECT_TRUE(bit_identical(one.embedding(), two.embedding()));
  EXPECT_TRUE(bit_identical(one.eigenvalues(), two.eigenvalues()));
  // Refitting the same object gives the same result too.
  two.fit(roll.points);
  EXPECT_TRUE(bit_identical(one.embedding(), two.embedding()));
}

TEST(Lle, RejectsBadParams) {
  using support::throws_with;
  EXPECT_TRUE(throws_with([] { Lle{{.k = 0}}; }, {"Lle::Lle", "Params::k is 0"}));
  EXPECT_TRUE(throws_with([] { Lle{{.dimension = 0}}; }, {"Lle::Lle", "Params::dimension is 0"}));
  EXPECT_TRUE(throws_with([] { Lle{{.k = 2, .dimension = 2}}; },
                          {"Lle::Lle", "Params::k is 2", "expected k > dimension"}));
  EXPECT_TRUE(throws_with([] { Lle{{.regularization = -1e-3}}; },
                          {"Lle::Lle", "Params::regularization is -0.001", "≥ 0"}));
  EXPECT_TRUE(throws_with(
      [] { Lle{{.regularization = std::numeric_limits<double>::quiet_NaN()}}; },
      {"Lle::Lle", "Params::regularization is nan"}));
  EXPECT_TRUE(throws_with([] { Lle{{.solver = static_cast<Lle::Solver>(7)}}; },
                          {"Lle::Lle", "Params::solver is 7"}));
  EXPECT_TRUE(throws_with([] { Lle{{.tolerance = 0.0}}; }, {"Lle::Lle", "Params::tolerance is 0"}));
  EXPECT_TRUE(throws_with([] { Lle{{.max_iterations = 0}}; },
                          {"Lle::Lle", "Params::max_iterations is 0"}));
  EXPECT_TRUE(throws_with([] { Lle{{.threads = -1}}; }, {"Lle::Lle", "Params::threads is -1"}));
}

TEST(Lle, RejectsBadFrames) {
  using support::throws_with;
  const Matrix roll = duet::swiss_roll({.points = 60, .seed = 4}).points;
  // k ≥ N.
  EXPECT_TRUE(throws_with([&] { Lle{{.k = 12}}.fit(roll.leftCols(12)); },
                          {"Lle::fit", "Params::k is 12", "12 frames", "expected 1 ≤ k ≤ 11"}));
  // Too few frames for the target dimension (N ≥ d + 2).
  EXPECT_TRUE(throws_with([&] { Lle{{.k = 4, .dimension = 3}}.fit(roll.leftCols(4)); },
                          {"Lle::fit", "only 4 frames for a 3-dimensional embedding",
                           "at least 5"}));
  // More embedding dimensions than channels.
  EXPECT_TRUE(throws_with([&] { Lle{{.k = 6, .dimension = 4}}.fit(roll); },
                          {"Lle::fit", "Params::dimension is 4", "expected 1 to 3"}));
  // NaN in a frame.
  Matrix bad = roll;
  bad(1, 17) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(throws_with([&] { Lle{}.fit(bad); }, {"Lle::fit", "NaN or Inf in frame 17"}));
  // Duplicate frames.
  Matrix twice = roll;
  twice.col(40) = twice.col(3);
  EXPECT_TRUE(throws_with([&] { Lle{}.fit(twice); }, {"Lle::fit", "frames 3 and 40", "identical"}));
  // Empty frames.
  EXPECT_TRUE(throws_with([] { Lle{}.fit(Matrix(3, 0)); }, {"Lle::fit", "empty"}));
  // Two far-apart clusters: the neighbourhood graph falls apart.
  Matrix split = support::normal(3, 60, 4);
  split.rightCols(30).array() += 1000.0;
  EXPECT_TRUE(throws_with([&] { Lle{{.k = 5}}.fit(split); },
                          {"Lle::fit", "neighbourhood graph has", "components", "Params::k = 5"}));
}

// Without the regulariser, k > D neighbours give a singular local Gram matrix. Frames on an
// integer line make it exactly singular (its Cholesky meets an exact zero pivot), so the
// weights are not finite and fit says so.
TEST(Lle, RejectsUnregularisedSingularWeights) {
  Matrix line(1, 20);
  for (Index i = 0; i < 20; ++i) line(0, i) = static_cast<double>(i);
  Lle lle{{.k = 3, .dimension = 1, .regularization = 0.0}};
  EXPECT_TRUE(support::throws_with([&] { lle.fit(line); },
                                   {"Lle::fit", "reconstruction weights of frame",
                                    "not finite", "Params::regularization = 0"}));
  // With the default regulariser the same frames are fine.
  Lle regularised{{.k = 3, .dimension = 1}};
  EXPECT_NO_THROW(regularised.fit(line));
  EXPECT_NEAR(std::abs(spearman_row(regularised.embedding(), 0, line, 0)), 1.0, 1e-12);
}

TEST(Lle, FailedFitLeavesThePreviousFitUnchanged) {
  // Unregularised weights are fine while k ≤ D and the neighbours are in general position.
  const Matrix cloud = support::normal(5, 200, 6);
  Lle lle{{.k = 4, .dimension = 1, .regularization = 0.0}};
  lle.fit(cloud);
  const Matrix embedding = lle.embedding();
  const Vector eigenvalues = lle.eigenvalues();
  ASSERT_EQ(lle.input_dimension(), 5);
  // Rejected before any work (an infinity), after the neighbour search (two far-apart
  // clusters), and after the weights (1-D integer frames, k > D: singular, a different
  // channel count too).
  Matrix bad = cloud;
  bad(0, 5) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(lle.fit(bad), duet::InvalidArgument);
  Matrix split = cloud;
  split.rightCols(100).array() += 1000.0;
  EXPECT_THROW(lle.fit(split), duet::InvalidArgument);
  Matrix line(1, 30);
  for (Index i = 0; i < 30; ++i) line(0, i) = static_cast<double>(i);
  EXPECT_TRUE(support::throws_with([&] { lle.fit(line); }, {"not finite"}));
  EXPECT_TRUE(bit_identical(lle.embedding(), embedding));
  EXPECT_TRUE(bit_identical(lle.eigenvalues(), eigenvalues));
  EXPECT_EQ(lle.input_dimension(), 5);
  EXPECT_EQ(lle.dimension(), 1);
}

TEST(Lle, CopiesAreIndependent) {
  const duet::ManifoldSample roll = duet::swiss_roll({.points = 200, .seed = 8});
  Lle a{{.k = 8}};
  a.fit(roll.points);
  Lle b = a;
  b.fit(roll.points.leftCols(150));
  EXPECT_EQ(a.embedding().cols(), 200);
  EXPECT_EQ(b.embedding().cols(), 150);
}

}  // namespace
}  // namespace lle_test
