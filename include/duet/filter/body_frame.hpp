#pragma once

/// @file
/// @brief Each person's joints in their own per-frame body frame: origin at the torso, x along
/// the horizontal shoulder line, y up, optionally in shoulder widths.

#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace duet {

/// @brief Which joints define the body frame, and which way is up.
///
/// Joint indices count xyz triples: joint j is channels 3j, 3j+1, 3j+2. The defaults are those
/// of the HHI data (duet::hhi_joints, order inferred): torso 0, right shoulder 2, left
/// shoulder 3, world up +y.
/// @ingroup filters
struct BodyFrameJoints {
  Index torso = 0;           ///< the joint at the origin
  Index left_shoulder = 3;   ///< the x axis points from the right shoulder towards this one
  Index right_shoulder = 2;  ///< the other end of the shoulder line
  Eigen::Vector3d up{0.0, 1.0, 0.0};  ///< world up, in the recording's coordinates; any length > 0
};

/// @brief Settings of the body-frame transform; the defaults suit the HHI data.
/// @ingroup filters
struct BodyFrameParams {
  BodyFrameJoints joints{};  ///< the joints that define the frame
  bool scale = false;        ///< also divide by the frame's shoulder width (|left − right|)
};

/// @brief One frame's body frame: world = origin + scale · axes · local.
/// @ingroup filters
struct BodyFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< the torso, in world coordinates
  /// columns: the body's x, y, z axes as unit vectors in world coordinates (a rotation)
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  double scale = 1.0;  ///< the shoulder width with BodyFrameParams::scale, else 1
};

/// @brief The body frames of every frame of a recording, to undo the transform with
/// from_body_frame().
/// @ingroup filters
struct BodyFrames {
  Matrix origins;  ///< 3×T: BodyFrame::origin of every frame
  Matrix axes;     ///< 9×T: BodyFrame::axes of every frame, column-major (x, then y, then z)
  Vector scales;   ///< T: BodyFrame::scale of every frame

  /// @return the number of frames, T.
  [[nodiscard]] Index size() const noexcept { return origins.cols(); }
  /// @brief The body frame of one frame.
  /// @param t the frame index, 0 ≤ t < size() (unchecked)
  /// @return origin, axes and scale of frame t
  [[nodiscard]] BodyFrame frame(Index t) const noexcept {
    BodyFrame f;
    f.origin = origins.col(t);
    f.axes = Eigen::Map<const Eigen::Matrix3d>(axes.col(t).data());
    f.scale = scales[t];
    return f;
  }
};

namespace detail {

/// Why a frame has no body frame.
enum class BodyFrameStatus { Ok, NonFinite, Coincident, Vertical };

/// Shoulder lines closer to up than this angle (radians) are vertical: the horizontal part of
/// the shoulder vector is then within a few rounding errors of what its subtraction leaves.
inline constexpr double body_frame_vertical_tolerance = 1e-8;

/// Builds the body frame of `world` (checked sizes assumed); leaves `frame` alone unless Ok.
inline BodyFrameStatus build_body_frame(FrameIn world, const BodyFrameParams& params,
                                        BodyFrame& frame) noexcept {
  const BodyFrameJoints& j = params.joints;
  const Eigen::Vector3d origin = world.segment<3>(3 * j.torso);
  const Eigen::Vector3d left = world.segment<3>(3 * j.left_shoulder);
  const Eigen::Vector3d right = world.segment<3>(3 * j.right_shoulder);
  if (!origin.allFinite() || !left.allFinite() || !right.allFinite())
    return BodyFrameStatus::NonFinite;
  const Eigen::Vector3d shoulders = left - right;
  const double width = shoulders.norm();
  // Coincident: the difference is no larger than the rounding of the positions themselves.
  constexpr double eps = std::numeric_limits<double>::epsilon();
  if (!(width > 8.0 * eps * (left.norm() + right.norm()))) return BodyFrameStatus::Coincident;
  const Eigen::Vector3d up = j.up.normalized();
  const Eigen::Vector3d horizontal = shoulders - shoulders.dot(up) * up;
  const double span = horizontal.norm();
  if (!(span > body_frame_vertical_tolerance * width)) return BodyFrameStatus::Vertical;
  const Eigen::Vector3d x = horizontal / span;
  frame.origin = origin;
  frame.axes.col(0) = x;
  frame.axes.col(1) = up;
  frame.axes.col(2) = x.cross(up);
  frame.scale = params.scale ? width : 1.0;
  return BodyFrameStatus::Ok;
}

/// Throws InvalidArgument, from `where`, unless the settings suit frames of `dimension`.
inline void check_body_frame(const BodyFrameParams& params, Index dimension, const char* where) {
  require(dimension > 0 && dimension % 3 == 0, where, "the frames have ", dimension,
          " channels (expected a positive multiple of 3: xyz triples)");
  const Index joints = dimension / 3;
  const BodyFrameJoints& j = params.joints;
  const std::pair<const char*, Index> fields[] = {
      {"torso", j.torso}, {"left_shoulder", j.left_shoulder}, {"right_shoulder", j.right_shoulder}};
  for (const auto& [name, index] : fields)
    require(index >= 0 && index < joints, where, "BodyFrameJoints::", name, " is ", index,
            " (expected a joint index in [0, ", joints, ") for ", dimension, " channels)");
  require(j.left_shoulder != j.right_shoulder, where,
          "BodyFrameJoints::left_shoulder and right_shoulder are both ", j.left_shoulder,
          " (expected two different joints)");
  require(j.up.allFinite() && j.up.norm() > 0.0, where, "BodyFrameJoints::up is (", j.up.x(), ", ",
          j.up.y(), ", ", j.up.z(), ") (expected a finite, non-zero direction)");
}

}  // namespace detail

/// @brief Checks the body-frame settings against a frame size, once, before live use.
/// @param params the settings
/// @param dimension the channel count D of the frames to transform
/// @throws duet::InvalidArgument unless D is a positive multiple of 3, every joint index is in
/// [0, D/3), the shoulders are different joints and `up` is finite and non-zero
/// @ingroup filters
inline void validate_body_frame(const BodyFrameParams& params, Index dimension) {
  detail::check_body_frame(params, dimension, "validate_body_frame");
}

/// @brief Computes one frame's body frame.
///
/// Origin: the torso joint. x: the shoulder vector (left − right) with its component along
/// `up` removed, normalised, so it points from the right shoulder towards the left one,
/// horizontally. y: `up`, normalised. z = x × y. The axes form a rotation (determinant +1)
/// of the recording's coordinates, so the body frame has the recording's handedness: in a
/// right-handed recording z points where the person faces, in a left-handed one (such as the
/// HHI data, if its inferred sides are right) behind them.
/// @param world one frame, xyz triples, checked by validate_body_frame()
/// @param params the settings
/// @param frame receives the body frame; left unchanged when false is returned
/// @return false if the frame has none: a non-finite torso or shoulder, coincident shoulders,
/// or a shoulder line within 1e-8 rad of `up`
/// @rtsafe
/// @ingroup filters
[[nodiscard]] inline bool body_frame(FrameIn world, const BodyFrameParams& params,
                                     BodyFrame& frame) noexcept {
  return detail::build_body_frame(world, params, frame) == detail::BodyFrameStatus::Ok;
}

/// @brief Expresses one frame in a given body frame: local = axesᵀ·(world − origin) / scale
/// for every joint.
/// @param world the frame in world coordinates, xyz triples
/// @param local receives the frame in body coordinates (same size; may alias `world`)
/// @param frame the body frame
/// @rtsafe
/// @ingroup filters
inline void to_body_frame(FrameIn world, FrameOut local, const BodyFrame& frame) noexcept {
  for (Index j = 0; j + 2 < world.size(); j += 3) {
    const Eigen::Vector3d offset = world.segment<3>(j) - frame.origin;
    local.segment<3>(j).noalias() = frame.axes.transpose() * offset;
    local.segment<3>(j) /= frame.scale;
  }
}

/// @brief Returns one frame from a body frame to world coordinates: world = origin +
/// scale·axes·local for every joint (the inverse of the other to_body_frame() overloads).
/// @param local the frame in body coordinates, xyz triples
/// @param world receives the frame in world coordinates (same size; may alias `local`)
/// @param frame the body frame
/// @rtsafe
/// @ingroup filters
inline void from_body_frame(FrameIn local, FrameOut world, const BodyFrame& frame) noexcept {
  for (Index j = 0; j + 2 < local.size(); j += 3) {
    const Eigen::Vector3d scaled = frame.scale * local.segment<3>(j);
    world.segment<3>(j).noalias() = frame.axes * scaled;
    world.segment<3>(j) += frame.origin;
  }
}

/// @brief Expresses one live frame in its own body frame (see body_frame()).
/// @param world the frame in world coordinates, checked by validate_body_frame()
/// @param local receives the frame in body coordinates (same size; may alias `world`);
/// left unchanged when false is returned
/// @param params the settings
/// @return false if the frame has no body frame (see body_frame())
/// @rtsafe
/// @ingroup filters
[[nodiscard]] inline bool to_body_frame(FrameIn world, FrameOut local,
                                        const BodyFrameParams& params) noexcept {
  BodyFrame frame;
  if (!body_frame(world, params, frame)) return false;
  to_body_frame(world, local, frame);
  return true;
}

/// @brief Expresses every frame of a recording in that frame's body frame (see body_frame()).
///
/// The result keeps the channel names, frame period and layout; in it every frame has the
/// torso at 0 and both shoulders at the same z, the shoulder vector (left − right) along
/// +x in the x-y plane. Moving the person rigidly (a rotation about `up` and a translation)
/// leaves the result unchanged; with `scale`, so does scaling them uniformly.
/// @param world a recording laid out in xyz triples
/// @param params the settings
/// @return the body-frame recording, and the frames to undo it with from_body_frame()
/// @throws duet::InvalidArgument for a malformed or non-xyz recording, bad joints (see
/// validate_body_frame()), or a frame without a body frame (naming the frame)
/// @par Complexity
/// O(D·T).
/// @ingroup filters
inline std::pair<Recording, BodyFrames> to_body_frame(const Recording& world,
                                                      const BodyFrameParams& params = {}) {
  constexpr const char* where = "to_body_frame";
  detail::require_recording(world, where, "world recording");
  detail::require(world.layout == ChannelLayout::XyzTriples, where,
                  "world recording has layout ChannelLayout::Scalars (expected "
                  "ChannelLayout::XyzTriples: joint positions)");
  detail::check_body_frame(params, world.dimension(), where);
  const Index frames = world.size();
  std::pair<Recording, BodyFrames> result;
  Recording& local = result.first;
  BodyFrames& body = result.second;
  local = world;
  body.origins.resize(3, frames);
  body.axes.resize(9, frames);
  body.scales.resize(frames);
  const BodyFrameJoints& j = params.joints;
  for (Index t = 0; t < frames; ++t) {
    BodyFrame frame;
    const detail::BodyFrameStatus status =
        detail::build_body_frame(world.frames.col(t), params, frame);
    detail::require(status != detail::BodyFrameStatus::Coincident, where, "frame ", t,
                    " has no body frame: the shoulders (joints ", j.left_shoulder, " and ",
                    j.right_shoulder, ") coincide (expected distinct shoulder positions)");
    detail::require(status != detail::BodyFrameStatus::Vertical, where, "frame ", t,
                    " has no body frame: the shoulder line (joints ", j.left_shoulder, " and ",
                    j.right_shoulder, ") is parallel to up (", j.up.x(), ", ", j.up.y(), ", ",
                    j.up.z(), ") (expected a shoulder line with a horizontal part)");
    detail::require(status == detail::BodyFrameStatus::Ok, where, "frame ", t,
                    " has no body frame: a torso or shoulder coordinate is not finite");
    to_body_frame(world.frames.col(t), local.frames.col(t), frame);
    body.origins.col(t) = frame.origin;
    Eigen::Map<Eigen::Matrix3d>(body.axes.col(t).data()) = frame.axes;
    body.scales[t] = frame.scale;
  }
  return result;
}

/// @brief Expresses both people of a demonstration each in their own body frame, frame by
/// frame (to_body_frame(const Recording&, const BodyFrameParams&) on each recording).
/// @param world a demonstration whose recordings are laid out in xyz triples
/// @param params the settings, used for both people
/// @return the demonstration in body coordinates
/// @throws duet::InvalidArgument as the recording version, for either person
/// @par Complexity
/// O(D·T) for each person.
/// @ingroup filters
inline Demonstration to_body_frame(const Demonstration& world,
                                   const BodyFrameParams& params = {}) {
  return {to_body_frame(world.user, params).first, to_body_frame(world.responder, params).first};
}

/// @brief Returns a body-frame recording to world coordinates with the frames to_body_frame()
/// gave (or any origins, axes and scales of the same length).
/// @param local a recording in body coordinates, laid out in xyz triples
/// @param frames one body frame per frame of `local`
/// @return the recording in world coordinates, keeping channel names, period and layout
/// @throws duet::InvalidArgument for a malformed or non-xyz recording, frames of another
/// count or shape, or a scale that is not positive and finite
/// @par Complexity
/// O(D·T).
/// @ingroup filters
inline Recording from_body_frame(const Recording& local, const BodyFrames& frames) {
  constexpr const char* where = "from_body_frame";
  detail::require_recording(local, where, "local recording");
  detail::require(local.layout == ChannelLayout::XyzTriples, where,
                  "local recording has layout ChannelLayout::Scalars (expected "
                  "ChannelLayout::XyzTriples: joint positions)");
  const Index t_count = local.size();
  detail::require(frames.origins.rows() == 3 && frames.origins.cols() == t_count &&
                      frames.axes.rows() == 9 && frames.axes.cols() == t_count &&
                      frames.scales.size() == t_count,
                  where, "frames hold origins ", frames.origins.rows(), "×", frames.origins.cols(),
                  ", axes ", frames.axes.rows(), "×", frames.axes.cols(), " and ",
                  frames.scales.size(), " scales (expected 3×", t_count, ", 9×", t_count, " and ",
                  t_count, ", one per frame of the local recording)");
  const Index bad_origin = detail::first_non_finite_column(frames.origins);
  const Index bad_axes = detail::first_non_finite_column(frames.axes);
  detail::require(bad_origin < 0 && bad_axes < 0, where, "frames hold NaN or Inf in frame ",
                  bad_origin < 0 ? bad_axes : bad_origin, " (expected finite origins and axes)");
  Recording world = local;
  for (Index t = 0; t < t_count; ++t) {
    const double s = frames.scales[t];
    detail::require(std::isfinite(s) && s > 0.0, where, "frames.scales[", t, "] is ", s,
                    " (expected a positive, finite scale)");
    from_body_frame(local.frames.col(t), world.frames.col(t), frames.frame(t));
  }
  return world;
}

}  // namespace duet
