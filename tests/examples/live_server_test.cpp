// The live server (examples/live/server.hpp) against real loopback sockets: streaming,
// disconnect and reconnect, malformed and truncated requests, a client that never reads, the
// confidence mask of a model that takes masks.
// No timings are asserted: every wait polls a count with a generous deadline.
#include "live/model.hpp"
#include "live/server.hpp"
#include "live/socket.hpp"

#include <duet/expand/linear_expander.hpp>
#include <duet/map/phase_mapper.hpp>
#include <duet/reduce/identity.hpp>

#include <support/loopback.hpp>

#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <initializer_list>
#include <optional>
#include <string_view>
#include <thread>
#include <vector>

namespace {

using duet_live::Counters;
using duet_live::Server;
using Model = duet_live::ArmMirroringModel;

const Model& model() {
  static const Model m = duet_live::learn_arm_mirroring();
  return m;
}
const duet::Matrix& user_frames() {
  static const duet::Matrix f = duet::arm_mirroring().user.frames;
  return f;
}

// Polls `done` every 2 ms for up to `seconds` (far above what any wait here needs: the
// loop ticks every 5 ms; generous because 2 cores are shared with other builds).
template <class F>
bool eventually(F done, double seconds = 30.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

struct Reply {
  duet_live::ReplyHeader header;
  std::vector<double> values;
};

// A blocking test client; reads time out after 10 s so a missing reply fails, not hangs.
class Client {
 public:
  explicit Client(std::uint16_t port, int receive_buffer = 0) {
    const support::Connection c = support::connect_loopback(port, receive_buffer);
    fd_ = c.fd;
    connected_ = c.connected;
  }
  ~Client() { close(); }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  [[nodiscard]] bool connected() const { return connected_; }
  void set_timeout(long seconds) {
    timeval tv{seconds, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void send_bytes(std::span<const std::uint8_t> bytes) {
    ASSERT_TRUE(duet_live::send_all(fd_, bytes)) << "send failed";
  }
  std::array<std::uint8_t, duet_live::request_bytes> request(std::uint32_t seq,
                                                             const duet::KinectPacket& p) {
    std::array<std::uint8_t, duet_live::request_bytes> b;
    duet_live::encode_request(seq, 1000000ull + seq, p, b);
    return b;
  }
  std::array<std::uint8_t, duet_live::request_bytes> request(std::uint32_t seq, duet::Index t) {
    duet::KinectPacket p;
    selection_.pack(user_frames().col(t), p);
    return request(seq, p);
  }
  void send_frame(std::uint32_t seq, duet::Index t) { send_bytes(request(seq, t)); }

  std::optional<Reply> read_reply() {
    std::array<std::uint8_t, duet_live::header_bytes> h;
    if (!duet_live::recv_exact(fd_, h)) return {};
    const auto header = duet_live::decode_reply_header(h);
    if (!header) return {};
    std::vector<std::uint8_t> body(duet_live::reply_bytes(header->count));
    std::copy(h.begin(), h.end(), body.begin());
    if (!duet_live::recv_exact(fd_, std::span(body).subspan(h.size()))) return {};
    Reply r{*header, {}};
    for (std::size_t i = 0; i < header->count; ++i)
      r.values.push_back(duet_live::reply_value(body.data(), i));
    return r;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
  duet::KinectSelection selection_ = duet_live::arm_mirroring_selection();
};

// What a fresh session answers to the user frames `ts`, each sent as a packet (float32) and
// selected into a frame: the server must answer exactly this, bit for bit.
std::vector<duet::Vector> offline(const std::vector<duet::Index>& ts) {
  const duet::KinectSelection s = duet_live::arm_mirroring_selection();
  auto session = model().session();
  duet::Vector user = duet::Vector::Zero(24), out(model().responder_dimension());
  std::vector<duet::Vector> answers;
  for (const duet::Index t : ts) {
    duet::KinectPacket p;
    s.pack(user_frames().col(t), p);
    s.select(p, user, 0.5f);
    session.step(user, out);
    answers.push_back(out);
  }
  return answers;
}

void expect_reply(const std::optional<Reply>& r, std::uint32_t seq, const duet::Vector& expected) {
  ASSERT_TRUE(r.has_value()) << "no reply for " << seq;
  EXPECT_EQ(r->header.sequence, seq);
  EXPECT_EQ(r->header.timestamp_ns, 1000000ull + seq);  // echoed untouched
  EXPECT_EQ(r->header.status, duet_live::ReplyStatus::Response);
  ASSERT_EQ(r->values.size(), static_cast<std::size_t>(expected.size()));
  for (std::size_t i = 0; i < r->values.size(); ++i)
    EXPECT_EQ(r->values[i], expected[static_cast<duet::Index>(i)]) << "seq " << seq << " value " << i;
}

duet_live::ServerParams params(double rate = 200.0) {
  duet_live::ServerParams p;
  p.rate_hz = rate;
  return p;
}

TEST(LiveServer, AClientStreamsAndGetsTheSessionsAnswers) {
  Server<Model> server(model(), duet_live::arm_mirroring_selection(), params());
  ASSERT_GT(server.port(), 0);
  Client c(server.port());
  ASSERT_TRUE(c.connected());
  std::vector<duet::Index> ts;
  for (duet::Index t = 0; t < 60; ++t) ts.push_back(t * 4);  // frames 0..236: the whole raise
  const auto expected = offline(ts);
  for (std::size_t i = 0; i < ts.size(); ++i) {
    c.send_frame(static_cast<std::uint32_t>(i), ts[i]);
    expect_reply(c.read_reply(), static_cast<std::uint32_t>(i), expected[i]);
  }
  // The responder's left shoulder roll (channel 5) follows the raise: the answers differ.
  EXPECT_GT((expected[30] - expected[0]).norm(), 0.1);
  // The loop counts a reply after send() returns, which may be after the client read it.
  ASSERT_TRUE(eventually([&] { return server.counters().replies_sent == 60; }));
  const Counters k = server.counters();
  EXPECT_EQ(k.connections, 1u);
  EXPECT_EQ(k.packets_in, 60u);
  EXPECT_EQ(k.steps, 60u);
  EXPECT_EQ(k.replies_sent, 60u);
  EXPECT_EQ(k.malformed, 0u);
  EXPECT_EQ(k.superseded, 0u);  // one request per reply: never two in a tick
  EXPECT_GT(k.loop_iterations, 0u);
}

TEST(LiveServer, KeepsRunningWhenAClientLeavesMidStreamAndServesTheNext) {
  Server<Model> server(model(), duet_live::arm_mirroring_selection(), params());
  const std::vector<duet::Index> ts{0, 40, 80, 120, 160};
  const auto expected = offline(ts);
  {
    Client a(server.port());
    ASSERT_TRUE(a.connected());
    for (std::uint32_t i = 0; i < 3; ++i) {
      a.send_frame(i, ts[i]);
      expect_reply(a.read_reply(), i, expected[i]);
    }
    const auto half = a.request(3, ts[3]);
    a.send_bytes(std::span(half).first(200));  // then gone mid-request
  }
  ASSERT_TRUE(eventually([&] { return server.counters().disconnects == 1; }));
  const Counters gone = server.counters();
  EXPECT_EQ(gone.malformed, 1u);  // the 200 bytes left: one truncated request
  EXPECT_EQ(gone.replies_sent, 3u);
  // The loop keeps ticking with nobody connected.
  ASSERT_TRUE(eventually([&] { return server.counters().loop_iterations > gone.loop_iterations + 20; }));
  Client b(server.port());
  ASSERT_TRUE(b.connected());
  // The new client gets a fresh session: its answers are those of a new stream.
  for (std::uint32_t i = 0; i < 5; ++i) {
    b.send_frame(100 + i, ts[i]);
    expect_reply(b.read_reply(), 100 + i, expected[i]);
  }
  ASSERT_TRUE(eventually([&] { return server.counters().replies_sent == 8; }));
  const Counters k = server.counters();
  EXPECT_EQ(k.connections, 2u);
  EXPECT_EQ(k.packets_in, 8u);
  EXPECT_EQ(k.replies_sent, 8u);
}

TEST(LiveServer, DropsAndCountsMalformedAndTruncatedRequestsAndAnswersTheNext) {
  Server<Model> server(model(), duet_live::arm_mirroring_selection(), params());
  Client c(server.port());
  ASSERT_TRUE(c.connected());
  const std::vector<duet::Index> valid{10, 30, 50, 70, 90};  // seqs 0, 2, 4, 5, 7
  const auto expected = offline(valid);

  c.send_frame(0, valid[0]);
  expect_reply(c.read_reply(), 0, expected[0]);

  // Seq 1: framed correctly (right CRC) but a NaN in the packet: dropped, stream in sync.
  std::array<std::uint8_t, duet::kinect_packet_bytes> bad{};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bad.data() + 20, &nan, 4);
  std::array<std::uint8_t, duet_live::request_bytes> framed;
  duet_live::encode_request(1, 1000001, bad, framed);
  c.send_bytes(framed);
  c.send_frame(2, valid[1]);
  expect_reply(c.read_reply(), 2, expected[1]);  // the next reply is seq 2: seq 1 unanswered

  // Seq 3 truncated to 200 bytes, followed at once by seq 4.
  std::vector<std::uint8_t> bytes;
  const auto r3 = c.request(3, 20), r4 = c.request(4, valid[2]);
  bytes.insert(bytes.end(), r3.begin(), r3.begin() + 200);
  bytes.insert(bytes.end(), r4.begin(), r4.end());
  c.send_bytes(bytes);
  expect_reply(c.read_reply(), 4, expected[2]);

  // 1000 bytes of garbage, then seq 5.
  bytes.clear();
  duet::Rng rng(3);
  for (int i = 0; i < 1000; ++i) bytes.push_back(static_cast<std::uint8_t>(rng()));
  const auto r5 = c.request(5, valid[3]);
  bytes.insert(bytes.end(), r5.begin(), r5.end());
  c.send_bytes(bytes);
  expect_reply(c.read_reply(), 5, expected[3]);

  // Seq 6 with one payload bit flipped (CRC mismatch), then seq 7.
  auto r6 = c.request(6, 40);
  r6[100] ^= 0x10;
  c.send_bytes(r6);
  c.send_frame(7, valid[4]);
  expect_reply(c.read_reply(), 7, expected[4]);

  ASSERT_TRUE(eventually([&] { return server.counters().replies_sent == 5; }));
  const Counters k = server.counters();
  EXPECT_EQ(k.malformed, 4u);   // NaN, truncated, garbage, bad CRC: one each
  EXPECT_EQ(k.packets_in, 5u);  // seqs 0, 2, 4, 5, 7
  EXPECT_EQ(k.replies_sent, 5u);
  EXPECT_EQ(k.disconnects, 0u);  // bad data never closes the connection
}

TEST(LiveServer, AClientThatNeverReadsNeverBlocksTheLoop) {
  duet_live::ServerParams p = params(500.0);
  p.send_buffer_bytes = 4096;  // small buffers on both sides: they fill after ~100 replies
  Server<Model> server(model(), duet_live::arm_mirroring_selection(), p);
  Client c(server.port(), 4096);
  ASSERT_TRUE(c.connected());
  std::uint32_t seq = 0;
  // Stream without reading until the server has had to drop replies (each tick answers
  // at most one request; 1 ms between sends keeps a fresh request in most ticks).
  ASSERT_TRUE(eventually([&] {
    c.send_frame(seq, seq % 240);
    ++seq;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return server.counters().replies_dropped > 0;
  }));
  // Still not reading, still sending: the loop keeps ticking and keeps dropping.
  const Counters full = server.counters();
  ASSERT_TRUE(eventually([&] {
    c.send_frame(seq, seq % 240);
    ++seq;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const Counters k = server.counters();
    return k.loop_iterations > full.loop_iterations + 100 && k.replies_dropped > full.replies_dropped + 10;
  }));
  Counters k = server.counters();
  EXPECT_EQ(k.disconnects, 0u);
  // Once every request is read and answered, each step's reply was either handed to the
  // socket or dropped.
  ASSERT_TRUE(eventually([&] {
    k = server.counters();
    return k.packets_in == seq && k.replies_sent + k.replies_dropped == k.steps;
  }));
  EXPECT_GT(k.replies_sent, 0u);
  // Now read everything buffered: the stream holds whole replies only (every header
  // decodes, sequence numbers rise) until nothing more comes (1 s of quiet: the server has
  // no request left to answer).
  c.set_timeout(1);
  std::uint32_t previous = 0, read = 0;
  while (const std::optional<Reply> r = c.read_reply()) {
    if (read > 0) {
      EXPECT_GT(r->header.sequence, previous);
    }
    previous = r->header.sequence;
    ++read;
  }
  EXPECT_EQ(read, server.counters().replies_sent);  // the stream framed: every reply handed over was read
  // The connection still works: a new request is answered at once.
  c.set_timeout(10);
  c.send_frame(seq, 0);
  const std::optional<Reply> probe = c.read_reply();
  ASSERT_TRUE(probe.has_value());
  EXPECT_EQ(probe->header.sequence, seq);
}

// A model that takes masks: the template HMM on the user's joint angles, learned from three
// takes of the arm-mirroring demonstration.
using PhaseModel =
    duet::InteractionModel<duet::Identity, duet::PhaseMapper, duet::LinearExpander>;
static_assert(PhaseModel::takes_masks);

const PhaseModel& phase_model() {
  static const PhaseModel m = [] {
    PhaseModel learned{duet::Identity{}, duet::PhaseMapper{}, duet::LinearExpander{}};
    const std::vector<duet::Demonstration> takes{duet::arm_mirroring({.seed = 7}),
                                                 duet::arm_mirroring({.seed = 8}),
                                                 duet::arm_mirroring({.seed = 9})};
    learned.learn(takes);
    return learned;
  }();
  return m;
}

// Frame t as a packet, the `hidden` joints at confidence 0 with their values far from any
// pose (a tracker's guess for an occluded limb).
duet::KinectPacket packet(duet::Index t, std::initializer_list<std::string_view> hidden = {}) {
  const duet::KinectSelection s = duet_live::arm_mirroring_selection();
  duet::KinectPacket p;
  s.pack(user_frames().col(t), p);
  for (const std::string_view name : hidden) {
    const std::size_t joint = duet::kinect_joint_index(name).value();
    p.joints[joint].confidence = 0.0f;
    for (const duet::KinectChannel& c : s.channels())
      if (c.joint == joint) p.joints[joint].set(c.component, 2.5f);
  }
  return p;
}

TEST(LiveServer, AModelThatTakesMasksGetsTheConfidenceMask) {
  Server<PhaseModel> server(phase_model(), duet_live::arm_mirroring_selection(), params());
  Client c(server.port());
  ASSERT_TRUE(c.connected());
  const duet::KinectSelection s = duet_live::arm_mirroring_selection();
  const duet::Index q = phase_model().responder_dimension();
  // What a session answers with the selection's mask, and without it (the held values read as
  // fresh ones), to frames 0, 6, 12, ... with the left arm occluded in every third one.
  auto masked = phase_model().session(), unmasked = phase_model().session();
  duet::Vector user = duet::Vector::Zero(24), observed(24), held = user, a(q), b(q);
  double apart = 0.0;
  for (std::uint32_t i = 0; i < 40; ++i) {
    const duet::KinectPacket p =
        i % 3 == 1 ? packet(6 * i, {"l_shoulder", "l_elbow", "l_wrist"}) : packet(6 * i);
    s.select(p, user, observed, 0.5f);
    masked.step(user, observed, a);
    s.select(p, held, 0.5f);
    unmasked.step(held, b);
    apart = std::max(apart, (a - b).cwiseAbs().maxCoeff());
    c.send_bytes(c.request(i, p));
    expect_reply(c.read_reply(), i, a);
  }
  EXPECT_GT(apart, 1e-6);  // the mask changes the answers: the check above has teeth

  // Two requests in one tick, the first with the right arm and the head occluded, the second
  // with the left arm and the head: the step sees each arm as observed, at the values of the
  // request that observed it, and the head as unobserved. (Both go out in one send() of 832
  // bytes, which the loopback delivers, and the server reads, at once: the same tick.)
  const duet::KinectPacket first = packet(100, {"r_shoulder", "r_elbow", "r_wrist", "head"});
  const duet::KinectPacket second = packet(106, {"l_shoulder", "l_elbow", "l_wrist", "head"});
  std::vector<std::uint8_t> both;
  const auto r1 = c.request(40, first), r2 = c.request(41, second);
  both.insert(both.end(), r1.begin(), r1.end());
  both.insert(both.end(), r2.begin(), r2.end());
  duet::Vector first_mask(24), second_mask(24);
  s.select(first, user, first_mask, 0.5f);
  s.select(second, user, second_mask, 0.5f);
  auto latest = masked;  // the same stream, given only the latest request's mask
  latest.step(user, second_mask, b);
  masked.step(user, first_mask.cwiseMax(second_mask), a);
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 1e-6);  // the merged mask matters here
  c.send_bytes(both);
  expect_reply(c.read_reply(), 41, a);
  ASSERT_TRUE(eventually([&] { return server.counters().replies_sent == 41; }));
  EXPECT_EQ(server.counters().superseded, 1u);  // both arrived in one tick
}

TEST(LiveServer, BadSettingsAndABusyPortAreErrors) {
  Server<Model> server(model(), duet_live::arm_mirroring_selection(), params());
  duet_live::ServerParams same = params();
  same.port = server.port();
  try {
    Server<Model> second(model(), duet_live::arm_mirroring_selection(), same);
    ADD_FAILURE() << "bound a port in use";
  } catch (const duet_live::NetworkError& e) {
    EXPECT_NE(std::string(e.what()).find("bind on 127.0.0.1:"), std::string::npos) << e.what();
  }
  const duet::KinectSelection small({{0, duet::KinectComponent::Pitch, 0}}, 1);
  EXPECT_THROW(Server<Model>(model(), small, params()), duet::InvalidArgument);
  EXPECT_THROW(Server<Model>(model(), duet_live::arm_mirroring_selection(), params(0.0)),
               duet::InvalidArgument);
}

}  // namespace
