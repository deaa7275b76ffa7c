#pragma once

/// @file
/// @brief duet::Windowed: gives a mapper the last w input frames (a sliding window).

#include <duet/core/detail/archive.hpp>
#include <duet/core/concepts.hpp>
#include <duet/core/detail/mirrored_ring.hpp>
#include <duet/map/linear.hpp>
#include <duet/map/detail/sequences.hpp>

#include <algorithm>
#include <span>
#include <utility>
#include <vector>

namespace duet {

/// @brief Feeds a mapper the last `window` input frames instead of the current one
/// (the sliding window of thesis 4.4.2).
///
/// The inner mapper sees one input vector of d·w values per frame: the frames t − w + 1 … t,
/// oldest first. At the start of every sequence the window is padded with the sequence's
/// first frame, both when fitting and live, so windows never cross from one demonstration
/// into the next and the first output is defined. Live, the window is a mirrored ring
/// buffer (duet::detail::MirroredRing) viewed in place, so a step copies one frame.
///
/// @tparam M the inner duet::Mapper
/// @par Complexity
/// fit: the inner mapper's on d·w inputs, plus O(d·w·T) to build the windows. step: the
/// inner step plus O(d).
/// @ingroup mappers
template <Mapper M>
class Windowed {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Index window = 10;  ///< frames in the window, w ≥ 1 (1 = no history)
  };

  /// @brief Per-stream state: the window and the inner mapper's state.
  struct State {
    detail::MirroredRing ring;       ///< the last w frames
    typename M::State inner;         ///< the inner mapper's state
  };

  Windowed() = default;
  /// @brief Validates and keeps the settings and the inner mapper.
  /// @param params the settings
  /// @param inner the inner mapper, as configured (not yet fitted)
  /// @throws duet::InvalidArgument naming the bad field
  explicit Windowed(const Params& params, M inner = M{})
      : params_(params), inner_(std::move(inner)) {
    detail::require(params.window >= 1, "Windowed::Windowed", "Params::window is ",
                    params.window, " (expected at least 1)");
  }

  /// @brief Fits the inner mapper on windowed inputs.
  /// @param inputs d×Tᵢ input sequences
  /// @param outputs q×Tᵢ output sequences
  /// @throws duet::InvalidArgument for bad sequences or a window longer than a sequence
  void fit(std::span<const Matrix> inputs, std::span<const Matrix> outputs) {
    detail::require_sequences(inputs, outputs, "Windowed::fit");
    const Index w = params_.window;
    std::vector<Matrix> windows;
    windows.reserve(inputs.size());
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      detail::require(inputs[i].cols() >= w, "Windowed::fit", "Params::window is ", w,
                      " frames but sequence ", i, " has only ", inputs[i].cols(),
                      " (expected a window no longer than every demonstration)");
      windows.push_back(stack(inputs[i], w));
    }
    M inner = inner_;
    inner.fit(windows, outputs);
    inner_ = std::move(inner);
    dimension_ = inputs[0].rows();
  }

  /// @return a state for one stream (allocates).
  [[nodiscard]] State initial_state() const {
    return State{detail::MirroredRing(dimension_, params_.window), inner_.initial_state()};
  }

  /// @brief Empties the window and resets the inner mapper, for a new sequence.
  /// @param state the stream's state
  /// @rtsafe
  void reset(State& state) const noexcept {
    state.ring.clear();
    inner_.reset(state.inner);
  }

  /// @brief Pushes a frame into the window and writes the inner mapper's output.
  /// @param state the stream's state
  /// @param x the input frame (input_dimension() values)
  /// @param y the output to write (output_dimension() values)
  /// @rtsafe
  void step(State& state, FrameIn x, FrameOut y) const noexcept {
    state.ring.push(x);
    inner_.step(state.inner, state.ring.window(), y);
  }

  /// @return the input frame size d (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return dimension_; }
  /// @return the output size (0 before fit).
  [[nodiscard]] Index output_dimension() const noexcept { return inner_.output_dimension(); }
  /// @return the inner mapper.
  [[nodiscard]] const M& inner() const noexcept { return inner_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @brief Stacks each frame's window into one column: column t holds frames
  /// max(0, t − w + 1 + j) for j = 0 … w − 1, oldest first.
  /// @param frames d×T frames
  /// @param w the window length
  /// @return (d·w)×T windows
  [[nodiscard]] static Matrix stack(FramesIn frames, Index w) {
    const Index d = frames.rows();
    Matrix out(d * w, frames.cols());
    for (Index t = 0; t < frames.cols(); ++t)
      for (Index j = 0; j < w; ++j)
        out.col(t).segment(j * d, d) = frames.col(std::max<Index>(0, t - w + 1 + j));
    return out;
  }

  /// @cond internal
  static std::string serial_signature() {  // model files (@ref page_model_files)
    return "Windowed<" + detail::signature<M>() + ">";
  }
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.window);
    ar.validate([&] { Windowed check(params_); });
    ar.check(params_.window <= (Index{1} << 24), "Windowed's Params::window is ",
             params_.window, " (expected at most 2^24 frames in a model file)");
    ar(inner_, dimension_);
    const Index p = inner_.input_dimension();
    ar.check(dimension_ >= 0 && (p == 0 ? dimension_ == 0
                                        : dimension_ > 0 && p % dimension_ == 0 &&
                                              p / dimension_ == params_.window),
             "Windowed has ", dimension_, " channels and Params::window ", params_.window,
             " but its inner mapper takes ", p, " inputs (expected channels × window)");
  }
  /// @endcond

 private:
  Params params_{};
  M inner_{};
  Index dimension_ = 0;
};

static_assert(Mapper<Windowed<Linear>>);

}  // namespace duet
