#include <duet/map/linear.hpp>
#include <duet/map/windowed.hpp>

#include <support/support.hpp>

#include <vector>

namespace windowed_test {
namespace {

// y_t = A·x_{t−(w−1)} + b, with the sequence's first frame standing in before its start.
duet::Matrix delayed(const duet::Matrix& x, const duet::Matrix& a, const duet::Vector& b,
                     duet::Index delay) {
  duet::Matrix y(a.rows(), x.cols());
  for (duet::Index t = 0; t < x.cols(); ++t) y.col(t) = a * x.col(std::max<duet::Index>(0, t - delay)) + b;
  return y;
}

TEST(WindowedTest, RecoversADelayedLinearMapExactly) {
  for (duet::Index w : {1, 3, 10}) {
    const duet::Matrix a = support::normal(2, 3, 40);
    const duet::Vector b = support::normal(2, 1, 41);
    const std::vector<duet::Matrix> in = {support::normal(3, 120, 42), support::normal(3, 80, 43)};
    std::vector<duet::Matrix> out;
    for (const duet::Matrix& x : in) out.push_back(delayed(x, a, b, w - 1));
    duet::Windowed<duet::Linear> mapper{{.window = w}};
    mapper.fit(in, out);
    // The oldest slot of the window carries the map; every other slot has no weight.
    const duet::Matrix& weights = mapper.inner().weights();
    EXPECT_MATRIX_NEAR(weights.leftCols(3), a, 0.0, 1e-9);
    EXPECT_NEAR(weights.rightCols(3 * (w - 1)).norm(), 0.0, 1e-9);
    // Live, frame by frame, from a fresh state for each sequence.
    auto state = mapper.initial_state();
    duet::Vector y(2);
    for (std::size_t s = 0; s < in.size(); ++s) {
      mapper.reset(state);
      for (duet::Index t = 0; t < in[s].cols(); ++t) {
        mapper.step(state, in[s].col(t), y);
        ASSERT_TRUE(support::matrix_near(y, out[s].col(t), 0.0, 1e-9))
            << "window " << w << " sequence " << s << " frame " << t;
      }
    }
  }
}

TEST(WindowedTest, WindowsArePaddedWithTheFirstFrameAndOldestFirst) {
  duet::Matrix x(1, 4);
  x << 1, 2, 3, 4;
  const duet::Matrix windows = duet::Windowed<duet::Linear>::stack(x, 3);
  duet::Matrix expected(3, 4);
  expected << 1, 1, 1, 2,  //
      1, 1, 2, 3,          //
      1, 2, 3, 4;
  EXPECT_EQ(windows, expected);
}

TEST(WindowedTest, WindowsNeverCrossSequences) {
  // Output = the frame w−1 back. Were the second sequence's windows filled from the end of
  // the first, its first outputs would be the first sequence's last frames.
  const duet::Index w = 4;
  const duet::Matrix a = duet::Matrix::Identity(1, 1);
  const duet::Vector b = duet::Vector::Zero(1);
  const std::vector<duet::Matrix> in = {support::normal(1, 30, 44),
                                        duet::Matrix::Constant(1, 30, 100.0) + support::normal(1, 30, 45)};
  std::vector<duet::Matrix> out;
  for (const duet::Matrix& x : in) out.push_back(delayed(x, a, b, w - 1));
  duet::Windowed<duet::Linear> mapper{{.window = w}};
  mapper.fit(in, out);
  auto state = mapper.initial_state();
  duet::Vector y(1);
  for (duet::Index t = 0; t < 30; ++t) mapper.step(state, in[0].col(t), y);
  mapper.reset(state);
  mapper.step(state, in[1].col(0), y);
  EXPECT_NEAR(y[0], in[1](0, 0), 1e-9);
}

TEST(WindowedTest, RejectsAWindowLongerThanASequence) {
  const std::vector<duet::Matrix> in = {support::normal(2, 20, 1), support::normal(2, 5, 2)};
  const std::vector<duet::Matrix> out = {support::normal(1, 20, 3), support::normal(1, 5, 4)};
  duet::Windowed<duet::Linear> mapper{{.window = 6}};
  EXPECT_TRUE(support::throws_with([&] { mapper.fit(in, out); },
                                   {"Windowed::fit", "Params::window is 6 frames but sequence 1 has only 5"}));
  EXPECT_TRUE(support::throws_with([] { duet::Windowed<duet::Linear>{{.window = 0}}; },
                                   {"Params::window is 0"}));
}

}  // namespace
}  // namespace windowed_test
