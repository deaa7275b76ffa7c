#pragma once

// The wire protocol between a Kinect-style client and the live server (examples/live_*.cpp).
//
// Client → server, a request: 416 bytes, all integers little-endian.
//   offset  0  u32  magic 0x314B5544 ("DUK1" on the wire)
//   offset  4  u32  sequence number (the client's, echoed)
//   offset  8  u64  client send timestamp in ns (any clock, echoed untouched)
//   offset 16  u32  payload length, always 392
//   offset 20  u32  CRC-32 (IEEE 802.3, as zlib's crc32) of the 392 payload bytes
//   offset 24  392  the duet::KinectPacket (robot/kinect.hpp: 98 little-endian float32)
//
// Server → client, a reply: 24 + 8·count bytes.
//   offset  0  u32  magic 0x31525544 ("DUR1")
//   offset  4  u32  sequence number of the request answered
//   offset  8  u64  that request's timestamp, echoed
//   offset 16  u32  count: the responder's joint values that follow (at most 4096)
//   offset 20  u32  status: 0 = the model's response to that request's frame, 1 = the frame
//                   held NaN/Inf and the last good command is repeated (duet::StepStatus)
//   offset 24  count × f64 little-endian: the responder joint command, in radians
//
// Framing errors and resynchronisation (RequestReader): a request is accepted only when its
// magic, length and CRC are right. A framing error (wrong magic, length ≠ 392, CRC mismatch:
// garbage, a truncated request followed by the next one) counts one malformed request and
// drops bytes one at a time until the next magic; the stream is resynchronised at the first
// request that frames correctly again, and no further malformed request is counted while
// out of sync. A correctly framed request whose packet is invalid (NaN, infinity, confidence
// outside [0, 1]) counts one malformed request and drops exactly that request; the stream
// stays in sync. The connection is never closed for bad data.
#include <duet/robot/kinect.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>

namespace duet_live {

inline constexpr std::uint32_t request_magic = 0x314B5544;  // "DUK1" little-endian
inline constexpr std::uint32_t reply_magic = 0x31525544;    // "DUR1" little-endian
inline constexpr std::size_t header_bytes = 24;
inline constexpr std::size_t request_bytes = header_bytes + duet::kinect_packet_bytes;  // 416
inline constexpr std::size_t max_reply_values = 4096;

/// Status of a reply.
enum class ReplyStatus : std::uint32_t { Response = 0, Held = 1 };

namespace detail {
constexpr std::array<std::uint32_t, 256> crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
inline constexpr std::array<std::uint32_t, 256> crc_lut = crc_table();

inline std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
inline std::uint64_t get_u64(const std::uint8_t* p) noexcept {
  return static_cast<std::uint64_t>(get_u32(p)) | static_cast<std::uint64_t>(get_u32(p + 4)) << 32;
}
inline void put_u32(std::uint32_t v, std::uint8_t* p) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void put_u64(std::uint64_t v, std::uint8_t* p) noexcept {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
}  // namespace detail

/// CRC-32 (IEEE, reflected, init and final xor 0xFFFFFFFF): crc32("123456789") = 0xCBF43926.
inline std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const std::uint8_t b : bytes) c = detail::crc_lut[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

/// One decoded request.
struct Request {
  std::uint32_t sequence = 0;
  std::uint64_t timestamp_ns = 0;
  duet::KinectPacket packet{};
};

/// Writes a request around raw payload bytes (valid or not: tests send bad packets this way).
inline void encode_request(std::uint32_t sequence, std::uint64_t timestamp_ns,
                           std::span<const std::uint8_t, duet::kinect_packet_bytes> payload,
                           std::span<std::uint8_t, request_bytes> out) noexcept {
  detail::put_u32(request_magic, out.data());
  detail::put_u32(sequence, out.data() + 4);
  detail::put_u64(timestamp_ns, out.data() + 8);
  detail::put_u32(static_cast<std::uint32_t>(duet::kinect_packet_bytes), out.data() + 16);
  detail::put_u32(crc32(payload), out.data() + 20);
  std::memcpy(out.data() + header_bytes, payload.data(), duet::kinect_packet_bytes);
}

/// Writes a request carrying a packet.
inline void encode_request(std::uint32_t sequence, std::uint64_t timestamp_ns,
                           const duet::KinectPacket& packet,
                           std::span<std::uint8_t, request_bytes> out) noexcept {
  std::array<std::uint8_t, duet::kinect_packet_bytes> payload;
  duet::serialize_kinect_packet(packet, payload);
  encode_request(sequence, timestamp_ns, payload, out);
}

/// Header of a reply.
struct ReplyHeader {
  std::uint32_t sequence = 0;
  std::uint64_t timestamp_ns = 0;
  std::uint32_t count = 0;
  ReplyStatus status = ReplyStatus::Response;
};

/// Size of a reply carrying `count` values.
constexpr std::size_t reply_bytes(std::size_t count) noexcept { return header_bytes + 8 * count; }

/// Writes a reply header and `values.size()` values into `out` (reply_bytes(count) bytes).
inline void encode_reply(const ReplyHeader& h, std::span<const double> values,
                         std::span<std::uint8_t> out) noexcept {
  detail::put_u32(reply_magic, out.data());
  detail::put_u32(h.sequence, out.data() + 4);
  detail::put_u64(h.timestamp_ns, out.data() + 8);
  detail::put_u32(static_cast<std::uint32_t>(values.size()), out.data() + 16);
  detail::put_u32(static_cast<std::uint32_t>(h.status), out.data() + 20);
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::uint64_t u;
    std::memcpy(&u, &values[i], 8);
    detail::put_u64(u, out.data() + header_bytes + 8 * i);
  }
}

/// Decodes a reply header (24 bytes); nothing if the magic, count or status is wrong.
inline std::optional<ReplyHeader> decode_reply_header(std::span<const std::uint8_t> bytes) noexcept {
  if (bytes.size() < header_bytes || detail::get_u32(bytes.data()) != reply_magic) return {};
  ReplyHeader h;
  h.sequence = detail::get_u32(bytes.data() + 4);
  h.timestamp_ns = detail::get_u64(bytes.data() + 8);
  h.count = detail::get_u32(bytes.data() + 16);
  const std::uint32_t status = detail::get_u32(bytes.data() + 20);
  if (h.count > max_reply_values || status > 1) return {};
  h.status = static_cast<ReplyStatus>(status);
  return h;
}

/// Reads value `i` of a reply whose header starts at `reply`.
inline double reply_value(const std::uint8_t* reply, std::size_t i) noexcept {
  const std::uint64_t u = detail::get_u64(reply + header_bytes + 8 * i);
  double v;
  std::memcpy(&v, &u, 8);
  return v;
}

/// What RequestReader::next() found.
enum class ReadStatus { Request, NeedMore, Malformed };

/// Splits a byte stream into requests, resynchronising after bad data (rules at the top of
/// this file). A fixed buffer: no allocation after construction, nothing throws.
class RequestReader {
 public:
  static constexpr std::size_t capacity = 64 * request_bytes;

  /// Free space to receive into; then commit() the bytes written.
  std::span<std::uint8_t> free_space() noexcept {
    if (begin_ > 0 && capacity - end_ < request_bytes) {
      std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    return {buffer_.data() + end_, capacity - end_};
  }
  void commit(std::size_t n) noexcept { end_ += n; }

  /// Feeds bytes (copying as many as fit; returns how many were taken).
  std::size_t feed(std::span<const std::uint8_t> bytes) noexcept {
    const std::span<std::uint8_t> space = free_space();
    const std::size_t n = bytes.size() < space.size() ? bytes.size() : space.size();
    if (n > 0) std::memcpy(space.data(), bytes.data(), n);
    commit(n);
    return n;
  }

  /// The next request, or NeedMore, or Malformed (once per loss of sync or bad packet).
  ReadStatus next(Request& out) noexcept {
    for (;;) {
      const std::size_t avail = end_ - begin_;
      const std::uint8_t* p = buffer_.data() + begin_;
      if (avail < 4) return ReadStatus::NeedMore;
      if (detail::get_u32(p) != request_magic) {
        // Drop up to the next magic, keeping a tail that may be the start of one.
        std::size_t skip = 1;
        while (skip + 4 <= avail && detail::get_u32(p + skip) != request_magic) ++skip;
        begin_ += skip;
        if (lose_sync()) return ReadStatus::Malformed;
        continue;
      }
      if (avail < header_bytes) return ReadStatus::NeedMore;
      if (detail::get_u32(p + 16) != duet::kinect_packet_bytes) {
        begin_ += 1;
        if (lose_sync()) return ReadStatus::Malformed;
        continue;
      }
      if (avail < request_bytes) return ReadStatus::NeedMore;
      const std::span<const std::uint8_t> payload(p + header_bytes, duet::kinect_packet_bytes);
      if (crc32(payload) != detail::get_u32(p + 20)) {
        begin_ += 1;
        if (lose_sync()) return ReadStatus::Malformed;
        continue;
      }
      // Framed correctly: in sync again.
      in_sync_ = true;
      begin_ += request_bytes;
      if (!duet::try_parse_kinect_packet(payload, out.packet).ok()) return ReadStatus::Malformed;
      out.sequence = detail::get_u32(p + 4);
      out.timestamp_ns = detail::get_u64(p + 8);
      return ReadStatus::Request;
    }
  }

  /// Bytes held that do not yet make a request (a truncated request when the peer is gone).
  [[nodiscard]] std::size_t pending() const noexcept { return end_ - begin_; }
  /// Whether the stream is in sync (no framing error since the last good request).
  [[nodiscard]] bool in_sync() const noexcept { return in_sync_; }
  /// Forgets everything (a new connection).
  void clear() noexcept {
    begin_ = end_ = 0;
    in_sync_ = true;
  }

 private:
  // Marks the stream out of sync; true if it was in sync (count one malformed request).
  bool lose_sync() noexcept {
    const bool was = in_sync_;
    in_sync_ = false;
    return was;
  }

  std::array<std::uint8_t, capacity> buffer_{};
  std::size_t begin_ = 0, end_ = 0;
  bool in_sync_ = true;
};

}  // namespace duet_live
