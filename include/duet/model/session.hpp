#pragma once

/// @file
/// @brief duet::Session: one live stream through a learned interaction model.

#include <duet/core/error.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/filter.hpp>

#include <cmath>
#include <limits>
#include <utility>

namespace duet {

/// @brief How a session's output leaves the responder's start pose (Session::reset(FrameIn)).
///
/// With the model's answers aₜ (t = 0 for the first good frame after the reset), the start
/// pose p and w(t) = exp(−t/τ) for τ = SessionParams::start_frames:
/// @ingroup model
enum class StartBlend {
  /// oₜ = aₜ + w(t)·(p − a₀): the answer shifted by the start's offset from the first
  /// answer, fading; it keeps the model's motion from the first frame on.
  Offset,
  /// oₜ = w(t)·p + (1 − w(t))·aₜ: a cross-fade from the start pose into the answers.
  Fade,
};

/// @brief Settings of a duet::Session; all fields have valid defaults.
/// @ingroup model
struct SessionParams {
  /// Moving mean over this many user frames before projection; 1 = no smoothing (the thesis
  /// used 16, 7.1). At the start of an interaction the mean covers the frames seen so far.
  Index smoothing = 1;
  /// Frame filter run on each finite user frame before the smoothing and the projection
  /// (e.g. duet::MovingMean or duet::OneEuro); empty = none. The session keeps its own copy,
  /// prepared for user_dimension() channels and reset by Session::reset().
  AnyFrameFilter input{};
  /// How the output leaves the responder's start pose given to Session::reset(FrameIn).
  StartBlend start_blend = StartBlend::Offset;
  /// The blend's time constant τ in frames, > 0 (infinity: the offset never fades).
  double start_frames = 100.0;
};

/// @brief What a step did.
/// @ingroup model
enum class StepStatus {
  Ok,            ///< the output is the model's response to this frame
  InvalidFrame,  ///< the user frame held NaN or Inf: the output is the last good output
  WrongSize,     ///< a frame had the wrong size: the output was not touched
};

/// @brief The result of Session::step.
/// @ingroup model
struct StepResult {
  StepStatus status = StepStatus::Ok;  ///< what happened
  /// Where in the interaction the user is, 0 = start, 1 = end, for a mapper that tracks it
  /// (duet::PhaseMapper; its posterior mean after this step); NaN for the others.
  double phase = std::numeric_limits<double>::quiet_NaN();
  /// The phase estimate's standard deviation (NaN without a phase).
  double phase_spread = std::numeric_limits<double>::quiet_NaN();
  /// @return whether the output is a response to this frame.
  [[nodiscard]] bool ok() const noexcept { return status == StepStatus::Ok; }
};

/// @brief Whether a model's step also takes a mask of observed user channels: its
/// `takes_masks` is true (InteractionModel::takes_masks: the duet::Identity user reducer and
/// duet::PhaseMapper), and then Session<Model> has the masked step. False for a type without
/// the member.
/// @ingroup model
template <class Model>
inline constexpr bool takes_masks_v = requires { requires Model::takes_masks; };

/// @brief One live interaction with a learned model: user frames in, responder frames out.
///
/// A session holds everything that changes from frame to frame (the smoothing buffer, the
/// mapper's window or reservoir, the expander's search cache, the filters' state, scratch
/// vectors); the model stays `const`, so one model serves many sessions, one per user or
/// thread. The model must outlive its sessions.
///
/// @par Filters
/// Each step runs: the input filter (SessionParams::input) on the finite user frame, then the
/// moving mean of SessionParams::smoothing, the projection, the mapper, the expander, and
/// last the model's output filter (duet::InteractionModel::output_filter(), copied into the
/// session, e.g. duet::JointLimits) on the response. The held output is the filtered one.
/// Before any good frame the held output is the rest pose passed once through a fresh copy
/// of the output filter (so a JointLimits output filter bounds it too). reset() resets both
/// filters.
///
/// @par Real-time safety
/// After construction, step() and reset() allocate nothing, lock nothing and throw nothing.
/// A user frame with NaN or Inf is not used: step() reports StepStatus::InvalidFrame and
/// writes the last good output again (before any good frame: the responder's first
/// recorded frame, through the output filter). checked_step() is the same step with size
/// checks that throw, for development.
///
/// @tparam Model a learned duet::InteractionModel
/// @ingroup model
template <class Model>
class Session {
 public:
  /// @brief Starts a session on a learned model.
  /// @param model the model; must outlive the session
  /// @param params the session's settings
  /// @throws duet::InvalidArgument if the model has not learned or the settings are bad,
  ///         or duet::Error from a filter's prepare() (an input filter that does not fit
  ///         user_dimension() channels, an output filter that does not fit
  ///         responder_dimension())
  explicit Session(const Model& model, const SessionParams& params = {})
      : model_(&model), params_(params) {
    detail::require(model.learned(), "Session::Session",
                    "the model has not learned (call learn first)");
    detail::require(params.smoothing >= 1, "Session::Session", "SessionParams::smoothing is ",
                    params.smoothing, " (expected at least 1 frame)");
    detail::require(params.start_frames > 0.0, "Session::Session",
                    "SessionParams::start_frames is ", params.start_frames,
                    " (expected a value > 0, or infinity)");
    stream_ = model.stream_state();
    history_ = Matrix::Zero(model.user_dimension(), params.smoothing);
    smoothed_ = Vector::Zero(model.user_dimension());
    filtered_ = Vector::Zero(model.user_dimension());
    held_ = Vector::Zero(model.user_dimension());
    mask_ = Vector::Zero(model.user_dimension());
    start_ = Vector::Zero(model.responder_dimension());
    offset_ = Vector::Zero(model.responder_dimension());
    input_ = params.input;
    input_.prepare(model.user_dimension());
    input_.reset();
    output_ = model.output_filter();
    output_.prepare(model.responder_dimension());
    output_.reset();
    // The held output before any good frame: the rest pose through a fresh copy of the
    // output filter, so the live filter's state starts clean.
    rest_ = model.rest_pose();
    AnyFrameFilter fresh = output_;
    fresh.apply(rest_);
    last_ = rest_;
  }

  /// @brief Answers one user frame with one responder frame.
  /// @param user the user's frame (user_dimension() values)
  /// @param responder the responder frame to write (responder_dimension() values)
  /// @return Ok, InvalidFrame (NaN/Inf in `user`: last good output written) or WrongSize
  ///         (`responder` untouched)
  /// @rtsafe
  StepResult step(FrameIn user, FrameOut responder) noexcept {
    if (user.size() != smoothed_.size() || responder.size() != last_.size())
      return {StepStatus::WrongSize};
    if (!user.allFinite()) {
      responder = last_;
      return {StepStatus::InvalidFrame};
    }
    if constexpr (takes_masks_v<Model>) held_ = user;  // for masked steps
    if (input_.empty()) return advance(user, responder);
    filtered_ = user;
    input_.apply(filtered_);
    if (!filtered_.allFinite()) {
      responder = last_;
      return {StepStatus::InvalidFrame};
    }
    return advance(filtered_, responder);
  }

  /// @brief Answers one partly observed user frame (occluded or low-confidence joints, e.g.
  /// from duet::KinectSelection's mask).
  ///
  /// A channel is observed where `observed` is nonzero and the value is finite; unobserved
  /// values may be anything, NaN included. The input filter and the smoothing see each
  /// unobserved channel at its last observed value (0 before the first); the mapper uses only
  /// the observed channels, and with none observed the phase moves by its transitions alone.
  /// Available when the model takes masks (duet::takes_masks_v: the duet::Identity user
  /// reducer and duet::PhaseMapper).
  /// @param user the user's frame (user_dimension() values)
  /// @param observed nonzero for each observed channel (user_dimension() values)
  /// @param responder the responder frame to write (responder_dimension() values)
  /// @return Ok, InvalidFrame (the input filter produced NaN or Inf: last good output
  ///         written) or WrongSize (`responder` untouched)
  /// @rtsafe
  template <class M = Model>
    requires(takes_masks_v<M>)
  StepResult step(FrameIn user, FrameIn observed, FrameOut responder) noexcept {
    if (user.size() != smoothed_.size() || observed.size() != smoothed_.size() ||
        responder.size() != last_.size())
      return {StepStatus::WrongSize};
    for (Index c = 0; c < held_.size(); ++c) {
      const bool seen = observed(c) != 0.0 && std::isfinite(user(c));
      if (seen) held_(c) = user(c);
      mask_(c) = seen ? 1.0 : 0.0;
    }
    filtered_ = held_;
    if (!input_.empty()) input_.apply(filtered_);
    if (!filtered_.allFinite()) {
      responder = last_;
      return {StepStatus::InvalidFrame};
    }
    smooth(filtered_);
    model_->step(stream_, smoothed_, mask_, responder);
    return finish(responder);
  }

  /// @brief step() with size checks that throw, for development and tests.
  /// @param user the user's frame
  /// @param responder the responder frame to write
  /// @return as step()
  /// @throws duet::InvalidArgument naming the frame whose size is wrong
  StepResult checked_step(FrameIn user, FrameOut responder) {
    detail::require(user.size() == smoothed_.size(), "Session::step", "user frame has ",
                    user.size(), " values (expected ", smoothed_.size(), ")");
    detail::require(responder.size() == last_.size(), "Session::step", "responder frame has ",
                    responder.size(), " values (expected ", last_.size(), ")");
    return step(user, responder);
  }

  /// @brief Starts a new interaction: empties the smoothing buffer, the window and the
  /// search cache, resets the input and output filters, and sets the held output back to the
  /// (filtered) rest pose.
  /// @rtsafe
  void reset() noexcept {
    model_->reset(stream_);
    seen_ = 0;
    next_ = 0;
    steps_ = 0;
    has_start_ = false;
    held_.setZero();
    input_.reset();
    output_.reset();
    last_ = rest_;
  }

  /// @brief Starts a new interaction from the responder's own current pose (a robot knows
  /// its own): as reset(), then the held output is `start_pose` and the outputs leave it by
  /// SessionParams::start_blend over SessionParams::start_frames (see duet::StartBlend). The
  /// blend acts on the model's answer before the output filter.
  /// @param start_pose the responder's pose now (responder_dimension() finite values)
  /// @return false, after a plain reset(), if the pose has the wrong size or holds NaN or Inf
  /// @rtsafe
  bool reset(FrameIn start_pose) noexcept {
    reset();
    if (start_pose.size() != start_.size() || !start_pose.allFinite()) return false;
    start_ = start_pose;
    last_ = start_pose;
    has_start_ = true;
    return true;
  }

  /// @return the user's low-dimensional point of the last good step.
  [[nodiscard]] const Vector& user_point() const noexcept { return stream_.user_point; }
  /// @return the responder's low-dimensional point of the last good step.
  [[nodiscard]] const Vector& responder_point() const noexcept {
    return stream_.responder_point;
  }
  /// @return the stream's state: the mapper's (e.g. duet::PhaseMapper::State with the phase
  ///         and the response's per-channel spread), the expander's, the last points.
  [[nodiscard]] const typename Model::StreamState& stream() const noexcept { return stream_; }
  /// @return the last good output frame (the filtered rest pose before the first).
  [[nodiscard]] const Vector& last_output() const noexcept { return last_; }
  /// @return the model.
  [[nodiscard]] const Model& model() const noexcept { return *model_; }
  /// @return the settings.
  [[nodiscard]] const SessionParams& params() const noexcept { return params_; }

 private:
  // Smoothing, the model's step and the output filter, on a finite (input-filtered) frame.
  StepResult advance(FrameIn user, FrameOut responder) noexcept {
    smooth(user);
    model_->step(stream_, smoothed_, responder);
    return finish(responder);
  }

  // The moving mean of SessionParams::smoothing into smoothed_.
  void smooth(FrameIn user) noexcept {
    const Index n = history_.cols();
    if (n == 1) {
      smoothed_ = user;
    } else {
      history_.col(next_) = user;
      next_ = next_ + 1 == n ? 0 : next_ + 1;
      if (seen_ < n) ++seen_;
      smoothed_.noalias() = history_.leftCols(seen_).rowwise().sum();
      smoothed_ /= static_cast<Scalar>(seen_);
    }
  }

  // The start blend, the output filter, the held output and the phase, after a model step.
  StepResult finish(FrameOut responder) noexcept {
    if (has_start_) {
      const double w = std::exp(-static_cast<double>(steps_) / params_.start_frames);
      if (params_.start_blend == StartBlend::Offset) {
        if (steps_ == 0) offset_ = start_ - responder;
        responder += w * offset_;
      } else {
        responder = w * start_ + (1.0 - w) * responder;
      }
    }
    ++steps_;
    output_.apply(responder);
    last_ = responder;
    StepResult result{StepStatus::Ok};
    if constexpr (requires { stream_.mapper.phase; stream_.mapper.phase_spread; }) {
      result.phase = stream_.mapper.phase;
      result.phase_spread = stream_.mapper.phase_spread;
    }
    return result;
  }

  const Model* model_;
  SessionParams params_;
  typename Model::StreamState stream_;
  AnyFrameFilter input_, output_;
  Matrix history_;
  Vector smoothed_, filtered_, rest_, last_, held_, mask_, start_, offset_;
  Index seen_ = 0, next_ = 0, steps_ = 0;
  bool has_start_ = false;
};

}  // namespace duet
