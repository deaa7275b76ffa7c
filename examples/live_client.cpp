// A Kinect-style client for examples/live_server.cpp (thesis 6.7).
//
// Replays the user of the arm-mirroring demonstration (24 joint angles, packed into the
// 98-float packets of duet::KinectPacket) to the live server at the recording's frame rate
// (50 ms) or as fast as the socket takes them (--fast), reads the responder commands that
// come back and reports the end-to-end latency (from the timestamp each reply echoes: send,
// server tick, step, reply, receive) as percentiles, and the throughput. The server answers
// at most one request per control-loop tick (the latest), so with --fast most requests are
// superseded and the reply count is about the loop rate × the run time.
//
//   live_client --spawn-server              one command: a server in this process, then replay
//   live_client --port PORT [--fast] [--repeat 3]
#include "live/model.hpp"
#include "live/server.hpp"
#include "live/socket.hpp"

#include <CLI/CLI.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

namespace {

using clock_type = std::chrono::steady_clock;

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(clock_type::now().time_since_epoch())
          .count());
}

// Nearest-rank percentile of sorted values.
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"duet: replay a recording to the live server as Kinect packets, report latency"};
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  bool fast = false, spawn = false;
  int repeat = 1;
  double rate = 100.0;
  std::uint64_t seed = 7;
  app.add_option("--host", host, "server address (IPv4)")->capture_default_str();
  app.add_option("--port", port, "server port");
  app.add_flag("--fast", fast, "send as fast as possible instead of at the frame rate");
  app.add_option("--repeat", repeat, "replay the recording this many times")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--spawn-server", spawn, "run the server in this process (on any free port)");
  app.add_option("--rate", rate, "control-loop rate of the spawned server, in Hz")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the synthetic demonstration")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (!spawn && port == 0) {
    std::cerr << "live_client: give --port PORT of a running live_server, or --spawn-server\n";
    return 2;
  }

  try {
    std::optional<duet_live::ArmMirroringModel> model;
    std::unique_ptr<duet_live::Server<duet_live::ArmMirroringModel>> server;
    if (spawn) {
      model = duet_live::learn_arm_mirroring(seed);
      duet_live::ServerParams params;
      params.rate_hz = rate;
      server = std::make_unique<duet_live::Server<duet_live::ArmMirroringModel>>(
          *model, duet_live::arm_mirroring_selection(), params);
      port = server->port();
      std::printf("server in this process on 127.0.0.1:%u, loop at %.0f Hz\n",
                  static_cast<unsigned>(port), rate);
    }

    const duet::Recording user = duet::arm_mirroring({.seed = seed}).user;
    const duet::KinectSelection selection = duet_live::arm_mirroring_selection();
    const std::size_t count = static_cast<std::size_t>(user.size()) * static_cast<std::size_t>(repeat);

    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    if (fd < 0 || ::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1 ||
        ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      std::cerr << "live_client: cannot connect to " << host << ':' << port << '\n';
      return 1;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);

    // The sender replays the frames; this thread reads the replies.
    std::atomic<bool> sent_all{false}, send_failed{false};
    std::atomic<std::uint64_t> send_end_ns{0};
    const std::uint64_t send_start_ns = now_ns();
    std::thread sender([&] {
      const auto period = std::chrono::duration_cast<clock_type::duration>(
          std::chrono::duration<double>(user.frame_period));
      auto next = clock_type::now();
      std::array<std::uint8_t, duet_live::request_bytes> request;
      duet::KinectPacket packet;
      for (std::size_t i = 0; i < count && !send_failed; ++i) {
        selection.pack(user.frames.col(static_cast<duet::Index>(i % static_cast<std::size_t>(user.size()))),
                       packet);
        duet_live::encode_request(static_cast<std::uint32_t>(i), now_ns(), packet, request);
        if (!duet_live::send_all(fd, request)) send_failed = true;
        if (!fast) std::this_thread::sleep_until(next += period);
      }
      send_end_ns = now_ns();
      sent_all = true;
    });

    std::vector<double> latencies_us;
    std::vector<std::uint8_t> buffer;
    std::array<std::uint8_t, 65536> chunk;
    std::uint32_t last_sequence = 0;
    bool got_last = false, broken = false;
    std::uint64_t quiet_since = 0;
    while (!got_last && !broken) {
      pollfd p{fd, POLLIN, 0};
      const int ready = ::poll(&p, 1, 100);
      if (ready > 0) {
        const ssize_t n = ::recv(fd, chunk.data(), chunk.size(), 0);
        if (n <= 0) break;  // the server closed
        buffer.insert(buffer.end(), chunk.begin(), chunk.begin() + n);
        std::size_t at = 0;
        while (buffer.size() - at >= duet_live::header_bytes) {
          const auto h = duet_live::decode_reply_header(std::span(buffer).subspan(at));
          if (!h) {
            broken = true;
            break;
          }
          const std::size_t size = duet_live::reply_bytes(h->count);
          if (buffer.size() - at < size) break;
          latencies_us.push_back(static_cast<double>(now_ns() - h->timestamp_ns) * 1e-3);
          last_sequence = h->sequence;
          got_last = h->sequence + 1 == count;
          at += size;
        }
        buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(at));
        quiet_since = 0;
      } else if (sent_all) {
        // Everything sent: wait up to 1 s of silence for the last replies.
        if (quiet_since == 0) quiet_since = now_ns();
        if (now_ns() - quiet_since > 1'000'000'000ull) break;
      }
    }
    sender.join();
    ::close(fd);

    const double seconds = static_cast<double>(send_end_ns - send_start_ns) * 1e-9;
    std::sort(latencies_us.begin(), latencies_us.end());
    std::printf("sent %zu packets of %zu bytes in %.3f s (%s): %.0f packets/s\n", count,
                duet_live::request_bytes, seconds, fast ? "as fast as possible" : "at the frame rate",
                static_cast<double>(count) / seconds);
    std::printf("replies %zu (%.0f/s), last sequence %u%s%s\n", latencies_us.size(),
                static_cast<double>(latencies_us.size()) / seconds, last_sequence,
                send_failed ? ", the connection failed" : "",
                broken ? ", a reply did not decode" : "");
    std::printf("end-to-end latency (us): p50 %.0f  p90 %.0f  p99 %.0f  max %.0f\n",
                percentile(latencies_us, 0.5), percentile(latencies_us, 0.9),
                percentile(latencies_us, 0.99), latencies_us.empty() ? 0.0 : latencies_us.back());
    if (server) {
      server->stop();
      std::printf("server counters:\n");
      duet_live::print_counters(server->counters(), stdout);
    }
    if (send_failed || broken || latencies_us.empty()) return 1;
  } catch (const duet::Error& e) {
    std::cerr << "live_client: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "live_client: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
