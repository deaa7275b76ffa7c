// duet::ManifoldSculpting: unrolling the swiss roll, isometry on known flat data, the
// report and its stopping rule, progress and cancellation, determinism, orientation, and
// errors.

#include <duet/reduce/manifold_sculpting.hpp>

#include <duet/core/random.hpp>
#include <duet/data/manifolds.hpp>
#include <duet/reduce/quality.hpp>

#include "support/support.hpp"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace manifold_sculpting_test {
namespace {

using duet::Index;
using duet::ManifoldSculpting;
using duet::Matrix;
using duet::Vector;

// Relative residual of the best rigid fit (orthogonal Procrustes) of `embedding` onto the
// centred true coordinates: 0 when the embedding is an exact isometry of them.
double procrustes_residual(const Matrix& embedding, const Matrix& truth) {
  const Matrix b = truth.colwise() - truth.rowwise().mean();
  const Matrix a = embedding.colwise() - embedding.rowwise().mean();
  Eigen::JacobiSVD<Matrix> svd(b * a.transpose(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Matrix rotation = svd.matrixU() * svd.matrixV().transpose();
  return (rotation * a - b).norm() / b.norm();
}

// n points spread uniformly over the rectangle [0, 40] × [0, 21].
Matrix rectangle(Index n, std::uint64_t seed) {
  duet::Rng rng(seed);
  Matrix uv(2, n);
  for (Index i = 0; i < n; ++i)
    uv.col(i) << 40.0 * duet::uniform01(rng), 21.0 * duet::uniform01(rng);
  return uv;
}

// The rectangle laid into 3-D by a rotation that mixes every axis.
Matrix tilted(const Matrix& uv) {
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
  Matrix x = Matrix::Zero(3, uv.cols());
  x.topRows(2) = uv;
  return rotation * x;
}

double abs_spearman(const Matrix& embedding, const Matrix& coordinates) {
  return std::abs(duet::spearman(embedding.row(0).transpose(), coordinates.row(0).transpose()));
}

TEST(ManifoldSculpting, UnrollsTheSwissRoll) {
  for (const std::uint64_t seed : {0u, 1u, 2u}) {
    SCOPED_TRACE(seed);
    const duet::ManifoldSample roll = duet::swiss_roll({.points = 1000, .seed = seed});
    ManifoldSculpting sculpting({.k = 14, .dimension = 2});
    const ManifoldSculpting::Report report = sculpting.fit(roll.points);
    ASSERT_EQ(sculpting.embedding().rows(), 2);
    ASSERT_EQ(sculpting.embedding().cols(), 1000);
    // Row 0 (most variance) follows the roll's arc, monotone in t when unrolled.
    EXPECT_GE(abs_spearman(sculpting.embedding(), roll.coordinates), 0.99);
    EXPECT_TRUE(report.converged);
    EXPECT_LE(report.iterations, sculpting.params().max_iterations);
  }
}

TEST(ManifoldSculpting, KeepsAnEvenlySampledPlaneIsometric) {
  const Matrix uv = rectangle(600, 5);
  const Matrix x = tilted(uv);
  // With pre-alignment the discarded axis carries nothing and nothing is squashed; without
  // it the kept channels are a skewed projection that sculpting has to straighten out.
  for (const bool prealign : {true, false}) {
    SCOPED_TRACE(prealign);
    ManifoldSculpting sculpting({.pca_prealign = prealign});
    const ManifoldSculpting::Report report = sculpting.fit(x);
    EXPECT_LT(procrustes_residual(sculpting.embedding(), uv), prealign ? 1e-9 : 1e-3);
    EXPECT_LT(report.error, prealign ? 1e-12 : 1e-4);
    EXPECT_TRUE(report.converged);
  }
}

TEST(ManifoldSculpting, RecoversTheParameterOfACurveInOneDimension) {
  duet::Rng rng(3);
  const Index n = 300;
  Matrix x(3, n);
  Vector t(n);
  for (Index i = 0; i < n; ++i) {
    t[i] = 10.0 * duet::uniform01(rng);
    x.col(i) << t[i], std::sin(t[i]), std::cos(0.5 * t[i]);
  }
  ManifoldSculpting sculpting({.k = 8, .dimension = 1});
  (void)sculpting.fit(x);
  ASSERT_EQ(sculpting.dimension(), 1);
  EXPECT_GE(std::abs(duet::spearman(sculpting.embedding().row(0).transpose(), t)), 0.999);
}

TEST(ManifoldSculpting, HandlesEmbeddingDimensionsAboveThree) {
  // A 4-D box laid isometrically into 6-D: the general-dimension code path.
  duet::Rng rng(4);
  Matrix box(4, 500);
  for (Index i = 0; i < box.size(); ++i) box.data()[i] = 10.0 * duet::uniform01(rng);
  const Matrix q = Eigen::HouseholderQR<Matrix>(support::normal(6, 6, 5)).householderQ();
  const Matrix x = q.leftCols(4) * box;
  ManifoldSculpting sculpting({.dimension = 4});
  (void)sculpting.fit(x);
  EXPECT_EQ(sculpting.dimension(), 4);
  EXPECT_EQ(sculpting.input_dimension(), 6);
  EXPECT_LT(procrustes_residual(sculpting.embedding(), box), 1e-6);
}

TEST(ManifoldSculpting, IsBitIdenticalForTheSameSeedAndAnyThreadCount) {
  const duet::ManifoldSample curve = duet::s_curve({.points = 500, .seed = 4});
  ManifoldSculpting a({.seed = 7, .threads = 1});
  ManifoldSculpting b({.seed = 7, .threads = 1});
  ManifoldSculpting c({.seed = 7, .threads = 2});
  const ManifoldSculpting::Report ra = a.fit(curve.points);
  const ManifoldSculpting::Report rb = b.fit(curve.points);
  const ManifoldSculpting::Report rc = c.fit(curve.points);
  EXPECT_TRUE(a.embedding() == b.embedding());
  EXPECT_TRUE(a.embedding() == c.embedding());
  for (const ManifoldSculpting::Report* r : {&rb, &rc}) {
    EXPECT_EQ(r->iterations, ra.iterations);
    EXPECT_EQ(r->error, ra.error);
    EXPECT_EQ(r->converged, ra.converged);
  }
  // Refitting the same object repeats itself too.
  const Matrix first = a.embedding();
  (void)a.fit(curve.points);
  EXPECT_TRUE(a.embedding() == first);
  // Another seed is another valid run (its central frame may or may not differ).
  ManifoldSculpting other({.seed = 8});
  (void)other.fit(curve.points);
  EXPECT_TRUE(other.embedding().allFinite());
  EXPECT_GE(abs_spearman(other.embedding(), curve.coordinates), 0.99);
}

TEST(ManifoldSculpting, ReportsConvergenceOrTheCap) {
  const duet::ManifoldSample curve = duet::s_curve({.points = 500, .seed = 2});
  ManifoldSculpting sculpting;
  const ManifoldSculpting::Report report = sculpting.fit(curve.points);
  EXPECT_TRUE(report.converged);
  EXPECT_LE(report.iterations, 1000);
  // At least the squashing (σ^(2m) · share ≤ tolerance, share ≤ 1) plus 10 refinements.
  EXPECT_GE(report.iterations, 10);
  EXPECT_TRUE(std::isfinite(report.error));
  EXPECT_GE(report.error, 0.0);
  EXPECT_EQ(sculpting.report().iterations, report.iterations);
  EXPECT_EQ(sculpting.report().error, report.error);

  ManifoldSculpting capped({.max_iterations = 5});
  const ManifoldSculpting::Report short_run = capped.fit(curve.points);
  EXPECT_FALSE(short_run.converged);
  EXPECT_EQ(short_run.iterations, 5);
  EXPECT_EQ(capped.embedding().cols(), 500);
  EXPECT_TRUE(capped.embedding().allFinite());
}

TEST(ManifoldSculpting, StopsOnceTheErrorStopsImproving) {
  // An exactly flat input: nothing to squash, so the refinement ends after the 10
  // iterations that fail to improve on the first.
  ManifoldSculpting sculpting;
  const ManifoldSculpting::Report report = sculpting.fit(tilted(rectangle(400, 9)));
  EXPECT_TRUE(report.converged);
  EXPECT_EQ(report.iterations, 11);
}

TEST(ManifoldSculpting, ReportsEveryIterationAndCancelsWithoutChange) {
  const duet::ManifoldSample curve = duet::s_curve({.points = 400, .seed = 6});
  std::vector<duet::Progress> seen;
  bool cancel = false;
  ManifoldSculpting sculpting({.max_iterations = 600, .progress = [&](const duet::Progress& p) {
    seen.push_back(p);
    return !(cancel && seen.size() >= 3);
  }});
  const ManifoldSculpting::Report report = sculpting.fit(curve.points);
  ASSERT_EQ(static_cast<Index>(seen.size()), report.iterations);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].stage, "iterations");
    EXPECT_EQ(seen[i].done, static_cast<Index>(i) + 1);
    EXPECT_EQ(seen[i].total, 600);
    EXPECT_TRUE(std::isfinite(seen[i].error));
  }
  const Matrix before = sculpting.embedding();
  cancel = true;
  seen.clear();
  const duet::ManifoldSample other = duet::swiss_roll({.points = 400, .seed = 1});
  EXPECT_TRUE(support::throws_with<duet::Cancelled>(
      [&] { (void)sculpting.fit(other.points); },
      {"ManifoldSculpting::fit", "cancelled", "iterations"}));
  EXPECT_EQ(seen.size(), 3u);
  EXPECT_TRUE(sculpting.embedding() == before);
  EXPECT_EQ(sculpting.report().iterations, report.iterations);
  EXPECT_EQ(sculpting.report().error, report.error);
  EXPECT_EQ(sculpting.input_dimension(), 3);
}

TEST(ManifoldSculpting, EmbeddingIsCentredOnItsPrincipalAxesWithFixedSigns) {
  const duet::ManifoldSample curve = duet::s_curve({.points = 400, .seed = 3});
  ManifoldSculpting sculpting;
  (void)sculpting.fit(curve.points);
  const Matrix& y = sculpting.embedding();
  const double spread = y.cwiseAbs().maxCoeff();
  EXPECT_LT(y.rowwise().mean().cwiseAbs().maxCoeff(), 1e-12 * spread);
  const Matrix covariance = y * y.transpose();
  EXPECT_LT(std::abs(covariance(0, 1)), 1e-9 * covariance(0, 0));
  EXPECT_GE(covariance(0, 0), covariance(1, 1));
  for (Index r = 0; r < y.rows(); ++r) {
    Index largest = 0;
    for (Index c = 1; c < y.cols(); ++c)
      if (std::abs(y(r, c)) > std::abs(y(r, largest))) largest = c;
    EXPECT_GT(y(r, largest), 0.0) << "row " << r;
  }
}

TEST(ManifoldSculpting, KeepsTheBestOfItsRestarts) {
  // Restart 0 is the same sculpting whatever the count, so more restarts never end worse.
  const duet::ManifoldSample roll = duet::swiss_roll({.points = 500, .seed = 3});
  ManifoldSculpting one({.restarts = 1});
  ManifoldSculpting three({.restarts = 3});
  const double e1 = one.fit(roll.points).error;
  const double e3 = three.fit(roll.points).error;
  EXPECT_LE(e3, e1);
}

TEST(ManifoldSculpting, RejectsBadParams) {
  using P = ManifoldSculpting::Params;
  const auto rejects = [](const P& p, std::initializer_list<std::string> fragments) {
    return support::throws_with<duet::InvalidArgument>([&] { ManifoldSculpting{p}; }, fragments);
  };
  const char* where = "ManifoldSculpting::ManifoldSculpting";
  EXPECT_TRUE(rejects({.k = 0}, {where, "Params::k", "0"}));
  EXPECT_TRUE(rejects({.dimension = 0}, {where, "Params::dimension", "0"}));
  EXPECT_TRUE(rejects({.scale_rate = 0.0}, {where, "Params::scale_rate", "(0, 1)"}));
  EXPECT_TRUE(rejects({.scale_rate = 1.0}, {where, "Params::scale_rate", "1"}));
  EXPECT_TRUE(rejects({.scale_rate = 1.5}, {where, "Params::scale_rate", "1.5"}));
  EXPECT_TRUE(rejects({.scale_rate = std::numeric_limits<double>::quiet_NaN()},
                      {where, "Params::scale_rate", "nan"}));
  EXPECT_TRUE(rejects({.tolerance = 0.0}, {where, "Params::tolerance", "(0, 1)"}));
  EXPECT_TRUE(rejects({.tolerance = 1.0}, {where, "Params::tolerance"}));
  EXPECT_TRUE(rejects({.max_iterations = 0}, {where, "Params::max_iterations", "0"}));
  EXPECT_TRUE(rejects({.restarts = 0}, {where, "Params::restarts", "0"}));
  EXPECT_TRUE(rejects({.threads = -1}, {where, "Params::threads", "-1"}));
}

TEST(ManifoldSculpting, RejectsBadFrames) {
  const char* where = "ManifoldSculpting::fit";
  const Matrix x = duet::s_curve({.points = 60, .seed = 1}).points;
  const auto rejects = [](ManifoldSculpting s, const Matrix& frames,
                          std::initializer_list<std::string> fragments) {
    return support::throws_with<duet::InvalidArgument>([&] { (void)s.fit(frames); }, fragments);
  };
  // k ≥ N.
  EXPECT_TRUE(rejects(ManifoldSculpting({.k = 60}), x, {where, "Params::k is 60", "60 frames"}));
  // Duplicate frames.
  Matrix duplicated = x;
  duplicated.col(17) = duplicated.col(4);
  EXPECT_TRUE(rejects(ManifoldSculpting({.k = 5}), duplicated,
                      {where, "frames 4 and 17", "identical"}));
  // Too few frames for the dimension.
  EXPECT_TRUE(rejects(ManifoldSculpting({.k = 2, .dimension = 2}), x.leftCols(3),
                      {where, "only 3 frames", "2-dimensional", "at least 4"}));
  // NaN.
  Matrix holed = x;
  holed(1, 9) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(rejects(ManifoldSculpting({.k = 5}), holed, {where, "NaN", "frame 9"}));
  // More dimensions than channels.
  EXPECT_TRUE(rejects(ManifoldSculpting({.k = 5, .dimension = 4}), x,
                      {where, "Params::dimension is 4"}));
  // Empty.
  EXPECT_TRUE(rejects(ManifoldSculpting({.k = 5}), Matrix(3, 0), {where, "empty"}));
  // Two far-apart clusters: a disconnected neighbourhood graph.
  Matrix clusters(3, 40);
  clusters.leftCols(20) = support::normal(3, 20, 1);
  clusters.rightCols(20) = support::normal(3, 20, 2).array() + 100.0;
  EXPECT_TRUE(rejects(ManifoldSculpting({.k = 5}), clusters,
                      {where, "2 components", "Params::k = 5", "increase k"}));
}

TEST(ManifoldSculpting, FailedFitLeavesThePreviousFitUnchanged) {
  const duet::ManifoldSample curve = duet::s_curve({.points = 300, .seed = 5});
  ManifoldSculpting sculpting({.k = 10});
  const ManifoldSculpting::Report report = sculpting.fit(curve.points);
  const Matrix before = sculpting.embedding();
  Matrix bad = curve.points;
  bad.col(3) = bad.col(2);
  EXPECT_THROW((void)sculpting.fit(bad), duet::InvalidArgument);
  EXPECT_TRUE(sculpting.embedding() == before);
  EXPECT_EQ(sculpting.report().iterations, report.iterations);
  EXPECT_EQ(sculpting.input_dimension(), 3);
}

TEST(ManifoldSculpting, DefaultsAreValidAndCopiesAreIndependent) {
  const ManifoldSculpting::Params defaults;
  EXPECT_EQ(defaults.k, 14);
  EXPECT_EQ(defaults.dimension, 2);
  EXPECT_EQ(defaults.scale_rate, 0.99);
  EXPECT_TRUE(defaults.pca_prealign);
  EXPECT_EQ(defaults.tolerance, 1e-3);
  EXPECT_EQ(defaults.max_iterations, 1000);
  EXPECT_EQ(defaults.restarts, 2);
  EXPECT_NO_THROW(ManifoldSculpting{defaults});
  const ManifoldSculpting fresh;
  EXPECT_EQ(fresh.dimension(), 0);
  EXPECT_EQ(fresh.input_dimension(), 0);
  EXPECT_EQ(fresh.report().iterations, 0);

  ManifoldSculpting original({.k = 10});
  (void)original.fit(duet::s_curve({.points = 300, .seed = 1}).points);
  const Matrix fitted = original.embedding();
  ManifoldSculpting copy = original;
  (void)copy.fit(duet::s_curve({.points = 200, .seed = 2}).points);
  EXPECT_EQ(copy.embedding().cols(), 200);
  EXPECT_TRUE(original.embedding() == fitted);
}

}  // namespace
}  // namespace manifold_sculpting_test
