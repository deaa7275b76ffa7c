#pragma once

/// @file
/// @brief The filters a model file can hold, by tag: how a duet::AnyFrameFilter,
/// duet::AnyTrajectoryFilter and duet::AnyPostureFilter are read back (@ref page_model_files).

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/anticipation.hpp>
#include <duet/filter/arcs.hpp>
#include <duet/filter/denoise.hpp>
#include <duet/filter/emotions.hpp>
#include <duet/filter/exaggeration.hpp>
#include <duet/filter/filter.hpp>
#include <duet/filter/joint_limits.hpp>
#include <duet/filter/secondary_action.hpp>
#include <duet/filter/smoothing.hpp>

#include <concepts>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace duet::detail {

/// @brief A chain of frame filters read from a model file: the stages in order, each behind
/// an AnyFrameFilter. It answers as the FilterChain that was saved (same stages, same order,
/// same arithmetic) and writes the same bytes back.
class LoadedFrameChain : public Pipeable {
 public:
  LoadedFrameChain() = default;
  /// Holds the stages, in the order they run.
  explicit LoadedFrameChain(std::vector<AnyFrameFilter> stages) : stages_(std::move(stages)) {}
  /// Prepares every stage.
  void prepare(Index dim) {
    for (AnyFrameFilter& s : stages_) s.prepare(dim);
  }
  /// Resets every stage.
  void reset() noexcept {
    for (AnyFrameFilter& s : stages_) s.reset();
  }
  /// Runs every stage on `x`, in order.
  void apply(FrameOut x) noexcept {
    for (AnyFrameFilter& s : stages_) s.apply(x);
  }

  static constexpr std::string_view serial_tag = "FilterChain";      ///< as FilterChain's
  static constexpr std::string_view serial_name = "LoadedFrameChain";  ///< its own signature
  /// Writes the stage count and the tagged stages, as FilterChain does (reading is
  /// load_frame_filter's).
  template <class Archive>
  void serialize(Archive& ar) {
    static_assert(!Archive::loading, "a LoadedFrameChain is read by load_frame_filter");
    std::uint32_t count = static_cast<std::uint32_t>(stages_.size());
    ar(count);
    for (AnyFrameFilter& s : stages_) ar(s);
  }

 private:
  std::vector<AnyFrameFilter> stages_;
};

static_assert(FrameFilter<LoadedFrameChain>);

/// Reads one tagged frame filter into `out`: "" (none), "JointLimits", "MovingMean",
/// "OneEuro" or "FilterChain" (a stage count and that many tagged filters, nested at most
/// Reader::max_depth deep).
inline void load_frame_filter(Reader& ar, AnyFrameFilter& out) {
  ar.enter();
  const std::size_t at = ar.offset();
  std::string tag;
  ar(tag);
  if (tag.empty()) {
    out = AnyFrameFilter();
  } else if (tag == JointLimits::serial_name) {
    JointLimits f;
    ar(f);
    out = std::move(f);
  } else if (tag == MovingMean::serial_name) {
    MovingMean f;
    ar(f);
    out = std::move(f);
  } else if (tag == OneEuro::serial_name) {
    OneEuro f;
    ar(f);
    out = std::move(f);
  } else if (tag == LoadedFrameChain::serial_tag) {
    const std::size_t count_at = ar.offset();
    std::uint32_t count = 0;
    ar(count);
    // Every stage takes at least its 8-byte tag length.
    if (count > ar.remaining() / 8)
      ar.fail_at(count_at, "filter chain has ", count, " stages but only ", ar.remaining(),
                 " bytes are left");
    std::vector<AnyFrameFilter> stages(count);
    for (AnyFrameFilter& s : stages) load_frame_filter(ar, s);
    out = LoadedFrameChain(std::move(stages));
  } else {
    ar.fail_at(at, "unknown frame filter \"", tag,
               "\" (expected JointLimits, MovingMean, OneEuro or FilterChain)");
  }
  ar.leave();
}

/// @brief A chain of trajectory or posture filters read from a model file: the stages in
/// order, each behind a holder (AnyTrajectoryFilter or AnyPostureFilter). It answers as the
/// TrajectoryChain or PostureChain that was saved (same stages, same order, same arithmetic)
/// and writes the same bytes back.
/// @tparam Holder AnyTrajectoryFilter or AnyPostureFilter
/// @tparam In the type apply() filters: Recording or Matrix
template <class Holder, class In>
class LoadedChain : public Pipeable {
 public:
  LoadedChain() = default;
  /// Holds the stages, in the order they run.
  explicit LoadedChain(std::vector<Holder> stages) : stages_(std::move(stages)) {}
  /// Runs every stage, in order, as the saved chain did.
  [[nodiscard]] In apply(const In& in) const {
    In x = in;
    for (const Holder& s : stages_) x = s.apply(x);
    return x;
  }

  /// As TrajectoryChain's or PostureChain's.
  static constexpr std::string_view serial_tag =
      std::same_as<In, Recording> ? std::string_view("TrajectoryChain")
                                  : std::string_view("PostureChain");
  static constexpr std::string_view serial_name = "LoadedChain";  ///< its own signature
  /// Writes the stage count and the tagged stages, as the chains do (reading is the
  /// registry's).
  template <class Archive>
  void serialize(Archive& ar) {
    static_assert(!Archive::loading, "a LoadedChain is read by the filter registry");
    std::uint32_t count = static_cast<std::uint32_t>(stages_.size());
    ar(count);
    for (Holder& s : stages_) ar(s);
  }

 private:
  std::vector<Holder> stages_;
};

/// Reads a chain's stage count and that many tagged filters of one kind (`load` reads each).
template <class Holder, class In, class Load>
LoadedChain<Holder, In> load_chain(Reader& ar, Load load) {
  const std::size_t count_at = ar.offset();
  std::uint32_t count = 0;
  ar(count);
  // Every stage takes at least its 8-byte tag length.
  if (count > ar.remaining() / 8)
    ar.fail_at(count_at, "filter chain has ", count, " stages but only ", ar.remaining(),
               " bytes are left");
  std::vector<Holder> stages(count);
  for (Holder& s : stages) load(ar, s);
  return LoadedChain<Holder, In>(std::move(stages));
}

/// Reads a filter of type F (its settings, checked by its constructor) into a holder.
template <class F, class Holder>
void load_as(Reader& ar, Holder& out) {
  F f;
  ar(f);
  out = std::move(f);
}

/// Reads one tagged trajectory filter into `out`: "" (none), "Denoise", "Arcs",
/// "Anticipation", "SecondaryAction", "Sadness", "Happiness", "Anger" or "TrajectoryChain" (a
/// stage count and that many tagged filters, nested at most Reader::max_depth deep).
inline void load_trajectory_filter(Reader& ar, AnyTrajectoryFilter& out) {
  ar.enter();
  const std::size_t at = ar.offset();
  std::string tag;
  ar(tag);
  if (tag.empty())
    out = AnyTrajectoryFilter();
  else if (tag == Denoise::serial_name)
    load_as<Denoise>(ar, out);
  else if (tag == Arcs::serial_name)
    load_as<Arcs>(ar, out);
  else if (tag == Anticipation::serial_name)
    load_as<Anticipation>(ar, out);
  else if (tag == SecondaryAction::serial_name)
    load_as<SecondaryAction>(ar, out);
  else if (tag == Sadness::serial_name)
    load_as<Sadness>(ar, out);
  else if (tag == Happiness::serial_name)
    load_as<Happiness>(ar, out);
  else if (tag == Anger::serial_name)
    load_as<Anger>(ar, out);
  else if (tag == LoadedChain<AnyTrajectoryFilter, Recording>::serial_tag)
    out = load_chain<AnyTrajectoryFilter, Recording>(
        ar, [](Reader& r, AnyTrajectoryFilter& s) { load_trajectory_filter(r, s); });
  else
    ar.fail_at(at, "unknown trajectory filter \"", tag,
               "\" (expected Denoise, Arcs, Anticipation, SecondaryAction, Sadness, Happiness, "
               "Anger or TrajectoryChain)");
  ar.leave();
}

/// Reads one tagged posture filter into `out`: "" (none), "Exaggeration" or "PostureChain"
/// (a stage count and that many tagged filters, nested at most Reader::max_depth deep).
inline void load_posture_filter(Reader& ar, AnyPostureFilter& out) {
  ar.enter();
  const std::size_t at = ar.offset();
  std::string tag;
  ar(tag);
  if (tag.empty())
    out = AnyPostureFilter();
  else if (tag == Exaggeration::serial_name)
    load_as<Exaggeration>(ar, out);
  else if (tag == LoadedChain<AnyPostureFilter, Matrix>::serial_tag)
    out = load_chain<AnyPostureFilter, Matrix>(
        ar, [](Reader& r, AnyPostureFilter& s) { load_posture_filter(r, s); });
  else
    ar.fail_at(at, "unknown posture filter \"", tag,
               "\" (expected Exaggeration or PostureChain)");
  ar.leave();
}

}  // namespace duet::detail
