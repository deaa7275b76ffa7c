// The step test forbids allocation through Eigen's check, which needs EIGEN_RUNTIME_NO_MALLOC
// before any include; the unit-test executable defines it for every file (an ODR matter).
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif

#include <duet/map/linear.hpp>
#include <duet/map/mlp.hpp>
#include <duet/map/windowed.hpp>

#include <support/support.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace mlp_test {
namespace {

using duet::Index;
using duet::Matrix;
using duet::Mlp;
using duet::MlpSolver;
using duet::Vector;

// The loss written out frame by frame with std::tanh, independent of MlpNet's batch code.
double reference_loss(const duet::detail::MlpNet& net, const Vector& theta, const Matrix& x,
                      const Matrix& y, double alpha) {
  double sse = 0.0;
  for (Index t = 0; t < x.cols(); ++t) {
    Vector a = x.col(t);
    for (Index l = 0; l < net.layers(); ++l) {
      const Matrix w = net.weights(theta, l);
      const Vector b = net.bias(theta, l);
      Vector z(w.rows());
      for (Index i = 0; i < w.rows(); ++i) {
        z[i] = b[i];
        for (Index j = 0; j < w.cols(); ++j) z[i] += w(i, j) * a[j];
        if (l + 1 < net.layers()) z[i] = std::tanh(z[i]);
      }
      a = z;
    }
    sse += (a - y.col(t)).squaredNorm();
  }
  double penalty = 0.0;
  for (Index l = 0; l < net.layers(); ++l) penalty += net.weights(theta, l).squaredNorm();
  const double n = static_cast<double>(x.cols());
  return sse / (2.0 * n) + alpha * penalty / (2.0 * n);
}

// y = sin(k·Σ of the window's values), the window being Windowed's (oldest first, padded).
Matrix sine_of_window_sum(const Matrix& x, Index window, double k) {
  const Matrix windows = duet::Windowed<duet::Linear>::stack(x, window);
  Matrix y(1, x.cols());
  for (Index t = 0; t < x.cols(); ++t) y(0, t) = std::sin(k * windows.col(t).sum());
  return y;
}

// RMS error of a mapper run frame by frame over each sequence from a fresh state.
template <class M>
double rms_error(const M& mapper, const std::vector<Matrix>& in, const std::vector<Matrix>& out) {
  auto state = mapper.initial_state();
  Vector y(mapper.output_dimension());
  double sum = 0.0;
  Index count = 0;
  for (std::size_t s = 0; s < in.size(); ++s) {
    mapper.reset(state);
    for (Index t = 0; t < in[s].cols(); ++t) {
      mapper.step(state, in[s].col(t), y);
      sum += (y - out[s].col(t)).squaredNorm();
      count += y.size();
    }
  }
  return std::sqrt(sum / static_cast<double>(count));
}

// A small smooth regression problem: 3 inputs, 2 outputs on different scales.
struct Smooth {
  std::vector<Matrix> in, out;
  explicit Smooth(Index frames = 300, std::uint64_t seed = 3) {
    in = {support::trajectory(3, frames, seed), support::trajectory(3, frames / 2, seed + 1)};
    for (const Matrix& x : in) {
      Matrix y(2, x.cols());
      y.row(0) = 50.0 + 20.0 * (x.row(0) + 0.5 * x.row(1)).array().tanh();
      y.row(1) = -3.0 * x.row(2).array().square() + x.row(0).array();
      out.push_back(y);
    }
  }
};

TEST(MlpNetTest, LossMatchesTheFormulaAndTheGradientMatchesCentralDifferences) {
  const duet::detail::MlpNet net({3, 5, 4, 2});  // two hidden layers
  duet::Rng rng(5);
  const Vector theta = net.initial_parameters(rng);
  const Matrix x = support::normal(3, 17, 6), y = support::normal(2, 17, 7);
  const double alpha = 0.3;
  auto ws = net.workspace(17);
  Vector gradient(net.parameter_count());
  const double loss = net.loss_gradient(theta, x, y, alpha, gradient, ws);
  // The batch code against the frame-by-frame formula: both sum the same ~50 terms of order
  // 1, so they agree to a few ulps; 1e-13 relative is generous.
  EXPECT_NEAR(loss, reference_loss(net, theta, x, y, alpha), 1e-13 * loss);
  Vector numeric(theta.size()), scratch(theta.size());
  const double h = 1e-5;
  for (Index i = 0; i < theta.size(); ++i) {
    Vector plus = theta, minus = theta;
    plus[i] += h;
    minus[i] -= h;
    numeric[i] = (net.loss_gradient(plus, x, y, alpha, scratch, ws) -
                  net.loss_gradient(minus, x, y, alpha, scratch, ws)) /
                 (2.0 * h);
  }
  // Central differences err by h²·f'''/6 ≈ 1e-11 plus rounding ε·L/h ≈ 1e-11, against
  // a gradient of norm 1.5: a relative error near 1e-10 (measured 5.6e-11).
  const double relative = (numeric - gradient).norm() / gradient.norm();
  EXPECT_LT(relative, 1e-6);
}

TEST(MlpNetTest, ChunkedLossEqualsTheWholeBatch) {
  const duet::detail::MlpNet net({4, 6, 3});
  duet::Rng rng(8);
  const Vector theta = net.initial_parameters(rng);
  const Matrix x = support::normal(4, 1500, 9), y = support::normal(3, 1500, 10);
  auto ws = net.workspace(1500);
  Vector whole(net.parameter_count()), chunked(net.parameter_count());
  const double a = net.loss_gradient(theta, x, y, 0.01, whole, ws);
  for (Index threads : {1, 2}) {
    duet::detail::MlpChunkedLoss loss(net, 1500, 0.01, threads);
    const double b = loss(theta, x, y, chunked);
    // Two half sums instead of one: they differ only in rounding (1500 terms: ≲ 1e-13).
    EXPECT_NEAR(b, a, 1e-12 * a);
    EXPECT_MATRIX_NEAR(chunked, whole, 1e-10, 1e-14);
  }
  // And bit for bit the same whether one thread or two does the chunks.
  duet::detail::MlpChunkedLoss one(net, 1500, 0.01, 1), two(net, 1500, 0.01, 2);
  Vector g1(net.parameter_count()), g2(net.parameter_count());
  EXPECT_EQ(one(theta, x, y, g1), two(theta, x, y, g2));
  EXPECT_EQ(g1, g2);
}

TEST(MlpTest, WindowedMlpLearnsANonlinearMapThatLinearCannot) {
  // y_t = sin(3·Σ of the last 4 frames of a 2-d input): inputs N(0, 0.25²), so the sum has
  // standard deviation 0.71 and the sine spans about two periods. Held-out sequences come
  // from other seeds of the same distribution.
  const Index w = 4;
  std::vector<Matrix> train_in, train_out, test_in, test_out;
  for (std::uint64_t s = 0; s < 3; ++s) {
    train_in.push_back(0.25 * support::normal(2, 1000, 50 + s));
    train_out.push_back(sine_of_window_sum(train_in.back(), w, 3.0));
  }
  for (std::uint64_t s = 0; s < 2; ++s) {
    test_in.push_back(0.25 * support::normal(2, 400, 60 + s));
    test_out.push_back(sine_of_window_sum(test_in.back(), w, 3.0));
  }
  duet::Windowed<duet::Linear> linear{{.window = w}};
  linear.fit(train_in, train_out);
  const double linear_error = rms_error(linear, test_in, test_out);
  duet::Windowed<Mlp> lbfgs{{.window = w},
                            Mlp{{.hidden = {12}, .max_epochs = 1000, .patience = 50}}};
  lbfgs.fit(train_in, train_out);
  duet::Windowed<Mlp> adam{{.window = w}, Mlp{{.hidden = {12},
                                               .solver = MlpSolver::Adam,
                                               .max_epochs = 500,
                                               .learning_rate = 1e-2,
                                               .patience = 50}}};
  adam.fit(train_in, train_out);
  const double lbfgs_error = rms_error(lbfgs, test_in, test_out);
  const double adam_error = rms_error(adam, test_in, test_out);
  // Measured: linear 0.687 (the sine is nearly uncorrelated with the window sum's linear
  // part; the target's RMS is about 0.7), L-BFGS 0.0246 (ratio 0.036, stopped early after
  // 990 epochs), Adam 0.0927 (ratio 0.135, 215 epochs). Bound: 0.3 of linear.
  EXPECT_GT(linear_error, 0.6);
  EXPECT_LT(lbfgs_error, 0.3 * linear_error);
  EXPECT_LT(adam_error, 0.3 * linear_error);
}

TEST(MlpTest, TrainingIsReproducibleBySeedAndThreadCount) {
  // 1 100 frames, so the full-batch pass runs on two threads when asked.
  const Smooth data(1100);
  for (MlpSolver solver : {MlpSolver::Lbfgs, MlpSolver::Adam}) {
    const Mlp::Params base{.hidden = {8}, .solver = solver, .max_epochs = 30, .threads = 1};
    Mlp::Params two_threads = base, other_seed = base;
    two_threads.threads = 2;
    other_seed.seed = 2;
    Mlp a{base}, b{base}, c{two_threads}, d{other_seed};
    a.fit(data.in, data.out);
    b.fit(data.in, data.out);
    c.fit(data.in, data.out);
    d.fit(data.in, data.out);
    EXPECT_EQ(a.parameters(), b.parameters());
    EXPECT_EQ(a.parameters(), c.parameters());
    EXPECT_EQ(a.predict(data.in[1]), c.predict(data.in[1]));
    EXPECT_EQ(a.report().loss_curve, c.report().loss_curve);
    EXPECT_NE(a.parameters(), d.parameters());
    EXPECT_GT((a.predict(data.in[1]) - d.predict(data.in[1])).norm(), 1e-6);
  }
}

TEST(MlpTest, EarlyStoppingKeepsTheWeightsOfTheBestEpoch) {
  // 120 noisy frames and a 64-unit layer without decay: the net can learn the noise.
  // Measured: best epoch 28 of 43, validation loss 0.279 there and 0.442 at the end, while
  // the training loss fell from 0.0769 to 0.0752.
  const Matrix x = support::trajectory(2, 120, 21);
  Matrix y = x.row(0).array().sin().matrix() + 0.3 * support::normal(1, 120, 22);
  const std::vector<Matrix> in{x}, out{y};
  const Mlp::Params params{.hidden = {64},
                           .max_epochs = 2000,
                           .weight_decay = 0.0,
                           .tolerance = 0.0,
                           .validation_fraction = 0.25,
                           .patience = 15};
  Mlp mlp{params};
  const duet::MlpReport report = mlp.fit(in, out);
  ASSERT_TRUE(report.stopped_early);
  const auto& curve = report.validation_curve;
  ASSERT_EQ(static_cast<Index>(curve.size()), report.epochs);
  // With tolerance 0 every improvement counts, so the run ends exactly `patience` epochs
  // after the best one, and what it kept is the minimum it saw.
  EXPECT_EQ(report.epochs, report.best_epoch + 15);
  EXPECT_EQ(report.validation_loss, *std::min_element(curve.begin(), curve.end()));
  EXPECT_EQ(report.validation_loss, curve[static_cast<std::size_t>(report.best_epoch - 1)]);
  // It did overfit: the training loss kept falling after the best epoch while the
  // validation loss rose.
  EXPECT_LT(report.loss_curve.back(), report.loss_curve[static_cast<std::size_t>(report.best_epoch - 1)]);
  EXPECT_GT(curve.back(), report.validation_loss);
  // The held-out frames are the last round(0.25·120) = 30; predicting them with the kept
  // weights gives the reported validation loss (in standardised output units).
  const Matrix predicted = mlp.predict(x.rightCols(30));
  const Matrix train_y = y.leftCols(90);
  const double mean = train_y.mean();
  const double sd = std::sqrt((train_y.array() - mean).square().mean());
  const double loss = (predicted - y.rightCols(30)).squaredNorm() / (sd * sd) / (2.0 * 30);
  EXPECT_NEAR(loss, report.validation_loss, 1e-10 * loss);
  // The kept weights are those of best_epoch: a run stopped there ends with the same ones.
  Mlp::Params until_best = params;
  until_best.max_epochs = report.best_epoch;
  Mlp again{until_best};
  again.fit(in, out);
  EXPECT_EQ(again.parameters(), mlp.parameters());
}

TEST(MlpTest, WithoutValidationTrainsOnEverythingUntilConvergence) {
  const Smooth data;
  Mlp mlp{{.hidden = {6}, .max_epochs = 3000, .tolerance = 1e-5, .validation_fraction = 0.0}};
  const duet::MlpReport report = mlp.fit(data.in, data.out);
  EXPECT_TRUE(std::isnan(report.validation_loss));
  EXPECT_TRUE(report.validation_curve.empty());
  EXPECT_FALSE(report.stopped_early);
  EXPECT_TRUE(report.converged);  // measured: after 1 674 of the 3 000 iterations
  EXPECT_LT(report.epochs, 3000);
  EXPECT_EQ(report.best_epoch, report.epochs);
  // The recomputed loss of the kept (last) weights equals the last curve point, which L-BFGS
  // got by subtracting the penalty from its objective: equal to ~1e-9 relative.
  EXPECT_NEAR(report.training_loss, report.loss_curve.back(), 1e-9 * report.training_loss);
  // A smooth map of 3 inputs learned to 1% of the output's spread (loss 5e-5 is an RMS of
  // 0.01 standard deviations; measured 1.5e-5).
  EXPECT_LT(report.training_loss, 5e-5);
}

TEST(MlpTest, StandardisationMakesTheFitScaleFree) {
  const Smooth data;
  std::vector<Matrix> scaled = data.in;
  for (Matrix& x : scaled) x = (1000.0 * x).array() + 7.0;
  Mlp a{{.hidden = {5}, .max_epochs = 50}}, b{{.hidden = {5}, .max_epochs = 50}};
  a.fit(data.in, data.out);
  b.fit(scaled, data.out);
  // Same standardised problem up to rounding in the scaling, which 50 iterations amplify:
  // measured 7.7e-8 apart on outputs of size 1 to 70; bound 1e-6.
  EXPECT_MATRIX_NEAR(b.predict(scaled[1]), a.predict(data.in[1]), 1e-6, 1e-6);
  // A constant input channel is only shifted, not divided by zero.
  std::vector<Matrix> with_constant;
  for (const Matrix& x : data.in) {
    Matrix z(4, x.cols());
    z << x, Matrix::Constant(1, x.cols(), 3.0);
    with_constant.push_back(z);
  }
  Mlp c{{.hidden = {5}, .max_epochs = 50}};
  c.fit(with_constant, data.out);
  EXPECT_TRUE(c.predict(with_constant[1]).allFinite());
  // It still learns (measured loss 2.8e-4; 1.8e-3 without the channel, other start weights).
  EXPECT_LT(c.report().training_loss, 1e-2);
}

TEST(MlpTest, CancellingLeavesThePreviousModelUntouched) {
  const Smooth data;
  bool cancel = false;
  Index calls = 0;
  Mlp mlp{{.hidden = {4}, .max_epochs = 40, .progress = [&](const duet::Progress& p) {
             ++calls;
             EXPECT_EQ(p.stage, "epochs");
             EXPECT_EQ(p.total, 40);
             EXPECT_TRUE(std::isfinite(p.error));
             return !(cancel && p.done == 3);
           }}};
  const duet::MlpReport first = mlp.fit(data.in, data.out);
  EXPECT_EQ(calls, first.epochs);
  const Vector parameters = mlp.parameters();
  const Matrix predicted = mlp.predict(data.in[0]);
  cancel = true;
  const std::vector<Matrix> other = {support::trajectory(3, 100, 99)};
  const std::vector<Matrix> other_out = {support::trajectory(2, 100, 98)};
  EXPECT_TRUE(support::throws_with<duet::Cancelled>([&] { mlp.fit(other, other_out); },
                                                    {"Mlp::fit", "epochs (3 of 40 done)"}));
  EXPECT_EQ(mlp.parameters(), parameters);
  EXPECT_EQ(mlp.predict(data.in[0]), predicted);
  EXPECT_EQ(mlp.report().epochs, first.epochs);
  EXPECT_EQ(mlp.report().loss_curve, first.loss_curve);
}

TEST(MlpTest, StepAllocatesNothingAndEqualsTheBatchForwardPass) {
  const Smooth data;
  Mlp mlp{{.hidden = {7, 5}, .max_epochs = 30}};
  mlp.fit(data.in, data.out);
  EXPECT_EQ(mlp.input_dimension(), 3);
  EXPECT_EQ(mlp.output_dimension(), 2);
  const Matrix& x = data.in[0];
  const Matrix batch = mlp.predict(x);
  Mlp::State state = mlp.initial_state();
  Matrix live(2, x.cols());
  Eigen::internal::set_is_malloc_allowed(false);
  for (Index t = 0; t < x.cols(); ++t) {
    mlp.step(state, x.col(t), live.col(t));
    mlp.reset(state);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  // A matrix-vector product against a matrix-matrix one: the same sums in possibly another
  // order, on outputs of size ≤ 60: 1e-12 relative.
  EXPECT_MATRIX_NEAR(live, batch, 1e-12, 1e-12);
  // Inside the window too.
  duet::Windowed<Mlp> windowed{{.window = 5}, Mlp{{.hidden = {6}, .max_epochs = 20}}};
  windowed.fit(data.in, data.out);
  auto wstate = windowed.initial_state();
  Vector y(2);
  Eigen::internal::set_is_malloc_allowed(false);
  for (Index t = 0; t < x.cols(); ++t) windowed.step(wstate, x.col(t), y);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(y.allFinite());
}

TEST(MlpTest, AutomaticHiddenLayerFollowsTheDocumentedRule) {
  // 2·√(60·6) = 37.9 → 38, budget (2 430·6/10 − 6)/67 = 21.
  EXPECT_EQ(Mlp::automatic_hidden(60, 6, 2430), std::vector<Index>{21});
  // Plenty of frames: 2·√(8·1) = 5.7 → 6.
  EXPECT_EQ(Mlp::automatic_hidden(8, 1, 100000), std::vector<Index>{6});
  // Clamped to 64 and to 4.
  EXPECT_EQ(Mlp::automatic_hidden(900, 10, 1000000), std::vector<Index>{64});
  EXPECT_EQ(Mlp::automatic_hidden(1, 1, 100000), std::vector<Index>{4});
  // Arm mirroring through PCA, window 10: p = 30, q = 2, 216 frames → budget 1.
  EXPECT_EQ(Mlp::automatic_hidden(30, 2, 216), std::vector<Index>{1});
  EXPECT_EQ(Mlp::automatic_hidden(30, 2, 5), std::vector<Index>{1});
  const Smooth data;  // 450 frames, 45 held out: budget (405·2/10 − 2)/6 = 13, rule 2·√6 → 5
  Mlp mlp{{.max_epochs = 5}};
  EXPECT_EQ(mlp.fit(data.in, data.out).hidden, std::vector<Index>{5});
  EXPECT_EQ(mlp.network().sizes(), (std::vector<Index>{3, 5, 2}));
}

TEST(MlpTest, RejectsBadSettingsAndData) {
  using support::throws_with;
  EXPECT_TRUE(throws_with([] { Mlp{{.hidden = {4, 0}}}; },
                          {"Mlp::Mlp", "Params::hidden[1] is 0", "at least 1"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.weight_decay = -1e-3}}; },
                          {"Params::weight_decay is -0.001", ">= 0"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.validation_fraction = 1.0}}; },
                          {"Params::validation_fraction is 1", "[0, 1)"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.validation_fraction = -0.1}}; },
                          {"Params::validation_fraction is -0.1"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.max_epochs = 0}}; }, {"Params::max_epochs is 0"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.patience = 0}}; }, {"Params::patience is 0"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.learning_rate = 0.0}}; }, {"Params::learning_rate is 0"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.learning_rate = -1.0}}; }, {"Params::learning_rate is -1"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.batch_size = 0}}; }, {"Params::batch_size is 0"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.tolerance = -1.0}}; }, {"Params::tolerance is -1"}));
  EXPECT_TRUE(throws_with([] { Mlp{{.threads = -1}}; }, {"Params::threads is -1"}));
  const std::vector<Matrix> a = {support::normal(2, 10, 1)}, b = {support::normal(2, 9, 1)};
  EXPECT_TRUE(throws_with([&] { Mlp{}.fit(a, b); },
                          {"Mlp::fit", "10 input frames and 9 output frames"}));
  // Two-frame sequences with 90% held out: round(1.8) = 2 frames each, nothing to train on.
  const std::vector<Matrix> tiny = {support::normal(2, 2, 1), support::normal(2, 2, 2)};
  EXPECT_TRUE(throws_with([&] { Mlp{{.validation_fraction = 0.9}}.fit(tiny, tiny); },
                          {"Mlp::fit", "Params::validation_fraction is 0.9",
                           "holds out all 4 frames", "at least one frame left"}));
  // One frame: nothing is held out (a sequence needs two frames to give one away).
  const std::vector<Matrix> single = {support::normal(2, 1, 3)};
  EXPECT_NO_THROW(Mlp{{.max_epochs = 2}}.fit(single, single));
}

}  // namespace
}  // namespace mlp_test
