// The Kinect packet of thesis 6.7: wire layout, round trip, every malformed class, gating and
// channel selection.
#include <duet/data/arm_mirroring.hpp>
#include <duet/robot/kinect.hpp>

#include <support/support.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <vector>

namespace kinect_test {
namespace {

using duet::KinectComponent;
using duet::KinectPacket;
using Bytes = std::array<std::uint8_t, duet::kinect_packet_bytes>;

// A valid packet whose every float differs: value = joint + component/10, confidence j/13.
KinectPacket numbered_packet() {
  KinectPacket p;
  for (std::size_t j = 0; j < duet::kinect_joint_count; ++j)
    for (std::size_t c = 0; c < duet::kinect_floats_per_joint; ++c)
      p.joints[j].set(static_cast<KinectComponent>(c),
                      c == 3 ? static_cast<float>(j) / 13.0f
                             : static_cast<float>(j) + static_cast<float>(c) / 10.0f);
  return p;
}

Bytes bytes_of(const KinectPacket& p) {
  Bytes b{};
  duet::serialize_kinect_packet(p, b);
  return b;
}

void put_float(Bytes& b, std::size_t offset, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (std::size_t i = 0; i < 4; ++i) b[offset + i] = static_cast<std::uint8_t>(u >> (8 * i));
}

TEST(KinectPacket, SizesFollowTheThesis) {
  EXPECT_EQ(duet::kinect_joint_count, 14u);  // thesis 6.7: "14 joint angles"
  EXPECT_EQ(duet::kinect_packet_floats, 98u);
  EXPECT_EQ(duet::kinect_packet_bytes, 392u);
  EXPECT_EQ(duet::kinect_joint_index("l_elbow"), 3u);
  EXPECT_FALSE(duet::kinect_joint_index("tail").has_value());
}

TEST(KinectPacket, WireLayoutIsLittleEndianFloat32InJointThenComponentOrder) {
  KinectPacket p;
  p.joints[2].rotation[1] = 1.0f;     // joint 2 ("l_shoulder"), roll: float 7·2 + 1 = 15
  p.joints[13].position[2] = -2.0f;   // joint 13, z: float 7·13 + 6 = 97, the last
  p.joints[0].confidence = 0.5f;      // float 3
  const Bytes b = bytes_of(p);
  // IEEE-754 binary32: 1.0 = 0x3F800000, -2.0 = 0xC0000000, 0.5 = 0x3F000000; little-endian.
  EXPECT_EQ((std::array<int, 4>{b[60], b[61], b[62], b[63]}), (std::array<int, 4>{0, 0, 0x80, 0x3F}));
  EXPECT_EQ((std::array<int, 4>{b[388], b[389], b[390], b[391]}), (std::array<int, 4>{0, 0, 0, 0xC0}));
  EXPECT_EQ((std::array<int, 4>{b[12], b[13], b[14], b[15]}), (std::array<int, 4>{0, 0, 0, 0x3F}));
  int nonzero = 0;
  for (const std::uint8_t x : b) nonzero += x != 0;
  EXPECT_EQ(nonzero, 2 + 1 + 1);  // 0x80,0x3F + 0xC0 + 0x3F
}

TEST(KinectPacket, RoundTripIsBitForBit) {
  // Random bit patterns for the rotations and positions (skipping NaN/Inf patterns), so
  // subnormals, -0 and extreme magnitudes are covered; confidences random in [0, 1].
  duet::Rng rng(17);
  for (int trial = 0; trial < 200; ++trial) {
    KinectPacket p;
    for (auto& joint : p.joints)
      for (std::size_t c = 0; c < duet::kinect_floats_per_joint; ++c) {
        float v;
        if (c == 3) {
          v = static_cast<float>(duet::uniform01(rng));
        } else {
          do v = std::bit_cast<float>(static_cast<std::uint32_t>(rng())); while (!std::isfinite(v));
        }
        joint.set(static_cast<KinectComponent>(c), v);
      }
    const Bytes b = bytes_of(p);
    const KinectPacket q = duet::parse_kinect_packet(b);
    ASSERT_EQ(std::memcmp(&q, &p, sizeof p), 0) << "trial " << trial;
    ASSERT_EQ(bytes_of(q), b) << "trial " << trial;
  }
}

TEST(KinectPacket, WrongSizeNamesTheByteOffset) {
  const Bytes b = bytes_of(numbered_packet());
  std::vector<std::uint8_t> shorter(b.begin(), b.end() - 1), longer(b.begin(), b.end());
  longer.push_back(0);
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::parse_kinect_packet(shorter, "peer 1"); },
      {"kinect packet peer 1", "byte offset 391", "391 bytes (expected 392)"}));
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::parse_kinect_packet(longer); },
      {"<packet>", "byte offset 392", "393 bytes (expected 392)"}));
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::parse_kinect_packet({}); }, {"byte offset 0", "0 bytes"}));
}

TEST(KinectPacket, NonFiniteValuesNameJointComponentAndOffset) {
  Bytes b = bytes_of(numbered_packet());
  put_float(b, 4 * (7 * 5 + 1), std::numeric_limits<float>::quiet_NaN());  // r_shoulder roll
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::parse_kinect_packet(b); },
      {"byte offset 144", "joint 5 \"r_shoulder\", roll", "expected a finite number"}));
  b = bytes_of(numbered_packet());
  put_float(b, 4 * (7 * 9 + 4), -std::numeric_limits<float>::infinity());  // l_knee x
  EXPECT_TRUE(support::throws_with<duet::FormatError>(
      [&] { (void)duet::parse_kinect_packet(b); }, {"byte offset 268", "l_knee\", x", "-inf"}));
  // A NaN confidence is reported as not finite, before the range check.
  b = bytes_of(numbered_packet());
  put_float(b, 12, std::numeric_limits<float>::quiet_NaN());
  KinectPacket out = numbered_packet();
  out.joints[0].rotation[0] = 42.0f;
  const KinectPacket before = out;
  const duet::KinectParseResult r = duet::try_parse_kinect_packet(b, out);
  EXPECT_EQ(r.error, duet::KinectParseError::NotFinite);
  EXPECT_EQ(r.offset, 12u);
  EXPECT_EQ(out, before);  // untouched on failure
}

TEST(KinectPacket, ConfidenceOutsideUnitIntervalIsRejected) {
  for (const float bad : {1.0001f, -0.01f, 2.0f}) {
    Bytes b = bytes_of(numbered_packet());
    put_float(b, 4 * (7 * 13 + 3), bad);  // r_ankle confidence, byte 376
    EXPECT_TRUE(support::throws_with<duet::FormatError>(
        [&] { (void)duet::parse_kinect_packet(b); },
        {"byte offset 376", "r_ankle\", confidence", "expected a confidence in [0, 1]"}))
        << bad;
  }
  // The bounds themselves (and -0) are valid.
  for (const float edge : {0.0f, -0.0f, 1.0f}) {
    Bytes b = bytes_of(numbered_packet());
    put_float(b, 376, edge);
    KinectPacket out;
    EXPECT_TRUE(duet::try_parse_kinect_packet(b, out).ok()) << edge;
  }
  // The first problem in byte order wins: a bad confidence at 12 before a NaN at 200.
  Bytes b = bytes_of(numbered_packet());
  put_float(b, 12, 3.0f);
  put_float(b, 200, std::numeric_limits<float>::quiet_NaN());
  KinectPacket out;
  const duet::KinectParseResult r = duet::try_parse_kinect_packet(b, out);
  EXPECT_EQ(r.error, duet::KinectParseError::ConfidenceOutOfRange);
  EXPECT_EQ(r.offset, 12u);
}

TEST(KinectSelection, MapsTheMainExampleChannels) {
  const auto names = duet::kinect_angle_channels();
  const auto selection = duet::KinectSelection::from_channel_names(names);
  ASSERT_EQ(selection.frame_size(), 24);
  ASSERT_EQ(selection.channels().size(), 24u);
  // l_shoulder_roll is channel 5 and joint 2's roll; r_ankle_pitch is channel 23, joint 13.
  EXPECT_EQ(selection.channels()[5].joint, 2u);
  EXPECT_EQ(selection.channels()[5].component, KinectComponent::Roll);
  EXPECT_EQ(selection.channels()[23].joint, 13u);
  EXPECT_EQ(selection.channels()[23].component, KinectComponent::Pitch);
  // The 24 angles cover all 14 joints.
  std::array<bool, 14> covered{};
  for (const auto& c : selection.channels()) covered[c.joint] = true;
  for (std::size_t j = 0; j < 14; ++j) EXPECT_TRUE(covered[j]) << duet::kinect_joints[j];

  // pack then select gives the frame back, rounded to float32 (the wire precision).
  const duet::Demonstration demo = duet::arm_mirroring();
  const duet::Vector frame = demo.user.frames.col(100);
  KinectPacket p;
  ASSERT_TRUE(selection.pack(frame, p));
  duet::Vector back = duet::Vector::Constant(24, 99.0);
  const auto r = selection.select(duet::parse_kinect_packet(bytes_of(p)), back, 0.5f);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.written, 24);
  EXPECT_EQ(r.held, 0);
  for (duet::Index c = 0; c < 24; ++c)
    EXPECT_EQ(back[c], static_cast<double>(static_cast<float>(frame[c]))) << names[static_cast<std::size_t>(c)];
}

TEST(KinectSelection, LowConfidenceJointsHoldTheirPreviousValue) {
  const auto selection = duet::KinectSelection::from_channel_names(duet::kinect_angle_channels());
  KinectPacket p = numbered_packet();
  for (auto& joint : p.joints) joint.confidence = 0.9f;
  p.joints[2].confidence = 0.3f;   // l_shoulder: channels 4, 5, 6 (pitch, roll, yaw)
  p.joints[0].confidence = 0.5f;   // head, exactly at the gate: observed (>=)
  duet::Vector frame = duet::Vector::Constant(24, -7.0);
  duet::Vector observed = duet::Vector::Constant(24, -1.0);
  duet::KinectSelectResult r;
  {
    Eigen::internal::set_is_malloc_allowed(false);
    r = selection.select(p, frame, observed, 0.5f);
    Eigen::internal::set_is_malloc_allowed(true);
  }
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.written, 21);
  EXPECT_EQ(r.held, 3);
  for (duet::Index c = 0; c < 24; ++c) {
    const bool held = c >= 4 && c <= 6;
    EXPECT_EQ(observed[c], held ? 0.0 : 1.0) << c;
    if (held) {
      EXPECT_EQ(frame[c], -7.0) << c;
    }
  }
  EXPECT_EQ(frame[0], static_cast<double>(0.0f + 0.0f));      // head pitch = joint 0 + 0/10
  EXPECT_EQ(frame[7], static_cast<double>(3.0f + 0.1f));      // l_elbow_roll = joint 3 roll
  // Next packet raises l_shoulder's confidence: its channels update, the rest too.
  p.joints[2].confidence = 1.0f;
  p.joints[2].rotation = {0.25f, 0.5f, 0.75f};
  r = selection.select(p, frame, 0.5f);
  EXPECT_EQ(r.written, 24);
  EXPECT_EQ(frame[5], 0.5);
  // min_confidence 0 observes everything finite, even confidence 0.
  for (auto& joint : p.joints) joint.confidence = 0.0f;
  EXPECT_EQ(selection.select(p, frame, 0.0f).written, 24);
  EXPECT_EQ(selection.select(p, frame, 0.01f).held, 24);
  // Wrong sizes write nothing.
  duet::Vector small = duet::Vector::Zero(23);
  EXPECT_FALSE(selection.select(p, small, 0.0f).ok);
  EXPECT_FALSE(selection.select(p, frame, small, 0.0f).ok);
  EXPECT_FALSE(selection.pack(small, p));
}

TEST(KinectSelection, PositionsAndUnnamedChannels) {
  // A 5-channel frame: pelvis-free positions of the two wrists' x and z, channel 2 unused.
  const duet::KinectSelection s({{4, KinectComponent::X, 0}, {4, KinectComponent::Z, 1},
                                 {7, KinectComponent::X, 3}, {7, KinectComponent::Z, 4}},
                                5);
  KinectPacket p = numbered_packet();
  p.joints[4].confidence = p.joints[7].confidence = 1.0f;
  duet::Vector f = duet::Vector::Constant(5, 3.5);
  EXPECT_EQ(s.select(p, f, 0.5f).written, 4);
  EXPECT_EQ(f[0], static_cast<double>(4.0f + 0.4f));
  EXPECT_EQ(f[1], static_cast<double>(4.0f + 0.6f));
  EXPECT_EQ(f[2], 3.5);  // not selected: untouched
  EXPECT_EQ(f[4], static_cast<double>(7.0f + 0.6f));
}

TEST(KinectSelection, BadEntriesAreRejected) {
  using duet::KinectSelection;
  EXPECT_TRUE(support::throws_with([] { KinectSelection({{14, KinectComponent::Yaw, 0}}, 1); },
                                   {"entry 0 has joint 14 (expected 0 to 13)"}));
  EXPECT_TRUE(support::throws_with([] { KinectSelection({{0, KinectComponent::Yaw, 3}}, 3); },
                                   {"entry 0 has channel 3 (expected 0 to 2)"}));
  EXPECT_TRUE(support::throws_with(
      [] { KinectSelection({{0, KinectComponent::Yaw, 1}, {1, KinectComponent::Yaw, 1}}, 2); },
      {"entry 1 uses channel 1 again"}));
  EXPECT_TRUE(support::throws_with(
      [] { KinectSelection({{0, static_cast<KinectComponent>(7), 0}}, 1); },
      {"entry 0 has component 7 (expected 0 to 6)"}));
  EXPECT_TRUE(support::throws_with(
      [] { (void)KinectSelection::from_channel_names({"head_pitch", "l_elbow_bend"}); },
      {"channel 1 is named \"l_elbow_bend\""}));
  EXPECT_TRUE(support::throws_with(
      [] { (void)KinectSelection::from_channel_names({"pitch"}); }, {"channel 0"}));
}

}  // namespace
}  // namespace kinect_test
