#pragma once

/// @file
/// @brief duet::PhaseMapper: a left-to-right hidden Markov model over a duet::Template that
/// tracks where in the interaction the user is and answers with the responder's posture there.

#include <duet/core/concepts.hpp>
#include <duet/core/detail/nearest_list.hpp>
#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/types.hpp>
#include <duet/map/detail/sequences.hpp>
#include <duet/map/template.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace duet {

/// @brief Tracks the phase of an interaction with a template hidden Markov model and answers
/// with the posterior-mean responder posture.
///
/// fit() learns a duet::Template from the demonstrations; its N frames are the states of a
/// left-to-right HMM. From one frame to the next the phase stays, advances by one, or skips
/// ahead by up to Params::max_skip states, with probabilities counted from the template's
/// state paths (plus one per move, and at least Params::transition_floor each, then
/// normalised); past the last state the phase stays at the end. A state emits the user's
/// features as a Gaussian with the template frame's mean and per-channel variance, floored at
/// Params::variance_floor times the channel's mean template variance; its log-density is
/// multiplied by Params::emission_scale (below 1 tempers channels that move together). The
/// default, 0.03, is weak: the transitions then carry the phase through stretches where many
/// template frames fit the user alike, where stronger emissions park it on one of them (see
/// @ref page_phase).
///
/// step() runs one causal forward-filter update: predict by the transitions, weigh by the
/// emission, normalise. The predicted band (the last band moved forward by the transitions)
/// is trimmed from both ends, never inside, while its end state's predicted probability,
/// summed over the tempos, is not above Params::beam times the largest; those states drop out
/// (0 keeps every state with any probability: the exact filter). The first frame starts from
/// the transitions out of state 0. The output is Σₛ P(s)·r(s), the posterior mean of the
/// template's responder frames; the state also holds the phase estimate (posterior mean and
/// standard deviation of s/(N − 1), 0 = start, 1 = end) and the response's per-channel
/// standard deviation (the template's spread plus the spread of the mean over the states).
///
/// Tempo: a user may move faster or slower than the demonstrations. With several
/// Params::tempos the hidden state is (phase, tempo): each tempo v has its own moves, the
/// learned moves stretched by v (a move of m becomes v·m, split between the two nearest whole
/// moves; then floored and normalised again), and from one frame to the next the tempo
/// changes with probability Params::tempo_switch, to any other tempo alike. The phase's
/// posterior sums over the tempos; State::tempo is the posterior-mean tempo (1 before the
/// first step). With the single tempo 1 this is the plain template HMM; the default bank
/// tracks 0.3× to 3.6× the demonstrations' tempo.
///
/// Partial observation: step(state, x, observed, y) uses only the channels with a nonzero
/// entry in `observed` and a finite value; with nothing observed the phase moves by the
/// transitions alone. The unmasked step(state, x, y) counts a NaN or infinite value as
/// unobserved too.
///
/// The user's offset: a person the model has not seen holds every pose a little differently
/// (longer arms, another stance), which pulls the filter toward whichever template frames sit
/// nearest that difference. With a finite Params::user_offset_prior c each stream estimates
/// the user's constant offset from the template, per channel, as the mean of the residuals
/// x − Σₛ P(s)·μ(s) (the observed frame less the posterior-mean template frame) shrunk toward
/// 0 by c frames of prior: after n observed frames of a channel, b = (Σ residuals)/(n + c).
/// Each step weighs its emissions (and seeks its nearest neighbours) with x − b, then adds its
/// residual to b. Unobserved channels (a non-finite value among them) neither use nor update
/// theirs. State::user_offset holds b; a reset clears it. c = ∞ never adapts (b stays 0: the
/// plain template HMM). The default of 100 frames lets b grow slowly, so the motion itself is
/// not absorbed into it; on the HHI recordings it lowers the error on people the model has
/// not seen, and compare_mappers' inner leave-one-pair-out folds choose a finite prior over ∞
/// for every held-out pair (see @ref page_phase). (This is the user's offset, not the responder's
/// start-pose offset of duet::StartBlend::Offset.)
///
/// Nearest neighbours: with Params::nearest_weight w > 0, fit() also keeps every training
/// frame (the user's features and the responder's frame) under the template state its
/// demonstration was assigned to, and each step answers (1 − w)·(the posterior mean above) +
/// w·(the mean responder frame of the Params::nearest_count training frames nearest to x),
/// the neighbours sought only among the frames of the states holding at least 10⁻³ of the
/// posterior's peak: frame-level nearest neighbours, gated by the phase. Under a mask the
/// distance counts the observed channels only; with nothing observed the blend is skipped.
/// State::response_spread stays the template's. On the HHI recordings a fixed w = 0.3 lowers
/// the error on people the model has not seen, but an inner leave-one-pair-out loop over the
/// training pairs does not find that weight (see @ref page_phase); the default 0 keeps the
/// template HMM alone, and the fastest step.
///
/// @par Complexity
/// fit: as duet::Template. step: O(B·(p + q + V·K)) for the B states in the beam (at most
/// N, a few dozen when the filter is sure), V tempos and moves up to K = ⌈max tempo ·
/// max_skip⌉, plus O(C·(p + k)) for the C training frames of the gated states when the
/// nearest-neighbour blend is on; no allocation.
/// @ingroup mappers
class PhaseMapper {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Template::Params templates{};    ///< the template's DBA settings
    Index max_skip = 2;              ///< the largest forward move per frame, ≥ 1
    double transition_floor = 0.02;  ///< least probability of each move 0..max_skip, in [0, 1)
    double variance_floor = 3.0;     ///< emission variance floor, × the channel's mean, > 0
    double emission_scale = 0.03;    ///< multiplies the emission log-density, > 0
    double beam = 1e-6;              ///< relative pruning threshold, in [0, 1); 0 = exact
    /// the tempos tracked, each in (0, 100], distinct ({1}: the plain template HMM)
    std::vector<double> tempos = {0.3, 0.5, 0.75, 1.0, 1.6, 2.4, 3.6};
    double tempo_switch = 0.01;  ///< per-frame probability of changing tempo, in [0, 1)
    /// the nearest training frames' share of the output, in [0, 1] (0: the template HMM alone)
    double nearest_weight = 0.0;
    Index nearest_count = 20;  ///< the training frames averaged by the blend, 1..10000
    /// the prior weight, in frames, of a zero user offset, in [0, ∞] (∞: no adaptation)
    double user_offset_prior = 100.0;
  };

  /// @brief The per-stream filter state.
  struct State {
    Vector probability;      ///< P(s) after the last step (N values)
    Matrix joint;            ///< P(s, tempo) after the last step (N×V)
    Matrix mixed;            ///< scratch: P(s, tempo) after the tempo switch (N×V)
    Matrix predicted_joint;  ///< scratch: the prediction per tempo (N×V)
    Vector predicted;        ///< scratch: the prediction summed over the tempos
    Vector log_emission;     ///< scratch: the emission log-densities
    Vector weight;           ///< scratch: the observed-channel mask (p values)
    Vector input;            ///< scratch: the observed features, 0 elsewhere (p values)
    Vector response_spread;  ///< per-channel standard deviation of the last output (q)
    double phase = 0.0;         ///< posterior mean of the phase, 0..1
    double phase_spread = 0.0;  ///< posterior standard deviation of the phase
    double tempo = 1.0;         ///< posterior mean of the tempo
    Index first = 0;  ///< the first state holding probability
    Index last = -1;  ///< the last state holding probability (below first: not started)
    std::vector<Index> nearest_index;  ///< scratch: the nearest training frames (nearest_count)
    Vector nearest_distance;           ///< scratch: their squared distances (nearest_count)
    Vector nearest;                    ///< scratch: their mean responder frame (q)
    Vector user_offset;        ///< the user's estimated offset from the template (p values)
    Vector user_offset_count;  ///< the observed frames behind each channel's offset (p)
    Vector shifted;            ///< scratch: the features less the offset (p values)
    Vector expected;           ///< scratch: the posterior-mean template frame (p values)
  };

  PhaseMapper() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit PhaseMapper(const Params& params) : params_(params) {
    const Template check(params.templates);
    detail::require(params.max_skip >= 1 && params.max_skip <= 1000, "PhaseMapper::PhaseMapper",
                    "Params::max_skip is ", params.max_skip, " (expected 1..1000)");
    detail::require(std::isfinite(params.transition_floor) && params.transition_floor >= 0.0 &&
                        params.transition_floor < 1.0,
                    "PhaseMapper::PhaseMapper", "Params::transition_floor is ",
                    params.transition_floor, " (expected a value in [0, 1))");
    detail::require(std::isfinite(params.variance_floor) && params.variance_floor > 0.0,
                    "PhaseMapper::PhaseMapper", "Params::variance_floor is ",
                    params.variance_floor, " (expected a finite value > 0)");
    detail::require(std::isfinite(params.emission_scale) && params.emission_scale > 0.0,
                    "PhaseMapper::PhaseMapper", "Params::emission_scale is ",
                    params.emission_scale, " (expected a finite value > 0)");
    detail::require(std::isfinite(params.beam) && params.beam >= 0.0 && params.beam < 1.0,
                    "PhaseMapper::PhaseMapper", "Params::beam is ", params.beam,
                    " (expected a value in [0, 1))");
    detail::require(!params.tempos.empty() && params.tempos.size() <= 64,
                    "PhaseMapper::PhaseMapper", "Params::tempos has ", params.tempos.size(),
                    " values (expected 1 to 64)");
    for (std::size_t i = 0; i < params.tempos.size(); ++i) {
      detail::require(std::isfinite(params.tempos[i]) && params.tempos[i] > 0.0 &&
                          params.tempos[i] <= 100.0,
                      "PhaseMapper::PhaseMapper", "Params::tempos[", i, "] is ",
                      params.tempos[i], " (expected a value in (0, 100])");
      for (std::size_t j = 0; j < i; ++j)
        detail::require(params.tempos[j] != params.tempos[i], "PhaseMapper::PhaseMapper",
                        "Params::tempos[", i, "] repeats Params::tempos[", j, "] (",
                        params.tempos[i], ")");
    }
    detail::require(std::isfinite(params.tempo_switch) && params.tempo_switch >= 0.0 &&
                        params.tempo_switch < 1.0,
                    "PhaseMapper::PhaseMapper", "Params::tempo_switch is ",
                    params.tempo_switch, " (expected a value in [0, 1))");
    detail::require(std::isfinite(params.nearest_weight) && params.nearest_weight >= 0.0 &&
                        params.nearest_weight <= 1.0,
                    "PhaseMapper::PhaseMapper", "Params::nearest_weight is ",
                    params.nearest_weight, " (expected a value in [0, 1])");
    detail::require(params.nearest_count >= 1 && params.nearest_count <= 10000,
                    "PhaseMapper::PhaseMapper", "Params::nearest_count is ",
                    params.nearest_count, " (expected 1..10000)");
    detail::require(params.user_offset_prior >= 0.0, "PhaseMapper::PhaseMapper",
                    "Params::user_offset_prior is ", params.user_offset_prior,
                    " (expected a value in [0, inf])");
  }

  /// @brief Learns the template and the transitions.
  /// @param inputs p×Tᵢ user feature sequences, one per demonstration
  /// @param outputs q×Tᵢ responder sequences, matching frame for frame
  /// @throws duet::InvalidArgument for no, mismatched or non-finite sequences
  void fit(std::span<const Matrix> inputs, std::span<const Matrix> outputs) {
    detail::require_sequences(inputs, outputs, "PhaseMapper::fit");
    Template t(params_.templates);
    t.fit(inputs, outputs);
    // Moves 0..max_skip counted along every state path (longer moves count as max_skip).
    const Index k = params_.max_skip;
    Vector counts = Vector::Ones(k + 1);
    for (const std::vector<Index>& path : t.state_paths())
      for (std::size_t i = 1; i < path.size(); ++i)
        counts(std::min(path[i] - path[i - 1], k)) += 1.0;
    Vector moves = counts / counts.sum();
    moves = moves.cwiseMax(params_.transition_floor);
    moves /= moves.sum();
    keep_nearest_frames(t, inputs, outputs);
    template_ = std::move(t);
    moves_ = std::move(moves);
    derive();
  }

  /// @return a fresh state (allocates).
  [[nodiscard]] State initial_state() const {
    const Index n = template_.length();
    const auto v = static_cast<Index>(params_.tempos.size());
    State s{Vector::Zero(n),
            Matrix::Zero(n, v),
            Matrix::Zero(n, v),
            Matrix::Zero(n, v),
            Vector::Zero(n),
            Vector::Zero(n),
            Vector::Ones(input_dimension()),
            Vector::Zero(input_dimension()),
            Vector::Zero(output_dimension()),
            0.0,
            0.0,
            1.0,
            0,
            -1,
            std::vector<Index>(static_cast<std::size_t>(params_.nearest_count), 0),
            Vector::Zero(params_.nearest_count),
            Vector::Zero(output_dimension()),
            Vector::Zero(input_dimension()),
            Vector::Zero(input_dimension()),
            Vector::Zero(input_dimension()),
            Vector::Zero(input_dimension())};
    return s;
  }
  /// @brief Starts a new interaction: the next step starts from the first state, with no
  /// user offset.
  /// @param s the state
  /// @rtsafe
  void reset(State& s) const noexcept {
    s.probability.setZero();
    s.joint.setZero();
    s.tempo = 1.0;
    s.phase = 0.0;
    s.phase_spread = 0.0;
    s.response_spread.setZero();
    s.first = 0;
    s.last = -1;
    s.user_offset.setZero();
    s.user_offset_count.setZero();
  }

  /// @brief One forward-filter step on a fully observed frame.
  ///
  /// A NaN or infinite value counts as unobserved: the step is then the masked step with
  /// those channels hidden.
  /// @param s the state
  /// @param x the user's features (input_dimension() values)
  /// @param y the responder output to write (output_dimension() values)
  /// @rtsafe
  void step(State& s, FrameIn x, FrameOut y) const noexcept {
    s.weight.setOnes();
    if (x.allFinite()) return update(s, x, y);
    step(s, x, s.weight, y);  // all ones: the masked step hides just the non-finite values
  }

  /// @brief One forward-filter step using only the observed channels.
  /// @param s the state
  /// @param x the user's features (input_dimension() values; unobserved ones are ignored,
  ///          NaN included)
  /// @param observed nonzero for each observed channel (input_dimension() values)
  /// @param y the responder output to write (output_dimension() values)
  /// @rtsafe
  void step(State& s, FrameIn x, FrameIn observed, FrameOut y) const noexcept {
    for (Index c = 0; c < s.weight.size(); ++c) {
      const bool seen = observed(c) != 0.0 && std::isfinite(x(c));
      s.weight(c) = seen ? 1.0 : 0.0;
      s.input(c) = seen ? x(c) : 0.0;
    }
    update(s, s.input, y);
  }

  /// @return the user feature count p (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return template_.user_mean().rows(); }
  /// @return the responder output count q (0 before fit).
  [[nodiscard]] Index output_dimension() const noexcept {
    return template_.responder_mean().rows();
  }
  /// @return the number of states N (the template's length; 0 before fit).
  [[nodiscard]] Index states() const noexcept { return template_.length(); }
  /// @return the learned template.
  [[nodiscard]] const Template& learned_template() const noexcept { return template_; }
  /// @return the probability of each move 0..max_skip per frame, as learned.
  [[nodiscard]] const Vector& transitions() const noexcept { return moves_; }
  /// @return the probability of each move 0..K per frame (rows) at each tempo (columns),
  ///         K = max(max_skip, ⌈max tempo · max_skip⌉); at tempo 1 the learned transitions().
  [[nodiscard]] const Matrix& tempo_transitions() const noexcept { return tempo_moves_; }
  /// @return the emission variances after the floor, p×N.
  [[nodiscard]] const Matrix& emission_variance() const noexcept { return variance_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "PhaseMapper";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.templates.iterations, params_.templates.tolerance, params_.templates.resolution,
       params_.max_skip,
       params_.transition_floor, params_.variance_floor, params_.emission_scale, params_.beam,
       params_.tempos, params_.tempo_switch, params_.nearest_weight, params_.nearest_count,
       detail::AnyDouble{params_.user_offset_prior});
    ar.validate([&] { PhaseMapper check(params_); });
    template_.serialize(ar);
    ar(moves_, nearest_user_, nearest_responder_, nearest_begin_);
    ar.check((template_.length() == 0 && moves_.size() == 0) ||
                 (moves_.size() == params_.max_skip + 1 && (moves_.array() >= 0.0).all() &&
                  std::abs(moves_.sum() - 1.0) < 1e-9),
             "PhaseMapper transitions are not ", params_.max_skip + 1,
             " probabilities summing to 1");
    ar.check(template_.length() > 0 || template_.user_mean().rows() == 0,
             "PhaseMapper template is empty");
    ar.check(nearest_frames_agree(), "PhaseMapper nearest-neighbour frames do not match ",
             params_.nearest_weight > 0.0 ? "the template" : "a zero nearest_weight (none kept)");
    if constexpr (Archive::loading) derive();
  }
  /// @endcond

 private:
  // Keeps the training frames grouped by their assigned state, for the nearest-neighbour
  // blend (none when it is off).
  void keep_nearest_frames(const Template& t, std::span<const Matrix> inputs,
                           std::span<const Matrix> outputs) {
    nearest_user_.resize(0, 0);
    nearest_responder_.resize(0, 0);
    nearest_begin_.clear();
    if (params_.nearest_weight == 0.0) return;
    const auto n = static_cast<std::size_t>(t.length());
    nearest_begin_.assign(n + 1, 0);
    for (const std::vector<Index>& path : t.state_paths())
      for (Index state : path) ++nearest_begin_[static_cast<std::size_t>(state) + 1];
    for (std::size_t j = 0; j < n; ++j) nearest_begin_[j + 1] += nearest_begin_[j];
    nearest_user_.resize(inputs[0].rows(), nearest_begin_.back());
    nearest_responder_.resize(outputs[0].rows(), nearest_begin_.back());
    std::vector<Index> next(nearest_begin_.begin(), nearest_begin_.end() - 1);
    for (std::size_t demo = 0; demo < inputs.size(); ++demo) {
      const std::vector<Index>& path = t.state_paths()[demo];
      for (std::size_t f = 0; f < path.size(); ++f) {
        const Index at = next[static_cast<std::size_t>(path[f])]++;
        nearest_user_.col(at) = inputs[demo].col(static_cast<Index>(f));
        nearest_responder_.col(at) = outputs[demo].col(static_cast<Index>(f));
      }
    }
  }

  // The kept training frames fit the settings and the template: none unless the blend is on
  // and fitted; then per-state offsets from 0 to the frame count, never decreasing.
  [[nodiscard]] bool nearest_frames_agree() const {
    const auto frames = nearest_user_.cols();
    if (params_.nearest_weight == 0.0 || template_.length() == 0)
      return frames == 0 && nearest_responder_.size() == 0 && nearest_begin_.empty();
    if (nearest_user_.rows() != template_.user_mean().rows() ||
        nearest_responder_.rows() != template_.responder_mean().rows() ||
        nearest_responder_.cols() != frames ||
        nearest_begin_.size() != static_cast<std::size_t>(template_.length() + 1) ||
        nearest_begin_.front() != 0 || nearest_begin_.back() != frames)
      return false;
    return std::is_sorted(nearest_begin_.begin(), nearest_begin_.end());
  }

  // The blend: (1 − w)·y + w·(the mean responder frame of the nearest training frames among
  // the states holding at least 10⁻³ of the posterior's peak), over the observed channels.
  void blend_nearest(State& s, FrameIn x, Index first, FrameOut y) const noexcept {
    const double observed = s.weight.sum();
    if (nearest_begin_.empty() || !(observed > 0.0)) return;
    const bool every = observed == static_cast<double>(s.weight.size());
    auto post = s.probability.segment(first, s.last - first + 1);
    const double support = 1e-3 * post.maxCoeff();
    const Index k = params_.nearest_count;
    Index count = 0;
    for (Index j = 0; j < post.size(); ++j) {
      if (post(j) < support) continue;
      const auto state = static_cast<std::size_t>(first + j);
      for (Index f = nearest_begin_[state]; f < nearest_begin_[state + 1]; ++f) {
        const auto difference = (nearest_user_.col(f) - x).array();
        const double d = every ? difference.square().sum()
                               : (s.weight.array() * difference.square()).sum();
        count = detail::insert_nearest(f, d, k, count, s.nearest_index.data(),
                                       s.nearest_distance.data());
      }
    }
    if (count == 0) return;
    s.nearest.setZero();
    for (Index i = 0; i < count; ++i)
      s.nearest += nearest_responder_.col(s.nearest_index[static_cast<std::size_t>(i)]);
    const double w = params_.nearest_weight;
    y = (1.0 - w) * y + (w / static_cast<double>(count)) * s.nearest;
  }

  // The emission constants and the responder's second moments, from the template.
  void derive() {
    const Matrix& var = template_.user_variance();
    const Vector floor = params_.variance_floor * var.rowwise().mean();
    variance_ = var;
    for (Index s = 0; s < var.cols(); ++s)
      for (Index c = 0; c < var.rows(); ++c)
        variance_(c, s) = std::max({var(c, s), floor(c), std::numeric_limits<double>::min()});
    inverse_variance_ = variance_.cwiseInverse();
    log_variance_ = variance_.array().log().matrix();
    const Matrix& r = template_.responder_mean();
    second_moment_ = template_.responder_variance() + r.cwiseAbs2();
    log_norm_ = -0.5 * params_.emission_scale * log_variance_.colwise().sum().transpose();
    const Index n = var.cols();
    const double scale = n > 1 ? 1.0 / static_cast<double>(n - 1) : 0.0;
    phase_.resize(n);
    for (Index j = 0; j < n; ++j) phase_(j) = static_cast<double>(j) * scale;
    phase_squared_ = phase_.cwiseAbs2();
    // The moves at each tempo: a learned move of m becomes v·m, split between its two nearest
    // whole moves, then floored and normalised (tempo 1 keeps the learned moves as they are).
    const Index k = params_.max_skip;
    double fastest = 0.0;
    for (double v : params_.tempos) fastest = std::max(fastest, v);
    const auto band = std::max<Index>(k, static_cast<Index>(std::ceil(fastest * static_cast<double>(k))));
    tempo_moves_ = Matrix::Zero(band + 1, static_cast<Index>(params_.tempos.size()));
    tempo_reach_.assign(params_.tempos.size(), k);
    if (moves_.size() != k + 1) return;  // not fitted
    for (std::size_t t = 0; t < params_.tempos.size(); ++t) {
      const double v = params_.tempos[t];
      auto column = tempo_moves_.col(static_cast<Index>(t));
      if (v == 1.0) {
        column.head(k + 1) = moves_;
        continue;
      }
      // This tempo's moves reach ⌈v·max_skip⌉ (at least 1).
      const Index reach = std::max<Index>(1, static_cast<Index>(std::ceil(v * static_cast<double>(k))));
      tempo_reach_[t] = reach;
      for (Index m = 0; m <= k; ++m) {
        const double at = v * static_cast<double>(m);
        const auto low = static_cast<Index>(std::floor(at));
        const double high_share = at - static_cast<double>(low);
        column(low) += (1.0 - high_share) * moves_(m);
        if (high_share > 0.0) column(low + 1) += high_share * moves_(m);
      }
      column.head(reach + 1) = column.head(reach + 1).cwiseMax(params_.transition_floor);
      column /= column.sum();
    }
  }

  // One step on `features` (0 where unobserved; s.weight says which): the filter runs on the
  // features less the user's offset, when it adapts.
  void update(State& s, FrameIn features, FrameOut y) const noexcept {
    if (template_.length() == 0) {  // not fitted
      y.setZero();
      return;
    }
    if (!std::isfinite(params_.user_offset_prior)) return filter(s, features, features, y);
    s.shifted = features - s.user_offset.cwiseProduct(s.weight);
    filter(s, s.shifted, features, y);
  }

  // The forward-filter step on x; `features` (x before the offset) updates the offset.
  void filter(State& s, FrameIn x, FrameIn features, FrameOut y) const noexcept {
    const Index n = template_.length(), k = tempo_moves_.rows() - 1;
    const Index tempos = tempo_moves_.cols();
    Index first = 0, last = std::min(k, n - 1);
    // Predict: the transitions from the last posterior (or from state 0 on the first frame),
    // per tempo.
    if (s.last < s.first) {
      const double share = 1.0 / static_cast<double>(tempos);
      for (Index v = 0; v < tempos; ++v) {
        auto moves = tempo_moves_.col(v);
        auto predicted = s.predicted_joint.col(v);
        predicted.head(last + 1) = moves.head(last + 1);
        if (k >= n) predicted(n - 1) = moves.tail(k - n + 2).sum();
        if (tempos > 1) predicted.head(last + 1) *= share;
      }
    } else {
      first = s.first;
      last = std::min(s.last + k, n - 1);
      const Index from_width = s.last - s.first + 1;
      // The tempo switch: stay with 1 − ε, move to each other tempo with ε/(V − 1).
      const Matrix* source = &s.joint;
      if (tempos > 1 && params_.tempo_switch > 0.0) {
        const double other = params_.tempo_switch / static_cast<double>(tempos - 1);
        const double stay = 1.0 - params_.tempo_switch - other;
        for (Index v = 0; v < tempos; ++v)
          s.mixed.col(v).segment(s.first, from_width) =
              stay * s.joint.col(v).segment(s.first, from_width) +
              other * s.probability.segment(s.first, from_width);
        source = &s.mixed;
      }
      // One pass per move, the largest first (so each state adds its sources in the order of
      // the states they come from); moves past the last state land on it. Each pass is an axpy
      // on Maps of the columns' data, which Eigen vectorises (g++ 12 leaves the plain loop
      // scalar at -O2) and which cost less to form than segments of the columns.
      for (Index v = 0; v < tempos; ++v) {
        const double* moves = tempo_moves_.col(v).data();
        double* predicted = s.predicted_joint.col(v).data();
        const double* from = source->col(v).data();
        for (Index i = first; i <= last; ++i) predicted[i] = 0.0;
        for (Index m = tempo_reach_[static_cast<std::size_t>(v)]; m >= 0; --m) {
          const Index top = std::min(s.last, n - 1 - m);
          const double mv = moves[m];
          if (top >= s.first)
            Eigen::Map<Vector>(predicted + s.first + m, top - s.first + 1) +=
                mv * Eigen::Map<const Vector>(from + s.first, top - s.first + 1);
          for (Index i = std::max(s.first, n - m); i <= s.last; ++i)
            predicted[n - 1] += from[i] * mv;
        }
      }
    }
    if (tempos == 1)
      s.predicted.segment(first, last - first + 1) =
          s.predicted_joint.col(0).segment(first, last - first + 1);
    else
      s.predicted.segment(first, last - first + 1) =
          s.predicted_joint.middleRows(first, last - first + 1).rowwise().sum();
    // Beam: drop the predicted states far below the most likely one, and (even with beam 0)
    // the states at the band's ends with no probability at all.
    const Index width0 = last - first + 1;
    const double top = s.predicted.segment(first, width0).maxCoeff();
    while (first < last && !(s.predicted(first) > params_.beam * top)) ++first;
    while (last > first && !(s.predicted(last) > params_.beam * top)) --last;
    const Index width = last - first + 1;
    // Weigh by the emission over the observed channels.
    auto mean = template_.user_mean().middleCols(first, width).array();
    auto inv = inverse_variance_.middleCols(first, width).array();
    auto logv = log_variance_.middleCols(first, width).array();
    auto w = s.weight.array();
    auto le = s.log_emission.segment(first, width);
    const double observed = s.weight.sum();
    if (observed > 0.0) {
      const double half = -0.5 * params_.emission_scale;
      if (observed == static_cast<double>(s.weight.size())) {  // every channel: no mask
        for (Index j = 0; j < width; ++j)
          le(j) = half * ((mean.col(j) - x.array()).square() * inv.col(j)).sum() +
                  log_norm_(first + j);
      } else {
        for (Index j = 0; j < width; ++j) {
          const auto d = mean.col(j) - x.array();
          le(j) = half * (w * (d.square() * inv.col(j) + logv.col(j))).sum();
        }
      }
      // A weighted squared distance (or its product with the emission scale) that overflows
      // makes le −∞, or NaN on a hidden channel (0·∞), with extreme but finite templates or
      // settings (a model file's): either way the state is ruled out.
      for (Index j = 0; j < width; ++j)
        if (!std::isfinite(le(j))) le(j) = -std::numeric_limits<double>::infinity();
      const double best = le.maxCoeff();
      if (std::isfinite(best)) {
        // e^d below 1e-307 counts as 0: e^d for d < -708.4 is subnormal, and every operation
        // on a subnormal double costs a microcode assist (~100 cycles) on x86.
        le.array() = (le.array() - best).max(-708.0).exp();
        for (Index j = 0; j < width; ++j) le(j) = le(j) < 1e-307 ? 0.0 : le(j);
      } else {
        le.setOnes();
      }
    } else {
      le.setOnes();
    }
    auto post = s.probability.segment(first, width);
    // States outside the beam lose their mass.
    if (s.last >= s.first) {
      s.probability.segment(s.first, s.last - s.first + 1).setZero();
      s.joint.middleRows(s.first, s.last - s.first + 1).setZero();
    }
    post = s.predicted.segment(first, width).cwiseProduct(le);
    double total = post.sum();
    if (!(total > 0.0) || !std::isfinite(total)) {  // emissions rule out every state: ignore them
      le.setOnes();
      post = s.predicted.segment(first, width);
      total = post.sum();
    }
    post /= total;
    // Probabilities below 1e-300 would turn subnormal in the next products: make them 0, and
    // their emission factor too, so the joint P(s, v) below is 0 there at every tempo.
    for (Index j = 0; j < width; ++j)
      if (post(j) < 1e-300) post(j) = le(j) = 0.0;
    if (tempos == 1) {
      s.joint.col(0).segment(first, width) = post;
      s.tempo = params_.tempos[0];
    } else {
      double tempo = 0.0;
      // P(s, v) = predicted(s, v)·le(s)/total (the division last: total may be subnormal).
      for (Index v = 0; v < tempos; ++v) {
        auto joint = s.joint.col(v).segment(first, width);
        joint = s.predicted_joint.col(v).segment(first, width).cwiseProduct(le) / total;
        tempo += params_.tempos[static_cast<std::size_t>(v)] * joint.sum();
      }
      s.tempo = tempo;
    }
    s.first = first;
    s.last = last;
    // Outputs: posterior means and spreads.
    const Matrix& r = template_.responder_mean();
    y.noalias() = r.middleCols(first, width) * post;
    s.response_spread.noalias() = second_moment_.middleCols(first, width) * post;
    s.response_spread.array() =
        (s.response_spread.array() - y.array().square()).max(0.0).sqrt();
    const double mean_phase = post.dot(phase_.segment(first, width));
    const double second = post.dot(phase_squared_.segment(first, width));
    s.phase = mean_phase;
    s.phase_spread = std::sqrt(std::max(second - mean_phase * mean_phase, 0.0));
    if (std::isfinite(params_.user_offset_prior) && observed > 0.0) {
      // The offset: the running mean of the residuals, shrunk by user_offset_prior frames of 0.
      s.expected.noalias() = template_.user_mean().middleCols(first, width) * post;
      for (Index c = 0; c < s.user_offset.size(); ++c) {
        if (s.weight(c) == 0.0 || !std::isfinite(features(c))) continue;
        s.user_offset_count(c) += 1.0;
        s.user_offset(c) += (features(c) - s.expected(c) - s.user_offset(c)) /
                            (s.user_offset_count(c) + params_.user_offset_prior);
      }
    }
    if (params_.nearest_weight > 0.0) blend_nearest(s, x, first, y);
  }

  Params params_{};
  Template template_;
  Vector moves_;
  Matrix variance_, inverse_variance_, log_variance_, second_moment_, tempo_moves_;
  std::vector<Index> tempo_reach_;  // the largest move at each tempo
  Vector log_norm_, phase_, phase_squared_;  // −½·scale·Σ log variance per state; s/(N − 1)
  // The training frames grouped by state (the blend's): state j's are columns
  // nearest_begin_[j] .. nearest_begin_[j + 1] − 1.
  Matrix nearest_user_, nearest_responder_;
  std::vector<Index> nearest_begin_;
};

static_assert(Mapper<PhaseMapper>);

}  // namespace duet
