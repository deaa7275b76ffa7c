#pragma once

/// @file
/// @brief The three kinds of filter (frame, trajectory, posture), their composition with `|`,
/// type-erased holders, and the rules every joint-space filter keeps (limits, exclusions).

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/robot/joint_map.hpp>

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace duet {

/// @defgroup filters Filters
/// @brief Frame filters (causal, real-time safe, run inside duet::Session::step), trajectory
/// filters (offline, over a whole recording) and posture filters (over a low-dimensional
/// trajectory), composed with `|`; and the other transformations of recordings and frames,
/// offline and live (the body frame).

namespace detail {
template <class T>
struct nothrow_member : std::false_type {};
template <class C, class R, class... A>
struct nothrow_member<R (C::*)(A...) noexcept> : std::true_type {};
}  // namespace detail

/// @brief A causal, stateful, real-time-safe filter of one frame at a time.
///
/// `prepare(dim)` sizes the state for frames of `dim` values (may allocate and throw);
/// `reset()` starts a new take; `apply(x)` filters one frame in place and neither allocates
/// nor throws. Copying a frame filter copies its state.
/// @ingroup filters
template <class F>
concept FrameFilter = std::copyable<F> && requires(F& f, Index dim, FrameOut x) {
  f.prepare(dim);
  { f.reset() } noexcept;
  f.apply(x);
  // apply itself must be noexcept (the call expression above also copies the Eigen::Ref,
  // which may throw, so the check is on the member's type).
  requires detail::nothrow_member<decltype(&F::apply)>::value;
};

/// @brief An offline filter of a whole joint-space recording: `apply(r)` returns the
/// filtered recording (same channels, same frame count, same frame period).
/// @ingroup filters
template <class F>
concept TrajectoryFilter = std::copyable<F> && requires(const F& f, const Recording& r) {
  { f.apply(r) } -> std::same_as<Recording>;
};

/// @brief An offline filter of a low-dimensional trajectory (d×T points, one column per
/// frame): `apply(points)` returns the filtered points, same size.
/// @ingroup filters
template <class F>
concept PostureFilter = std::copyable<F> && requires(const F& f, const Matrix& points) {
  { f.apply(points) } -> std::same_as<Matrix>;
};

template <class... Fs>
class FilterChain;
template <class... Fs>
class TrajectoryChain;
class AnyFrameFilter;
class AnyTrajectoryFilter;
class AnyPostureFilter;

namespace detail {
/// The tag a filter carries inside a model file: `F::serial_tag` (every FilterChain is
/// "FilterChain", every TrajectoryChain "TrajectoryChain", every PostureChain "PostureChain",
/// whatever their stages) or else its signature.
template <class F>
std::string frame_tag() {
  if constexpr (requires { F::serial_tag; })
    return std::string(F::serial_tag);
  else
    return signature<F>();
}

/// Writes or reads one tagged filter (a chain's stage): its tag, then its fields. A holder
/// (AnyFrameFilter, AnyTrajectoryFilter, AnyPostureFilter) writes its held filter's tag itself.
template <class Archive, class F>
void archive_stage(Archive& ar, F& f, std::size_t stage) {
  if constexpr (std::same_as<F, AnyFrameFilter> || std::same_as<F, AnyTrajectoryFilter> ||
                std::same_as<F, AnyPostureFilter>) {
    ar(f);
  } else {
    const std::string expected = frame_tag<F>();
    std::string tag = expected;
    const std::size_t at = ar.offset();
    ar(tag);
    if constexpr (Archive::loading)
      if (tag != expected)
        ar.fail_at(at, "filter chain stage ", stage, " is \"", tag, "\" (expected \"", expected,
                   "\")");
    ar(f);
  }
}

/// A chain's type signature, e.g. "TrajectoryChain<Denoise,Arcs>".
template <class... Fs>
std::string chain_signature(std::string_view name) {
  std::string s = std::string(name) + "<";
  std::size_t i = 0;
  ((s += (i++ ? "," : "") + signature<Fs>()), ...);
  return s + ">";
}

/// Writes or reads a chain of `sizeof...(Fs)` stages: the stage count (u32, checked against
/// the chain's), then every stage tagged (the form a holder reads back).
template <class Archive, class... Fs>
void archive_chain(Archive& ar, std::tuple<Fs...>& stages) {
  std::uint32_t count = sizeof...(Fs);
  const std::size_t at = ar.offset();
  ar(count);
  if constexpr (Archive::loading)
    if (count != sizeof...(Fs))
      ar.fail_at(at, "filter chain has ", count, " stages (expected ", sizeof...(Fs), ")");
  std::size_t i = 0;
  std::apply([&](auto&... s) { (archive_stage(ar, s, i++), ...); }, stages);
}

/// Writes or reads a list of roles: its count (u64, bounded by the bytes left), then each
/// role as an enumeration of duet::role_count.
template <class Archive>
void archive_roles(Archive& ar, std::vector<Role>& roles) {
  if constexpr (Archive::loading) {
    roles.assign(ar.length(4, "a list of roles"), Role{});
  } else {
    const std::uint64_t count = roles.size();
    ar(count);
  }
  for (Role& r : roles) ar(enumeration(r, static_cast<std::int32_t>(role_count)));
}
}  // namespace detail
template <class... Fs>
class PostureChain;

namespace detail {
/// Writes a holder's filter (AnyFrameFilter's, SharedFilter's): its tag and fields through
/// `self->save`, or "" when the holder is empty.
template <class Pointer>
void save_held(Writer& ar, const Pointer& self) {
  if (self)
    self->save(ar);
  else
    ar(std::string());
}

template <template <class...> class Chain, class T>
struct is_chain_of : std::false_type {};
template <template <class...> class Chain, class... Fs>
struct is_chain_of<Chain, Chain<Fs...>> : std::true_type {};

/// A chain's stages as a tuple; a lone filter is a one-stage chain.
template <template <class...> class Chain, class F>
auto stages_of(F&& f) {
  using D = std::remove_cvref_t<F>;
  if constexpr (is_chain_of<Chain, D>::value)
    return std::forward<F>(f).take_stages();
  else
    return std::tuple<D>(std::forward<F>(f));
}

template <template <class...> class Chain, class A, class B>
auto pipe(A&& a, B&& b) {
  return std::apply(
      [](auto&&... s) { return Chain<std::remove_cvref_t<decltype(s)>...>(std::move(s)...); },
      std::tuple_cat(stages_of<Chain>(std::forward<A>(a)), stages_of<Chain>(std::forward<B>(b))));
}
}  // namespace detail

/// @brief The tag base that lets a filter compose with `|`.
///
/// `a | b` runs `a`, then `b`. Two frame filters make a duet::FilterChain, two trajectory
/// filters a duet::TrajectoryChain, two posture filters a duet::PostureChain; chains flatten,
/// so `(a | b) | c` has three stages. A filter of your own joins by inheriting `Pipeable` and
/// modelling one of the filter concepts. The operator is a hidden friend, found only for
/// types that opt in, and never applies to Eigen types.
/// @ingroup filters
struct Pipeable {
  /// @brief Composes two filters of the same kind; `a` runs first.
  template <class A, class B>
    requires std::derived_from<std::remove_cvref_t<A>, Pipeable> &&
             std::derived_from<std::remove_cvref_t<B>, Pipeable> &&
             ((FrameFilter<std::remove_cvref_t<A>> && FrameFilter<std::remove_cvref_t<B>>) ||
              (TrajectoryFilter<std::remove_cvref_t<A>> &&
               TrajectoryFilter<std::remove_cvref_t<B>>) ||
              (PostureFilter<std::remove_cvref_t<A>> && PostureFilter<std::remove_cvref_t<B>>))
  friend auto operator|(A&& a, B&& b) {
    using DA = std::remove_cvref_t<A>;
    using DB = std::remove_cvref_t<B>;
    if constexpr (FrameFilter<DA> && FrameFilter<DB>)
      return detail::pipe<FilterChain>(std::forward<A>(a), std::forward<B>(b));
    else if constexpr (TrajectoryFilter<DA> && TrajectoryFilter<DB>)
      return detail::pipe<TrajectoryChain>(std::forward<A>(a), std::forward<B>(b));
    else
      return detail::pipe<PostureChain>(std::forward<A>(a), std::forward<B>(b));
  }
};

/// @brief Frame filters run in order on each frame; itself a duet::FrameFilter.
/// @tparam Fs the stages, each a duet::FrameFilter
/// @ingroup filters
template <class... Fs>
class FilterChain : public Pipeable {
  static_assert((FrameFilter<Fs> && ...), "every stage of a FilterChain is a FrameFilter");

 public:
  FilterChain() = default;
  /// @brief Chains the stages, held by value.
  /// @param stages the filters, in the order they run
  explicit FilterChain(Fs... stages) : stages_(std::move(stages)...) {}
  /// @brief Prepares every stage for frames of `dim` values.
  /// @param dim the frame size
  /// @throws duet::Error as the stages do
  void prepare(Index dim) {
    std::apply([dim](auto&... s) { (s.prepare(dim), ...); }, stages_);
  }
  /// @brief Resets every stage. @rtsafe
  void reset() noexcept {
    std::apply([](auto&... s) { (s.reset(), ...); }, stages_);
  }
  /// @brief Runs every stage on `x`, in order.
  /// @param x the frame, filtered in place
  /// @rtsafe
  void apply(FrameOut x) noexcept {
    std::apply([&x](auto&... s) { (s.apply(x), ...); }, stages_);
  }
  /// @return the stages (moved out).
  std::tuple<Fs...> take_stages() && { return std::move(stages_); }
  /// @return the stages (copied).
  std::tuple<Fs...> take_stages() const& { return stages_; }
  /// @return the stages.
  [[nodiscard]] const std::tuple<Fs...>& stages() const noexcept { return stages_; }

  /// @cond internal
  static constexpr std::string_view serial_tag = "FilterChain";  // @ref page_model_files
  static std::string serial_signature()
    requires(detail::Archivable<Fs> && ...)
  {
    return detail::chain_signature<Fs...>("FilterChain");
  }
  // The stage count, then every stage tagged (the form an AnyFrameFilter reads back).
  template <class Archive>
  void serialize(Archive& ar) {
    detail::archive_chain(ar, stages_);
  }
  /// @endcond

 private:
  std::tuple<Fs...> stages_;
};

/// @brief Trajectory filters run in order; itself a duet::TrajectoryFilter.
/// @tparam Fs the stages, each a duet::TrajectoryFilter
/// @ingroup filters
template <class... Fs>
class TrajectoryChain : public Pipeable {
  static_assert((TrajectoryFilter<Fs> && ...),
                "every stage of a TrajectoryChain is a TrajectoryFilter");

 public:
  TrajectoryChain() = default;
  /// @brief Chains the stages, held by value.
  /// @param stages the filters, in the order they run
  explicit TrajectoryChain(Fs... stages) : stages_(std::move(stages)...) {}
  /// @brief Runs every stage, in order.
  /// @param recording the recording
  /// @return the filtered recording
  /// @throws duet::Error as the stages do
  [[nodiscard]] Recording apply(const Recording& recording) const {
    Recording r = recording;
    std::apply([&r](const auto&... s) { ((r = s.apply(r)), ...); }, stages_);
    return r;
  }
  /// @return the stages (moved out).
  std::tuple<Fs...> take_stages() && { return std::move(stages_); }
  /// @return the stages (copied).
  std::tuple<Fs...> take_stages() const& { return stages_; }
  /// @return the stages.
  [[nodiscard]] const std::tuple<Fs...>& stages() const noexcept { return stages_; }

  /// @cond internal
  static constexpr std::string_view serial_tag = "TrajectoryChain";  // @ref page_model_files
  static std::string serial_signature()
    requires(detail::Archivable<Fs> && ...)
  {
    return detail::chain_signature<Fs...>("TrajectoryChain");
  }
  // The stage count, then every stage tagged (the form an AnyTrajectoryFilter reads back).
  template <class Archive>
  void serialize(Archive& ar) {
    detail::archive_chain(ar, stages_);
  }
  /// @endcond

 private:
  std::tuple<Fs...> stages_;
};

/// @brief Posture filters run in order; itself a duet::PostureFilter.
/// @tparam Fs the stages, each a duet::PostureFilter
/// @ingroup filters
template <class... Fs>
class PostureChain : public Pipeable {
  static_assert((PostureFilter<Fs> && ...), "every stage of a PostureChain is a PostureFilter");

 public:
  PostureChain() = default;
  /// @brief Chains the stages, held by value.
  /// @param stages the filters, in the order they run
  explicit PostureChain(Fs... stages) : stages_(std::move(stages)...) {}
  /// @brief Runs every stage, in order.
  /// @param points d×T points
  /// @return the filtered points
  [[nodiscard]] Matrix apply(const Matrix& points) const {
    Matrix p = points;
    std::apply([&p](const auto&... s) { ((p = s.apply(p)), ...); }, stages_);
    return p;
  }
  /// @return the stages (moved out).
  std::tuple<Fs...> take_stages() && { return std::move(stages_); }
  /// @return the stages (copied).
  std::tuple<Fs...> take_stages() const& { return stages_; }
  /// @return the stages.
  [[nodiscard]] const std::tuple<Fs...>& stages() const noexcept { return stages_; }

  /// @cond internal
  static constexpr std::string_view serial_tag = "PostureChain";  // @ref page_model_files
  static std::string serial_signature()
    requires(detail::Archivable<Fs> && ...)
  {
    return detail::chain_signature<Fs...>("PostureChain");
  }
  // The stage count, then every stage tagged (the form an AnyPostureFilter reads back).
  template <class Archive>
  void serialize(Archive& ar) {
    detail::archive_chain(ar, stages_);
  }
  /// @endcond

 private:
  std::tuple<Fs...> stages_;
};

/// @brief Runs a frame filter over a whole recording, frame by frame from a reset: the
/// offline twin of what duet::Session::step does live.
/// @param filter the filter (copied, so its own state is not touched)
/// @param recording the recording
/// @return the filtered recording
/// @throws duet::Error if the filter's prepare() rejects the recording's channel count
/// @ingroup filters
template <FrameFilter F>
[[nodiscard]] Recording filter_trajectory(const F& filter, const Recording& recording) {
  F f = filter;
  f.prepare(recording.dimension());
  f.reset();
  Recording out = recording;
  for (Index t = 0; t < out.size(); ++t) f.apply(out.frames.col(t));
  return out;
}

/// @brief Any frame filter, held by value behind one type (copying clones the filter and its
/// state). Empty, it passes frames through. This is what duet::InteractionModel::learn takes.
/// @ingroup filters
class AnyFrameFilter : public Pipeable {
 public:
  /// @brief The identity filter.
  AnyFrameFilter() = default;
  /// @brief Holds a copy of `filter`.
  /// @param filter the frame filter
  template <class F>
    requires(!std::same_as<std::remove_cvref_t<F>, AnyFrameFilter> &&
             requires(F& f, FrameOut x) { f.apply(x); } && FrameFilter<F>)
  AnyFrameFilter(F filter)  // NOLINT(google-explicit-constructor): a holder converts
      : self_(std::make_unique<Model<F>>(std::move(filter))) {}
  /// @brief Copies the held filter and its state (allocates).
  /// @param other the holder to copy
  AnyFrameFilter(const AnyFrameFilter& other) : self_(other.self_ ? other.self_->clone() : nullptr) {}
  /// @brief Takes the held filter of `other`, which becomes the identity.
  AnyFrameFilter(AnyFrameFilter&&) noexcept = default;
  /// @brief Copies the held filter and its state (allocates).
  /// @param other the holder to copy
  /// @return this holder
  AnyFrameFilter& operator=(const AnyFrameFilter& other) {
    if (this != &other) self_ = other.self_ ? other.self_->clone() : nullptr;
    return *this;
  }
  /// @brief Takes the held filter of another holder, which becomes the identity.
  /// @return this holder
  AnyFrameFilter& operator=(AnyFrameFilter&&) noexcept = default;
  ~AnyFrameFilter() = default;

  /// @brief Prepares the held filter.
  /// @param dim the frame size
  /// @throws duet::Error as the held filter does
  void prepare(Index dim) {
    if (self_) self_->prepare(dim);
  }
  /// @brief Resets the held filter.
  /// @rtsafe
  void reset() noexcept {
    if (self_) self_->reset();
  }
  /// @brief Filters one frame.
  /// @param x the frame, filtered in place
  /// @rtsafe
  void apply(FrameOut x) noexcept {
    if (self_) self_->apply(x);
  }
  /// @return whether a filter is held (false: the identity).
  [[nodiscard]] bool empty() const noexcept { return self_ == nullptr; }

  /// @cond internal
  static constexpr std::string_view serial_name = "AnyFrameFilter";  // @ref page_model_files
  // Saving writes the held filter tagged ("" when empty) and throws InvalidArgument for a
  // filter that cannot be saved; reading looks the tag up among the library's frame filters
  // (detail::load_filter in model/detail/filter_registry.hpp, found through the archive's
  // namespace).
  template <class Archive>
  void serialize(Archive& ar) {
    if constexpr (Archive::loading)
      load_filter(ar, *this);
    else
      detail::save_held(ar, self_);
  }
  /// @endcond

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual void save(detail::Writer& ar) const = 0;
    virtual std::unique_ptr<Concept> clone() const = 0;
    virtual void prepare(Index dim) = 0;
    virtual void reset() noexcept = 0;
    virtual void apply(FrameOut x) noexcept = 0;
  };
  template <class F>
  struct Model final : Concept {
    explicit Model(F f) : filter(std::move(f)) {}
    void save(detail::Writer& ar) const override {
      if constexpr (detail::Archivable<F>) {
        ar(detail::frame_tag<F>(), filter);
      } else {
        throw InvalidArgument(detail::message(
            "AnyFrameFilter: the filter held is ", detail::type_name<F>(),
            ", which a model file cannot hold (expected JointLimits, MovingMean, OneEuro or a "
            "FilterChain of them)"));
      }
    }
    std::unique_ptr<Concept> clone() const override { return std::make_unique<Model>(filter); }
    void prepare(Index dim) override { filter.prepare(dim); }
    void reset() noexcept override { filter.reset(); }
    void apply(FrameOut x) noexcept override { filter.apply(x); }
    F filter;
  };
  std::unique_ptr<Concept> self_;
};

namespace detail {

/// What duet::AnyTrajectoryFilter and duet::AnyPostureFilter hold: a filter of `In` behind a
/// shared pointer to const (copies share it: apply() never changes it), written tagged (""
/// when empty). `Holder` names the holder (`serial_name`) and the filters a model file can
/// hold of its kind (`savable`), for the InvalidArgument that saving any other filter throws.
/// A member, not a base, so that duet::detail stays out of the holders' associated namespaces.
template <class Holder, class In>
class SharedFilter {
 public:
  SharedFilter() = default;
  template <class F>
  explicit SharedFilter(F filter) : self_(std::make_shared<const Model<F>>(std::move(filter))) {}
  [[nodiscard]] In apply(const In& in) const { return self_ ? self_->apply(in) : in; }
  [[nodiscard]] bool empty() const noexcept { return self_ == nullptr; }
  void save(Writer& ar) const { save_held(ar, self_); }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual void save(Writer& ar) const = 0;
    virtual In apply(const In& in) const = 0;
  };
  template <class F>
  struct Model final : Concept {
    explicit Model(F f) : filter(std::move(f)) {}
    void save(Writer& ar) const override {
      if constexpr (Archivable<F>) {
        ar(frame_tag<F>(), filter);
      } else {
        throw InvalidArgument(message(Holder::serial_name, ": the filter held is ",
                                      type_name<F>(), ", which a model file cannot hold (expected ",
                                      Holder::savable, ")"));
      }
    }
    In apply(const In& in) const override { return filter.apply(in); }
    F filter;
  };
  std::shared_ptr<const Concept> self_;
};

}  // namespace detail

/// @brief Any trajectory filter behind one type (copies share the held filter, which
/// apply() never changes). Empty, it returns the recording unchanged.
/// @ingroup filters
class AnyTrajectoryFilter : public Pipeable {
 public:
  /// @brief The identity filter.
  AnyTrajectoryFilter() = default;
  /// @brief Holds a copy of `filter`.
  /// @param filter the trajectory filter
  template <class F>
    requires(!std::same_as<std::remove_cvref_t<F>, AnyTrajectoryFilter> &&
             requires(const F& f, const Recording& r) { f.apply(r); } && TrajectoryFilter<F>)
  AnyTrajectoryFilter(F filter)  // NOLINT(google-explicit-constructor)
      : held_(std::move(filter)) {}
  /// @brief Runs the held filter.
  /// @param recording the recording
  /// @return the filtered recording (the recording itself if empty())
  /// @throws duet::Error as the held filter does
  [[nodiscard]] Recording apply(const Recording& recording) const {
    return held_.apply(recording);
  }
  /// @return whether a filter is held (false: the identity).
  [[nodiscard]] bool empty() const noexcept { return held_.empty(); }

  /// @cond internal
  static constexpr std::string_view serial_name = "AnyTrajectoryFilter";  // @ref page_model_files
  static constexpr std::string_view savable =
      "Denoise, Arcs, Anticipation, SecondaryAction, Sadness, Happiness, Anger or a "
      "TrajectoryChain of them";
  // Saving writes the held filter tagged ("" when empty) and throws InvalidArgument for a
  // filter that cannot be saved; reading looks the tag up among the library's trajectory
  // filters (detail::load_filter in model/detail/filter_registry.hpp, found through the
  // archive's namespace).
  template <class Archive>
  void serialize(Archive& ar) {
    if constexpr (Archive::loading)
      load_filter(ar, *this);
    else
      held_.save(ar);
  }
  /// @endcond

 private:
  detail::SharedFilter<AnyTrajectoryFilter, Recording> held_;
};

/// @brief Any posture filter behind one type (copies share the held filter, which apply()
/// never changes). Empty, it returns the points unchanged.
/// @ingroup filters
class AnyPostureFilter : public Pipeable {
 public:
  /// @brief The identity filter.
  AnyPostureFilter() = default;
  /// @brief Holds a copy of `filter`.
  /// @param filter the posture filter
  template <class F>
    requires(!std::same_as<std::remove_cvref_t<F>, AnyPostureFilter> &&
             requires(const F& f, const Matrix& p) { f.apply(p); } && PostureFilter<F>)
  AnyPostureFilter(F filter)  // NOLINT(google-explicit-constructor)
      : held_(std::move(filter)) {}
  /// @brief Runs the held filter.
  /// @param points d×T points
  /// @return the filtered points (the points themselves if empty())
  /// @throws duet::Error as the held filter does
  [[nodiscard]] Matrix apply(const Matrix& points) const { return held_.apply(points); }
  /// @return whether a filter is held (false: the identity).
  [[nodiscard]] bool empty() const noexcept { return held_.empty(); }

  /// @cond internal
  static constexpr std::string_view serial_name = "AnyPostureFilter";  // @ref page_model_files
  static constexpr std::string_view savable = "Exaggeration or a PostureChain of them";
  // As AnyTrajectoryFilter's.
  template <class Archive>
  void serialize(Archive& ar) {
    if constexpr (Archive::loading)
      load_filter(ar, *this);
    else
      held_.save(ar);
  }
  /// @endcond

 private:
  detail::SharedFilter<AnyPostureFilter, Matrix> held_;
};

namespace detail {

/// Throws InvalidArgument unless `r` is a well-formed recording with the body's channel
/// count (and, when both name their channels, the same names). An empty body (a
/// default-constructed duet::JointMap) fits any recording: no limits, no exclusions.
inline void require_body(const Recording& r, const JointMap& body, const char* where) {
  require_recording(r, where, "recording");
  if (body.size() == 0) return;
  require(r.dimension() == body.size(), where, "recording has ", r.dimension(),
          " channels but the joint map has ", body.size(),
          " (expected the map of this skeleton, e.g. nao_joint_map())");
  if (!r.channels.empty())
    for (Index c = 0; c < r.dimension(); ++c)
      require(r.channels[static_cast<std::size_t>(c)] ==
                  body.channels()[static_cast<std::size_t>(c)],
              where, "recording's channel ", c, " is \"", r.channels[static_cast<std::size_t>(c)],
              "\" but the joint map's is \"", body.channels()[static_cast<std::size_t>(c)],
              "\" (expected the same order)");
}

/// The rules every joint-space filter ends with: excluded channels are copied back from
/// `original` bit for bit; every other channel is clamped into its position limits. An empty
/// body changes nothing.
inline void finish_joint_filter(const Recording& original, Recording& filtered,
                                const JointMap& body) {
  if (body.size() == 0) return;
  for (Index c = 0; c < filtered.dimension(); ++c) {
    if (body.excluded(c)) {
      filtered.frames.row(c) = original.frames.row(c);
      continue;
    }
    const ChannelLimit& l = body.limit(c);
    for (Index t = 0; t < filtered.size(); ++t)
      filtered.frames(c, t) = std::clamp(filtered.frames(c, t), l.lower, l.upper);
  }
}

}  // namespace detail
}  // namespace duet
