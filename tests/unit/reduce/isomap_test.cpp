// duet::Isomap: known answers (arc length of a helix, an independent Floyd–Warshall + dense
// MDS oracle), quality on the swiss roll, landmarks, determinism, progress and errors.

#include <duet/reduce/isomap.hpp>

#include <duet/data/manifolds.hpp>
#include <duet/reduce/quality.hpp>

#include "support/support.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

namespace isomap_test {
namespace {

using duet::Index;
using duet::Matrix;
using duet::Vector;

// n evenly spaced points (in angle, hence in arc length) on the helix
// (R cos θ, R sin θ, c θ), θ ∈ [0, turns·2π].
struct Helix {
  double radius = 1.0, pitch = 0.5, turns = 2.0;
  Index n = 400;
  [[nodiscard]] double step_angle() const {
    return turns * 2.0 * std::numbers::pi / static_cast<double>(n - 1);
  }
  // Arc length of an angle a, and the chord (straight segment) spanning it.
  [[nodiscard]] double arc(double a) const { return a * std::hypot(radius, pitch); }
  [[nodiscard]] double chord(double a) const {
    return std::hypot(2.0 * radius * std::sin(0.5 * a), pitch * a);
  }
  [[nodiscard]] Matrix points() const {
    Matrix x(3, n);
    for (Index i = 0; i < n; ++i) {
      const double t = step_angle() * static_cast<double>(i);
      x.col(i) << radius * std::cos(t), radius * std::sin(t), pitch * t;
    }
    return x;
  }
};

// Independent oracle: brute-force k-NN graph made undirected, Floyd–Warshall geodesics.
Matrix floyd_warshall_geodesics(const Matrix& x, Index k) {
  const Index n = x.cols();
  const double inf = std::numeric_limits<double>::infinity();
  Matrix g = Matrix::Constant(n, n, inf);
  for (Index i = 0; i < n; ++i) {
    g(i, i) = 0.0;
    std::vector<Index> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), Index{0});
    std::vector<double> d(static_cast<std::size_t>(n));
    for (Index j = 0; j < n; ++j) d[static_cast<std::size_t>(j)] = (x.col(i) - x.col(j)).norm();
    std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) {
      return d[static_cast<std::size_t>(a)] < d[static_cast<std::size_t>(b)];
    });
    for (Index m = 1; m <= k; ++m) {
      const Index j = order[static_cast<std::size_t>(m)];
      g(i, j) = g(j, i) = d[static_cast<std::size_t>(j)];
    }
  }
  for (Index m = 0; m < n; ++m)
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i) g(i, j) = std::min(g(i, j), g(i, m) + g(m, j));
  return g;
}

// Classical MDS by a dense eigen-solver, with the documented sign convention.
Matrix dense_mds(const Matrix& geodesics, Index d) {
  const Index n = geodesics.cols();
  const Matrix j = Matrix::Identity(n, n) - Matrix::Constant(n, n, 1.0 / static_cast<double>(n));
  const Matrix b = -0.5 * j * geodesics.cwiseAbs2() * j;
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(b);
  Matrix y(d, n);
  for (Index r = 0; r < d; ++r) {
    const Index c = n - 1 - r;
    y.row(r) = std::sqrt(eigen.eigenvalues()[c]) * eigen.eigenvectors().col(c).transpose();
    Index largest = 0;
    for (Index i = 1; i < n; ++i)
      if (std::abs(y(r, i)) > std::abs(y(r, largest))) largest = i;
    if (y(r, largest) < 0.0) y.row(r) *= -1.0;
  }
  return y;
}

// All pairwise distances i < j of a matrix of geodesics and of an embedding, as two series.
std::pair<Vector, Vector> pair_series(const Matrix& geodesics, const Matrix& y) {
  const Index n = y.cols();
  Vector g(n * (n - 1) / 2), e(n * (n - 1) / 2);
  Index p = 0;
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < j; ++i, ++p) {
      g[p] = geodesics(i, j);
      e[p] = (y.col(i) - y.col(j)).norm();
    }
  return {g, e};
}

double abs_spearman(const Matrix& y, Index row, const Matrix& truth, Index truth_row) {
  const Vector a = y.row(row).transpose();
  const Vector b = truth.row(truth_row).transpose();
  return std::abs(duet::spearman(a, b));
}

// A square sheet [0, side]² laid flat in 3-D with a rotation, uniformly sampled.
Matrix flat_sheet(Index n, double side, std::uint64_t seed) {
  duet::Rng rng(seed);
  Matrix p(3, n);
  for (Index i = 0; i < n; ++i) p.col(i) << side * duet::uniform01(rng), side * duet::uniform01(rng), 0.0;
  const Matrix rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 3.0).normalized())
                              .toRotationMatrix();
  return rotation * p;
}

TEST(Isomap, RecoversTheArcLengthOfAHelix) {
  // k = 2 on evenly spaced points joins each point to its two curve neighbours, and the end
  // points also to their second neighbour. The graph geodesic between points i < j is then a
  // sum of chords: (j − i)·c₁ with c₁ = chord(Δθ), less (2c₁ − c₂) for each end point it
  // touches (c₂ = chord(2Δθ) shortcuts the first or last step). Chords undershoot the arc:
  // 1 − c₁/s ≈ R²Δθ²/(24(R² + c²)) = 3.3e-5 here. So the 1-D embedding must span
  // d_G(0, N − 1) = 2c₂ + (N − 5)c₁, a hair short of the arc length L, and consecutive
  // interior points must be exactly c₁ apart. The residual slack (1e-5·L, 1e-6·s) covers
  // the embedding's departure from d_G near the ends, where the shortcuts make the graph
  // metric not exactly a line's (measured 1.8e-6·L).
  const Helix h;
  const Matrix x = h.points();
  duet::Isomap iso{{.k = 2, .dimension = 1}};
  iso.fit(x);
  const Matrix& y = iso.embedding();
  ASSERT_EQ(y.rows(), 1);
  ASSERT_EQ(y.cols(), h.n);
  const double dt = h.step_angle(), s = h.arc(dt), c1 = h.chord(dt), c2 = h.chord(2.0 * dt);
  const double arc_length = s * static_cast<double>(h.n - 1);
  const double graph_length = 2.0 * c2 + static_cast<double>(h.n - 5) * c1;
  const double range = y.maxCoeff() - y.minCoeff();
  EXPECT_NEAR(range, graph_length, 1e-5 * arc_length);
  EXPECT_LT(range, arc_length);
  EXPECT_NEAR(range, arc_length, (arc_length - graph_length) + 1e-5 * arc_length);
  // Consecutive points: the chord c₁, within the arc step s by the chord deficit.
  for (Index i = 2; i + 3 < h.n; ++i) {
    const double step = std::abs(y(0, i + 1) - y(0, i));
    ASSERT_NEAR(step, c1, 1e-6 * s) << "step " << i;
    ASSERT_NEAR(step, s, (s - c1) + 1e-6 * s) << "step " << i;
  }
  // The embedding is monotone along the curve and nearly a perfect isometry.
  EXPECT_LT(iso.residual_variance(), 1e-9);
}

TEST(Isomap, MatchesAFloydWarshallAndDenseMdsOracle) {
  // Sizes on both sides of the switch from the dense eigen-solver to Lanczos (200).
  for (const Index n : {Index{90}, Index{260}}) {
    const duet::ManifoldSample s = duet::s_curve({.points = n, .noise = 0.0, .seed = 5});
    const Index k = 10;
    duet::Isomap iso{{.k = k, .dimension = 2}};
    iso.fit(s.points);
    const Matrix geodesics = floyd_warshall_geodesics(s.points, k);
    ASSERT_TRUE(geodesics.allFinite()) << "oracle graph disconnected for N = " << n;
    const Matrix expected = dense_mds(geodesics, 2);
    const double scale = expected.cwiseAbs().maxCoeff();
    EXPECT_MATRIX_NEAR(iso.embedding(), expected, 0.0, 1e-7 * scale);
    // Residual variance: 1 − ρ² over all pairs, with ρ from duet::pearson.
    const auto [g, e] = pair_series(geodesics, iso.embedding());
    const double rho = duet::pearson(g, e);
    EXPECT_NEAR(iso.residual_variance(), 1.0 - rho * rho, 1e-9) << "N = " << n;
    EXPECT_EQ(iso.dimension(), 2);
    EXPECT_EQ(iso.input_dimension(), 3);
    ASSERT_EQ(iso.eigenvalues().size(), 2);
    EXPECT_GT(iso.eigenvalues()[0], iso.eigenvalues()[1]);
    // ‖row r‖² = λ_r: the coordinates are √λ·v with unit v.
    EXPECT_NEAR(iso.embedding().row(0).squaredNorm(), iso.eigenvalues()[0],
                1e-9 * iso.eigenvalues()[0]);
    EXPECT_TRUE(iso.landmarks().empty());
  }
}

TEST(Isomap, UnrollsTheSwissRoll) {
  // Recorded (g++ 12, -O2, seed 1): |ρ_s(row 0, t)| = 0.99995 and |ρ_s(row 1, h)| = 0.9960
  // exact; 0.99995 and 0.9963 with 200 landmarks; residual variance 0.0005 both. (Seeds 3
  // and 9 draw a roll whose 10-NN graph short-circuits two layers, as scikit-learn's
  // would: see ResidualVarianceSeparatesGoodFromBadFits.)
  const duet::ManifoldSample s = duet::swiss_roll({.points = 1000, .noise = 0.0, .seed = 1});
  duet::Isomap exact{{.k = 10, .dimension = 2}};
  exact.fit(s.points);
  EXPECT_GT(abs_spearman(exact.embedding(), 0, s.coordinates, 0), 0.9995);
  EXPECT_GT(abs_spearman(exact.embedding(), 1, s.coordinates, 1), 0.99);
  EXPECT_LT(exact.residual_variance(), 0.002);

  duet::Isomap landmark{{.k = 10, .dimension = 2, .landmarks = 200}};
  landmark.fit(s.points);
  EXPECT_GT(abs_spearman(landmark.embedding(), 0, s.coordinates, 0), 0.9995);
  EXPECT_GT(abs_spearman(landmark.embedding(), 1, s.coordinates, 1), 0.99);
  EXPECT_LT(landmark.residual_variance(), 0.002);
  EXPECT_EQ(landmark.landmarks().size(), 200u);
  // Row 0 carries the most variance after the principal-axes step, and the embedding is
  // centred.
  EXPECT_GT(landmark.embedding().row(0).squaredNorm(), landmark.embedding().row(1).squaredNorm());
  EXPECT_NEAR(landmark.embedding().row(0).mean(), 0.0, 1e-9 * landmark.embedding().cwiseAbs().maxCoeff());
}

TEST(Isomap, AllPointsAsLandmarksReproduceExactIsomap) {
  // Triangulating a landmark from its own distances returns its MDS coordinates, which are
  // already centred and on their principal axes: landmarks = N is exact Isomap.
  const duet::ManifoldSample s = duet::s_curve({.points = 240, .noise = 0.0, .seed = 8});
  duet::Isomap exact{{.k = 8, .dimension = 2}};
  duet::Isomap landmark{{.k = 8, .dimension = 2, .landmarks = 240}};
  exact.fit(s.points);
  landmark.fit(s.points);
  const double scale = exact.embedding().cwiseAbs().maxCoeff();
  EXPECT_MATRIX_NEAR(landmark.embedding(), exact.embedding(), 0.0, 1e-7 * scale);
  EXPECT_MATRIX_NEAR(landmark.eigenvalues(), exact.eigenvalues(), 1e-9, 0.0);
  // Every ordered pair once each way is every unordered pair twice: the same ρ.
  EXPECT_NEAR(landmark.residual_variance(), exact.residual_variance(), 1e-9);
  std::vector<Index> sorted = landmark.landmarks();
  std::sort(sorted.begin(), sorted.end());
  for (Index i = 0; i < 240; ++i) EXPECT_EQ(sorted[static_cast<std::size_t>(i)], i);
}

TEST(Isomap, ChoosesLandmarksByMaxMinFromASeededStart) {
  const duet::ManifoldSample s = duet::swiss_roll({.points = 300, .noise = 0.0, .seed = 4});
  duet::Isomap iso{{.k = 10, .dimension = 2, .landmarks = 20, .seed = 7}};
  iso.fit(s.points);
  const std::vector<Index>& marks = iso.landmarks();
  ASSERT_EQ(marks.size(), 20u);
  // Each landmark after the first is the frame farthest from all earlier ones.
  for (std::size_t l = 1; l < marks.size(); ++l) {
    Index farthest = -1;
    double best = -1.0;
    for (Index i = 0; i < s.points.cols(); ++i) {
      double nearest = std::numeric_limits<double>::infinity();
      for (std::size_t m = 0; m < l; ++m)
        nearest = std::min(nearest, (s.points.col(i) - s.points.col(marks[m])).squaredNorm());
      if (nearest > best) {
        best = nearest;
        farthest = i;
      }
    }
    EXPECT_EQ(marks[l], farthest) << "landmark " << l;
  }
  // Another seed starts elsewhere.
  duet::Isomap other{{.k = 10, .dimension = 2, .landmarks = 20, .seed = 8}};
  other.fit(s.points);
  EXPECT_NE(other.landmarks().front(), marks.front());
  EXPECT_NE(other.landmarks(), marks);
}

TEST(Isomap, DisconnectedGraphNamesKAndTheComponentCount) {
  Matrix x = support::normal(3, 60, 11);
  x.rightCols(30).array() += 100.0;  // two clusters far apart
  duet::Isomap iso{{.k = 3, .dimension = 2}};
  EXPECT_TRUE(support::throws_with<duet::InvalidArgument>(
      [&] { iso.fit(x); }, {"Isomap::fit", "2 components", "Params::k = 3", "increase k"}));
  EXPECT_EQ(iso.dimension(), 0);
  duet::Isomap landmark{{.k = 3, .dimension = 2, .landmarks = 10}};
  EXPECT_TRUE(support::throws_with<duet::InvalidArgument>([&] { landmark.fit(x); },
                                                          {"2 components", "Params::k = 3"}));
}

TEST(Isomap, IsBitIdenticalAcrossThreadCountsAndRepeatedFits) {
  // 300 frames and 250 landmarks: both MDS problems take the Lanczos path; shortest paths and
  // the residual run threaded.
  const duet::ManifoldSample s = duet::swiss_roll({.points = 300, .noise = 0.0, .seed = 6});
  for (const Index landmarks : {Index{0}, Index{250}}) {
    duet::Isomap one{{.k = 10, .dimension = 2, .landmarks = landmarks, .threads = 1}};
    duet::Isomap two{{.k = 10, .dimension = 2, .landmarks = landmarks, .threads = 2}};
    duet::Isomap three{{.k = 10, .dimension = 2, .landmarks = landmarks, .threads = 3}};
    one.fit(s.points);
    two.fit(s.points);
    three.fit(s.points);
    EXPECT_TRUE(one.embedding() == two.embedding()) << "landmarks " << landmarks;
    EXPECT_TRUE(one.embedding() == three.embedding()) << "landmarks " << landmarks;
    EXPECT_EQ(one.residual_variance(), two.residual_variance());
    EXPECT_TRUE(one.eigenvalues() == two.eigenvalues());
    EXPECT_EQ(one.landmarks(), two.landmarks());
    const Matrix first = two.embedding();
    two.fit(s.points);
    EXPECT_TRUE(two.embedding() == first) << "refit, landmarks " << landmarks;
  }
}

TEST(Isomap, MdsProductIsBitIdenticalAcrossThreadCounts) {
  // Exact Isomap threads its Lanczos products only from N = 2 000 on; check the product
  // itself on a smaller matrix, against the dense −½·J·S·J·x.
  const Index n = 301;
  const Matrix points = support::normal(3, n, 21);
  Matrix squared(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) squared(i, j) = (points.col(i) - points.col(j)).squaredNorm();
  const Vector x = support::normal(n, 1, 22);
  Vector one(n), three(n);
  duet::detail::CentredSquaredDistances(squared, 1).perform_op(x.data(), one.data());
  duet::detail::CentredSquaredDistances(squared, 3).perform_op(x.data(), three.data());
  EXPECT_TRUE(one == three);
  const Matrix j = Matrix::Identity(n, n) - Matrix::Constant(n, n, 1.0 / static_cast<double>(n));
  const Vector expected = -0.5 * (j * (squared * (j * x)));
  EXPECT_MATRIX_NEAR(one, expected, 0.0, 1e-10 * expected.cwiseAbs().maxCoeff());
}

TEST(Isomap, FixesEachCoordinateSignByItsLargestEntry) {
  const duet::ManifoldSample s = duet::s_curve({.points = 300, .noise = 0.0, .seed = 2});
  for (const Index landmarks : {Index{0}, Index{50}}) {
    duet::Isomap iso{{.k = 10, .dimension = 2, .landmarks = landmarks}};
    iso.fit(s.points);
    for (Index r = 0; r < 2; ++r) {
      Index largest = 0;
      iso.embedding().row(r).cwiseAbs().maxCoeff(&largest);
      EXPECT_GT(iso.embedding()(r, largest), 0.0) << "row " << r << ", landmarks " << landmarks;
    }
  }
  // Mirroring the frames does not change the embedding.
  duet::Isomap iso{{.k = 10, .dimension = 2}}, mirrored{{.k = 10, .dimension = 2}};
  iso.fit(s.points);
  mirrored.fit(-s.points);
  EXPECT_MATRIX_NEAR(mirrored.embedding(), iso.embedding(), 0.0,
                     1e-9 * iso.embedding().cwiseAbs().maxCoeff());
}

TEST(Isomap, ReportsShortestPathProgressAndCancelsWithoutChange) {
  const duet::ManifoldSample s = duet::swiss_roll({.points = 300, .noise = 0.0, .seed = 1});
  for (const Index landmarks : {Index{0}, Index{40}}) {
    std::vector<duet::Progress> seen;
    bool cancel = false;
    duet::Isomap iso{{.k = 10,
                      .dimension = 2,
                      .landmarks = landmarks,
                      .threads = 2,
                      .progress = [&](const duet::Progress& p) {
                        seen.push_back(p);
                        return !cancel;
                      }}};
    iso.fit(s.points);
    const Index sources = landmarks == 0 ? 300 : landmarks;
    ASSERT_FALSE(seen.empty());
    for (std::size_t i = 0; i < seen.size(); ++i) {
      EXPECT_EQ(seen[i].stage, "shortest paths");
      EXPECT_EQ(seen[i].total, sources);
      if (i > 0) {
        EXPECT_GT(seen[i].done, seen[i - 1].done);
      }
    }
    EXPECT_EQ(seen.back().done, sources);
    // Progress does not change the result.
    duet::Isomap quiet{{.k = 10, .dimension = 2, .landmarks = landmarks}};
    quiet.fit(s.points);
    EXPECT_TRUE(quiet.embedding() == iso.embedding());

    const Matrix before = iso.embedding();
    const double residual = iso.residual_variance();
    const std::vector<Index> marks = iso.landmarks();
    cancel = true;
    seen.clear();
    const duet::ManifoldSample other = duet::s_curve({.points = 200, .noise = 0.0, .seed = 1});
    EXPECT_TRUE(support::throws_with<duet::Cancelled>([&] { iso.fit(other.points); },
                                                      {"Isomap::fit", "shortest paths"}));
    EXPECT_EQ(seen.size(), 1u);
    EXPECT_TRUE(iso.embedding() == before);
    EXPECT_EQ(iso.residual_variance(), residual);
    EXPECT_EQ(iso.landmarks(), marks);
  }
}

TEST(Isomap, RejectsBadInputNamingTheProblem) {
  const duet::ManifoldSample s = duet::swiss_roll({.points = 40, .noise = 0.0, .seed = 9});
  duet::Isomap iso{{.k = 10, .dimension = 2}};
  // k ≥ N.
  EXPECT_TRUE(support::throws_with([&] { iso.fit(s.points.leftCols(10)); },
                                   {"Isomap::fit", "Params::k is 10", "10 frames"}));
  // Duplicate points.
  Matrix duplicated = s.points;
  duplicated.col(17) = duplicated.col(4);
  EXPECT_TRUE(support::throws_with([&] { iso.fit(duplicated); },
                                   {"Isomap::fit", "frames 4 and 17", "identical"}));
  // Too few frames for the dimension.
  duet::Isomap small{{.k = 1, .dimension = 2}};
  EXPECT_TRUE(support::throws_with([&] { small.fit(s.points.leftCols(3)); },
                                   {"Isomap::fit", "only 3 frames", "at least 4"}));
  // More dimensions than channels.
  duet::Isomap tall{{.k = 5, .dimension = 4}};
  EXPECT_TRUE(support::throws_with([&] { tall.fit(s.points); },
                                   {"Isomap::fit", "Params::dimension is 4"}));
  // NaN.
  Matrix nan = s.points;
  nan(1, 12) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(support::throws_with([&] { iso.fit(nan); }, {"Isomap::fit", "NaN", "frame 12"}));
  // Empty.
  EXPECT_TRUE(support::throws_with([&] { iso.fit(Matrix(3, 0)); }, {"Isomap::fit", "empty"}));
  // More landmarks than frames.
  duet::Isomap many{{.k = 5, .dimension = 2, .landmarks = 41}};
  EXPECT_TRUE(support::throws_with([&] { many.fit(s.points); },
                                   {"Isomap::fit", "Params::landmarks is 41", "40 frames"}));
  EXPECT_EQ(iso.dimension(), 0);  // nothing was committed

  // Bad Params.
  using P = duet::Isomap::Params;
  EXPECT_TRUE(support::throws_with([] { duet::Isomap{P{.k = 0}}; },
                                   {"Isomap::Isomap", "Params::k is 0"}));
  EXPECT_TRUE(support::throws_with([] { duet::Isomap{P{.dimension = 0}}; },
                                   {"Isomap::Isomap", "Params::dimension is 0"}));
  EXPECT_TRUE(support::throws_with([] { duet::Isomap{P{.dimension = 2, .landmarks = 2}}; },
                                   {"Isomap::Isomap", "Params::landmarks is 2", "at least"}));
  EXPECT_TRUE(support::throws_with([] { duet::Isomap{P{.landmarks = -1}}; },
                                   {"Isomap::Isomap", "Params::landmarks is -1"}));
  EXPECT_TRUE(support::throws_with([] { duet::Isomap{P{.threads = -1}}; },
                                   {"Isomap::Isomap", "Params::threads is -1"}));
}

TEST(Isomap, DegenerateLandmarksThrowNumericalError) {
  // Three landmarks on a curve are collinear in geodesic distance: their MDS has one
  // dimension, not two.
  const Helix h;
  duet::Isomap iso{{.k = 2, .dimension = 2, .landmarks = 3}};
  EXPECT_TRUE(support::throws_with<duet::NumericalError>(
      [&] { iso.fit(h.points()); }, {"Isomap::fit", "3 landmarks", "Params::dimension = 2"}));
}

TEST(Isomap, ResidualVarianceSeparatesGoodFromBadFits) {
  // Recorded: flat sheet 2-D 0.0036, 1-D 0.54; swiss roll (seed 1) 2-D 0.0005, 1-D 0.016;
  // a roll (seed 3) whose 10-NN graph bridges two layers, 2-D 0.042.
  const Matrix sheet = flat_sheet(400, 10.0, 3);
  duet::Isomap flat2{{.k = 10, .dimension = 2}}, flat1{{.k = 10, .dimension = 1}};
  flat2.fit(sheet);
  flat1.fit(sheet);
  EXPECT_LT(flat2.residual_variance(), 0.01);
  EXPECT_GT(flat1.residual_variance(), 0.3);

  const duet::ManifoldSample roll = duet::swiss_roll({.points = 1000, .noise = 0.0, .seed = 1});
  duet::Isomap roll2{{.k = 10, .dimension = 2}}, roll1{{.k = 10, .dimension = 1}};
  roll2.fit(roll.points);
  roll1.fit(roll.points);
  EXPECT_LT(roll2.residual_variance(), 0.002);
  EXPECT_GT(roll1.residual_variance(), 10.0 * roll2.residual_variance());

  const duet::ManifoldSample bridged = duet::swiss_roll({.points = 1000, .noise = 0.0, .seed = 3});
  duet::Isomap shorted{{.k = 10, .dimension = 2}};
  shorted.fit(bridged.points);
  EXPECT_GT(shorted.residual_variance(), 0.02);
}

TEST(Isomap, DefaultsAreValidAndCopiesAreIndependent) {
  duet::Isomap iso;
  EXPECT_EQ(iso.params().k, 10);
  EXPECT_EQ(iso.params().dimension, 2);
  EXPECT_EQ(iso.params().landmarks, 0);
  EXPECT_EQ(iso.dimension(), 0);
  EXPECT_EQ(iso.input_dimension(), 0);
  EXPECT_EQ(iso.embedding().size(), 0);
  const duet::ManifoldSample s = duet::swiss_roll({.points = 200, .noise = 0.0, .seed = 5});
  iso.fit(s.points);
  duet::Isomap copy = iso;
  EXPECT_TRUE(copy.embedding() == iso.embedding());
  copy.fit(duet::s_curve({.points = 150, .noise = 0.0, .seed = 5}).points);
  EXPECT_EQ(iso.embedding().cols(), 200);
  EXPECT_EQ(copy.embedding().cols(), 150);
}

}  // namespace
}  // namespace isomap_test
