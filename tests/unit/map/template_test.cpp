#include <duet/map/template.hpp>

#include <duet/model/serialization.hpp>

#include <support/model_files.hpp>
#include <support/support.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <numbers>
#include <vector>

namespace template_test {
namespace {

using duet::Index;
using duet::Matrix;
using duet::Vector;

// Cheapest monotone path from (i, j) to (n − 1, m − 1), every path enumerated recursively
// (no memo): independent of dtw's dynamic programme.
double brute_force(const Matrix& a, const Matrix& b, Index i, Index j) {
  const double local = (a.col(i) - b.col(j)).squaredNorm();
  if (i == a.cols() - 1 && j == b.cols() - 1) return local;
  double best = std::numeric_limits<double>::infinity();
  if (i + 1 < a.cols()) best = std::min(best, brute_force(a, b, i + 1, j));
  if (j + 1 < b.cols()) best = std::min(best, brute_force(a, b, i, j + 1));
  if (i + 1 < a.cols() && j + 1 < b.cols()) best = std::min(best, brute_force(a, b, i + 1, j + 1));
  return local + best;
}

// A valid path: (0, 0) to (n − 1, m − 1) by (1, 0), (0, 1) or (1, 1).
::testing::AssertionResult valid_path(const duet::DtwAlignment& al, Index n, Index m) {
  if (al.path.empty()) return ::testing::AssertionFailure() << "empty path";
  if (al.path.front()[0] != 0 || al.path.front()[1] != 0)
    return ::testing::AssertionFailure() << "does not start at (0, 0)";
  if (al.path.back()[0] != n - 1 || al.path.back()[1] != m - 1)
    return ::testing::AssertionFailure() << "does not end at (n − 1, m − 1)";
  for (std::size_t k = 1; k < al.path.size(); ++k) {
    const Index di = al.path[k][0] - al.path[k - 1][0], dj = al.path[k][1] - al.path[k - 1][1];
    if (di < 0 || dj < 0 || di > 1 || dj > 1 || di + dj == 0)
      return ::testing::AssertionFailure() << "bad step " << di << "," << dj << " at " << k;
  }
  return ::testing::AssertionSuccess();
}

bool same_bits(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}

TEST(DtwTest, EqualsTheBruteForceMinimumOverEveryPath) {
  int cases = 0;
  for (const std::uint64_t seed : {11u, 12u, 13u})
    for (Index p = 1; p <= 3; ++p)
      for (Index n = 1; n <= 6; ++n)
        for (Index m = 1; m <= 6; ++m) {
          const std::uint64_t s = seed * 1000 + static_cast<std::uint64_t>(p * 100 + n * 10 + m);
          const Matrix a = support::normal(p, n, s), b = support::normal(p, m, s + 500000);
          const duet::DtwAlignment al = duet::dtw(a, b);
          const double reference = brute_force(a, b, 0, 0);
          // Both are sums of at most 11 squared distances in a different order: 1e-12 relative.
          ASSERT_NEAR(al.cost, reference, 1e-12 * reference) << "seed " << s;
          ASSERT_TRUE(valid_path(al, n, m)) << "seed " << s;
          double own = 0.0;
          for (const auto& [i, j] : al.path) own += (a.col(i) - b.col(j)).squaredNorm();
          ASSERT_NEAR(own, al.cost, 1e-12 * al.cost) << "seed " << s;
          ++cases;
        }
  EXPECT_EQ(cases, 3 * 3 * 36);
}

TEST(DtwTest, ASequenceMatchesItselfAlongTheDiagonalAtNoCost) {
  const Matrix a = support::trajectory(3, 25, 5);
  const duet::DtwAlignment al = duet::dtw(a, a);
  EXPECT_EQ(al.cost, 0.0);
  ASSERT_EQ(al.path.size(), 25u);
  for (std::size_t k = 0; k < al.path.size(); ++k) {
    EXPECT_EQ(al.path[k][0], static_cast<Index>(k));
    EXPECT_EQ(al.path[k][1], static_cast<Index>(k));
  }
}

TEST(DtwTest, RejectsEmptyMismatchedAndNonFiniteSequences) {
  const Matrix a = support::normal(2, 4, 1);
  EXPECT_TRUE(support::throws_with([&] { (void)duet::dtw(Matrix(2, 0), a); },
                                   {"dtw", "sequences of 0 and 4 frames", "at least one each"}));
  EXPECT_TRUE(support::throws_with([&] { (void)duet::dtw(a, support::normal(3, 4, 2)); },
                                   {"dtw", "sequences of 2 and 3 channels", "expected as many"}));
  Matrix bad = a;
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(support::throws_with([&] { (void)duet::dtw(a, bad); }, {"dtw", "NaN or Inf"}));
  bad(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(support::throws_with([&] { (void)duet::dtw(bad, a); }, {"dtw", "NaN or Inf"}));
}

TEST(TemplateTest, OneSequenceIsItsOwnTemplate) {
  const std::vector<Matrix> users = {support::trajectory(3, 30, 7)};
  const std::vector<Matrix> responders = {support::trajectory(2, 30, 8)};
  duet::Template t{{.resolution = 1.0}};  // the medoid's own rate (the default halves it)
  t.fit(users, responders);
  // Aligned to itself frame for frame, each template frame is the mean of one frame: exact.
  EXPECT_TRUE(same_bits(t.user_mean(), users[0]));
  EXPECT_TRUE(same_bits(t.responder_mean(), responders[0]));
  EXPECT_EQ(t.user_variance(), Matrix::Zero(3, 30));
  EXPECT_EQ(t.responder_variance(), Matrix::Zero(2, 30));
  EXPECT_EQ(t.length(), 30);
  EXPECT_EQ(t.cost(), 0.0);
  ASSERT_EQ(t.state_paths().size(), 1u);
  for (std::size_t k = 0; k < 30; ++k) EXPECT_EQ(t.state_paths()[0][k], static_cast<Index>(k));
}

// A helix segment c(u), u ∈ [0, 1]; |c''(u)| = (1.5π)² everywhere.
constexpr double turn = 1.5 * std::numbers::pi;
Vector curve(double u) { return Vector{{std::cos(turn * u), std::sin(turn * u), u}}; }

// Copies of the curve sampled at different speeds and lengths: frame t of copy k is at
// u = (t / (T − 1))^γ. The responder is a fixed linear map of the user.
struct Warped {
  std::vector<Matrix> users, responders;
  std::vector<std::vector<double>> u;  // the curve parameter of every frame
  Matrix map{{2.0, 0.0, 0.0}, {0.0, 0.0, -3.0}, {1.0, 1.0, 0.0}};
  Vector offset{{1.0, 0.0, -0.5}};
  Warped() {
    const Index lengths[] = {40, 47, 55, 36};
    const double gammas[] = {1.0, 0.8, 1.25, 1.1};
    for (int k = 0; k < 4; ++k) {
      const Index n = lengths[k];
      Matrix x(3, n);
      std::vector<double> uk;
      for (Index t = 0; t < n; ++t) {
        uk.push_back(std::pow(static_cast<double>(t) / static_cast<double>(n - 1), gammas[k]));
        x.col(t) = curve(uk.back());
      }
      users.push_back(x);
      responders.push_back((map * x).colwise() + offset);
      u.push_back(uk);
    }
  }
};

TEST(TemplateTest, AveragesTimeWarpedCopiesOntoTheCurve) {
  const Warped data;
  // Tolerance 0: DBA runs until the alignments stop changing, so the last alignments (to the
  // template itself) are the ones its frames average, and can be recomputed below. Resolution
  // 1: DBA from the medoid itself, whose total cost the final one cannot exceed (checked at
  // the end; a coarser start has fewer frames and may end above it).
  duet::Template t{{.iterations = 20, .tolerance = 0.0, .resolution = 1.0}};
  t.fit(data.users, data.responders);
  EXPECT_LT(t.iterations(), 20);  // converged (5 rounds measured)
  const Index n = t.length();
  ASSERT_GT(n, 1);
  // Each template frame is the mean of curve points c(uᵢ) with weights λᵢ. With ū = Σλᵢuᵢ,
  // Taylor around ū gives c(uᵢ) = c(ū) + c'(ū)(uᵢ − ū) + Rᵢ with |Rᵢ| ≤ ½·max|c''|·(uᵢ − ū)²,
  // and the linear terms cancel, so |mean − c(ū)| ≤ ½·(1.5π)²·Var(u). Recompute the final
  // alignments (the template's own last step) to get each frame's Var(u) and check it.
  std::vector<double> su(static_cast<std::size_t>(n), 0.0), su2(su), count(su);
  for (std::size_t k = 0; k < data.users.size(); ++k)
    for (const auto& [s, f] : duet::dtw(t.user_mean(), data.users[k]).path) {
      const double u = data.u[k][static_cast<std::size_t>(f)];
      su[static_cast<std::size_t>(s)] += u;
      su2[static_cast<std::size_t>(s)] += u * u;
      count[static_cast<std::size_t>(s)] += 1.0;
    }
  double worst = 0.0, widest = 0.0;
  for (Index s = 0; s < n; ++s) {
    const auto i = static_cast<std::size_t>(s);
    const double mean_u = su[i] / count[i];
    const double var_u = std::max(su2[i] / count[i] - mean_u * mean_u, 0.0);
    const double off = (t.user_mean().col(s) - curve(mean_u)).norm();
    // + 1e-12 for the rounding of the means and of Var(u) computed from two sums.
    EXPECT_LE(off, 0.5 * turn * turn * var_u + 1e-12) << "template frame " << s;
    worst = std::max(worst, off);
    widest = std::max(widest, std::sqrt(var_u));
  }
  // Measured: sd(u) ≤ 0.0106 and |off| ≤ 0.00124. The bound lets a template frame gather
  // frames up to the widest sampling step of any copy (0.047, the γ = 0.8 copy's first) on
  // either side: sd(u) < 0.05, hence |off| < ½·(1.5π)²·0.05² ≈ 0.028.
  EXPECT_LT(widest, 0.05);
  EXPECT_LT(worst, 0.028);
  // The path pins (0, 0) and (N − 1, T − 1): frame 0 averages every copy's c(0) with its
  // neighbours, frame N − 1 every copy's c(1), within the same 0.028.
  EXPECT_LT((t.user_mean().col(0) - curve(0.0)).norm(), 0.028);
  EXPECT_LT((t.user_mean().col(n - 1) - curve(1.0)).norm(), 0.028);
  // State paths: one entry per frame, non-decreasing from 0 to N − 1.
  ASSERT_EQ(t.state_paths().size(), data.users.size());
  for (std::size_t k = 0; k < data.users.size(); ++k) {
    const std::vector<Index>& path = t.state_paths()[k];
    ASSERT_EQ(static_cast<Index>(path.size()), data.users[k].cols());
    EXPECT_EQ(path.front(), 0);
    EXPECT_EQ(path.back(), n - 1);
    for (std::size_t f = 1; f < path.size(); ++f) EXPECT_GE(path[f], path[f - 1]) << k << " " << f;
  }
  // DBA never raises the total cost above the medoid's (each round's mean lowers the cost
  // for fixed alignments, realigning lowers it again); 1e-12 relative for rounding.
  double medoid = std::numeric_limits<double>::infinity();
  for (const Matrix& a : data.users) {
    double total = 0.0;
    for (const Matrix& b : data.users) total += duet::dtw(a, b).cost;
    medoid = std::min(medoid, total);
  }
  EXPECT_LE(t.cost(), medoid * (1.0 + 1e-12));
  double recomputed = 0.0;
  for (const Matrix& b : data.users) recomputed += duet::dtw(t.user_mean(), b).cost;
  EXPECT_EQ(t.cost(), recomputed);
  EXPECT_GE(t.iterations(), 1);
  EXPECT_LE(t.iterations(), t.params().iterations);
}

// Found by this test: with any tolerance > 0 the first round's check compares against an
// infinite previous cost (∞ − c ≤ tol·∞ holds), so fit stopped after one round.
TEST(TemplateTest, TheDefaultToleranceKeepsIteratingWhileTheCostFalls) {
  const Warped data;
  duet::Template t{{.iterations = 10}};  // the default tolerance 1e-4
  t.fit(data.users, data.responders);
  // Measured with tolerance 0: the total cost falls 0.215 (medoid) → 0.1775 → 0.1749 →
  // 0.1730 → 0.1730, by far more than 1e-4 of itself in each of the first three rounds.
  EXPECT_GE(t.iterations(), 3);
  // cost() is the cost to the final template (the rounds ended with stable alignments).
  double recomputed = 0.0;
  for (const Matrix& b : data.users) recomputed += duet::dtw(t.user_mean(), b).cost;
  EXPECT_EQ(t.cost(), recomputed);
  duet::Template exact{{.iterations = 10, .tolerance = 0.0}};
  exact.fit(data.users, data.responders);
  EXPECT_TRUE(same_bits(t.user_mean(), exact.user_mean()));
}

TEST(TemplateTest, CarriesTheResponderAlongTheUsersAlignment) {
  const Warped data;
  duet::Template t;
  t.fit(data.users, data.responders);
  // Both means average the same aligned frames, and the responder frames are M·x + b: the
  // responder template is M·(user template) + b up to rounding (sums of ≤ 20 terms of size
  // ≤ 4: 1e-12).
  const Matrix mapped = (data.map * t.user_mean()).colwise() + data.offset;
  EXPECT_MATRIX_NEAR(t.responder_mean(), mapped, 0.0, 1e-12);
  // Responder rows 0 and 1 are 2·x₀ + 1 and −3·x₂: their variances are 4× and 9× the user's.
  EXPECT_MATRIX_NEAR(t.responder_variance().row(0), 4.0 * t.user_variance().row(0), 0.0, 1e-12);
  EXPECT_MATRIX_NEAR(t.responder_variance().row(1), 9.0 * t.user_variance().row(2), 0.0, 1e-12);
  EXPECT_GE(t.user_variance().minCoeff(), 0.0);
  EXPECT_GE(t.responder_variance().minCoeff(), 0.0);
  // Warped copies do not align frame for frame: some variance is there.
  EXPECT_GT(t.user_variance().maxCoeff(), 0.0);
}

TEST(TemplateTest, TwoFitsAreBitIdentical) {
  std::vector<Matrix> users, responders;
  for (std::uint64_t k = 0; k < 3; ++k) {
    users.push_back(support::trajectory(2, 30 + static_cast<Index>(k) * 4, 20 + k));
    responders.push_back(support::trajectory(3, 30 + static_cast<Index>(k) * 4, 30 + k));
  }
  duet::Template a{{.iterations = 5}}, b{{.iterations = 5}};
  a.fit(users, responders);
  b.fit(users, responders);
  EXPECT_TRUE(same_bits(a.user_mean(), b.user_mean()));
  EXPECT_TRUE(same_bits(a.user_variance(), b.user_variance()));
  EXPECT_TRUE(same_bits(a.responder_mean(), b.responder_mean()));
  EXPECT_TRUE(same_bits(a.responder_variance(), b.responder_variance()));
  EXPECT_EQ(a.state_paths(), b.state_paths());
  EXPECT_EQ(a.cost(), b.cost());
  EXPECT_EQ(a.iterations(), b.iterations());
}

TEST(TemplateTest, RejectsBadSettingsAndSequences) {
  EXPECT_TRUE(support::throws_with([] { duet::Template{{.iterations = -1}}; },
                                   {"Template::Template", "Params::iterations is -1", "at least 0"}));
  EXPECT_TRUE(support::throws_with([] { duet::Template{{.tolerance = -1.0}}; },
                                   {"Params::tolerance is -1", "finite value >= 0"}));
  EXPECT_TRUE(support::throws_with(
      [] { duet::Template{{.tolerance = std::numeric_limits<double>::infinity()}}; },
      {"Params::tolerance is inf"}));
  const std::vector<Matrix> a = {support::normal(2, 10, 1)}, b = {support::normal(2, 9, 2)};
  EXPECT_TRUE(support::throws_with([&] { duet::Template{}.fit(a, b); },
                                   {"Template::fit", "10 input frames and 9 output frames"}));
  const std::vector<Matrix> none;
  EXPECT_TRUE(support::throws_with([&] { duet::Template{}.fit(none, none); },
                                   {"Template::fit", "no sequences"}));
}

// The medoid by its definition: the smallest total DTW cost to the others (the first on a tie).
std::size_t medoid_of(const std::vector<Matrix>& users) {
  std::size_t best = 0;
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < users.size(); ++a) {
    double total = 0.0;
    for (std::size_t b = 0; b < users.size(); ++b)
      if (b != a) total += duet::dtw(users[a], users[b]).cost;
    if (total < lowest) {
      lowest = total;
      best = a;
    }
  }
  return best;
}

// The documented resampling, written out: m = clamp(round(r·T), 1, T) frames, frame i at
// position i·(T − 1)/(m − 1) between its two neighbours (m = 1: frame 0).
Index resampled_length(double resolution, Index n) {
  return std::clamp<Index>(static_cast<Index>(std::lround(resolution * static_cast<double>(n))),
                           1, n);
}
Matrix resample(const Matrix& x, double resolution) {
  const Index n = x.cols(), m = resampled_length(resolution, n);
  Matrix out(x.rows(), m);
  for (Index i = 0; i < m; ++i) {
    const double at = m == 1 ? 0.0
                             : static_cast<double>(i * (n - 1)) / static_cast<double>(m - 1);
    const auto low = static_cast<Index>(std::floor(at));
    const Index high = std::min(low + 1, n - 1);
    const double f = at - static_cast<double>(low);
    out.col(i) = (1.0 - f) * x.col(low) + f * x.col(high);
  }
  return out;
}

TEST(TemplateTest, WithoutRoundsIsTheMeanOfTheFramesAlignedToTheResampledMedoid) {
  const Warped data;
  const std::size_t medoid = medoid_of(data.users);
  for (const double resolution : {1.0, 0.5, 0.3}) {
    SCOPED_TRACE("resolution " + std::to_string(resolution));
    duet::Template t{{.iterations = 0, .resolution = resolution}};
    t.fit(data.users, data.responders);
    // The explicit construction: align every sequence to the resampled medoid with dtw and
    // average the frames matched to each of its frames, user and responder alike.
    const Matrix start = resample(data.users[medoid], resolution);
    const Index n = start.cols();
    ASSERT_EQ(t.length(), n);
    Matrix user = Matrix::Zero(3, n), responder = Matrix::Zero(3, n);
    Vector count = Vector::Zero(n);
    double cost = 0.0;
    for (std::size_t k = 0; k < data.users.size(); ++k) {
      const duet::DtwAlignment al = duet::dtw(start, data.users[k]);
      cost += al.cost;
      for (const auto& [s, f] : al.path) {
        user.col(s) += data.users[k].col(f);
        responder.col(s) += data.responders[k].col(f);
        count(s) += 1.0;
      }
    }
    for (Index s = 0; s < n; ++s) {
      user.col(s) /= count(s);
      responder.col(s) /= count(s);
    }
    // The same sums in the same order from the same start frames (the resampling evaluates
    // (T − 1)·i/(m − 1) as the oracle does): equal bit for bit.
    EXPECT_MATRIX_NEAR(t.user_mean(), user, 0.0, 0.0);
    EXPECT_MATRIX_NEAR(t.responder_mean(), responder, 0.0, 0.0);
    EXPECT_EQ(t.cost(), cost);
    EXPECT_EQ(t.iterations(), 0);
    // Not trivially the start itself: the other copies' frames, warped onto it, move it.
    EXPECT_GT((t.user_mean() - start).cwiseAbs().maxCoeff(), 1e-3);
  }
}

TEST(TemplateTest, TheLengthIsTheRoundedShareOfTheMedoid) {
  // One sequence of T = 7 frames is its own medoid.
  const std::vector<Matrix> users = {support::trajectory(2, 7, 41)};
  const std::vector<Matrix> responders = {support::trajectory(2, 7, 42)};
  // round(r·7): 0.5 → 3.5 → 4 (halves round away from 0), 0.3 → 2.1 → 2, 0.93 → 6.51 → 7,
  // 1 → 7, 0.01 → 0.07 → 0 → at least 1, 0.15 → 1.05 → 1.
  const std::pair<double, Index> cases[] = {{0.5, 4}, {0.3, 2}, {0.93, 7},
                                            {1.0, 7}, {0.01, 1}, {0.15, 1}};
  for (const auto& [resolution, want] : cases) {
    duet::Template t{{.resolution = resolution}};
    t.fit(users, responders);
    EXPECT_EQ(t.length(), want) << "resolution " << resolution;
    EXPECT_EQ(resampled_length(resolution, 7), want);
    // Every frame is assigned a state inside the template.
    ASSERT_EQ(t.state_paths().size(), 1u);
    EXPECT_EQ(t.state_paths()[0].front(), 0);
    EXPECT_EQ(t.state_paths()[0].back(), want - 1);
  }
  // One template frame: every frame is aligned to it, so it is the mean of the whole take
  // (7 terms: 1e-12) and its variance the take's population variance.
  duet::Template one{{.resolution = 0.01}};
  one.fit(users, responders);
  EXPECT_MATRIX_NEAR(one.user_mean(), users[0].rowwise().mean(), 0.0, 1e-12);
  EXPECT_MATRIX_NEAR(one.responder_mean(), responders[0].rowwise().mean(), 0.0, 1e-12);
  const Matrix centred = users[0].colwise() - users[0].rowwise().mean();
  EXPECT_MATRIX_NEAR(one.user_variance(), centred.cwiseAbs2().rowwise().mean(), 0.0, 1e-12);
  // Several sequences: the medoid's length sets it (Warped: lengths 40, 47, 55, 36).
  const Warped data;
  const Index medoid = data.users[medoid_of(data.users)].cols();
  for (const double resolution : {0.5, 0.3, 0.77, 1.0}) {
    duet::Template t{{.resolution = resolution}};
    t.fit(data.users, data.responders);
    EXPECT_EQ(t.length(), resampled_length(resolution, medoid)) << "resolution " << resolution;
  }
  // The default is 0.5.
  EXPECT_EQ(duet::Template::Params{}.resolution, 0.5);
  EXPECT_EQ(duet::Template{}.params().resolution, 0.5);
}

TEST(TemplateTest, RejectsAResolutionOutsideZeroToOne) {
  EXPECT_TRUE(support::throws_with(
      [] { duet::Template{{.resolution = 0.0}}; },
      {"Template::Template: Params::resolution is 0 (expected a value in (0, 1])"}));
  EXPECT_TRUE(support::throws_with([] { duet::Template{{.resolution = -0.1}}; },
                                   {"Params::resolution is -0.1 (expected a value in (0, 1])"}));
  EXPECT_TRUE(support::throws_with([] { duet::Template{{.resolution = 1.5}}; },
                                   {"Params::resolution is 1.5 (expected a value in (0, 1])"}));
  EXPECT_TRUE(support::throws_with(
      [] { duet::Template{{.resolution = std::numeric_limits<double>::quiet_NaN()}}; },
      {"Params::resolution is nan"}));
  EXPECT_TRUE(support::throws_with(
      [] { duet::Template{{.resolution = std::numeric_limits<double>::infinity()}}; },
      {"Params::resolution is inf"}));
  // The edges of (0, 1]: the smallest positive double and 1 are valid.
  EXPECT_NO_THROW(duet::Template({.resolution = std::numeric_limits<double>::denorm_min()}));
  EXPECT_NO_THROW(duet::Template({.resolution = 1.0}));
}

TEST(TemplateTest, TheResolutionSurvivesARoundTrip) {
  const Warped data;
  duet::Template t{{.iterations = 2, .resolution = 0.3}};
  t.fit(data.users, data.responders);
  const duet::Template loaded = support::round_trip(t);  // also checks the bytes rewrite alike
  EXPECT_EQ(loaded.params().resolution, 0.3);
  EXPECT_EQ(loaded.params().iterations, 2);
  EXPECT_EQ(loaded.length(), t.length());
  EXPECT_TRUE(same_bits(loaded.user_mean(), t.user_mean()));
  EXPECT_TRUE(same_bits(loaded.responder_variance(), t.responder_variance()));
  EXPECT_EQ(loaded.state_paths(), t.state_paths());
  // A resolution outside (0, 1] in the file is refused by name. The settings open the
  // payload (24 header bytes, the signature and its 8-byte length): iterations, tolerance,
  // then the resolution.
  const support::Bytes good = duet::to_bytes(t);
  const std::size_t at = 24 + duet::detail::signature<duet::Template>().size() + 8 + 16;
  ASSERT_EQ(support::get_u64(good, at), std::bit_cast<std::uint64_t>(0.3));
  support::Bytes bad = good;
  support::put_u64(bad, at, std::bit_cast<std::uint64_t>(1.5));
  support::rechecksum(bad);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<duet::Template>(bad); }, {"Params::resolution is 1.5"}));
}

}  // namespace
}  // namespace template_test
