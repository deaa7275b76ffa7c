#pragma once

// The robot side of the live loop (thesis 4.5, 6.5, 6.7): a TCP server on the loopback
// interface that receives Kinect-style requests (protocol.hpp), runs a duet::Session in a
// fixed-rate control loop and answers with the responder's joint command.
//
// One thread does everything, once per tick (1 / ServerParams::rate_hz seconds):
//   1. accept a waiting connection (non-blocking). One client at a time; a new connection
//      replaces the current one (a robot's client that restarts need not wait for a stale
//      connection to time out), and the session is reset.
//   2. read everything the client has sent (recv with MSG_DONTWAIT, at most
//      ServerParams::max_read_per_tick bytes) and split it into requests; every valid request
//      updates the latest user frame through the duet::KinectSelection and its confidence
//      gate (joints below ServerParams::min_confidence hold their previous value; channels
//      never observed are 0, the upright pose of duet::kinect_joint_map()). Malformed and
//      truncated requests are dropped and counted (protocol.hpp: resynchronisation); several
//      valid requests in one tick update the frame in turn (each channel keeps the value of
//      the latest request that observed it), and all but the latest count as superseded.
//   3. if a valid request arrived since the last tick: one Session::step on the latest user
//      frame and one reply echoing that request's sequence number and timestamp. A model
//      that takes masks (duet::takes_masks_v<Model>, e.g. duet::PhaseMapper on duet::Identity) gets
//      the masked step: a channel counts as observed if any request since the last step
//      passed the gate for it, and the mapper leaves the others out of its emissions instead
//      of reading their held values as fresh (the session's filters still see held values).
//      Sends never block (MSG_DONTWAIT | MSG_NOSIGNAL): a reply that does not fit the
//      socket's send buffer is dropped and counted; a reply that fits only partly is kept
//      (one reply at most) and finished first on the next ticks while newer replies are
//      dropped, so the stream stays framed and nothing queues without bound.
//   4. sleep until the next tick; a tick whose work ends after the next tick's start is an
//      overrun (counted; the schedule restarts from now instead of bursting to catch up).
// A client that disconnects (or whose socket fails) is closed, bytes it left that make no
// whole request count as one malformed (truncated) request, and the loop keeps running: the
// robot holds its last command while no client is connected.
//
// After construction the tick allocates nothing (Session::step, the reader and the reply
// buffer are preallocated); accepting a connection does not allocate either
// (tests/realtime/live_alloc_test.cpp counts every operator new while a client streams,
// sends a corrupt request and reconnects).
#include "protocol.hpp"

#include <duet/core/error.hpp>
#include <duet/core/types.hpp>
#include <duet/model/session.hpp>
#include <duet/robot/kinect.hpp>

#include <arpa/inet.h>
#include <cerrno>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

namespace duet_live {

/// A socket call failed (bind, listen, ...).
class NetworkError : public duet::Error {
 public:
  using duet::Error::Error;
};

/// Settings of a Server.
struct ServerParams {
  std::uint16_t port = 0;              ///< TCP port on 127.0.0.1; 0 = any free port
  double rate_hz = 100.0;              ///< control-loop rate, > 0
  float min_confidence = 0.5f;         ///< the selection's confidence gate
  duet::SessionParams session{};       ///< the session's settings (smoothing, input filter)
  int send_buffer_bytes = 0;           ///< SO_SNDBUF of each client socket; 0 = kernel default
  std::size_t max_read_per_tick = 256 * 1024;  ///< bound on bytes read per tick
};

/// What the server has done so far (a snapshot).
struct Counters {
  std::uint64_t connections = 0;      ///< clients accepted
  std::uint64_t disconnects = 0;      ///< clients gone (closed, failed, or replaced)
  std::uint64_t packets_in = 0;       ///< valid requests received
  std::uint64_t malformed = 0;        ///< malformed or truncated requests dropped
  std::uint64_t superseded = 0;       ///< valid requests replaced by a later one in the same tick
  std::uint64_t steps = 0;            ///< Session steps
  std::uint64_t replies_sent = 0;     ///< replies handed to the socket
  std::uint64_t replies_dropped = 0;  ///< replies dropped because the client reads too slowly
  std::uint64_t loop_iterations = 0;  ///< control-loop ticks
  std::uint64_t loop_overruns = 0;    ///< ticks that ended after the next tick's start
};

/// Prints the counters, one per line.
inline void print_counters(const Counters& c, std::FILE* out) {
  std::fprintf(out,
               "connections %llu\ndisconnects %llu\npackets in %llu\nmalformed %llu\n"
               "superseded %llu\nsteps %llu\nreplies sent %llu\nreplies dropped %llu\n"
               "loop iterations %llu\nloop overruns %llu\n",
               static_cast<unsigned long long>(c.connections),
               static_cast<unsigned long long>(c.disconnects),
               static_cast<unsigned long long>(c.packets_in),
               static_cast<unsigned long long>(c.malformed),
               static_cast<unsigned long long>(c.superseded),
               static_cast<unsigned long long>(c.steps),
               static_cast<unsigned long long>(c.replies_sent),
               static_cast<unsigned long long>(c.replies_dropped),
               static_cast<unsigned long long>(c.loop_iterations),
               static_cast<unsigned long long>(c.loop_overruns));
}

/// The live server; see the top of this file. Listens and starts its loop thread on
/// construction; stop() or the destructor ends it.
template <class Model>
class Server {
 public:
  /// @param model a learned model; must outlive the server
  /// @param selection how requests fill a user frame (frame_size() = model.user_dimension())
  /// @param params the settings
  /// @throws duet::InvalidArgument for bad settings, NetworkError if it cannot listen
  Server(const Model& model, duet::KinectSelection selection, ServerParams params = {})
      : selection_(std::move(selection)), params_(params), session_(model, params.session) {
    constexpr const char* where = "Server::Server";
    duet::detail::require(params.rate_hz > 0.0 && params.rate_hz <= 100000.0, where,
                          "ServerParams::rate_hz is ", params.rate_hz, " (expected (0, 100000])");
    duet::detail::require(selection_.frame_size() == model.user_dimension(), where,
                          "the selection fills ", selection_.frame_size(),
                          " channels (expected the model's ", model.user_dimension(), ")");
    duet::detail::require(params.max_read_per_tick >= request_bytes, where,
                          "ServerParams::max_read_per_tick is ", params.max_read_per_tick,
                          " (expected at least ", request_bytes, ")");
    user_ = duet::Vector::Zero(model.user_dimension());
    observed_ = duet::Vector::Zero(model.user_dimension());
    seen_ = observed_;
    command_ = session_.last_output();
    reply_.resize(reply_bytes(static_cast<std::size_t>(command_.size())));
    reader_ = std::make_unique<RequestReader>();

    listener_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (listener_ < 0) fail("socket");
    const int one = 1;
    ::setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(params.port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listener_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) fail("bind");
    if (::listen(listener_, 4) < 0) fail("listen");
    socklen_t len = sizeof addr;
    if (::getsockname(listener_, reinterpret_cast<sockaddr*>(&addr), &len) < 0) fail("getsockname");
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { loop(); });
  }

  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;
  ~Server() { stop(); }

  /// The port it listens on (127.0.0.1).
  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }

  /// A snapshot of the counters (safe from any thread).
  [[nodiscard]] Counters counters() const noexcept {
    Counters c;
    c.connections = connections_.load();
    c.disconnects = disconnects_.load();
    c.packets_in = packets_in_.load();
    c.malformed = malformed_.load();
    c.superseded = superseded_.load();
    c.steps = steps_.load();
    c.replies_sent = replies_sent_.load();
    c.replies_dropped = replies_dropped_.load();
    c.loop_iterations = loop_iterations_.load();
    c.loop_overruns = loop_overruns_.load();
    return c;
  }

  /// Ends the loop, closes the sockets; idempotent.
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    close_client(false);
    if (listener_ >= 0) ::close(listener_);
    listener_ = -1;
  }

 private:
  [[noreturn]] void fail(const char* call) {
    const int e = errno;
    if (listener_ >= 0) ::close(listener_);
    listener_ = -1;
    throw NetworkError(duet::detail::message("Server::Server: ", call, " on 127.0.0.1:",
                                             params_.port, " failed: ", std::strerror(e)));
  }

  void loop() noexcept {
    using clock = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<clock::duration>(
        std::chrono::duration<double>(1.0 / params_.rate_hz));
    auto next = clock::now();
    while (!stop_.load(std::memory_order_relaxed)) {
      loop_iterations_.fetch_add(1, std::memory_order_relaxed);
      accept_client();
      if (client_ >= 0) read_client();
      if (client_ >= 0 && fresh_) {
        fresh_ = false;
        duet::StepResult r;
        if constexpr (takes_masks) {
          r = session_.step(user_, observed_, command_);
          observed_.setZero();
        } else {
          r = session_.step(user_, command_);
        }
        steps_.fetch_add(1, std::memory_order_relaxed);
        send_reply(r.ok() ? ReplyStatus::Response : ReplyStatus::Held);
      }
      next += period;
      const auto now = clock::now();
      if (now > next) {
        loop_overruns_.fetch_add(1, std::memory_order_relaxed);
        next = now;
      } else {
        std::this_thread::sleep_until(next);
      }
    }
  }

  void accept_client() noexcept {
    const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // EAGAIN: nobody waiting (other errors: try again next tick)
    close_client(true);
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (params_.send_buffer_bytes > 0)
      ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &params_.send_buffer_bytes,
                   sizeof params_.send_buffer_bytes);
    client_ = fd;
    connections_.fetch_add(1, std::memory_order_relaxed);
    reader_->clear();
    session_.reset();
    user_.setZero();
    observed_.setZero();
    command_ = session_.last_output();
    fresh_ = false;
    pending_ = 0;
  }

  void close_client(bool count) noexcept {
    if (client_ < 0) return;
    ::close(client_);
    client_ = -1;
    if (count) {
      disconnects_.fetch_add(1, std::memory_order_relaxed);
      if (reader_->pending() > 0) malformed_.fetch_add(1, std::memory_order_relaxed);
    }
    reader_->clear();
    fresh_ = false;
    observed_.setZero();
    pending_ = 0;
  }

  void read_client() noexcept {
    std::size_t taken = 0;
    while (taken < params_.max_read_per_tick) {
      const std::span<std::uint8_t> space = reader_->free_space();
      const ssize_t n = ::recv(client_, space.data(), space.size(), MSG_DONTWAIT);
      if (n > 0) {
        reader_->commit(static_cast<std::size_t>(n));
        taken += static_cast<std::size_t>(n);
        drain();
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
      close_client(true);  // 0: orderly shutdown; < 0: reset or another failure
      return;
    }
  }

  void drain() noexcept {
    for (;;) {
      const ReadStatus s = reader_->next(request_);
      if (s == ReadStatus::NeedMore) return;
      if (s == ReadStatus::Malformed) {
        malformed_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      packets_in_.fetch_add(1, std::memory_order_relaxed);
      if (fresh_) superseded_.fetch_add(1, std::memory_order_relaxed);
      if constexpr (takes_masks) {
        selection_.select(request_.packet, user_, seen_, params_.min_confidence);
        observed_ = observed_.cwiseMax(seen_);
      } else {
        selection_.select(request_.packet, user_, params_.min_confidence);
      }
      header_.sequence = request_.sequence;
      header_.timestamp_ns = request_.timestamp_ns;
      fresh_ = true;
    }
  }

  // Sends what is left of a partly sent reply; false if the socket failed (client closed).
  bool flush() noexcept {
    while (pending_ > 0) {
      const ssize_t n = ::send(client_, reply_.data() + (reply_.size() - pending_), pending_,
                               MSG_DONTWAIT | MSG_NOSIGNAL);
      if (n > 0) {
        pending_ -= static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
      close_client(true);
      return false;
    }
    return true;
  }

  void send_reply(ReplyStatus status) noexcept {
    if (!flush()) return;
    if (pending_ > 0) {  // the previous reply is still going out: drop this one
      replies_dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    header_.count = static_cast<std::uint32_t>(command_.size());
    header_.status = status;
    encode_reply(header_, std::span<const double>(command_.data(),
                                                  static_cast<std::size_t>(command_.size())),
                 reply_);
    const ssize_t n = ::send(client_, reply_.data(), reply_.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      replies_sent_.fetch_add(1, std::memory_order_relaxed);
      pending_ = reply_.size() - static_cast<std::size_t>(n);
      return;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      replies_dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    close_client(true);
  }

  static constexpr bool takes_masks = duet::takes_masks_v<Model>;

  duet::KinectSelection selection_;
  ServerParams params_;
  duet::Session<Model> session_;
  duet::Vector user_, command_;
  // Masked models: observed_ marks the channels any request since the last step observed;
  // seen_ is scratch for the latest request's mask.
  duet::Vector observed_, seen_;
  std::vector<std::uint8_t> reply_;
  std::size_t pending_ = 0;  // bytes of reply_ not yet sent
  std::unique_ptr<RequestReader> reader_;
  Request request_;
  ReplyHeader header_;
  bool fresh_ = false;
  int listener_ = -1, client_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> connections_{0}, disconnects_{0}, packets_in_{0}, malformed_{0},
      superseded_{0}, steps_{0}, replies_sent_{0}, replies_dropped_{0}, loop_iterations_{0},
      loop_overruns_{0};
  std::thread thread_;
};

}  // namespace duet_live
