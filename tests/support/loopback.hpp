#pragma once

// Test-only: a client socket to a server on 127.0.0.1, as the live-server tests use it.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdint>

namespace support {

/// A client socket (−1 if socket() failed) and whether connect() succeeded; the caller closes
/// an open socket either way.
struct Connection {
  int fd = -1;
  bool connected = false;
};

/// Opens a TCP socket to 127.0.0.1:`port`, with Nagle off and reads that time out after 10 s
/// (so a missing reply fails a test instead of hanging it); `receive_buffer` > 0 sets
/// SO_RCVBUF first. Allocates nothing.
inline Connection connect_loopback(std::uint16_t port, int receive_buffer = 0) noexcept {
  Connection c;
  c.fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (receive_buffer > 0)
    ::setsockopt(c.fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
  const int one = 1;
  ::setsockopt(c.fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  timeval tv{10, 0};
  ::setsockopt(c.fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  c.connected = ::connect(c.fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  return c;
}

}  // namespace support
