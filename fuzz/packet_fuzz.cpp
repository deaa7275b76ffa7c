// libFuzzer target for the Kinect packet parser (robot/kinect.hpp) and the live server's
// request framing (examples/live/protocol.hpp).
//
// The input is parsed three ways: as one 392-byte packet (parse_kinect_packet, whose only
// allowed exception is duet::FormatError, must agree with try_parse_kinect_packet), and as a
// byte stream fed to the RequestReader in chunks whose sizes come from the input itself.
// Every accepted packet must serialise back to the bytes it came from. Anything else that
// escapes (another exception, a crash, UB, a leak) is a finding.
//
// Build: clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -Iinclude -Iexamples \
//          -isystem /usr/include/eigen3 fuzz/packet_fuzz.cpp -o packet_fuzz
// Seeds: fuzz/corpus/packet/*.bin (requests and bare packets, valid and edge cases;
//        regenerate with packet_fuzz's companion fuzz/packet_seeds.cpp).
#include "live/protocol.hpp"

#include <duet/core/error.hpp>
#include <duet/robot/kinect.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);

  // 1. The whole input as one packet: throwing and non-throwing parsers agree.
  duet::KinectPacket quiet;
  const duet::KinectParseResult r = duet::try_parse_kinect_packet(bytes, quiet);
  try {
    const duet::KinectPacket loud = duet::parse_kinect_packet(bytes, "<fuzz>");
    if (!r.ok() || !(loud == quiet)) std::abort();
    std::array<std::uint8_t, duet::kinect_packet_bytes> again;
    duet::serialize_kinect_packet(loud, again);
    if (std::memcmp(again.data(), data, again.size()) != 0) std::abort();
  } catch (const duet::Error&) {
    if (r.ok()) std::abort();
  }

  // 2. The input as a stream of requests, fed in chunks (chunk sizes from the first byte).
  static auto reader = std::make_unique<duet_live::RequestReader>();
  reader->clear();
  const std::size_t step = size > 0 ? 1 + data[0] % 97 * 7 : 1;
  std::size_t at = 0, requests = 0;
  duet_live::Request request;
  while (at < size) {
    const std::size_t n = std::min(step, size - at);
    const std::size_t taken = reader->feed(bytes.subspan(at, n));
    if (taken == 0) std::abort();  // the reader must always make room after a drain
    at += taken;
    for (;;) {
      const duet_live::ReadStatus s = reader->next(request);
      if (s == duet_live::ReadStatus::NeedMore) break;
      if (s == duet_live::ReadStatus::Request) {
        ++requests;
        duet::KinectPacket check;
        std::array<std::uint8_t, duet::kinect_packet_bytes> payload;
        duet::serialize_kinect_packet(request.packet, payload);
        if (!duet::try_parse_kinect_packet(payload, check).ok()) std::abort();
      }
    }
    if (reader->pending() >= duet_live::request_bytes) std::abort();  // drained fully
  }
  if (requests * duet_live::request_bytes > size) std::abort();
  return 0;
}
