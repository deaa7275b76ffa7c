#pragma once

/// @file
/// @brief The customisation points: duet::Reducer, duet::OutOfSampleReducer, duet::Expander
/// and duet::Mapper.

#include <duet/core/types.hpp>

#include <concepts>
#include <span>

namespace duet {
namespace detail {
// Compile-time probes: a member pointer converts to these parameter types only if the member
// is declared noexcept with exactly the hot-path signature (STYLE B5: `{ expr } noexcept`
// cannot be used, because Eigen::Ref's copy constructor is not noexcept).
template <class R>
void takes_nothrow_project(void (R::*)(FrameIn, FrameOut) const noexcept);
template <class E>
void takes_nothrow_expand(void (E::*)(typename E::State&, FrameIn, FrameOut) const noexcept);
template <class M>
void takes_nothrow_step(void (M::*)(typename M::State&, FrameIn, FrameOut) const noexcept);
template <class C>
void takes_nothrow_reset(void (C::*)(typename C::State&) const noexcept);
}  // namespace detail

/// @brief Learns a low-dimensional posture space from one person's frames.
///
/// @par Semantic requirements
/// - `fit(frames)` may allocate and throw duet::Error; it learns from D×T frames.
/// - Afterwards `embedding()` is the d×T low-dimensional trajectory of the training frames,
///   `dimension()` is d and `input_dimension()` is D; a fitted reducer is not changed by use.
/// - Copies are independent: the model copies a configured prototype once per person.
template <class R>
concept Reducer = std::copyable<R> && requires(R& r, const R& cr, FramesIn frames) {
  r.fit(frames);
  { cr.embedding() } -> std::same_as<const Matrix&>;
  { cr.dimension() } noexcept -> std::same_as<Index>;
  { cr.input_dimension() } noexcept -> std::same_as<Index>;
};

/// @brief A duet::Reducer with its own map for frames it has not seen.
///
/// @par Semantic requirements
/// - `project(x, y)` writes the low-dimensional point of a D-frame `x` into the d-vector `y`;
///   it is deterministic and real-time safe: no allocation, no lock, no exception.
/// - Projecting a training frame gives its column of `embedding()` (up to rounding).
template <class R>
concept OutOfSampleReducer =
    Reducer<R> && requires { detail::takes_nothrow_project<R>(&R::project); };

/// @brief Maps low-dimensional points back to full frames.
///
/// @par Semantic requirements
/// - `fit(low, high)` learns from matching columns of a d×N and a D×N matrix; may throw.
/// - `initial_state()` makes the per-stream scratch and search state (it may allocate);
///   `reset(state)` and `expand(state, y, x)` are real-time safe.
/// - `expand` writes into the D-vector `x` the frame for the d-point `y`.
template <class E>
concept Expander =
    std::copyable<E> && requires(E& e, const E& ce, FramesIn low, FramesIn high) {
      typename E::State;
      e.fit(low, high);
      { ce.initial_state() } -> std::same_as<typename E::State>;
      { ce.input_dimension() } noexcept -> std::same_as<Index>;
      { ce.output_dimension() } noexcept -> std::same_as<Index>;
    } && requires {
      detail::takes_nothrow_expand<E>(&E::expand);
      detail::takes_nothrow_reset<E>(&E::reset);
    };

/// @brief Learns how the responder's low-dimensional trajectory follows the user's.
///
/// @par Semantic requirements
/// - `fit(inputs, outputs)` learns from a list of sequences, one per demonstration, each
///   input sequence (p×Tᵢ) matching its output sequence (q×Tᵢ) column for column; nothing a
///   mapper keeps across frames may cross from one sequence into the next. May throw.
/// - `initial_state()` makes the per-stream state (it may allocate); `reset(state)` returns
///   it to the start of a sequence and `step(state, x, y)` pushes one input frame and writes
///   one output; both are real-time safe and deterministic.
template <class M>
concept Mapper = std::copyable<M> &&
                 requires(M& m, const M& cm, std::span<const Matrix> sequences) {
                   typename M::State;
                   m.fit(sequences, sequences);
                   { cm.initial_state() } -> std::same_as<typename M::State>;
                   { cm.input_dimension() } noexcept -> std::same_as<Index>;
                   { cm.output_dimension() } noexcept -> std::same_as<Index>;
                 } && requires {
                   detail::takes_nothrow_step<M>(&M::step);
                   detail::takes_nothrow_reset<M>(&M::reset);
                 };

}  // namespace duet
