// The allocation test forbids Eigen's mallocs, which needs EIGEN_RUNTIME_NO_MALLOC before any
// include; the unit-test executable defines it for every file (an ODR matter).
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif

#include <duet/map/phase_mapper.hpp>

#include <support/model_files.hpp>
#include <support/support.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace phase_mapper_test {
namespace {

using duet::Index;
using duet::Matrix;
using duet::PhaseMapper;
using duet::Vector;
using support::same_bits;

// One interaction along u ∈ [0, 1]: the user's 3 channels and the responder's 2.
Vector user_at(double u) {
  const double a = 1.5 * std::numbers::pi * u;
  return Vector{{std::cos(a), std::sin(a), 2.0 * u - 1.0}};
}
Vector responder_at(double u) {
  return Vector{{std::sin(std::numbers::pi * u), 0.5 * std::cos(std::numbers::pi * u)}};
}

// A take of n frames at u = (t / (n − 1))^γ, with sensor noise of standard deviation 0.02.
struct Take {
  Matrix user, responder;
};
Take take(Index n, double gamma, std::uint64_t seed) {
  const Matrix noise = 0.02 * support::normal(5, n, seed);
  Take k{Matrix(3, n), Matrix(2, n)};
  for (Index t = 0; t < n; ++t) {
    const double u = std::pow(static_cast<double>(t) / static_cast<double>(n - 1), gamma);
    k.user.col(t) = user_at(u) + noise.col(t).head(3);
    k.responder.col(t) = responder_at(u) + noise.col(t).tail(2);
  }
  return k;
}

struct Demos {
  std::vector<Matrix> users, responders;
  Take held_out = take(130, 1.05, 77);  // 130 frames, a speed no take had
  explicit Demos(Index scale = 1) {
    const Index lengths[] = {90, 100, 110, 120};
    const double gammas[] = {1.0, 0.85, 1.15, 0.95};
    for (int k = 0; k < 4; ++k) {
      const Take t = take(lengths[k] / scale, gammas[k], 10 + static_cast<std::uint64_t>(k));
      users.push_back(t.user);
      responders.push_back(t.responder);
    }
  }
};

PhaseMapper fitted(const PhaseMapper::Params& params, const Demos& d) {
  PhaseMapper m{params};
  m.fit(d.users, d.responders);
  return m;
}

// Everything a stream produces, frame by frame.
struct Trace {
  Matrix y, probability, response_spread;
  Vector phase, spread;
  Vector first, last;  // the beam's window, as doubles
  Matrix joint;        // State::joint, column-major (N·V values: state s at tempo v is s + N·v)
  Vector tempo;        // State::tempo
  Matrix offset;       // State::user_offset
};

// Steps through `x` (masked where `mask` is given), from `state`.
Trace run(const PhaseMapper& m, PhaseMapper::State& state, const Matrix& x,
        const std::optional<Matrix>& mask = std::nullopt) {
  const Index n = x.cols();
  const auto tempos = static_cast<Index>(m.params().tempos.size());
  Trace r{Matrix(m.output_dimension(), n), Matrix(m.states(), n), Matrix(m.output_dimension(), n),
          Vector(n), Vector(n), Vector(n), Vector(n), Matrix(m.states() * tempos, n), Vector(n),
          Matrix(m.input_dimension(), n)};
  Vector y(m.output_dimension());
  for (Index t = 0; t < n; ++t) {
    if (mask)
      m.step(state, x.col(t), mask->col(t), y);
    else
      m.step(state, x.col(t), y);
    r.y.col(t) = y;
    r.probability.col(t) = state.probability;
    r.response_spread.col(t) = state.response_spread;
    r.phase(t) = state.phase;
    r.spread(t) = state.phase_spread;
    r.first(t) = static_cast<double>(state.first);
    r.last(t) = static_cast<double>(state.last);
    r.joint.col(t) = state.joint.reshaped();
    r.tempo(t) = state.tempo;
    r.offset.col(t) = state.user_offset;
  }
  return r;
}
Trace run(const PhaseMapper& m, const Matrix& x, const std::optional<Matrix>& mask = std::nullopt) {
  PhaseMapper::State state = m.initial_state();
  return run(m, state, x, mask);
}

::testing::AssertionResult same_run(const Trace& a, const Trace& b) {
  for (const auto& [x, y, what] : {std::tuple{&a.y, &b.y, "y"},
                                   std::tuple{&a.probability, &b.probability, "probability"},
                                   std::tuple{&a.response_spread, &b.response_spread, "spread"},
                                   std::tuple{&a.joint, &b.joint, "joint"},
                                   std::tuple{&a.offset, &b.offset, "offset"}})
    if (auto r = same_bits(*x, *y); !r) return r << " in " << what;
  for (const auto& [x, y, what] : {std::tuple{&a.phase, &b.phase, "phase"},
                                   std::tuple{&a.spread, &b.spread, "phase_spread"},
                                   std::tuple{&a.first, &b.first, "first"},
                                   std::tuple{&a.last, &b.last, "last"},
                                   std::tuple{&a.tempo, &b.tempo, "tempo"}})
    if (auto r = same_bits(*x, *y); !r) return r << " in " << what;
  return ::testing::AssertionSuccess();
}

// The dense forward filter in the log domain over (phase, tempo), from the mapper's learned
// quantities only: N·V states (state s at tempo v is s + N·v), a full NV×NV transition matrix
// built from tempo_transitions() and tempo_switch as documented (first the tempo switch —
// stay 1 − ε, each other tempo ε/(V − 1) — then the move at the new tempo, moves past the
// end landing on the last state), log-sum-exp normalisation. With one tempo this is the
// plain N×N template filter. It keeps every state, or with `prune` applies the mapper's
// documented beam to its prediction: the phases whose P(s) summed over the tempos falls
// below beam × the peak are dropped from both ends of the predicted band (never from its
// inside). With a finite user_offset_prior c the emissions see x − b, and each channel's b is
// then the mean of its residuals x − Σₛ P(s)·μ(s) over its observed frames, shrunk by c frames
// of 0, as documented.
struct Reference {
  Index n, tempos;
  Matrix transition;  // (from, to)
  Matrix mean, variance, response, response_variance;
  Vector tempo_values;
  double scale, prior, beam;
  Vector log_p, first;  // log P(s, v); the first frame's P(s, v)
  Vector residual_sum, observed_frames;  // per channel, for the offset
  bool started = false;
  explicit Reference(const PhaseMapper& m, bool prune = false)
      : n(m.states()),
        tempos(static_cast<Index>(m.params().tempos.size())),
        transition(Matrix::Zero(n * tempos, n * tempos)),
        mean(m.learned_template().user_mean()),
        variance(m.emission_variance()),
        response(m.learned_template().responder_mean()),
        response_variance(m.learned_template().responder_variance()),
        tempo_values(Eigen::Map<const Vector>(m.params().tempos.data(), tempos)),
        scale(m.params().emission_scale),
        prior(m.params().user_offset_prior),
        beam(prune ? m.params().beam : 0.0),
        first(Vector::Zero(n * tempos)),
        residual_sum(Vector::Zero(m.input_dimension())),
        observed_frames(Vector::Zero(m.input_dimension())) {
    const Matrix& moves = m.tempo_transitions();
    const double eps = tempos > 1 ? m.params().tempo_switch : 0.0;
    for (Index v = 0; v < tempos; ++v)
      for (Index w = 0; w < tempos; ++w) {
        const double change = v == w ? 1.0 - eps : eps / static_cast<double>(tempos - 1);
        for (Index s = 0; s < n; ++s)
          for (Index move = 0; move < moves.rows(); ++move)
            transition(s + n * v, std::min(s + move, n - 1) + n * w) += change * moves(move, w);
      }
    // The first frame: P(s, v) = moves_v(s) / V, from state 0.
    for (Index v = 0; v < tempos; ++v)
      for (Index move = 0; move < moves.rows(); ++move)
        first(std::min(move, n - 1) + n * v) += moves(move, v) / static_cast<double>(tempos);
  }
  // The user offset b per channel (0 without adaptation or before any frame with c = 0).
  Vector offset() const {
    Vector b = Vector::Zero(residual_sum.size());
    if (!std::isfinite(prior)) return b;
    for (Index c = 0; c < b.size(); ++c)
      if (observed_frames(c) + prior > 0.0) b(c) = residual_sum(c) / (observed_frames(c) + prior);
    return b;
  }
  // One step; `observed` weighs the channels (all zero: no emission at all).
  Trace step(const Vector& x, const Vector& observed) {
    const Index nv = transition.rows();
    Vector lp(nv);
    if (!started) {
      lp = first.array().log();
    } else {
      const double top = log_p.maxCoeff();
      const Vector p = (log_p.array() - top).exp();
      lp = (transition.transpose() * p).array().log() + top;
    }
    started = true;
    if (beam > 0.0) {
      const double peak = lp.maxCoeff();
      const Vector predicted =
          (lp.array() - peak).exp().matrix().reshaped(n, tempos).rowwise().sum();
      const double top = predicted.maxCoeff();
      Index lo = 0, hi = n - 1;  // states outside the predicted band hold 0: trimmed too
      while (lo < hi && !(predicted(lo) > beam * top)) ++lo;
      while (hi > lo && !(predicted(hi) > beam * top)) --hi;
      constexpr double none = -std::numeric_limits<double>::infinity();
      for (Index s = 0; s < n; ++s)
        if (s < lo || s > hi)
          for (Index v = 0; v < tempos; ++v) lp(s + n * v) = none;
    }
    const bool adapt = std::isfinite(prior);
    const Vector shifted = x - offset();
    for (Index s = 0; s < n; ++s) {
      double e = 0.0;  // the emission, shared by every tempo
      for (Index c = 0; c < x.size(); ++c)
        if (observed(c) != 0.0)
          e += -0.5 * scale *
               ((shifted(c) - mean(c, s)) * (shifted(c) - mean(c, s)) / variance(c, s) +
                std::log(variance(c, s)));
      for (Index v = 0; v < tempos; ++v) lp(s + n * v) += e;
    }
    const double top = lp.maxCoeff();
    log_p = lp.array() - (top + std::log((lp.array() - top).exp().sum()));
    const Vector pj = log_p.array().exp();
    const Matrix joint = pj.reshaped(n, tempos);
    const Vector p = joint.rowwise().sum();
    if (adapt) {
      const Vector expected = mean * p;
      for (Index c = 0; c < x.size(); ++c)
        if (observed(c) != 0.0) {
          residual_sum(c) += x(c) - expected(c);
          observed_frames(c) += 1.0;
        }
    }
    Trace out;
    out.offset = offset();
    out.joint = pj;
    out.tempo = Vector::Constant(1, joint.colwise().sum().dot(tempo_values));
    out.probability = p;
    out.y = response * p;
    const Vector second = (response_variance + response.cwiseAbs2()) * p;
    out.response_spread = (second.array() - out.y.array().square()).max(0.0).sqrt().matrix();
    const Vector phase = Vector::LinSpaced(n, 0.0, 1.0);
    const double mean_phase = p.dot(phase);
    out.phase = Vector::Constant(1, mean_phase);
    out.spread = Vector::Constant(
        1, std::sqrt(std::max(p.dot(phase.cwiseAbs2()) - mean_phase * mean_phase, 0.0)));
    return out;
  }
};

// The largest deviation of a mapper run from the reference over the same stream. Spreads
// are compared squared: a spread is the root of a difference of two O(1) sums, so near 0 a
// rounding of 1e-16 there would show as 1e-8 in the spread itself. The tempo is compared
// relative to the largest tempo (it is a mean of values up to that).
struct Deviation {
  double y = 0, probability = 0, response_spread = 0, phase = 0, spread = 0, joint = 0, tempo = 0;
  double offset = 0;
  double worst() const {
    return std::max({y, probability, response_spread, phase, spread, joint, tempo, offset});
  }
};
std::ostream& operator<<(std::ostream& o, const Deviation& d) {
  return o << "y " << d.y << " P " << d.probability << " response_spread " << d.response_spread
           << " phase " << d.phase << " spread " << d.spread << " joint " << d.joint << " tempo "
           << d.tempo << " offset " << d.offset;
}
Deviation compare(const PhaseMapper& m, const Matrix& x, const Matrix& mask,
                  bool prune = false) {
  const Trace got = run(m, x, mask);
  Reference ref(m, prune);
  const double fastest = ref.tempo_values.maxCoeff();
  Deviation d;
  for (Index t = 0; t < x.cols(); ++t) {
    const Trace want = ref.step(x.col(t), mask.col(t));
    d.y = std::max(d.y, (got.y.col(t) - want.y).cwiseAbs().maxCoeff());
    d.probability =
        std::max(d.probability, (got.probability.col(t) - want.probability).cwiseAbs().maxCoeff());
    d.response_spread =
        std::max(d.response_spread, (got.response_spread.col(t).cwiseAbs2() -
                                     want.response_spread.cwiseAbs2()).cwiseAbs().maxCoeff());
    d.phase = std::max(d.phase, std::abs(got.phase(t) - want.phase(0)));
    d.spread = std::max(d.spread, std::abs(got.spread(t) * got.spread(t) -
                                           want.spread(0) * want.spread(0)));
    d.joint = std::max(d.joint, (got.joint.col(t) - want.joint).cwiseAbs().maxCoeff());
    d.tempo = std::max(d.tempo, std::abs(got.tempo(t) - want.tempo(0)) / fastest);
    d.offset = std::max(d.offset, (got.offset.col(t) - want.offset).cwiseAbs().maxCoeff());
  }
  return d;
}
// A mask hiding one channel in turn on every fourth frame and everything on frames 60..64.
Matrix some_mask(Index n) {
  Matrix mask = Matrix::Ones(3, n);
  for (Index t = 0; t < n; t += 4) mask((t / 4) % 3, t) = 0.0;
  for (Index t = 60; t < std::min<Index>(65, n); ++t) mask.col(t).setZero();
  return mask;
}

TEST(PhaseMapperTest, LearnsTheDocumentedTransitionsAndVariances) {
  const Demos d;
  const PhaseMapper m = fitted({}, d);
  const Index k = m.params().max_skip;
  ASSERT_EQ(m.transitions().size(), k + 1);
  // The documented rule: one plus the moves counted along the state paths (longer ones as
  // max_skip), normalised, floored at transition_floor, normalised again.
  Vector counts = Vector::Ones(k + 1);
  for (const std::vector<Index>& path : m.learned_template().state_paths())
    for (std::size_t i = 1; i < path.size(); ++i) counts(std::min(path[i] - path[i - 1], k)) += 1;
  Vector moves = (counts / counts.sum()).cwiseMax(m.params().transition_floor);
  moves /= moves.sum();
  EXPECT_MATRIX_NEAR(m.transitions(), moves, 1e-15, 0.0);
  // The variance floor: variance_floor × the channel's mean template variance.
  const Matrix& var = m.learned_template().user_variance();
  ASSERT_EQ(m.emission_variance().rows(), 3);
  ASSERT_EQ(m.emission_variance().cols(), m.states());
  // (1e-15 relative: the channel means may be summed in another order.)
  for (Index c = 0; c < 3; ++c)
    for (Index s = 0; s < m.states(); ++s) {
      const double want = std::max(var(c, s), m.params().variance_floor * var.row(c).mean());
      EXPECT_NEAR(m.emission_variance()(c, s), want, 1e-15 * want) << c << " " << s;
    }
  EXPECT_EQ(m.input_dimension(), 3);
  EXPECT_EQ(m.output_dimension(), 2);
}

TEST(PhaseMapperTest, WithoutTheBeamEqualsTheDenseLogDomainFilter) {
  const Demos d;
  // One tempo: the plain template HMM (the tempo bank is checked below).
  const PhaseMapper exact = fitted({.beam = 0.0, .tempos = {1.0}}, d);
  ASSERT_EQ(exact.tempo_transitions(), exact.transitions());
  const Matrix& x = d.held_out.user;
  // Every quantity is a probability or a mean of values ≤ 1.5 in size; the two filters
  // differ only in rounding (linear domain with a per-step rescale vs log domain), and the
  // filter forgets its past (but for the user offset, a running mean of rounded residuals), so
  // errors do not accumulate: measured ≤ 5.6e-16, bound 1e-9.
  const Deviation all = compare(exact, x, Matrix::Ones(3, x.cols()));
  EXPECT_LT(all.worst(), 1e-9) << all;
  const Deviation masked = compare(exact, x, some_mask(x.cols()));
  EXPECT_LT(masked.worst(), 1e-9) << masked;
  // A template shorter than max_skip + 1 (2 states at the default resolution, moves up to 2):
  // the moves past the end pile onto the last state, on the first frame too.
  const Demos tiny(30);  // takes of 3 or 4 frames
  const PhaseMapper short_one = fitted({.beam = 0.0, .tempos = {1.0}}, tiny);
  ASSERT_LE(short_one.states(), short_one.params().max_skip);
  const Matrix xs = x.leftCols(12);
  EXPECT_LT(compare(short_one, xs, Matrix::Ones(3, 12)).worst(), 1e-9);
  EXPECT_LT(compare(short_one, xs, some_mask(12)).worst(), 1e-9);
}

TEST(PhaseMapperTest, TheDefaultBeamStaysCloseToTheExactFilter) {
  const Demos d;
  const Matrix& x = d.held_out.user;
  const PhaseMapper beamed = fitted({.beam = 1e-10, .tempos = {1.0}}, d);
  const PhaseMapper bank = fitted({.beam = 1e-10}, d);
  const PhaseMapper defaults = fitted({}, d);
  ASSERT_EQ(bank.params().tempos.size(), 7u);
  ASSERT_EQ(defaults.params().beam, 1e-6);
  ASSERT_EQ(defaults.states(), 50);
  const auto label = [](const PhaseMapper& m) {
    return ::testing::Message() << "beam " << m.params().beam << ", "
                                << m.params().tempos.size() << " tempos";
  };
  // The mapper's beam is the documented rule: it matches the reference pruning alike, to
  // rounding. Measured ≤ 1.8e-15, bound 1e-12; a reference pruning at 10 × the beam differs by 1.4e-11
  // to 4.7e-6 on these runs.
  for (const PhaseMapper* m : {&beamed, &bank, &defaults}) {
    SCOPED_TRACE(label(*m));
    const Deviation all = compare(*m, x, Matrix::Ones(3, x.cols()), true);
    EXPECT_LT(all.worst(), 1e-12) << all;
    const Deviation masked = compare(*m, x, some_mask(x.cols()), true);
    EXPECT_LT(masked.worst(), 1e-12) << masked;
  }
  // And a small approximation of the exact filter. A step drops at most N = 50 edge phases,
  // each predicted below `beam` × the peak (≤ 1): at most 50·beam of the predicted mass.
  // They lie far from the observed frame (their emission is no larger than their peers'), so
  // renormalising moves the posterior by at most about twice that in L1, a mean of values of
  // size ≤ 1.5 by about 150·beam (the squared spreads and the offset by a small multiple of
  // that); assuming the steps' errors only add up (the filter forgets, so they should not
  // grow), 130 steps stay below about 2e4·beam: 2e-6 for a beam of 1e-10, 2e-2 for the
  // default 1e-6. A heuristic bound, far above what is measured. Measured at 1e-10: 1.3e-12 unmasked, 2.2e-11 masked with
  // one tempo; 6.0e-13 and 1.7e-11 with the bank. At 1e-6 (the bank): 2.4e-8 and 9.6e-7.
  for (const PhaseMapper* m : {&beamed, &bank, &defaults}) {
    SCOPED_TRACE(label(*m));
    const double bound = 2e4 * m->params().beam;
    const Deviation all = compare(*m, x, Matrix::Ones(3, x.cols()));
    EXPECT_LT(all.worst(), bound) << all;
    const Deviation masked = compare(*m, x, some_mask(x.cols()));
    EXPECT_LT(masked.worst(), bound) << masked;
  }
  // The beam did prune: the window is narrower than the N states at the end.
  const Trace r = run(beamed, x);
  EXPECT_LT(r.last(x.cols() - 1) - r.first(x.cols() - 1) + 1, static_cast<double>(beamed.states()));
}

TEST(PhaseMapperTest, MasksIgnoreUnobservedChannelsWhateverTheyHold) {
  const Demos d;
  const PhaseMapper m = fitted({}, d);
  const Matrix& x = d.held_out.user;
  const Index n = x.cols();
  // An all-ones mask is the unmasked step, bit for bit.
  EXPECT_TRUE(same_run(run(m, x, Matrix::Ones(3, n)), run(m, x)));
  // Channel 1 unobserved: the true value, NaN or 1e300 there changes nothing.
  Matrix mask = Matrix::Ones(3, n);
  mask.row(1).setZero();
  const Trace truth = run(m, x, mask);
  Matrix nan = x, huge = x;
  nan.row(1).setConstant(std::numeric_limits<double>::quiet_NaN());
  huge.row(1).setConstant(1e300);
  EXPECT_TRUE(same_run(run(m, nan, mask), truth));
  EXPECT_TRUE(same_run(run(m, huge, mask), truth));
  // A NaN is unobserved even where the mask says observed.
  EXPECT_TRUE(same_run(run(m, nan, Matrix::Ones(3, n)), truth));
  // Hiding a channel does change the answer (else the checks above prove nothing).
  EXPECT_FALSE(same_bits(truth.y, run(m, x).y));
}

TEST(PhaseMapperTest, AnAllZeroMaskMovesThePhaseByTheTransitionsAlone) {
  const Demos d;
  const PhaseMapper m = fitted({.beam = 0.0, .tempos = {1.0}}, d);
  const Matrix& x = d.held_out.user;
  // From the start: 5 unobserved frames; then 40 observed, then 5 unobserved again, each
  // against the reference with no emission where nothing is seen (1e-9 as above).
  Matrix mask = Matrix::Ones(3, 50);
  mask.leftCols(5).setZero();
  mask.rightCols(5).setZero();
  Matrix garbage = x.leftCols(50);
  garbage.leftCols(5).setConstant(123.0);  // ignored: nothing observed
  EXPECT_LT(compare(m, garbage, mask).worst(), 1e-9);
  // The first unobserved frame is the prior: the moves out of state 0.
  PhaseMapper::State s = m.initial_state();
  Vector y(2);
  m.step(s, x.col(0), Vector::Zero(3), y);
  EXPECT_MATRIX_NEAR(s.probability.head(m.transitions().size()), m.transitions(), 0.0, 1e-15);
  EXPECT_EQ(s.probability.tail(m.states() - m.transitions().size()).cwiseAbs().maxCoeff(), 0.0);
  // With the default tempo bank the prior is P(s, v) = moves_v(s) / V, exactly as stored
  // (one product by 1/V), and the joint filter follows the reference with and without
  // emissions (1e-9 as above).
  const PhaseMapper bank = fitted({.beam = 0.0}, d);
  EXPECT_LT(compare(bank, garbage, mask).worst(), 1e-9);
  const Matrix& moves = bank.tempo_transitions();
  const auto tempos = static_cast<Index>(bank.params().tempos.size());
  ASSERT_LT(moves.rows(), bank.states());
  PhaseMapper::State b = bank.initial_state();
  bank.step(b, x.col(0), Vector::Zero(3), y);
  const Matrix prior = moves * (1.0 / static_cast<double>(tempos));
  // (1e-15: the posterior is divided by its sum, 1 up to rounding.)
  EXPECT_MATRIX_NEAR(b.joint.topRows(moves.rows()), prior, 1e-15, 0.0);
  EXPECT_EQ(b.joint.bottomRows(bank.states() - moves.rows()).cwiseAbs().maxCoeff(), 0.0);
  // P(s) sums the tempos; the mean tempo is the mean of the bank (each tempo's moves sum to 1).
  EXPECT_MATRIX_NEAR(b.probability.head(moves.rows()), prior.rowwise().sum(), 1e-15, 0.0);
  double mean_tempo = 0.0;
  for (double v : bank.params().tempos) mean_tempo += v / static_cast<double>(tempos);
  EXPECT_NEAR(b.tempo, mean_tempo, 1e-14);
}

TEST(PhaseMapperTest, IsDeterministicAndResetRestartsTheStream) {
  const Demos d;
  const PhaseMapper a = fitted({}, d), b = fitted({}, d);
  const Matrix& x = d.held_out.user;
  const Trace first = run(a, x);
  EXPECT_TRUE(same_run(run(a, x), first));  // another state of the same mapper
  EXPECT_TRUE(same_run(run(b, x), first));  // another fit from the same data
  // reset after 40 frames: the stream replays as from a fresh state.
  PhaseMapper::State s = a.initial_state();
  (void)run(a, s, x.leftCols(40));
  a.reset(s);
  EXPECT_EQ(s.phase, 0.0);
  EXPECT_EQ(s.phase_spread, 0.0);
  EXPECT_EQ(s.tempo, 1.0);
  EXPECT_EQ(s.joint.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(same_run(run(a, s, x), first));
  // The same with masks.
  const Matrix mask = some_mask(x.cols());
  const Trace masked = run(a, x, mask);
  (void)run(a, s, x.leftCols(70), mask.leftCols(70));
  a.reset(s);
  EXPECT_TRUE(same_run(run(a, s, x, mask), masked));
}

TEST(PhaseMapperTest, StepAndResetAllocateNothing) {
  const Demos d;
  const PhaseMapper m = fitted({}, d);
  // Every tenth frame holds a NaN, which the unmasked step hides as the masked one does.
  Matrix x = d.held_out.user;
  for (Index t = 5; t < x.cols(); t += 10) x(t % 3, t) = std::numeric_limits<double>::quiet_NaN();
  const Matrix mask = some_mask(x.cols());
  PhaseMapper::State s = m.initial_state();
  Matrix out(2, x.cols());
  Vector phase(x.cols());
  Eigen::internal::set_is_malloc_allowed(false);
  for (Index t = 0; t < x.cols(); ++t) {
    m.step(s, x.col(t), out.col(t));
    m.step(s, x.col(t), mask.col(t), out.col(t));
    phase(t) = s.phase;
    if (t % 50 == 49) m.reset(s);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(out.allFinite());
  EXPECT_TRUE(phase.allFinite());
}

TEST(PhaseMapperTest, ThePhaseAdvancesThroughATrainingTake) {
  const Demos d;
  const PhaseMapper m = fitted({}, d);
  for (std::size_t k = 0; k < d.users.size(); ++k) {
    const Trace r = run(m, d.users[k]);
    const Index n = d.users[k].cols();
    // The prediction only moves mass forward, so the posterior mean can fall back only by
    // the emission reweighting the previous posterior over its support, whose width is a few
    // spreads: the rule allows 2 spreads (+1e-12 for rounding). Measured with the default
    // tempo bank: the phase never falls (nor with one tempo; with the former emission scale
    // 0.1 one tempo fell by up to 0.15 spreads).
    for (Index t = 1; t < n; ++t)
      EXPECT_GE(r.phase(t), r.phase(t - 1) - 2.0 * r.spread(t - 1) - 1e-12)
          << "take " << k << " frame " << t;
    // A take of the training set starts at its beginning and ends at its end; measured
    // (default tempo bank) first ≤ 0.0067, last ≥ 0.984.
    EXPECT_LE(r.phase(0), 0.05) << "take " << k;
    EXPECT_GE(r.phase(n - 1), 0.95) << "take " << k;
    // And answers the responder within the noise and the template's blur: measured RMS
    // ≤ 0.0271 (default tempo bank) against the take's own responder (noise 0.02 per
    // channel), bound 0.06.
    const double rms = std::sqrt((r.y - d.responders[k]).squaredNorm() / static_cast<double>(2 * n));
    EXPECT_LT(rms, 0.06) << "take " << k;
  }
}

TEST(PhaseMapperTest, AnInfiniteOffsetPriorIsThePlainTemplateFilter) {
  const Demos d;
  const double never = std::numeric_limits<double>::infinity();
  const Matrix& x = d.held_out.user;
  const Matrix mask = some_mask(x.cols());
  // Against the reference with no offset at all (1e-9 as for the adapting filter above).
  const PhaseMapper plain = fitted({.beam = 0.0, .user_offset_prior = never}, d);
  EXPECT_LT(compare(plain, x, Matrix::Ones(3, x.cols())).worst(), 1e-9);
  EXPECT_LT(compare(plain, x, mask).worst(), 1e-9);
  // Its offset stays 0, and adapting does change the answer (else the above proves nothing).
  PhaseMapper::State s = plain.initial_state();
  const Trace r = run(plain, s, x);
  EXPECT_EQ(s.user_offset.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(s.user_offset_count.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_FALSE(same_bits(r.y, run(fitted({.beam = 0.0}, d), x).y));
  // ∞ survives a model file.
  const PhaseMapper loaded = support::round_trip(plain);
  EXPECT_EQ(loaded.params().user_offset_prior, never);
  EXPECT_TRUE(same_run(run(loaded, x, mask), run(plain, x, mask)));
}

TEST(PhaseMapperTest, TheOffsetFollowsAShiftedUser) {
  const Demos d;
  const Matrix& x = d.held_out.user;
  const Index n = x.cols();
  // The held-out take, performed 0.3 further along channel 0 and 0.25 back along channel 2.
  const Vector shift{{0.3, 0.0, -0.25}};
  const Matrix shifted = x.colwise() + shift;
  const auto rms = [&](const Trace& r) {
    return std::sqrt((r.y - d.held_out.responder).squaredNorm() / static_cast<double>(2 * n));
  };
  const double never = std::numeric_limits<double>::infinity();
  const PhaseMapper plain = fitted({.user_offset_prior = never}, d);
  const PhaseMapper adapting = fitted({.user_offset_prior = 20.0}, d);
  PhaseMapper::State s = adapting.initial_state();
  const Trace adapted = run(adapting, s, shifted);
  // After n frames the estimate would be n/(n + 20) of the shift if every residual were the
  // shift; but a shift along channel 2 (2u − 1) looks like a phase lag, and the filter
  // explains part of it so: measured 0.67 and 0.78 of that on the shifted channels,
  // 0.0017 on the other. Bounds: at least half, at most 1.1, and 0.05.
  const Vector want = shift * (static_cast<double>(n) / static_cast<double>(n + 20));
  for (Index c : {Index{0}, Index{2}}) {
    EXPECT_GE(s.user_offset(c) / want(c), 0.5) << "channel " << c;
    EXPECT_LE(s.user_offset(c) / want(c), 1.1) << "channel " << c;
  }
  EXPECT_LT(std::abs(s.user_offset(1)), 0.05);
  EXPECT_EQ(s.user_offset_count, Vector::Constant(3, static_cast<double>(n)));
  // And it answers the responder better than the plain filter: measured RMS 0.061 against
  // 0.090 (0.68×). Bound 0.8×.
  const double with = rms(adapted), without = rms(run(plain, shifted));
  EXPECT_LT(with, 0.8 * without);
  // Under a mask each channel counts and updates only its observed frames: channel 1 hidden
  // throughout keeps an offset of 0.
  Matrix mask = some_mask(n);
  mask.row(1).setZero();
  PhaseMapper::State m = adapting.initial_state();
  (void)run(adapting, m, shifted, mask);
  EXPECT_EQ(m.user_offset(1), 0.0);
  const Vector counts = mask.rowwise().sum();
  EXPECT_EQ(m.user_offset_count, counts);
  // With channel 1 hidden the phase is less sure, and more of the shift goes into the phase:
  // measured 0.51 and 0.49 of n_c/(n_c + 20) of the shift; bounds 0.35 and 1.1.
  const Vector masked_want = shift.array() * counts.array() / (counts.array() + 20.0);
  for (Index c : {Index{0}, Index{2}}) {
    EXPECT_GE(m.user_offset(c) / masked_want(c), 0.35) << "channel " << c;
    EXPECT_LE(m.user_offset(c) / masked_want(c), 1.1) << "channel " << c;
  }
  // A reset clears the offset.
  adapting.reset(m);
  EXPECT_EQ(m.user_offset.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(m.user_offset_count.cwiseAbs().maxCoeff(), 0.0);
}

TEST(PhaseMapperTest, ANonFiniteValueCountsAsUnobserved) {
  const Demos d;
  const PhaseMapper m = fitted({}, d);
  const Matrix& x = d.held_out.user;
  // Frame 40 holds NaN in channel 0 and +inf in channel 2, given to the unmasked step: the
  // step is the masked step with those two values hidden, bit for bit (the emission and the
  // offset use channel 1 alone there), and every other frame is a fully observed step.
  Matrix bad = x;
  bad(0, 40) = std::numeric_limits<double>::quiet_NaN();
  bad(2, 40) = std::numeric_limits<double>::infinity();
  PhaseMapper::State s = m.initial_state();
  const Trace r = run(m, s, bad);
  EXPECT_TRUE(r.offset.allFinite());
  EXPECT_TRUE(r.y.allFinite());
  const double n = static_cast<double>(x.cols());
  EXPECT_EQ(s.user_offset_count, (Vector{{n - 1.0, n, n - 1.0}}));
  Matrix mask = Matrix::Ones(x.rows(), x.cols());
  mask(0, 40) = mask(2, 40) = 0.0;
  EXPECT_TRUE(same_run(r, run(m, x, mask)));
  // Not the clean run: channel 1's emission at frame 40 is not the whole frame's.
  EXPECT_FALSE(same_run(r, run(m, x)));
  // A frame with every value non-finite moves the phase by the transitions alone, as an
  // all-zero mask does.
  Matrix none = x, hidden = Matrix::Ones(x.rows(), x.cols());
  none.col(40).setConstant(std::numeric_limits<double>::quiet_NaN());
  hidden.col(40).setZero();
  EXPECT_TRUE(same_run(run(m, none), run(m, x, hidden)));
}

TEST(PhaseMapperTest, RoundTripsThroughBytesAndRefusesBadSettings) {
  const Demos d;
  const PhaseMapper m = fitted({.max_skip = 3, .emission_scale = 0.5}, d);
  const PhaseMapper loaded = support::round_trip(m);
  EXPECT_EQ(loaded.params().max_skip, 3);
  EXPECT_EQ(loaded.params().emission_scale, 0.5);
  EXPECT_TRUE(same_bits(loaded.transitions(), m.transitions()));
  EXPECT_TRUE(same_bits(loaded.emission_variance(), m.emission_variance()));
  EXPECT_TRUE(same_bits(loaded.tempo_transitions(), m.tempo_transitions()));
  EXPECT_EQ(loaded.params().tempos, m.params().tempos);
  EXPECT_EQ(loaded.params().tempo_switch, m.params().tempo_switch);
  const Matrix& x = d.held_out.user;
  EXPECT_TRUE(same_run(run(loaded, x), run(m, x)));
  EXPECT_TRUE(same_run(run(loaded, x, some_mask(x.cols())), run(m, x, some_mask(x.cols()))));
  // The payload starts after 24 header bytes, the signature and its 8-byte length; the eight
  // scalar settings come first (8 bytes each), checked once all are read.
  const support::Bytes good = duet::to_bytes(m);
  const std::size_t payload = 24 + duet::detail::signature<PhaseMapper>().size() + 8;
  ASSERT_EQ(support::get_u64(good, payload), 0u);       // templates.iterations
  ASSERT_EQ(support::get_u64(good, payload + 16),
            std::bit_cast<std::uint64_t>(m.params().templates.resolution));
  ASSERT_EQ(support::get_u64(good, payload + 24), 3u);  // max_skip
  // The settings end after 8 fields, the tempo list (an 8-byte count + 8 bytes per tempo),
  // tempo_switch, nearest_weight, nearest_count and user_offset_prior: here the default
  // bank of 7 tempos.
  ASSERT_EQ(m.params().tempos.size(), 7u);
  ASSERT_EQ(support::get_u64(good, payload + 64), m.params().tempos.size());  // the count
  const std::size_t settings_end = payload + 8 * 8 + 8 + 8 * m.params().tempos.size() + 4 * 8;
  ASSERT_EQ(support::get_u64(good, settings_end - 32),
            std::bit_cast<std::uint64_t>(m.params().tempo_switch));
  ASSERT_EQ(support::get_u64(good, settings_end - 16),
            static_cast<std::uint64_t>(m.params().nearest_count));
  ASSERT_EQ(support::get_u64(good, settings_end - 8), std::bit_cast<std::uint64_t>(100.0));
  const std::string settled = "byte " + std::to_string(settings_end);
  support::Bytes b = good;
  support::put_u64(b, payload + 24, 0);
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); }, {settled, "Params::max_skip is 0"}));
  b = good;
  support::put_u64(b, payload, ~std::uint64_t{0});  // −1
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); }, {settled, "Params::iterations is -1"}));
  b = good;
  support::put_u64(b, payload + 56, std::bit_cast<std::uint64_t>(1.0));
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); }, {settled, "Params::beam is 1"}));
  b = good;  // the second tempo made a copy of the first
  support::put_u64(b, payload + 80, std::bit_cast<std::uint64_t>(m.params().tempos[0]));
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); },
      {settled, "Params::tempos[1] repeats Params::tempos[0] (0.3)"}));
  b = good;
  support::put_u64(b, settings_end - 8, std::bit_cast<std::uint64_t>(-1.0));
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); },
      {settled, "Params::user_offset_prior is -1"}));
  support::put_u64(b, settings_end - 8,
                   std::bit_cast<std::uint64_t>(std::numeric_limits<double>::quiet_NaN()));
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); },
      {settled, "Params::user_offset_prior is nan"}));
  // Transitions that no longer sum to 1.
  const std::size_t move0 =
      support::find_u64(good, std::bit_cast<std::uint64_t>(m.transitions()(0)));
  ASSERT_NE(move0, std::string::npos);
  b = good;
  support::put_u64(b, move0, std::bit_cast<std::uint64_t>(m.transitions()(0) + 0.5));
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); }, {"PhaseMapper transitions are not 4"}));
}

TEST(PhaseMapperTest, RejectsEveryBadSetting) {
  const auto rejects = [](const PhaseMapper::Params& p, const std::string& fragment) {
    return support::throws_with([&] { PhaseMapper{p}; }, {fragment});
  };
  EXPECT_TRUE(rejects({.templates = {.iterations = -1}}, "Params::iterations is -1"));
  EXPECT_TRUE(rejects({.templates = {.tolerance = -1.0}}, "Params::tolerance is -1"));
  EXPECT_TRUE(rejects({.max_skip = 0}, "PhaseMapper::PhaseMapper: Params::max_skip is 0 (expected 1..1000)"));
  EXPECT_TRUE(rejects({.max_skip = 1001}, "Params::max_skip is 1001"));
  EXPECT_TRUE(rejects({.transition_floor = -0.1}, "Params::transition_floor is -0.1 (expected a value in [0, 1))"));
  EXPECT_TRUE(rejects({.transition_floor = 1.0}, "Params::transition_floor is 1"));
  EXPECT_TRUE(rejects({.variance_floor = 0.0}, "Params::variance_floor is 0 (expected a finite value > 0)"));
  EXPECT_TRUE(rejects({.variance_floor = std::numeric_limits<double>::infinity()}, "Params::variance_floor is inf"));
  EXPECT_TRUE(rejects({.emission_scale = 0.0}, "Params::emission_scale is 0 (expected a finite value > 0)"));
  EXPECT_TRUE(rejects({.emission_scale = std::numeric_limits<double>::quiet_NaN()}, "Params::emission_scale is nan"));
  EXPECT_TRUE(rejects({.beam = -0.5}, "Params::beam is -0.5 (expected a value in [0, 1))"));
  EXPECT_TRUE(rejects({.beam = 1.0}, "Params::beam is 1"));
  EXPECT_TRUE(rejects({.tempos = {}}, "PhaseMapper::PhaseMapper: Params::tempos has 0 values (expected 1 to 64)"));
  EXPECT_TRUE(rejects({.tempos = std::vector<double>(65, 1.0)}, "Params::tempos has 65 values (expected 1 to 64)"));
  EXPECT_TRUE(rejects({.tempos = {1.0, 0.0}}, "Params::tempos[1] is 0 (expected a value in (0, 100])"));
  EXPECT_TRUE(rejects({.tempos = {-0.5}}, "Params::tempos[0] is -0.5 (expected a value in (0, 100])"));
  EXPECT_TRUE(rejects({.tempos = {1.0, 2.0, std::numeric_limits<double>::quiet_NaN()}}, "Params::tempos[2] is nan"));
  EXPECT_TRUE(rejects({.tempos = {100.5}}, "Params::tempos[0] is 100.5 (expected a value in (0, 100])"));
  EXPECT_TRUE(rejects({.tempos = {0.5, 1.0, 0.5}}, "Params::tempos[2] repeats Params::tempos[0] (0.5)"));
  EXPECT_TRUE(rejects({.tempo_switch = -0.1}, "Params::tempo_switch is -0.1 (expected a value in [0, 1))"));
  EXPECT_TRUE(rejects({.tempo_switch = 1.0}, "Params::tempo_switch is 1 (expected a value in [0, 1))"));
  EXPECT_TRUE(rejects({.tempo_switch = std::numeric_limits<double>::quiet_NaN()}, "Params::tempo_switch is nan"));
  EXPECT_TRUE(rejects({.user_offset_prior = -1.0}, "PhaseMapper::PhaseMapper: Params::user_offset_prior is -1 (expected a value in [0, inf])"));
  EXPECT_TRUE(rejects({.user_offset_prior = std::numeric_limits<double>::quiet_NaN()}, "Params::user_offset_prior is nan"));
  EXPECT_NO_THROW(PhaseMapper({.user_offset_prior = 0.0}));
  EXPECT_NO_THROW(PhaseMapper({.user_offset_prior = std::numeric_limits<double>::infinity()}));
  // The edges are valid: 64 distinct tempos, tempo 100, no tempo switch.
  std::vector<double> many(64);
  for (std::size_t i = 0; i < many.size(); ++i) many[i] = 0.5 + 0.1 * static_cast<double>(i);
  EXPECT_NO_THROW(PhaseMapper({.tempos = many}));
  EXPECT_NO_THROW(PhaseMapper({.tempos = {100.0}, .tempo_switch = 0.0}));
  const std::vector<Matrix> a = {support::normal(2, 10, 1)}, b = {support::normal(2, 9, 2)};
  EXPECT_TRUE(support::throws_with([&] { PhaseMapper{}.fit(a, b); },
                                   {"PhaseMapper::fit", "10 input frames and 9 output frames"}));
}

TEST(PhaseMapperTest, TheTempoTransitionsFollowTheStretchingRule) {
  const Demos d;
  // The default bank (max_skip 2), and a bank with a tempo so slow that its moves reach only 1
  // and one whose stretched moves fall between whole moves (max_skip 3: 0.1·3 = 0.3, 2.5·3 = 7.5).
  const std::vector<PhaseMapper::Params> settings = {
      {}, {.max_skip = 3, .tempos = {0.1, 1.0, 2.5}}, {.tempos = {0.5, 1.0, 2.0}}};
  for (const PhaseMapper::Params& p : settings) {
    const PhaseMapper m = fitted(p, d);
    const Matrix& got = m.tempo_transitions();
    const Index k = p.max_skip;
    const double fastest = *std::max_element(p.tempos.begin(), p.tempos.end());
    const auto band = std::max(k, static_cast<Index>(std::ceil(fastest * static_cast<double>(k))));
    ASSERT_EQ(got.rows(), band + 1);
    ASSERT_EQ(got.cols(), static_cast<Index>(p.tempos.size()));
    for (std::size_t t = 0; t < p.tempos.size(); ++t) {
      const double v = p.tempos[t];
      const auto col = got.col(static_cast<Index>(t));
      SCOPED_TRACE("tempo " + std::to_string(v));
      // Each column sums to 1 (1e-15: a sum of at most 13 values ≤ 1).
      EXPECT_NEAR(col.sum(), 1.0, 1e-15);
      EXPECT_GE(col.minCoeff(), 0.0);
      if (v == 1.0) {  // the learned moves, bit for bit, and nothing beyond max_skip
        EXPECT_TRUE(same_bits(col.head(k + 1), m.transitions()));
        EXPECT_EQ(col.tail(band - k).cwiseAbs().maxCoeff(), 0.0);
        continue;
      }
      // The rule: a move of m becomes v·m, split linearly between floor and ceil; the floor
      // transition_floor on moves 0..reach, reach = max(1, ⌈v·max_skip⌉); normalised.
      Vector want = Vector::Zero(band + 1);
      for (Index move = 0; move <= k; ++move) {
        const double at = v * static_cast<double>(move);
        const double low = std::floor(at);
        want(static_cast<Index>(low)) += (1.0 - (at - low)) * m.transitions()(move);
        if (at > low) want(static_cast<Index>(low) + 1) += (at - low) * m.transitions()(move);
      }
      const auto reach =
          std::max<Index>(1, static_cast<Index>(std::ceil(v * static_cast<double>(k))));
      want.head(reach + 1) = want.head(reach + 1).cwiseMax(p.transition_floor);
      want /= want.sum();
      // The same operations in the same order: 1e-15 allows a different summation order.
      EXPECT_MATRIX_NEAR(col, want, 1e-15, 0.0);
      // The reach: every move up to it has probability (the floor 0.02 > 0), none beyond it.
      EXPECT_GT(col.head(reach + 1).minCoeff(), 0.0);
      if (reach < band) {
        EXPECT_EQ(col.tail(band - reach).cwiseAbs().maxCoeff(), 0.0);
      }
    }
  }
}

TEST(PhaseMapperTest, WithoutTheBeamEqualsTheDenseJointFilterOverTempos) {
  const Demos d;
  const Matrix& x = d.held_out.user;
  // The default bank of 7 tempos and a 3-tempo bank, against the NV-state reference: as for
  // one tempo, rounding only; measured ≤ 2.0e-15 (joint) and ≤ 8.9e-16 (the squared response
  // spread), bound 1e-9.
  for (const PhaseMapper::Params& p :
       {PhaseMapper::Params{.beam = 0.0}, PhaseMapper::Params{.beam = 0.0, .tempos = {0.5, 1.0, 2.0}}}) {
    const PhaseMapper exact = fitted(p, d);
    SCOPED_TRACE(std::to_string(p.tempos.size()) + " tempos");
    const Deviation all = compare(exact, x, Matrix::Ones(3, x.cols()));
    EXPECT_LT(all.worst(), 1e-9) << all;
    const Deviation masked = compare(exact, x, some_mask(x.cols()));
    EXPECT_LT(masked.worst(), 1e-9) << masked;
    // The reference is not trivially satisfied: the tempo moved away from its prior mean.
    const Trace r = run(exact, x);
    EXPECT_GT(r.tempo.maxCoeff() - r.tempo.minCoeff(), 0.1);
  }
  // A template shorter than the fastest move (3 or 4 states; the default bank's moves reach
  // 8): the moves past the end pile onto the last state, on the first frame too.
  const Demos tiny(30);
  const PhaseMapper short_one = fitted({.beam = 0.0}, tiny);
  ASSERT_LE(short_one.states(), 4);
  const Matrix xs = x.leftCols(12);
  EXPECT_LT(compare(short_one, xs, Matrix::Ones(3, 12)).worst(), 1e-9);
  EXPECT_LT(compare(short_one, xs, some_mask(12)).worst(), 1e-9);
}

// `x` replayed `speed` times faster: frame i is x at time speed·i, linearly interpolated.
Matrix faster(const Matrix& x, double speed) {
  const auto n = static_cast<Index>(std::floor(static_cast<double>(x.cols() - 1) / speed)) + 1;
  Matrix out(x.rows(), n);
  for (Index i = 0; i < n; ++i) {
    const double at = speed * static_cast<double>(i);
    const auto low = std::min(static_cast<Index>(std::floor(at)), x.cols() - 2);
    const double w = at - static_cast<double>(low);
    out.col(i) = (1.0 - w) * x.col(low) + w * x.col(low + 1);
  }
  return out;
}

TEST(PhaseMapperTest, TheTempoBankFollowsAFastStream) {
  const Demos d;
  // A training-like take (101 frames, the training takes have 90..120; γ = 1, fresh noise)
  // replayed 2.5× faster: 41 frames, the last at the take's end.
  const Matrix x = faster(take(101, 1.0, 99).user, 2.5);
  ASSERT_EQ(x.cols(), 41);
  const PhaseMapper bank = fitted({}, d), one = fitted({.tempos = {1.0}}, d);
  const Trace fast = run(bank, x), slow = run(one, x);
  const Index end = x.cols() - 1;
  // The bank settles on a fast tempo and reaches the end. Measured: tempo 2.02, phase 0.982.
  EXPECT_GT(fast.tempo(end), 1.5);
  EXPECT_GE(fast.phase(end), 0.9);
  // One tempo lags behind: its moves were learned at the demonstrations' speed. Measured: final
  // phase 0.921 against the bank's 0.982; mean |phase − i/40| 0.090 against 0.055.
  EXPECT_GT(fast.phase(end), slow.phase(end));
  const Vector truth = Vector::LinSpaced(x.cols(), 0.0, 1.0);
  EXPECT_LT((fast.phase - truth).cwiseAbs().mean(), (slow.phase - truth).cwiseAbs().mean());
}

// The nearest-neighbour blend, written out from its documentation: the training frames
// under the state their demonstration was assigned (learned_template().state_paths()),
// in state order, then demonstration order, then frame order.
struct Neighbours {
  Matrix user, responder;
  std::vector<Index> state;
  Neighbours(const PhaseMapper& m, const Demos& d) {
    const auto& paths = m.learned_template().state_paths();
    Index total = 0;
    for (const Matrix& u : d.users) total += u.cols();
    user.resize(3, total);
    responder.resize(2, total);
    Index at = 0;
    for (Index s = 0; s < m.states(); ++s)
      for (std::size_t demo = 0; demo < d.users.size(); ++demo)
        for (std::size_t f = 0; f < paths[demo].size(); ++f)
          if (paths[demo][f] == s) {
            user.col(at) = d.users[demo].col(static_cast<Index>(f));
            responder.col(at) = d.responders[demo].col(static_cast<Index>(f));
            state.push_back(s);
            ++at;
          }
    EXPECT_EQ(at, total);  // every frame has one state in 0..N − 1
  }
};

// What the blend should answer after a step of the w > 0 mapper: `hmm` is the w = 0 mapper's
// output for the same frame, `p` the posterior over the states (State::probability) inside
// the window first..last; `seen` the observed channels. Counts the candidates in `gated`.
Vector blended(const Neighbours& nb, const Vector& hmm, const Vector& p, Index first, Index last,
               const Vector& x, const std::vector<bool>& seen, double w, Index k, Index& gated) {
  gated = 0;
  if (std::find(seen.begin(), seen.end(), true) == seen.end()) return hmm;  // nothing observed
  const double peak = p.segment(first, last - first + 1).maxCoeff();
  std::vector<std::pair<double, Index>> candidates;  // (squared distance, frame)
  for (Index f = 0; f < nb.user.cols(); ++f) {
    const Index s = nb.state[static_cast<std::size_t>(f)];
    if (s < first || s > last || p(s) < 1e-3 * peak) continue;
    double d2 = 0.0;
    for (Index c = 0; c < x.size(); ++c)
      if (seen[static_cast<std::size_t>(c)]) d2 += (nb.user(c, f) - x(c)) * (nb.user(c, f) - x(c));
    candidates.emplace_back(d2, f);
  }
  gated = static_cast<Index>(candidates.size());
  // Stable: equal distances keep the earlier frame in the order above.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  const auto used = std::min<std::size_t>(static_cast<std::size_t>(k), candidates.size());
  Vector mean = Vector::Zero(2);
  for (std::size_t i = 0; i < used; ++i) mean += nb.responder.col(candidates[i].second);
  mean /= static_cast<double>(used);
  return (1.0 - w) * hmm + w * mean;
}

// The largest |y − reference| of the blended mapper over a stream (masked where given), with
// the w = 0 mapper `plain` as the HMM part. Also checks the HMM part is the same in both, and
// that frames with nothing observed answer the w = 0 output bit for bit; `blended_frames`
// counts the frames where the blend moved the output, `mean_gated` the mean candidate count.
struct BlendCheck {
  double worst = 0.0, mean_gated = 0.0;
  Index blended_frames = 0, blind_frames = 0, fewer_than_k = 0;
};
BlendCheck check_blend(const PhaseMapper& m, const PhaseMapper& plain, const Demos& d,
                       const Matrix& x, const std::optional<Matrix>& mask = std::nullopt) {
  const Trace got = run(m, x, mask), hmm = run(plain, x, mask);
  // The HMM part does not depend on w: the same posterior bit for bit.
  EXPECT_TRUE(same_bits(got.probability, hmm.probability));
  EXPECT_TRUE(same_bits(got.joint, hmm.joint));
  EXPECT_TRUE(same_bits(got.response_spread, hmm.response_spread));  // the template's
  EXPECT_TRUE(same_bits(got.offset, hmm.offset));
  const Neighbours nb(m, d);
  const double w = m.params().nearest_weight;
  const Index k = m.params().nearest_count;
  BlendCheck out;
  for (Index t = 0; t < x.cols(); ++t) {
    std::vector<bool> seen(3);
    for (Index c = 0; c < 3; ++c)
      seen[static_cast<std::size_t>(c)] = (!mask || (*mask)(c, t) != 0.0) && std::isfinite(x(c, t));
    const auto first = static_cast<Index>(got.first(t)), last = static_cast<Index>(got.last(t));
    // No probability outside the window (so gating inside it is gating over all states).
    const Vector p = got.probability.col(t);
    EXPECT_EQ(p.head(first).cwiseAbs().sum() + p.tail(m.states() - 1 - last).cwiseAbs().sum(), 0.0);
    Index gated = 0;
    // The neighbours are sought for the features less the offset before this step.
    const Vector offset = t > 0 ? Vector(got.offset.col(t - 1)) : Vector::Zero(3);
    const Vector xt = x.col(t) - offset;
    const Vector want = blended(nb, hmm.y.col(t), p, first, last, xt, seen, w, k, gated);
    out.worst = std::max(out.worst, (got.y.col(t) - want).cwiseAbs().maxCoeff());
    out.mean_gated += static_cast<double>(gated) / static_cast<double>(x.cols());
    if (gated < k) ++out.fewer_than_k;
    if (gated == 0) {
      ++out.blind_frames;
      EXPECT_TRUE(same_bits(got.y.col(t), hmm.y.col(t))) << "frame " << t;
    } else if (got.y.col(t) != hmm.y.col(t)) {
      ++out.blended_frames;
    }
  }
  return out;
}

// The held-out stream with NaN in the channels the mask hides (they must be ignored).
Matrix hidden_as_nan(const Matrix& x, const Matrix& mask) {
  Matrix out = x;
  for (Index t = 0; t < x.cols(); ++t)
    for (Index c = 0; c < x.rows(); ++c)
      if (mask(c, t) == 0.0) out(c, t) = std::numeric_limits<double>::quiet_NaN();
  return out;
}

TEST(PhaseMapperTest, TheNearestBlendEqualsTheBruteForceNeighbours) {
  const Demos d;
  const PhaseMapper plain = fitted({}, d);
  ASSERT_EQ(plain.params().nearest_weight, 0.0);  // the default: no blend
  const Matrix& x = d.held_out.user;
  const Matrix mask = some_mask(x.cols());  // frames 60..64 observe nothing
  const Matrix nan_x = hidden_as_nan(x, mask);
  for (const Index k : {Index{1}, Index{3}, Index{20}, Index{10000}}) {
    SCOPED_TRACE("k " + std::to_string(k));
    const PhaseMapper m = fitted({.nearest_weight = 0.3, .nearest_count = k}, d);
    ASSERT_EQ(m.states(), plain.states());
    // y is (1 − w)·(≤ 1.5) + w·(a mean of ≤ k frames of size ≤ 1.1), and the same neighbours
    // are found unless two distances tie within rounding: the sums differ only in order,
    // 1e-12. Measured: 0 (k = 1), 1.1e-16 (k = 3, 20, 10000); masked ≤ 2.2e-16.
    const BlendCheck all = check_blend(m, plain, d, x);
    EXPECT_LT(all.worst, 1e-12);
    EXPECT_EQ(all.blind_frames, 0);
    // The blend did act on every frame (else the comparison proves little).
    EXPECT_EQ(all.blended_frames, x.cols());
    const BlendCheck masked = check_blend(m, plain, d, nan_x, mask);
    EXPECT_LT(masked.worst, 1e-12);
    EXPECT_EQ(masked.blind_frames, 5);  // frames 60..64: the w = 0 output, bit for bit
    EXPECT_EQ(masked.blended_frames, x.cols() - 5);
    // k = 10000 exceeds the 420 training frames: every gated frame is averaged, which pins
    // the gate itself (a gate at 1e-4 of the peak instead fails here by 0.023; for k ≤ 20 the
    // frames it adds are never among the nearest). Measured: 66.6 gated frames per step on
    // average, never fewer than 35.
    if (k == 10000) {
      EXPECT_EQ(all.fewer_than_k, x.cols());
    } else {
      EXPECT_EQ(all.fewer_than_k, 0);
    }
    EXPECT_GT(all.mean_gated, 20.0);
    EXPECT_LT(all.mean_gated, 420.0);  // the gate drops frames
  }
}

// Equal distances keep the earlier frame: a demonstration repeated (same user frames, so the
// same state path and the same distances, bit for bit) with its responder shifted by 0.5.
TEST(PhaseMapperTest, TheNearestBlendBreaksTiesByDemonstrationOrder) {
  Demos d;
  d.users.push_back(d.users[1]);
  d.responders.push_back((d.responders[1].array() + 0.5).matrix());
  // A training take: its own frames lie at distance 0 (with no user offset to move them).
  const double never = std::numeric_limits<double>::infinity();
  const PhaseMapper plain = fitted({.user_offset_prior = never}, d);
  const Matrix& x = d.users[1];
  for (const Index k : {Index{1}, Index{2}}) {
    SCOPED_TRACE("k " + std::to_string(k));
    const PhaseMapper m =
        fitted({.nearest_weight = 1.0, .nearest_count = k, .user_offset_prior = never}, d);
    const auto& paths = m.learned_template().state_paths();
    ASSERT_EQ(paths[4], paths[1]);
    EXPECT_LT(check_blend(m, plain, d, x).worst, 1e-12);  // 1e-12 as above
    // Directly: where the frame's own state is gated, k = 1 answers the first copy's
    // responder frame bit for bit (never the shifted one), and k = 2 the mean of both,
    // r + 0.25 (two terms of size ≤ 1.1: 1e-15).
    const Trace r = run(m, x);
    Index exact = 0;
    for (Index t = 0; t < x.cols(); ++t) {
      const Vector want = k == 1 ? Vector(d.responders[1].col(t))
                                 : Vector(d.responders[1].col(t).array() + 0.25);
      if ((r.y.col(t) - want).cwiseAbs().maxCoeff() <= (k == 1 ? 0.0 : 1e-15)) ++exact;
      EXPECT_NE(r.y.col(t), d.responders[4].col(t)) << "frame " << t;
    }
    // Measured: every one of the 100 frames (a training take: its own state is always gated).
    EXPECT_EQ(exact, x.cols());
  }
}

TEST(PhaseMapperTest, AWeightOfOneAnswersTheNeighboursMeanAlone) {
  const Demos d;
  const PhaseMapper plain = fitted({}, d);
  const PhaseMapper m = fitted({.nearest_weight = 1.0, .nearest_count = 3}, d);
  const Matrix& x = d.held_out.user;
  const Matrix mask = some_mask(x.cols());
  // The reference with w = 1 is 0·hmm + mean: the neighbours' mean, 1e-12 as above.
  EXPECT_LT(check_blend(m, plain, d, x).worst, 1e-12);
  EXPECT_LT(check_blend(m, plain, d, x, mask).worst, 1e-12);
  // Directly: at the first frame the answer is the mean of the 3 nearest gated training
  // frames' responders, whatever the template says.
  const Neighbours nb(m, d);
  PhaseMapper::State s = m.initial_state();
  Vector y(2);
  m.step(s, x.col(0), y);
  Index gated = 0;
  const Vector mean = blended(nb, Vector::Constant(2, 1e6), s.probability, s.first, s.last,
                              x.col(0), {true, true, true}, 1.0, 3, gated);
  ASSERT_GE(gated, 3);
  EXPECT_MATRIX_NEAR(y, mean, 0.0, 1e-12);
  // (The 10⁶ stand-in for the HMM output above had weight 0.) Not the template's answer.
  EXPECT_FALSE(same_bits(run(m, x).y, run(plain, x).y));
}

TEST(PhaseMapperTest, RefusesBadNearestSettings) {
  const auto rejects = [](const PhaseMapper::Params& p, const std::string& fragment) {
    return support::throws_with([&] { PhaseMapper{p}; }, {fragment});
  };
  EXPECT_TRUE(rejects({.nearest_weight = -0.1},
                      "PhaseMapper::PhaseMapper: Params::nearest_weight is -0.1 (expected a value in [0, 1])"));
  EXPECT_TRUE(rejects({.nearest_weight = 1.5}, "Params::nearest_weight is 1.5 (expected a value in [0, 1])"));
  EXPECT_TRUE(rejects({.nearest_weight = std::numeric_limits<double>::quiet_NaN()},
                      "Params::nearest_weight is nan"));
  EXPECT_TRUE(rejects({.nearest_count = 0},
                      "PhaseMapper::PhaseMapper: Params::nearest_count is 0 (expected 1..10000)"));
  EXPECT_TRUE(rejects({.nearest_count = 10001}, "Params::nearest_count is 10001 (expected 1..10000)"));
  EXPECT_TRUE(rejects({.templates = {.resolution = 0.0}}, "Params::resolution is 0"));
  // The edges are valid.
  EXPECT_NO_THROW(PhaseMapper({.nearest_weight = 0.0, .nearest_count = 1}));
  EXPECT_NO_THROW(PhaseMapper({.nearest_weight = 1.0, .nearest_count = 10000}));
  // The defaults: no blend, 20 neighbours, moves up to 2 states, a user offset estimated.
  const PhaseMapper::Params p;
  EXPECT_EQ(p.nearest_weight, 0.0);
  EXPECT_EQ(p.nearest_count, 20);
  EXPECT_EQ(p.max_skip, 2);
  EXPECT_EQ(p.user_offset_prior, 100.0);
}

TEST(PhaseMapperTest, TheBlendRoundTripsThroughBytesAndKeepsFramesOnlyWhenOn) {
  const Demos d;
  const Matrix& x = d.held_out.user;
  const Matrix mask = some_mask(x.cols());
  const PhaseMapper on = fitted({.nearest_weight = 0.3, .nearest_count = 5}, d);
  const PhaseMapper off = fitted({}, d);
  for (const PhaseMapper* m : {&on, &off}) {
    SCOPED_TRACE("w " + std::to_string(m->params().nearest_weight));
    const PhaseMapper loaded = support::round_trip(*m);
    EXPECT_EQ(loaded.params().nearest_weight, m->params().nearest_weight);
    EXPECT_EQ(loaded.params().nearest_count, m->params().nearest_count);
    EXPECT_EQ(loaded.params().templates.resolution, 0.5);
    EXPECT_TRUE(same_run(run(loaded, x), run(*m, x)));
    EXPECT_TRUE(same_run(run(loaded, x, mask), run(*m, x, mask)));
  }
  // The w > 0 file holds the 420 training frames (3 user + 2 responder doubles each) and the
  // N + 1 state offsets on top of the w = 0 file, nothing else: the w = 0 mapper keeps none.
  const support::Bytes with = duet::to_bytes(on), without = duet::to_bytes(off);
  ASSERT_EQ(on.states(), off.states());
  const auto n = static_cast<std::size_t>(on.states());
  EXPECT_EQ(with.size() - without.size(), 8 * 5 * 420 + 8 * (n + 1));
  // A file whose nearest_weight disagrees with the frames it holds is refused. The settings
  // end (see RoundTripsThroughBytesAndRefusesBadSettings) with nearest_weight, nearest_count.
  const std::size_t payload = 24 + duet::detail::signature<PhaseMapper>().size() + 8;
  const std::size_t weight_at = payload + 8 * 8 + 8 + 8 * 7 + 8;
  ASSERT_EQ(support::get_u64(with, weight_at), std::bit_cast<std::uint64_t>(0.3));
  ASSERT_EQ(support::get_u64(without, weight_at), std::bit_cast<std::uint64_t>(0.0));
  support::Bytes b = without;
  support::put_u64(b, weight_at, std::bit_cast<std::uint64_t>(0.3));
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); },
      {"PhaseMapper nearest-neighbour frames do not match the template"}));
  b = with;
  support::put_u64(b, weight_at, std::bit_cast<std::uint64_t>(0.0));
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); },
      {"PhaseMapper nearest-neighbour frames do not match a zero nearest_weight (none kept)"}));
  b = with;
  support::put_u64(b, weight_at + 8, 0);  // nearest_count 0
  support::rechecksum(b);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::from_bytes<PhaseMapper>(b); }, {"Params::nearest_count is 0"}));
}

TEST(PhaseMapperTest, TheBlendIsDeterministic) {
  const Demos d;
  const PhaseMapper::Params p{.nearest_weight = 0.3, .nearest_count = 7};
  const PhaseMapper a = fitted(p, d), b = fitted(p, d);
  const Matrix& x = d.held_out.user;
  const Matrix mask = some_mask(x.cols());
  EXPECT_TRUE(same_run(run(a, x), run(b, x)));
  EXPECT_TRUE(same_run(run(a, x, mask), run(b, x, mask)));
  EXPECT_EQ(duet::to_bytes(a), duet::to_bytes(b));
  // A reset replays the stream as from a fresh state, blend included.
  PhaseMapper::State s = a.initial_state();
  (void)run(a, s, x.leftCols(40));
  a.reset(s);
  EXPECT_TRUE(same_run(run(a, s, x), run(b, x)));
}

}  // namespace
}  // namespace phase_mapper_test
