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

/// The stages of a chain read from a model file, each behind a holder (AnyFrameFilter,
/// AnyTrajectoryFilter or AnyPostureFilter), written back as the saved chain wrote them: the
/// stage count, then every stage tagged.
template <class Holder>
class LoadedStages : public Pipeable {
 public:
  LoadedStages() = default;
  /// Holds the stages, in the order they run.
  explicit LoadedStages(std::vector<Holder> stages) : stages_(std::move(stages)) {}
  /// Writes the stage count and the tagged stages (reading is load_filter's).
  template <class Archive>
  void serialize(Archive& ar) {
    static_assert(!Archive::loading, "a loaded chain is read by load_filter");
    std::uint32_t count = static_cast<std::uint32_t>(stages_.size());
    ar(count);
    for (Holder& s : stages_) ar(s);
  }

 protected:
  std::vector<Holder> stages_;
};

/// @brief A chain of frame filters read from a model file. It answers as the FilterChain
/// that was saved (same stages, same order, same arithmetic) and writes the same bytes back.
class LoadedFrameChain : public LoadedStages<AnyFrameFilter> {
 public:
  using LoadedStages::LoadedStages;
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
};

static_assert(FrameFilter<LoadedFrameChain>);

/// @brief A chain of trajectory or posture filters read from a model file. It answers as the
/// TrajectoryChain or PostureChain that was saved (same stages, same order, same arithmetic)
/// and writes the same bytes back.
/// @tparam Holder AnyTrajectoryFilter or AnyPostureFilter
/// @tparam In the type apply() filters: Recording or Matrix
template <class Holder, class In>
class LoadedChain : public LoadedStages<Holder> {
 public:
  using LoadedStages<Holder>::LoadedStages;
  /// Runs every stage, in order, as the saved chain did.
  [[nodiscard]] In apply(const In& in) const {
    In x = in;
    for (const Holder& s : this->stages_) x = s.apply(x);
    return x;
  }

  /// As TrajectoryChain's or PostureChain's.
  static constexpr std::string_view serial_tag =
      std::same_as<In, Recording> ? std::string_view("TrajectoryChain")
                                  : std::string_view("PostureChain");
  static constexpr std::string_view serial_name = "LoadedChain";  ///< its own signature
};

static_assert(TrajectoryFilter<LoadedChain<AnyTrajectoryFilter, Recording>>);
static_assert(PostureFilter<LoadedChain<AnyPostureFilter, Matrix>>);

inline void load_filter(Reader& ar, AnyFrameFilter& out);
inline void load_filter(Reader& ar, AnyTrajectoryFilter& out);
inline void load_filter(Reader& ar, AnyPostureFilter& out);

/// Reads a filter of type F (its settings, checked by its constructor) into a holder.
/// @return true, for load_tagged's fold
template <class F, class Holder>
bool load_as(Reader& ar, Holder& out) {
  F f;
  ar(f);
  out = std::move(f);
  return true;
}

/// Reads one tagged filter of a kind into `out`: "" (none), the serial name of one of `Fs`
/// (its settings, checked by its constructor), or `Chain`'s tag (a stage count and that many
/// tagged filters of the kind, nested at most Reader::max_depth deep). `kind` names the kind
/// in the error for any other tag.
template <class Chain, class... Fs, class Holder>
void load_tagged(Reader& ar, Holder& out, std::string_view kind) {
  ar.enter();
  const std::size_t at = ar.offset();
  std::string tag;
  ar(tag);
  if (tag.empty()) {
    out = Holder();
  } else if (tag == Chain::serial_tag) {
    const std::size_t count_at = ar.offset();
    std::uint32_t count = 0;
    ar(count);
    // Every stage takes at least its 8-byte tag length.
    if (count > ar.remaining() / 8)
      ar.fail_at(count_at, "filter chain has ", count, " stages but only ", ar.remaining(),
                 " bytes are left");
    std::vector<Holder> stages(count);
    for (Holder& s : stages) load_filter(ar, s);
    out = Chain(std::move(stages));
  } else if (!((tag == Fs::serial_name && load_as<Fs>(ar, out)) || ...)) {
    std::string expected;
    ((expected += std::string(expected.empty() ? "" : ", ") + std::string(Fs::serial_name)), ...);
    ar.fail_at(at, "unknown ", kind, " filter \"", tag, "\" (expected ", expected, " or ",
               Chain::serial_tag, ")");
  }
  ar.leave();
}

/// Reads one tagged frame filter into `out`: "" (none), "JointLimits", "MovingMean",
/// "OneEuro" or "FilterChain".
inline void load_filter(Reader& ar, AnyFrameFilter& out) {
  load_tagged<LoadedFrameChain, JointLimits, MovingMean, OneEuro>(ar, out, "frame");
}

/// Reads one tagged trajectory filter into `out`: "" (none), "Denoise", "Arcs",
/// "Anticipation", "SecondaryAction", "Sadness", "Happiness", "Anger" or "TrajectoryChain".
inline void load_filter(Reader& ar, AnyTrajectoryFilter& out) {
  load_tagged<LoadedChain<AnyTrajectoryFilter, Recording>, Denoise, Arcs, Anticipation,
              SecondaryAction, Sadness, Happiness, Anger>(ar, out, "trajectory");
}

/// Reads one tagged posture filter into `out`: "" (none), "Exaggeration" or "PostureChain".
inline void load_filter(Reader& ar, AnyPostureFilter& out) {
  load_tagged<LoadedChain<AnyPostureFilter, Matrix>, Exaggeration>(ar, out, "posture");
}

}  // namespace duet::detail
