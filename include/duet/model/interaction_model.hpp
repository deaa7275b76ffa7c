#pragma once

/// @file
/// @brief duet::InteractionModel: learns how a responder answers a user, and answers live.

#include <duet/core/concepts.hpp>
#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/expand/neighbor_projector.hpp>
#include <duet/filter/filter.hpp>
#include <duet/model/evaluation.hpp>
#include <duet/model/session.hpp>
#include <duet/reduce/identity.hpp>

#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace duet {

namespace detail {
/// Stands in for a projector or its state when the reducer projects by itself.
struct NoProjector {};

template <class R>
using ProjectorFor = std::conditional_t<OutOfSampleReducer<R>, NoProjector, NeighborProjector>;
template <class R>
using ProjectorStateFor =
    std::conditional_t<OutOfSampleReducer<R>, NoProjector, NeighborProjector::State>;

/// Splits the columns of `all` into consecutive blocks of the demonstrations' frame counts.
inline std::vector<Matrix> split(const Matrix& all, std::span<const Demonstration> demos) {
  std::vector<Matrix> parts;
  parts.reserve(demos.size());
  Index at = 0;
  for (const Demonstration& d : demos) {
    parts.emplace_back(all.middleCols(at, d.user.size()));
    at += d.user.size();
  }
  return parts;
}

/// Stacks one person's frames of all demonstrations side by side.
inline Matrix stack_frames(std::span<const Demonstration> demos, bool responder) {
  Index total = 0;
  for (const Demonstration& d : demos) total += d.user.size();
  const Recording& first = responder ? demos[0].responder : demos[0].user;
  Matrix all(first.dimension(), total);
  Index at = 0;
  for (const Demonstration& d : demos) {
    const Recording& r = responder ? d.responder : d.user;
    all.middleCols(at, r.size()) = r.frames;
    at += r.size();
  }
  return all;
}
}  // namespace detail

/// @brief The filters duet::InteractionModel::learn applies; every field empty = none.
///
/// Each field holds any filter of its kind, or a chain made with `|`:
/// `ModelFilters{.responder = Sadness{} | Denoise{}, .output = JointLimits{}}`.
/// @ingroup model
struct ModelFilters {
  /// Trajectory filter applied to every demonstration's responder recording before anything
  /// is fitted, so the reducers, the mapper, the expander and the rest pose all learn the
  /// filtered behaviour. It must keep each recording's frame count and channel count.
  AnyTrajectoryFilter responder{};
  /// Posture filter applied to the responder's low-dimensional embedding (all demonstrations
  /// side by side, d×T) before the mapper is fitted; e.g. duet::Exaggeration. The expander is
  /// fitted on the unfiltered embedding, so responses to filtered points extrapolate from the
  /// recorded postures (thesis 5.1.4). It must keep the embedding's size.
  AnyPostureFilter posture{};
  /// Frame filter stored in the model and copied into every duet::Session, which runs it on
  /// every response (e.g. duet::JointLimits, duet::OneEuro). learn() checks that it accepts
  /// the responder's channel count.
  AnyFrameFilter output{};
};

/// @brief A two-person interaction model: two posture spaces, a mapper between them, and an
/// expander back to the responder's frames.
///
/// `learn` fits ReducerA on the user's frames and ReducerB on the responder's, fits the
/// mapper from the user's low-dimensional trajectory to the responder's (one sequence per
/// demonstration), and fits the expander from the responder's posture space back to the
/// responder's frames. Live (duet::Session), each user frame is projected into the user's
/// posture space (by the reducer's own map when it is a duet::OutOfSampleReducer, otherwise by
/// a duet::NeighborProjector over the training frames, thesis 4.5), mapped, and expanded.
///
/// After learning the model is immutable: everything per stream lives in a Session, so one
/// model can serve several users or threads at once.
///
/// Filters (duet::ModelFilters, see @ref page_filters) shape what is learned: a trajectory
/// filter on the responder's recordings, a posture filter on the responder's embedding
/// before the mapper learns it, and an output frame filter every session runs on its
/// responses.
///
/// @tparam ReducerA the user's duet::Reducer
/// @tparam MapperT the duet::Mapper from the user's to the responder's posture space
/// @tparam ExpanderT the responder's duet::Expander
/// @tparam ReducerB the responder's duet::Reducer (ReducerA by default)
/// @ingroup model
template <Reducer ReducerA, Mapper MapperT, Expander ExpanderT, Reducer ReducerB = ReducerA>
class InteractionModel {
 public:
  /// @brief Per-stream state used by Session; make it with stream_state().
  struct StreamState {
    detail::ProjectorStateFor<ReducerA> user_projection;  ///< projector search state, if any
    typename MapperT::State mapper;                       ///< the mapper's window or memory
    typename ExpanderT::State expander;                   ///< the expander's search state
    Vector user_point;                                    ///< the user's last point
    Vector responder_point;                               ///< the responder's last point
  };

  /// @brief The session type of this model.
  using SessionType = Session<InteractionModel>;

  InteractionModel() = default;

  /// @brief Composes a model from configured components; one reducer serves both people.
  /// @param reducer the reducer, copied for the user and for the responder
  /// @param mapper the mapper
  /// @param expander the expander
  InteractionModel(ReducerA reducer, MapperT mapper, ExpanderT expander)
    requires std::same_as<ReducerA, ReducerB>
      : user_reducer_(reducer), responder_reducer_(std::move(reducer)),
        mapper_(std::move(mapper)), expander_(std::move(expander)) {}

  /// @brief Composes a model with a reducer for each person.
  /// @param user_reducer the user's reducer
  /// @param mapper the mapper
  /// @param expander the expander
  /// @param responder_reducer the responder's reducer
  InteractionModel(ReducerA user_reducer, MapperT mapper, ExpanderT expander,
                   ReducerB responder_reducer)
      : user_reducer_(std::move(user_reducer)),
        responder_reducer_(std::move(responder_reducer)), mapper_(std::move(mapper)),
        expander_(std::move(expander)) {}

  /// @brief Learns from one demonstration.
  /// @param demo the demonstration
  /// @throws duet::Error as learn(std::span<const Demonstration>, const ModelFilters&)
  void learn(const Demonstration& demo) { learn(demo, ModelFilters{}); }

  /// @brief Learns from one demonstration through filters.
  /// @param demo the demonstration
  /// @param filters the responder, posture and output filters
  /// @throws duet::Error as learn(std::span<const Demonstration>, const ModelFilters&)
  void learn(const Demonstration& demo, const ModelFilters& filters) {
    learn(std::span<const Demonstration>(&demo, 1), filters);
  }

  /// @brief Learns from several demonstrations of the same interaction, without filters.
  /// @param demos the demonstrations
  /// @throws duet::Error as learn(std::span<const Demonstration>, const ModelFilters&)
  void learn(std::span<const Demonstration> demos) { learn(demos, ModelFilters{}); }

  /// @brief Learns from several demonstrations of the same interaction, through filters.
  ///
  /// Both reducers learn from all demonstrations' frames together; the mapper sees each
  /// demonstration as its own sequence, so windows never cross from one into the next. On
  /// failure the model is left as it was.
  ///
  /// The filters act in this order: `filters.responder` on each demonstration's responder
  /// recording (everything below sees only the filtered recordings: both reducers' inputs
  /// pair the user with the filtered responder, the expander's frames and the rest pose are
  /// the filtered ones); then `filters.posture` on the responder's embedding, which only the
  /// mapper learns (the expander keeps the unfiltered embedding, so the mapper's filtered
  /// points are expanded by extrapolation, thesis 5.1.4); `filters.output` is checked against
  /// the responder's channel count and kept for every duet::Session (output_filter()).
  /// @param demos the demonstrations (same channel counts; each with as many user as
  ///        responder frames)
  /// @param filters the responder, posture and output filters (empty ones do nothing)
  /// @throws duet::InvalidArgument for empty, mismatched or non-finite demonstrations, a
  ///         responder filter that changes a recording's frame or channel count or returns
  ///         NaN or Inf, a posture filter that changes the embedding's size, or a
  ///         component's own limits (a window longer than a demonstration, k too large);
  ///         duet::Error from a filter itself (e.g. an output filter whose prepare() rejects
  ///         the responder's channel count)
  /// @par Complexity
  /// The sum of the components' fits on T = all frames, plus the filters'.
  void learn(std::span<const Demonstration> demos, const ModelFilters& filters) {
    validate(demos);
    std::vector<Demonstration> filtered;
    if (!filters.responder.empty()) {
      filtered.reserve(demos.size());
      for (std::size_t i = 0; i < demos.size(); ++i) {
        Recording r = filters.responder.apply(demos[i].responder);
        detail::require(r.size() == demos[i].responder.size() &&
                            r.dimension() == demos[i].responder.dimension(),
                        "InteractionModel::learn", "the responder filter turned demonstration ",
                        i, "'s ", demos[i].responder.dimension(), "×",
                        demos[i].responder.size(), " responder frames into ", r.dimension(),
                        "×", r.size(), " (expected the same channel and frame counts)");
        filtered.push_back(Demonstration{demos[i].user, std::move(r)});
      }
      validate(filtered, "InteractionModel::learn (after the responder filter)");
      demos = filtered;
    }
    const Matrix user_frames = detail::stack_frames(demos, false);
    const Matrix responder_frames = detail::stack_frames(demos, true);
    ReducerA user = user_reducer_;
    ReducerB responder = responder_reducer_;
    user.fit(user_frames);
    responder.fit(responder_frames);
    const std::vector<Matrix> user_points = detail::split(user.embedding(), demos);
    std::vector<Matrix> responder_points;
    if (filters.posture.empty()) {
      responder_points = detail::split(responder.embedding(), demos);
    } else {
      const Matrix points = filters.posture.apply(responder.embedding());
      detail::require(points.rows() == responder.embedding().rows() &&
                          points.cols() == responder.embedding().cols(),
                      "InteractionModel::learn", "the posture filter turned the ",
                      responder.embedding().rows(), "×", responder.embedding().cols(),
                      " responder embedding into ", points.rows(), "×", points.cols(),
                      " points (expected the same size)");
      detail::require(points.allFinite(), "InteractionModel::learn",
                      "the posture filter returned NaN or Inf (expected finite points)");
      responder_points = detail::split(points, demos);
    }
    AnyFrameFilter output = filters.output;
    output.prepare(responder_frames.rows());
    output.reset();
    MapperT mapper = mapper_;
    mapper.fit(user_points, responder_points);
    detail::require(mapper.input_dimension() == user.dimension() &&
                        mapper.output_dimension() == responder.dimension(),
                    "InteractionModel::learn", "the mapper maps ", mapper.input_dimension(),
                    " to ", mapper.output_dimension(), " dimensions (expected ",
                    user.dimension(), " to ", responder.dimension(), ")");
    ExpanderT expander = expander_;
    expander.fit(responder.embedding(), responder_frames);
    detail::ProjectorFor<ReducerA> user_projector = user_projector_;
    detail::ProjectorFor<ReducerB> responder_projector = responder_projector_;
    if constexpr (!OutOfSampleReducer<ReducerA>) user_projector.fit(user_frames, user.embedding());
    if constexpr (!OutOfSampleReducer<ReducerB>)
      responder_projector.fit(responder_frames, responder.embedding());
    // Everything succeeded: commit.
    user_reducer_ = std::move(user);
    responder_reducer_ = std::move(responder);
    mapper_ = std::move(mapper);
    expander_ = std::move(expander);
    user_projector_ = std::move(user_projector);
    responder_projector_ = std::move(responder_projector);
    output_filter_ = std::move(output);
    const Recording& first = demos[0].responder;
    rest_pose_ = first.frames.col(0);
    responder_template_ = Recording{Matrix(), first.frame_period, first.channels, first.layout};
    learned_ = true;
  }

  /// @brief Starts a live session.
  /// @param params the session's settings
  /// @return a session; the model must outlive it
  /// @throws duet::InvalidArgument if the model has not learned
  [[nodiscard]] SessionType session(const SessionParams& params = {}) const {
    return SessionType(*this, params);
  }

  /// @brief Replays a whole user recording offline through a fresh session.
  ///
  /// Frames with NaN or Inf are treated as the session treats them: the previous output is
  /// repeated.
  /// @param user the user's frames (user_dimension() channels)
  /// @param params the session's settings
  /// @return the responder's frames, with the user's frame period and the responder's
  ///         channel names
  /// @throws duet::InvalidArgument if the recording does not fit the model
  [[nodiscard]] Recording respond(const Recording& user, const SessionParams& params = {}) const {
    return replay(user, params).second;
  }

  /// @brief Replays a demonstration's user and compares the response with its responder.
  /// @param demo the demonstration; need not be one the model learned from
  /// @param params the session's settings (e.g. smoothing)
  /// @return the posture-space error heuristic (thesis table 7.1) and joint-space errors
  /// @throws duet::InvalidArgument if the demonstration does not fit the model
  [[nodiscard]] Evaluation evaluate(const Demonstration& demo,
                                    const SessionParams& params = {}) const {
    validate(std::span<const Demonstration>(&demo, 1), "InteractionModel::evaluate");
    detail::require(demo.responder.dimension() == responder_dimension(),
                    "InteractionModel::evaluate", "responder recording has ",
                    demo.responder.dimension(), " channels (expected ", responder_dimension(),
                    ")");
    auto [points, predicted] = replay(demo.user, params);
    Matrix recorded(responder_reducer_.dimension(), demo.responder.size());
    detail::ProjectorStateFor<ReducerB> state{};
    if constexpr (!OutOfSampleReducer<ReducerB>) state = responder_projector_.initial_state();
    for (Index t = 0; t < demo.responder.size(); ++t) {
      if constexpr (OutOfSampleReducer<ReducerB>)
        responder_reducer_.project(demo.responder.frames.col(t), recorded.col(t));
      else
        responder_projector_.project(state, demo.responder.frames.col(t), recorded.col(t));
    }
    return compare(std::move(points), std::move(recorded), std::move(predicted), demo.responder);
  }

  /// @brief Makes the per-stream state a Session needs (allocates).
  /// @return the state
  [[nodiscard]] StreamState stream_state() const {
    StreamState s{{}, mapper_.initial_state(), expander_.initial_state(),
                  Vector::Zero(user_reducer_.dimension()),
                  Vector::Zero(responder_reducer_.dimension())};
    if constexpr (!OutOfSampleReducer<ReducerA>) s.user_projection = user_projector_.initial_state();
    return s;
  }

  /// @brief Starts a new interaction in a stream's state.
  /// @param s the state
  /// @rtsafe
  void reset(StreamState& s) const noexcept {
    if constexpr (!OutOfSampleReducer<ReducerA>) user_projector_.reset(s.user_projection);
    mapper_.reset(s.mapper);
    expander_.reset(s.expander);
  }

  /// @brief The bare live step: project, map, expand. Session adds smoothing and checks.
  /// @param s the stream's state
  /// @param user a finite user frame of user_dimension() values
  /// @param responder the responder frame to write
  /// @rtsafe
  void step(StreamState& s, FrameIn user, FrameOut responder) const noexcept {
    if constexpr (OutOfSampleReducer<ReducerA>)
      user_reducer_.project(user, s.user_point);
    else
      user_projector_.project(s.user_projection, user, s.user_point);
    mapper_.step(s.mapper, s.user_point, s.responder_point);
    expander_.expand(s.expander, s.responder_point, responder);
  }

  /// @brief Whether step() also takes a mask of observed user channels: the user's reducer
  /// is duet::Identity (so the mapper's inputs are the user's channels) and the mapper has a
  /// masked step (duet::PhaseMapper).
  static constexpr bool takes_masks =
      std::same_as<ReducerA, Identity> &&
      requires(const MapperT& m, typename MapperT::State& st, FrameIn x, FrameOut y) {
        m.step(st, x, x, y);
      };

  /// @brief The bare live step on a partly observed frame: the mapper uses only the user
  /// channels whose `observed` entry is nonzero.
  /// @param s the stream's state
  /// @param user a user frame of user_dimension() values (unobserved channels are ignored)
  /// @param observed nonzero for each observed channel (user_dimension() values)
  /// @param responder the responder frame to write
  /// @rtsafe
  template <class M = MapperT>
    requires(takes_masks)
  void step(StreamState& s, FrameIn user, FrameIn observed, FrameOut responder) const noexcept {
    s.user_point = user;
    mapper_.step(s.mapper, s.user_point, observed, s.responder_point);
    expander_.expand(s.expander, s.responder_point, responder);
  }

  /// @return whether learn() has succeeded.
  [[nodiscard]] bool learned() const noexcept { return learned_; }
  /// @return the user's channel count D (0 before learning).
  [[nodiscard]] Index user_dimension() const noexcept { return user_reducer_.input_dimension(); }
  /// @return the responder's channel count (0 before learning).
  [[nodiscard]] Index responder_dimension() const noexcept {
    return expander_.output_dimension();
  }
  /// @return the responder's first recorded frame (after the responder filter), the output
  ///         before any good user frame (a duet::Session passes it through its output filter).
  [[nodiscard]] const Vector& rest_pose() const noexcept { return rest_pose_; }
  /// @return the frame filter every duet::Session runs on its responses (ModelFilters::output;
  ///         empty: none).
  [[nodiscard]] const AnyFrameFilter& output_filter() const noexcept { return output_filter_; }
  /// @return the user's reducer.
  [[nodiscard]] const ReducerA& user_reducer() const noexcept { return user_reducer_; }
  /// @return the responder's reducer.
  [[nodiscard]] const ReducerB& responder_reducer() const noexcept { return responder_reducer_; }
  /// @return the mapper.
  [[nodiscard]] const MapperT& mapper() const noexcept { return mapper_; }
  /// @return the expander.
  [[nodiscard]] const ExpanderT& expander() const noexcept { return expander_; }

  /// @cond internal
  // Model files (@ref page_model_files): every component, the projectors, the rest pose, the
  // output filter's settings and the responder's channel names; reading checks that the
  // components' dimensions chain up, so a loaded model never indexes out of range.
  static std::string serial_signature() {
    return "InteractionModel<" + detail::signature<ReducerA>() + "," +
           detail::signature<MapperT>() + "," + detail::signature<ExpanderT>() + "," +
           detail::signature<ReducerB>() + ">";
  }
  template <class Archive>
  void serialize(Archive& ar) {
    ar(learned_, user_reducer_, responder_reducer_, mapper_, expander_);
    if constexpr (!OutOfSampleReducer<ReducerA>) ar(user_projector_);
    if constexpr (!OutOfSampleReducer<ReducerB>) ar(responder_projector_);
    ar(rest_pose_, output_filter_, responder_template_.frame_period,
       responder_template_.channels, detail::enumeration(responder_template_.layout, 2));
    if constexpr (Archive::loading) {
      responder_template_.frames = Matrix();
      if (!learned_) return;
      const Index du = user_reducer_.input_dimension(), pu = user_reducer_.dimension();
      const Index dr = responder_dimension(), pr = responder_reducer_.dimension();
      ar.check(du > 0 && pu > 0 && pr > 0 && dr > 0 && mapper_.input_dimension() == pu &&
                   mapper_.output_dimension() == pr && expander_.input_dimension() == pr &&
                   rest_pose_.size() == dr && responder_reducer_.input_dimension() == dr,
               "InteractionModel's parts do not chain up (user ", du, " channels to ", pu,
               " dimensions, mapper ", mapper_.input_dimension(), " to ",
               mapper_.output_dimension(), ", expander ", expander_.input_dimension(), " to ",
               expander_.output_dimension(), ", responder reducer ",
               responder_reducer_.input_dimension(), " to ", pr, ", rest pose ",
               rest_pose_.size(), ")");
      if constexpr (!OutOfSampleReducer<ReducerA>)
        ar.check(user_projector_.input_dimension() == du && user_projector_.dimension() == pu,
                 "InteractionModel's user projector maps ", user_projector_.input_dimension(),
                 " to ", user_projector_.dimension(), " (expected ", du, " to ", pu, ")");
      if constexpr (!OutOfSampleReducer<ReducerB>)
        ar.check(responder_projector_.input_dimension() == dr &&
                     responder_projector_.dimension() == pr,
                 "InteractionModel's responder projector maps ",
                 responder_projector_.input_dimension(), " to ",
                 responder_projector_.dimension(), " (expected ", dr, " to ", pr, ")");
      ar.check(responder_template_.frame_period > 0.0 &&
                   (responder_template_.channels.empty() ||
                    static_cast<Index>(responder_template_.channels.size()) == dr) &&
                   (responder_template_.layout != ChannelLayout::XyzTriples || dr % 3 == 0),
               "InteractionModel's responder has frame period ",
               responder_template_.frame_period, " s, ", responder_template_.channels.size(),
               " channel names and ", dr, " channels (expected a positive period and one name "
               "per channel or none)");
      ar.validate([&] {
        output_filter_.prepare(dr);
        output_filter_.reset();
      });
    }
  }
  /// @endcond

 private:
  std::pair<Matrix, Recording> replay(const Recording& user, const SessionParams& params) const {
    detail::require(learned_, "InteractionModel::respond",
                    "the model has not learned (call learn first)");
    detail::require(user.size() > 0, "InteractionModel::respond",
                    "user recording is empty (expected at least one frame)");
    detail::require(user.dimension() == user_dimension(), "InteractionModel::respond",
                    "user recording has ", user.dimension(), " channels (expected ",
                    user_dimension(), ")");
    SessionType live(*this, params);
    Matrix points(responder_reducer_.dimension(), user.size());
    Recording out = responder_template_;
    out.frame_period = user.frame_period;
    out.frames.resize(responder_dimension(), user.size());
    for (Index t = 0; t < user.size(); ++t) {
      live.step(user.frames.col(t), out.frames.col(t));
      points.col(t) = live.responder_point();
    }
    return {std::move(points), std::move(out)};
  }

  ReducerA user_reducer_{};
  ReducerB responder_reducer_{};
  MapperT mapper_{};
  ExpanderT expander_{};
  [[no_unique_address]] detail::ProjectorFor<ReducerA> user_projector_{};
  [[no_unique_address]] detail::ProjectorFor<ReducerB> responder_projector_{};
  Vector rest_pose_;
  AnyFrameFilter output_filter_;
  Recording responder_template_;
  bool learned_ = false;
};

}  // namespace duet
