#pragma once

/// @file
/// @brief The Kinect client's 98-float packet (thesis 6.7): parse, serialise, gate joints by
/// confidence and select channels into a user frame.

#include <duet/core/error.hpp>
#include <duet/core/types.hpp>

#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace duet {

/// @brief Joints in a Kinect packet (thesis 6.7: "14 joint angles").
/// @ingroup robot
inline constexpr std::size_t kinect_joint_count = 14;
/// @brief Floats per joint: 3 rotations, a confidence, 3 position values (thesis 6.7).
/// @ingroup robot
inline constexpr std::size_t kinect_floats_per_joint = 7;
/// @brief Floats in a packet: 14 × 7 = 98 (thesis 6.7).
/// @ingroup robot
inline constexpr std::size_t kinect_packet_floats = kinect_joint_count * kinect_floats_per_joint;
/// @brief Bytes in a packet: 98 IEEE-754 float32 values, 392 bytes.
/// @ingroup robot
inline constexpr std::size_t kinect_packet_bytes = kinect_packet_floats * 4;
static_assert(kinect_packet_floats == 98 && kinect_packet_bytes == 392);

/// @brief The joints of a packet, in packet order.
///
/// The thesis gives the count (14) but not the names or their order (its figure 4.2 is not in
/// the text). duet takes the 14 joints behind the 24 angles of kinect_angle_channels()
/// (data/arm_mirroring.hpp), in the same order: head, spine, the left arm (shoulder, elbow,
/// wrist), the right arm, the left leg (hip, knee, ankle), the right leg. A channel name of
/// that skeleton is `<joint>_<component>`, e.g. `l_shoulder_roll`.
/// @ingroup robot
inline constexpr std::array<std::string_view, kinect_joint_count> kinect_joints{
    "head",  "spine",      "l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow",
    "r_wrist", "l_hip",    "l_knee",     "l_ankle", "r_hip",   "r_knee",     "r_ankle"};

/// @brief The index of a joint in kinect_joints, found by name.
/// @param name the joint's name, e.g. "l_elbow" (case-sensitive)
/// @return its index, or nothing if no joint has that name
/// @ingroup robot
constexpr std::optional<std::size_t> kinect_joint_index(std::string_view name) noexcept {
  for (std::size_t j = 0; j < kinect_joint_count; ++j)
    if (kinect_joints[j] == name) return j;
  return std::nullopt;
}

/// @brief One of the 7 floats of a joint, in packet order.
///
/// Rotations are joint angles in radians with duet::Role's directions (pitch, roll, yaw, as
/// the channels of kinect_angle_channels()); the confidence is in [0, 1] (1 = tracked); the
/// position is the joint's place in the camera's space, in metres.
/// @ingroup robot
enum class KinectComponent : std::uint8_t {
  Pitch = 0,       ///< first rotation
  Roll = 1,        ///< second rotation
  Yaw = 2,         ///< third rotation
  Confidence = 3,  ///< the tracker's confidence in this joint, in [0, 1]
  X = 4,           ///< position, first coordinate
  Y = 5,           ///< position, second coordinate
  Z = 6,           ///< position, third coordinate
};

/// @brief The names of the components, in the order of duet::KinectComponent.
/// @ingroup robot
inline constexpr std::array<std::string_view, kinect_floats_per_joint> kinect_component_names{
    "pitch", "roll", "yaw", "confidence", "x", "y", "z"};

/// @brief One joint of a packet.
/// @ingroup robot
struct KinectJoint {
  std::array<float, 3> rotation{};  ///< pitch, roll, yaw in radians
  float confidence = 0.0f;          ///< in [0, 1]
  std::array<float, 3> position{};  ///< x, y, z in metres

  /// @brief One component by its name.
  /// @param c the component
  /// @return its value
  [[nodiscard]] constexpr float value(KinectComponent c) const noexcept {
    const auto i = static_cast<std::size_t>(c);
    if (i < 3) return rotation[i];
    if (i == 3) return confidence;
    return position[i - 4];
  }
  /// @brief Sets one component.
  /// @param c the component
  /// @param v its new value
  constexpr void set(KinectComponent c, float v) noexcept {
    const auto i = static_cast<std::size_t>(c);
    if (i < 3)
      rotation[i] = v;
    else if (i == 3)
      confidence = v;
    else
      position[i - 4] = v;
  }
  /// @return whether every field equals the other's (bit for bit for finite values).
  friend constexpr bool operator==(const KinectJoint&, const KinectJoint&) = default;
};

/// @brief One packet of the Kinect client (thesis 6.7): 14 joints × 7 floats = 98 floats.
///
/// @par Wire format
/// 392 bytes: the joints in kinect_joints order; per joint the 7 floats of
/// duet::KinectComponent order (pitch, roll, yaw, confidence, x, y, z); each float an IEEE-754
/// binary32 in little-endian byte order, whatever the host's. Joint `j`, component `c` is at
/// byte offset `4·(7·j + c)`. No header, no padding.
/// @ingroup robot
struct KinectPacket {
  std::array<KinectJoint, kinect_joint_count> joints{};  ///< in kinect_joints order
  /// @return whether every joint equals the other's.
  friend constexpr bool operator==(const KinectPacket&, const KinectPacket&) = default;
};

/// @brief Why a packet was rejected.
/// @ingroup robot
enum class KinectParseError : std::uint8_t {
  None,                  ///< the packet is valid
  WrongSize,             ///< not 392 bytes
  NotFinite,             ///< a float is NaN or infinite
  ConfidenceOutOfRange,  ///< a confidence is outside [0, 1]
};

/// @brief The result of try_parse_kinect_packet().
/// @ingroup robot
struct KinectParseResult {
  KinectParseError error = KinectParseError::None;  ///< what was wrong, if anything
  /// Byte offset of the problem: the offending float's first byte, or for WrongSize the
  /// first byte that is missing (the size) or too many (392).
  std::size_t offset = 0;
  /// @return whether the packet was valid.
  [[nodiscard]] constexpr bool ok() const noexcept { return error == KinectParseError::None; }
};

namespace detail {
/// Reads a little-endian float32 at `p`.
inline float read_le_float(const std::uint8_t* p) noexcept {
  const std::uint32_t u = static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
                          static_cast<std::uint32_t>(p[2]) << 16 |
                          static_cast<std::uint32_t>(p[3]) << 24;
  return std::bit_cast<float>(u);
}
/// Writes `v` as a little-endian float32 at `p`.
inline void write_le_float(float v, std::uint8_t* p) noexcept {
  const auto u = std::bit_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(u >> (8 * i));
}
}  // namespace detail

/// @brief Parses a packet without throwing or allocating, for the live loop.
///
/// Checks, in byte order: the size (392), then every float finite, and every confidence in
/// [0, 1]. The first problem found is reported.
/// @param bytes the packet's bytes
/// @param out the packet, written only when the packet is valid
/// @return the error (None when valid) and its byte offset
/// @par Complexity
/// O(98).
/// @rtsafe
/// @ingroup robot
inline KinectParseResult try_parse_kinect_packet(std::span<const std::uint8_t> bytes,
                                                 KinectPacket& out) noexcept {
  if (bytes.size() != kinect_packet_bytes)
    return {KinectParseError::WrongSize,
            bytes.size() < kinect_packet_bytes ? bytes.size() : kinect_packet_bytes};
  KinectPacket packet;
  for (std::size_t j = 0; j < kinect_joint_count; ++j)
    for (std::size_t c = 0; c < kinect_floats_per_joint; ++c) {
      const std::size_t offset = 4 * (kinect_floats_per_joint * j + c);
      const float v = detail::read_le_float(bytes.data() + offset);
      if (!std::isfinite(v)) return {KinectParseError::NotFinite, offset};
      if (c == 3 && !(v >= 0.0f && v <= 1.0f))
        return {KinectParseError::ConfidenceOutOfRange, offset};
      packet.joints[j].set(static_cast<KinectComponent>(c), v);
    }
  out = packet;
  return {};
}

/// @brief Parses a packet, throwing on bad input.
/// @param bytes the packet's bytes (392)
/// @param source where the bytes came from, named in the error (e.g. a peer address)
/// @return the packet
/// @throws duet::FormatError naming `source`, the byte offset, and for a bad float its joint,
///         component and value: wrong size, NaN or infinity, confidence outside [0, 1]
/// @par Complexity
/// O(98).
/// @ingroup robot
inline KinectPacket parse_kinect_packet(std::span<const std::uint8_t> bytes,
                                        std::string_view source = "<packet>") {
  KinectPacket packet;
  const KinectParseResult r = try_parse_kinect_packet(bytes, packet);
  if (r.ok()) return packet;
  const std::string where = detail::message("kinect packet ", source, ", byte offset ", r.offset);
  if (r.error == KinectParseError::WrongSize)
    throw FormatError(detail::message(where, ": the packet has ", bytes.size(),
                                      " bytes (expected ", kinect_packet_bytes, ")"));
  const std::size_t index = r.offset / 4;
  const std::size_t joint = index / kinect_floats_per_joint;
  const std::size_t component = index % kinect_floats_per_joint;
  const float v = detail::read_le_float(bytes.data() + r.offset);
  const std::string what = detail::message(" (joint ", joint, " \"", kinect_joints[joint],
                                           "\", ", kinect_component_names[component], ")");
  if (r.error == KinectParseError::NotFinite)
    throw FormatError(detail::message(where, what, ": value ", v, " (expected a finite number)"));
  throw FormatError(detail::message(where, what, ": value ", v, " (expected a confidence in [0, 1])"));
}

/// @brief Writes a packet in the wire format of duet::KinectPacket.
///
/// Every float is written as it is (NaN included); parse_kinect_packet() of the result gives
/// the packet back bit for bit when it is valid.
/// @param packet the packet
/// @param out the 392 bytes to write
/// @rtsafe
/// @ingroup robot
inline void serialize_kinect_packet(const KinectPacket& packet,
                                    std::span<std::uint8_t, kinect_packet_bytes> out) noexcept {
  for (std::size_t j = 0; j < kinect_joint_count; ++j)
    for (std::size_t c = 0; c < kinect_floats_per_joint; ++c)
      detail::write_le_float(packet.joints[j].value(static_cast<KinectComponent>(c)),
                             out.data() + 4 * (kinect_floats_per_joint * j + c));
}

/// @brief One user-frame channel fed from a packet: joint `joint`'s `component` goes to row
/// `channel`.
/// @ingroup robot
struct KinectChannel {
  std::size_t joint = 0;                             ///< index into kinect_joints
  KinectComponent component = KinectComponent::Pitch;  ///< which of the joint's floats
  Index channel = 0;                                 ///< row of the user frame
};

/// @brief What KinectSelection::select() did.
/// @ingroup robot
struct KinectSelectResult {
  bool ok = true;    ///< false when a frame had the wrong size (then nothing was written)
  Index written = 0; ///< channels written from the packet
  Index held = 0;    ///< channels kept at their previous value (joint below the threshold)
};

/// @brief Which packet values make up a user frame, and the confidence gate.
///
/// Built once (it allocates); select() and pack() are real-time safe.
///
/// @par Gating rule
/// A selected channel is *observed* when its joint's confidence is at least `min_confidence`
/// and the value is finite: select() writes it into the frame (and 1 into the mask). Otherwise
/// select() leaves the frame's value as it was, so a frame reused from step to step holds the
/// joint's last observed value (and writes 0 into the mask). Channels of the frame that the
/// selection does not name are never touched. With `min_confidence` 0 every finite value is
/// observed.
/// @ingroup robot
class KinectSelection {
 public:
  /// @brief An empty selection over frames of no channels.
  KinectSelection() = default;

  /// @brief A selection from (joint, component) → channel entries.
  /// @param channels the entries; each channel row at most once
  /// @param frame_size the user frame's size
  /// @throws duet::InvalidArgument for a joint ≥ 14, a component > 6, a channel outside
  ///         [0, frame_size) or used twice, or a negative frame_size
  KinectSelection(std::vector<KinectChannel> channels, Index frame_size)
      : channels_(std::move(channels)), frame_size_(frame_size) {
    constexpr const char* where = "KinectSelection::KinectSelection";
    detail::require(frame_size >= 0, where, "frame_size is ", frame_size,
                    " (expected at least 0)");
    std::vector<bool> used(static_cast<std::size_t>(frame_size), false);
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      const KinectChannel& c = channels_[i];
      detail::require(c.joint < kinect_joint_count, where, "entry ", i, " has joint ", c.joint,
                      " (expected 0 to ", kinect_joint_count - 1, ")");
      detail::require(static_cast<std::size_t>(c.component) < kinect_floats_per_joint, where,
                      "entry ", i, " has component ", static_cast<int>(c.component),
                      " (expected 0 to ", kinect_floats_per_joint - 1, ")");
      detail::require(c.channel >= 0 && c.channel < frame_size, where, "entry ", i,
                      " has channel ", c.channel, " (expected 0 to ", frame_size - 1, ")");
      detail::require(!used[static_cast<std::size_t>(c.channel)], where, "entry ", i,
                      " uses channel ", c.channel, " again (expected each channel once)");
      used[static_cast<std::size_t>(c.channel)] = true;
    }
  }

  /// @brief The selection that fills every channel of a named frame, e.g. the 24 of
  /// kinect_angle_channels(): channel `i` named `<joint>_<component>` (a name of
  /// kinect_joints, then one of kinect_component_names) takes that value.
  /// @param names the frame's channel names, in frame order
  /// @return the selection, with frame_size() = names.size()
  /// @throws duet::InvalidArgument naming the first channel whose name is not of that form
  [[nodiscard]] static KinectSelection from_channel_names(const std::vector<std::string>& names) {
    std::vector<KinectChannel> entries;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string_view name = names[i];
      const std::size_t cut = name.rfind('_');
      std::optional<std::size_t> joint;
      std::optional<std::size_t> component;
      if (cut != std::string_view::npos) {
        joint = kinect_joint_index(name.substr(0, cut));
        for (std::size_t c = 0; c < kinect_floats_per_joint; ++c)
          if (kinect_component_names[c] == name.substr(cut + 1)) component = c;
      }
      detail::require(joint.has_value() && component.has_value(),
                      "KinectSelection::from_channel_names", "channel ", i, " is named \"", name,
                      "\" (expected <joint>_<component>, e.g. \"l_shoulder_roll\", with a joint "
                      "of kinect_joints and a component of kinect_component_names)");
      entries.push_back({*joint, static_cast<KinectComponent>(*component), static_cast<Index>(i)});
    }
    return KinectSelection(std::move(entries), static_cast<Index>(names.size()));
  }

  /// @return the user frame's size.
  [[nodiscard]] Index frame_size() const noexcept { return frame_size_; }
  /// @return the entries, in construction order.
  [[nodiscard]] const std::vector<KinectChannel>& channels() const noexcept { return channels_; }

  /// @brief Writes the observed selected values of a packet into a user frame (see the gating
  /// rule in the class description).
  /// @param packet the packet (parsed, or any: non-finite values are never written)
  /// @param user_frame the frame to update (frame_size() values)
  /// @param min_confidence the gate, e.g. 0.5
  /// @return counts of written and held channels; `ok` false (nothing written) if the frame
  ///         has the wrong size
  /// @par Complexity
  /// O(channels().size()).
  /// @rtsafe
  KinectSelectResult select(const KinectPacket& packet, FrameOut user_frame,
                            float min_confidence) const noexcept {
    if (user_frame.size() != frame_size_) return {false, 0, 0};
    return select_into(packet, user_frame, nullptr, min_confidence);
  }

  /// @brief select(), also writing which channels were observed: 1 for a written channel, 0
  /// for a held one; channels the selection does not name are not touched in either frame.
  /// @param packet the packet
  /// @param user_frame the frame to update (frame_size() values)
  /// @param observed the mask to write (frame_size() values)
  /// @param min_confidence the gate
  /// @return as select(); `ok` false (nothing written) if a frame has the wrong size
  /// @rtsafe
  KinectSelectResult select(const KinectPacket& packet, FrameOut user_frame, FrameOut observed,
                            float min_confidence) const noexcept {
    if (user_frame.size() != frame_size_ || observed.size() != frame_size_) return {false, 0, 0};
    return select_into(packet, user_frame, &observed, min_confidence);
  }

  /// @brief The inverse of select(): writes a user frame's selected channels into a packet
  /// (rounded to float32) and sets the confidence of every joint they belong to, as a Kinect
  /// client replaying a recording would; other floats of the packet are left as they were.
  /// @param user_frame the frame (frame_size() values)
  /// @param packet the packet to update
  /// @param confidence the confidence to give the joints, in [0, 1]
  /// @return false (packet untouched) if the frame has the wrong size
  /// @rtsafe
  bool pack(FrameIn user_frame, KinectPacket& packet, float confidence = 1.0f) const noexcept {
    if (user_frame.size() != frame_size_) return false;
    for (const KinectChannel& c : channels_) {
      KinectJoint& joint = packet.joints[c.joint];
      joint.confidence = confidence;
      if (c.component != KinectComponent::Confidence)
        joint.set(c.component, static_cast<float>(user_frame[c.channel]));
    }
    return true;
  }

 private:
  // The gate of select(): writes observed channels (and the mask, if given), counts the rest.
  KinectSelectResult select_into(const KinectPacket& packet, FrameOut& user_frame,
                                 FrameOut* observed, float min_confidence) const noexcept {
    KinectSelectResult r;
    for (const KinectChannel& c : channels_) {
      const KinectJoint& joint = packet.joints[c.joint];
      const float v = joint.value(c.component);
      const bool seen = joint.confidence >= min_confidence && std::isfinite(v);
      if (seen) user_frame[c.channel] = static_cast<Scalar>(v);
      if (observed != nullptr) (*observed)[c.channel] = seen ? 1.0 : 0.0;
      ++(seen ? r.written : r.held);
    }
    return r;
  }

  std::vector<KinectChannel> channels_;
  Index frame_size_ = 0;
};

}  // namespace duet
