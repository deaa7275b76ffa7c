// Writes the seed corpus of fuzz/packet_fuzz.cpp: packet_seeds OUTDIR.
// Bare 392-byte packets and 416-byte requests (examples/live/protocol.hpp), valid and edge
// cases: arm-mirroring frames, a NaN, a confidence of 1.5, a truncated packet, a request
// with a bad CRC, two requests back to back with garbage between them.
#include "live/model.hpp"
#include "live/protocol.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace {
void write(const std::filesystem::path& dir, const std::string& name,
           const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(dir / name, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}
template <std::size_t N>
std::vector<std::uint8_t> vec(const std::array<std::uint8_t, N>& a) { return {a.begin(), a.end()}; }
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: packet_seeds OUTDIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  const duet::Matrix frames = duet::arm_mirroring().user.frames;
  const duet::KinectSelection s = duet_live::arm_mirroring_selection();
  std::array<std::uint8_t, duet::kinect_packet_bytes> packet;
  std::array<std::uint8_t, duet_live::request_bytes> request;
  duet::KinectPacket p;
  s.pack(frames.col(100), p);
  duet::serialize_kinect_packet(p, packet);
  write(dir, "packet_valid.bin", vec(packet));
  duet_live::encode_request(7, 123456789, p, request);
  write(dir, "request_valid.bin", vec(request));
  // Two requests with 5 bytes of garbage between them.
  std::vector<std::uint8_t> two = vec(request);
  for (const int g : {0x44, 0x55, 0x4B, 0x00, 0xFF}) two.push_back(static_cast<std::uint8_t>(g));  // a broken magic
  s.pack(frames.col(101), p);
  duet_live::encode_request(8, 123456790, p, request);
  two.insert(two.end(), request.begin(), request.end());
  write(dir, "requests_garbage_between.bin", two);
  // A truncated request followed by a whole one.
  std::vector<std::uint8_t> cut(request.begin(), request.begin() + 150);
  cut.insert(cut.end(), request.begin(), request.end());
  write(dir, "request_truncated_then_valid.bin", cut);
  // Bad CRC.
  auto bad_crc = request;
  bad_crc[200] ^= 1;
  write(dir, "request_bad_crc.bin", vec(bad_crc));
  // NaN and a confidence of 1.5, as packets and as well-framed requests.
  duet::KinectPacket nan = p;
  nan.joints[3].rotation[1] = std::numeric_limits<float>::quiet_NaN();
  duet::serialize_kinect_packet(nan, packet);
  write(dir, "packet_nan.bin", vec(packet));
  duet_live::encode_request(9, 1, nan, request);
  write(dir, "request_nan.bin", vec(request));
  duet::KinectPacket conf = p;
  conf.joints[13].confidence = 1.5f;
  duet::serialize_kinect_packet(conf, packet);
  write(dir, "packet_confidence.bin", vec(packet));
  // A short packet, and an all-zero packet (valid: confidence 0).
  write(dir, "packet_short.bin", std::vector<std::uint8_t>(packet.begin(), packet.begin() + 391));
  write(dir, "packet_zero.bin", std::vector<std::uint8_t>(duet::kinect_packet_bytes, 0));
  std::printf("wrote the packet seeds into %s\n", dir.c_str());
  return 0;
}
