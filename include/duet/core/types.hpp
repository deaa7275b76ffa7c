#pragma once

/// @file
/// @brief The vocabulary types every duet signature uses.

#include <Eigen/Core>

#include <cstdint>
#include <random>

/// @brief Everything duet offers lives in this namespace.
namespace duet {

using Scalar = double;                          ///< the one scalar type of the library
using Index = Eigen::Index;                     ///< sizes and indices, as Eigen's
using Vector = Eigen::VectorX<Scalar>;          ///< one frame, or one low-dimensional point
using Matrix = Eigen::MatrixX<Scalar>;          ///< frames, one column per frame (D×T)
using FrameIn = const Eigen::Ref<const Vector>&;  ///< read-only frame argument
using FrameOut = Eigen::Ref<Vector>;              ///< writable, caller-sized frame argument
using FramesIn = const Eigen::Ref<const Matrix>&; ///< read-only block of frames
using Rng = std::mt19937_64;                      ///< the only random engine the library uses

}  // namespace duet
