#pragma once

// Whole-buffer sends and receives on a blocking socket, as a client of the live server
// (examples/live_client.cpp and the live-server tests) uses them.

#include <sys/socket.h>
#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <span>

namespace duet_live {

/// Sends all of `bytes` on `fd` (never raising SIGPIPE); false if a send failed or the peer
/// is gone. Allocates nothing.
inline bool send_all(int fd, std::span<const std::uint8_t> bytes) noexcept {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

/// Fills all of `bytes` from `fd`; false if the peer closed, a read failed or timed out first.
/// Allocates nothing.
inline bool recv_exact(int fd, std::span<std::uint8_t> bytes) noexcept {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::recv(fd, bytes.data() + done, bytes.size() - done, 0);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace duet_live
