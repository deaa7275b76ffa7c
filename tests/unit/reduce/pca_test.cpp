#include <duet/reduce/pca.hpp>

#include <support/support.hpp>

#include <Eigen/QR>

namespace pca_test {
namespace {

// Frames on a known affine subspace: x = b + Q·diag(sd)·z with orthonormal Q and
// uncorrelated, whitened z, so the variances along Q's columns are exactly sd².
struct Subspace {
  duet::Matrix frames, basis;
  duet::Vector offset, sd;
};

Subspace affine_subspace(duet::Index dim, duet::Vector sd, duet::Index frames, std::uint64_t seed) {
  const duet::Index rank = sd.size();
  Eigen::HouseholderQR<duet::Matrix> qr(support::normal(dim, dim, seed));
  const duet::Matrix q = qr.householderQ() * duet::Matrix::Identity(dim, rank);
  // Whiten the latent draws exactly: centred, orthogonal rows of norm sqrt(T).
  duet::Matrix z = support::normal(rank, frames, seed + 1);
  z = z.colwise() - z.rowwise().mean();
  Eigen::HouseholderQR<duet::Matrix> zqr(z.transpose());
  duet::Matrix white = (zqr.householderQ() * duet::Matrix::Identity(frames, rank)).transpose();
  white *= std::sqrt(static_cast<double>(frames));
  const duet::Vector offset = support::normal(dim, 1, seed + 2);
  duet::Matrix x = (q * sd.asDiagonal() * white).colwise() + offset;
  return {x, q, offset, sd};
}

TEST(PcaTest, RecoversVarianceRatiosOfAKnownSubspace) {
  const duet::Vector sd = (duet::Vector(3) << 3.0, 2.0, 1.0).finished();
  const Subspace s = affine_subspace(8, sd, 400, 11);
  duet::Pca pca{{.dimension = 3}};
  pca.fit(s.frames);
  const duet::Vector ratios = pca.explained_variance_ratios();
  EXPECT_NEAR(ratios[0], 9.0 / 14.0, 1e-12);
  EXPECT_NEAR(ratios[1], 4.0 / 14.0, 1e-12);
  EXPECT_NEAR(ratios[2], 1.0 / 14.0, 1e-12);
  EXPECT_NEAR(ratios.tail(5).sum(), 0.0, 1e-12);
  EXPECT_NEAR(pca.variances()[0], 9.0, 1e-10);
  EXPECT_MATRIX_NEAR(pca.mean(), s.offset, 0.0, 1e-12);
  // The components span the subspace: each is a unit combination of its basis.
  const duet::Matrix overlap = s.basis.transpose() * pca.components();
  EXPECT_MATRIX_NEAR(overlap.cwiseAbs(), duet::Matrix::Identity(3, 3), 0.0, 1e-9);
}

TEST(PcaTest, ReconstructsSubspaceFramesExactly) {
  const Subspace s = affine_subspace(10, (duet::Vector(2) << 2.0, 0.5).finished(), 300, 12);
  duet::Pca pca{{.dimension = 2}};
  pca.fit(s.frames);
  duet::Vector y(2), x(10);
  for (duet::Index t = 0; t < s.frames.cols(); ++t) {
    pca.project(s.frames.col(t), y);
    EXPECT_MATRIX_NEAR(y, pca.embedding().col(t), 0.0, 1e-12);
    pca.reconstruct(y, x);
    ASSERT_TRUE(support::matrix_near(x, s.frames.col(t), 0.0, 1e-10)) << "frame " << t;
  }
}

TEST(PcaTest, ThresholdPicksTheSmallestSufficientDimension) {
  // Ratios 9/14 ≈ 0.643, 13/14 ≈ 0.929, 1.
  const Subspace s = affine_subspace(6, (duet::Vector(3) << 3.0, 2.0, 1.0).finished(), 300, 13);
  const auto chosen = [&](double variance) {
    duet::Pca pca{{.variance = variance}};
    pca.fit(s.frames);
    return pca.dimension();
  };
  EXPECT_EQ(chosen(0.5), 1);
  EXPECT_EQ(chosen(9.0 / 14.0), 1);  // reached exactly
  EXPECT_EQ(chosen(0.65), 2);
  EXPECT_EQ(chosen(0.97), 3);        // the default threshold
  EXPECT_EQ(chosen(1.0), 3);
  duet::Pca defaults;
  defaults.fit(s.frames);
  EXPECT_EQ(defaults.dimension(), 3);
}

TEST(PcaTest, StandardisationEqualisesChannelScales) {
  // Two independent channels, one 1000× larger: unscaled PCA sees only the large one;
  // standardised, both carry half the variance and the scales are their deviations.
  duet::Matrix frames = support::normal(2, 2000, 14);
  frames = frames.colwise() - frames.rowwise().mean();
  frames.row(0) *= 1000.0;
  duet::Pca plain{{.dimension = 2}};
  plain.fit(frames);
  EXPECT_GT(plain.explained_variance_ratios()[0], 0.999);
  duet::Pca scaled{{.dimension = 2, .standardize = true}};
  scaled.fit(frames);
  EXPECT_NEAR(scaled.scale()[0], std::sqrt(frames.row(0).squaredNorm() / 2000.0), 1e-9);
  EXPECT_NEAR(scaled.explained_variance_ratios()[0], 0.5, 0.05);
  EXPECT_NEAR(scaled.variances().sum(), 2.0, 1e-12);  // unit variance per channel
  duet::Vector y(2), x(2);
  scaled.project(frames.col(5), y);
  scaled.reconstruct(y, x);
  EXPECT_MATRIX_NEAR(x, frames.col(5), 1e-12, 1e-9);
}

TEST(PcaTest, ConstantChannelIsLeftUnscaled) {
  duet::Matrix frames = support::normal(3, 100, 15);
  frames.row(1).setConstant(4.0);
  duet::Pca pca{{.dimension = 2, .standardize = true}};
  pca.fit(frames);
  EXPECT_EQ(pca.scale()[1], 1.0);
  EXPECT_NEAR(pca.components().row(1).norm(), 0.0, 1e-12);
}

TEST(PcaTest, SignConventionIsDeterministic) {
  const Subspace s = affine_subspace(5, (duet::Vector(2) << 2.0, 1.0).finished(), 200, 16);
  duet::Pca a{{.dimension = 2}}, b{{.dimension = 2}};
  a.fit(s.frames);
  b.fit(-s.frames);  // mirrored data: same axes up to sign
  for (duet::Index j = 0; j < 2; ++j) {
    duet::Index largest;
    a.components().col(j).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(a.components()(largest, j), 0.0);
    EXPECT_MATRIX_NEAR(a.components().col(j), b.components().col(j), 0.0, 1e-9);
  }
}

TEST(PcaTest, RejectsBadInput) {
  EXPECT_TRUE(support::throws_with([] { duet::Pca{{.variance = 1.5}}; },
                                   {"Pca::Pca", "Params::variance is 1.5"}));
  EXPECT_TRUE(support::throws_with([] { duet::Pca{{.dimension = -1}}; }, {"Params::dimension"}));
  EXPECT_TRUE(support::throws_with(
      [] {
        duet::Pca pca{{.dimension = 4}};
        pca.fit(support::normal(3, 10, 1));
      },
      {"Pca::fit", "Params::dimension is 4 but the frames have 3 channels"}));
  EXPECT_TRUE(support::throws_with([] { duet::Pca{}.fit(duet::Matrix(3, 0)); }, {"is empty"}));
  duet::Matrix nan = support::normal(3, 10, 1);
  nan(2, 3) = std::nan("");
  EXPECT_TRUE(support::throws_with([&] { duet::Pca{}.fit(nan); }, {"NaN or Inf in frame 3"}));
}

}  // namespace
}  // namespace pca_test
