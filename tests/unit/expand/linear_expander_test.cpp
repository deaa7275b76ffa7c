#include <duet/expand/linear_expander.hpp>
#include <duet/reduce/pca.hpp>

#include <support/support.hpp>

namespace linear_expander_test {
namespace {

// Over a PCA embedding the least-squares affine map is PCA's own inverse: the residuals of
// the frames are orthogonal to the retained components, so the fit recovers μ + s ⊙ (C·y).
TEST(LinearExpanderTest, OverPcaItIsPcaInverse) {
  const duet::Matrix frames = support::trajectory(12, 400, 3) + 0.1 * support::normal(12, 400, 4);
  duet::Pca pca{{.dimension = 3}};
  pca.fit(frames);
  duet::LinearExpander expander;
  expander.fit(pca.embedding(), frames);
  auto state = expander.initial_state();
  duet::Vector ours(12), theirs(12);
  const duet::Matrix probes = support::normal(3, 20, 5);  // also far outside the training set
  for (duet::Index j = 0; j < probes.cols(); ++j) {
    expander.expand(state, probes.col(j), ours);
    pca.reconstruct(probes.col(j), theirs);
    EXPECT_MATRIX_NEAR(ours, theirs, 0.0, 1e-9);
  }
  EXPECT_EQ(expander.input_dimension(), 3);
  EXPECT_EQ(expander.output_dimension(), 12);
}

TEST(LinearExpanderTest, RejectsBadInput) {
  duet::LinearExpander expander;
  EXPECT_TRUE(support::throws_with(
      [&] { expander.fit(support::normal(2, 10, 1), support::normal(4, 9, 2)); },
      {"LinearExpander::fit", "10 points and 9 frames"}));
  duet::Matrix nan = support::normal(2, 10, 1);
  nan(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(support::throws_with([&] { expander.fit(nan, support::normal(4, 10, 2)); },
                                   {"LinearExpander::fit"}));
}

}  // namespace
}  // namespace linear_expander_test
