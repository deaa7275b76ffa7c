// The step test forbids allocation through Eigen's check, which needs EIGEN_RUNTIME_NO_MALLOC
// before any include; the unit-test executable defines it for every file (an ODR matter).
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include <duet/map/esn.hpp>
#include <duet/map/windowed.hpp>

#include <support/support.hpp>

#include <cmath>
#include <vector>

namespace esn_test {
namespace {

using duet::Index;
using duet::Matrix;

// u uniform in [lo, hi], 1×n, from `seed`.
Matrix uniform(Index n, double lo, double hi, std::uint64_t seed) {
  duet::Rng rng(seed);
  Matrix u(1, n);
  for (Index t = 0; t < n; ++t) u(0, t) = lo + (hi - lo) * duet::uniform01(rng);
  return u;
}

// y_t = u_{t−k} (0 before the start).
Matrix delayed(const Matrix& u, Index k) {
  Matrix y = Matrix::Zero(u.rows(), u.cols());
  y.rightCols(u.cols() - k) = u.leftCols(u.cols() - k);
  return y;
}

// NARMA-10: y_{t+1} = 0.3 y_t + 0.05 y_t Σ_{i=0}^{9} y_{t−i} + 1.5 u_{t−9} u_t + 0.1.
Matrix narma10(const Matrix& u) {
  const Index n = u.cols();
  Matrix y = Matrix::Zero(1, n);
  for (Index t = 9; t + 1 < n; ++t) {
    double sum = 0.0;
    for (Index i = 0; i < 10; ++i) sum += y(0, t - i);
    y(0, t + 1) = 0.3 * y(0, t) + 0.05 * y(0, t) * sum + 1.5 * u(0, t - 9) * u(0, t) + 0.1;
  }
  return y;
}

// NRMSE of a prediction on frames [from, T): RMS error divided by the target's std.
double nrmse(const Matrix& predicted, const Matrix& target, Index from) {
  const Matrix p = predicted.rightCols(target.cols() - from);
  const Matrix y = target.rightCols(target.cols() - from);
  const double mean = y.mean();
  const double variance = (y.array() - mean).square().mean();
  return std::sqrt((p - y).array().square().mean() / variance);
}

// Replays a sequence live from a reset state.
template <class M>
Matrix replay(const M& mapper, const Matrix& inputs) {
  auto state = mapper.initial_state();
  mapper.reset(state);
  Matrix out(mapper.output_dimension(), inputs.cols());
  for (Index t = 0; t < inputs.cols(); ++t) mapper.step(state, inputs.col(t), out.col(t));
  return out;
}

duet::Esn::Params fixed(Index reservoir) {
  duet::Esn::Params p;
  p.reservoir = reservoir;
  p.search.candidates = 0;
  return p;
}

TEST(EsnTest, RemembersADelayedCopyOfItsInput) {
  // White noise in [−0.5, 0.5], y_t = u_{t−5}: memory capacity for delay 5 is close to 1 for
  // 100 units (Jaeger 2001, "Short term memory in echo state networks", fig. 2), i.e. a
  // nearly perfect linear readout.
  const Index k = 5;
  std::vector<Matrix> in = {uniform(1000, -0.5, 0.5, 1), uniform(1000, -0.5, 0.5, 2)};
  std::vector<Matrix> out = {delayed(in[0], k), delayed(in[1], k)};
  duet::Esn::Params params = fixed(100);
  params.leak_rate = 1.0;
  params.input_scaling = 0.05;  // nearly linear units remember best (measured: 0.5 gives 0.19)
  params.bias = 0.0;
  duet::Esn esn{params};
  const duet::EsnReport report = esn.fit(in, out);
  EXPECT_TRUE(std::isnan(report.validation_error));
  EXPECT_EQ(report.candidates_tried, 0);
  EXPECT_EQ(report.leak_rate, 1.0);
  const Matrix test = uniform(500, -0.5, 0.5, 3);
  const double error = nrmse(replay(esn, test), delayed(test, k), 20);
  // Measured 0.0117, i.e. a memory capacity 1 − NRMSE² ≈ 0.9999 at delay 5; a bound 2.5×
  // above it still says "a near-perfect copy".
  EXPECT_LT(error, 0.03) << error;
}

TEST(EsnTest, LearnsNarma10) {
  // Literature: NRMSE ≈ 0.2–0.4 for a few hundred units (Verstraeten et al. 2007,
  // Rodan & Tiňo 2011 report ≈ 0.2–0.4 for N = 200). Inputs uniform in [0, 0.5].
  std::vector<Matrix> in = {uniform(2000, 0.0, 0.5, 11), uniform(2000, 0.0, 0.5, 12)};
  std::vector<Matrix> out = {narma10(in[0]), narma10(in[1])};
  duet::Esn::Params params;
  params.reservoir = 200;
  params.washout = 50;  // the default budget of 24 candidates
  duet::Esn esn{params};
  const duet::EsnReport report = esn.fit(in, out);
  const Matrix test = uniform(1000, 0.0, 0.5, 13);
  const double error = nrmse(replay(esn, test), narma10(test), 50);
  // Measured 0.354 (validation 0.312; the search chose radius 0.77, leak 0.85, scaling 0.14,
  // ridge 1e-8); the bound is the top of the literature's range.
  EXPECT_LT(error, 0.4) << error << " radius " << report.spectral_radius << " leak "
                        << report.leak_rate << " scaling " << report.input_scaling
                        << " ridge " << report.ridge;
  std::cout << "NARMA-10 test NRMSE " << error << ", validation " << report.validation_error
            << ", radius " << report.spectral_radius << " leak " << report.leak_rate
            << " scaling " << report.input_scaling << " ridge " << report.ridge << "\n";
}

TEST(EsnTest, TheSameSeedGivesTheSameNetworkBitForBit) {
  std::vector<Matrix> in = {support::trajectory(3, 300, 21), support::trajectory(3, 200, 22)};
  std::vector<Matrix> out = {support::trajectory(2, 300, 23), support::trajectory(2, 200, 24)};
  duet::Esn::Params params;
  params.reservoir = 50;
  params.search.candidates = 6;
  duet::Esn a{params}, b{params};
  params.threads = 1;
  duet::Esn c{params};  // one thread: the search must not depend on the thread count
  const duet::EsnReport ra = a.fit(in, out), rb = b.fit(in, out), rc = c.fit(in, out);
  EXPECT_EQ(ra.spectral_radius, rb.spectral_radius);
  EXPECT_EQ(ra.validation_error, rb.validation_error);
  EXPECT_EQ(ra.validation_error, rc.validation_error);
  EXPECT_EQ(ra.candidates_tried, 6);
  const Matrix probe = support::trajectory(3, 100, 25);
  const Matrix ya = replay(a, probe);
  EXPECT_TRUE(ya == replay(b, probe));
  EXPECT_TRUE(ya == replay(c, probe));

  // The search's choice, given back with the search off, is the same network.
  params.threads = 0;
  params.search.candidates = 0;
  params.spectral_radius = ra.spectral_radius;
  params.leak_rate = ra.leak_rate;
  params.input_scaling = ra.input_scaling;
  params.ridge = ra.ridge;
  duet::Esn again{params};
  again.fit(in, out);
  EXPECT_TRUE(ya == replay(again, probe));

  // Another seed draws another reservoir.
  params.seed = 2;
  duet::Esn other{params};
  other.fit(in, out);
  EXPECT_GT((replay(other, probe) - ya).norm(), 1e-3);
}

TEST(EsnTest, TheSearchBeatsABadFixedSettingAndSaysWhatItChose) {
  // Delay 5 with a nearly memoryless, barely driven reservoir (leak 0.05 smears the input
  // over ~20 frames, scaling 0.05 keeps it linear and tiny): the delayed copy is lost.
  const Index k = 5;
  std::vector<Matrix> in = {uniform(800, -0.5, 0.5, 31), uniform(800, -0.5, 0.5, 32)};
  std::vector<Matrix> out = {delayed(in[0], k), delayed(in[1], k)};
  duet::Esn::Params bad = fixed(100);
  bad.spectral_radius = 0.1;
  bad.leak_rate = 0.05;
  bad.input_scaling = 0.05;
  bad.ridge = 1.0;
  duet::Esn fixed_esn{bad};
  fixed_esn.fit(in, out);
  duet::Esn::Params searched = bad;
  searched.search.candidates = 16;
  duet::Esn search_esn{searched};
  const duet::EsnReport report = search_esn.fit(in, out);
  const Matrix test = uniform(500, -0.5, 0.5, 33);
  const Matrix target = delayed(test, k);
  const double fixed_error = nrmse(replay(fixed_esn, test), target, 20);
  const double search_error = nrmse(replay(search_esn, test), target, 20);
  // Measured 1.00 fixed (no better than the mean) and 0.028 searched; a factor 4 is far
  // from either.
  EXPECT_LT(search_error, 0.25 * fixed_error) << search_error << " vs " << fixed_error;
  EXPECT_EQ(report.candidates_tried, 16);
  EXPECT_TRUE(std::isfinite(report.validation_error));
  EXPECT_NE(report.leak_rate, bad.leak_rate);  // candidate 0 (the bad setting) lost
  EXPECT_LT(report.ridge, bad.ridge);
  EXPECT_EQ(search_esn.report().ridge, report.ridge);
  std::cout << "delay search: fixed " << fixed_error << " searched " << search_error
            << " validation " << report.validation_error << " chose radius "
            << report.spectral_radius << " leak " << report.leak_rate << " scaling "
            << report.input_scaling << " ridge " << report.ridge << "\n";
}

TEST(EsnTest, WindowedEsnSeesThePastInputs) {
  // With a window of 3 frames the delay-2 copy is in the readout's own input s(u), so even a
  // tiny reservoir reproduces it; windows are padded with the first frame, and the first 20
  // frames are the washout, so score from frame 20.
  const Index k = 2;
  std::vector<Matrix> in = {uniform(400, -0.5, 0.5, 41)};
  std::vector<Matrix> out = {delayed(in[0], k)};
  duet::Windowed<duet::Esn> mapper{{.window = 3}, duet::Esn{fixed(10)}};
  mapper.fit(in, out);
  EXPECT_EQ(mapper.inner().input_dimension(), 3);
  const Matrix test = uniform(200, -0.5, 0.5, 42);
  const double error = nrmse(replay(mapper, test), delayed(test, k), 20);
  // An exact linear solution exists; the ridge 1e-6 per frame costs ~1e-6 of it. Measured
  // 2.3e-6.
  EXPECT_LT(error, 1e-4) << error;
}

TEST(EsnTest, StepIsAllocationFreeAndMatchesTheFitsBatchStates) {
  std::vector<Matrix> in = {support::trajectory(4, 300, 51), support::trajectory(4, 150, 52)};
  std::vector<Matrix> out = {support::trajectory(3, 300, 53), support::trajectory(3, 150, 54)};
  duet::Esn::Params params = fixed(120);
  params.washout = 10;
  duet::Esn esn{params};
  esn.fit(in, out);
  const Matrix batch = esn.predict(in[1]);
  auto state = esn.initial_state();
  Matrix live(3, in[1].cols());
  esn.reset(state);
  Eigen::internal::set_is_malloc_allowed(false);
  for (Index t = 0; t < in[1].cols(); ++t) esn.step(state, in[1].col(t), live.col(t));
  esn.reset(state);
  Eigen::internal::set_is_malloc_allowed(true);
  // Batch and live differ only in the order of the input product's sums (GEMM vs GEMV):
  // rounding of ~1e-15 per frame, through a contracting recurrence (radius 0.9).
  EXPECT_MATRIX_NEAR(live, batch, 0.0, 1e-10);
  // The fit learned something: the readout follows its training targets better than their
  // mean does (120 units on 450 smooth frames; measured NRMSE 0.019).
  EXPECT_LT(nrmse(batch.row(0), out[1].row(0), 10), 0.5);
  EXPECT_EQ(esn.input_dimension(), 4);
  EXPECT_EQ(esn.output_dimension(), 3);
}

TEST(EsnTest, AOneUnitReservoirWorks) {
  // One nonzero per row is drawn at least, so a single unit has its self-loop.
  std::vector<Matrix> in = {uniform(100, -0.5, 0.5, 61)};
  std::vector<Matrix> out = {2.0 * in[0]};
  duet::Esn esn{fixed(1)};
  esn.fit(in, out);
  // y = 2u is linear in the readout's input part: reproduced up to the ridge (measured
  // 1.2e-7).
  EXPECT_MATRIX_NEAR(replay(esn, in[0]).rightCols(80), out[0].rightCols(80), 0.0, 1e-4);
}

TEST(EsnTest, AnUnreachableSpectralRadiusIsReported) {
  // A strictly upper triangular W is nilpotent: its spectral radius is exactly 0, and no
  // scaling reaches 0.9. (Esn's own draws have a nonzero in every row, so they always hold
  // a cycle; only exact cancellation could make them nilpotent.)
  duet::detail::EsnCsr w;
  w.size = 3;
  w.start = {0, 2, 3, 3};
  w.column = {1, 2, 2};
  w.value = {0.5, -0.3, 0.7};
  const double radius = duet::detail::esn_spectral_radius(w);
  EXPECT_EQ(radius, 0.0);
  EXPECT_TRUE(support::throws_with(
      [&] { duet::detail::require_reachable_radius(radius, 3, 0.01, 0.9, "Esn::fit"); },
      {"Esn::fit", "spectral radius 0", "Params::spectral_radius = 0.9 cannot be reached",
       "larger reservoir or connectivity"}));
  // The sparse (Spectra) path agrees with the dense one on a drawn reservoir.
  const duet::detail::EsnCsr drawn = duet::detail::esn_recurrent(200, 0.1, 7);
  duet::Matrix dense = duet::Matrix::Zero(200, 200);
  for (Index i = 0; i < 200; ++i)
    for (auto k = static_cast<std::size_t>(drawn.start[static_cast<std::size_t>(i)]);
         k < static_cast<std::size_t>(drawn.start[static_cast<std::size_t>(i) + 1]); ++k)
      dense(i, drawn.column[k]) = drawn.value[k];
  const double reference =
      Eigen::EigenSolver<duet::Matrix>(dense, false).eigenvalues().cwiseAbs().maxCoeff();
  EXPECT_NEAR(duet::detail::esn_spectral_radius(drawn), reference, 1e-8 * reference);
}

TEST(EsnTest, RejectsBadParameters) {
  using P = duet::Esn::Params;
  auto with = [](auto change) {
    P p;
    change(p);
    return [p] { duet::Esn{p}; };
  };
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.reservoir = 0; }),
                                   {"Params::reservoir is 0", "at least 1"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.spectral_radius = 0.0; }),
                                   {"Params::spectral_radius is 0"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.spectral_radius = NAN; }),
                                   {"Params::spectral_radius is nan"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.input_scaling = -1.0; }),
                                   {"Params::input_scaling is -1"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.leak_rate = 0.0; }),
                                   {"Params::leak_rate is 0", "(0, 1]"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.leak_rate = 1.5; }),
                                   {"Params::leak_rate is 1.5"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.connectivity = 0.0; }),
                                   {"Params::connectivity is 0"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.connectivity = 2.0; }),
                                   {"Params::connectivity is 2"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.bias = -0.1; }),
                                   {"Params::bias is -0.1"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.ridge = -1e-6; }),
                                   {"Params::ridge is -1e-06"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.washout = -1; }),
                                   {"Params::washout is -1"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.search.candidates = -2; }),
                                   {"Params::search.candidates is -2"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.search.validation_fraction = 1.0; }),
                                   {"Params::search.validation_fraction is 1"}));
  EXPECT_TRUE(support::throws_with(with([](P& p) { p.threads = -1; }),
                                   {"Params::threads is -1"}));
}

TEST(EsnTest, RejectsDataItCannotFit) {
  const std::vector<Matrix> in = {support::normal(2, 30, 71), support::normal(2, 20, 72)};
  const std::vector<Matrix> out = {support::normal(1, 30, 73), support::normal(1, 20, 74)};
  {
    duet::Esn::Params p = fixed(20);
    p.washout = 30;
    EXPECT_TRUE(support::throws_with([&] { duet::Esn{p}.fit(in, out); },
                                     {"Esn::fit", "Params::washout is 30", "no frame"}));
  }
  {
    // 30 − 28 = 2 and 0 kept frames: a quarter of 2 rounds down to no held-out frame.
    duet::Esn::Params p;
    p.reservoir = 20;
    p.washout = 28;
    EXPECT_TRUE(support::throws_with([&] { duet::Esn{p}.fit(in, out); },
                                     {"Esn::fit", "0 held-out frames", "search.candidates = 0"}));
  }
  const std::vector<Matrix> short_out = {support::normal(1, 29, 75), support::normal(1, 20, 76)};
  EXPECT_TRUE(support::throws_with([&] { duet::Esn{}.fit(in, short_out); },
                                   {"Esn::fit", "30 input frames and 29 output frames"}));
  EXPECT_TRUE(support::throws_with([] { (void)duet::Esn{}.predict(Matrix::Zero(2, 3)); },
                                   {"Esn::predict", "not fitted"}));
}

TEST(EsnTest, CancellingTheSearchLeavesTheEsnAsItWas) {
  std::vector<Matrix> in = {support::trajectory(2, 200, 81), support::trajectory(2, 200, 82)};
  std::vector<Matrix> out = {support::trajectory(1, 200, 83), support::trajectory(1, 200, 84)};
  bool cancel = false;
  std::vector<Index> seen;
  duet::Esn::Params params;
  params.reservoir = 30;
  params.search.candidates = 8;
  params.threads = 1;
  params.progress = [&](const duet::Progress& p) {
    EXPECT_EQ(p.stage, "candidates");
    EXPECT_EQ(p.total, 8);
    EXPECT_TRUE(std::isfinite(p.error));  // the best validation NRMSE so far
    seen.push_back(p.done);
    return !(cancel && p.done == 3);
  };
  duet::Esn esn{params};
  const duet::EsnReport first = esn.fit(in, out);
  EXPECT_EQ(seen, (std::vector<Index>{1, 2, 3, 4, 5, 6, 7, 8}));
  const Matrix before = replay(esn, in[0]);
  cancel = true;
  seen.clear();
  EXPECT_TRUE(support::throws_with<duet::Cancelled>([&] { esn.fit(in, out); },
                                                    {"Esn::fit", "candidates", "3 of 8"}));
  EXPECT_EQ(seen, (std::vector<Index>{1, 2, 3}));
  EXPECT_TRUE(replay(esn, in[0]) == before);
  EXPECT_EQ(esn.report().validation_error, first.validation_error);
}

}  // namespace
}  // namespace esn_test
