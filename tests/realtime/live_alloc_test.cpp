// The live server's tick allocates nothing once the server is up (examples/live/server.hpp
// says so in its header comment). Every global operator new of the process is counted, the
// server's loop thread included, while a client streams requests, some with occluded joints,
// one with a bad checksum, and disconnects and reconnects midway. The client encodes its
// requests before the count starts and reads replies into a fixed buffer, so any allocation
// counted is the server's. Eigen's no-malloc switch (EIGEN_RUNTIME_NO_MALLOC is defined for
// this executable by CMake) is process-wide too: an Eigen allocation in the loop would also
// assert where assertions are on.
#include "live/model.hpp"
#include "live/server.hpp"
#include "live/socket.hpp"

#include <duet/expand/linear_expander.hpp>
#include <duet/map/phase_mapper.hpp>
#include <duet/reduce/identity.hpp>

#include <support/counting_new.hpp>
#include <support/loopback.hpp>
#include <support/no_alloc_scope.hpp>

#include <gtest/gtest.h>

#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string_view>
#include <vector>

namespace {

constexpr int warm_up = 5;      // exchanges before the count starts
constexpr int requests = 300;   // in all, warm-up included
constexpr int bad_at = 100;     // a request with a flipped bit goes out before this one
constexpr int reconnect_at = 200;  // the client reconnects before this one

using Request = std::array<std::uint8_t, duet_live::request_bytes>;

// A blocking client that allocates nothing after construction; reads time out after 10 s.
class RawClient {
 public:
  explicit RawClient(std::uint16_t port) noexcept : port_(port) { connect(); }
  ~RawClient() { close(); }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  bool connect() noexcept {
    close();
    const support::Connection c = support::connect_loopback(port_);
    fd_ = c.fd;
    return c.connected;
  }
  void close() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool send(std::span<const std::uint8_t> bytes) noexcept { return duet_live::send_all(fd_, bytes); }
  // Reads one whole reply into `buffer`; its sequence number, or -1 for none.
  std::int64_t read_reply(std::span<std::uint8_t> buffer) noexcept {
    if (!duet_live::recv_exact(fd_, buffer.first(duet_live::header_bytes))) return -1;
    const auto header = duet_live::decode_reply_header(buffer.first(duet_live::header_bytes));
    if (!header || duet_live::reply_bytes(header->count) > buffer.size()) return -1;
    const std::size_t body = duet_live::reply_bytes(header->count) - duet_live::header_bytes;
    if (!duet_live::recv_exact(fd_, buffer.subspan(duet_live::header_bytes, body))) return -1;
    return header->sequence;
  }

 private:
  std::uint16_t port_;
  int fd_ = -1;
};

// Request i carries user frame 6·i mod T of the arm-mirroring demonstration; every third one
// has the left arm occluded (confidence 0).
std::vector<Request> encoded_requests() {
  const duet::Matrix frames = duet::arm_mirroring().user.frames;
  const duet::KinectSelection s = duet_live::arm_mirroring_selection();
  std::vector<Request> out(requests);
  for (int i = 0; i < requests; ++i) {
    duet::KinectPacket p;
    s.pack(frames.col((6 * i) % frames.cols()), p);
    if (i % 3 == 1)
      for (const std::string_view name : {"l_shoulder", "l_elbow", "l_wrist"})
        p.joints[duet::kinect_joint_index(name).value()].confidence = 0.0f;
    duet_live::encode_request(static_cast<std::uint32_t>(i), 1000000ull + static_cast<std::uint64_t>(i),
                              p, out[static_cast<std::size_t>(i)]);
  }
  return out;
}

// Streams the requests to a server of `model` and returns the allocations counted after the
// warm-up; every request must be answered, in order.
template <class Model>
long allocations_while_serving(const Model& model) {
  duet_live::ServerParams params;
  params.rate_hz = 500.0;
  duet_live::Server<Model> server(model, duet_live::arm_mirroring_selection(), params);
  const std::vector<Request> sent = encoded_requests();
  Request bad = sent[0];
  bad[100] ^= 0x10;  // the checksum no longer matches: dropped and counted
  std::array<std::uint8_t, duet_live::reply_bytes(64)> reply{};
  RawClient client(server.port());
  for (int i = 0; i < warm_up; ++i) {
    EXPECT_TRUE(client.send(sent[static_cast<std::size_t>(i)]));
    EXPECT_EQ(client.read_reply(reply), i);
  }
  int in_order = 0;
  long made = 0;
  {
    support::NoAllocScope scope;
    for (int i = warm_up; i < requests; ++i) {
      if (i == bad_at) (void)client.send(bad);
      if (i == reconnect_at) (void)client.connect();
      // After a failed exchange every later read would wait out its 10 s: stop at the first.
      if (!client.send(sent[static_cast<std::size_t>(i)]) || client.read_reply(reply) != i)
        break;
      ++in_order;
    }
    made = scope.allocations();
  }
  EXPECT_EQ(in_order, requests - warm_up);
  const duet_live::Counters k = server.counters();
  EXPECT_EQ(k.steps, static_cast<std::uint64_t>(requests));
  EXPECT_EQ(k.malformed, 1u);
  EXPECT_EQ(k.connections, 2u);
  return made;
}

TEST(LiveRealTime, TheArmMirroringServerTickDoesNotAllocate) {
  EXPECT_EQ(allocations_while_serving(duet_live::learn_arm_mirroring()), 0);
}

// A model that takes masks: the occluded joints go through the masked step.
TEST(LiveRealTime, AMaskedModelsServerTickDoesNotAllocate) {
  using PhaseModel =
      duet::InteractionModel<duet::Identity, duet::PhaseMapper, duet::LinearExpander>;
  static_assert(duet::takes_masks_v<PhaseModel>);
  PhaseModel model{duet::Identity{}, duet::PhaseMapper{}, duet::LinearExpander{}};
  const std::vector<duet::Demonstration> takes{duet::arm_mirroring({.seed = 7}),
                                               duet::arm_mirroring({.seed = 8})};
  model.learn(takes);
  EXPECT_EQ(allocations_while_serving(model), 0);
}

}  // namespace
